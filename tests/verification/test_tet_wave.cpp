// V1 in 3D (VERIFICATION.md): a velocity step on the end of a tetrahedral bar. Laterally confined
// it sends a P wave at c_P = sqrt((lambda + 2 mu) / rho), free it sends the thin bar's
// c0 = sqrt(E / rho), and a transverse step sends an S wave at c_S = sqrt(mu / rho); the stress
// behind each front jumps by rho c v0. For the linear and the edge-smoothed tetrahedra
// (docs/theory.md "3D element").
#include <gtest/gtest.h>

#include <cmath>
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

constexpr double kE = 70e9, kNu = 0.22, kRho = 2500.0, kV0 = 1.0;
constexpr double kLength = 0.1, kCell = 0.25e-3;  // m: 400 cells along the bar
constexpr double kStation = 0.05;                 // m, where the arrival is timed

enum class Wave { ConfinedP, ThinBar, Shear };

struct WaveResult {
  double speed = 0;          // m/s, from the arrival of half the step at the station
  double stress_jump = 0;    // Pa, mean stress behind the front (its magnitude)
  double balance = 0;        // ledger balance error at the end of the run
  double worst_balance = 0;  // and its worst over the run
  double two_station = 0;    // m/s, from the arrivals at the station and at half its distance
};

WaveResult runVelocityStep(Wave wave, double duration, TetFormulation formulation) {
  const double side = 2 * kCell;  // a 0.5 x 0.5 mm section, 2 x 2 cells
  const TetMesh mesh = structuredBoxMesh({400, 2, 2}, {kLength, side, side});
  const std::vector<std::int32_t> material(mesh.tets.size() / 4, 0);
  TetModel model = buildTetModel(mesh.x0, mesh.tets, material, {neoHookeanLaw3(kE, kNu, kRho)}, {},
                                 {}, formulation);
  NodeState& nodes = model.nodes;
  const int drive = wave == Wave::Shear ? 1 : 0;  // the component the end moves in
  for (std::size_t i = 0; i < nodes.count(); ++i) {
    const double* X = &nodes.x0[3 * i];
    const bool end = X[0] < 1e-12;
    const bool y_face = std::abs(X[1]) < 1e-12 || std::abs(X[1] - side) < 1e-12;
    const bool z_face = std::abs(X[2]) < 1e-12 || std::abs(X[2] - side) < 1e-12;
    if (end) holdDof(nodes, i, drive, kV0);
    switch (wave) {
      case Wave::ConfinedP:  // rollers on the sides: uniaxial strain
        if (y_face) holdDof(nodes, i, 1);
        if (z_face) holdDof(nodes, i, 2);
        break;
      case Wave::ThinBar:  // free sides: uniaxial stress, the end free to contract
        break;
      case Wave::Shear:
        // A plane S wave u_y(x, t): the sides carry sigma_xy along x (held: u_x = 0 is the exact
        // solution) and nothing moves along z; the driven end slides along y only.
        if (y_face || z_face || end) {
          holdDof(nodes, i, 0);
          holdDof(nodes, i, 2);
        }
        break;
    }
  }
  const double dt = 0.5 * tetStableTimeStep(model).dt;
  TetSimulation sim(std::move(model), dt);
  // Stations at half the distance and at the distance: the mean velocity of the nodes there.
  std::vector<std::int32_t> station[2];
  for (int k = 0; k < 2; ++k) {
    const double at = 0.5 * (k + 1) * kStation;
    station[k] =
        nodesWhere(sim.model().nodes, [at](const double* x) { return std::abs(x[0] - at) < 1e-9; });
  }
  double previous_v[2] = {0, 0}, previous_t = 0, arrival[2] = {-1, -1};
  WaveResult r;
  while (sim.time() < duration) {
    const auto stop = sim.step();
    EXPECT_FALSE(stop.has_value()) << stop->message;
    if (stop) break;
    r.worst_balance = std::max(r.worst_balance, sim.ledger().balanceError());
    for (int k = 0; k < 2; ++k) {
      double v = 0;
      for (std::int32_t n : station[k])
        v += sim.model().nodes.v[3 * n + drive] / static_cast<double>(station[k].size());
      if (arrival[k] < 0 && v >= 0.5 * kV0)
        arrival[k] = previous_t +
                     (0.5 * kV0 - previous_v[k]) / (v - previous_v[k]) * (sim.time() - previous_t);
      previous_v[k] = v;
    }
    previous_t = sim.time();
  }
  r.balance = sim.ledger().balanceError();
  // The end moves from t = 0; the node velocities are those of t - dt/2, a shift of a few
  // hundredths of a per cent at this dt. The lumped-mass mesh is dispersive: the front spreads
  // as t^(1/3) and its half-height point lags the characteristic a little more than in
  // proportion to the distance, which the two-station speed mostly removes.
  r.speed = kStation / arrival[1];
  r.two_station = 0.5 * kStation / (arrival[1] - arrival[0]);
  // Mean stress of the tetrahedra between 10 and 40 mm, behind the front at the end of the run.
  const int component = wave == Wave::Shear ? 3 : 0;  // xy or xx
  const TetState& tets = sim.model().tets;
  double sum = 0;
  int count = 0;
  for (std::size_t e = 0; e < tets.count(); ++e) {
    double cx = 0;
    for (int k = 0; k < 4; ++k) cx += 0.25 * mesh.x0[3 * tets.nodes[4 * e + k]];
    if (cx > 0.01 && cx < 0.04) {
      sum += tets.stress[6 * e + component];
      ++count;
    }
  }
  r.stress_jump = std::abs(sum / count);
  return r;
}

