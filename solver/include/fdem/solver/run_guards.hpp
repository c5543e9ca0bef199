// Guards against runs that cannot give a right answer or would never finish: a step count that
// is finite and under a limit, frames under a limit, and motion per step that the contact
// search keeps up with. `fdem check` applies them to its estimates, `fdem solve` to the exact
// step before it starts, and the time loop to the fastest node of every step.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace fdem::solver {

// Documented defaults (docs/input.md, solver.max_steps and solver.max_frames).
inline constexpr std::int64_t kDefaultMaxSteps = 100'000'000;
inline constexpr std::int64_t kDefaultMaxFrames = 100'000;
// No glass, interlayer or steel mesh needs a step this short (a 1 um glass element allows about
// 0.1 ns): a shorter one comes from a material, penalty or step that cannot be meant.
inline constexpr double kShortestSensibleStep = 1e-14;  // s (10 fs; the messages say so)

struct RunLimits {
  std::int64_t max_steps = kDefaultMaxSteps;
  std::int64_t max_frames = kDefaultMaxFrames;
};

// What a run's length and motion are measured against.
struct StepPlan {
  double dt = 0.0;               // s
  double end_time = 0.0;         // s
  double output_interval = 0.0;  // s
  double contact_buffer = 0.0;   // m (0: no contact search)
  double impactor_speed = 0.0;   // m/s
  // The scene key that sets dt (solver.time_step, solver.contact.penalty_factor or
  // materials.NAME) and what it is, for the messages.
  std::string step_key;
  std::string step_cause;
};

// The step count of a plan, as a double so that an absurd one stays representable.
double stepCount(const StepPlan& plan);
// The largest speed the contact search keeps up with: two bodies approaching at v close the gap
// by 2 v dt in a step, and the search stays exact while that is within the buffer
// (docs/theory.md, "Contact").
double largestResolvedSpeed(const StepPlan& plan);

// Throws InputError naming file, key, value and what was expected when the plan would need more
// steps or frames than the limits, or when the impactor moves faster than the contact search
// resolves. `margin` > 1 for estimated plans: refuse only what is certain by that factor.
void refuseUnrunnable(const std::string& file, const StepPlan& plan, const RunLimits& limits,
                      double margin = 1.0);

// The warnings of a plan within the limits but near them (an estimated impactor speed over the
// resolved one within the margin), empty when none.
std::optional<std::string> motionWarning(const StepPlan& plan);

}  // namespace fdem::solver
