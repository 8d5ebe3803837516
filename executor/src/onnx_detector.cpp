// The OpenCV DNN detector: letterbox, forward, YOLO v5/v8 decoding, per-class NMS.
#include "reasonnavi/executor/onnx_detector.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

namespace reasonnavi::executor {
namespace {

Error Bad(const std::string& field, const std::string& why) {
  return MakeError(ErrorCode::kInvalidArgument, "onnx detector: ", field, ": ", why);
}

std::string ShapeText(const cv::Mat& m) {
  std::string out = "[";
  for (int i = 0; i < m.dims; ++i) out += (i > 0 ? ", " : "") + std::to_string(m.size[i]);
  return out + "]";
}

// The letterboxed network input and how to map its pixels back to the frame:
// frame = (input - pad) / scale.
struct Letterboxed {
  cv::Mat image;
  double scale = 1.0;
  double pad_x = 0.0;
  double pad_y = 0.0;
};

Letterboxed Letterbox(const cv::Mat& rgb, const OnnxDetectorConfig& c) {
  Letterboxed out;
  out.scale = std::min(static_cast<double>(c.input_width) / rgb.cols,
                       static_cast<double>(c.input_height) / rgb.rows);
  const int nw = std::clamp(static_cast<int>(std::lround(rgb.cols * out.scale)), 1, c.input_width);
  const int nh = std::clamp(static_cast<int>(std::lround(rgb.rows * out.scale)), 1, c.input_height);
  const int left = (c.input_width - nw) / 2;
  const int top = (c.input_height - nh) / 2;
  out.pad_x = left;
  out.pad_y = top;
  cv::Mat resized;
  cv::resize(rgb, resized, cv::Size(nw, nh), 0, 0, cv::INTER_LINEAR);
  cv::copyMakeBorder(resized, out.image, top, c.input_height - nh - top, left,
                     c.input_width - nw - left, cv::BORDER_CONSTANT, cv::Scalar::all(c.pad_value));
  return out;
}

cv::Mat Blob(const cv::Mat& image) {
  return cv::dnn::blobFromImage(image, 1.0 / 255.0, cv::Size(), cv::Scalar(), /*swapRB=*/false,
                                /*crop=*/false);
}

// The layout `output` has for `classes` names, or an error naming the model, the shape and C.
Result<YoloLayout> ResolveLayout(const cv::Mat& output, int classes, const OnnxDetectorConfig& c) {
  const bool three_d = output.dims == 3 && output.size[0] == 1;
  const bool v5 = three_d && output.size[2] == 5 + classes;
  const bool v8 = three_d && output.size[1] == 4 + classes;
  const auto mismatch = [&](const std::string& what) {
    return MakeError(ErrorCode::kInvalidArgument, "onnx detector: ", c.model_path,
                     ": output shape ", ShapeText(output), " ", what, " for C = ", classes,
                     " classes from ", c.classes_path);
  };
  switch (c.layout) {
    case YoloLayout::kV5:
      if (!v5) return mismatch("is not the YOLOv5 layout [1, N, 5 + C]");
      return YoloLayout::kV5;
    case YoloLayout::kV8:
      if (!v8) return mismatch("is not the YOLOv8 layout [1, 4 + C, N]");
      return YoloLayout::kV8;
    case YoloLayout::kAuto:
      break;
  }
  if (v5 && v8) return mismatch("fits both YOLOv5 and YOLOv8 layouts; set the layout");
  if (v5) return YoloLayout::kV5;
  if (v8) return YoloLayout::kV8;
  return mismatch("fits neither YOLOv5 [1, N, 5 + C] nor YOLOv8 [1, 4 + C, N]");
}

// One box before NMS, in frame pixels (x, y = top-left).
struct Candidate {
  cv::Rect2d box;
  float score = 0.0f;
  int cls = 0;
};

// Reads row/column i of the raw output and keeps it when its best class scores enough.
std::vector<Candidate> Decode(const cv::Mat& output, YoloLayout layout, int classes,
                              const Letterboxed& lb, double threshold) {
  const int n = layout == YoloLayout::kV5 ? output.size[1] : output.size[2];
  const auto* data = reinterpret_cast<const float*>(output.data);
  const int stride = layout == YoloLayout::kV5 ? 5 + classes : 1;
  const int channel_step = layout == YoloLayout::kV5 ? 1 : n;
  const int first_class = layout == YoloLayout::kV5 ? 5 : 4;
  std::vector<Candidate> out;
  for (int i = 0; i < n; ++i) {
    const float* base = data + static_cast<std::ptrdiff_t>(i) * stride;
    const auto at = [&](int k) { return base[static_cast<std::ptrdiff_t>(k) * channel_step]; };
    const float objectness = layout == YoloLayout::kV5 ? at(4) : 1.0f;
    int best = 0;
    for (int k = 1; k < classes; ++k) {
      if (at(first_class + k) > at(first_class + best)) best = k;
    }
    const float score = objectness * at(first_class + best);
    if (!(score >= threshold)) continue;
    const double w = at(2) / lb.scale;
    const double h = at(3) / lb.scale;
    const double x = (at(0) - lb.pad_x) / lb.scale - w / 2.0;
    const double y = (at(1) - lb.pad_y) / lb.scale - h / 2.0;
    out.push_back({cv::Rect2d(x, y, w, h), score, best});
  }
  return out;
}

// Per-class NMS, then best first, at most `keep`.
std::vector<Candidate> Suppress(const std::vector<Candidate>& all, double iou, int keep) {
  std::map<int, std::vector<const Candidate*>> by_class;
  for (const Candidate& c : all) by_class[c.cls].push_back(&c);
  std::vector<Candidate> out;
  for (const auto& [cls, group] : by_class) {
    std::vector<cv::Rect2d> boxes;
    std::vector<float> scores;
    for (const Candidate* c : group) {
      boxes.push_back(c->box);
      scores.push_back(c->score);
    }
    std::vector<int> kept;
    cv::dnn::NMSBoxes(boxes, scores, 0.0f, static_cast<float>(iou), kept);
    for (int k : kept) out.push_back(*group[static_cast<std::size_t>(k)]);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  if (out.size() > static_cast<std::size_t>(keep)) out.resize(static_cast<std::size_t>(keep));
  return out;
}

// A frame-clipped, outward-rounded, half-open box; nullopt when nothing is left.
std::optional<Detection> ToDetection(const Candidate& c, const std::string& name, int width,
                                     int height) {
  Detection d;
  d.category = name;
  d.x0 = static_cast<int>(std::floor(std::clamp(c.box.x, 0.0, static_cast<double>(width))));
  d.y0 = static_cast<int>(std::floor(std::clamp(c.box.y, 0.0, static_cast<double>(height))));
  d.x1 = static_cast<int>(
      std::ceil(std::clamp(c.box.x + c.box.width, 0.0, static_cast<double>(width))));
  d.y1 = static_cast<int>(
      std::ceil(std::clamp(c.box.y + c.box.height, 0.0, static_cast<double>(height))));
  d.score = std::clamp(c.score, 0.0f, 1.0f);
  if (d.x1 <= d.x0 || d.y1 <= d.y0) return std::nullopt;
  return d;
}

}  // namespace

std::string_view ToString(YoloLayout layout) {
  switch (layout) {
    case YoloLayout::kAuto:
      return "auto";
    case YoloLayout::kV5:
      return "v5";
    case YoloLayout::kV8:
      return "v8";
  }
  return "auto";
}

Result<YoloLayout> ParseYoloLayout(std::string_view text) {
  for (YoloLayout l : {YoloLayout::kAuto, YoloLayout::kV5, YoloLayout::kV8}) {
    if (text == ToString(l)) return l;
  }
  return MakeError(ErrorCode::kInvalidArgument, "unknown YOLO layout '", std::string(text),
                   "' (auto, v5 or v8)");
}

Status Validate(const OnnxDetectorConfig& c) {
  if (c.model_path.empty()) return Bad("model_path", "is empty");
  if (c.classes_path.empty()) return Bad("classes_path", "is empty");
  if (c.input_width < 1 || c.input_height < 1) {
    return Bad("input_width/input_height", std::to_string(c.input_width) + "x" +
                                               std::to_string(c.input_height) + " must be >= 1");
  }
  if (!(c.score_threshold >= 0.0 && c.score_threshold <= 1.0))
    return Bad("score_threshold", std::to_string(c.score_threshold) + " is outside [0, 1]");
  if (!(c.nms_iou >= 0.0 && c.nms_iou <= 1.0))
    return Bad("nms_iou", std::to_string(c.nms_iou) + " is outside [0, 1]");
  if (c.max_detections < 1) return Bad("max_detections", "must be >= 1");
  if (c.pad_value < 0 || c.pad_value > 255)
    return Bad("pad_value", std::to_string(c.pad_value) + " is outside [0, 255]");
  return OkStatus();
}

Result<std::vector<std::string>> LoadClassNames(const std::string& path) {
  std::ifstream in(path);
  if (!in) return MakeError(ErrorCode::kNotFound, "onnx detector: class file ", path, " not found");
  std::vector<std::string> names;
  std::string line;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    const auto last = line.find_last_not_of(" \t\r");
    names.push_back(line.substr(first, last - first + 1));
  }
  if (names.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "onnx detector: class file ", path,
                     " has no class names");
  }
  return names;
}

