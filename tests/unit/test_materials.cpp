// Material laws against closed forms: neo-Hookean stretch/shear stresses, the small-strain limit,
// energy-stress and energy-force consistency, damping, and the Prony viscoelastic law's relaxation,
// slow-loading limit and objectivity.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "fdem/solver/kernels/element_forces.hpp"
#include "fdem/solver/kernels/materials.hpp"
#include "fdem/solver/state.hpp"

namespace {

using namespace fdem::solver;

constexpr Mat2 kIdentity{1.0, 0.0, 0.0, 1.0};
constexpr Mat2 kNoRate{0.0, 0.0, 0.0, 0.0};

Mat2 mul(const Mat2& a, const Mat2& b) {
  return {a[0] * b[0] + a[1] * b[2], a[0] * b[1] + a[1] * b[3], a[2] * b[0] + a[3] * b[2],
          a[2] * b[1] + a[3] * b[3]};
}
Mat2 rotation(double angle) {
  return {std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle)};
}
double det(const Mat2& a) {
  return a[0] * a[3] - a[1] * a[2];
}

// R sigma R^T of the in-plane block (zz unchanged).
Stress2 rotate(const Stress2& s, const Mat2& R) {
  const Mat2 S{s.xx, s.xy, s.xy, s.yy};
  const Mat2 Rt{R[0], R[2], R[1], R[3]};
  const Mat2 r = mul(mul(R, S), Rt);
  return {r[0], r[3], r[1], s.zz};
}

// Lame constants of (E, nu); plane stress replaces lambda with lambda*.
struct Lame {
  double lambda, mu;
};
Lame lame(double E, double nu) {
  return {E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))};
}
double lambdaStar(const Lame& l) {
  return 2 * l.mu * l.lambda / (l.lambda + 2 * l.mu);
}

void expectStress(const Stress2& got, const Stress2& want, double tol) {
  EXPECT_NEAR(got.xx, want.xx, tol);
  EXPECT_NEAR(got.yy, want.yy, tol);
  EXPECT_NEAR(got.xy, want.xy, tol);
  EXPECT_NEAR(got.zz, want.zz, tol);
}

double maxAbs(const Stress2& s) {
  return std::max({std::abs(s.xx), std::abs(s.yy), std::abs(s.xy), std::abs(s.zz)});
}

// ---------------------------------------------------------------------------------------------
// Neo-Hookean

TEST(NeoHookean, ZeroStressAndEnergyAtIdentity) {
  const NeoHookeanParams p{3.0e9, 2.0e9, 0.0};
  for (PlaneKind plane : {PlaneKind::Strain, PlaneKind::Stress}) {
    expectStress(neoHookeanStress(kIdentity, kNoRate, p, plane), {}, 0.0);
    EXPECT_EQ(neoHookeanEnergyDensity(kIdentity, p, plane), 0.0);
  }
}

TEST(NeoHookean, UniaxialStretchClosedForm) {
  const NeoHookeanParams p{2.0, 1.0, 0.0};
  for (double s : {0.6, 1.3, 2.5}) {
    const Mat2 F{s, 0.0, 0.0, 1.0};
    const double vol = 0.5 * p.lambda * (s - 1.0 / s);
    const Stress2 want{p.mu / s * (s * s - 1.0) + vol, vol, 0.0, vol};
    expectStress(neoHookeanStress(F, kNoRate, p, PlaneKind::Strain), want, 1e-14);
    const Stress2 want_ps{want.xx, want.yy, 0.0, 0.0};
    expectStress(neoHookeanStress(F, kNoRate, p, PlaneKind::Stress), want_ps, 1e-14);
  }
}

