// The mesher on small 2D and 3D laminates: physical groups present, every check passes, counts
// reproducible, and the variants (symmetry, clamped edges, rubber strips, many plies) mesh.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../common/reference_materials.hpp"
#include "fdem/common/files.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/preprocess/checks.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/preprocess/report.hpp"
#include "fdem/solver/mesh_reader.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/time_step.hpp"

namespace fdem::preprocess {
namespace {

namespace fs = std::filesystem;

const char* kMaterials = fdem::testing::kReferenceMaterials;

const char* k2d = R"(name: small2d
geometry:
  dimension: 2d
  span: 40 mm
  plies:
    - {name: outer, material: glass, thickness: 3 mm}
    - {name: interlayer, material: pvb, thickness: 0.76 mm}
    - {name: inner, material: glass, thickness: 3 mm}
  supports:
    - {name: line, type: simple, positions: [18 mm]}
impactor: {shape: cylinder, radius: 2 mm, material: steel, gap: 0.1 mm, velocity: 10 m/s}
mesh:
  element_size: 1.5 mm
  impact_zone: {radius: 3 mm, element_size: 0.25 mm, transition: 6 mm}
  min_elements_through_ply: 3
  fracture:
    - {plies: [outer, inner], radius: 4 mm}
  checks: {downgrade: [cohesive_zone]}
)";

struct Meshed {
  Scene scene;
  MeshOutput out;
  std::vector<CheckResult> checks;
  fs::path msh;
};

Meshed meshText(const std::string& text, const std::string& tag) {
  Meshed m;
  m.scene = parseScene(InputDocument::fromString(text + kMaterials, tag + ".yaml"));
  const fs::path dir = fs::temp_directory_path() / ("fdem_test_mesher_" + tag);
  fs::create_directories(dir);
  m.msh = dir / "mesh.msh";
  m.out = meshScene(m.scene, m.msh);
  m.checks = runMeshChecks(m.out.mesh, checkOptionsFor(m.scene));
  return m;
}

void expectAllChecksPass(const std::vector<CheckResult>& checks) {
  for (const CheckResult& c : checks) {
    EXPECT_NE(c.status, CheckStatus::Fail) << c.name << ": " << c.message;
  }
}

std::string fileText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Mesher, TwoDimensionalLaminate) {
  const Meshed m = meshText(k2d, "2d");
  const MeshData& mesh = m.out.mesh;
  EXPECT_EQ(mesh.dimension, 2);
  EXPECT_GT(mesh.cells.size(), 1000u);
  for (const char* g :
       {"ply_outer", "ply_interlayer", "ply_inner", "laminate", "impactor",
        "interface_outer_interlayer", "interface_interlayer_inner", "top_face", "bottom_face",
        "impact_surface", "impact_point", "support_line", "impactor_surface"}) {
    ASSERT_TRUE(mesh.groups.count(g)) << "missing group " << g;
    EXPECT_GT(mesh.groups.at(g).elements, 0u) << g;
  }
  // On demand (the default) a fracture zone does not cut the mesh: the cells it covers are told
  // by their centroids (below), and the solver decides the same from the scene.
  EXPECT_EQ(mesh.groups.count("fracture_zone"), 0u);
  EXPECT_EQ(mesh.groups.at("support_line").elements, 2u);  // two support points
  EXPECT_EQ(mesh.groups.at("impact_point").elements, 1u);
  expectAllChecksPass(m.checks);
  // Fracture zone: only glass cells within 4 mm of the impact axis.
  std::size_t in_zone = 0;
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    if (!mesh.cell_fracture[c]) continue;
    ++in_zone;
    EXPECT_NE(mesh.cell_ply[c], 1);
    double cx = 0;
    for (int k = 0; k < 3; ++k) cx += mesh.nodes[mesh.cells[c][k]][0] / 3;
    EXPECT_LT(std::abs(cx), 4e-3 + 1e-9);
  }
  EXPECT_GT(in_zone, 100u);
  // The .msh file is gmsh format 4.1 and names the groups.
  const std::string msh = fileText(m.msh);
  EXPECT_EQ(msh.rfind("$MeshFormat\n4.1 0 8", 0), 0u);
  EXPECT_NE(msh.find("\"ply_interlayer\""), std::string::npos);
  // The impact zone is meshed near its asked size.
  const JointEstimate joints = estimateJoints(mesh);
  EXPECT_GT(joints.joints, in_zone);  // about 1.5 interior edges per triangle
  EXPECT_LT(joints.joints, 2 * in_zone);
  const TimeStepEstimate dt = estimateTimeStep(m.scene, mesh);
  EXPECT_GT(dt.elastic, 1e-9);
  EXPECT_LT(dt.elastic, 0.25e-3 / 5000.0);  // h_min / c_p below the fine size over glass's speed
  EXPECT_LE(dt.with_contact, dt.with_joints);
  EXPECT_LE(dt.with_joints, dt.elastic);
}

