// Ground truth, kinematics, the ray-cast depth/instance/colour camera and the detector model.
#include "reasonnavi/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "random.hpp"

namespace reasonnavi::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double Deg2Rad(double d) { return d * std::numbers::pi / 180.0; }

Error Bad(const std::string& field, const std::string& what) {
  return MakeError(ErrorCode::kInvalidArgument, field, ": ", what);
}

}  // namespace

std::uint64_t MixSeed(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a + 0x9E3779B97F4A7C15ull * (b + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

Status Validate(const AgentConfig& c) {
  if (!(c.forward_step_m > 0 && c.forward_step_m <= 5))
    return Bad("agent.forward_step_m", "must be in (0, 5]");
  if (!(c.turn_angle_deg > 0 && c.turn_angle_deg <= 180))
    return Bad("agent.turn_angle_deg", "must be in (0, 180]");
  if (!(c.radius_m >= 0 && c.radius_m <= 2)) return Bad("agent.radius_m", "must be in [0, 2]");
  if (c.max_steps < 1) return Bad("agent.max_steps", "must be >= 1");
  return OkStatus();
}

Status Validate(const CameraConfig& c) {
  if (c.width < 1 || c.width > 8192) return Bad("camera.width", "must be in [1, 8192]");
  if (c.height < 1 || c.height > 8192) return Bad("camera.height", "must be in [1, 8192]");
  if (!(c.hfov_deg > 1 && c.hfov_deg < 179)) return Bad("camera.hfov_deg", "must be in (1, 179)");
  if (!(c.height_m > 0)) return Bad("camera.height_m", "must be > 0");
  if (!(c.min_depth_m >= 0 && c.max_depth_m > c.min_depth_m)) {
    return Bad("camera.min_depth_m/max_depth_m", "need 0 <= min < max");
  }
  return OkStatus();
}

Status Validate(const DetectorConfig& c) {
  auto prob = [](double p) { return p >= 0 && p <= 1; };
  if (!prob(c.miss_rate)) return Bad("detector.miss_rate", "must be in [0, 1]");
  if (!(c.false_positive_rate >= 0 && c.false_positive_rate <= 20))
    return Bad("detector.false_positive_rate", "must be in [0, 20]");
  if (!prob(c.confusion_rate)) return Bad("detector.confusion_rate", "must be in [0, 1]");
  if (!(c.max_range_m > 0)) return Bad("detector.max_range_m", "must be > 0");
  if (c.min_pixels < 1) return Bad("detector.min_pixels", "must be >= 1");
  if (!prob(c.min_score)) return Bad("detector.min_score", "must be in [0, 1]");
  return OkStatus();
}

Status Validate(const SimConfig& c) {
  RN_RETURN_IF_ERROR(Validate(c.agent));
  RN_RETURN_IF_ERROR(Validate(c.camera));
  RN_RETURN_IF_ERROR(Validate(c.detector));
  return OkStatus();
}

CameraIntrinsics MakeIntrinsics(const CameraConfig& c) {
  CameraIntrinsics k;
  k.width = c.width;
  k.height = c.height;
  k.fx = (c.width / 2.0) / std::tan(Deg2Rad(c.hfov_deg) / 2.0);
  k.fy = k.fx;
  k.cx = c.width / 2.0;
  k.cy = c.height / 2.0;
  k.mount_height_m = c.height_m;
  k.min_depth_m = c.min_depth_m;
  k.max_depth_m = c.max_depth_m;
  return k;
}

namespace {

struct ObjectCells {
  BinaryMask blocked;                  // Walls, unknown and objects.
  Raster<std::int32_t> object_raster;  // Lowest object index per cell, -1 none.
};

// Walls and object footprints (cells whose centre lies in the polygon; objects thinner than a
// cell mark the cell of their centroid).
ObjectCells RasteriseObjects(const Scene& scene) {
  const GridFrame& f = scene.walls.frame;
  ObjectCells out{BinaryMask(f.rows, f.cols, 0), Raster<std::int32_t>(f.rows, f.cols, -1)};
  for (std::size_t i = 0; i < f.size(); ++i) {
    out.blocked.data[i] = scene.walls.cells[i] == CellState::kFree ? 0 : 1;
  }
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    const auto& poly = scene.objects[k].polygon;
    const Box2 bb = BoundingBox(poly);
    const Cell c0 = f.WorldToCellUnchecked({bb.min.x, bb.max.y});
    const Cell c1 = f.WorldToCellUnchecked({bb.max.x, bb.min.y});
    bool any = false;
    for (int r = std::max(0, c0.row); r <= std::min(f.rows - 1, c1.row); ++r) {
      for (int c = std::max(0, c0.col); c <= std::min(f.cols - 1, c1.col); ++c) {
        if (!Contains(poly, f.CellCenter({r, c}))) continue;
        any = true;
        if (out.object_raster.at(r, c) < 0)
          out.object_raster.at(r, c) = static_cast<std::int32_t>(k);
        out.blocked.at(r, c) = 1;
      }
    }
    if (!any) {
      if (auto cell = f.WorldToCell(Centroid({poly, {}}))) {
        out.object_raster.at(*cell) = static_cast<std::int32_t>(k);
        out.blocked.at(*cell) = 1;
      }
    }
  }
  return out;
}

// Navigable cells: clearance (distance from each cell centre to the nearest blocked cell
// centre, padded so that outside the map counts as blocked, minus half a cell) > radius.
std::vector<std::uint8_t> NavigableCells(const BinaryMask& blocked, const GridFrame& f,
                                         double radius_m) {
  cv::Mat free_mat(f.rows + 2, f.cols + 2, CV_8U, cv::Scalar(0));
  for (int r = 0; r < f.rows; ++r) {
    for (int c = 0; c < f.cols; ++c) {
      free_mat.at<std::uint8_t>(r + 1, c + 1) = blocked.at(r, c) ? 0 : 255;
    }
  }
  cv::Mat dist;
  cv::distanceTransform(free_mat, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  std::vector<std::uint8_t> nav(f.size(), 0);
  const double radius_cells = radius_m / f.resolution_m;
  for (int r = 0; r < f.rows; ++r) {
    for (int c = 0; c < f.cols; ++c) {
      const double clearance = dist.at<float>(r + 1, c + 1) - 0.5;
      if (!blocked.at(r, c) && clearance > radius_cells) nav[f.Index({r, c})] = 1;
    }
  }
  return nav;
}

// Component label per cell (-1 not navigable). With no corner cutting, 8-connected
// reachability is 4-connected reachability.
std::vector<std::int32_t> NavigableComponents(const GridGraph& navigable, const GridFrame& f) {
  std::vector<std::int32_t> components(f.size(), -1);
  std::int32_t label = 0;
  std::vector<int> stack;
  for (int start = 0; start < static_cast<int>(f.size()); ++start) {
    if (!navigable.passable(start) || components[static_cast<std::size_t>(start)] >= 0) continue;
    stack.assign(1, start);
    components[static_cast<std::size_t>(start)] = label;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      const int r = v / f.cols, c = v % f.cols;
      const int nb[4][2] = {{r - 1, c}, {r + 1, c}, {r, c - 1}, {r, c + 1}};
      for (const auto& n : nb) {
        if (n[0] < 0 || n[1] < 0 || n[0] >= f.rows || n[1] >= f.cols) continue;
        const int u = n[0] * f.cols + n[1];
        if (!navigable.passable(u) || components[static_cast<std::size_t>(u)] >= 0) continue;
        components[static_cast<std::size_t>(u)] = label;
        stack.push_back(u);
      }
    }
    ++label;
  }
  return components;
}

// Scene object categories in first-appearance order, then the detector's extra ones.
std::vector<std::string> WorldCategories(const Scene& scene, const SimConfig& config) {
  std::vector<std::string> categories;
  auto add = [&](const std::string& c) {
    if (std::find(categories.begin(), categories.end(), c) == categories.end())
      categories.push_back(c);
  };
  for (const auto& o : scene.objects) add(o.category);
  for (const auto& c : config.detector.categories) add(c);
  return categories;
}

}  // namespace

Result<World> World::Build(const Scene& scene, const SimConfig& config) {
  RN_RETURN_IF_ERROR(Validate(config));
  RN_RETURN_IF_ERROR(ValidateScene(scene));
  World w;
  w.scene_ = std::make_shared<const Scene>(scene);
  w.config_ = config;
  w.frame_ = scene.walls.frame;
  const GridFrame& f = w.frame_;
  ObjectCells cells = RasteriseObjects(scene);
  w.blocked_ = std::move(cells.blocked);
  w.object_raster_ = std::move(cells.object_raster);
  std::vector<std::uint8_t> nav = NavigableCells(w.blocked_, f, config.agent.radius_m);
  if (std::find(nav.begin(), nav.end(), 1) == nav.end()) {
    return MakeError(ErrorCode::kFailedPrecondition, "scene '", scene.name,
                     "': no cell is navigable for an agent of radius ", config.agent.radius_m,
                     " m");
  }
  w.navigable_ = GridGraph(f.rows, f.cols, std::move(nav));
  w.components_ = NavigableComponents(w.navigable_, f);
  w.categories_ = WorldCategories(scene, config);
  w.object_colors_ = ObjectColors(scene);
  return w;
}

bool World::IsNavigable(Point2 p) const {
  const auto cell = frame_.WorldToCell(p);
  return cell && navigable_.passable(*cell);
}

bool World::IsSegmentNavigable(Point2 a, Point2 b) const {
  const double len = Distance(a, b);
  const int n = std::max(1, static_cast<int>(std::ceil(len / (frame_.resolution_m * 0.25))));
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    if (!IsNavigable(a + (b - a) * t)) return false;
  }
  return true;
}

