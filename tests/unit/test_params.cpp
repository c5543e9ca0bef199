// Input tables and the validating reader: values, defaults and bounds come out right, and every
// kind of bad input gives an InputError that names the file, line, key path, value and what was
// expected; misuse of the tables by fdem's own code is an InternalError.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>
// <signal.h> (pulled in by gtest) defines si_value as a macro, which breaks the parameter name
// of formatQuantity in units.hpp (until the header renames it).

#include <sys/stat.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "fdem/common/error.hpp"
#include "fdem/common/params.hpp"

namespace fdem {
namespace {

// A small scene-like schema: nested section, a list, a map, and one section used twice.
Schema testSchema() {
  std::vector<SectionSpec> sections;
  sections.push_back({"scene",
                      "A test scene.",
                      {
                          text("name", "Name of the case").req(),
                          text("description", "Free text"),
                          section("geometry", "geometry", "The laminate"),
                          map("materials", "material", "Materials by name"),
                          section("impactor", "impactor", "The impactor"),
                          section("solver", "solver", "Time stepping"),
                      }});
  sections.push_back(
      {"geometry",
       "Plate and plies.",
       {
           quantity("span", dim::kLength, "Plate extent").req().positive(),
           quantity("depth", dim::kLength, "Out-of-plane thickness").def("1 m").positive(),
           choice("formulation", {"plane_strain", "plane_stress"}, "2D model").def("plane_strain"),
           list("plies", "ply", "Layers from the top").req(),
       }});
  sections.push_back({"ply",
                      "One layer.",
                      {
                          text("name", "Ply name").req(),
                          text("material", "Material name").req(),
                          quantity("thickness", dim::kLength, "Ply thickness").req().positive(),
                          integer("min_elements", "Elements through the thickness")
                              .def("0")
                              .nonNegative()
                              .atMost(1000),
                      }});
  sections.push_back({"material",
                      "A material.",
                      {
                          choice("model", {"neo_hookean", "viscoelastic", "rigid"}, "Law").req(),
                          quantity("density", dim::kDensity, "Mass density").req().positive(),
                          quantity("youngs_modulus", dim::kStress, "E").positive(),
                          number("poisson_ratio", "nu").def("0.22").nonNegative().below(0.5),
                          section("fracture", "fracture", "Cohesive properties"),
                          section("bond", "fracture", "Interface bond"),
                      }});
  sections.push_back({"fracture",
                      "Cohesive law.",
                      {
                          quantity("tensile_strength", dim::kStress, "f_t").req().positive(),
                          quantity("fracture_energy", dim::kEnergyPerArea, "G_I").def("8 J/m2"),
                      }});
  sections.push_back({"impactor",
                      "The impactor.",
                      {
                          quantity("angle", dim::kAngle, "Tilt").def("0 deg"),
                          quantity("speed", dim::kVelocity, "Impact speed").nonNegative(),
                          boolean("rigid", "Rigid body").def("true"),
                          boolean("spin", "Spinning"),
                          quantityList("impact_point", dim::kLength, "Where").def("[0 m]"),
                          textList("tags", "Labels"),
                      }});
  sections.push_back({"solver",
                      "Time stepping.",
                      {
                          quantity("end_time", dim::kTime, "Simulated time").req().positive(),
                          quantity("time_step", dim::kTime, "User dt").positive(),
                          number("safety", "dt factor").def("0.9").positive().atMost(1.0),
                          integer("threads", "0: all").def("0").nonNegative().atMost(1024),
                          number("gain", "A factor"),
                          integer("seed", "Random seed").atLeast(0).atMost(4294967295.0),
                          integer("cells", "A count above 2^53").atLeast(1).atMost(9.0e18),
                          choice("mode", {"fast", "exact"}, "Without a default"),
                      }});
  return Schema("scene", std::move(sections));
}

const Schema& schema() {
  static const Schema s = testSchema();
  return s;
}

const char* const kGoodScene = R"(name: test
geometry:
  span: 200 mm
  plies:
    - name: top
      material: glass
      thickness: 3 mm
    - name: interlayer
      material: pvb
      thickness: 0.76 mm
      min_elements: 3
materials:
  pvb:
    model: viscoelastic
    density: 1100 kg/m3
  glass:
    model: neo_hookean
    density: 2500 kg/m3
    youngs_modulus: 72 GPa
    fracture:
      tensile_strength: 45 MPa
solver:
  end_time: 200 us
  threads: 2
impactor:
  angle: 30 deg
  speed: 39.6 m/s
  impact_point: [1 mm, 2 mm]
  tags: [a, b]
)";

SectionReader rootOf(const InputDocument& doc) {
  return SectionReader(doc, schema());
}

// Reads every key the test schema has, as fdem's scene parser would.
void readAll(const InputDocument& doc) {
  const SectionReader root = rootOf(doc);
  root.text("name");
  const SectionReader geometry = root.section("geometry");
  geometry.quantity("span");
  geometry.quantity("depth");
  geometry.choice("formulation");
  for (const SectionReader& ply : geometry.list("plies")) {
    ply.text("name");
    ply.text("material");
    ply.quantity("thickness");
    ply.integer("min_elements");
  }
  for (const auto& [name, m] : root.map("materials")) {
    m.choice("model");
    m.quantity("density");
    m.optionalQuantity("youngs_modulus");
    m.number("poisson_ratio");
    if (m.has("fracture")) m.section("fracture").quantity("tensile_strength");
  }
  const SectionReader impactor = root.section("impactor");
  impactor.quantity("angle");
  impactor.optionalQuantity("speed");
  impactor.boolean("rigid");
  impactor.quantityList("impact_point");
  impactor.textList("tags");
  const SectionReader solver = root.section("solver");
  solver.quantity("end_time");
  solver.optionalQuantity("time_step");
  solver.number("safety");
  solver.integer("threads");
}

// Parses and reads `yaml`, expecting an InputError whose what() contains every part.
InputError expectInputError(const std::string& yaml, const std::vector<std::string>& parts) {
  try {
    readAll(InputDocument::fromString(yaml, "scene.yaml"));
  } catch (const InputError& e) {
    for (const std::string& part : parts) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
          << "message:\n"
          << e.what() << "\nexpected to contain: " << part;
    }
    return e;
  }
  ADD_FAILURE() << "no InputError for:\n" << yaml;
  return InputError("", "");
}

