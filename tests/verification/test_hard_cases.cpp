// Hard cases of the fracture solver (small sizes): each must run to its end, or stop early with a
// message naming the cause; never a non-finite state or a runaway ledger. The outcome of each is
// printed (and listed in docs/verification.md).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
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
#include "structured.hpp"

namespace fdem::solver {
namespace {

std::string smallFracturing() {
  return testing::smallFracturingSceneText();
}

// The same small laminate with on-demand fracture (the default; the cases above are of the
// pre-inserted joints).
std::string smallOnDemand() {
  return testing::smallFracturingSceneText("on_demand");
}

void replaceOnce(std::string& text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
}

struct Outcome {
  bool completed = false;
  std::string stop;
  double balance = 0.0, time = 0.0;
  std::size_t broken = 0, fragments = 0, elements = 0;
  bool finite = true;
};

// Meshes and runs a scene text from 1 um above the plate to end_time.
Outcome runScene(const std::string& name, const std::string& text, double end_time) {
  const Scene scene = parseScene(InputDocument::fromString(text, name + ".yaml"));
  const auto msh = std::filesystem::temp_directory_path() /
                   ("fdem_hard_" + name + "_" + std::to_string(::getpid()) + ".msh");
  preprocess::meshScene(scene, msh);
  SolverModel model = buildModel(scene, readMesh(msh));
  std::filesystem::remove(msh);
  const SimulationSettings settings = settingsFor(scene, model);
  // The ball starts a micrometre above the plate (along its line of flight).
  for (std::int32_t n : model.impactor_nodes) {
    model.nodes.x[2 * n] += 0.099e-3 * std::sin(scene.impactor.angle);
    model.nodes.x[2 * n + 1] -= 0.099e-3 * std::cos(scene.impactor.angle);
  }
  Outcome o;
  o.elements = model.elements.count();
  Simulation sim(std::move(model), settings);
  o.completed = true;
  while (sim.time() < end_time) {
    if (const auto stop = sim.step()) {
      o.completed = false;
      o.stop = stop->message;
      break;
    }
  }
  const SolverModel& m = sim.model();
  for (double v : m.nodes.x) o.finite = o.finite && std::isfinite(v);
  o.balance = sim.ledger().balanceError();
  o.time = sim.time();
  o.broken = sim.brokenJoints();
  std::vector<std::int32_t> fragment;
  o.fragments = labelFragments(m.nodes.count(), m.elements.nodes, m.joints, fragment);
  std::printf(
      "hard case %s: %s at t = %.3g us; balance %.2e; %zu broken joints, %zu fragments%s%s\n",
      name.c_str(), o.completed ? "completed" : "stopped", o.time * 1e6, o.balance, o.broken,
      o.fragments, o.completed ? "" : "; ", o.stop.c_str());
  testing::recordFigure("hard." + name + ".balance", o.balance, "ledger balance error");
  testing::recordFigure("hard." + name + ".broken", static_cast<double>(o.broken), "joints");
  testing::recordFigure("hard." + name + ".fragments", static_cast<double>(o.fragments),
                        "fragments");
  return o;
}

// Finished with a sound state, or stopped with a message that names the cause.
void expectSound(const Outcome& o) {
  EXPECT_TRUE(o.finite);
  if (o.completed) {
    EXPECT_LT(o.balance, 0.01);
  } else {
    EXPECT_FALSE(o.stop.empty());
    EXPECT_NE(o.stop.find(" at t = "), std::string::npos) << o.stop;
  }
}

// A fast impact on a scene text (pre-inserted or on-demand joints): it finishes soundly and
// breaks a lot (at 300 m/s pieces are thrown off, in contact with each other and the ball).
void expectFastImpact(std::string text, const std::string& name, const std::string& speed) {
  replaceOnce(text, "velocity: 10 m/s", "velocity: " + speed);
  const Outcome o = runScene(name, text, 6e-6);
  expectSound(o);
  EXPECT_TRUE(o.completed) << o.stop;
  if (speed == "100 m/s") {
    EXPECT_GT(o.broken, 50u);
  }
  if (speed == "300 m/s") {
    EXPECT_GT(o.fragments, 20u);
  }
}

TEST(HardCases, ImpactAt100MetresPerSecond) {
  expectFastImpact(smallFracturing(), "v100", "100 m/s");
}

TEST(HardCases, ImpactAt300MetresPerSecondFlingsFragments) {
  expectFastImpact(smallFracturing(), "v300", "300 m/s");
}

TEST(HardCases, ObliqueImpactAt30Degrees) {
  std::string text = smallFracturing();
  replaceOnce(text, "velocity: 10 m/s", "velocity: 50 m/s, angle: 30 deg");
  const Outcome o = runScene("oblique", text, 6e-6);
  expectSound(o);
  EXPECT_TRUE(o.completed) << o.stop;
}

TEST(HardCases, ContactPenaltyOf1000E) {
  std::string text = smallFracturing();
  replaceOnce(text, "  fracture: true", "  fracture: true\n  contact: {penalty_factor: 1000}");
  replaceOnce(text, "velocity: 10 m/s", "velocity: 50 m/s");
  const Outcome o = runScene("penalty1000", text, 1.5e-6);
  expectSound(o);
  EXPECT_TRUE(o.completed) << o.stop;
}

TEST(HardCases, JointPenaltyOf1000E) {
  std::string text = smallFracturing();
  replaceOnce(text, "fracture: {tensile_strength: 45 MPa, fracture_energy_I: 8 J/m2}",
              "fracture: {tensile_strength: 45 MPa, fracture_energy_I: 8 J/m2, penalty_factor: "
              "1000}");
  replaceOnce(text, "velocity: 10 m/s", "velocity: 50 m/s");
  const Outcome o = runScene("joint_penalty1000", text, 1.5e-6);
  expectSound(o);
  EXPECT_TRUE(o.completed) << o.stop;
}

TEST(HardCases, InterlayerOneElementThick) {
  std::string text = smallFracturing();
  replaceOnce(text, "material: pvb, thickness: 0.76 mm", "material: pvb, thickness: 0.25 mm");
  replaceOnce(text, "min_elements_through_ply: 3", "min_elements_through_ply: 1");
  replaceOnce(text, "velocity: 10 m/s", "velocity: 50 m/s");
  const Outcome o = runScene("thin_interlayer", text, 6e-6);
  expectSound(o);
  EXPECT_TRUE(o.completed) << o.stop;
}

TEST(HardCases, SoftInterlayerStretchedPastDouble) {
  // A 1 MPa rubber-like strip (plane strain, nearly incompressible) pulled to 2.2 times its
  // length, quasi-statically (end speed 1/6 of its wave speed).
  const double length = 10e-3, height = 2e-3;
  const MeshModel mesh = testing::structuredStrip(length, height, 20, 4);
  const Scene scene = testing::stripScene(length, height, "plane_strain", "",
                                          "{E: 1 MPa, nu: 0.45, density: 1100 kg/m3}");
  SolverModel model = buildModel(scene, mesh);
  const double c = std::sqrt(1e6 / 1100.0), v = c / 6.0, end = 1.2 * length / v;
  for (std::int32_t n : mesh.node_sets.at("right")) {
    model.nodes.fixed[2 * n] = 1;
    model.nodes.fixed_velocity[2 * n] = v;
  }
  for (std::int32_t n : mesh.node_sets.at("left")) model.nodes.fixed[2 * n] = 1;
  model.nodes.fixed[2 * mesh.node_sets.at("left").front() + 1] = 1;
  SimulationSettings settings = settingsFor(scene, model);
  Simulation sim(std::move(model), settings);
  std::optional<StopReason> stop;
  while (sim.time() < end && !(stop = sim.step())) {
  }
  double right = 0.0;
  for (std::int32_t n : mesh.node_sets.at("right"))
    right = std::max(right, sim.model().nodes.x[2 * n]);
  std::printf("hard case soft_interlayer: %s, stretch %.2f, balance %.2e%s%s\n",
              stop ? "stopped" : "completed", right / length, sim.ledger().balanceError(),
              stop ? "; " : "", stop ? stop->message.c_str() : "");
  testing::recordFigure("hard.soft_interlayer.stretch", right / length, "length / initial");
  testing::recordFigure("hard.soft_interlayer.balance", sim.ledger().balanceError(),
                        "ledger balance error");
  EXPECT_FALSE(stop.has_value()) << stop->message;
  EXPECT_GT(right / length, 2.0);
  EXPECT_LT(sim.ledger().balanceError(), 0.01);
}

// On-demand fracture under the same hard cases: fast impacts that open and break many facets at
// once under the contact, an oblique one, and the step at 0.95 x its limit (the opened joints'
// slope follows the step, docs/theory.md).
TEST(HardCasesOnDemand, ImpactAt100MetresPerSecond) {
  expectFastImpact(smallOnDemand(), "od_v100", "100 m/s");
}

TEST(HardCasesOnDemand, ImpactAt300MetresPerSecondFlingsFragments) {
  expectFastImpact(smallOnDemand(), "od_v300", "300 m/s");
}

TEST(HardCasesOnDemand, ObliqueImpactAtTheStepLimit) {
  std::string text = smallOnDemand();
  replaceOnce(text, "velocity: 10 m/s", "velocity: 60 m/s, angle: 30 deg");
  replaceOnce(text, "  fracture: true", "  fracture: true\n  time_step_safety: 0.95");
  const Outcome o = runScene("od_oblique_095", text, 6e-6);
  expectSound(o);
  EXPECT_TRUE(o.completed) << o.stop;
  EXPECT_GT(o.broken, 0u);
}

}  // namespace
}  // namespace fdem::solver