TEST(NeoHookean, BiaxialStretchClosedForm) {
  const NeoHookeanParams p{5.0, 1.5, 0.0};
  const double a = 1.4, b = 0.8, J = a * b;
  const double vol = 0.5 * p.lambda * (J - 1.0 / J);
  const Stress2 want{p.mu / J * (a * a - 1) + vol, p.mu / J * (b * b - 1) + vol, 0.0, vol};
  expectStress(neoHookeanStress({a, 0.0, 0.0, b}, kNoRate, p, PlaneKind::Strain), want, 1e-13);
  // Rotated principal axes: the stress rotates with them.
  const Mat2 R = rotation(0.4);
  const Mat2 F = mul(mul(R, Mat2{a, 0.0, 0.0, b}), Mat2{R[0], R[2], R[1], R[3]});
  expectStress(neoHookeanStress(F, kNoRate, p, PlaneKind::Strain), rotate(want, R), 1e-13);
}

TEST(NeoHookean, SimpleShearClosedForm) {
  const NeoHookeanParams p{7.0, 2.0, 0.0};
  const double g = 0.3;
  // J = 1: no volumetric stress; B = [[1 + g^2, g], [g, 1]].
  const Stress2 want{p.mu * g * g, 0.0, p.mu * g, 0.0};
  expectStress(neoHookeanStress({1.0, g, 0.0, 1.0}, kNoRate, p, PlaneKind::Strain), want, 1e-14);
}

TEST(NeoHookean, SmallStrainLimitIsLinearElasticity) {
  const double E = 70e9, nu = 0.22, eps = 1e-7;
  const Lame l = lame(E, nu);
  // Plane strain, uniaxial strain: sigma_xx = (lambda + 2 mu) eps, sigma_yy = sigma_zz = lambda
  // eps.
  const NeoHookeanParams pe{l.lambda, l.mu, 0.0};
  const Stress2 se = neoHookeanStress({1 + eps, 0.0, 0.0, 1.0}, kNoRate, pe, PlaneKind::Strain);
  EXPECT_NEAR(se.xx / eps, l.lambda + 2 * l.mu, 1e-5 * E);
  EXPECT_NEAR(se.yy / eps, l.lambda, 1e-5 * E);
  EXPECT_NEAR(se.zz / eps, l.lambda, 1e-5 * E);
  EXPECT_NEAR(E * nu / ((1 + nu) * (1 - 2 * nu)) + E / (1 + nu), l.lambda + 2 * l.mu, 1e-6);
  // Plane stress with lambda*: sigma_xx = E/(1 - nu^2) eps, sigma_yy = nu E/(1 - nu^2) eps.
  const NeoHookeanParams ps{lambdaStar(l), l.mu, 0.0};
  const Stress2 ss = neoHookeanStress({1 + eps, 0.0, 0.0, 1.0}, kNoRate, ps, PlaneKind::Stress);
  EXPECT_NEAR(ss.xx / eps, E / (1 - nu * nu), 1e-5 * E);
  EXPECT_NEAR(ss.yy / eps, nu * E / (1 - nu * nu), 1e-5 * E);
  EXPECT_EQ(ss.zz, 0.0);
  // Engineering shear gamma: sigma_xy = mu gamma in both.
  const Stress2 sh = neoHookeanStress({1.0, eps, 0.0, 1.0}, kNoRate, ps, PlaneKind::Stress);
  EXPECT_NEAR(sh.xy / eps, l.mu, 1e-5 * E);
}

// P = J sigma F^-T must equal dW/dF (central differences on the four entries of F).
TEST(NeoHookean, EnergyIsConsistentWithStress) {
  const NeoHookeanParams p{2.3, 1.1, 0.0};
  const std::vector<Mat2> states{
      {1.3, 0.2, -0.1, 0.9}, {0.7, -0.4, 0.3, 1.6}, {1.5, 0.3, 0.0, 1.0}, {2.2, 0.0, 0.5, 0.6}};
  for (PlaneKind plane : {PlaneKind::Strain, PlaneKind::Stress}) {
    for (const Mat2& F : states) {
      const Stress2 s = neoHookeanStress(F, kNoRate, p, plane);
      const double J = det(F);
      const Mat2 f_inv_t{F[3] / J, -F[2] / J, -F[1] / J, F[0] / J};
      const Mat2 P = mul(Mat2{J * s.xx, J * s.xy, J * s.xy, J * s.yy}, f_inv_t);
      for (int k = 0; k < 4; ++k) {
        const double h = 1e-6;
        Mat2 fp = F, fm = F;
        fp[k] += h;
        fm[k] -= h;
        const double dw =
            (neoHookeanEnergyDensity(fp, p, plane) - neoHookeanEnergyDensity(fm, p, plane)) /
            (2 * h);
        EXPECT_NEAR(dw, P[k], 1e-8) << "entry " << k;
      }
    }
  }
}

