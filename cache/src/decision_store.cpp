#include "reasonnavi/cache/decision_store.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <utility>

#include "bundle_state.hpp"
#include "codec.hpp"
#include "reasonnavi/core/hash.hpp"
#include "sqlite_db.hpp"

namespace reasonnavi::cache {
namespace {

using sql::CachedStatement;
using sql::Connection;
using sql::Statement;
using sql::Transaction;

std::optional<std::int64_t> OptId(std::int64_t value) {
  if (value < 0) return std::nullopt;
  return value;
}

Result<GoalKind> ParseGoalKind(const std::string& name) {
  if (name == "object") return GoalKind::kObject;
  if (name == "text") return GoalKind::kText;
  if (name == "image") return GoalKind::kImage;
  return MakeError(ErrorCode::kDataLoss, "goals.kind: unknown value '", name, "'");
}

std::optional<Verdict> ParseVerdict(const std::string& name) {
  if (name == "approve") return Verdict::kApprove;
  if (name == "reject") return Verdict::kReject;
  return std::nullopt;
}

// Values of API-key environment variables, scrubbed from every stored call as a safety net.
std::vector<std::string> EnvironmentSecrets() {
  std::vector<std::string> secrets;
  for (const char* name : {"OPENAI_API_KEY", "ANTHROPIC_API_KEY", "GEMINI_API_KEY",
                           "GOOGLE_API_KEY", "OLLAMA_API_KEY", "REASONNAVI_API_KEY"}) {
    const char* value = std::getenv(name);
    if (value != nullptr && std::string_view(value).size() >= 8) secrets.emplace_back(value);
  }
  return secrets;
}

Status Audit(Connection& db, std::int64_t map_id, std::string_view what, std::string_view target,
             std::string_view old_value, std::string_view new_value, std::string_view note) {
  RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                      db.Cached("INSERT INTO audit(map_id, what, target, old_value, new_value, "
                                "note) VALUES(?1, ?2, ?3, ?4, ?5, ?6)"));
  stmt->Bind(1, map_id)
      .Bind(2, what)
      .Bind(3, target)
      .Bind(4, old_value)
      .Bind(5, new_value)
      .Bind(6, note);
  return stmt->Run();
}

std::string Target(std::string_view kind, std::int64_t id) {
  std::string out(kind);
  out += ':';
  out += std::to_string(id);
  return out;
}

Result<std::int64_t> GoalMap(Connection& db, GoalId goal) {
  RN_ASSIGN_OR_RETURN(CachedStatement stmt, db.Cached("SELECT map_id FROM goals WHERE id = ?1"));
  stmt->Bind(1, goal.value);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) return MakeError(ErrorCode::kNotFound, db.path().string(), ": no goal ", goal.value);
  return stmt->Int(0);
}

Result<std::string> MapContentHash(Connection& db, std::int64_t map_id) {
  RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                      db.Cached("SELECT content_sha256 FROM maps WHERE id = ?1"));
  stmt->Bind(1, map_id);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) return MakeError(ErrorCode::kNotFound, db.path().string(), ": no map with id ", map_id);
  return stmt->Text(0);
}

Result<std::int64_t> RoomCount(Connection& db, std::int64_t map_id) {
  RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                      db.Cached("SELECT count(*) FROM rooms WHERE map_id = ?1"));
  stmt->Bind(1, map_id);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  return row ? stmt->Int(0) : 0;
}

constexpr const char* kCallColumns =
    "id, cache_key, ok, provider, endpoint, model_requested, model_reported, request_json, "
    "response_body, http_status, latency_ms, tokens_in, tokens_out, finish_reason, request_id, "
    "error, answer_text, created_utc";

CallRecord ReadCall(const Statement& stmt) {
  CallRecord call;
  call.id = CallId{stmt.Int(0)};
  call.cache_key = stmt.Text(1);
  call.ok = stmt.Int(2) != 0;
  call.provider = stmt.Text(3);
  call.endpoint = stmt.Text(4);
  call.model_requested = stmt.Text(5);
  call.model_reported = stmt.Text(6);
  call.request_json = stmt.Text(7);
  call.response_body = stmt.Text(8);
  call.http_status = static_cast<int>(stmt.Int(9));
  call.latency_ms = stmt.Real(10);
  call.tokens_in = stmt.Int(11);
  call.tokens_out = stmt.Int(12);
  call.finish_reason = stmt.Text(13);
  call.request_id = stmt.Text(14);
  call.error = stmt.Text(15);
  call.answer_text = stmt.Text(16);
  call.created_utc = stmt.Text(17);
  return call;
}

Result<CallId> InsertCall(Connection& db, const CallRecord& call) {
  if (call.cache_key.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "call.cache_key is empty");
  }
  const std::vector<std::string> secrets = EnvironmentSecrets();
  RN_ASSIGN_OR_RETURN(
      CachedStatement stmt,
      db.Cached("INSERT INTO calls(cache_key, ok, provider, endpoint, model_requested, "
                "model_reported, request_json, response_body, http_status, latency_ms, tokens_in, "
                "tokens_out, finish_reason, request_id, error, answer_text) VALUES(?1, ?2, ?3, ?4, "
                "?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16)"));
  stmt->Bind(1, call.cache_key)
      .Bind(2, call.ok ? 1 : 0)
      .Bind(3, call.provider)
      .Bind(4, RedactSecrets(call.endpoint, secrets))
      .Bind(5, call.model_requested)
      .Bind(6, call.model_reported)
      .Bind(7, RedactSecrets(call.request_json, secrets))
      .Bind(8, RedactSecrets(call.response_body, secrets))
      .Bind(9, call.http_status)
      .Bind(10, call.latency_ms)
      .Bind(11, call.tokens_in)
      .Bind(12, call.tokens_out)
      .Bind(13, call.finish_reason)
      .Bind(14, call.request_id)
      .Bind(15, RedactSecrets(call.error, secrets))
      .Bind(16, call.answer_text);
  RN_RETURN_IF_ERROR(stmt->Run());
  return CallId{sqlite3_last_insert_rowid(db.handle())};
}

