// The solver's .msh reader: meshes written here with the gmsh API (as the mesher writes them, and
// in gmsh's other encodings) come back with the right cells, plies, bodies, fracture flags and node
// sets, positively oriented; bad files (missing, garbage, malformed, not regular, too large,
// non-finite coordinates, quadrilaterals, mixed 2D/3D, unknown groups) are refused by name.
#include <gmsh.h>
#include <gtest/gtest.h>
#include <omp.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "fdem/common/error.hpp"
#include "fdem/solver/mesh_reader.hpp"

namespace fdem::solver {
namespace {

namespace fs = std::filesystem;
namespace occ = gmsh::model::occ;

constexpr double kEps = 1e-6;  // OpenCASCADE pads bounding boxes by 1e-7

// A gmsh session for writing test meshes; gives back the OpenMP thread count gmsh resets.
class GmshScope {
 public:
  GmshScope() : threads_(omp_get_max_threads()) {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("Mesh.MaxNumThreads1D", 1);
    gmsh::option::setNumber("Mesh.MaxNumThreads2D", 1);
    gmsh::option::setNumber("Mesh.MaxNumThreads3D", 1);
    gmsh::option::setNumber("Mesh.Algorithm3D", 1);
    gmsh::option::setNumber("Mesh.RandomSeed", 1);
  }
  ~GmshScope() {
    gmsh::finalize();
    omp_set_num_threads(threads_);
  }
  GmshScope(const GmshScope&) = delete;
  GmshScope& operator=(const GmshScope&) = delete;

 private:
  int threads_;
};

void group(int dim, const std::vector<int>& tags, const std::string& name) {
  const int tag = gmsh::model::addPhysicalGroup(dim, tags);
  gmsh::model::setPhysicalName(dim, tag, name);
}

std::vector<int> entitiesIn(int dim, double x0, double y0, double z0, double x1, double y1,
                            double z1) {
  gmsh::vectorpair found;
  gmsh::model::getEntitiesInBoundingBox(x0 - kEps, y0 - kEps, z0 - kEps, x1 + kEps, y1 + kEps,
                                        z1 + kEps, found, dim);
  std::vector<int> tags;
  for (const auto& [d, t] : found) tags.push_back(t);
  return tags;
}

std::size_t elementCount(int type, int entity) {
  std::vector<std::size_t> tags, nodes;
  gmsh::model::mesh::getElementsByType(type, tags, nodes, entity);
  return tags.size();
}

// The .msh formats readMesh takes (the mesher writes the default).
struct MshFormat {
  double version = 4.1;
  bool binary = false;
};

void writeMsh(const fs::path& path, MshFormat format = {}) {
  gmsh::option::setNumber("Mesh.MshFileVersion", format.version);
  gmsh::option::setNumber("Mesh.Binary", format.binary ? 1 : 0);
  gmsh::option::setNumber("Mesh.SaveAll", 0);
  gmsh::write(path.string());
}

// What the writer knows about the 2D test mesh, to compare with what is read back.
struct TwoPlies {
  std::size_t cells_a = 0, cells_b = 0, cells_impactor = 0;
  std::size_t interface_nodes = 0;
};

// Ply a over ply b (each 1 x 0.1, y up), fragmented so their interface is conforming, and a disc
// impactor above; ply a is the fracture zone.
TwoPlies writeTwoPlies(const fs::path& path, bool recombine = false, MshFormat format = {}) {
  GmshScope scope;
  gmsh::model::add("two_plies");
  const int a0 = occ::addRectangle(0.0, 0.1, 0.0, 1.0, 0.1);
  const int b0 = occ::addRectangle(0.0, 0.0, 0.0, 1.0, 0.1);
  gmsh::vectorpair out;
  std::vector<gmsh::vectorpair> children;
  occ::fragment({{2, a0}}, {{2, b0}}, out, children);
  const int a = children[0].front().second, b = children[1].front().second;
  const int disc = occ::addDisk(0.5, 0.3, 0.0, 0.05, 0.05);
  occ::synchronize();

  group(2, {a}, "ply_a");
  group(2, {b}, "ply_b");
  group(2, {a, b}, "laminate");
  group(2, {a}, "fracture_zone");
  group(2, {disc}, "impactor");
  group(1, entitiesIn(1, 0.0, 0.1, 0.0, 1.0, 0.1, 0.0), "interface_a_b");
  group(1, entitiesIn(1, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0), "bottom_face");
  group(0, entitiesIn(0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), "corner");

  gmsh::option::setNumber("Mesh.MeshSizeMax", 0.05);
  if (recombine) gmsh::option::setNumber("Mesh.RecombineAll", 1);
  gmsh::model::mesh::generate(2);
  writeMsh(path, format);

  TwoPlies t;
  t.cells_a = elementCount(2, a);
  t.cells_b = elementCount(2, b);
  t.cells_impactor = elementCount(2, disc);
  std::vector<std::size_t> tags;
  std::vector<double> coords;
  gmsh::vectorpair groups;
  gmsh::model::getPhysicalGroups(groups, 1);
  for (const auto& [d, tag] : groups) {
    std::string name;
    gmsh::model::getPhysicalName(d, tag, name);
    if (name == "interface_a_b") gmsh::model::mesh::getNodesForPhysicalGroup(d, tag, tags, coords);
  }
  t.interface_nodes = tags.size();
  return t;
}

// A 1 x 1 x 0.1 box of one ply, meshed with tetrahedra; `extra` adds groups before meshing.
void writeBox(const fs::path& path, const std::function<void(int)>& extra = {},
              MshFormat format = {}) {
  GmshScope scope;
  gmsh::model::add("box");
  const int box = occ::addBox(0.0, 0.0, 0.0, 1.0, 1.0, 0.1);
  occ::synchronize();
  group(3, {box}, "ply_glass");
  group(3, {box}, "laminate");
  group(2, entitiesIn(2, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0), "bottom_face");
  group(1, entitiesIn(1, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0), "support_edge");
  group(0, entitiesIn(0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.1), "impact_point");
  if (extra) extra(box);
  gmsh::option::setNumber("Mesh.MeshSizeMax", 0.25);
  gmsh::model::mesh::generate(3);
  writeMsh(path, format);
}

double signedMeasure(const MeshModel& m, std::size_t c) {
  const int d = m.dimension;
  auto x = [&](int k, int axis) { return m.x[d * m.cell_nodes[m.nodes_per_cell * c + k] + axis]; };
  if (d == 2) {
    return 0.5 *
           ((x(1, 0) - x(0, 0)) * (x(2, 1) - x(0, 1)) - (x(1, 1) - x(0, 1)) * (x(2, 0) - x(0, 0)));
  }
  double e[3][3];
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) e[r][k] = x(r + 1, k) - x(0, k);
  }
  return (e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
          e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
          e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0])) /
         6.0;
}

