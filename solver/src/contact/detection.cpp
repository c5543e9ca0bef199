// Munjiza-NBS contact detection (PHYSICS.md section 5): bounding circles binned by a counting sort
// on a grid of cells 2 (r_max + b) wide, each element searched in the 3x3 cells around its own.
#include "fdem/solver/contact/detection.hpp"

#include <omp.h>

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <functional>
#include <limits>

#include "pairing.hpp"

namespace fdem::solver {
namespace {

// Cells are made this much wider than 2 (r_max + b) so that rounding in the cell coordinates can
// never put a kept pair two cells apart (the error is a few ulps of a coordinate below 2^30).
constexpr double kCellMargin = 1e-5;
// Cell coordinates are clamped here: clamping only merges far cells, it never separates two
// neighbours, so a fragment flown far away costs a crowded border cell, not a wrong answer.
constexpr std::int64_t kMaxCell = std::int64_t{1} << 30;
// Above this many cells per binned element the dense grid is mostly empty (a far-away fragment
// stretches the box): the cells are then hashed into a table of 2-4 buckets per element, binned by
// the same counting sort. That keeps the sparse case linear (expected) where sorting 64-bit cell
// keys would be N log N, and one code path for both.
constexpr std::int64_t kDenseCellsPerElement = 4;
// Elements whose bounding radius exceeds this many times the median are binned apart: the cell
// size follows the others, so a graded mesh (0.09 mm at the impact, 2 mm far away) does not
// crowd thousands of small elements into each cell; each large element then searches the cells
// its reach covers.
constexpr double kLargeRadiusFactor = 4.0;
constexpr std::int64_t kDenseCellsSlack = 16;

struct Circle {
  double x, y, r;
};

// Centroid and largest centroid-to-node distance. Brute force and NBS both call this, so they
// compare the very same numbers.
Circle boundingCircle(const DetectionInput& in, std::int32_t element) {
  const auto e = static_cast<std::size_t>(element);
  const std::size_t a = 2 * static_cast<std::size_t>(in.element_nodes[3 * e]);
  const std::size_t b = 2 * static_cast<std::size_t>(in.element_nodes[3 * e + 1]);
  const std::size_t c = 2 * static_cast<std::size_t>(in.element_nodes[3 * e + 2]);
  const double cx = (in.x[a] + in.x[b] + in.x[c]) / 3.0;
  const double cy = (in.x[a + 1] + in.x[b + 1] + in.x[c + 1]) / 3.0;
  double r2 = 0.0;
  for (const std::size_t n : {a, b, c}) {
    const double dx = in.x[n] - cx, dy = in.x[n + 1] - cy;
    r2 = std::max(r2, dx * dx + dy * dy);
  }
  return {cx, cy, std::sqrt(r2)};
}

// A circle with a non-finite centre could never pass the criterion anyway (NaN compares false,
// inf - inf is NaN); leaving it out explicitly keeps it out of the grid bounds too.
bool isFinite(const Circle& c) {
  return std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.r);
}

// |c_i - c_j| < r_i + r_j + 2b, squared to spare a root per pair; reach <= 0 (a negative buffer)
// keeps nothing rather than flipping sign when squared. dx, dy and reach are formed by the callers
// in the same order of operations, and addition commutes exactly, so both paths agree to the bit.
inline std::int32_t groupCode(const DetectionInput& in, std::int32_t element) {
  return pairing::groupCode(in, element);
}

inline bool mayTouch(const DetectionInput& in, std::int32_t i, std::int32_t code_i, std::int32_t j,
                     std::int32_t code_j) {
  return pairing::mayTouch(in, i, code_i, j, code_j, [&](std::int32_t a, std::int32_t b) {
    return trianglesShareNode(in.element_nodes, in.node_identity, a, b);
  });
}

}  // namespace

bool mayPair(const DetectionInput& in, std::int32_t i, std::int32_t j) {
  return mayTouch(in, i, groupCode(in, i), j, groupCode(in, j));
}

