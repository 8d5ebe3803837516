// Reading a recorded run (docs/recording.md): the header, then one frame per line of
// frames.jsonl with its images, each error naming the file and line.
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "reasonnavi/deploy/recording.hpp"
#include "reasonnavi/preprocess/image_io.hpp"
#include "reasonnavi/preprocess/map_loading.hpp"

namespace reasonnavi::deploy {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Where a frame's line is, for messages: "rec/frames.jsonl:12".
struct LineRef {
  std::string where;
  Error Bad(const std::string& what) const {
    return MakeError(ErrorCode::kInvalidArgument, where, ": ", what);
  }
};

Result<const json*> Key(const json& j, const char* key, json::value_t type, const LineRef& at) {
  const auto it = j.find(key);
  if (it == j.end()) return at.Bad(std::string("missing key \"") + key + "\"");
  const bool number_ok = type == json::value_t::number_float && it->is_number();
  const bool int_ok = type == json::value_t::number_integer && it->is_number_integer();
  if (!number_ok && !int_ok && it->type() != type) {
    return at.Bad(std::string("key \"") + key + "\" is " + it->type_name());
  }
  return &*it;
}

Result<double> Number(const json& j, const char* key, const LineRef& at) {
  RN_ASSIGN_OR_RETURN(const json* v, Key(j, key, json::value_t::number_float, at));
  return v->get<double>();
}

Result<int> Integer(const json& j, const char* key, const LineRef& at) {
  RN_ASSIGN_OR_RETURN(const json* v, Key(j, key, json::value_t::number_integer, at));
  return v->get<int>();
}

Result<CameraIntrinsics> ParseIntrinsics(const json& j, const LineRef& at) {
  RN_ASSIGN_OR_RETURN(const json* k, Key(j, "intrinsics", json::value_t::object, at));
  CameraIntrinsics c;
  RN_ASSIGN_OR_RETURN(c.width, Integer(*k, "width", at));
  RN_ASSIGN_OR_RETURN(c.height, Integer(*k, "height", at));
  RN_ASSIGN_OR_RETURN(c.fx, Number(*k, "fx", at));
  RN_ASSIGN_OR_RETURN(c.fy, Number(*k, "fy", at));
  RN_ASSIGN_OR_RETURN(c.cx, Number(*k, "cx", at));
  RN_ASSIGN_OR_RETURN(c.cy, Number(*k, "cy", at));
  RN_ASSIGN_OR_RETURN(c.mount_height_m, Number(*k, "mount_height_m", at));
  RN_ASSIGN_OR_RETURN(c.min_depth_m, Number(*k, "min_depth_m", at));
  RN_ASSIGN_OR_RETURN(c.max_depth_m, Number(*k, "max_depth_m", at));
  if (c.width <= 0 || c.height <= 0 || !(c.fx > 0.0) || !(c.fy > 0.0)) {
    return at.Bad("intrinsics " + k->dump() + " are unusable");
  }
  return c;
}

// An image file named by the line, checked to be `width` x `height`.
Result<Image> ReadFrameImage(const fs::path& dir, const std::string& name, int width, int height,
                             int channels, const LineRef& at) {
  Result<Image> img = preprocess::ReadImageFile(dir / name);
  if (!img) return WithContext(img.error(), at.where);
  if (img->width != width || img->height != height || img->channels != channels) {
    return MakeError(ErrorCode::kInvalidArgument, at.where, ": ", (dir / name).string(), " is ",
                     img->width, "x", img->height, "x", img->channels, ", expected ", width, "x",
                     height, "x", channels);
  }
  return img;
}

Result<Detection> ParseDetection(const json& j, const fs::path& dir, const LineRef& at) {
  Detection d;
  RN_ASSIGN_OR_RETURN(const json* category, Key(j, "category", json::value_t::string, at));
  d.category = category->get<std::string>();
  RN_ASSIGN_OR_RETURN(const json* box, Key(j, "box", json::value_t::array, at));
  if (box->size() != 4 ||
      !std::all_of(box->begin(), box->end(), [](const json& v) { return v.is_number_integer(); })) {
    return at.Bad("detection box " + box->dump() + " is not [x0, y0, x1, y1] in pixels");
  }
  d.x0 = (*box)[0].get<int>();
  d.y0 = (*box)[1].get<int>();
  d.x1 = (*box)[2].get<int>();
  d.y1 = (*box)[3].get<int>();
  RN_ASSIGN_OR_RETURN(const double score, Number(j, "score", at));
  d.score = static_cast<float>(score);
  if (j.contains("mask")) {
    RN_ASSIGN_OR_RETURN(const json* name, Key(j, "mask", json::value_t::string, at));
    RN_ASSIGN_OR_RETURN(const Image m, ReadFrameImage(dir, name->get<std::string>(), d.x1 - d.x0,
                                                      d.y1 - d.y0, 1, at));
    d.mask.reserve(m.pixels.size());
    for (const std::uint8_t v : m.pixels) d.mask.push_back(v != 0 ? 1 : 0);
  }
  return d;
}

Result<Action> ParseAction(const std::string& name, const LineRef& at) {
  for (const Action a :
       {Action::kStop, Action::kMoveForward, Action::kTurnLeft, Action::kTurnRight}) {
    if (name == ActionName(a)) return a;
  }
  return at.Bad("action \"" + name + "\" is not stop, move_forward, turn_left or turn_right");
}

Result<DepthImage> ReadDepth(const fs::path& dir, const std::string& name,
                             const CameraIntrinsics& k, const LineRef& at) {
  Result<Raster<std::uint16_t>> mm = preprocess::ReadPng16(dir / name);
  if (!mm) return WithContext(mm.error(), at.where);
  if (mm->cols != k.width || mm->rows != k.height) {
    return MakeError(ErrorCode::kInvalidArgument, at.where, ": ", (dir / name).string(), " is ",
                     mm->cols, "x", mm->rows, " but the intrinsics say ", k.width, "x", k.height);
  }
  return DecodeDepthMm(*mm);
}

Result<RecordedFrame> ParseFrame(const json& j, const fs::path& dir, const LineRef& at) {
  if (!j.is_object()) return at.Bad("the line is not a JSON object");
  RecordedFrame f;
  Observation& o = f.observation;
  RN_ASSIGN_OR_RETURN(o.step, Integer(j, "step", at));
  RN_ASSIGN_OR_RETURN(const json* pose, Key(j, "pose", json::value_t::object, at));
  RN_ASSIGN_OR_RETURN(o.pose.x, Number(*pose, "x", at));
  RN_ASSIGN_OR_RETURN(o.pose.y, Number(*pose, "y", at));
  RN_ASSIGN_OR_RETURN(o.pose.yaw, Number(*pose, "yaw", at));
  if (j.contains("collided")) {
    RN_ASSIGN_OR_RETURN(const json* c, Key(j, "collided", json::value_t::boolean, at));
    o.last_action_collided = c->get<bool>();
  }
  RN_ASSIGN_OR_RETURN(o.intrinsics, ParseIntrinsics(j, at));
  RN_ASSIGN_OR_RETURN(const json* depth, Key(j, "depth", json::value_t::string, at));
  RN_ASSIGN_OR_RETURN(o.depth, ReadDepth(dir, depth->get<std::string>(), o.intrinsics, at));
  if (j.contains("rgb")) {
    RN_ASSIGN_OR_RETURN(const json* rgb, Key(j, "rgb", json::value_t::string, at));
    RN_ASSIGN_OR_RETURN(o.rgb, ReadFrameImage(dir, rgb->get<std::string>(), o.intrinsics.width,
                                              o.intrinsics.height, 3, at));
  }
  RN_ASSIGN_OR_RETURN(const json* dets, Key(j, "detections", json::value_t::array, at));
  for (const json& d : *dets) {
    RN_ASSIGN_OR_RETURN(Detection det, ParseDetection(d, dir, at));
    o.detections.push_back(std::move(det));
  }
  if (j.contains("action")) {
    RN_ASSIGN_OR_RETURN(const json* a, Key(j, "action", json::value_t::string, at));
    RN_ASSIGN_OR_RETURN(f.action, ParseAction(a->get<std::string>(), at));
  }
  return f;
}

Result<RecordingHeader> ParseHeader(const fs::path& dir) {
  const fs::path path = dir / "recording.json";
  std::ifstream in(path);
  if (!in) return MakeError(ErrorCode::kNotFound, "no recording: ", path.string(), " is missing");
  const json j = json::parse(in, nullptr, false);
  const LineRef at{path.string()};
  if (!j.is_object()) return at.Bad("not a JSON object");
  RN_ASSIGN_OR_RETURN(const json* format, Key(j, "format", json::value_t::string, at));
  if (format->get<std::string>() != "reasonnavi.recording") {
    return at.Bad("format \"" + format->get<std::string>() + "\" is not reasonnavi.recording");
  }
  RN_ASSIGN_OR_RETURN(const int version, Integer(j, "version", at));
  if (version != kRecordingVersion) {
    return at.Bad("version " + std::to_string(version) + " is not " +
                  std::to_string(kRecordingVersion));
  }
  RecordingHeader h;
  h.goal = j.value("goal", "");
  h.source = j.value("source", "");
  if (j.contains("static_map")) {
    RN_ASSIGN_OR_RETURN(const json* map, Key(j, "static_map", json::value_t::string, at));
    Result<FloorPlan> plan = preprocess::LoadRosMap(dir / map->get<std::string>());
    if (!plan) return WithContext(plan.error(), "static map of " + path.string());
    h.static_map = std::move(plan->grid);
  }
  return h;
}

}  // namespace

