// reasoning's DecisionStore over the bundle's goal store, call log and decision log, and the
// decisions listing.
#include "reasonnavi/reasoning/bundle_store.hpp"

#include <algorithm>

#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/cache/decision_store.hpp"
#include "reasonnavi/cache/redact.hpp"
#include "reasonnavi/core/hash.hpp"

namespace reasonnavi::reasoning {
namespace {

// The decision's ranked fall-backs as stored: its node alternatives (with room, number and
// position from the site), then the chosen candidate's room alternatives.
std::vector<cache::DecisionAlternative> Alternatives(const Decision& d, const SiteMap& site) {
  std::vector<cache::DecisionAlternative> out;
  for (NodeId n : d.alternatives) {
    if (!n.valid() || static_cast<std::size_t>(n.value) >= site.nodes.size()) continue;
    const NavNode& node = site.nodes[static_cast<std::size_t>(n.value)];
    out.push_back({.node = n, .room = node.room, .number = node.number, .position = node.position});
  }
  for (RoomId r : d.chosen.room_alternatives) out.push_back({.room = r});
  return out;
}

Result<MapId> PickMap(const cache::Bundle& bundle, std::string_view map_name) {
  if (!map_name.empty()) return bundle.FindMap(map_name);
  RN_ASSIGN_OR_RETURN(std::vector<cache::MapSummary> maps, bundle.ListMaps());
  if (maps.empty()) {
    return MakeError(ErrorCode::kFailedPrecondition, "bundle ", bundle.path().string(),
                     " holds no maps (run reasonnavi preprocess first)");
  }
  if (maps.size() > 1) {
    std::string names;
    for (const auto& m : maps) names += (names.empty() ? "" : ", ") + m.name;
    return MakeError(ErrorCode::kInvalidArgument, "bundle ", bundle.path().string(),
                     " holds several maps (", names, "): choose one with --map NAME");
  }
  return maps.front().id;
}

}  // namespace

struct BundleDecisionStore::Impl {
  cache::Bundle bundle;
  std::unique_ptr<cache::GoalStore> goals;
  std::unique_ptr<cache::CallLog> calls;
  std::unique_ptr<cache::DecisionLog> decisions;
  MapId map;
  SiteMap site;
  std::string map_hash;
  std::vector<std::string> secrets;
  std::mutex mutex;
};

BundleDecisionStore::BundleDecisionStore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
BundleDecisionStore::~BundleDecisionStore() = default;

Result<std::unique_ptr<BundleDecisionStore>> BundleDecisionStore::Open(
    const std::filesystem::path& path, std::string_view map_name, bool read_only) {
  RN_ASSIGN_OR_RETURN(cache::Bundle bundle,
                      cache::Bundle::Open(path, read_only ? cache::OpenMode::kReadOnly
                                                          : cache::OpenMode::kReadWrite));
  RN_ASSIGN_OR_RETURN(MapId map, PickMap(bundle, map_name));
  RN_ASSIGN_OR_RETURN(SiteMap site, bundle.GetMap(map));
  RN_ASSIGN_OR_RETURN(cache::MapSummary summary, bundle.GetMapSummary(map));
  auto impl = std::unique_ptr<Impl>(new Impl{.bundle = std::move(bundle)});
  impl->goals = std::make_unique<cache::GoalStore>(impl->bundle);
  impl->calls = std::make_unique<cache::CallLog>(impl->bundle);
  impl->decisions = std::make_unique<cache::DecisionLog>(impl->bundle);
  impl->map = map;
  impl->site = std::move(site);
  impl->map_hash = summary.content_sha256;
  return std::unique_ptr<BundleDecisionStore>(new BundleDecisionStore(std::move(impl)));
}

const SiteMap& BundleDecisionStore::site() const { return impl_->site; }
MapId BundleDecisionStore::map_id() const { return impl_->map; }
const std::string& BundleDecisionStore::map_hash() const { return impl_->map_hash; }

void BundleDecisionStore::AddKnownSecret(std::string secret) {
  std::lock_guard lock(impl_->mutex);
  if (!secret.empty()) impl_->secrets.push_back(std::move(secret));
}

Result<std::optional<CallRecord>> BundleDecisionStore::FindCall(const std::string& cache_key) {
  std::lock_guard lock(impl_->mutex);
  return impl_->calls->FindCall(cache_key);
}

Result<bool> BundleDecisionStore::HasDecision(const std::string& decision_key) {
  std::lock_guard lock(impl_->mutex);
  RN_ASSIGN_OR_RETURN(std::optional<cache::Decision> hit,
                      impl_->decisions->FindDecisionByKey(decision_key));
  return hit.has_value();
}

Status BundleDecisionStore::SaveDecision(const Decision& d) {
  std::lock_guard lock(impl_->mutex);
  cache::Goal goal;
  goal.map = impl_->map;
  goal.kind = d.goal.kind;
  goal.text = d.goal.kind == GoalKind::kText ? d.goal.text : d.goal.category;
  if (d.goal.kind == GoalKind::kImage) {
    goal.image = d.goal.image_png;
    goal.image_sha256 = Sha256Hex(d.goal.image_png);
  }
  RN_ASSIGN_OR_RETURN(GoalId goal_id, impl_->goals->PutGoal(goal));

  cache::Decision out;
  out.goal = goal_id;
  out.decision_key = d.decision_key;
  // A builtin:prior-only decision used no MLLM strategy: say so.
  const bool prior_only =
      !d.runs.empty() && std::all_of(d.runs.begin(), d.runs.end(), [](const ReasonerRun& r) {
        return r.reasoner == "builtin:prior";
      });
  out.strategy = prior_only ? "builtin_prior" : std::string(StrategyName(d.strategy));
  out.reasoners = d.reasoners;
  out.judge = d.judge;
  out.agreed = d.agreed;
  out.template_version = d.template_version;
  out.num_calls = static_cast<int>(d.calls.size());
  for (const CallRecord& c : d.calls) {
    out.tokens_in += c.tokens_in;
    out.tokens_out += c.tokens_out;
  }
  if (d.outcome == ReasonOutcome::kAnswered) {
    out.status = cache::DecisionStatus::kOk;
    out.room = d.chosen.room;
    out.node = d.chosen.node;
    out.position = d.chosen.position;
    out.alternatives = Alternatives(d, impl_->site);
    out.reasoning = cache::RedactSecrets(d.chosen.text, impl_->secrets);
    if (d.runs.size() > 1) {
      std::string all;
      for (const ReasonerRun& run : d.runs) {
        all += "[" + run.reasoner + "] " +
               (run.outcome == ReasonOutcome::kAnswered ? run.candidate.text
                                                        : "failed: " + run.failure) +
               "\n\n";
      }
      out.reasoning = cache::RedactSecrets(all, impl_->secrets);
    }
  } else {
    out.status = cache::DecisionStatus::kFailed;
    out.error = cache::RedactSecrets(d.failure.empty() ? "failed" : d.failure, impl_->secrets);
  }
  // Calls with their roles: each reasoner's calls in order, then the discriminator's.
  std::vector<std::pair<CallRecord, std::string>> calls;
  std::size_t counted = 0;
  for (const ReasonerRun& run : d.runs) {
    for (const CallRecord& c : run.calls) {
      calls.emplace_back(cache::RedactCall(c, impl_->secrets), "reasoner:" + run.reasoner);
      ++counted;
    }
  }
  for (std::size_t i = counted; i < d.calls.size(); ++i) {
    calls.emplace_back(cache::RedactCall(d.calls[i], impl_->secrets), "judge");
  }
  RN_ASSIGN_OR_RETURN(cache::DecisionId id, impl_->decisions->RecordDecisionWithCalls(out, calls));
  (void)id;
  return OkStatus();
}

Status BundleDecisionStore::IntegrityCheck() {
  std::lock_guard lock(impl_->mutex);
  return impl_->bundle.IntegrityCheck();
}

Result<std::vector<DecisionRow>> ListDecisionRows(const std::filesystem::path& path,
                                                  std::string_view map_name) {
  RN_ASSIGN_OR_RETURN(cache::Bundle bundle, cache::Bundle::Open(path, cache::OpenMode::kReadOnly));
  RN_ASSIGN_OR_RETURN(MapId map, PickMap(bundle, map_name));
  RN_ASSIGN_OR_RETURN(SiteMap site, bundle.GetMap(map));
  cache::GoalStore goal_store(bundle);
  cache::DecisionLog store(bundle);
  RN_ASSIGN_OR_RETURN(std::vector<cache::Goal> goals, goal_store.ListGoals(map));
  std::vector<DecisionRow> rows;
  for (const cache::Goal& goal : goals) {
    DecisionRow row;
    row.kind = std::string(GoalKindName(goal.kind));
    row.goal = goal.kind == GoalKind::kImage ? "image:" + goal.image_sha256.substr(0, 8) +
                                                   (goal.text.empty() ? "" : " (" + goal.text + ")")
                                             : goal.text;
    RN_ASSIGN_OR_RETURN(std::vector<cache::Decision> decisions, store.DecisionsForGoal(goal.id));
    const cache::Decision* shown = decisions.empty() ? nullptr : &decisions.back();
    auto waypoint = store.WaypointLookup(map, goal.id);
    if (waypoint) {
      row.source = std::string(cache::WaypointSourceName(waypoint->source));
      row.status = waypoint->source == cache::WaypointSource::kDecision ? "ok" : row.source;
      row.has_position = true;
      row.x = waypoint->position.x;
      row.y = waypoint->position.y;
      if (waypoint->room.valid()) row.room_number = static_cast<int>(waypoint->room.value) + 1;
      if (waypoint->node.valid() &&
          static_cast<std::size_t>(waypoint->node.value) < site.nodes.size()) {
        row.node_id = waypoint->node.value;
        row.node_number = site.nodes[static_cast<std::size_t>(waypoint->node.value)].number;
      }
      if (waypoint->decision) {
        for (const auto& dec : decisions) {
          if (dec.id == *waypoint->decision) shown = &dec;
        }
      }
    } else if (shown != nullptr) {
      row.source = "none";
      row.status = shown->status == cache::DecisionStatus::kFailed ? "failed"
                   : shown->stale                                  ? "stale"
                   : shown->verdict == cache::Verdict::kReject     ? "rejected"
                                                                   : "unusable";
      row.error = shown->error;
    }
    if (shown != nullptr) {
      for (const std::string& r : shown->reasoners)
        row.models += (row.models.empty() ? "" : "+") + r;
      if (!shown->judge.empty()) row.models += " judge=" + shown->judge;
      row.strategy = shown->strategy;
      row.agreed = shown->agreed;
      row.calls = shown->num_calls;
      row.tokens_in = shown->tokens_in;
      row.tokens_out = shown->tokens_out;
    }
    if (row.room_number > 0 && static_cast<std::size_t>(row.room_number - 1) < site.rooms.size()) {
      const Room& room = site.rooms[static_cast<std::size_t>(row.room_number - 1)];
      row.room_name = !room.name.empty() ? room.name : room.type;
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace reasonnavi::reasoning
