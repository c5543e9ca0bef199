// The tetrahedra's contact kernel against closed forms (a face pressed flat), an independent
// overlap integral, finite differences of the energy, balance, invariance, continuity, friction, a
// bounce.
#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "fdem/solver/contact/forces3d.hpp"
#include "fdem/solver/solid3d/tet_model.hpp"

namespace fdem::solver {
namespace {

using Tet = std::array<double, 12>;  // 4 corners, x, y, z, positively oriented

void record(const char* key, double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3e", value);
  ::testing::Test::RecordProperty(key, text);
}

double sixVolume(const Tet& t) {
  const Eigen::Vector3d a(t[3] - t[0], t[4] - t[1], t[5] - t[2]);
  const Eigen::Vector3d b(t[6] - t[0], t[7] - t[1], t[8] - t[2]);
  const Eigen::Vector3d c(t[9] - t[0], t[10] - t[1], t[11] - t[2]);
  return a.cross(b).dot(c);
}

// Swaps corners 1 and 2 when the tetrahedron is negatively oriented.
Tet oriented(Tet t) {
  if (sixVolume(t) < 0.0)
    for (int d = 0; d < 3; ++d) std::swap(t[3 + d], t[6 + d]);
  return t;
}

// A random tetrahedron of about the given size around c, not too flat.
Tet randomTet(std::mt19937_64& rng, const Eigen::Vector3d& c, double size) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (;;) {
    Tet t;
    for (int k = 0; k < 12; ++k) t[static_cast<std::size_t>(k)] = c[k % 3] + size * unit(rng);
    t = oriented(t);
    double longest = 0.0;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        const double dx = t[3 * i] - t[3 * j], dy = t[3 * i + 1] - t[3 * j + 1],
                     dz = t[3 * i + 2] - t[3 * j + 2];
        longest = std::max(longest, std::sqrt(dx * dx + dy * dy + dz * dz));
      }
    if (sixVolume(t) > 0.15 * longest * longest * longest) return t;
  }
}

// Two random tetrahedra whose centroids are close enough that they overlap more often than not.
void randomPair(std::mt19937_64& rng, Tet& a, Tet& b) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Eigen::Vector3d c(2.0 + unit(rng), -1.0 + unit(rng), 0.5 + unit(rng));
  const Eigen::Vector3d shift(0.4 * unit(rng), 0.4 * unit(rng), 0.4 * unit(rng));
  a = randomTet(rng, c, 1.0);
  b = randomTet(rng, c + shift, 0.6 + 0.4 * (1.0 + unit(rng)));
}

double maxAbs(const double* f, int n) {
  double m = 0.0;
  for (int k = 0; k < n; ++k) m = std::max(m, std::abs(f[k]));
  return m;
}

double sumAbs(const double* f, int n) {
  double s = 0.0;
  for (int k = 0; k < n; ++k) s += std::abs(f[k]);
  return s;
}

// Both ways of a couple (normal forces): a's 4 nodes then b's, 24 values; and its energy.
void coupleForce(const Tet& a, const Tet& b, double p, double f[24]) {
  std::fill(f, f + 24, 0.0);
  potentialForce3(a.data(), b.data(), p, f, f + 12);
  potentialForce3(b.data(), a.data(), p, f + 12, f);
}
double coupleEnergy(const Tet& a, const Tet& b, double p) {
  return potentialEnergy3(a.data(), b.data(), p) + potentialEnergy3(b.data(), a.data(), p);
}

// One couple of two tetrahedra (nodes 0-3 and 4-7) run through computeContactForces3.
struct OneCouple {
  std::vector<double> x = std::vector<double>(24, 0.0);
  std::vector<double> v = std::vector<double>(24, 0.0);
  std::vector<std::int32_t> nodes{0, 1, 2, 3, 4, 5, 6, 7};
  std::vector<Couple> couples{{0, 1}};
  std::vector<CoupleHistory3> history = std::vector<CoupleHistory3>(1);
  std::vector<double> penalty;
  ActingCouples3 acting;    // the last pass's
  ActingCouples3 previous;  // the one before, scratch of run()
  CoupleForces3 last{};     // the forces (and slip) of the last pass that found the couple acting
  bool idle = false;        // the last pass found it without force
  ContactParams params;

  OneCouple(double p, double mu, double ratio, double dt) : penalty{p, p} {
    params.penalty = penalty;
    params.friction = mu;
    params.tangential_penalty_ratio = ratio;
    params.dt = dt;
  }
  // Moves the nodes there, adding twice the largest distance a node moved to the motion.
  void place(const Tet& a, const Tet& b) {
    double largest = 0.0;
    for (int n = 0; n < 8; ++n) {
      const double* to =
          n < 4 ? &a[static_cast<std::size_t>(3 * n)] : &b[static_cast<std::size_t>(3 * (n - 4))];
      double d2 = 0.0;
      for (int d = 0; d < 3; ++d) d2 += (to[d] - x[3 * n + d]) * (to[d] - x[3 * n + d]);
      largest = std::max(largest, std::sqrt(d2));
    }
    params.motion += 2.0 * largest;
    std::copy(a.begin(), a.end(), x.begin());
    std::copy(b.begin(), b.end(), x.begin() + 12);
  }
  void move(const Tet& va, const Tet& vb) {
    std::copy(va.begin(), va.end(), v.begin());
    std::copy(vb.begin(), vb.end(), v.begin() + 12);
  }
  const CoupleForces3& run() {
    std::swap(acting, previous);
    computeContactForces3(params, x, v, nodes, couples, history, previous, acting);
    idle = acting.count() == 0;
    if (!idle) acting.forEach([&](std::int32_t, const CoupleForces3& f) { last = f; });
    if (idle) last = CoupleForces3{};
    return last;
  }
};

// ---- an independent overlap integral
// E = p int over (c cap t) of 4 min_k lambda_k(t) from the vertices of each convex piece
// c cap (sub-tetrahedron m of t): the points where 3 of its 8 planes meet and which satisfy all,
// each face ordered around its middle and fanned to an inner point into tetrahedra, on each of
// which the linear potential integrates to volume x its mean at the 4 corners. No clipping, no
// divergence theorem: another route than the kernel's.
struct Plane {
  Eigen::Vector3d a;
  double b;  // a . x + b >= 0 inside
};
std::array<Plane, 4> barycentricPlanes(const Tet& t) {
  Eigen::Matrix4d m;
  for (int k = 0; k < 4; ++k) {
    m(0, k) = t[static_cast<std::size_t>(3 * k)];
    m(1, k) = t[static_cast<std::size_t>(3 * k + 1)];
    m(2, k) = t[static_cast<std::size_t>(3 * k + 2)];
    m(3, k) = 1.0;
  }
  const Eigen::Matrix4d inv = m.inverse();  // lambda = inv (x, 1)
  std::array<Plane, 4> planes;
  for (int k = 0; k < 4; ++k)
    planes[static_cast<std::size_t>(k)] = {inv.block<1, 3>(k, 0).transpose(), inv(k, 3)};
  return planes;
}

