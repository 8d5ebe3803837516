// Batches against a real bundle on disk and a loopback MLLM: decisions cached (zero requests on
// rerun), --refresh, --jobs, secrets kept out of the bundle, and kill -9 mid-batch.
#include "reasonnavi/reasoning/batch.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <thread>

#include "loopback_server.hpp"
#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/cache/decision_store.hpp"
#include "reasonnavi/preprocess/image_io.hpp"
#include "reasonnavi/reasoning/bundle_store.hpp"
#include "replies.hpp"
#include "site_fixture.hpp"
#include "test_data.hpp"

namespace reasonnavi::reasoning {
namespace {

using testing::Classify;
using testing::LoopbackServer;
using testing::OpenAiText;
using testing::RecordedRequest;
using testing::ScriptedReply;
using testing::Stage;

constexpr const char* kKey = "sk-batch-SECRET-9f8e7d6c5b4a";
std::optional<std::string> KeyEnv(const char* name) {
  if (std::string(name) == "OPENAI_API_KEY") return std::string(kKey);
  return std::nullopt;
}

std::filesystem::path MakeBundle(const std::string& name) {
  const auto dir = testing::ScratchDir(name);
  auto path = dir / "site.db";
  const Status written = cache::WriteNewBundle(path, {testing::TwoRoomSite()});
  EXPECT_TRUE(written.has_value()) << (written ? "" : ToString(written.error()));
  return path;
}

ModelConfig Model(const LoopbackServer& server) {
  ModelConfig m;
  m.name = "openai/gpt-test";
  m.provider = "openai";
  m.model = "gpt-test";
  m.base_url = server.url() + "/v1";
  m.api_key_env = "OPENAI_API_KEY";
  m.retry.max_retries = 0;
  return m;
}

void ScriptGoodAnswers(LoopbackServer& server, std::chrono::milliseconds delay = {}) {
  server.SetFallback([delay](const RecordedRequest& r) {
    const auto p = Classify(r);
    return ScriptedReply{.body = OpenAiText(p.stage == Stage::kRoom ? "Room 1" : "node 2"),
                         .delay = delay};
  });
}

std::vector<GoalSpec> Goals(int n) {
  const char* names[] = {"bed", "chair", "tv", "couch", "toilet", "potted plant", "sink", "lamp"};
  std::vector<GoalSpec> goals;
  goals.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    goals.push_back(GoalSpec{.category = names[i % 8] + std::string(i >= 8 ? "2" : "")});
  return goals;
}

Image Filled(int width, int height, int channels, std::uint8_t value) {
  return Image{.width = width,
               .height = height,
               .channels = channels,
               .pixels = std::vector<std::uint8_t>(static_cast<std::size_t>(width) *
                                                       static_cast<std::size_t>(height) *
                                                       static_cast<std::size_t>(channels),
                                                   value)};
}

std::string FileBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(ReasonBatch, RerunMakesZeroRequestsAndRefreshCallsAgain) {
  const auto path = MakeBundle("rerun");
  LoopbackServer server;
  ScriptGoodAnswers(server);
  auto http = MakeCurlTransport();
  MllmClient client(*http, SystemClock(), &KeyEnv);
  const BatchConfig config{.reason = {.reasoners = {Model(server)}}, .jobs = 3};
  {
    auto store = BundleDecisionStore::Open(path, "");
    ASSERT_TRUE(store.has_value()) << ToString(store.error());
    (*store)->AddKnownSecret(kKey);
    auto report =
        ReasonBatch(Goals(4), (*store)->site(), (*store)->map_hash(), config, client, **store);
    ASSERT_TRUE(report.has_value()) << ToString(report.error());
    EXPECT_EQ(report->decided, 4);
    EXPECT_EQ(report->calls, 8);
    EXPECT_EQ(server.request_count(), 8u);
  }
  server.ClearRequests();
  {
    auto store = BundleDecisionStore::Open(path, "ground");
    ASSERT_TRUE(store.has_value());
    auto report =
        ReasonBatch(Goals(4), (*store)->site(), (*store)->map_hash(), config, client, **store);
    ASSERT_TRUE(report.has_value());
    EXPECT_EQ(report->cached, 4);
    EXPECT_EQ(report->decided, 0);
    EXPECT_EQ(server.request_count(), 0u);  // Zero HTTP requests on a rerun.
    BatchConfig refresh = config;
    refresh.reason.refresh = true;
    auto again =
        ReasonBatch(Goals(2), (*store)->site(), (*store)->map_hash(), refresh, client, **store);
    ASSERT_TRUE(again.has_value());
    EXPECT_EQ(again->decided, 2);
    EXPECT_EQ(server.request_count(), 4u);
    EXPECT_TRUE((*store)->IntegrityCheck().has_value());
  }
  // The listing shows one row per goal with the decision.
  auto rows = ListDecisionRows(path, "");
  ASSERT_TRUE(rows.has_value()) << ToString(rows.error());
  ASSERT_EQ(rows->size(), 4u);
  // Goals are stored in completion order (3 jobs): find the bed's row.
  const auto bed = std::find_if(rows->begin(), rows->end(),
                                [](const DecisionRow& r) { return r.goal == "bed"; });
  ASSERT_NE(bed, rows->end());
  EXPECT_EQ(bed->status, "ok");
  EXPECT_EQ(bed->room_number, 1);
  EXPECT_EQ(bed->node_number, 2);
  EXPECT_EQ(bed->calls, 2);
  EXPECT_EQ(bed->models, "openai/gpt-test");
  EXPECT_EQ(bed->strategy, "two_stage");
  EXPECT_DOUBLE_EQ(bed->x, 2.5);
  // The key was sent to the server but never reached the bundle.
  EXPECT_EQ(server.requests().at(0).headers.at("authorization"), std::string("Bearer ") + kKey);
  for (const auto& f : {path, std::filesystem::path(path.string() + "-wal")}) {
    if (std::filesystem::exists(f)) {
      EXPECT_EQ(FileBytes(f).find(kKey), std::string::npos) << f;
    }
  }
}

TEST(ReasonBatch, FailuresAreRecordedButNeverServedAsCacheHits) {
  const auto path = MakeBundle("failures");
  LoopbackServer server;
  server.SetFallback([](const RecordedRequest&) {
    return ScriptedReply{.status = 429,
                         .body = R"({"error":{"message":"quota","code":"insufficient_quota"}})"};
  });
  auto http = MakeCurlTransport();
  MllmClient client(*http, SystemClock(), &KeyEnv);
  const BatchConfig config{.reason = {.reasoners = {Model(server)}}};
  auto store = BundleDecisionStore::Open(path, "");
  ASSERT_TRUE(store.has_value());
  auto first =
      ReasonBatch(Goals(1), (*store)->site(), (*store)->map_hash(), config, client, **store);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->failed, 1);
  EXPECT_NE(first->failures[0].find("quota"), std::string::npos);
  EXPECT_EQ(server.request_count(), 1u);  // Quota errors are not retried.
  ScriptGoodAnswers(server);
  auto second =
      ReasonBatch(Goals(1), (*store)->site(), (*store)->map_hash(), config, client, **store);
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(second->decided, 1);
  EXPECT_EQ(server.request_count(), 3u);
  auto rows = ListDecisionRows(path, "");
  ASSERT_TRUE(rows.has_value());
  ASSERT_EQ(rows->size(), 1u);
  EXPECT_EQ((*rows)[0].status, "ok");
}

TEST(ListDecisionRows, AHumanOverrideTakesPrecedence) {
  const auto path = MakeBundle("override");
  auto http = MakeCurlTransport();
  MllmClient client(*http, SystemClock(), &KeyEnv);
  {
    auto store = BundleDecisionStore::Open(path, "");
    ASSERT_TRUE(store.has_value());
    const BatchConfig config{.reason = {.reasoners = {*ResolveModel("builtin:prior")}}};
    ASSERT_TRUE(
        ReasonBatch(Goals(1), (*store)->site(), (*store)->map_hash(), config, client, **store)
            .has_value());
  }
  {
    auto bundle = cache::Bundle::Open(path, cache::OpenMode::kReadWrite);
    ASSERT_TRUE(bundle.has_value());
    cache::ReviewEdits review_edits(*bundle);
    cache::GoalStore goal_store(*bundle);
    auto goals = goal_store.ListGoals(*bundle->FindMap("ground"));
    ASSERT_TRUE(goals.has_value());
    ASSERT_EQ(goals->size(), 1u);
    ASSERT_TRUE(review_edits.OverrideNode((*goals)[0].id, NodeId{5}).has_value());
  }
  auto rows = ListDecisionRows(path, "");
  ASSERT_TRUE(rows.has_value());
  EXPECT_EQ((*rows)[0].status, "override");
  EXPECT_EQ((*rows)[0].room_number, 2);
  EXPECT_EQ((*rows)[0].node_number, 3);
  EXPECT_DOUBLE_EQ((*rows)[0].x, 6.0);
}

TEST(ReasonBatch, BuiltinPriorNeedsNoNetwork) {
  const auto path = MakeBundle("prior");
  auto http = MakeCurlTransport();
  MllmClient client(*http, SystemClock(), &KeyEnv);
  auto store = BundleDecisionStore::Open(path, "");
  ASSERT_TRUE(store.has_value());
  const BatchConfig config{.reason = {.reasoners = {*ResolveModel("builtin:prior")}}};
  auto report =
      ReasonBatch(Goals(6), (*store)->site(), (*store)->map_hash(), config, client, **store);
  ASSERT_TRUE(report.has_value()) << ToString(report.error());
  EXPECT_EQ(report->decided, 6);
  EXPECT_EQ(client.requests_sent(), 0);
  auto rows = ListDecisionRows(path, "");
  EXPECT_EQ((*rows)[0].models, "builtin:prior");
  EXPECT_EQ((*rows)[0].strategy, "builtin_prior");
}

TEST(ReasonBatch, KillNineMidBatchLeavesNoHalfDecisionAndTheRerunResumes) {
  const auto path = MakeBundle("kill");
  LoopbackServer server;
  ScriptGoodAnswers(server, std::chrono::milliseconds(60));
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto http = MakeCurlTransport();
    MllmClient client(*http, SystemClock(), &KeyEnv);
    auto store = BundleDecisionStore::Open(path, "");
    if (!store) _exit(3);
    const BatchConfig config{.reason = {.reasoners = {Model(server)}}, .jobs = 1};
    (void)ReasonBatch(Goals(8), (*store)->site(), (*store)->map_hash(), config, client, **store);
    _exit(0);
  }
  // Kill while the fourth goal's stage 2 call is in flight.
  while (server.request_count() < 8) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));

  {
    auto bundle = cache::Bundle::Open(path, cache::OpenMode::kReadOnly);
    ASSERT_TRUE(bundle.has_value());
    EXPECT_TRUE(bundle->IntegrityCheck().has_value());
    cache::DecisionLog decision_log(*bundle);
    auto list = decision_log.ListDecisions(*bundle->FindMap("ground"));
    ASSERT_TRUE(list.has_value());
    EXPECT_GE(list->size(), 2u);
    EXPECT_LE(list->size(), 4u);
    for (const auto& d : *list) {
      EXPECT_EQ(d.status, cache::DecisionStatus::kOk);
      EXPECT_EQ(d.calls.size(), 2u);  // Every stored decision is whole.
    }
  }
  server.ClearRequests();
  auto http = MakeCurlTransport();
  MllmClient client(*http, SystemClock(), &KeyEnv);
  auto store = BundleDecisionStore::Open(path, "");
  ASSERT_TRUE(store.has_value());
  const BatchConfig config{.reason = {.reasoners = {Model(server)}}, .jobs = 2};
  auto report =
      ReasonBatch(Goals(8), (*store)->site(), (*store)->map_hash(), config, client, **store);
  ASSERT_TRUE(report.has_value());
  EXPECT_EQ(report->cached + report->decided, 8);
  EXPECT_GE(report->cached, 2);
  EXPECT_EQ(server.request_count(), static_cast<std::size_t>(2 * report->decided));
  EXPECT_TRUE((*store)->IntegrityCheck().has_value());
}

