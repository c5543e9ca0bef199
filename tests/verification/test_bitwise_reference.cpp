// Restructuring the solver must not change its answers: small 2D runs (contact with friction, a
// viscoelastic interlayer, pre-inserted joints that crack) end in exactly the state recorded in
// tests/data/bitwise_reference.txt, compared as a hash of every bit of that state. A change that
// means to alter results regenerates the file (FDEM_WRITE_BITWISE_REFERENCE=1) and says why in its
// commit; the Release build that test.sh makes is the one the hashes are for.
#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <span>
#include <sstream>
#include <string>

#include "../verification/small_fracturing.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/solver/mesh_reader.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/simulation.hpp"

namespace fdem::solver {
namespace {

const std::filesystem::path kReferenceFile =
    std::filesystem::path(FDEM_SOURCE_DIR) / "tests/data/bitwise_reference.txt";

// FNV-1a over the bytes of each array in turn.
class StateHash {
 public:
  template <class T>
  void add(std::span<const T> values) {
    const auto* bytes = reinterpret_cast<const unsigned char*>(values.data());
    for (std::size_t i = 0; i < values.size_bytes(); ++i) {
      hash_ ^= bytes[i];
      hash_ *= 1099511628211ull;
    }
  }
  void add(double value) { add(std::span<const double>(&value, 1)); }
  std::string hex() const {
    std::ostringstream out;
    out << std::hex << hash_;
    return out.str();
  }

 private:
  std::uint64_t hash_ = 1469598103934665603ull;
};

struct FinalState {
  std::string hash;
  std::size_t couples = 0, broken = 0;
};

FinalState finalState(const std::string& scene_text, const std::string& name, int steps,
                      double impactor_speed) {
  const Scene scene = parseScene(InputDocument::fromString(scene_text, name + ".yaml"));
  const auto msh = std::filesystem::temp_directory_path() /
                   ("fdem_test_bitwise_" + name + "_" + std::to_string(::getpid()) + ".msh");
  preprocess::meshScene(scene, msh);
  SolverModel model = buildModel(scene, readMesh(msh));
  std::filesystem::remove(msh);
  omp_set_num_threads(1);
  const SimulationSettings settings = settingsFor(scene, model);
  // The ball almost touching and fast: contact, friction and cracking within a few hundred steps.
  for (std::int32_t n : model.impactor_nodes) {
    model.nodes.x[2 * n + 1] -= 0.099e-3;
    model.nodes.v[2 * n + 1] = -impactor_speed;
  }
  Simulation sim(std::move(model), settings);
  for (int s = 0; s < steps; ++s) {
    const auto stop = sim.step();
    EXPECT_FALSE(stop.has_value()) << stop->message;
    if (stop) break;
  }
  const SolverModel& m = sim.model();
  StateHash h;
  h.add(std::span<const double>(m.nodes.x));
  h.add(std::span<const double>(m.nodes.v));
  h.add(std::span<const double>(m.nodes.f));
  h.add(std::span<const double>(m.elements.stress));
  // Every element's history, zeros where it keeps none: the state does not depend on how the
  // histories are stored.
  {
    const auto stride = static_cast<std::size_t>(m.elements.history_stride);
    std::vector<double> every(stride * m.elements.count(), 0.0);
    for (std::size_t e = 0; e < m.elements.count(); ++e) {
      const std::span<const double> own = m.elements.historyOf(e);
      std::copy(own.begin(), own.end(), every.begin() + static_cast<std::ptrdiff_t>(stride * e));
    }
    h.add(std::span<const double>(every));
  }
  h.add(std::span<const double>(m.joints.damage));
  h.add(std::span<const std::uint8_t>(m.joints.broken));
  const EnergyLedger& e = sim.ledger();
  for (double v :
       {e.kinetic, e.strain, e.internal_work, e.joint_work, e.joint_stored, e.fracture,
        e.joint_friction, e.contact_normal_work, e.contact_friction_work, e.external_work})
    h.add(v);
  h.add(static_cast<double>(sim.couples()));
  h.add(static_cast<double>(sim.brokenJoints()));
  return {h.hex(), sim.couples(), sim.brokenJoints()};
}

std::map<std::string, std::string> readReference() {
  std::map<std::string, std::string> reference;
  std::ifstream in(kReferenceFile);
  std::string name, hash;
  while (in >> name >> hash) reference[name] = hash;
  return reference;
}

void checkOrRecord(const std::string& name, const std::string& hash) {
  if (std::getenv("FDEM_WRITE_BITWISE_REFERENCE")) {
    std::map<std::string, std::string> reference = readReference();
    reference[name] = hash;
    std::ofstream out(kReferenceFile);
    for (const auto& [n, h] : reference) out << n << ' ' << h << '\n';
    GTEST_SKIP() << "recorded " << name << " = " << hash << " (FDEM_WRITE_BITWISE_REFERENCE)";
  }
  const auto reference = readReference();
  const auto it = reference.find(name);
  ASSERT_NE(it, reference.end()) << name << " has no entry in " << kReferenceFile;
  EXPECT_EQ(it->second, hash) << name << ": the final state is no longer bitwise the recorded one";
}

std::string smallSceneText() {
  std::ifstream in(std::string(FDEM_SOURCE_DIR) + "/tests/data/small_2d.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(BitwiseReference, ContactFrictionViscoelasticRun) {
  const FinalState s = finalState(smallSceneText(), "continuum", 1200, 10.0);
  ASSERT_GT(s.couples, 0u) << "the run must exercise contact";
  checkOrRecord("continuum_contact", s.hash);
}

TEST(BitwiseReference, PreInsertedJointsThatCrack) {
  const FinalState s = finalState(testing::smallFracturingSceneText(), "intrinsic", 1200, 60.0);
  ASSERT_GT(s.broken, 0u) << "the run must break joints";
  checkOrRecord("intrinsic_joints", s.hash);
}

TEST(BitwiseReference, OnDemandFacetsThatOpen) {
  const FinalState s =
      finalState(testing::smallFracturingSceneText("on_demand"), "on_demand", 1200, 60.0);
  ASSERT_GT(s.broken, 0u) << "the run must break joints";
  checkOrRecord("on_demand_joints", s.hash);
}

}  // namespace
}  // namespace fdem::solver
