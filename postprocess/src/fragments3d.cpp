// Pieces of a tetrahedral frame and the EN 12150 count (see fragments3d.hpp).
#include "fdem/postprocess/fragments3d.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <stdexcept>
#include <unordered_map>

#include "disjoint_sets.hpp"
#include "level_grid.hpp"

namespace fdem::postprocess {
namespace {

// Reference positions that are one place (a duplicated node's copies, a facet and the crack
// triangle on it) agree to rounding; distinct vertices of a mesh are far further apart than
// this fraction of the mesh's extent.
constexpr double kSamePlaceFraction = 1e-7;

struct GridKey {
  std::int64_t i, j, k;
  bool operator==(const GridKey&) const = default;
};
struct GridKeyHash {
  std::size_t operator()(const GridKey& g) const { return mixCellHash(g.i, g.j, g.k); }
};

// Points binned in cells of the matching tolerance: a query looks in the 27 cells about it.
class PointGrid {
 public:
  explicit PointGrid(double tolerance) : tolerance_(tolerance) {}
  void insert(const Point3& p, std::size_t id) { cells_[keyOf(p)].emplace_back(p, id); }
  template <class F>
  void forNear(const Point3& p, F&& f) const {
    const GridKey c = keyOf(p);
    for (std::int64_t di = -1; di <= 1; ++di)
      for (std::int64_t dj = -1; dj <= 1; ++dj)
        for (std::int64_t dk = -1; dk <= 1; ++dk) {
          const auto it = cells_.find({c.i + di, c.j + dj, c.k + dk});
          if (it == cells_.end()) continue;
          for (const auto& [q, id] : it->second)
            if (std::abs(q[0] - p[0]) <= tolerance_ && std::abs(q[1] - p[1]) <= tolerance_ &&
                std::abs(q[2] - p[2]) <= tolerance_)
              f(id);
        }
  }

