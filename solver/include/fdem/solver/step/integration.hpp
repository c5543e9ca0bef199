// Time integration of the nodes (central differences, PHYSICS.md section 1): one pass gathers
// every force on each node, books the work of the external loads, updates velocity and position
// and sums the kinetic energy; a rigid impactor moves as one body; a step whose state went
// non-finite can be undone.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "fdem/solver/energy.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/parallel.hpp"

namespace fdem::solver {

class NodeIntegrator {
 public:
  explicit NodeIntegrator(const SolverModel& model);

  // Advances every node by dt from the element, joint and contact forces (contact_slot per node,
  // -1 without contact; contact_force 2 per slot) and gravity. `book`: add the work of gravity and
  // of the driven dofs' reactions over the step that ends now (not on the first step);
  // `initial`: the rigid impactor takes its velocity and spin from its nodes.
  void advance(SolverModel& model, double dt, std::span<const std::int32_t> contact_slot,
               std::span<const double> contact_force, bool book, bool initial, EnergyLedger& ledger,
               PhaseTimers* timers);

  // Positions at the last step: the kernels book the work of their forces over the step from
  // there.
  std::span<const double> xPrev() const { return x_prev_; }
  // Nodes were added (crack faces split) as copies of `source` nodes: their previous positions
  // copy the sources'.
  void addNodes(const SolverModel& model, std::span<const std::int32_t> source);
  std::size_t nonFiniteDofs() const { return non_finite_dofs_; }
  double maxSpeed() const { return max_speed_; }
  bool rigidImpactor() const { return rigid_impactor_; }
  // Moves the state back to the start of the last advance (positions exactly, velocities to
  // round-off) and says which node went non-finite.
  std::string undoNonFiniteStep(SolverModel& model, double dt) const;
  std::size_t memoryBytes() const;

  // What a later step reads (checkpoint.hpp): the previous positions (the kernels book work
  // over the step from them), the rigid impactor's previous velocities and motion, which nodes
  // are rigid (it grows with the nodes), the last pass's largest speed and non-finite count.
  template <class Archive>
  void serializeState(Archive& ar) {
    ar.check(rigid_impactor_, "a rigid impactor");
    ar.io(x_prev_, impactor_v_prev_, non_finite_dofs_, rigid_node_, max_speed_, rigid_velocity_,
          rigid_spin_);
  }

 private:
  void moveRigidImpactor(SolverModel& model, double dt, bool initial);

  std::vector<double> x_prev_;
  std::vector<double> impactor_v_prev_;  // rigid impactor: 2 per node
  std::size_t non_finite_dofs_ = 0;      // in the last node pass
  bool rigid_impactor_ = false;
  std::vector<std::uint8_t> rigid_node_;  // 1 for the rigid impactor's nodes
  double max_speed_ = 0.0;                // m/s, over all nodes after the last step
  // A rigid impactor: velocity of its centre of mass and spin (rad/s).
  double rigid_velocity_[2] = {0.0, 0.0};
  double rigid_spin_ = 0.0;
};

}  // namespace fdem::solver
