// Strategies (two-stage, single-stage, direct coordinates), bounded corrective follow-ups, the
// ensemble with agreement check and BLUE/RED discriminator tournament, and decision keys.
#include "reasonnavi/reasoning/reasoner.hpp"

#include <algorithm>
#include <functional>
#include <future>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "reasonnavi/core/hash.hpp"
#include "reasonnavi/preprocess/render.hpp"
#include "reasonnavi/reasoning/answer.hpp"
#include "reasonnavi/reasoning/prior.hpp"
#include "reasonnavi/reasoning/prompts.hpp"

namespace reasonnavi::reasoning {
namespace {

using nlohmann::json;

const Render* FindRender(const SiteMap& site, RenderKind kind, RoomId room) {
  for (const Render& r : site.renders) {
    if (r.kind == kind && (kind == RenderKind::kRoomsOverview || r.room == room)) return &r;
  }
  return nullptr;
}

Result<std::string> Fill(std::string_view name, const std::map<std::string, std::string>& values) {
  RN_ASSIGN_OR_RETURN(PromptTemplate t, GetPrompt(name));
  return RenderPrompt(t, values);
}

Result<std::string> GoalDescription(const GoalSpec& goal) {
  switch (goal.kind) {
    case GoalKind::kObject:
      return Fill("goal_object", {{"category", goal.category}});
    case GoalKind::kText:
      return Fill("goal_text", {{"text", goal.text}});
    case GoalKind::kImage:
      return Fill("goal_image",
                  {{"category_hint", goal.category.empty()
                                         ? std::string()
                                         : " (it is labelled \"" + goal.category + "\")"}});
  }
  return MakeError(ErrorCode::kInvalidArgument, "unknown goal kind");
}

std::string RoomTitle(const Room& room) {
  std::string title = "Room " + std::to_string(room.number);
  const std::string label = !room.name.empty() ? room.name : room.type;
  if (!label.empty()) title += " (" + label + ")";
  return title;
}

std::vector<const NavNode*> NodesOfRoom(const SiteMap& site, RoomId room) {
  std::vector<const NavNode*> nodes;
  for (const NavNode& n : site.nodes) {
    if (n.room == room) nodes.push_back(&n);
  }
  std::sort(nodes.begin(), nodes.end(),
            [](const NavNode* a, const NavNode* b) { return a->number < b->number; });
  return nodes;
}

const NavNode* NodeByNumber(const std::vector<const NavNode*>& nodes, int number) {
  for (const NavNode* n : nodes) {
    if (n->number == number) return n;
  }
  return nullptr;
}

const Room* RoomByNumber(const SiteMap& site, int number) {
  for (const Room& r : site.rooms) {
    if (r.number == number) return &r;
  }
  return nullptr;
}

// Shared state of one reasoner's conversations.
struct Session {
  const ModelConfig& model;
  const ReasonConfig& config;
  MllmClient& client;
  CallCache* cache;
  std::map<std::string, std::string> key_fields;
  std::vector<CallRecord>& calls;
};

// Sends `conversation`; `parse` returns "" when the final text is usable, else the problem. An
// unusable answer gets up to corrective_turns follow-ups in the same conversation. Returns the
// failure text ("" on success) and leaves the last usable text in `final_text`.
Result<std::string> Converse(Session& s, Conversation conversation, std::string_view format,
                             const std::function<std::string(const std::string&)>& parse,
                             std::string& final_text) {
  for (int turn = 0;; ++turn) {
    RN_ASSIGN_OR_RETURN(CallRecord call, s.client.Complete(s.model, conversation, s.key_fields,
                                                           s.cache, s.config.refresh));
    s.calls.push_back(call);
    std::string problem;
    switch (call.outcome) {
      case CallOutcome::kError:
        return "call failed: " + call.error;
      case CallOutcome::kBudgetExhausted:
        return std::string(
            "reasoning ate the budget (finish=length with empty text; raise "
            "max_output_tokens or lower the reasoning effort)");
      case CallOutcome::kRefused:
        return "the model refused (finish " + std::string(FinishReasonName(call.finish)) + ")";
      case CallOutcome::kEmpty:
        problem = "the reply was empty";
        break;
      case CallOutcome::kAnswered:
        problem = parse(call.text);
        break;
    }
    if (problem.empty()) {
      final_text = call.text;
      return std::string();
    }
    if (turn >= s.config.corrective_turns) return "unusable answer: " + problem;
    RN_ASSIGN_OR_RETURN(
        std::string follow_up,
        Fill("corrective", {{"problem", problem}, {"format", std::string(format)}}));
    conversation.turns.push_back(ChatTurn{.role = Role::kAssistant, .text = call.text});
    conversation.turns.push_back(ChatTurn{.role = Role::kUser, .text = follow_up});
  }
}

Result<ReasonerRun> TwoStage(const GoalSpec& goal, const SiteMap& site, Session& s,
                             const std::string& system, const std::string& goal_text) {
  ReasonerRun run;
  run.reasoner = s.model.name;
  const Render* overview = FindRender(site, RenderKind::kRoomsOverview, RoomId{});
  if (overview == nullptr) {
    return MakeError(ErrorCode::kFailedPrecondition, "map '", site.name,
                     "' has no rooms overview render (run reasonnavi preprocess)");
  }
  std::string room_list;
  for (const Room& r : site.rooms) room_list += (room_list.empty() ? "" : ", ") + RoomTitle(r);
  RN_ASSIGN_OR_RETURN(std::string stage1,
                      Fill("stage1_room", {{"goal", goal_text},
                                           {"room_count", std::to_string(site.rooms.size())},
                                           {"room_list", room_list}}));
  ChatTurn turn{.role = Role::kUser, .text = stage1, .images = {overview->png}};
  if (goal.kind == GoalKind::kImage) turn.images.push_back(goal.image_png);
  ParsedAnswer room_answer;
  const int room_count = static_cast<int>(site.rooms.size());
  std::string text;
  RN_ASSIGN_OR_RETURN(std::string failure,
                      Converse(
                          s, Conversation{.system = system, .turns = {turn}}, "\"Room X\"",
                          [&](const std::string& t) {
                            room_answer = ParseNumberedAnswer(t, "room", room_count);
                            if (room_answer.status != AnswerStatus::kOk) return room_answer.problem;
                            const Room* room = RoomByNumber(site, room_answer.value);
                            if (room == nullptr || NodesOfRoom(site, room->id).empty()) {
                              return "room " + std::to_string(room_answer.value) +
                                     " has no navigation nodes; choose another room";
                            }
                            return std::string();
                          },
                          text));
  if (!failure.empty()) {
    run.failure = "stage 1 (room): " + failure;
    return run;
  }
  const Room& room = *RoomByNumber(site, room_answer.value);
  run.candidate.room = room.id;
  for (int alt : room_answer.alternatives) {
    if (const Room* r = RoomByNumber(site, alt)) run.candidate.room_alternatives.push_back(r->id);
  }
  const Render* crop = FindRender(site, RenderKind::kRoomCrop, room.id);
  const Render* numbered = FindRender(site, RenderKind::kRoomNodes, room.id);
  if (crop == nullptr || numbered == nullptr) {
    return MakeError(ErrorCode::kFailedPrecondition, "map '", site.name,
                     "' has no crop renders for room ", room.number);
  }
  const auto nodes = NodesOfRoom(site, room.id);
  const int max_number = nodes.back()->number;
  RN_ASSIGN_OR_RETURN(std::string stage2,
                      Fill("stage2_node", {{"goal", goal_text},
                                           {"room_number", std::to_string(room.number)},
                                           {"node_count", std::to_string(max_number)}}));
  ChatTurn turn2{.role = Role::kUser, .text = stage2, .images = {crop->png, numbered->png}};
  if (goal.kind == GoalKind::kImage) turn2.images.push_back(goal.image_png);
  ParsedAnswer node_answer;
  RN_ASSIGN_OR_RETURN(failure,
                      Converse(
                          s, Conversation{.system = system, .turns = {turn2}}, "\"node X\"",
                          [&](const std::string& t) {
                            node_answer = ParseNumberedAnswer(t, "node", max_number);
                            if (node_answer.status != AnswerStatus::kOk) return node_answer.problem;
                            if (NodeByNumber(nodes, node_answer.value) == nullptr) {
                              return "node " + std::to_string(node_answer.value) +
                                     " is not in room " + std::to_string(room.number);
                            }
                            return std::string();
                          },
                          text));
  if (!failure.empty()) {
    run.failure = "stage 2 (node in room " + std::to_string(room.number) + "): " + failure;
    return run;
  }
  const NavNode* node = NodeByNumber(nodes, node_answer.value);
  run.candidate.node = node->id;
  run.candidate.position = node->position;
  for (int alt : node_answer.alternatives) {
    if (const NavNode* n = NodeByNumber(nodes, alt))
      run.candidate.node_alternatives.push_back(n->id);
  }
  run.candidate.text = text;
  run.ok = true;
  return run;
}

Result<ReasonerRun> SingleStage(const GoalSpec& goal, const SiteMap& site, Session& s,
                                const std::string& system, const std::string& goal_text) {
  ReasonerRun run;
  run.reasoner = s.model.name;
  const Render* overview = FindRender(site, RenderKind::kRoomsOverview, RoomId{});
  if (overview == nullptr) {
    return MakeError(ErrorCode::kFailedPrecondition, "map '", site.name,
                     "' has no overview render");
  }
  ChatTurn turn{.role = Role::kUser, .images = {overview->png}};
  std::string order;
  std::string counts;
  std::vector<int> nodes_per_room(site.rooms.size(), 0);
  int image_index = 2;
  for (const Room& r : site.rooms) {
    const auto nodes = NodesOfRoom(site, r.id);
    const Render* numbered = FindRender(site, RenderKind::kRoomNodes, r.id);
    if (nodes.empty() || numbered == nullptr) continue;
    nodes_per_room[static_cast<std::size_t>(r.number - 1)] = nodes.back()->number;
    turn.images.push_back(numbered->png);
    order += (order.empty() ? "" : ", ") + std::string("image ") + std::to_string(image_index++) +
             " = room " + std::to_string(r.number);
    counts += (counts.empty() ? "" : ", ") + RoomTitle(r) + ": " + std::to_string(nodes.size()) +
              " nodes";
  }
  if (goal.kind == GoalKind::kImage) turn.images.push_back(goal.image_png);
  RN_ASSIGN_OR_RETURN(turn.text,
                      Fill("single_stage", {{"goal", goal_text},
                                            {"room_count", std::to_string(site.rooms.size())},
                                            {"image_order", order},
                                            {"room_node_counts", counts}}));
  RoomNodeAnswer answer;
  std::string text;
  RN_ASSIGN_OR_RETURN(std::string failure,
                      Converse(
                          s, Conversation{.system = system, .turns = {turn}}, "\"Room R, node X\"",
                          [&](const std::string& t) {
                            answer = ParseRoomNodeAnswer(t, static_cast<int>(site.rooms.size()),
                                                         nodes_per_room);
                            if (answer.status != AnswerStatus::kOk) return answer.problem;
                            const Room* room = RoomByNumber(site, answer.room);
                            if (room == nullptr ||
                                NodeByNumber(NodesOfRoom(site, room->id), answer.node) == nullptr) {
                              return "room " + std::to_string(answer.room) + " has no node " +
                                     std::to_string(answer.node);
                            }
                            return std::string();
                          },
                          text));
  if (!failure.empty()) {
    run.failure = "single stage: " + failure;
    return run;
  }
  const Room* room = RoomByNumber(site, answer.room);
  const NavNode* node = NodeByNumber(NodesOfRoom(site, room->id), answer.node);
  run.candidate.room = room->id;
  run.candidate.node = node->id;
  run.candidate.position = node->position;
  run.candidate.text = text;
  run.ok = true;
  return run;
}

Result<ReasonerRun> Direct(const GoalSpec& goal, const SiteMap& site, Session& s,
                           const std::string& system, const std::string& goal_text) {
  ReasonerRun run;
  run.reasoner = s.model.name;
  const Render* overview = FindRender(site, RenderKind::kRoomsOverview, RoomId{});
  if (overview == nullptr) {
    return MakeError(ErrorCode::kFailedPrecondition, "map '", site.name,
                     "' has no overview render");
  }
  RN_ASSIGN_OR_RETURN(std::string prompt,
                      Fill("direct_coords", {{"goal", goal_text},
                                             {"width", std::to_string(overview->width)},
                                             {"height", std::to_string(overview->height)}}));
  ChatTurn turn{.role = Role::kUser, .text = prompt, .images = {overview->png}};
  if (goal.kind == GoalKind::kImage) turn.images.push_back(goal.image_png);
  PointAnswer answer;
  std::string text;
  RN_ASSIGN_OR_RETURN(std::string failure,
                      Converse(
                          s, Conversation{.system = system, .turns = {turn}}, "\"Point: (u, v)\"",
                          [&](const std::string& t) {
                            answer = ParsePointAnswer(t, overview->width, overview->height);
                            return answer.status == AnswerStatus::kOk ? std::string()
                                                                      : answer.problem;
                          },
                          text));
  if (!failure.empty()) {
    run.failure = "direct coordinates: " + failure;
    return run;
  }
  const Point2 world = overview->pixel_to_world.Apply({answer.u, answer.v});
  RoomId room;
  if (auto cell = site.plan.grid.frame.WorldToCell(world);
      cell && site.room_labels.Contains(*cell) && site.room_labels.at(*cell) > 0) {
    room = RoomId{site.room_labels.at(*cell) - 1};
  }
  const NavNode* best = nullptr;
  double best_d = std::numeric_limits<double>::infinity();
  for (const NavNode& n : site.nodes) {
    const double d = Distance(n.position, world) + (room.valid() && n.room != room ? 1e6 : 0.0);
    if (d < best_d) {
      best_d = d;
      best = &n;
    }
  }
  if (best == nullptr) {
    return MakeError(ErrorCode::kFailedPrecondition, "map '", site.name, "' has no nodes");
  }
  run.candidate.room = room.valid() ? room : best->room;
  run.candidate.node = best->id;
  run.candidate.position = world;
  run.candidate.text = text;
  run.ok = true;
  return run;
}

json ModelKeyJson(const ModelConfig& m, const ReasonConfig& config) {
  if (m.is_builtin())
    return {{"api", "builtin"}, {"model", m.model}, {"sensor_range_m", config.sensor_range_m}};
  return {{"api", std::string(ApiKindName(m.api))},
          {"base_url", m.base_url},
          {"model", m.model},
          {"token_limit_field", m.token_limit_field},
          {"max_output_tokens", m.max_output_tokens},
          {"temperature", m.send_temperature ? json(m.temperature) : json(nullptr)},
          {"seed", m.seed ? json(*m.seed) : json(nullptr)},
          {"reasoning_effort", m.reasoning_effort},
          {"thinking_budget", m.thinking_budget ? json(*m.thinking_budget) : json(nullptr)},
          {"image_detail", m.image_detail},
          {"num_ctx", m.num_ctx}};
}

bool Agree(const Candidate& a, const Candidate& b, double radius_m) {
  return a.node == b.node || Distance(a.position, b.position) <= radius_m;
}

// The discriminator: BLUE crop for `a`, RED crop for `b`; returns 1 or 2, or a failure.
Result<std::pair<int, std::string>> Discriminate(const GoalSpec& goal, const SiteMap& site,
                                                 const Candidate& a, const Candidate& b, Session& s,
                                                 const std::string& system,
                                                 const std::string& goal_text) {
  const Render* crop_a = FindRender(site, RenderKind::kRoomCrop, a.room);
  const Render* crop_b = FindRender(site, RenderKind::kRoomCrop, b.room);
  if (crop_a == nullptr || crop_b == nullptr) {
    return MakeError(ErrorCode::kFailedPrecondition, "map '", site.name,
                     "' lacks a room crop render for the discriminator");
  }
  RN_ASSIGN_OR_RETURN(EncodedImage blue, preprocess::MarkCandidate(*crop_a, a.position,
                                                                   preprocess::MarkerColor::kBlue));
  RN_ASSIGN_OR_RETURN(EncodedImage red, preprocess::MarkCandidate(*crop_b, b.position,
                                                                  preprocess::MarkerColor::kRed));
  RN_ASSIGN_OR_RETURN(std::string prompt, Fill("discriminator", {{"goal", goal_text}}));
  ChatTurn turn{.role = Role::kUser, .text = prompt, .images = {std::move(blue), std::move(red)}};
  if (goal.kind == GoalKind::kImage) turn.images.push_back(goal.image_png);
  ParsedAnswer answer;
  std::string text;
  RN_ASSIGN_OR_RETURN(std::string failure, Converse(
                                               s, Conversation{.system = system, .turns = {turn}},
                                               "\"Decision: Model 1\" or \"Decision: Model 2\"",
                                               [&](const std::string& t) {
                                                 answer = ParseNumberedAnswer(t, "model", 2);
                                                 return answer.status == AnswerStatus::kOk
                                                            ? std::string()
                                                            : answer.problem;
                                               },
                                               text));
  if (!failure.empty()) return std::pair<int, std::string>(0, "discriminator: " + failure);
  return std::pair<int, std::string>(answer.value, text);
}

std::map<std::string, std::string> KeyFields(Strategy strategy, std::string_view map_hash) {
  return {
      {"templates", TemplateVersion(strategy)}, {"map", std::string(map_hash)}, {"sample", "0"}};
}

}  // namespace

std::string_view StrategyName(Strategy strategy) {
  switch (strategy) {
    case Strategy::kTwoStage:
      return "two_stage";
    case Strategy::kSingleStage:
      return "single_stage";
    case Strategy::kDirectCoordinates:
      return "direct";
  }
  return "two_stage";
}

Result<Strategy> ParseStrategy(std::string_view name) {
  if (name == "two_stage" || name == "two-stage") return Strategy::kTwoStage;
  if (name == "single_stage" || name == "single-stage") return Strategy::kSingleStage;
  if (name == "direct" || name == "direct_coordinates") return Strategy::kDirectCoordinates;
  return MakeError(ErrorCode::kInvalidArgument, "unknown strategy '", std::string(name),
                   "' (two_stage, single_stage, direct)");
}

Status Validate(const ReasonConfig& config) {
  if (config.reasoners.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "reasoners: at least one model is needed");
  }
  for (const ModelConfig& m : config.reasoners) RN_RETURN_IF_ERROR(Validate(m));
  if (config.judge) {
    if (config.judge->is_builtin()) {
      return MakeError(ErrorCode::kInvalidArgument, "judge: builtin:prior cannot judge candidates");
    }
    RN_RETURN_IF_ERROR(Validate(*config.judge));
  }
  if (!(config.agree_radius_m >= 0.0)) {
    return MakeError(ErrorCode::kInvalidArgument, "agree_radius_m must be >= 0");
  }
  if (config.corrective_turns < 0 || config.corrective_turns > 5) {
    return MakeError(ErrorCode::kInvalidArgument, "corrective_turns must be in 0..5, got ",
                     config.corrective_turns);
  }
  if (!(config.sensor_range_m > 0.0)) {
    return MakeError(ErrorCode::kInvalidArgument, "sensor_range_m must be > 0");
  }
  return OkStatus();
}

