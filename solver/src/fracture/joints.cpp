// The joint element loop: opening and sliding of each joint from its 4 nodes, the pointwise law
// at 2 Gauss points, and the forces that pull the faces together (PHYSICS.md section 4).
#include "fdem/solver/fracture/joints.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace fdem::solver {

void JointState::resize(std::size_t n) {
  nodes.resize(4 * n);
  elements.resize(2 * n);
  material.resize(n);
  length0.resize(n);
  strength.assign(n, 1.0);
  damage.assign(kPoints * n, 0.0);
  last_separation.assign(2 * kPoints * n, 0.0);
  stick.assign(kPoints * n, 0.0);
  viscous_force.clear();  // sized by the first pass with rate-dependent materials
  stored.assign(n, 0.0);
  dissipated.assign(n, 0.0);
  friction.assign(n, 0.0);
  work_in.assign(n, 0.0);
  input.assign(n, 0.0);
  nodal_force.assign(8 * n, 0.0);
  broken.assign(n, 0);
  mode.assign(n, static_cast<std::uint8_t>(JointMode::None));
  break_time.assign(n, -1.0);
  facet.clear();
  activation.clear();
}

void JointState::reserve(std::size_t n) {
  nodes.reserve(4 * n);
  elements.reserve(2 * n);
  for (auto* v :
       {&length0, &strength, &stored, &dissipated, &friction, &work_in, &input, &break_time})
    v->reserve(n);
  for (auto* v : {&damage, &stick}) v->reserve(kPoints * n);
  last_separation.reserve(2 * kPoints * n);
  if (!viscous_force.empty()) viscous_force.reserve(kPoints * n);
  nodal_force.reserve(8 * n);
  for (auto* v : {&material, &facet}) v->reserve(n);
  broken.reserve(n);
  mode.reserve(n);
  activation.reserve(n);
}

void JointState::append() {
  // An eighth to spare, not the vectors' own doubling (resizeGrowing, state.hpp).
  if (count() == length0.capacity()) reserve(count() + count() / 8 + 64);
  nodes.resize(nodes.size() + 4, 0);
  elements.resize(elements.size() + 2, 0);
  material.push_back(0);
  length0.push_back(0.0);
  strength.push_back(1.0);
  for (int g = 0; g < kPoints; ++g) {
    damage.push_back(0.0);
    last_separation.push_back(0.0);
    last_separation.push_back(0.0);
    stick.push_back(0.0);
    if (!viscous_force.empty()) viscous_force.push_back(0.0);
  }
  stored.push_back(0.0);
  dissipated.push_back(0.0);
  friction.push_back(0.0);
  work_in.push_back(0.0);
  input.push_back(0.0);
  nodal_force.resize(nodal_force.size() + 8, 0.0);
  broken.push_back(0);
  mode.push_back(static_cast<std::uint8_t>(JointMode::None));
  break_time.push_back(-1.0);
  facet.push_back(-1);
  activation.emplace_back();
}

namespace {

struct JointResult {
  double stored = 0.0;
  bool broke = false;
  bool released = false;
};

// Opening and sliding at a joint's two ends, and its frame.
struct JointFrame {
  double ex, ey, nx, ny, h, inv_h;
  double o0, o1, s0, s1;

