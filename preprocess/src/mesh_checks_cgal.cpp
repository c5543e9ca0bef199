// The mesh checks that need exact predicates or spatial search (CGAL, Epick kernel): orientation,
// conforming ply interfaces, closed and simple boundaries, impactor clearance. The boundary facet
// maps they share (per body, per ply) are built once, bucketed by their smallest node, in O(N).
#include <CGAL/AABB_segment_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Intersections_2/Segment_2_Segment_2.h>
#include <CGAL/Intersections_3/Segment_3_Triangle_3.h>
#include <CGAL/Intersections_3/Triangle_3_Triangle_3.h>
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "checks_detail.hpp"
#include "fdem/preprocess/checks.hpp"

namespace fdem::preprocess {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using P2 = K::Point_2;
using P3 = K::Point_3;
using Box2 = CGAL::Box_intersection_d::Box_with_info_d<double, 2, std::size_t>;
using Box3 = CGAL::Box_intersection_d::Box_with_info_d<double, 3, std::size_t>;
using Key = std::array<std::size_t, 3>;

constexpr std::size_t kFirstReported = 10;  // offending items listed in details
constexpr std::size_t kFirstInMessage = 3;  // ... and in the one-line message

using detail::mm;
using detail::num;

std::string bodyName(const MeshData& mesh, std::size_t b) {
  return mesh.bodies[b].name.empty() ? "body " + std::to_string(b) : mesh.bodies[b].name;
}
std::string nodeLabel(const MeshData& mesh, std::size_t n) {
  std::string s = "node " + std::to_string(n);
  if (n < mesh.node_tags.size()) s += " (tag " + std::to_string(mesh.node_tags[n]) + ")";
  return s;
}
nlohmann::json nodeJson(const MeshData& mesh, std::size_t n) {
  nlohmann::json j = {{"node", n}, {"position", mesh.nodes[n]}};
  if (n < mesh.node_tags.size()) j["tag"] = mesh.node_tags[n];
  return j;
}

// ---- boundary facets -------------------------------------------------------------------------
// Facets (2D: edges, 3D: triangles) in the order of a positively oriented cell, i.e. with the
// outward normal on the right of the edge (2D) or counter-clockwise seen from outside (3D).
constexpr int kTetFaces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

struct Facet {
  Key v{};  // nodes in the cell's order; v[2] = 0 and unused in 2D
  std::size_t cell = 0;
  std::size_t opposite = 0;  // the cell's node off the facet
};

struct GroupFacets {
  std::vector<std::vector<Facet>> facets;  // per group: facets used by exactly one of its cells
  std::vector<std::size_t> overshared;     // per group: facets used by three or more of its cells
};

Facet facetOf(const MeshData& mesh, std::size_t c, int f) {
  const auto& cell = mesh.cells[c];
  Facet out;
  out.cell = c;
  if (mesh.dimension == 2) {
    out.v = {cell[(f + 1) % 3], cell[(f + 2) % 3], 0};
  } else {
    out.v = {cell[kTetFaces[f][0]], cell[kTetFaces[f][1]], cell[kTetFaces[f][2]]};
  }
  out.opposite = cell[f];
  return out;
}

Key keyOf(const Facet& f, int k) {
  Key s = f.v;
  if (k == 2) {
    if (s[0] > s[1]) std::swap(s[0], s[1]);
    s[2] = 0;
  } else {
    std::sort(s.begin(), s.end());
  }
  return s;
}

// Facets used by exactly one cell of each group; group[c] < 0 leaves cell c out. Bucketed by the
// facet's smallest node, then each (small) bucket sorted: linear in the number of cells.
GroupFacets extractBoundary(const MeshData& mesh, const std::vector<int>& group,
                            std::size_t groups) {
  const std::size_t nodes = mesh.nodes.size();
  const int faces = mesh.dimension == 2 ? 3 : 4;
  const int k = mesh.dimension == 2 ? 2 : 3;
  std::vector<std::size_t> offset(nodes + 1, 0);
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    if (group[c] < 0) continue;
    for (int f = 0; f < faces; ++f) ++offset[keyOf(facetOf(mesh, c, f), k)[0] + 1];
  }
  std::partial_sum(offset.begin(), offset.end(), offset.begin());
  struct Entry {
    std::size_t b, c, cell;
    int group, local;
  };
  std::vector<Entry> entries(offset[nodes]);
  {
    std::vector<std::size_t> cursor(offset.begin(), offset.end() - 1);
    for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
      if (group[c] < 0) continue;
      for (int f = 0; f < faces; ++f) {
        const Key s = keyOf(facetOf(mesh, c, f), k);
        entries[cursor[s[0]]++] = {s[1], s[2], c, group[c], f};
      }
    }
  }
  GroupFacets out;
  out.facets.resize(groups);
  out.overshared.assign(groups, 0);
  auto less = [](const Entry& x, const Entry& y) {
    if (x.b != y.b) return x.b < y.b;
    if (x.c != y.c) return x.c < y.c;
    return x.group < y.group;
  };
  for (std::size_t n = 0; n < nodes; ++n) {
    auto first = entries.begin() + static_cast<std::ptrdiff_t>(offset[n]);
    auto last = entries.begin() + static_cast<std::ptrdiff_t>(offset[n + 1]);
    std::sort(first, last, less);
    for (auto it = first; it != last;) {
      auto run_end = it + 1;
      while (run_end != last && run_end->b == it->b && run_end->c == it->c &&
             run_end->group == it->group)
        ++run_end;
      const auto count = run_end - it;
      const auto g = static_cast<std::size_t>(it->group);
      if (count == 1)
        out.facets[g].push_back(facetOf(mesh, it->cell, it->local));
      else if (count > 2)
        ++out.overshared[g];
      it = run_end;
    }
  }
  return out;
}

// ---- context shared by the checks --------------------------------------------------------------
struct Context {
  const MeshData& mesh;
  const CheckOptions& options;
  int dim;
  int k;  // nodes per facet
  std::vector<P2> p2;
  std::vector<P3> p3;  // z = 0 in 2D

  Context(const MeshData& m, const CheckOptions& o)
      : mesh(m), options(o), dim(m.dimension), k(m.dimension == 2 ? 2 : 3) {
    p3.reserve(m.nodes.size());
    if (dim == 2) p2.reserve(m.nodes.size());
    for (const auto& x : m.nodes) {
      if (dim == 2) {
        p2.emplace_back(x[0], x[1]);
        p3.emplace_back(x[0], x[1], 0.0);
      } else {
        p3.emplace_back(x[0], x[1], x[2]);
      }
    }
  }

  const GroupFacets& byBody() {
    if (!by_body_) {
      by_body_ = extractBoundary(mesh, mesh.cell_body, mesh.bodies.size());
    }
    return *by_body_;
  }
  const GroupFacets& byPly() {
    if (!by_ply_) by_ply_ = extractBoundary(mesh, mesh.cell_ply, mesh.plies.size());
    return *by_ply_;
  }

