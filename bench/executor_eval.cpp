// The issue-5 measurement program: ObjectNav figures of the reasonnavi agent (executor +
// eval reasoners) in the evaluation world, on procedural houses and on furnished real maps.
//
//   build/bench/reasonnavi_bench_executor_eval --out /tmp/exec_eval [--episodes N] [--houses K]
//       [--data DIR] [--jobs J] [--control discrete|continuous] [--configs NAME,...]
//
// Scenes: K houses from sim::GenerateHouse (seeds 1..K, 5..8 rooms), plus real maps furnished
// with sim::FurnishMap: two IPA room-segmentation maps with their ground-truth rooms as room
// labels (lab_ipa, Freiburg52_scan) and the ROS map pal_small_house (rooms from the built-in
// room finder). The data dir is --data, else $REASONNAVI_DATA_DIR, else ../shared/data beside
// the checkout; without it the run says so on stderr and uses the houses only.
//
// Configurations, all on the same episodes (one EvalConfig seed): oracle-path (reference);
// reasonnavi `oracle` with a perfect detector; `oracle` with a noisy one (10% misses, 0.02
// false positives per frame, no confusion); `noisy:P` for P in {0.4, 0.6, 0.8, 1.0} (perfect
// detector), with the next-candidate fall-back and in paper mode (without it, so SR tracks P);
// `oracle` with both detectors again, masks from the depth-mode segmenter (issue 15).
// Each is summarised for houses, real maps and both (SR, SPL, SoftSPL, DTG, steps,
// collisions, SPL ratio against oracle-path).
//
// Writes into --out: summary.json, sr_vs_p.csv, sr_vs_p.png, failures.md (every failed
// reasonnavi `oracle` episode: executor status and message, steps, DTG, trajectory PNG),
// spl_losses.md (per-episode SPL lost against oracle-path by cause, and the error of the stop's
// distance estimate against the true target footprint) and one sub-folder per configuration
// from sim::WriteEvalOutputs. --control continuous runs every reasonnavi configuration with
// velocity commands (executor/path_tracker.hpp, held for the sim's control period by
// Simulator::StepVelocity); oracle-path stays discrete (the reference). --configs keeps only
// the named configurations besides oracle-path and oracle (the SR-vs-P outputs need the noisy
// ones). Prints a table on stdout and one
// progress line per configuration on stderr. No timing here (bench/executor_step.cpp does it).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "reasonnavi/deploy/agent_factory.hpp"
#include "reasonnavi/preprocess/map_loading.hpp"
#include "reasonnavi/sim/evaluation.hpp"
#include "reasonnavi/sim/reference_agents.hpp"
#include "reasonnavi/sim/scene_generation.hpp"