double referenceEnergy(const Tet& c, const Tet& t, double p) {
  const auto pc = barycentricPlanes(c);
  const auto pt = barycentricPlanes(t);
  double total = 0.0;
  for (int m = 0; m < 4; ++m) {
    std::vector<Plane> planes(pc.begin(), pc.end());
    const Plane& lm = pt[static_cast<std::size_t>(m)];
    planes.push_back(lm);
    for (int j = 0; j < 4; ++j)
      if (j != m)
        planes.push_back(
            {pt[static_cast<std::size_t>(j)].a - lm.a, pt[static_cast<std::size_t>(j)].b - lm.b});
    const std::size_t n = planes.size();
    std::vector<Eigen::Vector3d> corners;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j)
        for (std::size_t k = j + 1; k < n; ++k) {
          Eigen::Matrix3d a;
          a.row(0) = planes[i].a.transpose();
          a.row(1) = planes[j].a.transpose();
          a.row(2) = planes[k].a.transpose();
          if (std::abs(a.determinant()) < 1e-12 * a.norm() * a.norm() * a.norm()) continue;
          const Eigen::Vector3d x =
              a.partialPivLu().solve(Eigen::Vector3d(-planes[i].b, -planes[j].b, -planes[k].b));
          bool in = true;
          for (const Plane& q : planes) in = in && q.a.dot(x) + q.b >= -1e-10;
          if (!in) continue;
          bool seen = false;
          for (const auto& y : corners) seen = seen || (y - x).norm() < 1e-10;
          if (!seen) corners.push_back(x);
        }
    if (corners.size() < 4) continue;
    Eigen::Vector3d inner = Eigen::Vector3d::Zero();
    for (const auto& y : corners) inner += y;
    inner /= static_cast<double>(corners.size());
    auto phi = [&](const Eigen::Vector3d& x) { return 4.0 * (lm.a.dot(x) + lm.b); };
    for (const Plane& q : planes) {
      std::vector<Eigen::Vector3d> on;
      for (const auto& y : corners)
        if (std::abs(q.a.dot(y) + q.b) < 1e-9) on.push_back(y);
      if (on.size() < 3) continue;
      Eigen::Vector3d mid = Eigen::Vector3d::Zero();
      for (const auto& y : on) mid += y;
      mid /= static_cast<double>(on.size());
      const Eigen::Vector3d u = (on[0] - mid).normalized();
      const Eigen::Vector3d w = q.a.normalized().cross(u);
      std::sort(on.begin(), on.end(), [&](const Eigen::Vector3d& y, const Eigen::Vector3d& z) {
        return std::atan2((y - mid).dot(w), (y - mid).dot(u)) <
               std::atan2((z - mid).dot(w), (z - mid).dot(u));
      });
      for (std::size_t s = 1; s + 1 < on.size(); ++s) {
        const double volume =
            std::abs((on[s] - on[0]).cross(on[s + 1] - on[0]).dot(inner - on[0])) / 6.0;
        total += volume * 0.25 * (phi(on[0]) + phi(on[s]) + phi(on[s + 1]) + phi(inner));
      }
    }
  }
  return p * total;
}

// ---- the face pressed flat
// Target T: the right tetrahedron (0,0,0), (L,0,0), (0,L,0), (0,0,H), its face z = 0 (face 3,
// opposite the apex). Contactor C: a wide tetrahedron below, its top face at z = d (a triangle far
// wider than T), its apex a depth D below. C's top face meets T in T's section at z = d: with
// u = x/L, v = y/L, delta = d/H and s = 1 - delta, the triangle u, v >= 0, u + v <= s, on which
// phi_T = 4 min(delta, u, v, s - u - v). Its part where that exceeds t is the triangle of legs
// s - 3t, so p int phi_T dA = 4 p L^2 int_0^delta (s - 3t)^2 / 2 dt
// = p (2 L^2 / 9)(s^3 - (s - 3 delta)^3) (delta <= 1/4) pushes C down and T up; E = p int_0^d of
// the same integral at each depth.
struct Pressed {
  double L = 1.0, H = 1.0, d = 0.1, W = 20.0, D = 40.0;
  Tet target() const { return {0, 0, 0, L, 0, 0, 0, L, 0, 0, 0, H}; }
  Tet contactor() const {
    const double cx = L / 3.0, cy = L / 3.0;
    Tet c{cx, cy, d - D};
    for (int k = 0; k < 3; ++k) {
      const double angle = 2.0 * M_PI * k / 3.0 + 0.3;
      c[static_cast<std::size_t>(3 + 3 * k)] = cx + W * std::cos(angle);
      c[static_cast<std::size_t>(4 + 3 * k)] = cy + W * std::sin(angle);
      c[static_cast<std::size_t>(5 + 3 * k)] = d;
    }
    return oriented(c);
  }
  double delta() const { return d / H; }
  // Expanded in delta: the differences of cubes and fourth powers would lose 1/delta of the digits.
  double topForce(double p) const {  // N, C's top face in T, along z
    const double e = delta(), s = 1.0 - e;
    return p * 2.0 * L * L / 9.0 * (9.0 * e * s * s - 27.0 * e * e * s + 27.0 * e * e * e);
  }
  // J, E of C on T: p L^2 H (delta^2 - 10/3 delta^3 + 7/2 delta^4)
  double topEnergy(double p) const {
    const double e = delta();
    return p * L * L * H * e * e * (1.0 - 10.0 / 3.0 * e + 3.5 * e * e);
  }
  // T on C: phi_C = 4 (d - z) / D on T's part below z = d (C's sub-tetrahedron of its top face),
  // so the net force on T is -p int grad phi_C dV = p (4 / D) vol(T cap C), vol = L^2 H / 6
  // (1 - (1 - delta)^3), and the energy p (4 / D) int (d - z) L^2 (1 - z/H)^2 / 2 dz.
  double overlapVolume() const {
    const double e = delta();
    return L * L * H / 6.0 * e * (3.0 - 3.0 * e + e * e);
  }
  double backForce(double p) const { return p * 4.0 / D * overlapVolume(); }
};

TEST(ContactForces3, FacePressedFlatMatchesClosedForm) {
  for (double d : {1e-4, 0.01, 0.1, 0.24}) {
    for (double scale : {1.0, 2.5e-3}) {  // forces scale with area at a fixed penalty
      Pressed q;
      q.L *= scale, q.H *= scale, q.W *= scale, q.D *= scale;
      q.d = d * scale;
      const double p = 3e9;
      const Tet c = q.contactor(), t = q.target();
      double fc[12] = {}, ft[12] = {};
      potentialForce3(c.data(), t.data(), p, fc, ft);
      const double expected = q.topForce(p);
      const double tol = 1e-11 * expected;
      double sum_c[3] = {0, 0, 0}, sum_t[3] = {0, 0, 0};
      for (int n = 0; n < 4; ++n)
        for (int k = 0; k < 3; ++k) sum_c[k] += fc[3 * n + k], sum_t[k] += ft[3 * n + k];
      EXPECT_NEAR(sum_c[2], -expected, tol) << "d = " << d;
      EXPECT_NEAR(sum_t[2], expected, tol) << "d = " << d;
      for (int k = 0; k < 2; ++k) {
        EXPECT_NEAR(sum_c[k], 0.0, tol);
        EXPECT_NEAR(sum_t[k], 0.0, tol);
      }
      // Only the top face is inside T: C's apex gets nothing.
      EXPECT_EQ(fc[0], 0.0);
      EXPECT_EQ(fc[1], 0.0);
      EXPECT_EQ(fc[2], 0.0);
      // The kernel's energy is a sum of terms of the order of p vol(overlap) that cancel to
      // E ~ p vol d / H: its round-off is measured against p vol.
      const double energy = q.topEnergy(p);
      const double energy_tol = 1e-11 * energy + 1e-13 * p * q.overlapVolume();
      EXPECT_NEAR(potentialEnergy3(c.data(), t.data(), p), energy, energy_tol) << "d = " << d;
      // small depths: the pressure p 4 d / H on the face's area L^2 / 2
      if (d < 1e-3) {
        EXPECT_NEAR(expected, p * 4.0 * q.d / q.H * q.L * q.L / 2.0, 1e-3 * expected);
      }

      // Both ways (the couple pass): C's own potential pushes T's part below z = d back up.
      OneCouple pass(p, 0.0, 1.0, 1e-3);
      pass.place(c, t);
      const CoupleForces3& f = pass.run();
      const double both = expected + q.backForce(p);
      double fz_c = 0.0, fz_t = 0.0, fxy = 0.0;
      for (int n = 0; n < 4; ++n) {
        fz_c += f.normal[3 * n + 2];
        fz_t += f.normal[12 + 3 * n + 2];
        fxy = std::max({fxy, std::abs(f.normal[3 * n] + f.normal[12 + 3 * n])});
      }
      EXPECT_NEAR(fz_c, -both, 1e-11 * both) << "d = " << d;
      EXPECT_NEAR(fz_t, both, 1e-11 * both) << "d = " << d;
      const double back_energy = potentialEnergy3(t.data(), c.data(), p);
      // int_0^d (d - z)(1 - z/H)^2 dz by a 5-point Gauss rule (exact for the cubic)
      const double g[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                           0.9061798459386640};
      const double gw[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                            0.4786286704993665, 0.2369268850561891};
      double depth_integral = 0.0;
      for (int i = 0; i < 5; ++i) {
        const double z = 0.5 * q.d * (1.0 + g[i]);
        depth_integral += 0.5 * q.d * gw[i] * (q.d - z) * (1.0 - z / q.H) * (1.0 - z / q.H);
      }
      const double expected_back = p * 4.0 / q.D * q.L * q.L / 2.0 * depth_integral;
      EXPECT_NEAR(back_energy, expected_back, 1e-11 * expected_back + 1e-13 * p * q.overlapVolume())
          << "d = " << d;
    }
  }
}

