#include "connection_queue.hpp"

#include <arpa/inet.h>
#include <dirent.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <optional>
#include <string_view>
#include <utility>

namespace reasonnavi::review::internal {
namespace {

// The local port of a connected TCP socket, or nullopt for anything else (a listening socket,
// a file, a pipe).
std::optional<int> ConnectedLocalPort(int fd) {
  sockaddr_storage local{};
  socklen_t size = sizeof(local);
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &size) != 0) return std::nullopt;
  sockaddr_storage peer{};
  socklen_t peer_size = sizeof(peer);
  if (::getpeername(fd, reinterpret_cast<sockaddr*>(&peer), &peer_size) != 0) return std::nullopt;
  if (local.ss_family == AF_INET) {
    return ntohs(reinterpret_cast<const sockaddr_in*>(&local)->sin_port);
  }
  if (local.ss_family == AF_INET6) {
    return ntohs(reinterpret_cast<const sockaddr_in6*>(&local)->sin6_port);
  }
  return std::nullopt;
}

// The socket cpp-httplib has just accepted on `port`: the connected socket on that local port
// whose inode is not in `known`. cpp-httplib 0.11 does not pass the socket to the task queue;
// it is accepted and enqueued by one thread, so exactly one such socket is new at each call.
// Returns a duplicate descriptor owned by the caller, or -1 if none is found.
int DuplicateNewConnection(int port, const std::set<ino_t>& known, ino_t* inode) {
  DIR* dir = ::opendir("/proc/self/fd");
  if (dir == nullptr) return -1;
  int found = -1;
  while (const dirent* entry = ::readdir(dir)) {
    const std::string_view name(entry->d_name);
    if (name.empty() || name.front() < '0' || name.front() > '9') continue;
    const int fd = std::atoi(entry->d_name);
    struct stat info {};
    if (fd == ::dirfd(dir) || ::fstat(fd, &info) != 0 || !S_ISSOCK(info.st_mode)) continue;
    if (known.count(info.st_ino) != 0 || ConnectedLocalPort(fd) != port) continue;
    found = ::fcntl(fd, F_DUPFD_CLOEXEC, 0);
    *inode = info.st_ino;
    break;
  }
  ::closedir(dir);
  return found;
}

// Answers a connection beyond the limit without reading its request.
void RefuseBusy(int fd) {
  static constexpr std::string_view kBusy =
      "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\n"
      "Connection: close\r\nContent-Length: 93\r\n\r\n"
      R"({"error":{"code":"unavailable","message":"too many open connections; retry in a moment"}})";
  (void)::send(fd, kBusy.data(), kBusy.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
  ::shutdown(fd, SHUT_RDWR);
}

}  // namespace

ConnectionQueue::ConnectionQueue(int port, ConnectionLimits limits)
    : port_(port), limits_(limits), watchdog_([this] { Watch(); }) {}

ConnectionQueue::~ConnectionQueue() { Shutdown(); }

void ConnectionQueue::Enqueue(std::function<void()> serve) {
  std::lock_guard lock(mutex_);
  ReapLocked();
  ino_t inode = 0;
  const int socket = DuplicateNewConnection(port_, open_inodes_, &inode);
  if (socket >= 0) open_inodes_.insert(inode);
  const bool over_limit = OpenLocked() >= limits_.max_connections;
  if (over_limit && socket >= 0) RefuseBusy(socket);  // `serve` then finds it closed.
  Connection* connection = &connections_.emplace_back();
  connection->socket = socket;
  connection->deadline = std::chrono::steady_clock::now() + limits_.connection_deadline;
  connection->thread = std::thread([this, connection, inode, serve = std::move(serve)] {
    serve();
    connection->served = true;
    std::lock_guard done_lock(mutex_);
    if (connection->socket >= 0) {
      ::close(connection->socket);
      open_inodes_.erase(inode);
    }
    connection->socket = -1;
    connection->done = true;
  });
  wake_.notify_all();
}

void ConnectionQueue::ReapLocked() {
  for (auto it = connections_.begin(); it != connections_.end();) {
    if (it->done) {
      it->thread.join();
      it = connections_.erase(it);
    } else {
      ++it;
    }
  }
}

std::size_t ConnectionQueue::OpenLocked() const {
  std::size_t open = 0;
  for (const Connection& c : connections_) open += c.served ? 0 : 1;
  return open;
}

// Shuts down each connection still open at its deadline; the connection's thread then sees
// the socket closed and ends.
void ConnectionQueue::Watch() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    auto next = std::chrono::steady_clock::time_point::max();
    const auto now = std::chrono::steady_clock::now();
    for (Connection& c : connections_) {
      if (c.done || c.socket < 0) continue;
      if (c.deadline <= now) {
        ::shutdown(c.socket, SHUT_RDWR);
        c.deadline = std::chrono::steady_clock::time_point::max();
      } else if (c.deadline < next) {
        next = c.deadline;
      }
    }
    if (next == std::chrono::steady_clock::time_point::max()) {
      wake_.wait(lock);
    } else {
      wake_.wait_until(lock, next);
    }
  }
}

void ConnectionQueue::Shutdown() {
  std::list<Connection> joining;
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && !watchdog_.joinable()) return;
    stopping_ = true;
    for (Connection& c : connections_) {
      if (!c.done && c.socket >= 0) ::shutdown(c.socket, SHUT_RDWR);
    }
  }
  wake_.notify_all();
  if (watchdog_.joinable()) watchdog_.join();
  // The threads take mutex_ as they end: join without holding it.
  for (;;) {
    std::list<Connection> batch;
    {
      std::lock_guard lock(mutex_);
      batch.splice(batch.end(), connections_);
    }
    if (batch.empty()) break;
    for (Connection& c : batch) c.thread.join();
    joining.splice(joining.end(), batch);
  }
}

}  // namespace reasonnavi::review::internal
