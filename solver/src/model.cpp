// Assembles the solver's model from a scene and the mesher's mesh: material table, lumped masses,
// supports from physical groups, the impactor's initial velocity, the contact surfaces.
#include "fdem/solver/model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <unordered_map>

#include "fdem/common/error.hpp"
#include "fdem/common/units.hpp"
#include "fdem/solver/contact/detection.hpp"
#include "fdem/solver/fracture/node_splitting.hpp"
#include "fdem/solver/time_step.hpp"

namespace fdem::solver {

const std::vector<std::int32_t>& requireNodeSet(const MeshModel& mesh, const std::string& group,
                                                const std::string& scene_key) {
  auto it = mesh.node_sets.find(group);
  if (it == mesh.node_sets.end() || it->second.empty())
    throw InputError(
        mesh.file,
        fmt::format("the physical group '{}' that {} asks for is missing; re-mesh the scene with "
                    "`fdem mesh` (groups present: {})",
                    group, scene_key, [&] {
                      std::string names;
                      for (const auto& [n, s] : mesh.node_sets)
                        names += (names.empty() ? "" : ", ") + n;
                      return names;
                    }()));
  return it->second;
}

MaterialLaw lawFor(const Material& m, PlaneKind plane) {
  MaterialLaw law;
  law.density = m.density;
  switch (m.model) {
    case MaterialModel::NeoHookean: {
      law.kind = LawKind::NeoHookean;
      const double lambda = m.lambda(), mu = m.mu();
      law.neo_hookean.mu = mu;
      law.neo_hookean.lambda =
          plane == PlaneKind::Stress ? 2.0 * mu * lambda / (lambda + 2.0 * mu) : lambda;
      break;
    }
    case MaterialModel::Viscoelastic:
      law.kind = LawKind::Viscoelastic;
      law.prony.bulk = m.bulk_modulus;
      law.prony.long_term_shear = m.long_term_shear_modulus;
      for (const PronyTerm& t : m.prony) {
        law.prony.shear.push_back(t.shear_modulus);
        law.prony.decay.push_back(t.decay_rate);
      }
      break;
    case MaterialModel::Rigid:
      law.kind = LawKind::Rigid;
      break;
  }
  return law;
}

namespace {

[[noreturn]] void meshError(const MeshModel& mesh, const std::string& message) {
  throw InputError(mesh.file, message);
}

// The model nodes that copy each mesh node (CSR): one each without splitting.
struct NodeCopies {
  std::vector<std::int32_t> offsets, nodes;
};

NodeCopies copiesOf(std::size_t mesh_nodes, const std::vector<std::int32_t>& original_node) {
  NodeCopies c;
  c.offsets.assign(mesh_nodes + 1, 0);
  for (std::int32_t m : original_node) ++c.offsets[static_cast<std::size_t>(m) + 1];
  for (std::size_t m = 0; m < mesh_nodes; ++m) c.offsets[m + 1] += c.offsets[m];
  c.nodes.resize(original_node.size());
  std::vector<std::int32_t> cursor(c.offsets.begin(), c.offsets.end() - 1);
  for (std::size_t n = 0; n < original_node.size(); ++n)
    c.nodes[static_cast<std::size_t>(cursor[static_cast<std::size_t>(original_node[n])]++)] =
        static_cast<std::int32_t>(n);
  return c;
}

void fixDofs(NodeState& nodes, const std::vector<std::int32_t>& set, const NodeCopies& copies,
             bool fix_x, bool fix_y) {
  for (std::int32_t m : set) {
    for (std::int32_t k = copies.offsets[static_cast<std::size_t>(m)];
         k < copies.offsets[static_cast<std::size_t>(m) + 1]; ++k) {
      const std::int32_t n = copies.nodes[static_cast<std::size_t>(k)];
      if (fix_x) nodes.fixed[2 * n] = 1;
      if (fix_y) nodes.fixed[2 * n + 1] = 1;
    }
  }
}

// Renumbers the split nodes by first use in cell order (the cells' own copies then sit together),
// and orders the joints by their first cell.
void renumberForLocality(SplitTopology& t) {
  const std::size_t nn = t.original_node.size();
  const std::vector<std::int32_t> new_id = numberNodesByFirstUse(t.cell_nodes, nn);
  std::vector<std::int32_t> original(nn);
  for (std::size_t n = 0; n < nn; ++n)
    original[static_cast<std::size_t>(new_id[n])] = t.original_node[n];
  t.original_node = std::move(original);
  for (std::int32_t& n : t.joint_nodes) n = new_id[static_cast<std::size_t>(n)];
  const std::size_t nj = t.joint_cells.size() / 2;
  std::vector<std::size_t> order(nj);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return t.joint_cells[2 * a] < t.joint_cells[2 * b];
  });
  std::vector<std::int32_t> cells(2 * nj), nodes(4 * nj);
  for (std::size_t k = 0; k < nj; ++k) {
    std::copy_n(&t.joint_cells[2 * order[k]], 2, &cells[2 * k]);
    std::copy_n(&t.joint_nodes[4 * order[k]], 4, &nodes[4 * k]);
  }
  t.joint_cells = std::move(cells);
  t.joint_nodes = std::move(nodes);
}

