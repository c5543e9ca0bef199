// The pictures of a run report, drawn from a RunAnalysis with the picture module.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "fdem/postprocess/pictures.hpp"
#include "fdem/postprocess/run_report.hpp"
#include "report_charts.hpp"

namespace fdem::postprocess {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> classNames() {
  std::vector<std::string> names;
  for (int c = 0; c <= static_cast<int>(CrackClass::kOther); ++c)
    names.emplace_back(crackClassName(static_cast<CrackClass>(c)));
  return names;
}

PictureMesh pictureMesh(const RunAnalysis& a, bool reference) {
  PictureMesh mesh;
  const ResultsFrame& frame = a.last_frame;
  mesh.points = reference ? frame.reference_points : frame.mesh.points;
  mesh.triangles.reserve(frame.mesh.triangles.size());
  for (const auto& t : frame.mesh.triangles)
    mesh.triangles.push_back(
        {static_cast<int>(t[0]), static_cast<int>(t[1]), static_cast<int>(t[2])});
  mesh.ply = frame.mesh.ply;
  for (const PlyInfo& ply : a.plies) mesh.ply_is_glass.push_back(ply.glass);
  return mesh;
}

// The broken joints coloured by the class of their polyline, in the configuration the network was
// built in (reference, or current for older cracks files).
std::vector<PictureCrack> pictureCracks(const RunAnalysis& a, bool reference) {
  std::vector<PictureCrack> cracks;
  std::vector<int> class_of_segment(a.broken.size(), static_cast<int>(CrackClass::kOther));
  for (std::size_t i = 0; i < a.network.polylines.size(); ++i)
    for (std::size_t s : a.network.polylines[i].segments)
      class_of_segment[s] = static_cast<int>(a.classes.of_polyline[i]);
  // a.broken holds the broken joints in order; map them back to their current lines if wanted.
  std::size_t k = 0;
  for (const CrackJoint& j : a.joints) {
    if (!j.broken) continue;
    const CrackSegment& s = reference || !a.cracks_in_reference ? a.broken[k] : j.segment;
    cracks.push_back({{s.a[0], s.a[1]}, {s.b[0], s.b[1]}, class_of_segment[k]});
    ++k;
  }
  return cracks;
}

}  // namespace

std::vector<ReportPicture> renderReportPictures(const RunAnalysis& a, const fs::path& dir) {
  if (a.three_d) return renderReportPictures3d(*a.three_d, dir);
  std::vector<ReportPicture> pictures;
  const double thickness = a.plies.front().bounds.y_top - a.plies.back().bounds.y_bottom;
  const std::array<double, 2> impact_point{a.impact.x_impact, a.y_top};

  {
    CrackPicture zoom;
    const bool reference = a.cracks_in_reference;
    zoom.mesh = pictureMesh(a, reference);
    zoom.cracks = pictureCracks(a, reference);
    zoom.class_names = classNames();
    // Two laminate thicknesses either side of the axis: the cone, the crushed zone and the
    // inner ply's bending cracks below the impact.
    zoom.window = {a.impact.x_impact - 2.0 * thickness, a.impact.x_impact + 2.0 * thickness,
                   a.plies.back().bounds.y_bottom - 0.05 * thickness, a.y_top + 0.05 * thickness};
    zoom.impact_point = impact_point;
    zoom.title = fmt::format("Cracks under the impact at t = {:.4g} µs ({} configuration)",
                             kMicro * a.last_time, reference ? "reference" : "deformed");
    renderCrackPattern(zoom, dir / "cracks_impact_zone.png", 1600, 900);
    pictures.push_back(
        {"cracks_impact_zone.png",
         fmt::format("Broken joints coloured by crack class, ±{:.3g} mm about the "
                     "impact axis, in the {} configuration.",
                     2.0 * kMilli * thickness, reference ? "reference" : "deformed")});
  }
  {
    CrackPicture whole;
    whole.mesh = pictureMesh(a, false);
    whole.cracks = pictureCracks(a, false);
    whole.class_names = classNames();
    whole.impact_point = impact_point;
    whole.title = fmt::format("Whole laminate at t = {:.4g} µs (deformed)", kMicro * a.last_time);
    renderCrackPattern(whole, dir / "cracks.png", 1800, 500);
    pictures.push_back({"cracks.png", "The whole section, deformed, cracks coloured by class."});
  }
  addFragmentCharts(
      pictures, dir, a.histogram, a.resolved_glass_sizes, a.weibull, a.power_law,
      {"fragment_sizes.png", fmt::format("Glass fragment sizes ({} pieces)", a.glass_sizes.size()),
       "Histogram of the glass pieces' equivalent diameters (log bins).",
       "equivalent diameter (mm), bin centre", "fragment_cdf.png",
       "Cumulative size distribution of the glass pieces of two or more elements",
       "Cumulative distribution of the sizes of the glass pieces of two or more elements, with the "
       "fitted laws.",
       "equivalent diameter (mm)"});
  std::vector<ChartSeries> ledger;
  for (const TimeSeries& s : a.energy.history)
    if (s.label != "external_work" && s.label != "internal_work" && s.label != "joint_work")
      ledger.push_back({s.label, scaled(s.time, kMicro), s.value});
  addHistory(pictures, dir, "energy.png",
             "Energy history (energy.csv): where the impact's energy goes.", "Energy ledger",
             "energy (J/m)", std::move(ledger));
  std::vector<ChartSeries> stored;
  for (const PlyInfo& ply : a.plies)
    stored.push_back({ply.name, scaled(ply.strain_energy.time, kMicro), ply.strain_energy.value});
  addHistory(pictures, dir, "ply_energy.png",
             "Strain energy in each ply against time (the frames' strain_energy).",
             "Strain energy stored in each ply", "energy (J/m)", std::move(stored));
  addHistory(pictures, dir, "force.png", "Contact force magnitude against time (impactor.csv).",
             "Contact force on the impactor", "force (kN/m)",
             {{"contact force", scaled(a.impact_summary.force.time, kMicro),
               scaled(a.impact_summary.force.value, 1e-3)}});
  addHistory(pictures, dir, "deflection.png",
             "The back face's largest downward displacement, per frame.", "Back-face deflection",
             "largest downward displacement (mm)",
             {{"back face", scaled(a.deflection.history.time, kMicro),
               scaled(a.deflection.history.value, kMilli)}});
  return pictures;
}

}  // namespace fdem::postprocess
