// Munjiza-NBS contact detection for tetrahedra (PHYSICS.md section 5, docs/theory.md "Contact"):
// bounding spheres binned by a counting sort on cubic cells 2 (r_max + b) wide, 27 cells searched.
#include "fdem/solver/contact/detection3d.hpp"

#include <omp.h>

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "pairing.hpp"

namespace fdem::solver {
namespace {

// Cells are made this much wider than 2 (r_max + b) so that rounding in the cell coordinates can
// never put a kept pair two cells apart (the error is a few ulps of a coordinate below 2^21).
constexpr double kCellMargin = 1e-5;
// Cell coordinates are clamped to [0, kMaxCell]: clamping only merges far cells, it never
// separates two neighbours, so a fragment flown kilometres away costs a crowded border cell, not
// a wrong answer. 21 bits per axis: a cell's three coordinates pack into one 64-bit hash key.
constexpr std::int64_t kMaxCell = (std::int64_t{1} << 21) - 1;
// Above this many cells per binned element the dense grid is mostly empty (a far-away fragment
// stretches the box): the cells are then hashed into a table of 2-4 buckets per element, binned by
// the same counting sort, which keeps the sparse case linear (expected).
constexpr double kDenseCellsPerElement = 4.0;
constexpr double kDenseCellsSlack = 64.0;
// Elements whose bounding radius exceeds this many times the median are binned apart, as in 2D
// (docs/theory.md, "Contact"): the cells follow the others, and each large element searches the
// cells its reach covers.
constexpr double kLargeRadiusFactor = 4.0;

using Sphere = BoundingSphere;

// Centroid and largest centroid-to-node distance. Brute force and NBS both call this, so they
// compare the very same numbers.
Sphere boundingSphere(const DetectionInput3& in, std::int32_t element) {
  const std::int32_t* en = &in.element_nodes[4 * static_cast<std::size_t>(element)];
  std::size_t n[4];
  for (int k = 0; k < 4; ++k) n[k] = 3 * static_cast<std::size_t>(en[k]);
  const double* x = in.x.data();
  Sphere s;
  s.x = (((x[n[0]] + x[n[1]]) + x[n[2]]) + x[n[3]]) * 0.25;
  s.y = (((x[n[0] + 1] + x[n[1] + 1]) + x[n[2] + 1]) + x[n[3] + 1]) * 0.25;
  s.z = (((x[n[0] + 2] + x[n[1] + 2]) + x[n[2] + 2]) + x[n[3] + 2]) * 0.25;
  double r2 = 0.0;
  for (int k = 0; k < 4; ++k) {
    const double dx = x[n[k]] - s.x, dy = x[n[k] + 1] - s.y, dz = x[n[k] + 2] - s.z;
    r2 = std::max(r2, dx * dx + dy * dy + dz * dz);
  }
  s.r = std::sqrt(r2);
  return s;
}

// A sphere with a non-finite centre could never pass the criterion anyway (NaN compares false,
// inf - inf is NaN); leaving it out explicitly keeps it out of the grid bounds too.
bool isFinite(const Sphere& s) {
  return std::isfinite(s.x) && std::isfinite(s.y) && std::isfinite(s.z) && std::isfinite(s.r);
}

// |c_i - c_j| < r_i + r_j + 2b, squared to spare a root per pair; reach <= 0 (a negative buffer)
// keeps nothing rather than flipping sign when squared. The callers form dx, dy, dz and reach in
// the same order of operations, and addition commutes exactly, so every path agrees to the bit.
// No short circuit: the search evaluates it for every slot without a branch.
inline bool closeEnough(double dx, double dy, double dz, double reach) {
  return (reach > 0.0) & (dx * dx + dy * dy + dz * dz < reach * reach);
}

// closeEnough for two slots at once, in the GCC/Clang vector extension (SSE2 on x86-64, NEON on
// ARM, scalar code elsewhere): the same operations lane by lane, so the same bits as the scalar
// test that brute force makes. A lane is all ones where the pair is close enough.
using V2 = double __attribute__((vector_size(16)));
using M2 = std::int64_t __attribute__((vector_size(16)));
inline V2 load2(const double* p) {
  V2 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline V2 broadcast(double v) {
  return V2{v, v};
}
inline M2 closeEnough2(V2 dx, V2 dy, V2 dz, V2 reach) {
  return (reach > 0.0) & (dx * dx + dy * dy + dz * dz < reach * reach);
}

inline std::int32_t groupCode(const DetectionInput3& in, std::int32_t element) {
  return pairing::groupCode(in, element);
}

// Which group codes an element of code `code` may pair with before the node rule: those of other
// groups, and, when it self-contacts, the self-contacting ones of its own (then mayTouch
// decides); that is, every code c with (c | mask) != excluded. Two operations per candidate in the
// search's inner loop instead of a comparison of groups and flags.
struct CodeFilter {
  std::int32_t mask, excluded;
  explicit CodeFilter(std::int32_t code) : mask((code & 1) ^ 1), excluded(code ^ 1) {}
  bool pairs(std::int32_t c) const { return (c | mask) != excluded; }
};

// The 2D rule (pairing.hpp) with the tetrahedra's shared-node test.
inline bool mayTouch(const DetectionInput3& in, std::int32_t i, std::int32_t code_i, std::int32_t j,
                     std::int32_t code_j) {
  return pairing::mayTouch(in, i, code_i, j, code_j, [&](std::int32_t a, std::int32_t b) {
    return tetrahedraShareNode(in.element_nodes, in.node_identity, a, b);
  });
}

inline std::int64_t cellCoord(double v, double lo, double inv_d) {
  const double u = std::floor((v - lo) * inv_d);
  if (!(u > 0.0)) return 0;  // also NaN, from an infinite cell size
  if (u >= static_cast<double>(kMaxCell)) return kMaxCell;
  return static_cast<std::int64_t>(u);
}

// Hashed cells come in blocks of 8 x 4 x 4 that keep their cells next to each other in the table
// (x fastest), so the 27 cells around an element touch at most 8 blocks of memory and a row of 3
// cells along x is mostly one range (it crosses into the next block a quarter of the time); the
// blocks themselves are spread by the splitmix64 finaliser.
constexpr int kBitsX = 3, kBitsY = 2, kBitsZ = 2;
constexpr std::int64_t kMaskX = (std::int64_t{1} << kBitsX) - 1;
constexpr std::int64_t kMaskY = (std::int64_t{1} << kBitsY) - 1;
constexpr std::int64_t kMaskZ = (std::int64_t{1} << kBitsZ) - 1;
constexpr std::size_t kBlockCells = std::size_t{1} << (kBitsX + kBitsY + kBitsZ);
static_assert(kMaskX >= 2 && kMaskY >= 2 && kMaskZ >= 2,
              "3 neighbouring cells must fall in distinct places of their blocks");

// First bucket of the block at block coordinates (bx, by, bz), each below 2^21.
inline std::size_t blockStart(std::int64_t bx, std::int64_t by, std::int64_t bz,
                              std::size_t block_mask) {
  std::uint64_t h = (static_cast<std::uint64_t>(bx) << 42) |
                    (static_cast<std::uint64_t>(by) << 21) | static_cast<std::uint64_t>(bz);
  h ^= h >> 30;
  h *= 0xbf58476d1ce4e5b9ULL;
  h ^= h >> 27;
  h *= 0x94d049bb133111ebULL;
  h ^= h >> 31;
  return (static_cast<std::size_t>(h) & block_mask) * kBlockCells;
}

inline std::size_t inBlock(std::int64_t ix, std::int64_t iy, std::int64_t iz) {
  return static_cast<std::size_t>(((iz & kMaskZ) << (kBitsX + kBitsY)) | ((iy & kMaskY) << kBitsX) |
                                  (ix & kMaskX));
}

inline std::size_t bucketOf(std::int64_t ix, std::int64_t iy, std::int64_t iz,
                            std::size_t block_mask) {
  return blockStart(ix >> kBitsX, iy >> kBitsY, iz >> kBitsZ, block_mask) + inBlock(ix, iy, iz);
}

// The grid's lookups: the cell of a point, the slot ranges around a point or in a box.
struct Grid : NbsGridShape3 {
  std::size_t cellOf(double x, double y, double z) const {
    const std::int64_t ix = cellCoord(x, lo_x, inv_d), iy = cellCoord(y, lo_y, inv_d);
    const std::int64_t iz = cellCoord(z, lo_z, inv_d);
    return dense ? static_cast<std::size_t>((iz * ny + iy) * nx + ix)
                 : bucketOf(ix, iy, iz, block_mask);
  }

  // Calls visit(cell) on each of the 3x3x3 cells (buckets) around (x, y, z), fewer at the grid's
  // border, each once: the search reads the cell's slots and where its later elements start.
  // Hashed: three consecutive cell coordinates differ
  // modulo the block widths, so the 27 cells sit at 27 different places of their blocks: 27
  // different buckets, even when their blocks share a slot of the table. A bucket may also hold
  // elements of unrelated cells (another block in the same slot), which the criterion rejects:
  // they are more than a cell, so more than r_i + r_j + 2b, away.
  template <class Visit>
  void forNeighbours(double x, double y, double z, Visit&& visit) const {
    const std::int64_t ix = cellCoord(x, lo_x, inv_d), iy = cellCoord(y, lo_y, inv_d);
    const std::int64_t iz = cellCoord(z, lo_z, inv_d);
    const std::int64_t x0 = std::max<std::int64_t>(ix - 1, 0), x1 = std::min(ix + 1, nx - 1);
    const std::int64_t y0 = std::max<std::int64_t>(iy - 1, 0), y1 = std::min(iy + 1, ny - 1);
    const std::int64_t z0 = std::max<std::int64_t>(iz - 1, 0), z1 = std::min(iz + 1, nz - 1);
    if (dense) {
      for (std::int64_t cz = z0; cz <= z1; ++cz) {
        for (std::int64_t cy = y0; cy <= y1; ++cy) {
          const auto row = static_cast<std::size_t>((cz * ny + cy) * nx);
          for (auto c = row + static_cast<std::size_t>(x0); c <= row + static_cast<std::size_t>(x1);
               ++c)
            visit(c);
        }
      }
      return;
    }
    // One hash per block (at most 2 x 2 x 2 of them), then the cells' places in their blocks.
    const std::int64_t bx0 = x0 >> kBitsX, bx1 = x1 >> kBitsX;
    const std::int64_t by0 = y0 >> kBitsY, by1 = y1 >> kBitsY;
    const std::int64_t bz0 = z0 >> kBitsZ, bz1 = z1 >> kBitsZ;
    std::size_t start[2][2][2];
    for (std::int64_t a = 0; a <= bz1 - bz0; ++a)
      for (std::int64_t b = 0; b <= by1 - by0; ++b)
        for (std::int64_t c = 0; c <= bx1 - bx0; ++c)
          start[a][b][c] = blockStart(bx0 + c, by0 + b, bz0 + a, block_mask);
    for (std::int64_t cz = z0; cz <= z1; ++cz) {
      const auto a = static_cast<std::size_t>((cz >> kBitsZ) != bz0);
      for (std::int64_t cy = y0; cy <= y1; ++cy) {
        const std::size_t* row = start[a][(cy >> kBitsY) != by0];
        for (std::int64_t cx = x0; cx <= x1; ++cx) {
          visit(row[(cx >> kBitsX) != bx0] + inBlock(cx, cy, cz));
        }
      }
    }
  }

  // Calls visit(begin, end) on slot ranges that hold every element binned in the cells the cube
  // of half-side `reach` around (x, y, z) touches; hashed buckets may repeat or hold unrelated
  // cells (the caller's criterion and deduplication sort them out).
  template <class Visit>
  void forBox(double x, double y, double z, double reach, const std::int32_t* cell_start,
              std::size_t cell_count, Visit&& visit) const {
    const std::int64_t x0 = cellCoord(x - reach, lo_x, inv_d);
    const std::int64_t y0 = cellCoord(y - reach, lo_y, inv_d);
    const std::int64_t z0 = cellCoord(z - reach, lo_z, inv_d);
    const std::int64_t x1 = std::min(cellCoord(x + reach, lo_x, inv_d), nx - 1);
    const std::int64_t y1 = std::min(cellCoord(y + reach, lo_y, inv_d), ny - 1);
    const std::int64_t z1 = std::min(cellCoord(z + reach, lo_z, inv_d), nz - 1);
    // A box wholly beyond the grid (an element that joined after the grid was built, far out):
    // no binned element is near it.
    if (x0 > x1 || y0 > y1 || z0 > z1) return;
    if (dense) {
      for (std::int64_t cz = z0; cz <= z1; ++cz) {
        for (std::int64_t cy = y0; cy <= y1; ++cy) {
          const auto row = static_cast<std::size_t>((cz * ny + cy) * nx);
          visit(cell_start[row + static_cast<std::size_t>(x0)],
                cell_start[row + static_cast<std::size_t>(x1) + 1]);
        }
      }
      return;
    }
    // A box of more cells than the table has buckets: the whole table once is fewer ranges.
    const double cells = static_cast<double>(x1 - x0 + 1) * static_cast<double>(y1 - y0 + 1) *
                         static_cast<double>(z1 - z0 + 1);
    if (cells >= static_cast<double>(cell_count)) {
      visit(cell_start[0], cell_start[cell_count]);
      return;
    }
    // Block by block: one hash each, then a range per row of cells inside the block.
    for (std::int64_t bz = z0 >> kBitsZ; bz <= z1 >> kBitsZ; ++bz) {
      const std::int64_t cz0 = std::max(z0, bz << kBitsZ),
                         cz1 = std::min(z1, (bz << kBitsZ) | kMaskZ);
      for (std::int64_t by = y0 >> kBitsY; by <= y1 >> kBitsY; ++by) {
        const std::int64_t cy0 = std::max(y0, by << kBitsY),
                           cy1 = std::min(y1, (by << kBitsY) | kMaskY);
        for (std::int64_t bx = x0 >> kBitsX; bx <= x1 >> kBitsX; ++bx) {
          const std::int64_t cx0 = std::max(x0, bx << kBitsX),
                             cx1 = std::min(x1, (bx << kBitsX) | kMaskX);
          const std::size_t s = blockStart(bx, by, bz, block_mask);
          for (std::int64_t cz = cz0; cz <= cz1; ++cz)
            for (std::int64_t cy = cy0; cy <= cy1; ++cy)
              visit(cell_start[s + inBlock(cx0, cy, cz)], cell_start[s + inBlock(cx1, cy, cz) + 1]);
        }
      }
    }
  }
};

std::string describeBadIndex(const DetectionInput3& in, std::int32_t element) {
  const std::size_t elements = in.element_nodes.size() / 4;
  if (element < 0 || static_cast<std::size_t>(element) >= elements)
    return "contact detection: active element " + std::to_string(element) + " of " +
           std::to_string(elements);
  return "contact detection: element " + std::to_string(element) + " names a node out of the " +
         std::to_string(in.x.size() / 3) + " given";
}

// Sizes the detector can check in O(1) before it reads anything.
void checkSizes(const DetectionInput3& in) {
  const std::size_t elements = in.element_nodes.size() / 4, nodes = in.x.size() / 3;
  auto fail = [](const char* what) {
    throw std::invalid_argument(std::string("contact detection: ") + what);
  };
  if (in.x.size() % 3 != 0) fail("x must hold 3 coordinates per node");
  if (in.element_nodes.size() % 4 != 0) fail("element_nodes must hold 4 nodes per element");
  if (in.contact_group.size() != elements) fail("contact_group must hold one entry per element");
  if (!in.self_contact.empty() && in.self_contact.size() != elements)
    fail("self_contact must be empty or hold one entry per element");
  if (!in.node_identity.empty() && in.node_identity.size() != nodes)
    fail("node_identity must be empty or hold one entry per node");
  if (!in.released_offsets.empty() &&
      (in.released_offsets.size() != elements + 1 || in.released_offsets.front() != 0 ||
       static_cast<std::size_t>(in.released_offsets.back()) != in.released_partners.size()))
    fail("released_offsets must be empty or element count + 1 offsets into released_partners");
}

}  // namespace

bool mayPair(const DetectionInput3& in, std::int32_t i, std::int32_t j) {
  return mayTouch(in, i, groupCode(in, i), j, groupCode(in, j));
}

// parallel for over the chunks, each one thread's contiguous share of the elements; the team is
// woken by the number of elements the chunks cover. Which chunk a thread runs does not matter: a
// chunk's work and output are fixed. Nothing is thrown inside the parallel region: what a chunk's
// body throws (bad_alloc while an output grows) is kept and rethrown after it.
template <class Body>
void NbsDetector3::forEachChunk(PhaseTimers* timers, const char* label, std::size_t chunks,
                                std::size_t elements, Body&& body) {
  {
    ScopedPhase phase(timers, label);
    const auto count = static_cast<std::ptrdiff_t>(chunks);
#pragma omp parallel for schedule(static) if (elements >= kParallelThreshold)
    for (std::ptrdiff_t c = 0; c < count; ++c) {
      try {
        body(static_cast<std::size_t>(c));
      } catch (...) {
        chunks_[static_cast<std::size_t>(c)].error = std::current_exception();
      }
    }
  }
  std::exception_ptr first;
  for (std::size_t c = 0; c < chunks; ++c)
    if (chunks_[c].error && !first) first = std::exchange(chunks_[c].error, nullptr);
  for (std::size_t c = 0; c < chunks; ++c) chunks_[c].error = nullptr;
  if (first) std::rethrow_exception(first);
}

void NbsDetector3::detect(const DetectionInput3& in, std::vector<Couple>& couples,
                          PhaseTimers* timers) {
  checkSizes(in);
  couples.clear();
  cell_count_ = 0;
  grid_valid_ = false;
  grid_ = {};
  large_.clear();
  large_spheres_.clear();
  large_elements_.clear();
  large_codes_.clear();

  // Searching elements in increasing index, each keeping only partners of larger index, makes
  // every pair tested once and the output come out sorted with no final sort of all couples.
  std::span<const std::int32_t> ids = in.active;
  if (std::adjacent_find(ids.begin(), ids.end(), std::greater_equal<>()) != ids.end()) {
    order_.assign(ids.begin(), ids.end());
    std::sort(order_.begin(), order_.end());
    order_.erase(std::unique(order_.begin(), order_.end()), order_.end());
    ids = order_;
  }
  const std::size_t n = ids.size();
  if (n == 0) return;

  // One chunk per thread; a single one where the loops stay serial, so nothing is gathered.
  const std::size_t chunk_count =
      n < kParallelThreshold ? 1 : static_cast<std::size_t>(std::max(omp_get_max_threads(), 1));
  if (chunks_.size() < chunk_count) chunks_.resize(chunk_count);
  const auto chunkBegin = [&](std::size_t c) { return n * c / chunk_count; };
  sphere_.resize(n);
  cell_of_.resize(n);

  const std::size_t element_count = in.element_nodes.size() / 4;
  const auto node_count = static_cast<std::int64_t>(in.x.size() / 3);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  forEachChunk(timers, "detect.spheres", chunk_count, n, [&](std::size_t c) {
    Bounds k{kInf, kInf, kInf, -kInf, -kInf, -kInf, 0.0, 0, n};  // local: no shared cache line
    for (std::size_t p = chunkBegin(c); p < chunkBegin(c + 1); ++p) {
      const std::int32_t e = ids[p];
      cell_of_[p] = -1;
      if (e < 0 || static_cast<std::size_t>(e) >= element_count) {
        k.bad = std::min(k.bad, p);
        continue;
      }
      const std::int32_t* en = &in.element_nodes[4 * static_cast<std::size_t>(e)];
      if (std::any_of(en, en + 4, [&](std::int32_t v) { return v < 0 || v >= node_count; })) {
        k.bad = std::min(k.bad, p);
        continue;
      }
      const Sphere s = boundingSphere(in, e);
      sphere_[p] = s;
      if (!isFinite(s)) continue;
      cell_of_[p] = 0;
      k.lo_x = std::min(k.lo_x, s.x);
      k.lo_y = std::min(k.lo_y, s.y);
      k.lo_z = std::min(k.lo_z, s.z);
      k.hi_x = std::max(k.hi_x, s.x);
      k.hi_y = std::max(k.hi_y, s.y);
      k.hi_z = std::max(k.hi_z, s.z);
      k.r_max = std::max(k.r_max, s.r);
      ++k.valid;
    }
    chunks_[c].bounds = k;
  });
  Bounds all = chunks_[0].bounds;
  for (std::size_t c = 1; c < chunk_count; ++c) {
    const Bounds& k = chunks_[c].bounds;
    all.lo_x = std::min(all.lo_x, k.lo_x);
    all.lo_y = std::min(all.lo_y, k.lo_y);
    all.lo_z = std::min(all.lo_z, k.lo_z);
    all.hi_x = std::max(all.hi_x, k.hi_x);
    all.hi_y = std::max(all.hi_y, k.hi_y);
    all.hi_z = std::max(all.hi_z, k.hi_z);
    all.r_max = std::max(all.r_max, k.r_max);
    all.valid += k.valid;
    all.bad = std::min(all.bad, k.bad);
  }
  if (all.bad < n) throw std::out_of_range(describeBadIndex(in, ids[all.bad]));

  const double two_b = 2.0 * in.buffer;
  const double r_max_all = all.r_max;
  // Large elements apart (see kLargeRadiusFactor): they leave the grid to the others.
  if (all.valid > 8) {
    radius_work_.clear();
    for (std::size_t p = 0; p < n; ++p)
      if (cell_of_[p] >= 0) radius_work_.push_back(sphere_[p].r);
    const auto middle = radius_work_.begin() + static_cast<std::ptrdiff_t>(radius_work_.size() / 2);
    std::nth_element(radius_work_.begin(), middle, radius_work_.end());
    const double limit = kLargeRadiusFactor * *middle;
    // (A median of 0, mostly collapsed elements, would make every other one large.)
    if (all.r_max > limit && limit > 0.0) {
      double r_small = 0.0;
      for (std::size_t p = 0; p < n; ++p) {
        if (cell_of_[p] < 0) continue;
        if (sphere_[p].r > limit) {
          large_.push_back(p);
          cell_of_[p] = -1;
        } else {
          r_small = std::max(r_small, sphere_[p].r);
        }
      }
      all.r_max = r_small;
      all.valid -= large_.size();
    }
  }
  double d = 2.0 * (all.r_max + in.buffer) * (1.0 + kCellMargin);
  if (!(d > 0.0) && !large_.empty()) {
    // A negative buffer that leaves the others no reach may still leave the large ones some:
    // then everything is binned together, on cells sized by the largest.
    for (std::size_t p : large_) cell_of_[p] = 0;
    all.valid += large_.size();
    all.r_max = r_max_all;
    large_.clear();
    d = 2.0 * (all.r_max + in.buffer) * (1.0 + kCellMargin);
  }
  // No pair can be closer than r_i + r_j + 2b <= d <= 0. (Large elements leave at least half
  // of the others binned.)
  if (all.valid < 2 || !(d > 0.0)) {
    large_.clear();
    return;
  }

  Grid grid{};
  grid.lo_x = all.lo_x;
  grid.lo_y = all.lo_y;
  grid.lo_z = all.lo_z;
  grid.inv_d = 1.0 / d;  // 0 for an infinite buffer: one cell, every pair a candidate
  grid.nx = cellCoord(all.hi_x, grid.lo_x, grid.inv_d) + 1;
  grid.ny = cellCoord(all.hi_y, grid.lo_y, grid.inv_d) + 1;
  grid.nz = cellCoord(all.hi_z, grid.lo_z, grid.inv_d) + 1;
  const auto valid = static_cast<double>(all.valid);
  grid.dense =
      static_cast<double>(grid.nx) * static_cast<double>(grid.ny) * static_cast<double>(grid.nz) <=
      kDenseCellsPerElement * valid + kDenseCellsSlack;
  if (grid.dense) {
    cell_count_ = static_cast<std::size_t>(grid.nx * grid.ny * grid.nz);
  } else {
    cell_count_ = std::bit_ceil(std::max(2 * all.valid, kBlockCells));
    grid.block_mask = cell_count_ / kBlockCells - 1;
  }
  grid_ = grid;
  grid_r_max_ = all.r_max;
  grid_valid_ = true;

  // Work arrays sized here, outside the parallel regions: the passes below only fill them.
  for (std::size_t c = 0; c < chunk_count; ++c) chunks_[c].cursor.resize(cell_count_);
  cell_start_.resize(cell_count_ + 1);
  slot_x_.resize(all.valid);
  slot_y_.resize(all.valid);
  slot_z_.resize(all.valid);
  slot_r_.resize(all.valid);
  slot_element_.resize(all.valid);
  slot_code_.resize(all.valid);

  // Counting sort, one histogram per thread so that the binning runs in parallel yet places each
  // cell's elements in increasing index whatever the thread count: thread c's part of a cell
  // comes after thread c-1's.
  forEachChunk(timers, "detect.count", chunk_count, n, [&](std::size_t c) {
    std::vector<std::int32_t>& count = chunks_[c].cursor;
    std::fill(count.begin(), count.end(), 0);
    for (std::size_t p = chunkBegin(c); p < chunkBegin(c + 1); ++p) {
      if (cell_of_[p] < 0) continue;
      const std::size_t cell = grid.cellOf(sphere_[p].x, sphere_[p].y, sphere_[p].z);
      cell_of_[p] = static_cast<std::int64_t>(cell);
      ++count[cell];
    }
  });
  std::int32_t crowd = 0;  // the most elements in one cell (bucket)
  {
    ScopedPhase phase(timers, "detect.offsets");
    std::int32_t next = 0;
    for (std::size_t cell = 0; cell < cell_count_; ++cell) {
      cell_start_[cell] = next;
      for (std::size_t c = 0; c < chunk_count; ++c) {
        const std::int32_t count = chunks_[c].cursor[cell];
        chunks_[c].cursor[cell] = next;
        next += count;
      }
      crowd = std::max(crowd, next - cell_start_[cell]);
    }
    cell_start_[cell_count_] = next;
  }
  forEachChunk(timers, "detect.bin", chunk_count, n, [&](std::size_t c) {
    std::vector<std::int32_t>& cursor = chunks_[c].cursor;
    for (std::size_t p = chunkBegin(c); p < chunkBegin(c + 1); ++p) {
      if (cell_of_[p] < 0) continue;
      const auto slot = static_cast<std::size_t>(cursor[static_cast<std::size_t>(cell_of_[p])]++);
      const std::int32_t e = ids[p];
      slot_x_[slot] = sphere_[p].x;
      slot_y_[slot] = sphere_[p].y;
      slot_z_[slot] = sphere_[p].z;
      slot_r_[slot] = sphere_[p].r;
      slot_element_[slot] = e;
      slot_code_[slot] = groupCode(in, e);
      // From here on the element's slot: the search reads the element itself from there, next
      // to its neighbours in cache.
      cell_of_[p] = static_cast<std::int64_t>(slot);
    }
  });

  // One element's candidates are at most the slots of its 27 buckets (each visited once), and
  // at most all of them.
  const std::size_t most_candidates =
      std::min(27 * static_cast<std::size_t>(crowd), static_cast<std::size_t>(all.valid));
  for (std::size_t c = 0; c < chunk_count; ++c)
    if (chunks_[c].candidates.size() < most_candidates)
      chunks_[c].candidates.resize(most_candidates);

  // The first thread writes straight into the output, the others append theirs after it: with
  // one thread nothing is copied.
  forEachChunk(timers, "detect.search", chunk_count, n, [&](std::size_t c) {
    std::vector<Couple>& out = c == 0 ? couples : chunks_[c].couples;
    std::int32_t* candidate = chunks_[c].candidates.data();
    const double* sx = slot_x_.data();
    const double* sy = slot_y_.data();
    const double* sz = slot_z_.data();
    const double* sr = slot_r_.data();
    const std::int32_t* se = slot_element_.data();
    const std::int32_t* sc = slot_code_.data();
    const std::int32_t* starts = cell_start_.data();
    // Per cell: its first slot whose element is later than the last one searched there.
    std::int32_t* later = chunks_[c].cursor.data();
    const V2 vb = broadcast(two_b);
    std::copy(starts, starts + cell_count_, later);
    out.clear();
    for (std::size_t p = chunkBegin(c); p < chunkBegin(c + 1); ++p) {
      if (cell_of_[p] < 0) continue;
      const auto me = static_cast<std::size_t>(cell_of_[p]);
      const std::int32_t i = se[me], code = sc[me];
      const double x = sx[me], y = sy[me], z = sz[me], r = sr[me];
      const CodeFilter filter(code);
      const V2 vx = broadcast(x), vy = broadcast(y), vz = broadcast(z), vr = broadcast(r);
      // Every later slot of the 27 cells through the same branch-free test: its index is
      // written, and kept (the count moves on) when it is close enough and of a group it may
      // pair with. About half the slots are too far: a branch per slot would mispredict often.
      std::size_t kept = 0;
      grid.forNeighbours(x, y, z, [&](std::size_t cell) {
        // Only the later elements: a suffix of the cell, from where the earlier searches of this
        // chunk left it (they searched smaller elements, so it only moves on: each slot is
        // stepped over once per chunk, not once per search).
        const std::int32_t end = starts[cell + 1];
        if (starts[cell] == end || se[end - 1] <= i) return;
        std::int32_t begin = later[cell];
        while (se[begin] <= i) ++begin;
        later[cell] = begin;
        std::int32_t s = begin;
        for (; s + 2 <= end; s += 2) {
          const auto q = static_cast<std::size_t>(s);
          const M2 close = closeEnough2(vx - load2(sx + q), vy - load2(sy + q), vz - load2(sz + q),
                                        (vr + load2(sr + q)) + vb);
          candidate[kept] = s;
          kept += (close[0] != 0) & filter.pairs(sc[q]);
          candidate[kept] = s + 1;
          kept += (close[1] != 0) & filter.pairs(sc[q + 1]);
        }
        for (; s < end; ++s) {
          const auto q = static_cast<std::size_t>(s);
          const bool keep =
              closeEnough(x - sx[q], y - sy[q], z - sz[q], r + sr[q] + two_b) & filter.pairs(sc[q]);
          candidate[kept] = s;
          kept += keep;
        }
      });
      // Partners of one group (both self-contacting) through the node and joint rules; slots
      // become elements, sorted.
      std::size_t partners = 0;
      for (std::size_t k = 0; k < kept; ++k) {
        const auto q = static_cast<std::size_t>(candidate[k]);
        const std::int32_t j = se[q];
        if ((sc[q] >> 1) == (code >> 1) && !mayTouch(in, i, code, j, sc[q])) continue;
        candidate[partners++] = j;
      }
      std::sort(candidate, candidate + partners);
      for (std::size_t k = 0; k < partners; ++k) out.push_back({i, candidate[k]});
    }
  });
  {
    ScopedPhase phase(timers, "detect.gather");
    for (std::size_t c = 1; c < chunk_count; ++c)
      couples.insert(couples.end(), chunks_[c].couples.begin(), chunks_[c].couples.end());
  }
  if (!large_.empty()) {
    // Each large element against the binned ones in the cells its reach covers, and against the
    // other large ones; merged into the sorted list.
    ScopedPhase phase(timers, "detect.large");
    large_couples_.clear();
    for (std::size_t a = 0; a < large_.size(); ++a) {
      const std::size_t p = large_[a];
      const std::int32_t i = ids[p], code = groupCode(in, i);
      const Sphere me = sphere_[p];
      large_spheres_.push_back(me);
      large_elements_.push_back(i);
      large_codes_.push_back(code);
      grid.forBox(me.x, me.y, me.z, me.r + all.r_max + two_b, cell_start_.data(), cell_count_,
                  [&](std::int32_t begin, std::int32_t end) {
                    for (std::int32_t s = begin; s < end; ++s) {
                      const auto q = static_cast<std::size_t>(s);
                      const std::int32_t j = slot_element_[q];
                      if (closeEnough(me.x - slot_x_[q], me.y - slot_y_[q], me.z - slot_z_[q],
                                      me.r + slot_r_[q] + two_b) &&
                          mayTouch(in, i, code, j, slot_code_[q]))
                        large_couples_.push_back({std::min(i, j), std::max(i, j)});
                    }
                  });
      for (std::size_t b = a + 1; b < large_.size(); ++b) {
        const std::size_t q = large_[b];
        const std::int32_t j = ids[q];
        const Sphere& other = sphere_[q];
        if (closeEnough(me.x - other.x, me.y - other.y, me.z - other.z, me.r + other.r + two_b) &&
            mayTouch(in, i, code, j, groupCode(in, j)))
          large_couples_.push_back({std::min(i, j), std::max(i, j)});
      }
    }
    std::sort(large_couples_.begin(), large_couples_.end());
    large_couples_.erase(std::unique(large_couples_.begin(), large_couples_.end()),
                         large_couples_.end());
    // Merged through a kept buffer: no allocation once it has grown.
    merged_.resize(couples.size() + large_couples_.size());
    std::merge(couples.begin(), couples.end(), large_couples_.begin(), large_couples_.end(),
               merged_.begin());
    couples.assign(merged_.begin(), merged_.end());
  }
  assert(std::adjacent_find(couples.begin(), couples.end(), std::greater_equal<>()) ==
         couples.end());
}

bool NbsDetector3::detectAround(const DetectionInput3& in, std::span<const std::int32_t> fresh,
                                std::span<const std::int32_t> earlier, double drift,
                                std::vector<Couple>& found) const {
  if (!grid_valid_) return false;
  checkSizes(in);
  const Grid grid{grid_};
  const double two_b = 2.0 * in.buffer;
  // A binned element's nodes moved at most `drift` since: its centroid too, and its radius grew
  // by at most twice that.
  const double widen = 3.0 * drift;
  const std::size_t element_count = in.element_nodes.size() / 4;
  const auto node_count = static_cast<std::int64_t>(in.x.size() / 3);
  auto check = [&](std::int32_t e) {
    bool bad = e < 0 || static_cast<std::size_t>(e) >= element_count;
    for (int k = 0; k < 4 && !bad; ++k) {
      const std::int32_t v = in.element_nodes[4 * static_cast<std::size_t>(e) + k];
      bad = v < 0 || v >= node_count;
    }
    if (bad) throw std::out_of_range(describeBadIndex(in, e));
  };
  for (std::int32_t e : fresh) check(e);
  for (std::int32_t e : earlier) check(e);
  auto keep = [&](std::int32_t i, std::int32_t j) {
    if (mayPair(in, i, j)) found.push_back({std::min(i, j), std::max(i, j)});
  };
  for (std::size_t a = 0; a < fresh.size(); ++a) {
    const std::int32_t i = fresh[a];
    const Sphere me = boundingSphere(in, i);
    if (!isFinite(me)) continue;
    grid.forBox(me.x, me.y, me.z, me.r + grid_r_max_ + two_b + widen, cell_start_.data(),
                cell_count_, [&](std::int32_t begin, std::int32_t end) {
                  for (std::int32_t s = begin; s < end; ++s) {
                    const auto q = static_cast<std::size_t>(s);
                    if (slot_element_[q] != i &&
                        closeEnough(me.x - slot_x_[q], me.y - slot_y_[q], me.z - slot_z_[q],
                                    me.r + slot_r_[q] + two_b + widen))
                      keep(i, slot_element_[q]);
                  }
                });
    for (std::size_t k = 0; k < large_spheres_.size(); ++k) {
      const Sphere& s = large_spheres_[k];
      if (large_elements_[k] != i &&
          closeEnough(me.x - s.x, me.y - s.y, me.z - s.z, me.r + s.r + two_b + widen))
        keep(i, large_elements_[k]);
    }
    // The others that joined since: their spheres now.
    auto testNow = [&](std::int32_t j) {
      const Sphere other = boundingSphere(in, j);
      if (j != i &&
          closeEnough(me.x - other.x, me.y - other.y, me.z - other.z, me.r + other.r + two_b))
        keep(i, j);
    };
    for (std::size_t b = a + 1; b < fresh.size(); ++b) testNow(fresh[b]);
    for (std::int32_t j : earlier) testNow(j);
  }
  return true;
}

std::size_t NbsDetector3::memoryBytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t b = bytes(sphere_) + bytes(cell_of_) + bytes(cell_start_) + bytes(order_) +
                  bytes(slot_x_) + bytes(slot_y_) + bytes(slot_z_) + bytes(slot_r_) +
                  bytes(slot_element_) + bytes(slot_code_) + bytes(chunks_) + bytes(large_) +
                  bytes(large_spheres_) + bytes(large_elements_) + bytes(large_codes_) +
                  bytes(radius_work_) + bytes(large_couples_) + bytes(merged_);
  for (const Chunk& c : chunks_) b += bytes(c.cursor) + bytes(c.couples) + bytes(c.candidates);
  return b;
}

std::vector<Couple> bruteForceCouples(const DetectionInput3& in) {
  const std::size_t n = in.active.size();
  std::vector<Sphere> spheres(n);
  for (std::size_t p = 0; p < n; ++p) spheres[p] = boundingSphere(in, in.active[p]);
  const double two_b = 2.0 * in.buffer;
  std::vector<Couple> couples;
  for (std::size_t p = 0; p < n; ++p) {
    if (!isFinite(spheres[p])) continue;
    const std::int32_t i = in.active[p];
    for (std::size_t q = p + 1; q < n; ++q) {
      const std::int32_t j = in.active[q];
      if (i == j || !isFinite(spheres[q]) || !mayPair(in, i, j)) continue;
      const Sphere& a = spheres[p];
      const Sphere& b = spheres[q];
      if (closeEnough(a.x - b.x, a.y - b.y, a.z - b.z, a.r + b.r + two_b))
        couples.push_back({std::min(i, j), std::max(i, j)});
    }
  }
  std::sort(couples.begin(), couples.end());
  couples.erase(std::unique(couples.begin(), couples.end()), couples.end());
  return couples;
}

}  // namespace fdem::solver
