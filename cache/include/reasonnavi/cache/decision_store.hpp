// reasonnavi/cache/decision_store.hpp
//
// The decision cache and the review trail inside a site bundle (issue 3 §8, issue 6 §2).
//
// - goals:     what was asked on a map (object category, free text, or an image by sha256).
// - calls:     every MLLM request/response, keyed by a cache key (a SHA-256 hex over canonical
//              JSON that the reasoning module computes). Secrets are scrubbed on the way in.
//              FindCall returns only calls recorded as ok: errors are never served from cache.
// - decisions: the outcome for a goal (room, node, world point, ranked alternatives), status
//              ok or failed (with error text), linked to the calls that produced it. A decision
//              and its links are one transaction, so kill -9 never leaves half a decision.
// - review:    verdicts (approve/reject), node overrides, room rename/type/merge, notes; every
//              edit writes an audit row in the same transaction.
// WaypointLookup answers for the executor: the human override first, then the latest approved
// decision, then the latest ok decision that was not rejected.
//
// Decisions remember the map's content hash (MapSummary::content_sha256) when recorded; after
// the map is re-preprocessed with other content they are stale and no longer served.
//
// Example:
//   RN_ASSIGN_OR_RETURN(Bundle bundle, Bundle::Open("site.db", OpenMode::kReadWrite));
//   DecisionStore store(bundle);
//   RN_ASSIGN_OR_RETURN(GoalId goal, store.PutGoal({.map = map, .kind = GoalKind::kObject,
//                                                   .text = "bed"}));
//   RN_ASSIGN_OR_RETURN(std::optional<CallRecord> hit, store.FindCall(key));
//   if (!hit) { /* call the MLLM, then */ store.RecordCall(call); }
//   RN_ASSIGN_OR_RETURN(DecisionId id, store.RecordDecision(decision, {{call_id, "room"}}));
//   RN_ASSIGN_OR_RETURN(Waypoint waypoint, store.WaypointLookup(map, goal));
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/ids.hpp"
#include "reasonnavi/core/image.hpp"
#include "reasonnavi/core/result.hpp"

namespace reasonnavi::cache {

struct CallTag {};
struct DecisionTag {};
using CallId = TypedId<CallTag>;          // Row id of a call in a bundle.
using DecisionId = TypedId<DecisionTag>;  // Row id of a decision in a bundle.

// Removes credentials from text that is about to be stored or logged: the values of
// Authorization, Proxy-Authorization, x-api-key, x-goog-api-key and api-key headers (as
// "Name: value" lines or JSON members, case-insensitive), of key=, api_key=, apikey= and
// access_token= URL query parameters, and every occurrence of each `known_secrets` entry of 4+
// characters. Replaced values read "[REDACTED]". Deterministic; never fails.
std::string RedactSecrets(std::string_view text,
                          const std::vector<std::string>& known_secrets = {});

enum class GoalKind { kObject, kText, kImage };
std::string_view GoalKindName(GoalKind kind);  // "object", "text", "image".

struct Goal {
  GoalId id;  // Set by the store.
  MapId map;
  GoalKind kind = GoalKind::kObject;
  std::string text;          // Category ("bed") or description; may be empty for image goals.
  std::string image_sha256;  // Image goals: hex SHA-256 of `image` (filled in if empty).
  EncodedImage image;        // Image goals: the goal image as sent.
  std::string created_utc;   // Set by the store (ISO 8601 UTC).

  bool operator==(const Goal&) const = default;
};

struct CallRecord {
  CallId id;              // Set by the store.
  std::string cache_key;  // Lower-case hex SHA-256 from the reasoning module.
  bool ok = false;        // A usable answer; only ok calls are served by FindCall.
  std::string provider;   // e.g. "openai", "gemini", "anthropic", "ollama", "builtin".
  std::string endpoint;   // URL (query secrets are removed).
  std::string model_requested;
  std::string model_reported;  // What the server said it ran.
  std::string request_json;    // The request body; RedactSecrets is applied again on store.
  std::string response_body;
  int http_status = 0;  // 0 when no HTTP response arrived.
  double latency_ms = 0.0;
  std::int64_t tokens_in = 0;
  std::int64_t tokens_out = 0;
  std::string finish_reason;
  std::string request_id;
  std::string error;        // Empty for ok calls.
  std::string answer_text;  // The final answer text (reasoning/thought parts dropped).
  std::string created_utc;  // Set by the store.

