// `reasonnavi replay rec/ --bundle site.db --goal bed`: a recorded run (docs/recording.md) fed
// frame by frame through the executor, with the recorded detections or an ONNX model's on the
// recorded RGB (--detector onnx:MODEL.onnx --classes FILE); the output folder gets actions.csv,
// online_map.png and replay.json.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "cli_common.hpp"
#include "commands.hpp"
#include "detector_flags.hpp"
#include "reasonnavi/deploy/replay.hpp"

namespace reasonnavi::cli {
namespace {

struct ReplayOptions {
  std::string recording;
  std::string bundle;
  std::string goal;
  std::string map;
  std::string out;  // Default: <recording>/replay.
  std::string segmenter = "gt";
  bool paper_mode = false;
  DetectorFlags detector;  // --detector recorded|onnx:MODEL.onnx and its settings.
};

int RunReplay(const ReplayOptions& o) {
  deploy::ReplayRequest q{.recording = o.recording,
                          .bundle = o.bundle,
                          .goal = o.goal,
                          .map = o.map,
                          .out = o.out.empty() ? std::filesystem::path(o.recording) / "replay"
                                               : std::filesystem::path(o.out),
                          .paper_mode = o.paper_mode};
  Result<executor::MaskSource> masks = executor::ParseMaskSource(o.segmenter);
  if (!masks) return ReportError(WithContext(masks.error(), "--segmenter"));
  q.masks = *masks;
  Result<std::optional<executor::OnnxDetectorConfig>> onnx = ResolveRecordedDetector(o.detector);
  if (!onnx) return ReportError(onnx.error());
  q.detector = *onnx;
  Result<deploy::ReplayReport> report = deploy::RunReplay(q);
  if (!report) return ReportError(report.error());
  const executor::StepResult& last = report->last;
  std::printf("replayed %zu frames: executor %s%s%s\n", report->steps.size(),
              std::string(executor::ToString(last.status)).c_str(),
              last.message.empty() ? "" : ": ", last.message.c_str());
  if (report->compared > 0) {
    std::printf("%d of %d recorded actions reproduced", report->matched, report->compared);
    if (report->first_mismatch_line) {
      std::printf(" (first difference at frames.jsonl line %d)", *report->first_mismatch_line);
    }
    std::printf("\n");
  }
  std::printf("wrote %s/actions.csv, online_map.png, replay.json\n", q.out.string().c_str());
  return kExitOk;
}

}  // namespace

Command AddReplayCommand(CLI::App& app) {
  auto o = std::make_shared<ReplayOptions>();
  CLI::App* sub = app.add_subcommand(
      "replay", "Feed a recorded run (navigate --record, or a robot's) through the executor");
  sub->add_option("recording", o->recording, "Recording folder (docs/recording.md)")->required();
  sub->add_option("--bundle", o->bundle, "Site bundle (read-only) with the cached decision")
      ->required();
  sub->add_option("--goal", o->goal, "Object goal category, e.g. bed")->required();
  sub->add_option("--map", o->map, "Map name in the bundle (default: the only map)");
  sub->add_option("--out", o->out, "Output directory (default: <recording>/replay)");
  sub->add_option("--segmenter", o->segmenter,
                  "Detection masks: gt (as recorded; depth fills missing ones) or depth")
      ->default_val("gt");
  AddRecordedDetectorFlags(*sub, o->detector);
  sub->add_flag("--paper-mode", o->paper_mode, "Stop after a failed verification (no fall-back)");
  return Command{sub, [o] { return RunReplay(*o); }};
}

}  // namespace reasonnavi::cli
