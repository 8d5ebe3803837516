// LoadRosMap on map.yaml files in the shapes real robots and tools write (issue 14 item 5,
// issue 12's duplicate keys): keys map_server does not read are warned about, not refused; a
// duplicated key and anything that changes the map's meaning are refused with the key named.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "loader_common.hpp"
#include "reasonnavi/preprocess/map_loading.hpp"
#include "test_data.hpp"

namespace reasonnavi::preprocess {
namespace {

// `yaml` as map.yaml beside a copy of tiny10.pgm (and as ./map.pgm for `image: ./map.pgm`).
std::filesystem::path WriteYaml(const std::string& yaml, const std::string& name = "shape") {
  const auto dir = testing::ScratchDir(name);
  std::filesystem::copy_file(testing::TestDataDir() / "tiny10.pgm", dir / "tiny10.pgm");
  std::filesystem::copy_file(testing::TestDataDir() / "tiny10.pgm", dir / "map.pgm");
  std::ofstream(dir / "map.yaml", std::ios::binary) << yaml;
  return dir / "map.yaml";
}

// The cells of the reference tiny10.yaml, which every shape below describes the same way.
OccupancyGrid Reference() {
  auto plan = LoadRosMap(testing::TestDataDir() / "tiny10.yaml");
  EXPECT_TRUE(plan.has_value()) << plan.error().message;
  return plan->grid;
}

TEST(RosYamlShapes, WhatRobotsWriteLoadsToTheSameCells) {
  const OccupancyGrid reference = Reference();
  // Each shape is joined with + so that no element is two adjacent literals.
  const std::string kThresh = "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
  const std::vector<std::string> shapes = {
      // ROS 1 map_saver: six decimals, no mode.
      std::string("image: tiny10.pgm\nresolution: 0.500000\n") +
          "origin: [-1.000000, 2.000000, 0.000000]\nnegate: 0\n" + kThresh + "\n",
      // Nav2 map_saver: mode first, integers in the origin.
      "image: tiny10.pgm\nmode: trinary\nresolution: 0.5\norigin: [-1, 2, 0]\nnegate: 0\n" +
          kThresh,
      // Comments after values and on their own lines (as in room_segmentation_real's homes).
      std::string("image: tiny10.pgm\nresolution: 0.5\norigin: [-1.0, 2.0, 0.000000]   ") +
          "#The 2-D pose of the lower-left pixel in the map\n" + kThresh +
          "negate: 0\n# -9.65  2.75 = 12.4\n",
      // ./ relative image path, negate as a bool, Windows line endings.
      std::string("image: ./map.pgm\r\nresolution: 0.5\r\norigin: [-1, 2, 0]\r\n") +
          "negate: false\r\noccupied_thresh: 0.65\r\nfree_thresh: 0.196\r\n",
      // Flow mapping, as some launch tools write it.
      std::string("{image: tiny10.pgm, resolution: 0.5, origin: [-1, 2, 0], negate: 0, ") +
          "occupied_thresh: 0.65, free_thresh: 0.196}\n",
  };
  for (const std::string& yaml : shapes) {
    auto plan = LoadRosMap(WriteYaml(yaml));
    ASSERT_TRUE(plan.has_value()) << yaml << "\n" << plan.error().message;
    EXPECT_EQ(plan->grid, reference) << yaml;
    EXPECT_EQ(plan->notes.find("warning"), std::string::npos) << plan->notes;
  }
}

TEST(RosYamlShapes, KeysMapServerIgnoresAreWarnedAboutByName) {
  const std::string yaml =
      "image: tiny10.pgm\nmap_name: tb3\nresolution: 0.5\norigin: [-1, 2, 0]\nnegate: 0\n"
      "occupied_thresh: 0.65\nfree_thresh: 0.196\nsaved_by: slam_toolbox\n";
  auto plan = LoadRosMap(WriteYaml(yaml));
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  EXPECT_EQ(plan->grid, Reference());
  const std::string& notes = plan->notes;
  EXPECT_NE(notes.find("warning"), std::string::npos) << notes;
  EXPECT_NE(notes.find("map.yaml"), std::string::npos) << notes;
  EXPECT_NE(notes.find("'map_name', 'saved_by'"), std::string::npos) << notes;
}

void ExpectRefused(const std::string& yaml, const std::string& needle) {
  auto plan = LoadRosMap(WriteYaml(yaml, "refused"));
  ASSERT_FALSE(plan.has_value()) << "accepted:\n" << yaml;
  EXPECT_EQ(plan.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(plan.error().message.find(needle), std::string::npos) << plan.error().message;
  EXPECT_NE(plan.error().message.find("map.yaml"), std::string::npos) << plan.error().message;
}

TEST(RosYamlShapes, DuplicateKeysAreRefusedByName) {
  const std::string rest = "origin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n";
  ExpectRefused(
      "image: tiny10.pgm\nresolution: 0.5\n" + rest + "free_thresh: 0.196\nresolution: 0.05\n",
      "key 'resolution' is given more than once");
  ExpectRefused("image: tiny10.pgm\nresolution: 0.5\n" + rest +
                    "free_thresh: 0.196\nmap_name: a\nmap_name: b\n",
                "key 'map_name' is given more than once");
}

TEST(RosYamlShapes, WhatChangesTheMapsMeaningIsStillRefused) {
  const std::string tail = "map_name: tb3\n";  // An ignored key does not hide the real error.
  ExpectRefused(
      "image: tiny10.pgm\nresolution: 0.5\norigin: [0, 0, 0.1]\nnegate: 0\n"
      "occupied_thresh: 0.65\nfree_thresh: 0.196\n" +
          tail,
      "yaw");
  ExpectRefused(
      "image: tiny10.pgm\nresolution: 0.5\norigin: [0, 0, 0]\nnegate: 0\n"
      "occupied_thresh: 0.2\nfree_thresh: 0.6\n" +
          tail,
      "'free_thresh'");
  ExpectRefused(
      "image: tiny10.pgm\nresolution: 0.5\norigin: [0, 0, 0]\nnegate: 0\n"
      "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: fuzzy\n" +
          tail,
      "'mode'");
}

TEST(RosYamlShapesIntegration, RealHomesLoadWithoutWarnings) {
  RN_REQUIRE_SHARED_DATA("room_segmentation_real/homes");
  int loaded = 0;
  for (const auto& entry : std::filesystem::directory_iterator(testing::SharedDataDir() /
                                                               "room_segmentation_real/homes")) {
    if (entry.path().extension() != ".yaml") continue;
    auto plan = LoadRosMap(entry.path());
    ASSERT_TRUE(plan.has_value()) << entry.path() << ": " << plan.error().message;
    EXPECT_EQ(plan->notes.find("warning"), std::string::npos) << plan->notes;
    ++loaded;
  }
  EXPECT_EQ(loaded, 7);
}

}  // namespace
}  // namespace reasonnavi::preprocess
