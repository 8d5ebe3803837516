// reasonnavi/preprocess/room_segmentation.hpp
//
// Room segmentation of an occupancy grid into a label image (docs/design.md §3.2).
//
// Two methods:
//  - kPaper: the paper's pipeline as written: morphological close of the wall mask, Euclidean
//    distance transform (EDT) of free space, normalise to [0,255], Gaussian blur, Otsu threshold
//    -> sure foreground (room cores), dilated walls -> sure background, markers = connected
//    components + 1 with the unknown band 0, watershed, then rooms under a minimum area are
//    merged into the neighbour with the best score of shared boundary length and centroid
//    proximity.
//  - kAdaptive (default): the same EDT + watershed skeleton with seeds that adapt to the map
//    and a door-aware merge (see room_segmentation.cpp for the details and the IPA benchmark in
//    bench/ipa_segmentation.cpp for its figures).
//
// Unknown cells are never free. Every free cell gets a room unless it belongs to a connected
// free component smaller than `min_component_area_m2` (specks stay 0) or to an isolated free
// island (no neighbouring room, more unknown than wall cells on its border) smaller than
// `min_room_area_m2`: SLAM speckle and scan noise stay 0 instead of becoming rooms, while a
// small walled closet stays a room (the largest region is always kept).
//
// Example:
//   RoomSegmentationConfig config;                       // kAdaptive
//   RN_ASSIGN_OR_RETURN(RoomSegmentation seg, SegmentRooms(plan.grid, config));
//   int rooms = seg.room_count;                          // labels 1..rooms in seg.labels
#pragma once

#include <vector>

#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/result.hpp"

namespace reasonnavi::preprocess {

enum class SegmentationMethod {
  kPaper,     // docs/design.md §3.2 exactly.
  kAdaptive,  // Improved: adaptive seeds, door-aware merge. The default.
};

struct RoomSegmentationConfig {
  SegmentationMethod method = SegmentationMethod::kAdaptive;
  // Rooms smaller than this are merged into their best neighbour; isolated ones (no neighbour)
  // bordered more by unknown than by wall cells are left unlabelled (0) [m^2].
  double min_room_area_m2 = 2.0;
  // Connected free components smaller than this are left unlabelled (0) [m^2].
  double min_component_area_m2 = 0.05;
  // Morphological close of the wall mask (removes one-cell gaps in walls) [m]; 0 disables.
  double wall_closing_radius_m = 0.05;

  // kPaper only.
  double paper_blur_sigma_m = 0.25;     // Gaussian blur of the normalised EDT [m].
  double paper_wall_dilation_m = 0.10;  // Walls dilated by this are sure background [m].

  // kAdaptive only.
  // A neck at most this wide (twice its clearance) can separate two rooms (a door) [m].
  double max_door_width_m = 1.6;
  // A room core must reach this clearance (distance to the nearest obstacle) [m].
  double min_core_clearance_m = 0.3;
  // ... and rise at least this far above the neck where it meets another room [m] ...
  double min_persistence_m = 0.2;
  // ... and be at least this many times the neck's clearance ...
  double min_peak_ratio = 1.3;
  // ... and have flooded at least this area by then [m^2].
  double min_core_area_m2 = 0.5;
  // Obstacle components up to this area that are enclosed by free space (furniture, pillars)
  // are ignored when seeds are chosen [m^2]; 0 disables.
  double max_furniture_area_m2 = 2.0;
  // ... and compact: area / half-thickness^2 at most this (a 1.75:1 rectangle gives 7); longer,
  // thinner pieces are free-standing walls and are kept.
  double max_furniture_elongation = 7.0;
  // Two regions kept apart at a neck too wide to be a door are one room: two corridor-like
  // rooms (area / peak clearance^2 >= 7, i.e. longer than 1.75:1) at a neck at least this many
  // times the typical width of the wider one (twice its median ridge clearance: a corridor
  // narrowed by furniture), and any two where the one with the lower peak clearance is compact
  // and peaks below 1.7 times the neck's clearance (an alcove, or a room pinched by clutter; a
  // hallway barely wider than its doors keeps them), and any two that share more than 3 times
  // the neck's width of boundary (a row of furniture with gaps, not a door). Never a room
  // hanging off the long side of a corridor at least twice its length (an office door, however
  // wide). 0 disables these merges.
  double min_opening_ratio = 0.5;
};

// Errors: kInvalidArgument naming the field and value.
Status Validate(const RoomSegmentationConfig& config);

struct RoomSegmentation {
  LabelImage labels;  // Grid-sized: 0 = no room, k + 1 = room k.
  int room_count = 0;
  std::vector<Segment2> doors;  // Detected doors/openings between rooms, world [m].
};

// Deterministic: the same grid and config give the same labels, ids and order. Rooms are
// numbered in order of their first cell in row-major order (top-left-most first).
// Complexity: O(cells log cells) (a few full-grid passes plus a priority-queue flood).
// Errors: kInvalidArgument (bad config, invalid grid);
//         kFailedPrecondition (no free cells, e.g. an all-wall or all-unknown map);
//         kInternal (an OpenCV exception, with context).
Result<RoomSegmentation> SegmentRooms(const OccupancyGrid& grid,
                                      const RoomSegmentationConfig& config = {});

// Removes the rooms with absorb[k] set (room k has label k + 1): each is merged into the kept
// room it shares the longest 4-connected boundary with, or left without a room (label 0) when
// it touches no kept room. Labels are renumbered as SegmentRooms numbers them and the doors
// are found again. Used to drop rooms where no node fits (see pipeline.hpp).
// Errors: kInvalidArgument (absorb.size() != room_count, labels not frame-sized).
Result<RoomSegmentation> AbsorbRooms(const RoomSegmentation& segmentation,
                                     const std::vector<bool>& absorb, const GridFrame& frame,
                                     const RoomSegmentationConfig& config = {});

}  // namespace reasonnavi::preprocess
