#include "reasonnavi/core/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace reasonnavi {

Point2 operator+(Point2 a, Point2 b) { return {.x = a.x + b.x, .y = a.y + b.y}; }
Point2 operator-(Point2 a, Point2 b) { return {.x = a.x - b.x, .y = a.y - b.y}; }
Point2 operator*(Point2 a, double s) { return {.x = a.x * s, .y = a.y * s}; }
double Dot(Point2 a, Point2 b) { return a.x * b.x + a.y * b.y; }
double Cross(Point2 a, Point2 b) { return a.x * b.y - a.y * b.x; }
double Norm(Point2 a) { return std::hypot(a.x, a.y); }
double Distance(Point2 a, Point2 b) { return Norm(a - b); }

double NormalizeAngle(double angle_rad) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double a = std::fmod(angle_rad, kTwoPi);
  if (a <= -std::numbers::pi) a += kTwoPi;
  if (a > std::numbers::pi) a -= kTwoPi;
  return a;
}

double DistanceToSegment(Point2 p, const Segment2& segment) {
  const Point2 d = segment.b - segment.a;
  const double len2 = Dot(d, d);
  if (len2 == 0.0) return Distance(p, segment.a);
  const double t = std::clamp(Dot(p - segment.a, d) / len2, 0.0, 1.0);
  return Distance(p, segment.a + d * t);
}

double SignedArea(const Polygon2& polygon) {
  const auto& v = polygon.vertices;
  double twice = 0.0;
  for (std::size_t i = 0, n = v.size(); i < n; ++i) twice += Cross(v[i], v[(i + 1) % n]);
  return 0.5 * twice;
}

double Area(const PolygonWithHoles2& polygon) {
  double area = std::abs(SignedArea(polygon.outer));
  for (const auto& hole : polygon.holes) area -= std::abs(SignedArea(hole));
  return area;
}

namespace {

// Returns twice the signed area and the first moments of a ring, oriented as given.
struct Moments {
  double twice_area = 0.0;
  double mx = 0.0;
  double my = 0.0;
};

Moments RingMoments(const Polygon2& ring) {
  Moments m;
  const auto& v = ring.vertices;
  for (std::size_t i = 0, n = v.size(); i < n; ++i) {
    const Point2 a = v[i];
    const Point2 b = v[(i + 1) % n];
    const double c = Cross(a, b);
    m.twice_area += c;
    m.mx += (a.x + b.x) * c;
    m.my += (a.y + b.y) * c;
  }
  return m;
}

}  // namespace

Point2 Centroid(const PolygonWithHoles2& polygon) {
  Moments total = RingMoments(polygon.outer);
  const double sign = total.twice_area < 0 ? -1.0 : 1.0;
  total.twice_area *= sign;
  total.mx *= sign;
  total.my *= sign;
  for (const auto& hole : polygon.holes) {
    Moments h = RingMoments(hole);
    const double hs = h.twice_area < 0 ? -1.0 : 1.0;  // Holes subtract regardless of winding.
    total.twice_area -= hs * h.twice_area;
    total.mx -= hs * h.mx;
    total.my -= hs * h.my;
  }
  if (std::abs(total.twice_area) < 1e-12) {
    Point2 mean;
    const auto& v = polygon.outer.vertices;
    for (const auto& p : v) mean = mean + p;
    return v.empty() ? mean : mean * (1.0 / static_cast<double>(v.size()));
  }
  return {.x = total.mx / (3.0 * total.twice_area), .y = total.my / (3.0 * total.twice_area)};
}

bool Contains(const Polygon2& polygon, Point2 p) {
  const auto& v = polygon.vertices;
  const std::size_t n = v.size();
  if (n < 3) return false;
  bool inside = false;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    if (DistanceToSegment(p, {.a = v[j], .b = v[i]}) < 1e-12) return true;
    const bool crosses = (v[i].y > p.y) != (v[j].y > p.y);
    if (crosses) {
      const double x_at = v[j].x + (p.y - v[j].y) * (v[i].x - v[j].x) / (v[i].y - v[j].y);
      if (p.x < x_at) inside = !inside;
    }
  }
  return inside;
}

bool Contains(const PolygonWithHoles2& polygon, Point2 p) {
  if (!Contains(polygon.outer, p)) return false;
  for (const auto& hole : polygon.holes) {
    if (Contains(hole, p)) {
      // A point on a hole's boundary still belongs to the room.
      const auto& v = hole.vertices;
      for (std::size_t i = 0, n = v.size(); i < n; ++i) {
        if (DistanceToSegment(p, {.a = v[i], .b = v[(i + 1) % n]}) < 1e-12) return true;
      }
      return false;
    }
  }
  return true;
}

Box2 BoundingBox(const Polygon2& polygon) {
  if (polygon.vertices.empty()) return {};
  Box2 box{.min = polygon.vertices.front(), .max = polygon.vertices.front()};
  for (const auto& p : polygon.vertices) {
    box.min.x = std::min(box.min.x, p.x);
    box.min.y = std::min(box.min.y, p.y);
    box.max.x = std::max(box.max.x, p.x);
    box.max.y = std::max(box.max.y, p.y);
  }
  return box;
}

Point2 Affine2::Apply(Point2 p) const {
  return {.x = m00 * p.x + m01 * p.y + m02, .y = m10 * p.x + m11 * p.y + m12};
}

Affine2 Affine2::Inverse() const {
  const double det = m00 * m11 - m01 * m10;
  Affine2 inv;
  inv.m00 = m11 / det;
  inv.m01 = -m01 / det;
  inv.m10 = -m10 / det;
  inv.m11 = m00 / det;
  inv.m02 = -(inv.m00 * m02 + inv.m01 * m12);
  inv.m12 = -(inv.m10 * m02 + inv.m11 * m12);
  return inv;
}

}  // namespace reasonnavi
