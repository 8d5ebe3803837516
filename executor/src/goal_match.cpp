// Instance goals: what a text or image goal says about its object, and the detections that
// contradict it.
#include "reasonnavi/executor/goal_match.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>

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

Result<GoalMatcher> GoalMatcher::Create(const GoalSpec& goal) {
  GoalMatcher m;
  if (goal.kind == GoalKind::kText) m.attributes_ = ParseGoalAttributes(goal.text);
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
