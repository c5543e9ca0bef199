// Munjiza's distributed-potential contact (PHYSICS.md section 5): the target's potential integrated
// exactly along each contactor edge inside it, both ways per couple, with slip-history friction.
#include "fdem/solver/contact/forces.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

namespace fdem::solver {
namespace {

// One triangle of a couple as the kernel sees it: 3 corners (x, y), their velocities, and where
// its normal and tangential node forces are added (6 each).
struct Side {
  const double* x;
  const double* v;
  double* normal;
  double* tangential;
};

struct Friction {
  double mu;         // Coulomb coefficient
  double stiffness;  // Pa: tangential force per unit depth per unit slip
  double dt;         // s
};

// The part of one contactor edge inside the target and the integrals of the potential there:
// phi_i = int phi (1 - s) ds and phi_j = int phi s ds over [s_min, s_max] (s the edge parameter).
struct EdgeIntegral {
  double s_min = 0.0;
  double s_max = 0.0;
  double phi_i = 0.0;
  double phi_j = 0.0;
};

double potentialAt(const double a[3], const double b[3], double s) {
  const double smallest = std::min({a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]});
  // Clipping leaves a round-off negative at the ends of the inside part; the potential is zero
  // there.
  return 3.0 * std::max(0.0, smallest);
}

// With the area coordinates along the edge lambda_k(s) = a_k + s b_k: false when no part of the
// edge is inside the target. phi = 3 min_k lambda_k is linear between the clip points and the
// pairwise crossings of the lambdas, so the trapezoid-type rules on each piece are exact.
bool integrateEdge(const double a[3], const double b[3], EdgeIntegral& out) {
  double lo = 0.0;
  double hi = 1.0;
  for (int k = 0; k < 3; ++k) {
    if (b[k] > 0.0) {
      lo = std::max(lo, -a[k] / b[k]);
    } else if (b[k] < 0.0) {
      hi = std::min(hi, -a[k] / b[k]);
    } else if (a[k] < 0.0) {
      return false;
    }
  }
  // A single point of contact (touching corner) carries no force and no slip.
  if (!(hi > lo)) return false;

  double s[5] = {lo, hi, 0.0, 0.0, 0.0};
  int n = 2;
  for (int k = 0; k < 3; ++k) {
    for (int l = k + 1; l < 3; ++l) {
      const double db = b[k] - b[l];
      if (db == 0.0) continue;
      const double cross = (a[l] - a[k]) / db;
      if (cross > lo && cross < hi) s[n++] = cross;
    }
  }
  // Insertion sort: at most 5 values (std::sort on them trips a false -Warray-bounds in GCC 12).
  for (int m = 1; m < n; ++m) {
    const double value = s[m];
    int q = m;
    for (; q > 0 && s[q - 1] > value; --q) s[q] = s[q - 1];
    s[q] = value;
  }

  out.s_min = lo;
  out.s_max = hi;
  out.phi_i = 0.0;
  out.phi_j = 0.0;
  double s0 = s[0];
  double f0 = potentialAt(a, b, s0);
  for (int m = 1; m < n; ++m) {
    const double s1 = s[m];
    const double f1 = potentialAt(a, b, s1);
    const double h = (s1 - s0) / 6.0;
    // int f s ds of a linear f on [s0, s1] (Simpson, exact for the quadratic f s); the (1 - s)
    // weight is integrated directly rather than as F - F_j so that a piece near s = 1 keeps its
    // relative accuracy.
    out.phi_j += h * (f0 * (2.0 * s0 + s1) + f1 * (s0 + 2.0 * s1));
    out.phi_i += h * (f0 * (2.0 * (1.0 - s0) + (1.0 - s1)) + f1 * ((1.0 - s0) + 2.0 * (1.0 - s1)));
    s0 = s1;
    f0 = f1;
  }
  return true;
}

// Contactor c on target t: the contactor's edges inside t are pushed out along their outward
// normals. Target node k takes minus lambda_k(P) x (force on contactor node P), summed over the
// contactor nodes: since lambda is linear along an edge this is the same as distributing the
// force at its points of action, and since sum_k lambda_k X_k = P (also outside the target) the
// moment is conserved exactly. friction and slip (3, one per edge) are null for the normal part
// alone.
enum class EdgeContact {
  kNone,       // no contactor edge inside the target: nothing added
  kSeparated,  // none, and a target edge's line has the whole contactor on its outer side
  kInside,     // some contactor edge inside the target: its forces added
};
EdgeContact contactorOnTarget(const Side& c, const Side& t, double penalty,
                              const Friction* friction, double* slip) {
  const double* X = t.x;
  const double twice_area = (X[2] - X[0]) * (X[5] - X[1]) - (X[3] - X[1]) * (X[4] - X[0]);
  if (!(twice_area > 0.0)) {
    if (slip) std::fill(slip, slip + 3, 0.0);
    return EdgeContact::kNone;
  }
  // lambda[node][k]: area coordinates of the contactor's nodes in the target, each from its own
  // sub-triangle so that a node exactly on a target edge gets exactly zero; first their
  // numerators (twice_area > 0 keeps the sign).
  double lambda[3][3];
  for (int node = 0; node < 3; ++node) {
    const double px = c.x[2 * node];
    const double py = c.x[2 * node + 1];
    for (int k = 0; k < 3; ++k) {
      const int k1 = (k + 1) % 3;
      const int k2 = (k + 2) % 3;
      lambda[node][k] =
          (X[2 * k1] - px) * (X[2 * k2 + 1] - py) - (X[2 * k1 + 1] - py) * (X[2 * k2] - px);
    }
  }
  // The contactor on the outer side of a target edge's line (lambda_k <= 0 at its three nodes):
  // every one of its edges then has lambda_k <= 0 along it, which integrateEdge would find edge
  // by edge after the divisions (no part inside, or a part on the boundary where the potential is
  // exactly zero). Most couples that are not apart are such neighbours across a crack.
  for (int k = 0; k < 3; ++k) {
    if (lambda[0][k] <= 0.0 && lambda[1][k] <= 0.0 && lambda[2][k] <= 0.0) {
      if (slip) std::fill(slip, slip + 3, 0.0);
      return EdgeContact::kSeparated;
    }
  }
  for (auto& node : lambda)
    for (double& l : node) l /= twice_area;

  bool inside = false;
  for (int e = 0; e < 3; ++e) {
    const int i = e;
    const int j = (e + 1) % 3;
    const double a[3] = {lambda[i][0], lambda[i][1], lambda[i][2]};
    const double b[3] = {lambda[j][0] - a[0], lambda[j][1] - a[1], lambda[j][2] - a[2]};
    EdgeIntegral in;
    if (!integrateEdge(a, b, in)) {
      if (slip) slip[e] = 0.0;
      continue;
    }
    inside = true;
    const double ex = c.x[2 * j] - c.x[2 * i];
    const double ey = c.x[2 * j + 1] - c.x[2 * i + 1];
    const double nx = ey;  // outward normal of a counter-clockwise triangle, |N| = edge length
    const double ny = -ex;
    const double force_i = penalty * in.phi_i;
    const double force_j = penalty * in.phi_j;
    c.normal[2 * i] -= force_i * nx;
    c.normal[2 * i + 1] -= force_i * ny;
    c.normal[2 * j] -= force_j * nx;
    c.normal[2 * j + 1] -= force_j * ny;
    for (int k = 0; k < 3; ++k) {
      const double w = lambda[i][k] * force_i + lambda[j][k] * force_j;
      t.normal[2 * k] += w * nx;
      t.normal[2 * k + 1] += w * ny;
    }

    if (!friction) continue;
    if (!(friction->mu > 0.0) || !(friction->stiffness > 0.0)) {
      slip[e] = 0.0;
      continue;
    }
    // Edge lengths of order the mesh size: sqrt cannot overflow or underflow here, and
    // std::hypot's care for that cost 3 % of a fracturing run.
    const double length = std::sqrt(ex * ex + ey * ey);
    const double tx = ex / length;
    const double ty = ey / length;
    const double sm = 0.5 * (in.s_min + in.s_max);
    double rel_x = -((1.0 - sm) * c.v[2 * i] + sm * c.v[2 * j]);
    double rel_y = -((1.0 - sm) * c.v[2 * i + 1] + sm * c.v[2 * j + 1]);
    for (int k = 0; k < 3; ++k) {
      const double lk = a[k] + sm * b[k];
      rel_x += lk * t.v[2 * k];
      rel_y += lk * t.v[2 * k + 1];
    }
    // slip > 0: the target has moved along +t relative to the edge; the elastic-plastic spring
    // drags the contactor along +t and holds the target back.
    slip[e] += (rel_x * tx + rel_y * ty) * friction->dt;
    const double normal_force = (force_i + force_j) * length;  // N/m
    const double cap = friction->mu * normal_force;
    double tangential = friction->stiffness * slip[e];
    if (std::abs(tangential) > cap) {
      tangential = std::copysign(cap, tangential);
      slip[e] = tangential / friction->stiffness;
    }
    if (!(normal_force > 0.0)) continue;  // then the cap made the force and the slip zero
    const double share_i = tangential * force_i / (force_i + force_j);
    const double share_j = tangential * force_j / (force_i + force_j);
    c.tangential[2 * i] += share_i * tx;
    c.tangential[2 * i + 1] += share_i * ty;
    c.tangential[2 * j] += share_j * tx;
    c.tangential[2 * j + 1] += share_j * ty;
    for (int k = 0; k < 3; ++k) {
      const double w = lambda[i][k] * share_i + lambda[j][k] * share_j;
      t.tangential[2 * k] -= w * tx;
      t.tangential[2 * k + 1] -= w * ty;
    }
  }
  return inside ? EdgeContact::kInside : EdgeContact::kNone;
}

}  // namespace

