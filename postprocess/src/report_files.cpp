// The report files of a run analysis: report.json (stable keys, docs/output.md), report.md, and
// the per-piece and per-crack CSV tables.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "fdem/postprocess/run_report.hpp"
#include "report_parts.hpp"

namespace fdem::postprocess {
namespace {

using nlohmann::json;

const std::vector<CrackClass>& allClasses() {
  static const std::vector<CrackClass> classes{
      CrackClass::kCone,    CrackClass::kMedian,          CrackClass::kFlexural,
      CrackClass::kLateral, CrackClass::kInterfaceDebond, CrackClass::kInterlayerTear,
      CrackClass::kOther};
  return classes;
}

double classLength(const RunAnalysis& a, CrackClass c) {
  const auto it = a.classes.length.find(c);
  return it == a.classes.length.end() ? 0.0 : it->second;
}

json flankJson(const std::optional<ConeFlank>& flank) {
  if (!flank) return nullptr;
  return {{"angle_deg", flank->angle_deg},
          {"start_radius", flank->start_radius},
          {"depth", flank->depth},
          {"base_radius", flank->base_radius},
          {"rms_residual", flank->rms_residual},
          {"points", flank->point_count},
          {"follows_mesh_lines", flank->follows_mesh_lines}};
}

json timeOrNull(double t) {
  return t >= 0 ? json(t) : json(nullptr);
}

json positiveOrNull(double v) {
  return v > 0 ? json(v) : json(nullptr);
}

json pathJson(const CrackPath& path, double rayleigh_speed) {
  if (!path.valid) return nullptr;
  return {
      {"speed", path.speed},
      // null when there is no Rayleigh speed to compare with
      {"above_rayleigh", rayleigh_speed > 0 ? json(path.speed > rayleigh_speed) : json(nullptr)},
      {"joints", path.joints},
      {"timed_joints", path.timed_joints},
      {"length", path.length},
      {"first_time", path.first_time},
      {"last_time", path.last_time},
      {"start", {path.start[0], path.start[1]}},
      {"tip", {path.tip[0], path.tip[1]}},
      {"polylines", path.polylines}};
}

// A path may run through many polylines: report.md names the first and last few, report.json
// has them all.
std::string listOf(const std::vector<std::size_t>& values) {
  constexpr std::size_t kEnds = 3;
  std::string out;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (values.size() > 2 * kEnds + 1 && i >= kEnds && i + kEnds < values.size()) {
      if (i == kEnds) out += ", …";
      continue;
    }
    out += (out.empty() ? "" : ", ") + std::to_string(values[i]);
  }
  return out;
}

// The report.md line (and report.json warning) of a ply whose fastest path is above c_R: the
// figure is said to be no crack speed, never given as one.
std::string rayleighWarning(const PlyInfo& ply) {
  const CrackPath& p = ply.fastest_path;
  return fmt::format(
      "a path of {} joints ({} mm, polylines {} of cracks.csv) fits {} m/s, faster than the "
      "Rayleigh speed (c_R = {} m/s): not physical, a sign of simultaneous nucleation or a "
      "numerical artefact, not a crack speed ({} of {} measured paths are above c_R)",
      p.timed_joints, num(1e3 * p.length), listOf(p.polylines), num(p.speed),
      num(ply.rayleigh_speed), ply.paths_above_rayleigh, ply.measured_paths);
}

// The layer's Rayleigh speed for a polyline of cracks.csv (0 for interfaces, which lie between
// two materials, and for layers without one).
double rayleighOfPolyline(const RunAnalysis& a, const CrackPolyline& line) {
  if (line.kind == kJointKindInterface || line.layer < 0 ||
      static_cast<std::size_t>(line.layer) >= a.plies.size())
    return 0.0;
  return a.plies[static_cast<std::size_t>(line.layer)].rayleigh_speed;
}

}  // namespace

