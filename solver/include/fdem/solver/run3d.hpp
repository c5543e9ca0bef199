// The run driver of 3D scenes (issue 16): the tetrahedra's time loop to the end time with the 2D
// driver's output times, progress, energy stop and run.json (docs/output.md "3D results").
#pragma once

#include <string>
#include <vector>

#include "fdem/common/scene.hpp"
#include "fdem/solver/model3d.hpp"
#include "fdem/solver/simulation.hpp"
#include "fdem/solver/solid3d/tet_contact.hpp"
#include "fdem/solver/solid3d/tet_time_step.hpp"

namespace fdem::solver {

// What a 3D run steps with: the contact settings from the scene (surface tetrahedra, groups,
// penalty = factor x each law's E, friction, buffer), the step with its limit and the penalty
// factor (solver.contact.penalty_factor, or the automatic one).
struct TetRunPlan {
  TetContactSettings contact;
  TetContactStep limit;
  double dt = 0.0;  // s, time_step_safety x limit.dt, or solver.time_step
  double penalty_factor = 0.0;
  TetMassScaling mass_scaling;  // what solver.mass_scaling gave (nothing without it)
  // What the scene asks for that the 3D solver does not model yet (fracture): said in the log
  // and in run.json's warnings, never dropped silently.
  std::vector<std::string> warnings;
};
// The plan of a scene's run, the checks of run_guards.hpp included: InputError on a scene
// without a deformable body, a solver.time_step above the limit (without force_time_step), a
// mass scaling that would add more than solver.mass_scaling.max_added_mass, or a run that cannot
// finish. With solver.mass_scaling it scales the model's masses first (scaleLoneTetMasses).
TetRunPlan planTetRun(const Scene& scene, SceneTetModel& model);

// Runs a 3D scene's model to solver.end_time: dt from planTetRun (time_step_safety x the limit with
// contact, or solver.time_step, refused above the limit unless solver.force_time_step), frames
// every output_interval, energy.csv, impactor.csv (with an impactor) and run.json (dimension 3).
// Stops early, as 2D does, on an inverted tetrahedron, a non-finite state or an energy balance
// error above solver.energy_tolerance (summary.stopped). InputError for options.restart and
// options.checkpoint_every: 3D runs have no checkpoints yet.
RunSummary runTetSimulation(const Scene& scene, SceneTetModel model, const RunOptions& options);

}  // namespace fdem::solver
