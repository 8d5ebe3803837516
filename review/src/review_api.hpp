// The review API over one site bundle, independent of HTTP: each call takes validated path
// parameters and a parsed JSON body and returns a status code with a JSON (or PNG) body.
// server.cpp routes requests here. Private to the review module.
//
// Concurrency: every call opens its own bundle connection (SQLite serialises writers and each
// edit is one transaction); edits are additionally serialised by a process-wide mutex so that
// two tabs' edits apply one after the other, each checked against the state it finds.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/cache/goal_store.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/site.hpp"

namespace reasonnavi::review::internal {

struct ApiResponse {
  int status = 200;
  std::string body;
  std::string content_type = "application/json";
};

// {"error": {"code": code, "message": message}} with the HTTP status.
ApiResponse JsonError(int status, std::string_view code, std::string_view message);
ApiResponse JsonOk(const nlohmann::json& body, int status = 200);

class ReviewApi {
 public:
  explicit ReviewApi(std::filesystem::path bundle);

  // GET /api/status: bundle path, readable/writable/corrupt state with a message.
  ApiResponse GetStatus();
  // GET /api/maps
  ApiResponse ListMaps();
  // GET /api/maps/{map}: frame, rooms (with review edits applied), adjacency, nodes, renders.
  ApiResponse GetMap(std::int64_t map);
  // GET /api/maps/{map}/plan.png
  ApiResponse GetPlanPng(std::int64_t map);
  // GET /api/maps/{map}/renders/{index}.png
  ApiResponse GetRenderPng(std::int64_t map, std::int64_t index);
  // GET /api/maps/{map}/goals: goals, their decisions, calls, verdicts and overrides.
  ApiResponse GetGoals(std::int64_t map);
  // GET /api/maps/{map}/audit
  ApiResponse GetAudit(std::int64_t map);
  // GET /api/images/{sha256}.png: an image that was sent to an MLLM, by its SHA-256.
  ApiResponse GetImage(std::string_view sha256_hex);

  // POST /api/decisions/{id}/verdict {"verdict": "approve"|"reject", "note"?}
  ApiResponse PostVerdict(std::int64_t decision, const nlohmann::json& body);
  // POST /api/decisions/{id}/override {"node": <node id>, "note"?}
  ApiResponse PostOverride(std::int64_t decision, const nlohmann::json& body);
  // POST /api/maps/{map}/rooms/{room} {"name"?, "type"?} (at least one)
  ApiResponse PostRoomEdit(std::int64_t map, std::int64_t room, const nlohmann::json& body);
  // POST /api/maps/{map}/merge {"keep": <room id>, "absorb": <room id>}
  ApiResponse PostMerge(std::int64_t map, const nlohmann::json& body);
  // POST /api/notes {"map", "target": "map"|"room"|"goal"|"decision", "id", "text"}
  ApiResponse PostNote(const nlohmann::json& body);

 private:
  // The stored map (renders, plan, polygons), cached per map id while its content hash is
  // unchanged; review edits are applied on top per request.
  Result<std::shared_ptr<const SiteMap>> LoadMap(std::int64_t map);
  // A read-write connection, or kPermissionDenied when the bundle is read-only.
  Result<cache::Bundle> OpenForEdit();

  // Images GetGoals makes or finds on its way (goal images, regenerated candidate crops), by
  // SHA-256 hex, with their labels; they join images_ at the end.
  struct GoalImages {
    std::map<std::string, std::string> labels;
    std::map<std::string, std::vector<std::uint8_t>> generated;
  };
  // One goal of GetGoals with its decisions, calls, candidates, judge and review state.
  Result<nlohmann::json> GoalJson(cache::Bundle& bundle, const SiteMap& site, std::int64_t map,
                                  const cache::Goal& goal, GoalImages& images);
  // Labels each call's images: `labels` first (made by this request), then image_labels_.
  void LabelImages(nlohmann::json& calls, const std::map<std::string, std::string>& labels);

  struct CachedMap {
    std::string content_sha256;
    std::shared_ptr<const SiteMap> map;
  };
  std::filesystem::path bundle_;
  std::mutex edit_mutex_;
  std::mutex map_cache_mutex_;
  std::map<std::int64_t, CachedMap> map_cache_;  // Guarded by map_cache_mutex_.
  // Images that were sent to MLLMs, by SHA-256 hex: renders, goal images, regenerated
  // BLUE/RED candidate crops. Guarded by map_cache_mutex_.
  std::map<std::string, std::vector<std::uint8_t>> images_;
  std::map<std::string, std::string> image_labels_;  // Render sha -> "room 3 crop" etc.
};

}  // namespace reasonnavi::review::internal
