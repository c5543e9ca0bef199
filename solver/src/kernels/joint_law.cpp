// Pointwise cohesive law of the joint elements (PHYSICS.md section 4): softening curves, the
// damage law, its energies and Weibull strength scatter. Values in, values out; no connectivity.
#include "fdem/solver/kernels/joint_law.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fdem::solver {

namespace {

// Evans & Marathe's constants as Munjiza uses them; c is an integer so that the closed-form
// integral below is a finite recurrence.
constexpr double kA = 0.63;
constexpr double kB = 1.8;
constexpr int kC = 6;
constexpr double kAlpha = (kA + kB - 1.0) / (kA + kB);
constexpr double kBeta = (kA + kC * kB) / ((kA + kB) * (1.0 - kA - kB));  // < 0

// Share of D^2 (or of the squared utilisation) above which a point is said to be in one mode.
constexpr double kDominantShare = 0.9;

double intPow(double x, int n) {
  double r = 1.0;
  for (int i = 0; i < n; ++i) r *= x;
  return r;
}

// Shape of the elastic range, g(x) = 2x - x^2 up to the peak at x = 1, flat beyond (the
// softening then comes from z alone).
double elasticShape(double x) {
  return x < 1.0 ? x * (2.0 - x) : 1.0;
}

// Antiderivative of elasticShape, so that f o_p Phi(o / o_p) is the stored energy.
double elasticShapeIntegral(double x) {
  return x < 1.0 ? x * x * (1.0 - x / 3.0) : 2.0 / 3.0 + (x - 1.0);
}

double munjizaIntegral() {
  // With u = 1 - D: integral of exp(beta D)(1 - D)^n = exp(beta) J_n,
  // J_n = integral_0^1 u^n exp(gamma u) du, gamma = -beta, J_n = e^gamma/gamma - (n/gamma) J_(n-1).
  // The recurrence is stable here: the amplification prod(n/gamma) = 6!/gamma^6 < 1.
  const double gamma = -kBeta;
  const double eg = std::exp(gamma);
  double j = (eg - 1.0) / gamma;  // J_0
  double j1 = 0.0;
  for (int n = 1; n <= kC; ++n) {
    j = eg / gamma - (n / gamma) * j;
    if (n == 1) j1 = j;
  }
  const double polynomial = kA / 2.0 + kB / (kC + 1.0);
  return polynomial - kAlpha * std::exp(kBeta) * (kA * j1 + kB * j);
}

// Z(D) of Munjiza's curve: with u = 1 - D', the polynomial part directly and the exponential
// part from J_n(x) = integral_x^1 u^n exp(gamma u) du, J_n = (e^gamma - x^n e^(gamma x)) / gamma -
// (n / gamma) J_(n-1) (stable as munjizaIntegral's, whose x = 0 case it is).
double munjizaPartialIntegral(double damage) {
  const double x = 1.0 - damage;
  const double gamma = -kBeta;
  const double eg = std::exp(gamma), egx = std::exp(gamma * x);
  double j = (eg - egx) / gamma;  // J_0(x)
  double j1 = 0.0, xn = 1.0;
  for (int n = 1; n <= kC; ++n) {
    xn *= x;
    j = (eg - xn * egx) / gamma - (n / gamma) * j;
    if (n == 1) j1 = j;
  }
  const double polynomial =
      kA * (damage - 0.5 * damage * damage) + kB * (1.0 - intPow(x, kC + 1)) / (kC + 1.0);
  return polynomial - kAlpha * std::exp(kBeta) * (kA * j1 + kB * j);
}

double exponentialIntegral() {
  const double k = kExponentialSofteningRate;
  const double ek = std::exp(-k);
  return 1.0 / k - ek / (1.0 - ek);
}

// Without a division: it runs for every point at every step.
JointMode classify(double part_i, double part_ii) {
  const double square_i = part_i * part_i;
  const double sum = square_i + part_ii * part_ii;
  if (sum <= 0.0) return JointMode::None;
  if (square_i >= kDominantShare * sum) return JointMode::I;
  if (square_i <= (1.0 - kDominantShare) * sum) return JointMode::II;
  return JointMode::Mixed;
}

void setReciprocals(JointConstants& c) {
  c.inv_length = 1.0 / c.length;
  c.penalty_per_length = c.penalty * c.inv_length;
  c.inv_o_p = 1.0 / c.o_p;
  c.inv_s_p = 1.0 / c.s_p;
  c.inv_o_t = 1.0 / c.o_t;
  c.inv_s_t = 1.0 / c.s_t;
}

void requirePositive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw std::invalid_argument(std::string(name) + " must be finite and > 0");
}

}  // namespace

