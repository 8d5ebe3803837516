// plan.png / plan.dxf: one list of drawing primitives (world metres) rendered twice, so that the
// raster plan and the CAD plan carry the same content. Also map.png and scene folder writing.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "reasonnavi/sim/scene_generation.hpp"

namespace reasonnavi::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRoomTextM = 0.25;    // Height of room names [m].
constexpr double kObjectTextM = 0.15;  // Height of object labels (PlanLabels::kAll) [m].

enum class Layer { kWalls, kDoors, kFurniture, kText };
const char* LayerName(Layer l) {
  switch (l) {
    case Layer::kWalls:
      return "WALLS";
    case Layer::kDoors:
      return "DOORS";
    case Layer::kFurniture:
      return "FURNITURE";
    case Layer::kText:
      return "TEXT";
  }
  return "0";
}

struct Prim {
  enum Kind { kPoly, kLine, kCircle, kArc, kText } kind = kPoly;
  Layer layer = Layer::kFurniture;
  std::vector<Point2> pts;  // kPoly (closed), kLine (2 points).
  bool fill = false;        // PNG only: fill the polygon/circle.
  Point2 centre;            // kCircle, kArc, kText.
  double radius = 0.0;
  double a0_deg = 0.0, a1_deg = 0.0;  // kArc, CCW from a0 to a1.
  std::string text;
  double text_h = 0.25;
};

struct LocalFrame {
  Point2 origin, u, v;  // world = origin + u * a + v * b.
  Point2 operator()(double a, double b) const { return origin + u * a + v * b; }
};

