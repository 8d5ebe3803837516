#include "reasonnavi/deploy/candidate_providers.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "deploy_fixtures.hpp"
#include "reasonnavi/cache/decision_store.hpp"
#include "reasonnavi/core/hash.hpp"
#include "test_data.hpp"

namespace reasonnavi::deploy {
namespace {

using testing::EpisodeFixture;
using testing::MakeEpisode;
using testing::Rect;
using testing::TwoRoomScene;

// A second bed in the kitchen, nearer a start in the kitchen than the bedroom's bed.
sim::Scene TwoBedScene() {
  sim::Scene s = TwoRoomScene();
  s.objects.push_back(
      {.id = "bed_2", .category = "bed", .polygon = Rect(6.8, 0.4, 7.6, 1.2), .height_m = 0.6});
  return s;
}

SiteSource SitesOf(const std::shared_ptr<SceneSites>& sites) {
  return [sites](const sim::Scene& s) { return sites->ForScene(s); };
}

bool InKitchen(Point2 p) { return p.x > testing::kWallX1; }

TEST(ParseReasonerSpec, ReadsTheFourSpecsAndRejectsOthersNamingThem) {
  EXPECT_EQ(ParseReasonerSpec("oracle")->kind, ReasonerKind::kOracle);
  EXPECT_EQ(ParseReasonerSpec("builtin:prior")->kind, ReasonerKind::kBuiltinPrior);
  EXPECT_EQ(ParseReasonerSpec("cached")->kind, ReasonerKind::kCached);
  Result<ReasonerSpec> noisy = ParseReasonerSpec("noisy:0.6");
  ASSERT_TRUE(noisy);
  EXPECT_EQ(noisy->kind, ReasonerKind::kNoisy);
  EXPECT_DOUBLE_EQ(noisy->p, 0.6);
  EXPECT_EQ(noisy->text, "noisy:0.6");
  for (const char* bad : {"noisy:1.5", "noisy:", "noisy:x", "gpt"}) {
    Result<ReasonerSpec> spec = ParseReasonerSpec(bad);
    ASSERT_FALSE(spec) << bad;
    EXPECT_EQ(spec.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(spec.error().message.find(bad), std::string::npos);
  }
}

TEST(OracleProvider, RanksTargetInstancesByDistanceFromTheStartAndSeesThem) {
  const sim::Scene scene = TwoBedScene();
  auto fx = MakeEpisode(scene, "bed", {.x = 6.0, .y = 3.0, .yaw = 0.0});
  ASSERT_EQ(fx->episode.targets.size(), 2u);
  OracleProvider oracle(SitesOf(std::make_shared<SceneSites>()));
  auto got = oracle.Candidates(fx->context());
  ASSERT_TRUE(got) << ToString(got.error());
  ASSERT_EQ(got->size(), 2u);
  EXPECT_TRUE(InKitchen((*got)[0].position));  // bed_2 first: it is nearer.
  EXPECT_FALSE(InKitchen((*got)[1].position));
  const double reach_m = 0.75 * fx->success.success_distance_m;
  for (std::size_t i = 0; i < got->size(); ++i) {
    EXPECT_EQ((*got)[i].label, "oracle");
    const int target = InKitchen((*got)[i].position) ? 2 : 0;  // Object index of the bed.
    EXPECT_TRUE(fx->world.SeesObject((*got)[i].position, target, reach_m)) << i;
  }
}

TEST(OracleProvider, InstanceGoalsRankOnlyTheEpisodesOwnTarget) {
  // An image (or text) goal names one bed: the farther one, in the bedroom. The nearer bed of
  // the category must not be offered, by the oracle or by noisy:1.
  auto fx = MakeEpisode(TwoBedScene(), "bed", {.x = 6.0, .y = 3.0, .yaw = 0.0});
  fx->episode.task = sim::TaskKind::kImgNav;
  fx->episode.targets = {0};
  auto sites = std::make_shared<SceneSites>();
  for (const auto& got : {OracleProvider(SitesOf(sites)).Candidates(fx->context()),
                          NoisyProvider(1.0, SitesOf(sites)).Candidates(fx->context())}) {
    ASSERT_TRUE(got) << ToString(got.error());
    ASSERT_FALSE(got->empty());
    EXPECT_FALSE(InKitchen(got->front().position));
    EXPECT_TRUE(
        fx->world.SeesObject(got->front().position, 0, 0.75 * fx->success.success_distance_m));
    for (const executor::GoalCandidate& c : *got) {
      if (c.label.find("fallback") != std::string::npos) continue;           // Other rooms' nodes.
      EXPECT_GT(fx->world.DistanceToObject(c.position, 2), 1.0) << c.label;  // Not at bed_2.
    }
  }
}

TEST(OracleProvider, FailsWithoutTargets) {
  auto fx = MakeEpisode(TwoRoomScene(), "bed", {.x = 6.0, .y = 1.0, .yaw = 0.0});
  fx->episode.targets.clear();
  auto got = OracleProvider(SitesOf(std::make_shared<SceneSites>())).Candidates(fx->context());
  ASSERT_FALSE(got);
  EXPECT_EQ(got.error().code, ErrorCode::kFailedPrecondition);
}

TEST(NoisyProvider, AtOneStartsWithTheOraclesRankingThenOtherRooms) {
  auto fx = MakeEpisode(TwoBedScene(), "bed", {.x = 6.0, .y = 3.0, .yaw = 0.0});
  auto sites = std::make_shared<SceneSites>();
  auto oracle = OracleProvider(SitesOf(sites)).Candidates(fx->context());
  auto noisy = NoisyProvider(1.0, SitesOf(sites)).Candidates(fx->context());
  ASSERT_TRUE(oracle && noisy);
  ASSERT_EQ(oracle->size(), 2u);
  ASSERT_EQ(noisy->size(), 3u);  // Then the one other room as a fall-back.
  for (std::size_t i = 0; i < oracle->size(); ++i) {
    EXPECT_EQ((*noisy)[i].position, (*oracle)[i].position);
    EXPECT_EQ((*noisy)[i].label, "noisy: right room");
  }
  EXPECT_EQ((*noisy)[2].label, "noisy: fallback room 1");  // The start is in the kitchen (2).
}

TEST(NoisyProvider, AtZeroPicksTheWrongRoomFirstThenFallsBackToTheRightOne) {
  auto fx = MakeEpisode(TwoRoomScene(), "bed", {.x = 6.0, .y = 1.0, .yaw = 0.0});
  auto sites = std::make_shared<SceneSites>();
  auto oracle = OracleProvider(SitesOf(sites)).Candidates(fx->context());
  NoisyProvider noisy(0.0, SitesOf(sites));
  auto got = noisy.Candidates(fx->context());
  ASSERT_TRUE(oracle && got) << (got ? "" : ToString(got.error()));
  ASSERT_EQ(got->size(), 2u);
  EXPECT_EQ((*got)[0].label, "noisy: wrong room 2");  // The kitchen: the only other room.
  EXPECT_TRUE(InKitchen((*got)[0].position));
  EXPECT_EQ((*got)[1].label, "noisy: fallback (right room)");
  EXPECT_EQ((*got)[1].position, oracle->front().position);
  // Seeded by the episode: the same episode gets the same answer.
  auto again = noisy.Candidates(fx->context());
  ASSERT_TRUE(again);
  EXPECT_EQ((*again)[0].position, (*got)[0].position);
}

TEST(PriorProvider, UsesItsPlanSourceWithoutABundle) {
  auto fx = MakeEpisode(TwoRoomScene(), "bed", {.x = 6.0, .y = 1.0, .yaw = 0.0});
  PriorProvider prior({}, SitesOf(std::make_shared<SceneSites>()));
  auto got = prior.Candidates(fx->context());
  ASSERT_TRUE(got) << ToString(got.error());
  ASSERT_FALSE(got->empty());
  EXPECT_LE(got->size(), 3u);
  EXPECT_EQ(got->front().label, "builtin:prior");
  EXPECT_FALSE(InKitchen(got->front().position));  // A bed belongs in the bedroom.
  for (std::size_t i = 1; i < got->size(); ++i) {
    EXPECT_EQ((*got)[i].label, "builtin:prior alternative");
  }
}

TEST(PriorProvider, WithoutABundleReasonsOnThePreprocessedPlanNotTheGroundTruth) {
  const sim::Scene scene =
      testing::WrittenHouse(sim::PlanLabels::kNames, reasonnavi::testing::ScratchDir("house"));
  Result<SiteMap> truth = BuildSceneSite(scene);
  ASSERT_TRUE(truth);
  const Pose2 start{
      .x = truth->nodes.front().position.x, .y = truth->nodes.front().position.y, .yaw = 0.0};
  // The ground truth's room names and types scrambled: builtin:prior must not notice.
  sim::Scene scrambled = scene;
  for (sim::SceneRoom& r : scrambled.rooms) {
    r.name = "storage";
    r.type = "";
  }
  const SiteSource sites = SitesOf(std::make_shared<SceneSites>());
  std::vector<Point2> picks[2];
  for (int k = 0; k < 2; ++k) {
    auto fx = MakeEpisode(k == 0 ? scene : scrambled, "bed", start);
    auto prior = MakeCandidateProvider(*ParseReasonerSpec("builtin:prior"), {}, sites);
    auto got = prior->Candidates(fx->context());
    ASSERT_TRUE(got) << ToString(got.error());
    for (const executor::GoalCandidate& c : *got) picks[k].push_back(c.position);
  }
  EXPECT_EQ(picks[0], picks[1]);
  // The bed's room by the plan's labels: its first candidate lies in a room labelled bedroom.
  bool in_bedroom = false;
  for (const sim::SceneRoom& r : scene.rooms) {
    in_bedroom = in_bedroom || (r.type == "bedroom" && Contains(r.polygon, picks[0].front()));
  }
  EXPECT_TRUE(in_bedroom);
}

TEST(DescribeReasoner, SaysWhatEachReasonerSaw) {
  EXPECT_EQ(DescribeReasoner(*ParseReasonerSpec("oracle"), {}, "")->input.rfind("ground truth", 0),
            0u);
  EXPECT_EQ(
      DescribeReasoner(*ParseReasonerSpec("noisy:0.6"), {}, "")->input.rfind("ground truth", 0),
      0u);
  EXPECT_EQ(DescribeReasoner(*ParseReasonerSpec("noisy:0.6"), {}, "")->reasoner, "noisy:0.6");
  const std::vector<sim::Scene> named = {
      testing::WrittenHouse(sim::PlanLabels::kNames, reasonnavi::testing::ScratchDir("names"))};
  const std::vector<sim::Scene> bare = {
      testing::WrittenHouse(sim::PlanLabels::kNone, reasonnavi::testing::ScratchDir("none"))};
  const ReasonerSpec spec = *ParseReasonerSpec("builtin:prior");
  Result<sim::EvalRunLabel> with = DescribeReasoner(spec, named, "");
  ASSERT_TRUE(with) << ToString(with.error());
  EXPECT_EQ(with->input.rfind("plan labels: text on 1 of 1", 0), 0u) << with->input;
  Result<sim::EvalRunLabel> without = DescribeReasoner(spec, bare, "");
  ASSERT_TRUE(without) << ToString(without.error());
  EXPECT_EQ(without->input.rfind("no labels", 0), 0u) << without->input;
  EXPECT_FALSE(DescribeReasoner(spec, {TwoRoomScene()}, "")) << "no plan to read";
}

// An in-memory bundle holding `site` as its only map.
std::shared_ptr<SceneBundle> BundleWith(const SiteMap& site) {
  Result<cache::Bundle> bundle = cache::Bundle::Open(":memory:", cache::OpenMode::kCreate);
  EXPECT_TRUE(bundle) << ToString(bundle.error());
  Result<MapId> map = bundle->PutMap(site);
  EXPECT_TRUE(map) << ToString(map.error());
  Result<std::shared_ptr<SceneBundle>> out = MakeSceneBundle(std::move(*bundle), *map);
  EXPECT_TRUE(out) << ToString(out.error());
  return *out;
}

TEST(PriorProvider, PrefersTheBundlesSite) {
  const sim::Scene scene = TwoRoomScene();
  auto fx = MakeEpisode(scene, "bed", {.x = 1.0, .y = 3.0, .yaw = 0.0});
  // The bundle's site calls the right-hand room the bedroom.
  Result<SiteMap> site = BuildSceneSite(scene);
  ASSERT_TRUE(site);
  std::swap(site->rooms[0].name, site->rooms[1].name);
  std::swap(site->rooms[0].type, site->rooms[1].type);
  const std::shared_ptr<SceneBundle> bundle = BundleWith(*site);
  PriorProvider prior(
      [bundle](const sim::Scene&) -> Result<std::shared_ptr<SceneBundle>> {
        return std::shared_ptr<SceneBundle>(bundle);
      },
      SitesOf(std::make_shared<SceneSites>()));
  auto got = prior.Candidates(fx->context());
  ASSERT_TRUE(got) << ToString(got.error());
  EXPECT_TRUE(InKitchen(got->front().position));
}

class CachedProviderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Result<SiteMap> site = BuildSceneSite(scene_);
    ASSERT_TRUE(site);
    bundle_ = BundleWith(*site);
    auto goal = cache::GoalStore(bundle_->bundle)
                    .PutGoal({.map = bundle_->map, .kind = GoalKind::kObject, .text = "bed"});
    ASSERT_TRUE(goal) << ToString(goal.error());
    goal_ = *goal;
  }

