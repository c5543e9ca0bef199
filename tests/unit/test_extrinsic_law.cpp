// On-demand (extrinsic) fracture's pointwise law against its definition (PHYSICS.md section 4b,
// extrinsic_law.hpp): the activation criterion on and inside its surface, the joint starting at
// the traction it carried, the activation record (t_c, G by the mixity, delta_c), exact G along
// straight separation paths (work and the kernel's dissipation ledger), elasticity at fixed
// damage, the stiffness bound k (in opening and sliding alike) that keeps the stable step,
// irreversibility, and the stresses as the derivatives of the stored energy. beta = c / f_t
// enters the activation criterion only; the cohesive law weighs sliding like opening.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "../common/figures.hpp"
#include "fdem/solver/kernels/extrinsic_law.hpp"

namespace {

using namespace fdem::solver;

constexpr SofteningKind kAllKinds[] = {SofteningKind::Munjiza, SofteningKind::Linear,
                                       SofteningKind::Exponential};

// Glass: f_t = 45 MPa, mu_i = 0.5, G_I = 8 J/m^2; c = 45 MPa (beta = 1) or 400 MPa (beta = 8.9),
// G_II = 8 or 16 J/m^2; k = E / h = 70 GPa / 0.1 mm.
constexpr double kTensile = 45e6;
constexpr double kFriction = 0.5;
constexpr double kGI = 8.0;
constexpr double kStiffness = 70e9 / 1e-4;
constexpr double kCohesions[] = {45e6, 400e6};
constexpr double kGIIs[] = {8.0, 16.0};
constexpr double kPi = 3.14159265358979323846;

const char* kindName(SofteningKind kind) {
  switch (kind) {
    case SofteningKind::Munjiza:
      return "Munjiza";
    case SofteningKind::Linear:
      return "Linear";
    case SofteningKind::Exponential:
      return "Exponential";
  }
  return "?";
}

FacetStrength glassStrength(double cohesion) {
  FacetStrength s;
  s.tensile = kTensile;
  s.cohesion = cohesion;
  s.friction = kFriction;
  return s;
}

ExtrinsicMaterial glassMaterial(double g_ii, SofteningKind kind) {
  ExtrinsicMaterial m;
  m.G_I = kGI;
  m.G_II = g_ii;
  m.softening = kind;
  return m;
}

// One material of the test matrix.
struct Material {
  double cohesion, beta, g_ii;
  SofteningKind kind;
  std::string name() const {
    return std::string(kindName(kind)) + " c = " + std::to_string(cohesion * 1e-6) +
           " MPa G_II = " + std::to_string(g_ii);
  }
  ExtrinsicMaterial extrinsic() const { return glassMaterial(g_ii, kind); }
};

std::vector<Material> allMaterials() {
  std::vector<Material> out;
  for (double c : kCohesions)
    for (double g : kGIIs)
      for (SofteningKind kind : kAllKinds) out.push_back({c, c / kTensile, g, kind});
  return out;
}

// Activation tractions on the criterion surface: tension, mixed at 40 degrees in the plane
// (t_n, t_s / beta) of the criterion with both signs of t_s, pure shear, compression at 100 MPa
// with both signs of t_s.
struct Traction {
  const char* name;
  double t_n, t_s;
  double mixity;  // the expected t_s^2 / t_c^2, t_c = sqrt(<t_n>^2 + t_s^2)
};
constexpr double kMixedAngle = 40.0 * kPi / 180.0;
constexpr double kCompression = -100e6;

std::vector<Traction> surfaceTractions(double cohesion) {
  const double beta = cohesion / kTensile;
  const double tn = kTensile * std::cos(kMixedAngle), ts = beta * kTensile * std::sin(kMixedAngle);
  const double m = ts * ts / (tn * tn + ts * ts);
  const double tc = cohesion + kFriction * -kCompression;
  return {{"tension", kTensile, 0.0, 0.0},        {"mixed", tn, ts, m},
          {"mixed, t_s < 0", tn, -ts, m},         {"pure shear", 0.0, cohesion, 1.0},
          {"compression", kCompression, tc, 1.0}, {"compression, t_s < 0", kCompression, -tc, 1.0}};
}

// A measured number for the test's XML properties.
std::string sci(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3e", x);
  return buffer;
}

// The effective opening d = sqrt(<o^>^2 + s^2) of the shifted separations.
double effective(double o, double s, const ActivatedJoint& a) {
  const double open = std::max(o + a.opening_offset, 0.0);
  return std::hypot(open, s + a.sliding_offset);
}

// The path parameter at which the straight path (lambda u, lambda v) from the activation state
// reaches the effective opening `target` (bisection; d grows along the paths used).
double reachAlong(const ActivatedJoint& a, double u, double v, double target) {
  double lo = 0.0, hi = 1e-9;
  while (effective(hi * u, hi * v, a) < target) hi *= 2.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (effective(mid * u, mid * v, a) < target ? lo : hi) = mid;
  }
  return hi;
}

// What a point does along the straight path from (o_from, s_from) to (o_to, s_to) in n steps,
// carrying its damage history: the work of (sigma, tau) by the trapezoid, the dissipation booked
// as onDemandJointForces does (stored energy at the old D minus at the new, at fixed separation,
// averaged over the step's start and end), and checks along the way.
struct PathLedger {
  double work = 0, dissipated = 0, stored_start = 0, stored_end = 0;
  double damage = 0;
  bool broken = false;
  bool damage_decreased = false;
  bool broke_early = false;    // broken at an effective opening short of d_0 + delta_c
  double first_broken_d = -1;  // the effective opening at the first broken point
  double last_intact_d = -1;   // ... and at the last point before it
  double damage_error = 0;     // largest |D - clamp(max(D_start, max (d - d_0) / delta_c))|
  double damage_spread = 0;    // largest |D - D_start|
  double stress_end_sigma = 0, stress_end_tau = 0;
};

