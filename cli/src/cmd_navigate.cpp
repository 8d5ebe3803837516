// `reasonnavi navigate site.db --goal bed --scene scenes/house_007/scene.json --out run/`: one
// episode of cached deployment in the evaluation world. The waypoint comes from the bundle
// (a human override first, then the cached decision; no network), or from an eval reasoner
// with --reasoner; the executor drives the simulated robot; the run directory gets
// trajectory.png, online_map.png (the robot's final occupancy map), steps.csv and episode.json.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "commands.hpp"
#include "detector_flags.hpp"
#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/cache/decision_store.hpp"
#include "reasonnavi/executor/navigator.hpp"
#include "reasonnavi/preprocess/image_io.hpp"
#include "reasonnavi/preprocess/map_loading.hpp"
#include "reasonnavi/sim/episodes.hpp"
#include "reasonnavi/sim/evaluation.hpp"
#include "reasonnavi/sim/world.hpp"
#include "reasonnavi_agent.hpp"

namespace reasonnavi::cli {
namespace {

struct NavigateOptions {
  std::string bundle;
  std::string goal;
  std::string scene;
  std::string out;
  std::string map;  // Map name in the bundle; default: the scene's name or the only map.
  std::string reasoner = "cached";
  std::vector<double> start;  // x y yaw; default: a fixed or generated episode.
  int episode_index = 0;
  bool paper_mode = false;
  bool noisy_detector = false;  // Alias of --detector default.
  DetectorFlags detector;       // Default preset: perfect.
};

// Scene maps through the preprocess loaders; unknown cells are walls (sim's convention).
sim::MapLoader NavigateMapLoader() {
  return [](const sim::MapRef& ref) -> Result<OccupancyGrid> {
    Result<FloorPlan> plan = MakeError(ErrorCode::kInternal, "unreachable");
    switch (ref.kind) {
      case sim::MapRefKind::kImage: {
        preprocess::ImageLoadConfig cfg;
        cfg.resolution_m = ref.resolution_m;
        cfg.origin = ref.origin;
        plan = preprocess::LoadImageMap(ref.path, cfg);
        break;
      }
      case sim::MapRefKind::kYaml:
        plan = preprocess::LoadRosMap(ref.path);
        break;
      case sim::MapRefKind::kDxf: {
        preprocess::DxfLoadConfig cfg;
        if (ref.has_resolution) cfg.resolution_m = ref.resolution_m;
        plan = preprocess::LoadDxfMap(ref.path, cfg);
        break;
      }
    }
    if (!plan) return plan.error();
    OccupancyGrid grid = std::move(plan->grid);
    for (CellState& c : grid.cells) {
      if (c == CellState::kUnknown) c = CellState::kOccupied;
    }
    return grid;
  };
}

// Draws the static map, objects (targets green), path (red), start (blue) and waypoint(s).
Image TrajectoryImage(const sim::World& world, const sim::Episode& episode,
                      const std::vector<Pose2>& trajectory,
                      const std::vector<executor::GoalCandidate>& candidates) {
  const GridFrame& f = world.frame();
  const int scale = std::max(1, 900 / std::max(f.rows, f.cols) + 1);
  Image img{.width = f.cols * scale, .height = f.rows * scale, .channels = 3};
  img.pixels.assign(img.size_bytes(), 255);
  auto put = [&](int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
    const std::size_t i = (static_cast<std::size_t>(y) * img.width + x) * 3;
    img.pixels[i] = r;
    img.pixels[i + 1] = g;
    img.pixels[i + 2] = b;
  };
  const auto& objects = world.object_raster();
  for (int r = 0; r < f.rows; ++r) {
    for (int c = 0; c < f.cols; ++c) {
      std::uint8_t col[3] = {255, 255, 255};
      const int obj = objects.at(r, c);
      if (world.scene().walls.at({r, c}) != CellState::kFree) {
        col[0] = col[1] = col[2] = 40;
      } else if (obj >= 0) {
        const bool target =
            std::find(episode.targets.begin(), episode.targets.end(), obj) != episode.targets.end();
        if (target) {
          col[0] = 40;
          col[1] = 180;
          col[2] = 60;
        } else {
          col[0] = col[1] = col[2] = 170;
        }
      }
      for (int dy = 0; dy < scale; ++dy)
        for (int dx = 0; dx < scale; ++dx)
          put(c * scale + dx, r * scale + dy, col[0], col[1], col[2]);
    }
  }
  auto to_px = [&](Point2 p) {
    const Point2 uv = f.WorldToImage(p);
    return std::pair<int, int>{static_cast<int>(uv.x * scale), static_cast<int>(uv.y * scale)};
  };
  auto disc = [&](Point2 p, int radius, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    const auto [x, y] = to_px(p);
    for (int dy = -radius; dy <= radius; ++dy)
      for (int dx = -radius; dx <= radius; ++dx)
        if (dx * dx + dy * dy <= radius * radius) put(x + dx, y + dy, r, g, b);
  };
  for (std::size_t i = 1; i < trajectory.size(); ++i) {
    const auto [x0, y0] = to_px(trajectory[i - 1].position());
    const auto [x1, y1] = to_px(trajectory[i].position());
    const int n = std::max({std::abs(x1 - x0), std::abs(y1 - y0), 1});
    for (int k = 0; k <= n; ++k) {
      const int x = x0 + (x1 - x0) * k / n;
      const int y = y0 + (y1 - y0) * k / n;
      for (int w = -1; w <= 1; ++w) {
        put(x + w, y, 220, 30, 30);
        put(x, y + w, 220, 30, 30);
      }
    }
  }
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    disc(candidates[i].position, i == 0 ? 3 * scale / 2 + 3 : scale + 2, 250, 160, 0);
  }
  disc(episode.start.position(), scale + 3, 30, 60, 230);
  if (!trajectory.empty()) disc(trajectory.back().position(), scale + 2, 120, 0, 120);
  return img;
}

int RunNavigate(const NavigateOptions& o) {
  Result<ReasonerSpec> spec = ParseReasonerSpec(o.reasoner);
  if (!spec) return ReportError(spec.error());
  Result<sim::Scene> scene = sim::LoadScene(o.scene, NavigateMapLoader());
  if (!scene) return ReportError(scene.error());
  sim::SimConfig sim_config;
  DetectorFlags detector_flags = o.detector;
  if (o.noisy_detector) {
    if (detector_flags.preset != "perfect" && detector_flags.preset != "default") {
      return ReportError(MakeError(ErrorCode::kInvalidArgument,
                                   "--noisy-detector (= --detector "
                                   "default) contradicts --detector ",
                                   detector_flags.preset));
    }
    detector_flags.preset = "default";
  }
  Result<sim::DetectorConfig> detector = ResolveDetector(detector_flags, sim_config.detector);
  if (!detector) return ReportError(detector.error());
  sim_config.detector = *detector;
  Result<sim::World> world = sim::World::Build(*scene, sim_config);
  if (!world) return ReportError(world.error());

  // The episode: a fixed one of the scene for this goal, else a generated one.
  sim::EpisodeConfig ec;
  ec.task = sim::TaskKind::kObjNav;
  ec.count = 1;
  ec.categories = {o.goal};
  Result<sim::Episode> episode = sim::GenerateEpisode(*world, ec, o.episode_index);
  if (!episode) return ReportError(WithContext(episode.error(), "goal '" + o.goal + "'"));
  if (o.start.size() == 3) {
    episode->start = {.x = o.start[0], .y = o.start[1], .yaw = o.start[2]};
  } else if (!o.start.empty()) {
    return ReportError(MakeError(ErrorCode::kInvalidArgument, "--start needs x y yaw"));
  }
  const sim::DistanceField geodesic = world->GeodesicField(episode->goal_cells);
  const sim::SuccessConfig success;
  sim::EpisodeContext ctx{
      .world = *world, .episode = *episode, .geodesic = geodesic, .success = success};
  episode->start_geodesic_m = world->FieldAt(geodesic, episode->start.position());

  // cached: the bundle's waypoint (its map: --map, else the scene's name, else the only map);
  // builtin:prior: on the bundle's site if the bundle opens and has that map, else on the
  // scene's; oracle, noisy:P: on the scene's site (ground truth).
  Result<std::vector<executor::GoalCandidate>> candidates =
      [&]() -> Result<std::vector<executor::GoalCandidate>> {
    std::shared_ptr<const SceneSite> site;
    if (spec->kind == ReasonerKind::kCached || spec->kind == ReasonerKind::kBuiltinPrior) {
      Result<cache::Bundle> bundle = cache::Bundle::Open(o.bundle, cache::OpenMode::kReadOnly);
      Result<MapId> map = bundle ? FindSceneMap(*bundle, scene->name, o.map) : bundle.error();
      if (spec->kind == ReasonerKind::kCached) {
        if (!map) return map.error();
        Result<std::vector<executor::GoalCandidate>> c =
            CachedWaypointCandidates(*bundle, *map, o.goal);
        if (!c && c.error().code == ErrorCode::kNotFound) {
          return MakeError(c.error().code, c.error().message,
                           "; or pass --reasoner oracle|builtin:prior");
        }
        return c;
      }
      if (map) {
        RN_ASSIGN_OR_RETURN(SiteMap bundle_site, bundle->GetMap(*map));
        site = std::make_shared<const SceneSite>(SceneSite{std::move(bundle_site)});
      }
    }
    if (!site) {
      RN_ASSIGN_OR_RETURN(site, SiteForScene(*scene));
    }
    return ReasonCandidates(*spec, ctx, *site);
  }();
  if (!candidates) return ReportError(candidates.error());

  executor::NavigatorConfig cfg;
  cfg.paper_mode = o.paper_mode;
  cfg.max_steps = sim_config.agent.max_steps;
  const std::vector<executor::GoalCandidate> cands = *candidates;
  executor::NavigatorAgent agent(
      scene->walls,
      [cands](const GoalSpec&, const Observation&) -> Result<std::vector<executor::GoalCandidate>> {
        return cands;
      },
      cfg);

  sim::Simulator simulator(*world, episode->seed);
  simulator.Reset(episode->start);
  Observation obs = simulator.Observe();
  if (Status s = agent.Reset(episode->goal, obs); !s) return ReportError(s.error());
  std::error_code ec_dir;
  std::filesystem::create_directories(o.out, ec_dir);
  std::ofstream steps(std::filesystem::path(o.out) / "steps.csv");
  if (!steps) {
    return ReportError(
        MakeError(ErrorCode::kPermissionDenied, "cannot write ", o.out, "/steps.csv"));
  }
  steps << "step,x,y,yaw,action,phase,status,candidate,map_ms,dfield_ms,plan_ms,local_ms,total_ms,"
           "note\n";
  std::vector<Pose2> trajectory{simulator.pose()};
  while (!simulator.done()) {
    const Action a = agent.Act(obs);
    const executor::StepResult& r = agent.last_result();
    steps << obs.step << ',' << obs.pose.x << ',' << obs.pose.y << ',' << obs.pose.yaw << ','
          << static_cast<int>(a) << ',' << executor::ToString(r.debug.phase) << ','
          << executor::ToString(r.status) << ',' << r.debug.candidate_index << ','
          << r.debug.timings.map_update_ms << ',' << r.debug.timings.distance_field_ms << ','
          << r.debug.timings.planning_ms << ',' << r.debug.timings.local_ms << ','
          << r.debug.timings.total_ms << ",\"" << r.debug.note << "\"\n";
    simulator.Step(a);
    trajectory.push_back(simulator.pose());
    if (simulator.done()) break;
    obs = simulator.Observe();
  }
  const Point2 final_p = simulator.pose().position();
  double dist = std::numeric_limits<double>::infinity();
  for (int t : episode->targets) dist = std::min(dist, world->DistanceToObject(final_p, t));
  const bool ok = simulator.stop_called() && ctx.IsSuccess(final_p);
  const double d0 = episode->start_geodesic_m;
  const double path = simulator.path_length_m();
  const double spl = ok ? d0 / std::max(path, d0) : 0.0;
  const Image img = TrajectoryImage(*world, *episode, trajectory, cands);
  if (Status s = preprocess::WritePng(std::filesystem::path(o.out) / "trajectory.png", img); !s) {
    return ReportError(s.error());
  }
  if (const executor::Navigator* nav = agent.navigator()) {
    // What the robot believed at the end: ROS map_server grey levels, trajectory in red.
    const OccupancyGrid online = nav->map().ToGrid();
    const GridFrame& f = online.frame;
    const int scale = std::max(1, 1200 / std::max(1, f.cols));  // Legible: ~1200 px wide.
    Image map_img{.width = f.cols * scale, .height = f.rows * scale, .channels = 3};
    map_img.pixels.resize(map_img.size_bytes());
    auto paint = [&](Cell cell, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
      for (int dy = 0; dy < scale; ++dy) {
        for (int dx = 0; dx < scale; ++dx) {
          const std::size_t i = 3 * (static_cast<std::size_t>(cell.row * scale + dy) *
                                         static_cast<std::size_t>(map_img.width) +
                                     static_cast<std::size_t>(cell.col * scale + dx));
          map_img.pixels[i] = r;
          map_img.pixels[i + 1] = g;
          map_img.pixels[i + 2] = b;
        }
      }
    };
    for (int row = 0; row < f.rows; ++row) {
      for (int col = 0; col < f.cols; ++col) {
        const CellState c = online.cells[f.Index({row, col})];
        const std::uint8_t v = c == CellState::kOccupied ? 0 : c == CellState::kFree ? 254 : 205;
        paint({row, col}, v, v, v);
      }
    }
    for (const Pose2& pose : trajectory) {
      if (auto cell = f.WorldToCell(pose.position())) paint(*cell, 220, 30, 30);
    }
    if (Status s = preprocess::WritePng(std::filesystem::path(o.out) / "online_map.png", map_img);
        !s) {
      return ReportError(s.error());
    }
  }
  const executor::StepResult& last = agent.last_result();
  std::string candidates_json = "[";  // [[x, y, "label"], ...] in rank order.
  for (const executor::GoalCandidate& c : cands) {
    if (candidates_json.size() > 1) candidates_json += ", ";
    candidates_json += "[" + std::to_string(c.position.x) + ", " + std::to_string(c.position.y) +
                       ", " + JsonQuote(c.label) + "]";
  }
  candidates_json += "]";
  std::ofstream js(std::filesystem::path(o.out) / "episode.json");
  js << "{\n  \"scene\": \"" << scene->name << "\",\n  \"goal\": \"" << o.goal
     << "\",\n  \"reasoner\": \"" << o.reasoner
     << "\",\n  \"detector\": {\"miss_rate\": " << sim_config.detector.miss_rate
     << ", \"false_positive_rate\": " << sim_config.detector.false_positive_rate
     << ", \"confusion_rate\": " << sim_config.detector.confusion_rate << "},\n  \"waypoint\": ["
     << cands.front().position.x << ", " << cands.front().position.y
     << "],\n  \"candidates\": " << candidates_json << ",\n  \"start\": [" << episode->start.x
     << ", " << episode->start.y << ", " << episode->start.yaw
     << "],\n  \"success\": " << (ok ? "true" : "false") << ",\n  \"spl\": " << spl
     << ",\n  \"distance_to_goal_m\": " << dist << ",\n  \"steps\": " << simulator.steps()
     << ",\n  \"path_length_m\": " << path << ",\n  \"d0_m\": " << d0
     << ",\n  \"collisions\": " << simulator.collisions() << ",\n  \"executor_status\": \""
     << executor::ToString(last.status) << "\",\n  \"executor_reason\": \""
     << executor::ToString(last.reason) << "\",\n  \"message\": \"" << last.message << "\"\n}\n";
  std::printf("%s: %s in %d steps, SPL %.3f, %.2f m from the %s (%s%s%s)\n", scene->name.c_str(),
              ok ? "success" : "failure", simulator.steps(), spl, dist, o.goal.c_str(),
              std::string(executor::ToString(last.status)).c_str(),
              last.message.empty() ? "" : ": ", last.message.c_str());
  std::printf("wrote %s/trajectory.png, online_map.png, steps.csv, episode.json\n", o.out.c_str());
  return kExitOk;
}

}  // namespace

