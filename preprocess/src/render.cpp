// Renders for the MLLM: layout (pure geometry) then drawing with OpenCV. See render.hpp.
//
// Frames: every render maps its pixel (u, v) to world by x = x0 + u * s, y = y1 - v * s, with
// s the render's metres per pixel and (x0, y1) the top-left world corner of its view. The base
// picture (plan_png, or the grid drawn as white free / dark wall / grey unknown) is resampled
// into that view: area averaging when shrinking (thin walls stay visible), bilinear when
// enlarging. Pictures are BGR (OpenCV's order) or, for a grey plan, one grey channel until
// something coloured is drawn; colours are written RGB through Rgb().
//
// Cost: pixels dominate (resampling, dimming, PNG encoding, all linear in the render's area);
// the layout is geometry on a few hundred boxes. A room's two renders share one resampling
// when their views agree, crops of a grey plan stay one channel, the plan is decoded on its own
// thread while the jobs lay out their renders, and rooms are drawn and encoded in parallel
// (RenderConfig::threads), each job writing only its own renders.
#include "reasonnavi/preprocess/render.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <future>
#include <map>
#include <mutex>
#include <new>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "image_io_convert.hpp"
#include "reasonnavi/preprocess/image_io.hpp"

namespace reasonnavi::preprocess {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr int kLabelPad = 3;  // Box padding around the text [px].

struct View {
  int width = 0;
  int height = 0;
  double x0 = 0.0;  // World x of the left edge [m].
  double y1 = 0.0;  // World y of the top edge [m].
  double s = 1.0;   // [m/px]

  Affine2 PixelToWorld() const {
    return Affine2{.m00 = s, .m01 = 0.0, .m02 = x0, .m10 = 0.0, .m11 = -s, .m12 = y1};
  }
  Point2 ToPx(Point2 w) const { return {.x = (w.x - x0) / s, .y = (y1 - w.y) / s}; }
};

View MakeView(const Box2& world, int long_side) {
  View view;
  const double wx = std::max(world.max.x - world.min.x, 1e-6);
  const double wy = std::max(world.max.y - world.min.y, 1e-6);
  view.s = std::max(wx, wy) / long_side;
  view.width = std::clamp(static_cast<int>(std::lround(wx / view.s)), 1, long_side);
  view.height = std::clamp(static_cast<int>(std::lround(wy / view.s)), 1, long_side);
  view.x0 = world.min.x;
  view.y1 = world.max.y;
  return view;
}

int ThicknessFor(double font_scale) {
  return std::max(1, static_cast<int>(std::lround(font_scale * 2.0)));
}

cv::Size TextSize(const std::string& text, double font_scale) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, font_scale, ThicknessFor(font_scale), &baseline);
}

// Axis-aligned box of a base picture in world coordinates; nullopt if the transform rotates.
std::optional<Box2> AxisAlignedBounds(const Affine2& a, int width, int height) {
  if (std::abs(a.m01) > 1e-12 || std::abs(a.m10) > 1e-12 || a.m00 == 0.0 || a.m11 == 0.0) {
    return std::nullopt;
  }
  const Point2 p0 = a.Apply({0.0, 0.0});
  const Point2 p1 = a.Apply({static_cast<double>(width), static_cast<double>(height)});
  return Box2{.min = {std::min(p0.x, p1.x), std::min(p0.y, p1.y)},
              .max = {std::max(p0.x, p1.x), std::max(p0.y, p1.y)}};
}

Box2 Union(const Box2& a, const Box2& b) {
  return {.min = {std::min(a.min.x, b.min.x), std::min(a.min.y, b.min.y)},
          .max = {std::max(a.max.x, b.max.x), std::max(a.max.y, b.max.y)}};
}

// World bounds of a room: its polygon, else its cells in the label raster.
std::optional<Box2> RoomBounds(const SiteMap& site, const Room& room) {
  if (!room.polygon.outer.vertices.empty()) return BoundingBox(room.polygon.outer);
  const LabelImage& labels = site.room_labels;
  const GridFrame& frame = site.plan.grid.frame;
  if (labels.rows != frame.rows || labels.cols != frame.cols) return std::nullopt;
  int r0 = labels.rows, r1 = -1, c0 = labels.cols, c1 = -1;
  const auto want = static_cast<std::int32_t>(room.id.value + 1);
  for (int r = 0; r < labels.rows; ++r) {
    for (int c = 0; c < labels.cols; ++c) {
      if (labels.at(r, c) != want) continue;
      r0 = std::min(r0, r);
      r1 = std::max(r1, r);
      c0 = std::min(c0, c);
      c1 = std::max(c1, c);
    }
  }
  if (r1 < 0) return std::nullopt;
  const Point2 a = frame.ImageToWorld({static_cast<double>(c0), static_cast<double>(r1 + 1)});
  const Point2 b = frame.ImageToWorld({static_cast<double>(c1 + 1), static_cast<double>(r0)});
  return Box2{.min = a, .max = b};
}

// Bounds of everything the overview shows: the plan picture (if axis-aligned) and the grid.
Box2 MapBounds(const SiteMap& site, const std::optional<Box2>& plan_bounds) {
  Box2 b = site.plan.grid.frame.WorldBounds();
  if (plan_bounds) b = Union(b, *plan_bounds);
  return b;
}

bool Inside(const PixelBox& b, int width, int height) {
  return b.u0 >= 0.0 && b.v0 >= 0.0 && b.u1 <= width && b.v1 <= height;
}

// Boxes already taken (node markers, placed labels), bucketed for fast overlap queries.
class Obstacles {
 public:
  Obstacles(int width, int height)
      : cols_(width / kBucket + 1),
        rows_(height / kBucket + 1),
        buckets_(static_cast<std::size_t>(cols_) * static_cast<std::size_t>(rows_)) {}

  void Add(const PixelBox& box) {
    boxes_.push_back(box);
    ForBuckets(box, [&](std::vector<int>& bucket) {
      bucket.push_back(static_cast<int>(boxes_.size()) - 1);
      return false;
    });
  }
  bool Hits(const PixelBox& box) {
    return ForBuckets(box, [&](std::vector<int>& bucket) {
      for (int i : bucket) {
        if (box.Intersects(boxes_[static_cast<std::size_t>(i)])) return true;
      }
      return false;
    });
  }