TEST(Mesher, SameSceneGivesTheSameMesh) {
  const Meshed a = meshText(k2d, "det_a");
  const Meshed b = meshText(k2d, "det_b");
  ASSERT_EQ(a.out.mesh.nodes.size(), b.out.mesh.nodes.size());
  ASSERT_EQ(a.out.mesh.cells.size(), b.out.mesh.cells.size());
  EXPECT_EQ(a.out.mesh.nodes, b.out.mesh.nodes);
  EXPECT_EQ(a.out.mesh.cells, b.out.mesh.cells);
  EXPECT_EQ(sha256Hex(fileText(a.msh)), sha256Hex(fileText(b.msh)));
}

TEST(Mesher, HalfModelWithClampedEdgesAndRubberStrips) {
  std::string text = k2d;
  text.replace(
      text.find("  supports:"),
      std::string("  supports:\n    - {name: line, type: simple, positions: [18 mm]}\n").size(),
      "  symmetry: half\n  supports:\n    - {name: edge, type: clamped, edges: [x_max]}\n"
      "    - {name: pad, type: rubber_strip, positions: [15 mm], strip_width: 4 mm, "
      "strip_thickness: 1 mm, "
      "material: rubber}\n");
  const Meshed m = meshText(text, "half");
  const MeshData& mesh = m.out.mesh;
  for (const char* g : {"symmetry_x", "support_edge", "support_pad", "support_pad_base"})
    EXPECT_TRUE(mesh.groups.count(g)) << g;
  ASSERT_EQ(mesh.bodies.size(), 3u);  // laminate, the rubber strip, the impactor
  EXPECT_EQ(mesh.bodies[1].kind, BodyKind::Support);
  for (const auto& n : mesh.nodes) EXPECT_GE(n[0], -1e-12);
  expectAllChecksPass(m.checks);
}

TEST(Mesher, FivePlyAndMonolithic) {
  std::string five = k2d;
  five.replace(five.find("    - {name: inner"),
               std::string("    - {name: inner, material: glass, thickness: 3 mm}\n").size(),
               "    - {name: middle, material: glass, thickness: 2 mm}\n"
               "    - {name: interlayer2, material: pvb, thickness: 0.76 mm}\n"
               "    - {name: inner, material: glass, thickness: 3 mm}\n");
  const Meshed m5 = meshText(five, "five");
  EXPECT_EQ(m5.out.mesh.plies.size(), 5u);
  EXPECT_EQ(m5.out.mesh.interfaces.size(), 4u);
  expectAllChecksPass(m5.checks);

  std::string mono = k2d;
  mono.replace(mono.find("    - {name: outer"),
               std::string("    - {name: outer, material: glass, thickness: 3 mm}\n"
                           "    - {name: interlayer, material: pvb, thickness: 0.76 mm}\n"
                           "    - {name: inner, material: glass, thickness: 3 mm}\n")
                   .size(),
               "    - {name: inner, material: glass, thickness: 6 mm}\n");
  mono.replace(mono.find("[outer, inner]"), 14, "[inner]");
  const Meshed m1 = meshText(mono, "mono");
  EXPECT_EQ(m1.out.mesh.plies.size(), 1u);
  EXPECT_TRUE(m1.out.mesh.interfaces.empty());
  expectAllChecksPass(m1.checks);
}

// A ply of nx x ny squares of side a, each cut into two right isosceles triangles (smallest
// altitude a / sqrt(2), on the hypotenuse), counter-clockwise; `fracture` flags every cell.
MeshData squaresOfGlass(double a, int nx, int ny, bool fracture) {
  MeshData m;
  m.dimension = 2;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) m.nodes.push_back({i * a, j * a, 0.0});
  auto id = [&](int i, int j) { return static_cast<std::size_t>(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      m.cells.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), 0});
      m.cells.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1), 0});
    }
  }
  m.cell_body.assign(m.cells.size(), 0);
  m.cell_ply.assign(m.cells.size(), 0);
  m.cell_fracture.assign(m.cells.size(), fracture ? 1 : 0);
  m.bodies = {{"laminate", BodyKind::Laminate, ""}};
  m.plies = {{"outer", "glass", 0.0, ny * a}};
  return m;
}

