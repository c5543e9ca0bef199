// Circular panes (geometry.shape: circular) from the scene to the 3D model: the mesher's plies are
// discs (quarter discs) of the asked volume, pi R^2 t, with the groups of a rectangular pane; the
// supports' groups hold the nodes at their radius (a ring under the face, the rim, the base of an
// annular rubber strip) and the symmetry planes theirs; the scene refuses what does not fit a
// circle, naming the key.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <numbers>
#include <optional>
#include <string>

#include "../common/scene_mesh.hpp"
#include "fdem/common/error.hpp"
#include "fdem/common/mesh_estimate.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/preprocess/checks.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/preprocess/report.hpp"
#include "fdem/solver/model3d.hpp"

namespace fdem {
namespace {

using preprocess::MeshData;

constexpr double kPi = std::numbers::pi;
// Nodes that gmsh puts on a circle lie on it to round-off; the mesher's entity tolerance is 1 um.
constexpr double kOnCircle = 1e-9;  // m

// A quarter of a 20 mm disc of 2 / 1 / 2 mm on a ring of radius 8 mm, a 2 mm ball above it.
const char* kQuarterRing = R"(name: circular
geometry:
  dimension: 3d
  shape: circular
  diameter: 20 mm
  symmetry: quarter
  plies:
    - {name: outer, material: glass, thickness: 2 mm}
    - {name: interlayer, material: pvb, thickness: 1 mm}
    - {name: inner, material: glass, thickness: 2 mm}
  supports:
    - {name: ring, type: simple, positions: [8 mm]}
impactor: {shape: sphere, radius: 2 mm, material: steel, gap: 0.1 mm, velocity: 10 m/s}
mesh:
  element_size: 1.5 mm
  impact_zone: {radius: 2 mm, element_size: 0.6 mm, transition: 4 mm}
  min_elements_through_ply: 2
  checks: {downgrade: [cohesive_zone], min_angle_warning: 5 deg, min_angle_error: 1 deg, aspect_ratio_warning: 10}
)";

std::string edited(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error("no '" + from + "' to edit");
  return text.replace(at, from.size(), to);
}

// The whole disc, one 4 mm glass ply, clamped at its rim.
std::string fullClampedText() {
  std::string t = edited(kQuarterRing, "  symmetry: quarter\n", "");
  t = edited(t,
             "    - {name: outer, material: glass, thickness: 2 mm}\n"
             "    - {name: interlayer, material: pvb, thickness: 1 mm}\n"
             "    - {name: inner, material: glass, thickness: 2 mm}\n",
             "    - {name: pane, material: glass, thickness: 4 mm}\n");
  return edited(t, "{name: ring, type: simple, positions: [8 mm]}",
                "{name: rim, type: clamped, edges: [rim]}");
}

// The quarter laminate on an annular rubber strip 1 mm thick from r = 6 to 10 mm.
std::string quarterStripText() {
  return edited(kQuarterRing, "{name: ring, type: simple, positions: [8 mm]}",
                "{name: pad, type: rubber_strip, positions: [8 mm], strip_width: 4 mm, "
                "strip_thickness: 1 mm, material: rubber}");
}

// A scene meshed and read back, with the mesh's geometric checks.
struct Meshed : fdem::testing::MeshedScene {
  std::vector<preprocess::CheckResult> checks;
};

Meshed meshText(const std::string& text, const std::string& tag) {
  Meshed m{
      fdem::testing::meshAndRead(fdem::testing::sceneWithReferenceMaterials(text, tag + ".yaml")),
      {}};
  m.checks = preprocess::runMeshChecks(m.out.mesh, preprocess::checkOptionsFor(m.scene));
  return m;
}

const Meshed& quarterRing() {
  static const Meshed m = meshText(kQuarterRing, "quarter_ring");
  return m;
}
const Meshed& fullClamped() {
  static const Meshed m = meshText(fullClampedText(), "full_clamped");
  return m;
}
const Meshed& quarterStrip() {
  static const Meshed m = meshText(quarterStripText(), "quarter_strip");
  return m;
}

double tetVolume(const MeshData& mesh, std::size_t c) {
  const auto& p = mesh.nodes;
  const auto& n = mesh.cells[c];
  double e[3][3];
  for (int k = 0; k < 3; ++k)
    for (int d = 0; d < 3; ++d) e[k][d] = p[n[k + 1]][d] - p[n[0]][d];
  return (e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
          e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
          e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0])) /
         6.0;
}

