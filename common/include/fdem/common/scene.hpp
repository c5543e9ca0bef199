// The scene file: one YAML document that describes a laminate impact for every stage (geometry,
// impactor, mesh, materials, solver, post). Parsed once, validated strictly, all values SI.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "fdem/common/params.hpp"

namespace fdem {

// Limits of the scene's integer keys (docs/input.md shows them with each key). Threads: beyond a
// thousand an OpenMP team costs seconds and gigabytes to start and no machine fdem runs on has
// that many cores; the same limit serves `fdem solve --threads` and a workflow's solve threads.
inline constexpr int kMaxThreads = 1024;
// Elements through one ply: a thousand already needs ~1e6 elements per ply and mm of span.
inline constexpr int kMaxElementsThroughPly = 1000;
// The solver numbers nodes and cells with 32-bit indices.
inline constexpr double kMaxElementsLimit = 2.0e9;
// Bins of the fragment-size histogram: each is a row of the report.
inline constexpr int kMaxHistogramBins = 10000;

enum class SpatialDimension { Two = 2, Three = 3 };
enum class Formulation { PlaneStrain, PlaneStress, Solid };
enum class Symmetry { None, Half, Quarter };
// The pane's outline in 3D: a span x width rectangle or a disc of a diameter (2D sections are
// always along a span).
enum class PaneShape { Rectangular, Circular };

// A layer of the laminate. Plies are listed from the impacted (top) face downward.
struct Ply {
  std::string name;
  std::string material;
  double thickness = 0.0;  // m
  int min_elements = 0;    // elements through the thickness (0: mesh.min_elements_through_ply)
};

enum class SupportType { Simple, Clamped, RubberStrip };
enum class Face { Bottom, Top };

struct Support {
  std::string name;  // physical group name: "support_<name>"
  SupportType type = SupportType::Simple;
  // Simple and rubber strips: in-plane distances from the plate centre (2D: x; 3D rectangle: the
  // lines |x| = positions[0], |y| = positions[1] (or positions[0]); 3D circle: the one radius of
  // the ring or of the strip's centre line). Clamped: the edges.
  std::vector<double> positions;  // m
  // clamped: x_min, x_max (2D and 3D), y_min, y_max (3D rectangle), rim (3D circle), bottom, top
  std::vector<std::string> edges;
  Face face = Face::Bottom;
  double strip_width = 0.0;      // m (rubber; radial on a circular pane)
  double strip_thickness = 0.0;  // m (rubber)
  std::string material;          // rubber strip material
};

struct Geometry {
  SpatialDimension dimension = SpatialDimension::Two;
  Formulation formulation = Formulation::PlaneStrain;
  PaneShape shape = PaneShape::Rectangular;
  // m, x and y extents of the full plate (width: 3D). A circular pane's are its diameter, its
  // bounding square, so that what needs only the pane's extent (tolerances, the report's pane, the
  // zones' limits) reads them as for a rectangle.
  double span = 0.0;
  double width = 0.0;
  double diameter = 0.0;  // m, a circular pane's (0 for a rectangle)
  double depth = 1.0;  // m, out-of-plane thickness of a 2D model (plane stress), 1 for plane strain
  std::vector<Ply> plies;
  std::vector<Support> supports;
  Symmetry symmetry = Symmetry::None;