// kGoodScene with one line replaced (the first that contains `from`).
std::string edited(const std::string& from, const std::string& to) {
  std::string s = kGoodScene;
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

// ------------------------------------------------------------------------------------------------

TEST(InputErrorFormat, AllParts) {
  const InputError e({"scene.yaml", "geometry.plies[1].thickness", 12, 16}, "-1 mm", "a length > 0",
                     "use a positive value");
  EXPECT_STREQ(e.what(),
               "scene.yaml:12:16: geometry.plies[1].thickness: got '-1 mm', expected a length > 0\n"
               "  hint: use a positive value");
  EXPECT_EQ(e.where().line, 12);
  EXPECT_EQ(e.value(), "-1 mm");
  EXPECT_EQ(e.expected(), "a length > 0");
  EXPECT_EQ(e.hint(), "use a positive value");
}

TEST(InputErrorFormat, OptionalParts) {
  EXPECT_STREQ(InputError({"s.yaml", "a.b", 0, 0}, "x", "y").what(),
               "s.yaml: a.b: got 'x', expected y");
  EXPECT_STREQ(InputError({"s.yaml", "", 3, 1}, "x", "y").what(),
               "s.yaml:3:1: got 'x', expected y");
  EXPECT_STREQ(InputError({"s.yaml", "a.b", 3, 1}, "", "a length (m)").what(),
               "s.yaml:3:1: a.b: missing; expected a length (m)");
  EXPECT_STREQ(InputError("s.yaml", "cannot read the file: no such file").what(),
               "s.yaml: cannot read the file: no such file");
}

// A value of any length is quoted in 80 characters and its size: a 31 MB value once made a 31 MB
// stderr line. Bytes that are not UTF-8 are written as \xNN, so the message itself is UTF-8.
TEST(InputErrorFormat, EchoedValuesAreCutAndEscaped) {
  const std::string huge(1000000, 'm');
  const InputError e({"s.yaml", "a.b", 3, 1}, huge, "a length", "unknown unit '" + huge + "'");
  const std::string what = e.what();
  EXPECT_LT(what.size(), 2300u);  // the hint's far larger bound, 2000 characters
  EXPECT_NE(what.find("got '" + std::string(80, 'm') + "\xE2\x80\xA6 (1000000 bytes)'"),
            std::string::npos)
      << what.substr(0, 200);
  EXPECT_EQ(e.value(), huge);  // kept whole for callers that rethrow it
  EXPECT_STREQ(InputError({"s.yaml", "a", 0, 0}, "out\xE9r", "UTF-8 text").what(),
               "s.yaml: a: got 'out\\xE9r', expected UTF-8 text");
  EXPECT_EQ(firstInvalidUtf8(InputError({"s.yaml", "a", 0, 0}, "\xFF\xFE", "x").what()),
            std::string_view::npos);
  // Short values and UTF-8 text are left as they are; the cut counts characters, not bytes.
  EXPECT_EQ(echoedValue("4.76 mm"), "4.76 mm");
  EXPECT_EQ(echoedValue("\xC2\xB5m \xCE\xBC"), "\xC2\xB5m \xCE\xBC");
  EXPECT_EQ(echoedValue("\xC2\xB5\xC2\xB5\xC2\xB5", 2), "\xC2\xB5\xC2\xB5\xE2\x80\xA6 (6 bytes)");
}

TEST(InputErrorFormat, Utf8Validation) {
  EXPECT_EQ(firstInvalidUtf8(""), std::string_view::npos);
  EXPECT_EQ(firstInvalidUtf8("plain ascii"), std::string_view::npos);
  EXPECT_EQ(firstInvalidUtf8("d\xC3\xA9"
                             "bonding \xE2\x80\x94 \xF0\x9F\x94\xA8"),
            std::string_view::npos);
  EXPECT_EQ(firstInvalidUtf8("d\xE9"
                             "bonding"),
            1u);                                        // Latin-1 e acute
  EXPECT_EQ(firstInvalidUtf8("ab\x80"), 2u);            // a lone continuation byte
  EXPECT_EQ(firstInvalidUtf8("\xC0\xAF"), 0u);          // overlong '/'
  EXPECT_EQ(firstInvalidUtf8("\xE0\x80\xAF"), 0u);      // overlong, 3 bytes
  EXPECT_EQ(firstInvalidUtf8("x\xED\xA0\x80"), 1u);     // a UTF-16 surrogate
  EXPECT_EQ(firstInvalidUtf8("\xF4\x90\x80\x80"), 0u);  // above U+10FFFF
  EXPECT_EQ(firstInvalidUtf8("\xF5\x80\x80\x80"), 0u);
  EXPECT_EQ(firstInvalidUtf8("ok\xE2\x82"), 2u);                            // cut short at the end
  EXPECT_EQ(firstInvalidUtf8("\xF4\x8F\xBF\xBF"), std::string_view::npos);  // U+10FFFF itself
}

// ------------------------------------------------------------------------------------------------

TEST(SectionReader, ReadsValuesInSI) {
  const InputDocument doc = InputDocument::fromString(kGoodScene, "scene.yaml");
  const SectionReader root = rootOf(doc);
  EXPECT_EQ(root.text("name"), "test");
  const SectionReader geometry = root.section("geometry");
  EXPECT_DOUBLE_EQ(geometry.quantity("span"), 0.2);
  const std::vector<SectionReader> plies = geometry.list("plies");
  ASSERT_EQ(plies.size(), 2u);
  EXPECT_EQ(plies[1].text("name"), "interlayer");
  EXPECT_DOUBLE_EQ(plies[1].quantity("thickness"), 0.76e-3);
  EXPECT_EQ(plies[1].integer("min_elements"), 3);
  EXPECT_EQ(plies[1].keyPath(), "geometry.plies[1]");
  EXPECT_EQ(plies[1].keyPath("thickness"), "geometry.plies[1].thickness");

  const auto materials = root.map("materials");
  ASSERT_EQ(materials.size(), 2u);
  EXPECT_EQ(materials[0].first, "pvb");  // file order, not sorted
  EXPECT_EQ(materials[1].first, "glass");
  EXPECT_EQ(materials[1].second.keyPath(), "materials.glass");
  EXPECT_DOUBLE_EQ(materials[1].second.quantity("density"), 2500.0);
  EXPECT_DOUBLE_EQ(materials[1].second.quantity("youngs_modulus"), 72e9);
  EXPECT_DOUBLE_EQ(materials[1].second.section("fracture").quantity("tensile_strength"), 45e6);
  EXPECT_FALSE(materials[0].second.optionalQuantity("youngs_modulus").has_value());

  const SectionReader impactor = root.section("impactor");
  EXPECT_NEAR(impactor.quantity("angle"), std::numbers::pi / 6.0, 1e-15);
  EXPECT_DOUBLE_EQ(*impactor.optionalQuantity("speed"), 39.6);
  const std::vector<double> point = impactor.quantityList("impact_point");
  ASSERT_EQ(point.size(), 2u);
  EXPECT_DOUBLE_EQ(point[0], 1e-3);
  EXPECT_DOUBLE_EQ(point[1], 2e-3);
  EXPECT_EQ(impactor.textList("tags"), (std::vector<std::string>{"a", "b"}));

  const SectionReader solver = root.section("solver");
  EXPECT_DOUBLE_EQ(solver.quantity("end_time"), 200e-6);
  EXPECT_EQ(solver.integer("threads"), 2);
  EXPECT_TRUE(solver.has("end_time"));
  EXPECT_FALSE(solver.has("time_step"));
  EXPECT_EQ(solver.rawValue("end_time"), "200 us");
  EXPECT_NO_THROW(readAll(doc));
}

TEST(SectionReader, AppliesDefaults) {
  const InputDocument doc = InputDocument::fromString(kGoodScene, "scene.yaml");
  const SectionReader root = rootOf(doc);
  const SectionReader geometry = root.section("geometry");
  EXPECT_DOUBLE_EQ(geometry.quantity("depth"), 1.0);
  EXPECT_EQ(geometry.choice("formulation"), "plane_strain");
  EXPECT_EQ(geometry.list("plies")[0].integer("min_elements"), 0);
  const auto materials = root.map("materials");
  EXPECT_DOUBLE_EQ(materials[0].second.number("poisson_ratio"), 0.22);
  EXPECT_DOUBLE_EQ(materials[1].second.section("fracture").quantity("fracture_energy"), 8.0);
  const SectionReader impactor = root.section("impactor");
  EXPECT_TRUE(impactor.boolean("rigid"));
  EXPECT_FALSE(impactor.boolean("spin"));  // no default: off
  const SectionReader solver = root.section("solver");
  EXPECT_DOUBLE_EQ(solver.number("safety"), 0.9);
  EXPECT_FALSE(solver.optionalQuantity("time_step").has_value());
  EXPECT_FALSE(solver.optionalNumber("gain").has_value());
  EXPECT_FALSE(solver.optionalInteger("seed").has_value());
  EXPECT_FALSE(root.optionalText("description").has_value());
}

TEST(SectionReader, AbsentOrEmptySectionGivesDefaults) {
  const std::string yaml = "name: x\nimpactor:\nsolver:\n  end_time: 1 ms\n";
  const InputDocument doc = InputDocument::fromString(yaml, "scene.yaml");
  const SectionReader root = rootOf(doc);
  const SectionReader impactor = root.section("impactor");  // null value
  EXPECT_FALSE(root.has("impactor"));
  EXPECT_DOUBLE_EQ(impactor.quantity("angle"), 0.0);
  EXPECT_EQ(impactor.quantityList("impact_point"), (std::vector<double>{0.0}));
  EXPECT_TRUE(impactor.textList("tags").empty());
  EXPECT_TRUE(root.map("materials").empty());
  // An absent section still reports its required keys.
  try {
    root.section("geometry");
    FAIL() << "missing required keys of an absent section were not reported";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().key_path, "geometry.span");
    EXPECT_NE(std::string(e.what()).find("geometry.span: missing; expected a length (m) > 0"),
              std::string::npos)
        << e.what();
  }
}