// A uniform variate in (0, 1) from 53 bits of a 64-bit draw: the same sequence on every
// platform, unlike std::uniform_real_distribution.
double openUnitVariate(std::mt19937_64& rng) {
  return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
}

// splitmix64's finaliser: a bijective mix of 64 bits.
std::uint64_t mixBits(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// The joint material of an edge between materials a and b: the material's own fracture law, or
// the interface the scene gives for the pair. Its constants are set by finishJointMaterial once
// the longest joint is known.
struct PendingJointMaterial {
  JointMaterial material;
  JointParams params;
  std::string key;  // the scene key of its fracture properties, for messages
  double penalty_factor = 0.0;
  double stiffness = 0.0;  // Pa, the representative E of the pair (the smaller of the two)
  const FractureProperties* properties = nullptr;  // in the scene
};

PendingJointMaterial jointMaterialFor(const Scene& scene, const std::string& a,
                                      const std::string& b) {
  const Material& ma = scene.material(a);
  const Material& mb = scene.material(b);
  const FractureProperties* f = nullptr;
  PendingJointMaterial pending;
  JointMaterial& jm = pending.material;
  double stiffness = 0.0;
  if (a == b) {
    if (!ma.fracture)
      throw InputError(InputLocation{scene.file, "materials." + a + ".fracture", 0, 0}, "",
                       "a fracture section: elements of '" + a + "' lie in a fracture zone");
    f = &*ma.fracture;
    pending.key = "materials." + a + ".fracture";
    jm.name = a;
    // By density, as the report classes plies: a stiff neo-Hookean interlayer tears too.
    jm.kind = countsAsGlass(ma) ? JointKind::Crack : JointKind::Tear;
    stiffness = ma.stiffness();
  } else {
    for (std::size_t k = 0; k < scene.interfaces.size(); ++k) {
      const InterfaceSpec& i = scene.interfaces[k];
      if ((i.materials[0] == a && i.materials[1] == b) ||
          (i.materials[0] == b && i.materials[1] == a)) {
        f = &i.bond;
        pending.key = fmt::format("interfaces[{}].bond", k);
      }
    }
    if (!f)
      throw InputError(InputLocation{scene.file, "interfaces", 0, 0}, "",
                       fmt::format("an entry `between: [{}, {}]` with its bond: plies of the two "
                                   "materials meet in a fracture zone",
                                   a, b));
    jm.name = std::min(a, b) + "/" + std::max(a, b);
    jm.kind = JointKind::Interface;
    stiffness = std::min(ma.stiffness(), mb.stiffness());
  }
  JointParams& p = pending.params;
  p.tensile_strength = f->tensile_strength;
  p.cohesion = f->shear_strength;
  p.friction = f->internal_friction;
  p.fracture_energy_I = f->fracture_energy_I;
  p.fracture_energy_II = f->fracture_energy_II;
  p.penalty = f->penalty_factor * stiffness;
  pending.penalty_factor = f->penalty_factor;
  pending.stiffness = stiffness;
  pending.properties = f;
  p.softening = f->softening == Softening::Linear        ? SofteningKind::Linear
                : f->softening == Softening::Exponential ? SofteningKind::Exponential
                                                         : SofteningKind::Munjiza;
  jm.weibull_modulus = f->weibull_modulus.value_or(0.0);
  p.viscous_opening_rate = f->viscous_opening_rate.value_or(0.0);
  return pending;
}

// Calibrates at the longest joint: the elastic range (2/3) f_t o_p = (4/3) h f_t^2 / p grows
// with h, and must leave the softening branch a share of G (PHYSICS.md section 4).
JointMaterial finishJointMaterial(const Scene& scene, PendingJointMaterial pending,
                                  double longest) {
  JointParams& p = pending.params;
  p.length = longest;
  const double elastic_i =
      4.0 / 3.0 * longest * p.tensile_strength * p.tensile_strength / p.penalty;
  const double elastic_ii = 4.0 / 3.0 * longest * p.cohesion * p.cohesion / p.penalty;
  const double share = std::max(elastic_i / p.fracture_energy_I, elastic_ii / p.fracture_energy_II);
  if (share > 0.5) {
    // The largest joint length that keeps the elastic range under half of G.
    const double h_max = longest * 0.5 / share;
    throw InputError(
        InputLocation{scene.file, pending.key + ".penalty_factor", 0, 0},
        fmt::format("{:g}", pending.penalty_factor),
        fmt::format("a joint penalty under which the elastic range of the longest '{}' joint ({}) "
                    "stores at most half the fracture energy (now {:.0f} %): raise "
                    "penalty_factor by {:.2g}x, or mesh the fracture zone finer than {}",
                    pending.material.name, formatQuantity(longest, dim::kLength), 100 * share,
                    2.0 * share, formatQuantity(h_max, dim::kLength)));
  }
  pending.material.constants = jointConstants(p);
  return pending.material;
}

}  // namespace

