// Laminate geometry and meshing with the gmsh API. A rectangular laminate is built as a grid of
// boxes (rectangles in 2D) cut at ply interfaces, fracture-zone edges and support lines, a
// circular one as stacked discs (quarter discs) cut by cylinders at its support rings; both are
// fragmented so that every interface is conforming; 3D radius zones are cylinders fragmented in.
#include "fdem/preprocess/mesher.hpp"

#include <fmt/format.h>
#include <gmsh.h>
#include <omp.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <unordered_map>

#include "fdem/common/mesh_estimate.hpp"
#include "fdem/preprocess/checks.hpp"

namespace fdem::preprocess {
namespace {

using DimTag = std::pair<int, int>;
using DimTags = std::vector<DimTag>;
using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// gmsh holds one global state per process and resets OpenMP to one thread on initialize():
// this scope owns that state and gives the thread count back.
class GmshSession {
 public:
  explicit GmshSession(int threads) : saved_threads_(omp_get_max_threads()) {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.NumThreads", threads);
    gmsh::option::setNumber("Mesh.MaxNumThreads1D", threads);
    gmsh::option::setNumber("Mesh.MaxNumThreads2D", threads);
    gmsh::option::setNumber("Mesh.MaxNumThreads3D", threads);
    gmsh::logger::start();
  }
  ~GmshSession() {
    gmsh::logger::stop();
    gmsh::finalize();
    omp_set_num_threads(saved_threads_);
  }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;

  // The last few gmsh error/warning lines, for messages.
  static std::string lastMessages() {
    std::vector<std::string> log;
    gmsh::logger::get(log);
    std::string out;
    const std::size_t first = log.size() > 5 ? log.size() - 5 : 0;
    for (std::size_t i = first; i < log.size(); ++i) {
      if (log[i].find("Error") != std::string::npos || log[i].find("Warning") != std::string::npos)
        out += "\n  gmsh: " + log[i];
    }
    return out;
  }

 private:
  int saved_threads_;
};

struct Box3 {
  double lo[3];
  double hi[3];
};

Box3 boundingBox(const DimTag& e) {
  Box3 b{};
  gmsh::model::getBoundingBox(e.first, e.second, b.lo[0], b.lo[1], b.lo[2], b.hi[0], b.hi[1],
                              b.hi[2]);
  return b;
}

// Entities of dimension `dim` lying entirely within the box [lo - tol, hi + tol].
DimTags entitiesIn(int dim, std::array<double, 3> lo, std::array<double, 3> hi, double tol) {
  DimTags out;
  gmsh::model::getEntitiesInBoundingBox(lo[0] - tol, lo[1] - tol, lo[2] - tol, hi[0] + tol,
                                        hi[1] + tol, hi[2] + tol, out, dim);
  return out;
}

std::vector<int> tagsOf(const DimTags& dt) {
  std::vector<int> tags;
  for (const auto& [d, t] : dt) tags.push_back(t);
  std::sort(tags.begin(), tags.end());
  tags.erase(std::unique(tags.begin(), tags.end()), tags.end());
  return tags;
}

void addGroup(int dim, const std::vector<int>& tags, const std::string& name,
              std::map<std::string, std::pair<int, std::vector<int>>>& groups) {
  if (tags.empty()) return;
  const int tag = gmsh::model::addPhysicalGroup(dim, tags);
  gmsh::model::setPhysicalName(dim, tag, name);
  groups[name] = {dim, tags};
}

// The piece of the model each top-dimensional entity belongs to.
struct EntityRole {
  int body = 0;
  int ply = -1;
  bool fracture = false;
};

// Sorted, de-duplicated cut positions within [lo, hi].
std::vector<double> cutsWithin(std::vector<double> cuts, double lo, double hi, double tol) {
  cuts.push_back(lo);
  cuts.push_back(hi);
  std::vector<double> kept;
  for (double c : cuts) {
    if (c >= lo - tol && c <= hi + tol) kept.push_back(std::clamp(c, lo, hi));
  }
  std::sort(kept.begin(), kept.end());
  std::vector<double> out;
  for (double c : kept) {
    if (out.empty() || c - out.back() > tol) out.push_back(c);
  }
  out.back() = hi;
  return out;
}

class LaminateBuilder {
 public:
  explicit LaminateBuilder(const Scene& scene)
      : scene_(scene),
        g_(scene.geometry),
        is3d_(g_.dimension == SpatialDimension::Three),
        dim_(is3d_ ? 3 : 2),
        height_(g_.totalThickness()),
        circular_(g_.circular()),
        radius_(0.5 * g_.diameter) {
    x_lo_ = g_.symmetry == Symmetry::None ? -0.5 * g_.span : 0.0;
    x_hi_ = 0.5 * g_.span;
    y_lo_ = g_.symmetry == Symmetry::Quarter ? 0.0 : -0.5 * g_.width;
    y_hi_ = 0.5 * g_.width;
    // OpenCASCADE pads bounding boxes by 1e-7 m: entity selection by box needs a tolerance above
    // that, and well below any feature of a laminate (plies are 0.1 mm or more).
    tol_ = std::max(1e-6 * std::min(g_.span, minPlyThickness()), 1e-6);
  }

