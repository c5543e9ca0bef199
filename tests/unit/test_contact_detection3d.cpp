// 3D NBS contact detection (tetrahedra) against the O(N^2) reference on uniform, clustered, sparse
// and mixed-size clouds and a plate's surface layer; pairing rules, threads, allocation.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

#include "../common/allocation_counter.hpp"
#include "fdem/solver/checkpoint.hpp"
#include "fdem/solver/contact/detection3d.hpp"

namespace fdem::solver {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Layout {
  std::vector<double> x;
  std::vector<std::int32_t> nodes, active, group, identity, released_offsets, released_partners;
  std::vector<std::uint8_t> self;
  double buffer = 0.0;
  bool joined_listed = false;

  // A tetrahedron whose corners lie at random directions, 0.6 to 1 times `size` from (cx, cy, cz).
  std::int32_t add(double cx, double cy, double cz, double size, std::int32_t g,
                   std::mt19937& rng) {
    std::uniform_real_distribution<double> u(-1.0, 1.0), scale(0.6, 1.0);
    std::array<double, 12> corners{};
    for (int k = 0; k < 4; ++k) {
      double v[3], norm = 0.0;
      do {
        norm = 0.0;
        for (double& c : v) {
          c = u(rng);
          norm += c * c;
        }
      } while (norm > 1.0 || norm < 1e-3);
      const double s = size * scale(rng) / std::sqrt(norm);
      corners[3 * k] = cx + s * v[0];
      corners[3 * k + 1] = cy + s * v[1];
      corners[3 * k + 2] = cz + s * v[2];
    }
    return addCorners(corners, g);
  }
  std::int32_t addCorners(const std::array<double, 12>& corners, std::int32_t g) {
    for (int k = 0; k < 4; ++k) {
      nodes.push_back(static_cast<std::int32_t>(x.size() / 3));
      x.insert(x.end(), {corners[3 * k], corners[3 * k + 1], corners[3 * k + 2]});
    }
    return addElement(g);
  }
  std::int32_t addElement(std::int32_t g) {
    const auto e = static_cast<std::int32_t>(group.size());
    group.push_back(g);
    active.push_back(e);
    return e;
  }
  DetectionInput3 input() const {
    return {x,
            nodes,
            active,
            group,
            buffer,
            self,
            identity,
            released_offsets,
            released_partners,
            joined_listed};
  }
  bool shareNode(std::int32_t i, std::int32_t j) const {
    return tetrahedraShareNode(nodes, identity, i, j);
  }
};

std::vector<Couple> nbs(const Layout& layout, NbsDetector3* detector = nullptr) {
  NbsDetector3 local;
  std::vector<Couple> couples;
  (detector ? *detector : local).detect(layout.input(), couples);
  return couples;
}

// Tetrahedra of sizes in [size_lo, size_hi] scattered over a cube, in `groups` groups.
Layout randomLayout(unsigned seed, int n, double box, double size_lo, double size_hi, int groups) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(0.0, box), size(size_lo, size_hi);
  std::uniform_int_distribution<std::int32_t> group(0, groups - 1);
  Layout layout;
  layout.buffer = 0.1 * size_lo;
  for (int e = 0; e < n; ++e) {
    const double cx = pos(rng), cy = pos(rng), cz = pos(rng);
    layout.add(cx, cy, cz, size(rng), group(rng), rng);
  }
  return layout;
}

// A plate of nx x ny x nz unit cubes, each cut into the 6 tetrahedra around its main diagonal
// (nodes shared), with only the elements that have a facet on the plate's boundary active: the
// surface layer contact detection sees. Each element its own group unless `one_group`.
Layout plateLayout(int nx, int ny, int nz, bool one_group) {
  Layout layout;
  layout.buffer = 0.1;
  auto node = [&](int i, int j, int k) { return ((k * (ny + 1)) + j) * (nx + 1) + i; };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i)
        layout.x.insert(layout.x.end(), {double(i), double(j), double(k)});
  std::array<int, 3> axes{0, 1, 2};
  std::vector<std::int32_t> active;
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const int cell[3] = {i, j, k}, last[3] = {nx - 1, ny - 1, nz - 1};
        std::array<int, 3> p = axes;
        do {
          // The path 000 -> e_p0 -> e_p0 + e_p1 -> 111 through the cube.
          int c[3] = {0, 0, 0};
          layout.nodes.push_back(node(i, j, k));
          for (int s = 0; s < 3; ++s) {
            c[p[s]] = 1;
            layout.nodes.push_back(node(i + c[0], j + c[1], k + c[2]));
          }
          // A facet on a low face: the axis stepped last; on a high face: the one stepped first.
          const bool surface = cell[p[2]] == 0 || cell[p[0]] == last[p[0]];
          const std::int32_t e = layout.addElement(0);
          if (surface) active.push_back(e);
        } while (std::next_permutation(p.begin(), p.end()));
      }
    }
  }
  layout.active = active;
  if (!one_group) std::iota(layout.group.begin(), layout.group.end(), 0);
  return layout;
}

