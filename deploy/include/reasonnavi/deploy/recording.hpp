// reasonnavi/deploy/recording.hpp
//
// Recorded runs (issue 15, docs/recording.md): a folder any robot stack can write, frame by
// frame, and the executor can replay. Layout:
//   recording.json           header: format, version, goal, static map (optional)
//   frames.jsonl             one JSON object per frame: step, pose, intrinsics, collided,
//                            depth/rgb file names, detections (box, score, category, mask
//                            file), the action taken (optional)
//   depth/000000.png         16-bit grey PNG, z-depth in whole millimetres, 0 = invalid
//   rgb/000000.png           8-bit RGB PNG registered to depth (optional)
//   masks/000000_00.png      8-bit grey PNG, box-sized, nonzero = object pixel (optional)
//   map.png + map.yaml       the static map the executor was given (ROS map_server; optional)
//
// Depth precision: a frame is replayed from its 16-bit millimetre PNG, so a live run that
// records feeds its executor QuantizeDepthMm(depth), exactly what the replay will read.
//
// Example:
//   RN_ASSIGN_OR_RETURN(RecordingWriter writer, RecordingWriter::Create("rec", {.goal = "bed"}));
//   RN_RETURN_IF_ERROR(writer.Write(observation, action));
//   RN_ASSIGN_OR_RETURN(RecordingReader reader, RecordingReader::Open("rec"));
//   for (;;) {
//     RN_ASSIGN_OR_RETURN(std::optional<RecordedFrame> frame, reader.Next());
//     if (!frame) break;
//   }
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/result.hpp"

namespace reasonnavi::deploy {

inline constexpr int kRecordingVersion = 1;

// z [m] -> whole millimetres, rounded to nearest; NaN, <= 0 and >= 65.5355 m become 0
// (invalid). Raster: height x width.
Raster<std::uint16_t> EncodeDepthMm(const DepthImage& depth);
// Millimetres -> z [m] (float(mm) / 1000); 0 -> NaN (invalid).
DepthImage DecodeDepthMm(const Raster<std::uint16_t>& mm);
// DecodeDepthMm(EncodeDepthMm(depth)): the depth a replay reads back.
DepthImage QuantizeDepthMm(const DepthImage& depth);

// "stop", "move_forward", "turn_left", "turn_right" (Habitat's names).
std::string_view ActionName(Action action);

struct RecordingHeader {
  std::string goal;                         // Object goal category, informational.
  std::string source;                       // Who wrote it, e.g. "reasonnavi navigate".
  std::optional<OccupancyGrid> static_map;  // The map the executor was given.
};

struct RecordedFrame {
  Observation observation;
  std::optional<Action> action;  // The action the recording run took on this frame.
  int line = 0;                  // 1-based line in frames.jsonl.
};

// Writes one recording. Not thread-safe. Move-only.
class RecordingWriter {
 public:
  // Creates `dir` and its subfolders and writes recording.json (and map.png/map.yaml).
  // Errors: kFailedPrecondition (`dir` already holds frames.jsonl), kPermissionDenied.
  static Result<RecordingWriter> Create(const std::filesystem::path& dir,
                                        const RecordingHeader& header);
  // Writes the frame's images, then appends its line (so a line never names a missing file).
  // Depth is written as EncodeDepthMm. Errors: kInvalidArgument (depth, rgb or a mask whose
  // size does not fit), kPermissionDenied.
  Status Write(const Observation& frame, std::optional<Action> action);
  int frames() const { return frames_; }

 private:
  RecordingWriter(std::filesystem::path dir, std::ofstream lines);
  std::filesystem::path dir_;
  std::unique_ptr<std::ofstream> lines_;
  int frames_ = 0;
};

// Reads one recording frame by frame. Not thread-safe. Move-only.
class RecordingReader {
 public:
  // Reads recording.json (and the static map). Errors: kNotFound (no recording.json or
  // frames.jsonl), kInvalidArgument (bad header: the message names the file and the key),
  // errors of loading map.yaml.
  static Result<RecordingReader> Open(const std::filesystem::path& dir);
  const RecordingHeader& header() const { return header_; }
  // The next frame; nullopt after the last. Errors: kInvalidArgument (a line that is not JSON,
  // a missing or mistyped key, an image of the wrong size or kind; the message names
  // frames.jsonl and the line, or the image file), kNotFound (a missing image file).
  Result<std::optional<RecordedFrame>> Next();

 private:
  RecordingReader(std::filesystem::path dir, RecordingHeader header, std::ifstream lines);
  std::filesystem::path dir_;
  RecordingHeader header_;
  std::unique_ptr<std::ifstream> lines_;
  int line_ = 0;
};

}  // namespace reasonnavi::deploy