 private:
  static constexpr int kBucket = 32;
  template <typename F>
  bool ForBuckets(const PixelBox& box, F&& f) {
    const int c0 = std::clamp(static_cast<int>(std::floor(box.u0 / kBucket)), 0, cols_ - 1);
    const int c1 = std::clamp(static_cast<int>(std::floor(box.u1 / kBucket)), 0, cols_ - 1);
    const int r0 = std::clamp(static_cast<int>(std::floor(box.v0 / kBucket)), 0, rows_ - 1);
    const int r1 = std::clamp(static_cast<int>(std::floor(box.v1 / kBucket)), 0, rows_ - 1);
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) {
        if (f(buckets_[static_cast<std::size_t>(r) * static_cast<std::size_t>(cols_) +
                       static_cast<std::size_t>(c)])) {
          return true;
        }
      }
    }
    return false;
  }
  int cols_;
  int rows_;
  std::vector<std::vector<int>> buckets_;
  std::vector<PixelBox> boxes_;
};

// Greedy label placement: candidate positions around the anchor, ring by ring; the first box
// that stays inside the image and meets no obstacle wins. Obstacles are node markers and
// already placed labels. Returns false when no candidate fits.
bool PlaceLabel(LabelLayout& label, double w, double h, double clearance, Obstacles& obstacles,
                int width, int height, bool allow_centre, int max_leader_ring) {
  const Point2 a = label.anchor_px;
  auto try_box = [&](double cu, double cv, bool leader) {
    const PixelBox box{.u0 = std::round(cu - w / 2),
                       .v0 = std::round(cv - h / 2),
                       .u1 = std::round(cu - w / 2) + w,
                       .v1 = std::round(cv - h / 2) + h};
    if (!Inside(box, width, height) || obstacles.Hits(box)) return false;
    label.box = box;
    label.leader = leader;
    obstacles.Add(box);
    return true;
  };
  if (allow_centre && try_box(a.x, a.y, false)) return true;
  // Ring 0: touching the anchor's clearance; 8 directions, right first (reads naturally).
  static constexpr std::array<std::array<double, 2>, 8> kRing0 = {
      {{1, 0}, {0, -1}, {-1, 0}, {0, 1}, {1, -1}, {-1, -1}, {-1, 1}, {1, 1}}};
  for (const auto& d : kRing0) {
    if (try_box(a.x + d[0] * (clearance + w / 2), a.y + d[1] * (clearance + h / 2), false)) {
      return true;
    }
  }
  // Farther rings with a leader line, 16 directions each.
  for (int ring = 1; ring <= max_leader_ring; ++ring) {
    const double extra = ring * 0.9 * h;
    for (int k = 0; k < 16; ++k) {
      const double t = k * (2.0 * 3.14159265358979323846 / 16.0);
      const double du = std::cos(t);
      const double dv = -std::sin(t);
      if (try_box(a.x + du * (clearance + extra + w / 2), a.y + dv * (clearance + extra + h / 2),
                  true)) {
        return true;
      }
    }
  }
  return false;
}

PixelBox MarkerBox(Point2 c, double r) {
  return {.u0 = c.x - r - 1, .v0 = c.y - r - 1, .u1 = c.x + r + 1, .v1 = c.y + r + 1};
}

// Obstacles for the overview's room numbers: the plan's own text (CAD room names) stays
// readable. A label's position may be its insertion point or its centre, so both readings are
// blocked.
Obstacles PlanTextObstacles(const SiteMap& site, const View& view) {
  Obstacles obstacles(view.width, view.height);
  for (const TextLabel& t : site.plan.labels) {
    const double h_px = std::max(t.height_m, 0.1) / view.s;
    const double w_px = 0.75 * h_px * static_cast<double>(t.text.size());
    const Point2 p = view.ToPx(t.position);
    obstacles.Add({.u0 = p.x - w_px / 2, .v0 = p.y - h_px, .u1 = p.x + w_px, .v1 = p.y + h_px});
  }
  return obstacles;
}

// `layout` with a number label per room, or the room listed as unlabelled.
RenderLayout LayoutRoomsOverview(const SiteMap& site, const View& view, const RenderConfig& config,
                                 RenderLayout layout) {
  // Room numbers: a bit larger than the minimum (they are the key of stage 1).
  layout.font_scale = FontScaleForCapHeight(std::max(config.min_glyph_px, 16));
  layout.cap_height_px = CapHeightPx(layout.font_scale);
  Obstacles obstacles = PlanTextObstacles(site, view);
  for (const Room& r : site.rooms) {
    LabelLayout label{.text = std::to_string(r.number), .anchor_px = view.ToPx(r.label_point)};
    const cv::Size size = TextSize(label.text, layout.font_scale);
    const double w = size.width + 2 * kLabelPad + 2;
    const double h = layout.cap_height_px + 2 * kLabelPad + 2;
    if (PlaceLabel(label, w, h, 2.0, obstacles, view.width, view.height, true, 6)) {
      layout.labels.push_back(label);
    } else {
      layout.unlabelled.push_back(r.number);
    }
  }
  return layout;
}

// Label order for node markers: first one node per coarse cell of `coarse` px, so that when a
// room is too dense for every label the numbered ones are spread over the whole room; then the
// rest in node order.
std::vector<std::size_t> SpreadLabelOrder(const std::vector<Point2>& markers_px, double coarse) {
  std::vector<std::size_t> order;
  std::vector<bool> queued(markers_px.size(), false);
  std::vector<std::pair<long, long>> seen;
  for (std::size_t i = 0; i < markers_px.size(); ++i) {
    const std::pair<long, long> key{static_cast<long>(markers_px[i].x / coarse),
                                    static_cast<long>(markers_px[i].y / coarse)};
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) continue;
    seen.push_back(key);
    order.push_back(i);
    queued[i] = true;
  }
  for (std::size_t i = 0; i < markers_px.size(); ++i) {
    if (!queued[i]) order.push_back(i);
  }
  return order;
}

