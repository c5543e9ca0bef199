// The geometric mesh checks on hand-made meshes: a structured two-ply laminate (2D triangles and
// 3D tets) with an impactor, on which every check passes, and broken variants on which exactly
// the intended checks fail.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "fdem/common/error.hpp"
#include "fdem/preprocess/checks.hpp"

namespace fp = fdem::preprocess;
using fp::CheckOptions;
using fp::CheckResult;
using fp::CheckStatus;
using fp::MeshData;

namespace {

constexpr double kMm = 1e-3;
constexpr double kDeg = std::numbers::pi / 180.0;

// ---- building meshes -------------------------------------------------------------------------
class Builder {
 public:
  explicit Builder(MeshData& m) : m_(m) {}
  // A node at (x, y, z), reusing one already made at that place in the same namespace (< 0: a
  // new node every time).
  std::size_t node(double x, double y, double z, int space) {
    const auto key = std::make_tuple(space, std::llround(x * 1e10), std::llround(y * 1e10),
                                     std::llround(z * 1e10));
    if (space >= 0) {
      auto it = index_.find(key);
      if (it != index_.end()) return it->second;
    }
    m_.nodes.push_back({x, y, z});
    m_.node_tags.push_back(m_.nodes.size() + 100);
    index_[key] = m_.nodes.size() - 1;
    return m_.nodes.size() - 1;
  }
  void cell(std::array<std::size_t, 4> n, int body, int ply) {
    m_.cells.push_back(n);
    m_.cell_body.push_back(body);
    m_.cell_ply.push_back(ply);
    m_.cell_tags.push_back(m_.cells.size() + 5000);
    m_.cell_fracture.push_back(0);
  }

