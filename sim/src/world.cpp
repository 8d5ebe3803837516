// Ground truth, kinematics, the ray-cast depth/instance/colour camera and the detector model.
#include "reasonnavi/sim/world.hpp"

#include <algorithm>
#include <array>
#include <atomic>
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
  static std::atomic<std::uint64_t> next_id{1};
  World w;
  w.id_ = next_id.fetch_add(1);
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
//
// Per column: one 2D ray through the grid (TraceColumn) gives the object intervals and the wall
// hit; every pixel's outcome (ShadePixel) depends on that column's hits only through a few
// comparisons, each of which is monotone in the pixel's elevation. So each column is cut into
// runs of rows (ColumnRuns) at the rows where one of those comparisons flips (binary search),
// each run is classified once with ShadePixel at its first row, and the frame is then filled row
// by row from the runs (FillRows). Floors and object tops take their depth per pixel from the
// same expressions as before; every other run is constant. Depth, colour and instance values are
// bit-identical to shading every pixel with ShadePixel.

namespace {

enum Surface : std::uint8_t { kNone = 0, kFloor, kWallX, kWallY, kObjSide, kObjTop };

struct Interval {
  double r_in;
  double r_out;
  double height;
  std::int32_t object;
  bool x_face;  // Entered through a vertical (x = const) cell boundary.
};

// What one camera column's ray meets on the grid: object cells (as range intervals) and the
// first wall cell (r_wall, +inf if none before the map edge or r_max).
struct ColumnHits {
  std::vector<Interval> intervals;
  double r_wall = kInf;
  bool wall_x = true;
};

// One step of the Amanatides & Woo traversal: the ray's state in cell units.
struct GridRay {
  int cx, cy, step_x, step_y;
  double t_max_x, t_max_y, t_delta_x, t_delta_y;
  double t = 0.0;
  bool entered_x = true;

