// Munjiza's distributed-potential contact between tetrahedra (PHYSICS.md section 5): each contactor
// face clipped by the target and its piecewise-linear potential integrated exactly, both ways.
#include "fdem/solver/contact/forces3d.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>

namespace fdem::solver {
namespace {

// Face k of a tetrahedron is the one opposite node k, its nodes in the order whose
// (x1 - x0) x (x2 - x0) points out of a positively oriented tetrahedron.
constexpr int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

// A convex polygon cut by a plane gains one vertex at most: a face triangle clipped by the 4
// target faces and then by the 3 planes of a sub-tetrahedron has 10 at most. The rest is a margin
// for round-off, which can make a polygon very slightly non-convex.
constexpr int kMaxVertices = 16;

inline double dot(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline void cross(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}

// One tetrahedron's geometry as both ways of a couple read it.
struct Shape {
  const double* x;      // m, 4 corners x 3
  double normal[4][3];  // m^2, face k outward, |normal| = twice its area
  double six_volume;    // m^3
  double centroid[3];   // m
};

// False for a flat or inverted tetrahedron (no potential: it takes part in no contact).
bool shapeOf(const double* x, Shape& s) {
  s.x = x;
  for (int k = 0; k < 4; ++k) {
    const double* a = x + 3 * kFace[k][0];
    const double* b = x + 3 * kFace[k][1];
    const double* c = x + 3 * kFace[k][2];
    const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    cross(e1, e2, s.normal[k]);
  }
  const double e3[3] = {x[9] - x[0], x[10] - x[1], x[11] - x[2]};
  s.six_volume = -dot(s.normal[3], e3);  // face 3 is (0, 2, 1): its normal is -(e1 x e2)
  for (int d = 0; d < 3; ++d) s.centroid[d] = 0.25 * (x[d] + x[3 + d] + x[6 + d] + x[9 + d]);
  return s.six_volume > 0.0;
}

// lambda[node][k]: the barycentric coordinates in target t of the 4 corners of c, each from its
// own face's plane (so that a corner on a target face's plane gets exactly zero). False when a
// target face's plane has all of c on its outer side (lambda_k <= 0 at the 4 corners): then c and
// t touch at most on that plane, where the potentials are zero both ways.
bool coordinatesIn(const Shape& t, const double* c, double lambda[4][4]) {
  for (int node = 0; node < 4; ++node) {
    const double* p = c + 3 * node;
    for (int k = 0; k < 4; ++k) {
      const double* a = t.x + 3 * kFace[k][0];
      const double r[3] = {a[0] - p[0], a[1] - p[1], a[2] - p[2]};
      lambda[node][k] = dot(t.normal[k], r);
    }
  }
  for (int k = 0; k < 4; ++k)
    if (lambda[0][k] <= 0.0 && lambda[1][k] <= 0.0 && lambda[2][k] <= 0.0 && lambda[3][k] <= 0.0)
      return false;
  const double inv = 1.0 / t.six_volume;
  for (int node = 0; node < 4; ++node)
    for (int k = 0; k < 4; ++k) lambda[node][k] *= inv;
  return true;
}

// A vertex of a clipped contactor face: the target's barycentric coordinates there and the face's
// 3 shape functions (n[1], n[2] are the face's parametric coordinates, with area 1/2).
struct Vertex {
  double l[4];
  double n[3];
};

// Keeps the part of the convex polygon in[0, count) where value(v) >= 0 (value affine), in out;
// returns its vertex count. A new vertex on the cut gets exactly zero in coordinate `exact` (the
// clip lambda_exact >= 0), or none (-1).
template <class Value>
int clipPolygon(const Vertex* in, int count, Value&& value, int exact, Vertex* out) {
  double g[kMaxVertices];
  for (int a = 0; a < count; ++a) g[a] = value(in[a]);
  int m = 0;
  for (int a = 0; a < count && m < kMaxVertices; ++a) {
    const int b = a + 1 == count ? 0 : a + 1;
    if (g[a] >= 0.0) out[m++] = in[a];
    if (m < kMaxVertices && ((g[a] > 0.0 && g[b] < 0.0) || (g[a] < 0.0 && g[b] > 0.0))) {
      const double s = g[a] / (g[a] - g[b]);
      Vertex& v = out[m++];
      for (int k = 0; k < 4; ++k) v.l[k] = in[a].l[k] + s * (in[b].l[k] - in[a].l[k]);
      for (int i = 0; i < 3; ++i) v.n[i] = in[a].n[i] + s * (in[b].n[i] - in[a].n[i]);
      if (exact >= 0) v.l[exact] = 0.0;
    }
  }
  return m;
}

// Twice the parametric area of the triangle (a, b, c) of a face.
inline double twiceArea(const Vertex& a, const Vertex& b, const Vertex& c) {
  return (b.n[1] - a.n[1]) * (c.n[2] - a.n[2]) - (b.n[2] - a.n[2]) * (c.n[1] - a.n[1]);
}

// Adds to in[i] the integrals of phi N_i over the polygon p[0, count), on which phi = 4 lambda_m
// (one sub-tetrahedron of the target), in parametric area; and to area its parametric area. A
// fan of triangles, each integrated exactly for the product of two linear functions:
// int f g = A / 12 (sum_a f_a g_a + sum_a f_a sum_a g_a).
void integrateRegion(const Vertex* p, int count, int m, double in[3], double& area) {
  const double phi0 = 4.0 * std::max(0.0, p[0].l[m]);  // round-off negatives on the boundary
  double phi1 = 4.0 * std::max(0.0, p[1].l[m]);
  for (int a = 1; a + 1 < count; ++a) {
    const Vertex& v1 = p[a];
    const Vertex& v2 = p[a + 1];
    const double phi2 = 4.0 * std::max(0.0, v2.l[m]);
    const double twice = twiceArea(p[0], v1, v2);
    const double w = twice / 24.0;
    const double sum = phi0 + phi1 + phi2;
    for (int i = 0; i < 3; ++i)
      in[i] += w * (phi0 * p[0].n[i] + phi1 * v1.n[i] + phi2 * v2.n[i] +
                    sum * (p[0].n[i] + v1.n[i] + v2.n[i]));
    area += 0.5 * twice;
    phi1 = phi2;
  }
}

int smallestCoordinate(const double l[4]) {
  int m = 0;
  for (int k = 1; k < 4; ++k)
    if (l[k] < l[m]) m = k;
  return m;
}

// The integrals of phi_t N_i over the clipped face p[0, count): phi_t = 4 min_k lambda_k is
// linear on each of the target's 4 sub-tetrahedra (centroid and face m, where lambda_m is the
// smallest), so the polygon is cut into its parts in each and every part integrated exactly.
// region_area[m]: the parametric area of the part in sub-tetrahedron m.
void integrateFace(const Vertex* p, int count, double in[3], double region_area[4]) {
  // All vertices in one sub-tetrahedron: the polygon is in it (both are convex).
  const int first = smallestCoordinate(p[0].l);
  bool one_region = true;
  for (int a = 1; a < count && one_region; ++a)
    for (int k = 0; k < 4; ++k)
      if (p[a].l[k] < p[a].l[first]) one_region = false;
  if (one_region) {
    integrateRegion(p, count, first, in, region_area[first]);
    return;
  }
  Vertex buffer[2][kMaxVertices];
  for (int m = 0; m < 4; ++m) {
    // The part where lambda_m <= lambda_j for every j: empty when some lambda_j is smaller at
    // every vertex.
    bool empty = false;
    for (int j = 0; j < 4 && !empty; ++j) {
      if (j == m) continue;
      bool below = true;
      for (int a = 0; a < count && below; ++a) below = p[a].l[j] < p[a].l[m];
      empty = below;
    }
    if (empty) continue;
    const Vertex* part = p;
    int n = count;
    int next = 0;
    for (int j = 0; j < 4 && n >= 3; ++j) {
      if (j == m) continue;
      bool holds = true;  // at every vertex: the plane cuts nothing off
      for (int q = 0; q < n && holds; ++q) holds = part[q].l[j] >= part[q].l[m];
      if (holds) continue;
      n = clipPolygon(
          part, n, [m, j](const Vertex& v) { return v.l[j] - v.l[m]; }, -1, buffer[next]);
      part = buffer[next];
      next ^= 1;
    }
    if (n >= 3) integrateRegion(part, n, m, in, region_area[m]);
  }
}

// One tetrahedron of a couple as one way writes it: its velocities (null without friction) and
// where its normal and tangential node forces are added (12 each).
struct Side {
  const double* v;
  double* normal;
  double* tangential;
};

struct Friction {
  double mu;     // Coulomb coefficient
  double ratio;  // p_t / p
  double dt;     // s
};

// What one way (contactor on target) gives besides its forces: sums over the contactor's faces
// in the target for the overlap's volume and the energy (see evaluatePair).
struct WaySums {
  double volume = 0.0;  // m^3, sum of (x_f - ref) . (2 A n)_f x (parametric area inside)
  double energy = 0.0;  // m^3, int over the faces inside of phi_t (x - centroid_t) . n dA
  bool inside = false;  // some contactor face has a part of positive area inside the target
};

// Contactor c on target t, lambda the target coordinates of c's corners (target_in_contactor the
// contactor coordinates of t's corners, the other way's lambda). Each face F of c inside
// t is pushed out along its outward normal n: node i of F gets -p int_F phi_t N_i n dA, the exact
// gradient of E = p int phi_t dV over c cap t with respect to c's corners (only F's part inside t
// moves the boundary of c cap t where phi_t is not zero). Target node k gets
// +p int_F lambda_k phi_t n dA (lambda_k = sum_i lambda_k(x_i) N_i on F), which with the
// -E grad lambda_k that evaluatePair adds is the exact gradient for t's corners too.
// slip: 12 (3 per face) or null for the normal part alone.
// ref: the point the volume sums are taken about, common to both ways; set here to a point of
// the first face found inside when `has_ref` is false (a point on the overlap keeps the sums of
// the order of its volume: about a far point they would cancel, for a large contactor).
WaySums contactorOnTarget(const Shape& cs, const Shape& ts, const Side& c, const Side& t,
                          const double lambda[4][4], const double target_in_contactor[4][4],
                          double ref[3], bool& has_ref, double penalty, const Friction* friction,
                          double* slip) {
  WaySums sums;
  double target_gradient[4] = {-1.0, -1.0, -1.0, -1.0};  // |grad phi_t| per sub-tet, when needed
  for (int f = 0; f < 4; ++f) {
    const int* node = kFace[f];
    double* face_slip = slip ? slip + 3 * f : nullptr;
    // Outside (or on) a target face's plane: no part inside, the potential zero on the plane.
    int clips = 0;
    bool outside = false;
    for (int k = 0; k < 4 && !outside; ++k) {
      const double a = lambda[node[0]][k], b = lambda[node[1]][k], g = lambda[node[2]][k];
      if (a <= 0.0 && b <= 0.0 && g <= 0.0)
        outside = true;
      else if (a < 0.0 || b < 0.0 || g < 0.0)
        clips |= 1 << k;
    }
    if (outside) {
      if (face_slip) face_slip[0] = face_slip[1] = face_slip[2] = 0.0;
      continue;
    }
    // The target wholly on the inner side of the face's plane: the plane, and so the face, misses
    // it. Free (the target's corners in the contactor are known) and it spares a third of the
    // clipping of faces that end with nothing inside (the ctest-size ball).
    if (target_in_contactor[0][f] > 0.0 && target_in_contactor[1][f] > 0.0 &&
        target_in_contactor[2][f] > 0.0 && target_in_contactor[3][f] > 0.0) {
      if (face_slip) face_slip[0] = face_slip[1] = face_slip[2] = 0.0;
      continue;
    }
    Vertex buffer[2][kMaxVertices];
    for (int i = 0; i < 3; ++i) {
      Vertex& v = buffer[0][i];
      for (int k = 0; k < 4; ++k) v.l[k] = lambda[node[i]][k];
      v.n[0] = v.n[1] = v.n[2] = 0.0;
      v.n[i] = 1.0;
    }
    const Vertex* poly = buffer[0];
    int count = 3;
    int next = 1;
    for (int k = 0; k < 4 && count >= 3; ++k) {
      if (!(clips & (1 << k))) continue;
      count = clipPolygon(
          poly, count, [k](const Vertex& v) { return v.l[k]; }, k, buffer[next]);
      poly = buffer[next];
      next ^= 1;
    }
    double area = 0.0;
    for (int a = 1; a + 1 < count; ++a) area += 0.5 * twiceArea(poly[0], poly[a], poly[a + 1]);
    if (count < 3 || !(area > 0.0)) {
      if (face_slip) face_slip[0] = face_slip[1] = face_slip[2] = 0.0;
      continue;
    }
    sums.inside = true;
    double in[3] = {0.0, 0.0, 0.0};
    double region_area[4] = {0.0, 0.0, 0.0, 0.0};
    integrateFace(poly, count, in, region_area);

    const double* x0 = cs.x + 3 * node[0];
    const double* x1 = cs.x + 3 * node[1];
    const double* x2 = cs.x + 3 * node[2];
    const double e1[3] = {x1[0] - x0[0], x1[1] - x0[1], x1[2] - x0[2]};
    const double e2[3] = {x2[0] - x0[0], x2[1] - x0[1], x2[2] - x0[2]};
    double an[3];  // outward, |an| = twice the face's area: dA = |an| d(parametric area)
    cross(e1, e2, an);
    for (int i = 0; i < 3; ++i) {
      const double force = penalty * in[i];
      for (int d = 0; d < 3; ++d) c.normal[3 * node[i] + d] -= force * an[d];
    }
    for (int k = 0; k < 4; ++k) {
      const double w = penalty * (lambda[node[0]][k] * in[0] + lambda[node[1]][k] * in[1] +
                                  lambda[node[2]][k] * in[2]);
      for (int d = 0; d < 3; ++d) t.normal[3 * k + d] += w * an[d];
    }
    if (!has_ref) {
      for (int d = 0; d < 3; ++d)
        ref[d] = poly[0].n[0] * x0[d] + poly[0].n[1] * x1[d] + poly[0].n[2] * x2[d];
      has_ref = true;
    }
    // (x - ref) . n is constant on the face's plane.
    const double to_ref[3] = {x0[0] - ref[0], x0[1] - ref[1], x0[2] - ref[2]};
    const double to_centroid[3] = {x0[0] - ts.centroid[0], x0[1] - ts.centroid[1],
                                   x0[2] - ts.centroid[2]};
    const double integral = in[0] + in[1] + in[2];  // int phi_t, parametric
    sums.volume += dot(to_ref, an) * area;
    sums.energy += dot(to_centroid, an) * integral;

    if (!face_slip) continue;
    if (!(friction->mu > 0.0) || !(friction->ratio > 0.0) || !(integral > 0.0)) {
      face_slip[0] = face_slip[1] = face_slip[2] = 0.0;
      continue;
    }
    // Face areas of the mesh's order: the norm cannot overflow or underflow.
    const double length = std::sqrt(dot(an, an));
    const double unit[3] = {an[0] / length, an[1] / length, an[2] / length};
    // The slip rate at the centre of pressure (where the face's normal force acts): weights
    // w_i = int phi N_i / int phi, target coordinates there lambda_k = sum_i w_i lambda_k(x_i).
    const double w[3] = {in[0] / integral, in[1] / integral, in[2] / integral};
    double at[4];
    for (int k = 0; k < 4; ++k)
      at[k] = w[0] * lambda[node[0]][k] + w[1] * lambda[node[1]][k] + w[2] * lambda[node[2]][k];
    double rel[3];
    for (int d = 0; d < 3; ++d) {
      rel[d] = 0.0;
      for (int k = 0; k < 4; ++k) rel[d] += at[k] * t.v[3 * k + d];
      for (int i = 0; i < 3; ++i) rel[d] -= w[i] * c.v[3 * node[i] + d];
    }
    // The slip stays in the face's plane as the face turns; the tangential relative velocity
    // adds to it (target moving along +s relative to the face drags the face along +s).
    const double rel_n = dot(rel, unit);
    const double slip_n = dot(face_slip, unit);
    for (int d = 0; d < 3; ++d)
      face_slip[d] += -slip_n * unit[d] + (rel[d] - rel_n * unit[d]) * friction->dt;
    // Tangential stiffness: p_t per unit area per unit of phi's depth, as the normal's:
    // k_t = p_t int |grad phi_t| dA over the part inside, |grad phi_t| = 4 / h_m in sub-tet m.
    double gradient_area = 0.0;
    for (int m = 0; m < 4; ++m) {
      if (!(region_area[m] > 0.0)) continue;
      if (target_gradient[m] < 0.0)
        target_gradient[m] = 4.0 * std::sqrt(dot(ts.normal[m], ts.normal[m])) / ts.six_volume;
      gradient_area += target_gradient[m] * region_area[m];
    }
    const double stiffness = friction->ratio * penalty * gradient_area * length;  // N/m
    const double cap = friction->mu * penalty * integral * length;  // N, mu x the normal force
    double tangential[3] = {stiffness * face_slip[0], stiffness * face_slip[1],
                            stiffness * face_slip[2]};
    const double size = std::sqrt(dot(tangential, tangential));
    if (size > cap) {
      const double scale = cap / size;
      for (int d = 0; d < 3; ++d) {
        tangential[d] *= scale;
        face_slip[d] = tangential[d] / stiffness;
      }
    }
    for (int i = 0; i < 3; ++i)
      for (int d = 0; d < 3; ++d) c.tangential[3 * node[i] + d] += w[i] * tangential[d];
    for (int k = 0; k < 4; ++k)
      for (int d = 0; d < 3; ++d) t.tangential[3 * k + d] -= at[k] * tangential[d];
  }
  return sums;
}

enum class PairContact {
  kSeparated,  // a face plane of one has all of the other on its outer side: nothing added
  kNone,       // no face of either has a part inside the other (or one is flat): nothing added
  kActing,     // forces added
};

// The two tetrahedra's geometry and each one's corners in the other, which both ways read.
struct PairGeometry {
  Shape as, bs;
  double lambda_ab[4][4];  // a's corners in b
  double lambda_ba[4][4];  // b's corners in a
};

// kSeparated or kNone when the couple has no force, whatever its sides (nothing else is then
// read or written: most couples that are not apart end here); kActing when it may have one. A
// flat or inverted tetrahedron has no potential and takes part in no contact (kNone). The
// separating test of one way comes first, before the other's geometry: most couples that are not
// apart are neighbours across a crack or a contact surface, separated by a face's plane.
PairContact pairGeometry(const double* xa, const double* xb, PairGeometry& g) {
  if (!shapeOf(xb, g.bs)) return PairContact::kNone;
  if (!coordinatesIn(g.bs, xa, g.lambda_ab)) return PairContact::kSeparated;
  if (!shapeOf(xa, g.as)) return PairContact::kNone;
  if (!coordinatesIn(g.as, xb, g.lambda_ba)) return PairContact::kSeparated;
  return PairContact::kActing;
}

// Both ways of a couple that pairGeometry did not find without force: a on b (forces into
// a_contactor and b_target), then b on a (b_contactor and a_target). slip: 24 or null; energy
// (2, J, a on b then b on a) or null.
//
// The target's share of each way's gradient needs E = p int phi_t dV over the overlap O = a cap b,
// which comes from the faces already clipped: div(phi_t (x - x_t)) = 4 phi_t - 1 on each of t's
// sub-tetrahedra (phi_t = 4 lambda_m, 1 at the centroid x_t) and phi_t = 0 on t's faces, so
// 4 int_O phi_t = int_{dc cap t} phi_t (x - x_t) . n dA + vol(O), with
// vol(O) = 1/3 int_{dO} (x - ref) . n dA over both tetrahedra's faces inside the other.
PairContact evaluatePair(const PairGeometry& g, const Side& a_contactor, const Side& b_target,
                         const Side& b_contactor, const Side& a_target, double penalty,
                         const Friction* friction, double* slip, double* energy) {
  const Shape& as = g.as;
  const Shape& bs = g.bs;
  const auto& lambda_ab = g.lambda_ab;
  const auto& lambda_ba = g.lambda_ba;
  double ref[3] = {0.0, 0.0, 0.0};
  bool has_ref = false;
  const WaySums ab = contactorOnTarget(as, bs, a_contactor, b_target, lambda_ab, lambda_ba, ref,
                                       has_ref, penalty, friction, slip);
  const WaySums ba = contactorOnTarget(bs, as, b_contactor, a_target, lambda_ba, lambda_ab, ref,
                                       has_ref, penalty, friction, slip ? slip + 12 : nullptr);
  if (!ab.inside && !ba.inside) return PairContact::kNone;
  const double volume = (ab.volume + ba.volume) / 3.0;
  const double e_ab = 0.25 * penalty * (ab.energy + volume);
  const double e_ba = 0.25 * penalty * (ba.energy + volume);
  // -E grad lambda_k on the target's corners, grad lambda_k = -normal_k / (6 V).
  const double s_ab = e_ab / bs.six_volume;
  const double s_ba = e_ba / as.six_volume;
  for (int k = 0; k < 4; ++k) {
    for (int d = 0; d < 3; ++d) {
      b_target.normal[3 * k + d] += s_ab * bs.normal[k][d];
      a_target.normal[3 * k + d] += s_ba * as.normal[k][d];
    }
  }
  if (energy) {
    energy[0] = e_ab;
    energy[1] = e_ba;
  }
  return PairContact::kActing;
}

// Both ways of one couple with the normal part alone, for the exposed one-way functions.
PairContact normalPair(const double contactor[12], const double target[12], double penalty,
                       double f_contactor[12], double f_target[12], double energy[2]) {
  double unused[4][12] = {};
  const Side c{nullptr, f_contactor, unused[0]};
  const Side t{nullptr, f_target, unused[1]};
  const Side c_back{nullptr, unused[2], unused[0]};
  const Side t_back{nullptr, unused[3], unused[1]};
  PairGeometry geometry;
  const PairContact apart = pairGeometry(contactor, target, geometry);
  if (apart != PairContact::kActing) return apart;
  return evaluatePair(geometry, c, t, c_back, t_back, penalty, nullptr, nullptr, energy);
}

template <class History>
void remapInPlace(std::vector<Couple>& old_couples, std::vector<History>& history,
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
      history[n] = History{};
    }
  }
}

}  // namespace

