// Scene validation: a valid scene parses to the right SI values, and each kind of bad input is
// rejected with a message naming the key path, the value and what was expected.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "fdem/common/scene.hpp"

namespace fdem {
namespace {

const char* kBase = R"(name: test
geometry:
  dimension: 2d
  span: 100 mm
  plies:
    - {name: outer, material: glass, thickness: 4.76 mm}
    - {name: interlayer, material: pvb, thickness: 1.52 mm}
    - {name: inner, material: glass, thickness: 4.76 mm}
  supports:
    - {name: line, type: simple, positions: [45 mm]}
impactor:
  shape: cylinder
  radius: 3.97 mm
  material: steel
  gap: 0.05 mm
  velocity: 39.6 m/s
mesh:
  element_size: 2 mm
  impact_zone: {radius: 10 mm, element_size: 0.1 mm}
  fracture:
    - {plies: [outer, inner], radius: 10 mm}
materials:
  glass:
    E: 70 GPa
    nu: 0.22
    density: 2500 kg/m3
    fracture: {tensile_strength: 45 MPa, fracture_energy_I: 8 J/m2}
  pvb:
    model: viscoelastic
    density: 1100 kg/m3
    bulk_modulus: 2 GPa
    long_term_shear_modulus: 0.69 MPa
    prony: [{shear_modulus: 999.31 MPa, decay_rate: 12.6 1/s}]
  steel: {E: 210 GPa, nu: 0.3, density: 7850 kg/m3}
interfaces:
  - between: [glass, pvb]
    bond: {tensile_strength: 8 MPa, fracture_energy_I: 600 J/m2}
)";

Scene parse(const std::string& text) {
  return parseScene(InputDocument::fromString(text, "scene.yaml"));
}

// Replaces the first occurrence of `from` in the base scene.
std::string edit(const std::string& from, const std::string& to) {
  std::string s = kBase;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << "test bug: '" << from << "' not in the base scene";
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

// Parses and returns the InputError's message; fails the test if no error is raised.
std::string errorOf(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return {};
}

TEST(Scene, ValidSceneHasSIValues) {
  const Scene s = parse(kBase);
  EXPECT_EQ(s.name, "test");
  EXPECT_EQ(s.geometry.dimension, SpatialDimension::Two);
  EXPECT_EQ(s.geometry.formulation, Formulation::PlaneStrain);
  ASSERT_EQ(s.geometry.plies.size(), 3u);
  EXPECT_DOUBLE_EQ(s.geometry.plies[0].thickness, 4.76e-3);
  EXPECT_NEAR(s.geometry.totalThickness(), 11.04e-3, 1e-15);
  EXPECT_NEAR(s.geometry.plyTop(1), 6.28e-3, 1e-15);
  EXPECT_NEAR(s.geometry.plyBottom(1), 4.76e-3, 1e-15);
  EXPECT_DOUBLE_EQ(s.impactor.speed, 39.6);
  EXPECT_DOUBLE_EQ(s.impactor.angle, 0.0);
  EXPECT_DOUBLE_EQ(s.mesh.impact_zone->transition, 4 * 10e-3);  // default: 4 x radius
  EXPECT_EQ(s.mesh.min_elements_through_ply, 4);
  EXPECT_TRUE(s.plyMayFracture(0));
  EXPECT_FALSE(s.plyMayFracture(1));
  EXPECT_TRUE(s.plyMayFracture(2));
  const Material& glass = s.material("glass");
  EXPECT_DOUBLE_EQ(glass.youngs_modulus, 70e9);
  EXPECT_DOUBLE_EQ(glass.fracture->shear_strength, 45e6);  // default: f_t
  // Plane-strain P-wave speed of the reference glass (VERIFICATION.md V1): 5654 m/s.
  EXPECT_NEAR(glass.pWaveSpeed(Formulation::PlaneStrain), 5654.0, 5.0);
  EXPECT_NEAR(glass.pWaveSpeed(Formulation::PlaneStress), 5424.0, 5.0);
  const Material& pvb = s.material("pvb");
  EXPECT_NEAR(pvb.instantaneousShearModulus(), 1e9, 1e3);
  EXPECT_DOUBLE_EQ(s.solver.time_step_safety, 0.5);
}

struct BadCase {
  const char* what;
  std::string text;
  std::vector<std::string> expected_in_message;
};

// What gtest (and so ctest's test list) shows of a case: its name, not its bytes.
void PrintTo(const BadCase& c, std::ostream* os) {
  *os << c.what;
}

class BadScene : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadScene, IsRejectedWithKeyPath) {
  const std::string msg = errorOf(GetParam().text);
  EXPECT_NE(msg.find("scene.yaml"), std::string::npos) << msg;
  for (const std::string& part : GetParam().expected_in_message)
    EXPECT_NE(msg.find(part), std::string::npos) << "missing '" << part << "' in: " << msg;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadScene,
    ::testing::Values(
        BadCase{"malformed_yaml", "name: [unclosed\n", {"malformed YAML"}},
        BadCase{"unknown_top_key",
                edit("name: test", "name: test\nmesher: {}"),
                {"mesher", "did you mean 'mesh'"}},
        BadCase{"unknown_nested_key",
                edit("span: 100 mm", "spann: 100 mm"),
                {"geometry.spann", "did you mean 'span'"}},
        BadCase{"missing_required", edit("  span: 100 mm\n", ""), {"geometry.span", "missing"}},
        BadCase{"negative_thickness",
                edit("thickness: 1.52 mm", "thickness: -1.52 mm"),
                {"geometry.plies[1].thickness", "-1.52 mm", "> 0"}},
        BadCase{"zero_thickness",
                edit("thickness: 1.52 mm", "thickness: 0"),
                {"geometry.plies[1].thickness"}},
        BadCase{"wrong_unit",
                edit("thickness: 1.52 mm", "thickness: 1.52 GPa"),
                {"geometry.plies[1].thickness", "1.52 GPa", "length"}},
        BadCase{"unknown_unit",
                edit("velocity: 39.6 m/s", "velocity: 39.6 furlongs"),
                {"impactor.velocity", "furlongs"}},
        BadCase{"unknown_material",
                edit("material: pvb", "material: pbv"),
                {"geometry.plies[1].material", "pbv", "did you mean 'pvb'"}},
        BadCase{"bad_choice",
                edit("dimension: 2d", "dimension: 2D"),
                {"geometry.dimension", "one of: 2d, 3d"}},
        BadCase{"sphere_in_2d", edit("shape: cylinder", "shape: sphere"), {"impactor.shape"}},
        BadCase{"impactor_overlap", edit("gap: 0.05 mm", "gap: -0.5 mm"), {"impactor.gap", "> 0"}},
        BadCase{"zone_outside_plate",
                edit("impact_zone: {radius: 10 mm", "impact_zone: {radius: 60 mm"),
                {"mesh.impact_zone.radius", "inside the plate"}},
        // The element-count refusal names the size that makes the count too large.
        BadCase{"impossible_mesh",
                edit("element_size: 0.1 mm}", "element_size: 0.1 um}"),
                {"mesh.impact_zone.element_size: got '0.1 um'", "max_elements",
                 "because of the impact zone's 0.1 um elements"}},
        BadCase{"impossible_mesh_global_size",
                edit("  element_size: 2 mm\n  impact_zone: {radius: 10 mm, element_size: 0.1 mm}\n",
                     "  element_size: 1 um\n"),
                {"mesh.element_size: got '1 um'", "100% of them because of mesh.element_size"}},
        BadCase{"impossible_mesh_thin_ply",
                edit("thickness: 1.52 mm", "thickness: 1 nm"),
                {"geometry.plies[1].thickness: got '1 nm'", "ply 'interlayer' is 0.001 um thick",
                 "a thicker ply or a larger max_elements"}},
        BadCase{"impossible_mesh_many_elements_through_ply",
                edit("thickness: 1.52 mm}", "thickness: 1.52 mm, min_elements: 1000}"),
                {"geometry.plies[1].min_elements: got '1000'",
                 "with 1000 elements through it (its min_elements)", "fewer elements through"}},
        BadCase{"impossible_mesh_many_elements_through_every_ply",
                edit("element_size: 2 mm", "element_size: 2 mm\n  min_elements_through_ply: 1000"),
                {"mesh.min_elements_through_ply: got '1000'", "1000 elements through it"}},
        // Integers are checked in 64 bits against the documented limits before they are narrowed.
        BadCase{"elements_through_ply_cut_to_32_bits",
                edit("element_size: 2 mm",
                     "element_size: 2 mm\n  min_elements_through_ply: 4294967297"),
                {"mesh.min_elements_through_ply: got '4294967297', expected an integer >= 1 and <= "
                 "1000"}},
        BadCase{"threads_cut_to_32_bits",
                std::string(kBase) + "solver: {threads: 4294967296}\n",
                {"solver.threads: got '4294967296', expected an integer >= 0 and <= 1024"}},
        BadCase{"too_many_threads",
                std::string(kBase) + "solver: {threads: 100000}\n",
                {"solver.threads: got '100000'", "<= 1024"}},
        BadCase{"mesh_threads",
                edit("element_size: 2 mm", "element_size: 2 mm\n  threads: 2000"),
                {"mesh.threads: got '2000', expected an integer >= 1 and <= 1024"}},
        BadCase{"histogram_bins",
                std::string(kBase) + "post: {histogram_bins: 2000000000}\n",
                {"post.histogram_bins: got '2000000000', expected an integer >= 1 and <= 10000"}},
        BadCase{"weibull_seed_above_32_bits",
                edit("fracture_energy_I: 8 J/m2}",
                     "fracture_energy_I: 8 J/m2, weibull_seed: "
                     "4294967296}"),
                {"materials.glass.fracture.weibull_seed: got '4294967296', expected an integer "
                 ">= 0 and <= 4294967295"}},
        BadCase{"max_elements_above_32_bits",
                edit("element_size: 2 mm", "element_size: 2 mm\n  max_elements: 3000000000"),
                {"mesh.max_elements: got '3000000000'", "<= 2000000000"}},
        // Text that is not UTF-8 is refused where it is read.
        BadCase{"latin1_ply_name",
                edit("{name: outer,", "{name: \"out\xE9r\","),
                {"scene.yaml:6:14: geometry.plies[0].name: got 'out\\xE9r', expected UTF-8 text"}},
        BadCase{"latin1_material_name",
                edit("  steel: {",
                     "  st\xE9"
                     "el: {"),
                {"materials.st\\xE9el", "expected a key of UTF-8 text"}},
        // A decimal comma in a flow mapping, split by YAML into a value and a stray key.
        BadCase{"decimal_comma",
                edit("thickness: 1.52 mm}", "thickness: 1,52 mm}"),
                {"geometry.plies[1].thickness: got '1,52 mm'", "use a decimal point: 1.52 mm"}},
        BadCase{"fine_coarser_than_global",
                edit("element_size: 0.1 mm}", "element_size: 3 mm}"),
                {"mesh.impact_zone.element_size"}},
        BadCase{"fracturing_ply_without_fracture_props",
                edit("{plies: [outer, inner], radius: 10 mm}",
                     "{plies: [outer, interlayer], radius: 10 mm}"),
                {"materials.pvb", "fracture"}},
        BadCase{"unknown_ply_in_zone",
                edit("plies: [outer, inner]", "plies: [outer, iner]"),
                {"mesh.fracture[0].plies", "did you mean 'inner'"}},
        BadCase{"support_outside",
                edit("positions: [45 mm]", "positions: [55 mm]"),
                {"geometry.supports[0].positions"}},
        BadCase{"bare_angle",
                edit("velocity: 39.6 m/s", "velocity: 39.6 m/s\n  angle: 30"),
                {"impactor.angle", "unit"}},
        BadCase{"viscoelastic_with_E",
                edit("model: viscoelastic", "model: viscoelastic\n    E: 1 GPa"),
                {"materials.pvb.E"}},
        BadCase{"width_in_2d",
                edit("span: 100 mm", "span: 100 mm\n  width: 100 mm"),
                {"geometry.width"}}),
    [](const ::testing::TestParamInfo<BadCase>& param_info) {
      return std::string(param_info.param.what);
    });

TEST(Scene, WrongTypeIsRejected) {
  // A list where a quantity is expected.
  const std::string msg = errorOf(edit("span: 100 mm", "span: [100 mm, 50 mm]"));
  EXPECT_NE(msg.find("geometry.span"), std::string::npos) << msg;
  const std::string msg2 =
      errorOf(edit("element_size: 2 mm", "element_size: 2 mm\n  min_elements_through_ply: four"));
  EXPECT_NE(msg2.find("mesh.min_elements_through_ply"), std::string::npos) << msg2;
  EXPECT_NE(msg2.find("four"), std::string::npos) << msg2;
}

TEST(Scene, MessagesCarryLineNumbers) {
  const std::string msg = errorOf(edit("thickness: 1.52 mm", "thickness: -1.52 mm"));
  // The interlayer ply is on line 7 of the base scene.
  EXPECT_NE(msg.find("scene.yaml:7:"), std::string::npos) << msg;
}

TEST(Scene, SymmetricSceneNeedsCentredImpact) {
  std::string s = edit("span: 100 mm", "span: 100 mm\n  symmetry: half");
  EXPECT_NO_THROW(parse(s));
  s = edit("span: 100 mm", "span: 100 mm\n  symmetry: half");
  s.replace(s.find("gap: 0.05 mm"), 12, "gap: 0.05 mm\n  impact_point: [5 mm]");
  const std::string msg = errorOf(s);
  EXPECT_NE(msg.find("impactor.impact_point"), std::string::npos) << msg;
  s = edit("span: 100 mm", "span: 100 mm\n  symmetry: quarter");
  EXPECT_NE(errorOf(s).find("geometry.symmetry"), std::string::npos);
}

TEST(Scene, LimitsAreAccepted) {
  // The documented limits themselves are valid values.
  const Scene sc = parse(edit("element_size: 2 mm", "element_size: 2 mm\n  threads: 1024") +
                         "solver: {threads: 1024}\npost: {histogram_bins: 10000}\n");
  EXPECT_EQ(sc.solver.threads, kMaxThreads);
  EXPECT_EQ(sc.mesh.threads, kMaxThreads);
  EXPECT_EQ(sc.post.histogram_bins, kMaxHistogramBins);
  EXPECT_EQ(sc.mesh.max_elements, 20000000);
  EXPECT_EQ(sc.solver.max_steps, 100000000);
  EXPECT_EQ(sc.solver.max_frames, 100000);
}

// The estimate the refusal uses is the size field's integral, tested against closed forms in
// tests/unit/test_run_cost.cpp (MeshEstimate.*) and against meshes of the examples there.

TEST(Scene, MissingFileIsAnInputError) {
  EXPECT_THROW(loadScene("/nonexistent/scene.yaml"), InputError);
}

TEST(Scene, ThreeDimensionalSceneNeedsWidthAndSphere) {
  std::string s = edit("dimension: 2d", "dimension: 3d");
  EXPECT_NE(errorOf(s).find("geometry.width"), std::string::npos);
  s.replace(s.find("span: 100 mm"), 12, "span: 100 mm\n  width: 80 mm");
  s.replace(s.find("element_size: 0.1 mm}"), 21, "element_size: 1 mm}");
  EXPECT_NE(errorOf(s).find("impactor.shape"), std::string::npos);
  s.replace(s.find("shape: cylinder"), 15, "shape: sphere");
  s.replace(s.find("gap: 0.05 mm"), 12, "gap: 0.05 mm\n  impact_point: [0 mm, 0 mm]");
  const Scene sc = parse(s);
  EXPECT_EQ(sc.geometry.formulation, Formulation::Solid);
  EXPECT_DOUBLE_EQ(sc.geometry.width, 0.08);
}

TEST(Scene, EveryExampleParses) {
  for (const char* name : {"laminate_2d_ball.yaml", "laminate_3d_plate.yaml"}) {
    const std::string path = std::string(FDEM_SOURCE_DIR) + "/examples/" + name;
    EXPECT_NO_THROW(loadScene(path)) << path;
  }
}

}  // namespace
}  // namespace fdem
