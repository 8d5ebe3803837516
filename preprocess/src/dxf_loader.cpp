// dxf_loader.cpp: DXF drawing -> FloorPlan.
//
// 1. dxflib reads the file; blocks are expanded and curves tessellated (dxf_reader.cpp).
// 2. Layers are classified (dxf_layers.cpp); frozen or off layers are skipped.
// 3. Units: `units` override, else $INSUNITS if it makes the walls' extent plausible (2 m to
//    1 km), else a guess among m, mm, cm, in, ft: the one whose door-swing radius is nearest
//    0.85 m when the drawing has door arcs, otherwise the first (in that order) whose extent is
//    3 m to 300 m. The choice and its reason go into FloorPlan.notes.
// 4. Model space may hold several drawings: obstacle paths are clustered by bounding boxes
//    within `cluster_gap_m`; the cluster with the most wall length is the building (plus
//    clusters overlapping its box). Everything else is left out (and reported in notes).
// 5. Walls and windows (and furniture if configured) are drawn into the grid at least one
//    cell thick, 4-connected, so rooms are watertight; closed wall outlines thinner than
//    0.6 m are filled. Doors are never drawn into the grid.
// 6. Outside: a flood fill from the border over cells not blocked by any drawn line (walls,
//    windows, door swings, other layers), after a morphological closing that bridges gaps up
//    to `outside_gap_close_m`, marks the outside unknown. Door swings and closings only stop
//    this fill; they never become walls, so doorways stay open.
// 7. Enclosed free components narrower than `min_free_width_m` everywhere (wall interiors)
//    become walls; components smaller than `min_region_area_m2`, or bounded more by the
//    outside than by walls (lines drawn around the building), become unknown.
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "dxf_geometry.hpp"
#include "dxf_layers.hpp"
#include "dxf_reader.hpp"
#include "loader_common.hpp"
#include "reasonnavi/preprocess/map_loading.hpp"

