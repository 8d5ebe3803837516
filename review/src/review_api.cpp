// ReviewApi: JSON views of a site bundle and the review edits, over cache's Bundle and
// goal, call, decision and review stores. Every input is validated here with a message that
// names the field.
#include "review_api.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <regex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/cache/decision_store.hpp"
#include "reasonnavi/core/hash.hpp"
#include "reasonnavi/preprocess/render.hpp"
#include "reasonnavi/preprocess/room_merge.hpp"

namespace reasonnavi::review::internal {
namespace {

using nlohmann::json;

int HttpStatusFor(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument:
      return 400;
    case ErrorCode::kNotFound:
      return 404;
    case ErrorCode::kFailedPrecondition:
      return 409;
    case ErrorCode::kPermissionDenied:
      return 403;
    case ErrorCode::kUnavailable:
      return 503;
    case ErrorCode::kResourceExhausted:
      return 413;
    case ErrorCode::kDataLoss:
      return 500;
    case ErrorCode::kDeadlineExceeded:
      return 504;
    case ErrorCode::kInternal:
      return 500;
  }
  return 500;
}

ApiResponse FromError(const Error& error) {
  return JsonError(HttpStatusFor(error.code), ErrorCodeName(error.code), error.message);
}

// Read-only by policy when the file has no write bit (even for root, who could write it) or
// the process may not write the file or its directory (WAL needs the directory).
bool WritableOnDisk(const std::filesystem::path& path, std::string* why) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    *why = "cannot stat the bundle file";
    return false;
  }
  if ((info.st_mode & (S_IWUSR | S_IWGRP | S_IWOTH)) == 0) {
    *why = "the bundle file has no write permission";
    return false;
  }
  if (::access(path.c_str(), W_OK) != 0) {
    *why = "this process may not write the bundle file";
    return false;
  }
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
  if (::access(dir.c_str(), W_OK) != 0) {
    *why = "this process may not write the bundle's directory";
    return false;
  }
  return true;
}

json PointJson(Point2 p) { return json::array({p.x, p.y}); }

json RingJson(const Polygon2& polygon) {
  json ring = json::array();
  for (const Point2& p : polygon.vertices) ring.push_back(PointJson(p));
  return ring;
}

json AffineJson(const Affine2& a) {
  return json::array({a.m00, a.m01, a.m02, a.m10, a.m11, a.m12});
}

std::string_view RenderKindName(RenderKind kind) {
  switch (kind) {
    case RenderKind::kRoomsOverview:
      return "rooms_overview";
    case RenderKind::kRoomCrop:
      return "room_crop";
    case RenderKind::kRoomNodes:
      return "room_nodes";
  }
  return "unknown";
}

json IdOrNull(std::int64_t value) { return value >= 0 ? json(value) : json(nullptr); }

json MapJson(const SiteMap& site, std::int64_t map) {
  json rooms = json::array();
  for (const Room& room : site.rooms) {
    json holes = json::array();
    for (const Polygon2& hole : room.polygon.holes) holes.push_back(RingJson(hole));
    rooms.push_back({{"id", room.id.value},
                     {"number", room.number},
                     {"name", room.name},
                     {"type", room.type},
                     {"area_m2", room.area_m2},
                     {"label_point", json::array({room.label_point.x, room.label_point.y})},
                     {"outer", RingJson(room.polygon.outer)},
                     {"holes", holes},
                     {"merged_into", nullptr}});
  }
  json adjacency = json::array();
  for (const RoomAdjacency& edge : site.adjacency) {
    json doors = json::array();
    for (const Segment2& d : edge.doors) doors.push_back(json::array({d.a.x, d.a.y, d.b.x, d.b.y}));
    adjacency.push_back({{"a", edge.a.value},
                         {"b", edge.b.value},
                         {"shared_boundary_m", edge.shared_boundary_m},
                         {"doors", doors}});
  }
  json nodes = json::array();
  for (const NavNode& node : site.nodes) {
    nodes.push_back({{"id", node.id.value},
                     {"number", node.number},
                     {"x", node.position.x},
                     {"y", node.position.y},
                     {"room", IdOrNull(node.room.value)}});
  }
  json renders = json::array();
  for (std::size_t i = 0; i < site.renders.size(); ++i) {
    const Render& r = site.renders[i];
    renders.push_back(
        {{"index", i},
         {"kind", RenderKindName(r.kind)},
         {"room", IdOrNull(r.room.value)},
         {"width", r.width},
         {"height", r.height},
         {"url", "/api/maps/" + std::to_string(map) + "/renders/" + std::to_string(i) + ".png"}});
  }
  const GridFrame& f = site.plan.grid.frame;
  const Affine2& m = site.plan.plan_pixel_to_world;
  return {{"id", map},
          {"name", site.name},
          {"frame",
           {{"rows", f.rows},
            {"cols", f.cols},
            {"resolution_m", f.resolution_m},
            {"origin", {{"x", f.origin.x}, {"y", f.origin.y}}}}},
          {"plan", {{"pixel_to_world", AffineJson(m)}}},
          {"rooms", rooms},
          {"adjacency", adjacency},
          {"nodes", nodes},
          {"renders", renders}};
}

}  // namespace

