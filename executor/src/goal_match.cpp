// Instance goals: what a text or image goal says about its object, and the detections that
// contradict it.
#include "reasonnavi/executor/goal_match.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "back_projection.hpp"
#include "reasonnavi/core/text.hpp"

namespace reasonnavi::executor {
namespace {

constexpr double kHueTolerance = 0.04;  // Chromaticity, max over channels.
constexpr double kDarkChannel = 60.0;   // Both this dark: hue is not measurable.
constexpr double kNamedLow = 0.45;      // Measured / named reference brightness.
constexpr double kNamedHigh = 1.05;
constexpr double kMeasuredLow = 0.6;  // Measured / measured brightness.
constexpr double kMeasuredHigh = 1.7;
constexpr double kGoalViewLow = 0.65;   // Goal view pixel / named reference (views 0.6-2.5 m).
constexpr double kMinGoalShare = 0.08;  // Of the goal view's centre.
constexpr int kMinMaskPixels = 10;      // For a measured detection colour.
constexpr std::size_t kMaxGoalSamples = 4096;
constexpr int kMinPositionPixels = 10;             // Valid depth pixels for a detection position.
constexpr std::size_t kMaxPositionSamples = 1024;  // Pixels sampled per detection.
constexpr double kMergeRadiusM = 0.75;             // Sightings this close are one seen object.
// An object stands inside its room and its surface median inside its footprint: a position this
// close to a described room is no evidence (depth and pose noise, rasterised rooms) [m].
constexpr double kRoomMarginM = 0.1;
constexpr double kNearRadiusM = 3.0;       // The description's neighbours lie within this [m].
constexpr double kNeighbourMarginM = 0.5;  // Surface median vs object centre [m].
constexpr int kMinUnnamedSightings = 2;    // A false positive is seen once.

struct NamedRgb {
  const char* name;
  Rgb3 rgb;
};

// Common furniture colour names and a typical sRGB value of each.
constexpr NamedRgb kPalette[] = {
    {"red", {200, 40, 40}},     {"blue", {40, 80, 200}},    {"green", {50, 150, 60}},
    {"yellow", {220, 200, 50}}, {"white", {235, 235, 235}}, {"black", {35, 35, 35}},
    {"grey", {128, 128, 128}},  {"gray", {128, 128, 128}},  {"brown", {120, 80, 40}},
    {"beige", {215, 195, 160}}, {"orange", {230, 130, 40}}, {"purple", {120, 60, 150}},
    {"pink", {230, 150, 170}},  {"wooden", {150, 105, 60}}, {"teal", {40, 140, 140}},
    {"navy", {30, 40, 100}},    {"cream", {240, 230, 200}}, {"silver", {190, 190, 195}},
};

// Attribute words of a target phrase, by Detection::attributes key (colours: kPalette).
constexpr std::pair<const char*, const char*> kAttributeWords[] = {
    {"single", "size"},  {"double", "size"},    {"twin", "size"},      {"queen", "size"},
    {"king", "size"},    {"small", "size"},     {"large", "size"},     {"big", "size"},
    {"office", "style"}, {"armchair", "style"}, {"recliner", "style"},
};

// Words that end the target phrase and start a relation to something else.
constexpr const char* kRelationWords[] = {"near", "next",  "by",   "beside", "in",      "on",
                                          "at",   "under", "with", "behind", "between", "of"};

std::string CanonicalColor(std::string name) {
  name = ToLower(name);
  return name == "gray" ? "grey" : name;
}

// The lower-case words of the phrase that names the goal object (up to the first relation
// word or punctuation mark).
std::vector<std::string> TargetPhraseWords(std::string_view text) {
  std::vector<std::string> words;
  std::string word;
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isalnum(c) || ch == '-') {
      word.push_back(static_cast<char>(std::tolower(c)));
      continue;
    }
    if (!word.empty()) {
      if (std::find(std::begin(kRelationWords), std::end(kRelationWords), word) !=
          std::end(kRelationWords)) {
        return words;
      }
      words.push_back(std::move(word));
      word.clear();
    }
    if (ch != ' ' && ch != '\t' && ch != '\n') return words;  // Punctuation ends the phrase.
  }
  if (!word.empty()) words.push_back(std::move(word));
  return words;
}

