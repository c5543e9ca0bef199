// Contact detection benchmark: NBS on structured triangle meshes of ~10k, ~100k and ~1M elements,
// all active and each its own contact group (a fully fragmented zone, the most couples), on 1
// and 2 threads; and the same with one fragment 1 km away, which sends binning to hashed cells.
// Reads: per_element (s/element, flat from 10k to 1M if linear) and couples.
// A figure, not a timed test: run build/bin/bench_contact_detection on a Release build.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "fdem/solver/contact/detection.hpp"

namespace {

using namespace fdem::solver;

constexpr double kSide = 1e-3;  // m, square cell of the mesh, cut into two triangles

struct Mesh {
  std::vector<double> x;
  std::vector<std::int32_t> nodes, active, group;
};

// A square grid of about `elements` right triangles, numbered row by row as a mesher would, and
// optionally one more triangle far away.
const Mesh& structuredMesh(std::int64_t elements, bool far_fragment) {
  static std::map<std::pair<std::int64_t, bool>, Mesh> cache;
  Mesh& m = cache[{elements, far_fragment}];
  if (!m.group.empty()) return m;
  const auto n =
      static_cast<std::int32_t>(std::lround(std::sqrt(static_cast<double>(elements) / 2)));
  for (std::int32_t j = 0; j <= n; ++j)
    for (std::int32_t i = 0; i <= n; ++i) m.x.insert(m.x.end(), {i * kSide, j * kSide});
  for (std::int32_t j = 0; j < n; ++j) {
    for (std::int32_t i = 0; i < n; ++i) {
      const std::int32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
      m.nodes.insert(m.nodes.end(), {a, b, c, a, c, d});
    }
  }
  if (far_fragment) {
    const auto a = static_cast<std::int32_t>(m.x.size() / 2);
    m.x.insert(m.x.end(), {1e3, 1e3, 1e3 + kSide, 1e3, 1e3, 1e3 + kSide});
    m.nodes.insert(m.nodes.end(), {a, a + 1, a + 2});
  }
  for (std::int32_t e = 0; e < static_cast<std::int32_t>(m.nodes.size() / 3); ++e) {
    m.active.push_back(e);
    m.group.push_back(e);
  }
  return m;
}

void detection(benchmark::State& state, bool far_fragment) {
  const Mesh& mesh = structuredMesh(state.range(0), far_fragment);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(static_cast<int>(state.range(1)));
  const DetectionInput input{mesh.x, mesh.nodes, mesh.active, mesh.group, 0.1 * kSide, {}, {}, {}, {}};
  NbsDetector detector;
  std::vector<Couple> couples;
  detector.detect(input, couples);  // warm-up: the detector and the output reach their sizes
  for (auto _ : state) {
    detector.detect(input, couples);
    benchmark::DoNotOptimize(couples.data());
  }
  omp_set_num_threads(threads);
  const auto elements = static_cast<double>(mesh.group.size());
  state.counters["elements"] = elements;
  state.counters["couples"] = static_cast<double>(couples.size());
  state.counters["cells"] = static_cast<double>(detector.cellCount());
  state.counters["per_element"] = benchmark::Counter(
      elements, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_NbsDetection(benchmark::State& state) {
  detection(state, false);
}
void BM_NbsDetectionFarFragment(benchmark::State& state) {
  detection(state, true);
}

}  // namespace

BENCHMARK(BM_NbsDetection)
    ->ArgNames({"elements", "threads"})
    ->ArgsProduct({{10'000, 100'000, 1'000'000}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NbsDetectionFarFragment)
    ->ArgNames({"elements", "threads"})
    ->ArgsProduct({{10'000, 1'000'000}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
