// The node pass of the step and the rigid impactor's motion (PHYSICS.md section 1,
// docs/theory.md "Time integration").
#include "fdem/solver/step/integration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace fdem::solver {

namespace {
template <class T>
std::size_t bytesOf(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}
}  // namespace

NodeIntegrator::NodeIntegrator(const SolverModel& model) {
  for (const BodyInfo& b : model.bodies)
    rigid_impactor_ = rigid_impactor_ || (b.rigid && b.is_impactor);
  rigid_node_.assign(model.nodes.count(), 0);
  if (rigid_impactor_) {
    for (std::int32_t k : model.impactor_nodes) rigid_node_[k] = 1;
  }
  x_prev_ = model.nodes.x;
  if (rigid_impactor_) impactor_v_prev_.assign(2 * model.impactor_nodes.size(), 0.0);
}

void NodeIntegrator::addNodes(const SolverModel& model, std::span<const std::int32_t> source) {
  const std::size_t first = rigid_node_.size();
  resizeGrowing(rigid_node_, model.nodes.count());
  resizeGrowing(x_prev_, 2 * model.nodes.count());
  for (std::size_t k = 0; k < source.size(); ++k) {
    const auto from = static_cast<std::size_t>(source[k]);
    for (int d = 0; d < 2; ++d) x_prev_[2 * (first + k) + d] = x_prev_[2 * from + d];
  }
}

std::size_t NodeIntegrator::memoryBytes() const {
  return bytesOf(x_prev_) + bytesOf(impactor_v_prev_) + bytesOf(rigid_node_);
}

