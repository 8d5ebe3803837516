// Tests of the review server over real HTTP on 127.0.0.1: the security layer (Host, CSRF,
// body limit, content type, static paths), input validation, the read-only and corrupt bundle
// reports, the edits and their audit trail, and concurrent edits from several clients.
#include "reasonnavi/review/server.hpp"

#include <gtest/gtest.h>
#include <httplib.h>
#include <sys/stat.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "fixture_bundle.hpp"
#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/cache/decision_store.hpp"
#include "reasonnavi/core/hash.hpp"
#include "reasonnavi/preprocess/image_io.hpp"
#include "running_server.hpp"
#include "test_data.hpp"

namespace reasonnavi::review {
namespace {

using nlohmann::json;

TEST(ReviewServerConfig, ValidateAcceptsDefaults) { EXPECT_TRUE(Validate(ReviewServerConfig{})); }

TEST(ReviewServerConfig, ValidateRejectsRemoteBindWithoutFlagAndToken) {
  ReviewServerConfig config{.bind_address = "0.0.0.0"};
  Status status = Validate(config);
  ASSERT_FALSE(status);
  EXPECT_EQ(status.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(status.error().message.find("--allow-remote"), std::string::npos);
  config.allow_remote = true;
  status = Validate(config);
  ASSERT_FALSE(status);
  EXPECT_NE(status.error().message.find("access_token"), std::string::npos);
  config.access_token = "0123456789abcdef";
  EXPECT_TRUE(Validate(config));
}

TEST(ReviewServerConfig, ValidateRejectsBadPortBodyLimitAndThreads) {
  EXPECT_FALSE(Validate(ReviewServerConfig{.port = 70000}));
  EXPECT_FALSE(Validate(ReviewServerConfig{.port = -1}));
  EXPECT_FALSE(Validate(ReviewServerConfig{.max_body_bytes = 10}));
  EXPECT_FALSE(Validate(ReviewServerConfig{.max_connections = 0}));
  EXPECT_FALSE(Validate(ReviewServerConfig{.read_timeout_s = 0}));
  EXPECT_FALSE(Validate(ReviewServerConfig{.read_timeout_s = 10, .connection_timeout_s = 5}));
}

TEST(ReviewServer, CreateRejectsMissingBundle) {
  auto server = ReviewServer::Create("/nonexistent/site.db", {});
  ASSERT_FALSE(server);
  EXPECT_EQ(server.error().code, ErrorCode::kNotFound);
  EXPECT_NE(server.error().message.find("/nonexistent/site.db"), std::string::npos);
}

using testing::RunningServer;

json Body(const httplib::Result& result) { return json::parse(result->body, nullptr, false); }

using ReviewServerTest = testing::FixtureBundleTest<2>;

TEST_F(ReviewServerTest, ServesTheEmbeddedPageAndNothingFromDisk) {
  RunningServer server(bundle_);
  auto client = server.Client();
  auto index = client.Get("/");
  ASSERT_TRUE(index);
  EXPECT_EQ(index->status, 200);
  EXPECT_NE(index->body.find("<canvas id=\"map\""), std::string::npos);
  EXPECT_EQ(index->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(index->get_header_value("Content-Security-Policy").find("default-src 'self'"),
            std::string::npos);
  auto js = client.Get("/app.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->status, 200);
  EXPECT_NE(js->body.find("textContent"), std::string::npos);
  EXPECT_EQ(js->body.find("innerHTML"), std::string::npos);
  for (const char* path : {"/../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/app.js/../x",
                           "/web/app.js", "/index.html%00", "/CMakeLists.txt"}) {
    auto r = client.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 404) << path;
    EXPECT_EQ(r->body.find("root:"), std::string::npos);
  }
}

TEST_F(ReviewServerTest, RejectsStateChangesWithoutTheCsrfToken) {
  RunningServer server(bundle_);
  auto client = server.Client();
  auto r = client.Post("/api/maps/1/rooms/1", R"({"name":"x"})", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  EXPECT_NE(Body(r)["error"]["message"].get<std::string>().find("X-CSRF-Token"), std::string::npos);
  r = client.Post("/api/maps/1/rooms/1", {{"X-CSRF-Token", std::string(64, 'a')}},
                  R"({"name":"x"})", "application/json");
  EXPECT_EQ(r->status, 403);
  r = client.Post("/api/maps/1/rooms/1", server.Csrf(), "name=x", "text/plain");
  EXPECT_EQ(r->status, 415);
  r = client.Put("/api/maps/1/rooms/1", server.Csrf(), R"({"name":"x"})", "application/json");
  EXPECT_EQ(r->status, 405);
  // Nothing was renamed.
  auto map = client.Get("/api/maps/1");
  EXPECT_EQ(Body(map)["rooms"][1]["name"], "Bedroom");
}

TEST_F(ReviewServerTest, RejectsAForeignHostHeader) {
  RunningServer server(bundle_);
  auto client = server.Client();
  auto r =
      client.Get("/api/status", {{"Host", "attacker.example:" + std::to_string(server.port())}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
}

TEST_F(ReviewServerTest, RejectsOversizedAndMalformedBodiesAndBadIds) {
  RunningServer server(bundle_);
  auto client = server.Client();
  const std::string big = R"({"name":")" + std::string(std::size_t{100} * 1024, 'x') + R"("})";
  auto r = client.Post("/api/maps/1/rooms/1", server.Csrf(), big, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  r = client.Post("/api/maps/1/rooms/1", server.Csrf(), R"({"name": )", "application/json");
  EXPECT_EQ(r->status, 400);
  r = client.Post("/api/maps/1/rooms/1", server.Csrf(), R"(["name"])", "application/json");
  EXPECT_EQ(r->status, 400);
  r = client.Post("/api/maps/1/rooms/1", server.Csrf(), R"({"name": 5})", "application/json");
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(Body(r)["error"]["message"].get<std::string>().find("name"), std::string::npos);
  r = client.Post("/api/maps/1/rooms/1", server.Csrf(), R"({})", "application/json");
  EXPECT_EQ(r->status, 400);
  r = client.Post("/api/maps/1/rooms/1", server.Csrf(), R"({"nmae": "x"})", "application/json");
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(Body(r)["error"]["message"].get<std::string>().find("nmae"), std::string::npos);
  r = client.Get("/api/maps/x1");
  EXPECT_EQ(r->status, 400);
  r = client.Get("/api/maps/99999999999999999999");
  EXPECT_EQ(r->status, 400);
  r = client.Get("/api/maps/77");
  EXPECT_EQ(r->status, 404);
  r = client.Post("/api/maps/1/rooms/4", server.Csrf(), R"({"name":"x"})", "application/json");
  EXPECT_EQ(r->status, 404);
  r = client.Post("/api/decisions/abc/verdict", server.Csrf(), R"({"verdict":"approve"})",
                  "application/json");
  EXPECT_EQ(r->status, 400);
  r = client.Post("/api/decisions/424242/verdict", server.Csrf(), R"({"verdict":"approve"})",
                  "application/json");
  EXPECT_EQ(r->status, 404);
  r = client.Post("/api/decisions/1/override", server.Csrf(), R"({"node": 100000})",
                  "application/json");
  EXPECT_EQ(r->status, 400);
  r = client.Post("/api/maps/1/merge", server.Csrf(), R"({"keep": 1, "absorb": 1})",
                  "application/json");
  EXPECT_EQ(r->status, 400);
  r = client.Post("/api/notes", server.Csrf(), R"({"map": 1, "target": "room", "id": 1})",
                  "application/json");
  EXPECT_EQ(r->status, 400);
  r = client.Post("/api/notes", server.Csrf(),
                  R"({"map": 1, "target": "planet", "id": 1, "text": "x"})", "application/json");
  EXPECT_EQ(r->status, 400);
}

TEST_F(ReviewServerTest, RenameIsStoredWithAnAuditRow) {
  RunningServer server(bundle_);
  auto client = server.Client();
  auto r = client.Post("/api/maps/1/rooms/1", server.Csrf(),
                       R"({"name":"Master bedroom","type":"bedroom"})", "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  auto map = Body(client.Get("/api/maps/1"));
  EXPECT_EQ(map["rooms"][1]["name"], "Master bedroom");
  auto audit = Body(client.Get("/api/maps/1/audit"))["audit"];
  ASSERT_FALSE(audit.empty());
  bool found = false;
  for (const auto& row : audit) {
    if (row["what"] == "room.name" && row["target"] == "room:1") {
      EXPECT_EQ(row["old_value"], "Bedroom");
      EXPECT_EQ(row["new_value"], "Master bedroom");
      EXPECT_FALSE(row["when"].get<std::string>().empty());
      found = true;
    }
  }
  EXPECT_TRUE(found) << audit.dump();
}

TEST_F(ReviewServerTest, GoalsShowTheirKindAndWhatTheyAreLookedUpBy) {
  Image view{.width = 4, .height = 4, .channels = 3};
  view.pixels.assign(view.size_bytes(), 90);
  const Result<EncodedImage> png = preprocess::EncodePng(view);
  ASSERT_TRUE(png);
  const EncodedImage& image = *png;
  {
    auto bundle = cache::Bundle::Open(bundle_, cache::OpenMode::kReadWrite);
    ASSERT_TRUE(bundle);
    ASSERT_TRUE(cache::GoalStore(*bundle).PutGoal(
        {.map = MapId{1}, .kind = GoalKind::kImage, .text = "chair", .image = image}));
  }
  RunningServer server(bundle_);
  auto client = server.Client();
  const auto response = client.Get("/api/maps/1/goals");
  ASSERT_TRUE(response);
  ASSERT_EQ(response->status, 200) << response->body;
  const json body = Body(response);
  std::map<std::string, int> kinds;
  json img;
  for (const json& g : body["goals"]) {
    const std::string kind = g["kind"].get<std::string>();
    ++kinds[kind];
    if (kind == "object") {
      EXPECT_EQ(g["category"], g["text"]);  // Found by its category.
    }
    if (kind == "text") {  // Found by its description; it names no category of its own.
      EXPECT_EQ(g["category"], "");
      EXPECT_TRUE(g["image_sha256"].is_null());
    }
    if (kind == "image") img = g;
  }
  EXPECT_GE(kinds["object"], 1);
  EXPECT_GE(kinds["text"], 1);
  ASSERT_EQ(kinds["image"], 1);
  EXPECT_EQ(img["category"], "chair");  // Only a hint: the image is the goal.
  const std::string sha = Sha256Hex(std::span<const std::uint8_t>(image));
  EXPECT_EQ(img["image_sha256"], sha);
  EXPECT_EQ(img["image_url"], "/api/images/" + sha + ".png");
}

TEST_F(ReviewServerTest, OverrideTakesPrecedenceInTheWaypointLookup) {
  RunningServer server(bundle_);
  auto client = server.Client();
  auto goals = Body(client.Get("/api/maps/1/goals"))["goals"];
  ASSERT_FALSE(goals.empty());
  const json decision = goals[0]["decisions"][0];
  const std::int64_t other_node = decision["node"].get<std::int64_t>() == 0 ? 1 : 0;
  auto r = client.Post("/api/decisions/" + std::to_string(decision["id"].get<int>()) + "/override",
                       server.Csrf(), json({{"node", other_node}, {"note", "closer"}}).dump(),
                       "application/json");
  ASSERT_EQ(r->status, 200) << r->body;
  // The bundle itself answers with the override (what the executor and `decisions` use).
  auto bundle = cache::Bundle::Open(bundle_, cache::OpenMode::kReadOnly);
  ASSERT_TRUE(bundle);
  cache::DecisionLog store(*bundle);
  auto waypoint = store.WaypointLookup(MapId{1}, GoalId{goals[0]["id"].get<std::int64_t>()});
  ASSERT_TRUE(waypoint) << waypoint.error().message;
  EXPECT_EQ(waypoint->node.value, other_node);
  EXPECT_EQ(waypoint->source, cache::WaypointSource::kOverride);
}

TEST_F(ReviewServerTest, ConcurrentEditsFromManyClientsAllLandAndKeepTheBundleIntact) {
  RunningServer server(bundle_);
  constexpr int kClients = 4;
  constexpr int kEdits = 15;
  std::atomic<int> ok{0};
  std::vector<std::thread> clients;
  clients.reserve(kClients);
  for (int c = 0; c < kClients; ++c) {
    clients.emplace_back([&, c] {
      auto client = server.Client();
      for (int i = 0; i < kEdits; ++i) {
        std::string name = "c";  // Appends, not operator+: g++ 12 -Wrestrict false positive.
        name.append(std::to_string(c)).append("-").append(std::to_string(i));
        const std::string body = json({{"name", name}}).dump();
        auto r = client.Post("/api/maps/2/rooms/" + std::to_string(i % 4), server.Csrf(), body,
                             "application/json");
        if (r && r->status == 200) ++ok;
      }
    });
  }
  for (auto& t : clients) t.join();
  EXPECT_EQ(ok.load(), kClients * kEdits);
  auto bundle = cache::Bundle::Open(bundle_, cache::OpenMode::kReadOnly);
  ASSERT_TRUE(bundle);
  EXPECT_TRUE(bundle->IntegrityCheck());
  auto audit = Body(server.Client().Get("/api/maps/2/audit"))["audit"];
  int renames = 0;
  for (const auto& row : audit) renames += row["what"] == "room.name" ? 1 : 0;
  EXPECT_EQ(renames, kClients * kEdits);
}

TEST_F(ReviewServerTest, ReadOnlyBundleIsReportedAndRefusesEdits) {
  ASSERT_EQ(::chmod(bundle_.c_str(), 0444), 0);
  {
    RunningServer server(bundle_);
    auto client = server.Client();
    auto status = Body(client.Get("/api/status"));
    EXPECT_EQ(status["state"], "read_only");
    EXPECT_EQ(status["writable"], false);
    auto maps = client.Get("/api/maps");
    EXPECT_EQ(maps->status, 200);
    auto r =
        client.Post("/api/maps/1/rooms/1", server.Csrf(), R"({"name":"x"})", "application/json");
    EXPECT_EQ(r->status, 403);
    EXPECT_NE(Body(r)["error"]["message"].get<std::string>().find("read-only"), std::string::npos);
  }
  ASSERT_EQ(::chmod(bundle_.c_str(), 0644), 0);
}

TEST_F(ReviewServerTest, CorruptBundleIsReportedNotCrashedOn) {
  const auto corrupt = dir_ / "corrupt.db";
  {
    std::ofstream out(corrupt, std::ios::binary);
    out << "SQLite format 3" << '\0' << std::string(4000, 'x');
  }
  RunningServer server(corrupt);
  auto client = server.Client();
  auto status = Body(client.Get("/api/status"));
  EXPECT_EQ(status["state"], "corrupt");
  EXPECT_FALSE(status["message"].get<std::string>().empty());
  auto maps = client.Get("/api/maps");
  ASSERT_TRUE(maps);
  EXPECT_EQ(maps->status, 500);
  EXPECT_TRUE(Body(maps).contains("error"));
  auto page = client.Get("/");
  EXPECT_EQ(page->status, 200);
}

TEST_F(ReviewServerTest, RemoteModeRequiresTheAccessToken) {
  ReviewServerConfig config{.allow_remote = true, .access_token = "secret-token-0123456789"};
  RunningServer server(bundle_, config);
  auto client = server.Client();
  EXPECT_EQ(client.Get("/api/maps")->status, 401);
  EXPECT_EQ(client.Get("/api/maps", {{"Authorization", "Bearer wrong"}})->status, 401);
  EXPECT_EQ(client.Get("/api/maps", {{"Authorization", "Bearer secret-token-0123456789"}})->status,
            200);
  auto first = client.Get("/?token=secret-token-0123456789");
  EXPECT_EQ(first->status, 200);
  EXPECT_NE(first->get_header_value("Set-Cookie").find("HttpOnly"), std::string::npos);
  EXPECT_EQ(client.Get("/api/maps", {{"Cookie", "rn_access=secret-token-0123456789"}})->status,
            200);
}

}  // namespace
}  // namespace reasonnavi::review
