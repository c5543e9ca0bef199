// Setup-time helpers of the solver state: the node -> element incidence that lets per-node gathers
// sum element results in a fixed order.
#include "fdem/solver/state.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace fdem::solver {

NodeIncidence buildNodeIncidence(std::size_t node_count,
                                 const std::vector<std::int32_t>& element_nodes,
                                 int nodes_per_element) {
  if (nodes_per_element <= 0)
    throw std::invalid_argument("buildNodeIncidence: nodes_per_element must be positive");
  const auto npe = static_cast<std::size_t>(nodes_per_element);
  if (element_nodes.size() % npe != 0)
    throw std::invalid_argument("buildNodeIncidence: element_nodes is not a multiple of " +
                                std::to_string(npe));
  // Entries and offsets are int32 (the kernels' index type); refuse what would overflow.
  if (element_nodes.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw std::length_error("buildNodeIncidence: more incidences than int32 can index");

  NodeIncidence inc;
  inc.offsets.assign(node_count + 1, 0);
  for (std::size_t j = 0; j < element_nodes.size(); ++j) {
    const std::int32_t n = element_nodes[j];
    if (n < 0 || static_cast<std::size_t>(n) >= node_count)
      throw std::out_of_range("buildNodeIncidence: element " + std::to_string(j / npe) +
                              " names node " + std::to_string(n) + " of " +
                              std::to_string(node_count));
    ++inc.offsets[static_cast<std::size_t>(n) + 1];
  }
  for (std::size_t i = 0; i < node_count; ++i) inc.offsets[i + 1] += inc.offsets[i];

  // Counting sort: visiting incidences in element order leaves each node's list ascending by
  // element (then by local index), the order the gathers rely on.
  inc.entries.resize(element_nodes.size());
  std::vector<std::int32_t> cursor(inc.offsets.begin(), inc.offsets.end() - 1);
  for (std::size_t j = 0; j < element_nodes.size(); ++j)
    inc.entries[static_cast<std::size_t>(cursor[static_cast<std::size_t>(element_nodes[j])]++)] =
        static_cast<std::int32_t>(j);
  return inc;
}

void appendNodeCopies(NodeState& nodes, std::span<const std::int32_t> sources) {
  const auto dim = static_cast<std::size_t>(nodes.dim);
  const std::size_t first = nodes.count();
  const std::size_t count = first + sources.size();
  for (auto* v : {&nodes.x0, &nodes.x, &nodes.v, &nodes.f, &nodes.fixed_velocity})
    resizeGrowing(*v, dim * count);
  resizeGrowing(nodes.fixed, dim * count);
  resizeGrowing(nodes.mass, count);
  resizeGrowing(nodes.body, count);
  for (std::size_t q = 0; q < sources.size(); ++q) {
    const std::size_t to = first + q;
    const auto from = static_cast<std::size_t>(sources[q]);
    for (std::size_t d = 0; d < dim; ++d) {
      nodes.x0[dim * to + d] = nodes.x0[dim * from + d];
      nodes.x[dim * to + d] = nodes.x[dim * from + d];
      nodes.v[dim * to + d] = nodes.v[dim * from + d];
      nodes.f[dim * to + d] = 0.0;
      nodes.fixed[dim * to + d] = nodes.fixed[dim * from + d];
      nodes.fixed_velocity[dim * to + d] = nodes.fixed_velocity[dim * from + d];
    }
    nodes.body[to] = nodes.body[from];
  }
}

void updateNodeIncidence(NodeIncidence& incidence, std::span<const std::int32_t> element_nodes,
                         std::span<const std::int32_t> touched,
                         std::span<const std::int32_t> new_node_source,
                         std::vector<std::int32_t>& moved) {
  std::vector<std::int32_t>& offsets = incidence.offsets;
  std::vector<std::int32_t>& entries = incidence.entries;
  if (offsets.empty() || entries.size() != element_nodes.size() ||
      offsets.back() != static_cast<std::int32_t>(entries.size()))
    throw std::invalid_argument("updateNodeIncidence: the incidence is not the elements'");
  const std::size_t old_count = offsets.size() - 1;
  for (std::size_t q = 0; q < new_node_source.size(); ++q)
    if (new_node_source[q] < 0 || static_cast<std::size_t>(new_node_source[q]) >= old_count)
      throw std::invalid_argument("updateNodeIncidence: new node " + std::to_string(old_count + q) +
                                  " copies node " + std::to_string(new_node_source[q]) +
                                  ", not one of the " + std::to_string(old_count) + " before");
  // The new nodes' entries first, from their sources' lists before these shrink.
  moved.clear();
  for (std::size_t q = 0; q < new_node_source.size(); ++q) {
    const auto source = static_cast<std::size_t>(new_node_source[q]);
    const auto node = static_cast<std::int32_t>(old_count + q);
    for (std::int32_t k = offsets[source]; k < offsets[source + 1]; ++k)
      if (element_nodes[static_cast<std::size_t>(entries[static_cast<std::size_t>(k)])] == node)
        moved.push_back(entries[static_cast<std::size_t>(k)]);
  }
  // Then the old nodes' lists moved down over what they lost: a touched node keeps the entries
  // whose element still names it, in their order; the others are copied whole.
  std::int32_t written = 0;
  std::int32_t begin = offsets[0];
  std::size_t next_touched = 0;
  for (std::size_t n = 0; n < old_count; ++n) {
    const std::int32_t end = offsets[n + 1];
    while (next_touched < touched.size() && static_cast<std::size_t>(touched[next_touched]) < n)
      ++next_touched;
    const bool lost =
        next_touched < touched.size() && static_cast<std::size_t>(touched[next_touched]) == n;
    for (std::int32_t k = begin; k < end; ++k) {
      const std::int32_t entry = entries[static_cast<std::size_t>(k)];
      if (lost && element_nodes[static_cast<std::size_t>(entry)] != static_cast<std::int32_t>(n))
        continue;
      entries[static_cast<std::size_t>(written++)] = entry;
    }
    offsets[n + 1] = written;
    begin = end;
  }
  if (static_cast<std::size_t>(written) + moved.size() != entries.size())
    throw std::logic_error(
        "updateNodeIncidence: the touched nodes and the new ones do not account for every "
        "element corner (" +
        std::to_string(static_cast<std::size_t>(written) + moved.size()) + " of " +
        std::to_string(entries.size()) + ")");
  std::copy(moved.begin(), moved.end(), entries.begin() + written);
  // The new nodes' offsets by counting: `moved` is grouped by new node, in their order.
  resizeGrowing(offsets, old_count + new_node_source.size() + 1);
  std::fill(offsets.begin() + static_cast<std::ptrdiff_t>(old_count) + 1, offsets.end(), 0);
  for (std::int32_t entry : moved)
    ++offsets[static_cast<std::size_t>(element_nodes[static_cast<std::size_t>(entry)]) + 1];
  for (std::size_t n = old_count; n + 1 < offsets.size(); ++n) offsets[n + 1] += offsets[n];
}

}  // namespace fdem::solver
