// Runs the built `reasonnavi` binary: preprocess -> inspect -> export on a tiny two-room PNG,
// and bad input (missing file, unwritable output, bad flags) with a clear message, a non-zero
// exit and no bundle left behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "cli_run.hpp"
#include "reasonnavi/preprocess/image_io.hpp"
#include "test_data.hpp"

namespace reasonnavi {
namespace {

namespace fs = std::filesystem;

using CliRun = testing::CliResult;

CliRun RunCli(const std::string& args, const fs::path& dir) {
  return testing::RunReasonnavi(args, dir);
}

// 8 m x 5 m at 0.05 m/px: two rooms and a door; white free, black walls.
fs::path WriteTwoRoomPng(const fs::path& dir) {
  Image image{.width = 160, .height = 100, .channels = 1, .pixels = {}};
  image.pixels.assign(std::size_t{160} * 100, 255);
  for (int r = 0; r < 100; ++r) {
    for (int c = 0; c < 160; ++c) {
      const bool outer = r < 2 || c < 2 || r >= 98 || c >= 158;
      const bool inner = (c == 80 || c == 81) && !(r >= 41 && r < 59);
      if (outer || inner)
        image.pixels[static_cast<std::size_t>(r) * 160 + static_cast<std::size_t>(c)] = 0;
    }
  }
  fs::path path = dir / "two rooms.png";
  EXPECT_TRUE(preprocess::WritePng(path, image).has_value());
  return path;
}

bool NoBundleFiles(const fs::path& dir) {
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".db") != std::string::npos) return false;
  }
  return true;
}

TEST(CliIntegration, PreprocessInspectExportRoundTrip) {
  const fs::path dir = testing::ScratchDir("roundtrip");
  const fs::path png = WriteTwoRoomPng(dir);
  const fs::path db = dir / "site.db";
  CliRun pre = RunCli("preprocess '" + png.string() + "' --resolution 0.05 -o '" + db.string() +
                          "' --map-name ground -q",
                      dir);
  ASSERT_EQ(pre.exit_code, 0) << pre.output;
  EXPECT_NE(pre.output.find("2 rooms"), std::string::npos) << pre.output;
  ASSERT_TRUE(fs::exists(db));

  CliRun inspect = RunCli("inspect '" + db.string() + "' --json", dir);
  ASSERT_EQ(inspect.exit_code, 0) << inspect.output;
  for (const char* key : {"\"name\":\"ground\"", "\"room_count\":2", "\"area_m2\"",
                          "\"radius_m\":0.5", "\"source_sha256\":\"", "\"reasonnavi_version\""}) {
    EXPECT_NE(inspect.output.find(key), std::string::npos) << key << " in " << inspect.output;
  }
  CliRun text = RunCli("inspect '" + db.string() + "'", dir);
  ASSERT_EQ(text.exit_code, 0);
  EXPECT_NE(text.output.find("2 rooms"), std::string::npos) << text.output;

  const fs::path out = dir / "out";
  CliRun exp =
      RunCli("export '" + db.string() + "' --rooms-png '" + (out / "rooms.png").string() +
                 "' --geojson '" + (out / "site.geojson").string() + "' --nodes-csv '" +
                 (out / "nodes.csv").string() + "' --renders '" + (out / "renders").string() + "'",
             dir);
  ASSERT_EQ(exp.exit_code, 0) << exp.output;
  cv::Mat rooms = cv::imread((out / "rooms.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(rooms.empty());
  EXPECT_EQ(rooms.depth(), CV_16U);
  EXPECT_EQ(rooms.rows, 100);
  EXPECT_EQ(rooms.cols, 160);
  double lo = 0, hi = 0;
  cv::minMaxLoc(rooms, &lo, &hi);
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, 2.0);
  EXPECT_TRUE(fs::exists(out / "site.geojson"));
  EXPECT_TRUE(fs::exists(out / "nodes.csv"));
  EXPECT_TRUE(fs::exists(out / "renders" / "overview.png"));
  EXPECT_TRUE(fs::exists(out / "renders" / "room_01.png"));
  EXPECT_TRUE(fs::exists(out / "renders" / "room_02_nodes.png"));

  // A second floor goes into the same bundle; export then needs --map.
  CliRun second = RunCli(
      "preprocess '" + png.string() + "' -o '" + db.string() + "' --map-name first -q --radius 0.7",
      dir);
  ASSERT_EQ(second.exit_code, 0) << second.output;
  CliRun ambiguous =
      RunCli("export '" + db.string() + "' --nodes-csv '" + (out / "n2.csv").string() + "'", dir);
  EXPECT_NE(ambiguous.exit_code, 0);
  EXPECT_NE(ambiguous.output.find("--map"), std::string::npos) << ambiguous.output;
  CliRun chosen = RunCli(
      "export '" + db.string() + "' --map first --nodes-csv '" + (out / "n2.csv").string() + "'",
      dir);
  EXPECT_EQ(chosen.exit_code, 0) << chosen.output;
}

TEST(CliIntegration, MissingInputNamesTheFileAndLeavesNoBundle) {
  const fs::path dir = testing::ScratchDir("missing");
  CliRun run = RunCli(
      "preprocess '" + (dir / "nope.png").string() + "' -o '" + (dir / "site.db").string() + "'",
      dir);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("nope.png"), std::string::npos) << run.output;
  EXPECT_TRUE(NoBundleFiles(dir));
}