TEST(SectionReader, UnknownKeySuggestsTheNearest) {
  const InputError e = expectInputError(edited("  span: 200 mm", "  spna: 200 mm"),
                                        {"scene.yaml:3:3: geometry.spna: got 'spna', expected one "
                                         "of the keys of geometry: span, depth, formulation, plies",
                                         "hint: did you mean 'span'?"});
  EXPECT_EQ(e.hint(), "did you mean 'span'?");
  EXPECT_EQ(e.where().line, 3);
}

TEST(SectionReader, UnknownTopLevelKey) {
  expectInputError(std::string(kGoodScene) + "solvr:\n  x: 1\n",
                   {"scene.yaml:30:1: solvr:", "one of the keys of the top level: name,",
                    "did you mean 'solver'?"});
  // Nothing near: no hint.
  const InputError e =
      expectInputError(std::string(kGoodScene) + "zzzzzzzzzz: 1\n", {"zzzzzzzzzz"});
  EXPECT_TRUE(e.hint().empty());
}

TEST(SectionReader, UnknownKeyInAListElementAndMapEntry) {
  expectInputError(
      edited("      min_elements: 3", "      min_elemnts: 3"),
      {"scene.yaml:11:7: geometry.plies[1].min_elemnts", "did you mean 'min_elements'?"});
  expectInputError(edited("    youngs_modulus: 72 GPa", "    young_modulus: 72 GPa"),
                   {"materials.glass.young_modulus", "did you mean 'youngs_modulus'?"});
}

