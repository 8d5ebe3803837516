// Strategies (two-stage, single-stage, direct coordinates), bounded corrective follow-ups, the
// ensemble with agreement check and BLUE/RED discriminator tournament, and decision keys.
#include "reasonnavi/reasoning/reasoner.hpp"

#include <algorithm>
#include <functional>
#include <future>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <type_traits>

#include "reasonnavi/core/hash.hpp"
#include "reasonnavi/core/text.hpp"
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

// A label from the drawing as prompt data: control characters (NUL included) dropped, runs of
// white space made one space, at most kMaxLabelBytes bytes (cut at a UTF-8 boundary, "..."
// marking the cut), JSON-quoted so that it cannot close its quotes. The templates say that
// quoted labels are data, never instructions.
constexpr std::size_t kMaxLabelBytes = 48;
std::string LabelAsData(std::string_view label) {
  std::string clean;
  for (const char ch : label) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
      if (!clean.empty() && clean.back() != ' ') clean += ' ';
    } else if (c >= 0x20 && c != 0x7F) {
      clean += ch;
    }
  }
  while (!clean.empty() && clean.back() == ' ') clean.pop_back();
  if (clean.size() > kMaxLabelBytes) {
    std::size_t cut = kMaxLabelBytes;
    while (cut > 0 && (static_cast<unsigned char>(clean[cut]) & 0xC0) == 0x80) --cut;
    clean = clean.substr(0, cut) + "...";
  }
  return clean.empty() ? std::string() : JsonQuote(clean);
}