namespace {

// Walks the last pass's acting couples in couple order, across its blocks, from a first couple
// index on: where each couple of a block of the new pass finds its slip.
class PreviousSlips {
 public:
  PreviousSlips(const ActingCouples3& previous, std::int32_t first) : previous_(previous) {
    for (block_ = 0; block_ < ActingCouples3::kBlocks; ++block_) {
      const std::vector<std::int32_t>& listed = previous_.couple[block_];
      if (listed.empty() || listed.back() < first) continue;
      at_ = static_cast<std::size_t>(std::lower_bound(listed.begin(), listed.end(), first) -
                                     listed.begin());
      return;
    }
  }
  // The slip couple c left, or null; c must not decrease from call to call.
  const double* slipOf(std::int32_t c) {
    while (block_ < ActingCouples3::kBlocks) {
      const std::vector<std::int32_t>& listed = previous_.couple[block_];
      if (at_ == listed.size()) {
        ++block_;
        at_ = 0;
        continue;
      }
      if (listed[at_] > c) return nullptr;
      if (listed[at_] == c) return previous_.forces[block_][at_].slip;
      ++at_;
    }
    return nullptr;
  }

 private:
  const ActingCouples3& previous_;
  std::size_t block_ = 0;
  std::size_t at_ = 0;
};

}  // namespace

