// The review server: cpp-httplib with a small security layer (Host check, access token, CSRF
// token, JSON-only bodies with a size limit) in front of ReviewApi and the embedded page.
#include "reasonnavi/review/server.hpp"

#include <httplib.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "connection_queue.hpp"
#include "reasonnavi/core/text.hpp"
#include "review_api.hpp"
#include "web_assets.hpp"

namespace reasonnavi::review {
namespace {

using internal::ApiResponse;
using internal::JsonError;

bool IsLoopback(std::string_view address) {
  return address == "127.0.0.1" || address == "localhost" || address == "::1" ||
         address.starts_with("127.");
}

// 32 random bytes from the OS as 64 lower-case hex digits.
std::string RandomHex32() {
  std::array<unsigned char, 32> bytes{};
  bool filled = false;
  if (std::FILE* f = std::fopen("/dev/urandom", "rb"); f != nullptr) {
    filled = std::fread(bytes.data(), 1, bytes.size(), f) == bytes.size();
    std::fclose(f);
  }
  if (!filled) {
    std::random_device device;
    for (auto& b : bytes) b = static_cast<unsigned char>(device());
  }
  return ToHex(bytes);
}

// Compares without an early exit, so that the time does not reveal a prefix of the secret.
bool ConstantTimeEquals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff = static_cast<unsigned char>(
        diff | (static_cast<unsigned char>(a[i]) ^ static_cast<unsigned char>(b[i])));
  }
  return diff == 0;
}

// A path id: decimal digits only, 1..18 of them (fits int64). nullopt otherwise.
std::optional<std::int64_t> ParseId(std::string_view text) {
  if (text.empty() || text.size() > 18) return std::nullopt;
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || value < 0) return std::nullopt;
  return value;
}

std::string CookieValue(const httplib::Request& req, std::string_view name) {
  const std::string cookies = req.get_header_value("Cookie");
  std::string_view rest = cookies;
  while (!rest.empty()) {
    const std::size_t semi = rest.find(';');
    std::string_view part = rest.substr(0, semi);
    while (!part.empty() && part.front() == ' ') part.remove_prefix(1);
    if (part.size() > name.size() && part.substr(0, name.size()) == name &&
        part[name.size()] == '=') {
      return std::string(part.substr(name.size() + 1));
    }
    if (semi == std::string_view::npos) break;
    rest.remove_prefix(semi + 1);
  }
  return {};
}

void Send(httplib::Response& res, const ApiResponse& api) {
  res.status = api.status;
  res.set_content(api.body, api.content_type.c_str());
}

// The id in match group `group` of a route's pattern, or nullopt if it is not one.
std::optional<std::int64_t> IdAt(const httplib::Request& req, std::size_t group) {
  return ParseId(std::string_view(req.matches[static_cast<int>(group)].str()));
}

void BadId(httplib::Response& res, std::string_view what, const std::string& text) {
  Send(res, JsonError(400, "invalid_argument",
                      std::string(what) + " id '" + text + "' is not a non-negative integer"));
}

// The request body as one JSON object, or nullopt after sending a 400.
std::optional<nlohmann::json> ParseBody(const httplib::Request& req, httplib::Response& res) {
  nlohmann::json body = nlohmann::json::parse(req.body, nullptr, /*allow_exceptions=*/false);
  if (body.is_discarded()) {
    Send(res, JsonError(400, "invalid_argument", "request body is not valid JSON"));
    return std::nullopt;
  }
  if (!body.is_object()) {
    Send(res, JsonError(400, "invalid_argument", "request body must be a JSON object"));
    return std::nullopt;
  }
  return body;
}

// A JSON error body for statuses httplib produces itself (no route, body too large, ...).
void SendErrorBody(const httplib::Request& req, httplib::Response& res) {
  if (!res.body.empty()) return;
  std::string message;
  switch (res.status) {
    case 404:
      message = "no such path: " + req.path;
      break;
    case 413:
      message = "request body is larger than the limit";
      break;
    case 400:
      message = "malformed request";
      break;
    default:
      message = "HTTP status " + std::to_string(res.status);
      break;
  }
  const ApiResponse api = JsonError(res.status,
                                    res.status == 404   ? "not_found"
                                    : res.status == 413 ? "resource_exhausted"
                                                        : "invalid_argument",
                                    message);
  res.set_content(api.body, api.content_type.c_str());
}

}  // namespace

