// reasonnavi/sim/scene_generation.hpp
//
// Scenes for the evaluation world:
//  - GenerateHouse: a procedural house. A rectangular outline is cut into rooms (a hallway
//    strip with rooms on both sides for >= 5 rooms, recursive splits otherwise), rooms get types
//    (bedroom, bathroom, kitchen, living, dining, office, hallway) by size, doors connect every
//    room, and furniture follows per-room rules (a bed in a bedroom, toilet+sink in a bathroom,
//    couch+tv in the living room, ...), kept off doorways and never disconnecting free space.
//  - FurnishMap: furniture for a real map (ROS map, IPA map, floor-plan layout). Rooms are found
//    with a distance-transform method (free-space clearance cores, grown back over free space),
//    or taken from a caller-supplied label image.
//  - Outputs: map.png (walls only, black on white, the scene's map), plan.png (a floor plan
//    with furniture symbols for people and MLLMs) and plan.dxf (the same content, R12-style
//    ASCII DXF, layers WALLS, DOORS, FURNITURE, TEXT, metres). Which text the plans carry is
//    PlanLabels: none, the room names, or the room names and a label per furniture piece. The
//    text is what `reasonnavi preprocess plan.dxf` reads as CAD labels (room names and types);
//    scene.json's rooms and objects (ground truth) are written whatever the plan shows.
//
// Everything is deterministic in the seed.
//
// Example:
//   RN_ASSIGN_OR_RETURN(GeneratedScene house, GenerateHouse({.random_seed = 7, .rooms = 6}));
//   RN_RETURN_IF_ERROR(WriteGeneratedScene(house, "scenes/house_007"));
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/habitat.hpp"
#include "reasonnavi/core/image.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/sim/scene.hpp"

namespace reasonnavi::sim {

// The text on plan.png / plan.dxf (layer TEXT): kNone no text at all; kNames each room's name
// (e.g. "BEDROOM 2") at a point inside it; kAll the room names plus each furniture piece's
// category (e.g. "BED", "TV") beside its symbol.
enum class PlanLabels { kNone, kNames, kAll };

// "none", "names", "all".
std::string_view PlanLabelsName(PlanLabels labels);
// Errors: kInvalidArgument naming the value and the accepted ones.
Result<PlanLabels> ParsePlanLabels(std::string_view name);

struct HouseConfig {
  std::uint64_t random_seed = 1;
  PlanLabels labels = PlanLabels::kNames;  // Text on plan.png / plan.dxf.
  int rooms = 6;                           // 2..12, hallway included.
  double resolution_m = 0.05;              // map.png [m/px].
  double plan_resolution_m = 0.02;         // plan.png [m/px].
  double wall_thickness_m = 0.15;
  double door_width_m = 0.9;
  // Furniture keeps navigable space connected for this radius [m].
  double agent_radius_m = kHabitatObjectNav.agent_radius_m;
  std::string name;  // Scene name; default "house_<seed>".

