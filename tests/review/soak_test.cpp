// Soak test of the review server (issue 12): for REASONNAVI_SOAK_SECONDS (20 s unless set;
// minutes by hand), clients mix page reads and room renames over real HTTP while a
// `reasonnavi reason --refresh --jobs 4` writer process rewrites the same bundle again and
// again. Each client's mix comes from its own fixed seed and is bounded in requests as well
// as in time. At the end every acknowledged rename must be in the audit another process reads,
// nothing may have failed, and the bundle must pass PRAGMA integrity_check. The figures are
// printed and recorded as test properties.
#include <gtest/gtest.h>
#include <httplib.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "reasonnavi/cache/bundle.hpp"
#include "running_server.hpp"
#include "writer_process.hpp"

namespace reasonnavi::review {
namespace {

using nlohmann::json;
using testing::AuditFromAnotherProcess;
using testing::RunningServer;
using testing::RunReasonWriter;

// REASONNAVI_SOAK_SECONDS in 1..86400, 20 when unset; 0 (after a test failure) when malformed.
int SoakSeconds() {
  const char* text = std::getenv("REASONNAVI_SOAK_SECONDS");
  if (text == nullptr || *text == '\0') return 20;
  char* end = nullptr;
  const long seconds = std::strtol(text, &end, 10);
  if (*end != '\0' || seconds < 1 || seconds > 86'400) {
    ADD_FAILURE() << "REASONNAVI_SOAK_SECONDS must be a whole number of seconds in 1..86400, got '"
                  << text << "'";
    return 0;
  }
  return static_cast<int>(seconds);
}

struct SoakTally {
  std::mutex mutex;
  std::vector<std::string> acked;  // Renames answered {"ok": true}.
  std::vector<std::string> errors;
  std::atomic<long> requests{0};

  void Error(std::string what) {
    std::lock_guard lock(mutex);
    errors.push_back(std::move(what));
  }
};

// One client until `deadline` or `max_requests`: 3 in 4 requests read one of the page's
// resources, the others rename one of the four rooms to a name no other request uses.
void SoakClient(const RunningServer& server, int client_index, int max_requests,
                std::chrono::steady_clock::time_point deadline, SoakTally& tally) {
  static constexpr std::array<const char*, 5> kReads = {"/api/status", "/api/maps", "/api/maps/1",
                                                        "/api/maps/1/goals", "/api/maps/1/audit"};
  std::mt19937 random(static_cast<std::uint32_t>(1000 + client_index));
  auto client = server.Client();
  for (int i = 0; i < max_requests && std::chrono::steady_clock::now() < deadline; ++i) {
    ++tally.requests;
    const std::uint32_t pick = random() % 4;
    if (pick != 0) {
      const char* path = kReads[random() % kReads.size()];
      auto r = client.Get(path);
      if (!r || r->status != 200) {
        tally.Error(std::string("GET ") + path + ": " + (r ? r->body : "no answer"));
      }
      continue;
    }
    const std::string name = "soak" + std::to_string(client_index) + "-" + std::to_string(i);
    auto r = client.Post("/api/maps/1/rooms/" + std::to_string(random() % 4), server.Csrf(),
                         json({{"name", name}}).dump(), "application/json");
    if (r && r->status == 200 && json::parse(r->body, nullptr, false).value("ok", false)) {
      std::lock_guard lock(tally.mutex);
      tally.acked.push_back(name);
    } else {
      tally.Error("POST " + name + ": " + (r ? r->body : "no answer"));
    }
  }
}

using ReviewSoakTest = testing::FixtureBundleTest<1>;

TEST_F(ReviewSoakTest, ReadsEditsAndAWriterProcessLoseNothingOverTime) {
  const int seconds = SoakSeconds();
  ASSERT_GT(seconds, 0);
  constexpr int kClients = 8;
  constexpr int kMaxRequestsPerSecond = 50;  // Per client: the bound on the mix.
  RunningServer server(bundle_);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);

  std::atomic<int> writer_runs{0};
  std::atomic<int> writer_failures{0};
  std::thread writer([&] {
    while (std::chrono::steady_clock::now() < deadline) {
      const testing::CommandRun run = RunReasonWriter(bundle_);
      ++writer_runs;
      if (run.exit_code != 0) ++writer_failures;
    }
  });
  SoakTally tally;
  std::vector<std::thread> clients;
  clients.reserve(kClients);
  for (int c = 0; c < kClients; ++c) {
    clients.emplace_back(
        [&, c] { SoakClient(server, c, seconds * kMaxRequestsPerSecond, deadline, tally); });
  }
  for (auto& c : clients) c.join();
  writer.join();

  const std::set<std::string> audited = AuditFromAnotherProcess(bundle_);
  std::size_t acked_audited = 0;
  for (const std::string& name : tally.acked) {
    if (audited.count(name) == 1) {
      ++acked_audited;
    } else {
      ADD_FAILURE() << "acknowledged rename '" << name << "' is not audited";
    }
  }
  std::printf(
      "soak: %d s, requests %ld, edits acknowledged %zu, edits audited %zu, errors %zu, "
      "reason writer runs %d (%d failed)\n",
      seconds, tally.requests.load(), tally.acked.size(), acked_audited, tally.errors.size(),
      writer_runs.load(), writer_failures.load());
  RecordProperty("requests", static_cast<int>(tally.requests.load()));
  RecordProperty("edits_acknowledged", static_cast<int>(tally.acked.size()));
  RecordProperty("edits_audited", static_cast<int>(acked_audited));
  RecordProperty("errors", static_cast<int>(tally.errors.size()));

  EXPECT_TRUE(tally.errors.empty())
      << tally.errors.size()
      << " failed, first: " << (tally.errors.empty() ? "" : tally.errors.front());
  EXPECT_GT(tally.acked.size(), 0U);
  EXPECT_GT(writer_runs.load(), 0);
  EXPECT_EQ(writer_failures.load(), 0);
  auto bundle = cache::Bundle::Open(bundle_, cache::OpenMode::kReadOnly);
  ASSERT_TRUE(bundle) << bundle.error().message;
  EXPECT_TRUE(bundle->IntegrityCheck());
}

}  // namespace
}  // namespace reasonnavi::review
