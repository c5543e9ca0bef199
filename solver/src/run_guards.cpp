// Refusing runs that would never finish or could not resolve their motion (run_guards.hpp).
#include "fdem/solver/run_guards.hpp"

#include <fmt/format.h>

#include <cmath>

#include "fdem/common/error.hpp"
#include "fdem/common/units.hpp"

namespace fdem::solver {

double stepCount(const StepPlan& plan) {
  if (!(plan.dt > 0.0)) return INFINITY;
  return std::ceil(plan.end_time / plan.dt);
}

double largestResolvedSpeed(const StepPlan& plan) {
  if (!(plan.contact_buffer > 0.0) || !(plan.dt > 0.0)) return INFINITY;
  return plan.contact_buffer / (2.0 * plan.dt);
}

void refuseUnrunnable(const std::string& file, const StepPlan& plan, const RunLimits& limits,
                      double margin) {
  const std::string step = fmt::format("dt = {}{}", formatQuantity(plan.dt, dim::kTime),
                                       plan.step_cause.empty() ? "" : " (" + plan.step_cause + ")");
  const double steps = stepCount(plan);
  if (!(steps <= margin * static_cast<double>(limits.max_steps))) {
    // A step no mesh needs points at what set it; a sensible step at the end time.
    const bool absurd_step = !(plan.dt >= kShortestSensibleStep);
    const std::string key =
        absurd_step && !plan.step_key.empty() ? plan.step_key : "solver.end_time";
    throw InputError(
        InputLocation{file, key, 0, 0},
        key == "solver.end_time" ? formatQuantity(plan.end_time, dim::kTime) : step,
        fmt::format("a run of at most solver.max_steps = {} steps; solver.end_time = {} at {} is "
                    "{:.3g} steps{}",
                    limits.max_steps, formatQuantity(plan.end_time, dim::kTime), step, steps,
                    absurd_step ? std::string(", and a step under 10 fs is not one any mesh needs")
                                : std::string(", or raise solver.max_steps")));
  }
  const double frames =
      plan.output_interval > 0.0 ? std::floor(plan.end_time / plan.output_interval) + 1.0 : 1.0;
  if (!(frames <= margin * static_cast<double>(limits.max_frames)))
    throw InputError(
        InputLocation{file, "solver.output_interval", 0, 0},
        formatQuantity(plan.output_interval, dim::kTime),
        fmt::format("an interval that writes at most solver.max_frames = {} frames over "
                    "solver.end_time = {} (this one writes {:.3g}); lengthen it or raise "
                    "solver.max_frames",
                    limits.max_frames, formatQuantity(plan.end_time, dim::kTime), frames));
  const double resolved = largestResolvedSpeed(plan);
  if (!(plan.impactor_speed <= margin * resolved))
    throw InputError(
        InputLocation{file, "impactor.velocity", 0, 0},
        formatQuantity(plan.impactor_speed, dim::kVelocity),
        fmt::format("a speed the contact search resolves: at most {} with the contact buffer {} "
                    "and {} (the impactor would close the gap by 2 v dt = {} a step, and pass "
                    "through what it strikes); raise solver.contact.buffer or shorten the step",
                    formatQuantity(resolved, dim::kVelocity),
                    formatQuantity(plan.contact_buffer, dim::kLength), step,
                    formatQuantity(2.0 * plan.impactor_speed * plan.dt, dim::kLength)));
}

std::optional<std::string> motionWarning(const StepPlan& plan) {
  const double resolved = largestResolvedSpeed(plan);
  if (plan.impactor_speed <= resolved) return std::nullopt;
  return fmt::format(
      "the impactor's {} is over the {} that the contact search resolves with the estimated "
      "step and buffer: `fdem solve` will refuse it if its exact step confirms it",
      formatQuantity(plan.impactor_speed, dim::kVelocity),
      formatQuantity(resolved, dim::kVelocity));
}

}  // namespace fdem::solver