TEST(ContactForces3, EnergyMatchesAnIndependentOverlapIntegral) {
  std::mt19937_64 rng(20240917);
  int checked = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    Tet a, b;
    randomPair(rng, a, b);
    const double p = 1e9;
    const double reference = referenceEnergy(a, b, p);
    const double energy = potentialEnergy3(a.data(), b.data(), p);
    const double scale = p * sixVolume(b) / 6.0;  // p vol(target): E <= p vol / 4
    EXPECT_NEAR(energy, reference, 1e-10 * scale) << "trial " << trial;
    worst = std::max(worst, std::abs(energy - reference) / scale);
    if (reference > 1e-3 * scale) ++checked;
  }
  EXPECT_GE(checked, 40);
  record("worst_energy_gap", worst);
}

// ---- the forces are the energy's gradient
TEST(ContactForces3, NormalForcesAreMinusTheEnergyGradient) {
  std::mt19937_64 rng(11);
  int checked = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 80; ++trial) {
    Tet a, b;
    randomPair(rng, a, b);
    const double p = 2e9;
    double fa[12] = {}, fb[12] = {};
    potentialForce3(a.data(), b.data(), p, fa, fb);
    const double scale = std::max(maxAbs(fa, 12), maxAbs(fb, 12));
    if (scale == 0.0) continue;
    ++checked;
    const double h = 1e-7;
    double gap = 0.0;
    for (int k = 0; k < 24; ++k) {
      Tet ap = a, am = a, bp = b, bm = b;
      Tet& up = k < 12 ? ap : bp;
      Tet& um = k < 12 ? am : bm;
      up[static_cast<std::size_t>(k % 12)] += h;
      um[static_cast<std::size_t>(k % 12)] -= h;
      const double de =
          (potentialEnergy3(ap.data(), bp.data(), p) - potentialEnergy3(am.data(), bm.data(), p)) /
          (2.0 * h);
      const double f = k < 12 ? fa[k] : fb[k - 12];
      gap = std::max(gap, std::abs(f + de) / scale);
    }
    EXPECT_LT(gap, 1e-6) << "trial " << trial;
    worst = std::max(worst, gap);
  }
  EXPECT_GE(checked, 40);
  record("worst_gradient_gap_one_way", worst);

  // The couple pass's normal forces, both ways, against the sum of both ways' energies.
  worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    Tet a, b;
    randomPair(rng, a, b);
    const double p = 2e9;
    OneCouple pass(p, 0.0, 1.0, 1e-3);
    pass.place(a, b);
    const CoupleForces3& f = pass.run();
    const double scale = maxAbs(f.normal, 24);
    if (scale == 0.0) continue;
    for (int k = 0; k < 24; ++k) {
      Tet ap = a, am = a, bp = b, bm = b;
      (k < 12 ? ap : bp)[static_cast<std::size_t>(k % 12)] += 1e-7;
      (k < 12 ? am : bm)[static_cast<std::size_t>(k % 12)] -= 1e-7;
      const double de = (coupleEnergy(ap, bp, p) - coupleEnergy(am, bm, p)) / 2e-7;
      worst = std::max(worst, std::abs(f.normal[k] + de) / scale);
    }
  }
  EXPECT_LT(worst, 1e-6);
  record("worst_gradient_gap_couple", worst);
}

// ---- balance and invariance
struct Resultant {
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
  double force_scale = 0.0, moment_scale = 0.0;
};
Resultant resultant(const double f[24], const Tet& a, const Tet& b, const Eigen::Vector3d& o) {
  Resultant r;
  for (int n = 0; n < 8; ++n) {
    const double* x =
        n < 4 ? &a[static_cast<std::size_t>(3 * n)] : &b[static_cast<std::size_t>(3 * (n - 4))];
    const Eigen::Vector3d arm = Eigen::Vector3d(x[0], x[1], x[2]) - o;
    const Eigen::Vector3d fn(f[3 * n], f[3 * n + 1], f[3 * n + 2]);
    r.force += fn;
    r.moment += arm.cross(fn);
    r.force_scale += fn.norm();
    r.moment_scale += arm.norm() * fn.norm();
  }
  return r;
}

TEST(ContactForces3, ForcesAndMomentsBalance) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int touching = 0, sliding = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    Tet a, b, va, vb;
    randomPair(rng, a, b);
    for (int k = 0; k < 12; ++k) va[static_cast<std::size_t>(k)] = unit(rng);
    for (int k = 0; k < 12; ++k) vb[static_cast<std::size_t>(k)] = unit(rng);
    OneCouple c(2e9, 0.4, 0.7, 1e-2);
    c.penalty[1] = 5e9;
    c.place(a, b);
    c.move(va, vb);
    for (int step = 0; step < 4; ++step) c.run();  // builds up slip, some faces at the cap
    const CoupleForces3& f = c.last;
    if (sumAbs(f.normal, 24) > 0.0) ++touching;
    if (sumAbs(f.tangential, 24) > 0.0) ++sliding;
    // One way alone balances too.
    double one[24] = {};
    potentialForce3(a.data(), b.data(), 2e9, one, one + 12);
    for (const double* part :
         {static_cast<const double*>(f.normal), static_cast<const double*>(f.tangential),
          static_cast<const double*>(one)}) {
      for (const Eigen::Vector3d& o : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1e2, -2e2, 50)}) {
        const Resultant r = resultant(part, a, b, o);
        if (r.force_scale == 0.0) continue;
        EXPECT_LE(r.force.norm(), 1e-13 * r.force_scale) << "trial " << trial;
        EXPECT_LE(r.moment.norm(), 1e-13 * r.moment_scale) << "trial " << trial;
        worst = std::max({worst, r.force.norm() / r.force_scale, r.moment.norm() / r.moment_scale});
      }
    }
  }
  EXPECT_GE(touching, 150);
  EXPECT_GE(sliding, 150);
  record("worst_relative_imbalance", worst);
}

