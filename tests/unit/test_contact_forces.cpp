// The contact force kernel against closed forms (an edge parallel to a target edge, a corner, a
// sliding lens of two triangles), a fine quadrature, Newton's third law with moments, symmetry,
// closed-path work and the friction spring with its Coulomb cap.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "fdem/solver/contact/forces.hpp"

namespace fdem::solver {
namespace {

using Tri = std::array<double, 6>;  // 3 corners, x and y, counter-clockwise

// One couple of two triangles (nodes 0-2 and 3-5) run through computeContactForces.
struct OneCouple {
  std::vector<double> x = std::vector<double>(12, 0.0);
  std::vector<double> v = std::vector<double>(12, 0.0);
  std::vector<std::int32_t> nodes{0, 1, 2, 3, 4, 5};
  std::vector<Couple> couples{{0, 1}};
  std::vector<CoupleHistory> history = std::vector<CoupleHistory>(1);
  ActingCouples acting;
  CoupleForces last{};  // the forces of the last pass that found the couple acting
  bool idle = false;    // the last pass found it without force
  std::vector<double> penalty{1.0, 1.0};
  ContactParams params;

  OneCouple(double p, double mu, double ratio, double dt) : penalty{p, p} {
    params.penalty = penalty;
    params.friction = mu;
    params.tangential_penalty_ratio = ratio;
    params.dt = dt;
  }
  // Moves the nodes there, adding twice the largest distance a node moved to the motion, as the
  // solver does each step (ContactParams::motion).
  void place(const Tri& a, const Tri& b) {
    double largest = 0.0;
    for (int k = 0; k < 6; ++k) {
      const double* to = k < 3 ? &a[2 * k] : &b[2 * (k - 3)];
      largest = std::max(largest, std::hypot(to[0] - x[2 * k], to[1] - x[2 * k + 1]));
    }
    params.motion += 2.0 * largest;
    std::copy(a.begin(), a.end(), x.begin());
    std::copy(b.begin(), b.end(), x.begin() + 6);
  }
  void move(const Tri& va, const Tri& vb) {
    std::copy(va.begin(), va.end(), v.begin());
    std::copy(vb.begin(), vb.end(), v.begin() + 6);
  }
  const CoupleForces& run() {
    computeContactForces(params, x, v, nodes, couples, history, acting);
    idle = acting.count() == 0;
    if (!idle) acting.forEach([&](std::int32_t, const CoupleForces& f) { last = f; });
    return last;
  }
};

double twiceArea(const Tri& t) {
  return (t[2] - t[0]) * (t[5] - t[1]) - (t[3] - t[1]) * (t[4] - t[0]);
}

// A random counter-clockwise triangle of about the given size around (cx, cy), not too flat.
Tri randomTriangle(std::mt19937_64& rng, double cx, double cy, double size) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (;;) {
    Tri t;
    for (int k = 0; k < 3; ++k) {
      t[2 * k] = cx + size * (2.0 * unit(rng) - 1.0);
      t[2 * k + 1] = cy + size * (2.0 * unit(rng) - 1.0);
    }
    if (twiceArea(t) < 0.0) {
      std::swap(t[2], t[4]);
      std::swap(t[3], t[5]);
    }
    const double l01 = std::hypot(t[2] - t[0], t[3] - t[1]);
    const double l12 = std::hypot(t[4] - t[2], t[5] - t[3]);
    const double l20 = std::hypot(t[0] - t[4], t[1] - t[5]);
    const double longest = std::max({l01, l12, l20});
    if (twiceArea(t) > 0.3 * longest * longest) return t;
  }
}

// Two random triangles whose centroids are close enough that they overlap more often than not.
void randomPair(std::mt19937_64& rng, Tri& a, Tri& b) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double cx = 3.0 + 2.0 * unit(rng) - 1.0;
  const double cy = -2.0 + 2.0 * unit(rng) - 1.0;
  a = randomTriangle(rng, cx, cy, 1.0);
  b = randomTriangle(rng, cx + 1.2 * (unit(rng) - 0.5), cy + 1.2 * (unit(rng) - 0.5),
                     0.4 + 1.5 * unit(rng));
}

// Area coordinates from Cramer's rule on P - X0 = l1 (X1 - X0) + l2 (X2 - X0): another route than
// the kernel's sub-triangle areas.
std::array<double, 3> areaCoordinates(const Tri& t, double px, double py) {
  const double det = twiceArea(t);
  const double dx = px - t[0];
  const double dy = py - t[1];
  const double l1 = (dx * (t[5] - t[1]) - dy * (t[4] - t[0])) / det;
  const double l2 = ((t[2] - t[0]) * dy - (t[3] - t[1]) * dx) / det;
  return {1.0 - l1 - l2, l1, l2};
}

