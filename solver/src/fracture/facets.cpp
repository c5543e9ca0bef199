// Facets shared by two elements, and node duplication along cut facets (on-demand fracture),
// written once over the element traits for triangles and tetrahedra.
#include "fdem/solver/fracture/facets.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace fdem::solver {

namespace {

constexpr std::int32_t kNoFacet = -1;

std::size_t toIndex(std::int32_t i) {
  return static_cast<std::size_t>(i);
}

template <class Traits>
void checkConnectivity(std::size_t vertex_count, std::span<const std::int32_t> element_vertices,
                       const char* who) {
  if (element_vertices.size() % Traits::kNodes != 0)
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(element_vertices.size()) +
                                " vertex ids is not a multiple of " +
                                std::to_string(Traits::kNodes));
  // Slots (kFacets per element) and fan entries are int32, the kernels' index type.
  const std::size_t elements = element_vertices.size() / Traits::kNodes;
  if (elements * Traits::kFacets >
      static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw std::invalid_argument(std::string(who) + ": more facets than int32 can index");
  for (std::size_t e = 0; e < elements; ++e) {
    const std::int32_t* v = &element_vertices[Traits::kNodes * e];
    for (int k = 0; k < Traits::kNodes; ++k) {
      if (v[k] < 0 || toIndex(v[k]) >= vertex_count)
        throw std::invalid_argument(std::string(who) + ": element " + std::to_string(e) +
                                    " names vertex " + std::to_string(v[k]) + " of " +
                                    std::to_string(vertex_count));
      for (int j = 0; j < k; ++j)
        if (v[j] == v[k])
          throw std::invalid_argument(std::string(who) + ": element " + std::to_string(e) +
                                      " names vertex " + std::to_string(v[k]) + " twice");
    }
  }
}

}  // namespace

template <class Traits>
FacetTopology buildFacets(std::size_t vertex_count,
                          std::span<const std::int32_t> element_vertices) {
  constexpr int kFacets = Traits::kFacets;
  constexpr int kFacetNodes = Traits::kFacetNodes;
  using Key = std::array<std::int32_t, kFacetNodes>;
  checkConnectivity<Traits>(vertex_count, element_vertices, "buildFacets");
  const std::size_t elements = element_vertices.size() / Traits::kNodes;
  const std::size_t slots = kFacets * elements;  // slot = kFacets * element + local facet

  // A facet is known by its sorted vertex ids, whoever's side it is seen from.
  std::vector<Key> keys(slots);
  for (std::size_t s = 0; s < slots; ++s) {
    const std::size_t e = s / kFacets;
    const auto f = static_cast<std::size_t>(s % kFacets);
    for (int c = 0; c < kFacetNodes; ++c)
      keys[s][c] = element_vertices[Traits::kNodes * e + Traits::kFacetLocalNodes[f][c]];
    std::sort(keys[s].begin(), keys[s].end());
  }

  // Bucket the slots by their lowest vertex (a counting sort, stable in slot order), so that only
  // the few facets starting at one vertex need sorting against each other.
  std::vector<std::int32_t> bucket(vertex_count + 1, 0);
  for (const Key& key : keys) ++bucket[toIndex(key[0]) + 1];
  for (std::size_t v = 0; v < vertex_count; ++v) bucket[v + 1] += bucket[v];
  std::vector<std::int32_t> order(slots);
  {
    std::vector<std::int32_t> cursor(bucket.begin(), bucket.end() - 1);
    for (std::size_t s = 0; s < slots; ++s)
      order[toIndex(cursor[toIndex(keys[s][0])]++)] = static_cast<std::int32_t>(s);
  }
  const auto by_key_then_slot = [&](std::int32_t l, std::int32_t r) {
    const Key& kl = keys[toIndex(l)];
    const Key& kr = keys[toIndex(r)];
    return kl != kr ? kl < kr : l < r;
  };

  std::vector<std::int32_t> partner(slots, kNoFacet);
  for (std::size_t v = 0; v < vertex_count; ++v) {
    const auto first = order.begin() + bucket[v];
    const auto last = order.begin() + bucket[v + 1];
    std::sort(first, last, by_key_then_slot);
    for (auto run = first; run != last;) {
      auto end = run + 1;
      while (end != last && keys[toIndex(*end)] == keys[toIndex(*run)]) ++end;
      if (end - run == 2) {
        partner[toIndex(run[0])] = run[1];
        partner[toIndex(run[1])] = run[0];
      } else if (end - run > 2) {
        std::string names;
        for (auto it = run; it != end; ++it)
          names += (it == run ? "" : ", ") + std::to_string(*it / kFacets);
        std::string vertices;
        for (int c = 0; c < kFacetNodes; ++c)
          vertices += (c == 0 ? "" : ", ") + std::to_string(keys[toIndex(*run)][c]);
        throw std::invalid_argument("buildFacets: the facet of vertices (" + vertices +
                                    ") is shared by elements " + names +
                                    " (a non-manifold mesh: at most two expected)");
      }
      run = end;
    }
  }

  // Numbering in slot order from the lower element's side gives the (A, local facet of A) order.
  FacetTopology t;
  t.of_element.assign(slots, kNoFacet);
  for (std::size_t s = 0; s < slots; ++s) {
    const std::int32_t other = partner[s];
    if (other < 0 || toIndex(other) < s) continue;
    const auto index = static_cast<std::int32_t>(t.element_a.size());
    t.element_a.push_back(static_cast<std::int32_t>(s / kFacets));
    t.local_a.push_back(static_cast<std::uint8_t>(s % kFacets));
    t.element_b.push_back(other / kFacets);
    t.local_b.push_back(static_cast<std::uint8_t>(other % kFacets));
    t.of_element[s] = index;
    t.of_element[toIndex(other)] = index;
  }
  return t;
}

