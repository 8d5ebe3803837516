// reasonnavi/cache/decision_store.hpp
//
// The decision cache and the review trail inside a site bundle (issue 3 §8, issue 6 §2), one
// small class per concern, each over the same open Bundle (and so the same SQLite connection):
//
// - GoalStore (goal_store.hpp):       what was asked on a map.
// - CallLog (call_log.hpp):           every MLLM call, keyed by cache key; secrets scrubbed.
// - DecisionLog (decision_log.hpp):   decisions with typed alternatives and call links, and the
//                                     executor's WaypointLookup.
// - ReviewEdits (review_edits.hpp):   verdicts, overrides, room edits, notes, audit.
//
// Example:
//   RN_ASSIGN_OR_RETURN(Bundle bundle, Bundle::Open("site.db", OpenMode::kReadWrite));
//   RN_ASSIGN_OR_RETURN(GoalId goal, GoalStore(bundle).PutGoal({.map = map, .text = "bed"}));
//   RN_ASSIGN_OR_RETURN(Waypoint waypoint, DecisionLog(bundle).WaypointLookup(map, goal));
#pragma once

#include "reasonnavi/cache/call_log.hpp"
#include "reasonnavi/cache/call_record.hpp"
#include "reasonnavi/cache/decision_log.hpp"
#include "reasonnavi/cache/goal_store.hpp"
#include "reasonnavi/cache/redact.hpp"
#include "reasonnavi/cache/review_edits.hpp"
