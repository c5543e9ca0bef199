// The energy ledger's sums (trapezoidal work increments, kinetic energy at full steps).
#include "fdem/solver/energy.hpp"

#include <algorithm>
#include <cmath>

#include "fdem/solver/parallel.hpp"

namespace fdem::solver {

double EnergyLedger::balanceError() const {
  const double largest = std::max({std::abs(kinetic), std::abs(strain), std::abs(internal_work),
                                   std::abs(contact_normal_work), std::abs(contact_friction_work),
                                   std::abs(external_work), std::abs(initial_total)});
  if (largest == 0.0) return 0.0;
  return std::abs(total() - initial_total) / largest;
}

double trapezoidWork(std::span<const double> x_old, std::span<const double> x_new,
                     std::span<const double> f_old, std::span<const double> f_new) {
  return -0.5 * parallelSum(x_old.size(), [&](std::size_t i) {
    return (x_new[i] - x_old[i]) * (f_old[i] + f_new[i]);
  });
}

std::array<double, 4> trapezoidWorks(std::span<const double> x_old, std::span<const double> x_new,
                                     const std::array<std::span<const double>, 4>& f_old,
                                     const std::array<std::span<const double>, 4>& f_new) {
  // Fixed 64-block association as in parallelSum, four sums per block.
  constexpr std::ptrdiff_t kBlocks = 64;
  std::array<std::array<double, 4>, kBlocks> partial{};
  const auto count = static_cast<std::ptrdiff_t>(x_old.size());
#pragma omp parallel for schedule(static) if (x_old.size() >= kParallelThreshold)
  for (std::ptrdiff_t b = 0; b < kBlocks; ++b) {
    const std::ptrdiff_t lo = count * b / kBlocks, hi = count * (b + 1) / kBlocks;
    std::array<double, 4> s{};
    for (std::ptrdiff_t i = lo; i < hi; ++i) {
      const double dx = x_new[i] - x_old[i];
      for (int k = 0; k < 4; ++k) s[k] += dx * (f_old[k][i] + f_new[k][i]);
    }
    partial[static_cast<std::size_t>(b)] = s;
  }
  std::array<double, 4> total{};
  for (const auto& s : partial) {
    for (int k = 0; k < 4; ++k) total[k] += s[k];
  }
  for (double& t : total) t *= -0.5;
  return total;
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
