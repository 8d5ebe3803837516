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

}  // namespace

Status Validate(const DxfLoadConfig& config) {
  if (!config.wall_layers_regex.empty()) {
    RN_RETURN_IF_ERROR(internal::LayerClassifier::Create(config.wall_layers_regex));
  }
  if (config.units && !internal::UnitNameToMetres(*config.units)) {
    return MakeError(ErrorCode::kInvalidArgument, "DxfLoadConfig.units '", *config.units,
                     "' is not one of m, cm, mm, in, ft (also dm, yd)");
  }
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(config.resolution_m)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "DxfLoadConfig.resolution_m must be a positive number, got ",
                     config.resolution_m);
  }
  if (!positive(config.min_wall_thickness_m)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "DxfLoadConfig.min_wall_thickness_m must be > 0, got ",
                     config.min_wall_thickness_m);
  }
  if (!std::isfinite(config.margin_m) || config.margin_m < 0.0) {
    return MakeError(ErrorCode::kInvalidArgument, "DxfLoadConfig.margin_m must be >= 0, got ",
                     config.margin_m);
  }
  if (!std::isfinite(config.min_free_width_m) || config.min_free_width_m < 0.0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "DxfLoadConfig.min_free_width_m must be >= 0, got ", config.min_free_width_m);
  }
  if (!std::isfinite(config.min_region_area_m2) || config.min_region_area_m2 < 0.0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "DxfLoadConfig.min_region_area_m2 must be >= 0, got ",
                     config.min_region_area_m2);
  }
  if (!std::isfinite(config.outside_gap_close_m) || config.outside_gap_close_m < 0.0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "DxfLoadConfig.outside_gap_close_m must be >= 0, got ",
                     config.outside_gap_close_m);
  }
  if (!std::isfinite(config.cluster_gap_m) || config.cluster_gap_m < 0.0) {
    return MakeError(ErrorCode::kInvalidArgument, "DxfLoadConfig.cluster_gap_m must be >= 0, got ",
                     config.cluster_gap_m);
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
  RN_ASSIGN_OR_RETURN(internal::DxfContent content,
                      internal::ReadDxf(path, {.max_block_depth = config.max_block_depth}));

  // Classify layers.
  std::map<std::string, LayerClass> classes;
  std::map<std::string, int> path_counts;
  for (const auto& p : content.paths) ++path_counts[p.layer];
  int hidden_layers = 0;
  for (const auto& [name, info] : content.layers) {
    classes[name] = classifier.Classify(name);
    if (info.hidden) ++hidden_layers;
  }
  auto visible = [&](const std::string& layer) {
    auto it = content.layers.find(layer);
    return it == content.layers.end() || !it->second.hidden;
  };

  Bounds wall_bounds_units;
  std::vector<double> door_sizes_units;
  std::set<std::string> wall_layers, door_layers, furniture_layers, window_layers;
  // Non-finite coordinates (a corrupt file) would poison every extent: drop those paths.
  const auto finite = [](const internal::DxfPath& p) {
    return std::all_of(p.points.begin(), p.points.end(),
                       [](Point2 q) { return std::isfinite(q.x) && std::isfinite(q.y); });
  };
  const std::size_t before = content.paths.size();
  std::erase_if(content.paths, [&](const internal::DxfPath& p) { return !finite(p); });
  const std::size_t non_finite = before - content.paths.size();
  std::erase_if(content.texts, [](const internal::DxfText& t) {
    return !std::isfinite(t.position.x) || !std::isfinite(t.position.y) || !std::isfinite(t.height);
  });
  for (const auto& p : content.paths) {
    if (!visible(p.layer)) continue;
    const LayerClass c = classes[p.layer];
    if (c == LayerClass::kWall || c == LayerClass::kWindow) {
      for (Point2 q : p.points) wall_bounds_units.Add(q);
    }
    if (c == LayerClass::kWall) wall_layers.insert(p.layer);
    if (c == LayerClass::kWindow) window_layers.insert(p.layer);
    if (c == LayerClass::kFurniture) furniture_layers.insert(p.layer);
    if (c == LayerClass::kDoor) {
      door_layers.insert(p.layer);
      if (p.points.size() >= 5 && !p.closed) {  // A tessellated swing arc.
        const Bounds b = PathBounds(p.points);
        door_sizes_units.push_back(b.long_side());
      }
    }
  }
  if (wall_layers.empty()) {
    std::string listing;
    for (const auto& [name, cls] : classes) {
      if (!listing.empty()) listing += ", ";
      listing += "'" + name + "' (" + std::to_string(path_counts[name]) + " paths, " +
                 internal::LayerClassName(cls) + (visible(name) ? "" : ", hidden") + ")";
    }
    return MakeError(ErrorCode::kInvalidArgument, file,
                     ": no walls: no visible layer with geometry matches the wall pattern '",
                     classifier.wall_pattern(), "'. Layers found: ", listing,
                     ". Pass the wall layers as a regex (DxfLoadConfig.wall_layers_regex / "
                     "--wall-layers)");
  }
  RN_ASSIGN_OR_RETURN(const UnitsChoice units,
                      ChooseUnits(content, config, wall_bounds_units, door_sizes_units, file));
  const double f = units.metres_per_unit;

  // World geometry in metres.
  std::vector<PlanPath> paths;
  paths.reserve(content.paths.size());
  for (auto& p : content.paths) {
    if (!visible(p.layer)) continue;
    const LayerClass c = classes[p.layer];
    if (c == LayerClass::kIgnored) continue;
    PlanPath out{.cls = c, .closed = p.closed};
    out.points.reserve(p.points.size());
    for (Point2 q : p.points) out.points.push_back(q * f);
    if (c == LayerClass::kWall && p.closed && out.points.size() >= 3) {
      const double area = std::abs(SignedArea(Polygon2{out.points}));
      const double perimeter = PathLength(out.points, true);
      out.filled = perimeter > 0 && 2.0 * area / perimeter < 0.6;
    }
    paths.push_back(std::move(out));
  }

  // Clusters of obstacle paths; the building is the one with the most wall length.
  std::vector<std::size_t> obstacle;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    if (IsObstacle(paths[i].cls, false)) obstacle.push_back(i);
  }
  std::vector<Bounds> boxes(obstacle.size());
  for (std::size_t k = 0; k < obstacle.size(); ++k)
    boxes[k] = PathBounds(paths[obstacle[k]].points);
  std::vector<std::size_t> parent(obstacle.size());
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<std::size_t> order(obstacle.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return boxes[a].minx < boxes[b].minx; });
  for (std::size_t i = 0; i < order.size(); ++i) {
    for (std::size_t j = i + 1; j < order.size(); ++j) {
      if (boxes[order[j]].minx > boxes[order[i]].maxx + config.cluster_gap_m) break;
      if (boxes[order[i]].Overlaps(boxes[order[j]], config.cluster_gap_m)) {
        parent[find(order[i])] = find(order[j]);
      }
    }
  }
  std::map<std::size_t, double> weight;
  std::map<std::size_t, Bounds> cluster_box;
  for (std::size_t k = 0; k < obstacle.size(); ++k) {
    const std::size_t r = find(k);
    const PlanPath& p = paths[obstacle[k]];
    if (p.cls == LayerClass::kWall) weight[r] += PathLength(p.points, p.closed);
    cluster_box[r].Add(boxes[k]);
  }
  std::size_t main_root = find(0);
  for (const auto& [r, w] : weight) {
    if (w > weight[main_root]) main_root = r;
  }
  Bounds building = cluster_box[main_root];
  int clusters_used = 1;
  double left_out_m = 0.0;
  for (const auto& [r, box] : cluster_box) {
    if (r == main_root) continue;
    if (box.Overlaps(cluster_box[main_root], 0.0)) {
      building.Add(box);
      ++clusters_used;
    } else {
      left_out_m += weight[r];
    }
  }
  std::set<std::size_t> in_building;
  for (const auto& [r, box] : cluster_box) {
    if (r == main_root || box.Overlaps(cluster_box[main_root], 0.0)) in_building.insert(r);
  }
  std::vector<bool> keep_obstacle(paths.size(), true);
  for (std::size_t k = 0; k < obstacle.size(); ++k) {
    if (!in_building.contains(find(k))) keep_obstacle[obstacle[k]] = false;
  }

  // Grid frame over the building plus margin.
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

  FloorPlan plan;
  plan.source_kind = MapSourceKind::kDxf;
  plan.source_path = file;
  plan.grid.frame = frame;
  try {
    const int thickness =
        std::max(1, static_cast<int>(std::lround(config.min_wall_thickness_m / res)));
    cv::Mat obstacles = cv::Mat::zeros(frame.rows, frame.cols, CV_8UC1);
    const std::vector<bool>& kept = keep_obstacle;
    std::vector<PlanPath> drawn;  // Paths inside the building's box (for render and grid).
    const Bounds view{frame.origin.x, frame.origin.y, frame.origin.x + frame.width_m(),
                      frame.origin.y + frame.height_m()};
    std::vector<bool> path_kept(paths.size(), false);
    for (std::size_t i = 0; i < paths.size(); ++i) {
      const bool obstacle_path = IsObstacle(paths[i].cls, false);
      if (obstacle_path ? kept[i] : PathBounds(paths[i].points).Overlaps(view, 0.0)) {
        path_kept[i] = true;
      }
    }
    for (std::size_t i = 0; i < paths.size(); ++i) {
      if (path_kept[i]) drawn.push_back(paths[i]);
    }
    DrawPaths(
        obstacles, frame, drawn,
        [&](const PlanPath& p) { return IsObstacle(p.cls, config.furniture_is_obstacle); },
        thickness);
    // Outside: flood fill from the border over cells not blocked by anything drawn (walls,
    // windows, door swings, other lines), after closing gaps up to outside_gap_close_m.
    cv::Mat barrier = obstacles.clone();
    DrawPaths(
        barrier, frame, drawn, [](const PlanPath& p) { return !IsObstacle(p.cls, false); },
        thickness);
    if (config.outside_gap_close_m > 0.0) {
      // Morphological closing by a disc of radius r, through two distance transforms.
      // The image is padded so that its border does not act as a barrier.
      const float r = static_cast<float>(config.outside_gap_close_m / 2.0 / res);
      const int pad = static_cast<int>(std::ceil(r)) + 2;
      cv::Mat padded;
      cv::copyMakeBorder(barrier, padded, pad, pad, pad, pad, cv::BORDER_CONSTANT, 0);
      cv::Mat dist_to_barrier, dist_to_gap;
      cv::distanceTransform(padded == 0, dist_to_barrier, cv::DIST_L2, cv::DIST_MASK_5);
      const cv::Mat dilated = dist_to_barrier <= r;
      cv::distanceTransform(dilated, dist_to_gap, cv::DIST_L2, cv::DIST_MASK_5);
      const cv::Mat closed = dist_to_gap > r;
      barrier |= closed(cv::Rect(pad, pad, frame.cols, frame.rows));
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
    plan.grid.cells.assign(frame.size(), CellState::kFree);
    for (int r = 0; r < frame.rows; ++r) {
      for (int c = 0; c < frame.cols; ++c) {
        CellState& cell = plan.grid.cells[frame.Index({.row = r, .col = c})];
        if (obstacles.at<std::uint8_t>(r, c) != 0)
          cell = CellState::kOccupied;
        else if (fill.at<std::uint8_t>(r, c) == 128)
          cell = CellState::kUnknown;
      }
    }
    // Free components: wall interiors (narrower than min_free_width_m everywhere) become walls;
    // small ones (< min_region_area_m2) and ones bounded mostly by the outside rather than by
    // walls (lines drawn outside the building) become unknown.
    cv::Mat free_mask(frame.rows, frame.cols, CV_8UC1);
    for (int r = 0; r < frame.rows; ++r) {
      for (int c = 0; c < frame.cols; ++c) {
        free_mask.at<std::uint8_t>(r, c) =
            plan.grid.cells[frame.Index({.row = r, .col = c})] == CellState::kFree ? 255 : 0;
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
          const CellState s = plan.grid.cells[frame.Index(nb)];
          if (s == CellState::kOccupied) ++wall_edges[l];
          if (s == CellState::kUnknown) ++outside_edges[l];
        }
      }
    }
    int pockets = 0, strays = 0;
    std::vector<CellState> replace(nl, CellState::kFree);
    for (std::size_t l = 1; l < nl; ++l) {
      if (2.0 * max_dist[l] * res < config.min_free_width_m) {
        replace[l] = CellState::kOccupied;
        ++pockets;
      } else if (static_cast<double>(area[l]) * res * res < config.min_region_area_m2 ||
                 wall_edges[l] < outside_edges[l]) {
        replace[l] = CellState::kUnknown;
        ++strays;
      }
    }
    for (int r = 0; r < frame.rows; ++r) {
      for (int c = 0; c < frame.cols; ++c) {
        const auto l = static_cast<std::size_t>(labels.at<int>(r, c));
        if (l != 0 && replace[l] != CellState::kFree) {
          plan.grid.cells[frame.Index({.row = r, .col = c})] = replace[l];
        }
      }
    }

    // Labels: text inside the building's box, not on dimension/title layers; room layer names.
    for (const auto& t : content.texts) {
      if (!visible(t.layer) || internal::LayerClassifier::IgnoreTextOn(t.layer)) continue;
      const Point2 pos = t.position * f;
      if (!building.Contains(pos)) continue;
      plan.labels.push_back(TextLabel{.text = t.text, .position = pos, .height_m = t.height * f});
    }
    // Room layers ("Room - Kitchen"): the largest outline of each names a point inside it.
    std::map<std::string, Polygon2> room_outlines;
    for (const auto& p : content.paths) {
      if (!visible(p.layer) || classes[p.layer] != LayerClass::kRoomBoundary ||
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
      plan.labels.push_back(TextLabel{.text = *name, .position = inside, .height_m = 0.0});
    }

    RN_RETURN_IF_ERROR(internal::CheckUsableGrid(plan.grid, "DXF " + file));
    RN_ASSIGN_OR_RETURN(
        internal::PlanRender render,
        internal::RenderPlan(drawn, plan.labels, plan.grid, config.render_long_side_px,
                             std::max(config.min_wall_thickness_m, res)));
    plan.plan_png = std::move(render.png);
    plan.plan_pixel_to_world = render.pixel_to_world;

    auto join = [](const std::set<std::string>& s) {
      std::string out;
      for (const auto& x : s) out += (out.empty() ? "" : ", ") + ("'" + x + "'");
      return out.empty() ? std::string("none") : out;
    };
    std::string notes = "DXF: " + units.how + "; wall layers: " + join(wall_layers) +
                        "; window layers (obstacles): " + join(window_layers) +
                        "; door layers (never walls): " + join(door_layers) +
                        "; furniture layers (drawn, " +
                        (config.furniture_is_obstacle ? "obstacles" : "not obstacles") +
                        "): " + join(furniture_layers);
    if (non_finite > 0) {
      notes += "; " + std::to_string(non_finite) + " paths with non-finite coordinates dropped";
    }
    if (hidden_layers > 0)
      notes += "; " + std::to_string(hidden_layers) + " frozen/off layers skipped";
    if (cluster_box.size() > 1) {
      notes += "; model space holds " + std::to_string(cluster_box.size()) +
               " separate wall groups: used the largest (" + std::to_string(clusters_used) +
               " group(s)), left out " + Fmt(left_out_m, 1) + " m of wall elsewhere";
    }
    if (content.missing_blocks > 0) {
      notes += "; " + std::to_string(content.missing_blocks) + " INSERTs of undefined blocks";
    }
    if (content.too_deep > 0) {
      notes += "; " + std::to_string(content.too_deep) + " INSERTs beyond depth " +
               std::to_string(config.max_block_depth) + " skipped";
    }
    if (pockets > 0) notes += "; " + std::to_string(pockets) + " wall-interior pockets filled";
    if (strays > 0) {
      notes += "; " + std::to_string(strays) + " small or outside-bounded free regions set unknown";
    }
    notes += "; building " + Fmt(building.width()) + " x " + Fmt(building.height()) + " m, grid " +
             std::to_string(frame.cols) + "x" + std::to_string(frame.rows) + " at " + Fmt(res, 3) +
             " m; " + internal::DescribeCounts(internal::CountCells(plan.grid)) + "; " +
             std::to_string(plan.labels.size()) + " labels";
    plan.notes = std::move(notes);
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInternal, file, ": OpenCV failed while rasterising: ", e.what());
  } catch (const std::bad_alloc&) {
    return MakeError(ErrorCode::kResourceExhausted, file, ": out of memory rasterising the plan");
  }
  return plan;
}

}  // namespace reasonnavi::preprocess
