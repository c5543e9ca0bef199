// Triangular facet joints between tetrahedra (on-demand fracture in 3D, docs/theory.md "3D facet
// joints"): the 6-node joints that open where a facet's traction reached its strength, their
// force kernel with the extrinsic law (extrinsic_law.hpp), and their broken faces' contact.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "fdem/solver/fracture/joints.hpp"
#include "fdem/solver/kernels/extrinsic_law.hpp"
#include "fdem/solver/parallel.hpp"
#include "fdem/solver/state.hpp"

namespace fdem::solver {

// Joints as structure-of-arrays. Nodes 0, 1, 2 are side A's facet nodes in A's facet order
// (TetrahedronTraits::kFacetLocalNodes: their right-hand normal points out of A, into B); node
// 3 + i is side B's node at the same mesh vertex as node i. The opening is measured from A's
// face to B's along that normal, the sliding in the facet's plane.
// A joint starts with activateJoint3 of the facet's traction in its frame at activation (n the
// facet's normal out of A, e1 along node 0 -> 1, e2 = n x e1: computeTetJointForces' frame, which
// the faces' mid-surface then carries), and the ledger books start_energy = t_c^2 / (2k) area0
// and input = extrinsicStoredEnergy3(0, 0, 0, 0) area0 into it, as the 2D fracture phase does.
struct TetJointState {
  static constexpr int kNodes = 6;
  static constexpr int kPoints = 3;        // integration points on the facet
  std::vector<std::int32_t> nodes;         // [6 n]
  std::vector<std::int32_t> elements;      // [2 n]: tetrahedra A, B
  std::vector<std::int32_t> facet;         // [n]: the facet it opened on (the model's facets)
  std::vector<std::int32_t> material;      // [n]: index into the joint material table
  std::vector<double> area0;               // m^2, reference area of the facet [n]
  std::vector<double> strength;            // Weibull factor on the strengths [n], 1 without
  std::vector<ActivatedJoint> activation;  // what it keeps of its activation [n]
  std::vector<double> damage;              // D at each point [kPoints n], 0..1
  std::vector<double> last_separation;     // m, opening and the two slidings at each point at the
                                        // last pass [3 kPoints n], for the dissipation's trapezoid
  std::vector<double> stick;       // m, the friction's stick point at each point, two
                                   // tangential components [2 kPoints n]
  std::vector<double> stored;      // J, energy stored at t [n]
  std::vector<double> dissipated;  // J, released by damage so far [n]
  std::vector<double> friction;    // J, friction of its broken faces [n]
  // J: the work its nodes did on it so far and what the ledger booked into it from outside (the
  // activation state, less what the break took back) [n], as JointState's.
  std::vector<double> work_in;
  std::vector<double> input;
  std::vector<double> nodal_force;   // N, x, y, z on each of the 6 nodes [18 n]
  std::vector<std::uint8_t> broken;  // 0 intact, 1 broken (faces touch through it), 2 released
  std::vector<std::uint8_t> mode;    // JointMode of the last damage growth (or the break) [n]
  std::vector<double> break_time;    // s, -1 while intact [n]

  std::size_t count() const { return area0.size(); }
  template <class Archive>
  void serializeState(Archive& ar) {
    ar.io(nodes, elements, facet, material, area0, strength, activation, damage, last_separation,
          stick, stored, dissipated, friction, work_in, input, nodal_force, broken, mode,
          break_time);
  }
  // Appends one intact joint (nodes, elements, facet, material, area0, strength and activation
  // set by the caller afterwards).
  void append();
  // Room for n joints in every per-joint array.
  void reserve(std::size_t n);
};

struct TetJointForceParams {
  std::span<const JointMaterial> materials;  // on-demand materials (JointMaterial::on_demand)
  double time = 0.0;                         // s, stamped on joints that break in this pass
  double friction = 0.0;                     // Coulomb coefficient between broken faces
  // Positions at the last step: when given, the pass books the work of the joints' forces over
  // the step from there to x (the trapezoid of the old and the new forces); empty: no work.
  std::span<const double> x_prev = {};
};

// Stress, damage, energies and nodal forces of every joint at positions x (x[3 i + k]), the 3D
// form of computeJointForces' on-demand path (docs/theory.md "3D facet joints"):
//  - frame: on the mid-surface m_i = (x_i + x_(3+i)) / 2, normal n by the right hand of m0, m1,
//    m2 (from A into B), e1 along m1 - m0, e2 = n x e1, current area A;
//  - separation at point g: delta_g = sum_i N_i(g) (x_(3+i) - x_i), opening delta.n, slidings
//    (delta.e1, delta.e2) into extrinsicStress3 (ActivatedJoint's offsets in that frame);
//  - 3 points, the interior rule (2/3, 1/6, 1/6) and its permutations, weight A / 3 each;
//  - forces: the exact gradient of W = sum_g (A/3) psi_g, the frame's turn and area included
//    (so that broken faces sliding under friction pump no energy).
// Joints that reach D >= 1 at every point break (break_time = time) and their faces touch
// through the joint (compression k min(o^, 0) at the activation slope, Coulomb friction with the
// stick penalty kFrictionStickShare k on the 2-component slip) until they part by h, slide by
// h / 2 (by h while a vertex is pressed) or turn 45 degrees against each other (their frame
// shrunk under a quarter of area0 likewise), when they are released (state 2) to general contact;
// h is the side of the equilateral triangle of area0. An intact joint whose faces turned as far
// is broken and released there. Sums over fixed blocks: the same bits on any number of threads.
// The report's energies are in J; no allocation.
JointForceReport computeTetJointForces(const TetJointForceParams& p, std::span<const double> x,
                                       TetJointState& joints, PhaseTimers* timers = nullptr);

// node_force[3 i + k] += the joints' nodal forces at node i, in incidence order (entries
// 6 x joint + local node: buildNodeIncidence(n, joints.nodes, 6)); nodes without joints are left.
void addTetJointForces(const NodeIncidence& joint_incidence,
                       std::span<const double> joint_nodal_force, std::span<double> node_force,
                       PhaseTimers* timers = nullptr);

// Energy joint j holds or gave off beyond what was put into it (see TetJointState::work_in).
double tetJointEnergyCreated(const TetJointState& joints, std::size_t j);

// Largest point damage of joint j, 1 once it broke.
double tetJointDamage(const TetJointState& joints, std::size_t j);

}  // namespace fdem::solver
