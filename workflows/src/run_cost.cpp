// The run-cost estimate of `fdem check` (run_cost.hpp), from the scene's sizes and materials and
// the solver's own step bounds (docs/theory.md, "Stable time step"), with constants measured on
// the examples' meshes and rates from the benchmarks (docs/performance.md).
#include "fdem/workflows/run_cost.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

#include "fdem/common/mesh_estimate.hpp"
#include "fdem/common/stable_step.hpp"
#include "fdem/common/units.hpp"
#include "fdem/solver/contact/forces3d.hpp"
#include "fdem/solver/run_guards.hpp"

namespace fdem::workflows {

namespace {

// The solver's elastic limit over h / c_p for a mesh whose smallest nominal size is h: 0.62 for
// the conforming mesh (hertz_cylinder_2d: 1.73 ns at 0.015 mm; the ball example with fracture
// off: 15.7 ns at 0.15 mm), 0.39 on demand, whose bound includes a freed triangle's own
// frequency (the ball example: 10.24 ns at 0.15 mm). Their smallest altitude is about 0.6 h
// (the contact bound of hertz_cylinder_2d: 0.141 ns), and the square root of their smallest
// area about 0.47 h (the default contact buffer of tests/data/small_2d.yaml: 11.65 um at 0.25 mm).
constexpr double kConformingStepPerTransit = 0.62;
constexpr double kOnDemandStepPerTransit = 0.39;
constexpr double kSmallestAltitudePerSize = 0.6;
constexpr double kSmallestRootAreaPerSize = 0.47;
// Pre-inserted joints' bound over h / sqrt(p / rho): 0.25 (the ball example with a 5 mm zone of
// joints at p = 50 E: 1.02 ns at 0.15 mm).
constexpr double kJointStepPerTransit = 0.25;
// Triangle-steps per second of bench_solver on the project's 2-core machine when quiet (the history
// runs of docs/performance.md; its latest, loaded runs in docs/results are slower):
// the elastic step at 107 k triangles and the on-demand fracturing step at 119 k, on 1 and 2
// threads. More threads are counted as 2: no machine with more cores has been measured.
constexpr double kElasticRate[2] = {13.5e6, 19.2e6};
constexpr double kFracturingRate[2] = {2.88e6, 4.55e6};
// Bytes of a frame per element: the ball example's 20 us frame, 3.18 MB for 25 288 triangles.
constexpr double kFrameBytesPerElement = 126.0;
// The same figures for the tetrahedra of 3D scenes, measured on the meshes of hertz_sphere_3d and
// laminate_3d_plate (docs/input.md, "What a run will cost"; test_run_cost checks them): the
// elements' limit over h / c_p (0.53 and 0.47: 23.5 ns at 0.25 mm, 25.0 ns at 0.3 mm), the
// smallest altitude of a surface tetrahedron over h (the contact bound with K = 4: 0.235 and
// 0.228), TetSimulation's rates with contact (bench_tet_solver at 250 k tetrahedra, an
// impact-sized contact, docs/performance.md), the bytes of a frame per tetrahedron (the Hertz
// example's 1.93 MB for 22 276) and the solver's default contact buffer over a tenth of h (its
// cbrt(6 V) of the smallest surface tetrahedron: 0.46 at 0.25 mm, 0.43 at 0.1 mm).
constexpr double kTetStepPerTransit = 0.5;
constexpr double kTetSmallestAltitudePerSize = 0.23;
constexpr double kTetRate[2] = {5.6e6, 7.85e6};
constexpr double kTetFrameBytesPerElement = 86.0;
constexpr double kTetSmallestRootVolumePerSize = 0.44;
// With fracture, the elements' bound is a lone (linear) tetrahedron's over h / c_p where a body may
// crack (laminate_3d_ball's mesh: 9.85 ns at 0.5 mm, laminate_3d_plate's at 0.3 mm), and the
// contact's bound on a body that cannot crack is its meshed nodes' rather than a free pair's:
// 2.92 x longer on the Hertz example (4.67 against 1.60 ns at 3 E, test_tet_contact_step).
constexpr double kTetLoneStepPerTransit = 0.11;
constexpr double kTetMeshContactGain = 2.92;
// Facets (edges) per triangle of a 2D mesh, faces per tetrahedron in 3D: each inner one shared.
constexpr double kFacetsPerTriangle = 1.5;
constexpr double kFacetsPerTetrahedron = 2.0;

struct Body {
  std::string name;
  const Material* material = nullptr;
  double size = 0.0;  // m, its smallest nominal element size
  bool fractures = false;
};

std::vector<Body> bodiesOf(const Scene& scene) {
  std::vector<Body> out;
  const Geometry& g = scene.geometry;
  const double zone = scene.mesh.impact_zone ? scene.mesh.impact_zone->element_size
                                             : std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < g.plies.size(); ++i) {
    const Ply& p = g.plies[i];
    const int n = p.min_elements > 0 ? p.min_elements : scene.mesh.min_elements_through_ply;
    Body b;
    b.name = "ply " + p.name;
    b.material = &scene.material(p.material);
    b.size = std::min({scene.mesh.element_size, p.thickness / std::max(n, 1), zone});
    b.fractures = scene.solver.fracture && scene.plyMayFracture(i) && b.material->fracture;
    out.push_back(b);
  }
  if (scene.impactor.present && !scene.impactor.rigid) {
    Body b;
    b.name = "the impactor";
    b.material = &scene.material(scene.impactor.material);
    b.size = impactorSizes(scene).tip;
    out.push_back(b);
  }
  return out;
}

}  // namespace

