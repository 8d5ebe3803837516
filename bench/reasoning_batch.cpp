// Reasoning batch figures against an in-process loopback MLLM server (issue 3 benchmarks):
//  1. MLLM calls per goal: one model (two-stage) and a two-model ensemble with a judge, where the
//     second model is scripted to disagree on every 4th goal; how often agreement saved the
//     discriminator.
//  2. Batch throughput with 200 ms injected server latency: --jobs 8 against the --jobs 1
//     baseline in the same process (ratio).
// Run: build-*/bench/reasonnavi_bench_reasoning_batch [goals=16] [latency_ms=200]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "loopback_server.hpp"
#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/reasoning/batch.hpp"
#include "reasonnavi/reasoning/bundle_store.hpp"
#include "replies.hpp"
#include "site_fixture.hpp"

using namespace reasonnavi;
namespace rr = reasonnavi::reasoning;

namespace {

std::optional<std::string> NoEnv(const char*) { return std::nullopt; }

rr::ModelConfig Model(const testing::LoopbackServer& s, const std::string& name) {
  rr::ModelConfig m;
  m.name = "openai/" + name;
  m.provider = "openai";
  m.model = name;
  m.base_url = s.url() + "/v1";
  m.token_limit_field = "max_tokens";
  return m;
}

std::unique_ptr<rr::BundleDecisionStore> FreshStore(const std::string& tag) {
  const auto path =
      std::filesystem::temp_directory_path() / ("reasonnavi_bench_batch_" + tag + ".db");
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path.string() + suffix);
  if (!cache::WriteNewBundle(path, {testing::TwoRoomSite()})) std::abort();
  return std::move(*rr::BundleDecisionStore::Open(path, ""));
}

std::vector<GoalSpec> Goals(int n) {
  std::vector<GoalSpec> goals;
  goals.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) goals.push_back(GoalSpec{.category = "object " + std::to_string(i)});
  return goals;
}

// Goal index from the prompt text ("object 7").
int GoalIndex(const std::string& text) {
  const auto pos = text.find("\"object ");
  return pos == std::string::npos ? 0 : std::atoi(text.c_str() + pos + 8);
}

double RunBatch(testing::LoopbackServer& server, int goals, int jobs, rr::BatchReport* out) {
  auto store = FreshStore("jobs" + std::to_string(jobs));
  auto http = rr::MakeCurlTransport();
  rr::MllmClient client(*http, rr::SystemClock(), &NoEnv);
  rr::BatchConfig config{.reason = {.reasoners = {Model(server, "m")}}, .jobs = jobs};
  const auto start = std::chrono::steady_clock::now();
  auto report =
      rr::ReasonBatch(Goals(goals), store->site(), store->map_hash(), config, client, *store);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!report) {
    std::fprintf(stderr, "batch failed: %s\n", ToString(report.error()).c_str());
    std::exit(1);
  }
  if (out) *out = *report;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const int goals = argc > 1 ? std::atoi(argv[1]) : 16;
  const int latency_ms = argc > 2 ? std::atoi(argv[2]) : 200;
  testing::LoopbackServer server;
  std::atomic<int> delay{0};
  server.SetFallback([&](const testing::RecordedRequest& r) {
    const auto p = testing::Classify(r);
    const std::chrono::milliseconds d(delay.load());
    if (p.stage == testing::Stage::kJudge) {
      return testing::ScriptedReply{.body = testing::OpenAiText("Decision: Model 1"), .delay = d};
    }
    const int goal = GoalIndex(p.first_text);
    const bool disagree = p.model == "b" && goal % 4 == 3;
    const std::string room = disagree ? "Room 2" : "Room 1";
    return testing::ScriptedReply{
        .body = testing::OpenAiText(p.stage == testing::Stage::kRoom ? room : "node 2"),
        .delay = d};
  });

  // 1. Calls per goal.
  {
    rr::BatchReport single;
    RunBatch(server, 20, 4, &single);
    auto store = FreshStore("ensemble");
    auto http = rr::MakeCurlTransport();
    rr::MllmClient client(*http, rr::SystemClock(), &NoEnv);
    rr::BatchConfig config{.reason = {.reasoners = {Model(server, "a"), Model(server, "b")},
                                      .judge = Model(server, "judge")},
                           .jobs = 4};
    server.ClearRequests();
    auto report =
        rr::ReasonBatch(Goals(20), store->site(), store->map_hash(), config, client, *store);
    if (!report) return 1;
    std::printf("calls per goal, single model (two-stage): %.2f over %d goals\n",
                static_cast<double>(single.calls) / single.goals, single.goals);
    std::printf(
        "calls per goal, ensemble of 2 + judge:    %.2f over %d goals (%lld HTTP requests); "
        "agreement skipped the discriminator for %d of %d goals (%.0f%%), judged %d\n",
        static_cast<double>(report->calls) / report->goals, report->goals,
        static_cast<long long>(server.request_count()), report->agreed, report->goals,
        100.0 * report->agreed / report->goals, report->discriminator_used);
  }
  // 2. Throughput with injected latency.
  delay = latency_ms;
  rr::BatchReport r1, r8;
  const double t1 = RunBatch(server, goals, 1, &r1);
  const double t8 = RunBatch(server, goals, 8, &r8);
  std::printf(
      "batch of %d goals (2 calls each) with %d ms server latency: --jobs 1 %.2f s, "
      "--jobs 8 %.2f s, speed-up %.2fx (ideal 8x)\n",
      goals, latency_ms, t1, t8, t1 / t8);
  return r1.decided == goals && r8.decided == goals ? 0 : 1;
}
