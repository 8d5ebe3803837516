#include "reasonnavi/cache/decision_store.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "reasonnavi/core/hash.hpp"
#include "reasonnavi/preprocess/room_merge.hpp"
#include "test_data.hpp"
#include "test_maps.hpp"

namespace reasonnavi::cache {
namespace {

namespace fs = std::filesystem;
using ::reasonnavi::cache::testing::MakeTestMap;
using ::reasonnavi::testing::ScratchDir;

CallRecord MakeCall(const std::string& key, bool ok, int n = 0) {
  CallRecord call;
  call.cache_key = key;
  call.outcome = ok ? CallOutcome::kAnswered : CallOutcome::kError;
  call.provider = "openai";
  call.endpoint = "http://127.0.0.1:8080/v1/chat/completions";
  call.model_requested = "gpt-4o";
  call.model_reported = "gpt-4o-2024-08-06";
  call.request_json =
      R"({"model":"gpt-4o","messages":[{"role":"user","content":"n)" + std::to_string(n) + "\"}]}";
  call.response_body = R"({"choices":[{"message":{"content":"Room 2"}}]})";
  call.http_status = ok ? 200 : 429;
  call.latency_ms = 12;
  call.tokens_in = 1000 + n;
  call.tokens_out = 20;
  call.finish = ok ? FinishReason::kStop : FinishReason::kOther;
  call.request_id = "req-" + std::to_string(n);
  call.error = ok ? "" : "HTTP 429: rate limited";
  call.text = ok ? "Room 2" : "";
  return call;
}

Decision MakeDecision(GoalId goal, int node, Point2 position, int room = 0) {
  Decision decision;
  decision.goal = goal;
  decision.decision_key = Sha256Hex("decision-" + std::to_string(goal.value));
  decision.strategy = "two_stage";
  decision.reasoners = {"openai/gpt-4o", "gemini/gemini-2.5-pro"};
  decision.judge = "openai/gpt-5";
  decision.room = RoomId{room};
  decision.node = NodeId{node};
  decision.position = position;
  decision.alternatives = {
      {.node = NodeId{3}, .room = RoomId{1}, .number = 2, .position = Point2{1.5, 2.5}},
      {.room = RoomId{2}}};
  decision.agreed = false;
  decision.tokens_in = 2000;
  decision.tokens_out = 40;
  decision.reasoning = "The bed is in the bedroom; \"quotes\" and <b>html</b>.";
  decision.template_version = "object-v1";
  return decision;
}

class DecisionStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto bundle = Bundle::Open(":memory:", OpenMode::kCreate);
    ASSERT_TRUE(bundle) << ToString(bundle.error());
    bundle_ = std::make_unique<Bundle>(std::move(*bundle));
    map_sample_ = MakeTestMap("ground", 3);
    auto map = bundle_->PutMap(map_sample_);
    ASSERT_TRUE(map);
    map_ = *map;
    goals_ = std::make_unique<GoalStore>(*bundle_);
    calls_ = std::make_unique<CallLog>(*bundle_);
    decisions_ = std::make_unique<DecisionLog>(*bundle_);
    review_ = std::make_unique<ReviewEdits>(*bundle_);
    auto goal = goals_->PutGoal(Goal{.map = map_, .kind = GoalKind::kObject, .text = "bed"});
    ASSERT_TRUE(goal) << ToString(goal.error());
    goal_ = *goal;
  }

  DecisionId Record(const Decision& decision) {
    auto call = calls_->RecordCall(MakeCall(Sha256Hex("k" + std::to_string(counter_++)), true));
    EXPECT_TRUE(call);
    auto id = decisions_->RecordDecision(decision, {{.call = *call, .role = "room"}});
    EXPECT_TRUE(id) << ToString(id.error());
    return *id;
  }

  std::unique_ptr<Bundle> bundle_;
  std::unique_ptr<GoalStore> goals_;
  std::unique_ptr<CallLog> calls_;
  std::unique_ptr<DecisionLog> decisions_;
  std::unique_ptr<ReviewEdits> review_;
  SiteMap map_sample_;
  MapId map_;
  GoalId goal_;
  int counter_ = 0;
};

TEST_F(DecisionStoreTest, PutGoalIsIdempotentAndKeepsImageGoals) {
  auto again = goals_->PutGoal(Goal{.map = map_, .kind = GoalKind::kObject, .text = "bed"});
  ASSERT_TRUE(again);
  EXPECT_EQ(*again, goal_);
  auto text = goals_->PutGoal(Goal{.map = map_, .kind = GoalKind::kText, .text = "bed"});
  ASSERT_TRUE(text);
  EXPECT_NE(*text, goal_);
  EncodedImage image(300, 9);
  auto image_goal = goals_->PutGoal(Goal{.map = map_, .kind = GoalKind::kImage, .image = image});
  ASSERT_TRUE(image_goal) << ToString(image_goal.error());
  auto stored = goals_->GetGoal(*image_goal);
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->image, image);
  EXPECT_EQ(stored->image_sha256, Sha256Hex(std::span<const std::uint8_t>(image)));
  auto found = goals_->FindGoal(map_, GoalKind::kImage, "", stored->image_sha256);
  ASSERT_TRUE(found);
  EXPECT_EQ(*found, *image_goal);
  auto goals = goals_->ListGoals(map_);
  ASSERT_TRUE(goals);
  EXPECT_EQ(goals->size(), 3u);

  auto bad = goals_->PutGoal(
      Goal{.map = map_, .kind = GoalKind::kImage, .image_sha256 = "00", .image = image});
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::kInvalidArgument);
  auto no_map = goals_->PutGoal(Goal{.map = MapId{99}, .kind = GoalKind::kObject, .text = "bed"});
  ASSERT_FALSE(no_map);
  EXPECT_EQ(no_map.error().code, ErrorCode::kNotFound);
}

