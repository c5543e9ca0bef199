// Figures of a case's report.json by key (see report_figures.hpp).
#include "report_figures.hpp"

#include <limits>

namespace fdem::postprocess {
namespace {

using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

double numberAt(const json& j, const std::string& pointer) {
  const json::json_pointer p(pointer);
  if (!j.contains(p)) return kNaN;
  const json& v = j.at(p);
  return v.is_number() ? v.get<double>() : kNaN;
}

double reportFigure(const json& report, const std::string& key) {
  if (key == "peak_contact_force") return numberAt(report, "/impact_summary/peak_contact_force");
  if (key == "contact_duration") return numberAt(report, "/impact_summary/contact_duration");
  if (key == "energy_absorbed") return numberAt(report, "/impact_summary/energy/absorbed");
  if (key == "fracture_energy") return numberAt(report, "/impact_summary/energy/fracture");
  if (key == "max_back_face_deflection")
    return numberAt(report, "/impact_summary/max_back_face_deflection");
  if (key == "final_back_face_deflection")
    return numberAt(report, "/impact_summary/final_back_face_deflection");
  if (key == "impactor_final_velocity")
    return numberAt(report, "/impact_summary/impactor_final_velocity/1");
  if (key == "interface_debonding")
    return numberAt(report, "/impact_summary/energy/interface_debonding");
  if (key == "interlayer_tearing")
    return numberAt(report, "/impact_summary/energy/interlayer_tearing");
  if (key.starts_with(kMaxStretchPrefix)) {
    // By the object, not a pointer spelled from the ply's name (which may hold '/' or '~').
    const std::string ply = key.substr(std::string(kMaxStretchPrefix).size());
    const json::json_pointer per_ply("/impact_summary/max_stretch_per_ply");
    if (!report.contains(per_ply) || !report.at(per_ply).is_object()) return kNaN;
    const json& stretch = report.at(per_ply);
    if (!stretch.contains(ply) || !stretch.at(ply).is_object()) return kNaN;
    return numberAt(stretch.at(ply), "/max");
  }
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
  if (key == "cone_angle") return numberAt(report, "/cone/mean_angle_deg");
  if (key.starts_with(kFractureEnergyPrefix)) {
    const std::string ply = key.substr(std::string(kFractureEnergyPrefix).size());
    const json::json_pointer per_ply("/impact_summary/energy/glass_fracture_per_ply");
    if (!report.contains(per_ply) || !report.at(per_ply).is_object()) return kNaN;
    const json& energies = report.at(per_ply);
    return energies.contains(ply) && energies.at(ply).is_number() ? energies.at(ply).get<double>()
                                                                  : kNaN;
  }
  const json::json_pointer plies("/cracks/crack_length_per_ply");
  if (!report.contains(plies) || !report.at(plies).is_object()) return kNaN;
  if (key == "crack_length") {
    double total = 0;
    for (const auto& [ply, length] : report.at(plies).items())
      if (length.is_number()) total += length.get<double>();
    return total;
  }
  if (key.starts_with(kCrackLengthPrefix)) {
    const std::string ply = key.substr(std::string(kCrackLengthPrefix).size());
    const json& per_ply = report.at(plies);
    return per_ply.contains(ply) && per_ply.at(ply).is_number() ? per_ply.at(ply).get<double>()
                                                                : kNaN;
  }
  return kNaN;
}

}  // namespace fdem::postprocess
