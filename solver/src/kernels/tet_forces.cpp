// Internal forces of the tetrahedra (the 3D form of element_forces.cpp, PHYSICS.md section 2):
// Linear, one pass over the elements for stress and nodal forces; smoothed, passes over the
// elements (F), the domains (the law) and the elements again (forces); then one pass over the
// nodes to sum them in a fixed order (docs/theory.md "3D element").
#include "fdem/solver/kernels/tet_forces.hpp"

#include <algorithm>
#include <array>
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
  const TetSmoothing& sm = tets.smoothing;
  if (sm.parts != tetSmoothingParts(sm.formulation))
    throw std::invalid_argument("computeTetForces: tets.smoothing has the wrong part count");
  if (sm.parts > 0) {
    const std::size_t d = sm.count();
    requireSize(sm.domain_of.size(), static_cast<std::size_t>(sm.parts) * n, "smoothing.domain_of");
    requireSize(sm.offsets.size(), d + 1, "smoothing.offsets");
    requireSize(sm.members.size(), static_cast<std::size_t>(sm.parts) * n, "smoothing.members");
    requireSize(sm.material.size(), d, "smoothing.material");
    requireSize(sm.history_slot.size(), d, "smoothing.history_slot");
    requireSize(sm.volume.size(), d, "smoothing.volume");
    requireSize(sm.weighted_gradient.size(), 9 * n, "smoothing.weighted_gradient");
    requireSize(sm.tet_bad.size(), n, "smoothing.tet_bad");
    requireSize(sm.values.size(), static_cast<std::size_t>(TetSmoothing::kValues) * d,
                "smoothing.values");
    requireSize(sm.domain_bad.size(), d, "smoothing.domain_bad");
  }
  const int stride = sm.parts > 0 ? sm.history_stride : tets.history_stride;
  if (v.size() != x.size()) throw std::invalid_argument("computeTetForces: x and v differ in size");
  if (!p.x_prev.empty() && p.x_prev.size() != x.size())
    throw std::invalid_argument("computeTetForces: x_prev and x differ in size");
  for (const MaterialLaw& law : p.materials) {
    if (law.kind != LawKind::Viscoelastic) continue;
    if (law.prony.shear.size() != law.prony.decay.size())
      throw std::invalid_argument("computeTetForces: a Prony law's shear and decay differ");
    if (pronyHistoryStride3(law.prony.shear.size()) > stride)
      throw std::invalid_argument(
          "computeTetForces: the history stride is too small for a viscoelastic law");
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

// Gives an element zero output, so the gather after a failed pass still reads defined values.
void clearTet(TetState& tets, std::size_t e) {
  for (int k = 0; k < 6; ++k) tets.stress[6 * e + static_cast<std::size_t>(k)] = 0.0;
  tets.strain_energy[e] = 0.0;
  for (int k = 0; k < 12; ++k) tets.nodal_force[12 * e + static_cast<std::size_t>(k)] = 0.0;
}

// Runs compute(e) over the elements and returns twice the work of their forces over the step
// from p.x_prev to x (0 without x_prev). The work is booked here, per element, as the triangles'
// kernel does: the forces of the last pass are still in nodal_force, so the trapezoid
// 1/2 (f_before + f_after) . dx needs no copy of the last node forces.
template <class Compute>
double bookedWork(const TetForceParams& p, std::span<const double> x, TetState& tets,
                  Compute&& compute) {
  const bool book_work = !p.x_prev.empty();
  const double* x_prev = p.x_prev.data();
  const double* xs = x.data();
  const std::int32_t* conn = tets.nodes.data();
  const double* force = tets.nodal_force.data();
  auto power = [&](std::size_t e, const double dx[12]) {
    const double* f = force + 12 * e;
    double sum = 0.0;
    for (int k = 0; k < 12; ++k) sum += f[k] * dx[k];
    return sum;
  };
  return parallelSum(tets.count(), [&](std::size_t e) {
    if (!book_work) {
      compute(e);
      return 0.0;
    }
    double dx[12];  // the step's displacement of the 4 nodes
    const std::int32_t* c = conn + 4 * e;
    for (int k = 0; k < 4; ++k) {
      const auto i = 3 * static_cast<std::size_t>(c[k]);
      for (int q = 0; q < 3; ++q) dx[3 * k + q] = xs[i + q] - x_prev[i + q];
    }
    const double before = power(e, dx);
    compute(e);
    return before + power(e, dx);
  });
}

// det of a row-major 3x3 matrix.
inline double det3(const double* F) {
  return F[0] * (F[4] * F[8] - F[5] * F[7]) - F[1] * (F[3] * F[8] - F[5] * F[6]) +
         F[2] * (F[3] * F[7] - F[4] * F[6]);
}

// F = Fx F0^-1 of the tetrahedron with corners p[0..3] and inverse reference edges r:
// F_ij = sum_k (e_k)_i r_kj.
inline void deformationGradient(const double* const p[4], const double* r, double* F) {
  double ed[3][3];
  edges(p, ed);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      F[3 * i + j] = ed[0][i] * r[j] + ed[1][i] * r[3 + j] + ed[2][i] * r[6 + j];
}

// Energy density of a deformable law at F (the relaxed one for a viscoelastic law).
inline double energyDensity(const MaterialLaw& law, const Mat3& F) {
  return law.kind == LawKind::NeoHookean ? neoHookeanEnergyDensity3(F, law.neo_hookean)
                                         : viscoelasticEnergyDensity3(F, law.prony);
}

bool finiteStress(const Stress3& s) {
  return std::isfinite(s.xx) && std::isfinite(s.yy) && std::isfinite(s.zz) && std::isfinite(s.xy) &&
         std::isfinite(s.yz) && std::isfinite(s.zx);
}

constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::max();

// The smoothed formulations' pass (docs/theory.md "3D element"). The stored energy is
// sum_d V_d W(F_d) with F_d = sum_{e in d} V_e F_e / sum_{e in d} V_e; as dF_e/dx_a = I (x) grad_X
// N_a, its gradient is f_a = -sum_e V_e Pbar_e grad_X N_a with Pbar_e = (1/parts) sum_{d of e}
// P(F_d): F per element, the law once per domain, then the forces per element, each pass writing
// only its own entries and gathering in a fixed order (the same bits on any number of threads).
ElementForceReport computeSmoothedTetForces(const TetForceParams& p, std::span<const double> x,
                                            std::span<const double> v, TetState& tets,
                                            PhaseTimers* timers) {
  TetSmoothing& sm = tets.smoothing;
  constexpr int kV = TetSmoothing::kValues;
  const std::size_t n = tets.count(), domains = sm.count();
  const auto parts = static_cast<std::size_t>(sm.parts);
  const double inv_parts = 1.0 / static_cast<double>(sm.parts);
  const std::int32_t* conn = tets.nodes.data();
  const std::int32_t* material = tets.material.data();
  const double* inv_ref = tets.inv_ref.data();
  const double* volume0 = tets.volume0.data();
  double* stress = tets.stress.data();
  double* energy = tets.strain_energy.data();
  double* force = tets.nodal_force.data();
  const std::int32_t* domain_of = sm.domain_of.data();
  const std::int32_t* offsets = sm.offsets.data();
  const std::int32_t* members = sm.members.data();
  const double* dvolume = sm.volume.data();
  const std::int32_t* dmaterial = sm.material.data();
  double* history = sm.history.data();
  const auto hstride = static_cast<std::size_t>(sm.history_stride);
  const std::int32_t* history_slot = sm.history_slot.data();
  double* weighted = sm.weighted_gradient.data();
  std::uint8_t* tet_bad = sm.tet_bad.data();
  double* values = sm.values.data();
  std::uint8_t* domain_bad = sm.domain_bad.data();
  const double dt = p.dt;
  const MaterialLaw* laws = p.materials.data();
  const double* xs = x.data();
  const double* vs = v.data();
  std::atomic<std::int64_t> first_bad_tet{kNone}, first_bad_domain{kNone};

  // The passes run over forEachBlock's blocks, not parallelFor's static halves: their costly
  // entries sit together (the viscoelastic interlayer's domains, the rigid impactor's elements
  // that cost nothing), so equal halves are not equal work; each index still writes only its
  // own entries, so the bits do not depend on which thread does a block.
  auto overBlocks = [](PhaseTimers* phase_timers, const char* label, std::size_t count,
                       auto&& body) {
    ScopedPhase phase(phase_timers, label);
    forEachBlock(count, [&](std::size_t, std::ptrdiff_t lo, std::ptrdiff_t hi) {
      for (std::ptrdiff_t i = lo; i < hi; ++i) body(static_cast<std::size_t>(i));
    });
  };

  // V_e F_e, so that the domain pass sums its members' without reading their volumes.
  overBlocks(timers, "tet_gradients", n, [&](std::size_t e) {
    double* wF = weighted + 9 * e;
    tet_bad[e] = 0;
    if (laws[material[e]].kind == LawKind::Rigid) {
      for (int k = 0; k < 9; ++k) wF[k] = 0.0;
      return;
    }
    const std::int32_t* c = conn + 4 * e;
    const double* const pos[4] = {xs + 3 * c[0], xs + 3 * c[1], xs + 3 * c[2], xs + 3 * c[3]};
    double F[9];
    deformationGradient(pos, inv_ref + 9 * e, F);
    const double J = det3(F);
    if (!(J > 0.0) || !std::isfinite(J)) {
      tet_bad[e] = 1;
      atomicMin(first_bad_tet, static_cast<std::int64_t>(e));
    }
    const double V = volume0[e];
    for (int k = 0; k < 9; ++k) wF[k] = V * F[k];
  });

  // F_d of domain d from the weighted gradients of its members.
  auto domainGradient = [&](std::size_t d, Mat3& F) {
    // Summed in a local array rather than in F: F's address goes on to the law, so the compiler
    // would store F at every member (the loads might alias it) and reload it after the loop
    // through a stalled store forward. The same sums in the same order.
    double sum[9] = {};
    for (std::int32_t j = offsets[d]; j < offsets[d + 1]; ++j) {
      const double* wF = weighted + 9 * static_cast<std::size_t>(members[j]);
      for (int k = 0; k < 9; ++k) sum[k] += wF[k];
    }
    const double scale = inv_parts / dvolume[d];  // 1 / sum V_e = 1 / (parts V_d)
    for (int k = 0; k < 9; ++k) F[static_cast<std::size_t>(k)] = sum[k] * scale;
  };

  // The Prony laws' factors over this step, once per law (PronyStep); a table with more laws than
  // this has the rest made per domain, the same values.
  constexpr std::size_t kHoistedLaws = 8;
  std::array<PronyStep, kHoistedLaws> prony_steps;
  const std::size_t hoisted_laws = std::min(p.materials.size(), kHoistedLaws);
  for (std::size_t m = 0; m < hoisted_laws; ++m)
    if (laws[m].kind == LawKind::Viscoelastic) prony_steps[m] = pronyStep(laws[m].prony, dt);

  const bool some_tet_bad = first_bad_tet.load() != kNone;
  overBlocks(timers, "tet_domains", domains, [&](std::size_t d) {
    double* out = values + static_cast<std::size_t>(kV) * d;
    auto zero = [&](bool bad) {
      for (int k = 0; k < kV; ++k) out[k] = 0.0;
      domain_bad[d] = bad ? 1 : 0;
    };
    const MaterialLaw& law = laws[dmaterial[d]];
    if (law.kind == LawKind::Rigid) {
      zero(false);
      return;
    }
    bool member_bad = false;
    if (some_tet_bad)
      for (std::int32_t j = offsets[d]; j < offsets[d + 1]; ++j)
        member_bad = member_bad || tet_bad[members[j]] != 0;
    if (member_bad) {  // reported by its member
      zero(true);
      return;
    }
    Mat3 F;
    domainGradient(d, F);
    const double J = det3(F.data());
    if (!(J > 0.0) || !std::isfinite(J)) {
      zero(true);
      atomicMin(first_bad_domain, static_cast<std::int64_t>(d));
      return;
    }
    // The rate enters through each element's own damping (the element pass), not here. The
    // stress and the energy density (the relaxed one for a viscoelastic law) in one evaluation.
    Stress3 s;
    double w = 0.0;
    if (law.kind == LawKind::NeoHookean) {
      s = neoHookeanStressEnergy3(F, law.neo_hookean, w);
    } else {
      const auto slot = static_cast<std::size_t>(history_slot[d]);
      const auto m = static_cast<std::size_t>(dmaterial[d]);
      const std::span<double> h(history + hstride * slot, hstride);
      s = m < hoisted_laws
              ? viscoelasticStressEnergy3(F, dt, law.prony, prony_steps[m], h, w)
              : viscoelasticStressEnergy3(F, dt, law.prony, pronyStep(law.prony, dt), h, w);
    }
    if (!finiteStress(s)) {
      zero(true);
      atomicMin(first_bad_domain, static_cast<std::int64_t>(d));
      return;
    }
    // P = J sigma F^-T = sigma cof(F), cof(F) the cofactor matrix.
    const double cof[9] = {
        F[4] * F[8] - F[5] * F[7], F[5] * F[6] - F[3] * F[8], F[3] * F[7] - F[4] * F[6],
        F[2] * F[7] - F[1] * F[8], F[0] * F[8] - F[2] * F[6], F[1] * F[6] - F[0] * F[7],
        F[1] * F[5] - F[2] * F[4], F[2] * F[3] - F[0] * F[5], F[0] * F[4] - F[1] * F[3]};
    const double sig[9] = {s.xx, s.xy, s.zx, s.xy, s.yy, s.yz, s.zx, s.yz, s.zz};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        out[3 * i + j] =
            sig[3 * i] * cof[j] + sig[3 * i + 1] * cof[3 + j] + sig[3 * i + 2] * cof[6 + j];
    out[9] = w;
    domain_bad[d] = 0;
  });

  // Only a failed pass reads the domains' flags: the elements on a failed domain get zero output.
  const bool any_bad = first_bad_tet.load() != kNone || first_bad_domain.load() != kNone;
  auto compute = [&](std::size_t e) {
    const MaterialLaw& law = laws[material[e]];
    bool bad = law.kind == LawKind::Rigid;
    if (any_bad) {
      bad = bad || tet_bad[e] != 0;
      for (std::size_t k = 0; k < parts && !bad; ++k)
        bad = domain_bad[static_cast<std::size_t>(domain_of[parts * e + k])] != 0;
    }
    if (bad) {
      clearTet(tets, e);
      return;
    }
    // The mean of the domains' records: Pbar (0-8), W (9).
    double mean[kV] = {};
    for (std::size_t k = 0; k < parts; ++k) {
      const double* rec = values + static_cast<std::size_t>(kV) *
                                       static_cast<std::size_t>(domain_of[parts * e + k]);
      for (int q = 0; q < kV; ++q) mean[q] += rec[q];
    }
    for (double& c : mean) c *= inv_parts;
    const double* Pbar = mean;
    const double V = volume0[e];
    // f_a = -V_e Pbar_e grad_X N_a; grad_X N_a (a = 1..3) is row a-1 of F0^-1.
    const double* r = inv_ref + 9 * e;
    double* f = force + 12 * e;
    f[0] = f[1] = f[2] = 0.0;
    for (int a = 1; a < 4; ++a) {
      const double* g = r + 3 * (a - 1);
      for (int i = 0; i < 3; ++i) {
        const double fi =
            -V * (Pbar[3 * i] * g[0] + Pbar[3 * i + 1] * g[1] + Pbar[3 * i + 2] * g[2]);
        f[3 * a + i] = fi;
        f[i] -= fi;
      }
    }
    // The element's stress is the one its forces correspond to: f_a = -v_e sigma_e grad_x N_a
    // with sigma_e = Pbar_e F_e^T / J_e, of which the symmetric part is kept (it is sigma(F) in a
    // uniform deformation).
    double F[9];
    const double* wF = weighted + 9 * e;
    for (int k = 0; k < 9; ++k) F[k] = wF[k] / V;
    const double inv_j = 1.0 / det3(F);
    auto pft = [&](int i, int j) {  // (Pbar F^T)_ij
      return Pbar[3 * i] * F[3 * j] + Pbar[3 * i + 1] * F[3 * j + 1] +
             Pbar[3 * i + 2] * F[3 * j + 2];
    };
    double sbar[6] = {pft(0, 0) * inv_j,
                      pft(1, 1) * inv_j,
                      pft(2, 2) * inv_j,
                      0.5 * (pft(0, 1) + pft(1, 0)) * inv_j,
                      0.5 * (pft(1, 2) + pft(2, 1)) * inv_j,
                      0.5 * (pft(2, 0) + pft(0, 2)) * inv_j};
    // The element's own damping eta sym(L_e), as in the Linear pass: damping is dissipation,
    // outside the smoothed energy.
    const double eta = law.kind == LawKind::NeoHookean ? law.neo_hookean.eta : law.prony.eta;
    if (eta != 0.0) {
      const std::int32_t* c = conn + 4 * e;
      const double* const pos[4] = {xs + 3 * c[0], xs + 3 * c[1], xs + 3 * c[2], xs + 3 * c[3]};
      const double* const vel[4] = {vs + 3 * c[0], vs + 3 * c[1], vs + 3 * c[2], vs + 3 * c[3]};
      double ed[3][3], lv[3][3], adj[3][3];
      edges(pos, ed);
      edges(vel, lv);
      cross(ed[1], ed[2], adj[0]);
      cross(ed[2], ed[0], adj[1]);
      cross(ed[0], ed[1], adj[2]);
      const double inv_det =
          1.0 / (ed[0][0] * adj[0][0] + ed[0][1] * adj[0][1] + ed[0][2] * adj[0][2]);
      double L[9];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          L[3 * i + j] =
              (lv[0][i] * adj[0][j] + lv[1][i] * adj[1][j] + lv[2][i] * adj[2][j]) * inv_det;
      const double h = 0.5 * eta;
      const double sv[6] = {eta * L[0],        eta * L[4],        eta * L[8],
                            h * (L[1] + L[3]), h * (L[5] + L[7]), h * (L[6] + L[2])};
      for (int q = 0; q < 6; ++q) sbar[q] += sv[q];
      constexpr double kMinusSixth = -1.0 / 6.0;
      for (int k = 0; k < 3; ++k) {
        const double ax = adj[k][0], ay = adj[k][1], az = adj[k][2];
        const double fx = kMinusSixth * (sv[0] * ax + sv[3] * ay + sv[5] * az);
        const double fy = kMinusSixth * (sv[3] * ax + sv[1] * ay + sv[4] * az);
        const double fz = kMinusSixth * (sv[5] * ax + sv[4] * ay + sv[2] * az);
        f[3 * (k + 1) + 0] += fx;
        f[3 * (k + 1) + 1] += fy;
        f[3 * (k + 1) + 2] += fz;
        f[0] -= fx;
        f[1] -= fy;
        f[2] -= fz;
      }
    }
    for (int q = 0; q < 6; ++q) stress[6 * e + static_cast<std::size_t>(q)] = sbar[q];
    energy[e] = V * mean[9];  // V_e / parts sum_d W_d
  };

  ElementForceReport report;
  {
    ScopedPhase phase(timers, "tet_forces");
    report.work = 0.5 * bookedWork(p, x, tets, compute);
  }
  const std::int64_t bad_tet = first_bad_tet.load(), bad_domain = first_bad_domain.load();
  if (bad_tet != kNone) {
    const auto e = static_cast<std::size_t>(bad_tet);
    report.first_inverted = bad_tet;
    report.inverted_jacobian = det3(weighted + 9 * e) / (volume0[e] * volume0[e] * volume0[e]);
  } else if (bad_domain != kNone) {
    const auto d = static_cast<std::size_t>(bad_domain);
    report.first_inverted = members[offsets[d]];
    Mat3 F;
    domainGradient(d, F);
    report.inverted_jacobian = det3(F.data());
  }
  return report;
}
}  // namespace