namespace reasonnavi::preprocess {
namespace {

using internal::LayerClass;
using internal::PlanPath;

struct Bounds {
  double minx = 1e300, miny = 1e300, maxx = -1e300, maxy = -1e300;
  void Add(Point2 p) {
    minx = std::min(minx, p.x);
    miny = std::min(miny, p.y);
    maxx = std::max(maxx, p.x);
    maxy = std::max(maxy, p.y);
  }
  void Add(const Bounds& b) {
    minx = std::min(minx, b.minx);
    miny = std::min(miny, b.miny);
    maxx = std::max(maxx, b.maxx);
    maxy = std::max(maxy, b.maxy);
  }
  bool empty() const { return minx > maxx; }
  double width() const { return maxx - minx; }
  double height() const { return maxy - miny; }
  double long_side() const { return std::max(width(), height()); }
  bool Overlaps(const Bounds& o, double gap) const {
    return minx - gap <= o.maxx && o.minx - gap <= maxx && miny - gap <= o.maxy &&
           o.miny - gap <= maxy;
  }
  bool Contains(Point2 p) const { return p.x >= minx && p.x <= maxx && p.y >= miny && p.y <= maxy; }
};

Bounds PathBounds(const std::vector<Point2>& pts) {
  Bounds b;
  for (Point2 p : pts) b.Add(p);
  return b;
}

double PathLength(const std::vector<Point2>& pts, bool closed) {
  double len = 0.0;
  for (std::size_t i = 1; i < pts.size(); ++i) len += Distance(pts[i - 1], pts[i]);
  if (closed && pts.size() > 2) len += Distance(pts.back(), pts.front());
  return len;
}

std::string Fmt(double v, int digits = 2) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

bool IsObstacle(LayerClass c, bool furniture) {
  return c == LayerClass::kWall || c == LayerClass::kWindow ||
         (furniture && c == LayerClass::kFurniture);
}

struct UnitsChoice {
  double metres_per_unit = 1.0;
  std::string how;
};

Result<UnitsChoice> ChooseUnits(const internal::DxfContent& content, const DxfLoadConfig& config,
                                const Bounds& wall_bounds, const std::vector<double>& door_sizes,
                                const std::string& file) {
  if (config.units) {
    return UnitsChoice{*internal::UnitNameToMetres(*config.units),
                       "units " + *config.units + " (given)"};
  }
  const double extent = wall_bounds.long_side();
  double door = 0.0;
  if (door_sizes.size() >= 2) {
    std::vector<double> d = door_sizes;
    std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
    door = d[d.size() / 2];
  }
  std::string why;
  if (content.insunits && *content.insunits != 0) {
    const auto f = internal::InsUnitsToMetres(*content.insunits);
    if (f && extent * *f >= 2.0 && extent * *f <= 1000.0) {
      return UnitsChoice{*f, "units " + internal::InsUnitsName(*content.insunits) +
                                 " from $INSUNITS=" + std::to_string(*content.insunits)};
    }
    why = f ? "$INSUNITS=" + std::to_string(*content.insunits) + " (" +
                  internal::InsUnitsName(*content.insunits) + ") would make the walls span " +
                  Fmt(extent * *f) + " m, implausible"
            : "$INSUNITS=" + std::to_string(*content.insunits) + " is not a supported unit";
  } else {
    why = content.insunits ? "$INSUNITS=0 (unitless)" : "no $INSUNITS";
  }
  struct Candidate {
    const char* name;
    double f;
  };
  const Candidate candidates[] = {
      {"m", 1.0}, {"mm", 0.001}, {"cm", 0.01}, {"in", 0.0254}, {"ft", 0.3048}};
  const Candidate* best = nullptr;
  double best_score = 1e300;
  for (const Candidate& c : candidates) {
    const double ext = extent * c.f;
    if (ext < 3.0 || ext > 300.0) continue;
    if (door > 0.0) {
      const double w = door * c.f;
      if (w < 0.45 || w > 1.8) continue;
      const double score = std::abs(std::log(w / 0.85));
      if (score < best_score) {
        best_score = score;
        best = &c;
      }
    } else if (best == nullptr) {
      best = &c;
    }
  }
  if (best == nullptr && door > 0.0) {  // Door sizes did not help: extent only.
    for (const Candidate& c : candidates) {
      const double ext = extent * c.f;
      if (ext >= 3.0 && ext <= 300.0) {
        best = &c;
        break;
      }
    }
  }
  if (best == nullptr) {
    return MakeError(ErrorCode::kInvalidArgument, file,
                     ": cannot determine the drawing units: ", why, ", and the walls span ",
                     Fmt(extent, 3),
                     " drawing units, implausible as m, mm, cm, in or ft; pass the units "
                     "(DxfLoadConfig.units / --units m|cm|mm|in|ft)");
  }
  std::string how = "units " + std::string(best->name) + " guessed: " + why + "; walls span " +
                    Fmt(extent * best->f) + " m";
  if (door > 0.0) how += ", median door swing " + Fmt(door * best->f) + " m";
  return UnitsChoice{best->f, how};
}

// A point inside the polygon: its centroid if that is inside, else the middle of the widest
// horizontal chord through the centroid's row (or other rows of the bounding box).
Point2 InteriorPoint(const Polygon2& poly) {
  const Point2 c = Centroid(PolygonWithHoles2{.outer = poly});
  if (Contains(poly, c)) return c;
  const Box2 box = BoundingBox(poly);
  Point2 best = c;
  double best_width = -1.0;
  for (int k = 0; k <= 8; ++k) {
    const double y = k == 0 ? c.y : box.min.y + (box.max.y - box.min.y) * k / 9.0;
    std::vector<double> xs;
    const std::size_t n = poly.vertices.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Point2 a = poly.vertices[i], b = poly.vertices[(i + 1) % n];
      if ((a.y > y) != (b.y > y)) xs.push_back(a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y));
    }
    std::sort(xs.begin(), xs.end());
    for (std::size_t i = 0; i + 1 < xs.size(); i += 2) {
      if (xs[i + 1] - xs[i] > best_width) {
        best_width = xs[i + 1] - xs[i];
        best = {(xs[i] + xs[i + 1]) / 2.0, y};
      }
    }
    if (k == 0 && best_width > 0.0) break;
  }
  return best;
}

// Continuous image coordinates -> OpenCV fixed-point pixel coordinates (4 fractional bits).
constexpr int kShift = 4;
cv::Point ToCv(const GridFrame& frame, Point2 world) {
  const Point2 uv = frame.WorldToImage(world);
  return {static_cast<int>(std::lround((uv.x - 0.5) * (1 << kShift))),
          static_cast<int>(std::lround((uv.y - 0.5) * (1 << kShift)))};
}

