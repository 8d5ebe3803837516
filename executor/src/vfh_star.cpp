// VFH* with discrete reachable headings (see vfh_star.hpp; local_planning.md §1).
#include "reasonnavi/executor/vfh_star.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <queue>
#include <set>
#include <tuple>

namespace reasonnavi::executor {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

double Wrap2Pi(double a) {
  a = std::fmod(a, kTwoPi);
  if (a < 0.0) a += kTwoPi;
  return a;
}

}  // namespace

Status Validate(const VfhConfig& c) {
  auto bad = [](const char* field, double value) {
    return MakeError(ErrorCode::kInvalidArgument, "VfhConfig.", field, " = ", value,
                     " is out of range");
  };
  if (c.sectors < 8 || c.sectors > 720) return bad("sectors", c.sectors);
  if (c.headings < 4 || c.headings > c.sectors || c.sectors % c.headings != 0)
    return bad("headings", c.headings);
  if (!(c.window_radius_m > 0.2) || c.window_radius_m > 10.0)
    return bad("window_radius_m", c.window_radius_m);
  if (!(c.robot_radius_m >= 0.0)) return bad("robot_radius_m", c.robot_radius_m);
  if (!(c.safety_distance_m >= 0.0)) return bad("safety_distance_m", c.safety_distance_m);
  if (!(c.tau_low >= 0.0)) return bad("tau_low", c.tau_low);
  if (!(c.tau_high >= c.tau_low)) return bad("tau_high", c.tau_high);
  if (!(c.near_magnitude >= 1.0)) return bad("near_magnitude", c.near_magnitude);
  if (!(c.discount > 0.0 && c.discount <= 1.0)) return bad("discount", c.discount);
  if (!(c.step_m > 0.0)) return bad("step_m", c.step_m);
  if (c.depth < 1 || c.depth > 20) return bad("depth", c.depth);
  if (c.max_expansions < 1) return bad("max_expansions", c.max_expansions);
  return OkStatus();
}

VfhStar::VfhStar(const VfhConfig& config) : config_(config) {}

void VfhStar::Reset() {
  last_binary_.clear();
  last_choice_ = -1;
}

void VfhStar::BuildWindow(double res) {
  window_.clear();
  window_resolution_m_ = res;
  const double radius = config_.window_radius_m;
  const int rc = static_cast<int>(std::ceil(radius / res));
  const double enlarge = config_.robot_radius_m + config_.safety_distance_m;
  const double alpha = kTwoPi / config_.sectors;
  for (int dr = -rc; dr <= rc; ++dr) {
    for (int dc = -rc; dc <= rc; ++dc) {
      if (dr == 0 && dc == 0) continue;
      const double dx = dc * res;
      const double dy = -dr * res;
      const double d = std::hypot(dx, dy);
      if (d > radius) continue;
      // VFH+ magnitude a - b d^2 with a - b R^2 = 1 and a = near_magnitude.
      const double m =
          config_.near_magnitude - (config_.near_magnitude - 1.0) * (d * d) / (radius * radius);
      const double beta = std::atan2(dy, dx);
      const double gamma = d <= enlarge ? std::numbers::pi / 2 : std::asin(enlarge / d);
      WindowCell w;
      w.drow = dr;
      w.dcol = dc;
      w.magnitude = static_cast<float>(m);
      w.sector_lo = static_cast<int>(Wrap2Pi(beta - gamma) / alpha) % config_.sectors;
      w.sector_hi = static_cast<int>(Wrap2Pi(beta + gamma) / alpha) % config_.sectors;
      window_.push_back(w);
    }
  }
}

std::vector<double> VfhStar::PrimaryHistogram(const OccupancyMap& map, Point2 position) const {
  std::vector<double> h(static_cast<std::size_t>(config_.sectors), 0.0);
  const Cell c0 = map.frame().WorldToCellUnchecked(position);
  const int n = config_.sectors;
  for (const WindowCell& w : window_) {
    const Cell c{c0.row + w.drow, c0.col + w.dcol};
    if (!map.IsOccupied(c)) continue;  // Unknown counts as free (§1.5.5).
    int k = w.sector_lo;
    for (;;) {
      h[static_cast<std::size_t>(k)] += w.magnitude;
      if (k == w.sector_hi) break;
      k = (k + 1) % n;
    }
  }
  return h;
}

