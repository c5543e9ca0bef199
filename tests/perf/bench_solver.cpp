// Whole-step benchmark of the explicit solver: a 2D laminate (laminate_2d_ball geometry) with the
// impactor in contact, at ~10k, ~100k and ~1M triangles, on 1 and 2 threads, elastic (mode 0),
// with joint elements on every edge within 10 mm of the impact (mode 1), and on demand in the
// fracturing phase, 6 us into the impact with cracks growing (mode 2). Prints
// triangle-steps per second, each phase's share, NBS detection time per element and memory per
// triangle (the capacities of the solver's arrays). A figure, not a timed test: run
// build/bin/bench_solver on a Release build.
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include "fdem/common/scene.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/solver/mesh_reader.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/simulation.hpp"

namespace {

using namespace fdem;

// 0: fracture off; 1: joints pre-inserted on every edge within 10 mm of the impact; 2: on
// demand, every ply may crack anywhere (the ball example's fracture properties and contact).
enum Mode { kElastic = 0, kPreInserted = 1, kOnDemand = 2 };

std::string sceneText(double fine_mm, int mode) {
  const bool fractures = mode != kElastic;
  const std::string fracture = mode == kPreInserted ? R"(
  fracture: [{plies: [outer, interlayer, inner], radius: 10 mm}])"
                                                    : "";
  // Pre-inserted joints take a penalty of 100 E (the top of the documented 10-100): at the default
  // 50 E, the 0.3 mm zone's longest glass joint (0.4 mm) would store 61 % of G_I in its elastic
  // range, which the model refuses (at most half). The penalty's value costs nothing per step.
  const std::string glass_fracture =
      fractures ? std::string(", fracture: {tensile_strength: 45 MPa, shear_strength: 400 MPa, "
                              "internal_friction: 0.5, fracture_energy_I: 8 J/m2, "
                              "fracture_energy_II: 40 J/m2") +
                      (mode == kPreInserted ? ", penalty_factor: 100}" : "}")
                : "";
  const std::string pvb_fracture =
      fractures ? "\n    fracture: {tensile_strength: 25 MPa, fracture_energy_I: 5000 J/m2}" : "";
  const std::string interfaces =
      fractures ? "interfaces: [{between: [glass, pvb], bond: {tensile_strength: 8 MPa, "
                  "fracture_energy_I: 600 J/m2, fracture_energy_II: 1000 J/m2}}]\n"
                : "";
  const std::string solver =
      mode == kOnDemand ? "solver: {contact: {friction: 0.1}}"
      : mode == kPreInserted
          ? "solver: {fracture_insertion: intrinsic, contact: {penalty_factor: 10, friction: 0.1}}"
          : "solver: {contact: {penalty_factor: 10, friction: 0.1}}";
  return fmt::format(R"(name: bench
geometry:
  dimension: 2d
  span: 100 mm
  plies:
    - {{name: outer, material: glass, thickness: 4.76 mm}}
    - {{name: interlayer, material: pvb, thickness: 1.52 mm}}
    - {{name: inner, material: glass, thickness: 4.76 mm}}
  supports: [{{name: line, type: simple, positions: [45 mm]}}]
impactor: {{shape: cylinder, radius: 3.97 mm, material: steel, gap: 0.0005 mm, velocity: 39.6 m/s}}
mesh:
  element_size: 2 mm{}
  impact_zone: {{radius: 10 mm, element_size: {} mm, transition: 25 mm}}
  checks: {{downgrade: [cohesive_zone]}}{}
materials:
  glass: {{E: 70 GPa, nu: 0.22, density: 2500 kg/m3{}}}
  pvb:
    model: viscoelastic
    density: 1100 kg/m3
    bulk_modulus: 2 GPa
    long_term_shear_modulus: 0.69 MPa
    prony: [{{shear_modulus: 999.31 MPa, decay_rate: 12.6 1/s}}]{}
  steel: {{E: 210 GPa, nu: 0.3, density: 7850 kg/m3}}
{}{}
)",
                     mode == kOnDemand ? "\n  algorithm: delaunay" : "", fine_mm, fracture,
                     glass_fracture, pvb_fracture, interfaces, solver);
}

