// The tetrahedron force kernel (tet_forces.hpp): the V6 patch test on a distorted cube mesh, rigid
// motions, per-element balance of force and moment, forces as minus the energy gradient, the work
// booked over a step, inversion and rigid laws, thread-count independence, and lumped masses.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <utility>
#include <vector>

#include "fdem/solver/kernels/materials3d.hpp"
#include "fdem/solver/kernels/tet_forces.hpp"
#include "fdem/solver/state.hpp"

namespace {

using namespace fdem::solver;

// Records a measured figure in the test's XML output (--gtest_output=xml), to 3 digits.
void record(const char* key, double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", value);
  ::testing::Test::RecordProperty(key, text);
}

// Deterministic pseudo-random numbers in [-1, 1) (no global state).
struct Lcg {
  std::uint64_t s;
  double next() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) / 4503599627370496.0 - 1.0;  // 2^52
  }
};

Mat3 mul(const Mat3& a, const Mat3& b) {
  Mat3 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[3 * i + j] += a[3 * i + k] * b[3 * k + j];
  return c;
}
double det(const Mat3& F) {
  return F[0] * (F[4] * F[8] - F[5] * F[7]) - F[1] * (F[3] * F[8] - F[5] * F[6]) +
         F[2] * (F[3] * F[7] - F[4] * F[6]);
}
Mat3 inverse(const Mat3& F) {
  const double J = det(F);
  return {(F[4] * F[8] - F[5] * F[7]) / J, (F[2] * F[7] - F[1] * F[8]) / J,
          (F[1] * F[5] - F[2] * F[4]) / J, (F[5] * F[6] - F[3] * F[8]) / J,
          (F[0] * F[8] - F[2] * F[6]) / J, (F[2] * F[3] - F[0] * F[5]) / J,
          (F[3] * F[7] - F[4] * F[6]) / J, (F[1] * F[6] - F[0] * F[7]) / J,
          (F[0] * F[4] - F[1] * F[3]) / J};
}
Mat3 rotation(double angle, double ax, double ay, double az) {
  const double n = std::sqrt(ax * ax + ay * ay + az * az);
  ax /= n;
  ay /= n;
  az /= n;
  const double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  return {c + t * ax * ax,      t * ax * ay - s * az, t * ax * az + s * ay,
          t * ax * ay + s * az, c + t * ay * ay,      t * ay * az - s * ax,
          t * ax * az - s * ay, t * ay * az + s * ax, c + t * az * az};
}
// y = A x + c for every node of X.
std::vector<double> mapped(const std::vector<double>& X, const Mat3& A,
                           const std::array<double, 3>& c) {
  std::vector<double> y(X.size());
  for (std::size_t i = 0; i < X.size() / 3; ++i)
    for (int r = 0; r < 3; ++r)
      y[3 * i + r] =
          A[3 * r] * X[3 * i] + A[3 * r + 1] * X[3 * i + 1] + A[3 * r + 2] * X[3 * i + 2] + c[r];
  return y;
}
double maxAbs(std::span<const double> a) {
  double m = 0.0;
  for (double c : a) m = std::max(m, std::abs(c));
  return m;
}

struct Mesh {
  std::vector<double> X;               // [3 n]
  std::vector<std::int32_t> tet;       // positively oriented [4 m]
  std::vector<std::uint8_t> boundary;  // node on the cube's surface
};

// An n^3 grid of cubes of side h, each cut into the 6 Kuhn tetrahedra along its main diagonal
// (the same cut in every cell, so the faces match), interior nodes moved by up to `jitter` h in
// each coordinate.
Mesh distortedCube(int n, double h, double jitter, std::uint64_t seed) {
  Lcg rng{seed};
  Mesh m;
  auto id = [&](int i, int j, int k) {
    return static_cast<std::int32_t>((k * (n + 1) + j) * (n + 1) + i);
  };
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const bool edge = i == 0 || j == 0 || k == 0 || i == n || j == n || k == n;
        const int g[3] = {i, j, k};
        for (int d = 0; d < 3; ++d) m.X.push_back(h * (g[d] + (edge ? 0.0 : jitter * rng.next())));
        m.boundary.push_back(edge ? 1 : 0);
      }
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        for (const auto& p : perms) {
          int c[3] = {i, j, k};
          std::int32_t t[4];
          t[0] = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[p[s]];
            t[s + 1] = id(c[0], c[1], c[2]);
          }
          // Odd permutations give negatively oriented tetrahedra: swap two nodes.
          const bool odd = p[0] == 0 ? p[1] == 2 : p[0] == 1 ? p[1] == 0 : p[1] == 1;
          if (odd) std::swap(t[1], t[2]);
          m.tet.insert(m.tet.end(), t, t + 4);
        }
  return m;
}

