// Hertzian cone geometry in 2D: a total-least-squares line through each flank's crack points, and
// from it the angle to the surface, the ring (start) radius, the depth and the base radius.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <span>

#include "fdem/postprocess/crack_network.hpp"
#include "fdem/postprocess/geometry2d.hpp"

namespace fdem::postprocess {

// A straight line fitted to points by total least squares (perpendicular distances): it passes
// through the centroid along the principal direction of the points' covariance.
struct LineFit {
  Point2 centroid{};
  Point2 direction{};       // unit vector, the principal direction (sign arbitrary)
  double rms_residual = 0;  // m, root mean square of the perpendicular distances
  double extent_min = 0;    // m, smallest projection of a point on the direction, from centroid
  double extent_max = 0;    // m, largest such projection
  std::size_t count = 0;    // points fitted
};

// Total least squares fit of at least two distinct points; std::nullopt for fewer (or all points
// coincident), where no direction is defined.
std::optional<LineFit> fitLineTotalLeastSquares(std::span<const Point2> points);

// Where the impact is: the impact axis x = x_impact and the top (impacted) surface y = y_top,
// with y up and the glass below y_top.
struct ImpactFrame {
  double x_impact = 0;  // m
  double y_top = 0;     // m
};

// One flank of the cone (the section of a cone by the x–y plane has two: left and right).
struct ConeFlank {
  int side = 0;             // −1 left of the axis (x < x_impact), +1 right
  double angle_deg = 0;     // angle of the fitted line to the surface, 0–90° (Hertz: ≈ 22°)
  double start_radius = 0;  // m, |x − x_impact| where the fitted line meets y = y_top
  double depth = 0;         // m, y_top − y of the fitted segment's deepest end
  double base_radius = 0;   // m, |x − x_impact| of the fitted segment's deepest end
  double rms_residual = 0;  // m, of the fit
  std::size_t point_count = 0;
  // Set by traceConeFlanks: most of the flank runs along one straight row of element edges, so
  // its angle is that of the mesh lines (a structured mesh), not a measurement.
  bool follows_mesh_lines = false;
};

struct ConeFitParams {
  // A flank needs this many points; with fewer it is absent ("no cone" on that side).
  std::size_t min_points = 3;
  // A line within this angle of the surface never meets it usefully: no flank.
  double min_angle_deg = 2.0;
};

// The two flanks of a cone from the points of the cracks classified as cone (any order; the
// points are split by the side of the impact axis they lie on, points on the axis are ignored).
struct ConeFit {
  std::optional<ConeFlank> left;
  std::optional<ConeFlank> right;
  bool found() const { return left.has_value() || right.has_value(); }
  // Mean angle of the flanks found (point-count weighted); 0 when there is no cone.
  double meanAngleDeg() const;
};

// One flank from its points, or std::nullopt ("no cone") when there are too few points or the
// fitted line is within params.min_angle_deg of the surface.
std::optional<ConeFlank> fitConeFlank(std::span<const Point2> points, const ImpactFrame& impact,
                                      const ConeFitParams& params = {});

ConeFit fitCone(std::span<const Point2> cone_points, const ImpactFrame& impact,
                const ConeFitParams& params = {});

// Cone flanks traced through a crack network. On a real run the cone is not one polyline: other
// cracks branch off it, so it is a chain of polylines between branch points. A flank starts at a
// node of the impacted ply's cracks within start_band·h of the impacted surface (h the ply's
// thickness; deep enough to start below a crushed layer under the impactor) and no farther from
// the axis than ring_max_factor·a + start_band·h (a the largest contact radius: the cone starts
// at the contact edge of its time, which may be well inside the largest one). It runs on, node
// by node, along the polyline whose chord keeps going down and away from the axis and turns least
// from the flank's direction so far (start to current node), while that turn is at most
// max_turn_deg. A traced path is a flank when its fitted line is inclined within [min_angle_deg,
// max_angle_deg], its chord reaches min_length_fraction·h, and the fit's rms residual is at most
// max_rms_fraction of the chord. Of the flanks on one side the longest chord is kept.
struct ConeTraceParams {
  double start_band = 0.25;
  double ring_max_factor = 4.0;
  double max_turn_deg = 35.0;
  double min_angle_deg = 10.0;
  // Steeper than the 22° of a static 3D cone: a 2D section under a dynamic impact opens flanks
  // at 30–60° (docs/verification.md, P1); a near-vertical crack is a median or radial one.
  double max_angle_deg = 70.0;
  double min_length_fraction = 0.2;
  double max_rms_fraction = 0.08;
  // A flank follows mesh lines when this fraction of its length lies in joints within
  // mesh_line_tolerance_deg of its fitted direction: its angle is then the mesh's, not the
  // physics' (a straight row of element edges).
  double mesh_line_fraction = 0.8;
  double mesh_line_tolerance_deg = 2.0;
};

struct ConeTrace {
  ConeFit fit;
  std::vector<std::size_t> left_polylines;  // network polyline indices, from the ring down
  std::vector<std::size_t> right_polylines;
  // All flank polylines (left then right), e.g. for classifyNetwork.
  std::vector<std::size_t> polylines() const;
};

// Linear in the polylines of the impacted ply (each path visits a polyline once).
ConeTrace traceConeFlanks(const CrackNetwork& network, const ImpactGeometry& impact,
                          const ConeTraceParams& params = {});

}  // namespace fdem::postprocess