// Midpoint rule with `points` points on every contactor edge, the potential evaluated pointwise
// (no clipping, no breakpoints), the target's share from lambda at each point of action.
void quadratureForce(const Tri& c, const Tri& t, double p, int points, double fc[6], double ft[6]) {
  std::fill(fc, fc + 6, 0.0);
  std::fill(ft, ft + 6, 0.0);
  const double h = 1.0 / points;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const double ex = c[2 * j] - c[2 * i];
    const double ey = c[2 * j + 1] - c[2 * i + 1];
    double sum_i = 0.0, sum_j = 0.0;
    double sum_k[3] = {0.0, 0.0, 0.0};
    for (int m = 0; m < points; ++m) {
      const double s = (m + 0.5) * h;
      const auto l = areaCoordinates(t, c[2 * i] + s * ex, c[2 * i + 1] + s * ey);
      const double phi = 3.0 * std::max(0.0, std::min({l[0], l[1], l[2]}));
      sum_i += phi * (1.0 - s);
      sum_j += phi * s;
      for (int k = 0; k < 3; ++k) sum_k[k] += phi * l[k];
    }
    const double nx = ey, ny = -ex;
    fc[2 * i] -= p * h * sum_i * nx;
    fc[2 * i + 1] -= p * h * sum_i * ny;
    fc[2 * j] -= p * h * sum_j * nx;
    fc[2 * j + 1] -= p * h * sum_j * ny;
    for (int k = 0; k < 3; ++k) {
      ft[2 * k] += p * h * sum_k[k] * nx;
      ft[2 * k + 1] += p * h * sum_k[k] * ny;
    }
  }
}

// Resultant force and moment (about (ox, oy)) of 6 node forces on the 6 nodes of a couple, and
// the scales a round-off error is measured against.
struct Resultant {
  double fx = 0, fy = 0, m = 0;
  double f_scale = 0, m_scale = 0;
};
Resultant resultant(const double f[12], const Tri& a, const Tri& b, double ox, double oy) {
  Resultant r;
  for (int n = 0; n < 6; ++n) {
    const double px = (n < 3 ? a[2 * n] : b[2 * (n - 3)]) - ox;
    const double py = (n < 3 ? a[2 * n + 1] : b[2 * (n - 3) + 1]) - oy;
    const double fx = f[2 * n], fy = f[2 * n + 1];
    r.fx += fx;
    r.fy += fy;
    r.m += px * fy - py * fx;
    r.f_scale += std::hypot(fx, fy);
    r.m_scale += std::hypot(px, py) * std::hypot(fx, fy);
  }
  return r;
}

std::string scientific(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3e", value);
  return text;
}

double sumAbs(const double* f, int n) {
  double s = 0.0;
  for (int k = 0; k < n; ++k) s += std::abs(f[k]);
  return s;
}

// ---- the lens of two triangles ------------------------------------------------------------------
// Target B: isosceles, base (-a, 0)-(a, 0), apex (0, H). Contactor A: a wide triangle below whose
// top edge (W, d)-(-W, d) cuts B at depth d < H/3 across its full width, apex (0, -D). Along the
// top edge the smallest area coordinate of B is y/H = d/H except in ramps of width 2a d/H at both
// ends, so int phi dx = 3 (d/H) (2a(1 - d/H) - 2a d/H). Along B's base inside A the smallest area
// coordinate of A is its apex's, (d - y)/(D + d); B's sides enter A for y in [0, d].
struct Lens {
  double a = 1.0, H = 1.0, d = 0.1, W = 10.0, D = 10.0;
  Tri target() const { return {-a, 0.0, a, 0.0, 0.0, H}; }
  Tri contactor() const { return {0.0, -D, W, d, -W, d}; }
  double side() const { return std::hypot(a, H); }
  // p int phi dl for A's top edge in B, B's base in A, and each of B's sides in A
  double topEdge(double p) const { return p * 6.0 * a * (d / H) * (1.0 - 2.0 * d / H); }
  double baseEdge(double p) const { return p * 6.0 * a * d / (D + d); }
  double sideEdge(double p) const { return p * 1.5 * d * d * side() / ((D + d) * H); }
};

TEST(ContactForces, NoOverlapGivesZero) {
  OneCouple c(1e9, 0.5, 1.0, 1e-3);
  c.place({0, 0, 1, 0, 0, 1}, {3, 3, 4, 3, 3, 4});
  c.move({1, 0, 1, 0, 1, 0}, {0, 0, 0, 0, 0, 0});
  c.history[0].slip[1] = 0.2;  // an edge that no longer overlaps forgets its slip
  const CoupleForces& f = c.run();
  EXPECT_EQ(sumAbs(f.normal, 12), 0.0);
  EXPECT_EQ(sumAbs(f.tangential, 12), 0.0);
  EXPECT_EQ(sumAbs(c.history[0].slip, 6), 0.0);
}

TEST(ContactForces, TouchingGivesZero) {
  OneCouple c(1e9, 0.5, 1.0, 1e-3);
  c.move({1, 0, 1, 0, 1, 0}, {0, 0, 0, 0, 0, 0});
  // Edge on edge: A's top edge lies on B's base.
  c.place({0, -2, 2, 0, -2, 0}, {-1, 0, 1, 0, 0, 1});
  EXPECT_EQ(sumAbs(c.run().normal, 12), 0.0);
  EXPECT_EQ(sumAbs(c.last.tangential, 12), 0.0);
  // Corner on edge: A's corner touches B's base from below.
  c.place({0.2, 0, -0.3, -1, 0.6, -1}, {-1, 0, 1, 0, 0, 1});
  EXPECT_EQ(sumAbs(c.run().normal, 12), 0.0);
  EXPECT_EQ(sumAbs(c.history[0].slip, 6), 0.0);
}

