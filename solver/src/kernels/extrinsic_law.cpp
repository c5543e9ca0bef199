// On-demand fracture's activation criterion and cohesive law (docs/theory.md, "On-demand
// fracture").
#include "fdem/solver/kernels/extrinsic_law.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fdem::solver {

double activationLoad(double normal_traction, double shear_traction, const FacetStrength& s) {
  if (normal_traction > 0.0) {
    const double beta = s.cohesion / s.tensile;
    const double shear = shear_traction / beta;
    return std::sqrt(normal_traction * normal_traction + shear * shear) / s.tensile;
  }
  return std::abs(shear_traction) / (s.cohesion + s.friction * -normal_traction);
}

ActivatedJoint activateJoint(double normal_traction, double shear_traction, double stiffness,
                             const ExtrinsicMaterial& m) {
  if (!(stiffness > 0.0) || !std::isfinite(stiffness))
    throw std::invalid_argument("activateJoint: the slope k must be positive and finite");
  ActivatedJoint a;
  a.stiffness = stiffness;
  const double normal = std::max(normal_traction, 0.0);
  a.strength = std::sqrt(normal * normal + shear_traction * shear_traction);
  const double mixity =
      a.strength > 0.0 ? shear_traction * shear_traction / (a.strength * a.strength) : 1.0;
  a.fracture_energy = (1.0 - mixity) * m.G_I + mixity * m.G_II;
  a.critical_opening =
      a.strength > 0.0 ? a.fracture_energy / (softeningIntegral(m.softening) * a.strength) : 0.0;
  a.opening_offset = normal_traction / stiffness;
  a.sliding_offset = shear_traction / stiffness;
  return a;
}

namespace {
struct Shifted {
  double o, s, open, effective;  // o^, s^, <o^>, d
};
Shifted shifted(double opening, double sliding, const ActivatedJoint& a) {
  Shifted q;
  q.o = opening + a.opening_offset;
  q.s = sliding + a.sliding_offset;
  q.open = std::max(q.o, 0.0);
  q.effective = std::sqrt(q.open * q.open + q.s * q.s);
  return q;
}
}  // namespace

JointPointResult extrinsicStress(double opening, double sliding, double damage_max,
                                 const ActivatedJoint& a, SofteningKind curve) {
  const Shifted q = shifted(opening, sliding, a);
  JointPointResult r;
  const double compression = a.stiffness * std::min(q.o, 0.0);
  const double initial = a.strength / a.stiffness;  // d_0
  double damage = std::max(damage_max, 0.0);
  if (damage < 1.0 && a.critical_opening > 0.0)
    damage = std::max(damage, (q.effective - initial) / a.critical_opening);
  if (!(a.critical_opening > 0.0)) damage = 1.0;  // no strength: nothing holds
  r.damage = std::min(damage, 1.0);
  r.broken = r.damage >= 1.0;
  r.sigma = compression;
  if (!r.broken && q.effective > 0.0) {
    const double envelope = a.strength * softening(curve, r.damage);
    const double reach = initial + r.damage * a.critical_opening;  // d_D
    const double t = q.effective >= reach ? envelope : envelope * q.effective / reach;
    r.sigma += t * q.open / q.effective;
    r.tau = t * q.s / q.effective;
  }
  r.energy = extrinsicStoredEnergy(opening, sliding, r.damage, a, curve);
  const double normal_share = q.open * q.open;
  const double shear_share = q.s * q.s;
  const double total = normal_share + shear_share;
  if (total > 0.0) {
    r.mode = normal_share >= 0.9 * total  ? JointMode::I
             : shear_share >= 0.9 * total ? JointMode::II
                                          : JointMode::Mixed;
  }
  return r;
}

double extrinsicDissipatedEnergy(double damage, const ActivatedJoint& a, SofteningKind curve) {
  if (!(a.strength > 0.0)) return 0.0;
  const double d = std::clamp(damage, 0.0, 1.0);
  const double start = a.strength / a.stiffness;
  const double reach = start + d * a.critical_opening;
  return 0.5 * a.strength * start +
         a.strength * a.critical_opening * softeningPartialIntegral(curve, d) -
         0.5 * a.strength * softening(curve, d) * reach;
}

