// One episode of deployment in the evaluation world: scene, episode, candidates, the drive
// (steps.csv), then trajectory.png, online_map.png and episode.json.
#include "reasonnavi/deploy/navigate.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <utility>

#include "reasonnavi/core/hash.hpp"
#include "reasonnavi/core/text.hpp"
#include "reasonnavi/deploy/navigator_config.hpp"
#include "reasonnavi/deploy/recording.hpp"
#include "reasonnavi/deploy/scene_bundles.hpp"
#include "reasonnavi/deploy/scene_map.hpp"
#include "reasonnavi/preprocess/image_io.hpp"
#include "reasonnavi/sim/episodes.hpp"
#include "reasonnavi/sim/eval_output.hpp"

namespace reasonnavi::deploy {
namespace {

namespace fs = std::filesystem;
using CandidateList = std::vector<executor::GoalCandidate>;

// The objects a text goal describes (sim::DescribeObject), of `category` when it is given.
std::vector<int> DescribedObjects(const sim::World& world, const std::string& text,
                                  const std::string& category) {
  std::vector<int> out;
  const auto& objects = world.scene().objects;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (!category.empty() && objects[i].category != category) continue;
    if (sim::DescribeObject(world, static_cast<int>(i)) == text) out.push_back(static_cast<int>(i));
  }
  return out;
}

// The goal the robot is given and, for a text goal that describes objects of the scene, those
// objects (else empty: every object of the category counts).
struct NavigateGoal {
  GoalSpec spec;
  std::vector<int> described;
};

Result<NavigateGoal> MakeGoal(const sim::World& world, const NavigateRequest& r) {
  NavigateGoal g{.spec = {.kind = GoalKind::kObject, .category = r.goal}};
  if (!r.text.empty() && !r.goal_image.empty()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "give a text goal (--text) or an image goal (--goal-image), not both");
  }
  if (!r.goal_image.empty()) {
    if (r.goal.empty()) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "an image goal needs --goal CATEGORY: what the image shows, which scores "
                       "the episode");
    }
    g.spec.kind = GoalKind::kImage;
    g.spec.image_png = r.goal_image;
  } else if (!r.text.empty()) {
    g.spec.kind = GoalKind::kText;
    g.spec.text = r.text;
    g.described = DescribedObjects(world, r.text, r.goal);
    if (g.described.empty() && r.goal.empty()) {
      return MakeError(ErrorCode::kNotFound, "text goal '", r.text,
                       "' describes no object of scene '", world.scene().name,
                       "': name its category with --goal");
    }
    if (r.goal.empty()) {
      g.spec.category = world.scene().objects[static_cast<std::size_t>(g.described[0])].category;
    }
  } else if (r.goal.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "no goal: give --goal, --text or --goal-image");
  }
  return g;
}

// The episode: a fixed one of the scene for the goal's category, else a generated one, with the
// request's goal (a text goal's described objects as its targets); --start replaces its start.
Result<sim::Episode> MakeEpisode(const sim::World& world, const NavigateRequest& r,
                                 const sim::SuccessConfig& success) {
  RN_ASSIGN_OR_RETURN(NavigateGoal goal, MakeGoal(world, r));
  sim::EpisodeConfig ec;
  ec.task = sim::TaskKind::kObjNav;
  ec.count = 1;
  ec.categories = {goal.spec.category};
  Result<sim::Episode> episode = sim::GenerateEpisode(world, ec, r.episode_index);
  if (!episode) return WithContext(episode.error(), "goal '" + goal.spec.category + "'");
  if (!goal.described.empty()) {
    episode->targets = goal.described;
    episode->goal_cells = sim::GoalRegion(world, goal.described, success);
  }
  episode->goal = std::move(goal.spec);
  if (r.start) {
    const Pose2& p = *r.start;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.yaw)) {
      return MakeError(ErrorCode::kInvalidArgument, "start pose (", p.x, ", ", p.y, ", ", p.yaw,
                       ") must be finite");
    }
    episode->start = p;
  }
  return episode;
}

// The request's bundle and map (--map, else the scene's name, else the only map). cached needs
// it; builtin:prior falls back to the scene's site (nullptr) when it does not open or has no
// such map.
Result<std::shared_ptr<SceneBundle>> OpenNavigateBundle(const NavigateRequest& r,
                                                        const sim::Scene& scene) {
  Result<cache::Bundle> bundle = cache::Bundle::Open(r.bundle, cache::OpenMode::kReadOnly);
  Result<MapId> map = bundle ? FindSceneMap(*bundle, scene.name, r.map) : bundle.error();
  if (!map) {
    if (r.reasoner.kind == ReasonerKind::kCached) return map.error();
    return std::shared_ptr<SceneBundle>();
  }
  return MakeSceneBundle(std::move(*bundle), *map);
}

