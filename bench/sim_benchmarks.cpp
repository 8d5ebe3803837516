// Simulator figures (Google Benchmark): step time (depth render + detections, with the colour
// image on and off, recycling the observation's buffers: `obs = sim.Observe(std::move(obs))`)
// at 160x120 and 640x480 against a baseline in the same run (a plain copy of one frame's
// buffers: depth, instance, rgb; the label gives step / copy and colour-on / colour-off), the
// seeded detector as a core Detector (reusing the step's instance buffer),
// episodes/s with oracle-path on 2 threads, and the grid shortest path on the largest
// Moving AI map against a plain Dijkstra baseline (std::priority_queue, doubles) in the same run.
//
//   build/bench/reasonnavi_bench_sim [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <limits>
#include <map>
#include <queue>
#include <string>
#include <vector>

#include "reasonnavi/sim/evaluation.hpp"
#include "reasonnavi/sim/reference_agents.hpp"
#include "reasonnavi/sim/scene_generation.hpp"
#include "reasonnavi/sim/seeded_detector.hpp"
#include "reasonnavi/sim/shortest_path.hpp"

namespace rs = reasonnavi::sim;

namespace {

const rs::Scene& HouseScene() {
  static const rs::Scene kScene = rs::GenerateHouse({.random_seed = 7, .rooms = 6})->scene;
  return kScene;
}

// CPU time per step of the last colour-off run of each size, for the colour-on label.
std::map<std::int64_t, double>& ColourOffSeconds() {
  static std::map<std::int64_t, double> m;
  return m;
}

// CPU time of the frame-copy baseline of each width.
std::map<std::int64_t, double>& FrameCopySeconds() {
  static std::map<std::int64_t, double> m;
  return m;
}

double CpuSecondsSince(std::clock_t c0, const benchmark::State& state) {
  return static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC /
         static_cast<double>(std::max<std::int64_t>(1, state.iterations()));
}

// Baseline: copy one frame's buffers (float depth, int32 instance, 3-byte rgb), as a renderer
// that only wrote its output once would at least cost.
void BM_SimStep_Baseline_FrameCopy(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0) * state.range(1));
  const std::vector<float> depth(n, 1.5F);
  const std::vector<std::int32_t> instance(n, -2);
  const std::vector<std::uint8_t> rgb(3 * n, 200);
  std::vector<float> depth_out(n);
  std::vector<std::int32_t> instance_out(n);
  std::vector<std::uint8_t> rgb_out(3 * n);
  const std::clock_t c0 = std::clock();
  for (auto _ : state) {
    std::copy(depth.begin(), depth.end(), depth_out.begin());
    std::copy(instance.begin(), instance.end(), instance_out.begin());
    std::copy(rgb.begin(), rgb.end(), rgb_out.begin());
    benchmark::DoNotOptimize(depth_out.data());
    benchmark::DoNotOptimize(instance_out.data());
    benchmark::DoNotOptimize(rgb_out.data());
    benchmark::ClobberMemory();
  }
  FrameCopySeconds()[state.range(0)] = CpuSecondsSince(c0, state);
  state.SetLabel(std::to_string(state.range(0)) + "x" + std::to_string(state.range(1)));
}
BENCHMARK(BM_SimStep_Baseline_FrameCopy)
    ->Args({160, 120})
    ->Args({640, 480})
    ->Unit(benchmark::kMicrosecond);