TEST(CliIntegration, UnwritableOutputIsReportedBeforeAnyWork) {
  const fs::path dir = testing::ScratchDir("unwritable");
  const fs::path png = WriteTwoRoomPng(dir);
  const fs::path target = dir / "no such dir" / "site.db";
  CliRun run = RunCli("preprocess '" + png.string() + "' -o '" + target.string() + "'", dir);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("no such dir"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir / "no such dir"));
  EXPECT_TRUE(NoBundleFiles(dir));
}

TEST(CliIntegration, BadFlagValuesNameTheFieldAndLeaveNoBundle) {
  const fs::path dir = testing::ScratchDir("badflags");
  const fs::path png = WriteTwoRoomPng(dir);
  const fs::path db = dir / "site.db";
  CliRun radius =
      RunCli("preprocess '" + png.string() + "' -o '" + db.string() + "' --radius -1", dir);
  EXPECT_NE(radius.exit_code, 0);
  EXPECT_NE(radius.output.find("radius"), std::string::npos) << radius.output;
  CliRun units =
      RunCli("preprocess '" + png.string() + "' -o '" + db.string() + "' --units parsec", dir);
  EXPECT_NE(units.exit_code, 0);
  EXPECT_NE(units.output.find("units"), std::string::npos) << units.output;
  CliRun resolution =
      RunCli("preprocess '" + png.string() + "' -o '" + db.string() + "' --resolution abc", dir);
  EXPECT_NE(resolution.exit_code, 0);
  EXPECT_NE(resolution.output.find("resolution"), std::string::npos) << resolution.output;
  EXPECT_TRUE(NoBundleFiles(dir));
  // export without outputs, and of a missing bundle.
  CliRun nothing = RunCli("export '" + db.string() + "'", dir);
  EXPECT_NE(nothing.exit_code, 0);
  EXPECT_NE(nothing.output.find("--rooms-png"), std::string::npos) << nothing.output;
  CliRun missing = RunCli("inspect '" + db.string() + "'", dir);
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.output.find("site.db"), std::string::npos) << missing.output;
  EXPECT_TRUE(NoBundleFiles(dir));
}

TEST(CliIntegration, AnAllWallImageFailsWithoutABundle) {
  const fs::path dir = testing::ScratchDir("allwall");
  Image image{.width = 50, .height = 50, .channels = 1, .pixels = {}};
  image.pixels.assign(2500, 0);
  ASSERT_TRUE(preprocess::WritePng(dir / "wall.png", image).has_value());
  CliRun run = RunCli(
      "preprocess '" + (dir / "wall.png").string() + "' -o '" + (dir / "site.db").string() + "'",
      dir);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("wall.png"), std::string::npos) << run.output;
  EXPECT_TRUE(NoBundleFiles(dir));
}

}  // namespace
}  // namespace reasonnavi