bool SameHue(const Rgb3& a, const Rgb3& b) {
  const double ma = std::max({a[0], a[1], a[2]});
  const double mb = std::max({b[0], b[1], b[2]});
  if (ma < kDarkChannel && mb < kDarkChannel) return true;
  const double sa = a[0] + a[1] + a[2];
  const double sb = b[0] + b[1] + b[2];
  if (sa <= 0.0 || sb <= 0.0) return false;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(a[i] / sa - b[i] / sb) > kHueTolerance) return false;
  }
  return true;
}

// Whether `seen` can be `reference` under a brightness factor in [low, high].
bool Compatible(const Rgb3& seen, const Rgb3& reference, double low, double high) {
  if (!SameHue(seen, reference)) return false;
  const double ms = std::max({seen[0], seen[1], seen[2]});
  const double mr = std::max({reference[0], reference[1], reference[2]});
  if (mr < kDarkChannel) return ms < kDarkChannel / low;
  const double ratio = ms / mr;
  return ratio >= low && ratio <= high;
}

// Mean RGB of the detection's masked pixels (its box without a mask); nullopt if `rgb` is not a
// 3-channel image or too few pixels are inside it.
std::optional<Rgb3> MaskMean(const Detection& det, const Image& rgb) {
  if (rgb.channels != 3 || rgb.width <= 0 || rgb.pixels.size() != rgb.size_bytes()) return {};
  const int w = det.x1 - det.x0;
  const bool has_mask = w > 0 && det.y1 > det.y0 &&
                        det.mask.size() == static_cast<std::size_t>(w) * (det.y1 - det.y0);
  Rgb3 sum{0, 0, 0};
  int n = 0;
  for (int v = std::max(0, det.y0); v < std::min(rgb.height, det.y1); ++v) {
    for (int u = std::max(0, det.x0); u < std::min(rgb.width, det.x1); ++u) {
      if (has_mask && det.mask[static_cast<std::size_t>(v - det.y0) * w + (u - det.x0)] == 0)
        continue;
      const std::size_t p = 3 * (static_cast<std::size_t>(v) * rgb.width + u);
      for (int c = 0; c < 3; ++c) sum[c] += rgb.pixels[p + c];
      ++n;
    }
  }
  if (n < kMinMaskPixels) return {};
  for (double& c : sum) c /= n;
  return sum;
}

// Up to kMaxGoalSamples colours of the goal view's lower middle (columns 35-65%, rows 45-95%).
Result<std::vector<Rgb3>> GoalViewColors(const EncodedImage& png) {
  const cv::Mat raw(1, static_cast<int>(png.size()), CV_8UC1,
                    const_cast<std::uint8_t*>(png.data()));
  cv::Mat bgr = png.empty() ? cv::Mat() : cv::imdecode(raw, cv::IMREAD_COLOR);
  if (bgr.empty() || bgr.cols < 8 || bgr.rows < 8) {
    return MakeError(ErrorCode::kInvalidArgument, "goal.image_png: ", png.size(),
                     " bytes do not decode to an image of at least 8x8 pixels");
  }
  const int u0 = bgr.cols * 35 / 100, u1 = bgr.cols * 65 / 100;
  const int v0 = bgr.rows * 45 / 100, v1 = bgr.rows * 95 / 100;
  const auto area = static_cast<std::size_t>(u1 - u0) * static_cast<std::size_t>(v1 - v0);
  const int stride = static_cast<int>(
      std::ceil(std::sqrt(static_cast<double>(area) / static_cast<double>(kMaxGoalSamples))));
  std::vector<Rgb3> out;
  for (int v = v0; v < v1; v += stride) {
    for (int u = u0; u < u1; u += stride) {
      const cv::Vec3b px = bgr.at<cv::Vec3b>(v, u);
      out.push_back(
          {static_cast<double>(px[2]), static_cast<double>(px[1]), static_cast<double>(px[0])});
    }
  }
  return out;
}

