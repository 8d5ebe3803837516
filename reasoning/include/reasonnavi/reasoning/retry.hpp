// reasonnavi/reasoning/retry.hpp
//
// The vendors' retry rules (mllm_apis.md §2.1-2.2) and a client-side request-rate limit.
// Retried: transport errors (connection, timeout), 408, 409, 429, every 5xx (Anthropic 529
// included), or whatever `x-should-retry` says first. Never retried: quota and billing errors
// (OpenAI insufficient_quota and spend limits, Anthropic enforced_spend_limit_reached, Gemini
// daily QuotaFailure). Delay: `retry-after-ms`, then `retry-after` (seconds or HTTP-date), then
// Gemini RetryInfo.retryDelay, when 0 < d <= max_retry_after; a larger demand stops retrying.
// Otherwise min(initial * 2^n, max) x jitter in [0.75, 1].
//
// Example:
//   RetryPolicy policy{.max_retries = 4};
//   RetriedResponse r = SendWithRetry(transport, request, policy, SystemClock());
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>

#include "reasonnavi/core/result.hpp"
#include "reasonnavi/reasoning/http.hpp"

namespace reasonnavi::reasoning {

struct RetryPolicy {
  int max_retries = 2;  // Attempts = max_retries + 1.
  std::chrono::milliseconds initial_backoff{500};
  std::chrono::milliseconds max_backoff{8'000};
  std::chrono::milliseconds max_retry_after{60'000};  // Longer server demands: give up.
  std::uint64_t jitter_seed = 1;                      // Deterministic jitter sequence.
};

// Errors: kInvalidArgument naming the field.
Status Validate(const RetryPolicy& policy);

// True for quota/billing errors that retrying cannot clear (any status; decided by the body).
bool IsQuotaError(int status, std::string_view body);

// The server's requested delay, if any: retry-after-ms, retry-after (delta seconds or an
// HTTP-date relative to `wall_now`), Gemini RetryInfo.retryDelay ("30s") in the body.
std::optional<std::chrono::milliseconds> ServerRetryDelay(
    const HttpResponse& response, std::chrono::system_clock::time_point wall_now);

// Whether this response would be retried by the vendors' SDKs (ignoring the attempt budget).
bool IsRetryableStatus(const HttpResponse& response);

struct RetriedResponse {
  Result<HttpResponse> last;  // The final response (maybe non-2xx) or the final transport error.
  int attempts = 0;
  std::chrono::milliseconds waited{0};  // Total backoff slept.
};

// Sends, retrying as above; sleeps through `clock`. Thread-safe if the transport is.
RetriedResponse SendWithRetry(HttpTransport& transport, const HttpRequest& request,
                              const RetryPolicy& policy, Clock& clock);

// A token bucket: `rate_per_minute` requests per minute with a burst of `burst`. Acquire()
// blocks (through the clock) until a token is free. rate_per_minute <= 0 means unlimited.
// Thread-safe.
class RateLimiter {
 public:
  RateLimiter(double rate_per_minute, double burst, Clock& clock);
  void Acquire();

 private:
  double rate_per_ms_;
  double burst_;
  double tokens_;
  std::chrono::steady_clock::time_point last_;
  Clock& clock_;
  std::mutex mutex_;
};

}  // namespace reasonnavi::reasoning
