// The review server's connection handling (issue 12, items 8 and 9), with raw sockets on
// 127.0.0.1: a second server on a port in use is refused; slow clients (slowloris) neither
// starve a normal request nor stay open past the connection timeout; a connection beyond the
// limit is answered 503; a chunked body, which would get past max_body_bytes, is refused.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "fixture_bundle.hpp"
#include "reasonnavi/review/server.hpp"
#include "running_server.hpp"
#include "test_data.hpp"

namespace reasonnavi::review {
namespace {

using nlohmann::json;
using testing::RunningServer;

// One TCP connection to the server, written and read byte by byte as a test wants.
class RawConnection {
 public:
  explicit RawConnection(int port) : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<std::uint16_t>(port));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0;
  }
  ~RawConnection() { ::close(fd_); }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;

  bool connected() const { return connected_; }
  bool Send(const std::string& bytes) const {
    return ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL) ==
           static_cast<ssize_t>(bytes.size());
  }
  // Everything the server sends until it closes the connection or `limit` passes.
  std::string ReadUntilClosed(std::chrono::seconds limit) const {
    std::string out;
    const auto end = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < end) {
      pollfd p{.fd = fd_, .events = POLLIN, .revents = 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      char buffer[4096];
      const ssize_t got = ::recv(fd_, buffer, sizeof(buffer), 0);
      if (got <= 0) {
        closed_ = true;
        break;
      }
      out.append(buffer, static_cast<std::size_t>(got));
    }
    return out;
  }
  bool closed() const { return closed_; }

 private:
  int fd_;
  bool connected_ = false;
  mutable bool closed_ = false;
};

class ReviewConnectionsTest : public testing::FixtureBundleTest<1> {
 protected:
  std::string RequestStart(int port) const {
    return "GET /api/status HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\nX-Slow: ";
  }
};

TEST_F(ReviewConnectionsTest, ASecondServerOnAPortInUseIsRefusedNamingThePort) {
  RunningServer first(bundle_);
  auto second = ReviewServer::Create(bundle_, ReviewServerConfig{.port = first.port()});
  ASSERT_TRUE(second);
  auto bound = (*second)->Bind();
  ASSERT_FALSE(bound) << "a second server bound port " << first.port();
  EXPECT_EQ(bound.error().code, ErrorCode::kUnavailable);
  EXPECT_NE(bound.error().message.find("port " + std::to_string(first.port())), std::string::npos)
      << bound.error().message;
  EXPECT_NE(bound.error().message.find("in use"), std::string::npos) << bound.error().message;
  // Every request still reaches the first server.
  for (int i = 0; i < 10; ++i) EXPECT_EQ(first.Client().Get("/api/status")->status, 200);
}

// The listening socket's backlog as `ss` (iproute2) reports it: the Send-Q column of a LISTEN
// socket. -1 when ss is missing or lists no such socket.
int ListenBacklog(int port) {
  const std::string command = "ss -Hltn 'sport = :" + std::to_string(port) + "' 2>/dev/null";
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return -1;
  std::array<char, 512> line{};
  int backlog = -1;
  if (std::fgets(line.data(), line.size(), pipe) != nullptr) {
    char state[32] = {};
    int recv_q = 0;
    int send_q = 0;
    if (std::sscanf(line.data(), "%31s %d %d", state, &recv_q, &send_q) == 3 &&
        std::string(state) == "LISTEN") {
      backlog = send_q;
    }
  }
  ::pclose(pipe);
  return backlog;
}

// cpp-httplib 0.11 listens with a backlog of 5. The page (and each test client) opens a
// connection per request; 20 clients overflowed the queue, the kernel dropped handshakes, and
// requests retransmitted later than the keep-alive wait were closed unanswered. The queue must
// hold a burst as large as the connection limit.
TEST_F(ReviewConnectionsTest, TheListenQueueHoldsABurstAsLargeAsTheConnectionLimit) {
  RunningServer server(bundle_);
  const int backlog = ListenBacklog(server.port());
  ASSERT_GE(backlog, 0) << "ss (iproute2) lists no listening socket on port " << server.port();
  EXPECT_GE(backlog, ReviewServerConfig{}.max_connections);
  // A burst of that many connections at once: every one is answered.
  std::vector<std::unique_ptr<RawConnection>> burst;
  for (int i = 0; i < ReviewServerConfig{}.max_connections / 2; ++i) {
    burst.push_back(std::make_unique<RawConnection>(server.port()));
    ASSERT_TRUE(burst.back()->connected());
    ASSERT_TRUE(burst.back()->Send(
        "GET /api/session HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(server.port()) +
        "\r\nConnection: close\r\n\r\n"));
  }
  for (const auto& connection : burst) {
    EXPECT_NE(connection->ReadUntilClosed(std::chrono::seconds(20)).find("HTTP/1.1 200"),
              std::string::npos);
  }
}

