// Contact in the tetrahedra's step: detection on demand, the couples' forces, their work and
// their scatter onto per-node slots in couple order, as step/contact_phase.cpp does for the
// triangles (docs/theory.md "Contact").
#include "fdem/solver/solid3d/tet_contact.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <stdexcept>

namespace fdem::solver {

namespace {

// Calls visit(node, at) for the 8 corners of a couple, `at` indexing the corner's x in
// CoupleForces3's arrays, in a fixed order.
template <class Visit>
void forCoupleCorners(const std::int32_t* tet_nodes, const Couple& c, Visit&& visit) {
  const std::int32_t tets[2] = {c.first, c.second};
  for (int side = 0; side < 2; ++side)
    for (int k = 0; k < 4; ++k)
      visit(static_cast<std::size_t>(
                tet_nodes[4 * static_cast<std::size_t>(tets[side]) + static_cast<std::size_t>(k)]),
            3 * (4 * side + k));
}

}  // namespace

double defaultTetContactBuffer(const TetState& tets, std::span<const std::int32_t> active) {
  double v = std::numeric_limits<double>::infinity();
  for (std::int32_t e : active) v = std::min(v, tets.volume0[static_cast<std::size_t>(e)]);
  return std::isfinite(v) ? 0.1 * std::cbrt(6.0 * v) : 0.0;
}

TetContact::TetContact(const TetModel& model, TetContactSettings settings)
    : settings_(std::move(settings)), enabled_(true) {
  const std::size_t tets = model.tets.count();
  if (settings_.contact_group.size() != tets || settings_.penalty.size() != tets)
    throw std::invalid_argument(fmt::format(
        "TetContact: contact_group has {} values and penalty {}, expected one per tetrahedron ({})",
        settings_.contact_group.size(), settings_.penalty.size(), tets));
  for (std::int32_t e : settings_.active)
    if (e < 0 || static_cast<std::size_t>(e) >= tets)
      throw std::invalid_argument(fmt::format("TetContact: active tetrahedron {} out of range", e));
  if (!std::is_sorted(settings_.active.begin(), settings_.active.end()))
    throw std::invalid_argument("TetContact: the active tetrahedra must be ascending");
  for (std::int32_t k : settings_.impactor_nodes)
    if (k < 0 || static_cast<std::size_t>(k) >= model.nodes.count())
      throw std::invalid_argument(fmt::format("TetContact: impactor node {} out of range", k));
  if (!(settings_.buffer > 0.0))
    settings_.buffer = defaultTetContactBuffer(model.tets, settings_.active);
  slot_.assign(model.nodes.count(), -1);
  tet_in_couple_.assign(tets, 0);
}

void TetContact::bookWork(std::span<const std::int32_t> tet_nodes, std::span<const double> x,
                          std::span<const double> x_prev, EnergyLedger& ledger) const {
  // In couple order: the same sums on any number of threads.
  double normal = 0.0, tangential = 0.0;
  acting_.forEach([&](std::int32_t c, const CoupleForces3& f) {
    forCoupleCorners(tet_nodes.data(), couples_[static_cast<std::size_t>(c)],
                     [&](std::size_t node, int at) {
                       for (int d = 0; d < 3; ++d) {
                         const double dx = x[3 * node + static_cast<std::size_t>(d)] -
                                           x_prev[3 * node + static_cast<std::size_t>(d)];
                         normal += dx * f.normal[at + d];
                         tangential += dx * f.tangential[at + d];
                       }
                     });
  });
  ledger.contact_normal_work -= 0.5 * normal;
  ledger.contact_friction_work -= 0.5 * tangential;
}

void TetContact::detectIfNeeded(const TetModel& model, bool force, PhaseTimers* timers) {
  if (!enabled_ || settings_.active.empty()) return;
  DetectionInput3 in;
  in.x = model.nodes.x;
  in.element_nodes = model.tets.nodes;
  in.active = settings_.active;
  in.contact_group = settings_.contact_group;
  in.buffer = settings_.buffer;
  if (!self_contact_.empty()) {
    in.self_contact = self_contact_;
    in.released_offsets = partner_offsets_;
    in.released_partners = partners_;
    in.joined_partners_listed = true;
  }
  const bool full = force || detect_next_ || motion_since_detection_ >= settings_.buffer;
  if (!full && fresh_.empty()) return;
  if (!full) {
    // Crack faces that joined the search since: their couples with what the last detection binned
    // (its spheres widened by how far nodes may have moved since), with each other and with those
    // that joined earlier, as 2D pairs the tetrahedra a crack frees (docs/theory.md "3D
    // fracture"); the couples found before stay, with their history.
    ScopedPhase phase(timers, "contact_detect_around");
    found_.clear();
    if (detector_.detectAround(in, fresh_, joined_since_detection_, motion_since_detection_,
                               found_)) {
      // Every couple found has a tetrahedron that was not in the search before: none is listed.
      std::sort(found_.begin(), found_.end());
      found_.erase(std::unique(found_.begin(), found_.end()), found_.end());
      insertCouples(couples_, history_, acting_, found_);
      addSlots(model.tets.nodes, found_);
      joined_since_detection_.insert(joined_since_detection_.end(), fresh_.begin(), fresh_.end());
      fresh_.clear();
      return;
    }
  }
  ScopedPhase phase(timers, "contact_detection");
  detect_next_ = false;
  fresh_.clear();
  joined_since_detection_.clear();
  detector_.detect(in, new_couples_, timers);
  remapHistory(couples_, history_, acting_, new_couples_);
  std::swap(couples_, new_couples_);
  assignSlots(model.tets.nodes);
  motion_since_detection_ = 0.0;
  ++detections_;
}

void TetContact::setCrackContact(std::span<const std::uint8_t> self_contact,
                                 std::span<const std::int32_t> partner_offsets,
                                 std::span<const std::int32_t> partners) {
  if (self_contact.size() != settings_.contact_group.size() ||
      partner_offsets.size() != settings_.contact_group.size() + 1)
    throw std::invalid_argument(fmt::format(
        "TetContact::setCrackContact: {} self-contact flags and {} partner offsets for {} "
        "tetrahedra",
        self_contact.size(), partner_offsets.size(), settings_.contact_group.size()));
  self_contact_ = self_contact;
  partner_offsets_ = partner_offsets;
  partners_ = partners;
}

void TetContact::addActive(std::span<const std::int32_t> tets) {
  if (!enabled_ || tets.empty()) return;
  merged_.clear();
  std::set_union(settings_.active.begin(), settings_.active.end(), tets.begin(), tets.end(),
                 std::back_inserter(merged_));
  if (merged_.size() == settings_.active.size()) return;
  // The ones not in the search before: detectAround pairs them at the next detectIfNeeded.
  const std::size_t before = fresh_.size();
  std::set_difference(tets.begin(), tets.end(), settings_.active.begin(), settings_.active.end(),
                      std::back_inserter(fresh_));
  std::sort(fresh_.begin() + static_cast<std::ptrdiff_t>(before), fresh_.end());
  std::swap(settings_.active, merged_);
}

void TetContact::nodesChanged(const TetModel& model) {
  if (!enabled_) return;
  // A split gives the tetrahedra on one side new nodes, appended: of the couples' corners only
  // those can lack a slot, and one needs it when a tetrahedron around it is in a couple. The old
  // nodes keep theirs, which may then gather nothing (a zero force).
  const std::size_t first = slot_.size();
  slot_.resize(model.nodes.count(), -1);
  const NodeIncidence& incidence = model.incidence;
  for (std::size_t node = first; node < slot_.size(); ++node) {
    for (auto k = incidence.offsets[node]; k < incidence.offsets[node + 1]; ++k) {
      const auto tet = static_cast<std::size_t>(incidence.entries[static_cast<std::size_t>(k)] / 4);
      if (!tet_in_couple_[tet]) continue;
      slot_[node] = static_cast<std::int32_t>(slot_node_.size());
      slot_node_.push_back(static_cast<std::int32_t>(node));
      break;
    }
  }
  f_slot_.resize(3 * slot_node_.size(), 0.0);
}

void TetContact::assignSlots(std::span<const std::int32_t> tet_nodes) {
  for (std::int32_t node : slot_node_) slot_[static_cast<std::size_t>(node)] = -1;
  slot_node_.clear();
  std::fill(tet_in_couple_.begin(), tet_in_couple_.end(), std::uint8_t{0});
  addSlots(tet_nodes, couples_);
}

void TetContact::addSlots(std::span<const std::int32_t> tet_nodes,
                          std::span<const Couple> couples) {
  // A slot's number only says where its node's sum is kept: each sum is still taken in couple
  // order (computeForces), so slots added after the others give the same bits.
  for (const Couple& c : couples) {
    tet_in_couple_[static_cast<std::size_t>(c.first)] = 1;
    tet_in_couple_[static_cast<std::size_t>(c.second)] = 1;
    forCoupleCorners(tet_nodes.data(), c, [&](std::size_t node, int) {
      std::int32_t& slot = slot_[node];
      if (slot >= 0) return;
      slot = static_cast<std::int32_t>(slot_node_.size());
      slot_node_.push_back(static_cast<std::int32_t>(node));
    });
  }
  f_slot_.resize(3 * slot_node_.size(), 0.0);
}

void TetContact::computeForces(const TetModel& model, double dt, std::span<const double> x_prev,
                               EnergyLedger& ledger, PhaseTimers* timers) {
  if (couples_.empty()) {
    acting_.clear();
    return;
  }
  const ContactParams params{settings_.penalty, settings_.friction,
                             settings_.tangential_penalty_ratio, dt, total_motion_};
  // The last pass's acting couples hold the slips this pass starts from.
  std::swap(acting_, last_acting_);
  computeContactForces3(params, model.nodes.x, model.nodes.v, model.tets.nodes, couples_, history_,
                        last_acting_, acting_, timers);
  ScopedPhase phase(timers, "contact_scatter");
  bookWork(model.tets.nodes, model.nodes.x, x_prev, ledger);
  // In couple order into each node's slot: the same bits on any number of threads.
  std::fill(f_slot_.begin(), f_slot_.end(), 0.0);
  const std::int32_t* en = model.tets.nodes.data();
  acting_.forEach([&](std::int32_t c, const CoupleForces3& f) {
    forCoupleCorners(en, couples_[static_cast<std::size_t>(c)], [&](std::size_t node, int at) {
      double* s = &f_slot_[3 * static_cast<std::size_t>(slot_[node])];
      for (int d = 0; d < 3; ++d) s[d] += f.normal[at + d] + f.tangential[at + d];
    });
  });
}

std::array<double, 3> TetContact::nodeForce(std::size_t node) const {
  if (node >= slot_.size() || slot_[node] < 0) return {};
  const double* s = &f_slot_[3 * static_cast<std::size_t>(slot_[node])];
  return {s[0], s[1], s[2]};
}

std::array<double, 3> TetContact::impactorForce() const {
  std::array<double, 3> sum{};
  for (std::int32_t k : settings_.impactor_nodes) {
    const std::array<double, 3> f = nodeForce(static_cast<std::size_t>(k));
    for (std::size_t d = 0; d < 3; ++d) sum[d] += f[d];
  }
  return sum;
}

}  // namespace fdem::solver
