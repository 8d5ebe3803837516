// Goals keyed by what they are (issue 13 item 1), through the built `reasonnavi` binary on a
// generated house: `reason --scenes` stores one goal per TextNav description and ImageNav image
// of eval's episodes; `navigate --text/--goal-image` and `eval --reasoner cached` serve each text
// and image goal its own decision, never its category's; unknown text and unreadable images are
// errors naming the goal; `eval --reasoner reason` runs the whole chain in one command.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/cache/decision_store.hpp"
#include "test_data.hpp"

namespace reasonnavi {
namespace {

namespace fs = std::filesystem;
using testing::MakeHouse;
using testing::PreprocessHouse;
using testing::Quote;
using testing::ReadEpisodes;
using testing::RunReasonnavi;
using Row = testing::EpisodeRow;

std::vector<cache::Goal> GoalsOfKind(const fs::path& db, GoalKind kind) {
  auto bundle = cache::Bundle::Open(db, cache::OpenMode::kReadOnly);
  EXPECT_TRUE(bundle.has_value());
  auto goals = cache::GoalStore(*bundle).ListGoals(*bundle->FindMap("house"));
  EXPECT_TRUE(goals.has_value());
  std::vector<cache::Goal> out;
  for (cache::Goal& g : *goals) {
    if (g.kind == kind) out.push_back(std::move(g));
  }
  return out;
}

// Overrides every goal of `kind` to one node that no decision of the bundle points at, so that
// a candidate at that node can only come from the goal's own (overridden) waypoint.
Point2 OverrideAllTo(const fs::path& db, GoalKind kind) {
  auto bundle = cache::Bundle::Open(db, cache::OpenMode::kReadWrite);
  EXPECT_TRUE(bundle.has_value());
  const MapId map = *bundle->FindMap("house");
  const SiteMap site = *bundle->GetMap(map);
  const auto decisions = cache::DecisionLog(*bundle).ListDecisions(map);
  EXPECT_TRUE(decisions.has_value());
  const NavNode* free_node = nullptr;
  for (const NavNode& n : site.nodes) {
    bool used = false;
    for (const cache::Decision& d : decisions ? *decisions : std::vector<cache::Decision>{}) {
      used = used || (d.position && std::hypot(d.position->x - n.position.x,
                                               d.position->y - n.position.y) < 1e-6);
    }
    if (!used && n.room.valid()) {
      free_node = &n;
      break;
    }
  }
  EXPECT_NE(free_node, nullptr);
  if (free_node == nullptr) return {};
  cache::ReviewEdits edits(*bundle);
  const auto goals = cache::GoalStore(*bundle).ListGoals(map);
  EXPECT_TRUE(goals.has_value());
  if (!goals) return free_node->position;
  for (const cache::Goal& g : *goals) {
    if (g.kind != kind) continue;
    EXPECT_TRUE(edits.OverrideNode(g.id, free_node->id, std::nullopt, "test").has_value());
  }
  return free_node->position;
}

// `text` as one shell word.
std::string ShellWord(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

void ExpectAt(const Row& e, Point2 p) {
  ASSERT_FALSE(e.waypoint_x.empty()) << "no waypoint for " << e.goal << ": " << e.error;
  EXPECT_NEAR(std::stod(e.waypoint_x), p.x, 1e-3) << e.goal;
  EXPECT_NEAR(std::stod(e.waypoint_y), p.y, 1e-3) << e.goal;
}

nlohmann::json FirstCandidate(const fs::path& out) {
  const auto episode =
      nlohmann::json::parse(testing::ReadText(out / "episode.json"), nullptr, false);
  EXPECT_TRUE(episode.contains("candidates")) << episode.dump();
  return episode.contains("candidates") ? episode["candidates"][0] : nlohmann::json();
}

class CliGoals : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::reasonnavi::testing::ScratchDir(
        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    scene_ = MakeHouse(dir_);
    db_ = scene_ / "site.db";
    PreprocessHouse(scene_, db_, "house");
    // Every category's object-goal decision, so a text or image goal served its category's
    // decision would have one to get.
    Reason("objnav", 6);
  }
  void Reason(const std::string& task, int episodes) {
    const auto run =
        RunReasonnavi("reason --scenes " + Quote(scene_) + " --task " + task + " --episodes " +
                          std::to_string(episodes) + " --model builtin:prior --quiet",
                      dir_);
    ASSERT_EQ(run.exit_code, 0) << run.output;
  }
  testing::CliResult Eval(const std::string& task, const std::string& out) {
    return RunReasonnavi("eval --scenes " + Quote(scene_) + " --task " + task +
                             " --agent reasonnavi --reasoner cached --episodes 3 --detector "
                             "perfect -q --no-trajectories --out " +
                             Quote(dir_ / out),
                         dir_);
  }
  testing::CliResult Navigate(const std::string& goal_flags, const std::string& out) {
    return RunReasonnavi("navigate " + Quote(db_) + " " + goal_flags + " --scene " +
                             Quote(scene_ / "scene.json") + " --out " + Quote(dir_ / out),
                         dir_);
  }
  fs::path dir_, scene_, db_;
};

TEST_F(CliGoals, TextGoalsGetTheirOwnDecisionInEvalAndNavigate) {
  Reason("textnav", 3);
  const std::vector<cache::Goal> texts = GoalsOfKind(db_, GoalKind::kText);
  ASSERT_GE(texts.size(), 1u) << "reason --scenes --task textnav stores the descriptions";
  for (const cache::Goal& g : texts) EXPECT_NE(g.text.find(' '), std::string::npos) << g.text;
  const Point2 own = OverrideAllTo(db_, GoalKind::kText);

  const auto eval = Eval("textnav", "eval");
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  const std::vector<Row> rows = ReadEpisodes(dir_ / "eval");
  ASSERT_EQ(rows.size(), 3u);
  for (const Row& e : rows) ExpectAt(e, own);

  const std::string text = texts.front().text;
  const auto nav = Navigate("--text " + ShellWord(text), "nav");
  ASSERT_EQ(nav.exit_code, 0) << nav.output;
  const nlohmann::json first = FirstCandidate(dir_ / "nav");
  EXPECT_NEAR(first[0].get<double>(), own.x, 1e-6);
  EXPECT_NEAR(first[1].get<double>(), own.y, 1e-6);
  EXPECT_EQ(first[2].get<std::string>(), "cached override");
  const auto episode = nlohmann::json::parse(testing::ReadText(dir_ / "nav" / "episode.json"));
  EXPECT_EQ(episode["goal_kind"], "text");
  EXPECT_EQ(episode["goal_text"], text);

  // A description with no decision is an error naming it, unless the category is asked for.
  const std::string category = episode["goal"].get<std::string>();
  const auto unknown = Navigate("--goal " + category + " --text 'a purple unicorn'", "unknown");
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("no cached decision for text goal 'a purple unicorn'"),
            std::string::npos)
      << unknown.output;
  EXPECT_FALSE(fs::exists(dir_ / "unknown" / "episode.json"));
  const auto fallback =
      Navigate("--goal " + category + " --text 'a purple unicorn' --category-fallback", "fb");
  ASSERT_EQ(fallback.exit_code, 0) << fallback.output;
  EXPECT_EQ(FirstCandidate(dir_ / "fb")[2].get<std::string>(),
            "cached decision (category fallback)");
  const auto nowhere = Navigate("--text 'a purple unicorn'", "nowhere");
  EXPECT_EQ(nowhere.exit_code, 2) << nowhere.output;
  EXPECT_NE(nowhere.output.find("text goal 'a purple unicorn' describes no object of scene"),
            std::string::npos)
      << nowhere.output;
}

TEST_F(CliGoals, ImageGoalsGetTheirOwnDecisionInEvalAndNavigate) {
  Reason("imgnav", 3);
  const std::vector<cache::Goal> images = GoalsOfKind(db_, GoalKind::kImage);
  ASSERT_GE(images.size(), 1u) << "reason --scenes --task imgnav stores the goal images";
  const Point2 own = OverrideAllTo(db_, GoalKind::kImage);

  const auto eval = Eval("imgnav", "eval");
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  const std::vector<Row> rows = ReadEpisodes(dir_ / "eval");
  ASSERT_EQ(rows.size(), 3u);
  for (const Row& e : rows) ExpectAt(e, own);

  const fs::path png = dir_ / "goal.png";
  {
    std::ofstream out(png, std::ios::binary);
    out.write(reinterpret_cast<const char*>(images.front().image.data()),
              static_cast<std::streamsize>(images.front().image.size()));
  }
  const std::string category = images.front().text;  // reason stores the category hint.
  ASSERT_FALSE(category.empty());
  const auto nav = Navigate("--goal " + category + " --goal-image " + Quote(png), "nav");
  ASSERT_EQ(nav.exit_code, 0) << nav.output;
  const nlohmann::json first = FirstCandidate(dir_ / "nav");
  EXPECT_NEAR(first[0].get<double>(), own.x, 1e-6);
  EXPECT_NEAR(first[1].get<double>(), own.y, 1e-6);

  // An image nobody reasoned about, an unreadable one, and one without a category.
  const fs::path other = dir_ / "other.pgm";
  {
    std::ofstream out(other, std::ios::binary);
    out << "P5\n2 2\n255\n" << std::string(4, '\x7f');
  }
  const auto unknown = Navigate("--goal " + category + " --goal-image " + Quote(other), "unk");
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("no cached decision for image goal "), std::string::npos)
      << unknown.output;
  const fs::path junk = dir_ / "junk.png";
  std::ofstream(junk) << "not an image";
  const auto unreadable = Navigate("--goal " + category + " --goal-image " + Quote(junk), "bad");
  EXPECT_EQ(unreadable.exit_code, 2) << unreadable.output;
  EXPECT_NE(unreadable.output.find("--goal-image"), std::string::npos) << unreadable.output;
  EXPECT_NE(unreadable.output.find(junk.string()), std::string::npos) << unreadable.output;
  const auto missing = Navigate("--goal-image " + Quote(dir_ / "absent.png"), "absent");
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("absent.png"), std::string::npos) << missing.output;
  const auto no_category = Navigate("--goal-image " + Quote(png), "nocat");
  EXPECT_EQ(no_category.exit_code, 2) << no_category.output;
  EXPECT_NE(no_category.output.find("an image goal needs --goal CATEGORY"), std::string::npos)
      << no_category.output;
}

TEST_F(CliGoals, EvalReasonModeReasonsAboutEachEpisodeThenEvaluatesFromTheCache) {
  const auto run = RunReasonnavi("eval --scenes " + Quote(scene_) +
                                     " --task textnav --agent reasonnavi --reasoner reason "
                                     "--model builtin:prior --episodes 3 -q --no-trajectories "
                                     "--out " +
                                     Quote(dir_ / "chain"),
                                 dir_);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("reasoned "), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("textnav reasonnavi: 3 episodes"), std::string::npos) << run.output;
  for (const Row& e : ReadEpisodes(dir_ / "chain")) EXPECT_EQ(e.error, "") << e.goal;
  EXPECT_GE(GoalsOfKind(db_, GoalKind::kText).size(), 1u);

  const auto no_model = RunReasonnavi("eval --scenes " + Quote(scene_) +
                                          " --agent reasonnavi --reasoner reason --episodes 1 -q "
                                          "--out " +
                                          Quote(dir_ / "no_model"),
                                      dir_);
  EXPECT_EQ(no_model.exit_code, 2) << no_model.output;
  EXPECT_NE(no_model.output.find("--reasoner reason needs --model"), std::string::npos)
      << no_model.output;
}

}  // namespace
}  // namespace reasonnavi
