// Joints in the step (docs/theory.md, "Joints"): the kernel's pass, its energies, and the
// released joints' partners for contact detection.
#include "fdem/solver/step/fracture_phase.hpp"

#include <utility>

#include "fdem/solver/fracture/joints.hpp"

namespace fdem::solver {

namespace {
// A released joint's two elements may pair in general contact from the next detection on.
void releaseJoints(SolverModel& model) {
  JointState& j = model.joints;
  for (std::size_t k = 0; k < j.count(); ++k) {
    if (j.broken[k] != 2) continue;
    const std::int32_t a = j.elements[2 * k], b = j.elements[2 * k + 1];
    for (auto [self, other] : {std::pair{a, b}, std::pair{b, a}}) {
      const auto e = static_cast<std::size_t>(self);
      bool listed = false;
      std::int32_t free_slot = -1;
      for (std::int32_t q = model.released_offsets[e]; q < model.released_offsets[e + 1]; ++q) {
        const std::int32_t p = model.released_partners[static_cast<std::size_t>(q)];
        listed = listed || p == other;
        if (p < 0 && free_slot < 0) free_slot = q;
      }
      if (!listed && free_slot >= 0)
        model.released_partners[static_cast<std::size_t>(free_slot)] = other;
    }
  }
}
}  // namespace

FracturePhase::FracturePhase(const SolverModel& model) {
  for (std::size_t j = 0; j < model.joints.count(); ++j) broken_joints_ += model.joints.broken[j];
}

bool FracturePhase::computeJoints(SolverModel& model, double time, double dt,
                                  std::span<const double> x_prev, EnergyLedger& ledger,
                                  PhaseTimers* timers) {
  if (model.joints.count() == 0) return false;
  const JointForceParams jp{model.joint_materials, model.depth, time, model.friction, x_prev, dt};
  const JointForceReport joints = computeJointForces(jp, model.nodes.x, model.joints, timers);
  ledger.joint_work -= joints.work;
  ledger.joint_stored = joints.stored;
  ledger.fracture = joints.dissipated;
  ledger.joint_friction = joints.friction;
  broken_joints_ += joints.newly_broken;
  if (joints.newly_released == 0) return false;
  releaseJoints(model);
  return true;
}

}  // namespace fdem::solver
