// V6 in 3D (VERIFICATION.md): on a distorted tetrahedral mesh a uniform deformation gives every
// tetrahedron the closed-form neo-Hookean stress and the interior nodes no force; held at that
// strain the patch stays at rest, and driven at a uniform velocity gradient it stays affine, with
// the stress of F(t) = I + t L and the work of the driven boundary equal to the stored energy. For
// the linear and the edge-smoothed tetrahedra (docs/theory.md "3D element").
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <stdexcept>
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
constexpr double kSide = 0.004;  // m, the cube's edge
constexpr int kCells = 4;

TetModel distortedCube(TetFormulation formulation) {
  const TetMesh mesh = structuredBoxMesh({kCells, kCells, kCells}, {kSide, kSide, kSide}, 0.2, 5);
  const std::vector<std::int32_t> material(mesh.tets.size() / 4, 0);
  return buildTetModel(mesh.x0, mesh.tets, material, {neoHookeanLaw3(kE, kNu, kRho)}, {}, {},
                       formulation);
}

// The figure's name: the linear tetrahedron's keep the names they had before the smoothed ones.
std::string figure(TetFormulation formulation, const std::string& name) {
  return formulation == TetFormulation::Linear
             ? "v6_3d." + name
             : std::string("v6_3d.") + tetFormulationName(formulation) + "." + name;
}

class V6TetPatch : public ::testing::TestWithParam<TetFormulation> {};

bool onBoundary(const double* x) {
  for (int d = 0; d < 3; ++d)
    if (std::abs(x[d]) < 1e-12 || std::abs(x[d] - kSide) < 1e-12) return true;
  return false;
}

using M3 = std::array<double, 9>;  // row-major

// Closed-form Cauchy stress of the compressible neo-Hookean law (PHYSICS.md section 2),
// sigma = mu/J (F F^T - I) + lambda/2 (J - 1/J) I, in Voigt order xx, yy, zz, xy, yz, zx.
std::array<double, 6> neoHookeanStress(const M3& F) {
  const double lambda = kE * kNu / ((1 + kNu) * (1 - 2 * kNu)), mu = kE / (2 * (1 + kNu));
  const double J = F[0] * (F[4] * F[8] - F[5] * F[7]) - F[1] * (F[3] * F[8] - F[5] * F[6]) +
                   F[2] * (F[3] * F[7] - F[4] * F[6]);
  auto b = [&](int i, int j) {
    return F[3 * i] * F[3 * j] + F[3 * i + 1] * F[3 * j + 1] + F[3 * i + 2] * F[3 * j + 2];
  };
  const double p = 0.5 * lambda * (J - 1 / J);
  return {mu / J * (b(0, 0) - 1) + p, mu / J * (b(1, 1) - 1) + p, mu / J * (b(2, 2) - 1) + p,
          mu / J * b(0, 1),           mu / J * b(1, 2),           mu / J * b(2, 0)};
}

// A general (non-symmetric: stretch, shear and rotation) deformation gradient.
const M3 kF = {1.004, 0.0015, -0.0008, -0.0011, 0.997, 0.0021, 0.0006, -0.0013, 1.0025};

void placeAffine(NodeState& nodes, const M3& F) {
  for (std::size_t i = 0; i < nodes.count(); ++i) {
    const double* X = &nodes.x0[3 * i];
    for (int r = 0; r < 3; ++r)
      nodes.x[3 * i + r] = F[3 * r] * X[0] + F[3 * r + 1] * X[1] + F[3 * r + 2] * X[2];
  }
}

// Largest relative difference of the tetrahedra's stress from the closed form at F.
double stressError(const TetState& tets, const M3& F) {
  const std::array<double, 6> ref = neoHookeanStress(F);
  double scale = 0.0;
  for (double s : ref) scale = std::max(scale, std::abs(s));
  double worst = 0.0;
  for (std::size_t e = 0; e < tets.count(); ++e)
    for (int k = 0; k < 6; ++k)
      worst = std::max(worst, std::abs(tets.stress[6 * e + k] - ref[k]) / scale);
  return worst;
}

