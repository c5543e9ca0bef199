// Fragments of a 3D (tetrahedral) frame: the glass pieces of each ply with their volume and
// volume-equivalent diameter, and the EN 12150 count: the fragments in a 50 × 50 mm square of
// the pane seen from above.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "fdem/postprocess/crack_network3d.hpp"

namespace fdem::postprocess {

// A tetrahedral frame as the analyses need it (reference positions: points − displacement).
struct TetMesh {
  std::vector<Point3> reference_points;  // m
  std::vector<Point3> points;            // m, current
  std::vector<Point3> velocity;          // m/s, per point; may be empty
  std::vector<std::array<std::int64_t, 4>> tets;
  std::vector<int> ply;         // per cell, −1 outside the laminate
  std::vector<int> body;        // per cell
  std::vector<int> fragment;    // per cell; all 0 when the frame has none
  std::vector<double> density;  // per cell, kg/m³
};

// |det| / 6 of the tetrahedron's reference edges.
double tetVolume(const TetMesh& mesh, std::size_t cell);

// One piece of a ply: cells of one ply connected over a shared node (a crack that has not cut
// through still holds them at its tip, where the solver does not duplicate the nodes) or over a
// face at the same place in the reference configuration that no broken crack triangle covers (an
// opened facet whose joint still holds).
struct Piece3d {
  int ply = 0;
  int fragment = 0;  // the solver's fragment id of its first cell
  std::size_t cells = 0;
  double volume = 0;               // m³, reference
  double mass = 0;                 // kg
  double equivalent_diameter = 0;  // m, (6V/π)^(1/3): the sphere of the same volume
  Point3 centroid{};               // m, reference, volume-weighted
  Point3 velocity{};               // m/s, mass-weighted mean of its cells' node velocities
  bool brittle = false;
  // The cells' reference centroids projected on the plan (x, y), for the EN 12150 count.
  std::vector<std::array<double, 2>> plan_points;
  std::vector<std::size_t> cell_indices;
  // Touches the mirror plane x = x0 (bit 0) or y = y0 (bit 1) of a symmetric model (a cell vertex
  // on it): the piece and its mirror image there are one piece of the full pane.
  int on_mirror_planes = 0;
};

struct Fragments3d {
  std::vector<Piece3d> pieces;  // by ply, then first cell
  double total_mass = 0;        // kg, of every cell (the laminate, strips and impactor)
};
// broken: crack triangles with broken ≥ 1 (reference positions). ply_is_brittle per ply.
Fragments3d labelPieces3d(const TetMesh& mesh, std::span<const CrackTriangle> broken,
                          const std::vector<bool>& ply_is_brittle, const ImpactAxis3d& axis);

// The EN 12150-1 fragment count over the full pane (a symmetric model's pieces mirrored in): a
// 50 × 50 mm square (axis-aligned) placed anywhere in the pane on a grid (below); a piece
// counts 1 when all its cell centroids lie in the square, ½ when some do (the standard's rule
// for fragments crossing the mask's edge). The standard counts in the region of coarsest
// fracture: `coarsest` is the smallest count over the positions, `finest` the largest. The
// standard's exclusions (a border strip and a zone about the impact point) are not applied: a
// modelled pane is usually smaller than the specimen they are made for.
inline constexpr double kEn12150Square = 0.05;  // m
// The square's placement grid: kEn12150Step, coarsened on a large pane to at most
// kEn12150MaxSteps steps a side (the count's cost is positions × pieces).
inline constexpr double kEn12150Step = 0.0025;  // m
inline constexpr int kEn12150MaxSteps = 200;
struct En12150Count {
  bool pane_large_enough = false;  // the full pane is at least 50 × 50 mm
  double coarsest = 0, finest = 0;
  std::array<double, 2> coarsest_at{}, finest_at{};  // m, the squares' lower-left corners
  double step = 0;                                   // m, the placement grid used
  std::size_t positions = 0;
};
// pane: x_min, x_max, y_min, y_max of the full pane.
En12150Count en12150Count(std::span<const Piece3d> pieces, const std::array<double, 4>& pane,
                          const ImpactAxis3d& axis);

}  // namespace fdem::postprocess
