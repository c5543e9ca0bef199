// Geometric checks run on every mesh (CGAL's exact predicates and search trees): orientation,
// quality, conforming ply interfaces, closed and simple boundaries, impactor clearance and
// resolution. Each check passes, warns or fails, with numbers that say why.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "fdem/preprocess/mesh_data.hpp"

namespace fdem::preprocess {

enum class CheckStatus { Pass, Warning, Fail };
const char* toString(CheckStatus s);

struct CheckResult {
  std::string name;  // stable id: "orientation", "min_angle", ...
  CheckStatus status = CheckStatus::Pass;
  std::string message;                                // one line for the terminal
  nlohmann::json details = nlohmann::json::object();  // numbers for mesh_report.json
  bool downgraded = false;                            // a failure the scene turned into a warning
};

// What the checks need to know beyond the mesh; angles in radians, lengths in metres.
struct CheckOptions {
  double min_angle_warning = 0.349066;  // 20 deg
  double min_angle_error = 0.0872665;   // 5 deg
  double aspect_ratio_warning = 5.0;
  double aspect_ratio_error = 50.0;
  std::vector<std::string> downgrade;  // checks whose failure only warns

  std::optional<double> impactor_gap;  // asked clearance between impactor and laminate
  double gap_relative_tolerance = 0.05;

  std::vector<int> min_elements_through_ply;  // per ply (size = plies), 0: not checked

  struct ImpactZone {
    std::array<double, 2> center{0.0, 0.0};  // in-plane impact point (x; x, y in 3D)
    double radius = 0.0;
    double element_size = 0.0;
    double size_tolerance = 0.25;  // measured mean size may exceed the asked one by this fraction
    // When set, the zone is the disc (ball) of `radius` around the impact point at this height
    // (mesh.impact_zone.shape: around_point); otherwise the band (cylinder) through the laminate.
    std::optional<double> point_height;
  };
  std::optional<ImpactZone> impact_zone;

  // Per ply: cohesive-zone length l_cz = E G / f_t^2 of a ply that may fracture (0: none).
  std::vector<double> cohesive_zone_length;
};

// The names of all checks, in the order they run (for validating `mesh.checks.downgrade`).
const std::vector<std::string>& checkNames();

std::vector<CheckResult> runMeshChecks(const MeshData& mesh, const CheckOptions& options);

// Element quality: radius ratio d*r/R (1 for the regular element, 0 for a degenerate one).
std::vector<double> elementQuality(const MeshData& mesh);
// Smallest interior angle (2D) or dihedral angle (3D) of each element, radians.
std::vector<double> elementMinAngle(const MeshData& mesh);
// Mean edge length of each element, m.
std::vector<double> elementSize(const MeshData& mesh);
// Smallest altitude of each element (for the stable time step), m.
std::vector<double> elementMinAltitude(const MeshData& mesh);

bool anyFailed(const std::vector<CheckResult>& results);

}  // namespace fdem::preprocess
