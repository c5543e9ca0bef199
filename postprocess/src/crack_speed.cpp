// The ply's crack graph is rebuilt from the network's polylines (their end nodes are the
// network's; the nodes inside a polyline belong to it alone), split into connected cracks, and
// searched from each crack's first break by Dijkstra. The least-squares sums of (time, arc length)
// are carried from a node to its children in the shortest-path tree, so the slope of every
// root-to-tip path is known without walking it.
#include "fdem/postprocess/crack_speed.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <unordered_map>

namespace fdem::postprocess {

double shearWaveSpeed(double shear_modulus, double density) {
  if (!(shear_modulus > 0.0) || !(density > 0.0)) return 0.0;
  return std::sqrt(shear_modulus / density);
}

double rayleighSpeed(double shear_modulus, double poisson_ratio, double density) {
  const double c_s = shearWaveSpeed(shear_modulus, density);
  if (c_s == 0.0 || !(poisson_ratio > -1.0) || !(poisson_ratio <= 0.5)) return 0.0;
  return c_s * (0.862 + 1.14 * poisson_ratio) / (1.0 + poisson_ratio);
}

namespace {

Point2 midPoint(const CrackSegment& s) {
  return {0.5 * (s.a[0] + s.b[0]), 0.5 * (s.a[1] + s.b[1])};
}

double lengthOf(const CrackSegment& s) {
  return std::hypot(s.b[0] - s.a[0], s.b[1] - s.a[1]);
}

struct Edge {
  std::size_t u = 0, v = 0;
  std::size_t segment = 0;
  std::size_t polyline = 0;
};

// Least-squares sums of a path's samples, times taken from the crack's first break so that the
// variance is not lost to rounding against t² ≈ 1e-10 s².
struct FitSums {
  double n = 0, t = 0, s = 0, tt = 0, ts = 0;
  double latest = 0;  // s after the first break, largest sample time
  std::size_t joints = 0;
  void add(double time, double arc) {
    n += 1.0;
    t += time;
    s += arc;
    tt += time * time;
    ts += time * arc;
    latest = std::max(latest, time);
  }
};

struct Graph {
  std::vector<Edge> edges;
  std::vector<std::size_t> first;     // incident edges of node n: incident[first[n] … first[n+1])
  std::vector<std::size_t> incident;  // edge indices
  std::size_t nodes = 0;
};

// The layer's crack joints as a graph: the polylines' end nodes keep the network's numbers
// (polylines meeting at a branch point share them), their inner points get numbers of their own.
Graph plyGraph(const CrackNetwork& network, int layer) {
  Graph g;
  std::unordered_map<std::size_t, std::size_t> local;  // network node → graph node
  auto shared = [&](std::size_t node) {
    const auto [it, added] = local.try_emplace(node, g.nodes);
    if (added) ++g.nodes;
    return it->second;
  };
  for (std::size_t p = 0; p < network.polylines.size(); ++p) {
    const CrackPolyline& line = network.polylines[p];
    if (line.layer != layer || line.kind != kJointKindCrack || line.segments.empty()) continue;
    std::size_t previous = shared(line.first_node);
    for (std::size_t k = 0; k < line.segments.size(); ++k) {
      const bool last = k + 1 == line.segments.size();
      const std::size_t next = last ? shared(line.last_node) : g.nodes++;
      g.edges.push_back({previous, next, line.segments[k], p});
      previous = next;
    }
  }
  g.first.assign(g.nodes + 1, 0);
  for (const Edge& e : g.edges) {
    ++g.first[e.u + 1];
    ++g.first[e.v + 1];
  }
  for (std::size_t n = 0; n < g.nodes; ++n) g.first[n + 1] += g.first[n];
  g.incident.resize(g.first.back());
  std::vector<std::size_t> fill(g.first.begin(), g.first.end() - 1);
  for (std::size_t e = 0; e < g.edges.size(); ++e) {
    g.incident[fill[g.edges[e].u]++] = e;
    g.incident[fill[g.edges[e].v]++] = e;
  }
  return g;
}

constexpr std::size_t kNone = static_cast<std::size_t>(-1);

}  // namespace

std::vector<ConnectedCrack> connectedCrackSpeeds(const CrackNetwork& network,
                                                 std::span<const CrackSegment> segments, int layer,
                                                 const CrackPathParams& params) {
  const Graph g = plyGraph(network, layer);
  std::vector<ConnectedCrack> cracks;
  // Connected cracks: the graph's components, each gathered by a breadth-first walk.
  std::vector<std::size_t> component(g.nodes, kNone);
  std::vector<std::vector<std::size_t>> component_edges;
  for (std::size_t start = 0; start < g.nodes; ++start) {
    if (component[start] != kNone) continue;
    const std::size_t c = component_edges.size();
    component_edges.emplace_back();
    std::vector<std::size_t> stack{start};
    component[start] = c;
    while (!stack.empty()) {
      const std::size_t n = stack.back();
      stack.pop_back();
      for (std::size_t i = g.first[n]; i < g.first[n + 1]; ++i) {
        const Edge& e = g.edges[g.incident[i]];
        const std::size_t other = e.u == n ? e.v : e.u;
        if (n == e.u) component_edges[c].push_back(g.incident[i]);  // each edge once
        if (component[other] == kNone) {
          component[other] = c;
          stack.push_back(other);
        }
      }
    }
  }

  // Shared by the searches (each node is in one component): distance from the first break's
  // mid-point, the tree edge that reached the node, whether a tree edge leaves it, its sums.
  std::vector<double> dist(g.nodes, std::numeric_limits<double>::infinity());
  std::vector<std::size_t> parent(g.nodes, kNone);
  std::vector<bool> has_child(g.nodes, false);
  std::vector<bool> settled(g.nodes, false);
  std::vector<FitSums> sums(g.nodes);
  using Item = std::pair<double, std::size_t>;  // (distance, node)

  for (const auto& edges : component_edges) {
    if (edges.empty()) continue;
    ConnectedCrack crack;
    crack.layer = layer;
    std::size_t root = kNone;
    for (std::size_t e : edges) {
      const CrackSegment& s = segments[g.edges[e].segment];
      ++crack.joints;
      crack.length += lengthOf(s);
      if (s.break_time >= 0.0 &&
          (root == kNone || s.break_time < segments[g.edges[root].segment].break_time))
        root = e;
    }
    if (root == kNone) {
      cracks.push_back(std::move(crack));
      continue;
    }
    const Edge& root_edge = g.edges[root];
    const CrackSegment& first_break = segments[root_edge.segment];
    const double t0 = first_break.break_time;
    crack.first_time = t0;

    // Both ends of the first-broken joint are sources, half its length from its mid-point, so
    // that a crack initiated inside runs both ways from it; both carry its sample (t0, 0).
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    FitSums root_sums;
    root_sums.add(0.0, 0.0);
    root_sums.joints = 1;
    const double half = 0.5 * lengthOf(first_break);
    for (std::size_t n : {root_edge.u, root_edge.v}) {
      dist[n] = half;
      sums[n] = root_sums;
      queue.emplace(half, n);
    }
    std::vector<std::size_t> tips;
    std::vector<std::size_t> order;  // settled nodes, parents before children
    while (!queue.empty()) {
      const auto [d, n] = queue.top();
      queue.pop();
      if (settled[n] || d > dist[n]) continue;
      settled[n] = true;
      order.push_back(n);
      if (parent[n] != kNone) {
        // The tree edge into n adds its joint: arc length to its mid-point from the root's.
        const Edge& e = g.edges[parent[n]];
        const std::size_t from = e.u == n ? e.v : e.u;
        const CrackSegment& s = segments[e.segment];
        sums[n] = sums[from];
        ++sums[n].joints;
        if (s.break_time >= 0.0) sums[n].add(s.break_time - t0, dist[from] + 0.5 * lengthOf(s));
        has_child[from] = true;
      }
      for (std::size_t i = g.first[n]; i < g.first[n + 1]; ++i) {
        const std::size_t ei = g.incident[i];
        if (ei == root) continue;
        const Edge& e = g.edges[ei];
        const std::size_t other = e.u == n ? e.v : e.u;
        const double through = d + lengthOf(segments[e.segment]);
        if (!settled[other] && through < dist[other]) {
          dist[other] = through;
          parent[other] = ei;
          queue.emplace(through, other);
        }
      }
    }
    for (std::size_t n : order)
      if (!has_child[n]) tips.push_back(n);

    // Every tip's path: its slope from the sums, and the fastest (within the limit) kept.
    std::size_t fastest = kNone, fastest_within = kNone;
    std::vector<double> speed_of(tips.size(), 0.0);
    for (std::size_t k = 0; k < tips.size(); ++k) {
      const FitSums& f = sums[tips[k]];
      if (f.n < static_cast<double>(params.min_joints) || !(f.latest > 0.0)) continue;
      const double variance = f.tt - f.t * f.t / f.n;
      const double covariance = f.ts - f.t * f.s / f.n;
      if (!(variance > 0.0)) continue;
      const double speed = covariance / variance;
      if (!(speed > 0.0) || !std::isfinite(speed)) continue;
      speed_of[k] = speed;
      ++crack.paths;
      if (speed > params.speed_limit) ++crack.paths_above_limit;
      if (fastest == kNone || speed > speed_of[fastest]) fastest = k;
      if (speed <= params.speed_limit &&
          (fastest_within == kNone || speed > speed_of[fastest_within]))
        fastest_within = k;
    }
    // Walks a tip's path back to the first break and describes it.
    auto describe = [&](std::size_t k) {
      CrackPath path;
      path.valid = true;
      path.speed = speed_of[k];
      const FitSums& f = sums[tips[k]];
      path.joints = f.joints;
      path.timed_joints = static_cast<std::size_t>(f.n);
      path.first_time = t0;
      path.last_time = t0 + f.latest;
      path.start = midPoint(first_break);
      std::vector<std::size_t> edges_back;
      for (std::size_t n = tips[k]; parent[n] != kNone;) {
        const Edge& e = g.edges[parent[n]];
        edges_back.push_back(parent[n]);
        n = e.u == n ? e.v : e.u;
      }
      edges_back.push_back(root);
      for (auto it = edges_back.rbegin(); it != edges_back.rend(); ++it) {
        const Edge& e = g.edges[*it];
        path.segments.push_back(e.segment);
        if (path.polylines.empty() || path.polylines.back() != e.polyline)
          path.polylines.push_back(e.polyline);
      }
      const CrackSegment& last = segments[path.segments.back()];
      path.tip = midPoint(last);
      path.length = dist[tips[k]] - 0.5 * lengthOf(last);
      return path;
    };
    if (fastest != kNone) crack.fastest = describe(fastest);
    if (fastest_within != kNone) crack.fastest_within_limit = describe(fastest_within);
    cracks.push_back(std::move(crack));
  }
  return cracks;
}

}  // namespace fdem::postprocess