// A broken point: no tension, no shear; closing faces still meet the compression penalty, so a
// joint broken at one point does not let its faces sink into each other there before the rest
// of it breaks (the energy of that overlap would come back, unpaid, when the faces' contact
// takes over).
static JointPointResult brokenPoint(double opening, const JointConstants& c) {
  JointPointResult r;
  r.damage = 1.0;
  r.broken = true;
  if (opening < 0.0) {
    r.sigma = c.penalty_per_length * opening;
    r.energy = 0.5 * c.penalty_per_length * opening * opening;
  }
  return r;
}

double softening(SofteningKind kind, double damage) {
  const double d = std::clamp(damage, 0.0, 1.0);
  switch (kind) {
    case SofteningKind::Munjiza:
      return (1.0 - kAlpha * std::exp(d * kBeta)) * (kA * (1.0 - d) + kB * intPow(1.0 - d, kC));
    case SofteningKind::Linear:
      return 1.0 - d;
    case SofteningKind::Exponential: {
      const double ek = std::exp(-kExponentialSofteningRate);
      return (std::exp(-kExponentialSofteningRate * d) - ek) / (1.0 - ek);
    }
  }
  return 0.0;
}

double softeningIntegral(SofteningKind kind) {
  switch (kind) {
    case SofteningKind::Munjiza:
      return munjizaIntegral();
    case SofteningKind::Linear:
      return 0.5;
    case SofteningKind::Exponential:
      return exponentialIntegral();
  }
  return 0.0;
}

double softeningPartialIntegral(SofteningKind kind, double damage) {
  const double d = std::clamp(damage, 0.0, 1.0);
  switch (kind) {
    case SofteningKind::Munjiza:
      return munjizaPartialIntegral(d);
    case SofteningKind::Linear:
      return d - 0.5 * d * d;
    case SofteningKind::Exponential: {
      const double k = kExponentialSofteningRate;
      const double ek = std::exp(-k);
      return ((1.0 - std::exp(-k * d)) / k - d * ek) / (1.0 - ek);
    }
  }
  return 0.0;
}

