// reasonnavi/preprocess/node_sampling.hpp
//
// Poisson-disk navigation nodes (docs/design.md §3.2). The walkable mask (free cells; occupied and
// unknown are never walkable) is eroded by the wall padding with an exact Euclidean disk, split
// into 8-connected components, and Bridson's algorithm (Bridson 2007, "Fast Poisson disk
// sampling in arbitrary dimensions": annulus r..2r, k attempts per active sample, background
// grid of cell r/sqrt(2)) runs independently in each component. Candidates are accepted only
// on walkable cells of their own component, so every node lies in padded free space and no two
// nodes are closer than the radius, across components too (each component's grid is shared).
//
// Room assignment: a node takes the room of the label at its cell; a node whose cell has no
// room label (it can happen where segmentation left a gap) takes the room of the nearest
// labelled cell within `wall_padding_m + radius_m`, else its room stays unset.
//
// Numbering: NodeId is dense 0..N-1 over the map, ordered by room, then top-to-bottom,
// left-to-right (rows of `radius_m` height, like reading text); NavNode.number is 1..n within
// its room in that order (the MLLM reads "node X" on one room's crop); nodes without room are
// last and numbered 1..m among themselves.
//
// Example:
//   RN_ASSIGN_OR_RETURN(std::vector<NavNode> nodes, SampleNodes(grid, segmentation.labels));
#pragma once

#include <cstdint>
#include <vector>

#include "reasonnavi/core/grid.hpp"
#include "reasonnavi/core/result.hpp"
#include "reasonnavi/core/site.hpp"

namespace reasonnavi::preprocess {

struct NodeSamplingConfig {
  double radius_m = 0.5;          // Minimum spacing between nodes (Bridson's r) [m].
  int attempts = 30;              // Bridson's k: candidates per active sample.
  double wall_padding_m = 0.25;   // Walkable space is eroded by this distance [m].
  std::uint64_t random_seed = 1;  // Fixed seed: same input, same nodes, on every run.
};

// Errors: kInvalidArgument naming the field (radius_m in [0.01, 100], attempts in 1..1000,
// wall_padding_m in [0, 10]; NaN and infinities fail).
Status Validate(const NodeSamplingConfig& config);

// The walkable mask after erosion by `wall_padding_m` (1 = a node may stand here), grid-sized.
// A cell is walkable when it is free and no non-free cell or map border lies within the
// padding (centre-to-centre distance < padding + res/2, i.e. the robot disk stays clear).
// Errors: kInvalidArgument (bad grid or config).
Result<BinaryMask> ErodedWalkableMask(const OccupancyGrid& grid, double wall_padding_m);

// Deterministic for a given grid, labels and config. O(N * k) after the O(cells) erosion.
// `rooms` must be grid-sized (0 = no room, k + 1 = room k) or empty (then no rooms are set).
// Errors: kInvalidArgument (bad config, invalid grid, label image size differs from the grid,
//         radius_m below one grid cell);
//         kFailedPrecondition (no walkable cell left after the wall padding).
Result<std::vector<NavNode>> SampleNodes(const OccupancyGrid& grid, const LabelImage& rooms,
                                         const NodeSamplingConfig& config = {});

// The nodes of SampleNodes(grid, any labels, config) with rooms, ids and numbers recomputed for
// the labels `rooms`: node positions do not depend on the labels, so this is what SampleNodes
// (grid, rooms, config) returns, without sampling again (e.g. after rooms were merged).
// Positions are kept exactly. O(N log N).
// Errors: kInvalidArgument (bad config, invalid grid, label image size differs from the grid,
//         a node outside the grid).
Result<std::vector<NavNode>> AssignNodeRooms(const std::vector<NavNode>& nodes,
                                             const OccupancyGrid& grid, const LabelImage& rooms,
                                             const NodeSamplingConfig& config = {});

}  // namespace reasonnavi::preprocess