  GridRay(double px, double py, double dx, double dy)
      : cx(static_cast<int>(std::floor(px))),
        cy(static_cast<int>(std::floor(py))),
        step_x(dx > 0 ? 1 : -1),
        step_y(dy > 0 ? 1 : -1) {
    const double inv_dx = std::abs(dx) > 1e-12 ? 1.0 / std::abs(dx) : kInf;
    const double inv_dy = std::abs(dy) > 1e-12 ? 1.0 / std::abs(dy) : kInf;
    t_max_x = (dx > 0 ? (cx + 1 - px) : (px - cx)) * inv_dx;
    t_max_y = (dy > 0 ? (cy + 1 - py) : (py - cy)) * inv_dy;
    t_delta_x = inv_dx;
    t_delta_y = inv_dy;
  }
  void Advance() {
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
};

// Traversal from grid position (px, py) in cell units along (dx, dy), up to r_max [m];
// distances in metres. `intervals` is scratch whose capacity is reused.
ColumnHits TraceColumn(const World& world, double px, double py, double dx, double dy, double r_max,
                       std::vector<Interval> intervals) {
  const GridFrame& f = world.frame();
  const double res = f.resolution_m;
  const auto& objects = world.scene().objects;
  const BinaryMask& blocked = world.blocked();
  const Raster<std::int32_t>& oras = world.object_raster();
  ColumnHits hits{std::move(intervals)};
  hits.intervals.clear();
  GridRay ray(px, py, dx, dy);
  std::int32_t cur_obj = -1;
  const double t_limit = r_max / res;
  while (ray.t <= t_limit) {
    const int row = f.rows - 1 - ray.cy;
    const int col = ray.cx;
    if (row < 0 || col < 0 || row >= f.rows || col >= f.cols) break;  // Off the map: nothing.
    const std::size_t idx = static_cast<std::size_t>(row) * static_cast<std::size_t>(f.cols) +
                            static_cast<std::size_t>(col);
    std::int32_t obj = -1;
    if (blocked.data[idx]) {
      obj = oras.data[idx];
      if (obj < 0) {
        hits.r_wall = ray.t * res;
        hits.wall_x = ray.entered_x;
        break;
      }
    }
    if (obj != cur_obj) {
      if (cur_obj >= 0) hits.intervals.back().r_out = ray.t * res;
      if (obj >= 0) {
        hits.intervals.push_back({ray.t * res, kInf,
                                  objects[static_cast<std::size_t>(obj)].height_m, obj,
                                  ray.entered_x});
      }
      cur_obj = obj;
    }
    ray.Advance();
  }
  if (cur_obj >= 0) hits.intervals.back().r_out = std::min(ray.t * res, hits.r_wall);
  return hits;
}

struct PixelHit {
  double range = kInf;  // Horizontal range [m], +inf if nothing.
  std::int32_t instance = kInstanceNothing;
  std::uint8_t surface = kNone;
  double num = 0.0;  // Floor and object top: range = num / s.
};

double FloorRange(double s, double camera_h) { return s > 0 ? camera_h / s : kInf; }

// The first surface a pixel's ray meets: an object side or top, else the floor or the wall.
// `s` is the height lost per metre of horizontal range, `camera_h` the camera height [m].
PixelHit ShadePixel(const ColumnHits& hits, double s, double camera_h, double r_max) {
  const double r_floor = FloorRange(s, camera_h);
  for (const Interval& iv : hits.intervals) {
    if (r_floor < iv.r_in) break;
    if (camera_h - s * iv.r_in <= iv.height) return {iv.r_in, iv.object, kObjSide};
    if (s > 0) {
      const double num = camera_h - iv.height;
      const double r_top = num / s;
      if (r_top <= iv.r_out) return {r_top, iv.object, kObjTop, num};
    }
  }
  if (r_floor < hits.r_wall) {
    if (r_floor <= r_max) return {r_floor, kInstanceFloor, kFloor, camera_h};
  } else if (std::isfinite(hits.r_wall)) {
    return {hits.r_wall, kInstanceWall, hits.wall_x ? kWallX : kWallY};
  }
  return {};
}

// A run of rows of one column that sees one surface.
struct Run {
  int v_end = 0;  // Exclusive.
  std::int32_t instance = kInstanceNothing;
  std::uint8_t surface = kNone;
  bool varying = false;  // Floor or object top: z = float((num / (cos_a * yc)) * cos_a).
  double num = 0.0;
  float z = 0.0F;                     // Constant runs: unclipped z-depth.
  float depth = 0.0F;                 // Constant runs: z clipped to the camera's range.
  std::array<std::uint8_t, 3> rgb{};  // Constant runs: shaded colour.
};

// Per-object pixel statistics of a frame (what the detector model needs).
struct ObjectPixels {
  int pixels = 0;
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  float min_range = std::numeric_limits<float>::infinity();

  void Add(int u, int v0, int v1, float z_min) {
    pixels += v1 - v0;
    x0 = std::min(x0, u);
    y0 = std::min(y0, v0);
    x1 = std::max(x1, u + 1);
    y1 = std::max(y1, v1);
    min_range = std::min(min_range, z_min);
  }
};

// Per-thread scratch of the renderer; capacities are kept between frames.
struct RenderScratch {
  std::vector<double> yc;           // Per row: (v + 0.5 - cy) / fy.
  std::vector<double> cos_a;        // Per column: cosine of the ray's angle to the optical axis.
  std::vector<double> xc;           // Per column: (u + 0.5 - cx) / fx.
  std::vector<Run> runs;            // All columns' runs, column after column.
  std::vector<std::size_t> cursor;  // Per column: index of the current run in `runs`.
  std::vector<int> breaks;
  std::vector<Interval> intervals;
};

// Not inlined: inlined, the compiler recomputes the thread-local address at every use of the
// reference in the pixel loops (a __tls_get_addr call each, in a shared library).
[[gnu::noinline]] RenderScratch& ThreadScratch() {
  thread_local RenderScratch scratch;
  return scratch;
}

// Colour shading (distance darkening to 45% at 8 m, fog where nothing is in range).
double ShadeFactor(float z) {
  const double zd = z;
  return std::isfinite(zd) ? 1.0 - 0.55 * std::min(zd / 8.0, 1.0) : 1.0;
}

std::uint8_t ToByte(double v) { return static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0)); }

