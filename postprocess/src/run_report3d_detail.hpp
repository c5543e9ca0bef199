// The 3D analysis as analyseRun calls it once it has checked the folder and read run.json and the
// scene (private to the postprocess library): one entry point for both dimensions.
#pragma once

#include <fmt/format.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "fdem/common/scene.hpp"
#include "fdem/postprocess/run_report3d.hpp"
#include "fdem/postprocess/vtu_reader.hpp"

namespace fdem::postprocess {

// A ply's name and material from the scene when its plies match the results' (scene_used), else
// ply0, ply1, … without a material; glass by density, scene or not (interlayers may have
// fracture properties too: PVB tears). PlyRecord: PlyInfo (2D) or Ply3d.
template <class PlyRecord>
void identifyPly(PlyRecord& ply, std::size_t p, const std::optional<Scene>& scene,
                 bool scene_used) {
  ply.name = scene_used ? scene->geometry.plies[p].name : fmt::format("ply{}", p);
  if (scene_used) ply.material = scene->geometry.plies[p].material;
  ply.glass = ply.density >= kGlassDensityThreshold;
}

struct RunHeader3d {
  std::string status, stop_reason;
  std::vector<std::string> warnings;
};
RunAnalysis3d analyseRun3dFrom(const std::filesystem::path& results,
                               const std::vector<PvdEntry>& entries,
                               const std::optional<Scene>& scene, const RunHeader3d& header);

}  // namespace fdem::postprocess
