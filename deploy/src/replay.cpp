// `reasonnavi replay`: a recording fed through the NavigatorAgent (see replay.hpp).
#include "reasonnavi/deploy/replay.hpp"

#include <fstream>
#include <memory>
#include <utility>

#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/core/text.hpp"
#include "reasonnavi/deploy/candidate_providers.hpp"
#include "reasonnavi/deploy/navigate.hpp"
#include "reasonnavi/deploy/navigator_config.hpp"
#include "reasonnavi/deploy/recording.hpp"
#include "reasonnavi/deploy/scene_bundles.hpp"
#include "reasonnavi/sim/evaluation.hpp"
#include "reasonnavi/sim/world.hpp"

namespace reasonnavi::deploy {
namespace {

namespace fs = std::filesystem;
using CandidateList = std::vector<executor::GoalCandidate>;

// The goal's cached candidates and the bundle's static map.
struct BundleInputs {
  CandidateList candidates;
  OccupancyGrid static_map;
};

Result<BundleInputs> ReadBundle(const ReplayRequest& r) {
  RN_ASSIGN_OR_RETURN(cache::Bundle bundle,
                      cache::Bundle::Open(r.bundle, cache::OpenMode::kReadOnly));
  RN_ASSIGN_OR_RETURN(const MapId map, FindSceneMap(bundle, "", r.map, true));
  RN_ASSIGN_OR_RETURN(const SiteMap site, bundle.GetMap(map));
  RN_ASSIGN_OR_RETURN(CandidateList candidates,
                      CachedWaypointCandidates(
                          bundle, map, GoalSpec{.kind = GoalKind::kObject, .category = r.goal}));
  return BundleInputs{.candidates = std::move(candidates), .static_map = site.plan.grid};
}

std::string CsvField(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

void WriteRow(std::ostream& csv, const ReplayStep& s) {
  csv << s.line << ',' << s.step << ',' << ActionName(s.action) << ','
      << (s.recorded ? ActionName(*s.recorded) : std::string_view()) << ',';
  if (s.velocity)
    csv << s.velocity->linear_mps << ',' << s.velocity->angular_radps;
  else
    csv << ',';
  csv << ',' << executor::ToString(s.phase) << ',' << executor::ToString(s.status) << ','
      << CsvField(s.note) << ',' << CsvField(s.perception) << '\n';
}

Status WriteReplayJson(const ReplayRequest& r, const ReplayReport& report, const fs::path& path) {
  std::ofstream js(path);
  js << "{\n  \"recording\": " << JsonQuote(r.recording.string())
     << ",\n  \"goal\": " << JsonQuote(r.goal) << ",\n  \"segmenter\": \""
     << executor::ToString(r.masks) << "\",\n  \"detector\": "
     << JsonQuote(r.detector ? r.detector->model_path : std::string("recorded"))
     << ",\n  \"frames\": " << report.steps.size() << ",\n  \"compared\": " << report.compared
     << ",\n  \"matched\": " << report.matched << ",\n  \"first_mismatch_line\": "
     << (report.first_mismatch_line ? std::to_string(*report.first_mismatch_line) : "null")
     << ",\n  \"executor_status\": \"" << executor::ToString(report.last.status)
     << "\",\n  \"executor_reason\": \"" << executor::ToString(report.last.reason)
     << "\",\n  \"message\": " << JsonQuote(report.last.message) << "\n}\n";
  if (!js) return MakeError(ErrorCode::kPermissionDenied, path.string(), ": cannot write");
  return OkStatus();
}

// The agent of the replay, created on the first frame (its Reset needs one).
std::unique_ptr<executor::NavigatorAgent> MakeAgent(const ReplayRequest& r,
                                                    const OccupancyGrid& static_map,
                                                    const CandidateList& candidates,
                                                    std::shared_ptr<Detector> detector) {
  executor::NavigatorConfig base{.paper_mode = r.paper_mode, .continuous_control = true};
  const executor::NavigatorConfig cfg =
      WithSimActions(base, sim::AgentConfig{}, sim::SuccessConfig{});
  auto agent = std::make_unique<executor::NavigatorAgent>(
      static_map,
      [candidates](const GoalSpec&, const Observation&) -> Result<CandidateList> {
        return candidates;
      },
      cfg, "reasonnavi",
      executor::Perception{.detector = std::move(detector),
                           .segmenter = std::make_shared<executor::DepthModeSegmenter>(),
                           .masks = r.masks});
  return agent;
}

}  // namespace

Result<ReplayReport> RunReplay(const ReplayRequest& r) {
  RN_ASSIGN_OR_RETURN(RecordingReader reader, RecordingReader::Open(r.recording));
  RN_ASSIGN_OR_RETURN(BundleInputs inputs, ReadBundle(r));
  std::shared_ptr<Detector> detector;
  if (r.detector) {
    RN_ASSIGN_OR_RETURN(detector, executor::OnnxDetector::Load(*r.detector));
  }
  const OccupancyGrid& static_map =
      reader.header().static_map ? *reader.header().static_map : inputs.static_map;
  std::error_code ec;
  fs::create_directories(r.out, ec);
  std::ofstream csv(r.out / "actions.csv");
  if (!csv)
    return MakeError(ErrorCode::kPermissionDenied, "cannot write ",
                     (r.out / "actions.csv").string());
  csv << "line,step,action,recorded_action,linear_mps,angular_radps,phase,status,note,perception\n";
  ReplayReport report{.candidates = inputs.candidates};
  const std::unique_ptr<executor::NavigatorAgent> agent =
      MakeAgent(r, static_map, inputs.candidates, std::move(detector));
  std::vector<Pose2> poses;
  for (bool first = true;; first = false) {
    RN_ASSIGN_OR_RETURN(std::optional<RecordedFrame> frame, reader.Next());
    if (!frame) break;
    if (first) {
      RN_RETURN_IF_ERROR(
          agent->Reset({.kind = GoalKind::kObject, .category = r.goal}, frame->observation));
    }
    poses.push_back(frame->observation.pose);
    const Action a = agent->Act(frame->observation);
    const executor::StepResult& res = agent->last_result();
    ReplayStep step{.line = frame->line,
                    .step = frame->observation.step,
                    .action = a,
                    .recorded = frame->action,
                    .velocity = res.velocity,
                    .phase = res.debug.phase,
                    .status = res.status,
                    .note = res.debug.note,
                    .perception = res.debug.perception};
    if (step.recorded) {
      ++report.compared;
      if (*step.recorded == a)
        ++report.matched;
      else if (!report.first_mismatch_line)
        report.first_mismatch_line = step.line;
    }
    WriteRow(csv, step);
    report.steps.push_back(std::move(step));
  }
  if (report.steps.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, (r.recording / "frames.jsonl").string(),
                     " holds no frame");
  }
  report.last = agent->last_result();
  if (const executor::Navigator* nav = agent->navigator()) {
    RN_RETURN_IF_ERROR(WriteOnlineMap(nav->map().ToGrid(), poses, r.out / "online_map.png"));
  }
  RN_RETURN_IF_ERROR(WriteReplayJson(r, report, r.out / "replay.json"));
  return report;
}

}  // namespace reasonnavi::deploy
