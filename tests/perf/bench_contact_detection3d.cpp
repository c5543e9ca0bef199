// 3D contact detection benchmark (a figure, not a timed test): NbsDetector3 on a plate's surface
// tetrahedra, ~10k, 100k and 1M active, 1 and 2 threads; per_element in s/element, flat if linear.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <tuple>
#include <vector>

#include "fdem/solver/contact/detection3d.hpp"

namespace {

using namespace fdem::solver;

constexpr double kSide = 1e-3;  // m, cube of the mesh, cut into 6 tetrahedra

// Which contact rule the active elements see.
enum class Groups {
  kEach,  // each element its own group: a fully fragmented layer, the most couples
  kSelf,  // one self-contacting group: an intact surface, neighbours (a shared node) never pair
};

struct Mesh {
  std::vector<double> x;
  std::vector<std::int32_t> nodes, active, group;
  std::vector<std::uint8_t> self;
};

// A plate n x n x 2 cubes (two tetrahedra through a ply's thickness, as a mesher's coarse
// layer would give), each cube cut into the 6 tetrahedra around its diagonal, numbered cube by
// cube, row by row; active: the elements with a facet on the plate's boundary, about 4 n^2 of
// them, as contact detection sees a pane. Optionally one more tetrahedron 1 km away, which sends
// binning to hashed cells.
const Mesh& plate(std::int64_t surface_elements, Groups groups, bool far_fragment) {
  static std::map<std::tuple<std::int64_t, Groups, bool>, Mesh> cache;
  Mesh& m = cache[{surface_elements, groups, far_fragment}];
  if (!m.group.empty()) return m;
  const auto n =
      static_cast<int>(std::lround(std::sqrt(static_cast<double>(surface_elements) / 4.0)));
  const int nx = n, ny = n, nz = 2;
  auto node = [&](int i, int j, int k) { return ((k * (ny + 1)) + j) * (nx + 1) + i; };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) m.x.insert(m.x.end(), {i * kSide, j * kSide, k * kSide});
  std::int32_t e = 0;
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const int cell[3] = {i, j, k}, last[3] = {nx - 1, ny - 1, nz - 1};
        std::array<int, 3> p{0, 1, 2};
        do {
          // The path 000 -> e_p0 -> e_p0 + e_p1 -> 111: a facet on the low face of axis p2 and
          // one on the high face of axis p0.
          int c[3] = {0, 0, 0};
          m.nodes.push_back(node(i, j, k));
          for (int s = 0; s < 3; ++s) {
            c[p[s]] = 1;
            m.nodes.push_back(node(i + c[0], j + c[1], k + c[2]));
          }
          if (cell[p[2]] == 0 || cell[p[0]] == last[p[0]]) m.active.push_back(e);
          ++e;
        } while (std::next_permutation(p.begin(), p.end()));
      }
    }
  }
  if (far_fragment) {
    const auto a = static_cast<std::int32_t>(m.x.size() / 3);
    m.x.insert(m.x.end(), {1e3, 1e3, 1e3, 1e3 + kSide, 1e3, 1e3, 1e3, 1e3 + kSide, 1e3, 1e3, 1e3,
                           1e3 + kSide});
    m.nodes.insert(m.nodes.end(), {a, a + 1, a + 2, a + 3});
    m.active.push_back(e++);
  }
  m.group.resize(static_cast<std::size_t>(e));
  if (groups == Groups::kEach) {
    std::iota(m.group.begin(), m.group.end(), 0);
  } else {
    m.self.assign(static_cast<std::size_t>(e), 1);
  }
  return m;
}

void detection(benchmark::State& state, Groups groups, bool far_fragment) {
  const Mesh& mesh = plate(state.range(0), groups, far_fragment);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(static_cast<int>(state.range(1)));
  const DetectionInput3 input{mesh.x,    mesh.nodes, mesh.active, mesh.group, 0.1 * kSide,
                              mesh.self, {},         {},          {},         false};
  NbsDetector3 detector;
  std::vector<Couple> couples;
  detector.detect(input, couples);  // warm-up: the detector and the output reach their sizes
  for (auto _ : state) {
    detector.detect(input, couples);
    benchmark::DoNotOptimize(couples.data());
  }
  omp_set_num_threads(threads);
  const auto elements = static_cast<double>(mesh.active.size());
  state.counters["elements"] = elements;
  state.counters["couples"] = static_cast<double>(couples.size());
  state.counters["cells"] = static_cast<double>(detector.cellCount());
  state.counters["bytes_per_element"] = static_cast<double>(detector.memoryBytes()) / elements;
  state.counters["per_element"] = benchmark::Counter(
      elements, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_NbsDetection3(benchmark::State& state) {
  detection(state, Groups::kEach, false);
}
void BM_NbsDetection3SelfContact(benchmark::State& state) {
  detection(state, Groups::kSelf, false);
}
void BM_NbsDetection3FarFragment(benchmark::State& state) {
  detection(state, Groups::kEach, true);
}

}  // namespace

BENCHMARK(BM_NbsDetection3)
    ->ArgNames({"elements", "threads"})
    ->ArgsProduct({{10'000, 100'000, 1'000'000}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NbsDetection3SelfContact)
    ->ArgNames({"elements", "threads"})
    ->ArgsProduct({{10'000, 1'000'000}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NbsDetection3FarFragment)
    ->ArgNames({"elements", "threads"})
    ->ArgsProduct({{10'000, 1'000'000}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
