// The element phase of a step: stresses and nodal forces of every element (the kernel in
// kernels/element_forces.cpp), their work, and the stop when an element inverts.
#pragma once

#include <optional>
#include <span>
#include <string>

#include "fdem/solver/energy.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/parallel.hpp"

namespace fdem::solver {

// Computes the element forces at the model's positions and books their work over the step from
// x_prev; returns why the run must stop (an inverted element, named) or nothing.
std::optional<std::string> computeElementPhase(SolverModel& model, double dt,
                                               std::span<const double> x_prev, double time,
                                               EnergyLedger& ledger, PhaseTimers* timers);

}  // namespace fdem::solver
