// Comparison of a study's cases from their report.json files (see comparison.hpp).
#include "fdem/postprocess/comparison.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "fdem/common/error.hpp"
#include "fdem/common/files.hpp"
#include "fdem/postprocess/pictures.hpp"
#include "report_figures.hpp"

namespace fdem::postprocess {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string cell(double v) {
  return std::isfinite(v) ? fmt::format("{:.6g}", v) : "";
}

}  // namespace

ComparisonTable buildComparison(const std::vector<ComparisonCase>& cases) {
  ComparisonTable table;
  if (!cases.empty())
    for (const auto& s : cases.front().swept) table.parameters.push_back(s.path);
  std::vector<json> reports(cases.size());
  std::vector<std::string> plies;        // in first-seen order
  std::vector<std::string> glass_plies;  // those that can crack (report.json `plies[].brittle`)
  bool any_three_d = false;              // a 3D report: radial counts per glass ply
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const ComparisonCase& c = cases[i];
    std::vector<std::string> paths;
    for (const auto& s : c.swept) paths.push_back(s.path);
    if (paths != table.parameters)
      throw InputError(c.name,
                       "sweeps other parameters than the first case; cases of one study "
                       "share their swept parameters");
    if (c.status != "done") continue;
    try {
      reports[i] = json::parse(readFileBytes(c.report_json));
    } catch (const json::exception& e) {
      throw InputError(c.report_json.string(), fmt::format("is not valid JSON: {}", e.what()));
    } catch (const std::exception& e) {
      throw InputError(c.report_json.string(), fmt::format("cannot be read: {}", e.what()));
    }
    any_three_d = any_three_d || (reports[i].contains("dimension") && reports[i]["dimension"] == 3);
    // Plies in the laminate's order (report.json `plies[]`), top to bottom.
    if (reports[i].contains("plies") && reports[i]["plies"].is_array())
      for (const json& ply : reports[i]["plies"]) {
        const std::string name = ply.value("name", "");
        if (!name.empty() && std::find(plies.begin(), plies.end(), name) == plies.end())
          plies.push_back(name);
        if (!name.empty() && ply.value("brittle", false) &&
            std::find(glass_plies.begin(), glass_plies.end(), name) == glass_plies.end())
          glass_plies.push_back(name);
      }
  }

  table.metrics = {{"peak_contact_force", "peak contact force", "N/m"},
                   {"contact_duration", "contact duration", "s"},
                   {"energy_absorbed", "energy absorbed (impactor's loss)", "J/m"},
                   {"fracture_energy", "fracture energy", "J/m"},
                   {"max_back_face_deflection", "maximum back-face deflection", "m"},
                   {"final_back_face_deflection", "back-face deflection, last frame", "m"},
                   {"impactor_final_velocity", "impactor's final velocity (y)", "m/s"},
                   {"interface_debonding", "interface debonding", "J/m"},
                   {"interlayer_tearing", "interlayer tearing", "J/m"}};
  for (const auto& ply : plies)
    table.metrics.push_back({kCrackLengthPrefix + ply, "crack length, " + ply, "m"});
  for (const auto& ply : glass_plies)
    table.metrics.push_back({kFractureEnergyPrefix + ply, "glass fracture energy, " + ply, "J/m"});
  for (const auto& ply : plies)
    if (std::find(glass_plies.begin(), glass_plies.end(), ply) == glass_plies.end())
      table.metrics.push_back({kMaxStretchPrefix + ply, "largest stretch, " + ply, ""});
  if (any_three_d)
    for (const auto& ply : glass_plies) {
      table.metrics.push_back(
          {kRadialCracksModelPrefix + ply, "radial cracks, " + ply + ", model", ""});
      table.metrics.push_back(
          {kRadialCracksPanePrefix + ply, "radial cracks, " + ply + ", full pane", ""});
    }
  table.metrics.push_back({"glass_fragments", "glass fragments", ""});
  table.metrics.push_back({"free_glass_mass", "free glass mass", "kg/m"});
  table.metrics.push_back({"cone_angle", "cone angle", "deg"});
  table.metrics.push_back({"wall_seconds", "wall time", "s"});

  for (std::size_t i = 0; i < cases.size(); ++i) {
    const ComparisonCase& c = cases[i];
    ComparisonRow row{c.name, c.status, c.reason, c.swept, {}};
    const json& r = reports[i];
    for (const auto& m : table.metrics) {
      double v = kNaN;
      if (m.key == "wall_seconds") {
        v = c.wall_seconds;
      } else if (c.status == "done") {
        v = reportFigure(r, m.key);
      }
      row.values.push_back(v);
    }
    table.rows.push_back(std::move(row));
  }
  return table;
}

