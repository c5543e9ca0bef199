// The 3D report against known answers: pieces of a tetrahedral mesh cut by broken crack triangles
// (volume-equivalent diameters), the EN 12150 count on laid-out pieces (full and quarter panes),
// and a synthetic 3D results directory (quarter model, tetrahedra, crack triangles of each class,
// impactor.csv, energy.csv, run.json with dimension 3 and its scene) through analyseRun, the
// report files and the pictures; and an elastic run without cracks.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "fdem/postprocess/fragments3d.hpp"
#include "fdem/postprocess/pictures.hpp"
#include "fdem/postprocess/run_report.hpp"
#include "fdem/postprocess/vtu_reader.hpp"

namespace fdem::postprocess {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;
constexpr double kRad = kPi / 180.0;
constexpr double kCell = 5e-3;  // m, the cubes of the test meshes

// The six tetrahedra of a cube (Kuhn's: 000 → along one axis → along two → 111, for each order
// of the axes), as corner bit patterns (bit 0 x, bit 1 y, bit 2 z). Neighbouring cubes split
// their shared face along the same diagonal, so their faces coincide.
constexpr int kKuhn[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7},
                             {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};

// Adds the cube [x0, x0 + dx] × [y0, y0 + dy] × [z0, z1] as six tetrahedra with nodes of its own
// (a mesh whose cubes are all apart: node-split everywhere).
void addCube(TetMesh& m, double x0, double y0, double z0, double dx, double dy, double z1, int ply,
             int body, double density) {
  const auto base = static_cast<std::int64_t>(m.reference_points.size());
  for (int corner = 0; corner < 8; ++corner) {
    const Point3 p{x0 + (corner & 1 ? dx : 0.0), y0 + (corner & 2 ? dy : 0.0),
                   corner & 4 ? z1 : z0};
    m.reference_points.push_back(p);
    m.points.push_back(p);
    m.velocity.push_back({0, 0, 0});
  }
  for (const auto& t : kKuhn) {
    m.tets.push_back({base + t[0], base + t[1], base + t[2], base + t[3]});
    m.ply.push_back(ply);
    m.body.push_back(body);
    m.fragment.push_back(0);
    m.density.push_back(density);
  }
}

// Merges points at the same place into one (a continuous mesh: shared nodes).
void shareNodes(TetMesh& m) {
  std::vector<std::int64_t> first(m.reference_points.size());
  std::vector<Point3> kept;
  for (std::size_t i = 0; i < m.reference_points.size(); ++i) {
    std::int64_t found = -1;
    for (std::size_t j = 0; j < kept.size() && found < 0; ++j)
      if (std::abs(kept[j][0] - m.reference_points[i][0]) < 1e-12 &&
          std::abs(kept[j][1] - m.reference_points[i][1]) < 1e-12 &&
          std::abs(kept[j][2] - m.reference_points[i][2]) < 1e-12)
        found = static_cast<std::int64_t>(j);
    if (found < 0) {
      found = static_cast<std::int64_t>(kept.size());
      kept.push_back(m.reference_points[i]);
    }
    first[i] = found;
  }
  for (auto& t : m.tets)
    for (auto& n : t) n = first[static_cast<std::size_t>(n)];
  m.reference_points = kept;
  m.points = kept;
  m.velocity.assign(kept.size(), {0, 0, 0});
}

CrackTriangle crack(const Point3& p, const Point3& q, const Point3& r, int layer = 0,
                    int kind = kJointKindCrack, double dissipated = 1e-3) {
  CrackTriangle t;
  t.reference = t.current = {p, q, r};
  t.layer = layer;
  t.kind = kind;
  t.broken = 1;
  t.break_time = 1e-6;
  t.damage = 1.0;
  t.dissipated = dissipated;
  return t;
}

// The face x = kCell of the cube at the origin as its two triangles (the Kuhn diagonal).
std::vector<CrackTriangle> cutAtX(double z1) {
  const double x = kCell;
  return {crack({x, 0, 0}, {x, kCell, 0}, {x, kCell, z1}),
          crack({x, 0, 0}, {x, 0, z1}, {x, kCell, z1})};
}

double sphereDiameter(double volume) {
  return std::cbrt(6.0 * volume / kPi);
}

TEST(Fragments3d, BrokenFacetsCutAPlyIntoPieces) {
  // Two glass cubes side by side with nodes of their own (the facet between them opened).
  TetMesh bar;
  addCube(bar, 0, 0, 0, kCell, kCell, kCell, 0, 0, 2500);
  addCube(bar, kCell, 0, 0, kCell, kCell, kCell, 0, 0, 2500);
  ImpactAxis3d axis;
  const double cube = kCell * kCell * kCell;
  EXPECT_NEAR(tetVolume(bar, 0), cube / 6, 1e-18);
  // The facets between them broken: two pieces of one cube each.
  const Fragments3d cut = labelPieces3d(bar, cutAtX(kCell), {true}, axis);
  ASSERT_EQ(cut.pieces.size(), 2u);
  for (const Piece3d& p : cut.pieces) {
    EXPECT_EQ(p.cells, 6u);
    EXPECT_NEAR(p.volume, cube, 1e-15 * cube);
    EXPECT_NEAR(p.equivalent_diameter, sphereDiameter(cube), 1e-12);
    EXPECT_NEAR(p.mass, 2500 * cube, 1e-12);
    EXPECT_TRUE(p.brittle);
  }
  EXPECT_NEAR(cut.pieces[1].centroid[0], 1.5 * kCell, 1e-12);
  EXPECT_NEAR(cut.total_mass, 2 * 2500 * cube, 1e-12);
  // Opened but not broken: the joint holds them, one piece of twice the volume.
  const Fragments3d held = labelPieces3d(bar, {}, {true}, axis);
  ASSERT_EQ(held.pieces.size(), 1u);
  EXPECT_NEAR(held.pieces[0].equivalent_diameter, sphereDiameter(2 * cube), 1e-12);
  // Broken facets whose nodes are still shared (a crack that has not cut through): one piece.
  TetMesh continuous = bar;
  shareNodes(continuous);
  EXPECT_EQ(labelPieces3d(continuous, cutAtX(kCell), {true}, axis).pieces.size(), 1u);
  // Different plies are different pieces even with shared nodes.
  TetMesh two_plies;
  addCube(two_plies, 0, 0, 0, kCell, kCell, kCell, 1, 0, 2500);
  addCube(two_plies, 0, 0, kCell, kCell, kCell, 2 * kCell, 0, 0, 1100);
  shareNodes(two_plies);
  const Fragments3d plies = labelPieces3d(two_plies, {}, {true, true}, axis);
  ASSERT_EQ(plies.pieces.size(), 2u);
  EXPECT_NE(plies.pieces[0].ply, plies.pieces[1].ply);
}

Piece3d pieceWithPoints(std::vector<std::array<double, 2>> points, int planes = 0) {
  Piece3d p;
  p.plan_points = std::move(points);
  p.on_mirror_planes = planes;
  p.brittle = true;
  return p;
}

TEST(Fragments3d, En12150CountsTheSquare) {
  // A 100 × 100 mm full pane: 10 mm tiles over x < 50 mm (their cells' centroids 3 and 7 mm into
  // each tile, off the square's 2.5 mm placement grid), one large piece over x > 60 mm.
  std::vector<Piece3d> pieces;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 10; ++j) {
      std::vector<std::array<double, 2>> points;
      for (double u : {3e-3, 7e-3})
        for (double v : {3e-3, 7e-3}) points.push_back({10e-3 * i + u, 10e-3 * j + v});
      pieces.push_back(pieceWithPoints(points));
    }
  std::vector<std::array<double, 2>> large;
  for (double x = 60e-3; x <= 95e-3 + 1e-12; x += 5e-3)
    for (double y = 5e-3; y <= 95e-3 + 1e-12; y += 5e-3) large.push_back({x, y});
  pieces.push_back(pieceWithPoints(large));
  ImpactAxis3d axis;
  const En12150Count full = en12150Count(pieces, {0, 0.1, 0, 0.1}, axis);
  ASSERT_TRUE(full.pane_large_enough);
  EXPECT_EQ(full.positions, 21u * 21u);
  // Finest: 5 × 5 whole tiles; coarsest: only the large piece, crossing the square's edge (½).
  EXPECT_DOUBLE_EQ(full.finest, 25.0);
  EXPECT_NEAR(full.finest_at[0], 0.0, 1e-12);
  EXPECT_NEAR(full.finest_at[1], 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(full.coarsest, 0.5);
  // (a square from x > 47 mm, past the last tiles' centroids)
  EXPECT_GT(full.coarsest_at[0], 47e-3);

  // A quarter model (x, y ≥ 0 of a 60 × 60 mm pane): a small piece off the mirror planes (four in
  // the full pane) and the rest of the quarter, on both planes (one piece with its images).
  ImpactAxis3d quarter;
  quarter.symmetry = PaneSymmetry::kQuarter;
  std::vector<Piece3d> model{
      pieceWithPoints({{13e-3, 13e-3}, {17e-3, 13e-3}, {13e-3, 17e-3}, {17e-3, 17e-3}})};
  std::vector<std::array<double, 2>> rest;
  for (double x = 2.5e-3; x < 30e-3; x += 5e-3)
    for (double y = 2.5e-3; y < 30e-3; y += 5e-3)
      if (!(x > 11e-3 && x < 19e-3 && y > 11e-3 && y < 19e-3)) rest.push_back({x, y});
  model.push_back(pieceWithPoints(rest, 3));
  const En12150Count q = en12150Count(model, {-30e-3, 30e-3, -30e-3, 30e-3}, quarter);
  ASSERT_TRUE(q.pane_large_enough);
  // Every square holds the four images of the small piece and part of the large one: 4.5 (were
  // the large piece's images counted apart, a square would cross four of them: 6).
  EXPECT_DOUBLE_EQ(q.coarsest, 4.5);
  EXPECT_DOUBLE_EQ(q.finest, 4.5);
  // A pane 1 m wide is searched on a coarser grid: 200 steps a side, the last at the far edge.
  const En12150Count wide = en12150Count(pieces, {0, 1.0, 0, 0.1}, axis);
  EXPECT_NEAR(wide.step, 0.95 / kEn12150MaxSteps, 1e-15);
  // Across the 100 mm: 50 mm / 4.75 mm = 10.5 steps, so 11 and one at the edge.
  EXPECT_EQ(wide.positions, 201u * 12u);
  // A pane under 50 mm has no count.
  EXPECT_FALSE(en12150Count(model, {-20e-3, 20e-3, -20e-3, 20e-3}, quarter).pane_large_enough);
}

// ---- A synthetic 3D results directory ----

// Plies: outer glass z 4 … 7 mm (ply 0), interlayer 3 … 4 mm, inner glass 0 … 3 mm; a quarter
// model 30 × 30 mm (the pane 60 × 60 mm) of 5 mm cubes, with an impactor cube above the corner.
constexpr double kZ[4] = {0.0, 3e-3, 4e-3, 7e-3};
constexpr int kCubes = 6;

TetMesh laminate() {
  TetMesh m;
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < kCubes; ++i)
      for (int j = 0; j < kCubes; ++j)
        addCube(m, i * kCell, j * kCell, kZ[k], kCell, kCell, kZ[k + 1], 2 - k, 0,
                k == 1 ? 1100.0 : 2500.0);
  shareNodes(m);
  addCube(m, 0, 0, 7.05e-3, 2e-3, 2e-3, 9.05e-3, -1, 1, 7850.0);
  return m;
}