std::string formatSeconds(double s) {
  if (!std::isfinite(s)) return "forever";
  if (s < 60) return fmt::format("{:.0f} s", std::max(s, 1.0));
  if (s < 3600) return fmt::format("{:.0f} min", s / 60);
  if (s < 86400 * 3) return fmt::format("{:.1f} h", s / 3600);
  return fmt::format("{:.3g} days", s / 86400);
}

std::string formatStep(double dt) {
  // Three figures: the estimate is good to about 10 %.
  return formatQuantity(std::stod(fmt::format("{:.3g}", dt)), dim::kTime);
}

std::string formatWallRange(double low, double high) {
  const std::string a = formatSeconds(low), b = formatSeconds(high);
  return a == b ? b : a + " to " + b;
}

std::string formatBytes(double b) {
  if (b < 1e6) return fmt::format("{:.0f} kB", b / 1e3);
  if (b < 1e9) return fmt::format("{:.0f} MB", b / 1e6);
  return fmt::format("{:.3g} GB", b / 1e9);
}

std::string formatCount(double n) {
  if (!std::isfinite(n)) return "infinitely many";
  if (n < 1e4) return fmt::format("{:.0f}", n);
  if (n < 1e6) return fmt::format("{:.3g} k", n / 1e3);
  if (n < 1e9) return fmt::format("{:.3g} M", n / 1e6);
  return fmt::format("{:.3g}", n);
}

