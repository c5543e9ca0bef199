// The crack pattern of a 3D run: each crack triangle (an opened facet joint) classified against
// the vertical impact axis (radial, circumferential, cone, median, lateral, interface debond,
// interlayer tear), radial cracks counted by azimuth (with a quarter model's mirror images),
// circumferential rings found by radius, and the Hertzian cone's angle to the surface.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "fdem/postprocess/cone.hpp"
#include "fdem/postprocess/crack_network.hpp"

namespace fdem::postprocess {

using Point3 = std::array<double, 3>;  // m, (x, y, z) with z up

// One facet joint of a 3D cracks file (a triangle at the joint's mid-surface).
struct CrackTriangle {
  std::array<Point3, 3> reference{};  // points − displacement: the facet in the undeformed pane
  std::array<Point3, 3> current{};
  int broken = 0;          // 0 damaged, 1 broken, 2 released
  double break_time = -1;  // s
  double damage = 0;
  int mode = 0;
  int kind = kJointKindCrack;
  int layer = 0;          // ply of the joint's first element
  double dissipated = 0;  // J
};

// The model's extent in plan and the mirror planes a symmetric model stands for. A quarter model
// is x ≥ 0, y ≥ 0 about the impact point (its mirror planes x = x0 and y = y0); a half model is
// x ≥ x0 (the plane x = x0, as in 2D).
enum class PaneSymmetry { kNone, kHalf, kQuarter };
struct ImpactAxis3d {
  double x0 = 0, y0 = 0;      // m, the vertical impact axis
  double z_top = 0;           // m, the impacted surface (the top face of ply 0)
  double contact_radius = 0;  // m, 0 when not known
  PaneSymmetry symmetry = PaneSymmetry::kNone;
  std::vector<PlyBounds> plies;  // per ply, z faces (y_bottom/y_top hold z here)
};
// How many copies of the model the full pane is (1, 2 or 4).
int symmetryCopies(PaneSymmetry symmetry);

enum class CrackClass3d {
  kRadial,
  kCircumferential,
  kCone,
  kMedian,
  kLateral,
  kInterfaceDebond,
  kInterlayerTear,
  kOther
};
inline constexpr std::size_t kCrackClass3dCount = 8;
std::string_view crackClass3dName(CrackClass3d c);  // "radial", "circumferential", …

// Angular tolerances of the classification (degrees). A crack runs along the facets of an
// unstructured tetrahedral mesh, whose orientations scatter about the crack surface's by up to
// about 30°: the tolerances keep most facets of a straight crack in its class, and leave the band
// between two families (radial and circumferential) to `other` so that neither takes the other's.
// The facet's tilt is the angle of its plane to the horizontal (acos |n_z|): 0° lateral, 90°
// vertical.
inline constexpr double kLateralMaxTiltDeg = 20.0;   // as the 2D rule's lateral_max_deg
inline constexpr double kVerticalMinTiltDeg = 60.0;  // as the 2D rule's vertical_min_deg
// A vertical facet is radial when its plane is within this of the vertical plane through the axis
// and its centroid, circumferential when within this of the cylinder about the axis there.
inline constexpr double kFamilyToleranceDeg = 30.0;
// The cone's tilt window, that of the 2D rule (cone_min_deg, cone_max_deg): Hertz ≈ 22°.
inline constexpr double kConeMinTiltDeg = 10.0;
inline constexpr double kConeMaxTiltDeg = 50.0;
// The cone starts at the contact ring: the facet's plane, followed up its slope, meets the
// impacted surface no farther from the axis than kConeRingMaxFactor contact radii plus
// kConeSurfaceBand ply thicknesses (one ply thickness when the contact radius is unknown).
inline constexpr double kConeRingMaxFactor = 3.0;
inline constexpr double kConeSurfaceBand = 0.1;
// Median: a vertical facet of the impacted ply within max(contact radius, kMedianRadiusFraction ·
// ply thickness) of the axis, whatever its azimuthal orientation (on the axis the radial direction
// is undefined), as the 2D rule's median_offset.
inline constexpr double kMedianRadiusFraction = 0.5;

// The rules, in order (the first that holds wins), for a triangle of reference centroid c at
// distance r from the axis, unit normal n, tilt θ = acos |n_z|, in a ply h thick:
//  1. kind interface → interface debond; kind tear → interlayer tear.
//  2. cone: layer 0; kConeMinTiltDeg ≤ θ ≤ kConeMaxTiltDeg; the normal's horizontal part within
//     kFamilyToleranceDeg of the radial direction and n_r n_z > 0 (the surface goes down as it
//     goes out: a cone opening away from the axis); its plane meets z_top at a radius in
//     [−kConeSurfaceBand h, ring max] (above).
//  3. lateral: θ ≤ kLateralMaxTiltDeg.
//  4. inclined (θ < kVerticalMinTiltDeg): other.
//  5. median: layer 0 and r ≤ max(contact radius, kMedianRadiusFraction h).
//  6. radial: the plane within kFamilyToleranceDeg of the radial plane (n ⟂ e_r).
//  7. circumferential: the plane within kFamilyToleranceDeg of the cylinder (n ∥ e_r).
//  8. other (also a triangle of no area, or a layer outside the plies).
CrackClass3d classifyCrackTriangle(const CrackTriangle& triangle, const ImpactAxis3d& axis);

// Geometry of one triangle (reference configuration) relative to the axis.
struct TriangleMeasure {
  Point3 centroid{};
  Point3 normal{};         // unit; zero for a degenerate triangle
  double area = 0;         // m²
  double radius = 0;       // m, of the centroid from the axis
  double azimuth_deg = 0;  // of the centroid about the axis, (−180, 180]
  double tilt_deg = 0;     // plane to horizontal
};
TriangleMeasure measureTriangle(const CrackTriangle& triangle, const ImpactAxis3d& axis);

// One radial crack: radial triangles of one ply whose azimuths are within kRadialGapDeg of each
// other's (in azimuth order).
struct RadialCrack {
  double azimuth_deg = 0;       // area-weighted mean of its triangles' centroid azimuths
  double r_min = 0, r_max = 0;  // m, of its triangles' vertices from the axis (outside the
                                // count's inner radius)
  double length = 0;            // m, r_max − r_min (its radial extent)
  double area = 0;              // m²
  std::size_t triangles = 0;
  // In the full pane, the crack and its mirror images are one crack when it lies within
  // kRadialGapDeg / 2 of a mirror plane; copies = how many cracks of the full pane it stands for.
  int full_pane_copies = 1;
};
// Two radial triangles further apart in azimuth than this belong to different cracks: a crack
// that wanders by one element e at radius r drifts by e/r, a few degrees where they are counted,
// and up to 36 cracks about the axis stay apart.
inline constexpr double kRadialGapDeg = 10.0;
// A radial crack runs outward: a group of radial triangles whose radial extent is under this
// fraction of its ply's thickness (a facet or two of another crack that happen to face the
// radial way, on a mesh whose facets scatter in orientation) is not counted as one.
inline constexpr double kRadialMinLengthFraction = 0.5;

// Near the impact a shattered zone holds facets of every orientation, and its radial ones join
// every azimuth into one group. So the count leaves out the triangles within an inner radius:
// the smallest of 0, s, 2s, … (s = max(kRadialCutStepFraction · ply thickness, farthest radial
// centroid / kRadialCutSteps)) that gives the most cracks (cutting further only loses the
// shorter cracks).
inline constexpr double kRadialCutStepFraction = 0.5;
inline constexpr int kRadialCutSteps = 64;

struct RadialCount {
  double inner_radius = 0;          // m, the triangles nearer the axis are not counted
  std::vector<RadialCrack> cracks;  // of the model, by azimuth
  std::size_t model_count = 0;      // cracks in the modelled part
  std::size_t full_pane_count = 0;  // in the full pane the model represents (mirror images in)
  // Groups shorter than kRadialMinLengthFraction of the ply thickness, not counted above.
  std::size_t short_groups = 0;
  double short_groups_area = 0;  // m²
};
// From triangles already classified radial, of one ply (the first triangle's layer gives the
// ply's thickness from axis.plies).
RadialCount countRadialCracks(std::span<const CrackTriangle> radial, const ImpactAxis3d& axis);

// One circumferential crack (a ring or an arc of one): circumferential triangles of one ply whose
// centroid radii, in order, differ by less than the larger in-plane size of the two (their longest
// edge), so that the facets of one ring, whatever the mesh, stay together.
struct CircumferentialCrack {
  double radius = 0;            // m, area-weighted mean centroid radius
  double r_min = 0, r_max = 0;  // m, of its centroids
  double arc_deg = 0;           // the azimuth span of its centroids in the model
  double area = 0;              // m²
  std::size_t triangles = 0;
};
std::vector<CircumferentialCrack> findCircumferentialCracks(
    std::span<const CrackTriangle> circumferential, const ImpactAxis3d& axis);

// The cone: a total-least-squares line through the cone triangles' vertices in the meridional
// (r, z) plane; its angle to the surface as the 2D cone's (docs/output.md `cone`: 0° parallel to
// the surface; Hertz ≈ 22°).
struct Cone3d {
  bool found = false;
  double angle_deg = 0;        // of the fitted line to the surface
  double facet_angle_deg = 0;  // area-weighted mean tilt of the triangles (a check on the fit)
  double start_radius = 0;     // m, where the fitted line meets z_top
  double depth = 0;            // m, z_top − the lowest vertex
  double base_radius = 0;      // m, the fitted line's radius at that depth
  double rms_residual = 0;     // m
  double area = 0;             // m²
  std::size_t triangles = 0;
};
// Needs at least kConeMinTriangles triangles (fewer: not found).
inline constexpr std::size_t kConeMinTriangles = 3;
Cone3d fitCone3d(std::span<const CrackTriangle> cone, const ImpactAxis3d& axis);

}  // namespace fdem::postprocess
