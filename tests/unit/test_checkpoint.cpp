// Checkpoint and restart: a Simulation saved mid-run and loaded into a fresh one built from the
// same scene and mesh goes on bitwise as the original (every state array compared after both
// step on, through facets opening, nodes splitting and contact), on 1 and 2 threads; and bad
// checkpoints (foreign, corrupt, truncated, of another format or model) are refused by name.
#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <string>

#include "../verification/small_fracturing.hpp"
#include "fdem/common/error.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/solver/checkpoint.hpp"
#include "fdem/solver/mesh_reader.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/simulation.hpp"

namespace fdem::solver {
namespace {

namespace fs = std::filesystem;

const CheckpointIdentity kIdentity{"test", "scene-hash", "mesh-hash"};

// The small laminate struck at 60 m/s on demand (as test_on_demand's impact): within 1500 steps
// facets open, nodes split, joints break and release, and crack faces meet in contact.
struct Fixture {
  Scene scene;
  MeshModel mesh;
  Fixture()
      : scene(parseScene(InputDocument::fromString(testing::smallFracturingSceneText("on_demand"),
                                                   "small_on_demand.yaml"))) {
    const fs::path msh =
        fs::temp_directory_path() / ("fdem_test_checkpoint_" + std::to_string(::getpid()) + ".msh");
    preprocess::meshScene(scene, msh);
    mesh = readMesh(msh);
    fs::remove(msh);
  }
  Simulation make() const {
    SolverModel model = buildModel(scene, mesh);
    for (std::int32_t n : model.impactor_nodes) {
      model.nodes.x[2 * n + 1] -= 0.099e-3;
      model.nodes.v[2 * n + 1] = -60.0;
    }
    const SimulationSettings settings = settingsFor(scene, model);
    return Simulation(std::move(model), settings);
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void run(Simulation& sim, int steps) {
  for (int s = 0; s < steps; ++s) {
    const auto stop = sim.step();
    ASSERT_FALSE(stop.has_value()) << stop->message;
  }
}

template <class T>
void expectSameBits(const std::vector<T>& a, const std::vector<T>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  EXPECT_TRUE(a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0) << what;
}

// Every array of the model (the ones a step writes and the ones it should not), what the phases
// report, the ledger, the impactor's sample and the contact forces.
void expectSameState(const Simulation& a, const Simulation& b) {
  EXPECT_EQ(a.time(), b.time());
  EXPECT_EQ(a.steps(), b.steps());
  const SolverModel &ma = a.model(), &mb = b.model();
  const NodeState &na = ma.nodes, &nb = mb.nodes;
  expectSameBits(na.x0, nb.x0, "nodes.x0");
  expectSameBits(na.x, nb.x, "nodes.x");
  expectSameBits(na.v, nb.v, "nodes.v");
  expectSameBits(na.f, nb.f, "nodes.f");
  expectSameBits(na.mass, nb.mass, "nodes.mass");
  expectSameBits(na.fixed, nb.fixed, "nodes.fixed");
  expectSameBits(na.fixed_velocity, nb.fixed_velocity, "nodes.fixed_velocity");
  expectSameBits(na.body, nb.body, "nodes.body");
  const ElementState &ea = ma.elements, &eb = mb.elements;
  expectSameBits(ea.nodes, eb.nodes, "elements.nodes");
  expectSameBits(ea.stress, eb.stress, "elements.stress");
  expectSameBits(ea.strain_energy, eb.strain_energy, "elements.strain_energy");
  expectSameBits(ea.nodal_force, eb.nodal_force, "elements.nodal_force");
  expectSameBits(ea.history, eb.history, "elements.history");
  expectSameBits(ea.inv_ref, eb.inv_ref, "elements.inv_ref");
  expectSameBits(ea.area0, eb.area0, "elements.area0");
  expectSameBits(ma.incidence.offsets, mb.incidence.offsets, "incidence.offsets");
  expectSameBits(ma.incidence.entries, mb.incidence.entries, "incidence.entries");
  expectSameBits(ma.joint_incidence.offsets, mb.joint_incidence.offsets, "joint_incidence");
  expectSameBits(ma.joint_incidence.entries, mb.joint_incidence.entries, "joint_incidence");
  expectSameBits(ma.contact_active, mb.contact_active, "contact_active");
  expectSameBits(ma.released_partners, mb.released_partners, "released_partners");
  expectSameBits(ma.mesh_node, mb.mesh_node, "mesh_node");
  expectSameBits(ma.facet_joint, mb.facet_joint, "facet_joint");
  expectSameBits(ma.element_mass, mb.element_mass, "element_mass");
  const JointState &ja = ma.joints, &jb = mb.joints;
  expectSameBits(ja.nodes, jb.nodes, "joints.nodes");
  expectSameBits(ja.damage, jb.damage, "joints.damage");
  expectSameBits(ja.last_separation, jb.last_separation, "joints.last_separation");
  expectSameBits(ja.stick, jb.stick, "joints.stick");
  expectSameBits(ja.stored, jb.stored, "joints.stored");
  expectSameBits(ja.dissipated, jb.dissipated, "joints.dissipated");
  expectSameBits(ja.friction, jb.friction, "joints.friction");
  expectSameBits(ja.work_in, jb.work_in, "joints.work_in");
  expectSameBits(ja.input, jb.input, "joints.input");
  expectSameBits(ja.nodal_force, jb.nodal_force, "joints.nodal_force");
  expectSameBits(ja.broken, jb.broken, "joints.broken");
  expectSameBits(ja.mode, jb.mode, "joints.mode");
  expectSameBits(ja.break_time, jb.break_time, "joints.break_time");
  expectSameBits(ja.facet, jb.facet, "joints.facet");
  expectSameBits(ja.activation, jb.activation, "joints.activation");
  EXPECT_EQ(0, std::memcmp(&a.ledger(), &b.ledger(), sizeof(EnergyLedger))) << "ledger";
  EXPECT_EQ(a.couples(), b.couples());
  EXPECT_EQ(a.detections(), b.detections());
  EXPECT_EQ(a.brokenJoints(), b.brokenJoints());
  std::vector<double> fa, fb;
  a.contactForce(fa);
  b.contactForce(fb);
  expectSameBits(fa, fb, "contact force");
  const ImpactorSample sa = a.impactorSample(), sb = b.impactorSample();
  EXPECT_EQ(0, std::memcmp(&sa, &sb, sizeof(ImpactorSample))) << "impactor sample";
}

// Saved at step 700 with `save_threads`, loaded into a fresh simulation that runs on with
// `load_threads` while the original runs on with `save_threads`: the same bits 800 steps on.
void restartMatches(int save_threads, int load_threads) {
  const Fixture& fx = fixture();
  omp_set_num_threads(save_threads);
  Simulation original = fx.make();
  run(original, 700);
  const std::size_t joints_at_save = original.model().joints.count();
  const std::size_t nodes_at_save = original.model().nodes.count();
  ASSERT_GT(joints_at_save, 0u) << "facets must have opened before the checkpoint";
  ASSERT_GT(nodes_at_save, fx.mesh.nodeCount()) << "nodes must have split before it";
  ASSERT_GT(original.couples(), 0u) << "contact couples must live across it";
  std::string bytes = encodeCheckpoint(kIdentity, original, nullptr);

  omp_set_num_threads(load_threads);
  Simulation restarted = fx.make();
  const CheckpointInfo info = decodeCheckpoint(bytes, "mem", kIdentity, restarted, nullptr);
  EXPECT_EQ(info.steps, 700);
  EXPECT_EQ(info.joints, joints_at_save);
  expectSameState(original, restarted);
  run(restarted, 800);
  omp_set_num_threads(save_threads);
  run(original, 800);
  omp_set_num_threads(1);
  EXPECT_GT(original.model().joints.count(), joints_at_save) << "facets must open after it too";
  EXPECT_GT(original.model().nodes.count(), nodes_at_save) << "and nodes split";
  EXPECT_GT(original.brokenJoints(), 0u);
  std::printf(
      "saved at step 700 (%zu joints, %zu nodes), 800 steps on: %zu joints, %zu nodes, "
      "%zu broken, %zu couples\n",
      joints_at_save, nodes_at_save, original.model().joints.count(),
      original.model().nodes.count(), original.brokenJoints(), original.couples());
  expectSameState(original, restarted);
}

TEST(Checkpoint, RestartedSimulationGoesOnBitwiseOnOneThread) {
  restartMatches(1, 1);
}

TEST(Checkpoint, RestartedSimulationGoesOnBitwiseAcrossThreadCounts) {
  restartMatches(1, 2);
  restartMatches(2, 1);
}

// The encoding lists each field once for both directions: what is loaded encodes to the same
// length, and the simulation's section sizes agree (a field saved but not loaded, or loaded in
// another order, would shift every later section and fail the section checks).
TEST(Checkpoint, LoadedStateEncodesToTheSameLength) {
  const Fixture& fx = fixture();
  Simulation sim = fx.make();
  run(sim, 300);
  const std::string bytes = encodeCheckpoint(kIdentity, sim, nullptr);
  Simulation loaded = fx.make();
  decodeCheckpoint(bytes, "mem", kIdentity, loaded, nullptr);
  EXPECT_EQ(encodeCheckpoint(kIdentity, loaded, nullptr).size(), bytes.size());
}

std::string errorOf(const std::string& bytes, const CheckpointIdentity& expected = kIdentity) {
  Simulation fresh = fixture().make();
  try {
    decodeCheckpoint(bytes, "ckpt", expected, fresh, nullptr);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Checkpoint, RefusesForeignCorruptTruncatedAndOtherFormats) {
  Simulation sim = fixture().make();
  run(sim, 50);
  const std::string good = encodeCheckpoint(kIdentity, sim, nullptr);
  EXPECT_EQ(errorOf(good), "");
  EXPECT_NE(errorOf(good, {"test", "other-scene", "mesh-hash"}).find("another scene"),
            std::string::npos);
  EXPECT_NE(errorOf(good, {"test", "scene-hash", "other-mesh"}).find("another mesh"),
            std::string::npos);
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x10;
  EXPECT_NE(errorOf(flipped).find("corrupt"), std::string::npos);
  EXPECT_NE(errorOf(good.substr(0, good.size() - 100)).find("corrupt"), std::string::npos);
  std::string other_format = good;
  other_format[8] = static_cast<char>(kCheckpointFormat + 1);
  EXPECT_NE(errorOf(other_format).find("format"), std::string::npos);
  EXPECT_NE(errorOf("FDEM").find("not an fdem checkpoint"), std::string::npos);
  EXPECT_NE(errorOf(std::string(200, 'x')).find("not an fdem checkpoint"), std::string::npos);
}

// A checkpoint of the same files but another model (pre-inserted joints: other counts) is
// refused by what differs rather than misread.
TEST(Checkpoint, RefusesAnotherModel) {
  const Scene intrinsic = parseScene(InputDocument::fromString(
      testing::smallFracturingSceneText("intrinsic"), "small_intrinsic.yaml"));
  SolverModel model = buildModel(intrinsic, fixture().mesh);
  const SimulationSettings settings = settingsFor(intrinsic, model);
  Simulation other(std::move(model), settings);
  const std::string bytes = encodeCheckpoint(kIdentity, other, nullptr);
  EXPECT_NE(errorOf(bytes).find("another model"), std::string::npos) << errorOf(bytes);
}

// Written whole or not at all: no temporary left, the header readable, a second write replaces
// the first.
TEST(Checkpoint, FileIsWrittenAtomicallyAndItsHeaderReads) {
  const fs::path dir =
      fs::temp_directory_path() / ("fdem_test_checkpoint_dir_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Simulation sim = fixture().make();
  run(sim, 20);
  RunDriverState driver;
  driver.next_output = 1e-6;
  driver.frames = {{0.0, "frame_00000.vtu"}};
  writeCheckpoint(dir / kCheckpointFileName, kIdentity, sim, &driver);
  run(sim, 20);
  writeCheckpoint(dir / kCheckpointFileName, kIdentity, sim, &driver);
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(e.path().filename(), kCheckpointFileName);
  }
  EXPECT_EQ(files, 1u);
  const CheckpointInfo info = readCheckpointInfo(dir / kCheckpointFileName);
  EXPECT_EQ(info.format, kCheckpointFormat);
  EXPECT_EQ(info.steps, 40);
  EXPECT_EQ(info.identity.scene_sha256, "scene-hash");
  Simulation loaded = fixture().make();
  RunDriverState back;
  readCheckpoint(dir / kCheckpointFileName, kIdentity, loaded, &back);
  EXPECT_EQ(back.next_output, 1e-6);
  ASSERT_EQ(back.frames.size(), 1u);
  EXPECT_EQ(back.frames[0].second, "frame_00000.vtu");
  expectSameState(sim, loaded);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fdem::solver
