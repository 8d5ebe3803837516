#include "reasonnavi/cache/review_edits.hpp"

#include <sqlite3.h>

#include <string>
#include <utility>

#include "bundle_state.hpp"
#include "codec.hpp"
#include "sqlite_db.hpp"
#include "store_common.hpp"

namespace reasonnavi::cache {
namespace {

using detail::Audit;
using detail::GoalMap;
using detail::MapContentHash;
using detail::RoomCount;
using detail::Target;
using sql::CachedStatement;
using sql::Connection;
using sql::Statement;
using sql::Transaction;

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

ReviewEdits::ReviewEdits(Bundle& bundle) : state_(&bundle.state()) {}

// ---- review edits ----

Status ReviewEdits::SetVerdict(DecisionId decision, Verdict verdict, std::string_view note) {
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

namespace {

// The override as it will be written: the node's position and room on the goal's map.
// Errors: kInvalidArgument (no such node).
Result<NodeOverride> OverrideAt(Connection& db, std::int64_t map_id, GoalId goal, NodeId node,
                                std::optional<DecisionId> decision, std::string_view note) {
  RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                      db.Cached("SELECT x, y, room FROM nodes WHERE map_id = ?1 AND node = ?2"));
  stmt->Bind(1, map_id).Bind(2, node.value);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) {
    return MakeError(ErrorCode::kInvalidArgument, db.path().string(), ": map ", map_id,
                     " has no node ", node.value);
  }
  return NodeOverride{.goal = goal,
                      .decision = decision,
                      .node = node,
                      .room = RoomId{stmt->OptInt(2).value_or(-1)},
                      .position = Point2{.x = stmt->Real(0), .y = stmt->Real(1)},
                      .note = std::string(note)};
}

// The node the override replaces, for the audit row: the latest override's, else the named
// decision's ("" if neither). Errors: kNotFound (no such decision), kInvalidArgument (the
// decision belongs to another goal).
Result<std::string> OverriddenNode(Connection& db, GoalId goal,
                                   std::optional<DecisionId> decision) {
  std::string old_value;
  if (decision) {
    RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                        db.Cached("SELECT goal_id, node FROM decisions WHERE id = ?1"));
    stmt->Bind(1, decision->value);
    RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
    if (!row)
      return MakeError(ErrorCode::kNotFound, db.path().string(), ": no decision ", decision->value);
    if (stmt->Int(0) != goal.value) {
      return MakeError(ErrorCode::kInvalidArgument, "decision ", decision->value,
                       " belongs to goal ", stmt->Int(0), ", not goal ", goal.value);
    }
    if (!stmt->IsNull(1)) old_value = Target("node", stmt->Int(1));
  }
  RN_ASSIGN_OR_RETURN(
      CachedStatement stmt,
      db.Cached("SELECT node FROM overrides WHERE goal_id = ?1 ORDER BY id DESC LIMIT 1"));
  stmt->Bind(1, goal.value);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (row) old_value = Target("node", stmt->Int(0));
  return old_value;
}

Result<std::int64_t> InsertOverride(Connection& db, const NodeOverride& row,
                                    const std::string& map_sha256) {
  RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                      db.Cached("INSERT INTO overrides(goal_id, decision_id, node, room, x, y, "
                                "map_sha256, note) VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)"));
  std::optional<std::int64_t> decision;
  if (row.decision) decision = row.decision->value;
  stmt->Bind(1, row.goal.value)
      .Bind(2, decision)
      .Bind(3, row.node.value)
      .Bind(4, detail::OptId(row.room.value))
      .Bind(5, row.position.x)
      .Bind(6, row.position.y)
      .Bind(7, map_sha256)
      .Bind(8, row.note);
  RN_RETURN_IF_ERROR(stmt->Run());
  return sqlite3_last_insert_rowid(db.handle());
}

}  // namespace

