// The MLLM client against a real HTTP server on 127.0.0.1: request shape per provider, reply
// normalisation, retries, timeouts, quota errors, parameter repair and secrecy of the key.
#include "reasonnavi/reasoning/chat.hpp"

#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "loopback_server.hpp"
#include "reasonnavi/core/hash.hpp"
#include "test_clock.hpp"

namespace reasonnavi::reasoning {
namespace {

using nlohmann::json;
using testing::LoopbackServer;
using testing::ManualClock;
using testing::ScriptedReply;

constexpr const char* kSecret = "sk-test-SECRET-0123456789abcdef";

std::optional<std::string> TestEnv(const char* name) {
  if (std::string(name).find("API_KEY") != std::string::npos) return std::string(kSecret);
  return std::nullopt;
}

EncodedImage FakePng(std::size_t size, std::uint8_t seed = 7) {
  EncodedImage png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  for (std::size_t i = png.size(); i < size; ++i) {
    png.push_back(static_cast<std::uint8_t>((i * 31 + seed) & 0xFF));
  }
  return png;
}

Conversation OneImageConversation(std::size_t png_size = 100) {
  return Conversation{.system = "You are a planner.",
                      .turns = {ChatTurn{.role = Role::kUser,
                                         .text = "Which room? Answer Room N.",
                                         .images = {FakePng(png_size)}}}};
}

ModelConfig Model(ApiKind api, const std::string& base) {
  ModelConfig m;
  m.name = "test-model";
  m.api = api;
  m.model = api == ApiKind::kGemini ? "gemini-test" : "test-model-1";
  m.provider = std::string(ApiKindName(api));
  m.base_url = base;
  m.api_key_env = api == ApiKind::kOllama ? "" : "TEST_API_KEY";
  m.seed = 1234;
  m.timeout = std::chrono::milliseconds(5000);
  m.retry.max_retries = 2;
  return m;
}

std::string OpenAiReply(const std::string& content, const std::string& finish = "stop") {
  return json{
      {"id", "chatcmpl-1"},
      {"model", "test-model-1-2026"},
      {"choices",
       {{{"index", 0},
         {"message", {{"role", "assistant"}, {"content", content}, {"reasoning", "hidden chain"}}},
         {"finish_reason", finish}}}},
      {"usage",
       {{"prompt_tokens", 900},
        {"completion_tokens", 40},
        {"completion_tokens_details", {{"reasoning_tokens", 12}}}}}}
      .dump();
}

struct Fixture {
  LoopbackServer server;
  ManualClock clock;
  std::unique_ptr<HttpTransport> http = MakeCurlTransport();
  MllmClient client{*http, clock, &TestEnv};
};

TEST(MllmClient, OpenAiChatRequestHasTheDocumentedShape) {
  Fixture f;
  f.server.Enqueue({.body = OpenAiReply("The bed is in room 2.\nRoom 2"),
                    .headers = {{"x-request-id", "req-42"}}});
  ModelConfig m = Model(ApiKind::kOpenAiChat, f.server.url() + "/v1");
  m.token_limit_field = "max_completion_tokens";
  m.reasoning_effort = "low";
  auto r = f.client.Complete(m, OneImageConversation());
  ASSERT_TRUE(r.has_value()) << ToString(r.error());
  ASSERT_EQ(f.server.request_count(), 1u);
  const auto req = f.server.requests()[0];
  EXPECT_EQ(req.path, "/v1/chat/completions");
  EXPECT_EQ(req.headers.at("authorization"), std::string("Bearer ") + kSecret);
  EXPECT_EQ(req.headers.count("expect"), 0u);
  const json body = json::parse(req.body);
  EXPECT_EQ(body["model"], "test-model-1");
  EXPECT_EQ(body["messages"][0]["role"], "system");
  const json& content = body["messages"][1]["content"];
  ASSERT_EQ(content.size(), 2u);
  EXPECT_EQ(content[0]["type"], "image_url");
  EXPECT_EQ(content[0]["image_url"]["detail"], "high");
  EXPECT_EQ(content[0]["image_url"]["url"].get<std::string>().rfind(
                "data:image/png;base64,iVBORw0KGg", 0),
            0u);
  EXPECT_EQ(content[1]["type"], "text");
  EXPECT_EQ(body["max_completion_tokens"], 4096);
  EXPECT_FALSE(body.contains("max_tokens"));
  EXPECT_EQ(body["reasoning_effort"], "low");
  EXPECT_EQ(body["temperature"], 0.0);
  EXPECT_EQ(body["seed"], 1234);

  EXPECT_EQ(r->outcome, CallOutcome::kAnswered);
  EXPECT_EQ(r->text, "The bed is in room 2.\nRoom 2");
  EXPECT_EQ(r->reasoning_text, "hidden chain");
  EXPECT_EQ(r->finish, FinishReason::kStop);
  EXPECT_EQ(r->tokens_in, 900);
  EXPECT_EQ(r->tokens_out, 40);
  EXPECT_EQ(r->tokens_reasoning, 12);
  EXPECT_EQ(r->model_reported, "test-model-1-2026");
  EXPECT_EQ(r->request_id, "req-42");
  EXPECT_EQ(r->http_status, 200);
  EXPECT_EQ(r->attempts, 1);
  EXPECT_EQ(r->cache_key.size(), 64u);
  // The stored request names the image by hash, never carries its base64 or the key.
  EXPECT_NE(r->request_json.find("sha256:" + Sha256Hex(FakePng(100))), std::string::npos);
  EXPECT_EQ(r->request_json.find("iVBORw0KGg"), std::string::npos);
}

TEST(MllmClient, GeminiRequestUsesInlineDataAndDropsThoughtParts) {
  Fixture f;
  json reply = {
      {"candidates",
       {{{"content",
          {{"role", "model"},
           {"parts",
            {{{"text", "thinking about beds"}, {"thought", true}},
             {{"text", "It is a bedroom.\nRoom 3"}}}}}},
         {"finishReason", "STOP"}}}},
      {"usageMetadata",
       {{"promptTokenCount", 1100}, {"candidatesTokenCount", 9}, {"thoughtsTokenCount", 300}}},
      {"modelVersion", "gemini-test-001"},
      {"responseId", "resp-9"}};
  f.server.Enqueue({.body = reply.dump()});
  ModelConfig m = Model(ApiKind::kGemini, f.server.url() + "/v1beta");
  m.thinking_budget = 1024;
  auto r = f.client.Complete(m, OneImageConversation());
  ASSERT_TRUE(r.has_value());
  const auto req = f.server.requests().at(0);
  EXPECT_EQ(req.path, "/v1beta/models/gemini-test:generateContent");
  EXPECT_EQ(req.headers.at("x-goog-api-key"), kSecret);
  EXPECT_EQ(req.headers.count("authorization"), 0u);
  const json body = json::parse(req.body);
  EXPECT_EQ(body["systemInstruction"]["parts"][0]["text"], "You are a planner.");
  const json& parts = body["contents"][0]["parts"];
  EXPECT_EQ(parts[0]["inlineData"]["mimeType"], "image/png");
  EXPECT_EQ(parts[0]["inlineData"]["data"].get<std::string>().rfind("iVBORw0KGg", 0), 0u);
  EXPECT_EQ(parts[1]["text"], "Which room? Answer Room N.");
  EXPECT_EQ(body["generationConfig"]["maxOutputTokens"], 4096);
  EXPECT_EQ(body["generationConfig"]["thinkingConfig"]["thinkingBudget"], 1024);
  EXPECT_EQ(r->text, "It is a bedroom.\nRoom 3");
  EXPECT_EQ(r->reasoning_text, "thinking about beds");
  EXPECT_EQ(r->tokens_reasoning, 300);
  EXPECT_EQ(r->model_reported, "gemini-test-001");
  EXPECT_EQ(r->request_id, "resp-9");
}

TEST(MllmClient, AnthropicRequestPutsImageFirstAndDropsThinking) {
  Fixture f;
  json reply = {
      {"id", "msg_1"},
      {"type", "message"},
      {"model", "claude-test-2026"},
      {"content",
       {{{"type", "thinking"}, {"thinking", "hmm"}}, {{"type", "text"}, {"text", "node 4"}}}},
      {"stop_reason", "end_turn"},
      {"usage", {{"input_tokens", 1400}, {"output_tokens", 5}}}};
  f.server.Enqueue({.body = reply.dump(), .headers = {{"request-id", "req_abc"}}});
  auto r = f.client.Complete(Model(ApiKind::kAnthropic, f.server.url()), OneImageConversation());
  ASSERT_TRUE(r.has_value());
  const auto req = f.server.requests().at(0);
  EXPECT_EQ(req.path, "/v1/messages");
  EXPECT_EQ(req.headers.at("x-api-key"), kSecret);
  EXPECT_EQ(req.headers.at("anthropic-version"), "2023-06-01");
  const json body = json::parse(req.body);
  EXPECT_EQ(body["system"], "You are a planner.");
  EXPECT_EQ(body["max_tokens"], 4096);
  const json& content = body["messages"][0]["content"];
  EXPECT_EQ(content[0]["type"], "image");
  EXPECT_EQ(content[0]["source"]["type"], "base64");
  EXPECT_EQ(content[0]["source"]["media_type"], "image/png");
  EXPECT_EQ(content[1]["type"], "text");
  EXPECT_EQ(r->text, "node 4");
  EXPECT_EQ(r->reasoning_text, "hmm");
  EXPECT_EQ(r->request_id, "req_abc");
  EXPECT_EQ(r->model_reported, "claude-test-2026");
}

TEST(MllmClient, OllamaNativeRequestSendsRawBase64AndNumCtx) {
  Fixture f;
  json reply = {{"model", "qwen2.5vl"},
                {"done", true},
                {"done_reason", "stop"},
                {"message", {{"role", "assistant"}, {"content", "Room 1"}, {"thinking", "t"}}},
                {"prompt_eval_count", 700},
                {"eval_count", 3}};
  f.server.Enqueue({.body = reply.dump()});
  auto r = f.client.Complete(Model(ApiKind::kOllama, f.server.url()), OneImageConversation());
  ASSERT_TRUE(r.has_value());
  const auto req = f.server.requests().at(0);
  EXPECT_EQ(req.path, "/api/chat");
  EXPECT_EQ(req.headers.count("authorization"), 0u);
  const json body = json::parse(req.body);
  EXPECT_EQ(body["stream"], false);
  EXPECT_EQ(body["think"], false);
  EXPECT_EQ(body["messages"][1]["images"][0].get<std::string>().rfind("iVBORw0KGg", 0), 0u);
  EXPECT_EQ(body["options"]["num_ctx"], 8192);
  EXPECT_EQ(body["options"]["num_predict"], 4096);
  EXPECT_EQ(r->text, "Room 1");
  EXPECT_EQ(r->tokens_in, 700);
}

TEST(MllmClient, ThinkBlocksInsideContentAreDropped) {
  Fixture f;
  f.server.Enqueue({.body = OpenAiReply("<think>room 5 maybe</think>\nRoom 2")});
  auto r = f.client.Complete(Model(ApiKind::kOpenAiChat, f.server.url() + "/v1"),
                             OneImageConversation());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->text, "Room 2");
}

TEST(MllmClient, RetriesA429HonouringRetryAfterThenSucceeds) {
  Fixture f;
  f.server.Enqueue(
      {.status = 429,
       .body =
           R"({"error":{"message":"Rate limit reached","type":"requests","code":"rate_limit_exceeded"}})",
       .headers = {{"Retry-After", "3"}}});
  f.server.Enqueue({.body = OpenAiReply("Room 1")});
  auto r = f.client.Complete(Model(ApiKind::kOpenAiChat, f.server.url() + "/v1"),
                             OneImageConversation());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->outcome, CallOutcome::kAnswered);
  EXPECT_EQ(r->attempts, 2);
  ASSERT_EQ(f.clock.sleeps().size(), 1u);
  EXPECT_EQ(f.clock.sleeps()[0], std::chrono::milliseconds(3000));
  EXPECT_EQ(f.server.request_count(), 2u);
}