struct Model {
  TetState tets;
  NodeIncidence inc;
};

Model buildModel(const Mesh& m, const std::vector<std::int32_t>& material,
                 const std::vector<MaterialLaw>& laws, int history_stride) {
  Model mod;
  TetState& t = mod.tets;
  const std::size_t ne = m.tet.size() / 4;
  t.nodes = m.tet;
  t.material = material;
  t.resize(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    const std::int32_t* c = &m.tet[4 * e];
    EXPECT_TRUE(tetReferenceGeometry(&m.X[3 * c[0]], &m.X[3 * c[1]], &m.X[3 * c[2]], &m.X[3 * c[3]],
                                     &t.inv_ref[9 * e], t.volume0[e]))
        << "element " << e;
  }
  t.assignHistory(history_stride,
                  [&](std::size_t e) { return laws[material[e]].kind == LawKind::Viscoelastic; });
  mod.inc = buildNodeIncidence(m.X.size() / 3, t.nodes, 4);
  return mod;
}

Stress3 stressOf(const TetState& t, std::size_t e) {
  const double* s = &t.stress[6 * e];
  return {s[0], s[1], s[2], s[3], s[4], s[5]};
}
double stressDifference(const Stress3& a, const Stress3& b) {
  const double d[6] = {a.xx - b.xx, a.yy - b.yy, a.zz - b.zz,
                       a.xy - b.xy, a.yz - b.yz, a.zx - b.zx};
  const double s[6] = {b.xx, b.yy, b.zz, b.xy, b.yz, b.zx};
  return maxAbs(d) / maxAbs(s);
}

MaterialLaw glassLaw(double eta) {
  MaterialLaw law;
  law.kind = LawKind::NeoHookean;
  law.density = 2500.0;
  law.neo_hookean = {20.6e9, 28.7e9, eta};  // E = 70 GPa, nu = 0.22
  return law;
}
MaterialLaw pvbLaw(double eta) {
  MaterialLaw law;
  law.kind = LawKind::Viscoelastic;
  law.density = 1100.0;
  law.prony = {2e9, 0.69e6, {999.31e6, 1e6}, {12.6, 1000.0}, eta};
  return law;
}

// ---------------------------------------------------------------------------------------------
// V6 patch test

struct PatchResult {
  double stress_error = 0.0;    // worst element, relative to the law's stress
  double interior_force = 0.0;  // worst interior node, relative to the largest element force
  double net_force = 0.0;       // |sum of all node forces|, same scale
  double gather_error = 0.0;    // gathered against scattered node forces, same scale
};

