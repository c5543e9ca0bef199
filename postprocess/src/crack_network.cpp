// Ends are merged by union–find over hash grids, one per power of two of the segment length, so
// an end is compared only with the ends of a few neighbouring cells; the graph is then held in
// compressed adjacency arrays and walked once, each segment visited once.
#include "fdem/postprocess/crack_network.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <numeric>
#include <unordered_map>

#include "disjoint_sets.hpp"
#include "level_grid.hpp"

namespace fdem::postprocess {
namespace {

double distance(const Point2& p, const Point2& q) {
  return std::hypot(p[0] - q[0], p[1] - q[1]);
}

// Node of every segment end (ends 2s and 2s + 1 of segment s), numbered 0 … count − 1.
struct MergedEnds {
  std::vector<std::size_t> node_of_end;
  std::vector<Point2> node_position;  // mean of the merged ends
};

// Two ends are one node when they are within fraction × the shorter of their segments: the
// tolerance follows the mesh, fine near the impact and coarse away from it. Each end is stored on
// the grid of its segment's length level (cells 2^level wide, level = ⌊log2 length⌋) and looks
// for partners on its own level and the coarser ones, within fraction × its own length; a pair
// is so found from its shorter segment's end. A zero-length segment is one node.
MergedEnds mergeEnds(std::span<const CrackSegment> segments, std::span<const double> length,
                     double fraction) {
  const std::size_t ends = 2 * segments.size();
  auto end_point = [&](std::size_t e) -> const Point2& {
    return e % 2 == 0 ? segments[e / 2].a : segments[e / 2].b;
  };
  DisjointSets sets(ends);
  std::unordered_map<LevelCell, std::vector<std::size_t>, LevelCellHash> grid;
  grid.reserve(ends);
  int coarsest = std::numeric_limits<int>::min();
  for (std::size_t e = 0; e < ends; ++e) {
    if (!(length[e / 2] > 0.0)) {
      sets.unite(e, e ^ 1);
      continue;
    }
    const int level = std::ilogb(length[e / 2]);
    coarsest = std::max(coarsest, level);
    grid[levelCellOf(level, end_point(e))].push_back(e);
  }
  for (std::size_t e = 0; e < ends; ++e) {
    const double own = length[e / 2];
    if (!(own > 0.0)) continue;
    const Point2& p = end_point(e);
    const double reach = fraction * own;
    for (int level = std::ilogb(own); level <= coarsest; ++level) {
      const LevelCell low = levelCellOf(level, {p[0] - reach, p[1] - reach});
      const LevelCell high = levelCellOf(level, {p[0] + reach, p[1] + reach});
      for (std::int64_t i = low.i; i <= high.i; ++i) {
        for (std::int64_t j = low.j; j <= high.j; ++j) {
          const auto found = grid.find({level, i, j});
          if (found == grid.end()) continue;
          for (const std::size_t other : found->second)
            if (other / 2 != e / 2 &&
                distance(p, end_point(other)) <= fraction * std::min(own, length[other / 2]))
              sets.unite(e, other);
        }
      }
    }
  }
  MergedEnds merged;
  merged.node_of_end.resize(ends);
  std::vector<std::size_t> node_of_root(ends, ends);
  std::vector<double> weight;
  for (std::size_t e = 0; e < ends; ++e) {
    const std::size_t root = sets.find(e);
    if (node_of_root[root] == ends) {
      node_of_root[root] = merged.node_position.size();
      merged.node_position.push_back({0.0, 0.0});
      weight.push_back(0.0);
    }
    const std::size_t node = node_of_root[root];
    merged.node_of_end[e] = node;
    merged.node_position[node][0] += end_point(e)[0];
    merged.node_position[node][1] += end_point(e)[1];
    weight[node] += 1.0;
  }
  for (std::size_t n = 0; n < weight.size(); ++n) {
    merged.node_position[n][0] /= weight[n];
    merged.node_position[n][1] /= weight[n];
  }
  return merged;
}

}  // namespace

CrackNetwork buildCrackNetwork(std::span<const CrackSegment> segments,
                               const CrackNetworkParams& params) {
  CrackNetwork network;
  if (segments.empty()) return network;
  std::vector<double> length(segments.size());
  for (std::size_t s = 0; s < segments.size(); ++s) {
    length[s] = distance(segments[s].a, segments[s].b);
    network.length_by_layer_kind[{segments[s].layer, segments[s].kind}] += length[s];
    network.total_length += length[s];
  }
  if (!(network.total_length > 0.0)) return network;  // every segment is a point: no graph

  const MergedEnds merged = mergeEnds(segments, length, params.merge_fraction);
  const std::size_t nodes = merged.node_position.size();
  network.node_count = nodes;
  auto ends_of = [&](std::size_t s) {
    return std::pair{merged.node_of_end[2 * s], merged.node_of_end[2 * s + 1]};
  };

  // Compressed adjacency: the segments at node n are incident[first[n] … first[n + 1]).
  std::vector<std::size_t> first(nodes + 1, 0);
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const auto [u, v] = ends_of(s);
    if (u == v) continue;
    ++first[u + 1];
    ++first[v + 1];
  }
  std::partial_sum(first.begin(), first.end(), first.begin());
  std::vector<std::size_t> incident(first.back());
  std::vector<std::size_t> fill(first.begin(), first.end() - 1);
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const auto [u, v] = ends_of(s);
    if (u == v) continue;
    incident[fill[u]++] = s;
    incident[fill[v]++] = s;
  }
  auto degree = [&](std::size_t n) { return first[n + 1] - first[n]; };
  for (std::size_t n = 0; n < nodes; ++n) {
    if (degree(n) == 1) ++network.end_points;
    if (degree(n) >= 3) ++network.branch_points;
  }
  // A polyline runs on through a node only where exactly two segments of one layer and kind meet.
  auto runs_through = [&](std::size_t n) {
    if (degree(n) != 2) return false;
    const CrackSegment& p = segments[incident[first[n]]];
    const CrackSegment& q = segments[incident[first[n] + 1]];
    return p.layer == q.layer && p.kind == q.kind;
  };

  std::vector<bool> visited(segments.size(), false);
  auto walk = [&](std::size_t start, std::size_t segment) {
    CrackPolyline line;
    line.layer = segments[segment].layer;
    line.kind = segments[segment].kind;
    line.points.push_back(merged.node_position[start]);
    std::size_t node = start;
    double cos_sum = 0.0;
    double sin_sum = 0.0;
    std::size_t earliest = segment;
    for (;;) {
      visited[segment] = true;
      line.segments.push_back(segment);
      const CrackSegment& seg = segments[segment];
      line.length += length[segment];
      const double theta = std::atan2(seg.b[1] - seg.a[1], seg.b[0] - seg.a[0]);
      cos_sum += length[segment] * std::cos(2.0 * theta);
      sin_sum += length[segment] * std::sin(2.0 * theta);
      if (seg.break_time >= 0.0 &&
          (segments[earliest].break_time < 0.0 || seg.break_time < segments[earliest].break_time))
        earliest = segment;
      const auto [u, v] = ends_of(segment);
      node = u == node ? v : u;
      line.points.push_back(merged.node_position[node]);
      if (node == start || !runs_through(node)) break;
      const std::size_t p = incident[first[node]];
      const std::size_t next = p == segment ? incident[first[node] + 1] : p;
      if (visited[next]) break;
      segment = next;
    }
    line.closed = node == start;
    line.first_node = start;
    line.last_node = node;
    line.initiation_time =
        segments[earliest].break_time >= 0.0 ? segments[earliest].break_time : -1.0;
    const CrackSegment& init = segments[earliest];
    line.initiation_point = {0.5 * (init.a[0] + init.b[0]), 0.5 * (init.a[1] + init.b[1])};
    const double mean_theta = 0.5 * std::atan2(sin_sum, cos_sum);  // (−π/2, π/2]
    line.angle_to_surface_deg = std::abs(mean_theta) * 180.0 / std::numbers::pi;
    network.polylines.push_back(std::move(line));
  };
  for (std::size_t n = 0; n < nodes; ++n) {
    if (runs_through(n)) continue;
    for (std::size_t i = first[n]; i < first[n + 1]; ++i)
      if (!visited[incident[i]]) walk(n, incident[i]);
  }
  // What is left are loops through nodes that all run through.
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const auto [u, v] = ends_of(s);
    if (u != v && !visited[s]) walk(u, s);
  }
  return network;
}

