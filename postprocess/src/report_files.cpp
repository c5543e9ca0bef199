// The report files of a run analysis: report.json (stable keys, docs/output.md), report.md, and
// the per-piece and per-crack CSV tables.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "fdem/postprocess/run_report.hpp"

namespace fdem::postprocess {
namespace {

using nlohmann::json;

std::string num(double v) {
  return fmt::format("{:.6g}", v);
}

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

}  // namespace

std::string reportJson(const RunAnalysis& a, const std::vector<ReportPicture>& pictures,
                       const std::string& pictures_note) {
  json report;
  report["fdem_version"] = FDEM_VERSION;
  report["results"] = a.results.string();
  report["dimension"] = 2;
  report["frames"] = {
      {"count", a.frame_count}, {"first_time", a.first_time}, {"last_time", a.last_time}};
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
  for (const PlyInfo& ply : a.plies) {
    length_per_ply[ply.name] = ply.crack_length;
    first_crack[ply.name] = timeOrNull(ply.first_crack_time);
    front[ply.name] = {{"speed", ply.front_speed},
                       {"final_radius", ply.front_radius.empty() ? 0.0 : ply.front_radius.back()},
                       {"time", ply.front_time},
                       {"radius", ply.front_radius}};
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
                      {"front", front}};

  report["cone"] = {
      {"found", a.cone.found()},
      {"verdict", a.cone.found() ? "cone" : "no cone"},
      {"reference_angle_deg", a.cone_reference_deg},
      {"mean_angle_deg", a.cone.found() ? json(a.cone.meanAngleDeg()) : json(nullptr)},
      {"left", flankJson(a.cone.left)},
      {"right", flankJson(a.cone.right)}};

  const FragmentSummary& f = a.fragments;
  report["fragments"] = {
      {"pieces", f.pieces.size()},
      {"glass_pieces", f.glass_pieces},
      {"free_glass_pieces", f.free_glass_pieces},
      {"free_glass_mass", f.free_glass_mass},
      {"total_mass", f.total_mass},
      {"single_element_pieces", a.single_element_pieces},
      {"single_element_mass", a.single_element_mass},
      {"histogram", {{"edges", a.histogram.edges}, {"counts", a.histogram.counts}}},
      {"weibull",
       {{"valid", a.weibull.valid},
        {"shape_k", a.weibull.shape_k},
        {"scale_lambda", a.weibull.scale_lambda},
        {"ks_distance", a.weibull.ks_distance},
        {"count", a.weibull.count}}},
      {"power_law",
       {{"valid", a.power_law.valid},
        {"exponent_b", a.power_law.exponent_b},
        {"size_min", a.power_law.size_min},
        {"ks_distance", a.power_law.ks_distance},
        {"count", a.power_law.count}}}};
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
  json fracture_by_ply = json::object();
  for (const PlyInfo& ply : a.plies)
    if (ply.glass) fracture_by_ply[ply.name] = ply.fracture_energy;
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
        {"interface_debonding", e.interface_debonding},
        {"interlayer_tearing", e.interlayer_tearing},
        {"strain_per_ply", strain_by_ply}}},
      {"max_back_face_deflection", a.deflection.max_deflection},
      {"max_deflection_time", a.deflection.time},
      {"max_deflection_x", a.deflection.x},
      {"first_crack_time", first_crack}};

  json picture_list = json::array();
  for (const auto& p : pictures) picture_list.push_back({{"file", p.file}, {"caption", p.caption}});
  report["pictures"] = picture_list;
  report["pictures_note"] = pictures_note;
  json timing = json::object();
  for (const auto& [phase, seconds] : a.seconds) timing[phase] = seconds;
  report["timing"] = timing;
  return report.dump(2) + "\n";
}

std::string reportMarkdown(const RunAnalysis& a, const std::vector<ReportPicture>& pictures,
                           const std::string& pictures_note) {
  const ImpactSummary& s = a.impact_summary;
  const EnergySplit& e = a.energy;
  std::string md = fmt::format("# fdem post report\n\nResults: `{}` ({} frames, t = {} s)\n\n",
                               a.results.string(), a.frame_count, num(a.last_time));
  auto picture = [&](const std::string& file) {
    for (const auto& p : pictures)
      if (p.file == file) md += fmt::format("![{}]({})\n\n*{}*\n\n", p.caption, p.file, p.caption);
  };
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
      md += fmt::format("| glass fracture, {} | {} |\n", ply.name, num(ply.fracture_energy));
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
      "## Cracks\n\n| ply | glass | crack length (m) | first crack (s) | front speed (m/s) |\n"
      "|---|---|---|---|---|\n";
  for (const PlyInfo& ply : a.plies)
    md += fmt::format("| {} | {} | {} | {} | {} |\n", ply.name, ply.glass ? "yes" : "no",
                      num(ply.crack_length),
                      ply.first_crack_time >= 0 ? num(ply.first_crack_time) : "—",
                      ply.front_time.size() > 1 ? num(ply.front_speed) : "—");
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
  if (!a.cone.found()) {
    md += fmt::format("No cone (reference angle {}°).\n\n", num(a.cone_reference_deg));
  } else {
    for (const auto* flank : {&a.cone.left, &a.cone.right})
      if (*flank)
        md += fmt::format(
            "- {} flank: {}° to the surface (reference {}°), starts at r = {} m, "
            "depth {} m, base radius {} m, rms residual {} m\n",
            (*flank)->side < 0 ? "left" : "right", num((*flank)->angle_deg),
            num(a.cone_reference_deg), num((*flank)->start_radius), num((*flank)->depth),
            num((*flank)->base_radius), num((*flank)->rms_residual));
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
  md += a.weibull.valid
            ? fmt::format("- Weibull: k = {}, λ = {} m, KS D = {}\n", num(a.weibull.shape_k),
                          num(a.weibull.scale_lambda), num(a.weibull.ks_distance))
            : "- Weibull: not fitted (fewer than two distinct glass piece sizes)\n";
  md += a.power_law.valid ? fmt::format("- power law: b = {}, d_min = {} m, KS D = {}\n",
                                        num(a.power_law.exponent_b), num(a.power_law.size_min),
                                        num(a.power_law.ks_distance))
                          : "- power law: not fitted\n";
  md += fmt::format(
      "- mass: {} kg/m against {} kg/m in the first frame (relative error {:.2e}, {})\n\n",
      num(a.mass.total), num(a.mass.reference), a.mass.relative_error,
      a.mass.conserved ? "conserved" : "NOT conserved");
  picture("fragment_sizes.png");
  picture("fragment_cdf.png");
  return md;
}

std::string fragmentsCsv(const RunAnalysis& a) {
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
  std::string csv =
      "polyline,ply,kind,class,length,angle_to_surface_deg,initiation_time,initiation_x,"
      "initiation_y,start_x,start_y,end_x,end_y,segments,closed,speed\n";
  for (std::size_t i = 0; i < a.network.polylines.size(); ++i) {
    const auto& l = a.network.polylines[i];
    csv += fmt::format(
        "{},{},{},{},{:.9g},{:.6g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{},{:.6g}\n",
        i, l.layer, l.kind, crackClassName(a.classes.of_polyline[i]), l.length,
        l.angle_to_surface_deg, l.initiation_time, l.initiation_point[0], l.initiation_point[1],
        l.points.front()[0], l.points.front()[1], l.points.back()[0], l.points.back()[1],
        l.segments.size(), int(l.closed), a.polyline_speed[i]);
  }
  return csv;
}

}  // namespace fdem::postprocess
