// V3 in 3D with a rigid ball (issue 16: "rigid sphere impactor"): the steel ball of
// examples/hertz_sphere_3d.yaml with impactor.rigid: true, on the glass block, fracture off. Hertz
// with the ball rigid: E* = E / (1 - nu^2) of the glass alone, delta_max = (15 m v^2 / (16 E*
// sqrt(R)))^(2/5), F_max = 4/3 E* sqrt(R) delta_max^(3/2), t_c = 2.94 delta_max / v; the ball
// rebounds with nearly all its speed; the ledger balances. At the example's 10 m/s, as
// test_tet_hertz.cpp (the example's header says why not VERIFICATION.md's 1 m/s): the contact
// radius at the peak is 0.66 mm, 2.6 times the 0.25 mm elements. The scene model is checked on
// the way: the ball's tetrahedra rigid, its nodes the rigid body's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "../common/impact_curve.hpp"
#include "fdem/common/mesh_estimate.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/solver/mesh_reader.hpp"
#include "fdem/solver/model3d.hpp"
#include "fdem/solver/run3d.hpp"
#include "fdem/solver/solid3d/tet_simulation.hpp"
#include "fdem/workflows/run_cost.hpp"

namespace fdem::solver {
namespace {

TEST(V3Hertz3DRigidBall, RigidSteelBallOnGlassBlock) {
  Scene scene = parseScene(
      InputDocument::load(std::string(FDEM_SOURCE_DIR) + "/examples/hertz_sphere_3d.yaml"));
  scene.impactor.rigid = true;
  const auto msh = std::filesystem::temp_directory_path() / "fdem_test_tet_hertz_rigid.msh";
  preprocess::meshScene(scene, msh);
  const MeshModel mesh = readMesh(msh);
  {
    // A rigid material makes the same rigid ball as the key.
    Scene by_material = scene;
    by_material.impactor.rigid = false;
    by_material.materials.at(scene.impactor.material).model = MaterialModel::Rigid;
    const SceneTetModel rigid = buildSceneTetModel(by_material, mesh);
    EXPECT_TRUE(rigid.impactor_rigid);
    EXPECT_EQ(rigid.model.rigid_nodes, rigid.impactor_nodes);
  }
  SceneTetModel scene_model = buildSceneTetModel(scene, mesh);

  // The model: the ball rigid, the block not; the step's bounds without the ball's elements.
  ASSERT_TRUE(scene_model.impactor_rigid);
  EXPECT_EQ(scene_model.model.rigid_nodes, scene_model.impactor_nodes);
  std::size_t ball_tets = 0;
  for (std::size_t e = 0; e < scene_model.model.tets.count(); ++e) {
    const LawKind kind =
        scene_model.model.laws[static_cast<std::size_t>(scene_model.model.tets.material[e])].kind;
    const bool on_ball = scene_model.model.tets.body[e] == scene_model.impactor_body;
    EXPECT_EQ(kind == LawKind::Rigid, on_ball) << "tetrahedron " << e;
    ball_tets += on_ball;
  }
  ASSERT_GT(ball_tets, 0u);
  EXPECT_EQ(scene_model.material_names.size(), scene_model.model.laws.size());
  const TetRunPlan plan = planTetRun(scene, scene_model);
  // fdem check's estimate of the scene: its step within test_run_cost.cpp's 15 % of the solver's
  // and longer than with the ball deformable; every tetrahedron meshed and written, but only the
  // block's stepped.
  {
    Scene deformable = scene;
    deformable.impactor.rigid = false;
    const workflows::RunCost rigid_cost = workflows::estimateRunCost(scene);
    const workflows::RunCost deformable_cost = workflows::estimateRunCost(deformable);
    const ElementCountEstimate parts = estimateMeshedElements(scene);
    std::printf("fdem check: dt %.4g s (solver %.4g s; %.4g s with the ball deformable)\n",
                rigid_cost.dt, plan.dt, deformable_cost.dt);
    EXPECT_NEAR(rigid_cost.dt / plan.dt, 1.0, 0.15);
    EXPECT_GT(rigid_cost.dt, deformable_cost.dt);
    EXPECT_EQ(rigid_cost.elements, deformable_cost.elements);
    EXPECT_NEAR((rigid_cost.wall_seconds_high / rigid_cost.steps) /
                    (deformable_cost.wall_seconds_high / deformable_cost.steps),
                parts.laminate / parts.total(), 1e-12);
  }
  const std::vector<std::int32_t> ball = scene_model.impactor_nodes;
  TetSimulation sim(std::move(scene_model.model), plan.dt, plan.contact);
  const TetModel& m = sim.model();
  const double v0 = -sim.rigidBody().velocity()[2];
  const double mass = 4.0 * sim.rigidBody().mass();  // the quarter ball's, times 4
  auto centreZ = [&] {
    double s = 0.0;
    for (std::int32_t k : ball)
      s += m.nodes.mass[static_cast<std::size_t>(k)] *
           m.nodes.x[3 * static_cast<std::size_t>(k) + 2];
    return s / sim.rigidBody().mass();
  };

  // Means over windows of 0.25 us, as test_tet_hertz.cpp (the penalty rings at its own
  // frequency).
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

  const Material& block = scene.material(scene.geometry.plies.front().material);
  const double e_star = block.youngs_modulus / (1.0 - block.poisson_ratio * block.poisson_ratio);
  const double radius = scene.impactor.radius;
  const double stiffness = 4.0 / 3.0 * e_star * std::sqrt(radius);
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
  const double restitution = sim.rigidBody().velocity()[2] / v0;
  std::printf(
      "rigid ball %.4g g at %.3g m/s (%zu rigid tetrahedra of %zu), dt %.4g s (limit %.4g s: "
      "elastic %.4g s, contact %.4g s): F_max %.5g N (Hertz %.5g, %+.2f %%), t_c %.4g us (Hertz "
      "%.4g, %+.2f %%), delta_max %.4g um (Hertz %.4g, %+.2f %%), restitution %.4f, worst "
      "balance %.2e\n",
      mass * 1e3, v0, ball_tets, m.tets.count(), plan.dt, plan.limit.dt, plan.limit.elastic_dt,
      plan.limit.contact_dt, peak->force, f_max, 100 * (peak->force / f_max - 1),
      contact_time * 1e6, t_c * 1e6, 100 * (contact_time / t_c - 1), deepest * 1e6, delta_max * 1e6,
      100 * (deepest / delta_max - 1), restitution, e_worst);
  // VERIFICATION.md V3: 5 %; V4: e >= 0.98; the ledger as the deformable ball's (1e-6: an
  // undamped elastic impact books its work to round-off, so this catches a booking error of the
  // rigid body's).
  EXPECT_NEAR(peak->force, f_max, 0.05 * f_max);
  EXPECT_NEAR(contact_time, t_c, 0.05 * t_c);
  EXPECT_NEAR(deepest, delta_max, 0.05 * delta_max);
  EXPECT_GT(restitution, 0.98);
  EXPECT_LT(e_worst, 1e-6);
}

}  // namespace
}  // namespace fdem::solver
