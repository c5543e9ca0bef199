// Contact detection for 4-node tetrahedra, the 3D form of NbsDetector (PHYSICS.md section 5):
// bounding spheres binned on cubic cells 2 (r_max + b) wide, each searched in its 3x3x3 cells.
#pragma once

#include <cstddef>
#include <cstdint>
#include <exception>
#include <span>
#include <vector>

#include "fdem/solver/contact/detection.hpp"
#include "fdem/solver/parallel.hpp"

namespace fdem::solver {

// What detection reads, field for field the 2D DetectionInput's with 3 coordinates per node and
// 4 nodes per element; the released-joint CSR and joined_partners_listed have its semantics too.
struct DetectionInput3 {
  std::span<const double> x;                    // m, node coordinates, 3 per node
  std::span<const std::int32_t> element_nodes;  // 4 per element
  std::span<const std::int32_t> active;         // elements that may touch (surface, cracked)
  std::span<const std::int32_t> contact_group;  // per element: couples only across groups...
  double buffer = 0.0;                          // m, b
  std::span<const std::uint8_t> self_contact;   // ...or of self-contacting elements (1) of one
                                                // group sharing no node; empty: none
  // Per node: the mesh node it copies (split copies count as shared); empty: the node ids.
  std::span<const std::int32_t> node_identity;
  // Per element (CSR, element count + 1 offsets, non-decreasing): partners that may pair although
  // they share a mesh node (the other side of a released joint); kFreePartnerSlot entries are
  // ignored. Empty: none. With joined_partners_listed, joinedPartnerEntry(other) names the other
  // side of a joint not released yet, which never pairs.
  std::span<const std::int32_t> released_offsets;
  std::span<const std::int32_t> released_partners;
  // On demand: two self-contacting elements pair unless they share a current node or are the two
  // sides of a joint not released yet (node_identity then empty).
  bool joined_partners_listed = false;
};

// Whether tetrahedra i and j share a node; with `identity` (per node: the mesh node it copies)
// split copies count as one node.
inline bool tetrahedraShareNode(std::span<const std::int32_t> element_nodes,
                                std::span<const std::int32_t> identity, std::int32_t i,
                                std::int32_t j) {
  const std::int32_t* a = &element_nodes[4 * static_cast<std::size_t>(i)];
  const std::int32_t* b = &element_nodes[4 * static_cast<std::size_t>(j)];
  auto id = [&](std::int32_t n) {
    return identity.empty() ? n : identity[static_cast<std::size_t>(n)];
  };
  for (int p = 0; p < 4; ++p)
    for (int q = 0; q < 4; ++q)
      if (id(a[p]) == id(b[q])) return true;
  return false;
}

// A tetrahedron's bounding sphere: its centroid and largest centroid-to-node distance.
struct BoundingSphere {
  double x = 0, y = 0, z = 0;  // m
  double r = 0;                // m
};

// Whether tetrahedra i and j may pair at all, whatever their distance: the detector's own rule
// (different contact groups, or self-contact without a shared node or joint between them).
bool mayPair(const DetectionInput3& in, std::int32_t i, std::int32_t j);

// Where a detection's cells lie: cubes of side 1 / inv_d from (lo_x, lo_y, lo_z), nx by ny by nz,
// numbered x fastest (dense) or hashed in blocks into a table (block_mask + 1 blocks).
struct NbsGridShape3 {
  double lo_x = 0, lo_y = 0, lo_z = 0, inv_d = 0;
  std::int64_t nx = 0, ny = 0, nz = 0;
  bool dense = true;
  std::size_t block_mask = 0;
};

// Keeps its work arrays between calls: after the first few detections it allocates nothing.
// Throws std::invalid_argument / std::out_of_range, before any couple is written, on spans of
// inconsistent sizes or indices out of range; never from inside a parallel region.
class NbsDetector3 {
 public:
  // Couples (sorted, unique, first < second) of active elements that may touch (mayPair) whose
  // bounding spheres (centroid, largest centroid-to-node distance) are closer than 2b, i.e. centres
  // closer than r_i + r_j + 2b. Elements with a non-finite coordinate touch nothing. The same
  // couples whatever the thread count.
  void detect(const DetectionInput3& in, std::vector<Couple>& couples,
              PhaseTimers* timers = nullptr);

