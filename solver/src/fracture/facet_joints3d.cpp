// The 6-node facet joints between tetrahedra (docs/theory.md "3D facet joints"): separation from
// the mid-surface frame, the extrinsic law at 3 points of the facet, the broken faces' contact,
// and nodal forces that are the exact gradient of the joints' energy, frame included.
#include "fdem/solver/fracture/facet_joints3d.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace fdem::solver {

void TetJointState::reserve(std::size_t n) {
  nodes.reserve(kNodes * n);
  elements.reserve(2 * n);
  for (auto* v : {&facet, &material}) v->reserve(n);
  for (auto* v :
       {&area0, &strength, &stored, &dissipated, &friction, &work_in, &input, &break_time})
    v->reserve(n);
  activation.reserve(n);
  damage.reserve(kPoints * n);
  last_separation.reserve(3 * kPoints * n);
  stick.reserve(2 * kPoints * n);
  nodal_force.reserve(3 * kNodes * n);
  broken.reserve(n);
  mode.reserve(n);
}

void TetJointState::append() {
  // An eighth to spare, not the vectors' own doubling (resizeGrowing, state.hpp).
  if (count() == area0.capacity()) reserve(count() + count() / 8 + 64);
  nodes.resize(nodes.size() + kNodes, 0);
  elements.resize(elements.size() + 2, 0);
  facet.push_back(-1);
  material.push_back(0);
  area0.push_back(0.0);
  strength.push_back(1.0);
  activation.emplace_back();
  damage.resize(damage.size() + kPoints, 0.0);
  last_separation.resize(last_separation.size() + 3 * kPoints, 0.0);
  stick.resize(stick.size() + 2 * kPoints, 0.0);
  stored.push_back(0.0);
  dissipated.push_back(0.0);
  friction.push_back(0.0);
  work_in.push_back(0.0);
  input.push_back(0.0);
  nodal_force.resize(nodal_force.size() + 3 * kNodes, 0.0);
  broken.push_back(0);
  mode.push_back(static_cast<std::uint8_t>(JointMode::None));
  break_time.push_back(-1.0);
}