 private:
  MeshData& m_;
  std::map<std::tuple<int, long long, long long, long long>, std::size_t> index_;
};

double det3(const std::array<double, 3>& a, const std::array<double, 3>& b,
            const std::array<double, 3>& c, const std::array<double, 3>& d) {
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double w[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
  return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
         u[2] * (v[0] * w[1] - v[1] * w[0]);
}

struct LaminateSpec {
  int dimension = 2;
  double half_width = 20 * kMm;                        // x in [-w, w] (3D: y too, see half_depth)
  double half_depth = 3 * kMm;                         // 3D: y in [-d, d]
  std::vector<double> thickness = {4 * kMm, 2 * kMm};  // top ply first
  std::vector<int> columns = {40, 40};     // per ply along x (3D: along y as many per mm)
  std::vector<int> rows = {4, 2};          // per ply through the thickness
  std::vector<double> shift = {0.0, 0.0};  // vertical shift of each ply's nodes
  bool share_interfaces = true;            // false: every ply has its own nodes
  bool impactor = true;
  double gap = 1 * kMm;
  double impactor_radius = 3 * kMm;
  double impactor_shift = 0.0;  // vertical
};

double plyBottom(const LaminateSpec& s, std::size_t p) {
  double b = 0.0;
  for (std::size_t q = p + 1; q < s.thickness.size(); ++q) b += s.thickness[q];
  return b;
}
double laminateTop(const LaminateSpec& s) {
  return plyBottom(s, 0) + s.thickness[0];
}

MeshData buildLaminate(const LaminateSpec& s) {
  MeshData m;
  m.dimension = s.dimension;
  m.bodies.push_back({"laminate", fp::BodyKind::Laminate, ""});
  if (s.impactor) m.bodies.push_back({"impactor", fp::BodyKind::Impactor, "steel"});
  Builder b(m);
  const std::size_t plies = s.thickness.size();
  for (std::size_t p = 0; p < plies; ++p) {
    const double bottom = plyBottom(s, p);
    m.plies.push_back(
        {"ply" + std::to_string(p), p % 2 ? "pvb" : "glass", bottom, bottom + s.thickness[p]});
    if (p + 1 < plies)
      m.interfaces.push_back({"interface_" + std::to_string(p) + "_" + std::to_string(p + 1),
                              static_cast<int>(p), static_cast<int>(p + 1), bottom});
  }
  // Plies from the bottom up, so that sharing reuses the lower ply's top nodes.
  for (std::size_t pp = plies; pp-- > 0;) {
    const int nx = s.columns[pp], nz = s.rows[pp];
    const double bottom = plyBottom(s, pp) + s.shift[pp];
    const double dx = 2 * s.half_width / nx, dz = s.thickness[pp] / nz;
    auto x_at = [&](int i) { return -s.half_width + i * dx; };
    auto z_at = [&](int k) { return k == nz ? bottom + s.thickness[pp] : bottom + k * dz; };
    const int ply = static_cast<int>(pp);
    // Nodes are shared within a ply; on an interface with the other ply too when asked.
    auto space = [&](int k) {
      const bool on_interface = (k == 0 && pp + 1 < plies) || (k == nz && pp > 0);
      return s.share_interfaces && on_interface ? 0 : ply + 1;
    };
    if (s.dimension == 2) {
      auto at = [&](int i, int k) { return b.node(x_at(i), z_at(k), 0.0, space(k)); };
      for (int k = 0; k < nz; ++k)
        for (int i = 0; i < nx; ++i) {
          const auto bl = at(i, k), br = at(i + 1, k), tr = at(i + 1, k + 1), tl = at(i, k + 1);
          b.cell({bl, br, tr, 0}, 0, ply);
          b.cell({bl, tr, tl, 0}, 0, ply);
        }
    } else {
      const int ny = static_cast<int>(std::lround(nx * s.half_depth / s.half_width));
      const double dy = 2 * s.half_depth / ny;
      auto at = [&](int i, int j, int k) {
        return b.node(x_at(i), -s.half_depth + j * dy, z_at(k), space(k));
      };
      // Freudenthal: six tets per box along the paths from corner 000 to 111.
      const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
      for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
          for (int i = 0; i < nx; ++i)
            for (const auto& perm : perms) {
              int c[3] = {i, j, k};
              std::array<std::size_t, 4> t{};
              t[0] = at(c[0], c[1], c[2]);
              for (int q = 0; q < 3; ++q) {
                ++c[perm[q]];
                t[static_cast<std::size_t>(q) + 1] = at(c[0], c[1], c[2]);
              }
              if (det3(m.nodes[t[0]], m.nodes[t[1]], m.nodes[t[2]], m.nodes[t[3]]) < 0)
                std::swap(t[2], t[3]);
              b.cell(t, 0, ply);
            }
    }
  }
  if (s.impactor) {
    const double top = laminateTop(s) + s.impactor_shift;
    if (s.dimension == 2) {
      // A regular octagon with a vertex at the bottom, fanned from its centre.
      const double r = s.impactor_radius, cy = top + s.gap + r;
      const std::size_t centre = b.node(0.0, cy, 0.0, -1);
      std::vector<std::size_t> rim;
      for (int q = 0; q < 8; ++q) {
        const double a = -std::numbers::pi / 2 + q * std::numbers::pi / 4;
        rim.push_back(q == 0 ? b.node(0.0, top + s.gap, 0.0, -1)
                             : b.node(r * std::cos(a), cy + r * std::sin(a), 0.0, -1));
      }
      for (int q = 0; q < 8; ++q) b.cell({centre, rim[q], rim[(q + 1) % 8], 0}, 1, -1);
    } else {
      // A tet with its apex down.
      const double z0 = top + s.gap, z1 = z0 + 2 * kMm, x = 0.5 * kMm, y = 0.5 * kMm;
      std::array<std::size_t, 4> t = {b.node(x, y, z0, -1), b.node(x + 1.5 * kMm, y, z1, -1),
                                      b.node(x - 0.75 * kMm, y + 1.3 * kMm, z1, -1),
                                      b.node(x - 0.75 * kMm, y - 1.3 * kMm, z1, -1)};
      if (det3(m.nodes[t[0]], m.nodes[t[1]], m.nodes[t[2]], m.nodes[t[3]]) < 0)
        std::swap(t[2], t[3]);
      b.cell(t, 1, -1);
    }
  }
  return m;
}

LaminateSpec spec3d() {
  LaminateSpec s;
  s.dimension = 3;
  s.half_width = 3 * kMm;
  s.half_depth = 3 * kMm;
  s.columns = {6, 6};
  s.rows = {2, 2};
  s.thickness = {2 * kMm, 2 * kMm};
  return s;
}

CheckOptions goodOptions(int dimension = 2) {
  CheckOptions o;
  o.impactor_gap = 1 * kMm;
  o.min_elements_through_ply = dimension == 2 ? std::vector<int>{3, 1} : std::vector<int>{1, 1};
  CheckOptions::ImpactZone zone;
  zone.center = {0.0, 0.0};
  zone.radius = 5 * kMm;
  zone.element_size = dimension == 2 ? 1 * kMm : 1.1 * kMm;
  o.impact_zone = zone;
  o.cohesive_zone_length = {(dimension == 2 ? 3.6 : 4.0) * kMm, 0.0};
  return o;
}

// ---- looking at results ----------------------------------------------------------------------
const CheckResult& find(const std::vector<CheckResult>& rs, const std::string& name) {
  for (const auto& r : rs)
    if (r.name == name) return r;
  throw std::runtime_error("no check " + name);
}
std::set<std::string> withStatus(const std::vector<CheckResult>& rs, CheckStatus s) {
  std::set<std::string> out;
  for (const auto& r : rs)
    if (r.status == s) out.insert(r.name);
  return out;
}
std::string dump(const std::vector<CheckResult>& rs) {
  std::string s;
  for (const auto& r : rs) s += r.name + ": " + fp::toString(r.status) + ": " + r.message + "\n";
  return s;
}
using Names = std::set<std::string>;

// The node nearest (x, y[, z]) and the cells whose centroid lies in a box.
std::size_t nearestNode(const MeshData& m, double x, double y, double z = 0.0) {
  std::size_t best = 0;
  double d = 1e300;
  for (std::size_t n = 0; n < m.nodes.size(); ++n) {
    const double e = std::hypot(m.nodes[n][0] - x, m.nodes[n][1] - y, m.nodes[n][2] - z);
    if (e < d) d = e, best = n;
  }
  return best;
}
std::vector<std::size_t> cellsWithCentroidIn(const MeshData& m, double x0, double x1, double y0,
                                             double y1) {
  std::vector<std::size_t> out;
  for (std::size_t c = 0; c < m.cells.size(); ++c) {
    double cx = 0, cy = 0;
    for (int q = 0; q < 3; ++q) {
      cx += m.nodes[m.cells[c][q]][0] / 3;
      cy += m.nodes[m.cells[c][q]][1] / 3;
    }
    if (cx > x0 && cx < x1 && cy > y0 && cy < y1) out.push_back(c);
  }
  return out;
}
void removeCells(MeshData& m, std::vector<std::size_t> cells) {
  std::sort(cells.rbegin(), cells.rend());
  for (std::size_t c : cells) {
    const auto at = static_cast<std::ptrdiff_t>(c);
    m.cells.erase(m.cells.begin() + at);
    m.cell_body.erase(m.cell_body.begin() + at);
    m.cell_ply.erase(m.cell_ply.begin() + at);
    m.cell_tags.erase(m.cell_tags.begin() + at);
    m.cell_fracture.erase(m.cell_fracture.begin() + at);
  }
}

}  // namespace

// ---- element helpers -------------------------------------------------------------------------
TEST(ElementGeometry, RegularAndRightTriangles) {
  MeshData m;
  m.dimension = 2;
  m.nodes = {{0, 0, 0}, {1, 0, 0}, {0.5, std::sqrt(3.0) / 2, 0}, {0, 1, 0}};
  m.cells = {{0, 1, 2, 0}, {0, 1, 3, 0}};
  const auto q = fp::elementQuality(m);
  const auto a = fp::elementMinAngle(m);
  const auto h = fp::elementSize(m);
  const auto alt = fp::elementMinAltitude(m);
  EXPECT_NEAR(q[0], 1.0, 1e-12);
  EXPECT_NEAR(a[0], 60 * kDeg, 1e-12);
  EXPECT_NEAR(h[0], 1.0, 1e-12);
  EXPECT_NEAR(alt[0], std::sqrt(3.0) / 2, 1e-12);
  // Right isosceles, legs 1: 2 r / R = 2 (1 - 1/sqrt 2) / (1/sqrt 2) = 2 (sqrt 2 - 1).
  EXPECT_NEAR(q[1], 2 * (std::sqrt(2.0) - 1), 1e-12);
  EXPECT_NEAR(a[1], 45 * kDeg, 1e-12);
  EXPECT_NEAR(h[1], (2 + std::sqrt(2.0)) / 3, 1e-12);
  EXPECT_NEAR(alt[1], 1 / std::sqrt(2.0), 1e-12);
}

TEST(ElementGeometry, RegularAndCornerTets) {
  MeshData m;
  m.dimension = 3;
  m.nodes = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1},
             {0, 0, 0}, {1, 0, 0},   {0, 1, 0},   {0, 0, 1}};
  m.cells = {{0, 1, 2, 3}, {4, 5, 6, 7}};
  const auto q = fp::elementQuality(m);
  const auto a = fp::elementMinAngle(m);
  const auto h = fp::elementSize(m);
  const auto alt = fp::elementMinAltitude(m);
  EXPECT_NEAR(q[0], 1.0, 1e-12);
  EXPECT_NEAR(a[0], std::acos(1.0 / 3.0), 1e-12);
  EXPECT_NEAR(h[0], 2 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(alt[0], 2 * std::sqrt(2.0) * std::sqrt(2.0 / 3.0), 1e-12);  // a sqrt(2/3)
  // Corner tet: dihedral angles 90 (x3) and acos(1/sqrt 3) (x3) at the slanted face... the
  // smallest is the angle between a coordinate plane and the slanted face.
  EXPECT_NEAR(a[1], std::acos(1 / std::sqrt(3.0)), 1e-12);
  EXPECT_NEAR(alt[1], 1 / std::sqrt(3.0), 1e-12);
  EXPECT_GT(q[1], 0.0);
  EXPECT_LT(q[1], 1.0);
  // The same tets inverted keep their quality, angles and sizes.
  m.cells = {{1, 0, 2, 3}, {4, 6, 5, 7}};
  EXPECT_NEAR(fp::elementQuality(m)[0], 1.0, 1e-12);
  EXPECT_NEAR(fp::elementMinAngle(m)[1], std::acos(1 / std::sqrt(3.0)), 1e-12);
}

