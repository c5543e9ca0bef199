// The speed-against-error report (see verification.hpp): figures from the cases' report.json and
// run.json, errors, slopes, verification.{md,json} and the plots.
#include "fdem/postprocess/verification.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>

#include "fdem/common/error.hpp"
#include "fdem/common/files.hpp"
#include "fdem/postprocess/pictures.hpp"
#include "report_figures.hpp"

namespace fdem::postprocess {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

json readJson(const fs::path& file) {
  try {
    return json::parse(readFileBytes(file));
  } catch (const json::exception& e) {
    throw InputError(file.string(), fmt::format("is not valid JSON: {}", e.what()));
  } catch (const std::exception& e) {
    throw InputError(file.string(), fmt::format("cannot be read: {}", e.what()));
  }
}

std::string cell(double v) {
  return std::isfinite(v) ? fmt::format("{:.4g}", v) : "—";
}

json numberOrNull(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

std::string againstText(const ErrorSpec& e) {
  switch (e.against) {
    case ErrorReference::Finest:
      return fmt::format("the most resolved case ({} {}), a convergence error", e.resolution,
                         e.finest_is_largest ? "largest" : "smallest");
    case ErrorReference::Value:
      return fmt::format("the fixed value {}", e.value_text);
    case ErrorReference::HertzLineContact:
      return "Hertz line contact, a = sqrt(4 F' R / (pi E*)) with the case's own F' (the force "
             "at the contact's peak, averaged over one frame interval, whole body), a closed-form "
             "error";
  }
  return {};
}

std::string againstKey(ErrorReference r) {
  switch (r) {
    case ErrorReference::Finest:
      return "finest";
    case ErrorReference::Value:
      return "value";
    case ErrorReference::HertzLineContact:
      return "hertz_line_contact";
  }
  return {};
}

std::string slopeText(double s) {
  return std::isfinite(s) ? fmt::format("{:.2f}", s) : "—";
}

std::string safeFileName(const std::string& text) {
  std::string out;
  for (char c : text)
    out += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_';
  return out;
}

}  // namespace

const std::vector<VerificationFigure>& verificationFigures() {
  static const std::vector<VerificationFigure> figures{
      {"peak_contact_force", "peak contact force (model)", "N/m", dim::kForce / dim::kLength},
      {"contact_duration", "contact duration", "s", dim::kTime},
      {"energy_absorbed", "energy absorbed", "J/m", dim::kEnergy / dim::kLength},
      {"fracture_energy", "fracture energy (ledger)", "J/m", dim::kEnergy / dim::kLength},
      {"max_back_face_deflection", "maximum back-face deflection", "m", dim::kLength},
      {"final_back_face_deflection", "back-face deflection at the last frame", "m", dim::kLength},
      {"impactor_final_velocity", "impactor's final velocity (y, > 0 rebounding)", "m/s",
       dim::kLength / dim::kTime},
      {"interface_debonding", "interface debonding energy", "J/m", dim::kEnergy / dim::kLength},
      {"interlayer_tearing", "interlayer tearing energy", "J/m", dim::kEnergy / dim::kLength},
      {"crack_length", "crack length, all plies", "m", dim::kLength},
      {"glass_fragments", "glass fragments", "", dim::kNone},
      {"free_glass_mass", "free glass mass", "kg/m", dim::kMass / dim::kLength},
      {"contact_half_width", "contact half-width at the contact's peak", "m", dim::kLength},
      {"contact_peak_force", "contact force at the contact's peak (model, averaged)", "N/m",
       dim::kForce / dim::kLength},
      {"peak_frame_force", "contact force at the peak-force frame (model)", "N/m",
       dim::kForce / dim::kLength},
      {"energy_balance_error", "max |energy balance error|", "", dim::kNone},
  };
  return figures;
}

std::vector<VerificationFigure> verificationFigures(const std::vector<std::string>& plies) {
  std::vector<VerificationFigure> all = verificationFigures();
  for (const auto& ply : plies)
    all.push_back({kCrackLengthPrefix + ply, "crack length, " + ply, "m", dim::kLength});
  for (const auto& ply : plies)
    all.push_back({kFractureEnergyPrefix + ply, "glass fracture energy, " + ply, "J/m",
                   dim::kEnergy / dim::kLength});
  for (const auto& ply : plies)
    all.push_back({kMaxStretchPrefix + ply, "largest principal stretch, " + ply, "", dim::kNone});
  return all;
}

std::optional<VerificationFigure> findVerificationFigure(const std::string& key,
                                                         const std::vector<std::string>& plies) {
  for (auto& f : verificationFigures(plies))
    if (f.key == key) return f;
  return std::nullopt;
}

double planeStrainContactModulus(double e1, double nu1, double e2, double nu2) {
  const auto compliance = [](double e, double nu) {
    return std::isinf(e) ? 0.0 : (1.0 - nu * nu) / e;
  };
  return 1.0 / (compliance(e1, nu1) + compliance(e2, nu2));
}

double hertzLineHalfWidth(double force_per_length, double radius, double contact_modulus) {
  return std::sqrt(4.0 * force_per_length * radius / (std::numbers::pi * contact_modulus));
}

double relativeError(double value, double reference) {
  if (!std::isfinite(value) || !std::isfinite(reference)) return kNaN;
  if (reference == 0.0) return std::abs(value);
  return std::abs(value - reference) / std::abs(reference);
}

std::vector<std::optional<std::size_t>> finestReferences(const std::vector<double>& resolution,
                                                         const std::vector<std::string>& group,
                                                         const std::vector<double>& values,
                                                         bool largest_is_finest) {
  std::map<std::string, std::size_t> finest;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i]) || !std::isfinite(resolution[i])) continue;
    const auto it = finest.find(group[i]);
    const bool finer =
        it == finest.end() || (largest_is_finest ? resolution[i] > resolution[it->second]
                                                 : resolution[i] < resolution[it->second]);
    if (finer) finest[group[i]] = i;
  }
  std::vector<std::optional<std::size_t>> out(values.size());
  for (std::size_t i = 0; i < values.size(); ++i)
    if (std::isfinite(values[i]) && finest.count(group[i])) out[i] = finest.at(group[i]);
  return out;
}