void TetState::resize(std::size_t n) {
  body.resize(n, 0);
  ply.resize(n, -1);
  inv_ref.assign(9 * n, 0.0);
  volume0.assign(n, 0.0);
  mass_scale.clear();
  stress.assign(6 * n, 0.0);
  strain_energy.assign(n, 0.0);
  nodal_force.assign(12 * n, 0.0);
  history_stride = 0;
  history.clear();
  history_slot.assign(n, -1);
  smoothing = TetSmoothing{};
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
  if (tets.smoothing.parts > 0) return computeSmoothedTetForces(p, x, v, tets, timers);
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

  std::atomic<std::int64_t> first_bad{kNone};

  auto clear = [&](std::size_t e) { clearTet(tets, e); };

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

  ElementForceReport report;
  {
    ScopedPhase phase(timers, "tet_forces");
    report.work = 0.5 * bookedWork(p, x, tets, compute);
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

void setTetFormulation(TetState& tets, TetFormulation formulation,
                       std::span<const MaterialLaw> laws,
                       std::span<const std::uint8_t> open_faces) {
  const std::size_t n = tets.count();
  if (tets.material.size() != n || tets.nodes.size() != 4 * n || tets.body.size() != n)
    throw std::invalid_argument("setTetFormulation: nodes, material or body has the wrong size");
  std::size_t terms = 0;
  bool viscoelastic = false;
  for (std::size_t e = 0; e < n; ++e)
    if (tets.material[e] < 0 || static_cast<std::size_t>(tets.material[e]) >= laws.size())
      throw std::out_of_range("setTetFormulation: tetrahedron " + std::to_string(e) +
                              " names a material outside the table");
  for (const MaterialLaw& law : laws) {
    if (law.kind != LawKind::Viscoelastic) continue;
    viscoelastic = true;
    terms = std::max(terms, law.prony.shear.size());
  }
  const int stride = viscoelastic ? pronyHistoryStride3(terms) : 0;
  auto keeps = [&](std::int32_t m) {
    return laws[static_cast<std::size_t>(m)].kind == LawKind::Viscoelastic;
  };
  if (formulation == TetFormulation::Linear) {
    tets.smoothing = TetSmoothing{};
    tets.assignHistory(stride, [&](std::size_t e) { return keeps(tets.material[e]); });
    return;
  }
  TetSmoothing next = buildTetSmoothing(formulation, tets.nodes, tets.material, tets.body,
                                        tets.volume0, open_faces);
  const std::size_t domains = next.count();
  next.history_stride = stride;
  std::int32_t slots = 0;
  for (std::size_t d = 0; d < domains; ++d)
    if (stride > 0 && keeps(next.material[d])) next.history_slot[d] = slots++;
  const auto ustride = static_cast<std::size_t>(stride);
  next.history.assign(ustride * static_cast<std::size_t>(slots), 0.0);
  // A rebuild after facets opened: each new domain lies within the old domain of any of its parts
  // and takes that domain's history, so the law carries on where it was.
  const TetSmoothing& old = tets.smoothing;
  if (old.formulation == formulation && old.domain_of.size() == next.domain_of.size() &&
      old.history_stride == stride && stride > 0) {
    std::vector<std::uint8_t> done(domains, 0);
    for (std::size_t q = 0; q < next.domain_of.size(); ++q) {
      const auto d = static_cast<std::size_t>(next.domain_of[q]);
      if (done[d]) continue;
      done[d] = 1;
      const auto od = static_cast<std::size_t>(old.domain_of[q]);
      if (next.history_slot[d] < 0 || old.history_slot[od] < 0) continue;
      const auto from =
          old.history.begin() +
          static_cast<std::ptrdiff_t>(ustride * static_cast<std::size_t>(old.history_slot[od]));
      std::copy(
          from, from + static_cast<std::ptrdiff_t>(ustride),
          next.history.begin() + static_cast<std::ptrdiff_t>(
                                     ustride * static_cast<std::size_t>(next.history_slot[d])));
    }
  }
  tets.smoothing = std::move(next);
  tets.assignHistory(0, [](std::size_t) { return false; });
}

double tetDomainsEnergy(const TetState& tets, std::span<const MaterialLaw> materials,
                        std::span<const double> x, std::span<const std::int32_t> domains) {
  const TetSmoothing& sm = tets.smoothing;
  const double inv_parts = 1.0 / static_cast<double>(sm.parts);
  double total = 0.0;
  for (std::int32_t id : domains) {
    const auto d = static_cast<std::size_t>(id);
    const MaterialLaw& law = materials[static_cast<std::size_t>(sm.material[d])];
    if (law.kind == LawKind::Rigid) continue;
    Mat3 F{};
    const double scale = inv_parts / sm.volume[d];
    for (std::int32_t j = sm.offsets[d]; j < sm.offsets[d + 1]; ++j) {
      const auto e = static_cast<std::size_t>(sm.members[static_cast<std::size_t>(j)]);
      const std::int32_t* c = &tets.nodes[4 * e];
      const double* const pos[4] = {
          &x[3 * static_cast<std::size_t>(c[0])], &x[3 * static_cast<std::size_t>(c[1])],
          &x[3 * static_cast<std::size_t>(c[2])], &x[3 * static_cast<std::size_t>(c[3])]};
      Mat3 Fe;
      deformationGradient(pos, &tets.inv_ref[9 * e], Fe.data());
      const double w = tets.volume0[e] * scale;
      for (std::size_t k = 0; k < 9; ++k) F[k] += w * Fe[k];
    }
    total += energyDensity(law, F) * sm.volume[d];
  }
  return total;
}

double tetStrainEnergy(const TetState& tets, std::span<const MaterialLaw> materials,
                       std::span<const double> x) {
  const std::int32_t* conn = tets.nodes.data();
  const double* xs = x.data();
  auto gradientOf = [&](std::size_t e, Mat3& F) {
    const std::int32_t* c = conn + 4 * e;
    const double* const pos[4] = {xs + 3 * c[0], xs + 3 * c[1], xs + 3 * c[2], xs + 3 * c[3]};
    deformationGradient(pos, &tets.inv_ref[9 * e], F.data());
  };
  const TetSmoothing& sm = tets.smoothing;
  if (sm.parts == 0) {
    return parallelSum(tets.count(), [&](std::size_t e) {
      const MaterialLaw& law = materials[static_cast<std::size_t>(tets.material[e])];
      if (law.kind == LawKind::Rigid) return 0.0;
      Mat3 F;
      gradientOf(e, F);
      return energyDensity(law, F) * tets.volume0[e];
    });
  }
  const double inv_parts = 1.0 / static_cast<double>(sm.parts);
  return parallelSum(sm.count(), [&](std::size_t d) {
    const MaterialLaw& law = materials[static_cast<std::size_t>(sm.material[d])];
    if (law.kind == LawKind::Rigid) return 0.0;
    Mat3 F{};
    const double scale = inv_parts / sm.volume[d];
    for (std::int32_t j = sm.offsets[d]; j < sm.offsets[d + 1]; ++j) {
      const auto e = static_cast<std::size_t>(sm.members[static_cast<std::size_t>(j)]);
      Mat3 Fe;
      gradientOf(e, Fe);
      const double w = tets.volume0[e] * scale;
      for (std::size_t k = 0; k < 9; ++k) F[k] += w * Fe[k];
    }
    return energyDensity(law, F) * sm.volume[d];
  });
}

void lumpTetMasses(const TetState& tets, std::span<const MaterialLaw> materials,
                   std::span<double> mass) {
  const std::size_t n = tets.count();
  if (tets.nodes.size() != 4 * n || tets.material.size() != n)
    throw std::invalid_argument("lumpTetMasses: tets.nodes or tets.material has the wrong size");
  if (!tets.mass_scale.empty() && tets.mass_scale.size() != n)
    throw std::invalid_argument("lumpTetMasses: tets.mass_scale has the wrong size");
  for (std::size_t e = 0; e < n; ++e) {
    const auto m = static_cast<std::size_t>(tets.material[e]);
    if (m >= materials.size())
      throw std::out_of_range("lumpTetMasses: element " + std::to_string(e) +
                              " names a material outside the table");
    const double quarter = 0.25 * tets.densityOf(e, materials) * tets.volume0[e];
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
