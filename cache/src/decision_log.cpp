#include "reasonnavi/cache/decision_log.hpp"

#include <sqlite3.h>

#include <string>
#include <utility>

#include "bundle_state.hpp"
#include "codec.hpp"
#include "sqlite_db.hpp"
#include "store_common.hpp"

namespace reasonnavi::cache {
namespace {

using detail::OptId;
using sql::CachedStatement;
using sql::Connection;
using sql::Statement;
using sql::Transaction;

std::optional<Verdict> ParseVerdict(const std::string& name) {
  if (name == "approve") return Verdict::kApprove;
  if (name == "reject") return Verdict::kReject;
  return std::nullopt;
}

// The checks RecordDecision makes before writing: required fields by status, and a room and
// node that exist on the goal's map.
Status CheckDecision(Connection& db, std::int64_t map_id, const Decision& decision) {
  if (decision.status == DecisionStatus::kOk && !decision.position.has_value()) {
    return MakeError(ErrorCode::kInvalidArgument, "decision.position is required for status ok");
  }
  if (decision.status == DecisionStatus::kFailed && decision.error.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "decision.error is required for status failed");
  }
  if (decision.room.valid()) {
    RN_ASSIGN_OR_RETURN(std::int64_t rooms, detail::RoomCount(db, map_id));
    if (decision.room.value >= rooms) {
      return MakeError(ErrorCode::kInvalidArgument, "decision.room ", decision.room.value,
                       " is outside 0..", rooms - 1);
    }
  }
  if (decision.node.valid()) {
    RN_ASSIGN_OR_RETURN(CachedStatement node,
                        db.Cached("SELECT 1 FROM nodes WHERE map_id = ?1 AND node = ?2"));
    node->Bind(1, map_id).Bind(2, decision.node.value);
    RN_ASSIGN_OR_RETURN(bool found, node->Step());
    if (!found) {
      return MakeError(ErrorCode::kInvalidArgument, "decision.node ", decision.node.value,
                       " is not a node of map ", map_id);
    }
  }
  return OkStatus();
}

Result<std::int64_t> InsertDecisionRow(Connection& db, const Decision& decision,
                                       const std::string& map_sha256, int num_calls) {
  RN_ASSIGN_OR_RETURN(
      CachedStatement stmt,
      db.Cached("INSERT INTO decisions(goal_id, map_sha256, decision_key, strategy, reasoners, "
                "judge, room, node, x, y, agreed, num_calls, tokens_in, tokens_out, status, "
                "error, reasoning, template_version) VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, "
                "?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18)"));
  std::optional<double> x;
  std::optional<double> y;
  if (decision.position) {
    x = decision.position->x;
    y = decision.position->y;
  }
  stmt->Bind(1, decision.goal.value)
      .Bind(2, map_sha256)
      .Bind(3, decision.decision_key)
      .Bind(4, decision.strategy)
      .Bind(5, codec::EncodeStringArray(decision.reasoners))
      .Bind(6, decision.judge)
      .Bind(7, OptId(decision.room.value))
      .Bind(8, OptId(decision.node.value))
      .Bind(9, x)
      .Bind(10, y)
      .Bind(11, decision.agreed ? 1 : 0)
      .Bind(12, num_calls)
      .Bind(13, decision.tokens_in)
      .Bind(14, decision.tokens_out)
      .Bind(15, decision.status == DecisionStatus::kOk ? "ok" : "failed")
      .Bind(16, decision.error)
      .Bind(17, decision.reasoning)
      .Bind(18, decision.template_version);
  RN_RETURN_IF_ERROR(stmt->Run());
  return sqlite3_last_insert_rowid(db.handle());
}

Status InsertAlternatives(Connection& db, std::int64_t decision_id,
                          const std::vector<DecisionAlternative>& alternatives) {
  RN_ASSIGN_OR_RETURN(
      CachedStatement stmt,
      db.Cached("INSERT INTO decision_alternatives(decision_id, ordinal, node, room, number, x, "
                "y) VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7)"));
  for (std::size_t i = 0; i < alternatives.size(); ++i) {
    const DecisionAlternative& alternative = alternatives[i];
    std::optional<double> x;
    std::optional<double> y;
    if (alternative.position) {
      x = alternative.position->x;
      y = alternative.position->y;
    }
    stmt->Bind(1, decision_id)
        .Bind(2, static_cast<std::int64_t>(i))
        .Bind(3, OptId(alternative.node.value))
        .Bind(4, OptId(alternative.room.value))
        .Bind(5, alternative.number)
        .Bind(6, x)
        .Bind(7, y);
    RN_RETURN_IF_ERROR(stmt->Run());
  }
  return OkStatus();
}

Status InsertCallLinks(Connection& db, std::int64_t decision_id,
                       const std::vector<DecisionCallLink>& links) {
  RN_ASSIGN_OR_RETURN(CachedStatement exists, db.Cached("SELECT 1 FROM calls WHERE id = ?1"));
  RN_ASSIGN_OR_RETURN(CachedStatement link,
                      db.Cached("INSERT INTO decision_calls(decision_id, ordinal, call_id, role) "
                                "VALUES(?1, ?2, ?3, ?4)"));
  for (std::size_t i = 0; i < links.size(); ++i) {
    exists->Bind(1, links[i].call.value);
    RN_ASSIGN_OR_RETURN(bool found, exists->Step());
    exists->Reset();
    if (!found) {
      return MakeError(ErrorCode::kNotFound, db.path().string(), ": decision links call ",
                       links[i].call.value, ", which does not exist");
    }
    link->Bind(1, decision_id)
        .Bind(2, static_cast<std::int64_t>(i))
        .Bind(3, links[i].call.value)
        .Bind(4, links[i].role);
    RN_RETURN_IF_ERROR(link->Run());
  }
  return OkStatus();
}

// The decision row, its alternatives and its links, inside the caller's transaction.
Result<DecisionId> InsertDecision(Connection& db, const Decision& decision,
                                  const std::vector<DecisionCallLink>& links) {
  RN_ASSIGN_OR_RETURN(std::int64_t map_id, detail::GoalMap(db, decision.goal));
  RN_RETURN_IF_ERROR(CheckDecision(db, map_id, decision));
  RN_ASSIGN_OR_RETURN(std::string map_sha256, detail::MapContentHash(db, map_id));
  const int num_calls =
      decision.num_calls > 0 ? decision.num_calls : static_cast<int>(links.size());
  RN_ASSIGN_OR_RETURN(std::int64_t id, InsertDecisionRow(db, decision, map_sha256, num_calls));
  RN_RETURN_IF_ERROR(InsertAlternatives(db, id, decision.alternatives));
  RN_RETURN_IF_ERROR(InsertCallLinks(db, id, links));
  return DecisionId{id};
}

Result<std::vector<DecisionAlternative>> ReadAlternatives(Connection& db,
                                                          std::int64_t decision_id) {
  RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                      db.Cached("SELECT node, room, number, x, y FROM decision_alternatives "
                                "WHERE decision_id = ?1 ORDER BY ordinal"));
  stmt->Bind(1, decision_id);
  std::vector<DecisionAlternative> alternatives;
  while (true) {
    RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
    if (!row) break;
    DecisionAlternative alternative{.node = NodeId{stmt->OptInt(0).value_or(-1)},
                                    .room = RoomId{stmt->OptInt(1).value_or(-1)},
                                    .number = static_cast<int>(stmt->Int(2))};
    if (!stmt->IsNull(3) && !stmt->IsNull(4)) {
      alternative.position = Point2{.x = stmt->Real(3), .y = stmt->Real(4)};
    }
    alternatives.push_back(alternative);
  }
  return alternatives;
}