std::array<std::uint8_t, 3> Bytes(const Rgb& c, double shade) {
  return {ToByte(c.r * shade), ToByte(c.g * shade), ToByte(c.b * shade)};
}

constexpr Rgb kFloorOdd{186, 160, 122};
constexpr Rgb kFloorEven{196, 170, 132};

// The colour of a constant run: two wall tones (by face orientation), object sides 15% darker
// than their colour, pale "fog" where nothing is in range.
std::array<std::uint8_t, 3> ConstantColor(const Run& run, const std::vector<Rgb>& colors) {
  double shade = ShadeFactor(run.z);
  Rgb c{250, 250, 252};
  switch (run.surface) {
    case kWallX:
      c = {225, 222, 210};
      break;
    case kWallY:
      c = {200, 197, 186};
      break;
    case kObjSide:
      c = colors[static_cast<std::size_t>(run.instance)];
      shade *= 0.85;
      break;
    default:  // Nothing in range.
      shade = 1.0;
      break;
  }
  return Bytes(c, shade);
}

// Camera geometry of one frame, shared by the column and row passes.
struct FrameSetup {
  const World& world;
  const CameraConfig& cam;
  const std::vector<Rgb>& colors;
  Pose2 pose;
  double px = 0.0, py = 0.0;  // Camera position in grid cells (gx right, gy up).
  float lo = 0.0F, hi = 0.0F;
  bool color = false;
};

// Where the caller wants the frame (row-major, width x height; rgb 3 bytes per pixel).
struct FrameTargets {
  float* depth = nullptr;                      // Clipped z-depth (required).
  std::int32_t* instance = nullptr;            // Required.
  float* range = nullptr;                      // Unclipped z-depth (optional).
  std::uint8_t* rgb = nullptr;                 // Optional (needs FrameSetup::color).
  std::vector<ObjectPixels>* stats = nullptr;  // Optional, sized to the scene's objects.
};

// The first row at which `pred(s(v))` holds (height if none); pred is monotone in v.
template <class Pred>
int FirstRow(const RenderScratch& sc, double cos_a, int height, Pred pred) {
  int lo = 0, hi = height;
  while (lo < hi) {
    const int mid = lo + (hi - lo) / 2;
    if (pred(cos_a * sc.yc[static_cast<std::size_t>(mid)])) {
      hi = mid;
    } else {
      lo = mid + 1;
    }
  }
  return lo;
}

// Rows at which one of ShadePixel's comparisons flips for this column.
void CollectBreaks(RenderScratch& sc, const ColumnHits& hits, double cos_a, double h, double r_max,
                   int height) {
  sc.breaks.clear();
  sc.breaks.push_back(0);
  sc.breaks.push_back(FirstRow(sc, cos_a, height, [](double s) { return s > 0; }));
  for (const Interval& iv : hits.intervals) {
    sc.breaks.push_back(
        FirstRow(sc, cos_a, height, [&](double s) { return FloorRange(s, h) < iv.r_in; }));
    sc.breaks.push_back(
        FirstRow(sc, cos_a, height, [&](double s) { return h - s * iv.r_in <= iv.height; }));
    sc.breaks.push_back(FirstRow(
        sc, cos_a, height, [&](double s) { return s > 0 && (h - iv.height) / s <= iv.r_out; }));
  }
  sc.breaks.push_back(
      FirstRow(sc, cos_a, height, [&](double s) { return FloorRange(s, h) < hits.r_wall; }));
  sc.breaks.push_back(
      FirstRow(sc, cos_a, height, [&](double s) { return FloorRange(s, h) <= r_max; }));
  std::sort(sc.breaks.begin(), sc.breaks.end());
  sc.breaks.erase(std::unique(sc.breaks.begin(), sc.breaks.end()), sc.breaks.end());
  if (sc.breaks.back() != height) sc.breaks.push_back(height);
}

