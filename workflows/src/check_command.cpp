// `fdem check`: validates a scene, a workflow or a studies file and prints what each run would
// cost, without meshing or solving.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "fdem/common/files.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/workflows/cli.hpp"
#include "fdem/workflows/workflow.hpp"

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

namespace {

// The cases of one workflow, validated: their lines of `fdem check`'s output and check.json.
nlohmann::json checkCases(const Workflow& workflow, std::string& text) {
  nlohmann::json cases = nlohmann::json::array();
  for (const Case& c : workflow.cases) {
    const Scene scene = validateCase(workflow, c);
    nlohmann::json values = nlohmann::json::object();
    for (const Assignment& a : c.assignments) values[a.path.text] = a.text;
    cases.push_back({{"name", c.name}, {"scene", scene.name}, {"parameters", values}});
    text += fmt::format("  case {}: scene '{}' is valid\n", c.name, scene.name);
  }
  return cases;
}

// Prints the check's text and, with --out, writes check.json.
int finishCheck(const CheckCommandOptions& options, const std::string& text,
                const nlohmann::json& summary) {
  std::fputs(text.c_str(), stderr);
  if (!options.out.empty()) {
    std::filesystem::create_directories(options.out);
    writeFileAtomically(std::filesystem::path(options.out) / "check.json", summary.dump(2) + "\n");
  }
  return kExitSuccess;
}

int checkStudies(const CheckCommandOptions& options) {
  const StudiesFile file = loadStudies(options.scene);
  std::size_t total = 0;
  for (const Study& s : file.studies) total += s.workflow.cases.size();
  std::string text = fmt::format("{}: studies '{}' are valid: {} studies, {} case(s)\n", file.file,
                                 file.name, file.studies.size(), total);
  nlohmann::json studies = nlohmann::json::array();
  for (const Study& s : file.studies) {
    text += fmt::format(" study {}: {} case(s), stages mesh..{}, {} error figure(s)\n", s.name,
                        s.workflow.cases.size(), stageName(s.workflow.stop_after), s.errors.size());
    nlohmann::json errors = nlohmann::json::array();
    for (const auto& e : s.errors) errors.push_back(e.figure);
    studies.push_back(
        {{"name", s.name}, {"cases", checkCases(s.workflow, text)}, {"errors", errors}});
  }
  return finishCheck(
      options, text,
      {{"workflow", file.name}, {"file", file.file}, {"valid", true}, {"studies", studies}});
}

}  // namespace

int checkWorkflowCommand(const CheckCommandOptions& options) {
  if (isStudiesFile(options.scene)) return checkStudies(options);
  const Workflow workflow = loadWorkflow(options.scene);
  std::string text =
      fmt::format("{}: workflow '{}' is valid: {} case(s), stages mesh..{}\n", workflow.file,
                  workflow.name, workflow.cases.size(), stageName(workflow.stop_after));
  nlohmann::json cases = nlohmann::json::array();
  for (const Case& c : workflow.cases) {
    const Scene scene = validateCase(workflow, c);
    nlohmann::json values = nlohmann::json::object();
    for (const Assignment& a : c.assignments) values[a.path.text] = a.text;
    cases.push_back({{"name", c.name}, {"scene", scene.name}, {"parameters", values}});
    text += fmt::format("  case {}: scene '{}' is valid\n", c.name, scene.name);
  }
  return finishCheck(
      options, text,
      {{"workflow", workflow.name}, {"file", workflow.file}, {"valid", true}, {"cases", cases}});
}

}  // namespace fdem::workflows
