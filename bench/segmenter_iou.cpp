// Masks without SAM (issue 15 item 3): the depth-mode segmenter against the simulator's
// instance masks, and what it costs the executor.
//
//   build/bench/reasonnavi_bench_segmenter [--houses K] [--episodes N] [--stride S] [--jobs J]
//                                          [--json out.json] [--iou-only]
//                                          [--detector onnx:MODEL.onnx --classes FILE
//                                           --detector-input PX --detector-score S]
//
// Scenes: K houses from sim::GenerateHouse (seeds 1..K, 5..8 rooms, as the executor eval bench).
// Part 1, mask IoU: N ObjectNav episodes driven by the oracle-path reference agent with a
// perfect detector (no misses, no false positives, no confusion); every S-th frame, every
// detection's ground-truth mask (the instance buffer inside its box) is compared with the
// DepthModeSegmenter's mask from depth alone and from depth + the rendered colour view. Reported:
// mean and median IoU, the share of detections over IoU 0.5, and the segmenter's time per
// detection as a ratio to copying the box's depth (the in-process baseline).
// With --detector onnx:MODEL.onnx, the same frames also go through that OnnxDetector (on the
// rendered colour view) and the segmenter segments its boxes: each ONNX detection is matched to
// the perfect detection of the same category with the highest box IoU (>= 0.5), and the IoU of
// the masks is taken in frame pixels against that object's instance mask ("onnx_depth",
// "onnx_depth_rgb"); unmatched detections and objects no ONNX box matched are counted.
// Part 2, SR/SPL: the same N episodes with the reasonnavi agent (`oracle` reasoner), masks from
// the simulator (gt) and from depth (depth), with a perfect detector and a noisy one (10% misses,
// 0.02 false positives per frame, whose masks are whole boxes under gt).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "reasonnavi/deploy/agent_factory.hpp"
#include "reasonnavi/executor/depth_segmenter.hpp"
#include "reasonnavi/executor/onnx_detector.hpp"
#include "reasonnavi/sim/evaluation.hpp"
#include "reasonnavi/sim/reference_agents.hpp"
#include "reasonnavi/sim/scene_generation.hpp"

namespace {

using namespace reasonnavi;
using Clock = std::chrono::steady_clock;

struct Options {
  int houses = 4;
  int episodes = 24;
  int stride = 3;
  int jobs = 2;
  std::string json_path;
  bool iou_only = false;
  std::string detector = "perfect";  // perfect, or onnx:MODEL.onnx
  std::string classes;
  int detector_input = 640;
  double detector_score = 0.25;
};

sim::EvalConfig MakeEvalConfig(const Options& o, bool noisy) {
  sim::EvalConfig cfg;
  cfg.episodes = o.episodes;
  cfg.jobs = o.jobs;
  cfg.keep_trajectories = false;
  cfg.episode.categories = {"bed", "chair", "couch", "toilet", "tv", "potted plant"};
  cfg.sim.detector.miss_rate = noisy ? 0.1 : 0.0;
  cfg.sim.detector.false_positive_rate = noisy ? 0.02 : 0.0;
  cfg.sim.detector.confusion_rate = 0.0;
  return cfg;
}

double Iou(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  std::size_t inter = 0, uni = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    inter += (a[i] != 0 && b[i] != 0) ? 1 : 0;
    uni += (a[i] != 0 || b[i] != 0) ? 1 : 0;
  }
  return uni == 0 ? 1.0 : static_cast<double>(inter) / static_cast<double>(uni);
}

// IoU in frame pixels of two box-local masks (Detection's convention).
double FrameIou(const Detection& a, const std::vector<std::uint8_t>& mask_a, const Detection& b,
                const std::vector<std::uint8_t>& mask_b) {
  auto at = [](const Detection& d, const std::vector<std::uint8_t>& m, int u, int v) {
    if (u < d.x0 || u >= d.x1 || v < d.y0 || v >= d.y1) return false;
    const auto i = static_cast<std::size_t>(v - d.y0) * static_cast<std::size_t>(d.x1 - d.x0) +
                   static_cast<std::size_t>(u - d.x0);
    return i < m.size() && m[i] != 0;
  };
  std::size_t inter = 0, uni = 0;
  for (int v = std::min(a.y0, b.y0); v < std::max(a.y1, b.y1); ++v) {
    for (int u = std::min(a.x0, b.x0); u < std::max(a.x1, b.x1); ++u) {
      const bool in_a = at(a, mask_a, u, v), in_b = at(b, mask_b, u, v);
      inter += (in_a && in_b) ? 1 : 0;
      uni += (in_a || in_b) ? 1 : 0;
    }
  }
  return uni == 0 ? 1.0 : static_cast<double>(inter) / static_cast<double>(uni);
}