RunCost estimateRunCost(const Scene& scene) {
  RunCost cost;
  const SolverSpec& solver = scene.solver;
  const bool three_d = scene.geometry.dimension == SpatialDimension::Three;
  cost.three_d = three_d;
  const ElementCountEstimate meshed = estimateMeshedElements(scene);
  cost.elements = meshed.total();
  std::vector<Body> bodies = bodiesOf(scene);
  const bool on_demand = solver.fracture_insertion == SolverSpec::Insertion::OnDemand;
  cost.pre_inserted = !on_demand;
  bool any_fracture = false;
  for (const Body& b : bodies) any_fracture = any_fracture || b.fractures;
  const double step_per_transit = three_d ? kTetStepPerTransit : kConformingStepPerTransit;
  const double altitude_per_size = three_d ? kTetSmallestAltitudePerSize : kSmallestAltitudePerSize;
  const double contact_omega_factor = three_d ? solver::kContactOmegaFactor3 : kContactOmegaFactor;
  // A rigid impactor (impactor.rigid, or a rigid material) has no bound of its own (bodiesOf
  // leaves it out, the loop below a rigid material).
  const bool rigid_impactor =
      scene.impactor.present &&
      (scene.impactor.rigid ||
       scene.material(scene.impactor.material).model == MaterialModel::Rigid);
  const double impactor_density =
      scene.impactor.present ? scene.material(scene.impactor.material).density : 0.0;

  // The elements' bound (and the pre-inserted joints'), and the contact's at a factor of 1.
  double elastic = std::numeric_limits<double>::infinity();
  double unit_contact = std::numeric_limits<double>::infinity();
  // With solver.mass_scaling, what the bodies that may crack in 3D have of those two: the scaling
  // raises both to its element_step at the unscaled automatic factor (docs/theory.md "Mass
  // scaling").
  const double scaled_step = three_d && on_demand ? solver.mass_scaling.element_step : 0.0;
  double elastic_fixed = std::numeric_limits<double>::infinity(), elastic_freed = elastic_fixed;
  double unit_contact_fixed = elastic_fixed, unit_contact_freed = elastic_fixed;
  std::string elastic_cause;
  for (const Body& b : bodies) {
    const Material& m = *b.material;
    if (m.model == MaterialModel::Rigid) continue;
    const double transit = b.size / m.pWaveSpeed(scene.geometry.formulation);
    // On demand, a freed element's own bound: in 2D any triangle's (the solver takes it for the
    // whole mesh), in 3D a lone tetrahedron's where the body may crack (docs/theory.md "Stable
    // time step in 3D").
    const bool freed = on_demand && (three_d ? b.fractures : any_fracture);
    const double k =
        freed ? (three_d ? kTetLoneStepPerTransit : kOnDemandStepPerTransit) : step_per_transit;
    (freed && three_d ? elastic_freed : elastic_fixed) =
        std::min(freed && three_d ? elastic_freed : elastic_fixed, k * transit);
    if (!(k * transit >= elastic)) {
      elastic = k * transit;
      elastic_cause = fmt::format(
          "the elements of {} ({}, {}{})", b.name, m.name, formatQuantity(b.size, dim::kLength),
          freed ? (three_d ? ", a lone tetrahedron's bound" : ", a freed triangle's bound") : "");
      cost.dt_key = "materials." + m.name;
    }
    if (!on_demand && b.fractures && m.fracture) {
      const double joint = kJointStepPerTransit * b.size /
                           std::sqrt(m.fracture->penalty_factor * m.stiffness() / m.density);
      if (!(joint >= elastic)) {
        elastic = joint;
        elastic_cause = fmt::format("the pre-inserted joints of {} (penalty factor {:.3g})", b.name,
                                    m.fracture->penalty_factor);
        cost.dt_key = "materials." + m.name + ".fracture.penalty_factor";
      }
    }
    // In 3D the contact's bound on a body that cannot crack is that of its meshed nodes, the free
    // pair's where it may (docs/theory.md "3D contact in the step").
    const double omega_factor =
        three_d && !b.fractures ? contact_omega_factor / kTetMeshContactGain : contact_omega_factor;
    double body_contact =
        altitude_per_size * b.size / (omega_factor * std::sqrt(m.stiffness() / m.density));
    // Pressed by a rigid impactor, the relative mode has this body's term only: the impactor's,
    // which kTetMeshContactGain's deformable steel ball adds, is gone (docs/theory.md "Rigid
    // impactor in 3D"). At the same element size and penalty a side's term goes as 1 / density,
    // so the two sides' omega^2 was this body's times 1 + rho / rho_impactor.
    if (three_d && !b.fractures && rigid_impactor && impactor_density > 0.0)
      body_contact *= std::sqrt(1.0 + m.density / impactor_density);
    unit_contact = std::min(unit_contact, body_contact);
    double& split = b.fractures && three_d ? unit_contact_freed : unit_contact_fixed;
    split = std::min(split, body_contact);
  }
  double limit = elastic;
  std::string cause = elastic_cause;
  if (scene.impactor.present || any_fracture) {
    double factor = solver.contact.penalty_factor;
    const bool automatic = !(factor > 0.0);
    if (automatic) {
      const double ratio = unit_contact / elastic;
      factor = std::isfinite(ratio) ? std::min(1.0, ratio * ratio) : 1.0;
    }
    double contact = unit_contact / std::sqrt(factor);
    if (scaled_step > 0.0 && std::isfinite(elastic_freed)) {
      const double before = elastic;
      elastic = std::min(elastic_fixed, std::max(elastic_freed, scaled_step));
      contact = std::min(unit_contact_fixed / std::sqrt(factor),
                         std::max(unit_contact_freed / std::sqrt(factor), scaled_step));
      if (elastic > before)
        cause += fmt::format(", mass-scaled to {}", formatQuantity(scaled_step, dim::kTime));
    }
    if (std::isfinite(contact)) {
      limit = 1.0 / std::sqrt(1.0 / (elastic * elastic) + 1.0 / (contact * contact));
      if (contact < elastic) {
        cause = fmt::format("the contact penalty (factor {:.3g})", factor);
        cost.dt_key = "solver.contact.penalty_factor";
      } else {
        cause += fmt::format(", with the contact penalty (factor {:.3g}{})", factor,
                             automatic ? ", automatic" : "");
      }
    }
  }
  if (solver.time_step) {
    cost.dt = *solver.time_step;
    cost.dt_cause = "the scene's solver.time_step";
    cost.dt_key = "solver.time_step";
  } else {
    cost.dt = solver.time_step_safety * limit;
    cost.dt_cause = fmt::format("{} x the limit of {}", solver.time_step_safety, cause);
  }
  solver::StepPlan length;
  length.dt = cost.dt;
  length.end_time = solver.end_time;
  cost.steps = solver::stepCount(length);
  cost.frames = solver.output_interval > 0.0
                    ? std::floor(solver.end_time / solver.output_interval) + 1.0
                    : 1.0;
  cost.disk_bytes =
      cost.frames * cost.elements * (three_d ? kTetFrameBytesPerElement : kFrameBytesPerElement);
  if (any_fracture) {
    double eligible = 0.0;
    // The facets of the plies that may crack, in proportion to their share of the thickness.
    const double total = scene.geometry.totalThickness();
    for (std::size_t i = 0; i < bodies.size() && i < scene.geometry.plies.size(); ++i)
      if (bodies[i].fractures) eligible += scene.geometry.plies[i].thickness / total;
    cost.facets = eligible * cost.elements * (three_d ? kFacetsPerTetrahedron : kFacetsPerTriangle);
  }

  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  cost.threads = solver.threads > 0 ? solver.threads : static_cast<int>(cores);
  const int rate_index = cost.threads >= 2 ? 1 : 0;
  // A rigid 3D impactor's tetrahedra are skipped by the element pass (rigid laws, docs/theory.md
  // "Rigid impactor in 3D"): they are meshed and written, but cost no element work.
  const double stepped_elements = three_d && rigid_impactor ? meshed.laminate : cost.elements;
  const double work = stepped_elements * cost.steps;
  if (three_d) {
    cost.wall_seconds_low = cost.wall_seconds_high = work / kTetRate[rate_index];
  } else {
    cost.wall_seconds_low = work / kElasticRate[rate_index];
    cost.wall_seconds_high = work / (any_fracture ? kFracturingRate : kElasticRate)[rate_index];
  }

  solver::StepPlan plan;
  plan.dt = cost.dt;
  plan.end_time = solver.end_time;
  plan.output_interval = solver.output_interval;
  plan.contact_buffer = solver.contact.buffer > 0.0 ? solver.contact.buffer : 0.0;
  if (!(plan.contact_buffer > 0.0)) {
    double smallest = std::numeric_limits<double>::infinity();
    for (const Body& b : bodies) smallest = std::min(smallest, b.size);
    // 2D: a tenth of the smallest triangle's sqrt(A); 3D: of the smallest tetrahedron's
    // cbrt(6 V) (solid3d/tet_contact.hpp).
    const double root = three_d ? kTetSmallestRootVolumePerSize : kSmallestRootAreaPerSize;
    plan.contact_buffer = std::isfinite(smallest) ? 0.1 * root * smallest : 0;
  }
  plan.impactor_speed = scene.impactor.present ? scene.impactor.speed : 0.0;
  plan.step_key = cost.dt_key;
  plan.step_cause = "estimated: " + cost.dt_cause;
  solver::refuseUnrunnable(scene.file, plan,
                           {.max_steps = solver.max_steps, .max_frames = solver.max_frames}, 2.0);
  if (auto w = solver::motionWarning(plan)) cost.warnings.push_back(*w);
  if (cost.wall_seconds_high > kWarnWallSeconds)
    cost.warnings.push_back(fmt::format(
        "the run may take up to {} on {} thread{} (over {}): check solver.end_time and the mesh "
        "sizes",
        formatSeconds(cost.wall_seconds_high), cost.threads, cost.threads == 1 ? "" : "s",
        formatSeconds(kWarnWallSeconds)));
  if (cost.disk_bytes > kWarnDiskBytes)
    cost.warnings.push_back(fmt::format("its frames may take {} of disk (over {})",
                                        formatBytes(cost.disk_bytes), formatBytes(kWarnDiskBytes)));
  if (cost.frames > kWarnFrames)
    cost.warnings.push_back(fmt::format(
        "it writes {} frames (over {}): lengthen solver.output_interval unless each is needed",
        formatCount(cost.frames), formatCount(kWarnFrames)));
  return cost;
}

