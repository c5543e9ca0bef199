// Plain geometry of the mesh checks: per-element quality, angles, sizes and altitudes, and the
// checks built on them alone (min angle, aspect ratio, resolution through the plies and at the
// impact, cohesive-zone resolution). Also the consistency test of the MeshData arrays that every
// check relies on. No CGAL here: everything is an O(N) loop over the cell arrays.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "checks_detail.hpp"
#include "fdem/common/error.hpp"
#include "fdem/preprocess/checks.hpp"

namespace fdem::preprocess {

// Shared by the three check sources (mesh_checks.cpp, mesh_checks_cgal.cpp declare them too).
namespace {

using Vec3 = std::array<double, 3>;

constexpr double kDegrees = 180.0 / std::numbers::pi;

inline Vec3 sub(const Vec3& a, const Vec3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline double norm(const Vec3& a) {
  return std::sqrt(dot(a, a));
}
inline double dist2d(const Vec3& a, const Vec3& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1]);
}
inline double cross2d(const Vec3& a, const Vec3& b, const Vec3& c) {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

using detail::mm;
using detail::num;
std::string deg(double radians) {
  return num(radians * kDegrees, 3) + " deg";
}
std::string plural(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

// Nodes of a cell (3 used in 2D, 4 in 3D).
struct CellNodes {
  std::array<Vec3, 4> p;
};
inline CellNodes nodesOf(const MeshData& mesh, std::size_t c) {
  const auto& cell = mesh.cells[c];
  CellNodes n;
  const int k = mesh.nodesPerCell();
  for (int i = 0; i < k; ++i) n.p[i] = mesh.nodes[cell[i]];
  return n;
}

// The outward (for a positive tet; inward for a negative one) area-weighted normals of the faces
// opposite vertex 0..3, each twice the face area long.
inline std::array<Vec3, 4> tetFaceNormals(const CellNodes& n) {
  const auto& p = n.p;
  return {cross(sub(p[2], p[1]), sub(p[3], p[1])), cross(sub(p[3], p[0]), sub(p[2], p[0])),
          cross(sub(p[1], p[0]), sub(p[3], p[0])), cross(sub(p[2], p[0]), sub(p[1], p[0]))};
}
// Signed 6 V of a tet.
inline double tetSixVolume(const CellNodes& n) {
  return dot(sub(n.p[1], n.p[0]), cross(sub(n.p[2], n.p[0]), sub(n.p[3], n.p[0])));
}

// Radius ratio d r / R.
double qualityOf(const MeshData& mesh, std::size_t c) {
  const CellNodes n = nodesOf(mesh, c);
  if (mesh.dimension == 2) {
    const double a = dist2d(n.p[1], n.p[2]);
    const double b = dist2d(n.p[2], n.p[0]);
    const double e = dist2d(n.p[0], n.p[1]);
    const double twice_area = cross2d(n.p[0], n.p[1], n.p[2]);
    // R = a b e / (4 A), r = 2 A / (a + b + e): 2 r / R = 16 A^2 / ((a + b + e) a b e).
    const double den = (a + b + e) * a * b * e;
    if (!(den > 0.0)) return 0.0;
    return std::min(1.0, 4.0 * twice_area * twice_area / den);
  }
  const Vec3 u = sub(n.p[1], n.p[0]);
  const Vec3 v = sub(n.p[2], n.p[0]);
  const Vec3 w = sub(n.p[3], n.p[0]);
  const Vec3 vw = cross(v, w);
  const Vec3 wu = cross(w, u);
  const Vec3 uv = cross(u, v);
  const double d = dot(u, vw);  // 6 V
  // Circumcentre offset N / (2 d), N = |u|^2 (v x w) + |v|^2 (w x u) + |w|^2 (u x v).
  const double uu = dot(u, u), vv = dot(v, v), ww = dot(w, w);
  const Vec3 big{uu * vw[0] + vv * wu[0] + ww * uv[0], uu * vw[1] + vv * wu[1] + ww * uv[1],
                 uu * vw[2] + vv * wu[2] + ww * uv[2]};
  const auto normals = tetFaceNormals(n);
  double twice_surface = 0.0;
  for (const auto& nk : normals) twice_surface += norm(nk);
  // r = 3 V / S = |d| / (2 S), R = |N| / (2 |d|): 3 r / R = 6 d^2 / (2 S |N|).
  const double den = twice_surface * norm(big);
  if (!(den > 0.0)) return 0.0;
  return std::min(1.0, 6.0 * d * d / den);
}

double minAngleOf(const MeshData& mesh, std::size_t c) {
  const CellNodes n = nodesOf(mesh, c);
  if (mesh.dimension == 2) {
    // The smallest angle sits opposite the shortest edge.
    const double e0 = dist2d(n.p[1], n.p[2]);
    const double e1 = dist2d(n.p[2], n.p[0]);
    const double e2 = dist2d(n.p[0], n.p[1]);
    int k = 0;
    if (e1 < e0 && e1 <= e2) k = 1;
    if (e2 < e0 && e2 < e1) k = 2;
    const Vec3& o = n.p[k];
    const Vec3& a = n.p[(k + 1) % 3];
    const Vec3& b = n.p[(k + 2) % 3];
    const double ux = a[0] - o[0], uy = a[1] - o[1], vx = b[0] - o[0], vy = b[1] - o[1];
    return std::atan2(std::abs(ux * vy - uy * vx), ux * vx + uy * vy);
  }
  // Dihedral angle at the edge shared by faces k and l: pi minus the angle of their normals.
  const auto normals = tetFaceNormals(n);
  std::array<double, 4> length{};
  for (int k = 0; k < 4; ++k) {
    length[k] = norm(normals[k]);
    if (!(length[k] > 0.0)) return 0.0;
  }
  double best_cos = -2.0;
  int bk = 0, bl = 1;
  for (int k = 0; k < 4; ++k)
    for (int l = k + 1; l < 4; ++l) {
      const double cosine = -dot(normals[k], normals[l]) / (length[k] * length[l]);
      if (cosine > best_cos) {
        best_cos = cosine;
        bk = k;
        bl = l;
      }
    }
  return std::atan2(norm(cross(normals[bk], normals[bl])), -dot(normals[bk], normals[bl]));
}

double sizeOf(const MeshData& mesh, std::size_t c) {
  const CellNodes n = nodesOf(mesh, c);
  if (mesh.dimension == 2)
    return (dist2d(n.p[0], n.p[1]) + dist2d(n.p[1], n.p[2]) + dist2d(n.p[2], n.p[0])) / 3.0;
  double sum = 0.0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) sum += norm(sub(n.p[j], n.p[i]));
  return sum / 6.0;
}

double minAltitudeOf(const MeshData& mesh, std::size_t c) {
  const CellNodes n = nodesOf(mesh, c);
  if (mesh.dimension == 2) {
    const double longest =
        std::max({dist2d(n.p[0], n.p[1]), dist2d(n.p[1], n.p[2]), dist2d(n.p[2], n.p[0])});
    if (!(longest > 0.0)) return 0.0;
    return std::abs(cross2d(n.p[0], n.p[1], n.p[2])) / longest;
  }
  // 3 V / A_max = |6 V| / (2 A_max).
  const auto normals = tetFaceNormals(n);
  double largest = 0.0;
  for (const auto& nk : normals) largest = std::max(largest, norm(nk));
  if (!(largest > 0.0)) return 0.0;
  return std::abs(tetSixVolume(n)) / largest;
}

// Only what the element helpers need: a known dimension and node indices in range.
void validateCells(const MeshData& mesh) {
  if (mesh.dimension != 2 && mesh.dimension != 3)
    throw InternalError("mesh data: dimension " + std::to_string(mesh.dimension) +
                        ", expected 2 or 3");
  const std::size_t nodes = mesh.nodes.size();
  const int k = mesh.nodesPerCell();
  for (std::size_t c = 0; c < mesh.cells.size(); ++c)
    for (int i = 0; i < k; ++i)
      if (mesh.cells[c][i] >= nodes)
        throw InternalError("mesh data: cell " + std::to_string(c) + " refers to node " +
                            std::to_string(mesh.cells[c][i]) + " of " + std::to_string(nodes));
}

template <class F>
std::vector<double> perCell(const MeshData& mesh, F f) {
  validateCells(mesh);
  std::vector<double> out(mesh.cells.size());
  for (std::size_t c = 0; c < out.size(); ++c) out[c] = f(mesh, c);
  return out;
}

// In-plane coordinates (x in 2D; x, y in 3D) of a cell's centroid.
std::array<double, 2> inPlaneCentroid(const MeshData& mesh, std::size_t c) {
  const int k = mesh.nodesPerCell();
  std::array<double, 2> s{0.0, 0.0};
  for (int i = 0; i < k; ++i) {
    s[0] += mesh.nodes[mesh.cells[c][i]][0];
    s[1] += mesh.nodes[mesh.cells[c][i]][1];
  }
  s[0] /= k;
  s[1] /= k;
  if (mesh.dimension == 2) s[1] = 0.0;
  return s;
}

double inPlaneDistance(const MeshData& mesh, const std::array<double, 2>& a,
                       const std::array<double, 2>& b) {
  if (mesh.dimension == 2) return std::abs(a[0] - b[0]);
  return std::hypot(a[0] - b[0], a[1] - b[1]);
}

// Whether the cell's projection on the ply plane covers the in-plane point (2D: its x interval;
// 3D: the union of its projected faces).
bool projectionContains(const MeshData& mesh, std::size_t c, double x, double y) {
  const CellNodes n = nodesOf(mesh, c);
  if (mesh.dimension == 2) {
    const double lo = std::min({n.p[0][0], n.p[1][0], n.p[2][0]});
    const double hi = std::max({n.p[0][0], n.p[1][0], n.p[2][0]});
    return lo <= x && x <= hi;
  }
  static constexpr int kFaces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  const Vec3 q{x, y, 0.0};
  for (const auto& f : kFaces) {
    const Vec3& a = n.p[f[0]];
    const Vec3& b = n.p[f[1]];
    const Vec3& d = n.p[f[2]];
    const double area = cross2d(a, b, d);
    if (area == 0.0) continue;
    const double eps = 1e-12 * std::abs(area);
    const double s0 = cross2d(a, b, q) * (area > 0 ? 1.0 : -1.0);
    const double s1 = cross2d(b, d, q) * (area > 0 ? 1.0 : -1.0);
    const double s2 = cross2d(d, a, q) * (area > 0 ? 1.0 : -1.0);
    if (s0 >= -eps && s1 >= -eps && s2 >= -eps) return true;
  }
  return false;
}

struct Bounds2 {
  double lo[2]{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  double hi[2]{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  void add(double x, double y) {
    lo[0] = std::min(lo[0], x);
    hi[0] = std::max(hi[0], x);
    lo[1] = std::min(lo[1], y);
    hi[1] = std::max(hi[1], y);
  }
};

Bounds2 cellInPlaneBounds(const MeshData& mesh, std::size_t c) {
  Bounds2 b;
  for (int i = 0; i < mesh.nodesPerCell(); ++i) {
    const auto& p = mesh.nodes[mesh.cells[c][i]];
    b.add(p[0], mesh.dimension == 2 ? 0.0 : p[1]);
  }
  return b;
}

CheckResult makeResult(const char* name) {
  CheckResult r;
  r.name = name;
  return r;
}

std::string plyLabel(const MeshData& mesh, std::size_t ply) {
  std::string s = "ply " + std::to_string(ply);
  if (ply < mesh.plies.size() && !mesh.plies[ply].name.empty())
    s += " '" + mesh.plies[ply].name + "'";
  return s;
}

std::vector<std::vector<std::size_t>> cellsByPly(const MeshData& mesh) {
  std::vector<std::vector<std::size_t>> out(mesh.plies.size());
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    const int p = mesh.cell_ply[c];
    if (p >= 0) out[static_cast<std::size_t>(p)].push_back(c);
  }
  return out;
}

// ---- 2. min_angle ----------------------------------------------------------------------------
CheckResult checkMinAngle(const MeshData& mesh, const CheckOptions& options) {
  CheckResult r = makeResult("min_angle");
  const std::vector<double> angle = elementMinAngle(mesh);
  const char* kind = mesh.dimension == 2 ? "an angle" : "a dihedral angle";
  if (angle.empty()) {
    r.message = "no cells";
    r.details = {{"cells", 0}};
    return r;
  }
  double min_value = std::numeric_limits<double>::infinity();
  double sum = 0.0;
  std::size_t worst = 0, below_warning = 0, below_error = 0;
  for (std::size_t c = 0; c < angle.size(); ++c) {
    sum += angle[c];
    if (angle[c] < min_value) {
      min_value = angle[c];
      worst = c;
    }
    if (angle[c] < options.min_angle_warning) ++below_warning;
    if (angle[c] < options.min_angle_error) ++below_error;
  }
  const double mean = sum / static_cast<double>(angle.size());
  r.details = {{"min_deg", min_value * kDegrees},
               {"mean_deg", mean * kDegrees},
               {"warning_deg", options.min_angle_warning * kDegrees},
               {"error_deg", options.min_angle_error * kDegrees},
               {"below_warning", below_warning},
               {"below_error", below_error},
               {"worst", detail::cellJson(mesh, worst)}};
  if (min_value < options.min_angle_error) {
    r.status = CheckStatus::Fail;
    r.message = plural(below_error, "cell", "cells") + " with " + kind + " below " +
                deg(options.min_angle_error) + "; smallest " + deg(min_value) + " at " +
                detail::describeCell(mesh, worst);
  } else if (min_value < options.min_angle_warning) {
    r.status = CheckStatus::Warning;
    r.message = plural(below_warning, "cell", "cells") + " with " + kind + " below " +
                deg(options.min_angle_warning) + "; smallest " + deg(min_value) + " at " +
                detail::describeCell(mesh, worst);
  } else {
    r.message = std::string("smallest ") + (mesh.dimension == 2 ? "angle " : "dihedral angle ") +
                deg(min_value) + " (mean of the cell minima " + deg(mean) + ")";
  }
  return r;
}

// ---- 3. aspect_ratio -------------------------------------------------------------------------
CheckResult checkAspectRatio(const MeshData& mesh, const CheckOptions& options) {
  CheckResult r = makeResult("aspect_ratio");
  const std::vector<double> quality = elementQuality(mesh);
  if (quality.empty()) {
    r.message = "no cells";
    r.details = {{"cells", 0}};
    return r;
  }
  double max_aspect = 0.0, sum = 0.0;
  std::size_t finite = 0, degenerate = 0, worst = 0, above_warning = 0, above_error = 0;
  for (std::size_t c = 0; c < quality.size(); ++c) {
    const double q = quality[c];
    const double aspect = q > 0.0 ? 1.0 / q : std::numeric_limits<double>::infinity();
    if (q > 0.0) {
      sum += aspect;
      ++finite;
    } else {
      ++degenerate;
    }
    if (aspect > max_aspect) {
      max_aspect = aspect;
      worst = c;
    }
    if (aspect > options.aspect_ratio_warning) ++above_warning;
    if (aspect > options.aspect_ratio_error) ++above_error;
  }
  const double mean = finite > 0 ? sum / static_cast<double>(finite) : 0.0;
  const bool infinite = !std::isfinite(max_aspect);
  r.details = {{"max", infinite ? nlohmann::json(nullptr) : nlohmann::json(max_aspect)},
               {"mean", mean},
               {"warning", options.aspect_ratio_warning},
               {"error", options.aspect_ratio_error},
               {"above_warning", above_warning},
               {"above_error", above_error},
               {"degenerate", degenerate},
               {"worst", detail::cellJson(mesh, worst)}};
  const std::string max_text = infinite ? std::string("inf (degenerate)") : num(max_aspect);
  if (max_aspect > options.aspect_ratio_error) {
    r.status = CheckStatus::Fail;
    r.message = plural(above_error, "cell", "cells") + " with an aspect ratio above " +
                num(options.aspect_ratio_error) + "; largest " + max_text + " at " +
                detail::describeCell(mesh, worst);
  } else if (max_aspect > options.aspect_ratio_warning) {
    r.status = CheckStatus::Warning;
    r.message = plural(above_warning, "cell", "cells") + " with an aspect ratio above " +
                num(options.aspect_ratio_warning) + "; largest " + max_text + " at " +
                detail::describeCell(mesh, worst);
  } else {
    r.message = "largest aspect ratio " + max_text + " (mean " + num(mean) + ")";
  }
  return r;
}

// ---- 8. resolution_through_plies -------------------------------------------------------------
CheckResult checkResolutionThroughPlies(const MeshData& mesh, const CheckOptions& options,
                                        const std::vector<double>& size,
                                        const std::vector<std::vector<std::size_t>>& by_ply) {
  CheckResult r = makeResult("resolution_through_plies");
  nlohmann::json plies = nlohmann::json::array();
  std::vector<std::string> failures;
  std::size_t checked = 0;
  double overall_min = std::numeric_limits<double>::infinity();
  const std::size_t asked_count =
      std::min(options.min_elements_through_ply.size(), mesh.plies.size());
  for (std::size_t i = 0; i < asked_count; ++i) {
    const int asked = options.min_elements_through_ply[i];
    if (asked <= 0) continue;
    ++checked;
    const PlyInfo& ply = mesh.plies[i];
    const double thickness = ply.top - ply.bottom;
    nlohmann::json entry = {
        {"ply", i}, {"name", ply.name}, {"asked", asked}, {"thickness", thickness}};
    const auto& cells = by_ply[i];
    if (!(thickness > 0.0) || cells.empty()) {
      const std::string why = cells.empty() ? "has no cells" : "has no positive thickness";
      entry["measured"] = nullptr;
      entry["error"] = why;
      failures.push_back(plyLabel(mesh, i) + " " + why);
      plies.push_back(entry);
      continue;
    }
    // Probe stations on a regular in-plane grid over the ply's extent.
    Bounds2 extent;
    for (std::size_t c : cells) {
      const Bounds2 b = cellInPlaneBounds(mesh, c);
      extent.add(b.lo[0], b.lo[1]);
      extent.add(b.hi[0], b.hi[1]);
    }
    const int per_axis[2] = {mesh.dimension == 2 ? 25 : 5, mesh.dimension == 2 ? 1 : 5};
    double step[2];
    int count[2];
    for (int a = 0; a < 2; ++a) {
      const double width = extent.hi[a] - extent.lo[a];
      count[a] = width > 0.0 ? per_axis[a] : 1;
      step[a] = width > 0.0 ? width / count[a] : 1.0;
    }
    auto station = [&](int a, int k) {
      return count[a] == 1 && !(extent.hi[a] > extent.lo[a]) ? extent.lo[a]
                                                             : extent.lo[a] + (k + 0.5) * step[a];
    };
    const std::size_t stations = static_cast<std::size_t>(count[0]) * count[1];
    std::vector<double> sum(stations, 0.0);
    std::vector<std::size_t> hits(stations, 0);
    for (std::size_t c : cells) {
      const Bounds2 b = cellInPlaneBounds(mesh, c);
      int lo[2], hi[2];
      for (int a = 0; a < 2; ++a) {
        if (count[a] == 1) {
          lo[a] = hi[a] = 0;
          continue;
        }
        lo[a] = std::max(0, static_cast<int>(std::ceil((b.lo[a] - extent.lo[a]) / step[a] - 0.5)));
        hi[a] = std::min(count[a] - 1,
                         static_cast<int>(std::floor((b.hi[a] - extent.lo[a]) / step[a] - 0.5)));
      }
      for (int kx = lo[0]; kx <= hi[0]; ++kx)
        for (int ky = lo[1]; ky <= hi[1]; ++ky) {
          if (!projectionContains(mesh, c, station(0, kx), station(1, ky))) continue;
          const std::size_t s = static_cast<std::size_t>(kx) * count[1] + ky;
          sum[s] += size[c];
          ++hits[s];
        }
    }
    double min_n = std::numeric_limits<double>::infinity(), sum_n = 0.0;
    std::size_t used = 0;
    std::array<double, 2> worst_station{0.0, 0.0};
    for (int kx = 0; kx < count[0]; ++kx)
      for (int ky = 0; ky < count[1]; ++ky) {
        const std::size_t s = static_cast<std::size_t>(kx) * count[1] + ky;
        if (hits[s] == 0) continue;
        const double n = thickness / (sum[s] / static_cast<double>(hits[s]));
        ++used;
        sum_n += n;
        if (n < min_n) {
          min_n = n;
          worst_station = {station(0, kx), station(1, ky)};
        }
      }
    if (used == 0) {
      entry["measured"] = nullptr;
      entry["error"] = "no probe station hit a cell";
      failures.push_back(plyLabel(mesh, i) + ": no probe station hit a cell");
      plies.push_back(entry);
      continue;
    }
    entry["measured"] = min_n;
    entry["mean"] = sum_n / static_cast<double>(used);
    entry["stations"] = used;
    entry["worst_station"] = mesh.dimension == 2 ? nlohmann::json::array({worst_station[0]})
                                                 : nlohmann::json(worst_station);
    overall_min = std::min(overall_min, min_n);
    if (min_n + 1e-9 < asked)
      failures.push_back(plyLabel(mesh, i) + ": " + num(min_n, 3) + " elements through " +
                         mm(thickness) + ", asked " + std::to_string(asked));
    plies.push_back(entry);
  }
  r.details = {{"plies", plies}};
  if (options.min_elements_through_ply.size() > mesh.plies.size())
    r.details["ignored_entries"] = options.min_elements_through_ply.size() - mesh.plies.size();
  if (checked == 0) {
    r.message = "no ply asks for a number of elements through its thickness";
  } else if (!failures.empty()) {
    r.status = CheckStatus::Fail;
    r.message = failures.front();
    for (std::size_t k = 1; k < failures.size(); ++k) r.message += "; " + failures[k];
  } else {
    r.message = plural(checked, "ply", "plies") + " resolved (at least " + num(overall_min, 3) +
                " elements through a ply)";
  }
  return r;
}

// Laminate cells in the impact zone: centroid within the radius in-plane; when none, the cells
// right under the impact point. Restricted to one ply when ply >= 0.
std::vector<std::size_t> impactZoneCells(const MeshData& mesh, const CheckOptions::ImpactZone& zone,
                                         int ply, bool* fallback) {
  std::vector<std::size_t> out;
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    const int p = mesh.cell_ply[c];
    if (p < 0 || (ply >= 0 && p != ply)) continue;
    double d = inPlaneDistance(mesh, inPlaneCentroid(mesh, c), zone.center);
    if (zone.point_height) {
      double up = 0.0;
      const int npc = mesh.nodesPerCell();
      for (int k = 0; k < npc; ++k) up += mesh.nodes[mesh.cells[c][k]][mesh.upAxis()] / npc;
      d = std::hypot(d, up - *zone.point_height);
    }
    if (d <= zone.radius) out.push_back(c);
  }
  *fallback = false;
  if (!out.empty()) return out;
  *fallback = true;
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    const int p = mesh.cell_ply[c];
    if (p < 0 || (ply >= 0 && p != ply)) continue;
    if (projectionContains(mesh, c, zone.center[0], zone.center[1])) out.push_back(c);
  }
  return out;
}

namespace {

struct SurfaceResolution {
  std::size_t faces = 0;
  double mean = 0.0;  // m, mean edge of the equilateral triangle of each face's area
};

// The laminate's top (impacted) face in 3D: the triangles of laminate cells whose three nodes lie
// at the laminate's highest level, with the in-plane centroid within the zone's radius.
SurfaceResolution impactedFaceResolution(const MeshData& mesh,
                                         const CheckOptions::ImpactZone& zone) {
  SurfaceResolution out;
  double top = -std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    if (mesh.cell_ply[c] < 0) continue;
    for (int k = 0; k < 4; ++k) top = std::max(top, mesh.nodes[mesh.cells[c][k]][2]);
  }
  if (!std::isfinite(top)) return out;
  const double tol = 1e-9 * std::max(1.0, std::abs(top));
  double sum = 0.0;
  // A zone narrower than the face's triangles holds no centroid: then the triangles under the
  // impact point itself are measured (as impactZoneCells falls back to the cells under it).
  for (const bool under_point : {false, true}) {
    if (under_point && out.faces > 0) break;
    for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
      if (mesh.cell_ply[c] < 0) continue;
      for (int skip = 0; skip < 4; ++skip) {
        std::array<const std::array<double, 3>*, 3> p{};
        int m = 0;
        bool on_top = true;
        for (int k = 0; k < 4 && on_top; ++k) {
          if (k == skip) continue;
          p[static_cast<std::size_t>(m++)] = &mesh.nodes[mesh.cells[c][k]];
          on_top = std::abs((*p[static_cast<std::size_t>(m - 1)])[2] - top) <= tol;
        }
        if (!on_top) continue;
        const double ux = (*p[1])[0] - (*p[0])[0], uy = (*p[1])[1] - (*p[0])[1];
        const double vx = (*p[2])[0] - (*p[0])[0], vy = (*p[2])[1] - (*p[0])[1];
        const double twice_area = ux * vy - uy * vx;
        if (under_point) {
          // Inside or on the triangle's edges in the plate's plane (barycentric signs).
          const double px = zone.center[0] - (*p[0])[0], py = zone.center[1] - (*p[0])[1];
          const double b1 = (px * vy - py * vx) / twice_area, b2 = (ux * py - uy * px) / twice_area;
          const double eps = 1e-12;
          if (!(b1 >= -eps && b2 >= -eps && b1 + b2 <= 1.0 + eps)) continue;
        } else {
          const double cx = ((*p[0])[0] + (*p[1])[0] + (*p[2])[0]) / 3.0;
          const double cy = ((*p[0])[1] + (*p[1])[1] + (*p[2])[1]) / 3.0;
          if (std::hypot(cx - zone.center[0], cy - zone.center[1]) > zone.radius) continue;
        }
        sum += std::sqrt(2.0 * std::abs(twice_area) / std::sqrt(3.0));
        ++out.faces;
      }
    }
  }
  if (out.faces > 0) out.mean = sum / static_cast<double>(out.faces);
  return out;
}

}  // namespace

