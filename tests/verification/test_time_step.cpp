// V7 (VERIFICATION.md): the computed stable time step is within 5 % of 2 / omega_max (power
// iteration on M^-1 K); a run at 0.9 x the computed limit stays bounded, at 1.05 x it blows up.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../common/figures.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/simulation.hpp"
#include "structured.hpp"

namespace fdem::solver {
namespace {

SolverModel distortedStrip() {
  const MeshModel mesh = testing::structuredStrip(0.01, 0.002, 20, 4, 0.25, 7);
  const Scene scene = testing::stripScene(0.01, 0.002, "plane_strain");
  return buildModel(scene, mesh);
}

TEST(V7StableTimeStep, ComputedLimitMatchesPowerIteration) {
  const SolverModel model = distortedStrip();
  const StableStep limit = stableTimeStep(model, 0.0);
  const double omega = maxFrequencyByPowerIteration(model, 3000);
  const double exact = 2.0 / omega;
  std::printf("computed dt limit %.4g s, 2/omega_max %.4g s, ratio %.4f\n", limit.dt, exact,
              limit.dt / exact);
  testing::recordFigure("v7.dt_limit", limit.dt, "s");
  testing::recordFigure("v7.dt_ratio", limit.dt / exact, "computed limit / (2 / omega_max)");
  EXPECT_LE(limit.dt, exact * 1.0 + 1e-15);  // the element bound is safe
  EXPECT_GT(limit.dt, 0.95 * exact);
}

// Largest kinetic energy over a run at dt = factor x the computed limit, relative to the start.
double energyGrowth(double factor) {
  SolverModel model = distortedStrip();
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (double& v : model.nodes.v) v = 0.01 * noise(rng);  // every mode excited
  const StableStep limit = stableTimeStep(model, 0.0);
  SimulationSettings settings;
  settings.dt = factor * limit.dt;
  settings.energy_tolerance = 1e30;
  Simulation sim(std::move(model), settings);
  const double e0 = sim.ledger().kinetic;
  double worst = 0.0;
  for (int s = 0; s < 3000; ++s) {
    if (sim.step()) return INFINITY;  // stopped: non-finite state
    worst = std::max(worst, sim.ledger().kinetic + sim.ledger().strain);
  }
  return worst / e0;
}

TEST(V7StableTimeStep, StableBelowUnstableAbove) {
  const double below = energyGrowth(0.9);
  const double above = energyGrowth(1.05);
  std::printf("energy growth: %.3g at 0.9 x dt limit, %.3g at 1.05 x\n", below, above);
  testing::recordFigure("v7.energy_growth_at_0.9", below, "largest energy / initial");
  EXPECT_LT(below, 2.0);
  EXPECT_GT(above, 1e6);
}

}  // namespace
}  // namespace fdem::solver