  Status Decide(std::vector<cache::DecisionAlternative> alternatives) {
    cache::DecisionLog store(bundle_->bundle);
    cache::Decision d{.goal = goal_,
                      .strategy = "direct",
                      .room = RoomId{0},
                      .node = NodeId{0},
                      .position = Point2{1.5, 2.5},
                      .alternatives = std::move(alternatives)};
    RN_RETURN_IF_ERROR(store.RecordDecision(d, {}));
    return OkStatus();
  }

  CachedProvider Provider() {
    return CachedProvider(
        [b = bundle_](const sim::Scene&) -> Result<std::shared_ptr<SceneBundle>> { return b; });
  }

  sim::Scene scene_ = TwoRoomScene();
  std::shared_ptr<SceneBundle> bundle_;
  GoalId goal_;
};

TEST_F(CachedProviderTest, ServesTheDecisionThenItsNodeAlternativesInOrder) {
  ASSERT_TRUE(
      Decide({{.node = NodeId{3}, .room = RoomId{0}, .number = 1, .position = Point2{1.0, 3.0}},
              {.room = RoomId{1}},
              {.position = Point2{2.0, 1.0}}}));
  auto fx = MakeEpisode(scene_, "bed", {.x = 6.0, .y = 1.0, .yaw = 0.0});
  auto got = Provider().Candidates(fx->context());
  ASSERT_TRUE(got) << ToString(got.error());
  ASSERT_EQ(got->size(), 3u);
  EXPECT_EQ((*got)[0].label, "cached decision");
  EXPECT_EQ((*got)[0].position, (Point2{1.5, 2.5}));
  EXPECT_EQ((*got)[1].label, "cached alternative node 3");
  EXPECT_EQ((*got)[1].position, (Point2{1.0, 3.0}));
  EXPECT_EQ((*got)[2].label, "cached alternative");  // Room alternatives are skipped.
}

TEST_F(CachedProviderTest, GoalWithoutDecisionIsNotFoundNamingTheGoal) {
  auto fx = MakeEpisode(scene_, "chair", {.x = 1.0, .y = 1.0, .yaw = 0.0});
  auto got = Provider().Candidates(fx->context());
  ASSERT_FALSE(got);
  EXPECT_EQ(got.error().code, ErrorCode::kNotFound);
  EXPECT_NE(got.error().message.find("'chair'"), std::string::npos);
}

// Each kind of goal is found by what it is: a text goal by its description and an image goal
// by its image's hash get their own decisions, not the decision of their category.
TEST_F(CachedProviderTest, TextAndImageGoalsAreFoundByTheirTextAndImageNotTheirCategory) {
  ASSERT_TRUE(Decide({}));  // "bed" at (1.5, 2.5).
  cache::GoalStore goals(bundle_->bundle);
  cache::DecisionLog log(bundle_->bundle);
  const EncodedImage image(40, 7);
  auto text_goal = goals.PutGoal(
      {.map = bundle_->map, .kind = GoalKind::kText, .text = "the bed by the window"});
  auto image_goal =
      goals.PutGoal({.map = bundle_->map, .kind = GoalKind::kImage, .text = "bed", .image = image});
  ASSERT_TRUE(text_goal && image_goal);
  ASSERT_TRUE(log.RecordDecision(
      {.goal = *text_goal, .strategy = "direct", .node = NodeId{1}, .position = Point2{4.0, 1.0}},
      {}));
  ASSERT_TRUE(log.RecordDecision(
      {.goal = *image_goal, .strategy = "direct", .node = NodeId{2}, .position = Point2{5.0, 2.0}},
      {}));
  auto lookup = [&](const GoalSpec& g, bool fallback = false) {
    std::lock_guard<std::mutex> lock(bundle_->mutex);
    return CachedWaypointCandidates(bundle_->bundle, bundle_->map, g,
                                    {.category_fallback = fallback});
  };
  auto text = lookup({.kind = GoalKind::kText, .category = "bed", .text = "the bed by the window"});
  ASSERT_TRUE(text) << ToString(text.error());
  EXPECT_EQ(text->front().position, (Point2{4.0, 1.0}));
  // The image's category hint does not matter: the image is the goal.
  GoalSpec by_image{.kind = GoalKind::kImage, .category = ""};
  by_image.image_png = image;
  auto img = lookup(by_image);
  ASSERT_TRUE(img) << ToString(img.error());
  EXPECT_EQ(img->front().position, (Point2{5.0, 2.0}));
  auto object = lookup({.kind = GoalKind::kObject, .category = "bed"});
  ASSERT_TRUE(object);
  EXPECT_EQ(object->front().position, (Point2{1.5, 2.5}));

  // Unknown text or image: kNotFound naming the goal; its category only when asked for.
  const GoalSpec other_text{.kind = GoalKind::kText, .category = "bed", .text = "a red bed"};
  auto unknown = lookup(other_text);
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().code, ErrorCode::kNotFound);
  EXPECT_NE(unknown.error().message.find("text goal 'a red bed'"), std::string::npos)
      << unknown.error().message;
  EXPECT_NE(unknown.error().message.find("--text \"a red bed\""), std::string::npos)
      << unknown.error().message;
  GoalSpec other_image{.kind = GoalKind::kImage, .category = "bed"};
  other_image.image_png = EncodedImage(40, 8);
  auto unknown_image = lookup(other_image);
  ASSERT_FALSE(unknown_image);
  EXPECT_NE(unknown_image.error().message.find("image goal " +
                                               Sha256Hex(other_image.image_png).substr(0, 12)),
            std::string::npos)
      << unknown_image.error().message;
  auto fallback = lookup(other_text, true);
  ASSERT_TRUE(fallback) << ToString(fallback.error());
  EXPECT_EQ(fallback->front().position, (Point2{1.5, 2.5}));
  EXPECT_EQ(fallback->front().label, "cached decision (category fallback)");
  auto empty = lookup({.kind = GoalKind::kImage, .category = "bed"});
  ASSERT_FALSE(empty);
  EXPECT_EQ(empty.error().code, ErrorCode::kInvalidArgument);
}

