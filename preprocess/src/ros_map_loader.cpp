// ros_map_loader.cpp: ROS map_server YAML + image -> FloorPlan.
//
// Pixel decoding follows ROS 1 map_server (ros-planning/navigation @ 9ad64419,
// map_server/src/image_loader.cpp), which Nav2 Humble's map_io.cpp reproduces:
//   avg = mean over the channels (trinary: alpha included in the mean; scale/raw: colour
//         channels only), avg = 255 - avg if negate;
//   raw:     value = avg;
//   else     p = (255 - avg) / 255; p > occupied_thresh -> 100; p < free_thresh -> 0;
//            trinary or alpha == 0 -> -1; scale -> 1 + 98 (p - free) / (occ - free).
// (Nav2 Jazzy and later compare inclusively, >= and <=, which only differs when a threshold is
// exactly k/255.) The int8 values become three states: 100 occupied, 0 free, -1 unknown;
// graded scale values (1..99) are unknown, since they are neither confidently free nor
// occupied. In raw mode value v <= 100 is read as probability v/100 against the YAML's
// thresholds, and v > 100 (negative as int8) is unknown. Unknown is never free.
#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <string>
#include <vector>

#include "background.hpp"
#include "image_io_convert.hpp"
#include "loader_common.hpp"
#include "reasonnavi/preprocess/image_io.hpp"
#include "reasonnavi/preprocess/map_loading.hpp"