  double up(std::size_t n) const { return mesh.nodes[n][static_cast<std::size_t>(mesh.upAxis())]; }

  CGAL::Bbox_3 cellBbox3(std::size_t c) const {
    const auto& cell = mesh.cells[c];
    CGAL::Bbox_3 b = p3[cell[0]].bbox();
    for (int i = 1; i < mesh.nodesPerCell(); ++i) b += p3[cell[i]].bbox();
    return b;
  }
  CGAL::Bbox_2 cellBbox2(std::size_t c) const {
    const auto& cell = mesh.cells[c];
    return p2[cell[0]].bbox() + p2[cell[1]].bbox() + p2[cell[2]].bbox();
  }
  bool shareNode(std::size_t a, std::size_t b) const {
    const int n = mesh.nodesPerCell();
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (mesh.cells[a][i] == mesh.cells[b][j]) return true;
    return false;
  }

 private:
  std::optional<GroupFacets> by_body_, by_ply_;
};

CheckResult makeResult(const char* name) {
  CheckResult r;
  r.name = name;
  return r;
}

// ---- exact interior overlap of two cells
// --------------------------------------------------------- Triangles: separating-axis test on the
// edges with exact orientations; the interiors are disjoint iff all vertices of one triangle lie on
// the closed outer side of an edge of the other.
bool trianglesOverlap(std::array<P2, 3> a, std::array<P2, 3> b) {
  auto normalize = [](std::array<P2, 3>& t) {
    const auto o = CGAL::orientation(t[0], t[1], t[2]);
    if (o == CGAL::COLLINEAR) return false;
    if (o == CGAL::NEGATIVE) std::swap(t[1], t[2]);
    return true;
  };
  if (!normalize(a) || !normalize(b)) return false;
  auto separated = [](const std::array<P2, 3>& t, const std::array<P2, 3>& other) {
    for (int e = 0; e < 3; ++e) {
      bool inside = false;
      for (const P2& x : other)
        if (CGAL::orientation(t[e], t[(e + 1) % 3], x) == CGAL::POSITIVE) inside = true;
      if (!inside) return true;
    }
    return false;
  };
  return !separated(a, b) && !separated(b, a);
}

using Tet = std::array<P3, 4>;

// Side of x against the face opposite vertex i of a positive tet: POSITIVE on the inner side.
CGAL::Orientation faceSide(const Tet& t, int i, const P3& x) {
  Tet u = t;
  u[static_cast<std::size_t>(i)] = x;
  return CGAL::orientation(u[0], u[1], u[2], u[3]);
}
bool strictlyInside(const Tet& t, const P3& x) {
  for (int i = 0; i < 4; ++i)
    if (faceSide(t, i, x) != CGAL::POSITIVE) return false;
  return true;
}
bool separatedByFace(const Tet& a, const Tet& b) {
  for (int i = 0; i < 4; ++i) {
    bool inside = false;
    for (const P3& x : b)
      if (faceSide(a, i, x) == CGAL::POSITIVE) inside = true;
    if (!inside) return true;
  }
  return false;
}
// Segment pq crossing the interior of triangle abc at a single point.
bool properlyCrosses(const P3& p, const P3& q, const P3& a, const P3& b, const P3& c) {
  const auto o1 = CGAL::orientation(a, b, c, p);
  const auto o2 = CGAL::orientation(a, b, c, q);
  if (o1 == CGAL::COPLANAR || o2 == CGAL::COPLANAR || o1 == o2) return false;
  const auto s1 = CGAL::orientation(p, q, a, b);
  const auto s2 = CGAL::orientation(p, q, b, c);
  const auto s3 = CGAL::orientation(p, q, c, a);
  return s1 != CGAL::COPLANAR && s1 == s2 && s2 == s3;
}
// Tets: exact face-plane separation first; then a vertex (or the centroid) strictly inside the
// other tet, or an edge crossing a face's interior, proves an overlap. Edge-edge separations
// are not tested, so a few touching-only configurations through edges count as disjoint.
bool tetsOverlap(Tet a, Tet b) {
  auto normalize = [](Tet& t) {
    const auto o = CGAL::orientation(t[0], t[1], t[2], t[3]);
    if (o == CGAL::COPLANAR) return false;
    if (o == CGAL::NEGATIVE) std::swap(t[0], t[1]);
    return true;
  };
  if (!normalize(a) || !normalize(b)) return false;
  if (separatedByFace(a, b) || separatedByFace(b, a)) return false;
  for (const P3& x : b)
    if (strictlyInside(a, x)) return true;
  for (const P3& x : a)
    if (strictlyInside(b, x)) return true;
  if (strictlyInside(a, CGAL::centroid(b[0], b[1], b[2], b[3])) ||
      strictlyInside(b, CGAL::centroid(a[0], a[1], a[2], a[3])))
    return true;
  auto edgesThroughFaces = [](const Tet& s, const Tet& t) {
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j)
        for (const auto& f : kTetFaces)
          if (properlyCrosses(s[i], s[j], t[f[0]], t[f[1]], t[f[2]])) return true;
    return false;
  };
  return edgesThroughFaces(a, b) || edgesThroughFaces(b, a);
}

bool cellsOverlap(const Context& ctx, std::size_t a, std::size_t b) {
  const auto& ca = ctx.mesh.cells[a];
  const auto& cb = ctx.mesh.cells[b];
  if (ctx.dim == 2)
    return trianglesOverlap({ctx.p2[ca[0]], ctx.p2[ca[1]], ctx.p2[ca[2]]},
                            {ctx.p2[cb[0]], ctx.p2[cb[1]], ctx.p2[cb[2]]});
  return tetsOverlap({ctx.p3[ca[0]], ctx.p3[ca[1]], ctx.p3[ca[2]], ctx.p3[ca[3]]},
                     {ctx.p3[cb[0]], ctx.p3[cb[1]], ctx.p3[cb[2]], ctx.p3[cb[3]]});
}