TEST(MllmClient, RetryAfterMsTakesPrecedence) {
  Fixture f;
  f.server.Enqueue(
      {.status = 429, .body = "{}", .headers = {{"retry-after-ms", "250"}, {"retry-after", "9"}}});
  f.server.Enqueue({.body = OpenAiReply("Room 1")});
  auto r = f.client.Complete(Model(ApiKind::kOpenAiChat, f.server.url() + "/v1"),
                             OneImageConversation());
  ASSERT_TRUE(r.has_value());
  ASSERT_EQ(f.clock.sleeps().size(), 1u);
  EXPECT_EQ(f.clock.sleeps()[0], std::chrono::milliseconds(250));
}

TEST(MllmClient, Retries500And529WithJitteredBackoff) {
  Fixture f;
  f.server.Enqueue(
      {.status = 500, .body = R"({"type":"error","error":{"type":"api_error","message":"boom"}})"});
  f.server.Enqueue(
      {.status = 529,
       .body = R"({"type":"error","error":{"type":"overloaded_error","message":"Overloaded"}})"});
  json reply = {{"content", {{{"type", "text"}, {"text", "Room 2"}}}}, {"stop_reason", "end_turn"}};
  f.server.Enqueue({.body = reply.dump()});
  auto r = f.client.Complete(Model(ApiKind::kAnthropic, f.server.url()), OneImageConversation());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->outcome, CallOutcome::kAnswered);
  EXPECT_EQ(r->attempts, 3);
  const auto sleeps = f.clock.sleeps();
  ASSERT_EQ(sleeps.size(), 2u);
  EXPECT_GE(sleeps[0].count(), 375);  // 500 ms x [0.75, 1]
  EXPECT_LE(sleeps[0].count(), 500);
  EXPECT_GE(sleeps[1].count(), 750);  // 1000 ms x [0.75, 1]
  EXPECT_LE(sleeps[1].count(), 1000);
}

