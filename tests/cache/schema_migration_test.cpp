// Migration of bundles written by earlier code: each test writes the older layout itself
// (schema::MigrateTo an older version, then rows with raw SQL, as that code stored them) and
// opens it with the current code.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "reasonnavi/cache/decision_store.hpp"
#include "schema.hpp"
#include "sqlite_db.hpp"
#include "test_data.hpp"

namespace reasonnavi::cache {
namespace {

namespace fs = std::filesystem;
using ::reasonnavi::testing::ScratchDir;

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void Exec(const fs::path& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* message = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message);
  const std::string error = message != nullptr ? message : "";
  sqlite3_free(message);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << error << "\n" << sql;
}

// "" if the query returns no row.
std::string QueryText(const fs::path& path, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK) << sql;
  std::string out;
  if (sqlite3_step(stmt) == SQLITE_ROW && sqlite3_column_text(stmt, 0) != nullptr) {
    out = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return out;
}

std::string Quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

// A version-3 bundle (the layout before typed alternatives and the whole call record): one
// map with two rooms and two nodes, goal 1, calls 1 (ok) and 2 (failed), and one decision per
// `alternatives_json` entry (ids 1, 2, ...), each linked to call 1.
fs::path WriteVersion3Bundle(const std::string& name,
                             const std::vector<std::string>& alternatives_json) {
  const fs::path path = ScratchDir("migration") / (name + ".db");
  {
    auto connection =
        sql::Connection::Open(path, path.string(), SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    EXPECT_TRUE(connection);
    EXPECT_TRUE((*connection)->Exec("PRAGMA journal_mode = WAL"));
    EXPECT_TRUE(schema::MigrateTo(**connection, 3));
  }
  std::string sql =
      "INSERT INTO maps(name, grid_rows, grid_cols, resolution_m, origin_x, origin_y, "
      "occupancy, labels_rows, labels_cols, room_labels, plan_png, plan_transform, source_kind, "
      "source_path, load_notes, parameters_json, prov_source_path, prov_source_sha256, "
      "prov_version, prov_created_utc, content_sha256) VALUES('v3map', 1, 2, 0.05, 0, 0, "
      "x'0000', 1, 2, x'0100000002000000', x'89', '[0.05,0,0,0,-0.05,0.1]', 'image', 'a.png', "
      "'', '{}', 'a.png', 'ab', '0.0.3', '2026-01-01T00:00:00Z', 'cd');"
      "INSERT INTO rooms(map_id, room, number, name, type, polygon, area_m2, centroid_x, "
      "centroid_y, label_x, label_y) VALUES(1, 0, 1, 'hall', '', x'0100000000000000', 1.5, 0, 0, "
      "0, 0), (1, 1, 2, 'kitchen', '', x'0100000000000000', 2.5, 0, 0, 0, 0);"
      "INSERT INTO nodes(map_id, node, number, x, y, room) VALUES(1, 0, 1, 0.5, 0.5, 0), "
      "(1, 1, 1, 1.5, 2.5, 1);"
      "INSERT INTO goals(map_id, kind, text) VALUES(1, 'object', 'bed');"
      "INSERT INTO calls(cache_key, ok, provider, endpoint, model_requested, model_reported, "
      "request_json, response_body, http_status, latency_ms, tokens_in, tokens_out, "
      "finish_reason, request_id, error, answer_text) VALUES"
      "('k1', 1, 'openai', 'http://127.0.0.1/v1', 'gpt-4o', 'gpt-4o-x', '{}', '{\"a\":1}', 200, "
      "12.0, 100, 5, 'stop', 'req-1', '', 'Room 2'),"
      "('k2', 0, 'openai', 'http://127.0.0.1/v1', 'gpt-4o', '', '{}', '', 429, 3.0, 0, 0, '', "
      "'', 'HTTP 429', '');";
  for (std::size_t i = 0; i < alternatives_json.size(); ++i) {
    sql +=
        "INSERT INTO decisions(goal_id, map_sha256, decision_key, strategy, reasoners, judge, "
        "room, node, x, y, alternatives_json, agreed, num_calls, tokens_in, tokens_out, status, "
        "error, reasoning, template_version) VALUES(1, 'cd', 'key" +
        std::to_string(i) + "', 'two_stage', '[\"openai/gpt-4o\"]', '', 0, 0, 0.5, 0.5, " +
        Quoted(alternatives_json[i]) +
        ", 0, 1, 100, 5, 'ok', '', 'because', 'v1');"
        "INSERT INTO decision_calls(decision_id, ordinal, call_id, role) VALUES(" +
        std::to_string(i + 1) + ", 0, 1, 'room');";
  }
  Exec(path, sql);
  Exec(path, "PRAGMA wal_checkpoint(TRUNCATE)");
  return path;
}

TEST(SchemaMigration, Version3AlternativesAndCallsBecomeTypedRecords) {
  const fs::path path = WriteVersion3Bundle(
      "typed", {R"([{"node":1,"room":1,"number":1,"x":1.5,"y":2.5},{"room":1}])", "[]",
                R"([{"node":1,"x":1.5,"y":2.5}])"});
  auto bundle = Bundle::Open(path, OpenMode::kReadWrite);
  ASSERT_TRUE(bundle) << ToString(bundle.error());
  EXPECT_EQ(*bundle->SchemaVersion(), 4);
  EXPECT_EQ(CurrentSchemaVersion(), 4);
  DecisionLog decisions(*bundle);
  auto first = decisions.GetDecision(DecisionId{1});
  ASSERT_TRUE(first) << ToString(first.error());
  const std::vector<DecisionAlternative> expected = {
      {.node = NodeId{1}, .room = RoomId{1}, .number = 1, .position = Point2{1.5, 2.5}},
      {.room = RoomId{1}}};
  EXPECT_EQ(first->alternatives, expected);
  EXPECT_TRUE(decisions.GetDecision(DecisionId{2})->alternatives.empty());
  const std::vector<DecisionAlternative> bare = {
      {.node = NodeId{1}, .number = 0, .position = Point2{1.5, 2.5}}};
  EXPECT_EQ(decisions.GetDecision(DecisionId{3})->alternatives, bare);
  // Everything else of the decision is as stored.
  EXPECT_EQ(first->reasoning, "because");
  EXPECT_EQ(first->calls, (std::vector<DecisionCallLink>{{.call = CallId{1}, .role = "room"}}));

  CallLog calls(*bundle);
  auto ok = calls.GetCall(CallId{1});
  ASSERT_TRUE(ok) << ToString(ok.error());
  EXPECT_EQ(ok->outcome, CallOutcome::kAnswered);
  EXPECT_EQ(ok->finish, FinishReason::kStop);
  EXPECT_EQ(ok->text, "Room 2");
  EXPECT_EQ(ok->latency_ms, 12);
  EXPECT_EQ(ok->response_body, R"({"a":1})");
  // The documented defaults of fields version 3 did not have.
  EXPECT_EQ(ok->api, "");
  EXPECT_EQ(ok->attempts, 0);
  EXPECT_EQ(ok->tokens_reasoning, 0);
  EXPECT_EQ(ok->finish_raw, "");
  EXPECT_EQ(ok->reasoning_text, "");
  EXPECT_FALSE(ok->from_cache);
  auto failed = calls.GetCall(CallId{2});
  ASSERT_TRUE(failed) << ToString(failed.error());
  EXPECT_EQ(failed->outcome, CallOutcome::kError);
  EXPECT_EQ(failed->finish, FinishReason::kOther);
  EXPECT_EQ(failed->error, "HTTP 429");
  auto hit = calls.FindCall("k1");
  ASSERT_TRUE(hit && hit->has_value());
  EXPECT_EQ((*hit)->id, CallId{1});
  auto miss = calls.FindCall("k2");
  ASSERT_TRUE(miss);
  EXPECT_FALSE(miss->has_value());

  auto waypoint = decisions.WaypointLookup(MapId{1}, GoalId{1});
  ASSERT_TRUE(waypoint) << ToString(waypoint.error());
  EXPECT_EQ(waypoint->decision, DecisionId{3});
  EXPECT_EQ(waypoint->alternatives, bare);
  EXPECT_TRUE(bundle->IntegrityCheck());
  EXPECT_EQ(QueryText(path,
                      "SELECT name FROM pragma_table_info('decisions') WHERE name = "
                      "'alternatives_json'"),
            "")
      << "the JSON column is gone";
}

TEST(SchemaMigration, MalformedAlternativesFailWithDataLossAndChangeNothing) {
  const std::vector<std::string> malformed = {"not json",
                                              R"({"node":1})",
                                              "[1]",
                                              R"([{"node":"1"}])",
                                              R"([{"x":1.5}])",
                                              R"([{"node":1,"x":"a","y":2}])",
                                              R"([{"node":1.5}])",
                                              R"([{"node":1,"score":0.5}])"};
  for (std::size_t i = 0; i < malformed.size(); ++i) {
    SCOPED_TRACE(malformed[i]);
    const fs::path path =
        WriteVersion3Bundle("malformed" + std::to_string(i), {"[]", malformed[i], "[]"});
    const std::string before = ReadBytes(path);
    {
      auto bundle = Bundle::Open(path, OpenMode::kReadWrite);
      ASSERT_FALSE(bundle);
      EXPECT_EQ(bundle.error().code, ErrorCode::kDataLoss);
      EXPECT_NE(bundle.error().message.find("decision 2 "), std::string::npos)
          << bundle.error().message;
    }
    EXPECT_EQ(ReadBytes(path), before) << "the file is unchanged";
    EXPECT_EQ(QueryText(path, "PRAGMA user_version"), "3");
    EXPECT_EQ(QueryText(path, "SELECT alternatives_json FROM decisions WHERE id = 2"),
              malformed[i]);
    EXPECT_EQ(QueryText(path, "SELECT count(*) FROM decisions"), "3");
    EXPECT_EQ(QueryText(path,
                        "SELECT count(*) FROM sqlite_master WHERE name = "
                        "'decision_alternatives'"),
              "0");
  }
}

}  // namespace
}  // namespace reasonnavi::cache