// `layout` with a marker per node of `room` (all are obstacles), then labels in spread order;
// the labels are listed in node order.
RenderLayout LayoutRoomNodes(const SiteMap& site, const Room& room, const View& view,
                             RenderLayout layout) {
  Obstacles obstacles(view.width, view.height);
  const double px_per_m = 1.0 / view.s;
  layout.marker_radius_px = std::clamp(0.08 * px_per_m, 4.0, 7.0);
  std::vector<const NavNode*> nodes;
  for (const NavNode& n : site.nodes) {
    if (n.room == room.id) nodes.push_back(&n);
  }
  for (const NavNode* n : nodes) {
    const Point2 c = view.ToPx(n->position);
    layout.markers_px.push_back(c);
    obstacles.Add(MarkerBox(c, layout.marker_radius_px));
  }
  // Coarse cells about two labels wide. Leaders stay short (two rings) so a label sits near
  // its node.
  const double h = layout.cap_height_px + 2 * kLabelPad + 2;
  const double coarse = 2.5 * (TextSize("000", layout.font_scale).width + 2 * kLabelPad + 2);
  std::vector<std::optional<LabelLayout>> placed(nodes.size());
  for (const std::size_t i : SpreadLabelOrder(layout.markers_px, coarse)) {
    LabelLayout label{.text = std::to_string(nodes[i]->number), .anchor_px = layout.markers_px[i]};
    const cv::Size size = TextSize(label.text, layout.font_scale);
    const double w = size.width + 2 * kLabelPad + 2;
    if (PlaceLabel(label, w, h, layout.marker_radius_px + 2.0, obstacles, view.width, view.height,
                   false, 2)) {
      placed[i] = label;
    }
  }
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (placed[i]) {
      layout.labels.push_back(*placed[i]);
    } else {
      layout.unlabelled.push_back(nodes[i]->number);
    }
  }
  return layout;
}

// Layout of a view of given long side; `kind` decides what is labelled.
RenderLayout LayoutInView(const SiteMap& site, RenderKind kind, const Room* room, const View& view,
                          const RenderConfig& config) {
  RenderLayout layout;
  layout.kind = kind;
  layout.room = room != nullptr ? room->id : RoomId{};
  layout.width = view.width;
  layout.height = view.height;
  layout.pixel_to_world = view.PixelToWorld();
  layout.font_scale = FontScaleForCapHeight(config.min_glyph_px);
  layout.cap_height_px = CapHeightPx(layout.font_scale);
  if (kind == RenderKind::kRoomCrop) return layout;
  if (kind == RenderKind::kRoomsOverview) {
    return LayoutRoomsOverview(site, view, config, std::move(layout));
  }
  return LayoutRoomNodes(site, *room, view, std::move(layout));
}

// Colours are written as RGB; images are BGR (OpenCV's order, what the PNG encoder takes).
cv::Scalar Rgb(int r, int g, int b) { return cv::Scalar(b, g, r); }

// Pastel colour of room k in BGR, deterministic (golden-angle hues).
cv::Vec3b RoomTint(std::int64_t k) {
  const double hue = std::fmod(static_cast<double>(k) * 137.508, 360.0);
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue / 2.0, 90, 255));
  cv::Mat bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  return bgr.at<cv::Vec3b>(0, 0);
}

// The base picture and its pixel-to-world transform. One grey channel when every pixel of the
// plan is grey (scans, ROS and IPA maps, the grid itself), else BGR. Resampling one channel
// gives the same values as resampling three equal ones, in a third of the time, and a crop of
// a grey base is encoded as a grey PNG (same pixels, a third of the data).
struct Base {
  cv::Mat img;  // CV_8UC1 or CV_8UC3 (BGR).
  Affine2 pixel_to_world;
};

// The single channel of a three-channel picture if its channels are equal everywhere, else an
// empty Mat.
cv::Mat GreyIfGrey(const cv::Mat& rgb) {
  cv::Mat grey(rgb.rows, rgb.cols, CV_8UC1);
  for (int r = 0; r < rgb.rows; ++r) {
    const auto* p = rgb.ptr<std::uint8_t>(r);
    auto* g = grey.ptr<std::uint8_t>(r);
    std::uint8_t differs = 0;
    for (int c = 0; c < rgb.cols; ++c) {
      const std::ptrdiff_t i = 3 * static_cast<std::ptrdiff_t>(c);
      const std::uint8_t v = p[i];
      differs |= static_cast<std::uint8_t>((v ^ p[i + 1]) | (v ^ p[i + 2]));
      g[c] = v;
    }
    if (differs != 0) return {};
  }
  return grey;
}

Result<Base> MakeBase(const SiteMap& site) {
  const FloorPlan& plan = site.plan;
  if (!plan.plan_png.empty()) {
    auto decoded = internal::DecodeImageMat(plan.plan_png);
    if (!decoded.has_value()) return WithContext(decoded.error(), "render: decoding plan_png");
    cv::Mat& m = *decoded;
    if (AxisAlignedBounds(plan.plan_pixel_to_world, m.cols, m.rows)) {
      Base base{.img = {}, .pixel_to_world = plan.plan_pixel_to_world};
      if (m.channels() == 1) {
        base.img = m;
        return base;
      }
      cv::Mat bgr = m;
      if (m.channels() == 4) cv::cvtColor(m, bgr, cv::COLOR_BGRA2BGR);
      base.img = GreyIfGrey(bgr);  // R = G = B does not depend on the channel order.
      if (base.img.empty()) base.img = bgr;
      return base;
    }
    // A rotated plan picture: fall back to the grid (documented in render.hpp via plan use).
  }
  const GridFrame& f = plan.grid.frame;
  Base base{.img = cv::Mat(f.rows, f.cols, CV_8UC1), .pixel_to_world = f.ImageToWorldTransform()};
  for (int r = 0; r < f.rows; ++r) {
    auto* row = base.img.ptr<std::uint8_t>(r);
    for (int c = 0; c < f.cols; ++c) {
      switch (plan.grid.at({r, c})) {
        case CellState::kFree:
          row[c] = 255;
          break;
        case CellState::kOccupied:
          row[c] = 40;
          break;
        case CellState::kUnknown:
          row[c] = 190;
          break;
      }
    }
  }
  return base;
}

