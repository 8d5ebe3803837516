// reasonnavi/review/server.hpp
//
// The map annotation review server: a local HTTP server (cpp-httplib) that serves the review
// page, embedded in the binary, and a JSON API over one site bundle. A person inspects rooms,
// nodes and cached decisions and fixes them; every edit goes to the bundle with an audit row.
//
// Security model (see review/README.md): binds 127.0.0.1 by default; any other address needs
// `allow_remote` plus a non-empty `access_token` (sent as `Authorization: Bearer <token>`, or
// once as `?token=` which sets an HttpOnly cookie). The Host header must name the bound
// address, against DNS rebinding. State-changing requests need the per-process CSRF token in
// an `X-CSRF-Token` header and a JSON body no larger than `max_body_bytes`. Static files are
// looked up by exact path in the embedded table, never on disk.
//
// A bundle that is read-only (file mode or directory) is served read-only: the page says so
// and edits answer 403. A bundle that cannot be opened or fails its integrity check is
// reported by /api/status and on the page; the server keeps running.
//
// Example:
//   RN_ASSIGN_OR_RETURN(auto server, ReviewServer::Create("site.db", {.port = 8080}));
//   RN_ASSIGN_OR_RETURN(int port, server->Bind());
//   std::printf("%s\n", server->url().c_str());
//   RN_RETURN_IF_ERROR(server->Serve());  // until Stop() from another thread
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>

#include "reasonnavi/core/result.hpp"

namespace reasonnavi::review {

struct ReviewServerConfig {
  std::string bind_address = "127.0.0.1";               // Loopback unless allow_remote.
  int port = 8080;                                      // 0 picks a free port (see Bind()).
  bool allow_remote = false;                            // Required for a non-loopback bind_address.
  std::string access_token;                             // Required (>= 16 chars) when allow_remote.
  std::size_t max_body_bytes = std::size_t{64} * 1024;  // Larger request bodies answer 413.
  // Connections served at once, each by its own thread; one more is answered 503 and closed.
  int max_connections = 64;
  // A request whose client sends nothing for this long is dropped (also the write timeout).
  int read_timeout_s = 5;
  // A connection still open this long after it was accepted is closed, however slowly its
  // client sends (slowloris); idle keep-alive connections close after min(read_timeout_s, 2).
  int connection_timeout_s = 30;
};

// kInvalidArgument naming the field: port outside 0..65535, a non-loopback address without
// allow_remote, allow_remote without a token of >= 16 characters, a body limit outside
// 1 KiB..16 MiB, max_connections outside 1..1024, read_timeout_s outside 1..300,
// connection_timeout_s outside read_timeout_s..3600.
Status Validate(const ReviewServerConfig& config);

class ReviewServer {
 public:
  // Checks the config and that `bundle` names an existing file. The bundle is opened per
  // request, so a bundle that is corrupt or read-only does not fail here (it is reported by
  // the API and the page). kInvalidArgument (config), kNotFound (no such file).
  static Result<std::unique_ptr<ReviewServer>> Create(const std::filesystem::path& bundle,
                                                      const ReviewServerConfig& config);
  ~ReviewServer();
  ReviewServer(const ReviewServer&) = delete;
  ReviewServer& operator=(const ReviewServer&) = delete;

  // Binds the listening socket; returns the port (the chosen one when config.port == 0).
  // kUnavailable when the address or port cannot be bound; a port in use (by another review
  // server, say) is refused, never shared, and the message names it.
  Result<int> Bind();

  // Serves until Stop(); call after Bind(). Blocks the calling thread. kFailedPrecondition if
  // not bound.
  Status Serve();

  // Makes Serve() return after in-flight requests finish. Thread-safe; idempotent. Not
  // async-signal-safe: call it from a normal thread (e.g. one that sigwait()s for SIGINT).
  void Stop();

  // "http://127.0.0.1:8080/" for the bound address and port (valid after Bind()).
  std::string url() const;

  // The CSRF token that state-changing requests must send (random per process; 64 hex).
  const std::string& csrf_token() const;

 private:
  struct Impl;
  explicit ReviewServer(std::unique_ptr<Impl> impl);
  static void ConfigureConnections(Impl& impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace reasonnavi::review