void DrawPaths(cv::Mat& mask, const GridFrame& frame, const std::vector<PlanPath>& paths,
               const std::function<bool(const PlanPath&)>& pick, int thickness) {
  for (const PlanPath& p : paths) {
    if (!pick(p)) continue;
    std::vector<cv::Point> pts;
    pts.reserve(p.points.size());
    for (Point2 q : p.points) pts.push_back(ToCv(frame, q));
    // A filled outline is the wall itself: drawn exactly, not thickened.
    const int t = p.filled ? 1 : thickness;
    if (p.filled)
      cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{pts}, 255, cv::LINE_8, kShift);
    cv::polylines(mask, pts, p.closed, 255, t, t == 1 ? cv::LINE_4 : cv::LINE_8, kShift);
  }
}

// Every layer's class, and the counts the "no walls" message and the notes report.
struct LayerSurvey {
  std::map<std::string, LayerClass> classes;  // Every layer of the content (paths' included).
  std::map<std::string, int> path_counts;     // Before non-finite paths are dropped.
  int hidden_layers = 0;
};

LayerSurvey SurveyLayers(const internal::DxfContent& content,
                         const internal::LayerClassifier& classifier) {
  LayerSurvey survey;
  for (const auto& p : content.paths) ++survey.path_counts[p.layer];
  for (const auto& [name, info] : content.layers) {
    survey.classes[name] = classifier.Classify(name);
    if (info.hidden) ++survey.hidden_layers;
  }
  return survey;
}

bool IsVisible(const internal::DxfContent& content, const std::string& layer) {
  auto it = content.layers.find(layer);
  return it == content.layers.end() || !it->second.hidden;
}

struct FiniteContent {
  internal::DxfContent content;
  std::size_t dropped_paths = 0;
};

// Non-finite coordinates (a corrupt file) would poison every extent: drops those paths and texts.
FiniteContent DropNonFinite(internal::DxfContent content) {
  const auto finite = [](const internal::DxfPath& p) {
    return std::all_of(p.points.begin(), p.points.end(),
                       [](Point2 q) { return std::isfinite(q.x) && std::isfinite(q.y); });
  };
  const std::size_t before = content.paths.size();
  std::erase_if(content.paths, [&](const internal::DxfPath& p) { return !finite(p); });
  const std::size_t dropped = before - content.paths.size();
  std::erase_if(content.texts, [](const internal::DxfText& t) {
    return !std::isfinite(t.position.x) || !std::isfinite(t.position.y) || !std::isfinite(t.height);
  });
  return {.content = std::move(content), .dropped_paths = dropped};
}

// Which visible layers hold walls, windows, doors and furniture, in drawing units.
struct LayerUse {
  Bounds wall_bounds_units;              // Walls and windows.
  std::vector<double> door_sizes_units;  // Long side of each tessellated door swing.
  std::set<std::string> wall_layers, door_layers, furniture_layers, window_layers;
};

LayerUse CollectLayerUse(const internal::DxfContent& content, const LayerSurvey& survey) {
  LayerUse use;
  for (const auto& p : content.paths) {
    if (!IsVisible(content, p.layer)) continue;
    const LayerClass c = survey.classes.at(p.layer);
    if (c == LayerClass::kWall || c == LayerClass::kWindow) {
      for (Point2 q : p.points) use.wall_bounds_units.Add(q);
    }
    if (c == LayerClass::kWall) use.wall_layers.insert(p.layer);
    if (c == LayerClass::kWindow) use.window_layers.insert(p.layer);
    if (c == LayerClass::kFurniture) use.furniture_layers.insert(p.layer);
    if (c == LayerClass::kDoor) {
      use.door_layers.insert(p.layer);
      if (p.points.size() >= 5 && !p.closed) {  // A tessellated swing arc.
        const Bounds b = PathBounds(p.points);
        use.door_sizes_units.push_back(b.long_side());
      }
    }
  }
  return use;
}

Error NoWallsError(const internal::DxfContent& content, const LayerSurvey& survey,
                   const internal::LayerClassifier& classifier, const std::string& file) {
  std::string listing;
  for (const auto& [name, cls] : survey.classes) {
    if (!listing.empty()) listing += ", ";
    listing += "'" + name + "' (" +
               std::to_string(survey.path_counts.contains(name) ? survey.path_counts.at(name) : 0) +
               " paths, " + internal::LayerClassName(cls) +
               (IsVisible(content, name) ? "" : ", hidden") + ")";
  }
  return MakeError(ErrorCode::kInvalidArgument, file,
                   ": no walls: no visible layer with geometry matches the wall pattern '",
                   classifier.wall_pattern(), "'. Layers found: ", listing,
                   ". Pass the wall layers as a regex (DxfLoadConfig.wall_layers_regex / "
                   "--wall-layers)");
}

