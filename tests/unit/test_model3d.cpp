// The 3D model from a scene and its mesh: masses against the plies' and the ball's volumes,
// supports and symmetry planes held where the mesher put their groups, the impactor's velocity,
// the contact surface, a rigid impactor's laws and body; another scene's or a 2D mesh refused by
// name; the model runs in the 3D time loop with its ledger balanced.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "../common/scene_mesh.hpp"
#include "fdem/common/error.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/solver/model3d.hpp"
#include "fdem/solver/solid3d/tet_simulation.hpp"
#include "fdem/solver/solid3d/tet_time_step.hpp"

namespace fdem::solver {
namespace {

// A quarter plate 20 x 20 mm of 2 / 1 / 2 mm, a 2 mm steel ball 0.1 mm above it at 10 m/s.
const char* kQuarter = R"(name: model3d
geometry:
  dimension: 3d
  span: 20 mm
  width: 20 mm
  symmetry: quarter
  plies:
    - {name: outer, material: glass, thickness: 2 mm}
    - {name: interlayer, material: pvb, thickness: 1 mm}
    - {name: inner, material: glass, thickness: 2 mm}
  supports:
    - {name: ring, type: simple, positions: [8 mm]}
impactor: {shape: sphere, radius: 2 mm, material: steel, gap: 0.1 mm, velocity: 10 m/s, impact_point: [0, 0]}
mesh:
  element_size: 2 mm
  impact_zone: {radius: 2 mm, element_size: 0.6 mm, transition: 4 mm}
  min_elements_through_ply: 2
  checks: {downgrade: [cohesive_zone], min_angle_warning: 5 deg, min_angle_error: 1 deg, aspect_ratio_warning: 10}
)";

using Meshed = fdem::testing::MeshedScene;

const Meshed& quarter() {
  static const Meshed m = fdem::testing::meshAndRead(
      fdem::testing::sceneWithReferenceMaterials(kQuarter, "quarter.yaml"));
  return m;
}

TEST(SceneTetModel, MassesAreThePliesAndTheBall) {
  const Meshed& m = quarter();
  const SceneTetModel s = buildSceneTetModel(m.scene, m.mesh);
  double laminate = 0.0, ball = 0.0;
  for (std::size_t n = 0; n < s.model.nodes.count(); ++n)
    (s.model.nodes.body[n] == s.impactor_body ? ball : laminate) += s.model.nodes.mass[n];
  // The quarter plate is a box: its volume is exact. The ball's mass is steel's density times its
  // tetrahedra's volume, which, its facets inscribed in the sphere, is a little under the quarter
  // sphere's (this coarse ball has 38 nodes: 10 % under).
  const double area = 0.010 * 0.010;
  EXPECT_NEAR(laminate, area * (2 * 0.002 * 2500.0 + 0.001 * 1100.0), 1e-12);
  double ball_volume = 0.0;
  for (std::size_t e = 0; e < s.model.tets.count(); ++e)
    if (s.model.tets.body[e] == s.impactor_body) ball_volume += s.model.tets.volume0[e];
  EXPECT_NEAR(ball, 7850.0 * ball_volume, 1e-12 * ball);
  const double quarter_sphere = 4.0 / 3.0 * std::numbers::pi * std::pow(0.002, 3) / 4.0;
  EXPECT_LT(ball_volume, quarter_sphere);
  EXPECT_GT(ball_volume, 0.85 * quarter_sphere);
  EXPECT_EQ(s.material_names.size(), 3u);
}

TEST(SceneTetModel, SupportsAndSymmetryPlanesHoldTheirDofs) {
  const Meshed& m = quarter();
  const SceneTetModel s = buildSceneTetModel(m.scene, m.mesh);
  const NodeState& n = s.model.nodes;
  std::size_t on_x = 0, on_y = 0, supported = 0;
  for (std::size_t i = 0; i < n.count(); ++i) {
    const double* x = &n.x0[3 * i];
    if (std::abs(x[0]) < 1e-9) {
      ++on_x;
      EXPECT_TRUE(n.fixed[3 * i]) << "node " << i << " on the x symmetry plane";
    }
    if (std::abs(x[1]) < 1e-9) {
      ++on_y;
      EXPECT_TRUE(n.fixed[3 * i + 1]) << "node " << i << " on the y symmetry plane";
    }
    if (n.fixed[3 * i + 2]) {
      // Held vertically: on the bottom face, on the support's square of half-side 8 mm.
      ++supported;
      EXPECT_NEAR(x[2], 0.0, 1e-9);
      EXPECT_NEAR(std::max(std::abs(x[0]), std::abs(x[1])), 0.008, 1e-9);
    }
    for (int d = 0; d < 3; ++d)
      EXPECT_EQ(n.fixed_velocity[3 * i + static_cast<std::size_t>(d)], 0.0);
  }
  EXPECT_GT(on_x, 10u);
  EXPECT_GT(on_y, 10u);
  EXPECT_GT(supported, 3u);
}

TEST(SceneTetModel, ImpactorMovesDownAndContactStartsOnTheSurfaces) {
  const Meshed& m = quarter();
  const SceneTetModel s = buildSceneTetModel(m.scene, m.mesh);
  ASSERT_GE(s.impactor_body, 0);
  ASSERT_FALSE(s.impactor_nodes.empty());
  const NodeState& n = s.model.nodes;
  for (std::int32_t k : s.impactor_nodes) {
    const auto i = static_cast<std::size_t>(k);
    EXPECT_EQ(n.v[3 * i + 2], n.fixed[3 * i + 2] ? 0.0 : -10.0);
    EXPECT_EQ(n.v[3 * i], 0.0);
  }
  for (std::size_t i = 0; i < n.count(); ++i) {
    if (n.body[i] != s.impactor_body) {
      EXPECT_EQ(n.v[3 * i + 2], 0.0);
    }
  }
  // Both bodies have surface tetrahedra, and not every tetrahedron is one.
  std::size_t ball_surface = 0;
  for (std::int32_t e : s.surface_tets)
    ball_surface += s.contact_group[static_cast<std::size_t>(e)] == 1 ? 1 : 0;
  EXPECT_GT(ball_surface, 0u);
  EXPECT_GT(s.surface_tets.size(), ball_surface);
  EXPECT_LT(s.surface_tets.size(), s.model.tets.count());
}

TEST(SceneTetModel, RunsInTheTimeLoopWithItsLedgerBalanced) {
  // No contact yet: the ball flies on at 10 m/s, the plate stays at rest.
  const Meshed& m = quarter();
  SceneTetModel s = buildSceneTetModel(m.scene, m.mesh);
  const double dt = 0.5 * tetStableTimeStep(s.model).dt;
  const std::int32_t probe = s.impactor_nodes.front();
  const double z0 = s.model.nodes.x[3 * static_cast<std::size_t>(probe) + 2];
  TetSimulation sim(std::move(s.model), dt);
  for (int k = 0; k < 200; ++k) ASSERT_FALSE(sim.step().has_value());
  const double z = sim.model().nodes.x[3 * static_cast<std::size_t>(probe) + 2];
  EXPECT_NEAR((z0 - z) / (200 * dt), 10.0, 1e-9);
  EXPECT_LT(sim.ledger().balanceError(), 1e-9);
  double plate_speed = 0.0;
  for (std::size_t i = 0; i < sim.model().nodes.count(); ++i)
    if (sim.model().nodes.body[i] != s.impactor_body)
      plate_speed = std::max(plate_speed, std::abs(sim.model().nodes.v[3 * i + 2]));
  // Round-off only: the reference configuration's F is the identity to a few ulps.
  EXPECT_LT(plate_speed, 1e-6);
}

TEST(SceneTetModel, RefusesAnotherScenesMeshByName) {
  const Meshed& m = quarter();
  std::string other = kQuarter;
  other.replace(other.find("name: inner"), 11, "name: lower");
  const Scene scene = fdem::testing::sceneWithReferenceMaterials(other, "other.yaml");
  try {
    buildSceneTetModel(scene, m.mesh);
    FAIL() << "a mesh of other plies was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ply 2 is 'inner'"), std::string::npos) << e.what();
  }
}

