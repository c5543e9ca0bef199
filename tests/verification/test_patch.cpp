// V6 patch tests of the triangle force kernel on a distorted mesh (uniform deformation: uniform
// stress, interior nodes in equilibrium, boundary forces = tractions, no net force or moment),
// plus the kernel's contracts: sign, inversion report, rigid law, incidence order and
// thread-count independence.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <numeric>
#include <utility>
#include <vector>

#include "fdem/solver/kernels/element_forces.hpp"
#include "fdem/solver/state.hpp"

namespace {

using namespace fdem::solver;

// Deterministic pseudo-random numbers in [-1, 1) (no global state).
struct Lcg {
  std::uint64_t s;
  double next() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) / 4503599627370496.0 - 1.0;  // 2^52
  }
};

struct Mesh {
  std::vector<double> X;               // reference coordinates [2 n]
  std::vector<std::int32_t> tri;       // counter-clockwise [3 m]
  std::vector<std::uint8_t> boundary;  // node on the outer boundary
};

// An nx x ny grid on [0, w] x [0, h] with uneven grid lines, interior nodes moved by up to
// `jitter` of the smaller adjacent spacing, and each cell split along a random diagonal.
// jitter < 1/6 keeps every triangle counter-clockwise whatever the draw; larger values are
// checked by buildModel (referenceGeometry).
Mesh distortedGrid(int nx, int ny, double w, double h, double jitter, std::uint64_t seed) {
  Lcg rng{seed};
  std::vector<double> xs(nx + 1), ys(ny + 1);
  for (int i = 0; i <= nx; ++i) xs[i] = w * (i + (i > 0 && i < nx ? 0.2 * rng.next() : 0.0)) / nx;
  for (int j = 0; j <= ny; ++j) ys[j] = h * (j + (j > 0 && j < ny ? 0.2 * rng.next() : 0.0)) / ny;
  Mesh m;
  auto id = [&](int i, int j) { return static_cast<std::int32_t>(j * (nx + 1) + i); };
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const bool edge = i == 0 || j == 0 || i == nx || j == ny;
      double dx = 0.0, dy = 0.0;
      if (!edge) {
        dx = jitter * std::min(xs[i] - xs[i - 1], xs[i + 1] - xs[i]) * rng.next();
        dy = jitter * std::min(ys[j] - ys[j - 1], ys[j + 1] - ys[j]) * rng.next();
      }
      m.X.push_back(xs[i] + dx);
      m.X.push_back(ys[j] + dy);
      m.boundary.push_back(edge ? 1 : 0);
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::int32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if (rng.next() > 0.0)
        m.tri.insert(m.tri.end(), {a, b, c, a, c, d});
      else
        m.tri.insert(m.tri.end(), {a, b, d, b, c, d});
    }
  return m;
}

struct Model {
  ElementState el;
  NodeIncidence inc;
};

Model buildModel(const Mesh& m, std::vector<std::int32_t> material, int history_stride) {
  Model mod;
  ElementState& el = mod.el;
  const std::size_t ne = m.tri.size() / 3;
  el.nodes = m.tri;
  el.material = std::move(material);
  el.body.assign(ne, 0);
  el.ply.assign(ne, 0);
  el.inv_ref.resize(4 * ne);
  el.area0.resize(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    const std::int32_t* c = &m.tri[3 * e];
    EXPECT_TRUE(referenceGeometry(&m.X[2 * c[0]], &m.X[2 * c[1]], &m.X[2 * c[2]],
                                  &el.inv_ref[4 * e], el.area0[e]))
        << "element " << e;
  }
  el.stress.assign(4 * ne, 0.0);
  el.strain_energy.assign(ne, 0.0);
  el.nodal_force.assign(6 * ne, 0.0);
  el.assignHistory(history_stride, [](std::size_t) { return true; });
  mod.inc = buildNodeIncidence(m.X.size() / 2, el.nodes, 3);
  return mod;
}

// x = F X + c at every node.
std::vector<double> affine(const std::vector<double>& X, const Mat2& F, double cx, double cy) {
  std::vector<double> x(X.size());
  for (std::size_t i = 0; i < X.size() / 2; ++i) {
    x[2 * i] = F[0] * X[2 * i] + F[1] * X[2 * i + 1] + cx;
    x[2 * i + 1] = F[2] * X[2 * i] + F[3] * X[2 * i + 1] + cy;
  }
  return x;
}

