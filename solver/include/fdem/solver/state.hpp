// The solver's state as structure-of-arrays: nodes and elements (triangles now, tetrahedra
// later), each array with its dimensions, units and default. Kernels read and write these
// through spans; nothing here allocates during a step.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace fdem::solver {

// Resizes an array that grows during a run (nodes as cracks split them, joints as facets open) to
// n, with an eighth to spare when it must reallocate: std::vector's own growth doubles, so such an
// array would hold up to twice what it uses.
template <class T>
void resizeGrowing(std::vector<T>& v, std::size_t n, const T& value = T{}) {
  if (n > v.capacity()) v.reserve(n + n / 8 + 64);
  v.resize(n, value);
}

// Vectors of `dim` components are interleaved per node: x[dim * i + k].
struct NodeState {
  int dim = 2;
  std::vector<double> x0;           // m, reference coordinates [dim * n]
  std::vector<double> x;            // m, current coordinates [dim * n]
  std::vector<double> v;            // m/s, velocity at the last half step t - dt/2 [dim * n]
  std::vector<double> f;            // N (N/m of depth in 2D), total force at time t [dim * n]
  std::vector<double> mass;         // kg (kg/m in 2D), lumped [n]
  std::vector<std::uint8_t> fixed;  // 1 where a dof's velocity is prescribed [dim * n], default 0
  std::vector<double> fixed_velocity;  // m/s, the prescribed value where fixed [dim * n]
  std::vector<std::int32_t> body;      // body index [n]

  std::size_t count() const { return mass.size(); }
  // Every field (checkpoint.hpp): the arrays grow as cracks split nodes.
  template <class Archive>
  void serializeState(Archive& ar) {
    ar.io(dim, x0, x, v, f, mass, fixed, fixed_velocity, body);
  }
};

// Constant-strain triangles. Nodes are counter-clockwise in the reference configuration.
struct ElementState {
  static constexpr int kNodes = 3;
  std::vector<std::int32_t> nodes;     // [3 * n]
  std::vector<std::int32_t> material;  // index into the material table [n]
  std::vector<std::int32_t> body;      // [n]
  std::vector<std::int32_t> ply;       // [n], -1 outside the laminate
  std::vector<double> inv_ref;         // 1/m, inverse of F0 = [X1-X0, X2-X0], row-major [4 * n]
  std::vector<double> area0;           // m^2, reference area [n]
  std::vector<double> stress;          // Pa, Cauchy stress xx, yy, xy, zz at time t [4 * n]
  std::vector<double> strain_energy;   // J (J/m in 2D), hyperelastic energy stored at t [n]
  std::vector<double> nodal_force;     // N, force on each of the 3 nodes, x and y [6 * n]
  // Material history (viscoelastic internal variables): `history_stride` values per slot,
  // default 0 (undeformed, relaxed), and each element's slot (-1: its law keeps none, so a glass
  // element costs no history). Set both with assignHistory.
  int history_stride = 0;
  std::vector<double> history;             // [history_stride * slots]
  std::vector<std::int32_t> history_slot;  // [n]

  std::size_t count() const { return area0.size(); }
  // Every field (checkpoint.hpp), the reference ones too: a few bytes an element, and a split
  // renumbers `nodes`.
  template <class Archive>
  void serializeState(Archive& ar) {
    ar.io(nodes, material, body, ply, inv_ref, area0, stress, strain_energy, nodal_force,
          history_stride, history, history_slot);
  }
  // A zero history of `stride` values for each element e with keeps(e), none for the others.
  template <class Keeps>
  void assignHistory(int stride, Keeps&& keeps) {
    history_stride = stride;
    history_slot.assign(count(), -1);
    std::int32_t slots = 0;
    for (std::size_t e = 0; e < count(); ++e)
      if (stride > 0 && keeps(e)) history_slot[e] = slots++;
    history.assign(static_cast<std::size_t>(stride) * static_cast<std::size_t>(slots), 0.0);
  }
  // The history of element e (history_stride values; empty when it has none).
  std::span<const double> historyOf(std::size_t e) const {
    if (history_slot[e] < 0) return {};
    const auto stride = static_cast<std::size_t>(history_stride);
    return {history.data() + stride * static_cast<std::size_t>(history_slot[e]), stride};
  }
};

// Node -> incident (element, local node) lists in CSR form: per-node gathers of element results
// in a fixed order, so forces do not depend on the number of threads.
struct NodeIncidence {
  std::vector<std::int32_t> offsets;  // [n_nodes + 1]
  std::vector<std::int32_t> entries;  // 3 * element + local node, grouped by node
  template <class Archive>
  void serializeState(Archive& ar) {
    ar.io(offsets, entries);
  }
};

NodeIncidence buildNodeIncidence(std::size_t node_count,
                                 const std::vector<std::int32_t>& element_nodes,
                                 int nodes_per_element);

// Appends one node per entry of `sources` (node ids of the current nodes), each a copy of its
// source: reference and current position, velocity, held dofs and body; its total force starts at
// zero (the last one stays with the source: the node pass books a driven dof's reaction from it,
// once for the node it was). Masses are the caller's to re-lump (lumpedNodeMass). So the copies
// move as their sources do: mass, momentum and kinetic energy are the source's, shared.
void appendNodeCopies(NodeState& nodes, std::span<const std::int32_t> sources);

// The incidence after a split, updated in place from the one before it (old_count nodes): since
// then only the `touched` nodes (ascending) lost elements, and each node old_count + q (q <
// new_node_source.size()) took some of its source's. Leaves what buildNodeIncidence(old_count +
// new_node_source.size(), element_nodes, ...) would, moving the untouched nodes' lists as they
// are: sequential work instead of a counting sort's scattered writes; `moved` is scratch for the
// new nodes' entries. Throws std::invalid_argument where the sizes disagree or a source is not an
// old node (before changing anything).
void updateNodeIncidence(NodeIncidence& incidence, std::span<const std::int32_t> element_nodes,
                         std::span<const std::int32_t> touched,
                         std::span<const std::int32_t> new_node_source,
                         std::vector<std::int32_t>& moved);

}  // namespace fdem::solver
