// The tetrahedra's material laws (materials3d.hpp) against closed forms: zero at F = I, Hooke's
// law at small strain, P = dW/dF, objectivity, Prony relaxation, and the plane-strain 2D laws as
// the special case F_zz = 1.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "fdem/solver/kernels/materials.hpp"
#include "fdem/solver/kernels/materials3d.hpp"

namespace {

using namespace fdem::solver;

constexpr Mat3 kIdentity{1, 0, 0, 0, 1, 0, 0, 0, 1};
constexpr Mat3 kNoRate{};

// Records a measured figure in the test's XML output (--gtest_output=xml), to 3 digits.
void record(const char* key, double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", value);
  ::testing::Test::RecordProperty(key, text);
}

// Deterministic pseudo-random numbers in [-1, 1) (no global state).
struct Lcg {
  std::uint64_t s;
  double next() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) / 4503599627370496.0 - 1.0;  // 2^52
  }
};

Mat3 mul(const Mat3& a, const Mat3& b) {
  Mat3 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[3 * i + j] += a[3 * i + k] * b[3 * k + j];
  return c;
}
Mat3 transpose(const Mat3& a) {
  return {a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]};
}
double det(const Mat3& F) {
  return F[0] * (F[4] * F[8] - F[5] * F[7]) - F[1] * (F[3] * F[8] - F[5] * F[6]) +
         F[2] * (F[3] * F[7] - F[4] * F[6]);
}
Mat3 inverse(const Mat3& F) {
  const double J = det(F);
  return {(F[4] * F[8] - F[5] * F[7]) / J, (F[2] * F[7] - F[1] * F[8]) / J,
          (F[1] * F[5] - F[2] * F[4]) / J, (F[5] * F[6] - F[3] * F[8]) / J,
          (F[0] * F[8] - F[2] * F[6]) / J, (F[2] * F[3] - F[0] * F[5]) / J,
          (F[3] * F[7] - F[4] * F[6]) / J, (F[1] * F[6] - F[0] * F[7]) / J,
          (F[0] * F[4] - F[1] * F[3]) / J};
}
// Rotation by `angle` about the unit axis along (ax, ay, az) (Rodrigues).
Mat3 rotation(double angle, double ax, double ay, double az) {
  const double n = std::sqrt(ax * ax + ay * ay + az * az);
  ax /= n;
  ay /= n;
  az /= n;
  const double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  return {c + t * ax * ax,      t * ax * ay - s * az, t * ax * az + s * ay,
          t * ax * ay + s * az, c + t * ay * ay,      t * ay * az - s * ax,
          t * ax * az - s * ay, t * ay * az + s * ax, c + t * az * az};
}

Mat3 asMatrix(const Stress3& s) {
  return {s.xx, s.xy, s.zx, s.xy, s.yy, s.yz, s.zx, s.yz, s.zz};
}
Stress3 asStress(const Mat3& m) {
  return {m[0], m[4], m[8], m[1], m[5], m[6]};
}
Stress3 rotate(const Stress3& s, const Mat3& R) {
  return asStress(mul(mul(R, asMatrix(s)), transpose(R)));
}
double maxAbs(const Stress3& s) {
  return std::max({std::abs(s.xx), std::abs(s.yy), std::abs(s.zz), std::abs(s.xy), std::abs(s.yz),
                   std::abs(s.zx)});
}
// Largest component difference over the larger of the two stresses' largest components.
double relativeDifference(const Stress3& a, const Stress3& b) {
  const double d =
      maxAbs({a.xx - b.xx, a.yy - b.yy, a.zz - b.zz, a.xy - b.xy, a.yz - b.yz, a.zx - b.zx});
  return d / std::max(maxAbs(a), maxAbs(b));
}

struct Lame {
  double lambda, mu;
};
Lame lame(double E, double nu) {
  return {E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))};
}