ApiResponse JsonError(int status, std::string_view code, std::string_view message) {
  json body = {{"error", {{"code", code}, {"message", message}}}};
  return ApiResponse{.status = status,
                     .body = body.dump(-1, ' ', false, json::error_handler_t::replace)};
}

ApiResponse JsonOk(const json& body, int status) {
  return ApiResponse{.status = status,
                     .body = body.dump(-1, ' ', false, json::error_handler_t::replace)};
}

ReviewApi::ReviewApi(std::filesystem::path bundle) : bundle_(std::move(bundle)) {}

ApiResponse ReviewApi::GetStatus() {
  json status = {{"bundle", bundle_.string()}, {"writable", false}, {"message", ""}};
  auto bundle = cache::Bundle::Open(bundle_, cache::OpenMode::kReadOnly);
  if (!bundle) {
    const bool corrupt = bundle.error().code == ErrorCode::kDataLoss ||
                         bundle.error().code == ErrorCode::kFailedPrecondition;
    status["state"] = corrupt ? "corrupt" : "unreadable";
    status["message"] = bundle.error().message;
    return JsonOk(status);
  }
  if (Status integrity = bundle->IntegrityCheck(); !integrity) {
    status["state"] = "corrupt";
    status["message"] = integrity.error().message;
    return JsonOk(status);
  }
  auto version = bundle->SchemaVersion();
  status["schema_version"] = version ? json(*version) : json(nullptr);
  std::string why;
  if (!WritableOnDisk(bundle_, &why)) {
    status["state"] = "read_only";
    status["message"] = why;
    return JsonOk(status);
  }
  auto writable = cache::Bundle::Open(bundle_, cache::OpenMode::kReadWrite);
  if (!writable || writable->read_only()) {
    status["state"] = "read_only";
    status["message"] = writable ? "SQLite opened the bundle read-only" : writable.error().message;
    return JsonOk(status);
  }
  status["state"] = "ok";
  status["writable"] = true;
  return JsonOk(status);
}

ApiResponse ReviewApi::ListMaps() {
  auto bundle = cache::Bundle::Open(bundle_, cache::OpenMode::kReadOnly);
  if (!bundle) return FromError(bundle.error());
  auto maps = bundle->ListMaps();
  if (!maps) return FromError(maps.error());
  json out = json::array();
  for (const cache::MapSummary& m : *maps) {
    out.push_back({{"id", m.id.value},
                   {"name", m.name},
                   {"rooms", m.rooms},
                   {"nodes", m.nodes},
                   {"rows", m.frame.rows},
                   {"cols", m.frame.cols},
                   {"resolution_m", m.frame.resolution_m},
                   {"source", m.provenance.source_path}});
  }
  return JsonOk({{"maps", out}});
}

Result<std::shared_ptr<const SiteMap>> ReviewApi::LoadMap(std::int64_t map) {
  auto bundle = cache::Bundle::Open(bundle_, cache::OpenMode::kReadOnly);
  if (!bundle) return std::move(bundle).error();
  RN_ASSIGN_OR_RETURN(cache::MapSummary summary, bundle->GetMapSummary(MapId{map}));
  // Review edits change rooms and nodes without changing the content hash: the latest audit
  // row is part of the key.
  cache::ReviewEdits review(*bundle);
  RN_ASSIGN_OR_RETURN(std::vector<cache::AuditEntry> audit, review.ListAudit(MapId{map}));
  const std::string key =
      summary.content_sha256 + ":" + std::to_string(audit.empty() ? -1 : audit.back().id);
  {
    std::lock_guard lock(map_cache_mutex_);
    auto it = map_cache_.find(map);
    if (it != map_cache_.end() && it->second.content_sha256 == key) return it->second.map;
  }
  RN_ASSIGN_OR_RETURN(SiteMap site, bundle->GetMap(MapId{map}));
  auto shared = std::make_shared<const SiteMap>(std::move(site));
  std::lock_guard lock(map_cache_mutex_);
  map_cache_[map] = CachedMap{.content_sha256 = key, .map = shared};
  for (const Render& render : shared->renders) {
    const std::string sha = Sha256Hex(render.png);
    images_[sha] = render.png;
    switch (render.kind) {
      case RenderKind::kRoomsOverview:
        image_labels_[sha] = "numbered room map";
        break;
      case RenderKind::kRoomCrop:
        image_labels_[sha] = "room " + std::to_string(render.room.value + 1) + " crop";
        break;
      case RenderKind::kRoomNodes:
        image_labels_[sha] = "room " + std::to_string(render.room.value + 1) + " nodes";
        break;
    }
  }
  return shared;
}

ApiResponse ReviewApi::GetPlanPng(std::int64_t map) {
  auto site = LoadMap(map);
  if (!site) return FromError(site.error());
  const EncodedImage& png = (*site)->plan.plan_png;
  return ApiResponse{
      .status = 200, .body = std::string(png.begin(), png.end()), .content_type = "image/png"};
}

