// The stable time step of central differences, dt < 2 / omega_max (PHYSICS.md section 1): the
// elastic omega_max of the whole mesh by Lanczos iteration, and the contact penalty's
// omega = (2 / h_min) sqrt(p / rho) on contact elements; and, for verification, omega_max by plain
// power iteration on the force kernel itself.
#pragma once

#include <cstddef>

#include "fdem/solver/model.hpp"

namespace fdem::solver {

struct StableStep {
  double dt = 0.0;                      // s, the stable limit (before the safety factor)
  std::size_t controlling_element = 0;  // the contact element that sets dt, when contact does
  bool contact_controls = false;        // the contact's omega exceeds the elements'
  bool damped = false;                  // rate-dependent joints' dashpots shorten the limit
  double contact_dt = 0.0;              // s, the contact penalty's own bound (inf: none)
  double elastic_dt = 0.0;              // s, the limit of the elements and joints alone:
                                        // 2 / omega_max, shortened by the joints' dashpots
};

// contact_penalty_factor > 0 adds the contact penalty bound on contact-active elements.
StableStep stableTimeStep(const SolverModel& model, double contact_penalty_factor);

// The automatic contact penalty (solver.contact.penalty_factor left out): the largest factor, up
// to kLargestAutomaticContactPenaltyFactor, whose contact bound is no shorter than the elements'
// (and joints') limit: the two weigh equally in the step, 1/sqrt(2) of the elements' own
// (docs/theory.md, "Stable time step").
inline constexpr double kLargestAutomaticContactPenaltyFactor = 1.0;
double automaticContactPenaltyFactor(const SolverModel& model);

// omega_max^2 = the largest eigenvalue of M^-1 K at the reference configuration (K from finite
// differences of the element forces), by power iteration; 2 / omega_max is the exact limit.
double maxFrequencyByPowerIteration(const SolverModel& model, int iterations = 200);

}  // namespace fdem::solver
