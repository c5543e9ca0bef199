// What the tests that need a meshed scene share: a temporary folder that cleans itself up, and a
// scene meshed the way `fdem mesh` then `fdem solve` see it (the mesher writes a .msh, the solver's
// reader reads it back), with the 3D model built from it when that is all a test needs.
#pragma once

#include <filesystem>
#include <string>

#include "fdem/common/scene.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/solver/mesh_reader.hpp"
#include "fdem/solver/model3d.hpp"

namespace fdem::testing {

// A fresh, empty folder in the system's temporary one, named after `tag`, the process and a count
// (ctest runs each test case as its own process, several at once, and other builds' tests may run
// beside them), removed with all it holds when it goes out of scope.
class TempDir {
 public:
  explicit TempDir(const std::string& tag);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::filesystem::path& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// The whole of a text file (empty when it cannot be read: the test's own assertions then say so).
std::string readText(const std::filesystem::path& file);

// A scene from YAML text with the reference materials (reference_materials.hpp) appended; `file`
// is the name its errors cite.
Scene sceneWithReferenceMaterials(const std::string& yaml, const std::string& file);

// A scene, its mesh as the mesher returned it, and the .msh the mesher wrote as the solver reads
// it.
struct MeshedScene {
  Scene scene;
  preprocess::MeshOutput out;
  solver::MeshModel mesh;
};

// Meshes `scene` into a .msh in a TempDir and reads it back (the folder is gone on return).
MeshedScene meshAndRead(const Scene& scene);

// The 3D model of a 3D scene on its mesh: buildSceneTetModel(scene, meshAndRead(scene).mesh).
solver::SceneTetModel meshAndBuildTetModel(const Scene& scene);

}  // namespace fdem::testing