  bool circular() const { return shape == PaneShape::Circular; }
  double totalThickness() const;
  // Height of the top of ply i above the bottom face (the bottom face is at 0).
  double plyTop(std::size_t i) const;
  double plyBottom(std::size_t i) const { return plyTop(i) - plies[i].thickness; }
};

enum class ImpactorShape { Disc, Cylinder, Sphere };

struct Impactor {
  bool present = false;
  ImpactorShape shape = ImpactorShape::Disc;
  double radius = 0.0;  // m
  std::string material;
  std::array<double, 2> impact_point{0.0, 0.0};  // in-plane point on the top face (x; x, y in 3D)
  double gap = 0.0;    // m, initial clearance between impactor and top face
  double speed = 0.0;  // m/s
  double angle = 0.0;  // rad, from the downward normal, tilted towards +x
  bool rigid = false;
  std::optional<double> element_size;  // m; default: the impact-zone size at the tip
};

struct ImpactZone {
  double radius = 0.0;        // m, in-plane distance from the impact point meshed at element_size
  double element_size = 0.0;  // m
  double transition = 0.0;    // m, distance over which the size grows to the global size
  // false: a band (2D) or cylinder (3D) through the whole laminate; true: a disc (ball) around the
  // impact point, for contact studies that need only the surface refined.
  bool around_point = false;
};

// A region whose elements may fracture: the listed plies (all when empty), within an in-plane
// radius of the impact point (whole plies when no radius).
struct FractureZone {
  std::vector<std::string> plies;
  std::optional<double> radius;
};

struct MeshChecks {
  double min_angle_warning = 0.0;  // rad (2D: triangle angle; 3D: dihedral angle)
  double min_angle_error = 0.0;
  double aspect_ratio_warning = 0.0;  // radius ratio R/(d r), 1 for the regular element
  double aspect_ratio_error = 0.0;
  double size_tolerance = 0.0;  // allowed excess of the measured impact-zone size over the asked
  std::vector<std::string> downgrade;  // names of checks that only warn
};

struct MeshSpec {
  double element_size = 0.0;  // m, global
  std::optional<ImpactZone> impact_zone;
  int min_elements_through_ply = 0;
  std::vector<FractureZone> fracture_zones;  // empty: nothing fractures
  bool fracture_by_default = false;          // no `fracture` key: every ply with a fracture
                                             // section, everywhere
  std::string algorithm;                     // gmsh algorithm name
  int threads = 1;
  std::int64_t max_elements = 0;  // refuse scenes that would need more (an impossible mesh size)
  MeshChecks checks;
};

struct PronyTerm {
  double shear_modulus = 0.0;  // Pa, g_i
  double decay_rate = 0.0;     // 1/s, beta_i
};

enum class MaterialModel { NeoHookean, Viscoelastic, Rigid };
enum class Softening { Munjiza, Linear, Exponential };

struct FractureProperties {
  double tensile_strength = 0.0;    // Pa, f_t
  double shear_strength = 0.0;      // Pa, cohesion c of f_s = c + mu_i max(-sigma, 0)
  double internal_friction = 0.0;   // mu_i
  double fracture_energy_I = 0.0;   // J/m2
  double fracture_energy_II = 0.0;  // J/m2
  double penalty_factor = 0.0;      // joint penalty p = factor * E
  Softening softening = Softening::Munjiza;
  std::optional<double> weibull_modulus;           // random strength per joint when given
  std::optional<double> weibull_reference_length;  // m; absent: no size effect
  std::int64_t weibull_seed = 1;                   // 0 .. 2^32-1
  // m/s; rate-dependent cohesion when given: the opening rate at which a softening joint's
  // viscous stress equals f_t (velocity toughening). Absent: rate-independent.
  std::optional<double> viscous_opening_rate;
};

struct Material {
  std::string name;
  MaterialModel model = MaterialModel::NeoHookean;
  double density = 0.0;         // kg/m3
  double youngs_modulus = 0.0;  // Pa (neo-Hookean, rigid: for contact stiffness)
  double poisson_ratio = 0.0;
  double damping_ratio = 0.0;  // fraction of critical
  // Viscoelastic (large-strain Prony series on the deviatoric part, constant bulk modulus).
  double bulk_modulus = 0.0;             // Pa
  double long_term_shear_modulus = 0.0;  // Pa, G_inf
  std::vector<PronyTerm> prony;          // G(t) = G_inf + sum g_i exp(-beta_i t)
  std::optional<FractureProperties> fracture;