CrackFront crackFront(const CrackPolyline& polyline, std::span<const CrackSegment> segments) {
  CrackFront front;
  // Arc length of each joint's mid-point along the polyline, and the initiation joint.
  std::vector<double> along(polyline.segments.size());
  double covered = 0.0;
  std::size_t first = polyline.segments.size();
  for (std::size_t k = 0; k < polyline.segments.size(); ++k) {
    const CrackSegment& s = segments[polyline.segments[k]];
    const double length = distance(s.a, s.b);
    along[k] = covered + 0.5 * length;
    covered += length;
    if (s.break_time >= 0.0 && (first == polyline.segments.size() ||
                                s.break_time < segments[polyline.segments[first]].break_time))
      first = k;
  }
  if (first == polyline.segments.size()) return front;
  std::vector<std::pair<double, double>> samples;  // (time, distance)
  for (std::size_t k = 0; k < polyline.segments.size(); ++k) {
    const double t = segments[polyline.segments[k]].break_time;
    if (t >= 0.0) samples.emplace_back(t, std::abs(along[k] - along[first]));
  }
  std::sort(samples.begin(), samples.end());
  double mean_t = 0.0;
  double mean_d = 0.0;
  for (const auto& [t, d] : samples) {
    front.time.push_back(t);
    front.distance.push_back(d);
    mean_t += t;
    mean_d += d;
  }
  const auto n = static_cast<double>(samples.size());
  mean_t /= n;
  mean_d /= n;
  double covariance = 0.0;
  double variance = 0.0;
  for (const auto& [t, d] : samples) {
    covariance += (t - mean_t) * (d - mean_d);
    variance += (t - mean_t) * (t - mean_t);
  }
  // Equal times leave rounding in the variance, not zero: compare the times themselves.
  if (front.time.front() == front.time.back() || !(variance > 0.0)) return front;
  front.speed = covariance / variance;
  front.valid = true;
  return front;
}