LocalFrame FrameOf(const Box2& box, int facing) {
  static const Point2 kFacing[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  const Point2 f = kFacing[facing & 3];
  const Point2 u{f.y, -f.x};
  Point2 o;
  switch (facing & 3) {
    case 0:
      o = {box.min.x, box.max.y};
      break;
    case 1:
      o = {box.min.x, box.min.y};
      break;
    case 2:
      o = {box.max.x, box.min.y};
      break;
    default:
      o = {box.max.x, box.max.y};
      break;
  }
  // u must point along the box from the chosen corner.
  return {o, u, f};
}

void AddRect(std::vector<Prim>& out, const LocalFrame& frame, double a0, double b0, double a1,
             double b1, bool fill = false) {
  Prim p;
  p.kind = Prim::kPoly;
  p.pts = {frame(a0, b0), frame(a1, b0), frame(a1, b1), frame(a0, b1)};
  p.fill = fill;
  out.push_back(p);
}
void AddLine(std::vector<Prim>& out, Point2 a, Point2 b) {
  Prim p;
  p.kind = Prim::kLine;
  p.pts = {a, b};
  out.push_back(p);
}
void AddCircle(std::vector<Prim>& out, Point2 c, double r, bool fill = false) {
  Prim p;
  p.kind = Prim::kCircle;
  p.centre = c;
  p.radius = r;
  p.fill = fill;
  out.push_back(p);
}
void AddEllipse(std::vector<Prim>& out, const LocalFrame& frame, double ca, double cb, double ra,
                double rb) {
  Prim p;
  p.kind = Prim::kPoly;
  for (int i = 0; i < 24; ++i) {
    const double t = 2 * kPi * i / 24;
    p.pts.push_back(frame(ca + ra * std::cos(t), cb + rb * std::sin(t)));
  }
  out.push_back(p);
}

void AddSymbol(std::vector<Prim>& out, const std::string& sym, const Box2& box, int facing) {
  const LocalFrame frame = FrameOf(box, facing);
  const bool x_facing = facing % 2 == 0;
  const double w = x_facing ? box.max.y - box.min.y : box.max.x - box.min.x;  // Along the wall.
  const double d = x_facing ? box.max.x - box.min.x : box.max.y - box.min.y;  // Depth.
  if (sym == "plant") {
    const Point2 c = frame(w / 2, d / 2);
    const double r = std::min(w, d) / 2;
    AddCircle(out, c, r);
    AddCircle(out, c, r * 0.25);
    for (int i = 0; i < 6; ++i) {
      const double t = 2 * kPi * i / 6 + 0.3;
      AddLine(out, c + Point2{std::cos(t), std::sin(t)} * (r * 0.25),
              c + Point2{std::cos(t), std::sin(t)} * (r * 0.9));
    }
    return;
  }
  AddRect(out, frame, 0, 0, w, d, true);
  if (sym == "bed") {
    if (w >= 1.2) {
      AddRect(out, frame, 0.1, 0.08, w / 2 - 0.05, 0.38);
      AddRect(out, frame, w / 2 + 0.05, 0.08, w - 0.1, 0.38);
    } else {
      AddRect(out, frame, 0.1, 0.08, w - 0.1, 0.38);
    }
    AddLine(out, frame(0, 0.55), frame(w, 0.55));
    AddLine(out, frame(w, 0.9), frame(w - 0.35, 0.55));
  } else if (sym == "nightstand") {
    AddCircle(out, frame(w / 2, d / 2), std::min(w, d) * 0.25);
  } else if (sym == "wardrobe") {
    AddLine(out, frame(0, d / 2), frame(w, d / 2));
    for (double a = 0.15; a < w - 0.05; a += 0.15)
      AddLine(out, frame(a - 0.05, d / 2 - 0.12), frame(a + 0.05, d / 2 + 0.12));
  } else if (sym == "toilet") {
    AddRect(out, frame, 0.02, 0.0, w - 0.02, 0.18);
    AddEllipse(out, frame, w / 2, 0.18 + (d - 0.18) / 2, w / 2 - 0.03, (d - 0.18) / 2 - 0.01);
    AddEllipse(out, frame, w / 2, 0.18 + (d - 0.18) / 2, w / 2 - 0.09, (d - 0.18) / 2 - 0.07);
  } else if (sym == "sink") {
    AddEllipse(out, frame, w / 2, d / 2 + 0.03, w / 2 - 0.08, d / 2 - 0.1);
    AddCircle(out, frame(w / 2, d / 2 + 0.03), 0.025);
    AddLine(out, frame(w / 2, 0.02), frame(w / 2, 0.1));
  } else if (sym == "bathtub") {
    AddRect(out, frame, 0.08, 0.08, w - 0.08, d - 0.08);
    AddCircle(out, frame(w - 0.2, d / 2), 0.035);
  } else if (sym == "shower") {
    AddLine(out, frame(0, 0), frame(w, d));
    AddLine(out, frame(w, 0), frame(0, d));
    AddCircle(out, frame(w / 2, d / 2), 0.05);
  } else if (sym == "counter") {
    AddRect(out, frame, w / 2 - 0.4, 0.1, w / 2 - 0.02, d - 0.12);
    AddRect(out, frame, w / 2 + 0.02, 0.1, w / 2 + 0.4, d - 0.12);
    AddCircle(out, frame(w / 2, 0.06), 0.025);
  } else if (sym == "stove") {
    for (double a : {0.3, 0.7}) {
      for (double b : {0.3, 0.7}) AddCircle(out, frame(w * a, d * b), std::min(w, d) * 0.14);
    }
  } else if (sym == "fridge") {
    AddLine(out, frame(0, d - 0.1), frame(w, d - 0.1));
    AddLine(out, frame(0, 0), frame(w, d - 0.1));
    AddLine(out, frame(w, 0), frame(0, d - 0.1));
  } else if (sym == "couch" || sym == "armchair") {
    AddRect(out, frame, 0, 0, w, 0.22);
    AddRect(out, frame, 0, 0, 0.18, d);
    AddRect(out, frame, w - 0.18, 0, w, d);
    if (sym == "couch") {
      AddLine(out, frame(w / 2, 0.22), frame(w / 2, d));
    }
  } else if (sym == "chair") {
    AddRect(out, frame, 0, 0, w, 0.09, true);
    AddRect(out, frame, 0.05, 0.09, w - 0.05, d - 0.03);
  } else if (sym == "table") {
    AddRect(out, frame, 0.05, 0.05, w - 0.05, d - 0.05);
  } else if (sym == "tv") {
    AddRect(out, frame, 0.05, 0.04, w - 0.05, 0.12, true);
    AddLine(out, frame(w / 2 - 0.15, 0.12), frame(w / 2 + 0.15, 0.12));
    AddLine(out, frame(w / 2, 0.12), frame(w / 2, d - 0.08));
    AddLine(out, frame(w / 2 - 0.2, d - 0.08), frame(w / 2 + 0.2, d - 0.08));
  } else if (sym == "desk") {
    AddRect(out, frame, w / 2 - 0.3, 0.05, w / 2 + 0.3, 0.12, true);
    AddRect(out, frame, w / 2 - 0.22, 0.3, w / 2 + 0.22, 0.45);
  } else if (sym == "bookshelf") {
    for (double a = 0.3; a < w - 0.05; a += 0.3) AddLine(out, frame(a, 0), frame(a, d));
    AddLine(out, frame(0, d / 2), frame(w, d / 2));
  } else if (sym == "cabinet") {
    AddLine(out, frame(0, d - 0.05), frame(w, d - 0.05));
    AddLine(out, frame(w / 2, 0), frame(w / 2, d - 0.05));
    AddLine(out, frame(w / 2 - 0.08, d - 0.12), frame(w / 2 - 0.08, d - 0.2));
    AddLine(out, frame(w / 2 + 0.08, d - 0.12), frame(w / 2 + 0.08, d - 0.2));
  }
}

Box2 ObjectBox(const SceneObject& o) { return BoundingBox(o.polygon); }

// A point inside the room for its label: the room cell nearest to the polygon centroid.
Point2 LabelPoint(const SceneRoom& room) {
  const Point2 c = Centroid({room.polygon, {}});
  if (Contains(room.polygon, c)) return c;
  const Box2 b = BoundingBox(room.polygon);
  Point2 best = room.polygon.vertices.front();
  double bd = 1e300;
  for (double x = b.min.x; x <= b.max.x; x += 0.1) {
    for (double y = b.min.y; y <= b.max.y; y += 0.1) {
      if (Contains(room.polygon, {x, y}) && Distance({x, y}, c) < bd) {
        bd = Distance({x, y}, c);
        best = {x, y};
      }
    }
  }
  return best;
}

std::string Upper(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return s;
}

Prim TextPrim(Point2 centre, std::string text, double height_m) {
  Prim t;
  t.kind = Prim::kText;
  t.layer = Layer::kText;
  t.centre = centre;
  t.text = std::move(text);
  t.text_h = height_m;
  return t;
}

// The text of g.labels: room names (kNames, kAll), then object categories at their footprint's
// centre (kAll), which lies inside the object's room, so preprocess files it under that room.
void AddLabels(const GeneratedScene& g, std::vector<Prim>& out) {
  if (g.labels == PlanLabels::kNone) return;
  for (const auto& r : g.scene.rooms)
    out.push_back(TextPrim(LabelPoint(r), Upper(r.name), kRoomTextM));
  if (g.labels != PlanLabels::kAll) return;
  for (const SceneObject& o : g.scene.objects) {
    out.push_back(TextPrim(Centroid({o.polygon, {}}), Upper(o.category), kObjectTextM));
  }
}

std::vector<Prim> Primitives(const GeneratedScene& g) {
  std::vector<Prim> out;
  const Scene& s = g.scene;
  if (g.walls_from_grid) {
    // Vectorise the wall cells (occupied and unknown-adjacent-to-free are walls in the DXF).
    const GridFrame& f = s.walls.frame;
    cv::Mat mask(f.rows, f.cols, CV_8U, cv::Scalar(0));
    for (int r = 0; r < f.rows; ++r) {
      for (int c = 0; c < f.cols; ++c)
        mask.at<std::uint8_t>(r, c) = s.walls.at({r, c}) == CellState::kOccupied ? 255 : 0;
    }
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_LIST, cv::CHAIN_APPROX_SIMPLE);
    for (const auto& contour : contours) {
      std::vector<cv::Point> approx;
      cv::approxPolyDP(contour, approx, 0.7, true);
      if (approx.size() < 2) continue;
      Prim p;
      p.kind = Prim::kPoly;
      p.layer = Layer::kWalls;
      for (const auto& q : approx) p.pts.push_back(f.ImageToWorld({q.x + 0.5, q.y + 0.5}));
      out.push_back(p);
    }
  } else {
    for (const auto& w : g.drawing.walls) {
      Prim p;
      p.kind = Prim::kPoly;
      p.layer = Layer::kWalls;
      p.pts = w.vertices;
      p.fill = true;
      out.push_back(p);
    }
  }
  for (const auto& d : g.drawing.doors) {
    Prim leaf;
    leaf.kind = Prim::kLine;
    leaf.layer = Layer::kDoors;
    leaf.pts = {d.hinge, d.open_end};
    out.push_back(leaf);
    Prim arc;
    arc.kind = Prim::kArc;
    arc.layer = Layer::kDoors;
    arc.centre = d.hinge;
    arc.radius = Distance(d.hinge, d.closed_end);
    double a = std::atan2(d.closed_end.y - d.hinge.y, d.closed_end.x - d.hinge.x) * 180 / kPi;
    double b = std::atan2(d.open_end.y - d.hinge.y, d.open_end.x - d.hinge.x) * 180 / kPi;
    if (Cross(d.closed_end - d.hinge, d.open_end - d.hinge) < 0) std::swap(a, b);
    arc.a0_deg = a;
    arc.a1_deg = b;
    out.push_back(arc);
  }
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const std::string sym = i < g.symbols.size() ? g.symbols[i] : "table";
    const int facing = i < g.facing.size() ? g.facing[i] : 1;
    std::vector<Prim> prims;
    AddSymbol(prims, sym, ObjectBox(s.objects[i]), facing);
    for (auto& p : prims) p.layer = Layer::kFurniture;
    out.insert(out.end(), prims.begin(), prims.end());
  }
  AddLabels(g, out);
  return out;
}

}  // namespace

