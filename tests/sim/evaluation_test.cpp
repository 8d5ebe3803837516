// Episodes, metrics and the evaluation runner on generated houses: start distances, metric
// formulas on hand-made trajectories, oracle-path SR, identical results for any --jobs.
#include "reasonnavi/sim/evaluation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "reasonnavi/sim/eval_output.hpp"
#include "reasonnavi/sim/reference_agents.hpp"
#include "reasonnavi/sim/scene_generation.hpp"
#include "sim_fixtures.hpp"
#include "test_data.hpp"

namespace reasonnavi::sim {
namespace {

Scene House(std::uint64_t seed, int rooms) {
  auto h = GenerateHouse({.random_seed = seed, .rooms = rooms});
  EXPECT_TRUE(h.has_value()) << (h ? "" : h.error().message);
  return h->scene;
}

TEST(Metrics, FormulasOnHandMadeValues) {
  EpisodeMetrics m = ComputeMetrics({.success = true, .d0_m = 4.0, .dtg_m = 0.0, .path_m = 5.0});
  EXPECT_DOUBLE_EQ(m.success, 1.0);
  EXPECT_DOUBLE_EQ(m.spl, 0.8);
  EXPECT_DOUBLE_EQ(m.soft_spl, 0.8);
  m = ComputeMetrics({.success = false, .d0_m = 4.0, .dtg_m = 1.0, .path_m = 5.0});
  EXPECT_DOUBLE_EQ(m.spl, 0.0);
  EXPECT_DOUBLE_EQ(m.soft_spl, 0.75 * 4.0 / 5.0);
  EXPECT_DOUBLE_EQ(m.dtg_m, 1.0);
  m = ComputeMetrics(
      {.success = true, .d0_m = 4.0, .dtg_m = 0.0, .path_m = 3.0});  // Shorter than l.
  EXPECT_DOUBLE_EQ(m.spl, 1.0);
  m = ComputeMetrics({.success = false, .d0_m = 2.0, .dtg_m = 6.0, .path_m = 3.0});  // Moved away.
  EXPECT_DOUBLE_EQ(m.soft_spl, 0.0);
}

// An agent that plays a fixed list of actions.
class Scripted final : public Agent {
 public:
  explicit Scripted(std::vector<Action> a) : actions_(std::move(a)) {}
  Status Reset(const GoalSpec&, const Observation&) override { return OkStatus(); }
  Action Act(const Observation&) override {
    return i_ < actions_.size() ? actions_[i_++] : Action::kStop;
  }
  std::string name() const override { return "scripted"; }

