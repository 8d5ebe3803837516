// builtin:prior: object-to-room priors over room names, best-vantage node by ray casting.
#include "reasonnavi/reasoning/prior.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>

#include "reasonnavi/core/grid_traversal.hpp"
#include "reasonnavi/core/text.hpp"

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
  static const std::vector<TypeRule> kRules = {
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
  return kRules;
}

using Prior = std::vector<std::pair<std::string, double>>;

// The project's object-to-room table: P(room type | object), each row summing to about 1.
const std::map<std::string, Prior>& PriorTable() {
  static const std::map<std::string, Prior> kTable = {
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
  return kTable;
}

// Synonyms (multi-word first) -> table key.
const std::vector<std::pair<const char*, const char*>>& Synonyms() {
  static const std::vector<std::pair<const char*, const char*>> kSynonyms = {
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
  return kSynonyms;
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

namespace {

// Words that start a relation to something else (they end a phrase).
constexpr const char* kRelationWords[] = {"near", "next",  "by",     "beside",  "on",      "in",
                                          "at",   "under", "with",   "behind",  "between", "inside",
                                          "of",   "and",   "facing", "opposite"};

bool IsRelationWord(std::string_view w) {
  return std::find(std::begin(kRelationWords), std::end(kRelationWords), w) !=
         std::end(kRelationWords);
}

// The words of `text`, lower case; punctuation becomes a "," token (it ends phrases).
std::vector<std::string> Tokens(std::string_view text) {
  std::vector<std::string> out;
  std::string word;
  auto flush = [&] {
    if (!word.empty()) out.push_back(std::move(word));
    word.clear();
  };
  for (unsigned char c : text) {
    if (std::isalnum(c)) {
      word.push_back(static_cast<char>(std::tolower(c)));
      continue;
    }
    flush();
    if (!std::isspace(c) && c != '-' && c != '\'') out.emplace_back(",");
  }
  flush();
  return out;
}

std::string Join(const std::vector<std::string>& words, std::size_t from, std::size_t to) {
  std::string out;
  for (std::size_t i = from; i < to; ++i) out += (out.empty() ? "" : " ") + words[i];
  return out;
}

// The prior table keys that `phrase` names, in table order without repeats.
std::vector<std::string> ObjectsNamed(const std::string& phrase) {
  std::vector<std::string> out;
  const std::string padded = PaddedWords(phrase);
  auto add = [&](const std::string& key) {
    if (std::find(out.begin(), out.end(), key) == out.end()) out.push_back(key);
  };
  for (const auto& [word, key] : Synonyms()) {
    if (padded.find(PaddedWords(word)) != std::string::npos) add(key);
  }
  for (const auto& [key, prior] : PriorTable()) {
    if (padded.find(PaddedWords(key)) != std::string::npos) add(key);
  }
  return out;
}

// P(type | object) from a prior row; 0 if the row omits the type.
double PriorOf(const Prior& prior, const std::string& type) {
  for (const auto& [t, p] : prior) {
    if (t == type) return p;
  }
  return 0.0;
}

}  // namespace

GoalWords ReadGoalWords(const GoalSpec& goal) {
  GoalWords g;
  g.object = GoalObject(goal);
  if (goal.kind != GoalKind::kText) return g;
  const std::vector<std::string> t = Tokens(goal.text);
  std::size_t target_end = 0;  // The target phrase: up to the first relation word.
  while (target_end < t.size() && t[target_end] != "," && !IsRelationWord(t[target_end]))
    ++target_end;
  std::string rest;  // Relation phrases other than the room's: where the anchors are.
  for (std::size_t i = target_end; i < t.size();) {
    const bool room = t[i] == "in" || t[i] == "inside";
    std::size_t j = i + 1;
    while (j < t.size() && t[j] != "," && !IsRelationWord(t[j])) ++j;
    std::size_t from = i + 1;
    while (from < j && (t[from] == "the" || t[from] == "a" || t[from] == "an")) ++from;
    const std::string phrase = Join(t, from, j);
    if (room && g.room_phrase.empty() && !RoomTypeOf(phrase).empty()) {
      g.room_phrase = phrase;
      g.room_type = RoomTypeOf(phrase);
    } else if (!phrase.empty()) {
      rest += phrase + " , ";
    }
    i = j;
  }
  for (const std::string& key : ObjectsNamed(rest)) {
    if (key != g.object) g.anchors.push_back(key);
  }
  return g;
}

namespace {

struct ScoredRoom {
  RoomId room;
  double score;
};

// Room scores: the object's prior (rooms of unknown type share a small weight), times each
// anchor's prior; a room of the named type (or with the named name) comes first.
std::vector<ScoredRoom> ScoreRooms(const GoalWords& words, const SiteMap& site) {
  const Prior prior = ObjectRoomPrior(words.object);
  double total_area = 0.0;
  for (const Room& room : site.rooms) total_area += room.area_m2;
  std::vector<ScoredRoom> scored;
  for (const Room& room : site.rooms) {
    const bool has_nodes = std::any_of(site.nodes.begin(), site.nodes.end(),
                                       [&](const NavNode& n) { return n.room == room.id; });
    if (!has_nodes) continue;
    std::string type = RoomTypeOf(room.type);
    if (type.empty()) type = RoomTypeOf(room.name);
    double weight = type.empty() ? 0.05 : 0.0;  // Unknown rooms: a small uniform chance.
    if (!type.empty() && PriorOf(prior, type) > 0.0) {
      weight = PriorOf(prior, type) + 0.1;  // A known matching type always beats an unknown room.
    }
    if (prior.empty()) weight = 0.05;
    for (const std::string& anchor : words.anchors) {
      weight *= type.empty() ? 0.2 : PriorOf(ObjectRoomPrior(anchor), type) + 0.1;
    }
    if (!words.room_type.empty() && type == words.room_type) weight += 10.0;
    if (!words.room_phrase.empty() && ToLower(room.name) == words.room_phrase) weight += 20.0;
    // Ties go to the larger room (more floor, more furniture).
    const double size_term = total_area > 0 ? 0.01 * room.area_m2 / total_area : 0.0;
    scored.push_back({room.id, weight + size_term});
  }
  std::stable_sort(scored.begin(), scored.end(),
                   [](const ScoredRoom& a, const ScoredRoom& b) { return a.score > b.score; });
  return scored;
}

// A plan text label inside `room` that names an anchor (or the object itself); nullopt if none.
std::optional<TextLabel> AnchorLabel(const GoalWords& words, const SiteMap& site, RoomId room) {
  std::vector<std::string> wanted = words.anchors;
  if (!words.object.empty()) wanted.push_back(words.object);
  for (const std::string& key : wanted) {
    for (const TextLabel& label : site.plan.labels) {
      const std::optional<Cell> cell = site.plan.grid.frame.WorldToCell(label.position);
      if (!cell || !site.room_labels.Contains(*cell) ||
          site.room_labels.at(*cell) != room.value + 1) {
        continue;
      }
      const std::vector<std::string> named = ObjectsNamed(label.text);
      if (std::find(named.begin(), named.end(), key) != named.end()) return label;
    }
  }
  return std::nullopt;
}

}  // namespace

Result<Candidate> PriorCandidate(const GoalSpec& goal, const SiteMap& site, double sensor_range_m) {
  const GoalWords words = ReadGoalWords(goal);
  const std::vector<ScoredRoom> scored = ScoreRooms(words, site);
  if (scored.empty()) {
    return MakeError(ErrorCode::kFailedPrecondition, "map '", site.name,
                     "' has no room with navigation nodes");
  }
  Candidate c;
  c.reasoner = "builtin:prior";
  c.room = scored.front().room;
  for (std::size_t i = 1; i < scored.size() && i <= 2; ++i)
    c.room_alternatives.push_back(scored[i].room);
  // Nodes by best vantage; with an anchor's label in the room, nearest that label first.
  const std::optional<TextLabel> anchor = AnchorLabel(words, site, c.room);
  std::vector<std::pair<double, NodeId>> ranked;
  for (const NavNode& n : site.nodes) {
    if (n.room != c.room) continue;
    const double area = VisibleFreeArea(site.plan.grid, n.position, sensor_range_m);
    ranked.emplace_back(anchor ? -Distance(n.position, anchor->position) : area, n.id);
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  c.node = ranked.front().second;
  c.position = site.nodes[static_cast<std::size_t>(c.node.value)].position;
  for (std::size_t i = 1; i < ranked.size() && i <= 2; ++i)
    c.node_alternatives.push_back(ranked[i].second);
  const Room& room = site.rooms[static_cast<std::size_t>(c.room.value)];
  std::string why = "by name/type prior";
  if (!words.room_type.empty()) why = "by the room words '" + words.room_phrase + "'";
  for (const std::string& a : words.anchors) why += ", anchor '" + a + "'";
  const int node_number = site.nodes[static_cast<std::size_t>(c.node.value)].number;
  c.text = "builtin:prior: object '" + words.object + "', room " + std::to_string(room.number) +
           (room.name.empty() ? "" : " (" + room.name + ")") + " " + why + ", node " +
           std::to_string(node_number) +
           (anchor ? " nearest the label '" + anchor->text + "'"
                   : " by best vantage (" + std::to_string(static_cast<int>(ranked.front().first)) +
                         " m^2 visible)");
  return c;
}

}  // namespace reasonnavi::reasoning
