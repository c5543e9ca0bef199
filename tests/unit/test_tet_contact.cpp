// Contact in the tetrahedra's time loop (solid3d/tet_contact.hpp): two elastic cubes meet face to
// face and part, momentum conserved, the ledger balanced, the rebound elastic; the same bits on 1
// and 2 threads; the step with contact by the Weyl sum and the automatic penalty factor.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "fdem/solver/solid3d/tet_simulation.hpp"
#include "fdem/solver/solid3d/tet_time_step.hpp"

namespace fdem::solver {
namespace {

constexpr double kSize = 1e-3;  // m, cube edge
constexpr double kGap = 2e-5;   // m, between the cubes at the start
constexpr double kSpeed = 2.0;  // m/s, of the upper cube, downwards

struct Pair {
  TetModel model;
  TetContactSettings contact;
  std::size_t lower_nodes = 0;
};

// Two 3 x 3 x 3-cell glass cubes, the upper one kGap above the lower, moving down at kSpeed;
// every tetrahedron in the search, the lower cube group 0, the upper group 1.
Pair makePair(double penalty_factor) {
  const TetMesh lower = structuredBoxMesh({3, 3, 3}, {kSize, kSize, kSize}, 0.05, 3);
  const TetMesh upper = structuredBoxMesh({3, 3, 3}, {kSize, kSize, kSize}, 0.05, 7);
  std::vector<double> x0 = lower.x0;
  for (std::size_t i = 0; i < upper.x0.size(); ++i)
    x0.push_back(upper.x0[i] + (i % 3 == 2 ? kSize + kGap : 0.0) + (i % 3 == 0 ? 2e-4 : 0.0));
  std::vector<std::int32_t> tets = lower.tets;
  const auto offset = static_cast<std::int32_t>(lower.x0.size() / 3);
  for (std::int32_t n : upper.tets) tets.push_back(n + offset);
  const std::vector<std::int32_t> material(tets.size() / 4, 0);
  Pair p;
  p.lower_nodes = lower.x0.size() / 3;
  const double young = 70e9;
  p.model = buildTetModel(x0, tets, material, {neoHookeanLaw3(young, 0.22, 2500.0)});
  for (std::size_t k = p.lower_nodes; k < p.model.nodes.count(); ++k) {
    p.model.nodes.v[3 * k + 2] = -kSpeed;
    p.contact.impactor_nodes.push_back(static_cast<std::int32_t>(k));
  }
  const std::size_t m = p.model.tets.count();
  const std::size_t lower_tets = lower.tets.size() / 4;
  for (std::size_t e = 0; e < m; ++e) {
    p.contact.active.push_back(static_cast<std::int32_t>(e));
    p.contact.contact_group.push_back(e < lower_tets ? 0 : 1);
    p.contact.penalty.push_back(penalty_factor * young);
  }
  return p;
}

double stepFor(const Pair& p) {
  const TetStableStep el = tetStableTimeStep(p.model);
  return 0.9 *
         tetStableTimeStepWithContact(p.model, el.omega_max, p.contact.active, p.contact.penalty)
             .dt;
}

double momentumZ(const TetModel& m) {
  double s = 0.0;
  for (std::size_t k = 0; k < m.nodes.count(); ++k) s += m.nodes.mass[k] * m.nodes.v[3 * k + 2];
  return s;
}

TEST(TetContact, CubesMeetAndPartWithTheLedgerBalanced) {
  Pair p = makePair(1.0);
  const double dt = stepFor(p);
  const double p0 = momentumZ(p.model);
  TetSimulation sim(std::move(p.model), dt, p.contact);
  double peak = 0.0;
  std::int64_t first_touch = -1, last_touch = -1;
  for (int s = 0; s < 6000; ++s) {
    ASSERT_FALSE(sim.step()) << "step " << s;
    const double fz = sim.impactorContactForce()[2];
    if (fz != 0.0) {
      if (first_touch < 0) first_touch = sim.steps();
      last_touch = sim.steps();
    }
    peak = std::max(peak, fz);
    if (last_touch > 0 && sim.steps() > last_touch + 200) break;
  }
  ASSERT_GT(first_touch, 0);
  ASSERT_GT(last_touch, first_touch) << "the cubes never parted";
  EXPECT_GT(peak, 0.0);  // the lower cube pushes the upper one up
  // The force on the upper cube is minus the one on the lower: momentum kept to round-off.
  EXPECT_NEAR(momentumZ(sim.model()), p0, 1e-9 * std::abs(p0));
  // Equal cubes, elastic: the momentum passes to the lower one (most of it; the rest rings in
  // the cubes as waves).
  const TetModel& m = sim.model();
  double lower = 0.0, mass = 0.0;
  for (std::size_t k = 0; k < p.lower_nodes; ++k) {
    lower += m.nodes.mass[k] * m.nodes.v[3 * k + 2];
    mass += m.nodes.mass[k];
  }
  std::printf("touch steps %lld..%lld dt %.3g s peak %.4g N lower cube %.4g m/s balance %.3g\n",
              static_cast<long long>(first_touch), static_cast<long long>(last_touch), dt, peak,
              lower / mass, sim.ledger().balanceError());
  EXPECT_LT(lower / mass, -0.7 * kSpeed);
  EXPECT_LT(sim.ledger().balanceError(), 1e-3);
  EXPECT_GT(sim.contact().detections(), 1);
  EXPECT_NE(sim.ledger().contact_normal_work, 0.0);
}

std::vector<double> runOn(int threads, int steps) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  Pair p = makePair(1.0);
  const double dt = stepFor(p);
  TetSimulation sim(std::move(p.model), dt, p.contact);
  // The cubes start touching after about kGap / (kSpeed dt) steps: run well into the contact.
  for (int s = 0; s < steps; ++s) EXPECT_FALSE(sim.step());
  omp_set_num_threads(saved);
  std::vector<double> out = sim.model().nodes.x;
  out.insert(out.end(), sim.model().nodes.v.begin(), sim.model().nodes.v.end());
  out.push_back(sim.ledger().contact_normal_work);
  out.push_back(sim.impactorContactForce()[2]);
  return out;
}

TEST(TetContact, OneAndTwoThreadsGiveTheSameBits) {
  const std::vector<double> one = runOn(1, 1170);
  const std::vector<double> two = runOn(2, 1170);
  ASSERT_EQ(one.size(), two.size());
  EXPECT_NE(one[one.size() - 1], 0.0);  // in contact at the end
  EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(double)), 0);
}

