// Pointwise law of on-demand (extrinsic) fracture (PHYSICS.md section 4b, docs/theory.md
// "On-demand fracture"): when a facet's traction reaches the strength, and the cohesive law the
// new joint follows from the traction it carried down to zero. Values in, values out.
#pragma once

#include "fdem/solver/kernels/joint_law.hpp"

namespace fdem::solver {

// Strength of a facet between two elements (one material pair), scaled per facet by its Weibull
// factor.
struct FacetStrength {
  double tensile = 0;   // Pa, f_t
  double cohesion = 0;  // Pa, c: shear strength at zero normal stress
  double friction = 0;  // -, mu_i of Mohr-Coulomb under compression
};

// How far a facet's traction is towards activation: >= 1 activates. Tension (t_n > 0):
// sqrt(t_n^2 + (t_s / beta)^2) / f_t with beta = c / f_t (Camacho-Ortiz's effective traction);
// compression: |t_s| / (c + mu_i |t_n|) (Mohr-Coulomb).
double activationLoad(double normal_traction, double shear_traction, const FacetStrength& s);

// What an activated joint keeps of its activation (per joint; uniform along a facet, whose
// elements have constant stress). The law runs on the shifted separations o + opening_offset,
// s + sliding_offset, which put the activation state exactly where the law carries the
// activation traction, so the joint starts with the force the continuum had.
struct ActivatedJoint {
  double opening_offset = 0;    // m, t_n0 / k (negative when activated in compression)
  double sliding_offset = 0;    // m, t_s0 / k (in 3D the first tangential component, t_s0,1 / k)
  double strength = 0;          // Pa, t_c: the cohesive traction at activation
  double critical_opening = 0;  // m, delta_c = G / (I_z t_c): the softening's length
  double stiffness = 0;         // Pa/m, k: the slope about the activation state
  double fracture_energy = 0;   // J/m^2, G fixed at activation by the mode mixity
  // J (J/m in 2D): t_c^2 / (2k) over the facet, the cohesive part of the activation state's
  // energy: booked as put in when the joint starts, released with G when it breaks.
  double start_energy = 0;
  // m, t_s0,2 / k: the second tangential component of a facet joint between tetrahedra (along e2
  // of its frame, docs/theory.md "3D facet joints"); 0 in 2D.
  double sliding_offset_2 = 0;
};

// The fracture energies and softening of a joint material.
struct ExtrinsicMaterial {
  double G_I = 0, G_II = 0;  // J/m^2
  SofteningKind softening = SofteningKind::Munjiza;
};

// The activation record of a facet that carried (t_n0, t_s0) when it activated: t_c =
// sqrt(<t_n0>^2 + t_s0^2) (a compressive t_n0 stays with the contact penalty), the mixity
// m = t_s0^2 / t_c^2 (1 under compression) sets G = (1 - m) G_I + m G_II, delta_c =
// G / (I_z t_c). `stiffness` k (Pa/m) is the caller's: the largest the stable step allows.
ActivatedJoint activateJoint(double normal_traction, double shear_traction, double stiffness,
                             const ExtrinsicMaterial& m);

// The 3D activation record of a facet that carried the normal traction t_n0 and the tangential
// traction (t_s0,1, t_s0,2) in its frame's tangents (e1, e2): activateJoint with the shear's
// magnitude |t_s0| = hypot(t_s0,1, t_s0,2) for t_c, the mixity, G and delta_c, and the offsets
// o_0 = t_n0 / k, s_0 = (t_s0,1, t_s0,2) / k, so that the joint starts with the traction vector
// the continuum had.
ActivatedJoint activateJoint3(double normal_traction, double shear_1, double shear_2,
                              double stiffness, const ExtrinsicMaterial& m);

// The law at one integration point: o, s the raw opening and sliding (m), damage_max the point's
// history. With o^ = o + o_0, s^ = s + s_0 and the effective opening d = sqrt(<o^>^2 + s^2),
// d_0 = t_c / k the activation state's:
//   damage   D = max(damage_max, (d - d_0) / delta_c), at most 1;
//   envelope t = t_c z(D) once d reaches d_D = d_0 + D delta_c, and t d / d_D below it (unloading
//            and reloading run straight to d = 0: elastic at fixed D, slope at most k);
//   stresses sigma = t <o^> / d + k min(o^, 0), tau = t s^ / d;
//   broken   (D >= 1): sigma = k min(o^, 0) only.
// The effective opening weighs sliding like opening (Camacho and Ortiz's beta is 1 here: the
// shear strength enters through the activation traction), so the slope stays k in both
// directions. A full separation from activation takes exactly G of work (and releases the
// activation state's t_c d_0 / 2 with it).
JointPointResult extrinsicStress(double opening, double sliding, double damage_max,
                                 const ActivatedJoint& a, SofteningKind softening);

// The law at one point of a 3D facet joint: the raw opening o and the two slidings (s_1, s_2)
// along the frame's tangents. Exactly extrinsicStress with the sliding a vector: s^ = s + s_0
// (both components shifted), d = sqrt(<o^>^2 + |s^|^2), tau_i = t s^_i / d; the law is isotropic
// in the facet's plane (only |s^| enters the damage). With s_2 = sliding_offset_2 = 0 it gives
// extrinsicStress's bits (sigma, tau_1 = tau, energy, damage, mode).
struct JointPointResult3 {
  double sigma = 0;   // Pa, normal stress, tension positive
  double tau_1 = 0;   // Pa, shear stress along e1, the sign of s^_1
  double tau_2 = 0;   // Pa, shear stress along e2
  double energy = 0;  // J/m^2, stored at (o, s) and the new D (= extrinsicStoredEnergy3)
  double damage = 0;  // the point's new history
  bool broken = false;
  JointMode mode = JointMode::None;
};
JointPointResult3 extrinsicStress3(double opening, double sliding_1, double sliding_2,
                                   double damage_max, const ActivatedJoint& a,
                                   SofteningKind softening);

// Energy per unit area stored at fixed D (the potential of extrinsicStress's stresses):
// k <-o^>^2 / 2 + t_c z(D) d^2 / (2 d_D); when broken only the first term.
double extrinsicStoredEnergy(double opening, double sliding, double damage, const ActivatedJoint& a,
                             SofteningKind softening);
// The same in 3D (the potential of extrinsicStress3's stresses): |s^|^2 where the 2D form has s^2.
double extrinsicStoredEnergy3(double opening, double sliding_1, double sliding_2, double damage,
                              const ActivatedJoint& a, SofteningKind softening);

// Energy per unit area dissipated once the damage has reached D, exactly: the work along the
// envelope up to d_D less what the point then stores there,
//   Phi(D) = t_c d_0 / 2 + t_c delta_c Z(D) - t_c z(D) d_D / 2,  Z(D) = integral_0^D z,
// so Phi(0) = 0 and Phi(1) = t_c d_0 / 2 + G. Damage grows only on the envelope, so the energy a
// step releases is Phi(D_new) - Phi(D_old) however long the step (docs/theory.md).
double extrinsicDissipatedEnergy(double damage, const ActivatedJoint& a, SofteningKind softening);

}  // namespace fdem::solver
