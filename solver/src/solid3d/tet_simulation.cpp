// The 3D core's step: contact detection on demand, element forces (with their work), their
// gather, the contact forces, and one pass over the nodes that books the external work,
// integrates and sums the kinetic energy (docs/theory.md "Motion and time integration" and
// "Contact", PHYSICS.md sections 1, 5 and 7).
#include "fdem/solver/solid3d/tet_simulation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "fdem/solver/kernels/materials3d.hpp"

namespace fdem::solver {

namespace {

void requireSize(std::size_t got, std::size_t want, const char* what) {
  if (got != want)
    throw std::invalid_argument(
        fmt::format("TetSimulation: {} has {} values, expected {}", what, got, want));
}

}  // namespace

TetSimulation::TetSimulation(TetModel model, double dt) : model_(std::move(model)), dt_(dt) {
  if (!(dt_ > 0.0) || !std::isfinite(dt_))
    throw std::invalid_argument(fmt::format("TetSimulation: dt = {} must be positive", dt_));
  NodeState& n = model_.nodes;
  if (n.dim != 3) throw std::invalid_argument("TetSimulation: the nodes must have dim = 3");
  const std::size_t dofs = 3 * n.count();
  requireSize(n.x0.size(), dofs, "nodes.x0");
  requireSize(n.x.size(), dofs, "nodes.x");
  requireSize(n.v.size(), dofs, "nodes.v");
  requireSize(n.f.size(), dofs, "nodes.f");
  requireSize(n.fixed.size(), dofs, "nodes.fixed");
  requireSize(n.fixed_velocity.size(), dofs, "nodes.fixed_velocity");
  requireSize(model_.incidence.offsets.size(), n.count() + 1, "incidence.offsets");
  requireSize(model_.incidence.entries.size(), model_.tets.nodes.size(), "incidence.entries");
  for (std::size_t i = 0; i < dofs; ++i) {
    // Moving from t = 0: its kinetic energy is initial energy.
    if (n.fixed[i]) n.v[i] = n.fixed_velocity[i];
  }
  rigid_node_.assign(n.count(), 0);
  for (std::int32_t k : model_.rigid_nodes) {
    if (k < 0 || static_cast<std::size_t>(k) >= n.count())
      throw std::invalid_argument(fmt::format("TetSimulation: rigid node {} is not a node", k));
    rigid_node_[static_cast<std::size_t>(k)] = 1;
  }
  const TetState& tets = model_.tets;
  for (std::size_t e = 0; e < tets.count(); ++e) {
    if (model_.laws[static_cast<std::size_t>(tets.material[e])].kind != LawKind::Rigid) continue;
    for (std::size_t k = 0; k < 4; ++k)
      if (!rigid_node_[static_cast<std::size_t>(tets.nodes[4 * e + k])])
        throw std::invalid_argument(fmt::format(
            "TetSimulation: tetrahedron {} has a rigid law but node {} is not the rigid body's "
            "(setRigidBody)",
            e, tets.nodes[4 * e + k]));
  }
  rigid_ = TetRigidBody(n, model_.rigid_nodes);  // sets its nodes' v to the rigid motion
  x_prev_ = n.x;  // the first step books no work: it moves nothing before its forces
  internal_force_.assign(dofs, 0.0);
  if (rigid_.enabled()) {
    double free_kinetic = 0.0;
    for (std::size_t k = 0; k < n.count(); ++k)
      if (!rigid_node_[k])
        for (std::size_t d = 0; d < 3; ++d)
          free_kinetic += 0.5 * n.mass[k] * n.v[3 * k + d] * n.v[3 * k + d];
    ledger_.kinetic = free_kinetic + rigid_.kineticEnergy();
  } else {
    ledger_.kinetic = kineticEnergy(n.mass, n.v, n.v, 3);
  }
  // A model that starts deformed stores energy that the material's work since t = 0 does not
  // include: booked as done on it before the start, so internal_work - strain stays the
  // dissipation (energy.hpp).
  ledger_.strain = tetStrainEnergy(model_.tets, model_.laws, model_.nodes.x);
  ledger_.internal_work = ledger_.strain;
  ledger_.initial_total = ledger_.kinetic + ledger_.strain;
}

TetSimulation::TetSimulation(TetModel model, double dt, TetContactSettings contact)
    : TetSimulation(std::move(model), dt) {
  contact_ = TetContact(model_, std::move(contact));
}

TetSimulation::TetSimulation(TetModel model, double dt, TetContactSettings contact,
                             TetFractureSettings fracture, double stable_dt)
    : TetSimulation(std::move(model), dt) {
  fracture_ = TetFracture(model_, std::move(fracture));
  stable_dt_ = stable_dt;
  if (contact.contact_group.empty()) return;
  contact_ = TetContact(model_, std::move(contact));
  contact_.setCrackContact(fracture_.selfContact(), fracture_.partnerOffsets(),
                           fracture_.partners());
}

void TetSimulation::addNodes(std::span<const std::int32_t> sources) {
  const std::size_t count = model_.nodes.count();
  const std::size_t first = count - sources.size();
  resizeGrowing(x_prev_, 3 * count);
  resizeGrowing(internal_force_, 3 * count);
  resizeGrowing(rigid_node_, count);  // cracks open in deformable bodies only
  for (std::size_t k = 0; k < sources.size(); ++k)
    for (std::size_t d = 0; d < 3; ++d)
      x_prev_[3 * (first + k) + d] = x_prev_[3 * static_cast<std::size_t>(sources[k]) + d];
  contact_.nodesChanged(model_);
}

std::optional<TetStopReason> TetSimulation::step() {
  // The step as its verbs: the last contact forces' work over the step that just moved the
  // nodes, detection if the buffer is used up (or the search set changed), element stress and
  // forces at x_n (and their work over the last step), the facets that open under that stress
  // (nodes duplicated), the forces' sum per node, the joints' forces, the contact forces at x_n
  // (and their work), the node pass (external work, central differences, kinetic energy), the
  // buffer's use.
  if (contact_.enabled()) {
    contact_.bookWork(model_.tets.nodes, model_.nodes.x, x_prev_, ledger_);
    contact_.detectIfNeeded(model_, first_step_, &timers_);
  }
  const TetForceParams params{model_.laws, dt_, x_prev_};
  const ElementForceReport report =
      computeTetForces(params, model_.nodes.x, model_.nodes.v, model_.tets, &timers_);
  ledger_.internal_work -= report.work;
  if (report.first_inverted >= 0)
    return invertedStop(report.first_inverted, report.inverted_jacobian);
  if (fracture_.enabled()) {
    if (fracture_.activate(model_, dt_, stable_dt_, ledger_, &timers_))
      addNodes(fracture_.newNodeSources());
    contact_.addActive(fracture_.crackedTets());
  }
  gatherTetForces(model_.incidence, model_.tets.nodal_force, internal_force_, &timers_);
  if (fracture_.enabled() &&
      fracture_.computeForces(model_, time_, x_prev_, internal_force_, ledger_, &timers_))
    contact_.partnersChanged();
  if (contact_.enabled()) contact_.computeForces(model_, dt_, x_prev_, ledger_, &timers_);
  if (advanceNodes() > 0 || !std::isfinite(ledger_.kinetic)) return undoNonFiniteStep();
  first_step_ = false;
  time_ += dt_;
  ++steps_;
  if (contact_.searching()) {
    // Two nodes approaching at v close a gap by 2 v dt in a step (as 2D, simulation.cpp).
    const double moved = 2.0 * dt_ * max_speed_;
    contact_.addMotion(moved);
    if (moved > contact_.buffer())
      return TetStopReason{fmt::format(
          "nodes moved {:.3g} m closer in one step at t = {:.6g} s, more than the contact buffer "
          "{:.3g} m: the contact search cannot keep up (raise solver.contact.buffer, or the step "
          "is unstable)",
          moved, time_, contact_.buffer())};
  }
  return std::nullopt;
}

std::size_t TetSimulation::advanceNodes() {
  // Over 64 fixed blocks of nodes, each block's sums kept apart and joined in block order: the
  // same bits on any number of threads (parallel.hpp). Work of gravity and of the driven dofs'
  // reactions over [t_{n-1}, t_n] by the trapezoidal rule (the kernel books its forces' own);
  // kinetic energy at t_n from the mean of the half-step velocities (energy.hpp). The rigid
  // body's nodes get their total force here and move after the pass, as one body.
  ScopedPhase phase(&timers_, "tet_advance_nodes");
  NodeState& n = model_.nodes;
  const std::array<double, 3> gravity = model_.gravity;
  enum { kKinetic, kExternal, kReaction, kNonFinite, kSums };
  std::array<std::array<double, kSums>, kFixedBlocks> part{};
  std::array<double, kFixedBlocks> fastest{};  // largest v^2 of each block
  const double dt = dt_;
  const double* internal = internal_force_.data();
  const double* mass = n.mass.data();
  const std::uint8_t* fixed = n.fixed.data();
  const double* fixed_velocity = n.fixed_velocity.data();
  double* x = n.x.data();
  double* v = n.v.data();
  double* f = n.f.data();
  double* x_prev = x_prev_.data();
  // Contact forces on their nodes' slots, added only where a slot is (bitwise the elastic pass
  // elsewhere).
  const std::int32_t* slot = contact_.enabled() ? contact_.slots().data() : nullptr;
  const double* contact = contact_.slotForces().data();
  const std::uint8_t* rigid = rigid_node_.data();
  forEachBlock(n.count(), [&](std::size_t b, std::ptrdiff_t lo, std::ptrdiff_t hi) {
    std::array<double, kSums> sum{};
    double block_fastest = 0.0;
    for (std::ptrdiff_t k = lo; k < hi; ++k) {
      const auto node = static_cast<std::size_t>(k);
      const double m = mass[node];
      const std::int32_t s = slot != nullptr ? slot[node] : -1;
      double v2 = 0.0, speed2 = 0.0;
      for (std::size_t d = 0; d < 3; ++d) {
        const std::size_t i = 3 * node + d;
        const double external = m * gravity[d];
        double total = internal[i];
        if (s >= 0) total += contact[3 * static_cast<std::size_t>(s) + d];
        total += external;
        const double dx = x[i] - x_prev[i];
        sum[kExternal] += dx * external;  // the same m g at both ends of the step
        // A held dof's reaction balances the other forces on it (R = -f): external work, by the
        // trapezoid of the last step's total force and this one's. Still dofs have dx = 0.
        if (fixed[i]) sum[kReaction] += dx * (f[i] + total);
        if (rigid[node]) {  // moved with its body after the pass
          x_prev[i] = x[i];
          f[i] = std::isfinite(total) ? total : std::numeric_limits<double>::quiet_NaN();
          if (!std::isfinite(total)) sum[kNonFinite] += 1.0;
          continue;
        }
        const double v_old = v[i];
        double v_new = v_old;
        if (fixed[i]) {
          v_new = fixed_velocity[i];
        } else if (m > 0.0) {
          v_new += dt * total / m;
        }
        const double x_new = x[i] + dt * v_new;
        x_prev[i] = x[i];
        // A dof that would go non-finite keeps its state, marked by a NaN force, so that the step
        // can be undone.
        if (!std::isfinite(x_new) || !std::isfinite(total)) {
          f[i] = std::numeric_limits<double>::quiet_NaN();
          sum[kNonFinite] += 1.0;
          continue;
        }
        f[i] = total;
        v[i] = v_new;
        x[i] = x_new;
        const double v_full = 0.5 * (v_old + v_new);
        v2 += v_full * v_full;
        speed2 += v_new * v_new;
      }
      sum[kKinetic] += 0.5 * m * v2;
      block_fastest = std::max(block_fastest, speed2);
    }
    part[b] = sum;
    fastest[b] = block_fastest;
  });
  std::array<double, kSums> total{};
  for (const auto& p : part)
    for (int q = 0; q < kSums; ++q) total[q] += p[q];
  ledger_.external_work += total[kExternal] - 0.5 * total[kReaction];
  ledger_.kinetic = total[kKinetic];
  double fastest_all = 0.0;
  for (double f2 : fastest) fastest_all = std::max(fastest_all, f2);
  if (rigid_.enabled()) {
    // Refused (nothing moved) when its summed force or moment is not finite: the pass counted it.
    if (rigid_.advance(n, dt)) {
      ledger_.kinetic += rigid_.kineticEnergy();
      fastest_all = std::max(fastest_all, rigid_.largestSpeedSquared());
    }
  }
  max_speed_ = std::sqrt(fastest_all);
  const TetState& tets = model_.tets;
  ledger_.strain = parallelSum(tets.count(), [&](std::size_t e) { return tets.strain_energy[e]; });
  return static_cast<std::size_t>(total[kNonFinite]);
}

std::optional<TetStopReason> TetSimulation::undoNonFiniteStep() {
  // The dofs that would have gone non-finite kept their state in the pass (their force is NaN);
  // the others are moved back: positions exactly, velocities by undoing the update from the
  // force it used; the rigid body's motion and its nodes' velocities from its copies.
  NodeState& n = model_.nodes;
  std::size_t first_bad = n.v.size();
  for (std::size_t i = 0; i < n.v.size() && first_bad == n.v.size(); ++i)
    if (!std::isfinite(n.f[i]) || !std::isfinite(n.v[i])) first_bad = i;
  for (std::size_t i = 0; i < n.v.size(); ++i) {
    if (!std::isfinite(n.f[i])) continue;
    n.x[i] = x_prev_[i];
    const double m = n.mass[i / 3];
    if (!n.fixed[i] && !rigid_node_[i / 3] && m > 0.0) n.v[i] -= dt_ * n.f[i] / m;
  }
  if (rigid_.enabled()) {
    for (std::int32_t k : rigid_.nodes())
      for (std::size_t d = 0; d < 3; ++d)
        n.x[3 * static_cast<std::size_t>(k) + d] = x_prev_[3 * static_cast<std::size_t>(k) + d];
    rigid_.undo(n);
  }
  const std::size_t node = first_bad < n.v.size() ? first_bad / 3 : 0;
  return TetStopReason{fmt::format(
      "node {} (at x = {:.6g}, y = {:.6g}, z = {:.6g} m) got a non-finite force or velocity at "
      "t = {:.6g} s: the time step is too large for the mesh, or the state was already bad",
      node, n.x[3 * node], n.x[3 * node + 1], n.x[3 * node + 2], time_)};
}

std::optional<TetStopReason> TetSimulation::invertedStop(std::int64_t tet, double jacobian) const {
  const auto e = static_cast<std::size_t>(tet);
  const TetState& tets = model_.tets;
  const NodeState& n = model_.nodes;
  double centre[3] = {0.0, 0.0, 0.0}, fastest = 0.0;
  for (int k = 0; k < 4; ++k) {
    const auto a = static_cast<std::size_t>(tets.nodes[4 * e + static_cast<std::size_t>(k)]);
    for (std::size_t d = 0; d < 3; ++d) centre[d] += 0.25 * n.x[3 * a + d];
    fastest =
        std::max(fastest, std::sqrt(n.v[3 * a] * n.v[3 * a] + n.v[3 * a + 1] * n.v[3 * a + 1] +
                                    n.v[3 * a + 2] * n.v[3 * a + 2]));
  }
  return TetStopReason{fmt::format(
      "tetrahedron {} (body {}{}) inverted or lost its stress (J = {:.3g}) at t = {:.6g} s, at "
      "x = {:.6g}, y = {:.6g}, z = {:.6g} m, its fastest corner at {:.3g} m/s: the time step is "
      "too large for what happens there, or the material too soft for the load",
      e, tets.body[e], tets.ply[e] >= 0 ? fmt::format(", ply {}", tets.ply[e]) : "", jacobian,
      time_, centre[0], centre[1], centre[2], fastest)};
}

}  // namespace fdem::solver
