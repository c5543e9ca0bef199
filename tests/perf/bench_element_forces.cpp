// Element force benchmark: one triangle force pass plus the per-node gather on structured meshes
// of 10k, 100k and 1M triangles, 1 and 2 threads, neo-Hookean and viscoelastic (2 Prony terms).
// A figure, not a timed test: run build/bin/bench_element_forces on a Release build.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "fdem/solver/kernels/element_forces.hpp"
#include "fdem/solver/state.hpp"

namespace {

using namespace fdem::solver;

struct Problem {
  ElementState el;
  NodeIncidence inc;
  std::vector<double> x, v, f;
  std::vector<MaterialLaw> laws;
};

// nx x ny unit cells of 1 mm, each split in two, stretched by 1 % with a small waviness so the
// stresses differ from element to element; damped, so the velocity path is timed too.
Problem structured(std::size_t elements, LawKind kind) {
  const std::size_t ny = static_cast<std::size_t>(std::sqrt(static_cast<double>(elements) / 4.0));
  const std::size_t nx = elements / (2 * ny);
  const double h = 1e-3;
  Problem p;
  const std::size_t nn = (nx + 1) * (ny + 1);
  std::vector<double> X(2 * nn);
  p.x.resize(2 * nn);
  p.v.resize(2 * nn);
  p.f.assign(2 * nn, 0.0);
  for (std::size_t j = 0; j <= ny; ++j)
    for (std::size_t i = 0; i <= nx; ++i) {
      const std::size_t n = j * (nx + 1) + i;
      X[2 * n] = h * static_cast<double>(i);
      X[2 * n + 1] = h * static_cast<double>(j);
      p.x[2 * n] = 1.01 * X[2 * n] + 1e-5 * std::sin(static_cast<double>(j));
      p.x[2 * n + 1] = X[2 * n + 1] + 1e-5 * std::cos(static_cast<double>(i));
      p.v[2 * n] = 0.1 * std::sin(static_cast<double>(i + j));
      p.v[2 * n + 1] = 0.1 * std::cos(static_cast<double>(i * j));
    }
  ElementState& el = p.el;
  for (std::size_t j = 0; j < ny; ++j)
    for (std::size_t i = 0; i < nx; ++i) {
      const auto a = static_cast<std::int32_t>(j * (nx + 1) + i);
      const auto b = a + 1, d = static_cast<std::int32_t>(a + nx + 1), c = d + 1;
      el.nodes.insert(el.nodes.end(), {a, b, c, a, c, d});
    }
  const std::size_t ne = el.nodes.size() / 3;
  el.material.assign(ne, 0);
  el.body.assign(ne, 0);
  el.ply.assign(ne, 0);
  el.inv_ref.resize(4 * ne);
  el.area0.resize(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    const std::int32_t* c = &el.nodes[3 * e];
    referenceGeometry(&X[2 * c[0]], &X[2 * c[1]], &X[2 * c[2]], &el.inv_ref[4 * e], el.area0[e]);
  }
  el.stress.assign(4 * ne, 0.0);
  el.strain_energy.assign(ne, 0.0);
  el.nodal_force.assign(6 * ne, 0.0);
  MaterialLaw law;
  law.kind = kind;
  law.neo_hookean = {2.0e10, 3.0e10, 10.0};
  law.prony = {2e9, 0.69e6, {999.31e6, 1e6}, {12.6, 1000.0}, 10.0};
  p.laws = {law};
  el.assignHistory(kind == LawKind::Viscoelastic ? pronyHistoryStride(2) : 0,
                   [](std::size_t) { return true; });
  p.inc = buildNodeIncidence(nn, el.nodes, 3);
  return p;
}

// Args: element count, threads, law (0 neo-Hookean, 1 viscoelastic).
void BM_ElementForces(benchmark::State& state) {
  const auto kind = state.range(2) == 0 ? LawKind::NeoHookean : LawKind::Viscoelastic;
  Problem p = structured(static_cast<std::size_t>(state.range(0)), kind);
  const int previous = omp_get_max_threads();
  omp_set_num_threads(static_cast<int>(state.range(1)));
  const ElementForceParams params{p.laws, PlaneKind::Strain, 1.0, 1e-8};
  for (auto _ : state) {
    const ElementForceReport r = computeElementForces(params, p.x, p.v, p.el);
    gatherElementForces(p.inc, p.el.nodal_force, p.f);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(p.f.data());
    benchmark::ClobberMemory();
  }
  omp_set_num_threads(previous);
  const auto ne = static_cast<double>(p.el.count());
  state.counters["elements"] = ne;
  state.counters["element_steps_per_s"] =
      benchmark::Counter(ne, benchmark::Counter::kIsIterationInvariantRate);
}

void elementArgs(benchmark::internal::Benchmark* b) {
  for (std::int64_t law : {0, 1})
    for (std::int64_t n : {10'000, 100'000, 1'000'000})
      for (std::int64_t threads : {1, 2}) b->Args({n, threads, law});
  b->ArgNames({"elements", "threads", "visco"});
}

BENCHMARK(BM_ElementForces)->Apply(elementArgs)->UseRealTime()->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