TEST_P(V6TetPatch, UniformStrainGivesExactStressAndNoInteriorForce) {
  TetModel model = distortedCube(GetParam());
  placeAffine(model.nodes, kF);
  const TetForceParams params{model.laws, 0.0, {}};
  const ElementForceReport report =
      computeTetForces(params, model.nodes.x, model.nodes.v, model.tets);
  ASSERT_LT(report.first_inverted, 0);
  std::vector<double> f(model.nodes.x.size());
  gatherTetForces(model.incidence, model.tets.nodal_force, f);
  const double stress_error = stressError(model.tets, kF);
  // Interior nodes against the size of one tetrahedron's nodal force, sigma h^2.
  const std::array<double, 6> ref = neoHookeanStress(kF);
  const double h = kSide / kCells, typical = std::abs(ref[0]) * h * h;
  double worst_force = 0.0, boundary_force = 0.0;
  std::size_t interior = 0;
  for (std::size_t i = 0; i < model.nodes.count(); ++i) {
    const double magnitude = std::hypot(f[3 * i], f[3 * i + 1], f[3 * i + 2]);
    if (onBoundary(&model.nodes.x0[3 * i])) {
      boundary_force = std::max(boundary_force, magnitude);
      continue;
    }
    ++interior;
    worst_force = std::max(worst_force, magnitude / typical);
  }
  std::printf(
      "distorted patch, %zu tetrahedra, %zu interior nodes: stress error %.2e, interior "
      "force %.2e of sigma h^2 (boundary up to %.2e)\n",
      model.tets.count(), interior, stress_error, worst_force, boundary_force / typical);
  testing::recordFigure(figure(GetParam(), "stress_error"), stress_error,
                        "fraction of the largest stress");
  testing::recordFigure(figure(GetParam(), "interior_force"), worst_force, "fraction of sigma h^2");
  ASSERT_GT(interior, 20u);
  EXPECT_LT(stress_error, 1e-10);
  EXPECT_LT(worst_force, 1e-10);
  EXPECT_GT(boundary_force / typical, 0.05);  // the boundary carries the load
}

TEST_P(V6TetPatch, HeldUniformStrainStaysAtRest) {
  TetModel model = distortedCube(GetParam());
  placeAffine(model.nodes, kF);
  for (std::size_t i = 0; i < model.nodes.count(); ++i)
    if (onBoundary(&model.nodes.x0[3 * i])) holdNode(model.nodes, i);
  const std::vector<double> start = model.nodes.x;
  const double dt = 0.9 * tetStableTimeStep(model).dt;
  TetSimulation sim(std::move(model), dt);
  for (int s = 0; s < 500; ++s) ASSERT_FALSE(sim.step().has_value());
  double moved = 0.0, speed = 0.0;
  for (std::size_t i = 0; i < start.size(); ++i) {
    moved = std::max(moved, std::abs(sim.model().nodes.x[i] - start[i]));
    speed = std::max(speed, std::abs(sim.model().nodes.v[i]));
  }
  const double h = kSide / kCells;
  std::printf(
      "held at uniform strain for 500 steps: largest motion %.2e h, speed %.2e m/s, "
      "stress error %.2e\n",
      moved / h, speed, stressError(sim.model().tets, kF));
  testing::recordFigure(figure(GetParam(), "held_motion"), moved / h, "fraction of the cell size");
  EXPECT_LT(moved / h, 1e-12);
  EXPECT_LT(stressError(sim.model().tets, kF), 1e-10);
  // Nothing moves, so nothing works: the ledger keeps the initial strain energy.
  EXPECT_NEAR(sim.ledger().strain, sim.ledger().initial_total, 1e-10 * sim.ledger().strain);
  EXPECT_LT(sim.ledger().balanceError(), 1e-12);
}