Result<DecisionId> InsertDecision(Connection& db, const Decision& decision,
                                  const std::vector<DecisionCallLink>& links) {
  RN_ASSIGN_OR_RETURN(std::int64_t map_id, GoalMap(db, decision.goal));
  if (decision.status == DecisionStatus::kOk && !decision.position.has_value()) {
    return MakeError(ErrorCode::kInvalidArgument, "decision.position is required for status ok");
  }
  if (decision.status == DecisionStatus::kFailed && decision.error.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "decision.error is required for status failed");
  }
  if (decision.room.valid()) {
    RN_ASSIGN_OR_RETURN(std::int64_t rooms, RoomCount(db, map_id));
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
  RN_ASSIGN_OR_RETURN(std::string map_sha256, MapContentHash(db, map_id));
  RN_ASSIGN_OR_RETURN(
      CachedStatement stmt,
      db.Cached("INSERT INTO decisions(goal_id, map_sha256, decision_key, strategy, reasoners, "
                "judge, room, node, x, y, alternatives_json, agreed, num_calls, tokens_in, "
                "tokens_out, status, error, reasoning, template_version) VALUES(?1, ?2, ?3, ?4, "
                "?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19)"));
  std::optional<double> x;
  std::optional<double> y;
  if (decision.position) {
    x = decision.position->x;
    y = decision.position->y;
  }
  const int num_calls =
      decision.num_calls > 0 ? decision.num_calls : static_cast<int>(links.size());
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
      .Bind(11, decision.alternatives_json.empty() ? std::string("[]") : decision.alternatives_json)
      .Bind(12, decision.agreed ? 1 : 0)
      .Bind(13, num_calls)
      .Bind(14, decision.tokens_in)
      .Bind(15, decision.tokens_out)
      .Bind(16, decision.status == DecisionStatus::kOk ? "ok" : "failed")
      .Bind(17, decision.error)
      .Bind(18, decision.reasoning)
      .Bind(19, decision.template_version);
  RN_RETURN_IF_ERROR(stmt->Run());
  const std::int64_t id = sqlite3_last_insert_rowid(db.handle());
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
    link->Bind(1, id)
        .Bind(2, static_cast<std::int64_t>(i))
        .Bind(3, links[i].call.value)
        .Bind(4, links[i].role);
    RN_RETURN_IF_ERROR(link->Run());
  }
  return DecisionId{id};
}

constexpr const char* kDecisionSelect =
    "SELECT d.id, d.goal_id, d.decision_key, d.strategy, d.reasoners, d.judge, d.room, d.node, "
    "d.x, d.y, d.alternatives_json, d.agreed, d.num_calls, d.tokens_in, d.tokens_out, d.status, "
    "d.error, d.reasoning, d.template_version, d.map_sha256, d.needs_rereasoning, d.created_utc, "
    "d.map_sha256 <> m.content_sha256, "
    "(SELECT v.verdict FROM verdicts v WHERE v.decision_id = d.id ORDER BY v.id DESC LIMIT 1) "
    "FROM decisions d JOIN goals g ON g.id = d.goal_id JOIN maps m ON m.id = g.map_id ";