TEST(ContactForces, EdgeParallelToTargetEdgeMatchesClosedForm) {
  for (double d : {0.01, 0.1, 0.3}) {
    for (double scale : {1.0, 2.5e-3}) {  // forces scale with length at a fixed penalty
      Lens lens;
      lens.a *= scale, lens.H *= scale, lens.W *= scale, lens.D *= scale;
      lens.d = d * scale;
      const double p = 3e9;
      double fc[6] = {}, ft[6] = {};
      const Tri a = lens.contactor(), b = lens.target();
      potentialForce(a.data(), b.data(), p, fc, ft);
      const double expected = lens.topEdge(p);
      const double tol = 1e-12 * expected;
      // Only the top edge is inside: its two nodes are pushed down (its outward normal is up),
      // equally by symmetry of the clipped part about the edge's middle.
      EXPECT_NEAR(fc[0], 0.0, tol);
      EXPECT_NEAR(fc[1], 0.0, tol);
      EXPECT_NEAR(fc[3], -0.5 * expected, tol) << "d = " << d;
      EXPECT_NEAR(fc[5], -0.5 * expected, tol) << "d = " << d;
      EXPECT_NEAR(fc[2], 0.0, tol);
      EXPECT_NEAR(fc[4], 0.0, tol);
      EXPECT_NEAR(ft[1] + ft[3] + ft[5], expected, tol);
      EXPECT_NEAR(ft[0] + ft[2] + ft[4], 0.0, tol);
      EXPECT_NEAR(expected, p * 6.0 * scale * d * (1.0 - 2.0 * d), 1e-12 * expected);
    }
  }
}

TEST(ContactForces, CornerIsPushedOutAlongItsEdgeNormals) {
  // A right-angled corner of A pokes depth d into a large target B whose top edge is y = 0:
  // phi = 3 depth / H_B near that edge, so each 45-degree edge gets p 3 d^2 / (2 H_B) (-+1, 1)
  // (along minus its outward normal) and the stored energy p d^3 / H_B has that derivative.
  const double d = 0.05, w = 0.5, p = 7e8;
  const double hb = 20.0;  // B: top edge (20, 0)-(-20, 0), bottom corner (0, -hb)
  const Tri b = {-20.0, 0.0, 0.0, -hb, 20.0, 0.0};
  const Tri a = {0.0, -d, w, w - d, -w, w - d};
  ASSERT_GT(twiceArea(a), 0.0);
  ASSERT_GT(twiceArea(b), 0.0);
  double fc[6] = {}, ft[6] = {};
  potentialForce(a.data(), b.data(), p, fc, ft);
  const double edge = p * 3.0 * d * d / (2.0 * hb);
  const double tol = 1e-12 * edge;
  // the smallest area coordinate of B along A's edges is the one of its bottom corner, y-depth/hb
  const double fx = fc[0] + fc[2] + fc[4], fy = fc[1] + fc[3] + fc[5];
  EXPECT_NEAR(fx, 0.0, tol);
  EXPECT_NEAR(fy, 2.0 * edge, tol);
  // edge 0 -> 1 (outward normal (1, -1)/sqrt2) on its own: its share at node 1 is along (-1, 1)
  EXPECT_NEAR(fc[2], -fc[3], tol);
  EXPECT_LT(fc[2], 0.0);
  EXPECT_NEAR(fc[4], fc[5], tol);
  EXPECT_GT(fc[4], 0.0);
  // int phi s ds on edge 0 -> 1, s in [0, d/w]: 3/hb (d s^2/2 - w s^3/3) = d^3 / (2 hb w^2)
  EXPECT_NEAR(fc[3], p * d * d * d / (2.0 * hb * w * w) * w, tol);
}