  double instantaneousShearModulus() const;
  // Lame constants of the small-strain limit (instantaneous for viscoelastic).
  double lambda() const;
  double mu() const;
  // P-wave speed of the small-strain limit for the formulation (plane stress uses lambda*).
  double pWaveSpeed(Formulation f) const;
  // Representative Young's modulus (instantaneous for viscoelastic).
  double stiffness() const;
  // Hillerborg's cohesive zone length E G_I / f_t^2 (docs/theory.md): what a mesh must resolve
  // for a crack pattern that does not depend on it; 0 without a fracture section.
  double cohesiveZoneLength() const;
};

// A material counts as glass (brittle: its own joints are cracks) from this density on, whatever
// its model; below it, a ply's own joints tear (an interlayer, neo-Hookean or viscoelastic). Glass
// is about 2500 kg/m3, interlayers at most 1250. The solver's joint kinds and the report's ply
// classes both use it, so the two agree on what is glass fracture.
constexpr double kGlassDensityThreshold = 2000.0;  // kg/m3
inline bool countsAsGlass(const Material& m) {
  return m.density >= kGlassDensityThreshold;
}

// Cohesive properties of the bond between two materials (the glass-interlayer interface).
struct InterfaceSpec {
  std::array<std::string, 2> materials;
  FractureProperties bond;
};

struct ContactSpec {
  double penalty_factor = 0.0;  // p_c = factor * min(E) of the pair; 0: automatic
  double friction = 0.0;        // Coulomb coefficient
  double buffer = 0.0;          // m, NBS buffer; 0: automatic
};

// Selective mass scaling (3D): the tetrahedra that may crack whose own step, alone as a fragment,
// is below `element_step` get the density that puts it there (docs/theory.md "Mass scaling").
struct MassScalingSpec {
  double element_step = 0.0;    // s; 0: no mass scaling
  double max_added_mass = 0.0;  // fraction of the mass of the tetrahedra that may crack
};

struct SolverSpec {
  double end_time = 0.0;         // s
  double output_interval = 0.0;  // s
  double time_step_safety = 0.0;
  std::optional<double> time_step;  // s, user dt
  bool force_time_step = false;
  bool fracture = true;  // joints in the fracture zones
  // Pre-inserted penalty joints on every zone edge, or joints opened where a facet's traction
  // reaches the strength.
  enum class Insertion { Intrinsic, OnDemand } fracture_insertion = Insertion::OnDemand;
  ContactSpec contact;
  MassScalingSpec mass_scaling;
  std::array<double, 3> gravity{0.0, 0.0, 0.0};  // m/s2
  double energy_tolerance = 0.0;                 // relative ledger balance that stops the run
  int threads = 0;                               // 0: all
  std::int64_t max_steps = 0;   // refuse runs of more steps (run_guards.hpp applies it)
  std::int64_t max_frames = 0;  // refuse runs that would write more frames
};

struct PostSpec {
  double cone_reference_angle = 0.0;  // rad
  int histogram_bins = 0;
  bool render = true;
};

struct Scene {
  std::string file;  // where it came from, for messages
  std::string name;
  std::string description;
  Geometry geometry;
  Impactor impactor;
  MeshSpec mesh;
  std::map<std::string, Material> materials;
  std::vector<InterfaceSpec> interfaces;
  SolverSpec solver;
  PostSpec post;

  const Material& material(const std::string& name) const;
  // Whether any fracture zone covers ply i (by name list; radius zones included).
  bool plyMayFracture(std::size_t ply_index) const;
  // On demand, whether a cell of ply `ply_index` (-1: outside the laminate) whose centroid is at
  // `centroid` (x and, in 3D, y in the plate's plane) lies in a fracture zone: zones say which
  // cells may crack by their centroid, and do not cut the mesh.
  bool cellMayFracture(int ply_index, const std::array<double, 2>& centroid) const;
};

// The schema of the scene file (used by validation and by the docs generator).
const Schema& sceneSchema();

// Parses and validates a scene; every problem is an InputError naming file, key, value,
// expectation.
Scene loadScene(const std::string& path);
Scene parseScene(const InputDocument& doc);

// The element count the scene's mesh will have, estimated from its sizes (plies, impact zone,
// symmetry) as the mesh.max_elements check does: equilateral elements of the local size.
double estimatedElementCount(const Scene& scene);

}  // namespace fdem
