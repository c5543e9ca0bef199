// The pictures of a 3D run report (see run_report3d.hpp), drawn with the picture module: each
// glass ply's crack pattern seen from above as a photograph of the broken pane shows it, a
// section through the impact axis, and the charts the 2D report draws.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "fdem/postprocess/pictures.hpp"
#include "fdem/postprocess/run_report.hpp"
#include "report_charts.hpp"

namespace fdem::postprocess {
namespace {

namespace fs = std::filesystem;

// The palette's black (crackClassColour(8)): a photograph of a broken pane shows its cracks as
// dark lines on the light glass.
constexpr int kTopViewClass = 8;
constexpr int kTopViewWidth = 1200;
constexpr int kSectionWidth = 1600, kSectionHeight = 900;

// The mirror images of a symmetric model that make the full pane: (sx, sy) reflections about the
// impact axis' planes x = x0 and y = y0.
std::vector<std::array<int, 2>> mirrorImages(PaneSymmetry s) {
  switch (s) {
    case PaneSymmetry::kQuarter:
      return {{1, 1}, {-1, 1}, {1, -1}, {-1, -1}};
    case PaneSymmetry::kHalf:
      return {{1, 1}, {-1, 1}};
    case PaneSymmetry::kNone:
      break;
  }
  return {{1, 1}};
}

// Adds the rectangle [x0, x1] × [y0, y1] as a grid of small triangles of one ply. The picture
// module draws the edges of triangles that are large on screen (an element mesh); a photograph of
// a pane or a shaded ply has none, so the triangles are kept a few pixels wide: kFillCells across
// the picture's longer side.
constexpr double kFillCells = 300.0;
void addFilledRectangle(PictureMesh& mesh, double x0, double x1, double y0, double y1, int ply,
                        double cell) {
  const int nx = std::max(1, static_cast<int>(std::ceil((x1 - x0) / cell)));
  const int ny = std::max(1, static_cast<int>(std::ceil((y1 - y0) / cell)));
  const auto base = static_cast<int>(mesh.points.size());
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i)
      mesh.points.push_back({x0 + (x1 - x0) * i / nx, y0 + (y1 - y0) * j / ny});
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = base + j * (nx + 1) + i, b = a + 1, c = a + nx + 2, d = a + nx + 1;
      mesh.triangles.push_back({a, b, c});
      mesh.triangles.push_back({a, c, d});
      mesh.ply.insert(mesh.ply.end(), {ply, ply});
    }
}

std::string symmetryWords(PaneSymmetry s) {
  return s == PaneSymmetry::kQuarter ? " (the quarter model and its three mirror images)"
         : s == PaneSymmetry::kHalf  ? " (the half model and its mirror image)"
                                     : "";
}

void addTopView(std::vector<ReportPicture>& pictures, const RunAnalysis3d& a, std::size_t p,
                const fs::path& dir) {
  const Ply3d& ply = a.plies[p];
  CrackPicture picture;
  const auto& pane = a.pane;
  addFilledRectangle(picture.mesh, pane[0], pane[1], pane[2], pane[3], 0,
                     std::max(pane[1] - pane[0], pane[3] - pane[2]) / kFillCells);
  picture.mesh.ply_is_glass = {true};
  picture.class_names.assign(kTopViewClass + 1, "");
  picture.class_names[kTopViewClass] = "crack";
  const auto images = mirrorImages(a.axis.symmetry);
  for (const CrackTriangle& t : a.triangles) {
    if (t.layer != static_cast<int>(p) || t.kind != kJointKindCrack || t.broken < 1) continue;
    for (const auto& [sx, sy] : images)
      for (std::size_t e = 0; e < 3; ++e) {
        const Point3& u = t.reference[e];
        const Point3& v = t.reference[(e + 1) % 3];
        // A vertical facet's edges along z project to a point: nothing to draw.
        if (std::hypot(u[0] - v[0], u[1] - v[1]) <= 0.0) continue;
        picture.cracks.push_back(
            {{a.axis.x0 + sx * (u[0] - a.axis.x0), a.axis.y0 + sy * (u[1] - a.axis.y0)},
             {a.axis.x0 + sx * (v[0] - a.axis.x0), a.axis.y0 + sy * (v[1] - a.axis.y0)},
             kTopViewClass});
      }
  }
  picture.impact_point = std::array<double, 2>{a.axis.x0, a.axis.y0};
  picture.title = fmt::format("{} from above, t = {:.4g} µs", ply.name, kMicro * a.last_time);
  const double aspect = (pane[3] - pane[2]) / std::max(pane[1] - pane[0], 1e-12);
  const int height =
      std::clamp(static_cast<int>(std::lround(kTopViewWidth * aspect)) + 200, 400, 1800);
  const std::string file = "cracks_top_" + ply.name + ".png";
  renderCrackPattern(picture, dir / file, kTopViewWidth, height);
  pictures.push_back(
      {file, fmt::format("The cracks of {} seen from above (reference configuration, every crack "
                         "facet of the ply projected on the pane){}.",
                         ply.name, symmetryWords(a.axis.symmetry))});
}

