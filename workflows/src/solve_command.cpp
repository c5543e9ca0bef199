// `fdem solve`: scene + mesh -> frames, energy ledger, impactor history, run.json.
#include <fmt/format.h>
#include <omp.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>

#include "fdem/common/error.hpp"
#include "fdem/common/files.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/common/units.hpp"
#include "fdem/solver/checkpoint.hpp"
#include "fdem/solver/mesh_reader.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/model3d.hpp"
#include "fdem/solver/run3d.hpp"
#include "fdem/solver/simulation.hpp"
#include "fdem/workflows/cli.hpp"

namespace fdem::workflows {
namespace {

namespace fs = std::filesystem;

// Geometry read from a mesh may differ from the scene's by rounding only: 0.1 % of the length
// compared (0.76 um on a 0.76 mm interlayer) is far above that and far below any change of a
// scene a user would make.
constexpr double kGeometryTolerance = 1e-3;

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return lo > hi; }
};

bool near(double mesh_value, double scene_value, double scale) {
  return std::abs(mesh_value - scene_value) <= kGeometryTolerance * scale;
}

std::string lengthText(double v) {
  return formatQuantity(v, dim::kLength);
}

// The mesh must be the scene's in its shape too, not only its group names (buildModel checks
// those): plies of other thicknesses, another span or another impactor would solve without a
// word, the results then belonging to neither. Compared with the mesh's own node extents, so
// that any mesh file can be checked. Here rather than in buildModel, whose tests build meshes by
// hand to other dimensions than their scenes'.
void requireSceneGeometry(const Scene& scene, const solver::MeshModel& mesh) {
  if (mesh.dimension != 2 || scene.geometry.dimension != SpatialDimension::Two) return;
  const Geometry& g = scene.geometry;
  const int impactor_body = mesh.bodyIndex("impactor");
  std::vector<Range> ply_y(mesh.ply_names.size());
  Range laminate_x;
  bool impactor_nodes = false;
  double impactor_reach = 0;
  const double cx = scene.impactor.impact_point[0];
  const double cy = g.totalThickness() + scene.impactor.gap + scene.impactor.radius;
  for (std::size_t c = 0; c < mesh.cellCount(); ++c) {
    const std::int32_t ply = mesh.cell_ply[c];
    const bool impactor = impactor_body >= 0 && mesh.cell_body[c] == impactor_body;
    for (std::size_t k = 0; k < 3; ++k) {
      const auto n = static_cast<std::size_t>(mesh.cell_nodes[3 * c + k]);
      const double x = mesh.x[2 * n], y = mesh.x[2 * n + 1];
      if (ply >= 0 && static_cast<std::size_t>(ply) < ply_y.size()) {
        ply_y[static_cast<std::size_t>(ply)].add(y);
        laminate_x.add(x);
      }
      if (impactor) {
        impactor_nodes = true;
        impactor_reach = std::max(impactor_reach, std::hypot(x - cx, y - cy));
      }
    }
  }
  const auto mismatch = [&](const std::string& what, const std::string& scene_value,
                            const std::string& mesh_value) {
    throw InputError(mesh.file, fmt::format("is not the mesh of the scene {}: {} is {} in the "
                                            "scene, {} in the mesh; mesh this scene with `fdem "
                                            "mesh`",
                                            scene.file, what, scene_value, mesh_value));
  };
  for (std::size_t i = 0; i < ply_y.size() && i < g.plies.size(); ++i) {
    if (ply_y[i].empty()) continue;
    const double thickness = ply_y[i].hi - ply_y[i].lo;
    if (!near(thickness, g.plies[i].thickness, g.plies[i].thickness))
      mismatch(fmt::format("geometry.plies[{}].thickness (ply '{}')", i, g.plies[i].name),
               lengthText(g.plies[i].thickness), lengthText(thickness));
  }
  if (!ply_y.empty() && !ply_y.front().empty() &&
      !near(ply_y.front().hi, g.totalThickness(), g.totalThickness()))
    mismatch("the laminate's top face (y; the bottom face at y = 0)",
             lengthText(g.totalThickness()), lengthText(ply_y.front().hi));
  if (!laminate_x.empty()) {
    const bool half = g.symmetry != Symmetry::None;
    const double span =
        half ? 2.0 * (laminate_x.hi - std::max(0.0, laminate_x.lo)) : laminate_x.hi - laminate_x.lo;
    if (!near(span, g.span, g.span) || !near(laminate_x.hi, 0.5 * g.span, g.span))
      mismatch("geometry.span", lengthText(g.span),
               fmt::format("{} (x from {} to {}{})", lengthText(span), lengthText(laminate_x.lo),
                           lengthText(laminate_x.hi), half ? ", a half model" : ""));
  }
  // The impactor's surface nodes lie on its circle, so their distances from the centre the scene
  // gives are all its radius, whether the mesh has a node at the lowest point or not: another
  // radius, gap or impact point moves some of them nearer or farther by as much. (Without the
  // `impactor_surface` group, of older meshes, the farthest node of the body only.)
  if (scene.impactor.present && impactor_nodes) {
    const double r = scene.impactor.radius;
    Range distance;
    distance.add(impactor_reach);
    if (const auto it = mesh.node_sets.find("impactor_surface"); it != mesh.node_sets.end()) {
      distance = Range{};
      for (const std::int32_t n : it->second) {
        const auto i = static_cast<std::size_t>(n);
        distance.add(std::hypot(mesh.x[2 * i] - cx, mesh.x[2 * i + 1] - cy));
      }
    }
    if (!distance.empty() && (!near(distance.lo, r, r) || !near(distance.hi, r, r)))
      mismatch("the impactor (impactor.radius, impactor.gap, impactor.impact_point)",
               fmt::format("a disc of radius {} centred at x = {}, y = {}", lengthText(r),
                           lengthText(cx), lengthText(cy)),
               fmt::format("a body whose surface is {} to {} from that centre",
                           lengthText(distance.lo), lengthText(distance.hi)));
  }
}

