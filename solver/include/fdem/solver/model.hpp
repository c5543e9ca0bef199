// The simulation model assembled from a scene and its mesh: state arrays, the material table,
// boundary conditions from the mesh's physical groups, initial velocities, and which elements
// may come into contact with which.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "fdem/common/scene.hpp"
#include "fdem/solver/fracture/facets.hpp"
#include "fdem/solver/fracture/joints.hpp"
#include "fdem/solver/kernels/element_forces.hpp"
#include "fdem/solver/mesh_reader.hpp"
#include "fdem/solver/state.hpp"

namespace fdem::solver {

struct BodyInfo {
  std::string name;  // "laminate", "support_<name>", "impactor"
  bool is_impactor = false;
  bool rigid = false;  // moves as a rigid body (impactor with rigid: true or a rigid material)
};

struct SolverModel {
  NodeState nodes;
  ElementState elements;
  NodeIncidence incidence;
  std::vector<MaterialLaw> laws;            // indexed by elements.material
  std::vector<std::string> material_names;  // same indexing
  std::vector<double> law_stiffness;        // Pa, representative E of each law (dt, penalties)
  std::vector<BodyInfo> bodies;
  PlaneKind plane = PlaneKind::Strain;
  double depth = 1.0;                       // m
  std::array<double, 2> gravity{0.0, 0.0};  // m/s2

  // Contact: elements on a body's surface, their contact group (the body) and penalty (Pa).
  // Elements that may crack off (self_contact 1) also touch elements of their own group that
  // share no node with them; the solver adds an element to contact_active when one of its joints
  // breaks.
  std::vector<std::int32_t> contact_active;
  std::vector<std::int32_t> contact_group;  // per element, -1: never in contact
  std::vector<std::uint8_t> self_contact;   // per element; empty: no self-contact
  std::vector<double> contact_penalty;      // per element
  double contact_penalty_factor = 0.0;      // p_c / E, the scene's or the automatic one
  bool contact_penalty_automatic = false;   // the scene left the factor to the solver
  double friction = 0.0;

  // Fracture: joints on every edge of the fracture zones (nodes split there), their material
  // table and the node -> joint incidence for the gather. No joints: no fracture zone.
  JointState joints;
  std::vector<JointMaterial> joint_materials;
  NodeIncidence joint_incidence;
  // Per element (CSR), one slot per joint: -1, and the other side once the joint is released
  // (its broken faces apart), when contact detection may pair the two again.
  std::vector<std::int32_t> released_offsets, released_partners;
  std::vector<std::int32_t> mesh_node;  // per node: the mesh node it copies

  // On-demand fracture (on_demand true): the mesh starts conforming and JointState grows as
  // facets activate. The mesh's interior facets, per facet the joint material it would open into
  // (-1: it never cracks) and its Weibull strength factor (1 without), and the mass of each
  // element (for re-lumping when nodes are duplicated); the fans of the mesh vertices (the
  // incidence before any crack, 3 x element + corner ascending by element), which the splitting
  // and the contact's pairing of a split fan read.
  bool on_demand = false;
  FacetTopology facets;
  NodeIncidence vertex_fans;
  std::vector<std::int32_t> facet_material;  // [n_facets]
  std::vector<double> facet_strength;        // [n_facets]
  std::vector<std::int32_t> facet_joint;     // [n_facets], the joint it opened into, -1
  std::vector<double> element_mass;          // kg (kg/m in 2D) [n_elements]

  std::vector<std::size_t> element_tags;     // gmsh tags, for messages
  std::vector<std::size_t> node_tags;        // gmsh tags per mesh node: see nodeTag
  std::vector<std::int32_t> impactor_nodes;  // empty without an impactor
  std::size_t history_terms = 0;             // Prony terms of the widest viscoelastic law

  // What a step changes (checkpoint.hpp): nodes and elements (cracks split nodes and renumber
  // elements' corners), the incidences, the contact search's elements and partners, the joints
  // and the facets they opened on, the nodes' mesh vertices. The rest (materials, bodies, the
  // mesh's facets and fans, element masses, tags, the Weibull strengths' draws are in
  // facet_strength, which a test may change and so is saved) comes from the scene and the mesh,
  // which the checkpoint's hashes pin, and is rebuilt by buildModel; its sizes are checked.
  template <class Archive>
  void serializeState(Archive& ar) {
    ar.check(elements.count(), "the elements");
    ar.check(facets.count(), "the mesh's interior facets");
    ar.check(bodies.size(), "the bodies");
    ar.check(on_demand, "on-demand fracture");
    ar.check(static_cast<std::int32_t>(plane), "the plane (strain 0, stress 1)");
    ar.io(nodes, elements, incidence, contact_active, contact_group, self_contact, contact_penalty,
          joints, joint_incidence, released_offsets, released_partners, mesh_node, facet_strength,
          facet_joint, impactor_nodes);
  }

  // The gmsh tag of a node, for messages: split copies share their mesh node's. The node's index
  // when the model was built without a mesh's tags.
  std::size_t nodeTag(std::size_t node) const {
    const std::size_t mesh_index =
        mesh_node.empty() ? node : static_cast<std::size_t>(mesh_node[node]);
    return mesh_index < node_tags.size() ? node_tags[mesh_index] : node;
  }
};

// The kernels' law of a scene material; in plane stress lambda becomes lambda* =
// 2 mu lambda / (lambda + 2 mu). PlaneKind::Strain gives the 3D constants (the 3D model's).
MaterialLaw lawFor(const Material& m, PlaneKind plane);

// The nodes of the mesh's physical group `group`, which `scene_key` asks for; InputError naming the
// mesh, the group and the groups present when it is missing or empty.
const std::vector<std::int32_t>& requireNodeSet(const MeshModel& mesh, const std::string& group,
                                                const std::string& scene_key);

// The on-demand joint material of facets between scene materials a and b: the material's own
// fracture law (a == b; a crack in glass, a tear in an interlayer), or the interface the scene
// gives for the pair (debonding), with the scene section it came from (its Weibull seed and
// reference length). InputError naming the key when the scene gives none, or asks for a
// rate-dependent law (calibrated on pre-inserted joints only).
struct SceneJointMaterial {
  JointMaterial material;
  const FractureProperties* properties = nullptr;  // in the scene
};
SceneJointMaterial onDemandJointMaterial(const Scene& scene, const std::string& a,
                                         const std::string& b);

// The uniform variate in (0, 1) of one facet's Weibull draw, a function of the seed and the gmsh
// tags of the facet's mesh vertices (2 in 2D, 3 in 3D; any order) only: a facet keeps its strength
// whichever facets around it may crack (a fracture zone's radius does not reshuffle the strengths
// inside it) and however its nodes are numbered (readMesh orders them for locality).
double facetUnitVariate(std::uint64_t seed, std::span<const std::uint64_t> vertex_tags);

// Builds the model; InputError (naming the scene or mesh file, the key and the group) when the
// mesh lacks a group the scene names, or a material cannot be simulated.
SolverModel buildModel(const Scene& scene, const MeshModel& mesh);

}  // namespace fdem::solver