ApiResponse ReviewApi::GetRenderPng(std::int64_t map, std::int64_t index) {
  auto site = LoadMap(map);
  if (!site) return FromError(site.error());
  const auto& renders = (*site)->renders;
  if (index < 0 || index >= static_cast<std::int64_t>(renders.size())) {
    return JsonError(404, "not_found",
                     "map " + std::to_string(map) + " has no render " + std::to_string(index) +
                         " (it has " + std::to_string(renders.size()) + ")");
  }
  const EncodedImage& png = renders[static_cast<std::size_t>(index)].png;
  return ApiResponse{
      .status = 200, .body = std::string(png.begin(), png.end()), .content_type = "image/png"};
}

ApiResponse ReviewApi::GetMap(std::int64_t map) {
  auto site = LoadMap(map);
  if (!site) return FromError(site.error());
  json out = MapJson(**site, map);
  auto bundle = cache::Bundle::Open(bundle_, cache::OpenMode::kReadOnly);
  if (!bundle) return FromError(bundle.error());
  cache::ReviewEdits review(*bundle);
  for (auto& room : out["rooms"]) {
    auto merged = review.MergedInto(MapId{map}, RoomId{room["id"].get<std::int64_t>()});
    if (!merged) return FromError(merged.error());
    room["merged_into"] = *merged ? json((*merged)->value) : json(nullptr);
  }
  return JsonOk(out);
}

namespace {

// ---- body validation: every failure names the field ----

Status CheckKeys(const json& body, std::initializer_list<std::string_view> allowed) {
  for (const auto& [key, value] : body.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string names;
      for (std::string_view a : allowed) names += (names.empty() ? "" : ", ") + std::string(a);
      return MakeError(ErrorCode::kInvalidArgument, "unknown field '", key, "' (allowed: ", names,
                       ")");
    }
  }
  return OkStatus();
}

// nullopt if absent; an error if present and not a string within [min_len, max_len] bytes.
Result<std::optional<std::string>> OptionalString(const json& body, const char* key,
                                                  std::size_t min_len, std::size_t max_len) {
  if (!body.contains(key)) return std::optional<std::string>();
  const json& value = body.at(key);
  if (!value.is_string()) {
    return MakeError(ErrorCode::kInvalidArgument, "field '", key, "' must be a string (got ",
                     value.type_name(), ")");
  }
  std::string text = value.get<std::string>();
  if (text.size() < min_len || text.size() > max_len) {
    return MakeError(ErrorCode::kInvalidArgument, "field '", key, "' must be ", min_len, "..",
                     max_len, " bytes long (got ", text.size(), ")");
  }
  return std::optional<std::string>(std::move(text));
}

Result<std::string> RequiredString(const json& body, const char* key, std::size_t min_len,
                                   std::size_t max_len) {
  RN_ASSIGN_OR_RETURN(std::optional<std::string> text, OptionalString(body, key, min_len, max_len));
  if (!text) return MakeError(ErrorCode::kInvalidArgument, "missing field '", key, "'");
  return *std::move(text);
}

Result<std::int64_t> RequiredId(const json& body, const char* key) {
  if (!body.contains(key))
    return MakeError(ErrorCode::kInvalidArgument, "missing field '", key, "'");
  const json& value = body.at(key);
  if (!value.is_number_integer() || value.get<std::int64_t>() < 0) {
    return MakeError(ErrorCode::kInvalidArgument, "field '", key,
                     "' must be a non-negative integer id (got ", value.dump(), ")");
  }
  return value.get<std::int64_t>();
}

constexpr std::size_t kMaxNameBytes = 200;
constexpr std::size_t kMaxNoteBytes = 4000;

// ---- decisions: stage answers, ensemble candidates, images ----

// The last "<keyword> N" on the last non-empty line of an answer, e.g. "Room 3" -> 3.
std::optional<int> LastLineNumber(const std::string& text, const std::string& keyword) {
  std::size_t end = text.find_last_not_of(" \t\r\n");
  if (end == std::string::npos) return std::nullopt;
  std::size_t begin = text.rfind('\n', end);
  begin = begin == std::string::npos ? 0 : begin + 1;
  const std::string line = text.substr(begin, end - begin + 1);
  const std::regex pattern("\\b" + keyword + "\\W{0,3}(\\d+)", std::regex::icase);
  std::smatch match;
  std::optional<int> found;
  for (auto it = std::sregex_iterator(line.begin(), line.end(), pattern);
       it != std::sregex_iterator(); ++it) {
    found = std::stoi((*it)[1].str());
  }
  return found;
}

std::vector<std::string> ImageShas(const std::string& request_json) {
  static const std::regex kSha("sha256:([0-9a-f]{64})");
  std::vector<std::string> out;
  for (auto it = std::sregex_iterator(request_json.begin(), request_json.end(), kSha);
       it != std::sregex_iterator(); ++it) {
    const std::string sha = (*it)[1].str();
    if (std::find(out.begin(), out.end(), sha) == out.end()) out.push_back(sha);
  }
  return out;
}

struct Candidate {
  std::string model;
  std::optional<RoomId> room;
  std::optional<NodeId> node;
};

const NavNode* NodeByRoomNumber(const SiteMap& site, RoomId room, int number) {
  for (const NavNode& node : site.nodes) {
    if (node.room == room && node.number == number) return &node;
  }
  return nullptr;
}

const Render* FindRender(const SiteMap& site, RenderKind kind, RoomId room) {
  for (const Render& r : site.renders) {
    if (r.kind == kind && (kind == RenderKind::kRoomsOverview || r.room == room)) return &r;
  }
  return nullptr;
}

