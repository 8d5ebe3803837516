// The Nav2 map (map.yaml + map.pgm) and the goal poses YAML. See nav2_export.hpp.
// GCC 12 reports a false -Wrestrict inside std::string concatenation at -O3 (GCC PR 105329).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "reasonnavi/preprocess/nav2_export.hpp"

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "export_files.hpp"
#include "nav2_grid.hpp"
#include "reasonnavi/core/text.hpp"

namespace reasonnavi::preprocess {
namespace {

// map_saver's trinary values and thresholds (nav2_map_server map_io.cpp, ROS 1 map_saver.cpp).
constexpr std::uint8_t kFreePixel = 254;
constexpr std::uint8_t kOccupiedPixel = 0;
constexpr std::uint8_t kUnknownPixel = 205;
constexpr double kGoalSnapRadius_m = 1.0;  // How far a waypoint may move to a free room cell.
constexpr double kNearCentre_m = 0.3;      // Closer than this, the pose looks across the room.

// A YAML float that every YAML 1.1/1.2 reader reads as a float: shortest round-trip digits with
// a decimal point ("-10.0", "1.0e-05").
std::string YamlFloat(double value) {
  std::string text = JsonNumber(value);
  const std::size_t exp = text.find_first_of("eE");
  const std::string mantissa = text.substr(0, exp);
  if (mantissa.find('.') == std::string::npos) text.insert(mantissa.size(), ".0");
  return text;
}

const Room* FindRoom(const SiteMap& site, RoomId id) {
  for (const Room& r : site.rooms) {
    if (r.id == id) return &r;
  }
  return nullptr;
}

// The yaw from `at` towards the room's centroid, or across the room near its centre.
double FacingYaw(const Room& room, Point2 at) {
  Point2 target = room.centroid;
  if (Distance(at, target) < kNearCentre_m) {
    double farthest = -1.0;
    for (const Point2& v : room.polygon.outer.vertices) {
      if (Distance(at, v) > farthest) {
        farthest = Distance(at, v);
        target = v;
      }
    }
  }
  if (Distance(at, target) == 0.0) return 0.0;
  return NormalizeAngle(std::atan2(target.y - at.y, target.x - at.x));
}

std::string PoseStamped(const Pose2& pose) {
  return "{header: {frame_id: map}, pose: {position: {x: " + YamlFloat(pose.x) +
         ", y: " + YamlFloat(pose.y) +
         ", z: 0.0}, orientation: {x: 0.0, y: 0.0, z: " + YamlFloat(std::sin(pose.yaw / 2)) +
         ", w: " + YamlFloat(std::cos(pose.yaw / 2)) + "}}}";
}

std::string GoalEntry(const SiteMap& site, const Nav2GoalPose& p) {
  const Room* room = FindRoom(site, p.goal.room);
  return "  - name: " + JsonQuote(p.goal.name) + "\n    kind: " + JsonQuote(p.goal.kind) +
         "\n    source: " + JsonQuote(p.goal.source) +
         "\n    room: " + std::to_string(room != nullptr ? room->number : 0) +
         "\n    room_name: " + JsonQuote(room != nullptr ? room->name : "") + "\n    node: " +
         (p.goal.node.valid() ? std::to_string(p.goal.node.value) : std::string("null")) +
         "\n    yaw: " + YamlFloat(p.pose.yaw) + "\n    moved_m: " + YamlFloat(p.moved_m) +
         "\n    pose: " + PoseStamped(p.pose) + "\n";
}

}  // namespace

std::string Nav2MapYamlText(const SiteMap& site, const std::string& image_name) {
  const GridFrame& frame = site.plan.grid.frame;
  return "# " + site.name +
         ": exported by reasonnavi (free 254, occupied 0, unknown 205)\n"
         "image: " +
         JsonQuote(image_name) +
         "\n"
         "mode: trinary\n"
         "resolution: " +
         YamlFloat(frame.resolution_m) + "\norigin: [" + YamlFloat(frame.origin.x) + ", " +
         YamlFloat(frame.origin.y) +
         ", 0.0]\n"
         "negate: 0\n"
         "occupied_thresh: 0.65\n"
         "free_thresh: 0.196\n";
}

Status WriteNav2Map(const SiteMap& site, const std::filesystem::path& dir) {
  const OccupancyGrid& grid = site.plan.grid;
  if (grid.cells.size() != grid.frame.size()) {
    return MakeError(ErrorCode::kInvalidArgument, "nav2 map: the grid holds ", grid.cells.size(),
                     " cells but its frame is ", grid.frame.rows, "x", grid.frame.cols);
  }
  const std::string header =
      "P5\n" + std::to_string(grid.frame.cols) + " " + std::to_string(grid.frame.rows) + "\n255\n";
  std::vector<std::uint8_t> pgm(header.begin(), header.end());
  pgm.reserve(header.size() + grid.cells.size());
  for (const CellState state : grid.cells) {
    pgm.push_back(state == CellState::kFree       ? kFreePixel
                  : state == CellState::kOccupied ? kOccupiedPixel
                                                  : kUnknownPixel);
  }
  RN_RETURN_IF_ERROR(internal::WriteFileAtomically(dir / "map.pgm", pgm));
  return internal::WriteTextAtomically(dir / "map.yaml", Nav2MapYamlText(site, "map.pgm"));
}

namespace {

// The goal's room, or for a decision without one (direct coordinates) the room of the nearest
// free labelled cell.
Result<const Room*> GoalRoom(const SiteMap& site, const Nav2Goal& goal) {
  if (goal.room.valid()) {
    const Room* room = FindRoom(site, goal.room);
    if (room == nullptr) {
      return MakeError(ErrorCode::kNotFound, "goal pose for '", goal.name, "': room id ",
                       goal.room.value, " is not a room of map '", site.name, "'");
    }
    return room;
  }
  std::vector<int> labels;
  for (const Room& r : site.rooms) labels.push_back(static_cast<int>(r.id.value) + 1);
  const std::optional<Cell> cell =
      internal::FreeSpace(site, labels).Nearest(goal.position, kGoalSnapRadius_m);
  const Room* room = nullptr;
  if (cell) room = FindRoom(site, RoomId{site.room_labels.at(*cell) - 1});
  if (room == nullptr) {
    return MakeError(ErrorCode::kNotFound, "goal pose for '", goal.name, "': (", goal.position.x,
                     ", ", goal.position.y, ") is not within ", kGoalSnapRadius_m,
                     " m of a free cell of any room");
  }
  return room;
}

}  // namespace

Result<Nav2GoalPose> GoalPose(const SiteMap& site, const Nav2Goal& goal) {
  RN_ASSIGN_OR_RETURN(const Room* room, GoalRoom(site, goal));
  const internal::FreeSpace space(site, {static_cast<int>(room->id.value) + 1});
  const std::optional<Cell> cell = space.Nearest(goal.position, kGoalSnapRadius_m);
  if (!cell) {
    return MakeError(ErrorCode::kFailedPrecondition, "goal pose for '", goal.name,
                     "': no free cell of room ", room->number, " within ", kGoalSnapRadius_m,
                     " m of (", goal.position.x, ", ", goal.position.y, ")");
  }
  const GridFrame& frame = site.plan.grid.frame;
  const bool own_cell = frame.WorldToCell(goal.position) == cell;
  const Point2 at = own_cell ? goal.position : frame.CellCenter(*cell);
  Nav2GoalPose out{.goal = goal,
                   .pose = {.x = at.x, .y = at.y, .yaw = FacingYaw(*room, at)},
                   .moved_m = Distance(at, goal.position)};
  out.goal.room = room->id;
  return out;
}

std::string GoalPosesYaml(const SiteMap& site, const std::vector<Nav2GoalPose>& poses) {
  std::string out = "# Goal poses of the cached decisions on map " + JsonQuote(site.name) +
                    " (reasonnavi export --nav2).\n"
                    "# Each goal's `pose` is a geometry_msgs/PoseStamped for navigate_to_pose; "
                    "`poses` lists\n# them in the same order for the waypoint follower "
                    "(follow_waypoints).\nframe_id: map\ngoals:";
  if (poses.empty()) out += " []";
  out += "\n";
  for (const Nav2GoalPose& p : poses) out += GoalEntry(site, p);
  out += poses.empty() ? "poses: []\n" : "poses:\n";
  for (const Nav2GoalPose& p : poses) out += "  - " + PoseStamped(p.pose) + "\n";
  return out;
}

Status WriteGoalPoses(const SiteMap& site, const std::vector<Nav2GoalPose>& poses,
                      const std::filesystem::path& path) {
  return internal::WriteTextAtomically(path, GoalPosesYaml(site, poses));
}

}  // namespace reasonnavi::preprocess
