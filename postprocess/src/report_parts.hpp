// Pieces of the report files that the 2D and the 3D report share (private to the postprocess
// library): the fitted size laws as report.json objects and report.md lines, and the number
// format of report.md.
#pragma once

#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "fdem/postprocess/fragments.hpp"
#include "fdem/postprocess/run_report.hpp"

namespace fdem::postprocess {

inline std::string num(double v) {
  return fmt::format("{:.6g}", v);
}

inline nlohmann::json histogramJson(const SizeHistogram& h) {
  return {{"edges", h.edges}, {"counts", h.counts}};
}

inline nlohmann::json weibullJson(const WeibullFit& w) {
  return {{"valid", w.valid},
          {"shape_k", w.shape_k},
          {"scale_lambda", w.scale_lambda},
          {"ks_distance", w.ks_distance},
          {"count", w.count}};
}

inline nlohmann::json powerLawJson(const PowerLawFit& p) {
  return {{"valid", p.valid},
          {"exponent_b", p.exponent_b},
          {"size_min", p.size_min},
          {"ks_distance", p.ks_distance},
          {"count", p.count}};
}

// report.json's last keys: `pictures`, `pictures_note` and `timing` (the phases' seconds).
inline void addPicturesAndTiming(nlohmann::json& report, const std::vector<ReportPicture>& pictures,
                                 const std::string& pictures_note,
                                 const std::vector<std::pair<std::string, double>>& seconds) {
  nlohmann::json picture_list = nlohmann::json::array();
  for (const auto& p : pictures) picture_list.push_back({{"file", p.file}, {"caption", p.caption}});
  report["pictures"] = picture_list;
  report["pictures_note"] = pictures_note;
  nlohmann::json timing = nlohmann::json::object();
  for (const auto& [phase, s] : seconds) timing[phase] = s;
  report["timing"] = timing;
}

// The report.md lines of the two fits ("- Weibull: …\n- power law: …\n").
inline std::string fittedLawLines(const WeibullFit& w, const PowerLawFit& p) {
  std::string md = w.valid ? fmt::format("- Weibull: k = {}, λ = {} m, KS D = {}\n", num(w.shape_k),
                                         num(w.scale_lambda), num(w.ks_distance))
                           : "- Weibull: not fitted (fewer than two distinct glass piece sizes)\n";
  md += p.valid ? fmt::format("- power law: b = {}, d_min = {} m, KS D = {}\n", num(p.exponent_b),
                              num(p.size_min), num(p.ks_distance))
                : "- power law: not fitted\n";
  return md;
}

}  // namespace fdem::postprocess
