// Interpreting a .msh file's content (msh_parser.cpp) as the solver's mesh: the physical groups are
// the contract between the two stages (see preprocess/src/mesher.cpp for the names), so every group
// is either understood or refused with a message, never silently ignored.
#include "fdem/solver/mesh_reader.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "fdem/common/error.hpp"
#include "fdem/common/files.hpp"
#include "msh_parser.hpp"

namespace fdem::solver {
namespace {

constexpr int kTriangle3 = 2;  // gmsh element type numbers
constexpr int kTetrahedron4 = 4;
constexpr const char* kExpectedCells = "3-node triangles (2D) or 4-node tetrahedra (3D)";
constexpr const char* kTopGroups =
    "'ply_<name>', 'laminate', 'fracture_zone', 'impactor' or 'support_<name>'";

std::string describeElementType(int type) {
  const msh::ElementType* kind = msh::elementType(type);
  return kind != nullptr ? kind->name : "elements of gmsh type " + std::to_string(type);
}

// The file's groups with the names messages and node sets use: an unnamed group is
// "physical_<dim>_<tag>".
std::vector<msh::PhysicalGroup> namedGroups(const msh::Content& content) {
  std::vector<msh::PhysicalGroup> groups = content.groups;
  for (msh::PhysicalGroup& g : groups) {
    if (g.name.empty()) g.name = "physical_" + std::to_string(g.dim) + "_" + std::to_string(g.tag);
  }
  return groups;
}

bool startsWith(const std::string& s, std::string_view prefix) {
  return s.size() > prefix.size() && s.compare(0, prefix.size(), prefix) == 0;
}

// Names that only a body (a top-dimensional group) may carry; "support_<name>" may also be a
// simple or clamped support's points, lines or faces, so it is not among them.
bool isBodyOnlyName(const std::string& name) {
  return startsWith(name, "ply_") || name == "laminate" || name == "fracture_zone" ||
         name == "impactor";
}

std::string quotedList(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "'" : ", '") + n + "'";
  return out;
}

// Which ply, body and fracture zone one top-dimensional entity is in, and through which groups.
struct Membership {
  std::set<int> plies;
  std::set<int> bodies;
  bool fracture = false;
  std::vector<std::string> groups;
};

struct RawCell {
  std::size_t tag = 0;
  std::array<std::size_t, 4> nodes{};
  int ply = -1;
  int body = -1;
  std::uint8_t fracture = 0;
};

int toIndex(const std::vector<std::size_t>& sorted_tags, std::size_t tag) {
  auto it = std::lower_bound(sorted_tags.begin(), sorted_tags.end(), tag);
  if (it == sorted_tags.end() || *it != tag) return -1;
  return static_cast<int>(it - sorted_tags.begin());
}

class Reader {
 public:
  Reader(std::string file, msh::Content content)
      : file_(std::move(file)), content_(std::move(content)) {
    for (std::size_t b = 0; b < content_.blocks.size(); ++b) {
      const msh::ElementBlock& block = content_.blocks[b];
      blocks_of_[{block.dim, block.entity}].push_back(b);
    }
  }

  MeshModel read() {
    groups_ = namedGroups(content_);
    findDimension();
    classifyBodies();
    std::vector<RawCell> cells = collectCells();
    MeshModel mesh;
    mesh.file = file_;
    mesh.dimension = dim_;
    mesh.nodes_per_cell = dim_ + 1;
    mesh.ply_names = ply_names_;
    mesh.body_names = body_names_;
    fillNodes(cells, mesh);
    fillCells(cells, mesh);
    fillNodeSets(mesh);
    return alongMortonCurve(mesh, true);
  }

 private:
  [[noreturn]] void fail(const std::string& message) const { throw InputError(file_, message); }