  // Layout tunables (defaults give the reference houses; change them only on purpose).
  double outline_margin_m = 0.5;  // Free border around the house [m].
  int hallway_min_rooms = 5;      // From this many rooms: hallway strip layout, else splits.
  // Hallway layout: top-row room widths and both rows' depths, uniform in [min, max] [m].
  double room_width_min_m = 3.0;
  double room_width_max_m = 4.6;
  double room_depth_min_m = 3.4;
  double room_depth_max_m = 4.6;
  double hallway_width_m = 1.5;  // [m]
  // Bottom-row widths: relative weights uniform in [min, max], scaled to the top row's width.
  double bottom_weight_min = 0.7;
  double bottom_weight_max = 1.3;
  // Split layout: outline width uniform in [min, max] plus per_room * (rooms - 2), depth in
  // [min, max] [m].
  double split_width_min_m = 6.0;
  double split_width_max_m = 8.5;
  double split_width_per_room_m = 1.0;
  double split_depth_min_m = 5.0;
  double split_depth_max_m = 7.0;
  // Doors: keep this far (beyond the wall thickness) from a wall's ends [m]; swing to the +side
  // with this probability; furniture stays this far beyond half a door width from its centre [m].
  double door_jamb_m = 0.15;
  double door_swing_positive_probability = 0.5;
  double door_keep_clear_m = 0.75;
  int max_objects_per_room = 10;
};
Status Validate(const HouseConfig& config);

struct FurnishConfig {
  std::uint64_t random_seed = 1;
  PlanLabels labels = PlanLabels::kNames;                    // Text on plan.png / plan.dxf.
  double agent_radius_m = kHabitatObjectNav.agent_radius_m;  // [m]
  double min_room_area_m2 = 4.0;   // Smaller regions get no room of their own.
  double door_clearance_m = 0.45;  // Free-space clearance that separates rooms (doors narrower).
  double plan_resolution_m = 0.0;  // plan.png [m/px]; 0 = the map's resolution.
  int max_objects_per_room = 8;
  std::string name;
};
Status Validate(const FurnishConfig& config);

// A wall, door or furniture piece as drawn in plan.png / plan.dxf.
struct PlanDrawing {
  std::vector<Polygon2> walls;  // Wall outlines (closed polygons), world [m].
  struct Door {
    Point2 hinge;       // World [m].
    Point2 closed_end;  // Leaf end in the closed position (along the wall).
    Point2 open_end;    // Leaf end when open (swing arc from closed to open).
  };
  std::vector<Door> doors;
};

struct GeneratedScene {
  Scene scene;                       // map.kind = kImage, map "map.png"; walls filled.
  PlanDrawing drawing;               // For plan.dxf (generated houses; empty for real maps).
  bool walls_from_grid = false;      // Real maps: plan.png draws walls from the grid.
  std::vector<int> facing;           // Per object: 0 +x, 1 +y, 2 -x, 3 -y (the front's direction).
  std::vector<std::string> symbols;  // Per object: plan symbol (bed, toilet, couch, ...).
  LabelImage room_labels;            // Real maps: the rooms used (0 none, k+1 room k).
  PlanLabels labels = PlanLabels::kNames;  // Text on plan.png / plan.dxf.
};

// Errors: kInvalidArgument (config); kInternal if no valid layout was found.
Result<GeneratedScene> GenerateHouse(const HouseConfig& config);

// `walls` is the loaded map; `room_labels` (optional, grid-sized, 0 = none, k+1 = room k) is
// used instead of the built-in room finder. The scene's map reference is `map` (kept as is).
// Errors: kInvalidArgument (config, label size), kFailedPrecondition (no free space / no room).
Result<GeneratedScene> FurnishMap(const OccupancyGrid& walls, const MapRef& map,
                                  const FurnishConfig& config,
                                  const std::optional<LabelImage>& room_labels = std::nullopt);

// The built-in room finder used by FurnishMap: labels 0 = none, k+1 = room k.
LabelImage FindRooms(const OccupancyGrid& walls, double door_clearance_m, double min_room_area_m2);

// plan.png: walls, doors, furniture symbols and the text of `generated.labels`, at
// `resolution_m` per pixel.
// The image covers the map's extent (lower-left corner = map origin).
Image DrawPlan(const GeneratedScene& generated, double resolution_m);
// plan.dxf text: HEADER ($INSUNITS 6 = metres), TABLES (layers), ENTITIES.
std::string PlanDxf(const GeneratedScene& generated);
// Black-on-white walls image of an occupancy grid (unknown drawn black).
Image WallsImage(const OccupancyGrid& walls);

// Writes scene.json, plan.png, plan.dxf and (for generated houses, map.kind == kImage with
// relative path "map.png") map.png into `dir` (created). Errors: kPermissionDenied/kInternal.
Status WriteGeneratedScene(const GeneratedScene& generated, const std::filesystem::path& dir);

// PNG encoding through OpenCV (sim-private codec; RGB or grey).
Result<EncodedImage> EncodePngImage(const Image& image);
Status WritePngFile(const std::filesystem::path& path, const Image& image);

}  // namespace reasonnavi::sim