std::vector<std::uint8_t> VfhStar::BinaryHistogram(const OccupancyMap& map, Point2 position) const {
  VfhStar copy = *this;
  if (copy.window_.empty() || copy.window_resolution_m_ != map.frame().resolution_m) {
    copy.BuildWindow(map.frame().resolution_m);
  }
  const std::vector<double> h = copy.PrimaryHistogram(map, position);
  std::vector<std::uint8_t> b(h.size(), 0);
  for (std::size_t k = 0; k < h.size(); ++k) b[k] = h[k] > config_.tau_high ? 1 : 0;
  return b;
}

VfhDecision VfhStar::Select(const OccupancyMap& map, const CostMap& cost, const Pose2& pose,
                            Point2 target, double heading_origin_rad) {
  if (window_.empty() || window_resolution_m_ != map.frame().resolution_m) {
    BuildWindow(map.frame().resolution_m);
  }
  const int n = config_.sectors;
  const int nh = config_.headings;
  const double alpha = kTwoPi / n;
  const double heading_step = kTwoPi / nh;
  auto sector_of = [&](double yaw) { return static_cast<int>(Wrap2Pi(yaw) / alpha + 0.5) % n; };
  auto delta = [n](int a, int b) {
    const int d = std::abs(a - b) % n;
    return std::min(d, n - d);
  };
  auto heading_yaw = [&](int k) { return heading_origin_rad + k * heading_step; };
  auto heading_sector = [&](int k) { return sector_of(heading_yaw(k)); };

  // Root histogram with hysteresis.
  const std::vector<double> h = PrimaryHistogram(map, pose.position());
  if (last_binary_.size() != static_cast<std::size_t>(n))
    last_binary_.assign(static_cast<std::size_t>(n), 0);
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (h[i] > config_.tau_high) {
      last_binary_[i] = 1;
    } else if (h[i] < config_.tau_low) {
      last_binary_[i] = 0;
    }
  }
  const std::vector<std::uint8_t> root_binary = last_binary_;

  auto feasible = [&](Point2 p, int k) {
    const double yaw = heading_yaw(k);
    const Point2 q{p.x + config_.step_m * std::cos(yaw), p.y + config_.step_m * std::sin(yaw)};
    return cost.SegmentValid(p, q, config_.feasibility_relax_m);
  };
  // Candidates at a node: admissible reachable headings, best few by target alignment.
  auto candidates = [&](Point2 p, const std::vector<std::uint8_t>& binary, int kt, int current) {
    std::vector<std::pair<int, int>> ranked;  // (delta to target, heading)
    for (int k = 0; k < nh; ++k) {
      if (binary[static_cast<std::size_t>(heading_sector(k))] != 0) continue;
      if (!feasible(p, k)) continue;
      ranked.emplace_back(delta(heading_sector(k), kt) * 4 + delta(heading_sector(k), current), k);
    }
    std::sort(ranked.begin(), ranked.end());
    if (ranked.size() > 5) ranked.resize(5);
    std::vector<int> out;
    for (const auto& [d, k] : ranked) out.push_back(k);
    return out;
  };

  const int current_sector = sector_of(pose.yaw);
  const int prev_sector = last_choice_ >= 0 ? heading_sector(last_choice_) : current_sector;
  const int kt0 = sector_of(std::atan2(target.y - pose.y, target.x - pose.x));

  struct Node {
    double f = 0.0;
    double g = 0.0;
    int depth = 0;
    Point2 p;
    int heading = 0;  // Heading index taken to reach this node.
    int root = 0;     // Primary heading of the branch.
    int parent = -1;  // Index into `nodes`.
  };
  std::vector<Node> nodes;
  auto cmp = [&nodes](int a, int b) {
    const Node& x = nodes[static_cast<std::size_t>(a)];
    const Node& y = nodes[static_cast<std::size_t>(b)];
    return std::tie(x.f, x.depth, x.heading) > std::tie(y.f, y.depth, y.heading);
  };
  std::priority_queue<int, std::vector<int>, decltype(cmp)> open(cmp);
  std::set<std::tuple<int, int, int>> seen;
  const double res = map.frame().resolution_m;
  auto key = [&](Point2 p, int k) {
    const double q = std::max(0.1, 2.0 * res);
    return std::make_tuple(static_cast<int>(std::floor(p.x / q)),
                           static_cast<int>(std::floor(p.y / q)), k);
  };

  VfhDecision decision;
  const double mu_sum_p = config_.mu2p + config_.mu3p;
  for (int k : candidates(pose.position(), root_binary, kt0, current_sector)) {
    const int c = heading_sector(k);
    const double g = config_.mu1 * delta(c, kt0) + config_.mu2 * delta(c, current_sector) +
                     config_.mu3 * delta(c, prev_sector);
    const double yaw = heading_yaw(k);
    Node node{
        .g = g,
        .depth = 1,
        .p = {pose.x + config_.step_m * std::cos(yaw), pose.y + config_.step_m * std::sin(yaw)},
        .heading = k,
        .root = k,
        .parent = -1};
    const int kt1 = sector_of(std::atan2(target.y - node.p.y, target.x - node.p.x));
    node.f = g + config_.discount * config_.discount * mu_sum_p * delta(kt1, c);
    nodes.push_back(node);
    open.push(static_cast<int>(nodes.size()) - 1);
  }
  if (nodes.empty()) return decision;  // Nothing admissible: the caller recovers.

  int best = -1;
  int deepest = -1;
  int expansions = 0;
  while (!open.empty() && expansions < config_.max_expansions) {
    const int id = open.top();
    open.pop();
    const Node cur = nodes[static_cast<std::size_t>(id)];
    if (!seen.insert(key(cur.p, cur.heading)).second) continue;
    ++expansions;
    if (deepest < 0 || cur.depth > nodes[static_cast<std::size_t>(deepest)].depth) deepest = id;
    if (cur.depth >= config_.depth || Distance(cur.p, target) <= config_.step_m) {
      best = id;
      break;
    }
    // Projected histogram (no hysteresis: the tau_high threshold).
    const std::vector<double> hp = PrimaryHistogram(map, cur.p);
    std::vector<std::uint8_t> bp(hp.size(), 0);
    for (std::size_t i = 0; i < hp.size(); ++i) bp[i] = hp[i] > config_.tau_high ? 1 : 0;
    const int kti = sector_of(std::atan2(target.y - cur.p.y, target.x - cur.p.x));
    const int cprev = heading_sector(cur.heading);
    const double lam = std::pow(config_.discount, cur.depth);
    for (int k : candidates(cur.p, bp, kti, cprev)) {
      const int c = heading_sector(k);
      const double yaw = heading_yaw(k);
      Node child;
      child.p = {cur.p.x + config_.step_m * std::cos(yaw),
                 cur.p.y + config_.step_m * std::sin(yaw)};
      // theta_eff is the heading itself for a turn-in-place robot.
      child.g = cur.g + lam * (config_.mu1p * delta(c, kti) + config_.mu2p * delta(c, cprev) +
                               config_.mu3p * delta(c, cprev));
      child.depth = cur.depth + 1;
      child.heading = k;
      child.root = cur.root;
      child.parent = id;
      const int ktc = sector_of(std::atan2(target.y - child.p.y, target.x - child.p.x));
      child.f = child.g + lam * config_.discount * mu_sum_p * delta(ktc, c);
      if (seen.count(key(child.p, child.heading)) != 0) continue;
      nodes.push_back(child);
      open.push(static_cast<int>(nodes.size()) - 1);
    }
  }
  const int chosen = best >= 0 ? best : deepest;
  const Node& end = nodes[static_cast<std::size_t>(chosen)];
  decision.found = true;
  decision.heading_index = end.root;
  decision.heading_rad = NormalizeAngle(heading_yaw(end.root));
  decision.depth_reached = end.depth;
  decision.expansions = expansions;
  for (int i = chosen; i >= 0; i = nodes[static_cast<std::size_t>(i)].parent) {
    decision.branch.push_back(nodes[static_cast<std::size_t>(i)].p);
  }
  std::reverse(decision.branch.begin(), decision.branch.end());
  last_choice_ = end.root;
  return decision;
}

}  // namespace reasonnavi::executor
