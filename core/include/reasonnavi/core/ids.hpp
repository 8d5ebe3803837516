// reasonnavi/core/ids.hpp
//
// Typed integer ids: a RoomId cannot pass as a NodeId. Ids are dense indices into the vectors
// that hold the things they name, unless a type's comment says otherwise.
//
// Example:
//   RoomId kitchen{3};
//   rooms[kitchen.value].name = "kitchen";
#pragma once

#include <compare>
#include <cstdint>
#include <functional>

namespace reasonnavi {

template <typename Tag>
struct TypedId {
  std::int64_t value = -1;  // -1: unset.

  constexpr bool valid() const { return value >= 0; }
  auto operator<=>(const TypedId&) const = default;
};

struct MapTag {};
struct RoomTag {};
struct NodeTag {};
struct GoalTag {};
struct ObjectTag {};

using MapId = TypedId<MapTag>;        // A floor of a site bundle (row id in the bundle).
using RoomId = TypedId<RoomTag>;      // Dense 0..K-1 within one map; shown to people as K+1.
using NodeId = TypedId<NodeTag>;      // Dense 0..N-1 within one map; shown to people as N+1.
using GoalId = TypedId<GoalTag>;      // Row id of a goal in a bundle.
using ObjectId = TypedId<ObjectTag>;  // Dense index of an object in a scene.

}  // namespace reasonnavi

template <typename Tag>
struct std::hash<reasonnavi::TypedId<Tag>> {
  std::size_t operator()(const reasonnavi::TypedId<Tag>& id) const noexcept {
    return std::hash<std::int64_t>{}(id.value);
  }
};