std::string TemplateVersion(Strategy strategy) {
  std::vector<std::string> names = {"system",     "goal_object", "goal_text",
                                    "goal_image", "corrective",  "discriminator"};
  switch (strategy) {
    case Strategy::kTwoStage:
      names.insert(names.end(), {"stage1_room", "stage2_node"});
      break;
    case Strategy::kSingleStage:
      names.push_back("single_stage");
      break;
    case Strategy::kDirectCoordinates:
      names.push_back("direct_coords");
      break;
  }
  std::string out;
  for (const std::string& n : names) {
    auto t = GetPrompt(n);
    if (!out.empty()) out.push_back(',');
    out += t ? t->id() : n + "@missing";
  }
  return out;
}

std::string GoalLabel(const GoalSpec& goal) {
  switch (goal.kind) {
    case GoalKind::kObject:
      return goal.category;
    case GoalKind::kText:
      return "text:" + goal.text;
    case GoalKind::kImage:
      return "image:" + Sha256Hex(goal.image_png).substr(0, 8) +
             (goal.category.empty() ? "" : " (" + goal.category + ")");
  }
  return goal.category;
}

std::string DecisionKey(const GoalSpec& goal, const ReasonConfig& config,
                        std::string_view map_hash) {
  json reasoners = json::array();
  for (const ModelConfig& m : config.reasoners) reasoners.push_back(ModelKeyJson(m, config));
  json key = {{"v", 1},
              {"goal",
               {{"kind", static_cast<int>(goal.kind)},
                {"category", goal.category},
                {"text", goal.text},
                {"image_sha256", goal.image_png.empty() ? "" : Sha256Hex(goal.image_png)}}},
              {"strategy", std::string(StrategyName(config.strategy))},
              {"reasoners", reasoners},
              {"judge", config.judge ? ModelKeyJson(*config.judge, config) : json(nullptr)},
              {"agree_radius_m", config.agree_radius_m},
              {"corrective_turns", config.corrective_turns},
              {"templates", TemplateVersion(config.strategy)},
              {"map", std::string(map_hash)}};
  return Sha256Hex(key.dump());
}