TEST(SectionReader, MissingRequiredKey) {
  const InputError e = expectInputError(
      edited("      thickness: 0.76 mm\n", ""),
      {"geometry.plies[1].thickness: missing; expected a length (m) > 0", "hint: Ply thickness"});
  EXPECT_EQ(e.value(), "");
  EXPECT_EQ(e.where().key_path, "geometry.plies[1].thickness");
  EXPECT_GT(e.where().line, 0);
  expectInputError(edited("name: test\n", ""), {"name: missing; expected a text"});
  expectInputError(edited("    density: 1100 kg/m3\n", ""), {"materials.pvb.density: missing"});
  // A key with an empty value is missing too.
  expectInputError(edited("  span: 200 mm", "  span:"), {"scene.yaml:3:3: geometry.span: missing"});
}

TEST(SectionReader, BoundsAreChecked) {
  const InputError e = expectInputError(
      edited("thickness: 0.76 mm", "thickness: -1 mm"),
      {"scene.yaml:10:18: geometry.plies[1].thickness: got '-1 mm', expected a length (m) > 0"});
  EXPECT_EQ(e.where().column, 18);
  expectInputError(edited("  span: 200 mm", "  span: 0"),
                   {"geometry.span: got '0', expected a length (m) > 0"});
  expectInputError(
      edited("    model: viscoelastic\n", "    model: viscoelastic\n    poisson_ratio: 0.5\n"),
      {"materials.pvb.poisson_ratio: got '0.5', expected a plain number >= 0 and < 0.5"});
  expectInputError(edited("  threads: 2", "  threads: -1"),
                   {"solver.threads: got '-1', expected an integer >= 0"});
  expectInputError(edited("  threads: 2", "  threads: 2\n  safety: 1.5"),
                   {"solver.safety: got '1.5', expected a plain number > 0 and <= 1"});
  expectInputError(edited("  speed: 39.6 m/s", "  speed: -1 m/s"),
                   {"impactor.speed: got '-1 m/s', expected a velocity (m/s) >= 0"});
  // The bounds are inclusive where they say so.
  const InputDocument doc =
      InputDocument::fromString(edited("  threads: 2", "  threads: 0\n  safety: 1"), "scene.yaml");
  EXPECT_DOUBLE_EQ(rootOf(doc).section("solver").number("safety"), 1.0);
  EXPECT_EQ(rootOf(doc).section("solver").integer("threads"), 0);
}

TEST(SectionReader, WrongTypesAndUnits) {
  const InputError e = expectInputError(
      edited("  span: 200 mm", "  span: 3 GPa"),
      {"scene.yaml:3:9: geometry.span: got '3 GPa', expected a length (m) > 0 such as '4.76 mm'",
       "hint: '3 GPa' is a stress (Pa), expected a length (m)"});
  EXPECT_EQ(e.value(), "3 GPa");
  expectInputError(edited("  span: 200 mm", "  span: 200 mmm"),
                   {"geometry.span: got '200 mmm'", "unknown unit 'mmm'"});
  expectInputError(edited("  span: 200 mm", "  span: [1, 2]"),
                   {"geometry.span: got '[1, 2]', expected a length (m)"});
  expectInputError(edited("  span: 200 mm", "  span: {a: 1}"), {"geometry.span: got '{a: 1}'"});
  expectInputError(edited("  threads: 2", "  threads: two"),
                   {"solver.threads: got 'two', expected an integer"});
  expectInputError(edited("  threads: 2", "  threads: 2.5"),
                   {"solver.threads: got '2.5', expected an integer"});
  expectInputError(edited("  threads: 2", "  threads: 2 threads"),
                   {"solver.threads: got '2 threads'"});
  expectInputError(edited("  threads: 2", "  threads: 2\n  safety: 0.5 mm"),
                   {"solver.safety: got '0.5 mm', expected a plain number", "without a unit"});
  expectInputError(edited("  threads: 2", "  threads: 2\n  safety: .inf"),
                   {"solver.safety: got '.inf'"});
  expectInputError(edited("  angle: 30 deg", "  angle: 30 deg\n  rigid: maybe"),
                   {"impactor.rigid: got 'maybe', expected true or false"});
  expectInputError(edited("  tags: [a, b]", "  tags: [a, [b]]"),
                   {"impactor.tags[1]: got '[b]', expected a text"});
  expectInputError("name: x\ngeometry: flat\n",
                   {"scene.yaml:2:11: geometry: got 'flat', expected a mapping of keys"});
  expectInputError("name: x\ngeometry: [1, 2]\n", {"geometry: got '[1, 2]', expected a mapping"});
  expectInputError(edited("      min_elements: 3", "      min_elements: 3\n    - just text"),
                   {"geometry.plies[2]: got 'just text', expected a mapping"});
}

TEST(SectionReader, PlainIntegersAndExponents) {
  const InputDocument doc =
      InputDocument::fromString(edited("  threads: 2", "  threads: 1e2"), "s.yaml");
  EXPECT_EQ(rootOf(doc).section("solver").integer("threads"), 100);
}

