// V8 in 3D (docs/verification.md, docs/theory.md "3D facet joints"): a patch of 8 facet joints
// between tetrahedra' faces, activated at a given traction and pulled apart quasi-statically (B's
// nodes moved, A's held) in mode I, mode II along e1 and along a diagonal of the facet's plane, and
// mixed mode: the energy the joints took per unit area (the work of their forces, by the
// trapezoid, and their booked dissipation) against G_I, G_II and the mixed G. Then the energy
// identity work_in + input = stored + dissipated + friction over a full open, close, slide and
// reopen cycle through the broken faces' contact and friction; Coulomb friction's dissipation
// mu |sigma| A s; and a pressed, sticking patch turned rigidly, on which the joints' forces do no
// work (exact gradient: no pumping).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../common/figures.hpp"
#include "fdem/solver/fracture/facet_joints3d.hpp"

namespace {

using namespace fdem::solver;
using Vec = std::array<double, 3>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kTensile = 45e6, kCohesion = 45e6;  // Pa, glass with beta = 1
constexpr double kGI = 8.0, kGII = 16.0;             // J/m^2
constexpr double kStiffness = 70e9 / 1e-4;           // Pa/m, E / h
constexpr double kSpacing = 1e-4;                    // m, the patch's grid

std::string sci(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4e", x);
  return buffer;
}

Vec add(const Vec& a, const Vec& b, double scale = 1.0) {
  return {a[0] + scale * b[0], a[1] + scale * b[1], a[2] + scale * b[2]};
}
Vec cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec& a, const Vec& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Vec unit(const Vec& a) {
  const double l = std::sqrt(dot(a, a));
  return {a[0] / l, a[1] / l, a[2] / l};
}

// Rotation by `angle` about the unit `axis` (Rodrigues).
Vec rotate(const Vec& v, Vec axis, double angle) {
  axis = unit(axis);
  const double c = std::cos(angle), s = std::sin(angle);
  const Vec k_cross_v = cross(axis, v);
  const double k_dot_v = dot(axis, v);
  Vec out;
  for (std::size_t i = 0; i < 3; ++i)
    out[i] = v[i] * c + k_cross_v[i] * s + axis[i] * k_dot_v * (1.0 - c);
  return out;
}

std::vector<JointMaterial> materials(SofteningKind kind) {
  JointMaterial m;
  m.name = "glass";
  m.on_demand = true;
  m.extrinsic.G_I = kGI;
  m.extrinsic.G_II = kGII;
  m.extrinsic.softening = kind;
  return {m};
}

// 2 x 2 squares of the grid, each cut into 2 triangles: 8 joints on 9 vertices, A's nodes 0..8
// and B's 9..17 coinciding at rest, the whole tilted out of the xy plane so that no frame vector
// is a coordinate axis.
struct Patch {
  TetJointState joints;
  std::vector<double> rest;  // [3 x 18]
  NodeIncidence incidence;
  Vec normal{}, e1{}, e2{};  // joint 0's frame (every joint's normal is the patch's)
  double area = 0.0;         // m^2, of the whole patch
  static constexpr std::size_t kVertices = 9;
};

const Vec kTiltAxis = {0.3, -1.0, 0.4};
constexpr double kTilt = 0.6;

Patch patch(double t_n, const Vec& shear, SofteningKind kind) {
  Patch p;
  p.rest.assign(3 * 2 * Patch::kVertices, 0.0);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      const auto v = static_cast<std::size_t>(3 * j + i);
      const Vec r = rotate({kSpacing * i, kSpacing * j, 0.0}, kTiltAxis, kTilt);
      for (std::size_t c = 0; c < 3; ++c) {
        p.rest[3 * v + c] = r[c];
        p.rest[3 * (Patch::kVertices + v) + c] = r[c];
      }
    }
  p.normal = rotate({0.0, 0.0, 1.0}, kTiltAxis, kTilt);
  const auto mats = materials(kind);
  auto point = [&](int v) {
    const auto i = static_cast<std::size_t>(v);
    return Vec{p.rest[3 * i], p.rest[3 * i + 1], p.rest[3 * i + 2]};
  };
  auto addJoint = [&](int a, int b, int c) {
    p.joints.append();
    const std::size_t j = p.joints.count() - 1;
    const int ids[3] = {a, b, c};
    for (std::size_t q = 0; q < 3; ++q) {
      p.joints.nodes[6 * j + q] = ids[q];
      p.joints.nodes[6 * j + 3 + q] = ids[q] + static_cast<int>(Patch::kVertices);
    }
    p.joints.area0[j] = 0.5 * kSpacing * kSpacing;
    // Its frame (the kernel's: e1 along its first edge) and the traction in it.
    const Vec e1 = unit(add(point(b), point(a), -1.0));
    const Vec n = unit(cross(add(point(b), point(a), -1.0), add(point(c), point(a), -1.0)));
    const Vec e2 = cross(n, e1);
    if (j == 0) {
      p.e1 = e1;
      p.e2 = e2;
    }
    ActivatedJoint act = activateJoint3(t_n + dot(shear, n), dot(shear, e1), dot(shear, e2),
                                        kStiffness, mats[0].extrinsic);
    act.start_energy = 0.5 * act.strength * act.strength / act.stiffness * p.joints.area0[j];
    p.joints.activation[j] = act;
    // The ledger books the activation state's energy as put in (the fracture phase).
    p.joints.input[j] = extrinsicStoredEnergy3(0.0, 0.0, 0.0, 0.0, act, kind) * p.joints.area0[j];
  };
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const int v = 3 * j + i;
      addJoint(v, v + 1, v + 4);
      addJoint(v, v + 4, v + 3);
    }
  p.area = 4.0 * kSpacing * kSpacing;
  p.incidence = buildNodeIncidence(2 * Patch::kVertices, p.joints.nodes, 6);
  return p;
}