TEST(MllmClient, GivesUpAfterTheRetryBudgetWithAnErrorRecord) {
  Fixture f;
  for (int i = 0; i < 3; ++i)
    f.server.Enqueue(
        {.status = 503, .body = "<html>bad gateway</html>", .content_type = "text/html"});
  auto r = f.client.Complete(Model(ApiKind::kOpenAiChat, f.server.url() + "/v1"),
                             OneImageConversation());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->outcome, CallOutcome::kError);
  EXPECT_EQ(r->attempts, 3);
  EXPECT_EQ(r->http_status, 503);
  EXPECT_NE(r->error.find("HTTP 503"), std::string::npos);
  EXPECT_NE(r->error.find("bad gateway"), std::string::npos);
}

TEST(MllmClient, QuotaErrorIsNeverRetried) {
  Fixture f;
  f.server.Enqueue(
      {.status = 429,
       .body =
           R"({"error":{"message":"You exceeded your current quota","type":"insufficient_quota","code":"insufficient_quota"}})",
       .headers = {{"retry-after", "1"}}});
  f.server.Enqueue({.body = OpenAiReply("Room 1")});
  auto r = f.client.Complete(Model(ApiKind::kOpenAiChat, f.server.url() + "/v1"),
                             OneImageConversation());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->outcome, CallOutcome::kError);
  EXPECT_EQ(r->attempts, 1);
  EXPECT_EQ(f.server.request_count(), 1u);
  EXPECT_TRUE(f.clock.sleeps().empty());
  EXPECT_NE(r->error.find("quota"), std::string::npos);
}