  MeshData build(const std::filesystem::path& msh_path, MeshingTimings& timings) {
    auto t0 = Clock::now();
    gmsh::model::add(scene_.name.empty() ? "fdem" : scene_.name);
    buildGeometry();
    definePhysicalGroups();
    defineSizeFields();
    timings.geometry = seconds(t0);

    t0 = Clock::now();
    gmsh::option::setNumber("Mesh.Algorithm", algorithmNumber());
    gmsh::option::setNumber("Mesh.Algorithm3D", 1);  // Delaunay: deterministic, one thread
    gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
    gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
    gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
    gmsh::option::setNumber("Mesh.MeshSizeMax", sizeScale() * scene_.mesh.element_size);
    gmsh::option::setNumber("Mesh.RandomSeed", 1);
    try {
      gmsh::model::mesh::generate(dim_);
      if (is3d_) {
        // Delaunay leaves a few slivers (dihedral angles near 1 deg) that would set the explicit
        // time step; gmsh's optimizer, node relocation and a second optimizer pass remove them
        // (this gmsh is built without Netgen's optimizer).
        gmsh::model::mesh::optimize("", false, 3);
        gmsh::model::mesh::optimize("Relocate3D", false, 3);
        gmsh::model::mesh::optimize("", false, 3);
      }
    } catch (const std::string& e) {
      throw InputError(InputLocation{scene_.file, "mesh", 0, 0}, "",
                       "a geometry gmsh can mesh at these sizes; gmsh stopped: " + e +
                           GmshSession::lastMessages());
    }
    timings.meshing = seconds(t0);

    t0 = Clock::now();
    MeshData mesh = extract();
    gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
    gmsh::option::setNumber("Mesh.Binary", 0);
    gmsh::option::setNumber("Mesh.SaveAll", 0);
    gmsh::write(msh_path.string());
    timings.extraction = seconds(t0);
    return mesh;
  }

 private:
  double minPlyThickness() const {
    double t = g_.plies.front().thickness;
    for (const Ply& p : g_.plies) t = std::min(t, p.thickness);
    return t;
  }

  int algorithmNumber() const {
    if (scene_.mesh.algorithm == "delaunay") return 5;
    if (scene_.mesh.algorithm == "meshadapt") return 1;
    return 6;  // frontal-Delaunay
  }

  double x0() const { return scene_.impactor.impact_point[0]; }
  double y0() const { return scene_.impactor.impact_point[1]; }

  // Whether fracture zone z covers ply i by name.
  bool zoneCoversPly(const FractureZone& z, std::size_t i) const {
    return z.plies.empty() ||
           std::find(z.plies.begin(), z.plies.end(), g_.plies[i].name) != z.plies.end();
  }

  // Pre-inserted joints need their zones cut into the geometry (their edge is where the joints
  // stop). On demand a zone only says which cells may crack, decided per cell by its centroid:
  // the mesh is then the same for any zone, and a zone's edge is not a line of the mesh a crack
  // could follow (docs/theory.md, "On-demand fracture").
  // 3D meshes still cut theirs (their cylinders), until the 3D solver.
  bool zonesCutGeometry() const {
    return is3d_ || scene_.solver.fracture_insertion == SolverSpec::Insertion::Intrinsic;
  }

  static constexpr std::size_t kNoZone = SIZE_MAX;  // a tool that is no fracture zone

  // A rectangular pane: each ply a row (2D) or grid (3D) of boxes cut at the fracture zones'
  // edges (2D), the support lines and the rubber strips' edges; the strips boxes of their own.
  void addRectangularPieces(DimTags& objects, std::vector<EntityRole>& object_roles, int& body) {
    // Cut positions along x (and y in 3D).
    std::vector<double> xcuts, ycuts;
    for (const FractureZone& z : scene_.mesh.fracture_zones) {
      if (z.radius && !is3d_ && zonesCutGeometry()) {
        xcuts.push_back(x0() - *z.radius);
        xcuts.push_back(x0() + *z.radius);
      }
    }
    for (const Support& s : g_.supports) {
      for (double p : s.positions) {
        if (s.type == SupportType::Simple) {
          xcuts.insert(xcuts.end(), {p, -p});
          if (is3d_) ycuts.insert(ycuts.end(), {supportY(s), -supportY(s)});
        } else if (s.type == SupportType::RubberStrip) {
          const double w = 0.5 * s.strip_width;
          xcuts.insert(xcuts.end(), {p - w, p + w, -p - w, -p + w});
        }
      }
    }
    const std::vector<double> xs = cutsWithin(xcuts, x_lo_, x_hi_, tol_);
    const std::vector<double> ys =
        is3d_ ? cutsWithin(ycuts, y_lo_, y_hi_, tol_) : std::vector<double>{0.0, 0.0};

    auto addCell = [&](double xa, double xb, double ya, double yb, double za, double zb,
                       EntityRole role) {
      int tag = is3d_ ? gmsh::model::occ::addBox(xa, ya, za, xb - xa, yb - ya, zb - za)
                      : gmsh::model::occ::addRectangle(xa, za, 0.0, xb - xa, zb - za);
      objects.emplace_back(dim_, tag);
      object_roles.push_back(role);
    };
    const std::size_t ny = is3d_ ? ys.size() - 1 : 1;
    for (std::size_t i = 0; i < g_.plies.size(); ++i) {
      const double za = g_.plyBottom(i), zb = g_.plyTop(i);
      for (std::size_t ix = 0; ix + 1 < xs.size(); ++ix) {
        for (std::size_t iy = 0; iy < ny; ++iy) {
          EntityRole role{0, static_cast<int>(i), false};
          const double xc = 0.5 * (xs[ix] + xs[ix + 1]);
          for (const FractureZone& z : scene_.mesh.fracture_zones) {
            if (!zoneCoversPly(z, i) || !zonesCutGeometry()) continue;
            if (!z.radius || (!is3d_ && std::abs(xc - x0()) < *z.radius)) role.fracture = true;
          }
          addCell(xs[ix], xs[ix + 1], is3d_ ? ys[iy] : 0.0, is3d_ ? ys[iy + 1] : 0.0, za, zb, role);
        }
      }
    }
    // Rubber strips: their own bodies, bonded to the face they support.
    for (std::size_t k = 0; k < g_.supports.size(); ++k) {
      const Support& s = g_.supports[k];
      if (s.type != SupportType::RubberStrip) continue;
      const double za = s.face == Face::Bottom ? -s.strip_thickness : height_;
      const double zb = s.face == Face::Bottom ? 0.0 : height_ + s.strip_thickness;
      std::set<double> centres;
      for (double p : s.positions) {
        for (double c : {p, -p}) {
          if (c - 0.5 * s.strip_width >= x_lo_ - tol_) centres.insert(c);
        }
      }
      for (double c : centres) {
        addCell(c - 0.5 * s.strip_width, c + 0.5 * s.strip_width, y_lo_, y_hi_, za, zb,
                EntityRole{body, -1, false});
      }
      support_body_[k] = body++;
    }
  }