void computeContactForces(const ContactParams& p, std::span<const double> x,
                          std::span<const double> v, std::span<const std::int32_t> element_nodes,
                          std::span<const Couple> couples, std::span<CoupleHistory> history,
                          ActingCouples& acting, PhaseTimers* timers) {
  // One couple: false when it has no force (`f` then unwritten).
  auto evaluate = [&](std::size_t c, CoupleForces& f) -> bool {
    // Boxes found apart by a gap that the motion since cannot have closed: apart still, which is
    // what the test below would find, for one read instead of six nodes' gather.
    if (p.motion < history[c].apart_until) return false;
    const Couple& couple = couples[c];
    const std::int32_t element[2] = {couple.first, couple.second};
    // The couple's 6 corners of a nodal field (positions, velocities).
    auto gather = [&](std::span<const double> field, double out[2][6]) {
      for (int side = 0; side < 2; ++side) {
        for (int k = 0; k < 3; ++k) {
          const auto node = static_cast<std::size_t>(element_nodes[3 * element[side] + k]);
          out[side][2 * k] = field[2 * node];
          out[side][2 * k + 1] = field[2 * node + 1];
        }
      }
    };
    double xs[2][6];
    double vs[2][6];
    gather(x, xs);
    // Apart (bounding boxes disjoint): no contactor edge lies inside the target, which is what
    // the full evaluation below would find, edge by edge (zero force, slip reset), at several
    // times the cost. Most couples of a crushed zone are apart at any one step: not listed.
    double gap = 0.0;
    for (int d = 0; d < 2; ++d) {
      const double lo0 = std::min({xs[0][d], xs[0][2 + d], xs[0][4 + d]});
      const double hi0 = std::max({xs[0][d], xs[0][2 + d], xs[0][4 + d]});
      const double lo1 = std::min({xs[1][d], xs[1][2 + d], xs[1][4 + d]});
      const double hi1 = std::max({xs[1][d], xs[1][2 + d], xs[1][4 + d]});
      gap = std::max({gap, lo1 - hi0, lo0 - hi1});
    }
    if (gap > 0.0) {
      std::fill(std::begin(history[c].slip), std::end(history[c].slip), 0.0);
      // Each box edge moves with a node, at most half the motion, so the gap closes by at most the
      // motion; rounding x + dt v can at most double a step's displacement (near rest, where dt v
      // is an ulp or so of x): half the gap is safe either way.
      history[c].apart_until = p.motion + 0.49 * gap;
      return false;
    }
    // The velocities (for friction) only for couples that may touch: the gather is most of an
    // apart couple's cost.
    gather(v, vs);
    std::fill(std::begin(f.normal), std::end(f.normal), 0.0);
    std::fill(std::begin(f.tangential), std::end(f.tangential), 0.0);
    const double penalty = std::min(p.penalty[element[0]], p.penalty[element[1]]);
    const Friction friction{p.friction, p.tangential_penalty_ratio * penalty, p.dt};
    const Side first{xs[0], vs[0], f.normal, f.tangential};
    const Side second{xs[1], vs[1], f.normal + 6, f.tangential + 6};
    const EdgeContact first_on_second =
        contactorOnTarget(first, second, penalty, &friction, history[c].slip);
    if (first_on_second == EdgeContact::kSeparated) {
      // A line separates the two (they touch along it at most): the other way round no edge of
      // the second is inside the first either, but on that line, where the potential is zero.
      std::fill(history[c].slip + 3, history[c].slip + 6, 0.0);
      return false;
    }
    const EdgeContact second_on_first =
        contactorOnTarget(second, first, penalty, &friction, history[c].slip + 3);
    return first_on_second == EdgeContact::kInside || second_on_first == EdgeContact::kInside;
  };
  ScopedPhase phase(timers, "contact_forces");
  forEachBlock(couples.size(), [&](std::size_t b, std::ptrdiff_t lo, std::ptrdiff_t hi) {
    std::vector<std::int32_t>& listed = acting.couple[b];
    std::vector<CoupleForces>& forces = acting.forces[b];
    listed.clear();
    forces.clear();
    CoupleForces f;
    for (std::ptrdiff_t c = lo; c < hi; ++c) {
      if (!evaluate(static_cast<std::size_t>(c), f)) continue;
      listed.push_back(static_cast<std::int32_t>(c));
      forces.push_back(f);
    }
  });
}