TEST(MllmClient, GeminiDailyQuotaFailureIsNotRetried) {
  Fixture f;
  f.server.Enqueue(
      {.status = 429,
       .body =
           R"([{"error":{"code":429,"message":"Quota exceeded","status":"RESOURCE_EXHAUSTED","details":[{"@type":"type.googleapis.com/google.rpc.QuotaFailure","violations":[{"quotaId":"GenerateRequestsPerDayPerProjectPerModel-FreeTier"}]},{"@type":"type.googleapis.com/google.rpc.RetryInfo","retryDelay":"30s"}]}}])"});
  auto r = f.client.Complete(Model(ApiKind::kGemini, f.server.url()), OneImageConversation());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->attempts, 1);
  EXPECT_NE(r->error.find("RESOURCE_EXHAUSTED"), std::string::npos);
}

TEST(MllmClient, GeminiRetryInfoDelayIsHonoured) {
  Fixture f;
  f.server.Enqueue(
      {.status = 429,
       .body =
           R"({"error":{"code":429,"status":"RESOURCE_EXHAUSTED","message":"slow down","details":[{"@type":"type.googleapis.com/google.rpc.RetryInfo","retryDelay":"2s"}]}})"});
  json reply = {{"candidates",
                 {{{"content", {{"parts", {{{"text", "Room 1"}}}}}}, {"finishReason", "STOP"}}}}};
  f.server.Enqueue({.body = reply.dump()});
  auto r = f.client.Complete(Model(ApiKind::kGemini, f.server.url()), OneImageConversation());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->outcome, CallOutcome::kAnswered);
  ASSERT_EQ(f.clock.sleeps().size(), 1u);
  EXPECT_EQ(f.clock.sleeps()[0], std::chrono::milliseconds(2000));
}