double World::DistanceToObject(Point2 p, int index) const {
  const auto& poly = scene_->objects[static_cast<std::size_t>(index)].polygon;
  if (Contains(poly, p)) return 0.0;
  double best = kInf;
  const std::size_t n = poly.vertices.size();
  for (std::size_t i = 0; i < n; ++i) {
    best = std::min(best, DistanceToSegment(p, {poly.vertices[i], poly.vertices[(i + 1) % n]}));
  }
  return best;
}

namespace {

Point2 NearestPointOnPolygon(const Polygon2& poly, Point2 p) {
  Point2 best = poly.vertices.front();
  double best_d = kInf;
  const std::size_t n = poly.vertices.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Point2 a = poly.vertices[i], b = poly.vertices[(i + 1) % n];
    const Point2 ab = b - a;
    const double l2 = Dot(ab, ab);
    const double t = l2 > 0 ? std::clamp(Dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
    const Point2 q = a + ab * t;
    const double d = Distance(p, q);
    if (d < best_d) {
      best_d = d;
      best = q;
    }
  }
  return best;
}

}  // namespace

bool World::SeesObject(Point2 p, int index, double max_distance_m) const {
  const double step = 0.5 * frame_.resolution_m;
  // A sight line at camera height passes over objects lower than both the camera and the target.
  const double over =
      std::min(config_.camera.height_m, scene_->objects[static_cast<std::size_t>(index)].height_m);
  auto blocks = [&](Cell cell) {
    if (!blocked_.at(cell)) return false;
    const std::int32_t other = object_raster_.at(cell);
    if (other == index) return false;
    return other < 0 || scene_->objects[static_cast<std::size_t>(other)].height_m >= over;
  };
  auto clear_to = [&](Point2 q) {
    const int n = std::max(1, static_cast<int>(std::ceil(Distance(p, q) / step)));
    for (int i = 1; i < n; ++i) {
      const auto cell = frame_.WorldToCell(p + (q - p) * (static_cast<double>(i) / n));
      if (cell && blocks(*cell)) return false;
    }
    return true;
  };
  const Polygon2& poly = scene_->objects[static_cast<std::size_t>(index)].polygon;
  const Point2 nearest = NearestPointOnPolygon(poly, p);
  if (Distance(p, nearest) > max_distance_m) return false;
  if (clear_to(nearest)) return true;
  // Otherwise any boundary point within reach (the nearest corner may hide behind a table).
  const std::vector<Point2>& v = poly.vertices;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Point2 a = v[i], b = v[(i + 1) % v.size()];
    const int n = std::max(1, static_cast<int>(std::ceil(Distance(a, b) / step)));
    for (int k = 0; k < n; ++k) {
      const Point2 q = a + (b - a) * (static_cast<double>(k) / n);
      if (Distance(p, q) <= max_distance_m && clear_to(q)) return true;
    }
  }
  return false;
}

