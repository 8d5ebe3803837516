// Tests of reasonnavi/preprocess/export.hpp: GeoJSON structure and ring orientation, the 16-bit
// rooms PNG, the nodes CSV, render file names, and unwritable outputs.
#include "reasonnavi/preprocess/export.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#include "test_data.hpp"

namespace reasonnavi::preprocess {
namespace {

// 4 x 3 m map at 0.5 m: room 1 (left, with a square hole given CCW on purpose), room 2 right.
SiteMap SmallSite() {
  SiteMap site;
  site.name = "tiny \"floor\"";
  site.plan.grid.frame = GridFrame{.rows = 6, .cols = 8, .resolution_m = 0.5, .origin = {1, 2}};
  site.plan.grid.cells.assign(48, CellState::kFree);
  site.room_labels = LabelImage(6, 8, 0);
  for (int r = 1; r < 5; ++r) {
    for (int c = 1; c < 7; ++c) site.room_labels.at(r, c) = c < 4 ? 1 : 2;
  }
  site.rooms = {
      Room{.id = RoomId{0},
           .number = 1,
           .name = "KITCHEN",
           .type = "kitchen",
           .polygon = {.outer = {.vertices = {{1.5, 2.5}, {3, 2.5}, {3, 4.5}, {1.5, 4.5}}},
                       .holes = {{.vertices = {{2, 3}, {2.5, 3}, {2.5, 3.5}, {2, 3.5}}}}},
           .area_m2 = 2.75},
      // Given clockwise: the export must fix the orientation.
      Room{.id = RoomId{1},
           .number = 2,
           .name = "",
           .polygon = {.outer = {.vertices = {{3, 2.5}, {3, 4.5}, {4.5, 4.5}, {4.5, 2.5}}}},
           .area_m2 = 3.0},
  };
  site.nodes = {NavNode{.id = NodeId{0}, .number = 1, .position = {2.25, 3.75}, .room = RoomId{0}},
                NavNode{.id = NodeId{1}, .number = 1, .position = {3.75, 3.25}, .room = RoomId{1}},
                NavNode{.id = NodeId{2}, .number = 1, .position = {4.75, 2.25}, .room = RoomId{}}};
  site.renders = {Render{.kind = RenderKind::kRoomsOverview, .png = {1, 2, 3}},
                  Render{.kind = RenderKind::kRoomCrop, .room = RoomId{1}, .png = {4}},
                  Render{.kind = RenderKind::kRoomNodes, .room = RoomId{1}, .png = {5, 6}}};
  return site;
}

double Signed(const nlohmann::json& ring) {
  double a = 0;
  for (std::size_t i = 0; i + 1 < ring.size(); ++i) {
    a += ring[i][0].get<double>() * ring[i + 1][1].get<double>() -
         ring[i + 1][0].get<double>() * ring[i][1].get<double>();
  }
  return a / 2;
}

TEST(Export, GeoJsonHasRoomPolygonsWithHolesAndNodePoints) {
  const auto doc = nlohmann::json::parse(GeoJsonText(SmallSite()));
  EXPECT_EQ(doc["type"], "FeatureCollection");
  EXPECT_EQ(doc["name"], "tiny \"floor\"");
  const auto& features = doc["features"];
  ASSERT_EQ(features.size(), 5u);
  // Room 1: exterior CCW, hole CW, rings closed.
  const auto& room1 = features[0];
  EXPECT_EQ(room1["type"], "Feature");
  EXPECT_EQ(room1["geometry"]["type"], "Polygon");
  const auto& rings = room1["geometry"]["coordinates"];
  ASSERT_EQ(rings.size(), 2u);
  EXPECT_EQ(rings[0].front(), rings[0].back());
  EXPECT_EQ(rings[0].size(), 5u);
  EXPECT_GT(Signed(rings[0]), 0.0);
  EXPECT_LT(Signed(rings[1]), 0.0);
  EXPECT_NEAR(Signed(rings[0]) + Signed(rings[1]), 2.75, 1e-9);
  EXPECT_EQ(room1["properties"]["number"], 1);
  EXPECT_EQ(room1["properties"]["name"], "KITCHEN");
  EXPECT_DOUBLE_EQ(room1["properties"]["area_m2"].get<double>(), 2.75);
  EXPECT_GT(Signed(features[1]["geometry"]["coordinates"][0]), 0.0);  // Fixed orientation.
  // Nodes: world metres, number and room number (null if none).
  const auto& node = features[2];
  EXPECT_EQ(node["geometry"]["type"], "Point");
  EXPECT_DOUBLE_EQ(node["geometry"]["coordinates"][0].get<double>(), 2.25);
  EXPECT_DOUBLE_EQ(node["geometry"]["coordinates"][1].get<double>(), 3.75);
  EXPECT_EQ(node["properties"]["number"], 1);
  EXPECT_EQ(node["properties"]["room"], 1);
  EXPECT_EQ(features[3]["properties"]["room"], 2);
  EXPECT_TRUE(features[4]["properties"]["room"].is_null());
}

TEST(Export, RoomsPngIsSixteenBitGridSizedWithRoomNumbers) {
  const SiteMap site = SmallSite();
  const auto path = testing::ScratchDir("png") / "sub" / "rooms.png";
  ASSERT_TRUE(WriteRoomsPng(site, path).has_value());
  cv::Mat img = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.depth(), CV_16U);
  EXPECT_EQ(img.channels(), 1);
  EXPECT_EQ(img.rows, 6);
  EXPECT_EQ(img.cols, 8);
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 8; ++c) {
      EXPECT_EQ(img.at<std::uint16_t>(r, c), site.room_labels.at(r, c)) << r << "," << c;
    }
  }
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
}

