// Online occupancy map: log-odds updates from depth columns (see occupancy_map.hpp).
#include "reasonnavi/executor/occupancy_map.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "camera_geometry.hpp"

namespace reasonnavi::executor {
namespace {

bool Finite(double v) { return std::isfinite(v); }

}  // namespace

Status Validate(const OccupancyMapConfig& c) {
  auto bad = [](const char* field, double value) {
    return MakeError(ErrorCode::kInvalidArgument, "OccupancyMapConfig.", field, " = ", value,
                     " is out of range");
  };
  if (!Finite(c.border_m) || c.border_m < 0.0 || c.border_m > 50.0)
    return bad("border_m", c.border_m);
  if (!Finite(c.obstacle_min_height_m) || c.obstacle_min_height_m < 0.0)
    return bad("obstacle_min_height_m", c.obstacle_min_height_m);
  if (!Finite(c.obstacle_max_height_m) || c.obstacle_max_height_m <= c.obstacle_min_height_m)
    return bad("obstacle_max_height_m", c.obstacle_max_height_m);
  if (!Finite(c.log_odds_hit) || c.log_odds_hit <= 0.0) return bad("log_odds_hit", c.log_odds_hit);
  if (!Finite(c.log_odds_miss) || c.log_odds_miss >= 0.0)
    return bad("log_odds_miss", c.log_odds_miss);
  if (!Finite(c.log_odds_min) || c.log_odds_min >= 0.0) return bad("log_odds_min", c.log_odds_min);
  if (!Finite(c.log_odds_max) || c.log_odds_max <= 0.0) return bad("log_odds_max", c.log_odds_max);
  if (!Finite(c.static_free_log_odds) || c.static_free_log_odds < c.log_odds_min ||
      c.static_free_log_odds > 0.0)
    return bad("static_free_log_odds", c.static_free_log_odds);
  if (c.column_stride < 1 || c.column_stride > 64) return bad("column_stride", c.column_stride);
  if (c.row_stride < 1 || c.row_stride > 64) return bad("row_stride", c.row_stride);
  if (!Finite(c.collision_near_m) || c.collision_near_m < 0.0)
    return bad("collision_near_m", c.collision_near_m);
  if (!Finite(c.collision_far_m) || c.collision_far_m < c.collision_near_m)
    return bad("collision_far_m", c.collision_far_m);
  if (!Finite(c.hit_inset_cells) || c.hit_inset_cells < 0.0 || c.hit_inset_cells > 1.0)
    return bad("hit_inset_cells", c.hit_inset_cells);
  if (!Finite(c.clear_step_cells) || c.clear_step_cells <= 0.0 || c.clear_step_cells > 1.0)
    return bad("clear_step_cells", c.clear_step_cells);
  return OkStatus();
}

Result<OccupancyMap> OccupancyMap::Create(const OccupancyGrid& static_grid,
                                          const OccupancyMapConfig& config) {
  RN_RETURN_IF_ERROR(Validate(config));
  RN_RETURN_IF_ERROR(Validate(static_grid));
  OccupancyMap map;
  map.config_ = config;
  const double res = static_grid.frame.resolution_m;
  const int border = static_cast<int>(std::ceil(config.border_m / res - 1e-9));
  map.frame_ = GridFrame{.rows = static_grid.frame.rows + 2 * border,
                         .cols = static_grid.frame.cols + 2 * border,
                         .resolution_m = res,
                         .origin = {static_grid.frame.origin.x - border * res,
                                    static_grid.frame.origin.y - border * res}};
  const std::size_t n = map.frame_.size();
  map.log_odds_.assign(n, 0.0f);
  map.known_.assign(n, 0);
  map.pinned_.assign(n, 0);
  map.stamp_.assign(n, 0);
  for (int r = 0; r < static_grid.frame.rows; ++r) {
    for (int c = 0; c < static_grid.frame.cols; ++c) {
      const CellState s = static_grid.at(Cell{r, c});
      const std::size_t i = map.frame_.Index(Cell{r + border, c + border});
      if (s == CellState::kOccupied) {
        map.log_odds_[i] = static_cast<float>(config.log_odds_max);
        map.known_[i] = 1;
        map.pinned_[i] = config.pin_static_walls ? 1 : 0;
      } else if (s == CellState::kFree) {
        map.log_odds_[i] = static_cast<float>(config.static_free_log_odds);
        map.known_[i] = 1;
      }
    }
  }
  return map;
}

bool OccupancyMap::IsOccupied(Cell cell) const {
  if (!frame_.Contains(cell)) return false;
  const std::size_t i = frame_.Index(cell);
  return known_[i] != 0 && (pinned_[i] != 0 || log_odds_[i] > 0.0f);
}

bool OccupancyMap::IsKnown(Cell cell) const {
  return frame_.Contains(cell) && known_[frame_.Index(cell)] != 0;
}

CellState OccupancyMap::State(Cell cell) const {
  if (!IsKnown(cell)) return CellState::kUnknown;
  return IsOccupied(cell) ? CellState::kOccupied : CellState::kFree;
}

float OccupancyMap::LogOdds(Cell cell) const {
  return frame_.Contains(cell) ? log_odds_[frame_.Index(cell)] : 0.0f;
}

OccupancyGrid OccupancyMap::ToGrid() const {
  OccupancyGrid grid{.frame = frame_, .cells = std::vector<CellState>(frame_.size())};
  for (int r = 0; r < frame_.rows; ++r) {
    for (int c = 0; c < frame_.cols; ++c) grid.cells[frame_.Index({r, c})] = State({r, c});
  }
  return grid;
}

void OccupancyMap::SetLogOdds(std::size_t i, float value) {
  const bool was_occ = known_[i] != 0 && (pinned_[i] != 0 || log_odds_[i] > 0.0f);
  const bool was_known = known_[i] != 0;
  value = std::clamp(value, static_cast<float>(config_.log_odds_min),
                     static_cast<float>(config_.log_odds_max));
  log_odds_[i] = value;
  known_[i] = 1;
  const bool is_occ = pinned_[i] != 0 || value > 0.0f;
  if (was_occ != is_occ || !was_known) ++revision_;
}

namespace {

// Tolerance for "equal to the clip bound": depth is often stored as float.
constexpr double kMinClipTolerance_m = 1e-4;
constexpr double kMaxClipTolerance_m = 1e-3;
constexpr double kClipRelativeTolerance = 1e-4;  // Of the clip bound.

// Errors: kInvalidArgument (see Integrate).
Status CheckFrame(const DepthImage& depth, const CameraIntrinsics& k, const Pose2& pose) {
  if (depth.width <= 0 || depth.height <= 0 || depth.depth_m.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "depth image is empty");
  }
  if (depth.depth_m.size() !=
      static_cast<std::size_t>(depth.width) * static_cast<std::size_t>(depth.height)) {
    return MakeError(ErrorCode::kInvalidArgument, "depth image has ", depth.depth_m.size(),
                     " values for ", depth.width, "x", depth.height);
  }
  if (depth.width != k.width || depth.height != k.height) {
    return MakeError(ErrorCode::kInvalidArgument, "depth image is ", depth.width, "x", depth.height,
                     " but the intrinsics say ", k.width, "x", k.height);
  }
  if (!(k.fx > 0.0) || !(k.fy > 0.0) || !Finite(k.cx) || !Finite(k.cy)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "camera intrinsics fx/fy/cx/cy unusable (fx=", k.fx, ", fy=", k.fy, ")");
  }
  if (!(k.min_depth_m >= 0.0) || !(k.max_depth_m > k.min_depth_m) || !Finite(k.max_depth_m)) {
    return MakeError(ErrorCode::kInvalidArgument, "camera depth range [", k.min_depth_m, ", ",
                     k.max_depth_m, "] unusable");
  }
  if (!Finite(pose.x) || !Finite(pose.y) || !Finite(pose.yaw)) {
    return MakeError(ErrorCode::kInvalidArgument, "pose is not finite");
  }
  return OkStatus();
}

