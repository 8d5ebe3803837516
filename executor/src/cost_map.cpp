// Distance field (OpenCV exact L2 distance transform), Nav2-style inflation cost and the
// connectivity-aware safety check (see cost_map.hpp).
#include "reasonnavi/executor/cost_map.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "reasonnavi/core/grid_traversal.hpp"

namespace reasonnavi::executor {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Sample spacing of SegmentValid/SegmentCost [m]. They keep their sampled walk: core's
// supercover traversal (stricter at clipped corners) lowered the evaluation's SPL (see the
// execsim report).
constexpr double kSegmentSampleM = 0.05;

std::vector<float> DistanceTransform(const GridFrame& frame, const std::vector<std::uint8_t>& occ) {
  std::vector<float> out(frame.size(), 0.0f);
  try {
    cv::Mat src(frame.rows, frame.cols, CV_8U);
    for (int r = 0; r < frame.rows; ++r) {
      auto* row = src.ptr<std::uint8_t>(r);
      for (int c = 0; c < frame.cols; ++c) {
        row[c] = occ[static_cast<std::size_t>(r) * frame.cols + c] ? 0 : 255;
      }
    }
    cv::Mat dist;
    cv::distanceTransform(src, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
    const float res = static_cast<float>(frame.resolution_m);
    for (int r = 0; r < frame.rows; ++r) {
      const float* row = dist.ptr<float>(r);
      for (int c = 0; c < frame.cols; ++c) {
        out[static_cast<std::size_t>(r) * frame.cols + c] = row[c] * res;
      }
    }
  } catch (const cv::Exception&) {
    std::fill(out.begin(), out.end(), 0.0f);  // Everything invalid: callers fail safe.
  }
  return out;
}

}  // namespace

Status Validate(const CostConfig& c) {
  auto bad = [](const char* field, double value) {
    return MakeError(ErrorCode::kInvalidArgument, "CostConfig.", field, " = ", value,
                     " is out of range");
  };
  if (!std::isfinite(c.robot_radius_m) || c.robot_radius_m < 0.0 || c.robot_radius_m > 5.0)
    return bad("robot_radius_m", c.robot_radius_m);
  if (!std::isfinite(c.inflation_radius_m) || c.inflation_radius_m < c.robot_radius_m)
    return bad("inflation_radius_m", c.inflation_radius_m);
  if (!std::isfinite(c.cost_scaling_per_m) || c.cost_scaling_per_m < 0.0)
    return bad("cost_scaling_per_m", c.cost_scaling_per_m);
  if (!std::isfinite(c.inflation_weight) || c.inflation_weight < 0.0)
    return bad("inflation_weight", c.inflation_weight);
  if (!std::isfinite(c.unknown_penalty) || c.unknown_penalty < 0.0)
    return bad("unknown_penalty", c.unknown_penalty);
  return OkStatus();
}

Result<CostMap> CostMap::Compute(const OccupancyMap& map, const CostConfig& config) {
  RN_RETURN_IF_ERROR(Validate(config));
  CostMap out;
  out.config_ = config;
  out.frame_ = map.frame();
  std::vector<std::uint8_t> occ(out.frame_.size(), 0);
  out.unknown_.assign(out.frame_.size(), 0);
  for (int r = 0; r < out.frame_.rows; ++r) {
    for (int c = 0; c < out.frame_.cols; ++c) {
      const std::size_t i = out.frame_.Index({r, c});
      const CellState s = map.State({r, c});
      occ[i] = s == CellState::kOccupied ? 1 : 0;
      out.unknown_[i] = s == CellState::kUnknown ? 1 : 0;
    }
  }
  out.distance_m_ = DistanceTransform(out.frame_, occ);
  return out;
}

Result<CostMap> CostMap::Compute(const OccupancyGrid& grid, const CostConfig& config) {
  RN_RETURN_IF_ERROR(Validate(config));
  RN_RETURN_IF_ERROR(Validate(grid));
  CostMap out;
  out.config_ = config;
  out.frame_ = grid.frame;
  std::vector<std::uint8_t> occ(out.frame_.size(), 0);
  out.unknown_.assign(out.frame_.size(), 0);
  for (std::size_t i = 0; i < grid.cells.size(); ++i) {
    occ[i] = grid.cells[i] == CellState::kOccupied ? 1 : 0;
    out.unknown_[i] = grid.cells[i] == CellState::kUnknown ? 1 : 0;
  }
  out.distance_m_ = DistanceTransform(out.frame_, occ);
  return out;
}

double CostMap::Distance(Cell cell) const {
  return frame_.Contains(cell) ? distance_m_[frame_.Index(cell)] : 0.0;
}

double CostMap::DistanceAt(Point2 world) const {
  return Distance(frame_.WorldToCellUnchecked(world));
}

bool CostMap::IsValid(Cell cell, double relax_m) const {
  if (!frame_.Contains(cell)) return false;
  return distance_m_[frame_.Index(cell)] - 0.5 * frame_.resolution_m >=
         config_.robot_radius_m - relax_m - 1e-9;
}

bool CostMap::IsValidAt(Point2 world, double relax_m) const {
  return IsValid(frame_.WorldToCellUnchecked(world), relax_m);
}

bool CostMap::IsUnknown(Cell cell) const {
  return frame_.Contains(cell) && unknown_[frame_.Index(cell)] != 0;
}

double CostMap::StateCost(Point2 world) const {
  return CellCost(frame_.WorldToCellUnchecked(world));
}

double CostMap::CellCost(Cell cell) const {
  if (!IsValid(cell)) return kInf;
  const double d = distance_m_[frame_.Index(cell)];
  double cost = 1.0;
  if (d < config_.inflation_radius_m) {
    cost += config_.inflation_weight *
            std::exp(-config_.cost_scaling_per_m * std::max(0.0, d - config_.robot_radius_m));
  }
  if (unknown_[frame_.Index(cell)] != 0) cost += config_.unknown_penalty;
  return cost;
}

bool CostMap::SegmentValid(Point2 a, Point2 b, double relax_m) const {
  const double len = reasonnavi::Distance(a, b);
  const int n = std::max(1, static_cast<int>(std::ceil(len / kSegmentSampleM)));
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    if (!IsValidAt(a + (b - a) * t, relax_m)) return false;
  }
  return true;
}

