// reasonnavi/deploy/episode_goals.hpp
//
// The goals of an evaluation's episodes, per scene: what `reasonnavi reason --scenes` and
// `reasonnavi eval --reasoner reason` reason about, so that the cached reasoner then finds each
// episode's own goal (CachedWaypointCandidates: an object goal by its category, a text goal by
// its description, an image goal by its image's SHA-256).
//
// Example:
//   RN_ASSIGN_OR_RETURN(std::vector<SceneGoals> goals, EvaluationGoals(scenes, config));
//   for (const SceneGoals& g : goals) ... ReasonBatch(g.goals, ...) on g.scene's bundle
#pragma once

#include <vector>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/sim/evaluation.hpp"
#include "reasonnavi/sim/scene.hpp"

namespace reasonnavi::deploy {

struct SceneGoals {
  int scene = 0;                // Index into the scenes.
  std::vector<GoalSpec> goals;  // Distinct by lookup key, in the order of their first episode.
};

// The distinct goals of the episodes sim::RunEvaluation(scenes, config) runs, one entry per
// scene that has episodes (scenes in order). A TextNav goal keeps its description and category,
// an ImageNav goal its image and category. Errors: those of sim::PlanEvaluation.
Result<std::vector<SceneGoals>> EvaluationGoals(const std::vector<sim::Scene>& scenes,
                                                const sim::EvalConfig& config);

}  // namespace reasonnavi::deploy