enum class DepthClass { kInvalid, kTooClose, kMaxRange, kValid };

DepthClass ClassifyDepth(double z, const CameraIntrinsics& k, double eps_min, double eps_max) {
  if (!std::isfinite(z) || z <= 0.0) return DepthClass::kInvalid;
  if (z <= k.min_depth_m + eps_min) return DepthClass::kTooClose;
  if (z >= k.max_depth_m - eps_max) return DepthClass::kMaxRange;
  return DepthClass::kValid;
}

void Accumulate(IntegrationStats& total, const IntegrationStats& part) {
  total.columns_used += part.columns_used;
  total.pixels_valid += part.pixels_valid;
  total.pixels_invalid += part.pixels_invalid;
  total.pixels_max_range += part.pixels_max_range;
  total.cells_marked += part.cells_marked;
  total.cells_cleared += part.cells_cleared;
}

}  // namespace

struct OccupancyMap::FrameContext {
  const DepthImage& depth;
  const CameraIntrinsics& k;
  const Pose2& pose;
  std::uint32_t stamp = 0;  // Cells stamped this frame are not updated again.
  double res = 0.0;         // [m/cell]
  double eps_min = 0.0;     // Clip tolerances [m].
  double eps_max = 0.0;
  Eigen::Isometry2d base_to_world;
};

