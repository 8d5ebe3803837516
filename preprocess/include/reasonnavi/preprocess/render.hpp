// reasonnavi/preprocess/render.hpp
//
// The images an MLLM sees (docs/design.md §3.2): the whole map with white room
// boundaries and room numbers (kRoomsOverview), and for each room a plain crop (kRoomCrop) and
// the same crop with numbered nodes (kRoomNodes). Every render stores its pixel-to-world
// transform. Sizes follow docs/reference/mllm_apis.md §6: about 1024 px on the long side, never
// above 1568 px.
//
// Approach: a layout step (pure geometry, no drawing) decides image size, scale, marker and
// label boxes; the drawing step (OpenCV, private) paints exactly that layout. Labels are
// Hershey-simplex text whose cap height is at least `min_glyph_px`, on an opaque box with a
// dark outline. Each label tries several positions around its anchor (right, above, left,
// below, diagonals, then farther rings with a leader line) and takes the first one that
// overlaps no placed label, no node marker and stays inside the image. A crop whose nodes are
// too dense for all labels is enlarged up to `max_long_side_px`; node labels are then placed
// one per coarse cell first (so the numbered nodes cover the whole room) with short leaders
// only, and nodes whose label still cannot be placed are drawn as small grey unnumbered dots
// (listed in RenderLayout::unlabelled): in a very large room the MLLM chooses among the
// numbered subset.
//
// PNGs: RGB, except that a crop (kRoomCrop) of a grey plan (scans, ROS and IPA maps, the grid)
// is stored as 8-bit grey: the same pixel values in a third of the bytes. Rooms are drawn and
// encoded on `RenderConfig::threads` threads; the output does not depend on their number.
//
// Example:
//   RN_ASSIGN_OR_RETURN(std::vector<Render> renders, RenderForMllm(site));
//   RN_ASSIGN_OR_RETURN(EncodedImage png, MarkCandidate(renders[2], {3.5, 1.0},
//   MarkerColor::kBlue));
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/ids.hpp"
#include "reasonnavi/core/image.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/site.hpp"

namespace reasonnavi::preprocess {

struct RenderConfig {
  int overview_long_side_px = 1024;  // Target long side of the whole-map render [px].
  int crop_long_side_px = 1024;      // Target long side of a room crop [px].
  int max_long_side_px = 1568;       // Hard limit for every render [px].
  int min_glyph_px = 14;             // Minimum cap height of label text [px].
  double crop_margin_m = 0.5;        // Context kept around a room's bounding box [m].
  // Threads drawing and encoding renders (the caller's included); 0 = one per hardware
  // thread. Renders are byte-identical for every value.
  int threads = 0;
};

inline constexpr int kMaxRenderThreads = 256;

// Errors: kInvalidArgument naming the field (sizes in 64..4096, overview/crop <= max,
// min_glyph_px in 8..64, crop_margin_m >= 0 and finite, threads in 0..kMaxRenderThreads).
Status Validate(const RenderConfig& config);

// Axis-aligned box in pixel coordinates (u = column, v = row), half-open [u0, u1) x [v0, v1).
struct PixelBox {
  double u0 = 0.0, v0 = 0.0, u1 = 0.0, v1 = 0.0;

  bool Intersects(const PixelBox& other) const {
    return u0 < other.u1 && other.u0 < u1 && v0 < other.v1 && other.v0 < v1;
  }
  bool operator==(const PixelBox&) const = default;
};

struct LabelLayout {
  std::string text;     // "3" for room 3 or node 3.
  Point2 anchor_px;     // What it names (room label point, node centre) [px].
  PixelBox box;         // The opaque label box, text inside [px].
  bool leader = false;  // A line joins box and anchor (box placed away from the anchor).
};

struct RenderLayout {
  RenderKind kind = RenderKind::kRoomsOverview;
  RoomId room;                      // Unset for the overview.
  int width = 0;                    // [px]
  int height = 0;                   // [px]
  Affine2 pixel_to_world;           // (u, v) -> world [m].
  double font_scale = 1.0;          // OpenCV Hershey simplex scale used for labels.
  int cap_height_px = 0;            // Measured height of a digit at that scale [px].
  double marker_radius_px = 0.0;    // Node marker radius [px] (kRoomNodes).
  std::vector<Point2> markers_px;   // Centres of all the room's nodes, in node order [px].
  std::vector<LabelLayout> labels;  // Room numbers (overview) or node numbers (kRoomNodes).
  std::vector<int> unlabelled;      // Node numbers drawn as small grey dots (no room for a
                                    // label); rooms (overview) left without a number.
};

// Height of a digit glyph (cap height) drawn at `font_scale` [px], measured by OpenCV once per
// scale (memoised). Thread-safe.
int CapHeightPx(double font_scale);
// The smallest font scale whose digit cap height is at least `px`. Thread-safe.
double FontScaleForCapHeight(int px);

// Layout of one render without drawing it (used by RenderForMllm and by tests).
// `room` is ignored for kRoomsOverview. Errors: kInvalidArgument (bad config, room not in
// site.rooms, empty grid); kFailedPrecondition (room has an empty polygon).
Result<RenderLayout> LayoutRender(const SiteMap& site, RenderKind kind, RoomId room,
                                  const RenderConfig& config = {});

// One kRoomsOverview, then for each room in order a kRoomCrop and a kRoomNodes render (PNG,
// RGB or grey, see above). Uses site.plan (plan_png + plan_pixel_to_world; the grid when
// plan_png is empty), site.rooms, site.room_labels and site.nodes. Deterministic: the same
// bytes for any thread count. Time and memory: linear in the rendered pixels (about 1 Mpx per
// render); besides the renders' PNGs, the base picture (plan size) and a few render-sized
// buffers per thread.
// Errors: kInvalidArgument (bad config, invalid grid, plan_png undecodable);
//         kFailedPrecondition (a room with neither polygon nor cells); kInternal (OpenCV
//         failure); kResourceExhausted (out of memory). With several failures, the one of the
//         first render in order.
Result<std::vector<Render>> RenderForMllm(const SiteMap& site, const RenderConfig& config = {});

// Called after each finished render with (renders done, total renders): `done` runs 1..total
// in steps of one. Calls come from the worker threads, one at a time (serialised by
// RenderForMllm); they should be quick (e.g. Progress::Advance).
using RenderProgress = std::function<void(std::size_t done, std::size_t total)>;

// RenderForMllm, reporting each finished render to `progress` (may be empty). Same output.
Result<std::vector<Render>> RenderForMllm(const SiteMap& site, const RenderConfig& config,
                                          const RenderProgress& progress);

enum class MarkerColor { kBlue, kRed };

// A copy of `crop` with a thick circle (about 0.3 m radius, at least 12 px) in pure blue or red
// with a white outline at `world`, for the ensemble discriminator (docs/design.md §3.4).
// Errors: kInvalidArgument (png undecodable, `world` outside the image).
Result<EncodedImage> MarkCandidate(const Render& crop, Point2 world, MarkerColor color);

}  // namespace reasonnavi::preprocess
