// The navigator's perception of its target (target_perception.hpp).
#include "target_perception.hpp"

#include <algorithm>
#include <utility>

#include "reasonnavi/core/text.hpp"

namespace reasonnavi::executor {
namespace {

// Whether `det` has a mask of its box's size.
bool HasMask(const Detection& det) {
  const int w = det.x1 - det.x0;
  const int h = det.y1 - det.y0;
  return w > 0 && h > 0 &&
         det.mask.size() == static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
}

}  // namespace

TargetPerception::TargetPerception(Perception perception, const VerificationConfig& config,
                                   std::string category)
    : perception_(std::move(perception)), config_(config), category_(std::move(category)) {}

TargetPerception::Targets TargetPerception::Perceive(const Observation& obs) {
  Targets out;
  std::vector<Detection> all;
  if (perception_.detector) {
    Result<std::vector<Detection>> found = perception_.detector->Detect(obs);
    if (!found) {
      out.note = "detector: " + ToString(found.error());
      return out;
    }
    all = std::move(*found);
  }
  const std::vector<Detection>& source = perception_.detector ? all : obs.detections;
  int unmasked = 0;
  std::string segmenter_error;
  std::string rejected;  // The last detection that contradicts an instance goal.
  if (perception_.goal) SeeOtherObjects(obs, source);
  for (const Detection& det : source) {
    if (det.score < config_.min_score || ToLower(det.category) != category_) continue;
    Detection d = det;
    if (perception_.segmenter && (perception_.masks == MaskSource::kDepth || !HasMask(d))) {
      Result<std::vector<std::uint8_t>> mask = perception_.segmenter->Segment(obs, d);
      if (!mask) {
        segmenter_error = "segmenter: " + ToString(mask.error());
        continue;
      }
      d.mask = std::move(*mask);
    }
    if (!HasMask(d) && !config_.box_mask_fallback) {
      ++unmasked;
      continue;
    }
    std::optional<Sighting> sighting = BackProject(obs, d);
    if (perception_.goal) {
      std::optional<Point2> at;
      if (sighting) at = sighting->centroid;
      const MatchVerdict m = perception_.goal->Judge(d, obs.rgb, at, seen_);
      if (at) seen_.Add(d, *at);
      if (!m.accepted) {
        rejected = "'" + category_ + "' rejected: " + m.reason;
        if (at) out.rejected_at.push_back(*at);
        continue;
      }
    }
    if (sighting) out.accepted.push_back(std::move(*sighting));
  }
  if (!rejected.empty()) out.note = rejected;
  if (!segmenter_error.empty()) out.note = segmenter_error;
  if (unmasked > 0) {
    out.note = std::to_string(unmasked) + " detection" + (unmasked > 1 ? "s" : "") +
               " without a mask ignored (no segmenter)";
  }
  return out;
}

void TargetPerception::SeeOtherObjects(const Observation& obs,
                                       const std::vector<Detection>& detections) {
  const auto min_score = static_cast<float>(config_.min_score);
  for (const Detection& det : detections) {
    if (det.score < min_score || ToLower(det.category) == category_) continue;
    if (std::optional<Point2> p = DetectionPosition(det, obs)) seen_.Add(det, *p);
  }
}

std::optional<Sighting> TargetPerception::BackProject(const Observation& obs,
                                                      const Detection& det) const {
  return BackProjectDetection(det, obs,
                              {.min_depth_margin_m = config_.min_depth_margin_m,
                               .max_depth_margin_m = config_.max_depth_margin_m,
                               .min_pixels = config_.min_mask_pixels,
                               .surface_points = config_.surface_points});
}

std::vector<Sighting> TargetPerception::NearCandidate(std::vector<Sighting> found,
                                                      Point2 candidate) {
  if (!perception_.goal || !perception_.goal->instance_goal()) return found;
  std::erase_if(found, [&](const Sighting& s) {
    if (perception_.goal->NearCandidate(s.centroid, candidate, config_.near_candidate_m))
      return false;
    Remember(s.centroid);
    return true;
  });
  return found;
}

void TargetPerception::Remember(Point2 p) {
  for (FarSighting& r : far_) {
    if (Distance(r.position, p) > config_.confirmation_radius_m) continue;
    ++r.sightings;
    const double w = 1.0 / r.sightings;
    r.position = {r.position.x + w * (p.x - r.position.x), r.position.y + w * (p.y - r.position.y)};
    return;
  }
  far_.push_back({.position = p, .sightings = 1});
}

std::optional<Point2> TargetPerception::MostSeenFarSighting() const {
  const FarSighting* best = nullptr;
  for (const FarSighting& r : far_) {
    if (r.sightings >= config_.confirmations && (best == nullptr || r.sightings > best->sightings))
      best = &r;
  }
  if (best == nullptr) return std::nullopt;
  return best->position;
}

std::optional<Sighting> TargetPerception::Strongest(std::vector<Sighting> found) {
  auto best =
      std::max_element(found.begin(), found.end(),
                       [](const Sighting& a, const Sighting& b) { return a.score < b.score; });
  if (best == found.end()) return std::nullopt;
  return std::move(*best);
}

}  // namespace reasonnavi::executor