Status Validate(const ReviewServerConfig& config) {
  if (config.port < 0 || config.port > 65535) {
    return MakeError(ErrorCode::kInvalidArgument, "review: port ", config.port,
                     " is outside 0..65535");
  }
  if (config.bind_address.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "review: bind_address is empty");
  }
  if (!IsLoopback(config.bind_address) && !config.allow_remote) {
    return MakeError(ErrorCode::kInvalidArgument, "review: bind address '", config.bind_address,
                     "' is not loopback; pass --allow-remote with --access-token to serve it");
  }
  if (config.allow_remote && config.access_token.size() < 16) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "review: allow_remote needs an access_token of at least 16 characters (got ",
                     config.access_token.size(), ")");
  }
  if (config.max_body_bytes < 1024 || config.max_body_bytes > std::size_t{16} * 1024 * 1024) {
    return MakeError(ErrorCode::kInvalidArgument, "review: max_body_bytes ", config.max_body_bytes,
                     " is outside 1024..16777216");
  }
  if (config.max_connections < 1 || config.max_connections > 1024) {
    return MakeError(ErrorCode::kInvalidArgument, "review: max_connections ",
                     config.max_connections, " is outside 1..1024");
  }
  if (config.read_timeout_s < 1 || config.read_timeout_s > 300) {
    return MakeError(ErrorCode::kInvalidArgument, "review: read_timeout_s ", config.read_timeout_s,
                     " is outside 1..300");
  }
  if (config.connection_timeout_s < config.read_timeout_s || config.connection_timeout_s > 3600) {
    return MakeError(ErrorCode::kInvalidArgument, "review: connection_timeout_s ",
                     config.connection_timeout_s, " is outside read_timeout_s (",
                     config.read_timeout_s, ")..3600");
  }
  return OkStatus();
}

struct ReviewServer::Impl {
  ReviewServerConfig config;
  std::filesystem::path bundle;
  std::string csrf_token = RandomHex32();
  internal::ReviewApi api;
  httplib::Server server;
  int port = -1;
  int listen_socket = -1;  // Seen by the socket options callback; owned by `server`.
  std::mutex stop_mutex;
  bool stopped = false;

  Impl(std::filesystem::path bundle_path, ReviewServerConfig cfg)
      : config(std::move(cfg)), bundle(bundle_path), api(std::move(bundle_path)) {}

  bool HostAllowed(const httplib::Request& req) const {
    if (config.allow_remote) return true;  // The access token protects remote use.
    const std::string host = req.get_header_value("Host");
    const std::string suffix = ":" + std::to_string(port);
    for (const char* name : {"127.0.0.1", "localhost", "[::1]"}) {
      if (host == std::string(name) + suffix) return true;
    }
    return host == config.bind_address + suffix;
  }

