// The partner slots of on-demand joints (detection.hpp's released CSR, one slot per facet that
// may open on each side): an opened joint's two sides are listed as joined, so contact never
// pairs them, and once it is released as partners, so contact pairs them again.
#pragma once

#include <cstdint>
#include <span>
#include <utility>

#include "fdem/solver/contact/detection.hpp"

namespace fdem::solver {

// Lists each side of the joint between elements a and b as joined to the other, in its first free
// slot.
inline void markJoinedPartners(std::span<const std::int32_t> offsets,
                               std::span<std::int32_t> partners, std::int32_t a, std::int32_t b) {
  for (auto [self, other] : {std::pair{a, b}, std::pair{b, a}}) {
    const auto e = static_cast<std::size_t>(self);
    for (std::int32_t s = offsets[e]; s < offsets[e + 1]; ++s) {
      std::int32_t& slot = partners[static_cast<std::size_t>(s)];
      if (slot != kFreePartnerSlot) continue;
      slot = joinedPartnerEntry(other);
      break;
    }
  }
}

// Lists each side of the released joint between a and b as the other's partner, in the slot that
// named it joined (or a free one); true when either was not listed so before.
inline bool markReleasedPartners(std::span<const std::int32_t> offsets,
                                 std::span<std::int32_t> partners, std::int32_t a, std::int32_t b) {
  bool newly = false;
  for (auto [self, other] : {std::pair{a, b}, std::pair{b, a}}) {
    const auto e = static_cast<std::size_t>(self);
    bool listed = false;
    std::int32_t free_slot = -1;
    for (std::int32_t q = offsets[e]; q < offsets[e + 1]; ++q) {
      const std::int32_t p = partners[static_cast<std::size_t>(q)];
      listed = listed || p == other;
      if (free_slot < 0 && (p == kFreePartnerSlot || p == joinedPartnerEntry(other))) free_slot = q;
    }
    if (!listed && free_slot >= 0) {
      partners[static_cast<std::size_t>(free_slot)] = other;
      newly = true;
    }
  }
  return newly;
}

}  // namespace fdem::solver
