// Instance goals: text attributes, image-goal colours, and which detections contradict them;
// and the navigator passing over another instance of the category to stop at the goal's own.
#include "reasonnavi/executor/goal_match.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "grid_world.hpp"
#include "reasonnavi/executor/navigator.hpp"

namespace reasonnavi::executor {
namespace {

using reasonnavi::testing::GridWorld;
using reasonnavi::testing::TwoRooms;
using reasonnavi::testing::WorldObject;

// A w x h RGB image of one colour, with a `box` painted in another.
Image Painted(int w, int h, Rgb3 background, Rgb3 fill, int x0, int y0, int x1, int y1) {
  Image img{.width = w, .height = h, .channels = 3};
  img.pixels.resize(img.size_bytes());
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const bool in = u >= x0 && u < x1 && v >= y0 && v < y1;
      const Rgb3& c = in ? fill : background;
      for (int k = 0; k < 3; ++k)
        img.pixels[3 * (static_cast<std::size_t>(v) * w + u) + k] = static_cast<std::uint8_t>(c[k]);
    }
  }
  return img;
}

EncodedImage Png(const Image& img) {
  cv::Mat rgb(img.height, img.width, CV_8UC3, const_cast<std::uint8_t*>(img.pixels.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<std::uint8_t> out;
  EXPECT_TRUE(cv::imencode(".png", bgr, out));
  return out;
}

Detection Box(int x0, int y0, int x1, int y1) {
  Detection d{.category = "bed", .x0 = x0, .y0 = y0, .x1 = x1, .y1 = y1, .score = 0.9f};
  d.mask.assign(static_cast<std::size_t>(x1 - x0) * static_cast<std::size_t>(y1 - y0), 1);
  return d;
}

Rgb3 Scaled(Rgb3 c, double f) { return {c[0] * f, c[1] * f, c[2] * f}; }

const Rgb3 kWall{225, 222, 210};
const double kNear = VerificationConfig{}.near_candidate_m;

TEST(GoalMatch, TextAttributesComeFromTheTargetPhraseOnly) {
  using Attrs = std::map<std::string, std::string>;
  EXPECT_EQ(ParseGoalAttributes("The blue double bed (a blue double bed) in the bedroom, near the "
                                "white nightstand and the wooden wardrobe."),
            (Attrs{{"color", "blue"}, {"size", "double"}}));
  EXPECT_EQ(ParseGoalAttributes("the Gray office chair by the desk"),
            (Attrs{{"color", "grey"}, {"style", "office"}}));
  EXPECT_EQ(ParseGoalAttributes("lamp on the red desk in the study"), Attrs{});
  EXPECT_EQ(ParseGoalAttributes("the chair next to the black table"), Attrs{});
  EXPECT_EQ(ParseGoalAttributes(""), Attrs{});
}

TEST(GoalMatch, NamedColorsAreCaseInsensitiveAndUnknownNamesAreNot) {
  ASSERT_TRUE(NamedColor("Blue").has_value());
  EXPECT_EQ(*NamedColor("grey"), *NamedColor("GRAY"));
  EXPECT_FALSE(NamedColor("bed").has_value());
}

TEST(GoalMatch, ObjectGoalsAcceptEverything) {
  auto m = GoalMatcher::Create({.kind = GoalKind::kObject, .category = "bed"});
  ASSERT_TRUE(m.has_value());
  Detection d = Box(0, 0, 4, 4);
  d.attributes = {{"color", "red"}};
  EXPECT_TRUE(m->Judge(d, {}).accepted);
}

TEST(GoalMatch, TextGoalRejectsAReportedAttributeThatDiffers) {
  auto m = GoalMatcher::Create({.kind = GoalKind::kText,
                                .category = "bed",
                                .text = "the blue double bed near the red couch"});
  ASSERT_TRUE(m.has_value());
  Detection d = Box(0, 0, 4, 4);
  d.attributes = {{"color", "blue"}, {"size", "double"}};
  EXPECT_TRUE(m->Judge(d, {}).accepted);
  d.attributes = {{"color", "red"}, {"size", "double"}};
  const MatchVerdict red = m->Judge(d, {});
  EXPECT_FALSE(red.accepted);
  EXPECT_EQ(red.reason, "color red, goal blue");
  d.attributes = {{"color", "blue"}, {"size", "single"}};
  EXPECT_FALSE(m->Judge(d, {}).accepted);
  d.attributes = {{"color", "blue"}};  // Size not reported: no evidence against.
  EXPECT_TRUE(m->Judge(d, {}).accepted);
}

TEST(GoalMatch, TextGoalMeasuresTheMaskColourWithoutAttributes) {
  auto m =
      GoalMatcher::Create({.kind = GoalKind::kText, .category = "bed", .text = "the blue bed"});
  ASSERT_TRUE(m.has_value());
  const Rgb3 blue = *NamedColor("blue");
  const Rgb3 red = *NamedColor("red");
  // The object at 60% brightness (far, shaded): still blue.
  const Image dim_blue = Painted(40, 30, kWall, Scaled(blue, 0.6), 10, 10, 30, 20);
  EXPECT_TRUE(m->Judge(Box(10, 10, 30, 20), dim_blue).accepted);
  const Image red_bed = Painted(40, 30, kWall, red, 10, 10, 30, 20);
  EXPECT_FALSE(m->Judge(Box(10, 10, 30, 20), red_bed).accepted);
  // The mask, not the box: a blue object in a box that is mostly wall.
  Detection masked = Box(0, 0, 40, 30);
  for (int v = 0; v < 30; ++v) {
    for (int u = 0; u < 40; ++u) {
      masked.mask[static_cast<std::size_t>(v) * 40 + u] = u >= 10 && u < 30 && v >= 10 && v < 20;
    }
  }
  EXPECT_TRUE(m->Judge(masked, dim_blue).accepted);
  // No colour image and no attributes: nothing to judge by.
  EXPECT_TRUE(m->Judge(Box(10, 10, 30, 20), {}).accepted);
  // A grey image is not blue at any brightness.
  const Image grey = Painted(40, 30, kWall, *NamedColor("grey"), 10, 10, 30, 20);
  EXPECT_FALSE(m->Judge(Box(10, 10, 30, 20), grey).accepted);
}

TEST(GoalMatch, ImageGoalKeepsTheColourOfTheGoalViewsCentre) {
  const Rgb3 green = *NamedColor("green");
  // A 64x64 view: wall, and a green object in the lower middle.
  const EncodedImage png = Png(Painted(64, 64, kWall, Scaled(green, 0.85), 20, 30, 44, 60));
  auto m = GoalMatcher::Create({.kind = GoalKind::kImage, .category = "bed", .image_png = png});
  ASSERT_TRUE(m.has_value());
  EXPECT_FALSE(m->goal_colors().empty());
  Detection d = Box(0, 0, 4, 4);
  d.attributes = {{"color", "green"}};
  EXPECT_TRUE(m->Judge(d, {}).accepted);
  d.attributes = {{"color", "red"}};
  EXPECT_FALSE(m->Judge(d, {}).accepted);
  d.attributes.clear();  // Measured: a dim green object matches, a red one does not.
  EXPECT_TRUE(m->Judge(Box(2, 2, 12, 12), Painted(16, 16, kWall, Scaled(green, 0.6), 2, 2, 12, 12))
                  .accepted);
  const MatchVerdict red =
      m->Judge(Box(2, 2, 12, 12), Painted(16, 16, kWall, *NamedColor("red"), 2, 2, 12, 12));
  EXPECT_FALSE(red.accepted);
  EXPECT_NE(red.reason.find("of the goal view's centre"), std::string::npos) << red.reason;
}

TEST(GoalMatch, ImageGoalThatDoesNotDecodeIsAnError) {
  auto m =
      GoalMatcher::Create({.kind = GoalKind::kImage, .category = "bed", .image_png = {1, 2, 3, 4}});
  ASSERT_FALSE(m.has_value());
  EXPECT_EQ(m.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(m.error().message.find("goal.image_png"), std::string::npos) << m.error().message;
  auto empty = GoalMatcher::Create({.kind = GoalKind::kImage, .category = "bed"});
  EXPECT_FALSE(empty.has_value());
}

double DistanceToBox(const Pose2& p, const Box2& b) {
  const double dx = std::max({b.min.x - p.x, 0.0, p.x - b.max.x});
  const double dy = std::max({b.min.y - p.y, 0.0, p.y - b.max.y});
  return std::hypot(dx, dy);
}

// Two beds near the waypoint: the red one is nearer the robot's way in, the blue one is the goal.
struct TwoBeds {
  WorldObject red{.category = "bed",
                  .box = {{7.6, 4.0}, {9.0, 5.6}},
                  .height_m = 0.6,
                  .attributes = {{"color", "red"}}};
  WorldObject blue{.category = "bed",
                   .box = {{7.6, 0.4}, {9.0, 1.8}},
                   .height_m = 0.6,
                   .attributes = {{"color", "blue"}}};
};

// Runs an agent episode in TwoRooms with `objects` and one candidate to the end (the robot
// starts at (1.5, 4.5) facing +x); returns the last result and the final pose.
std::pair<StepResult, Pose2> RunIn(const std::vector<WorldObject>& objects, Point2 candidate,
                                   std::vector<Room> rooms, const GoalSpec& goal,
                                   const NavigatorConfig& config = {}) {
  GridWorld world(TwoRooms(), objects, {.x = 1.5, .y = 4.5, .yaw = 0.0});
  NavigatorAgent agent(
      TwoRooms(),
      [candidate](const GoalSpec&, const Observation&) -> Result<std::vector<GoalCandidate>> {
        return std::vector<GoalCandidate>{{.position = candidate}};
      },
      config, "reasonnavi", Perception{.rooms = std::move(rooms)});
  EXPECT_TRUE(agent.Reset(goal, world.Observe()).has_value());
  for (int i = 0; i < 500; ++i) {
    world.Apply(agent.Act(world.Observe()));
    if (agent.last_result().status != NavStatus::kRunning) break;
  }
  return {agent.last_result(), world.pose()};
}

std::pair<StepResult, Pose2> RunAgent(const GoalSpec& goal) {
  const TwoBeds beds;
  return RunIn({beds.red, beds.blue}, {8.3, 3.0}, {}, goal);
}

TEST(GoalMatch, NavigatorStopsAtTheDescribedInstanceNotTheFirstOfTheCategory) {
  const TwoBeds beds;
  const auto [text_end, text_pose] =
      RunAgent({.kind = GoalKind::kText, .category = "bed", .text = "the blue bed"});
  EXPECT_EQ(text_end.status, NavStatus::kReached) << text_end.message;
  EXPECT_LE(DistanceToBox(text_pose, beds.blue.box), 1.0);
  const auto [red_end, red_pose] =
      RunAgent({.kind = GoalKind::kText, .category = "bed", .text = "the red bed"});
  EXPECT_EQ(red_end.status, NavStatus::kReached) << red_end.message;
  EXPECT_LE(DistanceToBox(red_pose, beds.red.box), 1.0);
  // A colour no bed has: both are rejected, none is verified.
  const auto [none_end, none_pose] =
      RunAgent({.kind = GoalKind::kText, .category = "bed", .text = "the green bed"});
  EXPECT_NE(none_end.status, NavStatus::kReached);
}

TEST(GoalMatch, PlaceComesFromTheRoomAndNeighbourPhrases) {
  const GoalPlace p = ParseGoalPlace(
      "The red chair (a red office chair) in the dining room, near the wooden table and the "
      "green potted plant.");
  EXPECT_EQ(p.room, "dining room");
  ASSERT_EQ(p.neighbours.size(), 2u);
  EXPECT_EQ(p.neighbours[0].words, (std::vector<std::string>{"wooden", "table"}));
  EXPECT_EQ(p.neighbours[0].attributes.at("color"), "wooden");
  EXPECT_TRUE(p.neighbours[1].Names("potted plant"));
  EXPECT_TRUE(p.neighbours[1].Names("plant"));
  EXPECT_FALSE(p.neighbours[1].Names("table"));
  const GoalPlace q = ParseGoalPlace("the lamp next to the bed");
  EXPECT_EQ(q.room, "");
  ASSERT_EQ(q.neighbours.size(), 1u);
  EXPECT_TRUE(q.neighbours[0].Names("bed"));
  EXPECT_EQ(ParseGoalPlace("The green potted plant in the hallway.").neighbours.size(), 0u);
}

// A room of the test site: an axis-aligned box.
Room BoxRoom(int id, std::string name, Box2 b) {
  Room r{.id = RoomId{id}, .number = id + 1, .name = std::move(name)};
  r.polygon.outer.vertices = {b.min, {b.max.x, b.min.y}, b.max, {b.min.x, b.max.y}};
  return r;
}

// Two white beds in the right half of TwoRooms (the upper one nearer the robot's way in), and
// whatever stands beside them; runs a text-goal episode with `rooms` as the site's rooms.
std::pair<StepResult, Pose2> RunPlaced(const std::string& text, std::vector<Room> rooms,
                                       std::vector<WorldObject> extra = {}) {
  TwoBeds beds;
  beds.red.attributes = beds.blue.attributes = {{"color", "white"}};
  std::vector<WorldObject> objects = {beds.red, beds.blue};
  objects.insert(objects.end(), extra.begin(), extra.end());
  return RunIn(objects, {8.3, 3.0}, std::move(rooms),
               {.kind = GoalKind::kText, .category = "bed", .text = text});
}

const Box2 kUpperBed{{7.6, 4.0}, {9.0, 5.6}};
const Box2 kLowerBed{{7.6, 0.4}, {9.0, 1.8}};

std::vector<Room> SplitRooms() {
  return {BoxRoom(0, "hallway", {{0, 0}, {5, 6}}), BoxRoom(1, "guest room", {{5, 3}, {10, 6}}),
          BoxRoom(2, "bedroom 1", {{5, 0}, {10, 3}})};
}

TEST(GoalMatch, NavigatorStopsAtTheInstanceInTheDescribedRoom) {
  const auto [end, pose] = RunPlaced("The white bed in the guest room.", SplitRooms());
  EXPECT_EQ(end.status, NavStatus::kReached) << end.message;
  EXPECT_LE(DistanceToBox(pose, kUpperBed), 1.0);
  // Without the site's rooms the same episode stops at the first white bed it confirms.
  const auto [blind, blind_pose] = RunPlaced("The white bed in the guest room.", {});
  EXPECT_EQ(blind.status, NavStatus::kReached) << blind.message;
  EXPECT_LE(DistanceToBox(blind_pose, kLowerBed), 1.0);
  // A room the site does not know is no evidence against either bed.
  const auto [unknown, unknown_pose] = RunPlaced("The white bed in the attic.", SplitRooms());
  EXPECT_EQ(unknown.status, NavStatus::kReached) << unknown.message;
  EXPECT_LE(DistanceToBox(unknown_pose, kLowerBed), 1.0);
}

// One bedroom; a wardrobe beside the upper bed, a nightstand beside the lower one.
const std::vector<WorldObject> kBedsides = {
    {.category = "wardrobe", .box = {{9.2, 4.2}, {9.8, 5.4}}, .height_m = 1.8},
    {.category = "nightstand", .box = {{9.2, 1.9}, {9.7, 2.4}}, .height_m = 0.5}};

std::vector<Room> OneBedroom() {
  return {BoxRoom(0, "hallway", {{0, 0}, {5, 6}}), BoxRoom(1, "bedroom", {{5, 0}, {10, 6}})};
}

TEST(GoalMatch, NavigatorStopsAtTheInstanceBesideTheDescribedNeighbour) {
  // The lower bed is confirmed first and dropped once the nightstand beside it is seen.
  const auto [end, pose] =
      RunPlaced("The white bed in the bedroom, near the wardrobe.", OneBedroom(), kBedsides);
  EXPECT_EQ(end.status, NavStatus::kReached) << end.message;
  EXPECT_LE(DistanceToBox(pose, kUpperBed), 1.0);
  // Described by its nightstand, the lower bed (the one confirmed first) is the goal.
  const auto [other, other_pose] =
      RunPlaced("The white bed in the bedroom, near the nightstand.", OneBedroom(), kBedsides);
  EXPECT_EQ(other.status, NavStatus::kReached) << other.message;
  EXPECT_LE(DistanceToBox(other_pose, kLowerBed), 1.0);
}

TEST(GoalMatch, NavigatorStopsAtNoInstanceWhenNeitherRoomNorNeighbourMatches) {
  // The nightstand stands beside the guest room's bed, a wardrobe beside the bedroom's: no bed
  // is both in the bedroom and nearest to a nightstand.
  std::vector<WorldObject> extra = {
      {.category = "nightstand", .box = {{9.2, 4.4}, {9.7, 4.9}}, .height_m = 0.5},
      {.category = "wardrobe", .box = {{9.2, 0.5}, {9.8, 1.7}}, .height_m = 1.8}};
  const auto [end, pose] =
      RunPlaced("The white bed in the bedroom, near the nightstand.", SplitRooms(), extra);
  EXPECT_NE(end.status, NavStatus::kReached) << end.message;
  // Without the site's rooms the description is no evidence: a bed is verified.
  const auto [blind, blind_pose] =
      RunPlaced("The white bed in the bedroom, near the nightstand.", {}, extra);
  EXPECT_EQ(blind.status, NavStatus::kReached) << blind.message;
}

GoalSpec ImageGoal() {
  return {.kind = GoalKind::kImage,
          .category = "bed",
          .image_png = Png(Painted(32, 32, kWall, {200, 200, 200}, 8, 8, 24, 24))};
}

TEST(GoalMatch, InstanceGoalsAcceptOnlyDetectionsNearTheCandidate) {
  const std::vector<Room> rooms = OneBedroom();  // Hallway x < 5, bedroom x > 5.
  auto object = GoalMatcher::Create({.kind = GoalKind::kObject, .category = "bed"}, rooms);
  ASSERT_TRUE(object.has_value());
  EXPECT_FALSE(object->instance_goal());
  EXPECT_TRUE(object->NearCandidate({1.0, 1.0}, {9.0, 5.0}, kNear));
  auto image = GoalMatcher::Create(ImageGoal(), rooms);
  ASSERT_TRUE(image.has_value());
  EXPECT_TRUE(image->instance_goal());
  EXPECT_TRUE(image->NearCandidate({4.0, 3.0}, {6.0, 3.0}, kNear));  // 2 m, across the wall.
  EXPECT_TRUE(image->NearCandidate({5.5, 0.5}, {9.5, 5.5}, kNear));  // 6.4 m, the candidate's room.
  EXPECT_FALSE(image->NearCandidate({2.0, 1.0}, {8.0, 1.0}, kNear));  // 6 m, another room.
  auto blind = GoalMatcher::Create(ImageGoal());                      // No rooms: the radius only.
  ASSERT_TRUE(blind.has_value());
  EXPECT_FALSE(blind->NearCandidate({5.5, 0.5}, {9.5, 5.5}, kNear));
  auto text = GoalMatcher::Create({.kind = GoalKind::kText, .category = "bed", .text = "a bed"});
  ASSERT_TRUE(text.has_value());
  EXPECT_TRUE(text->instance_goal());
  // The radius is the caller's (VerificationConfig::near_candidate_m).
  EXPECT_TRUE(blind->NearCandidate({2.0, 1.0}, {8.0, 1.0}, 6.5));
  EXPECT_FALSE(blind->NearCandidate({2.0, 1.0}, {8.0, 1.0}, 5.5));
}

TEST(GoalMatch, NearCandidateRadiusMustBePositive) {
  for (const double bad : {0.0, -1.0, std::nan("")}) {
    NavigatorConfig config;
    config.verification.near_candidate_m = bad;
    const Status s = Validate(config);
    ASSERT_FALSE(s.has_value()) << bad;
    EXPECT_EQ(s.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(s.error().message.find("verification.near_candidate_m"), std::string::npos)
        << s.error().message;
  }
  NavigatorConfig wide;
  wide.verification.near_candidate_m = 10.0;
  EXPECT_TRUE(Validate(wide).has_value());
}

// A 64x48 depth frame 2 m deep everywhere, seen from (1, 2) facing +x.
Observation FlatWall() {
  Observation obs;
  obs.pose = {.x = 1.0, .y = 2.0, .yaw = 0.0};
  obs.intrinsics = {.width = 64, .height = 48, .fx = 32.0, .fy = 32.0, .cx = 32.0, .cy = 24.0};
  obs.depth = {
      .width = 64, .height = 48, .depth_m = std::vector<float>(std::size_t{64} * 48, 2.0f)};
  return obs;
}

TEST(GoalMatch, DetectionPositionIsTheMedianOfTheMaskedDepth) {
  const Observation obs = FlatWall();
  // A box centred on the principal point: 2 m ahead of the robot.
  const std::optional<Point2> centre = DetectionPosition(Box(22, 14, 42, 34), obs);
  ASSERT_TRUE(centre.has_value());
  EXPECT_NEAR(centre->x, 3.0, 1e-9);
  EXPECT_NEAR(centre->y, 2.0, 0.07);  // Half a pixel at 2 m: 1/32 m.
  // Only the masked pixels count: the right half of the box is to the robot's right.
  Detection right = Box(22, 14, 42, 34);
  for (int v = 0; v < 20; ++v) {
    for (int u = 0; u < 10; ++u) right.mask[static_cast<std::size_t>(v) * 20 + u] = 0;
  }
  const std::optional<Point2> r = DetectionPosition(right, obs);
  ASSERT_TRUE(r.has_value());
  EXPECT_LT(r->y, 2.0 - 0.2);
  // Too few valid pixels (all beyond the depth range, or a 3x3 box): no position.
  Observation far = obs;
  std::fill(far.depth.depth_m.begin(), far.depth.depth_m.end(), 9.0f);
  EXPECT_FALSE(DetectionPosition(Box(22, 14, 42, 34), far).has_value());
  EXPECT_FALSE(DetectionPosition(Box(30, 20, 33, 23), obs).has_value());
}

// Two identical white beds: a twin in the hallway beside the robot's way to the door, and one
// in the bedroom beside the reasoner's candidate (or none there, `bedroom_bed` false).
std::pair<StepResult, Pose2> RunTwins(const GoalSpec& goal, bool bedroom_bed = true,
                                      const NavigatorConfig& config = {}) {
  std::vector<WorldObject> objects = {{.category = "bed",
                                       .box = {{2.8, 1.8}, {3.6, 2.5}},
                                       .height_m = 0.6,
                                       .attributes = {{"color", "white"}}}};
  if (bedroom_bed) {
    objects.push_back(
        {.category = "bed", .box = kLowerBed, .height_m = 0.6, .attributes = {{"color", "white"}}});
  }
  return RunIn(objects, {8.3, 2.3}, OneBedroom(), goal, config);
}

const Box2 kHallTwin{{2.8, 1.8}, {3.6, 2.5}};

TEST(GoalMatch, ImageGoalPassesATwinFarFromTheCandidate) {
  const auto [end, pose] = RunTwins(ImageGoal());
  EXPECT_EQ(end.status, NavStatus::kReached) << end.message;
  EXPECT_LE(DistanceToBox(pose, kLowerBed), 1.0);
  // An object goal (any bed) stops at the first it confirms, the hallway's.
  const auto [any, any_pose] = RunTwins({.kind = GoalKind::kObject, .category = "bed"});
  EXPECT_EQ(any.status, NavStatus::kReached) << any.message;
  EXPECT_LE(DistanceToBox(any_pose, kHallTwin), 1.0);
}

TEST(GoalMatch, ImageGoalGoesToTheRememberedTwinWhenTheCandidateHasNone) {
  const auto [end, pose] = RunTwins(ImageGoal(), /*bedroom_bed=*/false);
  EXPECT_EQ(end.status, NavStatus::kReached) << end.message;
  EXPECT_LE(DistanceToBox(pose, kHallTwin), 1.0);
}

TEST(GoalMatch, PaperModeNeverVisitsTheRememberedTwin) {
  // One candidate and no next one: the far twin stays remembered, the scan finds nothing.
  NavigatorConfig paper;
  paper.paper_mode = true;
  const auto [end, pose] = RunTwins(ImageGoal(), /*bedroom_bed=*/false, paper);
  EXPECT_EQ(end.reason, FailureReason::kTargetNotFound) << end.message;
  EXPECT_GT(DistanceToBox(pose, kHallTwin), 2.0);
}

TEST(GoalMatch, AWideNearCandidateRadiusTakesTheTwinOnTheWay) {
  // The hallway twin lies about 5 m from the candidate: within a 6 m radius it is no longer
  // another instance, and the image goal stops there as an object goal would.
  NavigatorConfig wide;
  wide.verification.near_candidate_m = 6.0;
  const auto [end, pose] = RunTwins(ImageGoal(), /*bedroom_bed=*/true, wide);
  EXPECT_EQ(end.status, NavStatus::kReached) << end.message;
  EXPECT_LE(DistanceToBox(pose, kHallTwin), 1.0);
}

}  // namespace
}  // namespace reasonnavi::executor
