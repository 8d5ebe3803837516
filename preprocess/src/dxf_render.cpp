// dxf_render.cpp: the clean floor-plan picture of a DXF (see dxf_geometry.hpp).
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "dxf_geometry.hpp"

namespace reasonnavi::preprocess::internal {
namespace {

constexpr int kShift = 4;

// Hershey fonts are ASCII only: transliterate common Latin-1 letters, drop other bytes.
std::string AsciiForRender(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      out += static_cast<char>(c);
      continue;
    }
    if (c == 0xC3 && i + 1 < s.size()) {
      const auto d = static_cast<unsigned char>(s[++i]);
      switch (d) {
        case 0xA4:
          out += "ae";
          break;
        case 0xB6:
          out += "oe";
          break;
        case 0xBC:
          out += "ue";
          break;
        case 0x84:
          out += "Ae";
          break;
        case 0x96:
          out += "Oe";
          break;
        case 0x9C:
          out += "Ue";
          break;
        case 0x9F:
          out += "ss";
          break;
        case 0xA9:
        case 0xA8:
        case 0xAA:
          out += "e";
          break;
        case 0xA0:
        case 0xA1:
        case 0xA2:
          out += "a";
          break;
        case 0x98:
          out += "O";
          break;
        default:
          out += "?";
          break;
      }
      continue;
    }
    if (c == 0xC2 && i + 1 < s.size()) {
      const auto d = static_cast<unsigned char>(s[++i]);
      if (d == 0xB0)
        out += "deg";
      else if (d == 0xB1)
        out += "+/-";
      continue;
    }
    if ((c & 0xC0) == 0xC0) out += "?";  // Lead byte of another character.
  }
  return out;
}

// The render's pixel grid over the map frame: `s` px per metre, v down from the frame's top.
struct PlanView {
  const GridFrame& frame;
  double s = 0.0;    // [px/m]
  double top = 0.0;  // World y of the top edge [m].
  int width = 0;
  int height = 0;

  PlanView(const GridFrame& f, int long_side_px)
      : frame(f),
        s(long_side_px / std::max(f.width_m(), f.height_m())),
        top(f.origin.y + f.height_m()),
        width(std::max(1, static_cast<int>(std::lround(f.width_m() * s)))),
        height(std::max(1, static_cast<int>(std::lround(f.height_m() * s)))) {}

  // Fixed-point (kShift fractional bits) pixel position of a world point.
  cv::Point ToPx(Point2 p) const {
    return cv::Point(
        static_cast<int>(std::lround(((p.x - frame.origin.x) * s - 0.5) * (1 << kShift))),
        static_cast<int>(std::lround(((top - p.y) * s - 0.5) * (1 << kShift))));
  }
};