  // The volume between radii inner (0: a full disc) and outer about the z axis, from za to zb,
  // cut to x, y >= 0 for a quarter model. The cut box reaches well past the disc, so that none of
  // its faces touches the cylinder (a tangent face makes OpenCASCADE's booleans fragile).
  DimTags annulus(double inner, double outer, double za, double zb) const {
    namespace occ = gmsh::model::occ;
    DimTags piece{{3, occ::addCylinder(0.0, 0.0, za, 0.0, 0.0, zb - za, outer)}};
    DimTags result;
    std::vector<DimTags> map;
    if (inner > 0.0) {
      occ::cut(piece, {{3, occ::addCylinder(0.0, 0.0, za, 0.0, 0.0, zb - za, inner)}}, result, map);
      piece = result;
    }
    if (g_.symmetry == Symmetry::Quarter) {
      const double h = zb - za;
      occ::intersect(piece, {{3, occ::addBox(0.0, 0.0, za - h, 2.0 * outer, 2.0 * outer, 3.0 * h)}},
                     result, map);
      piece = result;
    }
    return piece;
  }

  // A circular pane: each ply a disc (a quarter disc) of the pane's radius, stacked; rubber
  // strips annuli of their own under (or over) the face. The support rings' cuts are tools of
  // the fragment (ringRadii), as the fracture zones' cylinders are.
  void addCircularPieces(DimTags& objects, std::vector<EntityRole>& object_roles, int& body) {
    for (std::size_t i = 0; i < g_.plies.size(); ++i) {
      EntityRole role{0, static_cast<int>(i), false};
      for (const FractureZone& z : scene_.mesh.fracture_zones)
        if (zoneCoversPly(z, i) && !z.radius) role.fracture = true;
      for (const DimTag& piece : annulus(0.0, radius_, g_.plyBottom(i), g_.plyTop(i))) {
        objects.push_back(piece);
        object_roles.push_back(role);
      }
    }
    for (std::size_t k = 0; k < g_.supports.size(); ++k) {
      const Support& s = g_.supports[k];
      if (s.type != SupportType::RubberStrip) continue;
      const double za = s.face == Face::Bottom ? -s.strip_thickness : height_;
      const double zb = s.face == Face::Bottom ? 0.0 : height_ + s.strip_thickness;
      const double r = s.positions.front(), w = 0.5 * s.strip_width;
      for (const DimTag& piece : annulus(r - w, r + w, za, zb)) {
        objects.push_back(piece);
        object_roles.push_back(EntityRole{body, -1, false});
      }
      support_body_[k] = body++;
    }
  }

  // The radii of a circular pane's simple-support rings inside its rim (a ring at the rim is the
  // rim's own circle), each once.
  std::vector<double> ringRadii() const {
    std::vector<double> radii;
    if (!circular_) return radii;
    for (const Support& s : g_.supports) {
      if (s.type != SupportType::Simple) continue;
      const double r = s.positions.front();
      if (r >= radius_ - tol_) continue;
      if (std::none_of(radii.begin(), radii.end(),
                       [&](double q) { return std::abs(q - r) <= tol_; }))
        radii.push_back(r);
    }
    return radii;
  }

  // Whether every sampled point of entity (dim, tag) lies on the vertical cylinder of `radius`
  // about the z axis (and, for a curve, in the plane z = `z`): a ring of pinned nodes, the rim.
  // The points are spread over the entity's parameter range (a surface's 5 x 5, a curve's 9).
  bool onCylinder(int dim, int tag, double radius, std::optional<double> z = {}) const {
    std::vector<double> lo, hi;
    gmsh::model::getParametrizationBounds(dim, tag, lo, hi);
    if (static_cast<int>(lo.size()) != dim || static_cast<int>(hi.size()) != dim) return false;
    const int n = dim == 1 ? 9 : 5;
    std::vector<double> params;
    for (int a = 0; a < n; ++a) {
      const double u = lo[0] + (hi[0] - lo[0]) * a / (n - 1);
      if (dim == 1) {
        params.push_back(u);
        continue;
      }
      for (int b = 0; b < n; ++b) {
        params.push_back(u);
        params.push_back(lo[1] + (hi[1] - lo[1]) * b / (n - 1));
      }
    }
    std::vector<double> xyz;
    gmsh::model::getValue(dim, tag, params, xyz);
    for (std::size_t k = 0; k + 2 < xyz.size(); k += 3) {
      if (std::abs(std::hypot(xyz[k], xyz[k + 1]) - radius) > tol_) return false;
      if (z && std::abs(xyz[k + 2] - *z) > tol_) return false;
    }
    return !xyz.empty();
  }