Result<Decision> ReadDecision(Connection& db, const Statement& stmt) {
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
  decision.alternatives_json = stmt.Text(10);
  decision.agreed = stmt.Int(11) != 0;
  decision.num_calls = static_cast<int>(stmt.Int(12));
  decision.tokens_in = stmt.Int(13);
  decision.tokens_out = stmt.Int(14);
  decision.status = stmt.Text(15) == "ok" ? DecisionStatus::kOk : DecisionStatus::kFailed;
  decision.error = stmt.Text(16);
  decision.reasoning = stmt.Text(17);
  decision.template_version = stmt.Text(18);
  decision.map_sha256 = stmt.Text(19);
  decision.needs_rereasoning = stmt.Int(20) != 0;
  decision.created_utc = stmt.Text(21);
  decision.stale = stmt.Int(22) != 0;
  if (!stmt.IsNull(23)) decision.verdict = ParseVerdict(stmt.Text(23));
  RN_ASSIGN_OR_RETURN(CachedStatement links,
                      db.Cached("SELECT call_id, role FROM decision_calls WHERE decision_id = ?1 "
                                "ORDER BY ordinal"));
  links->Bind(1, decision.id.value);
  while (true) {
    RN_ASSIGN_OR_RETURN(bool row, links->Step());
    if (!row) break;
    decision.calls.push_back(
        DecisionCallLink{.call = CallId{links->Int(0)}, .role = links->Text(1)});
  }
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

Result<Goal> ReadGoalRow(const Statement& stmt) {
  Goal goal;
  goal.id = GoalId{stmt.Int(0)};
  goal.map = MapId{stmt.Int(1)};
  RN_ASSIGN_OR_RETURN(goal.kind, ParseGoalKind(stmt.Text(2)));
  goal.text = stmt.Text(3);
  goal.image_sha256 = stmt.Text(4);
  goal.image = stmt.Blob(5);
  goal.created_utc = stmt.Text(6);
  return goal;
}

constexpr const char* kGoalSelect =
    "SELECT id, map_id, kind, text, image_sha256, image, created_utc FROM goals ";

Result<NodeOverride> ReadOverride(const Statement& stmt) {
  NodeOverride override_row;
  override_row.id = stmt.Int(0);
  override_row.goal = GoalId{stmt.Int(1)};
  if (!stmt.IsNull(2)) override_row.decision = DecisionId{stmt.Int(2)};
  override_row.node = NodeId{stmt.Int(3)};
  override_row.room = RoomId{stmt.OptInt(4).value_or(-1)};
  override_row.position = Point2{.x = stmt.Real(5), .y = stmt.Real(6)};
  override_row.note = stmt.Text(7);
  override_row.created_utc = stmt.Text(8);
  override_row.stale = stmt.Int(9) != 0;
  return override_row;
}

constexpr const char* kOverrideSelect =
    "SELECT o.id, o.goal_id, o.decision_id, o.node, o.room, o.x, o.y, o.note, o.created_utc, "
    "o.map_sha256 <> m.content_sha256 FROM overrides o JOIN goals g ON g.id = o.goal_id "
    "JOIN maps m ON m.id = g.map_id ";

struct RoomRow {
  std::string name;
  std::string type;
  double area_m2 = 0.0;
  std::optional<std::int64_t> merged_into;
};

Result<RoomRow> ReadRoom(Connection& db, std::int64_t map_id, RoomId room) {
  RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                      db.Cached("SELECT name, type, area_m2, merged_into FROM rooms WHERE "
                                "map_id = ?1 AND room = ?2"));
  stmt->Bind(1, map_id).Bind(2, room.value);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) {
    RN_ASSIGN_OR_RETURN(std::int64_t rooms, RoomCount(db, map_id));
    return MakeError(ErrorCode::kInvalidArgument, db.path().string(), ": map ", map_id,
                     " has no room ", room.value, " (rooms 0..", rooms - 1, ")");
  }
  return RoomRow{.name = stmt->Text(0),
                 .type = stmt->Text(1),
                 .area_m2 = stmt->Real(2),
                 .merged_into = stmt->OptInt(3)};
}

}  // namespace

std::string_view GoalKindName(GoalKind kind) {
  switch (kind) {
    case GoalKind::kObject:
      return "object";
    case GoalKind::kText:
      return "text";
    case GoalKind::kImage:
      return "image";
  }
  return "object";
}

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

DecisionStore::DecisionStore(Bundle& bundle) : state_(&bundle.state()) {}

// ---- goals ----

Result<GoalId> DecisionStore::PutGoal(const Goal& goal) {
  RN_RETURN_IF_ERROR(state_->RequireWritable("store a goal"));
  Connection& db = *state_->db;
  std::string sha = goal.image_sha256;
  if (goal.kind == GoalKind::kImage) {
    if (goal.image.empty()) {
      return MakeError(ErrorCode::kInvalidArgument, "image goal without image bytes");
    }
    const std::string actual = Sha256Hex(std::span<const std::uint8_t>(goal.image));
    if (!sha.empty() && sha != actual) {
      return MakeError(ErrorCode::kInvalidArgument, "goal.image_sha256 ", sha,
                       " does not match the image (", actual, ")");
    }
    sha = actual;
  } else if (goal.text.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "goal.text is empty for a ",
                     GoalKindName(goal.kind), " goal");
  }
  RN_ASSIGN_OR_RETURN(Transaction txn, Transaction::Begin(db));
  RN_ASSIGN_OR_RETURN(std::string content, MapContentHash(db, goal.map.value));
  (void)content;
  {
    RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                        db.Cached("INSERT INTO goals(map_id, kind, text, image_sha256, image) "
                                  "VALUES(?1, ?2, ?3, ?4, ?5) ON CONFLICT(map_id, kind, text, "
                                  "image_sha256) DO NOTHING"));
    stmt->Bind(1, goal.map.value).Bind(2, GoalKindName(goal.kind)).Bind(3, goal.text).Bind(4, sha);
    if (goal.image.empty()) {
      stmt->BindNull(5);
    } else {
      stmt->BindBlob(5, goal.image);
    }
    RN_RETURN_IF_ERROR(stmt->Run());
  }
  RN_ASSIGN_OR_RETURN(std::optional<GoalId> id, FindGoal(goal.map, goal.kind, goal.text, sha));
  RN_RETURN_IF_ERROR(txn.Commit());
  if (!id) return MakeError(ErrorCode::kInternal, "goal vanished after insert");
  return *id;
}

Result<Goal> DecisionStore::GetGoal(GoalId id) const {
  RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                      state_->db->Cached(std::string(kGoalSelect) + "WHERE id = ?1"));
  stmt->Bind(1, id.value);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) return MakeError(ErrorCode::kNotFound, state_->path.string(), ": no goal ", id.value);
  return ReadGoalRow(*stmt);
}

