// The review server beside a writer in another process (issue 12, item 1): page reads and
// edits over real HTTP while `reasonnavi reason --refresh --jobs 4` writes the same bundle.
// Every edit the server acknowledged must be in the audit that a third process reads.
#include <gtest/gtest.h>
#include <httplib.h>
#include <sys/wait.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "fixture_bundle.hpp"
#include "reasonnavi/cache/bundle.hpp"
#include "running_server.hpp"
#include "test_data.hpp"
#include "writer_process.hpp"

namespace reasonnavi::review {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::AuditFromAnotherProcess;
using testing::CommandRun;
using testing::ReadThePage;
using testing::RunningServer;
using testing::RunReasonWriter;

using ReviewBesideAWriterTest = testing::FixtureBundleTest<1>;

// `threads` clients rename rooms at once; returns the names the server acknowledged.
std::vector<std::string> RenameConcurrently(const RunningServer& server, int round, int threads,
                                            int edits) {
  std::mutex mutex;
  std::vector<std::string> acked;
  std::vector<std::thread> clients;
  clients.reserve(static_cast<std::size_t>(threads));
  for (int t = 0; t < threads; ++t) {
    clients.emplace_back([&, t] {
      auto client = server.Client();
      for (int i = 0; i < edits; ++i) {
        std::string name = "r";
        name.append(std::to_string(round)).append("-").append(std::to_string(t));
        name.append("-").append(std::to_string(i));
        auto r = client.Post("/api/maps/1/rooms/" + std::to_string(t % 4), server.Csrf(),
                             json({{"name", name}}).dump(), "application/json");
        ASSERT_TRUE(r);
        EXPECT_EQ(r->status, 200) << r->body;
        if (r->status == 200 && json::parse(r->body, nullptr, false).value("ok", false)) {
          std::lock_guard lock(mutex);
          acked.push_back(name);
        }
      }
    });
  }
  for (auto& c : clients) c.join();
  return acked;
}

// The sequence that lost edits, made deterministic: a connection of this process stays open
// (a request in flight), the page's reads open and close others, a writer process runs and
// exits, then clients edit. Before the fix, opening a bundle closed a second descriptor of the
// file, which dropped every POSIX lock of this process on it; the writer then thought itself
// the last connection and deleted the WAL on exit, and edits committed into the deleted log
// were acknowledged and lost.
TEST_F(ReviewBesideAWriterTest, EveryAcknowledgedEditIsInTheAuditOfAnotherProcess) {
  RunningServer server(bundle_);
  auto in_flight = cache::Bundle::Open(bundle_, cache::OpenMode::kReadOnly);
  ASSERT_TRUE(in_flight) << in_flight.error().message;
  ASSERT_TRUE(in_flight->ListMaps());
  fs::path wal = bundle_;
  wal += "-wal";
  std::vector<std::string> acked;
  constexpr int kRounds = 3;
  for (int round = 0; round < kRounds; ++round) {
    ReadThePage(server);
    const CommandRun writer = RunReasonWriter(bundle_);
    ASSERT_EQ(writer.exit_code, 0) << writer.output;
    // This process still has a connection open: the writer must have left the log alone.
    EXPECT_TRUE(fs::exists(wal)) << "round " << round << ": the writer process deleted " << wal;
    const std::vector<std::string> round_acked = RenameConcurrently(server, round, 8, 5);
    EXPECT_EQ(round_acked.size(), 40U);
    acked.insert(acked.end(), round_acked.begin(), round_acked.end());
  }
  // Read while this process's connections are still open (no checkpoint on close to help).
  const std::set<std::string> audited = AuditFromAnotherProcess(bundle_);
  int lost = 0;
  for (const std::string& name : acked) {
    if (audited.count(name) == 0) {
      ++lost;
      ADD_FAILURE() << "acknowledged rename '" << name << "' has no audit row";
    }
  }
  EXPECT_EQ(lost, 0);
  EXPECT_TRUE(in_flight->IntegrityCheck());
}

// The traffic of the report, bounded: 20 clients read the page and rename while reason writers
// run one after another in another process. The outcome must not depend on the interleaving:
// every acknowledged rename is audited and the bundle passes its integrity check.
// Its "no answer" failures came from the server's connection handling, not the bundle: a
// listen backlog of 5 and finished connections still counted against max_connections (see
// connections_test.cpp).
// With those fixed it still failed 3 runs in 40 ("disk I/O error" on reads, acknowledged renames
// missing from the audit) while connections read the bundle through a memory map; the bundle's
// connections now read with pread (cache/src/bundle.cpp, mmap_size = 0): 0 failures in 45.
TEST_F(ReviewBesideAWriterTest, PageTrafficBesideAWriterLosesNoAcknowledgedEdit) {
  RunningServer server(bundle_);
  std::atomic<bool> done{false};
  std::atomic<int> writer_failures{0};
  std::thread writer([&] {
    while (!done.load()) {
      if (RunReasonWriter(bundle_).exit_code != 0) ++writer_failures;
    }
  });
  constexpr int kClients = 20;
  constexpr int kEdits = 6;
  std::mutex mutex;
  std::vector<std::string> acked;
  std::vector<std::string> failures;
  std::vector<std::thread> clients;
  clients.reserve(kClients);
  for (int c = 0; c < kClients; ++c) {
    clients.emplace_back([&, c] {
      auto client = server.Client();
      for (int i = 0; i < kEdits; ++i) {
        for (const char* path : {"/api/maps/1", "/api/maps/1/goals", "/api/maps/1/audit"}) {
          auto r = client.Get(path);
          if (!r || r->status != 200) {
            std::lock_guard lock(mutex);
            failures.push_back(std::string("GET ") + path + ": " +
                               (r ? r->body : "no answer: " + httplib::to_string(r.error())));
          }
        }
        std::string name = "p";
        name.append(std::to_string(c)).append("-").append(std::to_string(i));
        auto r = client.Post("/api/maps/1/rooms/" + std::to_string(c % 4), server.Csrf(),
                             json({{"name", name}}).dump(), "application/json");
        std::lock_guard lock(mutex);
        if (r && r->status == 200) {
          acked.push_back(name);
        } else {
          failures.push_back("POST " + name + ": " +
                             (r ? r->body : "no answer: " + httplib::to_string(r.error())));
        }
      }
    });
  }
  for (auto& c : clients) c.join();
  done = true;
  writer.join();
  EXPECT_EQ(writer_failures.load(), 0);
  std::string listed;
  for (std::size_t i = 0; i < failures.size() && i < 8; ++i) listed += "\n  " + failures[i];
  EXPECT_TRUE(failures.empty()) << failures.size() << " failed:" << listed;
  EXPECT_EQ(acked.size(), static_cast<std::size_t>(kClients * kEdits));
  const std::set<std::string> audited = AuditFromAnotherProcess(bundle_);
  for (const std::string& name : acked) {
    EXPECT_EQ(audited.count(name), 1U) << "acknowledged rename '" << name << "' is not audited";
  }
  auto bundle = cache::Bundle::Open(bundle_, cache::OpenMode::kReadOnly);
  ASSERT_TRUE(bundle);
  EXPECT_TRUE(bundle->IntegrityCheck());
}

}  // namespace
}  // namespace reasonnavi::review