TEST(MllmClient, RetryAfterLongerThanTheCapStopsRetrying) {
  Fixture f;
  f.server.Enqueue({.status = 429, .body = "{}", .headers = {{"retry-after", "3600"}}});
  auto r = f.client.Complete(Model(ApiKind::kOpenAiChat, f.server.url() + "/v1"),
                             OneImageConversation());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->attempts, 1);
  EXPECT_EQ(r->outcome, CallOutcome::kError);
}

TEST(MllmClient, SlowReplyPastTheTimeoutIsADeadlineError) {
  Fixture f;
  f.server.SetFallback([](const testing::RecordedRequest&) {
    return ScriptedReply{.body = OpenAiReply("Room 1"), .delay = std::chrono::milliseconds(1500)};
  });
  ModelConfig m = Model(ApiKind::kOpenAiChat, f.server.url() + "/v1");
  m.timeout = std::chrono::milliseconds(200);
  m.retry.max_retries = 1;
  auto r = f.client.Complete(m, OneImageConversation());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->outcome, CallOutcome::kError);
  EXPECT_EQ(r->attempts, 2);  // Timeouts are retried within the same budget.
  EXPECT_NE(r->error.find("deadline_exceeded"), std::string::npos) << r->error;
}

TEST(MllmClient, MalformedJsonIsAnErrorNotAnAnswer) {
  Fixture f;
  f.server.Enqueue({.body = R"({"choices":[{"message":{"content":"Room 1")"});
  auto r = f.client.Complete(Model(ApiKind::kOpenAiChat, f.server.url() + "/v1"),
                             OneImageConversation());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->outcome, CallOutcome::kError);
  EXPECT_NE(r->error.find("not a JSON object"), std::string::npos);
  EXPECT_TRUE(r->text.empty());
}

TEST(MllmClient, EmptyTextWithFinishLengthIsBudgetExhausted) {
  Fixture f;
  f.server.Enqueue({.body = OpenAiReply("", "length")});
  auto r = f.client.Complete(Model(ApiKind::kOpenAiChat, f.server.url() + "/v1"),
                             OneImageConversation());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->outcome, CallOutcome::kBudgetExhausted);
  EXPECT_EQ(r->finish, FinishReason::kLength);
}

TEST(MllmClient, GeminiMaxTokensWithOnlyThoughtsIsBudgetExhausted) {
  Fixture f;
  json reply = {{"candidates",
                 {{{"content", {{"parts", {{{"text", "thinking..."}, {"thought", true}}}}}},
                   {"finishReason", "MAX_TOKENS"}}}}};
  f.server.Enqueue({.body = reply.dump()});
  auto r = f.client.Complete(Model(ApiKind::kGemini, f.server.url()), OneImageConversation());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->outcome, CallOutcome::kBudgetExhausted);
}

TEST(MllmClient, RefusalIsItsOwnOutcome) {
  Fixture f;
  json reply = {
      {"choices",
       {{{"message",
          {{"role", "assistant"}, {"content", nullptr}, {"refusal", "I can't help with that."}}},
         {"finish_reason", "stop"}}}}};
  f.server.Enqueue({.body = reply.dump()});
  auto r = f.client.Complete(Model(ApiKind::kOpenAiChat, f.server.url() + "/v1"),
                             OneImageConversation());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->outcome, CallOutcome::kRefused);
  EXPECT_EQ(r->finish, FinishReason::kRefusal);

  json anthropic = {{"content", json::array()}, {"stop_reason", "refusal"}};
  f.server.Enqueue({.body = anthropic.dump()});
  auto a = f.client.Complete(Model(ApiKind::kAnthropic, f.server.url()), OneImageConversation());
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->outcome, CallOutcome::kRefused);

  json blocked = {{"promptFeedback", {{"blockReason", "SAFETY"}}}};
  f.server.Enqueue({.body = blocked.dump()});
  auto g = f.client.Complete(Model(ApiKind::kGemini, f.server.url()), OneImageConversation());
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(g->outcome, CallOutcome::kRefused);
  EXPECT_EQ(g->finish, FinishReason::kContentFilter);
}

