// reasonnavi/executor/depth_segmenter.hpp
//
// Masks without SAM (issue 15): a Segmenter (core/perception.hpp) that cuts the detected object
// out of its box from depth alone, with the colour image as a tiebreak.
//
// Algorithm, inside the box:
//   1. valid pixels: finite depth strictly inside the camera's range (a clip bound carries no
//      range) and at least `floor_clearance_m` above the floor (height from the camera's mount
//      height, optical axis horizontal as in the occupancy map);
//   2. a histogram of their depth in `bin_m` bins, smoothed; its modes are local maxima, and the
//      nearest mode holding at least `strong_mode_share` of the highest one is the object (an
//      occluder in front is small, the wall behind is farther);
//   3. the mode's band: the bins around it while they hold `band_share` of its peak;
//   4. the 4-connected components of in-band pixels whose neighbours' depths differ by at most
//      `continuity_m + continuity_share * z`; the component holding most pixels of the mode's
//      own bin is the mask;
//   5. with colour (frame.rgb present): the per-channel median colour of the mode's own bin is
//      the reference; an in-band pixel farther than `colour_tolerance` from it is left out,
//      and a pixel just outside the band (within `colour_band_margin_m`) is taken in when its
//      colour matches.
//
// Example:
//   DepthModeSegmenter segmenter;  // Default config.
//   RN_ASSIGN_OR_RETURN(detection.mask, segmenter.Segment(observation, detection));
#pragma once

#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/perception.hpp"
#include "reasonnavi/core/result.hpp"

namespace reasonnavi::executor {

struct DepthSegmenterConfig {
  double bin_m = 0.05;                // Histogram bin width [m].
  int smoothing_bins = 1;             // Box filter half-width over the histogram [bins].
  double strong_mode_share = 0.3;     // Of the highest mode: the weakest mode that counts.
  double band_share = 0.2;            // Of the mode's peak: bins kept in its band.
  double continuity_m = 0.05;         // Depth step allowed between 4-neighbours [m] ...
  double continuity_share = 0.03;     // ... plus this share of their depth.
  double floor_clearance_m = 0.05;    // Lower points are floor [m]; negative: keep the floor.
  double colour_tolerance = 60.0;     // RGB Euclidean distance to the reference colour [0, 442].
  double colour_band_margin_m = 0.3;  // Colour may extend the band by this on each side [m].
  double min_depth_margin_m = 1e-4;   // Depth within this above min_depth is not valid [m].
  double max_depth_margin_m = 1e-3;   // Depth within this below max_depth is not valid [m].
};

// Errors: kInvalidArgument naming the field (e.g. "bin_m").
Status Validate(const DepthSegmenterConfig& config);

class DepthModeSegmenter : public Segmenter {
 public:
  // Precondition: Validate(config) is OK (Create checks it).
  explicit DepthModeSegmenter(DepthSegmenterConfig config = {}) : config_(config) {}
  // Errors: kInvalidArgument (a bad config, naming the field).
  static Result<std::unique_ptr<DepthModeSegmenter>> Create(const DepthSegmenterConfig& config);

  // Errors: kInvalidArgument (empty box or one outside the frame, depth without pixels or not
  // matching the intrinsics, an RGB image not registered to depth: other size or channels);
  // kNotFound (no valid depth pixel in the box, or no pixel of the mode matches its colour).
  Result<std::vector<std::uint8_t>> Segment(const Observation& frame,
                                            const Detection& detection) override;

  const DepthSegmenterConfig& config() const { return config_; }

 private:
  DepthSegmenterConfig config_;
};

// Where detection masks come from (the CLI's --segmenter gt|depth):
//   kGroundTruth  masks that come with a detection are kept; a Segmenter fills only empty ones;
//   kDepth        the Segmenter replaces every mask (to evaluate it against the sim's masks).
// The Navigator applies it (executor::Perception::masks).
enum class MaskSource : std::uint8_t { kGroundTruth, kDepth };

// "gt" | "depth". Errors: kInvalidArgument naming the value.
Result<MaskSource> ParseMaskSource(std::string_view text);
std::string_view ToString(MaskSource source);

}  // namespace reasonnavi::executor
