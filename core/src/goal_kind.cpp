#include "reasonnavi/core/goal_kind.hpp"

#include <array>
#include <string>

namespace reasonnavi {
namespace {

constexpr std::array<GoalKind, 3> kKinds{GoalKind::kObject, GoalKind::kText, GoalKind::kImage};

}  // namespace

std::string_view GoalKindName(GoalKind kind) {
  switch (kind) {
    case GoalKind::kObject:
      return "object";
    case GoalKind::kText:
      return "text";
    case GoalKind::kImage:
      return "image";
  }
  return "object";
}

Result<GoalKind> ParseGoalKind(std::string_view name) {
  for (const GoalKind kind : kKinds) {
    if (GoalKindName(kind) == name) return kind;
  }
  return MakeError(ErrorCode::kInvalidArgument, "unknown goal kind '", std::string(name),
                   "' (expected object, text or image)");
}

}  // namespace reasonnavi
