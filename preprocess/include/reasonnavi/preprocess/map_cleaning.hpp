// reasonnavi/preprocess/map_cleaning.hpp
//
// Cleaning of a real robot map before room segmentation (issue 10). SLAM occupancy grids differ
// from drawn plans in three ways that break a distance-transform segmentation, and each has a
// step here:
//
//  1. Free space that is no room: laser rays that fan out through glass and open doors, scan
//     spikes, and free pixels inside double-line walls. A free cell survives only if it lies in
//     the morphological opening of free space by a disk of `min_passage_width_m` / 2 (a place a
//     robot-sized disk can reach), or within `reattach_distance_m` of such a place along free
//     space (the thin rim along walls). Opened components smaller than `min_region_area_m2`, and
//     those that are mostly unknown inside their own closing (a sparse fan of rays, not a room)
//     are removed as well. Removed cells become unknown in the cleaned grid. Thin free space
//     inside the building envelope (obstacles closed over `envelope_gap_m`, the outside flooded
//     from the map border) within two cells of unknown space and leading from kept space, such
//     as the rays into a room seen from its door, is not segmented but takes the room it leads from
//     (kThinFree); free pixels walled in on both sides (inside a double wall) are removed.
//  2. Clutter: furniture, people and scan noise. Obstacle components that are small, do not
//     touch the map border and are compact (area / half-thickness^2 within
//     `max_clutter_elongation`) become free in the cleaned grid, so they create no wall, room or
//     door. Long thin pieces (free-standing walls) are structure and stay.
//  3. Partial walls: dotted or broken wall lines. The map's dominant wall directions are taken
//     from a length-weighted histogram of straight wall segments (probabilistic Hough transform,
//     directions modulo 180 degrees), as ROSE / ROSE2 take them from the spectrum of the map
//     (Kucner et al. 2020; Luperto et al. 2022). Along each dominant direction, a gap of at most
//     `max_wall_gap_m` between two collinear wall runs of at least `min_wall_run_m` each is
//     closed. Doors stay open because they are wider than `max_wall_gap_m`; and a completion
//     that would cut free space off from the rest (a part a robot-sized disk covers at least
//     `min_region_area_m2` of, e.g. a room whose door leaf shows as dots across its only
//     doorway) is not made: every added wall piece next to that space is dropped.
//
// The cleaned grid is what segmentation sees; the robot's own grid (and so navigation) is not
// changed. `changes` records, per cell, what cleaning did, for the debug render and for the
// pipeline, which keeps labels off removed cells.
//
// Example:
//   RN_ASSIGN_OR_RETURN(MapCleaning cleaning, CleanMap(plan.grid));
//   RN_ASSIGN_OR_RETURN(RoomSegmentation seg, SegmentRooms(cleaning.grid));
//   RN_ASSIGN_OR_RETURN(Image debug, RenderCleaning(plan.grid, cleaning));
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/image.hpp"
#include "reasonnavi/core/result.hpp"

namespace reasonnavi::preprocess {

struct MapCleaningConfig {
  bool enabled = true;  // false: the cleaned grid is the input grid, nothing is recorded.

  // Step 1, free space that is no room.
  // Narrowest free passage that counts as space a robot can be in [m] (the opening's diameter).
  double min_passage_width_m = 0.3;
  // Free cells outside the opening but within this distance of it (along free space) are kept:
  // the rim along walls and furniture [m].
  double reattach_distance_m = 0.25;
  // Opened free components smaller than this are removed [m^2].
  double min_region_area_m2 = 1.0;
  // An opened free component whose closing (disk of `sparse_closing_m`) is more than this
  // fraction unknown is a fan of rays, not a room, and is removed.
  double max_unknown_fraction = 0.5;
  double sparse_closing_m = 0.3;  // [m]

  // Step 2, clutter.
  double max_clutter_area_m2 = 1.5;  // Obstacle components up to this area may be clutter [m^2].
  double max_clutter_elongation = 10.0;  // ... if area / half-thickness^2 is at most this.

  // Step 3, wall completion.
  double max_wall_gap_m = 0.5;        // Widest gap closed along a wall line [m].
  double min_wall_run_m = 0.3;        // A wall run on each side of a gap is at least this [m].
  double min_direction_share = 0.15;  // A dominant direction has this share of wall length.
  int max_directions = 4;             // At most this many dominant directions are used.

  // The building envelope: obstacles are closed over gaps up to this wide before the outside is
  // flooded from the map border [m]. Rays outside it are removed; rays inside it take the
  // label of the room they lead from.
  double envelope_gap_m = 2.0;
};

// Errors: kInvalidArgument naming the field and value.
Status Validate(const MapCleaningConfig& config);

// What cleaning did to one cell (MapCleaning::changes).
enum class CleaningChange : std::uint8_t {
  kNone = 0,
  kFreeRemoved = 1,     // Free in the input, unknown in the cleaned grid (rays, specks, slivers).
  kClutterRemoved = 2,  // Occupied in the input, free in the cleaned grid.
  kWallAdded = 3,       // Free or unknown in the input, occupied in the cleaned grid.
  kThinFree = 4,        // Free in the input, unknown in the cleaned grid, but inside the
                        // building envelope and joined to kept space: it takes that room's label.
};

struct CleaningSummary {
  std::int64_t free_removed_cells = 0;
  std::int64_t clutter_removed_cells = 0;
  int clutter_components = 0;
  std::int64_t wall_added_cells = 0;
  std::int64_t thin_free_cells = 0;         // kThinFree.
  std::vector<double> wall_directions_deg;  // Dominant directions found, [0, 180) degrees.
  std::int64_t free_cells_before = 0;
  std::int64_t free_cells_after = 0;

  // One line for logs: "removed 12.3 m^2 of free space ..., 41 clutter blobs ..., ...".
  std::string Describe(double resolution_m) const;
};

struct MapCleaning {
  OccupancyGrid grid;            // What segmentation sees; same frame as the input.
  Raster<std::uint8_t> changes;  // Grid-sized CleaningChange values.
  CleaningSummary summary;
};

// Deterministic. O(cells * directions).
// Errors: kInvalidArgument (bad config or grid);
//         kFailedPrecondition (no free space is left: the message says what was removed);
//         kInternal (an OpenCV exception, with context).
Result<MapCleaning> CleanMap(const OccupancyGrid& grid, const MapCleaningConfig& config = {});

// The input map in grey with what cleaning removed and added painted over it, for people:
// removed free space orange, removed clutter blue, added wall cells red. Grid-sized RGB.
// Errors: kInvalidArgument (cleaning.changes does not match the grid).
Result<Image> RenderCleaning(const OccupancyGrid& grid, const MapCleaning& cleaning);

}  // namespace reasonnavi::preprocess