// cached: the bundle's waypoint; builtin:prior: on the bundle's site if it has the map, else
// on the scene's preprocessed plan; oracle, noisy:P: on the scene's site (ground truth).
Result<CandidateList> NavigateCandidates(const NavigateRequest& r, const sim::EpisodeContext& ctx) {
  std::shared_ptr<SceneBundle> bundle;
  if (r.reasoner.kind == ReasonerKind::kCached || r.reasoner.kind == ReasonerKind::kBuiltinPrior) {
    RN_ASSIGN_OR_RETURN(bundle, OpenNavigateBundle(r, ctx.scene()));
  }
  SceneSites sites;
  const std::unique_ptr<CandidateProvider> provider = MakeCandidateProvider(
      r.reasoner,
      [bundle](const sim::Scene&) -> Result<std::shared_ptr<SceneBundle>> { return bundle; },
      [&sites](const sim::Scene& scene) { return sites.ForScene(scene); });
  Result<CandidateList> candidates = provider->Candidates(ctx);
  if (!candidates && r.reasoner.kind == ReasonerKind::kCached &&
      candidates.error().code == ErrorCode::kNotFound) {
    return MakeError(candidates.error().code, candidates.error().message,
                     "; or pass --reasoner oracle|builtin:prior");
  }
  return candidates;
}

// What the drive leaves: the poses (start first), the simulator's counters, the executor's last
// step and its final occupancy map.
struct Drive {
  std::vector<Pose2> trajectory;
  int steps = 0;
  int collisions = 0;
  bool stop_called = false;
  double path_length_m = 0.0;
  executor::StepResult last;
  std::optional<OccupancyGrid> online_map;
};

// `commanded`: the velocity sent to the base (continuous control, not on stop); empty columns
// without one.
void WriteStepRow(std::ostream& steps, const Observation& obs, Action a,
                  const executor::StepResult& r, const std::optional<VelocityCommand>& commanded) {
  steps << obs.step << ',' << obs.pose.x << ',' << obs.pose.y << ',' << obs.pose.yaw << ','
        << static_cast<int>(a) << ',' << executor::ToString(r.debug.phase) << ','
        << executor::ToString(r.status) << ',' << r.debug.candidate_index << ','
        << r.debug.timings.map_update_ms << ',' << r.debug.timings.distance_field_ms << ','
        << r.debug.timings.planning_ms << ',' << r.debug.timings.local_ms << ','
        << r.debug.timings.total_ms << ',';
  if (commanded)
    steps << commanded->linear_mps << ',' << commanded->angular_radps;
  else
    steps << ',';
  steps << ",\"" << r.debug.note << "\"\n";
}

// Runs the executor on the simulator until the episode ends, one steps.csv row per step.
// With q.record, every frame is recorded after the executor acted on it, and the executor sees
// the depth as recorded.
Result<Drive> DriveEpisode(const sim::World& world, const sim::Episode& episode,
                           const CandidateList& candidates, const executor::NavigatorConfig& cfg,
                           executor::Perception perception, const NavigateRequest& q) {
  const fs::path& out = q.out;
  executor::NavigatorAgent agent(
      world.scene().walls,
      [candidates](const GoalSpec&, const Observation&) -> Result<CandidateList> {
        return candidates;
      },
      cfg, "reasonnavi", std::move(perception));
  std::optional<RecordingWriter> recorder;
  if (!q.record.empty()) {
    RN_ASSIGN_OR_RETURN(recorder,
                        RecordingWriter::Create(q.record, {.goal = q.goal,
                                                           .source = "reasonnavi navigate",
                                                           .static_map = world.scene().walls}));
  }
  sim::Simulator simulator(world, episode.seed);
  simulator.Reset(episode.start);
  auto observe = [&] {
    Observation o = simulator.Observe();
    if (recorder) o.depth = QuantizeDepthMm(o.depth);
    return o;
  };
  Observation obs = observe();
  RN_RETURN_IF_ERROR(agent.Reset(episode.goal, obs));
  std::error_code ec;
  fs::create_directories(out, ec);
  std::ofstream steps(out / "steps.csv");
  if (!steps) {
    return MakeError(ErrorCode::kPermissionDenied, "cannot write ", out.string(), "/steps.csv");
  }
  steps << "step,x,y,yaw,action,phase,status,candidate,map_ms,dfield_ms,plan_ms,local_ms,total_ms,"
           "linear_mps,angular_radps,note\n";
  Drive drive{.trajectory = {simulator.pose()}};
  while (!simulator.done()) {
    const Action a = agent.Act(obs);
    const bool by_velocity = q.control.mode == ControlMode::kContinuous && a != Action::kStop;
    WriteStepRow(steps, obs, a, agent.last_result(),
                 by_velocity ? std::optional<VelocityCommand>(agent.velocity()) : std::nullopt);
    if (recorder) RN_RETURN_IF_ERROR(recorder->Write(obs, a));
    if (by_velocity) {
      simulator.StepVelocity(agent.velocity(), q.control.velocity);
    } else {
      simulator.Step(a);
    }
    drive.trajectory.push_back(simulator.pose());
    if (simulator.done()) break;
    obs = observe();
  }
  drive.steps = simulator.steps();
  drive.collisions = simulator.collisions();
  drive.stop_called = simulator.stop_called();
  drive.path_length_m = simulator.path_length_m();
  drive.last = agent.last_result();
  if (const executor::Navigator* nav = agent.navigator()) drive.online_map = nav->map().ToGrid();
  return drive;
}

