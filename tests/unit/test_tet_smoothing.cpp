// The strain-smoothed tetrahedra (tet_smoothing.hpp, tet_forces.hpp; docs/theory.md "3D
// element"): their domains, the patch test, forces as minus the gradient of the smoothed energy,
// rigid motions, no spurious zero-energy modes, history kept when facets open, thread-count
// independence, and a step that allocates nothing.
#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <set>
#include <vector>

// The global operator new counted, as for test_no_allocation (tests/CMakeLists.txt links the
// counter into the executables it names; this one includes it).
#include "../common/allocation_counter.cpp"
#include "../common/allocation_counter.hpp"
#include "fdem/solver/kernels/tet_forces.hpp"
#include "fdem/solver/solid3d/tet_model.hpp"
#include "fdem/solver/solid3d/tet_simulation.hpp"
#include "fdem/solver/solid3d/tet_time_step.hpp"

namespace fdem::solver {

// GoogleTest names a formulation by its name rather than its byte.
void PrintTo(TetFormulation f, std::ostream* os) {
  *os << tetFormulationName(f);
}

namespace {

constexpr TetFormulation kSmoothed[] = {TetFormulation::EdgeSmoothed, TetFormulation::FaceSmoothed,
                                        TetFormulation::NodeSmoothed};

void record(const std::string& key, double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", value);
  ::testing::Test::RecordProperty(key, text);
}

// Deterministic pseudo-random numbers in [-1, 1).
struct Lcg {
  std::uint64_t s;
  double next() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) / 4503599627370496.0 - 1.0;
  }
};

using M3 = std::array<double, 9>;  // row-major