void expectSameAsBruteForce(const Layout& layout, std::size_t at_least = 1) {
  const std::vector<Couple> expected = bruteForceCouples(layout.input());
  EXPECT_GE(expected.size(), at_least);  // the layout must exercise something
  EXPECT_EQ(nbs(layout), expected);
}

TEST(ContactDetection3, UniformCloudsMatchBruteForce) {
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u}) {
    SCOPED_TRACE(seed);
    expectSameAsBruteForce(randomLayout(seed, 3000, 25.0, 0.2, 2.0, 4), 1000);
  }
}

TEST(ContactDetection3, DenseClusterMatchesBruteForce) {
  // Many elements per cell and every element its own group: the most couples per element.
  expectSameAsBruteForce(randomLayout(11, 2000, 4.0, 0.1, 0.5, 2000), 10000);
}

TEST(ContactDetection3, ClusteredCloudMatchesBruteForce) {
  // Gaussian clusters of different spreads in one box: crowded cells next to empty ones.
  for (unsigned seed : {12u, 13u}) {
    SCOPED_TRACE(seed);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> pos(0.0, 50.0), size(0.2, 1.0);
    std::uniform_int_distribution<std::int32_t> group(0, 3);
    Layout layout;
    layout.buffer = 0.05;
    for (int cluster = 0; cluster < 8; ++cluster) {
      const double cx = pos(rng), cy = pos(rng), cz = pos(rng);
      std::normal_distribution<double> spread(0.0, 0.5 + cluster);
      for (int e = 0; e < 400; ++e) {
        const double x = cx + spread(rng), y = cy + spread(rng), z = cz + spread(rng);
        layout.add(x, y, z, size(rng), group(rng), rng);
      }
    }
    expectSameAsBruteForce(layout, 1000);
  }
}

TEST(ContactDetection3, PlateSurfaceLayerMatchesBruteForce) {
  const Layout layout = plateLayout(24, 20, 2, false);
  // Two elements under each boundary square of the top and bottom; fewer than two per boundary
  // square in all (those at the rim's edges have two boundary facets).
  EXPECT_GT(layout.active.size(), std::size_t{4 * 24 * 20});
  EXPECT_LT(layout.active.size(), std::size_t{4 * (24 * 20 + 24 * 2 + 20 * 2)});
  NbsDetector3 detector;
  const std::vector<Couple> couples = nbs(layout, &detector);
  EXPECT_TRUE(detector.lastGridDense());
  EXPECT_EQ(couples, bruteForceCouples(layout.input()));
  EXPECT_GT(couples.size(), 10 * layout.active.size());
}

TEST(ContactDetection3, FarOutlierUsesHashedCellsAndMatchesBruteForce) {
  for (double far : {1e7, 1e15}) {
    SCOPED_TRACE(far);
    Layout layout = randomLayout(21, 2500, 25.0, 0.2, 2.0, 3);
    // Two touching fragments far away, of different groups: their couple must still be found.
    // Corner tetrahedra of unit legs, 1 apart (bounding radii 0.83), exact at either distance.
    const double f = far, g = far + 1.0;
    const std::int32_t a = layout.addCorners({f, f, f, f + 1, f, f, f, f + 1, f, f, f, f + 1}, 0);
    const std::int32_t b = layout.addCorners({g, f, f, g + 1, f, f, g, f + 1, f, g, f, f + 1}, 1);
    NbsDetector3 detector;
    const std::vector<Couple> couples = nbs(layout, &detector);
    EXPECT_EQ(couples, bruteForceCouples(layout.input()));
    EXPECT_TRUE(std::binary_search(couples.begin(), couples.end(), Couple{a, b}));
    EXPECT_FALSE(detector.lastGridDense());
    EXPECT_TRUE(std::has_single_bit(detector.cellCount()));
    EXPECT_LE(detector.cellCount(), 4 * layout.active.size());
  }
}

