// A strict parser of gmsh's .msh formats 2.2 and 4.1 (text and binary), as gmsh's reference manual
// defines them: every count, tag and coordinate is checked where it is read, and nothing is
// allocated from a count the file has not backed with data (docs/reliability.md).
#include "msh_parser.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <tuple>
#include <unordered_map>

#include "fdem/common/error.hpp"

namespace fdem::solver::msh {
namespace {

// Indexed by gmsh's element type number (0 and the gaps: unknown).
constexpr ElementType kElementTypes[] = {
    {0, 0, nullptr},
    {2, 1, "2-node lines"},
    {3, 2, "3-node triangles"},
    {4, 2, "quadrilaterals"},
    {4, 3, "4-node tetrahedra"},
    {8, 3, "hexahedra"},
    {6, 3, "prisms"},
    {5, 3, "pyramids"},
    {3, 1, "3-node lines"},
    {6, 2, "6-node triangles"},
    {9, 2, "9-node quadrilaterals"},
    {10, 3, "10-node tetrahedra"},
    {27, 3, "27-node hexahedra"},
    {18, 3, "18-node prisms"},
    {14, 3, "14-node pyramids"},
    {1, 0, "points"},
    {8, 2, "8-node quadrilaterals"},
    {20, 3, "20-node hexahedra"},
    {15, 3, "15-node prisms"},
    {13, 3, "13-node pyramids"},
    {9, 2, "9-node triangles"},
    {10, 2, "10-node triangles"},
    {12, 2, "12-node triangles"},
    {15, 2, "15-node triangles"},
    {15, 2, "15-node incomplete triangles"},
    {21, 2, "21-node triangles"},
    {4, 1, "4-node lines"},
    {5, 1, "5-node lines"},
    {6, 1, "6-node lines"},
    {20, 3, "20-node tetrahedra"},
    {35, 3, "35-node tetrahedra"},
    {56, 3, "56-node tetrahedra"},
};
constexpr ElementType kHexahedron64{64, 3, "64-node hexahedra"};
constexpr ElementType kHexahedron125{125, 3, "125-node hexahedra"};

// Tags in a file are positive; this bound keeps every product and index of them far from overflow.
constexpr std::int64_t kMaxTag = std::int64_t{1} << 53;
constexpr std::int64_t kMaxInt = std::numeric_limits<std::int32_t>::max();

class Parser {
 public:
  Parser(std::string_view bytes, const std::string& file) : bytes_(bytes), file_(file) {}

  Content run() {
    Content content;
    if (bytes_.empty()) return content;  // the reader says "holds no elements"
    if (!bytes_.starts_with("$MeshFormat"))
      throw InputError(file_,
                       "cannot read the mesh: it is not a gmsh .msh file (format 2 or 4: its first "
                       "line must be $MeshFormat)");
    readFormat();
    std::set<std::string, std::less<>> seen;
    for (std::string_view t = token(); !t.empty(); t = token()) {
      if (t.front() != '$' || t.starts_with("$End"))
        fail("expected a section such as $Nodes or $Elements, found '" + echoedValue(t, 40) + "'");
      section_ = std::string(t);
      const std::string_view name = t.substr(1);
      const bool known = name == "Nodes" || name == "Elements" || name == "Entities";
      if (known && !seen.insert(std::string(name)).second)
        fail("the file has a second " + section_ + " section; expected one");
      if (name == "PhysicalNames") {
        readPhysicalNames();
      } else if (name == "Entities" && version_ == 4) {
        endOfLine();
        readEntities();
      } else if (name == "Nodes") {
        endOfLine();
        version_ == 4 ? readNodes4() : readNodes2();
      } else if (name == "Elements") {
        endOfLine();
        version_ == 4 ? readElements4() : readElements2();
      } else {
        skipSection(name);
        section_.clear();
        continue;
      }
      expect("$End" + std::string(name));
      section_.clear();
    }
    return finish(std::move(content));
  }

 private:
  // ---- where we are, and failing there

  [[noreturn]] void fail(const std::string& what) const {
    std::string where =
        binary_section_ ? "byte " + std::to_string(pos_) : "line " + std::to_string(line_);
    if (!section_.empty()) where += " (in " + section_ + ")";
    throw InputError(file_, "cannot read the mesh: " + where + ": " + what);
  }

