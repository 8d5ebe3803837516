// reasonnavi/cache/call_record.hpp
//
// One MLLM call as the reasoning module records it and the bundle stores it: the request
// (secrets removed), the raw reply, what the reply was normalised into, and how the call
// ended. The one CallRecord type of the project: reasoning fills it, CallLog stores every
// field and loads it back unchanged (RedactSecrets is applied on the way in).
//
// Example:
//   CallRecord call{.cache_key = key, .provider = "openai", .outcome = CallOutcome::kAnswered};
//   RN_ASSIGN_OR_RETURN(CallId id, CallLog(bundle).RecordCall(call));
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "reasonnavi/core/ids.hpp"

namespace reasonnavi::cache {

struct CallTag {};
using CallId = TypedId<CallTag>;  // Row id of a call in a bundle.

enum class FinishReason {
  kStop,
  kLength,         // Token budget hit.
  kContentFilter,  // Safety/blocked.
  kRefusal,        // The model refused.
  kOther,
};
// "stop", "length", "content_filter", "refusal", "other" (the stored names).
std::string_view FinishReasonName(FinishReason finish);
// The inverse of FinishReasonName; nullopt for any other text.
std::optional<FinishReason> ParseFinishReason(std::string_view name);

// How a call ended, beyond HTTP success.
enum class CallOutcome {
  kAnswered,         // Non-empty final text.
  kBudgetExhausted,  // finish=length with empty text: reasoning ate the budget.
  kRefused,          // Refusal or content filter.
  kEmpty,            // Empty text for another reason.
  kError,            // Transport or HTTP error; `error` says which.
};
// "answered", "budget_exhausted", "refused", "empty", "error" (the stored names).
std::string_view CallOutcomeName(CallOutcome outcome);
// The inverse of CallOutcomeName; nullopt for any other text.
std::optional<CallOutcome> ParseCallOutcome(std::string_view name);

// Everything recorded about one call (stored in the bundle, secrets removed).
struct CallRecord {
  CallId id;              // Set by the store; unset for a call not stored yet.
  std::string cache_key;  // Lower-case hex SHA-256 of the canonical key JSON (reasoning's).
  std::string provider;   // e.g. "openai", "gemini", "anthropic", "ollama", "builtin".
  std::string api;        // reasoning's ApiKindName.
  std::string endpoint;   // URL (query secrets are removed).
  std::string model_requested;
  std::string model_reported;  // What the server said it ran.
  std::string request_json;    // The body sent, images replaced by {"sha256": ...}; no secrets.
  std::string response_body;   // Raw body ("" on transport error).
  int http_status = 0;         // 0: no HTTP response arrived.
  std::int64_t latency_ms = 0;
  int attempts = 0;  // HTTP attempts made (retries included).
  std::int64_t tokens_in = 0;
  std::int64_t tokens_out = 0;
  std::int64_t tokens_reasoning = 0;
  FinishReason finish = FinishReason::kOther;
  std::string finish_raw;  // The provider's own finish string, e.g. "MAX_TOKENS".
  std::string request_id;
  std::string text;            // The final answer text (reasoning/thought parts dropped).
  std::string reasoning_text;  // Dropped reasoning (kept for diagnosis, never parsed).
  CallOutcome outcome = CallOutcome::kError;
  std::string error;        // Message when outcome == kError (never holds a key).
  bool from_cache = false;  // Served from the bundle, no HTTP request made.
  std::string created_utc;  // Set by the store (ISO 8601 UTC).

  // A usable answer: only such calls are served by CallLog::FindCall.
  bool ok() const { return outcome == CallOutcome::kAnswered; }

  bool operator==(const CallRecord&) const = default;
};

}  // namespace reasonnavi::cache