// x = F X + c (v = A X) on the distorted 3x3x3 cube: every element has the law's stress at
// (F, L = A F^-1), interior nodes are in equilibrium, and the whole mesh's forces sum to zero.
PatchResult runPatch(const MaterialLaw& law, int steps) {
  const Mesh mesh = distortedCube(3, 0.01, 0.2, 31);
  const std::size_t ne = mesh.tet.size() / 4, nn = mesh.X.size() / 3;
  const std::vector<MaterialLaw> table{law};
  const int stride = law.kind == LawKind::Viscoelastic ? pronyHistoryStride3(2) : 0;
  Model mod = buildModel(mesh, std::vector<std::int32_t>(ne, 0), table, stride);
  std::vector<double> ref_history(static_cast<std::size_t>(stride), 0.0);
  const double dt = 1e-4;
  PatchResult r;
  for (int n = 1; n <= steps; ++n) {
    const double a = 0.1 * n;
    const Mat3 F = mul(rotation(0.4 * a, 1, -2, 0.5),
                       Mat3{1.0 + 0.8 * a, 0.3 * a, -0.2 * a, 0.1 * a, 1.0 - 0.25 * a, 0.15 * a,
                            0.05 * a, -0.3 * a, 1.0 + 0.4 * a});
    const Mat3 A{0.3, -1.0, 0.2, 0.5, 0.1, -0.7, 0.4, 0.9, -0.2};  // 1/s
    const std::vector<double> x = mapped(mesh.X, F, {0.2, -0.1, 0.05});
    const std::vector<double> v = mapped(mesh.X, A, {0.3, 0.0, -2.0});
    const ElementForceReport rep = computeTetForces({table, dt}, x, v, mod.tets);
    EXPECT_EQ(rep.first_inverted, -1);
    const Mat3 L = mul(A, inverse(F));
    const Stress3 want = law.kind == LawKind::NeoHookean
                             ? neoHookeanStress3(F, L, law.neo_hookean)
                             : viscoelasticStress3(F, L, dt, law.prony, ref_history);
    for (std::size_t e = 0; e < ne; ++e)
      r.stress_error = std::max(r.stress_error, stressDifference(stressOf(mod.tets, e), want));
    std::vector<double> f(3 * nn);
    gatherTetForces(mod.inc, mod.tets.nodal_force, f);
    const double scale = maxAbs(mod.tets.nodal_force);
    EXPECT_GT(scale, 0.0);
    // The gather against a plain scatter-add of every element's four forces.
    std::vector<double> scattered(3 * nn, 0.0);
    for (std::size_t e = 0; e < ne; ++e)
      for (int node = 0; node < 4; ++node)
        for (int k = 0; k < 3; ++k)
          scattered[3 * static_cast<std::size_t>(mesh.tet[4 * e + node]) + k] +=
              mod.tets.nodal_force[12 * e + 3 * node + k];
    for (std::size_t i = 0; i < 3 * nn; ++i)
      r.gather_error = std::max(r.gather_error, std::abs(f[i] - scattered[i]) / scale);
    std::array<double, 3> total{};
    for (std::size_t i = 0; i < nn; ++i) {
      for (int k = 0; k < 3; ++k) total[k] += f[3 * i + k];
      if (mesh.boundary[i]) continue;
      for (int k = 0; k < 3; ++k)
        r.interior_force = std::max(r.interior_force, std::abs(f[3 * i + k]) / scale);
    }
    r.net_force = std::max(r.net_force, maxAbs(total) / scale);
  }
  return r;
}

TEST(TetPatchTest, NeoHookeanWithDampingOnDistortedCube) {
  const PatchResult r = runPatch(glassLaw(2.0e9), 3);  // eta |L| ~ 10 % of the stress
  EXPECT_LT(r.stress_error, 1e-12);
  EXPECT_LT(r.interior_force, 1e-10);
  EXPECT_LT(r.net_force, 1e-10);
  EXPECT_LT(r.gather_error, 1e-14);
  record("stress_error", r.stress_error);
  record("interior_force", r.interior_force);
  record("net_force", r.net_force);
}

TEST(TetPatchTest, ViscoelasticOverSeveralStepsOnDistortedCube) {
  const PatchResult r = runPatch(pvbLaw(10.0), 4);
  EXPECT_LT(r.stress_error, 1e-12);
  EXPECT_LT(r.interior_force, 1e-10);
  EXPECT_LT(r.net_force, 1e-10);
  EXPECT_LT(r.gather_error, 1e-14);
  record("stress_error", r.stress_error);
  record("interior_force", r.interior_force);
  record("net_force", r.net_force);
}

// ---------------------------------------------------------------------------------------------
// Rigid motion, balance of force and moment

// A rigid rotation and translation of the stress-free mesh, spinning rigidly (v = W (x - c), W
// skew): no strain and no rate of deformation, so no force, damped or not.
TEST(TetKernel, RigidMotionGivesZeroForce) {
  const Mesh mesh = distortedCube(3, 0.01, 0.2, 5);
  const std::size_t ne = mesh.tet.size() / 4, nn = mesh.X.size() / 3;
  const std::vector<MaterialLaw> table{glassLaw(5.0e3), pvbLaw(10.0)};
  std::vector<std::int32_t> material(ne);
  for (std::size_t e = 0; e < ne; ++e) material[e] = static_cast<std::int32_t>(e % 2);
  Model mod = buildModel(mesh, material, table, pronyHistoryStride3(2));
  const Mat3 R = rotation(2.1, 0.4, 1.0, -0.6);
  const std::array<double, 3> c{0.5, -0.3, 1.2};
  const std::vector<double> x = mapped(mesh.X, R, c);
  const double w[3] = {300.0, -150.0, 80.0};  // rad/s
  const Mat3 W{0.0, -w[2], w[1], w[2], 0.0, -w[0], -w[1], w[0], 0.0};
  const std::vector<double> v = mapped(mesh.X, mul(W, R), {0.0, 0.0, 0.0});
  ASSERT_EQ(computeTetForces({table, 1e-6}, x, v, mod.tets).first_inverted, -1);
  std::vector<double> f(3 * nn);
  gatherTetForces(mod.inc, mod.tets.nodal_force, f);
  // The force a strain of 1 would give an element: mu h^2.
  const double unit = table[0].neo_hookean.mu * 0.01 * 0.01;
  EXPECT_LT(maxAbs(mod.tets.nodal_force), 1e-12 * unit);
  EXPECT_LT(maxAbs(f), 1e-12 * unit);
  record("max_force_over_mu_h2", maxAbs(mod.tets.nodal_force) / unit);
}

