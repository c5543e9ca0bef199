// On-demand fracture of tetrahedra in the time loop (docs/theory.md "3D fracture"): a glass bar
// pulled apart at both ends cracks where the two tension waves meet; the facets open into joints,
// the nodes are duplicated where the crack separates the mesh, mass is conserved through the
// fragmentation, the energy balance holds, the bar ends in pieces, and 1 and 2 threads give the
// same bits.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <vector>

#include "fdem/solver/fracture/facets.hpp"
#include "fdem/solver/solid3d/tet_model.hpp"
#include "fdem/solver/solid3d/tet_simulation.hpp"
#include "fdem/solver/solid3d/tet_time_step.hpp"

namespace fdem::solver {
namespace {

constexpr double kE = 70e9, kNu = 0.22, kRho = 2500.0;
constexpr double kTensile = 45e6, kGI = 8.0, kGII = 8.0;  // glass (PHYSICS.md section 4)
constexpr double kLength = 0.008, kSide = 0.002;
// A free bar stretching at the strain rate 2 v / L (its ends moving apart at v each): its interior
// carries E (2 v / L) t until the ends' release waves arrive, so it reaches f_t = 45 MPa at 0.5 us
// over its middle 2 mm, where it cracks; at most rho c v = 70 MPa.
constexpr double kPullSpeed = 5.0;

struct Bar {
  TetModel model;
  TetFractureSettings fracture;
  double mass = 0.0;
};

Bar glassBar(TetFormulation formulation, bool every_facet = true) {
  const TetMesh mesh = structuredBoxMesh({16, 4, 4}, {kLength, kSide, kSide}, 0.1, 7);
  const std::vector<std::int32_t> material(mesh.tets.size() / 4, 0);
  Bar bar;
  bar.model = buildTetModel(mesh.x0, mesh.tets, material, {neoHookeanLaw3(kE, kNu, kRho)}, {}, {},
                            formulation);
  NodeState& nodes = bar.model.nodes;
  for (std::size_t i = 0; i < nodes.count(); ++i) {
    nodes.v[3 * i] = kPullSpeed * (2.0 * nodes.x0[3 * i] / kLength - 1.0);
  }
  for (double m : nodes.mass) bar.mass += m;
  TetFractureSettings& f = bar.fracture;
  f.facets = buildFacets<TetrahedronTraits>(nodes.count(), bar.model.tets.nodes);
  JointMaterial glass;
  glass.name = "glass";
  glass.kind = JointKind::Crack;
  glass.on_demand = true;
  glass.strength = {kTensile, 2.0 * kTensile, 0.0};
  glass.extrinsic = {kGI, kGII, SofteningKind::Linear};
  f.materials = {glass};
  f.facet_material.assign(f.facets.count(), 0);
  if (!every_facet) {
    // Only the facets in the middle third may open.
    for (std::size_t k = 0; k < f.facets.count(); ++k) {
      double centre = 0.0;
      const auto a = static_cast<std::size_t>(f.facets.element_a[k]);
      for (int c = 0; c < 3; ++c)
        centre +=
            nodes.x0[3 * static_cast<std::size_t>(
                             bar.model.tets.nodes[4 * a + static_cast<std::size_t>(
                                                              TetrahedronTraits::kFacetLocalNodes
                                                                  [f.facets.local_a[k]][c])])] /
            3.0;
      if (std::abs(centre - 0.5 * kLength) > kLength / 6.0) f.facet_material[k] = -1;
    }
  }
  f.facet_strength.assign(f.facets.count(), 1.0);
  return bar;
}

struct Outcome {
  std::vector<double> x, v;
  std::size_t joints = 0, broken = 0, nodes = 0, fragments = 0;
  double mass = 0.0, balance = 0.0, fracture = 0.0;
};

Outcome run(TetFormulation formulation, int threads, double end_time) {
  const int previous = omp_get_max_threads();
  omp_set_num_threads(threads);
  Bar bar = glassBar(formulation);
  const double stable = tetStableTimeStep(bar.model).dt;
  const double dt = 0.5 * stable;
  TetSimulation sim(std::move(bar.model), dt, TetContactSettings{}, std::move(bar.fracture),
                    stable);
  Outcome out;
  double worst = 0.0;
  while (sim.time() < end_time) {
    const auto stop = sim.step();
    EXPECT_FALSE(stop.has_value()) << stop->message;
    if (stop) break;
    worst = std::max(worst, sim.ledger().balanceError());
  }
  omp_set_num_threads(previous);
  const TetModel& m = sim.model();
  out.x = m.nodes.x;
  out.v = m.nodes.v;
  out.joints = sim.fracture().joints().count();
  out.broken = sim.fracture().brokenJoints();
  out.nodes = m.nodes.count();
  for (double mass : m.nodes.mass) out.mass += mass;
  out.balance = worst;
  out.fracture = sim.ledger().fracture;
  std::vector<std::int32_t> fragment;
  out.fragments = sim.fracture().fragments(m, fragment);
  return out;
}

TEST(TetFracture, APulledBarCracksAcrossAndKeepsItsMassAndEnergy) {
  Bar reference = glassBar(TetFormulation::EdgeSmoothed);
  const Outcome o = run(TetFormulation::EdgeSmoothed, 2, 3e-6);
  EXPECT_GT(o.joints, 0u);
  EXPECT_GT(o.broken, 0u);
  // Cracks split the mesh: more nodes than the mesh has, and at least two pieces.
  EXPECT_GT(o.nodes, reference.model.nodes.count());
  EXPECT_GE(o.fragments, 2u);
  // Each element's mass goes to exactly one node per corner: conserved to round-off.
  EXPECT_NEAR(o.mass, reference.mass, 1e-12 * reference.mass);
  // A crack across the bar releases at least G_I over its section.
  EXPECT_GT(o.fracture, kGI * kSide * kSide);
  EXPECT_LT(o.balance, 1e-2);
  RecordProperty("joints", static_cast<int>(o.joints));
  RecordProperty("broken", static_cast<int>(o.broken));
  std::printf(
      "3D fracture bar: %zu joints, %zu broken, %zu fragments, %zu nodes (%zu meshed), "
      "fracture energy %.4g J (G A = %.4g J), worst balance %.3g\n",
      o.joints, o.broken, o.fragments, o.nodes, reference.model.nodes.count(), o.fracture,
      kGI * kSide * kSide, o.balance);
}

TEST(TetFracture, OneAndTwoThreadsGiveTheSameBits) {
  const Outcome one = run(TetFormulation::EdgeSmoothed, 1, 1.5e-6);
  const Outcome two = run(TetFormulation::EdgeSmoothed, 2, 1.5e-6);
  ASSERT_GT(one.joints, 0u);
  EXPECT_EQ(one.joints, two.joints);
  EXPECT_EQ(one.nodes, two.nodes);
  ASSERT_EQ(one.x.size(), two.x.size());
  EXPECT_EQ(std::memcmp(one.x.data(), two.x.data(), one.x.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(one.v.data(), two.v.data(), one.v.size() * sizeof(double)), 0);
}

TEST(TetFracture, BelowTheStrengthNothingOpensAndTheRunIsTheElasticOne) {
  // At a quarter of the speed the bar stays under rho c v = 18 MPa: no facet opens, and the run
  // is bit for bit the one without fracture.
  auto slow = [](Bar bar) {
    for (double& v : bar.model.nodes.v) v *= 0.25;
    return bar;
  };
  Bar with = slow(glassBar(TetFormulation::EdgeSmoothed));
  Bar without = slow(glassBar(TetFormulation::EdgeSmoothed));
  const double stable = tetStableTimeStep(with.model).dt;
  TetSimulation cracking(std::move(with.model), 0.5 * stable, TetContactSettings{},
                         std::move(with.fracture), stable);
  TetSimulation elastic(std::move(without.model), 0.5 * stable);
  for (int s = 0; s < 300; ++s) {
    ASSERT_FALSE(cracking.step().has_value());
    ASSERT_FALSE(elastic.step().has_value());
  }
  EXPECT_EQ(cracking.fracture().joints().count(), 0u);
  const auto& a = cracking.model().nodes.x;
  const auto& b = elastic.model().nodes.x;
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
}

TEST(TetFracture, JointsFaceTheirOwnVerticesAcrossTheCrack) {
  Bar bar = glassBar(TetFormulation::EdgeSmoothed, false);
  const double stable = tetStableTimeStep(bar.model).dt;
  TetSimulation sim(std::move(bar.model), 0.5 * stable, TetContactSettings{},
                    std::move(bar.fracture), stable);
  while (sim.time() < 2e-6) ASSERT_FALSE(sim.step().has_value());
  const TetJointState& j = sim.fracture().joints();
  ASSERT_GT(j.count(), 0u);
  const auto mesh_node = sim.fracture().meshNode();
  const auto& tets = sim.model().tets.nodes;
  for (std::size_t k = 0; k < j.count(); ++k) {
    for (int i = 0; i < 3; ++i) {
      const auto a = static_cast<std::size_t>(j.nodes[6 * k + static_cast<std::size_t>(i)]);
      const auto b = static_cast<std::size_t>(j.nodes[6 * k + 3 + static_cast<std::size_t>(i)]);
      EXPECT_EQ(mesh_node[a], mesh_node[b]) << "joint " << k;
      // Node i is a corner of A, 3 + i of B.
      const auto* ta = &tets[4 * static_cast<std::size_t>(j.elements[2 * k])];
      const auto* tb = &tets[4 * static_cast<std::size_t>(j.elements[2 * k + 1])];
      EXPECT_NE(std::find(ta, ta + 4, static_cast<std::int32_t>(a)), ta + 4);
      EXPECT_NE(std::find(tb, tb + 4, static_cast<std::int32_t>(b)), tb + 4);
    }
  }
  // Only the middle third's facets may open.
  for (std::size_t k = 0; k < j.count(); ++k) {
    double centre = 0.0;
    for (int i = 0; i < 3; ++i)
      centre += sim.model().nodes.x0[3 * static_cast<std::size_t>(j.nodes[6 * k + i])] / 3.0;
    EXPECT_LT(std::abs(centre - 0.5 * kLength), kLength / 6.0 + 1e-12);
  }
}

}  // namespace
}  // namespace fdem::solver
