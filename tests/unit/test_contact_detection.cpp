// NBS contact detection against the O(N^2) reference on random, graded, two-body and sparse
// layouts, the buffer criterion at its edge, groups, thread independence and no allocation.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>
#include <vector>

#include "../common/allocation_counter.hpp"
#include "fdem/solver/contact/detection.hpp"

namespace fdem::solver {
namespace {

constexpr double kPi = std::numbers::pi;

struct Layout {
  std::vector<double> x;
  std::vector<std::int32_t> nodes, active, group;
  double buffer = 0.0;

  // A triangle of circumradius `size` around (cx, cy), its corners at irregular angles.
  std::int32_t add(double cx, double cy, double size, std::int32_t g, std::mt19937& rng) {
    std::uniform_real_distribution<double> angle(0.0, 2.0 * kPi), jitter(-0.5, 0.5);
    const double a0 = angle(rng);
    std::vector<double> corners;
    for (int k = 0; k < 3; ++k) {
      const double a = a0 + k * 2.0 * kPi / 3.0 + jitter(rng);
      corners.insert(corners.end(), {cx + size * std::cos(a), cy + size * std::sin(a)});
    }
    return addCorners(corners, g);
  }
  std::int32_t addCorners(const std::vector<double>& corners, std::int32_t g) {
    for (int k = 0; k < 3; ++k) {
      nodes.push_back(static_cast<std::int32_t>(x.size() / 2));
      x.insert(x.end(), {corners[2 * k], corners[2 * k + 1]});
    }
    const auto e = static_cast<std::int32_t>(group.size());
    group.push_back(g);
    active.push_back(e);
    return e;
  }
  DetectionInput input() const { return {x, nodes, active, group, buffer, {}, {}, {}, {}}; }
};

std::vector<Couple> nbs(const Layout& layout, NbsDetector* detector = nullptr) {
  NbsDetector local;
  std::vector<Couple> couples;
  (detector ? *detector : local).detect(layout.input(), couples);
  return couples;
}

// Triangles of sizes in [size_lo, size_hi] scattered over a square, in `groups` groups.
Layout randomLayout(unsigned seed, int n, double box, double size_lo, double size_hi, int groups) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(0.0, box), size(size_lo, size_hi);
  std::uniform_int_distribution<std::int32_t> group(0, groups - 1);
  Layout layout;
  layout.buffer = 0.1 * size_lo;
  for (int e = 0; e < n; ++e) layout.add(pos(rng), pos(rng), size(rng), group(rng), rng);
  return layout;
}

// Columns of triangles whose size grows 100x from left to right, packed so that they touch.
Layout gradedLayout(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> shrink(0.6, 1.0), jitter(-0.2, 0.2);
  std::uniform_int_distribution<std::int32_t> group(0, 2);
  Layout layout;
  layout.buffer = 0.05;
  const double height = 300.0;
  for (double s = 1.0, x = 0.0; s <= 100.0; x += 1.8 * s, s *= 1.05)
    for (double y = 0.0; y < height; y += 1.8 * s)
      layout.add(x + jitter(rng) * s, y + jitter(rng) * s, s * shrink(rng), group(rng), rng);
  return layout;
}

void expectSameAsBruteForce(const Layout& layout, std::size_t at_least = 1) {
  const std::vector<Couple> expected = bruteForceCouples(layout.input());
  EXPECT_GE(expected.size(), at_least);  // the layout must exercise something
  EXPECT_EQ(nbs(layout), expected);
}

TEST(ContactDetection, RandomLayoutsMatchBruteForce) {
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u}) {
    SCOPED_TRACE(seed);
    expectSameAsBruteForce(randomLayout(seed, 3000, 100.0, 0.2, 2.0, 4), 100);
  }
}

TEST(ContactDetection, DenseClusterMatchesBruteForce) {
  // Many elements per cell and every element its own group: the most couples per element.
  Layout layout = randomLayout(11, 2000, 10.0, 0.1, 0.5, 2000);
  expectSameAsBruteForce(layout, 1000);
}

TEST(ContactDetection, GradedLayoutMatchesBruteForce) {
  for (unsigned seed : {7u, 8u}) {
    SCOPED_TRACE(seed);
    const Layout layout = gradedLayout(seed);
    ASSERT_GT(layout.group.size(), 3000u);
    expectSameAsBruteForce(layout, 1000);
  }
}

