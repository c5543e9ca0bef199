// The `fdem` command line: parses arguments, runs a subcommand, maps failures to exit codes
// (0 success, 1 internal failure, 2 bad input, 3 a solve stopped early or some case of a workflow
// failed).
#pragma once

#include <string>
#include <vector>

namespace fdem::workflows {

int runCli(int argc, char** argv);

// Throws InputError naming `out` when the directory cannot be written: it is a file, a file stands
// where a directory must be created, or the directory (or the existing one it would be created
// in) refuses a new file. Creates nothing; called before any work, so that a command does not
// mesh or solve for minutes to find then that it cannot write.
void requireWritableOutput(const std::string& out);

// Subcommands, callable from tests without a process.
struct MeshOptions {
  std::string scene;
  std::string out;
  bool keep_failed = false;
};
int meshCommand(const MeshOptions& options);

struct CheckCommandOptions {
  std::string scene;
  std::string out;  // optional: write check.json there
};
int checkCommand(const CheckCommandOptions& options);
// `fdem check` on a workflow file: every case's scene validated.
int checkWorkflowCommand(const CheckCommandOptions& options);

struct SolveOptions {
  std::string scene;
  std::string mesh;
  std::string out;  // may be left empty with restart (then restart's folder)
  int threads = 0;  // 0: the scene's solver.threads, or all cores
  // Wall-clock time between checkpoints, with its unit ("10 min", "30 s"); empty: none (a
  // restart keeps its checkpoint's).
  std::string checkpoint_every;
  // The results folder of the run to continue from its checkpoint (the output folder too).
  std::string restart;
  // With restart: the end time to run to instead of the scene's (extends a finished run).
  std::string end_time;
};
int solveCommand(const SolveOptions& options);

struct PostOptions {
  std::string results;  // the results directory of `fdem solve`
  std::string out;      // the report directory
  bool no_pictures = false;
};
int postCommand(const PostOptions& options);

struct RunCommandOptions {
  std::string workflow;
  std::string out;
  bool force = false;
  std::string from;  // empty, or the first stage to re-run: mesh, solve, post
  int jobs = 1;
  std::string checkpoint_every = "5 min";  // the solves' checkpoint interval (wall-clock)
};
int runCommand(const RunCommandOptions& options);

}  // namespace fdem::workflows
