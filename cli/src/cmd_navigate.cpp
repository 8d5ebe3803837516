// `reasonnavi navigate site.db --goal bed --scene scenes/house_007/scene.json --out run/`: one
// episode of cached deployment in the evaluation world. The waypoint comes from the bundle
// (a human override first, then the cached decision; no network), or from an eval reasoner
// with --reasoner; the executor drives the simulated robot; the run directory gets
// trajectory.png, online_map.png (the robot's final occupancy map), steps.csv and episode.json.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "commands.hpp"
#include "detector_flags.hpp"
#include "executor_flags.hpp"
#include "reasonnavi/deploy/navigate.hpp"
#include "reasonnavi/executor/navigator.hpp"
#include "reasonnavi/reasoning/batch.hpp"
#include "reasonnavi/sim/world.hpp"

namespace reasonnavi::cli {
namespace {

struct NavigateOptions {
  std::string bundle;
  std::string goal;
  std::string text;
  std::string goal_image;
  std::string scene;
  std::string out;
  std::string map;  // Map name in the bundle; default: the scene's name or the only map.
  std::string reasoner = "cached";
  std::vector<double> start;  // x y yaw; default: a fixed or generated episode.
  int episode_index = 0;
  ExecutorFlags executor_flags;  // --paper-mode, --category-fallback, --segmenter.
  std::string record;            // Recording folder (docs/recording.md); empty: none.
  bool noisy_detector = false;   // Alias of --detector default.
  DetectorFlags detector;        // Default preset: perfect.
  std::string control = "discrete";
};

// Flags to a request: the reasoner spec, the detector (--noisy-detector is --detector default)
// and the start pose. Errors: kInvalidArgument naming the flag.
Result<deploy::NavigateRequest> MakeRequest(const NavigateOptions& o) {
  deploy::NavigateRequest q{.bundle = o.bundle,
                            .goal = o.goal,
                            .scene = o.scene,
                            .out = o.out,
                            .map = o.map,
                            .episode_index = o.episode_index,
                            .paper_mode = o.executor_flags.paper_mode};
  q.text = o.text;
  if (!o.goal_image.empty()) {
    Result<EncodedImage> image = reasoning::LoadGoalImage(o.goal_image);
    if (!image) return WithContext(image.error(), "--goal-image");
    q.goal_image = std::move(*image);
  }
  RN_ASSIGN_OR_RETURN(q.reasoner, deploy::ParseReasonerSpec(o.reasoner));
  q.reasoner.category_fallback = o.executor_flags.category_fallback;
  RN_ASSIGN_OR_RETURN(q.masks, executor::ParseMaskSource(o.executor_flags.segmenter));
  q.record = o.record;
  RN_ASSIGN_OR_RETURN(q.control.mode, sim::ParseControlMode(o.control));
  if (q.control.mode == ControlMode::kContinuous && !q.record.empty()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "--record with --control continuous: recordings hold discrete actions only");
  }
  DetectorFlags detector_flags = o.detector;
  if (o.noisy_detector) {
    if (detector_flags.preset != "perfect" && detector_flags.preset != "default") {
      return MakeError(ErrorCode::kInvalidArgument,
                       "--noisy-detector (= --detector "
                       "default) contradicts --detector ",
                       detector_flags.preset);
    }
    detector_flags.preset = "default";
  }
  RN_ASSIGN_OR_RETURN(q.detector, ResolveDetector(detector_flags, sim::SimConfig{}.detector));
  RN_ASSIGN_OR_RETURN(q.perception, ResolvePerception(detector_flags));
  q.box_mask_fallback = detector_flags.box_masks;
  if (o.start.size() == 3) {
    q.start = Pose2{.x = o.start[0], .y = o.start[1], .yaw = o.start[2]};
  } else if (!o.start.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "--start needs x y yaw");
  }
  return q;
}

int RunNavigate(const NavigateOptions& o) {
  Result<deploy::NavigateRequest> request = MakeRequest(o);
  if (!request) return ReportError(request.error());
  Result<deploy::NavigateReport> report = deploy::RunNavigate(*request);
  if (!report) return ReportError(report.error());
  const sim::EpisodeResult& e = report->episode;
  const executor::StepResult& last = report->last;
  std::printf("%s: %s in %d steps, SPL %.3f, %.2f m from the %s (%s%s%s)\n", report->scene.c_str(),
              e.success ? "success" : "failure", e.steps, e.spl, report->distance_to_goal_m,
              deploy::DescribeGoal(report->goal).c_str(),
              std::string(executor::ToString(last.status)).c_str(),
              last.message.empty() ? "" : ": ", last.message.c_str());
  std::printf("wrote %s/trajectory.png, online_map.png, steps.csv, episode.json\n", o.out.c_str());
  if (!o.record.empty()) std::printf("recorded %d frames in %s\n", e.steps, o.record.c_str());
  return kExitOk;
}

}  // namespace

Command AddNavigateCommand(CLI::App& app) {
  auto o = std::make_shared<NavigateOptions>();
  CLI::App* sub = app.add_subcommand(
      "navigate", "Run one episode of cached deployment in the evaluation world (trajectory PNG)");
  sub->add_option("bundle", o->bundle, "Site bundle (read-only) with the cached decision")
      ->required();
  sub->add_option("--goal", o->goal,
                  "Object goal category, e.g. bed; with --goal-image the image's category, with "
                  "--text optional");
  sub->add_option("--text", o->text,
                  "Text goal: the description the robot is given (cached: its own decision, "
                  "from `reason --text`); category from --goal or the scene object it describes");
  sub->add_option("--goal-image", o->goal_image,
                  "Image goal: the goal view (cached: the decision of this image, by its "
                  "SHA-256, from `reason --goal-image`); needs --goal");
  sub->add_option("--scene", o->scene, "Evaluation scene (scene.json)")->required();
  sub->add_option("--out", o->out, "Output directory")->required();
  sub->add_option("--map", o->map, "Map name in the bundle (default: the scene's name)");
  sub->add_option("--reasoner", o->reasoner,
                  "cached (default: the bundle's override or decision), builtin:prior (on the "
                  "bundle's site), oracle, noisy:P");
  sub->add_option("--start", o->start, "Start pose x y yaw [m, m, rad]")->expected(3);
  sub->add_option("--episode", o->episode_index,
                  "Generated episode index for the start (default 0)");
  AddExecutorFlags(*sub, o->executor_flags, "");
  sub->add_option("--record", o->record,
                  "Record every frame into this folder (docs/recording.md); the executor then "
                  "sees depth as recorded, in whole millimetres");
  sub->add_option("--control", o->control,
                  "discrete (actions) or continuous (velocity commands from the regulated pure "
                  "pursuit tracker, held for 0.5 s each)")
      ->default_val("discrete");
  AddDetectorFlags(*sub, o->detector, "perfect");
  sub->add_flag("--noisy-detector", o->noisy_detector,
                "Alias of --detector default (the simulator's default noisy detector)");
  return Command{sub, [o] { return RunNavigate(*o); }};
}

}  // namespace reasonnavi::cli
