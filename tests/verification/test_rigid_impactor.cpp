// A rigid impactor stays rigid (its node distances do not change), balances the energy ledger,
// and an oblique impact with friction sets it spinning.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "fdem/common/scene.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/solver/mesh_reader.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/simulation.hpp"

namespace fdem::solver {
namespace {

struct Outcome {
  double max_distance_change = 0.0;  // relative, over all impactor node pairs sampled
  double balance = 0.0;
  double spin_velocity = 0.0;  // m/s, difference of tangential speed across the ball
  bool contacted = false;
};

Outcome impact(const std::string& angle) {
  std::ifstream in(std::string(FDEM_SOURCE_DIR) + "/tests/data/small_2d.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::string from = "gap: 0.1 mm, velocity: 10 m/s}";
  text.replace(text.find(from), from.size(),
               "gap: 0.02 mm, velocity: 10 m/s, rigid: true, angle: " + angle + "}");
  const std::string solver = "  fracture: false\n";
  text.replace(text.find(solver), solver.size(), solver + "  contact: {friction: 0.5}\n");
  const Scene scene = parseScene(InputDocument::fromString(text, "rigid.yaml"));
  const auto msh = std::filesystem::temp_directory_path() / "fdem_test_rigid.msh";
  preprocess::meshScene(scene, msh);
  SolverModel model = buildModel(scene, readMesh(msh));
  const SimulationSettings settings = settingsFor(scene, model);
  Simulation sim(std::move(model), settings);
  const auto& nodes = sim.model().impactor_nodes;
  const std::size_t a = nodes.front(), b = nodes[nodes.size() / 2], c = nodes.back();
  auto dist = [&](std::size_t i, std::size_t j) {
    const auto& x = sim.model().nodes.x;
    return std::hypot(x[2 * i] - x[2 * j], x[2 * i + 1] - x[2 * j + 1]);
  };
  const double d_ab = dist(a, b), d_bc = dist(b, c);
  Outcome o;
  for (int s = 0; s < 3000; ++s) {
    const auto stop = sim.step();
    EXPECT_FALSE(stop.has_value()) << stop->message;
    if (stop) break;
    o.contacted = o.contacted || sim.couples() > 0;
    o.balance = std::max(o.balance, sim.ledger().balanceError());
  }
  o.max_distance_change =
      std::max(std::abs(dist(a, b) / d_ab - 1), std::abs(dist(b, c) / d_bc - 1));
  // Spin: the velocities of the ball's top and bottom nodes differ by 2 R omega in x.
  const auto& x = sim.model().nodes.x;
  const auto& v = sim.model().nodes.v;
  std::size_t top = nodes.front(), bottom = nodes.front();
  for (std::int32_t k : nodes) {
    if (x[2 * k + 1] > x[2 * top + 1]) top = k;
    if (x[2 * k + 1] < x[2 * bottom + 1]) bottom = k;
  }
  o.spin_velocity = v[2 * top] - v[2 * bottom];
  return o;
}

TEST(RigidImpactor, StaysRigidBalancesAndSpinsOnlyWhenOblique) {
  const Outcome normal = impact("0 deg");
  const Outcome oblique = impact("30 deg");
  std::printf(
      "rigid impactor: spin velocity difference %.3g m/s (normal), %.3g m/s (30 deg); balance "
      "%.2e, %.2e\n",
      normal.spin_velocity, oblique.spin_velocity, normal.balance, oblique.balance);
  for (const Outcome* o : {&normal, &oblique}) {
    EXPECT_TRUE(o->contacted);
    EXPECT_LT(o->max_distance_change, 1e-12);
    EXPECT_LT(o->balance, 1e-2);
  }
  // A normal impact spins the ball only through the mesh's asymmetry; friction on an oblique one
  // spins it an order of magnitude more.
  EXPECT_GT(std::abs(oblique.spin_velocity), 1.0);
  EXPECT_LT(std::abs(normal.spin_velocity), 0.1 * std::abs(oblique.spin_velocity));
}

}  // namespace
}  // namespace fdem::solver