Result<ReasonerRun> RunReasoner(const GoalSpec& goal, const SiteMap& site,
                                std::string_view map_hash, const ModelConfig& model,
                                const ReasonConfig& config, MllmClient& client, CallCache* cache) {
  if (model.is_builtin()) {
    ReasonerRun run;
    run.reasoner = model.name;
    auto c = PriorCandidate(goal, site, config.sensor_range_m);
    if (!c) {
      run.failure = c.error().message;
      return run;
    }
    run.candidate = *c;
    run.candidate.reasoner = model.name;
    run.ok = true;
    return run;
  }
  if (site.rooms.empty()) {
    return MakeError(ErrorCode::kFailedPrecondition, "map '", site.name, "' has no rooms");
  }
  RN_ASSIGN_OR_RETURN(PromptTemplate system_t, GetPrompt("system"));
  RN_ASSIGN_OR_RETURN(std::string goal_text, GoalDescription(goal));
  std::vector<CallRecord> calls;
  Session session{.model = model,
                  .config = config,
                  .client = client,
                  .cache = cache,
                  .key_fields = KeyFields(config.strategy, map_hash),
                  .calls = calls};
  Result<ReasonerRun> run = MakeError(ErrorCode::kInternal, "no strategy ran");
  switch (config.strategy) {
    case Strategy::kTwoStage:
      run = TwoStage(goal, site, session, system_t.body, goal_text);
      break;
    case Strategy::kSingleStage:
      run = SingleStage(goal, site, session, system_t.body, goal_text);
      break;
    case Strategy::kDirectCoordinates:
      run = Direct(goal, site, session, system_t.body, goal_text);
      break;
  }
  if (!run) return run.error();
  run->candidate.reasoner = model.name;
  run->calls = std::move(calls);
  return run;
}

