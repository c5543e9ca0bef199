// V5 (VERIFICATION.md): an undamped elastic strip vibrating freely keeps its energy: the ledger's
// balance stays below 1e-4 of the total, oscillating without drift over many periods.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "../common/figures.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/simulation.hpp"
#include "structured.hpp"

namespace fdem::solver {
namespace {

TEST(V5EnergyDrift, FreeVibrationOfAStrip) {
  const double length = 0.02, height = 0.002;
  const MeshModel mesh = testing::structuredStrip(length, height, 40, 4, 0.2);
  const Scene scene = testing::stripScene(length, height, "plane_strain");
  SolverModel model = buildModel(scene, mesh);
  // Ends held; an initial velocity of the first axial and transverse modes.
  for (const char* side : {"left", "right"}) {
    for (std::int32_t n : mesh.node_sets.at(side))
      model.nodes.fixed[2 * n] = model.nodes.fixed[2 * n + 1] = 1;
  }
  for (std::size_t n = 0; n < model.nodes.count(); ++n) {
    if (model.nodes.fixed[2 * n]) continue;
    const double s = std::sin(std::numbers::pi * model.nodes.x0[2 * n] / length);
    model.nodes.v[2 * n] = 2.0 * s;
    model.nodes.v[2 * n + 1] = 5.0 * s;
  }
  const StableStep limit = stableTimeStep(model, 0.0);
  SimulationSettings settings;
  settings.dt = 0.5 * limit.dt;
  settings.energy_tolerance = 1.0;
  Simulation sim(std::move(model), settings);
  const double e0 = sim.ledger().initial_total;
  double worst = 0.0, worst_late = 0.0, worst_early = 0.0;
  const int steps = 20000;  // several axial periods (~7 us each)
  for (int s = 0; s < steps; ++s) {
    ASSERT_FALSE(sim.step().has_value());
    const double err = sim.ledger().balanceError();
    worst = std::max(worst, err);
    if (s < steps / 4) worst_early = std::max(worst_early, err);
    if (s > 3 * steps / 4) worst_late = std::max(worst_late, err);
    // The stored energy equals the work done on the material (no dissipation): the two ledgers
    // agree.
    if (s % 1000 == 0) {
      EXPECT_NEAR(sim.ledger().strain, sim.ledger().internal_work, 1e-4 * e0);
    }
  }
  std::printf("energy balance: worst %.2e (first quarter %.2e, last quarter %.2e) over %d steps\n",
              worst, worst_early, worst_late, steps);
  testing::recordFigure("v5.balance_worst", worst, "ledger balance error");
  testing::recordFigure("v5.balance_first_quarter", worst_early, "ledger balance error");
  testing::recordFigure("v5.balance_last_quarter", worst_late, "ledger balance error");
  EXPECT_LT(worst, 1e-4);
  // No drift: the error late in the run is of the size it had early.
  EXPECT_LT(worst_late, 3.0 * worst_early + 1e-7);
}

}  // namespace
}  // namespace fdem::solver