// The patch's ledger, summed over its joints.
struct Ledger {
  double work_in = 0, input = 0, stored = 0, dissipated = 0, friction = 0;
  std::size_t broken = 0, released = 0;
  double created() const { return stored + dissipated + friction - work_in - input; }
};
Ledger ledger(const TetJointState& s) {
  Ledger l;
  for (std::size_t j = 0; j < s.count(); ++j) {
    l.work_in += s.work_in[j];
    l.input += s.input[j];
    l.stored += s.stored[j];
    l.dissipated += s.dissipated[j];
    l.friction += s.friction[j];
    l.broken += s.broken[j] != 0;
    l.released += s.broken[j] == 2;
  }
  return l;
}

// Moves B's nodes (all of them together: a rigid translation of B against A) from
// `from` to `to` in n steps, the kernel booking the work of the joints' forces by the trapezoid.
// Also checks the gather: B's nodal forces summed through the incidence against the resultant.
struct Driver {
  Patch& patch;
  TetJointForceParams params;
  std::vector<JointMaterial> mats;
  std::vector<double> x, x_prev;
  Vec b_offset{};
  bool started = false;

  Driver(Patch& p, SofteningKind kind, double friction) : patch(p), mats(materials(kind)) {
    params.materials = mats;
    params.friction = friction;
    x = patch.rest;
    x_prev = x;
  }
  void place(const Vec& u) {
    for (std::size_t v = 0; v < Patch::kVertices; ++v)
      for (std::size_t c = 0; c < 3; ++c)
        x[3 * (Patch::kVertices + v) + c] = patch.rest[3 * (Patch::kVertices + v) + c] + u[c];
  }
  void start() {
    place(b_offset);
    params.x_prev = {};
    computeTetJointForces(params, x, patch.joints);
    started = true;
  }
  void moveTo(const Vec& to, int n) {
    if (!started) start();
    const Vec from = b_offset;
    for (int i = 1; i <= n; ++i) {
      x_prev = x;
      const double t = static_cast<double>(i) / n;
      place(add(from, add(to, from, -1.0), t));
      params.x_prev = x_prev;
      computeTetJointForces(params, x, patch.joints);
    }
    b_offset = to;
  }
  // The joints' force on B's nodes, gathered through the incidence.
  Vec forceOnB() const {
    std::vector<double> f(x.size(), 0.0);
    addTetJointForces(patch.incidence, patch.joints.nodal_force, f);
    Vec sum{};
    for (std::size_t v = Patch::kVertices; v < 2 * Patch::kVertices; ++v)
      for (std::size_t c = 0; c < 3; ++c) sum[c] += f[3 * v + c];
    return sum;
  }
};

struct ModeCase {
  const char* name;
  double t_n;
  // The shear traction at activation and the direction of B's motion, in joint 0's frame
  // (normal, e1, e2 components).
  double shear_e1, shear_e2;
  double pull_n, pull_e1, pull_e2;
};

