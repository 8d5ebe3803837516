// Simulator::StepVelocity: exact unicycle arcs, saturation, the move_forward collision rule, the
// step budget, and the evaluation runner in continuous mode.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "reasonnavi/sim/evaluation.hpp"
#include "reasonnavi/sim/world.hpp"
#include "sim_fixtures.hpp"

namespace reasonnavi::sim {
namespace {

using testing::MakeWorld;
using testing::RoomScene;

TEST(StepVelocity, StraightAndArcAreIntegratedExactly) {
  const World world = MakeWorld(RoomScene(10, 6));
  Simulator sim(world, 1);
  sim.Reset({2.0, 3.0, 0.0});
  const VelocityControlConfig c;  // 0.5 s
  StepOutcome out = sim.StepVelocity({.linear_mps = 0.5, .angular_radps = 0.0}, c);
  EXPECT_FALSE(out.collided);
  EXPECT_NEAR(sim.pose().x, 2.25, 1e-12);
  EXPECT_NEAR(out.moved_m, 0.25, 1e-12);
  // A quarter circle of radius 0.5 m: v = 0.5, w = 1 rad/s for pi/2 s = pi periods of 0.5 s.
  VelocityControlConfig quarter = c;
  quarter.period_s = std::numbers::pi / 2.0;
  out = sim.StepVelocity({.linear_mps = 0.5, .angular_radps = 1.0}, quarter);
  EXPECT_FALSE(out.collided);
  EXPECT_NEAR(sim.pose().x, 2.75, 1e-9);
  EXPECT_NEAR(sim.pose().y, 3.5, 1e-9);
  EXPECT_NEAR(sim.pose().yaw, std::numbers::pi / 2.0, 1e-9);
  EXPECT_NEAR(sim.path_length_m(), 0.25 + 0.25 * std::numbers::pi, 1e-9);
  EXPECT_EQ(sim.steps(), 2);
}

TEST(StepVelocity, SaturatesAndIgnoresNonFiniteComponents) {
  const World world = MakeWorld(RoomScene(10, 6));
  Simulator sim(world, 1);
  sim.Reset({2.0, 3.0, 0.0});
  const VelocityControlConfig c;  // 0.6 m/s, 1.5 rad/s
  sim.StepVelocity({.linear_mps = 10.0, .angular_radps = -10.0}, c);
  EXPECT_NEAR(sim.path_length_m(), 0.3, 1e-12);
  EXPECT_NEAR(sim.pose().yaw, -0.75, 1e-12);
  const Pose2 before = sim.pose();
  sim.StepVelocity({.linear_mps = std::numeric_limits<double>::quiet_NaN(),
                    .angular_radps = std::numeric_limits<double>::infinity()},
                   c);
  EXPECT_EQ(sim.pose(), before);
  EXPECT_EQ(sim.steps(), 2);
}

TEST(StepVelocity, BlockedArcStopsAtTheLastFreePoseWithoutSliding) {
  // Wall face at x = 5.0, radius 0.18: the centre may not pass about 4.82.
  const World world = MakeWorld(RoomScene(10, 6, 5.0));
  Simulator sim(world, 1);
  sim.Reset({4.6, 3.0, 0.0});
  const StepOutcome out = sim.StepVelocity({.linear_mps = 0.6, .angular_radps = 0.0}, {});
  EXPECT_TRUE(out.collided);
  EXPECT_TRUE(sim.last_collided());
  EXPECT_EQ(sim.collisions(), 1);
  EXPECT_GT(sim.pose().x, 4.7);
  EXPECT_LT(sim.pose().x, 4.83);
  EXPECT_EQ(sim.pose().y, 3.0);  // No sliding.
  EXPECT_NEAR(sim.path_length_m(), sim.pose().x - 4.6, 1e-12);
  EXPECT_TRUE(world.IsNavigable(sim.pose().position()));
  EXPECT_TRUE(sim.Observe().last_action_collided);
  // Turning in place next to the wall never collides.
  const StepOutcome turn = sim.StepVelocity({.linear_mps = 0.0, .angular_radps = 1.0}, {});
  EXPECT_FALSE(turn.collided);
  EXPECT_FALSE(sim.last_collided());
}

TEST(StepVelocity, CountsTheStepBudgetAndIsIgnoredWhenDone) {
  SimConfig config;
  config.agent.max_steps = 3;
  const World world = MakeWorld(RoomScene(10, 6), config);
  Simulator sim(world, 1);
  sim.Reset({2.0, 3.0, 0.0});
  for (int i = 0; i < 3; ++i) sim.StepVelocity({.linear_mps = 0.2}, {});
  EXPECT_TRUE(sim.done());
  EXPECT_FALSE(sim.stop_called());
  const Pose2 end = sim.pose();
  EXPECT_TRUE(sim.StepVelocity({.linear_mps = 0.2}, {}).done);
  EXPECT_EQ(sim.pose(), end);
  EXPECT_EQ(sim.steps(), 3);
}

TEST(StepVelocity, ValidateNamesTheField) {
  VelocityControlConfig c;
  c.period_s = 0.0;
  auto s = Validate(c);
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().message.find("velocity.period_s"), std::string::npos);
  c = {};
  c.max_angular_radps = std::numeric_limits<double>::quiet_NaN();
  s = Validate(c);
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().message.find("velocity.max_angular_radps"), std::string::npos);
  EXPECT_FALSE(ParseControlMode("fast").has_value());
  EXPECT_EQ(*ParseControlMode("continuous"), ControlMode::kContinuous);
}