namespace reasonnavi::preprocess {
namespace {

enum class RosMode { kTrinary, kScale, kRaw };

struct RosYaml {
  std::filesystem::path image;
  double resolution = 0.0;
  Point2 origin;
  bool negate = false;
  double occupied_thresh = 0.0;
  double free_thresh = 0.0;
  RosMode mode = RosMode::kTrinary;
  std::vector<std::string> unknown_keys;  // Ignored, as map_server ignores them; warned about.
};

Error FieldError(const std::filesystem::path& yaml, std::string_view field,
                 const std::string& what) {
  return MakeError(ErrorCode::kInvalidArgument, yaml.string(), ": field '", std::string(field),
                   "' ", what);
}

std::string Quote(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  return "null";
}

Result<double> ReadNumber(const YAML::Node& root, const std::filesystem::path& yaml,
                          std::string_view field) {
  const YAML::Node node = root[std::string(field)];
  if (!node) return FieldError(yaml, field, "is missing (map_server requires it)");
  if (!node.IsScalar()) return FieldError(yaml, field, "must be a number, got " + Quote(node));
  double value = 0.0;
  try {
    value = node.as<double>();
  } catch (const YAML::Exception&) {
    return FieldError(yaml, field, "must be a number, got " + Quote(node));
  }
  if (!std::isfinite(value)) {
    return FieldError(yaml, field, "must be a finite number, got " + Quote(node));
  }
  return value;
}

// The YAML file as a mapping. Errors: kInvalidArgument (not YAML, not a mapping), and those of
// ReadFileBytes.
Result<YAML::Node> LoadYamlMapping(const std::filesystem::path& yaml) {
  RN_ASSIGN_OR_RETURN(const std::vector<std::uint8_t> bytes, ReadFileBytes(yaml));
  YAML::Node root;
  try {
    root = YAML::Load(std::string(bytes.begin(), bytes.end()));
  } catch (const YAML::Exception& e) {
    return MakeError(ErrorCode::kInvalidArgument, yaml.string(), ": not valid YAML (line ",
                     e.mark.line + 1, "): ", e.msg);
  }
  if (!root.IsMap()) {
    return MakeError(ErrorCode::kInvalidArgument, yaml.string(),
                     ": a map_server YAML must be a mapping with image, resolution, origin, "
                     "negate, occupied_thresh, free_thresh");
  }
  return root;
}

// The top-level keys: a key given twice is an error (which value would map_server use?); keys
// map_server does not read are returned for a warning (map_server and Nav2 ignore them, and real
// maps carry them, e.g. `map_name`).
Result<std::vector<std::string>> CheckKeys(const YAML::Node& root,
                                           const std::filesystem::path& yaml) {
  static const std::set<std::string> kKnown = {"image",           "resolution",  "origin", "negate",
                                               "occupied_thresh", "free_thresh", "mode"};
  std::set<std::string> seen;
  std::vector<std::string> unknown;
  for (const auto& kv : root) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "<non-scalar key>";
    if (!seen.insert(key).second) {
      return MakeError(ErrorCode::kInvalidArgument, yaml.string(), ": key '", key,
                       "' is given more than once");
    }
    if (!kKnown.contains(key)) unknown.push_back(key);
  }
  return unknown;
}

std::string UnknownKeysWarning(const std::filesystem::path& yaml,
                               const std::vector<std::string>& unknown) {
  std::string names;
  for (const std::string& key : unknown) names += (names.empty() ? "'" : ", '") + key + "'";
  return "warning: " + yaml.string() + ": ignored key(s) " + names +
         " that map_server does not read (it reads image, resolution, origin, negate, "
         "occupied_thresh, free_thresh, mode)";
}

// The map image's path, relative paths resolved against the YAML's folder.
Result<std::filesystem::path> ReadImagePath(const YAML::Node& root,
                                            const std::filesystem::path& yaml) {
  const YAML::Node image = root["image"];
  if (!image) return FieldError(yaml, "image", "is missing (the map image's path)");
  if (!image.IsScalar() || image.Scalar().empty()) {
    return FieldError(yaml, "image", "must be a non-empty path, got " + Quote(image));
  }
  std::filesystem::path path = image.Scalar();
  if (path.is_relative()) path = yaml.parent_path() / path;
  return path;
}

// The world position [m] of the lower-left pixel; the yaw must be 0.
Result<Point2> ReadOrigin(const YAML::Node& root, const std::filesystem::path& yaml) {
  const YAML::Node origin = root["origin"];
  if (!origin)
    return FieldError(yaml, "origin", "is missing ([x, y, yaw] of the lower-left pixel)");
  if (!origin.IsSequence() || origin.size() != 3) {
    return FieldError(
        yaml, "origin",
        "must be a list of 3 numbers [x, y, yaw], got " +
            (origin.IsSequence() ? std::to_string(origin.size()) + " elements" : Quote(origin)));
  }
  double xyz[3];
  for (std::size_t i = 0; i < 3; ++i) {
    try {
      xyz[i] = origin[i].as<double>();
    } catch (const YAML::Exception&) {
      return FieldError(
          yaml, "origin",
          "element " + std::to_string(i) + " must be a number, got " + Quote(origin[i]));
    }
    if (!std::isfinite(xyz[i])) {
      return FieldError(yaml, "origin", "element " + std::to_string(i) + " must be finite");
    }
  }
  if (xyz[2] != 0.0) {
    return FieldError(yaml, "origin",
                      "has yaw " + Quote(origin[2]) +
                          "; a rotated map origin is not supported (reasonnavi, like Nav2's "
                          "static layer, needs yaw 0)");
  }
  return Point2{.x = xyz[0], .y = xyz[1]};
}

Result<bool> ReadNegate(const YAML::Node& root, const std::filesystem::path& yaml) {
  const YAML::Node negate = root["negate"];
  if (!negate) return FieldError(yaml, "negate", "is missing (0 or 1)");
  const std::string nv = negate.IsScalar() ? negate.Scalar() : "";
  if (nv == "0" || nv == "false" || nv == "False" || nv == "FALSE") return false;
  if (nv == "1" || nv == "true" || nv == "True" || nv == "TRUE") return true;
  return FieldError(yaml, "negate", "must be 0, 1, true or false, got " + Quote(negate));
}

// Reads occupied_thresh and free_thresh into `spec`'s copy: probabilities, free below occupied.
Result<RosYaml> ReadThresholds(const YAML::Node& root, const std::filesystem::path& yaml,
                               RosYaml spec) {
  RN_ASSIGN_OR_RETURN(spec.occupied_thresh, ReadNumber(root, yaml, "occupied_thresh"));
  RN_ASSIGN_OR_RETURN(spec.free_thresh, ReadNumber(root, yaml, "free_thresh"));
  for (const auto& [name, v] : {std::pair{"occupied_thresh", spec.occupied_thresh},
                                std::pair{"free_thresh", spec.free_thresh}}) {
    if (v < 0.0 || v > 1.0) {
      return FieldError(yaml, name, "must be a probability in [0, 1], got " + Quote(root[name]));
    }
  }
  if (spec.free_thresh >= spec.occupied_thresh) {
    return FieldError(yaml, "free_thresh",
                      "(" + Quote(root["free_thresh"]) + ") must be below occupied_thresh (" +
                          Quote(root["occupied_thresh"]) + ")");
  }
  return spec;
}

// The optional `mode`; trinary when absent.
Result<RosMode> ReadMode(const YAML::Node& root, const std::filesystem::path& yaml) {
  const YAML::Node mode = root["mode"];
  if (!mode) return RosMode::kTrinary;
  const std::string m = mode.IsScalar() ? mode.Scalar() : "";
  if (m == "trinary") return RosMode::kTrinary;
  if (m == "scale") return RosMode::kScale;
  if (m == "raw") return RosMode::kRaw;
  return FieldError(yaml, "mode", "must be trinary, scale or raw, got " + Quote(mode));
}

Result<RosYaml> ParseRosYaml(const std::filesystem::path& yaml) {
  RN_ASSIGN_OR_RETURN(const YAML::Node root, LoadYamlMapping(yaml));
  RosYaml out;
  RN_ASSIGN_OR_RETURN(out.unknown_keys, CheckKeys(root, yaml));
  try {
    RN_ASSIGN_OR_RETURN(out.image, ReadImagePath(root, yaml));
    RN_ASSIGN_OR_RETURN(out.resolution, ReadNumber(root, yaml, "resolution"));
    if (out.resolution <= 0.0) {
      return FieldError(yaml, "resolution",
                        "must be > 0 metres per pixel, got " + Quote(root["resolution"]));
    }
    RN_ASSIGN_OR_RETURN(out.origin, ReadOrigin(root, yaml));
    RN_ASSIGN_OR_RETURN(out.negate, ReadNegate(root, yaml));
    RN_ASSIGN_OR_RETURN(out, ReadThresholds(root, yaml, out));
    RN_ASSIGN_OR_RETURN(out.mode, ReadMode(root, yaml));
  } catch (const YAML::Exception& e) {
    return MakeError(ErrorCode::kInvalidArgument, yaml.string(), ": ", e.what());
  }
  return out;
}

struct RosCells {
  std::vector<CellState> cells;  // Image order.
  std::int64_t graded = 0;       // Cells between the thresholds read as unknown.
};

// The state of one pixel (`channels` values at `p`), as map_server computes it (see the file
// comment); `graded` is set when it lies between the thresholds and is read as unknown.
CellState DecodeRosPixel(const std::uint8_t* p, std::size_t channels, const RosYaml& spec,
                         bool& graded) {
  const bool has_alpha = channels == 4;
  // ROS 1: trinary averages every channel (alpha too); other modes skip alpha if present.
  const std::size_t avg_channels =
      (spec.mode == RosMode::kTrinary || !has_alpha) ? channels : channels - 1;
  double sum = 0.0;
  for (std::size_t k = 0; k < avg_channels; ++k) sum += p[k];
  double avg = sum / static_cast<double>(avg_channels);
  const int alpha = has_alpha ? p[channels - 1] : 255;
  if (spec.negate) avg = 255.0 - avg;
  graded = false;
  if (spec.mode == RosMode::kRaw) {
    const auto v = static_cast<int>(avg);  // ROS 1 assigns the double to an int8 cell.
    if (v > 100) return CellState::kUnknown;
    const double prob = v / 100.0;
    if (prob > spec.occupied_thresh) return CellState::kOccupied;
    if (prob < spec.free_thresh) return CellState::kFree;
    graded = true;
    return CellState::kUnknown;
  }
  const double occ = (255.0 - avg) / 255.0;
  if (occ > spec.occupied_thresh) return CellState::kOccupied;
  if (occ < spec.free_thresh) return CellState::kFree;
  // map_server: 1 + 98 * ratio in scale mode; neither free nor a wall here.
  graded = spec.mode == RosMode::kScale && alpha != 0;
  return CellState::kUnknown;
}

// The three cell states from the pixels. A grey image is decoded through a table of its 256
// values (DecodeRosPixel of each), the others pixel by pixel.
RosCells DecodeRosCells(const Image& image, const RosYaml& spec) {
  const std::size_t n =
      static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  const auto channels = static_cast<std::size_t>(image.channels);
  RosCells out;
  out.cells.assign(n, CellState::kUnknown);
  bool graded = false;
  if (channels == 1) {
    std::array<CellState, 256> state{};
    std::array<std::uint8_t, 256> is_graded{};
    for (int v = 0; v < 256; ++v) {
      const auto value = static_cast<std::uint8_t>(v);
      state[value] = DecodeRosPixel(&value, 1, spec, graded);
      is_graded[value] = graded ? 1 : 0;
    }
    const std::uint8_t* p = image.pixels.data();
    for (std::size_t i = 0; i < n; ++i) {
      out.cells[i] = state[p[i]];
      out.graded += is_graded[p[i]];
    }
    return out;
  }
  for (std::size_t i = 0; i < n; ++i) {
    out.cells[i] = DecodeRosPixel(image.pixels.data() + i * channels, channels, spec, graded);
    out.graded += graded ? 1 : 0;
  }
  return out;
}

// The map image as a person sees it: RGB, negated like the cells.
Image ShownRosImage(const Image& image, bool negate) {
  Image shown = internal::ToRgb(image);
  if (negate) {
    for (auto& v : shown.pixels) v = static_cast<std::uint8_t>(255 - v);
  }
  return shown;
}

// ShownRosImage(image, negate) as PNG. A grey image goes straight to the grey-replicated BGR
// that EncodePng would make of it (the same bytes), without the RGB copy.
Result<EncodedImage> EncodeShownRosImage(const Image& image, bool negate) {
  if (image.channels != 1) return EncodePng(ShownRosImage(image, negate));
  try {
    const cv::Mat grey(image.height, image.width, CV_8UC1,
                       const_cast<std::uint8_t*>(image.pixels.data()));
    cv::Mat bgr;
    cv::cvtColor(negate ? cv::Mat(255 - grey) : grey, bgr, cv::COLOR_GRAY2BGR);
    return internal::EncodePngMat(bgr);
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInternal, "encoding PNG: ", e.what());
  } catch (const std::bad_alloc&) {
    return MakeError(ErrorCode::kResourceExhausted, "out of memory encoding a PNG");
  }
}