// Boundary edges (used by one triangle), oriented as in that counter-clockwise triangle so the
// domain is on their left.
std::vector<std::pair<std::int32_t, std::int32_t>> boundaryEdges(const Mesh& m) {
  std::map<std::pair<std::int32_t, std::int32_t>, int> count;
  for (std::size_t e = 0; e < m.tri.size() / 3; ++e)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t a = m.tri[3 * e + k], b = m.tri[3 * e + (k + 1) % 3];
      ++count[{std::min(a, b), std::max(a, b)}];
    }
  std::vector<std::pair<std::int32_t, std::int32_t>> edges;
  for (std::size_t e = 0; e < m.tri.size() / 3; ++e)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t a = m.tri[3 * e + k], b = m.tri[3 * e + (k + 1) % 3];
      if (count[{std::min(a, b), std::max(a, b)}] == 1) edges.emplace_back(a, b);
    }
  return edges;
}

struct PatchCase {
  const char* name;
  LawKind kind;
  PlaneKind plane;
  Mat2 F;
  Mat2 L;  // velocity gradient dv/dX (with damping)
  double eta;
};

void runPatch(const PatchCase& pc) {
  SCOPED_TRACE(pc.name);
  const Mesh mesh = distortedGrid(5, 5, 1.0, 0.8, 0.3, 12345);
  const std::size_t ne = mesh.tri.size() / 3, nn = mesh.X.size() / 2;
  ASSERT_EQ(ne, 50u);
  MaterialLaw law;
  law.kind = pc.kind;
  const double lambda = 2.0e9, mu = 1.0e9;
  const double lambda_used =
      pc.plane == PlaneKind::Stress ? 2 * mu * lambda / (lambda + 2 * mu) : lambda;
  law.neo_hookean = {lambda_used, mu, pc.eta};
  law.prony = {3.0e9, 0.2e9, {0.5e9, 0.3e9}, {100.0, 2000.0}, pc.eta};
  const std::vector<MaterialLaw> table{law};
  const int stride = pc.kind == LawKind::Viscoelastic ? pronyHistoryStride(2) : 0;
  Model mod = buildModel(mesh, std::vector<std::int32_t>(ne, 0), stride);
  const double depth = 0.0123;
  const ElementForceParams p{table, pc.plane, depth, 1e-4};

  const double cx = 0.37, cy = -0.21;  // a translation, so the moment check is not trivial
  // Viscoelastic: half the deformation first, so the elements carry a (uniform) history.
  if (pc.kind == LawKind::Viscoelastic) {
    const Mat2 half{0.5 * (1 + pc.F[0]), 0.5 * pc.F[1], 0.5 * pc.F[2], 0.5 * (1 + pc.F[3])};
    const std::vector<double> xh = affine(mesh.X, half, cx, cy);
    ASSERT_EQ(computeElementForces(p, xh, std::vector<double>(2 * nn, 0.0), mod.el).first_inverted,
              -1);
  }
  const std::vector<double> x = affine(mesh.X, pc.F, cx, cy);
  const std::vector<double> v = affine(mesh.X, pc.L, 0.0, 0.0);
  const ElementForceReport rep = computeElementForces(p, x, v, mod.el);
  ASSERT_EQ(rep.first_inverted, -1);
  std::vector<double> f(2 * nn, 0.0);
  gatherElementForces(mod.inc, mod.el.nodal_force, f);

  // (1) The same stress in every element.
  const double* s0 = &mod.el.stress[0];
  const double s_scale =
      std::max({std::abs(s0[0]), std::abs(s0[1]), std::abs(s0[2]), std::abs(s0[3])});
  ASSERT_GT(s_scale, 0.0);
  for (std::size_t e = 1; e < ne; ++e)
    for (int k = 0; k < 4; ++k)
      EXPECT_NEAR(mod.el.stress[4 * e + k], s0[k], 1e-10 * s_scale) << "element " << e;

  // (3) Boundary nodes: the internal force balances the traction sigma n integrated over the
  // adjacent boundary edges (half of each edge's to each end, exact for constant stress).
  std::vector<double> traction(2 * nn, 0.0);
  for (const auto& [a, b] : boundaryEdges(mesh)) {
    const double nx = x[2 * b + 1] - x[2 * a + 1],
                 ny = x[2 * a] - x[2 * b];  // outward, |n| = length
    const double tx = depth * (s0[0] * nx + s0[2] * ny), ty = depth * (s0[2] * nx + s0[1] * ny);
    for (std::int32_t node : {a, b}) {
      traction[2 * node] += 0.5 * tx;
      traction[2 * node + 1] += 0.5 * ty;
    }
  }
  double f_boundary = 0.0;
  for (std::size_t i = 0; i < nn; ++i)
    if (mesh.boundary[i]) f_boundary = std::max(f_boundary, std::hypot(f[2 * i], f[2 * i + 1]));
  ASSERT_GT(f_boundary, 0.0);
  for (std::size_t i = 0; i < nn; ++i) {
    if (!mesh.boundary[i]) {
      // (2) Interior nodes are in equilibrium.
      EXPECT_NEAR(f[2 * i], 0.0, 1e-10 * f_boundary) << "interior node " << i;
      EXPECT_NEAR(f[2 * i + 1], 0.0, 1e-10 * f_boundary) << "interior node " << i;
    } else {
      EXPECT_NEAR(f[2 * i], -traction[2 * i], 1e-10 * f_boundary) << "boundary node " << i;
      EXPECT_NEAR(f[2 * i + 1], -traction[2 * i + 1], 1e-10 * f_boundary) << "boundary node " << i;
    }
  }

  // (4) No net force, no net moment about the origin.
  double fx = 0, fy = 0, mz = 0;
  double extent = 0;
  for (std::size_t i = 0; i < nn; ++i) {
    fx += f[2 * i];
    fy += f[2 * i + 1];
    mz += x[2 * i] * f[2 * i + 1] - x[2 * i + 1] * f[2 * i];
    extent = std::max(extent, std::hypot(x[2 * i], x[2 * i + 1]));
  }
  EXPECT_NEAR(fx, 0.0, 1e-12 * f_boundary);
  EXPECT_NEAR(fy, 0.0, 1e-12 * f_boundary);
  EXPECT_NEAR(mz, 0.0, 1e-12 * f_boundary * extent);
}