std::string reportJson(const RunAnalysis& a, const std::vector<ReportPicture>& pictures,
                       const std::string& pictures_note) {
  if (a.three_d) return reportJson3d(*a.three_d, a.seconds, pictures, pictures_note);
  json report;
  report["fdem_version"] = FDEM_VERSION;
  report["results"] = a.results.string();
  report["dimension"] = 2;
  report["formulation"] = a.formulation.empty() ? json(nullptr) : json(a.formulation);
  report["frames"] = {
      {"count", a.frame_count}, {"first_time", a.first_time}, {"last_time", a.last_time}};
  report["solve"] = {{"status", a.run_status}, {"stop_reason", a.stop_reason}};
  report["warnings"] = a.run_warnings;
  report["scene_used"] = a.scene_used;
  report["impact"] = {{"x_impact", a.impact.x_impact},
                      {"y_top", a.y_top},
                      {"contact_radius", a.impact.contact_radius}};
  const ContactPeakFrame& peak_frame = a.contact_peak_frame;
  report["impact"]["peak_force_frame"] = peak_frame.found
                                             ? json{{"time", peak_frame.time},
                                                    {"window", peak_frame.window},
                                                    {"force", peak_frame.force},
                                                    {"half_width", peak_frame.half_width},
                                                    {"extent", peak_frame.extent}}
                                             : json(nullptr);
  const ContactPeak& peak = a.contact_peak;
  report["impact"]["peak_contact"] = peak.found ? json{{"time", peak.time},
                                                       {"window", peak.window},
                                                       {"force", peak.force},
                                                       {"half_width", peak.half_width}}
                                                : json(nullptr);
  report["impact"]["force_averaged"] = a.impact_summary.force_averaged;
  report["energy_balance"] = {{"max_abs_error", a.max_balance_error},
                              {"final_error", a.final_balance_error}};
  json plies = json::array();
  for (std::size_t p = 0; p < a.plies.size(); ++p) {
    const PlyInfo& ply = a.plies[p];
    plies.push_back({{"index", p},
                     {"name", ply.name},
                     {"material", ply.material},
                     {"brittle", ply.glass},
                     {"density", ply.density},
                     {"y_bottom", ply.bounds.y_bottom},
                     {"y_top", ply.bounds.y_top}});
  }
  report["plies"] = plies;

  json length_per_ply = json::object(), first_crack = json::object(), front = json::object();
  json path_speed = json::object(), speed_warnings = json::array();
  for (const PlyInfo& ply : a.plies) {
    length_per_ply[ply.name] = ply.crack_length;
    first_crack[ply.name] = timeOrNull(ply.first_crack_time);
    front[ply.name] = {{"final_radius", ply.front_radius.empty() ? 0.0 : ply.front_radius.back()},
                       {"time", ply.front_time},
                       {"radius", ply.front_radius}};
    const bool compared = ply.rayleigh_speed > 0;
    path_speed[ply.name] = {
        {"connected_cracks", ply.connected_cracks},
        {"measured_paths", ply.measured_paths},
        {"min_joints", a.path_min_joints},
        {"shear_speed", positiveOrNull(ply.shear_speed)},
        {"rayleigh_speed", positiveOrNull(ply.rayleigh_speed)},
        {"rayleigh_note", ply.rayleigh_note},
        {"paths_above_rayleigh", compared ? json(ply.paths_above_rayleigh) : json(nullptr)},
        {"above_rayleigh", compared ? json(ply.fastestAboveRayleigh()) : json(nullptr)},
        {"fastest", pathJson(ply.fastest_path, ply.rayleigh_speed)},
        {"fastest_below_rayleigh", pathJson(ply.fastest_path_below_rayleigh, ply.rayleigh_speed)}};
    if (ply.fastestAboveRayleigh())
      speed_warnings.push_back(fmt::format("{}: {}", ply.name, rayleighWarning(ply)));
  }
  json length_per_class = json::object();
  for (auto c : allClasses()) length_per_class[std::string(crackClassName(c))] = classLength(a, c);
  report["cracks"] = {{"file", a.cracks_file.empty() ? "" : a.cracks_file.filename().string()},
                      {"configuration", a.cracks_in_reference ? "reference" : "current"},
                      {"joints_damaged_or_broken", a.joints.size()},
                      {"broken_joints", a.broken.size()},
                      {"polylines", a.network.polylines.size()},
                      {"branch_points", a.network.branch_points},
                      {"end_points", a.network.end_points},
                      {"total_length", a.network.total_length},
                      {"crack_length_per_ply", length_per_ply},
                      {"length_per_class", length_per_class},
                      {"front", front},
                      {"path_speed", path_speed},
                      {"speed_warnings", speed_warnings}};

  report["cone"] = {
      {"found", a.cone.found()},
      {"verdict", a.cone.found() ? "cone" : "no cone"},
      // null in 2D unless the scene gives a 2D reference: the 22° cone is a 3D result
      {"reference_angle_deg",
       a.cone_reference_applies ? json(a.cone_reference_deg) : json(nullptr)},
      {"reference_note",
       a.cone_reference_applies ? "the scene's post.cone_reference_angle" : kNo2dConeReference},
      {"mean_angle_deg", a.cone.found() ? json(a.cone.meanAngleDeg()) : json(nullptr)},
      {"left", flankJson(a.cone.left)},
      {"right", flankJson(a.cone.right)}};

  const FragmentSummary& f = a.fragments;
  report["fragments"] = {{"pieces", f.pieces.size()},
                         {"glass_pieces", f.glass_pieces},
                         {"free_glass_pieces", f.free_glass_pieces},
                         {"free_glass_mass", f.free_glass_mass},
                         {"total_mass", f.total_mass},
                         {"single_element_pieces", a.single_element_pieces},
                         {"single_element_mass", a.single_element_mass},
                         {"histogram", histogramJson(a.histogram)},
                         {"weibull", weibullJson(a.weibull)},
                         {"power_law", powerLawJson(a.power_law)}};
  report["mass_conservation"] = {{"total", a.mass.total},
                                 {"reference", a.mass.reference},
                                 {"relative_error", a.mass.relative_error},
                                 {"conserved", a.mass.conserved}};

  const ImpactSummary& s = a.impact_summary;
  const EnergySplit& e = a.energy;
  json strain_by_ply = json::object();
  for (const PlyInfo& ply : a.plies)
    if (!ply.strain_energy.value.empty())
      strain_by_ply[ply.name] = {{"final", ply.strain_energy.value.back()},
                                 {"max", ply.strain_energy_max}};
  json stretch_by_ply = json::object();
  for (const PlyInfo& ply : a.plies)
    if (!ply.max_stretch.value.empty())
      stretch_by_ply[ply.name] = {{"max", ply.max_stretch_overall},
                                  {"max_time", ply.max_stretch_time},
                                  {"final", ply.max_stretch.value.back()}};
  json fracture_by_ply = json::object(), fracture_by_mode = json::object();
  for (const PlyInfo& ply : a.plies) {
    if (!ply.glass) continue;
    fracture_by_ply[ply.name] = ply.fracture_energy;
    fracture_by_mode[ply.name] = {{"I", ply.fracture_energy_by_mode[1]},
                                  {"II", ply.fracture_energy_by_mode[2]},
                                  {"mixed", ply.fracture_energy_by_mode[3]},
                                  {"none", ply.fracture_energy_by_mode[0]}};
  }
  report["impact_summary"] = {
      {"peak_contact_force", s.peak_force},
      {"peak_time", s.peak_time},
      {"contact_start", s.contact_start},
      {"contact_duration", s.contact_start >= 0 ? s.contact_end - s.contact_start : 0.0},
      // Still in contact at the last sample: the duration is a lower bound.
      {"contact_ongoing_at_end", s.contact_ongoing_at_end},
      {"impactor_initial_velocity", {s.initial_velocity[0], s.initial_velocity[1]}},
      {"impactor_final_velocity", {s.final_velocity[0], s.final_velocity[1]}},
      {"impactor_mass", s.impactor_mass},
      {"impactor_energy_initial", s.impactor_energy_initial},
      {"impactor_energy_final", s.impactor_energy_final},
      {"energy",
       {{"fracture", e.ledger_fracture},
        {"joint_friction", e.joint_friction},
        {"friction", e.contact_friction},
        {"dissipated", e.material_dissipation},
        {"absorbed", e.absorbed_by_target},
        {"glass_fracture", e.glass_fracture},
        {"glass_fracture_per_ply", fracture_by_ply},
        {"glass_fracture_by_mode_per_ply", fracture_by_mode},
        {"interface_debonding", e.interface_debonding},
        {"interlayer_tearing", e.interlayer_tearing},
        {"strain_per_ply", strain_by_ply}}},
      {"max_stretch_per_ply", stretch_by_ply},
      {"final_back_face_deflection",
       a.deflection.history.value.empty() ? 0.0 : a.deflection.history.value.back()},
      {"max_back_face_deflection", a.deflection.max_deflection},
      {"max_deflection_time", a.deflection.time},
      {"max_deflection_x", a.deflection.x},
      {"first_crack_time", first_crack}};

  addPicturesAndTiming(report, pictures, pictures_note, a.seconds);
  return report.dump(2) + "\n";
}

