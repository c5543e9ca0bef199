#include "scene_mesh.hpp"

#include <unistd.h>

#include <atomic>
#include <fstream>
#include <sstream>
#include <system_error>

#include "reference_materials.hpp"

namespace fdem::testing {

namespace fs = std::filesystem;

TempDir::TempDir(const std::string& tag) {
  static std::atomic<int> count{0};
  path_ = fs::temp_directory_path() /
          ("fdem_test_" + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(count++));
  fs::remove_all(path_);  // a folder left by a killed process of the same id
  fs::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ignored;  // a destructor does not throw; what is left is in the temporary folder
  fs::remove_all(path_, ignored);
}

std::string readText(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Scene sceneWithReferenceMaterials(const std::string& yaml, const std::string& file) {
  return parseScene(InputDocument::fromString(yaml + kReferenceMaterials, file));
}

MeshedScene meshAndRead(const Scene& scene) {
  const TempDir dir("mesh");
  MeshedScene m;
  m.scene = scene;
  m.out = preprocess::meshScene(scene, dir / "mesh.msh");
  m.mesh = solver::readMesh(dir / "mesh.msh");
  return m;
}

solver::SceneTetModel meshAndBuildTetModel(const Scene& scene) {
  return solver::buildSceneTetModel(scene, meshAndRead(scene).mesh);
}

}  // namespace fdem::testing
