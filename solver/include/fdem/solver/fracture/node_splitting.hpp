// Node splitting for the fracture zones: every element there gets its own copies of its nodes
// and every edge it shares gets a 4-node joint (PHYSICS.md section 4); elsewhere the mesh stays
// continuous, and the seam's joints tie the zone to it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace fdem::solver {

struct SplitTopology {
  std::vector<std::int32_t> cell_nodes;     // 3 per cell, in the new node numbering
  std::vector<std::int32_t> original_node;  // per new node: the mesh node it copies
  std::vector<std::int32_t> joint_nodes;    // 4 per joint: A's edge (0, 1), B's copies (3, 2)
  std::vector<std::int32_t> joint_cells;    // 2 per joint: A (the lower cell index), B
};

// Splits the triangles flagged in `fracture` (1 per cell) off their neighbours. New nodes follow
// the mesh's node order (a node's continuum copy first, then one copy per fracturing cell in cell
// order), and joints the order of their edges' lowest node pair, so the result is deterministic.
// An edge gets a joint when it is shared by two cells of which at least one fractures.
SplitTopology splitFractureZones(std::size_t node_count, std::span<const std::int32_t> cell_nodes,
                                 std::span<const std::uint8_t> fracture);

}  // namespace fdem::solver