Command AddNavigateCommand(CLI::App& app) {
  auto o = std::make_shared<NavigateOptions>();
  CLI::App* sub = app.add_subcommand(
      "navigate", "Run one episode of cached deployment in the evaluation world (trajectory PNG)");
  sub->add_option("bundle", o->bundle, "Site bundle (read-only) with the cached decision")
      ->required();
  sub->add_option("--goal", o->goal, "Object goal category, e.g. bed")->required();
  sub->add_option("--scene", o->scene, "Evaluation scene (scene.json)")->required();
  sub->add_option("--out", o->out, "Output directory")->required();
  sub->add_option("--map", o->map, "Map name in the bundle (default: the scene's name)");
  sub->add_option("--reasoner", o->reasoner,
                  "cached (default: the bundle's override or decision), builtin:prior (on the "
                  "bundle's site), oracle, noisy:P");
  sub->add_option("--start", o->start, "Start pose x y yaw [m, m, rad]")->expected(3);
  sub->add_option("--episode", o->episode_index,
                  "Generated episode index for the start (default 0)");
  sub->add_flag("--paper-mode", o->paper_mode, "Stop after a failed verification (no fall-back)");
  AddDetectorFlags(*sub, o->detector, "perfect");
  sub->add_flag("--noisy-detector", o->noisy_detector,
                "Alias of --detector default (the simulator's default noisy detector)");
  return Command{sub, [o] { return RunNavigate(*o); }};
}

}  // namespace reasonnavi::cli
