// The fracture phase of a step: the joints' forces (fracture/joints.cpp) and their energies in
// the ledger, and the release of broken joints whose faces parted to general contact.
#pragma once

#include <cstddef>
#include <span>

#include "fdem/solver/energy.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/parallel.hpp"

namespace fdem::solver {

class FracturePhase {
 public:
  explicit FracturePhase(const SolverModel& model);

  // Joint forces at the model's positions, their work over the step from x_prev, the joints'
  // stored, dissipated and friction energies. Returns true when a joint was released this pass
  // (its two elements may pair in contact: detect again).
  bool computeJoints(SolverModel& model, double time, double dt, std::span<const double> x_prev,
                     EnergyLedger& ledger, PhaseTimers* timers);

  std::size_t brokenJoints() const { return broken_joints_; }

 private:
  std::size_t broken_joints_ = 0;
};

}  // namespace fdem::solver
