#include "reasonnavi/cache/goal_store.hpp"

#include <span>
#include <string>

#include "bundle_state.hpp"
#include "reasonnavi/core/hash.hpp"
#include "sqlite_db.hpp"
#include "store_common.hpp"

namespace reasonnavi::cache {
namespace {

using sql::CachedStatement;
using sql::Connection;
using sql::Statement;
using sql::Transaction;

// A stored kind the schema's CHECK should have kept out: the file is corrupt.
Result<GoalKind> ReadGoalKind(const std::string& name) {
  Result<GoalKind> kind = ParseGoalKind(name);
  if (!kind) return MakeError(ErrorCode::kDataLoss, "goals.kind: ", kind.error().message);
  return kind;
}

Result<Goal> ReadGoalRow(const Statement& stmt) {
  Goal goal;
  goal.id = GoalId{stmt.Int(0)};
  goal.map = MapId{stmt.Int(1)};
  RN_ASSIGN_OR_RETURN(goal.kind, ReadGoalKind(stmt.Text(2)));
  goal.text = stmt.Text(3);
  goal.image_sha256 = stmt.Text(4);
  goal.image = stmt.Blob(5);
  goal.created_utc = stmt.Text(6);
  return goal;
}

constexpr const char* kGoalSelect =
    "SELECT id, map_id, kind, text, image_sha256, image, created_utc FROM goals ";

// The image hash PutGoal stores: the image's own, after checking a given one against it.
Result<std::string> CheckedImageSha(const Goal& goal) {
  if (goal.kind != GoalKind::kImage) {
    if (goal.text.empty()) {
      return MakeError(ErrorCode::kInvalidArgument, "goal.text is empty for a ",
                       GoalKindName(goal.kind), " goal");
    }
    return goal.image_sha256;
  }
  if (goal.image.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "image goal without image bytes");
  }
  std::string actual = Sha256Hex(std::span<const std::uint8_t>(goal.image));
  if (!goal.image_sha256.empty() && goal.image_sha256 != actual) {
    return MakeError(ErrorCode::kInvalidArgument, "goal.image_sha256 ", goal.image_sha256,
                     " does not match the image (", actual, ")");
  }
  return actual;
}

}  // namespace

GoalStore::GoalStore(Bundle& bundle) : state_(&bundle.state()) {}

Result<GoalId> GoalStore::PutGoal(const Goal& goal) {
  RN_RETURN_IF_ERROR(state_->RequireWritable("store a goal"));
  Connection& db = *state_->db;
  RN_ASSIGN_OR_RETURN(std::string sha, CheckedImageSha(goal));
  RN_ASSIGN_OR_RETURN(Transaction txn, Transaction::Begin(db));
  RN_RETURN_IF_ERROR(detail::MapContentHash(db, goal.map.value));  // kNotFound: no map.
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

Result<Goal> GoalStore::GetGoal(GoalId id) const {
  RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                      state_->db->Cached(std::string(kGoalSelect) + "WHERE id = ?1"));
  stmt->Bind(1, id.value);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) return MakeError(ErrorCode::kNotFound, state_->path.string(), ": no goal ", id.value);
  return ReadGoalRow(*stmt);
}

Result<std::optional<GoalId>> GoalStore::FindGoal(MapId map, GoalKind kind, std::string_view text,
                                                  std::string_view image_sha256) const {
  RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                      state_->db->Cached("SELECT id FROM goals WHERE map_id = ?1 AND kind = ?2 "
                                         "AND text = ?3 AND image_sha256 = ?4"));
  stmt->Bind(1, map.value).Bind(2, GoalKindName(kind)).Bind(3, text).Bind(4, image_sha256);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) return std::optional<GoalId>();
  return std::optional<GoalId>(GoalId{stmt->Int(0)});
}

Result<std::vector<GoalId>> GoalStore::FindImageGoals(MapId map,
                                                      std::string_view image_sha256) const {
  RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                      state_->db->Cached("SELECT id FROM goals WHERE map_id = ?1 AND kind = ?2 "
                                         "AND image_sha256 = ?3 ORDER BY id DESC"));
  stmt->Bind(1, map.value).Bind(2, GoalKindName(GoalKind::kImage)).Bind(3, image_sha256);
  std::vector<GoalId> ids;
  while (true) {
    RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
    if (!row) break;
    ids.push_back(GoalId{stmt->Int(0)});
  }
  return ids;
}

Result<std::vector<Goal>> GoalStore::ListGoals(MapId map) const {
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

}  // namespace reasonnavi::cache