// The activation traction's mixity fixes G; B is pulled along the traction's direction in the
// (o, s_1, s_2) space, and beyond the break.
TEST(TetJointsV8, EnergyPerAreaIsGInEveryMode) {
  const double c40 = std::cos(40.0 * kPi / 180.0), s40 = std::sin(40.0 * kPi / 180.0);
  const double c30 = std::cos(30.0 * kPi / 180.0), s30 = std::sin(30.0 * kPi / 180.0);
  const double r = std::sqrt(0.5);
  const ModeCase cases[] = {
      {"mode I", kTensile, 0.0, 0.0, 1.0, 0.0, 0.0},
      {"mode II along e1", 0.0, kCohesion, 0.0, 0.0, 1.0, 0.0},
      {"mode II along a diagonal", 0.0, r * kCohesion, -r * kCohesion, 0.0, r, -r},
      {"mixed", kTensile * c40, kCohesion * s40 * c30, kCohesion * s40 * s30, c40, s40 * c30,
       s40 * s30},
  };
  const SofteningKind kinds[] = {SofteningKind::Munjiza, SofteningKind::Linear,
                                 SofteningKind::Exponential};
  double worst = 0.0;
  for (SofteningKind kind : kinds) {
    for (const ModeCase& mc : cases) {
      const std::string what =
          std::string(mc.name) + " softening " + std::to_string(static_cast<int>(kind));
      // Frame of joint 0 before the activation: the patch's normal and joint 0's tangents.
      Patch probe = patch(0.0, {0.0, 0.0, 0.0}, kind);
      const Vec shear = add(add({0.0, 0.0, 0.0}, probe.e1, mc.shear_e1), probe.e2, mc.shear_e2);
      Patch p = patch(mc.t_n, shear, kind);
      const double ts2 = mc.shear_e1 * mc.shear_e1 + mc.shear_e2 * mc.shear_e2;
      const double mixity = ts2 / (mc.t_n * mc.t_n + ts2);
      const double g = (1.0 - mixity) * kGI + mixity * kGII;
      const ActivatedJoint& a = p.joints.activation[0];
      ASSERT_NEAR(a.fracture_energy, g, 1e-12 * g) << what;
      const Vec pull = unit(
          add(add(add({0.0, 0.0, 0.0}, p.normal, mc.pull_n), p.e1, mc.pull_e1), p.e2, mc.pull_e2));
      Driver drive(p, kind, 0.5);
      drive.start();
      // At activation B is pulled back with exactly the traction the continuum carried.
      const Vec traction = add(add({0.0, 0.0, 0.0}, p.normal, mc.t_n), shear);
      const Vec resultant = drive.forceOnB();
      for (std::size_t c = 0; c < 3; ++c)
        EXPECT_NEAR(resultant[c], -p.area * traction[c], 1e-12 * p.area * a.strength) << what;
      // Slowly past the break (delta_c along the pull), 20000 steps over the softening.
      const double length = 1.2 * a.critical_opening;
      drive.moveTo(add({0.0, 0.0, 0.0}, pull, length), 24000);
      const Ledger l = ledger(p.joints);
      EXPECT_EQ(l.broken, p.joints.count()) << what;
      // The energy the motion put in, less what the joints still hold and their friction, per
      // unit area; and what they booked as dissipated.
      const double by_work = (l.work_in + l.input - l.stored - l.friction) / p.area;
      const double booked = l.dissipated / p.area;
      const double work_error = std::abs(by_work / g - 1.0);
      const double booked_error = std::abs(booked / g - 1.0);
      EXPECT_LT(work_error, 0.005) << what;
      EXPECT_LT(booked_error, 0.005) << what;
      EXPECT_LT(l.stored, 1e-9 * g * p.area) << what;  // apart: nothing left
      worst = std::max({worst, work_error, booked_error});
      if (kind == SofteningKind::Munjiza) {
        std::string key = mc.name;
        std::replace(key.begin(), key.end(), ' ', '_');
        RecordProperty(key + "_G_error_by_work", sci(work_error));
        RecordProperty(key + "_G_error_booked", sci(booked_error));
      }
    }
  }
  RecordProperty("worst_G_error", sci(worst));
  fdem::testing::recordFigure("tet_joints.v8_worst_G_error", worst, "fraction of G");
}

