// The 3D run driver: the 2D driver's conventions (run.cpp, docs/output.md) around TetSimulation;
// every use of TetSimulation is in TetRun below, so contact and fracture slot in there.
#include "fdem/solver/run3d.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <omp.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <optional>

#include "fdem/common/error.hpp"
#include "fdem/common/log.hpp"
#include "fdem/common/units.hpp"
#include "fdem/solver/output.hpp"
#include "fdem/solver/run_guards.hpp"
#include "fdem/solver/solid3d/tet_simulation.hpp"
#include "fdem/solver/solid3d/tet_time_step.hpp"

namespace fdem::solver {

namespace {

constexpr double kProgressLineSeconds = 30.0;  // as run.cpp

void drawProgress(double t, double end, std::int64_t steps, double eta, double rate, double error) {
  const double fraction = std::clamp(t / end, 0.0, 1.0);
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(fraction * kWidth);
  std::fprintf(stderr, "\r[%s%s] %5.1f%% t=%s step %lld ETA %.0fs %.3g el-steps/s balance %.1e ",
               std::string(static_cast<std::size_t>(filled), '#').c_str(),
               std::string(static_cast<std::size_t>(kWidth - filled), '.').c_str(), 100 * fraction,
               formatQuantity(t, dim::kTime).c_str(), static_cast<long long>(steps), eta, rate,
               error);
}

// The simulation as the driver sees it: stepping with the energy stop, the impactor's sample, the
// frame. The one place that knows TetSimulation's API.
class TetRun {
 public:
  TetRun(SceneTetModel scene_model, double dt, double stable_dt, TetContactSettings contact,
         double energy_tolerance)
      : sim_(scene_model.fractures
                 ? TetSimulation(std::move(scene_model.model), dt, std::move(contact),
                                 std::move(scene_model.fracture), stable_dt)
                 : TetSimulation(std::move(scene_model.model), dt, std::move(contact))),
        energy_tolerance_(energy_tolerance),
        impactor_nodes_(std::move(scene_model.impactor_nodes)) {}

  std::optional<StopReason> step() {
    if (auto stop = sim_.step()) return StopReason{stop->message};
    const double error = sim_.ledger().balanceError();
    if (error > energy_tolerance_)
      return StopReason{fmt::format(
          "the energy balance error reached {:.3g} (tolerance {:.3g}) at t = {}: energy is being "
          "created (an unstable time step, or a penalty too stiff)",
          error, energy_tolerance_, formatQuantity(sim_.time(), dim::kTime))};
    return std::nullopt;
  }
  double time() const { return sim_.time(); }
  std::int64_t steps() const { return sim_.steps(); }
  const TetModel& model() const { return sim_.model(); }
  const TetFracture* fracture() const {
    return sim_.fracture().enabled() ? &sim_.fracture() : nullptr;
  }
  const EnergyLedger& ledger() const { return sim_.ledger(); }
  const PhaseTimers& timers() const { return sim_.timers(); }
  bool hasImpactor() const { return !impactor_nodes_.empty(); }
  // impactor.csv's force columns: the contact force on the impactor's nodes (of the model as
  // meshed: a quarter model's is a quarter of the ball's).
  static constexpr bool kImpactorForce = true;

  // The impactor's mass centre: position and velocity (velocities at the last half step, as the
  // frames' are).
  ImpactorSample3 impactorSample() const {
    ImpactorSample3 s;
    s.time = sim_.time();
    const NodeState& n = sim_.model().nodes;
    double mass = 0.0;
    for (const std::int32_t node : impactor_nodes_) {
      const auto i = static_cast<std::size_t>(node);
      mass += n.mass[i];
      for (std::size_t k = 0; k < 3; ++k) {
        s.position[k] += n.mass[i] * n.x[3 * i + k];
        s.velocity[k] += n.mass[i] * n.v[3 * i + k];
      }
    }
    if (mass > 0.0)
      for (std::size_t k = 0; k < 3; ++k) {
        s.position[k] /= mass;
        s.velocity[k] /= mass;
      }
    const std::array<double, 3> force = sim_.impactorContactForce();
    for (std::size_t k = 0; k < 3; ++k) s.force[k] = force[k];
    return s;
  }