  bool operator==(const CallRecord&) const = default;
};

enum class DecisionStatus { kOk, kFailed };
enum class Verdict { kApprove, kReject };
std::string_view VerdictName(Verdict verdict);  // "approve", "reject".

struct DecisionCallLink {
  CallId call;
  std::string role;  // e.g. "room", "node", "judge", "correction", "reasoner:openai/gpt-4o".

  bool operator==(const DecisionCallLink&) const = default;
};

struct Decision {
  DecisionId id;  // Set by the store.
  GoalId goal;
  std::string decision_key;              // Optional key for FindDecisionByKey (e.g. SHA-256 hex).
  std::string strategy;                  // e.g. "two_stage", "single_stage", "direct".
  std::vector<std::string> reasoners;    // Reasoner specs, e.g. {"openai/gpt-4o"}.
  std::string judge;                     // Discriminator spec; empty if none ran.
  RoomId room;                           // Unset for failures (and direct coordinates).
  NodeId node;                           // Unset for failures (and direct coordinates).
  std::optional<Point2> position;        // World [m]; required when status is kOk.
  std::string alternatives_json = "[]";  // Ranked fallbacks as JSON text (the caller's shape).
  bool agreed = false;                   // Ensemble agreed, judge skipped.
  int num_calls = 0;
  std::int64_t tokens_in = 0;
  std::int64_t tokens_out = 0;
  DecisionStatus status = DecisionStatus::kOk;
  std::string error;      // Required (non-empty) when status is kFailed.
  std::string reasoning;  // The model's reasoning text as shown to reviewers.
  std::string template_version;
  // Read-only, filled by the store:
  std::string map_sha256;          // Map content hash when recorded.
  bool stale = false;              // map_sha256 differs from the map's current content.
  bool needs_rereasoning = false;  // Set when a room edit (merge) invalidated it.
  std::optional<Verdict> verdict;  // Latest human verdict, if any.
  std::vector<DecisionCallLink> calls;
  std::string created_utc;

  bool operator==(const Decision&) const = default;
};

struct NodeOverride {
  std::int64_t id = -1;
  GoalId goal;
  std::optional<DecisionId> decision;  // The decision it overrode, if one was named.
  NodeId node;
  RoomId room;
  Point2 position;     // World [m], the node's position when overridden.
  bool stale = false;  // The map's content changed since.
  std::string note;
  std::string created_utc;

  bool operator==(const NodeOverride&) const = default;
};

struct AuditEntry {
  std::int64_t id = -1;
  MapId map;
  std::string what;    // "verdict", "override", "room.name", "room.type", "room.merge", "note".
  std::string target;  // "decision:12", "goal:3", "room:4" (RoomId), "map".
  std::string old_value;
  std::string new_value;
  std::string note;
  std::string created_utc;  // ISO 8601 UTC with milliseconds.

  bool operator==(const AuditEntry&) const = default;
};

struct Note {
  std::int64_t id = -1;
  MapId map;
  std::string target;
  std::string text;
  std::string created_utc;

  bool operator==(const Note&) const = default;
};

enum class WaypointSource {
  kOverride,  // A person picked the node.
  kApproved,  // A decision a person approved.
  kDecision,  // The latest ok decision, not reviewed (or reviewed and not rejected).
};
std::string_view WaypointSourceName(WaypointSource source);  // "override", "approved", "decision".

struct Waypoint {
  WaypointSource source = WaypointSource::kDecision;
  GoalId goal;
  std::optional<DecisionId> decision;  // Unset for an override not tied to a decision.
  NodeId node;                         // Unset for direct-coordinate decisions.
  RoomId room;
  Point2 position;  // World [m].
  std::string alternatives_json = "[]";
  bool needs_rereasoning = false;

  bool operator==(const Waypoint&) const = default;
};

// Goals, calls, decisions and review edits over one Bundle, which it borrows: the Bundle must
// outlive the store (moving the Bundle is fine). Not thread-safe; use one Bundle + store per
// thread. Writes are BEGIN IMMEDIATE transactions with the bundle's busy timeout; on a
// read-only bundle every write returns kPermissionDenied.
// Common errors: kPermissionDenied (read-only), kUnavailable (busy past the timeout),
// kNotFound (an id that does not exist, named in the message).
class DecisionStore {
 public:
  explicit DecisionStore(Bundle& bundle);

