// dxf_reader.cpp: dxflib callbacks -> blocks of raw entities -> expanded, tessellated paths.
#include "dxf_reader.hpp"

#include <dxflib/dl_creationadapter.h>
#include <dxflib/dl_dxf.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

namespace reasonnavi::preprocess::internal {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kArcStepRad = kPi / 36.0;  // 5 degrees per tessellation step.

// 2x3 affine matrix: [a b c; d e f].
struct Mat {
  double a = 1, b = 0, c = 0, d = 0, e = 1, f = 0;
  Point2 operator()(Point2 p) const { return {a * p.x + b * p.y + c, d * p.x + e * p.y + f}; }
  Mat operator*(const Mat& o) const {
    return {a * o.a + b * o.d, a * o.b + b * o.e, a * o.c + b * o.f + c,
            d * o.a + e * o.d, d * o.b + e * o.e, d * o.c + e * o.f + f};
  }
  double Scale() const { return std::sqrt(std::abs(a * e - b * d)); }
  double Angle() const { return std::atan2(d, a); }
  static Mat Translate(double x, double y) { return {1, 0, x, 0, 1, y}; }
  static Mat Rotate(double r) {
    return {std::cos(r), -std::sin(r), 0, std::sin(r), std::cos(r), 0};
  }
  static Mat Scaling(double sx, double sy) { return {sx, 0, 0, 0, sy, 0}; }
};

struct RawEntity {
  enum class Kind { kPath, kText, kInsert };
  Kind kind = Kind::kPath;
  std::string layer;
  DxfPath path;  // kPath (layer copied at expansion).
  DxfText text;  // kText: position is the estimated centre, entity coordinates.
  // kInsert:
  std::string block;
  Mat transform;  // Block-local (after base point) -> entity coordinates, without arrays.
  int cols = 1, rows = 1;
  double col_sp = 0, row_sp = 0;
  Mat pre_array;   // Applied before the array offset: S * T(-base).
  Mat post_array;  // Applied after: mirror * T(ip) * R.
};

struct RawBlock {
  std::vector<RawEntity> entities;
};

void AppendArc(std::vector<Point2>& out, Point2 c, double r, double a0, double sweep) {
  const int n = std::max(2, static_cast<int>(std::ceil(std::abs(sweep) / kArcStepRad)));
  for (int i = (out.empty() ? 0 : 1); i <= n; ++i) {
    const double t = a0 + sweep * i / n;
    out.push_back({c.x + r * std::cos(t), c.y + r * std::sin(t)});
  }
}

// Appends the bulged segment p -> q (bulge = tan(included angle / 4), CCW positive).
void AppendBulge(std::vector<Point2>& out, Point2 p, Point2 q, double bulge) {
  if (out.empty()) out.push_back(p);
  const double dx = q.x - p.x, dy = q.y - p.y;
  const double d = std::hypot(dx, dy);
  if (std::abs(bulge) < 1e-9 || d < 1e-12) {
    out.push_back(q);
    return;
  }
  const double theta = 4.0 * std::atan(bulge);
  const double s = d / 2.0, h = bulge * s;  // Half chord, signed sagitta.
  const double r = (s * s + h * h) / (2.0 * h);
  const Point2 nrm{-dy / d, dx / d};
  const Point2 mid{(p.x + q.x) / 2.0, (p.y + q.y) / 2.0};
  const Point2 c{mid.x + nrm.x * (r - h), mid.y + nrm.y * (r - h)};
  const double a0 = std::atan2(p.y - c.y, p.x - c.x);
  AppendArc(out, c, std::abs(r), a0, theta);
  out.back() = q;
}

std::size_t CodePoints(const std::string& s) {
  std::size_t n = 0;
  for (unsigned char ch : s) n += (ch & 0xC0) != 0x80;
  return n;
}

void AppendUtf8(std::string& out, unsigned cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

class Collector : public DL_CreationAdapter {
 public:
  explicit Collector(DxfContent& content) : content_(content) {}

  std::map<std::string, RawBlock> blocks;
  std::vector<RawEntity> model;

  void Finish() { FlushPending(); }

  void setVariableInt(const std::string& key, int value, int) override {
    if (key == "$INSUNITS") content_.insunits = value;
  }
  void addLayer(const DL_LayerData& data) override {
    content_.layers[data.name].hidden = (data.flags & 1) != 0 || data.off;
  }
  void addBlock(const DL_BlockData& data) override {
    FlushPending();
    std::string lower = data.name;
    std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
    if (lower.rfind("*paper_space", 0) == 0) {
      target_ = &discard_;
    } else {
      RawBlock& block = blocks[data.name];
      block.entities.clear();
      base_ = {data.bpx, data.bpy};
      target_ = &block.entities;
      block_name_ = data.name;
    }
    in_block_ = true;
  }
  void endBlock() override {
    FlushPending();
    // Shift the block's contents by its base point once, here.
    if (target_ != &discard_ && (base_.x != 0.0 || base_.y != 0.0)) {
      for (RawEntity& e : blocks[block_name_].entities) Shift(e, {-base_.x, -base_.y});
    }
    target_ = &model;
    in_block_ = false;
    base_ = {};
  }
  // Neither endEntity() nor endSection() is a flush point: dxflib calls them between a
  // POLYLINE header and its VERTEX entities.
  void endSequence() override { FlushPending(); }

  void addLine(const DL_LineData& d) override {
    FlushPending();
    Push(MakePath({{d.x1, d.y1}, {d.x2, d.y2}}, false, /*ocs=*/false));
  }
  void addArc(const DL_ArcData& d) override {
    FlushPending();
    std::vector<Point2> pts;
    double a0 = d.angle1 * kPi / 180.0, a1 = d.angle2 * kPi / 180.0;
    while (a1 <= a0) a1 += 2.0 * kPi;
    AppendArc(pts, {d.cx, d.cy}, d.radius, a0, a1 - a0);
    Push(MakePath(std::move(pts), false, true));
  }
  void addCircle(const DL_CircleData& d) override {
    FlushPending();
    std::vector<Point2> pts;
    AppendArc(pts, {d.cx, d.cy}, d.radius, 0.0, 2.0 * kPi);
    pts.pop_back();
    Push(MakePath(std::move(pts), true, true));
  }
  void addEllipse(const DL_EllipseData& d) override {
    FlushPending();
    const Point2 c{d.cx, d.cy}, major{d.mx, d.my};
    const Point2 minor{-d.my * d.ratio, d.mx * d.ratio};
    double t0 = d.angle1, t1 = d.angle2;
    while (t1 <= t0) t1 += 2.0 * kPi;
    const bool full = std::abs(t1 - t0 - 2.0 * kPi) < 1e-6;
    const int n = std::max(4, static_cast<int>(std::ceil((t1 - t0) / kArcStepRad)));
    std::vector<Point2> pts;
    for (int i = 0; i <= n - (full ? 1 : 0); ++i) {
      const double t = t0 + (t1 - t0) * i / n;
      pts.push_back({c.x + major.x * std::cos(t) + minor.x * std::sin(t),
                     c.y + major.y * std::cos(t) + minor.y * std::sin(t)});
    }
    Push(MakePath(std::move(pts), full, false));
  }
  void addSolid(const DL_SolidData& d) override {
    FlushPending();
    std::vector<Point2> pts = {
        {d.x[0], d.y[0]}, {d.x[1], d.y[1]}, {d.x[3], d.y[3]}, {d.x[2], d.y[2]}};
    Push(MakePath(std::move(pts), true, true));
  }
  void addPolyline(const DL_PolylineData& d) override {
    FlushPending();
    pending_ = Pending::kPolyline;
    poly_flags_ = d.flags;
    poly_layer_ = Layer();
    poly_skip_ = Skip();
    poly_ocs_mirror_ = Mirrored();
    poly_vertices_.clear();
  }
  void addVertex(const DL_VertexData& d) override {
    if (pending_ != Pending::kPolyline) return;
    poly_vertices_.push_back({d.x, d.y, d.bulge});
  }
  void addSpline(const DL_SplineData& d) override {
    FlushPending();
    pending_ = Pending::kSpline;
    spline_degree_ = static_cast<int>(d.degree);
    spline_flags_ = static_cast<int>(d.flags);
    poly_layer_ = Layer();
    poly_skip_ = Skip();
    spline_ctrl_.clear();
    spline_weights_.clear();
    spline_knots_.clear();
    spline_fit_.clear();
  }
  void addControlPoint(const DL_ControlPointData& d) override {
    if (pending_ != Pending::kSpline) return;
    spline_ctrl_.push_back({d.x, d.y});
    spline_weights_.push_back(d.w > 0.0 ? d.w : 1.0);
  }
  void addKnot(const DL_KnotData& d) override {
    if (pending_ == Pending::kSpline) spline_knots_.push_back(d.k);
  }
  void addFitPoint(const DL_FitPointData& d) override {
    if (pending_ == Pending::kSpline) spline_fit_.push_back({d.x, d.y});
  }
  void addInsert(const DL_InsertData& d) override {
    FlushPending();
    if (Skip()) return;
    RawEntity e;
    e.kind = RawEntity::Kind::kInsert;
    e.layer = Layer();
    e.block = d.name;
    const double sx = d.sx == 0.0 ? 1.0 : d.sx, sy = d.sy == 0.0 ? 1.0 : d.sy;
    e.pre_array = Mat::Scaling(sx, sy);
    e.post_array = Mat::Translate(d.ipx, d.ipy) * Mat::Rotate(d.angle * kPi / 180.0);
    if (Mirrored()) e.post_array = Mat::Scaling(-1, 1) * e.post_array;
    e.cols = std::max(1, d.cols);
    e.rows = std::max(1, d.rows);
    e.col_sp = d.colSp;
    e.row_sp = d.rowSp;
    target_->push_back(std::move(e));
  }
  void addMTextChunk(const std::string& text) override { mtext_chunks_ += text; }
  void addMText(const DL_MTextData& d) override {
    FlushPending();
    const std::string raw = mtext_chunks_ + d.text;
    mtext_chunks_.clear();
    if (Skip()) return;
    const std::string text = StripMTextFormatting(raw);
    if (text.empty()) return;
    // Estimate the box: lines of ~0.6 h per character, 1.67 h apart.
    std::size_t lines = 1, longest = 0, current = 0;
    for (std::size_t i = 0; i < raw.size(); ++i) {
      if (raw.compare(i, 2, "\\P") == 0) {
        ++lines;
        current = 0;
      } else {
        ++current;
      }
      longest = std::max(longest, current);
    }
    longest = std::min(longest, CodePoints(text));
    double w = 0.6 * d.height * static_cast<double>(longest);
    if (d.width > 0.0) w = std::min(w, d.width);
    const double h = d.height * (1.0 + 1.67 * static_cast<double>(lines - 1));
    const int ap = std::clamp(d.attachmentPoint, 1, 9);
    const double dx = ((ap - 1) % 3 == 0) ? w / 2 : ((ap - 1) % 3 == 1) ? 0.0 : -w / 2;
    const double dy = ((ap - 1) / 3 == 0) ? -h / 2 : ((ap - 1) / 3 == 1) ? 0.0 : h / 2;
    double angle = d.angle;
    if (std::hypot(d.dirx, d.diry) > 1e-12) angle = std::atan2(d.diry, d.dirx);
    PushText(text, {d.ipx, d.ipy}, dx, dy, angle, d.height, /*ocs=*/false);
  }
  void addText(const DL_TextData& d) override {
    FlushPending();
    if (Skip()) return;
    const std::string text = StripMTextFormatting(d.text);
    if (text.empty()) return;
    const double h = d.height;
    const double w = 0.6 * h * (d.xScaleFactor > 0 ? d.xScaleFactor : 1.0) *
                     static_cast<double>(CodePoints(text));
    Point2 anchor{d.ipx, d.ipy};
    double dx = w / 2, dy = h / 2;
    if (d.hJustification != 0 || d.vJustification != 0) {
      anchor = {d.apx, d.apy};
      switch (d.hJustification) {
        case 1:
        case 4:
          dx = 0;
          break;
        case 2:
          dx = -w / 2;
          break;
        case 3:
        case 5:  // Aligned / fit between ip and ap.
          anchor = {(d.ipx + d.apx) / 2, (d.ipy + d.apy) / 2};
          dx = 0;
          break;
        default:
          break;
      }
      if (d.hJustification == 4 || d.vJustification == 2) dy = 0;
      if (d.vJustification == 3) dy = -h / 2;
    }
    PushText(text, anchor, dx, dy, d.angle, h, true);
  }

 private:
  enum class Pending { kNone, kPolyline, kSpline };
  struct Vertex {
    double x, y, bulge;
  };

  bool Skip() const {
    // Paper-space entities of the ENTITIES section (group 67 = 1) and *Paper_Space blocks.
    return target_ == &discard_ || (!in_block_ && attributes.isInPaperSpace());
  }
  // Closed explicitly, or by repeating the first point.
  static bool LooksClosed(const std::vector<Point2>& pts) {
    return pts.size() > 3 && Distance(pts.front(), pts.back()) < 1e-9;
  }
  std::string Layer() { return attributes.getLayer(); }
  bool Mirrored() { return getExtrusion() != nullptr && getExtrusion()->getDirection()[2] < 0.0; }

  RawEntity MakePath(std::vector<Point2> pts, bool closed, bool ocs) {
    RawEntity e;
    e.kind = RawEntity::Kind::kPath;
    e.layer = Layer();
    if (ocs && Mirrored()) {
      for (Point2& p : pts) p.x = -p.x;
    }
    e.path.points = std::move(pts);
    e.path.closed = closed;
    return e;
  }
  void Push(RawEntity e) {
    if (Skip() || e.path.points.size() < 2) return;
    target_->push_back(std::move(e));
  }
  void PushText(const std::string& text, Point2 anchor, double dx, double dy, double angle,
                double height, bool ocs) {
    RawEntity e;
    e.kind = RawEntity::Kind::kText;
    e.layer = Layer();
    Point2 centre{anchor.x + dx * std::cos(angle) - dy * std::sin(angle),
                  anchor.y + dx * std::sin(angle) + dy * std::cos(angle)};
    if (ocs && Mirrored()) centre.x = -centre.x;
    e.text = DxfText{.layer = e.layer, .text = text, .position = centre, .height = height};
    target_->push_back(std::move(e));
  }
  static void Shift(RawEntity& e, Point2 by) {
    if (e.kind == RawEntity::Kind::kPath) {
      for (Point2& p : e.path.points) p = p + by;
    } else if (e.kind == RawEntity::Kind::kText) {
      e.text.position = e.text.position + by;
    } else {
      e.post_array = Mat::Translate(by.x, by.y) * e.post_array;
    }
  }

  void FlushPending() {
    const Pending p = pending_;
    pending_ = Pending::kNone;
    if (p == Pending::kPolyline) FlushPolyline();
    if (p == Pending::kSpline) FlushSpline();
  }
  void FlushPolyline() {
    if ((poly_flags_ & (16 | 64)) != 0 || poly_vertices_.size() < 2) return;  // 3D meshes.
    bool closed = (poly_flags_ & 1) != 0;
    std::vector<Point2> pts;
    const std::size_t n = poly_vertices_.size();
    for (std::size_t i = 0; i + 1 < n; ++i) {
      AppendBulge(pts, {poly_vertices_[i].x, poly_vertices_[i].y},
                  {poly_vertices_[i + 1].x, poly_vertices_[i + 1].y}, poly_vertices_[i].bulge);
    }
    if (closed) {
      if (std::abs(poly_vertices_[n - 1].bulge) > 1e-9) {
        AppendBulge(pts, {poly_vertices_[n - 1].x, poly_vertices_[n - 1].y},
                    {poly_vertices_[0].x, poly_vertices_[0].y}, poly_vertices_[n - 1].bulge);
        pts.pop_back();  // The closing point repeats the first.
      }
    }
    if (poly_ocs_mirror_) {
      for (Point2& q : pts) q.x = -q.x;
    }
    if (!closed && LooksClosed(pts)) {
      closed = true;
      pts.pop_back();
    }
    RawEntity e;
    e.kind = RawEntity::Kind::kPath;
    e.layer = poly_layer_;
    e.path.points = std::move(pts);
    e.path.closed = closed;
    if (poly_skip_ || e.path.points.size() < 2) return;
    target_->push_back(std::move(e));
  }
  void FlushSpline() {
    std::vector<Point2> pts;
    const int p = spline_degree_;
    const std::size_t n = spline_ctrl_.size();
    if (p >= 1 && n >= static_cast<std::size_t>(p) + 1 &&
        spline_knots_.size() == n + static_cast<std::size_t>(p) + 1) {
      // De Boor evaluation of the rational B-spline over [knots[p], knots[n]].
      const double u0 = spline_knots_[static_cast<std::size_t>(p)], u1 = spline_knots_[n];
      const int samples =
          static_cast<int>(std::min<std::size_t>(4000, std::max<std::size_t>(16, 8 * n)));
      for (int s = 0; s <= samples; ++s) {
        const double u = u0 + (u1 - u0) * s / samples;
        std::size_t k = static_cast<std::size_t>(p);
        while (k + 1 < n && spline_knots_[k + 1] <= u) ++k;
        std::vector<double> wx(static_cast<std::size_t>(p) + 1), wy(wx.size()), ww(wx.size());
        for (int j = 0; j <= p; ++j) {
          const std::size_t idx = k - static_cast<std::size_t>(p) + static_cast<std::size_t>(j);
          const double w = spline_weights_[idx];
          wx[static_cast<std::size_t>(j)] = spline_ctrl_[idx].x * w;
          wy[static_cast<std::size_t>(j)] = spline_ctrl_[idx].y * w;
          ww[static_cast<std::size_t>(j)] = w;
        }
        for (int r = 1; r <= p; ++r) {
          for (int j = p; j >= r; --j) {
            const std::size_t i = k - static_cast<std::size_t>(p) + static_cast<std::size_t>(j);
            const double den =
                spline_knots_[i + static_cast<std::size_t>(p - r) + 1] - spline_knots_[i];
            const double a = den > 0 ? (u - spline_knots_[i]) / den : 0.0;
            const auto jw = static_cast<std::size_t>(j);
            wx[jw] = (1 - a) * wx[jw - 1] + a * wx[jw];
            wy[jw] = (1 - a) * wy[jw - 1] + a * wy[jw];
            ww[jw] = (1 - a) * ww[jw - 1] + a * ww[jw];
          }
        }
        const auto pw = static_cast<std::size_t>(p);
        if (ww[pw] != 0.0) pts.push_back({wx[pw] / ww[pw], wy[pw] / ww[pw]});
      }
    } else if (spline_fit_.size() >= 2) {
      pts = spline_fit_;
    } else {
      pts = spline_ctrl_;  // Control polygon as the approximation.
    }
    RawEntity e;
    e.kind = RawEntity::Kind::kPath;
    e.layer = poly_layer_;
    e.path.points = std::move(pts);
    e.path.closed = (spline_flags_ & 1) != 0;
    if (poly_skip_ || e.path.points.size() < 2) return;
    target_->push_back(std::move(e));
  }

  DxfContent& content_;
  std::vector<RawEntity> discard_;
  std::vector<RawEntity>* target_ = &model;
  bool in_block_ = false;
  Point2 base_;
  std::string block_name_;
  std::string mtext_chunks_;
  Pending pending_ = Pending::kNone;
  int poly_flags_ = 0;
  bool poly_ocs_mirror_ = false;
  bool poly_skip_ = false;
  std::string poly_layer_;
  std::vector<Vertex> poly_vertices_;
  int spline_degree_ = 3;
  int spline_flags_ = 0;
  std::vector<Point2> spline_ctrl_;
  std::vector<double> spline_weights_;
  std::vector<double> spline_knots_;
  std::vector<Point2> spline_fit_;
};

struct Expander {
  const std::map<std::string, RawBlock>& blocks;
  const DxfReadLimits& limits;
  DxfContent& out;
  std::int64_t points = 0;
  bool exhausted = false;

  void Expand(const std::vector<RawEntity>& entities, const Mat& m, const std::string& parent_layer,
              int depth) {
    for (const RawEntity& e : entities) {
      if (exhausted) return;
      const std::string& layer = (e.layer == "0" && !parent_layer.empty()) ? parent_layer : e.layer;
      switch (e.kind) {
        case RawEntity::Kind::kPath: {
          DxfPath path{.layer = layer, .closed = e.path.closed};
          path.points.reserve(e.path.points.size());
          for (Point2 p : e.path.points) path.points.push_back(m(p));
          points += static_cast<std::int64_t>(path.points.size());
          if (points > limits.max_points) exhausted = true;
          out.paths.push_back(std::move(path));
          break;
        }
        case RawEntity::Kind::kText: {
          DxfText t = e.text;
          t.layer = layer;
          t.position = m(t.position);
          t.height *= m.Scale();
          out.texts.push_back(std::move(t));
          break;
        }
        case RawEntity::Kind::kInsert: {
          auto it = blocks.find(e.block);
          if (it == blocks.end()) {
            ++out.missing_blocks;
            break;
          }
          if (depth + 1 > limits.max_block_depth) {
            ++out.too_deep;
            break;
          }
          for (int r = 0; r < e.rows; ++r) {
            for (int c = 0; c < e.cols; ++c) {
              const Mat local =
                  e.post_array * Mat::Translate(c * e.col_sp, r * e.row_sp) * e.pre_array;
              Expand(it->second.entities, m * local, layer, depth + 1);
            }
          }
          break;
        }
      }
    }
  }
};

// One step of MTEXT decoding: the text it yields and how many characters of the raw string it
// consumes (at least 1).
struct MTextPiece {
  std::string text;
  std::size_t length = 1;
};

// "%%c", "%%d", "%%p", "%%%" and the underline/overline/strike toggles "%%u", "%%o", "%%k";
// nullopt for any other code (the '%' is then plain text).
std::optional<MTextPiece> PercentCode(char code) {
  switch (std::tolower(static_cast<unsigned char>(code))) {
    case 'c':
      return MTextPiece{"\xC3\x98", 3};  // Ø
    case 'd':
      return MTextPiece{"\xC2\xB0", 3};  // °
    case 'p':
      return MTextPiece{"\xC2\xB1", 3};  // ±
    case '%':
      return MTextPiece{"%", 3};
    case 'u':
    case 'o':
    case 'k':
      return MTextPiece{"", 3};
    default:
      return std::nullopt;
  }
}

// The characters from raw[i] up to and including the ';' that ends a code's parameter (or the
// rest of the string without one).
std::size_t ThroughSemicolon(const std::string& raw, std::size_t i) {
  const std::size_t end = raw.find(';', i + 2);
  return (end == std::string::npos ? raw.size() : end) + 1 - i;
}

// "\U+XXXX" at raw[i] as UTF-8; a malformed one drops the "\U".
MTextPiece UnicodeCode(const std::string& raw, std::size_t i) {
  if (i + 7 > raw.size() || raw[i + 2] != '+') return {"", 2};
  unsigned cp = 0;
  for (std::size_t k = i + 3; k < i + 7; ++k) {
    const auto h = static_cast<unsigned char>(raw[k]);
    if (!std::isxdigit(h)) return {"", 2};
    cp = cp * 16 + static_cast<unsigned>(std::isdigit(h) ? h - '0' : std::tolower(h) - 'a' + 10);
  }
  MTextPiece piece{"", 7};
  AppendUtf8(piece.text, cp);
  return piece;
}

// Stacked fraction "\Sa^b;" (or "a#b") at raw[i] -> "a/b".
MTextPiece StackedFraction(const std::string& raw, std::size_t i) {
  const std::size_t end = raw.find(';', i + 2);
  std::string stack = raw.substr(i + 2, end == std::string::npos ? std::string::npos : end - i - 2);
  for (char& s : stack) {
    if (s == '^' || s == '#') s = '/';
  }
  return {std::move(stack), ThroughSemicolon(raw, i)};
}

// The code after a backslash at raw[i] (raw[i + 1] exists).
MTextPiece BackslashCode(const std::string& raw, std::size_t i) {
  // Codes whose parameter runs to a ';': font, height, colour, alignment, ... .
  static constexpr std::string_view kWithParameter = "fFHhCcAaQqWwTtp";
  const char code = raw[i + 1];
  switch (code) {
    case 'P':  // Paragraph break.
    case 'X':
    case '~':  // Non-breaking space.
      return {" ", 2};
    case '\\':
    case '{':
    case '}':
      return {std::string(1, code), 2};
    case 'L':  // Underline, overline and strike-through toggles.
    case 'l':
    case 'O':
    case 'o':
    case 'K':
    case 'k':
      return {"", 2};
    case 'U':
      return UnicodeCode(raw, i);
    case 'S':
      return StackedFraction(raw, i);
    default:
      break;
  }
  if (kWithParameter.find(code) != std::string_view::npos) return {"", ThroughSemicolon(raw, i)};
  return {std::string(1, code), 2};
}

MTextPiece NextMTextPiece(const std::string& raw, std::size_t i) {
  const char ch = raw[i];
  if (ch == '%' && i + 2 < raw.size() && raw[i + 1] == '%') {
    if (std::optional<MTextPiece> piece = PercentCode(raw[i + 2])) return *std::move(piece);
  }
  if (ch == '{' || ch == '}') return {"", 1};
  if (ch != '\\' || i + 1 >= raw.size()) return {std::string(1, ch), 1};
  return BackslashCode(raw, i);
}

// Runs of whitespace as one space, without leading or trailing space.
std::string CollapseWhitespace(const std::string& text) {
  std::string clean;
  for (char ch : text) {
    const bool space = ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r';
    if (space) {
      if (!clean.empty() && clean.back() != ' ') clean += ' ';
    } else {
      clean += ch;
    }
  }
  while (!clean.empty() && clean.back() == ' ') clean.pop_back();
  return clean;
}

}  // namespace

std::string StripMTextFormatting(const std::string& raw) {
  std::string out;
  out.reserve(raw.size());
  for (std::size_t i = 0; i < raw.size();) {
    const MTextPiece piece = NextMTextPiece(raw, i);
    out += piece.text;
    i += piece.length;
  }
  return CollapseWhitespace(out);
}

namespace {

// True when the file's last non-blank line is "EOF" (the final "0 / EOF" group): a DXF cut short
// (a partial copy or download) has none, and dxflib reads its first half without complaint.
bool EndsWithEofRecord(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff tail = std::min<std::streamoff>(size, 64);
  in.seekg(size - tail);
  std::string end(static_cast<std::size_t>(tail), '\0');
  in.read(end.data(), tail);
  while (!end.empty() && std::isspace(static_cast<unsigned char>(end.back())) != 0) end.pop_back();
  const std::size_t line = end.find_last_of("\r\n");
  std::string last = line == std::string::npos ? end : end.substr(line + 1);
  while (!last.empty() && std::isspace(static_cast<unsigned char>(last.front())) != 0) {
    last.erase(0, 1);
  }
  return last == "EOF";
}

// The first real-valued group (codes 10-59: coordinates, sizes, angles) whose value is NaN or
// infinite, as "line N: group code C has the value 'V'". dxflib reads such a value as 0, which
// would draw a wall to the origin without a word.
std::optional<std::string> FirstNonFiniteReal(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string code_line;
  std::string value;
  std::int64_t line = 0;
  while (std::getline(in, code_line) && std::getline(in, value)) {
    line += 2;
    char* end = nullptr;
    const long code = std::strtol(code_line.c_str(), &end, 10);
    if (code < 10 || code > 59) continue;
    const double v = std::strtod(value.c_str(), &end);
    if (end != value.c_str() && !std::isfinite(v)) {
      while (!value.empty() && std::isspace(static_cast<unsigned char>(value.back())) != 0) {
        value.pop_back();
      }
      return "line " + std::to_string(line) + ": group code " + std::to_string(code) +
             " has the value '" + value.substr(0, 32) + "'";
    }
  }
  return std::nullopt;
}

}  // namespace

Result<DxfContent> ReadDxf(const std::filesystem::path& path, const DxfReadLimits& limits) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return MakeError(ErrorCode::kNotFound, "DXF file not found: ", path.string());
  }
  if (!std::filesystem::is_regular_file(path, ec) || std::filesystem::file_size(path, ec) == 0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "DXF file is empty or not a file: ", path.string());
  }
  if (const std::optional<std::string> bad = FirstNonFiniteReal(path)) {
    return MakeError(ErrorCode::kInvalidArgument, "DXF ", path.string(), ", ", *bad,
                     ": coordinates, sizes and angles must be finite numbers");
  }
  DxfContent content;
  Collector collector(content);
  try {
    DL_Dxf dxf;
    if (!dxf.in(path.string(), &collector)) {
      return MakeError(ErrorCode::kInvalidArgument, "dxflib cannot open or parse ", path.string());
    }
    collector.Finish();
  } catch (const std::exception& e) {
    return MakeError(ErrorCode::kInvalidArgument, "dxflib failed on ", path.string(), ": ",
                     e.what());
  }
  Expander expander{.blocks = collector.blocks, .limits = limits, .out = content};
  expander.Expand(collector.model, Mat{}, "", 0);
  if (expander.exhausted) {
    return MakeError(ErrorCode::kResourceExhausted, path.string(),
                     ": block expansion produced more than ", limits.max_points,
                     " points (max_points); a runaway INSERT array?");
  }
  for (const DxfPath& p : content.paths) content.layers.try_emplace(p.layer);
  for (const DxfText& t : content.texts) content.layers.try_emplace(t.layer);
  if (content.paths.empty() && content.texts.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, path.string(),
                     ": no drawable entities in model space (is it a DXF drawing?)");
  }  // After the empty-content check: a file with no drawing in it is not a cut drawing.
  if (!EndsWithEofRecord(path)) {
    return MakeError(ErrorCode::kDataLoss, "DXF ", path.string(), " (",
                     std::filesystem::file_size(path, ec), " bytes, ", content.paths.size(),
                     " paths read) ends without its final '0 / EOF' record: the file is cut "
                     "short (a partial copy or download?); copy or export it again");
  }

  return content;
}

}  // namespace reasonnavi::preprocess::internal