std::vector<Cell> World::CellsNearObject(int index, double radius_m, bool line_of_sight) const {
  std::vector<Cell> out;
  const auto& poly = scene_->objects[static_cast<std::size_t>(index)].polygon;
  const Box2 bb = BoundingBox(poly);
  const Cell c0 = frame_.WorldToCellUnchecked({bb.min.x - radius_m, bb.max.y + radius_m});
  const Cell c1 = frame_.WorldToCellUnchecked({bb.max.x + radius_m, bb.min.y - radius_m});
  for (int r = std::max(0, c0.row); r <= std::min(frame_.rows - 1, c1.row); ++r) {
    for (int c = std::max(0, c0.col); c <= std::min(frame_.cols - 1, c1.col); ++c) {
      if (!navigable_.passable(Cell{r, c})) continue;
      const Point2 p = frame_.CellCenter({r, c});
      if (DistanceToObject(p, index) > radius_m) continue;
      if (line_of_sight && !SeesObject(p, index, radius_m)) continue;
      out.push_back({r, c});
    }
  }
  return out;
}

DistanceField World::GeodesicField(const std::vector<Cell>& goal_cells) const {
  ShortestPathSolver solver(navigable_);
  DistanceField field = solver.Field(goal_cells);
  for (double& d : field.distance) d *= frame_.resolution_m;
  return field;
}

