// The bytes of a gmsh .msh file (format 2.2 or 4.1, text or binary) as the raw content the mesh
// reader interprets: physical groups, element blocks per entity, nodes. fdem parses .msh itself
// rather than through gmsh, whose parsers crash on malformed files (docs/reliability.md).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace fdem::solver::msh {

struct PhysicalGroup {
  int dim = 0;
  int tag = 0;
  std::string name;           // empty when $PhysicalNames does not name it
  std::vector<int> entities;  // sorted, unique
};

// The elements of one type in one entity, in file order.
struct ElementBlock {
  int dim = 0;
  int entity = 0;
  int type = 0;  // gmsh element type number
  int nodes_per_element = 0;
  std::vector<std::size_t> tags;
  std::vector<std::size_t> nodes;  // nodes_per_element per element
};

struct Content {
  std::vector<PhysicalGroup> groups;  // sorted by (dim, tag); only groups that hold entities
  std::vector<ElementBlock> blocks;   // sorted by (dim, entity, type), none empty
  std::vector<std::size_t> node_tags;
  std::vector<double> node_xyz;  // 3 per node, in node_tags' order
};

// What gmsh calls an element type: its node count, dimension and a name for messages; nullptr for
// a type number fdem does not know.
struct ElementType {
  int nodes;
  int dim;
  const char* name;
};
const ElementType* elementType(int type);

// Parses `bytes`, the content of `file` (named in messages). Throws InputError(file, "cannot read
// the mesh: ...") with the line (text) or byte offset (binary) and what was expected, for anything
// that is not a well-formed .msh 2.2 or 4.1 file. Counts in section headers are never trusted for
// allocations: the arrays grow with what the file actually holds.
Content parse(std::string_view bytes, const std::string& file);

}  // namespace fdem::solver::msh