TEST_F(DecisionStoreTest, FindImageGoalsMatchesTheImageWhateverItsCategoryHint) {
  const EncodedImage image(64, 3);
  const std::string sha = Sha256Hex(std::span<const std::uint8_t>(image));
  auto plain = goals_->PutGoal(Goal{.map = map_, .kind = GoalKind::kImage, .image = image});
  auto hinted =
      goals_->PutGoal(Goal{.map = map_, .kind = GoalKind::kImage, .text = "chair", .image = image});
  auto other =
      goals_->PutGoal(Goal{.map = map_, .kind = GoalKind::kImage, .image = EncodedImage(64, 4)});
  ASSERT_TRUE(plain && hinted && other);
  auto found = goals_->FindImageGoals(map_, sha);
  ASSERT_TRUE(found) << ToString(found.error());
  EXPECT_EQ(*found, (std::vector<GoalId>{*hinted, *plain}));  // Newest first.
  auto none = goals_->FindImageGoals(map_, Sha256Hex("not stored"));
  ASSERT_TRUE(none);
  EXPECT_TRUE(none->empty());
}

TEST_F(DecisionStoreTest, FindCallServesOnlyTheLatestOkCall) {
  const std::string key = Sha256Hex("prompt+model+images");
  auto miss = calls_->FindCall(key);
  ASSERT_TRUE(miss);
  EXPECT_FALSE(miss->has_value());
  ASSERT_TRUE(calls_->RecordCall(MakeCall(key, false, 1)));
  miss = calls_->FindCall(key);
  ASSERT_TRUE(miss);
  EXPECT_FALSE(miss->has_value()) << "a failed call must never be served from cache";
  auto first = calls_->RecordCall(MakeCall(key, true, 2));
  ASSERT_TRUE(first);
  auto second = calls_->RecordCall(MakeCall(key, true, 3));
  ASSERT_TRUE(second);
  auto hit = calls_->FindCall(key);
  ASSERT_TRUE(hit);
  ASSERT_TRUE(hit->has_value());
  EXPECT_EQ((*hit)->id, *second);
  CallRecord expected = MakeCall(key, true, 3);
  expected.id = *second;
  expected.created_utc = (*hit)->created_utc;
  EXPECT_EQ(**hit, expected);
  EXPECT_EQ((*hit)->created_utc.size(), 24u) << (*hit)->created_utc;  // 2026-12-14T03:00:00.000Z
  auto empty_key = calls_->RecordCall(MakeCall("", true));
  ASSERT_FALSE(empty_key);
  EXPECT_EQ(empty_key.error().code, ErrorCode::kInvalidArgument);
}

TEST_F(DecisionStoreTest, RecordCallScrubsSecretsBeforeTheyReachTheBundle) {
  ASSERT_EQ(setenv("OPENAI_API_KEY", "sk-test-secret-value-42", 1), 0);
  CallRecord call = MakeCall(Sha256Hex("s"), false);
  call.endpoint = "https://example.invalid/v1beta/models/x:generateContent?key=AIzaLEAK";
  call.request_json = R"({"headers":{"Authorization":"Bearer sk-test-secret-value-42"},"body":{}})";
  call.error = "401 for key sk-test-secret-value-42";
  auto id = calls_->RecordCall(call);
  unsetenv("OPENAI_API_KEY");
  ASSERT_TRUE(id);
  auto stored = calls_->GetCall(*id);
  ASSERT_TRUE(stored);
  for (const std::string* field : {&stored->endpoint, &stored->request_json, &stored->error}) {
    EXPECT_EQ(field->find("sk-test-secret-value-42"), std::string::npos) << *field;
    EXPECT_EQ(field->find("AIzaLEAK"), std::string::npos) << *field;
  }
  EXPECT_NE(stored->endpoint.find("key=[REDACTED]"), std::string::npos);
}

// Every field reasoning records survives the store, alone and inside a decision.
TEST_F(DecisionStoreTest, CallRecordRoundTripsEveryField) {
  const CallRecord call{.cache_key = Sha256Hex("every field"),
                        .provider = "gemini",
                        .api = "gemini",
                        .endpoint = "https://example.invalid/v1beta/models/x:generateContent",
                        .model_requested = "gemini-2.5-pro",
                        .model_reported = "gemini-2.5-pro-002",
                        .request_json = R"({"contents":[]})",
                        .response_body = R"({"candidates":[]})",
                        .http_status = 200,
                        .latency_ms = 1234,
                        .attempts = 3,
                        .tokens_in = 1000,
                        .tokens_out = 7,
                        .tokens_reasoning = 900,
                        .finish = FinishReason::kLength,
                        .finish_raw = "MAX_TOKENS",
                        .request_id = "req-77",
                        .text = "",
                        .reasoning_text = "Thinking about rooms...",
                        .outcome = CallOutcome::kBudgetExhausted,
                        .error = "",
                        .from_cache = true};
  auto id = calls_->RecordCall(call);
  ASSERT_TRUE(id) << ToString(id.error());
  auto back = calls_->GetCall(*id);
  ASSERT_TRUE(back) << ToString(back.error());
  CallRecord expected = call;
  expected.id = *id;
  expected.created_utc = back->created_utc;
  EXPECT_EQ(*back, expected);
  EXPECT_FALSE(back->ok());

  // Each finish reason and outcome by name, through a decision's calls.
  std::vector<std::pair<CallRecord, std::string>> calls;
  for (FinishReason finish :
       {FinishReason::kStop, FinishReason::kLength, FinishReason::kContentFilter,
        FinishReason::kRefusal, FinishReason::kOther}) {
    for (CallOutcome outcome : {CallOutcome::kAnswered, CallOutcome::kBudgetExhausted,
                                CallOutcome::kRefused, CallOutcome::kEmpty, CallOutcome::kError}) {
      CallRecord c = call;
      c.cache_key = Sha256Hex(std::string(FinishReasonName(finish)) + "/" +
                              std::string(CallOutcomeName(outcome)));
      c.finish = finish;
      c.outcome = outcome;
      c.from_cache = outcome == CallOutcome::kAnswered;
      calls.emplace_back(c, "room");
    }
  }
  auto decision = decisions_->RecordDecisionWithCalls(MakeDecision(goal_, 1, {1, 2}), calls);
  ASSERT_TRUE(decision) << ToString(decision.error());
  const auto links = decisions_->GetDecision(*decision)->calls;
  ASSERT_EQ(links.size(), calls.size());
  for (std::size_t i = 0; i < links.size(); ++i) {
    auto stored = calls_->GetCall(links[i].call);
    ASSERT_TRUE(stored);
    CallRecord want = calls[i].first;
    want.id = links[i].call;
    want.created_utc = stored->created_utc;
    EXPECT_EQ(*stored, want) << i;
  }
  // Only answered calls are served from cache.
  auto hit = calls_->FindCall(Sha256Hex("stop/answered"));
  ASSERT_TRUE(hit && hit->has_value());
  auto refused = calls_->FindCall(Sha256Hex("stop/refused"));
  ASSERT_TRUE(refused);
  EXPECT_FALSE(refused->has_value());
}

