// Tests of reasonnavi/preprocess/pipeline.hpp: the whole preprocessing on a tiny synthetic
// two-room floor plan, config validation, and failures carrying their stage.
#include "reasonnavi/preprocess/pipeline.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "two_room_plan.hpp"

namespace reasonnavi::preprocess {
namespace {

TEST(Pipeline, ValidateNamesTheFieldWithItsSection) {
  PreprocessConfig config;
  config.nodes.radius_m = -1;
  auto status = Validate(config);
  ASSERT_FALSE(status.has_value());
  EXPECT_NE(status.error().message.find("nodes"), std::string::npos);
  EXPECT_NE(status.error().message.find("radius_m"), std::string::npos);
  config = {};
  config.render.max_long_side_px = 10;
  EXPECT_NE(Validate(config).error().message.find("max_long_side_px"), std::string::npos);
  config = {};
  config.map_name.clear();
  EXPECT_NE(Validate(config).error().message.find("map_name"), std::string::npos);
  EXPECT_TRUE(Validate(PreprocessConfig{}).has_value());
}

TEST(Pipeline, ParametersJsonListsEveryStage) {
  PreprocessConfig config;
  config.nodes.radius_m = 0.75;
  const std::string json = ParametersJson(config);
  for (const char* key :
       {"\"segmentation\"", "\"method\":\"adaptive\"", "\"graph\"", "\"simplify_tolerance_m\"",
        "\"nodes\"", "\"radius_m\":0.75", "\"wall_padding_m\":0.25", "\"random_seed\":1",
        "\"render\"", "\"min_glyph_px\":14"}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
  }
}

TEST(Pipeline, PreprocessesATwoRoomPlanEndToEnd) {
  PreprocessConfig config;
  config.map_name = "ground";
  Progress progress("preprocess", 4, false);
  auto site = Preprocess(TwoRoomPlan(), config, &progress);
  ASSERT_TRUE(site.has_value()) << ToString(site.error());
  EXPECT_EQ(site->name, "ground");
  EXPECT_EQ(site->rooms.size(), 2u);
  EXPECT_EQ(site->room_labels.rows, 100);
  ASSERT_FALSE(site->nodes.empty());
  std::set<std::int64_t> rooms_with_nodes;
  for (const NavNode& n : site->nodes) {
    ASSERT_TRUE(n.room.valid()) << "node " << n.id.value << " has no room";
    rooms_with_nodes.insert(n.room.value);
  }
  EXPECT_EQ(rooms_with_nodes.size(), 2u);
  ASSERT_EQ(site->renders.size(), 1u + 2u * site->rooms.size());
  EXPECT_EQ(site->renders[0].kind, RenderKind::kRoomsOverview);
  EXPECT_EQ(site->parameters_json, ParametersJson(config));
  EXPECT_EQ(site->provenance.source_path, "synthetic.png");
  EXPECT_FALSE(site->provenance.reasonnavi_version.empty());
  EXPECT_EQ(site->provenance.created_utc.size(), 20u);  // 2026-01-01T00:00:00Z
  bool named = false;
  for (const Room& r : site->rooms) named = named || r.name == "KITCHEN";
  EXPECT_TRUE(named);
}

TEST(Pipeline, DeterministicApartFromTheCreationTime) {
  auto a = Preprocess(TwoRoomPlan());
  auto b = Preprocess(TwoRoomPlan());
  ASSERT_TRUE(a.has_value() && b.has_value());
  EXPECT_EQ(a->room_labels, b->room_labels);
  EXPECT_EQ(a->rooms, b->rooms);
  EXPECT_EQ(a->nodes, b->nodes);
  EXPECT_EQ(a->renders, b->renders);
}

TEST(Pipeline, AllWallPlanFailsNamingTheStage) {
  FloorPlan plan = TwoRoomPlan();
  plan.grid.cells.assign(plan.grid.cells.size(), CellState::kOccupied);
  auto site = Preprocess(std::move(plan));
  ASSERT_FALSE(site.has_value());
  EXPECT_NE(site.error().message.find("segmentation"), std::string::npos);
}

TEST(Pipeline, BadConfigIsRejectedBeforeAnyWork) {
  PreprocessConfig config;
  config.nodes.attempts = 0;
  auto site = Preprocess(TwoRoomPlan(), config);
  ASSERT_FALSE(site.has_value());
  EXPECT_EQ(site.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(site.error().message.find("attempts"), std::string::npos);
}

}  // namespace
}  // namespace reasonnavi::preprocess