namespace {

constexpr int kNodes = TetJointState::kNodes;
constexpr int kPoints = TetJointState::kPoints;

// The 3-point rule on the triangle, exact for quadratics: the interior points with barycentric
// coordinates (2/3, 1/6, 1/6) and their permutations (point g nearest vertex g), weight A / 3.
constexpr double kNear = 2.0 / 3.0;
constexpr double kFar = 1.0 / 6.0;
inline double shape(int vertex, int point) {
  return vertex == point ? kNear : kFar;
}

// cos 45 degrees: faces turned further against each other no longer face each other.
constexpr double kFacingCosine = 0.7071067811865476;

using Vec = std::array<double, 3>;

inline Vec sub(const double* a, const double* b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
inline double dot(const Vec& a, const Vec& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline Vec cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const Vec& a) {
  return std::sqrt(dot(a, a));
}

// A joint's frame on the mid-surface m_i = (x_i + x_(3+i)) / 2 of its faces: the normal n (right
// hand of m0, m1, m2: from A into B), e1 along m1 - m0, e2 = n x e1, the area A, the in-plane
// gradients of the linear shape functions, and the separations d_i = x_(3+i) - x_i at the vertices.
struct TetFrame {
  Vec n{}, e1{}, e2{};
  double area = 0.0;
  double edge = 0.0;  // |m1 - m0|
  Vec grad[3]{};      // grad N_k in the plane, 1/m
  Vec d[3]{};         // m
  bool degenerate = false;

  Vec separation(int g) const {  // delta at point g
    Vec s{};
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) s[c] += shape(k, g) * d[k][c];
    return s;
  }
};

TetFrame tetFrame(const double* x, const std::int32_t* nd, double area0) {
  TetFrame f;
  double m[3][3];
  for (int k = 0; k < 3; ++k) {
    const double* a = &x[3 * nd[k]];
    const double* b = &x[3 * nd[3 + k]];
    for (int c = 0; c < 3; ++c) {
      m[k][c] = 0.5 * (a[c] + b[c]);
      f.d[k][c] = b[c] - a[c];
    }
  }
  const Vec a = sub(m[1], m[0]);
  const Vec b = sub(m[2], m[0]);
  const Vec c = cross(a, b);
  const double twice_area = norm(c);
  f.edge = norm(a);
  // A frame squeezed to a line or a point has no normal: the joint is then released or broken
  // (frameShrunk) before any force is taken from it; the fallback only keeps the numbers finite.
  f.degenerate = !(twice_area > 1e-12 * area0) || !(f.edge * f.edge > 1e-12 * area0);
  if (f.degenerate) {
    f.n = {0.0, 0.0, 1.0};
    f.e1 = {1.0, 0.0, 0.0};
    f.e2 = {0.0, 1.0, 0.0};
    f.area = area0;
    f.edge = std::sqrt(area0);
    return f;
  }
  f.area = 0.5 * twice_area;
  for (int k = 0; k < 3; ++k) f.n[k] = c[k] / twice_area;
  for (int k = 0; k < 3; ++k) f.e1[k] = a[k] / f.edge;
  f.e2 = cross(f.n, f.e1);
  // grad N_k = n x (m_(k+2) - m_(k+1)) / (2 A): perpendicular to the opposite edge, towards k.
  for (int k = 0; k < 3; ++k) {
    const Vec opposite = sub(m[(k + 2) % 3], m[(k + 1) % 3]);
    const Vec g = cross(f.n, opposite);
    for (int q = 0; q < 3; ++q) f.grad[k][q] = g[q] / twice_area;
  }
  return f;
}

// The side of the equilateral triangle of area A0: the joint length h of the release rules.
inline double jointLength(double area0) {
  return std::sqrt(4.0 * area0 / std::sqrt(3.0));
}

// Whether a joint's faces turned 45 degrees against each other (their normals), or its frame
// shrank under a quarter of the facet's area (half of it linearly, the 2D rule's h < h0 / 2): the
// frame, and with it the openings and the forces, then stop meaning anything (docs/theory.md).
bool facesTurned(const double* x, const std::int32_t* nd, const TetFrame& fr, double area0) {
  const Vec na = cross(sub(&x[3 * nd[1]], &x[3 * nd[0]]), sub(&x[3 * nd[2]], &x[3 * nd[0]]));
  const Vec nb = cross(sub(&x[3 * nd[4]], &x[3 * nd[3]]), sub(&x[3 * nd[5]], &x[3 * nd[3]]));
  const double facing = dot(na, nb);
  return fr.degenerate || !(facing >= kFacingCosine * norm(na) * norm(nb)) ||
         fr.area < 0.25 * area0;
}

// Accumulates a joint's nodal forces as f = -dW/dx of W = sum_g (A/3) psi_g(o_g, s_g), with
// o_g = delta_g . n, s_g = (delta_g . e1, delta_g . e2). dW has three parts:
//  - the tractions T_g = sigma n + tau_1 e1 + tau_2 e2 through d delta_g (on B; A the opposite);
//  - the frame's turn: an orthonormal frame varies by a rotation omega (de = omega x e), so the
//    frame terms of all points add up to omega . M with M = sum_g w_g T_g x delta_g, and omega's
//    components follow from the mid-surface: omega.n = (dm1 - dm0).e2 / |m1 - m0|, and through
//    dn = -sum_k (dm_k . n) grad N_k, omega.e1 = -dn.e2, omega.e2 = dn.e1;
//  - the area: dA = sum_k A grad N_k . dm_k, and dW/dA = W / A (a line tension W grad N_k).
// Each mid-surface node m_k = (x_k + x_(3+k)) / 2 hands half of its gradient to each face.
struct ForceSum {
  double f[3 * kNodes] = {};
  Vec torque{};         // M
  double energy = 0.0;  // W, J
};

void addPoint(ForceSum& s, const TetFrame& fr, int g, const Vec& delta, double sigma, double tau_1,
              double tau_2, double psi, double weight) {
  Vec t;
  for (int c = 0; c < 3; ++c) t[c] = sigma * fr.n[c] + tau_1 * fr.e1[c] + tau_2 * fr.e2[c];
  for (int k = 0; k < 3; ++k) {
    const double share = weight * shape(k, g);
    for (int c = 0; c < 3; ++c) {
      s.f[3 * k + c] += share * t[c];
      s.f[3 * (3 + k) + c] -= share * t[c];
    }
  }
  const Vec turn = cross(t, delta);
  for (int c = 0; c < 3; ++c) s.torque[c] += weight * turn[c];
  s.energy += weight * psi;
}

void addFrameForces(ForceSum& s, const TetFrame& fr, double* f) {
  const double m1 = dot(s.torque, fr.e1), m2 = dot(s.torque, fr.e2), mn = dot(s.torque, fr.n);
  for (int k = 0; k < 3; ++k) {
    const double tilt = m1 * dot(fr.grad[k], fr.e2) - m2 * dot(fr.grad[k], fr.e1);
    const double spin = k == 1 ? mn / fr.edge : k == 0 ? -mn / fr.edge : 0.0;
    for (int c = 0; c < 3; ++c) {
      const double gradient = s.energy * fr.grad[k][c] + tilt * fr.n[c] + spin * fr.e2[c];
      s.f[3 * k + c] -= 0.5 * gradient;
      s.f[3 * (3 + k) + c] -= 0.5 * gradient;
    }
  }
  std::copy(std::begin(s.f), std::end(s.f), f);
}

struct JointResult {
  double stored = 0.0;
  bool broke = false;
  bool released = false;
};

struct SlipFriction {
  double tau[2] = {0.0, 0.0};     // Pa
  double anchor[2] = {0.0, 0.0};  // m, the new stick point
  double dissipated = 0.0;        // J/m^2 in this call
  double energy = 0.0;            // J/m^2 in the stick spring
};

// Coulomb friction with a stick penalty in the facet's plane (jointFriction with the sliding a
// vector): the stick spring ks (s - anchor), capped at mu |sigma|; when it slips, the stick point
// follows along the spring's direction. What it dissipates is the slip times the mean of the
// stresses before and after, which with the trapezoid of the nodal work makes the ledger exact.
SlipFriction slipFriction(double sigma, const double sliding[2], const double previous[2],
                          const double anchor[2], double mu, double stiffness) {
  SlipFriction r;
  const double before[2] = {stiffness * (previous[0] - anchor[0]),
                            stiffness * (previous[1] - anchor[1])};
  if (!(sigma < 0.0) || mu <= 0.0) {
    r.anchor[0] = sliding[0];  // open or frictionless: they stick wherever they close again
    r.anchor[1] = sliding[1];
  } else {
    const double cap = mu * -sigma;
    r.anchor[0] = anchor[0];
    r.anchor[1] = anchor[1];
    r.tau[0] = stiffness * (sliding[0] - anchor[0]);
    r.tau[1] = stiffness * (sliding[1] - anchor[1]);
    const double magnitude = std::hypot(r.tau[0], r.tau[1]);
    if (magnitude > cap) {
      const double scale = cap / magnitude;
      for (int c = 0; c < 2; ++c) {
        r.tau[c] *= scale;
        r.anchor[c] = sliding[c] - r.tau[c] / stiffness;
      }
    }
    r.energy = 0.5 * (r.tau[0] * r.tau[0] + r.tau[1] * r.tau[1]) / stiffness;
  }
  r.dissipated = 0.5 * ((before[0] + r.tau[0]) * (r.anchor[0] - anchor[0]) +
                        (before[1] + r.tau[1]) * (r.anchor[1] - anchor[1]));
  return r;
}

// A broken joint: its faces' contact, compression k min(o^, 0) at the activation slope and
// friction. Returns the stored energy; releases the joint (state 2) once its faces parted by a
// joint length h, slid by half of one (by a whole one while a vertex is pressed, as in 2D: the
// on-demand slope is soft, and a pair handed over deep in each other would be pushed out by
// general contact with energy nothing stored), or turned (facesTurned); what it still stored is
// then booked as friction.
double brokenFaceForces(const TetJointForceParams& p, const double* x, TetJointState& s,
                        std::size_t j, double* f, bool& released) {
  const ActivatedJoint& a = s.activation[j];
  const std::int32_t* nd = &s.nodes[kNodes * j];
  const TetFrame fr = tetFrame(x, nd, s.area0[j]);
  const double h = jointLength(s.area0[j]);
  double least_opening = 0.0;
  Vec mean_slide{};
  for (int k = 0; k < 3; ++k) {
    const double o = dot(fr.d[k], fr.n) + a.opening_offset;
    least_opening = k == 0 ? o : std::min(least_opening, o);
    for (int c = 0; c < 3; ++c) mean_slide[c] += fr.d[k][c] / 3.0;
  }
  const double normal_part = dot(mean_slide, fr.n);
  const double slide =
      std::sqrt(std::max(dot(mean_slide, mean_slide) - normal_part * normal_part, 0.0));
  const bool pressed = least_opening < 0.0;
  const bool slid_off = slide > (pressed ? h : 0.5 * h);
  if (least_opening > h || slid_off || facesTurned(x, nd, fr, s.area0[j])) {
    s.friction[j] += s.stored[j];
    s.broken[j] = 2;
    released = true;
    std::fill(f, f + 3 * kNodes, 0.0);
    return 0.0;
  }
  const double weight = fr.area / kPoints;
  ForceSum sum;
  for (int g = 0; g < kPoints; ++g) {
    const std::size_t point = kPoints * j + static_cast<std::size_t>(g);
    const Vec delta = fr.separation(g);
    const double o = dot(delta, fr.n);
    const double sliding[2] = {dot(delta, fr.e1), dot(delta, fr.e2)};
    const double shifted = o + a.opening_offset;
    double* last = &s.last_separation[3 * point];
    double* anchor = &s.stick[2 * point];
    const double sigma = shifted < 0.0 ? a.stiffness * shifted : 0.0;
    const SlipFriction fric = slipFriction(sigma, sliding, last + 1, anchor, p.friction,
                                           kFrictionStickShare * a.stiffness);
    anchor[0] = fric.anchor[0];
    anchor[1] = fric.anchor[1];
    last[0] = o;
    last[1] = sliding[0];
    last[2] = sliding[1];
    s.friction[j] += fric.dissipated * weight;
    if (shifted >= 0.0) continue;  // apart
    const double energy = 0.5 * sigma * shifted + fric.energy;
    // The frame's turn moves the raw separation delta (the shift is a constant of the joint), as
    // in 2D (docs/theory.md "On-demand fracture").
    addPoint(sum, fr, g, delta, sigma, fric.tau[0], fric.tau[1], energy, weight);
  }
  addFrameForces(sum, fr, f);
  return sum.energy;
}

// A joint whose points all broke in this pass: from now on its faces' contact carries it.
JointResult breakJoint(const TetJointForceParams& p, const double* x, TetJointState& s,
                       std::size_t j, double* f) {
  s.broken[j] = 1;
  bool released = false;
  // What the intact joint stored is accounted for by its dissipation: a release in this pass must
  // not book it again.
  s.stored[j] = 0.0;
  s.stored[j] = brokenFaceForces(p, x, s, j, f, released);
  return {s.stored[j], true, released};
}

JointResult intactJointForces(const TetJointForceParams& p, const double* x, TetJointState& s,
                              std::size_t j, SofteningKind softening, double* f) {
  const ActivatedJoint& a = s.activation[j];
  const std::int32_t* nd = &s.nodes[kNodes * j];
  const TetFrame fr = tetFrame(x, nd, s.area0[j]);
  if (facesTurned(x, nd, fr, s.area0[j])) {
    // A hinge the law alone would never break (docs/theory.md, "On-demand fracture"): it breaks
    // here, dissipating what it stored; the rest of G was never put in.
    s.dissipated[j] += s.stored[j] - a.start_energy;
    for (int g = 0; g < kPoints; ++g) s.damage[kPoints * j + static_cast<std::size_t>(g)] = 1.0;
    return breakJoint(p, x, s, j, f);
  }
  const double weight = fr.area / kPoints;
  bool all_broken = true;
  ForceSum sum;
  for (int g = 0; g < kPoints; ++g) {
    const std::size_t point = kPoints * j + static_cast<std::size_t>(g);
    const Vec delta = fr.separation(g);
    const double o = dot(delta, fr.n);
    const double s1 = dot(delta, fr.e1), s2 = dot(delta, fr.e2);
    double& damage = s.damage[point];
    const JointPointResult3 r = extrinsicStress3(o, s1, s2, damage, a, softening);
    if (r.damage > damage) {
      // Damage grows on the envelope only: the energy it releases is exact (theory.md).
      s.dissipated[j] += (extrinsicDissipatedEnergy(r.damage, a, softening) -
                          extrinsicDissipatedEnergy(damage, a, softening)) *
                         weight;
      s.mode[j] = static_cast<std::uint8_t>(r.mode);
      damage = r.damage;
    }
    all_broken = all_broken && r.broken;
    double* last = &s.last_separation[3 * point];
    last[0] = o;
    last[1] = s1;
    last[2] = s2;
    addPoint(sum, fr, g, delta, r.sigma, r.tau_1, r.tau_2, r.energy, weight);
  }
  if (all_broken) {
    // The ledger booked the activation state's energy as put in and takes it back now: what the
    // dissipation keeps is G over the facet. The faces stick where they are.
    s.dissipated[j] -= a.start_energy;
    for (int g = 0; g < kPoints; ++g) {
      const std::size_t point = kPoints * j + static_cast<std::size_t>(g);
      s.stick[2 * point] = s.last_separation[3 * point + 1];
      s.stick[2 * point + 1] = s.last_separation[3 * point + 2];
    }
    return breakJoint(p, x, s, j, f);
  }
  addFrameForces(sum, fr, f);
  s.stored[j] = sum.energy;
  return {sum.energy, false, false};
}

JointResult tetJointForces(const TetJointForceParams& p, const double* x, TetJointState& s,
                           std::size_t j) {
  double* f = &s.nodal_force[3 * kNodes * j];
  if (s.broken[j] == 2) {
    std::fill(f, f + 3 * kNodes, 0.0);
    s.stored[j] = 0.0;
    return {};
  }
  if (s.broken[j]) {
    bool released = false;
    s.stored[j] = brokenFaceForces(p, x, s, j, f, released);
    return {s.stored[j], false, released};
  }
  const JointMaterial& jm = p.materials[static_cast<std::size_t>(s.material[j])];
  return intactJointForces(p, x, s, j, jm.extrinsic.softening, f);
}

}  // namespace

