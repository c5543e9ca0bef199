// 3D contact forces benchmark (a figure, not a timed test): computeContactForces3 on a crushed
// block, every tetrahedron a fragment of its own grown 1 % about its centroid and turned a little,
// so that each presses its neighbours as the pieces under an impactor do; with friction, each pass
// starting from the last one's slips. per_couple and per_acting in s, 1 and 2 threads.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <vector>

#include "fdem/solver/contact/detection3d.hpp"
#include "fdem/solver/contact/forces3d.hpp"

namespace {

using namespace fdem::solver;

constexpr double kSide = 1e-3;  // m, cube of the block, cut into 6 tetrahedra

struct Block {
  std::vector<double> x, v, penalty;
  std::vector<std::int32_t> nodes;
  std::vector<Couple> couples;
};

// n^3 cubes, each cut into the 6 tetrahedra around its diagonal; each tetrahedron on 4 nodes of its
// own (a fully fragmented block), grown by 1 % about its centroid and turned by up to 0.01 rad about
// a random axis; half-step velocities up to 1 m/s. The couples are NbsDetector3's with every
// tetrahedron its own contact group and the buffer a tenth of the cube's side.
const Block& crushedBlock(int n) {
  static std::map<int, Block> cache;
  Block& b = cache[n];
  if (!b.couples.empty()) return b;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<std::int32_t> group;
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        std::array<int, 3> p{0, 1, 2};
        do {
          double corner[4][3] = {};
          int c[3] = {0, 0, 0};
          for (int s = 0; s < 4; ++s) {
            if (s > 0) c[p[static_cast<std::size_t>(s - 1)]] = 1;
            corner[s][0] = (i + c[0]) * kSide;
            corner[s][1] = (j + c[1]) * kSide;
            corner[s][2] = (k + c[2]) * kSide;
          }
          double centre[3] = {};
          for (const auto& q : corner)
            for (int d = 0; d < 3; ++d) centre[d] += 0.25 * q[d];
          // A small rotation about a random axis (first order is enough at 0.01 rad).
          const double w[3] = {0.01 * unit(rng), 0.01 * unit(rng), 0.01 * unit(rng)};
          // Positively oriented: an odd permutation flips the path's handedness.
          const bool swap = (p[0] == 1 && p[1] == 0) || (p[0] == 0 && p[1] == 2) ||
                            (p[0] == 2 && p[1] == 1);
          const int order[4] = {0, 1, swap ? 3 : 2, swap ? 2 : 3};
          for (int s : order) {
            double r[3];
            for (int d = 0; d < 3; ++d) r[d] = 1.01 * (corner[s][d] - centre[d]);
            const double turned[3] = {r[0] + w[1] * r[2] - w[2] * r[1],
                                      r[1] + w[2] * r[0] - w[0] * r[2],
                                      r[2] + w[0] * r[1] - w[1] * r[0]};
            b.nodes.push_back(static_cast<std::int32_t>(b.x.size() / 3));
            for (int d = 0; d < 3; ++d) {
              b.x.push_back(centre[d] + turned[d]);
              b.v.push_back(unit(rng));
            }
          }
          group.push_back(static_cast<std::int32_t>(group.size()));
        } while (std::next_permutation(p.begin(), p.end()));
      }
    }
  }
  std::vector<std::int32_t> active(group.size());
  for (std::size_t e = 0; e < active.size(); ++e) active[e] = static_cast<std::int32_t>(e);
  DetectionInput3 in;
  in.x = b.x;
  in.element_nodes = b.nodes;
  in.active = active;
  in.contact_group = group;
  in.buffer = 0.1 * kSide;
  NbsDetector3 detector;
  detector.detect(in, b.couples);
  b.penalty.assign(group.size(), 1e10);
  return b;
}

// range(0): cubes per side; range(1): threads.
void BM_ContactForces3(benchmark::State& state) {
  const Block& b = crushedBlock(static_cast<int>(state.range(0)));
  const int threads = omp_get_max_threads();
  omp_set_num_threads(static_cast<int>(state.range(1)));
  ContactParams params;
  params.penalty = b.penalty;
  params.friction = 0.1;
  params.dt = 1e-9;
  std::vector<CoupleHistory3> history(b.couples.size());
  ActingCouples3 acting, last;
  std::size_t acting_count = 0;
  for (auto _ : state) {
    std::swap(acting, last);
    computeContactForces3(params, b.x, b.v, b.nodes, b.couples, history, last, acting);
    acting_count = acting.count();
    benchmark::ClobberMemory();
  }
  omp_set_num_threads(threads);
  const auto passes = static_cast<double>(state.iterations());
  state.counters["tetrahedra"] = static_cast<double>(b.nodes.size() / 4);
  state.counters["couples"] = static_cast<double>(b.couples.size());
  state.counters["acting"] = static_cast<double>(acting_count);
  state.counters["per_couple"] = benchmark::Counter(
      passes * static_cast<double>(b.couples.size()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["per_acting"] =
      benchmark::Counter(passes * static_cast<double>(acting_count),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_ContactForces3)
    ->ArgsProduct({{8}, {1, 2}})
    ->ArgNames({"cubes", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_MAIN();