namespace {

inline bool closeEnough(double dx, double dy, double reach) {
  return reach > 0.0 && dx * dx + dy * dy < reach * reach;
}

inline std::int64_t cellCoord(double v, double lo, double inv_d) {
  const double u = std::floor((v - lo) * inv_d);
  if (!(u > 0.0)) return 0;  // also NaN, from an infinite cell size
  if (u >= static_cast<double>(kMaxCell)) return kMaxCell;
  return static_cast<std::int64_t>(u);
}

// Hashed cells come in blocks of 8 x 8 that keep their cells next to each other in the table, so
// the 3x3 cells around an element touch one to four blocks of memory rather than nine random
// places, and a row of 3 cells is mostly one range; the blocks themselves are spread by the
// splitmix64 finaliser. (4 x 4 blocks measured 30 % slower on a mesh with a far fragment.)
constexpr std::int64_t kBlockBits = 3;
constexpr std::int64_t kInBlock = (std::int64_t{1} << kBlockBits) - 1;  // coordinate within a block
constexpr std::size_t kBlockCells = std::size_t{1} << (2 * kBlockBits);
static_assert(kInBlock >= 2, "3 neighbouring cells must fall in distinct places of their blocks");

// First bucket of the block at block coordinates (bx, by).
inline std::size_t blockStart(std::int64_t bx, std::int64_t by, std::size_t block_mask) {
  std::uint64_t h = (static_cast<std::uint64_t>(bx) << 32) | static_cast<std::uint64_t>(by);
  h ^= h >> 30;
  h *= 0xbf58476d1ce4e5b9ULL;
  h ^= h >> 27;
  h *= 0x94d049bb133111ebULL;
  h ^= h >> 31;
  return (static_cast<std::size_t>(h) & block_mask) * kBlockCells;
}

inline std::size_t inBlock(std::int64_t ix, std::int64_t iy) {
  return static_cast<std::size_t>(((iy & kInBlock) << kBlockBits) | (ix & kInBlock));
}

inline std::size_t bucketOf(std::int64_t ix, std::int64_t iy, std::size_t block_mask) {
  return blockStart(ix >> kBlockBits, iy >> kBlockBits, block_mask) + inBlock(ix, iy);
}

// The grid's lookups: a cell of a point, the slot ranges around a point or in a box.
struct Grid : NbsGridShape {
  std::size_t cellOf(double x, double y) const {
    const std::int64_t ix = cellCoord(x, lo_x, inv_d), iy = cellCoord(y, lo_y, inv_d);
    return dense ? static_cast<std::size_t>(iy * nx + ix) : bucketOf(ix, iy, block_mask);
  }

  // Calls visit(begin, end) on slot ranges that together hold every element binned in the 3x3
  // cells around (x, y), each element once. Dense: cells are numbered row by row, so each row of
  // 3 cells is one range. Hashed: a row of cells within one block is one range too, and a row
  // crossing into the next block two. Three consecutive cell coordinates differ modulo the block
  // width, so the 9 cells sit at 9 different places of their blocks: 9 different buckets, even
  // when their blocks share a slot of the table. A bucket may also hold elements of unrelated
  // cells (another block in the same slot), which the criterion rejects.
  template <class Visit>
  void forNeighbours(double x, double y, std::span<const std::int32_t> cell_start,
                     Visit&& visit) const {
    const std::int64_t ix = cellCoord(x, lo_x, inv_d), iy = cellCoord(y, lo_y, inv_d);
    const std::int64_t x0 = std::max<std::int64_t>(ix - 1, 0), x1 = std::min(ix + 1, nx - 1);
    const std::int64_t y0 = std::max<std::int64_t>(iy - 1, 0), y1 = std::min(iy + 1, ny - 1);
    if (dense) {
      for (std::int64_t cy = y0; cy <= y1; ++cy) {
        const auto first = static_cast<std::size_t>(cy * nx + x0);
        const auto last = static_cast<std::size_t>(cy * nx + x1);
        visit(cell_start[first], cell_start[last + 1]);
      }
      return;
    }
    // One hash per block (at most 2 x 2 of them), then per row of cells one range, or two where
    // the row crosses into the next block.
    const std::int64_t bx0 = x0 >> kBlockBits, bx1 = x1 >> kBlockBits;
    const std::int64_t by0 = y0 >> kBlockBits, by1 = y1 >> kBlockBits;
    const std::int64_t split = (bx0 << kBlockBits) | kInBlock;  // the last column of block bx0
    const std::size_t start[2][2] = {
        {blockStart(bx0, by0, block_mask), blockStart(bx1, by0, block_mask)},
        {blockStart(bx0, by1, block_mask), blockStart(bx1, by1, block_mask)}};
    for (std::int64_t cy = y0; cy <= y1; ++cy) {
      const std::size_t* row = start[(cy >> kBlockBits) != by0];
      visit(cell_start[row[0] + inBlock(x0, cy)],
            cell_start[row[0] + inBlock(std::min(x1, split), cy) + 1]);
      if (bx1 != bx0)
        visit(cell_start[row[1] + inBlock(split + 1, cy)],
              cell_start[row[1] + inBlock(x1, cy) + 1]);
    }
  }

