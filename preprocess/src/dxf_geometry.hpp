// dxf_geometry.hpp (private): classified DXF geometry in world metres, and its PNG render.
#pragma once

#include <vector>

#include "dxf_layers.hpp"
#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/image.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/site.hpp"

namespace reasonnavi::preprocess::internal {

struct PlanPath {
  LayerClass cls = LayerClass::kOther;
  std::vector<Point2> points;  // World [m].
  bool closed = false;
  bool filled = false;  // A closed, thin wall outline: drawn solid.
};

struct PlanRender {
  EncodedImage png;
  Affine2 pixel_to_world;
};

// Renders the plan over the grid's world bounds: white inside, light grey outside (unknown
// cells), walls black, windows dark blue, doors grey, furniture and stairs light grey, other
// layers faint, and labels as text centred on their positions.
// Errors: kInvalidArgument (long_side_px < 64), kInternal (OpenCV failure).
Result<PlanRender> RenderPlan(const std::vector<PlanPath>& paths,
                              const std::vector<TextLabel>& labels, const OccupancyGrid& grid,
                              int long_side_px, double wall_thickness_m);

}  // namespace reasonnavi::preprocess::internal
