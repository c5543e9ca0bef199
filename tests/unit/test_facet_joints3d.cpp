// The 3D facet joint kernel (facet_joints3d.hpp, docs/theory.md "3D facet joints") against its
// definition: the nodal forces as the exact gradient of the joint's energy, frame included
// (finite differences on intact, softening, broken-and-pressed and slid states), the activation
// traction at zero separation, invariance under rotation and translation, zero net force and
// moment, and the same bits on 1 and 2 threads.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "fdem/solver/fracture/facet_joints3d.hpp"

namespace {

using namespace fdem::solver;
using Vec = std::array<double, 3>;

constexpr double kPi = 3.14159265358979323846;

std::string sci(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3e", x);
  return buffer;
}

Vec cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec& a, const Vec& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// Rotation by `angle` about the unit `axis` (Rodrigues).
struct Rotation {
  double m[3][3];
  Rotation(Vec axis, double angle) {
    const double len = std::sqrt(dot(axis, axis));
    for (double& a : axis) a /= len;
    const double c = std::cos(angle), s = std::sin(angle);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m[i][j] = (i == j ? c : 0.0) + (1.0 - c) * axis[i] * axis[j];
    m[0][1] -= s * axis[2];
    m[0][2] += s * axis[1];
    m[1][0] += s * axis[2];
    m[1][2] -= s * axis[0];
    m[2][0] -= s * axis[1];
    m[2][1] += s * axis[0];
  }
  Vec operator()(const double* v) const {
    return {m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2]};
  }
};

// Glass's G by default; the gradient tests take a G a hundred times glass's, so that the
// softening length is a fair part of the facet as well (d_0 = t_c / kSoft below).
std::vector<JointMaterial> materials(double g_i = 8.0, double g_ii = 16.0) {
  JointMaterial m;
  m.name = "glass";
  m.on_demand = true;
  m.extrinsic.G_I = g_i;
  m.extrinsic.G_II = g_ii;
  m.extrinsic.softening = SofteningKind::Munjiza;
  return {m};
}

// A scalene facet of about 0.1 mm (normal +z), its area.
constexpr double kFacet[3][3] = {{0.0, 0.0, 0.0}, {1.0e-4, 0.1e-4, 0.0}, {0.3e-4, 0.9e-4, 0.0}};
double facetArea() {
  const Vec a = {kFacet[1][0] - kFacet[0][0], kFacet[1][1] - kFacet[0][1], 0.0};
  const Vec b = {kFacet[2][0] - kFacet[0][0], kFacet[2][1] - kFacet[0][1], 0.0};
  return 0.5 * std::sqrt(dot(cross(a, b), cross(a, b)));
}

// One joint on nodes 0..5, activated at (t_n, t_s1, t_s2) with slope k, and the ledger's
// activation booking (fracture phase): start_energy and input.
TetJointState oneJoint(double t_n, double t_s1, double t_s2, double k,
                       const std::vector<JointMaterial>& mats = materials()) {
  TetJointState s;
  s.append();
  for (int i = 0; i < 6; ++i) s.nodes[static_cast<std::size_t>(i)] = i;
  s.elements = {0, 1};
  s.facet[0] = 0;
  s.area0[0] = facetArea();
  ActivatedJoint a = activateJoint3(t_n, t_s1, t_s2, k, mats[0].extrinsic);
  a.start_energy = 0.5 * a.strength * a.strength / a.stiffness * s.area0[0];
  s.activation[0] = a;
  s.input[0] =
      extrinsicStoredEnergy3(0.0, 0.0, 0.0, 0.0, a, mats[0].extrinsic.softening) * s.area0[0];
  return s;
}