// Integers are read in 64 bits and checked against the table before anything narrows them:
// 4294967297 was read as 1 by a 32-bit int after validation.
TEST(SectionReader, IntegersAreCheckedInSixtyFourBits) {
  const auto solver = [](const std::string& line) {
    return InputDocument::fromString(edited("  threads: 2", "  threads: 2\n" + line), "s.yaml");
  };
  expectInputError(edited("  threads: 2", "  threads: 4294967296"),
                   {"solver.threads: got '4294967296', expected an integer >= 0 and <= 1024"});
  expectInputError(edited("  threads: 2", "  threads: 99999999999999999999"),
                   {"solver.threads: got '99999999999999999999', expected an integer >= 0 and "
                    "<= 1024"});
  expectInputError(edited("  threads: 2", "  threads: -9223372036854775809"),
                   {"solver.threads: got '-9223372036854775809'"});
  expectInputError(edited("  threads: 2", "  threads: 1e300"), {"solver.threads: got '1e300'"});
  // Bounds print as integers, not as 4.29497e+09.
  try {
    rootOf(solver("  seed: 4294967296")).section("solver").optionalInteger("seed");
    FAIL() << "2^32 passed a bound of 2^32 - 1";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected an integer >= 0 and <= 4294967295"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(*rootOf(solver("  seed: 4294967295")).section("solver").optionalInteger("seed"),
            4294967295);
  // Digits are read exactly: 2^53 + 1 is no double, and a double would round it to 2^53.
  EXPECT_EQ(*rootOf(solver("  cells: 9007199254740993")).section("solver").optionalInteger("cells"),
            std::int64_t{9007199254740993});
  // integer32() for a key whose bounds fit an int; a table allowing more is fdem's own bug.
  EXPECT_EQ(rootOf(solver("")).section("solver").integer32("threads"), 2);
  EXPECT_THROW(rootOf(solver("  seed: 3")).section("solver").optionalInteger32("seed"),
               InternalError);
}

// `{speed: 39,6 m/s}` is `speed: 39` and a key `6 m/s` to YAML: the message names the key the
// user meant and says to write a decimal point.
TEST(SectionReader, DecimalCommaGetsAHint) {
  const InputError e = expectInputError(
      edited("impactor:\n  angle: 30 deg\n  speed: 39.6 m/s\n  impact_point: [1 mm, 2 mm]\n  tags: "
             "[a, b]\n",
             "impactor: {angle: 30 deg, speed: 39,6 m/s}\n"),
      {"scene.yaml:25:34: ",
       "impactor.speed: got '39,6 m/s', expected a number with a decimal point",
       "hint: use a decimal point: 39.6 m/s"});
  EXPECT_EQ(e.where().key_path, "impactor.speed");
  // In block style the value stays whole and the unit parser says the same.
  expectInputError(edited("  speed: 39.6 m/s", "  speed: 39,6 m/s"),
                   {"impactor.speed: got '39,6 m/s'", "use a decimal point: 39.6 m/s"});
  // An unknown key after a value that is no bare integer is only an unknown key.
  const InputError other =
      expectInputError(edited("  speed: 39.6 m/s", "  speed: 39.6 m/s\n  6 m/s: 1"),
                       {"impactor.6 m/s: got '6 m/s', expected one of the keys of impactor"});
  EXPECT_EQ(other.hint().find("decimal point"), std::string::npos);
}

TEST(SectionReader, BareAngleNeedsAUnit) {
  const InputError e = expectInputError(edited("  angle: 30 deg", "  angle: 30"),
                                        {"impactor.angle: got '30', expected an angle (rad)",
                                         "hint: an angle needs a unit ('30 deg' or '0.52 rad')"});
  EXPECT_EQ(e.hint(), "an angle needs a unit ('30 deg' or '0.52 rad')");
  const InputDocument doc =
      InputDocument::fromString(edited("  angle: 30 deg", "  angle: 0"), "s.yaml");
  EXPECT_EQ(rootOf(doc).section("impactor").quantity("angle"), 0.0);
}

TEST(SectionReader, ChoiceMustBeOneOfTheNames) {
  const InputError e = expectInputError(
      edited("    model: viscoelastic", "    model: viscoelastik"),
      {"scene.yaml:14:12: materials.pvb.model: got 'viscoelastik', expected one of: neo_hookean, "
       "viscoelastic, rigid",
       "hint: did you mean 'viscoelastic'?"});
  EXPECT_EQ(e.where().line, 14);
  // Case-sensitive.
  expectInputError(edited("    model: viscoelastic", "    model: Rigid"),
                   {"got 'Rigid'", "did you mean 'rigid'?"});
}

TEST(SectionReader, QuantityListElements) {
  const InputError e =
      expectInputError(edited("[1 mm, 2 mm]", "[1 mm, 2 GPa]"),
                       {"scene.yaml:28:24: impactor.impact_point[1]: got '2 GPa'"});
  EXPECT_EQ(e.where().key_path, "impactor.impact_point[1]");
  // A single scalar is a list of one.
  const InputDocument doc = InputDocument::fromString(edited("[1 mm, 2 mm]", "5 mm"), "s.yaml");
  const std::vector<double> point = rootOf(doc).section("impactor").quantityList("impact_point");
  ASSERT_EQ(point.size(), 1u);
  EXPECT_DOUBLE_EQ(point[0], 5e-3);
  const InputDocument tags = InputDocument::fromString(edited("[a, b]", "solo"), "s.yaml");
  EXPECT_EQ(rootOf(tags).section("impactor").textList("tags"), (std::vector<std::string>{"solo"}));
}

TEST(SectionReader, ListAndMapShapesAreChecked) {
  expectInputError("name: x\ngeometry:\n  span: 1 m\n  plies: 3\n",
                   {"scene.yaml:4:10: geometry.plies: got '3', expected a list of mappings"});
  expectInputError("name: x\ngeometry:\n  span: 1 m\n  plies:\n    name: top\n",
                   {"geometry.plies: got '{name: top}', expected a list of mappings"});
  expectInputError("name: x\ngeometry:\n  span: 1 m\n  plies: []\nmaterials:\n  - glass\n",
                   {"materials: got '[glass]', expected a mapping of names to mappings"});
  expectInputError(edited("  pvb:\n", "  pvb: soft\n  pvb2:\n"),
                   {"materials.pvb: got 'soft', expected a mapping"});
}

TEST(SectionReader, DuplicateKeysAreRefused) {
  expectInputError(edited("  span: 200 mm", "  span: 200 mm\n  span: 300 mm"),
                   {"scene.yaml:4:3: geometry.span: got 'span', expected each key once (it is "
                    "already given at line 3)"});
}

