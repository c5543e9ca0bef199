// The solver's reader of the mesher's gmsh .msh file: nodes, cells, and the physical groups that
// say which ply, body and fracture zone each cell is in and which nodes carry boundary conditions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace fdem::solver {

// A mesh as structure-of-arrays, indexed 0..n-1 so kernels never see gmsh tags.
struct MeshModel {
  std::string file;   // the .msh it was read from, for messages
  int dimension = 2;  // 2: triangles in the x-y plane (y up); 3: tetrahedra (z up)
  int nodes_per_cell = 3;

  // `dimension` coordinates per node (x, y in 2D; x, y, z in 3D), in m. Nodes are those of the
  // cells only; readMesh numbers them by first use in cell order (alongMortonCurve).
  std::vector<double> x;
  std::vector<std::size_t> node_tags;  // gmsh tag of each node, for messages

  // `nodes_per_cell` node indices per cell, positively oriented: triangles counter-clockwise,
  // tetrahedra with (x1-x0, x2-x0, x3-x0) right-handed. readMesh orders the cells along a Morton
  // curve of their centroids (alongMortonCurve), not by gmsh tag.
  std::vector<std::int32_t> cell_nodes;
  std::vector<std::size_t> cell_tags;       // gmsh element tag of each cell, for messages
  std::vector<std::int32_t> cell_ply;       // index into ply_names; -1 outside the laminate
  std::vector<std::int32_t> cell_body;      // index into body_names; every cell has one
  std::vector<std::uint8_t> cell_fracture;  // 1: in the "fracture_zone" group

  // Ply names without the "ply_" prefix, in physical-group tag order (the mesher's scene order,
  // top ply first).
  std::vector<std::string> ply_names;
  // Body group names: "laminate" first, then the rubber-strip "support_<name>" bodies in
  // physical-group tag order, then "impactor" (the mesher's body numbering).
  std::vector<std::string> body_names;

  // Every lower-dimensional physical group (dimension 0 .. dimension-1) by name: the sorted,
  // unique indices of the nodes of its elements. Unnamed groups appear as "physical_<dim>_<tag>".
  std::map<std::string, std::vector<std::int32_t>> node_sets;

  std::size_t nodeCount() const { return node_tags.size(); }
  std::size_t cellCount() const { return cell_tags.size(); }
  // -1 when absent.
  int plyIndex(std::string_view name) const;
  int bodyIndex(std::string_view name) const;
};

// .msh files above this size are refused before they are read. The mesher's .msh 4.1 text takes
// about 48 bytes per triangle (1.21 MB for the 25288 of examples/laminate_2d_ball.yaml), so the
// default mesh.max_elements, 20 million elements, makes about 1 GB: 4 GiB leaves room.
inline constexpr std::uint64_t kMaxMeshFileBytes = std::uint64_t{4} << 30;

// Reads a gmsh .msh file (format 4.1 or 2.2, text or binary; the mesher writes 4.1 text) with
// fdem's own parser (gmsh's crash on malformed files: docs/reliability.md). Throws InputError
// naming the file when it is missing, unreadable, not a regular file (a FIFO, a device), above
// kMaxMeshFileBytes, not a well-formed .msh 2.2 or 4.1 file (with the line or byte and what was
// expected), has a node with a coordinate that is not finite or a tag defined twice, holds no
// triangles or tetrahedra in physical groups, has other element types in its top-dimensional
// groups, mixes 2D and 3D bodies, has cells in unknown or contradictory groups, or degenerate
// cells. Thread-safe: it holds no global state.
MeshModel readMesh(const std::filesystem::path& msh);

// readMesh on a file's content already in memory; `file` names it in messages.
MeshModel readMeshBytes(std::string_view bytes, const std::string& file);

// The mesh with its cells sorted along a Morton (Z-order) curve of their centroids and, with
// nodes_by_first_use, its nodes numbered by first use in that order (coordinates, tags and node
// sets follow): neighbours in space become neighbours in memory, so the solver's gathers
// (elements read their nodes, nodes their elements, contact couples both) stay in cache; gmsh's
// own numbering puts a cell's nodes thousands apart. readMesh returns its mesh so ordered. Throws
// std::invalid_argument for arrays that do not fit the mesh's dimension.
MeshModel alongMortonCurve(const MeshModel& mesh, bool nodes_by_first_use);

// Renumbers the node ids (0..node_count-1) in cell_nodes by first use, 0, 1, ... in the order they
// appear, and returns each old id's new one; nodes that no cell names go last, in their order.
std::vector<std::int32_t> numberNodesByFirstUse(std::span<std::int32_t> cell_nodes,
                                                std::size_t node_count);

}  // namespace fdem::solver