float RunZ(double num, double cos_a, double yc) {
  return static_cast<float>((num / (cos_a * yc)) * cos_a);
}

// Cuts column u into runs (appended to sc.runs) and adds its object pixels to `stats`.
void ColumnRuns(const FrameSetup& fs, RenderScratch& sc, int u, std::vector<ObjectPixels>* stats) {
  const auto uu = static_cast<std::size_t>(u);
  const double xc = sc.xc[uu];
  const double cos_a = sc.cos_a[uu];
  const double h = fs.cam.height_m;
  const double theta = fs.pose.yaw - std::atan(xc);
  const double r_max = fs.cam.max_depth_m / cos_a + fs.world.frame().resolution_m;
  ColumnHits hits = TraceColumn(fs.world, fs.px, fs.py, std::cos(theta), std::sin(theta), r_max,
                                std::move(sc.intervals));
  CollectBreaks(sc, hits, cos_a, h, r_max, fs.cam.height);
  for (std::size_t k = 0; k + 1 < sc.breaks.size(); ++k) {
    const int v0 = sc.breaks[k], v1 = sc.breaks[k + 1];
    const double yc0 = sc.yc[static_cast<std::size_t>(v0)];
    const PixelHit hit = ShadePixel(hits, cos_a * yc0, h, r_max);
    Run run;
    run.v_end = v1;
    run.instance = hit.instance;
    run.surface = hit.surface;
    run.varying = hit.surface == kFloor || hit.surface == kObjTop;
    run.num = hit.num;
    run.z = static_cast<float>(hit.range * cos_a);
    run.depth = std::clamp(run.z, fs.lo, fs.hi);  // Habitat: np.clip.
    if (fs.color && !run.varying) run.rgb = ConstantColor(run, fs.colors);
    if (stats != nullptr && hit.instance >= 0) {
      // z is monotone along a run: its extremes are at the ends.
      const float z_last =
          run.varying ? RunZ(run.num, cos_a, sc.yc[static_cast<std::size_t>(v1 - 1)]) : run.z;
      (*stats)[static_cast<std::size_t>(hit.instance)].Add(u, v0, v1, std::min(run.z, z_last));
    }
    sc.runs.push_back(run);
  }
  sc.intervals = std::move(hits.intervals);
}

long FloorToLong(double x) {  // static_cast<long>(std::floor(x)) without a libm call.
  const auto t = static_cast<long>(x);
  return static_cast<double>(t) > x ? t - 1 : t;
}

// Colours of the varying runs (floor checker, object tops) for the last depth seen: along an
// image row the depth of a floor or a top barely changes, so the shading is mostly reused.
struct ShadeMemo {
  float z = std::numeric_limits<float>::quiet_NaN();
  std::int32_t key = 0;
  std::array<std::uint8_t, 3> odd{}, even{};

  void Update(float run_z, std::int32_t instance, const std::vector<Rgb>& colors) {
    if (run_z == z && instance == key) return;
    z = run_z;
    key = instance;
    const double shade = ShadeFactor(run_z);
    if (instance == kInstanceFloor) {
      odd = Bytes(kFloorOdd, shade);
      even = Bytes(kFloorEven, shade);
    } else {
      odd = even = Bytes(colors[static_cast<std::size_t>(instance)], shade);
    }
  }
};

// Floor: a faint 0.5 m checker in world coordinates, so that motion and distance read.
[[gnu::always_inline]] inline bool FloorOdd(const Pose2& pose, double cos_yaw, double sin_yaw,
                                            double xc, double z) {
  const double lateral = -xc * z;
  const double wx = pose.x + z * cos_yaw - lateral * sin_yaw;
  const double wy = pose.y + z * sin_yaw + lateral * cos_yaw;
  return ((FloorToLong(wx * 2) + FloorToLong(wy * 2)) & 1) != 0;
}