// Under a large non-uniform deformation, away from the origin, each element's four forces sum to
// zero and have no moment about the origin (the kernel conserves momentum and angular momentum).
TEST(TetKernel, ElementForcesHaveNoNetForceOrMoment) {
  const Mesh mesh = distortedCube(3, 0.01, 0.2, 8);
  const std::size_t ne = mesh.tet.size() / 4;
  const std::vector<MaterialLaw> table{glassLaw(5.0e3)};
  Model mod = buildModel(mesh, std::vector<std::int32_t>(ne, 0), table, 0);
  Lcg rng{17};
  std::vector<double> x = mapped(mesh.X, rotation(0.7, 1, 1, 0), {0.3, 0.2, -0.4});
  std::vector<double> v(x.size());
  for (double& c : x) c += 1e-3 * rng.next();
  for (double& c : v) c = rng.next();
  ASSERT_EQ(computeTetForces({table, 1e-6}, x, v, mod.tets).first_inverted, -1);
  double worst_force = 0.0, worst_moment = 0.0;
  for (std::size_t e = 0; e < ne; ++e) {
    const double* f = &mod.tets.nodal_force[12 * e];
    double sum[3] = {0, 0, 0}, moment[3] = {0, 0, 0}, f_abs = 0.0, m_abs = 0.0;
    for (int a = 0; a < 4; ++a) {
      const double* p = &x[3 * static_cast<std::size_t>(mesh.tet[4 * e + a])];
      const double* fa = f + 3 * a;
      const double m[3] = {p[1] * fa[2] - p[2] * fa[1], p[2] * fa[0] - p[0] * fa[2],
                           p[0] * fa[1] - p[1] * fa[0]};
      for (int k = 0; k < 3; ++k) {
        sum[k] += fa[k];
        moment[k] += m[k];
        f_abs = std::max(f_abs, std::abs(fa[k]));
        m_abs = std::max(m_abs, std::abs(m[k]));
      }
    }
    ASSERT_GT(f_abs, 0.0);
    worst_force = std::max(worst_force, maxAbs(sum) / f_abs);
    worst_moment = std::max(worst_moment, maxAbs(moment) / m_abs);
  }
  EXPECT_LT(worst_force, 1e-14);
  EXPECT_LT(worst_moment, 1e-12);
  record("worst_force", worst_force);
  record("worst_moment", worst_moment);
}

// A stretched tetrahedron pulls its nodes back (the sign of f_a = 1/3 sigma A_a n_a).
TEST(TetKernel, StretchedElementPullsItsNodesBack) {
  Mesh m;
  m.X = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  m.tet = {0, 1, 2, 3};
  const std::vector<MaterialLaw> table{glassLaw(0.0)};
  Model mod = buildModel(m, {0}, table, 0);
  EXPECT_DOUBLE_EQ(mod.tets.volume0[0], 1.0 / 6.0);
  std::vector<double> x = m.X;
  x[3] = 1.01;  // node 1 moved along +x
  computeTetForces({table, 0.0}, x, std::vector<double>(12, 0.0), mod.tets);
  EXPECT_LT(mod.tets.nodal_force[3], 0.0);
  EXPECT_GT(mod.tets.nodal_force[0], 0.0);
  EXPECT_GT(mod.tets.stress[0], 0.0);
}

// ---------------------------------------------------------------------------------------------
// Energy: f = -dU/dx, and the booked work

struct OneTet {
  Model mod;
  std::vector<double> x, v;
};

