// Cells of hash grids, one grid per power of two of a feature's size (the analyses' neighbour
// searches over crack joints and mesh edges of graded size): the cell key, its hash, and the
// cell of a point. Private to the postprocess library.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fdem/postprocess/geometry2d.hpp"

namespace fdem::postprocess {

struct LevelCell {
  int level = 0;  // the cell is 2^level wide
  std::int64_t i = 0;
  std::int64_t j = 0;
  bool operator==(const LevelCell&) const = default;
};

// Three cell indices mixed by a 64-bit multiplicative hash (unsigned, so it wraps): std::hash of
// an integer is the identity, which clusters neighbouring cells in the buckets.
inline std::size_t mixCellHash(std::int64_t a, std::int64_t b, std::int64_t c) {
  const std::uint64_t h = (static_cast<std::uint64_t>(a) * 0x9E3779B97F4A7C15ull) ^
                          (static_cast<std::uint64_t>(b) * 0xC2B2AE3D27D4EB4Full) ^
                          (static_cast<std::uint64_t>(c) * 0x165667B19E3779F9ull);
  return static_cast<std::size_t>(h ^ (h >> 29));
}

struct LevelCellHash {
  std::size_t operator()(const LevelCell& k) const { return mixCellHash(k.i, k.j, k.level); }
};

inline LevelCell levelCellOf(int level, const Point2& p) {
  const double width = std::ldexp(1.0, level);
  return {level, static_cast<std::int64_t>(std::floor(p[0] / width)),
          static_cast<std::int64_t>(std::floor(p[1] / width))};
}

}  // namespace fdem::postprocess
