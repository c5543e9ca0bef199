// V5 in 3D (VERIFICATION.md): an undamped tetrahedral bar vibrating freely keeps its energy (the
// ledger's balance below 1e-4 of the total, oscillating without drift over many periods); gravity
// and driven dofs are booked as external work; and a run is bitwise the same on 1 and 2 threads.
// For the linear and the edge-smoothed tetrahedra (docs/theory.md "3D element").
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "../common/figures.hpp"
#include "fdem/solver/solid3d/tet_model.hpp"
#include "fdem/solver/solid3d/tet_simulation.hpp"
#include "fdem/solver/solid3d/tet_time_step.hpp"

namespace fdem::solver {

// GoogleTest names a formulation by its name rather than its byte.
void PrintTo(TetFormulation f, std::ostream* os) {
  *os << tetFormulationName(f);
}

namespace {

std::string formulationName(const ::testing::TestParamInfo<TetFormulation>& param) {
  return tetFormulationName(param.param);
}

constexpr double kE = 70e9, kNu = 0.22, kRho = 2500.0;

TetModel glassBox(const std::array<int, 3>& cells, const std::array<double, 3>& size, double jitter,
                  unsigned seed, TetFormulation formulation) {
  const TetMesh mesh = structuredBoxMesh(cells, size, jitter, seed);
  const std::vector<std::int32_t> material(mesh.tets.size() / 4, 0);
  return buildTetModel(mesh.x0, mesh.tets, material, {neoHookeanLaw3(kE, kNu, kRho)}, {}, {},
                       formulation);
}

// The figure's name: the linear tetrahedron's keep the names they had before the smoothed ones.
std::string figure(TetFormulation formulation, const std::string& name) {
  return formulation == TetFormulation::Linear
             ? "v5_3d." + name
             : std::string("v5_3d.") + tetFormulationName(formulation) + "." + name;
}

class V5TetEnergyDrift : public ::testing::TestWithParam<TetFormulation> {};

TEST_P(V5TetEnergyDrift, FreeVibrationOfABar) {
  // A distorted bar 20 x 2 x 2 mm, its ends held, released with the first axial and transverse
  // (y and z) modes' velocities.
  const double length = 0.02;
  TetModel model = glassBox({40, 4, 4}, {length, 0.002, 0.002}, 0.15, 3, GetParam());
  NodeState& nodes = model.nodes;
  for (std::size_t i = 0; i < nodes.count(); ++i) {
    const double x = nodes.x0[3 * i];
    if (x < 1e-12 || x > length - 1e-12) {
      holdNode(nodes, i);
      continue;
    }
    const double s = std::sin(std::numbers::pi * x / length);
    nodes.v[3 * i] = 2.0 * s;
    nodes.v[3 * i + 1] = 5.0 * s;
    nodes.v[3 * i + 2] = -3.0 * s;
  }
  // The lumped masses add up to the bar's: rho V, whatever the distortion.
  double mass = 0.0;
  for (double m : nodes.mass) mass += m;
  EXPECT_NEAR(mass, kRho * length * 0.002 * 0.002, 1e-12 * mass);
  const double dt = 0.5 * tetStableTimeStep(model).dt;
  TetSimulation sim(std::move(model), dt);
  const double e0 = sim.ledger().initial_total;
  double worst = 0.0, worst_late = 0.0, worst_early = 0.0;
  const int steps = 12000;  // ~80 axial periods (7.6 us), ~12 bending periods
  for (int s = 0; s < steps; ++s) {
    ASSERT_FALSE(sim.step().has_value());
    const double err = sim.ledger().balanceError();
    worst = std::max(worst, err);
    if (s < steps / 4) worst_early = std::max(worst_early, err);
    if (s > 3 * steps / 4) worst_late = std::max(worst_late, err);
    // The stored energy equals the work done on the material (no dissipation).
    if (s % 1000 == 0) {
      EXPECT_NEAR(sim.ledger().strain, sim.ledger().internal_work, 1e-4 * e0);
    }
  }
  std::printf(
      "%zu tetrahedra, %d steps of %.3g s: energy balance worst %.2e (first quarter "
      "%.2e, last quarter %.2e)\n",
      sim.model().tets.count(), steps, dt, worst, worst_early, worst_late);
  testing::recordFigure(figure(GetParam(), "balance_worst"), worst, "ledger balance error");
  testing::recordFigure(figure(GetParam(), "balance_first_quarter"), worst_early,
                        "ledger balance error");
  testing::recordFigure(figure(GetParam(), "balance_last_quarter"), worst_late,
                        "ledger balance error");
  EXPECT_LT(worst, 1e-4);
  // No drift: the error late in the run is of the size it had early.
  EXPECT_LT(worst_late, 3.0 * worst_early + 1e-7);
}

TEST_P(V5TetEnergyDrift, GravityAndDrivenDofsAreExternalWork) {
  // A block on a held base, its top pressed down at 0.2 m/s, under a strong gravity: the work of
  // both goes into kinetic and stored energy.
  const double height = 0.004;
  TetModel model = glassBox({4, 4, 8}, {0.002, 0.002, height}, 0.1, 8, GetParam());
  model.gravity = {0.0, 0.0, -2e5};  // m/s^2: its weight stresses the block ~ rho g h = 2 MPa
  for (std::size_t i = 0; i < model.nodes.count(); ++i) {
    const double z = model.nodes.x0[3 * i + 2];
    if (z < 1e-12) holdNode(model.nodes, i);
    if (z > height - 1e-12) holdNode(model.nodes, i, {0.0, 0.0, -0.2});
  }
  const double dt = 0.5 * tetStableTimeStep(model).dt;
  TetSimulation sim(std::move(model), dt);
  double worst = 0.0, offset_early = 0.0;
  const int steps = 4000;
  for (int s = 0; s < steps; ++s) {
    ASSERT_FALSE(sim.step().has_value());
    worst = std::max(worst, sim.ledger().balanceError());
    if (s == steps / 4) offset_early = sim.ledger().total() - sim.ledger().initial_total;
  }
  const EnergyLedger& l = sim.ledger();
  const double offset = l.total() - l.initial_total;
  std::printf(
      "gravity and a driven top: external work %.4g J, stored %.4g J, kinetic %.4g J; "
      "balance %.2e at the end (worst %.2e, early), offset %.3g J at 1/4 of the run, "
      "%.3g J at the end\n",
      l.external_work, l.strain, l.kinetic, l.balanceError(), worst, offset_early, offset);
  testing::recordFigure(figure(GetParam(), "driven_balance"), l.balanceError(),
                        "ledger balance error");
  EXPECT_GT(l.external_work, 0.5 * l.strain);  // the external work is what loads it
  // The sudden start of the driven top and of gravity puts energy into the highest modes in the
  // first steps, where the ledger's O((omega dt)^2) error on it is a large fraction of the little
  // energy there is (the worst, early); the offset made there stays, without drift.
  EXPECT_LT(l.balanceError(), 1e-4);
  EXPECT_LT(std::abs(offset - offset_early), 1e-6 * l.external_work);
}

struct Final {
  std::vector<double> x, v, stress, history;
  double balance = 0;
};

Final runWith(int threads, TetFormulation formulation) {
  omp_set_num_threads(threads);
  // More nodes and tetrahedra than the parallel threshold (parallel.hpp), so both threads work.
  const TetMesh mesh = structuredBoxMesh({24, 10, 10}, {0.012, 0.005, 0.005}, 0.15, 4);
  const std::size_t count = mesh.tets.size() / 4;
  // Glass, with a viscoelastic (Prony) layer through the middle, whose history is updated too.
  std::vector<std::int32_t> material(count, 0);
  for (std::size_t e = 0; e < count; ++e) {
    double z = 0;
    for (int k = 0; k < 4; ++k) z += 0.25 * mesh.x0[3 * mesh.tets[4 * e + k] + 2];
    if (z > 0.002 && z < 0.003) material[e] = 1;
  }
  MaterialLaw pvb;
  pvb.kind = LawKind::Viscoelastic;
  pvb.density = 1100;
  pvb.prony.bulk = 2e9;
  pvb.prony.long_term_shear = 0.69e6;
  pvb.prony.shear = {1e9 - 0.69e6};
  pvb.prony.decay = {12.6};
  TetModel model = buildTetModel(mesh.x0, mesh.tets, material, {neoHookeanLaw3(kE, kNu, kRho), pvb},
                                 {}, {}, formulation);
  model.gravity = {0.0, -9.81e3, 0.0};
  for (std::size_t i = 0; i < model.nodes.count(); ++i) {
    const double* X = &model.nodes.x0[3 * i];
    if (X[0] < 1e-12) holdNode(model.nodes, i);
    if (X[0] > 0.012 - 1e-12) holdDof(model.nodes, i, 1, 0.5);
    for (int d = 0; d < 3; ++d)  // a smooth initial velocity field
      model.nodes.v[3 * i + d] += 0.3 * std::sin(800.0 * X[(d + 1) % 3]);
  }
  const double dt = 0.5 * tetStableTimeStep(model).dt;
  TetSimulation sim(std::move(model), dt);
  for (int s = 0; s < 200; ++s) EXPECT_FALSE(sim.step().has_value());
  // The interlayer's history: per tetrahedron (linear), per smoothing domain (smoothed).
  const TetState& tets = sim.model().tets;
  return {sim.model().nodes.x, sim.model().nodes.v, tets.stress,
          formulation == TetFormulation::Linear ? tets.history : tets.smoothing.history,
          sim.ledger().balanceError()};
}

class TetDeterminism : public ::testing::TestWithParam<TetFormulation> {};

TEST_P(TetDeterminism, OneAndTwoThreadsGiveTheSameBits) {
  const int saved = omp_get_max_threads();
  const Final one = runWith(1, GetParam());
  const Final two = runWith(2, GetParam());
  omp_set_num_threads(saved);
  ASSERT_EQ(one.x.size(), two.x.size());
  EXPECT_EQ(0, std::memcmp(one.x.data(), two.x.data(), one.x.size() * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(one.v.data(), two.v.data(), one.v.size() * sizeof(double)));
  EXPECT_EQ(0,
            std::memcmp(one.stress.data(), two.stress.data(), one.stress.size() * sizeof(double)));
  ASSERT_EQ(one.history.size(), two.history.size());
  EXPECT_EQ(
      0, std::memcmp(one.history.data(), two.history.data(), one.history.size() * sizeof(double)));
  EXPECT_EQ(one.balance, two.balance);
  // The interlayer's history was written: the viscoelastic update ran on both.
  double largest = 0.0;
  for (double h : one.history) largest = std::max(largest, std::abs(h));
  std::printf("%zu history values, largest %.3g Pa; balance %.2e after 200 steps\n",
              one.history.size(), largest, one.balance);
  EXPECT_GT(largest, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Formulations, V5TetEnergyDrift,
                         ::testing::Values(TetFormulation::Linear, TetFormulation::EdgeSmoothed),
                         formulationName);
INSTANTIATE_TEST_SUITE_P(Formulations, TetDeterminism,
                         ::testing::Values(TetFormulation::Linear, TetFormulation::EdgeSmoothed),
                         formulationName);

}  // namespace
}  // namespace fdem::solver
