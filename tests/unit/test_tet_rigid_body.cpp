// The rigid body of the tetrahedra's time loop (solid3d/tet_rigid_body.hpp): in free flight a
// tumbling, unsymmetric body stays rigid and keeps its momentum, angular momentum and kinetic
// energy; held on a symmetry plane it turns about the plane's normal only; a rigid cube striking
// a deformable one keeps the total momentum and balances the ledger, on the same bits with 1 and
// 2 threads; an undone step puts the body's motion back.
#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <vector>

#include "fdem/solver/solid3d/tet_simulation.hpp"
#include "fdem/solver/solid3d/tet_time_step.hpp"

namespace fdem::solver {
namespace {

// A 2 x 3 x 4-cell box of 1 x 2 x 3 mm, jittered: three different principal moments, axes not
// along x, y, z exactly. Steel.
TetModel unsymmetricBody() {
  const TetMesh mesh = structuredBoxMesh({2, 3, 4}, {1e-3, 2e-3, 3e-3}, 0.12, 11);
  const std::vector<std::int32_t> material(mesh.tets.size() / 4, 0);
  TetModel model = buildTetModel(mesh.x0, mesh.tets, material, {neoHookeanLaw3(210e9, 0.3, 7850)});
  setRigidBody(model, 0);
  return model;
}

struct BodyState {
  Eigen::Vector3d centre, momentum;
  Eigen::Matrix3d inertia;
  double mass = 0.0;
};

BodyState stateOf(const TetModel& m) {
  BodyState s;
  s.centre.setZero();
  s.momentum.setZero();
  for (std::int32_t k : m.rigid_nodes) {
    const auto i = static_cast<std::size_t>(k);
    s.mass += m.nodes.mass[i];
    for (int d = 0; d < 3; ++d) {
      s.centre(d) += m.nodes.mass[i] * m.nodes.x[3 * i + static_cast<std::size_t>(d)];
      s.momentum(d) += m.nodes.mass[i] * m.nodes.v[3 * i + static_cast<std::size_t>(d)];
    }
  }
  s.centre /= s.mass;
  s.inertia.setZero();
  for (std::int32_t k : m.rigid_nodes) {
    const auto i = static_cast<std::size_t>(k);
    const Eigen::Vector3d r =
        Eigen::Vector3d(m.nodes.x[3 * i], m.nodes.x[3 * i + 1], m.nodes.x[3 * i + 2]) - s.centre;
    s.inertia +=
        m.nodes.mass[i] * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  }
  return s;
}

double distance(const std::vector<double>& x, std::size_t a, std::size_t b) {
  return std::sqrt(std::pow(x[3 * a] - x[3 * b], 2) + std::pow(x[3 * a + 1] - x[3 * b + 1], 2) +
                   std::pow(x[3 * a + 2] - x[3 * b + 2], 2));
}

TEST(TetRigidBody, TumblingInFreeFlightStaysRigidAndKeepsMomentaAndEnergy) {
  TetModel model = unsymmetricBody();
  const BodyState start = stateOf(model);
  // A spin near the middle principal axis tumbles (the body's angular velocity wanders far from
  // its start): omega dt = 1.4e-3 a step, 7 radians over the run.
  const Eigen::Vector3d v0(1.0, -2.0, 0.5), w0(3000.0, 9000.0, -10000.0);
  for (std::int32_t k : model.rigid_nodes) {
    const auto i = static_cast<std::size_t>(k);
    const Eigen::Vector3d r =
        Eigen::Vector3d(model.nodes.x[3 * i], model.nodes.x[3 * i + 1], model.nodes.x[3 * i + 2]) -
        start.centre;
    const Eigen::Vector3d v = v0 + w0.cross(r);
    for (int d = 0; d < 3; ++d) model.nodes.v[3 * i + static_cast<std::size_t>(d)] = v(d);
  }
  const std::vector<double> x_start = model.nodes.x;
  const std::size_t n = model.nodes.count();
  const double dt = 1e-7;
  TetSimulation sim(std::move(model), dt);
  const TetRigidBody& body = sim.rigidBody();
  ASSERT_TRUE(body.enabled());
  const std::array<double, 3> velocity0 = body.velocity(), angular0 = body.angularMomentum();
  const Eigen::Vector3d L0(angular0[0], angular0[1], angular0[2]);
  EXPECT_NEAR((L0 - start.inertia * w0).norm(), 0.0, 1e-12 * L0.norm());
  const double kinetic0 = sim.ledger().kinetic;
  EXPECT_NEAR(kinetic0, 0.5 * start.mass * v0.squaredNorm() + 0.5 * w0.dot(start.inertia * w0),
              1e-12 * kinetic0);
  double worst_distance = 0.0, worst_kinetic = 0.0, worst_momentum = 0.0, worst_node_l = 0.0;
  double largest_turn = 0.0;
  const Eigen::Vector3d w_start = start.inertia.inverse() * L0;
  for (int s = 0; s < 5000; ++s) {
    ASSERT_FALSE(sim.step().has_value());
    if (s % 50 != 0) continue;
    worst_kinetic = std::max(worst_kinetic, std::abs(sim.ledger().kinetic / kinetic0 - 1.0));
    const BodyState now = stateOf(sim.model());
    worst_momentum = std::max(worst_momentum,
                              (now.momentum - start.mass * v0).norm() / (start.mass * v0.norm()));
    // The angular velocity the body turns at, I(t)^-1 L: its direction wanders as it tumbles.
    const Eigen::Vector3d w = now.inertia.inverse() * L0;
    largest_turn =
        std::max(largest_turn,
                 std::acos(std::clamp(w.dot(w_start) / (w.norm() * w_start.norm()), -1.0, 1.0)));
    // The nodes' own angular momentum at t_n: the centre's step is dt V, the velocity of each node
    // the mean of its last two chords, V + omega x r to O((omega dt)^2).
    Eigen::Vector3d node_l = Eigen::Vector3d::Zero();
    const TetModel& m = sim.model();
    for (std::int32_t k : m.rigid_nodes) {
      const auto i = static_cast<std::size_t>(k);
      const Eigen::Vector3d r =
          Eigen::Vector3d(m.nodes.x[3 * i], m.nodes.x[3 * i + 1], m.nodes.x[3 * i + 2]) -
          now.centre;
      const Eigen::Vector3d v(m.nodes.v[3 * i], m.nodes.v[3 * i + 1], m.nodes.v[3 * i + 2]);
      // r at the half step, r + dt/2 (v - V): the chord's own midpoint.
      const Eigen::Vector3d r_mid = r + 0.5 * dt * (v - now.momentum / now.mass);
      node_l += m.nodes.mass[i] * r_mid.cross(v);
    }
    worst_node_l = std::max(worst_node_l, (node_l - L0).norm() / L0.norm());
  }
  const std::vector<double>& x = sim.model().nodes.x;
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b)
      worst_distance =
          std::max(worst_distance, std::abs(distance(x, a, b) / distance(x_start, a, b) - 1.0));
  std::printf(
      "free flight, %zu nodes, 5000 steps: distances %.2e, kinetic energy %.2e, momentum %.2e, "
      "nodes' angular momentum %.2e (relative), the spin axis turned %.3f rad, balance %.2e\n",
      n, worst_distance, worst_kinetic, worst_momentum, worst_node_l, largest_turn,
      sim.ledger().balanceError());
  EXPECT_GT(largest_turn, 0.3);  // it does tumble: the test is not of a steady spin
  EXPECT_LT(worst_distance, 1e-12);
  EXPECT_LT(worst_kinetic, 1e-12);
  EXPECT_LT(worst_momentum, 1e-12);
  // Nothing acts on it: the integrated momenta do not change by a bit.
  EXPECT_EQ(body.velocity(), velocity0);
  EXPECT_EQ(body.angularMomentum(), angular0);
  // The chords' midpoints carry the body's L to O((omega dt)^2) = 2e-6.
  EXPECT_LT(worst_node_l, 1e-5);
  EXPECT_LT(sim.ledger().balanceError(), 1e-12);
}

// Held along x on the plane x = 0 (a half model's symmetry plane): it may translate along y and
// z and turn about x only; the plane's nodes stay on it exactly.
TEST(TetRigidBody, HeldOnAPlaneTurnsAboutItsNormalOnly) {
  TetModel model = unsymmetricBody();
  std::vector<std::int32_t> plane;
  for (std::int32_t k : model.rigid_nodes)
    if (model.nodes.x0[3 * static_cast<std::size_t>(k)] == 0.0) {
      holdDof(model.nodes, static_cast<std::size_t>(k), 0);
      plane.push_back(k);
    }
  ASSERT_FALSE(plane.empty());
  for (std::int32_t k : model.rigid_nodes) {
    const auto i = static_cast<std::size_t>(k);
    const double y = model.nodes.x0[3 * i + 1] - 1e-3, z = model.nodes.x0[3 * i + 2] - 1.5e-3;
    // Some translation everywhere, and a spin about (1, 1, 1) x 1000 rad/s.
    model.nodes.v[3 * i] = 0.7 + 1000.0 * (z - y);
    model.nodes.v[3 * i + 1] = -0.3 + 1000.0 * (model.nodes.x0[3 * i] - z);
    model.nodes.v[3 * i + 2] = 0.2 + 1000.0 * (y - model.nodes.x0[3 * i]);
  }
  const std::vector<double> x_start = model.nodes.x;
  TetSimulation sim(std::move(model), 1e-7);
  const TetRigidBody& body = sim.rigidBody();
  EXPECT_EQ(body.velocity()[0], 0.0);
  EXPECT_EQ(body.angularMomentum()[1], 0.0);
  EXPECT_EQ(body.angularMomentum()[2], 0.0);
  EXPECT_NE(body.angularMomentum()[0], 0.0);
  const double kinetic0 = sim.ledger().kinetic;
  for (int s = 0; s < 3000; ++s) ASSERT_FALSE(sim.step().has_value());
  const std::vector<double>& x = sim.model().nodes.x;
  for (std::int32_t k : plane) EXPECT_EQ(x[3 * static_cast<std::size_t>(k)], 0.0);
  double worst = 0.0;
  const std::size_t n = sim.model().nodes.count();
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b)
      worst = std::max(worst, std::abs(distance(x, a, b) / distance(x_start, a, b) - 1.0));
  EXPECT_LT(worst, 1e-12);
  EXPECT_NEAR(sim.ledger().kinetic, kinetic0, 1e-12 * kinetic0);
  // It turned: the far corner moved off its start in y and z by more than the translation.
  EXPECT_GT(std::abs(sim.model().nodes.v[3 * (n - 1) + 1] - body.velocity()[1]), 0.1);
}

