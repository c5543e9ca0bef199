// Union-find over elements: shared nodes and intact joints join, broken joints do not.
#include "fdem/solver/fracture/fragments.hpp"

#include <numeric>

namespace fdem::solver {
namespace {

std::int32_t findRoot(std::vector<std::int32_t>& parent, std::int32_t i) {
  while (parent[static_cast<std::size_t>(i)] != i) {
    // Path halving keeps the trees flat: near-constant time per call.
    auto& p = parent[static_cast<std::size_t>(i)];
    p = parent[static_cast<std::size_t>(p)];
    i = p;
  }
  return i;
}

void unite(std::vector<std::int32_t>& parent, std::int32_t a, std::int32_t b) {
  a = findRoot(parent, a);
  b = findRoot(parent, b);
  // The lower index becomes the root, so the labelling below does not depend on visit order.
  if (a < b)
    parent[static_cast<std::size_t>(b)] = a;
  else if (b < a)
    parent[static_cast<std::size_t>(a)] = b;
}

}  // namespace

std::size_t labelFragments(std::size_t node_count, std::span<const std::int32_t> element_nodes,
                           int nodes_per_element, std::span<const std::int32_t> joint_elements,
                           std::span<const std::uint8_t> joint_broken,
                           std::vector<std::int32_t>& fragment) {
  const auto per = static_cast<std::size_t>(nodes_per_element);
  const std::size_t elements = element_nodes.size() / per;
  std::vector<std::int32_t> parent(elements);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<std::int32_t> first_element(node_count, -1);
  for (std::size_t e = 0; e < elements; ++e) {
    for (std::size_t k = 0; k < per; ++k) {
      std::int32_t& owner = first_element[static_cast<std::size_t>(element_nodes[per * e + k])];
      if (owner < 0)
        owner = static_cast<std::int32_t>(e);
      else
        unite(parent, owner, static_cast<std::int32_t>(e));
    }
  }
  for (std::size_t j = 0; j < joint_broken.size(); ++j)
    if (!joint_broken[j]) unite(parent, joint_elements[2 * j], joint_elements[2 * j + 1]);
  fragment.assign(elements, -1);
  std::size_t count = 0;
  for (std::size_t e = 0; e < elements; ++e) {
    const auto root = static_cast<std::size_t>(findRoot(parent, static_cast<std::int32_t>(e)));
    if (fragment[root] < 0) fragment[root] = static_cast<std::int32_t>(count++);
    fragment[e] = fragment[root];
  }
  return count;
}

std::size_t labelFragments(std::size_t node_count, std::span<const std::int32_t> element_nodes,
                           const JointState& joints, std::vector<std::int32_t>& fragment) {
  return labelFragments(node_count, element_nodes, 3, joints.elements, joints.broken, fragment);
}

}  // namespace fdem::solver
