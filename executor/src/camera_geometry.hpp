// Camera and pose geometry with Eigen, private to the executor (no Eigen type in a public
// header): pose composition in the plane, the pinhole intrinsics, the camera's extrinsics on
// the base, and back-projection of a depth pixel into the world.
//
// Frames (docs/design.md §4): world x/y on the floor, z up; base_link at the robot's pose, x
// forward, y left; the camera optical frame at mount_height_m above base_link, x right, y down,
// z forward (REP 103 optical convention), looking along the base's heading.
#pragma once

#include <Eigen/Geometry>
#include <cmath>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/geometry.hpp"

namespace reasonnavi::executor {

// base_link -> world.
inline Eigen::Isometry2d BaseToWorld(const Pose2& pose) {
  Eigen::Isometry2d t = Eigen::Isometry2d::Identity();
  t.translate(Eigen::Vector2d(pose.x, pose.y)).rotate(Eigen::Rotation2Dd(pose.yaw));
  return t;
}

// world -> base_link.
inline Eigen::Isometry2d WorldToBase(const Pose2& pose) { return BaseToWorld(pose).inverse(); }

// The pinhole matrix K.
inline Eigen::Matrix3d IntrinsicMatrix(const CameraIntrinsics& k) {
  Eigen::Matrix3d m;
  m << k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0;
  return m;
}

// camera optical frame -> base_link (3D, z up), for a camera at the mount height looking along
// the base's x axis.
inline Eigen::Isometry3d CameraToBase(const CameraIntrinsics& k) {
  Eigen::Matrix3d r;
  r << 0.0, 0.0, 1.0,  // base x = optical z
      -1.0, 0.0, 0.0,  // base y = -optical x
      0.0, -1.0, 0.0;  // base z = -optical y
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = Eigen::Vector3d(0.0, 0.0, k.mount_height_m);
  return t;
}

// The point at z-depth `z` [m] seen by pixel (u, v), in the camera optical frame: z K^-1 (u, v, 1).
// The division form (u - cx) / fx keeps the arithmetic of the scalar code it replaced.
inline Eigen::Vector3d BackProjectPixel(const CameraIntrinsics& k, double u, double v, double z) {
  return {(u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z};
}

// A point on the floor plane in the base frame (forward, left) [m] to the world.
inline Point2 BaseToWorldPoint(const Pose2& pose, double forward_m, double left_m) {
  const Eigen::Vector2d w = BaseToWorld(pose) * Eigen::Vector2d(forward_m, left_m);
  return {w.x(), w.y()};
}

}  // namespace reasonnavi::executor