// Visible, not ignored paths in metres; closed wall outlines thinner than 0.6 m are filled.
std::vector<PlanPath> ToWorldPaths(const internal::DxfContent& content, const LayerSurvey& survey,
                                   double metres_per_unit) {
  std::vector<PlanPath> paths;
  paths.reserve(content.paths.size());
  for (const auto& p : content.paths) {
    if (!IsVisible(content, p.layer)) continue;
    const LayerClass c = survey.classes.at(p.layer);
    if (c == LayerClass::kIgnored) continue;
    PlanPath out{.cls = c, .closed = p.closed};
    out.points.reserve(p.points.size());
    for (Point2 q : p.points) out.points.push_back(q * metres_per_unit);
    if (c == LayerClass::kWall && p.closed && out.points.size() >= 3) {
      const double area = std::abs(SignedArea(Polygon2{out.points}));
      const double perimeter = PathLength(out.points, true);
      out.filled = perimeter > 0 && 2.0 * area / perimeter < 0.6;
    }
    paths.push_back(std::move(out));
  }
  return paths;
}

// Obstacle paths grouped by bounding boxes within a gap (union-find over boxes sorted by minx).
struct ObstacleClusters {
  std::vector<std::size_t> obstacle;  // Indices into the paths.
  std::vector<Bounds> boxes;          // Per obstacle path.
  std::vector<std::size_t> root;      // Per obstacle path: its cluster's root.
};

ObstacleClusters ClusterObstacles(const std::vector<PlanPath>& paths, double gap_m) {
  ObstacleClusters out;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    if (IsObstacle(paths[i].cls, false)) out.obstacle.push_back(i);
  }
  const std::size_t n = out.obstacle.size();
  out.boxes.resize(n);
  for (std::size_t k = 0; k < n; ++k) out.boxes[k] = PathBounds(paths[out.obstacle[k]].points);
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  const std::vector<Bounds>& boxes = out.boxes;
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return boxes[a].minx < boxes[b].minx; });
  for (std::size_t i = 0; i < order.size(); ++i) {
    for (std::size_t j = i + 1; j < order.size(); ++j) {
      if (boxes[order[j]].minx > boxes[order[i]].maxx + gap_m) break;
      if (boxes[order[i]].Overlaps(boxes[order[j]], gap_m)) {
        parent[find(order[i])] = find(order[j]);
      }
    }
  }
  out.root.resize(n);
  for (std::size_t k = 0; k < n; ++k) out.root[k] = find(k);
  return out;
}

// The building: the cluster with the most wall length plus the clusters overlapping its box.
struct Building {
  Bounds box;
  std::vector<bool> keep_obstacle;  // Per path: false for obstacles outside the building.
  std::size_t cluster_count = 0;
  int clusters_used = 1;
  double left_out_m = 0.0;  // Wall length in the clusters left out [m].
};

Building FindBuilding(const std::vector<PlanPath>& paths, double cluster_gap_m) {
  const ObstacleClusters clusters = ClusterObstacles(paths, cluster_gap_m);
  std::map<std::size_t, double> weight;
  std::map<std::size_t, Bounds> cluster_box;
  for (std::size_t k = 0; k < clusters.obstacle.size(); ++k) {
    const std::size_t r = clusters.root[k];
    const PlanPath& p = paths[clusters.obstacle[k]];
    if (p.cls == LayerClass::kWall) weight[r] += PathLength(p.points, p.closed);
    cluster_box[r].Add(clusters.boxes[k]);
  }
  std::size_t main_root = clusters.root[0];
  for (const auto& [r, w] : weight) {
    if (w > weight[main_root]) main_root = r;
  }
  Building building{.box = cluster_box[main_root], .cluster_count = cluster_box.size()};
  std::set<std::size_t> in_building;
  for (const auto& [r, box] : cluster_box) {
    if (r == main_root) {
      in_building.insert(r);
    } else if (box.Overlaps(cluster_box[main_root], 0.0)) {
      building.box.Add(box);
      ++building.clusters_used;
      in_building.insert(r);
    } else {
      building.left_out_m += weight[r];
    }
  }
  building.keep_obstacle.assign(paths.size(), true);
  for (std::size_t k = 0; k < clusters.obstacle.size(); ++k) {
    if (!in_building.contains(clusters.root[k]))
      building.keep_obstacle[clusters.obstacle[k]] = false;
  }
  return building;
}