// Positions: A's face on the facet, B's at A's plus `separation[i]` at vertex i, the mid-surface
// warped by `warp` (m) out of plane at vertex 2 and the whole turned by `turn` and moved by
// `shift`.
std::vector<double> place(const double separation[3][3], double warp, const Rotation& turn,
                          const Vec& shift) {
  std::vector<double> x(18);
  for (int i = 0; i < 3; ++i) {
    double a[3] = {kFacet[i][0], kFacet[i][1], kFacet[i][2] + (i == 2 ? warp : 0.0)};
    double b[3];
    for (int c = 0; c < 3; ++c) b[c] = a[c] + separation[i][c];
    const Vec ra = turn(a), rb = turn(b);
    for (int c = 0; c < 3; ++c) {
      x[static_cast<std::size_t>(3 * i + c)] = ra[static_cast<std::size_t>(c)] + shift[c];
      x[static_cast<std::size_t>(3 * (3 + i) + c)] = rb[static_cast<std::size_t>(c)] + shift[c];
    }
  }
  return x;
}

double storedAt(const TetJointForceParams& p, const std::vector<double>& x, TetJointState s) {
  return computeTetJointForces(p, x, s).stored;
}

// Largest |f + dW/dx| (central differences of the stored energy, state frozen) over the largest
// |f|.
double gradientError(const TetJointForceParams& p, const std::vector<double>& x,
                     const TetJointState& s, double step) {
  TetJointState at = s;
  computeTetJointForces(p, x, at);
  double worst = 0.0, largest = 0.0;
  for (double f : at.nodal_force) largest = std::max(largest, std::abs(f));
  for (std::size_t i = 0; i < x.size(); ++i) {
    std::vector<double> plus = x, minus = x;
    plus[i] += step;
    minus[i] -= step;
    const double derivative = (storedAt(p, plus, s) - storedAt(p, minus, s)) / (2.0 * step);
    worst = std::max(worst, std::abs(at.nodal_force[i] + derivative));
  }
  return worst / largest;
}

// A soft slope (d_0 = t_c / k = 45 um, half the facet) so that the separations are a fair part
// of the facet and the frame's terms weigh as much as the tractions.
constexpr double kSoft = 1e12;
constexpr double kTn = 30e6, kTs1 = 20e6, kTs2 = -25e6;

TEST(TetJoints, ForcesAreTheGradientOfTheEnergyIntact) {
  const auto mats = materials(800.0, 1600.0);
  TetJointForceParams p;
  p.materials = mats;
  TetJointState s = oneJoint(kTn, kTs1, kTs2, kSoft, mats);
  // Back towards the unshifted origin by 30 % of d_0 (against the activation traction's
  // direction u, about (e1, e2, n) = (x, y, z) here), different at each vertex: d < d_0
  // everywhere, no damage.
  const double d0 = s.activation[0].strength / kSoft;
  const double u[3] = {kTs1 * d0 / s.activation[0].strength, kTs2 * d0 / s.activation[0].strength,
                       kTn * d0 / s.activation[0].strength};
  const double sep[3][3] = {{-0.3 * u[0] + 0.05 * d0, -0.3 * u[1], -0.3 * u[2] + 0.02 * d0},
                            {-0.3 * u[0], -0.3 * u[1] - 0.04 * d0, -0.3 * u[2]},
                            {-0.3 * u[0] - 0.03 * d0, -0.3 * u[1], -0.3 * u[2] + 0.06 * d0}};
  const auto x = place(sep, 0.2e-4, Rotation({1.0, 2.0, 0.5}, 0.7), {1e-3, -2e-3, 5e-4});
  TetJointState probe = s;
  computeTetJointForces(p, x, probe);
  for (double d : probe.damage) ASSERT_EQ(d, 0.0);
  const double error = gradientError(p, x, s, 1e-10);
  RecordProperty("relative_gradient_error", sci(error));
  EXPECT_LT(error, 1e-6);
}