std::string DescribeRosMap(const std::filesystem::path& yaml, const RosYaml& spec,
                           const Image& image, const OccupancyGrid& grid, std::int64_t graded) {
  const char* mode_name = spec.mode == RosMode::kTrinary ? "trinary"
                          : spec.mode == RosMode::kScale ? "scale"
                                                         : "raw";
  std::string notes = std::string(
                          "ROS map_server map (ROS 1 map_server comparisons p > occupied, "
                          "p < free), mode ") +
                      mode_name + ", image " + spec.image.filename().string() + " " +
                      std::to_string(image.width) + "x" + std::to_string(image.height) + " px, " +
                      std::to_string(spec.resolution) + " m/px" + (spec.negate ? ", negated" : "") +
                      "; " + internal::DescribeCounts(internal::CountCells(grid));
  if (graded > 0) {
    notes += " (" + std::to_string(graded) + " graded cells read as unknown)";
  }
  if (!spec.unknown_keys.empty()) notes += "; " + UnknownKeysWarning(yaml, spec.unknown_keys);
  return notes;
}

}  // namespace

Result<FloorPlan> LoadRosMap(const std::filesystem::path& yaml, std::int64_t max_pixels) {
  RN_ASSIGN_OR_RETURN(const RosYaml spec, ParseRosYaml(yaml));
  Result<Image> decoded = ReadImageFile(spec.image, max_pixels);
  if (!decoded) {
    return WithContext(std::move(decoded).error(), yaml.string() + ": field 'image'");
  }
  const Image& image = *decoded;
  // The shown image's PNG does not depend on the cells: it is encoded on another thread (or
  // here if there is none) while they are decoded.
  internal::Background<Result<EncodedImage>> png(
      [&image, negate = spec.negate] { return EncodeShownRosImage(image, negate); });
  RosCells cells = DecodeRosCells(image, spec);
  OccupancyGrid grid{.frame = GridFrame{.rows = image.height,
                                        .cols = image.width,
                                        .resolution_m = spec.resolution,
                                        .origin = spec.origin},
                     .cells = std::move(cells.cells)};
  RN_ASSIGN_OR_RETURN(FloorPlan plan, internal::RasterFloorPlan(
                                          MapSourceKind::kRosYaml, yaml.string(), std::move(grid),
                                          png.Get(), "ROS map " + yaml.string()));
  plan.notes = DescribeRosMap(yaml, spec, image, plan.grid, cells.graded);
  return plan;
}

}  // namespace reasonnavi::preprocess
