// Classification and measures of a 3D crack pattern (see crack_network3d.hpp).
#include "fdem/postprocess/crack_network3d.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace fdem::postprocess {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

Point3 minus(const Point3& a, const Point3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
Point3 cross(const Point3& a, const Point3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const Point3& a) {
  return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

double radiusOf(const Point3& p, const ImpactAxis3d& axis) {
  return std::hypot(p[0] - axis.x0, p[1] - axis.y0);
}

// The mirror planes of a symmetric model, as azimuths about the axis (degrees).
std::vector<double> mirrorAzimuths(PaneSymmetry symmetry) {
  switch (symmetry) {
    case PaneSymmetry::kQuarter:
      return {0.0, 90.0};
    case PaneSymmetry::kHalf:
      return {-90.0, 90.0};
    case PaneSymmetry::kNone:
      break;
  }
  return {};
}

double longestEdge(const std::array<Point3, 3>& p) {
  return std::max({norm(minus(p[1], p[0])), norm(minus(p[2], p[1])), norm(minus(p[0], p[2]))});
}

}  // namespace

int symmetryCopies(PaneSymmetry symmetry) {
  return symmetry == PaneSymmetry::kQuarter ? 4 : symmetry == PaneSymmetry::kHalf ? 2 : 1;
}

std::string_view crackClass3dName(CrackClass3d c) {
  switch (c) {
    case CrackClass3d::kRadial:
      return "radial";
    case CrackClass3d::kCircumferential:
      return "circumferential";
    case CrackClass3d::kCone:
      return "cone";
    case CrackClass3d::kMedian:
      return "median";
    case CrackClass3d::kLateral:
      return "lateral";
    case CrackClass3d::kInterfaceDebond:
      return "interface_debond";
    case CrackClass3d::kInterlayerTear:
      return "interlayer_tear";
    case CrackClass3d::kOther:
      break;
  }
  return "other";
}

TriangleMeasure measureTriangle(const CrackTriangle& t, const ImpactAxis3d& axis) {
  TriangleMeasure m;
  const auto& p = t.reference;
  for (std::size_t k = 0; k < 3; ++k) m.centroid[k] = (p[0][k] + p[1][k] + p[2][k]) / 3.0;
  const Point3 n = cross(minus(p[1], p[0]), minus(p[2], p[0]));
  const double length = norm(n);
  m.area = 0.5 * length;
  if (length > 0) m.normal = {n[0] / length, n[1] / length, n[2] / length};
  m.radius = radiusOf(m.centroid, axis);
  m.azimuth_deg = std::atan2(m.centroid[1] - axis.y0, m.centroid[0] - axis.x0) * kDeg;
  m.tilt_deg = std::acos(std::min(1.0, std::abs(m.normal[2]))) * kDeg;
  return m;
}

CrackClass3d classifyCrackTriangle(const CrackTriangle& t, const ImpactAxis3d& axis) {
  if (t.kind == kJointKindInterface) return CrackClass3d::kInterfaceDebond;
  if (t.kind == kJointKindTear) return CrackClass3d::kInterlayerTear;
  const TriangleMeasure m = measureTriangle(t, axis);
  if (!(m.area > 0) || t.layer < 0 || static_cast<std::size_t>(t.layer) >= axis.plies.size())
    return CrackClass3d::kOther;
  const PlyBounds& ply = axis.plies[static_cast<std::size_t>(t.layer)];
  const double h = ply.y_top - ply.y_bottom;
  // The normal's horizontal part against the radial direction e_r at the centroid: the angle of
  // the horizontal normal to e_r, 0° (n ∥ e_r) … 90° (n ⟂ e_r). Undefined on the axis (0 there).
  const double nh = std::hypot(m.normal[0], m.normal[1]);
  double normal_to_radial_deg = 0.0;
  double n_r = 0.0;
  if (m.radius > 0 && nh > 0) {
    const double er[2] = {(m.centroid[0] - axis.x0) / m.radius,
                          (m.centroid[1] - axis.y0) / m.radius};
    n_r = m.normal[0] * er[0] + m.normal[1] * er[1];
    normal_to_radial_deg = std::acos(std::min(1.0, std::abs(n_r) / nh)) * kDeg;
  }
  if (t.layer == 0 && m.tilt_deg >= kConeMinTiltDeg && m.tilt_deg <= kConeMaxTiltDeg &&
      normal_to_radial_deg <= kFamilyToleranceDeg && n_r * m.normal[2] > 0) {
    // Up the slope to the impacted surface: the plane falls by tan θ per metre outward.
    const double ring = m.radius - (axis.z_top - m.centroid[2]) / std::tan(m.tilt_deg / kDeg);
    const double ring_max = axis.contact_radius > 0
                                ? kConeRingMaxFactor * axis.contact_radius + kConeSurfaceBand * h
                                : h;
    if (ring >= -kConeSurfaceBand * h && ring <= ring_max) return CrackClass3d::kCone;
  }
  if (m.tilt_deg <= kLateralMaxTiltDeg) return CrackClass3d::kLateral;
  if (m.tilt_deg < kVerticalMinTiltDeg) return CrackClass3d::kOther;
  if (t.layer == 0 && m.radius <= std::max(axis.contact_radius, kMedianRadiusFraction * h))
    return CrackClass3d::kMedian;
  if (normal_to_radial_deg >= 90.0 - kFamilyToleranceDeg) return CrackClass3d::kRadial;
  if (normal_to_radial_deg <= kFamilyToleranceDeg) return CrackClass3d::kCircumferential;
  return CrackClass3d::kOther;
}

namespace {

double plyThickness(std::span<const CrackTriangle> triangles, const ImpactAxis3d& axis) {
  if (triangles.empty() || triangles.front().layer < 0 ||
      static_cast<std::size_t>(triangles.front().layer) >= axis.plies.size())
    return 0.0;
  const PlyBounds& ply = axis.plies[static_cast<std::size_t>(triangles.front().layer)];
  return ply.y_top - ply.y_bottom;
}

// The radial cracks of the triangles whose centroid lies at least `cut` from the axis.
RadialCount radialCracksOutside(std::span<const CrackTriangle> radial, const ImpactAxis3d& axis,
                                double cut) {
  struct Item {
    double azimuth, area;
    std::size_t index;
  };
  std::vector<Item> items;
  for (std::size_t i = 0; i < radial.size(); ++i) {
    const TriangleMeasure m = measureTriangle(radial[i], axis);
    if (m.radius >= cut) items.push_back({m.azimuth_deg, m.area, i});
  }
  std::sort(items.begin(), items.end(),
            [](const Item& a, const Item& b) { return a.azimuth < b.azimuth; });
  std::vector<std::vector<Item>> groups;
  for (const Item& item : items) {
    if (groups.empty() || item.azimuth - groups.back().back().azimuth > kRadialGapDeg)
      groups.emplace_back();
    groups.back().push_back(item);
  }
  // A full model's azimuths wrap at ±180°: the last group joins the first across it.
  if (axis.symmetry == PaneSymmetry::kNone && groups.size() > 1 &&
      groups.front().front().azimuth + 360.0 - groups.back().back().azimuth <= kRadialGapDeg) {
    for (Item& item : groups.back()) item.azimuth -= 360.0;
    groups.front().insert(groups.front().begin(), groups.back().begin(), groups.back().end());
    groups.pop_back();
  }
  RadialCount out;
  out.inner_radius = cut;
  const std::vector<double> mirrors = mirrorAzimuths(axis.symmetry);
  const double min_length = kRadialMinLengthFraction * plyThickness(radial, axis);
  for (const auto& group : groups) {
    RadialCrack crack;
    crack.r_min = std::numeric_limits<double>::infinity();
    double weighted = 0;
    double nearest_plane[2] = {std::numeric_limits<double>::infinity(),
                               std::numeric_limits<double>::infinity()};
    for (const Item& item : group) {
      crack.area += item.area;
      weighted += item.area * item.azimuth;
      for (const Point3& p : radial[item.index].reference) {
        const double r = radiusOf(p, axis);
        crack.r_min = std::min(crack.r_min, r);
        crack.r_max = std::max(crack.r_max, r);
      }
      for (std::size_t k = 0; k < mirrors.size(); ++k)
        nearest_plane[k] = std::min(nearest_plane[k], std::abs(item.azimuth - mirrors[k]));
    }
    crack.triangles = group.size();
    crack.azimuth_deg = crack.area > 0 ? weighted / crack.area : group.front().azimuth;
    if (crack.azimuth_deg <= -180.0) crack.azimuth_deg += 360.0;
    crack.length = crack.r_max - crack.r_min;
    if (crack.length < min_length) {
      ++out.short_groups;
      out.short_groups_area += crack.area;
      continue;
    }
    // A crack within half the gap of a mirror plane is within the gap of its own image there:
    // the two are one crack of the full pane.
    int copies = symmetryCopies(axis.symmetry);
    for (std::size_t k = 0; k < mirrors.size(); ++k)
      if (nearest_plane[k] <= 0.5 * kRadialGapDeg) copies /= 2;
    crack.full_pane_copies = std::max(copies, 1);
    out.full_pane_count += static_cast<std::size_t>(crack.full_pane_copies);
    out.cracks.push_back(crack);
  }
  out.model_count = out.cracks.size();
  return out;
}

}  // namespace

RadialCount countRadialCracks(std::span<const CrackTriangle> radial, const ImpactAxis3d& axis) {
  RadialCount best = radialCracksOutside(radial, axis, 0.0);
  const double h = plyThickness(radial, axis);
  if (!(h > 0)) return best;
  double farthest = 0;
  for (const CrackTriangle& t : radial)
    farthest = std::max(farthest, measureTriangle(t, axis).radius);
  const double step = std::max(kRadialCutStepFraction * h, farthest / kRadialCutSteps);
  for (double cut = step; cut < farthest; cut += step) {
    RadialCount outside = radialCracksOutside(radial, axis, cut);
    if (outside.model_count > best.model_count) best = std::move(outside);
  }
  return best;
}

std::vector<CircumferentialCrack> findCircumferentialCracks(
    std::span<const CrackTriangle> circumferential, const ImpactAxis3d& axis) {
  struct Item {
    TriangleMeasure m;
    double size;
  };
  std::vector<Item> items;
  for (const CrackTriangle& t : circumferential)
    items.push_back({measureTriangle(t, axis), longestEdge(t.reference)});
  std::sort(items.begin(), items.end(),
            [](const Item& a, const Item& b) { return a.m.radius < b.m.radius; });
  std::vector<CircumferentialCrack> rings;
  double previous_radius = 0, previous_size = 0;
  double weighted = 0, azimuth_min = 0, azimuth_max = 0;
  auto close = [&] {
    CircumferentialCrack& ring = rings.back();
    ring.radius = ring.area > 0 ? weighted / ring.area : ring.r_min;
    ring.arc_deg = azimuth_max - azimuth_min;
  };
  for (const Item& item : items) {
    if (rings.empty() || item.m.radius - previous_radius >= std::max(previous_size, item.size)) {
      if (!rings.empty()) close();
      rings.emplace_back();
      rings.back().r_min = item.m.radius;
      weighted = 0;
      azimuth_min = azimuth_max = item.m.azimuth_deg;
    }
    CircumferentialCrack& ring = rings.back();
    ring.r_max = item.m.radius;
    ring.area += item.m.area;
    ++ring.triangles;
    weighted += item.m.area * item.m.radius;
    azimuth_min = std::min(azimuth_min, item.m.azimuth_deg);
    azimuth_max = std::max(azimuth_max, item.m.azimuth_deg);
    previous_radius = item.m.radius;
    previous_size = item.size;
  }
  if (!rings.empty()) close();
  return rings;
}

Cone3d fitCone3d(std::span<const CrackTriangle> cone, const ImpactAxis3d& axis) {
  Cone3d out;
  out.triangles = cone.size();
  if (cone.size() < kConeMinTriangles) return out;
  // The meridional section (r, z): the 2D cone's flank in it, fitted as the 2D report fits one.
  std::vector<Point2> meridional;
  double weighted_tilt = 0, lowest = std::numeric_limits<double>::infinity();
  for (const CrackTriangle& t : cone) {
    const TriangleMeasure m = measureTriangle(t, axis);
    out.area += m.area;
    weighted_tilt += m.area * m.tilt_deg;
    for (const Point3& p : t.reference) {
      meridional.push_back({radiusOf(p, axis), p[2]});
      lowest = std::min(lowest, p[2]);
    }
  }
  const std::optional<LineFit> line = fitLineTotalLeastSquares(meridional);
  if (!line || !(std::abs(line->direction[0]) > 0)) return out;
  out.found = true;
  out.facet_angle_deg = out.area > 0 ? weighted_tilt / out.area : 0.0;
  const double slope = line->direction[1] / line->direction[0];  // dz/dr
  out.angle_deg = std::atan(std::abs(slope)) * kDeg;
  out.rms_residual = line->rms_residual;
  const auto radiusAt = [&](double z) {
    return line->centroid[0] + (z - line->centroid[1]) / slope;
  };
  out.start_radius = std::abs(slope) > 0 ? radiusAt(axis.z_top) : line->centroid[0];
  out.depth = axis.z_top - lowest;
  out.base_radius = std::abs(slope) > 0 ? radiusAt(lowest) : line->centroid[0];
  return out;
}

}  // namespace fdem::postprocess