// Fills the frame row by row from the columns' runs (sc.cursor holds each column's first run).
template <bool WithColor, bool WithRange>
void FillRows(const FrameSetup& fs, RenderScratch& sc, const FrameTargets& t) {
  const auto w = static_cast<std::size_t>(fs.cam.width);
  const auto h = static_cast<std::size_t>(fs.cam.height);
  const double cos_yaw = std::cos(fs.pose.yaw);
  const double sin_yaw = std::sin(fs.pose.yaw);
  ShadeMemo memo;
  for (std::size_t v = 0; v < h; ++v) {
    const double yc = sc.yc[v];
    const int vi = static_cast<int>(v);
    const std::size_t row = v * w;
    for (std::size_t u = 0; u < w; ++u) {
      std::size_t k = sc.cursor[u];
      while (vi >= sc.runs[k].v_end) ++k;
      sc.cursor[u] = k;
      const Run& run = sc.runs[k];
      float z = run.z;
      float depth = run.depth;
      if (run.varying) {
        z = RunZ(run.num, sc.cos_a[u], yc);
        depth = std::clamp(z, fs.lo, fs.hi);
      }
      t.depth[row + u] = depth;
      t.instance[row + u] = run.instance;
      if constexpr (WithRange) t.range[row + u] = z;
      if constexpr (WithColor) {
        const std::array<std::uint8_t, 3>* c = &run.rgb;
        if (run.varying) {
          memo.Update(z, run.instance, fs.colors);
          const bool odd = run.surface == kFloor &&
                           FloorOdd(fs.pose, cos_yaw, sin_yaw, sc.xc[u], static_cast<double>(z));
          c = odd ? &memo.odd : &memo.even;
        }
        std::uint8_t* px = t.rgb + 3 * (row + u);
        px[0] = (*c)[0];
        px[1] = (*c)[1];
        px[2] = (*c)[2];
      }
    }
  }
}

// Renders one frame into the caller's buffers (see FrameTargets).
void RenderFrame(const FrameSetup& fs, const FrameTargets& t) {
  RenderScratch& sc = ThreadScratch();
  const CameraIntrinsics k = MakeIntrinsics(fs.cam);
  const auto w = static_cast<std::size_t>(fs.cam.width);
  const auto h = static_cast<std::size_t>(fs.cam.height);
  sc.yc.resize(h);
  for (std::size_t v = 0; v < h; ++v) sc.yc[v] = (static_cast<double>(v) + 0.5 - k.cy) / k.fy;
  sc.xc.resize(w);
  sc.cos_a.resize(w);
  sc.cursor.resize(w);
  for (std::size_t u = 0; u < w; ++u) {
    sc.xc[u] = (static_cast<double>(u) + 0.5 - k.cx) / k.fx;
    sc.cos_a[u] = 1.0 / std::sqrt(1.0 + sc.xc[u] * sc.xc[u]);
  }
  if (t.stats != nullptr) t.stats->assign(fs.world.scene().objects.size(), ObjectPixels{});
  // Room for typical frames up front, so that steps do not grow these one by one.
  sc.runs.clear();
  sc.runs.reserve(w * 16);
  sc.breaks.reserve(256);
  sc.intervals.reserve(64);
  for (std::size_t u = 0; u < w; ++u) {
    sc.cursor[u] = sc.runs.size();
    ColumnRuns(fs, sc, static_cast<int>(u), t.stats);
  }
  if (t.rgb != nullptr) {
    if (t.range != nullptr) {
      FillRows<true, true>(fs, sc, t);
    } else {
      FillRows<true, false>(fs, sc, t);
    }
  } else if (t.range != nullptr) {
    FillRows<false, true>(fs, sc, t);
  } else {
    FillRows<false, false>(fs, sc, t);
  }
}