// A description as lower-case words and single punctuation marks, parenthesised asides dropped.
std::vector<std::string> Tokens(std::string_view text) {
  std::vector<std::string> out;
  std::string word;
  int depth = 0;
  auto flush = [&] {
    if (!word.empty() && depth == 0) out.push_back(word);
    word.clear();
  };
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isalnum(c) || ch == '-') {
      word.push_back(static_cast<char>(std::tolower(c)));
      continue;
    }
    flush();
    if (ch == '(') ++depth;
    if (ch == ')') depth = std::max(0, depth - 1);
    if (depth == 0 && ch != ' ' && ch != '\t' && ch != '\n' && ch != ')') out.emplace_back(1, ch);
  }
  flush();
  return out;
}

bool IsRelation(const std::string& w) {
  return std::find(std::begin(kRelationWords), std::end(kRelationWords), w) !=
         std::end(kRelationWords);
}

bool IsPunctuation(const std::string& w) {
  return w.size() == 1 && std::ispunct(static_cast<unsigned char>(w[0])) && w != "-";
}

// Words from `i` on up to the next punctuation mark, relation word or "and" (articles
// skipped); `i` ends on the token that stopped it.
std::vector<std::string> PhraseFrom(const std::vector<std::string>& t, std::size_t& i) {
  std::vector<std::string> words;
  for (; i < t.size(); ++i) {
    const std::string& w = t[i];
    if (IsPunctuation(w) || IsRelation(w) || w == "and") break;
    if (w != "the" && w != "a" && w != "an") words.push_back(w);
  }
  return words;
}

std::string Join(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& w : words) {
    if (!out.empty()) out += ' ';
    out += w;
  }
  return out;
}

// "bedroom 2" -> "bedroom".
std::string WithoutNumber(std::string name) {
  while (!name.empty() &&
         (std::isdigit(static_cast<unsigned char>(name.back())) != 0 || name.back() == ' ')) {
    name.pop_back();
  }
  return name;
}

double DistanceToRoom(const Room& room, Point2 p) {
  if (Contains(room.polygon, p)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  const std::vector<Point2>& v = room.polygon.outer.vertices;
  for (std::size_t i = 0; i < v.size(); ++i) {
    best = std::min(best, DistanceToSegment(p, {v[i], v[(i + 1) % v.size()]}));
  }
  return best;
}

// Whether the reported attributes of a seen object contradict a phrase's.
bool Contradicts(const std::map<std::string, std::string>& seen,
                 const std::map<std::string, std::string>& said) {
  for (const auto& [key, value] : said) {
    auto it = seen.find(key);
    if (it == seen.end()) continue;
    const bool same =
        key == "color" ? CanonicalColor(it->second) == value : ToLower(it->second) == value;
    if (!same) return true;
  }
  return false;
}

std::string NeighbourList(const GoalPlace& place) {
  if (place.neighbours.empty()) return "none";
  std::string out;
  for (const GoalPhrase& n : place.neighbours) {
    if (!out.empty()) out += ", ";
    out += Join(n.words);
  }
  return out;
}

}  // namespace

std::optional<Rgb3> NamedColor(std::string_view name) {
  const std::string lower = ToLower(std::string(name));
  for (const NamedRgb& c : kPalette) {
    if (lower == c.name) return c.rgb;
  }
  return std::nullopt;
}

std::map<std::string, std::string> ParseGoalAttributes(std::string_view text) {
  std::map<std::string, std::string> out;
  for (const std::string& w : TargetPhraseWords(text)) {
    if (NamedColor(w) && !out.contains("color")) out["color"] = CanonicalColor(w);
    for (const auto& [word, key] : kAttributeWords) {
      if (w == word && !out.contains(key)) out[key] = word;
    }
  }
  return out;
}

Result<GoalMatcher> GoalMatcher::Create(const GoalSpec& goal, std::vector<Room> rooms) {
  GoalMatcher m;
  m.category_ = ToLower(goal.category);
  if (goal.kind == GoalKind::kText) {
    m.text_goal_ = true;
    m.attributes_ = ParseGoalAttributes(goal.text);
    m.place_ = ParseGoalPlace(goal.text);
  }
  m.instance_goal_ = goal.kind == GoalKind::kText || goal.kind == GoalKind::kImage;
  m.rooms_ = std::move(rooms);
  for (const Room& r : m.rooms_) {
    const std::string name = ToLower(r.name);
    const std::string& said = m.place_.room;
    m.described_room_.push_back(
        !said.empty() && (name == said || WithoutNumber(name) == said || ToLower(r.type) == said));
  }
  if (goal.kind == GoalKind::kImage) {
    RN_ASSIGN_OR_RETURN(m.goal_colors_, GoalViewColors(goal.image_png));
  }
  return m;
}

