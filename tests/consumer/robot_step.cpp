// What a robot does with an installed reasonnavi: open the site bundle read-only, look up the
// cached waypoint of a goal (a human override first), and ask the executor for one action.
//
// Usage: robot_step <site.db> <goal category>
// Prints the waypoint and the first step; exits 1 with the error on any failure.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/cache/decision_log.hpp"
#include "reasonnavi/cache/goal_store.hpp"
#include "reasonnavi/executor/navigator.hpp"

namespace rn = reasonnavi;

namespace {

// A 64x48 depth frame that sees nothing within range, as a camera in an open space would.
rn::Observation FirstObservation(const rn::Pose2& pose) {
  rn::Observation obs;
  obs.pose = pose;
  obs.intrinsics.width = 64;
  obs.intrinsics.height = 48;
  constexpr double kHfovRad = 79.0 * std::numbers::pi / 180.0;
  obs.intrinsics.fx = (obs.intrinsics.width / 2.0) / std::tan(kHfovRad / 2.0);
  obs.intrinsics.fy = obs.intrinsics.fx;
  obs.intrinsics.cx = obs.intrinsics.width / 2.0;
  obs.intrinsics.cy = obs.intrinsics.height / 2.0;
  obs.depth.width = obs.intrinsics.width;
  obs.depth.height = obs.intrinsics.height;
  obs.depth.depth_m.assign(
      static_cast<size_t>(obs.depth.width) * static_cast<size_t>(obs.depth.height),
      static_cast<float>(obs.intrinsics.max_depth_m));
  return obs;
}

std::string_view ActionName(rn::Action action) {
  switch (action) {
    case rn::Action::kStop:
      return "stop";
    case rn::Action::kMoveForward:
      return "move_forward";
    case rn::Action::kTurnLeft:
      return "turn_left";
    case rn::Action::kTurnRight:
      return "turn_right";
  }
  return "unknown";
}

rn::Status Run(const std::string& path, const std::string& goal_category) {
  RN_ASSIGN_OR_RETURN(rn::cache::Bundle bundle,
                      rn::cache::Bundle::Open(path, rn::cache::OpenMode::kReadOnly));
  RN_ASSIGN_OR_RETURN(std::vector<rn::cache::MapSummary> maps, bundle.ListMaps());
  if (maps.empty()) return rn::MakeError(rn::ErrorCode::kNotFound, path, " holds no map");
  RN_ASSIGN_OR_RETURN(rn::SiteMap site, bundle.GetMap(maps.front().id));
  RN_ASSIGN_OR_RETURN(
      std::optional<rn::GoalId> goal,
      rn::cache::GoalStore(bundle).FindGoal(maps.front().id, rn::GoalKind::kObject, goal_category));
  if (!goal) {
    return rn::MakeError(rn::ErrorCode::kNotFound, "no goal '", goal_category, "' in ", path);
  }
  RN_ASSIGN_OR_RETURN(rn::cache::Waypoint waypoint,
                      rn::cache::DecisionLog(bundle).WaypointLookup(maps.front().id, *goal));
  std::printf("map %s: waypoint (%.2f, %.2f) m from the %s, room %lld\n", site.name.c_str(),
              waypoint.position.x, waypoint.position.y,
              std::string(rn::cache::WaypointSourceName(waypoint.source)).c_str(),
              static_cast<long long>(waypoint.room.value));

  if (site.nodes.empty()) return rn::MakeError(rn::ErrorCode::kNotFound, "map has no nodes");
  const rn::executor::GoalCandidate candidate{
      .position = waypoint.position,
      .score = 1.0,
      .label = "cached " + std::string(rn::cache::WaypointSourceName(waypoint.source))};
  RN_ASSIGN_OR_RETURN(rn::executor::Navigator navigator,
                      rn::executor::Navigator::Create(site.plan.grid, {candidate}, goal_category));
  const rn::Pose2 start{
      .x = site.nodes.front().position.x, .y = site.nodes.front().position.y, .yaw = 0.0};
  const rn::executor::StepResult step = navigator.Step(FirstObservation(start));
  std::printf("step 0 from node 0 (%.2f, %.2f): status %s, phase %s, action %s\n", start.x, start.y,
              std::string(rn::executor::ToString(step.status)).c_str(),
              std::string(rn::executor::ToString(step.debug.phase)).c_str(),
              std::string(ActionName(step.action)).c_str());
  if (step.status == rn::executor::NavStatus::kFailed) {
    return rn::MakeError(rn::ErrorCode::kInternal, "the executor failed: ", step.message);
  }
  return rn::OkStatus();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s <site.db> <goal category>\n", argv[0]);
    return 2;
  }
  const rn::Status status = Run(argv[1], argv[2]);
  if (!status) {
    std::fprintf(stderr, "robot_step: %s\n", rn::ToString(status.error()).c_str());
    return 1;
  }
  return 0;
}
