// Online occupancy map: log-odds updates from depth columns (see occupancy_map.hpp).
#include "reasonnavi/executor/occupancy_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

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

Result<IntegrationStats> OccupancyMap::Integrate(const DepthImage& depth, const CameraIntrinsics& k,
                                                 const Pose2& pose) {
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
  IntegrationStats stats;
  if (++frame_counter_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    frame_counter_ = 1;
  }
  const std::uint32_t stamp = frame_counter_;
  const double res = frame_.resolution_m;
  // Tolerance for "equal to the clip bound": depth is often stored as float.
  const double eps_min = std::max(1e-4, 1e-4 * k.min_depth_m);
  const double eps_max = std::max(1e-3, 1e-4 * k.max_depth_m);
  const double cos_yaw = std::cos(pose.yaw);
  const double sin_yaw = std::sin(pose.yaw);
  const double h_min = config_.obstacle_min_height_m;
  const double h_max = config_.obstacle_max_height_m;

  struct Column {
    double azimuth = 0.0;
    double free_range = 0.0;
  };
  std::vector<Column> columns;
  columns.reserve(static_cast<std::size_t>(depth.width / config_.column_stride + 1));

  // Pass 1: mark in-band hits (hits override misses: they are stamped first).
  for (int u = 0; u < depth.width; u += config_.column_stride) {
    const double a = (u - k.cx) / k.fx;  // Right of the optical axis is positive.
    const double hfactor = std::sqrt(1.0 + a * a);
    double free_range = 0.0;
    double obstacle_range = std::numeric_limits<double>::infinity();
    bool blocked_near = false;
    bool any = false;
    for (int v = 0; v < depth.height; v += config_.row_stride) {
      const float zf = depth.depth_m[static_cast<std::size_t>(v) * depth.width + u];
      const double z = zf;
      if (!std::isfinite(z) || z <= 0.0) {
        ++stats.pixels_invalid;
        continue;
      }
      if (z <= k.min_depth_m + eps_min) {  // Too close: something is there, position unknown.
        ++stats.pixels_invalid;
        blocked_near = true;
        continue;
      }
      const double height = k.mount_height_m - (v - k.cy) * z / k.fy;
      const double range = z * hfactor;    // Horizontal distance.
      if (z >= k.max_depth_m - eps_max) {  // Nothing within range: free, never marked.
        ++stats.pixels_max_range;
        if (config_.clear_from_max_range && height <= h_max) {
          free_range = std::max(free_range, range);
          any = true;
        }
        continue;
      }
      ++stats.pixels_valid;
      any = true;
      if (height >= h_min && height <= h_max) {
        obstacle_range = std::min(obstacle_range, range);
        // The hit lies on the obstacle's boundary; mark the cell half a cell behind it along the
        // ray, so that a face between two cells marks the cell inside the obstacle (otherwise
        // obstacles grow by up to a cell per side and close gaps the robot fits through).
        const double inward = 1.0 + 0.5 * res / range;
        const double forward = z * inward;
        const double left = -a * z * inward;
        const Point2 w{pose.x + forward * cos_yaw - left * sin_yaw,
                       pose.y + forward * sin_yaw + left * cos_yaw};
        const Cell cell = frame_.WorldToCellUnchecked(w);
        if (!frame_.Contains(cell)) continue;
        const std::size_t i = frame_.Index(cell);
        if (stamp_[i] == stamp) continue;
        stamp_[i] = stamp;
        if (pinned_[i] == 0) {
          SetLogOdds(i, log_odds_[i] + static_cast<float>(config_.log_odds_hit));
        }
        ++stats.cells_marked;
      } else if (height <= h_max) {
        free_range = std::max(free_range, range);  // Floor (or below the band).
      }
    }
    if (!any) continue;
    ++stats.columns_used;
    if (blocked_near) continue;  // Never clear through a too-close reading.
    double range = std::min(free_range, obstacle_range - res);
    range = std::min(range, k.max_depth_m * hfactor);
    if (range <= 0.0) continue;
    columns.push_back(Column{.azimuth = pose.yaw - std::atan(a), .free_range = range});
  }

  // Pass 2: clear free space, each cell at most once per frame.
  const double step = 0.5 * res;
  for (const Column& col : columns) {
    const double dx = std::cos(col.azimuth);
    const double dy = std::sin(col.azimuth);
    const int n = static_cast<int>(col.free_range / step);
    for (int s = 0; s <= n; ++s) {
      const double t = s * step;
      const Cell cell = frame_.WorldToCellUnchecked({pose.x + t * dx, pose.y + t * dy});
      if (!frame_.Contains(cell)) break;
      const std::size_t i = frame_.Index(cell);
      if (stamp_[i] == stamp) continue;
      stamp_[i] = stamp;
      if (pinned_[i] != 0) continue;
      SetLogOdds(i, log_odds_[i] + static_cast<float>(config_.log_odds_miss));
      ++stats.cells_cleared;
    }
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