std::string ImageLabel(const std::string& sha, const std::map<std::string, std::string>& labels) {
  if (auto it = labels.find(sha); it != labels.end()) return it->second;
  return "image (not stored in the bundle)";
}

// The call-level JSON of one decision, and what its calls tell: the ensemble candidates (from
// the reasoners' stage answers) and the judge's images and answer.
struct DecisionCalls {
  json calls = json::array();
  std::vector<Candidate> candidates;
  std::vector<std::string> judge_images;
  std::string judge_answer;
};

// A failed call's error text; a call that ended without an error message shows its outcome.
std::string CallErrorText(const cache::CallRecord& call) {
  if (call.ok() || !call.error.empty()) return call.error;
  return std::string(cache::CallOutcomeName(call.outcome));
}

json CallJson(const cache::CallRecord& call, const std::string& role, const std::string& stage,
              const std::vector<std::string>& shas) {
  json images = json::array();
  for (const std::string& sha : shas) {
    images.push_back({{"sha256", sha}, {"url", "/api/images/" + sha + ".png"}});
  }
  return {{"id", call.id.value},
          {"role", role},
          {"stage", stage},
          {"provider", call.provider},
          {"model_requested", call.model_requested},
          {"model_reported", call.model_reported},
          {"http_status", call.http_status},
          {"latency_ms", call.latency_ms},
          {"tokens_in", call.tokens_in},
          {"tokens_out", call.tokens_out},
          {"finish_reason", cache::FinishReasonName(call.finish)},
          {"request_id", call.request_id},
          {"error", CallErrorText(call)},
          {"response_text", call.text},
          {"images", images}};
}

// A reasoner's stage answer ("Room 3", "Node 2") moves its candidate (one per model, in order).
void NoteCandidate(const SiteMap& site, const std::string& model, std::optional<int> room_no,
                   std::optional<int> node_no, std::vector<Candidate>& candidates) {
  if (candidates.empty() || candidates.back().model != model) {
    candidates.push_back(Candidate{.model = model});
  }
  Candidate& c = candidates.back();
  if (room_no && *room_no >= 1 && *room_no <= static_cast<int>(site.rooms.size())) {
    c.room = RoomId{*room_no - 1};
  }
  if (node_no && c.room) {
    if (const NavNode* n = NodeByRoomNumber(site, *c.room, *node_no)) c.node = n->id;
  }
}

Result<DecisionCalls> ReadDecisionCalls(const cache::CallLog& log, const cache::Decision& d,
                                        const SiteMap& site) {
  DecisionCalls out;
  for (const cache::DecisionCallLink& link : d.calls) {
    RN_ASSIGN_OR_RETURN(cache::CallRecord call, log.GetCall(link.call));
    const std::optional<int> room_no = LastLineNumber(call.text, "room");
    const std::optional<int> node_no = LastLineNumber(call.text, "node");
    const std::string stage = link.role == "judge" ? "judge"
                              : node_no            ? "node"
                              : room_no            ? "room"
                                                   : "call";
    if (link.role.starts_with("reasoner:")) {
      NoteCandidate(site, link.role.substr(9), room_no, node_no, out.candidates);
    }
    const std::vector<std::string> shas = ImageShas(call.request_json);
    if (link.role == "judge") {
      out.judge_images = shas;
      out.judge_answer = call.text;
    }
    out.calls.push_back(CallJson(call, link.role, stage, shas));
  }
  return out;
}

// Ensemble: the first two reasoners are BLUE and RED, as in the discriminator's crops. The
// marked crops the judge saw are regenerated into `generated` (labelled in `labels`).
json CandidatesJson(const std::vector<Candidate>& candidates, const SiteMap& site,
                    std::map<std::string, std::string>& labels,
                    std::map<std::string, std::vector<std::uint8_t>>& generated) {
  json out = json::array();
  if (candidates.size() < 2) return out;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const Candidate& c = candidates[i];
    const std::string color = i == 0 ? "blue" : i == 1 ? "red" : "other";
    json cj = {{"color", color},
               {"model", c.model},
               {"room", c.room ? json(c.room->value) : json(nullptr)},
               {"node", c.node ? json(c.node->value) : json(nullptr)},
               {"node_number", nullptr}};
    if (c.node) {
      const NavNode& n = site.nodes[static_cast<std::size_t>(c.node->value)];
      cj["node_number"] = n.number;
      cj["x"] = n.position.x;
      cj["y"] = n.position.y;
      // Regenerate the marked crop the judge saw; keep it if it is byte-identical.
      if (i < 2 && c.room) {
        if (const Render* crop = FindRender(site, RenderKind::kRoomCrop, *c.room)) {
          auto marked = preprocess::MarkCandidate(
              *crop, n.position,
              i == 0 ? preprocess::MarkerColor::kBlue : preprocess::MarkerColor::kRed);
          if (marked) {
            const std::string sha = Sha256Hex(*marked);
            labels[sha] = i == 0 ? "BLUE candidate crop" : "RED candidate crop";
            generated[sha] = *std::move(marked);
          }
        }
      }
    }
    out.push_back(cj);
  }
  return out;
}

