// GCC 12 reports a false -Wrestrict for short std::string assignments at -O3 (GCC PR 105329).
#pragma GCC diagnostic ignored "-Wrestrict"

#include "reasonnavi/reasoning/retry.hpp"

#include <gtest/gtest.h>

#include "test_clock.hpp"

namespace reasonnavi::reasoning {
namespace {

using namespace std::chrono_literals;

TEST(ServerRetryDelay, ReadsMillisecondsSecondsHttpDatesAndGeminiRetryInfo) {
  const auto now =
      std::chrono::system_clock::from_time_t(1'700'000'000);  // Tue, 14 Nov 2023 22:13:20 GMT
  HttpResponse r{.status = 429};
  EXPECT_FALSE(ServerRetryDelay(r, now).has_value());
  r.headers["retry-after"] = "7";
  EXPECT_EQ(*ServerRetryDelay(r, now), 7000ms);
  r.headers["retry-after-ms"] = "120";
  EXPECT_EQ(*ServerRetryDelay(r, now), 120ms);
  r.headers.erase("retry-after-ms");
  r.headers["retry-after"] = "Tue, 14 Nov 2023 22:13:30 GMT";
  EXPECT_EQ(*ServerRetryDelay(r, now), 10000ms);
  r.headers.clear();
  r.body =
      R"({"error":{"details":[{"@type":"type.googleapis.com/google.rpc.RetryInfo","retryDelay":"1.5s"}]}})";
  EXPECT_EQ(*ServerRetryDelay(r, now), 1500ms);
}

TEST(IsRetryableStatus, FollowsTheVendorsRules) {
  for (int s : {408, 409, 429, 500, 502, 503, 504, 529}) {
    EXPECT_TRUE(IsRetryableStatus(HttpResponse{.status = s})) << s;
  }
  for (int s : {400, 401, 403, 404, 413, 422}) {
    EXPECT_FALSE(IsRetryableStatus(HttpResponse{.status = s})) << s;
  }
  EXPECT_FALSE(
      IsRetryableStatus(HttpResponse{.status = 500, .headers = {{"x-should-retry", "false"}}}));
  EXPECT_TRUE(
      IsRetryableStatus(HttpResponse{.status = 400, .headers = {{"x-should-retry", "true"}}}));
  EXPECT_FALSE(IsRetryableStatus(HttpResponse{
      .status = 429,
      .body =
          R"({"type":"error","error":{"type":"rate_limit_error","details":{"error_code":"enforced_spend_limit_reached"}}})"}));
}

TEST(RateLimiter, SpacesRequestsAtTheConfiguredRate) {
  testing::ManualClock clock;
  RateLimiter limiter(60.0, 1.0, clock);  // One per second, no burst.
  for (int i = 0; i < 4; ++i) limiter.Acquire();
  std::chrono::milliseconds slept{0};
  for (auto d : clock.sleeps()) slept += d;
  EXPECT_GE(slept, 3000ms);
  EXPECT_LE(slept, 3010ms);
  RateLimiter unlimited(0.0, 1.0, clock);
  const auto before = clock.sleeps().size();
  for (int i = 0; i < 100; ++i) unlimited.Acquire();
  EXPECT_EQ(clock.sleeps().size(), before);
}

TEST(Validate, RejectsBadRetryPolicies) {
  EXPECT_FALSE(Validate(RetryPolicy{.max_retries = -1}).has_value());
  EXPECT_FALSE(Validate(RetryPolicy{.initial_backoff = 9000ms, .max_backoff = 8000ms}).has_value());
  EXPECT_TRUE(Validate(RetryPolicy{}).has_value());
}

}  // namespace
}  // namespace reasonnavi::reasoning