M3 mul(const M3& a, const M3& b) {
  M3 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[3 * i + j] += a[3 * i + k] * b[3 * k + j];
  return c;
}
M3 inverse(const M3& F) {
  const double J = F[0] * (F[4] * F[8] - F[5] * F[7]) - F[1] * (F[3] * F[8] - F[5] * F[6]) +
                   F[2] * (F[3] * F[7] - F[4] * F[6]);
  return {(F[4] * F[8] - F[5] * F[7]) / J, (F[2] * F[7] - F[1] * F[8]) / J,
          (F[1] * F[5] - F[2] * F[4]) / J, (F[5] * F[6] - F[3] * F[8]) / J,
          (F[0] * F[8] - F[2] * F[6]) / J, (F[2] * F[3] - F[0] * F[5]) / J,
          (F[3] * F[7] - F[4] * F[6]) / J, (F[1] * F[6] - F[0] * F[7]) / J,
          (F[0] * F[4] - F[1] * F[3]) / J};
}
M3 rotation(double angle, double ax, double ay, double az) {
  const double n = std::sqrt(ax * ax + ay * ay + az * az);
  ax /= n;
  ay /= n;
  az /= n;
  const double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  return {c + t * ax * ax,      t * ax * ay - s * az, t * ax * az + s * ay,
          t * ax * ay + s * az, c + t * ay * ay,      t * ay * az - s * ax,
          t * ax * az - s * ay, t * ay * az + s * ax, c + t * az * az};
}
std::vector<double> mapped(const std::vector<double>& X, const M3& A,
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

MaterialLaw glassLaw(double eta) {
  MaterialLaw law = neoHookeanLaw3(70e9, 0.22, 2500.0);
  law.neo_hookean.eta = eta;
  return law;
}
MaterialLaw pvbLaw(double eta) {
  MaterialLaw law;
  law.kind = LawKind::Viscoelastic;
  law.density = 1100.0;
  law.prony = {2e9, 0.69e6, {999.31e6, 1e6}, {12.6, 1000.0}, eta};
  return law;
}

// A distorted cube of cells^3 Kuhn cells (side 10 mm per cell), one material unless `material`
// is given.
TetModel cube(int cells, double jitter, unsigned seed, TetFormulation f,
              std::vector<MaterialLaw> laws = {glassLaw(0.0)},
              std::vector<std::int32_t> material = {}) {
  const TetMesh mesh = structuredBoxMesh({cells, cells, cells},
                                         {0.01 * cells, 0.01 * cells, 0.01 * cells}, jitter, seed);
  if (material.empty()) material.assign(mesh.tets.size() / 4, 0);
  return buildTetModel(mesh.x0, mesh.tets, material, std::move(laws), {}, {}, f);
}

bool onBoundary(const TetModel& m, std::size_t node, double side) {
  for (int d = 0; d < 3; ++d) {
    const double x = m.nodes.x0[3 * node + d];
    if (std::abs(x) < 1e-12 || std::abs(x - side) < 1e-12) return true;
  }
  return false;
}

class Smoothed : public ::testing::TestWithParam<TetFormulation> {};
std::string formulationName(const ::testing::TestParamInfo<TetFormulation>& info) {
  return tetFormulationName(info.param);
}

// ---------------------------------------------------------------------------------------------
// Domains

// Each domain is one mesh entity's fan: on a conforming one-material box there are exactly as
// many domains as edges (facets, nodes), each member holds the entity, members ascend, and the
// domains' volumes add up to the box's.
TEST_P(Smoothed, DomainsAreTheMeshEntities) {
  const TetFormulation f = GetParam();
  const TetModel m = cube(3, 0.15, 2, f);
  const TetState& t = m.tets;
  const TetSmoothing& s = t.smoothing;
  ASSERT_EQ(s.parts, tetSmoothingParts(f));
  std::set<std::vector<std::int32_t>> entities;
  constexpr int kEdge[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  auto entity = [&](std::size_t e, int k) {
    const std::int32_t* c = &t.nodes[4 * e];
    std::vector<std::int32_t> key;
    if (f == TetFormulation::EdgeSmoothed) key = {c[kEdge[k][0]], c[kEdge[k][1]]};
    if (f == TetFormulation::NodeSmoothed) key = {c[k]};
    if (f == TetFormulation::FaceSmoothed)
      for (int j = 0; j < 4; ++j)
        if (j != k) key.push_back(c[j]);
    std::sort(key.begin(), key.end());
    return key;
  };
  std::map<std::int32_t, std::vector<std::int32_t>> key_of_domain;
  for (std::size_t e = 0; e < t.count(); ++e)
    for (int k = 0; k < s.parts; ++k) {
      const auto key = entity(e, k);
      entities.insert(key);
      const std::int32_t d = s.domain_of[static_cast<std::size_t>(s.parts) * e + k];
      auto [it, fresh] = key_of_domain.emplace(d, key);
      EXPECT_TRUE(fresh || it->second == key) << "domain " << d << " holds two entities";
    }
  EXPECT_EQ(s.count(), entities.size());
  double volume = 0.0;
  for (std::size_t d = 0; d < s.count(); ++d) {
    volume += s.volume[d];
    for (std::int32_t j = s.offsets[d] + 1; j < s.offsets[d + 1]; ++j)
      EXPECT_LT(s.members[j - 1], s.members[j]);
  }
  EXPECT_NEAR(volume, 0.03 * 0.03 * 0.03, 1e-12 * 0.03 * 0.03 * 0.03);
}

// No domain reaches across a change of material, and a tetrahedron whose four facets are open
// is alone in each of its domains, the rest of the mesh still joined.
TEST_P(Smoothed, DomainsStopAtMaterialsAndOpenFacets) {
  const TetFormulation f = GetParam();
  const TetMesh mesh = structuredBoxMesh({4, 4, 4}, {0.04, 0.04, 0.04}, 0.1, 3);
  const std::size_t n = mesh.tets.size() / 4;
  std::vector<std::int32_t> material(n, 0);
  for (std::size_t e = 0; e < n; ++e) {
    double z = 0.0;
    for (int k = 0; k < 4; ++k) z += 0.25 * mesh.x0[3 * mesh.tets[4 * e + k] + 2];
    if (z > 0.02) material[e] = 1;
  }
  TetModel m =
      buildTetModel(mesh.x0, mesh.tets, material, {glassLaw(0.0), glassLaw(0.0)}, {}, {}, f);
  const TetSmoothing& s = m.tets.smoothing;
  for (std::size_t d = 0; d < s.count(); ++d)
    for (std::int32_t j = s.offsets[d]; j < s.offsets[d + 1]; ++j)
      EXPECT_EQ(material[static_cast<std::size_t>(s.members[j])], s.material[d]);
  // One material: the same mesh's domains, then with one interior tetrahedron cut free.
  m = buildTetModel(mesh.x0, mesh.tets, std::vector<std::int32_t>(n, 0), {glassLaw(0.0)}, {}, {},
                    f);
  const std::size_t joined = m.tets.smoothing.count();
  std::size_t inner = n;
  for (std::size_t e = 0; e < n && inner == n; ++e) {
    bool interior = true;
    for (int k = 0; k < 4; ++k)
      interior = interior && !onBoundary(m, static_cast<std::size_t>(mesh.tets[4 * e + k]), 0.04);
    if (interior) inner = e;
  }
  ASSERT_LT(inner, n);
  std::vector<std::uint8_t> open(4 * n, 0);
  for (int k = 0; k < 4; ++k) open[4 * inner + k] = 1;
  setTetFormulation(m.tets, f, m.laws, open);
  const TetSmoothing& cut = m.tets.smoothing;
  // Around an interior entity the other tetrahedra stay joined (a fan minus one member is still
  // connected), so the count grows by the cut tetrahedron's own parts.
  EXPECT_EQ(cut.count(), joined + static_cast<std::size_t>(cut.parts));
  for (int k = 0; k < cut.parts; ++k) {
    const auto d =
        static_cast<std::size_t>(cut.domain_of[static_cast<std::size_t>(cut.parts) * inner + k]);
    EXPECT_EQ(cut.offsets[d + 1] - cut.offsets[d], 1);
  }
}

// Opening facets a few at a time and splitting the domains in place (on-demand fracture's way)
// gives the same domains as building them from scratch with all those facets open: the same
// partition of the parts, the same members and volumes, whatever order the facets come in.
TEST_P(Smoothed, SplittingInPlaceMatchesARebuild) {
  const TetFormulation f = GetParam();
  TetModel m = cube(4, 0.15, 17, f);
  const std::size_t n = m.tets.count();
  const auto parts = static_cast<std::size_t>(m.tets.smoothing.parts);
  std::vector<std::uint8_t> open(4 * n, 0);
  // Interior facets by their sorted node triples, every seventh opened, in batches of five.
  std::map<std::array<std::int32_t, 3>, std::vector<std::int32_t>> sides;
  for (std::size_t e = 0; e < n; ++e)
    for (int k = 0; k < 4; ++k) {
      std::array<std::int32_t, 3> key{};
      int q = 0;
      for (int j = 0; j < 4; ++j)
        if (j != k) key[static_cast<std::size_t>(q++)] = m.tets.nodes[4 * e + j];
      std::sort(key.begin(), key.end());
      sides[key].push_back(static_cast<std::int32_t>(4 * e) + k);
    }
  std::vector<std::int32_t> batch, changed;
  TetSmoothingSplitScratch scratch;
  std::size_t count = 0, batches = 0;
  for (const auto& [key, both] : sides) {
    if (both.size() != 2 || count++ % 7 != 0) continue;
    for (std::int32_t side : both) {
      open[static_cast<std::size_t>(side)] = 1;
      batch.push_back(side);
    }
    if (batch.size() < 10) continue;
    splitTetSmoothing(m.tets.smoothing, m.tets.nodes, m.tets.volume0, open, batch, changed,
                      scratch);
    EXPECT_FALSE(changed.empty());
    batch.clear();
    ++batches;
  }
  if (!batch.empty())
    splitTetSmoothing(m.tets.smoothing, m.tets.nodes, m.tets.volume0, open, batch, changed,
                      scratch);
  ASSERT_GT(batches, 3u);
  const TetSmoothing& split = m.tets.smoothing;
  const TetSmoothing rebuilt =
      buildTetSmoothing(f, m.tets.nodes, m.tets.material, m.tets.body, m.tets.volume0, open);
  ASSERT_EQ(split.count(), rebuilt.count());
  // A bijection between the two numberings that maps every part's domain to its domain.
  std::vector<std::int32_t> to_rebuilt(split.count(), -1), to_split(rebuilt.count(), -1);
  for (std::size_t p = 0; p < parts * n; ++p) {
    const auto a = static_cast<std::size_t>(split.domain_of[p]);
    const auto b = static_cast<std::size_t>(rebuilt.domain_of[p]);
    if (to_rebuilt[a] < 0) to_rebuilt[a] = static_cast<std::int32_t>(b);
    if (to_split[b] < 0) to_split[b] = static_cast<std::int32_t>(a);
    ASSERT_EQ(to_rebuilt[a], static_cast<std::int32_t>(b)) << "part " << p;
    ASSERT_EQ(to_split[b], static_cast<std::int32_t>(a)) << "part " << p;
  }
  for (std::size_t d = 0; d < split.count(); ++d) {
    const auto r = static_cast<std::size_t>(to_rebuilt[d]);
    ASSERT_EQ(split.offsets[d + 1] - split.offsets[d], rebuilt.offsets[r + 1] - rebuilt.offsets[r]);
    for (std::int32_t j = 0; j < split.offsets[d + 1] - split.offsets[d]; ++j)
      EXPECT_EQ(split.members[static_cast<std::size_t>(split.offsets[d] + j)],
                rebuilt.members[static_cast<std::size_t>(rebuilt.offsets[r] + j)]);
    EXPECT_EQ(split.volume[d], rebuilt.volume[r]);
    EXPECT_EQ(split.material[d], rebuilt.material[r]);
  }
}

// ---------------------------------------------------------------------------------------------
// Patch test, rigid motion, balance

// x = F X + c with v = A X on a distorted cube: every element has the law's stress at F (plus
// the damping of L = A F^-1), interior nodes carry no force, and the viscoelastic law follows
// the closed form over several steps.
void patch(TetFormulation f, const MaterialLaw& law, int steps) {
  TetModel m = cube(3, 0.2, 31, f, {law});
  std::vector<double> ref_history(static_cast<std::size_t>(pronyHistoryStride3(2)), 0.0);
  const double dt = 1e-4;
  double stress_error = 0.0, interior = 0.0;
  for (int n = 1; n <= steps; ++n) {
    const double a = 0.1 * n;
    const M3 F = mul(rotation(0.4 * a, 1, -2, 0.5),
                     M3{1.0 + 0.8 * a, 0.3 * a, -0.2 * a, 0.1 * a, 1.0 - 0.25 * a, 0.15 * a,
                        0.05 * a, -0.3 * a, 1.0 + 0.4 * a});
    const M3 A{0.3, -1.0, 0.2, 0.5, 0.1, -0.7, 0.4, 0.9, -0.2};  // 1/s
    const std::vector<double> x = mapped(m.nodes.x0, F, {0.2, -0.1, 0.05});
    const std::vector<double> v = mapped(m.nodes.x0, A, {0.3, 0.0, -2.0});
    ASSERT_EQ(computeTetForces({m.laws, dt}, x, v, m.tets).first_inverted, -1);
    const M3 L = mul(A, inverse(F));
    const Stress3 want = law.kind == LawKind::NeoHookean
                             ? neoHookeanStress3(F, L, law.neo_hookean)
                             : viscoelasticStress3(F, L, dt, law.prony, ref_history);
    const double w[6] = {want.xx, want.yy, want.zz, want.xy, want.yz, want.zx};
    for (std::size_t e = 0; e < m.tets.count(); ++e)
      for (int k = 0; k < 6; ++k)
        stress_error =
            std::max(stress_error, std::abs(m.tets.stress[6 * e + k] - w[k]) / maxAbs(w));
    std::vector<double> node_force(x.size());
    gatherTetForces(m.incidence, m.tets.nodal_force, node_force);
    const double scale = maxAbs(m.tets.nodal_force);
    for (std::size_t i = 0; i < m.nodes.count(); ++i)
      if (!onBoundary(m, i, 0.03))
        for (int k = 0; k < 3; ++k)
          interior = std::max(interior, std::abs(node_force[3 * i + k]) / scale);
  }
  EXPECT_LT(stress_error, 1e-12);
  EXPECT_LT(interior, 1e-10);
  record("stress_error", stress_error);
  record("interior_force", interior);
}

TEST_P(Smoothed, PatchTestNeoHookeanWithDamping) {
  patch(GetParam(), glassLaw(2.0e9), 3);
}

TEST_P(Smoothed, PatchTestViscoelasticOverSeveralSteps) {
  patch(GetParam(), pvbLaw(10.0), 4);
}

// Rotated, translated and spinning rigidly: no strain, no rate of deformation, no force.
TEST_P(Smoothed, RigidMotionGivesZeroForce) {
  const TetFormulation f = GetParam();
  const TetMesh mesh = structuredBoxMesh({3, 3, 3}, {0.03, 0.03, 0.03}, 0.2, 5);
  std::vector<std::int32_t> material(mesh.tets.size() / 4);
  for (std::size_t e = 0; e < material.size(); ++e) material[e] = (e / 6) % 2 ? 1 : 0;
  TetModel m =
      buildTetModel(mesh.x0, mesh.tets, material, {glassLaw(5.0e3), pvbLaw(10.0)}, {}, {}, f);
  const M3 R = rotation(2.1, 0.4, 1.0, -0.6);
  const std::vector<double> x = mapped(m.nodes.x0, R, {0.5, -0.3, 1.2});
  const double w[3] = {300.0, -150.0, 80.0};  // rad/s
  const M3 W{0.0, -w[2], w[1], w[2], 0.0, -w[0], -w[1], w[0], 0.0};
  const std::vector<double> v = mapped(m.nodes.x0, mul(W, R), {0.0, 0.0, 0.0});
  ASSERT_EQ(computeTetForces({m.laws, 1e-6}, x, v, m.tets).first_inverted, -1);
  const double unit = m.laws[0].neo_hookean.mu * 0.01 * 0.01;  // mu h^2
  EXPECT_LT(maxAbs(m.tets.nodal_force), 1e-12 * unit);
  record("max_force_over_mu_h2", maxAbs(m.tets.nodal_force) / unit);
}

// Under a large non-uniform deformation each element's forces sum to zero; an element's forces
// may have a moment (its Pbar F^T need not be symmetric), but the domains' together do not: the
// mesh's internal forces have no net moment (angular momentum is conserved).
TEST_P(Smoothed, ForcesHaveNoNetForceAndTheMeshNoNetMoment) {
  TetModel m = cube(3, 0.2, 8, GetParam(), {glassLaw(5.0e3)});
  Lcg rng{17};
  std::vector<double> x = mapped(m.nodes.x0, rotation(0.7, 1, 1, 0), {0.3, 0.2, -0.4});
  std::vector<double> v(x.size());
  for (double& c : x) c += 1e-3 * rng.next();
  for (double& c : v) c = rng.next();
  ASSERT_EQ(computeTetForces({m.laws, 1e-6}, x, v, m.tets).first_inverted, -1);
  double worst_force = 0.0, moment[3] = {0, 0, 0}, moment_scale = 0.0;
  for (std::size_t e = 0; e < m.tets.count(); ++e) {
    const double* f = &m.tets.nodal_force[12 * e];
    double sum[3] = {0, 0, 0}, f_abs = 0.0;
    for (int a = 0; a < 4; ++a) {
      const double* p = &x[3 * static_cast<std::size_t>(m.tets.nodes[4 * e + a])];
      const double* fa = f + 3 * a;
      const double mm[3] = {p[1] * fa[2] - p[2] * fa[1], p[2] * fa[0] - p[0] * fa[2],
                            p[0] * fa[1] - p[1] * fa[0]};
      for (int k = 0; k < 3; ++k) {
        sum[k] += fa[k];
        moment[k] += mm[k];
        f_abs = std::max(f_abs, std::abs(fa[k]));
        moment_scale = std::max(moment_scale, std::abs(mm[k]));
      }
    }
    ASSERT_GT(f_abs, 0.0);
    worst_force = std::max(worst_force, maxAbs(sum) / f_abs);
  }
  const double net_moment = maxAbs(moment) / moment_scale;
  EXPECT_LT(worst_force, 1e-14);
  EXPECT_LT(net_moment, 1e-12);
  record("worst_force", worst_force);
  record("net_moment", net_moment);
}

// ---------------------------------------------------------------------------------------------
// Energy

// Forces are minus the gradient of the booked energy sum_d V_d W(F_d), by central differences on
// every dof of a distorted mesh under a large non-affine deformation.
void forceGradient(TetFormulation f, const MaterialLaw& law) {
  TetModel m = cube(2, 0.2, 13, f, {law});
  Lcg rng{5};
  const std::vector<double> x0 = mapped(
      m.nodes.x0, mul(rotation(0.5, 1, 2, 3), M3{1.2, 0.2, -0.1, -0.1, 0.9, 0.15, 0.1, -0.2, 1.1}),
      {0.2, -0.3, 0.1});
  std::vector<double> x = x0;
  for (double& c : x) c += 1e-3 * rng.next();  // 10 % of a cell: far from affine
  const std::vector<double> v(x.size(), 0.0);
  const TetForceParams p{m.laws, 1e-3};
  TetState work = m.tets;
  ASSERT_EQ(computeTetForces(p, x, v, work).first_inverted, -1);
  std::vector<double> node_force(x.size());
  gatherTetForces(m.incidence, work.nodal_force, node_force);
  const double f_max = maxAbs(node_force);
  auto energy = [&](const std::vector<double>& y) {
    TetState t = m.tets;
    computeTetForces(p, y, v, t);
    return std::accumulate(t.strain_energy.begin(), t.strain_energy.end(), 0.0);
  };
  double worst = 0.0;
  for (std::size_t dof = 0; dof < x.size(); ++dof) {
    const double h = 1e-7;
    std::vector<double> xp = x, xm = x;
    xp[dof] += h;
    xm[dof] -= h;
    const double grad = (energy(xp) - energy(xm)) / (2 * h);
    worst = std::max(worst, std::abs(node_force[dof] + grad) / f_max);
  }
  // The energy without a pass is the kernel's.
  const double booked = std::accumulate(work.strain_energy.begin(), work.strain_energy.end(), 0.0);
  EXPECT_NEAR(tetStrainEnergy(m.tets, m.laws, x), booked, 1e-12 * booked);
  EXPECT_LT(worst, 1e-6);
  record("worst_relative", worst);
}

TEST_P(Smoothed, NeoHookeanForcesAreMinusEnergyGradient) {
  forceGradient(GetParam(), glassLaw(0.0));
}

TEST_P(Smoothed, RelaxedViscoelasticForcesAreMinusEnergyGradient) {
  MaterialLaw law;  // no Prony terms: the stored energy is the whole story
  law.kind = LawKind::Viscoelastic;
  law.density = 1100.0;
  law.prony = {2e9, 0.4e9, {0.0, 0.0}, {20.0, 400.0}, 0.0};
  forceGradient(GetParam(), law);
}

// ---------------------------------------------------------------------------------------------
// No spurious modes

// The small-strain stiffness of a free distorted patch, by central differences of the kernel
// itself (27 cells, 64 nodes, 192 dofs), has exactly six zero eigenvalues: the rigid motions.
// Fewer smoothing domains than needed would leave more (NS-FEM's concern).
TEST(TetSmoothingModes, FreePatchHasExactlySixZeroEigenvalues) {
  for (TetFormulation f : {TetFormulation::Linear, TetFormulation::EdgeSmoothed,
                           TetFormulation::FaceSmoothed, TetFormulation::NodeSmoothed}) {
    TetModel m = cube(3, 0.2, 5, f);
    const std::size_t ndof = m.nodes.x0.size();
    const std::vector<double> v(ndof, 0.0);
    const TetForceParams p{m.laws, 0.0};
    Eigen::MatrixXd K(ndof, ndof);
    std::vector<double> fp(ndof), fm(ndof);
    const double eps = 1e-7;  // m, against a 10 mm cell
    for (std::size_t j = 0; j < ndof; ++j) {
      std::vector<double> x = m.nodes.x0;
      x[j] += eps;
      computeTetForces(p, x, v, m.tets);
      gatherTetForces(m.incidence, m.tets.nodal_force, fp);
      x[j] -= 2 * eps;
      computeTetForces(p, x, v, m.tets);
      gatherTetForces(m.incidence, m.tets.nodal_force, fm);
      for (std::size_t i = 0; i < ndof; ++i) K(i, j) = -(fp[i] - fm[i]) / (2 * eps);
    }
    const double asymmetry = (K - K.transpose()).cwiseAbs().maxCoeff() / K.cwiseAbs().maxCoeff();
    // Mass-scaled, so that the eigenvalues are omega^2.
    for (std::size_t i = 0; i < ndof; ++i)
      for (std::size_t j = 0; j < ndof; ++j)
        K(i, j) /= std::sqrt(m.nodes.mass[i / 3] * m.nodes.mass[j / 3]);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (K + K.transpose()),
                                                             Eigen::EigenvaluesOnly);
    const Eigen::VectorXd& ev = eig.eigenvalues();
    const double largest = ev(ev.size() - 1);
    int zero = 0;
    for (Eigen::Index i = 0; i < ev.size(); ++i)
      if (std::abs(ev(i)) < 1e-8 * largest) ++zero;
    const double first = ev(zero) / largest;  // the softest deformation mode
    std::printf(
        "%-14s free patch: %d zero eigenvalues, softest mode %.3e of the stiffest, "
        "asymmetry %.1e\n",
        tetFormulationName(f), zero, first, asymmetry);
    record(std::string(tetFormulationName(f)) + "_softest_mode", first);
    EXPECT_EQ(zero, 6) << tetFormulationName(f);
    EXPECT_GT(first, 1e-3) << tetFormulationName(f);  // no near-zero spurious mode either
    EXPECT_LT(asymmetry, 1e-5) << tetFormulationName(f);
  }
}

// ---------------------------------------------------------------------------------------------
// Inversion, history when facets open, threads, allocation

// An inverted element is named with its J; the elements sharing a domain with it get zero
// output, the others theirs.
TEST_P(Smoothed, ReportsTheInvertedElementAndClearsItsDomains) {
  TetModel m = cube(4, 0.1, 9, GetParam());
  std::vector<double> x =
      mapped(m.nodes.x0, M3{1.01, 0.0, 0.0, 0.0, 0.99, 0.0, 0.0, 0.0, 1.0}, {0, 0, 0});
  // Push an interior node of element e through the opposite facet.
  std::size_t e = 0, node = 0;
  for (; e < m.tets.count(); ++e) {
    bool found = false;
    for (int k = 0; k < 4 && !found; ++k) {
      node = static_cast<std::size_t>(m.tets.nodes[4 * e + k]);
      found = !onBoundary(m, node, 0.04);
    }
    if (found) break;
  }
  for (int d = 0; d < 3; ++d) x[3 * node + d] += 0.012;  // past its neighbours: inverts some
  std::fill(m.tets.nodal_force.begin(), m.tets.nodal_force.end(), 7.0);
  const ElementForceReport rep =
      computeTetForces({m.laws, 0.0}, x, std::vector<double>(x.size(), 0.0), m.tets);
  ASSERT_GE(rep.first_inverted, 0);
  EXPECT_LE(rep.inverted_jacobian, 0.0);
  const TetSmoothing& s = m.tets.smoothing;
  const auto bad = static_cast<std::size_t>(rep.first_inverted);
  for (int k = 0; k < s.parts; ++k) {
    const auto d =
        static_cast<std::size_t>(s.domain_of[static_cast<std::size_t>(s.parts) * bad + k]);
    for (std::int32_t j = s.offsets[d]; j < s.offsets[d + 1]; ++j)
      for (int q = 0; q < 12; ++q)
        EXPECT_EQ(m.tets.nodal_force[12 * static_cast<std::size_t>(s.members[j]) + q], 0.0);
  }
  std::size_t computed = 0;
  for (std::size_t t = 0; t < m.tets.count(); ++t) computed += m.tets.nodal_force[12 * t] != 0.0;
  EXPECT_GT(computed, m.tets.count() / 2);
}

// When facets open, the domains split and each part keeps the history its domain had, so the
// viscoelastic stress carries on; a fresh formulation starts from zero.
TEST(TetSmoothingHistory, OpeningFacetsKeepsTheHistory) {
  TetModel m = cube(3, 0.15, 4, TetFormulation::EdgeSmoothed, {pvbLaw(0.0)});
  const std::size_t n = m.tets.count();
  const std::vector<double> v(m.nodes.x.size(), 0.0);
  for (int s = 1; s <= 5; ++s) {  // a growing shear: history everywhere
    const std::vector<double> x =
        mapped(m.nodes.x0, M3{1.0, 0.02 * s, 0.0, 0.0, 1.0, 0.01 * s, 0.0, 0.0, 1.0}, {0, 0, 0});
    ASSERT_EQ(computeTetForces({m.laws, 1e-5}, x, v, m.tets).first_inverted, -1);
  }
  const TetSmoothing before = m.tets.smoothing;
  ASSERT_GT(maxAbs(before.history), 0.0);
  std::vector<std::uint8_t> open(4 * n, 0);
  for (std::size_t k = 0; k < 4 * n; k += 7) open[k] = 1;  // every seventh facet side
  setTetFormulation(m.tets, TetFormulation::EdgeSmoothed, m.laws, open);
  const TetSmoothing& after = m.tets.smoothing;
  EXPECT_GT(after.count(), before.count());
  const auto stride = static_cast<std::size_t>(after.history_stride);
  for (std::size_t q = 0; q < after.domain_of.size(); ++q) {
    const auto d = static_cast<std::size_t>(after.domain_of[q]);
    const auto od = static_cast<std::size_t>(before.domain_of[q]);
    for (std::size_t k = 0; k < stride; ++k)
      ASSERT_EQ(after.history[stride * static_cast<std::size_t>(after.history_slot[d]) + k],
                before.history[stride * static_cast<std::size_t>(before.history_slot[od]) + k]);
  }
  setTetFormulation(m.tets, TetFormulation::NodeSmoothed, m.laws);
  EXPECT_EQ(maxAbs(m.tets.smoothing.history), 0.0);
  setTetFormulation(m.tets, TetFormulation::Linear, m.laws);
  EXPECT_EQ(m.tets.smoothing.parts, 0);
  EXPECT_EQ(m.tets.history.size(), static_cast<std::size_t>(pronyHistoryStride3(2)) * n);
}

// Glass, interlayer and rigid elements with damping over a large mesh (above the parallel
// threshold), scattered node numbering, the work booked over three steps: bitwise the same on 1
// and 2 threads.
TEST_P(Smoothed, ForcesAreBitwiseIndependentOfThreadCount) {
  const TetFormulation f = GetParam();
  const TetMesh mesh = structuredBoxMesh({12, 12, 12}, {0.12, 0.12, 0.12}, 0.2, 4242);
  const std::size_t ne = mesh.tets.size() / 4, nn = mesh.x0.size() / 3;
  std::vector<std::int32_t> perm(nn);
  std::iota(perm.begin(), perm.end(), 0);
  Lcg rng{2024};
  for (std::size_t i = nn - 1; i > 0; --i) {
    const auto j = static_cast<std::size_t>((rng.next() + 1.0) * 0.5 * static_cast<double>(i + 1));
    std::swap(perm[i], perm[std::min(j, i)]);
  }
  std::vector<double> X(3 * nn);
  for (std::size_t i = 0; i < nn; ++i)
    for (int k = 0; k < 3; ++k) X[3 * perm[i] + k] = mesh.x0[3 * i + k];
  std::vector<std::int32_t> tets = mesh.tets;
  for (std::int32_t& c : tets) c = perm[c];
  MaterialLaw rigid;
  rigid.kind = LawKind::Rigid;
  rigid.density = 7850.0;
  std::vector<std::int32_t> material(ne);
  for (std::size_t e = 0; e < ne; ++e) material[e] = static_cast<std::int32_t>((e / 50) % 3);
  const TetModel base =
      buildTetModel(X, tets, material, {glassLaw(50.0), pvbLaw(10.0), rigid}, {}, {}, f);
  ASSERT_GT(base.tets.smoothing.count(), kParallelThreshold);
  std::vector<std::vector<double>> xs(4, std::vector<double>(3 * nn));
  std::vector<double> v(3 * nn);
  for (std::size_t i = 0; i < 3 * nn; ++i) {
    for (std::size_t s = 0; s < xs.size(); ++s)
      xs[s][i] =
          X[i] * (1.0 + 0.01 * static_cast<double>(s) * (i % 3 ? -0.5 : 1.0)) + 2e-4 * rng.next();
    v[i] = 3.0 * rng.next();
  }
  struct Run {
    std::vector<double> f, work;
    TetState tets;
  };
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    TetModel m = base;
    Run r{std::vector<double>(3 * nn), {}, {}};
    computeTetForces({m.laws, 1e-6}, xs[0], v, m.tets);
    for (std::size_t s = 1; s < xs.size(); ++s) {
      const ElementForceReport rep = computeTetForces({m.laws, 1e-6, xs[s - 1]}, xs[s], v, m.tets);
      EXPECT_EQ(rep.first_inverted, -1);
      r.work.push_back(rep.work);
      gatherTetForces(m.incidence, m.tets.nodal_force, r.f);
    }
    r.tets = std::move(m.tets);
    return r;
  };
  const int saved = omp_get_max_threads();
  const Run a = run(1);
  const Run b = run(2);
  omp_set_num_threads(saved);
  auto same = [](const std::vector<double>& p, const std::vector<double>& q) {
    return p.size() == q.size() && std::memcmp(p.data(), q.data(), p.size() * sizeof(double)) == 0;
  };
  EXPECT_GT(maxAbs(a.f), 0.0);
  EXPECT_GT(maxAbs(a.tets.smoothing.history), 0.0);
  EXPECT_TRUE(same(a.f, b.f));
  EXPECT_TRUE(same(a.tets.nodal_force, b.tets.nodal_force));
  EXPECT_TRUE(same(a.tets.stress, b.tets.stress));
  EXPECT_TRUE(same(a.tets.strain_energy, b.tets.strain_energy));
  EXPECT_TRUE(same(a.tets.smoothing.history, b.tets.smoothing.history));
  EXPECT_TRUE(same(a.work, b.work));
}