// Volume of the tetrahedra of each ply (index by ply) and of the body `body` (plies excluded).
struct Volumes {
  std::vector<double> ply;
  double body = 0.0;
};
Volumes volumes(const MeshData& mesh, int body) {
  Volumes v;
  v.ply.assign(mesh.plies.size(), 0.0);
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    const double vol = tetVolume(mesh, c);
    if (mesh.cell_ply[c] >= 0) v.ply[static_cast<std::size_t>(mesh.cell_ply[c])] += vol;
    if (mesh.cell_body[c] == body) v.body += vol;
  }
  return v;
}

void expectAllChecksPass(const std::vector<preprocess::CheckResult>& checks) {
  for (const preprocess::CheckResult& c : checks)
    EXPECT_NE(c.status, preprocess::CheckStatus::Fail) << c.name << ": " << c.message;
}

double radiusOf(const double* x) {
  return std::hypot(x[0], x[1]);
}

// The rim is meshed as a polygon inscribed in the circle: a ply's volume is a little under
// pi R^2 t, by about (2 pi / n)^2 / 6 for n rim edges per turn, never over it (0.04 % under for
// these plies' 0.6 mm edges, 0.14 % for the monolithic pane's 1 mm; 0.5 % would be 2.8 mm).
void expectDiscVolume(double measured, double radius, double thickness, double fraction,
                      const std::string& what) {
  const double exact = fraction * kPi * radius * radius * thickness;
  EXPECT_LE(measured, exact * (1.0 + 1e-9)) << what;
  EXPECT_GT(measured, exact * 0.995) << what;
}

TEST(CircularMesher, QuarterPliesAreQuarterDiscsWithTheirGroups) {
  const Meshed& m = quarterRing();
  const MeshData& mesh = m.out.mesh;
  ASSERT_EQ(mesh.dimension, 3);
  for (const char* g :
       {"ply_outer", "ply_interlayer", "ply_inner", "laminate", "interface_outer_interlayer",
        "interface_interlayer_inner", "top_face", "bottom_face", "impact_surface", "impact_point",
        "support_ring", "symmetry_x", "symmetry_y", "impactor", "impactor_surface"}) {
    ASSERT_TRUE(mesh.groups.count(g)) << "missing group " << g;
    EXPECT_GT(mesh.groups.at(g).elements, 0u) << g;
  }
  EXPECT_EQ(mesh.groups.at("support_ring").dimension, 1);  // the ring's arc: line elements
  expectAllChecksPass(m.checks);
  const Volumes v = volumes(mesh, -1);
  const double thickness[3] = {2e-3, 1e-3, 2e-3};
  for (std::size_t i = 0; i < 3; ++i)
    expectDiscVolume(v.ply[i], 0.010, thickness[i], 0.25, "ply " + mesh.plies[i].name);
  // Every laminate node lies in the quarter disc; the rim's nodes on its circle.
  std::size_t on_rim = 0;
  for (std::size_t n = 0; n < mesh.nodes.size(); ++n) {
    const auto& x = mesh.nodes[n];
    EXPECT_GE(x[0], -1e-12);
    EXPECT_GE(x[1], -1e-12);
    if (x[2] > 5e-3 + 1e-9) continue;  // the ball
    EXPECT_LE(radiusOf(x.data()), 0.010 + kOnCircle);
    on_rim += std::abs(radiusOf(x.data()) - 0.010) < kOnCircle ? 1 : 0;
  }
  EXPECT_GT(on_rim, 20u);
}

TEST(CircularMesher, FullDiscClampedAtItsRim) {
  const Meshed& m = fullClamped();
  const MeshData& mesh = m.out.mesh;
  ASSERT_TRUE(mesh.groups.count("support_rim"));
  EXPECT_EQ(mesh.groups.at("support_rim").dimension, 2);  // the cylindrical face's triangles
  EXPECT_GT(mesh.groups.at("support_rim").elements, 20u);
  EXPECT_EQ(mesh.groups.count("symmetry_x"), 0u);
  EXPECT_EQ(mesh.groups.count("symmetry_y"), 0u);
  expectAllChecksPass(m.checks);
  const Volumes v = volumes(mesh, -1);
  ASSERT_EQ(v.ply.size(), 1u);
  expectDiscVolume(v.ply[0], 0.010, 4e-3, 1.0, "the monolithic pane");
  // The pane reaches all four quadrants.
  double lo[2] = {0.0, 0.0}, hi[2] = {0.0, 0.0};
  for (const auto& x : mesh.nodes)
    for (int d = 0; d < 2; ++d) {
      lo[d] = std::min(lo[d], x[d]);
      hi[d] = std::max(hi[d], x[d]);
    }
  for (int d = 0; d < 2; ++d) {
    EXPECT_NEAR(lo[d], -0.010, 1e-6);
    EXPECT_NEAR(hi[d], 0.010, 1e-6);
  }
}

