// Cone flanks traced through a crack network as a real run leaves it: each flank a zig-zag of
// joints cut into several polylines by side branches, under a crushed layer of short cracks at
// the surface, beside a median crack on the axis. The traces recover each flank's angle, keep
// the branches off the flank, and say when a flank runs along one straight mesh line.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "fdem/postprocess/cone.hpp"
#include "fdem/postprocess/crack_network.hpp"

namespace fdem::postprocess {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kPly = 10e-3;       // the impacted ply, y from −10 mm to 0
constexpr double kJoint = 0.2e-3;    // joint length
constexpr double kContact = 0.5e-3;  // contact radius

// Joints from start at angle_deg below the surface, outward on side; with zigzag_deg ≠ 0 the
// joints alternate ± that much about the flank's direction, as on an unstructured mesh.
std::vector<CrackSegment> flank(Point2 start, int side, double angle_deg, double zigzag_deg,
                                int joints) {
  std::vector<CrackSegment> segments;
  Point2 p = start;
  for (int i = 0; i < joints; ++i) {
    const double a = (angle_deg + (i % 2 == 0 ? zigzag_deg : -zigzag_deg)) * kDeg;
    const Point2 q{p[0] + side * kJoint * std::cos(a), p[1] - kJoint * std::sin(a)};
    segments.push_back({p, q, 1e-6 + 1e-8 * i, 0, kJointKindCrack, 1});
    p = q;
  }
  return segments;
}

Point2 endOf(const std::vector<CrackSegment>& segments, std::size_t joint) {
  return segments[joint].b;
}

ImpactGeometry impactGeometry() {
  return {0.0, kContact, {{-kPly, 0.0}}};
}

struct Scene {
  std::vector<CrackSegment> segments;
  std::size_t branch_first = 0, branch_count = 0;
};

Scene realisticNetwork(double left_angle, double right_angle, double zigzag_deg) {
  Scene scene;
  auto add = [&](const std::vector<CrackSegment>& s) {
    scene.segments.insert(scene.segments.end(), s.begin(), s.end());
  };
  // The crushed layer: short horizontal and vertical joints in the top 0.4 mm near the axis.
  for (int i = -4; i < 4; ++i)
    for (int j = 0; j < 2; ++j) {
      const double x = i * kJoint, y = -j * kJoint;
      scene.segments.push_back({{x, y}, {x + kJoint, y}, 1e-6, 0, kJointKindCrack, 2});
      scene.segments.push_back({{x, y}, {x, y - kJoint}, 1e-6, 0, kJointKindCrack, 2});
    }
  // The flanks start at the crushed layer's lower corners, r = 0.6 mm, y = −0.2 mm.
  const auto left = flank({-3 * kJoint, -kJoint}, -1, left_angle, zigzag_deg, 30);
  const auto right = flank({3 * kJoint, -kJoint}, +1, right_angle, zigzag_deg, 30);
  add(left);
  add(right);
  // Side branches off each flank: lateral cracks going outward, horizontally.
  scene.branch_first = scene.segments.size();
  for (const auto* f : {&left, &right})
    for (std::size_t at : {9u, 19u}) {
      const Point2 p = endOf(*f, at);
      const int side = p[0] < 0 ? -1 : 1;
      for (int k = 0; k < 5; ++k)
        scene.segments.push_back({{p[0] + side * k * kJoint, p[1]},
                                  {p[0] + side * (k + 1) * kJoint, p[1]},
                                  2e-6,
                                  0,
                                  kJointKindCrack,
                                  1});
    }
  scene.branch_count = scene.segments.size() - scene.branch_first;
  // A median crack straight down the axis from the crushed layer.
  for (int k = 0; k < 20; ++k)
    scene.segments.push_back(
        {{0.0, -(2 + k) * kJoint}, {0.0, -(3 + k) * kJoint}, 3e-6, 0, kJointKindCrack, 1});
  return scene;
}

TEST(PostConeTrace, FlanksCutByBranchesUnderACrushedLayerAreRecovered) {
  const Scene scene = realisticNetwork(40.0, 30.0, 12.0);
  const CrackNetwork network = buildCrackNetwork(scene.segments);
  const ConeTrace trace = traceConeFlanks(network, impactGeometry());
  ASSERT_TRUE(trace.fit.left.has_value());
  ASSERT_TRUE(trace.fit.right.has_value());
  EXPECT_NEAR(trace.fit.left->angle_deg, 40.0, 1.0);
  EXPECT_NEAR(trace.fit.right->angle_deg, 30.0, 1.0);
  // Each flank is more than one polyline (the branches cut it) and holds all 30 joints.
  EXPECT_GE(trace.left_polylines.size(), 3u);
  EXPECT_GE(trace.right_polylines.size(), 3u);
  for (const auto* side : {&trace.left_polylines, &trace.right_polylines}) {
    std::size_t joints = 0;
    for (std::size_t i : *side) joints += network.polylines[i].segments.size();
    EXPECT_EQ(joints, 30u);
    // No branch joint and no crushed-layer or median joint is on a flank.
    for (std::size_t i : *side)
      for (std::size_t s : network.polylines[i].segments) {
        EXPECT_GE(s, 32u) << "crushed-layer joint on a flank";
        EXPECT_LT(s, scene.branch_first) << "branch or median joint on a flank";
      }
  }
  // 30 joints of 0.2 mm at 40°: depth 0.2 mm + 30·0.2·sin 40° (the zig-zag's mean), within one
  // joint.
  EXPECT_NEAR(trace.fit.left->depth,
              kJoint + 30 * kJoint * std::sin(40 * kDeg) * std::cos(12 * kDeg), kJoint);
  EXPECT_FALSE(trace.fit.left->follows_mesh_lines);
  EXPECT_FALSE(trace.fit.right->follows_mesh_lines);

  // With the flanks given, the network's classes: flanks cone, branches lateral, the axis median.
  const NetworkClasses classes =
      classifyNetwork(network, impactGeometry(), trace.polylines(), ClassificationParams{});
  // (The crushed layer's short vertical joints near the axis count as median too.)
  const std::size_t median_first = scene.branch_first + scene.branch_count;
  double cone = 0, branch_lateral = 0, axis_median = 0;
  for (std::size_t i = 0; i < network.polylines.size(); ++i) {
    const auto c = classes.of_polyline[i];
    const CrackPolyline& line = network.polylines[i];
    if (c == CrackClass::kCone) cone += line.length;
    const std::size_t s = line.segments.front();
    if (c == CrackClass::kLateral && s >= scene.branch_first && s < median_first)
      branch_lateral += line.length;
    for (std::size_t k : line.segments)  // the axis crack may continue a crushed-layer joint
      if (c == CrackClass::kMedian && k >= median_first) axis_median += kJoint;
  }
  EXPECT_NEAR(cone, 60 * kJoint, 1e-9);
  EXPECT_NEAR(branch_lateral, static_cast<double>(scene.branch_count) * kJoint, 1e-9);
  EXPECT_NEAR(axis_median, 20 * kJoint, 1e-9);
}

TEST(PostConeTrace, AFlankAlongOneMeshLineIsFlagged) {
  const Scene scene = realisticNetwork(60.0, 60.0, 0.0);
  const ConeTrace trace = traceConeFlanks(buildCrackNetwork(scene.segments), impactGeometry());
  ASSERT_TRUE(trace.fit.left.has_value());
  ASSERT_TRUE(trace.fit.right.has_value());
  EXPECT_NEAR(trace.fit.left->angle_deg, 60.0, 0.1);
  EXPECT_TRUE(trace.fit.left->follows_mesh_lines);
  EXPECT_TRUE(trace.fit.right->follows_mesh_lines);
}

TEST(PostConeTrace, OnlyAMedianAndLateralCracksIsNoCone) {
  std::vector<CrackSegment> segments;
  for (int k = 0; k < 20; ++k)  // median: vertical, steeper than any cone
    segments.push_back(
        {{0.1e-3, -k * kJoint}, {0.1e-3, -(k + 1) * kJoint}, 1e-6, 0, kJointKindCrack, 1});
  for (int k = 0; k < 20; ++k)  // lateral: parallel to the surface at mid-depth
    segments.push_back(
        {{k * kJoint, -5e-3}, {(k + 1) * kJoint, -5e-3}, 1e-6, 0, kJointKindCrack, 1});
  const ConeTrace trace = traceConeFlanks(buildCrackNetwork(segments), impactGeometry());
  EXPECT_FALSE(trace.fit.found());
  EXPECT_TRUE(trace.polylines().empty());
}

TEST(PostConeTrace, AShortCrackNearTheRingIsNotACone) {
  // Three joints at 40° from the ring: a chord of 0.6 mm, below min_length_fraction · h = 2 mm.
  const auto segments = flank({-kContact, 0.0}, -1, 40.0, 0.0, 3);
  const ConeTrace trace = traceConeFlanks(buildCrackNetwork(segments), impactGeometry());
  EXPECT_FALSE(trace.fit.found());
}

}  // namespace
}  // namespace fdem::postprocess