// Cell pairs (one from each list) whose interiors overlap, or that share a node when that counts
// as overlap; boxes first. Without the node rule half-open boxes suffice (open interiors that
// overlap have boxes that overlap with positive volume), which skips cells merely touching.
struct OverlapResult {
  std::vector<std::pair<std::size_t, std::size_t>> pairs;  // overlapping (first list, second)
  std::size_t sharing_nodes = 0;                           // pairs that share a node
};
OverlapResult overlappingCells(const Context& ctx, const std::vector<std::size_t>& first,
                               const std::vector<std::size_t>& second, bool shared_is_overlap) {
  OverlapResult out;
  auto test = [&](std::size_t a, std::size_t b) {
    if (ctx.shareNode(a, b)) {
      if (shared_is_overlap) {
        ++out.sharing_nodes;
        out.pairs.emplace_back(a, b);
      }
      return;
    }
    if (cellsOverlap(ctx, a, b)) out.pairs.emplace_back(a, b);
  };
  if (first.empty() || second.empty()) return out;
  const auto topology =
      shared_is_overlap ? CGAL::Box_intersection_d::CLOSED : CGAL::Box_intersection_d::HALF_OPEN;
  // The same search in 2D and 3D: only the box type and its bounding-box function differ.
  auto search = [&](auto box_type, auto bbox) {
    using Box = typename decltype(box_type)::type;
    std::vector<Box> ba, bb;
    ba.reserve(first.size());
    bb.reserve(second.size());
    for (std::size_t c : first) ba.emplace_back(bbox(c), c);
    for (std::size_t c : second) bb.emplace_back(bbox(c), c);
    CGAL::box_intersection_d(
        ba.begin(), ba.end(), bb.begin(), bb.end(),
        [&](const Box& x, const Box& y) { test(x.info(), y.info()); }, std::ptrdiff_t(10),
        topology);
  };
  if (ctx.dim == 2) {
    search(std::type_identity<Box2>{}, [&](std::size_t c) { return ctx.cellBbox2(c); });
  } else {
    search(std::type_identity<Box3>{}, [&](std::size_t c) { return ctx.cellBbox3(c); });
  }
  std::sort(out.pairs.begin(), out.pairs.end());
  out.pairs.erase(std::unique(out.pairs.begin(), out.pairs.end()), out.pairs.end());
  return out;
}

// ---- 1. orientation --------------------------------------------------------------------------
CheckResult checkOrientation(Context& ctx) {
  CheckResult r = makeResult("orientation");
  const MeshData& mesh = ctx.mesh;
  std::size_t inverted = 0, degenerate = 0;
  nlohmann::json first = nlohmann::json::array();
  std::vector<std::string> listed;
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    const auto& n = mesh.cells[c];
    const CGAL::Orientation o =
        ctx.dim == 2 ? CGAL::orientation(ctx.p2[n[0]], ctx.p2[n[1]], ctx.p2[n[2]])
                     : CGAL::orientation(ctx.p3[n[0]], ctx.p3[n[1]], ctx.p3[n[2]], ctx.p3[n[3]]);
    if (o == CGAL::POSITIVE) continue;
    const char* what = o == CGAL::NEGATIVE ? "inverted" : "degenerate";
    (o == CGAL::NEGATIVE ? inverted : degenerate)++;
    if (first.size() < kFirstReported) {
      nlohmann::json j = detail::cellJson(mesh, c);
      j["problem"] = what;
      first.push_back(j);
    }
    if (listed.size() < kFirstInMessage)
      listed.push_back(detail::describeCell(mesh, c) + " " + what);
  }
  r.details = {{"cells", mesh.cells.size()},
               {"inverted", inverted},
               {"degenerate", degenerate},
               {"first", first}};
  if (mesh.cells.empty()) {
    r.status = CheckStatus::Fail;
    r.message = "the mesh has no cells";
  } else if (inverted + degenerate > 0) {
    r.status = CheckStatus::Fail;
    r.message = std::to_string(inverted) + " inverted and " + std::to_string(degenerate) +
                " degenerate cells: ";
    for (std::size_t i = 0; i < listed.size(); ++i) r.message += (i ? "; " : "") + listed[i];
    if (inverted + degenerate > listed.size()) r.message += "; ...";
  } else {
    r.message = "all " + std::to_string(mesh.cells.size()) + " cells positively oriented";
  }
  return r;
}

// ---- 4. interfaces_conforming ----------------------------------------------------------------
// Up component of a facet's outward unit normal (outward: away from the cell's opposite node).
double outwardUp(const Context& ctx, const Facet& f) {
  const auto& x = ctx.mesh.nodes;
  const auto& a = x[f.v[0]];
  const auto& o = x[f.opposite];
  if (ctx.dim == 2) {
    const auto& b = x[f.v[1]];
    double nx = -(b[1] - a[1]), ny = b[0] - a[0];
    if (nx * (o[0] - a[0]) + ny * (o[1] - a[1]) > 0) ny = -ny, nx = -nx;
    const double len = std::hypot(nx, ny);
    return len > 0 ? ny / len : 0.0;
  }
  const auto& b = x[f.v[1]];
  const auto& c = x[f.v[2]];
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  if (n[0] * (o[0] - a[0]) + n[1] * (o[1] - a[1]) + n[2] * (o[2] - a[2]) > 0)
    for (double& e : n) e = -e;
  const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  return len > 0 ? n[2] / len : 0.0;
}

double facetMeasure(const Context& ctx, const Facet& f) {
  if (ctx.dim == 2)
    return std::sqrt(CGAL::to_double(CGAL::squared_distance(ctx.p2[f.v[0]], ctx.p2[f.v[1]])));
  return std::sqrt(CGAL::to_double(
      K::Triangle_3(ctx.p3[f.v[0]], ctx.p3[f.v[1]], ctx.p3[f.v[2]]).squared_area()));
}

struct InterfaceSide {
  std::vector<std::pair<Key, std::size_t>> on;  // facets on the plane: key, index into facets
  std::size_t near = 0;                         // facing the other ply near, not on, the plane
  double measure = 0.0;
};

InterfaceSide collectSide(const Context& ctx, const std::vector<Facet>& facets, double height,
                          double tol, double band, bool faces_down) {
  InterfaceSide side;
  for (std::size_t i = 0; i < facets.size(); ++i) {
    const Facet& f = facets[i];
    const double up = outwardUp(ctx, f);
    if (faces_down ? !(up < -0.5) : !(up > 0.5)) continue;
    bool on = true, near = true;
    for (int j = 0; j < ctx.k; ++j) {
      const double d = std::abs(ctx.up(f.v[j]) - height);
      on = on && d <= tol;
      near = near && d <= band;
    }
    if (on) {
      side.on.emplace_back(keyOf(f, ctx.k), i);
      side.measure += facetMeasure(ctx, f);
    } else if (near) {
      ++side.near;
    }
  }
  std::sort(side.on.begin(), side.on.end());
  return side;
}

// In-plane projection of a node on the interface (2D: x along the interface line).
P2 projected(const Context& ctx, std::size_t n, double height) {
  const auto& x = ctx.mesh.nodes[n];
  return ctx.dim == 2 ? P2(x[0], height) : P2(x[0], x[1]);
}