TEST(ContactForces, IntegrationIsExactAgainstFineQuadrature) {
  // The midpoint rule errs by about slope jump x h^2 in each cell holding a kink of phi (the
  // entry and exit points and the changes of the smallest area coordinate): some 3e-9 of the
  // force at 1e5 points, 3e-11 at 1e6. The kernel must sit within that and the gap must close
  // as the quadrature is refined.
  std::mt19937_64 rng(20240611);
  int checked = 0;
  double worst_coarse = 0.0, worst_fine = 0.0;
  for (int trial = 0; trial < 40; ++trial) {
    Tri a, b;
    randomPair(rng, a, b);
    const double p = 1e9;
    double fc[6] = {}, ft[6] = {};
    potentialForce(a.data(), b.data(), p, fc, ft);
    const double scale = std::max(sumAbs(fc, 6), sumAbs(ft, 6));
    if (scale == 0.0) continue;
    double gap[2] = {0.0, 0.0};
    for (int level = 0; level < 2; ++level) {
      double qc[6], qt[6];
      quadratureForce(a, b, p, level == 0 ? 100000 : 1000000, qc, qt);
      for (int k = 0; k < 6; ++k) {
        gap[level] = std::max(gap[level], std::abs(fc[k] - qc[k]) / scale);
        gap[level] = std::max(gap[level], std::abs(ft[k] - qt[k]) / scale);
      }
    }
    EXPECT_LT(gap[0], 1e-8) << "trial " << trial;
    EXPECT_LT(gap[1], 1e-9) << "trial " << trial;
    worst_coarse = std::max(worst_coarse, gap[0]);
    worst_fine = std::max(worst_fine, gap[1]);
    ++checked;
  }
  EXPECT_GE(checked, 25);
  EXPECT_LT(worst_fine, 0.1 * worst_coarse);  // the reference converges to the kernel
  RecordProperty("worst_gap_1e5_points", scientific(worst_coarse));
  RecordProperty("worst_gap_1e6_points", scientific(worst_fine));
}

TEST(ContactForces, NewtonsThirdLawForcesAndMoments) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int touching = 0, sliding = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Tri a, b, va, vb;
    randomPair(rng, a, b);
    for (int k = 0; k < 6; ++k) va[k] = unit(rng), vb[k] = unit(rng);
    OneCouple c(2e9, 0.4, 0.7, 1e-2);
    c.penalty[1] = 5e9;
    c.place(a, b);
    c.move(va, vb);
    for (int step = 0; step < 4; ++step) c.run();  // builds up slip, some edges at the cap
    const CoupleForces& f = c.last;
    if (sumAbs(f.normal, 12) > 0.0) ++touching;
    if (sumAbs(f.tangential, 12) > 0.0) ++sliding;
    for (const double* part : {f.normal, f.tangential}) {
      for (auto [ox, oy] : {std::array<double, 2>{0.0, 0.0}, std::array<double, 2>{1e3, -2e3}}) {
        const Resultant r = resultant(part, a, b, ox, oy);
        EXPECT_LE(std::abs(r.fx), 1e-12 * r.f_scale) << "trial " << trial;
        EXPECT_LE(std::abs(r.fy), 1e-12 * r.f_scale) << "trial " << trial;
        EXPECT_LE(std::abs(r.m), 1e-12 * r.m_scale) << "trial " << trial << " about " << ox;
      }
    }
  }
  EXPECT_GE(touching, 150);
  EXPECT_GE(sliding, 150);
}

TEST(ContactForces, CoupleUsesTheSmallerPenaltyBothWays) {
  std::mt19937_64 rng(99);
  Tri a, b;
  do {
    randomPair(rng, a, b);
    double fc[6] = {}, ft[6] = {};
    potentialForce(a.data(), b.data(), 1.0, fc, ft);
    if (sumAbs(fc, 6) > 0.0) break;
  } while (true);
  OneCouple c(0.0, 0.0, 1.0, 1e-3);
  c.penalty = {4e9, 1.5e9};
  c.place(a, b);
  const CoupleForces& f = c.run();
  double expected[12] = {};
  potentialForce(a.data(), b.data(), 1.5e9, expected, expected + 6);
  potentialForce(b.data(), a.data(), 1.5e9, expected + 6, expected);
  const double scale = sumAbs(expected, 12);
  ASSERT_GT(scale, 0.0);
  for (int k = 0; k < 12; ++k) EXPECT_NEAR(f.normal[k], expected[k], 1e-14 * scale);
}

TEST(ContactForces, SwappingOrMirroringTheCoupleMirrorsTheForces) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Tri a, b, va, vb;
    randomPair(rng, a, b);
    for (int k = 0; k < 6; ++k) va[k] = unit(rng), vb[k] = unit(rng);
    OneCouple ab(1e9, 0.3, 0.5, 1e-2), ba(1e9, 0.3, 0.5, 1e-2), mirror(1e9, 0.3, 0.5, 1e-2);
    ab.place(a, b), ab.move(va, vb);
    ba.place(b, a), ba.move(vb, va);
    // x -> -x turns the triangles clockwise: nodes 1 and 2 swap places to make them ccw again.
    auto reflect = [](const Tri& t) { return Tri{-t[0], t[1], -t[4], t[5], -t[2], t[3]}; };
    mirror.place(reflect(a), reflect(b)), mirror.move(reflect(va), reflect(vb));
    for (int step = 0; step < 3; ++step) ab.run(), ba.run(), mirror.run();
    const CoupleForces &f = ab.last, &g = ba.last, &m = mirror.last;
    const double scale = sumAbs(f.normal, 12) + sumAbs(f.tangential, 12) + 1e-300;
    const int node_of_mirror[3] = {0, 2, 1};
    for (int n = 0; n < 6; ++n) {
      const int swapped = (n + 3) % 6;
      const int mirrored = (n / 3) * 3 + node_of_mirror[n % 3];
      for (int xy = 0; xy < 2; ++xy) {
        const double sign = xy == 0 ? -1.0 : 1.0;
        EXPECT_NEAR(f.normal[2 * n + xy], g.normal[2 * swapped + xy], 1e-13 * scale);
        EXPECT_NEAR(f.tangential[2 * n + xy], g.tangential[2 * swapped + xy], 1e-13 * scale);
        EXPECT_NEAR(f.normal[2 * n + xy], sign * m.normal[2 * mirrored + xy], 1e-13 * scale);
        EXPECT_NEAR(f.tangential[2 * n + xy], sign * m.tangential[2 * mirrored + xy],
                    1e-13 * scale);
      }
    }
    for (int e = 0; e < 3; ++e) {
      EXPECT_NEAR(ab.history[0].slip[e], ba.history[0].slip[e + 3], 1e-15);
      EXPECT_NEAR(ab.history[0].slip[e + 3], ba.history[0].slip[e], 1e-15);
    }
  }
}