TEST(TetRigidBody, RefusesARigidLawOffTheBodyAndADrivenDof) {
  TetModel loose = buildTetModel(structuredBoxMesh({1, 1, 1}, {1e-3, 1e-3, 1e-3}).x0,
                                 structuredBoxMesh({1, 1, 1}, {1e-3, 1e-3, 1e-3}).tets,
                                 std::vector<std::int32_t>(6, 0), {neoHookeanLaw3(1e9, 0.3, 1e3)});
  loose.laws[0].kind = LawKind::Rigid;  // rigid, but no body: its nodes would move loose
  EXPECT_THROW(TetSimulation(loose, 1e-8), std::invalid_argument);
  TetModel driven = unsymmetricBody();
  holdDof(driven.nodes, 0, 2, 1.0);
  EXPECT_THROW(TetSimulation(driven, 1e-8), std::invalid_argument);
}

// A rigid cube (3 x 3 x 3 cells of 1 mm, steel's density) striking a free deformable glass cube
// of the same mesh, face to face at kSpeed: test_tet_contact.cpp's pair with its upper cube
// rigid.
constexpr double kSize = 1e-3, kGap = 2e-5, kSpeed = 2.0;

struct Pair {
  TetModel model;
  TetContactSettings contact;
  std::size_t lower_nodes = 0;
  double dt = 0.0;
};