  void buildGeometry() {
    DimTags objects;
    std::vector<EntityRole> object_roles;
    int body = 1;  // the laminate is body 0; rubber strips follow, then the impactor
    if (circular_) {
      addCircularPieces(objects, object_roles, body);
    } else {
      addRectangularPieces(objects, object_roles, body);
    }
    impactor_body_ = body;

    // The impact point is a geometric point, so the refinement is centred on a node.
    DimTags tools;
    const int impact_point = is3d_ ? gmsh::model::occ::addPoint(x0(), y0(), height_)
                                   : gmsh::model::occ::addPoint(x0(), height_, 0.0);
    tools.emplace_back(0, impact_point);
    std::vector<std::size_t> zone_of_tool = {kNoZone};
    if (is3d_ && zonesCutGeometry()) {
      for (std::size_t zi = 0; zi < scene_.mesh.fracture_zones.size(); ++zi) {
        const FractureZone& z = scene_.mesh.fracture_zones[zi];
        if (!z.radius) continue;
        tools.emplace_back(
            3, gmsh::model::occ::addCylinder(x0(), y0(), 0.0, 0.0, 0.0, height_, *z.radius));
        zone_of_tool.push_back(zi);
      }
    }
    // A circular pane's support rings are circles in its faces: a cylinder through the laminate
    // at each ring's radius cuts them there, as the grid's cut lines do for a rectangle.
    for (double r : ringRadii()) {
      tools.emplace_back(3, gmsh::model::occ::addCylinder(0.0, 0.0, 0.0, 0.0, 0.0, height_, r));
      zone_of_tool.push_back(kNoZone);
    }
    DimTags out;
    std::vector<DimTags> children;
    gmsh::model::occ::fragment(objects, tools, out, children);

    std::map<int, EntityRole> roles;  // tag of each top-dimensional piece of the laminate/strips
    for (std::size_t k = 0; k < objects.size(); ++k) {
      for (const DimTag& c : children[k]) {
        if (c.first == dim_) roles[c.second] = object_roles[k];
      }
    }
    DimTags outside;
    for (std::size_t t = 1; t < tools.size(); ++t) {
      for (const DimTag& c : children[objects.size() + t]) {
        auto it = roles.find(c.second);
        if (it == roles.end()) {
          outside.push_back(c);  // part of the cylinder beyond a symmetry plane
        } else if (zone_of_tool[t] != kNoZone && it->second.ply >= 0 &&
                   zoneCoversPly(scene_.mesh.fracture_zones[zone_of_tool[t]],
                                 static_cast<std::size_t>(it->second.ply))) {
          it->second.fracture = true;
        }
      }
    }
    // Two tools of one radius (a ring where a fracture zone ends) share their pieces: each piece
    // is removed once.
    std::sort(outside.begin(), outside.end());
    outside.erase(std::unique(outside.begin(), outside.end()), outside.end());
    if (!outside.empty()) gmsh::model::occ::remove(outside, true);

    // The impactor, cut by the symmetry planes.
    if (scene_.impactor.present) {
      const double r = scene_.impactor.radius;
      const double cz = height_ + scene_.impactor.gap + r;
      DimTag ball = is3d_ ? DimTag{3, gmsh::model::occ::addSphere(x0(), y0(), cz, r)}
                          : DimTag{2, gmsh::model::occ::addDisk(x0(), cz, 0.0, r, r)};
      if (g_.symmetry != Symmetry::None) {
        const double ylo = g_.symmetry == Symmetry::Quarter ? 0.0 : -2.0 * r;
        DimTag keep =
            is3d_ ? DimTag{3, gmsh::model::occ::addBox(0.0, ylo, cz - 2 * r, 2 * r, 2 * r - ylo,
                                                       4 * r)}
                  : DimTag{2, gmsh::model::occ::addRectangle(0.0, cz - 2 * r, 0.0, 2 * r, 4 * r)};
        DimTags cut;
        std::vector<DimTags> cut_map;
        gmsh::model::occ::intersect({ball}, {keep}, cut, cut_map);
        ball = cut.front();
      }
      roles[ball.second] = EntityRole{impactor_body_, -1, false};
    }
    gmsh::model::occ::synchronize();
    roles_ = std::move(roles);
  }

  double supportY(const Support& s) const {
    // 3D simple supports form a rectangle |x| = positions[0], |y| = positions[1] (or positions[0]).
    return s.positions.size() > 1 ? s.positions[1] : s.positions[0];
  }

  std::vector<int> piecesWhere(const std::function<bool(const EntityRole&)>& pred) const {
    std::vector<int> tags;
    for (const auto& [tag, role] : roles_) {
      if (pred(role)) tags.push_back(tag);
    }
    return tags;
  }

  // Boundary entities (dimension dim_-1) of a set of pieces.
  std::set<int> boundaryOf(const std::vector<int>& pieces) const {
    DimTags in, out;
    for (int t : pieces) in.emplace_back(dim_, t);
    gmsh::model::getBoundary(in, out, false, false, false);
    std::set<int> tags;
    for (const auto& [d, t] : out) tags.insert(std::abs(t));
    return tags;
  }

