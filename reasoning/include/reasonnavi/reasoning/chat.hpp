// reasonnavi/reasoning/chat.hpp
//
// One MLLM conversation turn over any provider: a provider-neutral Conversation (system text,
// user/assistant turns with PNG images before the text), the dialect adapters that build each
// API's JSON (OpenAI Chat Completions, Gemini generateContent, Anthropic Messages, Ollama
// /api/chat), and the normaliser that keeps only the final text (reasoning fields, thought
// parts, thinking blocks and <think> blocks dropped) with finish reason, usage, reported model,
// request id and latency. The cache key is SHA-256 over canonical JSON of the outgoing body
// (images replaced by their sha256), endpoint, exact model and the caller's extra key fields.
//
// Example:
//   Conversation c{.system = "...", .turns = {{.role = Role::kUser, .text = "...",
//                                               .images = {png}}}};
//   MllmClient client(transport, SystemClock());
//   Result<CallRecord> call = client.Complete(model, c, {{"template", "stage1@3"}});
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "reasonnavi/core/image.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/reasoning/http.hpp"
#include "reasonnavi/reasoning/model.hpp"
#include "reasonnavi/reasoning/retry.hpp"

namespace reasonnavi::reasoning {

enum class Role { kUser, kAssistant };

struct ChatTurn {
  Role role = Role::kUser;
  std::string text;
  std::vector<EncodedImage> images;  // PNG bytes, sent before the text.
};

struct Conversation {
  std::string system;
  std::vector<ChatTurn> turns;
};

enum class FinishReason {
  kStop,
  kLength,         // Token budget hit.
  kContentFilter,  // Safety/blocked.
  kRefusal,        // The model refused.
  kOther,
};
std::string_view FinishReasonName(FinishReason finish);  // "stop", "length", ...

// How a call ended, beyond HTTP success.
enum class CallOutcome {
  kAnswered,         // Non-empty final text.
  kBudgetExhausted,  // finish=length with empty text: reasoning ate the budget.
  kRefused,          // Refusal or content filter.
  kEmpty,            // Empty text for another reason.
  kError,            // Transport or HTTP error; `error` says which.
};
std::string_view CallOutcomeName(CallOutcome outcome);

// Everything recorded about one call (stored in the bundle, secrets removed).
struct CallRecord {
  std::string cache_key;  // SHA-256 hex of the canonical key JSON.
  std::string provider;   // "openai", ...
  std::string api;        // ApiKindName.
  std::string endpoint;   // URL without query string.
  std::string model_requested;
  std::string model_reported;
  std::string request_json;   // The body sent, images replaced by {"sha256": ...}; no secrets.
  std::string response_body;  // Raw body (or "" on transport error).
  int http_status = 0;        // 0: no HTTP response.
  std::int64_t latency_ms = 0;
  int attempts = 0;
  std::int64_t tokens_in = 0;
  std::int64_t tokens_out = 0;
  std::int64_t tokens_reasoning = 0;
  FinishReason finish = FinishReason::kOther;
  std::string finish_raw;  // The provider's own finish string, e.g. "MAX_TOKENS".
  std::string request_id;
  std::string text;            // Final text only.
  std::string reasoning_text;  // Dropped reasoning (kept for diagnosis, never parsed).
  CallOutcome outcome = CallOutcome::kError;
  std::string error;        // Message when outcome == kError (never holds a key).
  bool from_cache = false;  // Served from the bundle, no HTTP request made.
};

struct BuiltRequest {
  HttpRequest http;           // Headers hold the key: never store or print.
  std::string redacted_json;  // Body with base64 images replaced by their sha256.
  std::string cache_key;
};

// Builds the HTTP request for `model`. `key_fields` (template version, map hash, sample index,
// ...) join the cache key. Errors: kInvalidArgument (bad model config).
Result<BuiltRequest> BuildRequest(const ModelConfig& model, const Conversation& conversation,
                                  std::string_view api_key,
                                  const std::map<std::string, std::string>& key_fields = {});

// What a 2xx body says, normalised over the providers.
struct Reply {
  std::string text;            // Final text only: trimmed, <think> blocks moved to reasoning_text.
  std::string reasoning_text;  // Dropped reasoning (kept for diagnosis, never parsed).
  FinishReason finish = FinishReason::kOther;
  std::string finish_raw;  // The provider's own finish string, e.g. "MAX_TOKENS".
  std::int64_t tokens_in = 0;
  std::int64_t tokens_out = 0;
  std::int64_t tokens_reasoning = 0;
  std::string model_reported;
  std::string request_id;
  CallOutcome outcome = CallOutcome::kEmpty;  // kAnswered, kBudgetExhausted, kRefused or kEmpty.
};

// Normalises a 2xx body of `model`'s API.
// Errors: kDataLoss (malformed JSON or missing fields), naming the model and provider;
//         kInvalidArgument (builtin:prior has no replies).
Result<Reply> ParseReply(const ModelConfig& model, const HttpResponse& response);

// Strips <think>...</think> (and an unterminated leading <think>) from text.
std::string StripThinkBlocks(std::string_view text);

// A lookup of earlier successful calls by cache key (the bundle). Optional.
class CallCache {
 public:
  virtual ~CallCache() = default;
  // An earlier call with this key whose outcome was kAnswered, if any.
  virtual Result<std::optional<CallRecord>> FindCall(const std::string& cache_key) = 0;
};

// Sends conversations with retries and per-model rate limits. Thread-safe.
class MllmClient {
 public:
  MllmClient(HttpTransport& transport, Clock& clock, EnvLookup env = &ProcessEnv);

  // One call. HTTP/transport failures are returned as a record with outcome kError (so that
  // they can be logged), not as an Error; Error is only for a bad configuration or key
  // (kInvalidArgument, kNotFound, kPermissionDenied). When `cache` holds an answered call with
  // the same key and `refresh` is false, no request is sent.
  Result<CallRecord> Complete(const ModelConfig& model, const Conversation& conversation,
                              const std::map<std::string, std::string>& key_fields = {},
                              CallCache* cache = nullptr, bool refresh = false);

  std::int64_t requests_sent() const;  // HTTP attempts made by this client.

 private:
  RateLimiter& LimiterFor(const ModelConfig& model);

  HttpTransport& transport_;
  Clock& clock_;
  EnvLookup env_;
  mutable std::mutex mutex_;
  std::map<std::string, std::unique_ptr<RateLimiter>> limiters_;
  std::int64_t requests_sent_ = 0;
};

}  // namespace reasonnavi::reasoning
