// Per-step compute of the executor, broken down into map update, distance field, planning
// (amortised over the replanning period T) and VFH*, at 160x120 and 640x480 depth.
//
// Setup: the reference benchmark house (20 m x 15 m at 5 cm, 3 x 2 rooms, six 0.9 m doors,
// six furniture boxes; local_planning.md §5.3) in the offline test world of tests/fakes. A
// Navigator drives from the lower-left room to the bed in the upper-right room once per
// resolution; its observations are recorded and then replayed to time each stage alone.
// Timings are wall-clock medians of Google Benchmark repetitions on this machine; each stage is
// also reported as a ratio to an in-process baseline (one pass over the depth frame).
//
//   build-executor/bench/reasonnavi_bench_executor --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true   (one command line)
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <numeric>

#include "grid_world.hpp"
#include "reasonnavi/executor/navigator.hpp"

namespace {

using namespace reasonnavi;
using namespace reasonnavi::executor;
using reasonnavi::testing::GridWorld;

struct Recording {
  std::vector<Observation> observations;
  std::vector<Pose2> poses;
  std::vector<Point2> waypoints;
  int replans = 0;
  NavStatus status = NavStatus::kRunning;
};

const GoalCandidate kGoal{.position = {17.5, 11.0}};
const Pose2 kStart{.x = 1.5, .y = 1.5, .yaw = 0.0};

const Recording& Record(int width) {
  static std::map<int, std::unique_ptr<Recording>> cache;
  auto& slot = cache[width];
  if (slot) return *slot;
  slot = std::make_unique<Recording>();
  GridWorld world(testing::HouseGrid(), testing::HouseFurniture(), kStart,
                  testing::HabitatIntrinsics(width, width * 3 / 4));
  auto nav = Navigator::Create(testing::HouseGrid(), {kGoal}, "bed");
  for (int i = 0; i < 500; ++i) {
    Observation obs = world.Observe();
    StepResult r = nav->Step(obs);
    slot->observations.push_back(obs);
    slot->poses.push_back(obs.pose);
    slot->waypoints.push_back(r.debug.waypoint);
    slot->replans += r.debug.replanned ? 1 : 0;
    slot->status = r.status;
    world.Apply(r.action);
    if (r.status != NavStatus::kRunning) break;
  }
  return *slot;
}

void BM_BaselineDepthPass(benchmark::State& state) {
  const Recording& rec = Record(static_cast<int>(state.range(0)));
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& d = rec.observations[i++ % rec.observations.size()].depth.depth_m;
    benchmark::DoNotOptimize(std::accumulate(d.begin(), d.end(), 0.0f));
  }
}

void BM_MapUpdate(benchmark::State& state) {
  const Recording& rec = Record(static_cast<int>(state.range(0)));
  auto map = OccupancyMap::Create(testing::HouseGrid());
  std::size_t i = 0;
  for (auto _ : state) {
    const Observation& o = rec.observations[i++ % rec.observations.size()];
    benchmark::DoNotOptimize(map->Integrate(o.depth, o.intrinsics, o.pose));
  }
  state.counters["frames"] = static_cast<double>(rec.observations.size());
}

OccupancyMap MappedHouse(const Recording& rec) {
  auto map = OccupancyMap::Create(testing::HouseGrid());
  for (const Observation& o : rec.observations) (void)map->Integrate(o.depth, o.intrinsics, o.pose);
  return std::move(*map);
}

void BM_DistanceField(benchmark::State& state) {
  const Recording& rec = Record(static_cast<int>(state.range(0)));
  const OccupancyMap map = MappedHouse(rec);
  for (auto _ : state) {
    auto cost = CostMap::Compute(map);
    benchmark::DoNotOptimize(cost);
  }
}

// One full plan from the start room to the bed room, divided by T = 8 (amortised per step).
void BM_PlanningAmortised(benchmark::State& state) {
  const Recording& rec = Record(static_cast<int>(state.range(0)));
  const OccupancyMap map = MappedHouse(rec);
  const CostMap cost = *CostMap::Compute(map);
  GlobalPlanner planner;
  int solved = 0, runs = 0;
  for (auto _ : state) {
    auto plan = planner.Plan(cost, kStart.position(), {17.5, 11.0});
    solved += plan && plan->status == PlanStatus::kSolved ? 1 : 0;
    ++runs;
  }
  state.counters["solved_frac"] = runs ? double(solved) / runs : 0.0;
  state.SetItemsProcessed(state.iterations() * 8);  // items/s = steps/s at T = 8
}

void BM_Vfh(benchmark::State& state) {
  const Recording& rec = Record(static_cast<int>(state.range(0)));
  const OccupancyMap map = MappedHouse(rec);
  const CostMap cost = *CostMap::Compute(map);
  VfhStar vfh;
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % rec.poses.size();
    benchmark::DoNotOptimize(vfh.Select(map, cost, rec.poses[k], rec.waypoints[k], 0.0));
  }
}

// The whole Navigator::Step replayed over the recorded episode (fresh navigator per pass).
void BM_NavigatorStep(benchmark::State& state) {
  const Recording& rec = Record(static_cast<int>(state.range(0)));
  auto nav = std::make_unique<Navigator>(*Navigator::Create(testing::HouseGrid(), {kGoal}, "bed"));
  std::size_t i = 0;
  double map_ms = 0, df_ms = 0, plan_ms = 0, local_ms = 0, total_ms = 0;
  std::int64_t n = 0;
  for (auto _ : state) {
    if (i == rec.observations.size()) {
      state.PauseTiming();
      nav = std::make_unique<Navigator>(*Navigator::Create(testing::HouseGrid(), {kGoal}, "bed"));
      i = 0;
      state.ResumeTiming();
    }
    StepResult r = nav->Step(rec.observations[i++]);
    map_ms += r.debug.timings.map_update_ms;
    df_ms += r.debug.timings.distance_field_ms;
    plan_ms += r.debug.timings.planning_ms;
    local_ms += r.debug.timings.local_ms;
    total_ms += r.debug.timings.total_ms;
    ++n;
  }
  state.counters["map_ms"] = map_ms / double(n);
  state.counters["dfield_ms"] = df_ms / double(n);
  state.counters["plan_ms_amort"] = plan_ms / double(n);
  state.counters["local_ms"] = local_ms / double(n);
  state.counters["total_ms"] = total_ms / double(n);
  state.counters["episode_steps"] = static_cast<double>(rec.observations.size());
  state.counters["episode_replans"] = rec.replans;
  state.counters["episode_reached"] = rec.status == NavStatus::kReached ? 1 : 0;
}

}  // namespace

BENCHMARK(BM_BaselineDepthPass)->Arg(160)->Arg(640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MapUpdate)->Arg(160)->Arg(640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DistanceField)->Arg(160)->Arg(640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlanningAmortised)->Arg(160)->Arg(640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Vfh)->Arg(160)->Arg(640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NavigatorStep)->Arg(160)->Arg(640)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
