// The speed-against-error report of a verification workflow: per study, each case's figures read
// from its report.json and run.json, their errors (against the study's most resolved case, a
// fixed value, or Hertz line contact), wall times, log-log slopes, and verification.{md,json}
// with plots of error against wall time and against the swept parameter.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fdem/common/units.hpp"
#include "fdem/postprocess/comparison.hpp"

namespace fdem::postprocess {

// A figure whose error a study may measure: its key in the workflow's `errors`, label, unit (as
// shown) and the dimension a fixed reference value is given in.
struct VerificationFigure {
  std::string key;
  std::string label;
  std::string unit;
  Dimension dimension;
};

// The figures with fixed keys; `crack_length_<ply>`, `fracture_energy_<ply>` and
// `max_stretch_<ply>` (one each per ply of the scene) come on top.
const std::vector<VerificationFigure>& verificationFigures();
// Every figure for the given plies: the fixed ones, then the per-ply ones.
std::vector<VerificationFigure> verificationFigures(const std::vector<std::string>& plies);
// The figure of a key for the given plies; nothing when unknown.
std::optional<VerificationFigure> findVerificationFigure(const std::string& key,
                                                         const std::vector<std::string>& plies);

enum class ErrorReference { Finest, Value, HertzLineContact };

// How one figure's error is measured.
struct ErrorSpec {
  std::string figure;  // a verificationFigures() key
  ErrorReference against = ErrorReference::Finest;
  std::string resolution;          // Finest: the swept key path that orders the cases
  bool finest_is_largest = false;  // Finest: the most resolved case has the largest value
  double value = 0;                // Value: the reference, SI
  std::string value_text;          // Value: as written
};

// E* of plane-strain line contact: 1 / ((1 - nu1^2)/E1 + (1 - nu2^2)/E2); a body with E = +inf
// (rigid) adds nothing.
double planeStrainContactModulus(double e1, double nu1, double e2, double nu2);
// Hertz line contact's half-width a = sqrt(4 F' R / (pi E*)) for F' per unit length.
double hertzLineHalfWidth(double force_per_length, double radius, double contact_modulus);
// |value - reference| / |reference|; |value| when the reference is 0; NaN when either is NaN.
double relativeError(double value, double reference);
// For each case, the index of its reference under `against: finest`: among the cases of its
// group (the same other swept values), the one with the smallest (largest) resolution value
// whose figure is finite. Nothing for a case without a finite value or a group without one.
std::vector<std::optional<std::size_t>> finestReferences(const std::vector<double>& resolution,
                                                         const std::vector<std::string>& group,
                                                         const std::vector<double>& values,
                                                         bool largest_is_finest);
// The least-squares slope of log y against log x over the points with x, y > 0 and finite; NaN
// with fewer than two such points of distinct x.
double logLogSlope(const std::vector<double>& x, const std::vector<double>& y);

// One case of a study, as run.
struct VerificationCase {
  std::string name;
  std::string status;  // "done" when its report exists
  std::string reason;
  std::vector<SweptValue> swept;
  std::filesystem::path report_json;  // REPORT/report.json
  std::filesystem::path run_json;     // RESULTS/run.json (dt, the solve's wall time)
  double wall_seconds = 0;            // mesh + solve + post, as last run
  // Hertz line contact (from the case's scene): E*, the impactor's radius, and the factor from
  // the modelled force to the whole body's (2 for a half model).
  double contact_modulus = 0;
  double impactor_radius = 0;
  double force_factor = 1;
};

struct VerificationStudyInput {
  std::string name;
  std::string description;
  std::vector<std::string> parameters;  // swept key paths
  std::vector<ErrorSpec> errors;
  std::vector<VerificationCase> cases;
};

struct ErrorCell {
  double value = 0;      // the figure (NaN: none)
  double reference = 0;  // what it is compared with (NaN: none)
  double error = 0;      // relative (NaN: none)
  // Relative change from the next more resolved case of its group (NaN: none, or the finest).
  double change = 0;
  bool is_reference = false;  // the study's most resolved case (against: finest)
};

struct VerificationRow {
  std::string name, status, reason;
  std::vector<SweptValue> swept;
  double wall_seconds = 0;   // all stages
  double solve_seconds = 0;  // the solve loop (run.json wall_seconds; NaN without run.json)
  double dt = 0;             // s, the time step (NaN without run.json)
  double steps = 0;
  std::vector<ErrorCell> cells;  // one per error spec
};

struct ErrorSlopes {
  double against_parameter = 0;  // d log error / d log parameter
  double against_wall = 0;       // d log error / d log solve seconds
};

struct VerificationStudy {
  std::string name, description;
  std::vector<std::string> parameters;
  std::size_t x_parameter = 0;  // the swept parameter plotted (the first numeric one)
  std::vector<ErrorSpec> errors;
  std::vector<VerificationFigure> figures;  // one per error spec
  std::vector<VerificationRow> rows;
  std::vector<ErrorSlopes> slopes;  // one per error spec
  double dt_slope = 0;              // d log dt / d log parameter
};

// Reads each done case's report.json and run.json and measures the errors. Throws InputError
// naming the file when a done case's report or run.json is missing or malformed, or when an
// error names a figure not in the table.
VerificationStudy evaluateStudy(const VerificationStudyInput& input);

std::string verificationJson(const std::vector<VerificationStudy>& studies);
// pictures: per study, the plot files written (relative to the report's directory).
std::string verificationMarkdown(const std::vector<VerificationStudy>& studies,
                                 const std::vector<std::vector<std::string>>& pictures,
                                 const std::string& pictures_note);
// Per study: verification_<study>_error_vs_wall.png, _error_vs_parameter.png and, when the time
// step changes, _dt.png. Log axes where values are positive and span more than 10x; an error of 0
// (or none) is not drawn on a log axis. An X display must answer (HeadlessDisplay).
std::vector<std::vector<std::string>> renderVerificationPlots(
    const std::vector<VerificationStudy>& studies, const std::filesystem::path& dir);

}  // namespace fdem::postprocess
