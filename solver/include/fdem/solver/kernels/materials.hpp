// Pointwise material laws (values in, values out; no connectivity): Munjiza's compressible
// neo-Hookean with viscous damping, and large-strain viscoelasticity (Prony series on the
// isochoric stress, Simo's convolution) for interlayers. PHYSICS.md sections 2 and 3.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <vector>

namespace fdem::solver {

// 2x2 matrices row-major: {a00, a01, a10, a11}.
using Mat2 = std::array<double, 4>;

// Cauchy stress of a 2D element; zz is the out-of-plane normal stress (plane strain), 0 in plane
// stress.
struct Stress2 {
  double xx = 0, yy = 0, xy = 0, zz = 0;
};

enum class PlaneKind { Strain, Stress };

struct NeoHookeanParams {
  double lambda = 0;  // Pa; for plane stress, pass lambda* = 2 mu lambda / (lambda + 2 mu)
  double mu = 0;      // Pa
  double eta = 0;     // Pa s, viscous damping coefficient (eta D term); 0: none
};

// sigma = (mu/J)(F F^T - I) + (lambda/2)(J - 1/J) I + eta D (PHYSICS.md section 2).
Stress2 neoHookeanStress(const Mat2& F, const Mat2& D, const NeoHookeanParams& p, PlaneKind plane);
// Stored energy per reference area (per unit depth), consistent with the stress above:
// W = mu/2 (tr B - 3) - mu ln J + lambda/4 (J^2 - 1 - 2 ln J), with B_zz = 1 in plane strain.
double neoHookeanEnergyDensity(const Mat2& F, const NeoHookeanParams& p, PlaneKind plane);

struct PronyParams {
  double bulk = 0;                    // Pa, K (constant)
  double long_term_shear = 0;         // Pa, G_inf
  std::vector<double> shear;          // Pa, g_i
  std::vector<double> decay;          // 1/s, beta_i
  double eta = 0;                     // Pa s, optional viscous damping
  double instantaneousShear() const;  // G_0 = G_inf + sum g_i
};

// History values per element for a Prony law with `terms` terms (previous isochoric stress and
// one internal stress per term, each a symmetric 3x3 tensor in plane strain: xx, yy, xy, zz).
constexpr int pronyHistoryStride(std::size_t terms) {
  return static_cast<int>(4 * (terms + 1));
}

// Advances the viscoelastic law over dt and returns the Cauchy stress at F; `history` is the
// element's history slice, updated in place. Plane strain (F_zz = 1) only.
Stress2 viscoelasticStress(const Mat2& F, const Mat2& D, double dt, const PronyParams& p,
                           std::span<double> history);
// Long-term (fully relaxed) stored energy per reference area (per unit depth), plane strain:
// G_inf/2 (tr B-bar - 3) + K/4 (J^2 - 1 - 2 ln J), B-bar = J^(-2/3) B with B_zz = 1. The exact
// energy when all g_i = 0; otherwise the element kernel's estimate of the recoverable part.
double viscoelasticEnergyDensity(const Mat2& F, const PronyParams& p);

}  // namespace fdem::solver
