// Runs the built `reasonnavi` binary on a small generated house: eval's and navigate's detector
// flags (presets, overrides, bad values), and eval's `--reasoner cached` on a real bundle made
// by preprocess + reason (a goal with a decision, goals without one, a human override, a
// missing bundle), and `builtin:prior` on the bundle's site.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/cache/decision_store.hpp"
#include "reasonnavi/sim/world.hpp"
#include "test_data.hpp"

namespace reasonnavi {
namespace {

namespace fs = std::filesystem;
using testing::EpisodeRow;
using testing::MakeHouse;
using testing::PreprocessHouse;
using testing::Quote;
using testing::ReadEpisodes;
using testing::RunReasonnavi;

nlohmann::json ReadJson(const fs::path& p) {
  return nlohmann::json::parse(testing::ReadText(p), nullptr, false);
}

// The waypoint the bundle serves for `goal` (the library's lookup, read-only).
Point2 BundleWaypoint(const fs::path& db, const std::string& goal) {
  auto bundle = cache::Bundle::Open(db, cache::OpenMode::kReadOnly);
  EXPECT_TRUE(bundle.has_value());
  cache::DecisionLog decision_log(*bundle);
  cache::GoalStore goal_store(*bundle);
  auto map = bundle->FindMap("house");
  EXPECT_TRUE(map.has_value());
  auto id = goal_store.FindGoal(*map, GoalKind::kObject, goal);
  EXPECT_TRUE(id.has_value() && id->has_value());
  auto wp = decision_log.WaypointLookup(*map, **id);
  EXPECT_TRUE(wp.has_value());
  return wp->position;
}

void ExpectWaypoint(const EpisodeRow& e, Point2 p) {
  ASSERT_FALSE(e.waypoint_x.empty()) << "no waypoint for " << e.goal << ": " << e.error;
  EXPECT_NEAR(std::stod(e.waypoint_x), p.x, 1e-3) << e.goal;
  EXPECT_NEAR(std::stod(e.waypoint_y), p.y, 1e-3) << e.goal;
}

TEST(CliEvalIntegration, DetectorPresetsAndOverridesReachTheSummary) {
  const fs::path dir = ::reasonnavi::testing::ScratchDir("detector");
  const fs::path scene = MakeHouse(dir);
  struct Case {
    std::string flags;
    double miss, fp, confusion;
  };
  const sim::DetectorConfig defaults;
  const std::vector<Case> cases = {
      {"--detector perfect", 0.0, 0.0, 0.0},
      {"--detector noisy", 0.10, 0.02, 0.0},
      {"", defaults.miss_rate, defaults.false_positive_rate, defaults.confusion_rate},
      {"--detector default", defaults.miss_rate, defaults.false_positive_rate,
       defaults.confusion_rate},
      {"--detector perfect --miss-rate 0.25 --false-positive-rate 0.5 --confusion-rate 0.125", 0.25,
       0.5, 0.125},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const fs::path out = dir / ("out" + std::to_string(i));
    const auto run =
        RunReasonnavi("eval --scenes " + Quote(scene) +
                          " --agent oracle-path --episodes 1 -q --no-trajectories --out " +
                          Quote(out) + " " + c.flags,
                      dir);
    ASSERT_EQ(run.exit_code, 0) << c.flags << "\n" << run.output;
    const nlohmann::json summary = ReadJson(out / "summary.json");
    ASSERT_TRUE(summary.contains("tasks")) << summary.dump();
    const nlohmann::json& d = summary["tasks"]["objnav"]["detector"];
    ASSERT_TRUE(d.is_object()) << summary.dump();
    EXPECT_DOUBLE_EQ(d["miss_rate"].get<double>(), c.miss) << c.flags;
    EXPECT_DOUBLE_EQ(d["false_positive_rate"].get<double>(), c.fp) << c.flags;
    EXPECT_DOUBLE_EQ(d["confusion_rate"].get<double>(), c.confusion) << c.flags;
    EXPECT_NE(testing::ReadText(out / "results.md").find("; objnav): miss rate"),
              std::string::npos);
  }
}

TEST(CliEvalIntegration, PriorSeesThePlanLabelsAndTheTableMergesRuns) {
  const fs::path dir = ::reasonnavi::testing::ScratchDir("labels");
  std::map<std::string, fs::path> outs;
  for (const char* labels : {"names", "none"}) {
    const fs::path scenes = dir / labels;
    const auto gen = RunReasonnavi("scene generate --seed 3 --rooms 3 --labels " +
                                       std::string(labels) + " -o " + Quote(scenes / "house"),
                                   dir);
    ASSERT_EQ(gen.exit_code, 0) << gen.output;
    outs[labels] = dir / ("out_" + std::string(labels));
    const auto run = RunReasonnavi("eval --scenes " + Quote(scenes) +
                                       " --agent reasonnavi --reasoner builtin:prior --episodes 1 "
                                       "-q --no-trajectories --out " +
                                       Quote(outs[labels]),
                                   dir);
    ASSERT_EQ(run.exit_code, 0) << run.output;
  }
  const nlohmann::json with = ReadJson(outs["names"] / "summary.json");
  EXPECT_EQ(with["tasks"]["objnav"]["reasoner"], "builtin:prior");
  EXPECT_EQ(with["tasks"]["objnav"]["reasoner_input"].get<std::string>().rfind(
                "plan labels: text on 1 of 1", 0),
            0u)
      << with.dump();
  EXPECT_NE(testing::ReadText(outs["none"] / "results.md").find("| no labels: "),
            std::string::npos);
  const auto table = RunReasonnavi("eval --table " + Quote(dir / "t.md") + " " +
                                       Quote(outs["names"]) + " " + Quote(outs["none"]),
                                   dir);
  ASSERT_EQ(table.exit_code, 0) << table.output;
  const std::string md = testing::ReadText(dir / "t.md");
  EXPECT_NE(md.find("| reasonnavi / builtin:prior | plan labels: "), std::string::npos) << md;
  EXPECT_NE(md.find("| reasonnavi / builtin:prior | no labels: "), std::string::npos) << md;
  EXPECT_TRUE(fs::exists(dir / "t_vs_length.png"));
  // The same run twice is one row's task twice: an error naming both folders.
  const auto twice = RunReasonnavi(
      "eval --table " + Quote(dir / "t.md") + " " + Quote(outs["none"]) + " " + Quote(outs["none"]),
      dir);
  EXPECT_NE(twice.exit_code, 0);
  EXPECT_NE(twice.output.find("both give objnav"), std::string::npos) << twice.output;
  const auto stray = RunReasonnavi("eval --scenes " + Quote(dir / "none") + " extra", dir);
  EXPECT_NE(stray.exit_code, 0);
  EXPECT_NE(stray.output.find("unexpected argument 'extra'"), std::string::npos) << stray.output;
  const auto bad = RunReasonnavi("scene generate --labels rooms -o " + Quote(dir / "x"), dir);
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("--labels: plan labels 'rooms' is not one of none, names, all"),
            std::string::npos)
      << bad.output;
}

TEST(CliEvalIntegration, BadDetectorValuesAreErrorsNamingTheFlagAndValue) {
  const fs::path dir = ::reasonnavi::testing::ScratchDir("bad_detector");
  const fs::path scene = MakeHouse(dir);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--miss-rate 1.5", "--miss-rate 1.5"},
      {"--miss-rate -0.1", "--miss-rate -0.1"},
      {"--false-positive-rate -1", "--false-positive-rate -1"},
      {"--confusion-rate abc", "--confusion-rate 'abc'"},
      {"--confusion-rate nan", "--confusion-rate 'nan'"},
      {"--detector bogus", "--detector 'bogus'"},
  };
  for (const auto& [flags, expected] : cases) {
    const fs::path out = dir / "out";
    const auto run =
        RunReasonnavi("eval --scenes " + Quote(scene) +
                          " --agent oracle-path --episodes 1 -q --out " + Quote(out) + " " + flags,
                      dir);
    EXPECT_EQ(run.exit_code, 2) << flags << "\n" << run.output;
    EXPECT_NE(run.output.find(expected), std::string::npos) << flags << "\n" << run.output;
    EXPECT_FALSE(fs::exists(out / "summary.json")) << flags;
  }
}