  // Calls visit(begin, end) on slot ranges that hold every element binned in the cells the box
  // [x - reach, x + reach] x [y - reach, y + reach] touches; hashed buckets may repeat or hold
  // unrelated cells (the caller's criterion and deduplication sort them out).
  template <class Visit>
  void forBox(double x, double y, double reach, std::span<const std::int32_t> cell_start,
              Visit&& visit) const {
    const std::int64_t x0 = cellCoord(x - reach, lo_x, inv_d);
    const std::int64_t y0 = cellCoord(y - reach, lo_y, inv_d);
    const std::int64_t x1 = std::min(cellCoord(x + reach, lo_x, inv_d), nx - 1);
    const std::int64_t y1 = std::min(cellCoord(y + reach, lo_y, inv_d), ny - 1);
    // A box wholly beyond the grid (an element that joined after the grid was built, far out):
    // no binned element is near it.
    if (x0 > x1 || y0 > y1) return;
    for (std::int64_t cy = y0; cy <= y1; ++cy) {
      if (dense) {
        visit(cell_start[static_cast<std::size_t>(cy * nx + x0)],
              cell_start[static_cast<std::size_t>(cy * nx + x1) + 1]);
        continue;
      }
      for (std::int64_t cx = x0; cx <= x1; ++cx) {
        const std::size_t b = bucketOf(cx, cy, block_mask);
        visit(cell_start[b], cell_start[b + 1]);
      }
    }
  }
};

// parallelFor over the chunks, each one thread's contiguous share of the elements; the team is
// woken by the number of elements the chunks cover (parallelFor would count the few chunks and
// stay serial). Which chunk a thread runs does not matter: a chunk's work and output are fixed.
template <class Body>
void forEachChunk(PhaseTimers* timers, const char* label, std::size_t chunks, std::size_t elements,
                  Body&& body) {
  ScopedPhase phase(timers, label);
  const auto count = static_cast<std::ptrdiff_t>(chunks);
#pragma omp parallel for schedule(static) if (elements >= kParallelThreshold)
  for (std::ptrdiff_t c = 0; c < count; ++c) body(static_cast<std::size_t>(c));
}

}  // namespace