double facetUnitVariate(std::uint64_t seed, std::span<const std::uint64_t> vertex_tags) {
  // Mixed from the highest tag down, so the facet's vertices may come in any order (for two tags:
  // mix(mix(s) ^ hi) ^ lo, the 2D draw).
  std::array<std::uint64_t, 3> tags{};
  const std::size_t n = std::min<std::size_t>(vertex_tags.size(), tags.size());
  std::copy_n(vertex_tags.begin(), n, tags.begin());
  std::sort(tags.begin(), tags.begin() + static_cast<std::ptrdiff_t>(n));
  std::uint64_t z = mixBits(seed + 0x9e3779b97f4a7c15ULL);
  for (std::size_t k = n; k-- > 1;) z = mixBits(z ^ tags[k]);
  if (n > 0) z ^= tags[0];
  return (static_cast<double>(mixBits(z) >> 11) + 0.5) * 0x1.0p-53;
}

SceneJointMaterial onDemandJointMaterial(const Scene& scene, const std::string& a,
                                         const std::string& b) {
  const PendingJointMaterial p = jointMaterialFor(scene, a, b);
  if (p.params.viscous_opening_rate > 0.0)
    throw InputError(InputLocation{scene.file, p.key + ".viscous_opening_rate", 0, 0}, "",
                     "no viscous_opening_rate with solver.fracture_insertion: on_demand (the "
                     "rate-dependent law is calibrated on pre-inserted joints only)");
  SceneJointMaterial out;
  out.material = p.material;
  out.material.on_demand = true;
  out.material.strength = {p.params.tensile_strength, p.params.cohesion, p.params.friction};
  out.material.extrinsic = {p.params.fracture_energy_I, p.params.fracture_energy_II,
                            p.params.softening};
  out.properties = p.properties;
  return out;
}

