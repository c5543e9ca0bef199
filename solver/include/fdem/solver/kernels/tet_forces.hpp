// Internal forces of 4-node tetrahedra at finite strain (the 3D form of the triangles' kernel,
// element_forces.hpp): stress from each element's deformation and rate, nodal forces
// f_a = 1/3 sigma A_a n_a (A_a n_a the outward area vector of the face opposite node a, current
// configuration), and the per-node gather that makes the sum independent of the thread count.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "fdem/solver/kernels/element_forces.hpp"
#include "fdem/solver/kernels/materials3d.hpp"
#include "fdem/solver/parallel.hpp"
#include "fdem/solver/state.hpp"

namespace fdem::solver {

// Constant-strain tetrahedra, positively oriented in the reference configuration
// ((X1-X0) x (X2-X0)) . (X3-X0) > 0. Vectors of nodes are x[3 * i + k].
struct TetState {
  static constexpr int kNodes = 4;
  std::vector<std::int32_t> nodes;     // [4 * n]
  std::vector<std::int32_t> material;  // index into the material table [n]
  std::vector<std::int32_t> body;      // [n]
  std::vector<std::int32_t> ply;       // [n], -1 outside the laminate
  std::vector<double> inv_ref;         // 1/m, inverse of F0 = [X1-X0, X2-X0, X3-X0] (columns),
                                       // row-major [9 * n]
  std::vector<double> volume0;         // m^3, reference volume [n]
  std::vector<double> stress;          // Pa, Cauchy stress xx, yy, zz, xy, yz, zx at t [6 * n]
  std::vector<double> strain_energy;   // J, hyperelastic energy stored at t [n]
  std::vector<double> nodal_force;     // N, force on each of the 4 nodes, x, y, z [12 * n]
  // Viscoelastic history as in ElementState: `history_stride` values per slot, a slot only for
  // elements whose law keeps one (-1 otherwise).
  int history_stride = 0;
  std::vector<double> history;             // [history_stride * slots]
  std::vector<std::int32_t> history_slot;  // [n]

  std::size_t count() const { return volume0.size(); }
  // Every field (checkpoint.hpp), as ElementState::serializeState.
  template <class Archive>
  void serializeState(Archive& ar) {
    ar.io(nodes, material, body, ply, inv_ref, volume0, stress, strain_energy, nodal_force,
          history_stride, history, history_slot);
  }
  // The history of element e (history_stride values; empty when it has none).
  std::span<const double> historyOf(std::size_t e) const {
    if (history_slot[e] < 0) return {};
    const auto stride = static_cast<std::size_t>(history_stride);
    return {history.data() + stride * static_cast<std::size_t>(history_slot[e]), stride};
  }
  // Sizes every per-element array for n elements (nodes and material left as they are, which the
  // caller fills) with zero stress, energy and force and no history; body and ply keep the values
  // they have, new entries 0 and -1.
  void resize(std::size_t n);
  // A zero history of `stride` values for each element e with keeps(e), none for the others.
  template <class Keeps>
  void assignHistory(int stride, Keeps&& keeps) {
    history_stride = stride;
    history_slot.assign(count(), -1);
    std::int32_t slots = 0;
    for (std::size_t e = 0; e < count(); ++e)
      if (stride > 0 && keeps(e)) history_slot[e] = slots++;
    history.assign(static_cast<std::size_t>(stride) * static_cast<std::size_t>(slots), 0.0);
  }
};

struct TetForceParams {
  std::span<const MaterialLaw> materials;  // lambda is the 3D Lame constant
  double dt = 0.0;                         // s, for the viscoelastic update
  // Positions at the last step: when given, the pass books the work of the element forces over
  // the step from there to x (the trapezoid of the forces before and after it); empty: no work.
  std::span<const double> x_prev = {};
};

// Stress, strain energy and nodal forces of every tetrahedron at positions x and velocities v
// (x[3 i + k]); rigid elements get zero force. Reports the lowest-index element with J <= 0 or a
// non-finite stress (ElementForceReport::first_inverted), and the work when x_prev is given.
ElementForceReport computeTetForces(const TetForceParams& p, std::span<const double> x,
                                    std::span<const double> v, TetState& tets,
                                    PhaseTimers* timers = nullptr);

// node_force[3 i + k] = sum of the tetrahedra's nodal forces at node i in incidence order
// (entries 4 x element + local node: buildNodeIncidence(n, tets.nodes, 4)); overwrites it.
void gatherTetForces(const NodeIncidence& incidence, std::span<const double> tet_nodal_force,
                     std::span<double> node_force, PhaseTimers* timers = nullptr);

// Reference data of a tetrahedron (inverse of F0, volume); false if it is degenerate or
// negatively oriented.
bool tetReferenceGeometry(const double* x0, const double* x1, const double* x2, const double* x3,
                          double inv_ref[9], double& volume);

// Lumped nodal masses: each node gets a quarter of rho V0 of every tetrahedron around it
// (mass[i] += ...; the caller zeroes it). Rigid bodies lump the same way.
void lumpTetMasses(const TetState& tets, std::span<const MaterialLaw> materials,
                   std::span<double> mass);

}  // namespace fdem::solver