std::string reportMarkdown(const RunAnalysis& a, const std::vector<ReportPicture>& pictures,
                           const std::string& pictures_note) {
  if (a.three_d) return reportMarkdown3d(*a.three_d, pictures, pictures_note);
  const ImpactSummary& s = a.impact_summary;
  const EnergySplit& e = a.energy;
  std::string md = fmt::format("# fdem post report\n\nResults: `{}` ({} frames, t = {} s)\n\n",
                               a.results.string(), a.frame_count, num(a.last_time));
  auto picture = [&](const std::string& file) {
    for (const auto& p : pictures)
      if (p.file == file) md += fmt::format("![{}]({})\n\n*{}*\n\n", p.caption, p.file, p.caption);
  };
  for (const std::string& warning : a.run_warnings) md += "**Warning**: " + warning + "\n\n";
  if (!pictures_note.empty()) md += pictures_note + "\n\n";

  md += "## Impact\n\n";
  md += fmt::format(
      "- peak contact force: {} N/m at t = {} s; contact duration {} s{}\n", num(s.peak_force),
      num(s.peak_time), num(s.contact_start >= 0 ? s.contact_end - s.contact_start : 0.0),
      s.contact_ongoing_at_end ? " (still in contact at the end: a lower bound)" : "");
  md += fmt::format(
      "- impactor: {} kg/m, velocity ({}, {}) m/s at start, ({}, {}) m/s at the end ({})\n",
      num(s.impactor_mass), num(s.initial_velocity[0]), num(s.initial_velocity[1]),
      num(s.final_velocity[0]), num(s.final_velocity[1]),
      s.final_velocity[1] > 0 ? "rebound" : "residual");
  if (!s.force_averaged)
    md +=
        "- the contact force is sampled as snapshots (results written before fdem averaged it "
        "over the steps): a penalty contact's ringing shows in it\n";
  if (a.contact_peak.found)
    md += fmt::format(
        "- at the peak, averaged over {} s around t = {} s: force {} N/m, contact half-width {} "
        "mm\n",
        num(a.contact_peak.window), num(a.contact_peak.time), num(a.contact_peak.force),
        num(1e3 * a.contact_peak.half_width));
  md += fmt::format("- maximum back-face deflection: {} mm at t = {} s, x = {} mm\n",
                    num(1e3 * a.deflection.max_deflection), num(a.deflection.time),
                    num(1e3 * a.deflection.x));
  md += fmt::format("- impact axis x = {} m, top surface y = {} m, contact radius {} m\n\n",
                    num(a.impact.x_impact), num(a.y_top), num(a.impact.contact_radius));
  picture("force.png");
  picture("deflection.png");

  md += "## Energy (J/m)\n\n| term | energy |\n|---|---|\n";
  md += fmt::format("| impactor kinetic energy, start | {} |\n", num(s.impactor_energy_initial));
  md += fmt::format("| impactor kinetic energy, end | {} |\n", num(s.impactor_energy_final));
  md +=
      fmt::format("| absorbed by the target (impactor's loss) | {} |\n", num(e.absorbed_by_target));
  for (const PlyInfo& ply : a.plies)
    if (ply.glass)
      md += fmt::format("| glass fracture, {} (mode I / II / mixed) | {} ({} / {} / {}) |\n",
                        ply.name, num(ply.fracture_energy), num(ply.fracture_energy_by_mode[1]),
                        num(ply.fracture_energy_by_mode[2]), num(ply.fracture_energy_by_mode[3]));
  md += fmt::format("| interface debonding | {} |\n", num(e.interface_debonding));
  md += fmt::format("| interlayer tearing | {} |\n", num(e.interlayer_tearing));
  md += fmt::format("| fracture, ledger total | {} |\n", num(e.ledger_fracture));
  md += fmt::format("| joint friction | {} |\n", num(e.joint_friction));
  md += fmt::format("| contact friction | {} |\n", num(e.contact_friction));
  md +=
      fmt::format("| damping and viscoelastic relaxation | {} |\n\n", num(e.material_dissipation));
  picture("energy.png");
  picture("ply_energy.png");

  md +=
      "## Cracks\n\n| ply | glass | crack length (m) | first crack (s) | fastest path speed (m/s) "
      "| c_R (m/s) |\n|---|---|---|---|---|---|\n";
  for (const PlyInfo& ply : a.plies) {
    // The speed column holds only speeds a crack can have: at or below c_R, or not compared.
    const CrackPath& shown =
        ply.rayleigh_speed > 0 ? ply.fastest_path_below_rayleigh : ply.fastest_path;
    std::string speed = shown.valid ? num(shown.speed) : "—";
    if (ply.fastestAboveRayleigh()) speed += " (a faster path is flagged below)";
    md += fmt::format("| {} | {} | {} | {} | {} | {} |\n", ply.name, ply.glass ? "yes" : "no",
                      num(ply.crack_length),
                      ply.first_crack_time >= 0 ? num(ply.first_crack_time) : "—", speed,
                      ply.rayleigh_speed > 0 ? num(ply.rayleigh_speed) : "—");
  }
  md += fmt::format(
      "\nCrack speeds are measured along connected crack paths: from a crack's first broken "
      "joint, the shortest way through its joints to each tip, the least-squares slope of arc "
      "length on break time over paths with at least {} joints that have a break time. A crack "
      "that nucleates elsewhere is another crack, not a fast front.\n\n",
      a.path_min_joints);
  for (const PlyInfo& ply : a.plies) {
    if (ply.connected_cracks == 0) continue;
    const CrackPath& shown =
        ply.rayleigh_speed > 0 ? ply.fastest_path_below_rayleigh : ply.fastest_path;
    std::string line = fmt::format("- {} (connected cracks: {}, measured paths: {})", ply.name,
                                   ply.connected_cracks, ply.measured_paths);
    if (shown.valid)
      line += fmt::format(
          ": fastest path{} {} m/s{} over {} joints, {} mm from ({}, {}) mm to ({}, {}) mm, "
          "t = {} … {} s, cracks.csv polylines {}",
          ply.rayleigh_speed > 0 ? " at or below c_R" : "", num(shown.speed),
          ply.rayleigh_speed > 0 ? fmt::format(" ({:.2f} c_R)", shown.speed / ply.rayleigh_speed)
                                 : "",
          shown.timed_joints, num(1e3 * shown.length), num(1e3 * shown.start[0]),
          num(1e3 * shown.start[1]), num(1e3 * shown.tip[0]), num(1e3 * shown.tip[1]),
          num(shown.first_time), num(shown.last_time), listOf(shown.polylines));
    else
      line += ": no path with a sustained speed";
    if (!(ply.rayleigh_speed > 0) && !ply.rayleigh_note.empty())
      line += fmt::format(" (not compared with the Rayleigh speed: {})", ply.rayleigh_note);
    md += line + "\n";
  }
  for (const PlyInfo& ply : a.plies)
    if (ply.fastestAboveRayleigh())
      md += fmt::format("- **Warning** ({}): {}\n", ply.name, rayleighWarning(ply));
  md += fmt::format(
      "\n{} polylines, {} branch points, {} end points.\n\n| class | length (m) |\n"
      "|---|---|\n",
      a.network.polylines.size(), a.network.branch_points, a.network.end_points);
  for (auto c : allClasses())
    md += fmt::format("| {} | {} |\n", crackClassName(c), num(classLength(a, c)));
  md += "\n";
  picture("cracks_impact_zone.png");
  picture("cracks.png");

  md += "## Hertzian cone\n\n";
  // A 2D section is compared with no cone angle but a 2D reference the scene gives.
  const std::string reference =
      a.cone_reference_applies
          ? fmt::format("reference {}° (the scene's post.cone_reference_angle)",
                        num(a.cone_reference_deg))
          : std::string(kNo2dConeReference);
  if (!a.cone.found()) {
    md += fmt::format("No cone ({}).\n\n", reference);
  } else {
    md += fmt::format("Angle reference: {}.\n\n", reference);
    for (const auto* flank : {&a.cone.left, &a.cone.right})
      if (*flank)
        md += fmt::format(
            "- {} flank: {}° to the surface{}, starts at r = {} m, "
            "depth {} m, base radius {} m, rms residual {} m\n",
            (*flank)->side < 0 ? "left" : "right", num((*flank)->angle_deg),
            a.cone_reference_applies ? fmt::format(" (reference {}°)", num(a.cone_reference_deg))
                                     : "",
            num((*flank)->start_radius), num((*flank)->depth), num((*flank)->base_radius),
            num((*flank)->rms_residual));
    if ((a.cone.left && a.cone.left->follows_mesh_lines) ||
        (a.cone.right && a.cone.right->follows_mesh_lines))
      md +=
          "\n**Caution:** a flank runs along one straight row of element edges: its angle is "
          "that of the mesh lines, not a measurement. Mesh the impact zone unstructured "
          "(or finer) to measure the cone angle.\n";
    md += "\n";
  }

  const FragmentSummary& f = a.fragments;
  md += fmt::format("## Fragments\n\n- {} pieces, {} of glass, {} free glass pieces ({} kg/m)\n",
                    f.pieces.size(), f.glass_pieces, f.free_glass_pieces, num(f.free_glass_mass));
  md += fmt::format(
      "- {} glass pieces are single elements ({} kg/m): below the mesh's resolution (crushed "
      "glass); the laws below are fitted to the {} pieces of two or more elements\n",
      a.single_element_pieces, num(a.single_element_mass), a.resolved_glass_sizes.size());
  md += fittedLawLines(a.weibull, a.power_law);
  md += fmt::format(
      "- mass: {} kg/m against {} kg/m in the first frame (relative error {:.2e}, {})\n\n",
      num(a.mass.total), num(a.mass.reference), a.mass.relative_error,
      a.mass.conserved ? "conserved" : "NOT conserved");
  picture("fragment_sizes.png");
  picture("fragment_cdf.png");
  return md;
}

