// Figures of a case's report.json by key (see report_figures.hpp).
#include "report_figures.hpp"

#include <limits>
#include <optional>

namespace fdem::postprocess {
namespace {

using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The number a ply's entry of a per-ply object holds (`field` of it when the entry is an
// object), looked up by the object rather than by a pointer spelled from the ply's name, which
// may hold '/' or '~'; NaN when any part is missing.
double perPly(const json& report, const char* object, const std::string& ply,
              const char* field = nullptr) {
  const json::json_pointer at(object);
  if (!report.contains(at) || !report.at(at).is_object()) return kNaN;
  const json& per_ply = report.at(at);
  if (!per_ply.contains(ply)) return kNaN;
  const json& entry = per_ply.at(ply);
  if (field == nullptr) return entry.is_number() ? entry.get<double>() : kNaN;
  return entry.is_object() && entry.contains(field) && entry.at(field).is_number()
             ? entry.at(field).get<double>()
             : kNaN;
}

// A glass ply's radial count in a 3D report: `cracks.per_ply.<ply>.radial.<field>`; NaN when
// any part is missing (a 2D report has none).
double radialCount(const json& report, const std::string& ply, const char* field) {
  const json::json_pointer at("/cracks/per_ply");
  if (!report.contains(at) || !report.at(at).is_object()) return kNaN;
  const json& per_ply = report.at(at);
  if (!per_ply.contains(ply) || !per_ply.at(ply).is_object()) return kNaN;
  const json& entry = per_ply.at(ply);
  if (!entry.contains("radial") || !entry.at("radial").is_object()) return kNaN;
  const json& radial = entry.at("radial");
  return radial.contains(field) && radial.at(field).is_number() ? radial.at(field).get<double>()
                                                                : kNaN;
}

// The ply a per-ply key names after its prefix, when it has that prefix.
std::optional<std::string> plyOf(const std::string& key, const char* prefix) {
  if (!key.starts_with(prefix)) return std::nullopt;
  return key.substr(std::string(prefix).size());
}

}  // namespace

double numberAt(const json& j, const std::string& pointer) {
  const json::json_pointer p(pointer);
  if (!j.contains(p)) return kNaN;
  const json& v = j.at(p);
  return v.is_number() ? v.get<double>() : kNaN;
}

double reportFigure(const json& report, const std::string& key) {
  // A 3D report (docs/output.md "3D report") keeps the impactor's vertical velocity in z and the
  // cone's single angle in angle_deg; a 2D one in y and mean_angle_deg.
  const bool three_d = report.contains("dimension") && report.at("dimension") == 3;
  if (key == "peak_contact_force") return numberAt(report, "/impact_summary/peak_contact_force");
  if (key == "contact_duration") return numberAt(report, "/impact_summary/contact_duration");
  if (key == "energy_absorbed") return numberAt(report, "/impact_summary/energy/absorbed");
  if (key == "fracture_energy") return numberAt(report, "/impact_summary/energy/fracture");
  if (key == "max_back_face_deflection")
    return numberAt(report, "/impact_summary/max_back_face_deflection");
  if (key == "final_back_face_deflection")
    return numberAt(report, "/impact_summary/final_back_face_deflection");
  if (key == "impactor_final_velocity")
    return numberAt(report, three_d ? "/impact_summary/impactor_final_velocity/2"
                                    : "/impact_summary/impactor_final_velocity/1");
  if (key == "interface_debonding")
    return numberAt(report, "/impact_summary/energy/interface_debonding");
  if (key == "interlayer_tearing")
    return numberAt(report, "/impact_summary/energy/interlayer_tearing");
  if (const auto ply = plyOf(key, kMaxStretchPrefix))
    return perPly(report, "/impact_summary/max_stretch_per_ply", *ply, "max");
  if (const auto ply = plyOf(key, kRadialCracksModelPrefix))
    return radialCount(report, *ply, "model_count");
  if (const auto ply = plyOf(key, kRadialCracksPanePrefix))
    return radialCount(report, *ply, "full_pane_count");
  if (key == "glass_fragments") return numberAt(report, "/fragments/glass_pieces");
  if (key == "free_glass_mass") return numberAt(report, "/fragments/free_glass_mass");
  // At the contact's peak from the step averages, else (older results) from the frames.
  const bool averaged = report.contains(json::json_pointer("/impact/peak_contact")) &&
                        report.at(json::json_pointer("/impact/peak_contact")).is_object();
  if (key == "contact_half_width")
    return averaged ? numberAt(report, "/impact/peak_contact/half_width")
                    : numberAt(report, "/impact/peak_force_frame/half_width");
  if (key == "contact_peak_force")
    return averaged ? numberAt(report, "/impact/peak_contact/force")
                    : numberAt(report, "/impact/peak_force_frame/force");
  if (key == "peak_frame_force") return numberAt(report, "/impact/peak_force_frame/force");
  if (key == "energy_balance_error") return numberAt(report, "/energy_balance/max_abs_error");
  if (key == "cone_angle")
    return numberAt(report, three_d ? "/cone/angle_deg" : "/cone/mean_angle_deg");
  if (const auto ply = plyOf(key, kFractureEnergyPrefix))
    return perPly(report, "/impact_summary/energy/glass_fracture_per_ply", *ply);
  const json::json_pointer plies("/cracks/crack_length_per_ply");
  if (!report.contains(plies) || !report.at(plies).is_object()) return kNaN;
  if (key == "crack_length") {
    double total = 0;
    for (const auto& [ply, length] : report.at(plies).items())
      if (length.is_number()) total += length.get<double>();
    return total;
  }
  if (const auto ply = plyOf(key, kCrackLengthPrefix))
    return perPly(report, "/cracks/crack_length_per_ply", *ply);
  return kNaN;
}

}  // namespace fdem::postprocess
