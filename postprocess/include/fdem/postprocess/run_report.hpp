// The analysis of one results directory as `fdem post` reports it: impact summary, crack
// network and classes, Hertzian cone, fragments, energies and back-face deflection, and the
// report files (report.json, report.md, fragments.csv, cracks.csv) written from it. A 3D run's
// (run.json "dimension": 3) is analysed by run_report3d.hpp and carried in RunAnalysis::three_d.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fdem/postprocess/cone.hpp"
#include "fdem/postprocess/crack_network.hpp"
#include "fdem/postprocess/crack_speed.hpp"
#include "fdem/postprocess/fragments.hpp"
#include "fdem/postprocess/results_dir.hpp"
#include "fdem/postprocess/run_report3d.hpp"

namespace fdem::postprocess {

// The Hertzian cone angle to the surface of soda-lime glass, ≈ 22°: a 3D (axisymmetric) result of
// a sphere pressed into a half-space. A 2D section (plane strain: a cylinder pressed into a
// half-space) has no established cone angle, so a 2D report compares its cone with a reference
// only when the scene's post.cone_reference_angle gives another value (a 2D reference of its own).
inline constexpr double kHertzCone3dDeg = 22.0;
inline constexpr const char* kNo2dConeReference =
    "no established 2D reference; the 22° cone is a 3D/axisymmetric result";
bool coneReferenceApplies2d(double reference_deg);

struct RunAnalysisParams {
  ClassificationParams classification;
  ConeTraceParams cone;
  CrackPathParams crack_paths;  // speed_limit is set per ply (its Rayleigh speed)
  // Used when the run's scene does not give post.cone_reference_angle.
  double cone_reference_deg = kHertzCone3dDeg;
  int histogram_bins = 20;  // used when the scene does not give post.histogram_bins
};

struct TimeSeries {
  std::string label;
  std::vector<double> time, value;
};

struct PlyInfo {
  std::string name;              // from the scene, or ply0, ply1, …
  std::string material;          // from the scene; empty without it
  bool glass = false;            // density ≥ 2000 kg/m³ (glass ≈ 2500, interlayers 950–1250)
  PlyBounds bounds;              // reference faces
  double density = 0;            // kg/m³
  double crack_length = 0;       // m, broken joints of kind crack in the ply
  double first_crack_time = -1;  // s, −1 when the ply did not crack
  // How far the ply's cracks reached: the largest distance from the impact point of the crack
  // joints broken by each time (a sample whenever it grows, ascending in time). No speed: the
  // farthest joint jumps to a crack that nucleates farther away, which mixes disconnected cracks.
  std::vector<double> front_time, front_radius;
  // Wave speeds of the ply's material (m/s; the Rayleigh speed for the run's formulation,
  // crack_speed.hpp); 0 without the scene's material data (E, ν, ρ), and then rayleigh_note says
  // why and no speed is compared.
  double shear_speed = 0;
  double rayleigh_speed = 0;
  std::string rayleigh_note;
  // Crack speed along the ply's connected cracks (connectedCrackSpeeds): the fastest sustained
  // path, and the fastest at or below rayleigh_speed. A path faster than rayleigh_speed is not a
  // crack speed (simultaneous nucleation along it, or a numerical artefact): it is flagged.
  std::size_t connected_cracks = 0;
  std::size_t measured_paths = 0;
  std::size_t paths_above_rayleigh = 0;
  CrackPath fastest_path;
  CrackPath fastest_path_below_rayleigh;
  bool fastestAboveRayleigh() const {
    return fastest_path.valid && rayleigh_speed > 0 && fastest_path.speed > rayleigh_speed;
  }
  double fracture_energy = 0;  // J/m, released by the ply's crack joints
  // The same by the mode of each joint's last damage growth (CrackSegment::mode): 0 none, I,
  // II (sliding; on demand also every facet opened in compression, crushing), mixed.
  double fracture_energy_by_mode[4] = {0, 0, 0, 0};
  // Strain energy stored in the ply's elements, per frame (frames with `strain_energy`; empty
  // for older results), and its largest value.
  TimeSeries strain_energy;
  double strain_energy_max = 0;
  // The largest principal stretch of the ply's elements in each frame (from the frame's
  // reference and current positions: how far an interlayer is drawn out where it bridges the
  // cracks), and its largest value over the frames with the time of that frame.
  TimeSeries max_stretch;
  double max_stretch_overall = 0;
  double max_stretch_time = 0;
};

struct ImpactSummary {
  double peak_force = 0;  // N/m, magnitude
  double peak_time = 0;
  double contact_start = -1;
  double contact_end = -1;
  bool contact_ongoing_at_end = false;
  Point2 initial_velocity{}, final_velocity{};  // m/s
  double impactor_mass = 0;                     // kg/m, 0 when the frames hold no impactor
  double impactor_energy_initial = 0;           // J/m, ½ m v²
  double impactor_energy_final = 0;
  // N/m against s: the force averaged over each sample's steps (impactor.csv mean_force_*), or
  // the snapshot at each sample for results written before fdem averaged it.
  TimeSeries force;
  bool force_averaged = false;
};

// Energies at the end of the run (J/m): the ledger's terms and the fracture energy split by
// mechanism from the cracks file's per-joint dissipated energy.
struct EnergySplit {
  double glass_fracture = 0;       // kind crack, in glass plies
  double interface_debonding = 0;  // kind interface
  double interlayer_tearing = 0;   // kind tear
  double ledger_fracture = 0;      // energy.csv `fracture`
  double joint_friction = 0;
  double contact_friction = 0;
  double material_dissipation = 0;  // damping and viscoelastic relaxation
  double absorbed_by_target = 0;    // the impactor's kinetic energy lost
  std::vector<TimeSeries> history;  // energy.csv columns against time
};

// The back face (the bottom of the last ply) of the plate: its largest downward displacement over
// the frames.
struct Deflection {
  double max_deflection = 0;  // m, ≥ 0 (downward)
  double time = 0;            // s, of the frame where it is reached
  double x = 0;               // m, where
  TimeSeries history;         // per frame, the largest downward displacement
};

// The contact at the peak of the force pulse, from the frames' nodal contact forces. A penalty
// contact rings at its own high frequency and a frame is a snapshot of it, so each frame's forces
// are averaged with its neighbours' (5 frames centred on it; set output_interval so that they
// span many ringing periods and little of the pulse); the frame with the largest averaged total
// is the peak, and the force and the half-width come from that same average, so the pair obeys
// the quasi-static Hertz relation a^2 = 4 F' R / (pi E*).
struct ContactPeakFrame {
  bool found = false;  // some frame has a non-zero contact force on the laminate
  double time = 0;     // s, the centre frame
  double window = 0;   // s, from the first to the last frame averaged
  double force = 0;    // N/m, |sum of the laminate nodes' mean contact force| (the model's)
  // m, 2 sqrt(<x^2>) of the mean nodal contact forces about the impact axis: for a Hertz
  // pressure p0 sqrt(1 - x^2/a^2) the second moment is a^2/4, so this is a, resolved below one
  // element.
  double half_width = 0;
  double extent = 0;  // m, the loaded node farthest from the axis (a overestimated by < 1 element)
};

// The contact at the peak of the force pulse, from impactor.csv's step averages: the samples'
// mean forces averaged again over a window of one frame interval centred on each sample; the
// window with the largest mean force is the peak, and its half-width combines the samples'
// half-widths weighted by their force (a^2 adds as the second moment does). Absent for results
// written before the solver averaged the contact.
struct ContactPeak {
  bool found = false;
  double time = 0;        // s, the window's centre
  double window = 0;      // s, its length
  double force = 0;       // N/m, |mean contact force on the impactor| (the model's)
  double half_width = 0;  // m, of the contact on the target
};

struct RunAnalysis {
  std::filesystem::path results;
  // A 3D run's analysis (run.json "dimension": 3): then it alone is set, besides results, the
  // run's status, warnings, frame times, render and seconds, and the report functions below
  // write the 3D report from it. Null for a 2D run.
  std::shared_ptr<const RunAnalysis3d> three_d;
  // run.json's status ("completed", "stopped") and stop_reason; a report of a run that did not
  // complete says so (run_warnings, report.json `solve`, report.md).
  std::string run_status;
  std::string stop_reason;
  std::vector<std::string> run_warnings;
  std::size_t frame_count = 0;
  double first_time = 0, last_time = 0;
  bool scene_used = false;
  // "plane_strain", "plane_stress" (the scene's geometry.formulation), empty without the scene.
  std::string formulation;
  double cone_reference_deg = kHertzCone3dDeg;  // scene post.cone_reference_angle, else 22°
  bool cone_reference_applies = false;          // coneReferenceApplies2d(cone_reference_deg)
  std::size_t path_min_joints = CrackPathParams{}.min_joints;
  int histogram_bins = 20;
  bool render = true;  // the scene's post.render (true without a scene)