  // ---- goals ----
  // Idempotent: the same (map, kind, text, image sha256) returns the existing id.
  // Errors: kInvalidArgument (image goal without image, sha256 mismatch), kNotFound (map).
  Result<GoalId> PutGoal(const Goal& goal);
  Result<Goal> GetGoal(GoalId id) const;
  Result<std::optional<GoalId>> FindGoal(MapId map, GoalKind kind, std::string_view text,
                                         std::string_view image_sha256 = "") const;
  Result<std::vector<Goal>> ListGoals(MapId map) const;  // Ordered by id; images included.

  // ---- calls ----
  // Stores one call (failed ones too, for the record). Errors: kInvalidArgument (empty key).
  Result<CallId> RecordCall(const CallRecord& call);
  // The latest ok call with this key, or nullopt. One indexed lookup on a prepared statement.
  Result<std::optional<CallRecord>> FindCall(std::string_view cache_key) const;
  Result<CallRecord> GetCall(CallId id) const;

  // ---- decisions ----
  // The decision and its call links in ONE transaction. status kOk needs a position; kFailed
  // needs error text. Errors: kInvalidArgument (naming the field), kNotFound (goal or call).
  Result<DecisionId> RecordDecision(const Decision& decision,
                                    const std::vector<DecisionCallLink>& links);
  // Also inserts `calls` (each with its role) first, all in the same single transaction.
  Result<DecisionId> RecordDecisionWithCalls(
      const Decision& decision, const std::vector<std::pair<CallRecord, std::string>>& calls);
  Result<Decision> GetDecision(DecisionId id) const;
  // Every decision for goals of the map (failed, stale and rejected ones too), ordered by id.
  Result<std::vector<Decision>> ListDecisions(MapId map) const;
  Result<std::vector<Decision>> DecisionsForGoal(GoalId goal) const;
  // The latest ok, non-stale, non-rejected decision with this key, or nullopt.
  Result<std::optional<Decision>> FindDecisionByKey(std::string_view decision_key) const;

  // ---- review edits (each with its audit row, one transaction) ----
  Status SetVerdict(DecisionId decision, Verdict verdict, std::string_view note = "");
  // Overrides the goal's waypoint with a node of the goal's map; `decision`, if given, must
  // belong to the goal. Errors: kInvalidArgument (node out of range), kNotFound.
  Result<NodeOverride> OverrideNode(GoalId goal, NodeId node,
                                    std::optional<DecisionId> decision = std::nullopt,
                                    std::string_view note = "");
  // Removes the goal's overrides (audited), so decisions apply again.
  Status ClearOverride(GoalId goal, std::string_view note = "");
  Result<std::optional<NodeOverride>> LatestOverride(GoalId goal) const;
  Status RenameRoom(MapId map, RoomId room, std::string_view name, std::string_view note = "");
  Status SetRoomType(MapId map, RoomId room, std::string_view type, std::string_view note = "");
  // Merges `merged` into `keep`: nodes and room-label cells of `merged` move to `keep`, the
  // area adds up, adjacency is folded (shared lengths summed, doors joined, the keep-merged
  // pair dropped), `merged` is left as an empty room (no cells, no nodes, area 0, empty name,
  // its polygon cleared when `union_polygon` is given) so RoomIds stay dense, and every
  // decision of the map that named either room is marked needs_rereasoning. The kept room's
  // polygon becomes `union_polygon` if given (cache has no polygon booleans; review computes
  // the union with preprocess). Renders are not redrawn. Returns the number of nodes moved.
  // Errors: kInvalidArgument (same room, out of range, already merged).
  Result<int> MergeRooms(MapId map, RoomId keep, RoomId merged,
                         const std::optional<PolygonWithHoles2>& union_polygon = std::nullopt,
                         std::string_view note = "");
  // The room a merged room went into, or nullopt if it was not merged.
  Result<std::optional<RoomId>> MergedInto(MapId map, RoomId room) const;
  // A free-text note on "map", "room:<id>", "decision:<id>" or "goal:<id>".
  Result<std::int64_t> AddNote(MapId map, std::string_view target, std::string_view text);
  Result<std::vector<Note>> ListNotes(MapId map) const;
  Result<std::vector<AuditEntry>> ListAudit(MapId map) const;  // Ordered by id (time).

  // ---- deployment ----
  // Precedence: latest non-stale override; else the latest approved decision; else the latest
  // ok decision that was not rejected. Stale (other map content) and failed decisions never
  // answer. Errors: kNotFound (goal not on this map, or no usable answer; the message says why).
  Result<Waypoint> WaypointLookup(MapId map, GoalId goal) const;

 private:
  detail::BundleState* state_;
};

}  // namespace reasonnavi::cache