JointForceReport computeTetJointForces(const TetJointForceParams& p, std::span<const double> x,
                                       TetJointState& joints, PhaseTimers* timers) {
  ScopedPhase phase(timers, "tet_joint_forces");
  JointForceReport report;
  const std::size_t n = joints.count();
  if (n == 0) return report;
  struct Part {
    double stored = 0.0, dissipated = 0.0, friction = 0.0, work = 0.0, start_energy = 0.0;
    std::size_t broke = 0, released = 0;
  };
  const bool book_work = !p.x_prev.empty();
  const double* x_prev = p.x_prev.data();
  // The power of a joint's forces on the step's displacement of its 6 nodes.
  auto power = [&](std::size_t j) {
    const std::int32_t* nd = &joints.nodes[kNodes * j];
    const double* f = &joints.nodal_force[3 * kNodes * j];
    double sum = 0.0;
    for (int k = 0; k < kNodes; ++k) {
      const auto i = 3 * static_cast<std::size_t>(nd[k]);
      for (int c = 0; c < 3; ++c) sum += f[3 * k + c] * (x[i + c] - x_prev[i + c]);
    }
    return sum;
  };
  std::array<Part, kFixedBlocks> part{};
  forEachBlock(n, [&](std::size_t b, std::ptrdiff_t lo, std::ptrdiff_t hi) {
    Part sum;
    for (std::ptrdiff_t k = lo; k < hi; ++k) {
      const auto j = static_cast<std::size_t>(k);
      double work = book_work ? power(j) : 0.0;  // the old forces: the trapezoid's first half
      const JointResult r = tetJointForces(p, x.data(), joints, j);
      if (book_work) {
        work += power(j);
        sum.work += work;
        joints.work_in[j] -= 0.5 * work;
      }
      sum.stored += r.stored;
      sum.dissipated += joints.dissipated[j];
      sum.friction += joints.friction[j];
      if (r.broke) {
        joints.break_time[j] = p.time;
        ++sum.broke;
        sum.start_energy += joints.activation[j].start_energy;
        joints.input[j] -= joints.activation[j].start_energy;
      }
      sum.released += r.released;
    }
    part[b] = sum;
  });
  for (const Part& q : part) {
    report.stored += q.stored;
    report.dissipated += q.dissipated;
    report.friction += q.friction;
    report.work += 0.5 * q.work;
    report.newly_broken += q.broke;
    report.newly_released += q.released;
    report.released_start_energy += q.start_energy;
  }
  return report;
}

