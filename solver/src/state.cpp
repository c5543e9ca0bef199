// Setup-time helpers of the solver state: the node -> element incidence that lets per-node gathers
// sum element results in a fixed order.
#include "fdem/solver/state.hpp"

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

}  // namespace fdem::solver
