// Files of studies (the verification report's workflow format): parsing, the `errors` entries and
// their bad input, and the error computations of the speed-against-error report on hand-made
// reports (finest-case error, Hertz line-contact half-width, slopes).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "fdem/postprocess/verification.hpp"
#include "fdem/workflows/workflow.hpp"

namespace fdem::workflows {
namespace {

namespace fs = std::filesystem;
namespace pp = fdem::postprocess;

// Beside tests/data/small_2d.yaml, so that `scene: small_2d.yaml` resolves.
const std::string kPath = std::string(FDEM_SOURCE_DIR) + "/tests/data/test_studies.yaml";
// The Hertz example, from the same pretend directory.
const std::string kHertz = "../../examples/hertz_cylinder_2d.yaml";

std::string errorOf(const std::string& text) {
  try {
    parseStudies(text, kPath);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return {};
}

TEST(WorkflowStudies, EachStudyIsAWorkflowWithItsErrors) {
  const StudiesFile f = parseStudies(R"(name: v
studies:
  - name: mesh
    scene: small_2d.yaml
    overrides: {solver.end_time: 2 us, solver.output_interval: 1 us}
    sweep: {parameters: {mesh.impact_zone.element_size: ["0.5 mm", "0.25 mm"]}}
    errors:
      peak_contact_force: {against: finest}
      crack_length_outer: {against: value, value: "3 mm"}
  - name: hertz
    scene: )" + kHertz + R"(
    sweep: {parameters: {solver.contact.penalty_factor: [10, 100]}}
    errors:
      contact_half_width: {against: hertz_line_contact}
      contact_duration: {against: finest, finest: largest}
)",
                                     kPath);
  EXPECT_EQ(f.name, "v");
  ASSERT_EQ(f.studies.size(), 2u);
  const Study& mesh = f.studies[0];
  EXPECT_EQ(mesh.name, "mesh");
  EXPECT_EQ(mesh.workflow.name, "mesh");
  ASSERT_EQ(mesh.workflow.cases.size(), 2u);
  EXPECT_EQ(mesh.workflow.cases[1].name, "impact_zone.element_size=0.25mm");
  ASSERT_EQ(mesh.errors.size(), 2u);
  EXPECT_EQ(mesh.errors[0].against, pp::ErrorReference::Finest);
  // The only swept parameter orders the cases when `resolution` is not given.
  EXPECT_EQ(mesh.errors[0].resolution, "mesh.impact_zone.element_size");
  EXPECT_FALSE(mesh.errors[0].finest_is_largest);
  EXPECT_EQ(mesh.errors[1].against, pp::ErrorReference::Value);
  EXPECT_DOUBLE_EQ(mesh.errors[1].value, 3e-3);  // in the figure's unit, SI
  // The overrides apply to every case of the study, and only to it.
  EXPECT_DOUBLE_EQ(validateCase(mesh.workflow, mesh.workflow.cases[0]).solver.end_time, 2e-6);
  const Study& hertz = f.studies[1];
  EXPECT_TRUE(hertz.errors[1].finest_is_largest);
  // E* of the example's glass and steel, R and the half model's factor come from the scene.
  const double e_star = 1.0 / ((1 - 0.22 * 0.22) / 70e9 + (1 - 0.3 * 0.3) / 210e9);
  EXPECT_NEAR(hertz.contact_modulus, e_star, 1e-6 * e_star);
  EXPECT_DOUBLE_EQ(hertz.impactor_radius, 5e-3);
  EXPECT_DOUBLE_EQ(hertz.force_factor, 2.0);
  EXPECT_NE(validateCase(hertz.workflow, hertz.workflow.cases[0]).solver.end_time, 2e-6);
}

TEST(WorkflowStudies, InlineScenesAreTheStudysOwn) {
  std::ifstream in(std::string(FDEM_SOURCE_DIR) + "/tests/data/small_2d.yaml");
  std::string scene, line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') scene += "      " + line + "\n";
  const StudiesFile f = parseStudies("studies:\n  - name: a\n    scene:\n" + scene, kPath);
  ASSERT_EQ(f.studies.size(), 1u);
  EXPECT_EQ(f.studies[0].workflow.cases.size(), 1u);
  EXPECT_TRUE(f.studies[0].workflow.scene_file.empty());
  EXPECT_EQ(validateCase(f.studies[0].workflow, f.studies[0].workflow.cases[0]).name, "small_2d");
}

TEST(WorkflowStudies, BadStudiesNameTheFileAndKey) {
  const std::string sweep =
      "    sweep: {parameters: {mesh.impact_zone.element_size: [\"0.5 mm\", \"0.25 mm\"]}}\n";
  // An unknown key of a study.
  std::string e = errorOf("studies:\n  - name: a\n    scene: small_2d.yaml\n    sweeps: {}\n");
  EXPECT_NE(e.find("test_studies.yaml:4"), std::string::npos) << e;
  EXPECT_NE(e.find("studies[0].sweeps"), std::string::npos) << e;
  EXPECT_NE(e.find("sweep"), std::string::npos) << e;
  // An errors entry naming an unknown figure.
  e = errorOf("studies:\n  - name: a\n    scene: small_2d.yaml\n" + sweep +
              "    errors: {peak_force: {against: finest}}\n");
  EXPECT_NE(e.find("test_studies.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("studies[0].errors.peak_force"), std::string::npos) << e;
  EXPECT_NE(e.find("peak_contact_force"), std::string::npos) << e;  // listed, and suggested
  // A ply the scene does not have.
  e = errorOf("studies:\n  - name: a\n    scene: small_2d.yaml\n" + sweep +
              "    errors: {crack_length_middle: {against: finest}}\n");
  EXPECT_NE(e.find("crack_length_outer"), std::string::npos) << e;
  // A resolution naming a parameter the study does not sweep.
  e = errorOf("studies:\n  - name: a\n    scene: small_2d.yaml\n" + sweep +
              "    errors: {glass_fragments: {against: finest, resolution: solver.time_step}}\n");
  EXPECT_NE(e.find("studies[0].errors.glass_fragments.resolution"), std::string::npos) << e;
  EXPECT_NE(e.find("mesh.impact_zone.element_size"), std::string::npos) << e;
  // against: finest without a sweep, a value of the wrong unit, a value missing.
  e = errorOf(
      "studies:\n  - name: a\n    scene: small_2d.yaml\n    errors: {glass_fragments: {against: "
      "finest}}\n");
  EXPECT_NE(e.find("errors.glass_fragments.against"), std::string::npos) << e;
  e = errorOf("studies:\n  - name: a\n    scene: small_2d.yaml\n" + sweep +
              "    errors: {contact_duration: {against: value, value: 3 mm}}\n");
  EXPECT_NE(e.find("errors.contact_duration.value: got '3 mm'"), std::string::npos) << e;
  e = errorOf("studies:\n  - name: a\n    scene: small_2d.yaml\n" + sweep +
              "    errors: {contact_duration: {against: value}}\n");
  EXPECT_NE(e.find("errors.contact_duration.value"), std::string::npos) << e;
  // Hertz for another figure, and on a scene whose plies are not one glass block: the figure
  // first.
  e = errorOf("studies:\n  - name: a\n    scene: small_2d.yaml\n" + sweep +
              "    errors: {peak_contact_force: {against: hertz_line_contact}}\n");
  EXPECT_NE(e.find("only for the figure contact_half_width"), std::string::npos) << e;
  e = errorOf("studies:\n  - name: a\n    scene: small_2d.yaml\n" + sweep +
              "    errors: {contact_half_width: {against: closest}}\n");
  EXPECT_NE(e.find("errors.contact_half_width.against: got 'closest'"), std::string::npos) << e;
  // Names: unsafe, repeated; studies beside a top-level scene; an empty list.
  e = errorOf("studies:\n  - name: a/b\n    scene: small_2d.yaml\n");
  EXPECT_NE(e.find("studies[0].name: got 'a/b'"), std::string::npos) << e;
  e = errorOf(
      "studies:\n  - name: a\n    scene: small_2d.yaml\n  - name: a\n    scene: small_2d.yaml\n");
  EXPECT_NE(e.find("studies[1].name"), std::string::npos) << e;
  e = errorOf("scene: small_2d.yaml\nstudies:\n  - name: a\n    scene: small_2d.yaml\n");
  EXPECT_NE(e.find("no `scene` beside `studies`"), std::string::npos) << e;
  e = errorOf("studies: []\n");
  EXPECT_NE(e.find("at least one study"), std::string::npos) << e;
  // A bad override inside a study is named with the study's key path.
  e = errorOf(
      "studies:\n  - name: a\n    scene: small_2d.yaml\n    overrides: {solver.endtime: 1 "
      "us}\n");
  EXPECT_NE(e.find("studies[0].overrides.solver.endtime"), std::string::npos) << e;
  // A single workflow's parser refuses studies.
  EXPECT_THROW(parseWorkflow("studies:\n  - name: a\n    scene: small_2d.yaml\n", kPath),
               InputError);
}

// ---------------------------------------------------------------------------------------------
// The error computations.

TEST(VerificationErrors, RelativeErrorAndHertzLineContact) {
  EXPECT_NEAR(pp::relativeError(1.1, 1.0), 0.1, 1e-12);
  EXPECT_NEAR(pp::relativeError(0.9, -1.0), 1.9, 1e-12);
  EXPECT_DOUBLE_EQ(pp::relativeError(-3e-4, 0.0), 3e-4);  // against 0: the value itself
  EXPECT_TRUE(std::isnan(pp::relativeError(std::nan(""), 1.0)));
  // E* of glass on steel (VERIFICATION.md: 55.8 GPa), and of glass on a rigid body.
  EXPECT_NEAR(pp::planeStrainContactModulus(70e9, 0.22, 210e9, 0.3), 55.8e9, 0.05e9);
  EXPECT_NEAR(pp::planeStrainContactModulus(70e9, 0.22, INFINITY, 0), 70e9 / (1 - 0.0484), 1.0);
  // a^2 = 4 F' R / (pi E*): 100 kN/m on R = 5 mm, E* = 55.8 GPa gives a = 0.1068 mm.
  const double a = pp::hertzLineHalfWidth(1e5, 5e-3, 55.8e9);
  EXPECT_NEAR(a * a, 4 * 1e5 * 5e-3 / (std::numbers::pi * 55.8e9), 1e-20);
  EXPECT_NEAR(a, 0.1068e-3, 0.0001e-3);
}

TEST(VerificationErrors, FinestCasePerGroup) {
  // Two groups (e.g. two velocities) of three mesh sizes; the finest of group B has no value.
  const std::vector<double> h{0.4, 0.2, 0.1, 0.4, 0.2, 0.1};
  const std::vector<std::string> g{"A", "A", "A", "B", "B", "B"};
  const std::vector<double> v{10, 11, 12, 20, 21, std::nan("")};
  const auto refs = pp::finestReferences(h, g, v, false);
  EXPECT_EQ(refs[0], 2u);
  EXPECT_EQ(refs[2], 2u);
  EXPECT_EQ(refs[3], 4u);  // B's finest with a value
  EXPECT_FALSE(refs[5].has_value());
  const auto largest = pp::finestReferences(h, g, v, true);
  EXPECT_EQ(largest[1], 0u);
  EXPECT_NEAR(pp::logLogSlope({1, 10, 100}, {1, 0.1, 0.01}), -1.0, 1e-12);
  EXPECT_NEAR(pp::logLogSlope({1, 4, 16, 0}, {1, 0.5, 0.25, 7}), -0.5, 1e-12);  // x = 0 dropped
  EXPECT_TRUE(std::isnan(pp::logLogSlope({1, 1}, {1, 2})));
}

// Hand-made reports and run.jsons in a temporary directory, evaluated as a study.
class VerificationStudyFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        fs::temp_directory_path() /
        ("fdem_verification_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  pp::VerificationCase makeCase(const std::string& name, double alpha, double force,
                                double half_width, double duration, double dt) {
    const fs::path c = dir_ / name;
    fs::create_directories(c);
    const nlohmann::json report = {
        {"impact", {{"peak_force_frame", {{"force", force}, {"half_width", half_width}}}}},
        {"impact_summary", {{"contact_duration", duration}, {"peak_contact_force", force}}},
        {"plies", nlohmann::json::array({{{"name", "block"}}})}};
    std::ofstream(c / "report.json") << report.dump();
    std::ofstream(c / "run.json") << nlohmann::json{{"dt", dt}, {"wall_seconds", 1.0 / dt}}.dump();
    pp::VerificationCase v;
    v.name = name;
    v.status = "done";
    v.swept = {{"solver.contact.penalty_factor", fmt(alpha), alpha}};
    v.report_json = c / "report.json";
    v.run_json = c / "run.json";
    v.contact_modulus = 55.8e9;
    v.impactor_radius = 5e-3;
    v.force_factor = 2.0;
    return v;
  }
  static std::string fmt(double v) { return std::to_string(v); }
  fs::path dir_;
};

TEST_F(VerificationStudyFiles, ErrorsAgainstTheFinestCaseAndHertz) {
  pp::VerificationStudyInput in;
  in.name = "penalty";
  in.parameters = {"solver.contact.penalty_factor"};
  in.errors = {{"contact_duration", pp::ErrorReference::Finest, "solver.contact.penalty_factor",
                true, 0, ""},
               {"contact_half_width", pp::ErrorReference::HertzLineContact, "", false, 0, ""},
               {"peak_contact_force", pp::ErrorReference::Value, "", false, 5e4, "50 kN/m"}};
  // Durations 1/alpha above 20 us: the convergence error against alpha = 1000 is then
  // (1/alpha - 1/1000) / (20 + 1/1000) in units of us.
  const double a_hertz = pp::hertzLineHalfWidth(2 * 5e4, 5e-3, 55.8e9);
  for (double alpha : {1.0, 10.0, 100.0, 1000.0})
    in.cases.push_back(makeCase("alpha" + std::to_string(static_cast<int>(alpha)), alpha, 5e4,
                                a_hertz * (1 + 0.1 / alpha), (20 + 1 / alpha) * 1e-6,
                                1e-9 / std::sqrt(alpha)));
  in.cases.push_back(in.cases.back());
  in.cases.back().name = "failed";
  in.cases.back().status = "failed";
  in.cases.back().swept[0].value = 10000;  // would be the finest: a failed case is no reference
  const pp::VerificationStudy s = pp::evaluateStudy(in);
  ASSERT_EQ(s.rows.size(), 5u);
  for (std::size_t i = 0; i < 4; ++i) {
    const double alpha = std::pow(10.0, static_cast<double>(i));
    const pp::ErrorCell& duration = s.rows[i].cells[0];
    EXPECT_EQ(duration.is_reference, i == 3);
    EXPECT_NEAR(duration.reference, 20.001e-6, 1e-15);
    EXPECT_NEAR(duration.error, (1 / alpha - 1e-3) / 20.001, 1e-9) << i;
    // Hertz from the case's own force, doubled for the half model.
    EXPECT_NEAR(s.rows[i].cells[1].reference, a_hertz, 1e-12);
    EXPECT_NEAR(s.rows[i].cells[1].error, 0.1 / alpha, 1e-9);
    EXPECT_NEAR(s.rows[i].cells[2].error, 0.0, 1e-12);  // 5e4 against 5e4
  }
  // The change from the next more resolved case: alpha = 1 against alpha = 10.
  EXPECT_NEAR(s.rows[0].cells[0].change, (1 - 0.1) / 20.1, 1e-9);
  EXPECT_TRUE(std::isnan(s.rows[3].cells[0].change));
  EXPECT_TRUE(std::isnan(s.rows[4].cells[1].error));
  // Hertz error ~ 1/alpha exactly, dt ~ alpha^-1/2; the wall time is 1/dt, so the error falls
  // as wall^-2.
  EXPECT_NEAR(s.slopes[1].against_parameter, -1.0, 1e-9);
  EXPECT_NEAR(s.slopes[1].against_wall, -2.0, 1e-9);
  EXPECT_NEAR(s.dt_slope, -0.5, 1e-9);
  const nlohmann::json j = nlohmann::json::parse(pp::verificationJson({s}));
  EXPECT_EQ(j["studies"][0]["cases"].size(), 5u);
  EXPECT_EQ(j["studies"][0]["errors"][0]["kind"], "convergence");
  EXPECT_EQ(j["studies"][0]["errors"][1]["kind"], "reference");
  const std::string md = pp::verificationMarkdown({s}, {{}}, "");
  EXPECT_NE(md.find("## penalty"), std::string::npos);
  EXPECT_NE(md.find("| alpha1000 | done |"), std::string::npos);
  EXPECT_NE(md.find("- failed: failed"), std::string::npos);
}

// The contact's peak from the solver's step averages (impact.peak_contact) is preferred to the
// frames' snapshots (impact.peak_force_frame), which only results written before it fall back to.
TEST_F(VerificationStudyFiles, TheStepAveragedContactPeakIsPreferredToTheFrames) {
  pp::VerificationStudyInput in;
  in.name = "penalty";
  in.parameters = {"solver.contact.penalty_factor"};
  in.errors = {{"contact_half_width", pp::ErrorReference::HertzLineContact, "", false, 0, ""},
               {"contact_peak_force", pp::ErrorReference::Value, "", false, 6e4, "60 kN/m"}};
  const double a_hertz = pp::hertzLineHalfWidth(2 * 6e4, 5e-3, 55.8e9);
  in.cases.push_back(makeCase("averaged", 1, 5e4, 0.7 * a_hertz, 20e-6, 1e-9));
  in.cases.push_back(makeCase("frames_only", 10, 5e4, 0.7 * a_hertz, 20e-6, 1e-9));
  nlohmann::json report;
  std::ifstream(in.cases[0].report_json) >> report;
  report["impact"]["peak_contact"] = {{"force", 6e4}, {"half_width", a_hertz}};
  std::ofstream(in.cases[0].report_json) << report.dump();
  const pp::VerificationStudy s = pp::evaluateStudy(in);
  EXPECT_NEAR(s.rows[0].cells[0].error, 0.0, 1e-12);
  EXPECT_NEAR(s.rows[0].cells[1].error, 0.0, 1e-12);
  // Hertz for the frames' own force: 0.7 a(6e4) against a(5e4).
  const double a_frames = pp::hertzLineHalfWidth(2 * 5e4, 5e-3, 55.8e9);
  EXPECT_NEAR(s.rows[1].cells[0].error, std::abs(0.7 * a_hertz / a_frames - 1), 1e-9);
  EXPECT_NEAR(s.rows[1].cells[1].error, 1.0 / 6.0, 1e-9);
}

TEST_F(VerificationStudyFiles, AMissingReportOfADoneCaseIsNamed) {
  pp::VerificationStudyInput in;
  in.name = "s";
  in.parameters = {"solver.contact.penalty_factor"};
  in.errors = {{"contact_duration", pp::ErrorReference::Finest, "", false, 0, ""}};
  in.cases.push_back(makeCase("a", 1, 1, 1, 1, 1));
  fs::remove(in.cases[0].report_json);
  try {
    pp::evaluateStudy(in);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("report.json"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fdem::workflows