std::size_t ActingCouples::count() const {
  std::size_t total = 0;
  for (const auto& listed : couple) total += listed.size();
  return total;
}

void ActingCouples::clear() {
  for (auto& listed : couple) listed.clear();
  for (auto& f : forces) f.clear();
}

std::size_t ActingCouples::memoryBytes() const {
  std::size_t b = 0;
  for (const auto& listed : couple) b += listed.capacity() * sizeof(std::int32_t);
  for (const auto& f : forces) b += f.capacity() * sizeof(CoupleForces);
  return b;
}

void potentialForce(const double contactor[6], const double target[6], double penalty,
                    double f_contactor[6], double f_target[6]) {
  double unused_c[6] = {};
  double unused_t[6] = {};
  const Side c{contactor, nullptr, f_contactor, unused_c};
  const Side t{target, nullptr, f_target, unused_t};
  contactorOnTarget(c, t, penalty, nullptr, nullptr);
}

void remapHistory(std::vector<Couple>& old_couples, std::vector<CoupleHistory>& history,
                  std::span<const Couple> new_couples) {
  if (history.size() != old_couples.size())
    throw std::invalid_argument("remapHistory: " + std::to_string(history.size()) +
                                " histories for " + std::to_string(old_couples.size()) +
                                " couples");
  std::size_t kept = 0;
  for (std::size_t o = 0, n = 0; o < old_couples.size(); ++o) {
    while (n < new_couples.size() && new_couples[n] < old_couples[o]) ++n;
    if (n == new_couples.size() || new_couples[n] != old_couples[o]) continue;
    old_couples[kept] = old_couples[o];
    history[kept] = history[o];
    ++kept;
  }
  old_couples.resize(kept);
  // The survivors are a sorted subset of new_couples, so survivor s sits at an index >= s there:
  // walking both from the back, each write lands at or above every index still to be read.
  history.resize(new_couples.size());
  std::size_t s = kept;
  for (std::size_t n = new_couples.size(); n-- > 0;) {
    if (s > 0 && old_couples[s - 1] == new_couples[n]) {
      --s;
      history[n] = history[s];
    } else {
      history[n] = CoupleHistory{};
    }
  }
}

}  // namespace fdem::solver
