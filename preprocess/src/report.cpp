// mesh_report.json and its terminal summary: what the mesh costs (elements, joints, dt) and
// whether it can be trusted (the checks).
#include "fdem/preprocess/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <unordered_map>

#include "fdem/common/stable_step.hpp"

namespace fdem::preprocess {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

struct Stats {
  double min = INFINITY, max = -INFINITY, sum = 0.0;
  std::size_t n = 0;
  void add(double v) {
    min = std::min(min, v);
    max = std::max(max, v);
    sum += v;
    ++n;
  }
  nlohmann::json json(double scale = 1.0) const {
    if (n == 0) return nlohmann::json::object();
    return {
        {"min", min * scale}, {"mean", sum / static_cast<double>(n) * scale}, {"max", max * scale}};
  }
};

// The material of a cell: its ply's, or its body's.
const Material& cellMaterial(const Scene& scene, const MeshData& mesh, std::size_t c) {
  const int ply = mesh.cell_ply[c];
  if (ply >= 0) return scene.material(mesh.plies[ply].material);
  return scene.material(mesh.bodies[mesh.cell_body[c]].material);
}

}  // namespace

CheckOptions checkOptionsFor(const Scene& scene) {
  CheckOptions o;
  const MeshChecks& c = scene.mesh.checks;
  o.min_angle_warning = c.min_angle_warning;
  o.min_angle_error = c.min_angle_error;
  o.aspect_ratio_warning = c.aspect_ratio_warning;
  o.aspect_ratio_error = c.aspect_ratio_error;
  o.downgrade = c.downgrade;
  if (scene.impactor.present) o.impactor_gap = scene.impactor.gap;
  for (std::size_t i = 0; i < scene.geometry.plies.size(); ++i) {
    const Ply& p = scene.geometry.plies[i];
    o.min_elements_through_ply.push_back(p.min_elements > 0 ? p.min_elements
                                                            : scene.mesh.min_elements_through_ply);
    double lcz = 0.0;
    const Material& m = scene.material(p.material);
    if (scene.plyMayFracture(i)) lcz = m.cohesiveZoneLength();
    o.cohesive_zone_length.push_back(lcz);
  }
  if (scene.mesh.impact_zone) {
    CheckOptions::ImpactZone z;
    z.center = scene.impactor.impact_point;
    z.radius = scene.mesh.impact_zone->radius;
    z.element_size = scene.mesh.impact_zone->element_size;
    z.size_tolerance = c.size_tolerance;
    if (scene.mesh.impact_zone->around_point) z.point_height = scene.geometry.totalThickness();
    o.impact_zone = z;
  }
  return o;
}

TimeStepEstimate estimateTimeStep(const Scene& scene, const MeshData& mesh) {
  TimeStepEstimate e;
  e.elastic = e.with_joints = e.with_contact = INFINITY;
  const std::vector<double> h = elementMinAltitude(mesh);
  const Formulation f = scene.geometry.formulation;
  // The contact bound at a factor of 1, scaled below by the scene's factor (or the automatic one).
  double unit_contact = INFINITY;
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    const Material& m = cellMaterial(scene, mesh, c);
    if (m.model == MaterialModel::Rigid ||
        (mesh.bodies[mesh.cell_body[c]].kind == BodyKind::Impactor && scene.impactor.rigid))
      continue;
    // dt < 2 / omega with omega = 2 c_p / h (elastic), (2 / h) sqrt(p / rho) (joints) and
    // sqrt(6) (2 / h) sqrt(p_c / rho) (contact), h the smallest altitude.
    const double dt_elastic = h[c] / m.pWaveSpeed(f);
    if (dt_elastic < e.elastic) {
      e.elastic = dt_elastic;
      e.controlling_cell = c;
      e.controlling_body = mesh.bodies[mesh.cell_body[c]].name;
    }
    double dt_joint = dt_elastic;
    // On demand no joint is there from the start, and the ones that open take the slope the step
    // allows (docs/theory.md, "On-demand fracture"): only pre-inserted joints bound the step.
    const bool pre_inserted = scene.solver.fracture_insertion == SolverSpec::Insertion::Intrinsic;
    if (pre_inserted && mesh.cell_fracture[c] && m.fracture) {
      dt_joint = std::min(dt_joint,
                          h[c] / std::sqrt(m.fracture->penalty_factor * m.stiffness() / m.density));
    }
    e.with_joints = std::min(e.with_joints, dt_joint);
    // As the solver: p_c = penalty_factor x the cell's own stiffness, rho its density. The solver
    // applies it only to the elements that may touch (surface elements; every laminate element
    // when there are fracture zones); the mesher, which does not know those, to every deformable
    // cell, so the estimate is at most the solver's.
    unit_contact =
        std::min(unit_contact, h[c] / (kContactOmegaFactor * std::sqrt(m.stiffness() / m.density)));
  }
  double factor = scene.solver.contact.penalty_factor;
  if (!(factor > 0.0)) {
    // The solver's automatic factor: the contact bound no shorter than the elements' and joints'.
    const double ratio = unit_contact / e.with_joints;
    factor = std::isfinite(ratio) ? std::min(1.0, ratio * ratio) : 1.0;
  }
  e.contact_penalty_factor = factor;
  // As the solver: the contact's omega^2 adds to the elements' and joints'.
  const double contact = unit_contact / std::sqrt(factor);
  e.contact = contact;
  e.with_contact =
      std::isfinite(contact)
          ? 1.0 / std::sqrt(1.0 / (e.with_joints * e.with_joints) + 1.0 / (contact * contact))
          : e.with_joints;
  return e;
}