namespace {

using namespace reasonnavi;
namespace fs = std::filesystem;
using Json = nlohmann::json;

struct Options {
  std::string out;
  int episodes = 108;  // Total over all scenes (episode i goes to scene i % S).
  int houses = 6;
  std::string data;
  int jobs = 2;
  std::string control = "discrete";
  ControlMode control_mode = ControlMode::kDiscrete;
  std::vector<std::string> configs;  // Empty: all.
};

// ------------------------------------------------------------------------------- scenes

// The real maps used: IPA maps with ground-truth rooms, and ROS maps (rooms found by FurnishMap).
const std::vector<std::string> kIpaMaps = {"lab_ipa", "Freiburg52_scan"};
const std::vector<std::pair<std::string, std::string>> kRosMaps = {{"pal_small_house", "map.yaml"}};

struct SceneSet {
  std::vector<sim::Scene> scenes;  // Houses first, then real maps.
  int houses = 0;
  std::vector<std::string> real_maps;  // Names of the real maps used.
  bool real_absent = false;            // The data dir was missing.
  // The scenes' sites, built once and shared by every configuration's factory.
  std::shared_ptr<deploy::SceneSites> sites = std::make_shared<deploy::SceneSites>();
};

fs::path DataDir(const std::string& flag) {
  if (!flag.empty()) return flag;
  if (const char* env = std::getenv("REASONNAVI_DATA_DIR"); env != nullptr && *env != '\0')
    return env;
  return REASONNAVI_DEFAULT_SHARED_DATA_DIR;
}

Result<sim::Scene> House(std::uint64_t seed) {
  sim::HouseConfig config{.random_seed = seed, .rooms = 5 + static_cast<int>((seed - 1) % 4)};
  RN_ASSIGN_OR_RETURN(sim::GeneratedScene house, sim::GenerateHouse(config));
  return std::move(house.scene);
}

// IPA ground truth: 8-connected regions of pixels > 250 with more than 100 px are rooms
// (room_segmentation/README.md). Pixel (row, col) is grid cell (row, col).
Result<LabelImage> IpaRoomLabels(const fs::path& gt_png) {
  const cv::Mat gt = cv::imread(gt_png.string(), cv::IMREAD_GRAYSCALE);
  if (gt.empty())
    return MakeError(ErrorCode::kNotFound, gt_png.string(), ": cannot read the ground truth");
  cv::Mat components, stats, centroids;
  const int n = cv::connectedComponentsWithStats(gt > 250, components, stats, centroids, 8, CV_32S);
  std::vector<int> room_of(static_cast<std::size_t>(n), 0);
  int rooms = 0;
  for (int k = 1; k < n; ++k) {
    if (stats.at<int>(k, cv::CC_STAT_AREA) > 100) room_of[static_cast<std::size_t>(k)] = ++rooms;
  }
  LabelImage labels(gt.rows, gt.cols, 0);
  for (int r = 0; r < gt.rows; ++r) {
    for (int c = 0; c < gt.cols; ++c) {
      labels.at(r, c) = room_of[static_cast<std::size_t>(components.at<int>(r, c))];
    }
  }
  return labels;
}

Result<sim::Scene> Furnish(const OccupancyGrid& grid, sim::MapRef ref, const std::string& name,
                           const std::optional<LabelImage>& rooms) {
  ref.relative_path = fs::absolute(ref.path).generic_string();
  sim::FurnishConfig config;
  config.name = name;
  RN_ASSIGN_OR_RETURN(sim::GeneratedScene furnished, sim::FurnishMap(grid, ref, config, rooms));
  return std::move(furnished.scene);
}

// An IPA map at 0.05 m/px, binarised as the IPA evaluator does (v >= 250 free, else wall).
Result<sim::Scene> IpaScene(const fs::path& data, const std::string& name) {
  const fs::path dir = data / "room_segmentation";
  preprocess::ImageLoadConfig load;
  load.resolution_m = 0.05;
  load.free_threshold = 250;
  load.occupied_threshold = 249;
  RN_ASSIGN_OR_RETURN(FloorPlan plan,
                      preprocess::LoadImageMap(dir / "maps" / (name + ".png"), load));
  RN_ASSIGN_OR_RETURN(LabelImage rooms, IpaRoomLabels(dir / "gt" / (name + "_gt.png")));
  sim::MapRef ref{.kind = sim::MapRefKind::kImage,
                  .path = dir / "maps" / (name + ".png"),
                  .resolution_m = 0.05,
                  .origin = plan.grid.frame.origin,
                  .has_resolution = true};
  return Furnish(plan.grid, ref, name, rooms);
}

Result<sim::Scene> RosScene(const fs::path& data, const std::string& name,
                            const std::string& yaml) {
  const fs::path path = data / "ros_maps" / name / yaml;
  RN_ASSIGN_OR_RETURN(FloorPlan plan, preprocess::LoadRosMap(path));
  return Furnish(plan.grid, {.kind = sim::MapRefKind::kYaml, .path = path}, name, std::nullopt);
}

Result<SceneSet> LoadScenes(const Options& o) {
  SceneSet set;
  for (int s = 1; s <= o.houses; ++s) {
    RN_ASSIGN_OR_RETURN(sim::Scene house, House(static_cast<std::uint64_t>(s)));
    set.scenes.push_back(std::move(house));
  }
  set.houses = o.houses;
  const fs::path data = DataDir(o.data);
  if (!fs::is_directory(data / "room_segmentation") || !fs::is_directory(data / "ros_maps")) {
    std::fprintf(
        stderr,
        "WARNING: shared data not found at %s (room_segmentation/, ros_maps/; set --data or "
        "REASONNAVI_DATA_DIR): real-map rows are ABSENT, houses only\n",
        data.string().c_str());
    set.real_absent = true;
    return set;
  }
  for (const std::string& name : kIpaMaps) {
    RN_ASSIGN_OR_RETURN(sim::Scene scene, IpaScene(data, name));
    set.scenes.push_back(std::move(scene));
    set.real_maps.push_back("room_segmentation/" + name + " (GT rooms)");
  }
  for (const auto& [name, yaml] : kRosMaps) {
    RN_ASSIGN_OR_RETURN(sim::Scene scene, RosScene(data, name, yaml));
    set.scenes.push_back(std::move(scene));
    set.real_maps.push_back("ros_maps/" + name + " (rooms found)");
  }
  return set;
}

// ------------------------------------------------------------------------ configurations

struct RunConfig {
  std::string name;      // Also the sub-folder.
  std::string reasoner;  // Empty: the oracle-path reference agent.
  bool noisy_detector = false;
  double p = 0.0;            // noisy:P (for the plot).
  bool paper_mode = false;   // No next-candidate fall-back after a failed verification.
  bool depth_masks = false;  // Masks from the depth-mode segmenter instead of the sim's.
};

const std::vector<double> kNoisyP = {0.4, 0.6, 0.8, 1.0};

std::vector<RunConfig> AllRunConfigs() {
  std::vector<RunConfig> c = {{"oracle-path", "", false, 0.0},
                              {"oracle", "oracle", false, 0.0},
                              {"oracle-noisy-detector", "oracle", true, 0.0}};
  for (double p : kNoisyP) {
    char spec[32];
    std::snprintf(spec, sizeof spec, "noisy:%.1f", p);
    c.push_back({std::string("noisy-") + (spec + 6), spec, false, p});
  }
  for (double p : kNoisyP) {  // Paper mode: SR should track P (no fall-back to hide errors).
    char spec[32];
    std::snprintf(spec, sizeof spec, "noisy:%.1f", p);
    c.push_back({std::string("paper-noisy-") + (spec + 6), spec, false, p, true});
  }
  // Issue 15: masks cut from depth (executor/depth_segmenter.hpp) instead of the sim's.
  c.push_back({"oracle-depth-masks", "oracle", false, 0.0, false, true});
  c.push_back({"oracle-noisy-detector-depth-masks", "oracle", true, 0.0, false, true});
  return c;
}

// oracle-path and oracle, then those of --configs (all without it).
std::vector<RunConfig> RunConfigs(const Options& o) {
  std::vector<RunConfig> out;
  for (const RunConfig& rc : AllRunConfigs()) {
    if (out.size() < 2 || o.configs.empty() ||
        std::find(o.configs.begin(), o.configs.end(), rc.name) != o.configs.end()) {
      out.push_back(rc);
    }
  }
  return out;
}

sim::EvalConfig MakeEvalConfig(const Options& o, const RunConfig& rc) {
  const bool noisy_detector = rc.noisy_detector;
  sim::EvalConfig cfg;
  if (!rc.reasoner.empty()) cfg.control = o.control_mode;
  cfg.episodes = o.episodes;
  cfg.jobs = o.jobs;
  cfg.episode.categories = {"bed", "chair", "couch", "toilet", "tv", "potted plant"};
  cfg.sim.detector.miss_rate = noisy_detector ? 0.1 : 0.0;
  cfg.sim.detector.false_positive_rate = noisy_detector ? 0.02 : 0.0;
  cfg.sim.detector.confusion_rate = 0.0;
  return cfg;
}

// How the executor ended each episode (keyed by episode id), filled by RecordingAgent.
struct ExecutorOutcome {
  std::string reason;       // executor::FailureReason name ("none" while running or reached).
  std::string text;         // Status, reason, phase, candidate, message.
  int candidate_index = 0;  // The candidate the episode ended at.
  // At the end, once a target was detected: the navigator's estimated distance to it and the
  // true distance to the nearest target footprint [m].
  std::optional<double> estimated_m, true_m;
};
struct ExecutorOutcomes {
  std::mutex mutex;
  std::map<std::string, ExecutorOutcome> by_episode;
};

// Forwards to a NavigatorAgent and, when the episode's agent is destroyed, records the
// navigator's last status, reason, phase and message.
class RecordingAgent : public Agent, public sim::WaypointReporter, public VelocitySource {
 public:
  RecordingAgent(std::unique_ptr<Agent> inner, std::string episode, std::vector<Polygon2> targets,
                 std::shared_ptr<ExecutorOutcomes> out)
      : inner_(std::move(inner)),
        episode_(std::move(episode)),
        targets_(std::move(targets)),
        out_(std::move(out)) {}
  ~RecordingAgent() override {
    ExecutorOutcome outcome{.reason = "?", .text = "(not a navigator agent)"};
    if (const auto* nav = dynamic_cast<const executor::NavigatorAgent*>(inner_.get())) {
      const executor::StepResult& r = nav->last_result();
      outcome.reason = std::string(executor::ToString(r.reason));
      std::string& text = outcome.text;
      text = std::string(executor::ToString(r.status)) + " / " +
             std::string(executor::ToString(r.reason)) + " / phase " +
             std::string(executor::ToString(r.debug.phase)) + " / candidate " +
             std::to_string(r.debug.candidate_index);
      if (!r.message.empty()) text += ": " + r.message;
      if (!r.debug.note.empty()) text += " (note: " + r.debug.note + ")";
      outcome.candidate_index = r.debug.candidate_index;
      if (r.debug.target_distance_m && last_position_) {
        outcome.estimated_m = r.debug.target_distance_m;
        outcome.true_m = FootprintDistance(*last_position_);
      }
    }
    std::lock_guard lock(out_->mutex);
    out_->by_episode[episode_] = std::move(outcome);
  }
  Status Reset(const GoalSpec& goal, const Observation& first) override {
    return inner_->Reset(goal, first);
  }
  Action Act(const Observation& observation) override {
    last_position_ = observation.pose.position();
    return inner_->Act(observation);
  }
  std::string name() const override { return inner_->name(); }
  std::optional<Point2> chosen_waypoint() const override {
    const auto* w = dynamic_cast<const sim::WaypointReporter*>(inner_.get());
    return w != nullptr ? w->chosen_waypoint() : std::nullopt;
  }
  std::string outcome() const override {
    const auto* w = dynamic_cast<const sim::WaypointReporter*>(inner_.get());
    return w != nullptr ? w->outcome() : std::string();
  }
  VelocityCommand velocity() const override {
    const auto* v = dynamic_cast<const VelocitySource*>(inner_.get());
    return v != nullptr ? v->velocity() : VelocityCommand{};
  }