// Resamples `src` (with pixel->world `a`) into `view`. Precondition: `a` axis-aligned.
// Only the part of `src` under the view is touched (crops of a big map stay cheap).
cv::Mat Resample(const cv::Mat& src, const Affine2& a_full, const View& view, int interpolation,
                 const cv::Scalar& border) {
  // Source pixel rectangle under the view, with a margin for interpolation.
  const Affine2 inv = a_full.Inverse();
  const Point2 p0 = inv.Apply({view.x0, view.y1});
  const Point2 p1 = inv.Apply({view.x0 + view.width * view.s, view.y1 - view.height * view.s});
  const int u0 = std::clamp(static_cast<int>(std::floor(std::min(p0.x, p1.x))) - 2, 0, src.cols);
  const int u1 = std::clamp(static_cast<int>(std::ceil(std::max(p0.x, p1.x))) + 2, 0, src.cols);
  const int v0 = std::clamp(static_cast<int>(std::floor(std::min(p0.y, p1.y))) - 2, 0, src.rows);
  const int v1 = std::clamp(static_cast<int>(std::ceil(std::max(p0.y, p1.y))) + 2, 0, src.rows);
  if (u1 <= u0 || v1 <= v0) {
    return cv::Mat(view.height, view.width, src.type(), border);
  }
  cv::Mat source = src(cv::Rect(u0, v0, u1 - u0, v1 - v0));
  // Pixel->world of the ROI: shift the origin by (u0, v0).
  Affine2 a = a_full;
  a.m02 += a.m00 * u0 + a.m01 * v0;
  a.m12 += a.m10 * u0 + a.m11 * v0;
  double m00 = a.m00, m11 = a.m11;
  const double shrink = view.s / std::abs(a.m00);  // src px per out px.
  if (interpolation != cv::INTER_NEAREST && shrink > 1.0) {
    const int w = std::max(1, static_cast<int>(std::lround(source.cols / shrink)));
    const int h = std::max(1, static_cast<int>(std::lround(source.rows / shrink)));
    cv::Mat smaller;
    cv::resize(source, smaller, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    m00 *= static_cast<double>(source.cols) / w;
    m11 *= static_cast<double>(source.rows) / h;
    source = smaller;
  }
  // out (u, v) -> world -> src: u_s = (x0 + u s - m02) / m00, v_s = (y1 - v s - m12) / m11.
  cv::Mat map(2, 3, CV_64F);
  map.at<double>(0, 0) = view.s / m00;
  map.at<double>(0, 1) = 0.0;
  map.at<double>(0, 2) = (view.x0 - a.m02) / m00;
  map.at<double>(1, 0) = 0.0;
  map.at<double>(1, 1) = -view.s / m11;
  map.at<double>(1, 2) = (view.y1 - a.m12) / m11;
  // Pixel centres: OpenCV maps centre-to-centre, our transforms are corner-based.
  map.at<double>(0, 2) += 0.5 * map.at<double>(0, 0) - 0.5;
  map.at<double>(1, 2) += 0.5 * map.at<double>(1, 1) - 0.5;
  cv::Mat out;
  cv::warpAffine(source, out, map, cv::Size(view.width, view.height),
                 interpolation | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT, border);
  return out;
}

// The base picture under `view` (grey or BGR, as the base).
cv::Mat BaseInView(const Base& base, const View& view) {
  return Resample(base.img, base.pixel_to_world, view, cv::INTER_LINEAR, cv::Scalar::all(190));
}

// `img` as BGR: a grey picture gets its channel replicated (the same pixels in colour).
cv::Mat ToBgr(const cv::Mat& img) {
  if (img.channels() == 3) return img;
  cv::Mat bgr;
  cv::cvtColor(img, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

std::vector<cv::Point> ToPoly(const Polygon2& poly, const View& view) {
  std::vector<cv::Point> pts;
  pts.reserve(poly.vertices.size());
  for (const Point2& p : poly.vertices) {
    const Point2 q = view.ToPx(p);
    pts.emplace_back(static_cast<int>(std::lround(q.x)), static_cast<int>(std::lround(q.y)));
  }
  return pts;
}

void DrawRoomOutline(cv::Mat& img, const Room& room, const View& view, const cv::Scalar& edge,
                     const cv::Scalar& fill, int width) {
  std::vector<std::vector<cv::Point>> rings{ToPoly(room.polygon.outer, view)};
  for (const Polygon2& hole : room.polygon.holes) rings.push_back(ToPoly(hole, view));
  cv::polylines(img, rings, true, edge, width + 2, cv::LINE_AA);
  cv::polylines(img, rings, true, fill, width, cv::LINE_AA);
}

void DrawLabel(cv::Mat& img, const LabelLayout& label, double font_scale, int cap_height,
               const cv::Scalar& box_fill) {
  const cv::Point a(static_cast<int>(std::lround(label.anchor_px.x)),
                    static_cast<int>(std::lround(label.anchor_px.y)));
  const int u0 = static_cast<int>(label.box.u0);
  const int v0 = static_cast<int>(label.box.v0);
  const int u1 = static_cast<int>(label.box.u1) - 1;
  const int v1 = static_cast<int>(label.box.v1) - 1;
  if (label.leader) {
    const cv::Point near(std::clamp(a.x, u0, u1), std::clamp(a.y, v0, v1));
    cv::line(img, a, near, Rgb(20, 20, 20), 2, cv::LINE_AA);
  }
  cv::rectangle(img, cv::Point(u0, v0), cv::Point(u1, v1), box_fill, cv::FILLED);
  cv::rectangle(img, cv::Point(u0, v0), cv::Point(u1, v1), Rgb(0, 0, 0), 1);
  const cv::Size size = TextSize(label.text, font_scale);
  const int box_w = u1 - u0 + 1;
  const int tx = u0 + (box_w - size.width) / 2;
  const int ty = v0 + 1 + kLabelPad + cap_height;
  cv::putText(img, label.text, cv::Point(tx, ty), kFont, font_scale, Rgb(0, 0, 0),
              ThicknessFor(font_scale), cv::LINE_AA);
}

// Per-room mask of the label raster resampled into `view` (255 inside the room). Reads only
// the grid cells under the view.
cv::Mat RoomMaskInView(const SiteMap& site, const Room& room, const View& view) {
  const LabelImage& labels = site.room_labels;
  const GridFrame& f = site.plan.grid.frame;
  if (labels.rows != f.rows || labels.cols != f.cols || labels.data.empty()) return {};
  const Point2 tl = f.WorldToImage({view.x0, view.y1});
  const Point2 br = f.WorldToImage({view.x0 + view.width * view.s, view.y1 - view.height * view.s});
  const int c0 = std::clamp(static_cast<int>(std::floor(tl.x)) - 2, 0, f.cols);
  const int c1 = std::clamp(static_cast<int>(std::ceil(br.x)) + 2, 0, f.cols);
  const int r0 = std::clamp(static_cast<int>(std::floor(tl.y)) - 2, 0, f.rows);
  const int r1 = std::clamp(static_cast<int>(std::ceil(br.y)) + 2, 0, f.rows);
  if (c1 <= c0 || r1 <= r0) return cv::Mat(view.height, view.width, CV_8U, cv::Scalar(0));
  cv::Mat mask(r1 - r0, c1 - c0, CV_8U);
  const auto want = static_cast<std::int32_t>(room.id.value + 1);
  for (int r = r0; r < r1; ++r) {
    auto* row = mask.ptr<std::uint8_t>(r - r0);
    const std::int32_t* lab =
        &labels.data[static_cast<std::size_t>(r) * static_cast<std::size_t>(f.cols)];
    for (int c = c0; c < c1; ++c) row[c - c0] = lab[c] == want ? 255 : 0;
  }
  Affine2 a = f.ImageToWorldTransform();
  a.m02 += a.m00 * c0;
  a.m12 += a.m11 * r0;
  return Resample(mask, a, view, cv::INTER_NEAREST, cv::Scalar(0));
}

Result<View> ViewFor(const SiteMap& site, RenderKind kind, const Room* room, int long_side,
                     const RenderConfig& config, const std::optional<Box2>& plan_bounds) {
  const Box2 map = MapBounds(site, plan_bounds);
  if (kind == RenderKind::kRoomsOverview) return MakeView(map, long_side);
  auto bounds = RoomBounds(site, *room);
  if (!bounds) {
    return MakeError(ErrorCode::kFailedPrecondition, "render: room ", room->number,
                     " has neither a polygon nor cells");
  }
  Box2 b{.min = {bounds->min.x - config.crop_margin_m, bounds->min.y - config.crop_margin_m},
         .max = {bounds->max.x + config.crop_margin_m, bounds->max.y + config.crop_margin_m}};
  b.min.x = std::max(b.min.x, map.min.x);
  b.min.y = std::max(b.min.y, map.min.y);
  b.max.x = std::min(b.max.x, map.max.x);
  b.max.y = std::min(b.max.y, map.max.y);
  return MakeView(b, long_side);
}

Result<const Room*> FindRoom(const SiteMap& site, RoomId id) {
  // Rooms are stored in id order (RoomGraph): try the direct index before searching.
  if (id.valid() && id.value < static_cast<std::int64_t>(site.rooms.size()) &&
      site.rooms[static_cast<std::size_t>(id.value)].id == id) {
    return &site.rooms[static_cast<std::size_t>(id.value)];
  }
  for (const Room& r : site.rooms) {
    if (r.id == id) return &r;
  }
  return MakeError(ErrorCode::kInvalidArgument, "render: room id ", id.value,
                   " is not in the site's ", site.rooms.size(), " rooms");
}

std::optional<Box2> PlanBounds(const SiteMap& site) {
  if (site.plan.plan_png.empty()) return std::nullopt;
  auto header = ProbeImageHeader(site.plan.plan_png);
  if (!header.has_value() || header->width <= 0) return std::nullopt;
  return AxisAlignedBounds(site.plan.plan_pixel_to_world, static_cast<int>(header->width),
                           static_cast<int>(header->height));
}

struct Laid {
  RenderLayout layout;
  View view;
};

// Layout of one render; `config` and the grid already validated, `plan_bounds` from PlanBounds.
Result<Laid> LayoutChecked(const SiteMap& site, RenderKind kind, RoomId room_id,
                           const RenderConfig& config, const std::optional<Box2>& plan_bounds) {
  const Room* room = nullptr;
  if (kind != RenderKind::kRoomsOverview) {
    RN_ASSIGN_OR_RETURN(room, FindRoom(site, room_id));
  }
  const int first =
      kind == RenderKind::kRoomsOverview ? config.overview_long_side_px : config.crop_long_side_px;
  RN_ASSIGN_OR_RETURN(View view, ViewFor(site, kind, room, first, config, plan_bounds));
  Laid best{.layout = LayoutInView(site, kind, room, view, config), .view = view};
  // Too dense for every label: enlarge in steps up to the hard limit, keep the best.
  int side = first;
  while (!best.layout.unlabelled.empty() && side < config.max_long_side_px) {
    side = std::min(config.max_long_side_px, static_cast<int>(side * 1.15) + 1);
    RN_ASSIGN_OR_RETURN(View bigger, ViewFor(site, kind, room, side, config, plan_bounds));
    RenderLayout candidate = LayoutInView(site, kind, room, bigger, config);
    if (candidate.unlabelled.size() < best.layout.unlabelled.size()) {
      best = {.layout = std::move(candidate), .view = bigger};
    }
  }
  return best;
}

bool SameView(const View& a, const View& b) {
  return a.width == b.width && a.height == b.height && a.x0 == b.x0 && a.y1 == b.y1 && a.s == b.s;
}

Result<Render> Finish(const RenderLayout& layout, const cv::Mat& img) {
  Render render{.kind = layout.kind,
                .room = layout.room,
                .width = img.cols,
                .height = img.rows,
                .pixel_to_world = layout.pixel_to_world,
                .png = {}};
  RN_ASSIGN_OR_RETURN(render.png, internal::EncodePngMat(img));
  return render;
}

// Room tints, white boundaries and room numbers over the BGR picture `img` of the overview.
void PaintOverview(cv::Mat& img, const SiteMap& site, const RenderLayout& layout,
                   const View& view) {
  // Tint rooms so that white boundaries stand out on a white plan.
  const LabelImage& labels = site.room_labels;
  const GridFrame& f = site.plan.grid.frame;
  if (labels.rows == f.rows && labels.cols == f.cols && !labels.data.empty()) {
    // Nearest-neighbour resampling only copies values, so the int32 labels go through OpenCV
    // as 32-bit floats (the same bits; warpAffine has no int32 path), without a copy.
    const cv::Mat labels32(f.rows, f.cols, CV_32FC1, const_cast<std::int32_t*>(labels.data.data()));
    const cv::Mat in_view =
        Resample(labels32, f.ImageToWorldTransform(), view, cv::INTER_NEAREST, cv::Scalar(0));
    std::vector<cv::Vec3b> tints(site.rooms.size() + 1);
    for (std::size_t k = 0; k < site.rooms.size(); ++k) {
      tints[k + 1] = RoomTint(static_cast<std::int64_t>(k));
    }
    for (int r = 0; r < img.rows; ++r) {
      auto* px = img.ptr<cv::Vec3b>(r);
      const float* bits = in_view.ptr<float>(r);
      for (int c = 0; c < img.cols; ++c) {
        const auto label = std::bit_cast<std::int32_t>(bits[c]);
        if (label <= 0 || static_cast<std::size_t>(label) >= tints.size()) continue;
        const cv::Vec3b t = tints[static_cast<std::size_t>(label)];
        for (int ch = 0; ch < 3; ++ch) {
          px[c][ch] = static_cast<std::uint8_t>((px[c][ch] * t[ch]) / 255);
        }
      }
    }
  }
  for (const Room& room : site.rooms) {
    if (room.polygon.outer.vertices.size() >= 2) {
      DrawRoomOutline(img, room, view, Rgb(60, 60, 60), Rgb(255, 255, 255), 2);
    }
  }
  for (LabelLayout label : layout.labels) {
    // A room number just beside its label point needs no leader (it is inside the room and
    // a line would only strike through the plan's own text).
    const double cu = (label.box.u0 + label.box.u1) / 2;
    const double cv = (label.box.v0 + label.box.v1) / 2;
    if (std::hypot(cu - label.anchor_px.x, cv - label.anchor_px.y) <
        3.0 * (label.box.v1 - label.box.v0)) {
      label.leader = false;
    }
    DrawLabel(img, label, layout.font_scale, layout.cap_height_px, Rgb(255, 255, 255));
  }
}

// Dims what lies outside the room (v -> v / 2 + 64 in every channel) so that its extent is
// obvious. Works on grey or BGR pictures alike (the same values either way).
void DimOutsideRoom(cv::Mat& img, const SiteMap& site, const Room& room, const View& view) {
  const cv::Mat mask = RoomMaskInView(site, room, view);
  if (mask.empty()) return;
  const int channels = img.channels();
  for (int r = 0; r < img.rows; ++r) {
    auto* px = img.ptr<std::uint8_t>(r);
    const auto* m = mask.ptr<std::uint8_t>(r);
    for (int c = 0; c < img.cols; ++c) {
      if (m[c] != 0) continue;
      for (int ch = 0; ch < channels; ++ch) {
        std::uint8_t& v = px[c * channels + ch];
        v = static_cast<std::uint8_t>(v / 2 + 64);
      }
    }
  }
}

// The room's outline and numbered nodes over the BGR crop `img` (already dimmed outside).
void PaintNodes(cv::Mat& img, const SiteMap& site, const Room& room, const RenderLayout& layout,
                const View& view) {
  if (room.polygon.outer.vertices.size() >= 2) {
    DrawRoomOutline(img, room, view, Rgb(255, 255, 255), Rgb(30, 30, 30), 1);
  }
  // Leaders first so boxes and markers sit on top of them.
  for (const LabelLayout& label : layout.labels) {
    if (!label.leader) continue;
    const cv::Point a(static_cast<int>(std::lround(label.anchor_px.x)),
                      static_cast<int>(std::lround(label.anchor_px.y)));
    const cv::Point near(
        std::clamp(a.x, static_cast<int>(label.box.u0), static_cast<int>(label.box.u1) - 1),
        std::clamp(a.y, static_cast<int>(label.box.v0), static_cast<int>(label.box.v1) - 1));
    cv::line(img, a, near, Rgb(20, 20, 20), 2, cv::LINE_AA);
  }
  const int radius = static_cast<int>(std::lround(layout.marker_radius_px));
  std::vector<int> unlabelled = layout.unlabelled;
  std::sort(unlabelled.begin(), unlabelled.end());
  std::vector<bool> numbered;
  numbered.reserve(layout.markers_px.size());
  for (const NavNode& n : site.nodes) {
    if (n.room != layout.room) continue;
    numbered.push_back(!std::binary_search(unlabelled.begin(), unlabelled.end(), n.number));
  }
  for (std::size_t i = 0; i < layout.markers_px.size(); ++i) {
    const Point2 c = layout.markers_px[i];
    const cv::Point p(static_cast<int>(std::lround(c.x)), static_cast<int>(std::lround(c.y)));
    if (i < numbered.size() && !numbered[i]) {  // No room for its number: a small grey dot.
      cv::circle(img, p, std::max(2, radius / 2), Rgb(110, 110, 110), cv::FILLED, cv::LINE_AA);
      continue;
    }
    cv::circle(img, p, radius, Rgb(255, 140, 0), cv::FILLED, cv::LINE_AA);
    cv::circle(img, p, radius, Rgb(0, 0, 0), 1, cv::LINE_AA);
  }
  for (LabelLayout label : layout.labels) {
    label.leader = false;  // Already drawn.
    DrawLabel(img, label, layout.font_scale, layout.cap_height_px, Rgb(255, 255, 210));
  }
}

// What RenderForMllm shares between its jobs (read-only while they run).
struct RenderJobs {
  const SiteMap& site;
  const RenderConfig& config;
  // Decoded on its own thread while the jobs lay out their renders; get() waits for it.
  std::shared_future<Result<Base>> base;
  const std::optional<Box2> plan_bounds;
};

// The base picture, once decoded. Errors: those of MakeBase (also rethrows its exceptions).
Result<const Base*> BaseOf(const RenderJobs& jobs) {
  const Result<Base>& base = jobs.base.get();
  if (!base.has_value()) return base.error();
  return &*base;
}

Result<Render> RenderOverview(const RenderJobs& jobs) {
  RN_ASSIGN_OR_RETURN(Laid laid, LayoutChecked(jobs.site, RenderKind::kRoomsOverview, RoomId{},
                                               jobs.config, jobs.plan_bounds));
  RN_ASSIGN_OR_RETURN(const Base* base, BaseOf(jobs));
  cv::Mat img = ToBgr(BaseInView(*base, laid.view));
  PaintOverview(img, jobs.site, laid.layout, laid.view);
  return Finish(laid.layout, img);
}

// The room's kRoomCrop and kRoomNodes renders. When both have the same view (the usual case:
// the node labels fit without enlarging), the base is resampled once.
Status RenderRoom(const RenderJobs& jobs, const Room& room, Render& crop_out, Render& nodes_out) {
  RN_ASSIGN_OR_RETURN(Laid crop, LayoutChecked(jobs.site, RenderKind::kRoomCrop, room.id,
                                               jobs.config, jobs.plan_bounds));
  RN_ASSIGN_OR_RETURN(Laid nodes, LayoutChecked(jobs.site, RenderKind::kRoomNodes, room.id,
                                                jobs.config, jobs.plan_bounds));
  RN_ASSIGN_OR_RETURN(const Base* base, BaseOf(jobs));
  cv::Mat picture = BaseInView(*base, crop.view);
  RN_ASSIGN_OR_RETURN(crop_out, Finish(crop.layout, picture));
  // The crop's picture is not needed any more once encoded: the node render is drawn into it,
  // dimmed while it may still be one grey channel.
  cv::Mat img = SameView(crop.view, nodes.view) ? picture : BaseInView(*base, nodes.view);
  DimOutsideRoom(img, jobs.site, room, nodes.view);
  img = ToBgr(img);
  PaintNodes(img, jobs.site, room, nodes.layout, nodes.view);
  RN_ASSIGN_OR_RETURN(nodes_out, Finish(nodes.layout, img));
  return OkStatus();
}

// Runs body(i) once for every i in [0, n), on up to `threads` threads including the caller's.
// `body` must not throw. Which thread runs which index varies; the caller makes each index
// write only its own results, so the outcome does not depend on it.
template <typename Body>
void ParallelFor(std::size_t n, int threads, const Body& body) {
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i = next.fetch_add(1); i < n; i = next.fetch_add(1)) body(i);
  };
  std::vector<std::thread> pool;
  const std::size_t extra = std::min(n, static_cast<std::size_t>(std::max(threads, 1))) - 1;
  for (std::size_t t = 0; t < extra; ++t) {
    try {
      pool.emplace_back(work);
    } catch (const std::system_error&) {
      break;  // No more threads available: the others (and the caller) do the work.
    }
  }
  work();
  for (std::thread& t : pool) t.join();
}

}  // namespace