TEST(ElementGeometry, DegenerateCellsGiveZero) {
  MeshData m;
  m.dimension = 2;
  m.nodes = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 0, 0}};
  m.cells = {{0, 1, 2, 0}, {0, 3, 1, 0}};
  for (double v : fp::elementQuality(m)) EXPECT_EQ(v, 0.0);
  for (double v : fp::elementMinAngle(m)) EXPECT_EQ(v, 0.0);
  for (double v : fp::elementMinAltitude(m)) EXPECT_EQ(v, 0.0);
}

TEST(MeshChecks, NamesOrderAndStatusText) {
  const std::vector<std::string> expected = {"orientation",
                                             "min_angle",
                                             "aspect_ratio",
                                             "interfaces_conforming",
                                             "boundary_closed",
                                             "boundary_simple",
                                             "impactor_clearance",
                                             "resolution_through_plies",
                                             "resolution_impact_zone",
                                             "cohesive_zone"};
  EXPECT_EQ(fp::checkNames(), expected);
  EXPECT_STREQ(fp::toString(CheckStatus::Pass), "pass");
  EXPECT_STREQ(fp::toString(CheckStatus::Warning), "warning");
  EXPECT_STREQ(fp::toString(CheckStatus::Fail), "fail");
}

TEST(MeshChecks, InconsistentMeshDataIsAnInternalError) {
  MeshData m = buildLaminate(LaminateSpec{});
  m.cell_ply.pop_back();
  EXPECT_THROW(fp::runMeshChecks(m, goodOptions()), fdem::InternalError);
  MeshData n = buildLaminate(LaminateSpec{});
  n.cells[3][1] = n.nodes.size();
  EXPECT_THROW(fp::runMeshChecks(n, goodOptions()), fdem::InternalError);
  EXPECT_THROW(fp::elementSize(n), fdem::InternalError);
}