double logLogSlope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
    if (!(x[i] > 0) || !(y[i] > 0) || !std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
    ++n;
  }
  if (n < 2) return kNaN;
  const double denominator = static_cast<double>(n) * sxx - sx * sx;
  if (std::abs(denominator) < 1e-12 * std::max(1.0, sxx)) return kNaN;
  return (static_cast<double>(n) * sxy - sx * sy) / denominator;
}

VerificationStudy evaluateStudy(const VerificationStudyInput& input) {
  VerificationStudy study;
  study.name = input.name;
  study.description = input.description;
  study.parameters = input.parameters;
  study.errors = input.errors;
  std::vector<std::string> plies;
  std::vector<json> reports(input.cases.size()), runs(input.cases.size());
  for (std::size_t i = 0; i < input.cases.size(); ++i) {
    const VerificationCase& c = input.cases[i];
    if (c.status != "done") continue;
    reports[i] = readJson(c.report_json);
    runs[i] = readJson(c.run_json);
    if (reports[i].contains("plies") && reports[i]["plies"].is_array())
      for (const json& ply : reports[i]["plies"]) plies.push_back(ply.value("name", ""));
  }
  for (const ErrorSpec& e : input.errors) {
    const auto figure = findVerificationFigure(e.figure, plies);
    if (!figure) throw InputError(input.name, fmt::format("errors: unknown figure '{}'", e.figure));
    study.figures.push_back(*figure);
  }
  // The plotted parameter: the first swept one whose values are all numbers.
  study.x_parameter = input.parameters.size();
  for (std::size_t p = 0; p < input.parameters.size(); ++p) {
    bool numeric = true;
    for (const auto& c : input.cases) numeric = numeric && std::isfinite(c.swept[p].value);
    if (numeric) {
      study.x_parameter = p;
      break;
    }
  }
  for (std::size_t i = 0; i < input.cases.size(); ++i) {
    const VerificationCase& c = input.cases[i];
    VerificationRow row{c.name, c.status, c.reason, c.swept, c.wall_seconds, kNaN, kNaN, kNaN, {}};
    if (c.status == "done") {
      row.solve_seconds = numberAt(runs[i], "/wall_seconds");
      row.dt = numberAt(runs[i], "/dt");
      row.steps = numberAt(runs[i], "/steps");
    }
    for (const ErrorSpec& e : input.errors) {
      ErrorCell cell{kNaN, kNaN, kNaN, kNaN, false};
      if (c.status == "done") cell.value = reportFigure(reports[i], e.figure);
      if (e.against == ErrorReference::Value) {
        cell.reference = e.value;
      } else if (e.against == ErrorReference::HertzLineContact && c.status == "done") {
        const double force = c.force_factor * reportFigure(reports[i], "contact_peak_force");
        if (force > 0 && c.contact_modulus > 0 && c.impactor_radius > 0)
          cell.reference = hertzLineHalfWidth(force, c.impactor_radius, c.contact_modulus);
      }
      row.cells.push_back(cell);
    }
    study.rows.push_back(std::move(row));
  }
  // Against the finest case, and the change from the next more resolved case of each group.
  for (std::size_t k = 0; k < input.errors.size(); ++k) {
    const ErrorSpec& e = input.errors[k];
    const auto p = std::find(input.parameters.begin(), input.parameters.end(), e.resolution);
    const std::size_t order = p != input.parameters.end()
                                  ? static_cast<std::size_t>(p - input.parameters.begin())
                                  : study.x_parameter;
    if (order >= input.parameters.size()) continue;
    std::vector<double> resolution, values;
    std::vector<std::string> group;
    for (const auto& row : study.rows) {
      resolution.push_back(row.swept[order].value);
      values.push_back(row.cells[k].value);
      std::string g;
      for (std::size_t q = 0; q < row.swept.size(); ++q)
        if (q != order) g += row.swept[q].text + "\n";
      group.push_back(g);
    }
    const bool largest = e.against == ErrorReference::Finest && e.finest_is_largest;
    if (e.against == ErrorReference::Finest) {
      const auto refs = finestReferences(resolution, group, values, largest);
      for (std::size_t i = 0; i < study.rows.size(); ++i) {
        if (!refs[i]) continue;
        study.rows[i].cells[k].reference = values[*refs[i]];
        study.rows[i].cells[k].is_reference = *refs[i] == i;
      }
    }
    for (std::size_t i = 0; i < study.rows.size(); ++i) {
      // The next more resolved case: the nearest resolution beyond this one, in the same group.
      std::optional<std::size_t> next;
      for (std::size_t j = 0; j < study.rows.size(); ++j) {
        if (group[j] != group[i] || !std::isfinite(values[j]) || !std::isfinite(resolution[j]))
          continue;
        const bool beyond = largest ? resolution[j] > resolution[i] : resolution[j] < resolution[i];
        if (!beyond) continue;
        const bool nearer = !next || (largest ? resolution[j] < resolution[*next]
                                              : resolution[j] > resolution[*next]);
        if (nearer) next = j;
      }
      if (next) study.rows[i].cells[k].change = relativeError(values[i], values[*next]);
    }
  }
  for (auto& row : study.rows)
    for (auto& cell : row.cells)
      cell.error = cell.is_reference ? 0.0 : relativeError(cell.value, cell.reference);
  // Slopes, over the cases that are not their own reference (an error of exactly 0).
  for (std::size_t k = 0; k < input.errors.size(); ++k) {
    std::vector<double> x, wall, err;
    for (const auto& row : study.rows) {
      if (row.cells[k].is_reference) continue;
      x.push_back(study.x_parameter < row.swept.size() ? row.swept[study.x_parameter].value : kNaN);
      wall.push_back(row.solve_seconds);
      err.push_back(row.cells[k].error);
    }
    study.slopes.push_back({logLogSlope(x, err), logLogSlope(wall, err)});
  }
  std::vector<double> x, dt;
  for (const auto& row : study.rows) {
    x.push_back(study.x_parameter < row.swept.size() ? row.swept[study.x_parameter].value : kNaN);
    dt.push_back(row.dt);
  }
  study.dt_slope = logLogSlope(x, dt);
  return study;
}