TEST_F(DecisionStoreTest, AlternativesRoundTripInOrderAndReachTheWaypoint) {
  Decision decision = MakeDecision(goal_, 4, {1.25, -3.5}, 1);
  decision.alternatives = {
      {.node = NodeId{2}, .room = RoomId{1}, .number = 3, .position = Point2{0.5, -1.0}},
      {.node = NodeId{7}, .number = 1, .position = Point2{-2.0, 4.0}},
      {.room = RoomId{0}},
      {.room = RoomId{2}}};
  const DecisionId id = Record(decision);
  EXPECT_EQ(decisions_->GetDecision(id)->alternatives, decision.alternatives);
  auto waypoint = decisions_->WaypointLookup(map_, goal_);
  ASSERT_TRUE(waypoint) << ToString(waypoint.error());
  EXPECT_EQ(waypoint->alternatives, decision.alternatives);
  decision.alternatives.clear();
  decision.decision_key = "no alternatives";
  const DecisionId none = Record(decision);
  EXPECT_TRUE(decisions_->GetDecision(none)->alternatives.empty());
  EXPECT_TRUE(decisions_->WaypointLookup(map_, goal_)->alternatives.empty());
  // Overrides carry no alternatives.
  ASSERT_TRUE(review_->OverrideNode(goal_, NodeId{1}));
  EXPECT_TRUE(decisions_->WaypointLookup(map_, goal_)->alternatives.empty());
}

TEST_F(DecisionStoreTest, DecisionRoundTripsWithItsCallLinks) {
  auto room_call = calls_->RecordCall(MakeCall(Sha256Hex("room"), true, 1));
  auto node_call = calls_->RecordCall(MakeCall(Sha256Hex("node"), true, 2));
  ASSERT_TRUE(room_call && node_call);
  const Decision decision = MakeDecision(goal_, 4, {1.25, -3.5}, 1);
  auto id = decisions_->RecordDecision(
      decision, {{.call = *room_call, .role = "room"}, {.call = *node_call, .role = "node"}});
  ASSERT_TRUE(id) << ToString(id.error());
  auto back = decisions_->GetDecision(*id);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->goal, goal_);
  EXPECT_EQ(back->reasoners, decision.reasoners);
  EXPECT_EQ(back->judge, decision.judge);
  EXPECT_EQ(back->room, decision.room);
  EXPECT_EQ(back->node, decision.node);
  EXPECT_EQ(back->position, decision.position);
  EXPECT_EQ(back->alternatives, decision.alternatives);
  EXPECT_EQ(back->reasoning, decision.reasoning);
  EXPECT_EQ(back->template_version, decision.template_version);
  EXPECT_EQ(back->num_calls, 2);
  EXPECT_EQ(back->status, DecisionStatus::kOk);
  EXPECT_FALSE(back->stale);
  EXPECT_FALSE(back->verdict.has_value());
  ASSERT_EQ(back->calls.size(), 2u);
  EXPECT_EQ(back->calls[1], (DecisionCallLink{.call = *node_call, .role = "node"}));
  EXPECT_EQ(back->map_sha256, bundle_->GetMapSummary(map_)->content_sha256);
  auto by_key = decisions_->FindDecisionByKey(decision.decision_key);
  ASSERT_TRUE(by_key);
  ASSERT_TRUE(by_key->has_value());
  EXPECT_EQ((*by_key)->id, *id);
}