FrameSetup MakeSetup(const World& world, const Pose2& pose, const CameraConfig& cam, bool color) {
  const GridFrame& f = world.frame();
  return FrameSetup{world,
                    cam,
                    world.object_colors(),
                    pose,
                    (pose.x - f.origin.x) / f.resolution_m,
                    (pose.y - f.origin.y) / f.resolution_m,
                    static_cast<float>(cam.min_depth_m),
                    static_cast<float>(cam.max_depth_m),
                    color};
}

std::size_t PixelCount(const CameraConfig& cam) {
  return static_cast<std::size_t>(cam.width) * static_cast<std::size_t>(cam.height);
}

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

// ---- detector model

// Detections written into a recycled vector: its slots keep their category and mask capacity.
class DetectionSlots {
 public:
  explicit DetectionSlots(std::vector<Detection> reuse) : out_(std::move(reuse)) {}
  // A cleared slot; it is part of the result once Keep() is called.
  Detection& Next() {
    if (n_ == out_.size()) out_.emplace_back();
    Detection& d = out_[n_];
    std::string category = std::move(d.category);
    std::vector<std::uint8_t> mask = std::move(d.mask);
    auto attributes = std::move(d.attributes);
    d = Detection{};
    d.category = std::move(category);
    d.mask = std::move(mask);
    d.attributes = std::move(attributes);  // Assigning into it reuses its nodes.
    return d;
  }
  void Keep() { ++n_; }
  std::vector<Detection> Take() {
    out_.resize(n_);
    return std::move(out_);
  }

 private:
  std::vector<Detection> out_;
  std::size_t n_ = 0;
};

// A confused category: the j-th of the categories other than `category`, j drawn from u_pick.
const std::string& OtherCategory(const std::vector<std::string>& categories,
                                 const std::string& category, double u_pick) {
  std::size_t j = static_cast<std::size_t>(u_pick * static_cast<double>(categories.size() - 1));
  j = std::min(j, categories.size() - 2);
  const auto others = static_cast<std::size_t>(std::count_if(
      categories.begin(), categories.end(), [&](const std::string& c) { return c != category; }));
  if (others == 0) return category;
  j = std::min(j, others - 1);
  for (const std::string& c : categories) {
    if (c == category) continue;
    if (j == 0) return c;
    --j;
  }
  return category;  // Not reached.
}

// Ground-truth mask of object k inside the detection's box.
void FillMask(Detection& d, const std::int32_t* instance, int w, std::int32_t k) {
  const auto bw = static_cast<std::size_t>(d.x1 - d.x0);
  d.mask.assign(bw * static_cast<std::size_t>(d.y1 - d.y0), 0);
  for (int v = d.y0; v < d.y1; ++v) {
    const std::int32_t* src = instance + static_cast<std::size_t>(v) * static_cast<std::size_t>(w);
    std::uint8_t* dst = d.mask.data() + static_cast<std::size_t>(v - d.y0) * bw;
    for (int u = d.x0; u < d.x1; ++u) dst[u - d.x0] = src[u] == k ? 1 : 0;
  }
}

// False positives: Poisson count, random box, random category, low-ish score.
void AddFalsePositives(const DetectorConfig& cfg, const std::vector<std::string>& categories, int w,
                       int h, Rng& rng, DetectionSlots& out) {
  if (!(cfg.false_positive_rate > 0) || categories.empty()) return;
  const int count = rng.Poisson(cfg.false_positive_rate);
  for (int i = 0; i < count; ++i) {
    const std::size_t pick =
        std::min(categories.size() - 1,
                 static_cast<std::size_t>(rng.Uniform() * static_cast<double>(categories.size())));
    const int bw = std::max(1, static_cast<int>(w * (0.05 + 0.25 * rng.Uniform())));
    const int bh = std::max(1, static_cast<int>(h * (0.05 + 0.25 * rng.Uniform())));
    const int x0 = std::min(w - bw, static_cast<int>(rng.Uniform() * (w - bw + 1)));
    const int y0 = std::min(h - bh, static_cast<int>(rng.Uniform() * (h - bh + 1)));
    const auto score = static_cast<float>(0.3 + 0.4 * rng.Uniform());
    if (score < cfg.min_score) continue;
    Detection& d = out.Next();
    d.category = categories[pick];
    d.attributes.clear();  // A false positive has no object to describe.
    d.x0 = x0;
    d.y0 = y0;
    d.x1 = x0 + bw;
    d.y1 = y0 + bh;
    d.score = score;
    d.mask.assign(static_cast<std::size_t>(bw) * static_cast<std::size_t>(bh), 1);
    out.Keep();
  }
}

