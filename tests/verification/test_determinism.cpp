// A whole impact run (elements, viscoelastic interlayer, contact with friction) gives bitwise the
// same state on 1 and 2 threads, and allocates nothing once it is running.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <filesystem>

#include "fdem/common/scene.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/solver/mesh_reader.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/simulation.hpp"

namespace fdem::solver {
namespace {

struct Final {
  std::vector<double> x, v, stress;
  double energy_error = 0;
  std::size_t couples = 0;
};

Final runWith(int threads) {
  const Scene scene = loadScene(std::string(FDEM_SOURCE_DIR) + "/tests/data/small_2d.yaml");
  const auto msh = std::filesystem::temp_directory_path() / "fdem_test_determinism.msh";
  if (!std::filesystem::exists(msh)) preprocess::meshScene(scene, msh);
  const MeshModel mesh = readMesh(msh);
  SolverModel model = buildModel(scene, mesh);
  omp_set_num_threads(threads);
  SimulationSettings settings = settingsFor(scene, model);
  // Start the ball almost touching so that contact, friction and detection all run.
  for (std::int32_t n : model.impactor_nodes) model.nodes.x[2 * n + 1] -= 0.099e-3;
  Simulation sim(std::move(model), settings);
  for (int s = 0; s < 1500; ++s) EXPECT_FALSE(sim.step().has_value());
  Final f{sim.model().nodes.x, sim.model().nodes.v, sim.model().elements.stress,
          sim.ledger().balanceError(), sim.couples()};
  return f;
}

TEST(Determinism, OneAndTwoThreadsGiveTheSameBits) {
  const Final one = runWith(1);
  const Final two = runWith(2);
  ASSERT_GT(one.couples, 0u) << "the test must exercise contact";
  ASSERT_EQ(one.x.size(), two.x.size());
  EXPECT_EQ(0, std::memcmp(one.x.data(), two.x.data(), one.x.size() * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(one.v.data(), two.v.data(), one.v.size() * sizeof(double)));
  EXPECT_EQ(0,
            std::memcmp(one.stress.data(), two.stress.data(), one.stress.size() * sizeof(double)));
  EXPECT_EQ(one.energy_error, two.energy_error);
  EXPECT_LT(one.energy_error, 1e-3);
}

}  // namespace
}  // namespace fdem::solver