std::string fragmentsCsv(const RunAnalysis& a) {
  if (a.three_d) return fragmentsCsv3d(*a.three_d);
  std::string csv =
      "piece,ply,brittle,bonded,cells,mass,area,equivalent_diameter,centroid_x,centroid_y,"
      "velocity_x,velocity_y\n";
  for (std::size_t i = 0; i < a.fragments.pieces.size(); ++i) {
    const auto& p = a.fragments.pieces[i];
    csv += fmt::format("{},{},{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", i,
                       p.ply, int(p.brittle), int(p.bonded), p.cell_count, p.mass, p.area,
                       p.equivalent_diameter, p.centroid[0], p.centroid[1], p.centroid_velocity[0],
                       p.centroid_velocity[1]);
  }
  return csv;
}

std::string cracksCsv(const RunAnalysis& a) {
  if (a.three_d) return cracksCsv3d(*a.three_d);
  std::string csv =
      "polyline,ply,kind,class,length,angle_to_surface_deg,initiation_time,initiation_x,"
      "initiation_y,start_x,start_y,end_x,end_y,segments,closed,speed,above_rayleigh\n";
  for (std::size_t i = 0; i < a.network.polylines.size(); ++i) {
    const auto& l = a.network.polylines[i];
    const double c_r = rayleighOfPolyline(a, l);
    // Empty when there is no Rayleigh speed to compare with.
    const std::string flag = c_r > 0 ? (a.polyline_speed[i] > c_r ? "1" : "0") : "";
    csv += fmt::format(
        "{},{},{},{},{:.9g},{:.6g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{},{:.6g},{}"
        "\n",
        i, l.layer, l.kind, crackClassName(a.classes.of_polyline[i]), l.length,
        l.angle_to_surface_deg, l.initiation_time, l.initiation_point[0], l.initiation_point[1],
        l.points.front()[0], l.points.front()[1], l.points.back()[0], l.points.back()[1],
        l.segments.size(), int(l.closed), a.polyline_speed[i], flag);
  }
  return csv;
}

}  // namespace fdem::postprocess