template <class Traits>
CrackSplitter<Traits>::CrackSplitter(const FacetTopology& facets, const NodeIncidence& fans,
                                     std::span<const std::int32_t> element_vertices,
                                     std::size_t vertex_count)
    : element_a_(facets.element_a),
      element_b_(facets.element_b),
      of_element_(facets.of_element),
      local_a_(facets.local_a),
      fan_offsets_(fans.offsets),
      fan_entries_(fans.entries),
      element_node_count_(element_vertices.size()) {
  checkConnectivity<Traits>(vertex_count, element_vertices, "CrackSplitter");
  const std::size_t elements = element_vertices.size() / Traits::kNodes;
  const std::size_t n = facets.count();
  if (facets.of_element.size() != Traits::kFacets * elements || facets.element_b.size() != n ||
      facets.local_a.size() != n || facets.local_b.size() != n)
    throw std::invalid_argument("CrackSplitter: the facets are not those of this mesh (sizes)");
  if (fans.offsets.size() != vertex_count + 1 || fans.entries.size() != element_vertices.size() ||
      fans.offsets.back() != static_cast<std::int32_t>(fans.entries.size()))
    throw std::invalid_argument("CrackSplitter: the fans are not those of this mesh (sizes)");
  cut_.assign(n, 0);

  std::size_t largest_fan = 0;
  for (std::size_t v = 0; v < vertex_count; ++v)
    largest_fan = std::max(largest_fan, toIndex(fan_offsets_[v + 1] - fan_offsets_[v]));
  group_parent_.resize(largest_fan);
  group_old_node_.resize(largest_fan);
  group_new_node_.resize(largest_fan);
  kept_nodes_.reserve(largest_fan);
}