RecordingReader::RecordingReader(fs::path dir, RecordingHeader header, std::ifstream lines)
    : dir_(std::move(dir)),
      header_(std::move(header)),
      lines_(std::make_unique<std::ifstream>(std::move(lines))) {}

Result<RecordingReader> RecordingReader::Open(const fs::path& dir) {
  RN_ASSIGN_OR_RETURN(RecordingHeader header, ParseHeader(dir));
  std::ifstream lines(dir / "frames.jsonl");
  if (!lines) {
    return MakeError(ErrorCode::kNotFound, "no frames: ", (dir / "frames.jsonl").string(),
                     " is missing");
  }
  return RecordingReader(dir, std::move(header), std::move(lines));
}

Result<std::optional<RecordedFrame>> RecordingReader::Next() {
  std::string text;
  while (std::getline(*lines_, text)) {
    ++line_;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;  // Blank line.
    const LineRef at{(dir_ / "frames.jsonl").string() + ":" + std::to_string(line_)};
    const json j = json::parse(text, nullptr, false);
    if (j.is_discarded()) return at.Bad("not valid JSON");
    RN_ASSIGN_OR_RETURN(RecordedFrame frame, ParseFrame(j, dir_, at));
    frame.line = line_;
    return std::optional<RecordedFrame>(std::move(frame));
  }
  return std::optional<RecordedFrame>();
}

}  // namespace reasonnavi::deploy
