// On-demand (extrinsic) fracture in the solver (docs/theory.md, "On-demand fracture"): V8 with
// the extrinsic law in mode I, mode II and mixed mode (G per facet and in the ledger), activation
// exactly at the strength under slowly rising tension (and at each facet's own Weibull strength),
// mass kept through the node splits, and an elastic run that stays bitwise the run without
// fracture while no facet reaches its strength, and a fracturing run the contact buffer changes
// no bit of.
#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "../common/figures.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/solver/fracture/fragments.hpp"
#include "fdem/solver/kernels/element_traits.hpp"
#include "fdem/solver/kernels/extrinsic_law.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/simulation.hpp"
#include "small_fracturing.hpp"
#include "structured.hpp"

namespace fdem::solver {
namespace {

constexpr double kRho = 2500.0, kStrength = 45e6, kGI = 8.0, kGII = 16.0;

std::string glass(const std::string& more = "") {
  return "{E: 70 GPa, nu: 0.22, density: 2500 kg/m3, fracture: {tensile_strength: 45 MPa, "
         "fracture_energy_I: 8 J/m2, fracture_energy_II: 16 J/m2" +
         more + "}}";
}

Scene onDemandStrip(double length, double height, const std::string& more = "") {
  return testing::stripScene(length, height, "plane_strain",
                             "solver: {fracture_insertion: on_demand}\n", glass(more));
}

// The facet's unit normal in the reference configuration (A's side, pointing into B).
std::array<double, 2> facetNormal(const SolverModel& m, std::size_t k) {
  const auto a = static_cast<std::size_t>(m.facets.element_a[k]);
  const auto& local =
      TriangleTraits::kFacetLocalNodes[static_cast<std::size_t>(m.facets.local_a[k])];
  const double* p0 = &m.nodes.x0[2 * static_cast<std::size_t>(m.elements.nodes[3 * a + local[0]])];
  const double* p1 = &m.nodes.x0[2 * static_cast<std::size_t>(m.elements.nodes[3 * a + local[1]])];
  const double tx = p1[0] - p0[0], ty = p1[1] - p0[1], l = std::hypot(tx, ty);
  return {ty / l, -tx / l};
}

// The facet's mid-point in the reference configuration.
std::array<double, 2> facetCentre(const SolverModel& m, std::size_t k) {
  const auto a = static_cast<std::size_t>(m.facets.element_a[k]);
  const auto& local =
      TriangleTraits::kFacetLocalNodes[static_cast<std::size_t>(m.facets.local_a[k])];
  std::array<double, 2> centre{0.0, 0.0};
  for (int i : local)
    for (std::size_t d = 0; d < 2; ++d)
      centre[d] += 0.5 * m.nodes.x0[2 * static_cast<std::size_t>(m.elements.nodes[3 * a + i]) + d];
  return centre;
}

// Keeps only the facets `keep` accepts eligible to open.
template <class Keep>
std::size_t restrictFacets(SolverModel& m, Keep&& keep) {
  std::size_t left = 0;
  for (std::size_t k = 0; k < m.facets.count(); ++k) {
    if (m.facet_material[k] < 0) continue;
    if (!keep(k))
      m.facet_material[k] = -1;
    else
      ++left;
  }
  return left;
}

struct Outcome {
  std::string stop;
  std::size_t activated = 0, broken = 0, fragments = 0;
  double fracture = 0, joint_sum = 0, expected = 0, worst_facet = 0, balance = 0;
  double mass_nodes = 0, mass_elements = 0, worst_record_g = 0, activation = 0;
  double activation_share = 0;  // largest activation-state energy over G of a facet
  double max_activation_ratio = 0, min_activation_ratio = 1e300;
  std::vector<JointMode> modes;
};

Outcome run(SolverModel model, const Scene& scene, double end_time, double expected_g,
            double step_scale = 1.0) {
  SimulationSettings settings = settingsFor(scene, model);
  settings.dt *= step_scale;
  settings.end_time = end_time;
  Simulation sim(std::move(model), settings);
  Outcome o;
  while (sim.time() < settings.end_time) {
    const auto stop = sim.step();
    if (stop) {
      o.stop = stop->message;
      break;
    }
  }
  const SolverModel& m = sim.model();
  o.fracture = sim.ledger().fracture;
  o.activation = sim.ledger().activation;
  o.balance = sim.ledger().balanceError();
  o.activated = m.joints.count();
  o.broken = sim.brokenJoints();
  for (std::size_t j = 0; j < m.joints.count(); ++j) {
    const ActivatedJoint& a = m.joints.activation[j];
    o.joint_sum += m.joints.dissipated[j];
    o.worst_record_g = std::max(o.worst_record_g, std::abs(a.fracture_energy / expected_g - 1.0));
    const double area = m.joints.length0[j] * m.depth;
    // The activation state's energy (docs/theory.md): booked when the joint opened, taken back
    // when it broke, so that a broken facet's dissipation is G.
    const double start = 0.5 * a.strength * a.strength / a.stiffness;
    o.activation_share = std::max(o.activation_share, start / a.fracture_energy);
    EXPECT_NEAR(a.start_energy, start * area, 1e-3 * start * area);
    if (m.joints.broken[j]) {
      o.expected += a.fracture_energy * area;
      o.worst_facet = std::max(o.worst_facet,
                               std::abs(m.joints.dissipated[j] / (a.fracture_energy * area) - 1));
      o.modes.push_back(static_cast<JointMode>(m.joints.mode[j]));
    }
  }
  for (double mass : m.nodes.mass) o.mass_nodes += mass;
  for (double mass : m.element_mass) o.mass_elements += mass;
  std::vector<std::int32_t> fragment;
  o.fragments = labelFragments(m.nodes.count(), m.elements.nodes, m.joints, fragment);
  return o;
}

// A strip 4 mm x 0.2 mm in two rows whose mid-line facets (y = 0.1 mm) may open;
// its top and bottom edges are driven apart at +-(v_x, v_y): the two waves meet on the mid-line
// at 1.5 x the strength of the mode they load. Pure mode I pulls in y, pure mode II shears in x
// with every y held, mixed does both.
Outcome separateMidLine(double vx, double vy, bool hold_y, double expected_g,
                        double step_scale = 1.0) {
  const double length = 4e-3, height = 2e-4;
  MeshModel mesh = testing::structuredStrip(length, height, 40, 2);
  std::fill(mesh.cell_fracture.begin(), mesh.cell_fracture.end(), 1);
  const Scene scene = onDemandStrip(length, height);
  SolverModel model = buildModel(scene, mesh);
  const std::size_t eligible = restrictFacets(model, [&](std::size_t k) {
    const auto n = facetNormal(model, k);
    const double x = facetCentre(model, k)[0];
    return std::abs(n[0]) < 1e-9 && std::abs(facetCentre(model, k)[1] - 0.5 * height) < 1e-9 &&
           x > 0.0 && x < length;
  });
  EXPECT_EQ(eligible, 40u);
  for (std::size_t i = 0; i < model.nodes.count(); ++i) {
    const double y = model.nodes.x0[2 * i + 1];
    if (hold_y) model.nodes.fixed[2 * i + 1] = 1;
    if (y < 1e-12 || y > height - 1e-12) {
      const double sign = y < 1e-12 ? -1.0 : 1.0;
      model.nodes.fixed[2 * i] = model.nodes.fixed[2 * i + 1] = 1;
      model.nodes.fixed_velocity[2 * i] = sign * vx;
      model.nodes.fixed_velocity[2 * i + 1] = hold_y ? 0.0 : sign * vy;
    }
  }
  return run(std::move(model), scene, 0.3e-6, expected_g, step_scale);
}

// At the solver's own step (the stable limit times the safety 0.5): each broken facet dissipates
// G to round-off, since the law books the energy along its envelope exactly
// (extrinsicDissipatedEnergy). The balance error is the central difference's, second order in
// the step (balanceFallsAsTheStepSquared): at this step the opened joints' slope is soft (their
// activation state stores up to half of G, docs/theory.md).
// Records under `figure` (docs/verification.md, "On-demand fracture").
void expectExactG(const Outcome& o, const char* label, const std::string& figure) {
  std::printf(
      "%s: %zu facets opened, %zu broken; fracture %.6g J/m, G x broken area "
      "%.6g J/m (%+.3f %%, worst facet's G %.4f %%; activation state up to %.2f %% of G), balance "
      "%.2e, mass %.3e\n",
      label, o.activated, o.broken, o.fracture, o.expected, 100 * (o.fracture / o.expected - 1),
      100 * o.worst_facet, 100 * o.activation_share, o.balance, o.mass_nodes / o.mass_elements - 1);
  testing::recordFigure(figure + ".opened", static_cast<double>(o.activated), "facets");
  testing::recordFigure(figure + ".broken", static_cast<double>(o.broken), "facets");
  testing::recordFigure(figure + ".fracture_error", std::abs(o.fracture / o.expected - 1.0),
                        "|fraction of G x broken area|");
  testing::recordFigure(figure + ".worst_facet_error", o.worst_facet, "fraction of G");
  testing::recordFigure(figure + ".balance", o.balance, "ledger balance error");
  testing::recordFigure(figure + ".mass_error", std::abs(o.mass_nodes / o.mass_elements - 1),
                        "nodal mass / element mass - 1");
  EXPECT_EQ(o.stop, "");
  ASSERT_GT(o.broken, 0u);
  EXPECT_EQ(o.broken, o.activated);  // the whole line
  EXPECT_LT(o.worst_facet, 0.001);
  EXPECT_NEAR(o.fracture, o.expected, 0.001 * o.expected);
  EXPECT_NEAR(o.fracture, o.joint_sum, 1e-12 * o.joint_sum);  // the ledger sums the joints
  EXPECT_LT(o.balance, 0.01);
  EXPECT_NEAR(o.mass_nodes, o.mass_elements, 1e-13 * o.mass_elements);
}

// The same separation at half and a quarter of the solver's step: G stays exact, and the balance
// error falls as dt^2 (a bookkeeping leak would not fall).
void balanceFallsAsTheStepSquared(double vx, double vy, bool hold_y, double g, const char* label,
                                  const std::string& figure) {
  const Outcome half = separateMidLine(vx, vy, hold_y, g, 0.5);
  const Outcome quarter = separateMidLine(vx, vy, hold_y, g, 0.25);
  std::printf("%s: balance %.2e at dt/2, %.2e at dt/4 (ratio %.2f); G %+.4f %%, %+.4f %%\n", label,
              half.balance, quarter.balance, half.balance / quarter.balance,
              100 * (half.fracture / half.expected - 1),
              100 * (quarter.fracture / quarter.expected - 1));
  testing::recordFigure(figure + ".balance_half_step", half.balance, "ledger balance error");
  testing::recordFigure(figure + ".balance_quarter_step", quarter.balance, "ledger balance error");
  EXPECT_EQ(half.stop, "");
  EXPECT_EQ(quarter.stop, "");
  EXPECT_NEAR(half.fracture, half.expected, 0.001 * half.expected);
  EXPECT_NEAR(quarter.fracture, quarter.expected, 0.001 * quarter.expected);
  EXPECT_LT(half.balance, 0.005);
  EXPECT_GT(half.balance / quarter.balance, 3.0);
}

double shearWaveSpeed() {
  return std::sqrt(70e9 / (2 * 1.22) / kRho);
}
double pWaveSpeed() {
  const double nu = 0.22, e = 70e9;
  return std::sqrt(e * (1 - nu) / ((1 + nu) * (1 - 2 * nu)) / kRho);
}

TEST(V8OnDemand, ModeIDissipatesGIPerFacet) {
  const double v = 0.75 * kStrength / (kRho * pWaveSpeed());
  const Outcome o = separateMidLine(0.0, v, false, kGI);
  expectExactG(o, "V8 on demand, mode I", "v8.on_demand.mode_i");
  EXPECT_EQ(o.broken, 40u);  // the whole mid-line
  for (JointMode m : o.modes) EXPECT_EQ(m, JointMode::I);
  EXPECT_LT(o.worst_record_g, 1e-12);  // mode I's facets keep G_I
  balanceFallsAsTheStepSquared(0.0, v, false, kGI, "V8 on demand, mode I", "v8.on_demand.mode_i");
}

TEST(V8OnDemand, ModeIIDissipatesGIIPerFacet) {
  const double v = 0.75 * kStrength / (kRho * shearWaveSpeed());
  const Outcome o = separateMidLine(v, 0.0, true, kGII);
  expectExactG(o, "V8 on demand, mode II", "v8.on_demand.mode_ii");
  EXPECT_EQ(o.broken, 40u);
  for (JointMode m : o.modes) EXPECT_EQ(m, JointMode::II);
  EXPECT_LT(o.worst_record_g, 1e-12);  // mode II's facets keep G_II
}

TEST(V8OnDemand, MixedModeDissipatesTheMixityWeightedG) {
  const double vy = 0.5 * kStrength / (kRho * pWaveSpeed());
  const double vx = 0.5 * kStrength / (kRho * shearWaveSpeed());
  const Outcome o = separateMidLine(vx, vy, false, kGI);
  expectExactG(o, "V8 on demand, mixed mode", "v8.on_demand.mixed");
  // Between G_I and G_II, each facet as its activation's mixity says (checked per facet above).
  EXPECT_GT(o.worst_record_g, 0.05);
  EXPECT_LT(o.worst_record_g, kGII / kGI - 1 - 0.05);
  for (JointMode m : o.modes) EXPECT_EQ(m, JointMode::Mixed);
  balanceFallsAsTheStepSquared(vx, vy, false, kGI, "V8 on demand, mixed mode",
                               "v8.on_demand.mixed");
}

// A laterally restrained bar with a uniform strain rate (ends driven, the initial velocity linear
// in x): the stress rises uniformly, 1 % of f_t in about 30 steps, so the facets open exactly at
// their strength. Returns the activation tractions over each facet's own strength.
struct Activation {
  std::vector<double> ratio;  // t_c / (x_k f_t) per opened facet
  // Per opened facet, its activation load (activationLoad, >= 1 opens) at the end of the step
  // before the one it opened in: under 1 when it opened the first step it reached its strength.
  std::vector<double> load_before;
  std::size_t opened_with_first = 0;  // facets opened in the step the first one did
  std::vector<double> factor;         // x_k of the opened facets
  std::vector<double> all_factor;     // x_k of every eligible facet
  std::size_t broken = 0;
  double stress_at_first = 0;  // mean sigma_xx of the bar in the step the first facet opened
  std::string stop;
};

Activation pullSlowly(const std::string& more, int cells) {
  const double length = 4e-3, height = 0.2e-3;
  MeshModel mesh = testing::structuredStrip(length, height, cells, 2);
  std::fill(mesh.cell_fracture.begin(), mesh.cell_fracture.end(), 1);
  const Scene scene = onDemandStrip(length, height, more);
  SolverModel model = buildModel(scene, mesh);
  Activation a;
  restrictFacets(model, [&](std::size_t k) {
    const auto n = facetNormal(model, k);
    const double x = facetCentre(model, k)[0];
    return std::abs(n[1]) < 1e-9 && x > 0.1 * length && x < 0.9 * length;
  });
  for (std::size_t k = 0; k < model.facets.count(); ++k)
    if (model.facet_material[k] >= 0) a.all_factor.push_back(model.facet_strength[k]);
  const double rate = 200.0;  // 1/s: f_t after 2.3 us, 1 % of it in 23 ns
  for (std::size_t i = 0; i < model.nodes.count(); ++i) {
    const double x = model.nodes.x0[2 * i];
    model.nodes.fixed[2 * i + 1] = 1;
    model.nodes.v[2 * i] = rate * (x - 0.5 * length);
    if (x < 1e-12 || x > length - 1e-12) {
      model.nodes.fixed[2 * i] = 1;
      model.nodes.fixed_velocity[2 * i] = rate * (x - 0.5 * length);
    }
  }
  SimulationSettings settings = settingsFor(scene, model);
  settings.end_time = 4e-6;
  Simulation sim(std::move(model), settings);
  // The criterion as docs/theory.md states it, from the current stresses and positions: the
  // mean of the two elements' stresses on the facet's current plane.
  auto loadOf = [](const SolverModel& m, std::size_t k) {
    const auto ea = static_cast<std::size_t>(m.facets.element_a[k]);
    const auto eb = static_cast<std::size_t>(m.facets.element_b[k]);
    const double* sa = &m.elements.stress[4 * ea];
    const double* sb = &m.elements.stress[4 * eb];
    const double sxx = 0.5 * (sa[0] + sb[0]), syy = 0.5 * (sa[1] + sb[1]);
    const double sxy = 0.5 * (sa[2] + sb[2]);
    const auto& local =
        TriangleTraits::kFacetLocalNodes[static_cast<std::size_t>(m.facets.local_a[k])];
    const double* p0 =
        &m.nodes.x[2 * static_cast<std::size_t>(m.elements.nodes[3 * ea + local[0]])];
    const double* p1 =
        &m.nodes.x[2 * static_cast<std::size_t>(m.elements.nodes[3 * ea + local[1]])];
    const double l = std::hypot(p1[0] - p0[0], p1[1] - p0[1]);
    const double ex = (p1[0] - p0[0]) / l, ey = (p1[1] - p0[1]) / l, nx = ey, ny = -ex;
    const double tnx = sxx * nx + sxy * ny, tny = sxy * nx + syy * ny;
    const JointMaterial& jm = m.joint_materials[static_cast<std::size_t>(m.facet_material[k])];
    const double x = m.facet_strength[k];
    return activationLoad(
        tnx * nx + tny * ny, tnx * ex + tny * ey,
        {jm.strength.tensile * x, jm.strength.cohesion * x, jm.strength.friction});
  };
  std::vector<double> last_load(sim.model().facets.count(), 0.0);
  std::vector<double> load_before_opening(sim.model().facets.count(), -1.0);
  while (sim.time() < settings.end_time) {
    for (std::size_t k = 0; k < last_load.size(); ++k)
      if (sim.model().facet_material[k] >= 0 && sim.model().facet_joint[k] < 0)
        last_load[k] = loadOf(sim.model(), k);
    if (const auto stop = sim.step()) {
      a.stop = stop->message;
      break;
    }
    for (std::size_t k = 0; k < last_load.size(); ++k)
      if (sim.model().facet_joint[k] >= 0 && load_before_opening[k] < 0.0)
        load_before_opening[k] = last_load[k];
    if (a.stress_at_first == 0.0 && sim.model().joints.count() > 0) {
      a.opened_with_first = sim.model().joints.count();
      const ElementState& el = sim.model().elements;
      for (std::size_t e = 0; e < el.count(); ++e) a.stress_at_first += el.stress[4 * e];
      a.stress_at_first /= static_cast<double>(el.count());
    }
  }
  const SolverModel& m = sim.model();
  for (std::size_t j = 0; j < m.joints.count(); ++j) {
    const double x = m.joints.strength[j];
    a.ratio.push_back(m.joints.activation[j].strength / (x * kStrength));
    a.load_before.push_back(load_before_opening[static_cast<std::size_t>(m.joints.facet[j])]);
    a.factor.push_back(x);
  }
  a.broken = sim.brokenJoints();
  return a;
}

TEST(OnDemandActivation, UniformTensionOpensFacetsAtTheStrength) {
  const Activation a = pullSlowly("", 40);
  EXPECT_EQ(a.stop, "");
  ASSERT_GT(a.ratio.size(), 0u);
  const auto [lo, hi] = std::minmax_element(a.ratio.begin(), a.ratio.end());
  std::printf(
      "activation: %zu facets opened at %.5f..%.5f f_t, %zu broke; bar stress then %.5f f_t\n",
      a.ratio.size(), *lo, *hi, a.broken, a.stress_at_first / kStrength);
  testing::recordFigure("activation.opened", static_cast<double>(a.ratio.size()), "facets");
  testing::recordFigure("activation.lowest", *lo, "activation traction / f_t");
  testing::recordFigure("activation.highest", *hi, "activation traction / f_t");
  testing::recordFigure("activation.bar_stress", a.stress_at_first / kStrength,
                        "mean stress / f_t when the first opened");
  EXPECT_GE(*lo, 1.0);
  EXPECT_LT(*hi, 1.01);
  EXPECT_LT(*std::max_element(a.load_before.begin(), a.load_before.end()), 1.0);
  EXPECT_GT(a.broken, 0u);                                      // the bar breaks
  EXPECT_NEAR(a.stress_at_first, kStrength, 0.01 * kStrength);  // it breaks at f_t
}

TEST(OnDemandActivation, WeibullFacetsOpenAtTheirOwnStrength) {
  const Activation a = pullSlowly(", weibull_modulus: 8, weibull_seed: 3", 160);
  EXPECT_EQ(a.stop, "");
  ASSERT_GT(a.ratio.size(), 0u);
  const double weakest = *std::min_element(a.all_factor.begin(), a.all_factor.end());
  const double first = *std::min_element(a.factor.begin(), a.factor.end());
  const auto [lo, hi] = std::minmax_element(a.ratio.begin(), a.ratio.end());
  std::printf(
      "Weibull: %zu facets, weakest %.4f f_t; %zu opened at %.5f..%.5f of their own strength, the "
      "first at %.4f f_t; bar stress then %.4f f_t\n",
      a.all_factor.size(), weakest, a.ratio.size(), *lo, *hi, first, a.stress_at_first / kStrength);
  testing::recordFigure("weibull.facets", static_cast<double>(a.all_factor.size()), "eligible");
  testing::recordFigure("weibull.weakest", weakest, "strength / f_t");
  testing::recordFigure("weibull.opened", static_cast<double>(a.ratio.size()), "facets");
  testing::recordFigure("weibull.lowest", *lo, "activation traction / own strength");
  testing::recordFigure("weibull.highest", *hi, "activation traction / own strength");
  // Each facet opens in the first step its load reaches 1, at the traction it then carries: never
  // under its strength, and one step earlier it was under it (a facet that opens after others
  // have, in their waves, can overshoot by what one step of those waves adds: up to 2 % here).
  EXPECT_GE(*lo, 1.0);
  const double latest_before = *std::max_element(a.load_before.begin(), a.load_before.end());
  std::printf("Weibull: the largest load one step before a facet opened %.6f\n", latest_before);
  testing::recordFigure("weibull.load_before", latest_before, "largest load one step before");
  EXPECT_LT(latest_before, 1.0);
  // Those that opened with the first, while the bar's stress still rose 1 % in 30 steps, within
  // 1 % of their strength.
  ASSERT_GT(a.opened_with_first, 0u);
  double first_step_worst = 0.0;
  for (std::size_t j = 0; j < a.opened_with_first; ++j) {
    EXPECT_LT(a.ratio[j], 1.01) << "joint " << j;
    first_step_worst = std::max(first_step_worst, a.ratio[j]);
  }
  std::printf("Weibull: %zu opened in the first step, at up to %.5f of their strength\n",
              a.opened_with_first, first_step_worst);
  testing::recordFigure("weibull.first_step_worst", first_step_worst,
                        "activation traction / own strength");
  EXPECT_NEAR(first, weakest, 1e-12);  // the weakest facet opens first
  EXPECT_NEAR(a.stress_at_first, weakest * kStrength, 0.01 * weakest * kStrength);
  // The drawn strengths follow P(x) = 1 - exp(-x^m) (Kolmogorov-Smirnov at 1 %).
  std::vector<double> x = a.all_factor;
  std::sort(x.begin(), x.end());
  double d = 0.0;
  const double n = static_cast<double>(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double p = 1.0 - std::exp(-std::pow(x[i], 8.0));
    d = std::max({d, std::abs(p - static_cast<double>(i) / n),
                  std::abs(p - static_cast<double>(i + 1) / n)});
  }
  EXPECT_LT(d, 1.63 / std::sqrt(n));
}

// The small laminate impact, slow enough and strong enough that no facet opens: on demand it is
// bitwise the run without fracture (same mesh, same step, buffer and contact penalty: the
// automatic penalty and the stable limit are chosen for the fragments fracture may make, so
// they differ from an elastic run's by design).
TEST(OnDemandActivation, BelowTheStrengthTheRunIsBitwiseTheElasticOne) {
  std::ifstream in(std::string(FDEM_SOURCE_DIR) + "/tests/data/small_2d.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  };
  replace("tensile_strength: 45 MPa", "tensile_strength: 2 GPa");
  replace("bond: {tensile_strength: 8 MPa", "bond: {tensile_strength: 2 GPa");
  replace("  fracture: false",
          "  time_step: 1 ns\n  contact: {buffer: 0.01 mm, penalty_factor: 10}\n  fracture: false");
  const std::string elastic_text = text;
  replace("  fracture: false", "  fracture: true\n  fracture_insertion: on_demand");
  const auto msh = std::filesystem::temp_directory_path() /
                   ("fdem_test_on_demand_" + std::to_string(::getpid()) + ".msh");
  struct Final {
    std::vector<double> x, v;
    std::size_t joints = 0, couples = 0;
  };
  auto runScene = [&](const std::string& scene_text) {
    const Scene scene = parseScene(InputDocument::fromString(scene_text, "small.yaml"));
    if (!std::filesystem::exists(msh)) preprocess::meshScene(scene, msh);
    SolverModel model = buildModel(scene, readMesh(msh));
    for (std::int32_t n : model.impactor_nodes) model.nodes.x[2 * n + 1] -= 0.099e-3;
    const SimulationSettings settings = settingsFor(scene, model);
    Simulation sim(std::move(model), settings);
    for (int s = 0; s < 1500; ++s) EXPECT_FALSE(sim.step().has_value());
    return Final{sim.model().nodes.x, sim.model().nodes.v, sim.model().joints.count(),
                 sim.couples()};
  };
  omp_set_num_threads(1);
  const Final elastic = runScene(elastic_text);
  const Final on_demand = runScene(text);
  std::filesystem::remove(msh);
  ASSERT_GT(elastic.couples, 0u) << "the ball must touch the plate";
  EXPECT_EQ(on_demand.joints, 0u);
  ASSERT_EQ(elastic.x.size(), on_demand.x.size());
  EXPECT_EQ(0, std::memcmp(elastic.x.data(), on_demand.x.data(), elastic.x.size() * 8));
  EXPECT_EQ(0, std::memcmp(elastic.v.data(), on_demand.v.data(), elastic.v.size() * 8));
}

// A ply's own joints are cracks in glass and tears in an interlayer, by the interlayer's density
// as the report classes plies, not by its material model: a stiff neo-Hookean interlayer (an
// ionoplast-like 1 GPa) tears, so its fracture energy is not booked as glass cracking.
TEST(OnDemandJointKinds, AStiffNeoHookeanInterlayerTears) {
  std::string text = testing::smallFracturingSceneText("on_demand");
  const std::string viscoelastic =
      "    model: viscoelastic\n    density: 1100 kg/m3\n    bulk_modulus: 2 GPa\n"
      "    long_term_shear_modulus: 0.69 MPa\n"
      "    prony: [{shear_modulus: 999.31 MPa, decay_rate: 12.6 1/s}]\n";
  const auto at = text.find(viscoelastic);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, viscoelastic.size(),
               "    E: 1 GPa\n    nu: 0.45\n    density: 1100 kg/m3\n"
               "    fracture: {tensile_strength: 30 MPa, fracture_energy_I: 5000 J/m2}\n");
  const std::string zone = "    - {plies: [outer, inner], radius: 3 mm}\n";
  ASSERT_NE(text.find(zone), std::string::npos);
  text.replace(text.find(zone), zone.size(),
               "    - {plies: [outer, interlayer, inner], radius: 3 mm}\n");
  const Scene scene = parseScene(InputDocument::fromString(text, "stiff_interlayer.yaml"));
  const auto msh = std::filesystem::temp_directory_path() /
                   ("fdem_test_joint_kinds_" + std::to_string(::getpid()) + ".msh");
  preprocess::meshScene(scene, msh);
  const MeshModel mesh = readMesh(msh);
  std::filesystem::remove(msh);
  const SolverModel model = buildModel(scene, mesh);
  std::map<std::string, JointKind> kinds;
  for (const JointMaterial& jm : model.joint_materials) kinds[jm.name] = jm.kind;
  ASSERT_TRUE(kinds.contains("glass") && kinds.contains("pvb") && kinds.contains("glass/pvb"));
  EXPECT_EQ(kinds["glass"], JointKind::Crack);
  EXPECT_EQ(kinds["pvb"], JointKind::Tear);
  EXPECT_EQ(kinds["glass/pvb"], JointKind::Interface);
}

// The small laminate struck at 60 m/s, on demand, for 1500 steps: facets open, nodes split,
// joints break and release, and the crushed zone's pieces meet in contact.
struct SmallImpactFinal {
  std::vector<double> x, v, damage;
  std::vector<std::int32_t> element_nodes;
  std::size_t joints = 0, broken = 0, released = 0;
  std::int64_t detections = 0;
  double balance = 0;
};

SmallImpactFinal runSmallOnDemandImpact(int threads, double buffer_factor = 1.0) {
  const Scene scene = parseScene(InputDocument::fromString(
      testing::smallFracturingSceneText("on_demand"), "small_on_demand.yaml"));
  const auto msh = std::filesystem::temp_directory_path() /
                   ("fdem_test_on_demand_impact_" + std::to_string(::getpid()) + ".msh");
  preprocess::meshScene(scene, msh);
  const MeshModel mesh = readMesh(msh);
  std::filesystem::remove(msh);
  omp_set_num_threads(threads);
  SolverModel model = buildModel(scene, mesh);
  for (std::int32_t n : model.impactor_nodes) {
    model.nodes.x[2 * n + 1] -= 0.099e-3;
    model.nodes.v[2 * n + 1] = -60.0;
  }
  SimulationSettings settings = settingsFor(scene, model);
  settings.contact_buffer *= buffer_factor;
  Simulation sim(std::move(model), settings);
  for (int s = 0; s < 1500; ++s) {
    const auto stop = sim.step();
    EXPECT_FALSE(stop.has_value()) << stop->message;
    if (stop) break;
  }
  omp_set_num_threads(1);
  const SolverModel& m = sim.model();
  SmallImpactFinal out{
      m.nodes.x,          m.nodes.v, m.joints.damage,  m.elements.nodes,           m.joints.count(),
      sim.brokenJoints(), 0,         sim.detections(), sim.ledger().balanceError()};
  for (std::size_t j = 0; j < m.joints.count(); ++j) out.released += m.joints.broken[j] == 2;
  return out;
}

void expectSameBits(const SmallImpactFinal& one, const SmallImpactFinal& two) {
  ASSERT_EQ(one.x.size(), two.x.size());
  EXPECT_EQ(one.joints, two.joints);
  EXPECT_EQ(one.released, two.released);
  EXPECT_EQ(one.element_nodes, two.element_nodes);
  EXPECT_EQ(0, std::memcmp(one.x.data(), two.x.data(), one.x.size() * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(one.v.data(), two.v.data(), one.v.size() * sizeof(double)));
  ASSERT_EQ(one.damage.size(), two.damage.size());
  EXPECT_EQ(0, std::memcmp(one.damage.data(), two.damage.data(), one.damage.size() * 8));
}

// Opening facets, splitting nodes and the joints they add give the same bits on 1 and 2 threads.
TEST(OnDemandActivation, OneAndTwoThreadsGiveTheSameBits) {
  const SmallImpactFinal one = runSmallOnDemandImpact(1), two = runSmallOnDemandImpact(2);
  std::printf(
      "on demand, 1 and 2 threads: %zu facets opened, %zu broken, %zu nodes, balance %.2e\n",
      one.joints, one.broken, one.x.size() / 2, one.balance);
  testing::recordFigure("threads.opened", static_cast<double>(one.joints), "facets");
  testing::recordFigure("threads.broken", static_cast<double>(one.broken), "facets");
  testing::recordFigure("threads.balance", one.balance, "ledger balance error");
  ASSERT_GT(one.broken, 0u) << "the run must open and break facets";
  expectSameBits(one, two);
  EXPECT_LT(one.balance, 0.01);
}

// The contact buffer only says how often the couples are searched for: with 4x the buffer (a
// quarter of the detections) the fracturing run is bitwise the same. Mesh neighbours that a
// crack or a released joint makes a couple are held out while they overlap and paired the step
// they come apart, whenever the next search comes (docs/theory.md, "Contact").
TEST(OnDemandContact, TheBufferChangesNoBit) {
  const SmallImpactFinal base = runSmallOnDemandImpact(1), wide = runSmallOnDemandImpact(1, 4.0);
  std::printf("buffer x1 and x4: %lld and %lld detections, %zu facets opened, %zu released\n",
              static_cast<long long>(base.detections), static_cast<long long>(wide.detections),
              base.joints, base.released);
  ASSERT_GT(base.released, 0u) << "the run must release joints, whose sides then pair";
  ASSERT_LT(wide.detections, base.detections);
  expectSameBits(base, wide);
}

// On demand a fracture zone only says which cells may crack, by their centroids: it does not cut
// the mesh and leaves nothing at its edge. The fracturing small laminate impact (60 m/s, 1500
// steps, cracks up to ~8 mm from the impact) with the glass plies' zone 10 mm wide, 15 mm wide and
// no zone at all (every ply with a fracture section, everywhere: the default) meshes the same
// cells, cracks only well inside the smallest zone, and is bitwise the same run in all three: crack
// length and first crack per ply, and every crack's path (so its flank angles), do not depend on
// the zone, and no crack can run along its edge.
constexpr double kZoneTestSpeed = 40.0;  // m/s
constexpr int kZoneTestSteps = 600;

TEST(OnDemandZones, ZoneRadiusChangesNothingOnceTheZoneHoldsTheCracks) {
  const std::string base = testing::smallFracturingSceneText("on_demand");
  const std::string zone = "    - {plies: [outer, inner], radius: 3 mm}\n";
  ASSERT_NE(base.find(zone), std::string::npos);
  struct Case {
    std::string label, text;
  };
  std::string narrow = base, wide = base, everywhere = base;
  narrow.replace(narrow.find(zone), zone.size(), "    - {plies: [outer, inner], radius: 10 mm}\n");
  wide.replace(wide.find(zone), zone.size(), "    - {plies: [outer, inner], radius: 15 mm}\n");
  everywhere.replace(everywhere.find("  fracture:\n" + zone),
                     std::string("  fracture:\n").size() + zone.size(), "");
  const std::vector<Case> cases = {
      {"zone 10 mm", narrow}, {"zone 15 mm", wide}, {"no zone", everywhere}};
  struct Final {
    std::vector<double> x, v, damage;
    std::size_t cells = 0, eligible = 0, joints = 0;
    double fracture = 0, farthest = 0;
    std::vector<double> length_by_ply, first_by_ply;
  };
  std::vector<Final> out;
  for (const Case& c : cases) {
    const Scene scene = parseScene(InputDocument::fromString(c.text, "zones.yaml"));
    const auto msh = std::filesystem::temp_directory_path() /
                     ("fdem_test_zones_" + std::to_string(::getpid()) + ".msh");
    preprocess::meshScene(scene, msh);
    const MeshModel mesh = readMesh(msh);
    std::filesystem::remove(msh);
    SolverModel model = buildModel(scene, mesh);
    Final f;
    f.cells = model.elements.count();
    for (std::int32_t m : model.facet_material) f.eligible += m >= 0;
    for (std::int32_t n : model.impactor_nodes) {
      model.nodes.x[2 * n + 1] -= 0.099e-3;
      model.nodes.v[2 * n + 1] = -kZoneTestSpeed;
    }
    const SimulationSettings settings = settingsFor(scene, model);
    Simulation sim(std::move(model), settings);
    f.length_by_ply.assign(3, 0.0);
    f.first_by_ply.assign(3, -1.0);
    std::size_t seen = 0;
    for (int step = 0; step < kZoneTestSteps; ++step) {
      const auto stop = sim.step();
      ASSERT_FALSE(stop.has_value()) << c.label << ": " << stop->message;
      const SolverModel& m = sim.model();
      for (; seen < m.joints.count(); ++seen) {
        const auto ply = m.elements.ply[static_cast<std::size_t>(m.joints.elements[2 * seen])];
        if (ply >= 0 && f.first_by_ply[static_cast<std::size_t>(ply)] < 0)
          f.first_by_ply[static_cast<std::size_t>(ply)] = sim.time();
      }
    }
    const SolverModel& m = sim.model();
    f.x = m.nodes.x;
    f.v = m.nodes.v;
    f.damage = m.joints.damage;
    f.joints = m.joints.count();
    f.fracture = sim.ledger().fracture;
    for (std::size_t j = 0; j < m.joints.count(); ++j) {
      const std::size_t k = static_cast<std::size_t>(m.joints.facet[j]);
      f.farthest = std::max(f.farthest, std::abs(facetCentre(m, k)[0]));
      const auto ply = m.elements.ply[static_cast<std::size_t>(m.joints.elements[2 * j])];
      if (ply >= 0 && m.joints.broken[j])
        f.length_by_ply[static_cast<std::size_t>(ply)] += m.joints.length0[j];
    }
    std::printf(
        "%s: %zu cells, %zu facets may open, %zu opened (farthest at |x| = %.3f mm), fracture "
        "%.6g J/m; broken length %.3f / %.3f mm (outer / inner), first crack %.4g / %.4g us\n",
        c.label.c_str(), f.cells, f.eligible, f.joints, 1e3 * f.farthest, f.fracture,
        1e3 * f.length_by_ply[0], 1e3 * f.length_by_ply[2], 1e6 * f.first_by_ply[0],
        1e6 * f.first_by_ply[2]);
    out.push_back(std::move(f));
  }
  testing::recordFigure("zones.opened", static_cast<double>(out[0].joints), "facets");
  testing::recordFigure("zones.fracture", out[0].fracture, "J/m");
  testing::recordFigure("zones.broken_length_outer", out[0].length_by_ply[0], "m");
  testing::recordFigure("zones.broken_length_inner", out[0].length_by_ply[2], "m");
  testing::recordFigure("zones.first_crack_outer", out[0].first_by_ply[0], "s");
  testing::recordFigure("zones.first_crack_inner", out[0].first_by_ply[2], "s");
  ASSERT_GT(out[0].joints, 0u) << "the run must crack";
  EXPECT_LT(out[0].eligible, out[1].eligible);
  EXPECT_LT(out[1].eligible, out[2].eligible);
  // The cracks stay well inside the smallest zone (its edge at 10 mm, elements there of 1.5 mm).
  EXPECT_LT(out[0].farthest, 10e-3 - 1.5e-3);
  for (std::size_t i = 1; i < out.size(); ++i) {
    SCOPED_TRACE(cases[i].label);
    EXPECT_EQ(out[i].cells, out[0].cells);  // the same mesh
    EXPECT_EQ(out[i].joints, out[0].joints);
    EXPECT_EQ(out[i].fracture, out[0].fracture);
    EXPECT_EQ(out[i].length_by_ply, out[0].length_by_ply);
    EXPECT_EQ(out[i].first_by_ply, out[0].first_by_ply);
    ASSERT_EQ(out[i].x.size(), out[0].x.size());
    EXPECT_EQ(0, std::memcmp(out[i].x.data(), out[0].x.data(), out[0].x.size() * sizeof(double)));
    EXPECT_EQ(0, std::memcmp(out[i].v.data(), out[0].v.data(), out[0].v.size() * sizeof(double)));
    ASSERT_EQ(out[i].damage.size(), out[0].damage.size());
    EXPECT_EQ(0, std::memcmp(out[i].damage.data(), out[0].damage.data(),
                             out[0].damage.size() * sizeof(double)));
  }
}

// A broken on-demand joint pressed shut and sticking under friction, turned rigidly by 0.3 rad
// and back: its energy does not change under a rigid turn, so its forces (the exact gradient,
// frame included) do no work. The frame's turn must see the raw opening: with the shifted one
// (the activation offset added, as the faces' penalty sees it) a spurious moment tau x offset
// did work, which a broken face in the ball example's crushed zone turned into 1 J/m.
TEST(OnDemandBrokenFaces, ARigidTurnDoesNoWork) {
  const double h = 1e-4, k = 1e13, offset = 2e-7;
  std::vector<JointMaterial> materials(1);
  materials[0].on_demand = true;
  JointState joints;
  joints.resize(1);
  joints.nodes = {0, 1, 2, 3};  // A: 0 -> 1 along x; B (2, 3) facing it below, n = -y
  joints.length0[0] = h;
  joints.activation.resize(1);
  joints.activation[0].stiffness = k;
  joints.activation[0].opening_offset = offset;
  joints.broken[0] = 1;
  // Raw opening -offset - 1e-7 (shifted: pressed 0.1 um), sliding 10 nm within the stick range.
  const double o = -offset - 1e-7, slide = 1e-8;
  const std::vector<double> rest = {0.0, 0.0, h, 0.0, h + slide, -o, slide, -o};
  auto turned = [&](double angle) {
    std::vector<double> x(8);
    const double c = std::cos(angle), sn = std::sin(angle), cx = 0.5 * h, cy = 0.0;
    for (int n = 0; n < 4; ++n) {
      const double dx = rest[2 * n] - cx, dy = rest[2 * n + 1] - cy;
      x[2 * n] = cx + c * dx - sn * dy;
      x[2 * n + 1] = cy + sn * dx + c * dy;
    }
    return x;
  };
  const double friction = 0.5;
  std::vector<double> x_prev = turned(0.0);
  computeJointForces({materials, 1.0, 0.0, friction}, x_prev, joints);  // the first forces
  const double stored = joints.stored[0];
  ASSERT_GT(stored, 0.0);
  const int steps = 2000;
  double work = 0.0, work_at_most_turned = 0.0;
  for (int q = 1; q <= steps; ++q) {
    const double angle = 0.3 * std::sin(std::numbers::pi * q / steps);
    const std::vector<double> x = turned(angle);
    work += computeJointForces({materials, 1.0, 0.0, friction, x_prev, 1e-9}, x, joints).work;
    if (q == steps / 2) work_at_most_turned = work;
    x_prev = x;
  }
  std::printf(
      "broken face turned by 0.3 rad: stored %.6g J/m, work %.3g J/m at the turn, %.3g J/m back; "
      "friction %.3g J/m\n",
      stored, work_at_most_turned, work, joints.friction[0]);
  EXPECT_EQ(joints.broken[0], 1);  // still pressed: not released
  EXPECT_LT(std::abs(work_at_most_turned), 1e-6 * stored);
  EXPECT_LT(std::abs(work), 1e-6 * stored);
  EXPECT_NEAR(joints.stored[0], stored, 1e-6 * stored);
}

// An activated on-demand joint whose far side turns about the facet's mid-point, as a hinge: one
// end opens and its point breaks, the other end is pressed shut and its point never softens, so the
// joint never breaks by its law while its frame (from the ends' mid-points) turns with the faces.
// In the ball example at 266 us such a joint held two single-element fragments, one flipped over
// against the other with the frame at 7 % of the facet, and pushed their nodes with 1.9 MN/m in one
// step. Past 45 degrees the joint now breaks and is released to general contact, its energy
// accounted for: what it stored is dissipated, nothing is created.
TEST(OnDemandTurnedJoint, BreaksAndIsReleasedPast45Degrees) {
  const double h = 1e-4, k = 1e13, strength = 45e6;
  std::vector<JointMaterial> materials(1);
  materials[0].on_demand = true;
  materials[0].extrinsic = {8.0, 40.0, SofteningKind::Munjiza};
  JointState joints;
  joints.resize(1);
  joints.nodes = {0, 1, 2, 3};  // A: 0 -> 1 along x; B: 2 at 1, 3 at 0, below it (n = -y)
  joints.length0[0] = h;
  joints.activation.resize(1);
  joints.activation[0] = activateJoint(strength, 0.0, k, materials[0].extrinsic);
  joints.input[0] =
      extrinsicStoredEnergy(0.0, 0.0, 0.0, joints.activation[0], SofteningKind::Munjiza) * h;
  // B turned counter-clockwise about the facet's mid-point: its end 0 swings down (open), its
  // end 1 up into A (pressed).
  auto positions = [&](double angle) {
    const double c = 0.5 * h * std::cos(angle), sn = 0.5 * h * std::sin(angle);
    return std::vector<double>{0.0, 0.0, h, 0.0, 0.5 * h + c, sn, 0.5 * h - c, -sn};
  };
  std::vector<double> x_prev = positions(0.0);
  computeJointForces({materials, 1.0, 0.0, 0.5}, x_prev, joints);
  const int steps = 9000;
  const double full_turn = std::numbers::pi / 2.0;
  double largest_stored = 0.0, angle_at_release = -1.0, pressed_damage = -1.0;
  for (int q = 1; q <= steps; ++q) {
    const double angle = full_turn * q / steps;
    const std::vector<double> x = positions(angle);
    computeJointForces({materials, 1.0, 0.0, 0.5, x_prev, 1e-9}, x, joints);
    x_prev = x;
    if (joints.broken[0] == 2) {
      if (angle_at_release < 0.0) angle_at_release = angle;
      continue;
    }
    largest_stored = std::max(largest_stored, joints.stored[0]);
    pressed_damage = joints.damage[1];  // the point near end 1
  }
  const double created = jointEnergyCreated(joints, 0);
  std::printf(
      "hinged on-demand joint: open point's damage %.3g, pressed point's %.3g before the release "
      "at %.2f deg; largest stored %.4g J/m, dissipated %.4g J/m, created %.3g J/m\n",
      joints.damage[0], pressed_damage, angle_at_release * 180.0 / std::numbers::pi, largest_stored,
      joints.dissipated[0], created);
  EXPECT_LT(pressed_damage, 0.5) << "the pressed end must hold: the case is a hinge";
  ASSERT_EQ(joints.broken[0], 2) << "turned 90 degrees against each other, the faces still act";
  // Released once the faces turned 45 degrees against each other, not before.
  EXPECT_GT(angle_at_release, 0.25 * std::numbers::pi - 1e-9);
  EXPECT_LT(angle_at_release, 0.25 * std::numbers::pi + 2.0 * full_turn / steps);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(joints.nodal_force[static_cast<std::size_t>(i)], 0.0);
  // The joint's own account: what went in (work and the activation state) came out as stored,
  // dissipated and friction, to the trapezoid's error.
  EXPECT_LT(std::abs(created), 1e-3 * largest_stored);
}
}  // namespace
}  // namespace fdem::solver
