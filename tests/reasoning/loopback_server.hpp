// loopback_server.hpp: a real HTTP server on 127.0.0.1 (ephemeral port) inside the test
// process, for the MLLM client tests. It records every request (path, lower-cased headers,
// body) and answers from a script: queued replies first, then a fallback handler.
#pragma once

#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace reasonnavi::testing {

struct RecordedRequest {
  std::string method;
  std::string path;
  std::map<std::string, std::string> headers;  // Lower-cased names.
  std::string body;
};

struct ScriptedReply {
  int status = 200;
  std::string body;
  std::map<std::string, std::string> headers;
  std::chrono::milliseconds delay{0};  // Slept before answering.
  std::string content_type = "application/json";
};

class LoopbackServer {
 public:
  using Handler = std::function<ScriptedReply(const RecordedRequest&)>;

  LoopbackServer() {
    server_.set_payload_max_length(64u << 20);
    server_.set_keep_alive_max_count(1000);
    auto handle = [this](const httplib::Request& req, httplib::Response& res) {
      RecordedRequest r{.method = req.method, .path = req.path, .body = req.body};
      for (const auto& [name, value] : req.headers) {
        std::string lower = name;
        std::transform(lower.begin(), lower.end(), lower.begin(),
                       [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
        r.headers[lower] = value;
      }
      ScriptedReply reply;
      {
        std::lock_guard lock(mutex_);
        requests_.push_back(r);
        if (!queue_.empty()) {
          reply = queue_.front();
          queue_.pop_front();
        } else if (fallback_) {
          reply = fallback_(r);
        } else {
          reply = ScriptedReply{.status = 599, .body = "{\"error\":\"no scripted reply\"}"};
        }
      }
      if (reply.delay.count() > 0) std::this_thread::sleep_for(reply.delay);
      res.status = reply.status;
      for (const auto& [name, value] : reply.headers) res.set_header(name, value);
      res.set_content(reply.body, reply.content_type);
    };
    server_.Post(".*", handle);
    server_.Get(".*", handle);
    port_ = server_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    while (!server_.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ~LoopbackServer() {
    server_.stop();
    thread_.join();
  }
  LoopbackServer(const LoopbackServer&) = delete;
  LoopbackServer& operator=(const LoopbackServer&) = delete;

  int port() const { return port_; }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }

  void Enqueue(ScriptedReply reply) {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(reply));
  }
  void SetFallback(Handler handler) {
    std::lock_guard lock(mutex_);
    fallback_ = std::move(handler);
  }
  std::vector<RecordedRequest> requests() const {
    std::lock_guard lock(mutex_);
    return requests_;
  }
  std::size_t request_count() const {
    std::lock_guard lock(mutex_);
    return requests_.size();
  }
  void ClearRequests() {
    std::lock_guard lock(mutex_);
    requests_.clear();
  }

 private:
  httplib::Server server_;
  int port_ = 0;
  std::thread thread_;
  mutable std::mutex mutex_;
  std::deque<ScriptedReply> queue_;
  Handler fallback_;
  std::vector<RecordedRequest> requests_;
};

}  // namespace reasonnavi::testing
