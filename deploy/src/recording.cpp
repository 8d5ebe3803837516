// Recorded runs: the depth codec, the writer and the reader of the folder format
// (docs/recording.md).
#include "reasonnavi/deploy/recording.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <system_error>
#include <utility>
#include <vector>

#include "reasonnavi/preprocess/image_io.hpp"
#include "reasonnavi/preprocess/map_loading.hpp"

namespace reasonnavi::deploy {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kFormat = "reasonnavi.recording";

std::string FrameFile(const char* folder, int index, int detection = -1) {
  char name[64];
  if (detection < 0) {
    std::snprintf(name, sizeof name, "%s/%06d.png", folder, index);
  } else {
    std::snprintf(name, sizeof name, "%s/%06d_%02d.png", folder, index, detection);
  }
  return name;
}

json IntrinsicsJson(const CameraIntrinsics& k) {
  return {{"width", k.width},
          {"height", k.height},
          {"fx", k.fx},
          {"fy", k.fy},
          {"cx", k.cx},
          {"cy", k.cy},
          {"mount_height_m", k.mount_height_m},
          {"min_depth_m", k.min_depth_m},
          {"max_depth_m", k.max_depth_m}};
}

// The static map as ROS map_server trinary (occupied 0, free 254, unknown 205).
Status WriteStaticMap(const fs::path& dir, const OccupancyGrid& grid) {
  Image img{.width = grid.frame.cols, .height = grid.frame.rows, .channels = 1};
  img.pixels.reserve(grid.cells.size());
  for (const CellState c : grid.cells) {
    img.pixels.push_back(c == CellState::kOccupied ? 0 : c == CellState::kFree ? 254 : 205);
  }
  RN_RETURN_IF_ERROR(preprocess::WritePng(dir / "map.png", img));
  std::ofstream yaml(dir / "map.yaml");
  char text[256];
  std::snprintf(text, sizeof text,
                "image: map.png\nresolution: %.17g\norigin: [%.17g, %.17g, 0.0]\nnegate: 0\n"
                "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n",
                grid.frame.resolution_m, grid.frame.origin.x, grid.frame.origin.y);
  yaml << text;
  if (!yaml)
    return MakeError(ErrorCode::kPermissionDenied, "cannot write ", (dir / "map.yaml").string());
  return OkStatus();
}

Status WriteMask(const fs::path& path, const Detection& d) {
  const int w = d.x1 - d.x0, h = d.y1 - d.y0;
  if (w <= 0 || h <= 0 ||
      d.mask.size() != static_cast<std::size_t>(w) * static_cast<std::size_t>(h)) {
    return MakeError(ErrorCode::kInvalidArgument, "recording: the mask of '", d.category, "' has ",
                     d.mask.size(), " values for a ", w, "x", h, " box");
  }
  Image img{.width = w, .height = h, .channels = 1};
  img.pixels.reserve(d.mask.size());
  for (const std::uint8_t m : d.mask) img.pixels.push_back(m != 0 ? 255 : 0);
  return preprocess::WritePng(path, img);
}

}  // namespace

Raster<std::uint16_t> EncodeDepthMm(const DepthImage& depth) {
  Raster<std::uint16_t> mm(depth.height, depth.width);
  for (std::size_t i = 0; i < mm.data.size() && i < depth.depth_m.size(); ++i) {
    const double z = depth.depth_m[i];
    const double v = std::isfinite(z) && z > 0.0 ? std::round(z * 1000.0) : 0.0;
    mm.data[i] = v > 0.0 && v <= 65535.0 ? static_cast<std::uint16_t>(v) : 0;
  }
  return mm;
}

DepthImage DecodeDepthMm(const Raster<std::uint16_t>& mm) {
  DepthImage d{.width = mm.cols, .height = mm.rows};
  d.depth_m.reserve(mm.data.size());
  for (const std::uint16_t v : mm.data) {
    d.depth_m.push_back(v == 0 ? std::nanf("") : static_cast<float>(v) / 1000.0f);
  }
  return d;
}

DepthImage QuantizeDepthMm(const DepthImage& depth) { return DecodeDepthMm(EncodeDepthMm(depth)); }

