// reasonnavi/executor/goal_match.hpp
//
// Instance goals (docs/design.md §3.6, verification): an image or text goal names one object,
// not a category, so verification must not stop at another object of the category. A GoalMatcher
// holds what the goal says about its instance and judges each detection of the goal's category:
//   text goals   attribute words of the target phrase (the words before the first "near", "in",
//                "by", ",", ...): colour (red, blue, wooden, ...), size (single, double, ...)
//                and style (armchair, office, ...);
//   image goals  the colours of the goal view's centre (the view faces the goal object, so it
//                fills the lower middle of the image), up to 4096 sampled pixels.
// A detection is judged by its attributes when the detector reports them (Detection::attributes,
// e.g. {"color": "blue"}), else by the mean colour of its masked pixels in the observation's
// RGB image. It is rejected only on evidence against it: a reported attribute that differs from
// the goal's, or a colour that no lighting makes the goal's. Colours are compared by
// chromaticity (R, G, B over their sum; within 0.04) and brightness ratio (distance shading:
// a measured colour is 0.45..1.05 of its named reference, two measured ones 0.6..1.7 of each
// other); an image goal's colour must cover at least 8% of the goal view's centre.
// Without evidence either way it is accepted, as an object goal's detections always are.
//
// Example:
//   RN_ASSIGN_OR_RETURN(GoalMatcher matcher, GoalMatcher::Create(goal));
//   if (!matcher.Judge(detection, observation.rgb).accepted) continue;
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/image.hpp"
#include "reasonnavi/core/result.hpp"

namespace reasonnavi::executor {

// Attributes a text goal gives its target, keyed like Detection::attributes ("color", "size",
// "style"). Only words of the target phrase count, not those of its neighbours.
std::map<std::string, std::string> ParseGoalAttributes(std::string_view text);

using Rgb3 = std::array<double, 3>;  // R, G, B in [0, 255].

// The sRGB reference of a colour name (red, blue, grey/gray, wooden, ...); nullopt if the name
// is not known (case-insensitive).
std::optional<Rgb3> NamedColor(std::string_view name);

struct MatchVerdict {
  bool accepted = true;
  std::string reason;  // Why it was rejected (e.g. "color red, goal blue"); empty if accepted.
};

class GoalMatcher {
 public:
  // Object goals match every detection of the category. Errors: kInvalidArgument (an image
  // goal whose image_png does not decode, or is smaller than 8x8 pixels).
  static Result<GoalMatcher> Create(const GoalSpec& goal);

  // Whether `detection` (already of the goal's category, with a mask of its box's size or
  // none) may be the goal's instance. `rgb` is the observation's colour image (may be empty).
  MatchVerdict Judge(const Detection& detection, const Image& rgb) const;

  const std::map<std::string, std::string>& attributes() const { return attributes_; }
  // Image goals: colours sampled from the goal view's centre (empty otherwise).
  const std::vector<Rgb3>& goal_colors() const { return goal_colors_; }

 private:
  std::map<std::string, std::string> attributes_;  // Text goals.
  std::vector<Rgb3> goal_colors_;                  // Image goals.
};

}  // namespace reasonnavi::executor
