// V7 for the 3D contact step (VERIFICATION.md): the meshed-body contact bound
// (tetMeshContactOmegaSquared, docs/theory.md "Stable time step") in the time loop. The scene is
// examples/hertz_sphere_3d.yaml (a steel ball on a glass block at 10 m/s, penalty 3 E, fracture
// off): at 0.9 x the new limit the run is stable, its ledger balances to 1e-6 and the Hertz
// numbers of test_tet_hertz hold (5 %); at a clearly larger multiple it runs away. And the
// automatic penalty factor and the steps at 1 E and 3 E of the 3D examples, free-pair bound
// against the meshed-body bound.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "../common/figures.hpp"
#include "../common/impact_curve.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/solver/mesh_reader.hpp"
#include "fdem/solver/model3d.hpp"
#include "fdem/solver/run3d.hpp"
#include "fdem/solver/solid3d/tet_simulation.hpp"
#include "fdem/solver/solid3d/tet_time_step.hpp"

namespace fdem::solver {
namespace {

Scene exampleScene(const std::string& name) {
  return parseScene(
      InputDocument::load(std::string(FDEM_SOURCE_DIR) + "/examples/" + name + ".yaml"));
}

// The scene's model (meshed once per scene and test binary).
SceneTetModel exampleModel(const Scene& scene) {
  const auto msh = std::filesystem::temp_directory_path() /
                   ("fdem_test_tet_contact_step_" + scene.name + ".msh");
  if (!std::filesystem::exists(msh)) preprocess::meshScene(scene, msh);
  return buildSceneTetModel(scene, readMesh(msh));
}

// What planTetRun takes as the tetrahedra that may crack (both sides of every facet that may
// open) and that may touch (those and the surface's, with two contact groups).
struct Candidates {
  std::vector<std::int32_t> may_crack, may_touch;
};
Candidates candidatesOf(const SceneTetModel& m, const TetRunPlan& plan) {
  Candidates c;
  if (m.fractures) {
    const FacetTopology& facets = m.fracture.facets;
    for (std::size_t k = 0; k < facets.count(); ++k) {
      if (m.fracture.facet_material[k] < 0) continue;
      c.may_crack.push_back(facets.element_a[k]);
      c.may_crack.push_back(facets.element_b[k]);
    }
    std::sort(c.may_crack.begin(), c.may_crack.end());
    c.may_crack.erase(std::unique(c.may_crack.begin(), c.may_crack.end()), c.may_crack.end());
  }
  std::set_union(plan.contact.active.begin(), plan.contact.active.end(), c.may_crack.begin(),
                 c.may_crack.end(), std::back_inserter(c.may_touch));
  return c;
}

struct HertzRun {
  bool ran_away = false;
  double time_run = 0.0;  // s, to the end or to where it ran away
  double dt = 0.0, limit = 0.0, free_limit = 0.0;
  double peak_force = 0.0, f_max = 0.0, contact_time = 0.0, t_c = 0.0, deepest = 0.0;
  double delta_max = 0.0, delta_error_half = 0.0, delta_error_three_quarters = 0.0;
  double restitution = 0.0, balance = 0.0;
};

// The example at `factor` x the meshed-body limit to `end_time` (the scene's: 0), analysed as
// test_tet_hertz does. A run whose ledger's balance error passes 1e-2 (or that stops: inverted,
// non-finite) has run away.
HertzRun runHertz(double factor, double end_time = 0.0) {
  const Scene scene = exampleScene("hertz_sphere_3d");
  SceneTetModel scene_model = exampleModel(scene);
  const TetRunPlan plan = planTetRun(scene, scene_model);
  const Candidates c = candidatesOf(scene_model, plan);
  const double elastic_omega = 2.0 / plan.limit.elastic_dt;
  const TetContactBoundOptions options{c.may_crack, scene_model.contact_group, 0.0};
  const TetContactStep limit = tetStableTimeStepWithContact(
      scene_model.model, elastic_omega, c.may_touch, plan.contact.penalty, options);
  // The free pair's bound for every tetrahedron (the four-argument form), which planTetRun no
  // longer takes for bodies that cannot crack.
  const TetContactStep free_pair = tetStableTimeStepWithContact(scene_model.model, elastic_omega,
                                                                c.may_touch, plan.contact.penalty);
  HertzRun out;
  out.limit = limit.dt;
  out.free_limit = free_pair.dt;
  out.dt = factor * limit.dt;
  const std::vector<std::int32_t> ball = scene_model.impactor_nodes;
  TetSimulation sim(std::move(scene_model.model), out.dt, plan.contact);
  const TetModel& m = sim.model();
  double ball_mass = 0.0;
  for (std::int32_t k : ball) ball_mass += m.nodes.mass[static_cast<std::size_t>(k)];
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
  const double window = 0.25e-6;
  using Sample = fdem::test::ImpactCurve::Sample;
  fdem::test::ImpactCurve impact(window);
  const bool whole = !(end_time > 0.0);
  if (whole) end_time = scene.solver.end_time;
  while (sim.time() < end_time) {
    const double z_before = centreZ();
    const auto stop = sim.step();
    out.time_run = sim.time();
    if (stop.has_value() || !(sim.ledger().balanceError() < 1e-2)) {
      out.ran_away = true;
      return out;
    }
    out.balance = std::max(out.balance, sim.ledger().balanceError());
    impact.record(sim.time(), out.dt, 4.0 * sim.impactorContactForce()[2], z_before, centreZ());
  }
  const std::vector<Sample>& curve = impact.curve;
  const double t_first = impact.t_first, t_last = impact.t_last;
  if (!whole) return out;
  EXPECT_GT(t_first, 0.0) << "the ball never touched the block";
  EXPECT_LT(t_last, scene.solver.end_time - 1e-6) << "the ball had not left the block";
  if (curve.empty()) return out;
  const Material& block = scene.material(scene.geometry.plies.front().material);
  const Material& steel = scene.material(scene.impactor.material);
  auto compliance = [](const Material& x) {
    return (1.0 - x.poisson_ratio * x.poisson_ratio) / x.youngs_modulus;
  };
  const double e_star = 1.0 / (compliance(block) + compliance(steel));
  const double radius = scene.impactor.radius;
  const double stiffness = 4.0 / 3.0 * e_star * std::sqrt(radius);
  out.delta_max = std::pow(15.0 * mass * v0 * v0 / (16.0 * e_star * std::sqrt(radius)), 0.4);
  out.f_max = stiffness * std::pow(out.delta_max, 1.5);
  out.t_c = 2.94 * out.delta_max / v0;
  const auto peak =
      std::max_element(curve.begin(), curve.end(),
                       [](const Sample& a, const Sample& b) { return a.force < b.force; });
  out.peak_force = peak->force;
  for (const Sample& s : curve) out.deepest = std::max(out.deepest, s.delta);
  out.contact_time = t_last - t_first;
  out.restitution = velocityZ() / v0;
  auto deltaError = [&](double fraction) {
    const auto at = std::find_if(curve.begin(), peak + 1, [&](const Sample& s) {
      return s.force >= fraction * peak->force;
    });
    return at->delta / std::pow(at->force / stiffness, 2.0 / 3.0) - 1.0;
  };
  out.delta_error_half = deltaError(0.5);
  out.delta_error_three_quarters = deltaError(0.75);
  return out;
}

TEST(V7TetContactStep, HertzStableAtTheMeshBoundRunsAwayAbove) {
  const HertzRun below = runHertz(0.9);
  std::printf(
      "0.9 x the meshed-body limit: dt %.4g s (limit %.4g s, free-pair limit %.4g s, x %.2f): "
      "F_max %.5g N (Hertz %.5g), t_c %.4g us (Hertz %.4g), delta_max %.4g um (Hertz %.4g), "
      "delta at F_max/2 %+.2f %%, at 3/4 %+.2f %%, restitution %.4f, worst balance %.2e\n",
      below.dt, below.limit, below.free_limit, below.limit / below.free_limit, below.peak_force,
      below.f_max, below.contact_time * 1e6, below.t_c * 1e6, below.deepest * 1e6,
      below.delta_max * 1e6, 100 * below.delta_error_half, 100 * below.delta_error_three_quarters,
      below.restitution, below.balance);
  testing::recordFigure("v7_3d.contact_mesh_limit", below.limit, "s");
  testing::recordFigure("v7_3d.contact_mesh_over_free_limit", below.limit / below.free_limit,
                        "meshed-body limit / free-pair limit");
  testing::recordFigure("v7_3d.contact_balance_at_0.9", below.balance, "worst balance error");
  testing::recordFigure("v7_3d.contact_peak_force_error_at_0.9", below.peak_force / below.f_max - 1,
                        "fraction of Hertz");
  ASSERT_FALSE(below.ran_away) << "ran away at " << below.time_run;
  EXPECT_GT(below.limit, 1.5 * below.free_limit);
  EXPECT_LT(below.balance, 1e-5);
  EXPECT_NEAR(below.peak_force, below.f_max, 0.05 * below.f_max);
  EXPECT_NEAR(below.contact_time, below.t_c, 0.05 * below.t_c);
  EXPECT_NEAR(below.deepest, below.delta_max, 0.05 * below.delta_max);
  EXPECT_LT(std::abs(below.delta_error_half), 0.05);
  EXPECT_LT(std::abs(below.delta_error_three_quarters), 0.05);
  EXPECT_GT(below.restitution, 0.98);

  // Into the contact (first touch at 0.2 us, the peak at 15 us): measured (HertzThreshold below)
  // 1.2 and 1.3 x the limit hold to 8 us, 1.4 x runs away at 2.4 us, 1.5 x at 1.9 us, 2 x at
  // 0.8 us: the bound is within 1.3 to 1.4 of the true limit of the run.
  constexpr double kAbove = 1.5;
  const HertzRun above = runHertz(kAbove, 8e-6);
  std::printf("%.2f x the meshed-body limit: %s at %.3g us\n", kAbove,
              above.ran_away ? "ran away" : "stable to the end", above.time_run * 1e6);
  EXPECT_TRUE(above.ran_away);
}

// Where the run starts to run away, for the record (not run by ctest: a minute a factor):
// --gtest_also_run_disabled_tests --gtest_filter=*Threshold*.
TEST(V7TetContactStep, DISABLED_HertzThreshold) {
  for (const double factor : {1.2, 1.3, 1.4, 1.5, 2.0, 3.0}) {
    const HertzRun run = runHertz(factor, 8e-6);
    std::printf("%.2f x the meshed-body limit (dt %.4g s): %s at %.3g us, worst balance %.2e\n",
                factor, run.dt, run.ran_away ? "ran away" : "stable", run.time_run * 1e6,
                run.balance);
  }
}

// The automatic factor and the steps at 1 E and 3 E of the 3D contact examples, before (the
// free-pair bound) and after (the meshed-body bound), as planTetRun would take them.
TEST(V7TetContactStep, ExamplesAutomaticFactorAndSteps) {
  for (const std::string name : {"hertz_sphere_3d", "laminate_3d_ball"}) {
    const Scene scene = exampleScene(name);
    SceneTetModel scene_model = exampleModel(scene);
    const TetRunPlan plan = planTetRun(scene, scene_model);
    const Candidates c = candidatesOf(scene_model, plan);
    const TetModel& model = scene_model.model;
    const double elastic = 2.0 / plan.limit.elastic_dt;
    const double ratio = plan.contact.friction > 0.0 ? plan.contact.tangential_penalty_ratio : 0.0;
    std::vector<double> unit(model.tets.count());
    for (std::size_t e = 0; e < unit.size(); ++e)
      unit[e] = scene_model.law_stiffness[static_cast<std::size_t>(model.tets.material[e])];
    const double auto_free = tetAutomaticContactPenaltyFactor(model, elastic, c.may_touch, unit);
    const TetContactBoundOptions options{c.may_crack, scene_model.contact_group, ratio};
    const double auto_mesh =
        tetAutomaticContactPenaltyFactor(model, elastic, c.may_touch, unit, options);
    std::printf("%s: %zu tetrahedra, %zu may touch, %zu may crack; elements' step %.4g s\n",
                name.c_str(), model.tets.count(), c.may_touch.size(), c.may_crack.size(),
                plan.limit.elastic_dt);
    std::printf("  automatic penalty factor: free-pair %.4g, meshed-body %.4g\n", auto_free,
                auto_mesh);
    EXPECT_GE(auto_mesh, auto_free);
    for (const double factor : {1.0, 3.0}) {
      std::vector<double> p = unit;
      for (double& v : p) v *= factor;
      const TetContactStep before = tetStableTimeStepWithContact(model, elastic, c.may_touch, p);
      const TetContactStep after =
          tetStableTimeStepWithContact(model, elastic, c.may_touch, p, options);
      std::printf(
          "  penalty %.0f E: step %.4g s (contact %.4g s) free-pair, %.4g s (contact %.4g s) "
          "meshed-body, x %.2f; controlling tetrahedron %lld\n",
          factor, before.dt, before.contact_dt, after.dt, after.contact_dt, after.dt / before.dt,
          static_cast<long long>(after.controlling_tet));
      testing::recordFigure("v7_3d." + name + ".step_" + std::to_string(int(factor)) + "E",
                            after.dt, "s");
      EXPECT_GE(after.dt, before.dt * (1.0 - 1e-12));
    }
  }
}

}  // namespace
}  // namespace fdem::solver