std::string formatRunCost(const RunCost& c) {
  std::string s;
  s += fmt::format("  {:<10} about {}{}\n", "elements", formatCount(c.elements),
                   c.three_d ? " tetrahedra" : "");
  if (c.facets > 0.0)
    s += fmt::format(
        "  {:<10} about {} {}\n", c.pre_inserted ? "joints" : "facets", formatCount(c.facets),
        c.pre_inserted ? "pre-inserted" : "checked on demand (no joint until one opens)");
  s += fmt::format("  {:<10} about {}, {}\n", "step", formatStep(c.dt), c.dt_cause);
  s += fmt::format("  {:<10} about {}\n", "steps", formatCount(c.steps));
  s += fmt::format("  {:<10} {}, about {}\n", "frames", formatCount(c.frames),
                   formatBytes(c.disk_bytes));
  s += fmt::format(
      "  {:<10} {} on {} thread{} (at the benchmarks' {}{} rate, docs/performance.md)\n",
      "wall time", formatWallRange(c.wall_seconds_low, c.wall_seconds_high), c.threads,
      c.threads == 1 ? "" : "s", c.three_d ? "3D step with contact" : "elastic",
      c.wall_seconds_high > c.wall_seconds_low ? " and fracturing" : "");
  for (const std::string& w : c.warnings) s += "  warning: " + w + "\n";
  return s;
}

}  // namespace fdem::workflows
