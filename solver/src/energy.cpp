// The energy ledger's sums (trapezoidal work increments, kinetic energy at full steps).
#include "fdem/solver/energy.hpp"

#include <algorithm>
#include <cmath>

#include "fdem/solver/parallel.hpp"

namespace fdem::solver {

double EnergyLedger::balanceError() const {
  const double largest = std::max({std::abs(kinetic), std::abs(strain), std::abs(internal_work),
                                   std::abs(contact_normal_work), std::abs(contact_friction_work),
                                   std::abs(external_work), std::abs(initial_total),
                                   std::abs(joint_stored), std::abs(fracture)});
  if (largest == 0.0) return 0.0;
  return std::abs(total() - initial_total) / largest;
}

double kineticEnergy(std::span<const double> mass, std::span<const double> v_prev_half,
                     std::span<const double> v_next_half, int dim) {
  return parallelSum(mass.size(), [&](std::size_t i) {
    double v2 = 0.0;
    for (int k = 0; k < dim; ++k) {
      const double v = 0.5 * (v_prev_half[dim * i + k] + v_next_half[dim * i + k]);
      v2 += v * v;
    }
    return 0.5 * mass[i] * v2;
  });
}

}  // namespace fdem::solver