// The InputError message readMesh throws for `path`; fails the test when it throws nothing.
std::string readError(const fs::path& path) {
  try {
    readMesh(path);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "readMesh(" << path << ") did not throw an InputError";
  return {};
}

void writeText(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

class MeshReader : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("fdem_test_mesh_reader_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// Cells along a Morton curve: on a grid numbered row by row with its cells shuffled, a cell's
// nodes end up close in the numbering, node sets follow their nodes, and nothing is lost.
TEST(MeshOrder, AlongMortonCurveKeepsTheMeshAndBringsNeighboursTogether) {
  MeshModel m;
  m.dimension = 2;
  m.nodes_per_cell = 3;
  const int cols = 64, rows = 64;
  for (int j = 0; j <= rows; ++j)
    for (int i = 0; i <= cols; ++i) {
      m.x.push_back(i * 1e-3);
      m.x.push_back(j * 1e-3);
      m.node_tags.push_back(static_cast<std::size_t>(1000 + j * (cols + 1) + i));
    }
  std::vector<std::array<std::int32_t, 3>> cells;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i) {
      const std::int32_t a = j * (cols + 1) + i, b = a + 1, c = a + cols + 1, d = c + 1;
      cells.push_back({a, b, d});
      cells.push_back({a, d, c});
    }
  std::mt19937 rng(3);
  std::shuffle(cells.begin(), cells.end(), rng);
  for (std::size_t c = 0; c < cells.size(); ++c) {
    m.cell_nodes.insert(m.cell_nodes.end(), cells[c].begin(), cells[c].end());
    m.cell_tags.push_back(c + 1);
    m.cell_ply.push_back(static_cast<std::int32_t>(c % 2));
    m.cell_body.push_back(0);
    m.cell_fracture.push_back(static_cast<std::uint8_t>(c % 3 == 0));
  }
  m.node_sets["left"] = {};
  for (int j = 0; j <= rows; ++j) m.node_sets["left"].push_back(j * (cols + 1));
  // Locality: the median spread of a cell's node numbers, and the mean distance between the
  // centroids of consecutive cells (in cell sizes).
  auto medianSpread = [](const MeshModel& mesh) {
    std::vector<std::int32_t> spread;
    for (std::size_t c = 0; c < mesh.cellCount(); ++c) {
      const auto [lo, hi] = std::minmax(
          {mesh.cell_nodes[3 * c], mesh.cell_nodes[3 * c + 1], mesh.cell_nodes[3 * c + 2]});
      spread.push_back(hi - lo);
    }
    std::nth_element(spread.begin(), spread.begin() + spread.size() / 2, spread.end());
    return spread[spread.size() / 2];
  };
  auto meanStep = [](const MeshModel& mesh) {
    double sum = 0.0, last[2] = {0.0, 0.0};
    for (std::size_t c = 0; c < mesh.cellCount(); ++c) {
      double centre[2] = {0.0, 0.0};
      for (std::size_t k = 0; k < 3; ++k)
        for (std::size_t d = 0; d < 2; ++d)
          centre[d] += mesh.x[2 * static_cast<std::size_t>(mesh.cell_nodes[3 * c + k]) + d] / 3.0;
      if (c > 0) sum += std::hypot(centre[0] - last[0], centre[1] - last[1]) / 1e-3;
      last[0] = centre[0];
      last[1] = centre[1];
    }
    return sum / static_cast<double>(mesh.cellCount() - 1);
  };
  const MeshModel sorted = alongMortonCurve(m, true);
  ASSERT_EQ(sorted.cellCount(), m.cellCount());
  ASSERT_EQ(sorted.nodeCount(), m.nodeCount());
  // The same cells (by tag): the same corners (by node tag and place), the same ply and flags.
  std::map<std::size_t, std::size_t> cell_of_tag;
  for (std::size_t c = 0; c < m.cellCount(); ++c) cell_of_tag[m.cell_tags[c]] = c;
  for (std::size_t c = 0; c < sorted.cellCount(); ++c) {
    const std::size_t o = cell_of_tag.at(sorted.cell_tags[c]);
    EXPECT_EQ(sorted.cell_ply[c], m.cell_ply[o]);
    EXPECT_EQ(sorted.cell_fracture[c], m.cell_fracture[o]);
    for (std::size_t k = 0; k < 3; ++k) {
      const auto nn = static_cast<std::size_t>(sorted.cell_nodes[3 * c + k]);
      const auto no = static_cast<std::size_t>(m.cell_nodes[3 * o + k]);
      EXPECT_EQ(sorted.node_tags[nn], m.node_tags[no]);
      EXPECT_EQ(sorted.x[2 * nn], m.x[2 * no]);
      EXPECT_EQ(sorted.x[2 * nn + 1], m.x[2 * no + 1]);
    }
  }
  const auto& left = sorted.node_sets.at("left");
  EXPECT_TRUE(std::is_sorted(left.begin(), left.end()));
  ASSERT_EQ(left.size(), static_cast<std::size_t>(rows + 1));
  for (std::int32_t n : left) EXPECT_EQ(sorted.x[2 * static_cast<std::size_t>(n)], 0.0);
  // Row by row a cell's nodes lie a row apart (65 or 66); shuffled, consecutive cells lie across
  // the grid. Along the curve both are a few.
  const std::int32_t spread_before = medianSpread(m), spread_after = medianSpread(sorted);
  const double step_before = meanStep(m), step_after = meanStep(sorted);
  std::printf("median node spread in a cell %d -> %d, mean step between cells %.2f -> %.2f cells\n",
              spread_before, spread_after, step_before, step_after);
  EXPECT_LE(spread_after, 16);
  EXPECT_GE(spread_before, 65);
  EXPECT_LT(step_after, 1.5);
  EXPECT_GT(step_before, 10.0);
  MeshModel short_x = m;
  short_x.x.pop_back();
  EXPECT_THROW(alongMortonCurve(short_x, true), std::invalid_argument);
}

TEST_F(MeshReader, TwoPliesAndImpactorIn2D) {
  const fs::path msh = dir_ / "two_plies.msh";
  const TwoPlies expected = writeTwoPlies(msh);
  const MeshModel m = readMesh(msh);

  EXPECT_EQ(m.file, msh.string());
  EXPECT_EQ(m.dimension, 2);
  EXPECT_EQ(m.nodes_per_cell, 3);
  EXPECT_EQ(m.ply_names, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(m.body_names, (std::vector<std::string>{"laminate", "impactor"}));
  EXPECT_EQ(m.plyIndex("b"), 1);
  EXPECT_EQ(m.plyIndex("c"), -1);
  EXPECT_EQ(m.bodyIndex("impactor"), 1);
  const std::size_t n = m.nodeCount(), cells = m.cellCount();
  ASSERT_EQ(cells, expected.cells_a + expected.cells_b + expected.cells_impactor);
  ASSERT_EQ(m.x.size(), 2 * n);
  ASSERT_EQ(m.cell_nodes.size(), 3 * cells);
  ASSERT_EQ(m.cell_ply.size(), cells);
  ASSERT_EQ(m.cell_body.size(), cells);
  ASSERT_EQ(m.cell_fracture.size(), cells);
  // Every gmsh tag once; the nodes numbered by first use in cell order (alongMortonCurve).
  std::vector<std::size_t> node_tags = m.node_tags, cell_tags = m.cell_tags;
  std::sort(node_tags.begin(), node_tags.end());
  std::sort(cell_tags.begin(), cell_tags.end());
  EXPECT_EQ(std::adjacent_find(node_tags.begin(), node_tags.end()), node_tags.end());
  EXPECT_EQ(std::adjacent_find(cell_tags.begin(), cell_tags.end()), cell_tags.end());
  std::int32_t next_new = 0;
  for (std::int32_t node : m.cell_nodes) {
    EXPECT_LE(node, next_new);
    if (node == next_new) ++next_new;
  }
  EXPECT_EQ(static_cast<std::size_t>(next_new), n);

  std::size_t in_a = 0, in_b = 0, in_impactor = 0;
  double area_a = 0, area_b = 0, area_impactor = 0;
  std::vector<int> used(n, 0);
  for (std::size_t c = 0; c < cells; ++c) {
    const double area = signedMeasure(m, c);
    EXPECT_GT(area, 0.0) << "cell " << m.cell_tags[c] << " is not counter-clockwise";
    for (int k = 0; k < 3; ++k) {
      const std::int32_t node = m.cell_nodes[3 * c + k];
      ASSERT_GE(node, 0);
      ASSERT_LT(static_cast<std::size_t>(node), n);
      used[node] = 1;
    }
    if (m.cell_ply[c] == 0) {
      ++in_a;
      area_a += area;
      EXPECT_EQ(m.cell_body[c], 0);
      EXPECT_EQ(m.cell_fracture[c], 1);
    } else if (m.cell_ply[c] == 1) {
      ++in_b;
      area_b += area;
      EXPECT_EQ(m.cell_body[c], 0);
      EXPECT_EQ(m.cell_fracture[c], 0);
    } else {
      ++in_impactor;
      area_impactor += area;
      EXPECT_EQ(m.cell_ply[c], -1);
      EXPECT_EQ(m.cell_body[c], 1);
      EXPECT_EQ(m.cell_fracture[c], 0);
    }
  }
  EXPECT_EQ(in_a, expected.cells_a);
  EXPECT_EQ(in_b, expected.cells_b);
  EXPECT_EQ(in_impactor, expected.cells_impactor);
  EXPECT_NEAR(area_a, 0.1, 1e-12);
  EXPECT_NEAR(area_b, 0.1, 1e-12);
  // The disc is a coarse inscribed polygon: less than the circle, more than a hexagon.
  EXPECT_LT(area_impactor, std::numbers::pi * 0.05 * 0.05);
  EXPECT_GT(area_impactor, 1.5 * std::sqrt(3.0) * 0.05 * 0.05);
  EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0) << "every node belongs to a cell";

  // Node sets: every lower-dimensional group, sorted and unique, on its geometry.
  ASSERT_EQ(m.node_sets.size(), 3u);
  const auto& interface = m.node_sets.at("interface_a_b");
  EXPECT_EQ(interface.size(), expected.interface_nodes);
  EXPECT_TRUE(std::adjacent_find(interface.begin(), interface.end(), std::greater_equal<>()) ==
              interface.end());
  double xmin = 1, xmax = 0;
  for (std::int32_t node : interface) {
    EXPECT_NEAR(m.x[2 * node + 1], 0.1, 1e-12);
    xmin = std::min(xmin, m.x[2 * node]);
    xmax = std::max(xmax, m.x[2 * node]);
  }
  EXPECT_NEAR(xmin, 0.0, 1e-12);
  EXPECT_NEAR(xmax, 1.0, 1e-12);
  // The interface is shared: each of its nodes is a node of both plies.
  std::vector<int> touches(n, 0);
  for (std::size_t c = 0; c < cells; ++c) {
    if (m.cell_ply[c] < 0) continue;
    for (int k = 0; k < 3; ++k) touches[m.cell_nodes[3 * c + k]] |= 1 << m.cell_ply[c];
  }
  for (std::int32_t node : interface) EXPECT_EQ(touches[node], 3);
  for (std::int32_t node : m.node_sets.at("bottom_face"))
    EXPECT_NEAR(m.x[2 * node + 1], 0.0, 1e-12);
  EXPECT_GE(m.node_sets.at("bottom_face").size(), 21u);
  const auto& corner = m.node_sets.at("corner");
  ASSERT_EQ(corner.size(), 1u);
  EXPECT_NEAR(m.x[2 * corner[0]], 0.0, 1e-12);
  EXPECT_NEAR(m.x[2 * corner[0] + 1], 0.0, 1e-12);
}

TEST_F(MeshReader, BoxOfTetrahedraIn3D) {
  const fs::path msh = dir_ / "box.msh";
  writeBox(msh);
  const MeshModel m = readMesh(msh);
  EXPECT_EQ(m.dimension, 3);
  EXPECT_EQ(m.nodes_per_cell, 4);
  EXPECT_EQ(m.ply_names, (std::vector<std::string>{"glass"}));
  EXPECT_EQ(m.body_names, (std::vector<std::string>{"laminate"}));
  ASSERT_GT(m.cellCount(), 0u);
  ASSERT_EQ(m.x.size(), 3 * m.nodeCount());
  ASSERT_EQ(m.cell_nodes.size(), 4 * m.cellCount());
  double volume = 0;
  for (std::size_t c = 0; c < m.cellCount(); ++c) {
    const double v = signedMeasure(m, c);
    EXPECT_GT(v, 0.0) << "cell " << m.cell_tags[c] << " is not right-handed";
    volume += v;
    EXPECT_EQ(m.cell_ply[c], 0);
    EXPECT_EQ(m.cell_body[c], 0);
    EXPECT_EQ(m.cell_fracture[c], 0);
  }
  EXPECT_NEAR(volume, 0.1, 1e-12);
  ASSERT_EQ(m.node_sets.size(), 3u);
  const auto& bottom = m.node_sets.at("bottom_face");
  EXPECT_GE(bottom.size(), 25u);
  for (std::int32_t node : bottom) EXPECT_NEAR(m.x[3 * node + 2], 0.0, 1e-12);
  for (std::int32_t node : m.node_sets.at("support_edge")) {
    EXPECT_NEAR(m.x[3 * node + 1], 0.0, 1e-12);
    EXPECT_NEAR(m.x[3 * node + 2], 0.0, 1e-12);
  }
  const auto& point = m.node_sets.at("impact_point");
  ASSERT_EQ(point.size(), 1u);
  EXPECT_NEAR(m.x[3 * point[0] + 2], 0.1, 1e-12);
}

// A hand-written file (any producer of .msh 4.1 will do): sparse node tags are compacted in tag
// order, and an unnamed boundary group gets a generated name.
TEST_F(MeshReader, HandWrittenFileCompactsNodesAndOrientsCells) {
  const fs::path msh = dir_ / "hand.msh";
  writeText(msh, R"($MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
2
2 1 "ply_top"
2 2 "laminate"
$EndPhysicalNames
$Entities
0 1 1 0
1 0 0 0 1 0 0 1 7 0
1 0 0 0 1 1 0 2 1 2 0
$EndEntities
$Nodes
2 4 10 40
1 1 0 2
10
20
0 0 0
1 0 0
2 1 0 2
40
30
0 1 0
1 1 0
$EndNodes
$Elements
2 3 1 3
1 1 1 1
1 10 20
2 1 2 2
2 10 20 30
3 10 30 40
$EndElements
)");
  const MeshModel m = readMesh(msh);
  EXPECT_EQ(m.node_tags, (std::vector<std::size_t>{10, 20, 30, 40}));
  EXPECT_EQ(m.x, (std::vector<double>{0, 0, 1, 0, 1, 1, 0, 1}));
  ASSERT_EQ(m.cellCount(), 2u);
  EXPECT_EQ(m.cell_tags, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ((std::vector<std::int32_t>(m.cell_nodes.begin(), m.cell_nodes.begin() + 3)),
            (std::vector<std::int32_t>{0, 1, 2}));
  EXPECT_GT(signedMeasure(m, 0), 0.0);
  EXPECT_GT(signedMeasure(m, 1), 0.0);
  ASSERT_EQ(m.node_sets.count("physical_1_7"), 1u);
  EXPECT_EQ(m.node_sets.at("physical_1_7"), (std::vector<std::int32_t>{0, 1}));
}

TEST_F(MeshReader, ClockwiseTriangleIsReoriented) {
  const fs::path msh = dir_ / "clockwise.msh";
  writeText(msh, R"($MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
2
2 1 "ply_top"
2 2 "laminate"
$EndPhysicalNames
$Entities
0 0 1 0
1 0 0 0 1 1 0 2 1 2 0
$EndEntities
$Nodes
1 3 1 3
2 1 0 3
1
2
3
0 0 0
1 0 0
0 1 0
$EndNodes
$Elements
1 1 1 1
2 1 2 1
1 1 3 2
$EndElements
)");
  const MeshModel m = readMesh(msh);
  ASSERT_EQ(m.cellCount(), 1u);
  EXPECT_GT(signedMeasure(m, 0), 0.0);
  EXPECT_EQ(m.cell_nodes[0], 0);  // the first node stays, the other two swap
}

// gmsh's .msh 2.2 writer numbers the cells anew, so `same_cell_tags` only holds across 4.1 files;
// its text formats write 16 significant digits, so coordinates agree to `tolerance` (m) between
// text and binary and exactly between files of one kind.
void expectSameMesh(const MeshModel& a, const MeshModel& b, bool same_cell_tags, double tolerance) {
  EXPECT_EQ(a.dimension, b.dimension);
  ASSERT_EQ(a.x.size(), b.x.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < a.x.size(); ++i) worst = std::max(worst, std::abs(a.x[i] - b.x[i]));
  EXPECT_LE(worst, tolerance);
  EXPECT_EQ(a.node_tags, b.node_tags);
  EXPECT_EQ(a.cell_nodes, b.cell_nodes);
  if (same_cell_tags) {
    EXPECT_EQ(a.cell_tags, b.cell_tags);
  }
  EXPECT_EQ(a.cell_tags.size(), b.cell_tags.size());
  EXPECT_EQ(a.cell_ply, b.cell_ply);
  EXPECT_EQ(a.cell_body, b.cell_body);
  EXPECT_EQ(a.cell_fracture, b.cell_fracture);
  EXPECT_EQ(a.ply_names, b.ply_names);
  EXPECT_EQ(a.body_names, b.body_names);
  EXPECT_EQ(a.node_sets, b.node_sets);
}

// gmsh's four encodings of one model read to the same mesh: .msh 4.1 and 2.2, text and binary. In
// 2.2 gmsh writes a cell once per physical group it is in (ply, laminate, fracture zone: three
// times), each time under a new tag; those repeats are memberships, not cells.
TEST_F(MeshReader, EveryMshEncodingReadsTheSameMesh) {
  for (const bool three_d : {false, true}) {
    SCOPED_TRACE(three_d ? "box" : "two plies");
    const auto read = [&](const std::string& name, MshFormat format) {
      const fs::path p = dir_ / (name + ".msh");
      if (three_d) {
        writeBox(p, {}, format);
      } else {
        writeTwoPlies(p, false, format);
      }
      return readMesh(p);
    };
    const MeshModel text41 = read("text41", {4.1, false});
    const MeshModel binary41 = read("binary41", {4.1, true});
    ASSERT_GT(text41.cellCount(), 50u);
    expectSameMesh(binary41, text41, true, 1e-15);
    expectSameMesh(read("text22", {2.2, false}), text41, false, 0.0);
    expectSameMesh(read("binary22", {2.2, true}), binary41, false, 0.0);
  }
}

// Malformed files are refused where they go wrong: line (text) or byte (binary), section, what
// was expected; counts in headers drive no allocation.
TEST_F(MeshReader, MalformedFilesNameWhereAndWhat) {
  const std::string head = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
  const std::string entities =
      "$Entities\n0 0 1 0\n1 0 0 0 1 1 0 2 1 2 0\n$EndEntities\n"
      "$PhysicalNames\n2\n2 1 \"ply_top\"\n2 2 \"laminate\"\n$EndPhysicalNames\n";
  const std::string nodes = "$Nodes\n1 3 1 3\n2 1 0 3\n1\n2\n3\n0 0 0\n1 0 0\n0 1 0\n$EndNodes\n";
  const std::string elements = "$Elements\n1 1 1 1\n2 1 2 1\n7 1 2 3\n$EndElements\n";
  const auto error = [&](const std::string& text) {
    writeText(dir_ / "bad.msh", text);
    return readError(dir_ / "bad.msh");
  };
  writeText(dir_ / "good.msh", head + entities + nodes + elements);
  EXPECT_EQ(readMesh(dir_ / "good.msh").cellCount(), 1u);

  std::string e = error("$MeshFormat\n4.0 0 8\n$EndMeshFormat\n");
  EXPECT_NE(e.find("line 2 (in $MeshFormat): format 4.0 is not read"), std::string::npos) << e;
  e = error("$MeshFormat\n3 0 8\n$EndMeshFormat\n");
  EXPECT_NE(e.find("expected the format version 4.1 or 2.2, found '3'"), std::string::npos) << e;
  e = error(head + entities + "$Nodes\n1 3 1 3\n2 1 0 3\n1\n2\nx\n");
  EXPECT_NE(e.find("line 18 (in $Nodes): expected a node tag (an integer from 1 to"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("found 'x'"), std::string::npos) << e;
  e = error(head + entities + "$Nodes\n1 3 1 3\n2 1 0 3\n1\n2\n3\n0 0 0\n");
  EXPECT_NE(e.find("expected a node coordinate (a number), found the end of the file"),
            std::string::npos)
      << e;
  // A header that promises a billion nodes and a block that holds three.
  e = error(head + entities +
            "$Nodes\n1 1000000000 1 3\n2 1 0 3\n1\n2\n3\n0 0 0\n1 0 0\n0 1 "
            "0\n$EndNodes\n");
  EXPECT_NE(e.find("the section's header says 1000000000 nodes, its blocks hold 3"),
            std::string::npos)
      << e;
  e = error(head + entities + "$Nodes\n1 1000000000000 1 3\n2 1 0 1000000000000\n1\n");
  EXPECT_NE(e.find("expected a node tag"), std::string::npos) << e;
  e = error(head + entities + nodes + "$Elements\n1 1 1 1\n2 1 77 1\n7 1 2 3\n$EndElements\n");
  EXPECT_NE(e.find("element type 77 is not a gmsh element type fdem reads"), std::string::npos)
      << e;
  e = error(head + entities + nodes + "$Elements\n1 1 1 1\n3 1 2 1\n7 1 2 3\n$EndElements\n");
  EXPECT_NE(e.find("a block of 3-node triangles (2D) is in an entity of dimension 3"),
            std::string::npos)
      << e;
  e = error(head + entities + nodes + nodes + elements);
  EXPECT_NE(e.find("the file has a second $Nodes section"), std::string::npos) << e;
  e = error(head + entities +
            "$Nodes\n1 3 1 3\n2 1 0 3\n1\n2\n1\n0 0 0\n1 0 0\n0 1 0\n$EndNodes\n" + elements);
  EXPECT_NE(e.find("node 1 is defined twice"), std::string::npos) << e;
  e = error(head + entities + nodes + "$Elements\n1 1 1 1\n2 1 2 1\n7 1 2 3\n$EndNodes\n");
  EXPECT_NE(e.find("expected $EndElements, found '$EndNodes'"), std::string::npos) << e;
  e = error(head + "$Comments\nno end\n");
  EXPECT_NE(e.find("the section has no $EndComments"), std::string::npos) << e;
  // Unknown sections are skipped, as gmsh does.
  writeText(dir_ / "comments.msh",
            head + "$Comments\n$Nodes in a comment\n$EndComments\n" + entities + nodes + elements);
  EXPECT_EQ(readMesh(dir_ / "comments.msh").cellCount(), 1u);
  e = error(head + "$PhysicalNames\n1\n2 1 \"ply_\xe9\"\n$EndPhysicalNames\n");
  EXPECT_NE(e.find("is not UTF-8 text"), std::string::npos) << e;
  e = error(head + "$PhysicalNames\n1\n2 1 \"ply_top\n\"\n$EndPhysicalNames\n");
  EXPECT_NE(e.find("has no closing '\"' on its line"), std::string::npos) << e;

  // Format 2.2: an element repeated with other nodes is not a second membership.
  const std::string head22 = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n";
  const std::string nodes22 = "$Nodes\n3\n1 0 0 0\n2 1 0 0\n3 0 1 0\n$EndNodes\n";
  const std::string names22 =
      "$PhysicalNames\n2\n2 1 \"ply_top\"\n2 2 \"laminate\"\n$EndPhysicalNames\n";
  writeText(dir_ / "v22.msh", head22 + names22 + nodes22 +
                                  "$Elements\n2\n7 2 2 1 5 1 2 3\n7 2 2 2 5 1 2 3\n$EndElements\n");
  EXPECT_EQ(readMesh(dir_ / "v22.msh").cellCount(), 1u);
  e = error(head22 + names22 + nodes22 +
            "$Elements\n2\n7 2 2 1 5 1 2 3\n7 2 2 2 5 1 3 2\n$EndElements\n");
  EXPECT_NE(e.find("element 7 appears twice with different types, entities or nodes"),
            std::string::npos)
      << e;

  // Binary: a truncated block is named by its byte offset.
  writeTwoPlies(dir_ / "binary.msh", false, {4.1, true});
  std::string bytes;
  {
    std::ifstream in(dir_ / "binary.msh", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::size_t cut = bytes.find("$Elements") + 100;
  e = error(bytes.substr(0, cut));
  EXPECT_NE(e.find("cannot read the mesh: byte "), std::string::npos) << e;
  EXPECT_NE(e.find("(in $Elements): expected"), std::string::npos) << e;
  EXPECT_NE(e.find("found the end of the file"), std::string::npos) << e;
  std::string swapped = bytes;
  const std::size_t mark = swapped.find("4.1 1 8\n") + 8;
  std::swap(swapped[mark], swapped[mark + 3]);
  e = error(swapped);
  EXPECT_NE(e.find("written with the other byte order"), std::string::npos) << e;
}

TEST_F(MeshReader, MissingFile) {
  const fs::path msh = dir_ / "nowhere.msh";
  const std::string e = readError(msh);
  EXPECT_NE(e.find(msh.string()), std::string::npos) << e;
  EXPECT_NE(e.find("cannot read the mesh: no such file"), std::string::npos) << e;
  EXPECT_NE(readError(dir_).find("is a directory"), std::string::npos);
}

TEST_F(MeshReader, GarbageAndEmptyFiles) {
  writeText(dir_ / "garbage.msh", "this is not\na mesh at all\n");
  std::string e = readError(dir_ / "garbage.msh");
  EXPECT_NE(e.find((dir_ / "garbage.msh").string() + ": cannot read the mesh"), std::string::npos)
      << e;
  writeText(dir_ / "truncated.msh",
            "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 3 1 3\n2 1 0 3\n1\n");
  e = readError(dir_ / "truncated.msh");
  EXPECT_NE(e.find("cannot read the mesh"), std::string::npos) << e;
  writeText(dir_ / "empty.msh", "");
  e = readError(dir_ / "empty.msh");
  EXPECT_NE(e.find("holds no elements"), std::string::npos) << e;
}

// gmsh runs any file that does not start as a mesh as a .geo script, whose `System` runs a shell
// command: readMesh must refuse it before gmsh sees it (found by fuzzing).
TEST_F(MeshReader, ScriptsAreNotRun) {
  const fs::path ran = dir_ / "script_ran";
  writeText(dir_ / "script.msh", "System \"touch " + ran.string() + "\";\n");
  const std::string e = readError(dir_ / "script.msh");
  EXPECT_NE(e.find("not a gmsh .msh file"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(ran));
}

// gmsh 4.8 writes out of bounds for a physical name whose dimension is not 0..3 (found by
// fuzzing): refused before gmsh reads it, naming the entry; a valid section still reads.
TEST_F(MeshReader, PhysicalNameDimensionsAreChecked) {
  const std::string head = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n2\n";
  for (const char* bad : {"12 7 \"a\"", "-1 7 \"a\"", "4 7 \"a\""}) {
    writeText(dir_ / "names.msh", head + "2 1 \"ply_glass\"\n" + bad + "\n$EndPhysicalNames\n");
    const std::string e = readError(dir_ / "names.msh");
    EXPECT_NE(e.find("$PhysicalNames entry 2 has dimension"), std::string::npos) << e;
  }
  writeText(dir_ / "names.msh", head + "2 1 \"ply_glass\"\n3 4 \"laminate\"\n$EndPhysicalNames\n");
  EXPECT_NE(readError(dir_ / "names.msh").find("holds no elements"), std::string::npos);
}

TEST_F(MeshReader, QuadrilateralsAreRefused) {
  const fs::path msh = dir_ / "quads.msh";
  writeTwoPlies(msh, true);
  const std::string e = readError(msh);
  EXPECT_NE(e.find(msh.string()), std::string::npos) << e;
  EXPECT_NE(e.find("quadrilaterals; expected 3-node triangles (2D) or 4-node tetrahedra (3D)"),
            std::string::npos)
      << e;
}

TEST_F(MeshReader, MixedDimensionsAreRefused) {
  const fs::path msh = dir_ / "mixed.msh";
  writeBox(msh, [](int) { group(2, entitiesIn(2, 0.0, 0.0, 0.1, 1.0, 1.0, 0.1), "impactor"); });
  const std::string e = readError(msh);
  EXPECT_NE(e.find("mixes 2D and 3D"), std::string::npos) << e;
  EXPECT_NE(e.find("'impactor' is 2D"), std::string::npos) << e;
}

TEST_F(MeshReader, UnknownAndContradictoryGroupsAreRefused) {
  const fs::path unknown = dir_ / "unknown.msh";
  writeBox(unknown, [](int box) { group(3, {box}, "glass_pane"); });
  std::string e = readError(unknown);
  EXPECT_NE(e.find("physical group 'glass_pane' (3D) is not one the solver knows"),
            std::string::npos)
      << e;

  const fs::path two_bodies = dir_ / "two_bodies.msh";
  writeBox(two_bodies, [](int box) { group(3, {box}, "impactor"); });
  e = readError(two_bodies);
  EXPECT_NE(e.find("several bodies ('laminate', 'impactor')"), std::string::npos) << e;

  const fs::path no_ply = dir_ / "no_ply.msh";
  {
    GmshScope scope;
    gmsh::model::add("no_ply");
    const int r = occ::addRectangle(0.0, 0.0, 0.0, 1.0, 0.1);
    occ::synchronize();
    group(2, {r}, "laminate");
    gmsh::option::setNumber("Mesh.MeshSizeMax", 0.1);
    gmsh::model::mesh::generate(2);
    writeMsh(no_ply);
  }
  e = readError(no_ply);
  EXPECT_NE(e.find("in 'laminate' but in no 'ply_<name>' group"), std::string::npos) << e;
}

TEST_F(MeshReader, MeshesWithoutUsableCellsAreRefused) {
  const fs::path no_groups = dir_ / "no_groups.msh";
  {
    GmshScope scope;
    gmsh::model::add("no_groups");
    occ::addRectangle(0.0, 0.0, 0.0, 1.0, 0.1);
    occ::synchronize();
    gmsh::option::setNumber("Mesh.MeshSizeMax", 0.1);
    gmsh::model::mesh::generate(2);
    writeMsh(no_groups);
  }
  std::string e = readError(no_groups);
  EXPECT_NE(e.find("has no physical groups"), std::string::npos) << e;

  const fs::path lines = dir_ / "lines.msh";
  {
    GmshScope scope;
    gmsh::model::add("lines");
    const int p0 = occ::addPoint(0, 0, 0), p1 = occ::addPoint(1, 0, 0);
    const int l = occ::addLine(p0, p1);
    occ::synchronize();
    group(1, {l}, "support_line");
    gmsh::option::setNumber("Mesh.MeshSizeMax", 0.1);
    gmsh::model::mesh::generate(1);
    writeMsh(lines);
  }
  e = readError(lines);
  EXPECT_NE(e.find("no physical group holds 2D or 3D elements"), std::string::npos) << e;

  const fs::path tilted = dir_ / "off_plane.msh";
  {
    GmshScope scope;
    gmsh::model::add("off_plane");
    const int r = occ::addRectangle(0.0, 0.0, 0.5, 1.0, 0.1);
    occ::synchronize();
    group(2, {r}, "ply_a");
    group(2, {r}, "laminate");
    gmsh::option::setNumber("Mesh.MeshSizeMax", 0.1);
    gmsh::model::mesh::generate(2);
    writeMsh(tilted);
  }
  e = readError(tilted);
  EXPECT_NE(e.find("lies at z = 0.5"), std::string::npos) << e;
}

// A NaN coordinate passed every test (comparisons with NaN are false) and surfaced as "cell 572
// has no area"; the node, its tag and the coordinate are named instead.
TEST_F(MeshReader, NonFiniteCoordinateNamesTheNode) {
  const std::string text = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
2
2 1 "ply_top"
2 2 "laminate"
$EndPhysicalNames
$Entities
0 0 1 0
1 0 0 0 1 1 0 2 1 2 0
$EndEntities
$Nodes
1 3 1 3
2 1 0 3
1
2
3
0 0 0
1 0 0
0 COORD 0
$EndNodes
$Elements
1 1 1 1
2 1 2 1
572 1 2 3
$EndElements
)";
  for (const auto& [value, shown] :
       {std::pair<std::string, std::string>{"nan", "nan"}, {"inf", "inf"}, {"-inf", "-inf"}}) {
    std::string file = text;
    file.replace(file.find("COORD"), 5, value);
    const fs::path msh = dir_ / ("coordinate_" + shown + ".msh");
    writeText(msh, file);
    const std::string e = readError(msh);
    EXPECT_NE(e.find(msh.string() + ": cannot use the mesh: node 3 has the coordinate y = " +
                     shown + "; expected finite coordinates (in m)"),
              std::string::npos)
        << e;
    EXPECT_EQ(e.find("no area"), std::string::npos) << e;
  }
  std::string finite = text;
  finite.replace(finite.find("COORD"), 5, "1");
  writeText(dir_ / "finite.msh", finite);
  EXPECT_EQ(readMesh(dir_ / "finite.msh").cellCount(), 1u);
}

// gmsh reads the path itself: a FIFO would block it and /dev/zero fill the memory, so both are
// refused from their file type, and a file above 4 GiB from its size, before gmsh opens them.
TEST_F(MeshReader, OnlyRegularFilesWithinTheSizeLimitAreRead) {
  EXPECT_EQ(readError("/dev/zero"),
            "/dev/zero: cannot read the mesh: it is a character device, not a regular file");
  const fs::path fifo = dir_ / "fifo.msh";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(
      readError(fifo),
      fifo.string() + ": cannot read the mesh: it is a FIFO (named pipe), not a regular file");
  const fs::path big = dir_ / "big.msh";
  writeText(big, "$MeshFormat\n");
  fs::resize_file(big, kMaxMeshFileBytes + 1);  // sparse: no disk used
  EXPECT_EQ(readError(big), big.string() +
                                ": cannot read the mesh: it has 4294967297 bytes, more "
                                "than the limit of 4 GiB");
}

TEST_F(MeshReader, DegenerateCellIsRefused) {
  const fs::path msh = dir_ / "flat.msh";
  writeText(msh, R"($MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
2
2 1 "ply_top"
2 2 "laminate"
$EndPhysicalNames
$Entities
0 0 1 0
1 0 0 0 2 0 0 2 1 2 0
$EndEntities
$Nodes
1 3 1 3
2 1 0 3
1
2
3
0 0 0
1 0 0
2 0 0
$EndNodes
$Elements
1 1 5 5
2 1 2 1
5 1 2 3
$EndElements
)");
  const std::string e = readError(msh);
  EXPECT_NE(e.find("cell 5 has no area"), std::string::npos) << e;
}

}  // namespace
}  // namespace fdem::solver