Result<std::optional<GoalId>> DecisionStore::FindGoal(MapId map, GoalKind kind,
                                                      std::string_view text,
                                                      std::string_view image_sha256) const {
  RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                      state_->db->Cached("SELECT id FROM goals WHERE map_id = ?1 AND kind = ?2 "
                                         "AND text = ?3 AND image_sha256 = ?4"));
  stmt->Bind(1, map.value).Bind(2, GoalKindName(kind)).Bind(3, text).Bind(4, image_sha256);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) return std::optional<GoalId>();
  return std::optional<GoalId>(GoalId{stmt->Int(0)});
}

Result<std::vector<Goal>> DecisionStore::ListGoals(MapId map) const {
  RN_ASSIGN_OR_RETURN(CachedStatement stmt, state_->db->Cached(std::string(kGoalSelect) +
                                                               "WHERE map_id = ?1 ORDER BY id"));
  stmt->Bind(1, map.value);
  std::vector<Goal> goals;
  while (true) {
    RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
    if (!row) break;
    RN_ASSIGN_OR_RETURN(Goal goal, ReadGoalRow(*stmt));
    goals.push_back(std::move(goal));
  }
  return goals;
}

// ---- calls ----

Result<CallId> DecisionStore::RecordCall(const CallRecord& call) {
  RN_RETURN_IF_ERROR(state_->RequireWritable("record a call"));
  RN_ASSIGN_OR_RETURN(Transaction txn, Transaction::Begin(*state_->db));
  RN_ASSIGN_OR_RETURN(CallId id, InsertCall(*state_->db, call));
  RN_RETURN_IF_ERROR(txn.Commit());
  return id;
}

Result<std::optional<CallRecord>> DecisionStore::FindCall(std::string_view cache_key) const {
  RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                      state_->db->Cached(std::string("SELECT ") + kCallColumns +
                                         " FROM calls WHERE cache_key = ?1 AND ok = 1 "
                                         "ORDER BY id DESC LIMIT 1"));
  stmt->Bind(1, cache_key);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) return std::optional<CallRecord>();
  return std::optional<CallRecord>(ReadCall(*stmt));
}

Result<CallRecord> DecisionStore::GetCall(CallId id) const {
  RN_ASSIGN_OR_RETURN(
      CachedStatement stmt,
      state_->db->Cached(std::string("SELECT ") + kCallColumns + " FROM calls WHERE id = ?1"));
  stmt->Bind(1, id.value);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) return MakeError(ErrorCode::kNotFound, state_->path.string(), ": no call ", id.value);
  return ReadCall(*stmt);
}

// ---- decisions ----

Result<DecisionId> DecisionStore::RecordDecision(const Decision& decision,
                                                 const std::vector<DecisionCallLink>& links) {
  RN_RETURN_IF_ERROR(state_->RequireWritable("record a decision"));
  RN_ASSIGN_OR_RETURN(Transaction txn, Transaction::Begin(*state_->db));
  RN_ASSIGN_OR_RETURN(DecisionId id, InsertDecision(*state_->db, decision, links));
  RN_RETURN_IF_ERROR(txn.Commit());
  return id;
}

Result<DecisionId> DecisionStore::RecordDecisionWithCalls(
    const Decision& decision, const std::vector<std::pair<CallRecord, std::string>>& calls) {
  RN_RETURN_IF_ERROR(state_->RequireWritable("record a decision"));
  RN_ASSIGN_OR_RETURN(Transaction txn, Transaction::Begin(*state_->db));
  std::vector<DecisionCallLink> links;
  for (const auto& [call, role] : calls) {
    RN_ASSIGN_OR_RETURN(CallId id, InsertCall(*state_->db, call));
    links.push_back(DecisionCallLink{.call = id, .role = role});
  }
  RN_ASSIGN_OR_RETURN(DecisionId id, InsertDecision(*state_->db, decision, links));
  RN_RETURN_IF_ERROR(txn.Commit());
  return id;
}

Result<Decision> DecisionStore::GetDecision(DecisionId id) const {
  RN_ASSIGN_OR_RETURN(std::vector<Decision> decisions,
                      ReadDecisions(*state_->db, "WHERE d.id = ?1", id.value));
  if (decisions.empty()) {
    return MakeError(ErrorCode::kNotFound, state_->path.string(), ": no decision ", id.value);
  }
  return std::move(decisions.front());
}

Result<std::vector<Decision>> DecisionStore::ListDecisions(MapId map) const {
  return ReadDecisions(*state_->db, "WHERE g.map_id = ?1 ORDER BY d.id", map.value);
}

Result<std::vector<Decision>> DecisionStore::DecisionsForGoal(GoalId goal) const {
  return ReadDecisions(*state_->db, "WHERE d.goal_id = ?1 ORDER BY d.id", goal.value);
}

