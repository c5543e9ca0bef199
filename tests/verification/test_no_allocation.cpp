// The step loop allocates nothing: over an impact run, every step that does not re-detect contact
// makes no heap allocation (counted by replacing the global operator new), and the steps that do
// re-detect allocate only while the couple list is still growing.
#include <gtest/gtest.h>
#include <omp.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <vector>

#include "fdem/common/scene.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/solver/mesh_reader.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/simulation.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

// The replacement operator new allocates with malloc, so free is the matching release; at -O1 gcc
// inlines the pair into containers and cannot see that.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return operator new(size);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
// The nothrow forms too (a library's new (std::nothrow): FreeImage's, loaded with gmsh), or they
// come from the runtime and the deletes above free what malloc did not allocate (ASan:
// alloc-dealloc-mismatch, found by .ci/sanitize.sh).
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return operator new(size);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return operator new(size);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}

namespace fdem::solver {
namespace {

TEST(StepLoop, AllocatesNothingBetweenDetections) {
  {  // the counter sees allocations
    const long before = g_allocations.load();
    std::vector<int> probe(10);
    ASSERT_GT(g_allocations.load() - before, 0) << probe.size();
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
    const long before = g_allocations.load();
    const auto stop = sim.step();
    const long made = g_allocations.load() - before;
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