TEST(TetJoints, ForcesAreTheGradientOfTheEnergySoftening) {
  const auto mats = materials(800.0, 1600.0);
  TetJointForceParams p;
  p.materials = mats;
  TetJointState s = oneJoint(kTn, kTs1, kTs2, kSoft, mats);
  const ActivatedJoint& a = s.activation[0];
  const double d0 = a.strength / kSoft;
  // Damage 0.5 at every point, the separation below its envelope (elastic at fixed D).
  for (double& d : s.damage) d = 0.5;
  const double reach = 0.25 * a.critical_opening;
  const double sep[3][3] = {{0.3 * reach, 0.2 * reach, -0.1 * reach},
                            {0.5 * reach, -0.1 * reach, 0.2 * reach},
                            {0.2 * reach + 0.1 * d0, 0.3 * reach, 0.1 * reach}};
  const auto x = place(sep, -0.15e-4, Rotation({0.3, -1.0, 0.8}, 1.9), {0.0, 0.0, 0.0});
  TetJointState probe = s;
  computeTetJointForces(p, x, probe);
  for (double d : probe.damage) ASSERT_EQ(d, 0.5);
  ASSERT_GT(probe.stored[0], 0.0);
  const double error = gradientError(p, x, s, 1e-10);
  RecordProperty("relative_gradient_error", sci(error));
  EXPECT_LT(error, 1e-6);
}

// A broken joint pressed shut and sticking (friction below its cap), its faces slid by `slide`
// (a share of the facet) along a diagonal of the facet's plane, the mid-surface warped and the
// whole turned.
double brokenGradientError(double slide_share, const char* what) {
  const auto mats = materials();
  TetJointForceParams p;
  p.materials = mats;
  TetJointState s = oneJoint(kTn, kTs1, kTs2, kSoft);
  s.broken[0] = 1;
  for (double& d : s.damage) d = 1.0;
  const double h = std::sqrt(4.0 * s.area0[0] / std::sqrt(3.0));
  const double o0 = s.activation[0].opening_offset;
  const double slide = slide_share * h;
  const double sep[3][3] = {{0.7 * slide, 0.7 * slide, -o0 - 2e-6},
                            {0.75 * slide, 0.68 * slide, -o0 - 3e-6},
                            {0.69 * slide, 0.72 * slide, -o0 - 1.5e-6}};
  const auto x = place(sep, 0.1e-4, Rotation({-1.0, 0.4, 0.6}, 2.3), {2e-4, 0.0, -1e-4});
  // Stick points where the faces are (no friction: they follow), then moved a little so the
  // stick springs pull, below the cap mu |sigma|.
  computeTetJointForces(p, x, s);
  for (double& anchor : s.stick) anchor -= 0.5e-6;
  p.friction = 0.5;
  TetJointState probe = s;
  computeTetJointForces(p, x, probe);
  EXPECT_EQ(probe.broken[0], 1) << what;
  for (std::size_t i = 0; i < s.stick.size(); ++i) EXPECT_EQ(probe.stick[i], s.stick[i]) << what;
  EXPECT_GT(probe.stored[0], 0.0) << what;
  return gradientError(p, x, s, 1e-11);
}

TEST(TetJoints, ForcesAreTheGradientOfTheEnergyBrokenAndPressed) {
  const double error = brokenGradientError(0.02, "pressed");
  RecordProperty("relative_gradient_error", sci(error));
  EXPECT_LT(error, 1e-6);
}

TEST(TetJoints, ForcesAreTheGradientOfTheEnergySlidUnderFriction) {
  const double error = brokenGradientError(0.3, "slid");
  RecordProperty("relative_gradient_error", sci(error));
  EXPECT_LT(error, 1e-6);
}