Status Validate(const RenderConfig& config) {
  auto size_ok = [](int v) { return v >= 64 && v <= 4096; };
  if (!size_ok(config.max_long_side_px)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "render: max_long_side_px must be in 64..4096, got ", config.max_long_side_px);
  }
  if (!size_ok(config.overview_long_side_px) ||
      config.overview_long_side_px > config.max_long_side_px) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "render: overview_long_side_px must be in 64..max_long_side_px (",
                     config.max_long_side_px, "), got ", config.overview_long_side_px);
  }
  if (!size_ok(config.crop_long_side_px) || config.crop_long_side_px > config.max_long_side_px) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "render: crop_long_side_px must be in 64..max_long_side_px (",
                     config.max_long_side_px, "), got ", config.crop_long_side_px);
  }
  if (config.min_glyph_px < 8 || config.min_glyph_px > 64) {
    return MakeError(ErrorCode::kInvalidArgument, "render: min_glyph_px must be in 8..64, got ",
                     config.min_glyph_px);
  }
  if (!std::isfinite(config.crop_margin_m) || config.crop_margin_m < 0.0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "render: crop_margin_m must be a finite value >= 0, got ",
                     config.crop_margin_m);
  }
  if (config.threads < 0 || config.threads > kMaxRenderThreads) {
    return MakeError(ErrorCode::kInvalidArgument, "render: threads must be in 0..",
                     kMaxRenderThreads, ", got ", config.threads);
  }
  return OkStatus();
}