double World::FieldAt(const DistanceField& field, Point2 p) const {
  const auto cell = frame_.WorldToCell(p);
  if (!cell) return kInf;
  const double d = field.at(*cell);
  if (std::isfinite(d)) return d;
  double best = kInf;  // Off the navigable grid (e.g. a hand-placed start): nearest neighbour.
  for (int dr = -1; dr <= 1; ++dr) {
    for (int dc = -1; dc <= 1; ++dc) {
      const Cell n{cell->row + dr, cell->col + dc};
      if (frame_.Contains(n))
        best = std::min(best, field.at(n) + Distance(p, frame_.CellCenter(n)));
    }
  }
  return best;
}

// ---------------------------------------------------------------- rendering

namespace {

enum Surface : std::uint8_t { kNone = 0, kFloor, kWallX, kWallY, kObjSide, kObjTop };

struct Interval {
  double r_in;
  double r_out;
  double height;
  std::int32_t object;
  bool x_face;  // Entered through a vertical (x = const) cell boundary.
};

struct RawFrame {
  int width = 0, height = 0;
  std::vector<float> z;  // Unclipped z-depth, +inf if nothing.
  std::vector<std::int32_t> instance;
  std::vector<std::uint8_t> surface;
  std::vector<float> clamped;  // z clipped to [min_depth, max_depth] (depth frames only).
};

// What one camera column's ray meets on the grid: object cells (as range intervals) and the
// first wall cell (r_wall, +inf if none before the map edge or r_max).
struct ColumnHits {
  std::vector<Interval> intervals;
  double r_wall = kInf;
  bool wall_x = true;
};

// Amanatides & Woo traversal from grid position (px, py) in cell units along (dx, dy), up to
// r_max [m]; distances in metres.
ColumnHits TraceColumn(const World& world, double px, double py, double dx, double dy,
                       double r_max) {
  const GridFrame& f = world.frame();
  const double res = f.resolution_m;
  const auto& objects = world.scene().objects;
  const BinaryMask& blocked = world.blocked();
  const Raster<std::int32_t>& oras = world.object_raster();
  ColumnHits hits;
  hits.intervals.reserve(16);
  int cx = static_cast<int>(std::floor(px));
  int cy = static_cast<int>(std::floor(py));
  const int step_x = dx > 0 ? 1 : -1;
  const int step_y = dy > 0 ? 1 : -1;
  const double inv_dx = std::abs(dx) > 1e-12 ? 1.0 / std::abs(dx) : kInf;
  const double inv_dy = std::abs(dy) > 1e-12 ? 1.0 / std::abs(dy) : kInf;
  double t_max_x = (dx > 0 ? (cx + 1 - px) : (px - cx)) * inv_dx;
  double t_max_y = (dy > 0 ? (cy + 1 - py) : (py - cy)) * inv_dy;
  const double t_delta_x = inv_dx, t_delta_y = inv_dy;
  double t = 0.0;  // Cell units.
  bool entered_x = true;
  std::int32_t cur_obj = -1;
  const double t_limit = r_max / res;
  while (t <= t_limit) {
    const int row = f.rows - 1 - cy;
    const int col = cx;
    if (row < 0 || col < 0 || row >= f.rows || col >= f.cols) break;  // Off the map: nothing.
    const std::size_t idx = static_cast<std::size_t>(row) * static_cast<std::size_t>(f.cols) +
                            static_cast<std::size_t>(col);
    std::int32_t obj = -1;
    if (blocked.data[idx]) {
      obj = oras.data[idx];
      if (obj < 0) {
        hits.r_wall = t * res;
        hits.wall_x = entered_x;
        break;
      }
    }
    if (obj != cur_obj) {
      if (cur_obj >= 0) hits.intervals.back().r_out = t * res;
      if (obj >= 0) {
        hits.intervals.push_back(
            {t * res, kInf, objects[static_cast<std::size_t>(obj)].height_m, obj, entered_x});
      }
      cur_obj = obj;
    }
    if (t_max_x < t_max_y) {
      t = t_max_x;
      t_max_x += t_delta_x;
      cx += step_x;
      entered_x = true;
    } else {
      t = t_max_y;
      t_max_y += t_delta_y;
      cy += step_y;
      entered_x = false;
    }
  }
  if (cur_obj >= 0) hits.intervals.back().r_out = std::min(t * res, hits.r_wall);
  return hits;
}

struct PixelHit {
  double range = kInf;  // Horizontal range [m], +inf if nothing.
  std::int32_t instance = kInstanceNothing;
  std::uint8_t surface = kNone;
};

// The first surface a pixel's ray meets: an object side or top, else the floor or the wall.
// `s` is the height lost per metre of horizontal range, `camera_h` the camera height [m].
PixelHit ShadePixel(const ColumnHits& hits, double s, double camera_h, double r_max) {
  const double r_floor = s > 0 ? camera_h / s : kInf;
  for (const Interval& iv : hits.intervals) {
    if (r_floor < iv.r_in) break;
    if (camera_h - s * iv.r_in <= iv.height) return {iv.r_in, iv.object, kObjSide};
    if (s > 0) {
      const double r_top = (camera_h - iv.height) / s;
      if (r_top <= iv.r_out) return {r_top, iv.object, kObjTop};
    }
  }
  if (r_floor < hits.r_wall) {
    if (r_floor <= r_max) return {r_floor, kInstanceFloor, kFloor};
  } else if (std::isfinite(hits.r_wall)) {
    return {hits.r_wall, kInstanceWall, hits.wall_x ? kWallX : kWallY};
  }
  return {};
}

// Column-major scratch buffers, transposed into the row-major frame.
struct ColumnMajor {
  std::vector<float>& z;
  std::vector<std::int32_t>& instance;
  std::vector<std::uint8_t>& surface;
};

RawFrame TransposeColumns(const ColumnMajor& cols, const CameraConfig& cam, bool want_surface,
                          bool want_clamped) {
  RawFrame out;
  out.width = cam.width;
  out.height = cam.height;
  const std::size_t n = static_cast<std::size_t>(cam.width) * static_cast<std::size_t>(cam.height);
  // Every output pixel is written exactly once here; no pre-fill (filling fresh multi-megabyte
  // buffers and then overwriting them was most of the 640x480 step).
  out.z.reserve(n);
  out.instance.reserve(n);
  if (want_surface) out.surface.reserve(n);
  if (want_clamped) out.clamped.reserve(n);
  const float lo = static_cast<float>(cam.min_depth_m);
  const float hi = static_cast<float>(cam.max_depth_m);
  const auto rows_px = static_cast<std::size_t>(cam.height);
  const auto cols_px = static_cast<std::size_t>(cam.width);
  for (std::size_t v = 0; v < rows_px; ++v) {
    for (std::size_t u = 0; u < cols_px; ++u) {
      const float z = cols.z[u * rows_px + v];
      out.z.push_back(z);
      out.instance.push_back(cols.instance[u * rows_px + v]);
      if (want_surface) out.surface.push_back(cols.surface[u * rows_px + v]);
      if (want_clamped) out.clamped.push_back(std::clamp(z, lo, hi));  // Habitat: np.clip.
    }
  }
  return out;
}

}  // namespace

