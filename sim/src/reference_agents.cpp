// oracle-path and random reference agents.
#include "reasonnavi/sim/reference_agents.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <queue>
#include <unordered_map>
#include <utility>
#include <vector>

#include "random.hpp"

namespace reasonnavi::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

class OraclePathAgent final : public Agent {
 public:
  explicit OraclePathAgent(const EpisodeContext& c)
      : world_(c.world), episode_(c.episode), geodesic_(c.geodesic), success_(c.success) {}

  Status Reset(const GoalSpec&, const Observation& first) override {
    Plan(first.pose);
    return OkStatus();
  }

  // A* over the agent's own discrete motions (forward / turn, exactly as the simulator applies
  // them), states hashed to (cell, heading); cost = path length (+1 mm per turn), heuristic =
  // the geodesic field. Gives the shortest action sequence the action space allows.
  void Plan(const Pose2& start) {
    plan_.clear();
    next_ = 0;
    const EpisodeContext ctx{world_, episode_, geodesic_, success_};
    const AgentConfig& a = world_.config().agent;
    const double turn = a.turn_angle_deg * std::numbers::pi / 180.0;
    const int n = std::max(1, static_cast<int>(std::lround(2 * std::numbers::pi / turn)));
    struct Node {
      Pose2 pose;
      int heading;
      double g;
      int parent;
      Action action;
    };
    std::vector<Node> nodes;
    nodes.push_back({start, 0, 0.0, -1, Action::kStop});
    using QE = std::pair<double, int>;
    std::priority_queue<QE, std::vector<QE>, std::greater<QE>> open;
    std::unordered_map<std::int64_t, double> best;
    const GridFrame& f = world_.frame();
    auto key = [&](const Pose2& p, int h) {
      const Cell c = f.WorldToCellUnchecked(p.position());
      return (static_cast<std::int64_t>(c.row) * 100000 + c.col) * 64 + h;
    };
    auto h_of = [&](const Pose2& p) { return world_.FieldAt(geodesic_, p.position()); };
    if (!std::isfinite(h_of(start))) return;
    open.push({h_of(start), 0});
    best[key(start, 0)] = 0.0;
    const int max_expansions = 400000;
    int expansions = 0;
    int goal = -1;
    while (!open.empty() && expansions < max_expansions) {
      const auto [fv, i] = open.top();
      open.pop();
      const Node cur = nodes[static_cast<std::size_t>(i)];
      if (best[key(cur.pose, cur.heading)] < cur.g - 1e-12) continue;
      ++expansions;
      if (ctx.IsSuccess(cur.pose.position())) {
        goal = i;
        break;
      }
      for (Action act : {Action::kMoveForward, Action::kTurnLeft, Action::kTurnRight}) {
        Node nx = cur;
        nx.parent = i;
        nx.action = act;
        if (act == Action::kMoveForward) {
          const Point2 q{cur.pose.x + a.forward_step_m * std::cos(cur.pose.yaw),
                         cur.pose.y + a.forward_step_m * std::sin(cur.pose.yaw)};
          if (!world_.IsSegmentNavigable(cur.pose.position(), q)) continue;
          nx.pose.x = q.x;
          nx.pose.y = q.y;
          nx.g += a.forward_step_m;
        } else {
          const int d = act == Action::kTurnLeft ? 1 : n - 1;
          nx.heading = (cur.heading + d) % n;
          nx.pose.yaw = NormalizeAngle(cur.pose.yaw + (act == Action::kTurnLeft ? turn : -turn));
          nx.g += 0.001;
        }
        const double hv = h_of(nx.pose);
        if (!std::isfinite(hv)) continue;
        const std::int64_t k = key(nx.pose, nx.heading);
        auto it = best.find(k);
        if (it != best.end() && it->second <= nx.g + 1e-12) continue;
        best[k] = nx.g;
        nodes.push_back(nx);
        open.push({nx.g + hv, static_cast<int>(nodes.size() - 1)});
      }
    }
    if (goal < 0) return;
    for (int i = goal; nodes[static_cast<std::size_t>(i)].parent >= 0;
         i = nodes[static_cast<std::size_t>(i)].parent) {
      plan_.push_back(
          {nodes[static_cast<std::size_t>(i)].action, nodes[static_cast<std::size_t>(i)].pose});
    }
    std::reverse(plan_.begin(), plan_.end());
    plan_.push_back({Action::kStop, plan_.empty() ? start : plan_.back().second});
    expected_ = start;
  }

  Action Act(const Observation& obs) override {
    // Replay the plan while the simulator agrees with it (it is deterministic, so it does).
    if (next_ < plan_.size() && Distance(obs.pose.position(), expected_.position()) < 1e-6 &&
        std::abs(NormalizeAngle(obs.pose.yaw - expected_.yaw)) < 1e-6) {
      const auto& [act, pose] = plan_[next_++];
      expected_ = pose;
      return act;
    }
    plan_.clear();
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
      return Point2{from.x + a.forward_step_m * std::cos(yaw),
                    from.y + a.forward_step_m * std::sin(yaw)};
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
  std::vector<std::pair<Action, Pose2>> plan_;  // Action and the pose it leads to.
  std::size_t next_ = 0;
  Pose2 expected_;
};

class RandomAgent final : public Agent {
 public:
  explicit RandomAgent(const EpisodeContext& c)
      : world_(c.world),
        episode_(c.episode),
        geodesic_(c.geodesic),
        success_(c.success),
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
