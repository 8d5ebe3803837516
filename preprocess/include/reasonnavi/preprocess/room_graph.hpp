// reasonnavi/preprocess/room_graph.hpp
//
// The room polygon graph (docs/design.md §3.2): each room label becomes a polygon with holes in
// world coordinates (traced on cell corners, simplified with CGAL within a tolerance while staying
// simple: outer CCW, holes CW), with its area, centroid and an interior label point, plus the
// adjacency between rooms that touch across a thin wall or a door line.
//
// Room names come from text labels (e.g. CAD TEXT "KITCHEN") that fall inside the room; the
// type is inferred from common words (kitchen, bedroom, bathroom, living room, dining, office,
// hallway ...).
//
// Example:
//   RN_ASSIGN_OR_RETURN(RoomSegmentation seg, SegmentRooms(plan.grid));
//   RN_ASSIGN_OR_RETURN(RoomGraph graph, BuildRoomGraph(plan.grid, seg, plan.labels));
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/site.hpp"
#include "reasonnavi/preprocess/room_segmentation.hpp"

namespace reasonnavi::preprocess {

struct RoomGraphConfig {
  // Maximum deviation of the simplified boundary from the traced cell boundary [m]; 0 keeps
  // every cell corner (collinear points are still removed).
  double simplify_tolerance_m = 0.05;
  // Rooms whose cells come within this distance (across a thin wall or door line) are
  // adjacent [m].
  double adjacency_max_gap_m = 0.3;
  // Adjacencies whose shared boundary is shorter than this are dropped [m].
  double min_shared_boundary_m = 0.1;
  // Threads building polygons (the caller's included), one of them computing the adjacency
  // meanwhile; 0 = one per hardware thread. The graph is the same for every value.
  int threads = 0;
};

// Errors: kInvalidArgument naming the field and value (threads in 0..256).
Status Validate(const RoomGraphConfig& config);

struct RoomGraph {
  std::vector<Room> rooms;               // rooms[k] is label k + 1; id k, number k + 1.
  std::vector<RoomAdjacency> adjacency;  // Sorted by (a, b), a < b.
};

// Room type from a label text, lower case ("kitchen", "bedroom", "bathroom", "living room",
// "dining room", "office", "hallway"); empty if no known word occurs.
std::string InferRoomType(std::string_view text);

// Deterministic (the same graph for any thread count and on every run). Time: a few passes over
// the grid plus, per room, O(n log n) in its boundary vertices (CGAL); memory: a few grid-sized
// rasters. A room's polygon is its largest connected piece (a room split into several
// pieces keeps the others only in the label raster and in area_m2).
// Errors: kInvalidArgument (bad config, label image size differs from the grid, labels outside
//         1..room_count); kInternal (CGAL or OpenCV failure, with the room number).
Result<RoomGraph> BuildRoomGraph(const OccupancyGrid& grid, const RoomSegmentation& segmentation,
                                 const std::vector<TextLabel>& labels,
                                 const RoomGraphConfig& config = {});

}  // namespace reasonnavi::preprocess