TEST_F(DecisionStoreTest, ErrorsAreNeverCachedAsDecisions) {
  Decision no_position = MakeDecision(goal_, 1, {});
  no_position.position.reset();
  auto bad = decisions_->RecordDecision(no_position, {});
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(bad.error().message.find("decision.position"), std::string::npos);

  Decision failed_without_text = MakeDecision(goal_, 1, {});
  failed_without_text.status = DecisionStatus::kFailed;
  EXPECT_FALSE(decisions_->RecordDecision(failed_without_text, {}));

  Decision bad_node = MakeDecision(goal_, 999, {0, 0});
  auto node_error = decisions_->RecordDecision(bad_node, {});
  ASSERT_FALSE(node_error);
  EXPECT_NE(node_error.error().message.find("decision.node 999"), std::string::npos);

  auto missing_call = decisions_->RecordDecision(MakeDecision(goal_, 1, {0, 0}),
                                                 {{.call = CallId{77}, .role = "room"}});
  ASSERT_FALSE(missing_call);
  EXPECT_EQ(missing_call.error().code, ErrorCode::kNotFound);
  auto decisions = decisions_->ListDecisions(map_);
  ASSERT_TRUE(decisions);
  EXPECT_TRUE(decisions->empty()) << "a failed RecordDecision must leave nothing behind";

  // A recorded failure is stored, but never answers a waypoint lookup.
  Decision failure;
  failure.goal = goal_;
  failure.strategy = "two_stage";
  failure.status = DecisionStatus::kFailed;
  failure.error = "answer 'Room 9' is out of range after 2 corrections";
  ASSERT_TRUE(decisions_->RecordDecision(failure, {}));
  auto lookup = decisions_->WaypointLookup(map_, goal_);
  ASSERT_FALSE(lookup);
  EXPECT_EQ(lookup.error().code, ErrorCode::kNotFound);
}

TEST_F(DecisionStoreTest, RecordDecisionWithCallsIsOneTransaction) {
  std::vector<std::pair<CallRecord, std::string>> calls = {
      {MakeCall(Sha256Hex("a"), true, 1), "room"}, {MakeCall(Sha256Hex("b"), true, 2), "node"}};
  Decision broken = MakeDecision(goal_, 999, {0, 0});
  ASSERT_FALSE(decisions_->RecordDecisionWithCalls(broken, calls));
  auto a = calls_->FindCall(Sha256Hex("a"));
  ASSERT_TRUE(a);
  EXPECT_FALSE(a->has_value()) << "calls of a failed decision write were rolled back";
  auto id = decisions_->RecordDecisionWithCalls(MakeDecision(goal_, 2, {1, 1}), calls);
  ASSERT_TRUE(id) << ToString(id.error());
  auto back = decisions_->GetDecision(*id);
  ASSERT_EQ(back->calls.size(), 2u);
  EXPECT_EQ(calls_->GetCall(back->calls[0].call)->cache_key, Sha256Hex("a"));
}

TEST_F(DecisionStoreTest, WaypointPrecedenceOverrideThenApprovedThenLatestOk) {
  const DecisionId approved = Record(MakeDecision(goal_, 1, {1, 1}));
  const DecisionId latest = Record(MakeDecision(goal_, 2, {2, 2}));
  auto waypoint = decisions_->WaypointLookup(map_, goal_);
  ASSERT_TRUE(waypoint) << ToString(waypoint.error());
  EXPECT_EQ(waypoint->source, WaypointSource::kDecision);
  EXPECT_EQ(waypoint->decision, latest);
  EXPECT_EQ(waypoint->node, NodeId{2});

  ASSERT_TRUE(review_->SetVerdict(approved, Verdict::kApprove, "looks right"));
  waypoint = decisions_->WaypointLookup(map_, goal_);
  ASSERT_TRUE(waypoint);
  EXPECT_EQ(waypoint->source, WaypointSource::kApproved);
  EXPECT_EQ(waypoint->decision, approved);
  EXPECT_EQ(waypoint->position, (Point2{1, 1}));

  // Rejecting the approved one falls back to the latest ok decision.
  ASSERT_TRUE(review_->SetVerdict(approved, Verdict::kReject));
  waypoint = decisions_->WaypointLookup(map_, goal_);
  ASSERT_TRUE(waypoint);
  EXPECT_EQ(waypoint->source, WaypointSource::kDecision);
  EXPECT_EQ(waypoint->decision, latest);

  ASSERT_TRUE(review_->SetVerdict(latest, Verdict::kReject));
  EXPECT_FALSE(decisions_->WaypointLookup(map_, goal_));

  // A human override beats everything; its position is the node's.
  auto override_row = review_->OverrideNode(goal_, NodeId{5}, latest, "the bed is by the window");
  ASSERT_TRUE(override_row) << ToString(override_row.error());
  EXPECT_EQ(override_row->position, map_sample_.nodes[5].position);
  ASSERT_TRUE(review_->SetVerdict(approved, Verdict::kApprove));
  waypoint = decisions_->WaypointLookup(map_, goal_);
  ASSERT_TRUE(waypoint);
  EXPECT_EQ(waypoint->source, WaypointSource::kOverride);
  EXPECT_EQ(waypoint->node, NodeId{5});
  EXPECT_EQ(waypoint->room, map_sample_.nodes[5].room);
  EXPECT_EQ(waypoint->position, map_sample_.nodes[5].position);
  EXPECT_EQ(waypoint->decision, latest);

  ASSERT_TRUE(review_->ClearOverride(goal_));
  waypoint = decisions_->WaypointLookup(map_, goal_);
  ASSERT_TRUE(waypoint);
  EXPECT_EQ(waypoint->source, WaypointSource::kApproved);

  auto listed = decisions_->ListDecisions(map_);
  ASSERT_TRUE(listed);
  ASSERT_EQ(listed->size(), 2u);
  EXPECT_EQ((*listed)[0].verdict, Verdict::kApprove);
  EXPECT_EQ((*listed)[1].verdict, Verdict::kReject);

  auto bad_node = review_->OverrideNode(goal_, NodeId{1000});
  ASSERT_FALSE(bad_node);
  EXPECT_EQ(bad_node.error().code, ErrorCode::kInvalidArgument);
  auto other_goal = goals_->PutGoal(Goal{.map = map_, .kind = GoalKind::kObject, .text = "sofa"});
  auto wrong = review_->OverrideNode(*other_goal, NodeId{1}, latest);
  ASSERT_FALSE(wrong);
  EXPECT_EQ(wrong.error().code, ErrorCode::kInvalidArgument);
}

