// Global planner quality and time against the 8-connected grid geodesic (issue 13 item 3).
//
//   build/bench/reasonnavi_bench_planner [--data DIR] [--houses K] [--pairs N] [--seed S]
//                                        [--only GROUP] [--no-previous] [--detail]
//
// Maps: K generated houses (sim::GenerateHouse, seeds 1..K, 5..8 rooms; the walls only), the
// ROS maps of ros_maps/ and Moving AI maps (room, maze, dao, da2, street) with their scenario
// files (problems spread over the buckets). The data dir is --data, else $REASONNAVI_DATA_DIR,
// else ../shared/data beside the checkout; without it only the houses run (said on stderr).
//
// For each start/goal pair, on the same CostMap: the 8-connected geodesic by length (kLength)
// and by cost (kCost, the planner's objective on the grid), both from executor/grid_geodesic,
// then the default GlobalPlanner (warm start + corridor RRTConnect + shortcutting) and the
// previous default (free RRTConnect, 8 attempts). Reported per map group:
//   - length ratio: planner length / kLength geodesic length, share <= 1.05, median, p95, max;
//   - cost ratio: planner cost / kCost geodesic cost, the same;
//   - time per plan as a ratio to the kLength A* in the same process (and the A* time in ms);
//   - how often the shortcut geodesic beat every RRTConnect attempt;
//   - determinism: every plan is repeated with a fresh planner and must give the same path.
// Moving AI maps use 0.25 m cells, a robot radius of 0.4 cells and no inflation, so every free
// cell is valid and the kLength geodesic must equal the scenario's optimal length (checked and
// reported as the number of mismatches). Houses and ROS maps use the executor's CostConfig.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "reasonnavi/executor/cost_map.hpp"
#include "reasonnavi/executor/global_planner.hpp"
#include "reasonnavi/executor/grid_geodesic.hpp"
#include "reasonnavi/preprocess/map_loading.hpp"
#include "reasonnavi/sim/scene_generation.hpp"
#include "reasonnavi/sim/shortest_path.hpp"

namespace {

using namespace reasonnavi;
using namespace reasonnavi::executor;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string data;
  int houses = 6;
  int pairs = 30;  // Start/goal pairs per map.
  std::uint64_t seed = 1;
  std::string only;      // Run only this map group (houses, ros_maps, movingai); all if empty.
  bool previous = true;  // Also run the previous default (free RRTConnect).
  bool detail = false;   // Print every plan longer than 1.05 x the kLength geodesic.
};

struct Problem {
  Point2 start, goal;
  double optimal_m = -1.0;  // Moving AI optimal length [m]; < 0 if none.
};

struct MapCase {
  std::string group;  // houses, ros_maps, movingai.
  std::string name;
  CostMap cost;
  std::vector<Problem> problems;
};

fs::path DataDir(const std::string& flag) {
  if (!flag.empty()) return flag;
  if (const char* env = std::getenv("REASONNAVI_DATA_DIR"); env != nullptr && *env != '\0')
    return env;
  return REASONNAVI_DEFAULT_SHARED_DATA_DIR;
}

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// Random pairs of valid cells of the largest reachable region, at least 2 m apart by geodesic.
std::vector<Problem> RandomPairs(const CostMap& cost, int n, std::uint64_t seed) {
  const GridFrame& f = cost.frame();
  std::vector<Cell> valid;
  for (int r = 0; r < f.rows; ++r) {
    for (int c = 0; c < f.cols; ++c) {
      if (cost.IsValid({r, c})) valid.push_back({r, c});
    }
  }
  std::vector<Problem> out;
  if (valid.empty()) return out;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, valid.size() - 1);
  for (int tries = 0; tries < 50 * n && static_cast<int>(out.size()) < n; ++tries) {
    const Point2 a = f.CellCenter(valid[pick(rng)]);
    const Point2 b = f.CellCenter(valid[pick(rng)]);
    const auto g = ShortestGridPath(cost, a, b, GeodesicWeight::kLength);
    if (g && g->length_m >= 2.0) out.push_back({a, b});
  }
  return out;
}

