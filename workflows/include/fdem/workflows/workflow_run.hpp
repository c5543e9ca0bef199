// Running a workflow: each case's stages as `fdem mesh/solve/post` child processes, several cases
// at once, stages whose inputs did not change skipped, and DIR/manifest.json kept consistent
// with what is on disk after every stage (so that a killed run resumes).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "fdem/workflows/workflow.hpp"

namespace fdem::workflows {

// Some case failed (the others ran; the manifest says which and why). Bad workflow input is
// kExitBadInput (2), a failure of the runner itself kExitInternalFailure (1).
inline constexpr int kExitSomeCasesFailed = 3;

struct WorkflowRunOptions {
  std::string out;  // DIR
  bool force = false;
  std::optional<Stage> from;  // re-run this stage and the later ones
  int jobs = 1;               // cases at once
  std::string fdem_binary;    // the executable for the stages; empty: this one (/proc/self/exe)
  // Wall-clock time between the solves' checkpoints (fdem solve --checkpoint-every): a solve cut
  // short (its runner killed or interrupted) resumes from its checkpoint at the next run.
  std::string checkpoint_every = "5 min";
};

// Runs every case; returns 0 when all succeeded, kExitSomeCasesFailed otherwise.
int runWorkflow(const Workflow& workflow, const WorkflowRunOptions& options);

// Whether a stage's previous manifest entry still stands for these inputs: it finished (done or
// skipped), its input hash is this one, and its outputs are still there.
bool stageUpToDate(const nlohmann::json& previous_entry, const std::string& input_hash,
                   bool outputs_exist);

// The files a stage must have written (in its directory) to count as finished.
const std::vector<std::string>& requiredOutputs(Stage s);

}  // namespace fdem::workflows