void NbsDetector::detect(const DetectionInput& in, std::vector<Couple>& couples,
                         PhaseTimers* timers) {
  couples.clear();
  cell_count_ = 0;
  grid_valid_ = false;
  large_slots_.clear();

  // Searching elements in increasing index, each keeping only partners of larger index, makes
  // every pair tested once and the output come out sorted with no final sort of all couples
  // (at 1M elements that sort would cost more than the whole search).
  std::span<const std::int32_t> ids = in.active;
  if (std::adjacent_find(ids.begin(), ids.end(), std::greater_equal<>()) != ids.end()) {
    order_.assign(ids.begin(), ids.end());
    std::sort(order_.begin(), order_.end());
    order_.erase(std::unique(order_.begin(), order_.end()), order_.end());
    ids = order_;
  }
  const std::size_t n = ids.size();
  if (n < 2) return;

  // One chunk per thread; a single one where the loops stay serial, so nothing is gathered.
  const std::size_t chunk_count =
      n < kParallelThreshold ? 1 : static_cast<std::size_t>(std::max(omp_get_max_threads(), 1));
  if (chunks_.size() < chunk_count) chunks_.resize(chunk_count);
  const auto chunkBegin = [&](std::size_t c) { return n * c / chunk_count; };
  centre_.resize(2 * n);
  radius_.resize(n);
  cell_of_.resize(n);

  constexpr double kInf = std::numeric_limits<double>::infinity();
  forEachChunk(timers, "detect.circles", chunk_count, n, [&](std::size_t c) {
    Bounds k{kInf, kInf, -kInf, -kInf, 0.0, 0};  // local: no cache line shared with a neighbour
    for (std::size_t p = chunkBegin(c); p < chunkBegin(c + 1); ++p) {
      const Circle circle = boundingCircle(in, ids[p]);
      centre_[2 * p] = circle.x;
      centre_[2 * p + 1] = circle.y;
      radius_[p] = circle.r;
      const bool valid = isFinite(circle);
      cell_of_[p] = valid ? 0 : -1;
      if (!valid) continue;
      k.lo_x = std::min(k.lo_x, circle.x);
      k.lo_y = std::min(k.lo_y, circle.y);
      k.hi_x = std::max(k.hi_x, circle.x);
      k.hi_y = std::max(k.hi_y, circle.y);
      k.r_max = std::max(k.r_max, circle.r);
      ++k.valid;
    }
    chunks_[c].bounds = k;
  });
  Bounds all = chunks_[0].bounds;
  for (std::size_t c = 1; c < chunk_count; ++c) {
    const Bounds& k = chunks_[c].bounds;
    all.lo_x = std::min(all.lo_x, k.lo_x);
    all.lo_y = std::min(all.lo_y, k.lo_y);
    all.hi_x = std::max(all.hi_x, k.hi_x);
    all.hi_y = std::max(all.hi_y, k.hi_y);
    all.r_max = std::max(all.r_max, k.r_max);
    all.valid += k.valid;
  }
  const double two_b = 2.0 * in.buffer;
  // Large elements apart (see kLargeRadiusFactor): they leave the grid to the others.
  large_.clear();
  if (all.valid > 8) {
    radius_work_.clear();
    for (std::size_t p = 0; p < n; ++p)
      if (cell_of_[p] >= 0) radius_work_.push_back(radius_[p]);
    const auto middle = radius_work_.begin() + static_cast<std::ptrdiff_t>(radius_work_.size() / 2);
    std::nth_element(radius_work_.begin(), middle, radius_work_.end());
    const double limit = kLargeRadiusFactor * *middle;
    if (all.r_max > limit) {
      double r_small = 0.0;
      for (std::size_t p = 0; p < n; ++p) {
        if (cell_of_[p] < 0) continue;
        if (radius_[p] > limit) {
          large_.push_back(p);
          cell_of_[p] = -1;
        } else {
          r_small = std::max(r_small, radius_[p]);
        }
      }
      all.r_max = r_small;
      all.valid -= large_.size();
    }
  }
  const double d = 2.0 * (all.r_max + in.buffer) * (1.0 + kCellMargin);
  // No pair can be closer than r_i + r_j + 2b <= d <= 0.
  if (all.valid < 2 || !(d > 0.0)) return;

  Grid grid{};
  grid.lo_x = all.lo_x;
  grid.lo_y = all.lo_y;
  grid.inv_d = 1.0 / d;  // 0 for an infinite buffer: one cell, every pair a candidate
  grid.nx = cellCoord(all.hi_x, grid.lo_x, grid.inv_d) + 1;
  grid.ny = cellCoord(all.hi_y, grid.lo_y, grid.inv_d) + 1;
  const auto valid = static_cast<std::int64_t>(all.valid);
  grid.dense = grid.nx * grid.ny <= kDenseCellsPerElement * valid + kDenseCellsSlack;
  if (grid.dense) {
    cell_count_ = static_cast<std::size_t>(grid.nx * grid.ny);
  } else {
    cell_count_ = std::bit_ceil(std::max(static_cast<std::size_t>(2 * valid), kBlockCells));
    grid.block_mask = cell_count_ / kBlockCells - 1;
  }

  grid_ = grid;
  grid_r_max_ = all.r_max;
  grid_valid_ = true;

  // Counting sort, one histogram per thread so that the binning runs in parallel yet places each
  // cell's elements in increasing index whatever the thread count: thread c's part of a cell
  // comes after thread c-1's.
  forEachChunk(timers, "detect.count", chunk_count, n, [&](std::size_t c) {
    std::vector<std::int32_t>& count = chunks_[c].cursor;
    count.assign(cell_count_, 0);
    for (std::size_t p = chunkBegin(c); p < chunkBegin(c + 1); ++p) {
      if (cell_of_[p] < 0) continue;
      const std::size_t cell = grid.cellOf(centre_[2 * p], centre_[2 * p + 1]);
      cell_of_[p] = static_cast<std::int64_t>(cell);
      ++count[cell];
    }
  });
  {
    ScopedPhase phase(timers, "detect.offsets");
    cell_start_.resize(cell_count_ + 1);
    std::int32_t next = 0;
    for (std::size_t cell = 0; cell < cell_count_; ++cell) {
      cell_start_[cell] = next;
      for (std::size_t c = 0; c < chunk_count; ++c) {
        const std::int32_t count = chunks_[c].cursor[cell];
        chunks_[c].cursor[cell] = next;
        next += count;
      }
    }
    cell_start_[cell_count_] = next;
  }
  slots_.resize(all.valid);
  forEachChunk(timers, "detect.bin", chunk_count, n, [&](std::size_t c) {
    std::vector<std::int32_t>& cursor = chunks_[c].cursor;
    for (std::size_t p = chunkBegin(c); p < chunkBegin(c + 1); ++p) {
      if (cell_of_[p] < 0) continue;
      const std::int32_t slot = cursor[static_cast<std::size_t>(cell_of_[p])]++;
      const std::int32_t e = ids[p];
      slots_[static_cast<std::size_t>(slot)] = {centre_[2 * p], centre_[2 * p + 1], radius_[p], e,
                                                groupCode(in, e)};
      // From here on the element's slot: the search reads the element itself from there, next
      // to its neighbours in cache, not from five arrays in element order.
      cell_of_[p] = slot;
    }
  });

  // The first thread writes straight into the output, the others append theirs after it: with
  // one thread nothing is copied.
  forEachChunk(timers, "detect.search", chunk_count, n, [&](std::size_t c) {
    std::vector<Couple>& out = c == 0 ? couples : chunks_[c].couples;
    std::vector<Couple>& candidates = chunks_[c].candidates;
    out.clear();
    for (std::size_t p = chunkBegin(c); p < chunkBegin(c + 1); ++p) {
      if (cell_of_[p] < 0) continue;
      const Slot& me = slots_[static_cast<std::size_t>(cell_of_[p])];
      const std::int32_t i = me.element, group = me.group;
      const double x = me.x, y = me.y, r = me.r;
      std::size_t kept = 0;
      grid.forNeighbours(x, y, cell_start_, [&](std::int32_t begin, std::int32_t end) {
        const auto range = std::span(slots_).subspan(begin, end - begin);
        if (candidates.size() < kept + range.size()) candidates.resize(kept + range.size());
        for (const Slot& s : range)
          if (s.element > i && closeEnough(x - s.x, y - s.y, r + s.r + two_b) &&
              mayTouch(in, i, group, s.element, s.group))
            candidates[kept++] = {i, s.element};
      });
      const auto first = candidates.begin(), last = first + static_cast<std::ptrdiff_t>(kept);
      std::sort(first, last);
      out.insert(out.end(), first, last);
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
      const double x = centre_[2 * p], y = centre_[2 * p + 1], r = radius_[p];
      large_slots_.push_back({x, y, r, i, code});
      grid.forBox(x, y, r + all.r_max + two_b, cell_start_,
                  [&](std::int32_t begin, std::int32_t end) {
                    for (const Slot& s : std::span(slots_).subspan(begin, end - begin))
                      if (closeEnough(x - s.x, y - s.y, r + s.r + two_b) &&
                          mayTouch(in, i, code, s.element, s.group))
                        large_couples_.push_back({std::min(i, s.element), std::max(i, s.element)});
                  });
      for (std::size_t b = a + 1; b < large_.size(); ++b) {
        const std::size_t q = large_[b];
        const std::int32_t j = ids[q];
        if (closeEnough(x - centre_[2 * q], y - centre_[2 * q + 1], r + radius_[q] + two_b) &&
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

bool NbsDetector::detectAround(const DetectionInput& in, std::span<const std::int32_t> fresh,
                               std::span<const std::int32_t> earlier, double drift,
                               std::vector<Couple>& found) const {
  if (!grid_valid_) return false;
  const Grid grid{grid_};
  const double two_b = 2.0 * in.buffer;
  // A binned element's nodes moved at most `drift` since: its centroid too, and its radius grew
  // by at most twice that.
  const double widen = 3.0 * drift;
  auto keep = [&](std::int32_t i, std::int32_t j) {
    if (mayPair(in, i, j)) found.push_back({std::min(i, j), std::max(i, j)});
  };
  for (std::size_t a = 0; a < fresh.size(); ++a) {
    const std::int32_t i = fresh[a];
    const Circle me = boundingCircle(in, i);
    if (!isFinite(me)) continue;
    auto test = [&](const Slot& s) {
      if (s.element != i && closeEnough(me.x - s.x, me.y - s.y, me.r + s.r + two_b + widen))
        keep(i, s.element);
    };
    grid.forBox(me.x, me.y, me.r + grid_r_max_ + two_b + widen, cell_start_,
                [&](std::int32_t begin, std::int32_t end) {
                  for (const Slot& s : std::span(slots_).subspan(begin, end - begin)) test(s);
                });
    for (const Slot& s : large_slots_) test(s);
    // The others that joined since: their circles now.
    auto testNow = [&](std::int32_t j) {
      const Circle other = boundingCircle(in, j);
      if (closeEnough(me.x - other.x, me.y - other.y, me.r + other.r + two_b)) keep(i, j);
    };
    for (std::size_t b = a + 1; b < fresh.size(); ++b) testNow(fresh[b]);
    for (std::int32_t j : earlier) testNow(j);
  }
  return true;
}

std::size_t NbsDetector::memoryBytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t b = bytes(centre_) + bytes(radius_) + bytes(cell_of_) + bytes(cell_start_) +
                  bytes(order_) + bytes(slots_) + bytes(large_) + bytes(radius_work_) +
                  bytes(large_couples_) + bytes(merged_) + bytes(chunks_) + bytes(large_slots_);
  for (const Chunk& c : chunks_) b += bytes(c.cursor) + bytes(c.couples) + bytes(c.candidates);
  return b;
}

std::vector<Couple> bruteForceCouples(const DetectionInput& in) {
  const std::size_t n = in.active.size();
  std::vector<Circle> circles(n);
  for (std::size_t p = 0; p < n; ++p) circles[p] = boundingCircle(in, in.active[p]);
  const double two_b = 2.0 * in.buffer;
  std::vector<Couple> couples;
  for (std::size_t p = 0; p < n; ++p) {
    if (!isFinite(circles[p])) continue;
    const std::int32_t i = in.active[p];
    for (std::size_t q = p + 1; q < n; ++q) {
      const std::int32_t j = in.active[q];
      if (!isFinite(circles[q]) || !mayTouch(in, i, groupCode(in, i), j, groupCode(in, j)))
        continue;
      const Circle& a = circles[p];
      const Circle& b = circles[q];
      if (closeEnough(a.x - b.x, a.y - b.y, a.r + b.r + two_b))
        couples.push_back({std::min(i, j), std::max(i, j)});
    }
  }
  std::sort(couples.begin(), couples.end());
  couples.erase(std::unique(couples.begin(), couples.end()), couples.end());
  return couples;
}

}  // namespace fdem::solver