std::string verificationJson(const std::vector<VerificationStudy>& studies) {
  json out;
  out["format"] = 1;
  out["fdem_version"] = FDEM_VERSION;
  json list = json::array();
  for (const auto& s : studies) {
    json errors = json::array();
    for (std::size_t k = 0; k < s.errors.size(); ++k) {
      const ErrorSpec& e = s.errors[k];
      json entry = {{"figure", e.figure},
                    {"label", s.figures[k].label},
                    {"unit", s.figures[k].unit},
                    {"against", againstKey(e.against)},
                    {"kind", e.against == ErrorReference::Finest ? "convergence" : "reference"},
                    {"slope_against_parameter", numberOrNull(s.slopes[k].against_parameter)},
                    {"slope_against_wall", numberOrNull(s.slopes[k].against_wall)}};
      if (e.against == ErrorReference::Finest) {
        entry["resolution"] = e.resolution;
        entry["finest"] = e.finest_is_largest ? "largest" : "smallest";
      }
      if (e.against == ErrorReference::Value) entry["value"] = e.value;
      errors.push_back(entry);
    }
    json cases = json::array();
    for (const auto& row : s.rows) {
      json swept = json::object();
      for (const auto& v : row.swept)
        swept[v.path] = {{"text", v.text}, {"value", numberOrNull(v.value)}};
      json cells = json::object();
      for (std::size_t k = 0; k < s.errors.size(); ++k) {
        const ErrorCell& c = row.cells[k];
        cells[s.errors[k].figure] = {{"value", numberOrNull(c.value)},
                                     {"reference", numberOrNull(c.reference)},
                                     {"error", numberOrNull(c.error)},
                                     {"change_from_next_finer", numberOrNull(c.change)},
                                     {"is_reference", c.is_reference}};
      }
      cases.push_back({{"name", row.name},
                       {"status", row.status},
                       {"reason", row.reason},
                       {"swept", swept},
                       {"wall_seconds", row.wall_seconds},
                       {"solve_seconds", numberOrNull(row.solve_seconds)},
                       {"dt", numberOrNull(row.dt)},
                       {"steps", numberOrNull(row.steps)},
                       {"errors", cells}});
    }
    list.push_back(
        {{"name", s.name},
         {"description", s.description},
         {"parameters", s.parameters},
         {"plotted_parameter",
          s.x_parameter < s.parameters.size() ? json(s.parameters[s.x_parameter]) : json(nullptr)},
         {"dt_slope", numberOrNull(s.dt_slope)},
         {"errors", errors},
         {"cases", cases}});
  }
  out["studies"] = list;
  return out.dump(2) + "\n";
}