 private:
  GridKey keyOf(const Point3& p) const {
    return {static_cast<std::int64_t>(std::floor(p[0] / tolerance_)),
            static_cast<std::int64_t>(std::floor(p[1] / tolerance_)),
            static_cast<std::int64_t>(std::floor(p[2] / tolerance_))};
  }
  double tolerance_;
  std::unordered_map<GridKey, std::vector<std::pair<Point3, std::size_t>>, GridKeyHash> cells_;
};

constexpr std::array<std::array<int, 3>, 4> kTetFaces{{{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}}};

}  // namespace

double tetVolume(const TetMesh& mesh, std::size_t cell) {
  const auto& t = mesh.tets[cell];
  const auto& p = mesh.reference_points;
  const Point3& a = p[static_cast<std::size_t>(t[0])];
  double e[3][3];
  for (int v = 0; v < 3; ++v)
    for (int k = 0; k < 3; ++k)
      e[v][k] = p[static_cast<std::size_t>(t[static_cast<std::size_t>(v + 1)])][k] - a[k];
  const double det = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
                     e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
                     e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
  return std::abs(det) / 6.0;
}

Fragments3d labelPieces3d(const TetMesh& mesh, std::span<const CrackTriangle> broken,
                          const std::vector<bool>& ply_is_brittle, const ImpactAxis3d& axis) {
  const std::size_t cells = mesh.tets.size();
  if (mesh.ply.size() != cells || mesh.density.size() != cells ||
      (!mesh.fragment.empty() && mesh.fragment.size() != cells))
    throw std::invalid_argument("labelPieces3d: per-cell arrays do not match the cells");
  for (const auto& t : mesh.tets)
    for (auto n : t)
      if (n < 0 || static_cast<std::size_t>(n) >= mesh.reference_points.size())
        throw std::invalid_argument("labelPieces3d: a tetrahedron names a missing point");
  double lo[3] = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
                  std::numeric_limits<double>::max()};
  double hi[3] = {std::numeric_limits<double>::lowest(), std::numeric_limits<double>::lowest(),
                  std::numeric_limits<double>::lowest()};
  for (const Point3& p : mesh.reference_points)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[static_cast<std::size_t>(k)]);
      hi[k] = std::max(hi[k], p[static_cast<std::size_t>(k)]);
    }
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-12});
  const double tolerance = kSamePlaceFraction * extent;

  DisjointSets sets(cells);
  // Over shared nodes, within one ply.
  std::unordered_map<std::int64_t, std::size_t> first_of_node;
  const auto plies = static_cast<std::int64_t>(ply_is_brittle.size()) + 1;
  for (std::size_t c = 0; c < cells; ++c) {
    if (mesh.ply[c] < 0) continue;
    for (auto n : mesh.tets[c]) {
      const auto [it, inserted] = first_of_node.try_emplace(n * plies + mesh.ply[c], c);
      if (!inserted) sets.unite(it->second, c);
    }
  }
  // Over coincident faces (opened facets) that no broken crack triangle covers.
  auto faceCentroid = [&](std::size_t c, int f) {
    Point3 centroid{0, 0, 0};
    for (int v : kTetFaces[static_cast<std::size_t>(f)]) {
      const Point3& p = mesh.reference_points[static_cast<std::size_t>(
          mesh.tets[c][static_cast<std::size_t>(v)])];
      for (std::size_t k = 0; k < 3; ++k) centroid[k] += p[k] / 3.0;
    }
    return centroid;
  };
  PointGrid cuts(tolerance);
  for (std::size_t i = 0; i < broken.size(); ++i) {
    Point3 centroid{0, 0, 0};
    for (const Point3& p : broken[i].reference)
      for (std::size_t k = 0; k < 3; ++k) centroid[k] += p[k] / 3.0;
    cuts.insert(centroid, i);
  }
  PointGrid faces(tolerance);
  for (std::size_t c = 0; c < cells; ++c) {
    if (mesh.ply[c] < 0) continue;
    for (int f = 0; f < 4; ++f) {
      const Point3 centroid = faceCentroid(c, f);
      bool cut = false;
      cuts.forNear(centroid, [&](std::size_t) { cut = true; });
      if (cut) continue;
      faces.forNear(centroid, [&](std::size_t other) {
        if (mesh.ply[other] == mesh.ply[c]) sets.unite(other, c);
      });
      faces.insert(centroid, c);
    }
  }

  Fragments3d out;
  std::unordered_map<std::size_t, std::size_t> piece_of_root;
  const double plane_tolerance = 1e-6 * extent;
  for (std::size_t c = 0; c < cells; ++c) {
    const double volume = tetVolume(mesh, c);
    const double mass = mesh.density[c] * volume;
    out.total_mass += mass;
    if (mesh.ply[c] < 0) continue;
    const auto [it, inserted] = piece_of_root.try_emplace(sets.find(c), out.pieces.size());
    if (inserted) {
      Piece3d piece;
      piece.ply = mesh.ply[c];
      piece.fragment = mesh.fragment.empty() ? 0 : mesh.fragment[c];
      const auto p = static_cast<std::size_t>(piece.ply);
      piece.brittle = p < ply_is_brittle.size() && ply_is_brittle[p];
      out.pieces.push_back(std::move(piece));
    }
    Piece3d& piece = out.pieces[it->second];
    ++piece.cells;
    piece.cell_indices.push_back(c);
    Point3 centroid{0, 0, 0};
    Point3 velocity{0, 0, 0};
    for (auto n : mesh.tets[c]) {
      const auto node = static_cast<std::size_t>(n);
      const Point3& r = mesh.reference_points[node];
      for (std::size_t k = 0; k < 3; ++k) {
        centroid[k] += 0.25 * r[k];
        if (!mesh.velocity.empty()) velocity[k] += 0.25 * mesh.velocity[node][k];
      }
      if (axis.symmetry != PaneSymmetry::kNone && std::abs(r[0] - axis.x0) <= plane_tolerance)
        piece.on_mirror_planes |= 1;
      if (axis.symmetry == PaneSymmetry::kQuarter && std::abs(r[1] - axis.y0) <= plane_tolerance)
        piece.on_mirror_planes |= 2;
    }
    for (std::size_t k = 0; k < 3; ++k) {
      piece.centroid[k] += volume * centroid[k];
      piece.velocity[k] += mass * velocity[k];
    }
    piece.volume += volume;
    piece.mass += mass;
    piece.plan_points.push_back({centroid[0], centroid[1]});
  }
  for (Piece3d& piece : out.pieces) {
    for (std::size_t k = 0; k < 3; ++k) {
      if (piece.volume > 0) piece.centroid[k] /= piece.volume;
      if (piece.mass > 0) piece.velocity[k] /= piece.mass;
    }
    piece.equivalent_diameter = std::cbrt(6.0 * piece.volume / std::numbers::pi);
  }
  return out;
}