  static std::string found(std::string_view t) {
    return t.empty() ? "found the end of the file" : "found '" + echoedValue(t, 40) + "'";
  }

  // ---- text

  void skipSpace() {
    while (pos_ < bytes_.size()) {
      const char c = bytes_[pos_];
      if (c == '\n') {
        ++line_;
      } else if (c != ' ' && c != '\t' && c != '\r' && c != '\f' && c != '\v') {
        return;
      }
      ++pos_;
    }
  }

  std::string_view token() {
    skipSpace();
    const std::size_t start = pos_;
    while (pos_ < bytes_.size()) {
      const char c = bytes_[pos_];
      if (c == ' ' || c == '\n' || c == '\t' || c == '\r' || c == '\f' || c == '\v') break;
      ++pos_;
    }
    return bytes_.substr(start, pos_ - start);
  }

  void expect(const std::string& wanted) {
    const std::string_view t = token();
    if (t != wanted) fail("expected " + wanted + ", " + found(t));
  }

  // Binary data starts after the line break that ends the section's name.
  void endOfLine() {
    while (pos_ < bytes_.size() &&
           (bytes_[pos_] == ' ' || bytes_[pos_] == '\t' || bytes_[pos_] == '\r'))
      ++pos_;
    if (pos_ >= bytes_.size() || bytes_[pos_] != '\n')
      fail("expected the end of the line after " + section_);
    ++pos_;
    ++line_;
  }

  std::int64_t integer(const char* what, std::int64_t lo, std::int64_t hi) {
    std::string_view t = token();
    std::string_view digits = t.starts_with('+') ? t.substr(1) : t;
    std::int64_t value = 0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (t.empty() || ec != std::errc() || end != digits.data() + digits.size() || value < lo ||
        value > hi)
      fail(std::string("expected ") + what + " (an integer from " + std::to_string(lo) + " to " +
           std::to_string(hi) + "), " + found(t));
    return value;
  }

  double real(const char* what) {
    const std::string_view t = token();
    const std::string_view digits = t.starts_with('+') ? t.substr(1) : t;
    double value = 0.0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (t.empty() || ec != std::errc() || end != digits.data() + digits.size())
      fail(std::string("expected ") + what + " (a number), " + found(t));
    return value;
  }

  // ---- binary (the writer's byte order, checked in the header)

  template <class T>
  T raw(const char* what) {
    if (bytes_.size() - pos_ < sizeof(T))
      fail(std::string("expected ") + what + " (" + std::to_string(sizeof(T)) +
           " bytes), found the end of the file");
    T value;
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }

  std::int64_t binaryInt(const char* what, std::int64_t lo, std::int64_t hi) {
    const std::size_t at = pos_;
    const std::int64_t value = raw<std::int32_t>(what);
    return checked(what, value, lo, hi, at);
  }

  std::int64_t binarySize(const char* what, std::int64_t lo, std::int64_t hi) {
    const std::size_t at = pos_;
    const std::uint64_t value = raw<std::uint64_t>(what);
    if (value > static_cast<std::uint64_t>(hi)) {
      pos_ = at;
      fail(std::string("expected ") + what + " (an integer from " + std::to_string(lo) + " to " +
           std::to_string(hi) + "), found " + std::to_string(value));
    }
    return checked(what, static_cast<std::int64_t>(value), lo, hi, at);
  }

  std::int64_t checked(const char* what, std::int64_t value, std::int64_t lo, std::int64_t hi,
                       std::size_t at) {
    if (value < lo || value > hi) {
      pos_ = at;
      fail(std::string("expected ") + what + " (an integer from " + std::to_string(lo) + " to " +
           std::to_string(hi) + "), found " + std::to_string(value));
    }
    return value;
  }