static RawFrame RenderRaw(const World& world, const Pose2& pose, const CameraConfig& cam,
                          bool want_surface, bool want_clamped) {
  const std::size_t n = static_cast<std::size_t>(cam.width) * static_cast<std::size_t>(cam.height);
  const CameraIntrinsics k = MakeIntrinsics(cam);
  const GridFrame& f = world.frame();
  const double res = f.resolution_m;
  // Grid coordinates: gx to the right (columns), gy up (rows counted from the bottom).
  const double px = (pose.x - f.origin.x) / res;
  const double py = (pose.y - f.origin.y) / res;
  // Column-major scratch (each column is written contiguously), transposed at the end.
  const auto rows_px = static_cast<std::size_t>(cam.height);
  // Thread-local so that large frames do not page-fault fresh allocations every step.
  thread_local std::vector<float> zc;
  thread_local std::vector<std::int32_t> ic;
  thread_local std::vector<std::uint8_t> sc;
  thread_local std::vector<double> row_yc;
  zc.resize(n);
  ic.resize(n);
  sc.resize(want_surface ? n : 0);
  row_yc.resize(rows_px);
  for (int v = 0; v < cam.height; ++v)
    row_yc[static_cast<std::size_t>(v)] = (v + 0.5 - k.cy) / k.fy;

  for (int u = 0; u < cam.width; ++u) {
    const double xc = (u + 0.5 - k.cx) / k.fx;
    const double theta = pose.yaw - std::atan(xc);
    const double cos_a = 1.0 / std::sqrt(1.0 + xc * xc);
    const double r_max = cam.max_depth_m / cos_a + res;  // Farther hits clip to max anyway.
    const ColumnHits hits = TraceColumn(world, px, py, std::cos(theta), std::sin(theta), r_max);
    const std::size_t col_base = static_cast<std::size_t>(u) * rows_px;
    for (int v = 0; v < cam.height; ++v) {
      const double yc = row_yc[static_cast<std::size_t>(v)];  // > 0: below the optical axis.
      const PixelHit hit = ShadePixel(hits, cos_a * yc, cam.height_m, r_max);
      const std::size_t p = col_base + static_cast<std::size_t>(v);
      zc[p] = static_cast<float>(hit.range * cos_a);
      ic[p] = hit.instance;
      if (want_surface) sc[p] = hit.surface;
    }
  }
  return TransposeColumns({zc, ic, sc}, cam, want_surface, want_clamped);
}

