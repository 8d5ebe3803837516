// scene.json parsing: a valid scene round-trips; unknown fields, polygons outside the map and
// objects inside walls are errors that name them.
#include "reasonnavi/sim/scene.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "sim_fixtures.hpp"
#include "test_data.hpp"

namespace reasonnavi::sim {
namespace {

MapLoader TestLoader() {
  return [](const MapRef& ref) -> Result<OccupancyGrid> {
    if (ref.kind != MapRefKind::kImage)
      return MakeError(ErrorCode::kInvalidArgument, "test loader: image only");
    return testing::RoomGrid(10, 6, 5.0);
  };
}

std::filesystem::path Write(const std::string& name, const std::string& json) {
  const auto dir = reasonnavi::testing::ScratchDir(name);
  std::ofstream(dir / "scene.json") << json;
  return dir / "scene.json";
}

constexpr const char* kValid = R"({"format": "reasonnavi-scene/1",
 "map": {"image": "map.png", "resolution": 0.05, "origin": [0.0, 0.0]},
 "objects": [{"id": "bed_1", "category": "bed", "polygon": [[1, 1], [2.6, 1], [2.6, 3], [1, 3]], "height": 0.6,
              "attributes": {"color": "blue"}, "description": "a blue double bed"}],
 "episodes": [{"task": "objnav", "goal": "bed", "start": [3.0, 4.0, 0.5]}]})";

TEST(SceneJson, LoadsAValidSceneAndRoundTrips) {
  const auto path = Write("valid", kValid);
  auto scene = LoadScene(path, TestLoader());
  ASSERT_TRUE(scene.has_value()) << scene.error().message;
  ASSERT_EQ(scene->objects.size(), 1u);
  EXPECT_EQ(scene->objects[0].attributes.at("color"), "blue");
  EXPECT_EQ(scene->objects[0].height_m, 0.6);
  EXPECT_EQ(scene->map.path, path.parent_path() / "map.png");
  ASSERT_EQ(scene->episodes.size(), 1u);
  EXPECT_EQ(scene->episodes[0].start, (Pose2{3.0, 4.0, 0.5}));
  const auto again = Write("roundtrip", SceneToJson(*scene));
  auto scene2 = LoadScene(again, TestLoader());
  ASSERT_TRUE(scene2.has_value()) << scene2.error().message;
  EXPECT_EQ(scene2->objects, scene->objects);
  EXPECT_EQ(scene2->episodes, scene->episodes);
}

void ExpectError(const std::string& name, const std::string& json, const std::string& needle) {
  const auto path = Write(name, json);
  auto scene = LoadScene(path, TestLoader());
  ASSERT_FALSE(scene.has_value()) << name;
  EXPECT_EQ(scene.error().code, ErrorCode::kInvalidArgument) << scene.error().message;
  EXPECT_NE(scene.error().message.find(needle), std::string::npos) << scene.error().message;
  EXPECT_NE(scene.error().message.find("scene.json"), std::string::npos) << scene.error().message;
}

TEST(SceneJson, UnknownFieldsAreErrorsThatNameThem) {
  std::string j = kValid;
  ExpectError("top", j.replace(j.find("\"map\""), 5, "\"colour\": 1, \"map\""),
              "unknown field 'colour'");
  std::string k = kValid;
  ExpectError("obj", k.replace(k.find("\"height\""), 8, "\"weight\": 3, \"height\""),
              "object 'bed_1': unknown field 'weight'");
  std::string m = kValid;
  ExpectError("map", m.replace(m.find("\"origin\""), 8, "\"yaw\": 0, \"origin\""),
              "map: unknown field 'yaw'");
}

TEST(SceneJson, PolygonOutsideTheMapIsAnError) {
  std::string j = kValid;
  j.replace(j.find("[2.6, 3]"), 8, "[12.6, 3]");
  ExpectError("outside", j, "object 'bed_1': polygon vertex (12.6, 3) lies outside the map");
}

TEST(SceneJson, ObjectInsideAWallIsAnError) {
  std::string j = kValid;
  j.replace(j.find("[[1, 1], [2.6, 1], [2.6, 3], [1, 3]]"), 36,
            "[[5.02, 1], [5.18, 1], [5.18, 3], [5.02, 3]]");
  ExpectError("wall", j, "object 'bed_1': object lies inside a wall");
}

TEST(SceneJson, OtherMistakesAreNamed) {
  ExpectError("format", R"({"format": "other/2", "map": {"image": "m.png", "resolution": 0.05}})",
              "format 'other/2'");
  ExpectError("nomap", R"({"format": "reasonnavi-scene/1"})", "'map'");
  ExpectError("nores", R"({"format": "reasonnavi-scene/1", "map": {"image": "m.png"}})",
              "needs 'resolution'");
  std::string dup = kValid;
  const std::string obj =
      R"({"id": "bed_1", "category": "bed", "polygon": [[3, 1], [4, 1], [4, 2], [3, 2]]})";
  dup.replace(dup.find("bed\"}],"), 7, "bed\"}, " + obj + "],");
  ExpectError("dup", dup, "duplicate object id");
  std::string ep = kValid;
  ep.replace(ep.find("\"goal\": \"bed\""), 13, "\"goal\": \"sofa\"");
  ExpectError("goal", ep, "no object of category 'sofa'");
  ExpectError("syntax", "{\"format\": ", "invalid JSON");
  auto missing = LoadScene("/nonexistent/scene.json", TestLoader());
  ASSERT_FALSE(missing.has_value());
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
}

TEST(SceneJson, LoaderErrorsNameTheMap) {
  const auto path =
      Write("loader", R"({"format": "reasonnavi-scene/1", "map": {"yaml": "map.yaml"}})");
  auto scene = LoadScene(path, TestLoader());
  ASSERT_FALSE(scene.has_value());
  EXPECT_NE(scene.error().message.find("loading map 'map.yaml'"), std::string::npos)
      << scene.error().message;
}

}  // namespace
}  // namespace reasonnavi::sim