json JudgeJson(const cache::Decision& d, const DecisionCalls& calls) {
  if (!d.judge.empty() || !calls.judge_answer.empty()) {
    const std::optional<int> choice = LastLineNumber(calls.judge_answer, "model");
    return {{"model", d.judge},
            {"choice", !choice        ? "—"
                       : *choice == 1 ? "BLUE (model 1)"
                       : *choice == 2 ? "RED (model 2)"
                                      : "model " + std::to_string(*choice)},
            {"answer", calls.judge_answer}};
  }
  if (calls.candidates.size() >= 2 && d.agreed) {
    return {{"model", ""}, {"choice", "skipped: the candidates agree"}, {"answer", ""}};
  }
  return nullptr;
}

// The goal's latest override, shown on the decision it names (or on the latest decision).
struct GoalOverride {
  std::optional<cache::NodeOverride> row;
  std::optional<std::int64_t> decision;
};

json ReviewJson(const cache::Decision& d, const GoalOverride& override_row) {
  const bool here = override_row.row && override_row.decision == d.id.value;
  json review = {{"verdict", d.verdict ? json(cache::VerdictName(*d.verdict)) : json(nullptr)},
                 {"override_node", nullptr},
                 {"note", here ? json(override_row.row->note) : json(nullptr)}};
  if (here && !override_row.row->stale) review["override_node"] = override_row.row->node.value;
  return review;
}

// The stored alternatives in the shape reasoning wrote them: nodes as {node, room, number,
// x, y}, rooms as {room}.
json AlternativesJson(const std::vector<cache::DecisionAlternative>& alternatives) {
  json out = json::array();
  for (const cache::DecisionAlternative& a : alternatives) {
    json entry = {{"room", IdOrNull(a.room.value)}};
    if (a.node.valid()) {
      entry["node"] = a.node.value;
      entry["number"] = a.number;
    }
    if (a.position) {
      entry["x"] = a.position->x;
      entry["y"] = a.position->y;
    }
    out.push_back(std::move(entry));
  }
  return out;
}

json DecisionJson(const cache::Decision& d, json calls, json candidates, json judge, json review,
                  const json& effective) {
  bool baseline = !d.reasoners.empty();
  for (const std::string& r : d.reasoners) baseline = baseline && r.starts_with("builtin:");
  return {{"id", d.id.value},
          {"strategy", d.strategy},
          {"reasoners", d.reasoners},
          {"judge_model", d.judge},
          {"baseline", baseline},
          {"room", IdOrNull(d.room.value)},
          {"node", IdOrNull(d.node.value)},
          {"x", d.position ? json(d.position->x) : json(nullptr)},
          {"y", d.position ? json(d.position->y) : json(nullptr)},
          {"agreed", d.agreed},
          {"status", d.status == cache::DecisionStatus::kOk ? "ok" : "failed"},
          {"error", d.error},
          {"reasoning", d.reasoning},
          {"alternatives", AlternativesJson(d.alternatives)},
          {"template_version", d.template_version},
          {"created", d.created_utc},
          {"stale", d.stale || d.needs_rereasoning},
          {"needs_rereasoning", d.needs_rereasoning},
          {"map_changed", d.stale},
          {"candidates", std::move(candidates)},
          {"judge", std::move(judge)},
          {"calls", std::move(calls)},
          {"review", std::move(review)},
          {"effective", effective}};
}

// The goal's fields without decisions; a goal image is added to `generated`.
json GoalHeadJson(const cache::Goal& goal, std::map<std::string, std::string>& labels,
                  std::map<std::string, std::vector<std::uint8_t>>& generated) {
  // What the cached lookup finds the goal by: an object goal's category, a text goal's
  // description, an image goal's image hash (its text is only a category hint).
  const bool image = goal.kind == GoalKind::kImage;
  json goal_json = {{"id", goal.id.value},
                    {"kind", GoalKindName(goal.kind)},
                    {"text", goal.text},
                    {"category", image || goal.kind == GoalKind::kObject ? goal.text : ""},
                    {"image_sha256", image ? json(goal.image_sha256) : json(nullptr)},
                    {"image_url", nullptr},
                    {"created", goal.created_utc}};
  if (!goal.image.empty()) {
    generated[goal.image_sha256] = goal.image;
    labels[goal.image_sha256] = "goal image";
    goal_json["image_url"] = "/api/images/" + goal.image_sha256 + ".png";
  }
  return goal_json;
}

json EffectiveJson(const Result<cache::Waypoint>& waypoint) {
  if (!waypoint) return nullptr;
  return {{"source", cache::WaypointSourceName(waypoint->source)},
          {"node", IdOrNull(waypoint->node.value)},
          {"x", waypoint->position.x},
          {"y", waypoint->position.y}};
}

}  // namespace

void ReviewApi::LabelImages(json& calls, const std::map<std::string, std::string>& labels) {
  for (auto& call : calls) {
    for (auto& image : call["images"]) {
      const std::string sha = image["sha256"].get<std::string>();
      std::lock_guard lock(map_cache_mutex_);
      image["label"] =
          labels.contains(sha) ? ImageLabel(sha, labels) : ImageLabel(sha, image_labels_);
    }
  }
}