Image WallsImage(const OccupancyGrid& walls) {
  Image img;
  img.width = walls.frame.cols;
  img.height = walls.frame.rows;
  img.channels = 1;
  img.pixels.resize(img.size_bytes());
  for (std::size_t i = 0; i < walls.cells.size(); ++i)
    img.pixels[i] = walls.cells[i] == CellState::kFree ? 255 : 0;
  return img;
}

Image DrawPlan(const GeneratedScene& g, double resolution_m) {
  const GridFrame& f = g.scene.walls.frame;
  const int w = std::max(1, static_cast<int>(std::lround(f.width_m() / resolution_m)));
  const int h = std::max(1, static_cast<int>(std::lround(f.height_m() / resolution_m)));
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  constexpr int kShift = 4;
  auto px = [&](Point2 p) {
    const double u = (p.x - f.origin.x) / resolution_m;
    const double v = (f.height_m() - (p.y - f.origin.y)) / resolution_m;
    return cv::Point(static_cast<int>(std::lround(u * (1 << kShift))),
                     static_cast<int>(std::lround(v * (1 << kShift))));
  };
  const int line_px = std::max(1, static_cast<int>(std::lround(0.025 / resolution_m)));
  if (g.walls_from_grid) {
    // Real map: cells at plan resolution (unknown light grey, walls black).
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const Point2 p{f.origin.x + (u + 0.5) * resolution_m,
                       f.origin.y + f.height_m() - (v + 0.5) * resolution_m};
        const auto cell = f.WorldToCell(p);
        if (!cell) continue;
        const CellState s = g.scene.walls.at(*cell);
        if (s == CellState::kOccupied) img.at<cv::Vec3b>(v, u) = {0, 0, 0};
        if (s == CellState::kUnknown) img.at<cv::Vec3b>(v, u) = {215, 215, 215};
      }
    }
  }
  const std::vector<Prim> prims = Primitives(g);
  for (const Prim& p : prims) {
    const bool wall = p.layer == Layer::kWalls;
    if (wall && g.walls_from_grid) continue;
    const cv::Scalar line = wall                       ? cv::Scalar(0, 0, 0)
                            : p.layer == Layer::kDoors ? cv::Scalar(90, 90, 90)
                                                       : cv::Scalar(110, 110, 110);
    switch (p.kind) {
      case Prim::kPoly: {
        std::vector<std::vector<cv::Point>> pts(1);
        for (const auto& q : p.pts) pts[0].push_back(px(q));
        if (p.fill)
          cv::fillPoly(img, pts, wall ? cv::Scalar(0, 0, 0) : cv::Scalar(232, 236, 240),
                       cv::LINE_AA, kShift);
        cv::polylines(img, pts, true, line, wall ? 1 : line_px, cv::LINE_AA, kShift);
        break;
      }
      case Prim::kLine:
        cv::line(img, px(p.pts[0]), px(p.pts[1]), line, line_px, cv::LINE_AA, kShift);
        break;
      case Prim::kCircle: {
        const int r = static_cast<int>(std::lround(p.radius / resolution_m * (1 << kShift)));
        if (p.fill)
          cv::circle(img, px(p.centre), r, cv::Scalar(232, 236, 240), -1, cv::LINE_AA, kShift);
        cv::circle(img, px(p.centre), r, line, line_px, cv::LINE_AA, kShift);
        break;
      }
      case Prim::kArc: {
        // Image y points down: world CCW angles become clockwise in the image.
        const int r = static_cast<int>(std::lround(p.radius / resolution_m * (1 << kShift)));
        double a1 = p.a1_deg;
        while (a1 < p.a0_deg) a1 += 360;
        cv::ellipse(img, px(p.centre), cv::Size(r, r), 0.0, -a1, -p.a0_deg, line,
                    std::max(1, line_px / 2), cv::LINE_AA, kShift);
        break;
      }
      case Prim::kText:
        break;
    }
  }
  // Labels last, on top; small (object) labels first, so room names stay readable over them.
  std::vector<const Prim*> texts;
  for (const Prim& p : prims) {
    if (p.kind == Prim::kText) texts.push_back(&p);
  }
  std::stable_sort(texts.begin(), texts.end(),
                   [](const Prim* a, const Prim* b) { return a->text_h < b->text_h; });
  for (const Prim* label : texts) {
    const Prim& p = *label;
    const bool room = p.text_h >= kRoomTextM;
    const double scale = std::max(0.4, 1.2 * p.text_h / resolution_m / 22.0);
    int baseline = 0;
    cv::Size sz = cv::getTextSize(p.text, cv::FONT_HERSHEY_DUPLEX, scale, 1, &baseline);
    const int thick = std::max(1, static_cast<int>(std::lround(scale * 1.6)));
    sz = cv::getTextSize(p.text, cv::FONT_HERSHEY_DUPLEX, scale, thick, &baseline);
    const cv::Point c = px(p.centre);
    const cv::Point org(c.x / (1 << kShift) - sz.width / 2, c.y / (1 << kShift) + sz.height / 2);
    cv::rectangle(img, org + cv::Point(-3, baseline), org + cv::Point(sz.width + 3, -sz.height - 3),
                  cv::Scalar(255, 255, 255), -1);
    cv::putText(img, p.text, org, cv::FONT_HERSHEY_DUPLEX, scale,
                room ? cv::Scalar(140, 40, 20) : cv::Scalar(70, 70, 70), thick, cv::LINE_AA);
  }
  Image out;
  out.width = w;
  out.height = h;
  out.channels = 3;
  out.pixels.resize(out.size_bytes());
  cv::Mat rgb(h, w, CV_8UC3, out.pixels.data());
  cv::cvtColor(img, rgb, cv::COLOR_BGR2RGB);
  return out;
}

