// V2 (VERIFICATION.md): the first natural frequency of a cantilever strip, L = 100 mm, h = 4 mm,
// from the free vibration started in the first mode shape: f1 = (1.8751^2 / 2 pi) sqrt(E I /
// rho A) / L^2 = 342 Hz in plane stress (E), 350.5 Hz in plane strain (E / (1 - nu^2)).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "../common/figures.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/simulation.hpp"
#include "structured.hpp"

namespace fdem::solver {
namespace {

double firstFrequency(const std::string& formulation, int through_thickness) {
  const double length = 0.1, height = 0.004;
  const int along = 25 * through_thickness;  // elements of aspect 1 : 2
  const MeshModel mesh = testing::structuredStrip(length, height, along, through_thickness);
  const Scene scene = testing::stripScene(length, height, formulation);
  SolverModel model = buildModel(scene, mesh);
  for (std::int32_t n : mesh.node_sets.at("left"))
    model.nodes.fixed[2 * n] = model.nodes.fixed[2 * n + 1] = 1;
  // Initial velocity in the first mode shape of an Euler-Bernoulli cantilever.
  const double beta = 1.8751040687 / length;
  const double sigma = (std::sinh(beta * length) - std::sin(beta * length)) /
                       (std::cosh(beta * length) + std::cos(beta * length));
  auto shape = [&](double x) {
    return std::cosh(beta * x) - std::cos(beta * x) -
           sigma * (std::sinh(beta * x) - std::sin(beta * x));
  };
  for (std::size_t n = 0; n < model.nodes.count(); ++n) {
    if (!model.nodes.fixed[2 * n + 1])
      model.nodes.v[2 * n + 1] = 0.1 * shape(model.nodes.x0[2 * n]) / shape(length);
  }
  std::int32_t tip = 0;  // the node at (L, h/2)... the right edge's middle node
  for (std::int32_t n : mesh.node_sets.at("right")) {
    if (std::abs(mesh.x[2 * n + 1] - 0.5 * height) < 1e-9) tip = n;
  }
  SimulationSettings settings;
  settings.dt = 0.9 * stableTimeStep(model, 0.0).dt;
  settings.energy_tolerance = 1.0;
  Simulation sim(std::move(model), settings);
  // The tip moves up, stops at T/4 and comes back through zero at T/2.
  double previous = 0.0, previous_t = 0.0;
  bool rising = true;
  while (sim.time() < 5e-3) {
    EXPECT_FALSE(sim.step().has_value());
    const double y = sim.model().nodes.x[2 * tip + 1] - sim.model().nodes.x0[2 * tip + 1];
    if (rising && y < previous) rising = false;
    if (!rising && y <= 0.0) {
      const double t_zero = previous_t + previous / (previous - y) * (sim.time() - previous_t);
      return 1.0 / (2.0 * t_zero);
    }
    previous = y;
    previous_t = sim.time();
  }
  ADD_FAILURE() << "no half period within 5 ms";
  return 0.0;
}

TEST(V2Cantilever, FirstFrequencyPlaneStress) {
  const double f = firstFrequency("plane_stress", 8);
  const double e = 70e9, rho = 2500, h = 0.004, length = 0.1;
  const double f1 = 1.8751040687 * 1.8751040687 / (2 * std::numbers::pi) *
                    std::sqrt(e * h * h / (12 * rho)) / (length * length);
  std::printf("plane stress, 8 through the thickness: f1 %.2f Hz, beam theory %.2f Hz (%.2f %%)\n",
              f, f1, 100 * (f / f1 - 1));
  testing::recordFigure("v2.plane_stress.frequency", f, "Hz");
  testing::recordFigure("v2.plane_stress.beam_theory", f1, "Hz");
  testing::recordFigure("v2.plane_stress.error", f / f1 - 1.0, "fraction of beam theory");
  EXPECT_NEAR(f, f1, 0.02 * f1);
}

TEST(V2Cantilever, FirstFrequencyPlaneStrain) {
  const double f = firstFrequency("plane_strain", 8);
  const double e = 70e9 / (1 - 0.22 * 0.22), rho = 2500, h = 0.004, length = 0.1;
  const double f1 = 1.8751040687 * 1.8751040687 / (2 * std::numbers::pi) *
                    std::sqrt(e * h * h / (12 * rho)) / (length * length);
  std::printf("plane strain, 8 through the thickness: f1 %.2f Hz, beam theory %.2f Hz (%.2f %%)\n",
              f, f1, 100 * (f / f1 - 1));
  testing::recordFigure("v2.plane_strain.frequency", f, "Hz");
  testing::recordFigure("v2.plane_strain.beam_theory", f1, "Hz");
  testing::recordFigure("v2.plane_strain.error", f / f1 - 1.0, "fraction of beam theory");
  EXPECT_NEAR(f, f1, 0.02 * f1);
}

}  // namespace
}  // namespace fdem::solver