// The episode's figures as an EpisodeResult (for the report and the trajectory picture).
sim::EpisodeResult ScoreEpisode(const sim::EpisodeContext& ctx, const Drive& drive,
                                const CandidateList& candidates, double distance_to_goal_m) {
  sim::EpisodeResult r;
  r.episode_id = ctx.episode.id;
  r.scene = ctx.scene().name;
  r.task = ctx.episode.task;
  r.goal_category = ctx.episode.goal.category;
  for (int t : ctx.episode.targets) {
    r.target_ids.push_back(ctx.scene().objects[static_cast<std::size_t>(t)].id);
  }
  r.start = ctx.episode.start;
  r.final_pose = drive.trajectory.back();
  r.stop_called = drive.stop_called;
  r.success = drive.stop_called && ctx.IsSuccess(r.final_pose.position());
  r.d0_m = ctx.episode.start_geodesic_m;
  r.path_length_m = drive.path_length_m;
  r.spl = r.success ? r.d0_m / std::max(r.path_length_m, r.d0_m) : 0.0;
  r.dtg_m = distance_to_goal_m;
  r.steps = drive.steps;
  r.collisions = drive.collisions;
  // The candidate the executor was on at the end, as eval's ReportingNavigatorAgent reports it.
  const int last =
      std::clamp(drive.last.debug.candidate_index, 0, static_cast<int>(candidates.size()) - 1);
  r.waypoint = candidates[static_cast<std::size_t>(last)].position;
  for (const executor::GoalCandidate& c : candidates) r.candidates.push_back(c.position);
  r.trajectory = drive.trajectory;
  return r;
}

// [[x, y, "label"], ...] in rank order.
std::string CandidatesJson(const CandidateList& candidates) {
  std::string json = "[";
  for (const executor::GoalCandidate& c : candidates) {
    if (json.size() > 1) json += ", ";
    json += "[" + JsonNumber(c.position.x) + ", " + JsonNumber(c.position.y) + ", " +
            JsonQuote(c.label) + "]";
  }
  return json + "]";
}

Status WriteEpisodeJson(const NavigateRequest& q, const NavigateReport& report,
                        const fs::path& path) {
  const sim::EpisodeResult& e = report.episode;
  const executor::StepResult& last = report.last;
  // Every number through JsonNumber (non-finite values become null), every text through JsonQuote.
  const auto num = [](double v) { return JsonNumber(v); };
  std::ofstream js(path);
  const GoalSpec& goal = report.goal;
  js << "{\n  \"scene\": " << JsonQuote(report.scene)
     << ",\n  \"goal\": " << JsonQuote(goal.category)
     << ",\n  \"goal_kind\": " << JsonQuote(GoalKindName(goal.kind))
     << ",\n  \"goal_text\": " << JsonQuote(goal.text) << ",\n  \"goal_image_sha256\": "
     << JsonQuote(goal.image_png.empty() ? "" : Sha256Hex(goal.image_png))
     << ",\n  \"reasoner\": " << JsonQuote(q.reasoner.text)
     << ",\n  \"detector\": {\"miss_rate\": " << num(q.detector.miss_rate)
     << ", \"false_positive_rate\": " << num(q.detector.false_positive_rate)
     << ", \"confusion_rate\": " << num(q.detector.confusion_rate) << "},\n  \"waypoint\": ["
     << num(report.candidates.front().position.x) << ", "
     << num(report.candidates.front().position.y)
     << "],\n  \"candidates\": " << CandidatesJson(report.candidates) << ",\n  \"start\": ["
     << num(e.start.x) << ", " << num(e.start.y) << ", " << num(e.start.yaw)
     << "],\n  \"success\": " << (e.success ? "true" : "false") << ",\n  \"spl\": " << num(e.spl)
     << ",\n  \"distance_to_goal_m\": " << num(report.distance_to_goal_m)
     << ",\n  \"steps\": " << e.steps << ",\n  \"path_length_m\": " << num(e.path_length_m)
     << ",\n  \"d0_m\": " << num(e.d0_m) << ",\n  \"collisions\": " << e.collisions
     << ",\n  \"executor_status\": " << JsonQuote(executor::ToString(last.status))
     << ",\n  \"executor_reason\": " << JsonQuote(executor::ToString(last.reason))
     << ",\n  \"message\": " << JsonQuote(last.message) << "\n}\n";
  if (!js) return MakeError(ErrorCode::kPermissionDenied, path.string(), ": cannot write");
  return OkStatus();
}