MatchVerdict GoalMatcher::Judge(const Detection& detection, const Image& rgb) const {
  // Reported attributes first: they name what the detector saw.
  for (const auto& [key, value] : attributes_) {
    auto it = detection.attributes.find(key);
    if (it == detection.attributes.end()) continue;
    const bool same =
        key == "color" ? CanonicalColor(it->second) == value : ToLower(it->second) == value;
    if (!same) {
      std::string reason = key;
      reason += " ";
      reason += it->second;
      reason += ", goal ";
      reason += value;
      return {false, reason};
    }
  }
  std::optional<Rgb3> color;
  bool named = false;
  if (auto it = detection.attributes.find("color"); it != detection.attributes.end()) {
    color = NamedColor(it->second);
    named = color.has_value();
  }
  if (!color) color = MaskMean(detection, rgb);
  if (!color) return {};
  if (auto it = attributes_.find("color");
      it != attributes_.end() && !named && !detection.attributes.contains("color")) {
    const std::optional<Rgb3> goal = NamedColor(it->second);
    if (goal && !Compatible(*color, *goal, kNamedLow, kNamedHigh)) {
      return {false, "measured colour is not " + it->second};
    }
  }
  if (goal_colors_.empty()) return {};
  // Image goals: a named colour is the reference of the goal view's shaded pixels; a measured
  // one was shaded too, so the brightness range is wider both ways.
  const double low = named ? kGoalViewLow : kMeasuredLow;
  const double high = named ? kNamedHigh : kMeasuredHigh;
  const auto covered = std::count_if(goal_colors_.begin(), goal_colors_.end(), [&](const Rgb3& px) {
    return Compatible(px, *color, low, high);
  });
  const double share = static_cast<double>(covered) / static_cast<double>(goal_colors_.size());
  if (share < kMinGoalShare) {
    return {false, "its colour covers " + std::to_string(static_cast<int>(share * 100.0)) +
                       "% of the goal view's centre"};
  }
  return {};
}

}  // namespace reasonnavi::executor

namespace reasonnavi::executor {

bool GoalPhrase::Names(std::string_view category) const {
  std::vector<std::string> cat;
  std::size_t i = 0;
  for (const std::string& w : Tokens(category)) {
    if (!IsPunctuation(w)) cat.push_back(w);
  }
  if (cat.empty() || cat.size() > words.size()) return false;
  const std::size_t offset = words.size() - cat.size();
  for (; i < cat.size(); ++i) {
    if (words[offset + i] != cat[i]) return false;
  }
  return true;
}

GoalPlace ParseGoalPlace(std::string_view text) {
  const std::vector<std::string> t = Tokens(text);
  GoalPlace place;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] == "in" && place.room.empty()) {
      ++i;
      place.room = Join(PhraseFrom(t, i));
      --i;
      continue;
    }
    const bool near = t[i] == "near" || t[i] == "by" || t[i] == "beside" || t[i] == "next";
    if (!near || !place.neighbours.empty()) continue;
    ++i;
    if (i < t.size() && t[i] == "to") ++i;
    for (;;) {
      GoalPhrase n;
      n.words = PhraseFrom(t, i);
      if (n.words.empty()) break;
      n.attributes = ParseGoalAttributes(Join(n.words));
      place.neighbours.push_back(std::move(n));
      if (i >= t.size() || t[i] != "and") break;
      ++i;
    }
    --i;
  }
  return place;
}

std::optional<Point2> DetectionPosition(const Detection& det, const Observation& obs) {
  const std::optional<Sighting> s = BackProjectDetection(
      det, obs, {.min_pixels = kMinPositionPixels, .max_samples = kMaxPositionSamples});
  if (!s) return std::nullopt;
  return s->centroid;
}

