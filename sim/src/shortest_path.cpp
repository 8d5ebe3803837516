#include "reasonnavi/sim/shortest_path.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

namespace reasonnavi::sim {
namespace {

constexpr double kSqrt2 = 1.4142135623730951;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint64_t kTieMax = (std::uint64_t{1} << 21) - 1;  // Low key bits (A* tie-break).

// The 8 moves: dr, dc, cost. Diagonals need both adjacent cardinals free.
constexpr int kDr[8] = {-1, 1, 0, 0, -1, -1, 1, 1};
constexpr int kDc[8] = {0, 0, -1, 1, -1, 1, -1, 1};

inline double Octile(int r0, int c0, int r1, int c1) {
  const int dr = std::abs(r0 - r1);
  const int dc = std::abs(c0 - c1);
  const int lo = std::min(dr, dc);
  const int hi = std::max(dr, dc);
  return (hi - lo) + kSqrt2 * lo;
}

}  // namespace

GridGraph::GridGraph(int rows, int cols, std::vector<std::uint8_t> passable)
    : rows_(rows), cols_(cols), passable_(std::move(passable)) {}

ShortestPathSolver::ShortestPathSolver(const GridGraph& graph) : graph_(&graph) {
  const int W = graph.cols() + 2;
  padded_.assign(static_cast<std::size_t>(W) * static_cast<std::size_t>(graph.rows() + 2), 0);
  for (int r = 0; r < graph.rows(); ++r) {
    for (int c = 0; c < graph.cols(); ++c) {
      padded_[static_cast<std::size_t>((r + 1) * W + c + 1)] =
          graph.passable(r * graph.cols() + c) ? 1 : 0;
    }
  }
  const std::size_t n = padded_.size();
  g_.assign(n, kInf);
  stamp_.assign(n, 0);
  closed_stamp_.assign(n, 0);
  parent_.assign(n, -1);
  heap_.reserve(1024);
  open_.reserve(1024);
  // No f or g in a search exceeds this bound (every cell once, each step at most sqrt 2, plus
  // the heuristic); f gets 43 bits and the g tie-break 21, both as powers of two of resolution.
  const double bound = kSqrt2 * static_cast<double>(n) + 2.0 * W + 2.0 * (graph.rows() + 2) + 2.0;
  f_scale_ = std::ldexp(1.0, 43 - std::ilogb(bound) - 1);
  g_scale_ = std::ldexp(1.0, 21 - std::ilogb(bound) - 1);
}

namespace {
// Smaller key first; among (near-)equal keys the larger g (deeper node) first, which keeps A*
// from expanding whole plateaus of equal f in open areas. Exactness is unaffected.
inline bool Before(double ka, double ga, double kb, double gb) {
  if (ka < kb - 1e-9) return true;
  if (kb < ka - 1e-9) return false;
  return ga > gb;
}
}  // namespace

void ShortestPathSolver::Push(double key, double g, int index) {
  heap_.push_back({key, g, index});
  std::size_t i = heap_.size() - 1;
  const HeapEntry e = heap_[i];
  while (i > 0) {
    const std::size_t p = (i - 1) / 2;
    if (!Before(e.key, e.g, heap_[p].key, heap_[p].g)) break;
    heap_[i] = heap_[p];
    i = p;
  }
  heap_[i] = e;
}

ShortestPathSolver::HeapEntry ShortestPathSolver::Pop() {
  const HeapEntry top = heap_.front();
  const HeapEntry last = heap_.back();
  heap_.pop_back();
  const std::size_t n = heap_.size();
  if (n > 0) {
    std::size_t i = 0;
    while (true) {
      std::size_t c = 2 * i + 1;
      if (c >= n) break;
      if (c + 1 < n && Before(heap_[c + 1].key, heap_[c + 1].g, heap_[c].key, heap_[c].g)) ++c;
      if (!Before(heap_[c].key, heap_[c].g, last.key, last.g)) break;
      heap_[i] = heap_[c];
      i = c;
    }
    heap_[i] = last;
  }
  return top;
}

std::optional<double> ShortestPathSolver::Search(Cell start, Cell goal, bool keep_parents) {
  expansions_ = 0;
  if (!graph_->passable(start) || !graph_->passable(goal)) return std::nullopt;
  if (start == goal) return 0.0;
  if (++generation_ == 0) {  // Wrapped: clear the stamps once every 2^32 searches.
    std::fill(stamp_.begin(), stamp_.end(), 0);
    std::fill(closed_stamp_.begin(), closed_stamp_.end(), 0);
    generation_ = 1;
  }
  // Padded indices (one blocked border cell all round): no bounds checks in the inner loop.
  const int W = graph_->cols() + 2;
  const std::uint8_t* pass = padded_.data();
  auto pad = [W](Cell c) { return (c.row + 1) * W + c.col + 1; };
  const int s = pad(start);
  const int t = pad(goal);
  const int gr = goal.row + 1, gc = goal.col + 1;
  const int off[8] = {-W, W, -1, 1, -W - 1, -W + 1, W - 1, W + 1};
  // Packed key: quantised f (resolution <= 2^-20 cells for grids up to 1024 x 1024) in the
  // high 43 bits; among equal quantised f the larger g (deeper node) first, which keeps A* from
  // expanding whole plateaus of equal f in open areas. Min-heap on the key via std::*_heap.
  const double fs = f_scale_, gs = g_scale_;
  auto pack = [fs, gs](double f, double g) {
    const auto fq = static_cast<std::uint64_t>(f * fs);
    const auto gq = std::min(kTieMax, static_cast<std::uint64_t>(g * gs));
    return (fq << 21) | (kTieMax - gq);
  };
  auto later = [](const AStarEntry& a, const AStarEntry& b) { return a.key > b.key; };
  open_.clear();
  g_[static_cast<std::size_t>(s)] = 0.0;
  stamp_[static_cast<std::size_t>(s)] = generation_;
  parent_[static_cast<std::size_t>(s)] = -1;
  open_.push_back({pack(Octile(start.row + 1, start.col + 1, gr, gc), 0.0), s});
  while (!open_.empty()) {
    std::pop_heap(open_.begin(), open_.end(), later);
    const AStarEntry e = open_.back();
    open_.pop_back();
    const auto ue = static_cast<std::size_t>(e.index);
    if (closed_stamp_[ue] == generation_) continue;
    closed_stamp_[ue] = generation_;
    ++expansions_;
    if (e.index == t) return g_[ue];
    const int u = e.index;
    const int r = u / W;
    const int c = u - r * W;
    const double gu = g_[ue];
    for (int k = 0; k < 8; ++k) {
      const int v = u + off[k];
      if (pass[v] == 0) continue;
      double cost = 1.0;
      if (k >= 4) {
        if (pass[u + off[k] - (off[k] > 0 ? W : -W)] == 0 || pass[u + (off[k] > 0 ? W : -W)] == 0)
          continue;
        cost = kSqrt2;
      }
      const auto uv = static_cast<std::size_t>(v);
      if (closed_stamp_[uv] == generation_) continue;
      const double ng = gu + cost;
      if (stamp_[uv] != generation_ || ng < g_[uv]) {
        stamp_[uv] = generation_;
        g_[uv] = ng;
        if (keep_parents) parent_[uv] = u;
        const int vr = r + kDr[k], vc = c + kDc[k];
        open_.push_back({pack(ng + Octile(vr, vc, gr, gc), ng), v});
        std::push_heap(open_.begin(), open_.end(), later);
      }
    }
  }
  return std::nullopt;
}

std::optional<double> ShortestPathSolver::Distance(Cell start, Cell goal) {
  return Search(start, goal, false);
}

std::vector<Cell> ShortestPathSolver::Path(Cell start, Cell goal) {
  const auto d = Search(start, goal, true);
  if (!d) return {};
  if (start == goal) return {start};
  std::vector<Cell> path;
  const int W = graph_->cols() + 2;
  for (int v = (goal.row + 1) * W + goal.col + 1; v != -1;
       v = parent_[static_cast<std::size_t>(v)]) {
    path.push_back({.row = v / W - 1, .col = v % W - 1});
  }
  std::reverse(path.begin(), path.end());
  return path;
}

DistanceField ShortestPathSolver::Field(const std::vector<Cell>& sources, double max_distance) {
  DistanceField field;
  field.rows = graph_->rows();
  field.cols = graph_->cols();
  field.distance.assign(graph_->cells().size(), kInf);
  const int cols = graph_->cols();
  const int rows = graph_->rows();
  const std::uint8_t* pass = graph_->cells().data();
  double* dist = field.distance.data();
  heap_.clear();
  for (const Cell& s : sources) {
    if (!graph_->passable(s)) continue;
    const int i = graph_->Index(s);
    if (dist[i] == 0.0) continue;
    dist[i] = 0.0;
    Push(0.0, 0.0, i);
  }
  expansions_ = 0;
  // `closed` is implicit: an entry is stale if its key exceeds the current distance.
  while (!heap_.empty()) {
    const HeapEntry e = Pop();
    if (e.key > dist[e.index]) continue;
    if (e.key > max_distance) break;
    ++expansions_;
    const int r = e.index / cols;
    const int c = e.index % cols;
    for (int k = 0; k < 8; ++k) {
      const int nr = r + kDr[k];
      const int nc = c + kDc[k];
      if (nr < 0 || nc < 0 || nr >= rows || nc >= cols) continue;
      const int v = nr * cols + nc;
      if (pass[v] == 0) continue;
      double cost = 1.0;
      if (k >= 4) {
        if (pass[r * cols + nc] == 0 || pass[nr * cols + c] == 0) continue;
        cost = kSqrt2;
      }
      const double nd = e.key + cost;
      if (nd < dist[v]) {
        dist[v] = nd;
        Push(nd, nd, v);
      }
    }
  }
  if (max_distance < 1e300) {
    for (double& d : field.distance) {
      if (d > max_distance) d = kInf;
    }
  }
  return field;
}

std::vector<Cell> DescendField(const GridGraph& graph, const DistanceField& field, Cell start) {
  std::vector<Cell> path;
  if (!graph.passable(start) || !std::isfinite(field.at(start))) return path;
  Cell cur = start;
  path.push_back(cur);
  const std::size_t limit = graph.cells().size();
  while (field.at(cur) > 0.0 && path.size() <= limit) {
    Cell best = cur;
    double best_d = field.at(cur);
    for (int k = 0; k < 8; ++k) {
      const Cell n{.row = cur.row + kDr[k], .col = cur.col + kDc[k]};
      if (!graph.passable(n)) continue;
      if (k >= 4 &&
          (!graph.passable(Cell{cur.row, n.col}) || !graph.passable(Cell{n.row, cur.col}))) {
        continue;
      }
      const double d = field.at(n);
      if (d < best_d) {
        best_d = d;
        best = n;
      }
    }
    if (best == cur) break;
    cur = best;
    path.push_back(cur);
  }
  return path;
}

namespace {

Error FileError(ErrorCode code, const std::filesystem::path& path, int line,
                const std::string& what) {
  std::string msg = path.string();
  if (line > 0) {
    msg += ':';
    msg += std::to_string(line);
  }
  msg += ": ";
  msg += what;
  return Error{.code = code, .message = std::move(msg)};
}

bool ReadLine(std::istream& in, std::string& line) {
  if (!std::getline(in, line)) return false;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return true;
}

}  // namespace

Result<MovingAiMap> LoadMovingAiMap(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return FileError(ErrorCode::kNotFound, path, 0, "cannot open Moving AI map");
  std::string line;
  int width = -1, height = -1;
  int line_no = 0;
  bool saw_map = false;
  while (ReadLine(in, line)) {
    ++line_no;
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key == "type") continue;
    if (key == "height") {
      if (!(ss >> height) || height <= 0)
        return FileError(ErrorCode::kInvalidArgument, path, line_no, "bad height");
    } else if (key == "width") {
      if (!(ss >> width) || width <= 0)
        return FileError(ErrorCode::kInvalidArgument, path, line_no, "bad width");
    } else if (key == "map") {
      saw_map = true;
      break;
    } else {
      return FileError(ErrorCode::kInvalidArgument, path, line_no,
                       "unexpected header line '" + line + "'");
    }
  }
  if (!saw_map || width <= 0 || height <= 0) {
    return FileError(ErrorCode::kInvalidArgument, path, line_no, "missing height/width/map header");
  }
  std::vector<std::uint8_t> cells(
      static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0);
  for (int y = 0; y < height; ++y) {
    if (!ReadLine(in, line)) {
      return FileError(
          ErrorCode::kInvalidArgument, path, line_no + 1,
          "map ends after " + std::to_string(y) + " of " + std::to_string(height) + " rows");
    }
    ++line_no;
    if (static_cast<int>(line.size()) < width) {
      return FileError(ErrorCode::kInvalidArgument, path, line_no,
                       "row shorter than width " + std::to_string(width));
    }
    for (int x = 0; x < width; ++x) {
      const char ch = line[static_cast<std::size_t>(x)];
      cells[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
            static_cast<std::size_t>(x)] = (ch == '.' || ch == 'G' || ch == 'S') ? 1 : 0;
    }
  }
  return MovingAiMap{
      .width = width, .height = height, .graph = GridGraph(height, width, std::move(cells))};
}

