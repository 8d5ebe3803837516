// `reasonnavi navigate --record` then `reasonnavi replay` on a small generated house: the replay
// takes the live run's action on every frame (ground-truth masks and depth masks), and a bad
// recording fails with a message naming the file and line.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "test_data.hpp"

namespace reasonnavi {
namespace {

namespace fs = std::filesystem;
using testing::Quote;
using testing::RunReasonnavi;

// A 3-room house in dir/house with its bundle (map "house") and a cached decision for couch.
fs::path MakeHouseBundle(const fs::path& dir) {
  fs::path scene = testing::MakeHouse(dir);
  const fs::path db = scene / "site.db";
  testing::PreprocessHouse(scene, db, "house");
  const auto run =
      RunReasonnavi("reason " + Quote(db) + " --goal couch --model builtin:prior --quiet", dir);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  return scene;
}

// `navigate --goal couch` in dir/nav, recorded into dir/rec; the recording (empty on failure).
fs::path RecordRun(const fs::path& dir, const fs::path& scene) {
  const fs::path rec = dir / "rec";
  const auto run = RunReasonnavi("navigate " + Quote(scene / "site.db") + " --goal couch --scene " +
                                     Quote(scene / "scene.json") + " --out " + Quote(dir / "nav") +
                                     " --record " + Quote(rec),
                                 dir);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  return run.exit_code == 0 ? rec : fs::path();
}

// The action column of a CSV by its header name, in row order.
std::vector<std::string> Column(const fs::path& csv, const std::string& name) {
  const auto rows = testing::ReadCsv(csv);
  std::vector<std::string> out;
  if (rows.empty()) return out;
  std::size_t col = rows[0].size();
  for (std::size_t i = 0; i < rows[0].size(); ++i) {
    if (rows[0][i] == name) col = i;
  }
  for (std::size_t r = 1; r < rows.size(); ++r) {
    out.push_back(col < rows[r].size() ? rows[r][col] : "?");
  }
  return out;
}

TEST(CliReplay, AReplayedRecordingTakesTheSameActionOnEveryFrame) {
  const fs::path dir = ::reasonnavi::testing::ScratchDir("replay");
  const fs::path scene = MakeHouseBundle(dir);
  const fs::path db = scene / "site.db";
  // navigate's steps.csv writes actions as Action's values.
  const std::map<std::string, std::string> names = {
      {"0", "stop"}, {"1", "move_forward"}, {"2", "turn_left"}, {"3", "turn_right"}};
  for (const std::string segmenter : {"gt", "depth"}) {
    const fs::path nav = dir / ("nav_" + segmenter);
    const fs::path rec = dir / ("rec_" + segmenter);
    auto run = RunReasonnavi("navigate " + Quote(db) + " --goal couch --scene " +
                                 Quote(scene / "scene.json") + " --out " + Quote(nav) +
                                 " --segmenter " + segmenter + " --record " + Quote(rec),
                             dir);
    ASSERT_EQ(run.exit_code, 0) << run.output;
    run = RunReasonnavi("replay " + Quote(rec) + " --bundle " + Quote(db) +
                            " --goal couch --segmenter " + segmenter,
                        dir);
    ASSERT_EQ(run.exit_code, 0) << run.output;
    std::vector<std::string> live;
    for (const std::string& a : Column(nav / "steps.csv", "action")) live.push_back(names.at(a));
    const std::vector<std::string> replayed = Column(rec / "replay" / "actions.csv", "action");
    ASSERT_GT(live.size(), 5u) << segmenter;
    EXPECT_EQ(replayed, live) << segmenter;
    const auto summary =
        nlohmann::json::parse(testing::ReadText(rec / "replay" / "replay.json"), nullptr, false);
    EXPECT_EQ(summary["matched"], live.size()) << summary.dump();
    EXPECT_EQ(summary["executor_status"], "reached") << summary.dump();
    EXPECT_TRUE(fs::exists(rec / "replay" / "online_map.png"));
    EXPECT_TRUE(fs::exists(rec / "depth" / "000000.png"));
  }
  // The recording's velocity commands column is filled (continuous control on in replay).
  const auto linear = Column(dir / "rec_gt" / "replay" / "actions.csv", "linear_mps");
  ASSERT_FALSE(linear.empty());
  EXPECT_FALSE(linear.front().empty());
}

// --detector onnx: the recorded RGB frames are re-detected by an ONNX model (boxes masked from
// depth) instead of using the recorded detections; `recorded` stays identical.
TEST(CliReplay, ARecordingReplaysWithAnOnnxDetectorOnItsColourFrames) {
  const fs::path dir = ::reasonnavi::testing::ScratchDir("replay_onnx");
  const fs::path scene = MakeHouseBundle(dir);
  const fs::path db = scene / "site.db";
  const fs::path rec = RecordRun(dir, scene);
  ASSERT_FALSE(rec.empty());
  testing::CliResult run;
  // The tiny generated model of the executor's ONNX tests (tests/data/yolo/make_models.py).
  const fs::path yolo = fs::path(REASONNAVI_TEST_DATA_DIR) / "yolo";
  const fs::path model_file = yolo / "yolo_v8.onnx";
  run = RunReasonnavi("replay " + Quote(rec) + " --bundle " + Quote(db) + " --goal couch --out " +
                          Quote(dir / "onnx") + " --detector onnx:" + Quote(model_file) +
                          " --classes " + Quote(yolo / "classes.txt") + " --detector-input 64",
                      dir);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::vector<std::string> live = Column(dir / "nav" / "steps.csv", "action");
  const std::vector<std::string> replayed = Column(dir / "onnx" / "actions.csv", "action");
  EXPECT_EQ(replayed.size(), live.size());
  EXPECT_TRUE(fs::exists(dir / "onnx" / "online_map.png"));
  auto summary =
      nlohmann::json::parse(testing::ReadText(dir / "onnx" / "replay.json"), nullptr, false);
  EXPECT_EQ(summary["detector"], model_file.string()) << summary.dump();
  EXPECT_EQ(summary["frames"], live.size()) << summary.dump();
  // The detector ran on every frame's colour image: no perception note says it failed.
  for (const std::string& note : Column(dir / "onnx" / "actions.csv", "perception")) {
    EXPECT_EQ(note.find("detector:"), std::string::npos) << note;
  }
  run = RunReasonnavi("replay " + Quote(rec) + " --bundle " + Quote(db) +
                          " --goal couch --detector recorded --out " + Quote(dir / "rec_det"),
                      dir);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  summary =
      nlohmann::json::parse(testing::ReadText(dir / "rec_det" / "replay.json"), nullptr, false);
  EXPECT_EQ(summary["matched"], live.size()) << summary.dump();
  EXPECT_EQ(summary["detector"], "recorded") << summary.dump();
  // A simulated preset has no meaning in a replay; onnx needs its class file.
  run = RunReasonnavi(
      "replay " + Quote(rec) + " --bundle " + Quote(db) + " --goal couch --detector perfect", dir);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("'perfect'"), std::string::npos) << run.output;
  run = RunReasonnavi("replay " + Quote(rec) + " --bundle " + Quote(db) +
                          " --goal couch --detector onnx:" + Quote(model_file),
                      dir);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("--classes"), std::string::npos) << run.output;
}

