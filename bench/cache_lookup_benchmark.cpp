// Decision-cache lookup latency (issue 3: "lookup of a cached decision: microseconds, not
// milliseconds"). A file-backed bundle with 10,000 calls and 2,000 decisions; lookups by cache
// key through CallLog/DecisionLog (index + prepared statement kept per connection) against two
// baselines in the same run: the same query forced to scan the table (NOT INDEXED), and opening
// the bundle for every lookup.
//
// Run: build-<name>/bench/reasonnavi_bench_cache [--benchmark_min_time=0.5]
#include <benchmark/benchmark.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/cache/decision_store.hpp"
#include "reasonnavi/core/hash.hpp"

namespace {

using namespace reasonnavi;
using namespace reasonnavi::cache;

constexpr int kCalls = 10000;
constexpr int kDecisions = 2000;

std::string MakeKey(int i) { return Sha256Hex("call " + std::to_string(i)); }
std::string MakeDecisionKey(int i) { return Sha256Hex("decision " + std::to_string(i)); }

// Keys are hashed once up front so that the loops time the lookup only.
const std::string& Key(int i) {
  static const std::vector<std::string> kKeys = [] {
    std::vector<std::string> all;
    all.reserve(kCalls);
    for (int k = 0; k < kCalls; ++k) all.push_back(MakeKey(k));
    return all;
  }();
  return kKeys[static_cast<std::size_t>(i)];
}
const std::string& DecisionKey(int i) {
  static const std::vector<std::string> kKeys = [] {
    std::vector<std::string> all;
    all.reserve(kDecisions);
    for (int k = 0; k < kDecisions; ++k) all.push_back(MakeDecisionKey(k));
    return all;
  }();
  return kKeys[static_cast<std::size_t>(i)];
}

SiteMap SmallMap() {
  SiteMap map;
  map.name = "ground";
  map.plan.grid.frame = GridFrame{.rows = 100, .cols = 100, .resolution_m = 0.05};
  map.plan.grid.cells.assign(10000, CellState::kFree);
  for (int k = 0; k < 5; ++k) {
    map.rooms.push_back(Room{.id = RoomId{k}, .number = k + 1, .name = "room"});
  }
  for (int i = 0; i < 50; ++i) {
    map.nodes.push_back(NavNode{.id = NodeId{i},
                                .number = i % 10 + 1,
                                .position = {0.1 * i, 0.2 * i},
                                .room = RoomId{i / 10}});
  }
  return map;
}

struct Fixture {
  std::filesystem::path path;
  std::vector<GoalId> goals;
  Fixture() {
    path = std::filesystem::temp_directory_path() /
           ("reasonnavi_bench_cache_" + std::to_string(getpid()) + ".db");
    std::filesystem::remove(path);
    if (!WriteNewBundle(path, {SmallMap()})) std::abort();
    auto bundle = Bundle::Open(path, OpenMode::kReadWrite);
    if (!bundle) std::abort();
    DecisionLog decision_log(*bundle);
    GoalStore goal_store(*bundle);
    CallLog call_log(*bundle);
    std::vector<CallId> call_ids;
    for (int i = 0; i < kCalls; ++i) {
      CallRecord call;
      call.cache_key = Key(i);
      call.outcome = CallOutcome::kAnswered;
      call.provider = "openai";
      call.endpoint = "http://127.0.0.1/v1/chat/completions";
      call.model_requested = call.model_reported = "gpt-4o";
      call.request_json = std::string(2000, 'q');
      call.response_body = R"({"choices":[{"message":{"content":"Room 2"}}]})";
      call.http_status = 200;
      call.text = "Room 2";
      auto id = call_log.RecordCall(call);
      if (!id) std::abort();
      call_ids.push_back(*id);
    }
    for (int i = 0; i < kDecisions; ++i) {
      auto goal = goal_store.PutGoal(
          Goal{.map = MapId{1}, .kind = GoalKind::kObject, .text = "goal " + std::to_string(i)});
      if (!goal) std::abort();
      goals.push_back(*goal);
      Decision decision{.goal = *goal,
                        .decision_key = DecisionKey(i),
                        .strategy = "two_stage",
                        .reasoners = {"openai/gpt-4o"},
                        .room = RoomId{i % 5},
                        .node = NodeId{i % 50},
                        .position = Point2{1.0, 2.0}};
      std::vector<DecisionCallLink> links = {
          {call_ids[2 * static_cast<std::size_t>(i)], "room"},
          {call_ids[2 * static_cast<std::size_t>(i) + 1], "node"}};
      if (!decision_log.RecordDecision(decision, links)) std::abort();
    }
  }
  ~Fixture() {
    for (const char* suffix : {"", "-wal", "-shm"}) {
      std::filesystem::path file = path;
      file += suffix;
      std::filesystem::remove(file);
    }
  }
};

Fixture& GetFixture() {
  static Fixture fixture;
  return fixture;
}

void BM_FindCall_Indexed(benchmark::State& state) {
  Fixture& fixture = GetFixture();
  auto bundle = Bundle::Open(fixture.path, OpenMode::kReadOnly);
  CallLog call_log(*bundle);
  int i = 0;
  for (auto _ : state) {
    auto hit = call_log.FindCall(Key(i * 7919 % kCalls));
    if (!hit || !hit->has_value()) state.SkipWithError("miss");
    benchmark::DoNotOptimize(hit);
    ++i;
  }
}
BENCHMARK(BM_FindCall_Indexed);

void BM_FindDecisionByKey(benchmark::State& state) {
  Fixture& fixture = GetFixture();
  auto bundle = Bundle::Open(fixture.path, OpenMode::kReadOnly);
  DecisionLog decision_log(*bundle);
  int i = 0;
  for (auto _ : state) {
    auto hit = decision_log.FindDecisionByKey(DecisionKey(i * 7919 % kDecisions));
    if (!hit || !hit->has_value()) state.SkipWithError("miss");
    benchmark::DoNotOptimize(hit);
    ++i;
  }
}
BENCHMARK(BM_FindDecisionByKey);

void BM_WaypointLookup(benchmark::State& state) {
  Fixture& fixture = GetFixture();
  auto bundle = Bundle::Open(fixture.path, OpenMode::kReadOnly);
  DecisionLog decision_log(*bundle);
  int i = 0;
  for (auto _ : state) {
    auto waypoint = decision_log.WaypointLookup(
        MapId{1}, fixture.goals[static_cast<std::size_t>(i * 7919 % kDecisions)]);
    if (!waypoint) state.SkipWithError("no waypoint");
    benchmark::DoNotOptimize(waypoint);
    ++i;
  }
}
BENCHMARK(BM_WaypointLookup);

// Baseline 1: the same lookup without the index (a full scan of the calls table).
void BM_Baseline_FullTableScan(benchmark::State& state) {
  Fixture& fixture = GetFixture();
  sqlite3* db = nullptr;
  sqlite3_open_v2(fixture.path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* stmt = nullptr;
  sqlite3_prepare_v2(db,
                     "SELECT id, response_body FROM calls NOT INDEXED WHERE cache_key = ?1 AND "
                     "ok = 1 ORDER BY id DESC LIMIT 1",
                     -1, &stmt, nullptr);
  int i = 0;
  for (auto _ : state) {
    const std::string& key = Key(i * 7919 % kCalls);
    sqlite3_bind_text(stmt, 1, key.c_str(), static_cast<int>(key.size()), SQLITE_TRANSIENT);
    if (sqlite3_step(stmt) != SQLITE_ROW) state.SkipWithError("miss");
    benchmark::DoNotOptimize(sqlite3_column_int64(stmt, 0));
    sqlite3_reset(stmt);
    ++i;
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
}
BENCHMARK(BM_Baseline_FullTableScan);

// Baseline 2: open the bundle for every lookup (what a cache-less process would pay).
void BM_Baseline_OpenBundleThenFindCall(benchmark::State& state) {
  Fixture& fixture = GetFixture();
  int i = 0;
  for (auto _ : state) {
    auto bundle = Bundle::Open(fixture.path, OpenMode::kReadOnly);
    if (!bundle) state.SkipWithError("open failed");
    CallLog call_log(*bundle);
    auto hit = call_log.FindCall(Key(i * 7919 % kCalls));
    benchmark::DoNotOptimize(hit);
    ++i;
  }
}
BENCHMARK(BM_Baseline_OpenBundleThenFindCall);

}  // namespace

BENCHMARK_MAIN();
