// tests/fakes/grid_world.hpp: a tiny deterministic world for executor tests and benchmarks.
//
// Truth is a grid of vertical prisms (walls, furniture, target objects; each cell has a height
// and an object id). Depth is rendered per image column by marching the column's 2D ray through
// the grid and intersecting each pixel's ray with the prisms' front faces, tops and the floor
// (Habitat-style clipping to [min, max]); the "perfect detector" reports every object with
// enough visible pixels, with its exact pixel mask. Motion follows Habitat ObjectNav: forward
// 0.25 m (blocked without sliding if the robot disk would touch an occupied cell), turns 30 deg.
// Not the evaluation world (that is sim/); this exists so the executor loop is testable offline.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/grid.hpp"

namespace reasonnavi::testing {

inline CameraIntrinsics HabitatIntrinsics(int width, int height, double hfov_deg = 79.0) {
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = (width / 2.0) / std::tan(hfov_deg * std::numbers::pi / 360.0);
  k.cx = (width - 1) / 2.0;
  k.cy = (height - 1) / 2.0;
  return k;
}

struct WorldObject {
  std::string category;
  Box2 box;  // World [m].
  double height_m = 0.8;
  std::map<std::string, std::string> attributes;  // Reported with its detections.
};

class GridWorld {
 public:
  // `walls`: the true structure (kOccupied cells are 2.5 m walls). Objects are added on top.
  GridWorld(OccupancyGrid walls, std::vector<WorldObject> objects, Pose2 start,
            CameraIntrinsics intrinsics = HabitatIntrinsics(160, 120))
      : frame_(walls.frame), objects_(std::move(objects)), pose_(start), k_(intrinsics) {
    height_.assign(frame_.size(), 0.0f);
    id_.assign(frame_.size(), -1);
    for (std::size_t i = 0; i < walls.cells.size(); ++i) {
      if (walls.cells[i] == CellState::kOccupied) height_[i] = 2.5f;
    }
    for (std::size_t o = 0; o < objects_.size(); ++o) {
      for (int r = 0; r < frame_.rows; ++r) {
        for (int c = 0; c < frame_.cols; ++c) {
          const Point2 p = frame_.CellCenter({r, c});
          const Box2& b = objects_[o].box;
          if (p.x >= b.min.x && p.x <= b.max.x && p.y >= b.min.y && p.y <= b.max.y) {
            const std::size_t i = frame_.Index({r, c});
            height_[i] = static_cast<float>(objects_[o].height_m);
            id_[i] = static_cast<int>(o);
          }
        }
      }
    }
  }

  const Pose2& pose() const { return pose_; }
  int step() const { return step_; }
  bool stopped() const { return stopped_; }
  void set_pose(const Pose2& p) { pose_ = p; }  // Teleport (pose-jump tests).
  const CameraIntrinsics& intrinsics() const { return k_; }
  double path_length_m() const { return path_length_; }

  bool Occupied(Cell c) const { return !frame_.Contains(c) || height_[frame_.Index(c)] > 0.0f; }

  // Robot disk at `p` touches an occupied cell.
  bool Collides(Point2 p, double radius = 0.18) const {
    const double res = frame_.resolution_m;
    const Cell c0 = frame_.WorldToCellUnchecked(p);
    const int rc = static_cast<int>(std::ceil(radius / res)) + 1;
    for (int dr = -rc; dr <= rc; ++dr) {
      for (int dc = -rc; dc <= rc; ++dc) {
        const Cell c{c0.row + dr, c0.col + dc};
        if (!Occupied(c)) continue;
        const Point2 q = frame_.CellCenter(c);
        // Distance from p to the cell square.
        const double dx = std::max(0.0, std::abs(p.x - q.x) - res / 2);
        const double dy = std::max(0.0, std::abs(p.y - q.y) - res / 2);
        if (dx * dx + dy * dy < radius * radius) return true;
      }
    }
    return false;
  }

  void Apply(Action a) {
    ++step_;
    collided_ = false;
    switch (a) {
      case Action::kStop:
        stopped_ = true;
        break;
      case Action::kTurnLeft:
        pose_.yaw = NormalizeAngle(pose_.yaw + std::numbers::pi / 6);
        break;
      case Action::kTurnRight:
        pose_.yaw = NormalizeAngle(pose_.yaw - std::numbers::pi / 6);
        break;
      case Action::kMoveForward: {
        const Point2 d{std::cos(pose_.yaw), std::sin(pose_.yaw)};
        bool blocked = false;
        for (int i = 1; i <= 10 && !blocked; ++i)
          blocked = Collides(pose_.position() + d * (0.025 * i));
        if (blocked) {
          collided_ = true;
        } else {
          pose_.x += 0.25 * d.x;
          pose_.y += 0.25 * d.y;
          path_length_ += 0.25;
        }
        break;
      }
    }
  }

  // Detector noise: miss probability and false-positive probability per frame.
  void SetDetectorNoise(double miss, double false_positive, std::uint32_t seed) {
    miss_ = miss;
    fp_ = false_positive;
    rng_.seed(seed);
  }