void NodeIntegrator::advance(SolverModel& model, double dt,
                             std::span<const std::int32_t> contact_slot_span,
                             std::span<const double> contact_force_span, bool book, bool initial,
                             EnergyLedger& ledger, PhaseTimers* timers) {
  // One pass over the nodes does what a step needs of them: gather the element and joint forces
  // (in the incidence order, so the sums do not depend on the thread count) and the contact
  // forces, book the work of gravity and of the driven dofs' reactions over [t_{n-1}, t_n]
  // (trapezoidal rule; the kernels book their own forces' work), keep the old state, update
  // velocity and position, and sum the kinetic energy and the largest speed; the strain energy is
  // summed in the same parallel region. Sums run over 64 fixed blocks: the same bits on any
  // number of threads.
  ScopedPhase phase(timers, "advance_nodes");
  NodeState& n = model.nodes;
  for (std::size_t a = 0; rigid_impactor_ && a < model.impactor_nodes.size(); ++a) {
    const auto k = static_cast<std::size_t>(model.impactor_nodes[a]);
    impactor_v_prev_[2 * a] = n.v[2 * k];
    impactor_v_prev_[2 * a + 1] = n.v[2 * k + 1];
  }
  const ElementState& el = model.elements;
  const double gravity[2] = {model.gravity[0], model.gravity[1]};
  constexpr std::ptrdiff_t kBlocks = 64;
  enum { kKinetic, kSpeed2, kExternal, kReaction, kStrain, kNonFinite, kSums };
  std::array<std::array<double, kSums>, kBlocks> part{};
  const auto nodes = static_cast<std::ptrdiff_t>(n.count());
  const auto elements = static_cast<std::ptrdiff_t>(el.count());
  const std::int32_t* offsets = model.incidence.offsets.data();
  const std::int32_t* entries = model.incidence.entries.data();
  const double* nodal_force = el.nodal_force.data();
  const bool joints = model.joints.count() > 0;
  const std::int32_t* joint_offsets = joints ? model.joint_incidence.offsets.data() : nullptr;
  const std::int32_t* joint_entries = joints ? model.joint_incidence.entries.data() : nullptr;
  const double* joint_force = joints ? model.joints.nodal_force.data() : nullptr;
  const std::int32_t* contact_slot = contact_slot_span.data();
  const double* contact_force = contact_force_span.data();
#pragma omp parallel if (n.count() >= kParallelThreshold)
  {
#pragma omp for schedule(static)
    for (std::ptrdiff_t b = 0; b < kBlocks; ++b) {
      std::array<double, kSums> sum{};
      for (std::ptrdiff_t k = nodes * b / kBlocks; k < nodes * (b + 1) / kBlocks; ++k) {
        const auto node = static_cast<std::size_t>(k);
        double gathered[2] = {0.0, 0.0};
        for (std::int32_t j = offsets[node]; j < offsets[node + 1]; ++j) {
          gathered[0] += nodal_force[2 * entries[j]];
          gathered[1] += nodal_force[2 * entries[j] + 1];
        }
        double joint_gathered[2] = {0.0, 0.0};
        if (joints) {
          for (std::int32_t j = joint_offsets[node]; j < joint_offsets[node + 1]; ++j) {
            joint_gathered[0] += joint_force[2 * joint_entries[j]];
            joint_gathered[1] += joint_force[2 * joint_entries[j] + 1];
          }
        }
        const std::int32_t slot = contact_slot[node];
        double v2 = 0.0, s2 = 0.0;
        for (std::size_t d = 0; d < 2; ++d) {
          const std::size_t i = 2 * node + d;
          // Gravity is the only external load: m g, the same at every step.
          const double external = n.mass[node] * gravity[d];
          const double contact = slot >= 0 ? contact_force[2 * slot + d] : 0.0;
          const double total = gathered[d] + joint_gathered[d] + contact + external;
          if (book) {
            const double dx = n.x[i] - x_prev_[i];
            sum[kExternal] += dx * 2.0 * external;
            // A driven dof's reaction balances the other forces on it (R = -f): external work.
            if (n.fixed[i] && n.fixed_velocity[i] != 0.0) sum[kReaction] += dx * (n.f[i] + total);
          }
          const double v_old = n.v[i];
          double v_new = v_old;
          if (n.fixed[i]) {
            v_new = n.fixed_velocity[i];
          } else if (n.mass[node] > 0.0) {
            v_new += dt * total / n.mass[node];
          }
          const double x_new = n.x[i] + dt * v_new;
          x_prev_[i] = n.x[i];
          // A dof that would go non-finite keeps its state, marked by a NaN force, so that the
          // step can be undone (step() stops the run).
          if (!std::isfinite(x_new) || !std::isfinite(total)) {
            n.f[i] = std::numeric_limits<double>::quiet_NaN();
            sum[kNonFinite] += 1.0;
            continue;
          }
          n.f[i] = total;
          n.v[i] = v_new;
          n.x[i] = x_new;
          const double v_full = 0.5 * (v_old + v_new);
          v2 += v_full * v_full;
          s2 += v_new * v_new;
        }
        if (rigid_node_[node]) continue;  // moved and counted after the pass
        sum[kKinetic] += 0.5 * n.mass[node] * v2;
        sum[kSpeed2] = std::max(sum[kSpeed2], s2);
      }
      for (int q = 0; q < kSums; ++q) part[static_cast<std::size_t>(b)][q] = sum[q];
    }
#pragma omp for schedule(static)
    for (std::ptrdiff_t b = 0; b < kBlocks; ++b) {
      double strain = 0.0;
      for (std::ptrdiff_t e = elements * b / kBlocks; e < elements * (b + 1) / kBlocks; ++e)
        strain += el.strain_energy[static_cast<std::size_t>(e)];
      part[static_cast<std::size_t>(b)][kStrain] = strain;
    }
  }
  std::array<double, kSums> total{};
  for (const auto& p : part) {
    for (int q = 0; q < kSums; ++q)
      total[q] = q == kSpeed2 ? std::max(total[q], p[q]) : total[q] + p[q];
  }
  ledger.external_work += 0.5 * total[kExternal];
  ledger.external_work -= 0.5 * total[kReaction];
  ledger.strain = total[kStrain];
  non_finite_dofs_ = static_cast<std::size_t>(total[kNonFinite]);
  double ke = total[kKinetic], vmax2 = total[kSpeed2];
  if (rigid_impactor_) {
    moveRigidImpactor(model, dt, initial);
    for (std::size_t a = 0; a < model.impactor_nodes.size(); ++a) {
      const std::int32_t k = model.impactor_nodes[a];
      double v2 = 0.0, s2 = 0.0;
      for (int d = 0; d < 2; ++d) {
        const double v_full = 0.5 * (impactor_v_prev_[2 * a + d] + n.v[2 * k + d]);
        v2 += v_full * v_full;
        s2 += n.v[2 * k + d] * n.v[2 * k + d];
      }
      ke += 0.5 * n.mass[k] * v2;
      vmax2 = std::max(vmax2, s2);
    }
  }
  ledger.kinetic = ke;
  max_speed_ = std::sqrt(vmax2);
}

