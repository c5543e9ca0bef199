// The stable time step of the tetrahedra's central differences, dt < 2 / omega_max (PHYSICS.md
// section 1, docs/theory.md "Stable time step"): omega_max of the whole mesh by Lanczos, the
// free-element bound, and, for checking both, power iteration on the force kernel itself.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "fdem/solver/solid3d/tet_model.hpp"

namespace fdem::solver {

struct TetStableStep {
  double dt = 0.0;         // s, 2 / omega_max (before any safety factor); inf without stiffness
  double omega_max = 0.0;  // rad/s, of the small-strain lumped-mass M^-1 K, held dofs removed
  int iterations = 0;      // Lanczos iterations taken
};

// omega_max of the mesh by Lanczos on M^-1/2 K M^-1/2 (small-strain stiffness of the model's
// formulation at the reference configuration, instantaneous moduli of viscoelastic laws, rigid
// tetrahedra and held dofs left out): the largest Ritz value plus its residual bound, as for the
// triangles (time_step.cpp).
TetStableStep tetStableTimeStep(const TetModel& model);

// Small-strain stiffness V0 B^T C B of one tetrahedron, row-major 12 x 12 over the dofs
// (node a, component k) -> 3 a + k; inv_ref and volume as in TetState.
std::array<double, 144> tetStiffness(const double inv_ref[9], double volume, double lambda,
                                     double mu);

// The free-element bound: by the element eigenvalue theorem an upper bound of the mesh's
// omega_max^2, and the bound a fragment's nodes need once facets open. Linear: the largest
// omega^2 of a free tetrahedron on its own lumped masses (rho V0 / 4 per node). Smoothed: the
// largest omega^2 of a free smoothing domain on its share of the masses (1/parts of its members'
// node masses); a lone tetrahedron's domains are all its own, so a fragment of one tetrahedron
// gives the Linear value (docs/theory.md "3D element").
double freeTetOmegaSquared(const TetModel& model);
// The largest omega^2 of the listed tetrahedra each free on its own (the Linear value: a
// tetrahedron the cracks have cut out of its domains is a linear one): what on-demand fracture
// adds to the elements' bound where tetrahedra may crack loose (docs/theory.md "3D fracture").
double freeLoneTetOmegaSquared(const TetModel& model, std::span<const std::int32_t> tets);

// What scaleLoneTetMasses did: how many tetrahedra it gave mass, how much (kg, of the model as
// meshed), out of how much the listed ones had, and the largest factor on a density.
struct TetMassScaling {
  std::size_t scaled = 0;
  double added_mass = 0.0;   // kg
  double listed_mass = 0.0;  // kg, the listed tetrahedra's own, before
  double largest_factor = 1.0;
  std::int64_t most_scaled = -1;  // the tetrahedron of the largest factor, -1: none
};
// Selective mass scaling (solver.mass_scaling, docs/theory.md "Mass scaling"): each listed
// tetrahedron whose lone omega^2 (freeLoneTetOmegaSquared's), or its entry of other_omega_squared
// (aligned with `tets`, empty: none; e.g. its contact's free-pair term), is above omega_target^2
// gets the density factor that puts the larger there (both are inversely proportional to its
// mass), on top of any it had; the node masses are lumped again. The others, and every
// stiffness, are unchanged.
TetMassScaling scaleTetMasses(TetModel& model, std::span<const std::int32_t> tets,
                              double omega_target, std::span<const double> other_omega_squared);

// omega_max of M^-1 K at the reference configuration by plain power iteration, K u from central
// differences of computeTetForces (the kernel itself, not the matrices above): 2 / omega_max is
// the exact limit, approached from above as the iteration converges.
double tetMaxFrequencyByPowerIteration(const TetModel& model, int iterations = 200);

// The step with contact, as 2D's stableTimeStep (docs/theory.md "Stable time step"): the contact
// stiffness acts on the elements' nodes, so by Weyl's inequality omega^2 <= omega_el^2 +
// omega_c^2, omega_c the largest contactOmega3 (forces3d.hpp, K = 4) of the tetrahedra that may
// touch at their penalty, on their reference shape; dt = 2 / sqrt(omega_el^2 + omega_c^2).
struct TetContactStep {
  double dt = 0.0;                    // s, before any safety factor
  double elastic_dt = 0.0;            // s, 2 / omega_el
  double contact_dt = 0.0;            // s, 2 / omega_c; inf without contact
  bool contact_controls = false;      // omega_c > omega_el
  std::int64_t controlling_tet = -1;  // the tetrahedron of omega_c
};
// elastic_omega: tetStableTimeStep(model).omega_max; tets: those that may touch (the contact
// search's); penalty: Pa per tetrahedron of the model.
TetContactStep tetStableTimeStepWithContact(const TetModel& model, double elastic_omega,
                                            std::span<const std::int32_t> tets,
                                            std::span<const double> penalty);
// The automatic contact penalty factor, as 2D's: the largest factor up to
// kLargestAutomaticContactPenaltyFactor (1) whose contact bound is no shorter than the elements'
// own limit, alpha = min(1, (omega_el / omega_c(1))^2), omega_c(1) the bound at the penalties
// unit_penalty (Pa per tetrahedron: its law's stiffness E); the step with it is then 1/sqrt(2)
// of the elements' own (or longer).
double tetAutomaticContactPenaltyFactor(const TetModel& model, double elastic_omega,
                                        std::span<const std::int32_t> tets,
                                        std::span<const double> unit_penalty);

// What the meshed-body contact bound needs beyond the tetrahedra and their penalties.
struct TetContactBoundOptions {
  // The tetrahedra whose facets may open (both sides of each; empty without fracture).
  std::span<const std::int32_t> may_crack;
  // Per tetrahedron of the model, its contact group (couples form across groups, and within a
  // group only between crack faces); empty: every tetrahedron may touch every other.
  std::span<const std::int32_t> contact_group;
  // The stick spring's p_t / p where friction acts (TetContactSettings), 0 without friction.
  double tangential_ratio = 0.0;
};

// The meshed-body contact bound (docs/theory.md "Stable time step"), omega_c^2 on the model's own
// lumped masses rather than one tetrahedron's share. Linearised about a pressed state, the normal
// energy of the couples is at most int k (Delta u . n)^2 dA over the contact surface, Delta u the
// two sides' relative displacement (each side's linear interpolation: the contactor's face shape
// functions, the target's barycentric coordinates) and k = 4 p (1 / h_A + 1 / h_B) both ways
// (|grad phi| = 4 / altitude onto the face pressed through). The targets of one body do not
// overlap, so the pieces of a face inside its several targets add up to the face at most, whatever
// the number of couples. With (a - b)^2 <= 2 a^2 + 2 b^2 and (sum N_i u_i)^2 <= sum N_i u_i^2 the
// energy is at most sum_i u_i^T (2 S_i) u_i, S_i = sum over node i's surface faces f of
// k_f A_f / 3 n_f n_f^T (plus ratio x (I - n_f n_f^T) for the friction's stick spring), so by
// Rayleigh omega_c^2 <= max_i 2 lambda_max(P_i S_i P_i) / m_i, P_i removing node i's held dofs and
// m_i its lumped mass (nodes.mass). h_A is the altitude of the face's tetrahedron onto it, h_B
// the smallest such altitude of a surface face that may press on it (other groups; its own group
// where that may crack), p the smaller of its tetrahedron's penalty and the largest that may
// press on it. Surface faces: faces of `tets` no other tetrahedron shares, less those lying on a
// plane their 3 nodes are held normal to (symmetry planes: nothing lies beyond them). The nodes of
// the tetrahedra that may crack can lose mass as fracture duplicates them (down to a lone
// tetrahedron's rho V0 / 4): they get no row; every tetrahedron with one of them keeps the
// free-pair bound instead, contactOmega3^2 (1 + h / h_min) / 2 (h its smallest altitude, h_min
// the smallest of `tets`: contactOmega3^2 itself at h = h_min), and the rows of its other nodes,
// which keep their mass, take its faces too. Rigid tetrahedra give no bound of their own: a rigid
// body's group has R = 0, and a face it presses its own side's term only, the relative mode with
// the body's whole mass (docs/theory.md "Rigid impactor in 3D"). Returns
// omega_c^2 (rad^2/s^2) and the tetrahedron of the largest term in `which` (for a node's row, a
// tetrahedron of its faces). free_pair, when given: per listed tetrahedron, its own free-pair
// term (omega^2 of one side; 0 for one that may not crack), what mass scaling weighs.
double tetMeshContactOmegaSquared(const TetModel& model, std::span<const std::int32_t> tets,
                                  std::span<const double> penalty,
                                  const TetContactBoundOptions& options,
                                  std::int64_t* which = nullptr,
                                  std::vector<double>* free_pair = nullptr);
// The step and the automatic factor with the meshed-body bound (tetMeshContactOmegaSquared). The
// four-argument forms above keep the free-pair bound for every tetrahedron.
TetContactStep tetStableTimeStepWithContact(const TetModel& model, double elastic_omega,
                                            std::span<const std::int32_t> tets,
                                            std::span<const double> penalty,
                                            const TetContactBoundOptions& options);
double tetAutomaticContactPenaltyFactor(const TetModel& model, double elastic_omega,
                                        std::span<const std::int32_t> tets,
                                        std::span<const double> unit_penalty,
                                        const TetContactBoundOptions& options);

}  // namespace fdem::solver
