// `fdem mesh`: scene -> mesh.msh, mesh_preview.vtu, mesh_report.json, all or nothing.
#include <spdlog/spdlog.h>

#include <chrono>
#include <fstream>
#include <sstream>

#include "fdem/common/files.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/preprocess/checks.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/preprocess/preview.hpp"
#include "fdem/preprocess/report.hpp"
#include "fdem/workflows/cli.hpp"

namespace fdem::workflows {

int meshCommand(const MeshOptions& options) {
  using namespace fdem::preprocess;
  const Scene scene = loadScene(options.scene);
  const std::string scene_hash = sha256Hex(readFileBytes(options.scene));
  requireWritableOutput(options.out);
  spdlog::info("meshing scene '{}' from {}", scene.name, options.scene);

  StagedOutputs outputs(options.out);
  const MeshOutput mesh = meshScene(scene, outputs.stage("mesh.msh"));
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<CheckResult> checks = runMeshChecks(mesh.mesh, checkOptionsFor(scene));
  const double check_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const nlohmann::json report = buildMeshReport(scene, scene_hash, mesh, checks, check_seconds);
  std::fputs(summarizeMeshReport(report).c_str(), stderr);

  const bool failed = anyFailed(checks);
  if (failed && !options.keep_failed) {
    spdlog::error(
        "{}: the mesh failed its checks (see above); nothing was written to {}. Fix the scene, "
        "downgrade a check in mesh.checks.downgrade, or use --keep-failed to inspect it",
        scene.file, options.out);
    return kExitBadInput;
  }
  writeMeshPreview(mesh.mesh, outputs.stage("mesh_preview.vtu"));
  {
    std::ofstream out(outputs.stage("mesh_report.json"));
    out << report.dump(2) << '\n';
    if (!out) throw InternalError("could not write mesh_report.json in " + options.out);
  }
  for (const auto& path : outputs.commit()) spdlog::info("wrote {}", path.string());
  if (failed) {
    spdlog::error("{}: the mesh failed its checks; outputs kept for inspection (--keep-failed)",
                  scene.file);
    return kExitBadInput;
  }
  return kExitSuccess;
}

}  // namespace fdem::workflows