  // Boundary entities of `pieces` lying in the plane coordinate[axis] = value.
  std::vector<int> boundaryInPlane(const std::vector<int>& pieces, int axis, double value) const {
    std::vector<int> tags;
    for (int t : boundaryOf(pieces)) {
      const Box3 b = boundingBox({dim_ - 1, t});
      if (std::abs(b.lo[axis] - value) < tol_ && std::abs(b.hi[axis] - value) < tol_)
        tags.push_back(t);
    }
    return tags;
  }

  int upAxis() const { return is3d_ ? 2 : 1; }

  // A support the scene asks for has entities in the model, or the mesher has a bug: said here,
  // not as a missing group when the solver reads the mesh.
  static void requireFound(const std::vector<int>& tags, const std::string& group,
                           const std::string& what) {
    if (tags.empty()) throw InternalError("mesher: group '" + group + "': " + what);
  }

  // gmsh's 3D Delaunay refinement stops with mean edge lengths about 1.4 times the size field,
  // while its 2D meshes match it: sizes sent to gmsh are scaled so that the measured mean edge
  // length is the size the scene asks for (checked by resolution_impact_zone).
  double sizeScale() const { return is3d_ ? 0.7 : 1.0; }

  void definePhysicalGroups() {
    auto& G = groups_;
    const int up = upAxis();
    std::vector<int> laminate;
    for (std::size_t i = 0; i < g_.plies.size(); ++i) {
      const int pi = static_cast<int>(i);
      auto ply = piecesWhere([pi](const EntityRole& r) { return r.ply == pi; });
      addGroup(dim_, ply, "ply_" + g_.plies[i].name, G);
      laminate.insert(laminate.end(), ply.begin(), ply.end());
    }
    addGroup(dim_, laminate, "laminate", G);
    addGroup(dim_, piecesWhere([](const EntityRole& r) { return r.fracture; }), "fracture_zone", G);
    for (std::size_t i = 0; i + 1 < g_.plies.size(); ++i) {
      const int a = static_cast<int>(i), b = a + 1;
      auto upper = boundaryOf(piecesWhere([a](const EntityRole& r) { return r.ply == a; }));
      auto lower = boundaryOf(piecesWhere([b](const EntityRole& r) { return r.ply == b; }));
      std::vector<int> shared;
      std::set_intersection(upper.begin(), upper.end(), lower.begin(), lower.end(),
                            std::back_inserter(shared));
      addGroup(dim_ - 1, shared,
               fmt::format("interface_{}_{}", g_.plies[i].name, g_.plies[i + 1].name), G);
    }
    auto top_ply = piecesWhere([](const EntityRole& r) { return r.ply == 0; });
    auto bottom_ply = piecesWhere(
        [this](const EntityRole& r) { return r.ply == static_cast<int>(g_.plies.size()) - 1; });
    addGroup(dim_ - 1, boundaryInPlane(top_ply, up, height_), "top_face", G);
    addGroup(dim_ - 1, boundaryInPlane(bottom_ply, up, 0.0), "bottom_face", G);
    // The impact surface: the top face within the impact zone (the whole top face without one).
    {
      std::vector<int> impact;
      const double reach = scene_.mesh.impact_zone ? scene_.mesh.impact_zone->radius : INFINITY;
      for (int t : boundaryInPlane(top_ply, up, height_)) {
        const Box3 b = boundingBox({dim_ - 1, t});
        const double cx = 0.5 * (b.lo[0] + b.hi[0]) - x0();
        const double cy = is3d_ ? 0.5 * (b.lo[1] + b.hi[1]) - y0() : 0.0;
        if (std::hypot(cx, cy) <= reach || (b.lo[0] <= x0() + tol_ && b.hi[0] >= x0() - tol_))
          impact.push_back(t);
      }
      addGroup(dim_ - 1, impact, "impact_surface", G);
    }
    DimTags point = entitiesIn(0, {x0(), is3d_ ? y0() : height_, is3d_ ? height_ : 0.0},
                               {x0(), is3d_ ? y0() : height_, is3d_ ? height_ : 0.0}, tol_);
    addGroup(0, tagsOf(point), "impact_point", G);

    for (std::size_t k = 0; k < g_.supports.size(); ++k) {
      const Support& s = g_.supports[k];
      const std::string name = "support_" + s.name;
      const double face_z = s.face == Face::Bottom ? 0.0 : height_;
      if (s.type == SupportType::Simple) {
        std::vector<int> tags;
        if (!is3d_) {
          for (double p : s.positions) {
            for (double x : {p, -p}) {
              auto found = tagsOf(entitiesIn(0, {x, face_z, 0.0}, {x, face_z, 0.0}, tol_));
              tags.insert(tags.end(), found.begin(), found.end());
            }
          }
          std::sort(tags.begin(), tags.end());
          tags.erase(std::unique(tags.begin(), tags.end()), tags.end());
          addGroup(0, tags, name, G);
        } else if (circular_) {
          // The ring's arcs in the face: every curve of the face that lies on its circle.
          const double r = s.positions.front();
          for (int t : tagsOf(entitiesIn(1, {-r, -r, face_z}, {r, r, face_z}, tol_)))
            if (onCylinder(1, t, r, face_z)) tags.push_back(t);
          requireFound(tags, name, fmt::format("no curve of the face at radius {} m", r));
          addGroup(1, tags, name, G);
        } else {
          const double px = s.positions[0], py = supportY(s);
          for (double x : {px, -px}) {
            auto found = tagsOf(entitiesIn(1, {x, -py, face_z}, {x, py, face_z}, tol_));
            tags.insert(tags.end(), found.begin(), found.end());
          }
          for (double y : {py, -py}) {
            auto found = tagsOf(entitiesIn(1, {-px, y, face_z}, {px, y, face_z}, tol_));
            tags.insert(tags.end(), found.begin(), found.end());
          }
          std::sort(tags.begin(), tags.end());
          tags.erase(std::unique(tags.begin(), tags.end()), tags.end());
          addGroup(1, tags, name, G);
        }
      } else if (s.type == SupportType::Clamped) {
        std::vector<int> tags;
        for (const std::string& e : s.edges) {
          if (e == "rim") {
            // The plies' cylindrical faces at the pane's radius (not the ring cuts inside it).
            std::vector<int> rim;
            for (int t : boundaryOf(laminate))
              if (onCylinder(2, t, radius_)) rim.push_back(t);
            requireFound(rim, name, "no face of the laminate on its rim");
            tags.insert(tags.end(), rim.begin(), rim.end());
            continue;
          }
          const bool face = e == "bottom" || e == "top";
          const int axis = face ? up : e[0] == 'x' ? 0 : 1;
          const double value = e == "bottom"  ? 0.0
                               : e == "top"   ? height_
                               : e == "x_min" ? x_lo_
                               : e == "x_max" ? x_hi_
                               : e == "y_min" ? y_lo_
                                              : y_hi_;
          auto found = boundaryInPlane(laminate, axis, value);
          tags.insert(tags.end(), found.begin(), found.end());
        }
        addGroup(dim_ - 1, tags, name, G);
      } else {
        const int body = support_body_.at(k);
        auto strip = piecesWhere([body](const EntityRole& r) { return r.body == body; });
        addGroup(dim_, strip, name, G);
        const double base =
            s.face == Face::Bottom ? -s.strip_thickness : height_ + s.strip_thickness;
        addGroup(dim_ - 1, boundaryInPlane(strip, up, base), name + "_base", G);
      }
    }
    if (g_.symmetry != Symmetry::None) {
      std::vector<int> all;
      for (const auto& [tag, role] : roles_) all.push_back(tag);
      addGroup(dim_ - 1, boundaryInPlane(all, 0, 0.0), "symmetry_x", G);
      if (g_.symmetry == Symmetry::Quarter)
        addGroup(dim_ - 1, boundaryInPlane(all, 1, 0.0), "symmetry_y", G);
    }
    if (scene_.impactor.present) {
      auto ball = piecesWhere([this](const EntityRole& r) { return r.body == impactor_body_; });
      addGroup(dim_, ball, "impactor", G);
      std::vector<int> surface;
      for (int t : boundaryOf(ball)) {
        const Box3 b = boundingBox({dim_ - 1, t});
        if (g_.symmetry != Symmetry::None && b.hi[0] - b.lo[0] < tol_) continue;  // the cut face
        if (g_.symmetry == Symmetry::Quarter && b.hi[1] - b.lo[1] < tol_) continue;
        surface.push_back(t);
      }
      addGroup(dim_ - 1, surface, "impactor_surface", G);
    }
  }

