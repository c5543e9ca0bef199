// Strain smoothing of the tetrahedra (docs/theory.md "3D element"): the formulations, and the
// smoothing domains built from the facets so that none reaches across a material or an open facet.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace fdem::solver {

// How a tetrahedron's deformation gradient enters its stored energy. Linear: its own F (constant
// strain). The smoothed ones split each tetrahedron into equal parts, give each part to one
// domain, and evaluate the law once per domain at the volume-weighted mean of its members' F:
// EdgeSmoothed (the default, docs/theory.md "3D element"): one domain per edge, 6 parts;
// FaceSmoothed: one per facet, 4 parts; NodeSmoothed: one per node, 4 parts. The last two are kept
// for the comparison test_tet_plate measures.
enum class TetFormulation : std::uint8_t { Linear, EdgeSmoothed, FaceSmoothed, NodeSmoothed };

// Parts per tetrahedron: 0 (Linear), 6 (edges) or 4 (facets, nodes).
int tetSmoothingParts(TetFormulation formulation);
// "linear", "edge_smoothed", "face_smoothed", "node_smoothed".
const char* tetFormulationName(TetFormulation formulation);

// The smoothing domains of a mesh and the scratch of the force pass over them. A domain is the set
// of tetrahedra around one mesh entity (edge, facet or node) that are joined to each other through
// bonded facets containing that entity: a facet is bonded when its two tetrahedra have the same
// material and body and it is not open. A domain's members take 1/parts of their volume each:
// F_d = sum_e V_e F_e / sum_e V_e, its volume V_d = sum_e V_e / parts.
struct TetSmoothing {
  TetFormulation formulation = TetFormulation::Linear;
  int parts = 0;
  std::vector<std::int32_t> domain_of;  // [parts * n]: the domain of part k of tetrahedron e
  std::vector<std::int32_t> offsets;    // [d + 1] into members
  std::vector<std::int32_t> members;    // tetrahedra of each domain, ascending
  std::vector<double> volume;           // m^3, V_d [d]
  std::vector<std::int32_t> material;   // index into the material table [d] (that of its members)
  // Viscoelastic history per domain (the law is evaluated at F_d, so its history is the domain's),
  // `history_stride` values per slot, a slot only for viscoelastic domains (-1 otherwise).
  int history_stride = 0;
  std::vector<double> history;             // [history_stride * slots]
  std::vector<std::int32_t> history_slot;  // [d]
  // Scratch of the force pass, overwritten by every pass and sized here so that it allocates
  // nothing: V_e F_e of each tetrahedron and its flag (J <= 0 or not finite), and each domain's
  // values in one record (what the element pass reads of it together) and its flag.
  static constexpr int kValues = 10;      // first Piola stress (Pa, 9, row-major), energy
                                          // density (J/m^3)
  std::vector<double> weighted_gradient;  // m^3, V_e F_e [9 n], row-major
  std::vector<std::uint8_t> tet_bad;      // [n]
  std::vector<double> values;             // [kValues d]
  std::vector<std::uint8_t> domain_bad;   // [d]

  std::size_t count() const { return volume.size(); }
  template <class Archive>
  void serializeState(Archive& ar) {
    ar.io(formulation, parts, domain_of, offsets, members, volume, material, history_stride,
          history, history_slot, weighted_gradient, tet_bad, values, domain_bad);
  }
};

// The domains of `formulation` (empty for Linear) over the tetrahedra `nodes` [4 n] with their
// material, body and reference volume [n]. open_faces [4 n] (empty: none) marks the facets that
// no longer bond, facet k of a tetrahedron being the one opposite its node k. Domains are numbered
// in the order of their first part (tetrahedron-major), members ascending: the same numbering for
// the same mesh. No history (see setTetFormulation). Throws std::invalid_argument on sizes that
// disagree or a facet shared by more than two tetrahedra.
TetSmoothing buildTetSmoothing(TetFormulation formulation, std::span<const std::int32_t> nodes,
                               std::span<const std::int32_t> material,
                               std::span<const std::int32_t> body, std::span<const double> volume0,
                               std::span<const std::uint8_t> open_faces = {});

// Splits, in place, the domains that just-opened facets cut through, as buildTetSmoothing would
// have them apart, without rebuilding the others (on-demand fracture opens a few facets at a
// time: docs/theory.md "3D fracture"). opened_sides lists the newly opened sides (4 e + k, both
// sides of each facet), open_faces [4 n] marks every open one; nodes are the current corners (an
// intact facet keeps one node per vertex on both sides). Within each domain with a part on an
// opened facet its members are joined again over the facets still bonded; the group of its first
// member keeps the domain's number, each further group becomes a new domain at the end with the
// domain's material and a copy of its viscoelastic history. `changed` gets the affected domains
// and the new ones (the caller books their energy's change). The CSR is rebuilt from domain_of.
// `scratch` is the caller's, kept between calls so that a run's opening steps allocate only as
// the largest split grows it.
struct TetSmoothingSplitScratch {
  std::vector<std::int32_t> affected, parent, root_domain, fill;
};
void splitTetSmoothing(TetSmoothing& s, std::span<const std::int32_t> nodes,
                       std::span<const double> volume0, std::span<const std::uint8_t> open_faces,
                       std::span<const std::int32_t> opened_sides,
                       std::vector<std::int32_t>& changed, TetSmoothingSplitScratch& scratch);

}  // namespace fdem::solver