Result<std::optional<Decision>> DecisionStore::FindDecisionByKey(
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

// ---- review edits ----

Status DecisionStore::SetVerdict(DecisionId decision, Verdict verdict, std::string_view note) {
  RN_RETURN_IF_ERROR(state_->RequireWritable("store a verdict"));
  Connection& db = *state_->db;
  RN_ASSIGN_OR_RETURN(Transaction txn, Transaction::Begin(db));
  std::int64_t map_id = 0;
  std::string previous;
  {
    RN_ASSIGN_OR_RETURN(
        CachedStatement stmt,
        db.Cached("SELECT g.map_id, (SELECT v.verdict FROM verdicts v WHERE v.decision_id = d.id "
                  "ORDER BY v.id DESC LIMIT 1) FROM decisions d JOIN goals g ON g.id = d.goal_id "
                  "WHERE d.id = ?1"));
    stmt->Bind(1, decision.value);
    RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
    if (!row)
      return MakeError(ErrorCode::kNotFound, state_->path.string(), ": no decision ",
                       decision.value);
    map_id = stmt->Int(0);
    previous = stmt->Text(1);
  }
  {
    RN_ASSIGN_OR_RETURN(
        CachedStatement stmt,
        db.Cached("INSERT INTO verdicts(decision_id, verdict, note) VALUES(?1, ?2, ?3)"));
    stmt->Bind(1, decision.value).Bind(2, VerdictName(verdict)).Bind(3, note);
    RN_RETURN_IF_ERROR(stmt->Run());
  }
  RN_RETURN_IF_ERROR(Audit(db, map_id, "verdict", Target("decision", decision.value), previous,
                           VerdictName(verdict), note));
  return txn.Commit();
}

Result<NodeOverride> DecisionStore::OverrideNode(GoalId goal, NodeId node,
                                                 std::optional<DecisionId> decision,
                                                 std::string_view note) {
  RN_RETURN_IF_ERROR(state_->RequireWritable("override a waypoint"));
  Connection& db = *state_->db;
  RN_ASSIGN_OR_RETURN(Transaction txn, Transaction::Begin(db));
  RN_ASSIGN_OR_RETURN(std::int64_t map_id, GoalMap(db, goal));
  Point2 position;
  std::optional<std::int64_t> room;
  {
    RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                        db.Cached("SELECT x, y, room FROM nodes WHERE map_id = ?1 AND node = ?2"));
    stmt->Bind(1, map_id).Bind(2, node.value);
    RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
    if (!row) {
      return MakeError(ErrorCode::kInvalidArgument, state_->path.string(), ": map ", map_id,
                       " has no node ", node.value);
    }
    position = Point2{.x = stmt->Real(0), .y = stmt->Real(1)};
    room = stmt->OptInt(2);
  }
  std::string old_value;
  if (decision) {
    RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                        db.Cached("SELECT goal_id, node FROM decisions WHERE id = ?1"));
    stmt->Bind(1, decision->value);
    RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
    if (!row)
      return MakeError(ErrorCode::kNotFound, state_->path.string(), ": no decision ",
                       decision->value);
    if (stmt->Int(0) != goal.value) {
      return MakeError(ErrorCode::kInvalidArgument, "decision ", decision->value,
                       " belongs to goal ", stmt->Int(0), ", not goal ", goal.value);
    }
    if (!stmt->IsNull(1)) old_value = Target("node", stmt->Int(1));
  }
  {
    RN_ASSIGN_OR_RETURN(
        CachedStatement stmt,
        db.Cached("SELECT node FROM overrides WHERE goal_id = ?1 ORDER BY id DESC LIMIT 1"));
    stmt->Bind(1, goal.value);
    RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
    if (row) old_value = Target("node", stmt->Int(0));
  }
  RN_ASSIGN_OR_RETURN(std::string map_sha256, MapContentHash(db, map_id));
  {
    RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                        db.Cached("INSERT INTO overrides(goal_id, decision_id, node, room, x, y, "
                                  "map_sha256, note) VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)"));
    stmt->Bind(1, goal.value);
    if (decision) {
      stmt->Bind(2, decision->value);
    } else {
      stmt->BindNull(2);
    }
    stmt->Bind(3, node.value)
        .Bind(4, room)
        .Bind(5, position.x)
        .Bind(6, position.y)
        .Bind(7, map_sha256)
        .Bind(8, note);
    RN_RETURN_IF_ERROR(stmt->Run());
  }
  const std::int64_t id = sqlite3_last_insert_rowid(db.handle());
  RN_RETURN_IF_ERROR(Audit(db, map_id, "override", Target("goal", goal.value), old_value,
                           Target("node", node.value), note));
  RN_RETURN_IF_ERROR(txn.Commit());
  RN_ASSIGN_OR_RETURN(std::optional<NodeOverride> stored, LatestOverride(goal));
  if (!stored || stored->id != id) {
    // A concurrent override landed right after ours; report ours as written.
    return NodeOverride{.id = id,
                        .goal = goal,
                        .decision = decision,
                        .node = node,
                        .room = RoomId{room.value_or(-1)},
                        .position = position,
                        .note = std::string(note)};
  }
  return *stored;
}

Status DecisionStore::ClearOverride(GoalId goal, std::string_view note) {
  RN_RETURN_IF_ERROR(state_->RequireWritable("clear an override"));
  Connection& db = *state_->db;
  RN_ASSIGN_OR_RETURN(Transaction txn, Transaction::Begin(db));
  RN_ASSIGN_OR_RETURN(std::int64_t map_id, GoalMap(db, goal));
  std::string old_value;
  {
    RN_ASSIGN_OR_RETURN(
        CachedStatement stmt,
        db.Cached("SELECT node FROM overrides WHERE goal_id = ?1 ORDER BY id DESC LIMIT 1"));
    stmt->Bind(1, goal.value);
    RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
    if (!row) return txn.Commit();  // Nothing to clear.
    old_value = Target("node", stmt->Int(0));
  }
  {
    RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                        db.Cached("DELETE FROM overrides WHERE goal_id = ?1"));
    stmt->Bind(1, goal.value);
    RN_RETURN_IF_ERROR(stmt->Run());
  }
  RN_RETURN_IF_ERROR(
      Audit(db, map_id, "override.clear", Target("goal", goal.value), old_value, "", note));
  return txn.Commit();
}

