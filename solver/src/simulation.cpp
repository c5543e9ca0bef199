// The time loop of the explicit solver and the run driver around it (output times, progress,
// stop conditions, run.json).
#include "fdem/solver/simulation.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "fdem/common/error.hpp"
#include "fdem/common/log.hpp"
#include "fdem/solver/kernels/element_forces.hpp"

namespace fdem::solver {

SimulationSettings settingsFor(const Scene& scene, const SolverModel& model,
                               StableStep* limit_out) {
  SimulationSettings s;
  const StableStep limit = stableTimeStep(model, scene.solver.contact.penalty_factor);
  if (limit_out) *limit_out = limit;
  if (!std::isfinite(limit.dt))
    throw InputError(
        InputLocation{scene.file, "materials", 0, 0}, "",
        "at least one deformable body (every element is rigid: no time step can be computed)");
  if (scene.solver.time_step) {
    if (*scene.solver.time_step > limit.dt && !scene.solver.force_time_step)
      throw InputError(
          InputLocation{scene.file, "solver.time_step", 0, 0},
          formatQuantity(*scene.solver.time_step, dim::kTime),
          fmt::format("a step no larger than the stable limit {} (element {}); set "
                      "solver.force_time_step: true to run anyway",
                      formatQuantity(limit.dt, dim::kTime),
                      model.element_tags.empty() ? limit.controlling_element
                                                 : model.element_tags[limit.controlling_element]));
    s.dt = *scene.solver.time_step;
  } else {
    s.dt = scene.solver.time_step_safety * limit.dt;
  }
  s.end_time = scene.solver.end_time;
  s.output_interval = scene.solver.output_interval;
  s.energy_tolerance = scene.solver.energy_tolerance;
  if (scene.solver.contact.buffer > 0.0) {
    s.contact_buffer = scene.solver.contact.buffer;
  } else {
    // A tenth of the smallest contact element: couples stay valid for many steps, and the
    // candidate list stays short.
    double h = std::numeric_limits<double>::infinity();
    for (std::int32_t e : model.contact_active) h = std::min(h, std::sqrt(model.elements.area0[e]));
    s.contact_buffer = std::isfinite(h) ? 0.1 * h : 0.0;
  }
  return s;
}

Simulation::Simulation(SolverModel model, SimulationSettings settings)
    : model_(std::move(model)), settings_(settings) {
  const std::size_t ndof = model_.nodes.x.size();
  for (auto* a :
       {&f_internal_prev_, &f_contact_n_, &f_contact_n_prev_, &f_contact_t_, &f_contact_t_prev_})
    a->assign(ndof, 0.0);
  NodeState& nodes = model_.nodes;
  for (std::size_t i = 0; i < nodes.v.size(); ++i) {
    if (!nodes.fixed[i]) continue;
    nodes.v[i] =
        nodes.fixed_velocity[i];  // moving from t = 0: its kinetic energy is initial energy
  }
  for (const BodyInfo& b : model_.bodies)
    rigid_impactor_ = rigid_impactor_ || (b.rigid && b.is_impactor);
  rigid_node_.assign(nodes.count(), 0);
  if (rigid_impactor_) {
    for (std::int32_t k : model_.impactor_nodes) rigid_node_[k] = 1;
  }
  x_prev_ = model_.nodes.x;
  v_prev_ = model_.nodes.v;
  if (model_.joints.count() > 0) {
    f_joint_prev_.assign(ndof, 0.0);
    for (std::size_t j = 0; j < model_.joints.count(); ++j)
      broken_joints_ += model_.joints.broken[j];
  }
  ledger_.kinetic = kineticEnergy(model_.nodes.mass, model_.nodes.v, model_.nodes.v, 2);
  ledger_.initial_total = ledger_.kinetic;
}

void Simulation::detectContactIfNeeded() {
  if (model_.contact_active.empty()) return;
  if (!first_step_ && !redetect_ && motion_since_detection_ < settings_.contact_buffer) return;
  ScopedPhase phase(&timers_, "contact_detection");
  DetectionInput in{model_.nodes.x,       model_.elements.nodes,    model_.contact_active,
                    model_.contact_group, settings_.contact_buffer, model_.self_contact,
                    model_.mesh_node,     model_.released_offsets,  model_.released_partners};
  detector_.detect(in, new_couples_);
  remapHistory(couples_, history_, new_couples_, new_history_);
  std::swap(couples_, new_couples_);
  std::swap(history_, new_history_);
  couple_forces_.resize(couples_.size());
  motion_since_detection_ = 0.0;
  redetect_ = false;
  ++detections_;
}

std::optional<StopReason> Simulation::computeInternalForces() {
  ElementForceParams params{model_.laws, model_.plane, model_.depth, settings_.dt};
  const ElementForceReport report =
      computeElementForces(params, model_.nodes.x, model_.nodes.v, model_.elements, &timers_);
  if (report.first_inverted >= 0) {
    const auto e = static_cast<std::size_t>(report.first_inverted);
    const int ply = model_.elements.ply[e];
    return StopReason{fmt::format(
        "element {} (body '{}'{}) inverted or lost its stress (J = {:.3g}) at t = {}: the time "
        "step is too "
        "large for what happens there, or the material is too soft for this impact",
        model_.element_tags.empty() ? e : model_.element_tags[e],
        model_.bodies[model_.elements.body[e]].name, ply >= 0 ? fmt::format(", ply {}", ply) : "",
        report.inverted_jacobian, formatQuantity(time_, dim::kTime))};
  }
  if (model_.joints.count() > 0) {
    const JointForceParams jp{model_.joint_materials, model_.depth, time_, model_.friction};
    const JointForceReport joints = computeJointForces(jp, model_.nodes.x, model_.joints, &timers_);
    ledger_.joint_stored = joints.stored;
    ledger_.fracture = joints.dissipated;
    ledger_.joint_friction = joints.friction;
    broken_joints_ += joints.newly_broken;
    if (joints.newly_released > 0) releaseJoints();
  }
  return std::nullopt;
}

void Simulation::releaseJoints() {
  // A released joint's two elements may pair in general contact from the next detection on.
  JointState& j = model_.joints;
  for (std::size_t k = 0; k < j.count(); ++k) {
    if (j.broken[k] != 2) continue;
    const std::int32_t a = j.elements[2 * k], b = j.elements[2 * k + 1];
    for (auto [self, other] : {std::pair{a, b}, std::pair{b, a}}) {
      const auto e = static_cast<std::size_t>(self);
      bool listed = false;
      std::int32_t free_slot = -1;
      for (std::int32_t q = model_.released_offsets[e]; q < model_.released_offsets[e + 1]; ++q) {
        const std::int32_t p = model_.released_partners[static_cast<std::size_t>(q)];
        listed = listed || p == other;
        if (p < 0 && free_slot < 0) free_slot = q;
      }
      if (!listed && free_slot >= 0)
        model_.released_partners[static_cast<std::size_t>(free_slot)] = other;
    }
  }
  redetect_ = true;
}

void Simulation::computeContact() {
  std::fill(f_contact_n_.begin(), f_contact_n_.end(), 0.0);
  std::fill(f_contact_t_.begin(), f_contact_t_.end(), 0.0);
  if (couples_.empty()) return;
  ContactParams params{model_.contact_penalty, model_.friction, settings_.tangential_penalty_ratio,
                       settings_.dt};
  computeContactForces(params, model_.nodes.x, model_.nodes.v, model_.elements.nodes, couples_,
                       history_, couple_forces_, &timers_);
  // Scatter in couple order: a fixed order, so the sums do not depend on the thread count.
  ScopedPhase phase(&timers_, "contact_scatter");
  const std::int32_t* en = model_.elements.nodes.data();
  for (std::size_t c = 0; c < couples_.size(); ++c) {
    const CoupleForces& f = couple_forces_[c];
    const std::int32_t nodes[6] = {en[3 * couples_[c].first],      en[3 * couples_[c].first + 1],
                                   en[3 * couples_[c].first + 2],  en[3 * couples_[c].second],
                                   en[3 * couples_[c].second + 1], en[3 * couples_[c].second + 2]};
    for (int k = 0; k < 6; ++k) {
      f_contact_n_[2 * nodes[k]] += f.normal[2 * k];
      f_contact_n_[2 * nodes[k] + 1] += f.normal[2 * k + 1];
      f_contact_t_[2 * nodes[k]] += f.tangential[2 * k];
      f_contact_t_[2 * nodes[k] + 1] += f.tangential[2 * k + 1];
    }
  }
}

void Simulation::advanceNodes() {
  // One pass over the nodes does what a step needs of them: gather the element forces (in the
  // incidence order, so the sums do not depend on the thread count), book the work of every force
  // over [t_{n-1}, t_n] (trapezoidal rule), keep the old state, update velocity and position, and
  // sum the kinetic energy and the largest speed; the strain energy is summed in the same
  // parallel region. Sums run over 64 fixed blocks: the same bits on any number of threads.
  ScopedPhase phase(&timers_, "advance_nodes");
  NodeState& n = model_.nodes;
  const ElementState& el = model_.elements;
  const double dt = settings_.dt;
  const double gravity[2] = {model_.gravity[0], model_.gravity[1]};
  const bool book = !first_step_;
  constexpr std::ptrdiff_t kBlocks = 64;
  enum {
    kKinetic,
    kSpeed2,
    kInternal,
    kJoint,
    kContactN,
    kContactT,
    kExternal,
    kReaction,
    kStrain,
    kSums
  };
  std::array<std::array<double, kSums>, kBlocks> part{};
  const auto nodes = static_cast<std::ptrdiff_t>(n.count());
  const auto elements = static_cast<std::ptrdiff_t>(el.count());
  const std::int32_t* offsets = model_.incidence.offsets.data();
  const std::int32_t* entries = model_.incidence.entries.data();
  const double* nodal_force = el.nodal_force.data();
  const bool joints = model_.joints.count() > 0;
  const std::int32_t* joint_offsets = joints ? model_.joint_incidence.offsets.data() : nullptr;
  const std::int32_t* joint_entries = joints ? model_.joint_incidence.entries.data() : nullptr;
  const double* joint_force = joints ? model_.joints.nodal_force.data() : nullptr;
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
        double v2 = 0.0, s2 = 0.0;
        for (std::size_t d = 0; d < 2; ++d) {
          const std::size_t i = 2 * node + d;
          // Gravity is the only external load: m g, the same at every step.
          const double external = n.mass[node] * gravity[d];
          const double total =
              gathered[d] + joint_gathered[d] + f_contact_n_[i] + f_contact_t_[i] + external;
          if (book) {
            const double dx = n.x[i] - x_prev_[i];
            sum[kInternal] += dx * (f_internal_prev_[i] + gathered[d]);
            if (joints) sum[kJoint] += dx * (f_joint_prev_[i] + joint_gathered[d]);
            sum[kContactN] += dx * (f_contact_n_prev_[i] + f_contact_n_[i]);
            sum[kContactT] += dx * (f_contact_t_prev_[i] + f_contact_t_[i]);
            sum[kExternal] += dx * 2.0 * external;
            // A driven dof's reaction balances the other forces on it (R = -f): external work.
            if (n.fixed[i] && n.fixed_velocity[i] != 0.0) sum[kReaction] += dx * (n.f[i] + total);
          }
          // This step's forces become the previous ones, in place: each dof is its own node's.
          f_internal_prev_[i] = gathered[d];
          if (joints) f_joint_prev_[i] = joint_gathered[d];
          x_prev_[i] = n.x[i];
          v_prev_[i] = n.v[i];
          n.f[i] = total;
          if (n.fixed[i]) {
            n.v[i] = n.fixed_velocity[i];
          } else if (n.mass[node] > 0.0) {
            n.v[i] += dt * total / n.mass[node];
          }
          n.x[i] += dt * n.v[i];
          const double v_full = 0.5 * (v_prev_[i] + n.v[i]);
          v2 += v_full * v_full;
          s2 += n.v[i] * n.v[i];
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
  ledger_.internal_work -= 0.5 * total[kInternal];
  ledger_.joint_work -= 0.5 * total[kJoint];
  ledger_.contact_normal_work -= 0.5 * total[kContactN];
  ledger_.contact_friction_work -= 0.5 * total[kContactT];
  ledger_.external_work += 0.5 * total[kExternal];
  ledger_.external_work -= 0.5 * total[kReaction];
  ledger_.strain = total[kStrain];
  double ke = total[kKinetic], vmax2 = total[kSpeed2];
  if (rigid_impactor_) {
    moveRigidImpactor();
    for (std::int32_t k : model_.impactor_nodes) {
      double v2 = 0.0, s2 = 0.0;
      for (int d = 0; d < 2; ++d) {
        const double v_full = 0.5 * (v_prev_[2 * k + d] + n.v[2 * k + d]);
        v2 += v_full * v_full;
        s2 += n.v[2 * k + d] * n.v[2 * k + d];
      }
      ke += 0.5 * n.mass[k] * v2;
      vmax2 = std::max(vmax2, s2);
    }
  }
  ledger_.kinetic = ke;
  max_speed_ = std::sqrt(vmax2);
}

void Simulation::moveRigidImpactor() {
  // Translation of the centre of mass and rotation about it from the sums of the nodes' forces
  // and moments (lumped masses); positions are rotated exactly, so the body stays rigid.
  NodeState& n = model_.nodes;
  const double dt = settings_.dt;
  double m = 0, c[2] = {0, 0}, f[2] = {0, 0};
  for (std::int32_t k : model_.impactor_nodes) {
    m += n.mass[k];
    for (int d = 0; d < 2; ++d) {
      c[d] += n.mass[k] * x_prev_[2 * k + d];
      f[d] += n.f[2 * k + d];
    }
  }
  c[0] /= m;
  c[1] /= m;
  double inertia = 0, torque = 0;
  for (std::int32_t k : model_.impactor_nodes) {
    const double rx = x_prev_[2 * k] - c[0], ry = x_prev_[2 * k + 1] - c[1];
    inertia += n.mass[k] * (rx * rx + ry * ry);
    torque += rx * n.f[2 * k + 1] - ry * n.f[2 * k];
  }
  if (steps_ == 0) {  // the initial motion: the mean velocity and spin of the nodes
    double p[2] = {0, 0}, l = 0;
    for (std::int32_t k : model_.impactor_nodes) {
      const double rx = x_prev_[2 * k] - c[0], ry = x_prev_[2 * k + 1] - c[1];
      p[0] += n.mass[k] * v_prev_[2 * k];
      p[1] += n.mass[k] * v_prev_[2 * k + 1];
      l += n.mass[k] * (rx * v_prev_[2 * k + 1] - ry * v_prev_[2 * k]);
    }
    rigid_velocity_[0] = p[0] / m;
    rigid_velocity_[1] = p[1] / m;
    rigid_spin_ = inertia > 0 ? l / inertia : 0.0;
  }
  rigid_velocity_[0] += dt * f[0] / m;
  rigid_velocity_[1] += dt * f[1] / m;
  if (inertia > 0) rigid_spin_ += dt * torque / inertia;
  const double cos_a = std::cos(rigid_spin_ * dt), sin_a = std::sin(rigid_spin_ * dt);
  for (std::int32_t k : model_.impactor_nodes) {
    const double rx = x_prev_[2 * k] - c[0], ry = x_prev_[2 * k + 1] - c[1];
    const double qx = cos_a * rx - sin_a * ry, qy = sin_a * rx + cos_a * ry;
    n.x[2 * k] = c[0] + dt * rigid_velocity_[0] + qx;
    n.x[2 * k + 1] = c[1] + dt * rigid_velocity_[1] + qy;
    n.v[2 * k] = (n.x[2 * k] - x_prev_[2 * k]) / dt;
    n.v[2 * k + 1] = (n.x[2 * k + 1] - x_prev_[2 * k + 1]) / dt;
  }
}

std::optional<StopReason> Simulation::step() {
  detectContactIfNeeded();
  if (auto stop = computeInternalForces()) return stop;
  computeContact();
  advanceNodes();
  // This step's forces become the previous ones (the next step overwrites the current arrays).
  std::swap(f_contact_n_prev_, f_contact_n_);
  std::swap(f_contact_t_prev_, f_contact_t_);
  if (!std::isfinite(ledger_.kinetic)) {
    std::size_t bad = 0;
    while (bad < model_.nodes.v.size() && std::isfinite(model_.nodes.v[bad])) ++bad;
    const std::size_t node = bad / 2;
    model_.nodes.x = x_prev_;
    model_.nodes.v = v_prev_;
    return StopReason{fmt::format("node {} (body '{}') got a non-finite velocity at t = {}",
                                  model_.node_tags.empty() ? node : model_.node_tags[node],
                                  model_.bodies[model_.nodes.body[node]].name,
                                  formatQuantity(time_, dim::kTime))};
  }
  const double error = ledger_.balanceError();
  if (error > settings_.energy_tolerance) {
    // Where it runs away: the fastest node is where the unstable mode lives.
    std::size_t fastest = 0;
    double fastest_v2 = -1.0;
    for (std::size_t k = 0; k < model_.nodes.count(); ++k) {
      const double v2 = model_.nodes.v[2 * k] * model_.nodes.v[2 * k] +
                        model_.nodes.v[2 * k + 1] * model_.nodes.v[2 * k + 1];
      if (v2 > fastest_v2) {
        fastest_v2 = v2;
        fastest = k;
      }
    }
    return StopReason{fmt::format(
        "the energy balance error reached {:.3g} (tolerance {:.3g}) at t = {}: energy is "
        "being created (an unstable time step, or a contact or joint penalty too stiff); the "
        "fastest node is {} (body '{}', {:.4g} m/s at x = {}, y = {})",
        error, settings_.energy_tolerance, formatQuantity(time_, dim::kTime),
        model_.node_tags.empty() ? fastest : model_.node_tags[fastest],
        model_.bodies[model_.nodes.body[fastest]].name, std::sqrt(fastest_v2),
        formatQuantity(model_.nodes.x[2 * fastest], dim::kLength),
        formatQuantity(model_.nodes.x[2 * fastest + 1], dim::kLength))};
  }
  // Buffer use for the next detection: the largest distance any node moved, twice.
  motion_since_detection_ += 2.0 * settings_.dt * max_speed_;
  first_step_ = false;
  time_ += settings_.dt;
  ++steps_;
  return std::nullopt;
}

namespace {
template <class T>
std::size_t bytesOf(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}
}  // namespace

std::size_t Simulation::memoryBytes() const {
  const NodeState& n = model_.nodes;
  const ElementState& e = model_.elements;
  std::size_t b = bytesOf(n.x0) + bytesOf(n.x) + bytesOf(n.v) + bytesOf(n.f) + bytesOf(n.mass) +
                  bytesOf(n.fixed) + bytesOf(n.fixed_velocity) + bytesOf(n.body);
  b += bytesOf(e.nodes) + bytesOf(e.material) + bytesOf(e.body) + bytesOf(e.ply) +
       bytesOf(e.inv_ref) + bytesOf(e.area0) + bytesOf(e.stress) + bytesOf(e.strain_energy) +
       bytesOf(e.nodal_force) + bytesOf(e.history);
  b += bytesOf(model_.incidence.offsets) + bytesOf(model_.incidence.entries) +
       bytesOf(model_.contact_active) + bytesOf(model_.contact_group) +
       bytesOf(model_.contact_penalty) + bytesOf(model_.element_tags) + bytesOf(model_.node_tags) +
       bytesOf(model_.impactor_nodes);
  for (const auto* v : {&f_internal_prev_, &f_contact_n_, &f_contact_n_prev_, &f_contact_t_,
                        &f_contact_t_prev_, &x_prev_, &v_prev_})
    b += bytesOf(*v);
  b += bytesOf(couples_) + bytesOf(new_couples_) + bytesOf(history_) + bytesOf(new_history_) +
       bytesOf(couple_forces_);
  const JointState& j = model_.joints;
  b += bytesOf(j.nodes) + bytesOf(j.elements) + bytesOf(j.material) + bytesOf(j.length0) +
       bytesOf(j.strength) + bytesOf(j.damage) + bytesOf(j.last_separation) + bytesOf(j.stored) +
       bytesOf(j.dissipated) + bytesOf(j.nodal_force) + bytesOf(j.broken) + bytesOf(j.mode) +
       bytesOf(j.break_time);
  b += bytesOf(model_.joint_incidence.offsets) + bytesOf(model_.joint_incidence.entries) +
       bytesOf(model_.self_contact) + bytesOf(model_.released_offsets) +
       bytesOf(model_.released_partners) + bytesOf(model_.mesh_node) + bytesOf(f_joint_prev_) +
       bytesOf(j.friction);
  return b;
}

void Simulation::contactForce(std::vector<double>& out) const {
  out.resize(f_contact_n_prev_.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = f_contact_n_prev_[i] + f_contact_t_prev_[i];
}

ImpactorSample Simulation::impactorSample() const {
  ImpactorSample s;
  s.time = time_;
  const NodeState& n = model_.nodes;
  double m = 0.0;
  for (std::int32_t k : model_.impactor_nodes) {
    for (int d = 0; d < 2; ++d) {
      s.force[d] += f_contact_n_prev_[2 * k + d] + f_contact_t_prev_[2 * k + d];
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
  return s;
}

namespace {

void drawProgress(double t, double end, std::int64_t steps, double wall, double rate,
                  double error) {
  const double fraction = std::clamp(t / end, 0.0, 1.0);
  const double eta = fraction > 0 ? wall * (1.0 - fraction) / fraction : 0.0;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(fraction * kWidth);
  std::fprintf(stderr, "\r[%s%s] %5.1f%% t=%s step %lld ETA %.0fs %.3g el-steps/s balance %.1e ",
               std::string(static_cast<std::size_t>(filled), '#').c_str(),
               std::string(static_cast<std::size_t>(kWidth - filled), '.').c_str(), 100 * fraction,
               formatQuantity(t, dim::kTime).c_str(), static_cast<long long>(steps), eta, rate,
               error);
}

}  // namespace

RunSummary runSimulation(const Scene& scene, SolverModel model, const RunOptions& options) {
  const std::size_t elements = model.elements.count();
  StableStep limit;
  const SimulationSettings settings = settingsFor(scene, model, &limit);
  Simulation sim(std::move(model), settings);
  ResultsWriter writer(options.out_dir);
  std::vector<EnergySample> energy;
  std::vector<ImpactorSample> impactor;
  spdlog::info("{} elements, {} nodes, dt = {} (stable limit {}, safety {}), {} steps to {}",
               elements, sim.model().nodes.count(), formatQuantity(settings.dt, dim::kTime),
               formatQuantity(limit.dt, dim::kTime), scene.solver.time_step_safety,
               static_cast<long long>(std::ceil(settings.end_time / settings.dt)),
               formatQuantity(settings.end_time, dim::kTime));

  std::vector<double> contact_force;
  sim.contactForce(contact_force);
  writer.writeFrame(0.0, sim.model(), contact_force);
  energy.push_back({0.0, sim.ledger()});
  const bool has_impactor = !sim.model().impactor_nodes.empty();
  if (has_impactor) impactor.push_back(sim.impactorSample());
  const auto sample_every = std::max<std::int64_t>(
      1, static_cast<std::int64_t>(settings.output_interval / 50.0 / settings.dt));

  RunSummary summary;
  summary.dt = settings.dt;
  const auto start = std::chrono::steady_clock::now();
  auto last_progress = start;
  double next_output = settings.output_interval;
  const bool terminal = options.progress && log::isTerminal();
  int logged_decile = 0;
  while (sim.time() < settings.end_time - 0.5 * settings.dt) {
    if (auto stop = sim.step()) {
      summary.stopped = stop;
      break;
    }
    if (has_impactor && sim.steps() % sample_every == 0) impactor.push_back(sim.impactorSample());
    if (sim.time() >= next_output - 0.5 * settings.dt) {
      sim.contactForce(contact_force);
      writer.writeFrame(sim.time(), sim.model(), contact_force);
      energy.push_back({sim.time(), sim.ledger()});
      writer.writeEnergy(energy);
      if (has_impactor) writer.writeImpactor(impactor);
      next_output += settings.output_interval;
    }
    const auto now = std::chrono::steady_clock::now();
    const double wall = std::chrono::duration<double>(now - start).count();
    if (terminal && std::chrono::duration<double>(now - last_progress).count() > 0.5) {
      drawProgress(sim.time(), settings.end_time, sim.steps(), wall,
                   static_cast<double>(elements) * static_cast<double>(sim.steps()) / wall,
                   sim.ledger().balanceError());
      last_progress = now;
    } else if (!terminal && options.progress) {
      const int decile = static_cast<int>(10.0 * sim.time() / settings.end_time);
      if (decile > logged_decile) {
        logged_decile = decile;
        spdlog::info("{}% t = {} step {} balance {:.2e}", 10 * decile,
                     formatQuantity(sim.time(), dim::kTime), sim.steps(),
                     sim.ledger().balanceError());
      }
    }
  }
  if (terminal) std::fputs("\n", stderr);
  summary.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary.steps = sim.steps();
  summary.element_steps_per_second =
      summary.wall_seconds > 0 ? static_cast<double>(elements) *
                                     static_cast<double>(summary.steps) / summary.wall_seconds
                               : 0.0;
  summary.energy_balance_error = sim.ledger().balanceError();
  if (energy.back().time < sim.time()) energy.push_back({sim.time(), sim.ledger()});
  writer.writeEnergy(energy);
  if (has_impactor) writer.writeImpactor(impactor);
  summary.frames = writer.frameCount();

  // Broken joints by ply (of side A) and kind, for the report and the user's first look.
  nlohmann::json broken_by = nlohmann::json::object();
  {
    const SolverModel& m = sim.model();
    const char* kinds[] = {"crack", "interface", "tear"};
    for (std::size_t j = 0; j < m.joints.count(); ++j) {
      if (!m.joints.broken[j]) continue;
      const int ply = m.elements.ply[static_cast<std::size_t>(m.joints.elements[2 * j])];
      const std::string layer =
          ply >= 0 && static_cast<std::size_t>(ply) < scene.geometry.plies.size()
              ? scene.geometry.plies[static_cast<std::size_t>(ply)].name
              : "other";
      const auto kind = static_cast<std::size_t>(
          m.joint_materials[static_cast<std::size_t>(m.joints.material[j])].kind);
      auto& entry = broken_by[layer];
      if (entry.is_null()) entry = nlohmann::json::object();
      entry[kinds[kind]] = entry.value(kinds[kind], 0) + 1;
    }
  }
  nlohmann::json phases = nlohmann::json::object();
  for (const auto& [label, e] : sim.timers().entries())
    phases[label] = {{"seconds", e.seconds}, {"launches", e.launches}};
  nlohmann::json run = {{"fdem_version", FDEM_VERSION},
                        {"scene", {{"file", options.scene_file}, {"sha256", options.scene_hash}}},
                        {"mesh", {{"file", options.mesh_file}, {"sha256", options.mesh_hash}}},
                        {"status", summary.stopped ? "stopped" : "completed"},
                        {"stop_reason", summary.stopped ? summary.stopped->message : ""},
                        {"dt", settings.dt},
                        {"stable_dt", limit.dt},
                        {"steps", summary.steps},
                        {"simulated_time", sim.time()},
                        {"elements", elements},
                        {"nodes", sim.model().nodes.count()},
                        {"threads", omp_get_max_threads()},
                        {"wall_seconds", summary.wall_seconds},
                        {"element_steps_per_second", summary.element_steps_per_second},
                        {"energy_balance_error", summary.energy_balance_error},
                        {"frames", summary.frames},
                        {"contact",
                         {{"detections", sim.detections()},
                          {"couples", sim.couples()},
                          {"buffer", settings.contact_buffer}}},
                        {"fracture",
                         {{"joints", sim.model().joints.count()},
                          {"broken_joints", sim.brokenJoints()},
                          {"broken_by_ply", broken_by}}},
                        {"phases", phases},
                        {"warnings", nlohmann::json::array()}};
  writer.writeRunJson(run);
  return summary;
}

}  // namespace fdem::solver
