#include "store_common.hpp"

#include <sqlite3.h>

namespace reasonnavi::cache::detail {

std::optional<std::int64_t> OptId(std::int64_t value) {
  if (value < 0) return std::nullopt;
  return value;
}

std::string Target(std::string_view kind, std::int64_t id) {
  std::string out(kind);
  out += ':';
  out += std::to_string(id);
  return out;
}

Status Audit(sql::Connection& db, std::int64_t map_id, std::string_view what,
             std::string_view target, std::string_view old_value, std::string_view new_value,
             std::string_view note) {
  RN_ASSIGN_OR_RETURN(sql::CachedStatement stmt,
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

Result<std::int64_t> GoalMap(sql::Connection& db, GoalId goal) {
  RN_ASSIGN_OR_RETURN(sql::CachedStatement stmt,
                      db.Cached("SELECT map_id FROM goals WHERE id = ?1"));
  stmt->Bind(1, goal.value);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) return MakeError(ErrorCode::kNotFound, db.path().string(), ": no goal ", goal.value);
  return stmt->Int(0);
}

Result<std::string> MapContentHash(sql::Connection& db, std::int64_t map_id) {
  RN_ASSIGN_OR_RETURN(sql::CachedStatement stmt,
                      db.Cached("SELECT content_sha256 FROM maps WHERE id = ?1"));
  stmt->Bind(1, map_id);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  if (!row) return MakeError(ErrorCode::kNotFound, db.path().string(), ": no map with id ", map_id);
  return stmt->Text(0);
}

Result<std::int64_t> RoomCount(sql::Connection& db, std::int64_t map_id) {
  RN_ASSIGN_OR_RETURN(sql::CachedStatement stmt,
                      db.Cached("SELECT count(*) FROM rooms WHERE map_id = ?1"));
  stmt->Bind(1, map_id);
  RN_ASSIGN_OR_RETURN(bool row, stmt->Step());
  return row ? stmt->Int(0) : 0;
}

}  // namespace reasonnavi::cache::detail
