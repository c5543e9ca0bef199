// A fracturing impact (tests/data/small_2d.yaml with its fracture zones on): the ball cracks the
// outer ply, the ledger balances within 1 % through cracking and fragment contact, mass is
// conserved through the fragmentation, and 1 and 2 threads give the same bits.
#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <string>

#include "../common/figures.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/solver/fracture/fragments.hpp"
#include "fdem/solver/mesh_reader.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/simulation.hpp"
#include "small_fracturing.hpp"

namespace fdem::solver {
namespace {

Scene fracturingScene() {
  return parseScene(
      InputDocument::fromString(testing::smallFracturingSceneText(), "small_2d_fracturing.yaml"));
}

struct Outcome {
  std::vector<double> x, damage;
  std::size_t broken = 0, broken_outer = 0, fragments = 0, couples = 0;
  double balance = 0, fracture = 0, mass_nodes = 0, mass_elements = 0, mass_fragments = 0;
};

Outcome run(int threads, double end_time) {
  const Scene scene = fracturingScene();
  // One mesh per process: ctest runs this file's tests side by side.
  const auto msh = std::filesystem::temp_directory_path() /
                   ("fdem_test_fracturing_" + std::to_string(::getpid()) + ".msh");
  if (!std::filesystem::exists(msh)) preprocess::meshScene(scene, msh);
  SolverModel model = buildModel(scene, readMesh(msh));
  omp_set_num_threads(threads);
  const SimulationSettings settings = settingsFor(scene, model);
  // Start the ball almost touching: contact and cracking from the first microsecond.
  for (std::int32_t n : model.impactor_nodes) model.nodes.x[2 * n + 1] -= 0.099e-3;
  Outcome o;
  for (std::size_t e = 0; e < model.elements.count(); ++e)
    o.mass_elements +=
        model.laws[model.elements.material[e]].density * model.elements.area0[e] * model.depth;
  Simulation sim(std::move(model), settings);
  while (sim.time() < end_time) {
    const auto stop = sim.step();
    EXPECT_FALSE(stop.has_value()) << stop->message;
    if (stop) break;
  }
  const SolverModel& m = sim.model();
  o.x = m.nodes.x;
  o.damage = m.joints.damage;
  o.broken = sim.brokenJoints();
  for (std::size_t j = 0; j < m.joints.count(); ++j)
    o.broken_outer += m.joints.broken[j] && m.elements.ply[m.joints.elements[2 * j]] == 0;
  o.balance = sim.ledger().balanceError();
  o.fracture = sim.ledger().fracture;
  o.couples = sim.couples();
  for (double mass : m.nodes.mass) o.mass_nodes += mass;
  std::vector<std::int32_t> fragment;
  o.fragments = labelFragments(m.nodes.count(), m.elements.nodes, m.joints, fragment);
  std::vector<double> per_fragment(o.fragments, 0.0);
  for (std::size_t e = 0; e < m.elements.count(); ++e)
    per_fragment[fragment[e]] +=
        m.laws[m.elements.material[e]].density * m.elements.area0[e] * m.depth;
  for (double mass : per_fragment) o.mass_fragments += mass;
  return o;
}

TEST(FracturingImpact, CracksTheOuterPlyAndKeepsTheLedgerAndTheMass) {
  const Outcome o = run(2, 12e-6);
  std::printf(
      "fracturing impact: %zu joints broken (%zu in the outer ply), %zu fragments, "
      "fracture energy %.4g J/m, balance %.2e, %zu couples\n",
      o.broken, o.broken_outer, o.fragments, o.fracture, o.balance, o.couples);
  testing::recordFigure("small_2d.broken", static_cast<double>(o.broken), "joints");
  testing::recordFigure("small_2d.broken_outer", static_cast<double>(o.broken_outer), "joints");
  testing::recordFigure("small_2d.fragments", static_cast<double>(o.fragments), "fragments");
  testing::recordFigure("small_2d.fracture", o.fracture, "J/m");
  testing::recordFigure("small_2d.balance", o.balance, "ledger balance error");
  EXPECT_GT(o.broken_outer, 10u);
  EXPECT_GT(o.fragments, 2u);  // the impactor, the laminate, and pieces broken off
  EXPECT_GT(o.fracture, 0.0);
  EXPECT_LT(o.balance, 0.01);
  EXPECT_NEAR(o.mass_nodes, o.mass_elements, 1e-13 * o.mass_elements);
  EXPECT_NEAR(o.mass_fragments, o.mass_elements, 1e-13 * o.mass_elements);
}

TEST(FracturingImpact, OneAndTwoThreadsGiveTheSameBits) {
  const Outcome one = run(1, 6e-6);
  const Outcome two = run(2, 6e-6);
  ASSERT_GT(one.broken, 0u) << "the test must exercise fracture";
  EXPECT_EQ(one.broken, two.broken);
  ASSERT_EQ(one.x.size(), two.x.size());
  EXPECT_EQ(0, std::memcmp(one.x.data(), two.x.data(), one.x.size() * sizeof(double)));
  EXPECT_EQ(0,
            std::memcmp(one.damage.data(), two.damage.data(), one.damage.size() * sizeof(double)));
  EXPECT_EQ(one.balance, two.balance);
}

}  // namespace
}  // namespace fdem::solver
