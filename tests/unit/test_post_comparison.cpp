// The comparison of a study's cases: figures read from each case's report.json in column order
// (crack lengths per ply in the laminate's order), failed cases kept with their reason and no
// figures, CSV fields with commas quoted, cases that sweep different parameters refused, and
// 3D reports' own keys (the rebound in z, the cone's angle, the radial counts per glass ply).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "fdem/common/error.hpp"
#include "fdem/postprocess/comparison.hpp"

namespace fdem::postprocess {
namespace {

namespace fs = std::filesystem;

fs::path writeReport(const fs::path& dir, double peak_force, double outer_cracks,
                     const char* cone_angle) {
  fs::create_directories(dir);
  std::ofstream(dir / "report.json") << R"({
  "plies": [{"name": "outer", "brittle": true}, {"name": "interlayer", "brittle": false},
            {"name": "inner", "brittle": true}],
  "cracks": {"crack_length_per_ply": {"inner": 0.001, "interlayer": 0.0, "outer": )"
                                     << outer_cracks << R"(}},
  "cone": {"mean_angle_deg": )" << cone_angle
                                     << R"(},
  "fragments": {"glass_pieces": 12, "free_glass_mass": 0.002},
  "impact_summary": {"peak_contact_force": )"
                                     << peak_force << R"(,
    "contact_duration": 2e-05, "max_back_face_deflection": 0.0003,
    "final_back_face_deflection": 0.0002, "impactor_final_velocity": [0.5, -3.25],
    "max_stretch_per_ply": {"interlayer": {"max": 1.42, "final": 1.3}},
    "energy": {"absorbed": 120.0, "fracture": 4.5, "interlayer_tearing": 0.75,
               "glass_fracture_per_ply": {"outer": 3.0, "inner": 0.5}}}
})";
  return dir / "report.json";
}

std::size_t column(const ComparisonTable& table, const std::string& key) {
  for (std::size_t k = 0; k < table.metrics.size(); ++k)
    if (table.metrics[k].key == key) return k;
  ADD_FAILURE() << "no metric " << key;
  return 0;
}

class PostComparison : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fdem_comparison_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(PostComparison, FiguresComeFromTheReportsAndFailedCasesKeepTheirReason) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<ComparisonCase> cases = {
      {"E=1MPa,v=20m_per_s",
       "done",
       "",
       {{"materials.pvb.E", "1 MPa", 1e6}, {"impactor.velocity", "20 m/s", 20}},
       writeReport(dir_ / "a", 5e5, 0.2, "44.5"),
       12.5},
      {"E=1GPa,v=20m_per_s",
       "done",
       "",
       {{"materials.pvb.E", "1 GPa", 1e9}, {"impactor.velocity", "20 m/s", 20}},
       writeReport(dir_ / "b", 7e5, 0.3, "null"),
       10.0},
      {"E=3GPa,v=20m_per_s",
       "failed",
       "solve: exit code 1: unstable",
       {{"materials.pvb.E", "3 GPa", 3e9}, {"impactor.velocity", "20 m/s", nan}},
       dir_ / "c" / "report.json",
       3.0}};
  const ComparisonTable table = buildComparison(cases);
  ASSERT_EQ(table.rows.size(), 3u);
  EXPECT_EQ(table.parameters, (std::vector<std::string>{"materials.pvb.E", "impactor.velocity"}));
  // Crack lengths in the laminate's order, not the JSON object's (alphabetical) order.
  const std::size_t outer = column(table, "crack_length_outer");
  EXPECT_LT(outer, column(table, "crack_length_interlayer"));
  EXPECT_LT(column(table, "crack_length_interlayer"), column(table, "crack_length_inner"));
  EXPECT_DOUBLE_EQ(table.rows[0].values[column(table, "peak_contact_force")], 5e5);
  EXPECT_DOUBLE_EQ(table.rows[1].values[outer], 0.3);
  EXPECT_DOUBLE_EQ(table.rows[0].values[column(table, "cone_angle")], 44.5);
  EXPECT_TRUE(std::isnan(table.rows[1].values[column(table, "cone_angle")]));  // no cone
  EXPECT_DOUBLE_EQ(table.rows[0].values[column(table, "energy_absorbed")], 120.0);
  EXPECT_DOUBLE_EQ(table.rows[0].values[column(table, "glass_fragments")], 12.0);
  // What the interlayer study plots against E: per glass ply its fracture energy, per other ply
  // its stretch (no stretch column for a glass ply, no fracture column for the interlayer), the
  // deflection at the end and the impactor's final velocity (y).
  EXPECT_DOUBLE_EQ(table.rows[0].values[column(table, "fracture_energy_outer")], 3.0);
  EXPECT_DOUBLE_EQ(table.rows[0].values[column(table, "fracture_energy_inner")], 0.5);
  EXPECT_DOUBLE_EQ(table.rows[0].values[column(table, "max_stretch_interlayer")], 1.42);
  EXPECT_DOUBLE_EQ(table.rows[0].values[column(table, "final_back_face_deflection")], 0.0002);
  EXPECT_DOUBLE_EQ(table.rows[0].values[column(table, "impactor_final_velocity")], -3.25);
  EXPECT_DOUBLE_EQ(table.rows[0].values[column(table, "interlayer_tearing")], 0.75);
  for (const auto& m : table.metrics) {
    EXPECT_NE(m.key, "fracture_energy_interlayer");
    EXPECT_NE(m.key, "max_stretch_outer");
  }
  // The failed case: no figures but its wall time, and its reason in the Markdown.
  EXPECT_TRUE(std::isnan(table.rows[2].values[column(table, "peak_contact_force")]));
  EXPECT_DOUBLE_EQ(table.rows[2].values[column(table, "wall_seconds")], 3.0);
  const std::string md = comparisonMarkdown(table, {}, "");
  EXPECT_NE(md.find("E=3GPa,v=20m_per_s: failed — solve: exit code 1: unstable"),
            std::string::npos);
  // CSV: the case names hold commas and are quoted; every row has the header's width.
  const std::string csv = comparisonCsv(table);
  EXPECT_NE(csv.find("\"E=1MPa,v=20m_per_s\",done,1e+06,20,500000"), std::string::npos) << csv;
  std::size_t lines = 0;
  for (char c : csv) lines += c == '\n';
  EXPECT_EQ(lines, 4u);
  const std::string json = comparisonJson(table);
  EXPECT_NE(json.find("\"cone_angle\": null"), std::string::npos);
}