JointConstants jointConstants(const JointParams& p) {
  requirePositive(p.tensile_strength, "joint law: tensile_strength");
  requirePositive(p.cohesion, "joint law: cohesion");
  requirePositive(p.fracture_energy_I, "joint law: fracture_energy_I");
  requirePositive(p.fracture_energy_II, "joint law: fracture_energy_II");
  requirePositive(p.penalty, "joint law: penalty");
  requirePositive(p.length, "joint law: length");
  if (!(p.friction >= 0.0) || !std::isfinite(p.friction))
    throw std::invalid_argument("joint law: friction must be finite and >= 0");
  if (!(p.viscous_opening_rate >= 0.0) || !std::isfinite(p.viscous_opening_rate))
    throw std::invalid_argument("joint law: viscous_opening_rate must be finite and >= 0");

  JointConstants c;
  c.f_t = p.tensile_strength;
  c.f_s = p.cohesion;
  c.friction = p.friction;
  c.penalty = p.penalty;
  c.length = p.length;
  c.softening = p.softening;
  c.softening_integral = softeningIntegral(p.softening);
  c.o_p = 2.0 * p.length * p.tensile_strength / p.penalty;
  c.s_p = 2.0 * p.length * p.cohesion / p.penalty;
  c.G_I = p.fracture_energy_I;
  c.G_II = p.fracture_energy_II;
  const double elastic_i = 2.0 / 3.0 * c.f_t * c.o_p, elastic_ii = 2.0 / 3.0 * c.f_s * c.s_p;
  if (elastic_i >= c.G_I || elastic_ii >= c.G_II)
    throw std::invalid_argument(
        "joint law: the elastic range (2/3) f o_p = (4/3) h f^2 / p alone stores more than the "
        "fracture energy: raise the penalty or shorten the joint");
  c.o_t = (c.G_I - elastic_i) / (c.softening_integral * c.f_t);
  c.s_t = (c.G_II - elastic_ii) / (c.softening_integral * c.f_s);
  c.viscosity = p.viscous_opening_rate > 0.0 ? c.f_t / p.viscous_opening_rate : 0.0;
  setReciprocals(c);
  return c;
}

JointPointResult jointStress(double opening, double sliding, double damage_max,
                             const JointConstants& c) {
  JointPointResult r;
  if (damage_max >= 1.0) return brokenPoint(opening, c);
  const double abs_s = std::abs(sliding);
  const double part_i = std::max(0.0, (opening - c.o_p) * c.inv_o_t);
  const double part_ii = std::max(0.0, (abs_s - c.s_p) * c.inv_s_t);
  // Parts of order 1: the plain root is safe (std::hypot's care costs a fifth of the loop).
  const double damage = std::max(damage_max, std::sqrt(part_i * part_i + part_ii * part_ii));
  if (part_i > 0.0 || part_ii > 0.0)
    r.mode = classify(part_i, part_ii);
  else  // o/o_p against |s|/s_p, both scaled by o_p s_p
    r.mode = classify(std::max(opening, 0.0) * c.s_p, abs_s * c.o_p);

  if (damage >= 1.0) {
    JointPointResult b = brokenPoint(opening, c);
    b.mode = r.mode;
    return b;
  }
  // Intact points (the bulk of them, every step) skip the softening curve's exp and powers.
  const double z = damage > 0.0 ? softening(c.softening, damage) : 1.0;
  r.damage = damage;
  if (opening < 0.0) {
    r.sigma = c.penalty_per_length * opening;
    r.energy = 0.5 * c.penalty_per_length * opening * opening;
  } else {
    const double x = opening * c.inv_o_p;
    r.sigma = z * c.f_t * elasticShape(x);
    r.energy = z * c.f_t * c.o_p * elasticShapeIntegral(x);
  }
  const double xs = abs_s * c.inv_s_p;
  r.tau = std::copysign(z * c.f_s * elasticShape(xs), sliding);
  r.energy += z * c.f_s * c.s_p * elasticShapeIntegral(xs);
  return r;
}