TEST(MllmClient, GeminiWithoutCandidatesIsAnErrorThatKeepsTheReportedUsage) {
  Fixture f;
  json reply = {{"modelVersion", "gemini-test-001"},
                {"responseId", "resp-7"},
                {"usageMetadata", {{"promptTokenCount", 1200}, {"candidatesTokenCount", 0}}}};
  f.server.Enqueue({.body = reply.dump()});
  auto r = f.client.Complete(Model(ApiKind::kGemini, f.server.url()), OneImageConversation());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->outcome, CallOutcome::kError);
  EXPECT_EQ(r->error, "reply from test-model: Gemini reply has no candidates and no blockReason");
  EXPECT_EQ(r->tokens_in, 1200);
  EXPECT_EQ(r->model_reported, "gemini-test-001");
  EXPECT_EQ(r->request_id, "resp-7");
  EXPECT_EQ(r->http_status, 200);
}

TEST(ParseReply, ReturnsTheNormalisedReply) {
  const ModelConfig m = Model(ApiKind::kOpenAiChat, "http://127.0.0.1:1/v1");
  auto r = ParseReply(m, HttpResponse{.status = 200,
                                      .headers = {{"x-request-id", "req-1"}},
                                      .body = OpenAiReply("<think>hmm</think>\n Room 2 \n")});
  ASSERT_TRUE(r.has_value()) << ToString(r.error());
  EXPECT_EQ(r->text, "Room 2");
  EXPECT_EQ(r->outcome, CallOutcome::kAnswered);
  EXPECT_EQ(r->finish, FinishReason::kStop);
  EXPECT_EQ(r->tokens_in, 900);
  EXPECT_EQ(r->tokens_reasoning, 12);
  EXPECT_EQ(r->request_id, "req-1");
  EXPECT_NE(r->reasoning_text.find("hmm"), std::string::npos);
}

TEST(ParseReply, MalformedOrMissingFieldsAreDataLossNamingTheModel) {
  const ModelConfig m = Model(ApiKind::kAnthropic, "http://127.0.0.1:1");
  auto bad = ParseReply(m, HttpResponse{.status = 200, .body = "not json"});
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error().code, ErrorCode::kDataLoss);
  EXPECT_NE(bad.error().message.find("reply from test-model (HTTP 200) is not a JSON object"),
            std::string::npos);
  auto missing = ParseReply(m, HttpResponse{.status = 200, .body = "{}"});
  ASSERT_FALSE(missing.has_value());
  EXPECT_EQ(missing.error().code, ErrorCode::kDataLoss);
  EXPECT_EQ(missing.error().message, "reply from test-model: Anthropic reply has no content array");
  ModelConfig prior = m;
  prior.api = ApiKind::kBuiltinPrior;
  EXPECT_EQ(ParseReply(prior, HttpResponse{.status = 200, .body = "{}"}).error().code,
            ErrorCode::kInvalidArgument);
}

TEST(MllmClient, A400NamingTemperatureIsRepairedOnce) {
  Fixture f;
  f.server.Enqueue(
      {.status = 400,
       .body =
           R"({"error":{"message":"Unsupported value: 'temperature' does not support 0 with this model. Only the default (1) value is supported.","type":"invalid_request_error","param":"temperature","code":"unsupported_value"}})"});
  f.server.Enqueue({.body = OpenAiReply("Room 1")});
  auto r = f.client.Complete(Model(ApiKind::kOpenAiChat, f.server.url() + "/v1"),
                             OneImageConversation());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->outcome, CallOutcome::kAnswered);
  const auto reqs = f.server.requests();
  ASSERT_EQ(reqs.size(), 2u);
  EXPECT_TRUE(json::parse(reqs[0].body).contains("temperature"));
  EXPECT_FALSE(json::parse(reqs[1].body).contains("temperature"));
}

TEST(MllmClient, LargeBodiesAreSentWithoutExpectContinue) {
  Fixture f;
  f.server.Enqueue({.body = OpenAiReply("Room 1")});
  auto r = f.client.Complete(Model(ApiKind::kOpenAiChat, f.server.url() + "/v1"),
                             OneImageConversation(1'500'000));
  ASSERT_TRUE(r.has_value());
  const auto req = f.server.requests().at(0);
  EXPECT_GT(req.body.size(), 2'000'000u);
  EXPECT_EQ(req.headers.count("expect"), 0u);
}