Result<std::vector<DecisionCallLink>> ReadCallLinks(Connection& db, std::int64_t decision_id) {
  RN_ASSIGN_OR_RETURN(CachedStatement links,
                      db.Cached("SELECT call_id, role FROM decision_calls WHERE decision_id = ?1 "
                                "ORDER BY ordinal"));
  links->Bind(1, decision_id);
  std::vector<DecisionCallLink> out;
  while (true) {
    RN_ASSIGN_OR_RETURN(bool row, links->Step());
    if (!row) break;
    out.push_back(DecisionCallLink{.call = CallId{links->Int(0)}, .role = links->Text(1)});
  }
  return out;
}

constexpr const char* kDecisionSelect =
    "SELECT d.id, d.goal_id, d.decision_key, d.strategy, d.reasoners, d.judge, d.room, d.node, "
    "d.x, d.y, d.agreed, d.num_calls, d.tokens_in, d.tokens_out, d.status, d.error, "
    "d.reasoning, d.template_version, d.map_sha256, d.needs_rereasoning, d.created_utc, "
    "d.map_sha256 <> m.content_sha256, "
    "(SELECT v.verdict FROM verdicts v WHERE v.decision_id = d.id ORDER BY v.id DESC LIMIT 1) "
    "FROM decisions d JOIN goals g ON g.id = d.goal_id JOIN maps m ON m.id = g.map_id ";

