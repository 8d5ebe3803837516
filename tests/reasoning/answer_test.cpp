#include "reasonnavi/reasoning/answer.hpp"

#include <gtest/gtest.h>

namespace reasonnavi::reasoning {
namespace {

TEST(ParseNumberedAnswer, ReadsTheLastLineToleratingMarkdownAndCase) {
  EXPECT_EQ(ParseNumberedAnswer("Thinking...\nRoom 3", "room", 5).value, 3);
  EXPECT_EQ(ParseNumberedAnswer("x\n**ROOM 4.**\n\n", "room", 5).value, 4);
  EXPECT_EQ(ParseNumberedAnswer("x\n> Final answer: `Room #2`!", "room", 5).value, 2);
  EXPECT_EQ(ParseNumberedAnswer("x\n- room: 1", "room", 5).value, 1);
  EXPECT_EQ(ParseNumberedAnswer("so\nNode 12", "node", 20).value, 12);
  EXPECT_EQ(ParseNumberedAnswer("blue wins\nDecision: Model 2", "model", 2).value, 2);
  EXPECT_EQ(ParseNumberedAnswer("## Decision: **Model 1**", "model", 2).value, 1);
}

TEST(ParseNumberedAnswer, DoesNotGuessFromEarlierLinesOrOtherWords) {
  const auto a = ParseNumberedAnswer("Room 3 is likely.\nI am not sure.", "room", 5);
  EXPECT_EQ(a.status, AnswerStatus::kUnparseable);
  EXPECT_NE(a.problem.find("Room N"), std::string::npos);
  EXPECT_EQ(ParseNumberedAnswer("the bedroom 3", "room", 5).status, AnswerStatus::kUnparseable);
  EXPECT_EQ(ParseNumberedAnswer("", "room", 5).status, AnswerStatus::kUnparseable);
  EXPECT_EQ(ParseNumberedAnswer("Room three", "room", 5).status, AnswerStatus::kUnparseable);
}

TEST(ParseNumberedAnswer, OutOfRangeIsReported) {
  const auto a = ParseNumberedAnswer("Room 9", "room", 5);
  EXPECT_EQ(a.status, AnswerStatus::kOutOfRange);
  EXPECT_NE(a.problem.find("1 to 5"), std::string::npos);
  EXPECT_EQ(ParseNumberedAnswer("Room 0", "room", 5).status, AnswerStatus::kOutOfRange);
}

TEST(ParseNumberedAnswer, ReadsRankedAlternatives) {
  const auto a =
      ParseNumberedAnswer("why\nAlternatives: Room 4, Room 9, Room 2, Room 4\nRoom 2", "room", 5);
  ASSERT_EQ(a.status, AnswerStatus::kOk);
  EXPECT_EQ(a.value, 2);
  EXPECT_EQ(a.alternatives, (std::vector<int>{4}));
}

TEST(ParseRoomNodeAnswer, ChecksRoomAndNodeRanges) {
  const std::vector<int> nodes = {3, 5};
  const auto ok = ParseRoomNodeAnswer("x\n**Room 2, node 5**", 2, nodes);
  EXPECT_EQ(ok.status, AnswerStatus::kOk);
  EXPECT_EQ(ok.room, 2);
  EXPECT_EQ(ok.node, 5);
  EXPECT_EQ(ParseRoomNodeAnswer("Room 1, node 4", 2, nodes).status, AnswerStatus::kOutOfRange);
  EXPECT_EQ(ParseRoomNodeAnswer("Room 3, node 1", 2, nodes).status, AnswerStatus::kOutOfRange);
  EXPECT_EQ(ParseRoomNodeAnswer("node 1", 2, nodes).status, AnswerStatus::kUnparseable);
}

TEST(ParsePointAnswer, ReadsPixelCoordinates) {
  const auto p = ParsePointAnswer("there\nPoint: (120, 45.5)", 200, 100);
  ASSERT_EQ(p.status, AnswerStatus::kOk);
  EXPECT_DOUBLE_EQ(p.u, 120.0);
  EXPECT_DOUBLE_EQ(p.v, 45.5);
  EXPECT_EQ(ParsePointAnswer("Point: (250, 45)", 200, 100).status, AnswerStatus::kOutOfRange);
  EXPECT_EQ(ParsePointAnswer("Point: here", 200, 100).status, AnswerStatus::kUnparseable);
}

}  // namespace
}  // namespace reasonnavi::reasoning