 private:
  // Distance from p to the nearest target footprint (0 inside one) [m].
  double FootprintDistance(Point2 p) const {
    double best = std::numeric_limits<double>::infinity();
    for (const Polygon2& poly : targets_) {
      if (Contains(poly, p)) return 0.0;
      const std::vector<Point2>& v = poly.vertices;
      for (std::size_t i = 0; i < v.size(); ++i) {
        best = std::min(best, DistanceToSegment(p, {v[i], v[(i + 1) % v.size()]}));
      }
    }
    return best;
  }

  std::unique_ptr<Agent> inner_;
  std::string episode_;
  std::vector<Polygon2> targets_;
  std::shared_ptr<ExecutorOutcomes> out_;
  std::optional<Point2> last_position_;  // Where the last decision was made.
};

Result<sim::AgentFactory> MakeFactory(const RunConfig& rc, const sim::EvalConfig& cfg,
                                      std::shared_ptr<deploy::SceneSites> sites,
                                      const std::shared_ptr<ExecutorOutcomes>& outcomes) {
  if (rc.reasoner.empty()) {
    return sim::AgentFactory([](const sim::EpisodeContext& c) -> Result<std::unique_ptr<Agent>> {
      return sim::MakeOraclePathAgent(c);
    });
  }
  deploy::ReasonnaviAgentOptions opts;
  RN_ASSIGN_OR_RETURN(opts.reasoner, deploy::ParseReasonerSpec(rc.reasoner));
  opts.navigator.paper_mode = rc.paper_mode;
  opts.navigator.control = cfg.control;
  opts.navigator.tracker.control_period_s = cfg.velocity.period_s;
  opts.masks = rc.depth_masks ? executor::MaskSource::kDepth : executor::MaskSource::kGroundTruth;
  opts.sites = std::move(sites);
  RN_ASSIGN_OR_RETURN(sim::AgentFactory inner, deploy::MakeReasonnaviFactory(opts));
  return sim::AgentFactory(
      [inner, outcomes](const sim::EpisodeContext& c) -> Result<std::unique_ptr<Agent>> {
        RN_ASSIGN_OR_RETURN(std::unique_ptr<Agent> agent, inner(c));
        std::vector<Polygon2> targets;
        for (const sim::SceneObject* o : c.target_objects()) targets.push_back(o->polygon);
        return std::unique_ptr<Agent>(
            new RecordingAgent(std::move(agent), c.episode.id, std::move(targets), outcomes));
      });
}

// ------------------------------------------------------------------------------ results

enum Group { kHouses, kReal, kAll };
const char* const kGroupNames[] = {"houses", "real_maps", "all"};

struct ConfigResult {
  RunConfig config;
  sim::EvalResults results;
  std::map<std::string, ExecutorOutcome> executor;  // By episode id.
  sim::MetricSummary group[3];
};

bool InGroup(const sim::EpisodeResult& e, Group g, int houses) {
  return g == kAll || (g == kHouses) == (e.scene_index < houses);
}

void SummarizeGroups(ConfigResult& cr, int houses) {
  for (Group g : {kHouses, kReal, kAll}) {
    std::vector<sim::EpisodeResult> subset;
    for (const auto& e : cr.results.episodes) {
      if (InGroup(e, g, houses)) subset.push_back(e);
    }
    cr.group[g] = sim::Summarize(subset);
  }
}

double SplRatio(const sim::MetricSummary& s, const sim::MetricSummary& reference) {
  return reference.spl > 0.0 ? s.spl / reference.spl : 0.0;
}

Result<ConfigResult> RunConfiguration(const RunConfig& rc, const SceneSet& set, const Options& o) {
  auto outcomes = std::make_shared<ExecutorOutcomes>();
  const sim::EvalConfig cfg = MakeEvalConfig(o, rc);
  RN_ASSIGN_OR_RETURN(sim::AgentFactory factory, MakeFactory(rc, cfg, set.sites, outcomes));
  Progress progress(rc.name, static_cast<std::size_t>(o.episodes), false);
  RN_ASSIGN_OR_RETURN(sim::EvalResults results,
                      sim::RunEvaluation(set.scenes, cfg, factory, &progress));
  const fs::path dir = fs::path(o.out) / rc.name;
  std::error_code ec;
  fs::remove_all(dir, ec);  // WriteEvalOutputs appends to an existing episodes.csv.
  RN_RETURN_IF_ERROR(sim::WriteEvalOutputs(results, set.scenes, cfg, dir));
  ConfigResult cr{
      .config = rc, .results = std::move(results), .executor = std::move(outcomes->by_episode)};
  SummarizeGroups(cr, set.houses);
  std::fprintf(stderr, "[%s] %d episodes: SR %.3f SPL %.3f -> %s\n", rc.name.c_str(),
               cr.group[kAll].episodes, cr.group[kAll].success_rate, cr.group[kAll].spl,
               dir.string().c_str());
  return cr;
}

Json SummaryJson(const sim::MetricSummary& s, const sim::MetricSummary& reference) {
  return {{"episodes", s.episodes},
          {"sr", s.success_rate},
          {"spl", s.spl},
          {"soft_spl", s.soft_spl},
          {"dtg_m", s.dtg_m},
          {"mean_steps", s.mean_steps},
          {"mean_collisions", s.mean_collisions},
          {"spl_ratio_vs_oracle_path", SplRatio(s, reference)}};
}

Status WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) return MakeError(ErrorCode::kPermissionDenied, path.string(), ": cannot write");
  return OkStatus();
}

