// reasonnavi/reasoning/http.hpp
//
// The HTTP seam of global reasoning: a provider-neutral request/response pair, the transport
// interface, its libcurl implementation (TLS verification on, empty `Expect:` header, keep-alive
// through a pool of easy handles, connect and total timeouts), and the clock/sleeper seam that
// retries and rate limits use so that tests never really wait.
//
// Example:
//   std::unique_ptr<HttpTransport> http = MakeCurlTransport();
//   Result<HttpResponse> r = http->Send({.url = "http://127.0.0.1:8080/v1/chat/completions",
//                                        .body = "{}"});
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "reasonnavi/core/result.hpp"

namespace reasonnavi::reasoning {

struct HttpRequest {
  std::string method = "POST";  // "POST" or "GET".
  std::string url;
  // Header name/value pairs sent as given. They may hold credentials: never log them.
  std::vector<std::pair<std::string, std::string>> headers;
  std::string body;
  std::chrono::milliseconds connect_timeout{10'000};
  std::chrono::milliseconds total_timeout{600'000};
  // A reply body larger than this ends the transfer while it arrives [bytes].
  std::int64_t max_response_bytes = std::int64_t{8} << 20;
};

struct HttpResponse {
  int status = 0;
  std::map<std::string, std::string> headers;  // Names lower-cased; the last value wins.
  std::string body;
  std::chrono::milliseconds latency{0};  // From send to the last byte.
};

// Sends one request; a non-2xx status is a response, not an error. Implementations are
// thread-safe (several workers share one transport).
// Errors: kUnavailable (connection refused/reset, DNS, TLS), kDeadlineExceeded (a timeout),
//         kInvalidArgument (malformed URL or method), kResourceExhausted (the body exceeds
//         request.max_response_bytes; no more of it is read or kept).
class HttpTransport {
 public:
  virtual ~HttpTransport() = default;
  virtual Result<HttpResponse> Send(const HttpRequest& request) = 0;
};

// libcurl over a pool of easy handles (one per concurrent caller, reused for keep-alive).
// TLS peer and host verification stay on; `Expect:` is sent empty (no 100-continue stall);
// CURLOPT_NOSIGNAL is set; TCP keep-alive is on.
std::unique_ptr<HttpTransport> MakeCurlTransport();

// Time for retries and rate limits. SystemClock() really sleeps; tests pass a clock whose
// SleepFor only advances its own time.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::chrono::steady_clock::time_point Now() = 0;
  virtual std::chrono::system_clock::time_point WallNow() = 0;  // For HTTP-date Retry-After.
  virtual void SleepFor(std::chrono::milliseconds duration) = 0;
};

Clock& SystemClock();  // Thread-safe, process lifetime.

}  // namespace reasonnavi::reasoning
