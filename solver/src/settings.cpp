// The solver's settings from a scene: the time step (the computed limit times the safety, or the
// user's, refused above the limit), output and tolerance, the contact buffer.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "fdem/common/error.hpp"
#include "fdem/solver/simulation.hpp"

namespace fdem::solver {

SimulationSettings settingsFor(const Scene& scene, const SolverModel& model,
                               StableStep* limit_out) {
  SimulationSettings s;
  const StableStep limit = stableTimeStep(model, model.contact_penalty_factor);
  if (limit_out) *limit_out = limit;
  if (!std::isfinite(limit.dt))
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
  return s;
}

}  // namespace fdem::solver