// Grid frame over the building plus margin.
// Errors: kResourceExhausted (more than max_cells), kInvalidArgument (under 3 cells a side).
Result<GridFrame> BuildingFrame(const Bounds& building, const DxfLoadConfig& config,
                                const UnitsChoice& units, const std::string& file) {
  const double res = config.resolution_m;
  const double w_m = building.width() + 2 * config.margin_m;
  const double h_m = building.height() + 2 * config.margin_m;
  const double cols_d = std::ceil(w_m / res), rows_d = std::ceil(h_m / res);
  if (cols_d * rows_d > static_cast<double>(config.max_cells) || cols_d > 1e6 || rows_d > 1e6) {
    return MakeError(ErrorCode::kResourceExhausted, file, ": the building spans ", Fmt(w_m), " x ",
                     Fmt(h_m), " m, which at ", res, " m/cell is ", Fmt(cols_d, 0), " x ",
                     Fmt(rows_d, 0), " cells, more than max_cells ", config.max_cells, " (",
                     units.how, ")");
  }
  GridFrame frame{
      .rows = static_cast<int>(rows_d),
      .cols = static_cast<int>(cols_d),
      .resolution_m = res,
      .origin = {.x = building.minx - config.margin_m, .y = building.miny - config.margin_m}};
  if (frame.rows < 3 || frame.cols < 3) {
    return MakeError(ErrorCode::kInvalidArgument, file, ": the walls span only ",
                     Fmt(building.width(), 3), " x ", Fmt(building.height(), 3), " m (", units.how,
                     "); wrong units?");
  }
  return frame;
}

// Paths inside the building's box (for render and grid): kept obstacles, and other paths whose
// box overlaps the frame.
std::vector<PlanPath> PathsToDraw(const std::vector<PlanPath>& paths,
                                  const std::vector<bool>& keep_obstacle, const GridFrame& frame) {
  const Bounds view{frame.origin.x, frame.origin.y, frame.origin.x + frame.width_m(),
                    frame.origin.y + frame.height_m()};
  std::vector<PlanPath> drawn;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const bool obstacle_path = IsObstacle(paths[i].cls, false);
    if (obstacle_path ? keep_obstacle[i] : PathBounds(paths[i].points).Overlaps(view, 0.0)) {
      drawn.push_back(paths[i]);
    }
  }
  return drawn;
}

// Morphological closing by a disc of radius r [cells], through two distance transforms.
// The image is padded so that its border does not act as a barrier.
cv::Mat CloseGaps(const cv::Mat& barrier, float r) {
  const int pad = static_cast<int>(std::ceil(r)) + 2;
  cv::Mat padded;
  cv::copyMakeBorder(barrier, padded, pad, pad, pad, pad, cv::BORDER_CONSTANT, 0);
  cv::Mat dist_to_barrier, dist_to_gap;
  cv::distanceTransform(padded == 0, dist_to_barrier, cv::DIST_L2, cv::DIST_MASK_5);
  const cv::Mat dilated = dist_to_barrier <= r;
  cv::distanceTransform(dilated, dist_to_gap, cv::DIST_L2, cv::DIST_MASK_5);
  const cv::Mat closed = dist_to_gap > r;
  return barrier | closed(cv::Rect(pad, pad, barrier.cols, barrier.rows));
}

// Outside (128): a flood fill from the border over cells not blocked by the obstacles or by any
// other drawn line (windows, door swings, other layers), after closing gaps up to
// outside_gap_close_m.
cv::Mat FillOutside(const cv::Mat& obstacles, const GridFrame& frame,
                    const std::vector<PlanPath>& drawn, const DxfLoadConfig& config,
                    int thickness) {
  cv::Mat barrier = obstacles.clone();
  DrawPaths(
      barrier, frame, drawn, [](const PlanPath& p) { return !IsObstacle(p.cls, false); },
      thickness);
  if (config.outside_gap_close_m > 0.0) {
    barrier = CloseGaps(barrier,
                        static_cast<float>(config.outside_gap_close_m / 2.0 / frame.resolution_m));
  }
  cv::Mat fill = barrier.clone();
  for (int r = 0; r < frame.rows; ++r) {
    for (int c = 0; c < frame.cols; ++c) {
      if (r != 0 && c != 0 && r != frame.rows - 1 && c != frame.cols - 1) continue;
      if (fill.at<std::uint8_t>(r, c) == 0) {
        cv::floodFill(fill, cv::Point(c, r), 128, nullptr, 0, 0, 4);
      }
    }
  }
  return fill;
}