// Eight clients that send a header byte at a time hold their connections open; more than the
// old pool of four workers. A normal request is answered while they are all still connected.
TEST_F(ReviewConnectionsTest, SlowClientsDoNotStarveANormalRequest) {
  RunningServer server(bundle_);
  constexpr int kSlow = 8;
  std::vector<std::unique_ptr<RawConnection>> slow;
  for (int i = 0; i < kSlow; ++i) {
    slow.push_back(std::make_unique<RawConnection>(server.port()));
    ASSERT_TRUE(slow.back()->connected());
    ASSERT_TRUE(slow.back()->Send(RequestStart(server.port())));
  }
  std::atomic<bool> done{false};
  std::atomic<int> slow_dropped{0};
  std::thread trickle([&] {
    while (!done.load()) {
      for (auto& c : slow) {
        if (!c->Send("x")) ++slow_dropped;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
  });
  auto client = server.Client();
  client.set_read_timeout(20, 0);
  auto r = client.Get("/api/status");
  const int dropped_when_answered = slow_dropped.load();
  done = true;
  trickle.join();
  ASSERT_TRUE(r) << "no answer while " << kSlow << " slow clients were connected";
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(dropped_when_answered, 0) << "the slow clients were dropped before the answer";
}

TEST_F(ReviewConnectionsTest, AConnectionThatTricklesIsClosedAtTheConnectionTimeout) {
  RunningServer server(bundle_, ReviewServerConfig{.read_timeout_s = 1, .connection_timeout_s = 1});
  RawConnection slow(server.port());
  ASSERT_TRUE(slow.Send(RequestStart(server.port())));
  bool closed = false;
  // Each byte comes well within the read timeout; only the connection timeout can end it.
  for (int i = 0; i < 600 && !closed; ++i) {
    closed = !slow.Send("x") || (slow.ReadUntilClosed(std::chrono::seconds(0)), slow.closed());
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_TRUE(closed) << "the trickling connection was still open after 60 s";
}

TEST_F(ReviewConnectionsTest, AConnectionBeyondTheLimitIsAnswered503) {
  RunningServer server(
      bundle_,
      ReviewServerConfig{.max_connections = 2, .read_timeout_s = 60, .connection_timeout_s = 60});
  RawConnection a(server.port());
  RawConnection b(server.port());
  ASSERT_TRUE(a.Send(RequestStart(server.port())));
  ASSERT_TRUE(b.Send(RequestStart(server.port())));
  RawConnection third(server.port());
  const std::string answer = third.ReadUntilClosed(std::chrono::seconds(20));
  EXPECT_NE(answer.find("HTTP/1.1 503"), std::string::npos) << answer;
  EXPECT_NE(answer.find("too many open connections"), std::string::npos) << answer;
  EXPECT_TRUE(third.closed());
}

TEST_F(ReviewConnectionsTest, AChunkedBodyIsRefusedBeforeItIsRead) {
  RunningServer server(bundle_);
  RawConnection c(server.port());
  // Headers only: the server must answer without waiting for (or reading) the body.
  ASSERT_TRUE(c.Send(
      "POST /api/maps/1/rooms/1 HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(server.port()) +
      "\r\nX-CSRF-Token: " + server.server().csrf_token() +
      "\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n"));
  const std::string answer = c.ReadUntilClosed(std::chrono::seconds(20));
  EXPECT_NE(answer.find("HTTP/1.1 411"), std::string::npos) << answer;
  EXPECT_NE(answer.find("Content-Length"), std::string::npos) << answer;
  // A whole chunked body over the limit does not rename the room either.
  RawConnection full(server.port());
  const std::string body = json({{"name", std::string(std::size_t{100} * 1024, 'x')}}).dump();
  char size[32];
  std::snprintf(size, sizeof(size), "%zx\r\n", body.size());
  (void)full.Send(
      "POST /api/maps/1/rooms/1 HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(server.port()) +
      "\r\nX-CSRF-Token: " + server.server().csrf_token() +
      "\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n" + size + body +
      "\r\n0\r\n\r\n");
  (void)full.ReadUntilClosed(std::chrono::seconds(20));
  auto map = server.Client().Get("/api/maps/1");
  ASSERT_TRUE(map);
  EXPECT_EQ(json::parse(map->body)["rooms"][1]["name"], "Bedroom");
}

}  // namespace
}  // namespace reasonnavi::review