// Work of the normal contact forces on A as A moves rigidly through poses (dx, dy, angle about
// its centroid), trapezoid rule; B stays fixed and does no work. Returns the net work and the
// largest stored energy met on the way.
struct PathWork {
  double net = 0.0;
  double peak = 0.0;
};
// Triangle a moved rigidly by the pose q (dx, dy, angle about its centroid).
Tri posed(const Tri& a, const std::array<double, 3>& q) {
  const double cx = (a[0] + a[2] + a[4]) / 3.0, cy = (a[1] + a[3] + a[5]) / 3.0;
  Tri t;
  const double cs = std::cos(q[2]), sn = std::sin(q[2]);
  for (int k = 0; k < 3; ++k) {
    const double rx = a[2 * k] - cx, ry = a[2 * k + 1] - cy;
    t[2 * k] = cx + q[0] + cs * rx - sn * ry;
    t[2 * k + 1] = cy + q[1] + sn * rx + cs * ry;
  }
  return t;
}

PathWork workAlong(const Tri& a, const Tri& b, const std::vector<std::array<double, 3>>& poses) {
  OneCouple c(1e9, 0.0, 1.0, 1e-3);
  PathWork w;
  Tri prev = posed(a, poses[0]);
  c.place(prev, b);
  double f_prev[6];
  const CoupleForces& f0 = c.run();
  std::copy(f0.normal, f0.normal + 6, f_prev);
  double work = 0.0;
  for (std::size_t q = 1; q < poses.size(); ++q) {
    const Tri now = posed(a, poses[q]);
    c.place(now, b);
    const CoupleForces& f = c.run();
    for (int k = 0; k < 6; ++k) work += 0.5 * (f_prev[k] + f.normal[k]) * (now[k] - prev[k]);
    std::copy(f.normal, f.normal + 6, f_prev);
    prev = now;
    w.peak = std::max(w.peak, -work);
  }
  w.net = work;
  return w;
}

void appendLeg(std::vector<std::array<double, 3>>& path, std::array<double, 3> to, int steps) {
  const std::array<double, 3> from = path.back();
  for (int s = 1; s <= steps; ++s) {
    const double t = static_cast<double>(s) / steps;
    path.push_back({from[0] + t * (to[0] - from[0]), from[1] + t * (to[1] - from[1]),
                    from[2] + t * (to[2] - from[2])});
  }
}

TEST(ContactForces, RigidApproachAndSeparationReturnsTheWork) {
  // A above B, moving down into it and back out along the same line (a corner first).
  const Tri b = {-1.0, -1.0, 1.0, -1.0, 0.0, 0.2};
  const Tri a = {0.1, 0.3, 0.6, 1.2, -0.5, 1.0};
  std::vector<std::array<double, 3>> path{{0.0, 0.0, 0.0}};
  appendLeg(path, {0.05, -0.35, 0.0}, 400);
  appendLeg(path, {0.0, 0.0, 0.0}, 400);
  const PathWork w = workAlong(a, b, path);
  ASSERT_GT(w.peak, 0.0);
  RecordProperty("relative_net_work", scientific(w.net / w.peak));
  EXPECT_LT(std::abs(w.net), 1e-2 * w.peak);
}

