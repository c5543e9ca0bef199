// Internal forces of 4-node tetrahedra at finite strain (the 3D form of the triangles' kernel,
// element_forces.hpp), linear or strain-smoothed (tet_smoothing.hpp, docs/theory.md "3D element"),
// and the per-node gather that makes the sum independent of the thread count.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "fdem/solver/kernels/element_forces.hpp"
#include "fdem/solver/kernels/materials3d.hpp"
#include "fdem/solver/kernels/tet_smoothing.hpp"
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
  // The factor on the law's density of each element that solver.mass_scaling gave mass ([n]), or
  // empty: none (docs/theory.md "Mass scaling"). Its node masses, its step bounds and the
  // fracture's re-lumping all take density x factor; frames and reports keep the law's density.
  std::vector<double> mass_scale;
  std::vector<double> stress;         // Pa, Cauchy stress xx, yy, zz, xy, yz, zx at t [6 * n]
                                      // (smoothed: sym(Pbar F^T) / J, the stress its forces
                                      // correspond to, plus its own damping)
  std::vector<double> strain_energy;  // J, hyperelastic energy stored at t [n] (smoothed: its
                                      // parts' shares V_e / parts W(F_d), which sum to the total)
  std::vector<double> nodal_force;    // N, force on each of the 4 nodes, x, y, z [12 * n]
  // Viscoelastic history of the Linear formulation as in ElementState: `history_stride` values per
  // slot, a slot only for elements whose law keeps one (-1 otherwise). Smoothed formulations keep
  // theirs per domain, in `smoothing`, and none here.
  int history_stride = 0;
  std::vector<double> history;             // [history_stride * slots]
  std::vector<std::int32_t> history_slot;  // [n]
  // The formulation's domains (no parts: Linear), set by setTetFormulation.
  TetSmoothing smoothing;

  std::size_t count() const { return volume0.size(); }
  TetFormulation formulation() const { return smoothing.formulation; }
  // The density element e is stepped with: its law's, times its mass scale if it has one.
  double densityOf(std::size_t e, std::span<const MaterialLaw> laws) const {
    const double rho = laws[static_cast<std::size_t>(material[e])].density;
    return mass_scale.empty() ? rho : rho * mass_scale[e];
  }
  // Every field (checkpoint.hpp), as ElementState::serializeState.
  template <class Archive>
  void serializeState(Archive& ar) {
    ar.io(nodes, material, body, ply, inv_ref, volume0, mass_scale, stress, strain_energy,
          nodal_force, history_stride, history, history_slot, smoothing);
  }
  // The history of element e (history_stride values; empty when it has none).
  std::span<const double> historyOf(std::size_t e) const {
    if (history_slot[e] < 0) return {};
    const auto stride = static_cast<std::size_t>(history_stride);
    return {history.data() + stride * static_cast<std::size_t>(history_slot[e]), stride};
  }
  // Sizes every per-element array for n elements (nodes and material left as they are, which the
  // caller fills) with zero stress, energy and force, no history and the Linear formulation; body
  // and ply keep the values they have, new entries 0 and -1.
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
// (x[3 i + k]); rigid elements get zero force. Linear: f_a = 1/3 sigma A_a n_a (A_a n_a the
// outward area vector of the facet opposite node a, current configuration). Smoothed: the exact
// gradient of sum_d V_d W(F_d), f_a = -V_e Pbar_e grad_X N_a with Pbar_e the mean of the first
// Piola stresses of e's domains, plus e's own damping eta sym(L_e) (docs/theory.md "3D element").
// Reports the lowest-index element with J <= 0 or a non-finite stress, or failing that the lowest
// member of the lowest domain with det F_d <= 0 or a non-finite stress
// (ElementForceReport::first_inverted; elements on a failed domain get zero output), and the work
// when x_prev is given.
ElementForceReport computeTetForces(const TetForceParams& p, std::span<const double> x,
                                    std::span<const double> v, TetState& tets,
                                    PhaseTimers* timers = nullptr);

// node_force[3 i + k] = sum of the tetrahedra's nodal forces at node i in incidence order
// (entries 4 x element + local node: buildNodeIncidence(n, tets.nodes, 4)); overwrites it.
void gatherTetForces(const NodeIncidence& incidence, std::span<const double> tet_nodal_force,
                     std::span<double> node_force, PhaseTimers* timers = nullptr);

// Sets the formulation of the tetrahedra (nodes, material, body and volume0 filled) and what it
// needs: the smoothing domains (buildTetSmoothing, with open_faces), a history slot per
// viscoelastic domain, or for Linear a history slot per viscoelastic tetrahedron; the strides are
// those of the widest Prony law in `laws`. Rebuilding the same smoothed formulation on the same
// tetrahedra (after facets open) keeps the history: a new domain lies within an old one and takes
// its history. Anything else starts from zero history. Opening facets changes the stored energy
// at the same positions (a split domain's parts no longer share one F_d): a caller that keeps an
// energy ledger books tetStrainEnergy after the rebuild minus before.
void setTetFormulation(TetState& tets, TetFormulation formulation,
                       std::span<const MaterialLaw> laws,
                       std::span<const std::uint8_t> open_faces = {});

// The energy stored in the tetrahedra at positions x (what the kernel books as strain energy:
// sum_e V_e W(F_e), or sum_d V_d W(F_d) smoothed; the relaxed law for viscoelastic ones), without
// a force pass, which would advance the viscoelastic history by a step that is not taken.
double tetStrainEnergy(const TetState& tets, std::span<const MaterialLaw> materials,
                       std::span<const double> x);

// The energy stored in the listed smoothing domains at positions x (sum V_d W(F_d), the relaxed
// law for viscoelastic ones, as tetStrainEnergy): what a split of those domains changes.
double tetDomainsEnergy(const TetState& tets, std::span<const MaterialLaw> materials,
                        std::span<const double> x, std::span<const std::int32_t> domains);

// Reference data of a tetrahedron (inverse of F0, volume); false if it is degenerate or
// negatively oriented.
bool tetReferenceGeometry(const double* x0, const double* x1, const double* x2, const double* x3,
                          double inv_ref[9], double& volume);

// Lumped nodal masses: each node gets a quarter of rho V0 of every tetrahedron around it
// (mass[i] += ...; the caller zeroes it). Rigid bodies lump the same way.
void lumpTetMasses(const TetState& tets, std::span<const MaterialLaw> materials,
                   std::span<double> mass);

}  // namespace fdem::solver