// A duration option's value in seconds: positive and finite, with a unit of time.
double durationOption(const std::string& option, const std::string& text,
                      const std::string& expected) {
  double seconds = 0.0;
  try {
    seconds = parseQuantityAs(text, dim::kTime);
  } catch (const UnitError& e) {
    throw InputError(InputLocation{option, "", 0, 0}, text, expected, e.what());
  }
  if (!std::isfinite(seconds) || !(seconds > 0.0))
    throw InputError(InputLocation{option, "", 0, 0}, text, expected);
  return seconds;
}

}  // namespace

int solveCommand(const SolveOptions& given) {
  SolveOptions options = given;
  if (!options.restart.empty()) {
    std::error_code ec;
    if (!options.out.empty() &&
        fs::weakly_canonical(options.out, ec) != fs::weakly_canonical(options.restart, ec))
      throw InputError("--out", fmt::format("'{}' is not the --restart folder '{}': a restarted "
                                            "run continues in its own folder (leave --out out)",
                                            options.out, options.restart));
    options.out = options.restart;
    if (!fs::is_directory(options.restart))
      throw InputError(options.restart, "--restart: not a results folder (no such directory)");
  } else if (options.out.empty()) {
    throw InputError("--out", "required (the output directory), unless --restart names one");
  } else if (!options.end_time.empty()) {
    throw InputError("--end-time",
                     "extends a run from its checkpoint: give it with --restart "
                     "(a new run's end time is the scene's solver.end_time)");
  }
  const double checkpoint_every =
      options.checkpoint_every.empty()
          ? 0.0
          : durationOption("--checkpoint-every", options.checkpoint_every,
                           "a wall-clock duration with its unit, e.g. 10 min or 30 s");
  Scene scene = loadScene(options.scene);
  if (!options.end_time.empty())
    scene.solver.end_time = durationOption("--end-time", options.end_time,
                                           "a simulated time with its unit, e.g. 40 us");
  const bool three_d = scene.geometry.dimension == SpatialDimension::Three;
  // Before anything is read or written: 3D runs have no checkpoints yet (docs/output.md).
  if (three_d && !options.restart.empty())
    throw InputError("--restart",
                     "is not available in 3D yet (3D runs write no checkpoints); "
                     "solve again with --out");
  if (three_d && !options.checkpoint_every.empty())
    throw InputError("--checkpoint-every",
                     "is not available in 3D yet (3D runs write no checkpoints); solve without it");
  requireWritableOutput(options.out);
  const std::string scene_hash = sha256Hex(readFileBytes(options.scene));
  const std::string mesh_hash = sha256Hex(readFileBytes(options.mesh));
  if (!options.restart.empty()) {
    // Before the mesh is read and the model built: a foreign checkpoint is refused at once.
    const fs::path file = fs::path(options.restart) / solver::kCheckpointFileName;
    const solver::CheckpointInfo info = solver::readCheckpointInfo(file);
    if (info.identity.scene_sha256 != scene_hash)
      throw InputError(file.string(),
                       fmt::format("was written for another scene than {} (sha256 {}, the "
                                   "checkpoint's {}): restart with the scene the run started with",
                                   options.scene, scene_hash, info.identity.scene_sha256));
    if (info.identity.mesh_sha256 != mesh_hash)
      throw InputError(file.string(),
                       fmt::format("was written for another mesh than {} (sha256 {}, the "
                                   "checkpoint's {}): restart with the mesh the run started with",
                                   options.mesh, mesh_hash, info.identity.mesh_sha256));
  }
  const solver::MeshModel mesh = solver::readMesh(options.mesh);
  if (three_d != (mesh.dimension == 3))
    throw InputError(options.mesh,
                     fmt::format("is a {}D mesh, the scene {} is {}: mesh this scene with `fdem "
                                 "mesh`",
                                 mesh.dimension, options.scene, three_d ? "3D" : "2D"));
  // buildModel first: its messages about the plies' and groups' names come before geometry.
  std::optional<solver::SolverModel> model2d;
  std::optional<solver::SceneTetModel> model3d;
  if (three_d) {
    model3d = solver::buildSceneTetModel(scene, mesh);
  } else {
    model2d = solver::buildModel(scene, mesh);
    requireSceneGeometry(scene, mesh);
  }
  if (options.threads > 0) {
    omp_set_num_threads(options.threads);
  } else if (scene.solver.threads > 0) {
    omp_set_num_threads(scene.solver.threads);
  }
  solver::RunOptions run;
  run.out_dir = options.out;
  // Absolute, so that `fdem post` finds the scene from any working directory.
  run.scene_file = std::filesystem::absolute(options.scene).lexically_normal().string();
  run.scene_hash = scene_hash;
  run.mesh_file = options.mesh;
  run.mesh_hash = mesh_hash;
  run.progress = true;
  run.checkpoint_every = checkpoint_every;
  run.restart = !options.restart.empty();
  spdlog::info("solving {}scene '{}' on {} with {} threads", three_d ? "3D " : "", scene.name,
               options.mesh, omp_get_max_threads());
  const solver::RunSummary summary = three_d
                                         ? solver::runTetSimulation(scene, std::move(*model3d), run)
                                         : solver::runSimulation(scene, std::move(*model2d), run);
  spdlog::info(
      "{} steps of {} in {:.1f} s ({:.3g} element-steps/s), energy balance error {:.2e}, {} frames "
      "in {}",
      summary.steps, formatQuantity(summary.dt, dim::kTime), summary.wall_seconds,
      summary.element_steps_per_second, summary.energy_balance_error, summary.frames, options.out);
  if (summary.stopped) {
    spdlog::error("{}: the run stopped early: {}; the frames written so far are kept in {}",
                  scene.file, summary.stopped->message, options.out);
    return kExitRunStopped;
  }
  return kExitSuccess;
}

}  // namespace fdem::workflows