  void findDimension() {
    dim_ = -1;
    for (const msh::PhysicalGroup& g : groups_) {
      if (g.dim <= dim_) continue;
      for (int e : g.entities) {
        if (hasElements(g.dim, e)) {
          dim_ = g.dim;
          break;
        }
      }
    }
    int element_dim = -1;
    for (const msh::ElementBlock& block : content_.blocks)
      element_dim = std::max(element_dim, block.dim);
    if (content_.blocks.empty()) fail("cannot use the mesh: it holds no elements");
    if (groups_.empty())
      fail(
          "cannot use the mesh: it has no physical groups; the solver takes its cells from groups "
          "such as 'laminate' and 'ply_<name>'");
    if (dim_ < 2)
      fail(
          std::string("cannot use the mesh: no physical group holds 2D or 3D elements; expected ") +
          kExpectedCells + " in groups such as 'laminate' and 'ply_<name>'");
    if (element_dim > dim_)
      fail(
          "cannot use the mesh: it mixes 2D and 3D: its physical groups hold 2D cells but it also "
          "has 3D elements outside any group");
    for (const msh::PhysicalGroup& g : groups_) {
      if (g.dim < dim_ && isBodyOnlyName(g.name))
        fail("cannot use the mesh: it mixes 2D and 3D: physical group '" + g.name + "' is " +
             std::to_string(g.dim) + "D while the mesh's cells are " + std::to_string(dim_) +
             "D; bodies and plies must all have the mesh's dimension");
    }
  }

  void classifyBodies() {
    // Plies and bodies first, so that indices follow the mesher's numbering whatever order the
    // groups were created in.
    std::vector<std::string> supports;
    bool laminate = false, impactor = false;
    for (const msh::PhysicalGroup& g : groups_) {
      if (g.dim != dim_) continue;
      if (startsWith(g.name, "ply_")) {
        const std::string ply = g.name.substr(4);
        if (std::find(ply_names_.begin(), ply_names_.end(), ply) == ply_names_.end())
          ply_names_.push_back(ply);
      } else if (g.name == "laminate") {
        laminate = true;
      } else if (g.name == "impactor") {
        impactor = true;
      } else if (startsWith(g.name, "support_")) {
        if (std::find(supports.begin(), supports.end(), g.name) == supports.end())
          supports.push_back(g.name);
      } else if (g.name != "fracture_zone") {
        fail("physical group '" + g.name + "' (" + std::to_string(g.dim) +
             "D) is not one the solver knows; cells must be in " + kTopGroups);
      }
    }
    if (laminate) body_names_.push_back("laminate");
    body_names_.insert(body_names_.end(), supports.begin(), supports.end());
    if (impactor) body_names_.push_back("impactor");

    for (const msh::PhysicalGroup& g : groups_) {
      if (g.dim != dim_) continue;
      const auto body = std::find(body_names_.begin(), body_names_.end(), g.name);
      const auto ply = startsWith(g.name, "ply_")
                           ? std::find(ply_names_.begin(), ply_names_.end(), g.name.substr(4))
                           : ply_names_.end();
      for (int e : g.entities) {
        Membership& m = members_[e];
        m.groups.push_back(g.name);
        if (body != body_names_.end())
          m.bodies.insert(static_cast<int>(body - body_names_.begin()));
        if (ply != ply_names_.end()) m.plies.insert(static_cast<int>(ply - ply_names_.begin()));
        if (g.name == "fracture_zone") m.fracture = true;
      }
    }
    for (const auto& [entity, m] : members_) checkMembership(entity, m);
  }