TEST(ContactDetection3, SparseClustersMatchBruteForce) {
  for (unsigned seed : {31u, 32u, 33u}) {
    SCOPED_TRACE(seed);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> pos(0.0, 8.0), size(0.2, 1.0);
    std::uniform_int_distribution<std::int32_t> group(0, 5);
    Layout layout;
    layout.buffer = 0.05;
    for (int cluster = 0; cluster < 8; ++cluster) {
      const double ox = 1e4 * (cluster % 2), oy = 3e4 * (cluster / 2 % 2), oz = 7e3 * (cluster / 4);
      for (int e = 0; e < 300; ++e)
        layout.add(ox + pos(rng), oy + pos(rng), oz + pos(rng), size(rng), group(rng), rng);
    }
    NbsDetector3 detector;
    const std::vector<Couple> couples = nbs(layout, &detector);
    EXPECT_EQ(couples, bruteForceCouples(layout.input()));
    EXPECT_FALSE(detector.lastGridDense());
    EXPECT_GT(couples.size(), 1000u);
    EXPECT_LE(detector.cellCount(), 4 * layout.active.size());
  }
}

TEST(ContactDetection3, TinySparseLayoutsMatchBruteForce) {
  // A handful of elements in two far clusters: a hashed table of one block, which every block of
  // cells shares.
  std::size_t couples = 0;
  for (unsigned seed = 0; seed < 300; ++seed) {
    SCOPED_TRACE(seed);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> pos(0.0, 3.0), size(0.5, 1.5);
    std::uniform_int_distribution<std::int32_t> group(0, 2);
    std::uniform_int_distribution<int> count(2, 14);
    Layout layout;
    layout.buffer = 0.1;
    const int n = count(rng);
    for (int e = 0; e < n; ++e) {
      const double offset = e % 2 == 0 ? 0.0 : 1e6;
      const double x = offset + pos(rng), y = offset + pos(rng), z = pos(rng);
      layout.add(x, y, z, size(rng), group(rng), rng);
    }
    const std::vector<Couple> expected = bruteForceCouples(layout.input());
    EXPECT_EQ(nbs(layout), expected);
    couples += expected.size();
  }
  EXPECT_GT(couples, 300u);
}

TEST(ContactDetection3, MixedRadiiWithLargeElementsMatchBruteForce) {
  // A few elements 50 times the size of the others are binned apart and search the cells their
  // reach covers; the dense and the hashed grid (a far pair), and a negative buffer that leaves
  // the small ones no reach but the large ones some.
  for (bool far : {false, true}) {
    for (double buffer : {0.02, -0.6}) {
      SCOPED_TRACE(::testing::Message() << "far " << far << " buffer " << buffer);
      Layout layout = randomLayout(41, 4000, 30.0, 0.2, 0.3, 3);
      layout.buffer = buffer;
      std::mt19937 rng(42);
      std::uniform_real_distribution<double> pos(0.0, 30.0);
      for (int k = 0; k < 6; ++k) {
        const double x = pos(rng), y = pos(rng), z = pos(rng);
        layout.add(x, y, z, 12.5, k % 3, rng);
      }
      if (far) {
        layout.add(1e6, 0.0, 0.0, 0.3, 0, rng);
        layout.add(1e6 + 0.2, 0.0, 0.0, 12.5, 1, rng);
      }
      NbsDetector3 detector;
      const std::vector<Couple> couples = nbs(layout, &detector);
      const std::vector<Couple> expected = bruteForceCouples(layout.input());
      EXPECT_EQ(couples, expected);
      EXPECT_GT(expected.size(), 100u);
      const auto count = static_cast<std::int32_t>(layout.group.size());
      const std::size_t with_large = static_cast<std::size_t>(
          std::count_if(couples.begin(), couples.end(),
                        [&](const Couple& c) { return c.second >= 4000 && c.second < count; }));
      EXPECT_GT(with_large, 50u);
      if (buffer > 0) {
        EXPECT_EQ(detector.lastLargeCount(), far ? 7u : 6u);
      } else {
        EXPECT_EQ(detector.lastLargeCount(), 0u);  // everything binned: no reach for the small
      }
      if (far) {
        EXPECT_FALSE(detector.lastGridDense());
      }
    }
  }
}