void NodeIntegrator::moveRigidImpactor(SolverModel& model, double dt, bool initial) {
  // Translation of the centre of mass and rotation about it from the sums of the nodes' forces
  // and moments (lumped masses); positions are rotated exactly, so the body stays rigid.
  NodeState& n = model.nodes;
  double m = 0, c[2] = {0, 0}, f[2] = {0, 0};
  for (std::int32_t k : model.impactor_nodes) {
    m += n.mass[k];
    for (int d = 0; d < 2; ++d) {
      c[d] += n.mass[k] * x_prev_[2 * k + d];
      f[d] += n.f[2 * k + d];
    }
  }
  c[0] /= m;
  c[1] /= m;
  double inertia = 0, torque = 0;
  for (std::int32_t k : model.impactor_nodes) {
    const double rx = x_prev_[2 * k] - c[0], ry = x_prev_[2 * k + 1] - c[1];
    inertia += n.mass[k] * (rx * rx + ry * ry);
    torque += rx * n.f[2 * k + 1] - ry * n.f[2 * k];
  }
  if (initial) {  // the initial motion: the mean velocity and spin of the nodes
    double p[2] = {0, 0}, l = 0;
    for (std::size_t a = 0; a < model.impactor_nodes.size(); ++a) {
      const std::int32_t k = model.impactor_nodes[a];
      const double rx = x_prev_[2 * k] - c[0], ry = x_prev_[2 * k + 1] - c[1];
      const double* v = &impactor_v_prev_[2 * a];
      p[0] += n.mass[k] * v[0];
      p[1] += n.mass[k] * v[1];
      l += n.mass[k] * (rx * v[1] - ry * v[0]);
    }
    rigid_velocity_[0] = p[0] / m;
    rigid_velocity_[1] = p[1] / m;
    rigid_spin_ = inertia > 0 ? l / inertia : 0.0;
  }
  rigid_velocity_[0] += dt * f[0] / m;
  rigid_velocity_[1] += dt * f[1] / m;
  if (inertia > 0) rigid_spin_ += dt * torque / inertia;
  const double cos_a = std::cos(rigid_spin_ * dt), sin_a = std::sin(rigid_spin_ * dt);
  for (std::int32_t k : model.impactor_nodes) {
    const double rx = x_prev_[2 * k] - c[0], ry = x_prev_[2 * k + 1] - c[1];
    const double qx = cos_a * rx - sin_a * ry, qy = sin_a * rx + cos_a * ry;
    n.x[2 * k] = c[0] + dt * rigid_velocity_[0] + qx;
    n.x[2 * k + 1] = c[1] + dt * rigid_velocity_[1] + qy;
    n.v[2 * k] = (n.x[2 * k] - x_prev_[2 * k]) / dt;
    n.v[2 * k + 1] = (n.x[2 * k + 1] - x_prev_[2 * k + 1]) / dt;
  }
}

std::string NodeIntegrator::undoNonFiniteStep(SolverModel& model, double dt) const {
  // The dofs that would have gone non-finite kept their state in the pass (their force is NaN);
  // the others are moved back: positions exactly, velocities by undoing the update from the
  // force it used (to round-off), the rigid impactor's from its copy.
  NodeState& n = model.nodes;
  std::size_t first_bad = n.v.size();
  for (std::size_t i = 0; i < n.v.size() && first_bad == n.v.size(); ++i)
    if (!std::isfinite(n.f[i])) first_bad = i;
  for (std::size_t i = 0; i < n.v.size() && first_bad == n.v.size(); ++i)
    if (!std::isfinite(n.v[i]) || !std::isfinite(n.x[i])) first_bad = i;
  for (std::size_t i = 0; i < n.v.size(); ++i) {
    if (!std::isfinite(n.f[i])) continue;
    n.x[i] = x_prev_[i];
    const std::size_t node = i / 2;
    if (!n.fixed[i] && n.mass[node] > 0.0) n.v[i] -= dt * n.f[i] / n.mass[node];
  }
  for (std::size_t a = 0; a < model.impactor_nodes.size(); ++a) {
    const auto k = static_cast<std::size_t>(model.impactor_nodes[a]);
    if (!rigid_node_[k]) continue;
    for (std::size_t d = 0; d < 2; ++d) {
      n.x[2 * k + d] = x_prev_[2 * k + d];
      n.v[2 * k + d] = impactor_v_prev_[2 * a + d];
    }
  }
  const std::size_t node = first_bad < n.v.size() ? first_bad / 2 : 0;
  return fmt::format("node {} (body '{}') got a non-finite force or velocity", model.nodeTag(node),
                     model.bodies[model.nodes.body[node]].name);
}

}  // namespace fdem::solver