// navigate's steps.csv has the velocity sent to the base: filled under --control continuous
// (except on the stop step), empty under discrete control.
TEST(CliNavigate, StepsCsvHasTheCommandedVelocityUnderContinuousControl) {
  const fs::path dir = ::reasonnavi::testing::ScratchDir("navigate_velocity");
  const fs::path scene = MakeHouseBundle(dir);
  const fs::path db = scene / "site.db";
  for (const std::string control : {"continuous", "discrete"}) {
    const fs::path out = dir / control;
    const auto run = RunReasonnavi("navigate " + Quote(db) + " --goal couch --scene " +
                                       Quote(scene / "scene.json") + " --out " + Quote(out) +
                                       " --control " + control,
                                   dir);
    ASSERT_EQ(run.exit_code, 0) << run.output;
    const std::vector<std::string> action = Column(out / "steps.csv", "action");
    const std::vector<std::string> linear = Column(out / "steps.csv", "linear_mps");
    const std::vector<std::string> angular = Column(out / "steps.csv", "angular_radps");
    ASSERT_GT(action.size(), 5u) << control;
    ASSERT_EQ(linear.size(), action.size());
    ASSERT_EQ(angular.size(), action.size());
    bool moved = false;
    for (std::size_t i = 0; i < action.size(); ++i) {
      const bool commanded = control == "continuous" && action[i] != "0";
      EXPECT_EQ(!linear[i].empty(), commanded) << control << " row " << i;
      EXPECT_EQ(!angular[i].empty(), commanded) << control << " row " << i;
      if (!commanded) continue;
      const double v = std::stod(linear[i]);
      EXPECT_GE(v, -0.501) << i;  // PathTrackerConfig::max_linear_mps 0.5
      EXPECT_LE(v, 0.501) << i;
      EXPECT_LE(std::abs(std::stod(angular[i])), 1.051) << i;  // max_angular_radps 1.05
      moved = moved || v > 0.05;
    }
    EXPECT_EQ(moved, control == "continuous");
  }
}

TEST(CliReplay, ABadRecordingNamesTheFileAndLine) {
  const fs::path dir = ::reasonnavi::testing::ScratchDir("replay_bad");
  const fs::path scene = MakeHouseBundle(dir);
  const fs::path db = scene / "site.db";
  const fs::path rec = RecordRun(dir, scene);
  ASSERT_FALSE(rec.empty());
  testing::CliResult run;
  // Recording into a used folder is refused.
  run = RunReasonnavi("navigate " + Quote(db) + " --goal couch --scene " +
                          Quote(scene / "scene.json") + " --out " + Quote(dir / "nav2") +
                          " --record " + Quote(rec),
                      dir);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("already holds frames.jsonl"), std::string::npos) << run.output;
  fs::remove(rec / "depth" / "000003.png");
  run = RunReasonnavi("replay " + Quote(rec) + " --bundle " + Quote(db) + " --goal couch", dir);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("frames.jsonl:4"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("000003.png"), std::string::npos) << run.output;
  run = RunReasonnavi(
      "replay " + Quote(rec) + " --bundle " + Quote(db) + " --goal couch" + " --segmenter sam",
      dir);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("'sam'"), std::string::npos) << run.output;
}

}  // namespace
}  // namespace reasonnavi