TEST(SectionReader, ProgrammingErrorsAreInternal) {
  const InputDocument doc = InputDocument::fromString(kGoodScene, "scene.yaml");
  const SectionReader root = rootOf(doc);
  const SectionReader solver = root.section("solver");
  EXPECT_THROW(solver.quantity("no_such_key"), InternalError);
  EXPECT_THROW(solver.has("no_such_key"), InternalError);
  EXPECT_THROW(solver.text("end_time"), InternalError);       // a quantity read as text
  EXPECT_THROW(solver.quantity("threads"), InternalError);    // an integer read as a quantity
  EXPECT_THROW(root.list("geometry"), InternalError);         // a section read as a list
  EXPECT_THROW(solver.quantity("time_step"), InternalError);  // use optionalQuantity
  EXPECT_THROW(solver.number("gain"), InternalError);         // use optionalNumber
  EXPECT_THROW(solver.integer("seed"), InternalError);        // use optionalInteger
  EXPECT_THROW(solver.choice("mode"), InternalError);         // no default, not required
  EXPECT_THROW(root.text("description"), InternalError);      // use optionalText
  try {
    solver.quantity("time_step");
  } catch (const InternalError& e) {
    EXPECT_NE(std::string(e.what()).find("optionalQuantity"), std::string::npos) << e.what();
  }
}

TEST(SectionReader, LocateAndFail) {
  const InputDocument doc = InputDocument::fromString(kGoodScene, "scene.yaml");
  const SectionReader solver = rootOf(doc).section("solver");
  const InputLocation at = solver.locate("end_time");
  EXPECT_EQ(at.file, "scene.yaml");
  EXPECT_EQ(at.key_path, "solver.end_time");
  EXPECT_EQ(at.line, 23);
  EXPECT_EQ(at.column, 13);
  // An absent key: the section's position.
  EXPECT_EQ(solver.locate("time_step").line, 23);
  try {
    solver.fail("end_time", "something shorter");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "scene.yaml:23:13: solver.end_time: got '200 us', expected something shorter");
  }
  try {
    solver.failHere("", "end_time below time_step", "give a longer end_time");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().key_path, "solver");
    EXPECT_EQ(e.where().line, 23);
  }
}

// ------------------------------------------------------------------------------------------------