TEST(CliNavigateIntegration, DetectorFlagsAndTheNoisyDetectorAlias) {
  const fs::path dir = ::reasonnavi::testing::ScratchDir("navigate_detector");
  const fs::path scene = MakeHouse(dir);
  const fs::path db = scene / "site.db";
  PreprocessHouse(scene, db, "house");
  struct Case {
    std::string flags;
    double miss, fp, confusion;
  };
  const sim::DetectorConfig defaults;
  const std::vector<Case> cases = {
      {"", 0.0, 0.0, 0.0},  // navigate's default stays the perfect detector.
      {"--detector noisy", 0.10, 0.02, 0.0},
      {"--noisy-detector", defaults.miss_rate, defaults.false_positive_rate,
       defaults.confusion_rate},
      {"--detector perfect --miss-rate 0.3", 0.3, 0.0, 0.0},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const fs::path out = dir / ("nav" + std::to_string(i));
    const auto run = RunReasonnavi("navigate " + Quote(db) + " --goal couch --scene " +
                                       Quote(scene / "scene.json") + " --reasoner oracle --out " +
                                       Quote(out) + " " + c.flags,
                                   dir);
    ASSERT_EQ(run.exit_code, 0) << c.flags << "\n" << run.output;
    const nlohmann::json episode = ReadJson(out / "episode.json");
    ASSERT_TRUE(episode.contains("detector")) << testing::ReadText(out / "episode.json");
    EXPECT_DOUBLE_EQ(episode["detector"]["miss_rate"].get<double>(), c.miss) << c.flags;
    EXPECT_DOUBLE_EQ(episode["detector"]["false_positive_rate"].get<double>(), c.fp) << c.flags;
    EXPECT_DOUBLE_EQ(episode["detector"]["confusion_rate"].get<double>(), c.confusion) << c.flags;
  }
  const auto bad = RunReasonnavi("navigate " + Quote(db) + " --goal couch --scene " +
                                     Quote(scene / "scene.json") + " --out " + Quote(dir / "bad") +
                                     " --false-positive-rate 30",
                                 dir);
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--false-positive-rate 30"), std::string::npos) << bad.output;
}