Result<json> ReviewApi::GoalJson(cache::Bundle& bundle, const SiteMap& site, std::int64_t map,
                                 const cache::Goal& goal, GoalImages& images) {
  cache::DecisionLog decision_log(bundle);
  cache::ReviewEdits review(bundle);
  cache::CallLog call_log(bundle);
  RN_ASSIGN_OR_RETURN(std::vector<cache::Decision> decisions,
                      decision_log.DecisionsForGoal(goal.id));
  GoalOverride override_row;
  RN_ASSIGN_OR_RETURN(override_row.row, review.LatestOverride(goal.id));
  // An override names its decision; one that names none belongs to the latest decision.
  if (override_row.row && !decisions.empty()) {
    override_row.decision =
        override_row.row->decision ? override_row.row->decision->value : decisions.back().id.value;
  }
  const json effective = EffectiveJson(decision_log.WaypointLookup(MapId{map}, goal.id));
  json goal_json = GoalHeadJson(goal, images.labels, images.generated);
  json decisions_json = json::array();
  for (const cache::Decision& d : decisions) {
    RN_ASSIGN_OR_RETURN(DecisionCalls calls, ReadDecisionCalls(call_log, d, site));
    json candidates = CandidatesJson(calls.candidates, site, images.labels, images.generated);
    json judge = JudgeJson(d, calls);
    LabelImages(calls.calls, images.labels);
    decisions_json.push_back(DecisionJson(d, std::move(calls.calls), std::move(candidates),
                                          std::move(judge), ReviewJson(d, override_row),
                                          effective));
  }
  goal_json["decisions"] = decisions_json;
  return goal_json;
}

ApiResponse ReviewApi::GetGoals(std::int64_t map) {
  auto site_result = LoadMap(map);
  if (!site_result) return FromError(site_result.error());
  const SiteMap& site = **site_result;
  auto bundle = cache::Bundle::Open(bundle_, cache::OpenMode::kReadOnly);
  if (!bundle) return FromError(bundle.error());
  auto goals = cache::GoalStore(*bundle).ListGoals(MapId{map});
  if (!goals) return FromError(goals.error());
  GoalImages images;
  json out = json::array();
  for (const cache::Goal& goal : *goals) {
    auto goal_json = GoalJson(*bundle, site, map, goal, images);
    if (!goal_json) return FromError(goal_json.error());
    out.push_back(*std::move(goal_json));
  }
  {
    std::lock_guard lock(map_cache_mutex_);
    for (auto& [sha, bytes] : images.generated) images_[sha] = std::move(bytes);
  }
  return JsonOk({{"goals", out}});
}

ApiResponse ReviewApi::GetAudit(std::int64_t map) {
  auto bundle = cache::Bundle::Open(bundle_, cache::OpenMode::kReadOnly);
  if (!bundle) return FromError(bundle.error());
  if (auto summary = bundle->GetMapSummary(MapId{map}); !summary) return FromError(summary.error());
  cache::ReviewEdits review(*bundle);
  auto audit = review.ListAudit(MapId{map});
  if (!audit) return FromError(audit.error());
  json out = json::array();
  for (auto it = audit->rbegin(); it != audit->rend(); ++it) {
    out.push_back({{"id", it->id},
                   {"what", it->what},
                   {"target", it->target},
                   {"old_value", it->old_value},
                   {"new_value", it->new_value},
                   {"note", it->note},
                   {"when", it->created_utc}});
  }
  return JsonOk({{"audit", out}});
}

ApiResponse ReviewApi::GetImage(std::string_view sha256_hex) {
  const bool hex =
      sha256_hex.size() == 64 && std::all_of(sha256_hex.begin(), sha256_hex.end(), [](char c) {
        return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
      });
  if (!hex) {
    return JsonError(400, "invalid_argument",
                     "image id must be 64 lower-case hex digits (a SHA-256)");
  }
  std::lock_guard lock(map_cache_mutex_);
  auto it = images_.find(std::string(sha256_hex));
  if (it == images_.end()) {
    return JsonError(404, "not_found",
                     "no image with sha256 " + std::string(sha256_hex) +
                         " is known (open its map's goals first; images that were neither a "
                         "render nor a regenerated candidate crop are not stored)");
  }
  return ApiResponse{.status = 200,
                     .body = std::string(it->second.begin(), it->second.end()),
                     .content_type = "image/png"};
}

// ---- edits ----

Result<cache::Bundle> ReviewApi::OpenForEdit() {
  std::string why;
  if (!WritableOnDisk(bundle_, &why)) {
    return MakeError(ErrorCode::kPermissionDenied, "the bundle is read-only (", why,
                     "); edits are disabled");
  }
  RN_ASSIGN_OR_RETURN(cache::Bundle bundle,
                      cache::Bundle::Open(bundle_, cache::OpenMode::kReadWrite));
  if (bundle.read_only()) {
    return MakeError(ErrorCode::kPermissionDenied,
                     "the bundle is read-only (SQLite opened it read-only); edits are disabled");
  }
  return bundle;
}