// The report's contact bound is the solver's, omega = sqrt(6) (2 / h) sqrt(p_c / rho) with h the
// smallest altitude and p_c = penalty_factor x E (docs/theory.md, "Stable time step"), not the
// one-node bound without sqrt(6) that suggested unsafe steps: checked against the closed form on
// squares of glass, where it controls with the default penalties, inside fracture zones (joint
// factor 50 < 6 x contact factor 10) as well as outside them.
TEST(Mesher, ReportContactStepIsTheSqrt6Bound) {
  const Scene scene = parseScene(InputDocument::fromString(
      std::string(k2d) +
          "solver:\n  contact: {penalty_factor: 10}\n  fracture_insertion: intrinsic\n" +
          kMaterials,
      "dt.yaml"));
  const Material& glass = scene.material("glass");
  const double a = 0.1e-3, h = a / std::sqrt(2.0);
  const double contact =
      h / (std::sqrt(6.0) * std::sqrt(10.0 * glass.youngs_modulus / glass.density));
  const double joint = h / std::sqrt(50.0 * glass.youngs_modulus / glass.density);
  const double elastic = h / glass.pWaveSpeed(scene.geometry.formulation);
  ASSERT_LT(contact, joint);
  for (bool fracture : {false, true}) {
    const TimeStepEstimate dt = estimateTimeStep(scene, squaresOfGlass(a, 6, 4, fracture));
    EXPECT_NEAR(dt.elastic, elastic, 1e-12 * elastic) << fracture;
    const double with_joints = fracture ? joint : elastic;
    EXPECT_NEAR(dt.with_joints, with_joints, 1e-12 * with_joints) << fracture;
    EXPECT_NEAR(dt.contact, contact, 1e-12 * contact) << fracture;
    // The contact's omega^2 adds to the elements' and joints' (Weyl), as in the solver.
    const double both =
        1.0 / std::sqrt(1.0 / (with_joints * with_joints) + 1.0 / (contact * contact));
    EXPECT_NEAR(dt.with_contact, both, 1e-12 * both) << fracture;
  }
  // On demand no joint is there from the start: the fracture zone does not bound the step.
  const Scene on_demand = parseScene(InputDocument::fromString(
      std::string(k2d) + "solver:\n  contact: {penalty_factor: 10}\n" + kMaterials, "od.yaml"));
  const TimeStepEstimate od = estimateTimeStep(on_demand, squaresOfGlass(a, 6, 4, true));
  EXPECT_EQ(od.with_joints, od.elastic);
}

// On a mesher-made laminate where the contact penalty controls, the report's contact bound is the
// one the solver computes on the same mesh (read back from the .msh, every laminate element a
// possible contact since there are fracture zones, the impactor rigid so neither counts it): the
// same h, p_c, rho and factor, so they agree to round-off (the .msh keeps full precision). The
// combined step adds the elements' omega^2, which the report estimates per element and the
// solver by Lanczos on the whole mesh: there they agree within a few per cent.
TEST(Mesher, ReportContactStepAgreesWithTheSolver) {
  std::string text = k2d;
  text.replace(text.find("velocity: 10 m/s}"), 17, "velocity: 10 m/s, rigid: true}");
  const Meshed m =
      meshText(text + "solver:\n  contact: {penalty_factor: 10}\n  fracture_insertion: intrinsic\n",
               "dt_solver");
  const TimeStepEstimate dt = estimateTimeStep(m.scene, m.out.mesh);
  const solver::SolverModel model = solver::buildModel(m.scene, solver::readMesh(m.msh));
  const solver::StableStep limit =
      solver::stableTimeStep(model, m.scene.solver.contact.penalty_factor);
  std::printf(
      "contact-controlled step: report %.6g ns, solver %.6g ns (relative difference %.1e; "
      "elements and joints alone %.6g ns)\n",
      dt.with_contact * 1e9, limit.dt * 1e9, std::abs(dt.with_contact / limit.dt - 1.0),
      limit.elastic_dt * 1e9);
  ASSERT_TRUE(limit.contact_controls);
  EXPECT_LT(dt.with_contact, dt.with_joints);
  EXPECT_NEAR(dt.contact, limit.contact_dt, 1e-12 * limit.contact_dt);
  EXPECT_NEAR(dt.with_contact, limit.dt, 0.05 * limit.dt);  // measured 2.3e-2
}

const char* k3d = R"(name: small3d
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
  element_size: 1.5 mm
  impact_zone: {radius: 2 mm, element_size: 0.5 mm, transition: 4 mm}
  min_elements_through_ply: 2
  fracture:
    - {plies: [outer], radius: 2 mm}
  checks: {downgrade: [cohesive_zone], min_angle_warning: 5 deg, min_angle_error: 1 deg, aspect_ratio_warning: 10}
)";

