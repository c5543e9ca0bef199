// The time loop of the explicit solver: the step as the sequence of its phases (solver/src/step/),
// and what a caller reads of the state between steps.
#include "fdem/solver/simulation.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <string>

#include "fdem/common/units.hpp"
#include "fdem/solver/step/element_phase.hpp"

namespace fdem::solver {

Simulation::Simulation(SolverModel model, SimulationSettings settings)
    : model_(std::move(model)),
      settings_(settings),
      contact_(model_),
      fracture_(model_),
      integrator_(model_) {
  NodeState& nodes = model_.nodes;
  for (std::size_t i = 0; i < nodes.v.size(); ++i) {
    if (!nodes.fixed[i]) continue;
    nodes.v[i] =
        nodes.fixed_velocity[i];  // moving from t = 0: its kinetic energy is initial energy
  }
  ledger_.kinetic = kineticEnergy(model_.nodes.mass, model_.nodes.v, model_.nodes.v, 2);
  ledger_.initial_total = ledger_.kinetic;
}

std::optional<StopReason> Simulation::step() {
  const ContactPhaseParams contact{settings_.contact_buffer, settings_.dt,
                                   settings_.tangential_penalty_ratio,
                                   settings_.contact_about_axis};
  const std::span<const double> x_prev = integrator_.xPrev();
  // The last pass's contact forces over the step that just moved the nodes.
  contact_.bookWork(model_, x_prev, ledger_);
  const bool detect = first_step_ || redetect_;
  contact_.detectIfNeeded(model_, contact, detect, &timers_);
  if (detect && !model_.contact_active.empty()) redetect_ = false;
  if (auto inverted = computeElementPhase(model_, settings_.dt, x_prev, time_, ledger_, &timers_))
    return StopReason{*inverted};
  if (fracture_.activate(model_, settings_.dt, settings_.stable_dt, ledger_, &timers_)) {
    integrator_.addNodes(model_, fracture_.newNodeSources());
    contact_.nodesChanged(model_);
  }
  // A released joint's sides pair in contact: pre-inserted, at a detection now; on demand,
  // pairNeighbours takes them, with the neighbours a crack separated.
  if (fracture_.computeJoints(model_, time_, settings_.dt, integrator_.xPrev(), ledger_,
                              &timers_) &&
      !model_.on_demand)
    redetect_ = true;
  contact_.pairNeighbours(model_, contact, fracture_.splitVertices(), fracture_.joinedSearch(),
                          fracture_.releasedPairs(), fracture_.inContactSearch(), &timers_);
  contact_.computeForces(model_, contact, integrator_.xPrev(), ledger_, &timers_);
  contact_.accumulateImpact(model_, contact);
  integrator_.advance(model_, settings_.dt, contact_.slots(), contact_.slotForces(), !first_step_,
                      steps_ == 0, ledger_, &timers_);
  if (integrator_.nonFiniteDofs() > 0 || !std::isfinite(ledger_.kinetic))
    return StopReason{fmt::format("{} at t = {}",
                                  integrator_.undoNonFiniteStep(model_, settings_.dt),
                                  formatQuantity(time_, dim::kTime))};
  if (auto stop = energyRunaway()) return stop;
  if (auto stop = motionBeyondSearch()) return stop;
  contact_.addMotion(2.0 * settings_.dt * integrator_.maxSpeed());
  first_step_ = false;
  time_ += settings_.dt;
  ++steps_;
  return std::nullopt;
}

namespace {

// The node of the largest speed, for the stop messages (the first of equals).
std::size_t fastestNode(const NodeState& nodes) {
  std::size_t fastest = 0;
  double fastest_v2 = -1.0;
  for (std::size_t k = 0; k < nodes.count(); ++k) {
    const double v2 = nodes.v[2 * k] * nodes.v[2 * k] + nodes.v[2 * k + 1] * nodes.v[2 * k + 1];
    if (v2 > fastest_v2) {
      fastest_v2 = v2;
      fastest = k;
    }
  }
  return fastest;
}

}  // namespace

std::optional<StopReason> Simulation::motionBeyondSearch() const {
  // Two nodes approaching at v close a gap by 2 v dt in a step; past the buffer the search
  // misses couples and a body passes through what it strikes (run_guards.hpp).
  const double buffer = settings_.contact_buffer;
  const double moved = 2.0 * settings_.dt * integrator_.maxSpeed();
  if (!(buffer > 0.0) || model_.contact_active.empty() || moved <= buffer) return std::nullopt;
  const std::size_t fastest = fastestNode(model_.nodes);
  return StopReason{fmt::format(
      "node {} (body '{}', at x = {}, y = {}) moves at {:.4g} m/s at t = {}: 2 v dt = {} a step, "
      "more than the contact buffer {}, so the contact search cannot keep up (a body would pass "
      "through what it strikes); at a physical speed raise solver.contact.buffer, otherwise the "
      "run became unstable before this",
      model_.nodeTag(fastest), model_.bodies[model_.nodes.body[fastest]].name,
      formatQuantity(model_.nodes.x[2 * fastest], dim::kLength),
      formatQuantity(model_.nodes.x[2 * fastest + 1], dim::kLength), integrator_.maxSpeed(),
      formatQuantity(time_, dim::kTime), formatQuantity(moved, dim::kLength),
      formatQuantity(buffer, dim::kLength))};
}

std::optional<StopReason> Simulation::energyRunaway() const {
  const double error = ledger_.balanceError();
  if (!(error > settings_.energy_tolerance)) return std::nullopt;
  // Where it runs away: the fastest node is where the unstable mode lives.
  const std::size_t fastest = fastestNode(model_.nodes);
  const double fastest_v2 = model_.nodes.v[2 * fastest] * model_.nodes.v[2 * fastest] +
                            model_.nodes.v[2 * fastest + 1] * model_.nodes.v[2 * fastest + 1];
  // What is around it: the most compressed of its elements (the step was chosen for the
  // undeformed mesh), and whether joints or contact act on it.
  const NodeState& n = model_.nodes;
  const ElementState& el = model_.elements;
  double smallest_j = std::numeric_limits<double>::infinity();
  std::size_t squeezed = 0;
  for (std::int32_t q = model_.incidence.offsets[fastest];
       q < model_.incidence.offsets[fastest + 1]; ++q) {
    const auto e = static_cast<std::size_t>(model_.incidence.entries[q] / 3);
    const double* a = &n.x[2 * static_cast<std::size_t>(el.nodes[3 * e])];
    const double* b = &n.x[2 * static_cast<std::size_t>(el.nodes[3 * e + 1])];
    const double* c = &n.x[2 * static_cast<std::size_t>(el.nodes[3 * e + 2])];
    const double area = 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]));
    const double j = area / el.area0[e];
    if (j < smallest_j) {
      smallest_j = j;
      squeezed = e;
    }
  }
  const std::size_t joints =
      model_.joint_incidence.offsets.size() > fastest + 1
          ? static_cast<std::size_t>(model_.joint_incidence.offsets[fastest + 1] -
                                     model_.joint_incidence.offsets[fastest])
          : 0;
  const bool in_contact = contact_.slots()[fastest] >= 0;
  const std::string around =
      std::isfinite(smallest_j)
          ? fmt::format(
                "; the most compressed of its elements, {}, has J = {:.3g}; {} joint{} and "
                "{} act on the node",
                model_.element_tags.empty() ? squeezed : model_.element_tags[squeezed], smallest_j,
                joints, joints == 1 ? "" : "s", in_contact ? "contact" : "no contact")
          : std::string();
  // The joints' share of it: what each holds or gave off beyond the work put into it.
  std::string by_joints;
  const JointState& jt = model_.joints;
  if (jt.count() > 0) {
    double created = 0.0, worst = -std::numeric_limits<double>::infinity();
    std::size_t worst_joint = 0;
    for (std::size_t j = 0; j < jt.count(); ++j) {
      const double c = jointEnergyCreated(jt, j);
      created += c;
      if (c > worst) {
        worst = c;
        worst_joint = j;
      }
    }
    const double* p = &n.x[2 * static_cast<std::size_t>(jt.nodes[4 * worst_joint])];
    const char* states[] = {"intact", "broken", "released"};
    by_joints = fmt::format(
        "; the joints created {:.3g} J{} in all, joint {} the most ({}, at x = {}, y = {}): "
        "{:.3g} J{}",
        created, model_.plane == PlaneKind::Strain ? "/m" : "", worst_joint,
        states[std::min<int>(jt.broken[worst_joint], 2)], formatQuantity(p[0], dim::kLength),
        formatQuantity(p[1], dim::kLength), worst, model_.plane == PlaneKind::Strain ? "/m" : "");
  }
  return StopReason{fmt::format(
      "the energy balance error reached {:.3g} (tolerance {:.3g}) at t = {}: energy is "
      "being created (an unstable time step, or a contact or joint penalty too stiff); the "
      "fastest node is {} (body '{}', {:.4g} m/s at x = {}, y = {}){}{}",
      error, settings_.energy_tolerance, formatQuantity(time_, dim::kTime), model_.nodeTag(fastest),
      model_.bodies[model_.nodes.body[fastest]].name, std::sqrt(fastest_v2),
      formatQuantity(model_.nodes.x[2 * fastest], dim::kLength),
      formatQuantity(model_.nodes.x[2 * fastest + 1], dim::kLength), around, by_joints)};
}