// The crack triangles cut by the vertical plane y = y_cut: one segment (x, z) per triangle that
// crosses it.
std::vector<PictureCrack> sectionCracks(const RunAnalysis3d& a, double y_cut) {
  std::vector<PictureCrack> out;
  const bool mirror_x = a.axis.symmetry != PaneSymmetry::kNone;
  for (std::size_t i = 0; i < a.triangles.size(); ++i) {
    if (a.triangles[i].broken < 1) continue;
    const auto& r = a.triangles[i].reference;
    std::vector<std::array<double, 2>> hits;
    for (std::size_t e = 0; e < 3; ++e) {
      const Point3& u = r[e];
      const Point3& v = r[(e + 1) % 3];
      const double du = u[1] - y_cut, dv = v[1] - y_cut;
      if ((du < 0) == (dv < 0)) continue;
      const double s = du / (du - dv);
      hits.push_back({u[0] + s * (v[0] - u[0]), u[2] + s * (v[2] - u[2])});
    }
    if (hits.size() != 2) continue;
    const int c = static_cast<int>(a.classes[i]);
    out.push_back({hits[0], hits[1], c});
    if (mirror_x)
      out.push_back(
          {{2 * a.axis.x0 - hits[0][0], hits[0][1]}, {2 * a.axis.x0 - hits[1][0], hits[1][1]}, c});
  }
  return out;
}

void addSection(std::vector<ReportPicture>& pictures, const RunAnalysis3d& a, const fs::path& dir) {
  CrackPicture picture;
  // Just beside the axis' plane: a quarter model's is its boundary, and a crack lying in the
  // plane itself has no line in the section.
  const double y_cut = a.axis.y0 + 1e-6 * (a.pane[3] - a.pane[2]);
  picture.cracks = sectionCracks(a, y_cut);
  const double thickness = a.plies.front().z_top - a.plies.back().z_bottom;
  double reach = 2.0 * thickness;
  for (const PictureCrack& c : picture.cracks)
    reach =
        std::max({reach, 1.1 * std::abs(c.a[0] - a.axis.x0), 1.1 * std::abs(c.b[0] - a.axis.x0)});
  reach = std::min(reach, 0.5 * (a.pane[1] - a.pane[0]));
  const double x_lo = a.axis.x0 - reach, x_hi = a.axis.x0 + reach;
  for (std::size_t p = 0; p < a.plies.size(); ++p) {
    const Ply3d& ply = a.plies[p];
    addFilledRectangle(picture.mesh, x_lo, x_hi, ply.z_bottom, ply.z_top, static_cast<int>(p),
                       (x_hi - x_lo) / kFillCells);
    picture.mesh.ply_is_glass.push_back(ply.glass);
  }
  for (std::size_t k = 0; k < kCrackClass3dCount; ++k)
    picture.class_names.emplace_back(crackClass3dName(static_cast<CrackClass3d>(k)));
  picture.window = {x_lo, x_hi, a.plies.back().z_bottom - 0.05 * thickness,
                    a.axis.z_top + 0.05 * thickness};
  picture.impact_point = std::array<double, 2>{a.axis.x0, a.axis.z_top};
  picture.title =
      fmt::format("Section through the impact axis, t = {:.4g} µs", kMicro * a.last_time);
  renderCrackPattern(picture, dir / "cracks_section.png", kSectionWidth, kSectionHeight);
  pictures.push_back(
      {"cracks_section.png",
       fmt::format("The cracks cut by the vertical plane through the impact axis (x–z, reference "
                   "configuration), coloured by class, ±{:.3g} mm about the axis{}.",
                   kMilli * reach,
                   a.axis.symmetry == PaneSymmetry::kNone
                       ? ""
                       : "; the model's half of the section mirrored in")});
}

}  // namespace

std::vector<ReportPicture> renderReportPictures3d(const RunAnalysis3d& a, const fs::path& dir) {
  std::vector<ReportPicture> pictures;
  if (a.broken_triangles > 0) {
    for (std::size_t p = 0; p < a.plies.size(); ++p)
      if (a.plies[p].glass) addTopView(pictures, a, p, dir);
    addSection(pictures, a, dir);
  }
  for (const Ply3d& ply : a.plies) {
    if (!ply.glass) continue;
    addFragmentCharts(
        // A distribution of one size is no curve (VTK would refuse to draw its line).
        pictures, dir, ply.histogram,
        ply.resolved_sizes.size() >= 2 ? std::span<const double>(ply.resolved_sizes)
                                       : std::span<const double>(),
        ply.weibull, ply.power_law,
        {"fragment_sizes_" + ply.name + ".png",
         fmt::format("{} fragment sizes ({} pieces)", ply.name, ply.sizes.size()),
         fmt::format("Histogram of the volume-equivalent diameters of {}'s pieces (log bins).",
                     ply.name),
         "volume-equivalent diameter (mm), bin centre", "fragment_cdf_" + ply.name + ".png",
         fmt::format("Cumulative size distribution of {}'s pieces of two or more elements",
                     ply.name),
         fmt::format("Cumulative distribution of the volume-equivalent diameters of {}'s pieces "
                     "of two or more elements, with the fitted laws.",
                     ply.name),
         "volume-equivalent diameter (mm)"});
  }
  std::vector<ChartSeries> ledger;
  for (const Series3d& s : a.energy_history)
    if (s.label != "external_work" && s.label != "internal_work" && s.label != "joint_work")
      ledger.push_back({s.label, scaled(s.time, kMicro), s.value});
  addHistory(pictures, dir, "energy.png",
             "Energy history (energy.csv): where the impact's energy goes.", "Energy ledger",
             "energy (J)", std::move(ledger));
  if (a.force_known)
    addHistory(pictures, dir, "force.png",
               "Contact force magnitude on the impactor against time (impactor.csv; the model's).",
               "Contact force on the impactor", "force (N)",
               {{"contact force", scaled(a.force.time, kMicro), a.force.value}});
  addHistory(
      pictures, dir, "deflection.png", "The back face's largest downward displacement, per frame.",
      "Back-face deflection", "largest downward displacement (mm)",
      {{"back face", scaled(a.deflection.time, kMicro), scaled(a.deflection.value, kMilli)}});
  return pictures;
}

}  // namespace fdem::postprocess
