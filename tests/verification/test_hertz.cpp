// V3 and V4 (VERIFICATION.md): an elastic steel cylinder striking a glass block (plane strain,
// fracture off, undamped). At the peak force F' per unit length the contact half-width and the
// peak pressure follow Hertz line contact, a = sqrt(4 F' R / (pi E*)), p0 = 2 F' / (pi a); the
// cylinder rebounds with a coefficient of restitution >= 0.98; the ledger balances. And V7 for
// the contact's time-step bound: the contact-controlled case is stable at 0.9 x the limit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "../common/figures.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/solver/mesh_reader.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/simulation.hpp"

namespace fdem::solver {
namespace {

// The hertz_cylinder_2d example at a test size: the contact meshed at `fine`.
Scene hertzScene(const std::string& fine, const std::string& end_time) {
  std::ifstream in(std::string(FDEM_SOURCE_DIR) + "/examples/hertz_cylinder_2d.yaml");
  std::stringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  auto replace = [&](const std::string& a, const std::string& b) {
    const auto at = text.find(a);
    EXPECT_NE(at, std::string::npos) << a;
    text.replace(at, a.size(), b);
  };
  replace("element_size: 0.015 mm", "element_size: " + fine);
  replace("end_time: 22 us", "end_time: " + end_time);
  return parseScene(InputDocument::fromString(text, "hertz.yaml"));
}

TEST(V3V4Hertz, CylinderOnGlassBlock) {
  const Scene scene = hertzScene("0.025 mm", "22 us");
  const auto msh = std::filesystem::temp_directory_path() / "fdem_test_hertz.msh";
  preprocess::meshScene(scene, msh);
  const MeshModel mesh = readMesh(msh);
  SolverModel model = buildModel(scene, mesh);
  const SimulationSettings settings = settingsFor(scene, model);
  // Top-surface nodes of the block, to measure the contact width.
  std::vector<std::int32_t> top = mesh.node_sets.at("top_face");
  Simulation sim(std::move(model), settings);
  const double v0 = std::abs(sim.impactorSample().velocity[1]);
  // The contact force of a penalty method rings at the contact's own high frequency: compare
  // with Hertz the forces averaged over windows of 0.5 us (many ringing periods, short against
  // the ~20 us contact), and keep the window of the largest mean force.
  const double window = 0.5e-6;
  std::vector<double> contact, mean(top.size(), 0.0), best(top.size(), 0.0);
  double peak = 0.0, e_worst = 0.0, window_start = 0.0;
  int samples = 0;
  sim.takeImpactorSample();  // the solver's own averages start with the test's windows
  ImpactorSample solver_at_peak;
  while (sim.time() < settings.end_time) {
    const auto stop = sim.step();
    ASSERT_FALSE(stop.has_value()) << stop->message;
    e_worst = std::max(e_worst, sim.ledger().balanceError());
    sim.contactForce(contact);
    for (std::size_t k = 0; k < top.size(); ++k) mean[k] += contact[2 * top[k] + 1];
    ++samples;
    if (sim.time() - window_start >= window) {
      const ImpactorSample averaged = sim.takeImpactorSample();
      double total = 0.0;
      for (std::size_t k = 0; k < top.size(); ++k) {
        mean[k] /= samples;
        // Full-model force: twice the half model's. The node on the symmetry axis too: it has
        // half its full-model tributary length and so half its force.
        total -= 2.0 * mean[k];
      }
      if (total > peak) {
        peak = total;
        best = mean;
        solver_at_peak = averaged;
      }
      std::fill(mean.begin(), mean.end(), 0.0);
      samples = 0;
      window_start = sim.time();
    }
  }
  // Half-width from the second moment of the pressure: for Hertz p = p0 sqrt(1 - x^2/a^2),
  // <x^2> = a^2 / 4. Nodal forces stand for their tributary lengths; in the half model the axis
  // node carries half of its own, as every other node does of its mirror pair.
  std::vector<std::pair<double, double>> profile;
  double moment0 = 0.0, moment2 = 0.0;
  for (std::size_t k = 0; k < top.size(); ++k) {
    const double x = sim.model().nodes.x0[2 * top[k]];
    profile.emplace_back(x, -best[k]);
    moment0 += -best[k];
    moment2 += -best[k] * x * x;
  }
  std::sort(profile.begin(), profile.end());
  const double half_width_at_peak = 2.0 * std::sqrt(moment2 / moment0);
  const double p0_at_peak = profile[0].second / (0.5 * profile[1].first);
  const double v_end = sim.impactorSample().velocity[1];
  const double e_star = 1.0 / ((1 - 0.22 * 0.22) / 70e9 + (1 - 0.3 * 0.3) / 210e9);
  const double radius = 5e-3;
  const double a = std::sqrt(4 * peak * radius / (std::numbers::pi * e_star));
  const double p0 = 2 * peak / (std::numbers::pi * a);
  std::printf(
      "peak F' %.4g N/m; half-width %.4g mm (Hertz %.4g); p0 %.4g MPa (Hertz %.4g); restitution "
      "%.4f; "
      "worst energy balance %.2e\n",
      peak, half_width_at_peak * 1e3, a * 1e3, p0_at_peak / 1e6, p0 / 1e6, v_end / v0, e_worst);
  testing::recordFigure("v3.peak_force", peak, "N/m");
  testing::recordFigure("v3.half_width", half_width_at_peak, "m");
  testing::recordFigure("v3.half_width_hertz", a, "m");
  testing::recordFigure("v3.half_width_error", half_width_at_peak / a - 1.0, "fraction of Hertz");
  testing::recordFigure("v3.p0", p0_at_peak, "Pa");
  testing::recordFigure("v3.p0_hertz", p0, "Pa");
  testing::recordFigure("v3.p0_error", p0_at_peak / p0 - 1.0, "fraction of Hertz");
  testing::recordFigure("v4.restitution", v_end / v0, "rebound / impact speed");
  testing::recordFigure("hertz.balance_error", e_worst, "worst ledger balance error");
  EXPECT_GT(v_end / v0, 0.98);  // V4
  EXPECT_LT(e_worst, 1e-2);     // V5b: runs with contact, < 1 %
  // VERIFICATION.md V3: 5 %.
  EXPECT_NEAR(half_width_at_peak, a, 0.05 * a);
  EXPECT_NEAR(p0_at_peak, p0, 0.05 * p0);
  // impactor.csv's averages over the same window: the force on the impactor balances the block's
  // (half model: half of it), and the half-width about the symmetry axis, from the nodal force
  // magnitudes at their current positions, is the one measured here.
  std::printf("solver's window mean: F' %.4g N/m, half-width %.4g mm\n",
              2 * solver_at_peak.mean_force[1], solver_at_peak.contact_half_width * 1e3);
  testing::recordFigure("v3.solver_half_width", solver_at_peak.contact_half_width, "m");
  testing::recordFigure("v3.solver_half_width_error", solver_at_peak.contact_half_width / a - 1.0,
                        "fraction of Hertz");
  EXPECT_NEAR(2 * solver_at_peak.mean_force[1], peak, 1e-3 * peak);
  EXPECT_NEAR(solver_at_peak.contact_half_width, half_width_at_peak, 0.01 * half_width_at_peak);
  EXPECT_NEAR(solver_at_peak.contact_half_width, a, 0.05 * a);
}

// The contact penalty sets this case's step. With PHYSICS.md's bound (2/h) sqrt(p/rho) it ran
// away at 0.6 x the limit (balance 0.06 at 2.8 us at 0.8 x, at 2.1 us at 0.9 x); the bound with
// the two-way, two-body factor sqrt(6) holds at 0.9 x through the loading, where it failed.
TEST(V7StableTimeStep, ContactControlledStepIsStableAtNineTenthsOfTheLimit) {
  Scene scene = hertzScene("0.08 mm", "5 us");
  scene.solver.time_step_safety = 0.9;
  const auto msh = std::filesystem::temp_directory_path() / "fdem_test_hertz_dt.msh";
  preprocess::meshScene(scene, msh);
  SolverModel model = buildModel(scene, readMesh(msh));
  StableStep limit;
  const SimulationSettings settings = settingsFor(scene, model, &limit);
  ASSERT_LT(limit.dt, limit.elastic_dt) << "the contact bound must control this case";
  Simulation sim(std::move(model), settings);
  double e_worst = 0.0, force_max = 0.0;
  while (sim.time() < settings.end_time) {
    const auto stop = sim.step();
    ASSERT_FALSE(stop.has_value()) << stop->message;
    e_worst = std::max(e_worst, sim.ledger().balanceError());
    force_max = std::max(force_max, std::abs(sim.impactorSample().force[1]));
  }
  std::printf(
      "dt %.4g s = 0.9 x %.4g s (elastic %.4g s); worst balance %.2e; force up to %.3g N/m\n",
      settings.dt, limit.dt, limit.elastic_dt, e_worst, force_max);
  testing::recordFigure("v7.contact.balance_error", e_worst, "worst ledger balance error");
  EXPECT_GT(force_max, 1e4);  // in contact, loading
  EXPECT_LT(e_worst, 1e-3);
}

}  // namespace
}  // namespace fdem::solver