  void checkMembership(int entity, const Membership& m) const {
    const std::string what = "the cells of entity " + std::to_string(dim_) + ":" +
                             std::to_string(entity) + " (in " + quotedList(m.groups) + ")";
    if (m.bodies.empty())
      fail(what +
           " are in no body; every cell must be in exactly one of 'laminate', 'impactor' "
           "or 'support_<name>'");
    if (m.bodies.size() > 1) {
      std::vector<std::string> names;
      for (int b : m.bodies) names.push_back(body_names_[b]);
      fail(what + " are in several bodies (" + quotedList(names) + "); expected exactly one");
    }
    if (m.plies.size() > 1) {
      std::vector<std::string> names;
      for (int p : m.plies) names.push_back("ply_" + ply_names_[p]);
      fail(what + " are in several plies (" + quotedList(names) + "); expected at most one");
    }
    const std::string& body = body_names_[*m.bodies.begin()];
    if (!m.plies.empty() && body != "laminate")
      fail(what + " are in a ply but in body '" + body + "'; plies belong to 'laminate'");
    if (m.plies.empty() && body == "laminate")
      fail(what + " are in 'laminate' but in no 'ply_<name>' group, so they have no material");
  }

  std::vector<RawCell> collectCells() const {
    const int wanted = dim_ == 2 ? kTriangle3 : kTetrahedron4;
    const std::size_t npc = static_cast<std::size_t>(dim_) + 1;
    std::vector<RawCell> cells;
    for (const auto& [entity, m] : members_) {
      for (const msh::ElementBlock* block : blocksOf(dim_, entity)) {
        if (block->type != wanted)
          fail("physical group '" + m.groups.front() + "' holds " +
               describeElementType(block->type) + "; expected " + kExpectedCells);
      }
      for (const msh::ElementBlock* block : blocksOf(dim_, entity)) {
        for (std::size_t i = 0; i < block->tags.size(); ++i) {
          RawCell c;
          c.tag = block->tags[i];
          for (std::size_t k = 0; k < npc; ++k) c.nodes[k] = block->nodes[npc * i + k];
          c.ply = m.plies.empty() ? -1 : *m.plies.begin();
          c.body = *m.bodies.begin();
          c.fracture = m.fracture ? 1 : 0;
          cells.push_back(c);
        }
      }
    }
    if (cells.empty())
      fail(std::string("cannot use the mesh: its ") + std::to_string(dim_) +
           "D physical groups hold no cells; expected " + kExpectedCells);
    std::sort(cells.begin(), cells.end(),
              [](const RawCell& a, const RawCell& b) { return a.tag < b.tag; });
    // Cells are told apart by tag in messages, the Weibull strengths and the outputs.
    for (std::size_t c = 1; c < cells.size(); ++c) {
      if (cells[c].tag == cells[c - 1].tag)
        fail("cannot use the mesh: cell " + std::to_string(cells[c].tag) +
             " appears twice; expected unique element tags");
    }
    return cells;
  }

