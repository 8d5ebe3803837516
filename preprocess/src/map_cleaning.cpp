// Map cleaning before room segmentation (issue 10): clutter, wall completion along the
// dominant directions, and free space that no robot-sized disk reaches. See map_cleaning.hpp.

#include "reasonnavi/preprocess/map_cleaning.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <future>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <system_error>
#include <utility>
#include <vector>

#include "background.hpp"
#include "obstacle_pieces.hpp"

namespace reasonnavi::preprocess {
namespace {

constexpr std::uint8_t kOn = 255;
// Gaps between the dots of one wall line (a wall seen in passing) [m].
constexpr double kDotGapM = 0.15;
// Shortest straight segment that votes for a wall direction [m].
constexpr double kMinHoughSegmentM = 1.0;

int CellsFor(double metres, double resolution_m) {
  return static_cast<int>(std::lround(metres / resolution_m));
}

cv::Mat Disk(int radius) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

cv::Mat StateMask(const OccupancyGrid& grid, CellState state) {
  const cv::Mat cells(grid.frame.rows, grid.frame.cols, CV_8U,
                      const_cast<CellState*>(grid.cells.data()));
  cv::Mat mask;  // kOn where equal, 0 elsewhere.
  cv::compare(cells, static_cast<double>(state), mask, cv::CMP_EQ);
  return mask;
}

// A line structuring element of `length` cells at `angle_deg` (image axes: u right, v down),
// centred in an odd-sized square.
cv::Mat LineKernel(int length, double angle_deg) {
  const int half = std::max(1, length / 2);
  cv::Mat kernel(2 * half + 1, 2 * half + 1, CV_8U, cv::Scalar(0));
  const double a = angle_deg * std::numbers::pi / 180.0;
  const cv::Point centre(half, half);
  const cv::Point offset(static_cast<int>(std::lround(half * std::cos(a))),
                         static_cast<int>(std::lround(half * std::sin(a))));
  cv::line(kernel, centre - offset, centre + offset, cv::Scalar(1), 1, cv::LINE_8);
  return kernel;
}

// ---------------------------------------------------------------------------------------------
// Step 3: dominant directions and wall completion.

// Dominant wall directions in degrees [0, 180), image axes, strongest first: peaks of the
// length-weighted histogram of probabilistic-Hough segments, smoothed over +-2 degrees, each
// with at least `min_share` of the total length and 15 degrees from a stronger one.
std::vector<double> DominantDirections(const cv::Mat& walls, int min_length_cells,
                                       int max_gap_cells, double min_share, int max_directions) {
  std::vector<cv::Vec4i> segments;
  cv::HoughLinesP(walls, segments, 1.0, std::numbers::pi / 180.0, std::max(5, min_length_cells),
                  std::max(5, min_length_cells), std::max(1, max_gap_cells));
  std::array<double, 180> histogram{};
  double total = 0.0;
  for (const cv::Vec4i& s : segments) {
    const double du = s[2] - s[0];
    const double dv = s[3] - s[1];
    const double length = std::hypot(du, dv);
    double angle = std::atan2(dv, du) * 180.0 / std::numbers::pi;
    angle = std::fmod(angle + 360.0, 180.0);
    histogram[static_cast<std::size_t>(std::lround(angle)) % 180] += length;
    total += length;
  }
  std::vector<double> directions;
  if (total <= 0.0) return directions;
  std::array<double, 180> smooth{};
  for (int a = 0; a < 180; ++a) {
    for (int d = -2; d <= 2; ++d)
      smooth[static_cast<std::size_t>(a)] +=
          histogram[static_cast<std::size_t>((a + d + 180) % 180)];
  }
  std::array<std::uint8_t, 180> suppressed{};
  while (static_cast<int>(directions.size()) < max_directions) {
    int best = -1;
    for (int a = 0; a < 180; ++a) {
      if (suppressed[static_cast<std::size_t>(a)]) continue;
      if (best < 0 || smooth[static_cast<std::size_t>(a)] > smooth[static_cast<std::size_t>(best)])
        best = a;
    }
    if (best < 0 || smooth[static_cast<std::size_t>(best)] < min_share * total) break;
    directions.push_back(best);
    for (int d = -15; d <= 15; ++d)
      suppressed[static_cast<std::size_t>((best + d + 180) % 180)] = 1;
  }
  return directions;
}

// Wall cells added along `angle_deg`: dots are first joined over gaps of at most `dot_gap`
// cells, runs shorter than `min_run` cells are dropped, and the remaining runs are closed over
// gaps of at most `max_gap` cells. Only cells that are not walls already are returned.
cv::Mat CompleteAlong(const cv::Mat& walls, double angle_deg, int dot_gap, int min_run,
                      int max_gap) {
  cv::Mat joined;
  cv::morphologyEx(walls, joined, cv::MORPH_CLOSE, LineKernel(dot_gap + 2, angle_deg),
                   cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat runs;
  cv::morphologyEx(joined, runs, cv::MORPH_OPEN, LineKernel(min_run, angle_deg), cv::Point(-1, -1),
                   1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat closed;
  cv::morphologyEx(runs, closed, cv::MORPH_CLOSE, LineKernel(max_gap + 2, angle_deg),
                   cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat added;
  cv::bitwise_and(closed, ~walls, added);
  return added;
}

// ---------------------------------------------------------------------------------------------
// Step 1: free space a robot-sized disk reaches.

// True when one of the 8 neighbours of (r, c) is set in `mask` (cells beyond the border unset).
bool NeighbourSet(const cv::Mat& mask, int r, int c) {
  for (int rr = std::max(0, r - 1); rr <= std::min(mask.rows - 1, r + 1); ++rr) {
    const auto* m = mask.ptr<std::uint8_t>(rr);
    for (int cc = std::max(0, c - 1); cc <= std::min(mask.cols - 1, c + 1); ++cc) {
      if (m[cc] != 0) return true;
    }
  }
  return false;
}

// The cells of `passable` (not already in `seeds`) reached from `seeds` in 8-connected steps
// through passable cells, at most `max_steps` rings out (a negative value: no limit). The first
// ring (passable cells next to a seed) is found by one pass over the passable non-seed cells,
// not by a step from every seed: seeds are most of the free space, rings a thin rim.
cv::Mat GrowInto(const cv::Mat& seeds, const cv::Mat& passable, int max_steps) {
  cv::Mat grown(seeds.size(), CV_8U, cv::Scalar(0));
  if (max_steps == 0) return grown;
  const int rows = seeds.rows;
  const int cols = seeds.cols;
  const auto* s = seeds.ptr<std::uint8_t>(0);
  const auto* p = passable.ptr<std::uint8_t>(0);
  auto* g = grown.ptr<std::uint8_t>(0);
  std::vector<int> frontier;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int i = r * cols + c;
      if (p[i] != 0 && s[i] == 0 && NeighbourSet(seeds, r, c)) {
        g[i] = kOn;
        frontier.push_back(i);
      }
    }
  }
  std::vector<int> next;
  for (int step = 1; !frontier.empty() && (max_steps < 0 || step < max_steps); ++step) {
    next.clear();
    for (const int i : frontier) {
      const int r = i / cols;
      const int c = i % cols;
      for (int rr = std::max(0, r - 1); rr <= std::min(rows - 1, r + 1); ++rr) {
        for (int cc = std::max(0, c - 1); cc <= std::min(cols - 1, c + 1); ++cc) {
          const int j = rr * cols + cc;
          if (p[j] != 0 && s[j] == 0 && g[j] == 0) {
            g[j] = kOn;
            next.push_back(j);
          }
        }
      }
    }
    std::swap(frontier, next);
  }
  return grown;
}

// Fraction of the closing of `component` (within `box`) that is unknown in the input.
double UnknownFraction(const cv::Mat& component_cc, int label, const cv::Rect& box,
                       const cv::Mat& unknown, int closing_radius) {
  const cv::Rect padded =
      cv::Rect(box.x - closing_radius - 1, box.y - closing_radius - 1,
               box.width + 2 * closing_radius + 2, box.height + 2 * closing_radius + 2) &
      cv::Rect(0, 0, unknown.cols, unknown.rows);
  cv::Mat piece = component_cc(padded) == label;
  cv::Mat hull;
  cv::morphologyEx(piece, hull, cv::MORPH_CLOSE, Disk(closing_radius));
  const int hull_area = cv::countNonZero(hull);
  if (hull_area == 0) return 0.0;
  cv::Mat unknown_inside;
  cv::bitwise_and(hull, unknown(padded), unknown_inside);
  return static_cast<double>(cv::countNonZero(unknown_inside)) / hull_area;
}

// The free cells to keep: the opening of `free` by a disk, without small or sparse components,
// grown back along free space by `reattach` cells (8-connected steps).
cv::Mat ReachableFree(const cv::Mat& free, const cv::Mat& unknown, const MapCleaningConfig& config,
                      double res) {
  const int radius = std::max(1, CellsFor(config.min_passage_width_m / 2.0, res));
  cv::Mat opened;
  cv::morphologyEx(free, opened, cv::MORPH_OPEN, Disk(radius), cv::Point(-1, -1), 1,
                   cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat cc;
  cv::Mat stats;
  cv::Mat centroids;
  const int n = cv::connectedComponentsWithStats(opened, cc, stats, centroids, 8, CV_32S);
  const double min_cells = config.min_region_area_m2 / (res * res);
  const int closing = std::max(1, CellsFor(config.sparse_closing_m, res));
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(n), 0);
  for (int k = 1; k < n; ++k) {
    if (stats.at<int>(k, cv::CC_STAT_AREA) < min_cells) continue;
    const cv::Rect box(stats.at<int>(k, cv::CC_STAT_LEFT), stats.at<int>(k, cv::CC_STAT_TOP),
                       stats.at<int>(k, cv::CC_STAT_WIDTH), stats.at<int>(k, cv::CC_STAT_HEIGHT));
    if (UnknownFraction(cc, k, box, unknown, closing) > config.max_unknown_fraction) continue;
    keep[static_cast<std::size_t>(k)] = 1;
  }
  cv::Mat kept(free.size(), CV_8U, cv::Scalar(0));
  for (int r = 0; r < cc.rows; ++r) {
    const int* c = cc.ptr<int>(r);
    auto* k = kept.ptr<std::uint8_t>(r);
    for (int col = 0; col < cc.cols; ++col) {
      if (keep[static_cast<std::size_t>(c[col])]) k[col] = kOn;
    }
  }
  // Grow back along free space: the rim along walls and furniture.
  cv::bitwise_or(kept, GrowInto(kept, free, CellsFor(config.reattach_distance_m, res)), kept);
  return kept;
}

// The building envelope: everything the map border cannot reach once obstacles are closed by a
// disk of `radius` cells (windows, doors and the gaps between the wall hits of a ray fan shut).
// The close is computed with two distance transforms, so its cost does not grow with `radius`.
cv::Mat UncroppedEnvelope(const cv::Mat& obstacles, int radius) {
  cv::Mat to_obstacle;
  cv::distanceTransform(obstacles == 0, to_obstacle, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  const cv::Mat dilated = to_obstacle <= radius;
  cv::Mat to_outside_dilation;
  cv::distanceTransform(dilated, to_outside_dilation, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  // Closed obstacles: the obstacles, and cells farther than `radius` from the dilation's
  // complement (not eroded away). Flood the rest from every border cell.
  cv::Mat open_space = to_outside_dilation <= radius;
  open_space.setTo(0, obstacles);
  cv::Mat padded;
  cv::copyMakeBorder(open_space, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(kOn));
  cv::Mat fill_mask(padded.rows + 2, padded.cols + 2, CV_8U, cv::Scalar(0));
  cv::floodFill(padded, fill_mask, cv::Point(0, 0), cv::Scalar(0), nullptr, cv::Scalar(0),
                cv::Scalar(0), 4 | cv::FLOODFILL_MASK_ONLY | (1 << 8));
  return fill_mask(cv::Rect(2, 2, obstacles.cols, obstacles.rows)) == 0;
}

// UncroppedEnvelope computed on the obstacles' bounding box grown by radius + 1 cells (clipped
// to the map), empty elsewhere: the same cells, at the cost of the box. Why: beyond the box no
// cell is a closed obstacle, so the outside there is connected to the map border and reaches
// the box's rim, whose cells are farther than `radius` from every obstacle along one axis. The
// first distance transform sees every obstacle; for the second, the nearest such far cell of a
// cell in the box is inside the box (clamping a far cell outside onto the box gives a rim
// cell, far, and no farther away). OpenCV's distance transform takes no zeros beyond the image.
cv::Mat Envelope(const cv::Mat& obstacles, int radius) {
  const cv::Rect box = cv::boundingRect(obstacles);
  cv::Mat envelope(obstacles.size(), CV_8U, cv::Scalar(0));
  if (box.empty()) return envelope;  // No obstacle: the border reaches every cell.
  const cv::Rect grown = cv::Rect(box.x - radius - 1, box.y - radius - 1,
                                  box.width + 2 * radius + 2, box.height + 2 * radius + 2) &
                         cv::Rect(0, 0, obstacles.cols, obstacles.rows);
  UncroppedEnvelope(obstacles(grown), radius).copyTo(envelope(grown));
  return envelope;
}

// Free cells left out of `kept` that lie inside the envelope, within two cells of unknown space
// (a 5x5 neighbourhood: rays up to about four cells wide) and connect to kept space through
// such cells (8-connected): rays into a room the robot saw from its door. Free pixels walled in
// on both sides (inside a double wall line) are no rays.
cv::Mat ThinFreeInside(const cv::Mat& free, const cv::Mat& kept, const cv::Mat& envelope,
                       const cv::Mat& unknown) {
  cv::Mat near_unknown;
  cv::dilate(unknown, near_unknown, cv::Mat::ones(5, 5, CV_8U));
  cv::Mat candidate;
  cv::bitwise_and(envelope, near_unknown, candidate);
  cv::Mat passable;
  cv::bitwise_and(free, candidate, passable);
  return GrowInto(kept, passable, -1);
}

// The obstacle side of cleaning: dominant directions, clutter and completed walls.
struct WallCleaning {
  std::vector<double> directions_deg;  // Dominant wall directions, strongest first.
  cv::Mat clutter;                     // Obstacle cells of compact pieces (clutter).
  cv::Mat added;                       // Cells that complete walls along the directions.
  cv::Mat walls;                       // Input walls without clutter, plus `added`.
  int clutter_count = 0;               // Number of clutter pieces.
};

// `base` OR make(angle) over `directions_deg`. With two or more directions every second one is
// made on another thread: OR does not depend on the order, so the cells are the same.
cv::Mat OrOverDirections(cv::Mat base, const std::vector<double>& directions_deg,
                         const std::function<cv::Mat(double)>& make) {
  const std::size_t n = directions_deg.size();
  if (n < 2) {
    for (const double angle : directions_deg) cv::bitwise_or(base, make(angle), base);
    return base;
  }
  internal::Background<cv::Mat> odd([&] {
    cv::Mat made(base.size(), CV_8U, cv::Scalar(0));
    for (std::size_t k = 1; k < n; k += 2) cv::bitwise_or(made, make(directions_deg[k]), made);
    return made;
  });
  for (std::size_t k = 0; k < n; k += 2) cv::bitwise_or(base, make(directions_deg[k]), base);
  cv::bitwise_or(base, odd.Get(), base);
  return base;
}

// The obstacles with dots along each direction joined (closing by a line kernel), so a dotted
// wall is one long piece, not a row of specks, when clutter is judged.
cv::Mat JoinDots(const cv::Mat& walls, const std::vector<double>& directions_deg, int dot_gap) {
  return OrOverDirections(walls.clone(), directions_deg, [&](double angle) {
    cv::Mat closed;
    cv::morphologyEx(walls, closed, cv::MORPH_CLOSE, LineKernel(dot_gap + 2, angle),
                     cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    return closed;
  });
}

// Directions from the raw obstacles, then clutter removal and wall completion along them.
WallCleaning CleanWalls(const cv::Mat& input_walls, const MapCleaningConfig& config, double res) {
  WallCleaning out;
  cv::Mat walls = input_walls.clone();
  const int max_gap = CellsFor(config.max_wall_gap_m, res);
  const int min_run = std::max(2, CellsFor(config.min_wall_run_m, res));
  const int dot_gap = std::max(1, CellsFor(kDotGapM, res));
  if (max_gap > 0 && config.max_directions > 0) {
    out.directions_deg = DominantDirections(walls, CellsFor(kMinHoughSegmentM, res), max_gap,
                                            config.min_direction_share, config.max_directions);
  }
  const cv::Mat joined = JoinDots(walls, out.directions_deg, dot_gap);
  const auto max_clutter_cells = static_cast<int>(config.max_clutter_area_m2 / (res * res));
  const CompactObstacles pieces =
      FindCompactObstacles(joined, max_clutter_cells, config.max_clutter_elongation);
  out.clutter_count = pieces.count;
  cv::bitwise_and(pieces.mask, walls, out.clutter);
  walls.setTo(0, out.clutter);

  out.added = OrOverDirections(
      cv::Mat(walls.size(), CV_8U, cv::Scalar(0)), out.directions_deg,
      [&](double angle) { return CompleteAlong(walls, angle, dot_gap, min_run, max_gap); });
  cv::bitwise_or(walls, out.added, out.walls);
  return out;
}

// Free space cut off by the added walls: the 4-connected components of `free` without `added`
// that are not the largest piece of the component of `free` they lie in, counted only if a
// robot-sized disk (opening by `radius`) covers at least `min_cells` of them. Thin rays beyond a
// completed outer wall are no such piece; a room behind its only doorway is.
cv::Mat CutOffPieces(const cv::Mat& free, const cv::Mat& added, int radius, double min_cells) {
  // The components of `free` do not depend on `added`: labelled on another thread meanwhile.
  cv::Mat before;
  internal::Background<int> before_labels(
      [&] { return cv::connectedComponents(free, before, 4, CV_32S); });
  cv::Mat after_free;
  cv::bitwise_and(free, ~added, after_free);
  cv::Mat after;
  const int n = cv::connectedComponents(after_free, after, 4, CV_32S);
  cv::Mat opened;
  cv::morphologyEx(after_free, opened, cv::MORPH_OPEN, Disk(radius), cv::Point(-1, -1), 1,
                   cv::BORDER_CONSTANT, cv::Scalar(0));
  const int n_before = before_labels.Get();
  std::vector<int> parent(static_cast<std::size_t>(n), 0);
  std::vector<std::int64_t> area(static_cast<std::size_t>(n), 0);
  std::vector<std::int64_t> reach(static_cast<std::size_t>(n), 0);
  const int* a = after.ptr<int>(0);
  const int* b = before.ptr<int>(0);
  const auto* o = opened.ptr<std::uint8_t>(0);
  for (int i = 0; i < free.rows * free.cols; ++i) {
    const auto k = static_cast<std::size_t>(a[i]);
    if (k == 0) continue;
    parent[k] = b[i];
    ++area[k];
    reach[k] += o[i] != 0 ? 1 : 0;
  }
  // The largest piece of each component of `free` keeps its walls.
  std::vector<int> largest(static_cast<std::size_t>(n_before), 0);
  for (int k = 1; k < n; ++k) {
    int& best = largest[static_cast<std::size_t>(parent[static_cast<std::size_t>(k)])];
    if (best == 0 || area[static_cast<std::size_t>(k)] > area[static_cast<std::size_t>(best)]) {
      best = k;
    }
  }
  std::vector<std::uint8_t> cut(static_cast<std::size_t>(n), 0);
  for (int k = 1; k < n; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    cut[kk] = largest[static_cast<std::size_t>(parent[kk])] != k &&
              static_cast<double>(reach[kk]) >= min_cells;
  }
  cv::Mat pieces(free.size(), CV_8U, cv::Scalar(0));
  auto* out = pieces.ptr<std::uint8_t>(0);
  for (int i = 0; i < free.rows * free.cols; ++i) {
    if (cut[static_cast<std::size_t>(a[i])] != 0) out[i] = kOn;
  }
  return pieces;
}

// `walls` without the added cells next to free space they would cut off (CutOffPieces): a
// completed wall line never shuts a room's only doorway, e.g. when the door leaf was seen as a
// dotted line across it.
WallCleaning KeepDoorwaysOpen(WallCleaning walls, const cv::Mat& input_free,
                              const MapCleaningConfig& config, double res) {
  if (cv::countNonZero(walls.added) == 0) return walls;
  const cv::Mat base = walls.walls - walls.added;  // Input walls without clutter.
  cv::Mat free;
  cv::bitwise_or(input_free, walls.clutter, free);
  free.setTo(0, base);
  const int radius = std::max(1, CellsFor(config.min_passage_width_m / 2.0, res));
  cv::Mat cut = CutOffPieces(free, walls.added, radius, config.min_region_area_m2 / (res * res));
  if (cv::countNonZero(cut) == 0) return walls;
  // Every piece of added wall that touches such space goes, across the wall's whole thickness.
  cv::dilate(cut, cut, cv::Mat::ones(3, 3, CV_8U));
  cv::Mat pieces;
  const int n = cv::connectedComponents(walls.added, pieces, 8, CV_32S);
  std::vector<std::uint8_t> undo(static_cast<std::size_t>(n), 0);
  const int* p = pieces.ptr<int>(0);
  const auto* near = cut.ptr<std::uint8_t>(0);
  const int cells = pieces.rows * pieces.cols;
  for (int i = 0; i < cells; ++i) {
    if (near[i] != 0) undo[static_cast<std::size_t>(p[i])] = 1;
  }
  auto* added = walls.added.ptr<std::uint8_t>(0);
  for (int i = 0; i < cells; ++i) {
    if (p[i] != 0 && undo[static_cast<std::size_t>(p[i])] != 0) added[i] = 0;
  }
  cv::bitwise_or(base, walls.added, walls.walls);
  return walls;
}

// The free side of cleaning: which free cells a robot reaches, and which of the rest are rays.
struct FreeCleaning {
  cv::Mat kept;  // Free cells to keep (ReachableFree).
  cv::Mat thin;  // Free cells left out that are rays into unknown space (ThinFreeInside).
};

FreeCleaning CleanFree(const cv::Mat& input_free, const cv::Mat& unknown,
                       const cv::Mat& input_walls, const WallCleaning& walls,
                       const MapCleaningConfig& config, double res) {
  // Free space as segmentation sees it: input free plus clutter, minus the added walls.
  cv::Mat free;
  cv::bitwise_or(input_free, walls.clutter, free);
  free.setTo(0, walls.walls);
  // The envelope does not depend on the kept free space: it is computed on another thread
  // (or here if there is none) while ReachableFree runs.
  auto envelope_now = [&]() {
    cv::Mat obstacles_now;
    cv::bitwise_or(input_walls, walls.added, obstacles_now);
    return Envelope(obstacles_now, std::max(1, CellsFor(config.envelope_gap_m / 2.0, res)));
  };
  std::future<cv::Mat> envelope_future;
  try {
    envelope_future = std::async(std::launch::async, envelope_now);
  } catch (const std::system_error&) {
    // No thread: computed below on this one.
  }
  FreeCleaning out;
  out.kept = ReachableFree(free, unknown, config, res);
  const cv::Mat envelope = envelope_future.valid() ? envelope_future.get() : envelope_now();
  out.thin = ThinFreeInside(input_free, out.kept, envelope, unknown);
  return out;
}

// `summary` with the cells of each kind of change in `changes` counted.
CleaningSummary CountChanges(const Raster<std::uint8_t>& changes, CleaningSummary summary) {
  for (const std::uint8_t value : changes.data) {
    switch (static_cast<CleaningChange>(value)) {
      case CleaningChange::kWallAdded:
        ++summary.wall_added_cells;
        break;
      case CleaningChange::kClutterRemoved:
        ++summary.clutter_removed_cells;
        break;
      case CleaningChange::kFreeRemoved:
        ++summary.free_removed_cells;
        break;
      case CleaningChange::kThinFree:
        ++summary.thin_free_cells;
        break;
      case CleaningChange::kNone:
        break;
    }
  }
  return summary;
}

// `out` (a copy of the input grid) with the wall and free decisions applied cell by cell, the
// changes recorded and the summary counted.
MapCleaning ApplyCleaning(MapCleaning out, const cv::Mat& input_free, const WallCleaning& walls,
                          const FreeCleaning& free) {
  const auto* in_free = input_free.ptr<std::uint8_t>(0);
  const auto* k = free.kept.ptr<std::uint8_t>(0);
  const auto* th = free.thin.ptr<std::uint8_t>(0);
  const auto* cl = walls.clutter.ptr<std::uint8_t>(0);
  const auto* add = walls.added.ptr<std::uint8_t>(0);
  for (std::size_t i = 0; i < out.grid.cells.size(); ++i) {
    CleaningChange change = CleaningChange::kNone;
    if (add[i] != 0) {
      out.grid.cells[i] = CellState::kOccupied;
      change = CleaningChange::kWallAdded;
    } else if (cl[i] != 0) {
      // Clutter inside space that is kept becomes free; elsewhere it stays an obstacle.
      if (k[i] != 0) {
        out.grid.cells[i] = CellState::kFree;
        change = CleaningChange::kClutterRemoved;
      }
    } else if (in_free[i] != 0 && k[i] == 0) {
      out.grid.cells[i] = CellState::kUnknown;
      change = th[i] != 0 ? CleaningChange::kThinFree : CleaningChange::kFreeRemoved;
    }
    out.changes.data[i] = static_cast<std::uint8_t>(change);
  }
  out.summary = CountChanges(out.changes, std::move(out.summary));
  out.summary.wall_directions_deg = walls.directions_deg;
  out.summary.clutter_components = walls.clutter_count;
  std::int64_t free_after = 0;
  for (std::size_t i = 0; i < out.grid.cells.size(); ++i) {
    free_after += in_free[i] != 0 && out.grid.cells[i] == CellState::kFree ? 1 : 0;
  }
  out.summary.free_cells_after = free_after;
  return out;
}

}  // namespace

std::string CleaningSummary::Describe(double resolution_m) const {
  const double cell = resolution_m * resolution_m;
  std::string directions;
  for (const double d : wall_directions_deg) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%s%.0f", directions.empty() ? "" : ", ", d);
    directions += buf;
  }
  directions = directions.empty() ? "(no dominant wall direction found)"
                                  : "along " + directions + " degrees";
  char buf[400];
  std::snprintf(
      buf, sizeof buf,
      "map cleaning: removed %.1f m^2 of free space no robot reaches (rays outside the "
      "building, specks, slivers), %.1f m^2 of rays inside it join their room, "
      "%d clutter blobs (%.1f m^2), added %.1f m of wall %s; "
      "free space %.1f -> %.1f m^2",
      static_cast<double>(free_removed_cells) * cell, static_cast<double>(thin_free_cells) * cell,
      clutter_components, static_cast<double>(clutter_removed_cells) * cell,
      static_cast<double>(wall_added_cells) * resolution_m, directions.c_str(),
      static_cast<double>(free_cells_before) * cell, static_cast<double>(free_cells_after) * cell);
  return buf;
}

Status Validate(const MapCleaningConfig& config) {
  auto bad = [](const char* field, double value, const char* rule) {
    return MakeError(ErrorCode::kInvalidArgument, "MapCleaningConfig.", field, " = ",
                     std::to_string(value), ": ", rule);
  };
  const std::pair<const char*, double> in_metres[] = {
      {"min_passage_width_m", config.min_passage_width_m},
      {"reattach_distance_m", config.reattach_distance_m},
      {"sparse_closing_m", config.sparse_closing_m},
      {"max_wall_gap_m", config.max_wall_gap_m},
      {"envelope_gap_m", config.envelope_gap_m},
      {"min_wall_run_m", config.min_wall_run_m},
  };
  for (const auto& [field, value] : in_metres) {
    if (!std::isfinite(value) || value < 0.0 || value > 10.0) {
      return bad(field, value, "must be in 0..10 m");
    }
  }
  if (!std::isfinite(config.min_region_area_m2) || config.min_region_area_m2 < 0.0 ||
      config.min_region_area_m2 > 1e4) {
    return bad("min_region_area_m2", config.min_region_area_m2, "must be in 0..10000 m^2");
  }
  if (!std::isfinite(config.max_clutter_area_m2) || config.max_clutter_area_m2 < 0.0 ||
      config.max_clutter_area_m2 > 1e4) {
    return bad("max_clutter_area_m2", config.max_clutter_area_m2, "must be in 0..10000 m^2");
  }
  if (!std::isfinite(config.max_clutter_elongation) || config.max_clutter_elongation <= 0.0) {
    return bad("max_clutter_elongation", config.max_clutter_elongation, "must be finite and > 0");
  }
  if (!std::isfinite(config.max_unknown_fraction) || config.max_unknown_fraction < 0.0 ||
      config.max_unknown_fraction > 1.0) {
    return bad("max_unknown_fraction", config.max_unknown_fraction, "must be in 0..1");
  }
  if (!std::isfinite(config.min_direction_share) || config.min_direction_share <= 0.0 ||
      config.min_direction_share > 1.0) {
    return bad("min_direction_share", config.min_direction_share, "must be in (0, 1]");
  }
  if (config.max_directions < 0 || config.max_directions > 8) {
    return bad("max_directions", config.max_directions, "must be in 0..8");
  }
  return OkStatus();
}

Result<MapCleaning> CleanMap(const OccupancyGrid& grid, const MapCleaningConfig& config) {
  RN_RETURN_IF_ERROR(Validate(config));
  if (auto status = Validate(grid); !status) return WithContext(status.error(), "CleanMap: grid");
  MapCleaning out;
  out.grid = grid;
  out.changes = Raster<std::uint8_t>(grid.frame.rows, grid.frame.cols, 0);
  const cv::Mat input_free = StateMask(grid, CellState::kFree);
  out.summary.free_cells_before = cv::countNonZero(input_free);
  out.summary.free_cells_after = out.summary.free_cells_before;
  // Nothing to clean without free space; segmentation reports such a map.
  if (!config.enabled || out.summary.free_cells_before == 0) return out;
  const double res = grid.frame.resolution_m;
  try {
    const cv::Mat unknown = StateMask(grid, CellState::kUnknown);
    const cv::Mat input_walls = StateMask(grid, CellState::kOccupied);
    const WallCleaning walls =
        KeepDoorwaysOpen(CleanWalls(input_walls, config, res), input_free, config, res);
    const FreeCleaning free = CleanFree(input_free, unknown, input_walls, walls, config, res);
    out = ApplyCleaning(std::move(out), input_free, walls, free);
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInternal, "CleanMap: OpenCV: ", e.what());
  }
  if (out.summary.free_cells_after == 0) {
    return MakeError(ErrorCode::kFailedPrecondition,
                     "no free space a robot can reach is left after ", out.summary.Describe(res),
                     " (is this an occupancy map? try --no-clean)");
  }
  return out;
}

Result<Image> RenderCleaning(const OccupancyGrid& grid, const MapCleaning& cleaning) {
  if (cleaning.changes.rows != grid.frame.rows || cleaning.changes.cols != grid.frame.cols) {
    return MakeError(ErrorCode::kInvalidArgument, "RenderCleaning: changes are ",
                     cleaning.changes.rows, "x", cleaning.changes.cols, ", the grid is ",
                     grid.frame.rows, "x", grid.frame.cols);
  }
  Image image{.width = grid.frame.cols, .height = grid.frame.rows, .channels = 3, .pixels = {}};
  image.pixels.resize(image.size_bytes());
  for (std::size_t i = 0; i < grid.cells.size(); ++i) {
    std::array<std::uint8_t, 3> rgb{};
    switch (static_cast<CleaningChange>(cleaning.changes.data[i])) {
      case CleaningChange::kFreeRemoved:
        rgb = {255, 150, 40};
        break;
      case CleaningChange::kClutterRemoved:
        rgb = {40, 110, 255};
        break;
      case CleaningChange::kWallAdded:
        rgb = {230, 0, 0};
        break;
      case CleaningChange::kThinFree:
        rgb = {150, 220, 150};
        break;
      case CleaningChange::kNone:
        switch (grid.cells[i]) {
          case CellState::kFree:
            rgb = {255, 255, 255};
            break;
          case CellState::kOccupied:
            rgb = {0, 0, 0};
            break;
          case CellState::kUnknown:
            rgb = {190, 190, 190};
            break;
        }
        break;
    }
    std::copy(rgb.begin(), rgb.end(), image.pixels.begin() + static_cast<std::ptrdiff_t>(3 * i));
  }
  return image;
}

}  // namespace reasonnavi::preprocess
