// Multi-region Bridson Poisson-disk sampling (Bridson 2007) on the padded walkable mask.
// See node_sampling.hpp for the contract.
//
// Details:
//  - All geometry is in continuous image coordinates measured in cells (u = column, v = row),
//    converted to world metres only at the end through GridFrame (the one converter).
//  - One background grid of cell r/sqrt(2) covers the whole map and is shared by every
//    component, so the minimum spacing holds between components too.
//  - Each component starts from a random cell of its own and grows by Bridson's annulus
//    candidates (area-uniform in r..2r, k attempts). Bridson stops early in narrow necks that
//    random annulus candidates rarely hit, so afterwards every cell of the component is
//    visited in row-major order and any cell centre still farther than r from all samples
//    seeds a new Bridson run. The result is maximal at cell resolution: every walkable cell
//    centre lies within r of a node.
#include "reasonnavi/preprocess/node_sampling.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "loader_common.hpp"

namespace reasonnavi::preprocess {
namespace {

struct Sample {
  double u = 0.0;  // Column coordinate [cells].
  double v = 0.0;  // Row coordinate [cells].
};

// Bridson's background grid: at most one sample per cell of size r/sqrt(2).
class BackgroundGrid {
 public:
  BackgroundGrid(int rows, int cols, double radius_cells)
      : cell_(radius_cells / std::numbers::sqrt2),
        r2_(radius_cells * radius_cells),
        gcols_(static_cast<int>(std::ceil(cols / cell_)) + 1),
        grows_(static_cast<int>(std::ceil(rows / cell_)) + 1),
        slots_(static_cast<std::size_t>(gcols_) * static_cast<std::size_t>(grows_), -1) {}

  bool FarFromAll(const std::vector<Sample>& samples, double u, double v) const {
    const int gc = static_cast<int>(u / cell_);
    const int gr = static_cast<int>(v / cell_);
    for (int r = std::max(0, gr - 2); r <= std::min(grows_ - 1, gr + 2); ++r) {
      for (int c = std::max(0, gc - 2); c <= std::min(gcols_ - 1, gc + 2); ++c) {
        const int s = slots_[Slot(r, c)];
        if (s < 0) continue;
        const double du = samples[static_cast<std::size_t>(s)].u - u;
        const double dv = samples[static_cast<std::size_t>(s)].v - v;
        if (du * du + dv * dv < r2_) return false;
      }
    }
    return true;
  }
  void Insert(int index, double u, double v) {
    slots_[Slot(static_cast<int>(v / cell_), static_cast<int>(u / cell_))] = index;
  }

 private:
  std::size_t Slot(int r, int c) const {
    return static_cast<std::size_t>(r) * static_cast<std::size_t>(gcols_) +
           static_cast<std::size_t>(c);
  }
  double cell_;
  double r2_;
  int gcols_;
  int grows_;
  std::vector<int> slots_;
};

class Sampler {
 public:
  Sampler(const cv::Mat& components, double radius_cells, int attempts, std::uint64_t seed)
      : components_(components),
        radius_(radius_cells),
        attempts_(attempts),
        grid_(components.rows, components.cols, radius_cells),
        rng_(seed),
        covered_(
            static_cast<std::size_t>(components.rows) * static_cast<std::size_t>(components.cols),
            0) {}

  // True if the centre of cell (row, col) lies within the radius of a sample: GrowFrom there
  // would add nothing (the same test as BackgroundGrid::FarFromAll, made once per sample
  // instead of once per visited cell).
  bool Covered(int row, int col) const {
    return covered_[static_cast<std::size_t>(row) * static_cast<std::size_t>(components_.cols) +
                    static_cast<std::size_t>(col)] != 0;
  }