TEST(ContactDetection, ImpactorOverPlateMatchesBruteForce) {
  // Plate: 200 x 10 squares of side 1, each cut in two, group 0. Impactor: rings of triangles
  // around a centre, group 1, lowest point 0.05 above the plate with a buffer of 0.1.
  Layout layout;
  layout.buffer = 0.1;
  for (int i = 0; i < 200; ++i) {
    for (int j = 0; j < 10; ++j) {
      const double x0 = i, y0 = j - 10.0;
      layout.addCorners({x0, y0, x0 + 1, y0, x0 + 1, y0 + 1}, 0);
      layout.addCorners({x0, y0, x0 + 1, y0 + 1, x0, y0 + 1}, 0);
    }
  }
  const double radius = 8.0, cx = 100.0, cy = radius + 0.05;
  for (int ring = 0; ring < 8; ++ring) {
    const double r0 = ring, r1 = ring + 1.0;
    const int segments = 6 * (ring + 1);
    for (int k = 0; k < segments; ++k) {
      const double a0 = 2 * kPi * k / segments, a1 = 2 * kPi * (k + 1) / segments;
      layout.addCorners({cx + r0 * std::cos(a0), cy + r0 * std::sin(a0), cx + r1 * std::cos(a0),
                         cy + r1 * std::sin(a0), cx + r1 * std::cos(a1), cy + r1 * std::sin(a1)},
                        1);
    }
  }
  const std::vector<Couple> couples = nbs(layout);
  EXPECT_EQ(couples, bruteForceCouples(layout.input()));
  ASSERT_FALSE(couples.empty());
  for (const Couple& c : couples) EXPECT_NE(layout.group[c.first], layout.group[c.second]);
}

TEST(ContactDetection, FarOutlierUsesHashedCellsAndMatchesBruteForce) {
  for (double far : {1e7, 1e15}) {
    SCOPED_TRACE(far);
    Layout layout = randomLayout(21, 2000, 100.0, 0.2, 2.0, 3);
    std::mt19937 rng(5);
    // Two touching fragments far away, of different groups: their couple must still be found.
    const std::int32_t a = layout.add(far, far, 1.0, 0, rng);
    const std::int32_t b = layout.add(far + 1.0, far, 1.0, 1, rng);
    NbsDetector detector;
    const std::vector<Couple> couples = nbs(layout, &detector);
    EXPECT_EQ(couples, bruteForceCouples(layout.input()));
    EXPECT_TRUE(std::binary_search(couples.begin(), couples.end(), Couple{a, b}));
    const std::size_t n = layout.active.size();
    EXPECT_TRUE(std::has_single_bit(detector.cellCount()));
    EXPECT_LE(detector.cellCount(), 4 * n);
  }
}

TEST(ContactDetection, SparseClustersMatchBruteForce) {
  for (unsigned seed : {31u, 32u, 33u}) {
    SCOPED_TRACE(seed);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> pos(0.0, 20.0), size(0.2, 1.0);
    std::uniform_int_distribution<std::int32_t> group(0, 5);
    Layout layout;
    layout.buffer = 0.05;
    for (int cluster = 0; cluster < 6; ++cluster) {
      const double ox = 1e4 * (cluster % 3), oy = 3e4 * (cluster / 3);
      for (int e = 0; e < 300; ++e)
        layout.add(ox + pos(rng), oy + pos(rng), size(rng), group(rng), rng);
    }
    NbsDetector detector;
    const std::vector<Couple> couples = nbs(layout, &detector);
    EXPECT_EQ(couples, bruteForceCouples(layout.input()));
    EXPECT_GT(couples.size(), 100u);
    EXPECT_LE(detector.cellCount(), 4 * layout.active.size());
  }
}

TEST(ContactDetection, TinySparseLayoutsMatchBruteForce) {
  // A handful of elements in two far clusters: a hashed table of one or two blocks, which every
  // block of cells shares.
  std::size_t couples = 0;
  for (unsigned seed = 0; seed < 300; ++seed) {
    SCOPED_TRACE(seed);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> pos(0.0, 4.0), size(0.5, 1.5);
    std::uniform_int_distribution<std::int32_t> group(0, 2);
    std::uniform_int_distribution<int> count(2, 12);
    Layout layout;
    layout.buffer = 0.1;
    const int n = count(rng);
    for (int e = 0; e < n; ++e) {
      const double offset = e % 2 == 0 ? 0.0 : 1e6;
      layout.add(offset + pos(rng), offset + pos(rng), size(rng), group(rng), rng);
    }
    const std::vector<Couple> expected = bruteForceCouples(layout.input());
    EXPECT_EQ(nbs(layout), expected);
    couples += expected.size();
  }
  EXPECT_GT(couples, 300u);
}

