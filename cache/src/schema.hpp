// schema.hpp (private): the bundle schema as an ordered list of migrations. Migration i takes
// the schema from version i to i + 1; a fresh file runs them all. Each runs in one transaction
// together with the version bump (PRAGMA user_version and meta.schema_version).
#pragma once

#include <string_view>
#include <vector>

#include "reasonnavi/core/result.hpp"
#include "sqlite_db.hpp"

namespace reasonnavi::cache::schema {

struct Migration {
  int to_version;
  std::string_view description;
  std::string_view sql;
  // Runs first, in the same transaction: refuses the migration (e.g. kDataLoss for stored
  // data it cannot convert), which then changes nothing. nullptr: no check.
  Status (*check)(sql::Connection& db) = nullptr;
};

const std::vector<Migration>& Migrations();

// Applies the migrations after `from_version` up to `target_version` (inclusive), each in one
// BEGIN IMMEDIATE transaction. Precondition: from_version <= target_version <= latest.
Status MigrateTo(sql::Connection& db, int target_version);

// user_version of the open database. Errors: kDataLoss (not a database).
Result<int> ReadUserVersion(sql::Connection& db);

}  // namespace reasonnavi::cache::schema