Status WriteSummary(const std::vector<ConfigResult>& all, const SceneSet& set, const Options& o) {
  Json j = {{"episodes", o.episodes},     {"seed", sim::EvalConfig{}.random_seed},
            {"control", o.control},       {"houses", set.houses},
            {"real_maps", set.real_maps}, {"real_maps_absent", set.real_absent},
            {"configs", Json::object()}};
  for (const ConfigResult& cr : all) {
    Json c = {
        {"reasoner", cr.config.reasoner.empty() ? "oracle-path agent" : cr.config.reasoner},
        {"detector", cr.config.noisy_detector ? "miss 0.1, fp 0.02, confusion 0" : "perfect"}};
    for (Group g : {kHouses, kReal, kAll}) {
      c[kGroupNames[g]] = set.real_absent && g == kReal ? Json("absent")
                                                        : SummaryJson(cr.group[g], all[0].group[g]);
    }
    j["configs"][cr.config.name] = c;
  }
  return WriteText(fs::path(o.out) / "summary.json", j.dump(2) + "\n");
}

// ---------------------------------------------------------------------------- SR vs P

struct CurvePoint {
  double p = 0.0, sr = 0.0, spl = 0.0;
  double paper_sr = 0.0, paper_spl = 0.0;  // The same P in paper mode.
};

