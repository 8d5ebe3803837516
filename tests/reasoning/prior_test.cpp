// builtin:prior reads a text goal's words: the room they name and the furniture they anchor to.
#include "reasonnavi/reasoning/prior.hpp"

#include <gtest/gtest.h>

#include "site_fixture.hpp"

namespace reasonnavi::reasoning {
namespace {

GoalSpec Text(const std::string& category, const std::string& text) {
  return {.kind = GoalKind::kText, .category = category, .text = text};
}

TEST(PriorWords, RoomWordsAndAnchorsComeFromTheRelations) {
  const GoalWords g = ReadGoalWords(Text("lamp", "a lamp on the desk in the study"));
  EXPECT_EQ(g.object, "lamp");
  EXPECT_EQ(g.room_phrase, "study");
  EXPECT_EQ(g.room_type, "office");
  EXPECT_EQ(g.anchors, std::vector<std::string>{"desk"});
  // The generator's form: attributes, a parenthesis, the room, two neighbours.
  const GoalWords bed = ReadGoalWords(Text("bed",
                                           "The blue double bed (a blue double bed) in the "
                                           "bedroom, near the white nightstand and the wooden "
                                           "wardrobe."));
  EXPECT_EQ(bed.room_type, "bedroom");
  EXPECT_EQ(bed.anchors, (std::vector<std::string>{"nightstand", "wardrobe"}));
  // Without a category the object is the first known object word.
  EXPECT_EQ(ReadGoalWords(Text("", "the sofa by the tv")).object, "couch");
  EXPECT_EQ(ReadGoalWords(Text("", "the sofa by the tv")).anchors, std::vector<std::string>{"tv"});
}

TEST(PriorWords, ObjectGoalsHaveNoWordsBeyondTheirCategory) {
  const GoalWords g = ReadGoalWords({.kind = GoalKind::kObject, .category = "chair"});
  EXPECT_EQ(g.object, "chair");
  EXPECT_TRUE(g.room_type.empty());
  EXPECT_TRUE(g.anchors.empty());
  // A room word inside the target phrase is not a room: "bed" in "the bed" names the object.
  EXPECT_TRUE(ReadGoalWords(Text("bed", "the bed")).room_type.empty());
}

TEST(PriorCandidate, RoomWordsChooseTheRoomType) {
  const SiteMap site = testing::TwoRoomSite("OFFICE", "BEDROOM");
  // A lamp alone: the bedroom (0.4) beats the office (0.2).
  auto plain = PriorCandidate({.category = "lamp"}, site);
  ASSERT_TRUE(plain.has_value());
  EXPECT_EQ(plain->room, RoomId{1});
  auto study = PriorCandidate(Text("lamp", "the lamp on the desk in the study"), site);
  ASSERT_TRUE(study.has_value());
  EXPECT_EQ(study->room, RoomId{0});
  EXPECT_NE(study->text.find("room words 'study'"), std::string::npos) << study->text;
  EXPECT_NE(study->text.find("anchor 'desk'"), std::string::npos) << study->text;
}

TEST(PriorCandidate, FurnitureAnchorsWeighTheRoomsWithoutRoomWords) {
  const SiteMap site = testing::TwoRoomSite("OFFICE", "BEDROOM");
  // Lamp x desk: office 0.3 x 0.75 beats bedroom 0.5 x 0.4.
  auto desk = PriorCandidate(Text("lamp", "the lamp on the desk"), site);
  ASSERT_TRUE(desk.has_value());
  EXPECT_EQ(desk->room, RoomId{0});
  auto nightstand = PriorCandidate(Text("lamp", "the lamp on the nightstand"), site);
  ASSERT_TRUE(nightstand.has_value());
  EXPECT_EQ(nightstand->room, RoomId{1});
}

TEST(PriorCandidate, AnAnchorsPlanLabelChoosesTheNode) {
  SiteMap site = testing::TwoRoomSite("OFFICE", "BEDROOM");
  auto vantage = PriorCandidate(Text("lamp", "the lamp on the desk in the office"), site);
  ASSERT_TRUE(vantage.has_value());
  EXPECT_EQ(vantage->node, NodeId{1});  // The room's centre sees most.
  site.plan.labels.push_back({.text = "DESK", .position = {1.2, 1.3}});
  site.plan.labels.push_back({.text = "DESK", .position = {9.0, 5.0}});  // The other room's.
  auto anchored = PriorCandidate(Text("lamp", "the lamp on the desk in the office"), site);
  ASSERT_TRUE(anchored.has_value());
  EXPECT_EQ(anchored->node, NodeId{0});  // Nearest (1.2, 1.3) in the office.
  EXPECT_NE(anchored->text.find("nearest the label 'DESK'"), std::string::npos) << anchored->text;
}

TEST(PriorCandidate, ARoomWithTheNamedNameBeatsOthersOfItsType) {
  const SiteMap site = testing::TwoRoomSite("BEDROOM 1", "BEDROOM 2");
  auto second = PriorCandidate(Text("bed", "the bed in the bedroom 2"), site);
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(second->room, RoomId{1});
  auto first = PriorCandidate(Text("bed", "the bed in the bedroom 1"), site);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->room, RoomId{0});
}

}  // namespace
}  // namespace reasonnavi::reasoning
