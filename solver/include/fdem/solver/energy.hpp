// The energy ledger (PHYSICS.md section 7): kinetic and stored energies, and the work of internal,
// contact and external forces accumulated every step with the trapezoidal rule (in the solver's
// pass over the nodes), so that E_kin + W_internal + W_contact - W_external = E_kin(0) up to
// O(dt^2).
#pragma once

#include <span>

namespace fdem::solver {

struct EnergyLedger {
  double kinetic = 0.0;                // J (J/m in 2D), at the current full step
  double strain = 0.0;                 // stored hyperelastic energy
  double internal_work = 0.0;          // work done on the material (stored + dissipated)
  double contact_normal_work = 0.0;    // work into the contact penalty (recoverable)
  double contact_friction_work = 0.0;  // work into friction (dissipated)
  double external_work = 0.0;          // work of gravity and prescribed motions on the model
  double initial_total = 0.0;          // E_kin + strain at t = 0
  // Joints: energy stored in them and released by their damage, from the joint law, and the work
  // of their forces from the node pass; the two sides agree up to the integration error, which
  // the balance therefore measures.
  double joint_stored = 0.0;
  double fracture = 0.0;
  double joint_work = 0.0;
  double joint_friction = 0.0;  // friction between the faces of broken joints (dissipated)
  // On-demand joints start in their activation state, which stores a little energy (the traction
  // they carry over their slope: docs/theory.md); booked as put in, like external work.
  double activation = 0.0;

  // Dissipated in the material: damping and viscoelastic relaxation.
  double dissipated() const { return internal_work - strain; }
  // E_kin + E_strain + E_damping + E_joint + E_fracture + W_contact - W_ext (PHYSICS.md section 7).
  double total() const {
    return kinetic + internal_work + joint_stored + fracture + joint_friction +
           contact_normal_work + contact_friction_work - external_work - activation;
  }
  // |total - initial| over the largest term.
  double balanceError() const;
};

// Kinetic energy with full-step velocities (v_prev_half + v_next_half) / 2.
double kineticEnergy(std::span<const double> mass, std::span<const double> v_prev_half,
                     std::span<const double> v_next_half, int dim);

}  // namespace fdem::solver
