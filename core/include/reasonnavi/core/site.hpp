// reasonnavi/core/site.hpp
//
// The site model: what one-time preprocessing produces for a floor and what the site bundle
// stores. Preprocess fills it, cache persists it, reasoning and review read it. All positions
// are world metres (docs/design.md §4.1); images are encoded PNG bytes so that no module needs a
// codec to carry them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/ids.hpp"
#include "reasonnavi/core/image.hpp"

namespace reasonnavi {

enum class MapSourceKind { kImage, kRosYaml, kDxf };

// A text label from the drawing (CAD TEXT/MTEXT) or a scene, e.g. "KITCHEN".
struct TextLabel {
  std::string text;
  Point2 position;        // World [m]: the text's insertion point or centre.
  double height_m = 0.0;  // Text height [m]; 0 if unknown.

  bool operator==(const TextLabel&) const = default;
};

// What a loader produces: the grid, the picture shown to the MLLM, and labels.
struct FloorPlan {
  OccupancyGrid grid;
  EncodedImage plan_png;        // The plan as a person sees it (grid size unless a DXF render).
  Affine2 plan_pixel_to_world;  // Maps plan_png pixel coordinates (u, v) to world [m].
  std::vector<TextLabel> labels;
  MapSourceKind source_kind = MapSourceKind::kImage;
  std::string source_path;
  std::string notes;  // Human-readable decisions taken while loading (units guessed, layers used).
};

struct Room {
  RoomId id;                  // Dense 0..K-1.
  int number = 0;             // Shown to people and MLLMs: id + 1.
  std::string name;           // From a CAD label or review; empty if unknown.
  std::string type;           // e.g. "bedroom", "kitchen"; empty if unknown.
  PolygonWithHoles2 polygon;  // World [m], simplified.
  double area_m2 = 0.0;       // From the label raster (exact cell count x res^2).
  Point2 centroid;
  Point2 label_point;  // Guaranteed inside the room; where its number is drawn.

  bool operator==(const Room&) const = default;
};

struct RoomAdjacency {
  RoomId a;  // a < b.
  RoomId b;
  double shared_boundary_m = 0.0;  // Length of the boundary the two rooms share [m].
  std::vector<Segment2> doors;     // Door or opening segments across that boundary.

  bool operator==(const RoomAdjacency&) const = default;
};

struct NavNode {
  NodeId id;        // Dense 0..N-1 within the map.
  int number = 0;   // Shown to people and MLLMs; numbered 1..n within its room's crop.
  Point2 position;  // World [m].
  RoomId room;      // Unset if the node lies in no room.

  bool operator==(const NavNode&) const = default;
};

enum class RenderKind {
  kRoomsOverview,  // Whole map, room boundaries in white, room numbers.
  kRoomCrop,       // One room, plain.
  kRoomNodes,      // One room with its numbered nodes.
};

struct Render {
  RenderKind kind = RenderKind::kRoomsOverview;
  RoomId room;             // Unset for the overview.
  int width = 0;           // [px]
  int height = 0;          // [px]
  Affine2 pixel_to_world;  // (u, v) pixel coordinates -> world [m].
  EncodedImage png;

  bool operator==(const Render&) const = default;
};

struct Provenance {
  std::string source_path;
  std::string source_sha256;  // Of the input file (for ROS maps: YAML and image, concatenated).
  std::string reasonnavi_version;
  std::string created_utc;  // ISO 8601.

  bool operator==(const Provenance&) const = default;
};

// One floor of a site.
struct SiteMap {
  std::string name;  // Unique within a bundle, e.g. "ground".
  FloorPlan plan;
  LabelImage room_labels;  // Grid-sized: 0 = no room, k + 1 = room k.
  std::vector<Room> rooms;
  std::vector<RoomAdjacency> adjacency;
  std::vector<NavNode> nodes;
  std::vector<Render> renders;
  std::string parameters_json;  // Every preprocessing parameter used, as one JSON object.
  Provenance provenance;
};

}  // namespace reasonnavi