TEST(ContactDetection3, KeepsPairsJustInsideTheBufferAndDropsThoseJustOutside) {
  // Corners (0,0,0), (4,0,0), (0,4,0), (0,0,4): centroid (1,1,1), bounding radius sqrt(11) for
  // both, so the pair is kept below a centroid distance of 2 sqrt(11) + 2b.
  const double b = 0.25, reach = 2.0 * std::sqrt(11.0) + 2.0 * b, eps = 1e-9;
  for (const auto& dir :
       {std::array<double, 3>{1, 0, 0}, {0, 0, 1}, {0.3, -0.5, 0.8}, {-1, 1, -1}}) {
    const double norm = std::hypot(dir[0], dir[1], dir[2]);
    for (double sign : {-1.0, 1.0}) {
      const double s = (reach + sign * eps) / norm;
      const double dx = s * dir[0], dy = s * dir[1], dz = s * dir[2];
      Layout layout;
      layout.buffer = b;
      layout.addCorners({0, 0, 0, 4, 0, 0, 0, 4, 0, 0, 0, 4}, 0);
      layout.addCorners({dx, dy, dz, dx + 4, dy, dz, dx, dy + 4, dz, dx, dy, dz + 4}, 1);
      const std::vector<Couple> expected =
          sign < 0 ? std::vector<Couple>{{0, 1}} : std::vector<Couple>{};
      SCOPED_TRACE(::testing::Message()
                   << dir[0] << " " << dir[1] << " " << dir[2] << " sign " << sign);
      EXPECT_EQ(nbs(layout), expected);
      EXPECT_EQ(bruteForceCouples(layout.input()), expected);
    }
  }
}

TEST(ContactDetection3, NeverCouplesWithinAGroup) {
  Layout layout = randomLayout(51, 3000, 20.0, 0.2, 2.0, 3);
  const std::vector<Couple> couples = nbs(layout);
  ASSERT_GT(couples.size(), 1000u);
  for (const Couple& c : couples) EXPECT_NE(layout.group[c.first], layout.group[c.second]);
  std::fill(layout.group.begin(), layout.group.end(), 7);
  EXPECT_TRUE(nbs(layout).empty());
}

TEST(ContactDetection3, SelfContactPairsOneGroupsElementsSharingNoNode) {
  // The plate's surface as one self-contacting body: neighbours (a shared node) never pair,
  // the others within reach do; with half the elements not self-contacting, only pairs of two
  // self-contacting ones.
  Layout layout = plateLayout(16, 12, 2, true);
  layout.self.assign(layout.group.size(), 1);
  const std::vector<Couple> all = nbs(layout);
  EXPECT_EQ(all, bruteForceCouples(layout.input()));
  ASSERT_GT(all.size(), 500u);
  for (const Couple& c : all) EXPECT_FALSE(layout.shareNode(c.first, c.second));
  // Every pair that passes the sphere test, shares no node, and is in reach is there: compare
  // with the couples of the same plate with one group per element, less the node-sharing ones.
  Layout separate = layout;
  std::iota(separate.group.begin(), separate.group.end(), 0);
  std::vector<Couple> expected;
  for (const Couple& c : nbs(separate))
    if (!layout.shareNode(c.first, c.second)) expected.push_back(c);
  EXPECT_EQ(all, expected);

  for (std::size_t e = 0; e < layout.self.size(); ++e) layout.self[e] = e % 2;
  const std::vector<Couple> half = nbs(layout);
  EXPECT_EQ(half, bruteForceCouples(layout.input()));
  ASSERT_FALSE(half.empty());
  for (const Couple& c : half) EXPECT_TRUE(layout.self[c.first] && layout.self[c.second]);
}

TEST(ContactDetection3, SplitCopiesCountAsTheirMeshNode) {
  // The plate with every element on nodes of its own (a fully cracked mesh): without identity,
  // neighbours now pair; with each copy naming its mesh node, the couples are those of the
  // intact mesh.
  const Layout intact = [] {
    Layout l = plateLayout(12, 10, 2, true);
    l.self.assign(l.group.size(), 1);
    return l;
  }();
  Layout split = intact;
  split.x.clear();
  split.identity.clear();
  for (std::size_t k = 0; k < intact.nodes.size(); ++k) {
    const auto mesh_node = static_cast<std::size_t>(intact.nodes[k]);
    split.nodes[k] = static_cast<std::int32_t>(k);
    split.identity.push_back(intact.nodes[k]);
    split.x.insert(split.x.end(), intact.x.begin() + 3 * static_cast<std::ptrdiff_t>(mesh_node),
                   intact.x.begin() + 3 * static_cast<std::ptrdiff_t>(mesh_node) + 3);
  }
  const std::vector<Couple> expected = nbs(intact);
  ASSERT_FALSE(expected.empty());
  EXPECT_EQ(nbs(split), expected);
  EXPECT_EQ(bruteForceCouples(split.input()), expected);
  split.identity.clear();
  const std::vector<Couple> unrelated = nbs(split);
  EXPECT_EQ(unrelated, bruteForceCouples(split.input()));
  EXPECT_GT(unrelated.size(), expected.size());
  EXPECT_TRUE(std::includes(unrelated.begin(), unrelated.end(), expected.begin(), expected.end()));
}