ApiResponse ReviewApi::PostVerdict(std::int64_t decision, const json& body) {
  if (Status s = CheckKeys(body, {"verdict", "note"}); !s) return FromError(s.error());
  auto verdict = RequiredString(body, "verdict", 1, 16);
  if (!verdict) return FromError(verdict.error());
  if (*verdict != "approve" && *verdict != "reject") {
    return JsonError(
        400, "invalid_argument",
        "field 'verdict' must be \"approve\" or \"reject\" (got \"" + *verdict + "\")");
  }
  auto note = OptionalString(body, "note", 0, kMaxNoteBytes);
  if (!note) return FromError(note.error());
  std::lock_guard lock(edit_mutex_);
  auto bundle = OpenForEdit();
  if (!bundle) return FromError(bundle.error());
  cache::ReviewEdits review(*bundle);
  cache::DecisionLog decision_log(*bundle);
  if (auto d = decision_log.GetDecision(cache::DecisionId{decision}); !d)
    return FromError(d.error());
  Status set =
      review.SetVerdict(cache::DecisionId{decision},
                        *verdict == "approve" ? cache::Verdict::kApprove : cache::Verdict::kReject,
                        note->value_or(""));
  if (!set) return FromError(set.error());
  return JsonOk({{"ok", true}});
}

ApiResponse ReviewApi::PostOverride(std::int64_t decision, const json& body) {
  if (Status s = CheckKeys(body, {"node", "note"}); !s) return FromError(s.error());
  auto node = RequiredId(body, "node");
  if (!node) return FromError(node.error());
  auto note = OptionalString(body, "note", 0, kMaxNoteBytes);
  if (!note) return FromError(note.error());
  std::lock_guard lock(edit_mutex_);
  auto bundle = OpenForEdit();
  if (!bundle) return FromError(bundle.error());
  cache::ReviewEdits review(*bundle);
  cache::DecisionLog decision_log(*bundle);
  cache::GoalStore goals(*bundle);
  auto d = decision_log.GetDecision(cache::DecisionId{decision});
  if (!d) return FromError(d.error());
  auto goal = goals.GetGoal(d->goal);
  if (!goal) return FromError(goal.error());
  auto summary = bundle->GetMapSummary(goal->map);
  if (!summary) return FromError(summary.error());
  if (*node >= summary->nodes) {
    return JsonError(400, "invalid_argument",
                     "field 'node': node " + std::to_string(*node) + " is not on map '" +
                         summary->name + "' (it has nodes 0.." +
                         std::to_string(summary->nodes - 1) + ")");
  }
  auto result = review.OverrideNode(d->goal, NodeId{*node}, d->id, note->value_or(""));
  if (!result) return FromError(result.error());
  return JsonOk({{"ok", true},
                 {"node", result->node.value},
                 {"x", result->position.x},
                 {"y", result->position.y}});
}

ApiResponse ReviewApi::PostRoomEdit(std::int64_t map, std::int64_t room, const json& body) {
  if (Status s = CheckKeys(body, {"name", "type", "note"}); !s) return FromError(s.error());
  auto name = OptionalString(body, "name", 0, kMaxNameBytes);
  if (!name) return FromError(name.error());
  auto type = OptionalString(body, "type", 0, kMaxNameBytes);
  if (!type) return FromError(type.error());
  auto note = OptionalString(body, "note", 0, kMaxNoteBytes);
  if (!note) return FromError(note.error());
  if (!*name && !*type) {
    return JsonError(400, "invalid_argument", "give at least one of the fields 'name', 'type'");
  }
  std::lock_guard lock(edit_mutex_);
  auto bundle = OpenForEdit();
  if (!bundle) return FromError(bundle.error());
  auto summary = bundle->GetMapSummary(MapId{map});
  if (!summary) return FromError(summary.error());
  if (room >= summary->rooms) {
    return JsonError(404, "not_found",
                     "map '" + summary->name + "' has no room " + std::to_string(room) +
                         " (room ids 0.." + std::to_string(summary->rooms - 1) + ")");
  }
  cache::ReviewEdits review(*bundle);
  auto merged = review.MergedInto(MapId{map}, RoomId{room});
  if (!merged) return FromError(merged.error());
  if (*merged) {
    return JsonError(409, "failed_precondition",
                     "room " + std::to_string(room) + " was merged into room " +
                         std::to_string((*merged)->value) + "; edit that room instead");
  }
  if (*name) {
    Status s = review.RenameRoom(MapId{map}, RoomId{room}, **name, note->value_or(""));
    if (!s) return FromError(s.error());
  }
  if (*type) {
    Status s = review.SetRoomType(MapId{map}, RoomId{room}, **type, note->value_or(""));
    if (!s) return FromError(s.error());
  }
  return JsonOk({{"ok", true}});
}