// On-demand fracture: the facets with a zone element on either side may open, each into the joint
// material of its pair, with a Weibull factor drawn per facet; zone elements search for contact
// from the start (as with pre-inserted joints: see buildModel).
void setUpOnDemandFracture(const Scene& scene, const std::vector<std::uint8_t>& cell_fracture,
                           SolverModel& model) {
  ElementState& el = model.elements;
  const std::size_t ne = el.count();
  model.on_demand = true;
  model.mesh_node.resize(model.nodes.count());
  std::iota(model.mesh_node.begin(), model.mesh_node.end(), 0);
  model.element_mass.resize(ne);
  for (std::size_t e = 0; e < ne; ++e)
    model.element_mass[e] = model.laws[el.material[e]].density * el.area0[e] * model.depth;
  model.facets = buildFacets<TriangleTraits>(model.nodes.count(), el.nodes);
  model.vertex_fans = buildNodeIncidence(model.nodes.count(), el.nodes, TriangleTraits::kNodes);
  const FacetTopology& facets = model.facets;
  const std::size_t nf = facets.count();
  model.facet_material.assign(nf, -1);
  model.facet_strength.assign(nf, 1.0);
  model.facet_joint.assign(nf, -1);
  std::map<std::pair<std::string, std::string>, std::int32_t> index;
  std::vector<const FractureProperties*> properties;
  for (std::size_t k = 0; k < nf; ++k) {
    const auto a = static_cast<std::size_t>(facets.element_a[k]);
    const auto b = static_cast<std::size_t>(facets.element_b[k]);
    // As for pre-inserted joints, a facet with a zone cell on either side may open: the bond
    // between a fracturing ply and an interlayer outside the zones still debonds.
    if (!cell_fracture[a] && !cell_fracture[b]) continue;
    const std::string& ma = model.material_names[static_cast<std::size_t>(el.material[a])];
    const std::string& mb = model.material_names[static_cast<std::size_t>(el.material[b])];
    const auto pair = std::minmax(ma, mb);
    auto [it, inserted] = index.try_emplace(std::make_pair(pair.first, pair.second),
                                            static_cast<std::int32_t>(properties.size()));
    if (inserted) {
      SceneJointMaterial jm = onDemandJointMaterial(scene, ma, mb);
      model.joint_materials.push_back(std::move(jm.material));
      properties.push_back(jm.properties);
    }
    model.facet_material[k] = it->second;
  }
  // Weibull strengths: per facet from the material's seed and its vertices' gmsh tags.
  for (std::size_t k = 0; k < nf; ++k) {
    if (model.facet_material[k] < 0) continue;
    const auto m = static_cast<std::size_t>(model.facet_material[k]);
    const JointMaterial& jm = model.joint_materials[m];
    if (jm.weibull_modulus <= 0.0) continue;
    const FractureProperties* f = properties[m];
    const auto a = static_cast<std::size_t>(facets.element_a[k]);
    const auto& local =
        TriangleTraits::kFacetLocalNodes[static_cast<std::size_t>(facets.local_a[k])];
    const std::int32_t v0 = el.nodes[3 * a + local[0]], v1 = el.nodes[3 * a + local[1]];
    const double* p0 = &model.nodes.x0[2 * static_cast<std::size_t>(v0)];
    const double* p1 = &model.nodes.x0[2 * static_cast<std::size_t>(v1)];
    const double length = std::hypot(p1[0] - p0[0], p1[1] - p0[1]);
    const double ratio = f->weibull_reference_length ? length / *f->weibull_reference_length : 1.0;
    const std::array<std::uint64_t, 2> tags{model.nodeTag(static_cast<std::size_t>(v0)),
                                            model.nodeTag(static_cast<std::size_t>(v1))};
    const double u = facetUnitVariate(static_cast<std::uint64_t>(f->weibull_seed), tags);
    model.facet_strength[k] = strengthFactor(u, jm.weibull_modulus, ratio);
  }
  // One release slot per facet that may open.
  model.released_offsets.assign(ne + 1, 0);
  for (std::size_t k = 0; k < nf; ++k) {
    if (model.facet_material[k] < 0) continue;
    ++model.released_offsets[static_cast<std::size_t>(facets.element_a[k]) + 1];
    ++model.released_offsets[static_cast<std::size_t>(facets.element_b[k]) + 1];
  }
  for (std::size_t e = 0; e < ne; ++e) model.released_offsets[e + 1] += model.released_offsets[e];
  model.released_partners.assign(static_cast<std::size_t>(model.released_offsets[ne]),
                                 kFreePartnerSlot);
  model.joint_incidence = buildNodeIncidence(model.nodes.count(), model.joints.nodes, 4);
  // The elements on either side of a facet that may open touch their own body once it has
  // cracked. They join the contact search when one of their facets opens (fracture_phase.cpp):
  // until then nothing can reach them without first crossing a surface or crack face, which is in
  // the search; searching the intact zone too cost 3/4 of the detection in the ball example.
  model.self_contact.assign(ne, 0);
  for (std::size_t k = 0; k < nf; ++k) {
    if (model.facet_material[k] < 0) continue;
    for (const std::int32_t side : {facets.element_a[k], facets.element_b[k]}) {
      const auto e = static_cast<std::size_t>(side);
      if (model.contact_group[e] == 0) model.self_contact[e] = 1;
    }
  }
}