 private:
  std::vector<Action> actions_;
  std::size_t i_ = 0;
};

TEST(Metrics, RunEpisodeScoresAHandMadeTrajectory) {
  // Room 10 x 6 m; a chair box at x 6..6.5; start at x 2, facing +x. Success region: within
  // 1 m of the box, so d0 = 6 - 1 - 2 = 3 m (to cell centres, within a cell).
  Scene scene =
      testing::RoomScene(10, 6, -1, {testing::Box("chair_1", "chair", 6.0, 2.75, 6.5, 3.25, 0.9)});
  auto world = World::Build(scene, SimConfig{});
  ASSERT_TRUE(world.has_value());
  Episode ep;
  ep.id = "room/objnav/0";
  ep.targets = {0};
  ep.goal.category = "chair";
  ep.start = {2.0, 3.0, 0.0};
  const SuccessConfig success;
  ep.goal_cells = GoalRegion(*world, ep.targets, success);
  const DistanceField field = world->GeodesicField(ep.goal_cells);
  ep.start_geodesic_m = world->FieldAt(field, ep.start.position());
  EXPECT_NEAR(ep.start_geodesic_m, 3.0, 0.06);
  // 14 forward steps = 3.5 m, then STOP at x = 5.5 (0.5 m from the box): success.
  Scripted good(std::vector<Action>(14, Action::kMoveForward));
  EpisodeResult r = RunEpisode(*world, ep, good, success, field);
  EXPECT_TRUE(r.success);
  EXPECT_NEAR(r.path_length_m, 3.5, 1e-9);
  EXPECT_NEAR(r.spl, ep.start_geodesic_m / 3.5, 1e-9);
  EXPECT_EQ(r.steps, 15);
  EXPECT_EQ(r.trajectory.size(), 16u);
  // Turning in place then stopping: failure, SPL 0, SoftSPL 0, DTG = d0.
  Scripted idle({Action::kTurnLeft, Action::kTurnLeft});
  r = RunEpisode(*world, ep, idle, success, field);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.spl, 0.0);
  EXPECT_NEAR(r.soft_spl, 0.0, 1e-12);
  EXPECT_NEAR(r.dtg_m, ep.start_geodesic_m, 1e-9);
  // Halfway without STOP budget: not a success even if near, SoftSPL counts progress.
  Scripted half(std::vector<Action>(6, Action::kMoveForward));
  r = RunEpisode(*world, ep, half, success, field);
  EXPECT_FALSE(r.success);  // Stopped at x = 3.5, 2.5 m from the box.
  EXPECT_NEAR(r.soft_spl, (1.0 - r.dtg_m / r.d0_m) * r.d0_m / std::max(r.d0_m, 1.5), 1e-9);
  // Collisions add nothing to the path.
  Scene walled =
      testing::RoomScene(10, 6, 5.0, {testing::Box("chair_1", "chair", 3.0, 4.5, 3.5, 5.0, 0.9)});
  auto w2 = World::Build(walled, SimConfig{});
  ASSERT_TRUE(w2.has_value());
  Episode e2 = ep;
  e2.start = {4.7, 3.0, 0.0};
  e2.goal_cells = GoalRegion(*w2, e2.targets, success);
  const DistanceField f2 = w2->GeodesicField(e2.goal_cells);
  Scripted bump(std::vector<Action>(3, Action::kMoveForward));
  r = RunEpisode(*w2, e2, bump, success, f2);
  EXPECT_EQ(r.collisions, 3);
  EXPECT_EQ(r.path_length_m, 0.0);
}

TEST(Metrics, SuccessRadiusDoesNotReachThroughAWall) {
  // A wall slab at x in [5, 5.2] splits the room; a chair stands against its right face. A STOP
  // 0.7 m from the chair but on the left side of the wall is no success, and the goal region
  // (hence d0) holds only cells on the chair's side.
  Scene scene =
      testing::RoomScene(10, 6, 5.0, {testing::Box("chair_1", "chair", 5.2, 2.75, 5.7, 3.25, 0.9)});
  auto world = World::Build(scene, SimConfig{});
  ASSERT_TRUE(world.has_value());
  Episode ep;
  ep.targets = {0};
  const SuccessConfig success;
  ep.goal_cells = GoalRegion(*world, ep.targets, success);
  ASSERT_FALSE(ep.goal_cells.empty());
  for (const Cell& c : ep.goal_cells) EXPECT_GT(world->frame().CellCenter(c).x, 5.2);
  const DistanceField field = world->GeodesicField(ep.goal_cells);
  const EpisodeContext ctx{*world, ep, field, success};
  EXPECT_NEAR(world->DistanceToObject({4.5, 3.0}, 0), 0.7, 1e-9);
  EXPECT_FALSE(ctx.IsSuccess({4.5, 3.0}));
  EXPECT_TRUE(ctx.IsSuccess({6.4, 3.0}));
  EXPECT_FALSE(std::isfinite(world->FieldAt(field, {4.5, 3.0})));  // The two halves do not connect.
}

TEST(Episodes, StartsLieInTheGoalComponentAtOneToThirtyMetres) {
  const Scene scene = House(7, 6);
  auto world = World::Build(scene, SimConfig{});
  ASSERT_TRUE(world.has_value()) << world.error().message;
  for (TaskKind task : {TaskKind::kObjNav, TaskKind::kImgNav, TaskKind::kTextNav}) {
    EpisodeConfig config{.task = task, .count = 12, .random_seed = 3};
    auto eps = GenerateEpisodes(*world, config);
    ASSERT_TRUE(eps.has_value()) << eps.error().message;
    ASSERT_EQ(eps->size(), 12u);
    for (const auto& e : *eps) {
      EXPECT_GE(e.start_geodesic_m, 1.0);
      EXPECT_LE(e.start_geodesic_m, 30.0);
      EXPECT_TRUE(world->IsNavigable(e.start.position()));
      const DistanceField f = world->GeodesicField(e.goal_cells);
      EXPECT_NEAR(world->FieldAt(f, e.start.position()), e.start_geodesic_m, 1e-9);
      ASSERT_FALSE(e.targets.empty());
      if (task == TaskKind::kImgNav) {
        ASSERT_GT(e.goal.image_png.size(), 8u);
        EXPECT_EQ(e.goal.image_png[1], 'P');
        EXPECT_EQ(e.targets.size(), 1u);
      }
      if (task == TaskKind::kTextNav) {
        EXPECT_NE(e.goal.text.find(e.goal.category), std::string::npos) << e.goal.text;
      }
    }
    // Deterministic.
    auto again = GenerateEpisodes(*world, config);
    ASSERT_TRUE(again.has_value());
    for (std::size_t i = 0; i < eps->size(); ++i) {
      EXPECT_EQ((*eps)[i].start, (*again)[i].start);
      EXPECT_EQ((*eps)[i].targets, (*again)[i].targets);
    }
  }
}

TEST(Episodes, TextGoalsMentionRoomAndNeighbours) {
  const Scene scene = House(7, 6);
  auto world = World::Build(scene, SimConfig{});
  ASSERT_TRUE(world.has_value());
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (scene.objects[i].category != "bed") continue;
    const std::string text = DescribeObject(*world, static_cast<int>(i));
    EXPECT_NE(text.find("bed"), std::string::npos);
    EXPECT_NE(text.find("bedroom"), std::string::npos) << text;
    EXPECT_NE(text.find("near the"), std::string::npos) << text;
  }
}