JointEstimate estimateJoints(const MeshData& mesh) {
  JointEstimate j;
  const int npc = mesh.nodesPerCell();
  const int facet_nodes = npc - 1;
  // Facets keyed by their sorted node indices; count the fracture-zone cells that use each.
  std::unordered_map<std::string, std::pair<int, std::size_t>> facets;  // key -> (uses, first cell)
  std::size_t split_nodes = 0;
  std::vector<std::uint8_t> node_in_continuum(mesh.nodes.size(), 0);
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    if (!mesh.cell_fracture[c]) {
      for (int k = 0; k < npc; ++k) node_in_continuum[mesh.cells[c][k]] = 1;
      continue;
    }
    split_nodes += static_cast<std::size_t>(npc);
    for (int skip = 0; skip < npc; ++skip) {
      std::array<std::size_t, 3> f{};
      int n = 0;
      for (int k = 0; k < npc; ++k) {
        if (k != skip) f[n++] = mesh.cells[c][k];
      }
      if (facet_nodes == 2) {
        if (f[1] < f[0]) std::swap(f[0], f[1]);
      } else {
        std::sort(f.begin(), f.end());
      }
      std::string key(reinterpret_cast<const char*>(f.data()), sizeof(std::size_t) * facet_nodes);
      auto [it, inserted] = facets.try_emplace(key, 0, c);
      it->second.first += 1;
      if (!inserted && it->second.first == 2) {
        ++j.joints;
        auto name = [&](std::size_t cell) {
          const int ply = mesh.cell_ply[cell];
          return ply >= 0 ? mesh.plies[ply].material : mesh.bodies[mesh.cell_body[cell]].material;
        };
        std::string a = name(it->second.second), b = name(c);
        if (b < a) std::swap(a, b);
        j.by_pair[a + "-" + b] += 1;
      }
    }
  }
  std::size_t continuum_nodes = 0;
  for (std::uint8_t v : node_in_continuum) continuum_nodes += v;
  j.nodes_after_split = split_nodes + continuum_nodes;
  return j;
}

