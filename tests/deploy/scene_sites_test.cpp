#include "reasonnavi/deploy/scene_sites.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include "deploy_fixtures.hpp"
#include "test_data.hpp"

namespace reasonnavi::deploy {
namespace {

using testing::TwoRoomScene;
using testing::WrittenHouse;

std::string Upper(std::string t) {
  for (char& ch : t) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return t;
}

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

TEST(BuildPlanSite, NamesRoomsOnlyFromThePlansText) {
  const sim::Scene none =
      WrittenHouse(sim::PlanLabels::kNone, reasonnavi::testing::ScratchDir("none"));
  Result<SiteMap> bare = BuildPlanSite(none);
  ASSERT_TRUE(bare) << ToString(bare.error());
  EXPECT_GE(bare->rooms.size(), 2u);
  EXPECT_FALSE(bare->nodes.empty());
  EXPECT_EQ(bare->name, none.name);
  for (const Room& room : bare->rooms) {
    EXPECT_EQ(room.name, "") << "no text on the plan, so no names";
    EXPECT_EQ(room.type, "");
  }
  EXPECT_EQ(PlanTextLabels(none).value(), 0);

  const sim::Scene named =
      WrittenHouse(sim::PlanLabels::kNames, reasonnavi::testing::ScratchDir("names"));
  EXPECT_EQ(PlanTextLabels(named).value(), static_cast<int>(named.rooms.size()));
  Result<SiteMap> site = BuildPlanSite(named);
  ASSERT_TRUE(site) << ToString(site.error());
  std::set<std::string> truth;
  for (const sim::SceneRoom& r : named.rooms) truth.insert(Upper(r.name));
  int typed = 0;
  for (const Room& room : site->rooms) {
    // Every name is the plan's text: one room label or several joined by " / ".
    if (!room.name.empty() && room.name.find(" / ") == std::string::npos) {
      EXPECT_TRUE(truth.count(room.name)) << room.name;
    }
    typed += room.type.empty() ? 0 : 1;
  }
  EXPECT_GE(typed, 3) << "kitchen, bedroom, bathroom ... are typed from their labels";
}

TEST(BuildPlanSite, NeedsThePlanFileAndNamesWhatIsMissing) {
  Result<SiteMap> in_code = BuildPlanSite(TwoRoomScene());
  ASSERT_FALSE(in_code);
  EXPECT_EQ(in_code.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_NE(in_code.error().message.find("'two_rooms'"), std::string::npos)
      << in_code.error().message;
  const auto dir = reasonnavi::testing::ScratchDir("house");
  const sim::Scene scene = WrittenHouse(sim::PlanLabels::kNames, dir);
  EXPECT_EQ(ScenePlanPath(scene), dir / "plan.dxf");
  std::filesystem::remove(dir / "plan.dxf");
  Result<SiteMap> gone = BuildPlanSite(scene);
  ASSERT_FALSE(gone);
  EXPECT_NE(gone.error().message.find("plan.dxf"), std::string::npos) << gone.error().message;
  SceneSites sites;
  EXPECT_FALSE(sites.ForPlan(scene)) << "errors are not cached, and reported again";
  EXPECT_FALSE(sites.ForPlan(scene));
}

TEST(SceneSites, PreprocessesEachPlanOnce) {
  const sim::Scene scene =
      WrittenHouse(sim::PlanLabels::kNames, reasonnavi::testing::ScratchDir("house"));
  SceneSites sites;
  auto first = sites.ForPlan(scene);
  auto again = sites.ForPlan(scene);
  ASSERT_TRUE(first && again) << ToString(first.error());
  EXPECT_EQ(first->get(), again->get());
  auto truth = sites.ForScene(scene);
  ASSERT_TRUE(truth);
  EXPECT_NE(first->get(), truth->get());
}

}  // namespace
}  // namespace reasonnavi::deploy