  Observation Observe() const {
    Observation obs;
    obs.step = step_;
    obs.pose = pose_;
    obs.intrinsics = k_;
    obs.last_action_collided = collided_;
    obs.depth.width = k_.width;
    obs.depth.height = k_.height;
    obs.depth.depth_m.assign(
        static_cast<std::size_t>(k_.width) * static_cast<std::size_t>(k_.height), 0.0f);
    std::vector<int> ids(static_cast<std::size_t>(k_.width * k_.height), -1);
    const double res = frame_.resolution_m;
    struct Run {
      double enter = 0.0, exit = 0.0, height = 0.0;
      int id = -1;
    };
    for (int u = 0; u < k_.width; ++u) {
      const double a = (u - k_.cx) / k_.fx;
      const double hf = std::sqrt(1.0 + a * a);
      const double az = pose_.yaw - std::atan(a);
      const double dx = std::cos(az), dy = std::sin(az);
      std::vector<Run> runs;
      const double max_r = k_.max_depth_m * hf + 0.5;
      std::optional<Cell> prev;
      for (double t = 0.0; t <= max_r; t += res / 4) {
        const Cell c = frame_.WorldToCellUnchecked({pose_.x + t * dx, pose_.y + t * dy});
        if (prev && *prev == c) continue;
        prev = c;
        const double h = frame_.Contains(c) ? height_[frame_.Index(c)] : 2.5;
        const int id = frame_.Contains(c) ? id_[frame_.Index(c)] : -1;
        if (h <= 0.0) continue;
        if (!runs.empty() && std::abs(runs.back().exit - t) < res && runs.back().height == h &&
            runs.back().id == id) {
          runs.back().exit = t + res / 4;
          continue;
        }
        runs.push_back({t, t + res / 4, h, id});
        if (h >= 2.5) break;  // Walls are taller than anything the camera sees over.
      }
      for (int v = 0; v < k_.height; ++v) {
        const double tv = (v - k_.cy) / k_.fy;  // Height at depth z: mount - tv * z.
        double z = std::numeric_limits<double>::infinity();
        int hit = -1;
        const double z_floor =
            tv > 0 ? k_.mount_height_m / tv : std::numeric_limits<double>::infinity();
        for (const Run& run : runs) {
          const double ze = run.enter / hf;
          if (z_floor < ze) break;
          const double h = k_.mount_height_m - tv * ze;
          if (h >= 0.0 && h <= run.height) {
            z = ze;
            hit = run.id;
            break;
          }
          if (tv > 0 && h > run.height) {  // Descending onto the top surface?
            const double z_top = (k_.mount_height_m - run.height) / tv;
            if (z_top * hf <= run.exit) {
              z = z_top;
              hit = run.id;
              break;
            }
          }
        }
        if (!std::isfinite(z)) z = z_floor;
        const std::size_t i = static_cast<std::size_t>(v) * k_.width + u;
        if (z < k_.min_depth_m) z = k_.min_depth_m;
        if (z > k_.max_depth_m) z = k_.max_depth_m;
        obs.depth.depth_m[i] = static_cast<float>(z);
        if (z > k_.min_depth_m && z < k_.max_depth_m) ids[i] = hit;
      }
    }
    // Perfect detector (optionally noisy).
    for (std::size_t o = 0; o < objects_.size(); ++o) {
      int x0 = k_.width, y0 = k_.height, x1 = -1, y1 = -1, n = 0;
      for (int v = 0; v < k_.height; ++v) {
        for (int u = 0; u < k_.width; ++u) {
          if (ids[static_cast<std::size_t>(v) * k_.width + u] != static_cast<int>(o)) continue;
          x0 = std::min(x0, u);
          y0 = std::min(y0, v);
          x1 = std::max(x1, u);
          y1 = std::max(y1, v);
          ++n;
        }
      }
      if (n < 20) continue;
      if (miss_ > 0 && std::uniform_real_distribution<double>(0, 1)(rng_) < miss_) continue;
      Detection d;
      d.category = objects_[o].category;
      d.attributes = objects_[o].attributes;
      d.x0 = x0;
      d.y0 = y0;
      d.x1 = x1 + 1;
      d.y1 = y1 + 1;
      d.score = 0.9f;
      d.mask.assign(static_cast<std::size_t>(d.x1 - d.x0) * static_cast<std::size_t>(d.y1 - d.y0),
                    0);
      for (int v = d.y0; v < d.y1; ++v) {
        for (int u = d.x0; u < d.x1; ++u) {
          if (ids[static_cast<std::size_t>(v) * k_.width + u] == static_cast<int>(o)) {
            d.mask[static_cast<std::size_t>(v - d.y0) * (d.x1 - d.x0) + (u - d.x0)] = 1;
          }
        }
      }
      obs.detections.push_back(std::move(d));
    }
    if (fp_ > 0 && std::uniform_real_distribution<double>(0, 1)(rng_) < fp_ && !objects_.empty()) {
      Detection d;
      d.category = objects_.front().category;
      d.x0 = k_.width / 3;
      d.x1 = 2 * k_.width / 3;
      d.y0 = k_.height / 3;
      d.y1 = 2 * k_.height / 3;
      d.score = 0.9f;
      obs.detections.push_back(d);
    }
    return obs;
  }

