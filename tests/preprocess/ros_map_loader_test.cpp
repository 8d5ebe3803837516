#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "loader_common.hpp"
#include "reasonnavi/preprocess/image_io.hpp"
#include "reasonnavi/preprocess/map_loading.hpp"
#include "test_data.hpp"

namespace reasonnavi::preprocess {
namespace {

using internal::CountCells;

std::filesystem::path Data(const std::string& name) { return testing::TestDataDir() / name; }

// Writes `yaml` next to a copy of tiny10.pgm in a scratch directory.
std::filesystem::path ScratchYaml(const std::string& yaml) {
  const auto dir = testing::ScratchDir("yaml");
  std::filesystem::copy_file(Data("tiny10.pgm"), dir / "tiny10.pgm");
  std::ofstream(dir / "map.yaml") << yaml;
  return dir / "map.yaml";
}

const std::string kGood =
    "image: tiny10.pgm\nresolution: 0.5\norigin: [0, 0, 0]\nnegate: 0\n"
    "occupied_thresh: 0.65\nfree_thresh: 0.196\n";

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

void ExpectYamlError(const std::string& yaml, const std::string& needle) {
  const auto path = ScratchYaml(yaml);
  auto plan = LoadRosMap(path);
  ASSERT_FALSE(plan.has_value()) << "accepted:\n" << yaml;
  EXPECT_EQ(plan.error().code, ErrorCode::kInvalidArgument) << plan.error().message;
  EXPECT_NE(plan.error().message.find(needle), std::string::npos) << plan.error().message;
  EXPECT_NE(plan.error().message.find("map.yaml"), std::string::npos) << plan.error().message;
}

TEST(LoadRosMap, TrinaryFollowsMapServer) {
  auto plan = LoadRosMap(Data("tiny10.yaml"));
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  const auto c = CountCells(plan->grid);
  EXPECT_EQ(c.occupied, 37);  // Border + the p = 0.651 pixel.
  EXPECT_EQ(c.unknown, 3);    // 205 (p = 0.19608 > 0.196) twice, and p = 0.608.
  EXPECT_EQ(c.free, 60);
  EXPECT_EQ(plan->grid.frame.resolution_m, 0.5);
  EXPECT_EQ(plan->grid.frame.origin, (Point2{-1.0, 2.0}));
  EXPECT_EQ(plan->grid.at({.row = 2, .col = 2}), CellState::kUnknown);
  EXPECT_EQ(plan->grid.at({.row = 2, .col = 4}), CellState::kOccupied);
  EXPECT_EQ(plan->source_kind, MapSourceKind::kRosYaml);
  // Row 9 (bottom) col 0 is the lower-left cell; its centre is half a cell from the origin.
  const Point2 c90 = plan->grid.frame.CellCenter({.row = 9, .col = 0});
  EXPECT_DOUBLE_EQ(c90.x, -0.75);
  EXPECT_DOUBLE_EQ(c90.y, 2.25);
  auto shown = DecodeImage(plan->plan_png);
  ASSERT_TRUE(shown.has_value());
  EXPECT_EQ(shown->width, 10);
  EXPECT_EQ(plan->plan_pixel_to_world, plan->grid.frame.ImageToWorldTransform());
}

TEST(LoadRosMap, FreeThreshAboveGreyMakesGreyFree) {
  auto plan = LoadRosMap(Data("tiny10_depot_thresh.yaml"));
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  EXPECT_EQ(CountCells(plan->grid).unknown, 1);  // Only p = 0.608 stays unknown.
  EXPECT_EQ(plan->grid.at({.row = 2, .col = 2}), CellState::kFree);
}

TEST(LoadRosMap, NegateAcceptsBoolAndInvertsMeaning) {
  auto plan = LoadRosMap(Data("tiny10_negate.yaml"));
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  const auto c = CountCells(plan->grid);
  EXPECT_EQ(c.free, 36);
  EXPECT_EQ(c.occupied, 62);
  EXPECT_EQ(c.unknown, 2);
}

TEST(LoadRosMap, ScaleModeGradedCellsAreUnknownNeverFree) {
  auto plan = LoadRosMap(Data("tiny10_scale.yaml"));
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  EXPECT_EQ(plan->grid.at({.row = 2, .col = 3}), CellState::kUnknown);
  EXPECT_EQ(CountCells(plan->grid).free, 60);
  EXPECT_NE(plan->notes.find("graded"), std::string::npos) << plan->notes;
}

TEST(LoadRosMap, RawModeReadsValuesAsPercent) {
  auto plan = LoadRosMap(Data("tiny10_raw.yaml"));
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  const auto c = CountCells(plan->grid);
  EXPECT_EQ(c.free, 36);     // Value 0.
  EXPECT_EQ(c.occupied, 2);  // Values 100 and 89 (> 65 %).
  EXPECT_EQ(c.unknown, 62);  // 254 and 205 are not occupancy values.
}

TEST(LoadRosMap, TrinaryAveragesAlphaLikeRos1) {
  const auto dir = testing::ScratchDir("alpha");
  Image img{.width = 3, .height = 1, .channels = 4};
  img.pixels = {0, 0, 0, 255, 255, 255, 255, 255, 255, 255, 255, 0};
  ASSERT_TRUE(WritePng(dir / "a.png", img).has_value());
  std::ofstream(dir / "a.yaml") << "image: a.png\nresolution: 1\norigin: [0, 0, 0]\n"
                                   "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  auto plan = LoadRosMap(dir / "a.yaml");
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  // Transparent white: mean (3*255 + 0) / 4 = 191.25 -> p = 0.25 -> unknown.
  EXPECT_EQ(plan->grid.cells,
            (std::vector<CellState>{CellState::kOccupied, CellState::kFree, CellState::kUnknown}));
}

TEST(LoadRosMap, AbsurdFieldsAreNamed) {
  ExpectYamlError(Replace(kGood, "resolution: 0.5", "resolution: -0.5"), "'resolution'");
  ExpectYamlError(Replace(kGood, "resolution: 0.5", "resolution: 0"), "'resolution'");
  ExpectYamlError(Replace(kGood, "resolution: 0.5", "resolution: .nan"), "'resolution'");
  ExpectYamlError(Replace(kGood, "resolution: 0.5", "resolution: fine"), "'resolution'");
  ExpectYamlError(Replace(kGood, "resolution: 0.5\n", ""), "'resolution' is missing");
  ExpectYamlError(Replace(kGood, "occupied_thresh: 0.65", "occupied_thresh: 1.5"),
                  "'occupied_thresh'");
  ExpectYamlError(Replace(kGood, "free_thresh: 0.196", "free_thresh: -0.1"), "'free_thresh'");
  ExpectYamlError(Replace(kGood, "free_thresh: 0.196", "free_thresh: 0.7"), "'free_thresh'");
  ExpectYamlError(Replace(kGood, "free_thresh: 0.196\n", ""), "'free_thresh' is missing");
  ExpectYamlError(Replace(kGood, "image: tiny10.pgm\n", ""), "'image' is missing");
  ExpectYamlError(Replace(kGood, "origin: [0, 0, 0]", "origin: [0, 0]"), "'origin'");
  ExpectYamlError(Replace(kGood, "origin: [0, 0, 0]", "origin: [0, 0, 0.5]"), "yaw");
  ExpectYamlError(Replace(kGood, "origin: [0, 0, 0]", "origin: [0, a, 0]"), "'origin'");
  ExpectYamlError(Replace(kGood, "negate: 0", "negate: 2"), "'negate'");
  ExpectYamlError(kGood + "mode: fuzzy\n", "'mode'");
  ExpectYamlError("image: [unclosed\n", "not valid YAML");
  ExpectYamlError("- just\n- a list\n", "mapping");
}

TEST(LoadRosMap, MissingImageNamesBothFiles) {
  const auto path = ScratchYaml(Replace(kGood, "tiny10.pgm", "nowhere.pgm"));
  auto plan = LoadRosMap(path);
  ASSERT_FALSE(plan.has_value());
  EXPECT_EQ(plan.error().code, ErrorCode::kNotFound);
  EXPECT_NE(plan.error().message.find("nowhere.pgm"), std::string::npos);
  EXPECT_NE(plan.error().message.find("map.yaml"), std::string::npos);
}

TEST(LoadRosMap, MissingYamlIsNotFound) {
  auto plan = LoadRosMap("/nonexistent/map.yaml");
  ASSERT_FALSE(plan.has_value());
  EXPECT_EQ(plan.error().code, ErrorCode::kNotFound);
}

TEST(LoadRosMap, AllFreeMapIsRejected) {
  // With occupied_thresh 0.99 nothing in tiny10 except pure black is a wall; with negate, none.
  const auto path = ScratchYaml(
      "image: tiny10.pgm\nresolution: 0.5\norigin: [0, 0, 0]\nnegate: 1\n"
      "occupied_thresh: 0.999\nfree_thresh: 0.998\n");
  auto plan = LoadRosMap(path);
  ASSERT_FALSE(plan.has_value());
  EXPECT_NE(plan.error().message.find("no occupied cells"), std::string::npos)
      << plan.error().message;
}

struct RosCase {
  const char* dir;
  const char* yaml;
  int width, height;
  std::int64_t occupied, free, unknown;
};

TEST(LoadRosMapIntegration, SharedMapsMatchTheReadmeCounts) {
  RN_REQUIRE_SHARED_DATA("ros_maps");
  // ../shared/data/ros_maps/README.md, second table (ROS 1 and Nav2 Jazzy agree).
  const RosCase cases[] = {
      {"willow_2010", "willow-2010-02-18-0.10.yaml", 566, 608, 544, 109207, 234377},
      {"pal_office_7th_floor", "map.yaml", 1863, 1885, 46219, 1390794, 2074742},
      {"turtlebot3_world", "map.yaml", 384, 384, 870, 7903, 138683},
      {"nav2_depot", "depot.yaml", 604, 307, 5947, 179481, 0},
      {"nav2_warehouse", "warehouse.yaml", 1006, 1674, 30951, 1422292, 230801},
      {"pal_small_house", "map.yaml", 500, 500, 3442, 63021, 183537},
  };
  for (const auto& c : cases) {
    const auto path = testing::SharedDataDir() / "ros_maps" / c.dir / c.yaml;
    auto plan = LoadFloorPlan(path);
    ASSERT_TRUE(plan.has_value()) << plan.error().message;
    EXPECT_EQ(plan->grid.frame.cols, c.width) << c.dir;
    EXPECT_EQ(plan->grid.frame.rows, c.height) << c.dir;
    const auto counts = CountCells(plan->grid);
    EXPECT_EQ(counts.occupied, c.occupied) << c.dir;
    EXPECT_EQ(counts.free, c.free) << c.dir;
    EXPECT_EQ(counts.unknown, c.unknown) << c.dir;
  }
  auto tb3 = LoadRosMap(testing::SharedDataDir() / "ros_maps/turtlebot3_world/map.yaml");
  ASSERT_TRUE(tb3.has_value());
  EXPECT_EQ(tb3->grid.frame.origin, (Point2{-10.0, -10.0}));
  EXPECT_DOUBLE_EQ(tb3->grid.frame.resolution_m, 0.05);
}

}  // namespace
}  // namespace reasonnavi::preprocess
