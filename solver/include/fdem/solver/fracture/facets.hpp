// On-demand (extrinsic) fracture's topology (PHYSICS.md section 4b): the facets two elements
// share, and the node duplication that opens a conforming mesh where facets crack.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "fdem/solver/kernels/element_traits.hpp"
#include "fdem/solver/state.hpp"

namespace fdem::solver {

// Interior facets (shared by exactly two elements) as structure-of-arrays, ordered by
// (element_a, local_a). A local facet f of an element lies opposite its local node f
// (element_traits.hpp); n = count() facets, n_elements elements of kFacets facets each.
struct FacetTopology {
  std::vector<std::int32_t> element_a;  // the lower element index of the two [n]
  std::vector<std::int32_t> element_b;  // the higher one [n]
  std::vector<std::uint8_t> local_a;    // the facet's local index in element_a, 0..kFacets-1 [n]
  std::vector<std::uint8_t> local_b;    // the facet's local index in element_b, 0..kFacets-1 [n]
  // Interior facet index of local facet f of element e at [kFacets * e + f], -1 where that facet
  // lies on the mesh boundary [kFacets * n_elements].
  std::vector<std::int32_t> of_element;

  std::size_t count() const { return element_a.size(); }
};

// Facets of a mesh given by Traits::kNodes vertex ids (0..vertex_count-1) per element. Cost
// O(elements + vertex_count) plus sorts of the few facets that start at each vertex. Throws
// std::invalid_argument for a size that is not a multiple of kNodes, a vertex id out of range, an
// element that names a vertex twice, or a facet shared by more than two elements (a non-manifold
// mesh; the message names the elements).
template <class Traits>
FacetTopology buildFacets(std::size_t vertex_count, std::span<const std::int32_t> element_vertices);

// Opens a conforming mesh along cut facets: where the elements around a mesh vertex (its fan)
// fall into separate groups once the cut facets separate them, each further group gets its own
// copy of the node. Groups are the connected parts of the fan over the facets that contain the
// vertex and are not cut. Cuts are irreversible; a vertex whose fan stays connected (a crack tip)
// keeps its single node. Fans at the mesh boundary (open fans) are split the same way. A vertex
// whose fan is already disconnected in the mesh (a pinch, which a manifold mesh has none of) is
// split at the first cut that reaches it.
//
// It reads the caller's facets and the fans of the mesh vertices (vertex -> kNodes * element +
// local node, ascending by element: buildNodeIncidence of the initial connectivity), which must
// outlive it unchanged (their buffers: moving the vectors that hold them is fine); the current
// node ids live in the caller's element_nodes, which only cut() may change, and each node's mesh
// vertex in the caller's node_vertex.
template <class Traits>
class CrackSplitter {
 public:
  // `element_vertices`: the connectivity buildFacets saw (Traits::kNodes mesh vertex ids per
  // element), also the initial element_nodes (node i = mesh vertex i); `fans` its incidence.
  // Throws std::invalid_argument where the connectivity is invalid or the facets' or fans' sizes
  // do not fit it.
  CrackSplitter(const FacetTopology& facets, const NodeIncidence& fans,
                std::span<const std::int32_t> element_vertices, std::size_t vertex_count);

  // Marks `facets` (interior facet indices, any order, repeats allowed) cut; cutting one already
  // cut does nothing. Then, at every mesh vertex of the newly cut facets, in increasing vertex id:
  // each current node there whose elements now fall into several groups stays with the group of
  // the lowest element index, and each further group, in the order of its lowest element index,
  // gets node id node_count (which is then incremented); element_nodes (Traits::kNodes current
  // node ids per element) is rewritten for that group's elements. Appends the node each new node
  // copies to new_node_source (one per new node, in order: the caller copies its position,
  // velocity, constraints and body), and the nodes whose element sets changed (the copied nodes
  // and the new ones) to touched_nodes, sorted and without duplicates within what one call
  // appends (the caller re-lumps their mass, lumpedNodeMass). The result does not depend on the
  // order of `facets`. Cost proportional to the fans of the new facets' vertices; no allocation
  // beyond the output vectors' growth and scratch that grows to the largest call's facet count.
  // Throws std::out_of_range for a facet index out of range and std::invalid_argument for an
  // element_nodes of the wrong size (both before changing anything), std::logic_error where
  // element_nodes was changed outside cut() so that a group's elements disagree on their node, or
  // the facets are not this mesh's.
  // node_vertex: the mesh vertex of each of the node_count current nodes.
  void cut(std::span<const std::int32_t> facets, std::span<std::int32_t> element_nodes,
           std::span<const std::int32_t> node_vertex, std::size_t& node_count,
           std::vector<std::int32_t>& new_node_source, std::vector<std::int32_t>& touched_nodes);

