// The run driver of 3D scenes (issue 16): the tetrahedra's time loop to the end time with the 2D
// driver's output times, progress, energy stop and run.json (docs/output.md "3D results").
#pragma once

#include "fdem/common/scene.hpp"
#include "fdem/solver/model3d.hpp"
#include "fdem/solver/simulation.hpp"

namespace fdem::solver {

// Runs a 3D scene's model to solver.end_time: dt = time_step_safety x tetStableTimeStep (or
// solver.time_step, refused above the limit unless solver.force_time_step), frames every
// output_interval, energy.csv, impactor.csv (with an impactor) and run.json (dimension 3). Stops
// early, as 2D does, on an inverted tetrahedron, a non-finite state or an energy balance error
// above solver.energy_tolerance (summary.stopped). InputError for options.restart and
// options.checkpoint_every: 3D runs have no checkpoints yet.
RunSummary runTetSimulation(const Scene& scene, SceneTetModel model, const RunOptions& options);

}  // namespace fdem::solver