  // Position, opening and sliding at Gauss point g (linear between the ends).
  struct Point {
    double xi, opening, sliding;
  };
  Point at(int g) const {
    const double xi = kJointGaussPoint[g];
    return {xi, (1.0 - xi) * o0 + xi * o1, (1.0 - xi) * s0 + xi * s1};
  }
};

JointFrame jointFrame(const double* x, const std::int32_t* nd, double length0) {
  const double* x0 = &x[2 * nd[0]];
  const double* x1 = &x[2 * nd[1]];
  const double* x2 = &x[2 * nd[2]];
  const double* x3 = &x[2 * nd[3]];
  // Direction along the joint from the mid-points of its two ends; n points from A into B (A lies
  // to the left of 0 -> 1).
  const double tx = 0.5 * ((x1[0] + x2[0]) - (x0[0] + x3[0]));
  const double ty = 0.5 * ((x1[1] + x2[1]) - (x0[1] + x3[1]));
  const double length = std::sqrt(tx * tx + ty * ty);  // of order h: no overflow, no underflow
  JointFrame f;
  // A joint squeezed to a point has no direction; the reference length keeps the law defined and
  // the faces' contact takes over.
  const bool degenerate = !(length > 1e-12 * length0);
  const double inv_length = degenerate ? 0.0 : 1.0 / length;
  f.h = degenerate ? length0 : length;
  f.inv_h = degenerate ? 1.0 / length0 : inv_length;
  f.ex = degenerate ? 1.0 : tx * inv_length;
  f.ey = degenerate ? 0.0 : ty * inv_length;
  f.nx = f.ey;
  f.ny = -f.ex;
  const double d0x = x3[0] - x0[0], d0y = x3[1] - x0[1];
  const double d1x = x2[0] - x1[0], d1y = x2[1] - x1[1];
  f.o0 = d0x * f.nx + d0y * f.ny;
  f.o1 = d1x * f.nx + d1y * f.ny;
  f.s0 = d0x * f.ex + d0y * f.ey;
  f.s1 = d1x * f.ex + d1y * f.ey;
  return f;
}

// The forces are the exact gradient of the joint's energy W = sum_g w psi(o_g, s_g), w = h/2
// per point (times the depth), frame included: with t = ((x1+x2) - (x0+x3))/2, h = |t|, e = t/h,
// de = n (n.dt)/h, dn = -e (n.dt)/h, so do_k = dd_k.n - s_k (n.dt)/h, ds_k = dd_k.e +
// o_k (n.dt)/h and dh = e.dt. Besides the tractions on the faces, each point then adds
// G = w/h [psi e + (tau o - sigma s) n] along t: the energy's line tension and the frame's turn.
// Without these terms faces that slide by a fair part of h (broken joints do) feel a
// non-conservative force that pumps energy into their vibration.
struct FrameForce {
  double gx = 0.0, gy = 0.0;  // sum of G over the points
};

// Adds a point's traction (sigma along n, tau along e, on B; the opposite on A) to the 4 nodes by
// the linear shape functions, and its frame term to `frame`.
void addPointForce(double* f, FrameForce& frame, const JointFrame& fr, double xi, double o,
                   double sl, double sigma, double tau, double energy, double weight) {
  const double fx = -(sigma * fr.nx + tau * fr.ex) * weight;
  const double fy = -(sigma * fr.ny + tau * fr.ey) * weight;
  f[0] -= (1.0 - xi) * fx;
  f[1] -= (1.0 - xi) * fy;
  f[2] -= xi * fx;
  f[3] -= xi * fy;
  f[4] += xi * fx;
  f[5] += xi * fy;
  f[6] += (1.0 - xi) * fx;
  f[7] += (1.0 - xi) * fy;
  const double turn = tau * o - sigma * sl;
  frame.gx += weight * fr.inv_h * (energy * fr.ex + turn * fr.nx);
  frame.gy += weight * fr.inv_h * (energy * fr.ey + turn * fr.ny);
}

// f = -dW/dx of the frame terms: dt = (dx1 + dx2 - dx0 - dx3) / 2.
void addFrameForce(double* f, const FrameForce& g) {
  f[0] += 0.5 * g.gx;
  f[1] += 0.5 * g.gy;
  f[2] -= 0.5 * g.gx;
  f[3] -= 0.5 * g.gy;
  f[4] -= 0.5 * g.gx;
  f[5] -= 0.5 * g.gy;
  f[6] += 0.5 * g.gx;
  f[7] += 0.5 * g.gy;
}

// Stored energy at damage D; at D >= 1 the compression the faces keep (their contact carries it
// on), so a joint that breaks while squeezed does not count that energy as dissipated.
double storedAfter(double o, double sl, double damage, const JointConstants& c) {
  if (damage < 1.0) return jointStoredEnergy(o, sl, damage, c);
  return o < 0.0 ? 0.5 * c.penalty_per_length * o * o : 0.0;
}

// cos 45 degrees: joint faces turned further against each other no longer face each other.
constexpr double kFacingCosine = 0.7071067811865476;

// Whether a joint's two faces turned 45 degrees against each other, or its frame (from the
// mid-points of its ends, length h) shrank under half the facet h0: the frame's direction, and
// with it the openings and the forces, then stop meaning anything (docs/theory.md).
bool facesTurned(const double* x, const std::int32_t* nd, double h, double h0) {
  const double ax = x[2 * nd[1]] - x[2 * nd[0]], ay = x[2 * nd[1] + 1] - x[2 * nd[0] + 1];
  const double bx = x[2 * nd[2]] - x[2 * nd[3]], by = x[2 * nd[2] + 1] - x[2 * nd[3] + 1];
  const double facing = ax * bx + ay * by;
  return facing < kFacingCosine * std::sqrt((ax * ax + ay * ay) * (bx * bx + by * by)) ||
         h < 0.5 * h0;
}

// A broken joint: its faces' contact (compression penalty, Coulomb friction with a stick
// penalty). Returns the stored energy; releases the joint (state 2, no forces from then on) when
// its faces have parted by a joint length or slid past each other by half of one, where they no
// longer face each other and general contact takes over; what the joint still stored is then
// booked as friction.
double brokenFaceForces(const JointForceParams& p, const double* x, JointState& s, std::size_t j,
                        double* f, bool& released) {
  const JointMaterial& jm = p.materials[static_cast<std::size_t>(s.material[j])];
  // An on-demand joint's faces meet at its shifted opening, with its own slope: the compression
  // it carries is continuous through the break.
  const double penalty =
      jm.on_demand ? s.activation[j].stiffness : jm.constants.penalty / s.length0[j];
  const double offset = jm.on_demand ? s.activation[j].opening_offset : 0.0;
  JointFrame fr = jointFrame(x, &s.nodes[4 * j], s.length0[j]);
  fr.o0 += offset;
  fr.o1 += offset;
  const double h0 = s.length0[j];
  const double slide = std::abs(0.5 * (fr.s0 + fr.s1));
  // An on-demand joint's faces, softer in compression than a pre-inserted joint's penalty, can
  // be pressed well into each other while they slide: handed to general contact then, the pair
  // starts deep, and the distributed potential pushes it out with energy nothing stored (12 J/m
  // from one pair in the ball example at 23 us, docs/verification.md). They are released by
  // sliding only once neither end is pressed, or once they slid past each other entirely.
  const bool pressed = std::min(fr.o0, fr.o1) < 0.0;
  const bool slid_off = jm.on_demand ? slide > (pressed ? h0 : 0.5 * h0) : slide > 0.5 * h0;
  // Faces that turned against each other no longer face each other: the joint's frame, from the
  // mid-points of its ends, then shrinks and its direction (and so its forces) blows up. In the
  // ball example a single-element fragment tumbled over on its broken face until the frame was
  // 1 um of a 158 um facet, and the face pushed its node with 1.9 MN/m in one step. Released
  // there (at 45 degrees, or a frame under half the facet), general contact takes the pair over;
  // if they overlap by then, they pair once apart (contact_phase).
  if (std::min(fr.o0, fr.o1) > h0 || slid_off || facesTurned(x, &s.nodes[4 * j], fr.h, h0)) {
    s.friction[j] += s.stored[j];
    s.broken[j] = 2;
    released = true;
    return 0.0;
  }
  const double weight = kJointGaussWeight * fr.h * p.depth;
  double stored = 0.0;
  FrameForce frame;
  for (int g = 0; g < JointState::kPoints; ++g) {
    const auto [xi, o, sl] = fr.at(g);
    const std::size_t point = JointState::kPoints * j + static_cast<std::size_t>(g);
    double& anchor = s.stick[point];
    double* last = &s.last_separation[2 * point];
    const double sigma = o < 0.0 ? penalty * o : 0.0;
    const JointFrictionResult fric =
        jointFriction(sigma, sl, last[1], anchor, p.friction, kFrictionStickShare * penalty);
    anchor = fric.anchor;
    last[0] = o;
    last[1] = sl;
    s.friction[j] += fric.dissipated * weight;
    if (o >= 0.0) continue;  // apart
    const double energy = 0.5 * sigma * o + fric.energy;
    stored += energy * weight;
    // The frame's turn moves the faces' raw separations (the shift is a constant of the joint):
    // with the shifted opening there it would not be the energy's gradient, and a broken face
    // that slid and turned under friction gained 1.0 J/m in the ball example by 28 us.
    addPointForce(f, frame, fr, xi, o - offset, sl, sigma, fric.tau, energy, weight);
  }
  addFrameForce(f, frame);
  return stored;
}

// A joint whose points all broke in this pass: from now on its faces' contact carries it.
JointResult breakJoint(const JointForceParams& p, const double* x, JointState& s, std::size_t j,
                       double* f) {
  s.broken[j] = 1;
  std::fill(f, f + 8, 0.0);
  bool released = false;
  // What the intact joint stored is accounted for by its dissipation: a release in this pass must
  // not book it again.
  s.stored[j] = 0.0;
  s.stored[j] = brokenFaceForces(p, x, s, j, f, released);
  return {s.stored[j], true, released};
}

// A joint not yet broken whose faces turned against each other (facesTurned): a hinge, one end
// far open and the other pressed, whose pressed point never softens (pressing does not damage an
// on-demand joint; Mohr-Coulomb strengthens a pre-inserted one), so the law never breaks it. In the
// ball example such a joint held two single-element fragments, one flipped over against the
// other, with a frame 7 % of its facet, and pushed their nodes with 1.9 MN/m in one step. It
// breaks there, dissipating what it stored (it has no more to give: the rest of G was never put
// in), and general contact takes its faces over.
JointResult breakTurnedJoint(const JointForceParams& p, const double* x, JointState& s,
                             std::size_t j, double* f) {
  s.dissipated[j] += s.stored[j];
  for (int g = 0; g < JointState::kPoints; ++g)
    s.damage[JointState::kPoints * j + static_cast<std::size_t>(g)] = 1.0;
  return breakJoint(p, x, s, j, f);
}

// An activated on-demand joint: the extrinsic law from its activation state, the energy released
// as D grows booked exactly from the envelope (extrinsicDissipatedEnergy).
JointResult onDemandJointForces(const JointForceParams& p, const double* x, JointState& s,
                                std::size_t j, SofteningKind softening) {
  double* f = &s.nodal_force[8 * j];
  const ActivatedJoint& a = s.activation[j];
  const JointFrame fr = jointFrame(x, &s.nodes[4 * j], s.length0[j]);
  if (facesTurned(x, &s.nodes[4 * j], fr.h, s.length0[j])) {
    s.dissipated[j] -= a.start_energy;
    return breakTurnedJoint(p, x, s, j, f);
  }
  const double weight = kJointGaussWeight * fr.h * p.depth;
  double stored = 0.0;
  bool all_broken = true;
  FrameForce frame;
  for (int g = 0; g < JointState::kPoints; ++g) {
    const auto [xi, o, sl] = fr.at(g);
    const std::size_t point = JointState::kPoints * j + static_cast<std::size_t>(g);
    double& damage = s.damage[point];
    double* last = &s.last_separation[2 * point];
    const JointPointResult r = extrinsicStress(o, sl, damage, a, softening);
    if (r.damage > damage) {
      s.dissipated[j] += (extrinsicDissipatedEnergy(r.damage, a, softening) -
                          extrinsicDissipatedEnergy(damage, a, softening)) *
                         weight;
      s.mode[j] = static_cast<std::uint8_t>(r.mode);
      damage = r.damage;
    }
    all_broken = all_broken && r.broken;
    last[0] = o;
    last[1] = sl;
    stored += r.energy * weight;
    addPointForce(f, frame, fr, xi, o, sl, r.sigma, r.tau, r.energy, weight);
  }
  addFrameForce(f, frame);
  if (all_broken) {
    // Its dissipation counted the activation state's energy going; the ledger booked that as put
    // in, and takes it back now (FracturePhase): what remains is G over the facet.
    s.dissipated[j] -= a.start_energy;
    // The faces' stick points start where they are: friction from the break on.
    for (int g = 0; g < JointState::kPoints; ++g)
      s.stick[JointState::kPoints * j + static_cast<std::size_t>(g)] =
          s.last_separation[2 * (JointState::kPoints * j + static_cast<std::size_t>(g)) + 1];
    return breakJoint(p, x, s, j, f);
  }
  s.stored[j] = stored;
  return {stored, false};
}

JointResult jointForces(const JointForceParams& p, const double* x, JointState& s, std::size_t j) {
  double* f = &s.nodal_force[8 * j];
  std::fill(f, f + 8, 0.0);
  if (s.broken[j] == 2) {
    s.stored[j] = 0.0;
    return {};
  }
  if (s.broken[j]) {
    bool released = false;
    s.stored[j] = brokenFaceForces(p, x, s, j, f, released);
    return {s.stored[j], false, released};
  }
  const JointMaterial& jm = p.materials[static_cast<std::size_t>(s.material[j])];
  if (jm.on_demand) return onDemandJointForces(p, x, s, j, jm.extrinsic.softening);
  const JointConstants c = scaledJointConstants(jm.constants, s.length0[j], s.strength[j]);
  const JointFrame fr = jointFrame(x, &s.nodes[4 * j], s.length0[j]);
  if (facesTurned(x, &s.nodes[4 * j], fr.h, s.length0[j])) return breakTurnedJoint(p, x, s, j, f);
  const double weight = kJointGaussWeight * fr.h * p.depth;
  // Rate-dependent joints: the openings at the start of the step, for the opening rates.
  const bool viscous =
      c.viscosity > 0.0 && p.dt > 0.0 && !p.x_prev.empty() && !s.viscous_force.empty();
  // A pass without a step (no rate) carries no viscous force: the next one must not book one.
  if (!viscous && c.viscosity > 0.0 && !s.viscous_force.empty())
    std::fill_n(&s.viscous_force[JointState::kPoints * j], JointState::kPoints, 0.0);
  // The frame at the start of the step, built only for points that soften or carried a viscous
  // force last pass (most joints of a run are intact and skip it).
  JointFrame before{};
  bool have_before = false;
  double stored = 0.0;
  bool all_broken = true;
  FrameForce frame;
  for (int g = 0; g < JointState::kPoints; ++g) {
    const auto [xi, o, sl] = fr.at(g);
    const std::size_t point = JointState::kPoints * j + static_cast<std::size_t>(g);
    double& damage = s.damage[point];
    double* last = &s.last_separation[2 * point];
    const JointPointResult r = jointStress(o, sl, damage, c);
    if (r.damage > damage) {
      // Energy released as D grows: the stored energy at the old D minus at the new, averaged
      // over the separations at the start and end of the step (the trapezoidal rule of
      // -dpsi/dD dD along the step). Summed over a full separation it is the work of the law,
      // G, to second order in the step. At the break storedAfter keeps the compression.
      const double at_end = jointStoredEnergy(o, sl, damage, c) - storedAfter(o, sl, r.damage, c);
      const double at_start = jointStoredEnergy(last[0], last[1], damage, c) -
                              storedAfter(last[0], last[1], r.damage, c);
      s.dissipated[j] += 0.5 * (at_start + at_end) * weight;
      s.mode[j] = static_cast<std::uint8_t>(r.mode);
      damage = r.damage;
    }
    all_broken = all_broken && r.broken;
    // Mohr-Coulomb's compression term: internal friction on top of the cohesion.
    double& anchor = s.stick[point];
    const JointFrictionResult fric = jointFriction(r.sigma, sl, last[1], anchor, c.friction,
                                                   kFrictionStickShare * c.penalty_per_length);
    anchor = fric.anchor;
    last[0] = o;
    last[1] = sl;
    s.friction[j] += fric.dissipated * weight;
    const double energy = r.energy + fric.energy;
    stored += energy * weight;
    double sigma = r.sigma;
    if (viscous && (s.viscous_force[point] != 0.0 || (r.damage > 0.0 && r.damage < 1.0))) {
      // Its work over the step is dissipated, by the trapezoid of the last pass's force and this
      // one's, as the ledger books the nodal work (a point that broke in this pass has none).
      if (!have_before) {
        before = jointFrame(p.x_prev.data(), &s.nodes[4 * j], s.length0[j]);
        have_before = true;
      }
      const double step_opening = o - before.at(g).opening;
      const double viscous_stress = jointViscousStress(step_opening / p.dt, o, r.damage, c);
      double& last_force = s.viscous_force[point];
      const double force = viscous_stress * weight;
      s.dissipated[j] += 0.5 * (last_force + force) * step_opening;
      last_force = force;
      sigma += viscous_stress;
    }
    // Traction on B (tension pulls it back towards A, shear resists the sliding); A gets the
    // opposite. The frame term's energy is the potential's alone: the viscous stress has none.
    addPointForce(f, frame, fr, xi, o, sl, sigma, r.tau + fric.tau, energy, weight);
  }
  addFrameForce(f, frame);
  if (all_broken) return breakJoint(p, x, s, j, f);
  s.stored[j] = stored;
  return {stored, false};
}

}  // namespace

