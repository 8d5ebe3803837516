// The distinct goals of an evaluation's episodes, per scene.
#include "reasonnavi/deploy/episode_goals.hpp"

#include <set>
#include <string>
#include <utility>

#include "reasonnavi/core/hash.hpp"

namespace reasonnavi::deploy {
namespace {

// What the cached lookup finds a goal by (CachedWaypointCandidates), with its kind.
std::string LookupKey(const GoalSpec& goal) {
  switch (goal.kind) {
    case GoalKind::kObject:
      return "object:" + goal.category;
    case GoalKind::kText:
      return "text:" + goal.text;
    case GoalKind::kImage:
      return "image:" + Sha256Hex(goal.image_png);
  }
  return "";
}

}  // namespace

Result<std::vector<SceneGoals>> EvaluationGoals(const std::vector<sim::Scene>& scenes,
                                                const sim::EvalConfig& config) {
  RN_ASSIGN_OR_RETURN(std::vector<sim::PlannedEpisode> planned,
                      sim::PlanEvaluation(scenes, config));
  std::vector<SceneGoals> per_scene(scenes.size());
  std::vector<std::set<std::string>> seen(scenes.size());
  for (sim::PlannedEpisode& p : planned) {
    const auto s = static_cast<std::size_t>(p.scene);
    if (seen[s].insert(LookupKey(p.episode.goal)).second) {
      per_scene[s].goals.push_back(std::move(p.episode.goal));
    }
  }
  std::vector<SceneGoals> out;
  for (std::size_t s = 0; s < per_scene.size(); ++s) {
    if (per_scene[s].goals.empty()) continue;
    per_scene[s].scene = static_cast<int>(s);
    out.push_back(std::move(per_scene[s]));
  }
  return out;
}

}  // namespace reasonnavi::deploy