TEST(ContactDetection3, ReleasedAndJoinedPartnersFollowTheTwoDimensionalRule) {
  // Elements 0-1 and 2-3 share a node; 0-2 share none. Element 0 lists 1 as released (pairs
  // although they share a node) and 2 as joined (with joined_partners_listed: never pairs).
  Layout layout;
  layout.buffer = 0.1;
  layout.addCorners({0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1}, 0);
  layout.addCorners({1.2, 0, 0, 2, 0, 0, 1.2, 1, 0, 1.2, 0, 1}, 0);
  layout.addCorners({0, 0, 1.2, 1, 0, 1.2, 0, 1, 1.2, 0, 0, 2}, 0);
  layout.addCorners({0, 1.2, 1.2, 1, 1.2, 1.2, 0, 2, 1.2, 0, 1.2, 2}, 0);
  layout.nodes[4] = 1;   // element 1 shares node 1 with element 0
  layout.nodes[12] = 8;  // element 3 shares node 8 with element 2
  layout.self.assign(4, 1);
  const std::vector<Couple> plain = nbs(layout);
  EXPECT_EQ(plain, bruteForceCouples(layout.input()));
  EXPECT_FALSE(std::binary_search(plain.begin(), plain.end(), Couple{0, 1}));
  EXPECT_FALSE(std::binary_search(plain.begin(), plain.end(), Couple{2, 3}));
  ASSERT_TRUE(std::binary_search(plain.begin(), plain.end(), Couple{0, 2}));

  // CSR, both ways: 0 -> {1 released, 2 joined}, 1 -> {0}, 2 -> {0 joined}, 3 -> {free slot}.
  layout.released_offsets = {0, 2, 3, 4, 5};
  layout.released_partners = {1, joinedPartnerEntry(2), 0, joinedPartnerEntry(0), kFreePartnerSlot};
  const std::vector<Couple> released = nbs(layout);
  EXPECT_EQ(released, bruteForceCouples(layout.input()));
  EXPECT_TRUE(std::binary_search(released.begin(), released.end(), Couple{0, 1}));
  EXPECT_TRUE(std::binary_search(released.begin(), released.end(), Couple{0, 2}));  // not listed
  layout.joined_listed = true;
  const std::vector<Couple> on_demand = nbs(layout);
  EXPECT_EQ(on_demand, bruteForceCouples(layout.input()));
  EXPECT_TRUE(std::binary_search(on_demand.begin(), on_demand.end(), Couple{0, 1}));
  EXPECT_FALSE(std::binary_search(on_demand.begin(), on_demand.end(), Couple{0, 2}));
  EXPECT_FALSE(std::binary_search(on_demand.begin(), on_demand.end(), Couple{2, 3}));
  EXPECT_EQ(mayPair(layout.input(), 2, 0), false);
  EXPECT_EQ(mayPair(layout.input(), 1, 0), true);
}

TEST(ContactDetection3, ReportsElementIndicesOfAnUnsortedActiveSubsetSortedAndUnique) {
  Layout layout = randomLayout(61, 3000, 20.0, 0.2, 2.0, 3);
  std::mt19937 rng(62);
  std::vector<std::int32_t> subset;
  for (std::int32_t e = 0; e < static_cast<std::int32_t>(layout.group.size()); ++e)
    if (e % 3 != 0) subset.push_back(e);
  std::shuffle(subset.begin(), subset.end(), rng);
  subset.insert(subset.end(), subset.begin(), subset.begin() + 100);  // duplicates, too
  layout.active = subset;
  const std::vector<Couple> couples = nbs(layout);
  EXPECT_EQ(couples, bruteForceCouples(layout.input()));
  ASSERT_GT(couples.size(), 1000u);
  EXPECT_TRUE(std::adjacent_find(couples.begin(), couples.end(), std::greater_equal<>()) ==
              couples.end());
  for (const Couple& c : couples) {
    EXPECT_LT(c.first, c.second);
    EXPECT_NE(c.first % 3, 0);
    EXPECT_NE(c.second % 3, 0);
  }
}