// Nodes of `nodes` lying strictly inside (3D: inside or on an edge, not at a vertex of) a facet
// of `facets`, after projecting both on the interface plane.
std::vector<std::size_t> hangingNodes(const Context& ctx, const std::vector<std::size_t>& nodes,
                                      const std::vector<const Facet*>& facets, double height) {
  std::vector<Box2> node_boxes, facet_boxes;
  node_boxes.reserve(nodes.size());
  facet_boxes.reserve(facets.size());
  for (std::size_t n : nodes) node_boxes.emplace_back(projected(ctx, n, height).bbox(), n);
  for (std::size_t i = 0; i < facets.size(); ++i) {
    CGAL::Bbox_2 b = projected(ctx, facets[i]->v[0], height).bbox();
    for (int j = 1; j < ctx.k; ++j) b += projected(ctx, facets[i]->v[j], height).bbox();
    facet_boxes.emplace_back(b, i);
  }
  std::vector<std::size_t> out;
  auto test = [&](const Box2& nb, const Box2& fb) {
    const std::size_t n = nb.info();
    const Facet& f = *facets[fb.info()];
    for (int j = 0; j < ctx.k; ++j)
      if (f.v[j] == n) return;
    const P2 p = projected(ctx, n, height);
    const P2 a = projected(ctx, f.v[0], height);
    const P2 b = projected(ctx, f.v[1], height);
    bool hanging = false;
    if (ctx.dim == 2) {
      hanging = CGAL::collinear_are_strictly_ordered_along_line(a, p, b);
    } else {
      const K::Triangle_2 t(a, b, projected(ctx, f.v[2], height));
      hanging = !t.is_degenerate() && t.bounded_side(p) != CGAL::ON_UNBOUNDED_SIDE && p != t[0] &&
                p != t[1] && p != t[2];
    }
    if (hanging) out.push_back(n);
  };
  CGAL::box_intersection_d(node_boxes.begin(), node_boxes.end(), facet_boxes.begin(),
                           facet_boxes.end(), test, std::ptrdiff_t(10),
                           CGAL::Box_intersection_d::CLOSED);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// Pairs of distinct nodes (one per list) closer than tol.
std::vector<std::pair<std::size_t, std::size_t>> duplicateNodes(const Context& ctx,
                                                                const std::vector<std::size_t>& a,
                                                                const std::vector<std::size_t>& b,
                                                                double tol) {
  auto box = [&](std::size_t n) {
    const auto& x = ctx.mesh.nodes[n];
    return Box3(
        CGAL::Bbox_3(x[0] - tol, x[1] - tol, x[2] - tol, x[0] + tol, x[1] + tol, x[2] + tol), n);
  };
  std::vector<Box3> ba, bb;
  for (std::size_t n : a) ba.push_back(box(n));
  for (std::size_t n : b) bb.push_back(box(n));
  std::vector<std::pair<std::size_t, std::size_t>> out;
  CGAL::box_intersection_d(
      ba.begin(), ba.end(), bb.begin(), bb.end(),
      [&](const Box3& x, const Box3& y) {
        if (x.info() == y.info()) return;
        const auto& p = ctx.mesh.nodes[x.info()];
        const auto& q = ctx.mesh.nodes[y.info()];
        const double d2 = (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                          (p[2] - q[2]) * (p[2] - q[2]);
        if (d2 <= tol * tol) out.emplace_back(x.info(), y.info());
      },
      std::ptrdiff_t(10), CGAL::Box_intersection_d::CLOSED);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

nlohmann::json checkOneInterface(Context& ctx, const InterfaceInfo& itf, std::string* problem) {
  const MeshData& mesh = ctx.mesh;
  nlohmann::json j = {
      {"name", itf.name}, {"upper", itf.upper}, {"lower", itf.lower}, {"height", itf.height}};
  const auto plies = static_cast<int>(mesh.plies.size());
  if (itf.upper < 0 || itf.upper >= plies || itf.lower < 0 || itf.lower >= plies ||
      itf.upper == itf.lower) {
    j["conforming"] = false;
    j["problems"] = {"unknown plies"};
    *problem = "refers to plies " + std::to_string(itf.upper) + " and " +
               std::to_string(itf.lower) + " of " + std::to_string(plies);
    return j;
  }
  const auto upper = static_cast<std::size_t>(itf.upper);
  const auto lower = static_cast<std::size_t>(itf.lower);
  const double t_upper = mesh.plies[upper].top - mesh.plies[upper].bottom;
  const double t_lower = mesh.plies[lower].top - mesh.plies[lower].bottom;
  const double thinner = std::min(t_upper, t_lower);
  const double tol = std::max(1e-6 * thinner, 1e-12);
  const double band = std::max(0.5 * thinner, tol);  // "near" the plane
  j["tolerance"] = tol;
  j["upper_bottom"] = mesh.plies[upper].bottom;
  j["lower_top"] = mesh.plies[lower].top;

  const GroupFacets& by_ply = ctx.byPly();
  const auto& fu = by_ply.facets[upper];
  const auto& fl = by_ply.facets[lower];
  const InterfaceSide su = collectSide(ctx, fu, itf.height, tol, band, true);
  const InterfaceSide sl = collectSide(ctx, fl, itf.height, tol, band, false);

  std::vector<const Facet*> only_u, only_l;
  std::size_t shared = 0;
  {
    std::size_t i = 0, m = 0;
    while (i < su.on.size() || m < sl.on.size()) {
      if (m == sl.on.size() || (i < su.on.size() && su.on[i].first < sl.on[m].first)) {
        only_u.push_back(&fu[su.on[i++].second]);
      } else if (i == su.on.size() || sl.on[m].first < su.on[i].first) {
        only_l.push_back(&fl[sl.on[m++].second]);
      } else {
        ++shared;
        ++i;
        ++m;
      }
    }
  }
  const bool conforming = !su.on.empty() && only_u.empty() && only_l.empty();
  j["facets_upper"] = su.on.size();
  j["facets_lower"] = sl.on.size();
  j["shared_facets"] = shared;
  j["only_upper"] = only_u.size();
  j["only_lower"] = only_l.size();
  j["measure_upper"] = su.measure;
  j["measure_lower"] = sl.measure;
  j["near_facets_upper"] = su.near;
  j["near_facets_lower"] = sl.near;
  j["conforming"] = conforming;
  if (conforming) return j;

  // Diagnosis.
  std::vector<std::string> problems;
  std::vector<std::string> words;
  auto nodesOf = [&](const std::vector<const Facet*>& fs) {
    std::vector<std::size_t> n;
    for (const Facet* f : fs)
      for (int q = 0; q < ctx.k; ++q) n.push_back(f->v[q]);
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
    return n;
  };
  const auto nodes_u = nodesOf(only_u);
  const auto nodes_l = nodesOf(only_l);
  std::vector<std::size_t> hanging = hangingNodes(ctx, nodes_u, only_l, itf.height);
  {
    auto more = hangingNodes(ctx, nodes_l, only_u, itf.height);
    hanging.insert(hanging.end(), more.begin(), more.end());
    std::sort(hanging.begin(), hanging.end());
    hanging.erase(std::unique(hanging.begin(), hanging.end()), hanging.end());
  }
  j["hanging_nodes"] = hanging.size();
  if (!hanging.empty()) {
    problems.push_back("hanging node");
    nlohmann::json first = nlohmann::json::array();
    for (std::size_t q = 0; q < hanging.size() && q < kFirstReported; ++q)
      first.push_back(nodeJson(mesh, hanging[q]));
    j["first_hanging"] = first;
    words.push_back(std::to_string(hanging.size()) + " hanging nodes (first " +
                    nodeLabel(mesh, hanging.front()) + ")");
  }
  const auto duplicates = duplicateNodes(ctx, nodes_u, nodes_l, tol);
  {
    std::vector<std::size_t> dup_u;
    for (const auto& d : duplicates) dup_u.push_back(d.first);
    dup_u.erase(std::unique(dup_u.begin(), dup_u.end()), dup_u.end());
    j["duplicate_nodes"] = dup_u.size();
    if (!duplicates.empty()) {
      problems.push_back("duplicate nodes");
      nlohmann::json first = nlohmann::json::array();
      for (std::size_t q = 0; q < duplicates.size() && q < kFirstReported; ++q)
        first.push_back({duplicates[q].first, duplicates[q].second});
      j["first_duplicates"] = first;
      words.push_back(std::to_string(dup_u.size()) +
                      " duplicate nodes, not shared by the plies (first " +
                      nodeLabel(mesh, duplicates.front().first) + " and " +
                      nodeLabel(mesh, duplicates.front().second) + ")");
    }
  }
  const double larger = std::max(su.measure, sl.measure);
  const bool measure_differs = std::abs(su.measure - sl.measure) > 1e-6 * larger;
  if (su.near + sl.near > 0 || measure_differs || su.on.empty() || sl.on.empty()) {
    problems.push_back("gap");
    std::string w = "gap: ";
    const char* length = ctx.dim == 2 ? "length" : "area";
    if (su.on.empty() || sl.on.empty())
      w += std::string(su.on.empty() ? "upper" : "lower") + " ply has no facet at the height " +
           mm(itf.height);
    else
      w += std::string(length) + " covered above " + num(su.measure) + ", below " + num(sl.measure);
    if (su.near + sl.near > 0)
      w += ", " + std::to_string(su.near + sl.near) + " facets near but not on the plane";
    words.push_back(w);
  }
  // Overlap of the two plies' cells. Overlapping interiors share a point off the plane (beyond
  // tol), inside an upper cell reaching below the plane or a lower cell reaching above it; the
  // candidates on the other side then lie within that reach.
  {
    std::vector<std::size_t> cu, cl;
    std::vector<std::pair<double, double>> range(mesh.cells.size());
    double lowest_upper = itf.height - tol, highest_lower = itf.height + tol;
    bool pokes = false;
    for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
      const int p = mesh.cell_ply[c];
      if (p != itf.upper && p != itf.lower) continue;
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (int q = 0; q < mesh.nodesPerCell(); ++q) {
        lo = std::min(lo, ctx.up(mesh.cells[c][q]));
        hi = std::max(hi, ctx.up(mesh.cells[c][q]));
      }
      range[c] = {lo, hi};
      if (p == itf.upper && lo < itf.height - tol) {
        pokes = true;
        lowest_upper = std::min(lowest_upper, lo);
      }
      if (p == itf.lower && hi > itf.height + tol) {
        pokes = true;
        highest_lower = std::max(highest_lower, hi);
      }
    }
    if (pokes)
      for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
        const int p = mesh.cell_ply[c];
        if (p == itf.upper && range[c].first < highest_lower) cu.push_back(c);
        if (p == itf.lower && range[c].second > lowest_upper) cl.push_back(c);
      }
    const OverlapResult ov = overlappingCells(ctx, cu, cl, false);
    j["overlapping_cell_pairs"] = ov.pairs.size();
    if (!ov.pairs.empty()) {
      problems.push_back("overlap");
      j["first_overlap"] = {detail::cellJson(mesh, ov.pairs.front().first),
                            detail::cellJson(mesh, ov.pairs.front().second)};
      words.push_back(std::to_string(ov.pairs.size()) + " overlapping cell pairs (first " +
                      detail::describeCell(mesh, ov.pairs.front().first) + " and " +
                      detail::describeCell(mesh, ov.pairs.front().second) + ")");
    }
  }
  if (problems.empty()) {
    problems.push_back("facets differ");
    words.push_back(std::to_string(only_u.size()) + " facets above and " +
                    std::to_string(only_l.size()) + " below do not match");
  }
  j["problems"] = problems;
  *problem = std::to_string(shared) + " shared facets, " + std::to_string(only_u.size()) +
             " only above, " + std::to_string(only_l.size()) + " only below";
  for (const auto& w : words) *problem += "; " + w;
  return j;
}

CheckResult checkInterfaces(Context& ctx) {
  CheckResult r = makeResult("interfaces_conforming");
  nlohmann::json list = nlohmann::json::array();
  std::vector<std::string> failures;
  std::size_t shared = 0;
  for (const InterfaceInfo& itf : ctx.mesh.interfaces) {
    std::string problem;
    nlohmann::json j = checkOneInterface(ctx, itf, &problem);
    if (!j["conforming"].get<bool>()) {
      failures.push_back((itf.name.empty() ? std::string("interface") : itf.name) +
                         " not conforming: " + problem);
    } else {
      shared += j["shared_facets"].get<std::size_t>();
    }
    list.push_back(std::move(j));
  }
  r.details = {{"interfaces", list}};
  if (ctx.mesh.interfaces.empty()) {
    r.message = "no interfaces";
  } else if (!failures.empty()) {
    r.status = CheckStatus::Fail;
    r.message = failures.front();
    for (std::size_t i = 1; i < failures.size(); ++i) r.message += " | " + failures[i];
  } else {
    const std::size_t n = ctx.mesh.interfaces.size();
    r.message = (n == 1 ? std::string("the interface is")
                        : "all " + std::to_string(n) + " interfaces are") +
                " conforming (" + std::to_string(shared) + " shared facets)";
  }
  return r;
}

// ---- 5. boundary_closed ----------------------------------------------------------------------
std::size_t findRoot(std::vector<std::size_t>& parent, std::size_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

CheckResult checkBoundaryClosed(Context& ctx) {
  CheckResult r = makeResult("boundary_closed");
  const MeshData& mesh = ctx.mesh;
  const GroupFacets& bf = ctx.byBody();
  std::vector<std::size_t> cells_per_body(mesh.bodies.size(), 0);
  for (int b : mesh.cell_body) ++cells_per_body[static_cast<std::size_t>(b)];
  nlohmann::json bodies = nlohmann::json::array();
  std::vector<std::string> failures, summary;
  for (std::size_t b = 0; b < mesh.bodies.size(); ++b) {
    if (cells_per_body[b] == 0) continue;
    const auto& facets = bf.facets[b];
    nlohmann::json j = {{"body", bodyName(mesh, b)},
                        {"cells", cells_per_body[b]},
                        {"facets", facets.size()},
                        {"facets_shared_by_more_than_two", bf.overshared[b]}};
    // Vertices of the boundary, compact indices for the union-find.
    std::vector<std::size_t> verts;
    verts.reserve(facets.size() * static_cast<std::size_t>(ctx.k));
    for (const Facet& f : facets)
      for (int q = 0; q < ctx.k; ++q) verts.push_back(f.v[q]);
    std::vector<std::size_t> unique_verts = verts;
    std::sort(unique_verts.begin(), unique_verts.end());
    unique_verts.erase(std::unique(unique_verts.begin(), unique_verts.end()), unique_verts.end());
    auto compact = [&](std::size_t n) {
      return static_cast<std::size_t>(
          std::lower_bound(unique_verts.begin(), unique_verts.end(), n) - unique_verts.begin());
    };
    std::vector<std::size_t> parent(unique_verts.size());
    std::iota(parent.begin(), parent.end(), std::size_t(0));
    for (const Facet& f : facets)
      for (int q = 1; q < ctx.k; ++q) {
        const std::size_t x = findRoot(parent, compact(f.v[0]));
        const std::size_t y = findRoot(parent, compact(f.v[q]));
        if (x != y) parent[x] = y;
      }
    std::size_t components = 0;
    for (std::size_t q = 0; q < parent.size(); ++q)
      if (findRoot(parent, q) == q) ++components;

    std::size_t bad = 0;
    nlohmann::json first = nlohmann::json::array();
    std::string first_text;
    if (ctx.dim == 2) {
      // Every boundary vertex has exactly two boundary edges.
      std::sort(verts.begin(), verts.end());
      for (std::size_t i = 0; i < verts.size();) {
        std::size_t e = i;
        while (e < verts.size() && verts[e] == verts[i]) ++e;
        if (e - i != 2) {
          if (bad == 0)
            first_text =
                nodeLabel(mesh, verts[i]) + " has " + std::to_string(e - i) + " boundary edges";
          if (first.size() < kFirstReported) {
            nlohmann::json n = nodeJson(mesh, verts[i]);
            n["boundary_edges"] = e - i;
            first.push_back(n);
          }
          ++bad;
        }
        i = e;
      }
      j["loops"] = components;
      j["bad_vertices"] = bad;
      if (bad) j["first_bad_vertices"] = first;
    } else {
      // Every edge of the boundary triangles is shared by exactly two of them.
      std::vector<std::pair<std::size_t, std::size_t>> edges;
      edges.reserve(facets.size() * 3);
      for (const Facet& f : facets)
        for (int q = 0; q < 3; ++q) {
          const std::size_t x = f.v[q], y = f.v[(q + 1) % 3];
          edges.emplace_back(std::min(x, y), std::max(x, y));
        }
      std::sort(edges.begin(), edges.end());
      for (std::size_t i = 0; i < edges.size();) {
        std::size_t e = i;
        while (e < edges.size() && edges[e] == edges[i]) ++e;
        if (e - i != 2) {
          if (bad == 0)
            first_text = "edge " + nodeLabel(mesh, edges[i].first) + " - " +
                         nodeLabel(mesh, edges[i].second) + " is on " + std::to_string(e - i) +
                         " boundary triangles";
          if (first.size() < kFirstReported)
            first.push_back(
                {{"nodes", {edges[i].first, edges[i].second}}, {"boundary_triangles", e - i}});
          ++bad;
        }
        i = e;
      }
      j["shells"] = components;
      j["open_edges"] = bad;
      if (bad) j["first_open_edges"] = first;
    }
    const std::string name = bodyName(mesh, b);
    if (bad > 0) {
      failures.push_back(name + ": " + std::to_string(bad) +
                         (ctx.dim == 2 ? " boundary vertices without exactly two boundary edges"
                                       : " boundary edges not shared by exactly two triangles") +
                         " (" + first_text + ")");
    } else if (bf.overshared[b] > 0) {
      failures.push_back(name + ": " + std::to_string(bf.overshared[b]) +
                         " facets shared by more than two cells");
    } else if (facets.empty()) {
      failures.push_back(name + ": no boundary facets");
    }
    summary.push_back(name + ": " + std::to_string(components) +
                      (ctx.dim == 2 ? (components == 1 ? " loop" : " loops")
                                    : (components == 1 ? " shell" : " shells")));
    bodies.push_back(std::move(j));
  }
  r.details = {{"bodies", bodies}};
  if (!failures.empty()) {
    r.status = CheckStatus::Fail;
    r.message = failures.front();
    for (std::size_t i = 1; i < failures.size(); ++i) r.message += "; " + failures[i];
  } else {
    r.message = "all boundaries closed";
    for (std::size_t i = 0; i < summary.size(); ++i)
      r.message += (i ? ", " : " (") + summary[i] + (i + 1 == summary.size() ? ")" : "");
  }
  return r;
}

// ---- 6. boundary_simple ----------------------------------------------------------------------
// Boundary facets of one body that meet where they should not. 2D: segments without a common
// node that intersect, or with one that overlap collinearly. 3D: triangles without a common node
// that intersect; with one common node, an opposite edge through the other triangle; with a
// common edge, the two folded onto each other (coplanar, same side).
std::vector<std::pair<std::size_t, std::size_t>> selfIntersections(const Context& ctx,
                                                                   const std::vector<Facet>& fs) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  if (ctx.dim == 2) {
    std::vector<Box2> boxes;
    boxes.reserve(fs.size());
    for (std::size_t i = 0; i < fs.size(); ++i) {
      const P2& a = ctx.p2[fs[i].v[0]];
      const P2& b = ctx.p2[fs[i].v[1]];
      if (a == b) continue;  // degenerate: the orientation check reports its cell
      boxes.emplace_back(a.bbox() + b.bbox(), i);
    }
    auto test = [&](const Box2& bx, const Box2& by) {
      const Facet& s = fs[bx.info()];
      const Facet& t = fs[by.info()];
      int shared = 0;
      std::size_t common = 0;
      for (int p = 0; p < 2; ++p)
        for (int q = 0; q < 2; ++q)
          if (s.v[p] == t.v[q]) {
            ++shared;
            common = s.v[p];
          }
      bool hit = false;
      if (shared == 0) {
        hit = CGAL::do_intersect(K::Segment_2(ctx.p2[s.v[0]], ctx.p2[s.v[1]]),
                                 K::Segment_2(ctx.p2[t.v[0]], ctx.p2[t.v[1]]));
      } else if (shared == 1) {
        const P2& v = ctx.p2[common];
        const P2& p = ctx.p2[s.v[0] == common ? s.v[1] : s.v[0]];
        const P2& q = ctx.p2[t.v[0] == common ? t.v[1] : t.v[0]];
        hit = CGAL::collinear(v, p, q) && !CGAL::collinear_are_ordered_along_line(p, v, q);
      }
      if (hit) out.emplace_back(std::min(bx.info(), by.info()), std::max(bx.info(), by.info()));
    };
    CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), test);
  } else {
    std::vector<Box3> boxes;
    boxes.reserve(fs.size());
    for (std::size_t i = 0; i < fs.size(); ++i) {
      const P3& a = ctx.p3[fs[i].v[0]];
      const P3& b = ctx.p3[fs[i].v[1]];
      const P3& c = ctx.p3[fs[i].v[2]];
      if (CGAL::collinear(a, b, c)) continue;  // degenerate: reported by the orientation check
      boxes.emplace_back(a.bbox() + b.bbox() + c.bbox(), i);
    }
    auto test = [&](const Box3& bx, const Box3& by) {
      const Facet& s = fs[bx.info()];
      const Facet& t = fs[by.info()];
      int shared = 0;
      int si = -1, ti = -1;  // a common node's position in s and t
      for (int p = 0; p < 3; ++p)
        for (int q = 0; q < 3; ++q)
          if (s.v[p] == t.v[q]) {
            ++shared;
            si = p;
            ti = q;
          }
      const P3* a[3] = {&ctx.p3[s.v[0]], &ctx.p3[s.v[1]], &ctx.p3[s.v[2]]};
      const P3* b[3] = {&ctx.p3[t.v[0]], &ctx.p3[t.v[1]], &ctx.p3[t.v[2]]};
      bool hit = false;
      if (shared == 0) {
        hit = CGAL::do_intersect(K::Triangle_3(*a[0], *a[1], *a[2]),
                                 K::Triangle_3(*b[0], *b[1], *b[2]));
      } else if (shared == 1) {
        const K::Segment_3 es(*a[(si + 1) % 3], *a[(si + 2) % 3]);
        const K::Segment_3 et(*b[(ti + 1) % 3], *b[(ti + 2) % 3]);
        hit = CGAL::do_intersect(es, K::Triangle_3(*b[0], *b[1], *b[2])) ||
              CGAL::do_intersect(et, K::Triangle_3(*a[0], *a[1], *a[2]));
      } else if (shared == 2) {
        // Common edge (x, y); third nodes p (of s) and q (of t).
        int ps = 0, qt = 0;
        for (int p = 0; p < 3; ++p) {
          bool in_t = false;
          for (int q = 0; q < 3; ++q) in_t = in_t || s.v[p] == t.v[q];
          if (!in_t) ps = p;
        }
        for (int q = 0; q < 3; ++q) {
          bool in_s = false;
          for (int p = 0; p < 3; ++p) in_s = in_s || t.v[q] == s.v[p];
          if (!in_s) qt = q;
        }
        const P3& x = *a[(ps + 1) % 3];
        const P3& y = *a[(ps + 2) % 3];
        hit = CGAL::coplanar(x, y, *a[ps], *b[qt]) &&
              CGAL::coplanar_orientation(x, y, *a[ps], *b[qt]) == CGAL::POSITIVE;
      }
      if (hit) out.emplace_back(std::min(bx.info(), by.info()), std::max(bx.info(), by.info()));
    };
    CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), test);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

