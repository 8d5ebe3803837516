// nav2_grid.hpp (private): free-space queries on a site's grid shared by the Nav2 exports
// (nav2_export.cpp, nav2_route_graph.cpp). A cell is "usable" when it is free and its room label
// is one of the allowed labels (RoomId + 1); its clearance is the distance from its centre to
// the nearest unusable cell [m].
#pragma once

#include <optional>
#include <vector>

#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/site.hpp"

namespace reasonnavi::preprocess::internal {

class FreeSpace {
 public:
  // `site` must outlive this object.
  FreeSpace(const SiteMap& site, std::vector<int> labels);

  bool Usable(Cell cell) const;
  double Clearance(Cell cell) const;  // [m]; 0 for an unusable cell.
  // Every cell the straight segment crosses is usable and has at least `min_clearance_m`.
  bool Clear(Point2 a, Point2 b, double min_clearance_m = 0.0) const;
  // The usable cell nearest to `p` (Euclidean between cell centres) within `radius_m`, or
  // nullopt; `p`'s own cell when it is usable.
  std::optional<Cell> Nearest(Point2 p, double radius_m) const;
  // An 8-connected path of usable cells from `from` to `to` (both included), empty if none.
  // Cheapest by length, with steps through cells of less than `wanted_clearance_m` made dearer,
  // so the path keeps away from walls where the room allows.
  std::vector<Cell> Path(Cell from, Cell to, double wanted_clearance_m) const;

 private:
  const SiteMap& site_;
  std::vector<float> clearance_m_;  // Per cell, row-major; 0 where unusable.
};

}  // namespace reasonnavi::preprocess::internal
