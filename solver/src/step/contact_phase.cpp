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
      // Edge lengths of order the mesh size: no scaling trouble, and std::hypot cost 3 % of the
      // ball example's run here, the held-out pairs being tested every step.
      const double len = std::sqrt(nx * nx + ny * ny);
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

DetectionInput ContactPhase::detectionInput(const SolverModel& model, double buffer) const {
  return DetectionInput{model.nodes.x,
                        model.elements.nodes,
                        model.contact_active,
                        model.contact_group,
                        buffer,
                        model.self_contact,
                        model.on_demand ? std::span<const std::int32_t>{} : model.mesh_node,
                        model.released_offsets,
                        model.released_partners,
                        model.on_demand};
}

void ContactPhase::detectIfNeeded(const SolverModel& model, const ContactPhaseParams& p, bool force,
                                  PhaseTimers* timers) {
  if (model.contact_active.empty()) return;
  if (!force && motion_since_detection_ < p.buffer) return;
  ScopedPhase phase(timers, "contact_detection");
  detector_.detect(detectionInput(model, p.buffer), new_couples_);
  if (!pending_neighbours_.empty()) {
    // Both sorted: leave out the neighbours held out while they overlap.
    std::size_t kept = 0, held = 0;
    for (const Couple& q : new_couples_) {
      while (held < pending_neighbours_.size() && pending_neighbours_[held] < q) ++held;
      if (held < pending_neighbours_.size() && pending_neighbours_[held] == q) continue;
      new_couples_[kept++] = q;
    }
    new_couples_.resize(kept);
  }
  remapHistory(couples_, history_, new_couples_);
  std::swap(couples_, new_couples_);
  acting_.clear();
  assignSlots(model);
  motion_since_detection_ = 0.0;
  joined_since_detection_.clear();
  ++detections_;
}

void ContactPhase::pairNeighbours(const SolverModel& model, const ContactPhaseParams& p,
                                  std::span<const std::int32_t> split_vertices,
                                  std::span<const std::int32_t> joined_search,
                                  std::span<const std::int32_t> released_pairs,
                                  std::span<const std::uint8_t> in_search, PhaseTimers* timers) {
  if (!model.on_demand) return;
  admitted_.clear();
  // Two neighbours in the mesh become a possible couple when a crack separates their shared
  // vertices or their joint is released; if they overlap by then, the potential would push them
  // apart at once with energy nothing stored (28 released pairs and 11 split fans in the ball
  // example's first 33 us, up to 12 kN/m at their first pass, ejecting fragments at 2.5 km/s).
  // They pair the step they have come apart. Deciding this at the event, not at the next
  // detection, keeps the run independent of the buffer (docs/theory.md, "Contact").
  const DetectionInput in = detectionInput(model, p.buffer);
  if (!split_vertices.empty() || !joined_search.empty() || !released_pairs.empty()) {
    // The elements around mesh vertex v (incidence entries are 3 x element + corner).
    const NodeIncidence& fans = model.vertex_fans;
    auto element = [&](std::int32_t entry) {
      return fans.entries[static_cast<std::size_t>(entry)] / 3;
    };
    for (std::int32_t v : split_vertices) {
      const std::int32_t begin = fans.offsets[static_cast<std::size_t>(v)];
      const std::int32_t end = fans.offsets[static_cast<std::size_t>(v) + 1];
      for (std::int32_t a = begin; a < end; ++a)
        for (std::int32_t b = a + 1; b < end; ++b)
          considerNeighbours(model, in, in_search, element(a), element(b));
    }
    const std::int32_t* en = model.elements.nodes.data();
    for (std::int32_t e : joined_search) {
      for (int k = 0; k < 3; ++k) {
        const auto node = static_cast<std::size_t>(en[3 * static_cast<std::size_t>(e) + k]);
        const auto v = static_cast<std::size_t>(model.mesh_node[node]);
        for (std::int32_t q = fans.offsets[v]; q < fans.offsets[v + 1]; ++q)
          considerNeighbours(model, in, in_search, e, element(q));
      }
    }
    for (std::size_t q = 0; q + 1 < released_pairs.size(); q += 2)
      considerNeighbours(model, in, in_search, released_pairs[q], released_pairs[q + 1]);
  }
  // Those held out that came apart this step pair now.
  std::size_t kept = 0;
  for (const Couple& q : pending_neighbours_) {
    if (trianglesOverlap(model.nodes.x.data(),
                         &model.elements.nodes[3 * static_cast<std::size_t>(q.first)],
                         &model.elements.nodes[3 * static_cast<std::size_t>(q.second)]))
      pending_neighbours_[kept++] = q;
    else
      admitted_.push_back(q);
  }
  pending_neighbours_.resize(kept);
  if (!joined_search.empty()) {
    // New crack faces join the search at once: their couples with what is near them, from the
    // last detection's grid, rather than a detection of everything (docs/theory.md, "Contact").
    // Their neighbours in the mesh were considered above.
    // Each new face is tested against those that joined before it since the last detection;
    // past a few thousand of them a detection of everything is cheaper (and, the run not
    // depending on when detections come, changes nothing).
    constexpr std::size_t kMostJoinedBetweenDetections = 4096;
    bool searched = false;
    if (joined_since_detection_.size() + joined_search.size() <= kMostJoinedBetweenDetections) {
      ScopedPhase phase(timers, "contact_detection");
      found_.clear();
      searched = detector_.detectAround(in, joined_search, joined_since_detection_,
                                        motion_since_detection_, found_);
      if (searched) {
        for (const Couple& q : found_)
          if (!std::binary_search(pending_neighbours_.begin(), pending_neighbours_.end(), q))
            admitted_.push_back(q);
        joined_since_detection_.insert(joined_since_detection_.end(), joined_search.begin(),
                                       joined_search.end());
      }
    }
    // No grid to search (the last detection binned nothing), or too many new faces: detect
    // everything now; it leaves the held-out pairs out, and the admitted ones are listed anew
    // or merged below.
    if (!searched) detectIfNeeded(model, p, true, timers);
  }
  mergeAdmitted(model);
}

