// Internal forces of the constant-strain triangles (PHYSICS.md section 2): one pass over the
// elements for stress and nodal forces, one pass over the nodes to sum them in a fixed order.
#include "fdem/solver/kernels/element_forces.hpp"

#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fdem::solver {

namespace {

void requireSize(std::size_t got, std::size_t want, const char* what) {
  if (got != want)
    throw std::invalid_argument(std::string("computeElementForces: ") + what + " has " +
                                std::to_string(got) + " values, expected " + std::to_string(want));
}

// Setup errors are caught here, outside the parallel region, where an exception can propagate.
void checkInputs(const ElementForceParams& p, std::span<const double> x, std::span<const double> v,
                 const ElementState& el) {
  const std::size_t n = el.count();
  requireSize(el.nodes.size(), 3 * n, "elements.nodes");
  requireSize(el.material.size(), n, "elements.material");
  requireSize(el.inv_ref.size(), 4 * n, "elements.inv_ref");
  requireSize(el.stress.size(), 4 * n, "elements.stress");
  requireSize(el.strain_energy.size(), n, "elements.strain_energy");
  requireSize(el.nodal_force.size(), 6 * n, "elements.nodal_force");
  // The slots themselves come from ElementState::assignHistory: checking each here would read
  // every element on every step.
  requireSize(el.history_slot.size(), n, "elements.history_slot");
  if (v.size() != x.size())
    throw std::invalid_argument("computeElementForces: x and v differ in size");
  for (const MaterialLaw& law : p.materials) {
    if (law.kind != LawKind::Viscoelastic) continue;
    if (law.prony.shear.size() != law.prony.decay.size())
      throw std::invalid_argument("computeElementForces: a Prony law's shear and decay differ");
    if (pronyHistoryStride(law.prony.shear.size()) > el.history_stride)
      throw std::invalid_argument(
          "computeElementForces: elements.history_stride is too small for a viscoelastic law");
  }
}

// Lowers `target` to `value` if smaller; the minimum is unique, so the result does not depend on
// which thread gets there first.
void atomicMin(std::atomic<std::int64_t>& target, std::int64_t value) {
  std::int64_t current = target.load(std::memory_order_relaxed);
  while (value < current &&
         !target.compare_exchange_weak(current, value, std::memory_order_relaxed)) {
  }
}

}  // namespace

bool referenceGeometry(const double* x0, const double* x1, const double* x2, double inv_ref[4],
                       double& area) {
  const double a00 = x1[0] - x0[0], a01 = x2[0] - x0[0];
  const double a10 = x1[1] - x0[1], a11 = x2[1] - x0[1];
  const double det = a00 * a11 - a01 * a10;
  area = 0.5 * det;
  if (!(area > 0.0) || !std::isfinite(area)) {
    for (int k = 0; k < 4; ++k) inv_ref[k] = 0.0;
    return false;
  }
  inv_ref[0] = a11 / det;
  inv_ref[1] = -a01 / det;
  inv_ref[2] = -a10 / det;
  inv_ref[3] = a00 / det;
  return true;
}