// At zero separation an activated joint carries exactly the traction the continuum had: on B the
// resultant -A (t_n0 n + t_s0,1 e1 + t_s0,2 e2), on A its opposite, each node a third of the
// normal part (the frame's line tension W grad N_k lies in the plane and sums to zero).
TEST(TetJoints, ZeroSeparationCarriesTheActivationTraction) {
  const auto mats = materials();
  TetJointForceParams p;
  p.materials = mats;
  for (double k : {kSoft, 7e14}) {
    TetJointState s = oneJoint(kTn, kTs1, kTs2, k);
    const double zero[3][3] = {};
    const auto x = place(zero, 0.0, Rotation({0.0, 0.0, 1.0}, 0.0), {0.0, 0.0, 0.0});
    computeTetJointForces(p, x, s);
    const double area = facetArea();
    // The frame: n = +z, e1 along node 0 -> 1, e2 = n x e1.
    const double len = std::hypot(kFacet[1][0], kFacet[1][1]);
    const Vec e1 = {kFacet[1][0] / len, kFacet[1][1] / len, 0.0};
    const Vec n = {0.0, 0.0, 1.0};
    const Vec e2 = cross(n, e1);
    Vec traction;
    for (std::size_t c = 0; c < 3; ++c) traction[c] = kTn * n[c] + kTs1 * e1[c] + kTs2 * e2[c];
    const double scale = area * std::sqrt(dot(traction, traction));
    for (std::size_t c = 0; c < 3; ++c) {
      double on_a = 0.0, on_b = 0.0;
      for (std::size_t i = 0; i < 3; ++i) {
        on_a += s.nodal_force[3 * i + c];
        on_b += s.nodal_force[3 * (3 + i) + c];
      }
      EXPECT_NEAR(on_b, -area * traction[c], 1e-14 * scale) << "k " << k << " component " << c;
      EXPECT_NEAR(on_a, area * traction[c], 1e-14 * scale) << "k " << k << " component " << c;
    }
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_NEAR(s.nodal_force[3 * i + 2], area * kTn / 3.0, 1e-14 * scale);
      EXPECT_NEAR(s.nodal_force[3 * (3 + i) + 2], -area * kTn / 3.0, 1e-14 * scale);
    }
  }
}

// A general joint state for the invariance tests: softening, or broken and pressed.
void generalSeparation(TetJointState& s, bool broken, double separation[3][3]) {
  const ActivatedJoint& a = s.activation[0];
  if (broken) {
    s.broken[0] = 1;
    for (double& d : s.damage) d = 1.0;
    const double o0 = a.opening_offset;
    const double sep[3][3] = {
        {3e-6, 2e-6, -o0 - 2e-6}, {4e-6, 1e-6, -o0 - 1e-6}, {2e-6, 3e-6, -o0 - 3e-6}};
    std::copy(&sep[0][0], &sep[0][0] + 9, &separation[0][0]);
  } else {
    const double r = 0.3 * a.critical_opening;
    const double sep[3][3] = {
        {0.3 * r, 0.2 * r, 0.4 * r}, {0.5 * r, -0.1 * r, 0.2 * r}, {0.2 * r, 0.3 * r, 0.1 * r}};
    std::copy(&sep[0][0], &sep[0][0] + 9, &separation[0][0]);
  }
}

TEST(TetJoints, RotatingTheJointRotatesItsForces) {
  const auto mats = materials();
  for (bool broken : {false, true}) {
    TetJointForceParams p;
    p.materials = mats;
    p.friction = 0.5;
    TetJointState base = oneJoint(kTn, kTs1, kTs2, kSoft);
    double sep[3][3];
    generalSeparation(base, broken, sep);
    const Rotation none({0.0, 0.0, 1.0}, 0.0);
    const auto x = place(sep, 0.2e-4, none, {0.0, 0.0, 0.0});
    TetJointState reference = base;
    const JointForceReport r0 = computeTetJointForces(p, x, reference);
    double largest = 0.0;
    for (double f : reference.nodal_force) largest = std::max(largest, std::abs(f));
    ASSERT_GT(largest, 0.0);
    for (double angle : {0.3, 1.7, -2.9}) {
      const Rotation turn({0.4, -0.7, 1.1}, angle);
      const auto xr = place(sep, 0.2e-4, turn, {0.0, 0.0, 0.0});
      TetJointState turned = base;
      const JointForceReport r1 = computeTetJointForces(p, xr, turned);
      EXPECT_NEAR(r1.stored, r0.stored, 1e-13 * std::abs(r0.stored)) << broken;
      EXPECT_NEAR(r1.dissipated, r0.dissipated, 1e-12 * std::abs(r0.dissipated) + 1e-30) << broken;
      for (std::size_t i = 0; i < 6; ++i) {
        const Vec expected = turn(&reference.nodal_force[3 * i]);
        for (std::size_t c = 0; c < 3; ++c)
          EXPECT_NEAR(turned.nodal_force[3 * i + c], expected[c], 1e-12 * largest)
              << "broken " << broken << " angle " << angle << " node " << i;
      }
    }
  }
}

