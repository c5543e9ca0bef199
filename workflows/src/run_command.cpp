// `fdem run WORKFLOW.yaml --out DIR` and `fdem check WORKFLOW.yaml`: a workflow validated case
// by case, then run (or only checked).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "fdem/common/files.hpp"
#include "fdem/workflows/cli.hpp"
#include "fdem/workflows/workflow.hpp"
#include "fdem/workflows/workflow_run.hpp"

namespace fdem::workflows {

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
  return runWorkflow(workflow, run);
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
