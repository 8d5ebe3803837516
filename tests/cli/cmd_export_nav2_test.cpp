// Runs the README's Nav2 commands with the built `reasonnavi` binary on the sample apartment:
// preprocess, reason with builtin:prior, export --nav2 (and --geojson), then checks the files,
// that GDAL's ogrinfo (Debian gdal-bin, when installed) reads both GeoJSON files in the local
// metric CRS rather than WGS84, and that an unwritable --nav2 directory fails by name.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "cli_run.hpp"
#include "test_data.hpp"

namespace reasonnavi {
namespace {

namespace fs = std::filesystem;
using testing::Quote;
using testing::RunReasonnavi;

const fs::path kApartment =
    testing::TestDataDir().parent_path().parent_path() / "samples" / "apartment" / "apartment.dxf";

// The README's commands, in `dir`.
fs::path ExportApartment(const fs::path& dir) {
  const fs::path db = dir / "site.db";
  auto pre = RunReasonnavi("preprocess " + Quote(kApartment) + " -o " + Quote(db) + " -q", dir);
  EXPECT_EQ(pre.exit_code, 0) << pre.output;
  auto reason = RunReasonnavi(
      "reason " + Quote(db) + " --model builtin:prior --goal bed --goal toilet --quiet", dir);
  EXPECT_EQ(reason.exit_code, 0) << reason.output;
  auto out = RunReasonnavi("export " + Quote(db) + " --nav2 " + Quote(dir / "nav2") +
                               " --geojson " + Quote(dir / "site.geojson"),
                           dir);
  EXPECT_EQ(out.exit_code, 0) << out.output;
  EXPECT_NE(out.output.find("2 of 2 goals as poses"), std::string::npos) << out.output;
  for (const char* file : {"map.yaml", "map.pgm", "route_graph.geojson", "goal_poses.yaml"}) {
    EXPECT_NE(out.output.find((dir / "nav2" / file).string()), std::string::npos) << file;
    EXPECT_TRUE(fs::exists(dir / "nav2" / file)) << file;
  }
  return dir;
}

TEST(CliNav2, ReadmeCommandsWriteTheNav2Files) { ExportApartment(testing::ScratchDir("nav2")); }

TEST(CliNav2, GdalReadsTheGeoJsonInTheLocalMetricCrs) {
  if (std::system("command -v ogrinfo > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "ogrinfo (Debian gdal-bin, in scripts/setup.sh) is not installed";
  }
  const fs::path dir = ExportApartment(testing::ScratchDir("gdal"));
  for (const fs::path& file : {dir / "site.geojson", dir / "nav2" / "route_graph.geojson"}) {
    const fs::path log = dir / (file.stem().string() + ".ogrinfo");
    const int status =
        std::system(("ogrinfo -ro -so -al " + Quote(file) + " > " + Quote(log) + " 2>&1").c_str());
    const std::string info = testing::ReadText(log);
    EXPECT_EQ(status, 0) << info;
    EXPECT_NE(info.find("reasonnavi map frame"), std::string::npos) << info;
    EXPECT_EQ(info.find("WGS 84"), std::string::npos) << info;
  }
}

TEST(CliNav2, UnwritableDirectoryFailsNamingIt) {
  const fs::path dir = testing::ScratchDir("blocked");
  const fs::path db = dir / "site.db";
  ASSERT_EQ(
      RunReasonnavi("preprocess " + Quote(kApartment) + " -o " + Quote(db) + " -q", dir).exit_code,
      0);
  const fs::path blocker = dir / "file";
  std::ofstream(blocker) << "not a directory";
  auto out = RunReasonnavi("export " + Quote(db) + " --nav2 " + Quote(blocker / "nav2"), dir);
  EXPECT_NE(out.exit_code, 0);
  EXPECT_NE(out.output.find((blocker / "nav2").string()), std::string::npos) << out.output;
}

}  // namespace
}  // namespace reasonnavi