AgentFactory Oracle() {
  return [](const EpisodeContext& c) -> Result<std::unique_ptr<Agent>> {
    return MakeOraclePathAgent(c);
  };
}

TEST(Evaluation, OraclePathSucceedsAlmostAlwaysAndRandomIsTheFloor) {
  const std::vector<Scene> scenes = {House(7, 6), House(11, 4)};
  EvalConfig config;
  config.episodes = 30;
  config.random_seed = 5;
  config.jobs = 2;
  config.sim.detections = false;
  auto oracle = RunEvaluation(scenes, config, Oracle());
  ASSERT_TRUE(oracle.has_value()) << oracle.error().message;
  EXPECT_GE(oracle->summary.success_rate, 0.95);
  EXPECT_GT(oracle->summary.spl, 0.8);
  EXPECT_EQ(oracle->agent, "oracle-path");
  auto random = RunEvaluation(
      scenes, config,
      [](const EpisodeContext& c) -> Result<std::unique_ptr<Agent>> { return MakeRandomAgent(c); });
  ASSERT_TRUE(random.has_value());
  EXPECT_LT(random->summary.spl, oracle->summary.spl);
}

TEST(Evaluation, ResultsAreIdenticalForOneAndTwoJobs) {
  const std::vector<Scene> scenes = {House(7, 6), House(11, 4)};
  EvalConfig config;
  config.episodes = 12;
  config.task = TaskKind::kTextNav;
  config.random_seed = 9;
  auto random_factory = [](const EpisodeContext& c) -> Result<std::unique_ptr<Agent>> {
    return MakeRandomAgent(c);
  };
  config.jobs = 1;
  auto a = RunEvaluation(scenes, config, random_factory);
  config.jobs = 2;
  auto b = RunEvaluation(scenes, config, random_factory);
  ASSERT_TRUE(a.has_value() && b.has_value());
  ASSERT_EQ(a->episodes.size(), b->episodes.size());
  for (std::size_t i = 0; i < a->episodes.size(); ++i) {
    const auto& x = a->episodes[i];
    const auto& y = b->episodes[i];
    EXPECT_EQ(x.episode_id, y.episode_id);
    EXPECT_EQ(x.trajectory, y.trajectory);
    EXPECT_EQ(x.steps, y.steps);
    EXPECT_EQ(x.success, y.success);
    EXPECT_EQ(x.spl, y.spl);
    EXPECT_EQ(x.soft_spl, y.soft_spl);
    EXPECT_EQ(x.dtg_m, y.dtg_m);
  }
}

