// The mesh report: counts per group, element sizes, quality, check results, an estimate of the
// stable time step and of the joints the solver will create; as JSON and as a terminal summary.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fdem/common/scene.hpp"
#include "fdem/preprocess/checks.hpp"
#include "fdem/preprocess/mesher.hpp"

namespace fdem::preprocess {

// The check options a scene asks for (thresholds, gap, resolution, cohesive-zone lengths).
CheckOptions checkOptionsFor(const Scene& scene);

struct TimeStepEstimate {
  double elastic = 0.0;       // s, min over elements of h_min / c_p
  double with_joints = 0.0;   // s, also the joint penalty's bound in fracture zones (pre-inserted
                              // joints only; on demand the elastic limit)
  double with_contact = 0.0;  // s, also the contact penalty's bound (the solver's, with sqrt(6))
  double contact_penalty_factor = 0.0;  // the scene's, or the automatic one estimated here
  double contact = 0.0;  // s, the contact penalty's own bound (the solver's contact_dt)
  std::size_t controlling_cell = 0;
  std::string controlling_body;
};
TimeStepEstimate estimateTimeStep(const Scene& scene, const MeshData& mesh);

struct JointEstimate {
  std::size_t joints = 0;  // interior facets of the fracture zones
  std::size_t nodes_after_split = 0;
  std::map<std::string, std::size_t> by_pair;  // "glass-glass", "glass-pvb", ...
};
JointEstimate estimateJoints(const MeshData& mesh);

nlohmann::json buildMeshReport(const Scene& scene, const std::string& scene_hash,
                               const MeshOutput& out, const std::vector<CheckResult>& checks,
                               double check_seconds);
std::string summarizeMeshReport(const nlohmann::json& report);

}  // namespace fdem::preprocess