std::string join(const std::vector<double>& v) {
  std::ostringstream out;
  out.precision(17);
  for (double x : v) out << x << ' ';
  return out.str();
}
std::string joinInts(const std::vector<std::int64_t>& v) {
  std::ostringstream out;
  for (auto x : v) out << x << ' ';
  return out.str();
}
std::string doubleArray(const std::string& name, const std::vector<double>& v, int components = 1) {
  return "<DataArray type=\"Float64\" Name=\"" + name + "\" NumberOfComponents=\"" +
         std::to_string(components) + "\" format=\"ascii\">" + join(v) + "</DataArray>\n";
}
std::string intArray(const std::string& name, const std::vector<int>& v) {
  return "<DataArray type=\"Int32\" Name=\"" + name + "\" format=\"ascii\">" +
         joinInts({v.begin(), v.end()}) + "</DataArray>\n";
}

// An ASCII VTU file: the points, cells of one type and the arrays given.
void writeVtu(const fs::path& file, const std::vector<Point3>& points,
              const std::vector<std::vector<std::int64_t>>& cells, int type,
              const std::string& point_data, const std::string& cell_data) {
  std::vector<double> flat;
  for (const Point3& p : points) flat.insert(flat.end(), p.begin(), p.end());
  std::vector<std::int64_t> connectivity, offsets, types;
  for (const auto& c : cells) {
    connectivity.insert(connectivity.end(), c.begin(), c.end());
    offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
    types.push_back(type);
  }
  std::ofstream out(file);
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\""
      << points.size() << "\" NumberOfCells=\"" << cells.size() << "\">\n<PointData>\n"
      << point_data << "</PointData>\n<CellData>\n"
      << cell_data << "</CellData>\n<Points>\n"
      << doubleArray("Points", flat, 3) << "</Points>\n<Cells>\n"
      << "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">"
      << joinInts(connectivity)
      << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">"
      << joinInts(offsets) << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" "
      << "format=\"ascii\">" << joinInts(types) << "</DataArray>\n</Cells>\n</Piece>\n"
      << "</UnstructuredGrid>\n</VTKFile>\n";
}