// A couple found apart is skipped while the motion since cannot have closed the gap between its
// boxes: along an approach from far, a touch, a slide and a parting, every pass gives the same
// bits as evaluating the couple in full each time; and it is skipped on most passes while apart.
TEST(ContactForces, ApartCouplesAreSkippedOnlyWhileTheGapCannotHaveClosed) {
  const Tri b = {-1.0, -1.0, 1.0, -1.0, 0.0, 0.2};
  const Tri a = {0.1, 0.3, 0.6, 1.2, -0.5, 1.0};
  std::vector<std::array<double, 3>> path{{0.0, 2.0, 0.0}};
  appendLeg(path, {0.0, -0.3, 0.0}, 300);
  appendLeg(path, {0.4, -0.3, 0.2}, 200);
  appendLeg(path, {0.4, 2.5, 0.2}, 300);
  OneCouple skipping(1e9, 0.3, 1.0, 1e-3), full(1e9, 0.3, 1.0, 1e-3);
  int skipped = 0, touching = 0;
  for (const auto& q : path) {
    const Tri t = posed(a, q);
    skipping.place(t, b);
    full.place(t, b);
    skipping.move({0, -1, 0, -1, 0, -1}, {0, 0, 0, 0, 0, 0});
    full.move({0, -1, 0, -1, 0, -1}, {0, 0, 0, 0, 0, 0});
    const bool would_skip = skipping.params.motion < skipping.history[0].apart_until;
    full.history[0].apart_until = 0.0;  // never skipped
    const CoupleForces& f = skipping.run();
    const CoupleForces& g = full.run();
    skipped += would_skip;
    ASSERT_EQ(skipping.idle, full.idle);
    touching += !full.idle;
    if (!full.idle) {
      EXPECT_EQ(0, std::memcmp(f.normal, g.normal, sizeof f.normal));
      EXPECT_EQ(0, std::memcmp(f.tangential, g.tangential, sizeof f.tangential));
    }
    EXPECT_EQ(0, std::memcmp(skipping.history[0].slip, full.history[0].slip,
                             sizeof full.history[0].slip));
  }
  EXPECT_GT(touching, 30);
  EXPECT_GT(skipped, 200) << "most passes while apart should be skipped";
}

TEST(ContactForces, ClosedRigidLoopDoesNoNetWork) {
  // Rigid motions see a potential, p int phi_B over A cap B plus p int phi_A over A cap B, whose
  // gradient the lumped, lambda-distributed forces are; a loop in, across with a turn, out and
  // back does no net work up to the path quadrature.
  const Tri b = {-1.0, -1.0, 1.0, -1.0, 0.0, 0.2};
  const Tri a = {0.1, 0.3, 0.6, 1.2, -0.5, 1.0};
  std::vector<std::array<double, 3>> path{{0.0, 0.0, 0.0}};
  appendLeg(path, {0.0, -0.35, 0.0}, 500);
  appendLeg(path, {0.3, -0.3, 0.4}, 500);
  appendLeg(path, {0.3, 0.2, 0.4}, 500);
  appendLeg(path, {0.0, 0.0, 0.0}, 500);
  const PathWork w = workAlong(a, b, path);
  ASSERT_GT(w.peak, 0.0);
  RecordProperty("relative_net_work", scientific(w.net / w.peak));
  EXPECT_LT(std::abs(w.net), 1e-3 * w.peak);
}

TEST(ContactForces, LensNormalForceMatchesClosedFormBothWays) {
  const Lens lens;
  const double p = 2e9;
  OneCouple c(p, 0.0, 1.0, 1e-3);
  c.place(lens.contactor(), lens.target());
  const CoupleForces& f = c.run();
  const double down_on_a =
      lens.topEdge(p) + lens.baseEdge(p) - 2.0 * lens.sideEdge(p) * lens.a / lens.side();
  const double fy_a = f.normal[1] + f.normal[3] + f.normal[5];
  const double fx_a = f.normal[0] + f.normal[2] + f.normal[4];
  EXPECT_NEAR(fy_a, -down_on_a, 1e-12 * down_on_a);
  EXPECT_NEAR(fx_a, 0.0, 1e-12 * down_on_a);
}

TEST(ContactForces, FrictionGrowsWithSlipCapsAndReverses) {
  // A slides along +x under B at speed u, B at rest, the geometry held fixed. Edges in contact:
  // A's top (direction A on B) and B's base and sides (B on A). Each is a spring p_t x slip along
  // its edge with the cap mu x (its normal force); the x force on A is
  // sum_e c_e T_e with T_e = clamp(p_t slip_e, +-cap_e) and slip_e += r_e dt.
  const Lens lens;
  const double p = 2e9, mu = 0.3, ratio = 0.5, u = 1.0, dt = 0.01;
  const double pt = ratio * p;
  const double cs = lens.a / lens.side();
  const double cap[4] = {mu * lens.topEdge(p), mu * lens.baseEdge(p), mu * lens.sideEdge(p),
                         mu * lens.sideEdge(p)};
  const double cosine[4] = {-1.0, -1.0, cs, cs};  // x part on A of +T along each edge
  const int slot[4] = {1, 3, 4, 5};               // edge + 3 direction in the history
  OneCouple c(p, mu, ratio, dt);
  c.place(lens.contactor(), lens.target());
  double slip[4] = {0, 0, 0, 0};
  int capped_top = -1, reversed_sign = -1;
  for (int step = 0; step < 300; ++step) {
    const double dir = step < 100 ? 1.0 : -1.0;  // reverse after 100 steps
    c.move({dir * u, 0, dir * u, 0, dir * u, 0}, {0, 0, 0, 0, 0, 0});
    const double rate[4] = {dir * u, dir * u, -dir * u * cs, -dir * u * cs};
    double expected = 0.0;
    for (int e = 0; e < 4; ++e) {
      slip[e] += rate[e] * dt;
      double t = pt * slip[e];
      if (std::abs(t) > cap[e]) {
        t = std::copysign(cap[e], t);
        slip[e] = t / pt;
        if (e == 0 && capped_top < 0) capped_top = step;
      }
      expected += cosine[e] * t;
    }
    const CoupleForces& f = c.run();
    const double fx_a = f.tangential[0] + f.tangential[2] + f.tangential[4];
    const double fx_b = f.tangential[6] + f.tangential[8] + f.tangential[10];
    const double scale = cap[0] + cap[1];
    ASSERT_NEAR(fx_a, expected, 1e-12 * scale) << "step " << step;
    EXPECT_NEAR(fx_a + fx_b, 0.0, 1e-12 * scale);
    for (int e = 0; e < 4; ++e) EXPECT_NEAR(c.history[0].slip[slot[e]], slip[e], 1e-12);
    // the other edges never touch: their slip stays zero
    EXPECT_EQ(c.history[0].slip[0], 0.0);
    EXPECT_EQ(c.history[0].slip[2], 0.0);
    if (reversed_sign < 0 && step >= 100 && fx_a > 0.0) reversed_sign = step;
  }
  // linear growth up to the cap, which the top edge reaches at p_t u dt n = cap
  EXPECT_EQ(capped_top, static_cast<int>(std::floor(cap[0] / (pt * u * dt))));
  EXPECT_GT(reversed_sign, 100);
  const double final_fx = c.last.tangential[0] + c.last.tangential[2] + c.last.tangential[4];
  EXPECT_NEAR(final_fx, cap[0] + cap[1] + 2.0 * cs * cap[2], 1e-12 * (cap[0] + cap[1]));
  // the capped top-edge slip is mu F_n / p_t in closed form
  EXPECT_NEAR(c.history[0].slip[1], -cap[0] / pt, 1e-12);
}

