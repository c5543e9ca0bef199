// P1 (VERIFICATION.md): the Hertzian cone crack, plane strain. A steel cylinder (R = 5 mm) strikes
// a thick glass block at 50 m/s; the first fracture on each side of the impact axis must be a
// flank that meets the surface outside the contact and runs outward as it goes down (a cone, not
// a median or an inverted pair), straight, the two flanks mirror images of each other. The test
// fits each flank with a line and prints its angle to the surface, start radius / a, depth and
// fit residual.
//
// What the reference is in plane strain. The 22 deg of VERIFICATION.md (half-angle 68 deg) is the
// axisymmetric cone under a sphere: Hertz's point contact leaves a radial tension
// (1 - 2 nu) p0 / 3 on the surface at the contact edge, and the crack follows the trajectories
// of that field. Under a frictionless line contact (McEwen's plane-strain field) the surface just
// outside the contact carries no stress at all, and no point of the half-plane is in tension (the
// largest principal stress is <= 0 everywhere, checked numerically over the quarter plane): a
// quasi-static 2D cone cannot form. A 2D cone is driven dynamically, by the surface tension that
// the expanding contact radiates at its edge, so its angle follows the dynamic stress field and
// need not be 22 deg; no published plane-strain value was found (searched: cylinder line-contact
// cone cracks, 2D FEM-DEM / peridynamic cone cracks). The test therefore measures and prints the
// angle and asserts only that it is inclined (between the surface-parallel lateral cracks and the
// vertical median crack). Measured: 42 deg on this mesh; 29 to 47 deg over six meshes (jitter
// seeds 7 and 11 at 0.04 and 0.03 mm, seed 7 at 0.025 mm, a full gmsh mesh not mirrored), 35 +- 7
// deg, with no trend under refinement (0.04 / 0.03 / 0.025 mm: 42 / 29 / 47 deg for seed 7): the
// angle is set by the mesh within that band. At 20 m/s no cone forms within 1 us: the dynamic
// tension stays below f_t.
//
// Setup choices, each because the cone is otherwise hidden:
// - The mesh is a gmsh half model mirrored about x = 0, so the scene is symmetric to round-off
//   and any asymmetry comes from the solver (its element, joint and contact orders are not
//   mirror symmetric). `geometry.symmetry: half` would make symmetry trivial and suppress the
//   median crack, so it is not used. (The full gmsh mesh, not mirrored, gives flanks at 30.4 and
//   29.3 deg whose mouths differ by one element.)
// - The interior nodes are moved randomly by up to 25 % of their shortest edge before mirroring:
//   a frontal-Delaunay mesh of uniform size is a near-regular lattice whose edges, the only paths
//   a crack can take, run at 30, 90 and 150 deg; on it the cracks came out as families of lattice
//   lines.
// - Glass cohesion (shear strength) 400 MPa with mu_i = 0.5: the Mohr-Coulomb compressive
//   strength 2 c cos(phi) / (1 - sin(phi)) is then 1.3 GPa, as for glass. With the default
//   c = f_t the glass under the contact fails in shear first: the first joint breaks in mode II
//   at 0.10 us, 0.045 mm from the axis and 0.064 mm deep, and 564 of the 581 joints broken by
//   0.5 us are mode II (this test then fails: its main crack runs inward at 68 deg).
// - Only a 1.5 mm surface ply within 1.2 mm of the axis fractures, and the run stops at 0.5 us,
//   when the flanks are about 1 mm long: later, parallel flanks and crushing under the contact
//   fill the zone.
// - Resolution 0.04 mm at the contact: a / 5 when the cone starts (a = 0.20 mm), l_cz / 7 for
//   the cohesive zone (0.28 mm). VERIFICATION.md asks for a / 20, 0.01 mm here: about 60 times
//   the cost (16 times the elements, 4 times the steps), beyond a ctest; 0.03 and 0.025 mm did
//   not narrow the angle (above).
#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "../common/figures.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/solver/mesh_reader.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/simulation.hpp"

