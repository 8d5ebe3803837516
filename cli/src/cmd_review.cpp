// `reasonnavi review site.db [--port 8080]`: serves the map annotation review page on
// 127.0.0.1 until Ctrl-C (SIGINT) or SIGTERM, which stop it cleanly after in-flight requests.
#include <pthread.h>
#include <signal.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "cli_common.hpp"
#include "commands.hpp"
#include "reasonnavi/review/server.hpp"

namespace reasonnavi::cli {
namespace {

struct ReviewOptions {
  std::string bundle;
  review::ReviewServerConfig server;
};

int RunReview(const ReviewOptions& options) {
  // Block SIGINT/SIGTERM in every thread (the HTTP workers inherit the mask), then wait for
  // them in one thread that stops the server: no work happens inside a signal handler.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  auto server = review::ReviewServer::Create(options.bundle, options.server);
  if (!server) return ReportError(server.error());
  auto port = (*server)->Bind();
  if (!port) return ReportError(port.error());

  std::thread waiter([&signals, &server] {
    int received = 0;
    sigwait(&signals, &received);
    (*server)->Stop();
  });
  std::printf("%s\n", (*server)->url().c_str());
  std::fflush(stdout);
  std::fprintf(stderr, "reasonnavi review: serving %s (Ctrl-C stops)\n", options.bundle.c_str());
  const Status served = (*server)->Serve();
  // If Serve() ended by itself, wake the waiter with a signal of our own.
  // The waiter sigwait()s for SIGTERM, so this wakes it; nothing is terminated.
  pthread_kill(waiter.native_handle(), SIGTERM);  // NOLINT(bugprone-bad-signal-to-kill-thread)
  waiter.join();
  std::fprintf(stderr, "reasonnavi review: stopped\n");
  if (!served) return ReportError(served.error());
  return kExitOk;
}

}  // namespace

Command AddReviewCommand(CLI::App& app) {
  auto options = std::make_shared<ReviewOptions>();
  CLI::App* sub = app.add_subcommand(
      "review", "Serve the map annotation review page for a site bundle (127.0.0.1)");
  sub->add_option("bundle", options->bundle, "Site bundle (site.db)")->required();
  sub->add_option("--port", options->server.port, "TCP port; 0 picks a free one")
      ->default_val(options->server.port);
  sub->add_option("--bind", options->server.bind_address,
                  "Address to listen on; non-loopback needs --allow-remote and --access-token")
      ->default_val(options->server.bind_address);
  sub->add_flag("--allow-remote", options->server.allow_remote,
                "Allow a non-loopback --bind (requires --access-token)");
  sub->add_option("--access-token", options->server.access_token,
                  "Token required on every request (>= 16 chars); open the page with ?token=");
  sub->add_option("--max-body-bytes", options->server.max_body_bytes,
                  "Largest accepted request body [bytes]")
      ->default_val(options->server.max_body_bytes);
  sub->add_option("--max-connections", options->server.max_connections,
                  "Connections served at once; one more is answered 503")
      ->default_val(options->server.max_connections);
  sub->add_option("--read-timeout", options->server.read_timeout_s,
                  "Drop a client that sends nothing for this long [s]")
      ->default_val(options->server.read_timeout_s);
  sub->add_option("--connection-timeout", options->server.connection_timeout_s,
                  "Close any connection open this long, however slowly it sends [s]")
      ->default_val(options->server.connection_timeout_s);
  return Command{.app = sub, .run = [options] { return RunReview(*options); }};
}

}  // namespace reasonnavi::cli