TEST(ContactForces, SlipRateIsTakenAtTheMiddleOfTheInsidePart) {
  // A shifted by 3 along x: its top edge runs from x = 13 to -7, the part inside B is centred on
  // x = 0 (the whole edge's middle is at x = 3, outside B). Affine velocity fields, interpolated
  // exactly by both triangles: v_x = x + 1 on B, 0.5 (x - 1) on A; at x = 0 the target moves at
  // 1 and the edge at -0.5, so the slip rate along A's top edge (t = -x) is -1.5, and
  // along B's base (t = +x, target A) it is -1.5 too.
  const Lens lens;
  const double shift = 3.0, dt = 1e-3;
  Tri a = lens.contactor(), b = lens.target(), va{}, vb{};
  for (int k = 0; k < 3; ++k) {
    a[2 * k] += shift;
    va[2 * k] = 0.5 * (a[2 * k] - 1.0);
    vb[2 * k] = b[2 * k] + 1.0;
  }
  OneCouple c(2e9, 0.3, 0.5, dt);
  c.place(a, b);
  c.move(va, vb);
  c.run();
  EXPECT_NEAR(c.history[0].slip[1], -1.5 * dt, 1e-15);
  EXPECT_NEAR(c.history[0].slip[3], -1.5 * dt, 1e-15);
}

TEST(ContactForces, NoFrictionCoefficientNoTangentialForce) {
  const Lens lens;
  OneCouple c(2e9, 0.0, 0.5, 0.01);
  c.place(lens.contactor(), lens.target());
  c.move({1, 0, 1, 0, 1, 0}, {0, 0.5, 0, 0.5, 0, 0.5});
  for (int step = 0; step < 5; ++step) c.run();
  EXPECT_GT(sumAbs(c.last.normal, 12), 0.0);
  EXPECT_EQ(sumAbs(c.last.tangential, 12), 0.0);
  EXPECT_EQ(sumAbs(c.history[0].slip, 6), 0.0);
}

// The copying remap the in-place one replaces: the reference for the tests below.
std::vector<CoupleHistory> remappedCopy(const std::vector<Couple>& old_couples,
                                        const std::vector<CoupleHistory>& old_history,
                                        const std::vector<Couple>& new_couples) {
  std::vector<CoupleHistory> out(new_couples.size());
  for (std::size_t n = 0; n < new_couples.size(); ++n) {
    const auto it = std::lower_bound(old_couples.begin(), old_couples.end(), new_couples[n]);
    if (it != old_couples.end() && *it == new_couples[n])
      out[n] = old_history[static_cast<std::size_t>(it - old_couples.begin())];
  }
  return out;
}

void expectSameHistories(const std::vector<CoupleHistory>& a, const std::vector<CoupleHistory>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t c = 0; c < a.size(); ++c) {
    for (int k = 0; k < 6; ++k) EXPECT_EQ(a[c].slip[k], b[c].slip[k]) << "couple " << c;
    EXPECT_EQ(a[c].apart_until, b[c].apart_until) << "couple " << c;
  }
}

