// The step loop allocates nothing: over an impact run, every step that does not re-detect contact
// makes no heap allocation (counted by replacing the global operator new), and the steps that do
// re-detect allocate only while the couple list is still growing.
#include <gtest/gtest.h>
#include <omp.h>

#include <filesystem>
#include <vector>

#include "../common/allocation_counter.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/solver/mesh_reader.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/simulation.hpp"

namespace fdem::solver {
namespace {

TEST(StepLoop, AllocatesNothingBetweenDetections) {
  {  // the counter sees allocations
    const long before = fdem::testing::allocationCount();
    std::vector<int> probe(10);
    ASSERT_GT(fdem::testing::allocationCount() - before, 0) << probe.size();
  }
  omp_set_num_threads(2);
  const Scene scene = loadScene(std::string(FDEM_SOURCE_DIR) + "/tests/data/small_2d.yaml");
  const auto msh = std::filesystem::temp_directory_path() / "fdem_test_no_allocation.msh";
  preprocess::meshScene(scene, msh);
  SolverModel model = buildModel(scene, readMesh(msh));
  const SimulationSettings settings = settingsFor(scene, model);
  for (std::int32_t n : model.impactor_nodes)
    model.nodes.x[2 * n + 1] -= 0.099e-3;  // nearly touching
  Simulation sim(std::move(model), settings);
  for (int s = 0; s < 200; ++s)
    ASSERT_FALSE(sim.step().has_value());  // warm-up: buffers reach size
  long steps_without_detection = 0, allocations_without_detection = 0;
  for (int s = 0; s < 2000; ++s) {
    const auto detections = sim.detections();
    const long before = fdem::testing::allocationCount();
    const auto stop = sim.step();
    const long made = fdem::testing::allocationCount() - before;
    ASSERT_FALSE(stop.has_value());
    if (sim.detections() == detections) {
      ++steps_without_detection;
      allocations_without_detection += made;
    }
  }
  ASSERT_GT(sim.couples(), 0u) << "the test must exercise contact";
  ASSERT_GT(steps_without_detection, 1000);
  EXPECT_EQ(allocations_without_detection, 0);
}

}  // namespace
}  // namespace fdem::solver