TEST(NeoHookean, DampingAddsEtaD) {
  const NeoHookeanParams p{2.0, 1.0, 0.25};
  const Mat2 D{0.4, -0.2, -0.2, 1.2};
  for (PlaneKind plane : {PlaneKind::Strain, PlaneKind::Stress}) {
    // At F = I only the damping term remains; no zz damping term.
    expectStress(neoHookeanStress(kIdentity, D, p, plane), {0.1, 0.3, -0.05, 0.0}, 1e-15);
    const Mat2 F{1.2, 0.1, 0.0, 0.9};
    const NeoHookeanParams undamped{p.lambda, p.mu, 0.0};
    const Stress2 a = neoHookeanStress(F, D, p, plane);
    const Stress2 b = neoHookeanStress(F, kNoRate, undamped, plane);
    expectStress(a, {b.xx + 0.1, b.yy + 0.3, b.xy - 0.05, b.zz}, 1e-14);
  }
}

// ---------------------------------------------------------------------------------------------
// Element kernel: nodal forces = -d(strain energy)/dx for undamped laws.

struct OneElement {
  ElementState el;
  NodeIncidence inc;
  std::vector<double> x;
  std::vector<double> v;
};

OneElement oneElement(const std::vector<double>& x0, int history_stride) {
  OneElement o;
  o.x = x0;
  o.v.assign(6, 0.0);
  o.el.nodes = {0, 1, 2};
  o.el.material = {0};
  o.el.body = {0};
  o.el.ply = {0};
  o.el.inv_ref.resize(4);
  o.el.area0.resize(1);
  EXPECT_TRUE(referenceGeometry(&x0[0], &x0[2], &x0[4], o.el.inv_ref.data(), o.el.area0[0]));
  o.el.stress.assign(4, 0.0);
  o.el.strain_energy.assign(1, 0.0);
  o.el.nodal_force.assign(6, 0.0);
  o.el.assignHistory(history_stride, [](std::size_t) { return true; });
  o.inc = buildNodeIncidence(3, o.el.nodes, 3);
  return o;
}

void expectForceIsMinusEnergyGradient(const MaterialLaw& law, PlaneKind plane, int stride) {
  const std::vector<double> x0{0.1, -0.2, 1.3, 0.1, 0.4, 0.9};
  OneElement o = oneElement(x0, stride);
  const std::vector<MaterialLaw> table{law};
  ElementForceParams p{table, plane, 0.037, 1e-3};
  // A large, non-symmetric deformation (stretch, shear, rotation) plus a translation.
  const Mat2 F = mul(rotation(0.5), Mat2{1.4, 0.35, -0.1, 0.8});
  for (int i = 0; i < 3; ++i) {
    o.x[2 * i] = F[0] * x0[2 * i] + F[1] * x0[2 * i + 1] + 0.2;
    o.x[2 * i + 1] = F[2] * x0[2 * i] + F[3] * x0[2 * i + 1] - 0.3;
  }
  ASSERT_EQ(computeElementForces(p, o.x, o.v, o.el).first_inverted, -1);
  const std::vector<double> f = o.el.nodal_force;
  double f_max = 0;
  for (double c : f) f_max = std::max(f_max, std::abs(c));
  ASSERT_GT(f_max, 0.0);
  auto energy = [&](const std::vector<double>& x) {
    OneElement q = o;
    computeElementForces(p, x, q.v, q.el);
    return q.el.strain_energy[0];
  };
  for (int dof = 0; dof < 6; ++dof) {
    const double h = 1e-6;
    std::vector<double> xp = o.x, xm = o.x;
    xp[dof] += h;
    xm[dof] -= h;
    const double grad = (energy(xp) - energy(xm)) / (2 * h);
    EXPECT_NEAR(f[dof], -grad, 1e-7 * f_max) << "dof " << dof;
  }
}