TEST(TetContact, StepAddsTheContactOmegaAndTheAutomaticFactorMatchesTheElements) {
  Pair p = makePair(1.0);
  const TetStableStep el = tetStableTimeStep(p.model);
  const TetContactStep with =
      tetStableTimeStepWithContact(p.model, el.omega_max, p.contact.active, p.contact.penalty);
  EXPECT_DOUBLE_EQ(with.elastic_dt, el.dt);
  EXPECT_NEAR(with.dt, 2.0 / std::hypot(2.0 / with.elastic_dt, 2.0 / with.contact_dt),
              1e-15 * with.dt);
  EXPECT_GE(with.controlling_tet, 0);
  const double factor =
      tetAutomaticContactPenaltyFactor(p.model, el.omega_max, p.contact.active, p.contact.penalty);
  ASSERT_GT(factor, 0.0);
  ASSERT_LE(factor, 1.0);
  std::vector<double> scaled = p.contact.penalty;
  for (double& v : scaled) v *= factor;
  const TetContactStep automatic =
      tetStableTimeStepWithContact(p.model, el.omega_max, p.contact.active, scaled);
  if (factor < 1.0) {
    EXPECT_NEAR(automatic.contact_dt, el.dt, 1e-12 * el.dt);
    EXPECT_NEAR(automatic.dt, el.dt / std::sqrt(2.0), 1e-12 * el.dt);
  }
}