TEST(TetJoints, TranslatingTheJointLeavesItsForcesAndNetForceAndMomentAreZero) {
  const auto mats = materials();
  for (bool broken : {false, true}) {
    TetJointForceParams p;
    p.materials = mats;
    p.friction = 0.5;
    TetJointState base = oneJoint(kTn, kTs1, kTs2, kSoft);
    double sep[3][3];
    generalSeparation(base, broken, sep);
    const Rotation turn({1.0, 1.0, 0.0}, 0.8);
    const auto x = place(sep, -0.3e-4, turn, {0.0, 0.0, 0.0});
    const auto xs = place(sep, -0.3e-4, turn, {3e-3, -1e-3, 2e-3});
    TetJointState at = base, moved = base;
    computeTetJointForces(p, x, at);
    computeTetJointForces(p, xs, moved);
    double largest = 0.0;
    for (double f : at.nodal_force) largest = std::max(largest, std::abs(f));
    for (std::size_t i = 0; i < 18; ++i)
      EXPECT_NEAR(moved.nodal_force[i], at.nodal_force[i], 1e-10 * largest) << broken;
    // Net force and moment about the origin: the energy does not change under rigid motions.
    Vec force{}, moment{};
    for (std::size_t i = 0; i < 6; ++i) {
      const Vec f = {at.nodal_force[3 * i], at.nodal_force[3 * i + 1], at.nodal_force[3 * i + 2]};
      const Vec r = {x[3 * i], x[3 * i + 1], x[3 * i + 2]};
      const Vec m = cross(r, f);
      for (std::size_t c = 0; c < 3; ++c) {
        force[c] += f[c];
        moment[c] += m[c];
      }
    }
    for (std::size_t c = 0; c < 3; ++c) {
      EXPECT_NEAR(force[c], 0.0, 1e-14 * largest) << broken;
      EXPECT_NEAR(moment[c], 0.0, 1e-14 * largest * 1e-4) << broken;  // arm ~ the facet
    }
  }
}

// A sheet of joints on a triangulated grid (shared vertices, so several joints meet at a node),
// with random activations and separations that leave some intact, some softening, some broken.
struct Sheet {
  TetJointState joints;
  std::vector<double> x0, x1, x2;
  std::size_t node_count = 0;
};