void computeContactForces3(const ContactParams& p, std::span<const double> x,
                           std::span<const double> v, std::span<const std::int32_t> element_nodes,
                           std::span<const Couple> couples, std::span<CoupleHistory3> history,
                           const ActingCouples3& previous, ActingCouples3& acting,
                           PhaseTimers* timers) {
  if (&previous == &acting)
    throw std::invalid_argument(
        "computeContactForces3: the last pass's acting couples must not be the ones written");
  const bool with_friction = p.friction > 0.0 && p.tangential_penalty_ratio > 0.0;
  const Friction friction{p.friction, p.tangential_penalty_ratio, p.dt};
  // One couple: false when it has no force (`f` then unwritten).
  auto evaluate = [&](std::size_t c, const double* last_slip, CoupleForces3& f) -> bool {
    CoupleHistory3& h = history[c];
    // Boxes found apart by a gap the motion since cannot have closed (forces.cpp): one read.
    if (p.motion < h.apart_until) return false;
    const Couple& couple = couples[c];
    const std::int32_t element[2] = {couple.first, couple.second};
    auto gather = [&](std::span<const double> field, double out[2][12]) {
      for (int side = 0; side < 2; ++side) {
        for (int k = 0; k < 4; ++k) {
          const auto node = static_cast<std::size_t>(element_nodes[4 * element[side] + k]);
          for (int d = 0; d < 3; ++d) out[side][3 * k + d] = field[3 * node + d];
        }
      }
    };
    double xs[2][12];
    gather(x, xs);
    // Bounding boxes apart: no face of either is inside the other.
    double gap = 0.0;
    for (int d = 0; d < 3; ++d) {
      double lo[2], hi[2];
      for (int side = 0; side < 2; ++side) {
        lo[side] = std::min({xs[side][d], xs[side][3 + d], xs[side][6 + d], xs[side][9 + d]});
        hi[side] = std::max({xs[side][d], xs[side][3 + d], xs[side][6 + d], xs[side][9 + d]});
      }
      gap = std::max({gap, lo[1] - hi[0], lo[0] - hi[1]});
    }
    if (gap > 0.0) {
      // Each box face moves with a node, at most half the motion; half the gap is safe against
      // the rounding of x + dt v as well (forces.cpp).
      h.apart_until = p.motion + 0.49 * gap;
      return false;
    }
    PairGeometry geometry;
    if (pairGeometry(xs[0], xs[1], geometry) != PairContact::kActing) return false;
    double vs[2][12];
    if (with_friction) gather(v, vs);
    std::fill(std::begin(f.normal), std::end(f.normal), 0.0);
    std::fill(std::begin(f.tangential), std::end(f.tangential), 0.0);
    if (with_friction && last_slip != nullptr)
      std::copy(last_slip, last_slip + 24, f.slip);
    else
      std::fill(std::begin(f.slip), std::end(f.slip), 0.0);
    const double penalty = std::min(p.penalty[static_cast<std::size_t>(element[0])],
                                    p.penalty[static_cast<std::size_t>(element[1])]);
    const double* va = with_friction ? vs[0] : nullptr;
    const double* vb = with_friction ? vs[1] : nullptr;
    const Side a{va, f.normal, f.tangential};
    const Side b{vb, f.normal + 12, f.tangential + 12};
    const PairContact result =
        evaluatePair(geometry, a, b, b, a, penalty, with_friction ? &friction : nullptr,
                     with_friction ? f.slip : nullptr, nullptr);
    return result == PairContact::kActing;
  };
  ScopedPhase phase(timers, "contact_forces_3d");
  forEachBlock(couples.size(), [&](std::size_t b, std::ptrdiff_t lo, std::ptrdiff_t hi) {
    std::vector<std::int32_t>& listed = acting.couple[b];
    std::vector<CoupleForces3>& forces = acting.forces[b];
    listed.clear();
    forces.clear();
    PreviousSlips slips(previous, static_cast<std::int32_t>(lo));
    CoupleForces3 f;
    for (std::ptrdiff_t c = lo; c < hi; ++c) {
      const auto couple = static_cast<std::int32_t>(c);
      if (!evaluate(static_cast<std::size_t>(c), slips.slipOf(couple), f)) continue;
      listed.push_back(couple);
      forces.push_back(f);
    }
  });
}