  // As NbsDetector::detectAround: couples of `fresh` (elements that joined the search since the
  // last detect()) with the elements binned then, whose spheres of then are widened by `drift`
  // (m, how far their nodes may have moved since), with each other and with `earlier`; a superset
  // of what detect() would now give them. Appends to `found`, in no order, possibly repeated.
  // False when the last detect() binned nothing (then detect again).
  bool detectAround(const DetectionInput3& in, std::span<const std::int32_t> fresh,
                    std::span<const std::int32_t> earlier, double drift,
                    std::vector<Couple>& found) const;

  std::size_t cellCount() const { return cell_count_; }         // grid cells of the last detection
  bool lastGridDense() const { return grid_.dense; }            // false: the cells were hashed
  std::size_t lastLargeCount() const { return large_.size(); }  // elements binned apart

  // What detectAround() reads of the last detection: its grid, its cells' starts and the spheres
  // it binned. The other arrays are scratch that detect() fills.
  template <class Archive>
  void serializeState(Archive& ar) {
    ar.io(grid_, grid_r_max_, grid_valid_, cell_count_, cell_start_, slot_x_, slot_y_, slot_z_,
          slot_r_, slot_element_, slot_code_, large_spheres_, large_elements_, large_codes_);
  }
  // Bytes held by its work arrays (capacities), for the solver's memory figure.
  std::size_t memoryBytes() const;

 private:
  using Sphere = BoundingSphere;
  // Box of the centroids, largest radius and count of the elements that can be binned, and the
  // first element (position in the sorted active list) naming an index out of range, if any.
  struct Bounds {
    double lo_x, lo_y, lo_z, hi_x, hi_y, hi_z, r_max;
    std::size_t valid;
    std::size_t bad;
  };
  // Per-thread part of the passes, a cache line of its own.
  struct alignas(64) Chunk {
    Bounds bounds;
    // Per cell: its count, then where its next slot goes, then where its elements later than the
    // last one searched start.
    std::vector<std::int32_t> cursor;
    std::vector<Couple> couples;           // found by this thread (the first writes to the output)
    std::vector<std::int32_t> candidates;  // one element's partners (slots, then elements)
    std::exception_ptr error;              // what escaped this chunk's body (bad_alloc)
  };
  template <class Body>
  void forEachChunk(PhaseTimers* timers, const char* label, std::size_t chunks,
                    std::size_t elements, Body&& body);

  std::vector<Sphere> sphere_;  // per active element (sorted order)
  std::vector<std::int64_t> cell_of_;
  std::vector<std::int32_t> cell_start_, order_;
  std::size_t cell_count_ = 0;
  // The binned elements in cell order, one array per field: the search's distance test reads
  // four doubles per candidate and nothing else.
  std::vector<double> slot_x_, slot_y_, slot_z_, slot_r_;
  std::vector<std::int32_t> slot_element_;
  std::vector<std::int32_t> slot_code_;  // contact group times 2, plus 1 when self-contacting
  NbsGridShape3 grid_;
  double grid_r_max_ = 0;  // m, the largest radius binned in the grid
  bool grid_valid_ = false;
  std::vector<Chunk> chunks_;  // per thread
  // Elements far larger than the median, searched apart, and what they found.
  std::vector<std::size_t> large_;
  std::vector<Sphere> large_spheres_;
  std::vector<std::int32_t> large_elements_, large_codes_;
  std::vector<double> radius_work_;
  std::vector<Couple> large_couples_, merged_;
};

// The same couples by testing every pair: O(N^2), for tests.
std::vector<Couple> bruteForceCouples(const DetectionInput3& in);

}  // namespace fdem::solver
