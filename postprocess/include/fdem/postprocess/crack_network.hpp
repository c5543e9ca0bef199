// The crack network of a 2D frame: broken joints (line segments) merged at coincident ends into a
// graph, its polylines between branch and end points with their length, ply, kind, initiation and
// orientation, and each polyline's class relative to the impact (cone, median, flexural, lateral,
// interface debond, interlayer tear).
#pragma once

#include <array>
#include <cstddef>
#include <map>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "fdem/postprocess/geometry2d.hpp"

namespace fdem::postprocess {

// The `kind` of a joint in the cracks files.
inline constexpr int kJointKindCrack = 0;      // within a brittle ply
inline constexpr int kJointKindInterface = 1;  // between plies (debonding)
inline constexpr int kJointKindTear = 2;       // within the interlayer

// One broken joint as the solver writes it: a line from the mid-point of one end of the joint
// (its two faces' nodes) to the other's, in the current configuration. Neighbouring joints along
// a crack meet at nearly, not exactly, the same point once the crack opens.
struct CrackSegment {
  Point2 a{};
  Point2 b{};
  double break_time = -1;  // s; < 0 when unknown (not broken, or broken before the run)
  int layer = 0;           // ply of the joint's first element
  int kind = kJointKindCrack;
  int mode = 0;  // 0 none, 1 mode I, 2 mode II, 3 mixed
};

struct CrackNetworkParams {
  // Two segment ends closer than this fraction of the shorter of their two segments are one
  // graph node. A crack's opening is small against its elements, so a quarter of the joint length
  // joins the ends of neighbouring joints and keeps the two ends of one joint apart, on a graded
  // mesh too (the tolerance follows each joint's length).
  double merge_fraction = 0.25;
};

// A chain of segments through nodes of degree 2. It ends at nodes of degree ≠ 2 (branch or end
// points), and also where the next segment has another layer or kind, so that every polyline has
// one layer and one kind. A polyline that closes on itself has closed = true.
struct CrackPolyline {
  std::vector<Point2> points;         // the merged nodes in order, points.size() = segments + 1
  std::vector<std::size_t> segments;  // indices into the input segments, in order
  double length = 0;                  // m, sum of its segments' own lengths
  int layer = 0;
  int kind = kJointKindCrack;
  double initiation_time = -1;  // s, earliest break_time ≥ 0 of its segments; −1 if none
  Point2 initiation_point{};    // mid-point of that segment (of the first if none)
  // Length-weighted mean orientation of the segments as axial data (the mean of the doubled
  // angle, so that a segment and its reverse count alike), as the angle to the surface: 0°
  // parallel to it (x axis), 90° perpendicular.
  double angle_to_surface_deg = 0;
  bool closed = false;
  // Graph nodes at its two ends (0 … CrackNetwork::node_count − 1): polylines that meet at a
  // branch point share it.
  std::size_t first_node = 0;
  std::size_t last_node = 0;
};

struct CrackNetwork {
  std::vector<CrackPolyline> polylines;
  std::size_t node_count = 0;
  std::size_t branch_points = 0;  // nodes of degree ≥ 3
  std::size_t end_points = 0;     // nodes of degree 1
  // Total length (m) by (layer, kind), over all segments.
  std::map<std::pair<int, int>, double> length_by_layer_kind;
  double total_length = 0;
};

// Builds the network in expected linear time: ends are merged through hash grids, one per power
// of two of the segment length. A segment whose two ends merge into one node (a zero-length one,
// or through a chain of merged ends) is kept out of the graph; its length still counts in the
// totals.
CrackNetwork buildCrackNetwork(std::span<const CrackSegment> segments,
                               const CrackNetworkParams& params = {});

// How fast a polyline's crack ran. Each joint's distance along the polyline from the initiation
// joint (between mid-points, counted positive both ways, so a crack initiated inside with two
// running tips is measured by both) against its break time; the speed is the least-squares slope
// of distance on time. Joints without a break time (< 0) are left out.
struct CrackFront {
  std::vector<double> time;      // s, ascending
  std::vector<double> distance;  // m, along the polyline from the initiation joint
  double speed = 0;              // m/s
  bool valid = false;            // false with fewer than two distinct break times
};
CrackFront crackFront(const CrackPolyline& polyline, std::span<const CrackSegment> segments);

enum class CrackClass {
  kCone,
  kMedian,
  kFlexural,
  kLateral,
  kInterfaceDebond,
  kInterlayerTear,
  kOther
};
std::string_view crackClassName(CrackClass c);  // "cone", "median", "flexural", ...

// The faces of one ply, y up: y_bottom < y_top.
struct PlyBounds {
  double y_bottom = 0;
  double y_top = 0;
};

// What the classification measures against: the impact axis x = x_impact, the contact radius,
// and the plies' faces (indexed by layer; plies[0] is the impacted ply, whose top is the impacted
// surface).
struct ImpactGeometry {
  double x_impact = 0;        // m
  double contact_radius = 0;  // m, the largest contact half-width reached
  std::vector<PlyBounds> plies;
};

// The rules, applied in this order to a polyline of ply h thick (the first that holds wins):
//  1. kind interface → interface debond; kind tear → interlayer tear.
//  2. cone: in the impacted ply (layer 0); its upper end within surface_band·h of the impacted
//     surface, at a distance from the impact axis between ring_min_factor·contact_radius and
//     ring_max_factor·contact_radius + surface_band·h; inclined, cone_min_deg ≤ angle ≤
//     cone_max_deg; running outward and down (its lower end farther from the axis).
//  3. flexural: near-vertical (angle ≥ vertical_min_deg) and initiated (the initiation point,
//     or the lower end if none) within surface_band·h of its ply's bottom face (the tension
//     face under bending).
//  4. median: near-vertical, its mid-point within median_offset·h of the impact axis.
//  5. lateral: near-parallel to the surface (angle ≤ lateral_max_deg).
//  6. otherwise other (also when the layer has no PlyBounds).
struct ClassificationParams {
  double surface_band = 0.1;     // fraction of the ply thickness
  double ring_min_factor = 0.8;  // ring radius bounds in contact radii (cone starts just outside)
  double ring_max_factor = 3.0;
  double cone_min_deg = 10.0;  // Hertz: ≈ 22° in soda-lime glass
  double cone_max_deg = 50.0;
  double vertical_min_deg = 60.0;
  double median_offset = 0.5;  // fraction of the ply thickness
  double lateral_max_deg = 20.0;
};

CrackClass classifyCrack(const CrackPolyline& polyline, const ImpactGeometry& impact,
                         const ClassificationParams& params = {});

// Every polyline of the network classified, and the crack length (m) of each class.
struct NetworkClasses {
  std::vector<CrackClass> of_polyline;  // one per network.polylines entry
  std::map<CrackClass, double> length;
};
NetworkClasses classifyNetwork(const CrackNetwork& network, const ImpactGeometry& impact,
                               const ClassificationParams& params = {});
// As above, with the cone already found (the polylines of traced flanks, traceConeFlanks): those
// are cone and the others are classified by the rules without rule 2, so that a short piece of
// crack near the ring is not taken for a cone on its own.
NetworkClasses classifyNetwork(const CrackNetwork& network, const ImpactGeometry& impact,
                               std::span<const std::size_t> cone_polylines,
                               const ClassificationParams& params = {});

// The points of the polylines of one class (e.g. the cone's, for fitCone), in polyline order.
std::vector<Point2> pointsOfClass(const CrackNetwork& network, const NetworkClasses& classes,
                                  CrackClass wanted);

}  // namespace fdem::postprocess
