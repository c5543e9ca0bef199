// Joint elements in the solver: node splitting's topology, the patch test across unbroken joints
// (error of order E/p, falling as p grows), V8 (broken joints dissipate G times their area in the
// ledger), fragments and mass after the break, and V9 (the speed of a running mode-I crack).
// Thread independence with joints is tested on a whole fracturing impact
// (test_fracturing_impact): these models are too small to run in parallel.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <queue>
#include <set>
#include <utility>
#include <vector>

#include "../common/figures.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/solver/fracture/fragments.hpp"
#include "fdem/solver/kernels/element_traits.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/simulation.hpp"
#include "structured.hpp"

namespace fdem::solver {
namespace {

// These tests are of the pre-inserted joints (on-demand ones: test_on_demand.cpp).
const std::string kIntrinsic = "solver: {fracture_insertion: intrinsic}\n";

std::string fracturingGlass(double penalty_factor, const std::string& more = "") {
  return "{E: 70 GPa, nu: 0.22, density: 2500 kg/m3, fracture: {tensile_strength: 45 MPa, "
         "fracture_energy_I: 8 J/m2, penalty_factor: " +
         std::to_string(penalty_factor) + more + "}}";
}

// Flags the cells whose centroid x lies in [x_lo, x_hi) as fracturing.
void flagZone(MeshModel& mesh, double x_lo, double x_hi) {
  for (std::size_t c = 0; c < mesh.cellCount(); ++c) {
    double cx = 0.0;
    for (int k = 0; k < 3; ++k) cx += mesh.x[2 * mesh.cell_nodes[3 * c + k]] / 3.0;
    mesh.cell_fracture[c] = cx >= x_lo && cx < x_hi ? 1 : 0;
  }
}

TEST(NodeSplitting, ZoneElementsOwnTheirNodesAndEveryZoneEdgeHasAJoint) {
  MeshModel mesh = testing::structuredStrip(4e-3, 1e-3, 8, 2);
  flagZone(mesh, 1e-3, 2.5e-3);
  const Scene scene =
      testing::stripScene(4e-3, 1e-3, "plane_strain", kIntrinsic, fracturingGlass(50));
  const SolverModel model = buildModel(scene, mesh);

  std::size_t zone = 0;
  std::set<std::int32_t> continuum_nodes;
  std::map<std::pair<std::int32_t, std::int32_t>, std::vector<std::size_t>> edges;
  for (std::size_t c = 0; c < mesh.cellCount(); ++c) {
    zone += mesh.cell_fracture[c];
    for (int k = 0; k < 3; ++k) {
      const std::int32_t a = mesh.cell_nodes[3 * c + k], b = mesh.cell_nodes[3 * c + (k + 1) % 3];
      if (!mesh.cell_fracture[c]) continuum_nodes.insert(a);
      edges[{std::min(a, b), std::max(a, b)}].push_back(c);
    }
  }
  std::size_t expected_joints = 0;
  for (const auto& [edge, cells] : edges)
    expected_joints +=
        cells.size() == 2 && (mesh.cell_fracture[cells[0]] || mesh.cell_fracture[cells[1]]);
  EXPECT_EQ(model.nodes.count(), 3 * zone + continuum_nodes.size());
  ASSERT_EQ(model.joints.count(), expected_joints);
  EXPECT_GT(expected_joints, 10u);

  const auto& x0 = model.nodes.x0;
  for (std::size_t j = 0; j < model.joints.count(); ++j) {
    const std::int32_t* n = &model.joints.nodes[4 * j];
    // Facing nodes are copies of one mesh node.
    EXPECT_EQ(x0[2 * n[0]], x0[2 * n[3]]);
    EXPECT_EQ(x0[2 * n[0] + 1], x0[2 * n[3] + 1]);
    EXPECT_EQ(x0[2 * n[1]], x0[2 * n[2]]);
    EXPECT_EQ(x0[2 * n[1] + 1], x0[2 * n[2] + 1]);
    // Nodes 0, 1 belong to A, which lies on the left of 0 -> 1; 2, 3 to B on the right.
    for (int side = 0; side < 2; ++side) {
      const std::int32_t e = model.joints.elements[2 * j + side];
      const std::int32_t* en = &model.elements.nodes[3 * e];
      const std::int32_t p = n[side == 0 ? 0 : 3], q = n[side == 0 ? 1 : 2];
      ASSERT_TRUE(std::count(en, en + 3, p) == 1 && std::count(en, en + 3, q) == 1);
      const std::int32_t third =
          en[0] != p && en[0] != q ? en[0] : (en[1] != p && en[1] != q ? en[1] : en[2]);
      const double cross = (x0[2 * q] - x0[2 * p]) * (x0[2 * third + 1] - x0[2 * p + 1]) -
                           (x0[2 * q + 1] - x0[2 * p + 1]) * (x0[2 * third] - x0[2 * p]);
      EXPECT_EQ(cross > 0, side == 0) << "joint " << j;
    }
    EXPECT_EQ(model.joint_materials[model.joints.material[j]].kind, JointKind::Crack);
  }
  // Splitting moves no mass: the nodes carry rho A exactly.
  double mass = 0.0;
  for (double m : model.nodes.mass) mass += m;
  EXPECT_NEAR(mass, 2500.0 * 4e-3 * 1e-3, 1e-15);
  // One fragment while every joint holds.
  std::vector<std::int32_t> fragment;
  EXPECT_EQ(labelFragments(model.nodes.count(), model.elements.nodes, model.joints, fragment), 1u);
}

TEST(NodeSplitting, WeibullStrengthsAreSeededAndFollowTheModulus) {
  MeshModel mesh = testing::structuredStrip(8e-3, 2e-3, 40, 10);
  std::fill(mesh.cell_fracture.begin(), mesh.cell_fracture.end(), 1);
  auto strengths = [&](int seed) {
    const Scene scene = testing::stripScene(
        8e-3, 2e-3, "plane_strain", kIntrinsic,
        fracturingGlass(50, ", weibull_modulus: 6, weibull_seed: " + std::to_string(seed)));
    return buildModel(scene, mesh).joints.strength;
  };
  const std::vector<double> a = strengths(3), again = strengths(3), other = strengths(4);
  EXPECT_EQ(a, again);  // reproducible
  EXPECT_NE(a, other);  // the seed matters
  double mean = 0.0;
  for (double x : a) mean += x / static_cast<double>(a.size());
  // x = (-ln(1 - u))^(1/m) has the mean Gamma(1 + 1/m) = 0.9277 for m = 6.
  EXPECT_NEAR(mean, std::tgamma(1.0 + 1.0 / 6.0), 0.02);
  EXPECT_GT(a.size(), 1000u);
}

// Nodal forces (elements plus joints) at positions x, velocities zero.
std::vector<double> totalForce(SolverModel& m, const std::vector<double>& x) {
  const std::vector<double> zero(x.size(), 0.0);
  ElementForceParams ep{m.laws, m.plane, m.depth, 0.0};
  computeElementForces(ep, x, zero, m.elements);
  std::vector<double> f(x.size(), 0.0), fj(x.size(), 0.0);
  gatherElementForces(m.incidence, m.elements.nodal_force, f);
  if (m.joints.count() > 0) {
    computeJointForces({m.joint_materials, m.depth, 0.0}, x, m.joints);
    gatherElementForces(m.joint_incidence, m.joints.nodal_force, fj);
    for (std::size_t i = 0; i < f.size(); ++i) f[i] += fj[i];
  }
  return f;
}

// Static uniaxial stretch of a strip whose middle third is a fracture zone: the small-strain
// stiffness by central differences of the force kernels, the left edge on rollers, the right
// edge moved by delta. Returns the largest nodal displacement error against the exact uniform
// field, over delta.
double stretchError(double penalty_factor) {
  const double length = 3e-3, height = 1e-3, strain = 1e-6;
  MeshModel mesh = testing::structuredStrip(length, height, 6, 2, 0.15, 7);
  flagZone(mesh, 1e-3, 2e-3);
  const Scene scene = testing::stripScene(length, height, "plane_strain", kIntrinsic,
                                          fracturingGlass(penalty_factor));
  SolverModel model = buildModel(scene, mesh);
  const std::size_t ndof = model.nodes.x0.size();
  const double nu = 0.22, lateral = -nu / (1.0 - nu) * strain;
  // Prescribed: x on the left (0) and right (strain L) edges, y at the bottom-left corner.
  std::vector<int> prescribed(ndof, 0);
  std::vector<double> target(ndof, 0.0);
  for (std::size_t n = 0; n < model.nodes.count(); ++n) {
    const double X = model.nodes.x0[2 * n], Y = model.nodes.x0[2 * n + 1];
    target[2 * n] = strain * X;
    target[2 * n + 1] = lateral * Y;
    if (X < 1e-12 || X > length - 1e-12) prescribed[2 * n] = 1;
    if (X < 1e-12 && Y < 1e-12) prescribed[2 * n + 1] = 1;
  }
  const double eps = 1e-12;
  Eigen::MatrixXd K(ndof, ndof);
  for (std::size_t i = 0; i < ndof; ++i) {
    std::vector<double> xp = model.nodes.x0, xm = model.nodes.x0;
    xp[i] += eps;
    xm[i] -= eps;
    const std::vector<double> fp = totalForce(model, xp), fm = totalForce(model, xm);
    for (std::size_t r = 0; r < ndof; ++r) K(r, i) = -(fp[r] - fm[r]) / (2 * eps);
  }
  std::vector<Eigen::Index> free_dofs, fixed_dofs;
  for (std::size_t i = 0; i < ndof; ++i)
    (prescribed[i] ? fixed_dofs : free_dofs).push_back(static_cast<Eigen::Index>(i));
  Eigen::VectorXd up(fixed_dofs.size());
  for (std::size_t k = 0; k < fixed_dofs.size(); ++k) up(k) = target[fixed_dofs[k]];
  const Eigen::MatrixXd Kff = K(free_dofs, free_dofs), Kfp = K(free_dofs, fixed_dofs);
  const Eigen::VectorXd uf = Kff.fullPivLu().solve(-Kfp * up);
  double worst = 0.0;
  for (std::size_t k = 0; k < free_dofs.size(); ++k)
    worst = std::max(worst, std::abs(uf(k) - target[free_dofs[k]]));
  return worst / (strain * length);
}

TEST(JointPatch, StretchAcrossUnbrokenJointsIsExactUpToEOverP) {
  const double e10 = stretchError(10), e100 = stretchError(100), e1000 = stretchError(1000);
  std::printf("patch test across joints: error/delta = %.3g (p = 10E), %.3g (100E), %.3g (1000E)\n",
              e10, e100, e1000);
  testing::recordFigure("joint_patch.error_p10", e10, "largest nodal error / end displacement");
  testing::recordFigure("joint_patch.error_p100", e100, "largest nodal error / end displacement");
  testing::recordFigure("joint_patch.error_p1000", e1000, "largest nodal error / end displacement");
  // The joints add compliance ~ h / p per joint layer: an error of order E/p...
  EXPECT_LT(e10, 1.0 / 10);
  EXPECT_LT(e100, 1.0 / 100);
  EXPECT_LT(e1000, 1.0 / 1000);
  // ...that falls with p (about 1/p).
  EXPECT_GT(e10 / e100, 5.0);
  EXPECT_GT(e100 / e1000, 5.0);
  EXPECT_GT(e1000, 0.0);
}

// V8: a laterally restrained glass bar pulled at both ends at +-v; the two waves (each 0.75 f_t)
// meet in the middle, where the stress then exceeds f_t: the middle section breaks (and later,
// with the ends still pulling, a second one), and the ledger books G times the broken area.
struct BarResult {
  double fracture = 0.0, expected = 0.0, balance = 0.0, mass_before = 0.0, mass_after = 0.0;
  double worst_joint = 0.0, unbroken = 0.0, joint_sum = 0.0, dt = 0.0;
  std::size_t broken = 0, fragments = 0;
  std::string stop;  // the solver's stop message, empty when it ran to the end
  std::vector<double> x;
};

// `more`: extra fracture keys of the glass; dt_factor > 0: the step as that share of the stable
// limit (else the scene's safety 0.5).
BarResult pullBarApart(const std::string& more = "", double dt_factor = 0.0) {
  // Cells 1 mm long and 0.1 mm high: the zone's other joints lie 1 mm from the middle, farther
  // than the superposed stress travels while the middle joint softens (~50 ns).
  const double cell = 1e-3, length = 4 * cell, height = 2e-4;
  MeshModel mesh = testing::structuredStrip(length, height, 4, 2);
  flagZone(mesh, cell, 2 * cell);  // the column left of the middle: its right edge is x = L/2
  const Scene scene =
      testing::stripScene(length, height, "plane_strain", kIntrinsic, fracturingGlass(50, more));
  SolverModel model = buildModel(scene, mesh);
  const double rho = 2500.0, lambda_ = scene.material("glass").lambda(),
               mu = scene.material("glass").mu();
  const double c_p = std::sqrt((lambda_ + 2 * mu) / rho);
  const double v = 0.75 * 45e6 / (rho * c_p);
  for (std::size_t n = 0; n < model.nodes.count(); ++n) {
    const double X = model.nodes.x0[2 * n];
    model.nodes.fixed[2 * n + 1] = 1;  // uniaxial strain: a 1D bar
    if (X < 1e-12 || X > length - 1e-12) {
      model.nodes.fixed[2 * n] = 1;
      model.nodes.fixed_velocity[2 * n] = X < 1e-12 ? -v : v;
    }
  }
  BarResult r;
  for (double m : model.nodes.mass) r.mass_before += m;
  StableStep limit;
  SimulationSettings settings = settingsFor(scene, model, &limit);
  if (dt_factor > 0.0) settings.dt = dt_factor * limit.dt;
  settings.end_time = 0.8e-6;
  r.dt = settings.dt;
  Simulation sim(std::move(model), settings);
  while (sim.time() < settings.end_time) {
    const auto stop = sim.step();
    if (stop) {
      r.stop = stop->message;
      break;
    }
  }
  const SolverModel& m = sim.model();
  r.fracture = sim.ledger().fracture;
  // Every broken joint did G over its area; the damaged ones what their damage released.
  for (std::size_t j = 0; j < m.joints.count(); ++j) {
    r.joint_sum += m.joints.dissipated[j];
    if (m.joints.broken[j]) {
      r.expected += 8.0 * m.joints.length0[j] * m.depth;
      r.worst_joint =
          std::max(r.worst_joint,
                   std::abs(m.joints.dissipated[j] / (8.0 * m.joints.length0[j] * m.depth) - 1.0));
    } else {
      r.unbroken += m.joints.dissipated[j];
    }
  }
  r.balance = sim.ledger().balanceError();
  r.broken = sim.brokenJoints();
  std::vector<std::int32_t> fragment;
  r.fragments = labelFragments(m.nodes.count(), m.elements.nodes, m.joints, fragment);
  std::vector<double> fragment_mass(r.fragments, 0.0);
  for (std::size_t e = 0; e < m.elements.count(); ++e)
    fragment_mass[fragment[e]] += rho * m.elements.area0[e] * m.depth;
  for (double fm : fragment_mass) r.mass_after += fm;
  r.x = m.nodes.x;
  return r;
}

TEST(V8FractureEnergy, BrokenJointsDissipateGTimesTheirArea) {
  const BarResult r = pullBarApart();
  EXPECT_EQ(r.stop, "");
  std::printf(
      "V8: fracture energy %.6g J/m, G x broken area %.6g J/m (%+.3f %%; worst joint "
      "%.3f %%), in unbroken joints %.3g J/m, balance %.2e, %zu joints broken, %zu "
      "fragments\n",
      r.fracture, r.expected, 100 * (r.fracture / r.expected - 1), 100 * r.worst_joint, r.unbroken,
      r.balance, r.broken, r.fragments);
  testing::recordFigure("v8.fracture", r.fracture, "J/m");
  testing::recordFigure("v8.expected", r.expected, "J/m, G x broken area");
  testing::recordFigure("v8.fracture_error", r.fracture / r.expected - 1.0, "fraction of G x area");
  testing::recordFigure("v8.worst_joint_error", r.worst_joint, "fraction of G h");
  testing::recordFigure("v8.balance", r.balance, "ledger balance error");
  testing::recordFigure("v8.broken", static_cast<double>(r.broken), "joints");
  testing::recordFigure("v8.fragments", static_cast<double>(r.fragments), "fragments");
  ASSERT_GE(r.broken, 2u);      // at least the middle section (two joints, one per row of cells)
  EXPECT_EQ(r.broken % 2, 0u);  // whole sections
  EXPECT_EQ(r.fragments, r.broken / 2 + 1);
  EXPECT_LT(r.worst_joint, 0.005);
  EXPECT_NEAR(r.fracture, r.expected, 0.005 * r.expected);
  EXPECT_NEAR(r.fracture, r.joint_sum, 1e-12 * r.joint_sum);  // the ledger sums the joints
  EXPECT_LT(r.unbroken, 0.01 * r.expected);
  EXPECT_LT(r.balance, 0.01);
  EXPECT_NEAR(r.mass_after, r.mass_before, 1e-14 * r.mass_before);
}

// Hard case: strongly viscous joints (v_v = 2 m/s: the viscous stress reaches f_t at an opening
// rate the bar's break exceeds) at 0.95 x their step limit, 2 (sqrt(1 + zeta^2) - zeta) / omega
// with the dashpot's zeta: the bar breaks, stably, and books G plus the viscous work. (The bound
// is that of a linear dashpot; the one-sided one here ran stably at 2.4 x it, docs/theory.md.)
TEST(V8FractureEnergy, ViscousJointsAreStableNearTheirStepLimit) {
  const BarResult plain = pullBarApart("", 0.95);
  const BarResult viscous = pullBarApart(", viscous_opening_rate: 2 m/s", 0.95);
  std::printf(
      "viscous bar: dt %.3g ns (rate-independent %.3g ns), balance %.2e, %zu joints broken, "
      "fracture %.4g J/m against G x area %.4g J/m\n",
      viscous.dt * 1e9, plain.dt * 1e9, viscous.balance, viscous.broken, viscous.fracture,
      viscous.expected);
  testing::recordFigure("hard.viscous_joints.dt", viscous.dt, "s");
  testing::recordFigure("hard.viscous_joints.dt_rate_independent", plain.dt, "s");
  testing::recordFigure("hard.viscous_joints.balance", viscous.balance, "ledger balance error");
  testing::recordFigure("hard.viscous_joints.fracture_per_g", viscous.fracture / viscous.expected,
                        "fracture / (G x broken area)");
  EXPECT_EQ(plain.stop, "");
  EXPECT_EQ(viscous.stop, "");
  EXPECT_LT(viscous.dt, plain.dt);
  ASSERT_GE(viscous.broken, 2u);
  EXPECT_LT(viscous.balance, 1e-3);
  EXPECT_GT(viscous.fracture, 1.05 * viscous.expected);  // G plus the viscous work
}

// The dashpots shorten the stable limit whichever bound sets it: the elements and joints (no
// contact penalty) or the contact penalty of the zone's self-contact (a stiff one).
TEST(V8FractureEnergy, ViscousJointsShortenTheStepWhateverSetsIt) {
  MeshModel mesh = testing::structuredStrip(4e-3, 2e-4, 4, 2);
  flagZone(mesh, 1e-3, 2e-3);
  auto limits = [&](const std::string& more, double contact_factor) {
    // The scene's contact penalty: the model's elements carry it.
    const std::string solver =
        contact_factor > 0.0
            ? fmt::format(
                  "solver: {{fracture_insertion: intrinsic, contact: {{penalty_factor: {}}}}}\n",
                  contact_factor)
            : std::string(kIntrinsic);
    const Scene scene =
        testing::stripScene(4e-3, 2e-4, "plane_strain", solver, fracturingGlass(50, more));
    return stableTimeStep(buildModel(scene, mesh), contact_factor);
  };
  for (double contact : {0.0, 10.0}) {
    const StableStep plain = limits("", contact);
    const StableStep viscous = limits(", viscous_opening_rate: 2 m/s", contact);
    EXPECT_FALSE(plain.damped);
    EXPECT_TRUE(viscous.damped);
    EXPECT_EQ(plain.contact_controls, contact > 0.0);
    EXPECT_EQ(viscous.contact_controls, contact > 0.0);
    EXPECT_LT(viscous.dt, 0.9 * plain.dt) << contact;
    EXPECT_LT(viscous.elastic_dt, 0.9 * plain.elastic_dt) << contact;
  }
}

// A rate-dependent joint (viscous_opening_rate v_v) opened at a constant rate v_o from closed to
// broken: the joint kernel books G_I plus the viscous stress's work eta v_o o_t over the
// softening range (eta = f_t / v_v), per unit area, and that total is the work of its nodal
// forces (the ledger's trapezoid), whatever the rate.
TEST(V8FractureEnergy, RateDependentJointDissipatesGPlusItsViscousWork) {
  JointParams params;
  params.tensile_strength = 45e6;
  params.cohesion = 45e6;
  params.fracture_energy_I = params.fracture_energy_II = 8.0;
  params.penalty = 50 * 70e9;
  params.length = 0.1e-3;
  params.viscous_opening_rate = 5.0;
  const std::vector<JointMaterial> materials{
      {"glass", JointKind::Crack, jointConstants(params), 0, false, {}, {}}};
  const JointConstants& c = materials[0].constants;
  JointParams plain_params = params;
  plain_params.viscous_opening_rate = 0.0;
  const std::vector<JointMaterial> plain{
      {"glass", JointKind::Crack, jointConstants(plain_params), 0, false, {}, {}}};
  struct Opened {
    JointForceReport report;
    double work = 0.0;  // of the nodal forces, the ledger's trapezoid
  };
  // Opens the joint at `rate` in 4000 equal steps to 1.05 x its full separation.
  auto open = [&](const std::vector<JointMaterial>& m, double rate) {
    JointState joints;
    joints.resize(1);
    joints.nodes = {0, 1, 2, 3};  // A: 0 -> 1 along x; B (2, 3) below it, n = -y
    joints.length0[0] = params.length;
    // Node 0 (0, 0), 1 (h, 0); node 2 (h, -o), 3 (0, -o).
    auto positions = [&](double o) {
      return std::vector<double>{0.0, 0.0, params.length, 0.0, params.length, -o, 0.0, -o};
    };
    const int steps = 4000;
    const double dt = 1.05 * (c.o_p + c.o_t) / rate / steps;
    std::vector<double> x_prev = positions(0.0);
    Opened r;
    for (int k = 1; k <= steps; ++k) {
      const std::vector<double> x = positions(rate * dt * k);
      r.report = computeJointForces({m, 1.0, k * dt, 0.0, x_prev, dt}, x, joints);
      r.work -= r.report.work;
      x_prev = x;
    }
    EXPECT_EQ(joints.broken[0], 1) << rate;
    return r;
  };
  const double area = params.length;
  for (double rate : {0.5, 5.0, 20.0}) {
    const Opened viscous = open(materials, rate), reference = open(plain, rate);
    const double viscous_work = c.viscosity * rate * c.o_t * area;
    const double expected = params.fracture_energy_I * area + viscous_work;
    // What the nodal work and the booked energies differ by: the rate-independent law's own
    // trapezoid (4e-6 of G, the same at every rate).
    const double mismatch = viscous.work - viscous.report.dissipated - viscous.report.stored;
    const double reference_mismatch =
        reference.work - reference.report.dissipated - reference.report.stored;
    std::printf(
        "rate-dependent joint at %.1f m/s: dissipated %.6g J/m, G + eta v o_t = %.6g J/m "
        "(%+.4f %%); nodal work minus booked %.3g J/m (%.3g without the viscosity)\n",
        rate, viscous.report.dissipated, expected, 100 * (viscous.report.dissipated / expected - 1),
        mismatch, reference_mismatch);
    // The step's discretization: the viscous stress switches on and off within one step of
    // 1/4000 of the opening.
    EXPECT_NEAR(viscous.report.dissipated, expected, 2.5e-4 * viscous_work) << rate;
    // The viscous part is booked exactly as its nodal work: it adds nothing to the mismatch.
    EXPECT_NEAR(mismatch, reference_mismatch, 1e-9 * viscous_work) << rate;
  }
}

}  // namespace
}  // namespace fdem::solver