Result<MapCase> GridCase(std::string group, std::string name, const OccupancyGrid& grid,
                         const CostConfig& config, int pairs, std::uint64_t seed) {
  MapCase m{.group = std::move(group), .name = std::move(name)};
  RN_ASSIGN_OR_RETURN(m.cost, CostMap::Compute(grid, config));
  m.problems = RandomPairs(m.cost, pairs, seed);
  return m;
}

// A Moving AI map as a 0.05 m grid, problems spread evenly over its scenario file.
Result<MapCase> MovingAiCase(const fs::path& map_path, int pairs) {
  RN_ASSIGN_OR_RETURN(sim::MovingAiMap map, sim::LoadMovingAiMap(map_path));
  RN_ASSIGN_OR_RETURN(std::vector<sim::MovingAiProblem> scen,
                      sim::LoadMovingAiScenario(map_path.string() + ".scen"));
  constexpr double kRes = 0.25;  // Coarse cells: 5 samples per cell along a checked segment.
  OccupancyGrid grid{.frame = {.rows = map.height, .cols = map.width, .resolution_m = kRes}};
  grid.cells.resize(grid.frame.size());
  for (std::size_t i = 0; i < grid.cells.size(); ++i) {
    grid.cells[i] =
        map.graph.passable(static_cast<int>(i)) ? CellState::kFree : CellState::kOccupied;
  }
  const CostConfig config{.robot_radius_m = 0.4 * kRes,
                          .inflation_radius_m = 0.4 * kRes,
                          .inflation_weight = 0.0,
                          .unknown_penalty = 0.0};
  MapCase m{.group = "movingai",
            .name = map_path.parent_path().filename().string() + "/" + map_path.stem().string()};
  RN_ASSIGN_OR_RETURN(m.cost, CostMap::Compute(grid, config));
  const std::size_t stride =
      std::max<std::size_t>(1, scen.size() / static_cast<std::size_t>(pairs));
  for (std::size_t i = stride / 2; i < scen.size() && static_cast<int>(m.problems.size()) < pairs;
       i += stride) {
    const sim::MovingAiProblem& p = scen[i];
    if (p.optimal_length < 2.0) continue;
    m.problems.push_back({.start = grid.frame.CellCenter({p.start_y, p.start_x}),
                          .goal = grid.frame.CellCenter({p.goal_y, p.goal_x}),
                          .optimal_m = p.optimal_length * kRes});
  }
  return m;
}

Result<std::vector<MapCase>> LoadCases(const Options& o) {
  std::vector<MapCase> cases;
  for (int s = 1; s <= o.houses; ++s) {
    sim::HouseConfig hc{.random_seed = static_cast<std::uint64_t>(s), .rooms = 5 + (s - 1) % 4};
    RN_ASSIGN_OR_RETURN(sim::GeneratedScene house, sim::GenerateHouse(hc));
    RN_ASSIGN_OR_RETURN(MapCase m, GridCase("houses", "house" + std::to_string(s),
                                            house.scene.walls, {}, o.pairs, o.seed + s));
    cases.push_back(std::move(m));
  }
  const fs::path data = DataDir(o.data);
  if (!fs::is_directory(data / "ros_maps") || !fs::is_directory(data / "movingai")) {
    std::fprintf(stderr, "WARNING: no ros_maps/ or movingai/ under %s: houses only\n",
                 data.string().c_str());
    return cases;
  }
  for (const char* name : {"pal_small_house", "turtlebot3_world", "nav2_depot", "willow_2010"}) {
    for (const auto& entry : fs::directory_iterator(data / "ros_maps" / name)) {
      if (entry.path().extension() != ".yaml") continue;
      RN_ASSIGN_OR_RETURN(FloorPlan plan, preprocess::LoadRosMap(entry.path()));
      RN_ASSIGN_OR_RETURN(MapCase m, GridCase("ros_maps", name, plan.grid, {}, o.pairs, o.seed));
      cases.push_back(std::move(m));
      break;
    }
  }
  for (const char* rel : {"room/8room_000.map", "dao/den312d.map", "da2/ht_chantry.map",
                          "street/Berlin_0_256.map", "maze/maze512-32-0.map"}) {
    RN_ASSIGN_OR_RETURN(MapCase m, MovingAiCase(data / "movingai" / rel, o.pairs));
    cases.push_back(std::move(m));
  }
  return cases;
}