// The detector model on a frame's object statistics and instance buffer (w x h).
std::vector<Detection> DetectFrom(const World& world, const std::vector<ObjectPixels>& stats,
                                  const std::int32_t* instance, int w, int h, std::uint64_t seed,
                                  std::vector<Detection> reuse) {
  const DetectorConfig& cfg = world.config().detector;
  const std::vector<std::string>& categories = world.detector_categories();
  Rng rng(seed);
  DetectionSlots out(std::move(reuse));
  for (std::size_t k = 0; k < stats.size(); ++k) {
    const ObjectPixels& s = stats[k];
    if (s.pixels < cfg.min_pixels) continue;
    if (s.min_range > cfg.max_range_m) continue;
    // Draw every random number for every candidate, so that rates do not couple.
    const double u_miss = rng.Uniform();
    const double u_conf = rng.Uniform();
    const double u_pick = rng.Uniform();
    const double u_score = rng.Uniform();
    if (u_miss < cfg.miss_rate) continue;
    // Larger, nearer objects score higher.
    const double area_frac = static_cast<double>(s.pixels) / (static_cast<double>(w) * h);
    const auto score = static_cast<float>(
        std::clamp(0.55 + 0.25 * u_score + 0.2 * std::min(1.0, area_frac * 20.0), 0.0, 1.0));
    if (score < cfg.min_score) continue;
    Detection& d = out.Next();
    const std::string& category = world.scene().objects[k].category;
    d.category = u_conf < cfg.confusion_rate && categories.size() > 1
                     ? OtherCategory(categories, category, u_pick)
                     : category;
    d.attributes = world.scene().objects[k].attributes;  // What an attribute head would report.
    d.x0 = s.x0;
    d.y0 = s.y0;
    d.x1 = s.x1;
    d.y1 = s.y1;
    d.score = score;
    FillMask(d, instance, w, static_cast<std::int32_t>(k));
    out.Keep();
  }
  AddFalsePositives(cfg, categories, w, h, rng, out);
  return out.Take();
}

// This thread's last frame rendered for the detector model: the instance buffer and object
// statistics of one (world, pose, camera). Simulator::Observe leaves it, so that a Detector
// asking about the frame just observed (SeededDetector) does not render it again.
struct LastFrame {
  std::uint64_t world_id = 0;  // 0: none yet.
  Pose2 pose;
  CameraConfig camera;
  std::vector<std::int32_t> instance;
  std::vector<ObjectPixels> stats;
  std::vector<float> depth;  // Scratch for renders that only the detector needs.

  bool Matches(std::uint64_t id, const Pose2& p, const CameraConfig& c) const {
    return world_id == id && pose.x == p.x && pose.y == p.y && pose.yaw == p.yaw &&
           camera.width == c.width && camera.height == c.height && camera.hfov_deg == c.hfov_deg &&
           camera.height_m == c.height_m && camera.min_depth_m == c.min_depth_m &&
           camera.max_depth_m == c.max_depth_m;
  }
  void Set(std::uint64_t id, const Pose2& p, const CameraConfig& c) {
    world_id = id;
    pose = p;
    camera = c;
  }
};

[[gnu::noinline]] LastFrame& ThreadLastFrame() {  // Not inlined: see ThreadScratch.
  thread_local LastFrame last;
  return last;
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
  return Render(pose, camera, color, RenderedFrame{});
}

