#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <queue>
#include <sstream>
#include <string>

#include "dxf_layers.hpp"
#include "dxf_reader.hpp"
#include "loader_common.hpp"
#include "reasonnavi/preprocess/image_io.hpp"
#include "reasonnavi/preprocess/map_loading.hpp"
#include "test_data.hpp"

namespace reasonnavi::preprocess {
namespace {

using internal::CountCells;

// A minimal ASCII DXF writer for tests.
class DxfText {
 public:
  explicit DxfText(int insunits) : insunits_(insunits) {}
  DxfText& Line(const std::string& layer, double x1, double y1, double x2, double y2) {
    entities_ << "0\nLINE\n8\n"
              << layer << "\n10\n"
              << x1 << "\n20\n"
              << y1 << "\n11\n"
              << x2 << "\n21\n"
              << y2 << "\n";
    return *this;
  }
  DxfText& Poly(const std::string& layer, const std::vector<std::array<double, 3>>& v, bool closed,
                std::ostringstream* into = nullptr) {
    std::ostringstream& o = into ? *into : entities_;
    o << "0\nLWPOLYLINE\n8\n"
      << layer << "\n90\n"
      << v.size() << "\n70\n"
      << (closed ? 1 : 0) << "\n";
    for (const auto& p : v) {
      o << "10\n" << p[0] << "\n20\n" << p[1] << "\n";
      if (p[2] != 0.0) o << "42\n" << p[2] << "\n";
    }
    return *this;
  }
  DxfText& Insert(const std::string& layer, const std::string& block, double x, double y, double sx,
                  double sy, double angle_deg, int cols = 1, int rows = 1, double col_sp = 0,
                  double row_sp = 0, std::ostringstream* into = nullptr) {
    std::ostringstream& o = into ? *into : entities_;
    o << "0\nINSERT\n8\n"
      << layer << "\n2\n"
      << block << "\n10\n"
      << x << "\n20\n"
      << y << "\n41\n"
      << sx << "\n42\n"
      << sy << "\n50\n"
      << angle_deg << "\n";
    if (cols > 1 || rows > 1) {
      o << "70\n" << cols << "\n71\n" << rows << "\n44\n" << col_sp << "\n45\n" << row_sp << "\n";
    }
    return *this;
  }
  DxfText& Text(const std::string& layer, double x, double y, double h, const std::string& s) {
    entities_ << "0\nTEXT\n8\n"
              << layer << "\n10\n"
              << x << "\n20\n"
              << y << "\n40\n"
              << h << "\n1\n"
              << s << "\n";
    return *this;
  }
  // A block whose body is written by `body` into the given stream.
  DxfText& Block(const std::string& name, double bx, double by, const std::string& body) {
    blocks_ << "0\nBLOCK\n8\n0\n2\n"
            << name << "\n70\n0\n10\n"
            << bx << "\n20\n"
            << by << "\n3\n"
            << name << "\n"
            << body << "0\nENDBLK\n8\n0\n";
    return *this;
  }
  std::string str() const {
    std::ostringstream o;
    o << "0\nSECTION\n2\nHEADER\n9\n$ACADVER\n1\nAC1015\n9\n$INSUNITS\n70\n"
      << insunits_ << "\n0\nENDSEC\n0\nSECTION\n2\nBLOCKS\n"
      << blocks_.str() << "0\nENDSEC\n"
      << "0\nSECTION\n2\nENTITIES\n"
      << entities_.str() << "0\nENDSEC\n0\nEOF\n";
    return o.str();
  }
  std::filesystem::path Write(const std::string& scratch) const {
    auto path = testing::ScratchDir(scratch) / "t.dxf";
    std::ofstream(path) << str();
    return path;
  }