Eigen::Matrix3d rotation(double ax, double ay, double az) {
  return (Eigen::AngleAxisd(az, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(ay, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(ax, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}
Tet transformed(const Tet& t, const Eigen::Matrix3d& r, const Eigen::Vector3d& shift) {
  Tet out;
  for (int n = 0; n < 4; ++n) {
    const auto s = static_cast<std::size_t>(3 * n);
    const Eigen::Vector3d y = r * Eigen::Vector3d(t[s], t[s + 1], t[s + 2]) + shift;
    out[s] = y[0], out[s + 1] = y[1], out[s + 2] = y[2];
  }
  return out;
}

TEST(ContactForces3, RigidRotationAndTranslationRotateTheForces) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  double worst = 0.0;
  int compared = 0;
  for (int trial = 0; trial < 60; ++trial) {
    Tet a, b, va, vb;
    randomPair(rng, a, b);
    for (int k = 0; k < 12; ++k) va[static_cast<std::size_t>(k)] = unit(rng);
    for (int k = 0; k < 12; ++k) vb[static_cast<std::size_t>(k)] = unit(rng);
    const Eigen::Matrix3d r = rotation(3.0 * unit(rng), 3.0 * unit(rng), 3.0 * unit(rng));
    const Eigen::Vector3d shift(5.0 * unit(rng), 5.0 * unit(rng), 5.0 * unit(rng));
    OneCouple base(1e9, 0.3, 0.5, 1e-2), moved(1e9, 0.3, 0.5, 1e-2);
    base.place(a, b), base.move(va, vb);
    moved.place(transformed(a, r, shift), transformed(b, r, shift));
    moved.move(transformed(va, r, Eigen::Vector3d::Zero()),
               transformed(vb, r, Eigen::Vector3d::Zero()));
    for (int step = 0; step < 3; ++step) base.run(), moved.run();
    ASSERT_EQ(base.idle, moved.idle);
    if (base.idle) continue;
    ++compared;
    const double scale = maxAbs(base.last.normal, 24) + maxAbs(base.last.tangential, 24);
    for (int n = 0; n < 8; ++n) {
      const Eigen::Vector3d fn(base.last.normal[3 * n], base.last.normal[3 * n + 1],
                               base.last.normal[3 * n + 2]);
      const Eigen::Vector3d ft(base.last.tangential[3 * n], base.last.tangential[3 * n + 1],
                               base.last.tangential[3 * n + 2]);
      const Eigen::Vector3d gn(moved.last.normal[3 * n], moved.last.normal[3 * n + 1],
                               moved.last.normal[3 * n + 2]);
      const Eigen::Vector3d gt(moved.last.tangential[3 * n], moved.last.tangential[3 * n + 1],
                               moved.last.tangential[3 * n + 2]);
      worst = std::max({worst, (r * fn - gn).norm() / scale, (r * ft - gt).norm() / scale});
    }
    // one way's energy too
    EXPECT_NEAR(
        potentialEnergy3(a.data(), b.data(), 1e9),
        potentialEnergy3(transformed(a, r, shift).data(), transformed(b, r, shift).data(), 1e9),
        1e-10 * 1e9 * sixVolume(b));
  }
  EXPECT_GE(compared, 30);
  EXPECT_LT(worst, 1e-10);
  record("worst_rotation_gap", worst);
}

// ---- apart, touching
TEST(ContactForces3, ApartOrTouchingGivesNothing) {
  const Tet t = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  auto check = [&](const Tet& c, const char* what) {
    OneCouple pass(1e9, 0.5, 1.0, 1e-3);
    // a face that no longer touches forgets its slip: as if the couple had acted with one
    CoupleForces3 slipping{};
    slipping.slip[4] = 0.2;
    pass.acting.couple[0].push_back(0);
    pass.acting.forces[0].push_back(slipping);
    pass.place(c, t);
    pass.move({1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0}, {});
    pass.run();
    EXPECT_TRUE(pass.idle) << what;
    double fc[12] = {}, ft[12] = {};
    potentialForce3(c.data(), t.data(), 1e9, fc, ft);
    potentialForce3(t.data(), c.data(), 1e9, ft, fc);
    EXPECT_EQ(sumAbs(fc, 12) + sumAbs(ft, 12), 0.0) << what;
    EXPECT_EQ(potentialEnergy3(c.data(), t.data(), 1e9), 0.0) << what;
    EXPECT_EQ(potentialEnergy3(t.data(), c.data(), 1e9), 0.0) << what;
  };
  check(oriented({3, 3, 3, 4, 3, 3, 3, 4, 3, 3, 3, 4}), "apart");
  // Face on face: C's face z = 0 lies on T's, C below.
  check(oriented({0, 0, 0, 1, 0, 0, 0, 1, 0, 0.2, 0.2, -1}), "face on face");
  check(oriented({-0.5, -0.5, 0, 2, -0.5, 0, -0.5, 2, 0, 0.3, 0.3, -0.7}), "face on a larger face");
  // Corner on face: C's corner touches T's face x = 0 from outside.
  check(oriented({0, 0.2, 0.3, -1, 0.1, 0.2, -1, 0.5, 0.1, -1, 0.2, 0.6}), "corner on face");
  // Edge on edge: C's edge (0.5, -0.5, 0.5)-(0.5, 0.5, 0.5) crosses T's edge (1, 0, 0)-(0, 0, 1)
  // at its middle; C lies in x + z >= 1, T in x + z <= 1, and no face plane separates them.
  check(oriented({0.5, -0.5, 0.5, 0.5, 0.5, 0.5, 1.5, 0.0, 1.5, 1.2, 0.1, 0.8}), "edge on edge");
}

// ---- continuity
// A contactor corner crosses the plane between two of the target's sub-tetrahedra (lambda_m =
// lambda_j, through the centroid and the edge joining the other two corners), where the potential
// the face integrals see changes its formula: the forces must not jump there.
TEST(ContactForces3, ForcesAreContinuousWhereACornerCrossesASubTetrahedronBoundary) {
  const Tet t = oriented({0, 0, 0, 1.2, 0.1, 0, 0.2, 1.1, 0.1, 0.3, 0.2, 1.3});
  const Eigen::Vector3d centroid((t[0] + t[3] + t[6] + t[9]) / 4, (t[1] + t[4] + t[7] + t[10]) / 4,
                                 (t[2] + t[5] + t[8] + t[11]) / 4);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  double worst_jump = 0.0, typical_slope = 0.0;
  int crossings = 0;
  for (int trial = 0; trial < 40; ++trial) {
    // A point on the plane lambda_m = lambda_j: between the centroid and a point of the edge
    // joining the other two corners.
    const int m = trial % 4, j = (m + 1 + trial / 4 % 3) % 4;
    int others[2], o = 0;
    for (int k = 0; k < 4; ++k)
      if (k != m && k != j) others[o++] = k;
    const double s = 0.2 + 0.6 * (0.5 + 0.5 * unit(rng));
    const double r = 0.2 + 0.6 * (0.5 + 0.5 * unit(rng));
    Eigen::Vector3d edge_point;
    for (int d = 0; d < 3; ++d)
      edge_point[d] = (1 - s) * t[static_cast<std::size_t>(3 * others[0] + d)] +
                      s * t[static_cast<std::size_t>(3 * others[1] + d)];
    const Eigen::Vector3d on_plane = centroid + r * (edge_point - centroid);
    // A random contactor with its corner 0 moved there, then moved across the plane.
    Tet c = randomTet(rng, on_plane + Eigen::Vector3d(0.6 * unit(rng), 0.6 * unit(rng), 1.0), 0.7);
    const Eigen::Vector3d shift =
        on_plane - Eigen::Vector3d(c[0], c[1], c[2]);  // corner 0 onto the plane
    for (int n = 0; n < 4; ++n)
      for (int d = 0; d < 3; ++d) c[static_cast<std::size_t>(3 * n + d)] += shift[d];
    const Eigen::Vector3d dir(unit(rng), unit(rng), unit(rng));
    auto at = [&](double e) {
      Tet moved = c;
      for (int n = 0; n < 4; ++n)
        for (int d = 0; d < 3; ++d) moved[static_cast<std::size_t>(3 * n + d)] += e * dir[d];
      std::array<double, 24> f{};
      coupleForce(moved, t, 1e9, f.data());
      return f;
    };
    const auto f0 = at(0.0);
    const double scale = maxAbs(f0.data(), 24);
    if (scale == 0.0) continue;
    ++crossings;
    const double eps = 1e-9, wide = 1e-4;
    const auto fm = at(-eps), fp = at(eps), wm = at(-wide), wp = at(wide);
    for (int k = 0; k < 24; ++k) {
      const auto q = static_cast<std::size_t>(k);
      worst_jump = std::max(worst_jump, std::abs(fp[q] - fm[q]) / scale);
      typical_slope = std::max(typical_slope, std::abs(wp[q] - wm[q]) / (2 * wide) / scale);
    }
  }
  EXPECT_GE(crossings, 20);
  // A jump would be of the order of the forces; continuity leaves the slope times 2 eps.
  EXPECT_LT(worst_jump, 10.0 * typical_slope * 2e-9 + 1e-12);
  record("worst_relative_change_across_2e-9", worst_jump);
  record("largest_relative_slope", typical_slope);
}

TEST(ContactForces3, ForcesGrowContinuouslyFromFirstTouch) {
  // The pressed face at depths d -> 0: the load vanishes with d, as the closed form.
  Pressed q;
  for (double d : {1e-12, 1e-9, 1e-6}) {
    q.d = d;
    const Tet c = q.contactor(), t = q.target();
    double f[24];
    coupleForce(c, t, 1e9, f);
    const double load = -(f[2] + f[5] + f[8] + f[11]);
    const double expected = q.topForce(1e9) + q.backForce(1e9);
    EXPECT_NEAR(load, expected, 1e-9 * expected) << d;
    // both ways p 4 d (1 / H + 1 / D) A with A = L^2 / 2, the section's area
    EXPECT_NEAR(load, 1e9 * 4.0 * d * (1.0 / q.H + 1.0 / q.D) * q.L * q.L / 2.0, 1e-5 * load) << d;
  }
}

// ---- friction
// C (below) slides along +x under T at speed u, the geometry held fixed. The faces in contact:
// C's top face in T, stiffness k_top = p_t int |grad phi_T| dA over T's section at z = d, whose
// parts lie in T's sub-tetrahedra of its base (|grad phi_T| = 4 / H), of its faces x = 0 and
// y = 0 (4 / L each) and of its slanted face (4 / h0); and T's base in C, k_base =
// p_t (4 / D) L^2 / 2. T's side faces reach into C only over the depth d, where C's potential is
// of order d / D: a share of 1e-7 here. Each face is a spring on its slip capped at mu x its normal
// force: the x force on C is -(k_top + k_base) u dt n after n steps until the cap, then -mu N
// with N the normal load.
TEST(ContactForces3, FrictionSticksBelowTheCapAndSlidesAtMuN) {
  Pressed q;
  q.d = 0.05;
  q.W = 30.0;
  q.D = 1e6;
  const double p = 2e9, mu = 0.3, ratio = 0.5, u = 1.0, dt = 1e-4;
  const double pt = ratio * p, L = q.L, H = q.H, s = 1.0 - q.delta(), delta = q.delta();
  const double h0 = 1.0 / std::sqrt(2.0 / (L * L) + 1.0 / (H * H));
  const double inner = L * L * (s - 3 * delta) * (s - 3 * delta) / 2.0;  // phi_T = 4 delta there
  const double ramp = L * L * (s * s - (s - 3 * delta) * (s - 3 * delta)) / 6.0;  // each side
  const double k_top = pt * (4.0 / H * inner + 2.0 * 4.0 / L * ramp + 4.0 / h0 * ramp);
  const double k_base = pt * 4.0 / q.D * L * L / 2.0;
  const double k = k_top + k_base;
  const double n_load = q.topForce(p) + q.backForce(p);
  const double cap = mu * n_load;
  OneCouple c(p, mu, ratio, dt);
  c.place(q.contactor(), q.target());
  c.move({u, 0, 0, u, 0, 0, u, 0, 0, u, 0, 0}, {});
  int first_sliding = -1;
  double worst_stick = 0.0, worst_slide = 0.0;
  for (int step = 0; step < 400; ++step) {
    const CoupleForces3& f = c.run();
    double fx = 0.0, fy = 0.0, fz = 0.0, fx_t = 0.0;
    for (int n = 0; n < 4; ++n) {
      fx += f.tangential[3 * n];
      fy += f.tangential[3 * n + 1];
      fz += f.normal[3 * n + 2];
      fx_t += f.tangential[12 + 3 * n];
    }
    ASSERT_NEAR(-fz, n_load, 1e-11 * n_load);
    EXPECT_NEAR(fx + fx_t, 0.0, 1e-12 * cap);
    EXPECT_NEAR(fy, 0.0, 1e-6 * cap);
    const double stick = k * u * dt * (step + 1);
    if (stick < 0.99 * cap) {
      worst_stick = std::max(worst_stick, std::abs(-fx - stick) / stick);  // stick: the spring
    } else if (stick > 1.5 * cap) {
      worst_slide = std::max(worst_slide, std::abs(-fx - cap) / cap);  // sliding: mu N
      if (first_sliding < 0) first_sliding = step;
    }
  }
  ASSERT_GE(first_sliding, 0);
  EXPECT_GT(first_sliding, 20);  // enough steps of stick to see the spring
  EXPECT_LT(worst_stick, 1e-6);
  EXPECT_LT(worst_slide, 1e-6);
  record("worst_stick_residual", worst_stick);
  record("worst_slide_residual", worst_slide);
  // Reversing the motion unloads the springs through zero to -mu N.
  c.move({-u, 0, 0, -u, 0, 0, -u, 0, 0, -u, 0, 0}, {});
  for (int step = 0; step < 800; ++step) c.run();
  double fx = 0.0;
  for (int n = 0; n < 4; ++n) fx += c.last.tangential[3 * n];
  EXPECT_NEAR(fx, cap, 1e-6 * cap);
  record("stick_steps", first_sliding);
  record("cap_N", cap);
}

// The slip rate is taken at each face's centre of pressure, where its normal force acts: C spins
// about the z axis through o, T is at rest. C's top face (way C on T, face 0: C's apex is node 0)
// has its centre of pressure at sum_i f_i x_i / sum_i f_i over its nodes' normal forces; T's base
// (way T on C, its face 3) is in C's potential 4 d / D everywhere, its centre of pressure its
// centroid. The target moves relative to the face at v_target - v_face there.
TEST(ContactForces3, SlipRateIsTakenAtTheCentreOfPressure) {
  Pressed q;
  const double omega = 3.0, dt = 1e-6, p = 2e9;
  const Eigen::Vector3d o(0.7, -0.4, 0.0);
  const Tet c = q.contactor(), t = q.target();
  Tet vc{};
  for (int n = 0; n < 4; ++n) {
    const auto k = static_cast<std::size_t>(3 * n);
    vc[k] = -omega * (c[k + 1] - o[1]);
    vc[k + 1] = omega * (c[k] - o[0]);
  }
  OneCouple pass(p, 0.3, 1.0, dt);
  pass.place(c, t);
  pass.move(vc, {});
  pass.run();
  double fc[12] = {}, ft[12] = {};
  potentialForce3(c.data(), t.data(), p, fc, ft);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double total = 0.0;
  for (int n = 1; n < 4; ++n) {
    const auto k = static_cast<std::size_t>(3 * n);
    centre += fc[3 * n + 2] * Eigen::Vector3d(c[k], c[k + 1], c[k + 2]);
    total += fc[3 * n + 2];
  }
  centre /= total;
  // way C on T: the target (at rest) relative to the face moving at omega z x (centre - o)
  const Eigen::Vector3d top = -omega * Eigen::Vector3d::UnitZ().cross(centre - o) * dt;
  // way T on C: the target C at T's base centroid relative to the face at rest
  const Eigen::Vector3d base_centre(q.L / 3.0, q.L / 3.0, 0.0);
  const Eigen::Vector3d base = omega * Eigen::Vector3d::UnitZ().cross(base_centre - o) * dt;
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(pass.last.slip[d], top[d], 1e-12 * top.norm());
    EXPECT_NEAR(pass.last.slip[12 + 9 + d], base[d], 1e-9 * base.norm());
  }
  EXPECT_GT(std::abs(centre[0] - q.L / 3.0), 1e-3);  // not the section's centroid
}

TEST(ContactForces3, NoFrictionCoefficientNoTangentialForce) {
  Pressed q;
  OneCouple c(2e9, 0.0, 0.5, 0.01);
  c.place(q.contactor(), q.target());
  c.move({1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0}, {0, 0.5, 0, 0, 0.5, 0, 0, 0.5, 0, 0, 0.5, 0});
  for (int step = 0; step < 5; ++step) c.run();
  EXPECT_GT(sumAbs(c.last.normal, 24), 0.0);
  EXPECT_EQ(sumAbs(c.last.tangential, 24), 0.0);
  EXPECT_EQ(sumAbs(c.last.slip, 24), 0.0);
}

// ---- a bounce
// One dof: a tetrahedron moved rigidly along z onto a fixed one at speed v0 (a corner first, then
// an edge and faces as it sinks in), by central differences with the z force of the couple pass.
// The contact is the gradient of E_ab + E_ba, so it returns the kinetic energy: the speed after the
// bounce is v0 up to the integrator's O((omega dt)^2).
TEST(ContactForces3, ADroppedTetrahedronBouncesBackWithItsSpeed) {
  const Tet fixed = oriented({0, 0, 0, 1.0, 0.1, 0, 0.2, 0.9, -0.1, 0.4, 0.3, 0.8});
  const Tet start = transformed(oriented({0, 0, 0, 0.9, 0, 0.1, 0.1, 0.8, 0, 0.3, 0.2, -0.7}),
                                rotation(0.3, -0.2, 0.5), Eigen::Vector3d(0.2, 0.2, 1.4));
  const double mass = 1.0, p = 50.0, v0 = 1.0, dt = 1e-4;
  OneCouple c(p, 0.0, 1.0, dt);
  double z = 0.0, v = -v0;
  auto tetAt = [&](double dz) {
    Tet t = start;
    for (int n = 0; n < 4; ++n) t[static_cast<std::size_t>(3 * n + 2)] += dz;
    return t;
  };
  // Start just clear of it.
  double lowest = 1e300, highest_fixed = -1e300;
  for (int n = 0; n < 4; ++n) {
    lowest = std::min(lowest, start[static_cast<std::size_t>(3 * n + 2)]);
    highest_fixed = std::max(highest_fixed, fixed[static_cast<std::size_t>(3 * n + 2)]);
  }
  z = highest_fixed - lowest + 0.01;
  const double e0 = 0.5 * mass * v0 * v0;
  double worst_balance = 0.0, deepest = 0.0;
  bool touched = false;
  int steps = 0;
  for (; steps < 400000; ++steps) {
    const Tet now = tetAt(z);
    c.place(now, fixed);
    const CoupleForces3& f = c.run();
    double fz = 0.0;
    for (int n = 0; n < 4; ++n) fz += f.normal[3 * n + 2];
    const double v_new = v + dt * fz / mass;
    if (!c.idle) {
      touched = true;
      const double stored = coupleEnergy(now, fixed, p);
      deepest = std::max(deepest, stored);
      const double kinetic = 0.5 * mass * (0.5 * (v + v_new)) * (0.5 * (v + v_new));
      worst_balance = std::max(worst_balance, std::abs(kinetic + stored - e0) / e0);
    }
    v = v_new;
    z += dt * v;
    if (touched && c.idle && v > 0.0) break;
  }
  ASSERT_TRUE(touched);
  EXPECT_GT(deepest, 0.5 * e0);  // the bounce stored most of the energy: a real test
  EXPECT_NEAR(v, v0, 1e-3 * v0);
  EXPECT_LT(worst_balance, 1e-3);
  record("speed_after_bounce_relative_error", std::abs(v - v0) / v0);
  record("worst_energy_balance", worst_balance);
  record("contact_steps", steps);
}

// ---- threads
TEST(ContactForces3, ResultsDoNotDependOnTheThreadCount) {
  // More couples than the parallel threshold, so that 2 threads do split the pass.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int pairs = 3000;
  std::vector<double> x, v;
  std::vector<std::int32_t> nodes;
  std::vector<Couple> couples;
  for (int q = 0; q < pairs; ++q) {
    Tet a, b;
    randomPair(rng, a, b);
    x.insert(x.end(), a.begin(), a.end());
    x.insert(x.end(), b.begin(), b.end());
    for (int k = 0; k < 8; ++k) nodes.push_back(8 * q + k);
    couples.push_back({2 * q, 2 * q + 1});
  }
  for (std::size_t k = 0; k < x.size(); ++k) v.push_back(unit(rng));
  ASSERT_GE(couples.size(), kParallelThreshold);
  std::vector<double> penalty(2 * pairs, 1e9);
  ContactParams params;
  params.penalty = penalty;
  params.friction = 0.4;
  params.dt = 1e-2;
  std::vector<CoupleHistory3> h1(pairs), h2(pairs);
  ActingCouples3 a1, a2, last1, last2;
  const int threads = omp_get_max_threads();
  PhaseTimers timers;
  // Three passes, each starting from the slips of the one before.
  omp_set_num_threads(1);
  for (int s = 0; s < 3; ++s) {
    std::swap(a1, last1);
    computeContactForces3(params, x, v, nodes, couples, h1, last1, a1, &timers);
  }
  omp_set_num_threads(2);
  for (int s = 0; s < 3; ++s) {
    std::swap(a2, last2);
    computeContactForces3(params, x, v, nodes, couples, h2, last2, a2);
  }
  omp_set_num_threads(threads);
  std::vector<std::pair<std::int32_t, CoupleForces3>> l1, l2;
  a1.forEach([&](std::int32_t c, const CoupleForces3& f) { l1.emplace_back(c, f); });
  a2.forEach([&](std::int32_t c, const CoupleForces3& f) { l2.emplace_back(c, f); });
  ASSERT_EQ(l1.size(), l2.size());
  EXPECT_GT(l1.size(), 1000u);
  for (std::size_t k = 0; k < l1.size(); ++k) {
    ASSERT_EQ(l1[k].first, l2[k].first);
    ASSERT_EQ(0, std::memcmp(&l1[k].second, &l2[k].second, sizeof(CoupleForces3)));
  }
  for (int q = 0; q < pairs; ++q)
    ASSERT_EQ(h1[static_cast<std::size_t>(q)].apart_until,
              h2[static_cast<std::size_t>(q)].apart_until);
  // Each couple found its own slip in the last pass's blocks: the same bits as the couple alone.
  std::size_t compared = 0;
  for (std::size_t k = 0; k < l1.size(); k += 37) {
    const auto q = static_cast<std::size_t>(l1[k].first);
    OneCouple alone(1e9, params.friction, params.tangential_penalty_ratio, params.dt);
    std::copy_n(x.begin() + static_cast<std::ptrdiff_t>(24 * q), 24, alone.x.begin());
    std::copy_n(v.begin() + static_cast<std::ptrdiff_t>(24 * q), 24, alone.v.begin());
    for (int s = 0; s < 3; ++s) alone.run();
    ASSERT_FALSE(alone.idle);
    ASSERT_EQ(0, std::memcmp(&alone.last, &l1[k].second, sizeof(CoupleForces3))) << q;
    compared += sumAbs(alone.last.slip, 24) > 0.0;
  }
  EXPECT_GT(compared, 10u);
  ASSERT_EQ(timers.entries().count("contact_forces_3d"), 1u);
  EXPECT_EQ(timers.entries().at("contact_forces_3d").launches, 3u);
}

// A couple found apart is skipped while the motion since cannot have closed the gap between its
// boxes: along an approach, a slide and a parting, every pass gives the bits of evaluating it in
// full, and most passes while apart are skipped.
TEST(ContactForces3, ApartCouplesAreSkippedOnlyWhileTheGapCannotHaveClosed) {
  const Tet fixed = oriented({0, 0, 0, 1.0, 0.1, 0, 0.2, 0.9, -0.1, 0.4, 0.3, 0.8});
  const Tet mover = oriented({0, 0, 0, 0.9, 0, 0.1, 0.1, 0.8, 0, 0.3, 0.2, -0.7});
  OneCouple skipping(1e9, 0.3, 1.0, 1e-3), full(1e9, 0.3, 1.0, 1e-3);
  int skipped = 0, touching = 0;
  for (int step = 0; step < 900; ++step) {
    const double s = step < 400 ? step / 400.0 : (step < 500 ? 1.0 : 1.0 - (step - 500) / 400.0);
    const double slide = step < 400 ? 0.0 : (step < 500 ? (step - 400) * 1e-3 : 0.1);
    const Tet t =
        transformed(mover, rotation(0.2, 0.1, slide), Eigen::Vector3d(0.2 + slide, 0.2, 2.0 - s));
    skipping.place(t, fixed);
    full.place(t, fixed);
    skipping.move({0, 0, -1, 0, 0, -1, 0, 0, -1, 0, 0, -1}, {});
    full.move({0, 0, -1, 0, 0, -1, 0, 0, -1, 0, 0, -1}, {});
    const bool would_skip = skipping.params.motion < skipping.history[0].apart_until;
    full.history[0].apart_until = 0.0;
    const CoupleForces3& f = skipping.run();
    const CoupleForces3& g = full.run();
    skipped += would_skip;
    ASSERT_EQ(skipping.idle, full.idle);
    touching += !full.idle;
    EXPECT_EQ(0, std::memcmp(&f, &g, sizeof f));  // forces and slips
  }
  EXPECT_GT(touching, 100);
  EXPECT_GT(skipped, 200);
}

TEST(ContactForces3, RemapKeepsMarkAndSlipOfSurvivingCouples) {
  const std::vector<Couple> old_couples{{0, 1}, {0, 4}, {2, 3}, {5, 9}};
  std::vector<CoupleHistory3> old_history(4);
  for (int c = 0; c < 4; ++c) old_history[static_cast<std::size_t>(c)].apart_until = 10.0 + c;
  // The last pass found old couples 1, 2 and 3 acting, in two of its blocks.
  ActingCouples3 acting;
  auto act = [&](std::size_t block, std::int32_t c) {
    CoupleForces3 f{};
    for (int k = 0; k < 24; ++k) {
      f.normal[k] = 1000.0 * c + k;
      f.slip[k] = 100.0 * c + k;
    }
    acting.couple[block].push_back(c);
    acting.forces[block].push_back(f);
  };
  act(0, 1);
  act(0, 2);
  act(3, 3);
  const std::vector<Couple> new_couples{{0, 2}, {0, 4}, {1, 7}, {5, 9}, {6, 8}};
  std::vector<Couple> couples = old_couples;
  std::vector<CoupleHistory3> history = old_history;
  remapHistory(couples, history, acting, new_couples);
  ASSERT_EQ(history.size(), new_couples.size());
  const double marks[5] = {0.0, 11.0, 0.0, 13.0, 0.0};
  for (std::size_t c = 0; c < 5; ++c) EXPECT_EQ(history[c].apart_until, marks[c]) << c;
  // {0, 4} is couple 1 still, {5, 9} now 3; {2, 3} is gone with its slip.
  std::vector<std::pair<std::int32_t, double>> listed;
  acting.forEach([&](std::int32_t c, const CoupleForces3& f) {
    listed.emplace_back(c, f.slip[5]);
    EXPECT_EQ(f.normal[5], 10.0 * f.slip[5] - 45.0);  // the record moved whole
  });
  const std::vector<std::pair<std::int32_t, double>> expected{{1, 105.0}, {3, 305.0}};
  EXPECT_EQ(listed, expected);
  std::vector<Couple> mismatched = old_couples;
  std::vector<CoupleHistory3> short_history(3);
  ActingCouples3 none;
  EXPECT_THROW(remapHistory(mismatched, short_history, none, new_couples), std::invalid_argument);
  ActingCouples3 stale;
  stale.couple[0].push_back(7);
  stale.forces[0].push_back(CoupleForces3{});
  std::vector<Couple> again = old_couples;
  std::vector<CoupleHistory3> again_history(4);
  EXPECT_THROW(remapHistory(again, again_history, stale, new_couples), std::invalid_argument);
}

TEST(ContactForces3, InsertedCouplesKeepTheListSortedAndActingCouplesTheirs) {
  std::vector<Couple> couples{{0, 4}, {2, 3}, {5, 9}};
  std::vector<CoupleHistory3> history(3);
  for (int c = 0; c < 3; ++c) history[static_cast<std::size_t>(c)].apart_until = 10.0 + c;
  ActingCouples3 acting;
  for (std::int32_t c : {0, 2}) {
    CoupleForces3 f{};
    f.slip[0] = 100.0 + c;
    acting.couple[c == 0 ? 0 : 5].push_back(c);
    acting.forces[c == 0 ? 0 : 5].push_back(f);
  }
  const std::vector<Couple> added{{0, 1}, {1, 7}, {6, 8}};
  insertCouples(couples, history, acting, added);
  // The same list and histories as remapHistory onto the union gives.
  const std::vector<Couple> expected{{0, 1}, {0, 4}, {1, 7}, {2, 3}, {5, 9}, {6, 8}};
  EXPECT_EQ(couples, expected);
  const double marks[6] = {0.0, 10.0, 0.0, 11.0, 12.0, 0.0};
  for (std::size_t c = 0; c < 6; ++c) EXPECT_EQ(history[c].apart_until, marks[c]) << c;
  std::vector<std::pair<std::int32_t, double>> listed;
  acting.forEach(
      [&](std::int32_t c, const CoupleForces3& f) { listed.emplace_back(c, f.slip[0]); });
  const std::vector<std::pair<std::int32_t, double>> at{{1, 100.0}, {4, 102.0}};
  EXPECT_EQ(listed, at);
  // A couple listed already is refused, and nothing changes.
  const std::vector<Couple> again{{0, 2}, {2, 3}};
  EXPECT_THROW(insertCouples(couples, history, acting, again), std::logic_error);
  EXPECT_EQ(couples, expected);
  EXPECT_EQ(history.size(), 6u);
  std::vector<CoupleHistory3> short_history(2);
  EXPECT_THROW(insertCouples(couples, short_history, acting, added), std::invalid_argument);
}

// ---- the contact's stable step
// omega_max of M^-1 K for the contact stiffness alone (K from central differences of the couple
// pass's normal forces, the Hessian of the couple energies), lumped masses m, by power iteration on
// M^-1/2 K M^-1/2.
double contactOmega(const std::vector<double>& x0, const std::vector<std::int32_t>& tets,
                    const std::vector<Couple>& couples, const std::vector<double>& mass, double p) {
  const std::size_t dofs = x0.size();
  std::vector<double> penalty(tets.size() / 4, p);
  ContactParams params;
  params.penalty = penalty;
  std::vector<CoupleHistory3> history(couples.size());
  ActingCouples3 acting;
  auto force = [&](const std::vector<double>& x) {
    std::vector<double> f(dofs, 0.0), zero(dofs, 0.0);
    for (auto& h : history) h = CoupleHistory3{};
    computeContactForces3(params, x, zero, tets, couples, history, ActingCouples3{}, acting);
    acting.forEach([&](std::int32_t c, const CoupleForces3& cf) {
      const Couple& cp = couples[static_cast<std::size_t>(c)];
      const std::int32_t e[2] = {cp.first, cp.second};
      for (int side = 0; side < 2; ++side)
        for (int k = 0; k < 4; ++k)
          for (int d = 0; d < 3; ++d)
            f[3 * static_cast<std::size_t>(tets[static_cast<std::size_t>(4 * e[side] + k)]) +
              static_cast<std::size_t>(d)] += cf.normal[12 * side + 3 * k + d];
    });
    return f;
  };
  std::vector<double> u(dofs);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (double& value : u) value = unit(rng);
  double lambda = 0.0;
  const double eps = 1e-9;
  for (int it = 0; it < 300; ++it) {
    double norm = 0.0;
    for (double value : u) norm += value * value;
    norm = std::sqrt(norm);
    for (double& value : u) value /= norm;
    std::vector<double> xp = x0, xm = x0;
    for (std::size_t k = 0; k < dofs; ++k) {
      const double s = u[k] / std::sqrt(mass[k / 3]);
      xp[k] += eps * s, xm[k] -= eps * s;
    }
    const auto fp = force(xp), fm = force(xm);
    lambda = 0.0;
    for (std::size_t k = 0; k < dofs; ++k) {
      const double ku = -(fp[k] - fm[k]) / (2 * eps) / std::sqrt(mass[k / 3]);
      lambda += u[k] * ku;
      u[k] = ku;
    }
  }
  return std::sqrt(lambda);
}

// Two bodies pressed by d into each other; nodes of a first, then of b, and the couples of every
// pair across the two whose boxes overlap.
struct TwoBodies {
  std::vector<double> x, mass;
  std::vector<std::int32_t> tets;
  std::vector<Couple> couples;
};
void addBody(TwoBodies& s, const std::vector<double>& x0, const std::vector<std::int32_t>& tets,
             double density) {
  const auto base = static_cast<std::int32_t>(s.x.size() / 3);
  s.x.insert(s.x.end(), x0.begin(), x0.end());
  s.mass.resize(s.x.size() / 3, 0.0);
  for (std::size_t e = 0; e < tets.size() / 4; ++e) {
    Tet t;
    for (int k = 0; k < 4; ++k)
      for (int d = 0; d < 3; ++d)
        t[static_cast<std::size_t>(3 * k + d)] =
            x0[3 * static_cast<std::size_t>(tets[4 * e + static_cast<std::size_t>(k)]) +
               static_cast<std::size_t>(d)];
    for (int k = 0; k < 4; ++k) {
      const std::int32_t node = base + tets[4 * e + static_cast<std::size_t>(k)];
      s.tets.push_back(node);
      s.mass[static_cast<std::size_t>(node)] += density * sixVolume(t) / 24.0;
    }
  }
}
void pairAcross(TwoBodies& s, std::size_t first_of_second) {
  auto box = [&](std::size_t e, int d, bool hi) {
    double v = hi ? -1e300 : 1e300;
    for (int k = 0; k < 4; ++k) {
      const double c =
          s.x[3 * static_cast<std::size_t>(s.tets[4 * e + static_cast<std::size_t>(k)]) +
              static_cast<std::size_t>(d)];
      v = hi ? std::max(v, c) : std::min(v, c);
    }
    return v;
  };
  const std::size_t n = s.tets.size() / 4;
  for (std::size_t a = 0; a < first_of_second; ++a)
    for (std::size_t b = first_of_second; b < n; ++b) {
      bool overlap = true;
      for (int d = 0; d < 3; ++d)
        overlap =
            overlap && box(a, d, false) < box(b, d, true) && box(b, d, false) < box(a, d, true);
      if (overlap)
        s.couples.push_back({static_cast<std::int32_t>(a), static_cast<std::int32_t>(b)});
    }
}

TEST(ContactForces3, TwoRegularTetrahedraFaceToFaceRingAtTheClosedFormOmega) {
  // Face to face, faces parallel, pressed by d << H: per way each face's nodes see the stiffness
  // (4 p / H) int N_i N_j dA, whose uniform mode has 4 p A / (3 H) per node; both ways, relative
  // to the other face's equal masses rho V / 4 = rho A H / 12: omega^2 = 64 p / (rho H^2).
  const double a = 1.0, p = 1e9, rho = 2500.0, d = 1e-4;
  const double r = a / std::sqrt(3.0), hgt = a * std::sqrt(2.0 / 3.0);
  Tet below, above;
  for (int k = 0; k < 3; ++k) {
    const double angle = 2.0 * M_PI * k / 3.0;
    for (Tet* t : {&below, &above}) {
      (*t)[static_cast<std::size_t>(3 * k)] = r * std::cos(angle);
      (*t)[static_cast<std::size_t>(3 * k + 1)] = r * std::sin(angle);
    }
    below[static_cast<std::size_t>(3 * k + 2)] = 0.0;
    above[static_cast<std::size_t>(3 * k + 2)] = -d;
  }
  below[9] = below[10] = 0.0, below[11] = -hgt;
  above[9] = above[10] = 0.0, above[11] = hgt - d;
  below = oriented(below), above = oriented(above);
  TwoBodies s;
  addBody(s, std::vector<double>(below.begin(), below.end()), {0, 1, 2, 3}, rho);
  addBody(s, std::vector<double>(above.begin(), above.end()), {0, 1, 2, 3}, rho);
  s.couples.push_back({0, 1});
  const double omega = contactOmega(s.x, s.tets, s.couples, s.mass, p);
  const double expected = std::sqrt(64.0 * p / (rho * hgt * hgt));
  EXPECT_NEAR(omega, expected, 0.01 * expected);
  // The surface element bound 4 (2 / h) sqrt(p / rho), h = H for a regular tetrahedron, is this
  // closed form: it holds, and is tight (sqrt(8) instead of 4 would be exceeded by sqrt(2)).
  const double bound = contactOmega3(below.data(), p, rho);
  EXPECT_NEAR(bound, kContactOmegaFactor3 * 2.0 / hgt * std::sqrt(p / rho), 1e-12 * bound);
  EXPECT_LT(omega, bound);
  EXPECT_GT(omega, 0.99 * bound);
  Tet flat = below;
  flat[11] = 0.0;
  EXPECT_EQ(contactOmega3(flat.data(), p, rho), std::numeric_limits<double>::infinity());
  EXPECT_EQ(contactOmega3(below.data(), 0.0, rho), 0.0);
  record("free_pair_omega_over_bound", omega / bound);
}

TEST(ContactForces3, MeshedBlocksInFlatContactRingBelowTheStepBound) {
  // Two blocks of Kuhn tetrahedra (cube side a), the top one pressed d into the bottom one.
  const double a = 1.0, p = 1e9, rho = 2500.0, d = 1e-4;
  const int n = 3;
  const TetMesh bottom = structuredBoxMesh({n, n, 1}, {n * a, n * a, a});
  TetMesh top = structuredBoxMesh({n, n, 1}, {n * a, n * a, a}, 0.1, 7);
  for (std::size_t k = 0; k < top.x0.size(); k += 3) {
    top.x0[k] += 0.3 * a;  // offset, so that no node sits on a node
    top.x0[k + 1] += 0.2 * a;
    top.x0[k + 2] += a - d;
  }
  TwoBodies s;
  addBody(s, bottom.x0, bottom.tets, rho);
  addBody(s, top.x0, top.tets, rho);
  pairAcross(s, bottom.tets.size() / 4);
  ASSERT_GT(s.couples.size(), 50u);
  const double omega = contactOmega(s.x, s.tets, s.couples, s.mass, p);
  double bound = 0.0;
  for (std::size_t e = 0; e < s.tets.size() / 4; ++e) {
    Tet t;
    for (int k = 0; k < 4; ++k)
      for (int q = 0; q < 3; ++q)
        t[static_cast<std::size_t>(3 * k + q)] =
            s.x[3 * static_cast<std::size_t>(s.tets[4 * e + static_cast<std::size_t>(k)]) +
                static_cast<std::size_t>(q)];
    bound = std::max(bound, contactOmega3(t.data(), p, rho));
  }
  record("meshed_omega_over_bound", omega / bound);
  // The mesh's surface nodes carry more mass than a free element's: well below the bound.
  EXPECT_LT(omega, bound);
  EXPECT_GT(omega, 0.2 * bound);
}

}  // namespace
}  // namespace fdem::solver