TEST_P(V6TetPatch, UniformVelocityGradientStaysAffine) {
  TetModel model = distortedCube(GetParam());
  // Every node at v = L X from the start, the boundary driven at it: x(t) = (I + t L) X.
  const double dt = 0.9 * tetStableTimeStep(model).dt;
  const int steps = 400;
  const double duration = steps * dt;
  // A 2 % stretch along x, 1 % shortening along z and a 1.5 % shear over the run.
  M3 L = {0.02, 0.015, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -0.01};
  for (double& l : L) l /= duration;
  for (std::size_t i = 0; i < model.nodes.count(); ++i) {
    const double* X = &model.nodes.x0[3 * i];
    std::array<double, 3> v{};
    for (int r = 0; r < 3; ++r) v[r] = L[3 * r] * X[0] + L[3 * r + 1] * X[1] + L[3 * r + 2] * X[2];
    if (onBoundary(X)) {
      holdNode(model.nodes, i, v);
    } else {
      for (int r = 0; r < 3; ++r) model.nodes.v[3 * i + r] = v[r];
    }
  }
  TetSimulation sim(std::move(model), dt);
  for (int s = 0; s < steps; ++s) ASSERT_FALSE(sim.step().has_value());
  // The stress the last step computed is that of the positions before its move, t = (steps-1) dt.
  const double t = (steps - 1) * dt;
  M3 F = L;
  for (double& l : F) l *= t;
  F[0] += 1;
  F[4] += 1;
  F[8] += 1;
  double off_affine = 0.0;
  const NodeState& n = sim.model().nodes;
  for (std::size_t i = 0; i < n.count(); ++i) {
    const double* X = &n.x0[3 * i];
    for (int r = 0; r < 3; ++r) {
      const double affine =
          X[r] + steps * dt * (L[3 * r] * X[0] + L[3 * r + 1] * X[1] + L[3 * r + 2] * X[2]);
      off_affine = std::max(off_affine, std::abs(n.x[3 * i + r] - affine));
    }
  }
  const double h = kSide / kCells;
  const double stress_error = stressError(sim.model().tets, F);
  const EnergyLedger& ledger = sim.ledger();
  const double work_error = std::abs(ledger.external_work - ledger.strain) / ledger.strain;
  std::printf(
      "uniform velocity gradient over %d steps: off affine %.2e h, stress error %.2e, "
      "boundary work %.6g J against stored %.6g J (%.2e), balance %.2e\n",
      steps, off_affine / h, stress_error, ledger.external_work, ledger.strain, work_error,
      ledger.balanceError());
  testing::recordFigure(figure(GetParam(), "rate_stress_error"), stress_error,
                        "fraction of the largest stress");
  testing::recordFigure(figure(GetParam(), "rate_work_error"), work_error,
                        "fraction of the stored energy");
  EXPECT_LT(off_affine / h, 1e-10);
  EXPECT_LT(stress_error, 1e-9);
  // The kinetic energy is constant (every node keeps its velocity), so the boundary's work is the
  // stored energy up to the trapezoidal rule's O(dt^2) over a smooth loading.
  EXPECT_LT(work_error, 1e-4);
  EXPECT_LT(ledger.balanceError(), 1e-9);
}

TEST_P(V6TetPatch, InvertedOrDegenerateTetrahedraAreNamed) {
  const std::vector<double> x0 = {0, 0, 0, 1e-3, 0, 0, 0, 1e-3, 0, 0, 0, 1e-3};
  const std::vector<std::int32_t> material = {0};
  const std::vector<MaterialLaw> laws = {neoHookeanLaw3(kE, kNu, kRho)};
  // Negatively oriented in the reference configuration: the builder refuses it by index.
  try {
    const std::vector<std::int32_t> flipped = {0, 2, 1, 3};
    buildTetModel(x0, flipped, material, laws, {}, {}, GetParam());
    ADD_FAILURE() << "a negatively oriented tetrahedron was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tetrahedron 0"), std::string::npos) << e.what();
  }
  // Inverted in the current configuration: the step stops before moving anything.
  const std::vector<std::int32_t> tet = {0, 1, 2, 3};
  TetModel model = buildTetModel(x0, tet, material, laws, {}, {}, GetParam());
  model.nodes.x[11] = -0.5e-3;  // node 3 pushed through the opposite face
  const std::vector<double> before = model.nodes.x;
  TetSimulation sim(std::move(model), 1e-9);
  const auto stop = sim.step();
  ASSERT_TRUE(stop.has_value());
  EXPECT_NE(stop->message.find("tetrahedron 0"), std::string::npos) << stop->message;
  EXPECT_EQ(sim.steps(), 0);
  EXPECT_EQ(sim.model().nodes.x, before);
}

INSTANTIATE_TEST_SUITE_P(Formulations, V6TetPatch,
                         ::testing::Values(TetFormulation::Linear, TetFormulation::EdgeSmoothed),
                         formulationName);

}  // namespace
}  // namespace fdem::solver