TEST(ContactDetection3, DegenerateInputs) {
  NbsDetector3 detector;
  std::vector<Couple> couples{{1, 2}};
  Layout empty;
  detector.detect(empty.input(), couples);
  EXPECT_TRUE(couples.empty());

  std::mt19937 rng(71);
  Layout single;
  single.add(0.0, 0.0, 0.0, 1.0, 0, rng);
  EXPECT_TRUE(nbs(single).empty());

  // 40 copies of one tetrahedron, each its own group: every pair, all in one cell.
  Layout same;
  for (std::int32_t e = 0; e < 40; ++e) same.addCorners({1, 1, 1, 2, 1, 1, 1, 3, 1, 1, 1, 2}, e);
  const std::vector<Couple> all = nbs(same);
  EXPECT_EQ(all.size(), 40u * 39u / 2u);
  EXPECT_EQ(all, bruteForceCouples(same.input()));

  // An infinite buffer: one cell, every pair of different groups.
  Layout infinite = randomLayout(72, 60, 100.0, 0.2, 1.0, 1);
  std::iota(infinite.group.begin(), infinite.group.end(), 0);
  infinite.buffer = std::numeric_limits<double>::infinity();
  EXPECT_EQ(nbs(infinite).size(), 60u * 59u / 2u);

  // Points (zero-size tetrahedra) with no buffer can never be closer than 0.
  Layout points;
  for (std::int32_t e = 0; e < 10; ++e) points.addCorners({1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1}, e);
  EXPECT_TRUE(nbs(points).empty());
  EXPECT_TRUE(bruteForceCouples(points.input()).empty());

  // Tetrahedra with a NaN coordinate touch nothing (nor stretch the grid), the others are found.
  Layout nan = randomLayout(73, 3000, 20.0, 0.2, 1.0, 3);
  for (int k = 0; k < 3; ++k) {
    std::array<double, 12> corners{5, 5, 5, 6, 5, 5, 5, 6, 5, 5, 5, 6};
    corners[static_cast<std::size_t>(4 * k + 1)] = kNaN;
    nan.addCorners(corners, 9);
  }
  NbsDetector3 nan_detector;
  const std::vector<Couple> with_nan = nbs(nan, &nan_detector);
  EXPECT_EQ(with_nan, bruteForceCouples(nan.input()));
  EXPECT_GT(with_nan.size(), 1000u);
  EXPECT_TRUE(nan_detector.lastGridDense());
  for (const Couple& c : with_nan) EXPECT_LT(c.second, 3000);

  // A negative buffer shrinks the reach: consistent with brute force, never a sign flip.
  Layout negative = randomLayout(74, 3000, 20.0, 0.5, 1.0, 3);
  negative.buffer = -0.3;
  const std::vector<Couple> shrunk = nbs(negative);
  EXPECT_EQ(shrunk, bruteForceCouples(negative.input()));
  EXPECT_FALSE(shrunk.empty());
  negative.buffer = -5.0;  // r_max + b < 0
  EXPECT_TRUE(nbs(negative).empty());
  EXPECT_TRUE(bruteForceCouples(negative.input()).empty());
}

TEST(ContactDetection3, RejectsInconsistentInputBeforeWriting) {
  Layout layout = randomLayout(81, 3000, 20.0, 0.2, 1.0, 3);
  NbsDetector3 detector;
  std::vector<Couple> couples;
  auto expectThrow = [&](const Layout& bad, bool range) {
    couples = {{1, 2}};
    if (range)
      EXPECT_THROW(detector.detect(bad.input(), couples), std::out_of_range);
    else
      EXPECT_THROW(detector.detect(bad.input(), couples), std::invalid_argument);
  };
  Layout groups = layout;
  groups.group.pop_back();
  expectThrow(groups, false);
  Layout self = layout;
  self.self.assign(5, 1);
  expectThrow(self, false);
  Layout identity = layout;
  identity.identity.assign(7, 0);
  expectThrow(identity, false);
  Layout csr = layout;
  csr.released_offsets = {0, 1};
  expectThrow(csr, false);
  EXPECT_EQ(couples, (std::vector<Couple>{{1, 2}}));  // size errors: before anything is read

  // Indices out of range, found in the (parallel) sphere pass, thrown after it.
  Layout element = layout;
  element.active.push_back(static_cast<std::int32_t>(layout.group.size()));
  expectThrow(element, true);
  Layout node = layout;
  node.nodes[4 * 1234 + 2] = static_cast<std::int32_t>(layout.x.size() / 3);
  expectThrow(node, true);
  node.nodes[4 * 1234 + 2] = -1;
  expectThrow(node, true);
  // The detector is still usable.
  detector.detect(layout.input(), couples);
  EXPECT_EQ(couples, bruteForceCouples(layout.input()));
}