Result<std::optional<NodeOverride>> DecisionStore::LatestOverride(GoalId goal) const {
  RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                      state_->db->Cached(std::string(kOverrideSelect) +
                                         "WHERE o.goal_id = ?1 ORDER BY o.id DESC LIMIT 1"));
  stmt->Bind(1, goal.value);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) return std::optional<NodeOverride>();
  RN_ASSIGN_OR_RETURN(NodeOverride found, ReadOverride(*stmt));
  return std::optional<NodeOverride>(std::move(found));
}

namespace {

Status SetRoomText(detail::BundleState& state, MapId map, RoomId room, std::string_view column,
                   std::string_view value, std::string_view note) {
  RN_RETURN_IF_ERROR(state.RequireWritable("edit a room"));
  Connection& db = *state.db;
  RN_ASSIGN_OR_RETURN(Transaction txn, Transaction::Begin(db));
  RN_ASSIGN_OR_RETURN(RoomRow row, ReadRoom(db, map.value, room));
  if (row.merged_into) {
    return MakeError(ErrorCode::kFailedPrecondition, "room ", room.value, " was merged into room ",
                     *row.merged_into);
  }
  const std::string old_value = column == "name" ? row.name : row.type;
  RN_ASSIGN_OR_RETURN(CachedStatement stmt, db.Cached("UPDATE rooms SET " + std::string(column) +
                                                      " = ?1 WHERE map_id = ?2 AND room = ?3"));
  stmt->Bind(1, value).Bind(2, map.value).Bind(3, room.value);
  RN_RETURN_IF_ERROR(stmt->Run());
  RN_RETURN_IF_ERROR(Audit(db, map.value, "room." + std::string(column), Target("room", room.value),
                           old_value, value, note));
  return txn.Commit();
}

}  // namespace

Status DecisionStore::RenameRoom(MapId map, RoomId room, std::string_view name,
                                 std::string_view note) {
  return SetRoomText(*state_, map, room, "name", name, note);
}

Status DecisionStore::SetRoomType(MapId map, RoomId room, std::string_view type,
                                  std::string_view note) {
  return SetRoomText(*state_, map, room, "type", type, note);
}

