// V1 (VERIFICATION.md): a velocity step at one end of a laterally restrained strip sends a P wave:
// its front travels at c_P (plane strain 5654 m/s, plane stress 5424 m/s for the reference glass)
// and the stress behind it jumps by rho c_P v0.
#include <gtest/gtest.h>

#include <cmath>

#include "../common/figures.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/simulation.hpp"
#include "structured.hpp"

namespace fdem::solver {
namespace {

struct WaveResult {
  double speed = 0;        // m/s, from the arrival of half the step at the station
  double stress_jump = 0;  // Pa, mean sigma_xx behind the front
};

WaveResult runVelocityStep(const std::string& formulation) {
  const double length = 0.1, height = 0.002, v0 = 1.0;
  const MeshModel mesh = testing::structuredStrip(length, height, 400, 8);
  const Scene scene = testing::stripScene(length, height, formulation);
  SolverModel model = buildModel(scene, mesh);
  for (std::int32_t n : mesh.node_sets.at("left")) {
    model.nodes.fixed[2 * n] = 1;
    model.nodes.fixed_velocity[2 * n] = v0;
  }
  for (const char* side : {"bottom", "top"}) {
    for (std::int32_t n : mesh.node_sets.at(side))
      model.nodes.fixed[2 * n + 1] = 1;  // uniaxial strain
  }
  const StableStep limit = stableTimeStep(model, 0.0);
  SimulationSettings settings;
  settings.dt = 0.5 * limit.dt;
  settings.energy_tolerance = 1.0;
  Simulation sim(std::move(model), settings);
  // Station at mid-length: the nodes on x = 50 mm.
  std::vector<std::int32_t> station;
  for (std::size_t n = 0; n < mesh.nodeCount(); ++n) {
    if (std::abs(mesh.x[2 * n] - 0.05) < 1e-9) station.push_back(static_cast<std::int32_t>(n));
  }
  double previous_v = 0, previous_t = 0, arrival = -1;
  while (sim.time() < 14e-6) {
    const auto stop = sim.step();
    EXPECT_FALSE(stop.has_value()) << stop->message;
    if (stop) break;
    double v = 0;
    for (std::int32_t n : station)
      v += sim.model().nodes.v[2 * n] / static_cast<double>(station.size());
    if (arrival < 0 && v >= 0.5 * v0) {
      arrival = previous_t + (0.5 * v0 - previous_v) / (v - previous_v) * (sim.time() - previous_t);
    }
    previous_v = v;
    previous_t = sim.time();
  }
  WaveResult r;
  // The velocity is prescribed on x = 0 from t = 0; half-steps put the node velocities at
  // t - dt/2, a negligible shift at this dt.
  r.speed = 0.05 / arrival;
  // Mean stress of the elements between 10 and 40 mm (behind the front at 14 us, ~79 mm).
  double sum = 0;
  int count = 0;
  const auto& el = sim.model().elements;
  for (std::size_t e = 0; e < el.count(); ++e) {
    double cx = 0;
    for (int k = 0; k < 3; ++k) cx += mesh.x[2 * el.nodes[3 * e + k]] / 3;
    if (cx > 0.01 && cx < 0.04) {
      sum += el.stress[4 * e];
      ++count;
    }
  }
  r.stress_jump = -sum / count;
  return r;
}

TEST(V1WaveSpeed, PlaneStrain) {
  const WaveResult r = runVelocityStep("plane_strain");
  const double c = 5654.0, rho = 2500.0;
  std::printf(
      "plane strain: front speed %.1f m/s (c_P %.1f), stress jump %.4g Pa (rho c v0 %.4g)\n",
      r.speed, c, r.stress_jump, rho * c);
  testing::recordFigure("v1.plane_strain.speed", r.speed, "m/s");
  testing::recordFigure("v1.plane_strain.speed_error", r.speed / c - 1.0, "fraction of c_P");
  testing::recordFigure("v1.plane_strain.stress_jump", r.stress_jump, "Pa");
  testing::recordFigure("v1.plane_strain.stress_jump_error", r.stress_jump / (rho * c) - 1.0,
                        "fraction of rho c_P v0");
  EXPECT_NEAR(r.speed, c, 0.01 * c);
  EXPECT_NEAR(r.stress_jump, rho * c * 1.0, 0.02 * rho * c);
}

TEST(V1WaveSpeed, PlaneStress) {
  const WaveResult r = runVelocityStep("plane_stress");
  const double c = 5424.0, rho = 2500.0;
  std::printf(
      "plane stress: front speed %.1f m/s (c_P %.1f), stress jump %.4g Pa (rho c v0 %.4g)\n",
      r.speed, c, r.stress_jump, rho * c);
  testing::recordFigure("v1.plane_stress.speed", r.speed, "m/s");
  testing::recordFigure("v1.plane_stress.speed_error", r.speed / c - 1.0, "fraction of c_P");
  testing::recordFigure("v1.plane_stress.stress_jump", r.stress_jump, "Pa");
  testing::recordFigure("v1.plane_stress.stress_jump_error", r.stress_jump / (rho * c) - 1.0,
                        "fraction of rho c_P v0");
  EXPECT_NEAR(r.speed, c, 0.01 * c);
  EXPECT_NEAR(r.stress_jump, rho * c * 1.0, 0.02 * rho * c);
}

}  // namespace
}  // namespace fdem::solver