  // A Restrict field over `pieces` and their whole closure: gmsh meshes curves (and surfaces in
  // 3D) first, and a field restricted to the pieces alone would not reach their boundaries.
  int restricted(int in_field, const std::vector<int>& pieces) const {
    using namespace gmsh::model::mesh;
    DimTags top, closure;
    for (int t : pieces) top.emplace_back(dim_, t);
    gmsh::model::getBoundary(top, closure, false, false, true);
    std::vector<double> lists[4];
    for (int t : pieces) lists[dim_].push_back(t);
    std::set<DimTag> seen;
    for (const auto& [d, t] : closure) {
      if (seen.insert({d, std::abs(t)}).second) lists[d].push_back(std::abs(t));
    }
    // The recursive boundary stops at points; the curves of a 3D closure come from the faces.
    if (is3d_) {
      // Separate input and output: gmsh clears the output before it reads the input, so one
      // vector for both returned no faces and the fields never reached a 3D surface.
      DimTags volumes, faces, curves;
      for (int t : pieces) volumes.emplace_back(3, t);
      gmsh::model::getBoundary(volumes, faces, false, false, false);
      gmsh::model::getBoundary(faces, curves, false, false, false);
      for (const auto& [d, t] : faces) lists[2].push_back(std::abs(t));
      for (const auto& [d, t] : curves) lists[1].push_back(std::abs(t));
    } else {
      DimTags curves;
      gmsh::model::getBoundary(top, curves, false, false, false);
      for (const auto& [d, t] : curves) lists[1].push_back(std::abs(t));
    }
    for (auto& l : lists) {
      std::sort(l.begin(), l.end());
      l.erase(std::unique(l.begin(), l.end()), l.end());
    }
    const int r = field::add("Restrict");
    field::setNumber(r, "InField", in_field);
    field::setNumbers(r, "PointsList", lists[0]);
    field::setNumbers(r, "CurvesList", lists[1]);
    field::setNumbers(r, "SurfacesList", lists[2]);
    if (is3d_) field::setNumbers(r, "VolumesList", lists[3]);
    return r;
  }