std::vector<CurvePoint> Curve(const std::vector<ConfigResult>& all) {
  std::vector<CurvePoint> c;
  for (const ConfigResult& cr : all) {
    if (cr.config.p <= 0.0 || cr.config.paper_mode) continue;
    c.push_back({.p = cr.config.p, .sr = cr.group[kAll].success_rate, .spl = cr.group[kAll].spl});
  }
  for (const ConfigResult& cr : all) {
    if (cr.config.p <= 0.0 || !cr.config.paper_mode) continue;
    for (CurvePoint& point : c) {
      if (std::abs(point.p - cr.config.p) > 1e-9) continue;
      point.paper_sr = cr.group[kAll].success_rate;
      point.paper_spl = cr.group[kAll].spl;
    }
  }
  return c;
}

Status WriteCurveCsv(const std::vector<CurvePoint>& curve, double oracle_sr, const fs::path& path) {
  std::string text = "p,sr,spl,paper_sr,paper_spl,oracle_sr\n";
  char line[128];
  for (const CurvePoint& c : curve) {
    std::snprintf(line, sizeof line, "%.2f,%.4f,%.4f,%.4f,%.4f,%.4f\n", c.p, c.sr, c.spl,
                  c.paper_sr, c.paper_spl, oracle_sr);
    text += line;
  }
  return WriteText(path, text);
}

// A 900 x 660 plot, P on x in [0.2, 1.05], metric on y in [0, 1]; the legend below the axes.
struct PlotFrame {
  cv::Rect area{110, 70, 740, 460};
  double x0 = 0.2, x1 = 1.05;
  cv::Point At(double x, double y) const {
    return {area.x + static_cast<int>(std::lround((x - x0) / (x1 - x0) * area.width)),
            area.y + area.height - static_cast<int>(std::lround(y * area.height))};
  }
};

void Text(cv::Mat& img, const std::string& s, cv::Point at, double scale, int thickness = 1,
          bool centred = false) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &baseline);
  if (centred) at.x -= size.width / 2;
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), thickness,
              cv::LINE_AA);
}

void DashedLine(cv::Mat& img, cv::Point a, cv::Point b, const cv::Scalar& colour) {
  const double length = std::hypot(b.x - a.x, b.y - a.y);
  for (double t = 0; t < length; t += 18.0) {
    const double t1 = std::min(t + 10.0, length);
    cv::line(img, a + (b - a) * (t / length), a + (b - a) * (t1 / length), colour, 2, cv::LINE_AA);
  }
}

void DrawAxes(cv::Mat& img, const PlotFrame& f) {
  char label[16];
  for (int i = 0; i <= 10; ++i) {
    const double y = i / 10.0;
    cv::line(img, f.At(f.x0, y), f.At(f.x1, y), cv::Scalar(225, 225, 225), 1);
    cv::line(img, f.At(f.x0, y) - cv::Point(6, 0), f.At(f.x0, y), cv::Scalar(0, 0, 0), 1);
    std::snprintf(label, sizeof label, "%.1f", y);
    Text(img, label, f.At(f.x0, y) + cv::Point(-48, 6), 0.55);
  }
  for (int i = 2; i <= 10; ++i) {
    const double x = i / 10.0;
    cv::line(img, f.At(x, 0), f.At(x, 0) + cv::Point(0, 6), cv::Scalar(0, 0, 0), 1);
    std::snprintf(label, sizeof label, "%.1f", x);
    Text(img, label, f.At(x, 0) + cv::Point(0, 28), 0.55, 1, true);
  }
  cv::rectangle(img, f.area, cv::Scalar(0, 0, 0), 1);
  Text(img, "P (probability that noisy:P picks the right room)", {f.area.x + f.area.width / 2, 590},
       0.6, 1, true);
  cv::Mat ylabel(30, 200, CV_8UC3, cv::Scalar(255, 255, 255));
  Text(ylabel, "SR / SPL", {100, 22}, 0.6, 1, true);
  cv::rotate(ylabel, ylabel, cv::ROTATE_90_COUNTERCLOCKWISE);
  ylabel.copyTo(img(cv::Rect(20, f.area.y + f.area.height / 2 - 100, 30, 200)));
}

enum class Marker { kCircle, kSquare, kTriangle };