TEST(MllmClient, ConnectionRefusedIsATransportError) {
  ManualClock clock;
  auto http = MakeCurlTransport();
  MllmClient client(*http, clock, &TestEnv);
  int port = 0;
  {
    LoopbackServer closed;
    port = closed.port();
  }
  ModelConfig m = Model(ApiKind::kOpenAiChat, "http://127.0.0.1:" + std::to_string(port) + "/v1");
  m.retry.max_retries = 1;
  auto r = client.Complete(m, OneImageConversation());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->outcome, CallOutcome::kError);
  EXPECT_EQ(r->attempts, 2);
  EXPECT_EQ(r->http_status, 0);
}

TEST(MllmClient, TheKeyNeverAppearsInRecordsOrErrors) {
  Fixture f;
  // A hostile server echoing the Authorization header back in its error.
  f.server.SetFallback([](const testing::RecordedRequest& req) {
    return ScriptedReply{
        .status = 401,
        .body =
            json{{"error", {{"message", "bad key " + req.headers.at("authorization")}}}}.dump()};
  });
  auto r = f.client.Complete(Model(ApiKind::kOpenAiChat, f.server.url() + "/v1"),
                             OneImageConversation());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->outcome, CallOutcome::kError);
  for (const std::string* field : {&r->error, &r->response_body, &r->request_json, &r->text}) {
    EXPECT_EQ(field->find(kSecret), std::string::npos) << *field;
  }
  EXPECT_NE(r->error.find("[REDACTED]"), std::string::npos);
}

// Every text a record holds (issue 12 item 2: a 200 answer echoing the key kept it).
std::vector<const std::string*> TextFields(const CallRecord& r) {
  return {&r.endpoint,   &r.model_requested, &r.model_reported, &r.request_json,   &r.response_body,
          &r.finish_raw, &r.request_id,      &r.text,           &r.reasoning_text, &r.error};
}

TEST(MllmClient, AKeyOrBaseUrlPasswordEchoedInA200AnswerIsInNoField) {
  Fixture f;
  f.server.SetFallback([](const testing::RecordedRequest& req) {
    const std::string echo = "you sent " + req.headers.at("authorization") +
                             " to http://robot:pa55w0rd-XYZ@host/v1; key " + kSecret;
    return ScriptedReply{
        .body = json{{"id", std::string("id-") + kSecret},
                     {"model", echo},
                     {"choices",
                      {{{"message", {{"content", echo + "\nRoom 1"}, {"reasoning", echo}}},
                        {"finish_reason", echo}}}}}
                    .dump()};
  });
  std::string base = f.server.url();
  base.insert(base.find("://") + 3, "robot:pa55w0rd-XYZ@");
  auto r = f.client.Complete(Model(ApiKind::kOpenAiChat, base + "/v1"), OneImageConversation());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->outcome, CallOutcome::kAnswered);
  EXPECT_NE(r->text.find("Room 1"), std::string::npos);
  for (const std::string* field : TextFields(*r)) {
    EXPECT_EQ(field->find(kSecret), std::string::npos) << *field;
    EXPECT_EQ(field->find("pa55w0rd"), std::string::npos) << *field;
  }
  EXPECT_NE(r->endpoint.find("127.0.0.1"), std::string::npos) << r->endpoint;
}

TEST(MllmClient, AReplyLargerThanTheCapIsAnErrorThatIsNeitherKeptNorRetried) {
  Fixture f;
  const std::string huge = OpenAiReply(std::string(1 << 20, 'x') + "\nRoom 1");
  f.server.SetFallback(
      [&huge](const testing::RecordedRequest&) { return ScriptedReply{.body = huge}; });
  ModelConfig m = Model(ApiKind::kOpenAiChat, f.server.url() + "/v1");
  m.max_response_bytes = 64 << 10;
  auto r = f.client.Complete(m, OneImageConversation());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->outcome, CallOutcome::kError);
  EXPECT_NE(r->error.find("max_response_bytes"), std::string::npos) << r->error;
  EXPECT_TRUE(r->response_body.empty());
  EXPECT_TRUE(r->text.empty());
  EXPECT_EQ(f.server.request_count(), 1u);  // A size limit is not retried.
  m.max_response_bytes = 2 << 20;           // The same reply under a larger cap is an answer.
  auto ok = f.client.Complete(m, OneImageConversation());
  ASSERT_TRUE(ok.has_value());
  EXPECT_EQ(ok->outcome, CallOutcome::kAnswered) << ok->error;
}