  void defineSizeFields() {
    using namespace gmsh::model::mesh;
    std::vector<double> fields;
    const double global = scene_.mesh.element_size;
    // Each ply is meshed fine enough for its minimum number of elements through the thickness;
    // gmsh's edges come out near the asked size, so aim 10 % finer to meet the minimum.
    for (std::size_t i = 0; i < g_.plies.size(); ++i) {
      const Ply& p = g_.plies[i];
      const int n = p.min_elements > 0 ? p.min_elements : scene_.mesh.min_elements_through_ply;
      const double h = sizeScale() * std::min(global, 0.9 * p.thickness / n);
      const int f = field::add("Box");
      field::setNumber(f, "VIn", h);
      field::setNumber(f, "VOut", 1e22);
      field::setNumber(f, "XMin", x_lo_ - tol_);
      field::setNumber(f, "XMax", x_hi_ + tol_);
      const double lo = g_.plyBottom(i) - tol_, hi = g_.plyTop(i) + tol_;
      field::setNumber(f, "YMin", is3d_ ? y_lo_ - tol_ : lo);
      field::setNumber(f, "YMax", is3d_ ? y_hi_ + tol_ : hi);
      field::setNumber(f, "ZMin", is3d_ ? lo : -1.0);
      field::setNumber(f, "ZMax", is3d_ ? hi : 1.0);
      fields.push_back(f);
    }
    if (scene_.mesh.impact_zone) {
      // The zone is a band (2D) or cylinder (3D) through the whole laminate, like the fracture
      // zones and the checks: the fine size reaches the back face, where flexural cracks start.
      const ImpactZone& iz = *scene_.mesh.impact_zone;
      const int d = field::add("MathEval");
      std::string distance;
      if (iz.around_point) {
        distance =
            is3d_
                ? fmt::format("Sqrt((x - ({0:.17g}))^2 + (y - ({1:.17g}))^2 + (z - ({2:.17g}))^2)",
                              x0(), y0(), height_)
                : fmt::format("Sqrt((x - ({0:.17g}))^2 + (y - ({1:.17g}))^2)", x0(), height_);
      } else {
        distance = is3d_ ? fmt::format("Sqrt((x - ({0:.17g}))^2 + (y - ({1:.17g}))^2)", x0(), y0())
                         : fmt::format("Fabs(x - ({0:.17g}))", x0());
      }
      field::setString(d, "F", distance);
      const int t = field::add("Threshold");
      field::setNumber(t, "InField", d);
      field::setNumber(t, "SizeMin", sizeScale() * iz.element_size);
      field::setNumber(t, "SizeMax", sizeScale() * global);
      field::setNumber(t, "DistMin", iz.radius);
      field::setNumber(t, "DistMax", iz.radius + iz.transition);
      fields.push_back(restricted(
          t, piecesWhere([this](const EntityRole& e) { return e.body != impactor_body_; })));
    }
    if (scene_.impactor.present) {
      // The impactor keeps a round shape (at least ~50 elements around) and matches the
      // laminate's size at its tip, growing away from the impact point over one radius.
      const double r = scene_.impactor.radius;
      const ImpactorSizes sizes = impactorSizes(scene_);
      const double body_size = sizes.body;
      const int d = field::add("Distance");
      field::setNumbers(d, "PointsList",
                        {static_cast<double>(groups_.at("impact_point").second.front())});
      const int t = field::add("Threshold");
      field::setNumber(t, "InField", d);
      field::setNumber(t, "SizeMin", sizeScale() * sizes.tip);
      field::setNumber(t, "SizeMax", sizeScale() * body_size);
      field::setNumber(
          t, "DistMin",
          std::min(0.25 * r, scene_.mesh.impact_zone ? scene_.mesh.impact_zone->radius : r));
      field::setNumber(t, "DistMax", r);
      fields.push_back(restricted(
          t, piecesWhere([this](const EntityRole& e) { return e.body == impactor_body_; })));
    }
    for (const Support& s : g_.supports) {
      if (s.type != SupportType::RubberStrip) continue;
      const int f = field::add("Box");
      field::setNumber(f, "VIn", sizeScale() * std::min(global, 0.9 * s.strip_thickness / 2.0));
      field::setNumber(f, "VOut", 1e22);
      const double za = s.face == Face::Bottom ? -s.strip_thickness : height_;
      const double zb = s.face == Face::Bottom ? 0.0 : height_ + s.strip_thickness;
      field::setNumber(f, "XMin", x_lo_ - tol_);
      field::setNumber(f, "XMax", x_hi_ + tol_);
      field::setNumber(f, "YMin", is3d_ ? y_lo_ - tol_ : za - tol_);
      field::setNumber(f, "YMax", is3d_ ? y_hi_ + tol_ : zb + tol_);
      field::setNumber(f, "ZMin", is3d_ ? za - tol_ : -1.0);
      field::setNumber(f, "ZMax", is3d_ ? zb + tol_ : 1.0);
      fields.push_back(f);
    }
    const int m = field::add("Min");
    field::setNumbers(m, "FieldsList", fields);
    field::setAsBackgroundMesh(m);
  }