std::string comparisonJson(const ComparisonTable& table) {
  json out;
  out["parameters"] = table.parameters;
  json metrics = json::array();
  for (const auto& m : table.metrics)
    metrics.push_back({{"key", m.key}, {"label", m.label}, {"unit", m.unit}});
  out["metrics"] = metrics;
  json cases = json::array();
  for (const auto& row : table.rows) {
    json swept = json::object();
    for (const auto& s : row.swept)
      swept[s.path] = {{"text", s.text},
                       {"value", std::isfinite(s.value) ? json(s.value) : json(nullptr)}};
    json values = json::object();
    for (std::size_t k = 0; k < table.metrics.size(); ++k)
      values[table.metrics[k].key] =
          std::isfinite(row.values[k]) ? json(row.values[k]) : json(nullptr);
    cases.push_back({{"name", row.name},
                     {"status", row.status},
                     {"reason", row.reason},
                     {"swept", swept},
                     {"values", values}});
  }
  out["cases"] = cases;
  return out.dump(2) + "\n";
}

std::string comparisonCsv(const ComparisonTable& table) {
  // Case names join their parameters with commas: such fields are quoted (RFC 4180).
  auto field = [](std::string& csv, const std::string& text) {
    csv.push_back(',');
    if (text.find_first_of(",\"\n") == std::string::npos) {
      csv.append(text);
      return;
    }
    csv.push_back('"');
    for (char ch : text) {
      if (ch == '"') csv.push_back('"');
      csv.push_back(ch);
    }
    csv.push_back('"');
  };
  std::string csv = "case";
  field(csv, "status");
  for (const auto& p : table.parameters) field(csv, p);
  for (const auto& m : table.metrics) field(csv, m.key);
  csv.push_back('\n');
  for (const auto& row : table.rows) {
    std::string line;
    field(line, row.name);
    csv.append(line.substr(1));  // the first field has no leading comma
    field(csv, row.status);
    for (const auto& s : row.swept) field(csv, std::isfinite(s.value) ? cell(s.value) : s.text);
    for (double v : row.values) field(csv, cell(v));
    csv.push_back('\n');
  }
  return csv;
}

std::string comparisonMarkdown(const ComparisonTable& table,
                               const std::vector<std::string>& pictures,
                               const std::string& pictures_note) {
  std::string md = fmt::format("# fdem study comparison\n\n{} cases", table.rows.size());
  if (!table.parameters.empty()) {
    md += ", swept: ";
    for (std::size_t i = 0; i < table.parameters.size(); ++i)
      md += fmt::format("{}`{}`", i ? ", " : "", table.parameters[i]);
  }
  md += ".\n\n| case | status |";
  for (const auto& p : table.parameters) md += fmt::format(" {} |", p);
  for (const auto& m : table.metrics)
    md +=
        m.unit.empty() ? fmt::format(" {} |", m.label) : fmt::format(" {} ({}) |", m.label, m.unit);
  md += "\n|---|---|";
  for (std::size_t i = 0; i < table.parameters.size() + table.metrics.size(); ++i) md += "---|";
  md += "\n";
  for (const auto& row : table.rows) {
    md += fmt::format("| {} | {} |", row.name, row.status);
    for (const auto& s : row.swept) md += fmt::format(" {} |", s.text);
    for (double v : row.values) md += fmt::format(" {} |", std::isfinite(v) ? cell(v) : "—");
    md += "\n";
  }
  bool any_failed = false;
  for (const auto& row : table.rows)
    if (row.status != "done") any_failed = true;
  if (any_failed) {
    md += "\n## Cases without a report\n\n";
    for (const auto& row : table.rows)
      if (row.status != "done")
        md += fmt::format("- {}: {}{}\n", row.name, row.status,
                          row.reason.empty() ? "" : " — " + row.reason);
  }
  if (!pictures_note.empty()) md += "\n" + pictures_note + "\n";
  if (!pictures.empty()) {
    md += "\n## Plots\n\n";
    for (const auto& p : pictures) md += fmt::format("![{}]({})\n\n", p, p);
  }
  return md;
}