// Occupied where an obstacle is drawn, unknown outside, free elsewhere.
std::vector<CellState> ClassifyCells(const GridFrame& frame, const cv::Mat& obstacles,
                                     const cv::Mat& fill) {
  std::vector<CellState> cells(frame.size(), CellState::kFree);
  for (int r = 0; r < frame.rows; ++r) {
    for (int c = 0; c < frame.cols; ++c) {
      CellState& cell = cells[frame.Index({.row = r, .col = c})];
      if (obstacles.at<std::uint8_t>(r, c) != 0)
        cell = CellState::kOccupied;
      else if (fill.at<std::uint8_t>(r, c) == 128)
        cell = CellState::kUnknown;
    }
  }
  return cells;
}

struct FreeRegionFix {
  std::vector<CellState> cells;
  int pockets = 0;  // Wall interiors set occupied.
  int strays = 0;   // Small or outside-bounded regions set unknown.
};

// Free components: wall interiors (narrower than min_free_width_m everywhere) become walls;
// small ones (< min_region_area_m2) and ones bounded mostly by the outside rather than by
// walls (lines drawn outside the building) become unknown.
FreeRegionFix FixFreeRegions(std::vector<CellState> cells, const GridFrame& frame,
                             const DxfLoadConfig& config) {
  const double res = frame.resolution_m;
  cv::Mat free_mask(frame.rows, frame.cols, CV_8UC1);
  for (int r = 0; r < frame.rows; ++r) {
    for (int c = 0; c < frame.cols; ++c) {
      free_mask.at<std::uint8_t>(r, c) =
          cells[frame.Index({.row = r, .col = c})] == CellState::kFree ? 255 : 0;
    }
  }
  cv::Mat labels, dist;
  const int n = cv::connectedComponents(free_mask, labels, 8, CV_32S);
  cv::distanceTransform(free_mask, dist, cv::DIST_L2, 3);
  const auto nl = static_cast<std::size_t>(n);
  std::vector<float> max_dist(nl, 0.0f);
  std::vector<std::int64_t> area(nl, 0), wall_edges(nl, 0), outside_edges(nl, 0);
  for (int r = 0; r < frame.rows; ++r) {
    for (int c = 0; c < frame.cols; ++c) {
      const auto l = static_cast<std::size_t>(labels.at<int>(r, c));
      if (l == 0) continue;
      max_dist[l] = std::max(max_dist[l], dist.at<float>(r, c));
      ++area[l];
      for (const auto& [dr, dc] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const Cell nb{.row = r + dr, .col = c + dc};
        if (!frame.Contains(nb)) continue;
        const CellState s = cells[frame.Index(nb)];
        if (s == CellState::kOccupied) ++wall_edges[l];
        if (s == CellState::kUnknown) ++outside_edges[l];
      }
    }
  }
  FreeRegionFix fix;
  std::vector<CellState> replace(nl, CellState::kFree);
  for (std::size_t l = 1; l < nl; ++l) {
    if (2.0 * max_dist[l] * res < config.min_free_width_m) {
      replace[l] = CellState::kOccupied;
      ++fix.pockets;
    } else if (static_cast<double>(area[l]) * res * res < config.min_region_area_m2 ||
               wall_edges[l] < outside_edges[l]) {
      replace[l] = CellState::kUnknown;
      ++fix.strays;
    }
  }
  for (int r = 0; r < frame.rows; ++r) {
    for (int c = 0; c < frame.cols; ++c) {
      const auto l = static_cast<std::size_t>(labels.at<int>(r, c));
      if (l != 0 && replace[l] != CellState::kFree) {
        cells[frame.Index({.row = r, .col = c})] = replace[l];
      }
    }
  }
  fix.cells = std::move(cells);
  return fix;
}

// Labels: text inside the building's box, not on dimension/title layers; then the names of room
// layers ("Room - Kitchen"), each at a point inside that layer's largest outline.
std::vector<TextLabel> CollectLabels(const internal::DxfContent& content, const LayerSurvey& survey,
                                     const Bounds& building, double f) {
  std::vector<TextLabel> labels;
  for (const auto& t : content.texts) {
    if (!IsVisible(content, t.layer) || internal::LayerClassifier::IgnoreTextOn(t.layer)) continue;
    const Point2 pos = t.position * f;
    if (!building.Contains(pos)) continue;
    labels.push_back(TextLabel{.text = t.text, .position = pos, .height_m = t.height * f});
  }
  std::map<std::string, Polygon2> room_outlines;
  for (const auto& p : content.paths) {
    if (!IsVisible(content, p.layer) || survey.classes.at(p.layer) != LayerClass::kRoomBoundary ||
        p.points.size() < 3) {
      continue;
    }
    Polygon2 poly;
    for (Point2 q : p.points) poly.vertices.push_back(q * f);
    auto [it, inserted] = room_outlines.try_emplace(p.layer, poly);
    if (!inserted && std::abs(SignedArea(poly)) > std::abs(SignedArea(it->second)))
      it->second = poly;
  }
  for (const auto& [layer, poly] : room_outlines) {
    const auto name = internal::LayerClassifier::RoomName(layer);
    const Point2 inside = InteriorPoint(poly);
    if (!name || !building.Contains(inside)) continue;
    labels.push_back(TextLabel{.text = *name, .position = inside, .height_m = 0.0});
  }
  return labels;
}

