// Node splitting: new node copies per fracturing triangle and the joints on their shared edges.
#include "fdem/solver/fracture/node_splitting.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace fdem::solver {

SplitTopology splitFractureZones(std::size_t node_count, std::span<const std::int32_t> cell_nodes,
                                 std::span<const std::uint8_t> fracture) {
  const std::size_t cells = cell_nodes.size() / 3;
  if (fracture.size() != cells)
    throw std::invalid_argument("splitFractureZones: one fracture flag per cell expected");
  // Node -> (cell, corner) incidences, ascending by cell.
  std::vector<std::int32_t> offset(node_count + 1, 0);
  for (std::int32_t n : cell_nodes) ++offset[static_cast<std::size_t>(n) + 1];
  for (std::size_t i = 0; i < node_count; ++i) offset[i + 1] += offset[i];
  std::vector<std::int32_t> incidence(cell_nodes.size());
  {
    std::vector<std::int32_t> cursor(offset.begin(), offset.end() - 1);
    for (std::size_t k = 0; k < cell_nodes.size(); ++k)
      incidence[static_cast<std::size_t>(cursor[static_cast<std::size_t>(cell_nodes[k])]++)] =
          static_cast<std::int32_t>(k);
  }

  SplitTopology t;
  t.cell_nodes.resize(cell_nodes.size());
  t.original_node.reserve(node_count);
  for (std::size_t n = 0; n < node_count; ++n) {
    std::int32_t continuum = -1;
    for (std::int32_t q = offset[n]; q < offset[n + 1]; ++q) {
      const std::int32_t slot = incidence[static_cast<std::size_t>(q)];
      std::int32_t& target = t.cell_nodes[static_cast<std::size_t>(slot)];
      if (fracture[static_cast<std::size_t>(slot / 3)]) {
        target = static_cast<std::int32_t>(t.original_node.size());
        t.original_node.push_back(static_cast<std::int32_t>(n));
      } else {
        if (continuum < 0) {
          continuum = static_cast<std::int32_t>(t.original_node.size());
          t.original_node.push_back(static_cast<std::int32_t>(n));
        }
        target = continuum;
      }
    }
  }

  // Edges by their (lower, higher) mesh nodes; an edge of two cells with a fracturing one is a
  // joint.
  struct Edge {
    std::uint64_t key;
    std::int32_t slot;  // 3 * cell + the corner the edge starts from (counter-clockwise)
  };
  std::vector<Edge> edges;
  for (std::size_t c = 0; c < cells; ++c) {
    for (int k = 0; k < 3; ++k) {
      auto a = static_cast<std::uint32_t>(cell_nodes[3 * c + static_cast<std::size_t>(k)]);
      auto b =
          static_cast<std::uint32_t>(cell_nodes[3 * c + static_cast<std::size_t>((k + 1) % 3)]);
      if (!fracture[c]) continue;
      if (a > b) std::swap(a, b);
      edges.push_back(
          {(static_cast<std::uint64_t>(a) << 32) | b, static_cast<std::int32_t>(3 * c) + k});
    }
  }
  // A fracturing cell's neighbour outside the zone: its edge must be listed too.
  {
    std::vector<std::uint64_t> zone_keys;
    zone_keys.reserve(edges.size());
    for (const Edge& e : edges) zone_keys.push_back(e.key);
    std::sort(zone_keys.begin(), zone_keys.end());
    for (std::size_t c = 0; c < cells; ++c) {
      if (fracture[c]) continue;
      for (int k = 0; k < 3; ++k) {
        auto a = static_cast<std::uint32_t>(cell_nodes[3 * c + static_cast<std::size_t>(k)]);
        auto b =
            static_cast<std::uint32_t>(cell_nodes[3 * c + static_cast<std::size_t>((k + 1) % 3)]);
        if (a > b) std::swap(a, b);
        const std::uint64_t key = (static_cast<std::uint64_t>(a) << 32) | b;
        if (std::binary_search(zone_keys.begin(), zone_keys.end(), key))
          edges.push_back({key, static_cast<std::int32_t>(3 * c) + k});
      }
    }
  }
  std::sort(edges.begin(), edges.end(), [](const Edge& l, const Edge& r) {
    return l.key != r.key ? l.key < r.key : l.slot < r.slot;
  });
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    if (j - i > 2)
      throw std::invalid_argument("splitFractureZones: an edge is shared by " +
                                  std::to_string(j - i) + " cells (a non-manifold mesh)");
    if (j - i == 2) {
      const std::int32_t sa = edges[i].slot, sb = edges[i + 1].slot;
      const std::int32_t ca = sa / 3, ka = sa % 3, cb = sb / 3;
      const std::size_t a_start = static_cast<std::size_t>(3 * ca + ka);
      const std::size_t a_end = static_cast<std::size_t>(3 * ca + (ka + 1) % 3);
      const std::int32_t orig_a = cell_nodes[a_start];
      std::int32_t b_of_a = -1, b_of_b = -1;
      for (int k = 0; k < 3; ++k) {
        const std::size_t s = static_cast<std::size_t>(3 * cb + k);
        if (cell_nodes[s] == orig_a)
          b_of_a = t.cell_nodes[s];
        else if (cell_nodes[s] == cell_nodes[a_end])
          b_of_b = t.cell_nodes[s];
      }
      t.joint_nodes.insert(t.joint_nodes.end(),
                           {t.cell_nodes[a_start], t.cell_nodes[a_end], b_of_b, b_of_a});
      t.joint_cells.insert(t.joint_cells.end(), {ca, cb});
    }
    i = j;
  }
  return t;
}

}  // namespace fdem::solver