// One row of kDecisionSelect; the statement must stay on that row.
Result<Decision> ReadDecisionRow(const Statement& stmt) {
  Decision decision;
  decision.id = DecisionId{stmt.Int(0)};
  decision.goal = GoalId{stmt.Int(1)};
  decision.decision_key = stmt.Text(2);
  decision.strategy = stmt.Text(3);
  auto reasoners = codec::DecodeStringArray(stmt.Text(4));
  if (!reasoners) return WithContext(std::move(reasoners).error(), "decisions.reasoners");
  decision.reasoners = std::move(*reasoners);
  decision.judge = stmt.Text(5);
  decision.room = RoomId{stmt.OptInt(6).value_or(-1)};
  decision.node = NodeId{stmt.OptInt(7).value_or(-1)};
  if (!stmt.IsNull(8) && !stmt.IsNull(9))
    decision.position = Point2{.x = stmt.Real(8), .y = stmt.Real(9)};
  decision.agreed = stmt.Int(10) != 0;
  decision.num_calls = static_cast<int>(stmt.Int(11));
  decision.tokens_in = stmt.Int(12);
  decision.tokens_out = stmt.Int(13);
  decision.status = stmt.Text(14) == "ok" ? DecisionStatus::kOk : DecisionStatus::kFailed;
  decision.error = stmt.Text(15);
  decision.reasoning = stmt.Text(16);
  decision.template_version = stmt.Text(17);
  decision.map_sha256 = stmt.Text(18);
  decision.needs_rereasoning = stmt.Int(19) != 0;
  decision.created_utc = stmt.Text(20);
  decision.stale = stmt.Int(21) != 0;
  if (!stmt.IsNull(22)) decision.verdict = ParseVerdict(stmt.Text(22));
  return decision;
}

Result<Decision> ReadDecision(Connection& db, const Statement& stmt) {
  RN_ASSIGN_OR_RETURN(Decision decision, ReadDecisionRow(stmt));
  RN_ASSIGN_OR_RETURN(decision.alternatives, ReadAlternatives(db, decision.id.value));
  RN_ASSIGN_OR_RETURN(decision.calls, ReadCallLinks(db, decision.id.value));
  return decision;
}

Result<std::vector<Decision>> ReadDecisions(Connection& db, const std::string& where,
                                            std::int64_t key) {
  RN_ASSIGN_OR_RETURN(CachedStatement stmt, db.Cached(std::string(kDecisionSelect) + where));
  stmt->Bind(1, key);
  std::vector<Decision> decisions;
  while (true) {
    RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
    if (!row) break;
    RN_ASSIGN_OR_RETURN(Decision decision, ReadDecision(db, *stmt));
    decisions.push_back(std::move(decision));
  }
  return decisions;
}