  // Adds (u, v) as a sample if it is far enough, then grows Bridson's active list from it.
  void GrowFrom(double u, double v, int component) {
    if (!grid_.FarFromAll(samples_, u, v)) return;
    Add(u, v);
    std::vector<int> active{static_cast<int>(samples_.size()) - 1};
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const double r2 = radius_ * radius_;
    while (!active.empty()) {
      const std::size_t pick =
          static_cast<std::size_t>(unit(rng_) * static_cast<double>(active.size())) % active.size();
      const Sample base = samples_[static_cast<std::size_t>(active[pick])];
      bool found = false;
      for (int k = 0; k < attempts_; ++k) {
        // Area-uniform in the annulus r..2r.
        const double rho = std::sqrt(r2 + unit(rng_) * 3.0 * r2);
        const double theta = unit(rng_) * 2.0 * std::numbers::pi;
        const double u2 = base.u + rho * std::cos(theta);
        const double v2 = base.v + rho * std::sin(theta);
        if (!Accepts(u2, v2, component)) continue;
        Add(u2, v2);
        active.push_back(static_cast<int>(samples_.size()) - 1);
        found = true;
        break;
      }
      if (!found) {
        active[pick] = active.back();
        active.pop_back();
      }
    }
  }

  bool Accepts(double u, double v, int component) const {
    if (u < 0.0 || v < 0.0 || u >= components_.cols || v >= components_.rows) return false;
    const int row = static_cast<int>(v);
    const int col = static_cast<int>(u);
    if (components_.at<std::int32_t>(row, col) != component) return false;
    return grid_.FarFromAll(samples_, u, v);
  }

  std::mt19937_64& rng() { return rng_; }
  const std::vector<Sample>& samples() const { return samples_; }

 private:
  void Add(double u, double v) {
    samples_.push_back({.u = u, .v = v});
    grid_.Insert(static_cast<int>(samples_.size()) - 1, u, v);
    // Cells whose centre (c + 0.5, r + 0.5) is closer than the radius, with the same arithmetic
    // as FarFromAll.
    const double r2 = radius_ * radius_;
    const int r0 = std::max(0, static_cast<int>(std::floor(v - radius_)) - 1);
    const int r1 = std::min(components_.rows - 1, static_cast<int>(std::ceil(v + radius_)) + 1);
    const int c0 = std::max(0, static_cast<int>(std::floor(u - radius_)) - 1);
    const int c1 = std::min(components_.cols - 1, static_cast<int>(std::ceil(u + radius_)) + 1);
    for (int r = r0; r <= r1; ++r) {
      const double dv = v - (r + 0.5);
      std::uint8_t* row =
          &covered_[static_cast<std::size_t>(r) * static_cast<std::size_t>(components_.cols)];
      for (int c = c0; c <= c1; ++c) {
        const double du = u - (c + 0.5);
        if (du * du + dv * dv < r2) row[c] = 1;
      }
    }
  }