  // Distance from the robot to the nearest surface of an object of `category` [m].
  double DistanceTo(const std::string& category) const {
    double best = std::numeric_limits<double>::infinity();
    for (const WorldObject& o : objects_) {
      if (o.category != category) continue;
      const double dx = std::max({o.box.min.x - pose_.x, 0.0, pose_.x - o.box.max.x});
      const double dy = std::max({o.box.min.y - pose_.y, 0.0, pose_.y - o.box.max.y});
      best = std::min(best, std::hypot(dx, dy));
    }
    return best;
  }

 private:
  GridFrame frame_;
  std::vector<WorldObject> objects_;
  std::vector<float> height_;
  std::vector<int> id_;
  Pose2 pose_;
  CameraIntrinsics k_;
  int step_ = 0;
  bool collided_ = false;
  bool stopped_ = false;
  double path_length_ = 0.0;
  double miss_ = 0.0, fp_ = 0.0;
  mutable std::mt19937 rng_{1};
};

// An empty grid with outer walls, `rows` x `cols` cells at `res`.
inline OccupancyGrid BoxGrid(int rows, int cols, double res = 0.05) {
  OccupancyGrid g{
      .frame = {.rows = rows, .cols = cols, .resolution_m = res, .origin = {0.0, 0.0}},
      .cells = std::vector<CellState>(static_cast<std::size_t>(rows * cols), CellState::kFree)};
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (r < 2 || c < 2 || r >= rows - 2 || c >= cols - 2)
        g.cells[g.frame.Index({r, c})] = CellState::kOccupied;
    }
  }
  return g;
}

// Fills the world-axis-aligned box with `state`.
inline void FillBox(OccupancyGrid& g, Box2 box, CellState state) {
  for (int r = 0; r < g.frame.rows; ++r) {
    for (int c = 0; c < g.frame.cols; ++c) {
      const Point2 p = g.frame.CellCenter({r, c});
      if (p.x >= box.min.x && p.x <= box.max.x && p.y >= box.min.y && p.y <= box.max.y) {
        g.cells[g.frame.Index({r, c})] = state;
      }
    }
  }
}

// Two rooms side by side, 10 m x 6 m total, a wall at x = 5 m with a 0.9 m door at y in
// [2.55, 3.45]. `door_closed` puts a 0.1 m panel in the door.
inline OccupancyGrid TwoRooms(bool door_closed = false) {
  OccupancyGrid g = BoxGrid(120, 200);
  FillBox(g, {{4.95, 0.0}, {5.05, 6.0}}, CellState::kOccupied);
  if (!door_closed) FillBox(g, {{4.9, 2.55}, {5.1, 3.45}}, CellState::kFree);
  return g;
}

}  // namespace reasonnavi::testing

namespace reasonnavi::testing {

// The reference benchmark map (local_planning.md §5.3): 20 m x 15 m at 5 cm, outer walls, two
// interior walls forming 3 x 2 rooms, six 0.9 m doorways. Furniture goes into the world only.
inline OccupancyGrid HouseGrid() {
  OccupancyGrid g = BoxGrid(300, 400);
  FillBox(g, {{6.6, 0.0}, {6.7, 15.0}}, CellState::kOccupied);
  FillBox(g, {{13.3, 0.0}, {13.4, 15.0}}, CellState::kOccupied);
  FillBox(g, {{0.0, 7.45}, {20.0, 7.55}}, CellState::kOccupied);
  for (double y : {3.5, 11.0}) {
    FillBox(g, {{6.5, y}, {6.8, y + 0.9}}, CellState::kFree);
    FillBox(g, {{13.2, y}, {13.5, y + 0.9}}, CellState::kFree);
  }
  for (double x : {3.0, 10.0, 16.5}) FillBox(g, {{x, 7.4}, {x + 0.9, 7.6}}, CellState::kFree);
  return g;
}

inline std::vector<WorldObject> HouseFurniture() {
  return {{.category = "table", .box = {{2.0, 2.0}, {3.2, 3.0}}, .height_m = 0.75},
          {.category = "sofa", .box = {{9.0, 1.0}, {11.0, 1.9}}, .height_m = 0.8},
          {.category = "chair", .box = {{15.0, 5.0}, {15.6, 5.6}}, .height_m = 0.9},
          {.category = "cabinet", .box = {{1.0, 12.5}, {2.5, 13.2}}, .height_m = 1.2},
          {.category = "desk", .box = {{9.5, 12.0}, {11.0, 12.8}}, .height_m = 0.75},
          {.category = "bed", .box = {{16.5, 11.5}, {18.5, 13.8}}, .height_m = 0.6}};
}

}  // namespace reasonnavi::testing