// Once running, a step allocates nothing: the domains' scratch is sized when they are built.
TEST(TetSmoothingStep, StepAllocatesNothing) {
  const TetMesh mesh = structuredBoxMesh({8, 8, 8}, {0.008, 0.008, 0.008}, 0.1, 6);
  const std::size_t ne = mesh.tets.size() / 4;
  std::vector<std::int32_t> material(ne, 0);
  for (std::size_t e = ne / 2; e < ne; ++e) material[e] = 1;
  TetModel m = buildTetModel(mesh.x0, mesh.tets, material, {glassLaw(1.0), pvbLaw(1.0)}, {}, {},
                             TetFormulation::EdgeSmoothed);
  for (std::size_t i = 0; i < m.nodes.v.size(); ++i)
    m.nodes.v[i] = 0.1 * std::sin(0.37 * static_cast<double>(i));
  const double dt = 0.5 * tetStableTimeStep(m).dt;
  TetSimulation sim(std::move(m), dt);
  ASSERT_FALSE(sim.step().has_value());  // the timers' labels are made on the first step
  const long before = fdem::testing::allocationCount();
  for (int s = 0; s < 20; ++s) ASSERT_FALSE(sim.step().has_value());
  EXPECT_EQ(fdem::testing::allocationCount() - before, 0);
}

INSTANTIATE_TEST_SUITE_P(Formulations, Smoothed, ::testing::ValuesIn(kSmoothed), formulationName);

}  // namespace
}  // namespace fdem::solver