void ContactPhase::considerNeighbours(const SolverModel& model, const DetectionInput& in,
                                      std::span<const std::uint8_t> in_search, std::int32_t i,
                                      std::int32_t j) {
  if (i == j || !in_search[static_cast<std::size_t>(i)] || !in_search[static_cast<std::size_t>(j)])
    return;
  // Elements of different contact groups pair whatever they share: the detector has them.
  if (model.contact_group[static_cast<std::size_t>(i)] !=
      model.contact_group[static_cast<std::size_t>(j)])
    return;
  const Couple c{std::min(i, j), std::max(i, j)};
  if (!mayPair(in, c.first, c.second)) return;
  const std::uint64_t key =
      (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.first)) << 32) |
      static_cast<std::uint32_t>(c.second);
  if (!neighbours_seen_.insert(key).second) return;  // contact has had it since
  if (trianglesOverlap(model.nodes.x.data(),
                       &model.elements.nodes[3 * static_cast<std::size_t>(c.first)],
                       &model.elements.nodes[3 * static_cast<std::size_t>(c.second)])) {
    pending_neighbours_.insert(
        std::lower_bound(pending_neighbours_.begin(), pending_neighbours_.end(), c), c);
    return;
  }
  admitted_.push_back(c);
}

void ContactPhase::mergeAdmitted(const SolverModel& model) {
  if (admitted_.empty()) return;
  std::sort(admitted_.begin(), admitted_.end());
  admitted_.erase(std::unique(admitted_.begin(), admitted_.end()), admitted_.end());
  // Those listed already stay as they are.
  std::size_t kept = 0;
  for (const Couple& q : admitted_)
    if (!std::binary_search(couples_.begin(), couples_.end(), q)) admitted_[kept++] = q;
  admitted_.resize(kept);
  if (admitted_.empty()) return;
  // Merged from the back, in place: the list stays in couple order, each history with its couple.
  const std::size_t old_size = couples_.size();
  couples_.resize(old_size + kept);
  history_.resize(old_size + kept);
  std::size_t from = old_size, add = kept, to = old_size + kept;
  while (add > 0) {
    --to;
    if (from > 0 && admitted_[add - 1] < couples_[from - 1]) {
      --from;
      couples_[to] = couples_[from];
      history_[to] = history_[from];
    } else {
      --add;
      couples_[to] = admitted_[add];
      history_[to] = CoupleHistory{};
    }
  }
  // Every couple's forces are written by the next computeForces before anything reads them.
  acting_.clear();
  for (const Couple& c : admitted_)
    forCoupleCorners(model.elements.nodes.data(), c,
                     [&](std::size_t node, int) { addSlot(model, node); });
}

