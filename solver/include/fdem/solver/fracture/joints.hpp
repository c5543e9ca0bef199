// Joint (crack) elements of the fracture zones (PHYSICS.md section 4): the 4-node joints that
// node splitting puts on every edge there, their force kernel, and the record of broken joints.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "fdem/solver/kernels/extrinsic_law.hpp"
#include "fdem/solver/kernels/joint_law.hpp"
#include "fdem/solver/parallel.hpp"

namespace fdem::solver {

// The 2 Gauss points of a joint on [0, 1] (from node 0's end to node 1's) and their weight per
// unit length: the force kernel and the stable time step both integrate with them.
inline constexpr double kJointGaussPoint[2] = {0.5 - 0.5 * 0.57735026918962576451,
                                               0.5 + 0.5 * 0.57735026918962576451};
inline constexpr double kJointGaussWeight = 0.5;

// What a joint separates: a crack inside a brittle ply, the bond between two materials
// (debonding), or the interlayer itself (tearing).
enum class JointKind : std::uint8_t { Crack = 0, Interface = 1, Tear = 2 };

// One entry of the joint material table (one material pair).
struct JointMaterial {
  std::string name;  // "glass" for a ply's own joints, "glass/pvb" for an interface
  JointKind kind = JointKind::Crack;
  JointConstants constants;    // at constants.length; scaled per joint by scaledJointConstants
  double weibull_modulus = 0;  // 0: every joint has the nominal strength
  // On-demand (extrinsic) joints start where a facet's traction reached `strength` and follow
  // extrinsicStress from there; pre-inserted (intrinsic) ones follow jointStress from closed.
  bool on_demand = false;
  FacetStrength strength;       // on demand: the nominal strengths (times the facet's factor)
  ExtrinsicMaterial extrinsic;  // on demand: G_I, G_II, softening
};

// The least traction, on any plane, that can open a facet of this on-demand material with strength
// factor `factor`: min(f_t, c) (tension needs t_n^2 + (t_s f_t / c)^2 >= f_t^2, compression
// |t_s| >= c + mu |t_n|). No traction exceeds the stress's Frobenius norm, so a facet whose
// stress norm is under it cannot open (the activation passes' prefilter, 2D and 3D).
inline double leastOpeningTraction(const JointMaterial& jm, double factor) {
  return factor *
         (jm.strength.tensile < jm.strength.cohesion ? jm.strength.tensile : jm.strength.cohesion);
}

// The share of the step's room an opened joint's slope takes, k = share (m / nodes) (2/dt)^2 / A
// (docs/theory.md "On-demand fracture"): Gershgorin on a node of one element's mass with two new
// joints beside the element's own omega <= safety x 2 / dt allows 0.5 (1 - safety^2); a quarter
// of that, because at half of it (the first choice) the 2D ball example's crushed zone ran
// unstable at 51.7 us, and at an eighth it ran to 60 us with a balance 10x better. Above 0.9 the
// bound leaves no room; the slope is then the one at 0.9 (a step that close to the limit is the
// user's choice, and Gershgorin's bound is conservative). stable_dt 0: unknown, taken as 2 dt.
inline double jointSlopeShare(double dt, double stable_dt) {
  double safety = stable_dt > 0.0 ? dt / stable_dt : 0.5;
  if (safety > 0.9) safety = 0.9;
  return 0.0625 * (1.0 - safety * safety);
}

// Joints as structure-of-arrays. Nodes 0, 1 lie on side A along the edge (A's counter-clockwise
// order), 3 and 2 face them on side B: the opening is measured from A's face to B's.
struct JointState {
  static constexpr int kPoints = 2;     // 2-point Gauss integration along the joint
  std::vector<std::int32_t> nodes;      // [4 n]
  std::vector<std::int32_t> elements;   // [2 n]: A, B
  std::vector<std::int32_t> material;   // [n], index into the joint material table
  std::vector<double> length0;          // m, reference length h [n]
  std::vector<double> strength;         // Weibull factor on the strengths [n], 1 without
  std::vector<double> damage;           // D at each integration point [kPoints n], 0..1
  std::vector<double> last_separation;  // m, opening and sliding at each point at the last pass
                                        // [2 kPoints n], for the dissipation's trapezoid
  std::vector<double> stick;            // m, the friction's stick point at each point [kPoints n]
  std::vector<double> viscous_force;    // N (N/m in 2D), the viscous stress times the point's
                                        // weight at the last pass [kPoints n], for its trapezoid;
                                        // empty unless a joint material is rate-dependent
  std::vector<double> stored;           // J (J/m in 2D), energy stored at t [n]
  std::vector<double> dissipated;       // J (J/m in 2D), released by damage so far [n]
  std::vector<double> friction;         // J (J/m in 2D), friction of its broken faces [n]
  // J (J/m in 2D): the work its nodes did on it so far (the ledger's trapezoid) and what the
  // ledger booked into it from outside (on demand the activation state, less what the break took
  // back) [n]. stored + dissipated + friction - work_in - input is what the joint created from
  // nothing: its share of the ledger's balance error (jointEnergyCreated).
  std::vector<double> work_in;
  std::vector<double> input;
  std::vector<double> nodal_force;   // N, x and y on each of the 4 nodes [8 n]
  std::vector<std::uint8_t> broken;  // 0 intact, 1 broken (faces touch through it), 2
                                     // released (faces apart: general contact only) [n]
  std::vector<std::uint8_t> mode;    // JointMode of the last damage growth (or the break) [n]
  std::vector<double> break_time;    // s, -1 while intact [n]
  // On-demand joints: the facet each one opened on (index into the model's facets) and what it
  // keeps of its activation [n]; empty for pre-inserted joints.
  std::vector<std::int32_t> facet;
  std::vector<ActivatedJoint> activation;

