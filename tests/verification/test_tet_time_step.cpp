// V7 in 3D (VERIFICATION.md): the tetrahedra's computed stable step (Lanczos) is within 5 % of
// 2 / omega_max from power iteration on the force kernel itself, below the free-element bound; a
// run at 0.9 x the computed limit stays bounded, at 1.05 x it runs away; for the linear and the
// edge-smoothed tetrahedra, whose softer stiffness has the longer step (docs/theory.md "3D
// element").
#include <gtest/gtest.h>

#include <cmath>
#include <random>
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

// A distorted glass block 4 x 3 x 3 mm, its bottom face held.
TetModel distortedBlock(TetFormulation formulation) {
  const TetMesh mesh = structuredBoxMesh({4, 3, 3}, {0.004, 0.003, 0.003}, 0.2, 11);
  const std::vector<std::int32_t> material(mesh.tets.size() / 4, 0);
  TetModel model = buildTetModel(mesh.x0, mesh.tets, material, {neoHookeanLaw3(70e9, 0.22, 2500.0)},
                                 {}, {}, formulation);
  for (std::int32_t n : nodesWhere(model.nodes, [](const double* x) { return x[2] < 1e-12; }))
    holdNode(model.nodes, static_cast<std::size_t>(n));
  return model;
}

TEST(V7TetTimeStep, ElementMatrixIsTheKernelsTangent) {
  // One distorted tetrahedron: the 12 x 12 matrix against central differences of the kernel's
  // forces, and its six rigid-body modes (zero eigenvalues: K annihilates them).
  const std::vector<double> x0 = {0.0,    0.0,    0.0,    1.1e-3,  0.1e-3, -0.2e-3,
                                  0.2e-3, 0.9e-3, 0.1e-3, 0.15e-3, 0.3e-3, 1.2e-3};
  const std::vector<std::int32_t> nodes = {0, 1, 2, 3}, material = {0};
  TetModel model = buildTetModel(x0, nodes, material, {neoHookeanLaw3(70e9, 0.22, 2500.0)}, {}, {},
                                 TetFormulation::Linear);
  const MaterialLaw& law = model.laws[0];
  const std::array<double, 144> K = tetStiffness(model.tets.inv_ref.data(), model.tets.volume0[0],
                                                 law.neo_hookean.lambda, law.neo_hookean.mu);
  const TetForceParams params{model.laws, 0.0, {}};
  const double eps = 1e-10;
  std::vector<double> zero(12, 0.0), xp(12), xm(12);
  double worst = 0.0, largest = 0.0;
  for (std::size_t j = 0; j < 12; ++j) {
    xp = x0;
    xm = x0;
    xp[j] += eps;
    xm[j] -= eps;
    computeTetForces(params, xp, zero, model.tets);
    const std::vector<double> fp = model.tets.nodal_force;
    computeTetForces(params, xm, zero, model.tets);
    for (std::size_t i = 0; i < 12; ++i) {
      const double column = -(fp[i] - model.tets.nodal_force[i]) / (2 * eps);
      worst = std::max(worst, std::abs(column - K[12 * i + j]));
      largest = std::max(largest, std::abs(K[12 * i + j]));
    }
  }
  // Rigid modes: translations and the small rotations u = w x X.
  double rigid = 0.0;
  for (int mode = 0; mode < 6; ++mode) {
    std::array<double, 12> u{};
    for (int a = 0; a < 4; ++a) {
      const double* X = &x0[3 * a];
      if (mode < 3) {
        u[3 * a + mode] = 1.0e-3;  // as large as the rotations' displacements
      } else {
        double w[3] = {0, 0, 0};
        w[mode - 3] = 1.0;
        u[3 * a] = w[1] * X[2] - w[2] * X[1];
        u[3 * a + 1] = w[2] * X[0] - w[0] * X[2];
        u[3 * a + 2] = w[0] * X[1] - w[1] * X[0];
      }
    }
    for (int i = 0; i < 12; ++i) {
      double ku = 0.0;
      for (int j = 0; j < 12; ++j) ku += K[12 * i + j] * u[j];
      rigid = std::max(rigid, std::abs(ku) / (largest * 1e-3));
    }
  }
  std::printf(
      "12 x 12 stiffness against the kernel's tangent: %.2e of its largest entry; rigid "
      "modes %.2e\n",
      worst / largest, rigid);
  EXPECT_LT(worst / largest, 1e-5);  // central differences at 1e-10 m: ~1e-7 round-off
  EXPECT_LT(rigid, 1e-12);
}

