#include "reasonnavi/cache/bundle.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "bundle_state.hpp"
#include "schema.hpp"
#include "test_data.hpp"
#include "test_maps.hpp"

namespace reasonnavi::cache {
namespace {

namespace fs = std::filesystem;
using ::reasonnavi::cache::testing::MakeTestMap;
using ::reasonnavi::cache::testing::SameMap;
using ::reasonnavi::testing::ScratchDir;

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void WriteBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

std::vector<std::string> DirectoryListing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

// Runs `body` in a forked child without root privileges (file modes are not enforced for
// root) and returns its exit code; `body` returns 0 on success.
int RunUnprivileged(const std::function<int()>& body) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (geteuid() == 0) {
      if (setgid(65534) != 0 || setuid(65534) != 0) _exit(90);
    }
    _exit(body());
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 99;
}

TEST(Bundle, FreshFileHasCurrentSchemaVersionInPragmaAndMeta) {
  const fs::path path = ScratchDir("db") / "site.db";
  auto bundle = Bundle::Open(path, OpenMode::kCreate);
  ASSERT_TRUE(bundle) << ToString(bundle.error());
  auto version = bundle->SchemaVersion();
  ASSERT_TRUE(version);
  EXPECT_EQ(*version, CurrentSchemaVersion());
  EXPECT_GE(CurrentSchemaVersion(), 3);

  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT value FROM meta WHERE key='schema_version'", -1, &stmt,
                               nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0))),
            std::to_string(CurrentSchemaVersion()));
  sqlite3_finalize(stmt);
  ASSERT_EQ(sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &stmt, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0))), "wal");
  sqlite3_finalize(stmt);
  sqlite3_close(db);
}

// One SQL query returning one integer or text value, read straight from the file.
std::string QueryOne(const fs::path& path, const char* sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql, -1, &stmt, nullptr), SQLITE_OK);
  std::string value;
  if (sqlite3_step(stmt) == SQLITE_ROW) {
    value = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return value;
}