  const cv::Mat& components_;
  double radius_;
  int attempts_;
  BackgroundGrid grid_;
  std::mt19937_64 rng_;
  std::vector<Sample> samples_;
  std::vector<std::uint8_t> covered_;  // Grid-sized, 1 = within the radius of a sample.
};

// Room of a cell: its label, else the nearest labelled cell within `max_cells` (Chebyshev
// rings, Euclidean nearest inside the ring set searched), else unset.
RoomId RoomAt(const LabelImage& rooms, int row, int col, int max_cells) {
  if (rooms.data.empty()) return RoomId{};
  if (const int label = rooms.at(row, col); label > 0) return RoomId{label - 1};
  int best = 0;
  long best_d2 = static_cast<long>(max_cells) * max_cells + 1;
  for (int dr = -max_cells; dr <= max_cells; ++dr) {
    for (int dc = -max_cells; dc <= max_cells; ++dc) {
      const int r = row + dr;
      const int c = col + dc;
      if (r < 0 || c < 0 || r >= rooms.rows || c >= rooms.cols) continue;
      const int label = rooms.at(r, c);
      const long d2 = static_cast<long>(dr) * dr + static_cast<long>(dc) * dc;
      if (label > 0 && (d2 < best_d2 || (d2 == best_d2 && label < best))) {
        best = label;
        best_d2 = d2;
      }
    }
  }
  return best > 0 ? RoomId{best - 1} : RoomId{};
}

// Rooms, then reading order (bands of one radius, left to right) for stable numbering. The
// positions are `positions[i]` when given (AssignNodeRooms keeps them exactly), else the
// samples' cells through GridFrame.
std::vector<NavNode> NumberNodes(const std::vector<Sample>& samples,
                                 const std::vector<Point2>& positions, const OccupancyGrid& grid,
                                 const LabelImage& rooms, const NodeSamplingConfig& config) {
  const double res = grid.frame.resolution_m;
  const int max_cells =
      static_cast<int>(std::ceil((config.wall_padding_m + config.radius_m) / res));
  struct Keyed {
    std::int64_t room;  // Unset rooms sort last.
    long band;
    double u;
    double v;
    RoomId id;
    std::size_t index;  // Into samples.
  };
  std::vector<Keyed> keyed;
  keyed.reserve(samples.size());
  const double band_cells = config.radius_m / res;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    const RoomId room = RoomAt(rooms, static_cast<int>(s.v), static_cast<int>(s.u), max_cells);
    keyed.push_back({.room = room.valid() ? room.value : INT64_MAX,
                     .band = static_cast<long>(std::floor(s.v / band_cells)),
                     .u = s.u,
                     .v = s.v,
                     .id = room,
                     .index = i});
  }
  std::sort(keyed.begin(), keyed.end(), [](const Keyed& a, const Keyed& b) {
    if (a.room != b.room) return a.room < b.room;
    if (a.band != b.band) return a.band < b.band;
    if (a.u != b.u) return a.u < b.u;
    return a.v < b.v;
  });
  std::vector<NavNode> nodes;
  nodes.reserve(keyed.size());
  int number = 0;
  for (std::size_t i = 0; i < keyed.size(); ++i) {
    if (i == 0 || keyed[i].room != keyed[i - 1].room) number = 0;
    const Point2 position = positions.empty()
                                ? grid.frame.ImageToWorld({.x = keyed[i].u, .y = keyed[i].v})
                                : positions[keyed[i].index];
    nodes.push_back({.id = NodeId{static_cast<std::int64_t>(i)},
                     .number = ++number,
                     .position = position,
                     .room = keyed[i].id});
  }
  return nodes;
}

}  // namespace

namespace {

Status CheckWallPadding(double wall_padding_m) {
  return internal::CheckRange("node sampling: wall_padding_m", wall_padding_m, 0.0, 10.0, "m");
}

}  // namespace

Status Validate(const NodeSamplingConfig& config) {
  RN_RETURN_IF_ERROR(
      internal::CheckRange("node sampling: radius_m", config.radius_m, 0.01, 100.0, "m"));
  if (config.attempts < 1 || config.attempts > 1000) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "node sampling: attempts must be in 1..1000, got ", config.attempts);
  }
  return CheckWallPadding(config.wall_padding_m);
}

