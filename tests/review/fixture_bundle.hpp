// Writes the review fixture bundle: MakeFixtureSite() floors plus goals and decisions stored
// through cache's GoalStore and DecisionLog, shaped like what `reasonnavi reason` records:
//   - "bed" (object), decided by builtin:prior (the network-free baseline, no calls);
//   - "the blue armchair by the window" (text), an ensemble of two MLLMs whose candidates
//     disagree, settled by a judge; recorded calls carry the sha256 of each image sent
//     (renders, and the BLUE/RED crops made with preprocess::MarkCandidate);
//   - a text goal with HTML and script in it (builtin:prior);
//   - "toilet" (object), a failed decision.
// The calls are recorded replies (fixtures), not results of this code under test.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "fixture_site.hpp"
#include "reasonnavi/cache/bundle.hpp"
#include "reasonnavi/cache/decision_store.hpp"
#include "reasonnavi/core/hash.hpp"
#include "reasonnavi/preprocess/render.hpp"

namespace reasonnavi::testing {

inline constexpr const char* kHostileGoalText =
    "<b>bold</b> armchair <img src=x onerror=\"window.__xss=3\"><script>window.__xss=4</script>";

// Adds a crop and a numbered-nodes render per room (the plan itself, which is enough for the
// review page and for MarkCandidate).
inline void AddRoomRenders(SiteMap& site) {
  for (const Room& room : site.rooms) {
    for (RenderKind kind : {RenderKind::kRoomCrop, RenderKind::kRoomNodes}) {
      Render r = site.renders.front();
      r.kind = kind;
      r.room = room.id;
      site.renders.push_back(r);
    }
  }
}

inline cache::CallRecord FixtureCall(const std::string& key, const std::string& provider,
                                     const std::string& model, const std::string& prompt,
                                     const std::vector<std::string>& image_shas,
                                     const std::string& answer, std::int64_t latency_ms,
                                     std::int64_t tokens_in, std::int64_t tokens_out) {
  std::string images;
  for (const std::string& sha : image_shas) {
    images += std::string(images.empty() ? "" : ",") +
              R"({"type":"image_url","image_url":{"url":"sha256:)" + sha + R"("}})";
  }
  cache::CallRecord call;
  call.cache_key = Sha256Hex(key);
  call.outcome = cache::CallOutcome::kAnswered;
  call.provider = provider;
  call.endpoint = "http://127.0.0.1:9/v1/chat/completions";
  call.model_requested = model;
  call.model_reported = model + "-2026-01-01";
  call.request_json = R"({"model":")" + model + R"(","messages":[{"role":"user","content":[)" +
                      R"({"type":"text","text":")" + prompt + R"("},)" + images + "]}]}";
  call.response_body = R"({"choices":[{"finish_reason":"stop"}]})";
  call.http_status = 200;
  call.latency_ms = latency_ms;
  call.tokens_in = tokens_in;
  call.tokens_out = tokens_out;
  call.finish = cache::FinishReason::kStop;
  call.finish_raw = "stop";
  call.request_id = "req-" + call.cache_key.substr(0, 8);
  call.text = answer;
  return call;
}

inline Status AddFixtureDecisions(cache::Bundle& bundle, MapId map, const SiteMap& site) {
  cache::GoalStore goals(bundle);
  cache::DecisionLog store(bundle);
  auto node_in = [&site](std::int64_t room, int number) -> const NavNode& {
    for (const NavNode& n : site.nodes) {
      if (n.room.value == room && n.number == number) return n;
    }
    return site.nodes.front();
  };
  const std::string overview_sha = Sha256Hex(site.renders[0].png);
  const std::string crop_sha = Sha256Hex(site.renders[1].png);

  // 1. builtin:prior, object goal.
  RN_ASSIGN_OR_RETURN(GoalId bed,
                      goals.PutGoal({.map = map, .kind = GoalKind::kObject, .text = "bed"}));
  const NavNode& bed_node = node_in(1, 2);
  cache::Decision prior{.goal = bed,
                        .strategy = "two_stage",
                        .reasoners = {"builtin:prior"},
                        .room = RoomId{1},
                        .node = bed_node.id,
                        .position = bed_node.position,
                        .reasoning =
                            "builtin:prior: 'bed' is most likely in a bedroom (prior "
                            "0.92); room 2 is named 'Bedroom'. Node 2 has the largest "
                            "visible free area (9.8 m^2) within 3 m.",
                        .template_version = "prior-v1"};
  RN_RETURN_IF_ERROR(store.RecordDecision(prior, {}));

  // 2. Ensemble with a judge.
  RN_ASSIGN_OR_RETURN(GoalId chair, goals.PutGoal({.map = map,
                                                   .kind = GoalKind::kText,
                                                   .text = "the blue armchair by the window"}));
  const NavNode& blue_node = node_in(0, 3);
  const NavNode& red_node = node_in(1, 4);
  const Render* crop0 = nullptr;
  const Render* crop1 = nullptr;
  for (const Render& r : site.renders) {
    if (r.kind == RenderKind::kRoomCrop && r.room.value == 0) crop0 = &r;
    if (r.kind == RenderKind::kRoomCrop && r.room.value == 1) crop1 = &r;
  }
  RN_ASSIGN_OR_RETURN(EncodedImage blue, preprocess::MarkCandidate(*crop0, blue_node.position,
                                                                   preprocess::MarkerColor::kBlue));
  RN_ASSIGN_OR_RETURN(EncodedImage red, preprocess::MarkCandidate(*crop1, red_node.position,
                                                                  preprocess::MarkerColor::kRed));
  std::vector<std::pair<cache::CallRecord, std::string>> calls;
  const std::string m = site.name;
  calls.emplace_back(
      FixtureCall(m + "a1", "openai", "gpt-4o", "Which room? Answer Room X.", {overview_sha},
                  "A kitchen often has an armchair by the "
                  "window.\nRoom 1",
                  1840, 1210, 96),
      "reasoner:openai/gpt-4o");
  calls.emplace_back(
      FixtureCall(m + "a2", "openai", "gpt-4o", "Which node? Answer node X.", {crop_sha, crop_sha},
                  "Node 3 faces the window.\nnode 3", 1620, 1530, 71),
      "reasoner:openai/gpt-4o");
  calls.emplace_back(
      FixtureCall(m + "b1", "gemini", "gemini-2.5-pro", "Which room? Room X.", {overview_sha},
                  "Armchairs are in bedrooms here.\n**Room 2**", 2310, 1302, 240),
      "reasoner:gemini/gemini-2.5-pro");
  calls.emplace_back(
      FixtureCall(m + "b2", "gemini", "gemini-2.5-pro", "Which node? node X.", {crop_sha, crop_sha},
                  "The window is east.\nNode 4.", 2050, 1610, 188),
      "reasoner:gemini/gemini-2.5-pro");
  calls.emplace_back(FixtureCall(m + "j", "openai", "gpt-5", "BLUE or RED? Decision: Model N",
                                 {Sha256Hex(blue), Sha256Hex(red)},
                                 "RED is next to the window.\nDecision: Model 2", 3120, 2011, 410),
                     "judge");
  cache::Decision ensemble{.goal = chair,
                           .strategy = "two_stage",
                           .reasoners = {"openai/gpt-4o", "gemini/gemini-2.5-pro"},
                           .judge = "openai/gpt-5",
                           .room = RoomId{1},
                           .node = red_node.id,
                           .position = red_node.position,
                           .agreed = false,
                           .num_calls = 5,
                           .tokens_in = 7663,
                           .tokens_out = 1005,
                           .reasoning =
                               "[openai/gpt-4o] Node 3 faces the window.\n\n"
                               "[gemini/gemini-2.5-pro] The window is east.",
                           .template_version = "two-stage-v1"};
  RN_RETURN_IF_ERROR(store.RecordDecisionWithCalls(ensemble, calls));

  // 3. HTML and script in a goal text.
  RN_ASSIGN_OR_RETURN(
      GoalId hostile,
      goals.PutGoal({.map = map, .kind = GoalKind::kText, .text = kHostileGoalText}));
  const NavNode& hostile_node = node_in(2, 1);
  RN_RETURN_IF_ERROR(store.RecordDecision({.goal = hostile,
                                           .strategy = "two_stage",
                                           .reasoners = {"builtin:prior"},
                                           .room = RoomId{2},
                                           .node = hostile_node.id,
                                           .position = hostile_node.position,
                                           .reasoning = "<script>window.__xss=5</script>",
                                           .template_version = "prior-v1"},
                                          {}));

  // 4. A failed decision.
  RN_ASSIGN_OR_RETURN(GoalId toilet,
                      goals.PutGoal({.map = map, .kind = GoalKind::kObject, .text = "toilet"}));
  RN_RETURN_IF_ERROR(store.RecordDecision({.goal = toilet,
                                           .strategy = "two_stage",
                                           .reasoners = {"openai/gpt-4o"},
                                           .status = cache::DecisionStatus::kFailed,
                                           .error = "room answer 7 out of range 1..4 after one "
                                                    "corrective follow-up",
                                           .template_version = "two-stage-v1"},
                                          {}));
  return OkStatus();
}

inline Status WriteFixtureBundle(const std::filesystem::path& path, int floors) {
  static constexpr const char* kNames[] = {"ground", "first", "second", "third",
                                           "fourth", "fifth", "sixth",  "seventh"};
  std::vector<SiteMap> maps;
  for (int i = 0; i < floors; ++i) {
    maps.push_back(MakeFixtureSite(kNames[i], 0.0));
    AddRoomRenders(maps.back());
  }
  std::error_code ec;
  std::filesystem::remove(path, ec);
  RN_RETURN_IF_ERROR(cache::WriteNewBundle(path, maps));
  RN_ASSIGN_OR_RETURN(cache::Bundle bundle, cache::Bundle::Open(path, cache::OpenMode::kReadWrite));
  for (const SiteMap& site : maps) {
    RN_ASSIGN_OR_RETURN(MapId id, bundle.FindMap(site.name));
    RN_RETURN_IF_ERROR(AddFixtureDecisions(bundle, id, site));
  }
  return OkStatus();
}

}  // namespace reasonnavi::testing