TEST(ElementEnergy, NeoHookeanForcesAreMinusEnergyGradient) {
  MaterialLaw law;
  law.kind = LawKind::NeoHookean;
  law.neo_hookean = {2.0, 1.0, 0.0};
  expectForceIsMinusEnergyGradient(law, PlaneKind::Strain, 0);
  // Plane stress: the same formula with lambda* is its own consistent energy.
  law.neo_hookean.lambda = lambdaStar({2.0, 1.0});
  expectForceIsMinusEnergyGradient(law, PlaneKind::Stress, 0);
}

TEST(ElementEnergy, ViscoelasticWithoutPronyTermsIsHyperelastic) {
  MaterialLaw law;
  law.kind = LawKind::Viscoelastic;
  law.prony = {3.0, 0.7, {0.0, 0.0}, {20.0, 400.0}, 0.0};
  expectForceIsMinusEnergyGradient(law, PlaneKind::Strain, pronyHistoryStride(2));
}

// ---------------------------------------------------------------------------------------------
// Viscoelastic (Prony) law

// The (G, K) hyperelastic closed form for plane-strain F = diag(s, 1):
// sigma = G/J dev(J^(-2/3) B) + K/2 (J - 1/J).
Stress2 hyperelasticUniaxial(double s, double G, double K) {
  const double c = std::pow(s, -5.0 / 3.0);
  const double vol = 0.5 * K * (s - 1.0 / s);
  return {G * c * 2.0 / 3.0 * (s * s - 1) + vol, -G * c / 3.0 * (s * s - 1) + vol, 0.0,
          -G * c / 3.0 * (s * s - 1) + vol};
}

TEST(Viscoelastic, InstantaneousShearSumsTerms) {
  const PronyParams p{2e9, 0.69e6, {999.31e6, 5e6}, {12.6, 100.0}, 0.0};
  EXPECT_DOUBLE_EQ(p.instantaneousShear(), 0.69e6 + 999.31e6 + 5e6);
}

TEST(Viscoelastic, RejectsShortHistory) {
  const PronyParams p{2.0, 1.0, {1.0}, {1.0}, 0.0};
  std::vector<double> h(4, 0.0);
  EXPECT_THROW(viscoelasticStress(kIdentity, kNoRate, 0.1, p, h), std::invalid_argument);
}

// (a) all g_i = 0: the (G_inf, K) law, whatever the path, the step or the history.
TEST(Viscoelastic, ZeroPronyTermsIsHyperelastic) {
  const PronyParams p{3.0, 0.7, {0.0, 0.0}, {5.0, 50.0}, 0.0};
  std::vector<double> h(pronyHistoryStride(2), 0.0);
  expectStress(viscoelasticStress(kIdentity, kNoRate, 0.1, p, h), {}, 1e-15);
  for (double s : {1.0001, 1.2, 0.8, 1.8}) {
    const Stress2 got = viscoelasticStress({s, 0.0, 0.0, 1.0}, kNoRate, 0.01, p, h);
    expectStress(got, hyperelasticUniaxial(s, 0.7, 3.0), 1e-13);
  }
  // Small-strain limit: P-wave modulus K + 4/3 G.
  std::vector<double> h2(pronyHistoryStride(2), 0.0);
  const double eps = 1e-7;
  const Stress2 s = viscoelasticStress({1 + eps, 0.0, 0.0, 1.0}, kNoRate, 0.01, p, h2);
  EXPECT_NEAR(s.xx / eps, 3.0 + 4.0 / 3.0 * 0.7, 1e-5);
  EXPECT_NEAR(s.yy / eps, 3.0 - 2.0 / 3.0 * 0.7, 1e-5);
}