TEST(MllmClient, TheDefaultCapRefusesAReplyPastEightMebibytes) {
  Fixture f;
  const std::string huge = OpenAiReply(std::string(9u << 20, 'y'));
  f.server.SetFallback(
      [&huge](const testing::RecordedRequest&) { return ScriptedReply{.body = huge}; });
  const ModelConfig m = Model(ApiKind::kOpenAiChat, f.server.url() + "/v1");
  EXPECT_EQ(m.max_response_bytes, kDefaultMaxResponseBytes);
  auto r = f.client.Complete(m, OneImageConversation());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->outcome, CallOutcome::kError);
  EXPECT_NE(r->error.find("larger than 8388608 bytes"), std::string::npos) << r->error;
  EXPECT_TRUE(r->response_body.empty());
}

TEST(ModelConfig, MaxResponseBytesHasARange) {
  ModelConfig m = Model(ApiKind::kOpenAiChat, "http://127.0.0.1:1/v1");
  EXPECT_TRUE(Validate(m).has_value());
  for (std::int64_t bad : {std::int64_t{0}, std::int64_t{-1}, kMaxResponseBytes + 1}) {
    m.max_response_bytes = bad;
    ASSERT_FALSE(Validate(m).has_value()) << bad;
    EXPECT_NE(Validate(m).error().message.find("max_response_bytes"), std::string::npos);
  }
}

class MapCache final : public CallCache {
 public:
  Result<std::optional<CallRecord>> FindCall(const std::string& key) override {
    auto it = calls.find(key);
    if (it == calls.end()) return std::optional<CallRecord>();
    return std::optional<CallRecord>(it->second);
  }
  std::map<std::string, CallRecord> calls;
};

TEST(MllmClient, ACachedCallMakesNoRequestUnlessRefreshed) {
  Fixture f;
  f.server.SetFallback(
      [](const testing::RecordedRequest&) { return ScriptedReply{.body = OpenAiReply("Room 1")}; });
  const ModelConfig m = Model(ApiKind::kOpenAiChat, f.server.url() + "/v1");
  MapCache cache;
  auto first = f.client.Complete(m, OneImageConversation(), {{"template", "x@1"}}, &cache);
  ASSERT_TRUE(first.has_value());
  cache.calls[first->cache_key] = *first;
  auto second = f.client.Complete(m, OneImageConversation(), {{"template", "x@1"}}, &cache);
  ASSERT_TRUE(second.has_value());
  EXPECT_TRUE(second->from_cache);
  EXPECT_EQ(f.server.request_count(), 1u);
  auto other = f.client.Complete(m, OneImageConversation(), {{"template", "x@2"}}, &cache);
  ASSERT_TRUE(other.has_value());
  EXPECT_FALSE(other->from_cache);
  auto refreshed =
      f.client.Complete(m, OneImageConversation(), {{"template", "x@1"}}, &cache, true);
  ASSERT_TRUE(refreshed.has_value());
  EXPECT_FALSE(refreshed->from_cache);
  EXPECT_EQ(f.server.request_count(), 3u);
}

TEST(BuildRequest, CacheKeyCoversImagesParametersAndFieldsButNotTheKey) {
  ModelConfig m = Model(ApiKind::kOpenAiChat, "http://127.0.0.1:1/v1");
  const Conversation c = OneImageConversation();
  const auto base = BuildRequest(m, c, "key-a", {{"map", "h1"}});
  ASSERT_TRUE(base.has_value());
  EXPECT_EQ(BuildRequest(m, c, "key-b", {{"map", "h1"}})->cache_key, base->cache_key);
  EXPECT_NE(BuildRequest(m, c, "key-a", {{"map", "h2"}})->cache_key, base->cache_key);
  Conversation other_image = c;
  other_image.turns[0].images[0] = FakePng(100, 9);
  EXPECT_NE(BuildRequest(m, other_image, "key-a", {{"map", "h1"}})->cache_key, base->cache_key);
  ModelConfig effort = m;
  effort.reasoning_effort = "high";
  EXPECT_NE(BuildRequest(effort, c, "key-a", {{"map", "h1"}})->cache_key, base->cache_key);
  ModelConfig tokens = m;
  tokens.max_output_tokens = 8000;
  EXPECT_NE(BuildRequest(tokens, c, "key-a", {{"map", "h1"}})->cache_key, base->cache_key);
  ModelConfig model = m;
  model.model = "test-model-2";
  EXPECT_NE(BuildRequest(model, c, "key-a", {{"map", "h1"}})->cache_key, base->cache_key);
}

}  // namespace
}  // namespace reasonnavi::reasoning
