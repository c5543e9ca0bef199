// Contact in the step: NBS detection on demand, the couples' forces (contact/forces.cpp), their
// work and their scatter onto per-node slots in couple order (docs/theory.md, "Contact").
#include "fdem/solver/step/contact_phase.hpp"

#include <algorithm>
#include <cmath>

namespace fdem::solver {

namespace {
template <class T>
std::size_t bytesOf(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}

// Calls visit(node, at) for the 6 corners of a couple, `at` indexing the corner's x in
// CoupleForces' arrays, in a fixed order.
template <class Visit>
void forCoupleCorners(const std::int32_t* element_nodes, const Couple& c, Visit&& visit) {
  const std::int32_t elements[2] = {c.first, c.second};
  for (int side = 0; side < 2; ++side)
    for (int k = 0; k < 3; ++k)
      visit(static_cast<std::size_t>(element_nodes[3 * elements[side] + k]), 2 * (3 * side + k));
}

// Whether two triangles overlap by more than a hair (separating axes: the six edge normals);
// triangles that only touch, as two sides of a crack at a shared corner do, do not.
bool trianglesOverlap(const double* x, const std::int32_t* a, const std::int32_t* b) {
  const std::int32_t* tri[2] = {a, b};
  double scale = 0.0;
  for (int k = 0; k < 3; ++k)
    scale = std::max(scale, std::abs(x[2 * a[(k + 1) % 3]] - x[2 * a[k]]) +
                                std::abs(x[2 * a[(k + 1) % 3] + 1] - x[2 * a[k] + 1]));
  const double hair = 1e-6 * scale;
  for (int t = 0; t < 2; ++t) {
    for (int k = 0; k < 3; ++k) {
      const double* p = &x[2 * tri[t][k]];
      const double* q = &x[2 * tri[t][(k + 1) % 3]];
      const double nx = q[1] - p[1], ny = p[0] - q[0];
      const double len = std::hypot(nx, ny);
      if (!(len > 0.0)) continue;
      double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
      for (int s = 0; s < 2; ++s) {
        for (int m = 0; m < 3; ++m) {
          const double* r = &x[2 * tri[s][m]];
          const double d = ((r[0] - p[0]) * nx + (r[1] - p[1]) * ny) / len;
          lo[s] = std::min(lo[s], d);
          hi[s] = std::max(hi[s], d);
        }
      }
      if (std::min(hi[0], hi[1]) - std::max(lo[0], lo[1]) <= hair) return false;  // separated
    }
  }
  return true;
}

}  // namespace

ContactPhase::ContactPhase(const SolverModel& model) {
  contact_slot_.assign(model.nodes.count(), -1);
  for (std::int32_t k : model.impactor_nodes) impactor_mass_ += model.nodes.mass[k];
  if (!model.impactor_nodes.empty()) {
    impactor_element_.assign(model.elements.count(), 0);
    for (std::size_t e = 0; e < model.elements.count(); ++e)
      impactor_element_[e] = model.bodies[model.elements.body[e]].is_impactor ? 1 : 0;
  }
}

void ContactPhase::detectIfNeeded(const SolverModel& model, const ContactPhaseParams& p, bool force,
                                  PhaseTimers* timers) {
  if (model.contact_active.empty()) return;
  if (!force && motion_since_detection_ < p.buffer) return;
  ScopedPhase phase(timers, "contact_detection");
  DetectionInput in{model.nodes.x,
                    model.elements.nodes,
                    model.contact_active,
                    model.contact_group,
                    p.buffer,
                    model.self_contact,
                    model.on_demand ? std::span<const std::int32_t>{} : model.mesh_node,
                    model.released_offsets,
                    model.released_partners,
                    model.on_demand};
  detector_.detect(in, new_couples_);
  if (model.on_demand) dropNeighboursBornOverlapping(model);
  remapHistory(couples_, history_, new_couples_, new_history_);
  std::swap(couples_, new_couples_);
  std::swap(history_, new_history_);
  couple_forces_.resize(couples_.size());
  assignSlots(model);
  motion_since_detection_ = 0.0;
  ++detections_;
}

void ContactPhase::dropNeighboursBornOverlapping(const SolverModel& model) {
  // Two neighbours in the mesh become a couple when their joint is released or a crack separates
  // their shared vertex; if they overlap by then, the potential would push them apart at once
  // with energy nothing stored (28 released pairs and 11 split fans in the ball example's first
  // 33 us, up to 12 kN/m at their first pass, ejecting fragments at 2.5 km/s). They pair once
  // they have come apart; a couple already in the list stays.
  std::size_t kept = 0, old = 0;
  for (std::size_t c = 0; c < new_couples_.size(); ++c) {
    const Couple& q = new_couples_[c];
    while (old < couples_.size() && couples_[old] < q) ++old;
    const bool persists = old < couples_.size() && couples_[old] == q;
    // Neighbours in the mesh: a shared vertex, split copies counting as one.
    if (!persists && trianglesShareNode(model.elements.nodes, model.mesh_node, q.first, q.second) &&
        trianglesOverlap(model.nodes.x.data(),
                         &model.elements.nodes[3 * static_cast<std::size_t>(q.first)],
                         &model.elements.nodes[3 * static_cast<std::size_t>(q.second)]))
      continue;
    new_couples_[kept++] = q;
  }
  new_couples_.resize(kept);
}

void ContactPhase::nodesChanged(const SolverModel& model) {
  contact_slot_.resize(model.nodes.count(), -1);
  assignSlots(model);
}

void ContactPhase::assignSlots(const SolverModel& model) {
  for (std::int32_t node : contact_nodes_) contact_slot_[static_cast<std::size_t>(node)] = -1;
  contact_nodes_.clear();
  const std::int32_t* en = model.elements.nodes.data();
  for (const Couple& c : couples_) {
    forCoupleCorners(en, c, [&](std::size_t node, int) {
      std::int32_t& slot = contact_slot_[node];
      if (slot >= 0) return;
      slot = static_cast<std::int32_t>(contact_nodes_.size());
      contact_nodes_.push_back(static_cast<std::int32_t>(node));
    });
  }
  f_contact_.assign(2 * contact_nodes_.size(), 0.0);
  if (!model.impactor_nodes.empty()) {
    f_on_target_.assign(2 * contact_nodes_.size(), 0.0);
    target_listed_.assign(contact_nodes_.size(), 0);
    target_slots_.clear();
  }
}

void ContactPhase::bookWork(const SolverModel& model, std::span<const double> x_prev,
                            EnergyLedger& ledger) {
  // In couple order: the same sums on any number of threads.
  const std::int32_t* en = model.elements.nodes.data();
  const double* x = model.nodes.x.data();
  double normal = 0.0, tangential = 0.0;
  for (std::size_t c = 0; c < couples_.size(); ++c) {
    const CoupleForces& f = couple_forces_[c];
    if (f.idle) continue;  // no force: nothing to add
    forCoupleCorners(en, couples_[c], [&](std::size_t node, int at) {
      for (int d = 0; d < 2; ++d) {
        const double dx = x[2 * node + d] - x_prev[2 * node + d];
        normal += dx * f.normal[at + d];
        tangential += dx * f.tangential[at + d];
      }
    });
  }
  ledger.contact_normal_work -= 0.5 * normal;
  ledger.contact_friction_work -= 0.5 * tangential;
}

void ContactPhase::computeForces(const SolverModel& model, const ContactPhaseParams& p,
                                 std::span<const double> x_prev, EnergyLedger& ledger,
                                 PhaseTimers* timers) {
  if (couples_.empty()) return;
  ContactParams params{model.contact_penalty, model.friction, p.tangential_penalty_ratio, p.dt};
  computeContactForces(params, model.nodes.x, model.nodes.v, model.elements.nodes, couples_,
                       history_, couple_forces_, timers);
  ScopedPhase phase(timers, "contact_scatter");
  bookWork(model, x_prev, ledger);
  // Scatter in couple order: a fixed order, so the sums do not depend on the thread count.
  std::fill(f_contact_.begin(), f_contact_.end(), 0.0);
  const std::int32_t* en = model.elements.nodes.data();
  for (std::size_t c = 0; c < couples_.size(); ++c) {
    const CoupleForces& f = couple_forces_[c];
    if (f.idle) continue;  // no force: nothing to add
    forCoupleCorners(en, couples_[c], [&](std::size_t node, int at) {
      double* slot = &f_contact_[2 * static_cast<std::size_t>(contact_slot_[node])];
      slot[0] += f.normal[at] + f.tangential[at];
      slot[1] += f.normal[at + 1] + f.tangential[at + 1];
    });
  }
  if (!model.impactor_nodes.empty()) scatterImpactContact(model);
}

void ContactPhase::scatterImpactContact(const SolverModel& model) {
  // The target's side of the couples between the impactor and the rest: few couples, so the
  // slots they touch are listed rather than all slots cleared and scanned.
  for (std::int32_t slot : target_slots_) {
    f_on_target_[2 * static_cast<std::size_t>(slot)] = 0.0;
    f_on_target_[2 * static_cast<std::size_t>(slot) + 1] = 0.0;
    target_listed_[static_cast<std::size_t>(slot)] = 0;
  }
  target_slots_.clear();
  const std::int32_t* en = model.elements.nodes.data();
  for (std::size_t c = 0; c < couples_.size(); ++c) {
    const Couple& couple = couples_[c];
    const bool first = impactor_element_[static_cast<std::size_t>(couple.first)] != 0;
    if (first == (impactor_element_[static_cast<std::size_t>(couple.second)] != 0)) continue;
    const CoupleForces& f = couple_forces_[c];
    if (f.idle) continue;
    const int side = first ? 1 : 0;  // the target's element
    const std::int32_t element = side == 0 ? couple.first : couple.second;
    for (int k = 0; k < 3; ++k) {
      const auto node = static_cast<std::size_t>(en[3 * element + k]);
      const std::int32_t slot = contact_slot_[node];
      const auto s = 2 * static_cast<std::size_t>(slot);
      if (!target_listed_[static_cast<std::size_t>(slot)]) {
        target_listed_[static_cast<std::size_t>(slot)] = 1;
        target_slots_.push_back(slot);
      }
      const int at = 2 * (3 * side + k);
      f_on_target_[s] += f.normal[at] + f.tangential[at];
      f_on_target_[s + 1] += f.normal[at + 1] + f.tangential[at + 1];
    }
  }
}

void ContactPhase::accumulateImpact(const SolverModel& model, const ContactPhaseParams& p) {
  if (model.impactor_nodes.empty()) return;
  const NodeState& n = model.nodes;
  ImpactWindow& w = impact_window_;
  ++w.steps;
  // The force on the impactor is minus the force on its targets (the contact conserves force).
  for (std::int32_t slot : target_slots_) {
    w.force[0] -= f_on_target_[2 * static_cast<std::size_t>(slot)];
    w.force[1] -= f_on_target_[2 * static_cast<std::size_t>(slot) + 1];
  }
  if (target_slots_.empty()) return;
  // The impactor's centre only while it touches something, and not at all in a half model.
  double centre = 0.0;
  if (!p.about_axis && impactor_mass_ > 0.0) {
    for (std::int32_t k : model.impactor_nodes) centre += n.mass[k] * n.x[2 * k];
    centre /= impactor_mass_;
  }
  for (std::int32_t slot : target_slots_) {
    const auto s = static_cast<std::size_t>(slot);
    const double magnitude = std::hypot(f_on_target_[2 * s], f_on_target_[2 * s + 1]);
    if (magnitude == 0.0) continue;
    const double dx = n.x[2 * static_cast<std::size_t>(contact_nodes_[s])] - centre;
    w.moment0 += magnitude;
    w.moment2 += magnitude * dx * dx;
  }
}

void ContactPhase::takeImpactMeans(ImpactorSample& means) {
  ImpactWindow& w = impact_window_;
  if (w.steps > 0) {
    const auto steps = static_cast<double>(w.steps);
    means.mean_force[0] = w.force[0] / steps;
    means.mean_force[1] = w.force[1] / steps;
    means.contact_half_width = w.moment0 > 0.0 ? 2.0 * std::sqrt(w.moment2 / w.moment0) : 0.0;
  }
  w = ImpactWindow{};
}

void ContactPhase::nodalForces(std::size_t node_count, std::vector<double>& out) const {
  out.assign(2 * node_count, 0.0);
  for (std::size_t s = 0; s < contact_nodes_.size(); ++s) {
    const auto node = static_cast<std::size_t>(contact_nodes_[s]);
    out[2 * node] = f_contact_[2 * s];
    out[2 * node + 1] = f_contact_[2 * s + 1];
  }
}

std::size_t ContactPhase::memoryBytes() const {
  return bytesOf(f_contact_) + bytesOf(f_on_target_) + bytesOf(impactor_element_) +
         bytesOf(target_slots_) + bytesOf(target_listed_) + bytesOf(contact_slot_) +
         bytesOf(contact_nodes_) + bytesOf(couples_) + bytesOf(new_couples_) + bytesOf(history_) +
         bytesOf(new_history_) + bytesOf(couple_forces_) + detector_.memoryBytes();
}

}  // namespace fdem::solver
