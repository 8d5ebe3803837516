// Masks without SAM (issue 15 item 3): the depth-mode segmenter against the simulator's
// instance masks, and what it costs the executor.
//
//   build/bench/reasonnavi_bench_segmenter [--houses K] [--episodes N] [--stride S] [--jobs J]
//                                          [--json out.json]
//
// Scenes: K houses from sim::GenerateHouse (seeds 1..K, 5..8 rooms, as the executor eval bench).
// Part 1, mask IoU: N ObjectNav episodes driven by the oracle-path reference agent with a
// perfect detector (no misses, no false positives, no confusion); every S-th frame, every
// detection's ground-truth mask (the instance buffer inside its box) is compared with the
// DepthModeSegmenter's mask from depth alone and from depth + the rendered colour view. Reported:
// mean and median IoU, the share of detections over IoU 0.5, and the segmenter's time per
// detection as a ratio to copying the box's depth (the in-process baseline).
// Part 2, SR/SPL: the same N episodes with the reasonnavi agent (`oracle` reasoner), masks from
// the simulator (gt) and from depth (depth), with a perfect detector and a noisy one (10% misses,
// 0.02 false positives per frame, whose masks are whole boxes under gt).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "reasonnavi/deploy/agent_factory.hpp"
#include "reasonnavi/executor/depth_segmenter.hpp"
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

struct IouStats {
  std::vector<double> iou;
  int failures = 0;  // Segment returned an error (counted as IoU 0).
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

// Part 1: the oracle-path agent's frames, every `stride`-th, depth only and with colour.
Result<nlohmann::json> MaskIou(const std::vector<sim::Scene>& scenes, const Options& o) {
  IouStats depth_only, with_colour;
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
        obs.rgb = Image{};
      }
      simulator.Step(agent->Act(obs));
      if (!simulator.done()) obs = simulator.Observe();
    }
  }
  std::fprintf(stderr, "(checksum %.1f)\n", sink);
  return nlohmann::json{{"depth", depth_only.Json()}, {"depth_rgb", with_colour.Json()}};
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
  CLI11_PARSE(app, argc, argv);
  std::vector<sim::Scene> scenes;
  for (int k = 1; k <= o.houses; ++k) {
    const auto seed = static_cast<std::uint64_t>(k);
    Result<sim::GeneratedScene> house =
        sim::GenerateHouse({.random_seed = seed, .rooms = 5 + static_cast<int>((seed - 1) % 4)});
    if (!house) return std::fprintf(stderr, "error: %s\n", ToString(house.error()).c_str()), 1;
    scenes.push_back(std::move(house->scene));
  }
  Result<nlohmann::json> iou = MaskIou(scenes, o);
  if (!iou) return std::fprintf(stderr, "error: %s\n", ToString(iou.error()).c_str()), 1;
  Result<nlohmann::json> nav = NavigationFigures(scenes, o);
  if (!nav) return std::fprintf(stderr, "error: %s\n", ToString(nav.error()).c_str()), 1;
  const nlohmann::json all = {{"houses", o.houses},
                              {"episodes", o.episodes},
                              {"stride", o.stride},
                              {"mask_iou", *iou},
                              {"navigation", *nav}};
  std::printf("%s\n", all.dump(2).c_str());
  if (!o.json_path.empty()) std::ofstream(o.json_path) << all.dump(2) << '\n';
  return 0;
}
