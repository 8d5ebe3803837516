// reasonnavi/preprocess/map_loading.hpp
//
// Floor-plan loaders. Each produces one `FloorPlan`: an occupancy grid (free / wall / unknown)
// in a ROS map_server `GridFrame`, the picture shown to people and MLLMs (`plan_png` with its
// pixel-to-world transform), and the drawing's text labels in world metres.
//
// - Raster images (PNG, JPG, PGM, BMP): grey levels are split into dark (wall), light (free)
//   and a flat mid-grey band (unknown), with Otsu's threshold between dark and light unless
//   thresholds are given (Otsu, IEEE Trans. SMC 9(1), 1979).
// - ROS map_server YAML + image, decoded exactly as ROS 1 map_server (ros-planning/navigation
//   `map_server/src/image_loader.cpp`) and Nav2 Humble do: strict comparisons p > occupied,
//   p < free. Unknown cells are never free; in `scale` and `raw` modes, intermediate values are
//   unknown (a floor plan has three states).
// - DXF through dxflib, with blocks expanded, layers classified into walls / doors / windows /
//   furniture / ignored, units from $INSUNITS with a plausibility check, walls rasterised
//   watertight, the outside of the building flood-filled to unknown, and a clean PNG render.
//   Decisions: windows are obstacles (they close their openings); door layers are never walls
//   (swings must not close doorways; they only stop the outside flood fill); furniture is
//   drawn but is not an obstacle by default (rooms are segmented on walls, and a robot's
//   online map sees furniture anyway); when model space holds several drawings, the group of
//   walls with the most wall length is the building and the rest is left out (see notes).
//   Not read: HATCH fills, DIMENSION graphics, ATTRIB text, XREFs, binary DXF.
//
// Example:
//   LoadOptions options;
//   options.image.resolution_m = 0.05;
//   RN_ASSIGN_OR_RETURN(FloorPlan plan, LoadFloorPlan("apartment.dxf", options));
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/site.hpp"
#include "reasonnavi/preprocess/image_io.hpp"

namespace reasonnavi::preprocess {

struct ImageLoadConfig {
  double resolution_m = 0.05;  // Edge of one pixel [m/px], in [0.001, 5].
  Point2 origin;  // World position of the lower-left corner of the image [m], |x|, |y| <= 1e7.
  // Grey levels 0..255 (after `negate`): v <= occupied_threshold is a wall, v >= free_threshold
  // is free, values in between are unknown. Unset: Otsu's threshold t between dark and light
  // pixels, with a mid-grey band only if the image has one (see LoadImageMap).
  std::optional<int> free_threshold;
  std::optional<int> occupied_threshold;
  bool negate = false;                          // Dark means free, light means wall.
  std::int64_t max_pixels = kDefaultMaxPixels;  // Larger images are refused before decoding.
};

// Errors: kInvalidArgument naming the field (resolution_m, origin, thresholds, max_pixels).
Status Validate(const ImageLoadConfig& config);

struct DxfLoadConfig {
  // ECMAScript regex (case-insensitive, searched anywhere in the layer name) selecting wall
  // layers. Empty: the built-in wall-like default (wall, wand, mur, A-WALL, A210/A-210,
  // structure, partition, column...), excluding door/window/furniture layers.
  std::string wall_layers_regex;
  // "m", "cm", "mm", "in", "ft": overrides $INSUNITS and the plausibility guess.
  std::optional<std::string> units;
  double resolution_m = 0.05;  // Grid cell edge [m/cell], in [0.001, 5].
  // Walls are drawn at least this thick [m] (never thinner than one cell), so they are
  // watertight at the grid resolution.
  double min_wall_thickness_m = 0.05;
  // Furniture layers become obstacles in the grid (they are always rendered in plan_png).
  bool furniture_is_obstacle = false;
  // Enclosed free pockets narrower than this everywhere (the inside of a wall drawn as two
  // lines) become walls [m].
  double min_free_width_m = 0.3;
  // Enclosed free regions smaller than this are not rooms (set unknown) [m^2].
  double min_region_area_m2 = 0.5;
  // For finding the outside only: gaps in the drawn lines up to this width (doorways without
  // a door symbol, small breaks) are closed before the flood fill from the border [m].
  double outside_gap_close_m = 1.2;
  // Obstacle geometry further apart than this belongs to separate drawings; the largest
  // (by wall length) is the building [m].
  double cluster_gap_m = 3.0;
  double margin_m = 0.5;                       // Free border around the drawing's extent [m].
  int render_long_side_px = 2048;              // Long side of plan_png [px].
  int max_block_depth = 16;                    // Nested INSERT recursion limit.
  std::int64_t max_cells = kDefaultMaxPixels;  // Larger grids are refused.
};

// Errors: kInvalidArgument naming the field (resolution_m, units, wall_layers_regex, ...).
Status Validate(const DxfLoadConfig& config);

struct LoadOptions {
  ImageLoadConfig image;
  DxfLoadConfig dxf;
};

// Raster floor plan. Pixel (row, col) becomes cell (row, col); plan_png is the image itself
// (RGB PNG) and plan_pixel_to_world = frame.ImageToWorldTransform(). Alpha < 255 is unknown.
// Errors: kNotFound (missing file); kInvalidArgument (empty, truncated, undecodable, bad config,
//         a map with no free or no occupied cells); kResourceExhausted (more than max_pixels).
Result<FloorPlan> LoadImageMap(const std::filesystem::path& path,
                               const ImageLoadConfig& config = {});

// ROS map_server map: the YAML names the image relative to its own directory. Fields: image,
// resolution, origin [x, y, yaw] (yaw must be 0), negate (0/1/bool), occupied_thresh,
// free_thresh, mode (trinary | scale | raw; default trinary). Other keys (e.g. `map_name`) are
// ignored, as map_server ignores them, with a warning naming them in `notes`; a key given twice
// is an error.
// Errors: kNotFound (YAML or image missing); kInvalidArgument (malformed YAML, a duplicate key,
//         a missing or absurd field, named with the file; no free or no occupied cells);
//         kResourceExhausted (image larger than max_pixels).
Result<FloorPlan> LoadRosMap(const std::filesystem::path& yaml,
                             std::int64_t max_pixels = kDefaultMaxPixels);

// DXF drawing (ASCII DXF). `notes` records the units used (and why) and the wall layers.
// Errors: kNotFound (missing file); kInvalidArgument (unparsable DXF, no wall layer, with the
//         layers found listed; units unknown or implausible; bad config; nothing enclosed);
//         kResourceExhausted (grid larger than max_cells).
Result<FloorPlan> LoadDxfMap(const std::filesystem::path& path, const DxfLoadConfig& config = {});

// Dispatch by extension (case-insensitive): .yaml/.yml -> LoadRosMap (with
// options.image.max_pixels), .dxf -> LoadDxfMap, anything else -> LoadImageMap.
// Errors: those of the loader; every message names the file.
Result<FloorPlan> LoadFloorPlan(const std::filesystem::path& path, const LoadOptions& options = {});

}  // namespace reasonnavi::preprocess