OneTet oneTet(const std::vector<MaterialLaw>& table, int stride) {
  Mesh m;
  m.X = {0.1, -0.2, 0.05, 1.3, 0.1, -0.1, 0.4, 0.9, 0.2, 0.3, 0.2, 1.1};
  m.tet = {0, 1, 2, 3};
  OneTet o{buildModel(m, {0}, table, stride), {}, std::vector<double>(12, 0.0)};
  // A large, non-symmetric deformation with rotation and translation.
  const Mat3 F =
      mul(rotation(0.5, 1, 2, 3), Mat3{1.4, 0.35, -0.1, -0.1, 0.8, 0.2, 0.15, -0.25, 1.1});
  o.x = mapped(m.X, F, {0.2, -0.3, 0.1});
  return o;
}

double worstForceGradientMismatch(const MaterialLaw& law, int stride) {
  const std::vector<MaterialLaw> table{law};
  OneTet o = oneTet(table, stride);
  const TetForceParams p{table, 1e-3};
  EXPECT_EQ(computeTetForces(p, o.x, o.v, o.mod.tets).first_inverted, -1);
  const std::vector<double> f = o.mod.tets.nodal_force;
  const double f_max = maxAbs(f);
  EXPECT_GT(f_max, 0.0);
  auto energy = [&](const std::vector<double>& x) {
    OneTet q = o;
    computeTetForces(p, x, q.v, q.mod.tets);
    return q.mod.tets.strain_energy[0];
  };
  double worst = 0.0;
  for (int dof = 0; dof < 12; ++dof) {
    const double h = 1e-6;
    std::vector<double> xp = o.x, xm = o.x;
    xp[dof] += h;
    xm[dof] -= h;
    const double grad = (energy(xp) - energy(xm)) / (2 * h);
    worst = std::max(worst, std::abs(f[dof] + grad) / f_max);
  }
  return worst;
}

TEST(TetEnergy, NeoHookeanForcesAreMinusEnergyGradient) {
  MaterialLaw law;
  law.neo_hookean = {2.0, 1.0, 0.0};
  const double worst = worstForceGradientMismatch(law, 0);
  EXPECT_LT(worst, 1e-6);
  record("worst_relative", worst);
}

TEST(TetEnergy, ViscoelasticWithoutPronyTermsForcesAreMinusEnergyGradient) {
  MaterialLaw law;
  law.kind = LawKind::Viscoelastic;
  law.prony = {3.0, 0.7, {0.0, 0.0}, {20.0, 400.0}, 0.0};
  const double worst = worstForceGradientMismatch(law, pronyHistoryStride3(2));
  EXPECT_LT(worst, 1e-6);
  record("worst_relative", worst);
}

// Along a non-uniform loading path in 40 steps, the work booked by the kernel (trapezoid of the
// forces before and after each step) is minus the change of the stored energy; the first pass,
// without x_prev, books none.
TEST(TetEnergy, BookedWorkIsMinusEnergyChange) {
  const Mesh mesh = distortedCube(3, 0.01, 0.2, 12);
  const std::size_t ne = mesh.tet.size() / 4;
  const std::vector<MaterialLaw> table{glassLaw(0.0)};
  Model mod = buildModel(mesh, std::vector<std::int32_t>(ne, 0), table, 0);
  Lcg rng{3};
  std::vector<double> u(mesh.X.size());
  for (double& c : u) c = 2e-4 * rng.next();  // up to 2 % of the spacing, per step 0.05 %
  auto at = [&](double s) {
    std::vector<double> x = mesh.X;
    for (std::size_t i = 0; i < x.size(); ++i) x[i] += s * u[i] + 0.1 * s * mesh.X[i];
    return x;
  };
  const std::vector<double> v(mesh.X.size(), 0.0);
  auto stored = [&] {
    return std::accumulate(mod.tets.strain_energy.begin(), mod.tets.strain_energy.end(), 0.0);
  };
  std::vector<double> x_prev = at(0.0);
  EXPECT_EQ(computeTetForces({table, 0.0}, x_prev, v, mod.tets).work, 0.0);
  const double e0 = stored();
  double work = 0.0;
  const int steps = 40;
  for (int n = 1; n <= steps; ++n) {
    const std::vector<double> x = at(static_cast<double>(n) / steps);
    work += computeTetForces({table, 0.0, x_prev}, x, v, mod.tets).work;
    x_prev = x;
  }
  const double de = stored() - e0;
  ASSERT_GT(de, 0.0);
  EXPECT_LT(work, 0.0);
  const double error = std::abs(work + de) / de;
  EXPECT_LT(error, 1e-4);
  record("relative_error", error);
}