Result<Decision> Decide(const GoalSpec& goal, const SiteMap& site, std::string_view map_hash,
                        const ReasonConfig& config, MllmClient& client, CallCache* cache) {
  RN_RETURN_IF_ERROR(Validate(config));
  Decision d;
  d.goal = goal;
  d.goal_label = GoalLabel(goal);
  d.strategy = config.strategy;
  d.template_version = TemplateVersion(config.strategy);
  d.decision_key = DecisionKey(goal, config, map_hash);
  d.map_hash = std::string(map_hash);
  for (const ModelConfig& m : config.reasoners) d.reasoners.push_back(m.name);

  // Reasoners in parallel.
  std::vector<std::future<Result<ReasonerRun>>> futures;
  for (const ModelConfig& m : config.reasoners) {
    futures.push_back(std::async(std::launch::async, [&, m] {
      return RunReasoner(goal, site, map_hash, m, config, client, cache);
    }));
  }
  std::vector<Error> errors;
  for (auto& f : futures) {
    Result<ReasonerRun> r = f.get();
    if (!r) {
      errors.push_back(r.error());
      continue;
    }
    d.runs.push_back(std::move(*r));
  }
  if (!errors.empty()) return errors.front();
  for (const ReasonerRun& run : d.runs)
    d.calls.insert(d.calls.end(), run.calls.begin(), run.calls.end());

  std::vector<const Candidate*> ok;
  std::string failures;
  for (const ReasonerRun& run : d.runs) {
    if (run.ok)
      ok.push_back(&run.candidate);
    else
      failures += (failures.empty() ? "" : "; ") + run.reasoner + ": " + run.failure;
  }
  if (ok.empty()) {
    d.failure = failures;
    return d;
  }
  const Candidate* chosen = ok.front();
  std::vector<const Candidate*> losers;
  if (ok.size() > 1) {
    const bool all_agree = std::all_of(ok.begin(), ok.end(), [&](const Candidate* c) {
      return Agree(*ok.front(), *c, config.agree_radius_m);
    });
    if (all_agree && ok.size() == config.reasoners.size()) {
      d.agreed = true;
    } else {
      // Tournament: the incumbent meets each challenger that disagrees with it.
      const ModelConfig* judge = config.judge ? &*config.judge : nullptr;
      for (const ModelConfig& m : config.reasoners) {
        if (judge == nullptr && !m.is_builtin()) judge = &m;
      }
      if (judge == nullptr) {
        d.failure = "candidates disagree and no MLLM is available to judge (use --judge)";
        return d;
      }
      d.judge = judge->name;
      RN_ASSIGN_OR_RETURN(PromptTemplate system_t, GetPrompt("system"));
      RN_ASSIGN_OR_RETURN(std::string goal_text, GoalDescription(goal));
      std::vector<CallRecord> judge_calls;
      Session session{.model = *judge,
                      .config = config,
                      .client = client,
                      .cache = cache,
                      .key_fields = KeyFields(config.strategy, map_hash),
                      .calls = judge_calls};
      for (std::size_t i = 1; i < ok.size(); ++i) {
        if (Agree(*chosen, *ok[i], config.agree_radius_m)) continue;
        d.discriminator_used = true;
        auto verdict = Discriminate(goal, site, *chosen, *ok[i], session, system_t.body, goal_text);
        if (!verdict) return verdict.error();
        if (verdict->first == 0) {
          d.calls.insert(d.calls.end(), judge_calls.begin(), judge_calls.end());
          d.failure = verdict->second;
          return d;
        }
        if (verdict->first == 2) {
          losers.push_back(chosen);
          chosen = ok[i];
        } else {
          losers.push_back(ok[i]);
        }
      }
      d.calls.insert(d.calls.end(), judge_calls.begin(), judge_calls.end());
    }
  }
  d.ok = true;
  d.chosen = *chosen;
  auto add_alt = [&](NodeId n) {
    if (n.valid() && n != d.chosen.node &&
        std::find(d.alternatives.begin(), d.alternatives.end(), n) == d.alternatives.end()) {
      d.alternatives.push_back(n);
    }
  };
  for (NodeId n : chosen->node_alternatives) add_alt(n);
  for (const Candidate* l : losers) {
    add_alt(l->node);
    for (NodeId n : l->node_alternatives) add_alt(n);
  }
  for (const Candidate* c : ok) add_alt(c->node);
  return d;
}

}  // namespace reasonnavi::reasoning
