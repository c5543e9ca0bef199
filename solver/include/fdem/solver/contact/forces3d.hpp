// Contact forces between tetrahedron couples, the 3D form of Munjiza's distributed potential
// (PHYSICS.md section 5, docs/theory.md "Contact"): each couple both ways, integrated exactly.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "fdem/solver/contact/detection.hpp"
#include "fdem/solver/contact/forces.hpp"
#include "fdem/solver/parallel.hpp"

namespace fdem::solver {

// The potential of a tetrahedron is phi = 4 min_k lambda_k (lambda its barycentric coordinates):
// 0 on its surface, 1 at its centroid, so phi is the depth below a face over the centroid's
// depth there, as the triangles' 3 min_k lambda_k is in 2D and a penalty p (Pa) means the same
// in both. The energy of contactor c in target t is E = p int_{c cap t} phi_t dV; the forces are
// its exact gradient, summed over both ways (c on t, then t on c) for a couple.

// What a couple carries from pass to pass for itself: for a couple found apart, the motion mark
// (ContactParams::motion) below which its bounding boxes cannot meet yet. Kept to one number, as
// every pass reads it for every couple and every detection moves it: the slip of friction lives
// with the acting couples (CoupleForces3), since only a couple that acted in the last pass has one.
struct CoupleHistory3 {
  double apart_until = 0.0;  // m
};

// Forces on the 8 nodes of a couple (first tetrahedron's 4 nodes, then the second's), x, y, z,
// normal (penalty) and tangential (friction) parts apart so their work can be booked apart; and
// the slip of each contactor face those forces leave for the next pass, a vector in its plane
// (x, y, z), 4 faces for A on B then 4 for B on A (zero for a couple that does not act).
struct CoupleForces3 {
  double normal[24];      // N
  double tangential[24];  // N
  double slip[24];        // m, slip[12 d + 3 f + k]: direction d, contactor face f, component k
};

// The couples that act in a pass and their forces, in couple order, as ActingCouples (forces.hpp)
// for any forces record: the pass's couples cut into kBlocks fixed blocks, each listing its
// acting couples, so memory goes with the couples that act.
template <class Forces>
struct ActingCouplesOf {
  static constexpr auto kBlocks = static_cast<std::size_t>(kFixedBlocks);
  std::array<std::vector<std::int32_t>, kBlocks> couple;  // index into the pass's couples
  std::array<std::vector<Forces>, kBlocks> forces;

  // visit(couple index, forces) in couple order.
  template <class Visit>
  void forEach(Visit&& visit) const {
    for (std::size_t b = 0; b < kBlocks; ++b)
      for (std::size_t k = 0; k < couple[b].size(); ++k) visit(couple[b][k], forces[b][k]);
  }
  std::size_t count() const {
    std::size_t total = 0;
    for (const auto& listed : couple) total += listed.size();
    return total;
  }
  void clear() {
    for (auto& listed : couple) listed.clear();
    for (auto& f : forces) f.clear();
  }
  // The next step books the work of these forces over its motion (checkpoint.hpp).
  template <class Archive>
  void serializeState(Archive& ar) {
    ar.io(couple, forces);
  }
  std::size_t memoryBytes() const {
    std::size_t b = 0;
    for (const auto& listed : couple) b += listed.capacity() * sizeof(std::int32_t);
    for (const auto& f : forces) b += f.capacity() * sizeof(Forces);
    return b;
  }
};
using ActingCouples3 = ActingCouplesOf<CoupleForces3>;

// Evaluates every couple of tetrahedra (element_nodes: 4 per element, positively oriented;
// positions x and half-step velocities v: 3 per node) with the 2D pass's parameters and
// conventions (ContactParams: the smaller penalty of the two elements; the motion mark for
// skipping apart couples; Coulomb friction, each contactor face a spring on its slip at its
// centre of pressure, of stiffness p_t int |grad phi_t| dA over its part inside, p_t = ratio x p,
// capped at mu x its normal force): updates history[c] and lists in `acting` the couples with a
// force, with their forces and slips; a couple's slip starts from its entry in `previous` (the
// last pass's acting couples, indexed against the same couples; zero when not there). Each couple
// writes only its own slots: the same bits on any number of threads. Allocates only while an
// acting list grows past its capacity. Throws std::invalid_argument when previous is acting.
void computeContactForces3(const ContactParams& p, std::span<const double> x,
                           std::span<const double> v, std::span<const std::int32_t> element_nodes,
                           std::span<const Couple> couples, std::span<CoupleHistory3> history,
                           const ActingCouples3& previous, ActingCouples3& acting,
                           PhaseTimers* timers = nullptr);

// The normal forces of one contactor tetrahedron on one target (4 corners each, x, y, z,
// positively oriented): adds to f_contactor and f_target (4 nodes x 3) minus the gradient of
// potentialEnergy3 with respect to each one's corners. Exposed for unit tests.
void potentialForce3(const double contactor[12], const double target[12], double penalty,
                     double f_contactor[12], double f_target[12]);

// J, E = penalty x int over (contactor cap target) of phi_target dV: the potential energy of one
// way of a couple (a couple stores the sum of both ways).
double potentialEnergy3(const double contactor[12], const double target[12], double penalty);

// Carries each couple's history and the last pass's acting couples over to a new couple list
// (both sorted), in place, as the 2D remapHistory (forces.hpp): couples that persist keep their
// mark and their slip, new ones start at zero, acting couples that do not persist are dropped.
void remapHistory(std::vector<Couple>& old_couples, std::vector<CoupleHistory3>& history,
                  ActingCouples3& acting, std::span<const Couple> new_couples);

// Adds couples none of which is listed yet (sorted, unique) to a sorted couple list, with fresh
// histories, keeping it sorted and the last pass's acting couples at their couples: what a
// search around new crack faces finds, in time linear in the list but without comparing it
// couple by couple with a new one (remapHistory). Throws std::logic_error on a couple already
// listed (the lists are then left as they were).
void insertCouples(std::vector<Couple>& couples, std::vector<CoupleHistory3>& history,
                   ActingCouples3& acting, std::span<const Couple> added);

// The contact penalty's bound on a surface tetrahedron, omega = K (2 / h) sqrt(p / rho) with h its
// smallest altitude. A face of area A pressed into a target whose altitude onto it is h' sees
// phi rise by 4 / h' per metre of depth: its 3 nodes' uniform mode has the stiffness 4 p A / h'
// per way, 4 p A (1 / h + 1 / h') both ways. On a free tetrahedron's lumped masses (rho V / 4 a
// node, rho A h / 4 for the face) and two bodies, omega^2 = (4 / h + 4 / h')^2 p / rho
// <= 64 p / (rho h_min^2): K = 4. The 2D way (a node's tributary area A with the mesh's mass
// rho A h / 2, docs/theory.md "Stable time step") gives K = sqrt(8); two free regular tetrahedra
// face to face ring at sqrt(2) times that (tests), as a fragment or a one-element-thick ply can.
// The tangential spring (p_t int |grad phi| dA) has this bound times sqrt(p_t / p). Between
// meshed bodies a surface node carries the mass of every tetrahedron around it, and this bound is
// 2.3 to 2.9 times too short a step: tetMeshContactOmegaSquared (solid3d/tet_time_step.hpp) bounds
// the contact on the nodes' own masses and keeps this one where tetrahedra may crack loose.
inline constexpr double kContactOmegaFactor3 = 4.0;
// rad/s, for the tetrahedron's 4 corners (x, y, z); infinite for a flat or inverted one.
double contactOmega3(const double tet[12], double penalty, double density);

}  // namespace fdem::solver