// ---------------------------------------------------------------------------------------------
// Inversion and the rigid law

// Independent tetrahedra (their own nodes each), the reference one shifted along x.
Mesh separateTets(std::size_t count) {
  Mesh m;
  const double t[12] = {0, 0, 0, 1, 0.1, 0, 0.2, 1, 0.1, 0.1, 0.2, 0.9};
  for (std::size_t e = 0; e < count; ++e) {
    for (int a = 0; a < 4; ++a) {
      m.X.push_back(t[3 * a] + 2.0 * static_cast<double>(e));
      m.X.push_back(t[3 * a + 1]);
      m.X.push_back(t[3 * a + 2]);
      m.tet.push_back(static_cast<std::int32_t>(4 * e + a));
    }
  }
  return m;
}

// Swaps the current positions of an element's nodes 1 and 2: J = -1 exactly.
void invert(std::vector<double>& x, std::size_t e) {
  for (int k = 0; k < 3; ++k) std::swap(x[3 * (4 * e + 1) + k], x[3 * (4 * e + 2) + k]);
}

TEST(TetKernel, ReportsLowestInvertedElementAndClearsTheBadOnes) {
  const Mesh m = separateTets(7);
  MaterialLaw rigid;
  rigid.kind = LawKind::Rigid;
  const std::vector<MaterialLaw> table{glassLaw(0.0), rigid};
  const std::vector<std::int32_t> material{0, 1, 0, 0, 0, 0, 0};
  Model mod = buildModel(m, material, table, 0);
  std::vector<double> x = mapped(m.X, Mat3{1.01, 0.02, 0, 0, 0.99, 0.01, 0, 0, 1.02}, {0, 0, 0});
  invert(x, 4);
  invert(x, 2);
  x[3 * (4 * 5 + 3) + 1] = std::numeric_limits<double>::quiet_NaN();
  // Old values everywhere: the bad and the rigid elements must be cleared, not left as they were.
  std::fill(mod.tets.stress.begin(), mod.tets.stress.end(), 7.0);
  std::fill(mod.tets.nodal_force.begin(), mod.tets.nodal_force.end(), 7.0);
  std::fill(mod.tets.strain_energy.begin(), mod.tets.strain_energy.end(), 7.0);
  const ElementForceReport rep =
      computeTetForces({table, 0.0}, x, std::vector<double>(x.size(), 0.0), mod.tets);
  EXPECT_EQ(rep.first_inverted, 2);
  EXPECT_NEAR(rep.inverted_jacobian, -det(Mat3{1.01, 0.02, 0, 0, 0.99, 0.01, 0, 0, 1.02}), 1e-13);
  for (std::size_t e : {1u, 2u, 4u, 5u}) {
    for (int k = 0; k < 12; ++k) EXPECT_EQ(mod.tets.nodal_force[12 * e + k], 0.0) << e;
    for (int k = 0; k < 6; ++k) EXPECT_EQ(mod.tets.stress[6 * e + k], 0.0) << e;
    EXPECT_EQ(mod.tets.strain_energy[e], 0.0) << e;
  }
  for (std::size_t e : {0u, 3u, 6u}) {
    EXPECT_NE(mod.tets.stress[6 * e], 7.0);
    EXPECT_GT(mod.tets.strain_energy[e], 0.0);
  }
}

// The same in a parallel pass: the lowest of several inverted elements, whatever the threads.
TEST(TetKernel, ReportsLowestInvertedElementOnTwoThreads) {
  const std::size_t ne = 6000;
  const Mesh m = separateTets(ne);
  const std::vector<MaterialLaw> table{glassLaw(0.0)};
  std::vector<double> x = m.X;
  for (std::size_t e : {5400u, 3100u, 4000u}) invert(x, e);
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    Model mod = buildModel(m, std::vector<std::int32_t>(ne, 0), table, 0);
    const ElementForceReport rep =
        computeTetForces({table, 0.0}, x, std::vector<double>(x.size(), 0.0), mod.tets);
    EXPECT_EQ(rep.first_inverted, 3100);
    EXPECT_NEAR(rep.inverted_jacobian, -1.0, 1e-14);
  }
  omp_set_num_threads(omp_get_num_procs());
}

