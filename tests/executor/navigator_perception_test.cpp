// The navigator's perception wiring: detections from a Detector instead of the observation,
// masks from a Segmenter, and detections without a mask ignored (and noted) without one.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>

#include "grid_world.hpp"
#include "reasonnavi/executor/navigator.hpp"

namespace reasonnavi::executor {
namespace {

using reasonnavi::testing::GridWorld;
using reasonnavi::testing::TwoRooms;
using reasonnavi::testing::WorldObject;

const WorldObject kBed{.category = "bed", .box = {{7.6, 4.0}, {9.0, 5.6}}, .height_m = 0.6};
const Pose2 kStart{.x = 1.5, .y = 1.5, .yaw = 0.0};

// Detections from the fake world at the frame's pose (the world's own ground-truth detector),
// optionally without masks; counts its calls.
class WorldDetector : public Detector {
 public:
  WorldDetector(const GridWorld& world, bool strip_masks) : world_(&world), strip_(strip_masks) {}
  Result<std::vector<Detection>> Detect(const Observation& frame) override {
    ++calls;
    EXPECT_TRUE(frame.detections.empty());  // The navigator must not need them.
    std::vector<Detection> found = world_->Observe().detections;
    if (strip_) {
      for (Detection& d : found) d.mask.clear();
    }
    return found;
  }
  int calls = 0;

 private:
  const GridWorld* world_;
  bool strip_;
};

// The whole box as the mask; counts its calls.
class BoxSegmenter : public Segmenter {
 public:
  Result<std::vector<std::uint8_t>> Segment(const Observation&, const Detection& d) override {
    ++calls;
    return std::vector<std::uint8_t>(static_cast<std::size_t>((d.x1 - d.x0) * (d.y1 - d.y0)), 1);
  }
  int calls = 0;
};

class FailingDetector : public Detector {
 public:
  Result<std::vector<Detection>> Detect(const Observation&) override {
    return MakeError(ErrorCode::kInvalidArgument, "no colour image");
  }
};

struct EpisodeRun {
  std::vector<Action> actions;
  StepResult last;
  std::vector<std::string> perception_notes;
};

// One episode; with `hide` the observation's own detections are removed before each step.
EpisodeRun Drive(GridWorld& world, Navigator& nav, bool hide) {
  EpisodeRun run;
  for (int i = 0; i < 500; ++i) {
    Observation obs = world.Observe();
    if (hide) obs.detections.clear();
    const StepResult r = nav.Step(obs);
    run.actions.push_back(r.action);
    if (!r.debug.perception.empty()) run.perception_notes.push_back(r.debug.perception);
    run.last = r;
    world.Apply(r.action);
    if (r.status != NavStatus::kRunning) break;
  }
  return run;
}

TEST(NavigatorPerception, DetectorGivesTheSameEpisodeAsObservationDetections) {
  GridWorld reference_world(TwoRooms(), {kBed}, kStart);
  auto reference = Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "bed");
  ASSERT_TRUE(reference.has_value());
  const EpisodeRun expected = Drive(reference_world, *reference, false);
  ASSERT_EQ(expected.last.status, NavStatus::kReached);

  GridWorld world(TwoRooms(), {kBed}, kStart);
  auto detector = std::make_shared<WorldDetector>(world, false);
  auto nav = Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "bed", {},
                               Perception{.detector = detector});
  ASSERT_TRUE(nav.has_value());
  const EpisodeRun run = Drive(world, *nav, /*hide=*/true);
  EXPECT_EQ(run.actions, expected.actions);
  EXPECT_EQ(run.last.status, NavStatus::kReached);
  EXPECT_GT(detector->calls, 0);
  EXPECT_TRUE(run.perception_notes.empty());
}

TEST(NavigatorPerception, DetectionsWithoutMaskAreIgnoredAndNotedWithoutSegmenter) {
  GridWorld world(TwoRooms(), {kBed}, kStart);
  auto nav =
      Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "bed", {},
                        Perception{.detector = std::make_shared<WorldDetector>(world, true)});
  ASSERT_TRUE(nav.has_value());
  const EpisodeRun run = Drive(world, *nav, true);
  EXPECT_NE(run.last.status, NavStatus::kReached);
  ASSERT_FALSE(run.perception_notes.empty());
  EXPECT_NE(run.perception_notes.front().find("without a mask ignored (no segmenter)"),
            std::string::npos)
      << run.perception_notes.front();
}

