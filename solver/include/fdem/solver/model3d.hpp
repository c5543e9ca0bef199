// The 3D model assembled from a scene and its tetrahedral mesh (issue 16): the material table,
// lumped masses, supports and symmetry planes from the mesh's physical groups, the impactor's
// initial velocity, and the surface tetrahedra that contact searches.
#pragma once

#include <string>
#include <vector>

#include "fdem/common/scene.hpp"
#include "fdem/solver/mesh_reader.hpp"
#include "fdem/solver/solid3d/tet_fracture.hpp"
#include "fdem/solver/solid3d/tet_model.hpp"

namespace fdem::solver {

struct SceneTetModel {
  TetModel model;                            // nodes, tetrahedra, incidence, laws, gravity
  std::vector<std::string> material_names;   // indexed like model.laws
  std::vector<double> law_stiffness;         // Pa, representative E of each law (penalties)
  std::vector<std::string> body_names;       // the mesh's, indexed by tets.body
  int impactor_body = -1;                    // -1: no impactor
  bool impactor_rigid = false;               // moves as a rigid body (model.rigid_nodes)
  std::vector<std::int32_t> impactor_nodes;  // ascending
  // Contact: per tetrahedron its group (bonded bodies, the laminate and its rubber strips, 0; the
  // impactor 1), and the tetrahedra with a face on their group's surface (a face no other
  // tetrahedron of the group shares), ascending: what the search starts with.
  std::vector<std::int32_t> contact_group;
  std::vector<std::int32_t> surface_tets;
  // On-demand fracture (solver.fracture with a fracture zone, docs/theory.md "3D fracture"): the
  // facets with a zone tetrahedron on either side may open, each into the joint material of its
  // pair of scene materials, with a Weibull factor drawn per facet. No zone: fractures false.
  bool fractures = false;
  TetFractureSettings fracture;
};

// Builds the 3D model. Supports: a simple support (the mesher's lines on the bottom face) holds
// the vertical (z) displacement, a clamped face and a rubber strip's base hold all three; symmetry
// planes hold their normal displacement (symmetry_x: x; a quarter model's symmetry_y: y). The
// impactor moves at its speed along the direction tilted `angle` from the downward normal towards
// +x, except along held dofs. Viscous damping eta = 2 xi h sqrt(E rho) per material, h the edge of
// the regular tetrahedron of the material's mean volume (the 2D rule, docs/theory.md). InputError
// (naming the mesh or scene file) when the mesh is not 3D, is another scene's (plies, impactor),
// lacks a group the scene names, or has a degenerate tetrahedron; InputError naming the scene key
// when a fracture zone's facet has no fracture law (a material without `fracture`, two materials
// without an interface), pre-inserted joints are asked for in 3D, or a rubber strip is rigid. A
// rigid impactor (impactor.rigid, or a rigid material) is setRigidBody's: its laws' rigid copies
// are appended to material_names and law_stiffness too.
SceneTetModel buildSceneTetModel(const Scene& scene, const MeshModel& mesh);

}  // namespace fdem::solver