int CapHeightPx(double font_scale) {
  // Memoised (labels ask for the same few scales thousands of times); the lock makes it
  // thread-safe.
  static std::mutex mutex;
  static std::map<double, int> memo;
  {
    const std::lock_guard lock(mutex);
    if (const auto it = memo.find(font_scale); it != memo.end()) return it->second;
  }
  // Measure the ink of the digits: draw them and take the tallest column of set pixels.
  const int thickness = ThicknessFor(font_scale);
  const cv::Size size = TextSize("0123456789", font_scale);
  cv::Mat canvas(size.height * 3, size.width + 20, CV_8U, cv::Scalar(0));
  cv::putText(canvas, "0123456789", cv::Point(10, size.height * 2), kFont, font_scale,
              cv::Scalar(255), thickness, cv::LINE_AA);
  int top = canvas.rows, bottom = -1;
  for (int r = 0; r < canvas.rows; ++r) {
    if (cv::countNonZero(canvas.row(r) > 127) > 0) {
      top = std::min(top, r);
      bottom = r;
    }
  }
  const int height = bottom < top ? 0 : bottom - top + 1;
  const std::lock_guard lock(mutex);
  memo.emplace(font_scale, height);
  return height;
}

double FontScaleForCapHeight(int px) {
  double scale = 0.2;
  while (CapHeightPx(scale) < px && scale < 20.0) scale += 0.025;
  return scale;
}