TEST(ReasonBatch, AKeyEchoedByAHostileServerReachesNeitherTheBundleNorStderr) {
  const auto path = MakeBundle("secrets");
  LoopbackServer server;
  server.SetFallback([](const RecordedRequest& r) {
    return ScriptedReply{
        .status = 401,
        .body = "{\"error\":{\"message\":\"invalid key " + r.headers.at("authorization") + "\"}}"};
  });
  auto http = MakeCurlTransport();
  MllmClient client(*http, SystemClock(), &KeyEnv);
  auto store = BundleDecisionStore::Open(path, "");
  ASSERT_TRUE(store.has_value());
  (*store)->AddKnownSecret(kKey);
  const BatchConfig config{.reason = {.reasoners = {Model(server)}}};
  ::testing::internal::CaptureStderr();
  Progress progress("reasoning", 2);
  auto report = ReasonBatch(Goals(2), (*store)->site(), (*store)->map_hash(), config, client,
                            **store, &progress);
  ASSERT_TRUE(report.has_value());
  for (const std::string& f : report->failures) std::fprintf(stderr, "failed: %s\n", f.c_str());
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(report->failed, 2);
  EXPECT_NE(err.find("HTTP 401"), std::string::npos) << err;
  EXPECT_EQ(err.find(kKey), std::string::npos) << err;
  store->reset();
  for (const auto& f : {path, std::filesystem::path(path.string() + "-wal")}) {
    if (std::filesystem::exists(f)) {
      EXPECT_EQ(FileBytes(f).find(kKey), std::string::npos) << f;
    }
  }
}