void DrawMarker(cv::Mat& img, cv::Point q, Marker m, const cv::Scalar& colour) {
  switch (m) {
    case Marker::kCircle:
      cv::circle(img, q, 6, colour, cv::FILLED, cv::LINE_AA);
      break;
    case Marker::kSquare:
      cv::rectangle(img, q - cv::Point(5, 5), q + cv::Point(5, 5), colour, cv::FILLED);
      break;
    case Marker::kTriangle: {
      const std::vector<cv::Point> t = {q + cv::Point(0, -7), q + cv::Point(7, 5),
                                        q + cv::Point(-7, 5)};
      cv::fillConvexPoly(img, t, colour, cv::LINE_AA);
      break;
    }
  }
}

struct Series {
  double (*value)(const CurvePoint&);
  Marker marker;
  cv::Scalar colour;
  std::string label;
  cv::Point label_offset;  // Of the value printed beside each point.
};

void DrawSeries(cv::Mat& img, const PlotFrame& f, const std::vector<CurvePoint>& curve,
                const Series& s) {
  for (std::size_t i = 0; i < curve.size(); ++i) {
    const cv::Point q = f.At(curve[i].p, s.value(curve[i]));
    if (i > 0)
      cv::line(img, f.At(curve[i - 1].p, s.value(curve[i - 1])), q, s.colour, 2, cv::LINE_AA);
    DrawMarker(img, q, s.marker, s.colour);
    char value[16];
    std::snprintf(value, sizeof value, "%.2f", s.value(curve[i]));
    Text(img, value, q + s.label_offset, 0.5);
  }
}

void DrawLegend(cv::Mat& img, const std::vector<Series>& series, const cv::Scalar& oracle) {
  const cv::Point o(40, 632);
  cv::rectangle(img, o - cv::Point(12, 20), o + cv::Point(842, 12), cv::Scalar(0, 0, 0), 1);
  cv::Point at = o;
  for (const Series& s : series) {
    cv::line(img, at, at + cv::Point(36, 0), s.colour, 2, cv::LINE_AA);
    DrawMarker(img, at + cv::Point(18, 0), s.marker, s.colour);
    Text(img, s.label, at + cv::Point(44, 6), 0.5);
    at += cv::Point(215, 0);
  }
  DashedLine(img, at, at + cv::Point(36, 0), oracle);
  Text(img, "SR, oracle", at + cv::Point(44, 6), 0.5);
}

Status DrawCurvePng(const std::vector<CurvePoint>& curve, double oracle_sr, int episodes,
                    const fs::path& path) {
  cv::Mat img(660, 900, CV_8UC3, cv::Scalar(255, 255, 255));
  const PlotFrame f;
  const cv::Scalar sr(200, 90, 20), spl(30, 130, 230), oracle(60, 60, 60);  // BGR.
  DrawAxes(img, f);
  DashedLine(img, f.At(f.x0, oracle_sr), f.At(f.x1, oracle_sr), oracle);
  char label[32];
  std::snprintf(label, sizeof label, "oracle SR %.2f", oracle_sr);
  Text(img, label, f.At(f.x0, oracle_sr) + cv::Point(8, -8), 0.5);
  const std::vector<Series> series = {
      {[](const CurvePoint& c) { return c.sr; }, Marker::kCircle, sr, "SR, noisy:P", {-18, -14}},
      {[](const CurvePoint& c) { return c.spl; }, Marker::kSquare, spl, "SPL, noisy:P", {-18, 26}},
      {[](const CurvePoint& c) { return c.paper_sr; },
       Marker::kTriangle,
       cv::Scalar(60, 160, 60),
       "SR, paper mode",
       {12, 20}}};
  for (const Series& s : series) DrawSeries(img, f, curve, s);
  DrawLegend(img, series, oracle);
  Text(img, "ObjectNav SR and SPL against reasoning accuracy P", {450, 32}, 0.75, 2, true);
  Text(img,
       "reasonnavi, perfect detector, " + std::to_string(episodes) +
           " episodes (houses + real maps)",
       {450, 56}, 0.5, 1, true);
  if (!cv::imwrite(path.string(), img))
    return MakeError(ErrorCode::kPermissionDenied, path.string(), ": cannot write");
  return OkStatus();
}

// ----------------------------------------------------------------------------- reports

std::string FailureLines(const ConfigResult& cr, const SceneSet& set, const Options& o) {
  std::string text = "\n## " + cr.config.name + " (reasoner " + cr.config.reasoner + ", " +
                     (cr.config.noisy_detector ? "noisy" : "perfect") + " detector)\n\n";
  text +=
      "| episode | scene group | goal | steps | DTG [m] | STOP | executor outcome | trajectory |\n";
  text += "|---|---|---|---|---|---|---|---|\n";
  std::map<std::string, int> by_reason;
  char png[64];
  for (std::size_t i = 0; i < cr.results.episodes.size(); ++i) {
    const sim::EpisodeResult& e = cr.results.episodes[i];
    if (e.success) continue;
    std::snprintf(png, sizeof png, "/trajectories/objnav_%04zu.png", i);
    const auto it = cr.executor.find(e.episode_id);
    const std::string outcome = !e.agent_error.empty()    ? "agent error: " + e.agent_error
                                : it != cr.executor.end() ? it->second.text
                                                          : "?";
    ++by_reason[!e.agent_error.empty()    ? "agent_error"
                : it != cr.executor.end() ? it->second.reason
                                          : "?"];
    char cells[96];
    std::snprintf(cells, sizeof cells, " | %d | %.2f | %s | ", e.steps, e.dtg_m,
                  e.stop_called ? "yes" : "no");
    text += "| " + e.episode_id + " | " +
            kGroupNames[e.scene_index < set.houses ? kHouses : kReal] + " | " + e.goal_category +
            cells + outcome + " | " + (fs::path(o.out) / (cr.config.name + png)).string() + " |\n";
  }
  if (by_reason.empty()) text += "| (none) | | | | | | | |\n";
  std::string counts = "Failures by executor reason:";
  if (by_reason.empty()) counts += " none";
  for (const auto& [reason, n] : by_reason) counts += " " + reason + " " + std::to_string(n) + ";";
  return text + "\n" + counts + "\n";
}

