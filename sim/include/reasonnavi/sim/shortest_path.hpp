// reasonnavi/sim/shortest_path.hpp
//
// Exact shortest paths on an 8-connected grid with the Moving AI movement model (Sturtevant,
// "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 2012): cardinal steps cost 1,
// diagonal steps sqrt(2), and a diagonal step is legal only if both cells it passes between
// are passable (no corner cutting). Flat arrays, a binary heap and per-search generation stamps
// (no per-query clearing), A* with the consistent octile heuristic for single queries and a
// multi-source Dijkstra for distance fields (geodesic distance to a goal region).
//
// Example:
//   GridGraph graph(cols, rows, passable);             // 1 = passable, row-major
//   ShortestPathSolver solver(graph);
//   std::optional<double> d = solver.Distance(start, goal);   // in cells (x resolution = m)
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/result.hpp"

namespace reasonnavi::sim {

// A passability raster: cells are indexed row * cols + col.
class GridGraph {
 public:
  GridGraph() = default;
  // `passable` has rows * cols entries, non-zero = passable. Precondition: sizes agree.
  GridGraph(int rows, int cols, std::vector<std::uint8_t> passable);
  int rows() const { return rows_; }
  int cols() const { return cols_; }
  bool passable(int index) const { return passable_[static_cast<std::size_t>(index)] != 0; }
  bool passable(Cell c) const {
    return c.row >= 0 && c.col >= 0 && c.row < rows_ && c.col < cols_ &&
           passable_[static_cast<std::size_t>(c.row) * static_cast<std::size_t>(cols_) +
                     static_cast<std::size_t>(c.col)] != 0;
  }
  int Index(Cell c) const { return c.row * cols_ + c.col; }
  Cell CellOf(int index) const { return {.row = index / cols_, .col = index % cols_}; }
  const std::vector<std::uint8_t>& cells() const { return passable_; }

 private:
  int rows_ = 0;
  int cols_ = 0;
  std::vector<std::uint8_t> passable_;
};

// Distances in cell units for every cell; +infinity where unreachable.
struct DistanceField {
  int rows = 0;
  int cols = 0;
  std::vector<double> distance;  // rows * cols.

  double at(Cell c) const {
    return distance[static_cast<std::size_t>(c.row) * static_cast<std::size_t>(cols) +
                    static_cast<std::size_t>(c.col)];
  }
};

// Reusable search state for one graph. Not thread-safe: one solver per thread; the graph must
// outlive the solver. Searches cost O(N log N) for N expanded cells; no allocation after the
// first query.
class ShortestPathSolver {
 public:
  explicit ShortestPathSolver(const GridGraph& graph);

  // Octile A*. nullopt if either cell is blocked/outside or the goal is unreachable.
  // Distance 0 for start == goal. Result in cell units.
  std::optional<double> Distance(Cell start, Cell goal);
  // The same search returning the cell sequence start..goal (empty if unreachable).
  std::vector<Cell> Path(Cell start, Cell goal);
  // Cells expanded by the last query (for benchmarks).
  std::int64_t last_expansions() const { return expansions_; }

  // Multi-source Dijkstra from every passable cell in `sources` (distance 0 there).
  // `max_distance` stops the sweep early (cells beyond stay +infinity).
  DistanceField Field(const std::vector<Cell>& sources, double max_distance = 1e300);

 private:
  struct HeapEntry {
    double key;
    double g;
    int index;
  };
  void Push(double key, double g, int index);
  HeapEntry Pop();
  std::optional<double> Search(Cell start, Cell goal, bool keep_parents);

  const GridGraph* graph_;
  std::vector<std::uint8_t> padded_;  // (rows + 2) x (cols + 2), blocked border.
  std::vector<double> g_;
  std::vector<std::uint32_t> stamp_;
  std::vector<std::uint32_t> closed_stamp_;
  std::vector<int> parent_;
  std::vector<HeapEntry> heap_;
  // A*'s open list: one packed integer key per entry (quantised f in the high bits, larger g
  // first in the low bits), so the heap's comparisons are single integer compares.
  struct AStarEntry {
    std::uint64_t key;
    int index;
  };
  std::vector<AStarEntry> open_;
  double f_scale_ = 1.0;  // f -> high key bits.
  double g_scale_ = 1.0;  // g -> low (tie-break) key bits.
  std::uint32_t generation_ = 0;
  std::int64_t expansions_ = 0;
};

// Follows a distance field downhill from `start` to a cell with distance 0 (steepest descent
// over the legal 8-neighbour moves). Empty if `start` is unreachable.
std::vector<Cell> DescendField(const GridGraph& graph, const DistanceField& field, Cell start);

// --- Moving AI benchmark files (movingai.com/benchmarks/formats.html) ---

struct MovingAiMap {
  int width = 0;
  int height = 0;
  GridGraph graph;  // '.', 'G' and 'S' passable; '@', 'O', 'T', 'W' blocked. Row = y.
};

struct MovingAiProblem {
  int bucket = 0;
  int start_x = 0, start_y = 0, goal_x = 0, goal_y = 0;
  double optimal_length = 0.0;
};

// Errors: kNotFound; kInvalidArgument naming the file and line (bad header, short row).
Result<MovingAiMap> LoadMovingAiMap(const std::filesystem::path& path);
// Version 1 (9 tab-separated fields) and version 0 (7 fields) files.
// Errors: kNotFound; kInvalidArgument naming the file and line.
Result<std::vector<MovingAiProblem>> LoadMovingAiScenario(const std::filesystem::path& path);

}  // namespace reasonnavi::sim
