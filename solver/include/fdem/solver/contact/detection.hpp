// Contact detection, Munjiza's no-binary-search (NBS) idea: bin element bounding circles on a
// grid of cells of size d = 2 (r_max + b), test each element against its own and neighbouring
// cells; linear in the number of elements. Re-run only when the buffer b is used up.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "fdem/solver/parallel.hpp"

namespace fdem::solver {

// A candidate contact couple of two elements, first < second.
struct Couple {
  std::int32_t first = 0;
  std::int32_t second = 0;
  friend bool operator==(const Couple&, const Couple&) = default;
  friend auto operator<=>(const Couple&, const Couple&) = default;
};

struct DetectionInput {
  std::span<const double> x;                    // m, node coordinates, 2 per node
  std::span<const std::int32_t> element_nodes;  // 3 per element
  std::span<const std::int32_t> active;         // elements that may touch (e.g. surface elements)
  std::span<const std::int32_t> contact_group;  // per element: couples only across groups...
  double buffer = 0.0;                          // m, b
  std::span<const std::uint8_t> self_contact;   // ...or of self-contacting elements (1) of one
                                                // group sharing no node; empty: none
  // Per node: the mesh node it copies (split copies count as shared); empty: the node ids.
  std::span<const std::int32_t> node_identity;
  // Per element (CSR): partners that may pair although they share a mesh node (the other side of
  // a released joint); kFreePartnerSlot entries are ignored. Empty: none. With
  // joined_partners_listed, joinedPartnerEntry(other) names the other side of a joint not
  // released yet, which never pairs.
  std::span<const std::int32_t> released_offsets;
  std::span<const std::int32_t> released_partners;
  // On demand: two self-contacting elements pair unless they share a current node or are the two
  // sides of a joint not released yet (node_identity then empty). Elements of a vertex's fan that
  // a crack separated there share no node any more and must not pass through each other.
  bool joined_partners_listed = false;
};

// Whether triangles i and j share a node; with `identity` (per node: the mesh node it copies) split
// copies count as one node.
inline bool trianglesShareNode(std::span<const std::int32_t> element_nodes,
                               std::span<const std::int32_t> identity, std::int32_t i,
                               std::int32_t j) {
  const std::int32_t* a = &element_nodes[3 * static_cast<std::size_t>(i)];
  const std::int32_t* b = &element_nodes[3 * static_cast<std::size_t>(j)];
  auto id = [&](std::int32_t n) {
    return identity.empty() ? n : identity[static_cast<std::size_t>(n)];
  };
  for (int p = 0; p < 3; ++p)
    for (int q = 0; q < 3; ++q)
      if (id(a[p]) == id(b[q])) return true;
  return false;
}

// An entry of DetectionInput::released_partners: a free slot, or the other side of a joint not
// released yet (on demand; never pairs), told apart from a released partner's element index.
inline constexpr std::int32_t kFreePartnerSlot = -1;
constexpr std::int32_t joinedPartnerEntry(std::int32_t other) {
  return -(other + 2);
}

// Whether elements i and j may pair at all, whatever their distance: the detector's own rule
// (different contact groups, or self-contact without a shared node or joint between them).
bool mayPair(const DetectionInput& in, std::int32_t i, std::int32_t j);

// Where a detection's cells lie: square cells of side 1 / inv_d from (lo_x, lo_y), nx by ny,
// numbered row by row (dense) or hashed in blocks into a table (block_mask + 1 blocks).
struct NbsGridShape {
  double lo_x = 0, lo_y = 0, inv_d = 0;
  std::int64_t nx = 0, ny = 0;
  bool dense = true;
  std::size_t block_mask = 0;
};

// Keeps its work arrays between calls: after the first few detections it allocates nothing.
class NbsDetector {
 public:
  // Couples (sorted, unique) of active elements that may touch (different contact groups, or two
  // self-contacting elements sharing no node) whose bounding circles (centroid, largest
  // centroid-to-node distance) are closer than 2b.
  void detect(const DetectionInput& in, std::vector<Couple>& couples,
              PhaseTimers* timers = nullptr);

  // Couples of `fresh` (elements that joined the search since the last detect(), in `in.active`
  // now) with the elements binned then, with each other and with `earlier` (those that joined
  // before them since then), by the same criterion; the binned elements' circles are those of
  // then, widened by `drift` (m, how far their nodes may have moved since). A superset of the
  // couples that detect() would now give them, until the next detect(). Appends to `found`, in
  // no order. False when the last detect() binned nothing (then detect again).
  bool detectAround(const DetectionInput& in, std::span<const std::int32_t> fresh,
                    std::span<const std::int32_t> earlier, double drift,
                    std::vector<Couple>& found) const;

  std::size_t cellCount() const { return cell_count_; }  // grid cells of the last detection
  // What detectAround() reads of the last detection (checkpoint.hpp): its grid, its cells'
  // starts and the circles it binned. The other arrays are scratch that detect() fills.
  template <class Archive>
  void serializeState(Archive& ar) {
    ar.io(grid_, grid_r_max_, grid_valid_, cell_count_, cell_start_, slots_, large_slots_);
  }
  // Bytes held by its work arrays (capacities), for the solver's memory figure.
  std::size_t memoryBytes() const;

 private:
  std::vector<double> centre_;  // 2 per active element
  std::vector<double> radius_;  // per active element
  std::vector<std::int64_t> cell_of_;
  std::vector<std::int32_t> cell_start_, order_;
  std::size_t cell_count_ = 0;

  // One binned element, what the search reads: contiguous in cell order.
  struct Slot {
    double x, y;  // m, centroid
    double r;     // m, bounding radius
    std::int32_t element, group;
  };
  // Box of the centroids, largest radius and count of the elements that can be binned.
  struct Bounds {
    double lo_x, lo_y, hi_x, hi_y, r_max;
    std::size_t valid;
  };
  // Per-thread part of the passes, a cache line of its own.
  struct alignas(64) Chunk {
    Bounds bounds;
    std::vector<std::int32_t> cursor;  // per cell: its count, then where its next slot goes
    std::vector<Couple> couples;       // found by this thread (the first writes to the output)
    std::vector<Couple> candidates;    // one element's partners before sorting
  };
  // The last detection's grid (the search's cells), for detectAround: its shape, the largest
  // radius it binned, and whether it binned anything.
  NbsGridShape grid_;
  double grid_r_max_ = 0;
  bool grid_valid_ = false;
  std::vector<Slot> slots_;        // per binned element
  std::vector<Slot> large_slots_;  // the large elements, searched apart
  std::vector<Chunk> chunks_;      // per thread
  // Elements far larger than the median, searched apart, and what they found.
  std::vector<std::size_t> large_;
  std::vector<double> radius_work_;
  std::vector<Couple> large_couples_, merged_;
};

// The same couples by testing every pair: O(N^2), for tests.
std::vector<Couple> bruteForceCouples(const DetectionInput& in);

}  // namespace fdem::solver