struct Sample {
  double length_ratio = 0.0, cost_ratio = 0.0;
  double cost_geodesic_length_ratio = 0.0;  // kCost geodesic length / kLength geodesic length.
  double legacy_length_ratio = 0.0;
  double plan_ms = 0.0, legacy_ms = 0.0, astar_ms = 0.0, cost_astar_ms = 0.0;
  bool warm_won = false, deterministic = true, optimal_mismatch = false, solved = true;
};

// The previous default (free RRTConnect, 8 attempts): its length ratio, and its time in `s`.
double PreviousDefaultRatio(const MapCase& m, const Problem& p, double geodesic_m, Sample& s) {
  PlannerConfig legacy_cfg{.attempts = 8, .warm_start = false};
  GlobalPlanner legacy(legacy_cfg);
  const auto t0 = Clock::now();
  const auto old = legacy.Plan(m.cost, p.start, p.goal);
  s.legacy_ms = Ms(t0, Clock::now());
  return old && old->status == PlanStatus::kSolved ? old->length_m / geodesic_m
                                                   : std::numeric_limits<double>::infinity();
}

std::optional<Sample> Measure(const Options& o, const MapCase& m, const Problem& p) {
  Sample s;
  auto t0 = Clock::now();
  const auto length_geo = ShortestGridPath(m.cost, p.start, p.goal, GeodesicWeight::kLength);
  auto t1 = Clock::now();
  const auto cost_geo = ShortestGridPath(m.cost, p.start, p.goal, GeodesicWeight::kCost);
  const auto t2 = Clock::now();
  if (!length_geo || !cost_geo) return std::nullopt;
  s.astar_ms = Ms(t0, t1);
  s.cost_astar_ms = Ms(t1, t2);
  s.cost_geodesic_length_ratio = cost_geo->length_m / length_geo->length_m;
  if (p.optimal_m >= 0.0) s.optimal_mismatch = std::abs(length_geo->length_m - p.optimal_m) > 1e-3;
  GlobalPlanner planner, again;
  t0 = Clock::now();
  const auto plan = planner.Plan(m.cost, p.start, p.goal);
  t1 = Clock::now();
  s.plan_ms = Ms(t0, t1);
  const auto repeat = again.Plan(m.cost, p.start, p.goal);
  if (o.previous) s.legacy_length_ratio = PreviousDefaultRatio(m, p, length_geo->length_m, s);
  if (!plan || plan->status != PlanStatus::kSolved) {
    s.solved = false;
    return s;
  }
  s.length_ratio = plan->length_m / length_geo->length_m;
  s.cost_ratio = plan->cost / cost_geo->cost;
  s.warm_won = plan->warm_start_won;
  s.deterministic = repeat && repeat->path == plan->path;
  if (o.detail && s.length_ratio > 1.05) {
    std::printf(
        "long plan %s (%.2f, %.2f) -> (%.2f, %.2f): length x%.4f, cost x%.4f, kCost geodesic "
        "length x%.4f, %s won, %d iterations\n",
        m.name.c_str(), p.start.x, p.start.y, p.goal.x, p.goal.y, s.length_ratio, s.cost_ratio,
        s.cost_geodesic_length_ratio, s.warm_won ? "warm start" : "RRTConnect", plan->iterations);
  }
  return s;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
}

double ShareWithin(const std::vector<double>& v, double limit) {
  if (v.empty()) return 0.0;
  return static_cast<double>(
             std::count_if(v.begin(), v.end(), [&](double x) { return x <= limit; })) /
         static_cast<double>(v.size());
}

double Sum(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s;
}

void PrintRatioRow(const char* what, const std::vector<double>& v) {
  std::printf("  %-34s share<=1.05 %.3f  median %.4f  p95 %.4f  max %.4f\n", what,
              ShareWithin(v, 1.05), Quantile(v, 0.5), Quantile(v, 0.95), Quantile(v, 1.0));
}