Status WriteFailures(const std::vector<ConfigResult>& all, const SceneSet& set, const Options& o) {
  std::string text = "# Failed reasonnavi `oracle` episodes\n";
  for (const ConfigResult& cr : all) {
    if (cr.config.reasoner == "oracle") text += FailureLines(cr, set, o);
  }
  return WriteText(fs::path(o.out) / "failures.md", text);
}

// Why an episode of `cr` lost SPL against the reference.
std::string LossCause(const sim::EpisodeResult& e, const ConfigResult& cr) {
  const auto it = cr.executor.find(e.episode_id);
  if (!e.success) {
    if (!e.agent_error.empty()) return "failed: agent error";
    if (it == cr.executor.end()) return "failed: ?";
    if (it->second.reason == "none") return "failed: stopped outside the success region";
    return "failed: " + it->second.reason;
  }
  if (it != cr.executor.end() && it->second.candidate_index > 0) return "later candidate";
  return "longer route";
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
}

// The stop estimate's error: true distance to the nearest target footprint minus the
// navigator's estimate, at the end of every episode with a detected target.
std::string StopErrorLines(const ConfigResult& cr) {
  std::vector<double> err;
  for (const auto& [id, outcome] : cr.executor) {
    if (outcome.estimated_m && outcome.true_m)
      err.push_back(*outcome.true_m - *outcome.estimated_m);
  }
  double mean = 0.0;
  for (double x : err) mean += x / static_cast<double>(err.size());
  char line[256];
  std::snprintf(line, sizeof line,
                "stop estimate error (true footprint distance - estimated) over %zu episodes: "
                "mean %+.3f m, median %+.3f, p90 %+.3f, p95 %+.3f, max %+.3f m\n",
                err.size(), mean, Quantile(err, 0.5), Quantile(err, 0.9), Quantile(err, 0.95),
                Quantile(err, 1.0));
  return line;
}

// Per-episode SPL losses of every reasonnavi `oracle` configuration against oracle-path.
Status WriteSplLosses(const std::vector<ConfigResult>& all, const Options& o) {
  const ConfigResult& ref = all[0];
  std::map<std::string, double> ref_spl;
  for (const sim::EpisodeResult& e : ref.results.episodes) ref_spl[e.episode_id] = e.spl;
  std::string text = "# SPL losses against oracle-path, by cause\n";
  for (const ConfigResult& cr : all) {
    if (cr.config.reasoner != "oracle") continue;
    struct Total {
      int episodes = 0;
      double loss = 0.0;
    };
    std::map<std::string, Total> by_cause;
    std::vector<std::pair<double, std::string>> rows;
    const double n = static_cast<double>(std::max<std::size_t>(1, cr.results.episodes.size()));
    for (const sim::EpisodeResult& e : cr.results.episodes) {
      const double loss = ref_spl[e.episode_id] - e.spl;
      const std::string cause = LossCause(e, cr);
      Total& t = by_cause[cause];
      ++t.episodes;
      t.loss += loss / n;
      char row[256];
      std::snprintf(row, sizeof row, "| %s | %s | %.3f | %.3f | %.3f | %.1f | %s |\n",
                    e.episode_id.c_str(), e.goal_category.c_str(), ref_spl[e.episode_id], e.spl,
                    loss, e.path_length_m, cause.c_str());
      if (loss > 0.02) rows.emplace_back(loss, row);
    }
    text += "\n## " + cr.config.name +
            "\n\n| cause | episodes | SPL lost (share of the mean) |\n|---|---|---|\n";
    for (const auto& [cause, t] : by_cause) {
      char row[160];
      std::snprintf(row, sizeof row, "| %s | %d | %.4f |\n", cause.c_str(), t.episodes, t.loss);
      text += row;
    }
    text += "\n" + StopErrorLines(cr);
    text +=
        "\nEpisodes losing more than 0.02 SPL:\n\n| episode | goal | SPL oracle-path | SPL | loss "
        "| path [m] | cause |\n|---|---|---|---|---|---|---|\n";
    std::sort(rows.begin(), rows.end(),
              [](const auto& a, const auto& b) { return a.first > b.first; });
    for (const auto& [loss, row] : rows) text += row;
    std::fprintf(stderr, "[%s] %s", cr.config.name.c_str(), StopErrorLines(cr).c_str());
    for (const auto& [cause, t] : by_cause)
      std::fprintf(stderr, "[%s] SPL lost to %s: %.4f (%d episodes)\n", cr.config.name.c_str(),
                   cause.c_str(), t.loss, t.episodes);
  }
  return WriteText(fs::path(o.out) / "spl_losses.md", text);
}