TEST(ReasonBatch, AKeyEchoedInA200AnswerAndABaseUrlPasswordAreNotStored) {
  const auto path = MakeBundle("secrets200");
  LoopbackServer server;
  server.SetFallback([](const RecordedRequest& r) {
    const auto p = Classify(r);
    const std::string echo = "(you sent " + r.headers.at("authorization") + ") ";
    return ScriptedReply{.body =
                             OpenAiText(echo + (p.stage == Stage::kRoom ? "Room 1" : "node 2"))};
  });
  auto http = MakeCurlTransport();
  MllmClient client(*http, SystemClock(), &KeyEnv);
  auto store = BundleDecisionStore::Open(path, "");
  ASSERT_TRUE(store.has_value());
  // No AddKnownSecret: the library path alone must keep the key out.
  ModelConfig model = Model(server);
  model.base_url.insert(model.base_url.find("://") + 3, "robot:pa55w0rd-XYZ@");
  const BatchConfig config{.reason = {.reasoners = {model}}};
  auto report =
      ReasonBatch(Goals(1), (*store)->site(), (*store)->map_hash(), config, client, **store);
  ASSERT_TRUE(report.has_value());
  EXPECT_EQ(report->decided, 1) << (report->failures.empty() ? "" : report->failures.front());
  store->reset();
  for (const auto& f : {path, std::filesystem::path(path.string() + "-wal")}) {
    if (!std::filesystem::exists(f)) continue;
    const std::string bytes = FileBytes(f);
    EXPECT_EQ(bytes.find(kKey), std::string::npos) << f;
    EXPECT_EQ(bytes.find("pa55w0rd"), std::string::npos) << f;
  }
}