std::string_view crackClassName(CrackClass c) {
  switch (c) {
    case CrackClass::kCone:
      return "cone";
    case CrackClass::kMedian:
      return "median";
    case CrackClass::kFlexural:
      return "flexural";
    case CrackClass::kLateral:
      return "lateral";
    case CrackClass::kInterfaceDebond:
      return "interface_debond";
    case CrackClass::kInterlayerTear:
      return "interlayer_tear";
    case CrackClass::kOther:
      return "other";
  }
  return "other";
}

namespace {

CrackClass classify(const CrackPolyline& polyline, const ImpactGeometry& impact,
                    const ClassificationParams& params, bool cone_rule) {
  if (polyline.kind == kJointKindInterface) return CrackClass::kInterfaceDebond;
  if (polyline.kind == kJointKindTear) return CrackClass::kInterlayerTear;
  if (polyline.points.size() < 2 || polyline.layer < 0 ||
      static_cast<std::size_t>(polyline.layer) >= impact.plies.size())
    return CrackClass::kOther;
  const PlyBounds& ply = impact.plies[static_cast<std::size_t>(polyline.layer)];
  const double band = params.surface_band * (ply.y_top - ply.y_bottom);
  const Point2& front = polyline.points.front();
  const Point2& back = polyline.points.back();
  const Point2& upper = front[1] >= back[1] ? front : back;
  const Point2& lower = front[1] >= back[1] ? back : front;
  const double angle = polyline.angle_to_surface_deg;
  auto from_axis = [&](const Point2& p) { return p[0] - impact.x_impact; };

  if (cone_rule && polyline.layer == 0 && !impact.plies.empty()) {
    const double ring = std::abs(from_axis(upper));
    const bool at_surface = std::abs(upper[1] - impact.plies[0].y_top) <= band;
    const bool at_ring = ring >= params.ring_min_factor * impact.contact_radius &&
                         ring <= params.ring_max_factor * impact.contact_radius + band;
    const bool inclined = angle >= params.cone_min_deg && angle <= params.cone_max_deg;
    const bool outward_and_down = lower[1] < upper[1] && std::abs(from_axis(lower)) > ring &&
                                  from_axis(lower) * from_axis(upper) > 0.0;
    if (at_surface && at_ring && inclined && outward_and_down) return CrackClass::kCone;
  }
  if (angle >= params.vertical_min_deg) {
    const Point2& start = polyline.initiation_time >= 0.0 ? polyline.initiation_point : lower;
    if (std::abs(start[1] - ply.y_bottom) <= band) return CrackClass::kFlexural;
    const double mid_x = 0.5 * (upper[0] + lower[0]);
    if (std::abs(mid_x - impact.x_impact) <= params.median_offset * (ply.y_top - ply.y_bottom))
      return CrackClass::kMedian;
  }
  if (angle <= params.lateral_max_deg) return CrackClass::kLateral;
  return CrackClass::kOther;
}

}  // namespace

CrackClass classifyCrack(const CrackPolyline& polyline, const ImpactGeometry& impact,
                         const ClassificationParams& params) {
  return classify(polyline, impact, params, true);
}

NetworkClasses classifyNetwork(const CrackNetwork& network, const ImpactGeometry& impact,
                               const ClassificationParams& params) {
  NetworkClasses classes;
  classes.of_polyline.reserve(network.polylines.size());
  for (const CrackPolyline& line : network.polylines) {
    const CrackClass c = classify(line, impact, params, true);
    classes.of_polyline.push_back(c);
    classes.length[c] += line.length;
  }
  return classes;
}

NetworkClasses classifyNetwork(const CrackNetwork& network, const ImpactGeometry& impact,
                               std::span<const std::size_t> cone_polylines,
                               const ClassificationParams& params) {
  std::vector<bool> on_cone(network.polylines.size(), false);
  for (std::size_t i : cone_polylines)
    if (i < on_cone.size()) on_cone[i] = true;
  NetworkClasses classes;
  classes.of_polyline.reserve(network.polylines.size());
  for (std::size_t i = 0; i < network.polylines.size(); ++i) {
    const CrackPolyline& line = network.polylines[i];
    const CrackClass c = on_cone[i] ? CrackClass::kCone : classify(line, impact, params, false);
    classes.of_polyline.push_back(c);
    classes.length[c] += line.length;
  }
  return classes;
}

std::vector<Point2> pointsOfClass(const CrackNetwork& network, const NetworkClasses& classes,
                                  CrackClass wanted) {
  std::vector<Point2> points;
  for (std::size_t i = 0; i < network.polylines.size() && i < classes.of_polyline.size(); ++i)
    if (classes.of_polyline[i] == wanted)
      points.insert(points.end(), network.polylines[i].points.begin(),
                    network.polylines[i].points.end());
  return points;
}

}  // namespace fdem::postprocess