 private:
  int insunits_;
  std::ostringstream entities_;
  std::ostringstream blocks_;
};

// A closed square room of side `side` (outline, one line).
DxfText& Square(DxfText& d, const std::string& layer, double x, double y, double side) {
  return d.Poly(layer, {{x, y, 0}, {x + side, y, 0}, {x + side, y + side, 0}, {x, y + side, 0}},
                true);
}

CellState At(const FloorPlan& plan, double x, double y) {
  const auto cell = plan.grid.frame.WorldToCell({x, y});
  EXPECT_TRUE(cell.has_value()) << x << "," << y;
  return cell ? plan.grid.at(*cell) : CellState::kUnknown;
}

// A wall line on a cell boundary may land in either neighbour: look 0.03 m either side.
bool OccupiedNear(const FloorPlan& plan, double x, double y) {
  for (double dx : {-0.03, 0.0, 0.03}) {
    for (double dy : {-0.03, 0.0, 0.03}) {
      const auto cell = plan.grid.frame.WorldToCell({x + dx, y + dy});
      if (cell && plan.grid.at(*cell) == CellState::kOccupied) return true;
    }
  }
  return false;
}

bool Connected(const FloorPlan& plan, Point2 a, Point2 b) {
  const auto& f = plan.grid.frame;
  const auto ca = f.WorldToCell(a), cb = f.WorldToCell(b);
  if (!ca || !cb || !plan.grid.IsFree(*ca) || !plan.grid.IsFree(*cb)) return false;
  std::vector<bool> seen(f.size(), false);
  std::queue<Cell> q;
  q.push(*ca);
  seen[f.Index(*ca)] = true;
  while (!q.empty()) {
    const Cell c = q.front();
    q.pop();
    if (c == *cb) return true;
    for (const Cell d : {Cell{1, 0}, Cell{-1, 0}, Cell{0, 1}, Cell{0, -1}}) {
      const Cell n{c.row + d.row, c.col + d.col};
      if (plan.grid.IsFree(n) && !seen[f.Index(n)]) {
        seen[f.Index(n)] = true;
        q.push(n);
      }
    }
  }
  return false;
}

// The grid as a grey image (free white, wall black, unknown grey), for looking at.
Image GridImage(const OccupancyGrid& grid) {
  Image img{.width = grid.frame.cols, .height = grid.frame.rows, .channels = 1};
  for (CellState c : grid.cells) {
    img.pixels.push_back(c == CellState::kFree ? 255 : c == CellState::kOccupied ? 0 : 160);
  }
  return img;
}

const TextLabel* FindLabel(const FloorPlan& plan, const std::string& text) {
  for (const auto& l : plan.labels) {
    if (l.text == text) return &l;
  }
  return nullptr;
}

TEST(LoadDxfMap, ThreeRoomFixtureHasRoomsDoorsAndLabels) {
  auto plan = LoadDxfMap(testing::TestDataDir() / "three_rooms.dxf");
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  EXPECT_EQ(plan->source_kind, MapSourceKind::kDxf);
  EXPECT_NE(plan->notes.find("from $INSUNITS=4"), std::string::npos) << plan->notes;
  // 9.3 x 5.3 m of walls + 0.5 m margins at 0.05 m.
  EXPECT_NEAR(plan->grid.frame.width_m(), 10.3, 0.06);
  EXPECT_NEAR(plan->grid.frame.height_m(), 6.3, 0.06);
  EXPECT_EQ(At(*plan, 2.0, 3.0), CellState::kFree);         // Room A (living).
  EXPECT_EQ(At(*plan, 6.0, 1.8), CellState::kFree);         // Room B (bedroom).
  EXPECT_EQ(At(*plan, 6.0, 4.0), CellState::kFree);         // Room C (kitchen).
  EXPECT_EQ(At(*plan, 4.05, 1.45), CellState::kFree);       // Doorway A-B stays open.
  EXPECT_EQ(At(*plan, 4.05, 0.5), CellState::kOccupied);    // Wall A|B (pocket filled).
  EXPECT_EQ(At(*plan, -0.075, 1.5), CellState::kOccupied);  // Window closes its opening.
  EXPECT_EQ(At(*plan, -0.4, -0.4), CellState::kUnknown);    // Outside.
  EXPECT_EQ(At(*plan, 9.5, 2.5), CellState::kUnknown);
  EXPECT_EQ(At(*plan, 8.0, 1.2), CellState::kFree);  // Under the bed: furniture is no obstacle.
  // Door swings never close a doorway: every room reaches every other.
  EXPECT_TRUE(Connected(*plan, {2.0, 3.0}, {6.0, 1.8}));
  EXPECT_TRUE(Connected(*plan, {2.0, 3.0}, {6.0, 4.0}));
  EXPECT_FALSE(Connected(*plan, {2.0, 3.0}, {-0.4, -0.4}));
  // Labels in world metres, MTEXT formatting stripped.
  const TextLabel* living = FindLabel(*plan, "LIVING");
  const TextLabel* bed = FindLabel(*plan, "BED ROOM");
  const TextLabel* kitchen = FindLabel(*plan, "KITCHEN");
  ASSERT_NE(living, nullptr);
  ASSERT_NE(bed, nullptr);
  ASSERT_NE(kitchen, nullptr);
  EXPECT_NEAR(living->position.x, 1.5 + 0.6 * 0.25 * 6 / 2, 1e-6);  // Centre of the text.
  EXPECT_NEAR(living->position.y, 2.5 + 0.125, 1e-6);
  EXPECT_NEAR(living->height_m, 0.25, 1e-9);
  EXPECT_NEAR(bed->position.x, 6.5, 1e-6);  // MTEXT attachment 5 = middle centre.
  EXPECT_NEAR(bed->position.y, 1.25, 1e-6);
  // The render is a PNG covering the grid's bounds.
  auto img = DecodeImage(plan->plan_png);
  ASSERT_TRUE(img.has_value());
  EXPECT_EQ(std::max(img->width, img->height), 2048);
  const Point2 tl = plan->plan_pixel_to_world.Apply({0, 0});
  EXPECT_NEAR(tl.x, plan->grid.frame.origin.x, 1e-9);
  EXPECT_NEAR(tl.y, plan->grid.frame.origin.y + plan->grid.frame.height_m(), 1e-9);
  const Point2 br = plan->plan_pixel_to_world.Apply(
      {static_cast<double>(img->width), static_cast<double>(img->height)});
  EXPECT_NEAR(br.x, plan->grid.frame.origin.x + plan->grid.frame.width_m(), 0.01);
  EXPECT_NEAR(br.y, plan->grid.frame.origin.y, 0.01);
  ASSERT_TRUE(WriteFileBytes(testing::ScratchDir("render") / "three_rooms.png", plan->plan_png)
                  .has_value());
}

TEST(LoadDxfMap, FurnitureCanBeObstacles) {
  auto plan =
      LoadDxfMap(testing::TestDataDir() / "three_rooms.dxf", {.furniture_is_obstacle = true});
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  // The bed outline (7.4..8.8 x 0.2..2.2 m) is drawn; its inside stays free.
  EXPECT_EQ(At(*plan, 7.4, 1.5), CellState::kOccupied);
}

TEST(LoadDxfMap, UnitsOverrideScalesTheDrawing) {
  auto plan =
      LoadDxfMap(testing::TestDataDir() / "three_rooms.dxf", {.units = "cm", .resolution_m = 0.5});
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  EXPECT_NEAR(plan->grid.frame.width_m(), 93.0 + 1.0, 0.6);
  EXPECT_NE(plan->notes.find("units cm (given)"), std::string::npos);
}

TEST(LoadDxfMap, InsertTransformsNestAndArray) {
  // Block ROOM: a 1 x 1 outline with base point (0.5, 0.5), so its centre is the insertion
  // point. Block PAIR holds two ROOMs (x = 0 and x = 3) and is inserted scaled by 2, rotated
  // 90 degrees, as a 1 x 2 array 10 apart (before rotation). Units: metres.
  std::ostringstream room, pair;
  DxfText d(6);
  d.Poly("0", {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, true, &room);
  d.Block("ROOM", 0.5, 0.5, room.str());
  d.Insert("0", "ROOM", 0, 0, 1, 1, 0, 1, 1, 0, 0, &pair);
  d.Insert("0", "ROOM", 3, 0, 1, 1, 0, 1, 1, 0, 0, &pair);
  d.Block("PAIR", 0, 0, pair.str());
  d.Insert("A-WALL", "PAIR", 20, 20, 2, 2, 90, 2, 1, 10, 0);
  auto plan = LoadDxfMap(d.Write("insert"),
                         {.resolution_m = 0.05, .min_free_width_m = 0, .cluster_gap_m = 10});
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  // Rooms of side 2 centred at R90 * 2 * (x, 0) + R90 * (10 c, 0) + (20, 20):
  // (20, 20), (20, 26), (20, 30), (20, 36).
  for (double cy : {20.0, 26.0, 30.0, 36.0}) {
    EXPECT_EQ(At(*plan, 20.0, cy), CellState::kFree) << cy;
    EXPECT_TRUE(OccupiedNear(*plan, 20.0, cy - 1.0)) << cy;           // Bottom wall.
    EXPECT_TRUE(OccupiedNear(*plan, 21.0, cy)) << cy;                 // Right wall.
    EXPECT_EQ(At(*plan, 20.0, cy - 1.2), CellState::kUnknown) << cy;  // Outside.
  }
  EXPECT_NEAR(plan->grid.frame.origin.x, 19.0 - 0.5, 0.03);
  EXPECT_NEAR(plan->grid.frame.origin.y, 19.0 - 0.5, 0.03);
}

TEST(LoadDxfMap, BulgeMakesAnArc) {
  // A D-shaped room: straight wall along x = 0, semicircle (bulge 1) to the right, radius 2.
  DxfText d(6);
  d.Poly("Walls", {{0, -2, 1}, {0, 2, 0}}, true);
  auto plan = LoadDxfMap(d.Write("bulge"));
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  EXPECT_EQ(At(*plan, 1.0, 0.0), CellState::kFree);
  EXPECT_TRUE(OccupiedNear(*plan, 2.0, 0.0));           // The arc's apex at (2, 0).
  EXPECT_EQ(At(*plan, 1.5, 1.5), CellState::kUnknown);  // Outside the arc (r = 2.12).
  EXPECT_EQ(At(*plan, 1.3, 1.3), CellState::kFree);     // Inside (r = 1.84).
  EXPECT_EQ(At(*plan, 2.2, 0.0), CellState::kUnknown);
  EXPECT_EQ(At(*plan, -0.3, 0.0), CellState::kUnknown);
}

TEST(LoadDxfMap, RecursiveBlockStopsAtDepthLimit) {
  std::ostringstream self;
  DxfText d(6);
  d.Poly("0", {{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}}, true, &self);
  d.Insert("0", "LOOP", 0, 0, 1, 1, 0, 1, 1, 0, 0, &self);
  d.Block("LOOP", 0, 0, self.str());
  d.Insert("WALL", "LOOP", 0, 0, 1, 1, 0);
  auto plan = LoadDxfMap(d.Write("loop"), {.max_block_depth = 5});
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  EXPECT_NE(plan->notes.find("beyond depth 5"), std::string::npos) << plan->notes;
}

TEST(LoadDxfMap, NoWallLayerListsTheLayersFound) {
  DxfText d(6);
  Square(d, "Outline", 0, 0, 5);
  d.Line("Doors", 0, 0, 1, 1);
  auto plan = LoadDxfMap(d.Write("nowall"));
  ASSERT_FALSE(plan.has_value());
  EXPECT_EQ(plan.error().code, ErrorCode::kInvalidArgument);
  const std::string& m = plan.error().message;
  EXPECT_NE(m.find("no walls"), std::string::npos) << m;
  EXPECT_NE(m.find("'Outline'"), std::string::npos) << m;
  EXPECT_NE(m.find("'Doors' (1 paths, door)"), std::string::npos) << m;
  EXPECT_NE(m.find("t.dxf"), std::string::npos) << m;
  // The override makes it load.
  auto ok = LoadDxfMap(d.Write("nowall2"), {.wall_layers_regex = "^outline$"});
  ASSERT_TRUE(ok.has_value()) << ok.error().message;
}

TEST(LoadDxfMap, DoorLayersAreNeverWallsEvenWhenTheRegexSaysSo) {
  DxfText d(6);
  Square(d, "Walls", 0, 0, 5);
  d.Line("Wall-Doors", 1, 1, 4, 4);
  auto plan = LoadDxfMap(d.Write("doorwall"), {.wall_layers_regex = "wall"});
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  EXPECT_EQ(At(*plan, 2.5, 2.5), CellState::kFree);
}

TEST(LoadDxfMap, UnitlessDrawingGetsAGuessReported) {
  DxfText d(0);
  Square(d, "A-WALL", 0, 0, 6000);  // 6 m in millimetres.
  Square(d, "A-WALL", -200, -200, 6400);
  auto plan = LoadDxfMap(d.Write("guess"));
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  EXPECT_NE(plan->notes.find("units mm guessed"), std::string::npos) << plan->notes;
  EXPECT_NEAR(plan->grid.frame.width_m(), 7.4, 0.06);
}

TEST(LoadDxfMap, ImplausibleUnitsAreAnError) {
  DxfText d(0);
  Square(d, "A-WALL", 0, 0, 5e8);  // 500 km in mm, 500,000 km in m: nothing fits.
  auto plan = LoadDxfMap(d.Write("units"));
  ASSERT_FALSE(plan.has_value());
  EXPECT_EQ(plan.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(plan.error().message.find("cannot determine the drawing units"), std::string::npos)
      << plan.error().message;
  EXPECT_NE(plan.error().message.find("--units"), std::string::npos);
  // An explicit INSUNITS that gives an implausible size is not trusted either.
  DxfText e(6);
  Square(e, "A-WALL", 0, 0, 7000);
  Square(e, "A-WALL", -200, -200, 7400);
  auto guessed = LoadDxfMap(e.Write("units2"));
  ASSERT_TRUE(guessed.has_value()) << guessed.error().message;
  EXPECT_NE(guessed->notes.find("implausible"), std::string::npos) << guessed->notes;
  EXPECT_NE(guessed->notes.find("units mm guessed"), std::string::npos) << guessed->notes;
}

TEST(LoadDxfMap, BadConfigAndBadFilesFailClearly) {
  const auto fixture = testing::TestDataDir() / "three_rooms.dxf";
  auto r = LoadDxfMap(fixture, {.units = "furlong"});
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("furlong"), std::string::npos);
  r = LoadDxfMap(fixture, {.wall_layers_regex = "(unclosed"});
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("wall_layers_regex"), std::string::npos);
  r = LoadDxfMap(fixture, {.resolution_m = 0});
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("resolution_m"), std::string::npos);
  r = LoadDxfMap(fixture, {.resolution_m = 0.001, .max_cells = 100000});
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::kResourceExhausted);
  EXPECT_NE(r.error().message.find("max_cells"), std::string::npos);