TEST_F(DecisionStoreTest, DecisionsOnOtherMapContentAreStale) {
  const DecisionId old = Record(MakeDecision(goal_, 1, {1, 1}));
  ASSERT_TRUE(review_->OverrideNode(goal_, NodeId{2}));
  ASSERT_TRUE(decisions_->WaypointLookup(map_, goal_));
  // Re-preprocessing gives new content under the same name and id.
  ASSERT_TRUE(bundle_->PutMap(MakeTestMap("ground", 8)));
  auto decision = decisions_->GetDecision(old);
  ASSERT_TRUE(decision);
  EXPECT_TRUE(decision->stale);
  auto override_row = review_->LatestOverride(goal_);
  ASSERT_TRUE(override_row);
  ASSERT_TRUE(override_row->has_value());
  EXPECT_TRUE((*override_row)->stale);
  auto lookup = decisions_->WaypointLookup(map_, goal_);
  ASSERT_FALSE(lookup);
  EXPECT_EQ(lookup.error().code, ErrorCode::kNotFound);
  auto by_key = decisions_->FindDecisionByKey(MakeDecision(goal_, 1, {}).decision_key);
  ASSERT_TRUE(by_key);
  EXPECT_FALSE(by_key->has_value());
  const DecisionId fresh = Record(MakeDecision(goal_, 3, {3, 3}));
  lookup = decisions_->WaypointLookup(map_, goal_);
  ASSERT_TRUE(lookup);
  EXPECT_EQ(lookup->decision, fresh);
}

TEST_F(DecisionStoreTest, EveryEditWritesAnAuditRow) {
  const DecisionId decision = Record(MakeDecision(goal_, 1, {1, 1}));
  ASSERT_TRUE(review_->SetVerdict(decision, Verdict::kApprove, "ok"));
  ASSERT_TRUE(review_->SetVerdict(decision, Verdict::kReject, "changed my mind"));
  ASSERT_TRUE(review_->OverrideNode(goal_, NodeId{3}, decision));
  ASSERT_TRUE(review_->RenameRoom(map_, RoomId{1}, "Master <bedroom>"));
  ASSERT_TRUE(review_->SetRoomType(map_, RoomId{1}, "bedroom"));
  ASSERT_TRUE(review_->AddNote(map_, "room:1", "window faces east"));
  auto audit = review_->ListAudit(map_);
  ASSERT_TRUE(audit);
  ASSERT_EQ(audit->size(), 6u);
  const std::string d = "decision:" + std::to_string(decision.value);
  EXPECT_EQ((*audit)[0].what, "verdict");
  EXPECT_EQ((*audit)[0].target, d);
  EXPECT_EQ((*audit)[0].old_value, "");
  EXPECT_EQ((*audit)[0].new_value, "approve");
  EXPECT_EQ((*audit)[0].note, "ok");
  EXPECT_EQ((*audit)[1].old_value, "approve");
  EXPECT_EQ((*audit)[1].new_value, "reject");
  EXPECT_EQ((*audit)[2].what, "override");
  EXPECT_EQ((*audit)[2].old_value, "node:1");
  EXPECT_EQ((*audit)[2].new_value, "node:3");
  EXPECT_EQ((*audit)[3].what, "room.name");
  EXPECT_EQ((*audit)[3].old_value, "room 2");
  EXPECT_EQ((*audit)[3].new_value, "Master <bedroom>");
  EXPECT_EQ((*audit)[4].what, "room.type");
  EXPECT_EQ((*audit)[4].old_value, "");
  EXPECT_EQ((*audit)[4].new_value, "bedroom");
  EXPECT_EQ((*audit)[5].what, "note");
  for (const AuditEntry& entry : *audit) {
    EXPECT_EQ(entry.created_utc.size(), 24u);
    EXPECT_EQ(entry.created_utc.back(), 'Z');
  }
  auto map = bundle_->GetMap(map_);
  ASSERT_TRUE(map);
  EXPECT_EQ(map->rooms[1].name, "Master <bedroom>");
  EXPECT_EQ(map->rooms[1].type, "bedroom");
  auto notes = review_->ListNotes(map_);
  ASSERT_TRUE(notes);
  ASSERT_EQ(notes->size(), 1u);
  EXPECT_EQ((*notes)[0].text, "window faces east");
  // A rename of a room that does not exist is refused and leaves no audit row.
  auto bad = review_->RenameRoom(map_, RoomId{40}, "x");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(review_->ListAudit(map_)->size(), 6u);
}

