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

#include "reasonnavi/cache/call_record.hpp"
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

// One call as recorded and stored: the bundle's record type (secrets removed), so what the
// reasoning module records is what the bundle keeps (cache/call_record.hpp).
using cache::CallOutcome;
using cache::CallOutcomeName;
using cache::CallRecord;
using cache::FinishReason;
using cache::FinishReasonName;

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