Result<RenderLayout> LayoutRender(const SiteMap& site, RenderKind kind, RoomId room,
                                  const RenderConfig& config) {
  RN_RETURN_IF_ERROR(Validate(config));
  RN_RETURN_IF_ERROR(Validate(site.plan.grid));
  try {
    RN_ASSIGN_OR_RETURN(Laid laid, LayoutChecked(site, kind, room, config, PlanBounds(site)));
    return laid.layout;
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInternal, "render: OpenCV: ", e.what());
  }
}

Result<std::vector<Render>> RenderForMllm(const SiteMap& site, const RenderConfig& config) {
  return RenderForMllm(site, config, RenderProgress{});
}

Result<std::vector<Render>> RenderForMllm(const SiteMap& site, const RenderConfig& config,
                                          const RenderProgress& progress) {
  RN_RETURN_IF_ERROR(Validate(config));
  RN_RETURN_IF_ERROR(Validate(site.plan.grid));
  const int threads = config.threads > 0
                          ? config.threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // The plan is decoded meanwhile on its own thread (one thread: when first needed).
  auto make_base = [&site]() -> Result<Base> {
    try {
      return MakeBase(site);
    } catch (const cv::Exception& e) {
      return MakeError(ErrorCode::kInternal, "render: OpenCV: ", e.what());
    } catch (const std::bad_alloc&) {
      return MakeError(ErrorCode::kResourceExhausted, "render: out of memory for the base picture");
    }
  };
  std::shared_future<Result<Base>> base;
  try {
    base = std::async(threads > 1 ? std::launch::async : std::launch::deferred, make_base).share();
  } catch (const std::system_error&) {  // No thread available.
    base = std::async(std::launch::deferred, make_base).share();
  }
  const RenderJobs jobs{
      .site = site, .config = config, .base = base, .plan_bounds = PlanBounds(site)};
  // Job 0 is the overview (renders[0]); job k >= 1 is room k - 1 (renders[2k - 1], [2k]).
  const std::size_t job_count = 1 + site.rooms.size();
  const std::size_t total = 1 + 2 * site.rooms.size();
  std::vector<Render> renders(total);
  std::vector<std::optional<Error>> errors(job_count);
  std::mutex progress_mutex;
  std::size_t done = 0;
  auto report = [&](std::size_t n) {
    if (!progress) return;
    const std::lock_guard lock(progress_mutex);
    for (std::size_t i = 0; i < n; ++i) progress(++done, total);
  };
  ParallelFor(job_count, threads, [&](std::size_t job) {
    Status status = OkStatus();
    try {
      if (job == 0) {
        Result<Render> overview = RenderOverview(jobs);
        if (overview.has_value()) {
          renders[0] = std::move(*overview);
        } else {
          status = std::move(overview).error();
        }
      } else {
        const Room& room = site.rooms[job - 1];
        status = RenderRoom(jobs, room, renders[2 * job - 1], renders[2 * job]);
        if (!status.has_value()) {
          status =
              WithContext(std::move(status).error(), "render: room " + std::to_string(room.number));
        }
      }
    } catch (const cv::Exception& e) {
      status = MakeError(ErrorCode::kInternal, "render: OpenCV: ", e.what());
    } catch (const std::bad_alloc&) {
      status = MakeError(ErrorCode::kResourceExhausted, "render: out of memory");
    }
    if (!status.has_value()) {
      errors[job] = std::move(status).error();
    } else {
      report(job == 0 ? 1 : 2);
    }
  });
  for (std::optional<Error>& error : errors) {
    if (error) return std::move(*error);  // The first failing job in render order.
  }
  return renders;
}