// ---- 2D: the good laminate ---------------------------------------------------------------------
TEST(MeshChecks2D, GoodLaminatePassesEverything) {
  const MeshData m = buildLaminate(LaminateSpec{});
  const auto rs = fp::runMeshChecks(m, goodOptions());
  ASSERT_EQ(rs.size(), fp::checkNames().size());
  for (std::size_t i = 0; i < rs.size(); ++i) {
    EXPECT_EQ(rs[i].name, fp::checkNames()[i]);
    EXPECT_EQ(rs[i].status, CheckStatus::Pass) << dump(rs);
    EXPECT_FALSE(rs[i].downgraded);
  }
  EXPECT_FALSE(fp::anyFailed(rs));
  EXPECT_EQ(find(rs, "orientation").details["inverted"], 0);
  EXPECT_NEAR(find(rs, "min_angle").details["min_deg"].get<double>(), 45.0, 1e-9);
  const auto& closed = find(rs, "boundary_closed").details["bodies"];
  ASSERT_EQ(closed.size(), 2u);
  EXPECT_EQ(closed[0]["loops"], 1);
  EXPECT_EQ(closed[1]["loops"], 1);
  EXPECT_EQ(closed[0]["facets"], 2 * 40 + 2 * 6);
  const auto& itf = find(rs, "interfaces_conforming").details["interfaces"][0];
  EXPECT_EQ(itf["shared_facets"], 40);
  EXPECT_NEAR(itf["measure_upper"].get<double>(), 40 * kMm, 1e-12);
  EXPECT_NEAR(find(rs, "impactor_clearance").details["measured_gap"].get<double>(), 1 * kMm, 1e-12);
  const auto& plies = find(rs, "resolution_through_plies").details["plies"];
  const double edge = (2 + std::sqrt(2.0)) / 3 * kMm;
  EXPECT_NEAR(plies[0]["measured"].get<double>(), 4 * kMm / edge, 1e-9);
  EXPECT_NEAR(plies[1]["measured"].get<double>(), 2 * kMm / edge, 1e-9);
  EXPECT_NEAR(find(rs, "resolution_impact_zone").details["mean"].get<double>(), edge, 1e-12);
  EXPECT_NEAR(
      find(rs, "cohesive_zone").details["plies"][0]["elements_per_cohesive_zone"].get<double>(),
      3.6 * kMm / edge, 1e-9);
}

TEST(MeshChecks2D, NoImpactorAndNoZoneAreNotChecked) {
  LaminateSpec s;
  s.impactor = false;
  const MeshData m = buildLaminate(s);
  CheckOptions o = goodOptions();
  o.impact_zone.reset();
  const auto rs = fp::runMeshChecks(m, o);
  EXPECT_EQ(withStatus(rs, CheckStatus::Pass).size(), rs.size()) << dump(rs);
  EXPECT_EQ(find(rs, "impactor_clearance").message, "no impactor");
  EXPECT_EQ(find(rs, "resolution_impact_zone").message, "no impact zone");
}