TEST(NavigatorPerception, SegmenterMasksDetectionsWithoutOne) {
  GridWorld world(TwoRooms(), {kBed}, kStart);
  auto segmenter = std::make_shared<BoxSegmenter>();
  auto nav = Navigator::Create(
      TwoRooms(), {{.position = {8.0, 3.5}}}, "bed", {},
      Perception{.detector = std::make_shared<WorldDetector>(world, true), .segmenter = segmenter});
  ASSERT_TRUE(nav.has_value());
  const EpisodeRun run = Drive(world, *nav, true);
  EXPECT_EQ(run.last.status, NavStatus::kReached) << run.last.message;
  EXPECT_GT(segmenter->calls, 0);
}

TEST(NavigatorPerception, MaskSourceDepthReplacesGivenMasksAndGtKeepsThem) {
  for (const MaskSource masks : {MaskSource::kGroundTruth, MaskSource::kDepth}) {
    GridWorld world(TwoRooms(), {kBed}, kStart);
    auto segmenter = std::make_shared<BoxSegmenter>();
    auto nav =
        Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "bed", {},
                          Perception{.detector = std::make_shared<WorldDetector>(world, false),
                                     .segmenter = segmenter,
                                     .masks = masks});
    ASSERT_TRUE(nav.has_value());
    const EpisodeRun run = Drive(world, *nav, true);
    EXPECT_EQ(run.last.status, NavStatus::kReached) << run.last.message;
    if (masks == MaskSource::kGroundTruth) {
      EXPECT_EQ(segmenter->calls, 0);
    } else {
      EXPECT_GT(segmenter->calls, 0);
    }
  }
}

TEST(NavigatorPerception, BoxMaskFallbackIsExplicit) {
  GridWorld world(TwoRooms(), {kBed}, kStart);
  NavigatorConfig config;
  config.verification.box_mask_fallback = true;
  auto nav =
      Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "bed", config,
                        Perception{.detector = std::make_shared<WorldDetector>(world, true)});
  ASSERT_TRUE(nav.has_value());
  const EpisodeRun run = Drive(world, *nav, true);
  EXPECT_EQ(run.last.status, NavStatus::kReached) << run.last.message;
  EXPECT_TRUE(run.perception_notes.empty());
}

TEST(NavigatorPerception, DetectorErrorsAreNotedAndSeeNothing) {
  GridWorld world(TwoRooms(), {kBed}, kStart);
  auto nav = Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "bed", {},
                               Perception{.detector = std::make_shared<FailingDetector>()});
  ASSERT_TRUE(nav.has_value());
  const EpisodeRun run = Drive(world, *nav, false);  // The observation's detections are not used.
  EXPECT_NE(run.last.status, NavStatus::kReached);
  ASSERT_FALSE(run.perception_notes.empty());
  EXPECT_NE(run.perception_notes.front().find("detector: "), std::string::npos);
  EXPECT_NE(run.perception_notes.front().find("no colour image"), std::string::npos);
}

// Up to two confused frames give a cabinet by the door the target's category after the bed is
// confirmed (the bed missed in those frames). The place seen less often does not become the
// target, even inside the same-target window: the robot stops at the bed, not the cabinet.
TEST(NavigatorPerception, AConfusedNeighbourSeenLessOftenDoesNotMoveTheTarget) {
  const WorldObject cabinet{
      .category = "cabinet", .box = {{6.0, 3.7}, {6.5, 4.3}}, .height_m = 1.2};
  GridWorld world(TwoRooms(), {kBed, cabinet}, kStart);
  NavigatorConfig config;
  config.verification.same_target_factor = 8.0;  // Every sighting in the room is "near" [x 0.75 m].
  auto nav = Navigator::Create(TwoRooms(), {{.position = {8.0, 3.5}}}, "bed", config);
  ASSERT_TRUE(nav.has_value());
  StepResult last;
  int confused = 0;
  bool confirmed = false;
  for (int i = 0; i < 500 && last.status == NavStatus::kRunning; ++i) {
    Observation obs = world.Observe();
    const auto seen = [&](const char* category) {
      return std::find_if(obs.detections.begin(), obs.detections.end(),
                          [&](const Detection& d) { return d.category == category; });
    };
    if (confirmed && world.pose().x > 5.2 && confused < 2 &&
        seen("cabinet") != obs.detections.end()) {
      if (auto bed = seen("bed"); bed != obs.detections.end()) obs.detections.erase(bed);
      auto c = seen("cabinet");
      c->category = "bed";
      c->score = 0.95f;
      ++confused;
    }
    last = nav->Step(obs);
    confirmed = confirmed || last.debug.target_distance_m.has_value();
    world.Apply(last.action);
  }
  ASSERT_GE(confused, 1) << "the cabinet was never in view after the confirmation";
  ASSERT_EQ(last.status, NavStatus::kReached) << last.message;
  EXPECT_LE(world.DistanceTo("bed"), config.verification.success_distance_m);
}

}  // namespace
}  // namespace reasonnavi::executor
