// The solver's settings from a scene: the time step (the computed limit times the safety, or the
// user's, refused above the limit), output and tolerance, the contact buffer; a run that would
// not finish or not resolve its motion is refused here (run_guards.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "fdem/common/error.hpp"
#include "fdem/solver/run_guards.hpp"
#include "fdem/solver/simulation.hpp"

namespace fdem::solver {

namespace {

// The key behind the step, for a refusal: the user's step, the contact penalty, or the material
// with the fastest waves (a stiffness or density that cannot be meant shows there).
void describeStepCause(const Scene& scene, const SolverModel& model, const StableStep& limit,
                       StepPlan& plan) {
  if (scene.solver.time_step) {
    plan.step_key = "solver.time_step";
    plan.step_cause = "the scene's solver.time_step";
    return;
  }
  if (limit.contact_controls) {
    plan.step_key = "solver.contact.penalty_factor";
    plan.step_cause =
        fmt::format("set by the contact penalty, factor {:.3g}", model.contact_penalty_factor);
    return;
  }
  double fastest = -1.0;
  std::size_t which = 0;
  for (std::size_t m = 0; m < model.laws.size(); ++m) {
    if (model.laws[m].kind == LawKind::Rigid) continue;
    const double c2 = model.law_stiffness[m] / model.laws[m].density;
    if (!(c2 <= fastest)) {
      fastest = c2;
      which = m;
    }
  }
  if (which < model.material_names.size()) {
    plan.step_key = "materials." + model.material_names[which];
    plan.step_cause =
        "set by the elements; the fastest waves are " + model.material_names[which] + "'s";
  }
}

}  // namespace

SimulationSettings settingsFor(const Scene& scene, const SolverModel& model,
                               StableStep* limit_out) {
  SimulationSettings s;
  const StableStep limit = stableTimeStep(model, model.contact_penalty_factor);
  if (limit_out) *limit_out = limit;
  bool deformable = false;
  for (const MaterialLaw& law : model.laws) deformable = deformable || law.kind != LawKind::Rigid;
  // An infinite limit means nothing deformable; a NaN or zero one (from a stiffness or density no
  // material has) is refused below, naming the material.
  if (!deformable || limit.dt == std::numeric_limits<double>::infinity())
    throw InputError(
        InputLocation{scene.file, "materials", 0, 0}, "",
        "at least one deformable body (every element is rigid: no time step can be computed)");
  if (scene.solver.time_step) {
    if (*scene.solver.time_step > limit.dt && !scene.solver.force_time_step)
      throw InputError(
          InputLocation{scene.file, "solver.time_step", 0, 0},
          formatQuantity(*scene.solver.time_step, dim::kTime),
          fmt::format(
              "a step no larger than the stable limit {} (set by {}{}); set "
              "solver.force_time_step: true to run anyway",
              formatQuantity(limit.dt, dim::kTime),
              limit.contact_controls
                  ? fmt::format("the contact penalty on element {}",
                                model.element_tags.empty()
                                    ? limit.controlling_element
                                    : model.element_tags[limit.controlling_element])
                  : std::string("the elements and joints"),
              limit.damped ? ", shortened by the rate-dependent joints' viscous damping" : ""));
    s.dt = *scene.solver.time_step;
  } else {
    s.dt = scene.solver.time_step_safety * limit.dt;
  }
  s.stable_dt = limit.dt;
  s.end_time = scene.solver.end_time;
  s.output_interval = scene.solver.output_interval;
  s.energy_tolerance = scene.solver.energy_tolerance;
  s.contact_about_axis = scene.geometry.symmetry == Symmetry::Half;
  if (scene.solver.contact.buffer > 0.0) {
    s.contact_buffer = scene.solver.contact.buffer;
  } else {
    // A tenth of the smallest contact element: couples stay valid for many steps, and the
    // candidate list stays short.
    double h = std::numeric_limits<double>::infinity();
    for (std::int32_t e : model.contact_active) h = std::min(h, std::sqrt(model.elements.area0[e]));
    // Elements that may become crack faces join the search later: count them from the start.
    for (std::size_t e = 0; e < model.self_contact.size(); ++e)
      if (model.self_contact[e]) h = std::min(h, std::sqrt(model.elements.area0[e]));
    s.contact_buffer = std::isfinite(h) ? 0.1 * h : 0.0;
  }
  StepPlan plan;
  plan.dt = s.dt;
  plan.end_time = s.end_time;
  plan.output_interval = s.output_interval;
  plan.contact_buffer = s.contact_buffer;
  plan.impactor_speed = model.impactor_nodes.empty() ? 0.0 : scene.impactor.speed;
  describeStepCause(scene, model, limit, plan);
  refuseUnrunnable(scene.file, plan, {scene.solver.max_steps, scene.solver.max_frames});
  return s;
}

}  // namespace fdem::solver
