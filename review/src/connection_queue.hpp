// connection_queue.hpp (private): the review server's task queue for cpp-httplib. cpp-httplib
// hands each accepted connection to a TaskQueue as one job that reads every request of the
// connection; its fixed ThreadPool let a few slow clients (slowloris) hold every worker while
// new connections waited. Here each connection gets its own thread, at most
// `max_connections` at once (a connection beyond that is answered 503 and closed), and a
// watchdog shuts down a connection that is still open `connection_deadline` after it was
// accepted, however slowly it trickles bytes.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <list>
#include <mutex>
#include <set>
#include <thread>

#include "reasonnavi/core/result.hpp"

namespace reasonnavi::review::internal {

struct ConnectionLimits {
  std::size_t max_connections = 64;
  std::chrono::milliseconds connection_deadline{30000};
};

// Implements httplib::TaskQueue's two calls (server.cpp adapts it, so that no cpp-httplib type
// is needed here). Thread-safe: Enqueue is called from the accepting thread, the watchdog and
// the connection threads run meanwhile.
class ConnectionQueue {
 public:
  // `port`: the listening port, to find the socket of each new connection (see Enqueue).
  ConnectionQueue(int port, ConnectionLimits limits);
  ~ConnectionQueue();
  ConnectionQueue(const ConnectionQueue&) = delete;
  ConnectionQueue& operator=(const ConnectionQueue&) = delete;

  // Runs `serve` (cpp-httplib's job for the connection it just accepted) on a thread of its own.
  void Enqueue(std::function<void()> serve);
  // Shuts down every open connection and joins their threads and the watchdog.
  void Shutdown();

 private:
  struct Connection {
    int socket = -1;  // A duplicate of the accepted socket, owned here (-1: not found).
    std::chrono::steady_clock::time_point deadline;
    std::thread thread;
    // Set when cpp-httplib's job returns (the connection is closed), before the thread takes
    // mutex_ to finish: under CPU starvation those finished threads waited for the lock while
    // new connections arrived, and counted against max_connections they got new ones refused.
    std::atomic<bool> served{false};
    bool done = false;  // The thread is about to end; guarded by mutex_.
  };
  void Watch();
  void ReapLocked();               // Joins finished connection threads; mutex_ held.
  std::size_t OpenLocked() const;  // Connections whose job has not returned; mutex_ held.

  int port_;
  ConnectionLimits limits_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::list<Connection> connections_;  // Guarded by mutex_.
  std::set<ino_t> open_inodes_;        // Sockets already handed to a thread; guarded by mutex_.
  bool stopping_ = false;
  std::thread watchdog_;
};

}  // namespace reasonnavi::review::internal