void addTetJointForces(const NodeIncidence& joint_incidence,
                       std::span<const double> joint_nodal_force, std::span<double> node_force,
                       PhaseTimers* timers) {
  const std::size_t nodes =
      joint_incidence.offsets.empty() ? 0 : joint_incidence.offsets.size() - 1;
  const std::int32_t* offsets = joint_incidence.offsets.data();
  const std::int32_t* entries = joint_incidence.entries.data();
  const double* force = joint_nodal_force.data();
  double* out = node_force.data();
  parallelFor(timers, "tet_joint_gather", nodes, [&](std::size_t node) {
    if (offsets[node] == offsets[node + 1]) return;
    double gathered[3] = {0.0, 0.0, 0.0};
    for (std::int32_t e = offsets[node]; e < offsets[node + 1]; ++e)
      for (int c = 0; c < 3; ++c)
        gathered[c] += force[3 * static_cast<std::size_t>(entries[e]) + c];
    for (int c = 0; c < 3; ++c) out[3 * node + c] += gathered[c];
  });
}

double tetJointEnergyCreated(const TetJointState& joints, std::size_t j) {
  return joints.stored[j] + joints.dissipated[j] + joints.friction[j] - joints.work_in[j] -
         joints.input[j];
}

double tetJointDamage(const TetJointState& joints, std::size_t j) {
  double d = joints.broken[j] ? 1.0 : 0.0;
  for (int g = 0; g < kPoints; ++g)
    d = std::max(d, joints.damage[kPoints * j + static_cast<std::size_t>(g)]);
  return d;
}

}  // namespace fdem::solver