Pair rigidOnDeformable(bool rigid = true, double safety = 0.9) {
  const TetMesh lower = structuredBoxMesh({3, 3, 3}, {kSize, kSize, kSize}, 0.05, 3);
  const TetMesh upper = structuredBoxMesh({3, 3, 3}, {kSize, kSize, kSize}, 0.05, 7);
  std::vector<double> x0 = lower.x0;
  for (std::size_t i = 0; i < upper.x0.size(); ++i)
    x0.push_back(upper.x0[i] + (i % 3 == 2 ? kSize + kGap : 0.0) + (i % 3 == 0 ? 2e-4 : 0.0));
  std::vector<std::int32_t> tets = lower.tets, body(tets.size() / 4, 0);
  const auto offset = static_cast<std::int32_t>(lower.x0.size() / 3);
  for (std::int32_t k : upper.tets) tets.push_back(k + offset);
  body.resize(tets.size() / 4, 1);
  std::vector<std::int32_t> material(tets.size() / 4, 0);
  std::fill(material.begin() + static_cast<std::ptrdiff_t>(lower.tets.size() / 4), material.end(),
            1);
  Pair p;
  p.lower_nodes = lower.x0.size() / 3;
  const double young = 70e9;
  p.model =
      buildTetModel(x0, tets, material,
                    {neoHookeanLaw3(young, 0.22, 2500.0), neoHookeanLaw3(210e9, 0.3, 7850)}, body);
  if (rigid) setRigidBody(p.model, 1);
  for (std::size_t k = p.lower_nodes; k < p.model.nodes.count(); ++k) {
    p.model.nodes.v[3 * k + 2] = -kSpeed;
    p.contact.impactor_nodes.push_back(static_cast<std::int32_t>(k));
  }
  for (std::size_t e = 0; e < p.model.tets.count(); ++e) {
    p.contact.active.push_back(static_cast<std::int32_t>(e));
    p.contact.contact_group.push_back(p.model.tets.body[e]);
    p.contact.penalty.push_back(young);
  }
  const TetStableStep el = tetStableTimeStep(p.model);
  const TetContactBoundOptions bound{{}, p.contact.contact_group, 0.0};
  p.dt = safety * tetStableTimeStepWithContact(p.model, el.omega_max, p.contact.active,
                                               p.contact.penalty, bound)
                      .dt;
  return p;
}