JointConstants scaledJointConstants(const JointConstants& base, double length,
                                    double strength_factor) {
  // Called for every joint at every step: the reciprocals are scaled rather than recomputed, so
  // that the divisions are the two of the length and the factor and the two of each branch.
  JointConstants c = base;
  const double inv_length = 1.0 / length, inv_factor = 1.0 / strength_factor;
  const double length_ratio = length * base.inv_length, inv_ratio = base.length * inv_length;
  c.length = length;
  c.inv_length = inv_length;
  c.penalty_per_length = base.penalty * inv_length;
  c.f_t = base.f_t * strength_factor;
  c.f_s = base.f_s * strength_factor;
  c.viscosity = base.viscosity * strength_factor;
  c.o_p = base.o_p * length_ratio * strength_factor;
  c.s_p = base.s_p * length_ratio * strength_factor;
  c.inv_o_p = base.inv_o_p * inv_ratio * inv_factor;
  c.inv_s_p = base.inv_s_p * inv_ratio * inv_factor;
  // The softening branch takes what the elastic range leaves of G; a joint so long or strong
  // that its elastic range alone exceeds G (model building refuses nominal ones) keeps a
  // vanishing branch and breaks at the peak.
  const double left_i =
      std::max(c.G_I - 2.0 / 3.0 * c.f_t * c.o_p, 1e-6 * c.o_p * c.softening_integral * c.f_t);
  const double left_ii =
      std::max(c.G_II - 2.0 / 3.0 * c.f_s * c.s_p, 1e-6 * c.s_p * c.softening_integral * c.f_s);
  c.o_t = left_i / (c.softening_integral * c.f_t);
  c.s_t = left_ii / (c.softening_integral * c.f_s);
  c.inv_o_t = (c.softening_integral * c.f_t) / left_i;
  c.inv_s_t = (c.softening_integral * c.f_s) / left_ii;
  return c;
}

double jointViscousStress(double opening_rate, double opening, double damage,
                          const JointConstants& c) {
  if (!(damage > 0.0 && damage < 1.0) || opening <= 0.0 || opening_rate <= 0.0) return 0.0;
  return c.viscosity * opening_rate;
}

double jointStoredEnergy(double opening, double sliding, double damage, const JointConstants& c) {
  if (damage >= 1.0) return opening < 0.0 ? 0.5 * c.penalty_per_length * opening * opening : 0.0;
  const double z = softening(c.softening, damage);
  const double normal = opening < 0.0
                            ? 0.5 * c.penalty_per_length * opening * opening
                            : z * c.f_t * c.o_p * elasticShapeIntegral(opening * c.inv_o_p);
  const double tangential = z * c.f_s * c.s_p * elasticShapeIntegral(std::abs(sliding) * c.inv_s_p);
  return normal + tangential;
}

SeparationWork separationWorkI(const JointConstants& c) {
  return {2.0 / 3.0 * c.f_t * c.o_p, c.f_t * c.o_t * c.softening_integral};
}

SeparationWork separationWorkII(const JointConstants& c) {
  return {2.0 / 3.0 * c.f_s * c.s_p, c.f_s * c.s_t * c.softening_integral};
}

JointFrictionResult jointFriction(double sigma, double sliding, double previous_sliding,
                                  double anchor, double mu, double stiffness) {
  JointFrictionResult r;
  // The stress of the last step (the stick point is where that step left it).
  const double tau_before = stiffness * (previous_sliding - anchor);
  if (!(sigma < 0.0) || mu <= 0.0) {
    r.anchor = sliding;  // open (or frictionless): the faces stick wherever they close again
  } else {
    const double cap = mu * -sigma;
    r.anchor = anchor;
    r.tau = stiffness * (sliding - anchor);
    if (std::abs(r.tau) > cap) {
      r.anchor = sliding - std::copysign(cap / stiffness, r.tau);  // slipping: it follows
      r.tau = std::copysign(cap, r.tau);
    }
    r.energy = 0.5 * r.tau * r.tau / stiffness;
  }
  // Work of the stress over the step (trapezoid) minus the stick spring's gain: the slip times
  // the mean of the stresses before and after, exact for the solver's trapezoidal ledger.
  r.dissipated = 0.5 * (tau_before + r.tau) * (r.anchor - anchor);
  return r;
}

double strengthFactor(double u, double modulus, double volume_ratio) {
  if (!(u > 0.0 && u < 1.0)) throw std::invalid_argument("strengthFactor: u must be in (0, 1)");
  requirePositive(modulus, "strengthFactor: modulus");
  requirePositive(volume_ratio, "strengthFactor: volume_ratio");
  return std::pow(-std::log1p(-u) / volume_ratio, 1.0 / modulus);
}

}  // namespace fdem::solver