  // Returns true when the request was answered (rejected) here.
  bool RejectBeforeRouting(const httplib::Request& req, httplib::Response& res) {
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Referrer-Policy", "no-referrer");
    res.set_header("X-Frame-Options", "DENY");
    res.set_header("Cache-Control", "no-store");
    if (!HostAllowed(req)) {
      Send(res, JsonError(403, "permission_denied",
                          "Host header '" + req.get_header_value("Host") +
                              "' does not name this server"));
      return true;
    }
    if (!config.access_token.empty()) {
      std::string presented;
      const std::string auth = req.get_header_value("Authorization");
      if (auth.starts_with("Bearer ")) presented = auth.substr(7);
      if (presented.empty()) presented = CookieValue(req, "rn_access");
      if (presented.empty() && req.has_param("token")) presented = req.get_param_value("token");
      if (!ConstantTimeEquals(presented, config.access_token)) {
        Send(res, JsonError(401, "unauthenticated", "missing or wrong access token"));
        return true;
      }
      if (req.has_param("token")) {
        res.set_header("Set-Cookie",
                       "rn_access=" + config.access_token + "; HttpOnly; SameSite=Strict; Path=/");
      }
    }
    if (req.has_header("Transfer-Encoding")) {
      // The body would be read without the Content-Length check that enforces max_body_bytes.
      Send(res, JsonError(411, "invalid_argument",
                          "Transfer-Encoding '" + req.get_header_value("Transfer-Encoding") +
                              "' is not accepted; send the body with a Content-Length"));
      res.set_header("Connection", "close");
      return true;
    }
    const bool changes_state = req.method != "GET" && req.method != "HEAD";
    if (changes_state) {
      if (req.method != "POST") {
        Send(res, JsonError(405, "invalid_argument", "method " + req.method + " is not allowed"));
        return true;
      }
      const std::string token = req.get_header_value("X-CSRF-Token");
      if (token.empty()) {
        Send(res, JsonError(403, "permission_denied", "missing X-CSRF-Token header"));
        return true;
      }
      if (!ConstantTimeEquals(token, csrf_token)) {
        Send(res, JsonError(403, "permission_denied", "wrong X-CSRF-Token"));
        return true;
      }
      const std::string type = req.get_header_value("Content-Type");
      if (!type.starts_with("application/json")) {
        Send(res, JsonError(415, "invalid_argument",
                            "Content-Type must be application/json (got '" + type + "')"));
        return true;
      }
    }
    return false;
  }

  void Routes() {
    InstallHandlers();
    StaticRoutes();
    ReadRoutes();
    EditRoutes();
  }