Eigen::Vector3d momentum(const TetModel& m) {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < m.nodes.count(); ++k)
    for (int d = 0; d < 3; ++d)
      s(d) += m.nodes.mass[k] * m.nodes.v[3 * k + static_cast<std::size_t>(d)];
  return s;
}

struct StrikeResult {
  std::vector<double> state;  // x, v, the contact work, the body's V and L
  double balance = 0.0, momentum_change = 0.0, lower_speed = 0.0, rigid_speed = 0.0;
  std::int64_t touching_steps = 0;
};

StrikeResult strikeOn(int threads, int steps, bool rigid = true, double safety = 0.9) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  Pair p = rigidOnDeformable(rigid, safety);
  const Eigen::Vector3d p0 = momentum(p.model);
  const std::size_t lower = p.lower_nodes;
  TetSimulation sim(std::move(p.model), p.dt, p.contact);
  StrikeResult r;
  for (int s = 0; s < steps; ++s) {
    const auto stop = sim.step();
    EXPECT_FALSE(stop.has_value()) << stop->message;
    if (stop) break;
    r.balance = std::max(r.balance, sim.ledger().balanceError());
    r.touching_steps += sim.impactorContactForce()[2] != 0.0;
  }
  omp_set_num_threads(saved);
  const TetModel& m = sim.model();
  r.momentum_change = (momentum(m) - p0).norm() / p0.norm();
  double lower_p = 0.0, lower_m = 0.0;
  for (std::size_t k = 0; k < lower; ++k) {
    lower_p += m.nodes.mass[k] * m.nodes.v[3 * k + 2];
    lower_m += m.nodes.mass[k];
  }
  r.lower_speed = lower_p / lower_m;
  r.rigid_speed = rigid ? sim.rigidBody().velocity()[2] : 0.0;
  r.state = m.nodes.x;
  r.state.insert(r.state.end(), m.nodes.v.begin(), m.nodes.v.end());
  r.state.push_back(sim.ledger().contact_normal_work);
  for (double c : sim.rigidBody().velocity()) r.state.push_back(c);
  for (double c : sim.rigidBody().angularMomentum()) r.state.push_back(c);
  return r;
}