// ---- 9. resolution_impact_zone ---------------------------------------------------------------
CheckResult checkResolutionImpactZone(const MeshData& mesh, const CheckOptions& options,
                                      const std::vector<double>& size) {
  CheckResult r = makeResult("resolution_impact_zone");
  if (!options.impact_zone) {
    r.message = "no impact zone";
    return r;
  }
  const auto& zone = *options.impact_zone;
  bool fallback = false;
  const auto cells = impactZoneCells(mesh, zone, -1, &fallback);
  const double limit = zone.element_size * (1.0 + zone.size_tolerance);
  r.details = {{"asked", zone.element_size},
               {"limit", limit},
               {"radius", zone.radius},
               {"cells", cells.size()},
               {"cells_under_point_only", fallback}};
  if (cells.empty()) {
    r.status = CheckStatus::Fail;
    r.message = "no laminate cell in the impact zone";
    r.details["mean"] = nullptr;
    r.details["max"] = nullptr;
    return r;
  }
  double sum = 0.0, max_size = 0.0;
  for (std::size_t c : cells) {
    sum += size[c];
    max_size = std::max(max_size, size[c]);
  }
  const double mean = sum / static_cast<double>(cells.size());
  r.details["mean"] = mean;
  r.details["max"] = max_size;
  const std::string what = "mean element size " + mm(mean) + " over " +
                           std::to_string(cells.size()) + " cells in the impact zone";
  if (!(zone.element_size > 0.0) || mean > limit) {
    r.status = CheckStatus::Fail;
    r.message = what + " exceeds the asked " + mm(zone.element_size) + " + " +
                num(zone.size_tolerance * 100.0, 3) + "% (largest " + mm(max_size) + ")";
    return r;
  }
  r.message = what + " (asked " + mm(zone.element_size) + ", largest " + mm(max_size) + ")";
  if (mesh.dimension == 3) {
    // The contact is resolved by the impacted face's triangles, not by the cells under them: a
    // fine volume under a coarse face (as a size field that reached the volumes but not their
    // faces once gave) passes the cell test above and resolves the contact with a few nodes.
    const SurfaceResolution top = impactedFaceResolution(mesh, zone);
    r.details["surface_faces"] = top.faces;
    r.details["surface_mean"] = top.faces > 0 ? nlohmann::json(top.mean) : nlohmann::json();
    if (top.faces > 0 && top.mean > limit) {
      r.status = CheckStatus::Fail;
      r.message = "mean size " + mm(top.mean) + " of the " + std::to_string(top.faces) +
                  " triangles of the impacted face in the impact zone exceeds the asked " +
                  mm(zone.element_size) + " + " + num(zone.size_tolerance * 100.0, 3) +
                  "% (the cells under it: " + mm(mean) + ")";
    } else if (top.faces > 0) {
      r.message +=
          "; impacted face " + mm(top.mean) + " over " + std::to_string(top.faces) + " triangles";
    }
  }
  return r;
}

