// reasonnavi/core/geometry.hpp
//
// Plain 2D value types in metres and radians, world frame (x east, y north, yaw CCW from +x)
// unless a name says otherwise, plus the few exact-enough helpers every module needs.
// Heavier geometry (booleans, simplification, arrangements) lives in preprocess with CGAL.
//
// Example:
//   Polygon2 square{.vertices = {{0, 0}, {1, 0}, {1, 1}, {0, 1}}};
//   double a = SignedArea(square);  // 1.0 (CCW is positive)
#pragma once

#include <vector>

namespace reasonnavi {

struct Point2 {
  double x = 0.0;
  double y = 0.0;

  bool operator==(const Point2&) const = default;
};

Point2 operator+(Point2 a, Point2 b);
Point2 operator-(Point2 a, Point2 b);
Point2 operator*(Point2 a, double s);
double Dot(Point2 a, Point2 b);
double Cross(Point2 a, Point2 b);  // z of the 3D cross product.
double Norm(Point2 a);
double Distance(Point2 a, Point2 b);

struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;  // [rad], CCW from +x.

  Point2 position() const { return {.x = x, .y = y}; }
  bool operator==(const Pose2&) const = default;
};

// Wraps to (-pi, pi].
double NormalizeAngle(double angle_rad);

struct Segment2 {
  Point2 a;
  Point2 b;

  double length() const { return Distance(a, b); }
  bool operator==(const Segment2&) const = default;
};

// Shortest distance from `p` to the closed segment.
double DistanceToSegment(Point2 p, const Segment2& segment);

// A simple polygon; vertices CCW for outer boundaries, not repeated at the end.
struct Polygon2 {
  std::vector<Point2> vertices;

  bool operator==(const Polygon2&) const = default;
};

// An outer boundary (CCW) with holes (each CW). This is how rooms are stored.
struct PolygonWithHoles2 {
  Polygon2 outer;
  std::vector<Polygon2> holes;

  bool operator==(const PolygonWithHoles2&) const = default;
};

double SignedArea(const Polygon2& polygon);         // Shoelace; CCW positive [m^2].
double Area(const PolygonWithHoles2& polygon);      // |outer| minus |holes| [m^2].
Point2 Centroid(const PolygonWithHoles2& polygon);  // Area centroid; vertex mean if degenerate.
bool Contains(const Polygon2& polygon, Point2 p);   // Even-odd rule; boundary counts as inside.
bool Contains(const PolygonWithHoles2& polygon, Point2 p);  // Inside outer, outside every hole.

struct Box2 {
  Point2 min;
  Point2 max;

  bool operator==(const Box2&) const = default;
};

// Axis-aligned bounds of the vertices; {0,0}-{0,0} for an empty polygon.
Box2 BoundingBox(const Polygon2& polygon);

// world = M * [u, v, 1]^T. Used for pixel-to-world transforms of renders, where (u, v) are
// image coordinates: u = column, v = row, continuous, (0, 0) the top-left corner of the image.
struct Affine2 {
  double m00 = 1.0, m01 = 0.0, m02 = 0.0;
  double m10 = 0.0, m11 = 1.0, m12 = 0.0;

  Point2 Apply(Point2 p) const;
  // Precondition: invertible (non-zero determinant).
  Affine2 Inverse() const;
  bool operator==(const Affine2&) const = default;
};

}  // namespace reasonnavi
