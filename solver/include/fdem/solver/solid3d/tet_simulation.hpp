// The time loop of the 3D core: tetrahedra's forces, their per-node sum, on-demand fracture on
// their facets, contact between the surface and crack-face tetrahedra, and central differences
// over the nodes with the energy ledger (PHYSICS.md sections 1, 4b, 5 and 7).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fdem/solver/energy.hpp"
#include "fdem/solver/parallel.hpp"
#include "fdem/solver/solid3d/tet_contact.hpp"
#include "fdem/solver/solid3d/tet_fracture.hpp"
#include "fdem/solver/solid3d/tet_model.hpp"
#include "fdem/solver/solid3d/tet_rigid_body.hpp"

namespace fdem::solver {

struct TetStopReason {
  std::string message;
};

class TetSimulation {
 public:
  // Takes the model at t = 0 (positions x, velocities v at t = -dt/2, held dofs). The held dofs
  // move at their prescribed velocity from t = 0, their kinetic energy counted as initial energy,
  // as is the strain energy of a model that starts deformed. The model's rigid body
  // (model.rigid_nodes, setRigidBody) moves as one (tet_rigid_body.hpp), its motion from its
  // nodes' mean velocity and spin. Throws std::invalid_argument on a dt that is not positive and
  // finite, a model whose arrays disagree, or a tetrahedron with a rigid law whose nodes are not
  // the rigid body's (they would move loose, with no stiffness).
  TetSimulation(TetModel model, double dt);
  // With contact between the settings' active tetrahedra (tet_contact.hpp); its step bound is
  // tetStableTimeStepWithContact's (tet_time_step.hpp).
  TetSimulation(TetModel model, double dt, TetContactSettings contact);
  // With on-demand fracture too (tet_fracture.hpp): facets open where their traction reaches the
  // strength; stable_dt is the limit dt was chosen under (the joints' slope, as 2D). Settings
  // without contact groups (TetContactSettings{}): no contact, broken joints' faces touch through
  // their joints only.
  TetSimulation(TetModel model, double dt, TetContactSettings contact, TetFractureSettings fracture,
                double stable_dt);

  // Advances one step of dt. Returns a stop reason on an inverted tetrahedron (J <= 0 or a
  // non-finite stress: nothing has moved) or a non-finite force or velocity (the step is undone:
  // positions exactly, velocities to round-off, the rigid body's motion and its nodes' velocities
  // exactly); time and steps then stay as they were. With
  // contact also when a step moves nodes closer by more than the buffer (the search could miss
  // a couple): the step stands, time and steps advanced.
  std::optional<TetStopReason> step();

  double time() const { return time_; }
  std::int64_t steps() const { return steps_; }
  double dt() const { return dt_; }
  const TetModel& model() const { return model_; }
  TetModel& model() { return model_; }
  const EnergyLedger& ledger() const { return ledger_; }
  const PhaseTimers& timers() const { return timers_; }
  const TetContact& contact() const { return contact_; }
  const TetFracture& fracture() const { return fracture_; }
  // N, the contact force of the last step's pass on the impactor's nodes (TetContactSettings);
  // zero without contact.
  std::array<double, 3> impactorContactForce() const { return contact_.impactorForce(); }
  // m/s, the largest node speed after the last step.
  double maxSpeed() const { return max_speed_; }
  // The rigid body (enabled() false without one).
  const TetRigidBody& rigidBody() const { return rigid_; }

 private:
  std::optional<TetStopReason> invertedStop(std::int64_t tet, double jacobian) const;
  // The node pass; returns the number of dofs that would have gone non-finite.
  std::size_t advanceNodes();
  std::optional<TetStopReason> undoNonFiniteStep();
  // The nodes the fracture just added: the pass's arrays and contact's slots follow.
  void addNodes(std::span<const std::int32_t> sources);

  TetModel model_;
  double dt_;
  double time_ = 0.0;
  std::int64_t steps_ = 0;
  EnergyLedger ledger_;
  PhaseTimers timers_;
  // Scratch and state of the pass, sized once: the positions at the last step (the work's
  // trapezoid and the undo) and the gathered element forces (N, [3 n]).
  std::vector<double> x_prev_;
  std::vector<double> internal_force_;
  TetContact contact_;                    // disabled without contact settings
  TetFracture fracture_;                  // disabled without fracture settings
  TetRigidBody rigid_;                    // disabled without model.rigid_nodes
  std::vector<std::uint8_t> rigid_node_;  // 1 for the rigid body's nodes [n], grows with them
  double stable_dt_ = 0.0;
  bool first_step_ = true;
  double max_speed_ = 0.0;
};

}  // namespace fdem::solver
