// `fdem check`: validates a scene, a workflow or a studies file and prints what each run would
// cost, without meshing or solving.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "fdem/common/error.hpp"
#include "fdem/common/files.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/workflows/cli.hpp"
#include "fdem/workflows/run_cost.hpp"
#include "fdem/workflows/workflow.hpp"

namespace fdem::workflows {

namespace {

nlohmann::json costJson(const RunCost& c) {
  return {{"elements", c.elements},
          {c.pre_inserted ? "joints" : "facets", c.facets},
          {"dt", c.dt},
          {"dt_cause", c.dt_cause},
          {"steps", c.steps},
          {"frames", c.frames},
          {"disk_bytes", c.disk_bytes},
          {"threads", c.threads},
          {"wall_seconds", {{"low", c.wall_seconds_low}, {"high", c.wall_seconds_high}}},
          {"warnings", c.warnings}};
}

// A case's cost; a refusal names the case, since its key may come from the workflow's override.
RunCost caseCost(const Scene& scene, const std::string& case_name) {
  try {
    return estimateRunCost(scene);
  } catch (const InputError& e) {
    if (case_name.empty()) throw;
    throw InputError(e.where(), e.value(), e.expected() + " (case " + case_name + ")", e.hint());
  }
}

// The cost table of a workflow's cases, with a line of totals.
struct CostTable {
  static constexpr std::size_t kShownRows = 40;
  std::vector<std::pair<std::string, RunCost>> rows;

  std::string text() const {
    std::string s =
        fmt::format("  {:<44} {:>9} {:>9} {:>10} {:>9} {:>7} {:>9} {:>17}\n", "case", "elements",
                    "facets", "step", "steps", "frames", "disk", "wall time");
    RunCost total;
    std::size_t shown = 0;
    for (const auto& [name, c] : rows) {
      if (shown++ < kShownRows) s += row(name.size() > 44 ? name.substr(0, 41) + "..." : name, c);
      total.elements += c.elements;
      total.facets += c.facets;
      total.steps += c.steps;
      total.frames += c.frames;
      total.disk_bytes += c.disk_bytes;
      total.wall_seconds_low += c.wall_seconds_low;
      total.wall_seconds_high += c.wall_seconds_high;
    }
    if (rows.size() > kShownRows)
      s += fmt::format("  ... and {} more cases (check --out DIR writes every one to check.json)\n",
                       rows.size() - kShownRows);
    if (rows.size() > 1) s += row(fmt::format("all {} cases, one at a time", rows.size()), total);
    return s;
  }

  double wallHigh() const {
    double w = 0.0;
    for (const auto& r : rows) w += r.second.wall_seconds_high;
    return w;
  }
  double diskBytes() const {
    double b = 0.0;
    for (const auto& r : rows) b += r.second.disk_bytes;
    return b;
  }

 private:
  static std::string row(const std::string& name, const RunCost& c) {
    return fmt::format("  {:<44} {:>9} {:>9} {:>10} {:>9} {:>7} {:>9} {:>17}\n", name,
                       formatCount(c.elements), formatCount(c.facets),
                       c.dt > 0.0 ? formatStep(c.dt) : std::string("-"), formatCount(c.steps),
                       formatCount(c.frames), formatBytes(c.disk_bytes),
                       formatWallRange(c.wall_seconds_low, c.wall_seconds_high));
  }
};

// The cases of one workflow, validated and costed: their lines of `fdem check`'s output and
// check.json.
nlohmann::json checkCases(const Workflow& workflow, std::string& text, CostTable& table) {
  nlohmann::json cases = nlohmann::json::array();
  for (const Case& c : workflow.cases) {
    const Scene scene = validateCase(workflow, c);
    const RunCost cost = caseCost(scene, c.name);
    nlohmann::json values = nlohmann::json::object();
    for (const Assignment& a : c.assignments) values[a.path.text] = a.text;
    cases.push_back({{"name", c.name},
                     {"scene", scene.name},
                     {"parameters", values},
                     {"cost", costJson(cost)}});
    text += fmt::format("  case {}: scene '{}' is valid\n", c.name, scene.name);
    for (const std::string& w : cost.warnings) text += "    warning: " + w + "\n";
    table.rows.emplace_back(c.name, cost);
  }
  return cases;
}

// The cost table after the cases, and a warning when all of them take long.
void appendTable(const CostTable& table, std::string& text, nlohmann::json& summary) {
  text +=
      "what the runs will cost (estimated from the scenes; docs/input.md, \"What a run will "
      "cost\"):\n";
  text += table.text();
  const double high = table.wallHigh();
  summary["wall_seconds_high"] = high;
  if (high > kWarnWallSeconds && table.rows.size() > 1)
    text += fmt::format(
        "  warning: all cases take up to {} one at a time: fdem run --jobs divides the cores "
        "among cases, it does not add any\n",
        formatSeconds(high));
  if (table.diskBytes() > kWarnDiskBytes && table.rows.size() > 1)
    text += fmt::format("  warning: all cases' frames may take {} of disk (over {})\n",
                        formatBytes(table.diskBytes()), formatBytes(kWarnDiskBytes));
  summary["disk_bytes"] = table.diskBytes();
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
  CostTable table;
  for (const Study& s : file.studies) {
    text += fmt::format(" study {}: {} case(s), stages mesh..{}, {} error figure(s)\n", s.name,
                        s.workflow.cases.size(), stageName(s.workflow.stop_after), s.errors.size());
    nlohmann::json errors = nlohmann::json::array();
    for (const auto& e : s.errors) errors.push_back(e.figure);
    CostTable study_table;
    studies.push_back({{"name", s.name},
                       {"cases", checkCases(s.workflow, text, study_table)},
                       {"errors", errors}});
    for (auto& row : study_table.rows)
      table.rows.emplace_back(s.name + "/" + row.first, row.second);
  }
  nlohmann::json summary = {
      {"workflow", file.name}, {"file", file.file}, {"valid", true}, {"studies", studies}};
  appendTable(table, text, summary);
  return finishCheck(options, text, summary);
}

}  // namespace

int checkCommand(const CheckCommandOptions& options) {
  if (!options.out.empty()) requireWritableOutput(options.out);
  const Scene scene = loadScene(options.scene);
  preprocess::validateForMeshing(scene);
  const RunCost cost = caseCost(scene, "");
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
  summary["cost"] = costJson(cost);
  text +=
      "what the run will cost (estimated from the scene; docs/input.md, \"What a run will "
      "cost\"):\n";
  text += formatRunCost(cost);
  return finishCheck(options, text, summary);
}

int checkWorkflowCommand(const CheckCommandOptions& options) {
  if (!options.out.empty()) requireWritableOutput(options.out);
  if (isStudiesFile(options.scene)) return checkStudies(options);
  const Workflow workflow = loadWorkflow(options.scene);
  std::string text =
      fmt::format("{}: workflow '{}' is valid: {} case(s), stages mesh..{}\n", workflow.file,
                  workflow.name, workflow.cases.size(), stageName(workflow.stop_after));
  CostTable table;
  nlohmann::json summary = {{"workflow", workflow.name},
                            {"file", workflow.file},
                            {"valid", true},
                            {"cases", checkCases(workflow, text, table)}};
  appendTable(table, text, summary);
  return finishCheck(options, text, summary);
}

}  // namespace fdem::workflows