nlohmann::json buildMeshReport(const Scene& scene, const std::string& scene_hash,
                               const MeshOutput& out, const std::vector<CheckResult>& checks,
                               double check_seconds) {
  const MeshData& mesh = out.mesh;
  nlohmann::json r;
  r["fdem_version"] = FDEM_VERSION;
  r["scene"] = {{"name", scene.name}, {"file", scene.file}, {"sha256", scene_hash}};
  r["dimension"] = mesh.dimension;
  r["element_type"] = mesh.dimension == 2 ? "triangle3" : "tetrahedron4";
  r["counts"] = {{"nodes", mesh.nodes.size()}, {"elements", mesh.cells.size()}};
  nlohmann::json groups = nlohmann::json::object();
  for (const auto& [name, g] : mesh.groups)
    groups[name] = {{"dimension", g.dimension}, {"elements", g.elements}};
  r["groups"] = groups;

  const std::vector<double> size = elementSize(mesh);
  const std::vector<double> quality = elementQuality(mesh);
  const std::vector<double> angle = elementMinAngle(mesh);
  Stats all_size, all_quality, all_angle;
  std::vector<Stats> ply_size(mesh.plies.size());
  std::vector<std::size_t> ply_count(mesh.plies.size(), 0), ply_fracture(mesh.plies.size(), 0);
  std::map<std::string, std::size_t> body_count;
  for (std::size_t c = 0; c < mesh.cells.size(); ++c) {
    all_size.add(size[c]);
    all_quality.add(quality[c]);
    all_angle.add(angle[c]);
    body_count[mesh.bodies[mesh.cell_body[c]].name] += 1;
    if (const int p = mesh.cell_ply[c]; p >= 0) {
      ply_size[p].add(size[c]);
      ply_count[p] += 1;
      ply_fracture[p] += mesh.cell_fracture[c];
    }
  }
  r["element_size"] = all_size.json();
  r["quality"] = {{"radius_ratio", all_quality.json()}, {"min_angle_deg", all_angle.json(kDeg)}};
  nlohmann::json bodies = nlohmann::json::object();
  for (const auto& [name, n] : body_count) bodies[name] = n;
  r["bodies"] = bodies;

  nlohmann::json plies = nlohmann::json::array();
  for (std::size_t i = 0; i < mesh.plies.size(); ++i) {
    const Material& m = scene.material(mesh.plies[i].material);
    nlohmann::json p = {{"name", mesh.plies[i].name},
                        {"material", mesh.plies[i].material},
                        {"thickness", mesh.plies[i].top - mesh.plies[i].bottom},
                        {"elements", ply_count[i]},
                        {"fracture_zone_elements", ply_fracture[i]},
                        {"element_size", ply_size[i].json()},
                        {"p_wave_speed", m.pWaveSpeed(scene.geometry.formulation)}};
    if (scene.plyMayFracture(i) && m.fracture) p["cohesive_zone_length"] = m.cohesiveZoneLength();
    plies.push_back(p);
  }
  r["plies"] = plies;

  const TimeStepEstimate dt = estimateTimeStep(scene, mesh);
  r["stable_time_step"] = {
      {"elastic", dt.elastic},
      {"with_joints", dt.with_joints},
      {"with_contact", dt.with_contact},
      {"contact_penalty_factor", dt.contact_penalty_factor},
      {"contact_alone", dt.contact},
      {"safety", scene.solver.time_step_safety},
      {"suggested", scene.solver.time_step_safety * dt.with_contact},
      {"controlling_element",
       mesh.cell_tags.empty() ? dt.controlling_cell : mesh.cell_tags[dt.controlling_cell]},
      {"controlling_body", dt.controlling_body},
      {"note",
       "dt < h_min / c_p per element, h_min / sqrt(p / rho) for the joint penalty and "
       "h_min / (sqrt(6) sqrt(p_c / rho)) for the contact penalty, as the solver; with_contact "
       "adds the contact's omega^2 to the elements' and joints' (docs/theory.md, Stable time "
       "step)"}};
  const JointEstimate joints = estimateJoints(mesh);
  nlohmann::json pairs = nlohmann::json::object();
  for (const auto& [pair, n] : joints.by_pair) pairs[pair] = n;
  r["joints_estimate"] = {{"joints", joints.joints},
                          {"nodes_after_split", joints.nodes_after_split},
                          {"by_material_pair", pairs}};

  nlohmann::json cj = nlohmann::json::array();
  nlohmann::json warnings = nlohmann::json::array();
  bool passed = true;
  for (const CheckResult& c : checks) {
    cj.push_back({{"name", c.name},
                  {"status", toString(c.status)},
                  {"message", c.message},
                  {"downgraded", c.downgraded},
                  {"details", c.details}});
    if (c.status == CheckStatus::Warning) warnings.push_back(c.name + ": " + c.message);
    if (c.status == CheckStatus::Fail) passed = false;
  }
  r["checks"] = cj;
  r["checks_passed"] = passed;
  r["warnings"] = warnings;
  r["timings"] = {{"geometry", out.timings.geometry},
                  {"meshing", out.timings.meshing},
                  {"extraction_and_write", out.timings.extraction},
                  {"checks", check_seconds}};
  return r;
}

std::string summarizeMeshReport(const nlohmann::json& r) {
  std::string s;
  s += fmt::format("mesh: {} nodes, {} {}s ({}D)\n", r["counts"]["nodes"].get<std::size_t>(),
                   r["counts"]["elements"].get<std::size_t>(), r["element_type"].get<std::string>(),
                   r["dimension"].get<int>());
  for (const auto& p : r["plies"]) {
    const auto& es = p["element_size"];
    s += fmt::format("  ply {:<12} {:>9} elements, size {:.3g}-{:.3g} mm",
                     p["name"].get<std::string>(), p["elements"].get<std::size_t>(),
                     es.value("min", 0.0) * 1e3, es.value("max", 0.0) * 1e3);
    if (p.contains("cohesive_zone_length"))
      s += fmt::format(", l_cz {:.3g} mm", p["cohesive_zone_length"].get<double>() * 1e3);
    s += "\n";
  }
  const auto& dt = r["stable_time_step"];
  s += fmt::format("  stable dt: {:.3g} ns elastic, {:.3g} ns with joint and contact penalties\n",
                   dt["elastic"].get<double>() * 1e9, dt["with_contact"].get<double>() * 1e9);
  s += fmt::format("  joints (estimate): {}, nodes after splitting: {}\n",
                   r["joints_estimate"]["joints"].get<std::size_t>(),
                   r["joints_estimate"]["nodes_after_split"].get<std::size_t>());
  for (const auto& c : r["checks"]) {
    s += fmt::format("  [{}] {}: {}\n", c["status"].get<std::string>(),
                     c["name"].get<std::string>(), c["message"].get<std::string>());
  }
  return s;
}

}  // namespace fdem::preprocess
