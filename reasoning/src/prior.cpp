// builtin:prior: object-to-room priors over room names, best-vantage node by ray casting.
#include "reasonnavi/reasoning/prior.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <numbers>

#include "reasonnavi/core/grid_traversal.hpp"

namespace reasonnavi::reasoning {
namespace {

// Lower-case words of `s` (other characters become spaces), with a space at each end, so
// that " bed " finds the whole word.
std::string PaddedWords(std::string_view s) {
  std::string out(1, ' ');
  for (unsigned char c : s)
    out.push_back(std::isalnum(c) ? static_cast<char>(std::tolower(c)) : ' ');
  out.push_back(' ');
  return out;
}

bool HasWord(const std::string& padded, std::string_view word) {
  std::string needle(1, ' ');
  needle.append(word);
  needle.push_back(' ');
  return padded.find(needle) != std::string::npos;
}

bool HasPrefixWord(const std::string& padded, std::string_view prefix) {
  std::string needle(1, ' ');
  needle.append(prefix);
  return padded.find(needle) != std::string::npos;
}

struct TypeRule {
  const char* type;
  std::vector<const char*> words;     // Whole words.
  std::vector<const char*> prefixes;  // Word starts ("bedr" matches "bedroom", "bedrm").
};

const std::vector<TypeRule>& TypeRules() {
  static const std::vector<TypeRule> rules = {
      {"bathroom",
       {"wc", "toilet", "bath", "restroom", "lavatory", "shower", "ensuite", "powder", "loo"},
       {"bathr", "washr"}},
      {"bedroom",
       {"bed", "br", "bdrm", "master", "guest", "nursery", "dorm", "sleeping"},
       {"bedr", "bedrm", "schlaf"}},
      {"kitchen", {"kit", "kitchenette", "pantry", "galley", "cook"}, {"kitch", "kuche", "cocina"}},
      {"living room",
       {"living", "lounge", "family", "sitting", "den", "salon", "tv", "great", "rec"},
       {"livin", "lounge"}},
      {"dining room", {"dining", "dinette", "dn"}, {"dinin"}},
      {"office", {"office", "study", "work", "library", "den"}, {"offic", "studi"}},
      {"hallway",
       {"hall", "corridor", "entry", "foyer", "lobby", "vestibule", "passage", "stair", "landing",
        "mudroom"},
       {"hallw", "corrid"}},
      {"garage", {"garage", "carport"}, {}},
      {"laundry", {"laundry", "utility", "wash"}, {"laund"}},
      {"closet",
       {"closet", "storage", "store", "wardrobe", "wic", "cl", "linen"},
       {"close", "stora"}},
      {"balcony", {"balcony", "patio", "terrace", "deck", "porch", "veranda"}, {"balc"}},
      {"gym", {"gym", "fitness", "exercise"}, {}},
  };
  return rules;
}

using Prior = std::vector<std::pair<std::string, double>>;

// The project's object-to-room table: P(room type | object), each row summing to about 1.
const std::map<std::string, Prior>& PriorTable() {
  static const std::map<std::string, Prior> table = {
      // HM3D ObjectNav categories.
      {"chair",
       {{"dining room", 0.35},
        {"office", 0.25},
        {"living room", 0.2},
        {"kitchen", 0.1},
        {"bedroom", 0.1}}},
      {"couch", {{"living room", 0.8}, {"office", 0.07}, {"bedroom", 0.08}, {"hallway", 0.05}}},
      {"potted plant",
       {{"living room", 0.4},
        {"hallway", 0.2},
        {"dining room", 0.15},
        {"balcony", 0.15},
        {"office", 0.1}}},
      {"bed", {{"bedroom", 0.95}, {"living room", 0.05}}},
      {"toilet", {{"bathroom", 1.0}}},
      {"tv", {{"living room", 0.7}, {"bedroom", 0.2}, {"office", 0.05}, {"gym", 0.05}}},
      // Common household objects.
      {"sink", {{"kitchen", 0.5}, {"bathroom", 0.45}, {"laundry", 0.05}}},
      {"refrigerator", {{"kitchen", 0.95}, {"garage", 0.05}}},
      {"oven", {{"kitchen", 1.0}}},
      {"stove", {{"kitchen", 1.0}}},
      {"microwave", {{"kitchen", 0.95}, {"office", 0.05}}},
      {"dishwasher", {{"kitchen", 1.0}}},
      {"bathtub", {{"bathroom", 1.0}}},
      {"shower", {{"bathroom", 1.0}}},
      {"towel", {{"bathroom", 0.85}, {"laundry", 0.1}, {"kitchen", 0.05}}},
      {"mirror", {{"bathroom", 0.5}, {"bedroom", 0.3}, {"hallway", 0.2}}},
      {"desk", {{"office", 0.65}, {"bedroom", 0.3}, {"living room", 0.05}}},
      {"computer", {{"office", 0.7}, {"bedroom", 0.25}, {"living room", 0.05}}},
      {"laptop", {{"office", 0.55}, {"bedroom", 0.25}, {"living room", 0.2}}},
      {"table", {{"dining room", 0.45}, {"kitchen", 0.25}, {"living room", 0.2}, {"office", 0.1}}},
      {"dresser", {{"bedroom", 0.95}, {"hallway", 0.05}}},
      {"wardrobe", {{"bedroom", 0.8}, {"closet", 0.2}}},
      {"nightstand", {{"bedroom", 1.0}}},
      {"pillow", {{"bedroom", 0.6}, {"living room", 0.4}}},
      {"lamp", {{"living room", 0.4}, {"bedroom", 0.4}, {"office", 0.2}}},
      {"bookshelf", {{"living room", 0.4}, {"office", 0.4}, {"bedroom", 0.2}}},
      {"book", {{"living room", 0.35}, {"office", 0.35}, {"bedroom", 0.3}}},
      {"mug", {{"kitchen", 0.6}, {"dining room", 0.2}, {"office", 0.2}}},
      {"cup", {{"kitchen", 0.6}, {"dining room", 0.25}, {"office", 0.15}}},
      {"bottle", {{"kitchen", 0.6}, {"dining room", 0.2}, {"living room", 0.2}}},
      {"plate", {{"kitchen", 0.6}, {"dining room", 0.4}}},
      {"washing machine", {{"laundry", 0.8}, {"bathroom", 0.1}, {"kitchen", 0.1}}},
      {"fireplace", {{"living room", 0.9}, {"dining room", 0.1}}},
      {"piano", {{"living room", 0.9}, {"hallway", 0.1}}},
      {"clock", {{"living room", 0.4}, {"kitchen", 0.3}, {"hallway", 0.3}}},
      {"car", {{"garage", 1.0}}},
      {"bicycle", {{"garage", 0.7}, {"hallway", 0.3}}},
      {"treadmill", {{"gym", 0.8}, {"garage", 0.2}}},
      {"armchair", {{"living room", 0.7}, {"bedroom", 0.2}, {"office", 0.1}}},
      {"cabinet", {{"kitchen", 0.5}, {"bathroom", 0.2}, {"living room", 0.2}, {"office", 0.1}}},
      {"counter", {{"kitchen", 0.9}, {"bathroom", 0.1}}},
      {"shoe", {{"hallway", 0.6}, {"closet", 0.2}, {"bedroom", 0.2}}},
      {"coat", {{"hallway", 0.6}, {"closet", 0.4}}},
  };
  return table;
}

// Synonyms (multi-word first) -> table key.
const std::vector<std::pair<const char*, const char*>>& Synonyms() {
  static const std::vector<std::pair<const char*, const char*>> synonyms = {
      {"potted plant", "potted plant"},
      {"house plant", "potted plant"},
      {"tv monitor", "tv"},
      {"washing machine", "washing machine"},
      {"sofa chair", "armchair"},
      {"night stand", "nightstand"},
      {"coffee mug", "mug"},
      {"dining table", "table"},
      {"book shelf", "bookshelf"},
      {"couch", "couch"},
      {"sofa", "couch"},
      {"settee", "couch"},
      {"plant", "potted plant"},
      {"plants", "potted plant"},
      {"bed", "bed"},
      {"beds", "bed"},
      {"toilet", "toilet"},
      {"tv", "tv"},
      {"television", "tv"},
      {"monitor", "tv"},
      {"chair", "chair"},
      {"chairs", "chair"},
      {"stool", "chair"},
      {"fridge", "refrigerator"},
      {"washer", "washing machine"},
      {"tub", "bathtub"},
      {"armchair", "armchair"},
      {"recliner", "armchair"},
  };
  return synonyms;
}

}  // namespace

std::string RoomTypeOf(std::string_view name_or_type) {
  const std::string padded = PaddedWords(name_or_type);
  for (const TypeRule& rule : TypeRules()) {
    if (HasWord(padded, rule.type)) return rule.type;
    std::string type_padded = PaddedWords(rule.type);
    if (padded.find(type_padded) != std::string::npos) return rule.type;
  }
  for (const TypeRule& rule : TypeRules()) {
    for (const char* w : rule.words) {
      if (HasWord(padded, w)) return rule.type;
    }
    for (const char* p : rule.prefixes) {
      if (HasPrefixWord(padded, p)) return rule.type;
    }
  }
  return "";
}

std::vector<std::pair<std::string, double>> ObjectRoomPrior(std::string_view category) {
  const std::string padded = PaddedWords(category);
  const auto& table = PriorTable();
  for (const auto& [word, key] : Synonyms()) {
    if (padded.find(PaddedWords(word)) != std::string::npos) return table.at(key);
  }
  for (const auto& [key, prior] : table) {
    if (padded.find(PaddedWords(key)) != std::string::npos) return prior;
  }
  return {};
}

std::string GoalObject(const GoalSpec& goal) {
  if (!goal.category.empty()) return goal.category;
  const std::string padded = PaddedWords(goal.text);
  for (const auto& [word, key] : Synonyms()) {
    if (padded.find(PaddedWords(word)) != std::string::npos) return key;
  }
  for (const auto& [key, prior] : PriorTable()) {
    if (padded.find(PaddedWords(key)) != std::string::npos) return key;
  }
  return "";
}

double VisibleFreeArea(const OccupancyGrid& grid, Point2 p, double range_m) {
  constexpr int kRays = 72;
  const double dtheta = 2.0 * std::numbers::pi / kRays;
  double area = 0.0;
  for (int i = 0; i < kRays; ++i) {
    const double theta = i * dtheta;
    const Point2 dir{std::cos(theta), std::sin(theta)};
    // Free length of the ray: up to where it enters the first cell that is not free.
    double r = range_m;
    TraverseSegment(grid.frame, p, p + dir * range_m, [&](const CellSpan& span) {
      if (grid.IsFree(span.cell)) return true;
      r = span.t_enter * range_m;
      return false;
    });
    area += 0.5 * r * r * dtheta;
  }
  return area;
}

Result<Candidate> PriorCandidate(const GoalSpec& goal, const SiteMap& site, double sensor_range_m) {
  const auto prior = ObjectRoomPrior(GoalObject(goal));
  double total_area = 0.0;
  for (const Room& room : site.rooms) total_area += room.area_m2;
  struct Scored {
    RoomId room;
    double score;
  };
  std::vector<Scored> scored;
  for (const Room& room : site.rooms) {
    const bool has_nodes = std::any_of(site.nodes.begin(), site.nodes.end(),
                                       [&](const NavNode& n) { return n.room == room.id; });
    if (!has_nodes) continue;
    std::string type = RoomTypeOf(room.type);
    if (type.empty()) type = RoomTypeOf(room.name);
    double weight = type.empty() ? 0.05 : 0.0;  // Unknown rooms: a small uniform chance.
    for (const auto& [t, p] : prior) {
      if (t == type) weight = p + 0.1;  // A known matching type always beats an unknown room.
    }
    if (prior.empty()) weight = 0.05;
    // Ties go to the larger room (more floor, more furniture).
    const double size_term = total_area > 0 ? 0.01 * room.area_m2 / total_area : 0.0;
    scored.push_back({room.id, weight + size_term});
  }
  if (scored.empty()) {
    return MakeError(ErrorCode::kFailedPrecondition, "map '", site.name,
                     "' has no room with navigation nodes");
  }
  std::stable_sort(scored.begin(), scored.end(),
                   [](const Scored& a, const Scored& b) { return a.score > b.score; });
  Candidate c;
  c.reasoner = "builtin:prior";
  c.room = scored.front().room;
  for (std::size_t i = 1; i < scored.size() && i <= 2; ++i)
    c.room_alternatives.push_back(scored[i].room);
  std::vector<std::pair<double, NodeId>> vantage;
  for (const NavNode& n : site.nodes) {
    if (n.room == c.room) {
      vantage.emplace_back(VisibleFreeArea(site.plan.grid, n.position, sensor_range_m), n.id);
    }
  }
  std::stable_sort(vantage.begin(), vantage.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  c.node = vantage.front().second;
  c.position = site.nodes[static_cast<std::size_t>(c.node.value)].position;
  for (std::size_t i = 1; i < vantage.size() && i <= 2; ++i)
    c.node_alternatives.push_back(vantage[i].second);
  const Room& room = site.rooms[static_cast<std::size_t>(c.room.value)];
  c.text = "builtin:prior: object '" + GoalObject(goal) + "', room " + std::to_string(room.number) +
           (room.name.empty() ? "" : " (" + room.name + ")") + " by name/type prior, node " +
           std::to_string(site.nodes[static_cast<std::size_t>(c.node.value)].number) +
           " by best vantage (" + std::to_string(static_cast<int>(vantage.front().first)) +
           " m^2 visible)";
  return c;
}

}  // namespace reasonnavi::reasoning