// The figure's name: the linear tetrahedron's keep the names they had before the smoothed ones.
std::string figure(TetFormulation formulation, const std::string& name) {
  return formulation == TetFormulation::Linear
             ? "v7_3d." + name
             : std::string("v7_3d.") + tetFormulationName(formulation) + "." + name;
}

class V7TetStableStep : public ::testing::TestWithParam<TetFormulation> {};

TEST_P(V7TetStableStep, ComputedLimitMatchesPowerIteration) {
  const TetModel model = distortedBlock(GetParam());
  const TetStableStep limit = tetStableTimeStep(model);
  const double omega = tetMaxFrequencyByPowerIteration(model, 4000);
  const double exact = 2.0 / omega;
  const double free_dt = 2.0 / std::sqrt(freeTetOmegaSquared(model));
  std::printf(
      "%zu %s tetrahedra: Lanczos dt limit %.5g s (%d iterations), 2/omega_max by power "
      "iteration %.5g s, ratio %.5f; free-element bound %.5g s (%.3f of the limit)\n",
      model.tets.count(), tetFormulationName(GetParam()), limit.dt, limit.iterations, exact,
      limit.dt / exact, free_dt, free_dt / limit.dt);
  testing::recordFigure(figure(GetParam(), "dt_limit"), limit.dt, "s");
  testing::recordFigure(figure(GetParam(), "dt_ratio"), limit.dt / exact,
                        "computed limit / (2 / omega_max)");
  testing::recordFigure(figure(GetParam(), "free_element_ratio"), free_dt / limit.dt,
                        "free-element bound / computed limit");
  // Lanczos with its residual bound is at or above omega_max; power iteration approaches it from
  // below: the computed limit is the smaller, within 5 %.
  EXPECT_LE(limit.dt, exact * (1.0 + 1e-9));
  EXPECT_GT(limit.dt, 0.95 * exact);
  // The element eigenvalue theorem: no mesh mode is stiffer than the stiffest free element.
  EXPECT_LE(free_dt, limit.dt * (1.0 + 1e-9));
  if (GetParam() == TetFormulation::Linear) return;
  // Smoothed: the softer stiffness has the longer step, and its domains' bound lies between the
  // linear tetrahedra's (what a fragment of one tetrahedron needs, where every domain is its
  // own) and the limit.
  const TetModel linear = distortedBlock(TetFormulation::Linear);
  const double linear_dt = tetStableTimeStep(linear).dt;
  const double linear_free_dt = 2.0 / std::sqrt(freeTetOmegaSquared(linear));
  std::printf(
      "  against linear tetrahedra: limit x %.3f; their free-element bound %.3f of this "
      "limit\n",
      limit.dt / linear_dt, linear_free_dt / limit.dt);
  testing::recordFigure(figure(GetParam(), "dt_over_linear"), limit.dt / linear_dt,
                        "limit / the linear tetrahedra's");
  EXPECT_GT(limit.dt, linear_dt);
  EXPECT_LE(linear_free_dt, free_dt * (1.0 + 1e-9));
}

// Largest energy over a run at dt = factor x the computed limit, relative to the start.
double energyGrowth(double factor, TetFormulation formulation) {
  TetModel model = distortedBlock(formulation);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (std::size_t i = 0; i < model.nodes.v.size(); ++i)
    if (!model.nodes.fixed[i]) model.nodes.v[i] = 0.01 * noise(rng);  // every mode excited
  const double dt = factor * tetStableTimeStep(model).dt;
  TetSimulation sim(std::move(model), dt);
  const double e0 = sim.ledger().kinetic;
  double worst = 0.0;
  for (int s = 0; s < 3000; ++s) {
    if (sim.step()) return INFINITY;  // stopped: inverted or non-finite
    worst = std::max(worst, sim.ledger().kinetic + sim.ledger().strain);
  }
  return worst / e0;
}

TEST_P(V7TetStableStep, StableBelowUnstableAbove) {
  const double below = energyGrowth(0.9, GetParam());
  const double above = energyGrowth(1.05, GetParam());
  std::printf("energy growth over 3000 steps: %.3g at 0.9 x the limit, %.3g at 1.05 x\n", below,
              above);
  testing::recordFigure(figure(GetParam(), "energy_growth_at_0.9"), below,
                        "largest energy / initial");
  EXPECT_LT(below, 2.0);
  EXPECT_GT(above, 1e6);
}

INSTANTIATE_TEST_SUITE_P(Formulations, V7TetStableStep,
                         ::testing::Values(TetFormulation::Linear, TetFormulation::EdgeSmoothed),
                         formulationName);

}  // namespace
}  // namespace fdem::solver