template <class Traits>
void CrackSplitter<Traits>::cut(std::span<const std::int32_t> facets,
                                std::span<std::int32_t> element_nodes,
                                std::span<const std::int32_t> node_vertex, std::size_t& node_count,
                                std::vector<std::int32_t>& new_node_source,
                                std::vector<std::int32_t>& touched_nodes) {
  if (element_nodes.size() != element_node_count_)
    throw std::invalid_argument("CrackSplitter::cut: element_nodes holds " +
                                std::to_string(element_nodes.size()) + " ids, " +
                                std::to_string(element_node_count_) + " expected");
  if (node_vertex.size() != node_count)
    throw std::invalid_argument("CrackSplitter::cut: node_vertex holds " +
                                std::to_string(node_vertex.size()) + " vertices, " +
                                std::to_string(node_count) + " expected");
  for (std::int32_t f : facets) {
    if (f < 0 || toIndex(f) >= cut_.size())
      throw std::out_of_range("CrackSplitter::cut: facet " + std::to_string(f) + " of " +
                              std::to_string(cut_.size()));
    const std::size_t a = toIndex(element_a_[toIndex(f)]);
    for (int k = 0; k < Traits::kNodes; ++k)
      if (const std::int32_t node = element_nodes[Traits::kNodes * a + k];
          node < 0 || toIndex(node) >= node_count)
        throw std::invalid_argument("CrackSplitter::cut: element " + std::to_string(a) +
                                    " names node " + std::to_string(node) + " of " +
                                    std::to_string(node_count));
  }

  vertices_.clear();
  for (std::int32_t f : facets) {
    if (cut_[toIndex(f)]) continue;
    cut_[toIndex(f)] = 1;
    ++cut_count_;
    const std::size_t a = toIndex(element_a_[toIndex(f)]);
    const std::size_t local = local_a_[toIndex(f)];
    for (int c = 0; c < Traits::kFacetNodes; ++c)
      vertices_.push_back(node_vertex[toIndex(
          element_nodes[Traits::kNodes * a + Traits::kFacetLocalNodes[local][c]])]);
  }
  // Increasing vertex id, each once: the numbering of new nodes does not depend on the facets'
  // order.
  std::sort(vertices_.begin(), vertices_.end());
  vertices_.erase(std::unique(vertices_.begin(), vertices_.end()), vertices_.end());

  const std::size_t touched_begin = touched_nodes.size();
  for (std::int32_t v : vertices_)
    splitAt(v, element_nodes, node_count, new_node_source, touched_nodes);
  // A node split three ways is listed once per new copy.
  std::sort(touched_nodes.begin() + static_cast<std::ptrdiff_t>(touched_begin),
            touched_nodes.end());
  touched_nodes.erase(
      std::unique(touched_nodes.begin() + static_cast<std::ptrdiff_t>(touched_begin),
                  touched_nodes.end()),
      touched_nodes.end());
}

template <class Traits>
std::int32_t CrackSplitter<Traits>::findGroup(std::int32_t fan_index) {
  // Path halving; roots are always the lowest fan index of their group.
  while (group_parent_[toIndex(fan_index)] != fan_index) {
    std::int32_t& parent = group_parent_[toIndex(fan_index)];
    parent = group_parent_[toIndex(parent)];
    fan_index = parent;
  }
  return fan_index;
}