// A white canvas with the grid's unknown cells shaded grey.
cv::Mat PlanCanvas(const OccupancyGrid& grid, const PlanView& view) {
  const GridFrame& frame = grid.frame;
  cv::Mat canvas(view.height, view.width, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat outside(frame.rows, frame.cols, CV_8UC1);
  for (int r = 0; r < frame.rows; ++r) {
    for (int c = 0; c < frame.cols; ++c) {
      outside.at<std::uint8_t>(r, c) =
          grid.cells[frame.Index({.row = r, .col = c})] == CellState::kUnknown ? 255 : 0;
    }
  }
  cv::Mat outside_big;
  cv::resize(outside, outside_big, canvas.size(), 0, 0, cv::INTER_NEAREST);
  canvas.setTo(cv::Scalar(228, 228, 228), outside_big);
  return canvas;
}

// `canvas` with the paths drawn class by class, walls last (on top).
cv::Mat DrawPaths(cv::Mat canvas, const std::vector<PlanPath>& paths, const PlanView& view,
                  double wall_thickness_m) {
  const int wall_px = std::max(2, static_cast<int>(std::lround(wall_thickness_m * view.s)));
  struct Style {
    LayerClass cls;
    cv::Scalar bgr;
    int thickness;
  };
  const Style styles[] = {
      {LayerClass::kOther, {205, 205, 205}, 1},     {LayerClass::kRoomBoundary, {215, 200, 200}, 1},
      {LayerClass::kFurniture, {150, 150, 150}, 1}, {LayerClass::kStairs, {130, 130, 130}, 1},
      {LayerClass::kDoor, {60, 110, 170}, 1},       {LayerClass::kWindow, {170, 100, 40}, 2},
      {LayerClass::kWall, {0, 0, 0}, wall_px},
  };
  for (const Style& style : styles) {
    for (const PlanPath& p : paths) {
      if (p.cls != style.cls) continue;
      std::vector<cv::Point> pts;
      pts.reserve(p.points.size());
      for (Point2 q : p.points) pts.push_back(view.ToPx(q));
      if (p.filled) {
        cv::fillPoly(canvas, std::vector<std::vector<cv::Point>>{pts}, style.bgr, cv::LINE_AA,
                     kShift);
      }
      cv::polylines(canvas, pts, p.closed, style.bgr, style.thickness, cv::LINE_AA, kShift);
    }
  }
  return canvas;
}

// `canvas` with the plan's text centred on its positions, haloed in white.
cv::Mat DrawLabels(cv::Mat canvas, const std::vector<TextLabel>& labels, const PlanView& view) {
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  for (const TextLabel& label : labels) {
    const std::string text = AsciiForRender(label.text);
    if (text.empty()) continue;
    const double want_px =
        std::clamp(label.height_m > 0 ? label.height_m * view.s : 18.0, 14.0, 40.0);
    int base = 0;
    const cv::Size unit = cv::getTextSize(text, font, 1.0, 1, &base);
    const double scale = want_px / std::max(1, unit.height);
    const int thick = std::max(1, static_cast<int>(std::lround(scale * 1.2)));
    const cv::Size size = cv::getTextSize(text, font, scale, thick, &base);
    const double u = (label.position.x - view.frame.origin.x) * view.s;
    const double v = (view.top - label.position.y) * view.s;
    const cv::Point org(static_cast<int>(std::lround(u - size.width / 2.0)),
                        static_cast<int>(std::lround(v + size.height / 2.0)));
    cv::putText(canvas, text, org, font, scale, cv::Scalar(255, 255, 255), thick + 3, cv::LINE_AA);
    cv::putText(canvas, text, org, font, scale, cv::Scalar(120, 30, 20), thick, cv::LINE_AA);
  }
  return canvas;
}

}  // namespace

Result<PlanRender> RenderPlan(const std::vector<PlanPath>& paths,
                              const std::vector<TextLabel>& labels, const OccupancyGrid& grid,
                              int long_side_px, double wall_thickness_m) {
  if (long_side_px < 64) {
    return MakeError(ErrorCode::kInvalidArgument, "render long side must be >= 64 px, got ",
                     long_side_px);
  }
  const PlanView view(grid.frame, long_side_px);
  try {
    cv::Mat canvas = PlanCanvas(grid, view);
    canvas = DrawPaths(canvas, paths, view, wall_thickness_m);
    canvas = DrawLabels(canvas, labels, view);
    PlanRender out;
    if (!cv::imencode(".png", canvas, out.png)) {
      return MakeError(ErrorCode::kInternal, "OpenCV could not encode the plan render");
    }
    out.pixel_to_world = Affine2{.m00 = 1.0 / view.s,
                                 .m01 = 0.0,
                                 .m02 = grid.frame.origin.x,
                                 .m10 = 0.0,
                                 .m11 = -1.0 / view.s,
                                 .m12 = view.top};
    return out;
  } catch (const cv::Exception& e) {
    return MakeError(ErrorCode::kInternal, "rendering the plan: ", e.what());
  }
}

}  // namespace reasonnavi::preprocess::internal