TEST(CircularMesher, AnnularRubberStripIsItsOwnBody) {
  const Meshed& m = quarterStrip();
  const MeshData& mesh = m.out.mesh;
  for (const char* g : {"support_pad", "support_pad_base"}) {
    ASSERT_TRUE(mesh.groups.count(g)) << g;
    EXPECT_GT(mesh.groups.at(g).elements, 0u) << g;
  }
  ASSERT_EQ(mesh.bodies.size(), 3u);  // laminate, the strip, the impactor
  EXPECT_EQ(mesh.bodies[1].kind, preprocess::BodyKind::Support);
  expectAllChecksPass(m.checks);
  const Volumes v = volumes(mesh, 1);
  // The annulus 6 .. 10 mm, 1 mm thick, a quarter: both its circles are inscribed polygons, the
  // inner one's deficit making up for some of the outer one's (measured 2e-6 under).
  const double exact = 0.25 * kPi * (0.010 * 0.010 - 0.006 * 0.006) * 1e-3;
  EXPECT_NEAR(v.body, exact, 0.005 * exact);
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    if (mesh.cell_body[c] != 1) continue;
    for (int k = 0; k < 4; ++k) {
      const auto& x = mesh.nodes[mesh.cells[c][k]];
      EXPECT_GE(radiusOf(x.data()), 0.006 - kOnCircle);
      EXPECT_LE(radiusOf(x.data()), 0.010 + kOnCircle);
      EXPECT_LE(x[2], 1e-12);
      EXPECT_GE(x[2], -1e-3 - 1e-12);
    }
  }
  // The plies keep their quarter-disc volumes with the strip bonded under them.
  expectDiscVolume(v.ply[2], 0.010, 2e-3, 0.25, "ply inner");
}

TEST(CircularMesher, SameSceneGivesTheSameMesh) {
  const Meshed& a = quarterRing();
  const Meshed b = meshText(kQuarterRing, "quarter_ring_again");
  EXPECT_EQ(a.out.mesh.nodes, b.out.mesh.nodes);
  EXPECT_EQ(a.out.mesh.cells, b.out.mesh.cells);
}

// What a support holds at a node: whether the node is the support's, and whether each of its
// three dofs must be held (none: not said by that test).
struct Hold {
  bool on_support = false;
  std::array<std::optional<bool>, 3> dofs;
};
struct HoldCounts {
  std::size_t on_support = 0;  // nodes that `hold` says are the support's
  std::size_t held_z = 0;      // nodes the model holds in z
};

// Checks every node's held dofs against `hold` (called with the node's reference position and
// whether it is the impactor's) and counts them.
HoldCounts expectHeld(const solver::SceneTetModel& s,
                      const std::function<Hold(const double* x, bool impactor)>& hold) {
  const solver::NodeState& n = s.model.nodes;
  HoldCounts c;
  for (std::size_t i = 0; i < n.count(); ++i) {
    const double* x = &n.x0[3 * i];
    const Hold h = hold(x, n.body[i] == s.impactor_body);
    c.on_support += h.on_support ? 1 : 0;
    c.held_z += n.fixed[3 * i + 2] ? 1 : 0;
    for (std::size_t d = 0; d < 3; ++d)
      if (h.dofs[d]) {
        EXPECT_EQ(static_cast<bool>(n.fixed[3 * i + d]), *h.dofs[d])
            << "node " << i << " at (" << x[0] << ", " << x[1] << ", " << x[2]
            << "), r = " << radiusOf(x) << ", dof " << d;
      }
  }
  return c;
}

// The solver's model holds, at each support, the nodes at its radius and only those.
TEST(CircularSceneTetModel, RingSupportHoldsTheBottomNodesAtItsRadius) {
  const Meshed& m = quarterRing();
  const solver::SceneTetModel s = solver::buildSceneTetModel(m.scene, m.mesh);
  const HoldCounts c = expectHeld(s, [](const double* x, bool impactor) {
    const bool ring =
        !impactor && std::abs(x[2]) < kOnCircle && std::abs(radiusOf(x) - 0.008) < kOnCircle;
    // The ring is a roller: z held, x and y free unless a symmetry plane holds them.
    return Hold{ring, {std::abs(x[0]) < kOnCircle, std::abs(x[1]) < kOnCircle, ring}};
  });
  // A quarter circle of 12.6 mm at about 1.5 mm: at least 8 edges.
  EXPECT_GE(c.on_support, 9u);
  EXPECT_EQ(c.held_z, c.on_support);
}

