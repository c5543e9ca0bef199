// The 3D analysis as analyseRun calls it once it has checked the folder and read run.json and the
// scene (private to the postprocess library): one entry point for both dimensions.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "fdem/common/scene.hpp"
#include "fdem/postprocess/run_report3d.hpp"
#include "fdem/postprocess/vtu_reader.hpp"

namespace fdem::postprocess {

struct RunHeader3d {
  std::string status, stop_reason;
  std::vector<std::string> warnings;
};
RunAnalysis3d analyseRun3dFrom(const std::filesystem::path& results,
                               const std::vector<PvdEntry>& entries,
                               const std::optional<Scene>& scene, const RunHeader3d& header);

}  // namespace fdem::postprocess