RenderedFrame World::Render(const Pose2& pose, const CameraConfig& camera, bool color,
                            RenderedFrame reuse) const {
  RenderedFrame frame = std::move(reuse);
  const std::size_t n = PixelCount(camera);
  frame.depth.width = camera.width;
  frame.depth.height = camera.height;
  frame.depth.depth_m.resize(n);
  frame.instance.rows = camera.height;
  frame.instance.cols = camera.width;
  frame.instance.data.resize(n);
  frame.range_m.resize(n);
  frame.rgb.width = color ? camera.width : 0;
  frame.rgb.height = color ? camera.height : 0;
  frame.rgb.channels = 3;
  frame.rgb.pixels.resize(frame.rgb.size_bytes());
  RenderFrame(MakeSetup(*this, pose, camera, color),
              {.depth = frame.depth.depth_m.data(),
               .instance = frame.instance.data.data(),
               .range = frame.range_m.data(),
               .rgb = color ? frame.rgb.pixels.data() : nullptr});
  return frame;
}

Image World::RenderColor(const Pose2& pose, const CameraConfig& camera) const {
  return Render(pose, camera, true).rgb;
}

// ---------------------------------------------------------------- detector

std::vector<Detection> World::Detect(const RenderedFrame& frame, std::uint64_t seed) const {
  const int w = frame.instance.cols, h = frame.instance.rows;
  std::vector<ObjectPixels> stats(scene_->objects.size());
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t p =
          static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
      const std::int32_t id = frame.instance.data[p];
      if (id >= 0) stats[static_cast<std::size_t>(id)].Add(u, v, v + 1, frame.range_m[p]);
    }
  }
  return DetectFrom(*this, stats, frame.instance.data.data(), w, h, seed, {});
}

std::vector<Detection> World::DetectAt(const Pose2& pose, std::uint64_t seed,
                                       std::vector<Detection> reuse) const {
  LastFrame& last = ThreadLastFrame();
  const CameraConfig& camera = config_.camera;
  if (!last.Matches(id_, pose, camera)) {
    const std::size_t n = PixelCount(camera);
    last.world_id = 0;
    last.depth.resize(n);
    last.instance.resize(n);
    RenderFrame(
        MakeSetup(*this, pose, camera, false),
        {.depth = last.depth.data(), .instance = last.instance.data(), .stats = &last.stats});
    last.Set(id_, pose, camera);
  }
  return DetectFrom(*this, last.stats, last.instance.data(), camera.width, camera.height, seed,
                    std::move(reuse));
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

Observation Simulator::Observe() const { return Observe(Observation{}); }

Observation Simulator::Observe(Observation reuse) const {
  Observation obs = std::move(reuse);
  const SimConfig& config = world_->config();
  const CameraConfig& camera = config.camera;
  const std::size_t n = PixelCount(camera);
  obs.step = steps_;
  obs.pose = pose_;
  obs.intrinsics = MakeIntrinsics(camera);
  obs.depth.width = camera.width;
  obs.depth.height = camera.height;
  obs.depth.depth_m.resize(n);
  obs.rgb.width = config.color ? camera.width : 0;
  obs.rgb.height = config.color ? camera.height : 0;
  obs.rgb.channels = 3;
  obs.rgb.pixels.resize(obs.rgb.size_bytes());
  // The instance buffer goes to this thread's last frame, for the detector model here and for
  // a SeededDetector asked about this observation.
  LastFrame& last = ThreadLastFrame();
  last.world_id = 0;
  last.instance.resize(n);
  RenderFrame(MakeSetup(*world_, pose_, camera, config.color),
              {.depth = obs.depth.depth_m.data(),
               .instance = last.instance.data(),
               .rgb = config.color ? obs.rgb.pixels.data() : nullptr,
               .stats = &last.stats});
  last.Set(world_->id_, pose_, camera);
  if (config.detections) {
    obs.detections = world_->DetectAt(pose_, MixSeed(seed_, static_cast<std::uint64_t>(steps_)),
                                      std::move(obs.detections));
  } else {
    obs.detections.clear();
  }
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
