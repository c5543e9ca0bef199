// One figure of a case's report.json by its key, as the comparison and the verification report
// name them (private to the postprocess library).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace fdem::postprocess {

inline constexpr const char* kCrackLengthPrefix = "crack_length_";
inline constexpr const char* kFractureEnergyPrefix = "fracture_energy_";
inline constexpr const char* kMaxStretchPrefix = "max_stretch_";
// A 3D glass ply's radial cracks (report.json `cracks.per_ply.<ply>.radial`): in the model and
// in the full pane. Neither prefix is the start of the other.
inline constexpr const char* kRadialCracksModelPrefix = "radial_cracks_model_";
inline constexpr const char* kRadialCracksPanePrefix = "radial_cracks_full_pane_";

// The number at a JSON pointer; NaN when absent, null or not a number.
double numberAt(const nlohmann::json& j, const std::string& pointer);

// peak_contact_force, contact_duration, energy_absorbed, fracture_energy,
// max_back_face_deflection, glass_fragments, free_glass_mass, cone_angle, contact_half_width and
// contact_peak_force (at the contact's peak, from the step averages, else from the frames),
// peak_frame_force, energy_balance_error, crack_length (all plies), crack_length_<ply>,
// fracture_energy_<ply> (a glass ply's crack joints), interface_debonding, interlayer_tearing,
// final_back_face_deflection, impactor_final_velocity (y: > 0 rebounding; z of a 3D report),
// max_stretch_<ply>, radial_cracks_model_<ply> and radial_cracks_full_pane_<ply> (a 3D glass
// ply's radial count, `cracks.per_ply.<ply>.radial.model_count` / `full_pane_count`); NaN for a
// figure the report does not have (or an unknown key).
double reportFigure(const nlohmann::json& report, const std::string& key);

}  // namespace fdem::postprocess