// ---- 10. cohesive_zone -----------------------------------------------------------------------
CheckResult checkCohesiveZone(const MeshData& mesh, const CheckOptions& options,
                              const std::vector<double>& size,
                              const std::vector<std::vector<std::size_t>>& by_ply) {
  CheckResult r = makeResult("cohesive_zone");
  nlohmann::json plies = nlohmann::json::array();
  std::vector<std::string> warnings;
  std::size_t checked = 0;
  const std::size_t n = std::min(options.cohesive_zone_length.size(), mesh.plies.size());
  for (std::size_t i = 0; i < n; ++i) {
    const double lcz = options.cohesive_zone_length[i];
    if (!(lcz > 0.0)) continue;
    ++checked;
    bool fallback = false;
    std::vector<std::size_t> cells;
    if (options.impact_zone)
      cells = impactZoneCells(mesh, *options.impact_zone, static_cast<int>(i), &fallback);
    else
      cells = by_ply[i];
    nlohmann::json entry = {{"ply", i},
                            {"name", mesh.plies[i].name},
                            {"cohesive_zone_length", lcz},
                            {"cells", cells.size()},
                            {"region", options.impact_zone ? "impact_zone" : "whole_ply"}};
    if (cells.empty()) {
      entry["mean_size"] = nullptr;
      entry["elements_per_cohesive_zone"] = nullptr;
      warnings.push_back(plyLabel(mesh, i) + " has no cells to measure");
      plies.push_back(entry);
      continue;
    }
    double sum = 0.0;
    for (std::size_t c : cells) sum += size[c];
    const double mean = sum / static_cast<double>(cells.size());
    const double per_zone = lcz / mean;
    entry["mean_size"] = mean;
    entry["elements_per_cohesive_zone"] = per_zone;
    entry["resolved"] = !(mean > lcz / 3.0);
    if (mean > lcz / 3.0)
      warnings.push_back(plyLabel(mesh, i) + ": cohesive zone " + mm(lcz) + " resolved by " +
                         num(per_zone, 3) + " elements (mean size " + mm(mean) +
                         "), fewer than 3: the crack pattern may depend on the mesh");
    plies.push_back(entry);
  }
  r.details = {{"plies", plies}};
  if (options.cohesive_zone_length.size() > mesh.plies.size())
    r.details["ignored_entries"] = options.cohesive_zone_length.size() - mesh.plies.size();
  if (checked == 0) {
    r.message = "no ply with a cohesive-zone length";
  } else if (!warnings.empty()) {
    r.status = CheckStatus::Warning;
    r.message = warnings.front();
    for (std::size_t k = 1; k < warnings.size(); ++k) r.message += "; " + warnings[k];
  } else {
    r.message = plural(checked, "ply resolves its", "plies resolve their") +
                " cohesive zone with 3 or more elements";
  }
  return r;
}

}  // namespace

