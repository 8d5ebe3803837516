#include "reasonnavi/preprocess/room_merge.hpp"

#include <algorithm>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

namespace reasonnavi::preprocess {
namespace {

void RelabelCells(LabelImage& labels, RoomId keep, RoomId merged) {
  const auto from = static_cast<std::int32_t>(merged.value + 1);
  const auto to = static_cast<std::int32_t>(keep.value + 1);
  std::replace(labels.data.begin(), labels.data.end(), from, to);
}

// Pairs through `merged` become pairs through `keep`; equal pairs are joined in the order they
// were first seen, and the pair of the two rooms disappears.
std::vector<RoomAdjacency> FoldAdjacency(const std::vector<RoomAdjacency>& adjacency, RoomId keep,
                                         RoomId merged) {
  std::vector<RoomAdjacency> folded;
  std::map<std::pair<std::int64_t, std::int64_t>, std::size_t> index;
  for (const RoomAdjacency& edge : adjacency) {
    RoomId a = edge.a == merged ? keep : edge.a;
    RoomId b = edge.b == merged ? keep : edge.b;
    if (a == b) continue;
    if (b < a) std::swap(a, b);
    auto [it, inserted] = index.try_emplace({a.value, b.value}, folded.size());
    if (inserted) folded.push_back(RoomAdjacency{.a = a, .b = b});
    RoomAdjacency& into = folded[it->second];
    into.shared_boundary_m += edge.shared_boundary_m;
    into.doors.insert(into.doors.end(), edge.doors.begin(), edge.doors.end());
  }
  return folded;
}

}  // namespace

Result<SiteMap> MergeRooms(const SiteMap& site, RoomId keep, RoomId merged,
                           const std::optional<PolygonWithHoles2>& union_polygon) {
  if (keep == merged) {
    return MakeError(ErrorCode::kInvalidArgument, "cannot merge room ", keep.value, " into itself");
  }
  const auto rooms = static_cast<std::int64_t>(site.rooms.size());
  for (RoomId room : {keep, merged}) {
    if (!room.valid() || room.value >= rooms) {
      return MakeError(ErrorCode::kInvalidArgument, "map '", site.name, "' has no room ",
                       room.value, " (rooms 0..", rooms - 1, ")");
    }
  }
  SiteMap out = site;
  RelabelCells(out.room_labels, keep, merged);
  for (NavNode& node : out.nodes) {
    if (node.room == merged) node.room = keep;
  }
  Room& kept = out.rooms[static_cast<std::size_t>(keep.value)];
  Room& absorbed = out.rooms[static_cast<std::size_t>(merged.value)];
  kept.area_m2 += absorbed.area_m2;
  absorbed.area_m2 = 0.0;
  absorbed.name.clear();
  absorbed.type.clear();
  if (union_polygon) {
    kept.polygon = *union_polygon;
    absorbed.polygon = PolygonWithHoles2{};
  }
  out.adjacency = FoldAdjacency(site.adjacency, keep, merged);
  return out;
}

}  // namespace reasonnavi::preprocess
