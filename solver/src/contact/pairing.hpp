// The pairing rule of NBS detection, shared by the triangles' and the tetrahedra's detectors
// (detection.cpp, detection3d.cpp; docs/theory.md "Contact"): which two elements may form a couple.
// Internal to solver/src/contact.
#pragma once

#include <cstddef>
#include <cstdint>

#include "fdem/solver/contact/detection.hpp"

namespace fdem::solver::pairing {

// Slot group code: the contact group times 2, plus 1 when the element self-contacts.
template <class Input>
std::int32_t groupCode(const Input& in, std::int32_t element) {
  const auto e = static_cast<std::size_t>(element);
  const std::int32_t self = in.self_contact.empty() ? 0 : (in.self_contact[e] ? 1 : 0);
  return 2 * in.contact_group[e] + self;
}

// Whether element i's list of partners (released joints, or joints not released yet when
// `entry` is joinedPartnerEntry's) holds `entry`.
template <class Input>
bool listsPartner(const Input& in, std::int32_t i, std::int32_t entry) {
  if (in.released_offsets.empty()) return false;
  const auto e = static_cast<std::size_t>(i);
  for (std::int32_t k = in.released_offsets[e]; k < in.released_offsets[e + 1]; ++k)
    if (in.released_partners[static_cast<std::size_t>(k)] == entry) return true;
  return false;
}

// Couples join different groups, or two self-contacting elements of one group that were not
// neighbours in the mesh (no shared node, split copies counting as one; neighbours touch through
// their joints), unless they are the two sides of a released joint. `share_node(i, j)`: the
// element kind's own test.
template <class Input, class ShareNode>
bool mayTouch(const Input& in, std::int32_t i, std::int32_t code_i, std::int32_t j,
              std::int32_t code_j, ShareNode&& share_node) {
  if ((code_i >> 1) != (code_j >> 1)) return true;
  if (!(code_i & code_j & 1)) return false;
  if (in.joined_partners_listed) {
    if (listsPartner(in, i, j)) return true;
    return !listsPartner(in, i, joinedPartnerEntry(j)) && !share_node(i, j);
  }
  return !share_node(i, j) || listsPartner(in, i, j);
}

}  // namespace fdem::solver::pairing