CheckResult checkBoundarySimple(Context& ctx) {
  CheckResult r = makeResult("boundary_simple");
  const MeshData& mesh = ctx.mesh;
  const GroupFacets& bf = ctx.byBody();
  nlohmann::json bodies = nlohmann::json::array();
  std::vector<std::string> failures;
  std::size_t total = 0;
  for (std::size_t b = 0; b < mesh.bodies.size(); ++b) {
    const auto& facets = bf.facets[b];
    if (facets.empty()) continue;
    total += facets.size();
    const auto hits = selfIntersections(ctx, facets);
    nlohmann::json j = {{"body", bodyName(mesh, b)},
                        {"facets", facets.size()},
                        {"intersecting_pairs", hits.size()}};
    if (!hits.empty()) {
      nlohmann::json first = nlohmann::json::array();
      auto facetJson = [&](const Facet& f) {
        nlohmann::json nodes = nlohmann::json::array();
        for (int q = 0; q < ctx.k; ++q) nodes.push_back(f.v[q]);
        return nlohmann::json{{"nodes", nodes}, {"cell", f.cell}};
      };
      for (std::size_t q = 0; q < hits.size() && q < kFirstReported; ++q)
        first.push_back({facetJson(facets[hits[q].first]), facetJson(facets[hits[q].second])});
      j["first"] = first;
      const Facet& f1 = facets[hits.front().first];
      const Facet& f2 = facets[hits.front().second];
      failures.push_back(bodyName(mesh, b) + ": " + std::to_string(hits.size()) +
                         " pairs of boundary " + (ctx.dim == 2 ? "segments" : "triangles") +
                         " intersect (first: facets of " + detail::describeCell(mesh, f1.cell) +
                         " and " + detail::describeCell(mesh, f2.cell) + ")");
    }
    bodies.push_back(std::move(j));
  }
  r.details = {{"bodies", bodies}};
  if (!failures.empty()) {
    r.status = CheckStatus::Fail;
    r.message = failures.front();
    for (std::size_t i = 1; i < failures.size(); ++i) r.message += "; " + failures[i];
  } else {
    r.message = "no self-intersection among " + std::to_string(total) + " boundary facets";
  }
  return r;
}

