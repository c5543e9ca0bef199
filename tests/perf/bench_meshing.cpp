// Meshing benchmark: wall time of gmsh meshing and of the CGAL checks, and element counts, for
// 2D laminates (~10k and ~100k triangles) and 3D quarter plates (~100k and ~1M tetrahedra).
// A figure, not a timed test: run build/bin/bench_meshing on a Release build.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <chrono>
#include <filesystem>

#include "../common/reference_materials.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/preprocess/checks.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/preprocess/report.hpp"

namespace {

using namespace fdem;

const char* kMaterials = fdem::testing::kReferenceMaterials;

// The laminate_2d_ball geometry with the impact zone meshed at `fine_mm`.
std::string scene2d(double fine_mm) {
  return fmt::format(R"(name: bench2d
geometry:
  dimension: 2d
  span: 100 mm
  plies:
    - {{name: outer, material: glass, thickness: 4.76 mm}}
    - {{name: interlayer, material: pvb, thickness: 1.52 mm}}
    - {{name: inner, material: glass, thickness: 4.76 mm}}
  supports: [{{name: line, type: simple, positions: [45 mm]}}]
impactor: {{shape: cylinder, radius: 3.97 mm, material: steel, gap: 0.05 mm, velocity: 39.6 m/s}}
mesh:
  element_size: 2 mm
  impact_zone: {{radius: 10 mm, element_size: {} mm, transition: 25 mm}}
  fracture: [{{plies: [outer, inner], radius: 10 mm}}]
  checks: {{downgrade: [cohesive_zone]}}
)",
                     fine_mm) +
         kMaterials;
}

// The laminate_3d_plate geometry with global size `coarse_mm` and impact zone size `fine_mm`.
std::string scene3d(double coarse_mm, double fine_mm) {
  return fmt::format(R"(name: bench3d
geometry:
  dimension: 3d
  span: 60 mm
  width: 60 mm
  symmetry: quarter
  plies:
    - {{name: outer, material: glass, thickness: 4.76 mm}}
    - {{name: interlayer, material: pvb, thickness: 1.52 mm}}
    - {{name: inner, material: glass, thickness: 4.76 mm}}
  supports: [{{name: ring, type: simple, positions: [25 mm]}}]
impactor: {{shape: sphere, radius: 3.97 mm, material: steel, gap: 0.05 mm, velocity: 39.6 m/s, impact_point: [0, 0]}}
mesh:
  element_size: {} mm
  impact_zone: {{radius: 5 mm, element_size: {} mm, transition: 15 mm}}
  min_elements_through_ply: 3
  fracture: [{{plies: [outer], radius: 5 mm}}]
  checks: {{downgrade: [cohesive_zone, aspect_ratio, min_angle]}}
)",
                     coarse_mm, fine_mm) +
         kMaterials;
}

void runMeshing(benchmark::State& state, const std::string& text) {
  const Scene scene = parseScene(InputDocument::fromString(text, "bench.yaml"));
  const auto msh = std::filesystem::temp_directory_path() / "fdem_bench_mesh.msh";
  std::size_t cells = 0, nodes = 0;
  double mesh_s = 0, check_s = 0, write_s = 0;
  for (auto _ : state) {
    const preprocess::MeshOutput out = preprocess::meshScene(scene, msh);
    const auto t0 = std::chrono::steady_clock::now();
    const auto checks =
        preprocess::runMeshChecks(out.mesh, preprocess::checkOptionsFor(scene));
    check_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(checks.data());
    cells = out.mesh.cells.size();
    nodes = out.mesh.nodes.size();
    mesh_s = out.timings.geometry + out.timings.meshing;
    write_s = out.timings.extraction;
  }
  state.counters["elements"] = static_cast<double>(cells);
  state.counters["nodes"] = static_cast<double>(nodes);
  state.counters["mesh_s"] = mesh_s;
  state.counters["write_s"] = write_s;
  state.counters["checks_s"] = check_s;
  state.counters["elements_per_s"] = static_cast<double>(cells) / mesh_s;
  std::filesystem::remove(msh);
}

void BM_Mesh2D(benchmark::State& state) {
  runMeshing(state, scene2d(static_cast<double>(state.range(0)) / 1000.0));
}
void BM_Mesh3D(benchmark::State& state) {
  runMeshing(state, scene3d(static_cast<double>(state.range(0)) / 1000.0,
                            static_cast<double>(state.range(1)) / 1000.0));
}

// Arguments are sizes in micrometres.
BENCHMARK(BM_Mesh2D)->Arg(300)->Arg(75)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_Mesh3D)
    ->Args({3000, 500})
    ->Args({1200, 200})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