TEST_F(DecisionStoreTest, MergeReassignsNodesLabelsAdjacencyAndMarksDecisions) {
  // Rooms 0-1-2 in a chain (adjacency 0-1 and 1-2). Merge room 2 into room 1.
  const DecisionId in_merged = Record(MakeDecision(goal_, 6, {1, 1}, 2));
  const DecisionId in_kept = Record(MakeDecision(goal_, 3, {1, 1}, 1));
  const DecisionId elsewhere = Record(MakeDecision(goal_, 0, {1, 1}, 0));
  const PolygonWithHoles2 union_polygon{.outer = {{{1, 0}, {3, 0}, {3, 1}, {1, 1}}}};
  // The geometry is preprocess's (preprocess::MergeRooms); the store persists its result.
  auto stored = bundle_->GetMap(map_);
  ASSERT_TRUE(stored);
  auto merged_site = preprocess::MergeRooms(*stored, RoomId{1}, RoomId{2}, union_polygon);
  ASSERT_TRUE(merged_site) << ToString(merged_site.error());
  auto moved = review_->MergeRooms(map_, RoomId{1}, RoomId{2}, *merged_site, "one open space");
  ASSERT_TRUE(moved) << ToString(moved.error());
  EXPECT_EQ(*moved, 3);
  auto map = bundle_->GetMap(map_);
  ASSERT_TRUE(map);
  for (std::size_t i = 0; i < map->nodes.size(); ++i) {
    const RoomId before = map_sample_.nodes[i].room;
    EXPECT_EQ(map->nodes[i].room, before == RoomId{2} ? RoomId{1} : before) << i;
  }
  for (std::size_t i = 0; i < map->room_labels.data.size(); ++i) {
    const std::int32_t before = map_sample_.room_labels.data[i];
    EXPECT_EQ(map->room_labels.data[i], before == 3 ? 2 : before);
  }
  ASSERT_EQ(map->rooms.size(), 3u);
  EXPECT_EQ(map->rooms[1].polygon, union_polygon);
  EXPECT_DOUBLE_EQ(map->rooms[1].area_m2,
                   map_sample_.rooms[1].area_m2 + map_sample_.rooms[2].area_m2);
  EXPECT_EQ(map->rooms[2].area_m2, 0.0);
  EXPECT_TRUE(map->rooms[2].polygon.outer.vertices.empty());
  ASSERT_EQ(map->adjacency.size(), 1u);
  EXPECT_EQ(map->adjacency[0].a, RoomId{0});
  EXPECT_EQ(map->adjacency[0].b, RoomId{1});
  EXPECT_EQ(map->adjacency[0].doors, map_sample_.adjacency[0].doors);
  EXPECT_EQ(*review_->MergedInto(map_, RoomId{2}), std::optional<RoomId>(RoomId{1}));
  EXPECT_EQ(*review_->MergedInto(map_, RoomId{1}), std::optional<RoomId>());
  EXPECT_TRUE(decisions_->GetDecision(in_merged)->needs_rereasoning);
  EXPECT_TRUE(decisions_->GetDecision(in_kept)->needs_rereasoning);
  EXPECT_FALSE(decisions_->GetDecision(elsewhere)->needs_rereasoning);
  auto audit = review_->ListAudit(map_);
  ASSERT_TRUE(audit);
  ASSERT_EQ(audit->size(), 1u);
  EXPECT_EQ((*audit)[0].what, "room.merge");
  EXPECT_EQ((*audit)[0].target, "room:2");
  EXPECT_NE((*audit)[0].new_value.find("nodes moved 3; decisions marked 2"), std::string::npos)
      << (*audit)[0].new_value;
  EXPECT_TRUE(bundle_->IntegrityCheck());
  // Merging again, or into itself, is refused.
  EXPECT_FALSE(review_->MergeRooms(map_, RoomId{1}, RoomId{2}, *merged_site));
  EXPECT_FALSE(review_->MergeRooms(map_, RoomId{0}, RoomId{0}, *merged_site));
  EXPECT_FALSE(review_->MergeRooms(map_, RoomId{0}, RoomId{9}, *merged_site));
  EXPECT_EQ(review_->ListAudit(map_)->size(), 1u);
}

TEST(DecisionStore, ReadOnlyBundleRefusesEveryWrite) {
  const fs::path path = ScratchDir("db") / "site.db";
  ASSERT_TRUE(WriteNewBundle(path, {MakeTestMap("ground")}));
  GoalId goal;
  DecisionId decision;
  {
    auto bundle = Bundle::Open(path, OpenMode::kReadWrite);
    ASSERT_TRUE(bundle);
    DecisionLog decision_log(*bundle);
    GoalStore goal_store(*bundle);
    goal = *goal_store.PutGoal(Goal{.map = MapId{1}, .kind = GoalKind::kObject, .text = "bed"});
    decision = *decision_log.RecordDecision(MakeDecision(goal, 1, {1, 2}), {});
  }
  auto bundle = Bundle::Open(path, OpenMode::kReadOnly);
  ASSERT_TRUE(bundle);
  ReviewEdits review_edits(*bundle);
  DecisionLog decision_log(*bundle);
  GoalStore goal_store(*bundle);
  CallLog call_log(*bundle);
  auto waypoint = decision_log.WaypointLookup(MapId{1}, goal);
  ASSERT_TRUE(waypoint) << ToString(waypoint.error());
  EXPECT_EQ(waypoint->position, (Point2{1, 2}));
  auto expect_denied = [](const auto& result) {
    ASSERT_FALSE(result);
    EXPECT_EQ(result.error().code, ErrorCode::kPermissionDenied);
  };
  expect_denied(
      goal_store.PutGoal(Goal{.map = MapId{1}, .kind = GoalKind::kObject, .text = "sofa"}));
  expect_denied(call_log.RecordCall(MakeCall("k", true)));
  expect_denied(decision_log.RecordDecision(MakeDecision(goal, 1, {1, 2}), {}));
  expect_denied(review_edits.SetVerdict(decision, Verdict::kApprove));
  expect_denied(review_edits.OverrideNode(goal, NodeId{1}));
  expect_denied(review_edits.RenameRoom(MapId{1}, RoomId{0}, "x"));
  expect_denied(review_edits.MergeRooms(MapId{1}, RoomId{0}, RoomId{1}, SiteMap{}));
  expect_denied(review_edits.AddNote(MapId{1}, "map", "x"));
}