TEST(ContactDetection3, OutputDoesNotDependOnThreadCount) {
  const int threads = omp_get_max_threads();
  for (bool sparse : {false, true}) {
    SCOPED_TRACE(sparse);
    Layout layout = randomLayout(91, 20000, 50.0, 0.2, 2.0, 5);
    std::mt19937 rng(92);
    for (int k = 0; k < 5; ++k) layout.add(10.0 * k, 25.0, 25.0, 20.0, k, rng);  // large
    if (sparse) layout.add(1e9, 1e9, 1e9, 1.0, 0, rng);
    std::vector<std::vector<Couple>> results;
    for (int t : {1, 2, 3}) {
      omp_set_num_threads(t);
      NbsDetector3 detector;
      results.push_back(nbs(layout, &detector));
      EXPECT_EQ(detector.lastGridDense(), !sparse);
    }
    omp_set_num_threads(threads);
    ASSERT_GT(results[0].size(), 10000u);
    EXPECT_EQ(results[0], results[1]);
    EXPECT_EQ(results[0], results[2]);
  }
}

// Elements that join the search after a detection, while everything has moved a little: the
// couples detectAround gives them hold every couple a detection now would give them.
TEST(ContactDetection3, ElementsThatJoinLaterFindEveryCoupleADetectionNowWould) {
  for (unsigned seed : {101u, 102u}) {
    for (bool sparse : {false, true}) {
      SCOPED_TRACE(::testing::Message() << "seed " << seed << " sparse " << sparse);
      Layout layout = randomLayout(seed, 3000, 20.0, 0.2, 2.0, 3);
      std::mt19937 rng(seed + 100);
      for (int k = 0; k < 4; ++k) layout.add(4.0 * (k + 1), 10.0, 10.0, 8.0, k % 3, rng);
      if (sparse) layout.add(1e7, 0.0, 0.0, 1.0, 0, rng);
      const auto count = static_cast<std::int32_t>(layout.group.size());
      std::vector<std::int32_t> binned, earlier, fresh;
      for (std::int32_t e = 0; e < count; ++e)
        (e % 3 != 0 ? binned : (e % 2 == 0 ? earlier : fresh)).push_back(e);
      layout.active = binned;
      NbsDetector3 detector;
      std::vector<Couple> unused;
      detector.detect(layout.input(), unused);
      ASSERT_FALSE(unused.empty());
      EXPECT_EQ(detector.lastGridDense(), !sparse);
      const double drift = 0.3 * layout.buffer;
      std::uniform_real_distribution<double> move(-drift / std::sqrt(3.0), drift / std::sqrt(3.0));
      for (double& v : layout.x) v += move(rng);
      layout.active.resize(static_cast<std::size_t>(count));
      std::iota(layout.active.begin(), layout.active.end(), 0);
      std::vector<Couple> found;
      ASSERT_TRUE(detector.detectAround(layout.input(), fresh, earlier, drift, found));
      std::sort(found.begin(), found.end());
      std::vector<std::uint8_t> is_fresh(static_cast<std::size_t>(count), 0);
      for (std::int32_t e : fresh) is_fresh[static_cast<std::size_t>(e)] = 1;
      std::size_t expected_count = 0, with_large = 0;
      for (const Couple& c : bruteForceCouples(layout.input())) {
        if (!is_fresh[static_cast<std::size_t>(c.first)] &&
            !is_fresh[static_cast<std::size_t>(c.second)])
          continue;
        ++expected_count;
        with_large += c.second >= 3000 && c.second < 3004;
        EXPECT_TRUE(std::binary_search(found.begin(), found.end(), c))
            << "couple " << c.first << "-" << c.second << " missed";
      }
      EXPECT_GT(expected_count, 300u);
      EXPECT_GT(with_large, 0u);
      for (const Couple& c : found) {
        EXPECT_TRUE(is_fresh[static_cast<std::size_t>(c.first)] ||
                    is_fresh[static_cast<std::size_t>(c.second)]);
        EXPECT_LT(c.first, c.second);
        EXPECT_NE(layout.group[static_cast<std::size_t>(c.first)],
                  layout.group[static_cast<std::size_t>(c.second)]);
      }
    }
  }
  NbsDetector3 fresh_detector;
  std::vector<Couple> found;
  const Layout layout = randomLayout(103, 10, 5.0, 0.2, 2.0, 3);
  const std::int32_t one = 0;
  EXPECT_FALSE(fresh_detector.detectAround(layout.input(), {&one, 1}, {}, 0.0, found));
}