// The goal's latest override on the map's current content, if any.
Result<std::optional<Waypoint>> OverrideWaypoint(Connection& db, MapId map, GoalId goal) {
  RN_ASSIGN_OR_RETURN(
      CachedStatement stmt,
      db.Cached("SELECT o.decision_id, o.node, o.room, o.x, o.y FROM overrides o JOIN maps m ON "
                "m.id = ?2 WHERE o.goal_id = ?1 AND o.map_sha256 = m.content_sha256 "
                "ORDER BY o.id DESC LIMIT 1"));
  stmt->Bind(1, goal.value).Bind(2, map.value);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) return std::optional<Waypoint>();
  Waypoint waypoint;
  waypoint.source = WaypointSource::kOverride;
  waypoint.goal = goal;
  if (!stmt->IsNull(0)) waypoint.decision = DecisionId{stmt->Int(0)};
  waypoint.node = NodeId{stmt->Int(1)};
  waypoint.room = RoomId{stmt->OptInt(2).value_or(-1)};
  waypoint.position = Point2{.x = stmt->Real(3), .y = stmt->Real(4)};
  return std::optional<Waypoint>(std::move(waypoint));
}

// The latest approved decision, else the latest ok one that was not rejected, if any.
Result<std::optional<Waypoint>> DecisionWaypoint(Connection& db, MapId map, GoalId goal) {
  RN_ASSIGN_OR_RETURN(
      CachedStatement stmt,
      db.Cached("SELECT id, room, node, x, y, needs_rereasoning, verdict FROM ("
                "SELECT d.id, d.room, d.node, d.x, d.y, d.needs_rereasoning, "
                "(SELECT v.verdict FROM verdicts v WHERE v.decision_id = d.id ORDER BY v.id DESC "
                "LIMIT 1) AS verdict FROM decisions d JOIN maps m ON m.id = ?2 WHERE d.goal_id = "
                "?1 AND d.status = 'ok' AND d.map_sha256 = m.content_sha256) WHERE "
                "coalesce(verdict, '') <> 'reject' ORDER BY coalesce(verdict = 'approve', 0) "
                "DESC, id DESC LIMIT 1"));
  stmt->Bind(1, goal.value).Bind(2, map.value);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) return std::optional<Waypoint>();
  Waypoint waypoint;
  waypoint.goal = goal;
  waypoint.decision = DecisionId{stmt->Int(0)};
  waypoint.room = RoomId{stmt->OptInt(1).value_or(-1)};
  waypoint.node = NodeId{stmt->OptInt(2).value_or(-1)};
  waypoint.position = Point2{.x = stmt->Real(3), .y = stmt->Real(4)};
  waypoint.needs_rereasoning = stmt->Int(5) != 0;
  waypoint.source =
      stmt->Text(6) == "approve" ? WaypointSource::kApproved : WaypointSource::kDecision;
  RN_ASSIGN_OR_RETURN(waypoint.alternatives, ReadAlternatives(db, waypoint.decision->value));
  return std::optional<Waypoint>(std::move(waypoint));
}

}  // namespace

std::string_view VerdictName(Verdict verdict) {
  return verdict == Verdict::kApprove ? "approve" : "reject";
}

std::string_view WaypointSourceName(WaypointSource source) {
  switch (source) {
    case WaypointSource::kOverride:
      return "override";
    case WaypointSource::kApproved:
      return "approved";
    case WaypointSource::kDecision:
      return "decision";
  }
  return "decision";
}

DecisionLog::DecisionLog(Bundle& bundle) : state_(&bundle.state()) {}

Result<DecisionId> DecisionLog::RecordDecision(const Decision& decision,
                                               const std::vector<DecisionCallLink>& links) {
  RN_RETURN_IF_ERROR(state_->RequireWritable("record a decision"));
  RN_ASSIGN_OR_RETURN(Transaction txn, Transaction::Begin(*state_->db));
  RN_ASSIGN_OR_RETURN(DecisionId id, InsertDecision(*state_->db, decision, links));
  RN_RETURN_IF_ERROR(txn.Commit());
  return id;
}

