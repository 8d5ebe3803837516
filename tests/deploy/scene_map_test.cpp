#include "reasonnavi/deploy/scene_map.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "test_data.hpp"

namespace reasonnavi::deploy {
namespace {

namespace fs = std::filesystem;

// A 4 x 3 ROS map: trinary PGM (0 = occupied, 254 = free, 205 = unknown) and its YAML.
fs::path WriteRosMap(const fs::path& dir) {
  fs::create_directories(dir);
  const unsigned char pixels[3][4] = {
      {0, 0, 0, 0}, {0, 254, 205, 0}, {0, 254, 254, 0}};  // Row 0 is the top.
  std::ofstream pgm(dir / "map.pgm", std::ios::binary);
  pgm << "P5\n4 3\n255\n";
  pgm.write(reinterpret_cast<const char*>(pixels), sizeof(pixels));
  pgm.close();
  std::ofstream yaml(dir / "map.yaml");
  yaml << "image: map.pgm\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
          "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
  return dir / "map.yaml";
}

sim::MapRef YamlRef(const fs::path& yaml) {
  return {.kind = sim::MapRefKind::kYaml, .path = yaml, .relative_path = "map.yaml"};
}

TEST(LoadSceneMap, UnknownCellsAreWallsForScenes) {
  const fs::path yaml = WriteRosMap(::reasonnavi::testing::ScratchDir("deploy_scene_map_walls"));
  Result<OccupancyGrid> grid = LoadSceneMap(YamlRef(yaml));
  ASSERT_TRUE(grid) << ToString(grid.error());
  ASSERT_EQ(grid->frame.rows, 3);
  EXPECT_EQ(grid->at({1, 2}), CellState::kOccupied);  // Was unknown.
  EXPECT_EQ(grid->at({1, 1}), CellState::kFree);
  EXPECT_EQ(grid->at({0, 0}), CellState::kOccupied);
  // The loader sim::LoadScene gets does the same.
  Result<OccupancyGrid> via_loader = SceneMapLoader()(YamlRef(yaml));
  ASSERT_TRUE(via_loader);
  EXPECT_EQ(via_loader->cells, grid->cells);
}

TEST(LoadSceneMap, KeepsUnknownCellsWhenAsked) {
  const fs::path yaml = WriteRosMap(::reasonnavi::testing::ScratchDir("deploy_scene_map_keep"));
  Result<OccupancyGrid> grid = LoadSceneMap(YamlRef(yaml), UnknownCells::kKeep);
  ASSERT_TRUE(grid) << ToString(grid.error());
  EXPECT_EQ(grid->at({1, 2}), CellState::kUnknown);
  EXPECT_EQ(grid->at({1, 1}), CellState::kFree);
}

TEST(LoadSceneMap, RejectsAFileOfAnotherKindAndNamesIt) {
  const fs::path yaml = WriteRosMap(::reasonnavi::testing::ScratchDir("deploy_scene_map_kind"));
  sim::MapRef ref = YamlRef(yaml);
  ref.kind = sim::MapRefKind::kImage;
  Result<OccupancyGrid> grid = LoadSceneMap(ref);
  ASSERT_FALSE(grid);
  EXPECT_EQ(grid.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(grid.error().message.find("map.yaml"), std::string::npos);
}

TEST(LoadSceneMap, MissingFileIsNotFound) {
  const fs::path dir = ::reasonnavi::testing::ScratchDir("deploy_scene_map_missing");
  Result<OccupancyGrid> grid = LoadSceneMap(YamlRef(dir / "absent.yaml"));
  ASSERT_FALSE(grid);
  EXPECT_EQ(grid.error().code, ErrorCode::kNotFound);
}

}  // namespace
}  // namespace reasonnavi::deploy
