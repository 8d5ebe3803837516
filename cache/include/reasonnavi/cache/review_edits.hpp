// reasonnavi/cache/review_edits.hpp
//
// The review trail in a site bundle: verdicts (approve/reject), node overrides, room
// rename/type/merge, notes. Every edit writes an audit row in the same transaction.
//
// Example:
//   ReviewEdits review(bundle);
//   RN_RETURN_IF_ERROR(review.SetVerdict(decision, Verdict::kApprove, "looks right"));
//   RN_ASSIGN_OR_RETURN(NodeOverride o, review.OverrideNode(goal, NodeId{12}));
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/cache/decision_log.hpp"
#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/ids.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/site.hpp"

namespace reasonnavi::cache {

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

// The review edits of one Bundle, which it borrows: the Bundle must outlive it. Not
// thread-safe. Each edit and its audit row are one BEGIN IMMEDIATE transaction. Common errors:
// kPermissionDenied (read-only bundle), kUnavailable (busy past the timeout), kNotFound (an id
// that does not exist, named in the message).
class ReviewEdits {
 public:
  explicit ReviewEdits(Bundle& bundle);

  Status SetVerdict(DecisionId decision, Verdict verdict, std::string_view note = "");
  // Overrides the goal's waypoint with a node of the goal's map; `decision`, if given, must
  // belong to the goal. Errors: kInvalidArgument (node out of range), kNotFound.
  Result<NodeOverride> OverrideNode(GoalId goal, NodeId node,
                                    std::optional<DecisionId> decision = std::nullopt,
                                    std::string_view note = "");
  // Removes the goal's overrides (audited), so decisions apply again.
  Status ClearOverride(GoalId goal, std::string_view note = "");
  Result<std::optional<NodeOverride>> LatestOverride(GoalId goal) const;
  // Errors: kInvalidArgument (no such room), kFailedPrecondition (the room was merged).
  Status RenameRoom(MapId map, RoomId room, std::string_view name, std::string_view note = "");
  Status SetRoomType(MapId map, RoomId room, std::string_view type, std::string_view note = "");
  // Persists the merge of `merged` into `keep` that preprocess::MergeRooms computed:
  // `merged_site` is the stored map after the merge. Its room-label raster, its adjacency and
  // the rows of both rooms (area, polygon, name, type) replace the stored ones; the nodes of
  // `merged` move to `keep`; `merged` is remembered as merged into `keep` (RoomIds stay
  // dense); every decision of the map that named either room is marked needs_rereasoning.
  // Renders are not redrawn. Returns the number of nodes moved.
  // Errors: kInvalidArgument (same room, out of range, already merged, or `merged_site` is not
  // this map after the merge: raster size, room count or a node left in `merged`).
  Result<int> MergeRooms(MapId map, RoomId keep, RoomId merged, const SiteMap& merged_site,
                         std::string_view note = "");
  // The room a merged room went into, or nullopt if it was not merged.
  // Errors: kInvalidArgument (no such room).
  Result<std::optional<RoomId>> MergedInto(MapId map, RoomId room) const;
  // A free-text note on "map", "room:<id>", "decision:<id>" or "goal:<id>".
  // Errors: kInvalidArgument (empty text), kNotFound (map).
  Result<std::int64_t> AddNote(MapId map, std::string_view target, std::string_view text);
  Result<std::vector<Note>> ListNotes(MapId map) const;
  Result<std::vector<AuditEntry>> ListAudit(MapId map) const;  // Ordered by id (time).

 private:
  detail::BundleState* state_;
};

}  // namespace reasonnavi::cache
