#include <gtest/gtest.h>

#include <array>
#include <string>

#include "loader_common.hpp"
#include "raster_thresholds.hpp"
#include "reasonnavi/preprocess/image_io.hpp"
#include "reasonnavi/preprocess/map_loading.hpp"
#include "test_data.hpp"

namespace reasonnavi::preprocess {
namespace {

using internal::CountCells;

Image Grey(int w, int h, std::uint8_t fill) {
  Image img{.width = w, .height = h, .channels = 1};
  img.pixels.assign(img.size_bytes(), fill);
  return img;
}

std::filesystem::path WriteScratch(const std::string& dir, const std::string& name,
                                   const Image& img) {
  auto path = testing::ScratchDir(dir) / name;
  EXPECT_TRUE(WritePng(path, img).has_value());
  return path;
}

TEST(LoadImageMap, TwoRoomPlanReadsGreyOutsideAsUnknown) {
  const auto path = testing::TestDataDir() / "two_rooms.png";
  auto plan = LoadImageMap(path, {.resolution_m = 0.1, .origin = {.x = 2.0, .y = -1.0}});
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  const auto counts = CountCells(plan->grid);
  EXPECT_EQ(counts.free, 972);
  EXPECT_EQ(counts.occupied, 324);
  EXPECT_EQ(counts.unknown, 504);
  EXPECT_EQ(plan->grid.frame.rows, 30);
  EXPECT_EQ(plan->grid.frame.cols, 60);
  EXPECT_EQ(plan->grid.at({.row = 10, .col = 10}), CellState::kFree);
  EXPECT_EQ(plan->grid.at({.row = 3, .col = 3}), CellState::kOccupied);
  EXPECT_EQ(plan->grid.at({.row = 0, .col = 0}), CellState::kUnknown);
  EXPECT_EQ(plan->plan_pixel_to_world, plan->grid.frame.ImageToWorldTransform());
  EXPECT_EQ(plan->source_kind, MapSourceKind::kImage);
  EXPECT_NE(plan->notes.find("mid-grey band"), std::string::npos) << plan->notes;
  auto shown = DecodeImage(plan->plan_png);
  ASSERT_TRUE(shown.has_value());
  EXPECT_EQ(shown->channels, 3);
  EXPECT_EQ(shown->width, 60);
  // Lower-left corner of the image is the origin.
  const Point2 ll = plan->plan_pixel_to_world.Apply({0.0, 30.0});
  EXPECT_DOUBLE_EQ(ll.x, 2.0);
  EXPECT_DOUBLE_EQ(ll.y, -1.0);
}

TEST(LoadImageMap, GivenThresholdsOverrideOtsu) {
  // 128 is unknown by default; with free_threshold 100 it becomes free.
  auto plan = LoadImageMap(testing::TestDataDir() / "two_rooms.png",
                           {.resolution_m = 0.1, .free_threshold = 100, .occupied_threshold = 50});
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  EXPECT_EQ(CountCells(plan->grid).unknown, 0);
  EXPECT_EQ(CountCells(plan->grid).free, 972 + 504);
}

TEST(LoadImageMap, NegateSwapsWallsAndFree) {
  Image img = Grey(8, 8, 0);                                                  // Black free space...
  for (int c = 0; c < 8; ++c) img.pixels[static_cast<std::size_t>(c)] = 255;  // ...white wall row.
  const auto path = WriteScratch("neg", "neg.png", img);
  auto plan = LoadImageMap(path, {.negate = true});
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  EXPECT_EQ(CountCells(plan->grid).occupied, 8);
  EXPECT_EQ(CountCells(plan->grid).free, 56);
}

TEST(LoadImageMap, TransparentPixelsAreUnknown) {
  Image img{.width = 4, .height = 4, .channels = 4};
  img.pixels.assign(img.size_bytes(), 255);
  for (int i = 0; i < 4; ++i) {  // Top row: opaque black wall.
    for (int c = 0; c < 3; ++c)
      img.pixels[(4 * static_cast<std::size_t>(i)) + static_cast<std::size_t>(c)] = 0;
  }
  img.pixels[4 * 15 + 3] = 0;  // Last pixel transparent.
  const auto path = WriteScratch("alpha", "a.png", img);
  auto plan = LoadImageMap(path);
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  EXPECT_EQ(CountCells(plan->grid).unknown, 1);
  EXPECT_EQ(CountCells(plan->grid).occupied, 4);
}

TEST(LoadImageMap, AllFreeImageIsRejectedWithReason) {
  const auto path = WriteScratch("allfree", "white.png", Grey(16, 16, 255));
  auto plan = LoadImageMap(path);
  ASSERT_FALSE(plan.has_value());
  EXPECT_EQ(plan.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(plan.error().message.find("no occupied cells"), std::string::npos)
      << plan.error().message;
  EXPECT_NE(plan.error().message.find("white.png"), std::string::npos);
}

TEST(LoadImageMap, AllWallImageIsRejectedWithReason) {
  const auto path = WriteScratch("allwall", "black.png", Grey(16, 16, 0));
  auto plan = LoadImageMap(path);
  ASSERT_FALSE(plan.has_value());
  EXPECT_NE(plan.error().message.find("no free cells"), std::string::npos) << plan.error().message;
}

TEST(LoadImageMap, BadConfigNamesTheField) {
  const auto path = testing::TestDataDir() / "two_rooms.png";
  auto r = LoadImageMap(path, {.resolution_m = -1.0});
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("resolution_m"), std::string::npos);
  r = LoadImageMap(path, {.free_threshold = 40, .occupied_threshold = 90});
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("occupied_threshold"), std::string::npos);
  r = LoadImageMap(path, {.free_threshold = 300});
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("free_threshold"), std::string::npos);
}

