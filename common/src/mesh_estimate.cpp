// The element count of a scene's mesh from its size field (mesh_estimate.hpp). The fields below
// are the mesher's (preprocess/src/mesher.cpp, "size fields"): when those change, these must too,
// and tests/unit/test_run_cost.cpp compares the two on the examples' meshes.
#include "fdem/common/mesh_estimate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>

namespace fdem {

namespace {

using Point = std::array<double, 3>;
// The size at a point (+inf outside the body) and which field sets it (an index the caller
// gives meaning to).
struct Size {
  double h = 0.0;
  int source = 0;
};
using SizeField = std::function<Size(const Point&)>;

// A regular triangle of side h has area (sqrt 3 / 4) h^2, a regular tetrahedron volume
// (sqrt 2 / 12) h^3: the mesher's elements of size h fill the body at about that density.
constexpr double kTriangleArea = 0.4330127;
constexpr double kTetrahedronVolume = 0.1178511;
constexpr int kDeepest = 24;
constexpr long kCellBudget = 20'000;
// gmsh's 2D Frontal-Delaunay makes about 12 % more triangles than that ideal density: the
// estimate over the mesh was 0.84, 0.95 and 0.84 on laminate_2d_ball, hertz_cylinder_2d and
// tests/data/small_2d.yaml without it (tests/unit/test_run_cost.cpp).
constexpr double kTrianglesPerIdeal = 1.12;
// In 3D gmsh makes fewer than the ideal density, and fewer in the impactor than in the laminate:
// meshed over ideal (the ideal with the grading below), the laminate's 0.608 on hertz_sphere_3d
// (9 751 tetrahedra), 0.595 on laminate_3d_plate (180 944), 0.600 on laminate_3d_ball (134 080)
// and 0.653 on circular_pane_3d (115 504), the impactor's 0.574, 0.571, 0.582 and 0.573 on the
// same meshes (12 525, 9 372, 7 528 and 7 422; the bodies of their mesh_report.json, gmsh 4.8):
// each constant is its four's mean (test_run_cost.cpp prints the parts). One constant, 0.69 from
// laminate_3d_plate alone when it meshed 172 482 tetrahedra, put the impactors 17 to 21 % high.
constexpr double kTetrahedraPerIdeal = 0.614;
constexpr double kImpactorTetrahedraPerIdeal = 0.575;
// How fast gmsh's 3D Delaunay grows the tetrahedra away from a face meshed finer than the volume
// behind it (a glass ply's face on the interlayer): the mesher asks for no grading there (each
// ply's size is a Box field, preprocess/src/mesher.cpp), so this is gmsh's own, measured on the
// glass tetrahedra 16 to 24 mm from the impact axis (past the impact zone's transition): their
// mean edge grows with the distance from the interlayer by 0.48 mm per mm on laminate_3d_plate
// and laminate_3d_ball, 0.39 on circular_pane_3d, at 1.27 to 1.33 times the asked size: 0.36 to
// 0.38 and 0.29 to 0.31 of the asked size per unit distance, 0.35 their mean.
constexpr double kInterfaceGrowth = 0.35;

// gmsh's Threshold field: SizeMin within DistMin, SizeMax beyond DistMax, linear between.
double threshold(double d, double size_min, double size_max, double dist_min, double dist_max) {
  if (d <= dist_min) return size_min;
  if (d >= dist_max) return size_max;
  return size_min + (size_max - size_min) * (d - dist_min) / (dist_max - dist_min);
}

struct Box {
  Point lo{}, hi{};
};

// The integral of 1 / (element measure) over a box, refined where the size varies by more than
// a tenth across a cell or the body's boundary crosses it, down to half an element; added to
// `by_source` at the source of the cell's centre.
void integrate(const SizeField& size, const Box& box, int dim, int depth,
               std::vector<double>& by_source, long& budget) {
  const double unit = dim == 2 ? kTriangleArea : kTetrahedronVolume;
  Point centre{};
  double measure = 1.0, extent = 0.0;
  for (int d = 0; d < dim; ++d) {
    centre[d] = 0.5 * (box.lo[d] + box.hi[d]);
    measure *= box.hi[d] - box.lo[d];
    extent = std::max(extent, box.hi[d] - box.lo[d]);
  }
  double smallest = std::numeric_limits<double>::infinity(), largest = 0.0, density = 0.0;
  int inside = 0, samples = 0, source = 0;
  const int corners = 1 << dim;
  for (int c = -1; c < corners; ++c) {
    Point p = centre;
    if (c >= 0)
      for (int d = 0; d < dim; ++d) p[d] = (c >> d) & 1 ? box.hi[d] : box.lo[d];
    const Size at = size(p);
    const double h = at.h;
    if (c < 0) source = at.source;
    ++samples;
    if (!std::isfinite(h)) continue;
    ++inside;
    smallest = std::min(smallest, h);
    largest = std::max(largest, h);
    density += 1.0 / (unit * std::pow(h, dim));
  }
  if (inside == 0 && depth > 0) return;
  const bool mixed = inside > 0 && inside < samples;
  const bool even = inside > 0 && largest <= 1.1 * smallest;
  const bool element_scale = inside > 0 && extent <= 0.5 * smallest;
  // Out of budget (a hostile scene: a nanometre zone in a 100 m plate), cells stop refining: the
  // count stays the right magnitude for a refusal, and the estimate ends in bounded time.
  if (depth >= kDeepest || element_scale || (even && !mixed) || --budget < 0) {
    if (inside > 0) {
      if (static_cast<std::size_t>(source) >= by_source.size()) by_source.resize(source + 1, 0.0);
      by_source[static_cast<std::size_t>(source)] += measure * density / samples;
    }
    return;
  }
  for (int c = 0; c < corners; ++c) {
    Box child;
    for (int d = 0; d < dim; ++d) {
      const bool upper = (c >> d) & 1;
      child.lo[d] = upper ? centre[d] : box.lo[d];
      child.hi[d] = upper ? box.hi[d] : centre[d];
    }
    integrate(size, child, dim, depth + 1, by_source, budget);
  }
}

// Splits a box into cells no larger than `cell` along each axis (`up`'s no larger than
// `cell_up`), so that no feature smaller than a cell (a zone around a point, a thin ply) falls
// between the samples of the first level; adds to `by_source`.
void integrateInCells(const SizeField& size, const Box& box, int dim, double cell, int up,
                      double cell_up, std::vector<double>& by_source, long& budget) {
  std::array<int, 3> n{1, 1, 1};
  const double most = dim == 2 ? 256.0 : 96.0;
  for (int d = 0; d < dim; ++d) {
    // Clamped as a double: a span of 1e130 m made the cell count overflow int before the clamp
    // (undefined behaviour, found by fuzzing: tests/fuzz/regressions/scene); NaN gives 1.
    const double cells = std::ceil((box.hi[d] - box.lo[d]) / (d == up ? cell_up : cell));
    n[d] = cells >= 1.0 ? static_cast<int>(std::min(cells, most)) : 1;
  }
  for (int i = 0; i < n[0]; ++i)
    for (int j = 0; j < n[1]; ++j)
      for (int k = 0; k < n[2]; ++k) {
        const std::array<int, 3> at{i, j, k};
        Box b;
        for (int d = 0; d < dim; ++d) {
          const double step = (box.hi[d] - box.lo[d]) / n[d];
          b.lo[d] = box.lo[d] + at[d] * step;
          b.hi[d] = b.lo[d] + step;
        }
        integrate(size, b, dim, 1, by_source, budget);
      }
}

std::vector<double> integrateInCells(const SizeField& size, const Box& box, int dim, double cell) {
  std::vector<double> by_source;
  long budget = kCellBudget;
  integrateInCells(size, box, dim, cell, 0, cell, by_source, budget);
  return by_source;
}

}  // namespace

ImpactorSizes impactorSizes(const Scene& scene) {
  const double fine =
      scene.mesh.impact_zone ? scene.mesh.impact_zone->element_size : scene.mesh.element_size;
  ImpactorSizes s;
  s.body = scene.impactor.element_size.value_or(
      std::min(scene.mesh.element_size, std::max(fine, scene.impactor.radius / 8.0)));
  s.tip = std::min(fine, s.body);
  return s;
}

ElementCountEstimate estimateMeshedElements(const Scene& scene) {
  const Geometry& g = scene.geometry;
  const bool three = g.dimension == SpatialDimension::Three;
  const int dim = three ? 3 : 2;
  const int up = three ? 2 : 1;
  // The mesher asks gmsh for 0.7 x the sizes in 3D (its tetrahedra come out larger than asked).
  const double scale = three ? 0.7 : 1.0;
  const double global = scale * scene.mesh.element_size;
  const double calibration = three ? kTetrahedraPerIdeal : kTrianglesPerIdeal;
  const double height = g.totalThickness();
  const double x0 = scene.impactor.impact_point[0], y0 = scene.impactor.impact_point[1];
  Box plate;
  plate.lo[0] = g.symmetry == Symmetry::None ? -0.5 * g.span : 0.0;
  plate.hi[0] = 0.5 * g.span;
  if (three) {
    plate.lo[1] = g.symmetry == Symmetry::Quarter ? 0.0 : -0.5 * g.width;
    plate.hi[1] = 0.5 * g.width;
  }
  const ImpactZone* zone = scene.mesh.impact_zone ? &*scene.mesh.impact_zone : nullptr;
  // The smallest feature the first cells must resolve.
  double feature = g.span;
  if (zone) feature = std::min(feature, 0.5 * zone->radius);

  // Each ply's size (the mesher's Box field: its thickness over its elements through it).
  std::vector<double> ply_sizes;
  for (const Ply& p : g.plies) {
    const int n = p.min_elements > 0 ? p.min_elements : scene.mesh.min_elements_through_ply;
    ply_sizes.push_back(scale * std::min(scene.mesh.element_size, 0.9 * p.thickness / n));
  }
  // The sources: the global size, the impact zone, then each ply's size, which also sets the
  // size of a coarser neighbour next to their shared face.
  enum : int { kGlobal, kZone, kPly };
  ElementCountEstimate out;
  out.at_ply_size.assign(g.plies.size(), 0.0);
  for (std::size_t i = 0; i < g.plies.size(); ++i) {
    // In 3D, the neighbours finer than this ply: their size grows into it from the shared face.
    struct Finer {
      double bottom = 0.0, top = 0.0, size = 0.0;
      int source = 0;
    };
    std::vector<Finer> finer;
    for (const std::size_t j : {i - 1, i + 1})  // i - 1 wraps past the end for the first ply
      if (three && j < g.plies.size() && ply_sizes[j] < ply_sizes[i])
        finer.push_back({g.plyBottom(j), g.plyTop(j), ply_sizes[j], kPly + static_cast<int>(j)});
    const SizeField size = [&](const Point& q) {
      // A circular pane fills the disc of its diameter within its bounding square.
      if (g.circular() && std::hypot(q[0], q[1]) > 0.5 * g.diameter)
        return Size{std::numeric_limits<double>::infinity(), kGlobal};
      Size at{global, kGlobal};
      if (ply_sizes[i] < at.h) at = {ply_sizes[i], kPly + static_cast<int>(i)};
      for (const Finer& f : finer) {
        // The distance from the neighbour: from the face it shares with this ply.
        const double d = std::max(f.bottom - q[up], q[up] - f.top);
        const double h = f.size + kInterfaceGrowth * std::max(d, 0.0);
        if (h < at.h) at = {h, f.source};
      }
      if (zone) {
        double d = 0.0;
        if (zone->around_point) {
          d = three ? std::hypot(q[0] - x0, q[1] - y0, q[2] - height)
                    : std::hypot(q[0] - x0, q[1] - height);
        } else {
          d = three ? std::hypot(q[0] - x0, q[1] - y0) : std::abs(q[0] - x0);
        }
        const double h = threshold(d, scale * zone->element_size, global, zone->radius,
                                   zone->radius + zone->transition);
        if (h < at.h) at = {h, kZone};
      }
      return at;
    };
    // The ply in layers across its thickness, each thin enough for the grading from a finer
    // neighbour to vary by a tenth across it: the cells then need no refining for it (cubes
    // refined down to the grading's scale ran out of the budget and put laminate_3d_plate's glass
    // 8 % high), and the layers share one budget.
    const double bottom = g.plyBottom(i), top = g.plyTop(i);
    std::vector<double> cuts{bottom, top};
    for (const Finer& f : finer) {
      const bool below = f.top <= bottom + 0.5 * g.plies[i].thickness;
      // 24 layers grow the size 9.8 times; past a larger ratio (a hostile scene: a nanometre
      // interlayer) the rest of the ply is one layer, refined within the budget.
      double d = 0.0, h = f.size;
      for (int layer = 0; layer < 24 && h < ply_sizes[i] && d < g.plies[i].thickness; ++layer) {
        d += 0.1 * h / kInterfaceGrowth;
        h = f.size + kInterfaceGrowth * d;
        cuts.push_back(below ? bottom + d : top - d);
      }
    }
    std::sort(cuts.begin(), cuts.end());
    const double cell = std::min(feature, g.plies[i].thickness);
    std::vector<double> parts;
    long budget = kCellBudget;
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
      const double lo = std::max(cuts[k], bottom), hi = std::min(cuts[k + 1], top);
      if (!(hi > lo)) continue;
      Box b = plate;
      b.lo[up] = lo;
      b.hi[up] = hi;
      integrateInCells(size, b, dim, cell, up, std::min(cell, hi - lo), parts, budget);
    }
    parts.resize(kPly + g.plies.size(), 0.0);
    double ply = 0.0;
    for (double& part : parts) {
      part *= calibration;
      ply += part;
    }
    out.at_global_size += parts[kGlobal];
    out.in_impact_zone += parts[kZone];
    for (std::size_t j = 0; j < g.plies.size(); ++j) out.at_ply_size[j] += parts[kPly + j];
    out.in_ply.push_back(ply);
    out.laminate += ply;
  }
  if (scene.impactor.present) {
    const double r = scene.impactor.radius;
    const ImpactorSizes sizes = impactorSizes(scene);
    const double body = scale * sizes.body;
    const double tip = scale * sizes.tip;
    const double near = std::min(0.25 * r, zone ? zone->radius : r);
    Point centre{x0, three ? y0 : height + scene.impactor.gap + r,
                 three ? height + scene.impactor.gap + r : 0.0};
    Point contact = centre;
    contact[up] = height;
    const SizeField size = [&](const Point& q) {
      double d2 = 0.0;
      for (int d = 0; d < dim; ++d) d2 += (q[d] - centre[d]) * (q[d] - centre[d]);
      constexpr Size outside{std::numeric_limits<double>::infinity(), 0};
      if (d2 > r * r) return outside;
      for (int d = 0; d < dim - 1; ++d)
        if (q[d] < plate.lo[d]) return outside;
      double c2 = 0.0;
      for (int d = 0; d < dim; ++d) c2 += (q[d] - contact[d]) * (q[d] - contact[d]);
      return Size{std::min(global, threshold(std::sqrt(c2), tip, body, near, r)), 0};
    };
    Box b;
    for (int d = 0; d < dim; ++d) {
      b.lo[d] = centre[d] - r;
      b.hi[d] = centre[d] + r;
    }
    const double impactor_calibration = three ? kImpactorTetrahedraPerIdeal : kTrianglesPerIdeal;
    for (double part : integrateInCells(size, b, dim, 0.25 * near))
      out.impactor += part * impactor_calibration;
  }
  return out;
}

}  // namespace fdem