void PrintTable(const std::vector<ConfigResult>& all, const SceneSet& set) {
  std::printf("%-22s %-9s %4s  %5s  %5s  %7s  %5s  %5s  %5s  %8s\n", "config", "group", "eps", "SR",
              "SPL", "SoftSPL", "DTG", "steps", "coll", "SPLratio");
  for (const ConfigResult& cr : all) {
    for (Group g : {kHouses, kReal, kAll}) {
      if (set.real_absent && g == kReal) {
        std::printf("%-22s %-9s absent (no shared data)\n", cr.config.name.c_str(), kGroupNames[g]);
        continue;
      }
      const sim::MetricSummary& s = cr.group[g];
      std::printf("%-22s %-9s %4d  %5.3f  %5.3f  %7.3f  %5.2f  %5.0f  %5.1f  %8.3f\n",
                  cr.config.name.c_str(), kGroupNames[g], s.episodes, s.success_rate, s.spl,
                  s.soft_spl, s.dtg_m, s.mean_steps, s.mean_collisions,
                  SplRatio(s, all[0].group[g]));
    }
  }
}

int Fail(const Error& e) {
  std::fprintf(stderr, "error: %s\n", ToString(e).c_str());
  return 1;
}

}  // namespace

// CLI11 and the standard library may throw; an exception that escapes ends the benchmark run.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  Options o;
  CLI::App app(
      "ObjectNav figures of reasonnavi (issue 5) on generated houses and furnished real maps");
  app.add_option("--out", o.out, "Output folder")->required();
  app.add_option("--episodes", o.episodes, "Episodes per configuration, over all scenes")
      ->default_val(o.episodes)
      ->check(CLI::PositiveNumber);
  app.add_option("--houses", o.houses, "Procedural houses (seeds 1..K)")
      ->default_val(o.houses)
      ->check(CLI::NonNegativeNumber);
  app.add_option("--data", o.data,
                 "Shared data dir (default $REASONNAVI_DATA_DIR, else ../shared/data)");
  app.add_option("--jobs", o.jobs, "Parallel episodes")
      ->default_val(o.jobs)
      ->check(CLI::PositiveNumber);
  app.add_option("--control", o.control,
                 "reasonnavi configurations: discrete (actions) or continuous (velocity commands)")
      ->default_val(o.control);
  app.add_option("--configs", o.configs,
                 "Only these configurations besides oracle-path and oracle (comma-separated)")
      ->delimiter(',');
  CLI11_PARSE(app, argc, argv);
  auto mode = sim::ParseControlMode(o.control);
  if (!mode) return Fail(WithContext(mode.error(), "--control"));
  o.control_mode = *mode;

  auto set = LoadScenes(o);
  if (!set) return Fail(set.error());
  if (set->scenes.empty())
    return Fail(MakeError(ErrorCode::kInvalidArgument, "no scenes (--houses 0 and no data)"));
  std::fprintf(stderr, "scenes: %d houses; real maps:", set->houses);
  for (const auto& m : set->real_maps) std::fprintf(stderr, " %s", m.c_str());
  std::fprintf(stderr, "%s\n", set->real_absent ? " ABSENT" : "");
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec)
    return Fail(MakeError(ErrorCode::kPermissionDenied, o.out, ": cannot create: ", ec.message()));

  for (const std::string& name : o.configs) {
    const std::vector<RunConfig> known = AllRunConfigs();
    if (std::none_of(known.begin(), known.end(),
                     [&](const RunConfig& rc) { return rc.name == name; }))
      return Fail(
          MakeError(ErrorCode::kInvalidArgument, "--configs: unknown configuration '", name, "'"));
  }
  std::vector<ConfigResult> all;
  for (const RunConfig& rc : RunConfigs(o)) {
    auto r = RunConfiguration(rc, *set, o);
    if (!r) return Fail(WithContext(r.error(), rc.name));
    all.push_back(std::move(*r));
  }
  double oracle_sr = 0.0;
  for (const ConfigResult& cr : all) {
    if (cr.config.name == "oracle") oracle_sr = cr.group[kAll].success_rate;
  }
  const std::vector<CurvePoint> curve = Curve(all);
  for (const Status& s :
       {WriteSummary(all, *set, o), WriteFailures(all, *set, o), WriteSplLosses(all, o)}) {
    if (!s) return Fail(s.error());
  }
  if (!curve.empty()) {  // --configs may leave out the noisy ones.
    for (const Status& s :
         {WriteCurveCsv(curve, oracle_sr, fs::path(o.out) / "sr_vs_p.csv"),
          DrawCurvePng(curve, oracle_sr, o.episodes, fs::path(o.out) / "sr_vs_p.png")}) {
      if (!s) return Fail(s.error());
    }
  }
  PrintTable(all, *set);
  std::printf("outputs in %s: summary.json %sfailures.md <config>/\n", o.out.c_str(),
              curve.empty() ? "" : "sr_vs_p.csv sr_vs_p.png ");
  return 0;
}