std::string RoomTitle(const Room& room) {
  std::string title = "Room " + std::to_string(room.number);
  const std::string label = !room.name.empty() ? room.name : room.type;
  if (const std::string data = LabelAsData(label); !data.empty()) title += " (label " + data + ")";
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

// What one reasoner's conversations share.
struct Session {
  const ModelConfig& model;
  const ReasonConfig& config;
  MllmClient& client;
  CallCache* cache;
  std::map<std::string, std::string> key_fields;
};

// How one conversation ended: a usable answer, or why there is none.
template <typename T>
struct Exchange {
  ReasonOutcome outcome = ReasonOutcome::kAnswered;
  T answer;                       // When kAnswered.
  std::string text;               // The final text of the usable answer.
  std::string failure;            // Why not kAnswered.
  std::vector<CallRecord> calls;  // In order, including corrective follow-ups.
};

template <typename T>
// Both strings are moved from; clang-tidy 14 does not see moves into members of the dependent
// Exchange<T>.
// NOLINTNEXTLINE(performance-unnecessary-value-param)
Exchange<T> Ended(ReasonOutcome outcome, std::string failure, std::vector<CallRecord> calls) {
  Exchange<T> out{.outcome = outcome};
  out.failure = std::move(failure);
  out.calls = std::move(calls);
  return out;
}

// The unusable answer as the corrective turn repeats it: the last kMaxEchoedChars characters
// (where the answer line belongs), so a runaway reply is not sent back whole.
constexpr std::size_t kMaxEchoedChars = 4000;
std::string EchoedAnswer(const std::string& text) {
  if (text.size() <= kMaxEchoedChars) return text;
  std::size_t from = text.size() - kMaxEchoedChars;
  while (from < text.size() && (static_cast<unsigned char>(text[from]) & 0xC0) == 0x80) ++from;
  return "[... " + std::to_string(from) + " bytes cut ...]\n" + text.substr(from);
}

// Sends `conversation`; `read(text)` returns the answer, or an Error whose message is the problem.
// An unusable answer gets up to corrective_turns follow-ups in the same conversation.
template <typename Read,
          typename T = typename std::invoke_result_t<Read, const std::string&>::value_type>
Result<Exchange<T>> Converse(const Session& s, Conversation conversation, std::string_view format,
                             const Read& read) {
  std::vector<CallRecord> calls;
  for (int turn = 0;; ++turn) {
    RN_ASSIGN_OR_RETURN(CallRecord call, s.client.Complete(s.model, conversation, s.key_fields,
                                                           s.cache, s.config.refresh));
    calls.push_back(call);
    std::string problem;
    switch (call.outcome) {
      case CallOutcome::kError:
        return Ended<T>(ReasonOutcome::kCallFailed, "call failed: " + call.error, std::move(calls));
      case CallOutcome::kBudgetExhausted:
        return Ended<T>(ReasonOutcome::kBudgetExhausted,
                        "reasoning ate the budget (finish=length with empty text; raise "
                        "max_output_tokens or lower the reasoning effort)",
                        std::move(calls));
      case CallOutcome::kRefused:
        return Ended<T>(
            ReasonOutcome::kRefused,
            "the model refused (finish " + std::string(FinishReasonName(call.finish)) + ")",
            std::move(calls));
      case CallOutcome::kEmpty:
        problem = "the reply was empty";
        break;
      case CallOutcome::kAnswered: {
        Result<T> answer = read(call.text);
        if (answer) {
          return Exchange<T>{
              .answer = std::move(*answer), .text = call.text, .calls = std::move(calls)};
        }
        problem = answer.error().message;
        break;
      }
    }
    if (turn >= s.config.corrective_turns) {
      return Ended<T>(ReasonOutcome::kUnusableAnswer, "unusable answer: " + problem,
                      std::move(calls));
    }
    RN_ASSIGN_OR_RETURN(
        std::string follow_up,
        Fill("corrective", {{"problem", problem}, {"format", std::string(format)}}));
    conversation.turns.push_back(
        ChatTurn{.role = Role::kAssistant, .text = EchoedAnswer(call.text)});
    conversation.turns.push_back(ChatTurn{.role = Role::kUser, .text = follow_up});
  }
}

template <typename T>
std::vector<CallRecord> Concat(std::vector<CallRecord> calls, const Exchange<T>& exchange) {
  calls.insert(calls.end(), exchange.calls.begin(), exchange.calls.end());
  return calls;
}

// A run that ended at `stage` without a candidate; `earlier` are the calls of earlier stages.
template <typename T>
ReasonerRun Unanswered(const Session& s, std::string_view stage, const Exchange<T>& exchange,
                       std::vector<CallRecord> earlier = {}) {
  return ReasonerRun{.reasoner = s.model.name,
                     .outcome = exchange.outcome,
                     .failure = std::string(stage) + ": " + exchange.failure,
                     .calls = Concat(std::move(earlier), exchange)};
}

ReasonerRun Answered(const Session& s, Candidate candidate, std::vector<CallRecord> calls) {
  return ReasonerRun{.reasoner = s.model.name,
                     .outcome = ReasonOutcome::kAnswered,
                     .candidate = std::move(candidate),
                     .calls = std::move(calls)};
}

ChatTurn UserTurn(const GoalSpec& goal, std::string text, std::vector<EncodedImage> images) {
  ChatTurn turn{.role = Role::kUser, .text = std::move(text), .images = std::move(images)};
  if (goal.kind == GoalKind::kImage) turn.images.push_back(goal.image_png);
  return turn;
}

// The rooms overview render. Errors: kFailedPrecondition "map '<name>' has no <missing>".
Result<const Render*> Overview(const SiteMap& site, std::string_view missing) {
  const Render* overview = FindRender(site, RenderKind::kRoomsOverview, RoomId{});
  if (overview == nullptr) {
    return MakeError(ErrorCode::kFailedPrecondition, "map '", site.name, "' has no ",
                     std::string(missing));
  }
  return overview;
}

// Stage 1: the room, on the numbered overview.
Result<Exchange<NumberedAnswer>> AskRoom(const GoalSpec& goal, const SiteMap& site,
                                         const Session& s, const std::string& system,
                                         const std::string& goal_text, const Render& overview) {
  std::string room_list;
  for (const Room& r : site.rooms) room_list += (room_list.empty() ? "" : ", ") + RoomTitle(r);
  RN_ASSIGN_OR_RETURN(std::string stage1,
                      Fill("stage1_room", {{"goal", goal_text},
                                           {"room_count", std::to_string(site.rooms.size())},
                                           {"room_list", room_list}}));
  const int room_count = static_cast<int>(site.rooms.size());
  return Converse(
      s, Conversation{.system = system, .turns = {UserTurn(goal, stage1, {overview.png})}},
      "\"Room X\"", [&](const std::string& t) -> Result<NumberedAnswer> {
        RN_ASSIGN_OR_RETURN(NumberedAnswer answer, ParseNumberedAnswer(t, "room", room_count));
        const Room* room = RoomByNumber(site, answer.value);
        if (room == nullptr || NodesOfRoom(site, room->id).empty()) {
          return MakeError(ErrorCode::kNotFound, "room ", std::to_string(answer.value),
                           " has no navigation nodes; choose another room");
        }
        return answer;
      });
}

// Stage 2: the node, on the room's plain and numbered crops.
Result<Exchange<NumberedAnswer>> AskNode(const GoalSpec& goal, const SiteMap& site,
                                         const Session& s, const std::string& system,
                                         const std::string& goal_text, const Room& room,
                                         const std::vector<const NavNode*>& nodes) {
  const Render* crop = FindRender(site, RenderKind::kRoomCrop, room.id);
  const Render* numbered = FindRender(site, RenderKind::kRoomNodes, room.id);
  if (crop == nullptr || numbered == nullptr) {
    return MakeError(ErrorCode::kFailedPrecondition, "map '", site.name,
                     "' has no crop renders for room ", room.number);
  }
  const int max_number = nodes.back()->number;
  RN_ASSIGN_OR_RETURN(std::string stage2,
                      Fill("stage2_node", {{"goal", goal_text},
                                           {"room_number", std::to_string(room.number)},
                                           {"node_count", std::to_string(max_number)}}));
  return Converse(
      s,
      Conversation{.system = system, .turns = {UserTurn(goal, stage2, {crop->png, numbered->png})}},
      "\"node X\"", [&](const std::string& t) -> Result<NumberedAnswer> {
        RN_ASSIGN_OR_RETURN(NumberedAnswer answer, ParseNumberedAnswer(t, "node", max_number));
        if (NodeByNumber(nodes, answer.value) == nullptr) {
          return MakeError(ErrorCode::kNotFound, "node ", std::to_string(answer.value),
                           " is not in room ", std::to_string(room.number));
        }
        return answer;
      });
}

Result<ReasonerRun> TwoStage(const GoalSpec& goal, const SiteMap& site, const Session& s,
                             const std::string& system, const std::string& goal_text) {
  RN_ASSIGN_OR_RETURN(const Render* overview,
                      Overview(site, "rooms overview render (run reasonnavi preprocess)"));
  RN_ASSIGN_OR_RETURN(Exchange<NumberedAnswer> stage1,
                      AskRoom(goal, site, s, system, goal_text, *overview));
  if (stage1.outcome != ReasonOutcome::kAnswered) return Unanswered(s, "stage 1 (room)", stage1);
  const Room& room = *RoomByNumber(site, stage1.answer.value);
  Candidate candidate{.room = room.id};
  for (int alt : stage1.answer.alternatives) {
    if (const Room* r = RoomByNumber(site, alt)) candidate.room_alternatives.push_back(r->id);
  }
  const auto nodes = NodesOfRoom(site, room.id);
  RN_ASSIGN_OR_RETURN(Exchange<NumberedAnswer> stage2,
                      AskNode(goal, site, s, system, goal_text, room, nodes));
  if (stage2.outcome != ReasonOutcome::kAnswered) {
    return Unanswered(s, "stage 2 (node in room " + std::to_string(room.number) + ")", stage2,
                      stage1.calls);
  }
  const NavNode* node = NodeByNumber(nodes, stage2.answer.value);
  candidate.node = node->id;
  candidate.position = node->position;
  for (int alt : stage2.answer.alternatives) {
    if (const NavNode* n = NodeByNumber(nodes, alt)) candidate.node_alternatives.push_back(n->id);
  }
  candidate.text = stage2.text;
  return Answered(s, std::move(candidate), Concat(stage1.calls, stage2));
}

// The single-stage turn: the overview, then each room's numbered crop, and per-room node counts.
struct SingleStageTurn {
  ChatTurn turn;
  std::vector<int> nodes_per_room;  // Highest node number of 1-based room r at r - 1.
};

Result<SingleStageTurn> BuildSingleStageTurn(const GoalSpec& goal, const SiteMap& site,
                                             const std::string& goal_text, const Render& overview) {
  SingleStageTurn out{.turn = {.role = Role::kUser, .images = {overview.png}},
                      .nodes_per_room = std::vector<int>(site.rooms.size(), 0)};
  std::string order;
  std::string counts;
  int image_index = 2;
  for (const Room& r : site.rooms) {
    const auto nodes = NodesOfRoom(site, r.id);
    const Render* numbered = FindRender(site, RenderKind::kRoomNodes, r.id);
    if (nodes.empty() || numbered == nullptr) continue;
    out.nodes_per_room[static_cast<std::size_t>(r.number - 1)] = nodes.back()->number;
    out.turn.images.push_back(numbered->png);
    order += (order.empty() ? "" : ", ") + std::string("image ") + std::to_string(image_index++) +
             " = room " + std::to_string(r.number);
    counts += (counts.empty() ? "" : ", ") + RoomTitle(r) + ": " + std::to_string(nodes.size()) +
              " nodes";
  }
  if (goal.kind == GoalKind::kImage) out.turn.images.push_back(goal.image_png);
  RN_ASSIGN_OR_RETURN(out.turn.text,
                      Fill("single_stage", {{"goal", goal_text},
                                            {"room_count", std::to_string(site.rooms.size())},
                                            {"image_order", order},
                                            {"room_node_counts", counts}}));
  return out;
}

Result<ReasonerRun> SingleStage(const GoalSpec& goal, const SiteMap& site, const Session& s,
                                const std::string& system, const std::string& goal_text) {
  RN_ASSIGN_OR_RETURN(const Render* overview, Overview(site, "overview render"));
  RN_ASSIGN_OR_RETURN(SingleStageTurn built,
                      BuildSingleStageTurn(goal, site, goal_text, *overview));
  const int room_count = static_cast<int>(site.rooms.size());
  RN_ASSIGN_OR_RETURN(
      Exchange<RoomNodeAnswer> exchange,
      Converse(s, Conversation{.system = system, .turns = {built.turn}}, "\"Room R, node X\"",
               [&](const std::string& t) -> Result<RoomNodeAnswer> {
                 RN_ASSIGN_OR_RETURN(RoomNodeAnswer answer,
                                     ParseRoomNodeAnswer(t, room_count, built.nodes_per_room));
                 const Room* room = RoomByNumber(site, answer.room);
                 if (room == nullptr ||
                     NodeByNumber(NodesOfRoom(site, room->id), answer.node) == nullptr) {
                   return MakeError(ErrorCode::kNotFound, "room ", std::to_string(answer.room),
                                    " has no node ", std::to_string(answer.node));
                 }
                 return answer;
               }));
  if (exchange.outcome != ReasonOutcome::kAnswered) return Unanswered(s, "single stage", exchange);
  const Room* room = RoomByNumber(site, exchange.answer.room);
  const NavNode* node = NodeByNumber(NodesOfRoom(site, room->id), exchange.answer.node);
  return Answered(
      s,
      Candidate{
          .room = room->id, .node = node->id, .position = node->position, .text = exchange.text},
      exchange.calls);
}

// The room whose label covers `world`, or an invalid id.
RoomId RoomAt(const SiteMap& site, Point2 world) {
  if (auto cell = site.plan.grid.frame.WorldToCell(world);
      cell && site.room_labels.Contains(*cell) && site.room_labels.at(*cell) > 0) {
    return RoomId{site.room_labels.at(*cell) - 1};
  }
  return RoomId{};
}

// The node nearest to `world`, preferring nodes of `room` when it is valid; null if none.
const NavNode* NearestNode(const SiteMap& site, Point2 world, RoomId room) {
  const NavNode* best = nullptr;
  double best_d = std::numeric_limits<double>::infinity();
  for (const NavNode& n : site.nodes) {
    const double d = Distance(n.position, world) + (room.valid() && n.room != room ? 1e6 : 0.0);
    if (d < best_d) {
      best_d = d;
      best = &n;
    }
  }
  return best;
}

Result<ReasonerRun> Direct(const GoalSpec& goal, const SiteMap& site, const Session& s,
                           const std::string& system, const std::string& goal_text) {
  RN_ASSIGN_OR_RETURN(const Render* overview, Overview(site, "overview render"));
  RN_ASSIGN_OR_RETURN(std::string prompt,
                      Fill("direct_coords", {{"goal", goal_text},
                                             {"width", std::to_string(overview->width)},
                                             {"height", std::to_string(overview->height)}}));
  RN_ASSIGN_OR_RETURN(
      Exchange<PointAnswer> exchange,
      Converse(s,
               Conversation{.system = system, .turns = {UserTurn(goal, prompt, {overview->png})}},
               "\"Point: (u, v)\"", [&](const std::string& t) {
                 return ParsePointAnswer(t, overview->width, overview->height);
               }));
  if (exchange.outcome != ReasonOutcome::kAnswered) {
    return Unanswered(s, "direct coordinates", exchange);
  }
  const Point2 world = overview->pixel_to_world.Apply({exchange.answer.u, exchange.answer.v});
  const RoomId room = RoomAt(site, world);
  const NavNode* best = NearestNode(site, world, room);
  if (best == nullptr) {
    return MakeError(ErrorCode::kFailedPrecondition, "map '", site.name, "' has no nodes");
  }
  return Answered(s,
                  Candidate{.room = room.valid() ? room : best->room,
                            .node = best->id,
                            .position = world,
                            .text = exchange.text},
                  exchange.calls);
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

// The discriminator: BLUE crop for `a`, RED crop for `b`; the answer is model 1 or 2.
Result<Exchange<NumberedAnswer>> Discriminate(const GoalSpec& goal, const SiteMap& site,
                                              const Candidate& a, const Candidate& b,
                                              const Session& s, const std::string& system,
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
  return Converse(
      s,
      Conversation{.system = system,
                   .turns = {UserTurn(goal, prompt, {std::move(blue), std::move(red)})}},
      "\"Decision: Model 1\" or \"Decision: Model 2\"",
      [](const std::string& t) { return ParseNumberedAnswer(t, "model", 2); });
}

std::map<std::string, std::string> KeyFields(Strategy strategy, std::string_view map_hash) {
  return {
      {"templates", TemplateVersion(strategy)}, {"map", std::string(map_hash)}, {"sample", "0"}};
}

ReasonerRun PriorRun(const GoalSpec& goal, const SiteMap& site, const ModelConfig& model,
                     const ReasonConfig& config) {
  Result<Candidate> c = PriorCandidate(goal, site, config.sensor_range_m);
  if (!c) {
    return ReasonerRun{.reasoner = model.name,
                       .outcome = ReasonOutcome::kNoCandidate,
                       .failure = c.error().message};
  }
  ReasonerRun run{.reasoner = model.name, .outcome = ReasonOutcome::kAnswered, .candidate = *c};
  run.candidate.reasoner = model.name;
  return run;
}

// The decision's identity before any reasoner runs.
Decision NewDecision(const GoalSpec& goal, const ReasonConfig& config, std::string_view map_hash) {
  Decision d;
  d.goal = goal;
  d.goal_label = GoalLabel(goal);
  d.strategy = config.strategy;
  d.template_version = TemplateVersion(config.strategy);
  d.decision_key = DecisionKey(goal, config, map_hash);
  d.map_hash = std::string(map_hash);
  for (const ModelConfig& m : config.reasoners) d.reasoners.push_back(m.name);
  return d;
}

// Every reasoner in its own thread; the first Error (in reasoner order) once all have ended.
Result<std::vector<ReasonerRun>> RunAll(const GoalSpec& goal, const SiteMap& site,
                                        std::string_view map_hash, const ReasonConfig& config,
                                        MllmClient& client, CallCache* cache) {
  std::vector<std::future<Result<ReasonerRun>>> futures;
  for (const ModelConfig& m : config.reasoners) {
    futures.push_back(std::async(std::launch::async, [&, m] {
      return RunReasoner(goal, site, map_hash, m, config, client, cache);
    }));
  }
  std::vector<ReasonerRun> runs;
  std::optional<Error> error;
  for (auto& f : futures) {
    Result<ReasonerRun> r = f.get();
    if (!r) {
      if (!error) error = r.error();
      continue;
    }
    runs.push_back(std::move(*r));
  }
  if (error) return *error;
  return runs;
}

std::vector<const Candidate*> AnsweredCandidates(const std::vector<ReasonerRun>& runs) {
  std::vector<const Candidate*> ok;
  for (const ReasonerRun& run : runs) {
    if (run.outcome == ReasonOutcome::kAnswered) ok.push_back(&run.candidate);
  }
  return ok;
}

// No reasoner answered: the first failed run's outcome, and every run's reason.
Decision WithoutCandidate(Decision d) {
  for (const ReasonerRun& run : d.runs) {
    if (d.failure.empty()) d.outcome = run.outcome;
    d.failure += (d.failure.empty() ? "" : "; ") + run.reasoner + ": " + run.failure;
  }
  return d;
}

// The ensemble's verdict when its candidates do not all agree.
struct Tournament {
  ReasonOutcome outcome = ReasonOutcome::kAnswered;
  std::string failure;  // Why not kAnswered.
  std::string judge;    // The judge's name; empty when none is available.
  bool discriminator_used = false;
  const Candidate* chosen = nullptr;
  std::vector<const Candidate*> losers;
  std::vector<CallRecord> calls;  // The discriminator's.
};

// The configured judge, else the first MLLM reasoner; null if there is none.
const ModelConfig* JudgeOf(const ReasonConfig& config) {
  if (config.judge) return &*config.judge;
  for (const ModelConfig& m : config.reasoners) {
    if (!m.is_builtin()) return &m;
  }
  return nullptr;
}

// The incumbent (first candidate) meets each challenger that disagrees with it.
Result<Tournament> RunTournament(const GoalSpec& goal, const SiteMap& site,
                                 std::string_view map_hash, const ReasonConfig& config,
                                 MllmClient& client, CallCache* cache,
                                 const std::vector<const Candidate*>& ok) {
  Tournament t{.chosen = ok.front()};
  const ModelConfig* judge = JudgeOf(config);
  if (judge == nullptr) {
    t.outcome = ReasonOutcome::kNoJudge;
    t.failure = "candidates disagree and no MLLM is available to judge (use --judge)";
    return t;
  }
  t.judge = judge->name;
  RN_ASSIGN_OR_RETURN(PromptTemplate system_t, GetPrompt("system"));
  RN_ASSIGN_OR_RETURN(std::string goal_text, GoalDescription(goal));
  const Session session{.model = *judge,
                        .config = config,
                        .client = client,
                        .cache = cache,
                        .key_fields = KeyFields(config.strategy, map_hash)};
  for (std::size_t i = 1; i < ok.size(); ++i) {
    if (Agree(*t.chosen, *ok[i], config.agree_radius_m)) continue;
    t.discriminator_used = true;
    RN_ASSIGN_OR_RETURN(
        Exchange<NumberedAnswer> verdict,
        Discriminate(goal, site, *t.chosen, *ok[i], session, system_t.body, goal_text));
    t.calls = Concat(std::move(t.calls), verdict);
    if (verdict.outcome != ReasonOutcome::kAnswered) {
      t.outcome = verdict.outcome;
      t.failure = "discriminator: " + verdict.failure;
      return t;
    }
    if (verdict.answer.value == 2) {
      t.losers.push_back(t.chosen);
      t.chosen = ok[i];
    } else {
      t.losers.push_back(ok[i]);
    }
  }
  return t;
}

// Ranked fall-back nodes: the chosen candidate's, then each loser's node and fall-backs, then
// every other candidate's node; unique, valid, never the chosen node.
std::vector<NodeId> Alternatives(const Candidate& chosen,
                                 const std::vector<const Candidate*>& losers,
                                 const std::vector<const Candidate*>& ok) {
  std::vector<NodeId> out;
  auto add = [&](NodeId n) {
    if (n.valid() && n != chosen.node && std::find(out.begin(), out.end(), n) == out.end()) {
      out.push_back(n);
    }
  };
  for (NodeId n : chosen.node_alternatives) add(n);
  for (const Candidate* l : losers) {
    add(l->node);
    for (NodeId n : l->node_alternatives) add(n);
  }
  for (const Candidate* c : ok) add(c->node);
  return out;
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
  if (model.is_builtin()) return PriorRun(goal, site, model, config);
  if (site.rooms.empty()) {
    return MakeError(ErrorCode::kFailedPrecondition, "map '", site.name, "' has no rooms");
  }
  RN_ASSIGN_OR_RETURN(PromptTemplate system_t, GetPrompt("system"));
  RN_ASSIGN_OR_RETURN(std::string goal_text, GoalDescription(goal));
  const Session session{.model = model,
                        .config = config,
                        .client = client,
                        .cache = cache,
                        .key_fields = KeyFields(config.strategy, map_hash)};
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
  if (run) run->candidate.reasoner = model.name;
  return run;
}

Result<Decision> Decide(const GoalSpec& goal, const SiteMap& site, std::string_view map_hash,
                        const ReasonConfig& config, MllmClient& client, CallCache* cache) {
  RN_RETURN_IF_ERROR(Validate(config));
  Decision d = NewDecision(goal, config, map_hash);
  RN_ASSIGN_OR_RETURN(d.runs, RunAll(goal, site, map_hash, config, client, cache));
  for (const ReasonerRun& run : d.runs) {
    d.calls.insert(d.calls.end(), run.calls.begin(), run.calls.end());
  }
  const std::vector<const Candidate*> ok = AnsweredCandidates(d.runs);
  if (ok.empty()) return WithoutCandidate(std::move(d));
  Tournament t{.chosen = ok.front()};
  if (ok.size() > 1) {
    const bool all_agree = std::all_of(ok.begin(), ok.end(), [&](const Candidate* c) {
      return Agree(*ok.front(), *c, config.agree_radius_m);
    });
    if (all_agree && ok.size() == config.reasoners.size()) {
      d.agreed = true;
    } else {
      RN_ASSIGN_OR_RETURN(t, RunTournament(goal, site, map_hash, config, client, cache, ok));
      d.judge = t.judge;
      d.discriminator_used = t.discriminator_used;
      d.calls.insert(d.calls.end(), t.calls.begin(), t.calls.end());
      if (t.outcome != ReasonOutcome::kAnswered) {
        d.outcome = t.outcome;
        d.failure = t.failure;
        return d;
      }
    }
  }
  d.outcome = ReasonOutcome::kAnswered;
  d.chosen = *t.chosen;
  d.alternatives = Alternatives(*t.chosen, t.losers, ok);
  return d;
}

}  // namespace reasonnavi::reasoning
