// Reasoning overheads (issue 3 benchmarks), Google Benchmark:
//  - BM_PrepareCall: everything before the network for one stage-1 call with the ~1024 px
//    overview render: render lookup, conversation, base64, request JSON (real + redacted),
//    cache key SHA-256. Baseline BM_CopyPng: copying the same PNG bytes once.
//  - BM_CachedDecisionLookup / BM_CachedCallLookup: a decision (call) found by key in a bundle on
//    disk holding 200 decisions. Baseline BM_OpenBundle: opening the bundle (what a lookup would
//    cost without a long-lived connection).
// Run: build-*/bench/reasonnavi_bench_reasoning_overhead
#include <benchmark/benchmark.h>

#include <filesystem>

#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/core/hash.hpp"
#include "reasonnavi/reasoning/bundle_store.hpp"
#include "reasonnavi/reasoning/chat.hpp"
#include "reasonnavi/reasoning/prompts.hpp"
#include "reasonnavi/reasoning/reasoner.hpp"
#include "site_fixture.hpp"

namespace rr = reasonnavi::reasoning;
using namespace reasonnavi;

namespace {

const SiteMap& Site() {
  static const SiteMap site = testing::TwoRoomSite();
  return site;
}

rr::ModelConfig Model() {
  rr::ModelConfig m;
  m.name = "openai/gpt-4o";
  m.provider = "openai";
  m.model = "gpt-4o";
  m.base_url = "https://api.openai.com/v1";
  return m;
}

void BM_PrepareCall(benchmark::State& state) {
  const SiteMap& site = Site();
  const auto prompt = *rr::GetPrompt("stage1_room");
  const rr::ModelConfig model = Model();
  std::size_t bytes = 0;
  int width = 0;
  for (auto _ : state) {
    const Render* overview = nullptr;
    for (const Render& r : site.renders) {
      if (r.kind == RenderKind::kRoomsOverview) overview = &r;
    }
    width = overview->width;
    auto text = rr::RenderPrompt(prompt, {{"goal", "a bed"},
                                          {"room_count", "2"},
                                          {"room_list", "Room 1 (BEDROOM), Room 2 (KITCHEN)"}});
    rr::Conversation c{.system = "system",
                       .turns = {rr::ChatTurn{.text = *text, .images = {overview->png}}}};
    auto built =
        rr::BuildRequest(model, c, "sk-key", {{"map", "hash"}, {"templates", "stage1_room@1"}});
    bytes = built->http.body.size();
    benchmark::DoNotOptimize(built->cache_key);
  }
  state.counters["body_bytes"] = static_cast<double>(bytes);
  state.counters["image_long_side_px"] = width;
}
BENCHMARK(BM_PrepareCall)->Unit(benchmark::kMillisecond);

// Worst case: a 1 MiB PNG payload (a photo-like 1024 px image; flat-palette renders are far
// smaller), which also crosses libcurl's 1 MiB Expect: 100-continue threshold.
void BM_PrepareCall1MiB(benchmark::State& state) {
  const rr::ModelConfig model = Model();
  EncodedImage png(1u << 20);
  for (std::size_t i = 0; i < png.size(); ++i)
    png[i] = static_cast<std::uint8_t>((i * 2654435761u) >> 13);
  for (auto _ : state) {
    rr::Conversation c{.system = "system",
                       .turns = {rr::ChatTurn{.text = "Which room?", .images = {png}}}};
    auto built = rr::BuildRequest(model, c, "sk-key", {{"map", "hash"}});
    benchmark::DoNotOptimize(built->cache_key);
  }
}
BENCHMARK(BM_PrepareCall1MiB)->Unit(benchmark::kMillisecond);

void BM_CopyPng(benchmark::State& state) {
  const SiteMap& site = Site();
  for (auto _ : state) {
    EncodedImage copy = site.renders.front().png;
    benchmark::DoNotOptimize(copy.data());
  }
}
BENCHMARK(BM_CopyPng)->Unit(benchmark::kMillisecond);

struct StoreFixture {
  std::filesystem::path path;
  std::unique_ptr<rr::BundleDecisionStore> store;
  std::vector<std::string> keys;
  std::vector<std::string> call_keys;
};

StoreFixture& Store() {
  static StoreFixture f = [] {
    StoreFixture s;
    s.path = std::filesystem::temp_directory_path() / "reasonnavi_bench_reasoning.db";
    std::filesystem::remove(s.path);
    std::filesystem::remove(s.path.string() + "-wal");
    std::filesystem::remove(s.path.string() + "-shm");
    if (!cache::WriteNewBundle(s.path, {Site()})) std::abort();
    s.store = std::move(*rr::BundleDecisionStore::Open(s.path, ""));
    for (int i = 0; i < 200; ++i) {
      rr::Decision d;
      d.goal = GoalSpec{.category = "object" + std::to_string(i)};
      d.goal_label = d.goal.category;
      d.outcome = rr::ReasonOutcome::kAnswered;
      d.decision_key = Sha256Hex("decision" + std::to_string(i));
      d.chosen.room = RoomId{0};
      d.chosen.node = NodeId{1};
      d.chosen.position = {2.5, 3.0};
      rr::ReasonerRun run;
      run.reasoner = "openai/gpt-4o";
      run.outcome = rr::ReasonOutcome::kAnswered;
      for (int k = 0; k < 2; ++k) {
        rr::CallRecord c;
        c.cache_key = Sha256Hex("call" + std::to_string(i) + "/" + std::to_string(k));
        c.outcome = rr::CallOutcome::kAnswered;
        c.text = "Room 1";
        c.request_json = "{}";
        c.response_body = "{}";
        run.calls.push_back(c);
        s.call_keys.push_back(c.cache_key);
      }
      d.calls = run.calls;
      d.runs.push_back(run);
      if (!s.store->SaveDecision(d)) std::abort();
      s.keys.push_back(d.decision_key);
    }
    return s;
  }();
  return f;
}

void BM_CachedDecisionLookup(benchmark::State& state) {
  StoreFixture& f = Store();
  std::size_t i = 0;
  for (auto _ : state) {
    auto hit = f.store->HasDecision(f.keys[i++ % f.keys.size()]);
    if (!hit || !*hit) state.SkipWithError("lookup missed");
  }
}
BENCHMARK(BM_CachedDecisionLookup)->Unit(benchmark::kMicrosecond);

void BM_CachedCallLookup(benchmark::State& state) {
  StoreFixture& f = Store();
  std::size_t i = 0;
  for (auto _ : state) {
    auto hit = f.store->FindCall(f.call_keys[i++ % f.call_keys.size()]);
    if (!hit || !*hit) state.SkipWithError("lookup missed");
  }
}
BENCHMARK(BM_CachedCallLookup)->Unit(benchmark::kMicrosecond);

void BM_OpenBundle(benchmark::State& state) {
  StoreFixture& f = Store();
  for (auto _ : state) {
    auto b = cache::Bundle::Open(f.path, cache::OpenMode::kReadOnly);
    benchmark::DoNotOptimize(b.has_value());
  }
}
BENCHMARK(BM_OpenBundle)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
