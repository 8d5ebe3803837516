// reasonnavi/reasoning/reasoner.hpp
//
// Global reasoning for one goal on one map (docs/design.md §3.4): a reasoner (an MLLM with a
// selection strategy, or the network-free builtin:prior) proposes a node; an ensemble of reasoners
// runs in parallel and, when the candidates disagree, a discriminator MLLM compares BLUE/RED marked
// crops (a tournament for more than two). Unreadable or out-of-range answers get a bounded
// corrective follow-up in the same conversation, then become a recorded failure: nothing is
// guessed.
//
// Strategies: kTwoStage (room on the numbered overview, then node in that room's crop: 2 calls),
// kSingleStage (all rooms' node crops at once, answer "Room R, node X": 1 call), and
// kDirectCoordinates (a pixel on the overview, snapped to the nearest node for the executor).
//
// Example:
//   ReasonConfig config{.reasoners = {*ResolveModel("openai/gpt-4o")}};
//   MllmClient client(*transport, SystemClock());
//   Result<Decision> d = Decide(goal, site, map_hash, config, client);
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/ids.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/site.hpp"
#include "reasonnavi/reasoning/chat.hpp"
#include "reasonnavi/reasoning/model.hpp"

namespace reasonnavi::reasoning {

enum class Strategy { kTwoStage, kSingleStage, kDirectCoordinates };
std::string_view StrategyName(Strategy strategy);  // "two_stage", "single_stage", "direct"
// Errors: kInvalidArgument listing the names.
Result<Strategy> ParseStrategy(std::string_view name);

struct ReasonConfig {
  std::vector<ModelConfig> reasoners;  // One or more; builtin:prior allowed.
  std::optional<ModelConfig> judge;    // Discriminator; default: the first MLLM reasoner.
  Strategy strategy = Strategy::kTwoStage;
  double agree_radius_m = 0.5;  // Candidates this close agree (same node always agrees).
  int corrective_turns = 1;     // Follow-ups after an unusable answer, per stage.
  bool refresh = false;         // Ignore cached calls.
  double sensor_range_m = 5.0;  // builtin:prior vantage ray length [m].
};

// Errors: kInvalidArgument naming the field.
Status Validate(const ReasonConfig& config);

// Where a reasoner would send the robot.
struct Candidate {
  std::string reasoner;  // ModelConfig::name, e.g. "openai/gpt-4o" or "builtin:prior".
  RoomId room;
  NodeId node;                            // Always set for an ok candidate (direct: nearest node).
  Point2 position;                        // World [m]: the node, or the direct point.
  std::vector<RoomId> room_alternatives;  // Ranked fall-backs.
  std::vector<NodeId> node_alternatives;  // Ranked fall-backs (other nodes).
  std::string text;  // Final text of the last answer (reasoning, shown in review).
};

// How a reasoner run or a decision ended. None of these is an Error: each is recorded in the
// bundle, and only kAnswered decisions are served again from it.
enum class ReasonOutcome {
  kAnswered,         // A usable answer: the run or decision has a candidate.
  kCallFailed,       // An HTTP or transport error after the retries, or an unreadable reply body.
  kBudgetExhausted,  // finish=length with empty text: reasoning ate the token budget.
  kRefused,          // The model refused, or a content filter blocked the reply.
  kUnusableAnswer,   // Still unreadable or out of range after the corrective follow-ups.
  kNoCandidate,      // builtin:prior found no room with nodes (also: not decided yet).
  kNoJudge,          // The candidates disagree and no MLLM is available to judge them.
};

struct ReasonerRun {
  std::string reasoner;
  ReasonOutcome outcome = ReasonOutcome::kNoCandidate;
  std::string failure;  // Why not kAnswered, in words ("stage 1 (room): the model refused ...").
  Candidate candidate;  // Set when kAnswered.
  std::vector<CallRecord> calls;  // In order, including corrective follow-ups.
};

struct Decision {
  GoalSpec goal;
  std::string goal_label;  // Category, text, or "image:<sha8>" for display.
  Strategy strategy = Strategy::kTwoStage;
  std::vector<std::string> reasoners;
  std::string judge;  // Empty when no discriminator ran.
  // kAnswered; else the first failed run's outcome when no reasoner answered, or the judge's.
  ReasonOutcome outcome = ReasonOutcome::kNoCandidate;
  std::string failure;  // Why not kAnswered: every failed run's reason, or the judge's.
  Candidate chosen;     // Set when kAnswered.
  std::vector<NodeId> alternatives;  // Ranked fall-back nodes: chosen's, then ensemble losers.
  bool agreed = false;               // Ensemble candidates agreed (a single reasoner: false).
  bool discriminator_used = false;
  std::vector<ReasonerRun> runs;
  std::vector<CallRecord> calls;  // Every call (reasoners, then discriminator).
  std::string template_version;   // e.g. "stage1_room@1,stage2_node@1,..."
  std::string decision_key;       // SHA-256 over the canonical decision inputs.
  std::string map_hash;
};

// The key of a decision: goal (kind, category, text, image sha256), strategy, every reasoner's
// and the judge's endpoint, model and generation parameters, agree radius, corrective turns, the
// template versions and the map content hash. Deterministic.
std::string DecisionKey(const GoalSpec& goal, const ReasonConfig& config,
                        std::string_view map_hash);

// Templates used by `strategy` ("name@version" joined by commas).
std::string TemplateVersion(Strategy strategy);

// "bed", "text:the blue armchair", "image:1a2b3c4d (mug)".
std::string GoalLabel(const GoalSpec& goal);

// Decides one goal. Reasoners run in parallel threads. `cache` (may be null) serves earlier
// identical calls. A decision without a candidate says why in `outcome` and `failure`; Error is
// only for bad configuration or a map without renders/rooms (kInvalidArgument,
// kFailedPrecondition, kNotFound/kPermissionDenied for keys).
Result<Decision> Decide(const GoalSpec& goal, const SiteMap& site, std::string_view map_hash,
                        const ReasonConfig& config, MllmClient& client, CallCache* cache = nullptr);

// One reasoner alone (used by Decide; public for tests and benchmarks).
Result<ReasonerRun> RunReasoner(const GoalSpec& goal, const SiteMap& site,
                                std::string_view map_hash, const ModelConfig& model,
                                const ReasonConfig& config, MllmClient& client, CallCache* cache);

}  // namespace reasonnavi::reasoning