TEST(Mesher, ThreeDimensionalQuarterPlate) {
  const Meshed m = meshText(k3d, "3d");
  const MeshData& mesh = m.out.mesh;
  EXPECT_EQ(mesh.dimension, 3);
  EXPECT_GT(mesh.cells.size(), 1000u);
  for (const char* g :
       {"ply_outer", "ply_interlayer", "ply_inner", "fracture_zone", "impactor", "symmetry_x",
        "symmetry_y", "interface_outer_interlayer", "support_ring", "impact_point"}) {
    ASSERT_TRUE(mesh.groups.count(g)) << "missing group " << g;
    EXPECT_GT(mesh.groups.at(g).elements, 0u) << g;
  }
  expectAllChecksPass(m.checks);
  // The fracture zone is the quarter cylinder r < 2 mm of the outer ply.
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    if (!mesh.cell_fracture[c]) continue;
    EXPECT_EQ(mesh.cell_ply[c], 0);
    double cx = 0, cy = 0;
    for (int k = 0; k < 4; ++k) {
      cx += mesh.nodes[mesh.cells[c][k]][0] / 4;
      cy += mesh.nodes[mesh.cells[c][k]][1] / 4;
    }
    EXPECT_LT(std::hypot(cx, cy), 2e-3 + 1e-9);
  }
  for (const auto& n : mesh.nodes) {
    EXPECT_GE(n[0], -1e-12);
    EXPECT_GE(n[1], -1e-12);
  }
}

// The size fields reach a 3D body's faces and edges, not only its volume: the impacted face is
// meshed at the zone's size. When they reached only the volumes (the faces looked up by a gmsh
// call that cleared its own input), the ball's contact on hertz_sphere_3d at 0.25 mm fell on 14
// face triangles of 0.65 mm, and fine meshes had slivers where the fine volume met the coarse
// face (0.12 mm: 44 tetrahedra under 5 deg, the smallest 0.30 deg). Every check passes, the
// impacted face's included, and the mesh is the same on every run.
TEST(Mesher, FineThreeDimensionalMeshIsRefinedOnItsFacesAndHasNoSlivers) {
  std::string text = fileText(fs::path(FDEM_SOURCE_DIR) / "examples" / "hertz_sphere_3d.yaml");
  const std::string coarse = "element_size: 0.25 mm";
  ASSERT_NE(text.find(coarse), std::string::npos);
  text.replace(text.find(coarse), coarse.size(), "element_size: 0.12 mm");
  const Scene scene = parseScene(InputDocument::fromString(text, "hertz_sphere_3d_fine.yaml"));
  const fs::path dir = fs::temp_directory_path() / "fdem_test_mesher_fine3d";
  fs::create_directories(dir);
  const MeshOutput a = meshScene(scene, dir / "a.msh");
  EXPECT_GT(a.mesh.cells.size(), 50000u);
  for (const CheckResult& c : runMeshChecks(a.mesh, checkOptionsFor(scene))) {
    EXPECT_NE(c.status, CheckStatus::Fail) << c.name << ": " << c.message;
    if (c.name == "resolution_impact_zone") {
      // The impacted face within the 2 mm zone: hundreds of triangles at the asked size.
      EXPECT_GT(c.details.at("surface_faces").get<std::size_t>(), 500u) << c.message;
      EXPECT_LT(c.details.at("surface_mean").get<double>(), 0.12e-3 * 1.25) << c.message;
    }
  }
  const std::vector<double> angles = elementMinAngle(a.mesh);
  EXPECT_GE(*std::min_element(angles.begin(), angles.end()),
            2.0 * scene.mesh.checks.min_angle_error);
  const MeshOutput b = meshScene(scene, dir / "b.msh");
  EXPECT_EQ(a.mesh.nodes, b.mesh.nodes);
  EXPECT_EQ(a.mesh.cells, b.mesh.cells);
  EXPECT_EQ(sha256Hex(fileText(dir / "a.msh")), sha256Hex(fileText(dir / "b.msh")));
}

TEST(Mesher, UnknownDowngradeNameIsRejected) {
  std::string text = k2d;
  text.replace(text.find("[cohesive_zone]"), 15, "[cohesive_zones]");
  const Scene scene = parseScene(InputDocument::fromString(text + kMaterials, "bad.yaml"));
  try {
    validateForMeshing(scene);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mesh.checks.downgrade"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("did you mean 'cohesive_zone'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace fdem::preprocess