TEST(CircularSceneTetModel, ClampedRimHoldsEveryNodeOnTheRim) {
  const Meshed& m = fullClamped();
  const solver::SceneTetModel s = solver::buildSceneTetModel(m.scene, m.mesh);
  const HoldCounts c = expectHeld(s, [](const double* x, bool impactor) {
    const bool rim = !impactor && std::abs(radiusOf(x) - 0.010) < kOnCircle;
    return Hold{rim, {rim, rim, rim}};
  });
  EXPECT_GT(c.on_support, 40u);  // the rim's top and bottom circles at least
}

TEST(CircularSceneTetModel, RubberStripIsHeldAtItsBaseOnly) {
  const Meshed& m = quarterStrip();
  const solver::SceneTetModel s = solver::buildSceneTetModel(m.scene, m.mesh);
  const HoldCounts c = expectHeld(s, [](const double* x, bool) {
    const bool on_base = std::abs(x[2] + 1e-3) < kOnCircle;
    if (!on_base) return Hold{false, {std::nullopt, std::nullopt, false}};
    EXPECT_GE(radiusOf(x), 0.006 - kOnCircle);
    EXPECT_LE(radiusOf(x), 0.010 + kOnCircle);
    return Hold{true, {true, true, true}};
  });
  EXPECT_GT(c.on_support, 10u);
  EXPECT_EQ(s.model.laws.size(), 4u);  // glass, PVB, steel and the strip's rubber
}

// What does not fit a circle is refused by key, before anything is meshed.
TEST(CircularScene, RefusesWhatDoesNotFitACircle) {
  struct Case {
    std::string text;
    std::string key;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {edited(kQuarterRing, "  diameter: 20 mm\n", "  diameter: 20 mm\n  width: 20 mm\n"),
       "geometry.width", "no width for a circular pane"},
      {edited(kQuarterRing, "positions: [8 mm]", "positions: [0]"),
       "geometry.supports[0].positions", "a ring radius > 0"},
      {edited(kQuarterRing, "positions: [8 mm]", "positions: [11 mm]"),
       "geometry.supports[0].positions", "a ring radius > 0 and within the pane's radius"},
      {edited(quarterStripText(), "positions: [8 mm]", "positions: [1 mm]"),
       "geometry.supports[0].positions", "an annulus within the pane"},
      {edited(edited(kQuarterRing, "  symmetry: quarter\n", ""), "velocity: 10 m/s",
              "velocity: 10 m/s, impact_point: [8 mm, 7 mm]"),
       "impactor.impact_point", "a point inside the pane"},
      {edited(kQuarterRing, "{radius: 2 mm, element_size", "{radius: 11 mm, element_size"),
       "mesh.impact_zone.radius", "inside the plate"},
  };
  for (const Case& c : cases) {
    try {
      fdem::testing::sceneWithReferenceMaterials(c.text, "bad.yaml");
      ADD_FAILURE() << "accepted, expected an error at " << c.key;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().key_path, c.key) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos) << e.what();
    }
  }
}

// The element-count estimate of `fdem check` counts the disc, not its bounding square.
TEST(CircularScene, ElementEstimateIsTheDiscs) {
  // Without the impact zone, the same size everywhere: the counts go as the areas.
  const std::string circle_text =
      edited(fullClampedText(),
             "  impact_zone: {radius: 2 mm, element_size: 0.6 mm, transition: 4 mm}\n", "");
  const Scene circle = fdem::testing::sceneWithReferenceMaterials(circle_text, "circle.yaml");
  std::string square_text = edited(circle_text, "  shape: circular\n  diameter: 20 mm\n",
                                   "  span: 20 mm\n  width: 20 mm\n");
  square_text = edited(square_text, "edges: [rim]", "edges: [x_min, x_max, y_min, y_max]");
  const Scene square = fdem::testing::sceneWithReferenceMaterials(square_text, "square.yaml");
  const double laminate_circle = estimateMeshedElements(circle).laminate;
  const double laminate_square = estimateMeshedElements(square).laminate;
  // pi / 4 of the square's, within what the estimate's cells at the rim resolve (0.7850 measured).
  EXPECT_NEAR(laminate_circle / laminate_square, kPi / 4.0, 0.01);
}

}  // namespace
}  // namespace fdem