// Drives straight at 0.5 m/s and stops after `periods` commands.
class StraightAgent : public Agent, public VelocitySource {
 public:
  explicit StraightAgent(int periods) : periods_(periods) {}
  Status Reset(const GoalSpec&, const Observation&) override { return OkStatus(); }
  Action Act(const Observation& obs) override {
    return obs.step < periods_ ? Action::kMoveForward : Action::kStop;
  }
  std::string name() const override { return "straight"; }
  VelocityCommand velocity() const override { return {.linear_mps = 0.5}; }

 private:
  int periods_;
};

// Discrete actions only.
class ActionAgent : public Agent {
 public:
  Status Reset(const GoalSpec&, const Observation&) override { return OkStatus(); }
  Action Act(const Observation&) override { return Action::kStop; }
  std::string name() const override { return "actions"; }
};

TEST(StepVelocity, RunEpisodeDrivesVelocityAgentsInContinuousMode) {
  const World world = MakeWorld(RoomScene(10, 6));
  Episode episode;
  episode.id = "e";
  episode.start = {2.0, 3.0, 0.0};
  const DistanceField field = world.GeodesicField({world.frame().WorldToCellUnchecked({6.0, 3.0})});
  episode.start_geodesic_m = world.FieldAt(field, episode.start.position());
  StraightAgent agent(4);
  const EpisodeResult r = RunEpisode(world, episode, agent, {}, field, true,
                                     {.mode = ControlMode::kContinuous, .velocity = {}});
  EXPECT_TRUE(r.agent_error.empty()) << r.agent_error;
  EXPECT_EQ(r.steps, 5);  // 4 periods and the STOP.
  EXPECT_NEAR(r.path_length_m, 1.0, 1e-9);
  EXPECT_NEAR(r.final_pose.x, 3.0, 1e-9);
  EXPECT_TRUE(r.stop_called);
  // Discrete mode executes the actions: 4 forward steps of 0.25 m.
  StraightAgent discrete(4);
  EXPECT_NEAR(RunEpisode(world, episode, discrete, {}, field).path_length_m, 1.0, 1e-9);
  ActionAgent actions;
  const EpisodeResult bad = RunEpisode(world, episode, actions, {}, field, true,
                                       {.mode = ControlMode::kContinuous, .velocity = {}});
  EXPECT_NE(bad.agent_error.find("no velocity control"), std::string::npos);
  EXPECT_FALSE(bad.success);
}

}  // namespace
}  // namespace reasonnavi::sim
