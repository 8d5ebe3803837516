// reasonnavi/executor/occupancy_map.hpp
//
// The executor's online occupancy map: seeded from the static wall grid of the site, then
// updated from depth frames with log-odds (OctoMap defaults) and from blocked forward steps.
// Depth is reduced per image column (a level camera shares one azimuth per column): the nearest
// in-band obstacle is marked and the free range before it is ray-cast once per cell per frame,
// hits overriding misses. Clipped depth (z <= min or z >= max), NaN and 0 never mark; a column
// with a clipped-min reading is not cleared at all; z >= max clears only when configured.
//
// Example:
//   RN_ASSIGN_OR_RETURN(OccupancyMap map, OccupancyMap::Create(static_grid));
//   RN_RETURN_IF_ERROR(map.Integrate(observation.depth, observation.intrinsics, observation.pose));
//   if (map.IsOccupied(cell)) ...
#pragma once

#include <cstdint>
#include <vector>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/result.hpp"

namespace reasonnavi::executor {

struct OccupancyMapConfig {
  double border_m = 1.0;                // Unknown margin added around the static grid [m].
  double obstacle_min_height_m = 0.20;  // Obstacle height band above the floor [m].
  double obstacle_max_height_m = 1.00;
  double log_odds_hit = 0.85;
  double log_odds_miss = -0.40;
  double log_odds_min = -2.0;  // Clamp [log-odds].
  double log_odds_max = 3.5;
  double static_free_log_odds = -0.40;  // Seed of a free cell of the static grid.
  bool pin_static_walls = true;         // Static occupied cells are never cleared by depth.
  int column_stride = 1;                // Use every n-th image column (1 = all).
  int row_stride = 1;                   // Use every n-th row within a column.
  // A pixel clipped at max depth says "nothing within range". Off (the rule): it neither
  // marks nor clears. On (the reference's Habitat rule): it clears up to max depth.
  bool clear_from_max_range = false;
  double collision_near_m = 0.20;  // Strip marked ahead after a blocked forward step [m].
  double collision_far_m = 0.35;
  // A depth hit marks the cell this far behind it along the ray [cells], so that a face between
  // two cells marks the cell inside the obstacle.
  double hit_inset_cells = 0.5;
  double clear_step_cells = 0.5;  // Ray-casting step when clearing free space [cells].
};

// Errors: kInvalidArgument naming the field.
Status Validate(const OccupancyMapConfig& config);

// How one depth frame was used (for tests and debugging).
struct IntegrationStats {
  int columns_used = 0;      // Columns that produced a mark or a clearing.
  int pixels_valid = 0;      // Finite, within (min, max) depth.
  int pixels_invalid = 0;    // NaN, <= 0, or clipped at min depth.
  int pixels_max_range = 0;  // Clipped at max depth: free space, no mark.
  int cells_marked = 0;
  int cells_cleared = 0;
};

// Not thread-safe. Memory: two bytes per cell plus a float; a 30 x 30 m site at 5 cm is ~1 MB.
class OccupancyMap {
 public:
  // The map's frame is `static_grid.frame` grown by `border_m` on every side.
  // Errors: kInvalidArgument (bad grid or config).
  static Result<OccupancyMap> Create(const OccupancyGrid& static_grid,
                                     const OccupancyMapConfig& config = {});

  // Integrates one frame taken at `pose` (camera at the agent position, level, looking along
  // pose.yaw, mount height from the intrinsics). O(pixels + cells on the rays).
  // Errors: kInvalidArgument if the image is empty, its size differs from the intrinsics, or the
  // intrinsics are unusable (fx <= 0, min >= max depth). The map is unchanged on error.
  Result<IntegrationStats> Integrate(const DepthImage& depth, const CameraIntrinsics& intrinsics,
                                     const Pose2& pose);

  // Marks the strip [collision_near_m, collision_far_m] ahead of `pose`, `width_cells` wide
  // (1, 3 or 5), as occupied with saturated log-odds.
  void MarkCollision(const Pose2& pose, int width_cells);

  // Resets depth-made obstacles within `radius_m` of `center` to unknown, except saturated and
  // pinned static cells (recovery "clear stale obstacles"). Returns the number of cells reset.
  int ClearObstacles(Point2 center, double radius_m);

  const GridFrame& frame() const { return frame_; }
  bool IsOccupied(Cell cell) const;  // Log-odds > 0 (or pinned). Outside the map: false.
  bool IsKnown(Cell cell) const;     // Ever observed or seeded. Outside the map: false.
  CellState State(Cell cell) const;  // kUnknown outside the map.
  float LogOdds(Cell cell) const;    // 0 outside the map or for unknown cells.
  // Snapshot as a core grid (occupied / free / unknown).
  OccupancyGrid ToGrid() const;
  // Monotone counter, incremented whenever any cell changes occupancy class.
  std::uint64_t revision() const { return revision_; }
  const OccupancyMapConfig& config() const { return config_; }

 private:
  OccupancyMap() = default;
  void SetLogOdds(std::size_t index, float value);
  // Steps of Integrate (defined in occupancy_map.cpp).
  struct FrameContext;
  struct ColumnScan;
  std::uint32_t NextStamp();
  // Pass 1 on image column `u`: marks its in-band hits and says what it may clear.
  ColumnScan ScanColumn(const FrameContext& frame, int u);
  // True if the hit `forward_m` ahead and `left_m` left of the camera counted as a mark.
  bool MarkHit(const FrameContext& frame, double forward_m, double left_m);
  // Pass 2 on one ray; returns the number of cells cleared.
  int ClearRay(const FrameContext& frame, double azimuth_rad, double range_m);

  OccupancyMapConfig config_;
  GridFrame frame_;
  std::vector<float> log_odds_;
  std::vector<std::uint8_t> known_;
  std::vector<std::uint8_t> pinned_;
  std::vector<std::uint32_t> stamp_;
  std::uint32_t frame_counter_ = 0;
  std::uint64_t revision_ = 0;
};

}  // namespace reasonnavi::executor