struct OccupancyMap::ColumnScan {
  IntegrationStats stats;
  bool clears = false;       // The column clears free space along azimuth_rad.
  double azimuth_rad = 0.0;  // World frame.
  double range_m = 0.0;      // Horizontal free range.
};

std::uint32_t OccupancyMap::NextStamp() {
  if (++frame_counter_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    frame_counter_ = 1;
  }
  return frame_counter_;
}

bool OccupancyMap::MarkHit(const FrameContext& f, double forward_m, double left_m) {
  const Eigen::Vector2d w = f.base_to_world * Eigen::Vector2d(forward_m, left_m);
  const Cell cell = frame_.WorldToCellUnchecked({w.x(), w.y()});
  if (!frame_.Contains(cell)) return false;
  const std::size_t i = frame_.Index(cell);
  if (stamp_[i] == f.stamp) return false;
  stamp_[i] = f.stamp;
  if (pinned_[i] == 0) {
    SetLogOdds(i, log_odds_[i] + static_cast<float>(config_.log_odds_hit));
  }
  return true;
}

OccupancyMap::ColumnScan OccupancyMap::ScanColumn(const FrameContext& f, int u) {
  const CameraIntrinsics& k = f.k;
  const double a = (u - k.cx) / k.fx;  // Right of the optical axis is positive.
  const double hfactor = std::sqrt(1.0 + a * a);
  ColumnScan scan;
  double free_range = 0.0;
  double obstacle_range = std::numeric_limits<double>::infinity();
  bool blocked_near = false;
  bool any = false;
  for (int v = 0; v < f.depth.height; v += config_.row_stride) {
    const float zf = f.depth.depth_m[static_cast<std::size_t>(v) * f.depth.width + u];
    const double z = zf;
    const DepthClass kind = ClassifyDepth(z, k, f.eps_min, f.eps_max);
    if (kind == DepthClass::kInvalid || kind == DepthClass::kTooClose) {
      ++scan.stats.pixels_invalid;
      // Too close: something is there, position unknown.
      if (kind == DepthClass::kTooClose) blocked_near = true;
      continue;
    }
    const double height = k.mount_height_m - (v - k.cy) * z / k.fy;
    const double range = z * hfactor;     // Horizontal distance.
    if (kind == DepthClass::kMaxRange) {  // Nothing within range: free, never marked.
      ++scan.stats.pixels_max_range;
      if (config_.clear_from_max_range && height <= config_.obstacle_max_height_m) {
        free_range = std::max(free_range, range);
        any = true;
      }
      continue;
    }
    ++scan.stats.pixels_valid;
    any = true;
    if (height >= config_.obstacle_min_height_m && height <= config_.obstacle_max_height_m) {
      obstacle_range = std::min(obstacle_range, range);
      // The hit lies on the obstacle's boundary; mark the cell behind it along the ray, so that
      // a face between two cells marks the cell inside the obstacle (otherwise obstacles grow by
      // up to a cell per side and close gaps the robot fits through).
      const double inward = 1.0 + config_.hit_inset_cells * f.res / range;
      if (MarkHit(f, z * inward, -a * z * inward)) ++scan.stats.cells_marked;
    } else if (height <= config_.obstacle_max_height_m) {
      free_range = std::max(free_range, range);  // Floor (or below the band).
    }
  }
  if (!any) return scan;
  ++scan.stats.columns_used;
  if (blocked_near) return scan;  // Never clear through a too-close reading.
  double range = std::min(free_range, obstacle_range - f.res);
  range = std::min(range, k.max_depth_m * hfactor);
  if (range <= 0.0) return scan;
  scan.clears = true;
  scan.azimuth_rad = f.pose.yaw - std::atan(a);
  scan.range_m = range;
  return scan;
}

