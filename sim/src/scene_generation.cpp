// Procedural houses, furnishing of real maps, room finding, plan.png and plan.dxf.
#include "reasonnavi/sim/scene_generation.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "random.hpp"
#include "reasonnavi/sim/world.hpp"

namespace reasonnavi::sim {
namespace {

constexpr double kPi = std::numbers::pi;

Error Bad(const std::string& field, const std::string& what) {
  return MakeError(ErrorCode::kInvalidArgument, field, ": ", what);
}

// ------------------------------------------------------------ furniture catalogue

enum class Place { kWall, kCentre, kAroundTable, kFrontOf };

struct Spec {
  const char* category;
  double w;  // Along the wall [m].
  double d;  // Depth from the wall [m].
  double h;  // Height [m].
  Place place;
  const char* symbol;
  std::vector<const char*> colors;
  const char* size = "";
  const char* style = "";
};

Spec Bed(bool dbl) {
  return {"bed",
          dbl ? 1.6 : 0.9,
          2.0,
          0.55,
          Place::kWall,
          "bed",
          {"blue", "white", "grey", "beige", "green"},
          dbl ? "double" : "single"};
}
Spec Nightstand() {
  return {"nightstand", 0.45, 0.4, 0.55, Place::kWall, "nightstand", {"wooden", "white"}};
}
Spec Wardrobe() {
  return {"wardrobe", 1.2, 0.6, 2.0, Place::kWall, "wardrobe", {"wooden", "white", "grey"}};
}
Spec Toilet() { return {"toilet", 0.42, 0.7, 0.75, Place::kWall, "toilet", {"white"}}; }
Spec Sink() { return {"sink", 0.6, 0.45, 0.85, Place::kWall, "sink", {"white"}}; }
Spec Bathtub() { return {"bathtub", 1.7, 0.75, 0.55, Place::kWall, "bathtub", {"white"}}; }
Spec Shower() { return {"shower", 0.9, 0.9, 2.0, Place::kWall, "shower", {"white"}}; }
Spec Counter() {
  return {"counter", 2.0, 0.6, 0.9, Place::kWall, "counter", {"white", "grey", "wooden"}};
}
Spec Stove() { return {"stove", 0.6, 0.6, 0.9, Place::kWall, "stove", {"black", "silver"}}; }
Spec Fridge() {
  return {"refrigerator", 0.7, 0.7, 1.8, Place::kWall, "fridge", {"silver", "white"}};
}
Spec Couch() {
  return {"couch",
          2.0,
          0.9,
          0.85,
          Place::kWall,
          "couch",
          {"grey", "blue", "brown", "green", "red", "beige"}};
}
Spec Tv() { return {"tv", 1.2, 0.4, 1.1, Place::kWall, "tv", {"black", "silver"}}; }
Spec CoffeeTable() {
  return {"coffee table", 1.0, 0.55, 0.45, Place::kCentre, "table", {"wooden", "white", "black"}};
}
Spec Armchair() {
  return {
      "chair", 0.8,       0.8, 0.85, Place::kWall, "armchair", {"grey", "red", "brown", "green"},
      "",      "armchair"};
}
Spec Plant() { return {"potted plant", 0.4, 0.4, 1.0, Place::kWall, "plant", {"green"}}; }
Spec DiningTable(bool big) {
  return {
      "table", big ? 1.6 : 1.2, 0.9, 0.75, Place::kCentre, "table", {"wooden", "white", "black"}};
}
Spec Chair() {
  return {
      "chair", 0.45, 0.45, 0.9, Place::kAroundTable, "chair", {"wooden", "black", "white", "red"}};
}
Spec Cabinet() {
  return {"cabinet", 1.0, 0.45, 1.0, Place::kWall, "cabinet", {"wooden", "white", "grey"}};
}
Spec Desk() { return {"desk", 1.4, 0.7, 0.75, Place::kWall, "desk", {"wooden", "white", "black"}}; }
Spec OfficeChair() {
  return {"chair", 0.55,    0.55, 1.0, Place::kFrontOf, "chair", {"black", "grey", "blue"},
          "",      "office"};
}
Spec Bookshelf() {
  return {"bookshelf", 0.9, 0.35, 1.8, Place::kWall, "bookshelf", {"wooden", "white"}};
}

// Furniture per room type, in placement order; the first entry is the room's key object.
std::vector<Spec> RoomRules(const std::string& type, double area, Rng& rng) {
  std::vector<Spec> s;
  if (type == "bedroom") {
    s = {Bed(area > 9.0), Nightstand(), Wardrobe()};
    if (rng.Uniform() < 0.5) s.push_back(Plant());
    if (rng.Uniform() < 0.4) s.push_back(Desk());
  } else if (type == "bathroom") {
    s = {Toilet(), Sink(), area > 5.5 ? Bathtub() : Shower()};
    if (rng.Uniform() < 0.3) s.push_back(Plant());
  } else if (type == "kitchen") {
    s = {Counter(), Stove(), Fridge()};
    if (area > 10.0) {
      s.push_back(DiningTable(false));
      s.push_back(Chair());
      s.push_back(Chair());
    }
    if (rng.Uniform() < 0.4) s.push_back(Plant());
  } else if (type == "living") {
    s = {Couch(), Tv(), CoffeeTable(), Armchair(), Plant()};
    if (rng.Uniform() < 0.5) s.push_back(Bookshelf());
  } else if (type == "dining") {
    s = {DiningTable(area > 10.0), Chair(), Chair(), Chair(), Chair(), Cabinet(), Plant()};
  } else if (type == "office") {
    s = {Desk(), OfficeChair(), Bookshelf(), Plant()};
    if (rng.Uniform() < 0.5) s.push_back(Armchair());
  } else if (type == "hallway") {
    s = {Plant(), Cabinet()};
  }
  return s;
}

// ------------------------------------------------------------ grid layout for placement

struct PlacedObject {
  SceneObject object;
  Box2 box;
  int facing = 1;  // 0 +x, 1 +y, 2 -x, 3 -y: the object's front points this way.
  std::string symbol;
};

Point2 FacingDir(int f) {
  static const Point2 kDirections[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  return kDirections[f & 3];
}

struct Layout {
  GridFrame frame;
  std::vector<std::uint8_t> wall;                            // Static walls (and unknown).
  std::vector<std::uint8_t> occ;                             // Walls + furniture.
  std::vector<std::int32_t> room;                            // 0 none, k+1 room k.
  std::vector<std::uint8_t> keep;                            // Door keep-out zones.
  double agent_radius_m = kHabitatObjectNav.agent_radius_m;  // [m]
  int main_size = 0;
  int big_components = 0;

  std::size_t Idx(int r, int c) const {
    return static_cast<std::size_t>(r) * static_cast<std::size_t>(frame.cols) +
           static_cast<std::size_t>(c);
  }
  bool In(int r, int c) const { return r >= 0 && c >= 0 && r < frame.rows && c < frame.cols; }
};

// Navigable components (same rule as World::Build): returns (largest size, count of big ones).
std::pair<int, int> NavStats(const Layout& layout) {
  const GridFrame& f = layout.frame;
  cv::Mat free_mat(f.rows + 2, f.cols + 2, CV_8U, cv::Scalar(0));
  for (int r = 0; r < f.rows; ++r) {
    for (int c = 0; c < f.cols; ++c)
      free_mat.at<std::uint8_t>(r + 1, c + 1) = layout.occ[layout.Idx(r, c)] ? 0 : 255;
  }
  cv::Mat dist;
  cv::distanceTransform(free_mat, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  const double rc = layout.agent_radius_m / f.resolution_m;
  cv::Mat nav(f.rows, f.cols, CV_8U, cv::Scalar(0));
  for (int r = 0; r < f.rows; ++r) {
    for (int c = 0; c < f.cols; ++c)
      nav.at<std::uint8_t>(r, c) = (dist.at<float>(r + 1, c + 1) - 0.5 > rc) ? 1 : 0;
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(nav, labels, stats, centroids, 4, CV_32S);
  const int min_cells = static_cast<int>(0.5 / (f.resolution_m * f.resolution_m));
  int largest = 0, big = 0;
  for (int i = 1; i < n; ++i) {
    const int a = stats.at<int>(i, cv::CC_STAT_AREA);
    largest = std::max(largest, a);
    if (a >= min_cells) ++big;
  }
  return {largest, big};
}

Polygon2 BoxPolygon(const Box2& b) {
  return Polygon2{{{b.min.x, b.min.y}, {b.max.x, b.min.y}, {b.max.x, b.max.y}, {b.min.x, b.max.y}}};
}

// Cells whose centres lie in the box.
template <typename F>
bool ForBoxCells(const Layout& layout, const Box2& b, F&& fn) {
  const GridFrame& f = layout.frame;
  const Cell c0 = f.WorldToCellUnchecked({b.min.x, b.max.y});
  const Cell c1 = f.WorldToCellUnchecked({b.max.x, b.min.y});
  for (int r = c0.row; r <= c1.row; ++r) {
    for (int c = c0.col; c <= c1.col; ++c) {
      const Point2 p = f.CellCenter({r, c});
      if (p.x < b.min.x || p.x > b.max.x || p.y < b.min.y || p.y > b.max.y) continue;
      if (!fn(r, c)) return false;
    }
  }
  return true;
}

bool BoxFree(const Layout& layout, const Box2& b, int room, bool check_keep) {
  return ForBoxCells(layout, b, [&](int r, int c) {
    if (!layout.In(r, c)) return false;
    const std::size_t i = layout.Idx(r, c);
    if (layout.occ[i]) return false;
    if (room >= 0 && layout.room[i] != room + 1) return false;
    if (check_keep && layout.keep[i]) return false;
    return true;
  });
}

void MarkBox(Layout& layout, const Box2& b, std::uint8_t v) {
  ForBoxCells(layout, b, [&](int r, int c) {
    if (layout.In(r, c)) layout.occ[layout.Idx(r, c)] = v;
    return true;
  });
}

// Box of an object of size w x d whose back edge is the line `back` (coordinate along the
// facing axis) and whose centre along the wall is `along`.
Box2 WallBox(int facing, double back, double along, double w, double d) {
  switch (facing & 3) {
    case 0:
      return {{back, along - w / 2}, {back + d, along + w / 2}};
    case 1:
      return {{along - w / 2, back}, {along + w / 2, back + d}};
    case 2:
      return {{back - d, along - w / 2}, {back, along + w / 2}};
    default:
      return {{along - w / 2, back - d}, {along + w / 2, back}};
  }
}

// Accepts a candidate box if it is free, in the room, off the door zones, leaves free space
// connected, and has a free strip in front. Marks it on success.
bool Accept(Layout& layout, const Box2& box, int room, int facing, bool front_strip) {
  if (!BoxFree(layout, box, room, true)) return false;
  if (front_strip) {
    const Point2 fd = FacingDir(facing);
    Box2 front = box;
    const double depth = 0.45;
    if (fd.x > 0) {
      front.min.x = box.max.x;
      front.max.x = box.max.x + depth;
    }
    if (fd.x < 0) {
      front.max.x = box.min.x;
      front.min.x = box.min.x - depth;
    }
    if (fd.y > 0) {
      front.min.y = box.max.y;
      front.max.y = box.max.y + depth;
    }
    if (fd.y < 0) {
      front.max.y = box.min.y;
      front.min.y = box.min.y - depth;
    }
    if (!BoxFree(layout, front, -1, false)) return false;
  }
  MarkBox(layout, box, 1);
  const auto [largest, big] = NavStats(layout);
  const double res = layout.frame.resolution_m;
  const double inflated = (box.max.x - box.min.x + 2 * layout.agent_radius_m + 2 * res) *
                          (box.max.y - box.min.y + 2 * layout.agent_radius_m + 2 * res) /
                          (res * res);
  if (big > layout.big_components ||
      largest < layout.main_size - static_cast<int>(inflated * 1.3)) {
    MarkBox(layout, box, 0);
    // Walls stay walls.
    ForBoxCells(layout, box, [&](int r, int c) {
      if (layout.In(r, c) && layout.wall[layout.Idx(r, c)]) layout.occ[layout.Idx(r, c)] = 1;
      return true;
    });
    return false;
  }
  layout.main_size = largest;
  layout.big_components = big;
  return true;
}

struct WallCandidate {
  Cell cell;
  int facing;
};

std::vector<WallCandidate> WallCandidates(const Layout& layout, int room) {
  std::vector<WallCandidate> out;
  const int dr[4] = {0, -1, 0, 1};  // Row offset of the step in facing direction (row up = +y).
  const int dc[4] = {1, 0, -1, 0};
  for (int r = 0; r < layout.frame.rows; ++r) {
    for (int c = 0; c < layout.frame.cols; ++c) {
      const std::size_t i = layout.Idx(r, c);
      if (layout.room[i] != room + 1 || layout.wall[i]) continue;
      for (int f = 0; f < 4; ++f) {
        const int br = r - dr[f], bc = c - dc[f];  // The cell behind (opposite to facing).
        if (layout.In(br, bc) && layout.wall[layout.Idx(br, bc)]) out.push_back({{r, c}, f});
      }
    }
  }
  return out;
}

std::optional<PlacedObject> PlaceWall(Layout& layout, const Spec& s, int room, Rng& rng,
                                      const std::vector<WallCandidate>& cands) {
  if (cands.empty()) return std::nullopt;
  const double res = layout.frame.resolution_m;
  for (int attempt = 0; attempt < 60; ++attempt) {
    const WallCandidate& wc =
        cands[static_cast<std::size_t>(rng.Below(static_cast<int>(cands.size())))];
    const Point2 p = layout.frame.CellCenter(wc.cell);
    const Point2 fd = FacingDir(wc.facing);
    const double back =
        (wc.facing % 2 == 0 ? p.x : p.y) - (fd.x + fd.y) * res / 2 + (fd.x + fd.y) * 0.01;
    const double along = wc.facing % 2 == 0 ? p.y : p.x;
    const Box2 box = WallBox(wc.facing, back, along, s.w, s.d);
    // Flush against the wall over most of its width.
    int behind = 0, total = 0;
    const Box2 strip = WallBox(wc.facing, back - (fd.x + fd.y) * res, along, s.w * 0.9, res * 0.8);
    ForBoxCells(layout, strip, [&](int r, int c) {
      ++total;
      if (layout.In(r, c) && layout.wall[layout.Idx(r, c)]) ++behind;
      return true;
    });
    if (total == 0 || behind * 10 < total * 8) continue;
    if (!Accept(layout, box, room, wc.facing, true)) continue;
    PlacedObject o;
    o.box = box;
    o.facing = wc.facing;
    return o;
  }
  return std::nullopt;
}

std::optional<PlacedObject> PlaceCentre(Layout& layout, const Spec& s, int room, Rng& rng) {
  std::vector<Cell> cells;
  for (int r = 0; r < layout.frame.rows; ++r) {
    for (int c = 0; c < layout.frame.cols; ++c) {
      if (layout.room[layout.Idx(r, c)] == room + 1 && !layout.occ[layout.Idx(r, c)])
        cells.push_back({r, c});
    }
  }
  if (cells.empty()) return std::nullopt;
  // Prefer the middle: sample around the room centroid.
  double sx = 0, sy = 0;
  for (const Cell& c : cells) {
    const Point2 p = layout.frame.CellCenter(c);
    sx += p.x;
    sy += p.y;
  }
  const Point2 centre{sx / static_cast<double>(cells.size()),
                      sy / static_cast<double>(cells.size())};
  for (int attempt = 0; attempt < 60; ++attempt) {
    const double jitter = 0.3 + attempt * 0.05;
    const Point2 p{centre.x + rng.Uniform(-jitter, jitter),
                   centre.y + rng.Uniform(-jitter, jitter)};
    const int facing = rng.Below(2);
    const double hw = (facing == 1 ? s.w : s.d) / 2, hd = (facing == 1 ? s.d : s.w) / 2;
    const Box2 box{{p.x - hw, p.y - hd}, {p.x + hw, p.y + hd}};
    // Room around it for people (and chairs).
    const Box2 ring{{box.min.x - 0.55, box.min.y - 0.55}, {box.max.x + 0.55, box.max.y + 0.55}};
    if (!BoxFree(layout, ring, room, false)) continue;
    if (!Accept(layout, box, room, facing, false)) continue;
    PlacedObject o;
    o.box = box;
    o.facing = facing;
    return o;
  }
  return std::nullopt;
}

std::optional<PlacedObject> PlaceAround(Layout& layout, const Spec& s, int room,
                                        const PlacedObject& anchor, Rng& rng, bool front_only) {
  const Box2& t = anchor.box;
  std::vector<std::pair<Box2, int>> slots;  // Box, facing (toward the anchor).
  const double g = 0.08;
  const double cx = (t.min.x + t.max.x) / 2, cy = (t.min.y + t.max.y) / 2;
  if (front_only) {
    const Point2 fd = FacingDir(anchor.facing);
    const Point2 c{cx + fd.x * ((t.max.x - t.min.x) / 2 + g + s.d / 2),
                   cy + fd.y * ((t.max.y - t.min.y) / 2 + g + s.d / 2)};
    slots.push_back({{{c.x - s.w / 2, c.y - s.d / 2}, {c.x + s.w / 2, c.y + s.d / 2}},
                     (anchor.facing + 2) % 4});
  } else {
    const double w = t.max.x - t.min.x, h = t.max.y - t.min.y;
    auto add = [&](Point2 c, int facing) {
      slots.push_back({{{c.x - s.w / 2, c.y - s.d / 2}, {c.x + s.w / 2, c.y + s.d / 2}}, facing});
    };
    const int nx = w >= 1.3 ? 2 : 1, ny = h >= 1.3 ? 2 : 1;
    for (int i = 0; i < nx; ++i) {
      const double x = t.min.x + w * (i + 0.5) / nx;
      add({x, t.max.y + g + s.d / 2}, 3);
      add({x, t.min.y - g - s.d / 2}, 1);
    }
    for (int i = 0; i < ny; ++i) {
      const double y = t.min.y + h * (i + 0.5) / ny;
      add({t.max.x + g + s.d / 2, y}, 2);
      add({t.min.x - g - s.d / 2, y}, 0);
    }
  }
  for (std::size_t k = slots.size(); k > 1; --k)
    std::swap(slots[k - 1], slots[static_cast<std::size_t>(rng.Below(static_cast<int>(k)))]);
  for (const auto& [box, facing] : slots) {
    if (Accept(layout, box, room, facing, false)) {
      PlacedObject o;
      o.box = box;
      o.facing = facing;
      return o;
    }
  }
  return std::nullopt;
}

std::string RoomTypeLabel(const std::string& type) {
  if (type == "living") return "living room";
  if (type == "dining") return "dining room";
  return type;
}

// Furnishes every room of the layout. Room names/types given.
std::vector<PlacedObject> Furnish(Layout& layout, const std::vector<std::string>& types, Rng& rng,
                                  int max_per_room) {
  std::vector<PlacedObject> placed;
  std::map<std::string, int> counters;
  const auto [largest, big] = NavStats(layout);
  layout.main_size = largest;
  layout.big_components = big;
  for (std::size_t k = 0; k < types.size(); ++k) {
    const int room = static_cast<int>(k);
    int cells = 0;
    for (auto v : layout.room) cells += v == room + 1 ? 1 : 0;
    const double area = cells * layout.frame.resolution_m * layout.frame.resolution_m;
    const std::vector<Spec> rules = RoomRules(types[k], area, rng);
    const auto cands = WallCandidates(layout, room);
    std::optional<PlacedObject> table, desk;
    int count = 0;
    for (const Spec& s : rules) {
      if (count >= max_per_room) break;
      std::optional<PlacedObject> o;
      if (s.place == Place::kWall) o = PlaceWall(layout, s, room, rng, cands);
      if (s.place == Place::kCentre) o = PlaceCentre(layout, s, room, rng);
      if (s.place == Place::kAroundTable && table)
        o = PlaceAround(layout, s, room, *table, rng, false);
      if (s.place == Place::kFrontOf && desk) o = PlaceAround(layout, s, room, *desk, rng, true);
      if (!o) continue;
      ++count;
      o->symbol = s.symbol;
      SceneObject& obj = o->object;
      std::string base = s.category;
      std::replace(base.begin(), base.end(), ' ', '_');
      obj.id = base + "_" + std::to_string(++counters[base]);
      obj.category = s.category;
      obj.polygon = BoxPolygon(o->box);
      obj.height_m = s.h;
      const std::string color =
          s.colors[static_cast<std::size_t>(rng.Below(static_cast<int>(s.colors.size())))];
      obj.attributes["color"] = color;
      if (*s.size) obj.attributes["size"] = s.size;
      if (*s.style) obj.attributes["style"] = s.style;
      std::string noun = s.category;
      if (std::string(s.style) == "armchair") noun = "armchair";
      if (std::string(s.style) == "office") noun = "office chair";
      obj.description = std::string("a ") + color + " ";
      if (*s.size) obj.description += std::string(s.size) + " ";
      obj.description += noun;
      if (std::string(s.symbol) == "table" && !table) table = o;
      if (std::string(s.symbol) == "desk" && !desk) desk = o;
      placed.push_back(std::move(*o));
    }
  }
  return placed;
}

// ------------------------------------------------------------ house layout

struct RoomRect {
  Box2 box;  // Wall centre lines.
  std::string type;
  std::string name;
};

struct DoorSpec {
  bool horizontal_wall;  // The wall runs along x.
  double line;           // y (horizontal wall) or x (vertical wall).
  double a, b;           // Opening along the wall.
  int swing_side;        // +1 / -1: which side of the wall the leaf swings into.
};

void SplitBsp(const Box2& b, int n, Rng& rng, std::vector<Box2>& out,
              std::vector<std::tuple<bool, double, double, double>>& splits) {
  if (n <= 1) {
    out.push_back(b);
    return;
  }
  const double w = b.max.x - b.min.x, h = b.max.y - b.min.y;
  const bool vertical = w >= h;  // Cut across the longer side.
  const int n1 = n / 2, n2 = n - n1;
  const double frac = std::clamp(static_cast<double>(n1) / n + rng.Uniform(-0.08, 0.08), 0.3, 0.7);
  if (vertical) {
    const double x = b.min.x + w * frac;
    splits.push_back({false, x, b.min.y, b.max.y});
    SplitBsp({b.min, {x, b.max.y}}, n1, rng, out, splits);
    SplitBsp({{x, b.min.y}, b.max}, n2, rng, out, splits);
  } else {
    const double y = b.min.y + h * frac;
    splits.push_back({true, y, b.min.x, b.max.x});
    SplitBsp({b.min, {b.max.x, y}}, n1, rng, out, splits);
    SplitBsp({{b.min.x, y}, b.max}, n2, rng, out, splits);
  }
}

Status CheckRange(const char* field, double lo, double hi) {
  if (!(lo > 0 && hi >= lo)) return Bad(field, "needs 0 < min <= max");
  return OkStatus();
}

Status ValidateLayoutTunables(const HouseConfig& c) {
  if (!(c.outline_margin_m >= 0 && c.outline_margin_m <= 10))
    return Bad("outline_margin_m", "must be in [0, 10]");
  if (c.hallway_min_rooms < 2) return Bad("hallway_min_rooms", "must be >= 2");
  RN_RETURN_IF_ERROR(CheckRange("room_width_min_m/max_m", c.room_width_min_m, c.room_width_max_m));
  RN_RETURN_IF_ERROR(CheckRange("room_depth_min_m/max_m", c.room_depth_min_m, c.room_depth_max_m));
  if (!(c.hallway_width_m > c.door_width_m / 2))
    return Bad("hallway_width_m", "must be > door_width_m / 2");
  RN_RETURN_IF_ERROR(CheckRange("bottom_weight_min/max", c.bottom_weight_min, c.bottom_weight_max));
  RN_RETURN_IF_ERROR(
      CheckRange("split_width_min_m/max_m", c.split_width_min_m, c.split_width_max_m));
  if (!(c.split_width_per_room_m >= 0)) return Bad("split_width_per_room_m", "must be >= 0");
  RN_RETURN_IF_ERROR(
      CheckRange("split_depth_min_m/max_m", c.split_depth_min_m, c.split_depth_max_m));
  if (!(c.door_jamb_m >= 0)) return Bad("door_jamb_m", "must be >= 0");
  if (!(c.door_swing_positive_probability >= 0 && c.door_swing_positive_probability <= 1))
    return Bad("door_swing_positive_probability", "must be in [0, 1]");
  if (!(c.door_keep_clear_m >= 0)) return Bad("door_keep_clear_m", "must be >= 0");
  if (c.max_objects_per_room < 1) return Bad("max_objects_per_room", "must be >= 1");
  return OkStatus();
}

}  // namespace

std::string_view PlanLabelsName(PlanLabels labels) {
  switch (labels) {
    case PlanLabels::kNone:
      return "none";
    case PlanLabels::kNames:
      return "names";
    case PlanLabels::kAll:
      return "all";
  }
  return "names";
}

Result<PlanLabels> ParsePlanLabels(std::string_view name) {
  for (PlanLabels l : {PlanLabels::kNone, PlanLabels::kNames, PlanLabels::kAll}) {
    if (name == PlanLabelsName(l)) return l;
  }
  return MakeError(ErrorCode::kInvalidArgument, "plan labels '", std::string(name),
                   "' is not one of none, names, all");
}

Status Validate(const HouseConfig& c) {
  if (c.rooms < 2 || c.rooms > 12) return Bad("rooms", "must be in [2, 12]");
  if (!(c.resolution_m >= 0.01 && c.resolution_m <= 0.2))
    return Bad("resolution_m", "must be in [0.01, 0.2]");
  if (!(c.plan_resolution_m >= 0.005 && c.plan_resolution_m <= 0.2))
    return Bad("plan_resolution_m", "must be in [0.005, 0.2]");
  if (!(c.wall_thickness_m >= 0.05 && c.wall_thickness_m <= 0.5))
    return Bad("wall_thickness_m", "must be in [0.05, 0.5]");
  if (!(c.door_width_m >= 0.6 && c.door_width_m <= 2.0))
    return Bad("door_width_m", "must be in [0.6, 2.0]");
  if (!(c.agent_radius_m >= 0 && c.agent_radius_m < c.door_width_m / 2))
    return Bad("agent_radius_m", "must be in [0, door_width_m / 2)");
  return ValidateLayoutTunables(c);
}

Status Validate(const FurnishConfig& c) {
  if (!(c.agent_radius_m >= 0 && c.agent_radius_m <= 1))
    return Bad("agent_radius_m", "must be in [0, 1]");
  if (!(c.min_room_area_m2 > 0)) return Bad("min_room_area_m2", "must be > 0");
  if (!(c.door_clearance_m > 0)) return Bad("door_clearance_m", "must be > 0");
  if (c.plan_resolution_m < 0) return Bad("plan_resolution_m", "must be >= 0");
  if (c.max_objects_per_room < 1) return Bad("max_objects_per_room", "must be >= 1");
  return OkStatus();
}

namespace {

std::vector<std::string> AssignTypes(const std::vector<double>& areas, Rng& rng) {
  const std::size_t m = areas.size();
  std::vector<std::string> order = {"living", "bedroom", "kitchen", "bathroom",
                                    "dining", "office",  "bedroom", "bathroom",
                                    "office", "bedroom", "dining",  "bedroom"};
  std::vector<std::string> types(order.begin(), order.begin() + static_cast<long>(m));
  std::vector<std::size_t> idx(m);
  for (std::size_t i = 0; i < m; ++i) idx[i] = i;
  std::sort(idx.begin(), idx.end(),
            [&](std::size_t a, std::size_t b) { return areas[a] > areas[b]; });
  std::vector<std::string> out(m);
  // Largest -> living, smallest -> bathrooms, the rest shuffled.
  std::vector<std::string> rest;
  int bathrooms = 0;
  for (const auto& t : types) {
    if (t == "bathroom") ++bathrooms;
  }
  for (std::size_t i = 1; i < types.size(); ++i) {
    if (types[i] != "bathroom") rest.push_back(types[i]);
  }
  for (std::size_t k = rest.size(); k > 1; --k)
    std::swap(rest[k - 1], rest[static_cast<std::size_t>(rng.Below(static_cast<int>(k)))]);
  out[idx[0]] = types[0];
  std::size_t r = 0;
  for (std::size_t i = 1; i < m; ++i) {
    if (static_cast<int>(m - i) <= bathrooms) {
      out[idx[i]] = "bathroom";
    } else {
      out[idx[i]] = rest[r++];
    }
  }
  return out;
}

std::vector<std::string> NameRooms(const std::vector<std::string>& types) {
  std::map<std::string, int> total, seen;
  for (const auto& t : types) ++total[t];
  std::vector<std::string> names;
  for (const auto& t : types) {
    std::string n = RoomTypeLabel(t);
    if (total[t] > 1) n += " " + std::to_string(++seen[t]);
    names.push_back(n);
  }
  return names;
}

}  // namespace

namespace {

constexpr std::uint64_t kHouseSeedSalt = 0x405Eu;
// Pure tolerances of the house geometry.
constexpr double kEdgeTolerance_m = 1e-9;      // Room edges on one wall line; touching intervals.
constexpr double kDoorLineTolerance_m = 1e-6;  // A door lies on a wall line.
constexpr double kLineKeyScale = 1e6;          // Wall lines are grouped to 1e-6 m.

using Interval = std::pair<double, double>;

struct HouseRooms {
  std::vector<RoomRect> rooms;
  std::vector<DoorSpec> doors;
};

// A door of config.door_width_m at a random place on [lo, hi] of the wall `line`, at least
// wall thickness + door_jamb_m from either end; nullopt if the wall is too short.
std::optional<DoorSpec> PlaceDoor(const HouseConfig& config, bool horizontal, double line,
                                  double lo, double hi, Rng& rng) {
  const double t = config.wall_thickness_m, dw = config.door_width_m;
  const double span = hi - lo - 2 * (t + config.door_jamb_m);
  if (span < dw) return std::nullopt;
  const double a = lo + t + config.door_jamb_m + rng.Uniform() * (span - dw);
  return DoorSpec{horizontal, line, a, a + dw,
                  rng.Uniform() < config.door_swing_positive_probability ? 1 : -1};
}

// Room types by area (AssignTypes), in room order.
std::vector<RoomRect> WithTypes(std::vector<RoomRect> rooms, Rng& rng) {
  std::vector<double> areas;
  areas.reserve(rooms.size());
  for (const auto& r : rooms)
    areas.push_back((r.box.max.x - r.box.min.x) * (r.box.max.y - r.box.min.y));
  const auto types = AssignTypes(areas, rng);
  for (std::size_t i = 0; i < rooms.size(); ++i) rooms[i].type = types[i];
  return rooms;
}

std::vector<std::string> RoomTypes(const std::vector<RoomRect>& rooms) {
  std::vector<std::string> types;
  types.reserve(rooms.size());
  for (const auto& r : rooms) types.push_back(r.type);
  return types;
}

std::vector<RoomRect> WithNames(std::vector<RoomRect> rooms) {
  const auto names = NameRooms(RoomTypes(rooms));
  for (std::size_t i = 0; i < rooms.size(); ++i) rooms[i].name = names[i];
  return rooms;
}

// Hallway layout: a row of rooms above and below a hallway strip, one door per room into it.
HouseRooms HallwayHouse(const HouseConfig& config, Rng& rng) {
  const double margin = config.outline_margin_m;
  const int m = config.rooms - 1;
  const int top = (m + 1) / 2, bottom = m - top;
  std::vector<double> tw;
  double width = 0;
  for (int i = 0; i < top; ++i) {
    tw.push_back(rng.Uniform(config.room_width_min_m, config.room_width_max_m));
    width += tw.back();
  }
  const double ht = rng.Uniform(config.room_depth_min_m, config.room_depth_max_m),
               hb = rng.Uniform(config.room_depth_min_m, config.room_depth_max_m),
               hh = config.hallway_width_m;
  const double y0 = margin, y1 = y0 + hb, y2 = y1 + hh, y3 = y2 + ht;
  HouseRooms house;
  double x = margin;
  for (int i = 0; i < top; ++i) {
    house.rooms.push_back({{{x, y2}, {x + tw[static_cast<std::size_t>(i)], y3}}, "", ""});
    x += tw[static_cast<std::size_t>(i)];
  }
  std::vector<double> bw(static_cast<std::size_t>(bottom));
  double sum = 0;
  for (auto& v : bw) sum += (v = rng.Uniform(config.bottom_weight_min, config.bottom_weight_max));
  x = margin;
  for (int i = 0; i < bottom; ++i) {
    const double w = width * bw[static_cast<std::size_t>(i)] / sum;
    house.rooms.push_back({{{x, y0}, {x + w, y1}}, "", ""});
    x += w;
  }
  for (const auto& r : house.rooms) {
    const bool is_top = r.box.min.y > y1;
    if (auto door = PlaceDoor(config, true, is_top ? y2 : y1, r.box.min.x, r.box.max.x, rng))
      house.doors.push_back(*door);
  }
  house.rooms = WithTypes(std::move(house.rooms), rng);
  house.rooms.push_back({{{margin, y1}, {margin + width, y2}}, "hallway", ""});
  return house;
}

// The longest overlap [a, b] of two rooms on either side of the split `line` ({0, 0} if none).
Interval LongestSharedEdge(const std::vector<Box2>& boxes, bool horizontal, double line) {
  double best = 0, ba = 0, bb = 0;
  for (const auto& r1 : boxes) {
    for (const auto& r2 : boxes) {
      const bool touch = horizontal ? (std::abs(r1.max.y - line) < kEdgeTolerance_m &&
                                       std::abs(r2.min.y - line) < kEdgeTolerance_m)
                                    : (std::abs(r1.max.x - line) < kEdgeTolerance_m &&
                                       std::abs(r2.min.x - line) < kEdgeTolerance_m);
      if (!touch) continue;
      const double a = std::max(horizontal ? r1.min.x : r1.min.y, horizontal ? r2.min.x : r2.min.y);
      const double b = std::min(horizontal ? r1.max.x : r1.max.y, horizontal ? r2.max.x : r2.max.y);
      if (b - a > best) {
        best = b - a;
        ba = a;
        bb = b;
      }
    }
  }
  return {ba, bb};
}

// Split layout: a rectangle cut recursively into rooms, one door per split.
// Errors: kInternal if a split leaves no room for a door.
Result<HouseRooms> SplitHouse(const HouseConfig& config, Rng& rng) {
  const double margin = config.outline_margin_m;
  const double w = rng.Uniform(config.split_width_min_m, config.split_width_max_m) +
                   (config.rooms - 2) * config.split_width_per_room_m,
               h = rng.Uniform(config.split_depth_min_m, config.split_depth_max_m);
  std::vector<Box2> boxes;
  std::vector<std::tuple<bool, double, double, double>> splits;
  SplitBsp({{margin, margin}, {margin + w, margin + h}}, config.rooms, rng, boxes, splits);
  HouseRooms house;
  for (const auto& b : boxes) house.rooms.push_back({b, "", ""});
  for (const auto& [horizontal, line, lo, hi] : splits) {
    const auto [a, b] = LongestSharedEdge(boxes, horizontal, line);
    auto door = PlaceDoor(config, horizontal, line, a, b, rng);
    if (!door) {
      return MakeError(ErrorCode::kInternal, "house layout: no room for a door (seed ",
                       config.random_seed, ")");
    }
    house.doors.push_back(*door);
  }
  house.rooms = WithTypes(std::move(house.rooms), rng);
  return house;
}

std::vector<Interval> MergeIntervals(std::vector<Interval> iv) {
  std::sort(iv.begin(), iv.end());
  std::vector<Interval> merged;
  for (const auto& s : iv) {
    if (!merged.empty() && s.first <= merged.back().second + kEdgeTolerance_m) {
      merged.back().second = std::max(merged.back().second, s.second);
    } else {
      merged.push_back(s);
    }
  }
  return merged;
}

// Wall pieces of one wall line: merged room edges, extended by half a wall, doors cut out.
std::vector<Polygon2> WallLinePieces(bool horizontal, double line, std::vector<Interval> edges,
                                     const std::vector<DoorSpec>& doors, double t) {
  std::vector<Interval> cuts;
  for (const auto& d : doors) {
    if (d.horizontal_wall == horizontal && std::abs(d.line - line) < kDoorLineTolerance_m)
      cuts.push_back({d.a, d.b});
  }
  std::sort(cuts.begin(), cuts.end());
  auto piece = [&](double from, double to) {
    return horizontal ? BoxPolygon({{from, line - t / 2}, {to, line + t / 2}})
                      : BoxPolygon({{line - t / 2, from}, {line + t / 2, to}});
  };
  std::vector<Polygon2> pieces;
  for (auto [lo, hi] : MergeIntervals(std::move(edges))) {
    lo -= t / 2;
    hi += t / 2;
    double cur = lo;
    for (const auto& c : cuts) {
      if (c.second <= cur || c.first >= hi) continue;
      if (c.first > cur) pieces.push_back(piece(cur, c.first));
      cur = c.second;
    }
    if (hi > cur) pieces.push_back(piece(cur, hi));
  }
  return pieces;
}

// Wall outlines: collinear room edges merged, doors cut, thickened to `t` [m].
std::vector<Polygon2> HouseWalls(const HouseRooms& house, double t) {
  std::map<double, std::vector<Interval>> hlines, vlines;
  auto key = [](double v) { return std::round(v * kLineKeyScale) / kLineKeyScale; };
  for (const auto& r : house.rooms) {
    hlines[key(r.box.min.y)].push_back({r.box.min.x, r.box.max.x});
    hlines[key(r.box.max.y)].push_back({r.box.min.x, r.box.max.x});
    vlines[key(r.box.min.x)].push_back({r.box.min.y, r.box.max.y});
    vlines[key(r.box.max.x)].push_back({r.box.min.y, r.box.max.y});
  }
  std::vector<Polygon2> walls;
  for (const auto& [line, iv] : hlines) {
    for (auto& p : WallLinePieces(true, line, iv, house.doors, t)) walls.push_back(std::move(p));
  }
  for (const auto& [line, iv] : vlines) {
    for (auto& p : WallLinePieces(false, line, iv, house.doors, t)) walls.push_back(std::move(p));
  }
  return walls;
}

std::vector<PlanDrawing::Door> DoorDrawings(const std::vector<DoorSpec>& doors) {
  std::vector<PlanDrawing::Door> out;
  for (const auto& d : doors) {
    PlanDrawing::Door door;
    if (d.horizontal_wall) {
      door.hinge = {d.a, d.line};
      door.closed_end = {d.b, d.line};
      door.open_end = {d.a, d.line + d.swing_side * (d.b - d.a)};
    } else {
      door.hinge = {d.line, d.a};
      door.closed_end = {d.line, d.b};
      door.open_end = {d.line + d.swing_side * (d.b - d.a), d.a};
    }
    out.push_back(door);
  }
  return out;
}

// The map grid: origin (0, 0), covering the rooms plus the outline margin.
GridFrame HouseFrame(const std::vector<RoomRect>& rooms, const HouseConfig& config) {
  double max_x = 0, max_y = 0;
  for (const auto& r : rooms) {
    max_x = std::max(max_x, r.box.max.x);
    max_y = std::max(max_y, r.box.max.y);
  }
  const double res = config.resolution_m;
  return GridFrame{.rows = static_cast<int>(std::ceil((max_y + config.outline_margin_m) / res)),
                   .cols = static_cast<int>(std::ceil((max_x + config.outline_margin_m) / res)),
                   .resolution_m = res,
                   .origin = {0.0, 0.0}};
}

// Cells whose centre lies in a wall outline's bounding box are occupied.
OccupancyGrid RasteriseWalls(const std::vector<Polygon2>& outlines, const GridFrame& frame) {
  OccupancyGrid walls{frame, std::vector<CellState>(frame.size(), CellState::kFree)};
  for (const auto& w : outlines) {
    const Box2 b = BoundingBox(w);
    for (int r = 0; r < frame.rows; ++r) {
      for (int c = 0; c < frame.cols; ++c) {
        const Point2 p = frame.CellCenter({r, c});
        if (p.x >= b.min.x && p.x <= b.max.x && p.y >= b.min.y && p.y <= b.max.y) {
          walls.cells[frame.Index({r, c})] = CellState::kOccupied;
        }
      }
    }
  }
  return walls;
}

// A furnishing layout of `walls`: walls occupied, no rooms, no keep-out zones yet.
Layout BaseLayout(const OccupancyGrid& walls, double agent_radius_m) {
  const GridFrame& frame = walls.frame;
  Layout layout;
  layout.frame = frame;
  layout.agent_radius_m = agent_radius_m;
  layout.wall.resize(frame.size());
  layout.occ.resize(frame.size());
  layout.room.assign(frame.size(), 0);
  layout.keep.assign(frame.size(), 0);
  for (std::size_t i = 0; i < frame.size(); ++i)
    layout.occ[i] = layout.wall[i] = walls.cells[i] != CellState::kFree ? 1 : 0;
  return layout;
}

// Room k's interior cells (not walls) get label k + 1; cells near a door centre are kept free.
Layout HouseLayout(const OccupancyGrid& walls, const HouseRooms& house, const HouseConfig& config) {
  Layout layout = BaseLayout(walls, config.agent_radius_m);
  const GridFrame& frame = walls.frame;
  for (std::size_t k = 0; k < house.rooms.size(); ++k) {
    const Box2& b = house.rooms[k].box;
    for (int r = 0; r < frame.rows; ++r) {
      for (int c = 0; c < frame.cols; ++c) {
        const Point2 p = frame.CellCenter({r, c});
        if (p.x > b.min.x && p.x < b.max.x && p.y > b.min.y && p.y < b.max.y &&
            !layout.wall[layout.Idx(r, c)]) {
          layout.room[layout.Idx(r, c)] = static_cast<std::int32_t>(k + 1);
        }
      }
    }
  }
  const double keep_radius = config.door_width_m * 0.5 + config.door_keep_clear_m;
  for (const auto& d : house.doors) {
    const Point2 c =
        d.horizontal_wall ? Point2{(d.a + d.b) / 2, d.line} : Point2{d.line, (d.a + d.b) / 2};
    for (int r = 0; r < frame.rows; ++r) {
      for (int cc = 0; cc < frame.cols; ++cc) {
        if (Distance(frame.CellCenter({r, cc}), c) < keep_radius)
          layout.keep[layout.Idx(r, cc)] = 1;
      }
    }
  }
  return layout;
}

// Appends the placed furniture (object, facing, plan symbol) to the scene.
GeneratedScene WithObjects(GeneratedScene gen, const std::vector<PlacedObject>& placed) {
  for (const auto& p : placed) {
    gen.scene.objects.push_back(p.object);
    gen.facing.push_back(p.facing);
    gen.symbols.push_back(p.symbol);
  }
  return gen;
}

Scene HouseScene(const HouseConfig& config, const OccupancyGrid& walls,
                 const std::vector<RoomRect>& rooms) {
  Scene scene;
  scene.name = config.name.empty() ? "house_" + std::to_string(config.random_seed) : config.name;
  scene.map.kind = MapRefKind::kImage;
  scene.map.relative_path = "map.png";
  scene.map.path = "map.png";
  scene.map.resolution_m = walls.frame.resolution_m;
  scene.map.origin = walls.frame.origin;
  scene.map.has_resolution = true;
  scene.walls = walls;
  for (const auto& r : rooms) scene.rooms.push_back({r.name, r.type, BoxPolygon(r.box)});
  scene.plan.png = "plan.png";
  scene.plan.dxf = "plan.dxf";
  scene.plan.resolution_m = config.plan_resolution_m;
  scene.plan.origin = walls.frame.origin;
  return scene;
}

}  // namespace

Result<GeneratedScene> GenerateHouse(const HouseConfig& config) {
  RN_RETURN_IF_ERROR(Validate(config));
  Rng rng(MixSeed(config.random_seed, kHouseSeedSalt));
  HouseRooms house;
  if (config.rooms >= config.hallway_min_rooms) {
    house = HallwayHouse(config, rng);
  } else {
    RN_ASSIGN_OR_RETURN(house, SplitHouse(config, rng));
  }
  house.rooms = WithNames(std::move(house.rooms));
  GeneratedScene gen;
  gen.labels = config.labels;
  gen.drawing.walls = HouseWalls(house, config.wall_thickness_m);
  gen.drawing.doors = DoorDrawings(house.doors);
  const OccupancyGrid walls = RasteriseWalls(gen.drawing.walls, HouseFrame(house.rooms, config));
  Layout layout = HouseLayout(walls, house, config);
  const auto placed = Furnish(layout, RoomTypes(house.rooms), rng, config.max_objects_per_room);
  gen.scene = HouseScene(config, walls, house.rooms);
  gen = WithObjects(std::move(gen), placed);
  RN_RETURN_IF_ERROR(ValidateScene(gen.scene));
  return gen;
}

// ------------------------------------------------------------ real maps

LabelImage FindRooms(const OccupancyGrid& walls, double door_clearance_m, double min_room_area_m2) {
  const GridFrame& f = walls.frame;
  LabelImage out(f.rows, f.cols, 0);
  cv::Mat free_mat(f.rows + 2, f.cols + 2, CV_8U, cv::Scalar(0));
  for (int r = 0; r < f.rows; ++r) {
    for (int c = 0; c < f.cols; ++c)
      free_mat.at<std::uint8_t>(r + 1, c + 1) = walls.at({r, c}) == CellState::kFree ? 255 : 0;
  }
  cv::Mat dist;
  cv::distanceTransform(free_mat, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  cv::Mat cores(f.rows, f.cols, CV_8U, cv::Scalar(0));
  const double thr = door_clearance_m / f.resolution_m;
  for (int r = 0; r < f.rows; ++r) {
    for (int c = 0; c < f.cols; ++c)
      cores.at<std::uint8_t>(r, c) = dist.at<float>(r + 1, c + 1) > thr ? 1 : 0;
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(cores, labels, stats, centroids, 8, CV_32S);
  // Grow the cores back over free space (geodesic Voronoi, BFS in order).
  std::vector<int> queue;
  std::vector<std::int32_t> lab(f.size(), 0);
  const int min_core = static_cast<int>(0.25 / (f.resolution_m * f.resolution_m));
  for (int r = 0; r < f.rows; ++r) {
    for (int c = 0; c < f.cols; ++c) {
      const int l = labels.at<int>(r, c);
      if (l > 0 && stats.at<int>(l, cv::CC_STAT_AREA) >= min_core) {
        lab[f.Index({r, c})] = l;
        queue.push_back(static_cast<int>(f.Index({r, c})));
      }
    }
  }
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const int v = queue[q];
    const int r = v / f.cols, c = v % f.cols;
    const int nb[4][2] = {{r - 1, c}, {r + 1, c}, {r, c - 1}, {r, c + 1}};
    for (const auto& nn : nb) {
      if (nn[0] < 0 || nn[1] < 0 || nn[0] >= f.rows || nn[1] >= f.cols) continue;
      const std::size_t u = f.Index({nn[0], nn[1]});
      if (lab[u] != 0 || walls.cells[u] != CellState::kFree) continue;
      lab[u] = lab[static_cast<std::size_t>(v)];
      queue.push_back(static_cast<int>(u));
    }
  }
  std::vector<int> area(static_cast<std::size_t>(n) + 1, 0);
  for (auto l : lab) ++area[static_cast<std::size_t>(l)];
  const int min_cells = static_cast<int>(min_room_area_m2 / (f.resolution_m * f.resolution_m));
  std::vector<std::int32_t> remap(static_cast<std::size_t>(n) + 1, 0);
  std::int32_t next = 0;
  // Order by first appearance (row-major) for determinism.
  for (std::size_t i = 0; i < lab.size(); ++i) {
    const auto l = static_cast<std::size_t>(lab[i]);
    if (l == 0 || remap[l] != 0 || area[l] < min_cells) continue;
    remap[l] = ++next;
  }
  for (std::size_t i = 0; i < lab.size(); ++i)
    out.data[i] = remap[static_cast<std::size_t>(lab[i])];
  return out;
}

namespace {

constexpr std::uint64_t kFurnishSeedSalt = 0xF0u;
constexpr double kRoomBoundaryKeepRadius_m = 0.8;  // Furniture stays this far from a room join.
constexpr double kBathroomMaxArea_m2 = 5.0;        // Smaller rooms (but the largest) are bathrooms.
constexpr double kOutlineSimplify_px = 2.0;        // Room outline simplification tolerance.

// The caller's labels (checked against the map's size) or the built-in room finder's.
// Errors: kInvalidArgument (label size).
Result<LabelImage> MapRoomLabels(const OccupancyGrid& walls, const FurnishConfig& config,
                                 const std::optional<LabelImage>& room_labels) {
  const GridFrame& f = walls.frame;
  if (!room_labels) return FindRooms(walls, config.door_clearance_m, config.min_room_area_m2);
  if (room_labels->rows != f.rows || room_labels->cols != f.cols) {
    return Bad("room_labels", "size " + std::to_string(room_labels->cols) + "x" +
                                  std::to_string(room_labels->rows) + " differs from the map " +
                                  std::to_string(f.cols) + "x" + std::to_string(f.rows));
  }
  return *room_labels;
}

// Keep-out zones: discs around every cell where two rooms meet (door zones).
std::vector<std::uint8_t> RoomJoinKeepZones(const Layout& layout, const LabelImage& labels) {
  const GridFrame& f = layout.frame;
  std::vector<Point2> door_points;
  for (int r = 0; r + 1 < f.rows; ++r) {
    for (int c = 0; c + 1 < f.cols; ++c) {
      const auto a = labels.at(r, c), b = labels.at(r, c + 1), d = labels.at(r + 1, c);
      if (a > 0 && ((b > 0 && b != a) || (d > 0 && d != a)))
        door_points.push_back(f.CellCenter({r, c}));
    }
  }
  std::vector<std::uint8_t> keep = layout.keep;
  const int rad = static_cast<int>(std::ceil(kRoomBoundaryKeepRadius_m / f.resolution_m));
  for (const Point2& p : door_points) {
    const Cell c = f.WorldToCellUnchecked(p);
    for (int dr = -rad; dr <= rad; ++dr) {
      for (int dc = -rad; dc <= rad; ++dc) {
        if (dr * dr + dc * dc <= rad * rad && layout.In(c.row + dr, c.col + dc))
          keep[layout.Idx(c.row + dr, c.col + dc)] = 1;
      }
    }
  }
  return keep;
}

// Room types by area rank: a fixed cycle, the smallest (of >= 3) and small ones bathrooms.
std::vector<std::string> MapRoomTypes(const LabelImage& labels, int k, double resolution_m) {
  std::vector<double> areas(static_cast<std::size_t>(k), 0.0);
  for (auto v : labels.data) {
    if (v > 0) areas[static_cast<std::size_t>(v - 1)] += resolution_m * resolution_m;
  }
  std::vector<std::size_t> idx(static_cast<std::size_t>(k));
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::sort(idx.begin(), idx.end(),
            [&](std::size_t a, std::size_t b) { return areas[a] > areas[b]; });
  const std::vector<std::string> cycle = {"living", "kitchen", "bedroom", "office",
                                          "dining", "bedroom", "office",  "living"};
  std::vector<std::string> types(static_cast<std::size_t>(k), "office");
  for (std::size_t i = 0; i < idx.size(); ++i) {
    const bool smallest = i + 1 == idx.size() && idx.size() >= 3;
    types[idx[i]] = smallest ? "bathroom" : cycle[i % cycle.size()];
    if (areas[idx[i]] < kBathroomMaxArea_m2 && i > 0) types[idx[i]] = "bathroom";
  }
  return types;
}

// The outline of room `label` (its largest contour, simplified, counter-clockwise); nullopt if
// it has no contour of at least three vertices.
std::optional<Polygon2> RoomOutline(const LabelImage& labels, const GridFrame& f, int label) {
  cv::Mat mask(f.rows, f.cols, CV_8U, cv::Scalar(0));
  for (int r = 0; r < f.rows; ++r) {
    for (int c = 0; c < f.cols; ++c)
      mask.at<std::uint8_t>(r, c) = labels.at(r, c) == label ? 255 : 0;
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  if (contours.empty()) return std::nullopt;
  std::size_t best = 0;
  for (std::size_t j = 1; j < contours.size(); ++j) {
    if (cv::contourArea(contours[j]) > cv::contourArea(contours[best])) best = j;
  }
  std::vector<cv::Point> approx;
  cv::approxPolyDP(contours[best], approx, kOutlineSimplify_px, true);
  if (approx.size() < 3) return std::nullopt;
  Polygon2 poly;
  for (const auto& p : approx) poly.vertices.push_back(f.ImageToWorld({p.x + 0.5, p.y + 0.5}));
  if (SignedArea(poly) < 0) std::reverse(poly.vertices.begin(), poly.vertices.end());
  return poly;
}

Scene MapScene(const OccupancyGrid& walls, const MapRef& map, const FurnishConfig& config,
               const LabelImage& labels, const std::vector<std::string>& types) {
  const GridFrame& f = walls.frame;
  Scene scene;
  scene.name = config.name.empty() ? map.path.stem().string() : config.name;
  scene.map = map;
  scene.walls = walls;
  const auto names = NameRooms(types);
  for (int i = 0; i < static_cast<int>(types.size()); ++i) {
    auto poly = RoomOutline(labels, f, i + 1);
    if (!poly) continue;
    scene.rooms.push_back(
        {names[static_cast<std::size_t>(i)], types[static_cast<std::size_t>(i)], *poly});
  }
  scene.plan.png = "plan.png";
  scene.plan.dxf = "plan.dxf";
  scene.plan.resolution_m =
      config.plan_resolution_m > 0 ? config.plan_resolution_m : f.resolution_m;
  scene.plan.origin = f.origin;
  return scene;
}

}  // namespace

Result<GeneratedScene> FurnishMap(const OccupancyGrid& walls, const MapRef& map,
                                  const FurnishConfig& config,
                                  const std::optional<LabelImage>& room_labels) {
  RN_RETURN_IF_ERROR(Validate(config));
  RN_RETURN_IF_ERROR(Validate(walls));
  RN_ASSIGN_OR_RETURN(LabelImage labels, MapRoomLabels(walls, config, room_labels));
  int k = 0;
  for (auto v : labels.data) k = std::max(k, v);
  if (k == 0)
    return MakeError(ErrorCode::kFailedPrecondition, "map '", map.relative_path,
                     "': no room found");
  Rng rng(MixSeed(config.random_seed, kFurnishSeedSalt));
  Layout layout = BaseLayout(walls, config.agent_radius_m);
  layout.room.assign(labels.data.begin(), labels.data.end());
  layout.keep = RoomJoinKeepZones(layout, labels);
  const auto types = MapRoomTypes(labels, k, walls.frame.resolution_m);
  const auto placed = Furnish(layout, types, rng, config.max_objects_per_room);
  GeneratedScene gen;
  gen.labels = config.labels;
  gen.walls_from_grid = true;
  gen.scene = MapScene(walls, map, config, labels, types);
  gen = WithObjects(std::move(gen), placed);
  gen.room_labels = labels;
  RN_RETURN_IF_ERROR(ValidateScene(gen.scene));
  return gen;
}

}  // namespace reasonnavi::sim
