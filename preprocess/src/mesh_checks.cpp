// Runs the mesh checks in their fixed order and applies the scene's downgrades. The checks
// themselves live in mesh_quality.cpp (plain geometry) and mesh_checks_cgal.cpp (exact
// predicates, box intersection and AABB trees).
#include <algorithm>
#include <string>
#include <vector>

#include "checks_detail.hpp"
#include "fdem/common/error.hpp"
#include "fdem/preprocess/checks.hpp"

namespace fdem::preprocess {

const char* toString(CheckStatus s) {
  switch (s) {
    case CheckStatus::Pass:
      return "pass";
    case CheckStatus::Warning:
      return "warning";
    case CheckStatus::Fail:
      return "fail";
  }
  return "unknown";
}

const std::vector<std::string>& checkNames() {
  static const std::vector<std::string> names = {"orientation",
                                                 "min_angle",
                                                 "aspect_ratio",
                                                 "interfaces_conforming",
                                                 "boundary_closed",
                                                 "boundary_simple",
                                                 "impactor_clearance",
                                                 "resolution_through_plies",
                                                 "resolution_impact_zone",
                                                 "cohesive_zone"};
  return names;
}

std::vector<CheckResult> runMeshChecks(const MeshData& mesh, const CheckOptions& options) {
  detail::validateMesh(mesh);
  std::vector<CheckResult> all = detail::runCgalChecks(mesh, options);
  std::vector<CheckResult> quality = detail::runQualityChecks(mesh, options);
  all.insert(all.end(), std::make_move_iterator(quality.begin()),
             std::make_move_iterator(quality.end()));

  const auto& names = checkNames();
  std::vector<CheckResult> ordered;
  ordered.reserve(names.size());
  for (const std::string& name : names) {
    auto it =
        std::find_if(all.begin(), all.end(), [&](const CheckResult& r) { return r.name == name; });
    if (it == all.end()) throw InternalError("mesh checks: check '" + name + "' did not run");
    CheckResult r = std::move(*it);
    const bool downgrade = std::find(options.downgrade.begin(), options.downgrade.end(), name) !=
                           options.downgrade.end();
    if (downgrade && r.status == CheckStatus::Fail) {
      r.status = CheckStatus::Warning;
      r.downgraded = true;
      r.message += " (downgraded by mesh.checks.downgrade)";
    }
    ordered.push_back(std::move(r));
  }
  return ordered;
}

bool anyFailed(const std::vector<CheckResult>& results) {
  return std::any_of(results.begin(), results.end(),
                     [](const CheckResult& r) { return r.status == CheckStatus::Fail; });
}

}  // namespace fdem::preprocess