template <class Traits>
void CrackSplitter<Traits>::splitAt(std::int32_t vertex, std::span<std::int32_t> element_nodes,
                                    std::size_t& node_count,
                                    std::vector<std::int32_t>& new_node_source,
                                    std::vector<std::int32_t>& touched_nodes) {
  constexpr int kNodes = Traits::kNodes;
  const auto fan_begin = fan_entries_.begin() + fan_offsets_[toIndex(vertex)];
  const auto fan_end = fan_entries_.begin() + fan_offsets_[toIndex(vertex) + 1];
  const auto fan_size = static_cast<std::int32_t>(fan_end - fan_begin);
  for (std::int32_t i = 0; i < fan_size; ++i) group_parent_[toIndex(i)] = i;

  for (std::int32_t i = 0; i < fan_size; ++i) {
    const std::int32_t entry = fan_begin[i];
    const std::int32_t element = entry / kNodes;
    const int local_node = entry % kNodes;
    for (int f = 0; f < Traits::kFacets; ++f) {
      if (!facetHasNode<Traits>(f, local_node)) continue;
      const std::int32_t facet = of_element_[toIndex(Traits::kFacets * element + f)];
      if (facet == kNoFacet || cut_[toIndex(facet)]) continue;
      const std::int32_t a = element_a_[toIndex(facet)];
      const std::int32_t neighbour = a == element ? element_b_[toIndex(facet)] : a;
      if (neighbour < element) continue;  // the pair was joined from the neighbour's side
      // The facet holds the vertex, so the neighbour is in the fan, which is sorted by element.
      const auto j = static_cast<std::int32_t>(
          std::lower_bound(fan_begin, fan_end, kNodes * neighbour) - fan_begin);
      if (j == fan_size || fan_begin[j] / kNodes != neighbour)
        throw std::logic_error("CrackSplitter: facet " + std::to_string(facet) +
                               " does not hold vertex " + std::to_string(vertex) +
                               " in both its elements (facets of another mesh?)");
      const std::int32_t ri = findGroup(i);
      const std::int32_t rj = findGroup(j);
      if (ri != rj) group_parent_[toIndex(std::max(ri, rj))] = std::min(ri, rj);
    }
  }

  // Fan order is element order and each root is its group's lowest element, so the first group
  // met with a node keeps it and the others get copies in the order of their lowest element.
  kept_nodes_.clear();
  for (std::int32_t i = 0; i < fan_size; ++i) {
    std::int32_t& node = element_nodes[toIndex(fan_begin[i])];
    const std::int32_t root = findGroup(i);
    if (root == i) {
      group_old_node_[toIndex(i)] = node;
      if (std::find(kept_nodes_.begin(), kept_nodes_.end(), node) == kept_nodes_.end()) {
        kept_nodes_.push_back(node);
        group_new_node_[toIndex(i)] = node;
      } else {
        if (node_count >= static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
          throw std::length_error("CrackSplitter::cut: more nodes than int32 can index");
        const auto copy = static_cast<std::int32_t>(node_count++);
        new_node_source.push_back(node);
        touched_nodes.push_back(node);
        touched_nodes.push_back(copy);
        group_new_node_[toIndex(i)] = copy;
      }
    } else if (node != group_old_node_[toIndex(root)]) {
      // Groups only ever split, so one group's elements share one node unless someone else
      // rewrote element_nodes.
      throw std::logic_error(
          "CrackSplitter::cut: element " + std::to_string(fan_begin[i] / kNodes) + " has node " +
          std::to_string(node) + " at vertex " + std::to_string(vertex) + " where its group has " +
          std::to_string(group_old_node_[toIndex(root)]));
    }
    node = group_new_node_[toIndex(root)];
  }
}

template <class Traits>
void lumpedNodeMass(std::span<const std::int32_t> incidence_offsets,
                    std::span<const std::int32_t> incidence_entries,
                    std::span<const double> element_mass, std::span<const std::int32_t> nodes,
                    std::span<double> node_mass) {
  const std::size_t incidence_nodes = incidence_offsets.empty() ? 0 : incidence_offsets.size() - 1;
  for (std::int32_t node : nodes) {
    if (node < 0 || toIndex(node) >= incidence_nodes || toIndex(node) >= node_mass.size())
      throw std::out_of_range("lumpedNodeMass: node " + std::to_string(node) + " of " +
                              std::to_string(std::min(incidence_nodes, node_mass.size())));
    double mass = 0.0;
    for (std::int32_t q = incidence_offsets[toIndex(node)];
         q < incidence_offsets[toIndex(node) + 1]; ++q) {
      const std::int32_t element = incidence_entries[toIndex(q)] / Traits::kNodes;
      if (toIndex(element) >= element_mass.size())
        throw std::out_of_range("lumpedNodeMass: node " + std::to_string(node) +
                                " is incident to element " + std::to_string(element) + " of " +
                                std::to_string(element_mass.size()));
      // Divided here, not summed then divided, to match how the initial lumping adds shares.
      mass += element_mass[toIndex(element)] / Traits::kNodes;
    }
    node_mass[toIndex(node)] = mass;
  }
}

template FacetTopology buildFacets<TriangleTraits>(std::size_t, std::span<const std::int32_t>);
template FacetTopology buildFacets<TetrahedronTraits>(std::size_t, std::span<const std::int32_t>);
template class CrackSplitter<TriangleTraits>;
template class CrackSplitter<TetrahedronTraits>;
template void lumpedNodeMass<TriangleTraits>(std::span<const std::int32_t>,
                                             std::span<const std::int32_t>, std::span<const double>,
                                             std::span<const std::int32_t>, std::span<double>);
template void lumpedNodeMass<TetrahedronTraits>(std::span<const std::int32_t>,
                                                std::span<const std::int32_t>,
                                                std::span<const double>,
                                                std::span<const std::int32_t>, std::span<double>);

}  // namespace fdem::solver