JointForceReport computeJointForces(const JointForceParams& p, std::span<const double> x,
                                    JointState& joints, PhaseTimers* timers) {
  ScopedPhase phase(timers, "joint_forces");
  JointForceReport report;
  const auto n = static_cast<std::ptrdiff_t>(joints.count());
  if (n == 0) return report;
  constexpr std::ptrdiff_t kBlocks = 64;
  struct Part {
    double stored = 0.0, dissipated = 0.0, friction = 0.0, work = 0.0, start_energy = 0.0;
    std::size_t broke = 0, released = 0;
  };
  // Rate-dependent joints keep their last viscous force per point; rate-independent runs do not
  // pay the 16 bytes per joint.
  if (joints.viscous_force.size() != JointState::kPoints * joints.count() &&
      std::any_of(p.materials.begin(), p.materials.end(),
                  [](const JointMaterial& m) { return m.constants.viscosity > 0.0; }))
    joints.viscous_force.assign(JointState::kPoints * joints.count(), 0.0);
  const bool book_work = !p.x_prev.empty();
  const double* x_prev = p.x_prev.data();
  // The step's displacement of a joint's 4 nodes, and a force's power on it.
  auto stepOf = [&](std::size_t j, double dx[8]) {
    const std::int32_t* nd = &joints.nodes[4 * j];
    for (int k = 0; k < 4; ++k) {
      const auto i = 2 * static_cast<std::size_t>(nd[k]);
      dx[2 * k] = x[i] - x_prev[i];
      dx[2 * k + 1] = x[i + 1] - x_prev[i + 1];
    }
  };
  auto power = [&](std::size_t j, const double dx[8]) {
    const double* f = &joints.nodal_force[8 * j];
    double sum = 0.0;
    for (int k = 0; k < 8; ++k) sum += f[k] * dx[k];
    return sum;
  };
  std::array<Part, kBlocks> part{};
#pragma omp parallel for schedule(static) if (joints.count() >= kParallelThreshold)
  for (std::ptrdiff_t b = 0; b < kBlocks; ++b) {
    Part sum;
    for (std::ptrdiff_t k = n * b / kBlocks; k < n * (b + 1) / kBlocks; ++k) {
      const auto j = static_cast<std::size_t>(k);
      double dx[8];
      double work = 0.0;
      if (book_work) {
        stepOf(j, dx);
        work += power(j, dx);  // the old forces (the trapezoid's first half)
      }
      const JointResult r = jointForces(p, x.data(), joints, j);
      if (book_work) {
        work += power(j, dx);
        sum.work += work;
        joints.work_in[j] -= 0.5 * work;
      }
      sum.stored += r.stored;
      sum.dissipated += joints.dissipated[j];
      sum.friction += joints.friction[j];
      if (r.broke) {
        joints.break_time[j] = p.time;
        ++sum.broke;
        if (!joints.activation.empty()) {
          sum.start_energy += joints.activation[j].start_energy;
          joints.input[j] -= joints.activation[j].start_energy;
        }
      }
      sum.released += r.released;
    }
    part[static_cast<std::size_t>(b)] = sum;
  }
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

double jointEnergyCreated(const JointState& joints, std::size_t j) {
  return joints.stored[j] + joints.dissipated[j] + joints.friction[j] - joints.work_in[j] -
         joints.input[j];
}

double jointDamage(const JointState& joints, std::size_t j) {
  double d = joints.broken[j] ? 1.0 : 0.0;
  for (int g = 0; g < JointState::kPoints; ++g)
    d = std::max(d, joints.damage[JointState::kPoints * j + static_cast<std::size_t>(g)]);
  return d;
}

void elementDamage(const JointState& joints, std::size_t element_count, std::vector<double>& out) {
  out.assign(element_count, 0.0);
  for (std::size_t j = 0; j < joints.count(); ++j) {
    const double d = jointDamage(joints, j);
    for (int side = 0; side < 2; ++side) {
      double& e =
          out[static_cast<std::size_t>(joints.elements[2 * j + static_cast<std::size_t>(side)])];
      e = std::max(e, d);
    }
  }
}

}  // namespace fdem::solver