TEST(ContactForces, RemapKeepsSlipOfSurvivingCouples) {
  const std::vector<Couple> old_couples{{0, 1}, {0, 4}, {2, 3}, {5, 9}};
  std::vector<CoupleHistory> old_history(4);
  for (int c = 0; c < 4; ++c)
    for (int k = 0; k < 6; ++k) old_history[c].slip[k] = 10.0 * c + k + 1;
  const std::vector<Couple> new_couples{{0, 2}, {0, 4}, {1, 7}, {5, 9}, {6, 8}};
  std::vector<Couple> couples = old_couples;
  std::vector<CoupleHistory> history = old_history;
  remapHistory(couples, history, new_couples);
  ASSERT_EQ(history.size(), new_couples.size());
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(history[0].slip[k], 0.0);
    EXPECT_EQ(history[1].slip[k], old_history[1].slip[k]);
    EXPECT_EQ(history[2].slip[k], 0.0);
    EXPECT_EQ(history[3].slip[k], old_history[3].slip[k]);
    EXPECT_EQ(history[4].slip[k], 0.0);
  }
  couples = old_couples;
  history = old_history;
  remapHistory(couples, history, {});
  EXPECT_TRUE(history.empty());
  std::vector<Couple> mismatched = old_couples;
  std::vector<CoupleHistory> short_history(3);
  EXPECT_THROW(remapHistory(mismatched, short_history, new_couples), std::invalid_argument);
}

// In place, the survivors move both down (couples dropped before them) and up (couples added
// before them): random lists of every mix against the copying remap.
TEST(ContactForces, RemapInPlaceEqualsACopyingRemap) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 300; ++trial) {
    const int universe = 1 + trial % 40;
    std::bernoulli_distribution in_old(0.1 + 0.8 * (trial % 7) / 6.0);
    std::bernoulli_distribution in_new(0.1 + 0.8 * (trial % 5) / 4.0);
    std::vector<Couple> old_couples, new_couples;
    for (int c = 0; c < universe; ++c) {
      if (in_old(rng)) old_couples.push_back({c / 7, c});
      if (in_new(rng)) new_couples.push_back({c / 7, c});
    }
    std::vector<CoupleHistory> old_history(old_couples.size());
    for (std::size_t c = 0; c < old_history.size(); ++c) {
      for (int k = 0; k < 6; ++k) old_history[c].slip[k] = static_cast<double>(c * 6 + k + 1);
      old_history[c].apart_until = 0.5 * static_cast<double>(c + 1);
    }
    const std::vector<CoupleHistory> expected = remappedCopy(old_couples, old_history, new_couples);
    std::vector<Couple> couples = old_couples;
    std::vector<CoupleHistory> history = old_history;
    remapHistory(couples, history, new_couples);
    expectSameHistories(history, expected);
  }
}

TEST(ContactForces, ResultsDoNotDependOnTheThreadCount) {
  // Many couples sharing nodes: every couple writes only its own slot.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int pairs = 500;
  std::vector<double> x, v;
  std::vector<std::int32_t> nodes;
  std::vector<Couple> couples;
  for (int q = 0; q < pairs; ++q) {
    Tri a, b;
    randomPair(rng, a, b);
    x.insert(x.end(), a.begin(), a.end());
    x.insert(x.end(), b.begin(), b.end());
    for (int k = 0; k < 6; ++k) nodes.push_back(6 * q + k);
    couples.push_back({2 * q, 2 * q + 1});
  }
  for (std::size_t k = 0; k < x.size(); ++k) v.push_back(unit(rng));
  std::vector<double> penalty(2 * pairs, 1e9);
  ContactParams params;
  params.penalty = penalty;
  params.friction = 0.4;
  params.dt = 1e-2;
  std::vector<CoupleHistory> h1(pairs), h2(pairs);
  ActingCouples a1, a2;
  const int threads = omp_get_max_threads();
  PhaseTimers timers;
  omp_set_num_threads(1);
  for (int s = 0; s < 3; ++s) computeContactForces(params, x, v, nodes, couples, h1, a1, &timers);
  omp_set_num_threads(2);
  for (int s = 0; s < 3; ++s) computeContactForces(params, x, v, nodes, couples, h2, a2);
  omp_set_num_threads(threads);
  // The same couples act, with the same forces, in the same order.
  std::vector<std::pair<std::int32_t, CoupleForces>> l1, l2;
  a1.forEach([&](std::int32_t c, const CoupleForces& f) { l1.emplace_back(c, f); });
  a2.forEach([&](std::int32_t c, const CoupleForces& f) { l2.emplace_back(c, f); });
  ASSERT_EQ(l1.size(), l2.size());
  EXPECT_GT(l1.size(), 0u);
  for (std::size_t k = 0; k < l1.size(); ++k) {
    ASSERT_EQ(l1[k].first, l2[k].first);
    ASSERT_EQ(0, std::memcmp(&l1[k].second, &l2[k].second, sizeof(CoupleForces)));
  }
  for (int q = 0; q < pairs; ++q)
    for (int k = 0; k < 6; ++k) ASSERT_EQ(h1[q].slip[k], h2[q].slip[k]);
  ASSERT_EQ(timers.entries().count("contact_forces"), 1u);
  EXPECT_EQ(timers.entries().at("contact_forces").launches, 3u);
}

}  // namespace
}  // namespace fdem::solver