TEST(LoadImageMap, MissingEmptyTruncatedAndHugeImagesFailClearly) {
  auto missing = LoadImageMap("/nonexistent/plan.png");
  ASSERT_FALSE(missing.has_value());
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);

  const auto dir = testing::ScratchDir("bad");
  ASSERT_TRUE(WriteFileBytes(dir / "empty.png", {}).has_value());
  auto empty = LoadImageMap(dir / "empty.png");
  ASSERT_FALSE(empty.has_value());
  EXPECT_NE(empty.error().message.find("empty"), std::string::npos);

  auto bytes = ReadFileBytes(testing::TestDataDir() / "two_rooms.png");
  ASSERT_TRUE(bytes.has_value());
  std::vector<std::uint8_t> cut(bytes->begin(), bytes->begin() + 40);
  ASSERT_TRUE(WriteFileBytes(dir / "cut.png", cut).has_value());
  auto truncated = LoadImageMap(dir / "cut.png");
  ASSERT_FALSE(truncated.has_value());
  EXPECT_NE(truncated.error().message.find("truncated"), std::string::npos);
  EXPECT_NE(truncated.error().message.find("cut.png"), std::string::npos);

  auto huge = LoadImageMap(testing::TestDataDir() / "two_rooms.png", {.max_pixels = 1000});
  ASSERT_FALSE(huge.has_value());
  EXPECT_EQ(huge.error().code, ErrorCode::kResourceExhausted);
  EXPECT_NE(huge.error().message.find("60x30"), std::string::npos) << huge.error().message;
}

TEST(RasterThresholds, OtsuSplitsTwoClustersBetweenThem) {
  std::array<std::int64_t, 256> hist{};
  hist[20] = 100;
  hist[230] = 300;
  const int t = internal::OtsuThreshold(hist);
  EXPECT_GE(t, 20);
  EXPECT_LT(t, 230);
  EXPECT_NEAR(t, 125, 2);  // Middle of the tie plateau.
}

TEST(RasterThresholds, MapSaverGreyIsABandButGreyWallsAreNot) {
  std::array<std::int64_t, 256> saver{};
  saver[0] = 870;
  saver[205] = 138683;
  saver[254] = 7903;
  const auto a = internal::ChooseThresholds(saver, std::nullopt, std::nullopt);
  ASSERT_TRUE(a.band_lo.has_value());
  EXPECT_LT(a.occupied, 203);
  EXPECT_GT(a.free, 207);
  EXPECT_LE(a.free, 254);

  std::array<std::int64_t, 256> grey_walls{};  // Grey walls on white, nothing darker.
  grey_walls[100] = 500;
  grey_walls[255] = 5000;
  const auto b = internal::ChooseThresholds(grey_walls, std::nullopt, std::nullopt);
  EXPECT_FALSE(b.band_lo.has_value());
  EXPECT_GE(b.occupied, 100);
  EXPECT_LT(b.free, 255);
}

TEST(LoadImageMapIntegration, RealHomeGridMapsLoad) {
  RN_REQUIRE_SHARED_DATA("floorplans/rrce_real_home_gridmaps");
  const auto dir = testing::SharedDataDir() / "floorplans/rrce_real_home_gridmaps";
  for (int i = 1; i <= 10; ++i) {
    const auto path = dir / (std::to_string(i) + ".png");
    auto plan = LoadImageMap(path);
    ASSERT_TRUE(plan.has_value()) << plan.error().message;
    const auto counts = CountCells(plan->grid);
    EXPECT_GT(counts.free, 1000) << path << " " << plan->notes;
    EXPECT_GT(counts.occupied, 100) << path << " " << plan->notes;
    EXPECT_GT(counts.unknown, 0) << path << " " << plan->notes;
  }
}

}  // namespace
}  // namespace reasonnavi::preprocess