  std::size_t count() const { return length0.size(); }
  // Every field (checkpoint.hpp): on demand the joints are the cracks opened so far.
  template <class Archive>
  void serializeState(Archive& ar) {
    ar.io(nodes, elements, material, length0, strength, damage, last_separation, stick,
          viscous_force, stored, dissipated, friction, work_in, input, nodal_force, broken, mode,
          break_time, facet, activation);
  }
  // Sizes every per-joint array for n joints (nodes, elements, material, length0 set by the
  // caller afterwards) and sets the rest to the intact state.
  void resize(std::size_t n);
  // Appends one intact joint (nodes, elements, material, length0 and the on-demand arrays set by
  // the caller afterwards); keeps viscous_force's size in step when it is in use.
  void append();
  // Room for n joints in every per-joint array.
  void reserve(std::size_t n);
};

struct JointForceParams {
  std::span<const JointMaterial> materials;
  double depth = 1.0;     // m, out-of-plane thickness (1 in plane strain)
  double time = 0.0;      // s, stamped on joints that break in this pass
  double friction = 0.0;  // Coulomb coefficient between broken faces
  // Positions at the last step: when given, the pass books the work of the joints' forces over
  // the step from there to x (the trapezoid of the old and the new forces); empty: no work.
  std::span<const double> x_prev = {};
  // The step from x_prev to x: the opening rates of rate-dependent joints (0: no viscous stress).
  double dt = 0.0;
};

struct JointForceReport {
  std::size_t newly_broken = 0;
  std::size_t newly_released = 0;
  double stored = 0.0;      // sum of JointState::stored after the pass
  double dissipated = 0.0;  // sum of JointState::dissipated after the pass
  double friction = 0.0;    // sum of JointState::friction after the pass
  double work = 0.0;        // J (J/m in 2D): work of the joint forces over the step (x_prev -> x)
  // J (J/m in 2D): the activation-state energy of the on-demand joints that broke in this pass,
  // which their dissipation no longer counts (ActivatedJoint::start_energy)
  double released_start_energy = 0.0;
};

// Stress, damage, energies and nodal forces of every joint at positions x. Joints that reach
// D >= 1 at every integration point break (break_time = time); from then on they carry no
// tension, and their faces, which were neighbours, touch through the joint itself: the
// compression penalty p o / h where they overlap (o < 0) and Coulomb friction with a stick
// penalty p / h, capped at mu |sigma|. This face contact is exactly conservative, where the
// distributed potential between two triangles is not (a deforming pair gains or loses a few
// per cent of f r per cycle, which crack faces vibrating at the joint frequency turn into a
// runaway). Once the faces have parted by a joint length, or slid by half of one, the joint is
// released (state 2) and general contact takes the pair over.
// Sums run over fixed blocks: the same bits on any number of threads.
JointForceReport computeJointForces(const JointForceParams& p, std::span<const double> x,
                                    JointState& joints, PhaseTimers* timers = nullptr);

// Energy joint j holds or gave off beyond what was put into it (see JointState::work_in).
double jointEnergyCreated(const JointState& joints, std::size_t j);

// Largest point damage of joint j, 1 once it broke.
double jointDamage(const JointState& joints, std::size_t j);

// Largest point damage of each element's joints (0 for elements with none, 1 for broken).
void elementDamage(const JointState& joints, std::size_t element_count, std::vector<double>& out);

}  // namespace fdem::solver