TEST(ContactDetection, KeepsPairsJustInsideTheBufferAndDropsThoseJustOutside) {
  // Corners (0,0), (3,0), (0,3): centroid (1,1), bounding radius sqrt(5) for both triangles,
  // so the pair is kept below a centroid distance of 2 sqrt(5) + 2b.
  const double b = 0.25, reach = 2.0 * std::sqrt(5.0) + 2.0 * b, eps = 1e-9;
  for (double angle : {0.0, 0.3, 1.0, 2.5}) {
    for (double sign : {-1.0, 1.0}) {
      const double dx = (reach + sign * eps) * std::cos(angle);
      const double dy = (reach + sign * eps) * std::sin(angle);
      Layout layout;
      layout.buffer = b;
      layout.addCorners({0, 0, 3, 0, 0, 3}, 0);
      layout.addCorners({dx, dy, dx + 3, dy, dx, dy + 3}, 1);
      const std::vector<Couple> expected =
          sign < 0 ? std::vector<Couple>{{0, 1}} : std::vector<Couple>{};
      SCOPED_TRACE(::testing::Message() << "angle " << angle << " sign " << sign);
      EXPECT_EQ(nbs(layout), expected);
      EXPECT_EQ(bruteForceCouples(layout.input()), expected);
    }
  }
}

TEST(ContactDetection, NeverCouplesWithinAGroup) {
  Layout layout = randomLayout(41, 3000, 60.0, 0.2, 2.0, 3);
  const std::vector<Couple> couples = nbs(layout);
  ASSERT_GT(couples.size(), 100u);
  for (const Couple& c : couples) EXPECT_NE(layout.group[c.first], layout.group[c.second]);
  std::fill(layout.group.begin(), layout.group.end(), 7);
  EXPECT_TRUE(nbs(layout).empty());
}

TEST(ContactDetection, ReportsElementIndicesOfAnUnsortedActiveSubset) {
  Layout layout = randomLayout(51, 3000, 60.0, 0.2, 2.0, 3);
  std::mt19937 rng(52);
  std::vector<std::int32_t> subset;
  for (std::int32_t e = 0; e < static_cast<std::int32_t>(layout.group.size()); ++e)
    if (e % 3 != 0) subset.push_back(e);
  std::shuffle(subset.begin(), subset.end(), rng);
  subset.insert(subset.end(), subset.begin(), subset.begin() + 100);  // duplicates, too
  layout.active = subset;
  const std::vector<Couple> couples = nbs(layout);
  EXPECT_EQ(couples, bruteForceCouples(layout.input()));
  ASSERT_GT(couples.size(), 100u);
  for (const Couple& c : couples) {
    EXPECT_LT(c.first, c.second);
    EXPECT_NE(c.first % 3, 0);
    EXPECT_NE(c.second % 3, 0);
  }
}

// Elements that join the search after a detection, while everything has moved a little: the
// couples detectAround gives them, from the grid of then, hold every couple a detection now would
// give them (a superset), whatever they are near: small elements, large ones searched apart, the
// others that joined before them or with them.
TEST(ContactDetection, ElementsThatJoinLaterFindEveryCoupleADetectionNowWould) {
  for (unsigned seed : {61u, 62u, 63u}) {
    Layout layout = randomLayout(seed, 3000, 60.0, 0.2, 2.0, 3);
    std::mt19937 rng(seed + 100);
    for (int k = 0; k < 4; ++k) layout.add(15.0 * (k + 1), 30.0, 12.0, k % 3, rng);  // large
    const auto count = static_cast<std::int32_t>(layout.group.size());
    std::vector<std::int32_t> binned, earlier, fresh;
    for (std::int32_t e = 0; e < count; ++e)
      (e % 3 != 0 ? binned : (e % 2 == 0 ? earlier : fresh)).push_back(e);
    layout.active = binned;
    NbsDetector detector;
    std::vector<Couple> unused;
    detector.detect(layout.input(), unused);
    ASSERT_FALSE(unused.empty());
    // Every node moves by up to `drift`, then the others join: all of them active now.
    const double drift = 0.3 * layout.buffer;
    std::uniform_real_distribution<double> move(-drift / std::sqrt(2.0), drift / std::sqrt(2.0));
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
      with_large += c.second >= count - 4;
      EXPECT_TRUE(std::binary_search(found.begin(), found.end(), c))
          << "seed " << seed << ": couple " << c.first << "-" << c.second << " missed";
    }
    EXPECT_GT(expected_count, 100u);
    EXPECT_GT(with_large, 0u) << "the layout must put a joining element next to a large one";
    for (const Couple& c : found) {
      EXPECT_TRUE(is_fresh[static_cast<std::size_t>(c.first)] ||
                  is_fresh[static_cast<std::size_t>(c.second)]);
      EXPECT_NE(layout.group[static_cast<std::size_t>(c.first)],
                layout.group[static_cast<std::size_t>(c.second)]);
    }
  }
  // Before any detection there is no grid to search: the caller detects everything instead.
  NbsDetector fresh_detector;
  std::vector<Couple> found;
  const Layout layout = randomLayout(64, 10, 5.0, 0.2, 2.0, 3);
  const std::int32_t one = 0;
  EXPECT_FALSE(fresh_detector.detectAround(layout.input(), {&one, 1}, {}, 0.0, found));
}

