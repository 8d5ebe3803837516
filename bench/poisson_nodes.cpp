// Poisson-disk node benchmark (issue 2): SampleNodes (multi-region Bridson + maximal fill) against
// naive dart throwing run in the same process on the same padded free space.
//
// Times are CPU seconds of the sampling thread, best of --repeat runs; the baseline is charged
// the same padding erosion that SampleNodes does internally.
// Figures per domain: points, time, throughput [points/s], density N r^2 / A_free (A_free =
// padded walkable area; Bridson with k = 30 gives about 0.62, maximal random packing 0.6965,
// hexagonal 1.1547), minimum pairwise distance (must be >= r), and the largest empty-disk radius
// over the padded free space (largest distance from a walkable cell centre to its nearest node;
// must be <= 2r, and <= r for a maximal set), plus the ratios SampleNodes / dart throwing.
//
// Domains: an open 100 m x 100 m square (0.05 m cells), and the IPA maps / ROS maps given on the
// command line as images (white = free, anything else = wall), at 0.05 m/px.
// Usage: reasonnavi_bench_poisson [--out poisson.json] [--repeat 3] [image.png ...]
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <vector>

#include "reasonnavi/preprocess/node_sampling.hpp"

using namespace reasonnavi;

namespace {

// CPU time of this thread [s]: fair on a shared machine where wall time depends on the load.
double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

struct Figures {
  std::size_t points = 0;
  double seconds = 0.0;
  double density = 0.0;
  double min_distance_m = 0.0;
  double max_empty_radius_m = 0.0;
  double free_area_m2 = 0.0;
};

// Exact nearest-node queries through a bucket grid of cell `r`.
struct NodeIndex {
  double cell;
  int cols, rows;
  std::vector<std::vector<Point2>> buckets;
  Box2 box;
  NodeIndex(const std::vector<Point2>& pts, const Box2& b, double r)
      : cell(r),
        cols(static_cast<int>((b.max.x - b.min.x) / r) + 1),
        rows(static_cast<int>((b.max.y - b.min.y) / r) + 1),
        buckets(static_cast<std::size_t>(cols) * static_cast<std::size_t>(rows)),
        box(b) {
    for (const Point2& p : pts) buckets[Slot(p)].push_back(p);
  }
  std::size_t Slot(Point2 p) const {
    const int c = std::clamp(static_cast<int>((p.x - box.min.x) / cell), 0, cols - 1);
    const int r = std::clamp(static_cast<int>((p.y - box.min.y) / cell), 0, rows - 1);
    return static_cast<std::size_t>(r) * static_cast<std::size_t>(cols) +
           static_cast<std::size_t>(c);
  }
  // Nearest distance, searching rings until a hit is provably nearest.
  double Nearest(Point2 p, const Point2* skip = nullptr) const {
    const int c0 = std::clamp(static_cast<int>((p.x - box.min.x) / cell), 0, cols - 1);
    const int r0 = std::clamp(static_cast<int>((p.y - box.min.y) / cell), 0, rows - 1);
    double best = std::numeric_limits<double>::infinity();
    for (int ring = 0; ring < std::max(cols, rows); ++ring) {
      if (best < (ring - 1) * cell) break;
      for (int r = r0 - ring; r <= r0 + ring; ++r) {
        for (int c = c0 - ring; c <= c0 + ring; ++c) {
          if (std::max(std::abs(r - r0), std::abs(c - c0)) != ring) continue;
          if (r < 0 || c < 0 || r >= rows || c >= cols) continue;
          for (const Point2& q : buckets[static_cast<std::size_t>(r) * cols + c]) {
            if (skip != nullptr && q == *skip) continue;
            best = std::min(best, Distance(p, q));
          }
        }
      }
    }
    return best;
  }
};

Figures Measure(const OccupancyGrid& grid, const BinaryMask& walkable,
                const std::vector<Point2>& pts, double seconds, double r) {
  Figures f;
  f.points = pts.size();
  f.seconds = seconds;
  std::size_t cells = 0;
  for (auto v : walkable.data) cells += v;
  const double res = grid.frame.resolution_m;
  f.free_area_m2 = static_cast<double>(cells) * res * res;
  f.density = static_cast<double>(pts.size()) * r * r / f.free_area_m2;
  const NodeIndex index(pts, grid.frame.WorldBounds(), r);
  f.min_distance_m = std::numeric_limits<double>::infinity();
  for (const Point2& p : pts) f.min_distance_m = std::min(f.min_distance_m, index.Nearest(p, &p));
  for (int row = 0; row < grid.frame.rows; ++row) {
    for (int col = 0; col < grid.frame.cols; ++col) {
      if (walkable.at(row, col) == 0) continue;
      f.max_empty_radius_m =
          std::max(f.max_empty_radius_m, index.Nearest(grid.frame.CellCenter({row, col})));
    }
  }
  return f;
}

// Baseline: dart throwing (uniform darts over the map, accepted on padded walkable cells when
// no earlier point is within r, checked through a background grid), stopped after
// `max_failures` consecutive rejections.
std::vector<Point2> DartThrowing(const OccupancyGrid& grid, const BinaryMask& walkable, double r,
                                 std::uint64_t seed, int max_failures) {
  const GridFrame& f = grid.frame;
  const Box2 b = f.WorldBounds();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(b.min.x, b.max.x), uy(b.min.y, b.max.y);
  const double cell = r / std::sqrt(2.0);
  const int gc = static_cast<int>((b.max.x - b.min.x) / cell) + 1;
  const int gr = static_cast<int>((b.max.y - b.min.y) / cell) + 1;
  std::vector<int> slots(static_cast<std::size_t>(gc) * static_cast<std::size_t>(gr), -1);
  std::vector<Point2> pts;
  int failures = 0;
  while (failures < max_failures) {
    const Point2 p{ux(rng), uy(rng)};
    const auto c = f.WorldToCell(p);
    bool ok = c && walkable.at(*c) == 1;
    const int sc = static_cast<int>((p.x - b.min.x) / cell);
    const int sr = static_cast<int>((p.y - b.min.y) / cell);
    for (int rr = std::max(0, sr - 2); ok && rr <= std::min(gr - 1, sr + 2); ++rr) {
      for (int cc = std::max(0, sc - 2); ok && cc <= std::min(gc - 1, sc + 2); ++cc) {
        const int s = slots[static_cast<std::size_t>(rr) * gc + cc];
        if (s >= 0 && Distance(pts[static_cast<std::size_t>(s)], p) < r) ok = false;
      }
    }
    if (!ok) {
      ++failures;
      continue;
    }
    failures = 0;
    slots[static_cast<std::size_t>(sr) * gc + sc] = static_cast<int>(pts.size());
    pts.push_back(p);
  }
  return pts;
}

std::string Json(const Figures& f) {
  char buf[512];
  std::snprintf(
      buf, sizeof buf,
      "{\"points\":%zu,\"seconds\":%.6f,\"points_per_s\":%.1f,\"density_Nr2_over_A\":%.4f,"
      "\"min_pair_distance_m\":%.4f,\"max_empty_disk_radius_m\":%.4f,\"free_area_m2\":%.2f}",
      f.points, f.seconds, static_cast<double>(f.points) / f.seconds, f.density, f.min_distance_m,
      f.max_empty_radius_m, f.free_area_m2);
  return buf;
}

}  // namespace

