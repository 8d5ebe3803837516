// store_common.hpp (private): SQL helpers shared by GoalStore, CallLog, DecisionLog and
// ReviewEdits (they all work on the bundle's one connection).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "reasonnavi/cache/call_record.hpp"
#include "reasonnavi/core/ids.hpp"
#include "reasonnavi/core/result.hpp"
#include "sqlite_db.hpp"

namespace reasonnavi::cache::detail {

// nullopt for a negative (unset) id, so that it binds as NULL.
std::optional<std::int64_t> OptId(std::int64_t value);

// "kind:id", e.g. "room:3": the target and value text of audit rows.
std::string Target(std::string_view kind, std::int64_t id);

// One audit row, inside the caller's transaction.
Status Audit(sql::Connection& db, std::int64_t map_id, std::string_view what,
             std::string_view target, std::string_view old_value, std::string_view new_value,
             std::string_view note);

// The map a goal belongs to. Errors: kNotFound.
Result<std::int64_t> GoalMap(sql::Connection& db, GoalId goal);

// maps.content_sha256 of a map. Errors: kNotFound.
Result<std::string> MapContentHash(sql::Connection& db, std::int64_t map_id);

Result<std::int64_t> RoomCount(sql::Connection& db, std::int64_t map_id);

// Inserts one call inside the caller's transaction (CallLog and DecisionLog share it).
// Errors: kInvalidArgument (empty key).
Result<CallId> InsertCall(sql::Connection& db, const CallRecord& call);

}  // namespace reasonnavi::cache::detail