// ---------------------------------------------------------------------------------------------
// Thread-count independence

// 13 182 tetrahedra and 2744 nodes (both above the serial threshold) with scattered numbering,
// mixed laws with damping, a random deformation and the work booked over three steps: forces,
// gather, stress, history and work are bitwise equal on 1 and 2 threads.
TEST(TetKernel, ForcesAreBitwiseIndependentOfThreadCount) {
  Mesh mesh = distortedCube(13, 0.01, 0.2, 4242);
  const std::size_t ne = mesh.tet.size() / 4, nn = mesh.X.size() / 3;
  ASSERT_GT(ne, static_cast<std::size_t>(kParallelThreshold));
  ASSERT_GT(nn, static_cast<std::size_t>(kParallelThreshold));
  std::vector<std::int32_t> perm(nn);
  std::iota(perm.begin(), perm.end(), 0);
  Lcg rng{2024};
  for (std::size_t i = nn - 1; i > 0; --i) {
    const auto j = static_cast<std::size_t>((rng.next() + 1.0) * 0.5 * static_cast<double>(i + 1));
    std::swap(perm[i], perm[std::min(j, i)]);
  }
  std::vector<double> X(3 * nn);
  for (std::size_t i = 0; i < nn; ++i)
    for (int k = 0; k < 3; ++k) X[3 * perm[i] + k] = mesh.X[3 * i + k];
  for (std::int32_t& n : mesh.tet) n = perm[n];
  mesh.X = X;

  MaterialLaw rigid;
  rigid.kind = LawKind::Rigid;
  const std::vector<MaterialLaw> table{glassLaw(50.0), pvbLaw(10.0), rigid};
  std::vector<std::int32_t> material(ne);
  for (std::size_t e = 0; e < ne; ++e) material[e] = static_cast<std::int32_t>((e / 7) % 3);
  std::vector<std::vector<double>> xs(4, std::vector<double>(3 * nn));
  std::vector<double> v(3 * nn);
  for (std::size_t i = 0; i < 3 * nn; ++i) {
    for (std::size_t s = 0; s < xs.size(); ++s)
      xs[s][i] = mesh.X[i] * (1.0 + 0.01 * static_cast<double>(s) * (i % 3 ? -0.5 : 1.0)) +
                 2e-4 * rng.next();
    v[i] = 3.0 * rng.next();
  }
  struct Run {
    std::vector<double> f;
    TetState tets;
    std::vector<double> work;  // per step
  };
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    Model mod = buildModel(mesh, material, table, pronyHistoryStride3(2));
    Run r{std::vector<double>(3 * nn), {}, {}};
    computeTetForces({table, 1e-6}, xs[0], v, mod.tets);
    for (std::size_t s = 1; s < xs.size(); ++s) {
      const ElementForceReport rep = computeTetForces({table, 1e-6, xs[s - 1]}, xs[s], v, mod.tets);
      EXPECT_EQ(rep.first_inverted, -1);
      r.work.push_back(rep.work);
      gatherTetForces(mod.inc, mod.tets.nodal_force, r.f);
    }
    r.tets = std::move(mod.tets);
    return r;
  };
  const Run a = run(1);
  const Run b = run(2);
  omp_set_num_threads(omp_get_num_procs());
  auto same = [](const std::vector<double>& p, const std::vector<double>& q) {
    return p.size() == q.size() && std::memcmp(p.data(), q.data(), p.size() * sizeof(double)) == 0;
  };
  EXPECT_GT(maxAbs(a.f), 0.0);
  EXPECT_TRUE(same(a.f, b.f));
  EXPECT_TRUE(same(a.tets.nodal_force, b.tets.nodal_force));
  EXPECT_TRUE(same(a.tets.stress, b.tets.stress));
  EXPECT_TRUE(same(a.tets.strain_energy, b.tets.strain_energy));
  EXPECT_TRUE(same(a.tets.history, b.tets.history));
  for (double w : a.work) EXPECT_NE(w, 0.0);
  EXPECT_TRUE(same(a.work, b.work));
}

// ---------------------------------------------------------------------------------------------
// Geometry, masses, input checks