  // In the section being read: a count (entities, nodes, elements) as text or binary, and likewise
  // a tag, a small integer and a coordinate.
  std::int64_t count(const char* what) {
    return binary_section_ ? binarySize(what, 0, kMaxTag) : integer(what, 0, kMaxTag);
  }
  std::int64_t size(const char* what, std::int64_t lo, std::int64_t hi) {
    return binary_section_ ? binarySize(what, lo, hi) : integer(what, lo, hi);
  }
  std::int64_t small(const char* what, std::int64_t lo, std::int64_t hi) {
    return binary_section_ ? binaryInt(what, lo, hi) : integer(what, lo, hi);
  }
  double coordinate(const char* what) { return binary_section_ ? raw<double>(what) : real(what); }

  // A capacity to reserve for `n` items of at least `bytes_each` bytes in the file: never more than
  // what is left of it.
  std::size_t affordable(std::int64_t n, std::size_t bytes_each) const {
    return std::min(static_cast<std::size_t>(n), (bytes_.size() - pos_) / bytes_each + 1);
  }

  // ---- $MeshFormat

  void readFormat() {
    section_ = "$MeshFormat";
    expect("$MeshFormat");
    const std::string_view v = token();
    if (v == "4.1") {
      version_ = 4;
    } else if (v == "2" || v == "2.0" || v == "2.1" || v == "2.2") {
      version_ = 2;
    } else if (v == "4" || v == "4.0") {
      fail(
          "format 4.0 is not read; save the mesh as format 4.1 or 2.2 (gmsh: Mesh.MshFileVersion)");
    } else {
      fail("expected the format version 4.1 or 2.2, " + found(v));
    }
    binary_ = integer("the file type (0: text, 1: binary)", 0, 1) == 1;
    integer("the data size (8)", 8, 8);
    if (binary_) {
      endOfLine();
      const auto one = raw<std::int32_t>("the binary file's byte-order mark (the integer 1)");
      if (one == 0x01000000)
        fail("the binary file was written with the other byte order; save it as text");
      if (one != 1)
        fail("expected the byte-order mark 1 of a binary file, found " + std::to_string(one));
    }
    expect("$EndMeshFormat");
    section_.clear();
  }

  void skipSection(std::string_view name) {
    const std::string end = "$End" + std::string(name);
    const std::size_t at = bytes_.find(end, pos_);
    if (at == std::string_view::npos) fail("the section has no " + end);
    line_ += static_cast<std::size_t>(std::count(bytes_.begin() + static_cast<std::ptrdiff_t>(pos_),
                                                 bytes_.begin() + static_cast<std::ptrdiff_t>(at),
                                                 '\n'));
    pos_ = at + end.size();
  }

  // ---- $PhysicalNames (text in every format)

  void readPhysicalNames() {
    const std::int64_t n = integer("the number of physical names", 0, kMaxTag);
    for (std::int64_t i = 0; i < n; ++i) {
      const std::string_view t = token();
      std::int64_t dim = 0;
      const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), dim);
      if (t.empty() || ec != std::errc() || end != t.data() + t.size())
        fail("expected the dimension of physical name " + std::to_string(i + 1) + ", " + found(t));
      if (dim < 0 || dim > 3)
        fail("$PhysicalNames entry " + std::to_string(i + 1) + " has dimension " +
             std::to_string(dim) + "; expected 0 to 3");
      const auto tag = static_cast<int>(integer("a physical tag", 1, kMaxInt));
      while (pos_ < bytes_.size() && (bytes_[pos_] == ' ' || bytes_[pos_] == '\t')) ++pos_;
      if (pos_ >= bytes_.size() || bytes_[pos_] != '"')
        fail("expected the physical name in double quotes after its tag " + std::to_string(tag));
      const std::size_t close = bytes_.find_first_of("\"\n", pos_ + 1);
      if (close == std::string_view::npos || bytes_[close] != '"')
        fail("the physical name of tag " + std::to_string(tag) +
             " has no closing '\"' on its line");
      const std::string_view name = bytes_.substr(pos_ + 1, close - pos_ - 1);
      // Group names go to messages and to JSON outputs (ply names), which must be UTF-8.
      if (firstInvalidUtf8(name) != std::string_view::npos)
        fail("the physical name '" + echoedValue(name, 40) + "' is not UTF-8 text");
      pos_ = close + 1;
      names_[{static_cast<int>(dim), tag}] = std::string(name);
    }
  }