double CostMap::SegmentCost(Point2 a, Point2 b) const {
  const double len = reasonnavi::Distance(a, b);
  const int n = std::max(1, static_cast<int>(std::ceil(len / kSegmentSampleM)));
  double total = 0.0;
  double prev = StateCost(a);
  if (!std::isfinite(prev)) return kInf;
  for (int i = 1; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    const double c = StateCost(a + (b - a) * t);
    if (!std::isfinite(c)) return kInf;
    total += 0.5 * (prev + c) * (len / n);
    prev = c;
  }
  return total;
}

BinaryMask CostMap::ReachableMask(Point2 from, double search_radius_m, double relax_m) const {
  BinaryMask mask(frame_.rows, frame_.cols, 0);
  // Seed: the nearest valid cell to `from` (the robot may graze a wall).
  const Cell c0 = frame_.WorldToCellUnchecked(from);
  std::optional<Cell> seed;
  if (IsValid(c0, relax_m)) {
    seed = c0;
  } else {
    const int rc = static_cast<int>(std::ceil(search_radius_m / frame_.resolution_m));
    double best = kInf;
    for (int dr = -rc; dr <= rc; ++dr) {
      for (int dc = -rc; dc <= rc; ++dc) {
        const Cell c{c0.row + dr, c0.col + dc};
        const double d2 = static_cast<double>(dr * dr + dc * dc);
        if (d2 > static_cast<double>(rc * rc) || d2 >= best || !IsValid(c, relax_m)) continue;
        best = d2;
        seed = c;
      }
    }
  }
  if (!seed) return mask;
  std::deque<Cell> queue{*seed};
  mask.at(*seed) = 1;
  constexpr int kDr[4] = {-1, 1, 0, 0};
  constexpr int kDc[4] = {0, 0, -1, 1};
  while (!queue.empty()) {
    const Cell c = queue.front();
    queue.pop_front();
    for (int k = 0; k < 4; ++k) {
      const Cell n{c.row + kDr[k], c.col + kDc[k]};
      if (!frame_.Contains(n) || mask.at(n) != 0 || !IsValid(n, relax_m)) continue;
      mask.at(n) = 1;
      queue.push_back(n);
    }
  }
  return mask;
}

bool CostMap::SeesPoint(Cell from, Point2 point) const {
  // Walk the cells from the cell centre to the point. Entering an obstacle is fine only if the
  // walk stays in it up to the point (the point lies inside that obstacle).
  bool in_obstacle = false;
  return TraverseSegment(frame_, frame_.CellCenter(from), point, [&](const CellSpan& span) {
    const bool occupied =
        frame_.Contains(span.cell) && distance_m_[frame_.Index(span.cell)] <= 0.0f;
    if (in_obstacle && !occupied) return false;  // Came out of a wall short of the point.
    in_obstacle = in_obstacle || occupied;
    return true;
  });
}

std::optional<Point2> CostMap::RelocateIn(const BinaryMask& reachable, Point2 point,
                                          const std::vector<double>& radii_m,
                                          std::optional<Point2> tie_break) const {
  if (reachable.rows != frame_.rows || reachable.cols != frame_.cols) return std::nullopt;
  const Cell c0 = frame_.WorldToCellUnchecked(point);
  if (frame_.Contains(c0) && reachable.at(c0) != 0) return point;
  struct Option {
    double dq;  // Distance on a half-cell grid, so that ties are real ties.
    double tie;
    Cell cell;
  };
  for (double radius : radii_m) {
    const int rc = static_cast<int>(std::ceil(radius / frame_.resolution_m));
    std::vector<Option> options;
    for (int dr = -rc; dr <= rc; ++dr) {
      for (int dc = -rc; dc <= rc; ++dc) {
        const Cell c{c0.row + dr, c0.col + dc};
        if (!frame_.Contains(c) || reachable.at(c) == 0) continue;
        const Point2 p = frame_.CellCenter(c);
        const double d = reasonnavi::Distance(p, point);
        if (d > radius) continue;
        options.push_back({std::round(d / (0.5 * frame_.resolution_m)),
                           tie_break ? reasonnavi::Distance(p, *tie_break) : 0.0, c});
      }
    }
    std::sort(options.begin(), options.end(), [](const Option& a, const Option& b) {
      return a.dq != b.dq               ? a.dq < b.dq
             : a.tie != b.tie           ? a.tie < b.tie
             : a.cell.row != b.cell.row ? a.cell.row < b.cell.row
                                        : a.cell.col < b.cell.col;
    });
    // The nearest option on the point's side of every wall (never one behind a wall).
    for (const Option& o : options) {
      if (SeesPoint(o.cell, point)) return frame_.CellCenter(o.cell);
    }
  }
  return std::nullopt;
}

std::optional<Point2> CostMap::RelocateReachable(Point2 robot, Point2 point,
                                                 const std::vector<double>& radii_m,
                                                 std::optional<Point2> tie_break) const {
  return RelocateIn(ReachableMask(robot), point, radii_m, tie_break);
}

}  // namespace reasonnavi::executor