TEST(Export, RoomsPngRejectsLabelsOfTheWrongSize) {
  SiteMap site = SmallSite();
  site.room_labels = LabelImage(2, 2, 1);
  auto status = WriteRoomsPng(site, testing::ScratchDir("bad") / "rooms.png");
  ASSERT_FALSE(status.has_value());
  EXPECT_EQ(status.error().code, ErrorCode::kInvalidArgument);
}

TEST(Export, NodesCsvHasOneRowPerNode) {
  const auto path = testing::ScratchDir("csv") / "nodes.csv";
  ASSERT_TRUE(WriteNodesCsv(SmallSite(), path).has_value());
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(),
            "id,number,room,x_m,y_m\n"
            "0,1,1,2.2500,3.7500\n"
            "1,1,2,3.7500,3.2500\n"
            "2,1,,4.7500,2.2500\n");
}

TEST(Export, RendersGetReadableNames) {
  const SiteMap site = SmallSite();
  EXPECT_EQ(RenderFileName(site, site.renders[0]), "overview.png");
  EXPECT_EQ(RenderFileName(site, site.renders[1]), "room_02.png");
  EXPECT_EQ(RenderFileName(site, site.renders[2]), "room_02_nodes.png");
  const auto dir = testing::ScratchDir("renders") / "out";
  ASSERT_TRUE(WriteRenders(site, dir).has_value());
  EXPECT_EQ(std::filesystem::file_size(dir / "overview.png"), 3u);
  EXPECT_EQ(std::filesystem::file_size(dir / "room_02_nodes.png"), 2u);
}

TEST(Export, UnwritablePathsArePermissionDeniedNamingThePath) {
  const auto dir = testing::ScratchDir("unwritable");
  const auto blocker = dir / "file";
  std::ofstream(blocker) << "x";
  // A regular file where a directory is needed.
  auto status = WriteGeoJson(SmallSite(), blocker / "site.geojson");
  ASSERT_FALSE(status.has_value());
  EXPECT_EQ(status.error().code, ErrorCode::kPermissionDenied);
  EXPECT_NE(status.error().message.find(blocker.string()), std::string::npos);
  auto renders = WriteRenders(SmallSite(), blocker);
  ASSERT_FALSE(renders.has_value());
  EXPECT_EQ(renders.error().code, ErrorCode::kPermissionDenied);
}

}  // namespace
}  // namespace reasonnavi::preprocess