// A frame: the laminate's bottom face pushed down by `deflection` at the corner (the impact
// axis), falling off linearly to nothing at 50 mm.
void writeFrame(const fs::path& file, const TetMesh& m, double deflection) {
  std::vector<Point3> current = m.reference_points;
  std::vector<double> displacement, velocity;
  for (Point3& p : current) {
    double dz = 0;
    if (p[2] < 1e-9) dz = -deflection * std::max(0.0, 1.0 - std::hypot(p[0], p[1]) / 50e-3);
    p[2] += dz;
    displacement.insert(displacement.end(), {0.0, 0.0, dz});
    velocity.insert(velocity.end(), {0.0, 0.0, 0.0});
  }
  std::vector<std::vector<std::int64_t>> cells;
  for (const auto& t : m.tets) cells.push_back({t.begin(), t.end()});
  writeVtu(file, current, cells, kVtkTetra,
           doubleArray("displacement", displacement, 3) + doubleArray("velocity", velocity, 3),
           intArray("ply", m.ply) + intArray("body", m.body) + doubleArray("density", m.density));
}

void writeCracks(const fs::path& file, const std::vector<CrackTriangle>& triangles) {
  std::vector<Point3> points;
  std::vector<std::vector<std::int64_t>> cells;
  std::vector<double> break_time, damage, dissipated, displacement;
  std::vector<int> broken, mode, kind, layer;
  for (const CrackTriangle& t : triangles) {
    const auto base = static_cast<std::int64_t>(points.size());
    for (const Point3& p : t.reference) {
      points.push_back(p);
      displacement.insert(displacement.end(), {0.0, 0.0, 0.0});
    }
    cells.push_back({base, base + 1, base + 2});
    break_time.push_back(t.break_time);
    damage.push_back(t.damage);
    dissipated.push_back(t.dissipated);
    broken.push_back(t.broken);
    mode.push_back(1);
    kind.push_back(t.kind);
    layer.push_back(t.layer);
  }
  writeVtu(file, points, cells, kVtkTriangle, doubleArray("displacement", displacement, 3),
           intArray("broken", broken) + doubleArray("break_time", break_time) +
               doubleArray("damage", damage) + intArray("mode", mode) + intArray("kind", kind) +
               intArray("layer", layer) + doubleArray("dissipated", dissipated));
}