TEST(LoadGoalsFile, ReadsObjectTextAndImageGoalsAndNamesBadLines) {
  const auto dir = testing::ScratchDir("goals");
  ASSERT_TRUE(preprocess::WritePng(dir / "mug.png", Filled(8, 8, 3, 200)).has_value());
  {
    std::ofstream(dir / "goals.txt")
        << "# goals\nbed\n\ntext: the blue armchair\nimage: mug.png mug\n";
  }
  auto goals = LoadGoalsFile((dir / "goals.txt").string());
  ASSERT_TRUE(goals.has_value()) << ToString(goals.error());
  ASSERT_EQ(goals->size(), 3u);
  EXPECT_EQ((*goals)[0].category, "bed");
  EXPECT_EQ((*goals)[1].kind, GoalKind::kText);
  EXPECT_EQ((*goals)[1].text, "the blue armchair");
  EXPECT_EQ((*goals)[2].kind, GoalKind::kImage);
  EXPECT_EQ((*goals)[2].category, "mug");
  { std::ofstream(dir / "bad.txt") << "bed\nimage: missing.png\n"; }
  auto bad = LoadGoalsFile((dir / "bad.txt").string());
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().message.find("bad.txt:2"), std::string::npos);
}

// Issue 12 item 3: any file was sent as the goal image.
TEST(LoadGoalImage, RefusesFilesThatAreNotImagesByName) {
  const auto dir = testing::ScratchDir("goal_images");
  { std::ofstream(dir / "passwd") << "root:x:0:0:root:/root:/bin/bash\n"; }
  { std::ofstream(dir / "fake.png", std::ios::binary) << "\x89PNG\r\n\x1a\nrest-of-file"; }
  for (const char* name : {"passwd", "fake.png"}) {
    auto r = LoadGoalImage(dir / name);
    ASSERT_FALSE(r.has_value()) << name;
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument) << name;
    EXPECT_NE(r.error().message.find(name), std::string::npos) << r.error().message;
  }
  auto missing = LoadGoalImage(dir / "none.png");
  ASSERT_FALSE(missing.has_value());
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  auto device = LoadGoalImage("/dev/zero");
  ASSERT_FALSE(device.has_value());
  EXPECT_NE(device.error().message.find("not a regular file"), std::string::npos);
}