Sheet sheet(int cells) {
  Sheet s;
  const int side = cells + 1;
  const auto vertices = static_cast<std::size_t>(side * side);
  s.node_count = 2 * vertices;
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto mats = materials();
  const double spacing = 1e-4, k = 7e14;
  s.x0.assign(3 * s.node_count, 0.0);
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i) {
      const auto v = static_cast<std::size_t>(j * side + i);
      const double p[3] = {spacing * (i + 0.2 * unit(rng)), spacing * (j + 0.2 * unit(rng)),
                           spacing * 0.1 * unit(rng)};
      for (std::size_t c = 0; c < 3; ++c) {
        s.x0[3 * v + c] = p[c];
        s.x0[3 * (vertices + v) + c] = p[c];
      }
    }
  auto add = [&](int a, int b, int c) {
    s.joints.append();
    const std::size_t j = s.joints.count() - 1;
    const int ids[3] = {a, b, c};
    for (std::size_t q = 0; q < 3; ++q) {
      s.joints.nodes[6 * j + q] = ids[q];
      s.joints.nodes[6 * j + 3 + q] = ids[q] + static_cast<int>(vertices);
    }
    s.joints.area0[j] = 0.5 * spacing * spacing;
    ActivatedJoint act =
        activateJoint3(40e6 * unit(rng), 30e6 * unit(rng), 30e6 * unit(rng), k, mats[0].extrinsic);
    act.start_energy = 0.5 * act.strength * act.strength / k * s.joints.area0[j];
    s.joints.activation[j] = act;
    s.joints.input[j] =
        extrinsicStoredEnergy3(0.0, 0.0, 0.0, 0.0, act, SofteningKind::Munjiza) * s.joints.area0[j];
  };
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i) {
      const int v = j * side + i;
      add(v, v + 1, v + side + 1);
      add(v, v + side + 1, v + side);
    }
  // Three states of B's nodes: moved by up to 0.3, 1 and 3 um (beyond delta_c ~ 0.3 um).
  s.x1 = s.x0;
  s.x2 = s.x0;
  for (std::size_t v = 0; v < vertices; ++v)
    for (std::size_t c = 0; c < 3; ++c) {
      const double u = unit(rng);
      s.x1[3 * (vertices + v) + c] += 0.3e-6 * u + 0.7e-6 * unit(rng);
      s.x2[3 * (vertices + v) + c] += 3e-6 * u;
    }
  return s;
}

struct PassResult {
  std::vector<JointForceReport> reports;
  TetJointState joints;
  std::vector<double> node_force;
};

PassResult runSheet(const Sheet& s, int threads) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  const auto mats = materials();
  PassResult out;
  out.joints = s.joints;
  const NodeIncidence incidence = buildNodeIncidence(s.node_count, out.joints.nodes, 6);
  TetJointForceParams p;
  p.materials = mats;
  p.friction = 0.4;
  out.reports.push_back(computeTetJointForces(p, s.x0, out.joints));
  p.x_prev = s.x0;
  out.reports.push_back(computeTetJointForces(p, s.x1, out.joints));
  p.x_prev = s.x1;
  out.reports.push_back(computeTetJointForces(p, s.x2, out.joints));
  out.node_force.assign(3 * s.node_count, 0.0);
  addTetJointForces(incidence, out.joints.nodal_force, out.node_force);
  omp_set_num_threads(saved);
  return out;
}

TEST(TetJoints, OneAndTwoThreadsGiveTheSameBits) {
  const Sheet s = sheet(36);  // 2592 joints: above the parallel threshold
  ASSERT_GE(s.joints.count(), kParallelThreshold);
  const PassResult one = runSheet(s, 1);
  const PassResult two = runSheet(s, 2);
  std::size_t intact = 0, broken = 0;
  for (std::size_t j = 0; j < one.joints.count(); ++j)
    (one.joints.broken[j] ? broken : intact) += 1;
  RecordProperty("intact", std::to_string(intact));
  RecordProperty("broken", std::to_string(broken));
  EXPECT_GT(intact, 0u);
  EXPECT_GT(broken, 0u);
  ASSERT_EQ(one.reports.size(), two.reports.size());
  for (std::size_t i = 0; i < one.reports.size(); ++i) {
    EXPECT_EQ(one.reports[i].stored, two.reports[i].stored);
    EXPECT_EQ(one.reports[i].dissipated, two.reports[i].dissipated);
    EXPECT_EQ(one.reports[i].friction, two.reports[i].friction);
    EXPECT_EQ(one.reports[i].work, two.reports[i].work);
    EXPECT_EQ(one.reports[i].newly_broken, two.reports[i].newly_broken);
    EXPECT_EQ(one.reports[i].newly_released, two.reports[i].newly_released);
    EXPECT_EQ(one.reports[i].released_start_energy, two.reports[i].released_start_energy);
  }
  EXPECT_LT(one.reports[2].work, 0.0);  // the joints' forces resist the faces parting
  EXPECT_GT(one.reports[2].newly_broken + one.reports[1].newly_broken, 0u);
  EXPECT_EQ(one.joints.nodal_force, two.joints.nodal_force);
  EXPECT_EQ(one.joints.damage, two.joints.damage);
  EXPECT_EQ(one.joints.stick, two.joints.stick);
  EXPECT_EQ(one.joints.work_in, two.joints.work_in);
  EXPECT_EQ(one.node_force, two.node_force);
  // The gather adds each node's joint forces in incidence order: a node's sum, as listed.
  const NodeIncidence incidence = buildNodeIncidence(s.node_count, one.joints.nodes, 6);
  for (std::size_t node = 0; node < s.node_count; node += 37) {
    double sum[3] = {0.0, 0.0, 0.0};
    for (auto e = incidence.offsets[node]; e < incidence.offsets[node + 1]; ++e)
      for (std::size_t c = 0; c < 3; ++c)
        sum[c] += one.joints.nodal_force[3 * static_cast<std::size_t>(incidence.entries[e]) + c];
    for (std::size_t c = 0; c < 3; ++c) EXPECT_EQ(one.node_force[3 * node + c], sum[c]);
  }
}