void check(std::string name, const WaveResult& r, double c, TetFormulation formulation) {
  // The linear tetrahedron's figures keep the names they had before the smoothed ones came.
  if (formulation != TetFormulation::Linear) name = tetFormulationName(formulation) + ("." + name);
  const double jump = kRho * c * kV0;
  std::printf(
      "%s: front speed %.1f m/s (c %.1f, %+.2f %%; from two stations %.1f, %+.2f %%), "
      "stress jump %.4g Pa (rho c v0 %.4g, %+.2f %%), balance %.1e at the end (worst "
      "%.1e)\n",
      name.c_str(), r.speed, c, 100 * (r.speed / c - 1), r.two_station,
      100 * (r.two_station / c - 1), r.stress_jump, jump, 100 * (r.stress_jump / jump - 1),
      r.balance, r.worst_balance);
  testing::recordFigure("v1_3d." + name + ".speed", r.speed, "m/s");
  testing::recordFigure("v1_3d." + name + ".speed_error", r.speed / c - 1.0, "fraction of c");
  testing::recordFigure("v1_3d." + name + ".two_station_speed_error", r.two_station / c - 1.0,
                        "fraction of c");
  testing::recordFigure("v1_3d." + name + ".stress_jump_error", r.stress_jump / jump - 1.0,
                        "fraction of rho c v0");
  testing::recordFigure("v1_3d." + name + ".balance", r.balance, "ledger balance error");
  EXPECT_NEAR(r.speed, c, 0.01 * c);
  EXPECT_NEAR(r.two_station, c, 0.01 * c);
  EXPECT_NEAR(r.stress_jump, jump, 0.02 * jump);
  // The driven end's work is booked: the ledger balances. Its error is made in the first steps,
  // where the step's sudden start puts energy into the mesh's highest modes (O((omega dt)^2) of
  // that energy, which is then all there is, so the worst relative error is early: ~2 %), and
  // stays constant after it: relative to the energy at the end it is V5's size.
  EXPECT_LT(r.balance, 1e-4);
}

const double kLambda = kE * kNu / ((1 + kNu) * (1 - 2 * kNu));
const double kMu = kE / (2 * (1 + kNu));

class V1TetWave : public ::testing::TestWithParam<TetFormulation> {};

TEST_P(V1TetWave, ConfinedPWave) {
  const double c = std::sqrt((kLambda + 2 * kMu) / kRho);  // 5654 m/s
  check("confined_p", runVelocityStep(Wave::ConfinedP, 14e-6, GetParam()), c, GetParam());
}

TEST_P(V1TetWave, ThinBar) {
  const double c = std::sqrt(kE / kRho);  // 5292 m/s
  check("thin_bar", runVelocityStep(Wave::ThinBar, 14e-6, GetParam()), c, GetParam());
}

TEST_P(V1TetWave, ShearWave) {
  const double c = std::sqrt(kMu / kRho);  // 3388 m/s
  check("shear", runVelocityStep(Wave::Shear, 20e-6, GetParam()), c, GetParam());
}

INSTANTIATE_TEST_SUITE_P(Formulations, V1TetWave,
                         ::testing::Values(TetFormulation::Linear, TetFormulation::EdgeSmoothed),
                         formulationName);

}  // namespace
}  // namespace fdem::solver
