// libcurl transport: a pool of easy handles (keep-alive per handle), TLS verification on, empty
// Expect header, NOSIGNAL, TCP keep-alive, connect + total timeouts (mllm_apis.md §2.5-2.6).
#include <curl/curl.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "reasonnavi/reasoning/http.hpp"

namespace reasonnavi::reasoning {
namespace {

void GlobalInitOnce() {
  static std::once_flag once;
  std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
}

// The body as it arrives, up to a limit; past it the transfer ends (CURLE_WRITE_ERROR).
struct BodySink {
  std::string* body;
  std::size_t limit;
  bool overflowed = false;
};

std::size_t WriteBody(char* data, std::size_t size, std::size_t count, void* user) {
  auto* sink = static_cast<BodySink*>(user);
  if (sink->body->size() + size * count > sink->limit) {
    sink->overflowed = true;
    sink->body->clear();
    return 0;
  }
  sink->body->append(data, size * count);
  return size * count;
}

std::size_t WriteHeader(char* data, std::size_t size, std::size_t count, void* user) {
  auto* headers = static_cast<std::map<std::string, std::string>*>(user);
  std::string line(data, size * count);
  if (line.rfind("HTTP/", 0) == 0) {
    headers->clear();  // A new response (after a redirect or 100 Continue).
    return size * count;
  }
  const auto colon = line.find(':');
  if (colon == std::string::npos) return size * count;
  std::string name = line.substr(0, colon);
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  std::string value = line.substr(colon + 1);
  const auto first = value.find_first_not_of(" \t");
  const auto last = value.find_last_not_of(" \t\r\n");
  value = first == std::string::npos ? "" : value.substr(first, last - first + 1);
  (*headers)[name] = value;
  return size * count;
}

class CurlTransport final : public HttpTransport {
 public:
  CurlTransport() { GlobalInitOnce(); }
  ~CurlTransport() override {
    for (CURL* handle : idle_) curl_easy_cleanup(handle);
  }

  Result<HttpResponse> Send(const HttpRequest& request) override {
    if (request.method != "POST" && request.method != "GET") {
      return MakeError(ErrorCode::kInvalidArgument, "HTTP method '", request.method,
                       "' is not supported (POST or GET)");
    }
    if (request.url.rfind("http://", 0) != 0 && request.url.rfind("https://", 0) != 0) {
      return MakeError(ErrorCode::kInvalidArgument, "URL '", request.url,
                       "' must start with http:// or https://");
    }
    CURL* handle = Acquire();
    if (handle == nullptr) return MakeError(ErrorCode::kInternal, "curl_easy_init failed");
    Result<HttpResponse> result = Perform(handle, request);
    Release(handle);
    return result;
  }

 private:
  CURL* Acquire() {
    {
      std::lock_guard lock(mutex_);
      if (!idle_.empty()) {
        CURL* handle = idle_.back();
        idle_.pop_back();
        return handle;
      }
    }
    return curl_easy_init();
  }
  void Release(CURL* handle) {
    std::lock_guard lock(mutex_);
    idle_.push_back(handle);
  }

  static Result<HttpResponse> Perform(CURL* handle, const HttpRequest& request) {
    curl_easy_reset(handle);  // Keeps the connection cache of the handle.
    HttpResponse response;
    curl_slist* headers = nullptr;
    for (const auto& [name, value] : request.headers) {
      std::string line = name;
      line += ": ";
      line += value;
      headers = curl_slist_append(headers, line.c_str());
    }
    headers = curl_slist_append(headers, "Expect:");
    curl_easy_setopt(handle, CURLOPT_URL, request.url.c_str());
    curl_easy_setopt(handle, CURLOPT_HTTPHEADER, headers);
    curl_easy_setopt(handle, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(handle, CURLOPT_SSL_VERIFYPEER, 1L);
    curl_easy_setopt(handle, CURLOPT_SSL_VERIFYHOST, 2L);
    curl_easy_setopt(handle, CURLOPT_TCP_KEEPALIVE, 1L);
    curl_easy_setopt(handle, CURLOPT_TCP_KEEPIDLE, 60L);
    curl_easy_setopt(handle, CURLOPT_TCP_KEEPINTVL, 60L);
    curl_easy_setopt(handle, CURLOPT_CONNECTTIMEOUT_MS,
                     static_cast<long>(request.connect_timeout.count()));
    curl_easy_setopt(handle, CURLOPT_TIMEOUT_MS, static_cast<long>(request.total_timeout.count()));
    curl_easy_setopt(handle, CURLOPT_FOLLOWLOCATION, 0L);
    curl_easy_setopt(handle, CURLOPT_WRITEFUNCTION, &WriteBody);
    BodySink sink{
        .body = &response.body,
        .limit = static_cast<std::size_t>(std::max<std::int64_t>(0, request.max_response_bytes))};
    curl_easy_setopt(handle, CURLOPT_WRITEDATA, &sink);
    curl_easy_setopt(handle, CURLOPT_HEADERFUNCTION, &WriteHeader);
    curl_easy_setopt(handle, CURLOPT_HEADERDATA, &response.headers);
    if (request.method == "POST") {
      curl_easy_setopt(handle, CURLOPT_POST, 1L);
      curl_easy_setopt(handle, CURLOPT_POSTFIELDS, request.body.data());
      curl_easy_setopt(handle, CURLOPT_POSTFIELDSIZE_LARGE,
                       static_cast<curl_off_t>(request.body.size()));
    } else {
      curl_easy_setopt(handle, CURLOPT_HTTPGET, 1L);
    }
    const auto start = std::chrono::steady_clock::now();
    const CURLcode code = curl_easy_perform(handle);
    response.latency = std::chrono::duration_cast<std::chrono::milliseconds>(
        std::chrono::steady_clock::now() - start);
    curl_slist_free_all(headers);
    if (code == CURLE_WRITE_ERROR && sink.overflowed) {
      return MakeError(ErrorCode::kResourceExhausted, "HTTP ", request.method, " ", request.url,
                       ": the reply is larger than ", request.max_response_bytes,
                       " bytes (max_response_bytes); it was not read");
    }
    if (code != CURLE_OK) {
      const ErrorCode error_code =
          code == CURLE_OPERATION_TIMEDOUT ? ErrorCode::kDeadlineExceeded : ErrorCode::kUnavailable;
      // Keys travel in headers; a base_url's user:password is scrubbed from the record.
      return MakeError(error_code, "HTTP ", request.method, " ", request.url, ": ",
                       curl_easy_strerror(code));
    }
    long status = 0;
    curl_easy_getinfo(handle, CURLINFO_RESPONSE_CODE, &status);
    response.status = static_cast<int>(status);
    return response;
  }

  std::mutex mutex_;
  std::vector<CURL*> idle_;
};

class RealClock final : public Clock {
 public:
  std::chrono::steady_clock::time_point Now() override { return std::chrono::steady_clock::now(); }
  std::chrono::system_clock::time_point WallNow() override {
    return std::chrono::system_clock::now();
  }
  void SleepFor(std::chrono::milliseconds duration) override {
    std::this_thread::sleep_for(duration);
  }
};

}  // namespace

std::unique_ptr<HttpTransport> MakeCurlTransport() { return std::make_unique<CurlTransport>(); }

Clock& SystemClock() {
  static RealClock clock;
  return clock;
}

}  // namespace reasonnavi::reasoning
