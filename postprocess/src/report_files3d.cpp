// The 3D report files: report.json (dimension 3), report.md, fragments.csv and cracks.csv of a
// tetrahedral run (see run_report3d.hpp; the keys are listed in docs/output.md).
#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "fdem/postprocess/run_report.hpp"
#include "report_parts.hpp"

namespace fdem::postprocess {
namespace {

using nlohmann::json;

constexpr double kMilli = 1e3;  // m → mm in report.md

const char* symmetryName(PaneSymmetry s) {
  return s == PaneSymmetry::kQuarter ? "quarter" : s == PaneSymmetry::kHalf ? "half" : "none";
}

CrackClass3d classAt(std::size_t k) {
  return static_cast<CrackClass3d>(k);
}

json perClass(const std::array<double, kCrackClass3dCount>& values) {
  json out = json::object();
  for (std::size_t k = 0; k < kCrackClass3dCount; ++k)
    out[std::string(crackClass3dName(classAt(k)))] = values[k];
  return out;
}

json timeOrNull(double t) {
  return t >= 0 ? json(t) : json(nullptr);
}

// What the full-pane count stands for, said beside it.
std::string radialCountNote(const RunAnalysis3d& a) {
  switch (a.axis.symmetry) {
    case PaneSymmetry::kQuarter:
      return "quarter model: each crack off the mirror planes stands for 4 in the full pane, one "
             "within 5° of a mirror plane for 2 (it and its image are one crack)";
    case PaneSymmetry::kHalf:
      return "half model: each crack off the mirror plane stands for 2 in the full pane, one "
             "within 5° of it for 1";
    case PaneSymmetry::kNone:
      break;
  }
  return "full model: the model is the pane";
}

json radialJson(const RunAnalysis3d& a, const RadialCount& r) {
  json cracks = json::array();
  for (const RadialCrack& c : r.cracks)
    cracks.push_back({{"azimuth_deg", c.azimuth_deg},
                      {"r_min", c.r_min},
                      {"r_max", c.r_max},
                      {"length", c.length},
                      {"area", c.area},
                      {"triangles", c.triangles},
                      {"full_pane_copies", c.full_pane_copies}});
  return {{"model_count", r.model_count},
          {"full_pane_count", r.full_pane_count},
          {"count_note", radialCountNote(a)},
          {"inner_radius", r.inner_radius},
          {"short_groups", r.short_groups},
          {"short_groups_area", r.short_groups_area},
          {"cracks", cracks}};
}

json ringsJson(const std::vector<CircumferentialCrack>& rings) {
  json out = json::array();
  for (const CircumferentialCrack& c : rings)
    out.push_back({{"radius", c.radius},
                   {"r_min", c.r_min},
                   {"r_max", c.r_max},
                   {"arc_deg", c.arc_deg},
                   {"area", c.area},
                   {"triangles", c.triangles}});
  return out;
}

constexpr const char* kPaneTooSmall = "pane too small";

json en12150Json(const En12150Count& e) {
  if (!e.pane_large_enough)
    return {{"pane_large_enough", false},
            {"note", kPaneTooSmall},
            {"coarsest", nullptr},
            {"finest", nullptr}};
  return {{"pane_large_enough", true},
          {"note", ""},
          {"square", kEn12150Square},
          {"step", e.step},
          {"positions", e.positions},
          {"coarsest", e.coarsest},
          {"coarsest_at", {e.coarsest_at[0], e.coarsest_at[1]}},
          {"finest", e.finest},
          {"finest_at", {e.finest_at[0], e.finest_at[1]}}};
}

json coneJson(const RunAnalysis3d& a) {
  const Cone3d& c = a.cone;
  json out = {{"found", c.found},
              {"verdict", c.found ? "cone" : "no cone"},
              {"reference_angle_deg", a.cone_reference_deg},
              {"triangles", c.triangles},
              {"area", c.area}};
  if (!c.found) {
    for (const char* key : {"angle_deg", "difference_deg", "facet_angle_deg", "start_radius",
                            "depth", "base_radius", "rms_residual"})
      out[key] = nullptr;
    return out;
  }
  out["angle_deg"] = c.angle_deg;
  out["difference_deg"] = c.angle_deg - a.cone_reference_deg;
  out["facet_angle_deg"] = c.facet_angle_deg;
  out["start_radius"] = c.start_radius;
  out["depth"] = c.depth;
  out["base_radius"] = c.base_radius;
  out["rms_residual"] = c.rms_residual;
  return out;
}

std::string vector3(const std::array<double, 3>& v) {
  return fmt::format("({}, {}, {})", num(v[0]), num(v[1]), num(v[2]));
}

}  // namespace

std::string reportJson3d(const RunAnalysis3d& a,
                         const std::vector<std::pair<std::string, double>>& seconds,
                         const std::vector<ReportPicture>& pictures,
                         const std::string& pictures_note) {
  json report;
  report["fdem_version"] = FDEM_VERSION;
  report["results"] = a.results.string();
  report["dimension"] = 3;
  report["solve"] = {{"status", a.run_status}, {"stop_reason", a.stop_reason}};
  report["warnings"] = a.run_warnings;
  report["frames"] = {
      {"count", a.frame_count}, {"first_time", a.first_time}, {"last_time", a.last_time}};
  report["scene_used"] = a.scene_used;
  report["geometry"] = {{"symmetry", symmetryName(a.axis.symmetry)},
                        {"full_pane_copies", symmetryCopies(a.axis.symmetry)},
                        {"model_bounds", a.model_bounds},
                        {"pane", a.pane}};
  report["impact"] = {
      {"x_impact", a.axis.x0},
      {"y_impact", a.axis.y0},
      {"z_top", a.axis.z_top},
      {"contact_radius", a.axis.contact_radius > 0 ? json(a.axis.contact_radius) : json(nullptr)}};
  json plies = json::array();
  for (std::size_t p = 0; p < a.plies.size(); ++p) {
    const Ply3d& ply = a.plies[p];
    plies.push_back({{"index", p},
                     {"name", ply.name},
                     {"material", ply.material},
                     {"brittle", ply.glass},
                     {"density", ply.density},
                     {"z_bottom", ply.z_bottom},
                     {"z_top", ply.z_top}});
  }
  report["plies"] = plies;

  json per_ply = json::object();
  for (const Ply3d& ply : a.plies) {
    json entry = {{"area_per_class", perClass(ply.area_by_class)},
                  {"dissipated_per_class", perClass(ply.dissipated_by_class)},
                  {"first_crack_time", timeOrNull(ply.first_crack_time)}};
    if (ply.glass) {
      entry["radial"] = radialJson(a, ply.radial);
      entry["circumferential"] = ringsJson(ply.circumferential);
    }
    per_ply[ply.name] = entry;
  }
  report["cracks"] = {
      {"file", a.cracks_file.empty() ? json(nullptr) : json(a.cracks_file.string())},
      {"configuration", "reference"},
      {"triangles", a.triangles.size()},
      {"broken_triangles", a.broken_triangles},
      {"area_per_class", perClass(a.area_by_class)},
      {"dissipated_per_class", perClass(a.dissipated_by_class)},
      {"per_ply", per_ply}};
  report["cone"] = coneJson(a);

  json fragments_per_ply = json::object();
  std::size_t glass_pieces = 0;
  for (const Ply3d& ply : a.plies) {
    if (!ply.glass) continue;
    glass_pieces += ply.sizes.size();
    fragments_per_ply[ply.name] = {{"pieces", ply.sizes.size()},
                                   {"single_element_pieces", ply.single_element_pieces},
                                   {"histogram", histogramJson(ply.histogram)},
                                   {"weibull", weibullJson(ply.weibull)},
                                   {"power_law", powerLawJson(ply.power_law)},
                                   {"en12150", en12150Json(ply.en12150)}};
  }
  report["fragments"] = {{"pieces", a.fragments.pieces.size()},
                         {"glass_pieces", glass_pieces},
                         {"total_mass", a.fragments.total_mass},
                         {"per_ply", fragments_per_ply}};
  report["mass_conservation"] = {{"total", a.mass.total},
                                 {"reference", a.mass.reference},
                                 {"relative_error", a.mass.relative_error},
                                 {"conserved", a.mass.conserved}};
  report["impact_summary"] = {
      {"force_known", a.force_known},
      {"peak_contact_force", a.force_known ? json(a.peak_force) : json(nullptr)},
      {"peak_time", a.force_known ? json(a.peak_time) : json(nullptr)},
      {"contact_start", timeOrNull(a.contact_start)},
      {"contact_duration",
       a.contact_start >= 0 ? json(a.contact_end - a.contact_start) : json(nullptr)},
      {"contact_ongoing_at_end", a.contact_ongoing_at_end},
      {"impactor_initial_velocity", a.initial_velocity},
      {"impactor_final_velocity", a.final_velocity},
      {"impactor_mass", a.impactor_mass},
      {"impactor_energy_initial", a.impactor_energy_initial},
      {"impactor_energy_final", a.impactor_energy_final},
      {"energy",
       {{"fracture", a.ledger_fracture},
        {"joint_friction", a.joint_friction},
        {"friction", a.contact_friction},
        {"dissipated", a.material_dissipation},
        {"absorbed", a.impactor_energy_initial - a.impactor_energy_final},
        {"glass_fracture", a.glass_fracture},
        {"interface_debonding", a.interface_debonding},
        {"interlayer_tearing", a.interlayer_tearing}}},
      {"max_back_face_deflection", a.max_deflection},
      {"max_deflection_time", a.max_deflection_time},
      {"max_deflection_x", a.max_deflection_at[0]},
      {"max_deflection_y", a.max_deflection_at[1]},
      {"final_back_face_deflection", a.final_deflection}};
  report["energy_balance"] = {{"max_abs_error", a.max_balance_error},
                              {"final_error", a.final_balance_error}};
  addPicturesAndTiming(report, pictures, pictures_note, seconds);
  return report.dump(2) + "\n";
}

std::string reportMarkdown3d(const RunAnalysis3d& a, const std::vector<ReportPicture>& pictures,
                             const std::string& pictures_note) {
  std::string md = fmt::format(
      "# fdem post report (3D)\n\nResults: `{}` ({} frames, t = {} s; {} model{})\n\n",
      a.results.string(), a.frame_count, num(a.last_time), symmetryName(a.axis.symmetry),
      a.axis.symmetry == PaneSymmetry::kNone
          ? ""
          : fmt::format(", the full pane is {} copies of it", symmetryCopies(a.axis.symmetry)));
  auto picture = [&](const std::string& file) {
    for (const auto& p : pictures)
      if (p.file == file) md += fmt::format("![{}]({})\n\n*{}*\n\n", p.caption, p.file, p.caption);
  };
  for (const std::string& warning : a.run_warnings) md += "**Warning**: " + warning + "\n\n";
  if (!pictures_note.empty()) md += pictures_note + "\n\n";

  md += "## Impact\n\n";
  md += a.force_known
            ? fmt::format(
                  "- peak contact force: {} N at t = {} s (the model's); contact duration "
                  "{} s{}\n",
                  num(a.peak_force), num(a.peak_time),
                  num(a.contact_start >= 0 ? a.contact_end - a.contact_start : 0.0),
                  a.contact_ongoing_at_end ? " (still in contact at the end: a lower bound)" : "")
            : "- contact force: not in impactor.csv\n";
  md += fmt::format("- impact axis at ({}, {}) m; impacted surface z = {} m\n", num(a.axis.x0),
                    num(a.axis.y0), num(a.axis.z_top));
  md += fmt::format("- impactor: {} kg, velocity {} m/s at start, {} m/s at the end\n",
                    num(a.impactor_mass), vector3(a.initial_velocity), vector3(a.final_velocity));
  md += fmt::format(
      "- back face: largest downward displacement {} mm at t = {} s, ({}, {}) mm; {} mm at the "
      "end\n\n",
      num(kMilli * a.max_deflection), num(a.max_deflection_time),
      num(kMilli * a.max_deflection_at[0]), num(kMilli * a.max_deflection_at[1]),
      num(kMilli * a.final_deflection));
  picture("force.png");
  picture("deflection.png");

  md += "## Cracks\n\n";
  if (a.triangles.empty()) {
    md += a.cracks_file.empty() ? "No cracks (no cracks file: an elastic run).\n\n"
                                : "No cracks (the cracks file holds no facet).\n\n";
  } else {
    md += fmt::format(
        "{} crack triangles ({} broken), classified in the reference configuration against the "
        "vertical impact axis; the pattern below is that of the broken ones, the energy that of "
        "all.\n\n| class | area of the broken (mm²) | dissipated (J) |\n|---|---|---|\n",
        a.triangles.size(), a.broken_triangles);
    for (std::size_t k = 0; k < kCrackClass3dCount; ++k)
      md += fmt::format("| {} | {} | {} |\n", crackClass3dName(classAt(k)),
                        num(kMilli * kMilli * a.area_by_class[k]), num(a.dissipated_by_class[k]));
    md += "\n";
    for (const Ply3d& ply : a.plies) {
      if (!ply.glass) continue;
      md += fmt::format("### {} (glass)\n\n", ply.name);
      md += fmt::format("- radial cracks: {} in the model, {} in the full pane ({})\n",
                        ply.radial.model_count, ply.radial.full_pane_count, radialCountNote(a));
      if (ply.radial.inner_radius > 0)
        md += fmt::format(
            "- counted outside r = {} mm: nearer the axis the radial facets of a shattered zone "
            "join every azimuth\n",
            num(kMilli * ply.radial.inner_radius));
      if (ply.radial.short_groups > 0)
        md += fmt::format(
            "- {} groups of radial facets shorter than {} × the ply's thickness ({} mm²) not "
            "counted as radial cracks\n",
            ply.radial.short_groups, num(kRadialMinLengthFraction),
            num(kMilli * kMilli * ply.radial.short_groups_area));
      if (!ply.radial.cracks.empty()) {
        md +=
            "\n| azimuth (°) | from r (mm) | to r (mm) | length (mm) | full-pane copies |\n"
            "|---|---|---|---|---|\n";
        for (const RadialCrack& c : ply.radial.cracks)
          md +=
              fmt::format("| {} | {} | {} | {} | {} |\n", num(c.azimuth_deg), num(kMilli * c.r_min),
                          num(kMilli * c.r_max), num(kMilli * c.length), c.full_pane_copies);
        md += "\n";
      }
      if (ply.circumferential.empty()) {
        md += "- circumferential cracks: none\n";
      } else {
        md += "- circumferential cracks (radius, arc in the model):";
        for (const CircumferentialCrack& c : ply.circumferential)
          md += fmt::format(" {} mm over {}°;", num(kMilli * c.radius), num(c.arc_deg));
        md.back() = '\n';
      }
      md += fmt::format("- first crack at t = {}\n\n",
                        ply.first_crack_time >= 0 ? num(ply.first_crack_time) + " s" : "none");
      picture("cracks_top_" + ply.name + ".png");
    }
    const Cone3d& c = a.cone;
    md += "### Hertzian cone\n\n";
    md += c.found ? fmt::format(
                        "- cone: {}° to the surface (reference {}°, difference {}°; facets' mean "
                        "tilt {}°), from r = {} mm at the surface to r = {} mm at {} mm depth, rms "
                        "residual {} mm, {} triangles\n\n",
                        num(c.angle_deg), num(a.cone_reference_deg),
                        num(c.angle_deg - a.cone_reference_deg), num(c.facet_angle_deg),
                        num(kMilli * c.start_radius), num(kMilli * c.base_radius),
                        num(kMilli * c.depth), num(kMilli * c.rms_residual), c.triangles)
                  : fmt::format("- no cone ({} cone triangles; at least {} are needed)\n\n",
                                c.triangles, kConeMinTriangles);
    picture("cracks_section.png");
  }

  md += "## Energy\n\n";
  md += fmt::format(
      "- impactor: {} J at start, {} J at the end (absorbed {} J)\n- ledger: fracture {} J, "
      "joint friction {} J, contact friction {} J, material dissipation {} J\n- from the cracks: "
      "glass fracture {} J, interface debonding {} J, interlayer tearing {} J\n- energy balance: "
      "largest |error| {:.3g}, final {:.3g}\n\n",
      num(a.impactor_energy_initial), num(a.impactor_energy_final),
      num(a.impactor_energy_initial - a.impactor_energy_final), num(a.ledger_fracture),
      num(a.joint_friction), num(a.contact_friction), num(a.material_dissipation),
      num(a.glass_fracture), num(a.interface_debonding), num(a.interlayer_tearing),
      a.max_balance_error, a.final_balance_error);
  picture("energy.png");

  md += "## Fragments\n\n";
  md += fmt::format("- {} pieces; sizes are volume-equivalent diameters d = (6V/π)^(1/3)\n",
                    a.fragments.pieces.size());
  for (const Ply3d& ply : a.plies) {
    if (!ply.glass) continue;
    md += fmt::format(
        "\n### {} fragments\n\n- {} pieces, {} of one element (below the mesh's "
        "resolution; the laws are fitted to the others)\n",
        ply.name, ply.sizes.size(), ply.single_element_pieces);
    md += fittedLawLines(ply.weibull, ply.power_law);
    const En12150Count& e = ply.en12150;
    md += e.pane_large_enough
              ? fmt::format(
                    "- EN 12150 count (50 × 50 mm square, full pane, a piece crossing the square's "
                    "edge counting ½; the standard's border and impact exclusions not applied): "
                    "{} in the coarsest square (at ({}, {}) mm), {} in the finest\n",
                    num(e.coarsest), num(kMilli * e.coarsest_at[0]), num(kMilli * e.coarsest_at[1]),
                    num(e.finest))
              : std::string("- EN 12150 count: ") + kPaneTooSmall +
                    " (the full pane is smaller than 50 × 50 mm)\n";
    md += "\n";
    picture("fragment_sizes_" + ply.name + ".png");
    picture("fragment_cdf_" + ply.name + ".png");
  }
  md += fmt::format("- mass: {} kg against {} kg in the first frame (relative error {:.2e}, {})\n",
                    num(a.mass.total), num(a.mass.reference), a.mass.relative_error,
                    a.mass.conserved ? "conserved" : "NOT conserved");
  return md;
}

std::string fragmentsCsv3d(const RunAnalysis3d& a) {
  std::string csv =
      "piece,ply,brittle,cells,volume,mass,equivalent_diameter,centroid_x,centroid_y,centroid_z,"
      "velocity_x,velocity_y,velocity_z\n";
  for (std::size_t i = 0; i < a.fragments.pieces.size(); ++i) {
    const Piece3d& p = a.fragments.pieces[i];
    csv += fmt::format(
        "{},{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", i, p.ply,
        int(p.brittle), p.cells, p.volume, p.mass, p.equivalent_diameter, p.centroid[0],
        p.centroid[1], p.centroid[2], p.velocity[0], p.velocity[1], p.velocity[2]);
  }
  return csv;
}

std::string cracksCsv3d(const RunAnalysis3d& a) {
  std::string csv =
      "triangle,ply,kind,class,broken,area,centroid_x,centroid_y,centroid_z,radius,azimuth_deg,"
      "tilt_deg,break_time,dissipated\n";
  for (std::size_t i = 0; i < a.triangles.size(); ++i) {
    const CrackTriangle& t = a.triangles[i];
    const TriangleMeasure m = measureTriangle(t, a.axis);
    csv += fmt::format(
        "{},{},{},{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.6g},{:.6g},{:.9g},{:.9g}\n", i,
        t.layer, t.kind, crackClass3dName(a.classes[i]), t.broken, m.area, m.centroid[0],
        m.centroid[1], m.centroid[2], m.radius, m.azimuth_deg, m.tilt_deg, t.break_time,
        t.dissipated);
  }
  return csv;
}

}  // namespace fdem::postprocess
