// Total least squares by the eigen-decomposition of the 2×2 covariance: the line direction is the
// eigenvector of the largest eigenvalue, the smallest eigenvalue is the mean squared residual.
#include "fdem/postprocess/cone.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace fdem::postprocess {

std::optional<LineFit> fitLineTotalLeastSquares(std::span<const Point2> points) {
  if (points.size() < 2) return std::nullopt;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const Point2& p : points) centroid += Eigen::Vector2d(p[0], p[1]);
  centroid /= static_cast<double>(points.size());
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  for (const Point2& p : points) {
    const Eigen::Vector2d d = Eigen::Vector2d(p[0], p[1]) - centroid;
    covariance += d * d.transpose();
  }
  covariance /= static_cast<double>(points.size());
  if (covariance.trace() <= 0.0) return std::nullopt;  // all points coincide
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(covariance);
  // Eigenvalues ascending: column 1 is the principal direction.
  const Eigen::Vector2d direction = eigen.eigenvectors().col(1).normalized();
  LineFit fit;
  fit.centroid = {centroid.x(), centroid.y()};
  fit.direction = {direction.x(), direction.y()};
  fit.rms_residual = std::sqrt(std::max(0.0, eigen.eigenvalues()(0)));
  fit.count = points.size();
  fit.extent_min = fit.extent_max = 0.0;
  for (const Point2& p : points) {
    const double t = (Eigen::Vector2d(p[0], p[1]) - centroid).dot(direction);
    fit.extent_min = std::min(fit.extent_min, t);
    fit.extent_max = std::max(fit.extent_max, t);
  }
  return fit;
}

std::optional<ConeFlank> fitConeFlank(std::span<const Point2> points, const ImpactFrame& impact,
                                      const ConeFitParams& params) {
  if (points.size() < std::max<std::size_t>(params.min_points, 2)) return std::nullopt;
  const std::optional<LineFit> line = fitLineTotalLeastSquares(points);
  if (!line) return std::nullopt;
  const double dx = line->direction[0];
  const double dy = line->direction[1];
  const double angle_deg = std::atan2(std::abs(dy), std::abs(dx)) * 180.0 / std::numbers::pi;
  if (angle_deg < params.min_angle_deg) return std::nullopt;

  ConeFlank flank;
  double mean_x = 0.0;
  for (const Point2& p : points) mean_x += p[0];
  mean_x /= static_cast<double>(points.size());
  flank.side = mean_x < impact.x_impact ? -1 : 1;
  flank.angle_deg = angle_deg;
  const double x_at_top = line->centroid[0] + dx * (impact.y_top - line->centroid[1]) / dy;
  flank.start_radius = std::abs(x_at_top - impact.x_impact);
  // The deepest end of the fitted segment (the points projected on the line).
  const Point2 end_a = {line->centroid[0] + line->extent_min * dx,
                        line->centroid[1] + line->extent_min * dy};
  const Point2 end_b = {line->centroid[0] + line->extent_max * dx,
                        line->centroid[1] + line->extent_max * dy};
  const Point2& deepest = end_a[1] < end_b[1] ? end_a : end_b;
  flank.depth = impact.y_top - deepest[1];
  flank.base_radius = std::abs(deepest[0] - impact.x_impact);
  flank.rms_residual = line->rms_residual;
  flank.point_count = points.size();
  return flank;
}

ConeFit fitCone(std::span<const Point2> cone_points, const ImpactFrame& impact,
                const ConeFitParams& params) {
  std::vector<Point2> left;
  std::vector<Point2> right;
  for (const Point2& p : cone_points) {
    if (p[0] < impact.x_impact) left.push_back(p);
    if (p[0] > impact.x_impact) right.push_back(p);
  }
  ConeFit cone;
  cone.left = fitConeFlank(left, impact, params);
  cone.right = fitConeFlank(right, impact, params);
  return cone;
}

namespace {

struct Candidate {
  std::vector<std::size_t> polylines;
  std::vector<Point2> points;
  ConeFlank flank;
  double chord = 0;
};

// Consecutive points of a polyline are the ends of one joint.
bool followsMeshLines(const CrackNetwork& network, const std::vector<std::size_t>& polylines,
                      const ConeFlank& flank, const ConeTraceParams& params) {
  double along = 0.0;
  double total = 0.0;
  for (std::size_t i : polylines) {
    const auto& points = network.polylines[i].points;
    for (std::size_t k = 1; k < points.size(); ++k) {
      const double dx = points[k][0] - points[k - 1][0];
      const double dy = points[k][1] - points[k - 1][1];
      const double length = std::hypot(dx, dy);
      const double angle = std::atan2(std::abs(dy), std::abs(dx)) * 180.0 / std::numbers::pi;
      total += length;
      if (std::abs(angle - flank.angle_deg) <= params.mesh_line_tolerance_deg) along += length;
    }
  }
  return total > 0.0 && along >= params.mesh_line_fraction * total;
}

}  // namespace

std::vector<std::size_t> ConeTrace::polylines() const {
  std::vector<std::size_t> all(left_polylines);
  all.insert(all.end(), right_polylines.begin(), right_polylines.end());
  return all;
}

