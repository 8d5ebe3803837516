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

// Rounds a non-negative sector coordinate to the nearest sector.
constexpr double kRoundToNearest = 0.5;

std::vector<std::uint8_t> Threshold(const std::vector<double>& histogram, double tau) {
  std::vector<std::uint8_t> b(histogram.size(), 0);
  for (std::size_t k = 0; k < histogram.size(); ++k) b[k] = histogram[k] > tau ? 1 : 0;
  return b;
}

// Sector and heading arithmetic: `sectors` histogram sectors, `headings` reachable headings
// counted from `origin_rad`.
struct HeadingGrid {
  HeadingGrid(const VfhConfig& c, double origin)
      : sectors(c.sectors),
        headings(c.headings),
        alpha(kTwoPi / c.sectors),
        heading_step(kTwoPi / c.headings),
        origin_rad(origin) {}
  int SectorOf(double yaw) const {
    return static_cast<int>(Wrap2Pi(yaw) / alpha + kRoundToNearest) % sectors;
  }
  // Circular distance between two sectors.
  int Delta(int a, int b) const {
    const int d = std::abs(a - b) % sectors;
    return std::min(d, sectors - d);
  }
  double Yaw(int k) const { return origin_rad + k * heading_step; }
  int Sector(int k) const { return SectorOf(Yaw(k)); }
  int TargetSector(Point2 p, Point2 target) const {
    return SectorOf(std::atan2(target.y - p.y, target.x - p.x));
  }

  int sectors;
  int headings;
  double alpha;         // Sector width [rad].
  double heading_step;  // Between reachable headings [rad].
  double origin_rad;
};

Point2 StepAlong(double x, double y, double yaw, double step_m) {
  return {x + step_m * std::cos(yaw), y + step_m * std::sin(yaw)};
}

// Candidates at a node: admissible, forward-feasible headings, the best few by alignment with
// the target sector `kt` (then with the `current` sector).
std::vector<int> Candidates(const HeadingGrid& grid, const VfhConfig& config, const CostMap& cost,
                            Point2 p, const std::vector<std::uint8_t>& binary, int kt,
                            int current) {
  std::vector<std::pair<int, int>> ranked;  // (alignment penalty, heading)
  for (int k = 0; k < grid.headings; ++k) {
    const int c = grid.Sector(k);
    if (binary[static_cast<std::size_t>(c)] != 0) continue;
    const Point2 q = StepAlong(p.x, p.y, grid.Yaw(k), config.step_m);
    if (!cost.SegmentValid(p, q, config.feasibility_relax_m)) continue;
    ranked.emplace_back(grid.Delta(c, kt) * config.candidate_target_weight + grid.Delta(c, current),
                        k);
  }
  std::sort(ranked.begin(), ranked.end());
  if (ranked.size() > static_cast<std::size_t>(config.max_candidates))
    ranked.resize(static_cast<std::size_t>(config.max_candidates));
  std::vector<int> out;
  out.reserve(ranked.size());
  for (const auto& [d, k] : ranked) out.push_back(k);
  return out;
}

struct LookAheadNode {
  double f = 0.0;
  double g = 0.0;
  int depth = 0;
  Point2 p;
  int heading = 0;  // Heading index taken to reach this node.
  int root = 0;     // Primary heading of the branch.
  int parent = -1;  // Index into `LookAhead::nodes`.
};

struct LookAhead {
  std::vector<LookAheadNode> nodes;
  int chosen = -1;  // Goal-depth node, else the deepest expanded one.
  int expansions = 0;
};

