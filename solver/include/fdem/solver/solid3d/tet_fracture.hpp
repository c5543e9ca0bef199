// On-demand fracture of the tetrahedra (docs/theory.md "3D fracture"): the facets whose traction
// reached the strength open into 6-node facet joints (fracture/facet_joints3d.hpp), the mesh's
// nodes are duplicated where the cracks separate it (the union-find rule of fracture/facets.hpp),
// and the smoothing domains stop reaching across open facets.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "fdem/solver/energy.hpp"
#include "fdem/solver/fracture/facet_joints3d.hpp"
#include "fdem/solver/fracture/facets.hpp"
#include "fdem/solver/fracture/joints.hpp"
#include "fdem/solver/parallel.hpp"
#include "fdem/solver/solid3d/tet_model.hpp"

namespace fdem::solver {

// What may crack: the mesh's interior facets (buildFacets<TetrahedronTraits> of the model's
// tetrahedra as built, before any crack), per facet the on-demand joint material it opens into
// (-1: it never opens) and its Weibull factor on the strengths, and the friction of broken faces.
struct TetFractureSettings {
  FacetTopology facets;
  std::vector<JointMaterial> materials;      // JointMaterial::on_demand
  std::vector<std::int32_t> facet_material;  // [n_facets]
  std::vector<double> facet_strength;        // [n_facets], 1 without Weibull scatter
  double friction = 0.0;                     // Coulomb coefficient between broken faces
};

class TetFracture {
 public:
  TetFracture() = default;  // disabled: nothing cracks
  // Checks the settings against the model (std::invalid_argument): facets of its tetrahedra,
  // one material and strength per facet, material indices in range, on-demand materials.
  TetFracture(const TetModel& model, TetFractureSettings settings);
  TetFracture(TetFracture&&) noexcept;
  TetFracture& operator=(TetFracture&&) noexcept;
  ~TetFracture();

  bool enabled() const { return splitter_ != nullptr; }

  // Opens every facet whose traction (from the tetrahedra's Cauchy stresses, the mean of its two
  // sides) reached its strength: duplicates the nodes the cut separates (appended to the model's
  // node arrays: position, velocity, held dofs copied, masses re-lumped, incidence updated),
  // appends each joint in its activation state (the ledger books its energy), rebuilds the
  // smoothing domains without the open facets (the stored energy's change at fixed positions is
  // booked as activation: docs/theory.md "3D fracture") and returns true when nodes were added
  // (newNodeSources() says what they copy). dt is the step, stable_dt the limit it was chosen
  // under (0: unknown), which set the joints' slope as in 2D.
  bool activate(TetModel& model, double dt, double stable_dt, EnergyLedger& ledger,
                PhaseTimers* timers);
  // The nodes the last activate() added copy these, in order.
  std::span<const std::int32_t> newNodeSources() const { return new_node_source_; }

  // The joints' forces at the model's positions, added to node_force ([3 n]); their work over the
  // step from x_prev and their energies in the ledger. Returns true when a joint was released in
  // this pass (its two sides may now pair in contact).
  bool computeForces(const TetModel& model, double time, std::span<const double> x_prev,
                     std::span<double> node_force, EnergyLedger& ledger, PhaseTimers* timers);

  const TetJointState& joints() const { return joints_; }
  const TetFractureSettings& settings() const { return settings_; }
  std::size_t brokenJoints() const { return broken_joints_; }
  // Per node: the mesh vertex it copies.
  std::span<const std::int32_t> meshNode() const { return mesh_node_; }
  // Contact between a cracked body's pieces: per tetrahedron 1 where it may crack (a facet that
  // may open), and the partner slots (detection3d.hpp's released CSR, joined partners listed).
  std::span<const std::uint8_t> selfContact() const { return self_contact_; }
  std::span<const std::int32_t> partnerOffsets() const { return partner_offsets_; }
  std::span<const std::int32_t> partners() const { return partners_; }
  // The tetrahedra whose facets opened in the last activate(), ascending: crack faces that join
  // the contact search.
  std::span<const std::int32_t> crackedTets() const { return cracked_tets_; }
  // Per tetrahedron: the largest damage of its joints (1 once one broke), and the fragment
  // (connected over shared nodes and unbroken joints, numbered by lowest tetrahedron).
  void elementDamage(std::size_t tet_count, std::vector<double>& out) const;
  std::size_t fragments(const TetModel& model, std::vector<std::int32_t>& fragment) const;
  // Bytes held (capacities), for the memory-per-element figure.
  std::size_t memoryBytes() const;

 private:
  void openFacets(TetModel& model, double share, double dt, EnergyLedger& ledger,
                  PhaseTimers* timers);

  TetFractureSettings settings_;
  std::unique_ptr<CrackSplitter<TetrahedronTraits>> splitter_;
  NodeIncidence vertex_fans_;  // the mesh's, before any crack (what the splitter reads)
  std::vector<std::int32_t> mesh_node_;
  std::vector<double> element_mass_;       // kg, rho V0 [n_tets]
  std::vector<std::int32_t> facet_joint_;  // [n_facets], -1 until it opens
  std::vector<std::uint8_t> open_faces_;   // [4 n_tets], for the smoothing's rebuild
  TetJointState joints_;
  NodeIncidence joint_incidence_;
  std::vector<std::uint8_t> self_contact_;
  std::vector<std::int32_t> partner_offsets_, partners_;
  std::size_t broken_joints_ = 0;
  // Pa^2, per tetrahedron: the square of the least traction that opens one of its facets (min of
  // min(f_t, c) x factor), less a margin; infinite where none may open.
  std::vector<double> least_squared_;
  // Scratch of activate().
  std::vector<std::vector<std::int32_t>> block_facets_;
  std::vector<std::vector<double>> block_tractions_;
  std::vector<std::int32_t> activated_;
  std::vector<double> tractions_;  // t_n, t_s1, t_s2 per activated facet, in its frame
  std::vector<std::int32_t> new_node_source_, touched_, moved_incidence_, cracked_tets_;
  std::vector<std::uint8_t> stressed_;
  std::vector<std::int32_t> opened_sides_, split_domains_, changed_domains_;  // the split
  TetSmoothingSplitScratch split_scratch_;
};

}  // namespace fdem::solver