  std::vector<PlyInfo> plies;
  ImpactGeometry impact;  // axis, contact radius, ply faces
  double y_top = 0;       // the impacted surface

  std::filesystem::path cracks_file;  // empty without a fracture zone
  std::vector<CrackJoint> joints;     // damaged or broken
  // The network, classes, cone and pieces are measured in the reference configuration, against
  // the original faces (a crushed zone under the impactor moves the surface by millimetres);
  // in the current one only for cracks files without `displacement` (older results).
  bool cracks_in_reference = false;
  std::vector<CrackSegment> broken;  // broken joints, in that configuration
  CrackNetwork network;
  NetworkClasses classes;
  std::vector<double> polyline_speed;  // m/s per polyline (crackFront), 0 when not measurable
  ConeFit cone;

  ResultsFrame last_frame;
  FragmentSummary fragments;
  MassCheck mass;
  std::vector<double> glass_sizes;  // m, equivalent diameters of the glass pieces
  // Pieces of one element are below the mesh's resolution (a crushed zone breaks every joint):
  // counted apart, and the laws are fitted to the pieces of two or more elements.
  std::size_t single_element_pieces = 0;
  double single_element_mass = 0;            // kg/m
  std::vector<double> resolved_glass_sizes;  // m, the glass pieces of ≥ 2 elements
  SizeHistogram histogram;
  WeibullFit weibull;
  PowerLawFit power_law;