std::vector<double> elementQuality(const MeshData& mesh) {
  return perCell(mesh, qualityOf);
}
std::vector<double> elementMinAngle(const MeshData& mesh) {
  return perCell(mesh, minAngleOf);
}
std::vector<double> elementSize(const MeshData& mesh) {
  return perCell(mesh, sizeOf);
}
std::vector<double> elementMinAltitude(const MeshData& mesh) {
  return perCell(mesh, minAltitudeOf);
}

namespace detail {

void validateMesh(const MeshData& mesh) {
  validateCells(mesh);
  const std::size_t cells = mesh.cells.size();
  auto sized = [&](std::size_t n, const char* what, bool may_be_empty) {
    if (n == cells || (may_be_empty && n == 0)) return;
    throw InternalError(std::string("mesh data: ") + what + " has " + std::to_string(n) +
                        " entries for " + std::to_string(cells) + " cells");
  };
  sized(mesh.cell_body.size(), "cell_body", false);
  sized(mesh.cell_ply.size(), "cell_ply", false);
  sized(mesh.cell_tags.size(), "cell_tags", true);
  sized(mesh.cell_fracture.size(), "cell_fracture", true);
  if (!mesh.node_tags.empty() && mesh.node_tags.size() != mesh.nodes.size())
    throw InternalError("mesh data: node_tags has " + std::to_string(mesh.node_tags.size()) +
                        " entries for " + std::to_string(mesh.nodes.size()) + " nodes");
  for (std::size_t c = 0; c < cells; ++c) {
    const int b = mesh.cell_body[c];
    if (b < 0 || static_cast<std::size_t>(b) >= mesh.bodies.size())
      throw InternalError("mesh data: cell " + std::to_string(c) + " has body " +
                          std::to_string(b) + " of " + std::to_string(mesh.bodies.size()));
    const int p = mesh.cell_ply[c];
    if (p < -1 || (p >= 0 && static_cast<std::size_t>(p) >= mesh.plies.size()))
      throw InternalError("mesh data: cell " + std::to_string(c) + " has ply " + std::to_string(p) +
                          " of " + std::to_string(mesh.plies.size()));
  }
}

std::string describeCell(const MeshData& mesh, std::size_t cell) {
  std::string s = "cell " + std::to_string(cell);
  std::vector<std::string> parts;
  if (cell < mesh.cell_tags.size()) parts.push_back("tag " + std::to_string(mesh.cell_tags[cell]));
  if (cell < mesh.cell_body.size()) {
    const int b = mesh.cell_body[cell];
    if (b >= 0 && static_cast<std::size_t>(b) < mesh.bodies.size())
      parts.push_back("body '" + mesh.bodies[static_cast<std::size_t>(b)].name + "'");
  }
  if (cell < mesh.cell_ply.size() && mesh.cell_ply[cell] >= 0)
    parts.push_back(plyLabel(mesh, static_cast<std::size_t>(mesh.cell_ply[cell])));
  if (!parts.empty()) {
    s += " (";
    for (std::size_t k = 0; k < parts.size(); ++k) s += (k ? ", " : "") + parts[k];
    s += ")";
  }
  return s;
}

nlohmann::json cellJson(const MeshData& mesh, std::size_t cell) {
  nlohmann::json j = {{"cell", cell}};
  if (cell < mesh.cell_tags.size()) j["tag"] = mesh.cell_tags[cell];
  if (cell < mesh.cell_body.size()) {
    const int b = mesh.cell_body[cell];
    j["body"] = b >= 0 && static_cast<std::size_t>(b) < mesh.bodies.size()
                    ? nlohmann::json(mesh.bodies[static_cast<std::size_t>(b)].name)
                    : nlohmann::json(b);
  }
  if (cell < mesh.cell_ply.size()) j["ply"] = mesh.cell_ply[cell];
  return j;
}

std::vector<CheckResult> runQualityChecks(const MeshData& mesh, const CheckOptions& options) {
  std::vector<CheckResult> out;
  out.push_back(checkMinAngle(mesh, options));
  out.push_back(checkAspectRatio(mesh, options));
  const std::vector<double> size = elementSize(mesh);
  const auto by_ply = cellsByPly(mesh);
  out.push_back(checkResolutionThroughPlies(mesh, options, size, by_ply));
  out.push_back(checkResolutionImpactZone(mesh, options, size));
  out.push_back(checkCohesiveZone(mesh, options, size, by_ply));
  return out;
}

}  // namespace detail
}  // namespace fdem::preprocess