  bool isCut(std::size_t facet) const { return cut_[facet] != 0; }
  // What a later cut() reads (checkpoint.hpp): the facets cut so far. The views are the
  // caller's; the rest is scratch that every cut() fills before reading.
  template <class Archive>
  void serializeState(Archive& ar) {
    ar.check(cut_.size(), "the mesh's interior facets");
    ar.io(cut_, cut_count_);
  }
  std::size_t cutCount() const { return cut_count_; }
  // Bytes held (capacities; not the caller's facets and fans), for the memory-per-element figure.
  std::size_t memoryBytes() const {
    std::size_t b = 0;
    for (const auto* v :
         {&vertices_, &group_parent_, &group_old_node_, &group_new_node_, &kept_nodes_})
      b += v->capacity() * sizeof(std::int32_t);
    return b + cut_.capacity();
  }

 private:
  void splitAt(std::int32_t vertex, std::span<std::int32_t> element_nodes, std::size_t& node_count,
               std::vector<std::int32_t>& new_node_source,
               std::vector<std::int32_t>& touched_nodes);
  std::int32_t findGroup(std::int32_t fan_index);

  // Views of the caller's facets and fans.
  std::span<const std::int32_t> element_a_, element_b_, of_element_;
  std::span<const std::uint8_t> local_a_;
  std::span<const std::int32_t> fan_offsets_, fan_entries_;
  std::size_t element_node_count_ = 0;  // kNodes * n_elements
  std::vector<std::uint8_t> cut_;       // 1 where a facet is cut [n_facets]
  std::size_t cut_count_ = 0;
  // Scratch reused by every cut(): vertices to visit, and per fan index (sized to the largest
  // fan) the union-find parent, the group's node before and after the split.
  std::vector<std::int32_t> vertices_;
  std::vector<std::int32_t> group_parent_;
  std::vector<std::int32_t> group_old_node_;
  std::vector<std::int32_t> group_new_node_;
  std::vector<std::int32_t> kept_nodes_;  // nodes already kept by a group at the current vertex
};

// Lumped mass of the listed nodes, recomputed from scratch: node_mass[i] = the sum of
// element_mass[e] / Traits::kNodes (element_mass: rho A0 depth in 2D, rho V0 in 3D) over the
// elements incident to node i, in ascending element order. The incidence is the caller's node ->
// (element, local node) CSR for the current element_nodes (NodeIncidence, buildNodeIncidence with
// Traits::kNodes nodes per element; entries kNodes * element + local node), which the solver
// updates after a cut for its gathers anyway (updateNodeIncidence); so the cost is the listed
// nodes' incidence only.
// Since each element's share goes to exactly one node per corner, the total mass is conserved to
// round-off. Throws std::out_of_range for a node outside the incidence or node_mass, or an
// incident element outside element_mass.
template <class Traits>
void lumpedNodeMass(std::span<const std::int32_t> incidence_offsets,
                    std::span<const std::int32_t> incidence_entries,
                    std::span<const double> element_mass, std::span<const std::int32_t> nodes,
                    std::span<double> node_mass);

extern template FacetTopology buildFacets<TriangleTraits>(std::size_t,
                                                          std::span<const std::int32_t>);
extern template FacetTopology buildFacets<TetrahedronTraits>(std::size_t,
                                                             std::span<const std::int32_t>);
extern template class CrackSplitter<TriangleTraits>;
extern template class CrackSplitter<TetrahedronTraits>;
extern template void lumpedNodeMass<TriangleTraits>(std::span<const std::int32_t>,
                                                    std::span<const std::int32_t>,
                                                    std::span<const double>,
                                                    std::span<const std::int32_t>,
                                                    std::span<double>);
extern template void lumpedNodeMass<TetrahedronTraits>(std::span<const std::int32_t>,
                                                       std::span<const std::int32_t>,
                                                       std::span<const double>,
                                                       std::span<const std::int32_t>,
                                                       std::span<double>);

}  // namespace fdem::solver