TEST(DecisionStore, ConcurrentEditsFromTwoConnectionsNeverCorrupt) {
  const fs::path path = ScratchDir("db") / "site.db";
  ASSERT_TRUE(WriteNewBundle(path, {MakeTestMap("ground")}));
  GoalId goal;
  std::vector<DecisionId> decisions;
  {
    auto bundle = Bundle::Open(path, OpenMode::kReadWrite);
    DecisionLog decision_log(*bundle);
    GoalStore goal_store(*bundle);
    goal = *goal_store.PutGoal(Goal{.map = MapId{1}, .kind = GoalKind::kObject, .text = "bed"});
    for (int i = 0; i < 4; ++i)
      decisions.push_back(*decision_log.RecordDecision(MakeDecision(goal, i, {1.0 * i, 0}), {}));
  }
  constexpr int kEdits = 150;
  std::atomic<int> failures{0};
  std::string first_error;
  auto worker = [&](int which) {
    auto bundle = Bundle::Open(path, OpenMode::kReadWrite);
    if (!bundle) {
      ++failures;
      return;
    }
    ReviewEdits review_edits(*bundle);
    DecisionLog decision_log(*bundle);
    for (int i = 0; i < kEdits; ++i) {
      Status status = OkStatus();
      switch (i % 4) {
        case 0:
          status = review_edits.SetVerdict(decisions[static_cast<std::size_t>(i / 4 % 4)],
                                           which == 0 ? Verdict::kApprove : Verdict::kReject);
          break;
        case 1: {
          auto r = review_edits.OverrideNode(goal, NodeId{(i + which) % 9});
          if (!r) status = r.error();
          break;
        }
        case 2:
          status = review_edits.RenameRoom(
              MapId{1}, RoomId{which},
              "tab " + std::to_string(which) + " edit " + std::to_string(i));
          break;
        case 3: {
          auto r = decision_log.RecordDecisionWithCalls(
              MakeDecision(goal, which, {0, 0}),
              {{MakeCall(Sha256Hex(std::to_string(which * 1000 + i)), true, i), "room"}});
          if (!r) status = r.error();
          break;
        }
      }
      if (!status) {
        if (failures++ == 0) first_error = ToString(status.error());
      }
      auto lookup = decision_log.WaypointLookup(MapId{1}, goal);
      if (!lookup && i > 2) {
        if (failures++ == 0) first_error = ToString(lookup.error());
      }
    }
  };
  std::thread a(worker, 0);
  std::thread b(worker, 1);
  a.join();
  b.join();
  EXPECT_EQ(failures.load(), 0) << first_error;
  auto bundle = Bundle::Open(path, OpenMode::kReadOnly);
  ASSERT_TRUE(bundle);
  EXPECT_TRUE(bundle->IntegrityCheck());
  ReviewEdits review_edits(*bundle);
  DecisionLog decision_log(*bundle);
  auto audit = review_edits.ListAudit(MapId{1});
  ASSERT_TRUE(audit);
  // Every verdict, override and rename of both writers is in the audit trail.
  int expected = 0;
  for (int i = 0; i < kEdits; ++i) expected += (i % 4 == 3) ? 0 : 1;
  EXPECT_EQ(static_cast<int>(audit->size()), 2 * expected);
  auto all = decision_log.ListDecisions(MapId{1});
  ASSERT_TRUE(all);
  EXPECT_EQ(all->size(), 4u + 2u * static_cast<std::size_t>(kEdits / 4));
  auto map = bundle->GetMap(MapId{1});
  ASSERT_TRUE(map);
  EXPECT_EQ(map->rooms[0].name.rfind("tab 0 edit", 0), 0u);
  EXPECT_EQ(map->rooms[1].name.rfind("tab 1 edit", 0), 0u);
}

TEST(DecisionStore, TwoProcessesWritingOneBundleNeverSeeBusyErrors) {
  const fs::path path = ScratchDir("db") / "site.db";
  ASSERT_TRUE(WriteNewBundle(path, {MakeTestMap("ground")}));
  constexpr int kPerProcess = 120;
  std::vector<pid_t> children;
  for (int which = 0; which < 2; ++which) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      auto bundle = Bundle::Open(path, OpenMode::kReadWrite);
      if (!bundle) _exit(2);
      ReviewEdits review_edits(*bundle);
      DecisionLog decision_log(*bundle);
      GoalStore goal_store(*bundle);
      for (int i = 0; i < kPerProcess; ++i) {
        auto goal = goal_store.PutGoal(
            Goal{.map = MapId{1},
                 .kind = GoalKind::kObject,
                 .text = "p" + std::to_string(which) + " goal " + std::to_string(i % 10)});
        if (!goal) _exit(3);
        auto id = decision_log.RecordDecisionWithCalls(
            MakeDecision(*goal, i % 9, {1, 1}),
            {{MakeCall(Sha256Hex(std::to_string(which) + "/" + std::to_string(i)), true, i),
              "room"}});
        if (!id) _exit(4);
        if (!review_edits.SetVerdict(*id, Verdict::kApprove)) _exit(5);
      }
      _exit(0);
    }
    children.push_back(pid);
  }
  for (pid_t pid : children) {
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
  }
  auto bundle = Bundle::Open(path, OpenMode::kReadOnly);
  ASSERT_TRUE(bundle);
  EXPECT_TRUE(bundle->IntegrityCheck());
  ReviewEdits review_edits(*bundle);
  DecisionLog decision_log(*bundle);
  GoalStore goal_store(*bundle);
  EXPECT_EQ(decision_log.ListDecisions(MapId{1})->size(), 2u * kPerProcess);
  EXPECT_EQ(goal_store.ListGoals(MapId{1})->size(), 20u);
  EXPECT_EQ(review_edits.ListAudit(MapId{1})->size(), 2u * kPerProcess);
}