namespace fdem::solver {
namespace {

constexpr double kBlockThickness = 8e-3;  // m; the top face is at y = kBlockThickness
constexpr double kFineSize = 0.04e-3;     // m, element size at the contact
constexpr double kCylinderRadius = 5e-3;  // m
constexpr double kEndTime = 0.5e-6;       // s

// A full (half_model false) or half scene: an 8 mm glass block, 16 mm wide, on a rigid base, whose
// top 1.5 mm within 1.2 mm of the axis may fracture, struck by a steel cylinder at 50 m/s.
std::string coneSceneText(bool half_model) {
  return std::string(R"(name: cone_p1
geometry:
  dimension: 2d
  formulation: plane_strain
  span: 16 mm
  symmetry: )") +
         (half_model ? "half" : "none") + R"(
  plies:
    - {name: surface, material: glass, thickness: 1.5 mm}
    - {name: base, material: glass, thickness: 6.5 mm}
  supports:
    - {name: bed, type: clamped, edges: [bottom]}
impactor: {shape: cylinder, radius: 5 mm, material: steel, gap: 0.002 mm, velocity: 50 m/s}
mesh:
  element_size: 1 mm
  impact_zone: {shape: around_point, radius: 1.2 mm, element_size: 0.04 mm, transition: 2 mm}
  min_elements_through_ply: 4
  fracture:
    - {plies: [surface], radius: 1.2 mm}
materials:
  glass:
    E: 70 GPa
    nu: 0.22
    density: 2500 kg/m3
    fracture:
      tensile_strength: 45 MPa
      fracture_energy_I: 8 J/m2
      shear_strength: 400 MPa
      internal_friction: 0.5
      fracture_energy_II: 50 J/m2
  steel: {E: 210 GPa, nu: 0.3, density: 7850 kg/m3}
solver:
  end_time: 0.5 us
  output_interval: 0.5 us
  contact: {penalty_factor: 20, friction: 0.1}
  fracture_insertion: intrinsic
)";
}

// Moves every interior node of the laminate by up to `fraction` of its shortest edge, in a
// random direction (seeded). Nodes on a body's boundary (its faces, the symmetry line) stay, so
// the geometry and the mirror line are unchanged; nodes on internal lines (the interface of the
// two glass plies, the edge of the fracture zone) move too, which only roughens those lines.
void jitterInteriorNodes(MeshModel& mesh, double fraction, unsigned seed) {
  const std::size_t nn = mesh.nodeCount();
  const int laminate = mesh.bodyIndex("laminate");
  std::map<std::pair<std::int32_t, std::int32_t>, int> edge_uses;
  std::vector<std::uint8_t> movable(nn, 0);
  for (std::size_t c = 0; c < mesh.cellCount(); ++c) {
    for (int k = 0; k < 3; ++k) {
      const std::int32_t a = mesh.cell_nodes[3 * c + static_cast<std::size_t>(k)];
      const std::int32_t b = mesh.cell_nodes[3 * c + static_cast<std::size_t>((k + 1) % 3)];
      edge_uses[std::minmax(a, b)] += 1;
      if (mesh.cell_body[c] == laminate) movable[a] = 1;
    }
  }
  for (std::size_t c = 0; c < mesh.cellCount(); ++c)
    if (mesh.cell_body[c] != laminate)
      for (int k = 0; k < 3; ++k) movable[mesh.cell_nodes[3 * c + static_cast<std::size_t>(k)]] = 0;
  std::vector<double> shortest(nn, std::numeric_limits<double>::infinity());
  for (const auto& [edge, uses] : edge_uses) {
    const auto [a, b] = edge;
    const double length =
        std::hypot(mesh.x[2 * a] - mesh.x[2 * b], mesh.x[2 * a + 1] - mesh.x[2 * b + 1]);
    shortest[a] = std::min(shortest[a], length);
    shortest[b] = std::min(shortest[b], length);
    if (uses == 1) movable[a] = movable[b] = 0;  // a boundary edge
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (std::size_t n = 0; n < nn; ++n) {
    // Drawn for every node, so that the moves do not depend on which nodes are movable.
    const double r = fraction * shortest[n] * std::sqrt(unit(rng));
    const double phi = 2.0 * std::numbers::pi * unit(rng);
    if (!movable[n]) continue;
    mesh.x[2 * n] += r * std::cos(phi);
    mesh.x[2 * n + 1] += r * std::sin(phi);
  }
}

// The full mesh of a half mesh (x >= 0): every node off the line x = 0 gets its mirror image,
// every cell a mirrored copy (two nodes swapped to stay counter-clockwise), every node group the
// images of its nodes. The symmetry group goes: the full model has no cut.
MeshModel mirroredAboutAxis(const MeshModel& half) {
  MeshModel full = half;
  const std::size_t nn = half.nodeCount();
  std::vector<std::int32_t> image(nn);
  std::size_t next_node_tag = *std::max_element(half.node_tags.begin(), half.node_tags.end()) + 1;
  for (std::size_t n = 0; n < nn; ++n) {
    if (half.x[2 * n] == 0.0) {  // gmsh puts the nodes of the cut exactly on it
      image[n] = static_cast<std::int32_t>(n);
      continue;
    }
    image[n] = static_cast<std::int32_t>(full.node_tags.size());
    full.x.push_back(-half.x[2 * n]);
    full.x.push_back(half.x[2 * n + 1]);
    full.node_tags.push_back(next_node_tag++);
  }
  std::size_t next_cell_tag = *std::max_element(half.cell_tags.begin(), half.cell_tags.end()) + 1;
  for (std::size_t c = 0; c < half.cellCount(); ++c) {
    const std::int32_t* t = &half.cell_nodes[3 * c];
    full.cell_nodes.insert(full.cell_nodes.end(), {image[t[0]], image[t[2]], image[t[1]]});
    full.cell_tags.push_back(next_cell_tag++);
    full.cell_ply.push_back(half.cell_ply[c]);
    full.cell_body.push_back(half.cell_body[c]);
    full.cell_fracture.push_back(half.cell_fracture[c]);
  }
  full.node_sets.erase("symmetry_x");
  for (auto& [name, nodes] : full.node_sets) {
    const std::size_t original = nodes.size();
    for (std::size_t k = 0; k < original; ++k) nodes.push_back(image[nodes[k]]);
    std::sort(nodes.begin(), nodes.end());
    nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  }
  return full;
}

// A broken joint in the reference configuration.
struct BrokenJoint {
  double mid[2] = {0, 0};
  double end[2][2] = {{0, 0}, {0, 0}};
  bool end_at_surface[2] = {false, false};  // the end is a node of the top face
  double length = 0.0;
  double time = 0.0;  // s, when it broke
  bool atSurface() const { return end_at_surface[0] || end_at_surface[1]; }
};

// Contact half-width on one side of the axis, from the second moment of the contact pressure:
// for Hertz's p0 sqrt(1 - x^2 / a^2), <x^2> = a^2 / 4 on each half (test_hertz measures V3 the
// same way). A sample averages the nodal forces over a window, which smooths the penalty's
// ringing.
struct ContactSample {
  double time = 0.0;
  double half_width[2] = {0, 0};  // m, left (x < 0) and right
  double force = 0.0;             // N/m, on the impactor, upward
};

// The main crack on one side and its line fit.
struct Flank {
  std::vector<BrokenJoint> joints;  // its main path, from the surface (or its first joint) down
  std::size_t crack_joints = 0;     // joints of the first crack, branches included
  double start[2] = {0, 0};         // m, where it nucleated: its first joint's upper end
  double nucleation_time = 0.0;     // s, when its first joint broke
  double nucleation_radius = 0.0;   // m, distance of that joint's midpoint from the axis
  // Where it meets the top face: the surface end of its first joint there (none: mouth_time < 0).
  double mouth[2] = {0, 0};
  double mouth_time = -1.0;       // s
  double direction[2] = {0, 0};   // unit, of the fitted line, pointing down
  double angle_to_surface = 0.0;  // deg, 0 along the surface, 90 straight down
  double residual = 0.0;          // m, RMS distance of the joints from the line
  double length = 0.0;            // m, extent along the line
  double depth = 0.0;             // m, deepest point below the top face
};

// The first crack among a side's joints (sorted by break time), as indices in that order: the
// first joint, and every later one that lies within `reach` of a joint of the crack broken less
// than `front_age` before it (a running front). Connectivity through broken joints would not do:
// a running crack breaks the edge ahead of its tip before the one that links them. The age limit
// keeps out cracks that open later beside it (a second, parallel flank).
std::vector<std::size_t> firstCrack(const std::vector<BrokenJoint>& by_time, double reach,
                                    double front_age) {
  std::vector<std::size_t> crack;
  for (std::size_t j = 0; j < by_time.size(); ++j) {
    const bool joins = crack.empty() || std::any_of(crack.begin(), crack.end(), [&](std::size_t k) {
                         return by_time[j].time - by_time[k].time <= front_age &&
                                std::hypot(by_time[j].mid[0] - by_time[k].mid[0],
                                           by_time[j].mid[1] - by_time[k].mid[1]) <= reach;
                       });
    if (joins) crack.push_back(j);
  }
  return crack;
}

// The chain of joints, each within `reach` of the next, from joints[from] to the joint farthest
// from it that such chains reach, that has the least sum of squared steps (Dijkstra on the
// midpoints; squares make it step from joint to neighbouring joint rather than leap): a crack's
// main path, without its side branches.
std::vector<BrokenJoint> mainPath(const std::vector<BrokenJoint>& joints, std::size_t from,
                                  double reach) {
  const std::size_t n = joints.size();
  auto distance = [&](std::size_t a, std::size_t b) {
    return std::hypot(joints[a].mid[0] - joints[b].mid[0], joints[a].mid[1] - joints[b].mid[1]);
  };
  std::vector<double> cost(n, std::numeric_limits<double>::infinity());
  std::vector<std::size_t> previous(n, n);
  std::vector<std::uint8_t> done(n, 0);
  cost[from] = 0.0;
  for (std::size_t round = 0; round < n; ++round) {
    std::size_t next = n;
    for (std::size_t k = 0; k < n; ++k)
      if (!done[k] && std::isfinite(cost[k]) && (next == n || cost[k] < cost[next])) next = k;
    if (next == n) break;
    done[next] = 1;
    for (std::size_t k = 0; k < n; ++k) {
      const double d = distance(next, k);
      if (!done[k] && d <= reach && cost[next] + d * d < cost[k]) {
        cost[k] = cost[next] + d * d;
        previous[k] = next;
      }
    }
  }
  std::size_t end = from;
  for (std::size_t k = 0; k < n; ++k)
    if (std::isfinite(cost[k]) && distance(from, k) > distance(from, end)) end = k;
  std::vector<BrokenJoint> path;
  for (std::size_t k = end; k != n; k = previous[k]) path.push_back(joints[k]);
  std::reverse(path.begin(), path.end());
  return path;
}

// The flank on one side: the first crack there (the one its first broken joint starts) and the
// main path from where that crack meets the surface (from where it nucleated if it does not)
// through all the side's broken joints: a running crack that stops and starts again a few
// elements ahead (the damage zone runs ahead of it) continues the same flank.
std::optional<Flank> traceFlank(std::vector<BrokenJoint> side, double reach, double front_age) {
  if (side.empty()) return std::nullopt;
  std::stable_sort(side.begin(), side.end(),
                   [](const BrokenJoint& a, const BrokenJoint& b) { return a.time < b.time; });
  const std::vector<std::size_t> crack = firstCrack(side, reach, front_age);
  Flank f;
  f.crack_joints = crack.size();
  const BrokenJoint& first = side[crack.front()];
  const int upper_end = first.end[0][1] > first.end[1][1] ? 0 : 1;
  f.start[0] = first.end[upper_end][0];
  f.start[1] = first.end[upper_end][1];
  f.nucleation_time = first.time;
  f.nucleation_radius = std::abs(first.mid[0]);
  std::size_t path_from = crack.front();
  for (std::size_t k : crack) {
    const BrokenJoint& j = side[k];
    if (!j.atSurface()) continue;
    const int e = j.end_at_surface[0] ? 0 : 1;
    f.mouth[0] = j.end[e][0];
    f.mouth[1] = j.end[e][1];
    f.mouth_time = j.time;
    path_from = k;
    break;
  }
  f.joints = mainPath(side, path_from, reach);
  // Total least squares: the principal axis of the length-weighted joint midpoints.
  double w = 0, cx = 0, cy = 0;
  for (const BrokenJoint& j : f.joints) {
    w += j.length;
    cx += j.length * j.mid[0];
    cy += j.length * j.mid[1];
  }
  cx /= w;
  cy /= w;
  double sxx = 0, syy = 0, sxy = 0;
  for (const BrokenJoint& j : f.joints) {
    const double dx = j.mid[0] - cx, dy = j.mid[1] - cy;
    sxx += j.length * dx * dx;
    syy += j.length * dy * dy;
    sxy += j.length * dx * dy;
  }
  const double theta = 0.5 * std::atan2(2 * sxy, sxx - syy);
  double d[2] = {std::cos(theta), std::sin(theta)};
  if (d[1] > 0) d[0] = -d[0], d[1] = -d[1];
  f.direction[0] = d[0];
  f.direction[1] = d[1];
  f.angle_to_surface = std::atan2(-d[1], std::abs(d[0])) * 180.0 / std::numbers::pi;
  double along_min = 0, along_max = 0, square = 0, lowest = f.start[1];
  for (const BrokenJoint& j : f.joints) {
    const double dx = j.mid[0] - cx, dy = j.mid[1] - cy;
    const double along = dx * d[0] + dy * d[1], across = -dx * d[1] + dy * d[0];
    along_min = std::min(along_min, along);
    along_max = std::max(along_max, along);
    square += j.length * across * across;
    lowest = std::min({lowest, j.end[0][1], j.end[1][1]});
  }
  f.residual = std::sqrt(square / w);
  f.length = along_max - along_min;
  f.depth = kBlockThickness - lowest;
  return f;
}

TEST(P1HertzianCone, PlaneStrainImpactOpensASymmetricConePair) {
  const auto wall_start = std::chrono::steady_clock::now();
  const Scene half = parseScene(InputDocument::fromString(coneSceneText(true), "cone_half.yaml"));
  const Scene full = parseScene(InputDocument::fromString(coneSceneText(false), "cone.yaml"));
  const auto msh = std::filesystem::temp_directory_path() /
                   ("fdem_test_cone_" + std::to_string(::getpid()) + ".msh");
  preprocess::meshScene(half, msh);
  MeshModel half_mesh = readMesh(msh);
  std::filesystem::remove(msh);
  jitterInteriorNodes(half_mesh, 0.25, 7);
  const MeshModel mesh = mirroredAboutAxis(half_mesh);
  SolverModel model = buildModel(full, mesh);
  ASSERT_GT(model.joints.count(), 0u);
  omp_set_num_threads(1);
  const SimulationSettings settings = settingsFor(full, model);

  // The top-face nodes (every copy of a split node).
  std::vector<std::uint8_t> on_top(mesh.nodeCount(), 0);
  for (std::int32_t n : mesh.node_sets.at("top_face")) on_top[n] = 1;
  std::vector<std::int32_t> top;
  for (std::size_t n = 0; n < model.nodes.count(); ++n)
    if (on_top[model.mesh_node[n]]) top.push_back(static_cast<std::int32_t>(n));

  Simulation sim(std::move(model), settings);
  const SolverModel& m = sim.model();
  // About 10 ns at this dt: two periods of the contact penalty's ringing, 2 pi / omega with
  // omega = (2 / h) sqrt(p_c / rho).
  constexpr int kWindowSteps = 50;
  std::vector<ContactSample> contact;
  std::vector<double> nodal;
  double moment0[2] = {0, 0}, moment2[2] = {0, 0}, force = 0;
  int in_window = 0;
  double worst_balance = 0.0;
  while (sim.time() < kEndTime) {
    const auto stop = sim.step();
    ASSERT_FALSE(stop.has_value()) << stop->message;
    worst_balance = std::max(worst_balance, sim.ledger().balanceError());
    sim.contactForce(nodal);
    for (std::int32_t n : top) {
      const double x = m.nodes.x0[2 * n], pressure = -nodal[2 * n + 1];
      // A node on the axis carries half of each side's load.
      for (int side = 0; side < 2; ++side) {
        const double share = x == 0.0 ? 0.5 : ((x > 0) == (side == 1) ? 1.0 : 0.0);
        moment0[side] += share * pressure;
        moment2[side] += share * pressure * x * x;
      }
    }
    force += sim.impactorSample().force[1];
    if (++in_window == kWindowSteps) {
      ContactSample s;
      s.time = sim.time() - 0.5 * kWindowSteps * settings.dt;
      for (int side = 0; side < 2; ++side)
        s.half_width[side] = moment0[side] > 0 ? 2.0 * std::sqrt(moment2[side] / moment0[side]) : 0;
      s.force = force / kWindowSteps;
      contact.push_back(s);
      moment0[0] = moment0[1] = moment2[0] = moment2[1] = force = 0.0;
      in_window = 0;
    }
  }
  ASSERT_FALSE(contact.empty());
  auto contactAt = [&](double t) {
    const auto it = std::min_element(
        contact.begin(), contact.end(),
        [&](const auto& a, const auto& b) { return std::abs(a.time - t) < std::abs(b.time - t); });
    return *it;
  };

  // Broken joints of the fracturing ply, in the reference configuration, by side of the axis;
  // the joints on the axis (the median crack of the mirrored mesh) belong to neither.
  std::vector<BrokenJoint> sides[2];
  std::size_t broken = 0;
  for (std::size_t j = 0; j < m.joints.count(); ++j) {
    if (!m.joints.broken[j]) continue;
    ++broken;
    BrokenJoint b;
    for (int k = 0; k < 2; ++k) {
      const std::int32_t node = m.joints.nodes[4 * j + static_cast<std::size_t>(k)];
      b.end[k][0] = m.nodes.x0[2 * node];
      b.end[k][1] = m.nodes.x0[2 * node + 1];
      b.end_at_surface[k] = on_top[m.mesh_node[node]] != 0;
    }
    b.mid[0] = 0.5 * (b.end[0][0] + b.end[1][0]);
    b.mid[1] = 0.5 * (b.end[0][1] + b.end[1][1]);
    b.length = m.joints.length0[j];
    b.time = m.joints.break_time[j];
    if (b.mid[0] != 0.0) sides[b.mid[0] > 0 ? 1 : 0].push_back(b);
  }
  ASSERT_GT(broken, 0u) << "nothing broke: no crack to measure";

  const double e_star = 1.0 / ((1 - 0.22 * 0.22) / 70e9 + (1 - 0.3 * 0.3) / 210e9);
  const char* names[2] = {"left", "right"};
  Flank flanks[2];
  for (int side = 0; side < 2; ++side) {
    // Fronts: joints within 2.5 elements, broken within the time a crack at the Rayleigh speed
    // (3100 m/s) takes to cross 3 of those reaches.
    const double reach = 2.5 * kFineSize;
    const auto traced = traceFlank(sides[side], reach, 3.0 * reach / 3100.0);
    ASSERT_TRUE(traced.has_value()) << "no broken joint on the " << names[side];
    const Flank& f = flanks[side] = *traced;
    const ContactSample at_nucleation = contactAt(f.nucleation_time);
    const double a_nucleation = at_nucleation.half_width[side];
    const double a_hertz =
        std::sqrt(4.0 * at_nucleation.force * kCylinderRadius / (std::numbers::pi * e_star));
    const bool has_mouth = f.mouth_time >= 0.0;
    const double a_mouth = has_mouth ? contactAt(f.mouth_time).half_width[side] : 0.0;
    const double outward = (side == 1 ? 1.0 : -1.0) * f.direction[0];
    std::printf(
        "P1 cone, %s flank: nucleates at t = %.4f us, %.4f mm from the axis, %.4f mm (%.1f "
        "elements) below the surface; contact half-width then a = %.4f mm from the pressure "
        "(Hertz %.4f mm at F' = %.3g N/m), radius / a = %.2f\n",
        names[side], f.nucleation_time * 1e6, f.nucleation_radius * 1e3,
        (kBlockThickness - f.start[1]) * 1e3, (kBlockThickness - f.start[1]) / kFineSize,
        a_nucleation * 1e3, a_hertz * 1e3, at_nucleation.force, f.nucleation_radius / a_nucleation);
    if (has_mouth)
      std::printf(
          "  meets the surface at t = %.4f us, %.4f mm from the axis: start radius / a = %.2f "
          "(a = %.4f mm then)\n",
          f.mouth_time * 1e6, std::abs(f.mouth[0]) * 1e3, std::abs(f.mouth[0]) / a_mouth,
          a_mouth * 1e3);
    std::printf(
        "  main path %zu joints (first crack with branches %zu), %.3f mm long, %.3f mm deep; angle "
        "to "
        "the surface %.1f deg (%s); fit residual %.4f mm (%.1f %% of its length)\n",
        f.joints.size(), f.crack_joints, f.length * 1e3, f.depth * 1e3, f.angle_to_surface,
        outward > 0 ? "running outward: a cone" : "running inward", f.residual * 1e3,
        100 * f.residual / f.length);
    const std::string figure = std::string("cone.") + names[side];
    testing::recordFigure(figure + ".nucleation_time", f.nucleation_time, "s");
    testing::recordFigure(figure + ".nucleation_radius", f.nucleation_radius, "m");
    testing::recordFigure(figure + ".nucleation_radius_over_a", f.nucleation_radius / a_nucleation,
                          "radius / contact half-width");
    testing::recordFigure(figure + ".nucleation_depth_elements",
                          (kBlockThickness - f.start[1]) / kFineSize, "elements below the surface");
    testing::recordFigure(figure + ".half_width_at_nucleation", a_nucleation, "m");
    testing::recordFigure(figure + ".hertz_half_width_at_nucleation", a_hertz, "m");
    if (has_mouth) {
      testing::recordFigure(figure + ".mouth_delay", f.mouth_time - f.nucleation_time, "s");
      testing::recordFigure(figure + ".mouth_radius", std::abs(f.mouth[0]), "m");
      testing::recordFigure(figure + ".mouth_radius_over_a", std::abs(f.mouth[0]) / a_mouth,
                            "start radius / contact half-width");
      testing::recordFigure(figure + ".half_width_at_mouth", a_mouth, "m");
    }
    testing::recordFigure(figure + ".angle", f.angle_to_surface, "deg to the surface");
    testing::recordFigure(figure + ".length", f.length, "m");
    testing::recordFigure(figure + ".depth", f.depth, "m");
    testing::recordFigure(figure + ".residual", f.residual, "m");
    testing::recordFigure(figure + ".residual_over_length", f.residual / f.length, "fraction");

    // A cone flank: the main crack reaches the surface outside the contact, ...
    EXPECT_TRUE(has_mouth) << names[side] << ": the main crack does not reach the surface";
    EXPECT_GT(std::abs(f.mouth[0]), a_mouth)
        << names[side] << ": the main crack meets the surface inside the contact";
    // ... grows into a crack of some length (ten joints), runs outward as it goes down, is
    // inclined (neither a surface-parallel lateral crack nor a vertical median one) and straight.
    EXPECT_GE(f.joints.size(), 10u) << names[side];
    EXPECT_GT(outward, 0.0) << names[side] << ": the flank runs towards the axis";
    EXPECT_GT(f.angle_to_surface, 10.0) << names[side];
    EXPECT_LT(f.angle_to_surface, 70.0) << names[side];
    EXPECT_LT(f.residual, 0.1 * f.length) << names[side] << ": not a straight flank";
  }

  // The two flanks mirror each other: angles within 3 deg, mouths, nucleation points and depths
  // within an element. The scene is symmetric to round-off, the solver's orders are not.
  const Flank& left = flanks[0];
  const Flank& right = flanks[1];
  std::printf(
      "P1 cone: angles %.1f / %.1f deg (difference %.2f deg), mouths at %.4f / %.4f mm, depths "
      "%.3f / %.3f mm; %zu broken joints; worst ledger balance %.1e; wall time %.1f s\n",
      left.angle_to_surface, right.angle_to_surface,
      std::abs(left.angle_to_surface - right.angle_to_surface), -left.mouth[0] * 1e3,
      right.mouth[0] * 1e3, left.depth * 1e3, right.depth * 1e3, broken, worst_balance,
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count());
  testing::recordFigure("cone.broken", static_cast<double>(broken), "joints");
  testing::recordFigure("cone.balance", worst_balance, "worst ledger balance error");
  EXPECT_NEAR(left.angle_to_surface, right.angle_to_surface, 3.0);
  EXPECT_NEAR(-left.mouth[0], right.mouth[0], kFineSize);
  EXPECT_NEAR(-left.start[0], right.start[0], kFineSize);
  EXPECT_NEAR(left.start[1], right.start[1], kFineSize);
  EXPECT_NEAR(left.depth, right.depth, kFineSize);
  EXPECT_LT(worst_balance, 0.01);  // V5b: runs with contact and fracture
}

}  // namespace
}  // namespace fdem::solver