// Depth-1 nodes of the look-ahead, one per root candidate, in candidate order.
std::vector<LookAheadNode> RootNodes(const HeadingGrid& grid, const VfhConfig& config,
                                     const CostMap& cost, const Pose2& pose, Point2 target,
                                     const std::vector<std::uint8_t>& root_binary,
                                     int current_sector, int prev_sector) {
  const int kt0 = grid.TargetSector(pose.position(), target);
  const double mu_sum_p = config.mu2p + config.mu3p;
  std::vector<LookAheadNode> nodes;
  for (int k : Candidates(grid, config, cost, pose.position(), root_binary, kt0, current_sector)) {
    const int c = grid.Sector(k);
    const double g = config.mu1 * grid.Delta(c, kt0) + config.mu2 * grid.Delta(c, current_sector) +
                     config.mu3 * grid.Delta(c, prev_sector);
    LookAheadNode node{.g = g,
                       .depth = 1,
                       .p = StepAlong(pose.x, pose.y, grid.Yaw(k), config.step_m),
                       .heading = k,
                       .root = k,
                       .parent = -1};
    const int kt1 = grid.TargetSector(node.p, target);
    node.f = g + config.discount * config.discount * mu_sum_p * grid.Delta(kt1, c);
    nodes.push_back(node);
  }
  return nodes;
}

// Children of node `id` (= `cur`), before duplicate merging.
std::vector<LookAheadNode> Children(const HeadingGrid& grid, const VfhConfig& config,
                                    const CostMap& cost, const LookAheadNode& cur, int id,
                                    Point2 target, const std::vector<std::uint8_t>& binary) {
  const int kti = grid.TargetSector(cur.p, target);
  const int cprev = grid.Sector(cur.heading);
  const double lam = std::pow(config.discount, cur.depth);
  const double mu_sum_p = config.mu2p + config.mu3p;
  const std::vector<int> candidates = Candidates(grid, config, cost, cur.p, binary, kti, cprev);
  std::vector<LookAheadNode> children;
  children.reserve(candidates.size());
  for (int k : candidates) {
    const int c = grid.Sector(k);
    LookAheadNode child;
    child.p = StepAlong(cur.p.x, cur.p.y, grid.Yaw(k), config.step_m);
    // theta_eff is the heading itself for a turn-in-place robot.
    child.g = cur.g + lam * (config.mu1p * grid.Delta(c, kti) + config.mu2p * grid.Delta(c, cprev) +
                             config.mu3p * grid.Delta(c, cprev));
    child.depth = cur.depth + 1;
    child.heading = k;
    child.root = cur.root;
    child.parent = id;
    const int ktc = grid.TargetSector(child.p, target);
    child.f = child.g + lam * config.discount * mu_sum_p * grid.Delta(ktc, c);
    children.push_back(child);
  }
  return children;
}

// A* over projected steps from `roots` (non-empty), merging nodes that share a (merge cell,
// heading). `projected_binary(p)` is the binary histogram at p.
template <typename ProjectedBinary>
LookAhead Search(const HeadingGrid& grid, const VfhConfig& config, const CostMap& cost,
                 std::vector<LookAheadNode> roots, Point2 target, double resolution_m,
                 const ProjectedBinary& projected_binary) {
  LookAhead result{.nodes = std::move(roots)};
  std::vector<LookAheadNode>& nodes = result.nodes;
  auto cmp = [&nodes](int a, int b) {
    const LookAheadNode& x = nodes[static_cast<std::size_t>(a)];
    const LookAheadNode& y = nodes[static_cast<std::size_t>(b)];
    return std::tie(x.f, x.depth, x.heading) > std::tie(y.f, y.depth, y.heading);
  };
  std::priority_queue<int, std::vector<int>, decltype(cmp)> open(cmp);
  for (std::size_t i = 0; i < nodes.size(); ++i) open.push(static_cast<int>(i));
  std::set<std::tuple<int, int, int>> seen;
  const double q = std::max(config.merge_cell_min_m, config.merge_cells * resolution_m);
  auto key = [q](Point2 p, int k) {
    return std::make_tuple(static_cast<int>(std::floor(p.x / q)),
                           static_cast<int>(std::floor(p.y / q)), k);
  };
  int deepest = -1;
  while (!open.empty() && result.expansions < config.max_expansions) {
    const int id = open.top();
    open.pop();
    const LookAheadNode cur = nodes[static_cast<std::size_t>(id)];
    if (!seen.insert(key(cur.p, cur.heading)).second) continue;
    ++result.expansions;
    if (deepest < 0 || cur.depth > nodes[static_cast<std::size_t>(deepest)].depth) deepest = id;
    if (cur.depth >= config.depth || Distance(cur.p, target) <= config.step_m) {
      result.chosen = id;
      return result;
    }
    for (const LookAheadNode& child :
         Children(grid, config, cost, cur, id, target, projected_binary(cur.p))) {
      if (seen.count(key(child.p, child.heading)) != 0) continue;
      nodes.push_back(child);
      open.push(static_cast<int>(nodes.size()) - 1);
    }
  }
  result.chosen = deepest;
  return result;
}