Result<BinaryMask> ErodedWalkableMask(const OccupancyGrid& grid, double wall_padding_m) {
  RN_RETURN_IF_ERROR(Validate(grid));
  RN_RETURN_IF_ERROR(CheckWallPadding(wall_padding_m));
  const int rows = grid.frame.rows;
  const int cols = grid.frame.cols;
  BinaryMask out(rows, cols, 0);
  // Only the bounding box of the free cells is transformed, with a one-cell ring of obstacle
  // around it (cells outside the box are not free, or outside the map, which counts as
  // obstacle). Exact: any obstacle beyond the ring is farther from a free cell than some ring
  // cell on the way to it.
  int r0 = rows, r1 = -1, c0 = cols, c1 = -1;
  for (int r = 0; r < rows; ++r) {
    const CellState* row =
        &grid.cells[static_cast<std::size_t>(r) * static_cast<std::size_t>(cols)];
    int first = -1, last = -1;
    for (int c = 0; c < cols; ++c) {
      if (row[c] != CellState::kFree) continue;
      if (first < 0) first = c;
      last = c;
    }
    if (first < 0) continue;
    r0 = std::min(r0, r);
    r1 = r;
    c0 = std::min(c0, first);
    c1 = std::max(c1, last);
  }
  if (r1 < 0) return out;  // Nothing free.
  try {
    const int h = r1 - r0 + 1;
    const int w = c1 - c0 + 1;
    cv::Mat free_mask(h + 2, w + 2, CV_8U, cv::Scalar(0));
    for (int r = 0; r < h; ++r) {
      auto* dst = free_mask.ptr<std::uint8_t>(r + 1) + 1;
      const CellState* src =
          &grid.cells[static_cast<std::size_t>(r + r0) * static_cast<std::size_t>(cols) +
                      static_cast<std::size_t>(c0)];
      for (int c = 0; c < w; ++c) dst[c] = src[c] == CellState::kFree ? 255 : 0;
    }
    cv::Mat dist;
    cv::distanceTransform(free_mask, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
    // Centre-to-centre distance to the nearest non-free cell, in cells; the robot disk of
    // radius `padding` stays clear of that cell's square when dist >= padding/res + 1/2.
    const double need = wall_padding_m / grid.frame.resolution_m + 0.5;
    for (int r = 0; r < h; ++r) {
      const auto* d = dist.ptr<float>(r + 1) + 1;
      std::uint8_t* o =
          &out.data[static_cast<std::size_t>(r + r0) * static_cast<std::size_t>(cols) +
                    static_cast<std::size_t>(c0)];
      for (int c = 0; c < w; ++c) o[c] = static_cast<double>(d[c]) >= need - 1e-6 ? 1 : 0;
    }
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInternal, "node sampling: OpenCV: ", e.what());
  }
  return out;
}

namespace {

// The config, the grid, and a room label image that is empty or grid-sized.
Status ValidateInputs(const OccupancyGrid& grid, const LabelImage& rooms,
                      const NodeSamplingConfig& config) {
  RN_RETURN_IF_ERROR(Validate(config));
  RN_RETURN_IF_ERROR(Validate(grid));
  // Bridson's background grid has (extent / radius)^2 slots: a spacing under one cell would
  // allocate far more slots than cells (and place a node on every cell).
  if (config.radius_m < grid.frame.resolution_m) {
    return MakeError(ErrorCode::kInvalidArgument, "node sampling: radius_m (",
                     internal::Short(config.radius_m), " m) is below one grid cell (",
                     internal::Short(grid.frame.resolution_m),
                     " m): choose a node spacing of at least one cell");
  }
  if (!rooms.data.empty() && (rooms.rows != grid.frame.rows || rooms.cols != grid.frame.cols)) {
    return MakeError(ErrorCode::kInvalidArgument, "node sampling: room label image is ", rooms.rows,
                     "x", rooms.cols, " but the grid is ", grid.frame.rows, "x", grid.frame.cols);
  }
  return OkStatus();
}

// The cells of each component of a CV_32S label image, row-major (counting sort by label):
// component k has cells[offsets[k] .. offsets[k + 1]), each as r * cols + c.
struct ComponentCells {
  std::vector<std::size_t> offsets;
  std::vector<int> cells;
};

ComponentCells CellsByComponent(const cv::Mat& components, int count) {
  const int rows = components.rows;
  const int cols = components.cols;
  ComponentCells out;
  out.offsets.assign(static_cast<std::size_t>(count) + 1, 0);
  for (int r = 0; r < rows; ++r) {
    const auto* lab = components.ptr<std::int32_t>(r);
    for (int c = 0; c < cols; ++c) ++out.offsets[static_cast<std::size_t>(lab[c]) + 1];
  }
  for (std::size_t i = 1; i < out.offsets.size(); ++i) out.offsets[i] += out.offsets[i - 1];
  out.cells.resize(out.offsets.back());
  std::vector<std::size_t> fill(out.offsets.begin(), out.offsets.end() - 1);
  for (int r = 0; r < rows; ++r) {
    const auto* lab = components.ptr<std::int32_t>(r);
    for (int c = 0; c < cols; ++c) {
      out.cells[fill[static_cast<std::size_t>(lab[c])]++] = r * cols + c;
    }
  }
  return out;
}

// Poisson-disk samples of every component 1..count-1 of `components`: Bridson from a random
// cell, then from every cell it did not cover. Throws cv::Exception.
std::vector<Sample> SampleComponents(const cv::Mat& components, int count,
                                     const NodeSamplingConfig& config, double res) {
  const int cols = components.cols;
  const ComponentCells by_component = CellsByComponent(components, count);
  const std::vector<int>& cells = by_component.cells;
  Sampler sampler(components, config.radius_m / res, config.attempts, config.random_seed);
  for (int comp = 1; comp < count; ++comp) {
    const std::size_t begin = by_component.offsets[static_cast<std::size_t>(comp)];
    const std::size_t end = by_component.offsets[static_cast<std::size_t>(comp) + 1];
    std::uniform_int_distribution<std::size_t> pick(begin, end - 1);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const int start = cells[pick(sampler.rng())];
    const int row = start / cols;  // Integer division on purpose: the cell's row.
    sampler.GrowFrom(start % cols + unit(sampler.rng()), row + unit(sampler.rng()), comp);
    // Fill what Bridson's annulus did not reach (narrow necks, pockets).
    for (std::size_t i = begin; i < end; ++i) {
      const int row = cells[i] / cols;
      const int col = cells[i] % cols;
      if (sampler.Covered(row, col)) continue;  // GrowFrom would return at once.
      sampler.GrowFrom(col + 0.5, row + 0.5, comp);
    }
  }
  return sampler.samples();
}

}  // namespace

