// The table of every key of the scene file: unit, default or required, meaning. Validation
// (scene.cpp), `fdem check` and the key reference in docs/input.md all read this one table.
#include "fdem/common/scene.hpp"

namespace fdem {
namespace {

std::vector<SectionSpec> sceneSections() {
  using namespace dim;
  std::vector<SectionSpec> s;
  s.push_back(
      {"scene",
       "A laminate impact: what to mesh, what to simulate, what to measure.",
       {
           text("name", "Short name of the scene, used in reports.").req(),
           text("description", "One or two lines on what the scene shows."),
           section("geometry", "geometry", "The laminate: plies, span, supports.").req(),
           section("impactor", "impactor", "The striking body; omit for no impactor."),
           section("mesh", "mesh", "Element sizes, refinement, fracture zones, checks.").req(),
           map("materials", "material", "Named materials used by plies, impactor, supports.").req(),
           list("interfaces", "interface", "Bond properties between two materials (debonding)."),
           section("solver", "solver", "Time integration, contact, output (read by `fdem solve`)."),
           section("post", "post", "What postprocess measures (read by `fdem post`)."),
       }});
  s.push_back(
      {"geometry",
       "Laminate geometry. x is along the span; the up axis is y in 2D, z in 3D.",
       {
           choice("dimension", {"2d", "3d"}, "2d: a cross-section in the x-y plane; 3d: a plate.")
               .req(),
           choice("formulation", {"plane_strain", "plane_stress", "solid"},
                  "2D: plane_strain (per unit depth, the default) or plane_stress; 3D: solid (the "
                  "default)."),
           choice("shape", {"rectangular", "circular"},
                  "Outline of the pane: rectangular (span x width; a 2D section has a span only) "
                  "or circular (3D: a disc of `diameter`, centred on the origin).")
               .def("rectangular"),
           quantity("span", kLength,
                    "Length of the full plate along x (required for a rectangular pane; not for a "
                    "circular one).")
               .positive(),
           quantity("width", kLength,
                    "Width of the full plate along y (required for a rectangular 3D pane).")
               .positive(),
           quantity("diameter", kLength, "Diameter of a circular pane (required for it; 3D only).")
               .positive(),
           quantity("depth", kLength,
                    "Out-of-plane thickness of a plane-stress model (plane strain: 1 m).")
               .positive(),
           list("plies", "ply", "The layers, from the impacted (top) face downward.").req(),
           list("supports", "support", "How the plate is held."),
           choice("symmetry", {"none", "half", "quarter"},
                  "Model half (2D, x >= 0) or a quarter (3D, x, y >= 0) of a symmetric scene.")
               .def("none"),
       }});
  s.push_back(
      {"ply",
       "One layer of the laminate.",
       {
           text("name", "Unique ply name (physical group `ply_<name>`).").req(),
           text("material", "Name of a material in `materials`.").req(),
           quantity("thickness", kLength, "Ply thickness.").req().positive(),
           integer("min_elements", "Elements through this ply (overrides the mesh default).")
               .atLeast(1)
               .atMost(kMaxElementsThroughPly),
       }});
  s.push_back(
      {"support",
       "A support: `simple` (pinned lines/points under a face), `clamped` (fixed edges) or "
       "`rubber_strip` (an elastic strip meshed as its own body, bonded to the face, fixed at its "
       "far side). On a circular pane: a pinned ring, the clamped rim, an annular strip.",
       {
           text("name", "Support name (physical group `support_<name>`).").req(),
           choice("type", {"simple", "clamped", "rubber_strip"}, "Kind of support.").req(),
           quantityList("positions", kLength,
                        "simple, rubber_strip: in-plane distances from the plate centre along x "
                        "(a support is placed at +position and -position; a 3D rectangle's simple "
                        "support is the rectangle |x| = px, |y| = py of [px, py], or a square of "
                        "[p]). A circular pane: [r], the radius of the ring (simple) or of the "
                        "strip's centre line (rubber_strip).")
               .nonNegative(),
           textList("edges",
                    "clamped: which edges or faces are fixed: x_min, x_max (2D and 3D), y_min, "
                    "y_max (3D rectangle), rim (circular pane: its cylindrical edge), "
                    "bottom, top (the laminate's faces, e.g. a block on a rigid base)."),
           choice("face", {"bottom", "top"}, "Face the support acts on.").def("bottom"),
           quantity("strip_width", kLength,
                    "rubber_strip: width of each strip along x (radial on a circular pane).")
               .positive(),
           quantity("strip_thickness", kLength, "rubber_strip: thickness of the strip.").positive(),
           text("material", "rubber_strip: name of the strip's material."),
       }});
  s.push_back(
      {"impactor",
       "The striking body, placed above the impact point with a gap.",
       {
           choice("shape", {"disc", "cylinder", "sphere"},
                  "2D: disc (plane stress) or cylinder (plane strain, per unit depth); 3D: sphere.")
               .req(),
           quantity("radius", kLength, "Radius.").req().positive(),
           text("material", "Name of a material in `materials`.").req(),
           quantityList("impact_point", kLength,
                        "In-plane point of the top face hit first: [x] or [x, y].")
               .def("0"),
           quantity("gap", kLength, "Initial clearance between impactor and top face.")
               .req()
               .positive(),
           quantity("velocity", kVelocity, "Impact speed.").req().nonNegative(),
           quantity("angle", kAngle, "Angle of the velocity from the downward normal, towards +x.")
               .def("0 deg")
               .nonNegative()
               .below(1.5707963267948966),
           boolean("rigid",
                   "Treat the impactor as a rigid body (2D and 3D): its elements get no forces, "
                   "its nodes move as one body.")
               .def("false"),
           quantity("element_size", kLength,
                    "Element size in the impactor (default: the impact-zone size).")
               .positive(),
       }});
  s.push_back(
      {"mesh",
       "Element sizes, refinement, fracture zones and the checks every mesh must pass.",
       {
           quantity("element_size", kLength, "Global element size (far from the impact).")
               .req()
               .positive(),
           section("impact_zone", "impact_zone", "A refined zone around the impact point."),
           integer("min_elements_through_ply", "Minimum elements through each ply's thickness.")
               .def("4")
               .atLeast(1)
               .atMost(kMaxElementsThroughPly),
           list("fracture", "fracture_zone",
                "Zones whose elements may fracture. Absent: every ply whose material has a "
                "fracture section, everywhere; `[]`: none."),
           choice("algorithm", {"frontal_delaunay", "delaunay", "meshadapt"},
                  "gmsh 2D algorithm (3D uses Delaunay; HXT is not used: its output depends on "
                  "threads).")
               .def("frontal_delaunay"),
           integer("threads", "Threads gmsh may use (1 keeps meshes reproducible).")
               .def("1")
               .atLeast(1)
               .atMost(kMaxThreads),
           integer("max_elements",
                   "Refuse to mesh when the estimated count exceeds this (the solver's indices "
                   "are 32-bit).")
               .def("20000000")
               .atLeast(1)
               .atMost(kMaxElementsLimit),
           section("checks", "mesh_checks", "Thresholds of the geometric checks."),
       }});
  s.push_back(
      {"impact_zone",
       "Refinement around the impact point (gmsh Distance + Threshold fields).",
       {
           quantity("radius", kLength, "In-plane radius meshed at the fine size.").req().positive(),
           quantity("element_size", kLength, "Element size inside the zone.").req().positive(),
           choice("shape", {"through_thickness", "around_point"},
                  "through_thickness: a band (2D) or cylinder (3D) through the laminate, where "
                  "cone and "
                  "flexural cracks run; around_point: a disc (ball) around the impact point.")
               .def("through_thickness"),
           quantity("transition", kLength,
                    "Distance beyond the radius over which the size grows to the global size "
                    "(default: 4 x radius).")
               .positive(),
       }});
  s.push_back({"fracture_zone",
               "Elements that may fracture: the listed plies within a radius.",
               {
                   textList("plies", "Plies of the zone (default: all plies)."),
                   quantity("radius", kLength,
                            "In-plane radius around the impact point (default: the whole plies).")
                       .positive(),
               }});
  s.push_back(
      {"mesh_checks",
       "Thresholds of the geometric checks; a failed check is an error.",
       {
           quantity("min_angle_warning", kAngle, "Warn below this smallest element angle.")
               .def("20 deg")
               .positive(),
           quantity("min_angle_error", kAngle, "Fail below this smallest element angle.")
               .def("5 deg")
               .positive(),
           number("aspect_ratio_warning", "Warn above this radius ratio R/(d r).")
               .def("5")
               .atLeast(1),
           number("aspect_ratio_error", "Fail above this radius ratio.").def("50").atLeast(1),
           number("size_tolerance",
                  "Allowed excess of the measured impact-zone element size over the asked one.")
               .def("0.25")
               .nonNegative(),
           textList("downgrade", "Checks whose failure only warns (names as in mesh_report.json)."),
       }});
  s.push_back(
      {"material",
       "A material: its model and parameters (SI or with units).",
       {
           choice("model", {"neo_hookean", "viscoelastic", "rigid"},
                  "neo_hookean: Munjiza's compressible form; viscoelastic: Prony shear relaxation "
                  "with "
                  "constant bulk modulus; rigid: for impactors.")
               .def("neo_hookean"),
           quantity("density", kDensity, "Mass density.").req().positive(),
           quantity("E", kStress, "Young's modulus (neo_hookean, rigid: contact stiffness).")
               .positive(),
           number("nu", "Poisson's ratio (neo_hookean).").nonNegative().below(0.5),
           number("damping_ratio", "Viscous damping, fraction of critical (0: none).")
               .def("0")
               .nonNegative(),
           quantity("bulk_modulus", kStress, "viscoelastic: bulk modulus K.").positive(),
           quantity("long_term_shear_modulus", kStress, "viscoelastic: G_inf.").positive(),
           list("prony", "prony_term", "viscoelastic: G(t) = G_inf + sum g_i exp(-beta_i t)."),
           section("fracture", "fracture",
                   "Cohesive (joint) properties between elements of this material."),
       }});
  s.push_back({"prony_term",
               "One term g exp(-beta t) of the shear relaxation modulus.",
               {
                   quantity("shear_modulus", kStress, "g_i.").req().positive(),
                   quantity("decay_rate", kFrequency, "beta_i.").req().positive(),
               }});
  s.push_back(
      {"fracture",
       "Joint-element law (PHYSICS.md section 4).",
       {
           quantity("tensile_strength", kStress, "f_t.").req().positive(),
           quantity("shear_strength", kStress,
                    "Cohesion c of f_s = c + mu_i max(-sigma, 0) (default: f_t). Glass: about "
                    "400 MPa with internal_friction 0.5 (compressive strength 1.3 GPa); with "
                    "c = f_t it crushes in shear under a contact.")
               .positive(),
           number("internal_friction", "mu_i of the Mohr-Coulomb shear strength.")
               .def("0")
               .nonNegative(),
           quantity("fracture_energy_I", kEnergyPerArea, "G_I.").req().positive(),
           quantity("fracture_energy_II", kEnergyPerArea, "G_II (default: G_I).").positive(),
           number("penalty_factor", "Joint penalty p = factor x E (10 to 100).")
               .def("50")
               .positive(),
           choice("softening", {"munjiza", "linear", "exponential"}, "Softening curve.")
               .def("munjiza"),
           number("weibull_modulus",
                  "Random strength per joint (Weibull modulus m); absent: uniform.")
               .positive(),
           quantity("weibull_reference_length", kLength,
                    "Joint length at which tensile_strength is the Weibull scale: longer joints "
                    "are weaker (in 3D a facet's area against this length squared; absent: no "
                    "size effect).")
               .positive(),
           integer("weibull_seed",
                   "Seed of the per-joint strengths (same seed, same run; 32 bits, as the random "
                   "generator's seed sequence takes them).")
               .def("1")
               .atLeast(0)
               .atMost(4294967295.0),
           quantity("viscous_opening_rate", kVelocity,
                    "Rate-dependent cohesion (velocity toughening): while a joint softens and "
                    "opens at the rate v_o, a viscous stress f_t v_o / viscous_opening_rate adds "
                    "to its cohesive stress, so a faster crack dissipates more than G_I "
                    "(docs/theory.md). Absent: rate-independent.")
               .positive(),
       }});
  s.push_back({"interface",
               "The bond between two materials where their plies meet.",
               {
                   textList("between", "The two material names.").req(),
                   section("bond", "fracture", "Cohesive properties of the bond.").req(),
               }});
  s.push_back(
      {"solver",
       "Explicit dynamics (read by `fdem solve`).",
       {
           quantity("end_time", kTime, "Simulated time.").def("100 us").positive(),
           quantity("output_interval", kTime, "Simulated time between frames.")
               .def("5 us")
               .positive(),
           number("time_step_safety", "dt = safety x the computed stable limit.")
               .def("0.5")
               .positive()
               .atMost(1.0),
           quantity("time_step", kTime,
                    "A fixed dt (refused above the stable limit unless forced).")
               .positive(),
           boolean("force_time_step", "Accept a time_step above the stable limit.").def("false"),
           boolean("fracture",
                   "Joint elements in the mesh's fracture zones; false solves the zones as "
                   "continuum (an elastic run on the same mesh).")
               .def("true"),
           choice("fracture_insertion", {"intrinsic", "on_demand"},
                  "How cracks enter the mesh: on_demand keeps it conforming and opens a facet "
                  "into a cohesive joint when its traction reaches the strength; intrinsic puts a "
                  "penalty joint on every edge of the fracture zones from the start (kept for "
                  "comparison; its penalty sets the step; 2D only).")
               .def("on_demand"),
           section("contact", "contact", "Contact penalty, friction and detection buffer."),
           section("mass_scaling", "mass_scaling",
                   "Selective mass scaling of the tetrahedra that may crack (3D; left out: "
                   "none)."),
           quantityList("gravity", kAcceleration, "Gravity vector ([gx, gy] or [gx, gy, gz]).")
               .def("0"),
           number("energy_tolerance", "Stop when the ledger's balance error exceeds this fraction.")
               .def("0.05")
               .positive(),
           integer("threads",
                   "OpenMP threads (0: all cores; more threads than cores only wait on each "
                   "other).")
               .def("0")
               .atLeast(0)
               .atMost(kMaxThreads),
           integer("max_steps",
                   "Refuse a run of more time steps than this (fdem check on its estimate, "
                   "fdem solve on the exact step).")
               .def("100000000")
               .atLeast(1)
               .atMost(1e15),
           integer("max_frames", "Refuse a run that would write more frames than this.")
               .def("100000")
               .atLeast(1)
               .atMost(1e9),
       }});
  s.push_back(
      {"mass_scaling",
       "Selective mass scaling (3D): a tetrahedron that may crack loose steps, as a fragment, at "
       "its own stable limit, so the stiffest of them (slivers the mesh's smoothing had averaged) "
       "set the whole run's step. Each one whose limit is below element_step gets the density "
       "that puts it there; stiffnesses are unchanged; the added mass is reported (log, "
       "run.json) and the run refused above max_added_mass (docs/theory.md, \"Mass scaling\").",
       {
           quantity("element_step", kTime,
                    "The lone-tetrahedron stable limit the scaled tetrahedra are brought to (the "
                    "run's step is then time_step_safety x the limit with contact, as without "
                    "scaling).")
               .req()
               .positive(),
           number("max_added_mass",
                  "The largest added mass, as a fraction of the mass of the tetrahedra that may "
                  "crack; more refuses the run.")
               .def("0.01")
               .positive()
               .atMost(1.0),
       }});
  s.push_back(
      {"contact",
       "Distributed-potential contact (PHYSICS.md section 5).",
       {
           number("penalty_factor",
                  "p_c = factor x the smaller E of the pair. Left out: the largest factor up to 1 "
                  "whose contact bound is no shorter than the elements' (the step is then "
                  "1/sqrt(2) of the elements' own; docs/theory.md, \"Stable time step\").")
               .positive(),
           number("friction", "Coulomb friction coefficient.").def("0.1").nonNegative(),
           quantity("buffer", kLength, "NBS buffer b (default: a tenth of the smallest element).")
               .positive(),
       }});
  s.push_back({"post",
               "What postprocess measures (read by `fdem post`).",
               {
                   quantity("cone_reference_angle", kAngle,
                            "Hertzian cone angle to the surface to compare with.")
                       .def("22 deg")
                       .positive(),
                   integer("histogram_bins", "Bins of the fragment-size histogram.")
                       .def("20")
                       .atLeast(1)
                       .atMost(kMaxHistogramBins),
                   boolean("render", "Render pictures (needs an X server or Xvfb).").def("true"),
               }});
  return s;
}

}  // namespace

const Schema& sceneSchema() {
  static const Schema schema("scene", sceneSections());
  return schema;
}

}  // namespace fdem