// The upper cube strikes obliquely (down at kSpeed, sideways at kSpeed) with mu = 0.3: the faces
// slide, friction dissipates (its work booked, positive), the sideways momentum passes partly to
// the lower cube and is kept in total, the ledger balances, and 1 and 2 threads agree bitwise.
std::vector<double> slideOn(int threads, double* friction_work, double* balance,
                            double* momentum_x_change, double* lower_x) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  Pair p = makePair(1.0);
  p.contact.friction = 0.3;
  for (std::size_t k = p.lower_nodes; k < p.model.nodes.count(); ++k)
    p.model.nodes.v[3 * k] = kSpeed;
  auto momentumX = [](const TetModel& m) {
    double s = 0.0;
    for (std::size_t k = 0; k < m.nodes.count(); ++k) s += m.nodes.mass[k] * m.nodes.v[3 * k];
    return s;
  };
  const double dt = stepFor(p);
  const double px0 = momentumX(p.model);
  const std::size_t lower = p.lower_nodes;
  TetSimulation sim(std::move(p.model), dt, p.contact);
  double worst = 0.0;
  for (int s = 0; s < 2500; ++s) {
    EXPECT_FALSE(sim.step()) << "step " << s;
    worst = std::max(worst, sim.ledger().balanceError());
  }
  omp_set_num_threads(saved);
  const TetModel& m = sim.model();
  *friction_work = sim.ledger().contact_friction_work;
  *balance = worst;
  *momentum_x_change = (momentumX(m) - px0) / px0;
  double lx = 0.0, lm = 0.0;
  for (std::size_t k = 0; k < lower; ++k) {
    lx += m.nodes.mass[k] * m.nodes.v[3 * k];
    lm += m.nodes.mass[k];
  }
  *lower_x = lx / lm;
  std::vector<double> out = m.nodes.x;
  out.insert(out.end(), m.nodes.v.begin(), m.nodes.v.end());
  out.push_back(*friction_work);
  return out;
}

TEST(TetContact, ObliqueStrikeSlidesWithFrictionBookedAndTheSameBitsOnTwoThreads) {
  double work1 = 0, balance1 = 0, dpx1 = 0, lower1 = 0, work2 = 0, balance2 = 0, dpx2 = 0,
         lower2 = 0;
  const std::vector<double> one = slideOn(1, &work1, &balance1, &dpx1, &lower1);
  const std::vector<double> two = slideOn(2, &work2, &balance2, &dpx2, &lower2);
  std::printf(
      "friction work %.4g J, worst balance %.3g, x momentum change %.2g, lower cube %.4g m/s\n",
      work1, balance1, dpx1, lower1);
  EXPECT_GT(work1, 0.0);  // dissipated by sliding
  // V5b (< 1 %). Measured 0.56 %, and 0.50 % with mu = 0: the worst moment of two flat faces
  // striking at full area with a contact omega near the step's limit (central differences'
  // bounded energy error there), not the friction's booking (which adds 0.06 %).
  EXPECT_LT(balance1, 1e-2);
  EXPECT_LT(std::abs(dpx1), 1e-9);  // friction is internal to the pair
  EXPECT_GT(lower1, 0.0);           // dragged sideways by the upper cube
  ASSERT_EQ(one.size(), two.size());
  EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(double)), 0);
}

TEST(TetContact, ElasticOnlyConstructorHasNoContact) {
  Pair p = makePair(1.0);
  TetSimulation sim(std::move(p.model), 1e-9);
  for (int s = 0; s < 10; ++s) ASSERT_FALSE(sim.step());
  EXPECT_FALSE(sim.contact().enabled());
  EXPECT_EQ(sim.impactorContactForce()[2], 0.0);
}

}  // namespace
}  // namespace fdem::solver
