// Internal forces of the constant-strain tetrahedra (the 3D form of element_forces.cpp,
// PHYSICS.md section 2): one pass over the elements for stress and nodal forces, one pass over
// the nodes to sum them in a fixed order.
#include "fdem/solver/kernels/tet_forces.hpp"

#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fdem::solver {

namespace {

void requireSize(std::size_t got, std::size_t want, const char* what) {
  if (got != want)
    throw std::invalid_argument(std::string("computeTetForces: ") + what + " has " +
                                std::to_string(got) + " values, expected " + std::to_string(want));
}

// Setup errors are caught here, outside the parallel region, where an exception can propagate.
void checkInputs(const TetForceParams& p, std::span<const double> x, std::span<const double> v,
                 const TetState& tets) {
  const std::size_t n = tets.count();
  requireSize(tets.nodes.size(), 4 * n, "tets.nodes");
  requireSize(tets.material.size(), n, "tets.material");
  requireSize(tets.inv_ref.size(), 9 * n, "tets.inv_ref");
  requireSize(tets.stress.size(), 6 * n, "tets.stress");
  requireSize(tets.strain_energy.size(), n, "tets.strain_energy");
  requireSize(tets.nodal_force.size(), 12 * n, "tets.nodal_force");
  // The slots themselves come from TetState::assignHistory: checking each here would read every
  // element on every step.
  requireSize(tets.history_slot.size(), n, "tets.history_slot");
  if (v.size() != x.size()) throw std::invalid_argument("computeTetForces: x and v differ in size");
  if (!p.x_prev.empty() && p.x_prev.size() != x.size())
    throw std::invalid_argument("computeTetForces: x_prev and x differ in size");
  for (const MaterialLaw& law : p.materials) {
    if (law.kind != LawKind::Viscoelastic) continue;
    if (law.prony.shear.size() != law.prony.decay.size())
      throw std::invalid_argument("computeTetForces: a Prony law's shear and decay differ");
    if (pronyHistoryStride3(law.prony.shear.size()) > tets.history_stride)
      throw std::invalid_argument(
          "computeTetForces: tets.history_stride is too small for a viscoelastic law");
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

// c = a x b.
inline void cross(const double a[3], const double b[3], double c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

// The edge columns e_k = x_k - x_0 (k = 1..3) of the tetrahedron with corners p[0..3].
inline void edges(const double* const p[4], double e[3][3]) {
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 3; ++i) e[k][i] = p[k + 1][i] - p[0][i];
}

// det(Fx) of the edge columns (six times the signed volume).
inline double edgeDeterminant(const double e[3][3]) {
  double c[3];
  cross(e[1], e[2], c);
  return e[0][0] * c[0] + e[0][1] * c[1] + e[0][2] * c[2];
}

}  // namespace

void TetState::resize(std::size_t n) {
  body.resize(n, 0);
  ply.resize(n, -1);
  inv_ref.assign(9 * n, 0.0);
  volume0.assign(n, 0.0);
  stress.assign(6 * n, 0.0);
  strain_energy.assign(n, 0.0);
  nodal_force.assign(12 * n, 0.0);
  history_stride = 0;
  history.clear();
  history_slot.assign(n, -1);
}

bool tetReferenceGeometry(const double* x0, const double* x1, const double* x2, const double* x3,
                          double inv_ref[9], double& volume) {
  const double* const p[4] = {x0, x1, x2, x3};
  double e[3][3];
  edges(p, e);
  // F0 = [e1 e2 e3] (columns); the rows of its adjugate are e2 x e3, e3 x e1, e1 x e2.
  double c[3][3];
  cross(e[1], e[2], c[0]);
  cross(e[2], e[0], c[1]);
  cross(e[0], e[1], c[2]);
  const double det = e[0][0] * c[0][0] + e[0][1] * c[0][1] + e[0][2] * c[0][2];
  volume = det / 6.0;
  if (!(volume > 0.0) || !std::isfinite(volume)) {
    for (int k = 0; k < 9; ++k) inv_ref[k] = 0.0;
    return false;
  }
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) inv_ref[3 * r + k] = c[r][k] / det;
  return true;
}

ElementForceReport computeTetForces(const TetForceParams& p, std::span<const double> x,
                                    std::span<const double> v, TetState& tets,
                                    PhaseTimers* timers) {
  checkInputs(p, x, v, tets);
  const std::size_t n = tets.count();
  const std::int32_t* conn = tets.nodes.data();
  const std::int32_t* material = tets.material.data();
  const double* inv_ref = tets.inv_ref.data();
  const double* volume0 = tets.volume0.data();
  double* stress = tets.stress.data();
  double* energy = tets.strain_energy.data();
  double* force = tets.nodal_force.data();
  double* history = tets.history.data();
  const auto hstride = static_cast<std::size_t>(tets.history_stride);
  const std::int32_t* history_slot = tets.history_slot.data();
  const double dt = p.dt;
  const MaterialLaw* laws = p.materials.data();
  const double* xs = x.data();
  const double* vs = v.data();

  constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::max();
  std::atomic<std::int64_t> first_bad{kNone};

  // Gives an element zero output so the gather after a failed pass still reads defined values.
  auto clear = [&](std::size_t e) {
    for (int k = 0; k < 6; ++k) stress[6 * e + k] = 0.0;
    energy[e] = 0.0;
    for (int k = 0; k < 12; ++k) force[12 * e + k] = 0.0;
  };

  auto compute = [&](std::size_t e) {
    const MaterialLaw& law = laws[material[e]];
    if (law.kind == LawKind::Rigid) {
      clear(e);
      return;
    }
    const std::int32_t* c = conn + 4 * e;
    const double* const pos[4] = {xs + 3 * c[0], xs + 3 * c[1], xs + 3 * c[2], xs + 3 * c[3]};
    // Current edge columns Fx = [x1 - x0, x2 - x0, x3 - x0], then F = Fx F0^-1:
    // F_ij = sum_k (e_k)_i R_kj.
    double ed[3][3];
    edges(pos, ed);
    const double* r = inv_ref + 9 * e;
    Mat3 F;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        F[3 * i + j] = ed[0][i] * r[j] + ed[1][i] * r[3 + j] + ed[2][i] * r[6 + j];
    const double J = F[0] * (F[4] * F[8] - F[5] * F[7]) - F[1] * (F[3] * F[8] - F[5] * F[6]) +
                     F[2] * (F[3] * F[7] - F[4] * F[6]);
    if (!(J > 0.0) || !std::isfinite(J)) {
      atomicMin(first_bad, static_cast<std::int64_t>(e));
      clear(e);
      return;
    }

    // Rows of adj(Fx): e2 x e3, e3 x e1, e1 x e2. They give both Fx^-1 (for L) and the face area
    // vectors: the outward area vector of the face opposite node k (k = 1..3) is -1/2 of row k-1,
    // and that of node 0 is minus their sum (the four close the surface).
    double adj[3][3];
    cross(ed[1], ed[2], adj[0]);
    cross(ed[2], ed[0], adj[1]);
    cross(ed[0], ed[1], adj[2]);

    const double eta = law.kind == LawKind::NeoHookean ? law.neo_hookean.eta : law.prony.eta;
    Mat3 L{};
    if (eta != 0.0) {  // undamped laws never read the velocities
      const double* const vel[4] = {vs + 3 * c[0], vs + 3 * c[1], vs + 3 * c[2], vs + 3 * c[3]};
      double lv[3][3];  // velocity differences v_k - v_0 (columns of Lv)
      edges(vel, lv);
      // L = Lv Fx^-1, Fx^-1 = adj(Fx) / det(Fx): L_ij = sum_k (lv_k)_i adj_kj / det.
      const double inv_det =
          1.0 / (ed[0][0] * adj[0][0] + ed[0][1] * adj[0][1] + ed[0][2] * adj[0][2]);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          L[3 * i + j] =
              (lv[0][i] * adj[0][j] + lv[1][i] * adj[1][j] + lv[2][i] * adj[2][j]) * inv_det;
    }

    Stress3 s;
    double w = 0.0;
    if (law.kind == LawKind::NeoHookean) {
      s = neoHookeanStress3(F, L, law.neo_hookean);
      w = neoHookeanEnergyDensity3(F, law.neo_hookean);
    } else {
      const auto slot = static_cast<std::size_t>(history_slot[e]);
      s = viscoelasticStress3(F, L, dt, law.prony,
                              std::span<double>(history + hstride * slot, hstride));
      // The relaxed (G_inf, K) energy: a lower bound of what is stored, as in the triangles'
      // kernel (the Prony branches' energy shows up as dissipation in the ledger).
      w = viscoelasticEnergyDensity3(F, law.prony);
    }
    if (!std::isfinite(s.xx) || !std::isfinite(s.yy) || !std::isfinite(s.zz) ||
        !std::isfinite(s.xy) || !std::isfinite(s.yz) || !std::isfinite(s.zx)) {
      atomicMin(first_bad, static_cast<std::int64_t>(e));
      clear(e);
      return;
    }
    double* st = stress + 6 * e;
    st[0] = s.xx;
    st[1] = s.yy;
    st[2] = s.zz;
    st[3] = s.xy;
    st[4] = s.yz;
    st[5] = s.zx;
    energy[e] = w * volume0[e];

    // f_a = 1/3 sigma (A_a n_a) = -1/6 sigma adj_(a-1) for a = 1..3 (PHYSICS.md section 2's
    // f_i = 1/2 t sigma n_i in 3D: minus the current volume times sigma grad N_a). f_0 closes the
    // sum, so the element's forces sum to zero; sigma symmetric makes their moment vanish.
    constexpr double kMinusSixth = -1.0 / 6.0;
    double* f = force + 12 * e;
    f[0] = f[1] = f[2] = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double ax = adj[k][0], ay = adj[k][1], az = adj[k][2];
      const double fx = kMinusSixth * (s.xx * ax + s.xy * ay + s.zx * az);
      const double fy = kMinusSixth * (s.xy * ax + s.yy * ay + s.yz * az);
      const double fz = kMinusSixth * (s.zx * ax + s.yz * ay + s.zz * az);
      f[3 * (k + 1) + 0] = fx;
      f[3 * (k + 1) + 1] = fy;
      f[3 * (k + 1) + 2] = fz;
      f[0] -= fx;
      f[1] -= fy;
      f[2] -= fz;
    }
  };