 private:
  TetSimulation sim_;
  double energy_tolerance_;
  std::vector<std::int32_t> impactor_nodes_;
};

}  // namespace

namespace {
// run.json's mass_scaling: null without it.
nlohmann::json massScalingJson(const MassScalingSpec& spec, const TetMassScaling& done) {
  if (!(spec.element_step > 0.0)) return nullptr;
  return {{"element_step", spec.element_step},
          {"max_added_mass", spec.max_added_mass},
          {"scaled_tetrahedra", done.scaled},
          {"added_mass", done.added_mass},
          {"mass_that_may_crack", done.listed_mass},
          {"added_fraction", done.listed_mass > 0.0 ? done.added_mass / done.listed_mass : 0.0},
          {"largest_density_factor", done.largest_factor}};
}
// The elements' bound where tetrahedra may crack loose: the mesh's, or the largest lone
// tetrahedron's of them if larger (docs/theory.md "Stable time step in 3D").
void raiseToLoneBound(const TetModel& model, std::span<const std::int32_t> may_crack,
                      TetStableStep& elastic) {
  const double lone = std::sqrt(freeLoneTetOmegaSquared(model, may_crack));
  if (lone > elastic.omega_max) {
    elastic.omega_max = lone;
    elastic.dt = 2.0 / lone;
  }
}
}  // namespace

TetRunPlan planTetRun(const Scene& scene, SceneTetModel& scene_model) {
  const SolverSpec& spec = scene.solver;
  TetRunPlan out;
  TetStableStep elastic = tetStableTimeStep(scene_model.model);
  if (!std::isfinite(elastic.dt) || !(elastic.dt > 0.0))
    throw InputError(InputLocation{scene.file, "materials", 0, 0}, "",
                     "at least one deformable body (no time step can be computed)");
  // The tetrahedra that may crack loose: their own omega joins the elements' (a tetrahedron the
  // cracks cut out of its smoothing domains is a linear one, stiffer than its domains were), and
  // their faces join the contact search as their facets open.
  std::vector<std::int32_t> may_crack;
  if (scene_model.fractures) {
    const FacetTopology& facets = scene_model.fracture.facets;
    for (std::size_t k = 0; k < facets.count(); ++k) {
      if (scene_model.fracture.facet_material[k] < 0) continue;
      may_crack.push_back(facets.element_a[k]);
      may_crack.push_back(facets.element_b[k]);
    }
    std::sort(may_crack.begin(), may_crack.end());
    may_crack.erase(std::unique(may_crack.begin(), may_crack.end()), may_crack.end());
    raiseToLoneBound(scene_model.model, may_crack, elastic);
  }
  if (spec.mass_scaling.element_step > 0.0 && may_crack.empty())
    out.warnings.push_back(
        "solver.mass_scaling: no tetrahedron may crack, so none is scaled (the mesh's own limit "
        "holds)");
  // Contact between the surface tetrahedra: p = solver.contact.penalty_factor x the law's E, or
  // the automatic factor (as 2D, docs/theory.md "Stable time step"); the step adds the contact's
  // omega^2 to the elements'.
  TetContactSettings& contact = out.contact;
  // Couples form only across contact groups (the laminate with its strips, the impactor): with
  // one group nothing can touch, and contact would only shorten the step (as 2D, model.cpp).
  const bool two_groups =
      std::any_of(scene_model.contact_group.begin(), scene_model.contact_group.end(),
                  [&](std::int32_t g) { return g != scene_model.contact_group.front(); });
  if (two_groups) contact.active = scene_model.surface_tets;
  // The buffer and the contact's step bound are those of every tetrahedron that may touch: the
  // surface's and those that may crack.
  std::vector<std::int32_t> may_touch;
  std::set_union(contact.active.begin(), contact.active.end(), may_crack.begin(), may_crack.end(),
                 std::back_inserter(may_touch));
  contact.contact_group = scene_model.contact_group;
  contact.friction = spec.contact.friction;
  contact.buffer = spec.contact.buffer;
  contact.impactor_nodes = scene_model.impactor_nodes;
  // The contact's bound on the meshed bodies' own lumped masses; tetrahedra that may crack keep the
  // free pair's (docs/theory.md "3D contact in the step").
  const TetContactBoundOptions bound{
      may_crack, contact.contact_group,
      contact.friction > 0.0 ? contact.tangential_penalty_ratio : 0.0};
  const TetState& tets = scene_model.model.tets;
  std::vector<double> unit_penalty(tets.count());
  for (std::size_t e = 0; e < tets.count(); ++e)
    unit_penalty[e] = scene_model.law_stiffness[static_cast<std::size_t>(tets.material[e])];
  out.penalty_factor = spec.contact.penalty_factor > 0.0
                           ? spec.contact.penalty_factor
                           : tetAutomaticContactPenaltyFactor(scene_model.model, elastic.omega_max,
                                                              may_touch, unit_penalty, bound);
  contact.penalty = unit_penalty;
  for (double& p : contact.penalty) p *= out.penalty_factor;
  if (spec.mass_scaling.element_step > 0.0 && !may_crack.empty()) {
    // The stiffest few that may crack, on more mass (docs/theory.md "Mass scaling"): each one's
    // lone bound and its free pair's contact (both sides of a crack face: twice one side's) at
    // the penalty above, which stays; then the mesh's limit on the new masses.
    std::vector<double> free_pair;
    tetMeshContactOmegaSquared(scene_model.model, may_touch, contact.penalty, bound, nullptr,
                               &free_pair);
    std::vector<double> contact_w2(may_crack.size(), 0.0);
    for (std::size_t q = 0, k = 0; q < may_crack.size(); ++q) {
      while (may_touch[k] < may_crack[q]) ++k;  // may_crack is a subset of may_touch, both sorted
      contact_w2[q] = 2.0 * free_pair[k];
    }
    out.mass_scaling = scaleTetMasses(scene_model.model, may_crack,
                                      2.0 / spec.mass_scaling.element_step, contact_w2);
    const TetMassScaling& ms = out.mass_scaling;
    const double fraction = ms.listed_mass > 0.0 ? ms.added_mass / ms.listed_mass : 0.0;
    if (fraction > spec.mass_scaling.max_added_mass)
      throw InputError(
          InputLocation{scene.file, "solver.mass_scaling.element_step", 0, 0},
          formatQuantity(spec.mass_scaling.element_step, dim::kTime),
          fmt::format("a step the tetrahedra that may crack reach with at most {:.3g} of their "
                      "mass added (max_added_mass); this one adds {:.3g} ({} of {} tetrahedra, up "
                      "to {:.3g} x their density): a shorter element_step, or a larger "
                      "max_added_mass",
                      spec.mass_scaling.max_added_mass, fraction, ms.scaled, may_crack.size(),
                      ms.largest_factor));
    if (ms.scaled > 0) {
      elastic = tetStableTimeStep(scene_model.model);
      raiseToLoneBound(scene_model.model, may_crack, elastic);
    }
  }
  out.limit = tetStableTimeStepWithContact(scene_model.model, elastic.omega_max, may_touch,
                                           contact.penalty, bound);
  const TetContactStep& limit = out.limit;
  if (!(contact.buffer > 0.0)) contact.buffer = defaultTetContactBuffer(tets, may_touch);
  out.dt = spec.time_step_safety * limit.dt;
  if (spec.time_step) {
    if (*spec.time_step > limit.dt && !spec.force_time_step)
      throw InputError(InputLocation{scene.file, "solver.time_step", 0, 0},
                       formatQuantity(*spec.time_step, dim::kTime),
                       fmt::format("a step no larger than the stable limit {} (set by the "
                                   "tetrahedra{}); set solver.force_time_step: true to run anyway",
                                   formatQuantity(limit.dt, dim::kTime),
                                   limit.contact_controls ? " and the contact penalty" : ""));
    out.dt = *spec.time_step;
  }
  StepPlan plan;
  plan.dt = out.dt;
  plan.end_time = spec.end_time;
  plan.output_interval = spec.output_interval;
  plan.impactor_speed = scene_model.impactor_nodes.empty() ? 0.0 : scene.impactor.speed;
  plan.contact_buffer = may_touch.empty() ? 0.0 : contact.buffer;
  plan.step_key = spec.time_step           ? "solver.time_step"
                  : limit.contact_controls ? "solver.contact.penalty_factor"
                                           : "solver.time_step_safety";
  plan.step_cause =
      limit.contact_controls ? "the contact penalty's stable step" : "the tetrahedra's stable step";
  refuseUnrunnable(scene.file, plan, {spec.max_steps, spec.max_frames});
  return out;
}

RunSummary runTetSimulation(const Scene& scene, SceneTetModel scene_model,
                            const RunOptions& options) {
  if (options.restart)
    throw InputError("--restart", "is not available in 3D yet (3D runs write no checkpoints)");
  if (options.checkpoint_every > 0.0)
    throw InputError("--checkpoint-every", "is not available in 3D yet: solve without it");
  const SolverSpec& spec = scene.solver;
  TetRunPlan run_plan = planTetRun(scene, scene_model);
  const double dt = run_plan.dt;
  const double penalty_factor = run_plan.penalty_factor;
  const double buffer = run_plan.contact.buffer;
  const TetContactStep limit = run_plan.limit;
  TetContactSettings contact = std::move(run_plan.contact);
  for (const std::string& w : run_plan.warnings) spdlog::warn("{}", w);
  const TetMassScaling mass_scaling = run_plan.mass_scaling;
  if (spec.mass_scaling.element_step > 0.0)
    spdlog::info(
        "mass scaling to a lone-tetrahedron step of {}: {} tetrahedra, {:.3g} kg added to the "
        "{:.3g} kg that may crack ({:.3g}), densities up to {:.3g} x",
        formatQuantity(spec.mass_scaling.element_step, dim::kTime), mass_scaling.scaled,
        mass_scaling.added_mass, mass_scaling.listed_mass,
        mass_scaling.listed_mass > 0.0 ? mass_scaling.added_mass / mass_scaling.listed_mass : 0.0,
        mass_scaling.largest_factor);
  const std::size_t elements = scene_model.model.tets.count();
  const std::size_t mesh_nodes = scene_model.model.nodes.count();
  if (!scene_model.model.rigid_nodes.empty()) {
    const TetModel& m = scene_model.model;
    std::size_t rigid_tets = 0;
    for (std::size_t e = 0; e < m.tets.count(); ++e)
      rigid_tets += m.laws[static_cast<std::size_t>(m.tets.material[e])].kind == LawKind::Rigid;
    double mass = 0.0;
    for (std::int32_t k : m.rigid_nodes) mass += m.nodes.mass[static_cast<std::size_t>(k)];
    spdlog::info(
        "the impactor is rigid: its {} nodes ({:.4g} kg as meshed) move as one body, its {} "
        "tetrahedra get no element forces",
        m.rigid_nodes.size(), mass, rigid_tets);
  }
  TetRun sim(std::move(scene_model), dt, limit.dt, std::move(contact), spec.energy_tolerance);

  ResultsWriter writer(options.out_dir);
  const nlohmann::json provenance = {
      {"fdem_version", FDEM_VERSION},
      {"scene", {{"file", options.scene_file}, {"sha256", options.scene_hash}}},
      {"mesh", {{"file", options.mesh_file}, {"sha256", options.mesh_hash}}}};
  {
    nlohmann::json started = provenance;
    started["status"] = "running";
    started["dimension"] = 3;
    started["dt"] = dt;
    started["end_time"] = spec.end_time;
    writer.writeRunJson(started);
  }
  spdlog::info(
      "{} tetrahedra, {} nodes, dt = {} (stable limit {}: elements {}, contact {} at "
      "penalty factor {:.3g}; safety {}), {} steps to {}",
      elements, mesh_nodes, formatQuantity(dt, dim::kTime), formatQuantity(limit.dt, dim::kTime),
      formatQuantity(limit.elastic_dt, dim::kTime), formatQuantity(limit.contact_dt, dim::kTime),
      penalty_factor, spec.time_step_safety, static_cast<long long>(std::ceil(spec.end_time / dt)),
      formatQuantity(spec.end_time, dim::kTime));

  std::vector<EnergySample> energy;
  std::vector<ImpactorSample3> impactor;
  const bool has_impactor = sim.hasImpactor();
  writer.writeFrame(0.0, sim.model(), sim.fracture());
  energy.push_back({0.0, sim.ledger()});
  if (has_impactor) impactor.push_back(sim.impactorSample());
  double next_output = spec.output_interval;
  const auto sample_every =
      std::max<std::int64_t>(1, static_cast<std::int64_t>(spec.output_interval / 50.0 / dt));

  RunSummary summary;
  summary.dt = dt;
  const auto start = std::chrono::steady_clock::now();
  auto last_progress = start;
  const bool terminal = options.progress && log::isTerminal();
  int logged_decile = 0;
  while (sim.time() < spec.end_time - 0.5 * dt) {
    if (auto stop = sim.step()) {
      summary.stopped = stop;
      break;
    }
    if (has_impactor && sim.steps() % sample_every == 0) impactor.push_back(sim.impactorSample());
    if (sim.time() >= next_output - 0.5 * dt) {
      writer.writeFrame(sim.time(), sim.model(), sim.fracture());
      energy.push_back({sim.time(), sim.ledger()});
      writer.writeEnergy(energy);
      if (has_impactor) writer.writeImpactor(impactor, TetRun::kImpactorForce);
      next_output += spec.output_interval;
    }
    const auto now = std::chrono::steady_clock::now();
    const double wall = std::chrono::duration<double>(now - start).count();
    const double done = std::clamp(sim.time() / spec.end_time, 0.0, 1.0);
    const double eta = done > 0 ? wall * (1.0 - done) / done : 0.0;
    const double rate = static_cast<double>(elements) * static_cast<double>(sim.steps()) / wall;
    if (terminal && std::chrono::duration<double>(now - last_progress).count() > 0.5) {
      drawProgress(sim.time(), spec.end_time, sim.steps(), eta, rate, sim.ledger().balanceError());
      last_progress = now;
    } else if (!terminal && options.progress) {
      // As run.cpp: a line at each tenth of the run, and at least every kProgressLineSeconds.
      const int decile = static_cast<int>(10.0 * done);
      if (decile > logged_decile ||
          std::chrono::duration<double>(now - last_progress).count() > kProgressLineSeconds) {
        logged_decile = std::max(logged_decile, decile);
        last_progress = now;
        spdlog::info("{:.1f}% t = {} step {} ETA {:.0f} s balance {:.2e}", 100.0 * done,
                     formatQuantity(sim.time(), dim::kTime), sim.steps(), eta,
                     sim.ledger().balanceError());
      }
    }
  }
  if (terminal) std::fputs("\n", stderr);
  summary.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary.steps = sim.steps();
  summary.element_steps_per_second =
      summary.wall_seconds > 0 ? static_cast<double>(elements) *
                                     static_cast<double>(summary.steps) / summary.wall_seconds
                               : 0.0;
  summary.energy_balance_error = sim.ledger().balanceError();
  if (energy.back().time < sim.time()) energy.push_back({sim.time(), sim.ledger()});
  writer.writeEnergy(energy);
  if (has_impactor) writer.writeImpactor(impactor, TetRun::kImpactorForce);
  summary.frames = writer.frameCount();

  nlohmann::json fracture = nullptr;
  if (const TetFracture* f = sim.fracture()) {
    const TetJointState& j = f->joints();
    fracture = {
        {"joints", j.count()},
        {"broken_joints", f->brokenJoints()},
        {"broken_by_ply", brokenJointsByPly(scene, j.broken, j.elements, sim.model().tets.ply,
                                            j.material, f->settings().materials)}};
  }
  nlohmann::json phases = nlohmann::json::object();
  for (const auto& [label, e] : sim.timers().entries())
    phases[label] = {{"seconds", e.seconds}, {"launches", e.launches}};
  const nlohmann::json run = {{"fdem_version", provenance["fdem_version"]},
                              {"scene", provenance["scene"]},
                              {"mesh", provenance["mesh"]},
                              {"status", summary.stopped ? "stopped" : "completed"},
                              {"stop_reason", summary.stopped ? summary.stopped->message : ""},
                              {"dimension", 3},
                              {"element_type", "tetrahedron"},
                              {"dt", dt},
                              {"stable_dt", limit.dt},
                              {"elastic_dt", limit.elastic_dt},
                              {"contact",
                               {{"penalty_factor", penalty_factor},
                                {"friction", spec.contact.friction},
                                {"buffer", buffer},
                                {"contact_dt", limit.contact_dt}}},
                              {"mass_scaling", massScalingJson(spec.mass_scaling, mass_scaling)},
                              {"steps", summary.steps},
                              {"simulated_time", sim.time()},
                              {"elements", elements},
                              {"nodes", sim.model().nodes.count()},
                              {"fracture", fracture},
                              {"threads", omp_get_max_threads()},
                              {"wall_seconds", summary.wall_seconds},
                              {"element_steps_per_second", summary.element_steps_per_second},
                              {"energy_balance_error", summary.energy_balance_error},
                              {"frames", summary.frames},
                              {"phases", phases},
                              {"warnings", run_plan.warnings}};
  writer.writeRunJson(run);
  return summary;
}

}  // namespace fdem::solver