  ImpactSummary impact_summary;
  EnergySplit energy;
  Deflection deflection;
  ContactPeakFrame contact_peak_frame;
  ContactPeak contact_peak;
  // energy.csv's balance_error (relative to the largest ledger term): its largest magnitude over
  // the rows and its last value.
  double max_balance_error = 0;
  double final_balance_error = 0;

  // Wall time of each phase (s), in order: frames, cracks, fragments (and, added by the caller,
  // pictures); report.json `timing`.
  std::vector<std::pair<std::string, double>> seconds;
};

// The ply's crack speeds (connected_cracks … fastest_path_below_rayleigh) from the connected
// cracks of network layer `layer`, with the ply's rayleigh_speed (when > 0) as the speed limit.
void measurePlyCrackSpeeds(PlyInfo& ply, int layer, const CrackNetwork& network,
                           std::span<const CrackSegment> segments,
                           const CrackPathParams& params = {});

// One frame's back-face deflection: the largest downward displacement of the plate's back face,
// the plate being the laminate's largest piece (fragment id) by reference area. Its back face is
// the bottom of the last ply (ply_bottoms.size() - 1; nodes with reference y within `tolerance`
// of ply_bottoms[ply]), and where the last ply's glass has left the plate (debonded pieces under
// the impact) the bottom of the ply above it that the plate still has there, and so on up: a
// fragment that came off the back face falls on its own and is not the plate's deflection, but
// the interlayer it leaves bare is the plate's back face.
struct BackFaceDeflection {
  double deflection = 0;  // m, >= 0 (downward)
  double x = 0;           // m, reference x of the node where it is reached
};
BackFaceDeflection plateBackFaceDeflection(const ResultsFrame& frame,
                                           std::span<const double> ply_bottoms, double tolerance);

// Reads and analyses RESULTS (frames.pvd, its frames, cracks, impactor.csv, energy.csv, run.json
// and its scene when present); a 3D run's into three_d (analyseRun3d). Throws InputError naming the
// file (and array or column) for a directory that is empty, incomplete or malformed, and for one of
// a solve that did not finish (no run.json, or its status `running`: killed, or still running).
RunAnalysis analyseRun(const std::filesystem::path& results, const RunAnalysisParams& params = {});

// A picture the report shows: file name relative to the report directory, and its caption.
struct ReportPicture {
  std::string file;
  std::string caption;
};

// Renders the report's pictures into dir (an X display must answer: see HeadlessDisplay):
// cracks_impact_zone.png (reference configuration, coloured by class), cracks.png (the whole
// laminate, deformed), fragment_sizes.png, fragment_cdf.png (with the fitted laws), energy.png,
// ply_energy.png (frames with strain_energy), force.png and deflection.png. Pictures without data
// (no glass pieces) are left out.
std::vector<ReportPicture> renderReportPictures(const RunAnalysis& analysis,
                                                const std::filesystem::path& dir);

// pictures_note: why pictures are missing (empty when they were rendered).
std::string reportJson(const RunAnalysis& analysis, const std::vector<ReportPicture>& pictures,
                       const std::string& pictures_note);
std::string reportMarkdown(const RunAnalysis& analysis, const std::vector<ReportPicture>& pictures,
                           const std::string& pictures_note);
std::string fragmentsCsv(const RunAnalysis& analysis);
std::string cracksCsv(const RunAnalysis& analysis);

}  // namespace fdem::postprocess