namespace {
template <class T>
std::size_t bytesOf(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}
}  // namespace

std::vector<std::pair<std::string, std::size_t>> Simulation::memoryParts() const {
  const NodeState& n = model_.nodes;
  const ElementState& e = model_.elements;
  const std::size_t nodes = bytesOf(n.x0) + bytesOf(n.x) + bytesOf(n.v) + bytesOf(n.f) +
                            bytesOf(n.mass) + bytesOf(n.fixed) + bytesOf(n.fixed_velocity) +
                            bytesOf(n.body) + bytesOf(model_.node_tags) +
                            bytesOf(model_.mesh_node) + bytesOf(model_.impactor_nodes);
  const std::size_t elements =
      bytesOf(e.nodes) + bytesOf(e.material) + bytesOf(e.body) + bytesOf(e.ply) +
      bytesOf(e.inv_ref) + bytesOf(e.area0) + bytesOf(e.stress) + bytesOf(e.strain_energy) +
      bytesOf(e.nodal_force) + bytesOf(e.history) + bytesOf(e.history_slot) +
      bytesOf(model_.element_tags) + bytesOf(model_.element_mass) + bytesOf(model_.contact_active) +
      bytesOf(model_.contact_group) + bytesOf(model_.contact_penalty) +
      bytesOf(model_.self_contact) + bytesOf(model_.released_offsets) +
      bytesOf(model_.released_partners);
  const std::size_t incidence =
      bytesOf(model_.incidence.offsets) + bytesOf(model_.incidence.entries) +
      bytesOf(model_.joint_incidence.offsets) + bytesOf(model_.joint_incidence.entries);
  const JointState& j = model_.joints;
  const std::size_t joints =
      bytesOf(j.nodes) + bytesOf(j.elements) + bytesOf(j.material) + bytesOf(j.length0) +
      bytesOf(j.strength) + bytesOf(j.damage) + bytesOf(j.last_separation) +
      bytesOf(j.viscous_force) + bytesOf(j.stored) + bytesOf(j.dissipated) +
      bytesOf(j.nodal_force) + bytesOf(j.broken) + bytesOf(j.mode) + bytesOf(j.break_time) +
      bytesOf(j.friction) + bytesOf(j.stick) + bytesOf(j.facet) + bytesOf(j.activation);
  const FacetTopology& f = model_.facets;
  const std::size_t facets = bytesOf(f.element_a) + bytesOf(f.element_b) + bytesOf(f.local_a) +
                             bytesOf(f.local_b) + bytesOf(f.of_element) +
                             bytesOf(model_.facet_material) + bytesOf(model_.facet_strength) +
                             bytesOf(model_.facet_joint) + bytesOf(model_.vertex_fans.offsets) +
                             bytesOf(model_.vertex_fans.entries);
  const ContactPhase::Memory contact = contact_.memory();
  return {{"nodes", nodes},
          {"elements", elements},
          {"incidence", incidence},
          {"contact couples", contact.couples},
          {"contact detection", contact.detection},
          {"contact other", contact.rest},
          {"facets", facets},
          {"joints", joints},
          {"fracture phase", fracture_.memoryBytes()},
          {"integrator", integrator_.memoryBytes()}};
}