En12150Count en12150Count(std::span<const Piece3d> pieces, const std::array<double, 4>& pane,
                          const ImpactAxis3d& axis) {
  En12150Count out;
  const double width = pane[1] - pane[0], depth = pane[3] - pane[2];
  // Rounding of the pane's extent must not refuse a pane of exactly 50 mm.
  const double slack = 1e-9;
  out.pane_large_enough = width >= kEn12150Square - slack && depth >= kEn12150Square - slack;
  if (!out.pane_large_enough) return out;
  // The full pane's pieces: each model piece and its mirror images, an image across a plane the
  // piece touches being the piece itself.
  struct Image {
    std::vector<std::array<double, 2>> points;
    double lo[2], hi[2];
  };
  std::vector<Image> images;
  const bool mirror_x = axis.symmetry != PaneSymmetry::kNone;
  const bool mirror_y = axis.symmetry == PaneSymmetry::kQuarter;
  const std::vector<int> signs_x = mirror_x ? std::vector<int>{1, -1} : std::vector<int>{1};
  const std::vector<int> signs_y = mirror_y ? std::vector<int>{1, -1} : std::vector<int>{1};
  for (const Piece3d& piece : pieces) {
    std::map<std::pair<int, int>, Image> of_piece;
    for (int sy : signs_y)
      for (int sx : signs_x) {
        const std::pair<int, int> key{(piece.on_mirror_planes & 1) ? 1 : sx,
                                      (piece.on_mirror_planes & 2) ? 1 : sy};
        Image& image = of_piece[key];
        for (const auto& p : piece.plan_points)
          image.points.push_back(
              {axis.x0 + sx * (p[0] - axis.x0), axis.y0 + sy * (p[1] - axis.y0)});
      }
    for (auto& [key, image] : of_piece) {
      image.lo[0] = image.lo[1] = std::numeric_limits<double>::max();
      image.hi[0] = image.hi[1] = std::numeric_limits<double>::lowest();
      for (const auto& p : image.points)
        for (std::size_t k = 0; k < 2; ++k) {
          image.lo[k] = std::min(image.lo[k], p[k]);
          image.hi[k] = std::max(image.hi[k], p[k]);
        }
      if (!image.points.empty()) images.push_back(std::move(image));
    }
  }
  out.step = std::max(kEn12150Step, (std::max(width, depth) - kEn12150Square) / kEn12150MaxSteps);
  const auto steps = [&](double extent) {
    // The last position is clamped to the far edge, so the squares cover the pane to it.
    return static_cast<std::size_t>(std::ceil((extent - kEn12150Square) / out.step - 1e-9)) + 1;
  };
  const std::size_t nx = steps(width), ny = steps(depth);
  out.coarsest = std::numeric_limits<double>::infinity();
  out.finest = -1;
  for (std::size_t i = 0; i < nx; ++i)
    for (std::size_t j = 0; j < ny; ++j) {
      const double x0 =
          std::min(pane[0] + static_cast<double>(i) * out.step, pane[1] - kEn12150Square);
      const double y0 =
          std::min(pane[2] + static_cast<double>(j) * out.step, pane[3] - kEn12150Square);
      const double x1 = x0 + kEn12150Square, y1 = y0 + kEn12150Square;
      double count = 0;
      for (const Image& image : images) {
        if (image.hi[0] < x0 || image.lo[0] > x1 || image.hi[1] < y0 || image.lo[1] > y1) continue;
        if (image.lo[0] >= x0 && image.hi[0] <= x1 && image.lo[1] >= y0 && image.hi[1] <= y1) {
          count += 1.0;
          continue;
        }
        const bool some = std::any_of(image.points.begin(), image.points.end(), [&](const auto& p) {
          return p[0] >= x0 && p[0] <= x1 && p[1] >= y0 && p[1] <= y1;
        });
        if (some) count += 0.5;
      }
      ++out.positions;
      if (count < out.coarsest) {
        out.coarsest = count;
        out.coarsest_at = {x0, y0};
      }
      if (count > out.finest) {
        out.finest = count;
        out.finest_at = {x0, y0};
      }
    }
  return out;
}

}  // namespace fdem::postprocess