Result<std::vector<std::uint8_t>> ReadModelFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return MakeError(ErrorCode::kNotFound, "onnx detector: model ", path, " not found");
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in),
                                   std::istreambuf_iterator<char>());
}

struct OnnxDetector::Impl {
  OnnxDetectorConfig config;
  std::vector<std::string> classes;
  cv::dnn::Net net;
  YoloLayout layout = YoloLayout::kAuto;

  Result<cv::Mat> Forward(const cv::Mat& blob) {
    try {
      net.setInput(blob);
      return net.forward().clone();
    } catch (const cv::Exception& e) {
      return MakeError(ErrorCode::kInternal, "onnx detector: ", config.model_path,
                       ": forward failed: ", e.what());
    }
  }
};

Result<std::unique_ptr<OnnxDetector>> OnnxDetector::Load(const OnnxDetectorConfig& config) {
  RN_RETURN_IF_ERROR(Validate(config));
  RN_ASSIGN_OR_RETURN(std::vector<std::string> classes, LoadClassNames(config.classes_path));
  RN_ASSIGN_OR_RETURN(std::vector<std::uint8_t> model, ReadModelFile(config.model_path));
  return Load(config, model, std::move(classes));
}

Result<std::unique_ptr<OnnxDetector>> OnnxDetector::Load(const OnnxDetectorConfig& config,
                                                         const std::vector<std::uint8_t>& model,
                                                         std::vector<std::string> classes) {
  RN_RETURN_IF_ERROR(Validate(config));
  if (classes.empty()) return Bad("classes_path", config.classes_path + " has no class names");
  auto impl = std::make_unique<Impl>();
  impl->config = config;
  impl->classes = std::move(classes);
  try {
    impl->net = cv::dnn::readNetFromONNX(reinterpret_cast<const char*>(model.data()), model.size());
    impl->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    impl->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInvalidArgument, "onnx detector: ", config.model_path,
                     " does not load: ", e.what());
  }
  const cv::Mat blank(config.input_height, config.input_width, CV_8UC3,
                      cv::Scalar::all(config.pad_value));
  Result<cv::Mat> probe = impl->Forward(Blob(blank));
  if (!probe) {
    return MakeError(ErrorCode::kInvalidArgument, probe.error().message, " (input 1x3x",
                     config.input_height, "x", config.input_width, ")");
  }
  RN_ASSIGN_OR_RETURN(impl->layout,
                      ResolveLayout(*probe, static_cast<int>(impl->classes.size()), config));
  return std::unique_ptr<OnnxDetector>(new OnnxDetector(std::move(impl)));
}

