// Private to the mesh checks: the pieces mesh_checks.cpp, mesh_quality.cpp and
// mesh_checks_cgal.cpp share (the CGAL part lives in its own file for compile time).
#pragma once

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fdem/preprocess/checks.hpp"

namespace fdem::preprocess::detail {

// Numbers in check messages: %g with a few digits, lengths in millimetres.
inline std::string num(double v, int precision = 4) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", precision, v);
  return buffer;
}
inline std::string mm(double metres) {
  return num(metres * 1e3) + " mm";
}

// Throws InternalError when the arrays of a MeshData are inconsistent.
void validateMesh(const MeshData& mesh);
// "cell 12 (tag 345, body 'laminate', ply 0 'outer')" and the same as JSON, for messages.
std::string describeCell(const MeshData& mesh, std::size_t cell);
nlohmann::json cellJson(const MeshData& mesh, std::size_t cell);
// min_angle, aspect_ratio, the resolution checks and cohesive_zone (mesh_quality.cpp).
std::vector<CheckResult> runQualityChecks(const MeshData& mesh, const CheckOptions& options);
// orientation, interfaces, boundaries, impactor clearance (mesh_checks_cgal.cpp).
std::vector<CheckResult> runCgalChecks(const MeshData& mesh, const CheckOptions& options);

}  // namespace fdem::preprocess::detail