VfhDecision Decide(const HeadingGrid& grid, const LookAhead& search) {
  const std::vector<LookAheadNode>& nodes = search.nodes;
  const LookAheadNode& end = nodes[static_cast<std::size_t>(search.chosen)];
  VfhDecision decision;
  decision.found = true;
  decision.heading_index = end.root;
  decision.heading_rad = NormalizeAngle(grid.Yaw(end.root));
  decision.depth_reached = end.depth;
  decision.expansions = search.expansions;
  for (int i = search.chosen; i >= 0; i = nodes[static_cast<std::size_t>(i)].parent) {
    decision.branch.push_back(nodes[static_cast<std::size_t>(i)].p);
  }
  std::reverse(decision.branch.begin(), decision.branch.end());
  return decision;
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
  if (c.candidate_target_weight < 0)
    return bad("candidate_target_weight", c.candidate_target_weight);
  if (c.max_candidates < 1) return bad("max_candidates", c.max_candidates);
  if (!(c.merge_cell_min_m > 0.0)) return bad("merge_cell_min_m", c.merge_cell_min_m);
  if (!(c.merge_cells > 0.0)) return bad("merge_cells", c.merge_cells);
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
  return Threshold(copy.PrimaryHistogram(map, position), config_.tau_high);
}

std::vector<std::uint8_t> VfhStar::UpdateRootBinary(const std::vector<double>& histogram) {
  const int n = config_.sectors;
  if (last_binary_.size() != static_cast<std::size_t>(n))
    last_binary_.assign(static_cast<std::size_t>(n), 0);
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (histogram[i] > config_.tau_high) {
      last_binary_[i] = 1;
    } else if (histogram[i] < config_.tau_low) {
      last_binary_[i] = 0;
    }
  }
  return last_binary_;
}

VfhDecision VfhStar::Select(const OccupancyMap& map, const CostMap& cost, const Pose2& pose,
                            Point2 target, double heading_origin_rad) {
  if (window_.empty() || window_resolution_m_ != map.frame().resolution_m) {
    BuildWindow(map.frame().resolution_m);
  }
  const HeadingGrid grid(config_, heading_origin_rad);
  const std::vector<std::uint8_t> root_binary =
      UpdateRootBinary(PrimaryHistogram(map, pose.position()));
  const int current_sector = grid.SectorOf(pose.yaw);
  const int prev_sector = last_choice_ >= 0 ? grid.Sector(last_choice_) : current_sector;
  std::vector<LookAheadNode> roots =
      RootNodes(grid, config_, cost, pose, target, root_binary, current_sector, prev_sector);
  if (roots.empty()) return VfhDecision{};  // Nothing admissible: the caller recovers.
  // Projected histograms have no hysteresis: the tau_high threshold.
  const auto projected_binary = [&](Point2 p) {
    return Threshold(PrimaryHistogram(map, p), config_.tau_high);
  };
  const LookAhead search = Search(grid, config_, cost, std::move(roots), target,
                                  map.frame().resolution_m, projected_binary);
  VfhDecision decision = Decide(grid, search);
  last_choice_ = decision.heading_index;
  return decision;
}

}  // namespace reasonnavi::executor
