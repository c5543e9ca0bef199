// V3 and V4 in 3D (VERIFICATION.md): an elastic steel ball striking a glass block, tetrahedra,
// fracture off, undamped; the scene is examples/hertz_sphere_3d.yaml (quarter model) at a test
// size. Hertz for a sphere: delta_max = (15 m v^2 / (16 E* sqrt(R)))^(2/5),
// F_max = 4/3 E* sqrt(R) delta_max^(3/2), t_c = 2.94 delta_max / v, and on the way
// F = 4/3 E* sqrt(R) delta^(3/2); the ball rebounds with nearly all its speed; the ledger
// balances. The example as it is: 10 m/s instead of VERIFICATION.md's 1 m/s (the example's header
// says why), the same laws, a contact radius of 0.70 mm at the peak, 2.8 times the 0.25 mm
// elements, a contact of 29 us.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "../common/figures.hpp"
#include "../common/impact_curve.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/solver/mesh_reader.hpp"
#include "fdem/solver/model3d.hpp"
#include "fdem/solver/run3d.hpp"
#include "fdem/solver/solid3d/tet_simulation.hpp"

namespace fdem::solver {
namespace {

Scene hertzSphereScene() {
  return parseScene(
      InputDocument::load(std::string(FDEM_SOURCE_DIR) + "/examples/hertz_sphere_3d.yaml"));
}

TEST(V3V4Hertz3D, SteelBallOnGlassBlock) {
  const Scene scene = hertzSphereScene();
  const auto msh = std::filesystem::temp_directory_path() / "fdem_test_tet_hertz.msh";
  preprocess::meshScene(scene, msh);
  SceneTetModel scene_model = buildSceneTetModel(scene, readMesh(msh));
  const TetRunPlan plan = planTetRun(scene, scene_model);
  const std::vector<std::int32_t> ball = scene_model.impactor_nodes;
  TetSimulation sim(std::move(scene_model.model), plan.dt, plan.contact);
  const TetModel& m = sim.model();
  // The quarter ball: its mass and mass centre; the whole ball has 4 times its mass and force.
  double ball_mass = 0.0;
  for (std::int32_t k : ball) ball_mass += m.nodes.mass[static_cast<std::size_t>(k)];
  // The ball's mass-weighted mean of a nodal field's z component (x: the mass centre, v: its
  // velocity).
  auto ballMeanZ = [&](const std::vector<double>& field) {
    double s = 0.0;
    for (std::int32_t k : ball)
      s += m.nodes.mass[static_cast<std::size_t>(k)] * field[3 * static_cast<std::size_t>(k) + 2];
    return s / ball_mass;
  };
  auto centreZ = [&] { return ballMeanZ(m.nodes.x); };
  auto velocityZ = [&] { return ballMeanZ(m.nodes.v); };
  const double v0 = -velocityZ();
  const double mass = 4.0 * ball_mass;

  // The penalty contact rings at its own high frequency: the force and the indentation are
  // compared as means over windows of 0.25 us (about 130 steps, short against the contact).
  const double window = 0.25e-6;
  using Sample = fdem::test::ImpactCurve::Sample;
  fdem::test::ImpactCurve impact(window);
  double e_worst = 0.0;
  while (sim.time() < scene.solver.end_time) {
    const double z_before = centreZ();
    const auto stop = sim.step();
    ASSERT_FALSE(stop.has_value()) << stop->message;
    e_worst = std::max(e_worst, sim.ledger().balanceError());
    impact.record(sim.time(), plan.dt, 4.0 * sim.impactorContactForce()[2], z_before, centreZ());
  }
  const std::vector<Sample>& curve = impact.curve;
  const double t_first = impact.t_first, t_last = impact.t_last;
  ASSERT_GT(t_first, 0.0) << "the ball never touched the block";
  ASSERT_LT(t_last, scene.solver.end_time - 1e-6) << "the ball had not left the block";

  // Hertz from the scene's own materials and ball (glass block, steel ball).
  const Material& block = scene.material(scene.geometry.plies.front().material);
  const Material& steel = scene.material(scene.impactor.material);
  auto compliance = [](const Material& x) {
    return (1.0 - x.poisson_ratio * x.poisson_ratio) / x.youngs_modulus;
  };
  const double e_star = 1.0 / (compliance(block) + compliance(steel));
  const double radius = scene.impactor.radius;
  const double stiffness = 4.0 / 3.0 * e_star * std::sqrt(radius);  // F = k delta^(3/2)
  const double delta_max =
      std::pow(15.0 * mass * v0 * v0 / (16.0 * e_star * std::sqrt(radius)), 0.4);
  const double f_max = stiffness * std::pow(delta_max, 1.5);
  const double t_c = 2.94 * delta_max / v0;

  const auto peak =
      std::max_element(curve.begin(), curve.end(),
                       [](const Sample& a, const Sample& b) { return a.force < b.force; });
  double deepest = 0.0;
  for (const Sample& s : curve) deepest = std::max(deepest, s.delta);
  const double contact_time = t_last - t_first;
  const double restitution = velocityZ() / v0;
  // The loading branch against Hertz: the indentation at which the mean force first reaches a
  // half and three quarters of the peak, against Hertz's delta for that force.
  auto deltaError = [&](double fraction) {
    const auto at = std::find_if(curve.begin(), peak + 1, [&](const Sample& s) {
      return s.force >= fraction * peak->force;
    });
    return at->delta / std::pow(at->force / stiffness, 2.0 / 3.0) - 1.0;
  };
  const double delta_error_half = deltaError(0.5), delta_error_three_quarters = deltaError(0.75);
  std::printf(
      "ball %.4g g at %.3g m/s, dt %.4g s (limit %.4g s, elastic %.4g s): F_max %.5g N (Hertz "
      "%.5g), t_c %.4g us (Hertz %.4g), delta_max %.4g um (Hertz %.4g), delta at F_max/2 %+.2f "
      "%%, at 3/4 %+.2f %%, restitution %.4f, worst balance %.2e\n",
      mass * 1e3, v0, plan.dt, plan.limit.dt, plan.limit.elastic_dt, peak->force, f_max,
      contact_time * 1e6, t_c * 1e6, deepest * 1e6, delta_max * 1e6, 100 * delta_error_half,
      100 * delta_error_three_quarters, restitution, e_worst);
  testing::recordFigure("v3_3d.peak_force", peak->force, "N");
  testing::recordFigure("v3_3d.peak_force_hertz", f_max, "N");
  testing::recordFigure("v3_3d.peak_force_error", peak->force / f_max - 1.0, "fraction of Hertz");
  testing::recordFigure("v3_3d.contact_time", contact_time, "s");
  testing::recordFigure("v3_3d.contact_time_hertz", t_c, "s");
  testing::recordFigure("v3_3d.contact_time_error", contact_time / t_c - 1.0, "fraction of Hertz");
  testing::recordFigure("v3_3d.max_indentation_error", deepest / delta_max - 1.0,
                        "fraction of Hertz");
  testing::recordFigure("v3_3d.indentation_error_half", delta_error_half, "fraction of Hertz");
  testing::recordFigure("v3_3d.indentation_error_three_quarters", delta_error_three_quarters,
                        "fraction of Hertz");
  testing::recordFigure("v4_3d.restitution", restitution, "rebound / impact speed");
  testing::recordFigure("v3_3d.balance_error", e_worst, "worst ledger balance error");
  testing::recordFigure("v3_3d.step_limit", plan.limit.dt, "s");
  testing::recordFigure("v3_3d.contact_limit", plan.limit.contact_dt, "s");
  testing::recordFigure("v3_3d.elastic_limit", plan.limit.elastic_dt, "s");
  testing::recordFigure("v3_3d.tetrahedra", static_cast<double>(m.tets.count()), "");
  // VERIFICATION.md V3: 5 %; V4: e >= 0.98; V5b: < 1 %, here far tighter: an undamped elastic
  // impact books its contact work to round-off (5e-8 measured), so 1e-6 catches a booking error.
  EXPECT_NEAR(peak->force, f_max, 0.05 * f_max);
  EXPECT_NEAR(contact_time, t_c, 0.05 * t_c);
  EXPECT_NEAR(deepest, delta_max, 0.05 * delta_max);
  EXPECT_LT(std::abs(delta_error_half), 0.05);
  EXPECT_LT(std::abs(delta_error_three_quarters), 0.05);
  EXPECT_GT(restitution, 0.98);
  EXPECT_LT(e_worst, 1e-6);
}

}  // namespace
}  // namespace fdem::solver