// ---- 7. impactor_clearance -------------------------------------------------------------------
using SegmentIt = std::vector<K::Segment_3>::const_iterator;
using SegmentTree =
    CGAL::AABB_tree<CGAL::AABB_traits<K, CGAL::AABB_segment_primitive<K, SegmentIt>>>;
using TriangleIt = std::vector<K::Triangle_3>::const_iterator;
using TriangleTree =
    CGAL::AABB_tree<CGAL::AABB_traits<K, CGAL::AABB_triangle_primitive<K, TriangleIt>>>;

// Boundary facets of a set of bodies as 3D primitives (2D embedded at z = 0), and their nodes.
struct Surface {
  std::vector<K::Segment_3> segments;
  std::vector<K::Triangle_3> triangles;
  std::vector<std::size_t> nodes;
  bool empty() const { return segments.empty() && triangles.empty(); }
};
Surface surfaceOf(Context& ctx, const std::vector<bool>& bodies) {
  Surface s;
  const GroupFacets& bf = ctx.byBody();
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    if (!bodies[b]) continue;
    for (const Facet& f : bf.facets[b]) {
      const P3& a = ctx.p3[f.v[0]];
      const P3& c = ctx.p3[f.v[1]];
      if (ctx.dim == 2) {
        if (a == c) continue;
        s.segments.emplace_back(a, c);
      } else {
        const P3& d = ctx.p3[f.v[2]];
        if (CGAL::collinear(a, c, d)) continue;
        s.triangles.emplace_back(a, c, d);
      }
      for (int q = 0; q < ctx.k; ++q) s.nodes.push_back(f.v[q]);
    }
  }
  std::sort(s.nodes.begin(), s.nodes.end());
  s.nodes.erase(std::unique(s.nodes.begin(), s.nodes.end()), s.nodes.end());
  return s;
}