void ContactPhase::addSlot(const SolverModel& model, std::size_t node) {
  std::int32_t& slot = contact_slot_[node];
  if (slot >= 0) return;
  slot = static_cast<std::int32_t>(contact_nodes_.size());
  contact_nodes_.push_back(static_cast<std::int32_t>(node));
  f_contact_.push_back(0.0);
  f_contact_.push_back(0.0);
  if (!model.impactor_nodes.empty()) {
    f_on_target_.push_back(0.0);
    f_on_target_.push_back(0.0);
    target_listed_.push_back(0);
  }
}

void ContactPhase::nodesChanged(const SolverModel& model) {
  // A split leaves each element with its node or gives it a new one: the couples' corners need
  // slots for the new nodes only (a slot no couple uses just holds a zero force). Rebuilding all
  // slots here cost 2 % of the ball example's run.
  const std::size_t old_count = contact_slot_.size();
  resizeGrowing(contact_slot_, model.nodes.count(), -1);
  for (std::size_t node = old_count; node < model.nodes.count(); ++node) addSlot(model, node);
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
  acting_.forEach([&](std::int32_t c, const CoupleForces& f) {
    forCoupleCorners(en, couples_[static_cast<std::size_t>(c)], [&](std::size_t node, int at) {
      for (int d = 0; d < 2; ++d) {
        const double dx = x[2 * node + d] - x_prev[2 * node + d];
        normal += dx * f.normal[at + d];
        tangential += dx * f.tangential[at + d];
      }
    });
  });
  ledger.contact_normal_work -= 0.5 * normal;
  ledger.contact_friction_work -= 0.5 * tangential;
}

void ContactPhase::computeForces(const SolverModel& model, const ContactPhaseParams& p,
                                 std::span<const double> x_prev, EnergyLedger& ledger,
                                 PhaseTimers* timers) {
  if (couples_.empty()) {
    acting_.clear();
    return;
  }
  ContactParams params{model.contact_penalty, model.friction, p.tangential_penalty_ratio, p.dt,
                       total_motion_};
  computeContactForces(params, model.nodes.x, model.nodes.v, model.elements.nodes, couples_,
                       history_, acting_, timers);
  ScopedPhase phase(timers, "contact_scatter");
  // The work's sums and the scatter into the slots each run in couple order (a fixed order, so
  // the sums do not depend on the thread count), and each writes only its own: with two threads
  // they run side by side.
  const std::int32_t* en = model.elements.nodes.data();
  auto scatter = [&] {
    std::fill(f_contact_.begin(), f_contact_.end(), 0.0);
    acting_.forEach([&](std::int32_t c, const CoupleForces& f) {
      forCoupleCorners(en, couples_[static_cast<std::size_t>(c)], [&](std::size_t node, int at) {
        double* slot = &f_contact_[2 * static_cast<std::size_t>(contact_slot_[node])];
        slot[0] += f.normal[at] + f.tangential[at];
        slot[1] += f.normal[at + 1] + f.tangential[at + 1];
      });
    });
  };
  auto work = [&] {
    bookWork(model, x_prev, ledger);
    if (!model.impactor_nodes.empty()) scatterImpactContact(model);
  };
#pragma omp parallel sections if (acting_.count() >= kParallelThreshold)
  {
#pragma omp section
    work();
#pragma omp section
    scatter();
  }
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
  acting_.forEach([&](std::int32_t c, const CoupleForces& f) {
    const Couple& couple = couples_[static_cast<std::size_t>(c)];
    const bool first = impactor_element_[static_cast<std::size_t>(couple.first)] != 0;
    if (first == (impactor_element_[static_cast<std::size_t>(couple.second)] != 0)) return;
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
  });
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
    const double fx = f_on_target_[2 * s], fy = f_on_target_[2 * s + 1];
    const double magnitude = std::sqrt(fx * fx + fy * fy);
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

ContactPhase::Memory ContactPhase::memory() const {
  Memory m;
  m.couples = bytesOf(couples_) + bytesOf(new_couples_) + bytesOf(history_) + acting_.memoryBytes();
  m.detection = detector_.memoryBytes();
  m.rest = bytesOf(f_contact_) + bytesOf(f_on_target_) + bytesOf(impactor_element_) +
           bytesOf(target_slots_) + bytesOf(target_listed_) + bytesOf(contact_slot_) +
           bytesOf(contact_nodes_) + bytesOf(pending_neighbours_) + bytesOf(admitted_) +
           bytesOf(found_) + bytesOf(joined_since_detection_) +
           neighbours_seen_.bucket_count() * sizeof(void*) +
           neighbours_seen_.size() * (sizeof(std::uint64_t) + 2 * sizeof(void*));
  return m;
}

}  // namespace fdem::solver
