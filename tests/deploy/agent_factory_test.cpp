#include "reasonnavi/deploy/agent_factory.hpp"

#include <gtest/gtest.h>

#include "deploy_fixtures.hpp"

namespace reasonnavi::deploy {
namespace {

using testing::MakeEpisode;
using testing::TwoRoomScene;

TEST(MakeReasonnaviFactory, RejectsABadNavigatorConfig) {
  ReasonnaviAgentOptions options{.reasoner = *ParseReasonerSpec("oracle")};
  options.navigator.replan_period_steps = 0;
  Result<sim::AgentFactory> factory = MakeReasonnaviFactory(options);
  ASSERT_FALSE(factory);
  EXPECT_EQ(factory.error().code, ErrorCode::kInvalidArgument);
}

TEST(MakeReasonnaviFactory, CachedWithoutABundleNamesTheScene) {
  const sim::Scene scene = TwoRoomScene();  // Not read from a file: no <scene folder>/site.db.
  Result<sim::AgentFactory> factory =
      MakeReasonnaviFactory({.reasoner = *ParseReasonerSpec("cached")}, {scene});
  ASSERT_FALSE(factory);
  EXPECT_EQ(factory.error().code, ErrorCode::kNotFound);
  EXPECT_NE(factory.error().message.find("two_rooms"), std::string::npos);
}

TEST(MakeReasonnaviFactory, OracleAgentReportsItsFirstCandidateAsTheWaypoint) {
  auto fx = MakeEpisode(TwoRoomScene(), "bed", {.x = 6.0, .y = 1.0, .yaw = 0.0});
  auto sites = std::make_shared<SceneSites>();
  Result<sim::AgentFactory> factory =
      MakeReasonnaviFactory({.reasoner = *ParseReasonerSpec("oracle"), .sites = sites});
  ASSERT_TRUE(factory) << ToString(factory.error());
  Result<std::unique_ptr<Agent>> agent = (*factory)(fx->context());
  ASSERT_TRUE(agent) << ToString(agent.error());
  sim::Simulator simulator(fx->world, fx->episode.seed);
  simulator.Reset(fx->episode.start);
  const Observation first = simulator.Observe();
  ASSERT_TRUE((*agent)->Reset(fx->episode.goal, first));
  (*agent)->Act(first);
  auto* reporter = dynamic_cast<sim::WaypointReporter*>(agent->get());
  ASSERT_NE(reporter, nullptr);
  auto oracle = OracleProvider([sites](const sim::Scene& s) {
                  return sites->ForScene(s);
                }).Candidates(fx->context());
  ASSERT_TRUE(oracle);
  ASSERT_TRUE(reporter->chosen_waypoint());
  EXPECT_EQ(*reporter->chosen_waypoint(), oracle->front().position);
}

}  // namespace
}  // namespace reasonnavi::deploy