  void fillNodes(const std::vector<RawCell>& cells, MeshModel& mesh) {
    const std::size_t npc = static_cast<std::size_t>(dim_) + 1;
    std::vector<std::size_t>& used = mesh.node_tags;
    used.reserve(cells.size() * npc);
    for (const RawCell& c : cells) used.insert(used.end(), c.nodes.begin(), c.nodes.begin() + npc);
    std::sort(used.begin(), used.end());
    used.erase(std::unique(used.begin(), used.end()), used.end());
    if (used.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
      fail("cannot use the mesh: " + std::to_string(used.size()) +
           " nodes exceed the solver's 32-bit node indices");

    const std::vector<std::size_t>& tags = content_.node_tags;
    const std::vector<double>& coords = content_.node_xyz;
    const std::size_t d = static_cast<std::size_t>(dim_);
    mesh.x.assign(used.size() * d, 0.0);
    std::vector<double> z(dim_ == 2 ? used.size() : 0, 0.0);
    std::vector<std::uint8_t> seen(used.size(), 0);
    for (std::size_t i = 0; i < tags.size(); ++i) {
      const int n = toIndex(used, tags[i]);
      if (n < 0) continue;
      // A NaN coordinate would pass every later test (comparisons with NaN are false) and be
      // reported as a cell with no area; name the node instead.
      for (std::size_t k = 0; k < 3; ++k) {
        if (!std::isfinite(coords[3 * i + k])) {
          std::ostringstream os;
          os << "cannot use the mesh: node " << tags[i] << " has the coordinate "
             << "xyz"[k] << " = " << coords[3 * i + k] << "; expected finite coordinates (in m)";
          fail(os.str());
        }
      }
      for (std::size_t k = 0; k < d; ++k) mesh.x[d * n + k] = coords[3 * i + k];
      if (dim_ == 2) z[n] = coords[3 * i + 2];
      seen[n] = 1;
    }
    for (std::size_t n = 0; n < used.size(); ++n) {
      if (!seen[n])
        fail("a cell refers to node " + std::to_string(used[n]) + ", which is not defined");
    }
    if (dim_ == 2) checkPlanar(mesh, z);
  }

  // A 2D mesh drops z, so nodes off the plane would silently change the geometry.
  void checkPlanar(const MeshModel& mesh, const std::vector<double>& z) const {
    double extent = 0.0;
    for (std::size_t k = 0; k < 2; ++k) {
      double lo = INFINITY, hi = -INFINITY;
      for (std::size_t n = 0; n < z.size(); ++n) {
        lo = std::min(lo, mesh.x[2 * n + k]);
        hi = std::max(hi, mesh.x[2 * n + k]);
      }
      extent = std::max(extent, hi - lo);
    }
    const double tol = 1e-9 * extent;
    for (std::size_t n = 0; n < z.size(); ++n) {
      if (std::abs(z[n]) > tol) {
        std::ostringstream os;
        os << "cannot use the mesh: it is 2D but node " << mesh.node_tags[n]
           << " lies at z = " << z[n] << "; 2D meshes must lie in the z = 0 plane";
        fail(os.str());
      }
    }
  }

  void fillCells(const std::vector<RawCell>& cells, MeshModel& mesh) const {
    const std::size_t npc = static_cast<std::size_t>(dim_) + 1;
    mesh.cell_nodes.resize(cells.size() * npc);
    mesh.cell_tags.resize(cells.size());
    mesh.cell_ply.resize(cells.size());
    mesh.cell_body.resize(cells.size());
    mesh.cell_fracture.resize(cells.size());
    for (std::size_t c = 0; c < cells.size(); ++c) {
      std::int32_t* nodes = &mesh.cell_nodes[npc * c];
      for (std::size_t k = 0; k < npc; ++k) nodes[k] = toIndex(mesh.node_tags, cells[c].nodes[k]);
      orient(mesh, nodes, cells[c].tag);
      mesh.cell_tags[c] = cells[c].tag;
      mesh.cell_ply[c] = cells[c].ply;
      mesh.cell_body[c] = cells[c].body;
      mesh.cell_fracture[c] = cells[c].fracture;
    }
  }

  // Kernels compute areas, volumes and shape gradients with signs, so every cell is made
  // positively oriented here once; a cell of no area or volume would divide by zero there.
  void orient(const MeshModel& mesh, std::int32_t* nodes, std::size_t tag) const {
    const std::size_t d = static_cast<std::size_t>(dim_);
    auto at = [&](int k, std::size_t axis) { return mesh.x[d * nodes[k] + axis]; };
    double longest = 0.0;
    for (int a = 0; a <= dim_; ++a) {
      for (int b = a + 1; b <= dim_; ++b) {
        double l2 = 0.0;
        for (std::size_t k = 0; k < d; ++k) l2 += (at(a, k) - at(b, k)) * (at(a, k) - at(b, k));
        longest = std::max(longest, std::sqrt(l2));
      }
    }
    double measure = 0.0, scale = 0.0;
    if (dim_ == 2) {
      measure = (at(1, 0) - at(0, 0)) * (at(2, 1) - at(0, 1)) -
                (at(1, 1) - at(0, 1)) * (at(2, 0) - at(0, 0));
      scale = longest * longest;
    } else {
      double e[3][3];
      for (int r = 0; r < 3; ++r) {
        for (std::size_t k = 0; k < 3; ++k) e[r][k] = at(r + 1, k) - at(0, k);
      }
      measure = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
                e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
                e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
      scale = longest * longest * longest;
    }
    if (!(std::abs(measure) > 1e-12 * scale))
      fail("cannot use the mesh: cell " + std::to_string(tag) + " has no " +
           (dim_ == 2 ? "area" : "volume") + " (its nodes are collinear or coincide)");
    if (measure < 0) std::swap(nodes[dim_ - 1], nodes[dim_]);
  }

  void fillNodeSets(MeshModel& mesh) const {
    for (const msh::PhysicalGroup& g : groups_) {
      if (g.dim >= dim_) continue;
      // The nodes of the group's elements (gmsh's getNodesForPhysicalGroup).
      std::vector<std::size_t> tags;
      for (int e : g.entities) {
        for (const msh::ElementBlock* block : blocksOf(g.dim, e))
          tags.insert(tags.end(), block->nodes.begin(), block->nodes.end());
      }
      std::sort(tags.begin(), tags.end());
      tags.erase(std::unique(tags.begin(), tags.end()), tags.end());
      std::vector<std::int32_t>& set = mesh.node_sets[g.name];
      for (std::size_t t : tags) {
        const int n = toIndex(mesh.node_tags, t);
        if (n < 0)
          fail("physical group '" + g.name + "' has node " + std::to_string(t) +
               ", which belongs to no cell; boundary groups must lie on the bodies' cells");
        set.push_back(n);
      }
      std::sort(set.begin(), set.end());
      set.erase(std::unique(set.begin(), set.end()), set.end());
    }
  }

  std::vector<const msh::ElementBlock*> blocksOf(int dim, int entity) const {
    std::vector<const msh::ElementBlock*> out;
    const auto it = blocks_of_.find({dim, entity});
    if (it != blocks_of_.end()) {
      for (std::size_t b : it->second) out.push_back(&content_.blocks[b]);
    }
    return out;
  }

  bool hasElements(int dim, int entity) const { return blocks_of_.count({dim, entity}) != 0; }

  std::string file_;
  msh::Content content_;
  std::map<std::pair<int, int>, std::vector<std::size_t>> blocks_of_;  // (dim, entity) -> blocks
  std::vector<msh::PhysicalGroup> groups_;
  int dim_ = -1;
  std::vector<std::string> ply_names_;
  std::vector<std::string> body_names_;
  std::map<int, Membership> members_;  // top-dimensional entity tag -> membership
};

}  // namespace

int MeshModel::plyIndex(std::string_view name) const {
  auto it = std::find(ply_names.begin(), ply_names.end(), name);
  return it == ply_names.end() ? -1 : static_cast<int>(it - ply_names.begin());
}

int MeshModel::bodyIndex(std::string_view name) const {
  auto it = std::find(body_names.begin(), body_names.end(), name);
  return it == body_names.end() ? -1 : static_cast<int>(it - body_names.begin());
}

std::vector<std::int32_t> numberNodesByFirstUse(std::span<std::int32_t> cell_nodes,
                                                std::size_t node_count) {
  std::vector<std::int32_t> new_id(node_count, -1);
  std::int32_t next = 0;
  for (std::int32_t& n : cell_nodes) {
    std::int32_t& id = new_id[static_cast<std::size_t>(n)];
    if (id < 0) id = next++;
    n = id;
  }
  for (std::int32_t& id : new_id)
    if (id < 0) id = next++;
  return new_id;
}

MeshModel alongMortonCurve(const MeshModel& mesh, bool nodes_by_first_use) {
  const std::size_t nc = mesh.cellCount();
  const auto dim = static_cast<std::size_t>(mesh.dimension);
  const auto npc = static_cast<std::size_t>(mesh.nodes_per_cell);
  if ((dim != 2 && dim != 3) || mesh.cell_nodes.size() != npc * nc ||
      mesh.x.size() != dim * mesh.nodeCount())
    throw std::invalid_argument("alongMortonCurve: the mesh's arrays do not fit its dimension");
  std::array<double, 3> lo{}, hi{};
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  std::vector<double> centre(dim * nc, 0.0);
  for (std::size_t c = 0; c < nc; ++c) {
    for (std::size_t d = 0; d < dim; ++d) {
      double sum = 0.0;
      for (std::size_t k = 0; k < npc; ++k)
        sum += mesh.x[dim * static_cast<std::size_t>(mesh.cell_nodes[npc * c + k]) + d];
      centre[dim * c + d] = sum / static_cast<double>(npc);
      lo[d] = std::min(lo[d], centre[dim * c + d]);
      hi[d] = std::max(hi[d], centre[dim * c + d]);
    }
  }
  // 21 bits per coordinate, interleaved (x in bit 0, y in bit 1, z in bit 2 of each group).
  constexpr double kLargest = static_cast<double>((1 << 21) - 1);
  double extent = 0.0;
  for (std::size_t d = 0; d < dim; ++d) extent = std::max(extent, hi[d] - lo[d]);
  const double scale = extent > 0.0 ? kLargest / extent : 0.0;
  std::vector<std::pair<std::uint64_t, std::size_t>> key(nc);
  for (std::size_t c = 0; c < nc; ++c) {
    std::uint64_t code = 0;
    for (std::size_t d = 0; d < dim; ++d) {
      // Clamped to [0, kLargest]: one cell (extent 0) made 0 * inf = NaN, and coordinates near
      // the double range an infinite product; converting either to an integer is undefined
      // behaviour (found by fuzzing: tests/fuzz/regressions/msh). NaN compares false: 0.
      double position = (centre[dim * c + d] - lo[d]) * scale;
      position = position >= 0.0 ? std::min(position, kLargest) : 0.0;
      const auto q = static_cast<std::uint64_t>(position);
      for (std::size_t bit = 0; bit < 21; ++bit) code |= ((q >> bit) & 1U) << (dim * bit + d);
    }
    key[c] = {code, c};
  }
  std::sort(key.begin(), key.end());
  MeshModel sorted = mesh;
  for (std::size_t k = 0; k < nc; ++k) {
    const std::size_t c = key[k].second;
    for (std::size_t j = 0; j < npc; ++j)
      sorted.cell_nodes[npc * k + j] = mesh.cell_nodes[npc * c + j];
    sorted.cell_tags[k] = mesh.cell_tags[c];
    sorted.cell_ply[k] = mesh.cell_ply[c];
    sorted.cell_body[k] = mesh.cell_body[c];
    sorted.cell_fracture[k] = mesh.cell_fracture[c];
  }
  if (!nodes_by_first_use) return sorted;
  const std::size_t nn = mesh.nodeCount();
  const std::vector<std::int32_t> new_id = numberNodesByFirstUse(sorted.cell_nodes, nn);
  for (std::size_t n = 0; n < nn; ++n) {
    const auto to = static_cast<std::size_t>(new_id[n]);
    sorted.node_tags[to] = mesh.node_tags[n];
    for (std::size_t d = 0; d < dim; ++d) sorted.x[dim * to + d] = mesh.x[dim * n + d];
  }
  for (auto& [name, set] : sorted.node_sets) {
    for (std::int32_t& n : set) n = new_id[static_cast<std::size_t>(n)];
    std::sort(set.begin(), set.end());
  }
  return sorted;
}

MeshModel readMeshBytes(std::string_view bytes, const std::string& file) {
  return Reader(file, msh::parse(bytes, file)).read();
}

MeshModel readMesh(const std::filesystem::path& msh) {
  // readInputFile refuses a FIFO (it would block) and /dev/zero (it would fill the memory).
  return readMeshBytes(readInputFile(msh, kMaxMeshFileBytes, "the mesh"), msh.string());
}

}  // namespace fdem::solver
