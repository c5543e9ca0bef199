// The energy ledger (PHYSICS.md section 7): kinetic and stored energies, and the work of internal,
// contact and external forces accumulated every step with the trapezoidal rule, so that
// E_kin + W_internal + W_contact - W_external = E_kin(0) up to O(dt^2).
#pragma once

#include <array>
#include <span>
#include <string>

namespace fdem::solver {

struct EnergyLedger {
  double kinetic = 0.0;                // J (J/m in 2D), at the current full step
  double strain = 0.0;                 // stored hyperelastic energy
  double internal_work = 0.0;          // work done on the material (stored + dissipated)
  double contact_normal_work = 0.0;    // work into the contact penalty (recoverable)
  double contact_friction_work = 0.0;  // work into friction (dissipated)
  double external_work = 0.0;          // work of gravity and prescribed motions on the model
  double initial_total = 0.0;          // E_kin + strain at t = 0

  // Dissipated in the material: damping and viscoelastic relaxation.
  double dissipated() const { return internal_work - strain; }
  double total() const {
    return kinetic + internal_work + contact_normal_work + contact_friction_work - external_work;
  }
  // |total - initial| over the largest term.
  double balanceError() const;
};

// Accumulates -1/2 (x_new - x_old) . (f_old + f_new): the work done on the material (or the
// contact) by the nodes while forces f act on them.
double trapezoidWork(std::span<const double> x_old, std::span<const double> x_new,
                     std::span<const double> f_old, std::span<const double> f_new);

// The same for several force arrays at once, in one pass over the coordinates.
std::array<double, 4> trapezoidWorks(std::span<const double> x_old, std::span<const double> x_new,
                                     const std::array<std::span<const double>, 4>& f_old,
                                     const std::array<std::span<const double>, 4>& f_new);

// Kinetic energy with full-step velocities (v_prev_half + v_next_half) / 2.
double kineticEnergy(std::span<const double> mass, std::span<const double> v_prev_half,
                     std::span<const double> v_next_half, int dim);

}  // namespace fdem::solver