PathLedger drive(const ActivatedJoint& a, SofteningKind kind, double o_from, double s_from,
                 double o_to, double s_to, double damage, int n) {
  PathLedger ledger;
  JointPointResult previous = extrinsicStress(o_from, s_from, damage, a, kind);
  damage = previous.damage;
  const double damage_start = damage;
  ledger.stored_start = extrinsicStoredEnergy(o_from, s_from, damage, a, kind);
  const double d0 = a.strength / a.stiffness;
  const double d_break = d0 + a.critical_opening;
  double reached = std::max((effective(o_from, s_from, a) - d0) / a.critical_opening, 0.0);
  double o_prev = o_from, s_prev = s_from;
  for (int i = 1; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    const double o = o_from + t * (o_to - o_from), s = s_from + t * (s_to - s_from);
    const JointPointResult r = extrinsicStress(o, s, damage, a, kind);
    ledger.work += 0.5 * (previous.sigma + r.sigma) * (o - o_prev) +
                   0.5 * (previous.tau + r.tau) * (s - s_prev);
    if (r.damage < damage) ledger.damage_decreased = true;
    if (r.damage > damage) {
      const double at_end = extrinsicStoredEnergy(o, s, damage, a, kind) -
                            extrinsicStoredEnergy(o, s, r.damage, a, kind);
      const double at_start = extrinsicStoredEnergy(o_prev, s_prev, damage, a, kind) -
                              extrinsicStoredEnergy(o_prev, s_prev, r.damage, a, kind);
      ledger.dissipated += 0.5 * (at_start + at_end);
    }
    const double d = effective(o, s, a);
    if (r.broken && d < d_break * (1.0 - 1e-9)) ledger.broke_early = true;
    if (r.broken && !previous.broken && ledger.first_broken_d < 0.0) {
      ledger.first_broken_d = d;
      ledger.last_intact_d = effective(o_prev, s_prev, a);
    }
    reached = std::max(reached, (d - d0) / a.critical_opening);
    ledger.damage_error =
        std::max(ledger.damage_error,
                 std::abs(r.damage - std::clamp(std::max(reached, damage_start), 0.0, 1.0)));
    ledger.damage_spread = std::max(ledger.damage_spread, std::abs(r.damage - damage_start));
    damage = r.damage;
    previous = r;
    o_prev = o;
    s_prev = s;
  }
  ledger.damage = damage;
  ledger.broken = previous.broken;
  ledger.stored_end = extrinsicStoredEnergy(o_to, s_to, damage, a, kind);
  ledger.stress_end_sigma = previous.sigma;
  ledger.stress_end_tau = previous.tau;
  return ledger;
}

// ---------------------------------------------------------------------------------------------
// 1. The activation criterion.

TEST(ExtrinsicLaw, ActivationLoadIsOneOnTheCriterionSurface) {
  for (double c : kCohesions) {
    const FacetStrength st = glassStrength(c);
    const double beta = c / kTensile;
    // Pure tension at f_t.
    EXPECT_NEAR(activationLoad(kTensile, 0.0, st), 1.0, 1e-15);
    // Camacho-Ortiz in tension: sqrt(t_n^2 + (t_s / beta)^2) = f_t at angles through (0, 90) deg.
    for (int deg = 5; deg < 90; deg += 5) {
      const double phi = deg * kPi / 180.0;
      const double tn = kTensile * std::cos(phi), ts = beta * kTensile * std::sin(phi);
      EXPECT_NEAR(activationLoad(tn, ts, st), 1.0, 1e-14) << c << " " << deg;
      EXPECT_NEAR(activationLoad(tn, -ts, st), 1.0, 1e-14) << c << " " << deg;
      // Inside (and outside): the load scales with the traction in tension.
      EXPECT_NEAR(activationLoad(0.9 * tn, 0.9 * ts, st), 0.9, 1e-14) << c << " " << deg;
      EXPECT_NEAR(activationLoad(1.1 * tn, -1.1 * ts, st), 1.1, 1e-14) << c << " " << deg;
    }
    // Mohr-Coulomb in compression: |t_s| = c + mu_i |t_n|, from zero normal stress to 300 MPa.
    for (double tn : {0.0, -1e6, -45e6, -100e6, -300e6}) {
      const double ts = c + kFriction * -tn;
      EXPECT_NEAR(activationLoad(tn, ts, st), 1.0, 1e-15) << c << " " << tn;
      EXPECT_NEAR(activationLoad(tn, -ts, st), 1.0, 1e-15) << c << " " << tn;
      EXPECT_NEAR(activationLoad(tn, 0.95 * ts, st), 0.95, 1e-15) << c << " " << tn;
      EXPECT_LT(activationLoad(tn, 0.999 * ts, st), 1.0) << c << " " << tn;
      EXPECT_GT(activationLoad(tn, 1.001 * ts, st), 1.0) << c << " " << tn;
      // Pressure strengthens: the same shear at a larger pressure is further from activation.
      EXPECT_LT(activationLoad(tn - 10e6, ts, st), 1.0) << c << " " << tn;
    }
    // The two branches meet at t_n = 0 (pure shear at c from either side).
    EXPECT_NEAR(activationLoad(1e-3, c, st), activationLoad(-1e-3, c, st), 1e-9);
    // Inside: an unloaded facet, and tension below f_t.
    EXPECT_EQ(activationLoad(0.0, 0.0, st), 0.0);
    EXPECT_NEAR(activationLoad(0.5 * kTensile, 0.0, st), 0.5, 1e-15);
    EXPECT_LT(activationLoad(-200e6, 0.0, st), 1.0);
  }
}

