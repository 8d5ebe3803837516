// dxf_layers.hpp (private): layer classification and unit handling for DXF floor plans.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "reasonnavi/core/result.hpp"

namespace reasonnavi::preprocess::internal {

enum class LayerClass {
  kWall,          // Rasterised as obstacles, drawn black.
  kWindow,        // Obstacles (a window closes its opening for a robot), drawn dark blue.
  kDoor,          // Never obstacles: swings and leaves must not close a doorway. Drawn grey.
  kFurniture,     // Drawn light grey; obstacles only if DxfLoadConfig.furniture_is_obstacle.
  kStairs,        // Drawn grey, not obstacles.
  kRoomBoundary,  // Room outlines ("Room - Kitchen"): their names become labels.
  kIgnored,       // Dimensions, annotation frames, landscaping, framing, electrical...
  kOther,         // Anything else: drawn faint, not obstacles.
};

const char* LayerClassName(LayerClass c);

class LayerClassifier {
 public:
  // `wall_regex` empty: the built-in default. Errors: kInvalidArgument (bad regex).
  static Result<LayerClassifier> Create(const std::string& wall_regex);
  LayerClass Classify(const std::string& layer) const;
  // The room name of a "Room - <Name>" style layer, if it is one.
  static std::optional<std::string> RoomName(const std::string& layer);
  // Text on these layers (dimensions, title blocks, sheet borders...) is not a label.
  static bool IgnoreTextOn(const std::string& layer);
  const std::string& wall_pattern() const { return wall_pattern_; }

 private:
  std::string wall_pattern_;
  bool custom_ = false;
};

// Metres per drawing unit for $INSUNITS codes; nullopt for 0 (unitless) and unsupported codes.
std::optional<double> InsUnitsToMetres(int code);
// "mm", "in", ...; "code N" for others.
std::string InsUnitsName(int code);
// Metres per unit for a `units` override ("m", "cm", "mm", "in", "ft", "dm", "yd").
std::optional<double> UnitNameToMetres(const std::string& name);

}  // namespace reasonnavi::preprocess::internal