constexpr Mat2 kZero{0.0, 0.0, 0.0, 0.0};
constexpr Mat2 kSmall{1.0 + 1e-4, 0.5e-4, 0.3e-4, 1.0 - 0.7e-4};
constexpr Mat2 kLarge{1.5, 0.3, 0.0, 1.0};  // stretch 1.5 and shear 0.3

TEST(PatchTest, PlaneStrainSmall) {
  runPatch({"plane strain, small", LawKind::NeoHookean, PlaneKind::Strain, kSmall, kZero, 0.0});
}
TEST(PatchTest, PlaneStrainLarge) {
  runPatch({"plane strain, large", LawKind::NeoHookean, PlaneKind::Strain, kLarge, kZero, 0.0});
}
TEST(PatchTest, PlaneStressSmall) {
  runPatch({"plane stress, small", LawKind::NeoHookean, PlaneKind::Stress, kSmall, kZero, 0.0});
}
TEST(PatchTest, PlaneStressLarge) {
  runPatch({"plane stress, large", LawKind::NeoHookean, PlaneKind::Stress, kLarge, kZero, 0.0});
}
TEST(PatchTest, DampedWithUniformVelocityGradient) {
  runPatch({"damped", LawKind::NeoHookean, PlaneKind::Strain, kLarge, {3.0, -1.0, 2.0, 0.5}, 1e5});
}
TEST(PatchTest, ViscoelasticLarge) {
  runPatch({"viscoelastic, large", LawKind::Viscoelastic, PlaneKind::Strain, kLarge, kZero, 0.0});
}