  r = LoadDxfMap("/nonexistent/plan.dxf");
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::kNotFound);
  const auto dir = testing::ScratchDir("badfiles");
  std::ofstream(dir / "empty.dxf").close();
  r = LoadDxfMap(dir / "empty.dxf");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("empty.dxf"), std::string::npos);
  std::ofstream(dir / "junk.dxf") << "this is not a drawing\n";
  r = LoadDxfMap(dir / "junk.dxf");
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message.find("junk.dxf"), std::string::npos) << r.error().message;
}

// Issue 12 item 10: a DXF cut in half loaded without a warning (2 rooms, 5 nodes).
TEST(LoadDxfMap, ADrawingCutShortIsDataLossNamingTheFile) {
  const auto fixture = testing::TestDataDir() / "three_rooms.dxf";
  std::ifstream in(fixture, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto dir = testing::ScratchDir("cut_dxf");
  for (const double share : {0.5, 0.8, 0.99}) {
    const auto path = dir / ("cut" + std::to_string(static_cast<int>(share * 100)) + ".dxf");
    std::ofstream(path, std::ios::binary)
        << bytes.substr(0, static_cast<std::size_t>(static_cast<double>(bytes.size()) * share));
    auto r = LoadDxfMap(path);
    ASSERT_FALSE(r.has_value()) << share;
    EXPECT_EQ(r.error().code, ErrorCode::kDataLoss) << r.error().message;
    EXPECT_NE(r.error().message.find(path.filename().string()), std::string::npos);
    EXPECT_NE(r.error().message.find("cut short"), std::string::npos) << r.error().message;
  }
  EXPECT_TRUE(LoadDxfMap(fixture).has_value());  // The whole file still loads.
}

// Issue 12 minor: NaN DXF vertices passed silently (dxflib reads "nan" as 0).
TEST(LoadDxfMap, ANonFiniteCoordinateIsAnErrorNamingItsLine) {
  const auto fixture = testing::TestDataDir() / "three_rooms.dxf";
  std::ifstream in(fixture, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t line = bytes.find("\nLINE\n");
  ASSERT_NE(line, std::string::npos);
  const std::size_t x = bytes.find("\n10\n", line);
  ASSERT_NE(x, std::string::npos);
  const std::size_t value = x + 4;
  const auto dir = testing::ScratchDir("nan_dxf");
  for (const char* bad : {"nan", "inf", "-inf", "1e999"}) {
    std::string edited = bytes;
    edited.replace(value, edited.find('\n', value) - value, bad);
    const auto path = dir / "plan.dxf";
    std::ofstream(path, std::ios::binary) << edited;
    auto r = LoadDxfMap(path);
    ASSERT_FALSE(r.has_value()) << bad;
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument) << r.error().message;
    EXPECT_NE(r.error().message.find("group code 10"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find("line "), std::string::npos) << r.error().message;
  }
}

TEST(LoadDxfMap, OpenWallsEncloseNothing) {
  DxfText d(6);
  d.Line("Walls", 0, 0, 10, 0);  // A single wall: all free space is outside.
  auto plan = LoadDxfMap(d.Write("open"));
  ASSERT_FALSE(plan.has_value());
  EXPECT_NE(plan.error().message.find("no free cells"), std::string::npos) << plan.error().message;
}

TEST(StripMTextFormatting, RemovesCodesKeepsText) {
  using internal::StripMTextFormatting;
  EXPECT_EQ(StripMTextFormatting("{\\fArial|b1|i0;\\C1;Living}\\PRoom"), "Living Room");
  EXPECT_EQ(StripMTextFormatting("\\H2.5x;Bath\\~1"), "Bath 1");
  EXPECT_EQ(StripMTextFormatting("\\S1^2; m%%d"), "1/2 m\xC2\xB0");
  EXPECT_EQ(StripMTextFormatting("K\\U+00FCche"),
            "K\xC3\xBC"
            "che");
  EXPECT_EQ(StripMTextFormatting("\\LWC\\l  \\A1;"), "WC");
}

TEST(StripMTextFormatting, MalformedCodesAreTextOrDropped) {
  using internal::StripMTextFormatting;
  EXPECT_EQ(StripMTextFormatting("50%%x"), "50%%x");  // Unknown %% code: plain text.
  EXPECT_EQ(StripMTextFormatting("100%%"), "100%%");
  EXPECT_EQ(StripMTextFormatting("%%%%%%u%%C"), "%%u\xC3\x98");
  EXPECT_EQ(StripMTextFormatting("\\U+00G1x"), "+00G1x");  // Not hex: only "\U" goes.
  EXPECT_EQ(StripMTextFormatting("\\U+00"), "+00");        // Too short.
  EXPECT_EQ(StripMTextFormatting("\\Sa#b"), "a/b");        // No ';': to the end.
  EXPECT_EQ(StripMTextFormatting("x\\fArial"), "x");
  EXPECT_EQ(StripMTextFormatting("a\\"), "a\\");  // A trailing backslash stays.
  EXPECT_EQ(StripMTextFormatting("\\\\\\{\\}"), "\\{}");
  EXPECT_EQ(StripMTextFormatting("\\Qq\\Z"), "");
}

TEST(DxfLayers, DefaultClassification) {
  auto c = internal::LayerClassifier::Create("");
  ASSERT_TRUE(c.has_value());
  using internal::LayerClass;
  EXPECT_EQ(c->Classify("A-WALL"), LayerClass::kWall);
  EXPECT_EQ(c->Classify("Wand (neu)"), LayerClass::kWall);
  EXPECT_EQ(c->Classify("2270pga00$0$A210g - Ext Walls"), LayerClass::kWall);
  EXPECT_EQ(c->Classify("A-210 G - Existing Structure 4"), LayerClass::kWall);
  EXPECT_EQ(c->Classify("A-320G - Permanent Solid Partitions 12"), LayerClass::kWall);
  EXPECT_EQ(c->Classify("I-321G - Virtual Partition 18"), LayerClass::kOther);
  EXPECT_EQ(c->Classify("2270pga00$0$A325g - Int Doors"), LayerClass::kDoor);
  EXPECT_EQ(c->Classify("Doors/Windows"), LayerClass::kDoor);
  EXPECT_EQ(c->Classify("A-DOOR"), LayerClass::kDoor);
  EXPECT_EQ(c->Classify("Tür"), LayerClass::kDoor);
  EXPECT_EQ(c->Classify("2270pga00$0$A310g - Ext Windows"), LayerClass::kWindow);
  EXPECT_EQ(c->Classify("Crystal"), LayerClass::kWindow);
  EXPECT_EQ(c->Classify("Furniture 3"), LayerClass::kFurniture);
  EXPECT_EQ(c->Classify("2270pga00$0$A740g - San Fittings"), LayerClass::kFurniture);
  EXPECT_EQ(c->Classify("Room - Kitchen"), LayerClass::kRoomBoundary);
  EXPECT_EQ(c->Classify("Flooring"), LayerClass::kIgnored);
  EXPECT_EQ(c->Classify("2270pga00$0$A904g - Landscaping"), LayerClass::kIgnored);
  EXPECT_EQ(c->Classify("ELIGHTCLG"), LayerClass::kIgnored);
  EXPECT_EQ(c->Classify("2X6"), LayerClass::kIgnored);
  EXPECT_EQ(internal::LayerClassifier::RoomName("Room - TV Room").value_or(""), "TV Room");
}

struct CadCase {
  const char* file;
  const char* units_note;  // Expected in FloorPlan.notes.
  std::string wall_regex;
};

TEST(LoadDxfMapIntegration, SharedCadPlansLoadWithExpectedUnits) {
  RN_REQUIRE_SHARED_DATA("cad");
  const auto dir = testing::SharedDataDir() / "cad";
  const auto out = testing::ScratchDir("cad");
  // ../shared/data/cad/README.md: $INSUNITS 6 / 0 (mm) / 1 / 6 / 5 / 0 (metres implied).
  const CadCase cases[] = {
      {"barcelona_pavilion_plan.dxf", "units m from $INSUNITS=6", ""},
      {"uk_house_plan_mm.dxf", "units mm guessed", ""},
      {"us_house_plan_inches.dxf", "units in from $INSUNITS=1", ""},
      {"office_ground_floor_m.dxf", "units m from $INSUNITS=6", ""},
      // Only "Wand (neu)" (new walls) matches by default; the room outline is on "Base".
      {"hackerspace_room_cm.dxf", "units cm from $INSUNITS=5", "^Wand|^Base$"},
      {"house_site_plan_solvespace.dxf", "units m guessed", "s001"},
  };
  for (const auto& c : cases) {
    auto plan = LoadFloorPlan(dir / c.file, {.dxf = {.wall_layers_regex = c.wall_regex}});
    ASSERT_TRUE(plan.has_value()) << c.file << ": " << plan.error().message;
    EXPECT_NE(plan->notes.find(c.units_note), std::string::npos) << c.file << ": " << plan->notes;
    const auto counts = CountCells(plan->grid);
    EXPECT_GT(counts.free, 1000) << c.file;
    EXPECT_GT(counts.occupied, 100) << c.file;
    EXPECT_GT(counts.unknown, 100) << c.file;
    ASSERT_TRUE(WriteFileBytes(out / (std::string(c.file) + ".png"), plan->plan_png).has_value());
    ASSERT_TRUE(
        WritePng(out / (std::string(c.file) + ".grid.png"), GridImage(plan->grid)).has_value());
    std::cout << c.file << ": " << plan->notes << "\n";
  }
}

TEST(LoadDxfMapIntegration, UkHouseRoomLayersBecomeLabels) {
  RN_REQUIRE_SHARED_DATA("cad");
  auto plan = LoadDxfMap(testing::SharedDataDir() / "cad/uk_house_plan_mm.dxf");
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  // The house is about 15 x 17 m.
  EXPECT_GT(plan->grid.frame.width_m(), 12.0);
  EXPECT_LT(plan->grid.frame.width_m(), 25.0);
  for (const char* room : {"Kitchen", "Hallway", "Study", "TV Room", "Gym", "Utility", "WC",
                           "Cloak Room", "Entrance Porch"}) {
    const TextLabel* label = FindLabel(*plan, room);
    ASSERT_NE(label, nullptr) << room;
    EXPECT_EQ(At(*plan, label->position.x, label->position.y), CellState::kFree) << room;
  }
}

TEST(LoadDxfMapIntegration, SolvespacePlanHasNoWallLayers) {
  RN_REQUIRE_SHARED_DATA("cad");
  auto plan = LoadDxfMap(testing::SharedDataDir() / "cad/house_site_plan_solvespace.dxf");
  ASSERT_FALSE(plan.has_value());
  EXPECT_NE(plan.error().message.find("s001-#def-active-grp"), std::string::npos)
      << plan.error().message;
}

}  // namespace
}  // namespace reasonnavi::preprocess