ElementForceReport computeElementForces(const ElementForceParams& p, std::span<const double> x,
                                        std::span<const double> v, ElementState& elements,
                                        PhaseTimers* timers) {
  checkInputs(p, x, v, elements);
  const std::size_t n = elements.count();
  const std::int32_t* conn = elements.nodes.data();
  const std::int32_t* material = elements.material.data();
  const double* inv_ref = elements.inv_ref.data();
  const double* area0 = elements.area0.data();
  double* stress = elements.stress.data();
  double* energy = elements.strain_energy.data();
  double* force = elements.nodal_force.data();
  double* history = elements.history.data();
  const auto hstride = static_cast<std::size_t>(elements.history_stride);
  const std::int32_t* history_slot = elements.history_slot.data();
  const double depth = p.depth;
  const double dt = p.dt;
  const PlaneKind plane = p.plane;
  const MaterialLaw* laws = p.materials.data();
  const double* xs = x.data();
  const double* vs = v.data();

  constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::max();
  std::atomic<std::int64_t> first_bad{kNone};

  // Gives an element zero output so the gather after a failed pass still reads defined values.
  auto clear = [&](std::size_t e) {
    for (int k = 0; k < 4; ++k) stress[4 * e + k] = 0.0;
    energy[e] = 0.0;
    for (int k = 0; k < 6; ++k) force[6 * e + k] = 0.0;
  };

  auto compute = [&](std::size_t e) {
    const MaterialLaw& law = laws[material[e]];
    if (law.kind == LawKind::Rigid) {
      clear(e);
      return;
    }
    const std::int32_t* c = conn + 3 * e;
    const double* p0 = xs + 2 * c[0];
    const double* p1 = xs + 2 * c[1];
    const double* p2 = xs + 2 * c[2];
    // Current edge columns Fx = [x1 - x0, x2 - x0], then F = Fx F0^-1.
    const double e00 = p1[0] - p0[0], e01 = p2[0] - p0[0];
    const double e10 = p1[1] - p0[1], e11 = p2[1] - p0[1];
    const double* r = inv_ref + 4 * e;
    const Mat2 F{e00 * r[0] + e01 * r[2], e00 * r[1] + e01 * r[3], e10 * r[0] + e11 * r[2],
                 e10 * r[1] + e11 * r[3]};
    const double J = F[0] * F[3] - F[1] * F[2];
    if (!(J > 0.0) || !std::isfinite(J)) {
      atomicMin(first_bad, static_cast<std::int64_t>(e));
      clear(e);
      return;
    }

    const double eta = law.kind == LawKind::NeoHookean ? law.neo_hookean.eta : law.prony.eta;
    Mat2 D{0.0, 0.0, 0.0, 0.0};
    if (eta != 0.0) {  // undamped laws never read the velocities
      const double* q0 = vs + 2 * c[0];
      const double* q1 = vs + 2 * c[1];
      const double* q2 = vs + 2 * c[2];
      const double l00 = q1[0] - q0[0], l01 = q2[0] - q0[0];
      const double l10 = q1[1] - q0[1], l11 = q2[1] - q0[1];
      // L = Lv Fx^-1, Fx^-1 = adj(Fx) / det(Fx).
      const double inv_det = 1.0 / (e00 * e11 - e01 * e10);
      const double L00 = (l00 * e11 - l01 * e10) * inv_det;
      const double L01 = (-l00 * e01 + l01 * e00) * inv_det;
      const double L10 = (l10 * e11 - l11 * e10) * inv_det;
      const double L11 = (-l10 * e01 + l11 * e00) * inv_det;
      const double sym = 0.5 * (L01 + L10);
      D = {L00, sym, sym, L11};
    }

    Stress2 s;
    double w = 0.0;
    if (law.kind == LawKind::NeoHookean) {
      s = neoHookeanStress(F, D, law.neo_hookean, plane);
      w = neoHookeanEnergyDensity(F, law.neo_hookean, plane);
    } else {
      const auto slot = static_cast<std::size_t>(history_slot[e]);
      s = viscoelasticStress(F, D, dt, law.prony,
                             std::span<double>(history + hstride * slot, hstride));
      // The relaxed (G_inf, K) energy: a lower bound of what is stored, since the energy held in
      // the Prony branches is not tracked separately (it shows up as dissipation in the ledger).
      w = viscoelasticEnergyDensity(F, law.prony);
    }
    if (!std::isfinite(s.xx) || !std::isfinite(s.yy) || !std::isfinite(s.xy) ||
        !std::isfinite(s.zz)) {
      atomicMin(first_bad, static_cast<std::int64_t>(e));
      clear(e);
      return;
    }
    stress[4 * e + 0] = s.xx;
    stress[4 * e + 1] = s.yy;
    stress[4 * e + 2] = s.xy;
    stress[4 * e + 3] = s.zz;
    energy[e] = w * area0[e] * depth;

    // f_i = 1/2 t sigma n_i, n_i = outward normal of the edge opposite node i (counter-clockwise
    // nodes: edge a -> b rotated clockwise), |n_i| = edge length. The three normals sum to zero,
    // so the element's forces do too.
    const double half_t = 0.5 * depth;
    const double n0x = p2[1] - p1[1], n0y = p1[0] - p2[0];
    const double n1x = p0[1] - p2[1], n1y = p2[0] - p0[0];
    const double n2x = p1[1] - p0[1], n2y = p0[0] - p1[0];
    double* f = force + 6 * e;
    f[0] = half_t * (s.xx * n0x + s.xy * n0y);
    f[1] = half_t * (s.xy * n0x + s.yy * n0y);
    f[2] = half_t * (s.xx * n1x + s.xy * n1y);
    f[3] = half_t * (s.xy * n1x + s.yy * n1y);
    f[4] = half_t * (s.xx * n2x + s.xy * n2y);
    f[5] = half_t * (s.xy * n2x + s.yy * n2y);
  };

  // The work is booked here, per element, rather than per node from gathered forces: the node pass
  // then keeps no copy of the last forces (16 bytes per node).
  const bool book_work = !p.x_prev.empty();
  const double* x_prev = p.x_prev.data();
  auto stepOf = [&](std::size_t e, double dx[6]) {  // the step's displacement of the 3 nodes
    const std::int32_t* c = conn + 3 * e;
    for (int k = 0; k < 3; ++k) {
      const auto i = 2 * static_cast<std::size_t>(c[k]);
      dx[2 * k] = xs[i] - x_prev[i];
      dx[2 * k + 1] = xs[i + 1] - x_prev[i + 1];
    }
  };
  auto power = [&](std::size_t e, const double dx[6]) {
    const double* f = force + 6 * e;
    return f[0] * dx[0] + f[1] * dx[1] + f[2] * dx[2] + f[3] * dx[3] + f[4] * dx[4] + f[5] * dx[5];
  };
  ElementForceReport report;
  {
    ScopedPhase phase(timers, "element_forces");
    const double twice_work = parallelSum(n, [&](std::size_t e) {
      if (!book_work) {
        compute(e);
        return 0.0;
      }
      double dx[6];
      stepOf(e, dx);
      const double before = power(e, dx);
      compute(e);
      return before + power(e, dx);
    });
    report.work = 0.5 * twice_work;
  }
  const std::int64_t bad = first_bad.load();
  if (bad != kNone) {
    report.first_inverted = bad;
    // Recomputed here rather than stored by the racing threads, so it belongs to `bad`.
    const auto e = static_cast<std::size_t>(bad);
    const std::int32_t* c = conn + 3 * e;
    const double* p0 = xs + 2 * c[0];
    const double* p1 = xs + 2 * c[1];
    const double* p2 = xs + 2 * c[2];
    const double det_x = (p1[0] - p0[0]) * (p2[1] - p0[1]) - (p2[0] - p0[0]) * (p1[1] - p0[1]);
    const double* r = inv_ref + 4 * e;
    report.inverted_jacobian = det_x * (r[0] * r[3] - r[1] * r[2]);
  }
  return report;
}