// A rigid impactor, by `impactor.rigid` or by a rigid material: the ball's tetrahedra on rigid
// copies of steel's law (its masses kept), its nodes the rigid body's; held on both symmetry
// planes, the quarter ball only translates along z, at its speed.
TEST(SceneTetModel, BuildsARigidImpactorByKeyOrByMaterial) {
  std::string text = kQuarter;
  text.replace(text.find("material: steel, gap"), 20, "material: steel, rigid: true, gap");
  const Meshed& m = quarter();
  Scene by_key = fdem::testing::sceneWithReferenceMaterials(text, "r.yaml");
  Scene by_material = m.scene;
  by_material.materials.at(by_material.impactor.material).model = MaterialModel::Rigid;
  const SceneTetModel deformable = buildSceneTetModel(m.scene, m.mesh);
  for (const Scene* scene : {&by_key, &by_material}) {
    SceneTetModel s = buildSceneTetModel(*scene, m.mesh);
    ASSERT_TRUE(s.impactor_rigid);
    EXPECT_EQ(s.model.rigid_nodes, s.impactor_nodes);
    EXPECT_EQ(s.material_names.size(), s.model.laws.size());
    EXPECT_EQ(s.law_stiffness.size(), s.model.laws.size());
    for (std::size_t e = 0; e < s.model.tets.count(); ++e) {
      const auto law = static_cast<std::size_t>(s.model.tets.material[e]);
      EXPECT_EQ(s.model.laws[law].kind == LawKind::Rigid, s.model.tets.body[e] == s.impactor_body);
      if (s.model.tets.body[e] == s.impactor_body) {
        EXPECT_EQ(s.material_names[law], "steel");
      }
    }
    EXPECT_EQ(s.model.nodes.mass, deformable.model.nodes.mass);
    const TetSimulation sim(std::move(s.model), 1e-9);
    // The nodes' mean velocity, to round-off; the held directions' exactly.
    EXPECT_EQ(sim.rigidBody().velocity()[0], 0.0);
    EXPECT_EQ(sim.rigidBody().velocity()[1], 0.0);
    EXPECT_NEAR(sim.rigidBody().velocity()[2], -10.0, 1e-12);
    EXPECT_EQ(sim.rigidBody().angularMomentum(), (std::array<double, 3>{}));
  }
}

}  // namespace
}  // namespace fdem::solver