double BoxIou(const Detection& a, const Detection& b) {
  const double iw = std::max(0, std::min(a.x1, b.x1) - std::max(a.x0, b.x0));
  const double ih = std::max(0, std::min(a.y1, b.y1) - std::max(a.y0, b.y0));
  const double area = static_cast<double>(a.x1 - a.x0) * (a.y1 - a.y0) +
                      static_cast<double>(b.x1 - b.x0) * (b.y1 - b.y0);
  return iw * ih / (area - iw * ih);
}

struct IouStats {
  std::vector<double> iou;
  int failures = 0;   // Segment returned an error (counted as IoU 0).
  int unmatched = 0;  // ONNX detections that match no object (not in `iou`).
  int missed = 0;     // Objects (perfect detections) no ONNX detection matched.
  double segment_s = 0.0;
  double baseline_s = 0.0;
  nlohmann::json Json() const {
    std::vector<double> v = iou;
    std::sort(v.begin(), v.end());
    double sum = 0.0;
    int over = 0;
    for (double x : v) {
      sum += x;
      over += x > 0.5 ? 1 : 0;
    }
    const double n = std::max<double>(1.0, static_cast<double>(v.size()));
    return {{"detections", v.size()},
            {"mean_iou", sum / n},
            {"median_iou", v.empty() ? 0.0 : v[v.size() / 2]},
            {"share_over_0_5", over / n},
            {"failures", failures},
            {"unmatched_detections", unmatched},
            {"missed_objects", missed},
            {"time_ratio_to_box_copy", baseline_s > 0.0 ? segment_s / baseline_s : 0.0},
            {"us_per_detection", 1e6 * segment_s / n}};
  }
};

// Copies the box's depth: the baseline the segmenter's time is reported against.
double CopyBox(const Observation& obs, const Detection& d) {
  std::vector<float> box;
  box.reserve(static_cast<std::size_t>(d.x1 - d.x0) * static_cast<std::size_t>(d.y1 - d.y0));
  for (int v = d.y0; v < d.y1; ++v) {
    const auto* row = &obs.depth.depth_m[static_cast<std::size_t>(v) * obs.depth.width];
    box.insert(box.end(), row + d.x0, row + d.x1);
  }
  return box.empty() ? 0.0 : static_cast<double>(box[box.size() / 2]);
}

void Measure(executor::DepthModeSegmenter& seg, const Observation& obs, IouStats& stats,
             double& sink) {
  for (const Detection& d : obs.detections) {
    const auto t0 = Clock::now();
    sink += CopyBox(obs, d);
    const auto t1 = Clock::now();
    Result<std::vector<std::uint8_t>> mask = seg.Segment(obs, d);
    const auto t2 = Clock::now();
    stats.baseline_s += std::chrono::duration<double>(t1 - t0).count();
    stats.segment_s += std::chrono::duration<double>(t2 - t1).count();
    if (!mask) ++stats.failures;
    stats.iou.push_back(mask ? Iou(*mask, d.mask) : 0.0);
  }
}

// The segmenter on `found` (an ONNX detector's boxes), each against the best-matching perfect
// detection's instance mask.
void MeasureOnnx(executor::DepthModeSegmenter& seg, const Observation& obs,
                 const std::vector<Detection>& found, IouStats& stats, double& sink) {
  std::vector<bool> matched(obs.detections.size(), false);
  for (const Detection& d : found) {
    std::size_t best = obs.detections.size();
    double best_iou = 0.5;
    for (std::size_t j = 0; j < obs.detections.size(); ++j) {
      const double iou = BoxIou(d, obs.detections[j]);
      if (!matched[j] && obs.detections[j].category == d.category && iou >= best_iou) {
        best = j;
        best_iou = iou;
      }
    }
    if (best == obs.detections.size()) {
      ++stats.unmatched;
      continue;
    }
    matched[best] = true;
    const auto t0 = Clock::now();
    sink += CopyBox(obs, d);
    const auto t1 = Clock::now();
    Result<std::vector<std::uint8_t>> mask = seg.Segment(obs, d);
    stats.baseline_s += std::chrono::duration<double>(t1 - t0).count();
    stats.segment_s += std::chrono::duration<double>(Clock::now() - t1).count();
    if (!mask) ++stats.failures;
    stats.iou.push_back(mask ? FrameIou(d, *mask, obs.detections[best], obs.detections[best].mask)
                             : 0.0);
  }
  stats.missed += static_cast<int>(std::count(matched.begin(), matched.end(), false));
}