void potentialForce3(const double contactor[12], const double target[12], double penalty,
                     double f_contactor[12], double f_target[12]) {
  normalPair(contactor, target, penalty, f_contactor, f_target, nullptr);
}

double potentialEnergy3(const double contactor[12], const double target[12], double penalty) {
  double unused[2][12] = {};
  double energy[2] = {0.0, 0.0};
  if (normalPair(contactor, target, penalty, unused[0], unused[1], energy) != PairContact::kActing)
    return 0.0;
  return energy[0];
}

void remapHistory(std::vector<Couple>& old_couples, std::vector<CoupleHistory3>& history,
                  ActingCouples3& acting, std::span<const Couple> new_couples) {
  // The acting couples first, while old_couples still names them: each block's entries keep their
  // order, the new indices rising with the old ones.
  for (std::size_t b = 0; b < ActingCouples3::kBlocks; ++b) {
    std::vector<std::int32_t>& listed = acting.couple[b];
    std::vector<CoupleForces3>& forces = acting.forces[b];
    std::size_t kept = 0;
    for (std::size_t k = 0; k < listed.size(); ++k) {
      const auto old_index = static_cast<std::size_t>(listed[k]);
      if (old_index >= old_couples.size())
        throw std::invalid_argument("remapHistory: acting couple " + std::to_string(old_index) +
                                    " of " + std::to_string(old_couples.size()) + " couples");
      const Couple& couple = old_couples[old_index];
      const auto at = std::lower_bound(new_couples.begin(), new_couples.end(), couple);
      if (at == new_couples.end() || *at != couple) continue;
      listed[kept] = static_cast<std::int32_t>(at - new_couples.begin());
      forces[kept] = forces[k];
      ++kept;
    }
    listed.resize(kept);
    forces.resize(kept);
  }
  remapInPlace(old_couples, history, new_couples);
}