  // Before routing: the Host/Origin/CSRF checks; after: JSON bodies for errors and exceptions.
  void InstallHandlers() {
    server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      return RejectBeforeRouting(req, res) ? httplib::Server::HandlerResponse::Handled
                                           : httplib::Server::HandlerResponse::Unhandled;
    });
    server.set_error_handler(SendErrorBody);
    server.set_exception_handler(
        [](const httplib::Request&, httplib::Response& res, const std::exception_ptr&) {
          Send(res, JsonError(500, "internal", "unexpected exception while handling the request"));
        });
  }

  // Static page: exact lookups in the embedded table; anything else is a JSON 404.
  void StaticRoutes() {
    server.Get(R"(/(index\.html|app\.js|app\.css|favicon\.svg)?)", [](const httplib::Request& req,
                                                                      httplib::Response& res) {
      const internal::WebAsset* asset = internal::FindWebAsset(req.path);
      if (asset == nullptr) {
        Send(res, JsonError(404, "not_found", "no such file: " + req.path));
        return;
      }
      res.set_header("Content-Security-Policy",
                     "default-src 'self'; img-src 'self' data: blob:; "
                     "object-src 'none'; base-uri 'none'; frame-ancestors 'none'");
      res.set_content(reinterpret_cast<const char*>(asset->data), asset->size, asset->mime_type);
    });
  }

  // GET /api/maps/{map}<suffix>, answered by `view` with the parsed map id.
  void MapView(const std::string& suffix, ApiResponse (internal::ReviewApi::*view)(std::int64_t)) {
    server.Get(R"(/api/maps/([^/]+))" + suffix,
               [this, view](const httplib::Request& req, httplib::Response& res) {
                 const auto map = IdAt(req, 1);
                 if (!map) return BadId(res, "map", req.matches[1].str());
                 Send(res, (api.*view)(*map));
               });
  }

  // Every id segment matches [^/]+ so that a malformed id gets a clear 400, not a 404.
  void ReadRoutes() {
    server.Get("/api/session", [this](const httplib::Request&, httplib::Response& res) {
      Send(res, internal::JsonOk({{"csrf_token", csrf_token}}));
    });
    server.Get("/api/status", [this](const httplib::Request&, httplib::Response& res) {
      Send(res, api.GetStatus());
    });
    server.Get("/api/maps", [this](const httplib::Request&, httplib::Response& res) {
      Send(res, api.ListMaps());
    });
    MapView("", &internal::ReviewApi::GetMap);
    MapView(R"(/plan\.png)", &internal::ReviewApi::GetPlanPng);
    server.Get(R"(/api/maps/([^/]+)/renders/([^/]+)\.png)",
               [this](const httplib::Request& req, httplib::Response& res) {
                 const auto map = IdAt(req, 1);
                 if (!map) return BadId(res, "map", req.matches[1].str());
                 const auto index = IdAt(req, 2);
                 if (!index) return BadId(res, "render", req.matches[2].str());
                 Send(res, api.GetRenderPng(*map, *index));
               });
    MapView("/goals", &internal::ReviewApi::GetGoals);
    MapView("/audit", &internal::ReviewApi::GetAudit);
    server.Get(R"(/api/images/([^/]+)\.png)",
               [this](const httplib::Request& req, httplib::Response& res) {
                 Send(res, api.GetImage(req.matches[1].str()));
               });
  }

  // State-changing routes: the pre-routing handler has checked the CSRF token and the
  // Content-Type; here the body must be one JSON object.
  void EditRoutes() {
    DecisionEdit("verdict", &internal::ReviewApi::PostVerdict);
    DecisionEdit("override", &internal::ReviewApi::PostOverride);
    server.Post(R"(/api/maps/([^/]+)/rooms/([^/]+))",
                [this](const httplib::Request& req, httplib::Response& res) {
                  const auto map = IdAt(req, 1);
                  if (!map) return BadId(res, "map", req.matches[1].str());
                  const auto room = IdAt(req, 2);
                  if (!room) return BadId(res, "room", req.matches[2].str());
                  const auto body = ParseBody(req, res);
                  if (!body) return;
                  Send(res, api.PostRoomEdit(*map, *room, *body));
                });
    server.Post(R"(/api/maps/([^/]+)/merge)",
                [this](const httplib::Request& req, httplib::Response& res) {
                  const auto map = IdAt(req, 1);
                  if (!map) return BadId(res, "map", req.matches[1].str());
                  const auto body = ParseBody(req, res);
                  if (!body) return;
                  Send(res, api.PostMerge(*map, *body));
                });
    server.Post("/api/notes", [this](const httplib::Request& req, httplib::Response& res) {
      const auto body = ParseBody(req, res);
      if (!body) return;
      Send(res, api.PostNote(*body));
    });
  }

  // POST /api/decisions/{id}/<action> with a JSON object body, answered by `edit`.
  void DecisionEdit(const std::string& action,
                    ApiResponse (internal::ReviewApi::*edit)(std::int64_t, const nlohmann::json&)) {
    server.Post(R"(/api/decisions/([^/]+)/)" + action,
                [this, edit](const httplib::Request& req, httplib::Response& res) {
                  const auto id = IdAt(req, 1);
                  if (!id) return BadId(res, "decision", req.matches[1].str());
                  const auto body = ParseBody(req, res);
                  if (!body) return;
                  Send(res, (api.*edit)(*id, *body));
                });
  }
};

ReviewServer::ReviewServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ReviewServer::~ReviewServer() { Stop(); }

Result<std::unique_ptr<ReviewServer>> ReviewServer::Create(const std::filesystem::path& bundle,
                                                           const ReviewServerConfig& config) {
  RN_RETURN_IF_ERROR(Validate(config));
  std::error_code ec;
  if (!std::filesystem::is_regular_file(bundle, ec)) {
    return MakeError(ErrorCode::kNotFound, "review: bundle '", bundle.string(),
                     "' does not exist or is not a file");
  }
  auto impl = std::make_unique<Impl>(bundle, config);
  ConfigureConnections(*impl);
  impl->Routes();
  return std::unique_ptr<ReviewServer>(new ReviewServer(std::move(impl)));
}