// Smallest squared distance from the nodes (optionally only those inside a box) to the surface.
template <class Tree>
double minSquaredDistance(const Context& ctx, const Tree& tree,
                          const std::vector<std::size_t>& nodes,
                          const std::optional<CGAL::Bbox_3>& within) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t n : nodes) {
    const P3& p = ctx.p3[n];
    if (within && !CGAL::do_overlap(*within, p.bbox())) continue;
    best = std::min(best, CGAL::to_double(tree.squared_distance(p)));
  }
  return best;
}

double surfaceDistance(const Context& ctx, const Surface& imp, const Surface& lam) {
  auto distance = [&](const auto& imp_prims, const auto& lam_prims, auto tag) {
    using Tree = typename decltype(tag)::type;
    Tree lam_tree(lam_prims.begin(), lam_prims.end());
    lam_tree.accelerate_distance_queries();
    const double d1 = minSquaredDistance(ctx, lam_tree, imp.nodes, std::nullopt);
    // Laminate nodes farther than sqrt(d1) from the impactor's box cannot do better.
    CGAL::Bbox_3 box = ctx.p3[imp.nodes.front()].bbox();
    for (std::size_t n : imp.nodes) box += ctx.p3[n].bbox();
    const double grow = std::sqrt(d1) * (1.0 + 1e-9) + 1e-300;
    box = CGAL::Bbox_3(box.xmin() - grow, box.ymin() - grow, box.zmin() - grow, box.xmax() + grow,
                       box.ymax() + grow, box.zmax() + grow);
    Tree imp_tree(imp_prims.begin(), imp_prims.end());
    imp_tree.accelerate_distance_queries();
    const double d2 = minSquaredDistance(ctx, imp_tree, lam.nodes, box);
    return std::sqrt(std::min(d1, d2));
  };
  struct SegmentTag {
    using type = SegmentTree;
  };
  struct TriangleTag {
    using type = TriangleTree;
  };
  if (ctx.dim == 2) return distance(imp.segments, lam.segments, SegmentTag{});
  return distance(imp.triangles, lam.triangles, TriangleTag{});
}