ApiResponse ReviewApi::PostMerge(std::int64_t map, const json& body) {
  if (Status s = CheckKeys(body, {"keep", "absorb", "note"}); !s) return FromError(s.error());
  auto keep = RequiredId(body, "keep");
  if (!keep) return FromError(keep.error());
  auto absorb = RequiredId(body, "absorb");
  if (!absorb) return FromError(absorb.error());
  auto note = OptionalString(body, "note", 0, kMaxNoteBytes);
  if (!note) return FromError(note.error());
  if (*keep == *absorb) {
    return JsonError(400, "invalid_argument",
                     "fields 'keep' and 'absorb' name the same room " + std::to_string(*keep));
  }
  std::lock_guard lock(edit_mutex_);
  auto bundle = OpenForEdit();
  if (!bundle) return FromError(bundle.error());
  auto summary = bundle->GetMapSummary(MapId{map});
  if (!summary) return FromError(summary.error());
  for (std::int64_t room : {*keep, *absorb}) {
    if (room >= summary->rooms) {
      return JsonError(404, "not_found",
                       "map '" + summary->name + "' has no room " + std::to_string(room) +
                           " (room ids 0.." + std::to_string(summary->rooms - 1) + ")");
    }
  }
  cache::ReviewEdits review(*bundle);
  cache::DecisionLog decision_log(*bundle);
  for (std::int64_t room : {*keep, *absorb}) {
    auto merged = review.MergedInto(MapId{map}, RoomId{room});
    if (!merged) return FromError(merged.error());
    if (*merged) {
      return JsonError(409, "failed_precondition",
                       "room " + std::to_string(room) + " was already merged into room " +
                           std::to_string((*merged)->value));
    }
  }
  auto marked_before = decision_log.ListDecisions(MapId{map});
  if (!marked_before) return FromError(marked_before.error());
  const auto count_marked = [](const std::vector<cache::Decision>& decisions) {
    return std::count_if(decisions.begin(), decisions.end(),
                         [](const cache::Decision& d) { return d.needs_rereasoning; });
  };
  // The geometry on the map as stored now (earlier merges included), then the store keeps it.
  auto stored = bundle->GetMap(MapId{map});
  if (!stored) return FromError(stored.error());
  auto merged_site = preprocess::MergeRooms(*stored, RoomId{*keep}, RoomId{*absorb});
  if (!merged_site) return FromError(merged_site.error());
  auto moved = review.MergeRooms(MapId{map}, RoomId{*keep}, RoomId{*absorb}, *merged_site,
                                 note->value_or(""));
  if (!moved) return FromError(moved.error());
  auto marked_after = decision_log.ListDecisions(MapId{map});
  if (!marked_after) return FromError(marked_after.error());
  return JsonOk({{"ok", true},
                 {"nodes_reassigned", *moved},
                 {"decisions_marked", count_marked(*marked_after) - count_marked(*marked_before)}});
}

ApiResponse ReviewApi::PostNote(const json& body) {
  if (Status s = CheckKeys(body, {"map", "target", "id", "text"}); !s) {
    return FromError(s.error());
  }
  auto map = RequiredId(body, "map");
  if (!map) return FromError(map.error());
  auto target = RequiredString(body, "target", 1, 16);
  if (!target) return FromError(target.error());
  auto text = RequiredString(body, "text", 1, kMaxNoteBytes);
  if (!text) return FromError(text.error());
  if (text->find_first_not_of(" \t\r\n") == std::string::npos) {
    return JsonError(400, "invalid_argument", "field 'text' is blank");
  }
  if (*target != "map" && *target != "room" && *target != "goal" && *target != "decision") {
    return JsonError(400, "invalid_argument",
                     "field 'target' must be \"map\", \"room\", \"goal\" or \"decision\" (got \"" +
                         *target + "\")");
  }
  std::optional<std::int64_t> id;
  if (*target != "map" || body.contains("id")) {
    auto parsed = RequiredId(body, "id");
    if (!parsed) return FromError(parsed.error());
    id = *parsed;
  }
  std::lock_guard lock(edit_mutex_);
  auto bundle = OpenForEdit();
  if (!bundle) return FromError(bundle.error());
  auto summary = bundle->GetMapSummary(MapId{*map});
  if (!summary) return FromError(summary.error());
  cache::ReviewEdits review(*bundle);
  cache::DecisionLog decision_log(*bundle);
  cache::GoalStore goals(*bundle);
  std::string target_text = "map";
  if (*target == "room") {
    if (*id >= summary->rooms) {
      return JsonError(404, "not_found",
                       "map '" + summary->name + "' has no room " + std::to_string(*id));
    }
    target_text = "room:" + std::to_string(*id);
  } else if (*target == "goal") {
    auto goal = goals.GetGoal(GoalId{*id});
    if (!goal) return FromError(goal.error());
    if (goal->map.value != *map) {
      return JsonError(400, "invalid_argument",
                       "goal " + std::to_string(*id) + " is not on map " + std::to_string(*map));
    }
    target_text = "goal:" + std::to_string(*id);
  } else if (*target == "decision") {
    auto d = decision_log.GetDecision(cache::DecisionId{*id});
    if (!d) return FromError(d.error());
    auto goal = goals.GetGoal(d->goal);
    if (!goal) return FromError(goal.error());
    if (goal->map.value != *map) {
      return JsonError(
          400, "invalid_argument",
          "decision " + std::to_string(*id) + " is not on map " + std::to_string(*map));
    }
    target_text = "decision:" + std::to_string(*id);
  } else if (id && *id != *map) {
    return JsonError(400, "invalid_argument", "a map note's 'id' must equal 'map'");
  }
  auto note_id = review.AddNote(MapId{*map}, target_text, *text);
  if (!note_id) return FromError(note_id.error());
  return JsonOk({{"ok", true}, {"id", *note_id}});
}

}  // namespace reasonnavi::review::internal
