// reasonnavi/preprocess/room_merge.hpp
//
// Room merging on a site model (a review edit): one room absorbs another. The label raster is
// relabelled, the area adds up, nodes move, and the room adjacency is folded. The site bundle
// stores the result (cache::ReviewEdits::MergeRooms); this is the geometry.
//
// Example:
//   RN_ASSIGN_OR_RETURN(SiteMap site, bundle.GetMap(map));
//   RN_ASSIGN_OR_RETURN(SiteMap merged, MergeRooms(site, RoomId{1}, RoomId{2}));
//   RN_ASSIGN_OR_RETURN(int moved, ReviewEdits(bundle).MergeRooms(map, RoomId{1}, RoomId{2},
//                                                                 merged));
#pragma once

#include <optional>

#include "reasonnavi/core/geometry.hpp"
#include "reasonnavi/core/ids.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/site.hpp"

namespace reasonnavi::preprocess {

// `site` with room `merged` merged into `keep`. Label cells of `merged` carry `keep`'s label;
// nodes of `merged` move to `keep`; `keep`'s area is the sum of both; `merged` stays in the
// room list (RoomIds stay dense) with area 0 and empty name and type. Adjacency pairs through
// `merged` are folded into `keep` in first-seen order (shared lengths summed, doors joined);
// the keep-merged pair is dropped. `union_polygon`, if given, becomes `keep`'s polygon and
// `merged`'s polygon is cleared; otherwise polygons are unchanged. Renders are not redrawn.
// Linear in the raster size plus the adjacency; deterministic.
// Errors: kInvalidArgument (the same room twice, a room out of range).
Result<SiteMap> MergeRooms(const SiteMap& site, RoomId keep, RoomId merged,
                           const std::optional<PolygonWithHoles2>& union_polygon = std::nullopt);

}  // namespace reasonnavi::preprocess