TEST(Evaluation, WritesSummaryCsvMarkdownAndTrajectories) {
  const std::vector<Scene> scenes = {House(7, 6)};
  EvalConfig config;
  config.episodes = 3;
  config.sim.detections = false;
  auto r = RunEvaluation(scenes, config, Oracle());
  ASSERT_TRUE(r.has_value());
  const auto dir = reasonnavi::testing::ScratchDir("out");
  ASSERT_TRUE(WriteEvalOutputs(*r, scenes, config, dir).has_value());
  EXPECT_TRUE(std::filesystem::exists(dir / "summary.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "results.md"));
  EXPECT_TRUE(std::filesystem::exists(dir / "trajectories" / "objnav_0002.png"));
  std::ifstream csv(dir / "episodes.csv");
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 4);
  std::ifstream md(dir / "results.md");
  std::getline(md, line);
  EXPECT_NE(line.find("ObjectNav SR"), std::string::npos);
}

std::string ReadAll(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(ResultsTable, OneRowPerAgentReasonerAndInputWithTheTasksMerged) {
  const std::vector<Scene> scenes = {House(7, 6)};
  EvalConfig config;
  config.episodes = 2;
  config.sim.detections = false;
  const auto root = reasonnavi::testing::ScratchDir("runs");
  for (TaskKind task : {TaskKind::kObjNav, TaskKind::kTextNav}) {
    config.task = task;
    auto r = RunEvaluation(scenes, config, Oracle());
    ASSERT_TRUE(r.has_value());
    r->agent = "oracle-path";
    ASSERT_TRUE(WriteEvalOutputs(*r, scenes, config, root / "a",
                                 EvalRunLabel{.reasoner = "", .input = "ground truth: path"}, false)
                    .has_value());
    ASSERT_TRUE(WriteEvalOutputs(*r, scenes, config, root / "b",
                                 EvalRunLabel{.reasoner = "x", .input = "no labels: none"}, false)
                    .has_value());
  }
  const std::string one = ReadAll(root / "a" / "results.md");
  EXPECT_EQ(one.substr(0, one.find('\n')).find("| Agent / reasoner | Reasoner saw | ObjectNav SR"),
            0u);
  EXPECT_NE(one.find("| oracle-path | ground truth: path | 100.0 |"), std::string::npos) << one;
  EXPECT_NE(one.find("| - | - |"), std::string::npos) << "ImageNav was not run";
  EXPECT_TRUE(std::filesystem::exists(root / "a" / "results_vs_length.png"));

  ASSERT_TRUE(WriteResultsTable({root / "a", root / "b"}, root / "table.md").has_value());
  const std::string table = ReadAll(root / "table.md");
  EXPECT_NE(table.find("| oracle-path | ground truth: path |"), std::string::npos) << table;
  EXPECT_NE(table.find("| oracle-path / x | no labels: none |"), std::string::npos) << table;
  EXPECT_NE(table.find("objnav 2, textnav 2"), std::string::npos) << table;
  EXPECT_NE(table.find("by episode length"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(root / "table_vs_length.png"));
}

TEST(ResultsTable, RejectsTheSameRowAndTaskTwiceAndUnreadableRuns) {
  const std::vector<Scene> scenes = {House(7, 6)};
  EvalConfig config;
  config.episodes = 1;
  config.sim.detections = false;
  auto r = RunEvaluation(scenes, config, Oracle());
  ASSERT_TRUE(r.has_value());
  const auto root = reasonnavi::testing::ScratchDir("runs");
  for (const char* d : {"a", "b"}) {
    ASSERT_TRUE(WriteEvalOutputs(*r, scenes, config, root / d, false).has_value());
  }
  auto twice = WriteResultsTable({root / "a", root / "b"}, root / "t.md");
  ASSERT_FALSE(twice.has_value());
  EXPECT_EQ(twice.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(twice.error().message.find((root / "a").string()), std::string::npos);
  EXPECT_NE(twice.error().message.find("objnav"), std::string::npos);

  auto missing = WriteResultsTable({root / "nope"}, root / "t.md");
  ASSERT_FALSE(missing.has_value());
  EXPECT_NE(missing.error().message.find("summary.json"), std::string::npos);
  {
    std::ofstream bad(root / "a" / "summary.json", std::ios::trunc);
    bad << "{\"tasks\": {\"objnav\": {\"agent\": \"x\"}}}";
  }
  auto incomplete = WriteResultsTable({root / "a"}, root / "t.md");
  ASSERT_FALSE(incomplete.has_value());
  EXPECT_NE(incomplete.error().message.find("lacks agent, SR, SPL or episodes"), std::string::npos);
  EXPECT_FALSE(WriteResultsTable({}, root / "t.md").has_value());
}

TEST(Evaluation, RejectsBadConfig) {
  EvalConfig config;
  config.jobs = 0;
  auto r = RunEvaluation({House(7, 6)}, config, Oracle());
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("jobs"), std::string::npos);
}

}  // namespace
}  // namespace reasonnavi::sim
