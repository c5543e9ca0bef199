// What the kernels need to know of an element kind and its facets (the faces two elements share,
// where cracks open): counts and the local numbering, so that facet, splitting and gather loops
// are written once for triangles (edges) now and tetrahedra (triangular facets) next.
#pragma once

#include <array>

namespace fdem::solver {

// Constant-strain triangle; its facets are edges. Facet f lies opposite local node f, and its
// nodes run in the element's counter-clockwise order, so the element lies to the left of each.
struct TriangleTraits {
  static constexpr int kDim = 2;
  static constexpr int kNodes = 3;
  static constexpr int kFacets = 3;
  static constexpr int kFacetNodes = 2;
  static constexpr std::array<std::array<int, kFacetNodes>, kFacets> kFacetLocalNodes = {
      {{1, 2}, {2, 0}, {0, 1}}};
};

// Four-node tetrahedron; its facets are triangles. Facet f lies opposite local node f, its nodes
// ordered so that their normal (right-hand rule) points out of a positively oriented element.
struct TetrahedronTraits {
  static constexpr int kDim = 3;
  static constexpr int kNodes = 4;
  static constexpr int kFacets = 4;
  static constexpr int kFacetNodes = 3;
  static constexpr std::array<std::array<int, kFacetNodes>, kFacets> kFacetLocalNodes = {
      {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}}};
};

// Whether local node `node` is one of facet `facet`'s nodes.
template <class Traits>
constexpr bool facetHasNode(int facet, int node) {
  for (int k : Traits::kFacetLocalNodes[facet])
    if (k == node) return true;
  return false;
}

}  // namespace fdem::solver
