// dxf_reader.hpp (private): reads a DXF with dxflib into flattened geometry.
//
// Every curve (ARC, CIRCLE, ELLIPSE, bulged LWPOLYLINE/POLYLINE segments, SPLINE) is
// tessellated into a polyline in the entity's own coordinates; INSERTs are expanded with
// their full transform (insertion point, scale, rotation, block base point, column/row
// arrays, nested to a depth limit), entities on layer "0" inside a block take the INSERT's
// layer, and OCS extrusion (0, 0, -1) mirrors x. Output is in drawing units (no unit scaling).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/result.hpp"

namespace reasonnavi::preprocess::internal {

struct DxfPath {
  std::string layer;
  std::vector<Point2> points;  // Drawing units, world (model space) coordinates.
  bool closed = false;
};

struct DxfText {
  std::string layer;
  std::string text;     // Formatting codes stripped; MTEXT paragraphs joined by spaces.
  Point2 position;      // Estimated centre of the text [drawing units].
  double height = 0.0;  // [drawing units]
};

struct DxfLayerInfo {
  bool hidden = false;  // Frozen or off.
};

struct DxfContent {
  std::vector<DxfPath> paths;
  std::vector<DxfText> texts;
  std::map<std::string, DxfLayerInfo> layers;  // From the LAYER table and from entities.
  std::optional<int> insunits;                 // $INSUNITS if present.
  int missing_blocks = 0;                      // INSERTs naming an undefined block.
  int too_deep = 0;                            // INSERTs beyond the depth limit.
};

struct DxfReadLimits {
  int max_block_depth = 16;
  std::int64_t max_points = 20'000'000;  // After block expansion.
};

// Errors: kNotFound (missing file), kInvalidArgument (dxflib cannot parse it, or it is
// empty, or a coordinate, size or angle is NaN or infinite, naming its line),
// kResourceExhausted (expansion exceeds max_points), kDataLoss (the final "0 / EOF"
// record is missing: the file was cut short).
Result<DxfContent> ReadDxf(const std::filesystem::path& path, const DxfReadLimits& limits);

// Strips MTEXT inline codes (\P, \f..;, \H..;, \C..;, {}, \S a^b;, \U+XXXX, %%c/%%d/%%p, ...).
std::string StripMTextFormatting(const std::string& raw);

}  // namespace reasonnavi::preprocess::internal