// Issue 12 item 7: `--start nan 1 0` reported success with spl -nan and wrote invalid JSON.
TEST(CliNavigateIntegration, ANonFiniteOrUnreachableStartIsRefusedAndNothingIsWritten) {
  const fs::path dir = ::reasonnavi::testing::ScratchDir("navigate_start");
  const fs::path scene = MakeHouse(dir);
  const fs::path db = scene / "site.db";
  PreprocessHouse(scene, db, "house");
  const std::string navigate = "navigate " + Quote(db) + " --goal couch --scene " +
                               Quote(scene / "scene.json") + " --reasoner oracle --out ";
  struct Case {
    std::string start;
    std::string expected;
  };
  for (const Case& c :
       {Case{"nan 1 0", "must be finite"}, Case{"1 inf 0", "must be finite"},
        Case{"1 1 nan", "must be finite"}, Case{"1e6 1e6 0", "off the scene's free floor"}}) {
    const fs::path out = dir / "bad_start";
    const auto run = RunReasonnavi(navigate + Quote(out) + " --start " + c.start, dir);
    EXPECT_EQ(run.exit_code, 2) << c.start << "\n" << run.output;
    EXPECT_NE(run.output.find(c.expected), std::string::npos) << c.start << "\n" << run.output;
    EXPECT_EQ(run.output.find("success"), std::string::npos) << run.output;
    EXPECT_FALSE(fs::exists(out / "episode.json")) << c.start;
  }
  const fs::path out = dir / "good_start";
  const auto run = RunReasonnavi(navigate + Quote(out), dir);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json episode = ReadJson(out / "episode.json");
  ASSERT_TRUE(episode.contains("spl")) << testing::ReadText(out / "episode.json");
  EXPECT_TRUE(episode["spl"].is_number());
}