Result<int> DecisionStore::MergeRooms(MapId map, RoomId keep, RoomId merged,
                                      const std::optional<PolygonWithHoles2>& union_polygon,
                                      std::string_view note) {
  RN_RETURN_IF_ERROR(state_->RequireWritable("merge rooms"));
  if (keep == merged) {
    return MakeError(ErrorCode::kInvalidArgument, "cannot merge room ", keep.value, " into itself");
  }
  Connection& db = *state_->db;
  RN_ASSIGN_OR_RETURN(Transaction txn, Transaction::Begin(db));
  RN_ASSIGN_OR_RETURN(RoomRow kept_row, ReadRoom(db, map.value, keep));
  RN_ASSIGN_OR_RETURN(RoomRow merged_row, ReadRoom(db, map.value, merged));
  if (kept_row.merged_into || merged_row.merged_into) {
    return MakeError(ErrorCode::kInvalidArgument, "room ",
                     kept_row.merged_into ? keep.value : merged.value,
                     " was already merged into another room");
  }
  // Nodes.
  int moved = 0;
  {
    RN_ASSIGN_OR_RETURN(Statement stmt,
                        db.Prepare("UPDATE nodes SET room = ?1 WHERE map_id = ?2 AND room = ?3"));
    stmt.Bind(1, keep.value).Bind(2, map.value).Bind(3, merged.value);
    RN_RETURN_IF_ERROR(stmt.Run());
    moved = sqlite3_changes(db.handle());
  }
  // Room-label raster.
  {
    RN_ASSIGN_OR_RETURN(Statement read, db.Prepare("SELECT room_labels FROM maps WHERE id = ?1"));
    read.Bind(1, map.value);
    RN_ASSIGN_OR_RETURN(bool row, read.Step());
    if (!row)
      return MakeError(ErrorCode::kNotFound, state_->path.string(), ": no map with id ", map.value);
    std::vector<std::uint8_t> blob = read.Blob(0);
    RN_ASSIGN_OR_RETURN(std::vector<std::int32_t> labels, codec::DecodeInt32s(blob));
    const auto from = static_cast<std::int32_t>(merged.value + 1);
    const auto to = static_cast<std::int32_t>(keep.value + 1);
    for (std::int32_t& label : labels) {
      if (label == from) label = to;
    }
    RN_ASSIGN_OR_RETURN(Statement write,
                        db.Prepare("UPDATE maps SET room_labels = ?1 WHERE id = ?2"));
    write.BindBlob(1, codec::EncodeInt32s(labels)).Bind(2, map.value);
    RN_RETURN_IF_ERROR(write.Run());
  }
  // Rooms.
  {
    RN_ASSIGN_OR_RETURN(
        Statement stmt,
        db.Prepare("UPDATE rooms SET area_m2 = ?1 WHERE map_id = ?2 AND room = ?3"));
    stmt.Bind(1, kept_row.area_m2 + merged_row.area_m2).Bind(2, map.value).Bind(3, keep.value);
    RN_RETURN_IF_ERROR(stmt.Run());
    RN_ASSIGN_OR_RETURN(Statement clear,
                        db.Prepare("UPDATE rooms SET area_m2 = 0, name = '', type = '', "
                                   "merged_into = ?1 WHERE map_id = ?2 AND room = ?3"));
    clear.Bind(1, keep.value).Bind(2, map.value).Bind(3, merged.value);
    RN_RETURN_IF_ERROR(clear.Run());
    if (union_polygon) {
      RN_ASSIGN_OR_RETURN(
          Statement polygon,
          db.Prepare("UPDATE rooms SET polygon = ?1 WHERE map_id = ?2 AND room = ?3"));
      polygon.BindBlob(1, codec::EncodePolygon(*union_polygon))
          .Bind(2, map.value)
          .Bind(3, keep.value);
      RN_RETURN_IF_ERROR(polygon.Run());
      polygon.BindBlob(1, codec::EncodePolygon(PolygonWithHoles2{}))
          .Bind(2, map.value)
          .Bind(3, merged.value);
      RN_RETURN_IF_ERROR(polygon.Run());
    }
  }
  // Adjacency: fold pairs through the merged room into the kept one.
  {
    struct Edge {
      double shared_boundary_m = 0.0;
      std::vector<std::uint8_t> doors;
      std::int64_t order = 0;
    };
    std::map<std::pair<std::int64_t, std::int64_t>, Edge> edges;
    RN_ASSIGN_OR_RETURN(Statement read,
                        db.Prepare("SELECT room_a, room_b, shared_boundary_m, doors FROM adjacency "
                                   "WHERE map_id = ?1 ORDER BY seq"));
    read.Bind(1, map.value);
    std::int64_t order = 0;
    while (true) {
      RN_ASSIGN_OR_RETURN(bool row, read.Step());
      if (!row) break;
      std::int64_t a = read.Int(0);
      std::int64_t b = read.Int(1);
      if (a == merged.value) a = keep.value;
      if (b == merged.value) b = keep.value;
      if (a == b) continue;
      if (a > b) std::swap(a, b);
      auto [it, inserted] = edges.try_emplace({a, b});
      if (inserted) it->second.order = order++;
      it->second.shared_boundary_m += read.Real(2);
      std::vector<std::uint8_t> doors = read.Blob(3);
      it->second.doors.insert(it->second.doors.end(), doors.begin(), doors.end());
    }
    std::vector<std::pair<std::pair<std::int64_t, std::int64_t>, Edge>> ordered(edges.begin(),
                                                                                edges.end());
    std::sort(ordered.begin(), ordered.end(),
              [](const auto& x, const auto& y) { return x.second.order < y.second.order; });
    RN_ASSIGN_OR_RETURN(Statement del, db.Prepare("DELETE FROM adjacency WHERE map_id = ?1"));
    del.Bind(1, map.value);
    RN_RETURN_IF_ERROR(del.Run());
    RN_ASSIGN_OR_RETURN(
        Statement insert,
        db.Prepare("INSERT INTO adjacency(map_id, room_a, room_b, "
                   "shared_boundary_m, doors, seq) VALUES(?1, ?2, ?3, ?4, ?5, ?6)"));
    for (std::size_t i = 0; i < ordered.size(); ++i) {
      const auto& [pair, edge] = ordered[i];
      insert.Bind(1, map.value)
          .Bind(2, pair.first)
          .Bind(3, pair.second)
          .Bind(4, edge.shared_boundary_m);
      insert.BindBlob(5, edge.doors).Bind(6, static_cast<std::int64_t>(i));
      RN_RETURN_IF_ERROR(insert.Run());
    }
  }
  // Decisions that named either room.
  int marked = 0;
  {
    RN_ASSIGN_OR_RETURN(
        Statement stmt,
        db.Prepare("UPDATE decisions SET needs_rereasoning = 1 WHERE goal_id IN "
                   "(SELECT id FROM goals WHERE map_id = ?1) AND room IN (?2, ?3)"));
    stmt.Bind(1, map.value).Bind(2, keep.value).Bind(3, merged.value);
    RN_RETURN_IF_ERROR(stmt.Run());
    marked = sqlite3_changes(db.handle());
  }
  const std::string old_value = Target("room", merged.value) + " '" + merged_row.name + "', " +
                                Target("room", keep.value) + " '" + kept_row.name + "'";
  const std::string new_value =
      Target("room", merged.value) + " merged into " + Target("room", keep.value) +
      "; nodes moved " + std::to_string(moved) + "; decisions marked " + std::to_string(marked);
  RN_RETURN_IF_ERROR(
      Audit(db, map.value, "room.merge", Target("room", merged.value), old_value, new_value, note));
  RN_RETURN_IF_ERROR(txn.Commit());
  return moved;
}

Result<std::optional<RoomId>> DecisionStore::MergedInto(MapId map, RoomId room) const {
  RN_ASSIGN_OR_RETURN(RoomRow row, ReadRoom(*state_->db, map.value, room));
  if (!row.merged_into) return std::optional<RoomId>();
  return std::optional<RoomId>(RoomId{*row.merged_into});
}