namespace {

// Object colours: the object's "color" attribute if it names a known colour, else a colour
// hashed from its category (stable across runs and platforms).
Rgb NamedColor(const std::string& name, bool& ok) {
  static const std::pair<const char*, Rgb> kColors[] = {
      {"red", {200, 40, 40}},     {"blue", {40, 80, 200}},    {"green", {50, 150, 60}},
      {"yellow", {220, 200, 50}}, {"white", {235, 235, 235}}, {"black", {35, 35, 35}},
      {"grey", {128, 128, 128}},  {"gray", {128, 128, 128}},  {"brown", {120, 80, 40}},
      {"beige", {215, 195, 160}}, {"orange", {230, 130, 40}}, {"purple", {120, 60, 150}},
      {"pink", {230, 150, 170}},  {"wooden", {150, 105, 60}}, {"teal", {40, 140, 140}},
      {"navy", {30, 40, 100}},    {"cream", {240, 230, 200}}, {"silver", {190, 190, 195}},
  };
  for (const auto& [n, c] : kColors) {
    if (name == n) {
      ok = true;
      return c;
    }
  }
  ok = false;
  return {0, 0, 0};
}

Rgb CategoryColor(const std::string& category) {
  std::uint64_t h = 1469598103934665603ULL;
  for (char ch : category) h = (h ^ static_cast<std::uint8_t>(ch)) * 1099511628211ULL;
  h = MixSeed(h, 0);
  return {static_cast<double>(60 + (h & 0x7f) + 40), static_cast<double>(60 + ((h >> 8) & 0x7f)),
          static_cast<double>(60 + ((h >> 16) & 0x7f))};
}

// The colour of one pixel before distance shading, and its shading factor.
struct Shaded {
  Rgb c;
  double shade;
};

// Floor: a faint 0.5 m checker in world coordinates, so that motion and distance read.
Rgb FloorColor(const Pose2& pose, double cos_yaw, double sin_yaw, double xc, double z) {
  const double lateral = -xc * z;
  const double wx = pose.x + z * cos_yaw - lateral * sin_yaw;
  const double wy = pose.y + z * sin_yaw + lateral * cos_yaw;
  const bool odd =
      ((static_cast<long>(std::floor(wx * 2)) + static_cast<long>(std::floor(wy * 2))) & 1) != 0;
  return odd ? Rgb{186, 160, 122} : Rgb{196, 170, 132};
}

std::uint8_t ToByte(double v) { return static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0)); }

// Shades a raw frame (surface, instance and unclipped z) into RGB: object colours by index,
// floor checker, two wall tones (by face orientation), pale fog where nothing is in range; every
// surface darkens with distance (to 45% at 8 m), object sides a further 15%.
Image ShadeColor(const RawFrame& raw, const Pose2& pose, const CameraConfig& camera,
                 const std::vector<Rgb>& object_colors) {
  Image img;
  img.width = camera.width;
  img.height = camera.height;
  img.channels = 3;
  img.pixels.resize(img.size_bytes());
  const CameraIntrinsics k = MakeIntrinsics(camera);
  const double cos_yaw = std::cos(pose.yaw);
  const double sin_yaw = std::sin(pose.yaw);
  const auto w = static_cast<std::size_t>(camera.width);
  std::vector<double> col_xc(w);
  for (std::size_t u = 0; u < w; ++u) col_xc[u] = (static_cast<double>(u) + 0.5 - k.cx) / k.fx;
  const std::size_t n = w * static_cast<std::size_t>(camera.height);
  for (std::size_t p = 0; p < n; ++p) {
    const double z = raw.z[p];
    Shaded s{{250, 250, 252}, std::isfinite(z) ? 1.0 - 0.55 * std::min(z / 8.0, 1.0) : 1.0};
    switch (raw.surface[p]) {
      case kFloor:
        s.c = FloorColor(pose, cos_yaw, sin_yaw, col_xc[p % w], z);
        break;
      case kWallX:
        s.c = {225, 222, 210};
        break;
      case kWallY:
        s.c = {200, 197, 186};
        break;
      case kObjSide:
        s.c = object_colors[static_cast<std::size_t>(raw.instance[p])];
        s.shade *= 0.85;
        break;
      case kObjTop:
        s.c = object_colors[static_cast<std::size_t>(raw.instance[p])];
        break;
      default:  // Nothing in range: pale "fog".
        s.shade = 1.0;
        break;
    }
    img.pixels[3 * p + 0] = ToByte(s.c.r * s.shade);
    img.pixels[3 * p + 1] = ToByte(s.c.g * s.shade);
    img.pixels[3 * p + 2] = ToByte(s.c.b * s.shade);
  }
  return img;
}

}  // namespace

