// Argument parsing (CLI11) and the mapping from failures to exit codes.
#include "fdem/workflows/cli.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "fdem/common/error.hpp"
#include "fdem/common/log.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/workflows/workflow.hpp"

namespace fdem::workflows {
namespace {

namespace fs = std::filesystem;

// Whether a new file can be made in an existing directory, by making one: permission bits do not
// tell (root ignores them; read-only and virtual file systems refuse root too).
void probeWritable(const std::string& out, const fs::path& dir) {
  const fs::path probe = dir / fmt::format(".fdem-write-probe-{}", static_cast<long>(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    const std::string why = std::strerror(errno);
    throw InputError(out,
                     dir == fs::path(out)
                         ? fmt::format("--out: the directory is not writable ({})", why)
                         : fmt::format("--out: cannot be created in {} ({})", dir.string(), why));
  }
  ::close(fd);
  ::unlink(probe.c_str());
}

}  // namespace

void requireWritableOutput(const std::string& out) {
  if (out.empty()) throw InputError("--out", "got '', expected a directory");
  std::error_code ec;
  const fs::file_status status = fs::status(out, ec);
  if (fs::exists(status)) {
    if (!fs::is_directory(status))
      throw InputError(out,
                       "--out: is a file, not a directory (--out names a directory, created "
                       "when missing)");
    probeWritable(out, out);
    return;
  }
  // The nearest existing ancestor is where the directories would be created.
  fs::path dir = fs::absolute(out, ec).lexically_normal();
  if (ec) throw InputError(out, "--out: cannot resolve the path (" + ec.message() + ")");
  if (!dir.has_filename()) dir = dir.parent_path();  // a trailing '/'
  while (dir.has_relative_path()) {
    dir = dir.parent_path();
    const fs::file_status s = fs::status(dir, ec);
    if (!fs::exists(s)) continue;
    if (!fs::is_directory(s))
      throw InputError(out, fmt::format("--out: cannot be created: {} is a file, not a directory",
                                        dir.string()));
    break;
  }
  probeWritable(out, dir);
}

int runCli(int argc, char** argv) {
  CLI::App app{
      "fdem: combined finite-discrete element simulation of laminated glass under "
      "hard-body impact, from mesh to report."};
  app.set_version_flag("--version", std::string("fdem ") + FDEM_VERSION);
  app.require_subcommand(1);
  app.fallthrough();
  int verbose = 0;
  bool quiet = false;
  app.add_flag("-v,--verbose", verbose, "More messages (-vv: debug)");
  app.add_flag("-q,--quiet", quiet, "Only warnings and errors");

  MeshOptions mesh;
  auto* mesh_cmd = app.add_subcommand(
      "mesh", "Mesh a scene's laminate and impactor with gmsh and check the mesh");
  mesh_cmd->add_option("scene", mesh.scene, "Scene file (YAML)")->required();
  mesh_cmd
      ->add_option("--out", mesh.out,
                   "Output directory (mesh.msh, mesh_preview.vtu, mesh_report.json)")
      ->required();
  mesh_cmd->add_flag(
      "--keep-failed", mesh.keep_failed,
      "Write the outputs even when a mesh check fails (for inspection); exit code stays 2");
  mesh_cmd->footer(
      "Exit codes: 0 done, 2 bad input or a failed mesh check (nothing written), 1 internal "
      "failure.");

  SolveOptions solve;
  auto* solve_cmd =
      app.add_subcommand("solve", "Run the explicit FEM-DEM simulation of a scene on its mesh");
  solve_cmd->add_option("scene", solve.scene, "Scene file (YAML)")->required();
  solve_cmd->add_option("--mesh", solve.mesh, "Mesh from `fdem mesh` (DIR/mesh.msh)")->required();
  solve_cmd->add_option(
      "--out", solve.out,
      "Output directory (frames.pvd, frame_*.vtu, energy.csv, impactor.csv, run.json); required "
      "unless --restart");
  solve_cmd
      ->add_option("--threads", solve.threads,
                   "OpenMP threads (default: solver.threads, or all cores)")
      ->check(CLI::Range(0, kMaxThreads));
  solve_cmd->add_option("--checkpoint-every", solve.checkpoint_every,
                        "Write OUT/checkpoint.fdem every DURATION of wall-clock time (e.g. 10min, "
                        "\"30 s\") and at the end of the run");
  solve_cmd->add_option("--restart", solve.restart,
                        "Continue the run in this results folder from its checkpoint (same scene "
                        "and mesh); it is the output folder too");
  solve_cmd->add_option("--end-time", solve.end_time,
                        "With --restart: run to this simulated time instead of the scene's "
                        "solver.end_time (e.g. \"40 us\"), extending a finished run");
  solve_cmd->footer(
      "Exit codes: 0 completed, 2 bad input (nothing written; a missing, corrupt or foreign "
      "checkpoint), 3 the run stopped early (the frames so far are kept, run.json says why), 1 "
      "internal failure.");

  PostOptions post;
  auto* post_cmd = app.add_subcommand(
      "post", "Analyse a results directory: cracks, Hertzian cone, fragments, impact summary");
  post_cmd->add_option("results", post.results, "Results directory of `fdem solve`")->required();
  post_cmd
      ->add_option("--out", post.out,
                   "Report directory (report.json, report.md with its pictures, fragments.csv, "
                   "cracks.csv)")
      ->required();
  post_cmd->add_flag("--no-pictures", post.no_pictures,
                     "Write the report without pictures (no X display or Xvfb needed)");
  post_cmd->footer(
      "Exit codes: 0 done, 2 bad input (a results directory unreadable or of a solve that did not "
      "finish; nothing written), 1 internal failure.");

  RunCommandOptions run;
  auto* run_cmd = app.add_subcommand(
      "run",
      "Run a workflow: mesh, solve and post every case of a sweep, skipping what did not change");
  run_cmd->add_option("workflow", run.workflow, "Workflow file (YAML)")->required();
  run_cmd
      ->add_option("--out", run.out,
                   "Output directory: DIR/<case>/{mesh,results,report}, DIR/manifest.json")
      ->required();
  run_cmd->add_flag("--force", run.force, "Re-run every stage, changed or not");
  run_cmd
      ->add_option("--from", run.from, "Re-run this stage and the later ones (mesh, solve, post)")
      ->check(CLI::IsMember({"mesh", "solve", "post"}));
  run_cmd
      ->add_option("--jobs", run.jobs,
                   "Cases run at once (processes); the cores are divided among them")
      ->check(CLI::Range(1, 1024));
  run_cmd->add_option("--checkpoint-every", run.checkpoint_every,
                      "Wall-clock time between each solve's checkpoints (default 5 min): a solve "
                      "cut short resumes from its checkpoint at the next run");
  run_cmd->footer(
      "Exit codes: 0 every case done, 2 bad workflow input (nothing run), 3 some case failed "
      "(the others ran; DIR/manifest.json says why), 1 internal failure, 128 + N when stopped by "
      "signal N (DIR/manifest.json says interrupted).");

  CheckCommandOptions check;
  bool print_schema = false;
  auto* check_cmd =
      app.add_subcommand("check", "Validate a scene or workflow file without running anything");
  check_cmd->add_option("scene", check.scene, "Scene or workflow file (YAML)");
  check_cmd->add_option("--out", check.out, "Also write DIR/check.json with the summary");
  check_cmd->add_flag("--print-schema", print_schema,
                      "Print the reference of every scene key (Markdown)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitSuccess : kExitBadInput;
  }
  log::init(quiet          ? log::Verbosity::Quiet
            : verbose >= 2 ? log::Verbosity::Debug
            : verbose == 1 ? log::Verbosity::Verbose
                           : log::Verbosity::Normal);
  // main.cpp sets a passive wait policy unless the user chose one (docs/performance.md).
  const char* policy = std::getenv("OMP_WAIT_POLICY");
  spdlog::debug("OpenMP wait policy: {}", policy == nullptr ? std::string("the runtime's default")
                                          : std::getenv("FDEM_WAIT_POLICY_SET")
                                              ? std::string(policy) + " (set by fdem)"
                                              : std::string(policy) + " (from the environment)");
  try {
    if (*mesh_cmd) return meshCommand(mesh);
    if (*solve_cmd) return solveCommand(solve);
    if (*post_cmd) return postCommand(post);
    if (*run_cmd) return runCommand(run);
    if (*check_cmd) {
      if (print_schema) {
        std::cout << sceneSchema().markdown();
        return kExitSuccess;
      }
      if (check.scene.empty()) {
        std::cerr << "fdem check: a scene file is required (or --print-schema)\n";
        return kExitBadInput;
      }
      if (isWorkflowFile(check.scene)) return checkWorkflowCommand(check);
      return checkCommand(check);
    }
  } catch (const InputError& e) {
    spdlog::error("{}", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    spdlog::error("internal failure: {}", e.what());
    return kExitInternalFailure;
  }
  return kExitInternalFailure;
}

}  // namespace fdem::workflows
