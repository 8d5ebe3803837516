#include "reasonnavi/core/geometry.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace reasonnavi {
namespace {

const Polygon2 kSquare{.vertices = {{0, 0}, {4, 0}, {4, 4}, {0, 4}}};
const Polygon2 kHoleCw{.vertices = {{1, 1}, {1, 2}, {2, 2}, {2, 1}}};

TEST(Geometry, SignedAreaIsPositiveForCcw) {
  EXPECT_DOUBLE_EQ(SignedArea(kSquare), 16.0);
  EXPECT_DOUBLE_EQ(SignedArea(kHoleCw), -1.0);
}

TEST(Geometry, AreaSubtractsHoles) {
  EXPECT_DOUBLE_EQ(Area({.outer = kSquare, .holes = {kHoleCw}}), 15.0);
}

TEST(Geometry, CentroidAccountsForHoles) {
  const Point2 c = Centroid({.outer = kSquare, .holes = {kHoleCw}});
  // (16*(2,2) - 1*(1.5,1.5)) / 15
  EXPECT_NEAR(c.x, (32.0 - 1.5) / 15.0, 1e-12);
  EXPECT_NEAR(c.y, (32.0 - 1.5) / 15.0, 1e-12);
}

TEST(Geometry, ContainsRespectsHolesAndBoundary) {
  const PolygonWithHoles2 room{.outer = kSquare, .holes = {kHoleCw}};
  EXPECT_TRUE(Contains(room, {3, 3}));
  EXPECT_FALSE(Contains(room, {1.5, 1.5}));
  EXPECT_TRUE(Contains(room, {1, 1.5}));  // On the hole's boundary.
  EXPECT_TRUE(Contains(room, {0, 2}));    // On the outer boundary.
  EXPECT_FALSE(Contains(room, {5, 2}));
}

TEST(Geometry, NormalizeAngleWrapsToHalfOpenRange) {
  EXPECT_NEAR(NormalizeAngle(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(NormalizeAngle(-std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(NormalizeAngle(0.5), 0.5, 1e-12);
}

TEST(Geometry, AffineInverseRoundTrips) {
  const Affine2 t{.m00 = 0.05, .m01 = 0.0, .m02 = -3.0, .m10 = 0.0, .m11 = -0.05, .m12 = 7.0};
  const Point2 p{123.0, 45.0};
  const Point2 back = t.Inverse().Apply(t.Apply(p));
  EXPECT_NEAR(back.x, p.x, 1e-9);
  EXPECT_NEAR(back.y, p.y, 1e-9);
}

TEST(Geometry, DistanceToSegmentClampsToEndpoints) {
  const Segment2 s{.a = {0, 0}, .b = {2, 0}};
  EXPECT_DOUBLE_EQ(DistanceToSegment({1, 1}, s), 1.0);
  EXPECT_DOUBLE_EQ(DistanceToSegment({3, 0}, s), 1.0);
}

}  // namespace
}  // namespace reasonnavi