TEST(CliEvalIntegration, CachedReasonerServesTheBundlePerGoalAndFailsOnlyEpisodesWithout) {
  const fs::path dir = ::reasonnavi::testing::ScratchDir("cached");
  const fs::path scene = MakeHouse(dir);
  const fs::path db = scene / "site.db";
  PreprocessHouse(scene, db, "house");
  const std::string eval = "eval --scenes " + Quote(scene) +
                           " --agent reasonnavi --reasoner cached --episodes 4 --jobs 2 "
                           "--detector perfect -q --no-trajectories --out ";

  // No decisions yet: every episode fails with an agent error naming its goal and the bundle,
  // and the run itself completes.
  {
    const auto run = RunReasonnavi(eval + Quote(dir / "none"), dir);
    ASSERT_EQ(run.exit_code, 0) << run.output;
  }
  const std::vector<EpisodeRow> none = ReadEpisodes(dir / "none");
  ASSERT_EQ(none.size(), 4u);
  std::set<std::string> goals;
  for (const EpisodeRow& e : none) {
    goals.insert(e.goal);
    EXPECT_FALSE(e.success);
    EXPECT_NE(e.error.find("no cached decision for object goal '" + e.goal + "'"),
              std::string::npos)
        << e.error;
    EXPECT_NE(e.error.find("site.db"), std::string::npos) << e.error;
  }
  ASSERT_GE(goals.size(), 2u) << "the seeded episodes should ask for at least two categories";

  // A decision for the first episode's goal, by the real `reason` (builtin:prior).
  const std::string goal = none.front().goal;
  {
    const auto run = RunReasonnavi(
        "reason " + Quote(db) + " --goal " + goal + " --model builtin:prior --quiet", dir);
    ASSERT_EQ(run.exit_code, 0) << run.output;
  }
  const Point2 decided = BundleWaypoint(db, goal);
  {
    const auto run = RunReasonnavi(eval + Quote(dir / "one"), dir);
    ASSERT_EQ(run.exit_code, 0) << run.output;
  }
  const std::vector<EpisodeRow> one = ReadEpisodes(dir / "one");
  ASSERT_EQ(one.size(), 4u);
  for (const EpisodeRow& e : one) {
    if (e.goal == goal) {
      EXPECT_EQ(e.error, "");
      EXPECT_TRUE(e.success) << "cached episode for '" << goal << "' failed";
      ExpectWaypoint(e, decided);
    } else {
      EXPECT_NE(e.error.find("no cached decision for object goal '" + e.goal + "'"),
                std::string::npos)
          << e.error;
    }
  }

  // navigate uses the same lookup: the decision first, then its node alternatives as stored.
  {
    const fs::path out = dir / "navigate";
    const auto run = RunReasonnavi("navigate " + Quote(db) + " --goal " + goal + " --scene " +
                                       Quote(scene / "scene.json") + " --out " + Quote(out),
                                   dir);
    ASSERT_EQ(run.exit_code, 0) << run.output;
    const nlohmann::json candidates = ReadJson(out / "episode.json")["candidates"];
    auto bundle = cache::Bundle::Open(db, cache::OpenMode::kReadOnly);
    ASSERT_TRUE(bundle.has_value());
    cache::DecisionLog decision_log(*bundle);
    const auto decisions = decision_log.ListDecisions(*bundle->FindMap("house"));
    ASSERT_TRUE(decisions.has_value() && decisions->size() == 1u);
    std::vector<Point2> expected{decided};
    for (const cache::DecisionAlternative& a : decisions->front().alternatives) {
      if (a.position) expected.push_back(*a.position);
    }
    ASSERT_GE(expected.size(), 2u) << "builtin:prior stores node alternatives";
    ASSERT_TRUE(candidates.is_array());
    ASSERT_EQ(candidates.size(), expected.size()) << candidates.dump();
    for (std::size_t i = 0; i < expected.size(); ++i) {
      EXPECT_NEAR(candidates[i][0].get<double>(), expected[i].x, 1e-5) << i;
      EXPECT_NEAR(candidates[i][1].get<double>(), expected[i].y, 1e-5) << i;
    }
    EXPECT_EQ(candidates[0][2].get<std::string>(), "cached decision");
    const std::string other = *goals.rbegin() == goal ? *goals.begin() : *goals.rbegin();
    const auto missing =
        RunReasonnavi("navigate " + Quote(db) + " --goal " + other + " --scene " +
                          Quote(scene / "scene.json") + " --out " + Quote(dir / "navigate_missing"),
                      dir);
    EXPECT_EQ(missing.exit_code, 2) << missing.output;
    EXPECT_NE(missing.output.find("no cached decision for object goal '" + other + "'"),
              std::string::npos)
        << missing.output;
  }

  // builtin:prior with the scene's bundle reasons on the bundle's site: the same node as the
  // decision `reason --model builtin:prior` stored.
  {
    const auto run = RunReasonnavi("eval --scenes " + Quote(scene) +
                                       " --agent reasonnavi --reasoner builtin:prior "
                                       "--episodes 4 --jobs 2 -q --no-trajectories --out " +
                                       Quote(dir / "prior"),
                                   dir);
    ASSERT_EQ(run.exit_code, 0) << run.output;
    for (const EpisodeRow& e : ReadEpisodes(dir / "prior")) {
      EXPECT_EQ(e.error, "");
      if (e.goal == goal) ExpectWaypoint(e, decided);
    }
  }

  // A human override takes precedence over the decision (the lookup navigate uses too).
  Point2 overridden;
  {
    auto bundle = cache::Bundle::Open(db, cache::OpenMode::kReadWrite);
    ASSERT_TRUE(bundle.has_value()) << bundle.error().message;
    cache::ReviewEdits review_edits(*bundle);
    cache::GoalStore goal_store(*bundle);
    const MapId map = *bundle->FindMap("house");
    const GoalId goal_id = **goal_store.FindGoal(map, GoalKind::kObject, goal);
    const SiteMap site = *bundle->GetMap(map);
    ASSERT_GE(site.nodes.size(), 2u);
    const NavNode& node = std::hypot(site.nodes[0].position.x - decided.x,
                                     site.nodes[0].position.y - decided.y) > 1e-6
                              ? site.nodes[0]
                              : site.nodes[1];
    ASSERT_TRUE(review_edits.OverrideNode(goal_id, node.id, std::nullopt, "test").has_value());
    overridden = node.position;
  }
  {
    const auto run = RunReasonnavi(eval + Quote(dir / "override"), dir);
    ASSERT_EQ(run.exit_code, 0) << run.output;
  }
  for (const EpisodeRow& e : ReadEpisodes(dir / "override")) {
    if (e.goal == goal) ExpectWaypoint(e, overridden);
  }

  // The same bundle passed with --bundle (map name = scene name).
  fs::copy_file(db, dir / "shared.db");
  {
    const auto run =
        RunReasonnavi(eval + Quote(dir / "shared") + " --bundle " + Quote(dir / "shared.db"), dir);
    ASSERT_EQ(run.exit_code, 0) << run.output;
  }
  for (const EpisodeRow& e : ReadEpisodes(dir / "shared")) {
    if (e.goal == goal) ExpectWaypoint(e, overridden);
  }
}