// Everything the load decided, for FloorPlan.notes.
struct DxfLoadReport {
  const UnitsChoice& units;
  const LayerUse& use;
  const LayerSurvey& survey;
  const internal::DxfContent& content;
  const Building& building;
  const FreeRegionFix& fix;
  std::size_t non_finite = 0;
};

std::string JoinLayerNames(const std::set<std::string>& s) {
  std::string out;
  for (const auto& x : s) out += (out.empty() ? "" : ", ") + ("'" + x + "'");
  return out.empty() ? std::string("none") : out;
}

std::string DescribeDxfLoad(const DxfLoadReport& r, const FloorPlan& plan,
                            const DxfLoadConfig& config) {
  const GridFrame& frame = plan.grid.frame;
  std::string notes = "DXF: " + r.units.how +
                      "; wall layers: " + JoinLayerNames(r.use.wall_layers) +
                      "; window layers (obstacles): " + JoinLayerNames(r.use.window_layers) +
                      "; door layers (never walls): " + JoinLayerNames(r.use.door_layers) +
                      "; furniture layers (drawn, " +
                      (config.furniture_is_obstacle ? "obstacles" : "not obstacles") +
                      "): " + JoinLayerNames(r.use.furniture_layers);
  if (r.non_finite > 0) {
    notes += "; " + std::to_string(r.non_finite) + " paths with non-finite coordinates dropped";
  }
  if (r.survey.hidden_layers > 0)
    notes += "; " + std::to_string(r.survey.hidden_layers) + " frozen/off layers skipped";
  if (r.building.cluster_count > 1) {
    notes += "; model space holds " + std::to_string(r.building.cluster_count) +
             " separate wall groups: used the largest (" +
             std::to_string(r.building.clusters_used) + " group(s)), left out " +
             Fmt(r.building.left_out_m, 1) + " m of wall elsewhere";
  }
  if (r.content.missing_blocks > 0) {
    notes += "; " + std::to_string(r.content.missing_blocks) + " INSERTs of undefined blocks";
  }
  if (r.content.too_deep > 0) {
    notes += "; " + std::to_string(r.content.too_deep) + " INSERTs beyond depth " +
             std::to_string(config.max_block_depth) + " skipped";
  }
  if (r.fix.pockets > 0)
    notes += "; " + std::to_string(r.fix.pockets) + " wall-interior pockets filled";
  if (r.fix.strays > 0) {
    notes +=
        "; " + std::to_string(r.fix.strays) + " small or outside-bounded free regions set unknown";
  }
  const Bounds& box = r.building.box;
  notes += "; building " + Fmt(box.width()) + " x " + Fmt(box.height()) + " m, grid " +
           std::to_string(frame.cols) + "x" + std::to_string(frame.rows) + " at " +
           Fmt(frame.resolution_m, 3) + " m; " +
           internal::DescribeCounts(internal::CountCells(plan.grid)) + "; " +
           std::to_string(plan.labels.size()) + " labels";
  return notes;
}

}  // namespace