// The isochoric part is deviatoric: the mean stress is the volumetric law alone, whatever the
// deformation and the partly relaxed history.
TEST(Viscoelastic, PressureComesFromBulkModulusOnly) {
  const PronyParams p{4.0, 0.5, {3.0, 1.0}, {10.0, 1.0}, 0.0};
  std::vector<double> h(pronyHistoryStride(2), 0.0);
  for (int n = 1; n <= 40; ++n) {
    const double t = 0.05 * n;
    const Mat2 F = mul(rotation(0.3 * t), Mat2{1.0 + 0.5 * t, 0.4 * t, -0.1 * t, 1.0 - 0.2 * t});
    const Stress2 s = viscoelasticStress(F, kNoRate, 0.05, p, h);
    const double J = det(F);
    EXPECT_NEAR((s.xx + s.yy + s.zz) / 3.0, 0.5 * p.bulk * (J - 1.0 / J), 1e-12);
  }
}

// (b) A small shear strain applied in one step and held relaxes as G(t) = G_inf + sum g_i
// exp(-beta_i t). The midpoint recursion places the jump at mid-step, so step n is at time
// (n - 1/2) dt after it.
TEST(Viscoelastic, StepShearRelaxesAsPronySeries) {
  struct Case {
    PronyParams p;
    double dt;
  };
  const std::vector<Case> cases{// The reference PVB set (PHYSICS.md section 3).
                                {{2e9, 0.69e6, {999.31e6}, {12.6}, 0.0}, 1e-3},
                                // Two terms, coarse step for the fast one (beta dt = 2).
                                {{50e6, 1e6, {4e6, 2e6}, {200.0, 5.0}, 0.0}, 1e-2}};
  const double gamma = 1e-6;
  for (const Case& c : cases) {
    std::vector<double> h(pronyHistoryStride(c.p.shear.size()), 0.0);
    const Mat2 F{1.0, gamma, 0.0, 1.0};
    double worst = 0.0;
    const double t_end = 6.0 / *std::min_element(c.p.decay.begin(), c.p.decay.end());
    const int steps = static_cast<int>(t_end / c.dt);
    for (int n = 1; n <= steps; ++n) {
      const Stress2 s = viscoelasticStress(F, kNoRate, c.dt, c.p, h);
      const double t = (n - 0.5) * c.dt;
      double G = c.p.long_term_shear;
      for (std::size_t i = 0; i < c.p.shear.size(); ++i)
        G += c.p.shear[i] * std::exp(-c.p.decay[i] * t);
      worst = std::max(worst, std::abs(s.xy / gamma - G) / G);
    }
    EXPECT_LT(worst, 1e-2);
    EXPECT_LT(worst, 1e-4);  // in fact exact up to the small-strain error O(gamma)
    // After many relaxation times the long-term modulus remains.
    for (int n = 0; n < 20 * steps; ++n) viscoelasticStress(F, kNoRate, c.dt, c.p, h);
    const Stress2 s = viscoelasticStress(F, kNoRate, c.dt, c.p, h);
    EXPECT_NEAR(s.xy / gamma, c.p.long_term_shear, 1e-3 * c.p.long_term_shear);
  }
}

// (c) Loading much slower than every relaxation time gives the G_inf response, at large strain
// too; much faster than all of them gives the G_0 response.
TEST(Viscoelastic, SlowLoadingGivesLongTermResponse) {
  const PronyParams p{3e6, 1e6, {10e6, 5e6}, {100.0, 1000.0}, 0.0};
  const double s_end = 1.5;
  // Over 100 s the viscous overstress is about sum g_i (ds/dt)/beta_i ~ 0.1 % of G_inf's.
  {
    std::vector<double> h(pronyHistoryStride(2), 0.0);
    const int steps = 20000;
    const double T = 100.0, dt = T / steps;
    Stress2 s;
    for (int n = 1; n <= steps; ++n)
      s = viscoelasticStress({1.0 + (s_end - 1.0) * n / steps, 0.0, 0.0, 1.0}, kNoRate, dt, p, h);
    const Stress2 want = hyperelasticUniaxial(s_end, p.long_term_shear, p.bulk);
    EXPECT_NEAR(s.xx - s.yy, want.xx - want.yy, 1e-2 * (want.xx - want.yy));
    EXPECT_NEAR(s.xx, want.xx, 1e-2 * std::abs(want.xx));
  }
  {
    std::vector<double> h(pronyHistoryStride(2), 0.0);
    const int steps = 1000;
    const double T = 1e-7, dt = T / steps;
    Stress2 s;
    for (int n = 1; n <= steps; ++n)
      s = viscoelasticStress({1.0 + (s_end - 1.0) * n / steps, 0.0, 0.0, 1.0}, kNoRate, dt, p, h);
    const Stress2 want = hyperelasticUniaxial(s_end, p.instantaneousShear(), p.bulk);
    EXPECT_NEAR(s.xx - s.yy, want.xx - want.yy, 1e-3 * (want.xx - want.yy));
  }
}