void gatherElementForces(const NodeIncidence& incidence,
                         std::span<const double> element_nodal_force, std::span<double> node_force,
                         PhaseTimers* timers) {
  if (incidence.offsets.empty())
    throw std::invalid_argument("gatherElementForces: empty incidence");
  const std::size_t nodes = incidence.offsets.size() - 1;
  if (nodes == 0) return;
  if (node_force.size() % nodes != 0)
    throw std::invalid_argument("gatherElementForces: node_force is not dim x node count");
  const std::size_t dim = node_force.size() / nodes;
  if (element_nodal_force.size() < dim * incidence.entries.size())
    throw std::invalid_argument("gatherElementForces: element_nodal_force is too short");
  const std::int32_t* offsets = incidence.offsets.data();
  const std::int32_t* entries = incidence.entries.data();
  const double* ef = element_nodal_force.data();
  double* nf = node_force.data();
  // Entry 3 e + local indexes the element's node block directly: its force is at dim * entry.
  parallelFor(timers, "gather_element_forces", nodes, [&](std::size_t i) {
    if (dim == 2) {  // both components in one sweep of the node's list; same order as below
      double sx = 0.0, sy = 0.0;
      for (std::int32_t j = offsets[i]; j < offsets[i + 1]; ++j) {
        const double* f = ef + 2 * static_cast<std::size_t>(entries[j]);
        sx += f[0];
        sy += f[1];
      }
      nf[2 * i] = sx;
      nf[2 * i + 1] = sy;
      return;
    }
    for (std::size_t k = 0; k < dim; ++k) {
      double sum = 0.0;
      for (std::int32_t j = offsets[i]; j < offsets[i + 1]; ++j)
        sum += ef[dim * static_cast<std::size_t>(entries[j]) + k];
      nf[dim * i + k] = sum;
    }
  });
}

}  // namespace fdem::solver