Result<DecisionId> DecisionLog::RecordDecisionWithCalls(
    const Decision& decision, const std::vector<std::pair<CallRecord, std::string>>& calls) {
  RN_RETURN_IF_ERROR(state_->RequireWritable("record a decision"));
  RN_ASSIGN_OR_RETURN(Transaction txn, Transaction::Begin(*state_->db));
  std::vector<DecisionCallLink> links;
  for (const auto& [call, role] : calls) {
    RN_ASSIGN_OR_RETURN(CallId id, detail::InsertCall(*state_->db, call));
    links.push_back(DecisionCallLink{.call = id, .role = role});
  }
  RN_ASSIGN_OR_RETURN(DecisionId id, InsertDecision(*state_->db, decision, links));
  RN_RETURN_IF_ERROR(txn.Commit());
  return id;
}

Result<Decision> DecisionLog::GetDecision(DecisionId id) const {
  RN_ASSIGN_OR_RETURN(std::vector<Decision> decisions,
                      ReadDecisions(*state_->db, "WHERE d.id = ?1", id.value));
  if (decisions.empty()) {
    return MakeError(ErrorCode::kNotFound, state_->path.string(), ": no decision ", id.value);
  }
  return std::move(decisions.front());
}

Result<std::vector<Decision>> DecisionLog::ListDecisions(MapId map) const {
  return ReadDecisions(*state_->db, "WHERE g.map_id = ?1 ORDER BY d.id", map.value);
}

Result<std::vector<Decision>> DecisionLog::DecisionsForGoal(GoalId goal) const {
  return ReadDecisions(*state_->db, "WHERE d.goal_id = ?1 ORDER BY d.id", goal.value);
}

Result<std::optional<Decision>> DecisionLog::FindDecisionByKey(
    std::string_view decision_key) const {
  Connection& db = *state_->db;
  RN_ASSIGN_OR_RETURN(
      CachedStatement stmt,
      db.Cached(std::string(kDecisionSelect) +
                "WHERE d.decision_key = ?1 AND d.status = 'ok' AND "
                "d.map_sha256 = m.content_sha256 AND coalesce((SELECT v.verdict FROM verdicts v "
                "WHERE v.decision_id = d.id ORDER BY v.id DESC LIMIT 1), '') <> 'reject' "
                "ORDER BY d.id DESC LIMIT 1"));
  if (decision_key.empty()) return std::optional<Decision>();
  stmt->Bind(1, decision_key);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) return std::optional<Decision>();
  RN_ASSIGN_OR_RETURN(Decision decision, ReadDecision(db, *stmt));
  return std::optional<Decision>(std::move(decision));
}

Result<Waypoint> DecisionLog::WaypointLookup(MapId map, GoalId goal) const {
  Connection& db = *state_->db;
  RN_ASSIGN_OR_RETURN(std::int64_t goal_map, detail::GoalMap(db, goal));
  if (goal_map != map.value) {
    return MakeError(ErrorCode::kNotFound, state_->path.string(), ": goal ", goal.value,
                     " is on map ", goal_map, ", not map ", map.value);
  }
  RN_ASSIGN_OR_RETURN(std::optional<Waypoint> overridden, OverrideWaypoint(db, map, goal));
  if (overridden) return std::move(*overridden);
  RN_ASSIGN_OR_RETURN(std::optional<Waypoint> decided, DecisionWaypoint(db, map, goal));
  if (decided) return std::move(*decided);
  return MakeError(ErrorCode::kNotFound, state_->path.string(), ": goal ", goal.value,
                   " has no usable waypoint (no override, and no ok decision on the current "
                   "map content that was not rejected)");
}

}  // namespace reasonnavi::cache
