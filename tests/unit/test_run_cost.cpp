// fdem check's run-cost estimate against what the mesher and the solver then give, and its
// refusals and warnings (issue 15: a check that says what a run will cost).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <string>

#include "../common/scene_mesh.hpp"
#include "fdem/common/error.hpp"
#include "fdem/common/mesh_estimate.hpp"
#include "fdem/common/params.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/model3d.hpp"
#include "fdem/solver/run3d.hpp"
#include "fdem/solver/simulation.hpp"
#include "fdem/workflows/run_cost.hpp"

namespace fdem {
namespace {

struct Actual {
  double elements = 0.0;
  double dt = 0.0;
};

Actual meshAndStep(const Scene& scene) {
  const solver::MeshModel mesh = fdem::testing::meshAndRead(scene).mesh;
  Actual a;
  if (scene.geometry.dimension == SpatialDimension::Three) {
    solver::SceneTetModel model = solver::buildSceneTetModel(scene, mesh);
    a.elements = static_cast<double>(model.model.tets.count());
    a.dt = solver::planTetRun(scene, model).dt;
    return a;
  }
  const solver::SolverModel model = solver::buildModel(scene, mesh);
  a.elements = static_cast<double>(model.elements.count());
  a.dt = solver::settingsFor(scene, model).dt;
  return a;
}

std::string source(const std::string& relative) {
  return std::string(FDEM_SOURCE_DIR) + "/" + relative;
}

// One 10 mm glass ply, 100 mm span, no impactor: the size field's integral in closed form.
std::string plate(const std::string& mesh) {
  return R"(name: plate
geometry:
  dimension: 2d
  span: 100 mm
  plies: [{name: glass, material: glass, thickness: 10 mm, min_elements: 1}]
  supports: [{name: line, type: simple, positions: [45 mm]}]
mesh:
)" + mesh +
         R"(
  fracture: []
materials:
  glass: {E: 70 GPa, nu: 0.22, density: 2500 kg/m3}
)";
}

constexpr double kTriangle = 0.4330127;  // area of the regular triangle of side 1
constexpr double kGmsh2D = 1.12;         // mesh_estimate.cpp's calibration

TEST(MeshEstimate, UniformSizeIsAreaOverTriangle) {
  const Scene s = parseScene(InputDocument::fromString(plate("  element_size: 2 mm"), "p.yaml"));
  const ElementCountEstimate e = estimateMeshedElements(s);
  const double expected = kGmsh2D * 100e-3 * 10e-3 / (kTriangle * 2e-3 * 2e-3);
  EXPECT_NEAR(e.total(), expected, 1e-6 * expected);
  EXPECT_NEAR(e.at_global_size, expected, 1e-6 * expected);
  EXPECT_EQ(e.impactor, 0.0);
}

// A band of 0.1 mm over |x| < 5 mm, growing linearly to 2 mm over 20 mm on each side: per unit
// thickness 2 r / (k hz^2) + 2 T / (k (hg - hz)) (1 / hz - 1 / hg) + (span - 2 (r + T)) / (k hg^2).
TEST(MeshEstimate, ImpactZoneWithItsTransition) {
  const Scene s = parseScene(InputDocument::fromString(
      plate("  element_size: 2 mm\n  impact_zone: {radius: 5 mm, element_size: 0.1 mm, "
            "transition: 20 mm}"),
      "p.yaml"));
  const ElementCountEstimate e = estimateMeshedElements(s);
  const double r = 5e-3, T = 20e-3, hz = 0.1e-3, hg = 2e-3, t = 10e-3, span = 100e-3;
  const double zone = 2 * r / (kTriangle * hz * hz);
  const double transition = 2 * T / (kTriangle * (hg - hz)) * (1 / hz - 1 / hg);
  const double outside = (span - 2 * (r + T)) / (kTriangle * hg * hg);
  const double expected = kGmsh2D * t * (zone + transition + outside);
  std::printf("zone + transition + outside: %.0f (closed form %.0f)\n", e.total(), expected);
  EXPECT_NEAR(e.total(), expected, 0.01 * expected);
  // The zone's own band and its transition count as the zone's.
  EXPECT_NEAR(e.in_impact_zone, kGmsh2D * t * (zone + transition), 0.01 * expected);
}

// A hostile scene (a nanometre zone in a 100 m plate) is estimated in bounded time.
TEST(MeshEstimate, HostileSizesEndQuickly) {
  // Built past the reader, which refuses it for its element count: the estimate is what refuses.
  Scene s = parseScene(InputDocument::fromString(
      plate("  element_size: 2 mm\n  impact_zone: {radius: 1 mm, element_size: 0.1 mm}"),
      "p.yaml"));
  s.geometry.span = 100.0;
  s.mesh.element_size = 1.0;
  s.mesh.impact_zone->element_size = 1e-9;
  s.mesh.impact_zone->transition = 10.0;
  const auto start = std::chrono::steady_clock::now();
  const ElementCountEstimate e = estimateMeshedElements(s);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GT(e.total(), 1e12);
  EXPECT_LT(seconds, 5.0);
}