  // The work is booked here, per element, as the triangles' kernel does: the forces of the last
  // pass are still in nodal_force, so the trapezoid 1/2 (f_before + f_after) . dx needs no copy
  // of the last node forces.
  const bool book_work = !p.x_prev.empty();
  const double* x_prev = p.x_prev.data();
  auto stepOf = [&](std::size_t e, double dx[12]) {  // the step's displacement of the 4 nodes
    const std::int32_t* c = conn + 4 * e;
    for (int k = 0; k < 4; ++k) {
      const auto i = 3 * static_cast<std::size_t>(c[k]);
      dx[3 * k] = xs[i] - x_prev[i];
      dx[3 * k + 1] = xs[i + 1] - x_prev[i + 1];
      dx[3 * k + 2] = xs[i + 2] - x_prev[i + 2];
    }
  };
  auto power = [&](std::size_t e, const double dx[12]) {
    const double* f = force + 12 * e;
    double sum = 0.0;
    for (int k = 0; k < 12; ++k) sum += f[k] * dx[k];
    return sum;
  };
  ElementForceReport report;
  {
    ScopedPhase phase(timers, "tet_forces");
    const double twice_work = parallelSum(n, [&](std::size_t e) {
      if (!book_work) {
        compute(e);
        return 0.0;
      }
      double dx[12];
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
    // Recomputed here rather than stored by the racing threads, so it belongs to `bad`:
    // J = det(Fx) det(F0^-1).
    const auto e = static_cast<std::size_t>(bad);
    const std::int32_t* c = conn + 4 * e;
    const double* const pos[4] = {xs + 3 * c[0], xs + 3 * c[1], xs + 3 * c[2], xs + 3 * c[3]};
    double ed[3][3];
    edges(pos, ed);
    const double* r = inv_ref + 9 * e;
    const double det_r = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) +
                         r[2] * (r[3] * r[7] - r[4] * r[6]);
    report.inverted_jacobian = edgeDeterminant(ed) * det_r;
  }
  return report;
}

void gatherTetForces(const NodeIncidence& incidence, std::span<const double> tet_nodal_force,
                     std::span<double> node_force, PhaseTimers* timers) {
  if (incidence.offsets.empty()) throw std::invalid_argument("gatherTetForces: empty incidence");
  const std::size_t nodes = incidence.offsets.size() - 1;
  if (node_force.size() != 3 * nodes)
    throw std::invalid_argument("gatherTetForces: node_force is not 3 x node count");
  if (tet_nodal_force.size() < 3 * incidence.entries.size())
    throw std::invalid_argument("gatherTetForces: tet_nodal_force is too short");
  const std::int32_t* offsets = incidence.offsets.data();
  const std::int32_t* entries = incidence.entries.data();
  const double* ef = tet_nodal_force.data();
  double* nf = node_force.data();
  // Entry 4 e + local indexes the element's node block directly: its force is at 3 * entry.
  parallelFor(timers, "gather_tet_forces", nodes, [&](std::size_t i) {
    double sx = 0.0, sy = 0.0, sz = 0.0;
    for (std::int32_t j = offsets[i]; j < offsets[i + 1]; ++j) {
      const double* f = ef + 3 * static_cast<std::size_t>(entries[j]);
      sx += f[0];
      sy += f[1];
      sz += f[2];
    }
    nf[3 * i] = sx;
    nf[3 * i + 1] = sy;
    nf[3 * i + 2] = sz;
  });
}

void lumpTetMasses(const TetState& tets, std::span<const MaterialLaw> materials,
                   std::span<double> mass) {
  const std::size_t n = tets.count();
  if (tets.nodes.size() != 4 * n || tets.material.size() != n)
    throw std::invalid_argument("lumpTetMasses: tets.nodes or tets.material has the wrong size");
  for (std::size_t e = 0; e < n; ++e) {
    const auto m = static_cast<std::size_t>(tets.material[e]);
    if (m >= materials.size())
      throw std::out_of_range("lumpTetMasses: element " + std::to_string(e) +
                              " names a material outside the table");
    const double quarter = 0.25 * materials[m].density * tets.volume0[e];
    for (int k = 0; k < 4; ++k) {
      const auto i = static_cast<std::size_t>(tets.nodes[4 * e + k]);
      if (i >= mass.size())
        throw std::out_of_range("lumpTetMasses: element " + std::to_string(e) +
                                " names a node outside the mass array");
      mass[i] += quarter;
    }
  }
}

}  // namespace fdem::solver