// A rigid rotation (and translation) of the distorted mesh: no stress, no force.
TEST(PatchTest, RigidRotationGivesZeroStress) {
  const Mesh mesh = distortedGrid(5, 5, 1.0, 0.8, 0.3, 777);
  const std::size_t ne = mesh.tri.size() / 3, nn = mesh.X.size() / 2;
  MaterialLaw neo;
  neo.neo_hookean = {2.0e9, 1.0e9, 0.0};
  MaterialLaw visco;
  visco.kind = LawKind::Viscoelastic;
  visco.prony = {3.0e9, 0.2e9, {0.5e9}, {100.0}, 0.0};
  const std::vector<MaterialLaw> table{neo, visco};
  std::vector<std::int32_t> material(ne);
  for (std::size_t e = 0; e < ne; ++e) material[e] = static_cast<std::int32_t>(e % 2);
  for (PlaneKind plane : {PlaneKind::Strain, PlaneKind::Stress}) {
    Model mod = buildModel(mesh, material, pronyHistoryStride(1));
    const double a = 0.9;
    const std::vector<double> x =
        affine(mesh.X, {std::cos(a), -std::sin(a), std::sin(a), std::cos(a)}, 5.0, -3.0);
    const ElementForceParams p{table, plane, 1.0, 1e-4};
    ASSERT_EQ(computeElementForces(p, x, std::vector<double>(2 * nn, 0.0), mod.el).first_inverted,
              -1);
    // Round-off only: F F^T - I and J - 1/J are a few ulps, times the largest modulus (K = 3e9).
    for (double s : mod.el.stress) EXPECT_NEAR(s, 0.0, 1e-13 * 3e9);
    std::vector<double> f(2 * nn);
    gatherElementForces(mod.inc, mod.el.nodal_force, f);
    for (double c : f) EXPECT_NEAR(c, 0.0, 1e-13 * 3e9);
  }
}

// ---------------------------------------------------------------------------------------------
// Kernel contracts

// One element (0,0), (1,0), (0,1) under a stretch s along x.
std::vector<double> stretchedElementForce(double s, double depth) {
  Mesh m;
  m.X = {0.0, 0.0, 1.0, 0.0, 0.0, 1.0};
  m.tri = {0, 1, 2};
  Model mod = buildModel(m, {0}, 0);
  MaterialLaw law;
  law.neo_hookean = {2.0, 1.0, 0.0};
  const std::vector<MaterialLaw> table{law};
  const std::vector<double> x{0.0, 0.0, s, 0.0, 0.0, 1.0};
  computeElementForces({table, PlaneKind::Strain, depth, 0.0}, x, std::vector<double>(6, 0.0),
                       mod.el);
  return mod.el.nodal_force;
}

TEST(ElementKernel, StretchedElementPullsItsNodesBack) {
  const double s = 1.1, depth = 0.5;
  const std::vector<double> f = stretchedElementForce(s, depth);
  // sigma_xx = mu/s (s^2 - 1) + lambda/2 (s - 1/s); node 1's opposite edge (x = 0, length 1) has
  // outward normal -e_x: f_1x = -1/2 t sigma_xx.
  const double sxx = 1.0 / s * (s * s - 1) + 1.0 * (s - 1 / s);
  EXPECT_LT(f[2], 0.0);
  EXPECT_GT(f[0], 0.0);
  EXPECT_NEAR(f[2], -0.5 * depth * sxx, 1e-15);
  EXPECT_NEAR(f[0] + f[2] + f[4], 0.0, 1e-15);
  EXPECT_NEAR(f[1] + f[3] + f[5], 0.0, 1e-15);
  // Compressed: pushes them out.
  const std::vector<double> g = stretchedElementForce(0.9, depth);
  EXPECT_GT(g[2], 0.0);
}