TEST(InputDocument, MalformedYamlNamesThePlace) {
  try {
    InputDocument::fromString("a: [1, 2\nb: 3\n", "bad.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, "bad.yaml");
    EXPECT_EQ(e.where().line, 2);
    EXPECT_NE(std::string(e.what()).find("bad.yaml:2:2: malformed YAML: "), std::string::npos)
        << e.what();
  }
}

// yaml-cpp's LoadAll loops for ever on a ',' outside any collection (found by fuzzing): refused,
// with the line of the ','. A ctest timeout is what catches a return of the hang.
TEST(InputDocument, StrayCommaIsMalformedNotAHang) {
  for (const char* text : {",", "  ,\n", "a: 1\n---\n,\n"}) {
    try {
      InputDocument::fromString(text, "comma.yaml");
      ADD_FAILURE() << "no InputError for: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("malformed YAML: a ',' outside any"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_EQ(InputDocument::fromString("a: [1, 2]\n", "fine.yaml").root()["a"].size(), 2U);
}

TEST(InputDocument, RootMustBeAMapping) {
  EXPECT_THROW(InputDocument::fromString("- a\n- b\n", "list.yaml"), InputError);
  EXPECT_THROW(InputDocument::fromString("just text\n", "scalar.yaml"), InputError);
  try {
    InputDocument::fromString("# only a comment\n", "empty.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("empty.yaml: the file is empty"), std::string::npos);
  }
}

// Every key and scalar is UTF-8, checked once when the document is read: a Latin-1 ply name used
// to pass validation and fail later in the JSON writer (exit 1).
TEST(InputDocument, RefusesTextThatIsNotUtf8) {
  const auto errorOf = [](const std::string& yaml) {
    try {
      InputDocument::fromString(yaml, "s.yaml");
    } catch (const InputError& e) {
      return std::pair<std::string, InputLocation>(e.what(), e.where());
    }
    ADD_FAILURE() << "no error for " << yaml;
    return std::pair<std::string, InputLocation>();
  };
  auto [what, where] = errorOf("name: x\ngeometry:\n  plies:\n    - {name: \"out\xE9r\"}\n");
  EXPECT_EQ(what,
            "s.yaml:4:14: geometry.plies[0].name: got 'out\\xE9r', expected UTF-8 text\n  hint: "
            "byte 4 of the value is 0xE9, which is not UTF-8; the file may be saved as Latin-1 or "
            "Windows-1252: save it as UTF-8");
  EXPECT_EQ(where.key_path, "geometry.plies[0].name");
  std::tie(what, where) = errorOf("materials:\n  gl\xE4ss: {density: 1}\n");
  EXPECT_EQ(where.key_path, "materials.gl\xE4ss");
  EXPECT_EQ(where.line, 2);
  EXPECT_NE(what.find("expected a key of UTF-8 text"), std::string::npos) << what;
  std::tie(what, where) = errorOf("tags: [a, \"b\xFF\"]\n");
  EXPECT_EQ(where.key_path, "tags[1]");
  // The first bad value in file order is the one named.
  std::tie(what, where) = errorOf("a: \"\xE9\"\nb: \"\xE9\"\n");
  EXPECT_EQ(where.key_path, "a");
  // A YAML escape is UTF-8 once parsed: "\\xe9" is U+00E9.
  EXPECT_NO_THROW(InputDocument::fromString("name: \"d\\xe9\"\n", "s.yaml"));
  EXPECT_NO_THROW(InputDocument::fromString("name: d\xC3\xA9\n", "s.yaml"));
  // A tree edited in memory (a workflow case) is held to the same rule.
  YAML::Node tree = YAML::Load("name: x\n");
  tree["name"] = "out\xE9r";
  EXPECT_THROW(InputDocument::fromNode(tree, "case.yaml"), InputError);
}

// A file is one YAML document: `---\n---\nname: x` was called empty, and a second document
// was silently ignored.
TEST(InputDocument, HoldsOneYamlDocument) {
  try {
    InputDocument::fromString("---\n---\nname: x\n", "s.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "s.yaml:3:1: expected one YAML document, but the file holds 2 separated by '---' "
              "lines, and the first one is empty; a reader of one document would ignore the "
              "rest\n  hint: remove the extra '---' lines before the keys");
  }
  try {
    InputDocument::fromString("name: x\n---\nname: y\n---\n", "s.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s.yaml:3:1: expected one YAML document, but the file "
                                         "holds 3"),
              std::string::npos)
        << e.what();
  }
  // A leading '---' and empty documents after the only one hide nothing.
  EXPECT_NO_THROW(InputDocument::fromString("---\nname: x\n", "s.yaml"));
  EXPECT_NO_THROW(InputDocument::fromString("name: x\n---\n", "s.yaml"));
}

// Aliases can make a small file expand to billions of values; the reader stops at a bound.
TEST(InputDocument, AliasExpansionIsBounded) {
  std::string yaml = "l0: &l0 [x, x, x, x, x, x, x, x, x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level <= 6; ++level) {  // 16^7 = 268 million values
    yaml += fmt::format("l{}: &l{} [", level, level);
    for (int k = 0; k < 16; ++k) yaml += fmt::format("{}*l{}", k ? ", " : "", level - 1);
    yaml += "]\n";
  }
  try {
    InputDocument::fromString(yaml, "bomb.yaml");
    FAIL() << "an alias bomb was read whole";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("YAML aliases"), std::string::npos) << e.what();
  }
}

// Only regular files of at most 16 MiB are read: /dev/zero read until memory ran out, and a FIFO
// blocked forever.
TEST(InputDocument, RefusesFilesThatAreNotRegularOrTooLarge) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("fdem_test_params_files_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto message = [](const std::string& path) {
    try {
      InputDocument::load(path);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(message("/dev/zero"),
            "/dev/zero: cannot read the file: it is a character device, not a regular file");
  const std::string fifo = (dir / "fifo.yaml").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(message(fifo), fifo +
                               ": cannot read the file: it is a FIFO (named pipe), not a regular "
                               "file");
  EXPECT_EQ(message(dir.string()), dir.string() + ": cannot read the file: it is a directory");
  const std::filesystem::path big = dir / "big.yaml";
  { std::ofstream(big) << "name: x\n"; }
  std::filesystem::resize_file(big, kMaxInputFileBytes + 1);  // sparse: no disk used
  EXPECT_EQ(message(big.string()), big.string() +
                                       ": cannot read the file: it has 16777217 bytes, "
                                       "more than the limit of 16 MiB");
  std::filesystem::resize_file(big, 8);
  EXPECT_EQ(message(big.string()), "(no error)");
  std::filesystem::remove_all(dir);
}

TEST(InputDocument, LoadsFilesAndNamesMissingOnes) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "fdem_test_params";
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "scene.yaml";
  {
    std::ofstream out(file);
    out << kGoodScene;
  }
  const InputDocument doc = InputDocument::load(file.string());
  EXPECT_EQ(doc.path(), file.string());
  EXPECT_EQ(rootOf(doc).text("name"), "test");
  try {
    rootOf(doc).section("geometry").list("plies")[0].fail("thickness", "x");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, file.string());
  }
  const std::string missing = (dir / "missing.yaml").string();
  try {
    InputDocument::load(missing);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), missing + ": cannot read the file: no such file");
  }
  EXPECT_THROW(InputDocument::load(dir.string()), InputError);  // a directory
  std::filesystem::remove_all(dir);
}

// ------------------------------------------------------------------------------------------------

TEST(Schema, RefusesBadTables) {
  const auto one = [](SectionSpec s) {
    std::vector<SectionSpec> v;
    v.push_back(std::move(s));
    return v;
  };
  // Duplicate section id.
  std::vector<SectionSpec> twice = one({"a", "", {number("x", "")}});
  twice.push_back({"a", "", {}});
  EXPECT_THROW(Schema("a", twice), InternalError);
  EXPECT_THROW(Schema("root", one({"a", "", {}})), InternalError);  // no root
  EXPECT_THROW(Schema("a", one({"a", "", {section("s", "nowhere", "")}})), InternalError);
  EXPECT_THROW(Schema("a", one({"a", "", {number("x", ""), number("x", "")}})), InternalError);
  EXPECT_THROW(Schema("a", one({"a", "", {quantity("x", dim::kLength, "").def("3 GPa")}})),
               InternalError);
  EXPECT_THROW(
      Schema("a", one({"a", "", {quantity("x", dim::kLength, "").def("-1 m").positive()}})),
      InternalError);
  EXPECT_THROW(Schema("a", one({"a", "", {choice("c", {"p", "q"}, "").def("r")}})), InternalError);
  EXPECT_THROW(Schema("a", one({"a", "", {integer("i", "").def("1.5").atMost(2)}})), InternalError);
  // An integer without an upper bound could be cut when narrowed: the table must give one.
  EXPECT_THROW(Schema("a", one({"a", "", {integer("i", "").atLeast(0)}})), InternalError);
  EXPECT_THROW(Schema("a", one({"a", "", {integer("i", "").atMost(10)}})), InternalError);
  EXPECT_NO_THROW(Schema("a", one({"a", "", {integer("i", "").atLeast(0).atMost(10)}})));
  const Schema ok("a", one({"a", "", {number("x", "")}}));
  EXPECT_EQ(ok.root().id, "a");
  EXPECT_THROW(ok.section("b"), InternalError);
  EXPECT_NE(ok.root().find("x"), nullptr);
  EXPECT_EQ(ok.root().find("y"), nullptr);
}