void SeenObjects::Add(const Detection& detection, Point2 position) {
  const std::string category = ToLower(detection.category);
  auto it = std::find_if(objects_.begin(), objects_.end(), [&](const Object& o) {
    return o.category == category && Distance(o.position, position) <= kMergeRadiusM;
  });
  if (it == objects_.end()) {
    objects_.push_back(
        {.category = category, .position = position, .attributes = detection.attributes});
    it = objects_.end() - 1;
  } else {
    const double n = it->sightings;
    it->position = {(it->position.x * n + position.x) / (n + 1),
                    (it->position.y * n + position.y) / (n + 1)};
    if (!detection.attributes.empty()) it->attributes = detection.attributes;
  }
  ++it->sightings;
}

MatchVerdict GoalMatcher::Judge(const Detection& detection, const Image& rgb,
                                std::optional<Point2> position, const SeenObjects& seen) const {
  MatchVerdict v = Judge(detection, rgb);
  if (!v.accepted || !text_goal_ || rooms_.empty() || !position) return v;
  v = JudgeRoom(*position);
  if (!v.accepted) return v;
  return JudgeNeighbours(*position, seen);
}

bool GoalMatcher::NearCandidate(Point2 p, Point2 candidate, double radius_m) const {
  if (!instance_goal_ || Distance(p, candidate) <= radius_m) return true;
  const int r = RoomAt(candidate);
  return r >= 0 && RoomAt(p) == r;
}

int GoalMatcher::RoomAt(Point2 p) const {
  for (std::size_t i = 0; i < rooms_.size(); ++i) {
    if (Contains(rooms_[i].polygon, p)) return static_cast<int>(i);
  }
  return -1;
}

MatchVerdict GoalMatcher::JudgeRoom(Point2 p) const {
  if (std::find(described_room_.begin(), described_room_.end(), true) == described_room_.end()) {
    return {};  // The site does not know the described room: no evidence.
  }
  const int r = RoomAt(p);
  if (r < 0 || described_room_[static_cast<std::size_t>(r)]) return {};
  const Room& room = rooms_[static_cast<std::size_t>(r)];
  if (room.name.empty() && room.type.empty()) return {};
  for (std::size_t i = 0; i < rooms_.size(); ++i) {
    if (described_room_[i] && DistanceToRoom(rooms_[i], p) <= kRoomMarginM) return {};
  }
  return {false,
          "in the " + (room.name.empty() ? room.type : room.name) + ", goal in the " + place_.room};
}

MatchVerdict GoalMatcher::JudgeNeighbours(Point2 p, const SeenObjects& seen) const {
  const int r = RoomAt(p);
  if (r < 0) return {};
  struct Near {
    double distance_m;
    bool named;
    const SeenObjects::Object* object;
  };
  std::vector<Near> near;
  for (const SeenObjects::Object& o : seen.objects()) {
    if (o.category == category_ || RoomAt(o.position) != r) continue;
    const double d = Distance(p, o.position);
    if (d > kNearRadiusM + kNeighbourMarginM) continue;
    const bool named =
        std::any_of(place_.neighbours.begin(), place_.neighbours.end(), [&](const GoalPhrase& n) {
          return n.Names(o.category) && !Contradicts(o.attributes, n.attributes);
        });
    near.push_back({d, named, &o});
  }
  const auto said = static_cast<std::ptrdiff_t>(place_.neighbours.size());
  for (const Near& x : near) {
    if (x.named || x.object->sightings < kMinUnnamedSightings ||
        x.distance_m > kNearRadiusM - kNeighbourMarginM) {
      continue;
    }
    const std::ptrdiff_t closer = std::count_if(near.begin(), near.end(), [&](const Near& n) {
      return n.named && n.distance_m < x.distance_m + kNeighbourMarginM;
    });
    if (closer >= said) continue;
    char distance[16];
    std::snprintf(distance, sizeof distance, "%.1f", x.distance_m);
    return {false, "a " + x.object->category + " " + distance +
                       " m away is not among its neighbours (" + NeighbourList(place_) + ")"};
  }
  return {};
}

}  // namespace reasonnavi::executor
