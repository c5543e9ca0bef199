// Contact in the tetrahedra's step (issue 16): NBS detection on demand (contact/detection3d.hpp),
// the couples' potential forces (contact/forces3d.hpp), their work booked by the trapezoid over
// the step and their sum on per-node slots in couple order, as the 2D step's contact phase
// (step/contact_phase.cpp, docs/theory.md "Contact").
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "fdem/solver/contact/detection3d.hpp"
#include "fdem/solver/contact/forces3d.hpp"
#include "fdem/solver/energy.hpp"
#include "fdem/solver/parallel.hpp"
#include "fdem/solver/solid3d/tet_model.hpp"

namespace fdem::solver {

// What contact acts between: every array indexed by tetrahedron or node of the model it goes with.
struct TetContactSettings {
  std::vector<std::int32_t> active;         // tetrahedra in the search (surface), ascending
  std::vector<std::int32_t> contact_group;  // per tetrahedron: couples only across groups
  std::vector<double> penalty;              // Pa, per tetrahedron (a couple uses the smaller)
  double friction = 0.0;                    // Coulomb coefficient mu
  double tangential_penalty_ratio = 1.0;    // p_t = ratio x p
  // m, the NBS buffer b; 0: a tenth of the smallest active tetrahedron's size cbrt(6 V0) (the
  // edge of the cube Kuhn's 6 tetrahedra fill), as 2D takes a tenth of sqrt(A0).
  double buffer = 0.0;
  std::vector<std::int32_t> impactor_nodes;  // ascending; their summed contact force is reported
};

// The default buffer of TetContactSettings for these active tetrahedra: 0.1 cbrt(6 V0_min).
double defaultTetContactBuffer(const TetState& tets, std::span<const std::int32_t> active);

class TetContact {
 public:
  TetContact() = default;  // inactive: no couples, no slots
  // Checks the settings' sizes against the model (std::invalid_argument); fills the buffer.
  TetContact(const TetModel& model, TetContactSettings settings);

  bool enabled() const { return enabled_; }
  // Enabled with tetrahedra to search and a buffer: what the buffer's use is checked against.
  bool searching() const { return enabled_ && !settings_.active.empty() && settings_.buffer > 0.0; }
  double buffer() const { return settings_.buffer; }
  // Adds the work of the last pass's forces over the step from x_prev to x: half of the trapezoid
  // (called with the old forces before a detection changes the couples, then with the new ones).
  void bookWork(std::span<const std::int32_t> tet_nodes, std::span<const double> x,
                std::span<const double> x_prev, EnergyLedger& ledger) const;
  // Detects when the buffer is used up since the last detection (or `force`, or the search set or
  // partners changed): the couples, their history carried over, the node slots.
  void detectIfNeeded(const TetModel& model, bool force, PhaseTimers* timers);
  // The couples' forces at the model's x, their work's second half, and their sum per slot.
  void computeForces(const TetModel& model, double dt, std::span<const double> x_prev,
                     EnergyLedger& ledger, PhaseTimers* timers);
  // Contact between the pieces of a cracking body (solid3d/tet_fracture.hpp): which tetrahedra
  // self-contact and the partner slots of its joints (detection3d.hpp's released CSR with joined
  // partners listed). The spans are the caller's and must outlive the contact.
  void setCrackContact(std::span<const std::uint8_t> self_contact,
                       std::span<const std::int32_t> partner_offsets,
                       std::span<const std::int32_t> partners);
  // Adds tetrahedra (ascending; crack faces) to the search; the next detectIfNeeded pairs them
  // with the last detection's (NbsDetector3::detectAround) unless it detects anew.
  void addActive(std::span<const std::int32_t> tets);
  // The partners changed (a joint was released): the next detectIfNeeded detects.
  void partnersChanged() { detect_next_ = enabled_; }
  // The model's nodes were duplicated (or its tetrahedra renumbered their corners): the node
  // slots follow.
  void nodesChanged(const TetModel& model);
  // Buffer use: twice the largest distance a node moved in the step.
  void addMotion(double distance) {
    motion_since_detection_ += distance;
    total_motion_ += distance;
  }
  double motionSinceDetection() const { return motion_since_detection_; }

  // Per node: its slot in slotForces(), -1 without a couple.
  std::span<const std::int32_t> slots() const { return slot_; }
  // N, the last pass's contact force (normal + friction) on each slot's node, x, y, z.
  std::span<const double> slotForces() const { return f_slot_; }
  // N, the contact force of the last pass on one node.
  std::array<double, 3> nodeForce(std::size_t node) const;
  // N, the summed contact force of the last pass on the impactor's nodes (in their order).
  std::array<double, 3> impactorForce() const;

  std::size_t couples() const { return couples_.size(); }
  std::size_t actingCouples() const { return acting_.count(); }
  std::int64_t detections() const { return detections_; }

 private:
  // Slots for the corners of every couple, anew.
  void assignSlots(std::span<const std::int32_t> tet_nodes);
  // Slots for the corners of these couples that have none yet.
  void addSlots(std::span<const std::int32_t> tet_nodes, std::span<const Couple> couples);

  TetContactSettings settings_;
  bool enabled_ = false;
  NbsDetector3 detector_;
  std::vector<Couple> couples_, new_couples_;
  std::vector<CoupleHistory3> history_;
  ActingCouples3 acting_;                    // the last pass's: forces (bookWork) and slips
  ActingCouples3 last_acting_;               // the pass before it's, scratch of computeForces
  std::vector<std::int32_t> slot_;           // per node, -1: none
  std::vector<std::int32_t> slot_node_;      // per slot, its node
  std::vector<std::uint8_t> tet_in_couple_;  // per tetrahedron: 1 when some couple has it
  std::vector<double> f_slot_;               // N, [3 slots]
  double motion_since_detection_ = 0.0;      // m
  double total_motion_ = 0.0;                // m, since the start (ContactParams::motion)
  std::int64_t detections_ = 0;
  bool detect_next_ = false;  // the search set or the partners changed
  std::span<const std::uint8_t> self_contact_;
  std::span<const std::int32_t> partner_offsets_, partners_;
  std::vector<std::int32_t> merged_;  // scratch of addActive
  // Tetrahedra that joined the search since the last detection: not paired yet (fresh_), and
  // paired by detectAround since (what a later detectAround pairs the fresh ones with too).
  std::vector<std::int32_t> fresh_, joined_since_detection_;
  std::vector<Couple> found_;
};

}  // namespace fdem::solver
