#include "reasonnavi/core/goal_kind.hpp"

#include <gtest/gtest.h>

#include <string>

namespace reasonnavi {
namespace {

TEST(GoalKind, NamesAreTheBundleValuesAndParseBack) {
  EXPECT_EQ(GoalKindName(GoalKind::kObject), "object");
  EXPECT_EQ(GoalKindName(GoalKind::kText), "text");
  EXPECT_EQ(GoalKindName(GoalKind::kImage), "image");
  for (const GoalKind kind : {GoalKind::kObject, GoalKind::kText, GoalKind::kImage}) {
    auto parsed = ParseGoalKind(GoalKindName(kind));
    ASSERT_TRUE(parsed.has_value()) << parsed.error().message;
    EXPECT_EQ(*parsed, kind);
  }
}

TEST(GoalKind, ValuesAreStableBecauseDecisionKeysHashThem) {
  EXPECT_EQ(static_cast<int>(GoalKind::kObject), 0);
  EXPECT_EQ(static_cast<int>(GoalKind::kImage), 1);
  EXPECT_EQ(static_cast<int>(GoalKind::kText), 2);
}

TEST(GoalKind, ParseRejectsUnknownNamesNamingTheValue) {
  for (const char* bad : {"", "Object", "objects", "img"}) {
    auto parsed = ParseGoalKind(bad);
    ASSERT_FALSE(parsed.has_value()) << bad;
    EXPECT_EQ(parsed.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(parsed.error().message.find(std::string("'") + bad + "'"), std::string::npos)
        << parsed.error().message;
  }
}

}  // namespace
}  // namespace reasonnavi