// ---- 2D: broken variants
// -------------------------------------------------------------------------
TEST(MeshChecks2D, InvertedElementFailsOrientationOnly) {
  MeshData m = buildLaminate(LaminateSpec{});
  std::swap(m.cells[17][0], m.cells[17][1]);
  const auto rs = fp::runMeshChecks(m, goodOptions());
  EXPECT_EQ(withStatus(rs, CheckStatus::Fail), Names{"orientation"}) << dump(rs);
  const auto& r = find(rs, "orientation");
  EXPECT_EQ(r.details["inverted"], 1);
  EXPECT_EQ(r.details["degenerate"], 0);
  EXPECT_EQ(r.details["first"][0]["cell"], 17);
  EXPECT_EQ(r.details["first"][0]["tag"], m.cell_tags[17]);
  EXPECT_NE(r.message.find("cell 17"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("ply 1"), std::string::npos) << r.message;
  EXPECT_TRUE(fp::anyFailed(rs));
}

TEST(MeshChecks2D, DegenerateElementFailsOrientationAngleAndAspect) {
  MeshData m = buildLaminate(LaminateSpec{});
  // Node (0, 4 mm) moved onto the middle of the edge (1, 4)-(1, 5) mm of its own cell.
  const std::size_t n = nearestNode(m, 0.0, 4 * kMm);
  const auto& r = m.nodes[nearestNode(m, 1 * kMm, 4 * kMm)];
  const auto& tr = m.nodes[nearestNode(m, 1 * kMm, 5 * kMm)];
  m.nodes[n] = {r[0], 0.5 * (r[1] + tr[1]), 0.0};
  const auto rs = fp::runMeshChecks(m, goodOptions());
  EXPECT_EQ(withStatus(rs, CheckStatus::Fail), (Names{"orientation", "min_angle", "aspect_ratio"}))
      << dump(rs);
  EXPECT_EQ(find(rs, "orientation").details["degenerate"], 1);
  EXPECT_EQ(find(rs, "orientation").details["inverted"], 0);
  EXPECT_EQ(find(rs, "aspect_ratio").details["max"], nullptr);
  EXPECT_EQ(find(rs, "aspect_ratio").details["degenerate"], 1);
}

TEST(MeshChecks2D, SliverWarnsThenFails) {
  for (double angle : {10.0, 3.0}) {
    MeshData m = buildLaminate(LaminateSpec{});
    const std::size_t n = nearestNode(m, 0.0, 4 * kMm);
    const double eps = 0.5 * kMm * std::tan(angle * kDeg);
    m.nodes[n] = {1 * kMm - eps, 4.5 * kMm, 0.0};
    CheckOptions o = goodOptions();
    const auto rs = fp::runMeshChecks(m, o);
    const auto& a = find(rs, "min_angle");
    EXPECT_NEAR(a.details["min_deg"].get<double>(), angle, 1e-6);
    if (angle > 5.0) {
      EXPECT_EQ(withStatus(rs, CheckStatus::Fail), Names{}) << dump(rs);
      EXPECT_EQ(withStatus(rs, CheckStatus::Warning), (Names{"min_angle", "aspect_ratio"}))
          << dump(rs);
      // The sliver and its neighbour below, whose angle at (0, 3) mm narrows to 14 deg.
      EXPECT_EQ(a.details["below_warning"], 2);
      EXPECT_EQ(a.details["below_error"], 0);
    } else {
      EXPECT_EQ(withStatus(rs, CheckStatus::Fail), (Names{"min_angle", "aspect_ratio"}))
          << dump(rs);
      // With a looser aspect-ratio limit only the angle fails.
      o.aspect_ratio_error = 1e6;
      const auto rs2 = fp::runMeshChecks(m, o);
      EXPECT_EQ(withStatus(rs2, CheckStatus::Fail), Names{"min_angle"}) << dump(rs2);
      EXPECT_EQ(find(rs2, "aspect_ratio").status, CheckStatus::Warning);
    }
  }
}

TEST(MeshChecks2D, DuplicateInterfaceNodesAreDiagnosed) {
  LaminateSpec s;
  s.share_interfaces = false;
  const MeshData m = buildLaminate(s);
  const auto rs = fp::runMeshChecks(m, goodOptions());
  // The laminate's boundary then runs twice along the interface: it touches itself.
  EXPECT_EQ(withStatus(rs, CheckStatus::Fail), (Names{"interfaces_conforming", "boundary_simple"}))
      << dump(rs);
  const auto& itf = find(rs, "interfaces_conforming").details["interfaces"][0];
  EXPECT_FALSE(itf["conforming"].get<bool>());
  EXPECT_EQ(itf["shared_facets"], 0);
  EXPECT_EQ(itf["duplicate_nodes"], 41);
  EXPECT_EQ(itf["hanging_nodes"], 0);
  EXPECT_EQ(itf["overlapping_cell_pairs"], 0);
  EXPECT_EQ(itf["problems"], nlohmann::json({"duplicate nodes"}));
  EXPECT_NE(find(rs, "interfaces_conforming").message.find("duplicate nodes"), std::string::npos);
  // Each ply is closed on its own.
  EXPECT_EQ(find(rs, "boundary_closed").details["bodies"][0]["loops"], 2);
}

TEST(MeshChecks2D, HangingInterfaceNodesAreDiagnosed) {
  LaminateSpec s;
  s.columns = {20, 40};  // the top ply twice as coarse: every other lower node hangs
  const MeshData m = buildLaminate(s);
  CheckOptions o = goodOptions();
  o.min_elements_through_ply = {2, 1};
  o.impact_zone.reset();
  o.cohesive_zone_length.clear();
  const auto rs = fp::runMeshChecks(m, o);
  EXPECT_EQ(withStatus(rs, CheckStatus::Fail),
            (Names{"interfaces_conforming", "boundary_closed", "boundary_simple"}))
      << dump(rs);
  const auto& itf = find(rs, "interfaces_conforming").details["interfaces"][0];
  EXPECT_EQ(itf["hanging_nodes"], 20);
  EXPECT_EQ(itf["duplicate_nodes"], 0);
  EXPECT_EQ(itf["problems"], nlohmann::json({"hanging node"}));
  EXPECT_NEAR(itf["measure_upper"].get<double>(), itf["measure_lower"].get<double>(), 1e-15);
  EXPECT_NE(find(rs, "interfaces_conforming").message.find("hanging"), std::string::npos);
}

TEST(MeshChecks2D, GapBetweenPliesIsDiagnosed) {
  LaminateSpec s;
  s.shift = {0.0, -0.1 * kMm};
  const MeshData m = buildLaminate(s);
  const auto rs = fp::runMeshChecks(m, goodOptions());
  EXPECT_EQ(withStatus(rs, CheckStatus::Fail), Names{"interfaces_conforming"}) << dump(rs);
  const auto& itf = find(rs, "interfaces_conforming").details["interfaces"][0];
  EXPECT_EQ(itf["facets_lower"], 0);
  EXPECT_EQ(itf["near_facets_lower"], 40);
  EXPECT_EQ(itf["problems"], nlohmann::json({"gap"}));
}

TEST(MeshChecks2D, OverlappingPliesAreDiagnosed) {
  LaminateSpec s;
  s.shift = {-0.1 * kMm, 0.0};
  const MeshData m = buildLaminate(s);
  CheckOptions o = goodOptions();
  o.impactor_gap.reset();  // the top moved too
  const auto rs = fp::runMeshChecks(m, o);
  EXPECT_EQ(withStatus(rs, CheckStatus::Fail), (Names{"interfaces_conforming", "boundary_simple"}))
      << dump(rs);
  const auto& itf = find(rs, "interfaces_conforming").details["interfaces"][0];
  EXPECT_GT(itf["overlapping_cell_pairs"].get<int>(), 40);
  const auto problems = itf["problems"].get<std::vector<std::string>>();
  EXPECT_NE(std::find(problems.begin(), problems.end(), "overlap"), problems.end());
  EXPECT_NE(std::find(problems.begin(), problems.end(), "gap"), problems.end());
}

TEST(MeshChecks2D, PinchedHoleFailsBoundaryClosedOnly) {
  MeshData m = buildLaminate(LaminateSpec{});
  // Two quads touching at the corner (1, 4) mm removed: the hole's boundary pinches there.
  auto a = cellsWithCentroidIn(m, 0, 1 * kMm, 3 * kMm, 4 * kMm);
  auto b = cellsWithCentroidIn(m, 1 * kMm, 2 * kMm, 4 * kMm, 5 * kMm);
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(b.size(), 2u);
  a.insert(a.end(), b.begin(), b.end());
  removeCells(m, a);
  const auto rs = fp::runMeshChecks(m, goodOptions());
  EXPECT_EQ(withStatus(rs, CheckStatus::Fail), Names{"boundary_closed"}) << dump(rs);
  const auto& body = find(rs, "boundary_closed").details["bodies"][0];
  EXPECT_EQ(body["bad_vertices"], 1);
  EXPECT_EQ(body["first_bad_vertices"][0]["node"], nearestNode(m, 1 * kMm, 4 * kMm));
  EXPECT_EQ(body["first_bad_vertices"][0]["boundary_edges"], 4);
}

TEST(MeshChecks2D, SelfTouchingBoundaryFailsBoundarySimpleOnly) {
  MeshData m = buildLaminate(LaminateSpec{});
  auto a = cellsWithCentroidIn(m, 0, 1 * kMm, 3 * kMm, 4 * kMm);
  auto b = cellsWithCentroidIn(m, 1 * kMm, 2 * kMm, 4 * kMm, 5 * kMm);
  const auto nw = cellsWithCentroidIn(m, 0, 1 * kMm, 4 * kMm, 5 * kMm);
  // The corner node gets a twin in the cells of the north-west quad: the hole's boundary runs
  // through two nodes at one place.
  const std::size_t corner = nearestNode(m, 1 * kMm, 4 * kMm);
  m.nodes.push_back(m.nodes[corner]);
  m.node_tags.push_back(99999);
  for (std::size_t c : nw)
    for (auto& n : m.cells[c])
      if (n == corner) n = m.nodes.size() - 1;
  a.insert(a.end(), b.begin(), b.end());
  removeCells(m, a);
  const auto rs = fp::runMeshChecks(m, goodOptions());
  EXPECT_EQ(withStatus(rs, CheckStatus::Fail), Names{"boundary_simple"}) << dump(rs);
  EXPECT_EQ(find(rs, "boundary_closed").details["bodies"][0]["loops"], 2);
  EXPECT_EQ(find(rs, "boundary_simple").details["bodies"][0]["intersecting_pairs"], 4);
}

TEST(MeshChecks2D, ImpactorInsideTheLaminateOverlaps) {
  LaminateSpec s;
  s.impactor_shift = -1.5 * kMm;  // 0.5 mm into the top ply
  const MeshData m = buildLaminate(s);
  const auto rs = fp::runMeshChecks(m, goodOptions());
  EXPECT_EQ(withStatus(rs, CheckStatus::Fail), Names{"impactor_clearance"}) << dump(rs);
  const auto& r = find(rs, "impactor_clearance");
  EXPECT_NE(r.message.find("impactor overlaps the laminate"), std::string::npos) << r.message;
  EXPECT_GT(r.details["overlapping_cells"].get<int>(), 0);
  EXPECT_GT(r.details["overlapped_cells"].get<int>(), 0);
  // Without an asked gap the overlap still fails.
  CheckOptions o = goodOptions();
  o.impactor_gap.reset();
  EXPECT_EQ(find(fp::runMeshChecks(m, o), "impactor_clearance").status, CheckStatus::Fail);
}

TEST(MeshChecks2D, ImpactorTouchingIsNoOverlap) {
  LaminateSpec s;
  s.gap = 0.0;
  const MeshData m = buildLaminate(s);
  CheckOptions o = goodOptions();
  o.impactor_gap = 0.0;
  const auto r = find(fp::runMeshChecks(m, o), "impactor_clearance");
  EXPECT_EQ(r.status, CheckStatus::Pass) << r.message;
  EXPECT_EQ(r.details["overlapping_cells"], 0);
}

TEST(MeshChecks2D, WrongGapFailsWithinToleranceItPasses) {
  const MeshData m = buildLaminate(LaminateSpec{});
  CheckOptions o = goodOptions();
  o.impactor_gap = 2 * kMm;
  auto rs = fp::runMeshChecks(m, o);
  EXPECT_EQ(withStatus(rs, CheckStatus::Fail), Names{"impactor_clearance"}) << dump(rs);
  EXPECT_NEAR(find(rs, "impactor_clearance").details["asked_gap"].get<double>(), 2 * kMm, 1e-15);
  o.impactor_gap = 1.04 * kMm;
  EXPECT_EQ(find(fp::runMeshChecks(m, o), "impactor_clearance").status, CheckStatus::Pass);
  o.impactor_gap = 1.06 * kMm;
  EXPECT_EQ(find(fp::runMeshChecks(m, o), "impactor_clearance").status, CheckStatus::Fail);
  o.impactor_gap.reset();
  const auto r = find(fp::runMeshChecks(m, o), "impactor_clearance");
  EXPECT_EQ(r.status, CheckStatus::Pass);
  EXPECT_EQ(r.details["asked_gap"], nullptr);
  EXPECT_NEAR(r.details["measured_gap"].get<double>(), 1 * kMm, 1e-12);
}

TEST(MeshChecks2D, TooFewElementsThroughAPly) {
  const MeshData m = buildLaminate(LaminateSpec{});
  CheckOptions o = goodOptions();
  o.min_elements_through_ply = {4, 0};  // 4 rows of right triangles measure 3.5
  const auto rs = fp::runMeshChecks(m, o);
  EXPECT_EQ(withStatus(rs, CheckStatus::Fail), Names{"resolution_through_plies"}) << dump(rs);
  const auto& plies = find(rs, "resolution_through_plies").details["plies"];
  ASSERT_EQ(plies.size(), 1u);
  EXPECT_EQ(plies[0]["asked"], 4);
  EXPECT_LT(plies[0]["measured"].get<double>(), 4.0);
}

TEST(MeshChecks2D, CoarseImpactZone) {
  const MeshData m = buildLaminate(LaminateSpec{});
  CheckOptions o = goodOptions();
  o.impact_zone->element_size = 0.8 * kMm;  // limit 1.0 mm < 1.14 mm measured
  o.cohesive_zone_length.clear();
  const auto rs = fp::runMeshChecks(m, o);
  EXPECT_EQ(withStatus(rs, CheckStatus::Fail), Names{"resolution_impact_zone"}) << dump(rs);
  const auto& d = find(rs, "resolution_impact_zone").details;
  EXPECT_GT(d["cells"].get<int>(), 0);
  EXPECT_NEAR(d["max"].get<double>(), (2 + std::sqrt(2.0)) / 3 * kMm, 1e-12);
}

TEST(MeshChecks2D, UnresolvedCohesiveZoneOnlyWarns) {
  const MeshData m = buildLaminate(LaminateSpec{});
  CheckOptions o = goodOptions();
  o.cohesive_zone_length = {0.28 * kMm, 0.0};
  const auto rs = fp::runMeshChecks(m, o);
  EXPECT_FALSE(fp::anyFailed(rs)) << dump(rs);
  EXPECT_EQ(withStatus(rs, CheckStatus::Warning), Names{"cohesive_zone"}) << dump(rs);
  const auto& p = find(rs, "cohesive_zone").details["plies"][0];
  EXPECT_NEAR(p["elements_per_cohesive_zone"].get<double>(), 0.28 / ((2 + std::sqrt(2.0)) / 3),
              1e-9);
  EXPECT_FALSE(p["resolved"].get<bool>());
  EXPECT_EQ(p["region"], "impact_zone");
}

TEST(MeshChecks2D, DowngradeTurnsAFailureIntoAWarning) {
  MeshData m = buildLaminate(LaminateSpec{});
  std::swap(m.cells[17][0], m.cells[17][1]);
  CheckOptions o = goodOptions();
  o.downgrade = {"orientation", "min_angle"};  // min_angle passes: nothing to downgrade
  const auto rs = fp::runMeshChecks(m, o);
  EXPECT_FALSE(fp::anyFailed(rs)) << dump(rs);
  const auto& r = find(rs, "orientation");
  EXPECT_EQ(r.status, CheckStatus::Warning);
  EXPECT_TRUE(r.downgraded);
  EXPECT_NE(r.message.find("(downgraded by mesh.checks.downgrade)"), std::string::npos);
  EXPECT_EQ(find(rs, "min_angle").status, CheckStatus::Pass);
  EXPECT_FALSE(find(rs, "min_angle").downgraded);
  // Warnings are not "downgraded".
  o.downgrade = {"cohesive_zone"};
  o.cohesive_zone_length = {0.28 * kMm, 0.0};
  const CheckResult c = find(fp::runMeshChecks(buildLaminate(LaminateSpec{}), o), "cohesive_zone");
  EXPECT_EQ(c.status, CheckStatus::Warning);
  EXPECT_FALSE(c.downgraded);
}

// ---- 3D
// ------------------------------------------------------------------------------------------
TEST(MeshChecks3D, GoodBoxPassesEverything) {
  const MeshData m = buildLaminate(spec3d());
  ASSERT_EQ(m.cells.size(), 6u * 6 * 6 * 4 + 1);
  const auto rs = fp::runMeshChecks(m, goodOptions(3));
  EXPECT_EQ(withStatus(rs, CheckStatus::Pass).size(), rs.size()) << dump(rs);
  EXPECT_NEAR(find(rs, "min_angle").details["min_deg"].get<double>(), 45.0, 1e-9);
  const auto& itf = find(rs, "interfaces_conforming").details["interfaces"][0];
  EXPECT_EQ(itf["shared_facets"], 2 * 36);
  EXPECT_NEAR(itf["measure_upper"].get<double>(), 36 * kMm * kMm, 1e-15);
  const auto& closed = find(rs, "boundary_closed").details["bodies"];
  EXPECT_EQ(closed[0]["shells"], 1);
  EXPECT_EQ(closed[0]["open_edges"], 0);
  EXPECT_EQ(closed[1]["facets"], 4);
  EXPECT_NEAR(find(rs, "impactor_clearance").details["measured_gap"].get<double>(), 1 * kMm, 1e-12);
  const double edge = (3 + 2 * std::sqrt(2.0) + std::sqrt(3.0)) / 6 * kMm;
  EXPECT_NEAR(find(rs, "resolution_through_plies").details["plies"][0]["measured"].get<double>(),
              2 * kMm / edge, 1e-9);
}

TEST(MeshChecks3D, InvertedTetFailsOrientationOnly) {
  MeshData m = buildLaminate(spec3d());
  std::swap(m.cells[100][1], m.cells[100][2]);
  const auto rs = fp::runMeshChecks(m, goodOptions(3));
  EXPECT_EQ(withStatus(rs, CheckStatus::Fail), Names{"orientation"}) << dump(rs);
  EXPECT_EQ(find(rs, "orientation").details["inverted"], 1);
}

TEST(MeshChecks3D, FinOnAnEdgeIsNotWatertight) {
  MeshData m = buildLaminate(spec3d());
  // A tet on the top face's edge (-3, -3, 4)-(-2, -3, 4) mm, touching the box along it only.
  const std::size_t a = nearestNode(m, -3 * kMm, -3 * kMm, 4 * kMm);
  const std::size_t b = nearestNode(m, -2 * kMm, -3 * kMm, 4 * kMm);
  m.nodes.push_back({-2.5 * kMm, -3.5 * kMm, 5 * kMm});
  m.nodes.push_back({-2.5 * kMm, -2.5 * kMm, 5 * kMm});
  m.node_tags.push_back(1);
  m.node_tags.push_back(2);
  std::array<std::size_t, 4> t = {a, b, m.nodes.size() - 2, m.nodes.size() - 1};
  if (det3(m.nodes[t[0]], m.nodes[t[1]], m.nodes[t[2]], m.nodes[t[3]]) < 0) std::swap(t[2], t[3]);
  m.cells.push_back(t);
  m.cell_body.push_back(0);
  m.cell_ply.push_back(0);
  m.cell_tags.push_back(1);
  m.cell_fracture.push_back(0);
  const auto rs = fp::runMeshChecks(m, goodOptions(3));
  EXPECT_EQ(withStatus(rs, CheckStatus::Fail), Names{"boundary_closed"}) << dump(rs);
  const auto& body = find(rs, "boundary_closed").details["bodies"][0];
  EXPECT_EQ(body["open_edges"], 1);
  EXPECT_EQ(body["first_open_edges"][0]["boundary_triangles"], 4);
}

TEST(MeshChecks3D, FacetSharedByThreeCellsIsNotWatertight) {
  MeshData m = buildLaminate(spec3d());
  // A copy of a top tet: its facets are now used by two or three cells.
  const auto copy = m.cells[m.cells.size() - 2];
  m.cells.push_back(copy);
  m.cell_body.push_back(0);
  m.cell_ply.push_back(0);
  m.cell_tags.push_back(1);
  m.cell_fracture.push_back(0);
  const auto rs = fp::runMeshChecks(m, goodOptions(3));
  EXPECT_EQ(find(rs, "boundary_closed").status, CheckStatus::Fail) << dump(rs);
}

TEST(MeshChecks3D, DuplicateInterfaceNodes) {
  LaminateSpec s = spec3d();
  s.share_interfaces = false;
  const MeshData m = buildLaminate(s);
  const auto rs = fp::runMeshChecks(m, goodOptions(3));
  EXPECT_EQ(withStatus(rs, CheckStatus::Fail), (Names{"interfaces_conforming", "boundary_simple"}))
      << dump(rs);
  const auto& itf = find(rs, "interfaces_conforming").details["interfaces"][0];
  EXPECT_EQ(itf["duplicate_nodes"], 49);
  EXPECT_EQ(itf["hanging_nodes"], 0);
  EXPECT_EQ(itf["overlapping_cell_pairs"], 0);
}

TEST(MeshChecks3D, HangingInterfaceNodes) {
  LaminateSpec s = spec3d();
  s.columns = {3, 6};
  const MeshData m = buildLaminate(s);
  CheckOptions o = goodOptions(3);
  o.impact_zone.reset();
  const auto rs = fp::runMeshChecks(m, o);
  EXPECT_EQ(find(rs, "interfaces_conforming").status, CheckStatus::Fail) << dump(rs);
  const auto& itf = find(rs, "interfaces_conforming").details["interfaces"][0];
  // 7 x 7 lower nodes on the plane, 4 x 4 of them shared with the coarse upper ply.
  EXPECT_EQ(itf["hanging_nodes"], 49 - 16);
  EXPECT_EQ(itf["duplicate_nodes"], 0);
  EXPECT_EQ(find(rs, "boundary_simple").status, CheckStatus::Fail);
}

TEST(MeshChecks3D, ImpactorInsideTheLaminateOverlaps) {
  LaminateSpec s = spec3d();
  s.impactor_shift = -1.5 * kMm;
  const MeshData m = buildLaminate(s);
  const auto rs = fp::runMeshChecks(m, goodOptions(3));
  EXPECT_EQ(withStatus(rs, CheckStatus::Fail), Names{"impactor_clearance"}) << dump(rs);
  EXPECT_GT(find(rs, "impactor_clearance").details["overlapped_cells"].get<int>(), 0);
}
