// The analysis of one 3D results directory (tetrahedra, run.json "dimension": 3) as `fdem post`
// reports it: impact summary, the crack pattern by class (radial counts and lengths per ply,
// circumferential radii, the cone's angle against 22°), fragments by volume-equivalent diameter
// with the fitted laws and the EN 12150 count per glass ply, energies and the back-face
// deflection, and its report files.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "fdem/postprocess/crack_network3d.hpp"
#include "fdem/postprocess/fragments.hpp"
#include "fdem/postprocess/fragments3d.hpp"

namespace fdem::postprocess {

struct ReportPicture;

struct Series3d {
  std::string label;
  std::vector<double> time, value;
};

struct Ply3d {
  std::string name;
  std::string material;
  bool glass = false;              // density ≥ kGlassDensityThreshold
  double density = 0;              // kg/m³
  double z_bottom = 0, z_top = 0;  // m, reference faces
  // Crack triangles of the ply (layer) by class: area of the broken ones (m²) and dissipated
  // energy of all (J; a damaged joint has released some too).
  std::array<double, kCrackClass3dCount> area_by_class{};
  std::array<double, kCrackClass3dCount> dissipated_by_class{};
  double first_crack_time = -1;  // s, earliest break_time of a broken crack triangle; −1 none
  RadialCount radial;
  std::vector<CircumferentialCrack> circumferential;
  // The ply's pieces (glass plies): equivalent diameters, all and of ≥ 2 cells (the fits'),
  // as the 2D report does (a one-cell piece is below the mesh's resolution).
  std::vector<double> sizes;
  std::vector<double> resolved_sizes;
  std::size_t single_element_pieces = 0;
  SizeHistogram histogram;
  WeibullFit weibull;
  PowerLawFit power_law;
  En12150Count en12150;
};

struct RunAnalysis3d {
  std::filesystem::path results;
  std::string run_status, stop_reason;
  std::vector<std::string> run_warnings;
  std::size_t frame_count = 0;
  double first_time = 0, last_time = 0;
  bool scene_used = false;
  bool render = true;
  int histogram_bins = 20;
  double cone_reference_deg = 22.0;  // the scene's post.cone_reference_angle, else 22°

  ImpactAxis3d axis;                     // impact axis, z_top, contact radius, plies, symmetry
  std::array<double, 4> model_bounds{};  // m, x_min, x_max, y_min, y_max of the laminate
  std::array<double, 4> pane{};          // m, the same of the full pane the model represents
  std::vector<Ply3d> plies;

  std::filesystem::path cracks_file;  // empty: no cracks file (an elastic run)
  std::vector<CrackTriangle> triangles;
  std::vector<CrackClass3d> classes;  // per triangle
  std::size_t broken_triangles = 0;
  // By class: area of the broken triangles (m²) and dissipated energy of all (J). The crack
  // pattern (radial cracks, rings, the cone, the pictures) is that of the broken triangles.
  std::array<double, kCrackClass3dCount> area_by_class{};
  std::array<double, kCrackClass3dCount> dissipated_by_class{};
  Cone3d cone;

  Fragments3d fragments;
  MassCheck mass;

  // impactor.csv: N, s, m/s, kg, J (the model's: a quarter model's is a quarter of the ball's).
  bool force_known = false;  // impactor.csv has force_x, force_y, force_z
  double peak_force = 0, peak_time = 0;
  double contact_start = -1, contact_end = -1;
  bool contact_ongoing_at_end = false;
  Series3d force;
  std::array<double, 3> initial_velocity{}, final_velocity{};
  double impactor_mass = 0;
  double impactor_energy_initial = 0, impactor_energy_final = 0;

  // energy.csv's last row and the cracks' dissipated energy by kind (J).
  double ledger_fracture = 0, joint_friction = 0, contact_friction = 0, material_dissipation = 0;
  double glass_fracture = 0, interface_debonding = 0, interlayer_tearing = 0;
  std::vector<Series3d> energy_history;
  double max_balance_error = 0, final_balance_error = 0;

  // The bottom face of the last ply: its largest downward displacement per frame (m).
  double max_deflection = 0, max_deflection_time = 0, final_deflection = 0;
  std::array<double, 2> max_deflection_at{};  // m, reference (x, y)
  Series3d deflection;

  std::vector<std::pair<std::string, double>> seconds;
};

// True when RESULTS/run.json says "dimension": 3.
bool isThreeDimensionalResults(const std::filesystem::path& results);

// Reads and analyses a 3D results directory (frames.pvd and its frames, cracks.vtu or the last
// of cracks.pvd when present, impactor.csv, energy.csv, run.json and its scene when it loads).
// Throws InputError naming the file (and array or column) for anything missing or malformed,
// and for the folder of a solve that did not finish.
RunAnalysis3d analyseRun3d(const std::filesystem::path& results);

// Renders the 3D report's pictures into dir (an X display must answer): cracks_top_<ply>.png per
// glass ply (the ply's crack triangles seen from above, mirror images in, dark lines on light
// glass), cracks_section.png (the cracks cut by the vertical plane y = y0 through the impact
// axis, coloured by class, plies shaded), and per glass ply with pieces fragment_sizes_<ply>.png
// and fragment_cdf_<ply>.png; energy.png, force.png, deflection.png.
std::vector<ReportPicture> renderReportPictures3d(const RunAnalysis3d& analysis,
                                                  const std::filesystem::path& dir);

// seconds: the phases' wall times (report.json `timing`), the analysis's and the pictures'.
std::string reportJson3d(const RunAnalysis3d& analysis,
                         const std::vector<std::pair<std::string, double>>& seconds,
                         const std::vector<ReportPicture>& pictures,
                         const std::string& pictures_note);
std::string reportMarkdown3d(const RunAnalysis3d& analysis,
                             const std::vector<ReportPicture>& pictures,
                             const std::string& pictures_note);
// One row per piece: piece, ply, brittle, cells, volume, mass, equivalent_diameter, centroid_x,
// centroid_y, centroid_z, velocity_x, velocity_y, velocity_z.
std::string fragmentsCsv3d(const RunAnalysis3d& analysis);
// One row per crack triangle: triangle, ply, kind, class, broken, area, centroid_x, centroid_y,
// centroid_z, radius, azimuth_deg, tilt_deg, break_time, dissipated.
std::string cracksCsv3d(const RunAnalysis3d& analysis);

}  // namespace fdem::postprocess