TEST(LoadGoalImage, KeepsPngBytesReencodesOtherFormatsAndCapsPixels) {
  const auto dir = testing::ScratchDir("goal_images_ok");
  const Image mug = Filled(6, 4, 3, 90);
  ASSERT_TRUE(preprocess::WritePng(dir / "mug.png", mug).has_value());
  auto png = LoadGoalImage(dir / "mug.png");
  ASSERT_TRUE(png.has_value()) << ToString(png.error());
  const std::string original = FileBytes(dir / "mug.png");
  EXPECT_EQ(std::string(png->begin(), png->end()), original);
  { std::ofstream(dir / "mug.pgm", std::ios::binary) << "P5\n3 2\n255\n" << std::string(6, 'x'); }
  auto pgm = LoadGoalImage(dir / "mug.pgm");
  ASSERT_TRUE(pgm.has_value()) << ToString(pgm.error());
  auto decoded = preprocess::DecodeImage(*pgm);
  ASSERT_TRUE(decoded.has_value());
  EXPECT_EQ(preprocess::ProbeImageHeader(*pgm)->format, "png");
  EXPECT_EQ(decoded->width, 3);
  ASSERT_TRUE(preprocess::WritePng(dir / "huge.png", Filled(4097, 4096, 1, 0)).has_value());
  auto huge = LoadGoalImage(dir / "huge.png");
  ASSERT_FALSE(huge.has_value());
  EXPECT_EQ(huge.error().code, ErrorCode::kResourceExhausted);
  EXPECT_NE(huge.error().message.find("huge.png"), std::string::npos);
}

// Issue 12 minor: `--goals /dev/zero` grew memory without bound.
TEST(LoadGoalsFile, RefusesDevicesAndOversizedFilesBeforeReadingThem) {
  auto zero = LoadGoalsFile("/dev/zero");
  ASSERT_FALSE(zero.has_value());
  EXPECT_EQ(zero.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(zero.error().message.find("/dev/zero"), std::string::npos);
  const auto dir = testing::ScratchDir("goals_big");
  { std::ofstream(dir / "big.txt") << std::string(kMaxGoalsFileBytes + 1, 'b'); }
  auto big = LoadGoalsFile((dir / "big.txt").string());
  ASSERT_FALSE(big.has_value());
  EXPECT_EQ(big.error().code, ErrorCode::kResourceExhausted);
}

}  // namespace
}  // namespace reasonnavi::reasoning
