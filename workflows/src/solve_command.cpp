// `fdem solve`: scene + mesh -> frames, energy ledger, impactor history, run.json.
#include <fmt/format.h>
#include <omp.h>
#include <spdlog/spdlog.h>

#include <filesystem>

#include "fdem/common/files.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/solver/mesh_reader.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/simulation.hpp"
#include "fdem/workflows/cli.hpp"

namespace fdem::workflows {

int solveCommand(const SolveOptions& options) {
  const Scene scene = loadScene(options.scene);
  const solver::MeshModel mesh = solver::readMesh(options.mesh);
  solver::SolverModel model = solver::buildModel(scene, mesh);
  if (options.threads > 0) {
    omp_set_num_threads(options.threads);
  } else if (scene.solver.threads > 0) {
    omp_set_num_threads(scene.solver.threads);
  }
  solver::RunOptions run;
  run.out_dir = options.out;
  // Absolute, so that `fdem post` finds the scene from any working directory.
  run.scene_file = std::filesystem::absolute(options.scene).lexically_normal().string();
  run.scene_hash = sha256Hex(readFileBytes(options.scene));
  run.mesh_file = options.mesh;
  run.mesh_hash = sha256Hex(readFileBytes(options.mesh));
  run.progress = true;
  spdlog::info("solving scene '{}' on {} with {} threads", scene.name, options.mesh,
               omp_get_max_threads());
  const solver::RunSummary summary = solver::runSimulation(scene, std::move(model), run);
  spdlog::info(
      "{} steps of {} in {:.1f} s ({:.3g} element-steps/s), energy balance error {:.2e}, {} frames "
      "in {}",
      summary.steps, formatQuantity(summary.dt, dim::kTime), summary.wall_seconds,
      summary.element_steps_per_second, summary.energy_balance_error, summary.frames, options.out);
  if (summary.stopped) {
    spdlog::error("{}: the run stopped early: {}; the frames written so far are kept in {}",
                  scene.file, summary.stopped->message, options.out);
    return kExitInternalFailure;
  }
  return kExitSuccess;
}

}  // namespace fdem::workflows