TEST(TetKernel, ReferenceGeometry) {
  const double X[12] = {0.1, 0.2, 0.3, 1.2, 0.1, 0.4, 0.3, 0.9, 0.2, 0.2, 0.4, 1.5};
  double inv[9], vol = 0.0;
  ASSERT_TRUE(tetReferenceGeometry(X, X + 3, X + 6, X + 9, inv, vol));
  Mat3 F0;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) F0[3 * i + k] = X[3 * (k + 1) + i] - X[i];
  EXPECT_NEAR(vol, det(F0) / 6.0, 1e-15);
  Mat3 R;
  std::copy(inv, inv + 9, R.begin());
  const Mat3 I = mul(F0, R);
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(I[i], i % 4 == 0 ? 1.0 : 0.0, 1e-14);
  // Negatively oriented (nodes 1 and 2 swapped) and degenerate (flat) tetrahedra are rejected.
  EXPECT_FALSE(tetReferenceGeometry(X, X + 6, X + 3, X + 9, inv, vol));
  EXPECT_LT(vol, 0.0);
  const double flat[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};  // all in z = 0
  EXPECT_FALSE(tetReferenceGeometry(flat, flat + 3, flat + 6, flat + 9, inv, vol));
  EXPECT_EQ(vol, 0.0);
  for (double c : inv) EXPECT_EQ(c, 0.0);
}

TEST(TetKernel, LumpedMassesSumToRhoV) {
  const Mesh mesh = distortedCube(3, 0.01, 0.2, 21);
  const std::size_t ne = mesh.tet.size() / 4, nn = mesh.X.size() / 3;
  MaterialLaw rigid;
  rigid.kind = LawKind::Rigid;
  rigid.density = 7850.0;
  const std::vector<MaterialLaw> table{glassLaw(0.0), pvbLaw(0.0), rigid};
  std::vector<std::int32_t> material(ne);
  for (std::size_t e = 0; e < ne; ++e) material[e] = static_cast<std::int32_t>(e % 3);
  const Model mod = buildModel(mesh, material, table, pronyHistoryStride3(2));
  std::vector<double> mass(nn, 0.0);
  lumpTetMasses(mod.tets, table, mass);
  double volume = 0.0, want = 0.0;
  for (std::size_t e = 0; e < ne; ++e) {
    volume += mod.tets.volume0[e];
    want += table[material[e]].density * mod.tets.volume0[e];
  }
  // The jittered cells tile the cube exactly.
  EXPECT_NEAR(volume, 0.03 * 0.03 * 0.03, 1e-12 * 0.03 * 0.03 * 0.03);
  const double total = std::accumulate(mass.begin(), mass.end(), 0.0);
  EXPECT_NEAR(total, want, 1e-13 * want);
  // A lone tetrahedron gives each node a quarter.
  const Mesh one = separateTets(1);
  const Model single = buildModel(one, {0}, table, 0);
  std::vector<double> m4(4, 1.0);
  lumpTetMasses(single.tets, table, m4);
  for (double m : m4) EXPECT_DOUBLE_EQ(m, 1.0 + 0.25 * 2500.0 * single.tets.volume0[0]);
}

TEST(TetKernel, RejectsInconsistentInputs) {
  const Mesh m = separateTets(2);
  const std::vector<MaterialLaw> table{glassLaw(0.0), pvbLaw(0.0)};
  Model mod = buildModel(m, {0, 1}, table, pronyHistoryStride3(2) - 1);
  const std::vector<double> v(m.X.size(), 0.0);
  // History stride too short for the Prony law.
  EXPECT_THROW(computeTetForces({table, 0.0}, m.X, v, mod.tets), std::invalid_argument);
  mod.tets.assignHistory(pronyHistoryStride3(2), [](std::size_t e) { return e == 1; });
  EXPECT_NO_THROW(computeTetForces({table, 0.0}, m.X, v, mod.tets));
  EXPECT_THROW(computeTetForces({table, 0.0}, m.X, std::vector<double>(3, 0.0), mod.tets),
               std::invalid_argument);
  EXPECT_THROW(computeTetForces({table, 0.0, std::vector<double>(6, 0.0)}, m.X, v, mod.tets),
               std::invalid_argument);
  mod.tets.stress.pop_back();
  EXPECT_THROW(computeTetForces({table, 0.0}, m.X, v, mod.tets), std::invalid_argument);
  std::vector<double> f(5);
  EXPECT_THROW(gatherTetForces(mod.inc, mod.tets.nodal_force, f), std::invalid_argument);
}

}  // namespace
