// `fdem run WORKFLOW.yaml --out DIR`: a workflow validated case by case, then run (`fdem check`
// of a workflow is in check_command.cpp).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>

#include "fdem/common/error.hpp"
#include "fdem/common/files.hpp"
#include "fdem/common/units.hpp"
#include "fdem/postprocess/comparison.hpp"
#include "fdem/postprocess/pictures.hpp"
#include "fdem/postprocess/verification.hpp"
#include "fdem/workflows/cli.hpp"
#include "fdem/workflows/workflow.hpp"
#include "fdem/workflows/workflow_run.hpp"

namespace fdem::workflows {
namespace {

namespace fs = std::filesystem;
namespace pp = fdem::postprocess;

// Each case as the manifest says it went: its swept values, status, failure and wall time.
std::vector<pp::ComparisonCase> casesOfRun(const Workflow& workflow, const fs::path& out) {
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
  return cases;
}

// Writes a summary of the run's cases. Their outputs stand without it: a failure is reported
// and turns a clean exit code into an internal failure, and leaves a worse one as it is.
int writeReport(int code, const std::string& what, const std::function<void()>& write) {
  try {
    write();
  } catch (const std::exception& e) {
    spdlog::error("run: {} could not be written: {}", what, e.what());
    return code == kExitSuccess ? kExitInternalFailure : code;
  }
  return code;
}

// The study's comparison from the manifest and each case's report: DIR/comparison.{json,csv,md}
// and its plots, written only when every case got as far as post or failed trying. A failure
// here is reported and leaves the cases' outputs as they are.
void writeComparison(const Workflow& workflow, const fs::path& out) {
  const pp::ComparisonTable table = pp::buildComparison(casesOfRun(workflow, out));
  std::vector<std::string> plots;
  const std::string note = pp::drawHeadless(
      [&] { plots = pp::renderComparisonPlots(table, out, workflow.combine == Combine::Product); },
      "Plots");
  writeFileAtomically(out / "comparison.json", pp::comparisonJson(table));
  writeFileAtomically(out / "comparison.csv", pp::comparisonCsv(table));
  writeFileAtomically(out / "comparison.md", pp::comparisonMarkdown(table, plots, note));
  if (!note.empty()) spdlog::warn("run: {}", note);
  spdlog::info("run: comparison of {} cases in {} ({} plots)", table.rows.size(),
               (out / "comparison.md").string(), plots.size());
}

// The speed-against-error report of a file of studies: DIR/verification.{md,json} and the plots
// beside them, from each study's manifest and its cases' report.json and run.json.
void writeVerification(const StudiesFile& file, const fs::path& out) {
  std::vector<pp::VerificationStudy> studies;
  for (const Study& study : file.studies) {
    const fs::path dir = out / study.name;
    pp::VerificationStudyInput input;
    input.name = study.name;
    input.description = study.workflow.description;
    for (const SweepParameter& p : study.workflow.sweep) input.parameters.push_back(p.path.text);
    input.errors = study.errors;
    for (const pp::ComparisonCase& c : casesOfRun(study.workflow, dir)) {
      pp::VerificationCase v;
      v.name = c.name;
      v.status = c.status;
      v.reason = c.reason;
      v.swept = c.swept;
      v.report_json = c.report_json;
      v.run_json = dir / c.name / "results" / "run.json";
      v.wall_seconds = c.wall_seconds;
      v.contact_modulus = study.contact_modulus;
      v.impactor_radius = study.impactor_radius;
      v.force_factor = study.force_factor;
      input.cases.push_back(std::move(v));
    }
    studies.push_back(pp::evaluateStudy(input));
  }
  std::vector<std::vector<std::string>> plots;
  const std::string note =
      pp::drawHeadless([&] { plots = pp::renderVerificationPlots(studies, out); }, "Plots");
  writeFileAtomically(out / "verification.json", pp::verificationJson(studies));
  writeFileAtomically(out / "verification.md", pp::verificationMarkdown(studies, plots, note));
  if (!note.empty()) spdlog::warn("run: {}", note);
  spdlog::info("run: verification report of {} studies in {}", studies.size(),
               (out / "verification.md").string());
}

// `fdem run` on a file of studies: each study into DIR/<study>/ (its own manifest and
// comparison), then the report of them all. A failing case fails its study's report row, not
// the others.
int runStudies(const StudiesFile& file, const WorkflowRunOptions& options) {
  int worst = kExitSuccess;
  bool all_posted = true;
  for (const Study& study : file.studies) {
    WorkflowRunOptions run = options;
    run.out = (fs::path(options.out) / study.name).string();
    spdlog::info("study '{}': {} case(s) in {}", study.name, study.workflow.cases.size(), run.out);
    const int code = runWorkflow(study.workflow, run);
    if (code != kExitSuccess && code != kExitSomeCasesFailed) return code;  // interrupted
    if (code != kExitSuccess) worst = code;
    if (study.workflow.stop_after != Stage::Post) {
      all_posted = false;
      continue;
    }
    worst = writeReport(worst, fmt::format("the comparison of study '{}'", study.name),
                        [&] { writeComparison(study.workflow, run.out); });
  }
  if (!all_posted) return worst;
  return writeReport(worst, "the verification report",
                     [&] { writeVerification(file, options.out); });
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
                     "is a scene, not a workflow (it has no top-level `scene` or `studies` key): "
                     "mesh and "
                     "solve it with `fdem mesh` and `fdem solve`, or name it in a workflow's "
                     "`scene:`");
  WorkflowRunOptions run;
  run.out = options.out;
  run.force = options.force;
  run.from = from;
  run.jobs = options.jobs;
  try {
    const double every = parseQuantityAs(options.checkpoint_every, dim::kTime);
    if (!(every > 0.0) || !std::isfinite(every)) throw UnitError("not a positive duration");
  } catch (const UnitError& e) {
    throw InputError(InputLocation{"--checkpoint-every", "", 0, 0}, options.checkpoint_every,
                     "a wall-clock duration with its unit, e.g. 5 min or 30 s", e.what());
  }
  run.checkpoint_every = options.checkpoint_every;
  // Every case is validated before anything is written: bad input leaves DIR untouched.
  if (isStudiesFile(options.workflow)) {
    const StudiesFile file = loadStudies(options.workflow);
    if (options.jobs < 1)
      throw InputError("--jobs",
                       fmt::format("got {}, expected a number of jobs >= 1", options.jobs));
    for (const Study& study : file.studies)
      if (from && *from > study.workflow.stop_after)
        throw InputError(InputLocation{file.file, "studies", 0, 0}, study.name,
                         fmt::format("studies that reach the {} stage (--from {})",
                                     stageName(*from), stageName(*from)));
    return runStudies(file, run);
  }
  const Workflow workflow = loadWorkflow(options.workflow);
  const int code = runWorkflow(workflow, run);
  if (workflow.stop_after == Stage::Post && (code == kExitSuccess || code == kExitSomeCasesFailed))
    return writeReport(code, "the comparison", [&] { writeComparison(workflow, options.out); });
  return code;
}

}  // namespace fdem::workflows