namespace {

// httplib's TaskQueue over ConnectionQueue (which knows no cpp-httplib type).
class TaskQueueAdapter : public httplib::TaskQueue {
 public:
  TaskQueueAdapter(int port, internal::ConnectionLimits limits) : queue_(port, limits) {}
  void enqueue(std::function<void()> fn) override { queue_.Enqueue(std::move(fn)); }
  void shutdown() override { queue_.Shutdown(); }

 private:
  internal::ConnectionQueue queue_;
};

// Only SO_REUSEADDR (a restart may bind while old connections sit in TIME_WAIT); cpp-httplib's
// default also sets SO_REUSEPORT, with which a second server bound the same port and the
// kernel split the connections between the two.
void ListeningSocketOptions(int socket) {
  int yes = 1;
  (void)::setsockopt(socket, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
}

// cpp-httplib 0.11 listens with a backlog of 5 (CPPHTTPLIB_LISTEN_BACKLOG, fixed when the
// library was built). The page opens a connection per request; with 20 tabs or clients the
// queue overflowed, the kernel dropped the handshake's last ACK, and a client whose request was
// retransmitted later than the keep-alive wait (2 s) was closed unanswered ("Read" error on the
// client). listen() on a listening socket only changes its backlog.
constexpr int kListenBacklog = 256;

}  // namespace

void ReviewServer::ConfigureConnections(Impl& impl) {
  const ReviewServerConfig& config = impl.config;
  impl.server.set_payload_max_length(config.max_body_bytes);
  impl.server.set_socket_options([owner = &impl](int socket) {
    ListeningSocketOptions(socket);
    owner->listen_socket = socket;
  });
  impl.server.set_read_timeout(config.read_timeout_s, 0);
  impl.server.set_write_timeout(config.read_timeout_s, 0);
  impl.server.set_keep_alive_timeout(std::min(config.read_timeout_s, 2));
  const internal::ConnectionLimits limits{
      .max_connections = static_cast<std::size_t>(config.max_connections),
      .connection_deadline = std::chrono::seconds(config.connection_timeout_s)};
  Impl* owner = &impl;
  impl.server.new_task_queue = [owner, limits] {
    return new TaskQueueAdapter(owner->port, limits);
  };
}

Result<int> ReviewServer::Bind() {
  const std::string& host = impl_->config.bind_address;
  const std::string bind_host = host == "localhost" ? "127.0.0.1" : host;
  if (impl_->config.port == 0) {
    impl_->port = impl_->server.bind_to_any_port(bind_host);
  } else {
    impl_->port =
        impl_->server.bind_to_port(bind_host, impl_->config.port) ? impl_->config.port : -1;
  }
  if (impl_->port >= 0 && impl_->listen_socket >= 0) {
    (void)::listen(impl_->listen_socket, kListenBacklog);
  }
  if (impl_->port < 0) {
    const int saved = errno;
    if (saved == EADDRINUSE) {
      return MakeError(ErrorCode::kUnavailable, "review: port ", impl_->config.port, " on ", host,
                       " is already in use (another `reasonnavi review`?); stop it or pass "
                       "another --port (0 picks a free one)");
    }
    return MakeError(ErrorCode::kUnavailable, "review: cannot listen on ", host, ":",
                     impl_->config.port, " (", std::strerror(saved), ")");
  }
  return impl_->port;
}

Status ReviewServer::Serve() {
  if (impl_->port < 0) {
    return MakeError(ErrorCode::kFailedPrecondition, "review: Serve() called before Bind()");
  }
  {
    std::lock_guard lock(impl_->stop_mutex);
    if (impl_->stopped) return OkStatus();
  }
  impl_->server.listen_after_bind();
  return OkStatus();
}

void ReviewServer::Stop() {
  std::lock_guard lock(impl_->stop_mutex);
  impl_->stopped = true;
  impl_->server.stop();
}

std::string ReviewServer::url() const {
  const std::string& host = impl_->config.bind_address;
  const std::string shown = host.find(':') != std::string::npos ? "[" + host + "]" : host;
  return "http://" + shown + ":" + std::to_string(impl_->port) + "/";
}

const std::string& ReviewServer::csrf_token() const { return impl_->csrf_token; }

}  // namespace reasonnavi::review