void Report(const Options& o, const std::string& group, const std::vector<Sample>& samples) {
  std::vector<double> len, cst, cost_geo_len, legacy, plan_ms, legacy_ms, astar_ms, cost_astar_ms;
  int warm = 0, nondet = 0, mismatch = 0, unsolved = 0;
  for (const Sample& s : samples) {
    astar_ms.push_back(s.astar_ms);
    cost_astar_ms.push_back(s.cost_astar_ms);
    plan_ms.push_back(s.plan_ms);
    legacy_ms.push_back(s.legacy_ms);
    mismatch += s.optimal_mismatch ? 1 : 0;
    if (!s.solved) {
      ++unsolved;
      continue;
    }
    len.push_back(s.length_ratio);
    cst.push_back(s.cost_ratio);
    legacy.push_back(s.legacy_length_ratio);
    cost_geo_len.push_back(s.cost_geodesic_length_ratio);
    warm += s.warm_won ? 1 : 0;
    nondet += s.deterministic ? 0 : 1;
  }
  std::printf(
      "%s: %zu plans, %d unsolved, %d not deterministic, geodesic beat RRTConnect in %d, "
      "Moving AI optimal-length mismatches %d\n",
      group.c_str(), samples.size(), unsolved, nondet, warm, mismatch);
  PrintRatioRow("length / kLength geodesic", len);
  PrintRatioRow("cost / kCost geodesic", cst);
  PrintRatioRow("kCost geodesic: length / kLength", cost_geo_len);
  if (o.previous) PrintRatioRow("previous default: length / kLength", legacy);
  const double astar = Sum(astar_ms);
  std::printf("  time per plan: A* %.2f ms; cost A* x%.2f; planner x%.2f (mean %.2f ms)",
              astar / static_cast<double>(std::max<std::size_t>(1, samples.size())),
              Sum(cost_astar_ms) / astar, Sum(plan_ms) / astar,
              Sum(plan_ms) / static_cast<double>(std::max<std::size_t>(1, samples.size())));
  if (o.previous) std::printf("; previous default x%.2f", Sum(legacy_ms) / astar);
  std::printf(" (ratios to the length A*, summed over the plans)\n");
}

}  // namespace

// CLI11 and the standard library may throw; an exception that escapes ends the benchmark run.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  Options o;
  CLI::App app("Global planner length and time against the 8-connected grid geodesic");
  app.add_option("--data", o.data,
                 "Shared data dir (default $REASONNAVI_DATA_DIR, else ../shared/data)");
  app.add_option("--houses", o.houses, "Generated houses (seeds 1..K)")->default_val(o.houses);
  app.add_option("--pairs", o.pairs, "Start/goal pairs per map")
      ->default_val(o.pairs)
      ->check(CLI::PositiveNumber);
  app.add_option("--seed", o.seed, "Seed of the random pairs")->default_val(o.seed);
  app.add_option("--only", o.only, "Run only this map group: houses, ros_maps or movingai")
      ->check(CLI::IsMember({"houses", "ros_maps", "movingai"}));
  app.add_flag("!--no-previous", o.previous,
               "Skip the previous default (free RRTConnect); its rows then read 0");
  app.add_flag("--detail", o.detail, "Print every plan longer than 1.05 x the kLength geodesic");
  CLI11_PARSE(app, argc, argv);
  auto cases = LoadCases(o);
  if (!cases) {
    std::fprintf(stderr, "error: %s\n", ToString(cases.error()).c_str());
    return 1;
  }
  std::vector<std::string> groups;
  std::vector<std::vector<Sample>> by_group;
  std::vector<Sample> all;
  for (const MapCase& m : *cases) {
    if (!o.only.empty() && m.group != o.only) continue;
    auto it = std::find(groups.begin(), groups.end(), m.group);
    if (it == groups.end()) {
      groups.push_back(m.group);
      by_group.emplace_back();
      it = groups.end() - 1;
    }
    int n = 0;
    for (const Problem& p : m.problems) {
      if (std::optional<Sample> s = Measure(o, m, p)) {
        by_group[static_cast<std::size_t>(it - groups.begin())].push_back(*s);
        all.push_back(*s);
        ++n;
      }
    }
    std::fprintf(stderr, "%s/%s: %d plans (%dx%d cells)\n", m.group.c_str(), m.name.c_str(), n,
                 m.cost.frame().rows, m.cost.frame().cols);
  }
  for (std::size_t g = 0; g < groups.size(); ++g) Report(o, groups[g], by_group[g]);
  Report(o, "all", all);
  return 0;
}
