// oracle-path and random reference agents.
#include "reasonnavi/sim/reference_agents.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "random.hpp"

namespace reasonnavi::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

class OraclePathAgent final : public Agent {
 public:
  explicit OraclePathAgent(const EpisodeContext& c)
      : world_(c.world), episode_(c.episode), geodesic_(c.geodesic), success_(c.success) {}

  Status Reset(const GoalSpec&, const Observation&) override { return OkStatus(); }

  Action Act(const Observation& obs) override {
    const EpisodeContext ctx{world_, episode_, geodesic_, success_};
    const Point2 p = obs.pose.position();
    if (ctx.IsSuccess(p)) return Action::kStop;
    const AgentConfig& a = world_.config().agent;
    const double turn = a.turn_angle_deg * std::numbers::pi / 180.0;
    const int n = std::max(1, static_cast<int>(std::lround(2 * std::numbers::pi / turn)));
    // Geodesic after one forward step along each reachable heading (inf if it collides); if no
    // heading makes progress, look two steps ahead.
    std::vector<double> value(static_cast<std::size_t>(n), kInf);
    const double here = world_.FieldAt(geodesic_, p);
    auto step = [&](Point2 from, double yaw) {
      return Point2{from.x + a.forward_step_m * std::cos(yaw), from.y + a.forward_step_m * std::sin(yaw)};
    };
    double best = kInf;
    for (int k = 0; k < n; ++k) {
      const double yaw = obs.pose.yaw + k * turn;
      const Point2 q = step(p, yaw);
      if (!world_.IsSegmentNavigable(p, q)) continue;
      value[static_cast<std::size_t>(k)] = ctx.IsSuccess(q) ? -1.0 : world_.FieldAt(geodesic_, q);
      best = std::min(best, value[static_cast<std::size_t>(k)]);
    }
    if (!(best < here - 1e-9)) {
      for (int k = 0; k < n; ++k) {
        const double yaw = obs.pose.yaw + k * turn;
        const Point2 q = step(p, yaw);
        if (!std::isfinite(value[static_cast<std::size_t>(k)])) continue;
        double v2 = kInf;
        for (int j = 0; j < n; ++j) {
          const Point2 r = step(q, yaw + j * turn);
          if (world_.IsSegmentNavigable(q, r)) v2 = std::min(v2, world_.FieldAt(geodesic_, r));
        }
        value[static_cast<std::size_t>(k)] = std::min(value[static_cast<std::size_t>(k)], v2);
      }
      best = kInf;
      for (double v : value) best = std::min(best, v);
    }
    if (!std::isfinite(best)) return Action::kTurnLeft;
    // Keep the current heading when it is nearly as good (fewer turns, same path length).
    if (value[0] <= best + 0.02) return Action::kMoveForward;
    int best_k = 0;
    int best_turns = n;
    for (int k = 0; k < n; ++k) {
      if (value[static_cast<std::size_t>(k)] > best + 0.02) continue;
      const int turns = std::min(k, n - k);
      if (turns < best_turns) {
        best_turns = turns;
        best_k = k;
      }
    }
    return best_k <= n / 2 ? Action::kTurnLeft : Action::kTurnRight;
  }

  std::string name() const override { return "oracle-path"; }

 private:
  const World& world_;
  const Episode& episode_;
  const DistanceField& geodesic_;
  const SuccessConfig& success_;
};

class RandomAgent final : public Agent {
 public:
  explicit RandomAgent(const EpisodeContext& c)
      : world_(c.world), episode_(c.episode), geodesic_(c.geodesic), success_(c.success),
        rng_(MixSeed(c.episode.seed, 0x5EED)) {}

  Status Reset(const GoalSpec&, const Observation&) override { return OkStatus(); }

  Action Act(const Observation& obs) override {
    const EpisodeContext ctx{world_, episode_, geodesic_, success_};
    if (ctx.IsSuccess(obs.pose.position())) return Action::kStop;
    const double u = rng_.Uniform();
    if (obs.last_action_collided) return u < 0.5 ? Action::kTurnLeft : Action::kTurnRight;
    if (u < 0.6) return Action::kMoveForward;
    return u < 0.8 ? Action::kTurnLeft : Action::kTurnRight;
  }

  std::string name() const override { return "random"; }

 private:
  const World& world_;
  const Episode& episode_;
  const DistanceField& geodesic_;
  const SuccessConfig& success_;
  Rng rng_;
};

}  // namespace

std::unique_ptr<Agent> MakeOraclePathAgent(const EpisodeContext& context) {
  return std::make_unique<OraclePathAgent>(context);
}

std::unique_ptr<Agent> MakeRandomAgent(const EpisodeContext& context) {
  return std::make_unique<RandomAgent>(context);
}

}  // namespace reasonnavi::sim