Result<NodeOverride> ReviewEdits::OverrideNode(GoalId goal, NodeId node,
                                               std::optional<DecisionId> decision,
                                               std::string_view note) {
  RN_RETURN_IF_ERROR(state_->RequireWritable("override a waypoint"));
  Connection& db = *state_->db;
  RN_ASSIGN_OR_RETURN(Transaction txn, Transaction::Begin(db));
  RN_ASSIGN_OR_RETURN(std::int64_t map_id, GoalMap(db, goal));
  RN_ASSIGN_OR_RETURN(NodeOverride written, OverrideAt(db, map_id, goal, node, decision, note));
  RN_ASSIGN_OR_RETURN(std::string old_value, OverriddenNode(db, goal, decision));
  RN_ASSIGN_OR_RETURN(std::string map_sha256, MapContentHash(db, map_id));
  RN_ASSIGN_OR_RETURN(written.id, InsertOverride(db, written, map_sha256));
  RN_RETURN_IF_ERROR(Audit(db, map_id, "override", Target("goal", goal.value), old_value,
                           Target("node", node.value), note));
  RN_RETURN_IF_ERROR(txn.Commit());
  RN_ASSIGN_OR_RETURN(std::optional<NodeOverride> stored, LatestOverride(goal));
  // A concurrent override may have landed right after ours; then report ours as written.
  if (!stored || stored->id != written.id) return written;
  return *stored;
}

