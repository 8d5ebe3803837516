// reasonnavi/cache/decision_log.hpp
//
// Decisions in a site bundle: the outcome for a goal (room, node, world point, ranked
// alternatives), status ok or failed (with error text), linked to the calls that produced it.
// A decision, its alternatives and its links are one transaction, so kill -9 never leaves half
// a decision. WaypointLookup answers for the executor: the human override first, then the
// latest approved decision, then the latest ok decision that was not rejected.
//
// Decisions remember the map's content hash (MapSummary::content_sha256) when recorded; after
// the map is re-preprocessed with other content they are stale and no longer served.
//
// Example:
//   DecisionLog decisions(bundle);
//   RN_ASSIGN_OR_RETURN(DecisionId id, decisions.RecordDecision(decision, {{call_id, "room"}}));
//   RN_ASSIGN_OR_RETURN(Waypoint waypoint, decisions.WaypointLookup(map, goal));
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/cache/call_record.hpp"
#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/ids.hpp"
#include "reasonnavi/core/result.hpp"

namespace reasonnavi::cache {

struct DecisionTag {};
using DecisionId = TypedId<DecisionTag>;  // Row id of a decision in a bundle.

enum class DecisionStatus { kOk, kFailed };
enum class Verdict { kApprove, kReject };
std::string_view VerdictName(Verdict verdict);  // "approve", "reject".

struct DecisionCallLink {
  CallId call;
  std::string role;  // e.g. "room", "node", "judge", "correction", "reasoner:openai/gpt-4o".

  bool operator==(const DecisionCallLink&) const = default;
};

// One ranked fall-back of a decision: a node (with its room, number and position), or a room
// alone (node unset, no position).
struct DecisionAlternative {
  NodeId node;                     // Unset for a room alternative.
  RoomId room;                     // The node's room, or the alternative room; may be unset.
  int number = 0;                  // The node's number within its room; 0 if unknown or a room.
  std::optional<Point2> position;  // World [m]; set for node alternatives.

  bool operator==(const DecisionAlternative&) const = default;
};

struct Decision {
  DecisionId id;  // Set by the store.
  GoalId goal;
  std::string decision_key;            // Optional key for FindDecisionByKey (e.g. SHA-256 hex).
  std::string strategy;                // e.g. "two_stage", "single_stage", "direct".
  std::vector<std::string> reasoners;  // Reasoner specs, e.g. {"openai/gpt-4o"}.
  std::string judge;                   // Discriminator spec; empty if none ran.
  RoomId room;                         // Unset for failures (and direct coordinates).
  NodeId node;                         // Unset for failures (and direct coordinates).
  std::optional<Point2> position;      // World [m]; required when status is kOk.
  std::vector<DecisionAlternative> alternatives;  // Ranked fall-backs, best first.
  bool agreed = false;                            // Ensemble agreed, judge skipped.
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
  Point2 position;                                // World [m].
  std::vector<DecisionAlternative> alternatives;  // The decision's; empty for an override.
  bool needs_rereasoning = false;

  bool operator==(const Waypoint&) const = default;
};

// The decisions of one Bundle, which it borrows: the Bundle must outlive it. Not thread-safe.
// Writes are BEGIN IMMEDIATE transactions with the bundle's busy timeout. Common errors:
// kPermissionDenied (read-only bundle), kUnavailable (busy past the timeout), kNotFound (an id
// that does not exist, named in the message), kDataLoss (an unreadable stored row).
class DecisionLog {
 public:
  explicit DecisionLog(Bundle& bundle);

  // The decision, its alternatives and its call links in ONE transaction. status kOk needs a
  // position; kFailed needs error text. Errors: kInvalidArgument (naming the field: position,
  // error, room, node), kNotFound (goal or call).
  Result<DecisionId> RecordDecision(const Decision& decision,
                                    const std::vector<DecisionCallLink>& links);
  // Also inserts `calls` (each with its role) first, all in the same single transaction.
  // Errors: those of RecordDecision and CallLog::RecordCall.
  Result<DecisionId> RecordDecisionWithCalls(
      const Decision& decision, const std::vector<std::pair<CallRecord, std::string>>& calls);
  Result<Decision> GetDecision(DecisionId id) const;
  // Every decision for goals of the map (failed, stale and rejected ones too), ordered by id.
  Result<std::vector<Decision>> ListDecisions(MapId map) const;
  Result<std::vector<Decision>> DecisionsForGoal(GoalId goal) const;
  // The latest ok, non-stale, non-rejected decision with this key, or nullopt.
  Result<std::optional<Decision>> FindDecisionByKey(std::string_view decision_key) const;

  // Precedence: latest non-stale override; else the latest approved decision; else the latest
  // ok decision that was not rejected. Stale (other map content) and failed decisions never
  // answer. Errors: kNotFound (goal not on this map, or no usable answer; the message says why).
  Result<Waypoint> WaypointLookup(MapId map, GoalId goal) const;

 private:
  detail::BundleState* state_;
};

}  // namespace reasonnavi::cache
