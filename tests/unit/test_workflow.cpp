// Workflow files: sweep expansion (product, zip, linear and log ranges with units), case names,
// override paths checked against the scene schema, the strictness of every key, and which scene
// change re-runs which stage (the stage input hashes).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "fdem/workflows/workflow.hpp"
#include "fdem/workflows/workflow_run.hpp"

namespace fdem::workflows {
namespace {

// A pretend path beside tests/data/small_2d.yaml, so that `scene: small_2d.yaml` resolves.
const std::string kPath = std::string(FDEM_SOURCE_DIR) + "/tests/data/test_workflow.yaml";

Workflow parse(const std::string& text) {
  return parseWorkflow(text, kPath);
}

// The message of the InputError that parsing `text` throws (fails the test if none).
std::string errorOf(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return {};
}

std::vector<std::string> names(const Workflow& w) {
  std::vector<std::string> out;
  for (const Case& c : w.cases) out.push_back(c.name);
  return out;
}

TEST(WorkflowSweep, NoSweepIsOneBaseCase) {
  const Workflow w = parse("scene: small_2d.yaml\n");
  ASSERT_EQ(w.cases.size(), 1u);
  EXPECT_EQ(w.cases[0].name, "base");
  EXPECT_EQ(w.name, "test_workflow");
  EXPECT_EQ(w.stop_after, Stage::Post);
  EXPECT_TRUE(w.cases[0].assignments.empty());
}

TEST(WorkflowSweep, ProductVariesTheFirstParameterSlowest) {
  const Workflow w = parse(R"(scene: small_2d.yaml
sweep:
  parameters:
    materials.steel.E: ["100 GPa", "200 GPa"]
    impactor.velocity: ["5 m/s", "10 m/s", "20 m/s"]
)");
  ASSERT_EQ(w.cases.size(), 6u);
  EXPECT_EQ(w.cases[0].name, "steel.E=100GPa,impactor.velocity=5m_per_s");
  EXPECT_EQ(w.cases[1].name, "steel.E=100GPa,impactor.velocity=10m_per_s");
  EXPECT_EQ(w.cases[3].name, "steel.E=200GPa,impactor.velocity=5m_per_s");
  EXPECT_EQ(w.cases[5].name, "steel.E=200GPa,impactor.velocity=20m_per_s");
  ASSERT_EQ(w.cases[4].assignments.size(), 2u);
  EXPECT_DOUBLE_EQ(*w.cases[4].assignments[0].numeric_value, 200e9);
  EXPECT_DOUBLE_EQ(*w.cases[4].assignments[1].numeric_value, 10.0);
  // The case's scene has the values, SI after validation.
  const Scene s = validateCase(w, w.cases[4]);
  EXPECT_DOUBLE_EQ(s.material("steel").youngs_modulus, 200e9);
  EXPECT_DOUBLE_EQ(s.impactor.speed, 10.0);
}

TEST(WorkflowSweep, ZipPairsTheIthValues) {
  const Workflow w = parse(R"(scene: small_2d.yaml
sweep:
  combine: zip
  parameters:
    materials.steel.E: ["100 GPa", "200 GPa"]
    impactor.velocity: ["5 m/s", "10 m/s"]
)");
  EXPECT_EQ(names(w), (std::vector<std::string>{"steel.E=100GPa,impactor.velocity=5m_per_s",
                                                "steel.E=200GPa,impactor.velocity=10m_per_s"}));
  EXPECT_EQ(w.combine, Combine::Zip);
}

TEST(WorkflowSweep, ZipOfUnequalLengthsIsAnError) {
  const std::string e = errorOf(R"(scene: small_2d.yaml
sweep:
  combine: zip
  parameters:
    materials.steel.E: ["100 GPa", "200 GPa"]
    impactor.velocity: ["5 m/s", "10 m/s", "20 m/s"]
)");
  EXPECT_NE(e.find("sweep.combine"), std::string::npos) << e;
  EXPECT_NE(e.find("equal length"), std::string::npos) << e;
  EXPECT_NE(e.find("impactor.velocity has 3"), std::string::npos) << e;
  EXPECT_NE(e.find("test_workflow.yaml:3"), std::string::npos) << e;
}

TEST(WorkflowSweep, LinearRangeWithUnits) {
  const Workflow w = parse(R"(scene: small_2d.yaml
sweep:
  parameters:
    impactor.velocity: {from: "10 m/s", to: "30 m/s", steps: 5}
)");
  ASSERT_EQ(w.cases.size(), 5u);
  const double expected[] = {10, 15, 20, 25, 30};
  for (std::size_t i = 0; i < 5; ++i)
    EXPECT_NEAR(*w.cases[i].assignments[0].numeric_value, expected[i], 1e-12);
  EXPECT_EQ(w.cases[1].name, "impactor.velocity=15m_per_s");
  EXPECT_DOUBLE_EQ(validateCase(w, w.cases[3]).impactor.speed, 25.0);
}

TEST(WorkflowSweep, LogRangeFromMegaToGigaPascal) {
  const Workflow w = parse(R"(scene: small_2d.yaml
sweep:
  parameters:
    materials.steel.E: {from: "1 MPa", to: "1 GPa", steps: 4, scale: log}
)");
  EXPECT_EQ(names(w), (std::vector<std::string>{"steel.E=1MPa", "steel.E=10MPa", "steel.E=100MPa",
                                                "steel.E=1GPa"}));
  for (std::size_t i = 0; i < 4; ++i) {
    const double v = *w.cases[i].assignments[0].numeric_value;
    EXPECT_NEAR(v, std::pow(10.0, 6.0 + static_cast<double>(i)), 1e-6 * v);
  }
  // Uneven ratios are written with 6 significant digits, the same in name, scene and value.
  const Workflow odd = parse(R"(scene: small_2d.yaml
sweep:
  parameters:
    materials.steel.E: {from: "1 MPa", to: "10 MPa", steps: 4, scale: log}
)");
  EXPECT_EQ(odd.cases[1].assignments[0].text, "2.15443 MPa");
  EXPECT_EQ(odd.cases[1].name, "steel.E=2.15443MPa");
  EXPECT_DOUBLE_EQ(validateCase(odd, odd.cases[1]).material("steel").youngs_modulus, 2.15443e6);
}

TEST(WorkflowSweep, IntegerRangesMustGiveWholeNumbers) {
  const Workflow w = parse(R"(scene: small_2d.yaml
sweep:
  parameters:
    mesh.min_elements_through_ply: {from: 2, to: 4, steps: 3}
)");
  EXPECT_EQ(names(w), (std::vector<std::string>{"mesh.min_elements_through_ply=2",
                                                "mesh.min_elements_through_ply=3",
                                                "mesh.min_elements_through_ply=4"}));
  const std::string e = errorOf(R"(scene: small_2d.yaml
sweep:
  parameters:
    mesh.min_elements_through_ply: {from: 2, to: 4, steps: 4}
)");
  EXPECT_NE(e.find("whole numbers"), std::string::npos) << e;
}

TEST(WorkflowSweep, BadRanges) {
  const auto range = [](const std::string& key, const std::string& r) {
    return "scene: small_2d.yaml\nsweep:\n  parameters:\n    " + key + ": " + r + "\n";
  };
  struct Bad {
    std::string text, expect;
  };
  const Bad cases[] = {
      {range("impactor.velocity", "{from: 10 m/s, to: 10 m/s, steps: 3}"), "different from"},
      {range("impactor.velocity", "{from: 10 m/s, to: 20 m/s, steps: 1}"), "steps"},
      {range("impactor.velocity", "{from: 0 m/s, to: 20 m/s, steps: 3, scale: log}"), "> 0"},
      {range("impactor.velocity", "{from: 10 MPa, to: 20 m/s, steps: 3}"), "expected a velocity"},
      {range("impactor.velocity", "{from: 10 m/s, steps: 3}"), "velocity.to: missing"},
      {range("impactor.velocity", "{from: 1 m/s, to: 2 m/s, steps: 3, scale: cubic}"),
       "one of: linear, log"},
      {range("impactor.velocity", "{from: 1 m/s, to: 2 m/s, step: 3}"), "did you mean 'steps'"},
      {range("name", "{from: 1, to: 2, steps: 2}"), "numeric key"},
      {range("impactor.velocity", "[]"), "at least one value"},
      {range("impactor.velocity", "5 m/s"), "a list of values"},
      {range("impactor.velocity", "{from: 1 m/s, to: 2 m/s, steps: 1001}"),
       "steps: got '1001', expected an integer >= 2 and <= 1000"},
      {range("impactor.velocity", "{from: 1 m/s, to: 2 m/s, steps: 4294967298}"),
       "steps: got '4294967298', expected an integer >= 2 and <= 1000"},
  };
  for (const Bad& b : cases) {
    const std::string e = errorOf(b.text);
    EXPECT_NE(e.find(b.expect), std::string::npos) << b.text << "\n-> " << e;
    if (b.text.find("impactor.velocity") != std::string::npos) {
      EXPECT_NE(e.find("sweep.parameters.impactor.velocity"), std::string::npos) << e;
    }
  }
}

TEST(WorkflowNames, UniqueAndFilesystemSafe) {
  const Workflow w = parse(R"(scene: small_2d.yaml
sweep:
  parameters:
    impactor.gap: ["0.1 mm", "0.1mm", "100 um"]
)");
  EXPECT_EQ(names(w), (std::vector<std::string>{"impactor.gap=0.1mm", "impactor.gap=0.1mm_2",
                                                "impactor.gap=100um"}));
  for (const Case& c : w.cases) {
    EXPECT_EQ(c.name.find_first_of("/ \\\"'*?$"), std::string::npos) << c.name;
  }
  // The last two components of each path, a list element as key.index.
  const Workflow both = parse(R"(scene: small_2d.yaml
sweep:
  parameters:
    materials.glass.density: ["2500 kg/m3"]
    materials.steel.density: ["7800 kg/m3"]
    geometry.plies[outer].thickness: ["3 mm"]
)");
  EXPECT_EQ(both.cases[0].name,
            "glass.density=2500kg_per_m3,steel.density=7800kg_per_m3,plies.0.thickness=3mm");
}

TEST(WorkflowOverrides, AppliedBeforeValidation) {
  const Workflow w = parse(R"(scene: small_2d.yaml
overrides:
  materials.steel.E: "300 GPa"
  geometry.plies[inner].thickness: 4 mm
  solver.contact.friction: 0.3
  solver.time_step: 1 ns
)");
  const Scene s = validateCase(w, w.cases[0]);
  EXPECT_DOUBLE_EQ(s.material("steel").youngs_modulus, 300e9);
  EXPECT_DOUBLE_EQ(s.geometry.plies[2].thickness, 4e-3);
  EXPECT_DOUBLE_EQ(s.solver.contact.friction, 0.3);  // a section the scene does not have
  ASSERT_TRUE(s.solver.time_step);
  EXPECT_DOUBLE_EQ(*s.solver.time_step, 1e-9);
  EXPECT_EQ(w.overrides[1].path.text, "geometry.plies[2].thickness");
}

TEST(WorkflowOverrides, UnknownPathsAreErrorsNamingThem) {
  struct Bad {
    std::string path, expect;
  };
  const Bad cases[] = {
      {"materials.glas.E", "did you mean 'glass'"},
      {"solver.end_tme", "did you mean 'end_time'"},
      {"materials.glass.Young", "'materials.glass' has: model, density, E"},
      {"geometry.plies[5].thickness", "an index below 3"},
      {"geometry.plies[middle].thickness", "names: outer, interlayer, inner"},
      {"geometry.plies.thickness", "plies[0] or plies[<name>]"},
      {"solver[0].end_time", "not a list"},
      {"solver.end_time.value", "no keys below"},
      {"mesh..element_size", "empty key"},
      {"materials.unobtainium.E", "one of: glass, pvb, steel"},
  };
  for (const Bad& b : cases) {
    const std::string e = errorOf("scene: small_2d.yaml\noverrides:\n  " + b.path + ": 1\n");
    EXPECT_NE(e.find(b.path), std::string::npos) << e;
    EXPECT_NE(e.find(b.expect), std::string::npos) << b.path << " -> " << e;
    EXPECT_NE(e.find("test_workflow.yaml:3"), std::string::npos) << e;
  }
  // The same rule for sweep paths.
  const std::string e =
      errorOf("scene: small_2d.yaml\nsweep:\n  parameters:\n    impactor.velocty: [1 m/s]\n");
  EXPECT_NE(e.find("impactor.velocty"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'velocity'"), std::string::npos) << e;
}

// An index of 20 digits made std::stoul throw out of the reader ("internal failure: stoul", exit
// 1, no file or line): every index is an InputError at the line of its key path.
TEST(WorkflowOverrides, HugeIndicesAreInputErrors) {
  for (const std::string index :
       {"99999999999999999999", "18446744073709551616", "18446744073709551615", "3"}) {
    const std::string path = "geometry.plies[" + index + "].thickness";
    const std::string o = errorOf("scene: small_2d.yaml\noverrides:\n  " + path + ": 2 mm\n");
    EXPECT_NE(o.find("test_workflow.yaml:3:3: overrides." + path + ": got '" + path +
                     "', expected an index below 3 (the scene's 'geometry.plies' has 3 elements)"),
              std::string::npos)
        << o;
    const std::string s =
        errorOf("scene: small_2d.yaml\nsweep:\n  parameters:\n    " + path + ": [2 mm, 3 mm]\n");
    EXPECT_NE(s.find("test_workflow.yaml:4:5: sweep.parameters." + path), std::string::npos) << s;
    EXPECT_NE(s.find("an index below 3"), std::string::npos) << s;
  }
  // Leading zeros are still the index they spell.
  const Workflow w =
      parse("scene: small_2d.yaml\noverrides:\n  geometry.plies[0002].thickness: 2 mm\n");
  EXPECT_DOUBLE_EQ(validateCase(w, w.cases[0]).geometry.plies[2].thickness, 2e-3);
}

// Integers of a workflow are read in 64 bits and checked before they are narrowed; text that is
// not UTF-8 is refused when the file is read, before `fdem run` writes anything.
TEST(WorkflowFile, IntegersAndTextAreCheckedWhenRead) {
  std::string e = errorOf("scene: small_2d.yaml\nstages:\n  solve: {threads: 4294967296}\n");
  EXPECT_NE(e.find("test_workflow.yaml:3:20: stages.solve.threads: got '4294967296', expected an "
                   "integer >= 0 and <= 1024"),
            std::string::npos)
      << e;
  e = errorOf(
      "name: \"d\xE9"
      "bonding\"\nscene: small_2d.yaml\n");
  EXPECT_NE(e.find("test_workflow.yaml:1:7: name: got 'd\\xE9"
                   "bonding', expected UTF-8 text"),
            std::string::npos)
      << e;
  e = errorOf(
      "scene: \"sm\xE9"
      "ll_2d.yaml\"\n");
  EXPECT_NE(e.find("test_workflow.yaml:1:8: scene: got 'sm\\xE9"
                   "ll_2d.yaml', expected UTF-8 text"),
            std::string::npos)
      << e;
  // A value the workflow gives a scene key is checked as the scene's own would be.
  e = errorOf("scene: small_2d.yaml\noverrides:\n  geometry.plies[0].name: \"out\xE9r\"\n");
  EXPECT_NE(e.find("test_workflow.yaml:3:27: overrides.geometry.plies[0].name"), std::string::npos)
      << e;
  EXPECT_NE(e.find("expected UTF-8 text"), std::string::npos) << e;
  e = errorOf("scene: small_2d.yaml\noverrides:\n  solver.threads: 4294967296\n");
  EXPECT_NE(e.find("solver.threads: got '4294967296', expected an integer >= 0 and <= 1024"),
            std::string::npos)
      << e;
}

// A workflow or scene file that is not a regular file is refused before it is read.
TEST(WorkflowFile, OnlyRegularFilesAreRead) {
  try {
    loadWorkflow("/dev/zero");
    FAIL() << "read /dev/zero";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "/dev/zero: cannot read the file: it is a character device, not a regular file");
  }
  const std::string e = errorOf("scene: /dev/zero\n");
  EXPECT_NE(e.find("scene"), std::string::npos) << e;
}

TEST(WorkflowOverrides, BadValuesArePointedAtInTheWorkflow) {
  // The scene validation's message, at the workflow's line that sets the value.
  const std::string e = errorOf(R"(scene: small_2d.yaml
overrides:
  materials.steel.E: "-1 GPa"
)");
  EXPECT_NE(e.find("test_workflow.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("materials.steel.E: got '-1 GPa'"), std::string::npos) << e;
  // In a sweep, the case is named.
  const std::string s = errorOf(R"(scene: small_2d.yaml
sweep:
  parameters:
    impactor.velocity: ["5 m/s", "5 MPa"]
)");
  EXPECT_NE(s.find("test_workflow.yaml:4"), std::string::npos) << s;
  EXPECT_NE(s.find("case 'impactor.velocity=5MPa'"), std::string::npos) << s;
  // A value valid on its own that breaks a cross-check elsewhere in the scene.
  const std::string x = errorOf(R"(scene: small_2d.yaml
overrides:
  mesh.element_size: 0.1 mm
)");
  EXPECT_NE(x.find("impact_zone.element_size"), std::string::npos) << x;
}

TEST(WorkflowFile, StrictKeys) {
  struct Bad {
    std::string text, expect;
  };
  const Bad cases[] = {
      {"scene: small_2d.yaml\nsweeps: {}\n", "did you mean 'sweep'"},
      {"scene: missing.yaml\n", "looked for"},
      {"scene: [a, b]\n", "a scene file path or an inline scene mapping"},
      {"name: x\n", "scene: missing"},
      {"scene: small_2d.yaml\nstages: {stop_after: report}\n", "one of: mesh, solve, post"},
      {"scene: small_2d.yaml\nstages: {post: {histogram_bins: 0}}\n", "stages.post.histogram_bins"},
      {"scene: small_2d.yaml\nstages: {post: {colour: red}}\n", "stages.post.colour"},
      {"scene: small_2d.yaml\nstages: {solve: {threads: -1}}\n", "stages.solve.threads"},
      {"scene: small_2d.yaml\nsweep: {combine: zip}\n", "sweep.parameters"},
      {"scene: small_2d.yaml\nsweep: {parameters: {}}\n", "at least one scene key"},
      {"scene: small_2d.yaml\noverrides: [a]\n", "a mapping of scene key paths"},
      {"scene: small_2d.yaml\noverrides: {impactor.velocity: }\n", "a value for the scene key"},
      {"scene: small_2d.yaml\noverrides: {impactor: {velocity: 1 m/s}, impactor.velocity: 2 m/s}\n",
       "lies within 'impactor'"},
      {"scene: small_2d.yaml\noverrides: {impactor.velocity: 1 m/s}\nsweep: {parameters: "
       "{impactor.velocity: [1 m/s]}}\n",
       "set once"},
      {"scene: small_2d.yaml\noverrides: {post.render: false}\nstages: {post: {render: true}}\n",
       "set once"},
  };
  for (const Bad& b : cases) {
    const std::string e = errorOf(b.text);
    EXPECT_NE(e.find(b.expect), std::string::npos) << b.text << "-> " << e;
  }
}

TEST(WorkflowFile, InlineSceneAndStages) {
  std::ifstream in(std::string(FDEM_SOURCE_DIR) + "/tests/data/small_2d.yaml");
  std::string scene, line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') scene += "  " + line + "\n";
  const Workflow w = parse(
      "name: inline study\nstages:\n  stop_after: solve\n  solve: {threads: "
      "1}\n  post: {histogram_bins: 7}\nscene:\n" +
      scene);
  EXPECT_EQ(w.name, "inline study");
  EXPECT_TRUE(w.scene_file.empty());
  EXPECT_EQ(w.stop_after, Stage::Solve);
  EXPECT_EQ(w.solve_threads, 1);
  EXPECT_EQ(validateCase(w, w.cases[0]).post.histogram_bins, 7);
  // An error inside an inline scene points at the workflow file.
  std::string bad = scene;
  bad.replace(bad.find("span: 40 mm"), 11, "span: -4 mm");
  const std::string e = errorOf("scene:\n" + bad);
  EXPECT_NE(e.find("test_workflow.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("geometry.span"), std::string::npos) << e;
}

TEST(WorkflowFile, TellsAWorkflowFromAScene) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "fdem_test_workflow_detect";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "w.yaml") << "scene: s.yaml\n";
  EXPECT_TRUE(isWorkflowFile((dir / "w.yaml").string()));
  EXPECT_FALSE(isWorkflowFile(std::string(FDEM_SOURCE_DIR) + "/tests/data/small_2d.yaml"));
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// Which change re-runs which stage.

struct Hashes {
  std::string mesh, solve, post;
};

// The three hashes of the scene after `override_text` (YAML lines under `overrides:`), given
// the same mesh file and results (so that only the scene's own keys count).
Hashes hashesWith(const std::string& override_text) {
  const Workflow w =
      parse("scene: small_2d.yaml\n" +
            (override_text.empty() ? std::string() : "overrides:\n  " + override_text + "\n"));
  const YAML::Node tree = caseSceneTree(w, w.cases[0]);
  return {meshInputHash(tree), solveInputHash(tree, "mesh-sha"), postInputHash(tree, "run-sha")};
}

TEST(WorkflowHashes, AMaterialChangeRerunsSolveNotMesh) {
  const Hashes base = hashesWith("");
  const Hashes changed = hashesWith("materials.pvb.long_term_shear_modulus: 300 MPa");
  EXPECT_EQ(changed.mesh, base.mesh);
  EXPECT_NE(changed.solve, base.solve);
  // Post re-runs through its results, whose hash changes with every solve.
  EXPECT_EQ(changed.post, base.post);
  EXPECT_NE(postInputHash(YAML::Node(), "run-sha"), postInputHash(YAML::Node(), "other-run"));
}

TEST(WorkflowHashes, AMeshSizeChangeRerunsEverything) {
  const Hashes base = hashesWith("");
  const Hashes changed = hashesWith("mesh.element_size: 1 mm");
  EXPECT_NE(changed.mesh, base.mesh);
  EXPECT_NE(changed.solve, base.solve);  // even before its mesh file changes
  EXPECT_NE(solveInputHash(YAML::Node(), "mesh-sha"), solveInputHash(YAML::Node(), "other-mesh"));
}

TEST(WorkflowHashes, APostOptionRerunsOnlyPost) {
  const Hashes base = hashesWith("");
  const Hashes changed = hashesWith("post.histogram_bins: 7");
  EXPECT_EQ(changed.mesh, base.mesh);
  EXPECT_EQ(changed.solve, base.solve);
  EXPECT_NE(changed.post, base.post);
}

TEST(WorkflowHashes, WhatTheMesherReadsAndWhatItDoesNot) {
  const Hashes base = hashesWith("");
  EXPECT_EQ(hashesWith("impactor.velocity: 20 m/s").mesh, base.mesh);
  EXPECT_NE(hashesWith("impactor.velocity: 20 m/s").solve, base.solve);
  EXPECT_NE(hashesWith("impactor.radius: 3 mm").mesh, base.mesh);
  EXPECT_NE(hashesWith("geometry.span: 50 mm").mesh, base.mesh);
  // Thread counts and the description do not change results.
  EXPECT_EQ(hashesWith("solver.threads: 3").solve, base.solve);
  EXPECT_EQ(hashesWith("description: another text").solve, base.solve);
}

TEST(WorkflowHashes, KeyOrderAndQuotingDoNotMatter) {
  EXPECT_EQ(canonicalText(YAML::Load("{a: 1, b: [x, {c: 2, d: 3}]}")),
            canonicalText(YAML::Load("{b: [x, {d: 3, c: 2}], a: \"1\"}")));
  EXPECT_NE(canonicalText(YAML::Load("{b: [x, y]}")), canonicalText(YAML::Load("{b: [y, x]}")));
}

TEST(WorkflowHashes, StageUpToDateNeedsAFinishedEntryTheSameHashAndItsOutputs) {
  const nlohmann::json done = {{"status", "done"}, {"input_hash", "h"}};
  EXPECT_TRUE(stageUpToDate(done, "h", true));
  EXPECT_FALSE(stageUpToDate(done, "h", false));
  EXPECT_FALSE(stageUpToDate(done, "other", true));
  EXPECT_TRUE(stageUpToDate({{"status", "skipped"}, {"input_hash", "h"}}, "h", true));
  for (const char* status : {"failed", "running", "interrupted", "not_run", "outdated"})
    EXPECT_FALSE(stageUpToDate({{"status", status}, {"input_hash", "h"}}, "h", true)) << status;
  EXPECT_FALSE(stageUpToDate(nlohmann::json::object(), "h", true));
  EXPECT_FALSE(stageUpToDate({{"status", 1}, {"input_hash", "h"}}, "h", true));
  EXPECT_FALSE(stageUpToDate(nlohmann::json::array(), "h", true));
}

}  // namespace
}  // namespace fdem::workflows