namespace fdem::solver {
namespace {

// V9: a pre-notched glass strip under fixed grips, the mode-I crack's speed.
//
// A 10 x 4 mm strip (structured cells, every edge a joint) is brought to a uniform
// plane-strain tension sigma_yy = 0.6 f_t with sigma_xx = 0 and held by its top and bottom
// edges; then a 2 mm notch is cut from its left end along the mid-height (its joints broken) and
// the crack runs from the notch tip. Under fixed grips a long crack releases the strip's strain
// energy per unit length, G = W H = sigma^2 H (1 - nu^2) / (2E), ~2.4 G_c here, whatever its
// speed (Freund): a continuum crack with a rate-independent G_c has no steady speed below c_R
// and runs up towards it (Freund's 1 - G_c/G = 0.6 c_R is for a crack in an unbounded body,
// not for this strip). What holds the model's crack below c_R is its discreteness: of the G
// released per metre of advance, the broken joints book G_c and the damaged ones beside them
// ~0.35 G_c; the rest (~0.4 G) is left behind the tip as waves and vibrating faces, a share that
// grows with the speed (0.34 G at 1.7 G_c, where the crack runs at 0.79 c_R). So the speed measured
// is the model's, not glass's: 0.83 c_R here, 0.80 c_R on 0.067 mm cells, 0.79 c_R at G = 1.7 G_c.
// Soda-lime glass runs at ~0.48 c_R because its crack micro-branches (micrometre side cracks
// dissipate the excess), far below any mesh a test can afford. On gmsh's Delaunay mesh, where no
// line of edges runs along the strip, the path roughens and branches at the mesh scale, books
// more fracture per metre of advance and runs slower: 0.69-0.76 c_R at 2.4 G_c over cells of
// 0.13-0.067 mm and two mesh realizations, with no trend in the cell size, and faster at higher
// loads (0.80-0.82 c_R at 3.3 G_c): still above the measured range (docs/verification.md, V9).
// With the rate-independent law the tests assert the bug bound (< c_R), the lower limit, the
// straight path on the structured mesh and the rough one on the Delaunay mesh. The measured range
// needs a mechanism that takes the excess at the tip: rate-dependent cohesion (a viscous stress
// while a joint softens, so G rises with the crack speed), whose one parameter is calibrated
// here to glass's speed; the crack then runs at 0.43-0.49 c_R on Delaunay cells of 0.067-0.133 mm.
struct CrackRun {
  std::vector<std::pair<double, double>> tip;  // (t, x): each advance of the furthest broken joint
  double speed = 0.0;                 // m/s, least-squares slope of the tip over [4 mm, L - 2 mm]
  double c_r = 0.0;                   // m/s, the material's Rayleigh speed
  double g_available = 0.0;           // J/m2, stored energy per unit length of strip at the notch
  double g_closed_form = 0.0;         // J/m2, sigma^2 H (1 - nu^2) / (2E) of the continuum
  double kinetic_at_notch = 0.0;      // J/m, what the loading left moving
  double stored_at_notch = 0.0;       // J/m
  double fracture_per_advance = 0.0;  // J/m2, fracture energy booked per metre the tip advanced
  double broken_per_advance = 0.0;    // J/m2, the part booked by the joints that broke
  double path_per_advance = 0.0;      // broken joints' length per metre of advance (1: straight)
  std::size_t on_line = 0, off_line = 0;  // broken joints on the mid-height line, elsewhere
  double cpu_seconds = 0.0;
};

// Rayleigh speed from the Rayleigh equation (2 - xi^2)^2 = 4 sqrt(1 - xi^2) sqrt(1 - k xi^2),
// xi = c/c_s, k = (c_s/c_p)^2 = mu / (lambda + 2 mu), by bisection (the root lies in (0.5, 1)).
double rayleighSpeed(const Material& m) {
  const double k = m.mu() / (m.lambda() + 2 * m.mu());
  auto f = [k](double xi) {
    const double s = xi * xi;
    return (2 - s) * (2 - s) - 4 * std::sqrt(1 - s) * std::sqrt(1 - k * s);
  };
  double lo = 0.5, hi = 1.0;
  for (int i = 0; i < 60; ++i) (f(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
  return 0.5 * (lo + hi) * std::sqrt(m.mu() / m.density);
}

// An unstructured mesh of [0, length] x [0, height] with cells of about `size`: gmsh's Delaunay
// algorithm (its frontal-Delaunay default lays rows of cells parallel to the edges, and a crack
// then runs along one of them as on the structured mesh).
MeshModel delaunayStrip(double length, double height, double size) {
  const std::string text =
      "name: v9\ngeometry: {dimension: 2d, formulation: plane_strain, span: " +
      std::to_string(length) +
      ", plies: [{name: bar, material: glass, thickness: " + std::to_string(height) +
      "}]}\nmesh: {element_size: " + std::to_string(size) +
      ", min_elements_through_ply: 1, algorithm: delaunay, fracture: [{plies: [bar]}], checks: "
      "{downgrade: [cohesive_zone]}}\nmaterials:\n  glass: " +
      fracturingGlass(50) + "\n";
  const Scene scene = parseScene(InputDocument::fromString(text, "v9.yaml"));
  // One mesh file per process: ctest runs this file's tests side by side.
  const auto msh = std::filesystem::temp_directory_path() /
                   ("fdem_test_v9_" + std::to_string(::getpid()) + ".msh");
  preprocess::meshScene(scene, msh);
  MeshModel mesh = readMesh(msh);
  std::filesystem::remove(msh);
  // The mesher places the ply in the scene's frame: move the strip to [0, L] x [0, H].
  double x_min = mesh.x[0], y_min = mesh.x[1];
  for (std::size_t k = 0; k < mesh.x.size(); k += 2) {
    x_min = std::min(x_min, mesh.x[k]);
    y_min = std::min(y_min, mesh.x[k + 1]);
  }
  for (std::size_t k = 0; k < mesh.x.size(); k += 2) {
    mesh.x[k] -= x_min;
    mesh.x[k + 1] -= y_min;
  }
  return mesh;
}

// The mesh edges (node pairs, lower first) on the shortest path along edges between the nodes
// nearest to a and to b (Dijkstra): the notch, straight on the structured mesh, the straightest
// path there is on an unstructured one.
std::set<std::pair<std::int32_t, std::int32_t>> edgePath(const MeshModel& mesh,
                                                         std::array<double, 2> a,
                                                         std::array<double, 2> b) {
  const std::size_t count = mesh.x.size() / 2;
  auto distance = [&](std::size_t i, std::array<double, 2> p) {
    return std::hypot(mesh.x[2 * i] - p[0], mesh.x[2 * i + 1] - p[1]);
  };
  std::size_t from = 0, to = 0;
  for (std::size_t i = 1; i < count; ++i) {
    if (distance(i, a) < distance(from, a)) from = i;
    if (distance(i, b) < distance(to, b)) to = i;
  }
  std::vector<std::vector<std::int32_t>> neighbours(count);
  for (std::size_t c = 0; c < mesh.cellCount(); ++c)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t p = mesh.cell_nodes[3 * c + k], q = mesh.cell_nodes[3 * c + (k + 1) % 3];
      neighbours[p].push_back(q);
      neighbours[q].push_back(p);
    }
  std::vector<double> reach(count, std::numeric_limits<double>::infinity());
  std::vector<std::int32_t> previous(count, -1);
  using Entry = std::pair<double, std::int32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  reach[from] = 0.0;
  queue.emplace(0.0, static_cast<std::int32_t>(from));
  while (!queue.empty()) {
    const auto [d, p] = queue.top();
    queue.pop();
    if (d > reach[p]) continue;
    for (const std::int32_t q : neighbours[p]) {
      const double dq =
          d + std::hypot(mesh.x[2 * p] - mesh.x[2 * q], mesh.x[2 * p + 1] - mesh.x[2 * q + 1]);
      if (dq < reach[q]) {
        reach[q] = dq;
        previous[q] = p;
        queue.emplace(dq, q);
      }
    }
  }
  std::set<std::pair<std::int32_t, std::int32_t>> edges;
  for (auto q = static_cast<std::int32_t>(to); previous[q] >= 0; q = previous[q])
    edges.insert({std::min(q, previous[q]), std::max(q, previous[q])});
  return edges;
}

enum class StripMesh { Structured, Delaunay };

// on_demand: the mesh stays conforming and the notch's facets are opened and broken at once when
// it is cut; the crack then opens facets as their traction reaches the strength.
CrackRun runNotchedStrip(StripMesh kind = StripMesh::Structured, double cell = 0.1e-3,
                         double load = 0.6, double viscous_opening_rate = 0.0,
                         bool on_demand = false) {
  const double length = 10e-3, height = 4e-3, notch = 2e-3;
  MeshModel mesh =
      kind == StripMesh::Structured
          ? testing::structuredStrip(length, height, static_cast<int>(std::lround(length / cell)),
                                     static_cast<int>(std::lround(height / cell)))
          : delaunayStrip(length, height, cell);
  std::fill(mesh.cell_fracture.begin(), mesh.cell_fracture.end(), 1);
  const auto notch_edges = edgePath(mesh, {0.0, 0.5 * height}, {notch, 0.5 * height});
  // Joint nodes are copies of mesh nodes at the same place: find the mesh edge of a joint.
  std::map<std::pair<double, double>, std::int32_t> mesh_node;
  for (std::size_t k = 0; k < mesh.x.size() / 2; ++k)
    mesh_node[{mesh.x[2 * k], mesh.x[2 * k + 1]}] = static_cast<std::int32_t>(k);
  const std::string rate_law =
      viscous_opening_rate > 0.0
          ? ", viscous_opening_rate: " + std::to_string(viscous_opening_rate) + " m/s"
          : std::string();
  const Scene scene =
      testing::stripScene(length, height, "plane_strain",
                          on_demand ? "solver: {fracture_insertion: on_demand}\n" : kIntrinsic,
                          fracturingGlass(50, rate_law));
  const Material& glass = scene.material("glass");
  SolverModel model = buildModel(scene, mesh);
  // On demand, the notch's facets (by where their nodes are: the model numbers them its own way).
  std::set<std::size_t> notch_facets;
  if (on_demand) {
    auto meshNodeOf = [&](std::int32_t node) {
      const auto n = static_cast<std::size_t>(node);
      return mesh_node.at({model.nodes.x0[2 * n], model.nodes.x0[2 * n + 1]});
    };
    for (std::size_t k = 0; k < model.facets.count(); ++k) {
      const auto a = static_cast<std::size_t>(model.facets.element_a[k]);
      const auto& local =
          TriangleTraits::kFacetLocalNodes[static_cast<std::size_t>(model.facets.local_a[k])];
      const std::int32_t p = meshNodeOf(model.elements.nodes[3 * a + local[0]]);
      const std::int32_t q = meshNodeOf(model.elements.nodes[3 * a + local[1]]);
      if (notch_edges.count({std::min(p, q), std::max(p, q)})) notch_facets.insert(k);
    }
    EXPECT_EQ(notch_facets.size(), notch_edges.size());
  }
  auto inNotch = [&](const SolverModel& m, std::size_t j) {
    const std::int32_t* n = &m.joints.nodes[4 * j];
    const std::int32_t p = mesh_node.at({m.nodes.x0[2 * n[0]], m.nodes.x0[2 * n[0] + 1]});
    const std::int32_t q = mesh_node.at({m.nodes.x0[2 * n[1]], m.nodes.x0[2 * n[1] + 1]});
    return notch_edges.count({std::min(p, q), std::max(p, q)}) > 0;
  };
  auto onMidline = [&](const SolverModel& m, std::size_t j) {
    const std::int32_t* n = &m.joints.nodes[4 * j];
    return std::abs(m.nodes.x0[2 * n[0] + 1] - 0.5 * height) < 1e-9 &&
           std::abs(m.nodes.x0[2 * n[1] + 1] - 0.5 * height) < 1e-9;
  };
  auto midX = [&](const SolverModel& m, std::size_t j) {
    const std::int32_t* n = &m.joints.nodes[4 * j];
    return 0.5 * (m.nodes.x0[2 * n[0]] + m.nodes.x0[2 * n[1]]);
  };
  CrackRun r;
  r.c_r = rayleighSpeed(glass);
  const double E = glass.youngs_modulus, nu = glass.poisson_ratio;
  const double sigma = load * glass.fracture->tensile_strength;
  const double strain_y = sigma * (1.0 - nu * nu) / E;
  r.g_closed_form = 0.5 * sigma * strain_y * height;
  // Loading without a wave: the strip starts in homogeneous plane-strain stretching (rate_y, and
  // the contraction rate_x that keeps sigma_xx = 0), an exact motion of the continuum with the
  // grips moving with it; the grips then slow to rest as cos^2 over `settle`, three periods
  // (H/c_p each) of the lowest stretching mode that the symmetric pull excites, which leaves
  // that mode ~1/35 of the amplitude an abrupt stop would (the test checks the strip is at rest).
  const double settle = 3.0 * height / glass.pWaveSpeed(Formulation::PlaneStrain);
  const double rate_y = strain_y / (0.5 * settle), rate_x = -nu / (1.0 - nu) * rate_y;
  const double notch_at = settle + 0.2e-6;
  for (std::size_t n = 0; n < model.nodes.count(); ++n) {
    const double x = model.nodes.x0[2 * n], y = model.nodes.x0[2 * n + 1];
    model.nodes.v[2 * n] = rate_x * (x - 0.5 * length);
    model.nodes.v[2 * n + 1] = rate_y * (y - 0.5 * height);
    if (y > 1e-9 && y < height - 1e-9) continue;
    model.nodes.fixed[2 * n + 1] = 1;
    model.nodes.fixed_velocity[2 * n + 1] = model.nodes.v[2 * n + 1];
  }
  SimulationSettings settings = settingsFor(scene, model);
  Simulation sim(std::move(model), settings);
  const std::clock_t cpu_start = std::clock();
  bool notched = false, notch_opened = !on_demand;
  double fracture_at_notch = 0.0, furthest = notch;
  while (sim.time() < notch_at + 6e-6 && furthest < length - 1.5e-3) {
    SolverModel& m = sim.model();
    if (sim.time() <= settle + settings.dt) {
      const double f =
          std::pow(std::cos(0.5 * std::numbers::pi * std::min(1.0, sim.time() / settle)), 2);
      for (std::size_t n = 0; n < m.nodes.count(); ++n)
        if (m.nodes.fixed[2 * n + 1])
          m.nodes.fixed_velocity[2 * n + 1] = f * rate_y * (m.nodes.x0[2 * n + 1] - 0.5 * height);
    }
    if (!notched && sim.time() >= notch_at) {
      notched = true;  // the notch: its joints broken (break_time stays -1)
      r.kinetic_at_notch = sim.ledger().kinetic;
      r.stored_at_notch = sim.ledger().strain + sim.ledger().joint_stored;
      r.g_available = r.stored_at_notch / (length * m.depth);
      fracture_at_notch = sim.ledger().fracture;
      // On demand: no facet opened under the load; the notch's open at the next step, with a
      // strength next to nothing, and are broken then.
      if (on_demand) {
        EXPECT_EQ(m.joints.count(), 0u) << "the strip cracked before the notch";
      }
      for (std::size_t k : notch_facets) m.facet_strength[k] = 1e-12;
      sim.facetStrengthsChanged();
      for (std::size_t j = 0; j < m.joints.count(); ++j) {
        if (!inNotch(m, j)) continue;
        EXPECT_EQ(m.joints.broken[j], 0) << "the strip cracked before the notch was cut";
        m.joints.broken[j] = 1;
        m.joints.damage[2 * j] = m.joints.damage[2 * j + 1] = 1.0;
      }
    }
    const auto stop = sim.step();
    EXPECT_FALSE(stop.has_value()) << stop->message;
    if (stop) break;
    if (notched && !notch_opened) {
      notch_opened = true;
      SolverModel& opened = sim.model();
      std::size_t cut = 0;
      for (std::size_t j = 0; j < opened.joints.count(); ++j) {
        if (!notch_facets.count(static_cast<std::size_t>(opened.joints.facet[j]))) continue;
        opened.joints.broken[j] = 1;
        opened.joints.damage[2 * j] = opened.joints.damage[2 * j + 1] = 1.0;
        ++cut;
      }
      EXPECT_EQ(cut, notch_facets.size()) << "every notch facet opens at once";
      fracture_at_notch = sim.ledger().fracture;
    }
    // The end of the run: the tip past the fitted part (checked every 100 steps).
    if (notched && sim.steps() % 100 == 0)
      for (std::size_t j = 0; j < sim.model().joints.count(); ++j)
        if (sim.model().joints.broken[j] && sim.model().joints.break_time[j] >= 0.0)
          furthest = std::max(furthest, midX(sim.model(), j));
  }
  r.cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  const JointState& jt = sim.model().joints;
  std::vector<std::pair<double, double>> broken;
  for (std::size_t j = 0; j < jt.count(); ++j) {
    if (!jt.broken[j] || jt.break_time[j] < 0.0) continue;
    broken.emplace_back(jt.break_time[j], midX(sim.model(), j));
    r.broken_per_advance += jt.dissipated[j];
    r.path_per_advance += jt.length0[j];
    ++(onMidline(sim.model(), j) ? r.on_line : r.off_line);
  }
  // The tip is the furthest joint broken so far, wherever the path runs.
  std::sort(broken.begin(), broken.end());
  for (const auto& [t, x] : broken)
    if (r.tip.empty() || x > r.tip.back().second) r.tip.emplace_back(t, x);
  double st = 0, sx = 0, stt = 0, stx = 0;
  int count = 0;
  for (const auto& [t, x] : r.tip) {
    if (x < 4e-3 || x > length - 2e-3) continue;  // past the start-up, before the end
    st += t;
    sx += x;
    stt += t * t;
    stx += t * x;
    ++count;
  }
  if (count >= 5) r.speed = (count * stx - st * sx) / (count * stt - st * st);
  const double advance = r.tip.empty() ? 1.0 : (r.tip.back().second - notch) * sim.model().depth;
  r.broken_per_advance /= advance;
  r.path_per_advance /= advance / sim.model().depth;
  r.fracture_per_advance = (sim.ledger().fracture - fracture_at_notch) / advance;
  return r;
}

// Prints a run and records its figures under `figure` (docs/verification.md, V9).
void printRun(const char* label, const CrackRun& r, const std::string& figure) {
  std::printf(
      "V9 %s: G = %.2f J/m2 = %.2f G_c (continuum %.2f G_c), at rest: kinetic/stored %.1e; %zu "
      "mid-height joints broken, %zu elsewhere, path %.2f x the advance; crack speed %.0f m/s = "
      "%.3f c_R (c_R = %.0f m/s); fracture per metre of advance %.2f J/m2 = %.2f G (%.2f J/m2 "
      "in the broken joints; the rest of G is left in the wake); cpu %.1f s\n",
      label, r.g_available, r.g_available / 8.0, r.g_closed_form / 8.0,
      r.kinetic_at_notch / r.stored_at_notch, r.on_line, r.off_line, r.path_per_advance, r.speed,
      r.speed / r.c_r, r.c_r, r.fracture_per_advance, r.fracture_per_advance / r.g_available,
      r.broken_per_advance, r.cpu_seconds);
  testing::recordFigure(figure + ".g_over_gc", r.g_available / 8.0, "G / G_c");
  testing::recordFigure(figure + ".continuum_g_over_gc", r.g_closed_form / 8.0, "G / G_c");
  testing::recordFigure(figure + ".kinetic_over_stored", r.kinetic_at_notch / r.stored_at_notch,
                        "at the notch");
  testing::recordFigure(figure + ".on_line", static_cast<double>(r.on_line), "joints");
  testing::recordFigure(figure + ".off_line", static_cast<double>(r.off_line), "joints");
  testing::recordFigure(figure + ".path_per_advance", r.path_per_advance, "length / advance");
  testing::recordFigure(figure + ".speed", r.speed, "m/s");
  testing::recordFigure(figure + ".speed_over_cr", r.speed / r.c_r, "c_R");
  testing::recordFigure(figure + ".rayleigh_speed", r.c_r, "m/s");
  testing::recordFigure(figure + ".fracture_per_g", r.fracture_per_advance / r.g_available,
                        "fracture per advance / G");
}

// The loading left the strip nearly at rest (stopping the grips at once would leave ~5 % of the
// stored energy moving; what remains is mostly the lateral contraction, which no grip holds), at
// the energy the case describes (the joints' compliance takes a few per cent off the continuum's
// G at the same grip displacement).
void expectLoadedAtRest(const CrackRun& r) {
  EXPECT_LT(r.kinetic_at_notch, 1e-2 * r.stored_at_notch);
  EXPECT_LT(r.g_available, r.g_closed_form);
  EXPECT_GT(r.g_available, 2.0 * 8.0);
}

// On 0.133 mm structured cells (the size a test affords; 0.1 mm gives 0.83 c_R, 0.067 mm 0.80):
// 0.84 c_R, straight along the mid-height.
TEST(V9CrackSpeed, ModeICrackRunsBelowTheRayleighSpeed) {
  const CrackRun r = runNotchedStrip(StripMesh::Structured, 0.4e-3 / 3);
  printRun("structured", r, "v9.structured");
  expectLoadedAtRest(r);
  ASSERT_GT(r.on_line, 20u) << "the crack did not run";
  EXPECT_LT(r.speed, r.c_r);
  EXPECT_GT(r.speed, 0.4 * r.c_r);
  // A mode-I crack in a uniform field stays on its plane (a joint or two may break where it
  // leaves the strip).
  EXPECT_LE(r.off_line, r.on_line / 20);
}

// The same case on gmsh's Delaunay mesh (0.133 mm cells), where no line of edges runs along the
// strip: the crack roughens and branches at the mesh scale (path 1.29 x the advance), books more
// fracture per metre of advance (0.67 G against 0.53 G) and so leaves less energy behind it, and
// runs slower than on the structured mesh (0.69 c_R against 0.84 c_R; 0.76 against 0.83 on
// 0.1 mm cells), still below c_R.
TEST(V9CrackSpeed, CrackOffTheMeshLinesRoughensAndRunsBelowTheRayleighSpeed) {
  const CrackRun r = runNotchedStrip(StripMesh::Delaunay, 0.4e-3 / 3);
  printRun("Delaunay", r, "v9.delaunay");
  expectLoadedAtRest(r);
  ASSERT_GT(r.tip.size(), 20u) << "the crack did not run";
  EXPECT_LT(r.speed, r.c_r);
  EXPECT_GT(r.speed, 0.4 * r.c_r);
  EXPECT_GT(r.path_per_advance, 1.05);  // the path left the straight line
}

// With rate-dependent cohesion (viscous_opening_rate 10 m/s, the value that puts the crack at
// glass's ~0.48 c_R on these meshes: a calibration, docs/verification.md V9) the crack takes all
// of W H as fracture, none is left behind as waves, and it runs in the measured range. On
// 0.133 mm Delaunay cells, the size a test can afford: 0.1 and 0.067 mm cells gave 0.49 and
// 0.43 c_R (in the range, not converged).
TEST(V9CrackSpeed, TerminalSpeedInTheMeasuredRange) {
  const CrackRun r = runNotchedStrip(StripMesh::Delaunay, 0.133e-3, 0.6, 10.0);
  printRun("Delaunay, rate-dependent", r, "v9.rate_dependent");
  expectLoadedAtRest(r);
  ASSERT_GT(r.tip.size(), 15u) << "the crack did not run";
  EXPECT_GT(r.speed, 0.4 * r.c_r);
  EXPECT_LT(r.speed, 0.65 * r.c_r);
  // The viscous work takes what the rate-independent crack left behind (0.64 G booked there).
  EXPECT_GT(r.fracture_per_advance, 0.9 * r.g_available);
}

// V9 on demand, on Delaunay cells of 0.2, 0.133 and 0.1 mm: no joint until a facet's traction
// reaches the strength, so the crack's speed is the extrinsic law's; below c_R at each size, and
// the mesh dependence printed (docs/verification.md, V9).
TEST(V9CrackSpeed, OnDemandCrackRunsBelowTheRayleighSpeedAtThreeMeshSizes) {
  std::vector<double> speeds;
  for (double cell : {0.2e-3, 0.4e-3 / 3, 0.1e-3}) {
    const CrackRun r = runNotchedStrip(StripMesh::Delaunay, cell, 0.6, 0.0, true);
    printRun(fmt::format("on demand, Delaunay {:.3f} mm", cell * 1e3).c_str(), r,
             fmt::format("v9.on_demand.h{:.0f}um", cell * 1e6));
    // At rest, with the continuum's G: no joint's compliance takes any of it.
    EXPECT_LT(r.kinetic_at_notch, 1e-2 * r.stored_at_notch);
    EXPECT_NEAR(r.g_available / r.g_closed_form, 1.0, 0.02);
    ASSERT_GT(r.tip.size(), 10u) << "the crack did not run on " << cell * 1e3 << " mm cells";
    EXPECT_LT(r.speed, r.c_r);
    EXPECT_GT(r.speed, 0.4 * r.c_r);
    speeds.push_back(r.speed / r.c_r);
  }
  std::printf(
      "V9 on demand: %.3f, %.3f, %.3f c_R on 0.2, 0.133, 0.1 mm cells (change %.1f %%, %.1f %%)\n",
      speeds[0], speeds[1], speeds[2], 100.0 * (speeds[1] / speeds[0] - 1.0),
      100.0 * (speeds[2] / speeds[1] - 1.0));
  testing::recordFigure("v9.on_demand.change_h133um", speeds[1] / speeds[0] - 1.0,
                        "speed change from 0.2 mm");
  testing::recordFigure("v9.on_demand.change_h100um", speeds[2] / speeds[1] - 1.0,
                        "speed change from 0.133 mm");
}

}  // namespace
}  // namespace fdem::solver