CheckResult checkImpactorClearance(Context& ctx) {
  CheckResult r = makeResult("impactor_clearance");
  const MeshData& mesh = ctx.mesh;
  const CheckOptions& options = ctx.options;
  std::vector<bool> impactor(mesh.bodies.size(), false), laminate(mesh.bodies.size(), false);
  bool any_impactor = false;
  for (std::size_t b = 0; b < mesh.bodies.size(); ++b) {
    impactor[b] = mesh.bodies[b].kind == BodyKind::Impactor;
    laminate[b] = mesh.bodies[b].kind == BodyKind::Laminate;
    any_impactor = any_impactor || impactor[b];
  }
  const nlohmann::json asked =
      options.impactor_gap ? nlohmann::json(*options.impactor_gap) : nlohmann::json(nullptr);
  if (!any_impactor) {
    r.message = "no impactor";
    r.details = {{"measured_gap", nullptr}, {"asked_gap", asked}, {"overlapping_cells", 0}};
    return r;
  }
  std::vector<std::size_t> imp_cells, other_cells;
  CGAL::Bbox_3 imp_box;
  bool first_box = true;
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    if (!impactor[static_cast<std::size_t>(mesh.cell_body[c])]) continue;
    imp_cells.push_back(c);
    imp_box = first_box ? ctx.cellBbox3(c) : imp_box + ctx.cellBbox3(c);
    first_box = false;
  }
  if (imp_cells.empty()) {
    r.status = CheckStatus::Warning;
    r.message = "the impactor body has no cells";
    r.details = {{"measured_gap", nullptr}, {"asked_gap", asked}, {"overlapping_cells", 0}};
    return r;
  }
  for (std::size_t c = 0; c < mesh.cells.size(); ++c)
    if (!impactor[static_cast<std::size_t>(mesh.cell_body[c])] &&
        CGAL::do_overlap(imp_box, ctx.cellBbox3(c)))
      other_cells.push_back(c);
  const OverlapResult ov = overlappingCells(ctx, imp_cells, other_cells, true);
  std::vector<std::size_t> over_imp, over_other;
  for (const auto& p : ov.pairs) {
    over_imp.push_back(p.first);
    over_other.push_back(p.second);
  }
  for (auto* v : {&over_imp, &over_other}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
  }

  const Surface imp_surface = surfaceOf(ctx, impactor);
  const Surface lam_surface = surfaceOf(ctx, laminate);
  std::optional<double> measured;
  if (!imp_surface.empty() && !lam_surface.empty())
    measured = surfaceDistance(ctx, imp_surface, lam_surface);

  r.details = {{"measured_gap", measured ? nlohmann::json(*measured) : nlohmann::json(nullptr)},
               {"asked_gap", asked},
               {"relative_tolerance", options.gap_relative_tolerance},
               {"overlapping_cells", over_imp.size()},
               {"overlapped_cells", over_other.size()},
               {"overlapping_pairs", ov.pairs.size()},
               {"pairs_sharing_nodes", ov.sharing_nodes}};
  std::vector<std::string> failures;
  if (!ov.pairs.empty()) {
    r.details["first_overlap"] = {detail::cellJson(mesh, ov.pairs.front().first),
                                  detail::cellJson(mesh, ov.pairs.front().second)};
    std::string w = "impactor overlaps the laminate: " + std::to_string(over_imp.size()) +
                    " impactor cells overlap " + std::to_string(over_other.size()) +
                    " other cells (first " + detail::describeCell(mesh, ov.pairs.front().first) +
                    " and " + detail::describeCell(mesh, ov.pairs.front().second) + ")";
    if (ov.sharing_nodes > 0) w += ", " + std::to_string(ov.sharing_nodes) + " pairs share nodes";
    failures.push_back(w);
  }
  const std::string measured_text = measured ? mm(*measured) : std::string("unknown");
  if (options.impactor_gap) {
    const double want = *options.impactor_gap;
    const double allowed = std::max(options.gap_relative_tolerance * std::abs(want), 1e-12);
    if (!measured) {
      failures.push_back("no laminate boundary to measure the gap to");
    } else if (std::abs(*measured - want) > allowed) {
      failures.push_back("gap " + measured_text + " between impactor and laminate, asked " +
                         mm(want) + " +- " + num(options.gap_relative_tolerance * 100.0, 3) + "%");
    }
  }
  if (!failures.empty()) {
    r.status = CheckStatus::Fail;
    r.message = failures.front();
    for (std::size_t i = 1; i < failures.size(); ++i) r.message += "; " + failures[i];
  } else if (options.impactor_gap) {
    r.message = "gap " + measured_text + " (asked " + mm(*options.impactor_gap) + "), no overlap";
  } else {
    r.message = "no overlap, gap " + measured_text;
  }
  return r;
}

}  // namespace

namespace detail {

std::vector<CheckResult> runCgalChecks(const MeshData& mesh, const CheckOptions& options) {
  Context ctx(mesh, options);
  std::vector<CheckResult> out;
  out.push_back(checkOrientation(ctx));
  out.push_back(checkInterfaces(ctx));
  out.push_back(checkBoundaryClosed(ctx));
  out.push_back(checkBoundarySimple(ctx));
  out.push_back(checkImpactorClearance(ctx));
  return out;
}

}  // namespace detail
}  // namespace fdem::preprocess