// (d) Superposing a rigid rotation R(t) on a whole deformation history rotates every stress:
// sigma' = R sigma R^T, with the internal variables held in the reference configuration.
TEST(Viscoelastic, ObjectiveUnderRigidRotation) {
  const PronyParams p{4.0, 0.5, {3.0, 1.0}, {10.0, 1.0}, 0.0};
  std::vector<double> h(pronyHistoryStride(2), 0.0), hr(pronyHistoryStride(2), 0.0);
  const double dt = 0.05;
  for (int n = 1; n <= 60; ++n) {
    const double t = dt * n;
    const Mat2 F{1.0 + 0.6 * t, 0.5 * std::sin(t), -0.1 * t, 1.0 - 0.15 * t};
    const Mat2 R = rotation(0.7 * t + 0.3);
    const Stress2 s = viscoelasticStress(F, kNoRate, dt, p, h);
    const Stress2 sr = viscoelasticStress(mul(R, F), kNoRate, dt, p, hr);
    expectStress(sr, rotate(s, R), 1e-12 * maxAbs(s));
  }
  // The neo-Hookean, with the damping rate rotated too (D' = R D R^T).
  const NeoHookeanParams q{2.0, 1.0, 0.3};
  const Mat2 F{1.4, 0.2, -0.3, 0.9}, D{0.2, 0.1, 0.1, -0.4};
  const Mat2 R = rotation(1.1), Rt{R[0], R[2], R[1], R[3]};
  const Stress2 s = neoHookeanStress(F, D, q, PlaneKind::Strain);
  const Stress2 sr = neoHookeanStress(mul(R, F), mul(mul(R, D), Rt), q, PlaneKind::Strain);
  expectStress(sr, rotate(s, R), 1e-13);
}

// A rigid spin of the undeformed material has D = 0: no damping stress, through the kernel.
TEST(ElementDamping, RigidSpinGivesNoStressAndStretchRateGivesEtaD) {
  const std::vector<double> x0{0.0, 0.0, 1.0, 0.2, 0.3, 0.8};
  OneElement o = oneElement(x0, 0);
  MaterialLaw law;
  law.neo_hookean = {2.0, 1.0, 0.5};
  const std::vector<MaterialLaw> table{law};
  const ElementForceParams p{table, PlaneKind::Strain, 1.0, 0.0};
  const double w = 3.0;  // v = w e_z x X
  for (int i = 0; i < 3; ++i) {
    o.v[2 * i] = -w * x0[2 * i + 1];
    o.v[2 * i + 1] = w * x0[2 * i];
  }
  computeElementForces(p, o.x, o.v, o.el);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(o.el.stress[k], 0.0, 1e-14);
  // v = L X with a general L: sigma = eta sym(L) at F = I.
  const Mat2 L{0.3, 0.8, -0.2, -0.5};
  for (int i = 0; i < 3; ++i) {
    o.v[2 * i] = L[0] * x0[2 * i] + L[1] * x0[2 * i + 1];
    o.v[2 * i + 1] = L[2] * x0[2 * i] + L[3] * x0[2 * i + 1];
  }
  computeElementForces(p, o.x, o.v, o.el);
  EXPECT_NEAR(o.el.stress[0], 0.5 * 0.3, 1e-14);
  EXPECT_NEAR(o.el.stress[1], 0.5 * -0.5, 1e-14);
  EXPECT_NEAR(o.el.stress[2], 0.5 * 0.5 * (0.8 - 0.2), 1e-14);
  EXPECT_NEAR(o.el.stress[3], 0.0, 1e-14);
}

}  // namespace
