// Selective mass scaling in 3D (solver.mass_scaling, docs/theory.md "Mass scaling"): a tetrahedron
// whose own step alone is below the target gets exactly the density that puts it there, measured
// by power iteration on the force kernel; the others and every stiffness are untouched; the node
// masses are the scaled densities' lumping (mass conserved as scaled); a scene's plan keeps its
// contact penalty, reaches the target for the elements and the contact, and refuses a target
// that would add more than max_added_mass.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "../common/scene_mesh.hpp"
#include "fdem/common/error.hpp"
#include "fdem/common/params.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/solver/model3d.hpp"
#include "fdem/solver/run3d.hpp"
#include "fdem/solver/solid3d/tet_model.hpp"
#include "fdem/solver/solid3d/tet_time_step.hpp"

namespace fdem::solver {
namespace {

// One distorted glass tetrahedron, free.
TetModel loneTet() {
  const std::vector<double> x0 = {0.0,    0.0,    0.0,    1.1e-3,  0.1e-3, -0.2e-3,
                                  0.2e-3, 0.9e-3, 0.1e-3, 0.15e-3, 0.3e-3, 1.2e-3};
  const std::vector<std::int32_t> nodes = {0, 1, 2, 3}, material = {0};
  return buildTetModel(x0, nodes, material, {neoHookeanLaw3(70e9, 0.22, 2500.0)}, {}, {},
                       TetFormulation::Linear);
}

double totalMass(const TetModel& m) {
  return std::accumulate(m.nodes.mass.begin(), m.nodes.mass.end(), 0.0);
}

TEST(TetMassScaling, ALoneTetrahedronIsBroughtExactlyToTheTarget) {
  TetModel model = loneTet();
  const std::vector<std::int32_t> all = {0};
  const double omega = std::sqrt(freeLoneTetOmegaSquared(model, all));
  const double measured_before = tetMaxFrequencyByPowerIteration(model, 400);
  ASSERT_NEAR(measured_before / omega, 1.0, 1e-3);
  const double mass_before = totalMass(model);

  // A target above its omega: nothing to do.
  const TetMassScaling none = scaleTetMasses(model, all, 1.5 * omega, {});
  EXPECT_EQ(none.scaled, 0u);
  EXPECT_EQ(none.added_mass, 0.0);
  EXPECT_TRUE(model.tets.mass_scale.empty());

  // Half its omega: four times the mass, and the kernel's own omega is the target.
  const TetMassScaling done = scaleTetMasses(model, all, 0.5 * omega, {});
  EXPECT_EQ(done.scaled, 1u);
  EXPECT_NEAR(done.largest_factor, 4.0, 1e-12);
  EXPECT_EQ(done.most_scaled, 0);
  EXPECT_NEAR(done.listed_mass, mass_before, 1e-12 * mass_before);
  EXPECT_NEAR(done.added_mass, 3.0 * mass_before, 1e-12 * mass_before);
  EXPECT_NEAR(totalMass(model), 4.0 * mass_before, 1e-12 * mass_before);
  EXPECT_NEAR(std::sqrt(freeLoneTetOmegaSquared(model, all)) / (0.5 * omega), 1.0, 1e-12);
  EXPECT_NEAR(tetMaxFrequencyByPowerIteration(model, 400) / (0.5 * omega), 1.0, 1e-3);

  // Another entry (a contact term) above the lone one sets the factor.
  TetModel other = loneTet();
  const std::vector<double> contact = {9.0 * omega * omega};
  const TetMassScaling by_contact = scaleTetMasses(other, all, omega, contact);
  EXPECT_NEAR(by_contact.largest_factor, 9.0, 1e-12);
  EXPECT_THROW(scaleTetMasses(other, all, 0.0, {}), std::invalid_argument);
  EXPECT_THROW(scaleTetMasses(other, all, omega, std::vector<double>{1.0, 2.0}),
               std::invalid_argument);
}

TEST(TetMassScaling, OnlyTheListedStiffTetrahedraGainMass) {
  // A block of well and badly shaped tetrahedra: the target between the best and the worst lone
  // omega scales some, not all; unlisted ones never; each scaled one lands on the target.
  const TetMesh mesh = structuredBoxMesh({3, 3, 2}, {0.003, 0.003, 0.002}, 0.3, 5);
  const std::vector<std::int32_t> material(mesh.tets.size() / 4, 0);
  TetModel model = buildTetModel(mesh.x0, mesh.tets, material, {neoHookeanLaw3(70e9, 0.22, 2500.0)},
                                 {}, {}, TetFormulation::Linear);
  const std::size_t n = model.tets.count();
  std::vector<double> lone(n);
  for (std::size_t e = 0; e < n; ++e) {
    const std::int32_t one[1] = {static_cast<std::int32_t>(e)};
    lone[e] = std::sqrt(freeLoneTetOmegaSquared(model, one));
  }
  std::vector<double> sorted = lone;
  std::sort(sorted.begin(), sorted.end());
  // Between two tetrahedra's own (none on it, where rounding would decide).
  const double target = 0.5 * (sorted[n / 2] + sorted[n / 2 + 1]);
  ASSERT_LT(sorted[n / 2], target);
  ASSERT_LT(target, sorted[n / 2 + 1]);
  std::vector<std::int32_t> listed;  // every other tetrahedron
  for (std::size_t e = 0; e < n; e += 2) listed.push_back(static_cast<std::int32_t>(e));
  const double mass_before = totalMass(model);
  std::vector<double> element_mass(n);
  for (std::size_t e = 0; e < n; ++e) element_mass[e] = 2500.0 * model.tets.volume0[e];

  const TetMassScaling done = scaleTetMasses(model, listed, target, {});
  std::size_t expected = 0;
  double added = 0.0;
  for (std::size_t e = 0; e < n; ++e) {
    const bool is_listed = e % 2 == 0;
    const bool above = lone[e] > target;
    const double factor = model.tets.mass_scale[e];
    if (is_listed && above) {
      ++expected;
      added += element_mass[e] * (factor - 1.0);
      const std::int32_t one[1] = {static_cast<std::int32_t>(e)};
      EXPECT_NEAR(std::sqrt(freeLoneTetOmegaSquared(model, one)) / target, 1.0, 1e-12) << e;
    } else {
      EXPECT_EQ(factor, 1.0) << e;
    }
  }
  ASSERT_GT(expected, 0u);
  ASSERT_LT(expected, listed.size());
  EXPECT_EQ(done.scaled, expected);
  EXPECT_NEAR(done.added_mass, added, 1e-12 * mass_before);
  EXPECT_NEAR(totalMass(model), mass_before + added, 1e-12 * mass_before);
}

// The laminate_3d_ball example at a tiny size (12 mm pane, 1 mm at the impact): every ply may
// crack, so every laminate tetrahedron is listed.
Scene smallBallScene() {
  std::string yaml =
      fdem::testing::readText(std::string(FDEM_SOURCE_DIR) + "/examples/laminate_3d_ball.yaml");
  auto replace = [&yaml](const std::string& from, const std::string& to) {
    const std::size_t at = yaml.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    yaml.replace(at, from.size(), to);
  };
  replace("span: 60 mm", "span: 12 mm");
  replace("width: 60 mm", "width: 12 mm");
  replace("positions: [25 mm, 25 mm]", "positions: [5 mm, 5 mm]");
  replace("element_size: 4 mm", "element_size: 2 mm");
  replace("element_size: 0.5 mm, transition: 15 mm", "element_size: 1 mm, transition: 3 mm");
  return parseScene(InputDocument::fromString(yaml, "laminate_3d_ball_small.yaml"));
}

using fdem::testing::meshAndBuildTetModel;

TEST(TetMassScaling, APlanReachesTheTargetKeepsThePenaltyAndRefusesTooMuchMass) {
  Scene scene = smallBallScene();
  SceneTetModel plain = meshAndBuildTetModel(scene);
  const double mass_plain = totalMass(plain.model);
  const TetRunPlan unscaled = planTetRun(scene, plain);
  ASSERT_FALSE(unscaled.limit.contact_dt > 1e3 * unscaled.limit.elastic_dt);

  // 1.3 x the unscaled elements' limit: the elements and the contact both reach it, with the
  // same penalty factor; what was added is what the masses show.
  const double target = 1.3 * unscaled.limit.elastic_dt;
  scene.solver.mass_scaling.element_step = target;
  scene.solver.mass_scaling.max_added_mass = 0.05;
  SceneTetModel scaled = meshAndBuildTetModel(scene);
  const TetRunPlan plan = planTetRun(scene, scaled);
  EXPECT_GT(plan.mass_scaling.scaled, 0u);
  EXPECT_EQ(plan.penalty_factor, unscaled.penalty_factor);
  EXPECT_GE(plan.limit.elastic_dt, target * (1.0 - 1e-9));
  EXPECT_GE(plan.limit.contact_dt, target * (1.0 - 1e-9));
  EXPECT_GT(plan.dt, 1.2 * unscaled.dt);
  EXPECT_NEAR(totalMass(scaled.model), mass_plain + plan.mass_scaling.added_mass,
              1e-12 * mass_plain);
  const double fraction = plan.mass_scaling.added_mass / plan.mass_scaling.listed_mass;
  EXPECT_GT(fraction, 0.0);
  EXPECT_LT(fraction, 0.05);

  // A max_added_mass below what the target needs: refused, naming the key.
  scene.solver.mass_scaling.max_added_mass = 0.5 * fraction;
  SceneTetModel refused = meshAndBuildTetModel(scene);
  try {
    planTetRun(scene, refused);
    FAIL() << "a mass scaling above max_added_mass was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("solver.mass_scaling.element_step"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("max_added_mass"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fdem::solver
