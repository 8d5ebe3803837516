#include "reasonnavi/preprocess/map_loading.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "loader_common.hpp"
#include "reasonnavi/preprocess/image_io.hpp"
#include "test_data.hpp"

namespace reasonnavi::preprocess {
namespace {

TEST(LoadFloorPlan, DispatchesByExtensionCaseInsensitively) {
  const auto dir = testing::ScratchDir("dispatch");
  std::filesystem::copy_file(testing::TestDataDir() / "three_rooms.dxf", dir / "PLAN.DXF");
  std::filesystem::copy_file(testing::TestDataDir() / "tiny10.pgm", dir / "tiny10.pgm");
  std::filesystem::copy_file(testing::TestDataDir() / "tiny10.yaml", dir / "map.YML");
  std::filesystem::copy_file(testing::TestDataDir() / "two_rooms.png", dir / "plan.png");
  auto dxf = LoadFloorPlan(dir / "PLAN.DXF");
  ASSERT_TRUE(dxf.has_value()) << dxf.error().message;
  EXPECT_EQ(dxf->source_kind, MapSourceKind::kDxf);
  auto ros = LoadFloorPlan(dir / "map.YML");
  ASSERT_TRUE(ros.has_value()) << ros.error().message;
  EXPECT_EQ(ros->source_kind, MapSourceKind::kRosYaml);
  auto png = LoadFloorPlan(dir / "plan.png", {.image = {.resolution_m = 0.1}});
  ASSERT_TRUE(png.has_value()) << png.error().message;
  EXPECT_EQ(png->source_kind, MapSourceKind::kImage);
  EXPECT_DOUBLE_EQ(png->grid.frame.resolution_m, 0.1);
}

TEST(LoadFloorPlan, ErrorsNameTheFile) {
  auto missing = LoadFloorPlan("/nonexistent/site.yaml");
  ASSERT_FALSE(missing.has_value());
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  EXPECT_NE(missing.error().message.find("/nonexistent/site.yaml"), std::string::npos);
  const auto dir = testing::ScratchDir("junk");
  const std::vector<std::uint8_t> junk(64, 0x37);
  ASSERT_TRUE(WriteFileBytes(dir / "plan.tif", junk).has_value());
  auto bad = LoadFloorPlan(dir / "plan.tif");
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().message.find("plan.tif"), std::string::npos) << bad.error().message;
}

TEST(LoadImageMap, ReadsJpgBmpAndPgm) {
  const cv::Mat plan = cv::imread((testing::TestDataDir() / "two_rooms.png").string());
  ASSERT_FALSE(plan.empty());
  const auto dir = testing::ScratchDir("formats");
  for (const char* name : {"plan.bmp", "plan.pgm", "plan.jpg"}) {
    cv::Mat out = plan;
    if (std::string(name) == "plan.pgm") cv::cvtColor(plan, out, cv::COLOR_BGR2GRAY);
    ASSERT_TRUE(cv::imwrite((dir / name).string(), out, {cv::IMWRITE_JPEG_QUALITY, 100}));
    auto loaded = LoadFloorPlan(dir / name, {.image = {.resolution_m = 0.1}});
    ASSERT_TRUE(loaded.has_value()) << name << ": " << loaded.error().message;
    const auto counts = internal::CountCells(loaded->grid);
    // Lossless formats reproduce the PNG's counts; JPEG ringing moves a few cells.
    const bool exact = std::string(name) != "plan.jpg";
    EXPECT_NEAR(static_cast<double>(counts.free), 972.0, exact ? 0.0 : 40.0) << name;
    EXPECT_NEAR(static_cast<double>(counts.unknown), 504.0, exact ? 0.0 : 60.0) << name;
  }
}

TEST(LoadImageMap, HugeHeaderIsRefusedBeforeDecoding) {
  // A PNG whose IHDR claims 200000 x 200000 pixels (40 G pixels) but carries no data.
  std::vector<std::uint8_t> b = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A, 0,   0, 0,    13,
                                 'I',  'H', 'D', 'R', 0,    3,    0x0D, 0x40, 0,   3, 0x0D, 0x40,
                                 8,    2,   0,   0,   0,    0,    0,    0,    0,   0, 0,    0,
                                 0,    'I', 'E', 'N', 'D',  0xAE, 0x42, 0x60, 0x82};
  const auto path = testing::ScratchDir("huge") / "huge.png";
  ASSERT_TRUE(WriteFileBytes(path, b).has_value());
  auto plan = LoadImageMap(path);
  ASSERT_FALSE(plan.has_value());
  EXPECT_EQ(plan.error().code, ErrorCode::kResourceExhausted);
  EXPECT_NE(plan.error().message.find("200000x200000"), std::string::npos) << plan.error().message;
  EXPECT_NE(plan.error().message.find("huge.png"), std::string::npos);
}

}  // namespace
}  // namespace reasonnavi::preprocess