// Mixed activation, broken by a mixed pull, closed to contact and pressed, slid along a diagonal
// and back along e1 under friction (stick, then slip), reopened, closed and pressed again at
// another place, slid again: the joints' ledger closes to round-off (B's motion is a translation,
// so each piece of the energy is quadratic in the step and the trapezoid is exact for it, save the
// softening, whose error is second order in its 24000 steps).
TEST(TetJointsV8, EnergyIdentityOverAnOpenCloseSlideCycle) {
  const SofteningKind kind = SofteningKind::Munjiza;
  Patch probe = patch(0.0, {0.0, 0.0, 0.0}, kind);
  const double c40 = std::cos(40.0 * kPi / 180.0), s40 = std::sin(40.0 * kPi / 180.0);
  const Vec shear = add({0.0, 0.0, 0.0}, probe.e1, kCohesion * s40);
  Patch p = patch(kTensile * c40, shear, kind);
  const ActivatedJoint a = p.joints.activation[0];
  const double g_area = a.fracture_energy * p.area;
  const Vec n = p.normal;
  const Vec diagonal = unit(add(p.e1, p.e2));
  Driver drive(p, kind, 0.5);
  const Vec pull = unit(add(add({0.0, 0.0, 0.0}, n, c40), p.e1, s40));
  std::vector<double> errors;
  auto check = [&](const char* stage) {
    const Ledger l = ledger(p.joints);
    const double error = std::abs(l.created()) / g_area;
    errors.push_back(error);
    EXPECT_LT(error, 1e-9) << stage;
    RecordProperty(std::string("identity_error_") + stage, sci(error));
    return l;
  };
  // Open and break.
  Vec u = add({0.0, 0.0, 0.0}, pull, 1.2 * a.critical_opening);
  drive.moveTo(u, 24000);
  Ledger l = check("broken");
  ASSERT_EQ(l.broken, p.joints.count());
  // Close to touching (o^ = o + o_0 = 0: the raw opening at -o_0), then press by 20 nm.
  const double press = 2e-8;
  u = add(u, n, -(dot(u, n) + a.opening_offset));
  drive.moveTo(u, 1000);
  check("closed");
  u = add(u, n, -press);
  drive.moveTo(u, 1000);
  l = check("pressed");
  const double pressed_stored = l.stored;
  EXPECT_NEAR(pressed_stored, 0.5 * kStiffness * press * press * p.area, 1e-6 * pressed_stored);
  // Slide 20 um along the diagonal (stick, then slip), 8 um back along e1.
  u = add(u, diagonal, 2e-5);
  drive.moveTo(u, 4000);
  l = check("slid");
  EXPECT_GT(l.friction, 0.0);
  u = add(u, p.e1, -8e-6);
  drive.moveTo(u, 2000);
  check("slid_back");
  // Reopen by 0.1 um, move over by 3 um while apart, close and press again, slide along e2.
  // Each contact opens or closes at a step's end: a step across o^ = 0, where the compression's
  // energy has its kink, is the one the trapezoid is not exact for (its error k dx^2 A / 8: with
  // this cycle's steps 4e-7 G A, measured when the reopening below was one segment).
  u = add(u, n, press);
  drive.moveTo(u, 100);
  u = add(u, n, 1e-7);
  drive.moveTo(u, 400);
  l = check("reopened");
  EXPECT_EQ(l.stored, 0.0);
  u = add(u, p.e2, 3e-6);
  drive.moveTo(u, 500);
  u = add(u, n, -(dot(u, n) + a.opening_offset));
  drive.moveTo(u, 500);
  u = add(u, n, -press);
  drive.moveTo(u, 500);
  u = add(u, p.e2, 1e-5);
  drive.moveTo(u, 2000);
  l = check("pressed_and_slid_again");
  EXPECT_EQ(l.released, 0u);
  const double worst = *std::max_element(errors.begin(), errors.end());
  RecordProperty("energy_identity_error_over_GA", sci(worst));
  RecordProperty("friction_over_GA", sci(l.friction / g_area));
  fdem::testing::recordFigure("tet_joints.energy_identity_error", worst, "fraction of G A");
}