TEST(ContactDetection, DegenerateInputs) {
  NbsDetector detector;
  std::vector<Couple> couples{{1, 2}};
  Layout empty;
  detector.detect(empty.input(), couples);
  EXPECT_TRUE(couples.empty());

  std::mt19937 rng(61);
  Layout single;
  single.add(0.0, 0.0, 1.0, 0, rng);
  EXPECT_TRUE(nbs(single).empty());

  // 40 copies of one triangle, each its own group: every pair, all in one cell.
  Layout same;
  same.buffer = 0.0;
  for (std::int32_t e = 0; e < 40; ++e) same.addCorners({1, 1, 2, 1, 1, 3}, e);
  const std::vector<Couple> all = nbs(same);
  EXPECT_EQ(all.size(), 40u * 39u / 2u);
  EXPECT_EQ(all, bruteForceCouples(same.input()));

  // Points (zero-size triangles) with no buffer can never be closer than 0.
  Layout points;
  for (std::int32_t e = 0; e < 10; ++e) points.addCorners({1, 1, 1, 1, 1, 1}, e);
  EXPECT_TRUE(nbs(points).empty());
  EXPECT_TRUE(bruteForceCouples(points.input()).empty());

  // A triangle with a NaN corner touches nothing, and the others are still found.
  Layout nan = randomLayout(62, 500, 20.0, 0.2, 1.0, 3);
  const double nan_value = std::numeric_limits<double>::quiet_NaN();
  nan.addCorners({nan_value, 0, 1, 0, 0, 1}, 9);
  const std::vector<Couple> with_nan = nbs(nan);
  EXPECT_EQ(with_nan, bruteForceCouples(nan.input()));
  EXPECT_FALSE(with_nan.empty());

  // A negative buffer shrinks the reach: consistent with brute force, never a sign flip.
  Layout negative = randomLayout(63, 500, 20.0, 0.5, 1.0, 3);
  negative.buffer = -0.3;
  EXPECT_EQ(nbs(negative), bruteForceCouples(negative.input()));
  negative.buffer = -5.0;  // r_max + b < 0
  EXPECT_TRUE(nbs(negative).empty());
  EXPECT_TRUE(bruteForceCouples(negative.input()).empty());
}

TEST(ContactDetection, OutputDoesNotDependOnThreadCount) {
  const int threads = omp_get_max_threads();
  const Layout layout = randomLayout(71, 20000, 200.0, 0.2, 2.0, 5);
  omp_set_num_threads(1);
  const std::vector<Couple> one = nbs(layout);
  omp_set_num_threads(2);
  const std::vector<Couple> two = nbs(layout);
  omp_set_num_threads(3);
  const std::vector<Couple> three = nbs(layout);
  omp_set_num_threads(threads);
  ASSERT_GT(one.size(), 1000u);
  EXPECT_EQ(one, two);
  EXPECT_EQ(one, three);
}

TEST(ContactDetection, AllocatesNothingAfterWarmUp) {
  const int threads = omp_get_max_threads();
  omp_set_num_threads(2);
  for (bool sparse : {false, true}) {
    SCOPED_TRACE(sparse);
    Layout layout = randomLayout(81, 5000, 100.0, 0.2, 2.0, 4);
    std::mt19937 rng(82);
    if (sparse) layout.add(1e8, 1e8, 1.0, 0, rng);
    NbsDetector detector;
    PhaseTimers timers;
    std::vector<Couple> couples;
    detector.detect(layout.input(), couples, &timers);  // warm-up
    const std::vector<Couple> first = couples;
    const Couple* data = couples.data();
    const long before = fdem::testing::allocationCount();
    for (int call = 0; call < 3; ++call) detector.detect(layout.input(), couples, &timers);
    EXPECT_EQ(fdem::testing::allocationCount() - before, 0);
    EXPECT_EQ(couples.data(), data);
    EXPECT_EQ(couples, first);
    EXPECT_EQ(timers.entries().at("detect.search").launches, 4u);
  }
  omp_set_num_threads(threads);
}

}  // namespace
}  // namespace fdem::solver