// The flat faces meet all at once and part within a fraction of a microsecond (a few tens of
// steps at 0.9 of the limit): the ledger's error there is the central differences' own, of
// O(dt^2), the same for a deformable steel cube in the rigid one's place (1.2e-2 against the rigid
// one's 1.4e-2 at 0.9, 2.3e-3 against 3.0e-3 at 0.45, measured). So the balance is checked at a
// quarter of the limit, and its second order between half and a quarter: an error in booking
// the rigid body's work or energy would not shrink with the step.
TEST(TetRigidBody, RigidCubeStrikesADeformableOneWithMomentumKeptAndTheLedgerBalanced) {
  const StrikeResult half = strikeOn(1, 1500, true, 0.45), r = strikeOn(1, 3000, true, 0.225);
  std::printf(
      "rigid on deformable at 0.225 of the limit: %lld steps in contact, momentum change %.2e, "
      "lower cube %.4g m/s, rigid cube %.4g m/s, worst balance %.2e (%.2e at 0.45)\n",
      static_cast<long long>(r.touching_steps), r.momentum_change, r.lower_speed, r.rigid_speed,
      r.balance, half.balance);
  ASSERT_GT(r.touching_steps, 50);
  ASSERT_GT(half.touching_steps, 25);
  EXPECT_LT(r.momentum_change, 1e-12);
  // The rigid cube has 3.1 times the glass cube's mass: it pushes the glass cube ahead of it and
  // goes on downwards, slower.
  EXPECT_LT(r.lower_speed, -kSpeed);
  EXPECT_GT(r.rigid_speed, -kSpeed);
  EXPECT_LT(r.rigid_speed, 0.0);
  EXPECT_LT(r.balance, 1e-3);
  EXPECT_GT(half.balance / r.balance, 3.0);
}

TEST(TetRigidBody, OneAndTwoThreadsGiveTheSameBits) {
  const StrikeResult one = strikeOn(1, 1200), two = strikeOn(2, 1200);
  ASSERT_GT(one.touching_steps, 0);
  ASSERT_EQ(one.state.size(), two.state.size());
  EXPECT_EQ(std::memcmp(one.state.data(), two.state.data(), one.state.size() * sizeof(double)), 0);
}

// A non-finite velocity on the deformable cube during the strike: the step is undone, the rigid
// body's motion and its nodes' velocities and positions put back exactly.
TEST(TetRigidBody, AnUndoneStepPutsTheBodyBack) {
  Pair p = rigidOnDeformable();
  TetSimulation sim(std::move(p.model), p.dt, p.contact);
  for (int s = 0; s < 3000 && sim.impactorContactForce()[2] == 0.0; ++s) ASSERT_FALSE(sim.step());
  for (int k = 0; k < 5; ++k) ASSERT_FALSE(sim.step());
  ASSERT_NE(sim.impactorContactForce()[2], 0.0);  // pressed: the body's motion is changing
  const std::array<double, 3> v = sim.rigidBody().velocity(), l = sim.rigidBody().angularMomentum();
  const std::vector<double> x_before = sim.model().nodes.x, v_before = sim.model().nodes.v;
  sim.model().nodes.v[3 * 5 + 2] = std::numeric_limits<double>::infinity();  // a lower-cube node
  const auto stop = sim.step();
  ASSERT_TRUE(stop.has_value());
  EXPECT_NE(stop->message.find("non-finite"), std::string::npos) << stop->message;
  EXPECT_EQ(sim.rigidBody().velocity(), v);
  EXPECT_EQ(sim.rigidBody().angularMomentum(), l);
  for (std::int32_t k : sim.model().rigid_nodes)
    for (std::size_t d = 0; d < 3; ++d) {
      const std::size_t i = 3 * static_cast<std::size_t>(k) + d;
      EXPECT_EQ(sim.model().nodes.x[i], x_before[i]);
      EXPECT_EQ(sim.model().nodes.v[i], v_before[i]);
    }
}

}  // namespace
}  // namespace fdem::solver