std::vector<Rgb> ObjectColors(const Scene& scene) {
  std::vector<Rgb> out;
  out.reserve(scene.objects.size());
  for (const auto& o : scene.objects) {
    bool ok = false;
    Rgb c{0, 0, 0};
    if (auto it = o.attributes.find("color"); it != o.attributes.end())
      c = NamedColor(it->second, ok);
    if (!ok) c = CategoryColor(o.category);
    out.push_back(c);
  }
  return out;
}

RenderedFrame World::Render(const Pose2& pose) const { return Render(pose, config_.camera); }

RenderedFrame World::Render(const Pose2& pose, const CameraConfig& camera, bool color) const {
  RawFrame raw = RenderRaw(*this, pose, camera, color, true);
  RenderedFrame frame;
  if (color) frame.rgb = ShadeColor(raw, pose, camera, object_colors_);
  frame.depth.width = camera.width;
  frame.depth.height = camera.height;
  frame.depth.depth_m = std::move(raw.clamped);  // Habitat: np.clip(depth, min, max).
  frame.instance.rows = camera.height;
  frame.instance.cols = camera.width;
  frame.instance.data = std::move(raw.instance);
  frame.range_m = std::move(raw.z);
  return frame;
}

Image World::RenderColor(const Pose2& pose, const CameraConfig& camera) const {
  const RawFrame raw = RenderRaw(*this, pose, camera, true, false);
  return ShadeColor(raw, pose, camera, object_colors_);
}

// ---------------------------------------------------------------- detector

std::vector<Detection> World::Detect(const RenderedFrame& frame, std::uint64_t seed) const {
  const DetectorConfig& cfg = config_.detector;
  const int w = frame.instance.cols, h = frame.instance.rows;
  struct Stats {
    int pixels = 0;
    int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
    float min_range = std::numeric_limits<float>::infinity();
  };
  std::vector<Stats> stats(scene_->objects.size());
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t p =
          static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
      const std::int32_t id = frame.instance.data[p];
      if (id < 0) continue;
      Stats& s = stats[static_cast<std::size_t>(id)];
      ++s.pixels;
      s.x0 = std::min(s.x0, u);
      s.y0 = std::min(s.y0, v);
      s.x1 = std::max(s.x1, u + 1);
      s.y1 = std::max(s.y1, v + 1);
      s.min_range = std::min(s.min_range, frame.range_m[p]);
    }
  }
  Rng rng(seed);
  std::vector<Detection> out;
  for (std::size_t k = 0; k < stats.size(); ++k) {
    const Stats& s = stats[k];
    if (s.pixels < cfg.min_pixels) continue;
    if (s.min_range > cfg.max_range_m) continue;
    // Draw every random number for every candidate, so that rates do not couple.
    const double u_miss = rng.Uniform();
    const double u_conf = rng.Uniform();
    const double u_pick = rng.Uniform();
    const double u_score = rng.Uniform();
    if (u_miss < cfg.miss_rate) continue;
    Detection d;
    d.category = scene_->objects[k].category;
    d.attributes = scene_->objects[k].attributes;  // What an attribute head would report.
    if (u_conf < cfg.confusion_rate && categories_.size() > 1) {
      std::size_t j =
          static_cast<std::size_t>(u_pick * static_cast<double>(categories_.size() - 1));
      j = std::min(j, categories_.size() - 2);
      std::vector<std::string> others;
      for (const auto& c : categories_) {
        if (c != d.category) others.push_back(c);
      }
      d.category = others[std::min(j, others.size() - 1)];
    }
    d.x0 = s.x0;
    d.y0 = s.y0;
    d.x1 = s.x1;
    d.y1 = s.y1;
    // Larger, nearer objects score higher.
    const double area_frac = static_cast<double>(s.pixels) / (static_cast<double>(w) * h);
    d.score = static_cast<float>(
        std::clamp(0.55 + 0.25 * u_score + 0.2 * std::min(1.0, area_frac * 20.0), 0.0, 1.0));
    if (d.score < cfg.min_score) continue;
    const int bw = d.x1 - d.x0, bh = d.y1 - d.y0;
    d.mask.assign(static_cast<std::size_t>(bw) * static_cast<std::size_t>(bh), 0);
    for (int v = d.y0; v < d.y1; ++v) {
      for (int u = d.x0; u < d.x1; ++u) {
        if (frame.instance.data[static_cast<std::size_t>(v) * static_cast<std::size_t>(w) +
                                static_cast<std::size_t>(u)] == static_cast<std::int32_t>(k)) {
          d.mask[static_cast<std::size_t>(v - d.y0) * static_cast<std::size_t>(bw) +
                 static_cast<std::size_t>(u - d.x0)] = 1;
        }
      }
    }
    out.push_back(std::move(d));
  }
  // False positives: Poisson count, random box, random category, low-ish score.
  if (cfg.false_positive_rate > 0 && !categories_.empty()) {
    const int count = rng.Poisson(cfg.false_positive_rate);
    for (int i = 0; i < count; ++i) {
      Detection d;
      d.category = categories_[std::min(
          categories_.size() - 1,
          static_cast<std::size_t>(rng.Uniform() * static_cast<double>(categories_.size())))];
      const int bw = std::max(1, static_cast<int>(w * (0.05 + 0.25 * rng.Uniform())));
      const int bh = std::max(1, static_cast<int>(h * (0.05 + 0.25 * rng.Uniform())));
      d.x0 = std::min(w - bw, static_cast<int>(rng.Uniform() * (w - bw + 1)));
      d.y0 = std::min(h - bh, static_cast<int>(rng.Uniform() * (h - bh + 1)));
      d.x1 = d.x0 + bw;
      d.y1 = d.y0 + bh;
      d.score = static_cast<float>(0.3 + 0.4 * rng.Uniform());
      d.mask.assign(static_cast<std::size_t>(bw) * static_cast<std::size_t>(bh), 1);
      if (d.score < cfg.min_score) continue;
      out.push_back(std::move(d));
    }
  }
  return out;
}