void insertCouples(std::vector<Couple>& couples, std::vector<CoupleHistory3>& history,
                   ActingCouples3& acting, std::span<const Couple> added) {
  if (history.size() != couples.size())
    throw std::invalid_argument("insertCouples: " + std::to_string(history.size()) +
                                " histories for " + std::to_string(couples.size()) + " couples");
  for (const Couple& c : added)
    if (std::binary_search(couples.begin(), couples.end(), c))
      throw std::logic_error("insertCouples: couple (" + std::to_string(c.first) + ", " +
                             std::to_string(c.second) + ") is listed already");
  if (added.empty()) return;
  // Each acting couple moves up by the number of added couples before it (read from the list as
  // it still is).
  std::size_t before = 0;
  for (std::size_t b = 0; b < ActingCouples3::kBlocks; ++b) {
    for (std::int32_t& c : acting.couple[b]) {
      const Couple& couple = couples.at(static_cast<std::size_t>(c));
      while (before < added.size() && added[before] < couple) ++before;
      c += static_cast<std::int32_t>(before);
    }
  }
  // Merged from the back, in place: each write lands at or above every index still to be read.
  std::size_t from = couples.size(), take = added.size();
  couples.resize(from + take);
  history.resize(from + take);
  for (std::size_t to = couples.size(); take > 0;) {
    --to;
    if (from > 0 && couples[from - 1] > added[take - 1]) {
      --from;
      couples[to] = couples[from];
      history[to] = history[from];
    } else {
      --take;
      couples[to] = added[take];
      history[to] = CoupleHistory3{};
    }
  }
}

double contactOmega3(const double tet[12], double penalty, double density) {
  Shape s;
  if (!shapeOf(tet, s)) return std::numeric_limits<double>::infinity();
  if (!(penalty > 0.0)) return 0.0;
  double largest = 0.0;  // twice the largest face area
  for (const auto& n : s.normal) largest = std::max(largest, std::sqrt(dot(n, n)));
  const double h = s.six_volume / largest;  // 3 V / A_max
  return kContactOmegaFactor3 * (2.0 / h) * std::sqrt(penalty / density);
}

}  // namespace fdem::solver