Point3 polar(double r, double azimuth_deg, double z) {
  return {r * std::cos(azimuth_deg * kRad), r * std::sin(azimuth_deg * kRad), z};
}

// The crack pattern: radial cracks at 20° and 60° through the outer ply (3 … 20 mm), a ring of
// 12 mm in the inner ply, a 22° cone from a 1 mm ring in the outer ply, a debond and a tear.
std::vector<CrackTriangle> pattern() {
  std::vector<CrackTriangle> out;
  for (double azimuth : {20.0, 60.0})
    for (int s = 0; s < 4; ++s) {
      const double r0 = 3e-3 + 4.25e-3 * s, r1 = r0 + 4.25e-3;
      out.push_back(
          crack(polar(r0, azimuth, kZ[2]), polar(r1, azimuth, kZ[2]), polar(r1, azimuth, kZ[3])));
      out.push_back(
          crack(polar(r0, azimuth, kZ[2]), polar(r1, azimuth, kZ[3]), polar(r0, azimuth, kZ[3])));
    }
  for (double a = 0; a < 90 - 1e-9; a += 5) {
    out.push_back(crack(polar(12e-3, a, 0), polar(12e-3, a + 5, 0), polar(12e-3, a + 5, kZ[1]), 2));
    out.push_back(crack(polar(12e-3, a, 0), polar(12e-3, a + 5, kZ[1]), polar(12e-3, a, kZ[1]), 2));
  }
  const double depth = 2e-3, run = depth / std::tan(22 * kRad);
  for (double a = 0; a < 90 - 1e-9; a += 10) {
    const double z0 = kZ[3], z1 = kZ[3] - depth, r0 = 1e-3, r1 = 1e-3 + run;
    out.push_back(crack(polar(r0, a, z0), polar(r0, a + 10, z0), polar(r1, a + 10, z1)));
    out.push_back(crack(polar(r0, a, z0), polar(r1, a + 10, z1), polar(r1, a, z1)));
  }
  // Damaged, not broken: a radial strip at 80° that has not opened (its energy counts, it does
  // not count as a crack).
  for (int s = 0; s < 2; ++s) {
    const double r0 = 5e-3 + 5e-3 * s, r1 = r0 + 5e-3;
    for (auto t : {crack(polar(r0, 80, kZ[2]), polar(r1, 80, kZ[2]), polar(r1, 80, kZ[3]), 0,
                         kJointKindCrack, 0.5e-3),
                   crack(polar(r0, 80, kZ[2]), polar(r1, 80, kZ[3]), polar(r0, 80, kZ[3]), 0,
                         kJointKindCrack, 0.5e-3)}) {
      t.broken = 0;
      t.damage = 0.4;
      t.break_time = -1;
      out.push_back(t);
    }
  }
  out.push_back(crack({20e-3, 20e-3, kZ[2]}, {25e-3, 20e-3, kZ[2]}, {20e-3, 25e-3, kZ[2]}, 0,
                      kJointKindInterface, 2e-3));
  out.push_back(crack({20e-3, 5e-3, kZ[1]}, {20e-3, 8e-3, kZ[1]}, {20e-3, 5e-3, kZ[2]}, 1,
                      kJointKindTear, 3e-3));
  return out;
}

