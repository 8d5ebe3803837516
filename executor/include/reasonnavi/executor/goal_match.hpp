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
// Text goals also say where the instance is (ParseGoalPlace): "... in the kitchen, near the
// wooden table and the green plant". With the site's rooms and the objects seen so far in the
// episode (SeenObjects), a detection is also judged by its back-projected position (the
// per-axis median of its masked depth pixels, world frame; the navigator back-projects each
// detection once per step and passes that position to every check):
//   room        rejected when it lies in a known room (name or type) that is not the described
//               one, more than 0.1 m from every room that is (none is: no room check);
//   neighbours  the description names the one or two objects of other categories nearest to
//               the instance within 3 m in its room. Rejected when a seen object of another,
//               unnamed category (or of a named category with a contradicting colour) lies in
//               the detection's room, within 3 m of it, and fewer seen objects matching the
//               named neighbours are closer to it (0.5 m margin for the surface-median error).
//               Needs the detection's room; objects never seen are no evidence.
//
// Which instance an image or text goal means is also told by where the reasoner put it: the
// candidate it was chosen near. A detection far from the candidate the robot heads for (outside
// the candidate's room and more than VerificationConfig::near_candidate_m from it,
// NearCandidate) is another instance of the same look until the candidates are visited; the
// navigator remembers it and goes to it only when no candidate is left. In paper mode there is
// no next candidate, so such a far twin is never visited. Object goals (any instance) accept it
// on the way.
//
// Example:
//   RN_ASSIGN_OR_RETURN(GoalMatcher matcher, GoalMatcher::Create(goal, site.rooms));
//   SeenObjects seen;
//   for (const Detection& d : observation.detections) {
//     if (auto p = DetectionPosition(d, observation)) seen.Add(d, *p);
//   }
//   const std::optional<Point2> at = DetectionPosition(detection, observation);
//   if (!matcher.Judge(detection, observation.rgb, at, seen).accepted) continue;
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "reasonnavi/core/agent.hpp"
#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/image.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/site.hpp"

namespace reasonnavi::executor {

// Attributes a text goal gives its target, keyed like Detection::attributes ("color", "size",
// "style"). Only words of the target phrase count, not those of its neighbours.
std::map<std::string, std::string> ParseGoalAttributes(std::string_view text);

using Rgb3 = std::array<double, 3>;  // R, G, B in [0, 255].

// The sRGB reference of a colour name (red, blue, grey/gray, wooden, ...); nullopt if the name
// is not known (case-insensitive).
std::optional<Rgb3> NamedColor(std::string_view name);

// A noun phrase of a description: its words (lower case) and the attributes they give.
struct GoalPhrase {
  std::vector<std::string> words;                 // e.g. {"wooden", "table"}.
  std::map<std::string, std::string> attributes;  // e.g. {"color": "wooden"}.

  // Whether `category` (one or more words) ends the phrase ("table" ends "wooden table").
  bool Names(std::string_view category) const;
};

// Where a text goal puts its instance.
struct GoalPlace {
  std::string room;                    // "kitchen", "living room"; empty if not said.
  std::vector<GoalPhrase> neighbours;  // After "near"/"next to"/"by"/"beside", split by "and".
};

// The room and neighbour phrases of a description such as "The red chair in the dining room,
// near the wooden table and the green plant." (the phrase forms sim::DescribeObject writes).
GoalPlace ParseGoalPlace(std::string_view text);

// The world position of a detection: per-axis median of its masked depth pixels (its box's
// without a mask), back-projected with the observation's pose and intrinsics; nullopt with
// fewer than 10 valid pixels or unusable depth/intrinsics.
std::optional<Point2> DetectionPosition(const Detection& detection, const Observation& obs);

// The objects seen so far in an episode: every detection's position (DetectionPosition, or the
// navigator's sighting), merged per category within 0.75 m into one object (running mean; the
// last reported attributes).
class SeenObjects {
 public:
  struct Object {
    std::string category;  // Lower case.
    Point2 position;       // World [m].
    std::map<std::string, std::string> attributes;
    int sightings = 0;
  };
  // Records `detection` (its category and attributes) at `position` (world [m]).
  void Add(const Detection& detection, Point2 position);
  const std::vector<Object>& objects() const { return objects_; }

 private:
  std::vector<Object> objects_;
};

struct MatchVerdict {
  bool accepted = true;
  std::string reason;  // Why it was rejected (e.g. "color red, goal blue"); empty if accepted.
};

class GoalMatcher {
 public:
  // Object goals match every detection of the category. `rooms` (world frame) are the site's,
  // for a text goal's room and neighbour checks; empty: neither is made.
  // Errors: kInvalidArgument (an image goal whose image_png does not decode, or is smaller
  // than 8x8 pixels).
  static Result<GoalMatcher> Create(const GoalSpec& goal, std::vector<Room> rooms = {});

  // Whether `detection` (already of the goal's category, with a mask of its box's size or
  // none) may be the goal's instance, by its attributes and colour only. `rgb` is the
  // observation's colour image (may be empty).
  MatchVerdict Judge(const Detection& detection, const Image& rgb) const;
  // The same, then a text goal's room and neighbours, from the detection's back-projected
  // `position` (world [m]; nullopt: neither check) and the objects `seen` so far (which may
  // include this frame's detections).
  MatchVerdict Judge(const Detection& detection, const Image& rgb, std::optional<Point2> position,
                     const SeenObjects& seen) const;

  // Whether a detection at `p` (world [m]) may be the goal's instance while the robot heads for
  // `candidate`: always for object goals; for image and text goals when `p` lies within
  // `radius_m` of the candidate (VerificationConfig::near_candidate_m) or in the site room that
  // contains it.
  bool NearCandidate(Point2 p, Point2 candidate, double radius_m) const;
  // Image and text goals (one instance), not object goals (any instance).
  bool instance_goal() const { return instance_goal_; }

  const std::map<std::string, std::string>& attributes() const { return attributes_; }
  const GoalPlace& place() const { return place_; }
  // Image goals: colours sampled from the goal view's centre (empty otherwise).
  const std::vector<Rgb3>& goal_colors() const { return goal_colors_; }

 private:
  // The index of the room containing `p` (-1: none).
  int RoomAt(Point2 p) const;
  MatchVerdict JudgeRoom(Point2 p) const;
  MatchVerdict JudgeNeighbours(Point2 p, const SeenObjects& seen) const;

  std::string category_;                           // Lower case.
  std::map<std::string, std::string> attributes_;  // Text goals.
  bool text_goal_ = false;
  bool instance_goal_ = false;
  GoalPlace place_;  // Text goals.
  std::vector<Room> rooms_;
  std::vector<bool> described_room_;  // Per room: its name or type is place_.room.
  std::vector<Rgb3> goal_colors_;     // Image goals.
};

}  // namespace reasonnavi::executor