void BM_SimStep(benchmark::State& state) {
  rs::SimConfig config;
  config.camera.width = static_cast<int>(state.range(0));
  config.camera.height = static_cast<int>(state.range(1));
  config.color = state.range(2) != 0;
  auto world = rs::World::Build(HouseScene(), config);
  rs::EpisodeConfig ec{.count = 1, .random_seed = 1};
  auto ep = rs::GenerateEpisode(*world, ec, 0);
  rs::Simulator sim(*world, 1);
  sim.Reset(ep->start);
  int i = 0;
  const std::clock_t c0 = std::clock();
  reasonnavi::Observation obs;
  for (auto _ : state) {
    obs = sim.Observe(std::move(obs));  // Depth (+ colour) render + detector.
    benchmark::DoNotOptimize(obs.depth.depth_m.data());
    sim.Step((i++ % 4 == 3) ? reasonnavi::Action::kMoveForward : reasonnavi::Action::kTurnLeft);
    if (sim.done()) sim.Reset(ep->start);
  }
  const double per_step = CpuSecondsSince(c0, state);
  std::string label = std::to_string(config.camera.width) + "x" +
                      std::to_string(config.camera.height) + (config.color ? " colour" : " depth");
  if (auto it = FrameCopySeconds().find(state.range(0)); it != FrameCopySeconds().end()) {
    char ratio[48];
    std::snprintf(ratio, sizeof ratio, " %.1fx frame copy", per_step / it->second);
    label += ratio;
  }
  auto& off = ColourOffSeconds();
  if (!config.color) {
    off[state.range(0)] = per_step;
  } else if (auto it = off.find(state.range(0)); it != off.end() && it->second > 0) {
    char ratio[48];
    std::snprintf(ratio, sizeof ratio, " %.2fx colour-off", per_step / it->second);
    label += ratio;
  }
  state.SetLabel(label);
}
BENCHMARK(BM_SimStep)
    ->Args({160, 120, 0})
    ->Args({160, 120, 1})
    ->Args({640, 480, 0})
    ->Args({640, 480, 1})
    ->Unit(benchmark::kMicrosecond);

// The seeded detector asked through core's Detector interface (as the executor does): it
// reuses the instance buffer Observe rendered at the frame's pose. Label: its cost as a
// fraction of a colour step of the same size measured in the same loop.
void BM_SeededDetector(benchmark::State& state) {
  rs::SimConfig config;
  config.camera.width = static_cast<int>(state.range(0));
  config.camera.height = static_cast<int>(state.range(1));
  config.detections = false;
  auto world = rs::World::Build(HouseScene(), config);
  rs::EpisodeConfig ec{.count = 1, .random_seed = 1};
  auto ep = rs::GenerateEpisode(*world, ec, 0);
  rs::Simulator sim(*world, 1);
  rs::SeededDetector detector(*world, 1);
  sim.Reset(ep->start);
  int i = 0;
  double observe_s = 0.0, detect_s = 0.0;
  reasonnavi::Observation obs;
  for (auto _ : state) {
    const std::clock_t c0 = std::clock();
    obs = sim.Observe(std::move(obs));
    const std::clock_t c1 = std::clock();
    auto found = detector.Detect(obs);
    const std::clock_t c2 = std::clock();
    benchmark::DoNotOptimize(found);
    observe_s += static_cast<double>(c1 - c0);
    detect_s += static_cast<double>(c2 - c1);
    sim.Step((i++ % 4 == 3) ? reasonnavi::Action::kMoveForward : reasonnavi::Action::kTurnLeft);
    if (sim.done()) sim.Reset(ep->start);
  }
  char label[64];
  std::snprintf(label, sizeof label, "%dx%d detect/observe %.2f", config.camera.width,
                config.camera.height, observe_s > 0 ? detect_s / observe_s : 0.0);
  state.SetLabel(label);
}
BENCHMARK(BM_SeededDetector)->Args({160, 120})->Args({640, 480})->Unit(benchmark::kMicrosecond);

void BM_EpisodesOraclePath(benchmark::State& state) {
  const std::vector<rs::Scene> scenes = {HouseScene(),
                                         rs::GenerateHouse({.random_seed = 11, .rooms = 4})->scene};
  rs::EvalConfig config;
  config.episodes = 20;
  config.jobs = static_cast<int>(state.range(0));
  config.keep_trajectories = false;
  rs::AgentFactory factory =
      [](const rs::EpisodeContext& c) -> reasonnavi::Result<std::unique_ptr<reasonnavi::Agent>> {
    return rs::MakeOraclePathAgent(c);
  };
  double sr = 0;
  for (auto _ : state) {
    auto r = rs::RunEvaluation(scenes, config, factory);
    sr = r->summary.success_rate;
  }
  state.SetItemsProcessed(state.iterations() * config.episodes);
  state.counters["SR"] = sr;
}
BENCHMARK(BM_EpisodesOraclePath)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);

// ---- shortest path on the largest Moving AI map ----

std::filesystem::path MovingAi() {
  if (const char* env = std::getenv("REASONNAVI_DATA_DIR"))
    return std::filesystem::path(env) / "movingai";
  return std::filesystem::path(REASONNAVI_DEFAULT_SHARED_DATA_DIR) / "movingai";
}

struct MapData {
  rs::MovingAiMap map;
  std::vector<rs::MovingAiProblem> problems;
};