// A broken joint patch pressed by p shut and slid by s: friction dissipates mu k p A s, less the
// stick spring's elastic share (its cap over the stick slope, 4 mu p here), within 1 %.
TEST(TetJointsV8, FrictionOfPressedBrokenFacesIsMuSigmaAS) {
  const SofteningKind kind = SofteningKind::Linear;
  const Patch probe = patch(0.0, {0.0, 0.0, 0.0}, kind);
  Patch p = patch(kTensile, {0.0, 0.0, 0.0}, kind);
  const ActivatedJoint a = p.joints.activation[0];
  const double mu = 0.5;
  Driver drive(p, kind, mu);
  const Vec n = p.normal;
  Vec u = add({0.0, 0.0, 0.0}, n, 1.2 * a.critical_opening);
  drive.moveTo(u, 4000);
  ASSERT_EQ(ledger(p.joints).broken, p.joints.count());
  const double press = 1e-8, slide = 3e-5;
  u = add(u, n, -(dot(u, n) + a.opening_offset) - press);
  drive.moveTo(u, 1000);
  const double before = ledger(p.joints).friction;
  const Vec direction = unit(add(add({0.0, 0.0, 0.0}, probe.e1, 0.6), probe.e2, -0.8));
  u = add(u, direction, slide);
  drive.moveTo(u, 6000);
  const Ledger l = ledger(p.joints);
  EXPECT_EQ(l.released, 0u);
  const double sigma = kStiffness * press;
  const double expected = mu * sigma * p.area * slide;
  const double measured = l.friction - before;
  const double error = std::abs(measured / expected - 1.0);
  RecordProperty("friction_error", sci(error));
  EXPECT_LT(error, 0.01);
  // The resultant on B resists the slide with mu |sigma| A along it.
  const Vec f = drive.forceOnB();
  EXPECT_NEAR(dot(f, direction), -mu * sigma * p.area, 1e-9 * mu * sigma * p.area);
  EXPECT_NEAR(dot(f, n), sigma * p.area, 1e-9 * sigma * p.area);
}

// A pressed, sticking patch turned rigidly (A and B together) by 0.5 rad: the joints' energy is
// unchanged by a rigid motion and their forces are its gradient, so their work over the turn is
// nil to the trapezoid's third order, nothing slips, and the stored energy stays.
TEST(TetJointsV8, RigidTurnOfPressedFacesDoesNoWork) {
  const SofteningKind kind = SofteningKind::Munjiza;
  const Patch probe = patch(0.0, {0.0, 0.0, 0.0}, kind);
  Patch p = patch(kTensile, add({0.0, 0.0, 0.0}, probe.e1, 0.5 * kCohesion), kind);
  const ActivatedJoint a = p.joints.activation[0];
  Driver drive(p, kind, 0.5);
  const Vec n = p.normal;
  Vec u = add(add({0.0, 0.0, 0.0}, n, 1.2 * a.critical_opening), probe.e1, 0.5e-6);
  drive.moveTo(u, 4000);
  u = add(u, n, -(dot(u, n) + a.opening_offset) - 2e-8);
  drive.moveTo(u, 1000);
  u = add(u, probe.e2, 2e-8);  // the stick springs pull
  drive.moveTo(u, 100);
  const Ledger start = ledger(p.joints);
  ASSERT_GT(start.stored, 0.0);
  // Turn every node about an axis through the patch, in 2000 steps.
  const std::vector<double> held = drive.x;
  const Vec axis = {0.7, 0.2, -0.5};
  const Vec centre = {1e-4, 1e-4, 0.0};
  constexpr int kSteps = 2000;
  constexpr double kTurn = 0.5;
  for (int i = 1; i <= kSteps; ++i) {
    drive.x_prev = drive.x;
    for (std::size_t v = 0; v < 2 * Patch::kVertices; ++v) {
      const Vec r = {held[3 * v] - centre[0], held[3 * v + 1] - centre[1],
                     held[3 * v + 2] - centre[2]};
      const Vec turned = rotate(r, axis, kTurn * i / kSteps);
      for (std::size_t c = 0; c < 3; ++c) drive.x[3 * v + c] = turned[c] + centre[c];
    }
    drive.params.x_prev = drive.x_prev;
    computeTetJointForces(drive.params, drive.x, p.joints);
  }
  const Ledger end = ledger(p.joints);
  const double work = end.work_in - start.work_in;
  RecordProperty("work_over_stored", sci(work / start.stored));
  RecordProperty("stored_change_over_stored", sci((end.stored - start.stored) / start.stored));
  EXPECT_LT(std::abs(work), 1e-6 * start.stored);
  EXPECT_NEAR(end.stored, start.stored, 1e-9 * start.stored);
  EXPECT_EQ(end.friction, start.friction);  // stuck: no slip
  EXPECT_LT(std::abs(end.created() - start.created()), 1e-6 * start.stored);
}

}  // namespace