std::string_view ActionName(Action action) {
  switch (action) {
    case Action::kStop:
      return "stop";
    case Action::kMoveForward:
      return "move_forward";
    case Action::kTurnLeft:
      return "turn_left";
    case Action::kTurnRight:
      return "turn_right";
  }
  return "stop";
}

RecordingWriter::RecordingWriter(fs::path dir, std::ofstream lines)
    : dir_(std::move(dir)), lines_(std::make_unique<std::ofstream>(std::move(lines))) {}

Result<RecordingWriter> RecordingWriter::Create(const fs::path& dir,
                                                const RecordingHeader& header) {
  if (fs::exists(dir / "frames.jsonl")) {
    return MakeError(ErrorCode::kFailedPrecondition, "recording folder ", dir.string(),
                     " already holds frames.jsonl; choose a new folder");
  }
  std::error_code ec;
  for (const char* sub : {"depth", "rgb", "masks"}) fs::create_directories(dir / sub, ec);
  if (ec)
    return MakeError(ErrorCode::kPermissionDenied, "cannot create ", dir.string(), ": ",
                     ec.message());
  json head = {{"format", kFormat},
               {"version", kRecordingVersion},
               {"goal", header.goal},
               {"source", header.source},
               {"depth_encoding", "16UC1 mm, 0 = invalid"},
               {"frames", "frames.jsonl"}};
  if (header.static_map) {
    RN_RETURN_IF_ERROR(WriteStaticMap(dir, *header.static_map));
    head["static_map"] = "map.yaml";
  }
  std::ofstream js(dir / "recording.json");
  js << head.dump(2) << '\n';
  std::ofstream lines(dir / "frames.jsonl");
  if (!js || !lines) {
    return MakeError(ErrorCode::kPermissionDenied, "cannot write the recording in ", dir.string());
  }
  return RecordingWriter(dir, std::move(lines));
}

Status RecordingWriter::Write(const Observation& frame, std::optional<Action> action) {
  const DepthImage& d = frame.depth;
  if (d.width <= 0 || d.height <= 0 ||
      d.depth_m.size() != static_cast<std::size_t>(d.width) * static_cast<std::size_t>(d.height)) {
    return MakeError(ErrorCode::kInvalidArgument, "recording frame ", frames_, ": depth ", d.width,
                     "x", d.height, " holds ", d.depth_m.size(), " values");
  }
  json line = {{"step", frame.step},
               {"pose", {{"x", frame.pose.x}, {"y", frame.pose.y}, {"yaw", frame.pose.yaw}}},
               {"collided", frame.last_action_collided},
               {"intrinsics", IntrinsicsJson(frame.intrinsics)},
               {"depth", FrameFile("depth", frames_)}};
  RN_RETURN_IF_ERROR(preprocess::WritePng16(dir_ / FrameFile("depth", frames_), EncodeDepthMm(d)));
  if (frame.rgb.width > 0) {
    RN_RETURN_IF_ERROR(preprocess::WritePng(dir_ / FrameFile("rgb", frames_), frame.rgb));
    line["rgb"] = FrameFile("rgb", frames_);
  }
  json detections = json::array();
  for (std::size_t i = 0; i < frame.detections.size(); ++i) {
    const Detection& det = frame.detections[i];
    json j = {{"category", det.category},
              {"box", {det.x0, det.y0, det.x1, det.y1}},
              {"score", static_cast<double>(det.score)}};
    if (!det.mask.empty()) {
      const std::string file = FrameFile("masks", frames_, static_cast<int>(i));
      RN_RETURN_IF_ERROR(WriteMask(dir_ / file, det));
      j["mask"] = file;
    }
    detections.push_back(std::move(j));
  }
  line["detections"] = std::move(detections);
  if (action) line["action"] = ActionName(*action);
  *lines_ << line.dump() << '\n';
  lines_->flush();
  if (!*lines_)
    return MakeError(ErrorCode::kPermissionDenied, "cannot append to ",
                     (dir_ / "frames.jsonl").string());
  ++frames_;
  return OkStatus();
}

}  // namespace reasonnavi::deploy
