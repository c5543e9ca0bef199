// The comparison of a study's cases (one `fdem post` report each): one row per case with its
// swept values and the headline figures, as comparison.json, .csv and .md, and a plot of each
// figure against the swept parameter.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace fdem::postprocess {

// One swept value of a case: the scene key path, the value as written ("300 MPa"), and its SI
// number (NaN when it is not a number, e.g. a material name).
struct SweptValue {
  std::string path;
  std::string text;
  double value = 0;
};

struct ComparisonCase {
  std::string name;
  std::string status;  // "done" when its report exists; otherwise why not (e.g. "failed")
  std::string reason;  // the failure's message, when failed
  std::vector<SweptValue> swept;
  std::filesystem::path report_json;  // the case's report.json (may be absent when failed)
  double wall_seconds = 0;            // mesh + solve + post, as run (0 for skipped stages)
};

// The figures compared, in column order: key in comparison.json / .csv, label and unit.
struct ComparisonMetric {
  std::string key;
  std::string label;
  std::string unit;
};

struct ComparisonRow {
  std::string name;
  std::string status;
  std::string reason;
  std::vector<SweptValue> swept;
  // One per ComparisonTable::metrics; NaN where the case has no value (failed, no cone).
  std::vector<double> values;
};

struct ComparisonTable {
  std::vector<std::string> parameters;  // the swept key paths, in the cases' order
  std::vector<ComparisonMetric> metrics;
  std::vector<ComparisonRow> rows;
};

// Reads each done case's report.json; the crack-length columns are one per ply name found in
// any report, and when a report is 3D two radial-count columns (model, full pane) per glass ply.
// Throws InputError naming the file when a done case's report is missing or not valid JSON, and
// when the cases do not all sweep the same parameters.
ComparisonTable buildComparison(const std::vector<ComparisonCase>& cases);

std::string comparisonJson(const ComparisonTable& table);
std::string comparisonCsv(const ComparisonTable& table);
// pictures: the plot files (relative to the comparison's directory) to show.
std::string comparisonMarkdown(const ComparisonTable& table,
                               const std::vector<std::string>& pictures,
                               const std::string& pictures_note);

// One plot per metric against the first swept parameter with numeric values (log axis when all
// are positive and span more than a factor 30); with series_per_other_values (a product sweep),
// one series per combination of the other swept values, else one series (a zipped sweep, whose
// other values vary with the first); needs two done cases with numbers. An X display must answer
// (HeadlessDisplay). Returns the files written into dir (comparison_<metric key>.png).
std::vector<std::string> renderComparisonPlots(const ComparisonTable& table,
                                               const std::filesystem::path& dir,
                                               bool series_per_other_values = true);

}  // namespace fdem::postprocess