TEST(DecisionStore, DeleteMapRemovesItsGoalsDecisionsAndReviews) {
  auto bundle = Bundle::Open(":memory:", OpenMode::kCreate);
  ASSERT_TRUE(bundle);
  auto ground = bundle->PutMap(MakeTestMap("ground"));
  auto first = bundle->PutMap(MakeTestMap("first", 2));
  ReviewEdits review_edits(*bundle);
  DecisionLog decision_log(*bundle);
  GoalStore goal_store(*bundle);
  for (MapId map : {*ground, *first}) {
    auto goal = goal_store.PutGoal(Goal{.map = map, .kind = GoalKind::kObject, .text = "bed"});
    auto decision = decision_log.RecordDecisionWithCalls(
        MakeDecision(*goal, 1, {1, 1}),
        {{MakeCall(Sha256Hex(std::to_string(map.value)), true), "room"}});
    ASSERT_TRUE(decision);
    ASSERT_TRUE(review_edits.SetVerdict(*decision, Verdict::kApprove));
    ASSERT_TRUE(review_edits.OverrideNode(*goal, NodeId{2}));
    ASSERT_TRUE(review_edits.AddNote(map, "map", "note"));
  }
  ASSERT_TRUE(bundle->DeleteMap(*ground));
  EXPECT_TRUE(bundle->IntegrityCheck());
  EXPECT_EQ(bundle->ListMaps()->size(), 1u);
  EXPECT_TRUE(goal_store.ListGoals(*ground)->empty());
  EXPECT_TRUE(decision_log.ListDecisions(*ground)->empty());
  EXPECT_TRUE(review_edits.ListAudit(*ground)->empty());
  EXPECT_EQ(decision_log.ListDecisions(*first)->size(), 1u);
  EXPECT_EQ(review_edits.ListAudit(*first)->size(), 3u);
  auto again = bundle->DeleteMap(*ground);
  ASSERT_FALSE(again);
  EXPECT_EQ(again.error().code, ErrorCode::kNotFound);
}

// kill -9 in the middle of a batch: the bundle stays intact and every decision that exists
// has all of its call links.
TEST(DecisionStore, KillNineMidBatchLeavesNoHalfWrittenDecision) {
  const fs::path path = ScratchDir("db") / "site.db";
  ASSERT_TRUE(WriteNewBundle(path, {MakeTestMap("ground")}));
  constexpr int kCallsPerDecision = 3;
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto bundle = Bundle::Open(path, OpenMode::kReadWrite);
    if (!bundle) _exit(2);
    DecisionLog decision_log(*bundle);
    GoalStore goal_store(*bundle);
    CallLog call_log(*bundle);
    for (int i = 0;; ++i) {
      auto goal = goal_store.PutGoal(
          Goal{.map = MapId{1}, .kind = GoalKind::kObject, .text = "goal " + std::to_string(i)});
      if (!goal) _exit(3);
      std::vector<std::pair<CallRecord, std::string>> calls;
      for (int c = 0; c < kCallsPerDecision; ++c) {
        CallRecord call = MakeCall(Sha256Hex(std::to_string(i) + "/" + std::to_string(c)), true, i);
        call.response_body.assign(20000, 'r');  // Bigger writes widen the window for the kill.
        calls.emplace_back(std::move(call), "stage " + std::to_string(c));
      }
      // Half of the decisions link calls recorded earlier in their own transactions.
      if (i % 2 == 0) {
        if (!decision_log.RecordDecisionWithCalls(MakeDecision(*goal, i % 9, {1, 1}), calls))
          _exit(4);
      } else {
        std::vector<DecisionCallLink> links;
        for (auto& [call, role] : calls) {
          auto id = call_log.RecordCall(call);
          if (!id) _exit(5);
          links.push_back({.call = *id, .role = role});
        }
        if (!decision_log.RecordDecision(MakeDecision(*goal, i % 9, {1, 1}), links)) _exit(6);
      }
    }
  }
  // Parent: wait until the child has written a good number of decisions, then SIGKILL it.
  {
    auto bundle = Bundle::Open(path, OpenMode::kReadOnly);
    ASSERT_TRUE(bundle);
    DecisionLog decision_log(*bundle);
    for (int polls = 0; polls < 600; ++polls) {
      auto decisions = decision_log.ListDecisions(MapId{1});
      ASSERT_TRUE(decisions) << ToString(decisions.error());
      if (decisions->size() >= 40) break;
      int status = 0;
      ASSERT_EQ(waitpid(child, &status, WNOHANG), 0) << "writer exited early with " << status;
      usleep(50'000);
    }
  }
  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));

  auto bundle = Bundle::Open(path, OpenMode::kReadWrite);  // Recovers the WAL.
  ASSERT_TRUE(bundle) << ToString(bundle.error());
  EXPECT_TRUE(bundle->IntegrityCheck()) << ToString(bundle->IntegrityCheck().error());
  DecisionLog decision_log(*bundle);
  GoalStore goal_store(*bundle);
  CallLog call_log(*bundle);
  auto decisions = decision_log.ListDecisions(MapId{1});
  ASSERT_TRUE(decisions);
  EXPECT_GE(decisions->size(), 40u);
  for (const Decision& decision : *decisions) {
    ASSERT_EQ(decision.calls.size(), static_cast<std::size_t>(kCallsPerDecision))
        << decision.id.value;
    EXPECT_EQ(decision.num_calls, kCallsPerDecision);
    for (const DecisionCallLink& link : decision.calls) {
      auto call = call_log.GetCall(link.call);
      ASSERT_TRUE(call) << ToString(call.error());
      EXPECT_EQ(call->response_body.size(), 20000u);
    }
  }
  // A rerun resumes: it can keep writing.
  auto goal = goal_store.PutGoal(Goal{.map = MapId{1}, .kind = GoalKind::kObject, .text = "after"});
  ASSERT_TRUE(goal);
  EXPECT_TRUE(decision_log.RecordDecision(MakeDecision(*goal, 1, {1, 1}), {}));
}

}  // namespace
}  // namespace reasonnavi::cache
