// Pointwise material laws of the tetrahedra (3D): the same Munjiza compressible neo-Hookean and
// large-strain Prony viscoelastic law as the triangles' (materials.hpp, PHYSICS.md sections 2 and
// 3), on the full 3x3 deformation gradient. Values in, values out; no connectivity.
#pragma once

#include <array>
#include <cstddef>
#include <span>

#include "fdem/solver/kernels/materials.hpp"

namespace fdem::solver {

// 3x3 matrices row-major: {a00, a01, a02, a10, ..., a22}.
using Mat3 = std::array<double, 9>;

// Symmetric Cauchy stress of a 3D element, Voigt order xx, yy, zz, xy, yz, zx (Pa).
struct Stress3 {
  double xx = 0, yy = 0, zz = 0, xy = 0, yz = 0, zx = 0;
};

// sigma = (mu/J)(F F^T - I) + (lambda/2)(J - 1/J) I + eta sym(L), L the velocity gradient
// (PHYSICS.md section 2); lambda is the 3D Lame constant.
Stress3 neoHookeanStress3(const Mat3& F, const Mat3& L, const NeoHookeanParams& p);
// Stored energy per reference volume, whose derivative is the stress above:
// W = mu/2 (tr B - 3) - mu ln J + lambda/4 (J^2 - 1 - 2 ln J).
double neoHookeanEnergyDensity3(const Mat3& F, const NeoHookeanParams& p);
// Both at once, without a rate: neoHookeanStress3(F, 0, p), with `energy` set to
// neoHookeanEnergyDensity3(F, p), the same bits, det F computed once (the smoothing domains'
// pass needs both at every domain: docs/theory.md "3D element").
Stress3 neoHookeanStressEnergy3(const Mat3& F, const NeoHookeanParams& p, double& energy);

// History values per element of a 3D Prony law with `terms` terms: the previous isochoric
// (pulled-back) stress and one internal stress per term, each a symmetric tensor of 6 components.
constexpr int pronyHistoryStride3(std::size_t terms) {
  return static_cast<int>(6 * (terms + 1));
}

// What Simo's recursion of a Prony law takes from the law and the step besides the state: G_0, the
// relaxed share G_inf/G_0 and, per term, the decay exp(-beta_i dt) and the midpoint weight
// g_i/G_0 exp(-beta_i dt/2). They are the same for every element of a law within a step, so a
// force pass makes them once per law rather than two exponentials per term per element. Laws
// with more than kMaxTerms terms are not hoisted (hoisted false): theirs are computed per call.
struct PronyStep {
  static constexpr std::size_t kMaxTerms = 16;
  bool hoisted = false;
  double g0 = 0.0, relaxed = 0.0;
  std::size_t terms = 0;
  std::array<double, kMaxTerms> decay{}, weight{};
};
PronyStep pronyStep(const PronyParams& p, double dt);

// Advances the viscoelastic law over dt and returns the Cauchy stress at F; `history` (at least
// pronyHistoryStride3 values) is updated in place. The same algorithm as viscoelasticStress
// (Simo's recursion on the reference-configuration isochoric stress, then Dev in the current
// configuration and the volumetric K/2 (J - 1/J)), without the plane-strain restriction.
Stress3 viscoelasticStress3(const Mat3& F, const Mat3& L, double dt, const PronyParams& p,
                            std::span<double> history);
// Both at once, without a rate: viscoelasticStress3(F, 0, dt, p, history), with `energy` set to
// viscoelasticEnergyDensity3(F, p), the same bits, det F and J^(-2/3) computed once; `step` is
// pronyStep(p, dt).
Stress3 viscoelasticStressEnergy3(const Mat3& F, double dt, const PronyParams& p,
                                  const PronyStep& step, std::span<double> history, double& energy);
// Long-term (fully relaxed) stored energy per reference volume:
// G_inf/2 (tr B-bar - 3) + K/4 (J^2 - 1 - 2 ln J), B-bar = J^(-2/3) F F^T.
double viscoelasticEnergyDensity3(const Mat3& F, const PronyParams& p);

}  // namespace fdem::solver