const MapData& Largest() {
  // All 512x512 maps tie on cells; maze512-32-0 has the most passable cells (253,840).
  static const MapData kData = [] {
    MapData d;
    d.map = *rs::LoadMovingAiMap(MovingAi() / "maze" / "maze512-32-0.map");
    auto p = *rs::LoadMovingAiScenario(MovingAi() / "maze" / "maze512-32-0.map.scen");
    // The 200 longest problems.
    d.problems.assign(p.end() - 200, p.end());
    return d;
  }();
  return kData;
}

// Baseline: textbook Dijkstra with std::priority_queue of (double, int), early exit at the goal.
double PlainDijkstra(const rs::GridGraph& g, reasonnavi::Cell s, reasonnavi::Cell t,
                     std::vector<double>& dist) {
  const int rows = g.rows(), cols = g.cols();
  dist.assign(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols),
              std::numeric_limits<double>::infinity());
  using E = std::pair<double, int>;
  std::priority_queue<E, std::vector<E>, std::greater<E>> q;
  const int si = g.Index(s), ti = g.Index(t);
  dist[static_cast<std::size_t>(si)] = 0;
  q.push({0, si});
  const int dr[8] = {-1, 1, 0, 0, -1, -1, 1, 1}, dc[8] = {0, 0, -1, 1, -1, 1, -1, 1};
  while (!q.empty()) {
    auto [d, u] = q.top();
    q.pop();
    if (d > dist[static_cast<std::size_t>(u)]) continue;
    if (u == ti) return d;
    const int r = u / cols, c = u % cols;
    for (int k = 0; k < 8; ++k) {
      const int nr = r + dr[k], nc = c + dc[k];
      if (nr < 0 || nc < 0 || nr >= rows || nc >= cols || !g.passable(nr * cols + nc)) continue;
      double w = 1.0;
      if (k >= 4) {
        if (!g.passable(r * cols + nc) || !g.passable(nr * cols + c)) continue;
        w = std::sqrt(2.0);
      }
      const int v = nr * cols + nc;
      if (d + w < dist[static_cast<std::size_t>(v)]) {
        dist[static_cast<std::size_t>(v)] = d + w;
        q.push({d + w, v});
      }
    }
  }
  return -1;
}

void BM_ShortestPath_Baseline_PlainDijkstra(benchmark::State& state) {
  const MapData& d = Largest();
  std::vector<double> dist;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& p = d.problems[i++ % d.problems.size()];
    benchmark::DoNotOptimize(
        PlainDijkstra(d.map.graph, {p.start_y, p.start_x}, {p.goal_y, p.goal_x}, dist));
  }
  state.SetLabel("maze512-32-0, 200 longest problems");
}
BENCHMARK(BM_ShortestPath_Baseline_PlainDijkstra)->Unit(benchmark::kMillisecond);

void BM_ShortestPath_AStar(benchmark::State& state) {
  const MapData& d = Largest();
  rs::ShortestPathSolver solver(d.map.graph);
  std::size_t i = 0;
  double bad = 0;
  for (auto _ : state) {
    const auto& p = d.problems[i++ % d.problems.size()];
    const double got = solver.Distance({p.start_y, p.start_x}, {p.goal_y, p.goal_x}).value_or(-1);
    bad += std::abs(got - p.optimal_length) > 1e-5 * p.optimal_length ? 1 : 0;
  }
  state.counters["mismatches"] = bad;
  state.SetLabel("maze512-32-0, 200 longest problems");
}
BENCHMARK(BM_ShortestPath_AStar)->Unit(benchmark::kMillisecond);

void BM_ShortestPath_FullSweep(benchmark::State& state) {
  const MapData& d = Largest();
  rs::ShortestPathSolver solver(d.map.graph);
  const auto& p = d.problems.front();
  for (auto _ : state) {
    auto f = solver.Field({{p.start_y, p.start_x}});
    benchmark::DoNotOptimize(f.distance.data());
  }
}
BENCHMARK(BM_ShortestPath_FullSweep)->Unit(benchmark::kMillisecond);

void BM_ShortestPath_Baseline_FullSweep(benchmark::State& state) {
  const MapData& d = Largest();
  std::vector<double> dist;
  const auto& p = d.problems.front();
  for (auto _ : state) {
    benchmark::DoNotOptimize(PlainDijkstra(d.map.graph, {p.start_y, p.start_x}, {-5, -5}, dist));
  }
}
BENCHMARK(BM_ShortestPath_Baseline_FullSweep)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
