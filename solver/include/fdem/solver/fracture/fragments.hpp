// Fragments: connected components of elements over shared nodes and unbroken joints, by
// union-find in linear time (PHYSICS.md section 8).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "fdem/solver/fracture/joints.hpp"

namespace fdem::solver {

// fragment[e] for every element, numbered 0.. in the order of each fragment's lowest element;
// returns the number of fragments. Elements of different bodies that share no node (the
// impactor) are fragments of their own.
std::size_t labelFragments(std::size_t node_count, std::span<const std::int32_t> element_nodes,
                           const JointState& joints, std::vector<std::int32_t>& fragment);
// The same for any element kind: nodes_per_element ids per element, and the joints' two elements
// each ([2 n]) with their broken state ([n]; 0 intact joins the two).
std::size_t labelFragments(std::size_t node_count, std::span<const std::int32_t> element_nodes,
                           int nodes_per_element, std::span<const std::int32_t> joint_elements,
                           std::span<const std::uint8_t> joint_broken,
                           std::vector<std::int32_t>& fragment);

}  // namespace fdem::solver