class EstimateAgainstMesh : public ::testing::TestWithParam<const char*> {};

// The step within 15 % of the solver's and the element count within 15 % of the mesher's (10 % in
// 3D), on the examples' graded meshes (an impact zone with a transition, a zone around the contact
// point, a plain laminate, and the four 3D examples): enough to tell a minute from an hour, which
// is what the table is for.
TEST_P(EstimateAgainstMesh, StepAndElementsAreCloseToTheMeshedRun) {
  const Scene scene = loadScene(source(GetParam()));
  const workflows::RunCost cost = workflows::estimateRunCost(scene);
  const Actual actual = meshAndStep(scene);
  const ElementCountEstimate parts = estimateMeshedElements(scene);
  std::printf("%s: estimated %.0f in the laminate (%.0f in the impact zone; by ply", GetParam(),
              parts.laminate, parts.in_impact_zone);
  for (double in_ply : parts.in_ply) std::printf(" %.0f", in_ply);
  std::printf("), %.0f in the impactor\n", parts.impactor);
  std::printf("%s: elements %.0f estimated / %.0f meshed (%.3f), dt %.4g / %.4g ns (%.3f)\n",
              GetParam(), cost.elements, actual.elements, cost.elements / actual.elements,
              cost.dt * 1e9, actual.dt * 1e9, cost.dt / actual.dt);
  EXPECT_NEAR(cost.dt / actual.dt, 1.0, 0.15);
  // Tetrahedra: 1.006 (hertz_sphere_3d: a ball and a zone around the point), 1.031
  // (laminate_3d_plate: a cylinder through a plate), 1.021 (laminate_3d_ball) and 0.944
  // (circular_pane_3d), with the glass graded from the finer interlayer's size next to it and the
  // impactor's own calibration (mesh_estimate.cpp). Without the grading and with one calibration
  // they were 1.17, 0.91, 0.81 and 0.865, within the 20 % this list then allowed.
  const bool three_d = scene.geometry.dimension == SpatialDimension::Three;
  EXPECT_NEAR(cost.elements / actual.elements, 1.0, three_d ? 0.1 : 0.15);
  EXPECT_NEAR(cost.steps, std::ceil(scene.solver.end_time / cost.dt), 1.0);
  EXPECT_GT(cost.wall_seconds_high, 0.0);
  EXPECT_GE(cost.wall_seconds_high, cost.wall_seconds_low);
}

INSTANTIATE_TEST_SUITE_P(
    Examples, EstimateAgainstMesh,
    ::testing::Values("examples/laminate_2d_ball.yaml", "examples/hertz_cylinder_2d.yaml",
                      "tests/data/small_2d.yaml", "examples/hertz_sphere_3d.yaml",
                      "examples/laminate_3d_plate.yaml", "examples/laminate_3d_ball.yaml",
                      "examples/circular_pane_3d.yaml"));

// What the solver refuses exactly, the check refuses on its estimate when it is certain.
TEST(RunCost, RefusesWhatWouldNeverFinish) {
  const struct {
    const char* file;
    const char* key;
  } cases[] = {{"tests/data/guards/contact_penalty_huge.yaml", "solver.contact.penalty_factor"},
               {"tests/data/guards/modulus_huge.yaml", "materials.glass"},
               {"tests/data/guards/time_step_tiny.yaml", "solver.time_step"},
               {"tests/data/guards/end_time_huge.yaml", "solver.end_time"},
               {"tests/data/guards/output_interval_tiny.yaml", "solver.output_interval"},
               {"tests/data/guards/impactor_too_fast.yaml", "impactor.velocity"}};
  for (const auto& c : cases) {
    const Scene scene = loadScene(source(c.file));
    try {
      workflows::estimateRunCost(scene);
      ADD_FAILURE() << c.file << " was not refused";
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().key_path, c.key) << e.what();
    }
  }
}

TEST(RunCost, WarnsOfALongRunAndOfManyFrames) {
  const Scene base = loadScene(source("tests/data/small_2d.yaml"));
  const workflows::RunCost quiet = workflows::estimateRunCost(base);
  EXPECT_TRUE(quiet.warnings.empty());
  Scene slow = base;
  slow.solver.end_time = 0.5;  // 0.5 s: 5e7 steps, within max_steps, hours of wall time
  slow.solver.output_interval = 1e-4;
  const workflows::RunCost cost = workflows::estimateRunCost(slow);
  ASSERT_EQ(cost.warnings.size(), 2u);
  EXPECT_NE(cost.warnings[0].find("may take up to"), std::string::npos) << cost.warnings[0];
  EXPECT_NE(cost.warnings[1].find("frames"), std::string::npos) << cost.warnings[1];
}

}  // namespace
}  // namespace fdem
