// The fracture phase of a step: on demand, the facets whose traction reached the strength open
// into joints (nodes duplicated where the cracks cut the mesh); then the joints' forces
// (fracture/joints.cpp) and their energies in the ledger, and the release of broken joints whose
// faces parted to general contact.
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "fdem/solver/energy.hpp"
#include "fdem/solver/fracture/facets.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/parallel.hpp"

namespace fdem::solver {

class FracturePhase {
 public:
  explicit FracturePhase(const SolverModel& model);
  ~FracturePhase();
  FracturePhase(FracturePhase&&) noexcept;

  // On demand: opens every facet whose traction (from the element stresses at t, PHYSICS.md
  // section 4b) reached its strength, duplicates the nodes its cut separates (appended to the
  // model's node arrays, masses re-lumped), and appends its joint in the activation state, whose
  // energy the ledger books. Returns true when nodes were added (newNodeSources() says what they
  // copy).
  // dt is the step, stable_dt the limit it was chosen under (0: unknown), which set the opened
  // joints' slope.
  bool activate(SolverModel& model, double dt, double stable_dt, EnergyLedger& ledger,
                PhaseTimers* timers);
  // The nodes the last activate() added copy these, in order.
  std::span<const std::int32_t> newNodeSources() const { return new_node_source_; }

  // Joint forces at the model's positions, their work over the step from x_prev, the joints'
  // stored, dissipated and friction energies. Returns true when a joint was released this pass
  // (its two elements may pair in contact: pre-inserted, detect again; on demand,
  // releasedPairs() lists them).
  bool computeJoints(SolverModel& model, double time, double dt, std::span<const double> x_prev,
                     EnergyLedger& ledger, PhaseTimers* timers);

  // What this step's fracture changed for contact between mesh neighbours (on demand; cleared by
  // activate()): the mesh vertices whose nodes it split, the elements that joined the contact
  // search, and the two elements of each joint it released.
  std::span<const std::int32_t> splitVertices() const { return split_vertices_; }
  std::span<const std::int32_t> joinedSearch() const { return joined_search_; }
  std::span<const std::int32_t> releasedPairs() const { return released_pairs_; }
  // Per element, 1 when it is in the contact search (on demand; empty otherwise).
  std::span<const std::uint8_t> inContactSearch() const { return in_contact_search_; }

  std::size_t brokenJoints() const { return broken_joints_; }
  // The facets' strengths (model.facet_strength) are read once; after changing them (a test's
  // notch) call this.
  void facetStrengthsChanged(const SolverModel& model);
  // Bytes held by the splitter and the activation scratch (capacities).
  std::size_t memoryBytes() const;

  // What a later step reads (checkpoint.hpp): the broken count, the facets cut so far and which
  // elements are in the contact search. least_strength_ is rebuilt from the model's
  // facet_strength after loading; stressed_, the activation's lists, the split's outputs and
  // the per-step lists for contact (split vertices, joined, released) are scratch that
  // activate() clears or fills before they are read.
  template <class Archive>
  void serializeState(Archive& ar, const SolverModel& model) {
    ar.check(splitter_ != nullptr, "on-demand fracture");
    ar.io(broken_joints_, in_contact_search_);
    if (splitter_) splitter_->serializeState(ar);
    if constexpr (Archive::kLoading)
      if (splitter_) facetStrengthsChanged(model);
  }

 private:
  // The joints it opens take the slope `share` (2/dt)^2 m / (L t) (docs/theory.md).
  void openFacets(SolverModel& model, double share, double dt, EnergyLedger& ledger);

  std::size_t broken_joints_ = 0;
  std::unique_ptr<CrackSplitter<TriangleTraits>> splitter_;  // on demand only
  // Scratch of activate(): per facet block the facets that activate and their tractions, then
  // all of them in facet order; what the split added.
  std::vector<std::vector<std::int32_t>> block_facets_;
  std::vector<std::vector<double>> block_tractions_;
  std::vector<std::int32_t> activated_;
  std::vector<double> tractions_;
  std::vector<std::int32_t> new_node_source_, touched_;
  std::vector<std::int32_t> moved_incidence_;    // scratch of updateNodeIncidence
  std::vector<std::uint8_t> in_contact_search_;  // per element, on demand
  // The least strength any facet needs a stress norm of to open (min over the facets of their
  // min(f_t, c)), and per element whether its own stress reaches it: a facet between two
  // elements that do not is left without reading their stresses (activate()).
  double least_strength_ = 0.0;
  std::vector<std::uint8_t> stressed_;
  std::vector<std::int32_t> split_vertices_, joined_search_, released_pairs_;
};

}  // namespace fdem::solver