std::string verificationMarkdown(const std::vector<VerificationStudy>& studies,
                                 const std::vector<std::vector<std::string>>& pictures,
                                 const std::string& pictures_note) {
  std::string md = fmt::format(
      "# fdem verification: speed against error\n\nfdem {}. {} studies. Errors are relative: "
      "|value − reference| / |reference| (|value| when the reference is 0). A *convergence* "
      "error is measured against the study's most resolved case (whose own error is 0, shown "
      "as `ref`), a *reference* error against a closed form or a fixed value. \"change\" is the "
      "relative change from the next more resolved case (on halving h: VERIFICATION.md P5). "
      "Wall times: `solve` is the solve loop (run.json), `total` mesh + solve + post. Slopes are "
      "least-squares fits of log error against log of the swept parameter and of the solve wall "
      "time, over the cases other than the reference.\n",
      FDEM_VERSION, studies.size());
  if (!pictures_note.empty()) md += "\n" + pictures_note + "\n";
  for (std::size_t s = 0; s < studies.size(); ++s) {
    const VerificationStudy& st = studies[s];
    md += fmt::format("\n## {}\n\n", st.name);
    if (!st.description.empty()) md += st.description + "\n\n";
    md += "Swept: ";
    for (std::size_t p = 0; p < st.parameters.size(); ++p)
      md += fmt::format("{}`{}`", p ? ", " : "", st.parameters[p]);
    md += fmt::format(". Cases: {} (their comparison: `{}/comparison.md` of the run).\n\n",
                      st.rows.size(), st.name);
    for (std::size_t k = 0; k < st.errors.size(); ++k) {
      const auto& f = st.figures[k];
      md += fmt::format(
          "- **{}**{}: against {}; slope of the error against {}: {}, against the "
          "solve wall time: {}.\n",
          f.label, f.unit.empty() ? "" : " (" + f.unit + ")", againstText(st.errors[k]),
          st.x_parameter < st.parameters.size() ? st.parameters[st.x_parameter] : "the parameter",
          slopeText(st.slopes[k].against_parameter), slopeText(st.slopes[k].against_wall));
    }
    md += fmt::format(
        "- time step: slope of log dt against log {}: {}.\n\n",
        st.x_parameter < st.parameters.size() ? st.parameters[st.x_parameter] : "the parameter",
        slopeText(st.dt_slope));
    md += "| case | status |";
    for (const auto& p : st.parameters) md += fmt::format(" {} |", p);
    md += " dt (s) | steps | solve (s) | total (s) |";
    for (std::size_t k = 0; k < st.errors.size(); ++k) {
      const std::string& key = st.errors[k].figure;
      md += fmt::format(" {} | {} ref | {} error | {} change |", key, key, key, key);
    }
    md += "\n|---|---|";
    for (std::size_t i = 0; i < st.parameters.size() + 4 + 4 * st.errors.size(); ++i) md += "---|";
    md += "\n";
    for (const auto& row : st.rows) {
      md += fmt::format("| {} | {} |", row.name, row.status);
      for (const auto& v : row.swept) md += fmt::format(" {} |", v.text);
      md += fmt::format(" {} | {} | {} | {:.1f} |", cell(row.dt), cell(row.steps),
                        cell(row.solve_seconds), row.wall_seconds);
      for (const auto& c : row.cells)
        md += fmt::format(" {} | {} | {} | {} |", cell(c.value), cell(c.reference),
                          c.is_reference ? "ref" : cell(c.error), cell(c.change));
      md += "\n";
    }
    for (const auto& row : st.rows)
      if (row.status != "done")
        md += fmt::format("\n- {}: {}{}", row.name, row.status,
                          row.reason.empty() ? "" : " — " + row.reason);
    if (s < pictures.size() && !pictures[s].empty()) {
      md += "\n";
      for (const auto& p : pictures[s]) md += fmt::format("\n![{}]({})\n", p, p);
    }
  }
  return md;
}