// The release rules (docs/theory.md "3D facet joints"), with h the side of the equilateral
// triangle of the facet's area: broken faces parted by h, slid by h / 2 while not pressed (by h
// while pressed), or turned 45 degrees against each other go to general contact (state 2), what
// they stored booked as friction.
struct Release {
  const char* name;
  double opening;  // shifted opening o^ at every vertex, in h
  double slide;    // along e1, in h
  double turn;     // B's face turned about e1 through its centroid, degrees
  bool released;
};

TEST(TetJoints, BrokenFacesAreReleasedWhenTheyPartSlideOffOrTurn) {
  const auto mats = materials();
  const double h = std::sqrt(4.0 * facetArea() / std::sqrt(3.0));
  const double pressed = -1e-8 / h;  // o^ = -10 nm
  const Release cases[] = {
      {"parted by 0.9 h", 0.9, 0.0, 0.0, false},
      {"parted by 1.1 h", 1.1, 0.0, 0.0, true},
      {"apart, slid 0.4 h", 1e-3, 0.4, 0.0, false},
      {"apart, slid 0.6 h", 1e-3, 0.6, 0.0, true},
      {"pressed, slid 0.6 h", pressed, 0.6, 0.0, false},
      {"pressed, slid 1.1 h", pressed, 1.1, 0.0, true},
      {"pressed, turned 40 degrees", pressed, 0.0, 40.0, false},
      {"pressed, turned 50 degrees", pressed, 0.0, 50.0, true},
  };
  const double len = std::hypot(kFacet[1][0], kFacet[1][1]);
  const Vec e1 = {kFacet[1][0] / len, kFacet[1][1] / len, 0.0};
  for (const Release& c : cases) {
    TetJointForceParams p;
    p.materials = mats;
    p.friction = 0.5;
    TetJointState s = oneJoint(kTn, kTs1, kTs2, 7e14);
    s.broken[0] = 1;
    for (double& d : s.damage) d = 1.0;
    const double o0 = s.activation[0].opening_offset;
    double sep[3][3];
    for (int i = 0; i < 3; ++i) {
      for (int k = 0; k < 3; ++k) sep[i][k] = c.slide * h * e1[static_cast<std::size_t>(k)];
      sep[i][2] += c.opening * h - o0;
    }
    std::vector<double> x = place(sep, 0.0, Rotation({0.0, 0.0, 1.0}, 0.0), {0.0, 0.0, 0.0});
    if (c.turn != 0.0) {
      // B's nodes turned about the axis e1 through B's centroid.
      double centre[3] = {0.0, 0.0, 0.0};
      for (std::size_t i = 3; i < 6; ++i)
        for (std::size_t k = 0; k < 3; ++k) centre[k] += x[3 * i + k] / 3.0;
      const Rotation turn(e1, c.turn * kPi / 180.0);
      for (std::size_t i = 3; i < 6; ++i) {
        const double r[3] = {x[3 * i] - centre[0], x[3 * i + 1] - centre[1],
                             x[3 * i + 2] - centre[2]};
        const Vec t = turn(r);
        for (std::size_t k = 0; k < 3; ++k) x[3 * i + k] = t[k] + centre[k];
      }
    }
    s.stored[0] = 1e-9;  // as if the last pass stored that: the release books it as friction
    const double created = tetJointEnergyCreated(s, 0);
    const JointForceReport r = computeTetJointForces(p, x, s);
    EXPECT_EQ(r.newly_released, c.released ? 1u : 0u) << c.name;
    EXPECT_EQ(s.broken[0], c.released ? 2 : 1) << c.name;
    if (c.released) {
      EXPECT_EQ(s.stored[0], 0.0) << c.name;
      EXPECT_EQ(s.friction[0], 1e-9) << c.name;
      EXPECT_NEAR(tetJointEnergyCreated(s, 0), created, 1e-24) << c.name;
      for (double f : s.nodal_force) EXPECT_EQ(f, 0.0) << c.name;
      // Released stays released, without forces.
      const JointForceReport again = computeTetJointForces(p, x, s);
      EXPECT_EQ(again.newly_released, 0u) << c.name;
      EXPECT_EQ(s.broken[0], 2) << c.name;
      for (double f : s.nodal_force) EXPECT_EQ(f, 0.0) << c.name;
    }
  }
}