TEST(CliEvalIntegration, CachedReasonerWithoutABundleNamesTheSceneAndThePathsTried) {
  const fs::path dir = ::reasonnavi::testing::ScratchDir("cached_missing");
  const fs::path scene = MakeHouse(dir);
  const std::string eval = "eval --scenes " + Quote(scene) +
                           " --agent reasonnavi --reasoner cached --episodes 2 -q --out " +
                           Quote(dir / "out");
  {
    const auto run = RunReasonnavi(eval, dir);
    EXPECT_EQ(run.exit_code, 2) << run.output;
    EXPECT_NE(run.output.find("scene 'house'"), std::string::npos) << run.output;
    EXPECT_NE(run.output.find((scene / "site.db").string()), std::string::npos) << run.output;
  }
  {
    const auto run = RunReasonnavi(eval + " --bundle " + Quote(dir / "missing.db"), dir);
    EXPECT_EQ(run.exit_code, 2) << run.output;
    EXPECT_NE(run.output.find("missing.db"), std::string::npos) << run.output;
    EXPECT_NE(run.output.find("house"), std::string::npos) << run.output;
  }
  {
    // A shared bundle is matched by map name: a map named otherwise does not serve the scene.
    PreprocessHouse(scene, dir / "other.db", "elsewhere");
    const auto run = RunReasonnavi(eval + " --bundle " + Quote(dir / "other.db"), dir);
    EXPECT_EQ(run.exit_code, 2) << run.output;
    EXPECT_NE(run.output.find("scene 'house'"), std::string::npos) << run.output;
    EXPECT_NE(run.output.find("elsewhere"), std::string::npos) << run.output;
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
}

}  // namespace
}  // namespace reasonnavi