TEST_F(PostComparison, CasesSweepingOtherParametersAreRefused) {
  std::vector<ComparisonCase> cases = {{"a",
                                        "done",
                                        "",
                                        {{"materials.pvb.E", "1 MPa", 1e6}},
                                        writeReport(dir_ / "a", 1, 1, "null"),
                                        1},
                                       {"b",
                                        "done",
                                        "",
                                        {{"impactor.velocity", "20 m/s", 20}},
                                        writeReport(dir_ / "b", 1, 1, "null"),
                                        1}};
  EXPECT_THROW(buildComparison(cases), InputError);
}

TEST_F(PostComparison, ADoneCaseWithoutItsReportIsAnErrorNamingTheFile) {
  std::vector<ComparisonCase> cases = {{"a", "done", "", {}, dir_ / "missing" / "report.json", 1}};
  try {
    buildComparison(cases);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing/report.json"), std::string::npos) << e.what();
  }
}

// A 3D report keeps the impactor's rebound in z and its cone's single angle in angle_deg
// (docs/output.md "3D report"): the comparison reads them there, and per glass ply its radial
// cracks in the model and in the full pane (cracks.per_ply.<ply>.radial), none for the
// interlayer; a ply without its radial entry has no count.
TEST_F(PostComparison, ThreeDimensionalReportsGiveTheirReboundConeAngleAndRadialCounts) {
  fs::create_directories(dir_ / "3d");
  std::ofstream(dir_ / "3d" / "report.json") << R"({"dimension": 3,
  "plies": [{"name": "outer", "brittle": true}, {"name": "pvb", "brittle": false},
            {"name": "inner", "brittle": true}],
  "cracks": {"per_ply": {"outer": {"radial": {"model_count": 2, "full_pane_count": 6}},
                         "pvb": {}, "inner": {}}},
  "cone": {"found": true, "angle_deg": 31.5},
  "fragments": {"glass_pieces": 7},
  "impact_summary": {"peak_contact_force": 1500.0, "impactor_final_velocity": [0.1, 0.2, 3.5]}
})";
  const ComparisonTable table = buildComparison({{"v=10m_per_s",
                                                  "done",
                                                  "",
                                                  {{"impactor.velocity", "10 m/s", 10}},
                                                  dir_ / "3d" / "report.json",
                                                  1.0}});
  ASSERT_EQ(table.rows.size(), 1u);
  const auto& values = table.rows[0].values;
  EXPECT_DOUBLE_EQ(values[column(table, "impactor_final_velocity")], 3.5);
  EXPECT_DOUBLE_EQ(values[column(table, "cone_angle")], 31.5);
  EXPECT_DOUBLE_EQ(values[column(table, "radial_cracks_model_outer")], 2.0);
  EXPECT_DOUBLE_EQ(values[column(table, "radial_cracks_full_pane_outer")], 6.0);
  EXPECT_TRUE(std::isnan(values[column(table, "radial_cracks_model_inner")]));
  EXPECT_TRUE(std::isnan(values[column(table, "radial_cracks_full_pane_inner")]));
  // Glass plies top to bottom, model then full pane; the interlayer has no radial column.
  EXPECT_LT(column(table, "radial_cracks_model_outer"),
            column(table, "radial_cracks_full_pane_outer"));
  EXPECT_LT(column(table, "radial_cracks_full_pane_outer"),
            column(table, "radial_cracks_model_inner"));
  for (const auto& m : table.metrics)
    EXPECT_FALSE(m.key.starts_with("radial_cracks_") && m.key.ends_with("pvb")) << m.key;
  const std::string json = comparisonJson(table);
  EXPECT_NE(json.find("\"radial_cracks_full_pane_outer\": 6.0"), std::string::npos) << json;
  EXPECT_NE(json.find("\"radial_cracks_model_inner\": null"), std::string::npos) << json;
}

// 2D reports have no radial counts: no radial columns.
TEST_F(PostComparison, TwoDimensionalReportsHaveNoRadialColumns) {
  const ComparisonTable table =
      buildComparison({{"a", "done", "", {}, writeReport(dir_ / "a", 1, 1, "null"), 1}});
  for (const auto& m : table.metrics) EXPECT_FALSE(m.key.starts_with("radial_cracks_")) << m.key;
}

}  // namespace
}  // namespace fdem::postprocess