// ---------------------------------------------------------------- simulator

Simulator::Simulator(const World& world, std::uint64_t seed) : world_(&world), seed_(seed) {}

void Simulator::Reset(const Pose2& start) {
  pose_ = start;
  pose_.yaw = NormalizeAngle(start.yaw);
  steps_ = 0;
  collisions_ = 0;
  stop_called_ = false;
  done_ = false;
  last_collided_ = false;
  path_length_m_ = 0.0;
}

Observation Simulator::Observe() const {
  Observation obs;
  obs.step = steps_;
  obs.pose = pose_;
  obs.intrinsics = MakeIntrinsics(world_->config().camera);
  RenderedFrame frame = world_->Render(pose_, world_->config().camera, world_->config().color);
  obs.rgb = std::move(frame.rgb);
  if (world_->config().detections) {
    obs.detections = world_->Detect(frame, MixSeed(seed_, static_cast<std::uint64_t>(steps_)));
  }
  obs.depth = std::move(frame.depth);
  obs.last_action_collided = last_collided_;
  return obs;
}

StepOutcome Simulator::Step(Action action) {
  StepOutcome out;
  if (done_) {
    out.done = true;
    return out;
  }
  const AgentConfig& a = world_->config().agent;
  last_collided_ = false;
  switch (action) {
    case Action::kStop:
      stop_called_ = true;
      done_ = true;
      break;
    case Action::kMoveForward: {
      const Point2 from = pose_.position();
      const Point2 to{from.x + a.forward_step_m * std::cos(pose_.yaw),
                      from.y + a.forward_step_m * std::sin(pose_.yaw)};
      if (world_->IsSegmentNavigable(from, to)) {
        pose_.x = to.x;
        pose_.y = to.y;
        out.moved_m = a.forward_step_m;
        path_length_m_ += a.forward_step_m;
      } else {
        out.collided = true;  // No sliding: the agent stays where it is.
        last_collided_ = true;
        ++collisions_;
      }
      break;
    }
    case Action::kTurnLeft:
      pose_.yaw = NormalizeAngle(pose_.yaw + Deg2Rad(a.turn_angle_deg));
      break;
    case Action::kTurnRight:
      pose_.yaw = NormalizeAngle(pose_.yaw - Deg2Rad(a.turn_angle_deg));
      break;
  }
  ++steps_;
  if (steps_ >= a.max_steps) done_ = true;
  out.done = done_;
  return out;
}

}  // namespace reasonnavi::sim
