// The 3D model from a scene and its tetrahedral mesh: laws, masses, held dofs from the mesh's
// groups, the impactor's velocity and the contact surfaces (model3d.hpp).
#include "fdem/solver/model3d.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <stdexcept>
#include <unordered_map>

#include "fdem/common/error.hpp"
#include "fdem/solver/fracture/facets.hpp"
#include "fdem/solver/kernels/joint_law.hpp"
#include "fdem/solver/model.hpp"

namespace fdem::solver {
namespace {

[[noreturn]] void meshError(const MeshModel& mesh, const std::string& message) {
  throw InputError(mesh.file, message);
}

void holdSet(NodeState& nodes, const std::vector<std::int32_t>& set,
             std::initializer_list<int> components) {
  for (std::int32_t n : set)
    for (int c : components) holdDof(nodes, static_cast<std::size_t>(n), c);
}

// The tetrahedra with a face that no other tetrahedron of their contact group shares.
std::vector<std::int32_t> surfaceTets(const std::vector<std::int32_t>& tet_nodes,
                                      const std::vector<std::int32_t>& group) {
  struct FaceKey {
    std::array<std::int32_t, 3> n;
    std::int32_t group;
    bool operator==(const FaceKey&) const = default;
  };
  struct FaceHash {
    std::size_t operator()(const FaceKey& k) const {
      std::uint64_t h = static_cast<std::uint32_t>(k.group);
      for (std::int32_t v : k.n) h = (h ^ static_cast<std::uint32_t>(v)) * 0x100000001b3ULL;
      return static_cast<std::size_t>(h ^ (h >> 29));
    }
  };
  const std::size_t count = group.size();
  auto face = [&](std::size_t e, int f) {
    FaceKey k{{}, group[e]};
    int m = 0;
    for (int j = 0; j < 4; ++j)
      if (j != f)
        k.n[static_cast<std::size_t>(m++)] = tet_nodes[4 * e + static_cast<std::size_t>(j)];
    std::sort(k.n.begin(), k.n.end());
    return k;
  };
  std::unordered_map<FaceKey, int, FaceHash> uses;
  uses.reserve(2 * 4 * count);
  for (std::size_t e = 0; e < count; ++e)
    for (int f = 0; f < 4; ++f) ++uses[face(e, f)];
  std::vector<std::int32_t> surface;
  for (std::size_t e = 0; e < count; ++e) {
    for (int f = 0; f < 4; ++f) {
      if (uses[face(e, f)] == 1) {
        surface.push_back(static_cast<std::int32_t>(e));
        break;
      }
    }
  }
  return surface;
}

// The facets that may open and their joint materials and strengths (model.cpp's on-demand rule
// for triangles, on the tetrahedra's triangular facets).
void setUpTetFracture(const Scene& scene, const MeshModel& mesh, SceneTetModel& out) {
  const TetState& tets = out.model.tets;
  const std::size_t ne = tets.count();
  std::vector<std::uint8_t> zone(ne, 0);
  bool any = false;
  for (std::size_t e = 0; e < ne; ++e) {
    if (tets.ply[e] < 0) continue;
    std::array<double, 2> centroid{0.0, 0.0};
    for (int k = 0; k < 4; ++k) {
      const auto n = static_cast<std::size_t>(tets.nodes[4 * e + static_cast<std::size_t>(k)]);
      centroid[0] += 0.25 * out.model.nodes.x0[3 * n];
      centroid[1] += 0.25 * out.model.nodes.x0[3 * n + 1];
    }
    zone[e] = scene.cellMayFracture(tets.ply[e], centroid) ? 1 : 0;
    any = any || zone[e];
  }
  if (!any) return;
  if (scene.solver.fracture_insertion != SolverSpec::Insertion::OnDemand)
    throw InputError(InputLocation{scene.file, "solver.fracture_insertion", 0, 0}, "intrinsic",
                     "on_demand in 3D (pre-inserted joints are 2D only)");
  TetFractureSettings& f = out.fracture;
  f.facets = buildFacets<TetrahedronTraits>(out.model.nodes.count(), tets.nodes);
  const std::size_t nf = f.facets.count();
  f.facet_material.assign(nf, -1);
  f.facet_strength.assign(nf, 1.0);
  f.friction = scene.solver.contact.friction;
  std::map<std::pair<std::string, std::string>, std::int32_t> index;
  std::vector<const FractureProperties*> properties;
  for (std::size_t k = 0; k < nf; ++k) {
    const auto a = static_cast<std::size_t>(f.facets.element_a[k]);
    const auto b = static_cast<std::size_t>(f.facets.element_b[k]);
    // As in 2D, a facet with a zone tetrahedron on either side may open: a fracturing ply's bond
    // to an interlayer outside the zones still debonds. Facets between bodies never open.
    if ((!zone[a] && !zone[b]) || tets.body[a] != tets.body[b]) continue;
    const std::string& ma = out.material_names[static_cast<std::size_t>(tets.material[a])];
    const std::string& mb = out.material_names[static_cast<std::size_t>(tets.material[b])];
    const auto pair = std::minmax(ma, mb);
    auto [it, inserted] = index.try_emplace(std::make_pair(pair.first, pair.second),
                                            static_cast<std::int32_t>(properties.size()));
    if (inserted) {
      SceneJointMaterial jm = onDemandJointMaterial(scene, ma, mb);
      f.materials.push_back(std::move(jm.material));
      properties.push_back(jm.properties);
    }
    f.facet_material[k] = it->second;
  }
  // Weibull strengths per facet from the material's seed and its three vertices' gmsh tags; the
  // size effect by the facet's area over the square of the reference length (docs/input.md).
  for (std::size_t k = 0; k < nf; ++k) {
    if (f.facet_material[k] < 0) continue;
    const auto m = static_cast<std::size_t>(f.facet_material[k]);
    if (f.materials[m].weibull_modulus <= 0.0) continue;
    const FractureProperties* p = properties[m];
    const auto a = static_cast<std::size_t>(f.facets.element_a[k]);
    const auto& local = TetrahedronTraits::kFacetLocalNodes[f.facets.local_a[k]];
    std::array<std::uint64_t, 3> tags{};
    std::array<const double*, 3> corner{};
    for (std::size_t c = 0; c < 3; ++c) {
      const auto v =
          static_cast<std::size_t>(tets.nodes[4 * a + static_cast<std::size_t>(local[c])]);
      tags[c] = v < mesh.node_tags.size() ? mesh.node_tags[v] : v;
      corner[c] = &out.model.nodes.x0[3 * v];
    }
    const double u[3] = {corner[1][0] - corner[0][0], corner[1][1] - corner[0][1],
                         corner[1][2] - corner[0][2]};
    const double w[3] = {corner[2][0] - corner[0][0], corner[2][1] - corner[0][1],
                         corner[2][2] - corner[0][2]};
    const double area = 0.5 * std::sqrt(std::pow(u[1] * w[2] - u[2] * w[1], 2) +
                                        std::pow(u[2] * w[0] - u[0] * w[2], 2) +
                                        std::pow(u[0] * w[1] - u[1] * w[0], 2));
    const double ratio = p->weibull_reference_length
                             ? area / (*p->weibull_reference_length * *p->weibull_reference_length)
                             : 1.0;
    const double draw = facetUnitVariate(static_cast<std::uint64_t>(p->weibull_seed), tags);
    f.facet_strength[k] = strengthFactor(draw, f.materials[m].weibull_modulus, ratio);
  }
  out.fractures = true;
}

}  // namespace

SceneTetModel buildSceneTetModel(const Scene& scene, const MeshModel& mesh) {
  if (mesh.dimension != 3 || scene.geometry.dimension != SpatialDimension::Three)
    meshError(mesh, fmt::format("is a {}D mesh for a {} scene: the 3D model needs a tetrahedral "
                                "mesh of a `dimension: 3d` scene",
                                mesh.dimension,
                                scene.geometry.dimension == SpatialDimension::Three ? "3D" : "2D"));
  if (mesh.ply_names.size() != scene.geometry.plies.size())
    meshError(mesh,
              fmt::format("has {} plies, the scene {} has {}: mesh this scene with `fdem mesh`",
                          mesh.ply_names.size(), scene.file, scene.geometry.plies.size()));
  for (std::size_t i = 0; i < mesh.ply_names.size(); ++i)
    if (mesh.ply_names[i] != scene.geometry.plies[i].name)
      meshError(mesh, fmt::format("ply {} is '{}', the scene's geometry.plies[{}] is '{}'", i,
                                  mesh.ply_names[i], i, scene.geometry.plies[i].name));
  const int impactor_body = mesh.bodyIndex("impactor");
  if (scene.impactor.present != (impactor_body >= 0))
    meshError(mesh, scene.impactor.present ? "has no 'impactor' group but the scene has an impactor"
                                           : "has an 'impactor' group but the scene has none");

  SceneTetModel out;
  out.body_names = mesh.body_names;
  out.impactor_body = impactor_body;

  // The material of each body that is not a ply: the impactor's and the rubber strips'.
  std::vector<std::string> body_material(mesh.body_names.size());
  for (std::size_t b = 0; b < mesh.body_names.size(); ++b) {
    const std::string& name = mesh.body_names[b];
    if (name == "impactor") {
      body_material[b] = scene.impactor.material;
      out.impactor_rigid = scene.impactor.rigid ||
                           scene.material(scene.impactor.material).model == MaterialModel::Rigid;
    } else if (name.rfind("support_", 0) == 0) {
      const std::string support = name.substr(8);
      auto it = std::find_if(scene.geometry.supports.begin(), scene.geometry.supports.end(),
                             [&](const Support& s) { return s.name == support; });
      if (it == scene.geometry.supports.end() || it->type != SupportType::RubberStrip)
        meshError(mesh, "body '" + name + "' is not a rubber strip of the scene");
      body_material[b] = it->material;
      if (scene.material(it->material).model == MaterialModel::Rigid)
        throw InputError(
            InputLocation{scene.file, "materials." + it->material + ".model", 0, 0}, "rigid",
            "a deformable rubber strip in 3D (of the 3D bodies only the impactor may be "
            "rigid)");
    }
  }

  // One law per scene material used.
  std::vector<MaterialLaw> laws;
  std::map<std::string, std::int32_t> law_index;
  const std::size_t ne = mesh.cellCount();
  std::vector<std::int32_t> material(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    const int ply = mesh.cell_ply[e];
    const std::string& name = ply >= 0
                                  ? scene.geometry.plies[static_cast<std::size_t>(ply)].material
                                  : body_material[static_cast<std::size_t>(mesh.cell_body[e])];
    if (name.empty()) meshError(mesh, fmt::format("cell {} has no material", mesh.cell_tags[e]));
    auto [it, inserted] = law_index.try_emplace(name, static_cast<std::int32_t>(laws.size()));
    if (inserted) {
      const Material& m = scene.material(name);
      laws.push_back(lawFor(m, PlaneKind::Strain));
      out.material_names.push_back(name);
      out.law_stiffness.push_back(m.stiffness());
    }
    material[e] = it->second;
  }

  try {
    out.model = buildTetModel(mesh.x, mesh.cell_nodes, material, std::move(laws), mesh.cell_body,
                              mesh.cell_ply);
  } catch (const std::invalid_argument& e) {
    meshError(mesh, e.what());
  }
  TetModel& model = out.model;
  model.gravity = scene.solver.gravity;
  // A rigid impactor: its tetrahedra on rigid copies of their laws (stressless, out of the
  // elements' bounds), its nodes one body (docs/theory.md "Rigid impactor in 3D"); the copies
  // keep the material's name and contact stiffness.
  if (out.impactor_rigid) {
    for (std::int32_t source : setRigidBody(model, impactor_body)) {
      out.material_names.push_back(out.material_names[static_cast<std::size_t>(source)]);
      out.law_stiffness.push_back(out.law_stiffness[static_cast<std::size_t>(source)]);
    }
  }

  // Viscous damping, one eta per material (the 2D rule with the 3D element size).
  {
    std::vector<double> volume_sum(model.laws.size(), 0.0);
    std::vector<std::size_t> volume_count(model.laws.size(), 0);
    for (std::size_t e = 0; e < ne; ++e) {
      volume_sum[static_cast<std::size_t>(material[e])] += model.tets.volume0[e];
      volume_count[static_cast<std::size_t>(material[e])] += 1;
    }
    for (std::size_t k = 0; k < model.laws.size(); ++k) {
      const Material& m = scene.material(out.material_names[k]);
      if (m.damping_ratio <= 0.0 || volume_count[k] == 0) continue;
      // The edge of the regular tetrahedron of the mean volume, V = a^3 / (6 sqrt 2).
      const double h =
          std::cbrt(6.0 * std::sqrt(2.0) * volume_sum[k] / static_cast<double>(volume_count[k]));
      const double eta = 2.0 * m.damping_ratio * h * std::sqrt(m.stiffness() * m.density);
      model.laws[k].neo_hookean.eta = eta;
      model.laws[k].prony.eta = eta;
    }
  }

  // Supports and symmetry planes.
  NodeState& nodes = model.nodes;
  for (std::size_t k = 0; k < scene.geometry.supports.size(); ++k) {
    const Support& s = scene.geometry.supports[k];
    const std::string key = fmt::format("geometry.supports[{}] ({})", k, s.name);
    switch (s.type) {
      case SupportType::Simple:
        holdSet(nodes, requireNodeSet(mesh, "support_" + s.name, key), {2});
        break;
      case SupportType::Clamped:
        holdSet(nodes, requireNodeSet(mesh, "support_" + s.name, key), {0, 1, 2});
        break;
      case SupportType::RubberStrip:
        holdSet(nodes, requireNodeSet(mesh, "support_" + s.name + "_base", key), {0, 1, 2});
        break;
    }
  }
  if (scene.geometry.symmetry != Symmetry::None)
    holdSet(nodes, requireNodeSet(mesh, "symmetry_x", "geometry.symmetry"), {0});
  if (scene.geometry.symmetry == Symmetry::Quarter)
    holdSet(nodes, requireNodeSet(mesh, "symmetry_y", "geometry.symmetry"), {1});

  // The impactor's nodes and initial velocity.
  if (impactor_body >= 0) {
    const std::array<double, 3> v{scene.impactor.speed * std::sin(scene.impactor.angle), 0.0,
                                  -scene.impactor.speed * std::cos(scene.impactor.angle)};
    std::vector<std::uint8_t> on_impactor(nodes.count(), 0);
    for (std::size_t e = 0; e < ne; ++e)
      if (mesh.cell_body[e] == impactor_body)
        for (int k = 0; k < 4; ++k)
          on_impactor[static_cast<std::size_t>(
              mesh.cell_nodes[4 * e + static_cast<std::size_t>(k)])] = 1;
    for (std::size_t n = 0; n < nodes.count(); ++n) {
      if (!on_impactor[n]) continue;
      out.impactor_nodes.push_back(static_cast<std::int32_t>(n));
      for (int d = 0; d < 3; ++d)
        if (!nodes.fixed[3 * n + static_cast<std::size_t>(d)])
          nodes.v[3 * n + static_cast<std::size_t>(d)] = v[static_cast<std::size_t>(d)];
    }
  }

  // Contact groups and the surface the search starts with.
  out.contact_group.resize(ne);
  for (std::size_t e = 0; e < ne; ++e)
    out.contact_group[e] = mesh.cell_body[e] == impactor_body ? 1 : 0;
  out.surface_tets = surfaceTets(mesh.cell_nodes, out.contact_group);
  if (scene.solver.fracture) setUpTetFracture(scene, mesh, out);
  return out;
}

}  // namespace fdem::solver
