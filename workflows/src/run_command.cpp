// `fdem run WORKFLOW.yaml --out DIR` and `fdem check WORKFLOW.yaml`: a workflow validated case
// by case, then run (or only checked).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "fdem/common/error.hpp"
#include "fdem/common/files.hpp"
#include "fdem/postprocess/comparison.hpp"
#include "fdem/postprocess/pictures.hpp"
#include "fdem/workflows/cli.hpp"
#include "fdem/workflows/workflow.hpp"
#include "fdem/workflows/workflow_run.hpp"

namespace fdem::workflows {
namespace {

namespace fs = std::filesystem;
namespace pp = fdem::postprocess;

// The study's comparison from the manifest and each case's report: DIR/comparison.{json,csv,md}
// and its plots, written only when every case got as far as post or failed trying. A failure
// here is reported and leaves the cases' outputs as they are.
void writeComparison(const Workflow& workflow, const fs::path& out) {
  const nlohmann::json manifest = nlohmann::json::parse(readFileBytes(out / "manifest.json"));
  std::vector<pp::ComparisonCase> cases;
  for (const Case& c : workflow.cases) {
    pp::ComparisonCase row;
    row.name = c.name;
    for (const Assignment& a : c.assignments)
      row.swept.push_back(
          {a.path.text, a.text,
           a.numeric_value ? *a.numeric_value : std::numeric_limits<double>::quiet_NaN()});
    row.report_json = out / c.name / "report" / "report.json";
    row.status = "not run";
    for (const auto& entry : manifest.value("cases", nlohmann::json::array())) {
      if (entry.value("name", "") != c.name) continue;
      const auto stages = entry.value("stages", nlohmann::json::object());
      for (const auto& [stage, info] : stages.items()) {
        row.wall_seconds += info.value("wall_seconds", 0.0);
        const std::string status = info.value("status", "");
        if (status == "failed" && row.reason.empty())
          row.reason = fmt::format("{}: {}", stage, info.value("error", "failed"));
      }
      const auto post = stages.value("post", nlohmann::json::object());
      const std::string post_status = post.value("status", "");
      row.status =
          (post_status == "done" || post_status == "skipped") && fs::exists(row.report_json)
              ? "done"
              : entry.value("status", "not run");
      if (row.status == "done") row.reason.clear();
    }
    cases.push_back(std::move(row));
  }
  const pp::ComparisonTable table = pp::buildComparison(cases);
  std::vector<std::string> plots;
  std::string note;
  {
    const pp::HeadlessDisplay display;
    if (!display.available()) {
      note = fmt::format("Plots were not rendered: {}.", display.reason());
    } else {
      try {
        plots = pp::renderComparisonPlots(table, out, workflow.combine == Combine::Product);
      } catch (const std::exception& e) {
        note = fmt::format("Plots were not rendered: {}.", e.what());
      }
    }
  }
  writeFileAtomically(out / "comparison.json", pp::comparisonJson(table));
  writeFileAtomically(out / "comparison.csv", pp::comparisonCsv(table));
  writeFileAtomically(out / "comparison.md", pp::comparisonMarkdown(table, plots, note));
  if (!note.empty()) spdlog::warn("run: {}", note);
  spdlog::info("run: comparison of {} cases in {} ({} plots)", table.rows.size(),
               (out / "comparison.md").string(), plots.size());
}

}  // namespace

int runCommand(const RunCommandOptions& options) {
  std::optional<Stage> from;
  if (!options.from.empty()) {
    from = stageFromName(options.from);
    if (!from)
      throw InputError("--from",
                       fmt::format("got '{}', expected one of: mesh, solve, post", options.from));
  }
  if (!isWorkflowFile(options.workflow))
    throw InputError(options.workflow,
                     "is a scene, not a workflow (it has no top-level `scene` key): mesh and "
                     "solve it with `fdem mesh` and `fdem solve`, or name it in a workflow's "
                     "`scene:`");
  // Every case is validated before anything is written: bad input leaves DIR untouched.
  const Workflow workflow = loadWorkflow(options.workflow);
  WorkflowRunOptions run;
  run.out = options.out;
  run.force = options.force;
  run.from = from;
  run.jobs = options.jobs;
  const int code = runWorkflow(workflow, run);
  if (workflow.stop_after == Stage::Post &&
      (code == kExitSuccess || code == kExitSomeCasesFailed)) {
    try {
      writeComparison(workflow, options.out);
    } catch (const std::exception& e) {
      spdlog::error("run: the comparison could not be written: {}", e.what());
      return code == kExitSuccess ? kExitInternalFailure : code;
    }
  }
  return code;
}

int checkWorkflowCommand(const CheckCommandOptions& options) {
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
  std::fputs(text.c_str(), stderr);
  if (!options.out.empty()) {
    const nlohmann::json summary = {
        {"workflow", workflow.name}, {"file", workflow.file}, {"valid", true}, {"cases", cases}};
    std::filesystem::create_directories(options.out);
    writeFileAtomically(std::filesystem::path(options.out) / "check.json", summary.dump(2) + "\n");
  }
  return kExitSuccess;
}

}  // namespace fdem::workflows