// Random F = I + 0.35 (random) with 0.7 <= J <= 1.4.
std::vector<Mat3> randomDeformations(int count, std::uint64_t seed) {
  Lcg rng{seed};
  std::vector<Mat3> out;
  while (static_cast<int>(out.size()) < count) {
    Mat3 F = kIdentity;
    for (double& f : F) f += 0.35 * rng.next();
    const double J = det(F);
    if (J >= 0.7 && J <= 1.4) out.push_back(F);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Zero state and small strain

TEST(Materials3d, ZeroStressAndEnergyAtIdentity) {
  const NeoHookeanParams nh{3.0e9, 2.0e9, 0.0};
  const Stress3 s = neoHookeanStress3(kIdentity, kNoRate, nh);
  EXPECT_EQ(maxAbs(s), 0.0);
  EXPECT_EQ(neoHookeanEnergyDensity3(kIdentity, nh), 0.0);
  const PronyParams ve{2e9, 0.69e6, {999.31e6, 5e6}, {12.6, 100.0}, 0.0};
  std::vector<double> h(pronyHistoryStride3(2), 0.0);
  EXPECT_EQ(maxAbs(viscoelasticStress3(kIdentity, kNoRate, 1e-3, ve, h)), 0.0);
  EXPECT_EQ(viscoelasticEnergyDensity3(kIdentity, ve), 0.0);
}

// At strain 1e-7 both laws are Hooke's: sigma = lambda tr(eps) I + 2 mu eps with the 3D Lame
// constants (viscoelastic: lambda = K - 2/3 G_0, mu = G_0 on the first, short step).
TEST(Materials3d, SmallStrainLimitIsHooke) {
  const double E = 70e9, nu = 0.22, eps = 1e-7;
  const Lame l = lame(E, nu);
  const NeoHookeanParams nh{l.lambda, l.mu, 0.0};
  // A Prony law with the same instantaneous moduli: K = lambda + 2/3 mu, G_0 = mu.
  const PronyParams ve{l.lambda + 2.0 / 3.0 * l.mu, 0.3 * l.mu, {0.7 * l.mu}, {10.0}, 0.0};
  const double dt = 1e-14;  // exp(-beta dt / 2) = 1 - 5e-14: the instantaneous response
  double worst = 0.0;
  auto check = [&](const Stress3& got, const Stress3& want) {
    worst = std::max(worst, relativeDifference(got, want));
  };
  for (int axis = 0; axis < 3; ++axis) {
    Mat3 F = kIdentity;
    F[4 * axis] += eps;  // uniaxial strain along `axis`
    Stress3 want;
    double* w[3] = {&want.xx, &want.yy, &want.zz};
    for (int k = 0; k < 3; ++k) *w[k] = (l.lambda + (k == axis ? 2 * l.mu : 0.0)) * eps;
    check(neoHookeanStress3(F, kNoRate, nh), want);
    std::vector<double> h(pronyHistoryStride3(1), 0.0);
    check(viscoelasticStress3(F, kNoRate, dt, ve, h), want);
  }
  // Engineering shear gamma in each plane: sigma = mu gamma there, nothing else.
  const int entry[3] = {1, 5, 6};  // F_xy, F_yz, F_zx
  for (int plane = 0; plane < 3; ++plane) {
    Mat3 F = kIdentity;
    F[entry[plane]] = eps;
    Stress3 want;
    double* w[3] = {&want.xy, &want.yz, &want.zx};
    *w[plane] = l.mu * eps;
    // The neo-Hookean's normal stresses are mu gamma^2 = 1e-14 of the shear: within tolerance.
    check(neoHookeanStress3(F, kNoRate, nh), want);
    std::vector<double> h(pronyHistoryStride3(1), 0.0);
    check(viscoelasticStress3(F, kNoRate, dt, ve, h), want);
  }
  EXPECT_LT(worst, 1e-6);
  record("worst_relative", worst);
}

// ---------------------------------------------------------------------------------------------
// Energy consistency: P = J sigma F^-T = dW/dF (central differences on the nine entries).

template <class Stress, class Energy>
double worstEnergyStressMismatch(Stress stress, Energy energy) {
  double worst = 0.0;
  for (const Mat3& F : randomDeformations(8, 77)) {
    const Stress3 s = stress(F);
    const double J = det(F);
    const Mat3 P = mul(asMatrix({J * s.xx, J * s.yy, J * s.zz, J * s.xy, J * s.yz, J * s.zx}),
                       transpose(inverse(F)));
    double p_max = 0.0;
    for (double c : P) p_max = std::max(p_max, std::abs(c));
    for (int k = 0; k < 9; ++k) {
      const double h = 1e-5;
      Mat3 fp = F, fm = F;
      fp[k] += h;
      fm[k] -= h;
      const double dw = (energy(fp) - energy(fm)) / (2 * h);
      worst = std::max(worst, std::abs(dw - P[k]) / p_max);
    }
  }
  return worst;
}

TEST(Materials3d, NeoHookeanEnergyIsConsistentWithStress) {
  const NeoHookeanParams p{2.3, 1.1, 0.0};
  const double worst =
      worstEnergyStressMismatch([&](const Mat3& F) { return neoHookeanStress3(F, kNoRate, p); },
                                [&](const Mat3& F) { return neoHookeanEnergyDensity3(F, p); });
  EXPECT_LT(worst, 1e-6);
  record("worst_relative", worst);
}

// With all g_i = 0 the viscoelastic law is the hyperelastic (G_inf, K) law and W is exact.
TEST(Materials3d, ViscoelasticWithoutPronyTermsIsHyperelastic) {
  const PronyParams p{3.0, 0.7, {0.0, 0.0}, {20.0, 400.0}, 0.0};
  std::vector<double> h(pronyHistoryStride3(2), 0.0);
  const double worst = worstEnergyStressMismatch(
      [&](const Mat3& F) { return viscoelasticStress3(F, kNoRate, 1e-3, p, h); },
      [&](const Mat3& F) { return viscoelasticEnergyDensity3(F, p); });
  EXPECT_LT(worst, 1e-6);
  record("worst_relative", worst);
}

// The viscoelastic pressure is the volumetric law's alone, whatever the history.
TEST(Materials3d, ViscoelasticPressureComesFromBulkModulusOnly) {
  const PronyParams p{4.0, 0.5, {3.0, 1.0}, {10.0, 1.0}, 0.0};
  std::vector<double> h(pronyHistoryStride3(2), 0.0);
  for (int n = 1; n <= 40; ++n) {
    const double t = 0.05 * n;
    const Mat3 F = mul(rotation(0.3 * t, 1, 2, 3),
                       Mat3{1.0 + 0.5 * t, 0.4 * t, 0.1 * t, -0.1 * t, 1.0 - 0.2 * t, 0.2 * t,
                            0.3 * t, -0.1 * t, 1.0 + 0.1 * t});
    const Stress3 s = viscoelasticStress3(F, kNoRate, 0.05, p, h);
    const double J = det(F);
    EXPECT_NEAR((s.xx + s.yy + s.zz) / 3.0, 0.5 * p.bulk * (J - 1.0 / J), 1e-12);
  }
}

TEST(Materials3d, RejectsShortHistoryAndMismatchedTerms) {
  const PronyParams p{2.0, 1.0, {1.0}, {1.0}, 0.0};
  std::vector<double> h(pronyHistoryStride3(1) - 1, 0.0);
  EXPECT_THROW(viscoelasticStress3(kIdentity, kNoRate, 0.1, p, h), std::invalid_argument);
  const PronyParams q{2.0, 1.0, {1.0, 2.0}, {1.0}, 0.0};
  std::vector<double> h2(pronyHistoryStride3(2), 0.0);
  EXPECT_THROW(viscoelasticStress3(kIdentity, kNoRate, 0.1, q, h2), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Objectivity: sigma(R F) = R sigma(F) R^T.

TEST(Materials3d, NeoHookeanIsObjective) {
  const NeoHookeanParams p{2.0, 1.0, 0.3};
  const Mat3 L{0.2, 0.1, -0.3, 0.4, -0.4, 0.05, 0.1, 0.2, 0.3};
  double worst = 0.0;
  for (const Mat3& F : randomDeformations(5, 11)) {
    const Mat3 R = rotation(1.1, 0.3, -1.0, 0.7);
    // The rate rotates too: L' = R L R^T (a superposed spin would add only a skew part).
    const Stress3 s = neoHookeanStress3(F, L, p);
    const Stress3 sr = neoHookeanStress3(mul(R, F), mul(mul(R, L), transpose(R)), p);
    worst = std::max(worst, relativeDifference(sr, rotate(s, R)));
  }
  EXPECT_LT(worst, 1e-13);
  record("worst_relative", worst);
}

// A whole deformation history under a rotation R(t) about a turning axis: every stress rotates
// with it, the internal variables being held in the reference configuration.
TEST(Materials3d, ViscoelasticIsObjectiveUnderRotatingHistory) {
  const PronyParams p{4.0, 0.5, {3.0, 1.0}, {10.0, 1.0}, 0.0};
  std::vector<double> h(pronyHistoryStride3(2), 0.0), hr(pronyHistoryStride3(2), 0.0);
  const double dt = 0.05;
  double worst = 0.0, largest = 0.0;
  for (int n = 1; n <= 60; ++n) {
    const double t = dt * n;
    const Mat3 F{1.0 + 0.6 * t,         0.5 * std::sin(t), 0.1 * t,   -0.1 * t,     1.0 - 0.15 * t,
                 0.3 * std::sin(2 * t), 0.2 * t,           -0.05 * t, 1.0 + 0.1 * t};
    const Mat3 R = rotation(0.7 * t + 0.3, 1.0, std::cos(t), std::sin(3 * t));
    const Stress3 s = viscoelasticStress3(F, kNoRate, dt, p, h);
    const Stress3 sr = viscoelasticStress3(mul(R, F), kNoRate, dt, p, hr);
    worst = std::max(worst, relativeDifference(sr, rotate(s, R)));
    largest = std::max(largest, maxAbs(s));
  }
  EXPECT_GT(largest, 0.1);  // the history is not trivially small
  EXPECT_LT(worst, 1e-12);
  record("worst_relative", worst);
}

// ---------------------------------------------------------------------------------------------
// Relaxation

// A small shear strain applied in one step and held relaxes as G(t) = G_inf + sum g_i
// exp(-beta_i t); the midpoint recursion places the jump at mid-step, so step n is at time
// (n - 1/2) dt after it. In each of the three shear planes.
TEST(Materials3d, StepShearRelaxesAsPronySeries) {
  const PronyParams p{50e6, 1e6, {4e6, 2e6}, {200.0, 5.0}, 0.0};
  const double gamma = 1e-6, dt = 1e-3;
  const int entry[3] = {1, 5, 6};  // F_xy, F_yz, F_zx
  double worst = 0.0;
  for (int plane = 0; plane < 3; ++plane) {
    Mat3 F = kIdentity;
    F[entry[plane]] = gamma;
    auto shear = [&](const Stress3& s) { return plane == 0 ? s.xy : plane == 1 ? s.yz : s.zx; };
    std::vector<double> h(pronyHistoryStride3(2), 0.0);
    const int steps = static_cast<int>(6.0 / 5.0 / dt);  // six times the slowest decay time
    for (int n = 1; n <= steps; ++n) {
      const Stress3 s = viscoelasticStress3(F, kNoRate, dt, p, h);
      const double t = (n - 0.5) * dt;
      const double G = p.long_term_shear + p.shear[0] * std::exp(-p.decay[0] * t) +
                       p.shear[1] * std::exp(-p.decay[1] * t);
      worst = std::max(worst, std::abs(shear(s) / gamma - G) / G);
    }
    // The instantaneous response, on a fresh history and a step much shorter than 1/beta_i.
    std::vector<double> h0(pronyHistoryStride3(2), 0.0);
    const Stress3 s0 = viscoelasticStress3(F, kNoRate, 1e-12, p, h0);
    EXPECT_NEAR(shear(s0) / gamma, p.instantaneousShear(), 1e-6 * p.instantaneousShear());
  }
  EXPECT_LT(worst, 1e-3);
  record("worst_relative", worst);
}

// ---------------------------------------------------------------------------------------------
// Plane strain: F_zz = 1 and no out-of-plane shear give the 2D laws.

Mat3 embed(const Mat2& a, double zz) {
  return {a[0], a[1], 0.0, a[2], a[3], 0.0, 0.0, 0.0, zz};
}
double relativeTo2d(const Stress3& s3, const Stress2& s2) {
  const Stress3 s{s2.xx, s2.yy, s2.zz, s2.xy, 0.0, 0.0};
  return relativeDifference(s3, s);
}

TEST(Materials3d, ReducesToPlaneStrain2d) {
  const NeoHookeanParams nh{2.3, 1.1, 0.4};
  const PronyParams ve{4.0, 0.5, {3.0, 1.0}, {10.0, 1.0}, 0.2};
  std::vector<double> h2(pronyHistoryStride(2), 0.0), h3(pronyHistoryStride3(2), 0.0);
  const double dt = 0.05;
  double worst = 0.0;
  for (int n = 1; n <= 30; ++n) {
    const double t = dt * n;
    const Mat2 F2{1.0 + 0.5 * t, 0.4 * std::sin(t), -0.2 * t, 1.0 - 0.15 * t};
    const Mat2 L2{0.3 * std::cos(t), 0.2, -0.4 * t, 0.1};
    const Mat3 F3 = embed(F2, 1.0), L3 = embed(L2, 0.0);
    const Stress3 a = neoHookeanStress3(F3, L3, nh);
    EXPECT_EQ(a.yz, 0.0);
    EXPECT_EQ(a.zx, 0.0);
    worst = std::max(worst, relativeTo2d(a, neoHookeanStress(F2, L2, nh, PlaneKind::Strain)));
    EXPECT_NEAR(neoHookeanEnergyDensity3(F3, nh),
                neoHookeanEnergyDensity(F2, nh, PlaneKind::Strain),
                1e-12 * neoHookeanEnergyDensity3(F3, nh));
    const Stress3 b = viscoelasticStress3(F3, L3, dt, ve, h3);
    EXPECT_EQ(b.yz, 0.0);
    EXPECT_EQ(b.zx, 0.0);
    worst = std::max(worst, relativeTo2d(b, viscoelasticStress(F2, L2, dt, ve, h2)));
    EXPECT_NEAR(viscoelasticEnergyDensity3(F3, ve), viscoelasticEnergyDensity(F2, ve),
                1e-12 * viscoelasticEnergyDensity3(F3, ve));
  }
  EXPECT_LT(worst, 1e-12);
  record("worst_relative", worst);
}

}  // namespace

// The smoothing domains' pass takes stress and energy from one call (materials3d.hpp): the same
// bits as the two calls it replaces, for the neo-Hookean law and, step after step with its history
// and the law's hoisted Prony factors, for the viscoelastic one.
TEST(Materials3d, StressAndEnergyTogetherAreTheSameBitsAsApart) {
  Lcg rng{17};
  const NeoHookeanParams elastic{2.9e10, 2.87e10, 0.0};
  const PronyParams prony{2e9, 0.69e6, {999.31e6, 3e6}, {12.6, 4e4}, 0.0};
  const double dt = 5e-9;
  const PronyStep step = pronyStep(prony, dt);
  ASSERT_TRUE(step.hoisted);
  std::vector<double> apart(pronyHistoryStride3(2), 0.0), together = apart;
  for (int sample = 0; sample < 200; ++sample) {
    Mat3 F = kIdentity;
    for (double& f : F) f += 0.2 * rng.next();
    double energy = -1.0;
    const Stress3 s = neoHookeanStressEnergy3(F, elastic, energy);
    const Stress3 expected = neoHookeanStress3(F, kNoRate, elastic);
    ASSERT_EQ(0, std::memcmp(&s, &expected, sizeof s)) << sample;
    ASSERT_EQ(energy, neoHookeanEnergyDensity3(F, elastic)) << sample;
    const Stress3 v = viscoelasticStressEnergy3(F, dt, prony, step, together, energy);
    const Stress3 v_expected = viscoelasticStress3(F, kNoRate, dt, prony, apart);
    ASSERT_EQ(0, std::memcmp(&v, &v_expected, sizeof v)) << sample;
    ASSERT_EQ(energy, viscoelasticEnergyDensity3(F, prony)) << sample;
    ASSERT_EQ(0, std::memcmp(apart.data(), together.data(), apart.size() * sizeof(double)))
        << sample;
  }
}