std::size_t Simulation::memoryBytes() const {
  std::size_t b = 0;
  for (const auto& [part, bytes] : memoryParts()) b += bytes;
  return b;
}

void Simulation::contactForce(std::vector<double>& out) const {
  contact_.nodalForces(model_.nodes.count(), out);
}

ImpactorSample Simulation::impactorSample() const {
  ImpactorSample s;
  s.time = time_;
  const NodeState& n = model_.nodes;
  double m = 0.0;
  for (std::int32_t k : model_.impactor_nodes) {
    const std::int32_t slot = contact_.slots()[static_cast<std::size_t>(k)];
    for (int d = 0; d < 2; ++d) {
      if (slot >= 0) s.force[d] += contact_.slotForces()[2 * static_cast<std::size_t>(slot) + d];
      s.position[d] += n.mass[k] * n.x[2 * k + d];
      s.velocity[d] += n.mass[k] * n.v[2 * k + d];
    }
    m += n.mass[k];
  }
  if (m > 0.0) {
    for (int d = 0; d < 2; ++d) {
      s.position[d] /= m;
      s.velocity[d] /= m;
    }
  }
  s.mean_force[0] = last_means_.mean_force[0];
  s.mean_force[1] = last_means_.mean_force[1];
  s.contact_half_width = last_means_.contact_half_width;
  return s;
}

ImpactorSample Simulation::takeImpactorSample() {
  contact_.takeImpactMeans(last_means_);
  return impactorSample();
}

}  // namespace fdem::solver