ConeTrace traceConeFlanks(const CrackNetwork& network, const ImpactGeometry& impact,
                          const ConeTraceParams& params) {
  ConeTrace trace;
  if (impact.plies.empty()) return trace;
  const PlyBounds& ply = impact.plies.front();
  const double h = ply.y_top - ply.y_bottom;
  const double band = params.start_band * h;
  const double ring_max = params.ring_max_factor * impact.contact_radius + band;
  const double cos_max_turn = std::cos(params.max_turn_deg * std::numbers::pi / 180.0);
  const ImpactFrame frame{impact.x_impact, ply.y_top};

  // The impacted ply's crack polylines at each node, and each node's position.
  std::vector<std::vector<std::size_t>> at_node(network.node_count);
  std::vector<Point2> node_position(network.node_count);
  for (std::size_t i = 0; i < network.polylines.size(); ++i) {
    const CrackPolyline& line = network.polylines[i];
    if (line.layer != 0 || line.kind != kJointKindCrack || line.points.size() < 2) continue;
    at_node[line.first_node].push_back(i);
    at_node[line.last_node].push_back(i);
    node_position[line.first_node] = line.points.front();
    node_position[line.last_node] = line.points.back();
  }
  auto radius = [&](const Point2& p) { return std::abs(p[0] - impact.x_impact); };

  std::optional<Candidate> best[2];
  std::vector<std::size_t> on_path_mark(network.polylines.size(), 0);
  std::size_t walk_id = 0;
  for (std::size_t start = 0; start < network.node_count; ++start) {
    const Point2& origin = node_position[start];
    if (at_node[start].empty() || origin[1] < ply.y_top - band) continue;
    const double r0 = radius(origin);
    if (r0 <= 0.0 || r0 > ring_max) continue;
    const int side = origin[0] < impact.x_impact ? -1 : 1;
    // Every first polyline from the ring node is tried: the flank's direction is not known yet.
    for (std::size_t first_line : at_node[start]) {
      ++walk_id;
      Candidate c;
      std::size_t node = start;
      std::size_t line_index = first_line;
      for (;;) {
        const CrackPolyline& line = network.polylines[line_index];
        const std::size_t far = line.first_node == node ? line.last_node : line.first_node;
        const Point2& from = node_position[node];
        const Point2& to = node_position[far];
        const double dx = to[0] - from[0];
        const double dy = to[1] - from[1];
        const bool down = dy < 0.0;
        const bool outward = radius(to) >= radius(from) - 1e-12;
        if (!down || !outward || far == node) break;
        if (!c.polylines.empty()) {
          const double cx = from[0] - origin[0];
          const double cy = from[1] - origin[1];
          const double turn = (cx * dx + cy * dy) / (std::hypot(cx, cy) * std::hypot(dx, dy));
          if (!(turn >= cos_max_turn)) break;
        }
        on_path_mark[line_index] = walk_id;
        c.polylines.push_back(line_index);
        const bool forward = line.first_node == node;
        if (forward)
          c.points.insert(c.points.end(), line.points.begin() + (c.points.empty() ? 0 : 1),
                          line.points.end());
        else
          c.points.insert(c.points.end(), line.points.rbegin() + (c.points.empty() ? 0 : 1),
                          line.points.rend());
        node = far;
        // The continuation that turns least from the flank so far.
        const Point2& here = node_position[node];
        const double cx = here[0] - origin[0];
        const double cy = here[1] - origin[1];
        const double chord = std::hypot(cx, cy);
        double best_turn = -2.0;
        std::size_t next = network.polylines.size();
        for (std::size_t k : at_node[node]) {
          if (on_path_mark[k] == walk_id) continue;
          const CrackPolyline& other = network.polylines[k];
          const std::size_t other_far =
              other.first_node == node ? other.last_node : other.first_node;
          const double ex = node_position[other_far][0] - here[0];
          const double ey = node_position[other_far][1] - here[1];
          const double norm = chord * std::hypot(ex, ey);
          if (!(norm > 0.0)) continue;
          const double turn = (cx * ex + cy * ey) / norm;
          if (turn > best_turn) {
            best_turn = turn;
            next = k;
          }
        }
        if (next == network.polylines.size()) break;
        line_index = next;
      }
      if (c.polylines.empty()) continue;
      const Point2& end = c.points.back();
      c.chord = std::hypot(end[0] - origin[0], end[1] - origin[1]);
      if (c.chord < params.min_length_fraction * h) continue;
      ConeFitParams fit_params;
      fit_params.min_angle_deg = params.min_angle_deg;
      const std::optional<ConeFlank> flank = fitConeFlank(c.points, frame, fit_params);
      if (!flank || flank->angle_deg > params.max_angle_deg ||
          flank->rms_residual > params.max_rms_fraction * c.chord)
        continue;
      c.flank = *flank;
      c.flank.side = side;
      c.flank.follows_mesh_lines = followsMeshLines(network, c.polylines, c.flank, params);
      auto& kept = best[side < 0 ? 0 : 1];
      if (!kept || c.chord > kept->chord) kept = std::move(c);
    }
  }
  if (best[0]) {
    trace.fit.left = best[0]->flank;
    trace.left_polylines = best[0]->polylines;
  }
  if (best[1]) {
    trace.fit.right = best[1]->flank;
    trace.right_polylines = best[1]->polylines;
  }
  return trace;
}

double ConeFit::meanAngleDeg() const {
  double weighted = 0.0;
  double count = 0.0;
  for (const std::optional<ConeFlank>& flank : {left, right}) {
    if (!flank) continue;
    weighted += flank->angle_deg * static_cast<double>(flank->point_count);
    count += static_cast<double>(flank->point_count);
  }
  return count > 0.0 ? weighted / count : 0.0;
}

}  // namespace fdem::postprocess