std::vector<std::string> renderComparisonPlots(const ComparisonTable& table, const fs::path& dir,
                                               bool series_per_other_values) {
  std::vector<std::string> files;
  // The x axis: the first parameter whose done cases all have numbers.
  std::size_t x_param = table.parameters.size();
  for (std::size_t p = 0; p < table.parameters.size() && x_param == table.parameters.size(); ++p) {
    bool numeric = true;
    for (const auto& row : table.rows)
      if (row.status == "done" && !std::isfinite(row.swept[p].value)) numeric = false;
    if (numeric) x_param = p;
  }
  if (x_param == table.parameters.size()) return files;
  std::vector<const ComparisonRow*> done;
  for (const auto& row : table.rows)
    if (row.status == "done") done.push_back(&row);
  if (done.size() < 2) return files;
  double lo = std::numeric_limits<double>::max(), hi = std::numeric_limits<double>::lowest();
  for (const auto* row : done) {
    lo = std::min(lo, row->swept[x_param].value);
    hi = std::max(hi, row->swept[x_param].value);
  }
  const bool log_x = lo > 0 && hi / lo > 30.0;
  // One series per combination of the other swept values, in first-seen order.
  std::vector<std::string> series_names;
  std::vector<std::vector<const ComparisonRow*>> series_rows;
  for (const auto* row : done) {
    std::string name;
    for (std::size_t p = 0; p < row->swept.size() && series_per_other_values; ++p)
      if (p != x_param)
        name += fmt::format("{}{}={}", name.empty() ? "" : ", ", row->swept[p].path,
                            row->swept[p].text);
    const auto it = std::find(series_names.begin(), series_names.end(), name);
    if (it == series_names.end()) {
      series_names.push_back(name);
      series_rows.push_back({row});
    } else {
      series_rows[static_cast<std::size_t>(it - series_names.begin())].push_back(row);
    }
  }
  for (std::size_t k = 0; k < table.metrics.size(); ++k) {
    const ComparisonMetric& m = table.metrics[k];
    Chart chart;
    chart.title = fmt::format("{} against {}", m.label, table.parameters[x_param]);
    chart.x_label = fmt::format("{} (SI)", table.parameters[x_param]);
    chart.y_label = m.unit.empty() ? m.label : fmt::format("{} ({})", m.label, m.unit);
    chart.log_x = log_x;
    for (std::size_t s = 0; s < series_rows.size(); ++s) {
      std::vector<std::pair<double, double>> points;
      for (const auto* row : series_rows[s])
        if (std::isfinite(row->values[k]))
          points.emplace_back(row->swept[x_param].value, row->values[k]);
      if (points.empty()) continue;
      std::sort(points.begin(), points.end());
      ChartSeries series{series_names[s].empty() ? m.label : series_names[s], {}, {}};
      for (const auto& [x, y] : points) {
        series.x.push_back(x);
        series.y.push_back(y);
      }
      chart.series.push_back(std::move(series));
    }
    if (chart.series.empty()) continue;
    const std::string file = fmt::format("comparison_{}.png", m.key);
    plotChart(chart, dir / file, 1000, 650);
    files.push_back(file);
  }
  return files;
}

}  // namespace fdem::postprocess