  // ---- format 4.1

  void readEntities() {
    binary_section_ = binary_;
    std::int64_t counts[4];
    for (std::int64_t& c : counts) c = count("the number of entities");
    for (int dim = 0; dim < 4; ++dim) {
      for (std::int64_t i = 0; i < counts[dim]; ++i) {
        const auto tag = static_cast<int>(small("an entity tag", 1, kMaxInt));
        for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) coordinate("a bounding-box coordinate");
        const std::int64_t physicals = size("the number of physical tags", 0, kMaxInt);
        for (std::int64_t p = 0; p < physicals; ++p) {
          const auto physical = static_cast<int>(small("a physical tag", -kMaxInt, kMaxInt));
          groups_[{dim, physical}].insert(tag);
        }
        if (dim == 0) continue;
        const std::int64_t bounding = size("the number of bounding entities", 0, kMaxInt);
        for (std::int64_t b = 0; b < bounding; ++b)
          small("a bounding entity tag", -kMaxInt, kMaxInt);
      }
    }
    binary_section_ = false;
  }

  // A format-4 $Nodes or $Elements header: blocks, items, smallest and largest tag.
  struct BlockHeader {
    std::int64_t blocks = 0;
    std::int64_t total = 0;
  };
  BlockHeader blockHeader(const char* blocks_what, const char* total_what) {
    BlockHeader h;
    h.blocks = count(blocks_what);
    h.total = count(total_what);
    count("the smallest tag");
    count("the largest tag");
    return h;
  }

  // The blocks held what the header said.
  void requireTotal(const BlockHeader& h, std::int64_t read, const std::string& items) const {
    if (read != h.total)
      fail("the section's header says " + std::to_string(h.total) + " " + items +
           ", its blocks hold " + std::to_string(read));
  }

  void readNodes4() {
    binary_section_ = binary_;
    const BlockHeader header = blockHeader("the number of node blocks", "the number of nodes");
    std::int64_t read = 0;
    for (std::int64_t b = 0; b < header.blocks; ++b) {
      const auto dim = static_cast<int>(small("an entity dimension", 0, 3));
      small("an entity tag", -kMaxInt, kMaxInt);
      const bool parametric = small("the parametric flag (0 or 1)", 0, 1) == 1;
      const std::int64_t n = count("the number of nodes in the block");
      const std::size_t first = node_tags_.size();
      node_tags_.reserve(first + affordable(n, 2));
      for (std::int64_t i = 0; i < n; ++i)
        node_tags_.push_back(static_cast<std::size_t>(size("a node tag", 1, kMaxTag)));
      const int values = 3 + (parametric ? dim : 0);
      node_xyz_.reserve(3 * node_tags_.size());
      for (std::int64_t i = 0; i < n; ++i) {
        for (int k = 0; k < values; ++k) {
          const double v = coordinate(k < 3 ? "a node coordinate" : "a parametric coordinate");
          if (k < 3) node_xyz_.push_back(v);
        }
      }
      read += n;
    }
    requireTotal(header, read, "nodes");
    binary_section_ = false;
  }

  void readElements4() {
    binary_section_ = binary_;
    const BlockHeader header =
        blockHeader("the number of element blocks", "the number of elements");
    std::int64_t read = 0;
    for (std::int64_t b = 0; b < header.blocks; ++b) {
      const auto dim = static_cast<int>(small("an entity dimension", 0, 3));
      const auto entity = static_cast<int>(small("an entity tag", -kMaxInt, kMaxInt));
      const int type = knownType(small("an element type", 0, kMaxInt), dim);
      const std::int64_t n = count("the number of elements in the block");
      ElementBlock& block = blockFor(dim, entity, type);
      const auto npe = static_cast<std::size_t>(block.nodes_per_element);
      block.tags.reserve(block.tags.size() + affordable(n, 2 * (npe + 1)));
      block.nodes.reserve(block.nodes.size() + npe * affordable(n, 2 * (npe + 1)));
      for (std::int64_t i = 0; i < n; ++i) {
        block.tags.push_back(static_cast<std::size_t>(size("an element tag", 1, kMaxTag)));
        for (std::size_t k = 0; k < npe; ++k)
          block.nodes.push_back(static_cast<std::size_t>(size("a node tag", 1, kMaxTag)));
      }
      read += n;
    }
    requireTotal(header, read, "elements");
    binary_section_ = false;
  }

  // ---- format 2.2

  void readNodes2() {
    const std::int64_t n = integer("the number of nodes", 0, kMaxTag);
    binary_section_ = binary_;
    if (binary_) endOfLine();
    node_tags_.reserve(affordable(n, 8));
    node_xyz_.reserve(3 * affordable(n, 8));
    for (std::int64_t i = 0; i < n; ++i) {
      node_tags_.push_back(
          static_cast<std::size_t>(small("a node tag", 1, binary_ ? kMaxInt : kMaxTag)));
      for (int k = 0; k < 3; ++k) node_xyz_.push_back(coordinate("a node coordinate"));
    }
    binary_section_ = false;
  }

  void readElements2() {
    const std::int64_t n = integer("the number of elements", 0, kMaxTag);
    binary_section_ = binary_;
    if (binary_) endOfLine();
    std::vector<std::int64_t> tags;
    std::vector<std::size_t> nodes;
    std::int64_t read = 0;
    while (read < n) {
      // Binary: a header (type, element count, tag count) before each run of elements of one type.
      std::int64_t type = 0, run = 1, tag_count = 0;
      if (binary_) {
        type = binaryInt("an element type", 0, kMaxInt);
        run = binaryInt("the number of elements that follow", 1, n - read);
        tag_count = binaryInt("the number of element tags", 0, 64);
      }
      for (std::int64_t i = 0; i < run; ++i) {
        const auto tag =
            static_cast<std::size_t>(small("an element tag", 1, binary_ ? kMaxInt : kMaxTag));
        if (!binary_) {
          type = integer("an element type", 0, kMaxInt);
          tag_count = integer("the number of element tags", 0, 64);
        }
        tags.assign(static_cast<std::size_t>(tag_count), 0);
        for (std::int64_t& t : tags)
          t = small("an element tag (physical, elementary, ...)", -kMaxInt, kMaxInt);
        const ElementType* kind = elementType(static_cast<int>(type));
        if (kind == nullptr) unknownType(type);
        nodes.assign(static_cast<std::size_t>(kind->nodes), 0);
        for (std::size_t& v : nodes)
          v = static_cast<std::size_t>(small("a node tag", 1, binary_ ? kMaxInt : kMaxTag));
        const int physical = tag_count > 0 ? static_cast<int>(tags[0]) : 0;
        const int elementary = tag_count > 1 ? static_cast<int>(tags[1]) : 0;
        addElement2(tag, static_cast<int>(type), kind->dim, physical, elementary, nodes);
      }
      read += run;
    }
    binary_section_ = false;
  }

  // gmsh writes an element of several physical groups once per group (under a new tag each time):
  // a repeat, the same nodes of the same type in the same entity, adds a group membership, not an
  // element. A tag given twice must name the same element.
  void addElement2(std::size_t tag, int type, int dim, int physical, int elementary,
                   const std::vector<std::size_t>& nodes) {
    if (physical != 0) groups_[{dim, physical}].insert(elementary);
    const auto [it, inserted] = element_at_.try_emplace(tag, Location{});
    ElementBlock& block = blockFor(dim, elementary, type);
    if (!inserted) {
      const Location& at = it->second;
      const ElementBlock& first = *at.block;
      const auto npe = static_cast<std::size_t>(first.nodes_per_element);
      const bool same =
          first.type == type && first.entity == elementary && npe == nodes.size() &&
          std::equal(nodes.begin(), nodes.end(),
                     first.nodes.begin() + static_cast<std::ptrdiff_t>(npe * at.index));
      if (!same)
        fail(
            "element " + std::to_string(tag) +
            " appears twice with different types, entities or nodes; expected unique element tags");
      return;
    }
    const std::uint64_t key = hashNodes(nodes);
    auto& copies = copies_[&block];
    const auto [from, to] = copies.equal_range(key);
    const auto npe = static_cast<std::size_t>(block.nodes_per_element);
    for (auto c = from; c != to; ++c) {
      const auto first = block.nodes.begin() + static_cast<std::ptrdiff_t>(npe * c->second);
      if (std::equal(nodes.begin(), nodes.end(), first)) {
        it->second = {&block, c->second};
        return;
      }
    }
    copies.emplace(key, block.tags.size());
    it->second = {&block, block.tags.size()};
    block.tags.push_back(tag);
    block.nodes.insert(block.nodes.end(), nodes.begin(), nodes.end());
  }

  static std::uint64_t hashNodes(const std::vector<std::size_t>& nodes) {
    std::uint64_t h = 1469598103934665603ULL;  // FNV-1a over the tags
    for (const std::size_t n : nodes) h = (h ^ n) * 1099511628211ULL;
    return h;
  }

  // ---- shared

  [[noreturn]] void unknownType(std::int64_t type) const {
    fail("element type " + std::to_string(type) +
         " is not a gmsh element type fdem reads (1 to 31, 92, 93)");
  }

  int knownType(std::int64_t type, int dim) const {
    const ElementType* kind = elementType(static_cast<int>(type));
    if (kind == nullptr) unknownType(type);
    if (kind->dim != dim)
      fail("a block of " + std::string(kind->name) + " (" + std::to_string(kind->dim) +
           "D) is in an entity of dimension " + std::to_string(dim));
    return static_cast<int>(type);
  }

  ElementBlock& blockFor(int dim, int entity, int type) {
    auto [it, inserted] = blocks_.try_emplace({dim, entity, type});
    if (inserted) {
      it->second.dim = dim;
      it->second.entity = entity;
      it->second.type = type;
      it->second.nodes_per_element = elementType(type)->nodes;
    }
    return it->second;
  }

  Content finish(Content content) {
    for (auto& [key, entities] : groups_) {
      PhysicalGroup g;
      g.dim = key.first;
      g.tag = key.second;
      const auto name = names_.find(key);
      if (name != names_.end()) g.name = name->second;
      g.entities.assign(entities.begin(), entities.end());
      content.groups.push_back(std::move(g));
    }
    for (auto& [key, block] : blocks_) {
      if (!block.tags.empty()) content.blocks.push_back(std::move(block));
    }
    std::vector<std::size_t> sorted = node_tags_;
    std::sort(sorted.begin(), sorted.end());
    const auto twice = std::adjacent_find(sorted.begin(), sorted.end());
    if (twice != sorted.end())
      throw InputError(file_, "cannot read the mesh: node " + std::to_string(*twice) +
                                  " is defined twice; expected unique node tags");
    content.node_tags = std::move(node_tags_);
    content.node_xyz = std::move(node_xyz_);
    return content;
  }

  struct Location {
    const ElementBlock* block = nullptr;
    std::size_t index = 0;
  };

  std::string_view bytes_;
  const std::string& file_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
  int version_ = 0;
  bool binary_ = false;
  bool binary_section_ = false;  // the data being read is binary (messages give byte offsets)
  std::string section_;

  std::map<std::pair<int, int>, std::set<int>> groups_;  // (dim, physical tag) -> entities
  std::map<std::pair<int, int>, std::string> names_;
  std::map<std::tuple<int, int, int>, ElementBlock> blocks_;  // (dim, entity, type)
  std::unordered_map<std::size_t, Location> element_at_;      // format 2: tag -> where it is
  // Format 2: per block, the hash of each element's nodes -> its index, to find repeats.
  std::map<const ElementBlock*, std::unordered_multimap<std::uint64_t, std::size_t>> copies_;
  std::vector<std::size_t> node_tags_;
  std::vector<double> node_xyz_;
};

}  // namespace

const ElementType* elementType(int type) {
  if (type == 92) return &kHexahedron64;
  if (type == 93) return &kHexahedron125;
  constexpr int known = static_cast<int>(std::size(kElementTypes));
  if (type <= 0 || type >= known) return nullptr;
  return &kElementTypes[type];
}

Content parse(std::string_view bytes, const std::string& file) {
  return Parser(bytes, file).run();
}

}  // namespace fdem::solver::msh
