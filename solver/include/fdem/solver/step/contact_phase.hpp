// The contact phases of a step: detection when the buffer is used up, the couples' forces and
// their work, and their assembly onto the nodes, with the record of the impactor's contact.
#pragma once

#include <cstdint>
#include <span>
#include <unordered_set>
#include <vector>

#include "fdem/solver/contact/detection.hpp"
#include "fdem/solver/contact/forces.hpp"
#include "fdem/solver/energy.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/output.hpp"
#include "fdem/solver/parallel.hpp"
#include "fdem/solver/state.hpp"

namespace fdem::solver {

struct ContactPhaseParams {
  double buffer = 0.0;  // m, the detection buffer
  double dt = 0.0;      // s
  double tangential_penalty_ratio = 1.0;
  // The contact half-width is measured about x = 0 in a half model, else about the impactor's
  // centre of mass.
  bool about_axis = false;
};

class ContactPhase {
 public:
  explicit ContactPhase(const SolverModel& model);

  // Detects the couples again when the motion since the last detection used up the buffer, or
  // when `force` (the first step, pre-inserted joints released).
  void detectIfNeeded(const SolverModel& model, const ContactPhaseParams& p, bool force,
                      PhaseTimers* timers);
  // On demand, called every step before computeForces with what this step's fracture changed:
  // mesh neighbours that may now pair (a crack split a vertex they share, one of them joined the
  // search, their joint was released) are paired at once, unless they overlap; those are held out
  // of contact and paired the step they come apart, whenever the next detection comes.
  // New crack faces (elements that joined the search) are paired with what is near them at once.
  void pairNeighbours(const SolverModel& model, const ContactPhaseParams& p,
                      std::span<const std::int32_t> split_vertices,
                      std::span<const std::int32_t> joined_search,
                      std::span<const std::int32_t> released_pairs,
                      std::span<const std::uint8_t> in_search, PhaseTimers* timers);
  // Adds the work of the couples' forces of the last pass over the step from x_prev to x (half of
  // the trapezoid: called with the old forces, then with the new).
  void bookWork(const SolverModel& model, std::span<const double> x_prev, EnergyLedger& ledger);
  // The couples' forces at x, their work (second half of the trapezoid), and their sum per node.
  void computeForces(const SolverModel& model, const ContactPhaseParams& p,
                     std::span<const double> x_prev, EnergyLedger& ledger, PhaseTimers* timers);
  // Adds this step's contact force on the impactor and the moments of its target's nodal forces
  // to the running sample.
  void accumulateImpact(const SolverModel& model, const ContactPhaseParams& p);
  // Buffer use since the last detection: twice the largest distance a node moved.
  void addMotion(double distance) {
    motion_since_detection_ += distance;
    total_motion_ += distance;
  }
  // Nodes were added and elements given some of them (crack faces split): the couples stay, and
  // the new nodes get contact slots.
  void nodesChanged(const SolverModel& model);

  // Per node: its slot in slotForces(), -1 without contact.
  std::span<const std::int32_t> slots() const { return contact_slot_; }
  // Contact force (normal + friction) of the last pass on each slot's node, x and y.
  std::span<const double> slotForces() const { return f_contact_; }
  // Contact force on each node at the last step, N/m, x and y.
  void nodalForces(std::size_t node_count, std::vector<double>& out) const;
  // The means of the impactor's contact since the last call; starts the next average.
  void takeImpactMeans(ImpactorSample& means);

  std::size_t couples() const { return couples_.size(); }
  std::int64_t detections() const { return detections_; }
  // Bytes held (capacities): the couple lists (couples, histories, forces, current and next),
  // the detector's work arrays, and the rest (slots, neighbours, the impactor's sums).
  struct Memory {
    std::size_t couples = 0, detection = 0, rest = 0;
  };
  Memory memory() const;

  // What a later step reads (checkpoint.hpp): the couples and their history, the last pass's
  // acting forces (the next step books their work) and slot forces (samples and frames read
  // them), the slots, the impactor's running window, the buffer used since the last detection
  // and the detector's grid (detectAround reads it until the next detection), and on demand the
  // neighbour pairs seen, held out, and joined since. impactor_element_ and impactor_mass_ come
  // from the model's constants in the constructor; new_couples_, admitted_ and found_ are
  // scratch filled before each read.
  template <class Archive>
  void serializeState(Archive& ar) {
    ar.io(contact_slot_, contact_nodes_, f_contact_, f_on_target_, target_slots_, target_listed_,
          impact_window_, neighbours_seen_, pending_neighbours_, joined_since_detection_, detector_,
          couples_, history_, acting_, motion_since_detection_, total_motion_, detections_);
  }

 private:
  void assignSlots(const SolverModel& model);
  void scatterImpactContact(const SolverModel& model);

  // Contact forces (normal + friction) of the last pass on the nodes of the current couples only:
  // a slot per node (-1 without contact, rebuilt at each detection) and 2 values per slot. The
  // contact work is booked per couple, so no per-node history of these forces is kept.
  DetectionInput detectionInput(const SolverModel& model, double buffer) const;
  // Neighbours i and j may pair from now on: paired, or held out while they overlap.
  // in_search: per element, 1 when it is in the contact search.
  void considerNeighbours(const SolverModel& model, const DetectionInput& in,
                          std::span<const std::uint8_t> in_search, std::int32_t i, std::int32_t j);
  // Adds admitted_'s couples not listed yet to the list (in order, with no history) and slots
  // for their nodes.
  void mergeAdmitted(const SolverModel& model);
  // A slot for the node, if it has none.
  void addSlot(const SolverModel& model, std::size_t node);
  std::vector<std::int32_t> contact_slot_;
  std::vector<std::int32_t> contact_nodes_;  // the node of each slot
  std::vector<double> f_contact_;

  // The impactor's contact, summed over the steps since the last sample: force, and the target
  // nodes' force magnitudes (moment 0) and their second moment about the impactor's centre.
  std::vector<std::uint8_t> impactor_element_;  // 1 for the impactor's elements
  std::vector<double> f_on_target_;             // per contact slot, from impactor couples
  std::vector<std::int32_t> target_slots_;      // the slots f_on_target_ holds a force in
  std::vector<std::uint8_t> target_listed_;     // per slot, 1 when in target_slots_
  double impactor_mass_ = 0.0;
  struct ImpactWindow {
    std::int64_t steps = 0;
    double force[2] = {0, 0};
    double moment0 = 0, moment2 = 0;
  } impact_window_;

  // On demand: the neighbour couples seen to become possible (each is considered once), and those
  // held out while they overlap (sorted; the detector's couples leave them out).
  std::unordered_set<std::uint64_t> neighbours_seen_;
  std::vector<Couple> pending_neighbours_;
  std::vector<Couple> admitted_, found_;              // scratch of pairNeighbours
  std::vector<std::int32_t> joined_since_detection_;  // elements that joined the search since

  NbsDetector detector_;
  std::vector<Couple> couples_, new_couples_;
  std::vector<CoupleHistory> history_;
  ActingCouples acting_;  // of the last force pass
  double motion_since_detection_ = 0.0;
  double total_motion_ = 0.0;  // m, the same since the start
  std::int64_t detections_ = 0;
};

}  // namespace fdem::solver