class Report3d : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("fdem_post3d_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  // FDEM_KEEP_PICTURES=1 keeps the folder for a look (the path is printed), as test_post_pictures.
  void TearDown() override {
    if (std::getenv("FDEM_KEEP_PICTURES") != nullptr)
      std::cout << "kept in " << dir_ << "\n";
    else
      fs::remove_all(dir_);
  }

  static void write(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

  // A results directory; cracks: none (an elastic run) or the pattern.
  fs::path results(bool with_cracks, bool with_force = true) {
    const fs::path r = dir_ / "results";
    fs::create_directories(r);
    const TetMesh mesh = laminate();
    writeFrame(r / "frame_00000.vtu", mesh, 0.0);
    writeFrame(r / "frame_00001.vtu", mesh, 0.2e-3);
    write(r / "frames.pvd",
          "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n"
          "<DataSet timestep=\"0\" file=\"frame_00000.vtu\"/>\n"
          "<DataSet timestep=\"1e-05\" file=\"frame_00001.vtu\"/>\n</Collection>\n</VTKFile>\n");
    if (with_cracks) writeCracks(r / "cracks.vtu", pattern());
    write(r / "impactor.csv",
          std::string("time,position_x,position_y,position_z,velocity_x,velocity_y,velocity_z") +
              (with_force ? ",force_x,force_y,force_z\n" : "\n") + "0,1e-3,1e-3,8e-3,0,0,-10" +
              (with_force ? ",0,0,0\n" : "\n") + "5e-6,1e-3,1e-3,7.9e-3,0,0,-6" +
              (with_force ? ",0,0,100\n" : "\n") + "1e-5,1e-3,1e-3,7.85e-3,0,0,-2" +
              (with_force ? ",0,0,50\n" : "\n"));
    write(r / "energy.csv",
          "time,kinetic,strain,joint,fracture,joint_friction,dissipated,contact,friction,"
          "external_work,internal_work,joint_work,activation,total,balance_error\n"
          "0,1,0,0,0,0,0,0,0,0,0,0,0,1,0\n1e-5,0.5,0.3,0,0.05,0.01,0.02,0,0.001,0,0,0,0,1,2e-4\n");
    write(r / "scene.yaml", R"(name: synthetic_3d
geometry:
  dimension: 3d
  span: 60 mm
  width: 60 mm
  symmetry: quarter
  plies:
    - {name: outer, material: glass, thickness: 3 mm}
    - {name: interlayer, material: pvb, thickness: 1 mm}
    - {name: inner, material: glass, thickness: 3 mm}
  supports:
    - {name: ring, type: simple, positions: [15 mm, 15 mm]}
impactor:
  shape: sphere
  radius: 1 mm
  material: steel
  impact_point: [0 mm, 0 mm]
  gap: 0.05 mm
  velocity: 10 m/s
mesh:
  element_size: 5 mm
  min_elements_through_ply: 1
materials:
  glass: {E: 70 GPa, nu: 0.22, density: 2500 kg/m3}
  pvb: {E: 10 MPa, nu: 0.45, density: 1100 kg/m3}
  steel: {E: 210 GPa, nu: 0.3, density: 7850 kg/m3}
)");
    write(r / "run.json", nlohmann::json{{"status", "completed"},
                                         {"dimension", 3},
                                         {"scene", {{"file", (r / "scene.yaml").string()}}}}
                              .dump());
    return r;
  }

  fs::path dir_;
};

TEST_F(Report3d, CrackPatternFragmentsAndEnergiesReported) {
  const RunAnalysis analysis = analyseRun(results(true));
  ASSERT_TRUE(analysis.three_d);
  const RunAnalysis3d& a = *analysis.three_d;
  ASSERT_TRUE(a.scene_used) << "the scene did not load";
  EXPECT_EQ(a.axis.symmetry, PaneSymmetry::kQuarter);
  EXPECT_NEAR(a.pane[0], -30e-3, 1e-12);
  EXPECT_NEAR(a.pane[3], 30e-3, 1e-12);
  EXPECT_NEAR(a.axis.z_top, 7e-3, 1e-12);
  ASSERT_EQ(a.plies.size(), 3u);
  EXPECT_TRUE(a.plies[0].glass);
  EXPECT_FALSE(a.plies[1].glass);

  const auto report = nlohmann::json::parse(reportJson(analysis, {}, ""));
  EXPECT_EQ(report["dimension"], 3);
  EXPECT_EQ(report["geometry"]["symmetry"], "quarter");
  const auto& outer = report["cracks"]["per_ply"]["outer"];
  EXPECT_EQ(outer["radial"]["model_count"], 2);
  EXPECT_EQ(outer["radial"]["full_pane_count"], 8);
  for (const auto& c : outer["radial"]["cracks"]) {
    EXPECT_NEAR(c["length"].get<double>(), 17e-3, 1e-9);
    EXPECT_EQ(c["full_pane_copies"], 4);
  }
  EXPECT_NEAR(outer["radial"]["cracks"][0]["azimuth_deg"].get<double>(), 20.0, 1e-6);
  const auto& inner = report["cracks"]["per_ply"]["inner"];
  ASSERT_EQ(inner["circumferential"].size(), 1u);
  EXPECT_NEAR(inner["circumferential"][0]["radius"].get<double>(), 12e-3, 12e-6);
  EXPECT_EQ(inner["radial"]["model_count"], 0);
  const auto& cone = report["cone"];
  EXPECT_EQ(cone["verdict"], "cone");
  EXPECT_NEAR(cone["angle_deg"].get<double>(), 22.0, 1e-6);
  EXPECT_NEAR(cone["difference_deg"].get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(cone["reference_angle_deg"].get<double>(), 22.0, 1e-9);
  EXPECT_NEAR(cone["start_radius"].get<double>(), 1e-3, 1e-9);
  // Areas and energies per class: 16 radial triangles of 4.25 × 3 / 2 mm², 1 mJ each.
  const auto& area = report["cracks"]["area_per_class"];
  EXPECT_NEAR(area["radial"].get<double>(), 16 * 0.5 * 4.25e-3 * 3e-3, 1e-12);
  const auto& dissipated = report["cracks"]["dissipated_per_class"];
  // The damaged strip at 80° adds its 2 mJ to the radial energy, not its area or a crack.
  EXPECT_NEAR(dissipated["radial"].get<double>(), 18e-3, 1e-12);
  EXPECT_NEAR(dissipated["circumferential"].get<double>(), 36e-3, 1e-12);
  EXPECT_NEAR(dissipated["cone"].get<double>(), 18e-3, 1e-12);
  EXPECT_NEAR(dissipated["interface_debond"].get<double>(), 2e-3, 1e-12);
  EXPECT_NEAR(dissipated["interlayer_tear"].get<double>(), 3e-3, 1e-12);
  EXPECT_NEAR(report["impact_summary"]["energy"]["glass_fracture"].get<double>(), 72e-3, 1e-12);
  // Fragments: the cracks cut nothing through (shared nodes): one piece per ply, 30 × 30 × 3 mm.
  const auto& outer_pieces = report["fragments"]["per_ply"]["outer"];
  EXPECT_EQ(outer_pieces["pieces"], 1);
  EXPECT_NEAR(a.fragments.pieces[0].equivalent_diameter, sphereDiameter(30e-3 * 30e-3 * 3e-3),
              1e-12);
  // The one piece lies on both mirror planes (one piece of the full pane): ½ in every square.
  EXPECT_EQ(outer_pieces["en12150"]["pane_large_enough"], true);
  EXPECT_EQ(outer_pieces["en12150"]["coarsest"], 0.5);
  EXPECT_TRUE(report["mass_conservation"]["conserved"].get<bool>());
  // The impact: 100 N peak at 5 µs, still in contact at the end; the back face 0.2 mm down.
  const auto& impact = report["impact_summary"];
  EXPECT_EQ(impact["peak_contact_force"], 100.0);
  EXPECT_EQ(impact["peak_time"], 5e-6);
  EXPECT_EQ(impact["contact_ongoing_at_end"], true);
  EXPECT_NEAR(impact["max_back_face_deflection"].get<double>(), 0.2e-3, 1e-12);
  EXPECT_EQ(impact["max_deflection_time"], 1e-5);
  EXPECT_NEAR(impact["impactor_mass"].get<double>(), 7850 * 8e-9, 1e-15);
  EXPECT_EQ(report["energy_balance"]["max_abs_error"], 2e-4);

  const std::string md = reportMarkdown(analysis, {}, "");
  EXPECT_NE(md.find("# fdem post report (3D)"), std::string::npos);
  EXPECT_NE(md.find("- radial cracks: 2 in the model, 8 in the full pane"), std::string::npos)
      << md;
  EXPECT_NE(md.find("### Hertzian cone"), std::string::npos);
  EXPECT_NE(md.find("- cone: 22° to the surface (reference 22°"), std::string::npos) << md;
  EXPECT_NE(md.find("- circumferential cracks (radius, arc in the model): 11.98"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("EN 12150 count"), std::string::npos);
  // cracks.csv: a header and one row per triangle; fragments.csv one per piece.
  const std::string cracks = cracksCsv(analysis);
  EXPECT_EQ(static_cast<std::size_t>(std::count(cracks.begin(), cracks.end(), '\n')),
            a.triangles.size() + 1);
  EXPECT_NE(cracks.find(",radial,"), std::string::npos);
  const std::string pieces = fragmentsCsv(analysis);
  EXPECT_EQ(static_cast<std::size_t>(std::count(pieces.begin(), pieces.end(), '\n')),
            a.fragments.pieces.size() + 1);
}

TEST_F(Report3d, ElasticRunWithoutCracksStillReports) {
  const RunAnalysis analysis = analyseRun(results(false, false));
  ASSERT_TRUE(analysis.three_d);
  const auto report = nlohmann::json::parse(reportJson(analysis, {}, ""));
  EXPECT_EQ(report["dimension"], 3);
  EXPECT_TRUE(report["cracks"]["file"].is_null());
  EXPECT_EQ(report["cracks"]["triangles"], 0);
  EXPECT_EQ(report["cone"]["found"], false);
  EXPECT_TRUE(report["impact_summary"]["peak_contact_force"].is_null());
  EXPECT_NEAR(report["impact_summary"]["max_back_face_deflection"].get<double>(), 0.2e-3, 1e-12);
  EXPECT_EQ(report["fragments"]["glass_pieces"], 2);
  const std::string md = reportMarkdown(analysis, {}, "");
  EXPECT_NE(md.find("No cracks (no cracks file: an elastic run)."), std::string::npos) << md;
  EXPECT_NE(md.find("- contact force: not in impactor.csv"), std::string::npos);
}

TEST_F(Report3d, PaneTooSmallForTheEn12150Square) {
  const fs::path r = results(true);
  // The same model said to be a 40 × 40 mm pane.
  std::ifstream in(r / "scene.yaml");
  std::string scene((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* key : {"span: 60 mm", "width: 60 mm"})
    scene.replace(scene.find(key), std::string(key).size(),
                  std::string(key).substr(0, std::string(key).find(':')) + ": 40 mm");
  write(r / "scene.yaml", scene);
  const RunAnalysis analysis = analyseRun(r);
  ASSERT_TRUE(analysis.three_d && analysis.three_d->scene_used);
  const auto report = nlohmann::json::parse(reportJson(analysis, {}, ""));
  const auto& en = report["fragments"]["per_ply"]["outer"]["en12150"];
  EXPECT_EQ(en["pane_large_enough"], false);
  EXPECT_EQ(en["note"], "pane too small");
  EXPECT_TRUE(en["coarsest"].is_null());
  EXPECT_NE(reportMarkdown(analysis, {}, "").find("EN 12150 count: pane too small"),
            std::string::npos);
}

std::size_t darkPixels(const RgbImage& image, int column_lo, int column_hi, int row_lo,
                       int row_hi) {
  std::size_t count = 0;
  for (int row = row_lo; row < row_hi; ++row)
    for (int column = column_lo; column < column_hi; ++column) {
      const Rgb c = image.at(column, row);
      if (c[0] < 60 && c[1] < 60 && c[2] < 60) ++count;
    }
  return count;
}

TEST_F(Report3d, PicturesAreWritten) {
  HeadlessDisplay display;
  if (!display.available()) GTEST_SKIP() << "no X display and no Xvfb: " << display.reason();
  const RunAnalysis analysis = analyseRun(results(true));
  const fs::path out = dir_ / "report";
  fs::create_directories(out);
  const std::vector<ReportPicture> pictures = renderReportPictures(analysis, out);
  std::vector<std::string> files;
  for (const ReportPicture& p : pictures) {
    files.push_back(p.file);
    EXPECT_GT(fs::file_size(out / p.file), 1000u) << p.file;
    EXPECT_FALSE(p.caption.empty());
  }
  for (const char* wanted : {"cracks_top_outer.png", "cracks_top_inner.png", "cracks_section.png",
                             "energy.png", "force.png", "deflection.png"})
    EXPECT_NE(std::find(files.begin(), files.end(), wanted), files.end()) << wanted;
  const RgbImage section = readPng(out / "cracks_section.png");
  EXPECT_EQ(section.width, 1600);
  EXPECT_EQ(section.height, 900);
  // The section cuts the cone and the ring: both drawn in their class colours, each on both
  // sides of the axis (the quarter's half of the section mirrored in).
  for (CrackClass3d c : {CrackClass3d::kCone, CrackClass3d::kCircumferential}) {
    const Rgb colour = crackClassColour(static_cast<int>(c));
    std::size_t left = 0, right = 0;
    for (int row = section.height / 5; row < section.height * 4 / 5; ++row)
      for (int column = 0; column < section.width; ++column)
        if (section.at(column, row) == colour) ++(column < section.width / 2 ? left : right);
    EXPECT_GT(left, 50u) << crackClass3dName(c);
    EXPECT_GT(right, 50u) << crackClass3dName(c);
  }
  // The top view of the outer ply: its radial cracks drawn dark in the middle band of the
  // picture on both sides of the axis (the quarter's mirror images in).
  const RgbImage top = readPng(out / "cracks_top_outer.png");
  EXPECT_EQ(top.width, 1200);
  EXPECT_GT(top.height, 1000);
  const int lo = top.height * 3 / 10, hi = top.height * 7 / 10;
  EXPECT_GT(darkPixels(top, 0, top.width / 2 - 20, lo, hi), 100u);
  EXPECT_GT(darkPixels(top, top.width / 2 + 20, top.width, lo, hi), 100u);
}

}  // namespace
}  // namespace fdem::postprocess