TEST(ElementKernel, ReferenceGeometry) {
  const double a[2] = {1.0, 2.0}, b[2] = {4.0, 2.5}, c[2] = {1.5, 5.0};
  double inv[4], area = 0;
  ASSERT_TRUE(referenceGeometry(a, b, c, inv, area));
  const double f00 = b[0] - a[0], f01 = c[0] - a[0], f10 = b[1] - a[1], f11 = c[1] - a[1];
  EXPECT_NEAR(area, 0.5 * (f00 * f11 - f01 * f10), 1e-14);
  EXPECT_NEAR(inv[0] * f00 + inv[1] * f10, 1.0, 1e-14);
  EXPECT_NEAR(inv[0] * f01 + inv[1] * f11, 0.0, 1e-14);
  EXPECT_NEAR(inv[2] * f00 + inv[3] * f10, 0.0, 1e-14);
  EXPECT_NEAR(inv[2] * f01 + inv[3] * f11, 1.0, 1e-14);
  EXPECT_FALSE(referenceGeometry(a, c, b, inv, area));  // clockwise
  EXPECT_LT(area, 0.0);
  const double d[2] = {7.0, 3.0};  // on the line a-b
  EXPECT_FALSE(referenceGeometry(a, b, d, inv, area));
}

TEST(ElementKernel, IncidenceIsCsrInElementOrder) {
  const std::vector<std::int32_t> nodes{0, 1, 2, 2, 1, 3, 3, 4, 2, 0, 2, 4};
  const NodeIncidence inc = buildNodeIncidence(6, nodes, 3);
  EXPECT_EQ(inc.offsets, (std::vector<std::int32_t>{0, 2, 4, 8, 10, 12, 12}));
  // Node 2: element 0 local 2, element 1 local 0, element 2 local 2, element 3 local 1.
  EXPECT_EQ(inc.entries, (std::vector<std::int32_t>{0, 9, 1, 4, 2, 3, 8, 10, 5, 6, 7, 11}));
  EXPECT_THROW(buildNodeIncidence(4, nodes, 3), std::out_of_range);
  EXPECT_THROW(buildNodeIncidence(6, {0, 1}, 3), std::invalid_argument);
}

TEST(ElementKernel, RigidLawGivesZeroForceAndStress) {
  Mesh m;
  m.X = {0.0, 0.0, 1.0, 0.0, 0.0, 1.0};
  m.tri = {0, 1, 2};
  Model mod = buildModel(m, {0}, 0);
  mod.el.nodal_force.assign(6, 42.0);
  mod.el.stress.assign(4, 42.0);
  MaterialLaw law;
  law.kind = LawKind::Rigid;
  const std::vector<MaterialLaw> table{law};
  const std::vector<double> x{0.0, 0.0, 1.5, 0.0, 0.0, 1.0};
  computeElementForces({table, PlaneKind::Strain, 1.0, 0.0}, x, std::vector<double>(6, 0.0),
                       mod.el);
  for (double c : mod.el.nodal_force) EXPECT_EQ(c, 0.0);
  for (double c : mod.el.stress) EXPECT_EQ(c, 0.0);
}

// Several inverted elements: the lowest index and its J are reported, whatever the thread count.
TEST(ElementKernel, ReportsLowestInvertedElement) {
  const Mesh mesh = distortedGrid(40, 40, 1.0, 1.0, 0.15, 99);
  const std::size_t ne = mesh.tri.size() / 3, nn = mesh.X.size() / 2;
  MaterialLaw law;
  law.neo_hookean = {2.0, 1.0, 0.0};
  const std::vector<MaterialLaw> table{law};
  std::vector<double> x = mesh.X;
  // Push one node of element 1500 and of element 2900 through their opposite edges.
  for (std::size_t e : {2900u, 1500u}) {
    const std::int32_t* c = &mesh.tri[3 * e];
    for (int k = 0; k < 2; ++k)
      x[2 * c[0] + k] = mesh.X[2 * c[1] + k] + mesh.X[2 * c[2] + k] - mesh.X[2 * c[0] + k];
  }
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    Model mod = buildModel(mesh, std::vector<std::int32_t>(ne, 0), 0);
    const ElementForceReport rep = computeElementForces({table, PlaneKind::Strain, 1.0, 0.0}, x,
                                                        std::vector<double>(2 * nn, 0.0), mod.el);
    ASSERT_GE(rep.first_inverted, 0);
    EXPECT_LE(rep.first_inverted, 1500);
    EXPECT_LT(rep.inverted_jacobian, 0.0);
    // Whichever element is lowest (a moved node may also invert a neighbour), it is inverted and
    // got zero output; none below it is.
    const auto bad = static_cast<std::size_t>(rep.first_inverted);
    for (int k = 0; k < 6; ++k) EXPECT_EQ(mod.el.nodal_force[6 * bad + k], 0.0);
    for (std::size_t e = 0; e < bad; ++e) {
      const std::int32_t* c = &mesh.tri[3 * e];
      const double j = (x[2 * c[1]] - x[2 * c[0]]) * (x[2 * c[2] + 1] - x[2 * c[0] + 1]) -
                       (x[2 * c[2]] - x[2 * c[0]]) * (x[2 * c[1] + 1] - x[2 * c[0] + 1]);
      ASSERT_GT(j, 0.0) << "element " << e;
    }
  }
  omp_set_num_threads(omp_get_num_procs());
}