TEST(ExtrinsicLaw, ActivationLoadIgnoresTheSignOfShear) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> tn(-300e6, 60e6), ts(0.0, 500e6);
  for (double c : kCohesions) {
    const FacetStrength st = glassStrength(c);
    for (int i = 0; i < 1000; ++i) {
      const double n = tn(rng), s = ts(rng);
      ASSERT_EQ(activationLoad(n, s, st), activationLoad(n, -s, st)) << n << " " << s;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 2. The joint starts at the traction it carried.

TEST(ExtrinsicLaw, StartsAtTheTractionItCarried) {
  double worst_traction = 0.0, worst_damage = 0.0;
  for (const Material& mat : allMaterials()) {
    // On the surface, and with the overshoot of an activation detected a step late.
    for (double overshoot : {1.0, 1.07}) {
      for (const Traction& t : surfaceTractions(mat.cohesion)) {
        const double tn = overshoot * t.t_n, ts = overshoot * t.t_s;
        const ActivatedJoint a = activateJoint(tn, ts, kStiffness, mat.extrinsic());
        const JointPointResult r = extrinsicStress(0.0, 0.0, 0.0, a, mat.kind);
        const double scale = std::hypot(tn, ts);
        worst_traction = std::max(
            {worst_traction, std::abs(r.sigma - tn) / scale, std::abs(r.tau - ts) / scale});
        worst_damage = std::max(worst_damage, r.damage);
        EXPECT_NEAR(r.sigma, tn, 1e-12 * scale) << mat.name() << " " << t.name;
        EXPECT_NEAR(r.tau, ts, 1e-12 * scale) << mat.name() << " " << t.name;
        EXPECT_GE(r.damage, 0.0) << mat.name() << " " << t.name;
        EXPECT_LE(r.damage, 1e-12) << mat.name() << " " << t.name;
        EXPECT_FALSE(r.broken) << mat.name() << " " << t.name;
        // Its energy is the activation state's: t_c d_0 / 2 plus the contact's k <-o_0>^2 / 2.
        const double closed = std::min(a.opening_offset, 0.0);
        const double expected =
            0.5 * a.strength * a.strength / kStiffness + 0.5 * kStiffness * closed * closed;
        EXPECT_NEAR(r.energy, expected, 1e-12 * expected) << mat.name() << " " << t.name;
        EXPECT_NEAR(extrinsicStoredEnergy(0.0, 0.0, 0.0, a, mat.kind), expected, 1e-12 * expected)
            << mat.name() << " " << t.name;
      }
    }
  }
  RecordProperty("worst_relative_traction_error", sci(worst_traction));
  RecordProperty("largest_damage_at_activation", sci(worst_damage));
}

// ---------------------------------------------------------------------------------------------
// 3. The activation record.

TEST(ExtrinsicLaw, ActivationRecordFollowsTheMixity) {
  for (const Material& mat : allMaterials()) {
    const double iz = softeningIntegral(mat.kind);
    for (const Traction& t : surfaceTractions(mat.cohesion)) {
      const ActivatedJoint a = activateJoint(t.t_n, t.t_s, kStiffness, mat.extrinsic());
      const std::string what = mat.name() + " " + t.name;
      // The traction is on the activation surface (sqrt(t_n^2 + (t_s / beta)^2) = f_t in
      // tension, Mohr-Coulomb under compression).
      EXPECT_NEAR(activationLoad(t.t_n, t.t_s, glassStrength(mat.cohesion)), 1.0, 1e-14) << what;
      // t_c: the traction's magnitude sqrt(<t_n>^2 + t_s^2); f_t in pure tension, c in pure
      // shear, |t_s| under compression, f_t sqrt(cos^2 + beta^2 sin^2) when mixed at 40 deg.
      const double tc = std::hypot(std::max(t.t_n, 0.0), t.t_s);
      EXPECT_NEAR(a.strength, tc, 1e-14 * tc) << what;
      if (t.t_s == 0.0) {
        EXPECT_NEAR(a.strength, kTensile, 1e-14 * kTensile) << what;
      }
      if (t.t_n <= 0.0) {
        EXPECT_NEAR(a.strength, std::abs(t.t_s), 1e-14 * std::abs(t.t_s)) << what;
      }
      if (t.t_n > 0.0 && t.t_s != 0.0) {
        const double cs = std::cos(kMixedAngle), sn = mat.beta * std::sin(kMixedAngle);
        const double expected = kTensile * std::sqrt(cs * cs + sn * sn);
        EXPECT_NEAR(a.strength, expected, 1e-14 * expected) << what;
        EXPECT_NEAR(t.mixity, sn * sn / (cs * cs + sn * sn), 1e-15) << what;
      }
      // G = (1 - m) G_I + m G_II: G_I in pure tension, G_II in pure shear and compression.
      const double g = (1.0 - t.mixity) * kGI + t.mixity * mat.g_ii;
      EXPECT_NEAR(a.fracture_energy, g, 1e-14 * g) << what;
      if (t.t_s == 0.0) {
        EXPECT_EQ(a.fracture_energy, kGI) << what;
      }
      if (t.t_n <= 0.0) {
        EXPECT_NEAR(a.fracture_energy, mat.g_ii, 1e-14) << what;
      }
      // delta_c = G / (I_z t_c); the offsets put the activation traction at the origin.
      EXPECT_NEAR(a.critical_opening, g / (iz * tc), 1e-13 * g / (iz * tc)) << what;
      EXPECT_NEAR(a.opening_offset, t.t_n / kStiffness, 1e-15 * std::abs(t.t_n / kStiffness))
          << what;
      const double s0 = t.t_s / kStiffness;
      EXPECT_NEAR(a.sliding_offset, s0, 1e-15 * std::abs(s0)) << what;
      // The offsets put the shifted state at d_0 = t_c / k.
      EXPECT_NEAR(effective(0.0, 0.0, a), tc / kStiffness, 1e-14 * tc / kStiffness) << what;
      EXPECT_EQ(a.stiffness, kStiffness) << what;
      // start_energy is the caller's (the solver's: t_c^2 / (2k) times the facet area).
      EXPECT_EQ(a.start_energy, 0.0) << what;
    }
  }
  // The numbers of the glass in pure tension with Munjiza's curve: delta_c = 8 / (0.386307 *
  // 45 MPa) = 0.4602 um, about 7 d_0 (d_0 = f_t / k = 64.3 nm).
  const ActivatedJoint a =
      activateJoint(kTensile, 0.0, kStiffness, glassMaterial(16.0, SofteningKind::Munjiza));
  EXPECT_NEAR(a.critical_opening, 4.602e-7, 1e-10);
  EXPECT_NEAR(a.strength / a.stiffness, 6.4286e-8, 1e-11);
}

// ---------------------------------------------------------------------------------------------
// 4. Exact G over a full separation.

TEST(ExtrinsicLaw, FullSeparationDoesExactlyG) {
  constexpr int kSteps = 100000;
  struct Path {
    const char* traction;  // name in surfaceTractions
    const char* name;
    double u, v;  // direction in (o, s)
  };
  const double c30 = std::cos(30.0 * kPi / 180.0), s30 = std::sin(30.0 * kPi / 180.0);
  const Path paths[] = {
      {"tension", "pure opening", 1.0, 0.0},
      {"mixed", "pure opening", 1.0, 0.0},
      {"mixed", "pure sliding", 0.0, 1.0},
      {"mixed", "mixed direction", c30, s30},
      {"mixed, t_s < 0", "mixed direction", c30, -s30},
      {"pure shear", "pure sliding", 0.0, 1.0},
      {"compression", "pure sliding", 0.0, 1.0},
      {"compression, t_s < 0", "pure sliding", 0.0, -1.0},
      {"compression", "pure opening (out of contact)", 1.0, 0.0},
  };
  double worst_work = 0.0, worst_dissipation = 0.0;
  for (const Material& mat : allMaterials()) {
    for (const Traction& t : surfaceTractions(mat.cohesion)) {
      for (const Path& path : paths) {
        if (std::string(path.traction) != t.name) continue;
        const std::string what = mat.name() + " " + t.name + " " + path.name;
        const ActivatedJoint a = activateJoint(t.t_n, t.t_s, kStiffness, mat.extrinsic());
        const double u = path.u, v = path.v;
        const double d0 = a.strength / kStiffness, d_break = d0 + a.critical_opening;
        const double lambda = 1.001 * reachAlong(a, u, v, d_break);
        const PathLedger ledger = drive(a, mat.kind, 0.0, 0.0, lambda * u, lambda * v, 0.0, kSteps);
        const double g = a.fracture_energy;
        // The activation state's energy: the cohesive part t_c d_0 / 2 = t_c^2 / (2k) (which a
        // full separation releases, and the solver books as start_energy when the joint starts
        // and subtracts when it breaks), plus the contact's.
        const double cohesive0 = 0.5 * a.strength * d0;
        const double o0 = std::min(a.opening_offset, 0.0);
        const double o_end = std::min(lambda * u + a.opening_offset, 0.0);
        const double contact0 = 0.5 * kStiffness * o0 * o0;
        const double contact_end = 0.5 * kStiffness * o_end * o_end;
        EXPECT_NEAR(ledger.stored_start, extrinsicStoredEnergy(0.0, 0.0, 0.0, a, mat.kind),
                    1e-15 * g)
            << what;
        EXPECT_NEAR(ledger.stored_start, cohesive0 + contact0, 1e-12 * g) << what;
        // The work of the law from activation to separation is G (less the contact energy given
        // back when the path leaves contact): int t dd = t_c delta_c I_z.
        const double expected_work = g - (contact0 - contact_end);
        EXPECT_NEAR(ledger.work, expected_work, 1e-4 * g) << what;
        // Work minus the change of stored energy: what the separation dissipated, G plus the
        // activation state's cohesive energy (the solver's start_energy, per unit area).
        const double dissipation = ledger.work - (ledger.stored_end - ledger.stored_start);
        EXPECT_NEAR(dissipation, g + cohesive0, 1e-4 * g) << what;
        EXPECT_NEAR(ledger.stored_end, contact_end, 1e-12 * g) << what;
        // The kernel's ledger books the same; less start_energy, G exactly.
        EXPECT_NEAR(ledger.dissipated, g + cohesive0, 1e-4 * g) << what;
        EXPECT_NEAR(ledger.dissipated - 0.5 * a.strength * a.strength / kStiffness, g, 1e-4 * g)
            << what;
        worst_work = std::max(worst_work, std::abs(ledger.work - expected_work) / g);
        worst_dissipation =
            std::max(worst_dissipation, std::abs(ledger.dissipated - g - cohesive0) / g);
        // Broken at the end, not before the effective opening covered delta_c, and right after.
        EXPECT_TRUE(ledger.broken) << what;
        EXPECT_EQ(ledger.damage, 1.0) << what;
        EXPECT_FALSE(ledger.broke_early) << what;
        EXPECT_FALSE(ledger.damage_decreased) << what;
        EXPECT_GE(ledger.first_broken_d, d_break * (1.0 - 1e-9)) << what;
        EXPECT_LT(ledger.last_intact_d, d_break) << what;
        EXPECT_LT(ledger.damage_error, 1e-9) << what;  // D = (d - d_0) / delta_c on the way
        // Broken: no cohesive traction left.
        EXPECT_EQ(ledger.stress_end_tau, 0.0) << what;
        EXPECT_NEAR(ledger.stress_end_sigma,
                    kStiffness * std::min(lambda * u + a.opening_offset, 0.0), 1e-12 * kTensile)
            << what;
      }
    }
  }
  RecordProperty("worst_work_error_over_G", sci(worst_work));
  fdem::testing::recordFigure("extrinsic_law.worst_work_error", worst_work, "fraction of G");
  RecordProperty("worst_dissipation_error_over_G", sci(worst_dissipation));
  EXPECT_LT(worst_work, 1e-4);
}

// ---------------------------------------------------------------------------------------------
// 5. Elastic at fixed damage.

TEST(ExtrinsicLaw, UnloadReloadIsElasticAtFixedDamage) {
  constexpr int kSteps = 20000;
  constexpr double kDamage = 0.3;
  double worst_cycle = 0.0, worst_unload = 0.0;
  for (const Material& mat : allMaterials()) {
    const double c30 = std::cos(30.0 * kPi / 180.0), s30 = std::sin(30.0 * kPi / 180.0);
    struct Path {
      const char* traction;
      double u, v;
    };
    const Path paths[] = {{"tension", 1.0, 0.0}, {"mixed", c30, s30}, {"compression", 0.0, 1.0}};
    for (const Traction& t : surfaceTractions(mat.cohesion)) {
      for (const Path& path : paths) {
        if (std::string(path.traction) != t.name) continue;
        const std::string what = mat.name() + " " + t.name;
        const ActivatedJoint a = activateJoint(t.t_n, t.t_s, kStiffness, mat.extrinsic());
        const double g = a.fracture_energy;
        const double u = path.u, v = path.v;
        const double d0 = a.strength / kStiffness;
        const double d_damage = d0 + kDamage * a.critical_opening;
        const double lambda = reachAlong(a, u, v, d_damage);
        const double op = lambda * u, sp = lambda * v;
        const PathLedger loading = drive(a, mat.kind, 0.0, 0.0, op, sp, 0.0, kSteps);
        EXPECT_NEAR(loading.damage, kDamage, 1e-9) << what;
        const double damage = loading.damage;
        const JointPointResult at_p = extrinsicStress(op, sp, damage, a, mat.kind);
        // Unload to o = 0 (the raw separations of the activation state), reload to the point,
        // and the same through the shifted origin into contact (o^ = -d_0 / 2).
        const double targets[][2] = {{0.0, 0.0},
                                     {-a.opening_offset - 0.5 * d0 * u, -a.sliding_offset}};
        for (const auto& target : targets) {
          const PathLedger unload =
              drive(a, mat.kind, op, sp, target[0], target[1], damage, kSteps);
          const PathLedger reload =
              drive(a, mat.kind, target[0], target[1], op, sp, damage, kSteps);
          EXPECT_NEAR(unload.work + reload.work, 0.0, 1e-9 * g) << what;
          worst_cycle = std::max(worst_cycle, std::abs(unload.work + reload.work) / g);
          worst_unload = std::max(
              worst_unload, std::abs(unload.work - (unload.stored_end - unload.stored_start)) / g);
          // D unchanged (to the round-off of recomputing (d - d_0) / delta_c back at the point).
          EXPECT_LE(unload.damage_spread, 1e-14) << what;
          EXPECT_LE(reload.damage_spread, 1e-14) << what;
          EXPECT_LE(unload.dissipated + reload.dissipated, 1e-14 * g) << what;
          // No dissipation: the unloading's work is the drop of stored energy.
          EXPECT_NEAR(unload.work, unload.stored_end - unload.stored_start, 1e-7 * g) << what;
          EXPECT_NEAR(reload.stress_end_sigma, at_p.sigma, 1e-12 * a.strength) << what;
          EXPECT_NEAR(reload.stress_end_tau, at_p.tau, 1e-12 * a.strength) << what;
        }
        // Linear towards zero: halfway from the point to the shifted origin (o^, s^) = 0 the
        // stress is half the point's, and zero at the origin, with D unchanged.
        const double om = 0.5 * (op - a.opening_offset), sm = 0.5 * (sp - a.sliding_offset);
        const JointPointResult mid = extrinsicStress(om, sm, damage, a, mat.kind);
        EXPECT_NEAR(mid.sigma, 0.5 * at_p.sigma, 1e-12 * a.strength) << what;
        EXPECT_NEAR(mid.tau, 0.5 * at_p.tau, 1e-12 * a.strength) << what;
        EXPECT_EQ(mid.damage, damage) << what;
        const JointPointResult origin =
            extrinsicStress(-a.opening_offset, -a.sliding_offset, damage, a, mat.kind);
        EXPECT_NEAR(origin.sigma, 0.0, 1e-6) << what;
        EXPECT_NEAR(origin.tau, 0.0, 1e-6) << what;
        // The slope of the unloading: t_c z(D) / d_D, below the activation's k.
        if (path.v == 0.0) {
          const double slope = a.strength * softening(mat.kind, damage) / d_damage;
          EXPECT_NEAR(mid.sigma, slope * (om + a.opening_offset), 1e-9 * a.strength) << what;
          EXPECT_LT(slope, kStiffness) << what;
        }
      }
    }
  }
  RecordProperty("worst_cycle_work_over_G", sci(worst_cycle));
  fdem::testing::recordFigure("extrinsic_law.worst_cycle_work", worst_cycle, "fraction of G");
  RecordProperty("worst_unloading_work_minus_stored_drop_over_G", sci(worst_unload));
}

// ---------------------------------------------------------------------------------------------
// 6. The stiffness bound.

TEST(ExtrinsicLaw, SlopeNeverExceedsTheActivationStiffness) {
  std::mt19937_64 rng(2024);
  double worst_normal = 0.0, worst_shear = 0.0;
  for (const Material& mat : allMaterials()) {
    for (const Traction& t : surfaceTractions(mat.cohesion)) {
      const ActivatedJoint a = activateJoint(t.t_n, t.t_s, kStiffness, mat.extrinsic());
      const double d0 = a.strength / kStiffness, reach = d0 + a.critical_opening;
      std::uniform_real_distribution<double> uo(-a.opening_offset - 2.0 * d0, 1.2 * reach);
      std::uniform_real_distribution<double> us(-1.2 * reach, 1.2 * reach);
      const double h = 1e-4 * d0, hs = h;
      for (double history : {0.0, 0.1, 0.3, 0.6, 0.9}) {
        for (int i = 0; i < 400; ++i) {
          const double o = uo(rng), s = us(rng);
          const double dsig = extrinsicStress(o + h, s, history, a, mat.kind).sigma -
                              extrinsicStress(o - h, s, history, a, mat.kind).sigma;
          const double dtau = extrinsicStress(o, s + hs, history, a, mat.kind).tau -
                              extrinsicStress(o, s - hs, history, a, mat.kind).tau;
          const double normal = dsig / (2.0 * h) / kStiffness;
          const double shear = dtau / (2.0 * hs) / kStiffness;
          worst_normal = std::max(worst_normal, normal);
          worst_shear = std::max(worst_shear, shear);
          ASSERT_LE(normal, 1.0 + 1e-6)
              << mat.name() << " " << t.name << " D " << history << " o " << o << " s " << s;
          ASSERT_LE(shear, 1.0 + 1e-6)
              << mat.name() << " " << t.name << " D " << history << " o " << o << " s " << s;
        }
      }
    }
  }
  RecordProperty("worst_normal_slope_over_k", sci(worst_normal));
  RecordProperty("worst_shear_slope_over_k", sci(worst_shear));
  // The bound is reached (contact, and the intact joint below d_0), not just respected.
  EXPECT_GT(worst_normal, 1.0 - 1e-6);
  EXPECT_GT(worst_shear, 1.0 - 1e-6);
}

// ---------------------------------------------------------------------------------------------
// 7. Irreversibility and the broken point.

TEST(ExtrinsicLaw, DamageIsIrreversibleAndBrokenStaysBroken) {
  std::mt19937_64 rng(11);
  for (const Material& mat : allMaterials()) {
    for (const Traction& t : surfaceTractions(mat.cohesion)) {
      const std::string what = mat.name() + " " + t.name;
      const ActivatedJoint a = activateJoint(t.t_n, t.t_s, kStiffness, mat.extrinsic());
      const double d0 = a.strength / kStiffness, reach = d0 + a.critical_opening;
      // Open (or slide, under compression) to D = 0.5, then close back into contact: D stays.
      const double u = t.t_n > 0.0 ? 1.0 : 0.0, v = t.t_n > 0.0 ? 0.0 : 1.0;
      const double lambda = reachAlong(a, u, v, d0 + 0.5 * a.critical_opening);
      const PathLedger opening = drive(a, mat.kind, 0.0, 0.0, lambda * u, lambda * v, 0.0, 2000);
      EXPECT_FALSE(opening.damage_decreased) << what;
      EXPECT_NEAR(opening.damage, 0.5, 1e-9) << what;
      const PathLedger closing = drive(a, mat.kind, lambda * u, lambda * v,
                                       -a.opening_offset - 2.0 * d0, 0.0, opening.damage, 2000);
      EXPECT_FALSE(closing.damage_decreased) << what;
      EXPECT_EQ(closing.damage, opening.damage) << what;
      EXPECT_EQ(closing.damage_spread, 0.0) << what;

      // A random walk: D never below its history, never above 1.
      std::uniform_real_distribution<double> uo(-a.opening_offset - 2.0 * d0, 1.5 * reach);
      std::uniform_real_distribution<double> us(-1.5 * reach, 1.5 * reach);
      double damage = 0.0;
      bool broken = false;
      for (int i = 0; i < 500; ++i) {
        const JointPointResult r = extrinsicStress(uo(rng), us(rng), damage, a, mat.kind);
        ASSERT_GE(r.damage, damage) << what;
        ASSERT_LE(r.damage, 1.0) << what;
        if (broken) {
          ASSERT_TRUE(r.broken) << what;
        }
        broken = r.broken;
        damage = r.damage;
      }

      // Broken (history 1, or beyond): at the activation state and anywhere, no tension and no
      // shear, only the contact k min(o^, 0).
      for (double history : {1.0, 1.5}) {
        for (int i = 0; i < 200; ++i) {
          const double o = i == 0 ? 0.0 : uo(rng), s = i == 0 ? 0.0 : us(rng);
          const JointPointResult r = extrinsicStress(o, s, history, a, mat.kind);
          const double oh = o + a.opening_offset;
          ASSERT_TRUE(r.broken) << what;
          ASSERT_EQ(r.damage, 1.0) << what;
          ASSERT_EQ(r.tau, 0.0) << what;
          if (oh > 0.0) {
            ASSERT_EQ(r.sigma, 0.0) << what;
          } else {
            ASSERT_NEAR(r.sigma, kStiffness * oh, 1e-12 * kStiffness * std::abs(oh)) << what;
          }
          const double closed = std::min(oh, 0.0);
          ASSERT_NEAR(r.energy, 0.5 * kStiffness * closed * closed,
                      1e-12 * (0.5 * kStiffness * closed * closed) + 1e-300)
              << what;
        }
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 8. The stresses derive from the stored energy at fixed D.

TEST(ExtrinsicLaw, StressesAreTheDerivativesOfTheStoredEnergy) {
  std::mt19937_64 rng(99);
  int below = 0, on_envelope = 0, broken = 0;
  double worst = 0.0;
  for (const Material& mat : allMaterials()) {
    for (const Traction& t : surfaceTractions(mat.cohesion)) {
      const std::string what = mat.name() + " " + t.name;
      const ActivatedJoint a = activateJoint(t.t_n, t.t_s, kStiffness, mat.extrinsic());
      const double d0 = a.strength / kStiffness, reach = d0 + a.critical_opening;
      std::uniform_real_distribution<double> uo(-a.opening_offset - 2.0 * d0, 1.1 * reach);
      std::uniform_real_distribution<double> us(-1.1 * reach, 1.1 * reach);
      const double h = 1e-5 * d0, hs = h;
      for (double history : {0.0, 0.2, 0.5, 0.8}) {
        for (int i = 0; i < 300; ++i) {
          const double o = uo(rng), s = us(rng);
          const double oh = o + a.opening_offset;
          if (std::abs(oh) < 1e3 * h) continue;  // the kink of <o^> at contact
          const JointPointResult r = extrinsicStress(o, s, history, a, mat.kind);
          const double D = r.damage;
          if (r.broken)
            ++broken;
          else if (D > history)
            ++on_envelope;
          else
            ++below;
          const double fd_sigma = (extrinsicStoredEnergy(o + h, s, D, a, mat.kind) -
                                   extrinsicStoredEnergy(o - h, s, D, a, mat.kind)) /
                                  (2.0 * h);
          const double fd_tau = (extrinsicStoredEnergy(o, s + hs, D, a, mat.kind) -
                                 extrinsicStoredEnergy(o, s - hs, D, a, mat.kind)) /
                                (2.0 * hs);
          const double scale = std::max(std::hypot(r.sigma, r.tau), 1e-6 * a.strength);
          const double e_sigma = std::abs(r.sigma - fd_sigma) / scale;
          const double e_tau = std::abs(r.tau - fd_tau) / scale;
          worst = std::max({worst, e_sigma, e_tau});
          ASSERT_LE(e_sigma, 1e-6) << what << " D " << D << " o " << o << " s " << s;
          ASSERT_LE(e_tau, 1e-6) << what << " D " << D << " o " << o << " s " << s;
          ASSERT_DOUBLE_EQ(r.energy, extrinsicStoredEnergy(o, s, D, a, mat.kind)) << what;
        }
      }
    }
  }
  RecordProperty("points_below_envelope", below);
  RecordProperty("points_on_envelope", on_envelope);
  RecordProperty("points_broken", broken);
  RecordProperty("worst_relative_error", sci(worst));
  // Both branches were sampled.
  EXPECT_GT(below, 1000);
  EXPECT_GT(on_envelope, 1000);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// 9. The 3D forms (facet joints between tetrahedra): the sliding a vector in the facet's plane.

// With no second component the 3D record and law are the 2D ones, bit for bit.
TEST(ExtrinsicLaw3, ReducesToThe2DLawBitwise) {
  std::mt19937_64 rng(20261225);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), fraction(0.0, 1.0);
  std::size_t compared = 0;
  for (const Material& mat : allMaterials()) {
    for (const Traction& t : surfaceTractions(mat.cohesion)) {
      const std::string what = mat.name() + " " + t.name;
      const ActivatedJoint a = activateJoint(t.t_n, t.t_s, kStiffness, mat.extrinsic());
      const ActivatedJoint a3 = activateJoint3(t.t_n, t.t_s, 0.0, kStiffness, mat.extrinsic());
      EXPECT_EQ(a3.opening_offset, a.opening_offset) << what;
      EXPECT_EQ(a3.sliding_offset, a.sliding_offset) << what;
      EXPECT_EQ(a3.sliding_offset_2, 0.0) << what;
      EXPECT_EQ(a3.strength, a.strength) << what;
      EXPECT_EQ(a3.critical_opening, a.critical_opening) << what;
      EXPECT_EQ(a3.stiffness, a.stiffness) << what;
      EXPECT_EQ(a3.fracture_energy, a.fracture_energy) << what;
      const double scale = a.strength / kStiffness + a.critical_opening;
      for (int i = 0; i < 200; ++i) {
        const double o = 1.5 * scale * unit(rng), s = 1.5 * scale * unit(rng);
        const double damage = i % 4 == 0 ? 0.0 : fraction(rng);
        const JointPointResult r = extrinsicStress(o, s, damage, a, mat.kind);
        const JointPointResult3 r3 = extrinsicStress3(o, s, 0.0, damage, a3, mat.kind);
        EXPECT_EQ(r3.sigma, r.sigma) << what;
        EXPECT_EQ(r3.tau_1, r.tau) << what;
        EXPECT_EQ(r3.tau_2, 0.0) << what;
        EXPECT_EQ(r3.energy, r.energy) << what;
        EXPECT_EQ(r3.damage, r.damage) << what;
        EXPECT_EQ(r3.broken, r.broken) << what;
        EXPECT_EQ(r3.mode, r.mode) << what;
        EXPECT_EQ(extrinsicStoredEnergy3(o, s, 0.0, damage, a3, mat.kind),
                  extrinsicStoredEnergy(o, s, damage, a, mat.kind))
            << what;
        ++compared;
      }
    }
  }
  RecordProperty("points_compared", std::to_string(compared));
}

// Turning the activation traction and the sliding together in the facet's plane turns the shear
// stress with them and leaves the normal stress, the energy and the damage.
TEST(ExtrinsicLaw3, InvariantUnderRotationInTheFacetPlane) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), fraction(0.0, 1.0);
  double worst = 0.0;
  for (const Material& mat : allMaterials()) {
    for (const Traction& t : surfaceTractions(mat.cohesion)) {
      const ActivatedJoint a = activateJoint3(t.t_n, t.t_s, 0.0, kStiffness, mat.extrinsic());
      const double scale = a.strength / kStiffness + a.critical_opening;
      for (int i = 0; i < 50; ++i) {
        const double angle = kPi * unit(rng);
        const double c = std::cos(angle), s = std::sin(angle);
        const ActivatedJoint turned =
            activateJoint3(t.t_n, c * t.t_s, s * t.t_s, kStiffness, mat.extrinsic());
        const std::string what = mat.name() + " " + t.name + " angle " + std::to_string(angle);
        EXPECT_NEAR(turned.strength, a.strength, 1e-15 * a.strength) << what;
        EXPECT_NEAR(turned.fracture_energy, a.fracture_energy, 1e-15 * a.fracture_energy) << what;
        const double o = 1.5 * scale * unit(rng), s1 = 1.5 * scale * unit(rng),
                     s2 = 1.5 * scale * unit(rng);
        const double damage = i % 4 == 0 ? 0.0 : fraction(rng);
        const JointPointResult3 r = extrinsicStress3(o, s1, s2, damage, a, mat.kind);
        const JointPointResult3 q =
            extrinsicStress3(o, c * s1 - s * s2, s * s1 + c * s2, damage, turned, mat.kind);
        const double stress_error =
            std::max({std::abs(q.sigma - r.sigma), std::abs(q.tau_1 - (c * r.tau_1 - s * r.tau_2)),
                      std::abs(q.tau_2 - (s * r.tau_1 + c * r.tau_2))}) /
            a.strength;
        EXPECT_LT(stress_error, 1e-13) << what;
        EXPECT_NEAR(q.energy, r.energy, 1e-13 * a.strength * scale) << what;
        EXPECT_NEAR(q.damage, r.damage, 1e-12) << what;
        worst = std::max(worst, stress_error);
      }
    }
  }
  RecordProperty("worst_stress_error_over_t_c", sci(worst));
}

// A full separation along a direction out of the activation traction's plane (o, s_1, s_2 all
// moving) does G + t_c d_0 / 2 of work, G = (1 - m) G_I + m G_II with m = |t_s0|^2 / t_c^2, and
// the ledger of extrinsicDissipatedEnergy books exactly that.
TEST(ExtrinsicLaw3, FullSeparationInAMixedDirectionDissipatesG) {
  constexpr int kSteps = 100000;
  double worst = 0.0;
  for (const Material& mat : allMaterials()) {
    for (const Traction& t : surfaceTractions(mat.cohesion)) {
      const std::string what = mat.name() + " " + t.name;
      const ActivatedJoint a =
          activateJoint3(t.t_n, 0.6 * t.t_s, 0.8 * t.t_s, kStiffness, mat.extrinsic());
      const double mixity = t.mixity;
      EXPECT_NEAR(a.fracture_energy, (1.0 - mixity) * kGI + mixity * mat.g_ii, 1e-12 * kGI) << what;
      // Direction (0.5, -0.3, 0.81) normalised: opening, sliding along e1 against the traction's
      // first component and along e2 with its second.
      const double u = 0.5, v1 = -0.3, v2 = 0.81;
      const double d0 = a.strength / kStiffness, d_break = d0 + a.critical_opening;
      auto effective3 = [&](double lambda) {
        const double open = std::max(lambda * u + a.opening_offset, 0.0);
        return std::hypot(open, lambda * v1 + a.sliding_offset, lambda * v2 + a.sliding_offset_2);
      };
      double lo = 0.0, hi = 1e-9;
      while (effective3(hi) < d_break) hi *= 2.0;
      for (int i = 0; i < 200; ++i) {
        const double mid = 0.5 * (lo + hi);
        (effective3(mid) < d_break ? lo : hi) = mid;
      }
      const double lambda = 1.001 * hi;
      JointPointResult3 previous = extrinsicStress3(0.0, 0.0, 0.0, 0.0, a, mat.kind);
      const double stored_start = previous.energy;
      double damage = previous.damage, work = 0.0, booked = 0.0;
      for (int i = 1; i <= kSteps; ++i) {
        const double step = lambda / kSteps;
        const double l = lambda * i / kSteps;
        const JointPointResult3 r = extrinsicStress3(l * u, l * v1, l * v2, damage, a, mat.kind);
        work += 0.5 * step *
                ((previous.sigma + r.sigma) * u + (previous.tau_1 + r.tau_1) * v1 +
                 (previous.tau_2 + r.tau_2) * v2);
        booked += extrinsicDissipatedEnergy(r.damage, a, mat.kind) -
                  extrinsicDissipatedEnergy(damage, a, mat.kind);
        damage = r.damage;
        previous = r;
      }
      EXPECT_TRUE(previous.broken) << what;
      const double g = a.fracture_energy, cohesive0 = 0.5 * a.strength * d0;
      const double stored_end = previous.energy;
      const double dissipation = work - (stored_end - stored_start);
      EXPECT_NEAR(dissipation, g + cohesive0, 1e-4 * g) << what;
      EXPECT_NEAR(booked - cohesive0, g, 1e-12 * g) << what;
      worst = std::max(worst, std::abs(dissipation - g - cohesive0) / g);
    }
  }
  RecordProperty("worst_dissipation_error_over_G", sci(worst));
}