TEST(Bundle, NewBundleIsWrittenOnceInWalModeWithoutFreePages) {
  // The maps row goes in once with its content hash: rewriting it (an UPDATE of the hash)
  // copied the whole row and left the old blob pages free, doubling the file.
  const fs::path path = ScratchDir("db") / "site.db";
  const SiteMap map = MakeTestMap("ground", 1, 300, 300);
  ASSERT_TRUE(WriteNewBundle(path, {map}));
  EXPECT_EQ(QueryOne(path, "PRAGMA freelist_count"), "0");
  EXPECT_EQ(QueryOne(path, "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(QueryOne(path, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(QueryOne(path, "SELECT value FROM meta WHERE key='schema_version'"),
            std::to_string(CurrentSchemaVersion()));
  // The stored hash is the one PutMap computes for the same content.
  auto memory = Bundle::Open(":memory:", OpenMode::kCreate);
  ASSERT_TRUE(memory);
  auto id = memory->PutMap(map);
  ASSERT_TRUE(id);
  auto bundle = Bundle::Open(path, OpenMode::kReadOnly);
  ASSERT_TRUE(bundle);
  EXPECT_EQ(bundle->ListMaps()->front().content_sha256, memory->GetMapSummary(*id)->content_sha256);
  auto back = bundle->GetMap(bundle->ListMaps()->front().id);
  ASSERT_TRUE(back);
  EXPECT_TRUE(SameMap(*back, map));
}

TEST(Bundle, ContentHashChangesWithEveryRenderAndTheLabels) {
  auto bundle = Bundle::Open(":memory:", OpenMode::kCreate);
  ASSERT_TRUE(bundle);
  const SiteMap base = MakeTestMap("ground");
  ASSERT_GE(base.renders.size(), 2u);
  std::set<std::string> hashes;
  auto hash_of = [&](SiteMap map, const std::string& name) {
    map.name = name;
    auto id = bundle->PutMap(map);
    EXPECT_TRUE(id) << ToString(id.error());
    return bundle->GetMapSummary(*id)->content_sha256;
  };
  hashes.insert(hash_of(base, "base"));
  for (std::size_t i = 0; i < base.renders.size(); ++i) {
    SiteMap changed = base;
    changed.renders[i].png.push_back(0);
    hashes.insert(hash_of(changed, "render" + std::to_string(i)));
  }
  SiteMap relabelled = base;
  relabelled.room_labels.data[0] ^= 1;
  hashes.insert(hash_of(relabelled, "labels"));
  EXPECT_EQ(hashes.size(), base.renders.size() + 2);
}

TEST(Bundle, ForeignKeysAreEnforced) {
  auto bundle = Bundle::Open(":memory:", OpenMode::kCreate);
  ASSERT_TRUE(bundle);
  SiteMap map = MakeTestMap("ground");
  map.nodes[0].room = RoomId{17};
  auto put = bundle->PutMap(map);
  ASSERT_FALSE(put);
  EXPECT_EQ(put.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(put.error().message.find("nodes[0].room"), std::string::npos) << put.error().message;
}

TEST(Bundle, RoundTripReturnsExactlyTheMapThatWasPut) {
  auto bundle = Bundle::Open(":memory:", OpenMode::kCreate);
  ASSERT_TRUE(bundle) << ToString(bundle.error());
  const SiteMap map = MakeTestMap("ground", 7);
  auto id = bundle->PutMap(map);
  ASSERT_TRUE(id) << ToString(id.error());
  auto back = bundle->GetMap(*id);
  ASSERT_TRUE(back) << ToString(back.error());
  EXPECT_TRUE(back->plan.grid == map.plan.grid);
  EXPECT_TRUE(back->room_labels == map.room_labels);
  EXPECT_TRUE(back->rooms == map.rooms);
  EXPECT_TRUE(back->adjacency == map.adjacency);
  EXPECT_TRUE(back->nodes == map.nodes);
  EXPECT_TRUE(back->renders == map.renders);
  EXPECT_TRUE(back->plan.labels == map.plan.labels);
  EXPECT_TRUE(back->provenance == map.provenance);
  EXPECT_TRUE(SameMap(*back, map));
  EXPECT_TRUE(bundle->IntegrityCheck()) << ToString(bundle->IntegrityCheck().error());
}

TEST(Bundle, EmptyMapRoundTrips) {
  auto bundle = Bundle::Open(":memory:", OpenMode::kCreate);
  ASSERT_TRUE(bundle);
  SiteMap map;
  map.name = "empty";
  auto id = bundle->PutMap(map);
  ASSERT_TRUE(id) << ToString(id.error());
  auto back = bundle->GetMap(*id);
  ASSERT_TRUE(back);
  EXPECT_TRUE(SameMap(*back, map));
}

TEST(Bundle, HoldsSeveralMapsAndListsThem) {
  const fs::path path = ScratchDir("db") / "site.db";
  const SiteMap ground = MakeTestMap("ground", 1);
  const SiteMap first = MakeTestMap("first", 2, 30, 20, 4);
  ASSERT_TRUE(WriteNewBundle(path, {ground, first}));
  auto bundle = Bundle::Open(path, OpenMode::kReadOnly);
  ASSERT_TRUE(bundle) << ToString(bundle.error());
  auto maps = bundle->ListMaps();
  ASSERT_TRUE(maps);
  ASSERT_EQ(maps->size(), 2u);
  EXPECT_EQ((*maps)[0].name, "ground");
  EXPECT_EQ((*maps)[1].name, "first");
  EXPECT_EQ((*maps)[1].rooms, 4);
  EXPECT_EQ((*maps)[1].nodes, 13);
  EXPECT_EQ((*maps)[1].frame, first.plan.grid.frame);
  EXPECT_EQ((*maps)[0].provenance, ground.provenance);
  EXPECT_EQ((*maps)[0].content_sha256.size(), 64u);
  EXPECT_NE((*maps)[0].content_sha256, (*maps)[1].content_sha256);
  auto id = bundle->FindMap("first");
  ASSERT_TRUE(id);
  auto back = bundle->GetMap(*id);
  ASSERT_TRUE(back);
  EXPECT_TRUE(SameMap(*back, first));
  auto missing = bundle->FindMap("attic");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  EXPECT_NE(missing.error().message.find("'ground'"), std::string::npos) << missing.error().message;
}

TEST(Bundle, PutMapReplacesByNameKeepingTheIdAndChangesTheContentHash) {
  auto bundle = Bundle::Open(":memory:", OpenMode::kCreate);
  ASSERT_TRUE(bundle);
  auto first = bundle->PutMap(MakeTestMap("ground", 1));
  ASSERT_TRUE(first);
  auto other = bundle->PutMap(MakeTestMap("first", 2));
  ASSERT_TRUE(other);
  auto before = bundle->GetMapSummary(*first);
  ASSERT_TRUE(before);
  const SiteMap replacement = MakeTestMap("ground", 3, 10, 10, 2);
  auto second = bundle->PutMap(replacement);
  ASSERT_TRUE(second) << ToString(second.error());
  EXPECT_EQ(*second, *first);
  auto back = bundle->GetMap(*first);
  ASSERT_TRUE(back);
  EXPECT_TRUE(SameMap(*back, replacement));
  auto after = bundle->GetMapSummary(*first);
  ASSERT_TRUE(after);
  EXPECT_NE(before->content_sha256, after->content_sha256);
  auto maps = bundle->ListMaps();
  ASSERT_TRUE(maps);
  EXPECT_EQ(maps->size(), 2u);
  EXPECT_TRUE(bundle->IntegrityCheck());
}

TEST(Bundle, ContentHashIgnoresProvenanceButNotContent) {
  auto bundle = Bundle::Open(":memory:", OpenMode::kCreate);
  ASSERT_TRUE(bundle);
  SiteMap a = MakeTestMap("a", 5);
  SiteMap b = a;
  b.name = "b";
  b.provenance.created_utc = "2030-01-01T00:00:00Z";
  SiteMap c = a;
  c.name = "c";
  c.nodes[2].position.x += 1e-9;
  auto ids = bundle->PutMaps({a, b, c});
  ASSERT_TRUE(ids);
  auto maps = bundle->ListMaps();
  ASSERT_TRUE(maps);
  EXPECT_EQ((*maps)[0].content_sha256, (*maps)[1].content_sha256);
  EXPECT_NE((*maps)[0].content_sha256, (*maps)[2].content_sha256);
}

TEST(Bundle, FailedReplaceLeavesTheOldMapIntact) {
  const fs::path path = ScratchDir("db") / "site.db";
  const SiteMap original = MakeTestMap("ground", 1);
  ASSERT_TRUE(WriteNewBundle(path, {original}));
  auto bundle = Bundle::Open(path, OpenMode::kReadWrite);
  ASSERT_TRUE(bundle);
  // The second map of the batch is invalid: the whole batch, including the replacement of
  // "ground", must be rolled back.
  SiteMap replacement = MakeTestMap("ground", 9);
  SiteMap broken = MakeTestMap("first", 2);
  broken.adjacency[0].b = RoomId{99};
  auto put = bundle->PutMaps({replacement, broken});
  ASSERT_FALSE(put);
  EXPECT_EQ(put.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(put.error().message.find("adjacency[0]"), std::string::npos);
  auto id = bundle->FindMap("ground");
  ASSERT_TRUE(id);
  auto back = bundle->GetMap(*id);
  ASSERT_TRUE(back);
  EXPECT_TRUE(SameMap(*back, original));
  EXPECT_FALSE(bundle->FindMap("first"));
}

TEST(Bundle, FailureInsideTheTransactionRollsBackTheReplacement) {
  // A database-level failure (constraint) after the old rows were deleted.
  const fs::path path = ScratchDir("db") / "site.db";
  const SiteMap original = MakeTestMap("ground", 1);
  ASSERT_TRUE(WriteNewBundle(path, {original}));
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(
        sqlite3_exec(db,
                     "CREATE TRIGGER no_big_png BEFORE INSERT ON renders "
                     "WHEN length(NEW.png) > 1000 BEGIN SELECT RAISE(ABORT, 'png too big'); END",
                     nullptr, nullptr, nullptr),
        SQLITE_OK);
    sqlite3_close(db);
  }
  auto bundle = Bundle::Open(path, OpenMode::kReadWrite);
  ASSERT_TRUE(bundle) << ToString(bundle.error());
  SiteMap replacement = MakeTestMap("ground", 4);
  replacement.renders.back().png.resize(5000);
  auto put = bundle->PutMap(replacement);
  ASSERT_FALSE(put);
  EXPECT_NE(put.error().message.find("png too big"), std::string::npos) << put.error().message;
  auto back = bundle->GetMap(*bundle->FindMap("ground"));
  ASSERT_TRUE(back);
  EXPECT_TRUE(SameMap(*back, original));
}

TEST(Bundle, ReadOnlyOpenRefusesEveryWrite) {
  const fs::path path = ScratchDir("db") / "site.db";
  ASSERT_TRUE(WriteNewBundle(path, {MakeTestMap("ground")}));
  const std::string before = ReadBytes(path);
  auto bundle = Bundle::Open(path, OpenMode::kReadOnly);
  ASSERT_TRUE(bundle) << ToString(bundle.error());
  EXPECT_TRUE(bundle->read_only());
  auto put = bundle->PutMap(MakeTestMap("first"));
  ASSERT_FALSE(put);
  EXPECT_EQ(put.error().code, ErrorCode::kPermissionDenied);
  EXPECT_NE(put.error().message.find(path.string()), std::string::npos);
  Status del = bundle->DeleteMap(*bundle->FindMap("ground"));
  ASSERT_FALSE(del);
  EXPECT_EQ(del.error().code, ErrorCode::kPermissionDenied);
  EXPECT_TRUE(bundle->IntegrityCheck());
  EXPECT_EQ(ReadBytes(path), before);
}

// Issue 12: a read-only open used to leave empty site.db-wal and site.db-shm beside the bundle
// (a read-only SQLite connection creates them and cannot remove them). Once the last connection
// of any kind closes, only site.db is left, byte for byte, and the read-only connection still
// refuses writes at the SQLite level too.
TEST(Bundle, ReadOnlyOpensLeaveOnlyTheBundleFileWhenTheLastOneCloses) {
  const fs::path dir = ScratchDir("ro_side_files");
  const fs::path path = dir / "site.db";
  const SiteMap map = MakeTestMap("ground", 3);
  ASSERT_TRUE(WriteNewBundle(path, {map}));
  ASSERT_EQ(DirectoryListing(dir), std::vector<std::string>{"site.db"});
  const std::string before = ReadBytes(path);
  {
    auto first = Bundle::Open(path, OpenMode::kReadOnly);
    ASSERT_TRUE(first) << ToString(first.error());
    auto second = Bundle::Open(path, OpenMode::kReadOnly);
    ASSERT_TRUE(second) << ToString(second.error());
    auto back = first->GetMap(*first->FindMap("ground"));
    ASSERT_TRUE(back);
    EXPECT_TRUE(SameMap(*back, map));
    ASSERT_TRUE(second->ListMaps());
    Status sql_write = first->state().db->Exec("DELETE FROM maps");
    ASSERT_FALSE(sql_write);
    EXPECT_NE(sql_write.error().message.find("readonly"), std::string::npos)
        << sql_write.error().message;
  }
  EXPECT_EQ(DirectoryListing(dir), std::vector<std::string>{"site.db"});
  EXPECT_EQ(ReadBytes(path), before);
  // Beside a read-write connection the side files stay while it is open, then go with it.
  {
    auto writer = Bundle::Open(path, OpenMode::kReadWrite);
    ASSERT_TRUE(writer);
    ASSERT_TRUE(writer->PutMap(MakeTestMap("first", 2)));
    auto reader = Bundle::Open(path, OpenMode::kReadOnly);
    ASSERT_TRUE(reader);
    EXPECT_TRUE(reader->FindMap("first"));
  }
  EXPECT_EQ(DirectoryListing(dir), std::vector<std::string>{"site.db"});
}

TEST(Bundle, ReadOnlyOpenWorksOnReadOnlyFileInReadOnlyDirectory) {
  const fs::path dir = ScratchDir("ro");
  const fs::path path = dir / "site.db";
  const SiteMap map = MakeTestMap("ground", 3);
  ASSERT_TRUE(WriteNewBundle(path, {map}));
  ASSERT_EQ(chmod(path.c_str(), 0444), 0);
  ASSERT_EQ(chmod(dir.c_str(), 0555), 0);
  const int code = RunUnprivileged([&]() -> int {
    auto bundle = Bundle::Open(path, OpenMode::kReadOnly);
    if (!bundle) return 1;
    auto id = bundle->FindMap("ground");
    if (!id) return 2;
    auto back = bundle->GetMap(*id);
    if (!back || !SameMap(*back, map)) return 3;
    auto put = bundle->PutMap(map);
    if (put || put.error().code != ErrorCode::kPermissionDenied) return 4;
    auto rw = Bundle::Open(path, OpenMode::kReadWrite);
    if (rw || rw.error().code != ErrorCode::kPermissionDenied) return 5;
    return 0;
  });
  chmod(dir.c_str(), 0755);
  EXPECT_EQ(code, 0);
  EXPECT_EQ(DirectoryListing(dir), std::vector<std::string>{"site.db"});
}

TEST(Bundle, ReadOnlyDirectoryWithUnfinishedWalIsRefusedNotMisread) {
  const fs::path source = ScratchDir("src") / "site.db";
  const fs::path dir = ScratchDir("ro");
  const fs::path path = dir / "site.db";
  ASSERT_TRUE(WriteNewBundle(source, {MakeTestMap("ground")}));
  auto writer = Bundle::Open(source, OpenMode::kReadWrite);
  ASSERT_TRUE(writer);
  ASSERT_TRUE(writer->PutMap(MakeTestMap("first", 2)));  // Lives in source-wal until checkpoint.
  fs::copy_file(source, path);
  fs::path wal = source;
  wal += "-wal";
  fs::path wal_copy = path;
  wal_copy += "-wal";
  ASSERT_GT(fs::file_size(wal), 0u);
  fs::copy_file(wal, wal_copy);
  ASSERT_EQ(chmod(dir.c_str(), 0555), 0);
  const int code = RunUnprivileged([&]() -> int {
    auto bundle = Bundle::Open(path, OpenMode::kReadOnly);
    if (bundle) return 1;
    if (bundle.error().code != ErrorCode::kFailedPrecondition) {
      std::fprintf(stderr, "%s\n", ToString(bundle.error()).c_str());
      return 2;
    }
    if (bundle.error().message.find("write-ahead log") == std::string::npos) return 3;
    return 0;
  });
  chmod(dir.c_str(), 0755);
  EXPECT_EQ(code, 0);
}

TEST(Bundle, RandomBytesAreDataLossAndLeftUnchanged) {
  const fs::path path = ScratchDir("db") / "junk.db";
  std::mt19937 rng(42);
  std::string junk(8192, '\0');
  for (char& c : junk) c = static_cast<char>(rng());
  WriteBytes(path, junk);
  for (OpenMode mode : {OpenMode::kReadOnly, OpenMode::kReadWrite, OpenMode::kCreate}) {
    auto bundle = Bundle::Open(path, mode);
    ASSERT_FALSE(bundle);
    EXPECT_EQ(bundle.error().code, ErrorCode::kDataLoss);
    EXPECT_NE(bundle.error().message.find(path.string()), std::string::npos);
  }
  Status write = WriteNewBundle(path, {MakeTestMap("ground")});
  ASSERT_FALSE(write);
  EXPECT_EQ(write.error().code, ErrorCode::kDataLoss);
  EXPECT_EQ(ReadBytes(path), junk);
  EXPECT_EQ(DirectoryListing(path.parent_path()), std::vector<std::string>{"junk.db"});
}

TEST(Bundle, TruncatedSqliteFileIsDataLossAndLeftUnchanged) {
  const fs::path path = ScratchDir("db") / "site.db";
  ASSERT_TRUE(WriteNewBundle(path, {MakeTestMap("ground", 1, 200, 200)}));
  std::string bytes = ReadBytes(path);
  ASSERT_GT(bytes.size(), 40000u);
  for (std::size_t keep : {bytes.size() / 2, std::size_t{4096 + 10}, std::size_t{60}}) {
    const std::string truncated = bytes.substr(0, keep);
    WriteBytes(path, truncated);
    for (OpenMode mode : {OpenMode::kReadOnly, OpenMode::kReadWrite, OpenMode::kCreate}) {
      auto bundle = Bundle::Open(path, mode);
      ASSERT_FALSE(bundle) << "kept " << keep;
      EXPECT_EQ(bundle.error().code, ErrorCode::kDataLoss) << ToString(bundle.error());
      EXPECT_NE(bundle.error().message.find(path.string()), std::string::npos);
    }
    EXPECT_FALSE(WriteNewBundle(path, {MakeTestMap("first")}));
    EXPECT_EQ(ReadBytes(path), truncated);
  }
}

TEST(Bundle, CorruptPagesAreDataLossNamingTheFileAndLeftUnchanged) {
  const fs::path path = ScratchDir("db") / "site.db";
  ASSERT_TRUE(WriteNewBundle(path, {MakeTestMap("ground", 1, 200, 200)}));
  std::string bytes = ReadBytes(path);
  // Overwrite every page after the first two (b-tree pages of the tables) with junk, keeping
  // the header and the schema page intact so that the file still opens.
  std::mt19937 rng(7);
  for (std::size_t i = std::size_t{2} * 4096; i < bytes.size(); ++i)
    bytes[i] = static_cast<char>(rng());
  WriteBytes(path, bytes);
  auto bundle = Bundle::Open(path, OpenMode::kReadOnly);
  if (bundle) {
    auto maps = bundle->ListMaps();
    auto map = maps ? bundle->GetMap(MapId{1}) : Result<SiteMap>(maps.error());
    ASSERT_FALSE(map);
    EXPECT_EQ(map.error().code, ErrorCode::kDataLoss) << ToString(map.error());
    EXPECT_NE(map.error().message.find(path.string()), std::string::npos);
    Status check = bundle->IntegrityCheck();
    ASSERT_FALSE(check);
    EXPECT_EQ(check.error().code, ErrorCode::kDataLoss);
  } else {
    EXPECT_EQ(bundle.error().code, ErrorCode::kDataLoss) << ToString(bundle.error());
  }
  EXPECT_EQ(ReadBytes(path), bytes);
}

TEST(Bundle, SqliteFileThatIsNotABundleIsRefusedAndUntouched) {
  const fs::path path = ScratchDir("db") / "other.db";
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(
        sqlite3_exec(db, "CREATE TABLE t(x); INSERT INTO t VALUES(1);", nullptr, nullptr, nullptr),
        SQLITE_OK);
    sqlite3_close(db);
  }
  const std::string before = ReadBytes(path);
  auto bundle = Bundle::Open(path, OpenMode::kReadWrite);
  ASSERT_FALSE(bundle);
  EXPECT_EQ(bundle.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_NE(bundle.error().message.find("not a reasonnavi bundle"), std::string::npos);
  EXPECT_EQ(ReadBytes(path), before);
}

TEST(Bundle, NewerSchemaIsFailedPreconditionAndNeverTouched) {
  const fs::path path = ScratchDir("db") / "site.db";
  ASSERT_TRUE(WriteNewBundle(path, {MakeTestMap("ground")}));
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    const std::string sql = "PRAGMA user_version = " + std::to_string(CurrentSchemaVersion() + 1);
    ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "PRAGMA wal_checkpoint(TRUNCATE)", nullptr, nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(db);
  }
  const std::string before = ReadBytes(path);
  for (OpenMode mode : {OpenMode::kReadOnly, OpenMode::kReadWrite, OpenMode::kCreate}) {
    auto bundle = Bundle::Open(path, mode);
    ASSERT_FALSE(bundle);
    EXPECT_EQ(bundle.error().code, ErrorCode::kFailedPrecondition);
    EXPECT_NE(bundle.error().message.find("newer"), std::string::npos) << bundle.error().message;
  }
  EXPECT_FALSE(WriteNewBundle(path, {MakeTestMap("first")}));
  EXPECT_EQ(ReadBytes(path), before);
}

TEST(Bundle, OlderSchemaIsMigratedKeepingItsMaps) {
  const fs::path path = ScratchDir("db") / "old.db";
  const SiteMap map = MakeTestMap("ground", 11);
  {
    // A version-1 file (what the first release wrote), with one map in it.
    auto connection =
        sql::Connection::Open(path, path.string(), SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    ASSERT_TRUE(connection);
    ASSERT_TRUE((*connection)->Exec("PRAGMA journal_mode = WAL"));
    ASSERT_TRUE(schema::MigrateTo(**connection, 1));
    auto version = schema::ReadUserVersion(**connection);
    ASSERT_TRUE(version);
    ASSERT_EQ(*version, 1);
  }
  {
    // Version 1 had no decision tables; put the map through the current code path by
    // inserting its rows into a v1 file: open read-only must refuse (needs migration).
    auto read_only = Bundle::Open(path, OpenMode::kReadOnly);
    ASSERT_FALSE(read_only);
    EXPECT_EQ(read_only.error().code, ErrorCode::kFailedPrecondition);
    EXPECT_NE(read_only.error().message.find("older"), std::string::npos);
  }
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db,
                           "INSERT INTO maps(name, grid_rows, grid_cols, resolution_m, origin_x, "
                           "origin_y, occupancy, labels_rows, labels_cols, room_labels, plan_png, "
                           "plan_transform, source_kind, source_path, load_notes, parameters_json, "
                           "prov_source_path, prov_source_sha256, prov_version, prov_created_utc, "
                           "content_sha256) VALUES('v1map', 1, 2, 0.05, 0, 0, x'0001', 0, 0, x'', "
                           "x'89', '[0.05,0,0,0,-0.05,0.1]', 'image', 'a.png', '', '{}', 'a.png', "
                           "'ab', '0.0.1', '2020-01-01T00:00:00Z', 'cd');"
                           "INSERT INTO rooms(map_id, room, number, name, type, polygon, area_m2, "
                           "centroid_x, centroid_y, label_x, label_y) VALUES(1, 0, 1, 'hall', '', "
                           "x'0100000000000000', 1.5, 0, 0, 0, 0);",
                           nullptr, nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(db);
  }
  auto bundle = Bundle::Open(path, OpenMode::kReadWrite);
  ASSERT_TRUE(bundle) << ToString(bundle.error());
  auto version = bundle->SchemaVersion();
  ASSERT_TRUE(version);
  EXPECT_EQ(*version, CurrentSchemaVersion());
  auto old_id = bundle->FindMap("v1map");
  ASSERT_TRUE(old_id);
  auto old_map = bundle->GetMap(*old_id);
  ASSERT_TRUE(old_map) << ToString(old_map.error());
  ASSERT_EQ(old_map->rooms.size(), 1u);
  EXPECT_EQ(old_map->rooms[0].name, "hall");
  EXPECT_EQ(old_map->plan.grid.cells[1], CellState::kOccupied);
  // And the migrated file takes new maps.
  auto id = bundle->PutMap(map);
  ASSERT_TRUE(id) << ToString(id.error());
  EXPECT_TRUE(SameMap(*bundle->GetMap(*id), map));
  EXPECT_TRUE(bundle->IntegrityCheck());
}

TEST(Bundle, OpenMissingFileWithoutCreateIsNotFound) {
  const fs::path path = ScratchDir("db") / "missing.db";
  auto bundle = Bundle::Open(path, OpenMode::kReadWrite);
  ASSERT_FALSE(bundle);
  EXPECT_EQ(bundle.error().code, ErrorCode::kNotFound);
  EXPECT_FALSE(fs::exists(path));
  auto read_only = Bundle::Open(path, OpenMode::kReadOnly);
  ASSERT_FALSE(read_only);
  EXPECT_EQ(read_only.error().code, ErrorCode::kNotFound);
  EXPECT_FALSE(fs::exists(path));
}

TEST(WriteNewBundle, WritesAValidBundleAndLeavesNoTempFiles) {
  const fs::path dir = ScratchDir("out");
  const fs::path path = dir / "site.db";
  ASSERT_TRUE(WriteNewBundle(path, {MakeTestMap("ground"), MakeTestMap("first", 2)}));
  EXPECT_EQ(DirectoryListing(dir), std::vector<std::string>{"site.db"});
  const mode_t mask = umask(0);
  umask(mask);
  struct stat info {};
  ASSERT_EQ(stat(path.c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, 0666 & ~mask) << "not the 0600 of the temp file";
  auto bundle = Bundle::Open(path, OpenMode::kReadOnly);
  ASSERT_TRUE(bundle);
  EXPECT_TRUE(bundle->IntegrityCheck());
  EXPECT_EQ(bundle->ListMaps()->size(), 2u);
}

TEST(WriteNewBundle, AddsToAnExistingBundleAndReplacesByName) {
  const fs::path path = ScratchDir("out") / "site.db";
  ASSERT_TRUE(WriteNewBundle(path, {MakeTestMap("ground", 1)}));
  const SiteMap replacement = MakeTestMap("ground", 5);
  ASSERT_TRUE(WriteNewBundle(path, {replacement, MakeTestMap("first", 2)}));
  auto bundle = Bundle::Open(path, OpenMode::kReadOnly);
  ASSERT_TRUE(bundle);
  auto maps = bundle->ListMaps();
  ASSERT_EQ(maps->size(), 2u);
  EXPECT_TRUE(SameMap(*bundle->GetMap(*bundle->FindMap("ground")), replacement));
}

TEST(WriteNewBundle, InvalidMapWritesNothing) {
  const fs::path dir = ScratchDir("out");
  SiteMap broken = MakeTestMap("first", 2);
  broken.rooms[1].id = RoomId{5};
  Status status = WriteNewBundle(dir / "site.db", {MakeTestMap("ground"), broken});
  ASSERT_FALSE(status);
  EXPECT_EQ(status.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(status.error().message.find("rooms[1].id"), std::string::npos)
      << status.error().message;
  EXPECT_TRUE(DirectoryListing(dir).empty());
  Status duplicate =
      WriteNewBundle(dir / "site.db", {MakeTestMap("ground"), MakeTestMap("ground")});
  ASSERT_FALSE(duplicate);
  EXPECT_EQ(duplicate.error().code, ErrorCode::kInvalidArgument);
  EXPECT_TRUE(DirectoryListing(dir).empty());
}

TEST(WriteNewBundle, FailureAfterTheTempFileExistsRemovesIt) {
  // A failure inside SQLite while the temp file is being filled: SQLite stores NaN as NULL,
  // which the NOT NULL column refuses.
  const fs::path dir = ScratchDir("out");
  SiteMap map = MakeTestMap("ground");
  map.plan.labels[1].position.x = std::numeric_limits<double>::quiet_NaN();
  Status status = WriteNewBundle(dir / "site.db", {MakeTestMap("first"), map});
  ASSERT_FALSE(status);
  EXPECT_EQ(status.error().code, ErrorCode::kInvalidArgument) << ToString(status.error());
  EXPECT_NE(status.error().message.find("map_labels.x"), std::string::npos)
      << status.error().message;
  EXPECT_TRUE(DirectoryListing(dir).empty()) << DirectoryListing(dir).front();
}

TEST(WriteNewBundle, UnwritableDirectoryIsPermissionDeniedNamingThePath) {
  const fs::path dir = ScratchDir("locked");
  ASSERT_EQ(chmod(dir.c_str(), 0555), 0);
  const fs::path path = dir / "site.db";
  const int code = RunUnprivileged([&]() -> int {
    Status status = WriteNewBundle(path, {MakeTestMap("ground")});
    if (status) return 1;
    if (status.error().code != ErrorCode::kPermissionDenied) return 2;
    if (status.error().message.find(path.string()) == std::string::npos) return 3;
    auto create = Bundle::Open(path, OpenMode::kCreate);
    if (create || create.error().code != ErrorCode::kPermissionDenied) return 4;
    return 0;
  });
  chmod(dir.c_str(), 0755);
  EXPECT_EQ(code, 0);
  EXPECT_TRUE(DirectoryListing(dir).empty());
  // Also as root: /sys refuses file creation to everyone.
  Status sys = WriteNewBundle("/sys/reasonnavi-test-site.db", {MakeTestMap("ground")});
  ASSERT_FALSE(sys);
  EXPECT_EQ(sys.error().code, ErrorCode::kPermissionDenied) << ToString(sys.error());
  EXPECT_NE(sys.error().message.find("/sys/reasonnavi-test-site.db"), std::string::npos);
}

}  // namespace
}  // namespace reasonnavi::cache
