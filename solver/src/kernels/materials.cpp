// Pointwise material laws of the triangles: Munjiza's compressible neo-Hookean and the large-strain
// Prony viscoelastic law (PHYSICS.md sections 2 and 3). Values in, values out; no connectivity.
#include "fdem/solver/kernels/materials.hpp"

#include <cmath>
#include <stdexcept>

namespace fdem::solver {

namespace {

// Symmetric 3x3 tensor with F_zz = 1 plane-strain structure (xz = yz = 0).
struct Sym3 {
  double xx = 0, yy = 0, xy = 0, zz = 0;
};

Sym3 deviator(const Sym3& a) {
  const double m = (a.xx + a.yy + a.zz) / 3.0;
  return {a.xx - m, a.yy - m, a.xy, a.zz - m};
}

// A S A^T for the in-plane block; zz passes through (A_zz = 1).
Sym3 congruence(const Mat2& A, const Sym3& s) {
  // First A S (2x2, not symmetric), then (A S) A^T.
  const double t00 = A[0] * s.xx + A[1] * s.xy;
  const double t01 = A[0] * s.xy + A[1] * s.yy;
  const double t10 = A[2] * s.xx + A[3] * s.xy;
  const double t11 = A[2] * s.xy + A[3] * s.yy;
  return {t00 * A[0] + t01 * A[1], t10 * A[2] + t11 * A[3], t00 * A[2] + t01 * A[3], s.zz};
}

double det(const Mat2& F) {
  return F[0] * F[3] - F[1] * F[2];
}

// Volumetric law of the viscoelastic material, U(J) = K/4 (J^2 - 1 - 2 ln J): the same form as
// the neo-Hookean's lambda term, chosen over K/2 (J - 1)^2 because it grows without bound as
// J -> 0 and so resists inversion. Cauchy pressure part dU/dJ = K/2 (J - 1/J) ~ K (J - 1).
double volumetricStress(double J, double K) {
  return 0.5 * K * (J - 1.0 / J);
}
double volumetricEnergy(double J, double K) {
  return 0.25 * K * (J * J - 1.0 - 2.0 * std::log(J));
}

// Isochoric B-bar = J^(-2/3) F F^T of the plane-strain F (B_zz = J^(-2/3)).
Sym3 isochoricLeftCauchyGreen(const Mat2& F, double J) {
  const double r = 1.0 / std::cbrt(J);  // cheaper than pow(J, -2/3) in the element loop
  const double c = r * r;
  return {c * (F[0] * F[0] + F[1] * F[1]), c * (F[2] * F[2] + F[3] * F[3]),
          c * (F[0] * F[2] + F[1] * F[3]), c};
}

}  // namespace

Stress2 neoHookeanStress(const Mat2& F, const Mat2& D, const NeoHookeanParams& p, PlaneKind plane) {
  const double J = det(F);
  const double bxx = F[0] * F[0] + F[1] * F[1];
  const double byy = F[2] * F[2] + F[3] * F[3];
  const double bxy = F[0] * F[2] + F[1] * F[3];
  const double mu_j = p.mu / J;
  const double vol = 0.5 * p.lambda * (J - 1.0 / J);
  Stress2 s;
  s.xx = mu_j * (bxx - 1.0) + vol + p.eta * D[0];
  s.yy = mu_j * (byy - 1.0) + vol + p.eta * D[3];
  s.xy = mu_j * bxy + p.eta * 0.5 * (D[1] + D[2]);
  // Plane strain: F_zz = 1 gives B_zz - 1 = 0, so only the volumetric part remains; D_zz = 0.
  s.zz = plane == PlaneKind::Strain ? vol : 0.0;
  return s;
}

// The in-plane stress above is the gradient of this W over the 2x2 F in both plane kinds: with
// tr B = B_xx + B_yy + 1, dW/dF = mu (F - F^-T) + lambda/2 (J^2 - 1) F^-T = J sigma F^-T. In
// plane stress the caller's lambda* enters the same formula, so the same W (with lambda*) is the
// consistent energy: the "+1" in tr B is then only the constant that makes W(I) = 0, not an
// out-of-plane stretch (the 2D law does not track the thickness change).
double neoHookeanEnergyDensity(const Mat2& F, const NeoHookeanParams& p, PlaneKind /*plane*/) {
  const double J = det(F);
  const double tr_b = F[0] * F[0] + F[1] * F[1] + F[2] * F[2] + F[3] * F[3] + 1.0;
  const double ln_j = std::log(J);
  return 0.5 * p.mu * (tr_b - 3.0) - p.mu * ln_j + 0.25 * p.lambda * (J * J - 1.0 - 2.0 * ln_j);
}

double PronyParams::instantaneousShear() const {
  double g0 = long_term_shear;
  for (double g : shear) g0 += g;
  return g0;
}

Stress2 viscoelasticStress(const Mat2& F, const Mat2& D, double dt, const PronyParams& p,
                           std::span<double> history) {
  const std::size_t terms = p.shear.size();
  if (p.decay.size() != terms)
    throw std::invalid_argument("viscoelasticStress: shear and decay lists differ in length");
  if (history.size() < static_cast<std::size_t>(pronyHistoryStride(terms)))
    throw std::invalid_argument("viscoelasticStress: history slice shorter than the law needs");

  const double J = det(F);
  const double g0 = p.instantaneousShear();

  // Instantaneous isochoric Kirchhoff stress, pulled back to the reference configuration so the
  // convolution sums tensors that do not rotate with the material (objectivity).
  const Sym3 b_bar = isochoricLeftCauchyGreen(F, J);
  const Sym3 dev_b = deviator(b_bar);
  const Sym3 tau0{g0 * dev_b.xx, g0 * dev_b.yy, g0 * dev_b.xy, g0 * dev_b.zz};
  const double inv_j = 1.0 / J;
  const Mat2 f_inv{F[3] * inv_j, -F[1] * inv_j, -F[2] * inv_j, F[0] * inv_j};
  const Sym3 s0 = congruence(f_inv, tau0);

  // Simo's recursion, exact for a stress that changes linearly over the step (midpoint weight).
  const Sym3 s0_old{history[0], history[1], history[2], history[3]};
  const Sym3 ds0{s0.xx - s0_old.xx, s0.yy - s0_old.yy, s0.xy - s0_old.xy, s0.zz - s0_old.zz};
  const double relaxed = g0 > 0.0 ? p.long_term_shear / g0 : 0.0;
  Sym3 s{relaxed * s0.xx, relaxed * s0.yy, relaxed * s0.xy, relaxed * s0.zz};
  for (std::size_t i = 0; i < terms; ++i) {
    const double decay = std::exp(-p.decay[i] * dt);
    const double weight = g0 > 0.0 ? p.shear[i] / g0 * std::exp(-0.5 * p.decay[i] * dt) : 0.0;
    double* h = &history[4 * (i + 1)];
    h[0] = decay * h[0] + weight * ds0.xx;
    h[1] = decay * h[1] + weight * ds0.yy;
    h[2] = decay * h[2] + weight * ds0.xy;
    h[3] = decay * h[3] + weight * ds0.zz;
    s.xx += h[0];
    s.yy += h[1];
    s.xy += h[2];
    s.zz += h[3];
  }
  history[0] = s0.xx;
  history[1] = s0.yy;
  history[2] = s0.xy;
  history[3] = s0.zz;

  // Push forward. The stored H_i were deviatoric in the configuration where they were recorded,
  // not in the current one; taking the deviator of the Kirchhoff stress (Simo's Dev operator,
  // Dev(S) = S - (S:C)/3 C^-1, written in the current configuration) keeps the pressure entirely
  // from K. It changes nothing when all g_i = 0 or at small strain.
  const Sym3 tau = deviator(congruence(F, s));
  const double vol = volumetricStress(J, p.bulk);
  Stress2 out;
  out.xx = tau.xx * inv_j + vol + p.eta * D[0];
  out.yy = tau.yy * inv_j + vol + p.eta * D[3];
  out.xy = tau.xy * inv_j + p.eta * 0.5 * (D[1] + D[2]);
  out.zz = tau.zz * inv_j + vol;
  return out;
}

double viscoelasticEnergyDensity(const Mat2& F, const PronyParams& p) {
  const double J = det(F);
  const Sym3 b_bar = isochoricLeftCauchyGreen(F, J);
  return 0.5 * p.long_term_shear * (b_bar.xx + b_bar.yy + b_bar.zz - 3.0) +
         volumetricEnergy(J, p.bulk);
}

}  // namespace fdem::solver