Result<std::vector<NavNode>> SampleNodes(const OccupancyGrid& grid, const LabelImage& rooms,
                                         const NodeSamplingConfig& config) {
  RN_RETURN_IF_ERROR(ValidateInputs(grid, rooms, config));
  RN_ASSIGN_OR_RETURN(BinaryMask walkable, ErodedWalkableMask(grid, config.wall_padding_m));
  const int rows = grid.frame.rows;
  const int cols = grid.frame.cols;
  const double res = grid.frame.resolution_m;

  std::vector<Sample> samples;
  try {
    cv::Mat mask(rows, cols, CV_8U, walkable.data.data());
    cv::Mat components;
    const int count = cv::connectedComponents(mask, components, 8, CV_32S);
    if (count <= 1) {
      return MakeError(ErrorCode::kFailedPrecondition,
                       "node sampling: no walkable cell left after a wall padding of ",
                       config.wall_padding_m, " m (map ", rows, "x", cols, " at ", res, " m/cell)");
    }
    samples = SampleComponents(components, count, config, res);
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInternal, "node sampling: OpenCV: ", e.what());
  }

  return NumberNodes(samples, {}, grid, rooms, config);
}

Result<std::vector<NavNode>> AssignNodeRooms(const std::vector<NavNode>& nodes,
                                             const OccupancyGrid& grid, const LabelImage& rooms,
                                             const NodeSamplingConfig& config) {
  RN_RETURN_IF_ERROR(ValidateInputs(grid, rooms, config));
  std::vector<Sample> samples;
  std::vector<Point2> positions;
  samples.reserve(nodes.size());
  positions.reserve(nodes.size());
  for (const NavNode& node : nodes) {
    const Point2 image = grid.frame.WorldToImage(node.position);
    if (!(image.x >= 0.0 && image.y >= 0.0 && image.x < grid.frame.cols &&
          image.y < grid.frame.rows)) {
      return MakeError(ErrorCode::kInvalidArgument, "node sampling: node ", node.id.value, " at (",
                       node.position.x, ", ", node.position.y, ") is outside the grid");
    }
    samples.push_back({.u = image.x, .v = image.y});
    positions.push_back(node.position);
  }
  return NumberNodes(samples, positions, grid, rooms, config);
}

}  // namespace reasonnavi::preprocess