Status ReviewEdits::ClearOverride(GoalId goal, std::string_view note) {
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

Result<std::optional<NodeOverride>> ReviewEdits::LatestOverride(GoalId goal) const {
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

Status ReviewEdits::RenameRoom(MapId map, RoomId room, std::string_view name,
                               std::string_view note) {
  return SetRoomText(*state_, map, room, "name", name, note);
}

Status ReviewEdits::SetRoomType(MapId map, RoomId room, std::string_view type,
                                std::string_view note) {
  return SetRoomText(*state_, map, room, "type", type, note);
}

namespace {

// `merged_site` must be this map after merging `merged` into `keep`.
Status CheckMergedSite(Connection& db, std::int64_t map_id, RoomId merged,
                       const SiteMap& merged_site) {
  RN_ASSIGN_OR_RETURN(CachedStatement stmt,
                      db.Cached("SELECT labels_rows, labels_cols FROM maps WHERE id = ?1"));
  stmt->Bind(1, map_id);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) return MakeError(ErrorCode::kNotFound, db.path().string(), ": no map with id ", map_id);
  const LabelImage& labels = merged_site.room_labels;
  if (stmt->Int(0) != labels.rows || stmt->Int(1) != labels.cols ||
      labels.data.size() != static_cast<std::size_t>(labels.rows) * labels.cols) {
    return MakeError(ErrorCode::kInvalidArgument, "merged site: room_labels is ", labels.rows, "x",
                     labels.cols, ", the stored map's is ", stmt->Int(0), "x", stmt->Int(1));
  }
  RN_ASSIGN_OR_RETURN(std::int64_t rooms, RoomCount(db, map_id));
  if (static_cast<std::int64_t>(merged_site.rooms.size()) != rooms) {
    return MakeError(ErrorCode::kInvalidArgument, "merged site has ", merged_site.rooms.size(),
                     " rooms, the stored map ", rooms);
  }
  for (const NavNode& node : merged_site.nodes) {
    if (node.room == merged) {
      return MakeError(ErrorCode::kInvalidArgument, "merged site: node ", node.id.value,
                       " is still in the merged room ", merged.value);
    }
  }
  return OkStatus();
}

// Nodes of `merged` go to `keep`; returns how many moved.
Result<int> MoveNodes(Connection& db, std::int64_t map_id, RoomId keep, RoomId merged) {
  RN_ASSIGN_OR_RETURN(Statement stmt,
                      db.Prepare("UPDATE nodes SET room = ?1 WHERE map_id = ?2 AND room = ?3"));
  stmt.Bind(1, keep.value).Bind(2, map_id).Bind(3, merged.value);
  RN_RETURN_IF_ERROR(stmt.Run());
  return sqlite3_changes(db.handle());
}

Status WriteLabels(Connection& db, std::int64_t map_id, const LabelImage& labels) {
  RN_ASSIGN_OR_RETURN(Statement write,
                      db.Prepare("UPDATE maps SET room_labels = ?1 WHERE id = ?2"));
  write.BindBlob(1, codec::EncodeInt32s(labels.data)).Bind(2, map_id);
  return write.Run();
}

// The room's name, type, polygon and area as `room` has them; `merged_into` as given.
Status WriteRoom(Connection& db, std::int64_t map_id, const Room& room,
                 std::optional<std::int64_t> merged_into) {
  RN_ASSIGN_OR_RETURN(Statement stmt,
                      db.Prepare("UPDATE rooms SET name = ?1, type = ?2, polygon = ?3, "
                                 "area_m2 = ?4, merged_into = ?5 WHERE map_id = ?6 AND room = ?7"));
  stmt.Bind(1, room.name).Bind(2, room.type);
  stmt.BindBlob(3, codec::EncodePolygon(room.polygon));
  stmt.Bind(4, room.area_m2).Bind(5, merged_into).Bind(6, map_id).Bind(7, room.id.value);
  return stmt.Run();
}

Status WriteAdjacency(Connection& db, std::int64_t map_id,
                      const std::vector<RoomAdjacency>& adjacency) {
  RN_ASSIGN_OR_RETURN(Statement del, db.Prepare("DELETE FROM adjacency WHERE map_id = ?1"));
  del.Bind(1, map_id);
  RN_RETURN_IF_ERROR(del.Run());
  RN_ASSIGN_OR_RETURN(Statement insert,
                      db.Prepare("INSERT INTO adjacency(map_id, room_a, room_b, "
                                 "shared_boundary_m, doors, seq) VALUES(?1, ?2, ?3, ?4, ?5, ?6)"));
  for (std::size_t i = 0; i < adjacency.size(); ++i) {
    const RoomAdjacency& edge = adjacency[i];
    insert.Bind(1, map_id).Bind(2, edge.a.value).Bind(3, edge.b.value);
    insert.Bind(4, edge.shared_boundary_m).BindBlob(5, codec::EncodeSegments(edge.doors));
    insert.Bind(6, static_cast<std::int64_t>(i));
    RN_RETURN_IF_ERROR(insert.Run());
  }
  return OkStatus();
}

// Marks every decision of the map that named either room; returns how many.
Result<int> MarkDecisions(Connection& db, std::int64_t map_id, RoomId keep, RoomId merged) {
  RN_ASSIGN_OR_RETURN(Statement stmt,
                      db.Prepare("UPDATE decisions SET needs_rereasoning = 1 WHERE goal_id IN "
                                 "(SELECT id FROM goals WHERE map_id = ?1) AND room IN (?2, ?3)"));
  stmt.Bind(1, map_id).Bind(2, keep.value).Bind(3, merged.value);
  RN_RETURN_IF_ERROR(stmt.Run());
  return sqlite3_changes(db.handle());
}

}  // namespace

Result<int> ReviewEdits::MergeRooms(MapId map, RoomId keep, RoomId merged,
                                    const SiteMap& merged_site, std::string_view note) {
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
  RN_RETURN_IF_ERROR(CheckMergedSite(db, map.value, merged, merged_site));
  RN_ASSIGN_OR_RETURN(int moved, MoveNodes(db, map.value, keep, merged));
  RN_RETURN_IF_ERROR(WriteLabels(db, map.value, merged_site.room_labels));
  const auto room = [&](RoomId id) {
    return merged_site.rooms[static_cast<std::size_t>(id.value)];
  };
  RN_RETURN_IF_ERROR(WriteRoom(db, map.value, room(keep), std::nullopt));
  RN_RETURN_IF_ERROR(WriteRoom(db, map.value, room(merged), keep.value));
  RN_RETURN_IF_ERROR(WriteAdjacency(db, map.value, merged_site.adjacency));
  RN_ASSIGN_OR_RETURN(int marked, MarkDecisions(db, map.value, keep, merged));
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

Result<std::optional<RoomId>> ReviewEdits::MergedInto(MapId map, RoomId room) const {
  RN_ASSIGN_OR_RETURN(RoomRow row, ReadRoom(*state_->db, map.value, room));
  if (!row.merged_into) return std::optional<RoomId>();
  return std::optional<RoomId>(RoomId{*row.merged_into});
}

Result<std::int64_t> ReviewEdits::AddNote(MapId map, std::string_view target,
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

Result<std::vector<Note>> ReviewEdits::ListNotes(MapId map) const {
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

Result<std::vector<AuditEntry>> ReviewEdits::ListAudit(MapId map) const {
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

}  // namespace reasonnavi::cache
