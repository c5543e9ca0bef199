// The 3D elastic model the tetrahedra's time loop advances: nodes, tetrahedra, their incidence and
// the material table, built from reference coordinates and connectivity; and the held dofs.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "fdem/solver/kernels/element_forces.hpp"
#include "fdem/solver/kernels/tet_forces.hpp"
#include "fdem/solver/state.hpp"

namespace fdem::solver {

struct TetModel {
  NodeState nodes;                  // dim = 3; x, v, f, fixed, fixed_velocity [3 * n]
  TetState tets;                    // reference geometry, stress, forces, history
  NodeIncidence incidence;          // buildNodeIncidence(n, tets.nodes, 4): entries 4 e + local
  std::vector<MaterialLaw> laws;    // the material table; lambda is the 3D Lame constant
  std::array<double, 3> gravity{};  // m/s^2, applied as m g at every node, default 0
  // The nodes of the one rigid body (ascending; empty: none), set by setRigidBody: they move as
  // one body (tet_rigid_body.hpp), their tetrahedra have rigid laws (no forces, no step bound).
  std::vector<std::int32_t> rigid_nodes;
};

// Builds the model: x0 [3 n] the nodes' reference coordinates, tet_nodes [4 m] each tetrahedron
// positively oriented ((X1-X0) x (X2-X0)) . (X3-X0) > 0, material [m] indices into laws; body and
// ply [m] optional (empty: body 0, ply -1). Nodes start at rest at x0, nothing held. Reference
// geometry, lumped masses (rho V0 / 4 per node), incidence, and the formulation's smoothing
// domains and history slots (setTetFormulation; edge-smoothed unless asked otherwise,
// docs/theory.md "3D element"). Throws std::invalid_argument on sizes that disagree, an index out
// of range, or a degenerate or negatively oriented tetrahedron (named by its index).
TetModel buildTetModel(std::span<const double> x0, std::span<const std::int32_t> tet_nodes,
                       std::span<const std::int32_t> material, std::vector<MaterialLaw> laws,
                       std::span<const std::int32_t> body = {},
                       std::span<const std::int32_t> ply = {},
                       TetFormulation formulation = TetFormulation::EdgeSmoothed);

// Makes the tetrahedra of `body` (tets.body) one rigid body: each gets a rigid copy of its law
// (density kept, so the masses stay; appended to laws, one per law the body used), the
// formulation's domains are set again, and rigid_nodes lists the body's nodes. Returns the law
// each appended one copies (for tables indexed like laws). Throws std::invalid_argument when the
// body has no tetrahedron, already is rigid, or shares a node with a tetrahedron of another body
// (whose forces the rigid body's step bounds do not cover).
std::vector<std::int32_t> setRigidBody(TetModel& model, std::int32_t body);

// Holds component `component` (0, 1, 2) of `node` at the prescribed velocity (m/s; 0: a support).
// The simulation sets the dof's velocity to it from t = 0 and books the reaction's work.
void holdDof(NodeState& nodes, std::size_t node, int component, double velocity = 0.0);
// Holds all three components of `node` at the velocity v.
void holdNode(NodeState& nodes, std::size_t node, const std::array<double, 3>& v = {});

// The nodes whose reference position satisfies where(x0) (x0 a pointer to its 3 coordinates), in
// ascending order.
template <class Where>
std::vector<std::int32_t> nodesWhere(const NodeState& nodes, Where&& where) {
  std::vector<std::int32_t> out;
  for (std::size_t i = 0; i < nodes.count(); ++i)
    if (where(&nodes.x0[3 * i])) out.push_back(static_cast<std::int32_t>(i));
  return out;
}

// A structured mesh of the box [0, size[0]] x [0, size[1]] x [0, size[2]] with cells[k] cells
// along axis k, each hexahedral cell cut into the 6 tetrahedra around its diagonal from the
// lowest to the highest corner (Kuhn's subdivision: every cell cut the same way, so the faces of
// neighbouring cells conform). Node (i, j, k) is i + (cells[0] + 1) (j + (cells[1] + 1) k).
// `jitter` moves each node by up to that fraction of the cell size along the axes on which it is
// not on the box's boundary (a reproducible hash of its index and `seed`), so the box keeps its
// faces. The worst draw leaves a tetrahedron 6 V = (1 - 6 jitter) hx hy hz, so jitter < 1/6 keeps
// every one positive whatever the seed; above it buildTetModel may reject the mesh. For tests and
// benchmarks.
struct TetMesh {
  std::vector<double> x0;          // m [3 n]
  std::vector<std::int32_t> tets;  // [4 m], positively oriented
};
TetMesh structuredBoxMesh(const std::array<int, 3>& cells, const std::array<double, 3>& size,
                          double jitter = 0.0, unsigned seed = 1);

// Small-strain isotropic material constants of the 3D elements: Lame lambda, mu (Pa) from E, nu,
// and the neo-Hookean law of density rho with them, undamped.
MaterialLaw neoHookeanLaw3(double young, double poisson, double density);

}  // namespace fdem::solver