// Part 1: the oracle-path agent's frames, every `stride`-th, depth only and with colour.
// With `onnx`, also its boxes (see the file comment).
Result<nlohmann::json> MaskIou(const std::vector<sim::Scene>& scenes, const Options& o,
                               executor::OnnxDetector* onnx) {
  IouStats depth_only, with_colour, onnx_depth, onnx_rgb;
  double sink = 0.0;
  executor::DepthModeSegmenter seg;
  std::vector<sim::World> worlds;
  const sim::EvalConfig cfg = MakeEvalConfig(o, false);
  for (const sim::Scene& s : scenes) {
    RN_ASSIGN_OR_RETURN(sim::World w, sim::World::Build(s, cfg.sim));
    worlds.push_back(std::move(w));
  }
  for (int i = 0; i < o.episodes; ++i) {
    const sim::World& world = worlds[static_cast<std::size_t>(i) % worlds.size()];
    sim::EpisodeConfig ec = cfg.episode;
    ec.task = sim::TaskKind::kObjNav;
    ec.random_seed = cfg.random_seed;
    RN_ASSIGN_OR_RETURN(sim::Episode ep,
                        sim::GenerateEpisode(world, ec, i / static_cast<int>(worlds.size())));
    const sim::DistanceField field = world.GeodesicField(ep.goal_cells);
    const sim::SuccessConfig success;
    const sim::EpisodeContext ctx{
        .world = world, .episode = ep, .geodesic = field, .success = success};
    std::unique_ptr<Agent> agent = sim::MakeOraclePathAgent(ctx);
    sim::Simulator simulator(world, ep.seed);
    simulator.Reset(ep.start);
    Observation obs = simulator.Observe();
    RN_RETURN_IF_ERROR(agent->Reset(ep.goal, obs));
    while (!simulator.done()) {
      if (simulator.steps() % o.stride == 0 && !obs.detections.empty()) {
        Measure(seg, obs, depth_only, sink);
        obs.rgb = world.RenderColor(simulator.pose(), world.config().camera);
        Measure(seg, obs, with_colour, sink);
        if (onnx != nullptr) {
          RN_ASSIGN_OR_RETURN(const std::vector<Detection> found, onnx->Detect(obs));
          MeasureOnnx(seg, obs, found, onnx_rgb, sink);
          obs.rgb = Image{};
          MeasureOnnx(seg, obs, found, onnx_depth, sink);
        }
        obs.rgb = Image{};
      }
      simulator.Step(agent->Act(obs));
      if (!simulator.done()) obs = simulator.Observe();
    }
  }
  std::fprintf(stderr, "(checksum %.1f)\n", sink);
  nlohmann::json out{{"depth", depth_only.Json()}, {"depth_rgb", with_colour.Json()}};
  if (onnx != nullptr) {
    out["onnx_depth"] = onnx_depth.Json();
    out["onnx_depth_rgb"] = onnx_rgb.Json();
  }
  return out;
}

// Part 2: SR/SPL of the reasonnavi agent with gt and depth masks.
Result<nlohmann::json> NavigationFigures(const std::vector<sim::Scene>& scenes, const Options& o) {
  nlohmann::json out = nlohmann::json::object();
  auto sites = std::make_shared<deploy::SceneSites>();
  for (const bool noisy : {false, true}) {
    for (const executor::MaskSource masks :
         {executor::MaskSource::kGroundTruth, executor::MaskSource::kDepth}) {
      deploy::ReasonnaviAgentOptions opts;
      RN_ASSIGN_OR_RETURN(opts.reasoner, deploy::ParseReasonerSpec("oracle"));
      opts.sites = sites;
      opts.masks = masks;
      RN_ASSIGN_OR_RETURN(sim::AgentFactory factory, deploy::MakeReasonnaviFactory(opts));
      RN_ASSIGN_OR_RETURN(sim::EvalResults r,
                          sim::RunEvaluation(scenes, MakeEvalConfig(o, noisy), factory));
      const std::string name = std::string(noisy ? "noisy" : "perfect") + "_detector_" +
                               std::string(executor::ToString(masks)) + "_masks";
      out[name] = {{"episodes", r.summary.episodes}, {"sr", r.summary.success_rate},
                   {"spl", r.summary.spl},           {"soft_spl", r.summary.soft_spl},
                   {"dtg_m", r.summary.dtg_m},       {"mean_steps", r.summary.mean_steps}};
      std::fprintf(stderr, "%s: SR %.3f SPL %.3f\n", name.c_str(), r.summary.success_rate,
                   r.summary.spl);
    }
  }
  return out;
}

}  // namespace

