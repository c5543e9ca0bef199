// 3D results (docs/output.md "3D results"): the tetrahedral frame's arrays and sizes read back
// with postprocess's reader, and `fdem solve` on a tiny quarter plate end to end (run.json, frames,
// impactor.csv), with `fdem post` and checkpoints refused by name.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "../common/reference_materials.hpp"
#include "../common/scene_mesh.hpp"
#include "fdem/postprocess/vtu_reader.hpp"
#include "fdem/solver/output.hpp"
#include "fdem/solver/solid3d/tet_model.hpp"

namespace fdem::solver {
namespace {

namespace fs = std::filesystem;
namespace pp = fdem::postprocess;

using fdem::testing::readText;
using fdem::testing::TempDir;

TEST(TetFrame, WritesTetrahedraWithTheirArrays) {
  const TetMesh mesh = structuredBoxMesh({2, 1, 1}, {2e-3, 1e-3, 1e-3});
  const std::size_t m = mesh.tets.size() / 4;
  std::vector<std::int32_t> material(m, 0), body(m, 0), ply(m, 1);
  TetModel model =
      buildTetModel(mesh.x0, mesh.tets, material, {neoHookeanLaw3(70e9, 0.22, 2500.0)}, body, ply);
  const std::size_t n = model.nodes.count();
  for (std::size_t i = 0; i < n; ++i) {
    model.nodes.x[3 * i + 2] += 1e-6 * static_cast<double>(i);
    model.nodes.v[3 * i] = 2.0;
  }
  // Uniaxial 10 MPa along x plus 3 MPa of yz shear in the first tetrahedron: von Mises
  // sqrt(s^2 + 3 t^2), largest principal stress 10 MPa; the others at rest.
  std::fill(model.tets.stress.begin(), model.tets.stress.end(), 0.0);
  model.tets.stress[0] = 10e6;
  model.tets.stress[4] = 3e6;
  const TempDir dir("run3d_frame");
  ResultsWriter writer(dir.path());
  writer.writeFrame(0.0, model);
  writer.writeFrame(1e-6, model);
  ASSERT_EQ(writer.frameCount(), 2u);

  const pp::VtuFile vtu(dir / "frame_00001.vtu");
  EXPECT_EQ(vtu.pointCount(), n);
  EXPECT_EQ(vtu.cellCount(), m);
  EXPECT_EQ(vtu.cellTypes(), std::vector<int>{pp::kVtkTetra});
  const std::vector<double> u = vtu.pointArrayDouble("displacement", 3);
  const std::vector<double> v = vtu.pointArrayDouble("velocity", 3);
  ASSERT_EQ(u.size(), 3 * n);
  ASSERT_EQ(v.size(), 3 * n);
  EXPECT_DOUBLE_EQ(u[3 * 5 + 2], 5e-6);
  EXPECT_DOUBLE_EQ(v[3 * 5], 2.0);
  const std::vector<double> stress = vtu.cellArrayDouble("stress", 6);
  ASSERT_EQ(stress.size(), 6 * m);
  EXPECT_DOUBLE_EQ(stress[0], 10e6);
  EXPECT_DOUBLE_EQ(stress[4], 3e6);
  const std::vector<double> vm = vtu.cellArrayDouble("von_mises");
  const std::vector<double> principal = vtu.cellArrayDouble("max_principal_stress");
  ASSERT_EQ(vm.size(), m);
  ASSERT_EQ(principal.size(), m);
  EXPECT_NEAR(vm[0], std::sqrt(100e12 + 3 * 9e12), 1e-3);
  EXPECT_NEAR(principal[0], 10e6, 1e-6);
  EXPECT_DOUBLE_EQ(vm[1], 0.0);
  for (const char* name : {"material", "body", "ply"})
    EXPECT_EQ(vtu.cellArrayInt(name).size(), m) << name;
  EXPECT_EQ(vtu.cellArrayInt("ply")[0], 1);
  EXPECT_EQ(vtu.cellArrayDouble("density")[0], 2500.0);
  EXPECT_EQ(vtu.cellArrayDouble("strain_energy").size(), m);

  const std::vector<pp::PvdEntry> pvd = pp::readPvd(dir / "frames.pvd");
  ASSERT_EQ(pvd.size(), 2u);
  EXPECT_DOUBLE_EQ(pvd[1].time, 1e-6);
  EXPECT_EQ(pvd[1].file.filename(), "frame_00001.vtu");
}

TEST(TetFrame, ImpactorCsvHasForceColumnsOnlyWhenAsked) {
  const TempDir dir("run3d_impactor");
  ResultsWriter writer(dir.path());
  ImpactorSample3 s;
  s.time = 1e-6;
  s.position[2] = 3e-3;
  s.velocity[2] = -10.0;
  writer.writeImpactor(std::vector<ImpactorSample3>{s}, false);
  EXPECT_EQ(readText(dir / "impactor.csv"),
            "time,position_x,position_y,position_z,velocity_x,velocity_y,velocity_z\n"
            "1e-06,0,0,0.003,0,0,-10\n");
  writer.writeImpactor(std::vector<ImpactorSample3>{s}, true);
  EXPECT_EQ(
      readText(dir / "impactor.csv").substr(0, 94),
      "time,position_x,position_y,position_z,velocity_x,velocity_y,velocity_z,force_x,force_y,"
      "force_z");
}

// A quarter plate 6 x 6 mm of 1 / 0.5 / 1 mm under a 1 mm ball, coarse (a few thousand
// tetrahedra), 2 us.
const char* kTinyScene = R"(name: run3d_tiny
geometry:
  dimension: 3d
  span: 12 mm
  width: 12 mm
  symmetry: quarter
  plies:
    - {name: outer, material: glass, thickness: 1 mm}
    - {name: interlayer, material: pvb, thickness: 0.5 mm}
    - {name: inner, material: glass, thickness: 1 mm}
  supports:
    - {name: ring, type: simple, positions: [5 mm]}
impactor: {shape: sphere, radius: 1 mm, material: steel, gap: 0.02 mm, velocity: 10 m/s, impact_point: [0, 0]}
mesh:
  element_size: 2 mm
  impact_zone: {radius: 1 mm, element_size: 0.8 mm, transition: 2 mm}
  min_elements_through_ply: 1
  checks: {downgrade: [cohesive_zone, min_angle, aspect_ratio]}
solver:
  end_time: 2 us
  output_interval: 1 us
)";

int runFdem(const std::string& args, const fs::path& log) {
  const std::string command = std::string("OMP_WAIT_POLICY=PASSIVE \"") + FDEM_BINARY + "\" " +
                              args + " > \"" + log.string() + "\" 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(Solve3d, SolvesAQuarterPlateEndToEnd) {
  const TempDir dir("run3d_solve");
  const fs::path scene = dir / "scene.yaml";
  std::ofstream(scene) << kTinyScene << fdem::testing::kReferenceMaterials;
  const fs::path log = dir / "log.txt";
  ASSERT_EQ(
      runFdem("mesh \"" + scene.string() + "\" --out \"" + (dir / "mesh").string() + "\"", log), 0)
      << readText(log);
  const std::string solve = "solve \"" + scene.string() + "\" --mesh \"" +
                            (dir / "mesh" / "mesh.msh").string() + "\" --out \"" +
                            (dir / "results").string() + "\"";
  ASSERT_EQ(runFdem(solve, log), 0) << readText(log);

  const nlohmann::json run = nlohmann::json::parse(readText(dir / "results" / "run.json"));
  EXPECT_EQ(run["status"], "completed");
  EXPECT_EQ(run["dimension"], 3);
  EXPECT_GT(run["steps"].get<int>(), 0);
  EXPECT_LE(run["dt"].get<double>(), run["stable_dt"].get<double>());
  EXPECT_LT(run["energy_balance_error"].get<double>(), 1e-6);
  const std::vector<pp::PvdEntry> frames = pp::readPvd(dir / "results" / "frames.pvd");
  ASSERT_EQ(frames.size(), 3u);  // 0, 1 and 2 us
  // A frame is written at the first step within half a step of its time.
  EXPECT_NEAR(frames.back().time, 2e-6, 0.5 * run["dt"].get<double>());
  const pp::VtuFile last(frames.back().file);
  EXPECT_EQ(last.cellCount(), run["elements"].get<std::size_t>());
  EXPECT_EQ(last.pointCount(), run["nodes"].get<std::size_t>());
  EXPECT_EQ(last.cellTypes(), std::vector<int>{pp::kVtkTetra});
  EXPECT_TRUE(last.hasCellArray("von_mises"));
  // The ball falls at 10 m/s with no contact force (it starts 20 um above the plate: no contact
  // within 2 us).
  const std::string impactor = readText(dir / "results" / "impactor.csv");
  EXPECT_EQ(impactor.rfind("time,position_x,position_y,position_z,velocity_x", 0), 0u);
  EXPECT_NE(impactor.find(",-10,0,0,0\n"), std::string::npos) << impactor;
  EXPECT_GT(run["contact"]["penalty_factor"].get<double>(), 0.0);
  // The reference glass has a fracture section and mesh.fracture is left out: every glass ply may
  // crack on demand (nothing reaches the strength before the ball lands), which the frames and
  // run.json say.
  EXPECT_TRUE(run["warnings"].empty()) << run.dump();
  ASSERT_TRUE(run["fracture"].is_object()) << run.dump();
  EXPECT_EQ(run["fracture"]["joints"].get<int>(), 0);
  EXPECT_EQ(run["fracture"]["broken_joints"].get<int>(), 0);
  EXPECT_TRUE(last.hasCellArray("damage"));
  EXPECT_TRUE(last.hasCellArray("fragment"));
  EXPECT_FALSE(fs::exists(dir / "results" / "cracks.vtu"));
  EXPECT_EQ(readText(dir / "results" / "energy.csv").rfind("time,kinetic,strain,", 0), 0u);

  // The 3D report of an elastic run: no cracks, said; the impactor's force and the energies.
  ASSERT_EQ(runFdem("post \"" + (dir / "results").string() + "\" --out \"" +
                        (dir / "report").string() + "\" --no-pictures",
                    log),
            0)
      << readText(log);
  const nlohmann::json report = nlohmann::json::parse(readText(dir / "report" / "report.json"));
  EXPECT_EQ(report["dimension"], 3);
  EXPECT_EQ(report["cracks"]["triangles"].get<int>(), 0) << report["cracks"].dump();
  EXPECT_NE(readText(dir / "report" / "report.md").find("No cracks"), std::string::npos);
  // No checkpoints in 3D yet: refused, not ignored.
  EXPECT_EQ(runFdem(solve + " --checkpoint-every 10s", log), 2);
  EXPECT_NE(readText(log).find("not available in 3D yet"), std::string::npos) << readText(log);
}

}  // namespace
}  // namespace fdem::solver
