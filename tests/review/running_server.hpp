// A review server on a free loopback port, served by a background thread and stopped when the
// object goes; shared by the review tests.
#pragma once

#include <gtest/gtest.h>
#include <httplib.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <thread>
#include <utility>

#include "fixture_bundle.hpp"
#include "reasonnavi/review/server.hpp"
#include "test_data.hpp"

namespace reasonnavi::testing {

class RunningServer {
 public:
  explicit RunningServer(const std::filesystem::path& bundle,
                         review::ReviewServerConfig config = {}) {
    config.port = 0;
    auto created = review::ReviewServer::Create(bundle, config);
    EXPECT_TRUE(created) << (created ? "" : created.error().message);
    server_ = std::move(created).value();
    auto port = server_->Bind();
    EXPECT_TRUE(port);
    port_ = *port;
    thread_ = std::thread([this] { (void)server_->Serve(); });
    // Waits until the server answers (not an assertion: a test fails on its own requests).
    httplib::Client probe("127.0.0.1", port_);
    for (int i = 0; i < 200 && !probe.Get("/api/session"); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  ~RunningServer() {
    server_->Stop();
    thread_.join();
  }
  RunningServer(const RunningServer&) = delete;
  RunningServer& operator=(const RunningServer&) = delete;

  httplib::Client Client() const {
    httplib::Client client("127.0.0.1", port_);
    client.set_read_timeout(20, 0);
    return client;
  }
  httplib::Headers Csrf() const { return {{"X-CSRF-Token", server_->csrf_token()}}; }
  int port() const { return port_; }
  review::ReviewServer& server() { return *server_; }

 private:
  std::unique_ptr<review::ReviewServer> server_;
  int port_ = 0;
  std::thread thread_;
};

// A test with a fresh fixture bundle of `Floors` maps at bundle_ in its own scratch directory.
template <int Floors>
class FixtureBundleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ScratchDir("bundle");
    bundle_ = dir_ / "site.db";
    ASSERT_TRUE(WriteFixtureBundle(bundle_, Floors));
  }
  std::filesystem::path dir_;
  std::filesystem::path bundle_;
};

}  // namespace reasonnavi::testing