// >= 20k triangles with scattered node numbering, mixed laws, damping and a random deformation:
// the gathered node forces (and stresses, histories) are bitwise equal for 1 and 2 threads.
TEST(ElementKernel, ForcesAreBitwiseIndependentOfThreadCount) {
  Mesh mesh = distortedGrid(110, 100, 2.0, 1.5, 0.15, 4242);
  const std::size_t ne = mesh.tri.size() / 3, nn = mesh.X.size() / 2;
  ASSERT_GE(ne, 20000u);
  // Scatter the node numbering so neighbouring elements' nodes are far apart in memory.
  std::vector<std::int32_t> perm(nn);
  std::iota(perm.begin(), perm.end(), 0);
  Lcg rng{2024};
  for (std::size_t i = nn - 1; i > 0; --i) {
    const auto j = static_cast<std::size_t>((rng.next() + 1.0) * 0.5 * static_cast<double>(i + 1));
    std::swap(perm[i], perm[std::min(j, i)]);
  }
  std::vector<double> X(2 * nn);
  for (std::size_t i = 0; i < nn; ++i) {
    X[2 * perm[i]] = mesh.X[2 * i];
    X[2 * perm[i] + 1] = mesh.X[2 * i + 1];
  }
  for (std::int32_t& n : mesh.tri) n = perm[n];
  mesh.X = X;

  MaterialLaw glass;
  glass.neo_hookean = {2.0e10, 3.0e10, 50.0};
  MaterialLaw pvb;
  pvb.kind = LawKind::Viscoelastic;
  pvb.prony = {2e9, 0.69e6, {999.31e6, 1e6}, {12.6, 1000.0}, 10.0};
  MaterialLaw rigid;
  rigid.kind = LawKind::Rigid;
  const std::vector<MaterialLaw> table{glass, pvb, rigid};
  std::vector<std::int32_t> material(ne);
  for (std::size_t e = 0; e < ne; ++e) material[e] = static_cast<std::int32_t>((e / 7) % 3);

  std::vector<double> x(2 * nn), v(2 * nn);
  for (std::size_t i = 0; i < 2 * nn; ++i) {
    x[i] = mesh.X[i] * (i % 2 ? 0.97 : 1.02) + 2e-4 * rng.next();
    v[i] = 3.0 * rng.next();
  }
  const ElementForceParams p{table, PlaneKind::Strain, 1.0, 1e-6};

  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    Model mod = buildModel(mesh, material, pronyHistoryStride(2));
    std::vector<double> f(2 * nn);
    for (int step = 0; step < 3; ++step) {  // several steps, so the history feeds back
      EXPECT_EQ(computeElementForces(p, x, v, mod.el).first_inverted, -1);
      gatherElementForces(mod.inc, mod.el.nodal_force, f);
    }
    return std::make_pair(f, mod.el);
  };
  const auto [f1, el1] = run(1);
  const auto [f2, el2] = run(2);
  omp_set_num_threads(omp_get_num_procs());
  ASSERT_EQ(f1.size(), f2.size());
  EXPECT_EQ(std::memcmp(f1.data(), f2.data(), f1.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(el1.stress.data(), el2.stress.data(), el1.stress.size() * sizeof(double)),
            0);
  EXPECT_EQ(
      std::memcmp(el1.history.data(), el2.history.data(), el1.history.size() * sizeof(double)), 0);
  double f_max = 0;
  for (double c : f1) f_max = std::max(f_max, std::abs(c));
  EXPECT_GT(f_max, 0.0);
}

}  // namespace