// What a checkpoint keeps of a detection (serializeState) is what detectAround reads: a detector
// restored from it finds the same couples for elements that join, in the dense and hashed grid.
TEST(ContactDetection3, RestoredStateSearchesAroundAsTheOriginal) {
  for (bool sparse : {false, true}) {
    SCOPED_TRACE(sparse);
    Layout layout = randomLayout(105, 3000, 20.0, 0.2, 2.0, 3);
    std::mt19937 rng(106);
    layout.add(10.0, 10.0, 10.0, 9.0, 1, rng);  // large
    if (sparse) layout.add(1e7, 0.0, 0.0, 1.0, 0, rng);
    const auto count = static_cast<std::int32_t>(layout.group.size());
    std::vector<std::int32_t> binned, fresh;
    for (std::int32_t e = 0; e < count; ++e) (e % 4 != 0 ? binned : fresh).push_back(e);
    layout.active = binned;
    NbsDetector3 original;
    std::vector<Couple> couples;
    original.detect(layout.input(), couples);
    StateWriter writer;
    original.serializeState(writer);
    StateReader reader(writer.bytes(), "test");
    NbsDetector3 restored;
    restored.serializeState(reader);
    layout.active.resize(static_cast<std::size_t>(count));
    std::iota(layout.active.begin(), layout.active.end(), 0);
    std::vector<Couple> a, b;
    ASSERT_TRUE(original.detectAround(layout.input(), fresh, {}, 0.01, a));
    ASSERT_TRUE(restored.detectAround(layout.input(), fresh, {}, 0.01, b));
    EXPECT_GT(a.size(), 1000u);
    EXPECT_EQ(a, b);
    EXPECT_EQ(restored.cellCount(), original.cellCount());
  }
}

// The warm detector on the same input: no work array and no output grows again (what a
// reallocation would show), in the dense and the hashed grid and with large elements.
TEST(ContactDetection3, KeepsItsArraysAfterWarmUp) {
  const int threads = omp_get_max_threads();
  omp_set_num_threads(2);
  for (bool sparse : {false, true}) {
    SCOPED_TRACE(sparse);
    Layout layout = randomLayout(111, 6000, 25.0, 0.2, 2.0, 4);
    std::mt19937 rng(112);
    for (int k = 0; k < 3; ++k) layout.add(8.0 * k, 12.0, 12.0, 15.0, k, rng);
    if (sparse) layout.add(1e8, 1e8, 1e8, 1.0, 0, rng);
    NbsDetector3 detector;
    PhaseTimers timers;
    std::vector<Couple> couples;
    detector.detect(layout.input(), couples, &timers);  // warm-up
    const std::vector<Couple> first = couples;
    const Couple* data = couples.data();
    const std::size_t bytes = detector.memoryBytes();
    EXPECT_GT(bytes, layout.active.size() * 6 * sizeof(double));
    for (int call = 0; call < 3; ++call) detector.detect(layout.input(), couples, &timers);
    EXPECT_EQ(detector.memoryBytes(), bytes);
    EXPECT_EQ(couples.data(), data);
    EXPECT_EQ(couples, first);
    EXPECT_EQ(timers.entries().at("detect.search").launches, 4u);
    EXPECT_EQ(timers.entries().at("detect.large").launches, 4u);
  }
  omp_set_num_threads(threads);
}

TEST(ContactDetection3, AllocatesNothingAfterWarmUp) {
  const int threads = omp_get_max_threads();
  omp_set_num_threads(2);
  for (bool sparse : {false, true}) {
    SCOPED_TRACE(sparse);
    Layout layout = randomLayout(121, 6000, 25.0, 0.2, 2.0, 4);
    std::mt19937 rng(122);
    for (int k = 0; k < 3; ++k) layout.add(8.0 * k, 12.0, 12.0, 15.0, k, rng);
    if (sparse) layout.add(1e8, 1e8, 1e8, 1.0, 0, rng);
    NbsDetector3 detector;
    PhaseTimers timers;
    std::vector<Couple> couples;
    detector.detect(layout.input(), couples, &timers);  // warm-up
    const long before = fdem::testing::allocationCount();
    for (int call = 0; call < 3; ++call) detector.detect(layout.input(), couples, &timers);
    EXPECT_EQ(fdem::testing::allocationCount() - before, 0);
  }
  omp_set_num_threads(threads);
}

}  // namespace
}  // namespace fdem::solver