  MeshData extract() const {
    MeshData mesh;
    mesh.dimension = dim_;
    std::vector<std::size_t> node_tags;
    std::vector<double> coords, param;
    gmsh::model::mesh::getNodes(node_tags, coords, param, -1, -1, false, false);
    // Nodes in gmsh tag order, as the solver's reader numbers them.
    std::vector<std::size_t> order(node_tags.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return node_tags[a] < node_tags[b]; });
    std::unordered_map<std::size_t, std::size_t> index;
    index.reserve(node_tags.size());
    mesh.nodes.resize(node_tags.size());
    mesh.node_tags.resize(node_tags.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
      const std::size_t k = order[i];
      index[node_tags[k]] = i;
      mesh.node_tags[i] = node_tags[k];
      mesh.nodes[i] = {coords[3 * k], coords[3 * k + 1], coords[3 * k + 2]};
    }
    const int element_type = is3d_ ? 4 : 2;  // 4-node tetrahedron, 3-node triangle
    const int npe = is3d_ ? 4 : 3;
    for (const auto& [tag, role] : roles_) {
      std::vector<std::size_t> etags, enodes;
      gmsh::model::mesh::getElementsByType(element_type, etags, enodes, tag);
      for (std::size_t e = 0; e < etags.size(); ++e) {
        std::array<std::size_t, 4> c{0, 0, 0, 0};
        for (int k = 0; k < npe; ++k) c[k] = index.at(enodes[npe * e + k]);
        mesh.cells.push_back(c);
        mesh.cell_tags.push_back(etags[e]);
        mesh.cell_body.push_back(role.body);
        mesh.cell_ply.push_back(role.ply);
        bool fracture = role.fracture;
        if (!zonesCutGeometry()) {
          // For the preview and the report; the solver decides the same from the scene.
          std::array<double, 2> centroid{0.0, 0.0};
          for (int k = 0; k < npe; ++k)
            for (int d = 0; d < 2; ++d) centroid[d] += mesh.nodes[c[k]][d] / npe;
          if (!is3d_) centroid[1] = 0.0;  // a 2D section's y is through the thickness
          fracture = scene_.cellMayFracture(role.ply, centroid);
        }
        mesh.cell_fracture.push_back(fracture ? 1 : 0);
      }
    }
    mesh.bodies.push_back({"laminate", BodyKind::Laminate, ""});
    for (std::size_t k = 0; k < g_.supports.size(); ++k) {
      if (g_.supports[k].type == SupportType::RubberStrip)
        mesh.bodies.push_back(
            {"support_" + g_.supports[k].name, BodyKind::Support, g_.supports[k].material});
    }
    if (scene_.impactor.present)
      mesh.bodies.push_back({"impactor", BodyKind::Impactor, scene_.impactor.material});
    for (std::size_t i = 0; i < g_.plies.size(); ++i)
      mesh.plies.push_back({g_.plies[i].name, g_.plies[i].material, g_.plyBottom(i), g_.plyTop(i)});
    for (std::size_t i = 0; i + 1 < g_.plies.size(); ++i) {
      mesh.interfaces.push_back(
          {fmt::format("interface_{}_{}", g_.plies[i].name, g_.plies[i + 1].name),
           static_cast<int>(i), static_cast<int>(i + 1), g_.plyBottom(i)});
    }
    for (const auto& [name, group] : groups_) {
      const auto& [gdim, tags] = group;
      std::size_t count = 0;
      for (int t : tags) {
        std::vector<int> types;
        std::vector<std::vector<std::size_t>> etags, enodes;
        gmsh::model::mesh::getElements(types, etags, enodes, gdim, t);
        for (const auto& v : etags) count += v.size();
      }
      mesh.groups[name] = {gdim, count};
    }
    return mesh;
  }

  const Scene& scene_;
  const Geometry& g_;
  bool is3d_;
  int dim_;
  double height_;
  bool circular_;
  double radius_;  // m, a circular pane's (0 for a rectangle)
  double x_lo_ = 0, x_hi_ = 0, y_lo_ = 0, y_hi_ = 0, tol_ = 0;
  std::map<int, EntityRole> roles_;
  std::map<std::size_t, int> support_body_;
  int impactor_body_ = -1;
  std::map<std::string, std::pair<int, std::vector<int>>> groups_;
};

}  // namespace

void validateForMeshing(const Scene& scene) {
  const auto& names = checkNames();
  for (const std::string& name : scene.mesh.checks.downgrade) {
    if (std::find(names.begin(), names.end(), name) != names.end()) continue;
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    std::string hint;
    if (auto near = nearestName(name, names)) hint = "did you mean '" + *near + "'?";
    throw InputError(InputLocation{scene.file, "mesh.checks.downgrade", 0, 0}, name,
                     "a check name (one of: " + list + ")", hint);
  }
  if (scene.geometry.dimension == SpatialDimension::Three) {
    for (const Support& s : scene.geometry.supports) {
      if (s.type == SupportType::Simple && s.positions.size() > 2)
        throw InputError(
            InputLocation{scene.file, "geometry.supports." + s.name + ".positions", 0, 0},
            fmt::format("{} values", s.positions.size()),
            "[px] or [px, py] in 3d: the support lines |x| = px and |y| = py");
    }
  }
}

MeshOutput meshScene(const Scene& scene, const std::filesystem::path& msh_path) {
  validateForMeshing(scene);
  MeshOutput out;
  GmshSession session(scene.mesh.threads);
  try {
    LaminateBuilder builder(scene);
    out.mesh = builder.build(msh_path, out.timings);
  } catch (const std::string& gmsh_error) {
    throw InternalError("gmsh failed: " + gmsh_error + GmshSession::lastMessages());
  }
  spdlog::debug("meshed {} nodes, {} cells in {:.2f} s", out.mesh.nodes.size(),
                out.mesh.cells.size(), out.timings.meshing);
  return out;
}

}  // namespace fdem::preprocess