std::vector<std::vector<std::string>> renderVerificationPlots(
    const std::vector<VerificationStudy>& studies, const fs::path& dir) {
  std::vector<std::vector<std::string>> all;
  for (const VerificationStudy& st : studies) {
    std::vector<std::string> files;
    const bool has_x = st.x_parameter < st.parameters.size();
    const std::string x_name = has_x ? st.parameters[st.x_parameter] : "";
    // One chart: a series per error, x from the row. Log axes where the values allow.
    const auto chart = [&](const std::string& suffix, const std::string& title,
                           const std::string& x_label, auto x_of) {
      Chart c;
      c.title = fmt::format("{}: {}", st.name, title);
      c.x_label = x_label;
      c.y_label = "relative error";
      std::vector<ChartSeries> series;
      double x_lo = std::numeric_limits<double>::max(), x_hi = 0;
      double y_lo = std::numeric_limits<double>::max(), y_hi = 0;
      bool positive_x = true;
      for (std::size_t k = 0; k < st.errors.size(); ++k) {
        std::vector<std::pair<double, double>> points;
        for (const auto& row : st.rows) {
          const double x = x_of(row), y = row.cells[k].error;
          if (!std::isfinite(x) || !std::isfinite(y) || row.cells[k].is_reference) continue;
          points.emplace_back(x, y);
        }
        if (points.empty()) continue;
        std::sort(points.begin(), points.end());
        ChartSeries s{fmt::format("{} ({})", st.errors[k].figure,
                                  st.errors[k].against == ErrorReference::Finest ? "convergence"
                                                                                 : "reference"),
                      {},
                      {}};
        for (const auto& [x, y] : points) {
          s.x.push_back(x);
          s.y.push_back(y);
          positive_x = positive_x && x > 0;
          x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x);
          if (y > 0) y_lo = std::min(y_lo, y), y_hi = std::max(y_hi, y);
        }
        series.push_back(std::move(s));
      }
      if (series.empty()) return;
      c.log_x = positive_x && x_hi > 10.0 * x_lo;
      c.log_y = y_hi > 10.0 * y_lo;
      if (c.log_y)
        for (auto& s : series) {
          ChartSeries kept{s.label, {}, {}};
          for (std::size_t i = 0; i < s.x.size(); ++i)
            if (s.y[i] > 0) kept.x.push_back(s.x[i]), kept.y.push_back(s.y[i]);
          s = std::move(kept);
        }
      // A line needs two points (a study of two cases has one error beside its reference).
      std::erase_if(series, [](const ChartSeries& s) { return s.x.size() < 2; });
      if (series.empty()) return;
      c.series = std::move(series);
      const std::string file = fmt::format("verification_{}_{}.png", safeFileName(st.name), suffix);
      plotChart(c, dir / file, 1000, 650);
      files.push_back(file);
    };
    chart("error_vs_wall", "error against solve wall time", "solve wall time (s)",
          [](const VerificationRow& r) { return r.solve_seconds; });
    if (has_x)
      chart("error_vs_parameter", "error against " + x_name, x_name + " (SI)",
            [&](const VerificationRow& r) { return r.swept[st.x_parameter].value; });
    // The time step against the parameter, when it changes (the penalty's dt ~ alpha^-1/2).
    if (has_x) {
      ChartSeries dt{"dt", {}, {}};
      for (const auto& row : st.rows)
        if (std::isfinite(row.dt) && row.dt > 0)
          dt.x.push_back(row.swept[st.x_parameter].value), dt.y.push_back(row.dt);
      const auto [lo, hi] = std::minmax_element(dt.y.begin(), dt.y.end());
      if (dt.x.size() >= 2 && *hi > 1.01 * *lo) {
        std::vector<std::size_t> order(dt.x.size());
        for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
        std::sort(order.begin(), order.end(),
                  [&](std::size_t a, std::size_t b) { return dt.x[a] < dt.x[b]; });
        ChartSeries sorted{"time step", {}, {}};
        for (std::size_t i : order) sorted.x.push_back(dt.x[i]), sorted.y.push_back(dt.y[i]);
        Chart c;
        c.title = fmt::format("{}: time step against {}", st.name, x_name);
        c.x_label = x_name + " (SI)";
        c.y_label = "dt (s)";
        const auto [x_lo, x_hi] = std::minmax_element(sorted.x.begin(), sorted.x.end());
        c.log_x = *x_lo > 0 && *x_hi > 10.0 * *x_lo;
        c.log_y = c.log_x;
        c.series = {sorted};
        const std::string file = fmt::format("verification_{}_dt.png", safeFileName(st.name));
        plotChart(c, dir / file, 1000, 650);
        files.push_back(file);
      }
    }
    all.push_back(std::move(files));
  }
  return all;
}

}  // namespace fdem::postprocess
