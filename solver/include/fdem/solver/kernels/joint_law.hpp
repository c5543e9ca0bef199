// Pointwise cohesive law of the 4-node joint (crack) elements: softening curves, the
// opening/sliding -> stress law with irreversible damage, its energies, and Weibull strength
// scatter (PHYSICS.md section 4). Values in, values out; no connectivity, no allocation.
#pragma once

namespace fdem::solver {

// Softening curve z(D) on D in [0, 1]: z(0) = 1, z(1) = 0, non-increasing.
//   Munjiza:     Evans & Marathe's fit used by Munjiza (a = 0.63, b = 1.8, c = 6.0),
//                z = [1 - (a+b-1)/(a+b) exp(D (a+cb)/((a+b)(1-a-b)))] [a(1-D) + b(1-D)^c].
//   Linear:      z = 1 - D.
//   Exponential: z = (exp(-k D) - exp(-k)) / (1 - exp(-k)), k = kExponentialSofteningRate. The
//                shifted form reaches z(1) = 0 exactly, so the joint breaks at D = 1 with no
//                stress jump, unlike a plain exp(-k D) cut off at D = 1.
enum class SofteningKind { Munjiza, Linear, Exponential };

// k = 5 puts z(0.2) = 0.36: most of the strength is lost in the first fifth of the softening
// range, the brittle "sharp drop then tail" shape Chen & Chan use for glass.
inline constexpr double kExponentialSofteningRate = 5.0;

// z(D); D is clamped to [0, 1].
double softening(SofteningKind kind, double damage);
// I_z = integral of z over [0, 1], in closed form: Munjiza 0.386307, linear 1/2, exponential
// 1/k - exp(-k)/(1 - exp(-k)) = 0.193216.
double softeningIntegral(SofteningKind kind);
// Z(D) = integral of z over [0, D], in closed form; Z(1) = I_z.
double softeningPartialIntegral(SofteningKind kind, double damage);

// Inputs of one joint material (one material pair: glass-glass, glass-interlayer, ...).
struct JointParams {
  double tensile_strength = 0;    // Pa, f_t (required, > 0)
  double cohesion = 0;            // Pa, f_s = c, shear strength at zero normal stress (> 0)
  double friction = 0;            // -, mu_i, internal friction of Mohr-Coulomb (>= 0)
  double fracture_energy_I = 0;   // J/m^2, G_I (> 0)
  double fracture_energy_II = 0;  // J/m^2, G_II (> 0)
  double penalty = 0;             // Pa, p (~10E-100E)
  double length = 0;              // m, h: the joint length that sets o_p = 2 h f_t / p
  SofteningKind softening = SofteningKind::Munjiza;
  double viscous_opening_rate = 0;  // m/s, v_v of the viscous stress (> 0); 0: rate-independent
};

// Derived constants the pointwise law reads; build once per material with jointConstants().
//   o_p = 2 h f_t / p, s_p = 2 h f_s / p: the elastic range, so that the initial slope of the
//     elastic curve, 2 f_t / o_p = p / h, equals the compression penalty's.
//   o_t = (G_I - (2/3) f_t o_p) / (I_z f_t), s_t alike with G_II, f_s, s_p: the softening branch
//     takes what the elastic range's (2/3) f o_p leaves, so a full separation (elastic range,
//     then softening) does exactly G_I (G_II) of work per unit area, whatever h and p. Munjiza's
//     o_t = max(2 o_p, 3 G / f_t) dissipates 3 I_z G = 1.16 G with his curve (more for small
//     G): the energy ledger (V8), the crack speed and the fragment sizes depend on the fracture
//     energy, so it is matched exactly. jointConstants throws when (2/3) f o_p >= G.
// Mohr-Coulomb's compression term is friction, not cohesion: the cohesive law below depends on
// the sliding alone (so it is elastic at fixed damage, with a potential), and the joint adds a
// Coulomb friction mu_i |sigma| under compression (jointFriction), which dissipates when it slips.
// The shear strength of an intact joint is then z(D) c + mu_i max(-sigma, 0).
struct JointConstants {
  double f_t = 0, f_s = 0, friction = 0, penalty = 0, length = 0;
  double o_p = 0, s_p = 0, o_t = 0, s_t = 0;  // m
  double G_I = 0, G_II = 0;                   // J/m^2
  double softening_integral = 0;              // I_z
  SofteningKind softening = SofteningKind::Munjiza;
  double viscosity = 0;  // Pa s/m, eta = f_t / v_v (scales with f_t); 0: rate-independent
  // Reciprocals and p / h, set with the rest: the law runs at every point of every joint at every
  // step, where divisions were most of its cost.
  double inv_length = 0, penalty_per_length = 0;              // 1/m, Pa/m
  double inv_o_p = 0, inv_s_p = 0, inv_o_t = 0, inv_s_t = 0;  // 1/m
};

// Validates `p` (throws std::invalid_argument naming the bad field) and derives the constants.
JointConstants jointConstants(const JointParams& p);

// The constants of one joint of length h whose strengths are scaled by x (Weibull scatter; 1
// without): f_t, f_s and o_p, s_p scale with x (and o_p, s_p with h), and o_t, s_t follow from
// G_I, G_II as in jointConstants, so every joint does exactly G of work to separate. `base`
// comes from jointConstants() at any length.
JointConstants scaledJointConstants(const JointConstants& base, double length,
                                    double strength_factor);

enum class JointMode { None, I, II, Mixed };

struct JointPointResult {
  double sigma = 0;   // Pa, normal stress, tension positive
  double tau = 0;     // Pa, shear stress, the sign of the sliding
  double energy = 0;  // J/m^2, stored at (o, s) and the new D (= jointStoredEnergy)
  double damage = 0;  // D to store as the point's new history (>= the input damage_max, <= 1)
  bool broken = false;
  JointMode mode = JointMode::None;
};

// The cohesive law at one integration point. opening o and sliding s in m; damage_max is the
// point's history (largest D so far).
//   o < 0:        sigma = p o / h (penalty; never softened: closing faces are contact).
//   0 <= o:       sigma = z(D) f_t g(o / o_p), g(x) = 2x - x^2 for x < 1, 1 beyond;
//   shear:        tau = z(D) f_s g(|s| / s_p) sign(s) (f_s the cohesion c);
//   damage:       D_now = sqrt(<(o - o_p)/o_t>^2 + <(|s| - s_p)/s_t>^2), <x> = max(x, 0),
//                 which is the single-mode formula when only one mode exceeds its range;
//                 D = max(damage_max, D_now).
// Unloading rule: the stress is the same function of (o, s) at fixed D, so after damage D the
// point unloads and reloads along z(D) times the intact curve, to zero stress at o = 0. That
// makes the law elastic at fixed D with the stored energy jointStoredEnergy (no energy is made
// in an unload-reload cycle), dissipation happens only while D grows (z' <= 0), the stress never
// exceeds the softened envelope, and it needs no history other than D.
// Broken (D >= 1, also when damage_max >= 1 on entry): tau = 0, and sigma = 0 in tension; closing
// faces (o < 0) still meet the penalty p o / h, so faces broken at one point do not sink into
// each other before the whole joint has broken (the joint loop then takes over their contact).
// mode: by the share of D_now^2 from each mode (>= 90 %: that mode, else Mixed); in the elastic
// range by the larger of o/o_p and |s|/s_p under the same rule; None when o <= 0 and s = 0.
JointPointResult jointStress(double opening, double sliding, double damage_max,
                             const JointConstants& c);

// Rate-dependent cohesion (velocity toughening): the viscous stress eta max(v_o, 0) of a point
// that softens (0 < D < 1) and is open (o > 0), with v_o its opening rate; 0 elsewhere and
// without a viscosity. It adds to jointStress's sigma and dissipates all its work: a crack tip
// running at speed v opens its points at v_o ~ v o_t / l (l the length over which a point
// softens), so the work eta v_o o_t per unit area rises with the speed, the rising G(v) of glass
// towards its terminal speed (docs/theory.md).
double jointViscousStress(double opening_rate, double opening, double damage,
                          const JointConstants& c);

// Energy per unit area stored in the point at fixed damage D (the potential whose derivatives
// are sigma and tau at fixed D): p o^2 / (2h) for o < 0, else z(D) f_t o_p Phi(o / o_p), plus
// z(D) f_s s_p Phi(|s| / s_p), Phi(x) = x^2 - x^3/3 for x < 1, 2/3 + (x - 1) beyond.
// When broken only the compression penalty's p o^2 / (2h) for o < 0.
double jointStoredEnergy(double opening, double sliding, double damage, const JointConstants& c);

// Work per unit area of a full monotonic separation in one mode, closed form: the elastic
// range (2/3) f o_p and the softening branch f o_t I_z (together G_I or G_II exactly).
struct SeparationWork {
  double elastic = 0;    // J/m^2
  double softening = 0;  // J/m^2
};
SeparationWork separationWorkI(const JointConstants& c);
SeparationWork separationWorkII(const JointConstants& c);

// Coulomb friction between two faces pressed together with normal stress sigma (< 0), with a
// stick penalty: tau = k (s - anchor), capped at mu |sigma|; while capped the anchor follows the
// sliding. Open faces (sigma >= 0) carry nothing and re-anchor at the current sliding. The slip
// dissipates (tau_before + tau) / 2 times the anchor's move, tau_before = k (s_before - anchor):
// the work of the friction stress over the step minus what its stick spring gained, as the
// solver's trapezoidal ledger books it. Used for the internal friction of intact joints (mu_i)
// and between the faces of broken ones.
struct JointFrictionResult {
  double tau = 0;         // Pa
  double anchor = 0;      // m, the new stick point
  double dissipated = 0;  // J/m^2 in this call
  double energy = 0;      // J/m^2, in the stick spring: tau^2 / (2k)
};
JointFrictionResult jointFriction(double sigma, double sliding, double previous_sliding,
                                  double anchor, double mu, double stiffness);

// The stick penalty of joint friction as a share of the joint's p / h: stiff enough that the
// elastic slip is a fraction of o_p, soft enough that intact joints under compression stiffen
// in shear by only a quarter (the stable time step counts it).
inline constexpr double kFrictionStickShare = 0.25;

// Weibull strength scatter: the factor x on f_t for one joint from a uniform variate u in (0, 1)
// (the caller owns the seeded RNG), with modulus m and volume_ratio = V / V0 (the joint's
// stressed volume over the volume at which f_t is the Weibull scale). Failure probability
// P(x) = 1 - exp(-(V/V0) x^m), so x = (-ln(1 - u) V0 / V)^(1/m): larger joints are weaker.
// Throws std::invalid_argument for u outside (0, 1), m <= 0 or volume_ratio <= 0.
double strengthFactor(double u, double modulus, double volume_ratio);

}  // namespace fdem::solver