TEST(Schema, BuildersFillTheSpec) {
  const ParamSpec q = quantity("t", dim::kLength, "thickness").req().positive();
  EXPECT_EQ(q.kind, ParamKind::Quantity);
  EXPECT_EQ(q.dimension, dim::kLength);
  EXPECT_TRUE(q.required);
  EXPECT_EQ(q.lower, 0.0);
  EXPECT_FALSE(q.lower_inclusive);
  const ParamSpec c = choice("c", {"a", "b"}, "m");
  EXPECT_EQ(c.kind, ParamKind::Choice);
  EXPECT_EQ(c.choices, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(map("m", "mat", "").element_section, "mat");
  EXPECT_EQ(list("l", "ply", "").kind, ParamKind::List);
  EXPECT_EQ(textList("l", "").kind, ParamKind::StringList);
  EXPECT_EQ(quantityList("l", dim::kTime, "").dimension, dim::kTime);
}

TEST(Schema, MarkdownListsEveryKeyWithItsPath) {
  const std::string md = schema().markdown();
  for (const char* key : {"`name`",
                          "`description`",
                          "`geometry`",
                          "`materials`",
                          "`impactor`",
                          "`solver`",
                          "`geometry.span`",
                          "`geometry.depth`",
                          "`geometry.formulation`",
                          "`geometry.plies`",
                          "`geometry.plies[].name`",
                          "`geometry.plies[].material`",
                          "`geometry.plies[].thickness`",
                          "`geometry.plies[].min_elements`",
                          "`materials.<name>.model`",
                          "`materials.<name>.density`",
                          "`materials.<name>.youngs_modulus`",
                          "`materials.<name>.poisson_ratio`",
                          "`materials.<name>.fracture.tensile_strength`",
                          "`materials.<name>.fracture.fracture_energy`",
                          "`impactor.angle`",
                          "`impactor.speed`",
                          "`impactor.rigid`",
                          "`impactor.impact_point`",
                          "`impactor.tags`",
                          "`solver.end_time`",
                          "`solver.time_step`",
                          "`solver.safety`",
                          "`solver.threads`"}) {
    EXPECT_NE(md.find(std::string("| ") + key + " |"), std::string::npos) << key << "\n" << md;
  }
  EXPECT_NE(md.find("### (top level)"), std::string::npos);
  EXPECT_NE(md.find("### `geometry.plies[]`"), std::string::npos);
  EXPECT_NE(md.find("### `materials.<name>`"), std::string::npos);
  EXPECT_NE(md.find("| `geometry.span` | quantity | m | required | Plate extent (> 0) |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| `geometry.depth` | quantity | m | `1 m` | Out-of-plane thickness (> 0) |"),
            std::string::npos);
  EXPECT_NE(md.find("| `geometry.formulation` | one of: plane_strain, plane_stress |  | "
                    "`plane_strain` |"),
            std::string::npos);
  EXPECT_NE(md.find("| `materials.<name>.density` | quantity | kg/m3 | required |"),
            std::string::npos);
  EXPECT_NE(md.find("| `impactor.impact_point` | list of quantities | m |"), std::string::npos);
  EXPECT_NE(md.find("| `solver.time_step` | quantity | s | \xE2\x80\x94 |"), std::string::npos);
  EXPECT_NE(md.find("(>= 0 and < 0.5)"), std::string::npos);
  // The fracture section is printed once, under its first path, naming the other.
  const std::size_t first = md.find("### `materials.<name>.fracture`");
  EXPECT_NE(first, std::string::npos);
  EXPECT_EQ(md.find("### `materials.<name>.fracture`", first + 1), std::string::npos);
  EXPECT_EQ(md.find("### `materials.<name>.bond`"), std::string::npos);
  EXPECT_NE(md.find("Also used at `materials.<name>.bond`"), std::string::npos);
  // Sections appear depth-first: geometry, its plies, then materials.
  EXPECT_LT(md.find("### `geometry`"), md.find("### `geometry.plies[]`"));
  EXPECT_LT(md.find("### `geometry.plies[]`"), md.find("### `materials.<name>`"));
}

// ------------------------------------------------------------------------------------------------

TEST(Names, EditDistance) {
  EXPECT_EQ(editDistance("", ""), 0u);
  EXPECT_EQ(editDistance("abc", ""), 3u);
  EXPECT_EQ(editDistance("kitten", "sitting"), 3u);
  EXPECT_EQ(editDistance("span", "spna"), 2u);
  EXPECT_EQ(editDistance("Thickness", "thickness"), 0u);  // case-insensitive
  EXPECT_EQ(editDistance("flaw", "lawn"), 2u);
}

TEST(Names, NearestName) {
  const std::vector<std::string> names = {"thickness", "material", "name", "min_elements"};
  EXPECT_EQ(nearestName("thicknes", names), "thickness");
  EXPECT_EQ(nearestName("materail", names), "material");
  EXPECT_EQ(nearestName("nmae", names), "name");
  EXPECT_EQ(nearestName("xyzzy", names), std::nullopt);
  EXPECT_EQ(nearestName("anything", {}), std::nullopt);
  // Long words allow more edits (len/3).
  EXPECT_EQ(nearestName("minimum_elements", names), "min_elements");  // 4 edits <= 16/3
  EXPECT_EQ(nearestName("min_elemnts_x", names), "min_elements");     // 3 edits <= 13/3
  // Short words allow 2 edits only.
  EXPECT_EQ(nearestName("thick", names), std::nullopt);  // 4 edits
  // A "near" name that shares nothing with the word is no suggestion.
  EXPECT_EQ(nearestName("xy", {"ab"}), std::nullopt);
  // Ties go to the first candidate.
  EXPECT_EQ(nearestName("ab", {"ax", "bb"}), "ax");
}

}  // namespace
}  // namespace fdem
