// dxf_layers.cpp: see dxf_layers.hpp. Patterns cover AIA (A-WALL, A-DOOR), UK CI/SfB (A210
// external walls, A22x internal walls, A310 windows, A315/A325 doors, A24x stairs, A7xx
// fittings and furniture), Uniclass-like (A-210 structure, A-320 partitions) and free-form
// English, German, French and Spanish names.
#include "dxf_layers.hpp"

#include <regex>

namespace reasonnavi::preprocess::internal {
namespace {

constexpr auto kFlags = std::regex::ECMAScript | std::regex::icase | std::regex::optimize;

const std::regex& DoorRegex() {
  static const std::regex r("door|t(ü|Ü)r|tuer|porte|puerta|a-?3[12]5|opening|jamb|swing", kFlags);
  return r;
}
const std::regex& WindowRegex() {
  static const std::regex r("window|fenster|glaz|glass|crystal|a-?31[0-9]|sill|3dcase|verglas|vitr",
                            kFlags);
  return r;
}
const std::regex& RoomRegex() {
  static const std::regex r("\\broom\\s*-|^rooms?$|\\bspace\\b|a-area|\\braum\\b", kFlags);
  return r;
}
const char* kDefaultWall =
    "wall|wand|w(ä|a)nde|\\bmur(s|o|os)?\\b|pared|a-?2[12][0-9]|struct|partition|column|pillar|"
    "st(ü|u)tze|poch|concrete|beton|brick";
const std::regex& DefaultWallRegex() {
  static const std::regex r(kDefaultWall, kFlags);
  return r;
}
const std::regex& NotWallRegex() {  // Lines that look like walls but are not physical.
  static const std::regex r("virtual|dim|anno|text|hatch-?line|^e-|^e(light|switch|power|lec)|elec",
                            kFlags);
  return r;
}
const std::regex& StairsRegex() {
  static const std::regex r("stair|treppe|escalier|escalera|a-?24[0-9]", kFlags);
  return r;
}
const std::regex& FurnitureRegex() {
  static const std::regex r(
      "furn|m(ö|o|oe)bel|fitting|fixture|plumb|sanit|kitchen|kitc|k(ü|u)che|shel|regal|couch|"
      "sofa|bench|table|tisch|chair|stuhl|desk|\\bbed|locker|equip|appliance|storage|\\bwc\\b|"
      "toilet|sink|a-?7[0-9][0-9]|i-?7[0-9][0-9]",
      kFlags);
  return r;
}
const std::regex& IgnoredRegex() {
  static const std::regex r(
      "dim|anno|text|title|border|frame|defpoint|viewport|vport|hatch|landscap|grid|flooring|"
      "^e-|^e(light|switch|power|recep|lec)|elec|light|switch|framing|^[0-9]+x[0-9]+$|furring|"
      "roof|projection|cancel|ceiling|\\bsite\\b|tree|plant|topo|contour|sheet|legend|revcloud|"
      "header|a1 landscape",
      kFlags);
  return r;
}

}  // namespace

const char* LayerClassName(LayerClass c) {
  switch (c) {
    case LayerClass::kWall:
      return "wall";
    case LayerClass::kWindow:
      return "window";
    case LayerClass::kDoor:
      return "door";
    case LayerClass::kFurniture:
      return "furniture";
    case LayerClass::kStairs:
      return "stairs";
    case LayerClass::kRoomBoundary:
      return "room";
    case LayerClass::kIgnored:
      return "ignored";
    case LayerClass::kOther:
      return "other";
  }
  return "other";
}

Result<LayerClassifier> LayerClassifier::Create(const std::string& wall_regex) {
  LayerClassifier c;
  c.custom_ = !wall_regex.empty();
  c.wall_pattern_ = c.custom_ ? wall_regex : std::string(kDefaultWall);
  try {
    std::regex test(c.wall_pattern_, kFlags);
  } catch (const std::regex_error& e) {
    return MakeError(ErrorCode::kInvalidArgument, "DxfLoadConfig.wall_layers_regex '", wall_regex,
                     "' is not a valid regular expression: ", e.what());
  }
  return c;
}

LayerClass LayerClassifier::Classify(const std::string& layer) const {
  if (std::regex_search(layer, DoorRegex())) return LayerClass::kDoor;
  if (custom_) {
    static thread_local std::string cached_pattern;
    static thread_local std::regex cached;
    if (cached_pattern != wall_pattern_) {
      cached = std::regex(wall_pattern_, kFlags);
      cached_pattern = wall_pattern_;
    }
    if (std::regex_search(layer, cached)) return LayerClass::kWall;
  }
  if (std::regex_search(layer, WindowRegex())) return LayerClass::kWindow;
  if (std::regex_search(layer, RoomRegex())) return LayerClass::kRoomBoundary;
  if (!custom_ && std::regex_search(layer, DefaultWallRegex()) &&
      !std::regex_search(layer, NotWallRegex())) {
    return LayerClass::kWall;
  }
  if (std::regex_search(layer, StairsRegex())) return LayerClass::kStairs;
  if (std::regex_search(layer, FurnitureRegex())) return LayerClass::kFurniture;
  if (std::regex_search(layer, IgnoredRegex())) return LayerClass::kIgnored;
  return LayerClass::kOther;
}

bool LayerClassifier::IgnoreTextOn(const std::string& layer) {
  static const std::regex r(
      "dim|title|border|sheet|legend|revcloud|defpoint|viewport|frame|elec|^e-|framing|"
      "landscap|a1 landscape|xref.*title",
      kFlags);
  return std::regex_search(layer, r);
}

std::optional<std::string> LayerClassifier::RoomName(const std::string& layer) {
  static const std::regex r("\\broom\\s*-\\s*(.+)$", kFlags);
  std::smatch m;
  if (std::regex_search(layer, m, r)) {
    std::string name = m[1].str();
    while (!name.empty() && name.back() == ' ') name.pop_back();
    if (!name.empty()) return name;
  }
  return std::nullopt;
}

std::optional<double> InsUnitsToMetres(int code) {
  switch (code) {
    case 1:
      return 0.0254;
    case 2:
      return 0.3048;
    case 4:
      return 0.001;
    case 5:
      return 0.01;
    case 6:
      return 1.0;
    case 10:
      return 0.9144;
    case 14:
      return 0.1;
    default:
      return std::nullopt;
  }
}

std::string InsUnitsName(int code) {
  switch (code) {
    case 0:
      return "unitless";
    case 1:
      return "in";
    case 2:
      return "ft";
    case 4:
      return "mm";
    case 5:
      return "cm";
    case 6:
      return "m";
    case 10:
      return "yd";
    case 14:
      return "dm";
    default:
      return "code " + std::to_string(code);
  }
}

std::optional<double> UnitNameToMetres(const std::string& name) {
  if (name == "m") return 1.0;
  if (name == "dm") return 0.1;
  if (name == "cm") return 0.01;
  if (name == "mm") return 0.001;
  if (name == "in") return 0.0254;
  if (name == "ft") return 0.3048;
  if (name == "yd") return 0.9144;
  return std::nullopt;
}

}  // namespace reasonnavi::preprocess::internal
