// The navigator's perception of its target (docs/design.md §3.6, verification), private to the
// executor: each step's detections of the target category, segmented where needed, judged
// against an instance goal (GoalMatcher) and back-projected once; the episode's seen objects
// (a text goal's neighbours) and an instance goal's sightings far from the candidate, kept as
// a possible twin to visit once no candidate is left.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "back_projection.hpp"
#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/executor/goal_match.hpp"
#include "reasonnavi/executor/navigator.hpp"

namespace reasonnavi::executor {

// One per episode (SeenObjects and the far sightings are the episode's); not thread-safe.
class TargetPerception {
 public:
  // `category` lower case; `config` validated (Validate(NavigatorConfig)).
  TargetPerception(Perception perception, const VerificationConfig& config, std::string category);

  struct Targets {
    // Target-category detections (score >= min_score) with a mask, not contradicting an
    // instance goal, each back-projected (BackProject), in detection order.
    std::vector<Sighting> accepted;
    std::vector<Point2> rejected_at;  // Where the instance goal's rejected ones lie [m].
    std::string note;                 // For StepDebug::perception; empty: nothing to report.
  };
  // The step's targets. Never fails: a detector or segmenter error is the note.
  Targets Perceive(const Observation& obs);

  // Instance goals: the sightings within the near radius of `candidate` or in its room
  // (GoalMatcher::NearCandidate); the others are remembered, merged within
  // confirmation_radius_m. Object goals: all of `found`.
  std::vector<Sighting> NearCandidate(std::vector<Sighting> found, Point2 candidate);
  // The far sighting remembered most often (the first of equals), if seen at least
  // `confirmations` times.
  std::optional<Point2> MostSeenFarSighting() const;

  // The highest-scoring of `found` (the first of equals); nullopt if empty.
  static std::optional<Sighting> Strongest(std::vector<Sighting> found);

 private:
  // Instance goals: the step's detections of other categories than the target's, into `seen_`.
  void SeeOtherObjects(const Observation& obs, const std::vector<Detection>& detections);
  // A target detection in the world frame: its centroid and about surface_points of its
  // masked depth pixels; nullopt with fewer than min_mask_pixels valid ones.
  std::optional<Sighting> BackProject(const Observation& obs, const Detection& det) const;
  void Remember(Point2 p);

  struct FarSighting {
    Point2 position;  // Running mean [m].
    int sightings = 0;
  };
  Perception perception_;
  VerificationConfig config_;
  std::string category_;
  SeenObjects seen_;  // Instance goals: every category's detections so far.
  std::vector<FarSighting> far_;
};

}  // namespace reasonnavi::executor
