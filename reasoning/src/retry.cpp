// Retry rules of the vendors' SDKs and a token-bucket rate limiter (mllm_apis.md §2).
#include "reasonnavi/reasoning/retry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <random>
#include <string>

namespace reasonnavi::reasoning {
namespace {

std::optional<double> ParseNumber(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || !std::isfinite(value)) return std::nullopt;
  while (*end == ' ') ++end;
  if (*end != '\0') return std::nullopt;
  return value;
}

std::optional<std::chrono::system_clock::time_point> ParseHttpDate(const std::string& text) {
  std::tm tm{};
  const char* end = strptime(text.c_str(), "%a, %d %b %Y %H:%M:%S", &tm);
  if (end == nullptr) return std::nullopt;
  const std::time_t t = timegm(&tm);
  if (t == static_cast<std::time_t>(-1)) return std::nullopt;
  return std::chrono::system_clock::from_time_t(t);
}

// Gemini: "retryDelay": "30s" (or "1.5s") inside a RetryInfo detail.
std::optional<std::chrono::milliseconds> GeminiRetryDelay(const std::string& body) {
  const auto key = body.find("\"retryDelay\"");
  if (key == std::string::npos) return std::nullopt;
  const auto open = body.find('"', body.find(':', key) + 1);
  if (open == std::string::npos) return std::nullopt;
  const auto close = body.find('"', open + 1);
  if (close == std::string::npos) return std::nullopt;
  std::string value = body.substr(open + 1, close - open - 1);
  if (value.empty() || value.back() != 's') return std::nullopt;
  value.pop_back();
  const auto seconds = ParseNumber(value);
  if (!seconds || *seconds < 0) return std::nullopt;
  return std::chrono::milliseconds(static_cast<std::int64_t>(*seconds * 1000.0));
}

bool Contains(std::string_view haystack, std::string_view needle) {
  return haystack.find(needle) != std::string_view::npos;
}

}  // namespace

Status Validate(const RetryPolicy& policy) {
  if (policy.max_retries < 0 || policy.max_retries > 50) {
    return MakeError(ErrorCode::kInvalidArgument, "retry.max_retries must be in 0..50, got ",
                     policy.max_retries);
  }
  if (policy.initial_backoff.count() < 0 || policy.max_backoff < policy.initial_backoff) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "retry backoff must satisfy 0 <= initial_backoff <= max_backoff");
  }
  if (policy.max_retry_after.count() < 0) {
    return MakeError(ErrorCode::kInvalidArgument, "retry.max_retry_after must be >= 0");
  }
  return OkStatus();
}

bool IsQuotaError(int status, std::string_view body) {
  if (status < 400) return false;
  return Contains(body, "insufficient_quota") || Contains(body, "credit_balance_exhausted") ||
         Contains(body, "spend_limit") || Contains(body, "organization_usage_limit_exceeded") ||
         Contains(body, "billing_hard_limit") ||
         (Contains(body, "QuotaFailure") && Contains(body, "PerDay"));
}

std::optional<std::chrono::milliseconds> ServerRetryDelay(
    const HttpResponse& response, std::chrono::system_clock::time_point wall_now) {
  if (auto it = response.headers.find("retry-after-ms"); it != response.headers.end()) {
    if (auto ms = ParseNumber(it->second); ms && *ms >= 0) {
      return std::chrono::milliseconds(static_cast<std::int64_t>(*ms));
    }
  }
  if (auto it = response.headers.find("retry-after"); it != response.headers.end()) {
    if (auto s = ParseNumber(it->second); s && *s >= 0) {
      return std::chrono::milliseconds(static_cast<std::int64_t>(*s * 1000.0));
    }
    if (auto date = ParseHttpDate(it->second)) {
      const auto delta = std::chrono::duration_cast<std::chrono::milliseconds>(*date - wall_now);
      return std::max(delta, std::chrono::milliseconds(0));
    }
  }
  return GeminiRetryDelay(response.body);
}

bool IsRetryableStatus(const HttpResponse& response) {
  if (auto it = response.headers.find("x-should-retry"); it != response.headers.end()) {
    if (it->second == "true") return true;
    if (it->second == "false") return false;
  }
  if (IsQuotaError(response.status, response.body)) return false;
  const int s = response.status;
  return s == 408 || s == 409 || s == 429 || s >= 500;
}

RetriedResponse SendWithRetry(HttpTransport& transport, const HttpRequest& request,
                              const RetryPolicy& policy, Clock& clock) {
  std::mt19937_64 rng(policy.jitter_seed);
  std::uniform_real_distribution<double> jitter(0.75, 1.0);
  RetriedResponse out{.last = MakeError(ErrorCode::kInternal, "no attempt made")};
  for (int attempt = 0;; ++attempt) {
    out.last = transport.Send(request);
    out.attempts = attempt + 1;
    bool retry = false;
    std::optional<std::chrono::milliseconds> server_delay;
    if (!out.last.has_value()) {
      const ErrorCode code = out.last.error().code;
      retry = code == ErrorCode::kUnavailable || code == ErrorCode::kDeadlineExceeded;
    } else if (out.last->status < 200 || out.last->status >= 300) {
      retry = IsRetryableStatus(*out.last);
      server_delay = ServerRetryDelay(*out.last, clock.WallNow());
      if (server_delay && *server_delay > policy.max_retry_after) retry = false;
    }
    if (!retry || attempt >= policy.max_retries) return out;
    std::chrono::milliseconds delay;
    if (server_delay && server_delay->count() > 0) {
      delay = *server_delay;
    } else {
      const double base =
          std::min(static_cast<double>(policy.initial_backoff.count()) * std::pow(2.0, attempt),
                   static_cast<double>(policy.max_backoff.count()));
      delay = std::chrono::milliseconds(static_cast<std::int64_t>(base * jitter(rng)));
    }
    clock.SleepFor(delay);
    out.waited += delay;
  }
}

RateLimiter::RateLimiter(double rate_per_minute, double burst, Clock& clock)
    : rate_per_ms_(rate_per_minute / 60'000.0),
      burst_(std::max(1.0, burst)),
      tokens_(std::max(1.0, burst)),
      last_(clock.Now()),
      clock_(clock) {}

void RateLimiter::Acquire() {
  if (rate_per_ms_ <= 0.0) return;
  for (;;) {
    std::chrono::milliseconds wait{0};
    {
      std::lock_guard lock(mutex_);
      const auto now = clock_.Now();
      const double elapsed_ms = std::chrono::duration<double, std::milli>(now - last_).count();
      last_ = now;
      tokens_ = std::min(burst_, tokens_ + elapsed_ms * rate_per_ms_);
      if (tokens_ >= 1.0) {
        tokens_ -= 1.0;
        return;
      }
      wait = std::chrono::milliseconds(
          static_cast<std::int64_t>(std::ceil((1.0 - tokens_) / rate_per_ms_)));
    }
    clock_.SleepFor(wait);
  }
}

}  // namespace reasonnavi::reasoning
