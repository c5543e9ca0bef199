// Facets and on-demand node splitting: interior facet counts and order on structured and
// unstructured triangle meshes and on tetrahedra; crack tips that stay closed, cracks that cut a
// mesh in two with mass and momentum kept, a vertex opened all round, idempotence, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "fdem/solver/fracture/facets.hpp"
#include "fdem/solver/kernels/element_traits.hpp"
#include "fdem/solver/state.hpp"

namespace {

using namespace fdem::solver;

struct Mesh {
  int dim = 2;
  std::vector<double> x;  // [dim * vertices]
  std::vector<std::int32_t> elements;
  std::size_t vertexCount() const { return x.size() / static_cast<std::size_t>(dim); }
};

// nx by ny unit squares, each split along its rising diagonal into two counter-clockwise
// triangles; vertex (i, j) is j (nx + 1) + i, elements row by row from the bottom.
Mesh squareGrid(int nx, int ny) {
  Mesh m;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) m.x.insert(m.x.end(), {double(i), double(j)});
  const auto id = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      m.elements.insert(m.elements.end(), {id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.elements.insert(m.elements.end(), {id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

// `spokes` triangles around vertex 0 at irregular angles: an unstructured closed fan whose ring
// vertices all lie on the boundary.
Mesh triangleFan(int spokes) {
  Mesh m;
  m.x = {0.0, 0.0};
  double angle = 0.0;
  for (int k = 0; k < spokes; ++k) {
    m.x.insert(m.x.end(), {std::cos(angle) * (1.0 + 0.1 * k), std::sin(angle) * (1.0 + 0.1 * k)});
    angle += 2.0 * M_PI / spokes * (k % 2 == 0 ? 0.8 : 1.2);
  }
  for (int k = 0; k < spokes; ++k)
    m.elements.insert(m.elements.end(), {0, 1 + k, 1 + (k + 1) % spokes});
  return m;
}

// n^3 unit cubes, each split into 6 tetrahedra around its (0,0,0)-(1,1,1) diagonal (the same
// split in every cube, so faces match); vertex (i, j, k) is (k (n + 1) + j) (n + 1) + i.
Mesh cubeGrid(int n) {
  Mesh m;
  m.dim = 3;
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) m.x.insert(m.x.end(), {double(i), double(j), double(k)});
  const auto id = [&](int i, int j, int k) { return (k * (n + 1) + j) * (n + 1) + i; };
  std::array<int, 3> axes = {0, 1, 2};
  std::vector<std::array<int, 3>> orders;
  do orders.push_back(axes);
  while (std::next_permutation(axes.begin(), axes.end()));
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        for (const auto& order : orders) {
          std::array<int, 3> corner = {i, j, k};
          m.elements.push_back(id(corner[0], corner[1], corner[2]));
          for (int axis : order) {
            ++corner[axis];
            m.elements.push_back(id(corner[0], corner[1], corner[2]));
          }
        }
  return m;
}

template <class Traits>
std::vector<std::int32_t> facetVertices(const Mesh& m, std::int32_t element, int local_facet) {
  std::vector<std::int32_t> v;
  for (int k : Traits::kFacetLocalNodes[local_facet])
    v.push_back(m.elements[Traits::kNodes * element + k]);
  std::sort(v.begin(), v.end());
  return v;
}

template <class Traits>
std::size_t boundarySlots(const FacetTopology& t) {
  return static_cast<std::size_t>(std::count(t.of_element.begin(), t.of_element.end(), -1));
}

// The interior facets whose vertices all satisfy `on`.
template <class Traits, class Predicate>
std::vector<std::int32_t> facetsWhere(const Mesh& m, const FacetTopology& t, Predicate on) {
  std::vector<std::int32_t> chosen;
  for (std::size_t f = 0; f < t.count(); ++f) {
    bool all = true;
    for (std::int32_t v : facetVertices<Traits>(m, t.element_a[f], t.local_a[f]))
      all = all && on(&m.x[static_cast<std::size_t>(m.dim) * v], v);
    if (all) chosen.push_back(static_cast<std::int32_t>(f));
  }
  return chosen;
}

// Elements joined by shared nodes: a label per element, 0.. in order of the lowest element.
std::vector<int> components(const std::vector<std::int32_t>& element_nodes, int nodes_per_element,
                            std::size_t node_count) {
  const std::size_t elements = element_nodes.size() / nodes_per_element;
  std::vector<std::size_t> parent(elements);
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](std::size_t e) {
    while (parent[e] != e) e = parent[e] = parent[parent[e]];
    return e;
  };
  std::vector<std::int64_t> first_element(node_count, -1);
  for (std::size_t s = 0; s < element_nodes.size(); ++s) {
    const std::size_t e = s / nodes_per_element;
    std::int64_t& first = first_element[element_nodes[s]];
    if (first < 0) {
      first = static_cast<std::int64_t>(e);
    } else {
      const std::size_t a = find(static_cast<std::size_t>(first)), b = find(e);
      parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::vector<int> label(elements, -1);
  int next = 0;
  for (std::size_t e = 0; e < elements; ++e) {
    const std::size_t r = find(e);
    if (label[r] < 0) label[r] = next++;
    label[e] = label[r];
  }
  return label;
}

double elementMeasure(const Mesh& m, std::size_t e) {
  if (m.dim == 2) {
    const double* a = &m.x[2 * m.elements[3 * e]];
    const double* b = &m.x[2 * m.elements[3 * e + 1]];
    const double* c = &m.x[2 * m.elements[3 * e + 2]];
    return 0.5 * std::abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
  }
  const double* p[4];
  for (int k = 0; k < 4; ++k) p[k] = &m.x[3 * m.elements[4 * e + k]];
  double u[3], v[3], w[3];
  for (int d = 0; d < 3; ++d) {
    u[d] = p[1][d] - p[0][d];
    v[d] = p[2][d] - p[0][d];
    w[d] = p[3][d] - p[0][d];
  }
  return std::abs(u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
                  u[2] * (v[0] * w[1] - v[1] * w[0])) /
         6.0;
}

// A mesh opened by a CrackSplitter the way the solver will drive it: nodes carry a mesh vertex,
// a velocity and a lumped mass; cut() copies the velocity to new nodes and re-lumps the touched.
template <class Traits>
struct OpenedMesh {
  const Mesh& mesh;
  FacetTopology facets;
  NodeIncidence fans;
  CrackSplitter<Traits> splitter;
  std::vector<std::int32_t> element_nodes;
  std::size_t node_count;
  std::vector<std::int32_t> vertex_of;  // the mesh vertex of each node
  std::vector<double> element_mass;
  std::vector<double> mass;
  std::vector<double> velocity;  // [dim * node_count]
  std::vector<std::int32_t> new_node_source, touched;
  NodeIncidence incidence;  // kept up to date by updateNodeIncidence, as the solver does
  std::vector<std::int32_t> moved;

  explicit OpenedMesh(const Mesh& m)
      : mesh(m),
        facets(buildFacets<Traits>(m.vertexCount(), m.elements)),
        fans(buildNodeIncidence(m.vertexCount(), m.elements, Traits::kNodes)),
        splitter(facets, fans, m.elements, m.vertexCount()),
        element_nodes(m.elements),
        node_count(m.vertexCount()),
        vertex_of(node_count),
        incidence(buildNodeIncidence(node_count, element_nodes, Traits::kNodes)) {
    std::iota(vertex_of.begin(), vertex_of.end(), 0);
    const std::size_t elements = m.elements.size() / Traits::kNodes;
    // Densities that differ per element and are not round numbers, so the sums round.
    for (std::size_t e = 0; e < elements; ++e)
      element_mass.push_back((2500.0 + 37.0 * static_cast<double>(e) / 7.0) * elementMeasure(m, e));
    for (std::size_t v = 0; v < node_count; ++v)
      for (int d = 0; d < m.dim; ++d)
        velocity.push_back(1.0 + 0.3 * (d + 1) * m.x[m.dim * v] +
                           0.7 * m.x[m.dim * v + m.dim - 1] / (d + 1));
    mass.assign(node_count, 0.0);
    std::vector<std::int32_t> all(node_count);
    std::iota(all.begin(), all.end(), 0);
    relump(all);
  }

  void relump(const std::vector<std::int32_t>& nodes) {
    const NodeIncidence full = buildNodeIncidence(node_count, element_nodes, Traits::kNodes);
    lumpedNodeMass<Traits>(full.offsets, full.entries, element_mass, nodes, mass);
  }

  void cut(const std::vector<std::int32_t>& cut_facets) {
    new_node_source.clear();
    touched.clear();
    const std::size_t old_count = node_count;
    splitter.cut(cut_facets, element_nodes, vertex_of, node_count, new_node_source, touched);
    ASSERT_EQ(new_node_source.size(), node_count - old_count);
    for (std::int32_t source : new_node_source) {
      vertex_of.push_back(vertex_of[source]);
      for (int d = 0; d < mesh.dim; ++d) velocity.push_back(velocity[mesh.dim * source + d]);
    }
    mass.resize(node_count, 0.0);
    relump(touched);
    // The incremental incidence is the full rebuild's, entry for entry.
    updateNodeIncidence(incidence, element_nodes, touched, new_node_source, moved);
    const NodeIncidence rebuilt = buildNodeIncidence(node_count, element_nodes, Traits::kNodes);
    EXPECT_EQ(incidence.offsets, rebuilt.offsets);
    EXPECT_EQ(incidence.entries, rebuilt.entries);
  }

  double totalMass() const { return std::accumulate(mass.begin(), mass.end(), 0.0); }
  std::vector<double> momentum() const {
    std::vector<double> p(mesh.dim, 0.0);
    for (std::size_t i = 0; i < node_count; ++i)
      for (int d = 0; d < mesh.dim; ++d) p[d] += mass[i] * velocity[mesh.dim * i + d];
    return p;
  }
  // Every node an element names still stands for the mesh vertex the element had there.
  void expectNodesKeepTheirVertex() const {
    for (std::size_t s = 0; s < element_nodes.size(); ++s) {
      ASSERT_GE(element_nodes[s], 0);
      ASSERT_LT(static_cast<std::size_t>(element_nodes[s]), node_count);
      EXPECT_EQ(vertex_of[element_nodes[s]], mesh.elements[s]) << "slot " << s;
    }
  }
};

TEST(Facets, StructuredTriangleGridCountsAndOrder) {
  const Mesh m = squareGrid(2, 2);
  const FacetTopology t = buildFacets<TriangleTraits>(m.vertexCount(), m.elements);
  const std::size_t elements = m.elements.size() / 3;
  ASSERT_EQ(elements, 8u);
  ASSERT_EQ(t.of_element.size(), 3 * elements);
  // The boundary of a 2x2 square has 8 unit edges.
  EXPECT_EQ(boundarySlots<TriangleTraits>(t), 8u);
  EXPECT_EQ(t.count(), 3 * elements / 2 - 8 / 2);
  EXPECT_EQ(t.count(), 8u);
  for (std::size_t f = 0; f < t.count(); ++f) {
    EXPECT_LT(t.element_a[f], t.element_b[f]);
    if (f > 0) {
      EXPECT_LT(3 * t.element_a[f - 1] + t.local_a[f - 1], 3 * t.element_a[f] + t.local_a[f]);
    }
    EXPECT_EQ(t.of_element[3 * t.element_a[f] + t.local_a[f]], static_cast<std::int32_t>(f));
    EXPECT_EQ(t.of_element[3 * t.element_b[f] + t.local_b[f]], static_cast<std::int32_t>(f));
    const auto va = facetVertices<TriangleTraits>(m, t.element_a[f], t.local_a[f]);
    EXPECT_EQ(va, (facetVertices<TriangleTraits>(m, t.element_b[f], t.local_b[f])));
    // Facet f of an element lies opposite its local node f.
    EXPECT_FALSE(
        std::binary_search(va.begin(), va.end(), m.elements[3 * t.element_a[f] + t.local_a[f]]));
  }
  // Element 0 = (0, 1, 4): its edge (1, 4) opposite node 0 is shared with the next square's
  // element 3 = (1, 5, 4), then the first square's diagonal (4, 0) with element 1 = (0, 4, 3).
  EXPECT_EQ(t.element_a[0], 0);
  EXPECT_EQ(t.local_a[0], 0);
  EXPECT_EQ(t.element_b[0], 3);
  EXPECT_EQ(t.local_b[0], 1);
  EXPECT_EQ(t.element_a[1], 0);
  EXPECT_EQ(t.local_a[1], 1);
  EXPECT_EQ(t.element_b[1], 1);
  EXPECT_EQ(t.local_b[1], 2);
  EXPECT_EQ(t.of_element[2], -1);  // element 0's bottom edge (0, 1)
}

TEST(Facets, UnstructuredFanHasOneInteriorFacetPerSpoke) {
  const Mesh m = triangleFan(7);
  const FacetTopology t = buildFacets<TriangleTraits>(m.vertexCount(), m.elements);
  EXPECT_EQ(boundarySlots<TriangleTraits>(t), 7u);
  EXPECT_EQ(t.count(), 3 * 7 / 2 - 7 / 2);
  std::set<std::int32_t> outer;
  for (std::size_t f = 0; f < t.count(); ++f) {
    const auto v = facetVertices<TriangleTraits>(m, t.element_a[f], t.local_a[f]);
    ASSERT_EQ(v.size(), 2u);
    EXPECT_EQ(v[0], 0);  // every interior edge is a spoke
    outer.insert(v[1]);
  }
  EXPECT_EQ(outer.size(), 7u);
  // Element 0 = (0, 1, 2) lists both its spokes first: (2, 0) with element 1, then (0, 1) with
  // the last triangle; the last facet is the spoke between elements 5 and 6.
  EXPECT_EQ(t.element_b[0], 1);
  EXPECT_EQ(t.element_a[1], 0);
  EXPECT_EQ(t.element_b[1], 6);
  EXPECT_EQ(t.element_a.back(), 5);
  EXPECT_EQ(t.element_b.back(), 6);
}

TEST(Facets, BadMeshesAreRejected) {
  // Three triangles on the edge (0, 1).
  const std::vector<std::int32_t> book = {0, 1, 2, 1, 0, 3, 0, 1, 4};
  try {
    buildFacets<TriangleTraits>(5, book);
    FAIL() << "a facet of three elements was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("elements 0, 1, 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(buildFacets<TriangleTraits>(3, std::vector<std::int32_t>{0, 1, 3}),
               std::invalid_argument);
  EXPECT_THROW(buildFacets<TriangleTraits>(3, std::vector<std::int32_t>{0, 1, 1}),
               std::invalid_argument);
  EXPECT_THROW(buildFacets<TriangleTraits>(3, std::vector<std::int32_t>{0, 1}),
               std::invalid_argument);
  // Three tetrahedra on the triangle (0, 1, 2).
  EXPECT_THROW(buildFacets<TetrahedronTraits>(
                   6, std::vector<std::int32_t>{0, 1, 2, 3, 0, 2, 1, 4, 1, 0, 2, 5}),
               std::invalid_argument);
}

TEST(CrackSplitter, InteriorEdgeIsACrackTipThenAnEdgeCrack) {
  const Mesh m = squareGrid(4, 4);  // vertex (i, j) = 5 j + i
  OpenedMesh<TriangleTraits> o(m);
  const auto edge = [&](std::int32_t u, std::int32_t v) {
    const auto chosen = facetsWhere<TriangleTraits>(
        m, o.facets, [&](const double*, std::int32_t w) { return w == u || w == v; });
    EXPECT_EQ(chosen.size(), 1u);
    return chosen.at(0);
  };
  const std::vector<std::int32_t> before = o.element_nodes;
  // (1, 1)-(2, 1): both ends interior, so both fans stay connected around the other side.
  const std::int32_t tip_edge = edge(6, 7);
  o.cut({tip_edge});
  EXPECT_TRUE(o.splitter.isCut(static_cast<std::size_t>(tip_edge)));
  EXPECT_EQ(o.splitter.cutCount(), 1u);
  EXPECT_EQ(o.node_count, 25u);
  EXPECT_TRUE(o.new_node_source.empty());
  EXPECT_TRUE(o.touched.empty());
  EXPECT_EQ(o.element_nodes, before);

  // (0, 1)-(1, 1) reaches the boundary: vertex 5 (open fan) and 6 (two cut edges) open, 7 is the
  // tip.
  o.cut({edge(5, 6)});
  EXPECT_EQ(o.node_count, 27u);
  EXPECT_EQ(o.new_node_source, (std::vector<std::int32_t>{5, 6}));
  EXPECT_EQ(o.touched, (std::vector<std::int32_t>{5, 6, 25, 26}));
  o.expectNodesKeepTheirVertex();
  // The elements below the crack come first, so they keep the original nodes.
  for (std::size_t e = 0; e < m.elements.size() / 3; ++e)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t v = m.elements[3 * e + k];
      if (v != 5 && v != 6) continue;
      double centroid_y = 0.0;
      for (int q = 0; q < 3; ++q) centroid_y += m.x[2 * m.elements[3 * e + q] + 1] / 3.0;
      EXPECT_EQ(o.element_nodes[3 * e + k], centroid_y < 1.0 ? v : v + 20) << "element " << e;
    }
}

TEST(CrackSplitter, StraightCrackCutsTheMeshInTwoKeepingMassAndMomentum) {
  const Mesh m = squareGrid(4, 4);
  OpenedMesh<TriangleTraits> o(m);
  const auto line = facetsWhere<TriangleTraits>(
      m, o.facets, [](const double* x, std::int32_t) { return x[1] == 2.0; });
  ASSERT_EQ(line.size(), 4u);
  const double mass_before = o.totalMass();
  const std::vector<double> momentum_before = o.momentum();
  const double centre_mass_before = o.mass[12];
  // The lumping itself: a third of each element's mass on each of its corners.
  const double element_total = std::accumulate(o.element_mass.begin(), o.element_mass.end(), 0.0);
  EXPECT_NEAR(mass_before, element_total, 1e-15 * element_total);
  double centre_share = 0.0;
  for (std::size_t e = 0; e < 32; ++e)
    for (int k = 0; k < 3; ++k)
      if (m.elements[3 * e + k] == 12) centre_share += o.element_mass[e] / 3.0;
  EXPECT_EQ(centre_mass_before, centre_share);
  EXPECT_EQ(components(o.element_nodes, 3, o.node_count), std::vector<int>(32, 0));

  o.cut(line);
  EXPECT_EQ(o.node_count, 30u);
  EXPECT_EQ(o.new_node_source, (std::vector<std::int32_t>{10, 11, 12, 13, 14}));
  EXPECT_EQ(o.touched, (std::vector<std::int32_t>{10, 11, 12, 13, 14, 25, 26, 27, 28, 29}));
  o.expectNodesKeepTheirVertex();
  const std::vector<int> part = components(o.element_nodes, 3, o.node_count);
  EXPECT_EQ(*std::max_element(part.begin(), part.end()), 1);
  for (std::size_t e = 0; e < part.size(); ++e) EXPECT_EQ(part[e], e < 16 ? 0 : 1) << e;
  // Node-disjoint: no node is named by both parts.
  std::vector<int> owner(o.node_count, -1);
  for (std::size_t s = 0; s < o.element_nodes.size(); ++s) {
    int& who = owner[o.element_nodes[s]];
    if (who < 0) who = part[s / 3];
    EXPECT_EQ(who, part[s / 3]) << "node " << o.element_nodes[s];
  }

  EXPECT_NEAR(o.totalMass(), mass_before, 1e-15 * mass_before);
  const std::vector<double> momentum_after = o.momentum();
  for (int d = 0; d < 2; ++d)
    EXPECT_NEAR(momentum_after[d], momentum_before[d], 1e-15 * std::abs(momentum_before[d]));
  // Each copy carries its own side's share: the mass at (2, 2) is split, not doubled.
  EXPECT_GT(o.mass[12], 0.0);
  EXPECT_GT(o.mass[27], 0.0);
  EXPECT_NEAR(o.mass[12] + o.mass[27], centre_mass_before, 1e-15 * centre_mass_before);
}

TEST(CrackSplitter, ResultDoesNotDependOnTheFacetsOrder) {
  const Mesh m = squareGrid(4, 4);
  OpenedMesh<TriangleTraits> forward(m), backward(m);
  auto facets = facetsWhere<TriangleTraits>(
      m, forward.facets, [](const double* x, std::int32_t) { return x[1] == 2.0; });
  const auto vertical = facetsWhere<TriangleTraits>(
      m, forward.facets, [](const double* x, std::int32_t) { return x[0] == 1.0; });
  facets.insert(facets.end(), vertical.begin(), vertical.end());
  forward.cut(facets);
  std::reverse(facets.begin(), facets.end());
  backward.cut(facets);
  EXPECT_GT(forward.node_count, 25u);
  EXPECT_EQ(forward.node_count, backward.node_count);
  EXPECT_EQ(forward.element_nodes, backward.element_nodes);
  EXPECT_EQ(forward.new_node_source, backward.new_node_source);
  EXPECT_EQ(forward.touched, backward.touched);
  // Two crossing lines leave four parts.
  const std::vector<int> part = components(forward.element_nodes, 3, forward.node_count);
  EXPECT_EQ(*std::max_element(part.begin(), part.end()), 3);
}

TEST(CrackSplitter, AllEdgesAroundAVertexGiveOneCopyPerElement) {
  {
    const Mesh m = squareGrid(4, 4);
    OpenedMesh<TriangleTraits> o(m);
    const std::int32_t centre = 12;  // (2, 2), six triangles around it
    std::vector<std::int32_t> around;
    for (std::size_t f = 0; f < o.facets.count(); ++f) {
      const auto v = facetVertices<TriangleTraits>(m, o.facets.element_a[f], o.facets.local_a[f]);
      if (v[0] == centre || v[1] == centre) around.push_back(static_cast<std::int32_t>(f));
    }
    ASSERT_EQ(around.size(), 6u);
    o.cut(around);
    EXPECT_EQ(o.node_count, 25u + 5u);
    EXPECT_EQ(o.new_node_source, std::vector<std::int32_t>(5, centre));
    std::set<std::int32_t> copies;
    for (std::size_t s = 0; s < o.element_nodes.size(); ++s)
      if (m.elements[s] == centre) copies.insert(o.element_nodes[s]);
    EXPECT_EQ(copies.size(), 6u);
    o.expectNodesKeepTheirVertex();
  }
  {
    // In the fan every spoke's outer end lies on the boundary, so every triangle comes free.
    const Mesh m = triangleFan(7);
    OpenedMesh<TriangleTraits> o(m);
    std::vector<std::int32_t> all(o.facets.count());
    std::iota(all.begin(), all.end(), 0);
    const double mass_before = o.totalMass();
    o.cut(all);
    EXPECT_EQ(o.node_count, 3u * 7u);
    const std::vector<int> part = components(o.element_nodes, 3, o.node_count);
    EXPECT_EQ(part, (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
    EXPECT_NEAR(o.totalMass(), mass_before, 1e-15 * mass_before);
    o.expectNodesKeepTheirVertex();
  }
}

TEST(CrackSplitter, CuttingAgainChangesNothing) {
  const Mesh m = squareGrid(4, 4);
  OpenedMesh<TriangleTraits> o(m);
  auto line = facetsWhere<TriangleTraits>(
      m, o.facets, [](const double* x, std::int32_t) { return x[1] == 2.0; });
  // Repeats within one call count once.
  std::vector<std::int32_t> doubled = line;
  doubled.insert(doubled.end(), line.begin(), line.end());
  o.cut(doubled);
  EXPECT_EQ(o.splitter.cutCount(), 4u);
  EXPECT_EQ(o.node_count, 30u);
  const std::vector<std::int32_t> after_first = o.element_nodes;
  const std::vector<double> mass_after_first = o.mass;
  o.cut(line);
  o.cut({line[1]});
  EXPECT_EQ(o.splitter.cutCount(), 4u);
  EXPECT_EQ(o.node_count, 30u);
  EXPECT_TRUE(o.new_node_source.empty());
  EXPECT_TRUE(o.touched.empty());
  EXPECT_EQ(o.element_nodes, after_first);
  EXPECT_EQ(o.mass, mass_after_first);
  for (std::size_t f = 0; f < o.facets.count(); ++f)
    EXPECT_EQ(o.splitter.isCut(f),
              std::find(line.begin(), line.end(), static_cast<std::int32_t>(f)) != line.end())
        << f;
}

TEST(CrackSplitter, RelumpingTheTouchedNodesEqualsLumpingEverything) {
  const Mesh m = squareGrid(4, 4);
  OpenedMesh<TriangleTraits> o(m);
  o.cut(facetsWhere<TriangleTraits>(m, o.facets,
                                    [](const double* x, std::int32_t) { return x[0] == 1.0; }));
  o.cut(facetsWhere<TriangleTraits>(m, o.facets,
                                    [](const double* x, std::int32_t) { return x[0] == x[1]; }));
  ASSERT_GT(o.node_count, 25u);
  const std::vector<double> incremental = o.mass;
  std::vector<std::int32_t> all(o.node_count);
  std::iota(all.begin(), all.end(), 0);
  o.relump(all);
  EXPECT_EQ(o.mass, incremental);
}

TEST(CrackSplitter, RejectsBadInput) {
  const Mesh m = squareGrid(2, 2);
  OpenedMesh<TriangleTraits> o(m);
  std::size_t count = o.node_count;
  std::vector<std::int32_t> sources, touched;
  EXPECT_THROW(o.splitter.cut(std::vector<std::int32_t>{0, 99}, o.element_nodes, o.vertex_of, count,
                              sources, touched),
               std::out_of_range);
  EXPECT_FALSE(o.splitter.isCut(0));  // nothing was cut before the error
  std::vector<std::int32_t> short_nodes(o.element_nodes.begin(), o.element_nodes.end() - 3);
  EXPECT_THROW(o.splitter.cut(std::vector<std::int32_t>{0}, short_nodes, o.vertex_of, count,
                              sources, touched),
               std::invalid_argument);
  const std::vector<std::int32_t> short_vertices(o.vertex_of.begin(), o.vertex_of.end() - 1);
  EXPECT_THROW(o.splitter.cut(std::vector<std::int32_t>{0}, o.element_nodes, short_vertices, count,
                              sources, touched),
               std::invalid_argument);
  // A facet's element naming a node that does not exist.
  std::vector<std::int32_t> unknown_node = o.element_nodes;
  const auto a = static_cast<std::size_t>(o.facets.element_a[0]);
  unknown_node[3 * a] = static_cast<std::int32_t>(count);
  EXPECT_THROW(o.splitter.cut(std::vector<std::int32_t>{0}, unknown_node, o.vertex_of, count,
                              sources, touched),
               std::invalid_argument);
  EXPECT_FALSE(o.splitter.isCut(0));
  // An incremental incidence whose new node copies a node that did not exist before.
  NodeIncidence incidence = o.incidence;
  std::vector<std::int32_t> moved;
  const std::vector<std::int32_t> bad_source{static_cast<std::int32_t>(o.node_count)};
  EXPECT_THROW(updateNodeIncidence(incidence, o.element_nodes, {}, bad_source, moved),
               std::invalid_argument);
  EXPECT_EQ(incidence.offsets, o.incidence.offsets);  // unchanged by the refusal
  // Fans that are not the mesh's.
  NodeIncidence other_fans = o.fans;
  other_fans.entries.pop_back();
  EXPECT_THROW(CrackSplitter<TriangleTraits>(o.facets, other_fans, m.elements, m.vertexCount()),
               std::invalid_argument);
  // An element given another node at vertex 4 outside cut(): its group no longer agrees.
  std::vector<std::int32_t> tampered = o.element_nodes;
  const auto slot = std::find(tampered.rbegin(), tampered.rend(), 4);
  *slot = 0;
  const auto at_centre = facetsWhere<TriangleTraits>(
      m, o.facets, [](const double*, std::int32_t v) { return v == 4 || v == 0; });
  ASSERT_EQ(at_centre.size(), 1u);
  EXPECT_THROW(o.splitter.cut(at_centre, tampered, o.vertex_of, count, sources, touched),
               std::logic_error);
}

TEST(CrackSplitterTetrahedra, TwoTetrahedraSharingAFace) {
  Mesh m;
  m.dim = 3;
  m.x = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0.2, 0.3, 1, 0.3, 0.2, -1};
  m.elements = {0, 1, 2, 3, 0, 2, 1, 4};
  OpenedMesh<TetrahedronTraits> o(m);
  ASSERT_EQ(o.facets.count(), 1u);
  EXPECT_EQ(o.facets.element_a[0], 0);
  EXPECT_EQ(o.facets.element_b[0], 1);
  EXPECT_EQ(o.facets.local_a[0], 3);
  EXPECT_EQ(o.facets.local_b[0], 3);
  EXPECT_EQ(o.facets.of_element, (std::vector<std::int32_t>{-1, -1, -1, 0, -1, -1, -1, 0}));
  const double mass_before = o.totalMass();
  o.cut({0});
  EXPECT_EQ(o.node_count, 8u);
  EXPECT_EQ(o.new_node_source, (std::vector<std::int32_t>{0, 1, 2}));
  EXPECT_EQ(o.touched, (std::vector<std::int32_t>{0, 1, 2, 5, 6, 7}));
  EXPECT_EQ(o.element_nodes, (std::vector<std::int32_t>{0, 1, 2, 3, 5, 7, 6, 4}));
  EXPECT_EQ(components(o.element_nodes, 4, o.node_count), (std::vector<int>{0, 1}));
  EXPECT_NEAR(o.totalMass(), mass_before, 1e-15 * mass_before);
}

TEST(CrackSplitterTetrahedra, CubeGridFacetsAndAPlaneCrack) {
  const Mesh m = cubeGrid(2);  // 27 vertices, 48 tetrahedra
  OpenedMesh<TetrahedronTraits> o(m);
  const std::size_t elements = m.elements.size() / 4;
  ASSERT_EQ(elements, 48u);
  // Each of the 24 boundary squares is two triangles.
  EXPECT_EQ(boundarySlots<TetrahedronTraits>(o.facets), 48u);
  EXPECT_EQ(o.facets.count(), (4 * elements - 48) / 2);
  for (std::size_t f = 0; f < o.facets.count(); ++f) {
    EXPECT_LT(o.facets.element_a[f], o.facets.element_b[f]);
    if (f > 0) {
      EXPECT_LT(4 * o.facets.element_a[f - 1] + o.facets.local_a[f - 1],
                4 * o.facets.element_a[f] + o.facets.local_a[f]);
    }
    EXPECT_EQ(facetVertices<TetrahedronTraits>(m, o.facets.element_a[f], o.facets.local_a[f]),
              (facetVertices<TetrahedronTraits>(m, o.facets.element_b[f], o.facets.local_b[f])));
  }

  const auto plane = facetsWhere<TetrahedronTraits>(
      m, o.facets, [](const double* x, std::int32_t) { return x[2] == 1.0; });
  ASSERT_EQ(plane.size(), 8u);
  const double mass_before = o.totalMass();
  const std::vector<double> momentum_before = o.momentum();
  o.cut(plane);
  EXPECT_EQ(o.node_count, 27u + 9u);
  o.expectNodesKeepTheirVertex();
  const std::vector<int> part = components(o.element_nodes, 4, o.node_count);
  EXPECT_EQ(*std::max_element(part.begin(), part.end()), 1);
  for (std::size_t e = 0; e < elements; ++e) {
    double centroid_z = 0.0;
    for (int k = 0; k < 4; ++k) centroid_z += m.x[3 * m.elements[4 * e + k] + 2] / 4.0;
    EXPECT_EQ(part[e], centroid_z < 1.0 ? 0 : 1) << e;
  }
  EXPECT_NEAR(o.totalMass(), mass_before, 1e-15 * mass_before);
  const std::vector<double> momentum_after = o.momentum();
  for (int d = 0; d < 3; ++d)
    EXPECT_NEAR(momentum_after[d], momentum_before[d], 1e-15 * std::abs(momentum_before[d]));
}

TEST(CrackSplitterTetrahedra, AllFacetsAroundTheCentreVertex) {
  // 4^3 cubes, so that every neighbour of the centre is interior too: a neighbour on the boundary
  // (a corner of a 2^3 grid) could lose all its connections with the centre's facets.
  const Mesh m = cubeGrid(4);
  OpenedMesh<TetrahedronTraits> o(m);
  const std::int32_t centre = 62;  // (2, 2, 2)
  std::vector<std::int32_t> at_centre;
  for (std::int32_t f = 0; f < static_cast<std::int32_t>(o.facets.count()); ++f) {
    const auto v = facetVertices<TetrahedronTraits>(m, o.facets.element_a[f], o.facets.local_a[f]);
    if (std::find(v.begin(), v.end(), centre) != v.end()) at_centre.push_back(f);
  }
  const auto fan =
      static_cast<std::size_t>(std::count(m.elements.begin(), m.elements.end(), centre));
  ASSERT_GT(fan, 8u);
  o.cut(at_centre);
  // The neighbours' fans stay connected around the far side of the centre, so only it opens.
  EXPECT_EQ(o.node_count, 125u + fan - 1);
  EXPECT_EQ(o.new_node_source, std::vector<std::int32_t>(fan - 1, centre));
  std::set<std::int32_t> copies;
  for (std::size_t s = 0; s < o.element_nodes.size(); ++s)
    if (m.elements[s] == centre) copies.insert(o.element_nodes[s]);
  EXPECT_EQ(copies.size(), fan);
  o.expectNodesKeepTheirVertex();
}

}  // namespace