double extrinsicStoredEnergy(double opening, double sliding, double damage, const ActivatedJoint& a,
                             SofteningKind curve) {
  const Shifted q = shifted(opening, sliding, a);
  const double closed = std::min(q.o, 0.0);
  double energy = 0.5 * a.stiffness * closed * closed;
  if (damage < 1.0 && a.strength > 0.0) {
    const double reach = a.strength / a.stiffness + damage * a.critical_opening;
    energy += 0.5 * a.strength * softening(curve, damage) * q.effective * q.effective / reach;
  }
  return energy;
}

}  // namespace fdem::solver

// The 3D forms (docs/theory.md "3D facet joints"): the sliding is a vector in the facet's plane,
// and its magnitude enters where the 2D law has |s^|. Written with the 2D forms' operations in the
// same order, so that a zero second component gives their bits.
namespace fdem::solver {

ActivatedJoint activateJoint3(double normal_traction, double shear_1, double shear_2,
                              double stiffness, const ExtrinsicMaterial& m) {
  ActivatedJoint a = activateJoint(normal_traction, std::hypot(shear_1, shear_2), stiffness, m);
  a.sliding_offset = shear_1 / stiffness;
  a.sliding_offset_2 = shear_2 / stiffness;
  return a;
}

namespace {
struct Shifted3 {
  double o, s1, s2, open, shear2, effective;  // o^, s^_1, s^_2, <o^>, |s^|^2, d
};
Shifted3 shifted3(double opening, double sliding_1, double sliding_2, const ActivatedJoint& a) {
  Shifted3 q;
  q.o = opening + a.opening_offset;
  q.s1 = sliding_1 + a.sliding_offset;
  q.s2 = sliding_2 + a.sliding_offset_2;
  q.open = std::max(q.o, 0.0);
  q.shear2 = q.s1 * q.s1 + q.s2 * q.s2;
  q.effective = std::sqrt(q.open * q.open + q.shear2);
  return q;
}
}  // namespace

JointPointResult3 extrinsicStress3(double opening, double sliding_1, double sliding_2,
                                   double damage_max, const ActivatedJoint& a,
                                   SofteningKind curve) {
  const Shifted3 q = shifted3(opening, sliding_1, sliding_2, a);
  JointPointResult3 r;
  const double compression = a.stiffness * std::min(q.o, 0.0);
  const double initial = a.strength / a.stiffness;  // d_0
  double damage = std::max(damage_max, 0.0);
  if (damage < 1.0 && a.critical_opening > 0.0)
    damage = std::max(damage, (q.effective - initial) / a.critical_opening);
  if (!(a.critical_opening > 0.0)) damage = 1.0;  // no strength: nothing holds
  r.damage = std::min(damage, 1.0);
  r.broken = r.damage >= 1.0;
  r.sigma = compression;
  if (!r.broken && q.effective > 0.0) {
    const double envelope = a.strength * softening(curve, r.damage);
    const double reach = initial + r.damage * a.critical_opening;  // d_D
    const double t = q.effective >= reach ? envelope : envelope * q.effective / reach;
    r.sigma += t * q.open / q.effective;
    r.tau_1 = t * q.s1 / q.effective;
    r.tau_2 = t * q.s2 / q.effective;
  }
  r.energy = extrinsicStoredEnergy3(opening, sliding_1, sliding_2, r.damage, a, curve);
  const double normal_share = q.open * q.open;
  const double total = normal_share + q.shear2;
  if (total > 0.0) {
    r.mode = normal_share >= 0.9 * total ? JointMode::I
             : q.shear2 >= 0.9 * total   ? JointMode::II
                                         : JointMode::Mixed;
  }
  return r;
}

double extrinsicStoredEnergy3(double opening, double sliding_1, double sliding_2, double damage,
                              const ActivatedJoint& a, SofteningKind curve) {
  const Shifted3 q = shifted3(opening, sliding_1, sliding_2, a);
  const double closed = std::min(q.o, 0.0);
  double energy = 0.5 * a.stiffness * closed * closed;
  if (damage < 1.0 && a.strength > 0.0) {
    const double reach = a.strength / a.stiffness + damage * a.critical_opening;
    energy += 0.5 * a.strength * softening(curve, damage) * q.effective * q.effective / reach;
  }
  return energy;
}

}  // namespace fdem::solver