TEST_F(CachedProviderTest, SceneWithoutBundleIsNotFound) {
  auto fx = MakeEpisode(scene_, "bed", {.x = 6.0, .y = 1.0, .yaw = 0.0});
  CachedProvider cached([](const sim::Scene&) -> Result<std::shared_ptr<SceneBundle>> {
    return std::shared_ptr<SceneBundle>();
  });
  auto got = cached.Candidates(fx->context());
  ASSERT_FALSE(got);
  EXPECT_EQ(got.error().code, ErrorCode::kNotFound);
  EXPECT_NE(got.error().message.find("two_rooms"), std::string::npos);
}

TEST(MakeCandidateProvider, GivesEachSpecItsProvider) {
  auto sites = SitesOf(std::make_shared<SceneSites>());
  EXPECT_NE(dynamic_cast<OracleProvider*>(
                MakeCandidateProvider(*ParseReasonerSpec("oracle"), {}, sites).get()),
            nullptr);
  EXPECT_NE(dynamic_cast<NoisyProvider*>(
                MakeCandidateProvider(*ParseReasonerSpec("noisy:0.5"), {}, sites).get()),
            nullptr);
  EXPECT_NE(dynamic_cast<PriorProvider*>(
                MakeCandidateProvider(*ParseReasonerSpec("builtin:prior"), {}, sites).get()),
            nullptr);
  EXPECT_NE(dynamic_cast<CachedProvider*>(
                MakeCandidateProvider(*ParseReasonerSpec("cached"), {}, sites).get()),
            nullptr);
}

}  // namespace
}  // namespace reasonnavi::deploy
