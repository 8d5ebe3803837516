// reasonnavi/core/goal_kind.hpp
//
// What a navigation goal is: an object category, a free-text description, or a goal image. The
// one enum every module uses (agents, the bundle's goals table, the lookups, review, Python), with
// its one text form: "object", "text", "image", as the bundle stores it.
//
// Example:
//   RN_ASSIGN_OR_RETURN(GoalKind kind, ParseGoalKind("text"));
//   std::string_view name = GoalKindName(kind);  // "text"
#pragma once

#include <cstdint>
#include <string_view>

#include "reasonnavi/core/result.hpp"

namespace reasonnavi {

// The integer values are part of reasoning::DecisionKey (hashed into stored decision keys):
// append new kinds, never reorder.
enum class GoalKind : std::uint8_t { kObject, kImage, kText };

// "object", "text" or "image" (the bundle's goals.kind values).
std::string_view GoalKindName(GoalKind kind);

// The inverse of GoalKindName, exact and case-sensitive.
// Errors: kInvalidArgument naming the value and the accepted ones.
Result<GoalKind> ParseGoalKind(std::string_view name);

}  // namespace reasonnavi