Result<std::int64_t> DecisionStore::AddNote(MapId map, std::string_view target,
                                            std::string_view text) {
  RN_RETURN_IF_ERROR(state_->RequireWritable("add a note"));
  if (text.empty()) return MakeError(ErrorCode::kInvalidArgument, "note text is empty");
  Connection& db = *state_->db;
  RN_ASSIGN_OR_RETURN(Transaction txn, Transaction::Begin(db));
  RN_ASSIGN_OR_RETURN(std::string content, MapContentHash(db, map.value));
  (void)content;
  RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                      db.Cached("INSERT INTO notes(map_id, target, text) VALUES(?1, ?2, ?3)"));
  stmt->Bind(1, map.value).Bind(2, target.empty() ? std::string_view("map") : target).Bind(3, text);
  RN_RETURN_IF_ERROR(stmt->Run());
  const std::int64_t id = sqlite3_last_insert_rowid(db.handle());
  RN_RETURN_IF_ERROR(Audit(db, map.value, "note", target.empty() ? std::string_view("map") : target,
                           "", text, ""));
  RN_RETURN_IF_ERROR(txn.Commit());
  return id;
}

Result<std::vector<Note>> DecisionStore::ListNotes(MapId map) const {
  RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                      state_->db->Cached("SELECT id, map_id, target, text, created_utc FROM notes "
                                         "WHERE map_id = ?1 ORDER BY id"));
  stmt->Bind(1, map.value);
  std::vector<Note> notes;
  while (true) {
    RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
    if (!row) break;
    notes.push_back(Note{.id = stmt->Int(0),
                         .map = MapId{stmt->Int(1)},
                         .target = stmt->Text(2),
                         .text = stmt->Text(3),
                         .created_utc = stmt->Text(4)});
  }
  return notes;
}

Result<std::vector<AuditEntry>> DecisionStore::ListAudit(MapId map) const {
  RN_ASSIGN_OR_RETURN(
      CachedStatement stmt,
      state_->db->Cached("SELECT id, map_id, what, target, old_value, new_value, "
                         "note, created_utc FROM audit WHERE map_id = ?1 ORDER BY id"));
  stmt->Bind(1, map.value);
  std::vector<AuditEntry> entries;
  while (true) {
    RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
    if (!row) break;
    entries.push_back(AuditEntry{.id = stmt->Int(0),
                                 .map = MapId{stmt->Int(1)},
                                 .what = stmt->Text(2),
                                 .target = stmt->Text(3),
                                 .old_value = stmt->Text(4),
                                 .new_value = stmt->Text(5),
                                 .note = stmt->Text(6),
                                 .created_utc = stmt->Text(7)});
  }
  return entries;
}

// ---- deployment ----

Result<Waypoint> DecisionStore::WaypointLookup(MapId map, GoalId goal) const {
  Connection& db = *state_->db;
  RN_ASSIGN_OR_RETURN(std::int64_t goal_map, GoalMap(db, goal));
  if (goal_map != map.value) {
    return MakeError(ErrorCode::kNotFound, state_->path.string(), ": goal ", goal.value,
                     " is on map ", goal_map, ", not map ", map.value);
  }
  {
    RN_ASSIGN_OR_RETURN(
        CachedStatement stmt,
        db.Cached("SELECT o.decision_id, o.node, o.room, o.x, o.y FROM overrides o JOIN maps m ON "
                  "m.id = ?2 WHERE o.goal_id = ?1 AND o.map_sha256 = m.content_sha256 "
                  "ORDER BY o.id DESC LIMIT 1"));
    stmt->Bind(1, goal.value).Bind(2, map.value);
    RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
    if (row) {
      Waypoint waypoint;
      waypoint.source = WaypointSource::kOverride;
      waypoint.goal = goal;
      if (!stmt->IsNull(0)) waypoint.decision = DecisionId{stmt->Int(0)};
      waypoint.node = NodeId{stmt->Int(1)};
      waypoint.room = RoomId{stmt->OptInt(2).value_or(-1)};
      waypoint.position = Point2{.x = stmt->Real(3), .y = stmt->Real(4)};
      return waypoint;
    }
  }
  RN_ASSIGN_OR_RETURN(
      CachedStatement stmt,
      db.Cached("SELECT id, room, node, x, y, alternatives_json, needs_rereasoning, verdict FROM ("
                "SELECT d.id, d.room, d.node, d.x, d.y, d.alternatives_json, d.needs_rereasoning, "
                "(SELECT v.verdict FROM verdicts v WHERE v.decision_id = d.id ORDER BY v.id DESC "
                "LIMIT 1) AS verdict FROM decisions d JOIN maps m ON m.id = ?2 WHERE d.goal_id = "
                "?1 AND d.status = 'ok' AND d.map_sha256 = m.content_sha256) WHERE "
                "coalesce(verdict, '') <> 'reject' ORDER BY coalesce(verdict = 'approve', 0) "
                "DESC, id DESC LIMIT 1"));
  stmt->Bind(1, goal.value).Bind(2, map.value);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) {
    return MakeError(ErrorCode::kNotFound, state_->path.string(), ": goal ", goal.value,
                     " has no usable waypoint (no override, and no ok decision on the current "
                     "map content that was not rejected)");
  }
  Waypoint waypoint;
  waypoint.goal = goal;
  waypoint.decision = DecisionId{stmt->Int(0)};
  waypoint.room = RoomId{stmt->OptInt(1).value_or(-1)};
  waypoint.node = NodeId{stmt->OptInt(2).value_or(-1)};
  waypoint.position = Point2{.x = stmt->Real(3), .y = stmt->Real(4)};
  waypoint.alternatives_json = stmt->Text(5);
  waypoint.needs_rereasoning = stmt->Int(6) != 0;
  waypoint.source =
      stmt->Text(7) == "approve" ? WaypointSource::kApproved : WaypointSource::kDecision;
  return waypoint;
}

}  // namespace reasonnavi::cache