Status Validate(const DxfLoadConfig& config) {
  if (!config.wall_layers_regex.empty()) {
    RN_RETURN_IF_ERROR(internal::LayerClassifier::Create(config.wall_layers_regex));
  }
  if (config.units && !internal::UnitNameToMetres(*config.units)) {
    return MakeError(ErrorCode::kInvalidArgument, "DxfLoadConfig.units '", *config.units,
                     "' is not one of m, cm, mm, in, ft (also dm, yd)");
  }
  struct Field {
    const char* name;
    double value;
    double lo;
    double hi;
    const char* unit;
  };
  for (const Field& f : {
           Field{"resolution_m", config.resolution_m, internal::kMinResolution_m,
                 internal::kMaxResolution_m, "m/cell"},
           Field{"min_wall_thickness_m", config.min_wall_thickness_m, 1e-3, 5.0, "m"},
           Field{"margin_m", config.margin_m, 0.0, 100.0, "m"},
           Field{"min_free_width_m", config.min_free_width_m, 0.0, 10.0, "m"},
           Field{"min_region_area_m2", config.min_region_area_m2, 0.0, 1e4, "m^2"},
           Field{"outside_gap_close_m", config.outside_gap_close_m, 0.0, 50.0, "m"},
           Field{"cluster_gap_m", config.cluster_gap_m, 0.0, 1e4, "m"},
       }) {
    RN_RETURN_IF_ERROR(
        internal::CheckRange(std::string("DxfLoadConfig.") + f.name, f.value, f.lo, f.hi, f.unit));
  }
  if (config.render_long_side_px < 64 || config.render_long_side_px > 16384) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "DxfLoadConfig.render_long_side_px must be in 64..16384, got ",
                     config.render_long_side_px);
  }
  if (config.max_block_depth < 1) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "DxfLoadConfig.max_block_depth must be >= 1, got ", config.max_block_depth);
  }
  if (config.max_cells <= 0) {
    return MakeError(ErrorCode::kInvalidArgument, "DxfLoadConfig.max_cells must be > 0, got ",
                     config.max_cells);
  }
  return OkStatus();
}

Result<FloorPlan> LoadDxfMap(const std::filesystem::path& path, const DxfLoadConfig& config) {
  const std::string file = path.string();
  if (Status s = Validate(config); !s) return WithContext(std::move(s).error(), "DXF " + file);
  RN_ASSIGN_OR_RETURN(const internal::LayerClassifier classifier,
                      internal::LayerClassifier::Create(config.wall_layers_regex));
  RN_ASSIGN_OR_RETURN(internal::DxfContent raw,
                      internal::ReadDxf(path, {.max_block_depth = config.max_block_depth}));
  const LayerSurvey survey = SurveyLayers(raw, classifier);
  const auto [content, non_finite] = DropNonFinite(std::move(raw));
  const LayerUse use = CollectLayerUse(content, survey);
  if (use.wall_layers.empty()) return NoWallsError(content, survey, classifier, file);
  RN_ASSIGN_OR_RETURN(const UnitsChoice units, ChooseUnits(content, config, use.wall_bounds_units,
                                                           use.door_sizes_units, file));
  const double f = units.metres_per_unit;
  const std::vector<PlanPath> paths = ToWorldPaths(content, survey, f);
  const Building building = FindBuilding(paths, config.cluster_gap_m);
  RN_ASSIGN_OR_RETURN(const GridFrame frame, BuildingFrame(building.box, config, units, file));

  FloorPlan plan;
  plan.source_kind = MapSourceKind::kDxf;
  plan.source_path = file;
  plan.grid.frame = frame;
  try {
    const double res = config.resolution_m;
    const int thickness =
        std::max(1, static_cast<int>(std::lround(config.min_wall_thickness_m / res)));
    const std::vector<PlanPath> drawn = PathsToDraw(paths, building.keep_obstacle, frame);
    cv::Mat obstacles = cv::Mat::zeros(frame.rows, frame.cols, CV_8UC1);
    DrawPaths(
        obstacles, frame, drawn,
        [&](const PlanPath& p) { return IsObstacle(p.cls, config.furniture_is_obstacle); },
        thickness);
    const cv::Mat fill = FillOutside(obstacles, frame, drawn, config, thickness);
    FreeRegionFix fix = FixFreeRegions(ClassifyCells(frame, obstacles, fill), frame, config);
    plan.grid.cells = std::move(fix.cells);
    plan.labels = CollectLabels(content, survey, building.box, f);

    RN_RETURN_IF_ERROR(internal::CheckUsableGrid(plan.grid, "DXF " + file));
    RN_ASSIGN_OR_RETURN(
        internal::PlanRender render,
        internal::RenderPlan(drawn, plan.labels, plan.grid, config.render_long_side_px,
                             std::max(config.min_wall_thickness_m, res)));
    plan.plan_png = std::move(render.png);
    plan.plan_pixel_to_world = render.pixel_to_world;
    plan.notes = DescribeDxfLoad({.units = units,
                                  .use = use,
                                  .survey = survey,
                                  .content = content,
                                  .building = building,
                                  .fix = fix,
                                  .non_finite = non_finite},
                                 plan, config);
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInternal, file, ": OpenCV failed while rasterising: ", e.what());
  } catch (const std::bad_alloc&) {
    return MakeError(ErrorCode::kResourceExhausted, file, ": out of memory rasterising the plan");
  }
  return plan;
}

}  // namespace reasonnavi::preprocess
