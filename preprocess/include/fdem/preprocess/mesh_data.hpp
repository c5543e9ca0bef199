// A mesh as the checks, the report and the preview see it: plain arrays of nodes and cells with
// their ply, body and fracture-zone tags. Filled from gmsh by the mesher, or by hand in tests.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace fdem::preprocess {

enum class BodyKind { Laminate, Impactor, Support };

struct BodyInfo {
  std::string name;  // physical group name, e.g. "laminate", "impactor", "support_left"
  BodyKind kind = BodyKind::Laminate;
  std::string material;  // the impactor's or support's; empty for the laminate (per ply)
};

struct PlyInfo {
  std::string name;
  std::string material;
  double bottom = 0.0;  // m, height of the ply's lower face (the up axis is y in 2D, z in 3D)
  double top = 0.0;     // m
};

// The surface (2D: line) between ply `upper` and ply `upper + 1`.
struct InterfaceInfo {
  std::string name;  // "interface_<upper>_<lower>"
  int upper = 0;
  int lower = 1;
  double height = 0.0;  // m
};

// Element count of one physical group, for the report.
struct GroupInfo {
  int dimension = 0;
  std::size_t elements = 0;  // cells of that dimension in the group (points for dimension 0)
};

struct MeshData {
  int dimension = 2;  // 2: triangles in the x-y plane (y up); 3: tetrahedra (z up)
  std::vector<std::array<double, 3>> nodes;  // m; z = 0 in 2D
  std::vector<std::size_t> node_tags;        // gmsh tags, for messages (may be empty)
  // Cells: triangles use the first three entries, counter-clockwise when positively oriented;
  // tetrahedra all four, positive when (x1-x0, x2-x0, x3-x0) is right-handed.
  std::vector<std::array<std::size_t, 4>> cells;
  std::vector<std::size_t> cell_tags;       // gmsh element tags (may be empty)
  std::vector<int> cell_body;               // index into bodies
  std::vector<int> cell_ply;                // index into plies, -1 outside the laminate
  std::vector<std::uint8_t> cell_fracture;  // 1: inside a fracture zone
  std::vector<BodyInfo> bodies;
  std::vector<PlyInfo> plies;
  std::vector<InterfaceInfo> interfaces;
  std::map<std::string, GroupInfo> groups;

  std::size_t cellCount() const { return cells.size(); }
  int nodesPerCell() const { return dimension == 2 ? 3 : 4; }
  int upAxis() const { return dimension == 2 ? 1 : 2; }
};

}  // namespace fdem::preprocess