Result<std::vector<MovingAiProblem>> LoadMovingAiScenario(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return FileError(ErrorCode::kNotFound, path, 0, "cannot open Moving AI scenario");
  std::string line;
  std::vector<MovingAiProblem> problems;
  int line_no = 0;
  bool version1 = false;
  while (ReadLine(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    if (line_no == 1 && line.rfind("version", 0) == 0) {
      version1 = line.find('1') != std::string::npos;
      continue;
    }
    std::vector<std::string> fields;
    std::istringstream ss(line);
    std::string f;
    while (std::getline(ss, f, '\t')) fields.push_back(f);
    if (fields.size() == 1) {  // Tolerate space separation.
      fields.clear();
      std::istringstream ws(line);
      while (ws >> f) fields.push_back(f);
    }
    const std::size_t expected = version1 ? 9 : 7;
    if (fields.size() != expected) {
      return FileError(
          ErrorCode::kInvalidArgument, path, line_no,
          "expected " + std::to_string(expected) + " fields, got " + std::to_string(fields.size()));
    }
    try {
      MovingAiProblem p;
      std::size_t i = 0;
      p.bucket = std::stoi(fields[i++]);
      ++i;  // map name: not used to locate the file.
      if (version1) i += 2;
      p.start_x = std::stoi(fields[i++]);
      p.start_y = std::stoi(fields[i++]);
      p.goal_x = std::stoi(fields[i++]);
      p.goal_y = std::stoi(fields[i++]);
      p.optimal_length = std::stod(fields[i++]);
      problems.push_back(p);
    } catch (const std::exception&) {
      return FileError(ErrorCode::kInvalidArgument, path, line_no, "non-numeric field");
    }
  }
  return problems;
}

}  // namespace reasonnavi::sim