// CLI11 and the standard library may throw; an exception that escapes ends the run.
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  std::string out = "poisson_nodes.json";
  int repeat = 3;
  std::vector<std::string> images;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else {
      images.push_back(a);
    }
  }
  struct Domain {
    std::string name;
    OccupancyGrid grid;
  };
  std::vector<Domain> domains;
  {
    Domain open{.name = "open_100m_square"};
    open.grid.frame = GridFrame{.rows = 2000, .cols = 2000, .resolution_m = 0.05};
    open.grid.cells.assign(open.grid.frame.size(), CellState::kFree);
    domains.push_back(std::move(open));
  }
  for (const std::string& path : images) {
    cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (img.empty()) {
      std::fprintf(stderr, "poisson bench: cannot read %s\n", path.c_str());
      return 2;
    }
    Domain d{.name = path};
    d.grid.frame = GridFrame{.rows = img.rows, .cols = img.cols, .resolution_m = 0.05};
    d.grid.cells.resize(d.grid.frame.size());
    for (int r = 0; r < img.rows; ++r) {
      for (int c = 0; c < img.cols; ++c) {
        d.grid.cells[d.grid.frame.Index({r, c})] =
            img.at<std::uint8_t>(r, c) >= 250 ? CellState::kFree : CellState::kOccupied;
      }
    }
    domains.push_back(std::move(d));
  }

  const preprocess::NodeSamplingConfig config;
  const double r = config.radius_m;
  std::string json = "{\"radius_m\":" + std::to_string(r) +
                     ",\"attempts\":" + std::to_string(config.attempts) +
                     ",\"wall_padding_m\":" + std::to_string(config.wall_padding_m) +
                     ",\"repeat\":" + std::to_string(repeat) + ",\"domains\":[";
  bool first = true;
  for (const Domain& d : domains) {
    const double e0 = CpuSeconds();
    const BinaryMask walkable = *preprocess::ErodedWalkableMask(d.grid, config.wall_padding_m);
    const double erosion_s = CpuSeconds() - e0;  // Charged to the baseline too.
    // Best of `repeat` runs for each method (same seed: identical outputs).
    double best_bridson = 1e30, best_dart = 1e30;
    std::vector<Point2> bridson_pts, dart_pts;
    for (int k = 0; k < repeat; ++k) {
      const double t0 = CpuSeconds();
      auto nodes = preprocess::SampleNodes(d.grid, LabelImage{}, config);
      const double t1 = CpuSeconds();
      if (!nodes) {
        std::fprintf(stderr, "%s: %s\n", d.name.c_str(), ToString(nodes.error()).c_str());
        return 1;
      }
      best_bridson = std::min(best_bridson, t1 - t0);
      bridson_pts.clear();
      for (const NavNode& n : *nodes) bridson_pts.push_back(n.position);
      const double t2 = CpuSeconds();
      dart_pts = DartThrowing(d.grid, walkable, r, config.random_seed, 3000);
      const double t3 = CpuSeconds();
      best_dart = std::min(best_dart, t3 - t2 + erosion_s);
    }
    const Figures fb = Measure(d.grid, walkable, bridson_pts, best_bridson, r);
    const Figures fd = Measure(d.grid, walkable, dart_pts, best_dart, r);
    const double tp_ratio = (static_cast<double>(fb.points) / fb.seconds) /
                            (static_cast<double>(fd.points) / fd.seconds);
    std::printf(
        "%s: SampleNodes %zu pts in %.3f s (%.0f pts/s), density %.3f, min dist %.3f m, "
        "max empty disk %.3f m | dart throwing %zu pts in %.3f s (%.0f pts/s), density "
        "%.3f, max empty %.3f m | throughput ratio %.2fx\n",
        d.name.c_str(), fb.points, fb.seconds, static_cast<double>(fb.points) / fb.seconds,
        fb.density, fb.min_distance_m, fb.max_empty_radius_m, fd.points, fd.seconds,
        static_cast<double>(fd.points) / fd.seconds, fd.density, fd.max_empty_radius_m, tp_ratio);
    json += std::string(first ? "" : ",") + "{\"name\":\"" + d.name +
            "\",\"rows\":" + std::to_string(d.grid.frame.rows) +
            ",\"cols\":" + std::to_string(d.grid.frame.cols) + ",\"sample_nodes\":" + Json(fb) +
            ",\"dart_throwing_3000_failures\":" + Json(fd) +
            ",\"throughput_ratio\":" + std::to_string(tp_ratio) +
            ",\"density_ratio\":" + std::to_string(fb.density / fd.density) +
            ",\"min_distance_ok\":" + (fb.min_distance_m >= r ? "true" : "false") +
            ",\"empty_disk_ok\":" + (fb.max_empty_radius_m <= 2 * r ? "true" : "false") + "}";
    first = false;
  }
  json += "]}\n";
  std::ofstream(out) << json;
  std::printf("wrote %s\n", out.c_str());
  return 0;
}