std::string PlanDxf(const GeneratedScene& g) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(4);
  auto code = [&](int c, const auto& v) { s << c << "\n" << v << "\n"; };
  code(0, "SECTION");
  code(2, "HEADER");
  code(9, "$ACADVER");
  code(1, "AC1009");
  code(9, "$INSUNITS");
  code(70, 6);
  code(9, "$MEASUREMENT");
  code(70, 1);
  code(0, "ENDSEC");
  code(0, "SECTION");
  code(2, "TABLES");
  code(0, "TABLE");
  code(2, "LAYER");
  code(70, 4);
  const std::pair<const char*, int> layers[] = {
      {"WALLS", 7}, {"DOORS", 3}, {"FURNITURE", 8}, {"TEXT", 5}};
  for (const auto& [name, colour] : layers) {
    code(0, "LAYER");
    code(2, name);
    code(70, 0);
    code(62, colour);
    code(6, "CONTINUOUS");
  }
  code(0, "ENDTAB");
  code(0, "ENDSEC");
  code(0, "SECTION");
  code(2, "ENTITIES");
  for (const Prim& p : Primitives(g)) {
    const char* layer = LayerName(p.layer);
    switch (p.kind) {
      case Prim::kPoly:
        code(0, "LWPOLYLINE");
        code(8, layer);
        code(90, p.pts.size());
        code(70, 1);
        for (const auto& q : p.pts) {
          code(10, q.x);
          code(20, q.y);
        }
        break;
      case Prim::kLine:
        code(0, "LINE");
        code(8, layer);
        code(10, p.pts[0].x);
        code(20, p.pts[0].y);
        code(30, 0.0);
        code(11, p.pts[1].x);
        code(21, p.pts[1].y);
        code(31, 0.0);
        break;
      case Prim::kCircle:
        code(0, "CIRCLE");
        code(8, layer);
        code(10, p.centre.x);
        code(20, p.centre.y);
        code(30, 0.0);
        code(40, p.radius);
        break;
      case Prim::kArc:
        code(0, "ARC");
        code(8, layer);
        code(10, p.centre.x);
        code(20, p.centre.y);
        code(30, 0.0);
        code(40, p.radius);
        code(50, p.a0_deg);
        code(51, p.a1_deg);
        break;
      case Prim::kText:
        code(0, "TEXT");
        code(8, layer);
        code(10, p.centre.x);
        code(20, p.centre.y);
        code(30, 0.0);
        code(40, p.text_h);
        code(1, p.text);
        code(72, 1);
        code(73, 2);
        code(11, p.centre.x);
        code(21, p.centre.y);
        code(31, 0.0);
        break;
    }
  }
  code(0, "ENDSEC");
  code(0, "EOF");
  return s.str();
}

Status WriteGeneratedScene(const GeneratedScene& g, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    return MakeError(ErrorCode::kPermissionDenied, dir.string(), ": cannot create: ", ec.message());
  const Scene& s = g.scene;
  if (!g.walls_from_grid) {
    RN_RETURN_IF_ERROR(WritePngFile(dir / s.map.relative_path, WallsImage(s.walls)));
  }
  const double plan_res =
      s.plan.resolution_m > 0 ? s.plan.resolution_m : s.walls.frame.resolution_m;
  RN_RETURN_IF_ERROR(WritePngFile(dir / "plan.png", DrawPlan(g, plan_res)));
  {
    std::ofstream out(dir / "plan.dxf", std::ios::binary | std::ios::trunc);
    if (!out)
      return MakeError(ErrorCode::kPermissionDenied, (dir / "plan.dxf").string(), ": cannot write");
    out << PlanDxf(g);
  }
  return WriteSceneJson(s, dir / "scene.json");
}

}  // namespace reasonnavi::sim
