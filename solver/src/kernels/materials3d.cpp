// Pointwise material laws of the tetrahedra: the 3x3 forms of materials.cpp's neo-Hookean and
// Prony viscoelastic laws (PHYSICS.md sections 2 and 3). Values in, values out; no connectivity.
#include "fdem/solver/kernels/materials3d.hpp"

#include <cmath>
#include <stdexcept>

namespace fdem::solver {

namespace {

// The small tensor helpers below are forced inline: called once or twice per law evaluation, they
// were left as calls, and inlined the compiler also shares what they compute alike (1/J of the
// inverse, the Cauchy stress and the volumetric law). Inlining changes no operation (no
// contraction into fused multiply-adds on the project's target), so no bits.

// Symmetric 3x3 tensor, components in Stress3's order.
struct Sym6 {
  double xx = 0, yy = 0, zz = 0, xy = 0, yz = 0, zx = 0;
};

[[gnu::always_inline]] inline Sym6 deviator(const Sym6& a) {
  const double m = (a.xx + a.yy + a.zz) / 3.0;
  return {a.xx - m, a.yy - m, a.zz - m, a.xy, a.yz, a.zx};
}

[[gnu::always_inline]] inline Sym6 scaled(double c, const Sym6& a) {
  return {c * a.xx, c * a.yy, c * a.zz, c * a.xy, c * a.yz, c * a.zx};
}

// A S A^T for a general A and symmetric S: T = A S first (9 entries), then the 6 distinct
// entries of T A^T.
[[gnu::always_inline]] inline Sym6 congruence(const Mat3& A, const Sym6& s) {
  double t[9];
  for (int i = 0; i < 3; ++i) {
    const double a0 = A[3 * i], a1 = A[3 * i + 1], a2 = A[3 * i + 2];
    t[3 * i + 0] = a0 * s.xx + a1 * s.xy + a2 * s.zx;
    t[3 * i + 1] = a0 * s.xy + a1 * s.yy + a2 * s.yz;
    t[3 * i + 2] = a0 * s.zx + a1 * s.yz + a2 * s.zz;
  }
  auto row_dot = [&](int i, int j) {  // (T A^T)_ij = T_i. . A_j.
    return t[3 * i] * A[3 * j] + t[3 * i + 1] * A[3 * j + 1] + t[3 * i + 2] * A[3 * j + 2];
  };
  return {row_dot(0, 0), row_dot(1, 1), row_dot(2, 2), row_dot(0, 1), row_dot(1, 2), row_dot(2, 0)};
}

[[gnu::always_inline]] inline double det(const Mat3& F) {
  return F[0] * (F[4] * F[8] - F[5] * F[7]) - F[1] * (F[3] * F[8] - F[5] * F[6]) +
         F[2] * (F[3] * F[7] - F[4] * F[6]);
}

// F^-1 = adj(F) / J.
[[gnu::always_inline]] inline Mat3 inverse(const Mat3& F, double J) {
  const double r = 1.0 / J;
  return {(F[4] * F[8] - F[5] * F[7]) * r, (F[2] * F[7] - F[1] * F[8]) * r,
          (F[1] * F[5] - F[2] * F[4]) * r, (F[5] * F[6] - F[3] * F[8]) * r,
          (F[0] * F[8] - F[2] * F[6]) * r, (F[2] * F[3] - F[0] * F[5]) * r,
          (F[3] * F[7] - F[4] * F[6]) * r, (F[1] * F[6] - F[0] * F[7]) * r,
          (F[0] * F[4] - F[1] * F[3]) * r};
}

// B = F F^T.
[[gnu::always_inline]] inline Sym6 leftCauchyGreen(const Mat3& F) {
  auto row_dot = [&](int i, int j) {
    return F[3 * i] * F[3 * j] + F[3 * i + 1] * F[3 * j + 1] + F[3 * i + 2] * F[3 * j + 2];
  };
  return {row_dot(0, 0), row_dot(1, 1), row_dot(2, 2), row_dot(0, 1), row_dot(1, 2), row_dot(2, 0)};
}

[[gnu::always_inline]] inline double squaredNorm(const Mat3& F) {
  double s = 0.0;
  for (double f : F) s += f * f;
  return s;
}

// The viscoelastic volumetric law U(J) = K/4 (J^2 - 1 - 2 ln J), as in materials.cpp (it resists
// inversion, unlike K/2 (J - 1)^2); Cauchy pressure part dU/dJ = K/2 (J - 1/J).
[[gnu::always_inline]] inline double volumetricStress(double J, double K) {
  return 0.5 * K * (J - 1.0 / J);
}
[[gnu::always_inline]] inline double volumetricEnergy(double J, double K) {
  return 0.25 * K * (J * J - 1.0 - 2.0 * std::log(J));
}

// J^(-2/3), cheaper through cbrt than pow in the element loop.
[[gnu::always_inline]] inline double isochoricFactor(double J) {
  const double r = 1.0 / std::cbrt(J);
  return r * r;
}

}  // namespace

namespace {

// The neo-Hookean stress at F with J = det(F) (neoHookeanStress3 with its determinant given, so
// that a caller that needs J as well computes it once; the same operations, the same bits).
Stress3 neoHookeanStressAt(const Mat3& F, double J, const Mat3& L, const NeoHookeanParams& p) {
  const Sym6 b = leftCauchyGreen(F);
  const double mu_j = p.mu / J;
  const double vol = 0.5 * p.lambda * (J - 1.0 / J);
  const double h = 0.5 * p.eta;  // eta sym(L) = eta/2 (L + L^T)
  Stress3 s;
  s.xx = mu_j * (b.xx - 1.0) + vol + p.eta * L[0];
  s.yy = mu_j * (b.yy - 1.0) + vol + p.eta * L[4];
  s.zz = mu_j * (b.zz - 1.0) + vol + p.eta * L[8];
  s.xy = mu_j * b.xy + h * (L[1] + L[3]);
  s.yz = mu_j * b.yz + h * (L[5] + L[7]);
  s.zx = mu_j * b.zx + h * (L[6] + L[2]);
  return s;
}

double neoHookeanEnergyAt(const Mat3& F, double J, const NeoHookeanParams& p) {
  const double ln_j = std::log(J);
  return 0.5 * p.mu * (squaredNorm(F) - 3.0) - p.mu * ln_j +
         0.25 * p.lambda * (J * J - 1.0 - 2.0 * ln_j);
}

constexpr Mat3 kNoRate{};

}  // namespace

Stress3 neoHookeanStress3(const Mat3& F, const Mat3& L, const NeoHookeanParams& p) {
  return neoHookeanStressAt(F, det(F), L, p);
}

// dW/dF = mu (F - F^-T) + lambda/2 (J^2 - 1) F^-T = J sigma F^-T, the first Piola stress of the
// law above (PHYSICS.md section 2).
double neoHookeanEnergyDensity3(const Mat3& F, const NeoHookeanParams& p) {
  return neoHookeanEnergyAt(F, det(F), p);
}

Stress3 neoHookeanStressEnergy3(const Mat3& F, const NeoHookeanParams& p, double& energy) {
  const double J = det(F);
  energy = neoHookeanEnergyAt(F, J, p);
  return neoHookeanStressAt(F, J, kNoRate, p);
}

PronyStep pronyStep(const PronyParams& p, double dt) {
  PronyStep step;
  step.g0 = p.instantaneousShear();
  step.relaxed = step.g0 > 0.0 ? p.long_term_shear / step.g0 : 0.0;
  step.terms = p.shear.size();
  step.hoisted = step.terms <= PronyStep::kMaxTerms && p.decay.size() == step.terms;
  if (!step.hoisted) return step;
  for (std::size_t i = 0; i < step.terms; ++i) {
    step.decay[i] = std::exp(-p.decay[i] * dt);
    step.weight[i] = step.g0 > 0.0 ? p.shear[i] / step.g0 * std::exp(-0.5 * p.decay[i] * dt) : 0.0;
  }
  return step;
}

namespace {

void checkProny(const PronyParams& p, std::span<double> history) {
  const std::size_t terms = p.shear.size();
  if (p.decay.size() != terms)
    throw std::invalid_argument("viscoelasticStress3: shear and decay lists differ in length");
  if (history.size() < static_cast<std::size_t>(pronyHistoryStride3(terms)))
    throw std::invalid_argument("viscoelasticStress3: history slice shorter than the law needs");
}

// The viscoelastic stress at F with J = det(F) and iso = J^(-2/3) given; factor(i) gives term i's
// decay exp(-beta_i dt) and midpoint weight g_i/G_0 exp(-beta_i dt/2), computed here or once per
// step (PronyStep): the same values either way, so the same bits.
template <class Factor>
Stress3 viscoelasticStressAt(const Mat3& F, double J, double iso, const Mat3& L, double g0,
                             double relaxed, std::size_t terms, Factor&& factor,
                             const PronyParams& p, std::span<double> history) {
  // Instantaneous isochoric Kirchhoff stress G_0 dev(B-bar), pulled back to the reference
  // configuration (S0 = F^-1 tau0 F^-T) so the convolution sums tensors that do not rotate with
  // the material (objectivity), as in the 2D law.
  const Sym6 dev_b = deviator(scaled(iso, leftCauchyGreen(F)));
  const Sym6 s0 = congruence(inverse(F, J), scaled(g0, dev_b));

  // Simo's recursion, exact for a stress that changes linearly over the step (midpoint weight).
  const double ds0[6] = {s0.xx - history[0], s0.yy - history[1], s0.zz - history[2],
                         s0.xy - history[3], s0.yz - history[4], s0.zx - history[5]};
  double s[6] = {relaxed * s0.xx, relaxed * s0.yy, relaxed * s0.zz,
                 relaxed * s0.xy, relaxed * s0.yz, relaxed * s0.zx};
  for (std::size_t i = 0; i < terms; ++i) {
    double decay, weight;
    factor(i, decay, weight);
    double* h = &history[6 * (i + 1)];
    for (int k = 0; k < 6; ++k) {
      h[k] = decay * h[k] + weight * ds0[k];
      s[k] += h[k];
    }
  }
  history[0] = s0.xx;
  history[1] = s0.yy;
  history[2] = s0.zz;
  history[3] = s0.xy;
  history[4] = s0.yz;
  history[5] = s0.zx;

  // Push forward and take the deviator in the current configuration (Simo's Dev operator), so
  // the pressure comes from K alone: the stored H_i were deviatoric where they were recorded, not
  // in the current configuration (materials.cpp).
  const Sym6 tau = deviator(congruence(F, {s[0], s[1], s[2], s[3], s[4], s[5]}));
  const double inv_j = 1.0 / J;
  const double vol = volumetricStress(J, p.bulk);
  const double h = 0.5 * p.eta;
  Stress3 out;
  out.xx = tau.xx * inv_j + vol + p.eta * L[0];
  out.yy = tau.yy * inv_j + vol + p.eta * L[4];
  out.zz = tau.zz * inv_j + vol + p.eta * L[8];
  out.xy = tau.xy * inv_j + h * (L[1] + L[3]);
  out.yz = tau.yz * inv_j + h * (L[5] + L[7]);
  out.zx = tau.zx * inv_j + h * (L[6] + L[2]);
  return out;
}

// Term i's factors over dt, computed on the spot.
auto factorsOver(const PronyParams& p, double dt, double g0) {
  return [&p, dt, g0](std::size_t i, double& decay, double& weight) {
    decay = std::exp(-p.decay[i] * dt);
    weight = g0 > 0.0 ? p.shear[i] / g0 * std::exp(-0.5 * p.decay[i] * dt) : 0.0;
  };
}

double viscoelasticEnergyAt(const Mat3& F, double J, double iso, const PronyParams& p) {
  return 0.5 * p.long_term_shear * (iso * squaredNorm(F) - 3.0) + volumetricEnergy(J, p.bulk);
}

}  // namespace

Stress3 viscoelasticStress3(const Mat3& F, const Mat3& L, double dt, const PronyParams& p,
                            std::span<double> history) {
  checkProny(p, history);
  const double J = det(F);
  const double g0 = p.instantaneousShear();
  const double relaxed = g0 > 0.0 ? p.long_term_shear / g0 : 0.0;
  return viscoelasticStressAt(F, J, isochoricFactor(J), L, g0, relaxed, p.shear.size(),
                              factorsOver(p, dt, g0), p, history);
}

Stress3 viscoelasticStressEnergy3(const Mat3& F, double dt, const PronyParams& p,
                                  const PronyStep& step, std::span<double> history,
                                  double& energy) {
  checkProny(p, history);
  const double J = det(F);
  const double iso = isochoricFactor(J);
  energy = viscoelasticEnergyAt(F, J, iso, p);
  if (step.hoisted)
    return viscoelasticStressAt(
        F, J, iso, kNoRate, step.g0, step.relaxed, step.terms,
        [&step](std::size_t i, double& decay, double& weight) {
          decay = step.decay[i];
          weight = step.weight[i];
        },
        p, history);
  return viscoelasticStressAt(F, J, iso, kNoRate, step.g0, step.relaxed, p.shear.size(),
                              factorsOver(p, dt, step.g0), p, history);
}

double viscoelasticEnergyDensity3(const Mat3& F, const PronyParams& p) {
  const double J = det(F);
  return viscoelasticEnergyAt(F, J, isochoricFactor(J), p);
}

}  // namespace fdem::solver