OnnxDetector::OnnxDetector(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
OnnxDetector::~OnnxDetector() = default;

Result<std::vector<Detection>> OnnxDetector::Detect(const Observation& frame) {
  const Image& rgb = frame.rgb;
  if (rgb.width <= 0 || rgb.height <= 0 || rgb.channels != 3 ||
      rgb.pixels.size() != rgb.size_bytes()) {
    return MakeError(ErrorCode::kInvalidArgument, "onnx detector: frame ", frame.step,
                     " has no RGB image (", rgb.width, "x", rgb.height, "x", rgb.channels, ", ",
                     rgb.pixels.size(), " bytes)");
  }
  // OpenCV only reads the wrapped pixels (resize), so the const_cast does not write.
  const cv::Mat view(rgb.height, rgb.width, CV_8UC3,
                     const_cast<std::uint8_t*>(rgb.pixels.data()));  // NOLINT
  const Letterboxed lb = Letterbox(view, impl_->config);
  RN_ASSIGN_OR_RETURN(cv::Mat output, impl_->Forward(Blob(lb.image)));
  const int classes = static_cast<int>(impl_->classes.size());
  if (!ResolveLayout(output, classes,
                     {.model_path = impl_->config.model_path,
                      .classes_path = impl_->config.classes_path,
                      .layout = impl_->layout})) {
    return MakeError(ErrorCode::kInternal, "onnx detector: ", impl_->config.model_path,
                     ": output shape changed to ", ShapeText(output));
  }
  const std::vector<Candidate> kept =
      Suppress(Decode(output, impl_->layout, classes, lb, impl_->config.score_threshold),
               impl_->config.nms_iou, impl_->config.max_detections);
  std::vector<Detection> out;
  for (const Candidate& c : kept) {
    if (auto d = ToDetection(c, impl_->classes[static_cast<std::size_t>(c.cls)], rgb.width,
                             rgb.height)) {
      out.push_back(std::move(*d));
    }
  }
  return out;
}

const std::vector<std::string>& OnnxDetector::classes() const { return impl_->classes; }
YoloLayout OnnxDetector::layout() const { return impl_->layout; }

}  // namespace reasonnavi::executor