// A joint not yet broken whose faces turned 45 degrees (a hinge the law alone never breaks) is
// broken there and released: it dissipates what it stored, the ledger takes the activation
// state's energy back, and the pass creates no energy.
TEST(TetJoints, IntactJointWhoseFacesTurnedBreaksAndIsReleased) {
  const auto mats = materials();
  TetJointForceParams p;
  p.materials = mats;
  TetJointState s = oneJoint(kTn, kTs1, kTs2, 7e14);
  const double zero[3][3] = {};
  std::vector<double> x = place(zero, 0.0, Rotation({0.0, 0.0, 1.0}, 0.0), {0.0, 0.0, 0.0});
  computeTetJointForces(p, x, s);
  const double stored = s.stored[0];
  const double start = s.activation[0].start_energy;
  const double input = s.input[0];
  EXPECT_NEAR(stored, input, 1e-15 * input);
  const double created = tetJointEnergyCreated(s, 0);
  // B's face turned by 50 degrees about its edge 0 -> 1.
  const Rotation turn({kFacet[1][0], kFacet[1][1], 0.0}, 50.0 * kPi / 180.0);
  for (std::size_t i = 4; i < 6; ++i) {
    const Vec t = turn(&x[3 * i]);
    for (std::size_t k = 0; k < 3; ++k) x[3 * i + k] = t[k];
  }
  p.time = 1.5e-6;
  const JointForceReport r = computeTetJointForces(p, x, s);
  EXPECT_EQ(r.newly_broken, 1u);
  EXPECT_EQ(r.newly_released, 1u);
  EXPECT_EQ(s.broken[0], 2);
  EXPECT_EQ(s.break_time[0], 1.5e-6);
  EXPECT_EQ(tetJointDamage(s, 0), 1.0);
  EXPECT_EQ(r.released_start_energy, start);
  EXPECT_NEAR(s.dissipated[0], stored - start, 1e-15 * stored);
  EXPECT_NEAR(s.input[0], input - start, 1e-15 * input);
  EXPECT_NEAR(tetJointEnergyCreated(s, 0), created, 1e-15 * input);
}

}  // namespace