int OccupancyMap::ClearRay(const FrameContext& f, double azimuth_rad, double range_m) {
  const double step = config_.clear_step_cells * f.res;
  const double dx = std::cos(azimuth_rad);
  const double dy = std::sin(azimuth_rad);
  const int n = static_cast<int>(range_m / step);
  int cleared = 0;
  for (int s = 0; s <= n; ++s) {
    const double t = s * step;
    const Cell cell = frame_.WorldToCellUnchecked({f.pose.x + t * dx, f.pose.y + t * dy});
    if (!frame_.Contains(cell)) break;
    const std::size_t i = frame_.Index(cell);
    if (stamp_[i] == f.stamp) continue;
    stamp_[i] = f.stamp;
    if (pinned_[i] != 0) continue;
    SetLogOdds(i, log_odds_[i] + static_cast<float>(config_.log_odds_miss));
    ++cleared;
  }
  return cleared;
}

Result<IntegrationStats> OccupancyMap::Integrate(const DepthImage& depth, const CameraIntrinsics& k,
                                                 const Pose2& pose) {
  RN_RETURN_IF_ERROR(CheckFrame(depth, k, pose));
  const FrameContext f{
      .depth = depth,
      .k = k,
      .pose = pose,
      .stamp = NextStamp(),
      .res = frame_.resolution_m,
      .eps_min = std::max(kMinClipTolerance_m, kClipRelativeTolerance * k.min_depth_m),
      .eps_max = std::max(kMaxClipTolerance_m, kClipRelativeTolerance * k.max_depth_m),
      .base_to_world = BaseToWorld(pose)};
  IntegrationStats stats;
  // Pass 1: mark in-band hits (hits override misses: they are stamped first).
  std::vector<ColumnScan> clearing;
  clearing.reserve(static_cast<std::size_t>(depth.width / config_.column_stride) + 1);
  for (int u = 0; u < depth.width; u += config_.column_stride) {
    const ColumnScan scan = ScanColumn(f, u);
    Accumulate(stats, scan.stats);
    if (scan.clears) clearing.push_back(scan);
  }
  // Pass 2: clear free space, each cell at most once per frame.
  for (const ColumnScan& scan : clearing) {
    stats.cells_cleared += ClearRay(f, scan.azimuth_rad, scan.range_m);
  }
  return stats;
}

void OccupancyMap::MarkCollision(const Pose2& pose, int width_cells) {
  width_cells = std::clamp(width_cells, 1, 9);
  const double res = frame_.resolution_m;
  const double c = std::cos(pose.yaw);
  const double s = std::sin(pose.yaw);
  const int half = (width_cells - 1) / 2;
  for (double d = config_.collision_near_m; d <= config_.collision_far_m + 1e-9; d += 0.5 * res) {
    for (int l = -half; l <= half; ++l) {
      const double lat = l * res;
      const Point2 p{pose.x + d * c - lat * s, pose.y + d * s + lat * c};
      const Cell cell = frame_.WorldToCellUnchecked(p);
      if (!frame_.Contains(cell)) continue;
      SetLogOdds(frame_.Index(cell), static_cast<float>(config_.log_odds_max));
    }
  }
}

int OccupancyMap::ClearObstacles(Point2 center, double radius_m) {
  const double res = frame_.resolution_m;
  const Cell c0 = frame_.WorldToCellUnchecked(center);
  const int rc = static_cast<int>(std::ceil(radius_m / res));
  int count = 0;
  for (int dr = -rc; dr <= rc; ++dr) {
    for (int dc = -rc; dc <= rc; ++dc) {
      const Cell cell{c0.row + dr, c0.col + dc};
      if (!frame_.Contains(cell)) continue;
      if (Distance(frame_.CellCenter(cell), center) > radius_m) continue;
      const std::size_t i = frame_.Index(cell);
      if (known_[i] == 0 || pinned_[i] != 0) continue;
      if (log_odds_[i] <= 0.0f || log_odds_[i] >= static_cast<float>(config_.log_odds_max))
        continue;
      log_odds_[i] = 0.0f;
      known_[i] = 0;
      ++revision_;
      ++count;
    }
  }
  return count;
}

}  // namespace reasonnavi::executor