Result<EncodedImage> MarkCandidate(const Render& crop, Point2 world, MarkerColor color) {
  auto decoded = internal::DecodeImageMat(crop.png);
  if (!decoded.has_value()) return WithContext(decoded.error(), "mark candidate: decoding render");
  try {
    cv::Mat bgr;
    if (decoded->channels() == 1) {
      cv::cvtColor(*decoded, bgr, cv::COLOR_GRAY2BGR);
    } else if (decoded->channels() == 4) {
      cv::cvtColor(*decoded, bgr, cv::COLOR_BGRA2BGR);
    } else {
      bgr = *decoded;
    }
    const Point2 px = crop.pixel_to_world.Inverse().Apply(world);
    if (!(px.x >= 0.0 && px.y >= 0.0 && px.x < bgr.cols && px.y < bgr.rows)) {
      return MakeError(ErrorCode::kInvalidArgument, "mark candidate: world point (", world.x, ", ",
                       world.y, ") lies outside the render (pixel ", px.x, ", ", px.y, ")");
    }
    const double px_per_m = 1.0 / std::hypot(crop.pixel_to_world.m00, crop.pixel_to_world.m10);
    const int radius = std::max(12, static_cast<int>(std::lround(0.3 * px_per_m)));
    const cv::Point c(static_cast<int>(std::lround(px.x)), static_cast<int>(std::lround(px.y)));
    const cv::Scalar ink = color == MarkerColor::kBlue ? Rgb(0, 0, 255) : Rgb(255, 0, 0);
    cv::circle(bgr, c, radius, Rgb(255, 255, 255), 9, cv::LINE_AA);
    cv::circle(bgr, c, radius, ink, 5, cv::LINE_AA);
    cv::circle(bgr, c, 3, ink, cv::FILLED, cv::LINE_AA);
    return internal::EncodePngMat(bgr);
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInternal, "mark candidate: OpenCV: ", e.what());
  }
}

}  // namespace reasonnavi::preprocess
