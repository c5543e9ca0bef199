// The 3D crack pattern against known answers: crack triangles laid on vertical planes through the
// impact axis at chosen azimuths (radial), on cylinders of chosen radii (circumferential), on cones
// of chosen angle to the surface (cone), flat (lateral), near the axis (median), and of the
// interface and tear kinds; radial counts in a full and a quarter model with its mirror images.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "fdem/postprocess/crack_network3d.hpp"

namespace fdem::postprocess {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRad = kPi / 180.0;
// Plies as the ball example's: glass 4.76 mm, interlayer 1.52 mm, glass 4.76 mm, z = 0 the bottom.
constexpr double kGlass = 4.76e-3, kInterlayer = 1.52e-3;
constexpr double kTop = 2 * kGlass + kInterlayer;

ImpactAxis3d axis(PaneSymmetry symmetry = PaneSymmetry::kNone, double contact_radius = 1e-3) {
  ImpactAxis3d a;
  a.z_top = kTop;
  a.contact_radius = contact_radius;
  a.symmetry = symmetry;
  a.plies = {{kGlass + kInterlayer, kTop}, {kGlass, kGlass + kInterlayer}, {0.0, kGlass}};
  return a;
}

CrackTriangle triangle(const Point3& p, const Point3& q, const Point3& r, int layer = 0,
                       int kind = kJointKindCrack) {
  CrackTriangle t;
  t.reference = {p, q, r};
  t.current = t.reference;
  t.layer = layer;
  t.kind = kind;
  t.broken = 1;
  return t;
}

Point3 polar(double r, double azimuth_deg, double z) {
  return {r * std::cos(azimuth_deg * kRad), r * std::sin(azimuth_deg * kRad), z};
}

// A radial crack: the vertical strip r_from … r_to, z_lo … z_hi in the plane at the azimuth,
// `segments` quads of two triangles each. With wiggle_deg, every other joint between quads is
// moved sideways so that each quad's plane is turned by that angle from the radial plane, one way
// and the other (a crack through an unstructured mesh zig-zags).
std::vector<CrackTriangle> radialStrip(double azimuth_deg, double r_from, double r_to, double z_lo,
                                       double z_hi, int layer, int segments = 4,
                                       double wiggle_deg = 0.0) {
  const double u[2] = {std::cos(azimuth_deg * kRad), std::sin(azimuth_deg * kRad)};
  const double step = (r_to - r_from) / segments;
  auto at = [&](int s, double z) {
    const double r = r_from + step * s;
    const double side = s % 2 ? step * std::tan(wiggle_deg * kRad) : 0.0;
    return Point3{r * u[0] - side * u[1], r * u[1] + side * u[0], z};
  };
  std::vector<CrackTriangle> out;
  for (int s = 0; s < segments; ++s) {
    out.push_back(triangle(at(s, z_lo), at(s + 1, z_lo), at(s + 1, z_hi), layer));
    out.push_back(triangle(at(s, z_lo), at(s + 1, z_hi), at(s, z_hi), layer));
  }
  return out;
}

// An arc of a vertical cylinder of radius r: chords of `step_deg` between the azimuths.
std::vector<CrackTriangle> cylinderArc(double r, double from_deg, double to_deg, double z_lo,
                                       double z_hi, int layer, double step_deg = 5.0) {
  std::vector<CrackTriangle> out;
  for (double a = from_deg; a < to_deg - 1e-9; a += step_deg) {
    const double b = std::min(a + step_deg, to_deg);
    out.push_back(triangle(polar(r, a, z_lo), polar(r, b, z_lo), polar(r, b, z_hi), layer));
    out.push_back(triangle(polar(r, a, z_lo), polar(r, b, z_hi), polar(r, a, z_hi), layer));
  }
  return out;
}

// A cone opening down and away from the axis at angle_deg to the surface, from the ring of radius
// r_ring at z_top down by `depth`, between the azimuths.
std::vector<CrackTriangle> coneBand(double angle_deg, double r_ring, double depth, double from_deg,
                                    double to_deg, double step_deg = 5.0, int rows = 3) {
  std::vector<CrackTriangle> out;
  const double run = depth / std::tan(angle_deg * kRad);
  for (int i = 0; i < rows; ++i) {
    const double z0 = kTop - depth * i / rows, z1 = kTop - depth * (i + 1) / rows;
    const double r0 = r_ring + run * i / rows, r1 = r_ring + run * (i + 1) / rows;
    for (double a = from_deg; a < to_deg - 1e-9; a += step_deg) {
      const double b = a + step_deg;
      out.push_back(triangle(polar(r0, a, z0), polar(r0, b, z0), polar(r1, b, z1)));
      out.push_back(triangle(polar(r0, a, z0), polar(r1, b, z1), polar(r1, a, z1)));
    }
  }
  return out;
}

std::vector<CrackTriangle> ofClass(const std::vector<CrackTriangle>& all, const ImpactAxis3d& a,
                                   CrackClass3d wanted) {
  std::vector<CrackTriangle> out;
  for (const CrackTriangle& t : all)
    if (classifyCrackTriangle(t, a) == wanted) out.push_back(t);
  return out;
}

void append(std::vector<CrackTriangle>& to, const std::vector<CrackTriangle>& more) {
  to.insert(to.end(), more.begin(), more.end());
}

TEST(CrackClasses3d, EachFamilyIsItsClass) {
  const ImpactAxis3d a = axis();
  const double bottom_lo = 0.0, bottom_hi = kGlass;  // ply 2 (the inner glass)
  for (const auto& t : radialStrip(30.0, 3e-3, 20e-3, bottom_lo, bottom_hi, 2, 4, 12.0))
    EXPECT_EQ(classifyCrackTriangle(t, a), CrackClass3d::kRadial);
  for (const auto& t : cylinderArc(10e-3, 0.0, 90.0, bottom_lo, bottom_hi, 2))
    EXPECT_EQ(classifyCrackTriangle(t, a), CrackClass3d::kCircumferential);
  for (const auto& t : coneBand(22.0, 1.5e-3, 2e-3, 0.0, 90.0))
    EXPECT_EQ(classifyCrackTriangle(t, a), CrackClass3d::kCone);
  // Flat in the inner glass: lateral.
  const double z = 0.5 * kGlass;
  EXPECT_EQ(classifyCrackTriangle(triangle({5e-3, 0, z}, {6e-3, 0, z}, {5e-3, 1e-3, z}, 2), a),
            CrackClass3d::kLateral);
  // Vertical in the impacted ply within half its thickness of the axis: median, whatever its
  // orientation; the same plane 5 mm out is radial.
  for (const auto& t : radialStrip(60.0, 0.2e-3, 2.0e-3, kTop - 3e-3, kTop, 0, 2))
    EXPECT_EQ(classifyCrackTriangle(t, a), CrackClass3d::kMedian);
  for (const auto& t : radialStrip(60.0, 5e-3, 8e-3, kTop - 3e-3, kTop, 0, 2))
    EXPECT_EQ(classifyCrackTriangle(t, a), CrackClass3d::kRadial);
  // Kinds before geometry.
  const CrackTriangle flat = triangle({5e-3, 0, kGlass}, {6e-3, 0, kGlass}, {5e-3, 1e-3, kGlass});
  CrackTriangle debond = flat, tear = flat;
  debond.kind = kJointKindInterface;
  tear.kind = kJointKindTear;
  EXPECT_EQ(classifyCrackTriangle(debond, a), CrackClass3d::kInterfaceDebond);
  EXPECT_EQ(classifyCrackTriangle(tear, a), CrackClass3d::kInterlayerTear);
  // A cone opening towards the axis as it goes down (an inverted cone) is not the Hertzian cone;
  // nor is a cone band in the inner ply, nor one whose ring lies far outside the contact.
  for (auto t : coneBand(22.0, 1.5e-3, 2e-3, 0.0, 90.0)) {
    for (Point3& p : t.reference) p[2] = 2 * kTop - 2e-3 - p[2];  // mirrored in depth
    EXPECT_NE(classifyCrackTriangle(t, a), CrackClass3d::kCone);
  }
  for (auto t : coneBand(22.0, 1.5e-3, 2e-3, 0.0, 90.0)) {
    t.layer = 2;
    EXPECT_NE(classifyCrackTriangle(t, a), CrackClass3d::kCone);
  }
  for (const auto& t : coneBand(22.0, 9e-3, 2e-3, 0.0, 90.0))
    EXPECT_NE(classifyCrackTriangle(t, a), CrackClass3d::kCone);
  // Halfway between the radial plane and the cylinder (45°): neither family.
  const Point3 c = polar(10e-3, 0.0, 0.0);
  const Point3 along{std::cos(45 * kRad) * 1e-3, std::sin(45 * kRad) * 1e-3, 0};
  EXPECT_EQ(classifyCrackTriangle(
                triangle(c, {c[0] + along[0], c[1] + along[1], 0}, {c[0], c[1], 2e-3}, 2), a),
            CrackClass3d::kOther);
  EXPECT_EQ(crackClass3dName(CrackClass3d::kCircumferential), "circumferential");
}

TEST(CrackClasses3d, RadialCracksCountedByAzimuthInAFullModel) {
  const ImpactAxis3d a = axis();
  std::vector<CrackTriangle> all;
  // Five cracks 72° apart; the one at 180° has triangles on both sides of ±180°.
  for (double azimuth : {36.0, 108.0, -36.0, -108.0})
    append(all, radialStrip(azimuth, 2e-3, 14e-3, 0, kGlass, 2, 4, 8.0));
  append(all, radialStrip(178.5, 2e-3, 14e-3, 0, kGlass, 2, 2));
  append(all, radialStrip(-178.5, 2e-3, 14e-3, 0, kGlass, 2, 2));
  const auto radial = ofClass(all, a, CrackClass3d::kRadial);
  ASSERT_EQ(radial.size(), all.size());
  const RadialCount count = countRadialCracks(radial, a);
  EXPECT_EQ(count.model_count, 5u);
  EXPECT_EQ(count.full_pane_count, 5u);
  for (const RadialCrack& c : count.cracks) {
    EXPECT_NEAR(c.r_min, 2e-3, 1e-9);
    EXPECT_NEAR(c.r_max, 14e-3, 1e-9);
    EXPECT_NEAR(c.length, 12e-3, 1e-9);
    EXPECT_EQ(c.full_pane_copies, 1);
  }
  // The one across ±180° is one crack at 180°.
  bool across = false;
  for (const RadialCrack& c : count.cracks)
    if (std::abs(std::abs(c.azimuth_deg) - 180.0) < 1.0) across = true;
  EXPECT_TRUE(across);
}

TEST(CrackClasses3d, QuarterModelCountsItsMirrorImages) {
  const ImpactAxis3d a = axis(PaneSymmetry::kQuarter);
  std::vector<CrackTriangle> all;
  // Two cracks inside the quarter (each stands for four), one 2° from the plane y = 0 (it and its
  // image across that plane are one crack: two in the full pane), lengths 8, 10 and 12 mm.
  append(all, radialStrip(30.0, 2e-3, 10e-3, 0, kGlass, 2));
  append(all, radialStrip(60.0, 2e-3, 12e-3, 0, kGlass, 2));
  append(all, radialStrip(2.0, 2e-3, 14e-3, 0, kGlass, 2));
  // A group of radial facets 2 mm long (under half the 4.76 mm ply): not a radial crack.
  append(all, radialStrip(45.0, 8e-3, 10e-3, 0, kGlass, 2, 1));
  const RadialCount count = countRadialCracks(ofClass(all, a, CrackClass3d::kRadial), a);
  EXPECT_EQ(count.short_groups, 1u);
  EXPECT_NEAR(count.short_groups_area, 2e-3 * kGlass, 1e-12);
  ASSERT_EQ(count.model_count, 3u);
  EXPECT_EQ(count.full_pane_count, 4u + 4u + 2u);
  ASSERT_EQ(count.cracks.size(), 3u);  // by azimuth: 2°, 30°, 60°
  EXPECT_EQ(count.inner_radius, 0.0);
  EXPECT_NEAR(count.cracks[0].azimuth_deg, 2.0, 1e-6);
  EXPECT_EQ(count.cracks[0].full_pane_copies, 2);
  EXPECT_NEAR(count.cracks[0].length, 12e-3, 1e-9);
  EXPECT_NEAR(count.cracks[1].azimuth_deg, 30.0, 1e-6);
  EXPECT_EQ(count.cracks[1].full_pane_copies, 4);
  EXPECT_NEAR(count.cracks[1].length, 8e-3, 1e-9);
  EXPECT_NEAR(count.cracks[2].length, 10e-3, 1e-9);
  EXPECT_EQ(symmetryCopies(PaneSymmetry::kQuarter), 4);
}

TEST(CrackClasses3d, ShatteredCoreLeftOutOfTheCount) {
  const ImpactAxis3d a = axis(PaneSymmetry::kQuarter);
  // Two cracks at 20° and 70° from 1 to 12 mm, and a core within 2.2 mm where radial facets
  // stand at every 4° (a shattered zone): counted from all triangles they are one group.
  std::vector<CrackTriangle> all = radialStrip(20.0, 1e-3, 12e-3, 0, kGlass, 2, 11);
  append(all, radialStrip(70.0, 1e-3, 12e-3, 0, kGlass, 2, 11));
  for (double azimuth = 0.0; azimuth <= 90.0; azimuth += 4.0)
    append(all, radialStrip(azimuth, 1.0e-3, 2.2e-3, 0, kGlass, 2, 1));
  const RadialCount count = countRadialCracks(ofClass(all, a, CrackClass3d::kRadial), a);
  EXPECT_EQ(count.model_count, 2u);
  EXPECT_EQ(count.full_pane_count, 8u);
  // The first cut beyond the core's centroids (≤ 1.8 mm), in steps of half the 4.76 mm ply.
  EXPECT_NEAR(count.inner_radius, 0.5 * kGlass, 1e-12);
  ASSERT_EQ(count.cracks.size(), 2u);
  EXPECT_NEAR(count.cracks[0].azimuth_deg, 20.0, 1e-6);
  EXPECT_NEAR(count.cracks[1].r_max, 12e-3, 1e-9);
}

TEST(CrackClasses3d, CircumferentialRingsByRadius) {
  const ImpactAxis3d a = axis(PaneSymmetry::kQuarter);
  std::vector<CrackTriangle> all = cylinderArc(8e-3, 0.0, 90.0, 0, kGlass, 2);
  append(all, cylinderArc(14e-3, 10.0, 70.0, 0, kGlass, 2));
  const auto rings = findCircumferentialCracks(ofClass(all, a, CrackClass3d::kCircumferential), a);
  ASSERT_EQ(rings.size(), 2u);
  // Chords of 5°: their centroids lie at r cos(2.5°) … r, so the mean is within 0.1 % of r.
  EXPECT_NEAR(rings[0].radius, 8e-3, 8e-6);
  EXPECT_NEAR(rings[1].radius, 14e-3, 14e-6);
  // A chord's two triangles have their centroids a third and two thirds along it (1.666° and
  // 3.334° into a 5° chord): from 1.666° to 88.334°, and from 11.666° to 68.334°.
  EXPECT_NEAR(rings[0].arc_deg, 86.6676, 1e-3);
  EXPECT_NEAR(rings[1].arc_deg, 56.6676, 1e-3);
  EXPECT_EQ(rings[0].triangles, 36u);
}

TEST(CrackClasses3d, ConeAngleToTheSurface) {
  for (double angle : {22.0, 35.0}) {
    const ImpactAxis3d a = axis(PaneSymmetry::kQuarter);
    const auto cone = ofClass(coneBand(angle, 1.5e-3, 2.4e-3, 0.0, 90.0), a, CrackClass3d::kCone);
    ASSERT_EQ(cone.size(), 2u * 18u * 3u) << angle;
    const Cone3d fit = fitCone3d(cone, a);
    ASSERT_TRUE(fit.found);
    // The vertices lie exactly on the cone's meridian lines: the fit recovers the angle.
    EXPECT_NEAR(fit.angle_deg, angle, 1e-6);
    EXPECT_NEAR(fit.facet_angle_deg, angle, 0.5);  // chords of 5° tilt a little off the meridian
    EXPECT_NEAR(fit.start_radius, 1.5e-3, 1e-9);
    EXPECT_NEAR(fit.depth, 2.4e-3, 1e-9);
    EXPECT_NEAR(fit.base_radius, 1.5e-3 + 2.4e-3 / std::tan(angle * kRad), 1e-9);
    EXPECT_LT(fit.rms_residual, 1e-9);
  }
  EXPECT_FALSE(fitCone3d({}, axis()).found);
}

}  // namespace
}  // namespace fdem::postprocess
