// Builds a scene's laminate, supports and impactor in gmsh (OpenCASCADE kernel), meshes it with
// graded refinement at the impact, and writes the .msh file the solver reads.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "fdem/common/scene.hpp"
#include "fdem/preprocess/mesh_data.hpp"

namespace fdem::preprocess {

struct MeshingTimings {
  double geometry = 0.0;    // s, building and fragmenting the CAD model
  double meshing = 0.0;     // s, gmsh mesh generation
  double extraction = 0.0;  // s, reading the mesh back and writing the .msh
};

struct MeshOutput {
  MeshData mesh;
  MeshingTimings timings;
};

// Rejects what the scene validation cannot see without the mesher (check names to downgrade).
void validateForMeshing(const Scene& scene);

// Meshes the scene and writes msh_path (gmsh format 4.1, ASCII). Deterministic for a given scene
// when mesh.threads is 1. Throws InputError when gmsh cannot mesh the geometry as asked.
MeshOutput meshScene(const Scene& scene, const std::filesystem::path& msh_path);

}  // namespace fdem::preprocess
