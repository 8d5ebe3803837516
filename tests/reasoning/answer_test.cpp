#include "reasonnavi/reasoning/answer.hpp"

#include <gtest/gtest.h>

namespace reasonnavi::reasoning {
namespace {

int ValueOf(const Result<NumberedAnswer>& a) { return a ? a->value : -1; }

template <typename T>
ErrorCode CodeOf(const Result<T>& r) {
  EXPECT_FALSE(r.has_value());
  return r ? ErrorCode::kInternal : r.error().code;
}

TEST(ParseNumberedAnswer, ReadsTheLastLineToleratingMarkdownAndCase) {
  EXPECT_EQ(ValueOf(ParseNumberedAnswer("Thinking...\nRoom 3", "room", 5)), 3);
  EXPECT_EQ(ValueOf(ParseNumberedAnswer("x\n**ROOM 4.**\n\n", "room", 5)), 4);
  EXPECT_EQ(ValueOf(ParseNumberedAnswer("x\n> Final answer: `Room #2`!", "room", 5)), 2);
  EXPECT_EQ(ValueOf(ParseNumberedAnswer("x\n- room: 1", "room", 5)), 1);
  EXPECT_EQ(ValueOf(ParseNumberedAnswer("so\nNode 12", "node", 20)), 12);
  EXPECT_EQ(ValueOf(ParseNumberedAnswer("blue wins\nDecision: Model 2", "model", 2)), 2);
  EXPECT_EQ(ValueOf(ParseNumberedAnswer("## Decision: **Model 1**", "model", 2)), 1);
}

TEST(ParseNumberedAnswer, DoesNotGuessFromEarlierLinesOrOtherWords) {
  const auto a = ParseNumberedAnswer("Room 3 is likely.\nI am not sure.", "room", 5);
  ASSERT_FALSE(a.has_value());
  EXPECT_EQ(a.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(a.error().message, "the last line \"i am not sure.\" is not of the form \"Room N\"");
  EXPECT_EQ(CodeOf(ParseNumberedAnswer("the bedroom 3", "room", 5)), ErrorCode::kInvalidArgument);
  EXPECT_EQ(CodeOf(ParseNumberedAnswer("", "room", 5)), ErrorCode::kInvalidArgument);
  EXPECT_EQ(ParseNumberedAnswer("", "room", 5).error().message, "the reply was empty");
  EXPECT_EQ(CodeOf(ParseNumberedAnswer("Room three", "room", 5)), ErrorCode::kInvalidArgument);
}

// Issue 12 minor: "Room 2.7" was read as room 2.
TEST(ParseNumberedAnswer, AFractionIsNotReadAsItsIntegerPart) {
  for (const char* text : {"Room 2.7", "room 2.50", "Room: 1.0"}) {
    auto r = ParseNumberedAnswer(text, "room", 5);
    ASSERT_FALSE(r.has_value()) << text;
    EXPECT_NE(r.error().message.find("is not of the form"), std::string::npos) << text;
  }
  auto sentence = ParseNumberedAnswer("So the answer is Room 2.", "room", 5);
  ASSERT_TRUE(sentence.has_value());
  EXPECT_EQ(sentence->value, 2);
}

TEST(ParseNumberedAnswer, OutOfRangeIsReported) {
  const auto a = ParseNumberedAnswer("Room 9", "room", 5);
  ASSERT_FALSE(a.has_value());
  EXPECT_EQ(a.error().code, ErrorCode::kNotFound);
  EXPECT_EQ(a.error().message, "room 9 does not exist; valid numbers are 1 to 5");
  EXPECT_EQ(CodeOf(ParseNumberedAnswer("Room 0", "room", 5)), ErrorCode::kNotFound);
}

TEST(ParseNumberedAnswer, ReadsRankedAlternatives) {
  const auto a =
      ParseNumberedAnswer("why\nAlternatives: Room 4, Room 9, Room 2, Room 4\nRoom 2", "room", 5);
  ASSERT_TRUE(a.has_value()) << a.error().message;
  EXPECT_EQ(a->value, 2);
  EXPECT_EQ(a->alternatives, (std::vector<int>{4}));
}

TEST(ParseRoomNodeAnswer, ChecksRoomAndNodeRanges) {
  const std::vector<int> nodes = {3, 5};
  const auto ok = ParseRoomNodeAnswer("x\n**Room 2, node 5**", 2, nodes);
  ASSERT_TRUE(ok.has_value()) << ok.error().message;
  EXPECT_EQ(ok->room, 2);
  EXPECT_EQ(ok->node, 5);
  const auto no_node = ParseRoomNodeAnswer("Room 1, node 4", 2, nodes);
  EXPECT_EQ(CodeOf(no_node), ErrorCode::kNotFound);
  EXPECT_EQ(no_node.error().message, "room 1 has nodes 1 to 3, not node 4");
  const auto no_room = ParseRoomNodeAnswer("Room 3, node 1", 2, nodes);
  EXPECT_EQ(CodeOf(no_room), ErrorCode::kNotFound);
  EXPECT_EQ(no_room.error().message, "room 3 does not exist; valid rooms are 1 to 2");
  EXPECT_EQ(CodeOf(ParseRoomNodeAnswer("node 1", 2, nodes)), ErrorCode::kInvalidArgument);
}

TEST(ParsePointAnswer, ReadsPixelCoordinates) {
  const auto p = ParsePointAnswer("there\nPoint: (120, 45.5)", 200, 100);
  ASSERT_TRUE(p.has_value()) << p.error().message;
  EXPECT_DOUBLE_EQ(p->u, 120.0);
  EXPECT_DOUBLE_EQ(p->v, 45.5);
  const auto outside = ParsePointAnswer("Point: (250, 45)", 200, 100);
  EXPECT_EQ(CodeOf(outside), ErrorCode::kNotFound);
  EXPECT_EQ(outside.error().message, "point (250, 45) is outside the 200 x 100 image");
  EXPECT_EQ(CodeOf(ParsePointAnswer("Point: here", 200, 100)), ErrorCode::kInvalidArgument);
  EXPECT_EQ(ParsePointAnswer("Point: (12)", 200, 100).error().message,
            "no v coordinate in \"(u, v)\"");
}

}  // namespace
}  // namespace reasonnavi::reasoning