SolverModel buildModel(const Scene& scene, const MeshModel& input) {
  // On demand the scene's zones say which cells may crack, by their centroids (the mesh carries
  // no zone: the same mesh serves any zone, docs/theory.md); pre-inserted joints go where the
  // mesher cut its zones.
  std::vector<std::uint8_t> cell_fracture = input.cell_fracture;
  if (scene.solver.fracture_insertion == SolverSpec::Insertion::OnDemand) {
    const std::size_t npc = static_cast<std::size_t>(input.dimension) + 1;
    for (std::size_t c = 0; c < input.cellCount(); ++c) {
      std::array<double, 2> centroid{0.0, 0.0};
      for (std::size_t k = 0; k < npc; ++k) {
        const auto n = static_cast<std::size_t>(input.cell_nodes[npc * c + k]);
        centroid[0] +=
            input.x[static_cast<std::size_t>(input.dimension) * n] / static_cast<double>(npc);
        if (input.dimension == 3) centroid[1] += input.x[3 * n + 1] / static_cast<double>(npc);
      }
      // A mesh of other plies is refused below, with a message.
      const bool known_ply =
          input.cell_ply[c] < static_cast<std::int32_t>(scene.geometry.plies.size());
      cell_fracture[c] = known_ply && scene.cellMayFracture(input.cell_ply[c], centroid) ? 1 : 0;
    }
  }
  // With pre-inserted joints the cells are sorted for locality here too (alongMortonCurve; the
  // split nodes are renumbered below): buildModel takes any MeshModel, and meshes built by hand
  // come in their own order (readMesh's come sorted already, and keep that order). Without
  // joints, or on demand, the mesh stays as it is, so that below the strength the run is the
  // elastic one.
  const bool any_zone =
      scene.solver.fracture &&
      std::any_of(cell_fracture.begin(), cell_fracture.end(), [](auto f) { return f; });
  const bool on_demand =
      any_zone && scene.solver.fracture_insertion == SolverSpec::Insertion::OnDemand;
  const bool fractures = any_zone && !on_demand;
  MeshModel sorted;
  if (fractures) sorted = alongMortonCurve(input, false);
  const MeshModel& mesh = fractures ? sorted : input;
  // 3D scenes on 3D meshes are buildSceneTetModel's (model3d.hpp); fdem solve sends them there.
  if (scene.geometry.dimension != SpatialDimension::Two)
    throw InputError(InputLocation{scene.file, "geometry.dimension", 0, 0}, "3d",
                     "2d: this builds the 2D model (3D scenes are solved on tetrahedra by "
                     "buildSceneTetModel)");
  if (mesh.dimension != 2)
    meshError(mesh, fmt::format("is a {}D mesh, the scene {} is 2D: mesh this scene with `fdem "
                                "mesh`",
                                mesh.dimension, scene.file));
  // The mesh must be the scene's: same plies in the same order, an impactor if the scene has one.
  if (mesh.ply_names.size() != scene.geometry.plies.size())
    meshError(mesh,
              fmt::format("has {} plies, the scene {} has {}: mesh this scene with `fdem mesh`",
                          mesh.ply_names.size(), scene.file, scene.geometry.plies.size()));
  for (std::size_t i = 0; i < mesh.ply_names.size(); ++i) {
    if (mesh.ply_names[i] != scene.geometry.plies[i].name)
      meshError(mesh, fmt::format("ply {} is '{}', the scene's geometry.plies[{}] is '{}'", i,
                                  mesh.ply_names[i], i, scene.geometry.plies[i].name));
  }
  const int impactor_body = mesh.bodyIndex("impactor");
  if (scene.impactor.present != (impactor_body >= 0))
    meshError(mesh, scene.impactor.present ? "has no 'impactor' group but the scene has an impactor"
                                           : "has an 'impactor' group but the scene has none");

  SolverModel model;
  model.plane = scene.geometry.formulation == Formulation::PlaneStress ? PlaneKind::Stress
                                                                       : PlaneKind::Strain;
  model.depth = scene.geometry.formulation == Formulation::PlaneStress ? scene.geometry.depth : 1.0;
  model.gravity = {scene.solver.gravity[0], scene.solver.gravity[1]};
  model.friction = scene.solver.contact.friction;

  // Bodies and the material of each.
  std::vector<std::string> body_material(mesh.body_names.size());
  for (std::size_t b = 0; b < mesh.body_names.size(); ++b) {
    BodyInfo info;
    info.name = mesh.body_names[b];
    if (info.name == "impactor") {
      info.is_impactor = true;
      body_material[b] = scene.impactor.material;
      info.rigid = scene.impactor.rigid ||
                   scene.material(scene.impactor.material).model == MaterialModel::Rigid;
    } else if (info.name.rfind("support_", 0) == 0) {
      const std::string support = info.name.substr(8);
      auto it = std::find_if(scene.geometry.supports.begin(), scene.geometry.supports.end(),
                             [&](const Support& s) { return s.name == support; });
      if (it == scene.geometry.supports.end() || it->type != SupportType::RubberStrip)
        meshError(mesh, "body '" + info.name + "' is not a rubber strip of the scene");
      body_material[b] = it->material;
    }
    model.bodies.push_back(info);
  }

  // Material table: one law per scene material used.
  std::map<std::string, std::int32_t> law_index;
  auto lawOf = [&](const std::string& name) {
    auto [it, inserted] = law_index.try_emplace(name, static_cast<std::int32_t>(model.laws.size()));
    if (inserted) {
      const Material& m = scene.material(name);
      model.laws.push_back(lawFor(m, model.plane));
      model.material_names.push_back(name);
      model.law_stiffness.push_back(m.stiffness());
      model.history_terms = std::max(model.history_terms, m.prony.size());
    }
    return it->second;
  };

  // Node splitting in the fracture zones (a plain copy of the mesh without any).
  SplitTopology split;
  if (fractures) {
    split = splitFractureZones(mesh.nodeCount(), mesh.cell_nodes, mesh.cell_fracture);
    renumberForLocality(split);
  } else {
    split.cell_nodes = mesh.cell_nodes;
    split.original_node.resize(mesh.nodeCount());
    std::iota(split.original_node.begin(), split.original_node.end(), 0);
  }
  const NodeCopies copies = copiesOf(mesh.nodeCount(), split.original_node);

  // Nodes.
  const std::size_t nn = split.original_node.size();
  NodeState& nodes = model.nodes;
  nodes.dim = 2;
  nodes.x0.resize(2 * nn);
  for (std::size_t i = 0; i < nn; ++i) {
    const auto m = static_cast<std::size_t>(split.original_node[i]);
    nodes.x0[2 * i] = mesh.x[2 * m];
    nodes.x0[2 * i + 1] = mesh.x[2 * m + 1];
  }
  nodes.x = nodes.x0;
  nodes.v.assign(2 * nn, 0.0);
  nodes.f.assign(2 * nn, 0.0);
  nodes.mass.assign(nn, 0.0);
  nodes.fixed.assign(2 * nn, 0);
  nodes.fixed_velocity.assign(2 * nn, 0.0);
  nodes.body.assign(nn, -1);

  // Elements.
  const std::size_t ne = mesh.cellCount();
  ElementState& el = model.elements;
  el.nodes = split.cell_nodes;
  el.material.resize(ne);
  el.body = mesh.cell_body;
  el.ply = mesh.cell_ply;
  el.inv_ref.resize(4 * ne);
  el.area0.resize(ne);
  el.stress.assign(4 * ne, 0.0);
  el.strain_energy.assign(ne, 0.0);
  el.nodal_force.assign(6 * ne, 0.0);
  for (std::size_t e = 0; e < ne; ++e) {
    const int ply = mesh.cell_ply[e];
    const std::string& material =
        ply >= 0 ? scene.geometry.plies[ply].material : body_material[mesh.cell_body[e]];
    el.material[e] = lawOf(material);
    const std::int32_t* c = &el.nodes[3 * e];
    if (!referenceGeometry(&nodes.x0[2 * c[0]], &nodes.x0[2 * c[1]], &nodes.x0[2 * c[2]],
                           &el.inv_ref[4 * e], el.area0[e]))
      meshError(mesh, fmt::format("element {} is degenerate or clockwise", mesh.cell_tags[e]));
    const double m = model.laws[el.material[e]].density * el.area0[e] * model.depth / 3.0;
    for (int k = 0; k < 3; ++k) {
      nodes.mass[c[k]] += m;
      nodes.body[c[k]] = mesh.cell_body[e];
    }
  }
  // Viscous damping eta = 2 xi h sqrt(E rho) (PHYSICS.md section 2), with h the mean element size
  // of the material: one eta per material, so xi is the fraction of critical damping of that
  // material's smallest-wavelength mode on its typical element.
  {
    std::vector<double> size_sum(model.laws.size(), 0.0);
    std::vector<std::size_t> size_count(model.laws.size(), 0);
    for (std::size_t e = 0; e < ne; ++e) {
      size_sum[el.material[e]] += std::sqrt(2.0 * el.area0[e]);
      size_count[el.material[e]] += 1;
    }
    for (std::size_t k = 0; k < model.laws.size(); ++k) {
      const Material& m = scene.material(model.material_names[k]);
      if (m.damping_ratio <= 0.0 || size_count[k] == 0) continue;
      const double h = size_sum[k] / static_cast<double>(size_count[k]);
      const double eta = 2.0 * m.damping_ratio * h * std::sqrt(m.stiffness() * m.density);
      model.laws[k].neo_hookean.eta = eta;
      model.laws[k].prony.eta = eta;
    }
  }
  // A history slot for each viscoelastic element only: the glass of a laminate keeps none.
  el.assignHistory(
      model.history_terms > 0 ? pronyHistoryStride(model.history_terms) : 0, [&](std::size_t e) {
        return model.laws[static_cast<std::size_t>(el.material[e])].kind == LawKind::Viscoelastic;
      });
  model.incidence = buildNodeIncidence(nn, el.nodes, 3);
  model.element_tags = mesh.cell_tags;
  model.node_tags = mesh.node_tags;
  if (fractures) model.mesh_node = split.original_node;

  // Supports from the mesh's groups.
  for (std::size_t k = 0; k < scene.geometry.supports.size(); ++k) {
    const Support& s = scene.geometry.supports[k];
    const std::string key = fmt::format("geometry.supports[{}] ({})", k, s.name);
    switch (s.type) {
      case SupportType::Simple:  // a roller: the vertical displacement is held
        fixDofs(nodes, requireNodeSet(mesh, "support_" + s.name, key), copies, false, true);
        break;
      case SupportType::Clamped:
        fixDofs(nodes, requireNodeSet(mesh, "support_" + s.name, key), copies, true, true);
        break;
      case SupportType::RubberStrip:
        fixDofs(nodes, requireNodeSet(mesh, "support_" + s.name + "_base", key), copies, true,
                true);
        break;
    }
  }
  if (scene.geometry.symmetry == Symmetry::Half)
    fixDofs(nodes, requireNodeSet(mesh, "symmetry_x", "geometry.symmetry"), copies, true, false);

  // The impactor's initial velocity: speed along the direction tilted `angle` from the downward
  // normal towards +x.
  if (impactor_body >= 0) {
    const double vx = scene.impactor.speed * std::sin(scene.impactor.angle);
    const double vy = -scene.impactor.speed * std::cos(scene.impactor.angle);
    for (std::size_t n = 0; n < nn; ++n) {
      if (nodes.body[n] != impactor_body) continue;
      model.impactor_nodes.push_back(static_cast<std::int32_t>(n));
      if (!nodes.fixed[2 * n]) nodes.v[2 * n] = vx;
      if (!nodes.fixed[2 * n + 1]) nodes.v[2 * n + 1] = vy;
    }
  }

  // Contact: surface elements (an edge used by no other element of the same contact group).
  // Bonded bodies (the laminate and its rubber strips) form one group, the impactor another.
  model.contact_group.assign(ne, -1);
  model.contact_penalty.assign(ne, 0.0);
  model.contact_penalty_automatic = !(scene.solver.contact.penalty_factor > 0.0);
  // The automatic factor needs the finished model (its contact elements and masses): unit first.
  model.contact_penalty_factor =
      model.contact_penalty_automatic ? 1.0 : scene.solver.contact.penalty_factor;
  for (std::size_t e = 0; e < ne; ++e) {
    model.contact_group[e] = mesh.cell_body[e] == impactor_body ? 1 : 0;
    model.contact_penalty[e] = model.contact_penalty_factor * model.law_stiffness[el.material[e]];
  }
  if (impactor_body >= 0 || any_zone) {
    // On the mesh's own connectivity: split nodes would make every zone element look like surface.
    std::unordered_map<std::uint64_t, int> edge_uses;
    edge_uses.reserve(3 * ne);
    auto key = [](std::int32_t a, std::int32_t b) {
      if (a > b) std::swap(a, b);
      return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
    };
    for (std::size_t e = 0; e < ne; ++e) {
      const std::int32_t* c = &mesh.cell_nodes[3 * e];
      for (int k = 0; k < 3; ++k) edge_uses[key(c[k], c[(k + 1) % 3])] += 1;
    }
    for (std::size_t e = 0; e < ne; ++e) {
      const std::int32_t* c = &mesh.cell_nodes[3 * e];
      for (int k = 0; k < 3; ++k) {
        if (edge_uses[key(c[k], c[(k + 1) % 3])] == 1) {
          model.contact_active.push_back(static_cast<std::int32_t>(e));
          break;
        }
      }
    }
  }

  // Joints: one material per material pair met, then each joint's length and strength.
  if (fractures) {
    JointState& joints = model.joints;
    const std::size_t nj = split.joint_cells.size() / 2;
    joints.resize(nj);
    joints.nodes = split.joint_nodes;
    joints.elements = split.joint_cells;
    std::map<std::pair<std::string, std::string>, std::int32_t> joint_material_index;
    std::vector<PendingJointMaterial> pending;
    auto materialOf = [&](std::int32_t e) -> const std::string& {
      return model
          .material_names[static_cast<std::size_t>(el.material[static_cast<std::size_t>(e)])];
    };
    for (std::size_t j = 0; j < nj; ++j) {
      const std::string& a = materialOf(joints.elements[2 * j]);
      const std::string& b = materialOf(joints.elements[2 * j + 1]);
      const auto pair = std::minmax(a, b);
      auto [it, inserted] = joint_material_index.try_emplace(
          std::make_pair(pair.first, pair.second), static_cast<std::int32_t>(pending.size()));
      if (inserted) pending.push_back(jointMaterialFor(scene, a, b));
      joints.material[j] = it->second;
      const double* p0 = &nodes.x0[2 * static_cast<std::size_t>(joints.nodes[4 * j])];
      const double* p1 = &nodes.x0[2 * static_cast<std::size_t>(joints.nodes[4 * j + 1])];
      joints.length0[j] = std::hypot(p1[0] - p0[0], p1[1] - p0[1]);
    }
    std::vector<double> longest(pending.size(), 0.0);
    for (std::size_t j = 0; j < nj; ++j) {
      double& l = longest[static_cast<std::size_t>(joints.material[j])];
      l = std::max(l, joints.length0[j]);
    }
    std::vector<const FractureProperties*> properties;
    for (std::size_t k = 0; k < pending.size(); ++k) {
      properties.push_back(pending[k].properties);
      model.joint_materials.push_back(
          finishJointMaterial(scene, std::move(pending[k]), longest[k]));
    }
    // Weibull strengths: one seeded stream per joint material, drawn in joint order.
    for (std::size_t k = 0; k < model.joint_materials.size(); ++k) {
      const JointMaterial& jm = model.joint_materials[k];
      if (jm.weibull_modulus <= 0.0) continue;
      const FractureProperties* f = properties[k];
      std::seed_seq seq{static_cast<std::uint64_t>(f->weibull_seed), static_cast<std::uint64_t>(k)};
      std::mt19937_64 rng(seq);
      for (std::size_t j = 0; j < nj; ++j) {
        if (joints.material[j] != static_cast<std::int32_t>(k)) continue;
        const double ratio =
            f->weibull_reference_length ? joints.length0[j] / *f->weibull_reference_length : 1.0;
        joints.strength[j] = strengthFactor(openUnitVariate(rng), jm.weibull_modulus, ratio);
      }
    }
    model.joint_incidence = buildNodeIncidence(nn, joints.nodes, 4);
    model.released_offsets.assign(ne + 1, 0);
    for (std::int32_t e : joints.elements)
      ++model.released_offsets[static_cast<std::size_t>(e) + 1];
    for (std::size_t e = 0; e < ne; ++e) model.released_offsets[e + 1] += model.released_offsets[e];
    model.released_partners.assign(joints.elements.size(), kFreePartnerSlot);
    // Every laminate element may end up on a crack face, and the elements of the joints search
    // for contact from the start. Adding them only when a joint breaks would let a fragment pass
    // unseen into the intact elements ahead of it, and their first contact, born deep, push it
    // out with energy nothing had stored (measured: several joules in laminate_2d_ball).
    // Neighbours never pair (they touch through their joints), so intact zones add few couples.
    model.self_contact.assign(ne, 0);
    for (std::size_t e = 0; e < ne; ++e) model.self_contact[e] = model.contact_group[e] == 0;
    std::vector<std::uint8_t> active(ne, 0);
    for (std::int32_t e : model.contact_active) active[static_cast<std::size_t>(e)] = 1;
    for (std::int32_t e : joints.elements) active[static_cast<std::size_t>(e)] = 1;
    model.contact_active.clear();
    for (std::size_t e = 0; e < ne; ++e)
      if (active[e]) model.contact_active.push_back(static_cast<std::int32_t>(e));
  }
  if (on_demand) setUpOnDemandFracture(scene, cell_fracture, model);
  if (model.contact_penalty_automatic) {
    model.contact_penalty_factor = automaticContactPenaltyFactor(model);
    for (double& p : model.contact_penalty) p *= model.contact_penalty_factor;
  }
  return model;
}

}  // namespace fdem::solver