// CLI11 and the standard library may throw; an exception that escapes ends the run.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  Options o;
  CLI::App app("Depth-mode segmenter: mask IoU against the sim's instance masks, and SR/SPL");
  app.add_option("--houses", o.houses, "Procedural houses (seeds 1..K)")->default_val(o.houses);
  app.add_option("--episodes", o.episodes, "Episodes over all houses")->default_val(o.episodes);
  app.add_option("--stride", o.stride, "Measure every S-th frame")
      ->default_val(o.stride)
      ->check(CLI::PositiveNumber);
  app.add_option("--jobs", o.jobs, "Parallel episodes (part 2)")->default_val(o.jobs);
  app.add_option("--json", o.json_path, "Also write the figures to this file");
  app.add_flag("--iou-only", o.iou_only, "Part 1 only (no SR/SPL runs)");
  app.add_option("--detector", o.detector,
                 "perfect, or onnx:MODEL.onnx: also segment that YOLOv5/v8 model's boxes")
      ->default_val(o.detector);
  app.add_option("--classes", o.classes, "--detector onnx: the class-names file");
  app.add_option("--detector-input", o.detector_input, "--detector onnx: square input [px]")
      ->default_val(o.detector_input)
      ->check(CLI::PositiveNumber);
  app.add_option("--detector-score", o.detector_score, "--detector onnx: score threshold")
      ->default_val(o.detector_score)
      ->check(CLI::Range(0.0, 1.0));
  CLI11_PARSE(app, argc, argv);
  std::unique_ptr<executor::OnnxDetector> onnx;
  if (o.detector.rfind("onnx:", 0) == 0) {
    auto loaded = executor::OnnxDetector::Load({.model_path = o.detector.substr(5),
                                                .classes_path = o.classes,
                                                .input_width = o.detector_input,
                                                .input_height = o.detector_input,
                                                .score_threshold = o.detector_score});
    if (!loaded)
      return std::fprintf(stderr, "error: --detector: %s\n", ToString(loaded.error()).c_str()), 1;
    onnx = std::move(*loaded);
  } else if (o.detector != "perfect") {
    return std::fprintf(stderr, "error: --detector '%s' is not perfect or onnx:MODEL.onnx\n",
                        o.detector.c_str()),
           1;
  }
  std::vector<sim::Scene> scenes;
  for (int k = 1; k <= o.houses; ++k) {
    const auto seed = static_cast<std::uint64_t>(k);
    Result<sim::GeneratedScene> house =
        sim::GenerateHouse({.random_seed = seed, .rooms = 5 + static_cast<int>((seed - 1) % 4)});
    if (!house) return std::fprintf(stderr, "error: %s\n", ToString(house.error()).c_str()), 1;
    scenes.push_back(std::move(house->scene));
  }
  Result<nlohmann::json> iou = MaskIou(scenes, o, onnx.get());
  if (!iou) return std::fprintf(stderr, "error: %s\n", ToString(iou.error()).c_str()), 1;
  nlohmann::json all = {{"houses", o.houses},
                        {"episodes", o.episodes},
                        {"stride", o.stride},
                        {"detector", o.detector},
                        {"mask_iou", *iou}};
  if (!o.iou_only) {
    Result<nlohmann::json> nav = NavigationFigures(scenes, o);
    if (!nav) return std::fprintf(stderr, "error: %s\n", ToString(nav.error()).c_str()), 1;
    all["navigation"] = *nav;
  }
  std::printf("%s\n", all.dump(2).c_str());
  if (!o.json_path.empty()) std::ofstream(o.json_path) << all.dump(2) << '\n';
  return 0;
}