struct Case {
  Scene scene;
  solver::MeshModel mesh;
};

// Meshing a million triangles takes gmsh ~20 s: each size is meshed once.
const Case& meshedCase(int fine_um, int mode) {
  static std::map<std::pair<int, int>, std::unique_ptr<Case>> cache;
  auto& slot = cache[{fine_um, mode}];
  if (!slot) {
    slot = std::make_unique<Case>();
    slot->scene =
        parseScene(InputDocument::fromString(sceneText(fine_um / 1000.0, mode), "bench.yaml"));
    const auto msh = std::filesystem::temp_directory_path() /
                     fmt::format("fdem_bench_solver_{}_{}.msh", fine_um, mode);
    preprocess::meshScene(slot->scene, msh);
    slot->mesh = solver::readMesh(msh);
  }
  return *slot;
}

void BM_Step(benchmark::State& state) {
  const int fine_um = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const int mode = static_cast<int>(state.range(2));
  const Case& c = meshedCase(fine_um, mode);
  omp_set_num_threads(threads);
  solver::SolverModel model = solver::buildModel(c.scene, c.mesh);
  const solver::SimulationSettings settings = solver::settingsFor(c.scene, model);
  const std::size_t elements = model.elements.count();
  solver::Simulation sim(std::move(model), settings);
  // Into contact first: the ball starts 0.5 um above the plate. On demand, on into the
  // fracturing phase: 6 us in, the cone and the crushed zone are growing and their faces touch.
  while (sim.couples() == 0 || sim.steps() < 50 || (mode == kOnDemand && sim.time() < 6e-6))
    if (sim.step()) {
      state.SkipWithError("the run stopped before the measurement");
      return;
    }
  const double memory = static_cast<double>(sim.memoryBytes());
  const auto memory_parts = sim.memoryParts();
  const auto timers_before = sim.timers().entries();
  std::int64_t steps = 0;
  for (auto _ : state) {
    if (sim.step()) state.SkipWithError("the run stopped");
    ++steps;
  }
  state.counters["elements"] = static_cast<double>(elements);
  state.counters["triangle_steps_per_s"] = benchmark::Counter(
      static_cast<double>(elements) * static_cast<double>(steps), benchmark::Counter::kIsRate);
  state.counters["bytes_per_triangle"] = memory / static_cast<double>(elements);
  for (const auto& [part, bytes] : memory_parts) {
    std::string name = "bytes_per_triangle_" + part;
    std::replace(name.begin(), name.end(), ' ', '_');
    state.counters[name] = static_cast<double>(bytes) / static_cast<double>(elements);
  }
  state.counters["couples"] = static_cast<double>(sim.couples());
  state.counters["joints"] = static_cast<double>(sim.model().joints.count());
  double total = 0;
  std::map<std::string, double> phase;
  for (const auto& [label, e] : sim.timers().entries()) {
    auto it = timers_before.find(label);
    const double s = e.seconds - (it == timers_before.end() ? 0.0 : it->second.seconds);
    phase[label] = s;
    total += s;
  }
  for (const auto& [label, s] : phase) state.counters["share_" + label] = s / total;
  const auto det = sim.timers().entries().find("contact_detection");
  if (det != sim.timers().entries().end() && det->second.launches > 0)
    state.counters["nbs_ns_per_active_element"] =
        det->second.seconds / static_cast<double>(det->second.launches) /
        static_cast<double>(sim.model().contact_active.size()) * 1e9;
}

BENCHMARK(BM_Step)
    ->ArgsProduct({{300, 75, 24}, {1, 2}, {0}})
    ->ArgsProduct({{300, 75}, {1, 2}, {1}})
    ->ArgsProduct({{150, 75}, {1, 2}, {2}})
    ->ArgNames({"fine_um", "threads", "mode"})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
