// V2 in 3D (VERIFICATION.md): the first bending frequency of a simply supported glass plate strip,
// L = 100 mm, h = 4 mm, in cylindrical bending (held across its width: plane strain, E / (1 -
// nu^2)), from free vibration started in the first mode, against the number of cells through the
// thickness, for each tetrahedron formulation: how many a ply needs to be within 3 % (issue 16,
// docs/theory.md "3D element").
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "../common/figures.hpp"
#include "fdem/solver/solid3d/tet_model.hpp"
#include "fdem/solver/solid3d/tet_simulation.hpp"
#include "fdem/solver/solid3d/tet_time_step.hpp"

namespace fdem::solver {
namespace {

constexpr double kE = 70e9, kNu = 0.22, kRho = 2500.0;
constexpr double kLength = 0.1, kThickness = 0.004;

// Euler-Bernoulli: f1 = (pi / 2 L^2) sqrt(E' h^2 / (12 rho)), E' = E / (1 - nu^2).
double eulerBernoulli() {
  const double e = kE / (1 - kNu * kNu);
  return std::numbers::pi / (2 * kLength * kLength) *
         std::sqrt(e * kThickness * kThickness / (12 * kRho));
}

// Timoshenko's beam (shear deformation and rotary inertia, shear coefficient 5/6), the lower root
// of E' r^2 k^4 - rho w^2 - rho r^2 k^2 w^2 (1 + E' / (kappa G)) + rho^2 r^2 w^4 / (kappa G) = 0,
// r^2 = h^2 / 12, for the wavenumber k: with k = pi / L the continuum's answer for this thick a
// strip, 0.3 % below E-B. It is also Mindlin's plate for a simply supported plate's mode of
// wavenumbers (kx, ky), with k^2 = kx^2 + ky^2 (the plate's and the strip's equations coincide).
double timoshenko(double k = std::numbers::pi / kLength) {
  const double e = kE / (1 - kNu * kNu), g = kE / (2 * (1 + kNu)), kappa = 5.0 / 6.0;
  const double r2 = kThickness * kThickness / 12;
  const double a = kRho * kRho * r2 / (kappa * g);
  const double b = -(kRho + kRho * r2 * k * k * (1 + e / (kappa * g)));
  const double c = e * r2 * k * k * k * k;
  const double w2 = (-b - std::sqrt(b * b - 4 * a * c)) / (2 * a);
  return std::sqrt(w2) / (2 * std::numbers::pi);
}

struct PlateResult {
  double frequency = 0;  // Hz
  std::size_t tets = 0;
  std::int64_t steps = 0;
};

// Free vibration released in the first mode: the probe dof moves up, stops at T/4 and comes back
// through zero at T/2, which gives f1.
PlateResult halfPeriod(TetModel model, std::size_t probe_dof) {
  EXPECT_LT(probe_dof, model.nodes.x.size());
  const double dt = 0.9 * tetStableTimeStep(model).dt;
  TetSimulation sim(std::move(model), dt);
  PlateResult r;
  r.tets = sim.model().tets.count();
  double previous = 0.0, previous_t = 0.0;
  bool rising = true;
  while (sim.time() < 2e-3) {
    const auto stop = sim.step();
    EXPECT_FALSE(stop.has_value()) << stop->message;
    if (stop) break;
    const double y = sim.model().nodes.x[probe_dof] - sim.model().nodes.x0[probe_dof];
    if (rising && y < previous) rising = false;
    if (!rising && y <= 0.0) {
      const double t_zero = previous_t + previous / (previous - y) * (sim.time() - previous_t);
      r.frequency = 1.0 / (2.0 * t_zero);
      r.steps = sim.steps();
      return r;
    }
    previous = y;
    previous_t = sim.time();
  }
  ADD_FAILURE() << "no half period within 2 ms";
  return r;
}

// Half the span (the first mode is symmetric about the mid-span), square cells, `through` across
// the thickness (1 or even), 12.5 x that along the half span (13 cells for 1), one across the
// width.
PlateResult firstFrequency(int through, TetFormulation formulation) {
  const int along = through == 1 ? 13 : 25 * through / 2;
  const double cell = kThickness / through, half = 0.5 * kLength;
  const TetMesh mesh = structuredBoxMesh({along, through, 1}, {half, kThickness, cell});
  const std::vector<std::int32_t> material(mesh.tets.size() / 4, 0);
  TetModel model = buildTetModel(mesh.x0, mesh.tets, material, {neoHookeanLaw3(kE, kNu, kRho)}, {},
                                 {}, formulation);
  NodeState& nodes = model.nodes;
  const double mid = 0.5 * kThickness;
  // The mid-span node of the mid-plane; with one cell through the thickness there is no
  // mid-plane, and the top node of the mid-span stands in (the section does not stretch).
  std::int32_t probe = -1;
  for (std::size_t i = 0; i < nodes.count(); ++i) {
    const double* X = &nodes.x0[3 * i];
    holdDof(nodes, i, 2);  // cylindrical bending: no motion across the width
    const bool mid_plane =
        through == 1 ? std::abs(X[1] - kThickness) < 1e-9 : std::abs(X[1] - mid) < 1e-9;
    const bool mid_span = std::abs(X[0] - half) < 1e-9;
    // A simple support on the mid-plane at the end, so that the end rotates freely and the
    // support does not stretch the strip as it bends (with one cell through, on both faces'
    // nodes of the end: still free to rotate); the mid-span section is a symmetry plane.
    if ((mid_plane || through == 1) && X[0] < 1e-9) holdDof(nodes, i, 1);
    if (mid_span) holdDof(nodes, i, 0);
    if (mid_plane && mid_span) probe = static_cast<std::int32_t>(i);
    // Released in the first mode: v = v0 sin(pi x / L) across the whole section.
    if (!nodes.fixed[3 * i + 1])
      nodes.v[3 * i + 1] = 0.1 * std::sin(std::numbers::pi * X[0] / kLength);
  }
  EXPECT_GE(probe, 0);
  return halfPeriod(std::move(model), 3 * static_cast<std::size_t>(probe) + 1);
}

// The same glass as a square plate, L x L x h, simply supported on its four edges (the 3D
// elasticity form of a simple support, a diaphragm: on the edge faces the normal stress is free
// and the tangential and transverse displacements are held, the conditions under which the
// plate's first mode is sin(pi x / L) sin(pi y / L) through the whole thickness); a quarter of
// it, symmetry planes through the centre, cubic cells, `through` (even) across the thickness.
// Mindlin's plate gives f1 as the strip's formula with k = pi sqrt(2) / L.
PlateResult squarePlateFrequency(int through, TetFormulation formulation) {
  const int cells = 25 * through / 2;
  const double q = 0.5 * kLength;
  const TetMesh mesh = structuredBoxMesh({cells, cells, through}, {q, q, kThickness});
  const std::vector<std::int32_t> material(mesh.tets.size() / 4, 0);
  TetModel model = buildTetModel(mesh.x0, mesh.tets, material, {neoHookeanLaw3(kE, kNu, kRho)}, {},
                                 {}, formulation);
  NodeState& nodes = model.nodes;
  std::int32_t probe = -1;  // the centre of the mid-plane
  for (std::size_t i = 0; i < nodes.count(); ++i) {
    const double* X = &nodes.x0[3 * i];
    if (X[0] < 1e-9) {
      holdDof(nodes, i, 1);
      holdDof(nodes, i, 2);
    }
    if (X[1] < 1e-9) {
      holdDof(nodes, i, 0);
      holdDof(nodes, i, 2);
    }
    if (std::abs(X[0] - q) < 1e-9) holdDof(nodes, i, 0);
    if (std::abs(X[1] - q) < 1e-9) holdDof(nodes, i, 1);
    if (std::abs(X[0] - q) < 1e-9 && std::abs(X[1] - q) < 1e-9 &&
        std::abs(X[2] - 0.5 * kThickness) < 1e-9)
      probe = static_cast<std::int32_t>(i);
    if (!nodes.fixed[3 * i + 2])
      nodes.v[3 * i + 2] = 0.1 * std::sin(std::numbers::pi * X[0] / kLength) *
                           std::sin(std::numbers::pi * X[1] / kLength);
  }
  EXPECT_GE(probe, 0);
  return halfPeriod(std::move(model), 3 * static_cast<std::size_t>(probe) + 2);
}

// Measures f1 for each count of cells through the thickness, prints and records it (figures
// v2_3d[.<formulation>].through_<n>.*) and returns the errors against Timoshenko's beam.
template <std::size_t N>
std::array<double, N> measure(TetFormulation formulation, const std::array<int, N>& counts) {
  const double eb = eulerBernoulli(), tim = timoshenko();
  std::printf(
      "simply supported plate strip, %s tetrahedra: Euler-Bernoulli %.1f Hz, Timoshenko "
      "%.1f Hz\n",
      tetFormulationName(formulation), eb, tim);
  testing::recordFigure("v2_3d.euler_bernoulli", eb, "Hz");
  testing::recordFigure("v2_3d.timoshenko", tim, "Hz");
  // The linear tetrahedron's figures keep the names they had before the smoothed ones came.
  const std::string prefix = formulation == TetFormulation::Linear
                                 ? "v2_3d."
                                 : std::string("v2_3d.") + tetFormulationName(formulation) + ".";
  std::array<double, N> error{};
  for (std::size_t k = 0; k < N; ++k) {
    const PlateResult r = firstFrequency(counts[k], formulation);
    error[k] = r.frequency / tim - 1.0;
    std::printf(
        "  %d through the thickness (%zu tetrahedra, %lld steps): f1 %.1f Hz, %+.2f %% "
        "of Timoshenko, %+.2f %% of Euler-Bernoulli\n",
        counts[k], r.tets, static_cast<long long>(r.steps), r.frequency, 100 * error[k],
        100 * (r.frequency / eb - 1));
    const std::string name = prefix + "through_" + std::to_string(counts[k]);
    testing::recordFigure(name + ".frequency", r.frequency, "Hz");
    testing::recordFigure(name + ".error", error[k], "fraction of Timoshenko");
  }
  return error;
}

TEST(V2TetPlate, FirstFrequencyAgainstElementsThroughTheThickness) {
  const std::array<double, 3> error = measure(TetFormulation::Linear, std::array{2, 4, 8});
  // Linear tetrahedra are too stiff in bending, less so with more of them through the thickness
  // (the error falls about 4 x per halving, O(h^2)). Measured: +35 % with 2, +10 % with 4 and
  // +2.6 % with 8, so a ply needs 8 of them through its thickness to be within 3 %: more than the
  // 4 issue 16 allows, hence the edge-smoothed default (docs/theory.md "3D element").
  EXPECT_GT(error[0], error[1]);
  EXPECT_GT(error[1], error[2]);
  EXPECT_GT(error[2], 0.0);
  EXPECT_GT(error[1], 0.03);  // 4 through the thickness is not enough
  EXPECT_LT(error[2], 0.03);  // 8 is
}

TEST(V2TetPlate, EdgeSmoothedIsWithinThreePercentWithTwoThroughTheThickness) {
  const std::array<double, 3> error = measure(TetFormulation::EdgeSmoothed, std::array{1, 2, 4});
  // Measured: +14.4 % with 1 cell through the thickness, +0.67 % with 2, -0.27 % with 4: within
  // 3 % from 2 on, where the linear tetrahedron needs 8 (and is at +35 % with 2).
  EXPECT_GT(error[0], 0.03);  // one cell through a ply is not enough
  EXPECT_LT(std::abs(error[1]), 0.01);
  EXPECT_LT(std::abs(error[2]), 0.01);
  EXPECT_LT(std::abs(error[2]), std::abs(error[1]));
}

// The other two smoothings, measured for the comparison of docs/theory.md "3D element": neither
// is within 3 % with 4 cells through the thickness. Face smoothing is stiff (an interior facet
// averages only two elements), node smoothing soft (it averages ~24 and has soft modes of its own).
TEST(V2TetPlate, FaceAndNodeSmoothedNeedMoreThanFourThroughTheThickness) {
  const std::array<double, 2> face = measure(TetFormulation::FaceSmoothed, std::array{2, 4});
  const std::array<double, 2> node = measure(TetFormulation::NodeSmoothed, std::array{2, 4});
  // Measured: face +20.2 % with 2, +5.3 % with 4; node -15.2 % with 2, -4.5 % with 4.
  EXPECT_GT(face[0], face[1]);
  EXPECT_GT(face[1], 0.03);
  EXPECT_LT(node[0], node[1]);
  EXPECT_LT(node[1], -0.03);
}

// The square plate, with 2 cells through its thickness (7500 tetrahedra on the quarter): the
// edge-smoothed tetrahedra within 3 % of Mindlin's plate where the linear ones are far above.
TEST(V2TetPlate, SquarePlateWithTwoThroughTheThickness) {
  const double mindlin = timoshenko(std::numbers::pi * std::sqrt(2.0) / kLength);
  std::printf("simply supported square plate %.0f x %.0f x %.0f mm: Mindlin %.1f Hz\n",
              1e3 * kLength, 1e3 * kLength, 1e3 * kThickness, mindlin);
  testing::recordFigure("v2_3d.square.mindlin", mindlin, "Hz");
  double error[2] = {0, 0};
  const TetFormulation formulations[2] = {TetFormulation::Linear, TetFormulation::EdgeSmoothed};
  for (int k = 0; k < 2; ++k) {
    const PlateResult r = squarePlateFrequency(2, formulations[k]);
    error[k] = r.frequency / mindlin - 1.0;
    std::printf(
        "  %s, 2 through the thickness (%zu tetrahedra, %lld steps): f1 %.1f Hz, %+.2f %%\n",
        tetFormulationName(formulations[k]), r.tets, static_cast<long long>(r.steps), r.frequency,
        100 * error[k]);
    testing::recordFigure(
        std::string("v2_3d.square.") + tetFormulationName(formulations[k]) + ".through_2.error",
        error[k], "fraction of Mindlin");
  }
  // Measured: linear +27.8 %, edge-smoothed -1.6 % (from the eigenvalues of the same meshes; on
  // cells half as long in the plane, -2.5 %; with 4 through, -0.2 %).
  EXPECT_GT(error[0], 0.2);
  EXPECT_LT(std::abs(error[1]), 0.03);
}

}  // namespace
}  // namespace fdem::solver
