#include "reasonnavi/deploy/scene_sites.hpp"

#include <gtest/gtest.h>

#include "deploy_fixtures.hpp"

namespace reasonnavi::deploy {
namespace {

using testing::TwoRoomScene;

TEST(BuildSceneSite, RasterisesAnnotatedRoomsOverFreeCells) {
  const sim::Scene scene = TwoRoomScene();
  Result<SiteMap> site = BuildSceneSite(scene);
  ASSERT_TRUE(site) << ToString(site.error());
  ASSERT_EQ(site->rooms.size(), 2u);
  EXPECT_EQ(site->rooms[0].name, "bedroom");
  EXPECT_EQ(site->rooms[1].type, "kitchen");
  EXPECT_EQ(site->rooms[1].number, 2);
  const GridFrame& f = scene.walls.frame;
  EXPECT_EQ(site->room_labels.at(*f.WorldToCell({1.0, 3.0})), 1);
  EXPECT_EQ(site->room_labels.at(*f.WorldToCell({6.0, 1.0})), 2);
  EXPECT_EQ(site->room_labels.at(*f.WorldToCell({4.1, 0.5})), 0);  // The wall is no room.
  // Free area of the bedroom: (0.2..4.0) x (0.2..3.8) = 3.8 x 3.6 m.
  EXPECT_NEAR(site->rooms[0].area_m2, 3.8 * 3.6, 0.3);
  ASSERT_FALSE(site->nodes.empty());
  for (const NavNode& n : site->nodes) {
    EXPECT_EQ(scene.walls.at(*f.WorldToCell(n.position)), CellState::kFree);
  }
}

TEST(BuildSceneSite, SegmentsRoomsWhenTheSceneHasNoAnnotations) {
  const sim::Scene scene = TwoRoomScene(/*annotated=*/false);
  Result<SiteMap> site = BuildSceneSite(scene);
  ASSERT_TRUE(site) << ToString(site.error());
  ASSERT_GE(site->rooms.size(), 1u);
  for (const Room& room : site->rooms) {
    EXPECT_TRUE(room.name.empty());
    EXPECT_GT(room.area_m2, 0.0);
  }
  EXPECT_FALSE(site->nodes.empty());
}

TEST(BuildSceneSite, FailsWithoutNavigationNodes) {
  sim::Scene scene = TwoRoomScene();
  for (CellState& c : scene.walls.cells) c = CellState::kOccupied;
  Result<SiteMap> site = BuildSceneSite(scene);
  ASSERT_FALSE(site);
  EXPECT_EQ(site.error().code, ErrorCode::kFailedPrecondition);
}

TEST(SceneSites, BuildsEachSceneOnceAndKeysByNameAndFile) {
  SceneSites sites;
  sim::Scene a = TwoRoomScene();
  auto first = sites.ForScene(a);
  auto again = sites.ForScene(a);
  ASSERT_TRUE(first && again);
  EXPECT_EQ(first->get(), again->get());
  sim::Scene b = a;
  b.file = "/elsewhere/scene.json";
  auto other = sites.ForScene(b);
  ASSERT_TRUE(other);
  EXPECT_NE(first->get(), other->get());
}

}  // namespace
}  // namespace reasonnavi::deploy
