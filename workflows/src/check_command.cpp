// `fdem check`: validates a scene and prints what it would cost, without meshing or solving.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "fdem/common/files.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/workflows/cli.hpp"

namespace fdem::workflows {

int checkCommand(const CheckCommandOptions& options) {
  const Scene scene = loadScene(options.scene);
  preprocess::validateForMeshing(scene);
  nlohmann::json summary;
  summary["scene"] = scene.name;
  summary["file"] = scene.file;
  summary["valid"] = true;
  nlohmann::json plies = nlohmann::json::array();
  std::string text = fmt::format("{}: scene '{}' is valid\n", scene.file, scene.name);
  for (std::size_t i = 0; i < scene.geometry.plies.size(); ++i) {
    const Ply& p = scene.geometry.plies[i];
    const Material& m = scene.material(p.material);
    nlohmann::json pj = {{"name", p.name},
                         {"material", p.material},
                         {"thickness", p.thickness},
                         {"fractures", scene.plyMayFracture(i)},
                         {"p_wave_speed", m.pWaveSpeed(scene.geometry.formulation)}};
    std::string line =
        fmt::format("  ply {:<12} {:<10} {:.4g} mm, c_p {:.0f} m/s", p.name, p.material,
                    p.thickness * 1e3, m.pWaveSpeed(scene.geometry.formulation));
    if (scene.plyMayFracture(i) && m.fracture) {
      const double lcz = m.cohesiveZoneLength();
      pj["cohesive_zone_length"] = lcz;
      line += fmt::format(", fractures (l_cz {:.3g} mm)", lcz * 1e3);
    }
    plies.push_back(pj);
    text += line + "\n";
  }
  summary["plies"] = plies;
  std::fputs(text.c_str(), stderr);
  if (!options.out.empty()) {
    writeFileAtomically(std::filesystem::path(options.out) / "check.json", summary.dump(2) + "\n");
  }
  return kExitSuccess;
}

}  // namespace fdem::workflows