Status WriteRunFolder(const NavigateRequest& q, const sim::World& world, const Drive& drive,
                      const NavigateReport& report) {
  RN_RETURN_IF_ERROR(sim::DrawTrajectory(report.episode, world.scene(), q.out / "trajectory.png"));
  if (drive.online_map) {
    RN_RETURN_IF_ERROR(
        WriteOnlineMap(*drive.online_map, drive.trajectory, q.out / "online_map.png"));
  }
  return WriteEpisodeJson(q, report, q.out / "episode.json");
}

}  // namespace

Status WriteOnlineMap(const OccupancyGrid& online, const std::vector<Pose2>& trajectory,
                      const fs::path& path) {
  const GridFrame& f = online.frame;
  const int scale = std::max(1, 1200 / std::max(1, f.cols));
  Image img{.width = f.cols * scale, .height = f.rows * scale, .channels = 3};
  img.pixels.resize(img.size_bytes());
  auto paint = [&](Cell cell, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    for (int dy = 0; dy < scale; ++dy) {
      for (int dx = 0; dx < scale; ++dx) {
        const std::size_t i = 3 * (static_cast<std::size_t>(cell.row * scale + dy) *
                                       static_cast<std::size_t>(img.width) +
                                   static_cast<std::size_t>(cell.col * scale + dx));
        img.pixels[i] = r;
        img.pixels[i + 1] = g;
        img.pixels[i + 2] = b;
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
  return preprocess::WritePng(path, img);
}

Result<NavigateReport> RunNavigate(const NavigateRequest& q) {
  RN_ASSIGN_OR_RETURN(sim::Scene scene, sim::LoadScene(q.scene, SceneMapLoader()));
  sim::SimConfig sim_config;
  sim_config.detector = q.detector;
  RN_ASSIGN_OR_RETURN(sim::World world, sim::World::Build(scene, sim_config));
  const sim::SuccessConfig success;
  RN_ASSIGN_OR_RETURN(sim::Episode episode, MakeEpisode(world, q, success));
  const sim::DistanceField geodesic = world.GeodesicField(episode.goal_cells);
  const sim::EpisodeContext ctx{
      .world = world, .episode = episode, .geodesic = geodesic, .success = success};
  episode.start_geodesic_m = world.FieldAt(geodesic, episode.start.position());
  if (!std::isfinite(episode.start_geodesic_m)) {
    return MakeError(ErrorCode::kInvalidArgument, "start (", episode.start.x, ", ", episode.start.y,
                     ") is off the scene's free floor or cannot reach the ",
                     DescribeGoal(episode.goal), ": SPL is undefined from there");
  }

  NavigateReport report{.scene = scene.name, .goal = episode.goal};
  RN_ASSIGN_OR_RETURN(report.candidates, NavigateCandidates(q, ctx));
  executor::NavigatorConfig cfg =
      WithSimActions({.paper_mode = q.paper_mode}, sim_config.agent, success);
  cfg.verification.box_mask_fallback = q.box_mask_fallback;
  cfg.control = q.control.mode;
  cfg.tracker.control_period_s = q.control.velocity.period_s;
  const PerceptionFactory perceive =
      WithMasks(q.perception ? q.perception : MakeSeededPerception(), q.masks, {});
  RN_ASSIGN_OR_RETURN(executor::Perception perception, perceive(ctx));
  RN_ASSIGN_OR_RETURN(
      Drive drive, DriveEpisode(world, episode, report.candidates, cfg, std::move(perception), q));
  const Point2 final_p = drive.trajectory.back().position();
  report.distance_to_goal_m = std::numeric_limits<double>::infinity();
  for (int t : episode.targets) {
    report.distance_to_goal_m =
        std::min(report.distance_to_goal_m, world.DistanceToObject(final_p, t));
  }
  report.episode = ScoreEpisode(ctx, drive, report.candidates, report.distance_to_goal_m);
  report.last = drive.last;
  RN_RETURN_IF_ERROR(WriteRunFolder(q, world, drive, report));
  return report;
}

}  // namespace reasonnavi::deploy
