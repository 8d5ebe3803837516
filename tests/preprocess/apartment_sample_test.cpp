// The project's own sample (samples/apartment): its DXF and its PNG load into the same plan.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>

#include "reasonnavi/preprocess/image_io.hpp"
#include "reasonnavi/preprocess/map_loading.hpp"
#include "reasonnavi/preprocess/room_segmentation.hpp"
#include "test_data.hpp"

namespace reasonnavi::preprocess {
namespace {

const std::filesystem::path kSample =
    testing::TestDataDir().parent_path().parent_path() / "samples" / "apartment";

// Sample README: resolution 0.02 m/px, lower-left corner at (-0.7, -0.7) m.
const ImageLoadConfig kPngConfig{.resolution_m = 0.02, .origin = {.x = -0.7, .y = -0.7}};
const DxfLoadConfig kDxfConfig{.resolution_m = 0.02};

const std::map<std::string, Point2> kRooms = {
    {"BEDROOM", {2.8, 7.0}}, {"BATH", {5.6, 7.0}},        {"STUDY", {7.5, 7.0}},
    {"HALLWAY", {5.0, 5.2}}, {"LIVING ROOM", {3.1, 3.4}}, {"KITCHEN", {7.6, 3.95}},
};

TEST(ApartmentSample, DxfHasSixLabelledRoomsInMillimetres) {
  auto plan = LoadFloorPlan(kSample / "apartment.dxf", {.dxf = kDxfConfig});
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  EXPECT_NE(plan->notes.find("units mm from $INSUNITS=4"), std::string::npos) << plan->notes;
  EXPECT_EQ(plan->grid.frame.cols, 570);
  EXPECT_EQ(plan->grid.frame.rows, 470);
  EXPECT_NEAR(plan->grid.frame.origin.x, -0.7, 1e-9);
  EXPECT_NEAR(plan->grid.frame.origin.y, -0.7, 1e-9);
  ASSERT_EQ(plan->labels.size(), kRooms.size());
  for (const TextLabel& label : plan->labels) {
    ASSERT_TRUE(kRooms.contains(label.text)) << label.text;
    EXPECT_NEAR(label.position.x, kRooms.at(label.text).x, 0.01) << label.text;
    EXPECT_NEAR(label.position.y, kRooms.at(label.text).y, 0.01) << label.text;
    const auto cell = plan->grid.frame.WorldToCell(label.position);
    ASSERT_TRUE(cell.has_value());
    EXPECT_EQ(plan->grid.at(*cell), CellState::kFree) << label.text;
  }
  ASSERT_TRUE(WriteFileBytes(testing::ScratchDir("render") / "apartment_dxf.png", plan->plan_png)
                  .has_value());
}

TEST(ApartmentSample, PngAndDxfGiveTheSameGridAndRooms) {
  auto dxf = LoadDxfMap(kSample / "apartment.dxf", kDxfConfig);
  auto png = LoadFloorPlan(kSample / "apartment.png", {.image = kPngConfig});
  ASSERT_TRUE(dxf.has_value()) << dxf.error().message;
  ASSERT_TRUE(png.has_value()) << png.error().message;
  ASSERT_EQ(dxf->grid.frame, png->grid.frame);
  std::size_t same = 0;
  for (std::size_t i = 0; i < dxf->grid.cells.size(); ++i)
    same += dxf->grid.cells[i] == png->grid.cells[i];
  const double agreement = static_cast<double>(same) / static_cast<double>(dxf->grid.cells.size());
  EXPECT_GT(agreement, 0.97) << png->notes;

  // Room segmentation puts each label in its own room, identically for both sources.
  std::map<std::string, std::int32_t> dxf_rooms, png_rooms;
  for (const auto* plan : {&*dxf, &*png}) {
    auto seg = SegmentRooms(plan->grid);
    ASSERT_TRUE(seg.has_value()) << seg.error().message;
    EXPECT_EQ(seg->room_count, 6) << (plan == &*dxf ? "dxf" : "png");
    std::set<std::int32_t> distinct;
    for (const auto& [name, at] : kRooms) {
      const auto cell = plan->grid.frame.WorldToCell(at);
      ASSERT_TRUE(cell.has_value());
      const std::int32_t room = seg->labels.at(*cell);
      EXPECT_GT(room, 0) << name;
      distinct.insert(room);
      (plan == &*dxf ? dxf_rooms : png_rooms)[name] = room;
    }
    EXPECT_EQ(distinct.size(), kRooms.size());
  }
  EXPECT_EQ(dxf_rooms, png_rooms);  // Same room numbers for the same labels.
}

}  // namespace
}  // namespace reasonnavi::preprocess
