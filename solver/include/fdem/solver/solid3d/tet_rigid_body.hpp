// The rigid body of the tetrahedra's time loop (a rigid impactor, docs/theory.md "Rigid impactor
// in 3D"): its nodes move as one body, the centre of mass translated by the summed force, the
// body turned about it by the summed moment with its inertia tensor (lumped masses), its
// tetrahedra stressless (rigid laws, no element work).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "fdem/solver/state.hpp"

namespace fdem::solver {

class TetRigidBody {
 public:
  TetRigidBody() = default;  // none: enabled() is false
  // The body of `nodes` (ascending, at least one with mass) at t = 0: positions x, velocities v at
  // t = -dt/2. Its motion starts as the mean velocity of the nodes and the spin of their angular
  // momentum about the centre of mass (a rigid motion of the whole, as 2D), written back to the
  // nodes' v. Held dofs of its nodes (symmetry planes) must be held still: they remove the
  // translations along them and the rotations that would move them (a quarter model's ball only
  // translates along z, a half model's also along y and turns about x). Throws
  // std::invalid_argument on a node out of range, no mass, a held dof with a velocity, or held
  // dofs that leave it two of the three rotations (not a rotation group).
  TetRigidBody(NodeState& nodes, std::span<const std::int32_t> body_nodes);

  bool enabled() const { return !nodes_.empty(); }
  std::span<const std::int32_t> nodes() const { return nodes_; }

  // The body's part of the node pass: nodes.f holds each of its nodes' total force at x_n (the
  // positions nodes.x). Advances the body's velocity and angular momentum to t_{n+1/2} and moves
  // its nodes to x_{n+1} (a rotation about the centre, so distances are kept), their v set to
  // (x_{n+1} - x_n) / dt; its held dofs stay where they are. Returns false and moves nothing when
  // the summed force or moment is not finite.
  bool advance(NodeState& nodes, double dt);
  // Puts back what the last advance changed: the velocity, the angular momentum and the nodes'
  // velocities exactly; the positions are the caller's (x_n, kept as the step's x_prev).
  void undo(NodeState& nodes);

  // J, the kinetic energy at t_n of the last advance (from the means of the half-step velocity
  // and angular momentum); at construction, the start's.
  double kineticEnergy() const { return kinetic_; }
  // m^2/s^2, the largest squared node speed (x_{n+1} - x_n)^2 / dt^2 of the last advance.
  double largestSpeedSquared() const { return speed2_; }
  double mass() const { return mass_; }
  // m/s, the centre of mass's velocity at the last half step; kg m^2/s, the angular momentum
  // about the centre at the last half step (in the allowed rotations: along the one axis a half
  // model allows, zero in a quarter model).
  const std::array<double, 3>& velocity() const { return velocity_; }
  const std::array<double, 3>& angularMomentum() const { return angular_momentum_; }

 private:
  // Centre of mass, inertia tensor about it (row-major 3 x 3) at the nodes' positions.
  void centreAndInertia(const NodeState& nodes, std::array<double, 3>& centre,
                        std::array<double, 9>& inertia) const;
  // omega = I^-1 L in the allowed rotations (I^-1 itself, or the one axis' 1 / I_aa, or zero).
  std::array<double, 3> spinOf(const std::array<double, 9>& inertia,
                               const std::array<double, 3>& L) const;

  std::vector<std::int32_t> nodes_;
  std::vector<double> v_before_;  // the nodes' velocities before the last advance, 3 per node
  double mass_ = 0.0;
  std::array<bool, 3> translates_{true, true, true};  // along x, y, z
  int rotation_axis_ = -1;  // the one allowed axis; -1 with all three or none (rotates_)
  bool rotates_ = true;     // false: no rotation allowed
  std::array<double, 3> velocity_{}, angular_momentum_{};
  std::array<double, 3> velocity_before_{}, angular_momentum_before_{};
  double kinetic_ = 0.0;
  double speed2_ = 0.0;
};

}  // namespace fdem::solver
