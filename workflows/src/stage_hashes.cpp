// The input hash of each stage: which scene keys (and upstream files) a stage's outputs depend
// on, so that a re-run skips exactly the stages whose inputs did not change.
#include <nlohmann/json.hpp>

#include "fdem/common/files.hpp"
#include "fdem/workflows/workflow.hpp"

namespace fdem::workflows {
namespace {

// Removes a key of a mapping if there is one (yaml-cpp's remove on a non-map would throw).
void removeKey(YAML::Node map, const char* key) {
  if (map.IsMap() && map[key]) map.remove(key);
}

std::string section(const YAML::Node& scene, const char* key) {
  return canonicalText(scene.IsMap() ? scene[key] : YAML::Node());
}

}  // namespace

std::string canonicalText(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "null";
  if (node.IsScalar()) return nlohmann::json(node.Scalar()).dump();
  std::string out;
  if (node.IsSequence()) {
    out = "[";
    for (std::size_t i = 0; i < node.size(); ++i) out += (i ? "," : "") + canonicalText(node[i]);
    return out + "]";
  }
  // Mapping order carries no meaning in a scene: sorted keys make equal scenes hash equal.
  std::vector<std::pair<std::string, std::string>> entries;
  for (auto it = node.begin(); it != node.end(); ++it)
    entries.emplace_back(canonicalText(it->first), canonicalText(it->second));
  std::sort(entries.begin(), entries.end());
  out = "{";
  for (std::size_t i = 0; i < entries.size(); ++i)
    out += (i ? "," : "") + entries[i].first + ":" + entries[i].second;
  return out + "}";
}

std::string meshInputHash(const YAML::Node& scene) {
  // The mesher reads the geometry, the mesh section and where the impactor is and how big; not
  // its speed, direction or rigidity, and not the materials' properties (only their names, in
  // the plies). The mesh report's time-step estimates and cohesive-zone check use material
  // properties: they stay those of the scene the mesh was made for (docs/output.md).
  YAML::Node impactor = YAML::Clone(scene.IsMap() ? scene["impactor"] : YAML::Node());
  for (const char* key : {"velocity", "angle", "rigid"}) removeKey(impactor, key);
  // Which cells may crack also depends on which materials have a fracture section (every such
  // ply by default) and on the insertion mode (only pre-inserted joints' zones cut the geometry).
  std::string fracturing;
  if (scene.IsMap() && scene["materials"] && scene["materials"].IsMap()) {
    for (const auto& m : scene["materials"])
      if (m.second.IsMap() && m.second["fracture"]) fracturing += m.first.as<std::string>() + ",";
  }
  std::string insertion;
  if (scene.IsMap() && scene["solver"] && scene["solver"].IsMap() &&
      scene["solver"]["fracture_insertion"])
    insertion = canonicalText(scene["solver"]["fracture_insertion"]);
  const std::string text = std::string("fdem ") + FDEM_VERSION + "\nmesh\ngeometry " +
                           section(scene, "geometry") + "\nmesh " + section(scene, "mesh") +
                           "\nimpactor " + canonicalText(impactor) + "\nfracturing " + fracturing +
                           "\ninsertion " + insertion + "\n";
  return sha256Hex(text);
}

std::string solveInputHash(const YAML::Node& scene, const std::string& mesh_sha256) {
  // Everything but what the solver does not read: the post options, the description, and the
  // thread count (results do not depend on it, DESIGN.md; the workflow sets it per job).
  YAML::Node copy = YAML::Clone(scene);
  removeKey(copy, "post");
  removeKey(copy, "description");
  if (copy.IsMap() && copy["solver"]) removeKey(copy["solver"], "threads");
  const std::string text = std::string("fdem ") + FDEM_VERSION + "\nsolve\nscene " +
                           canonicalText(copy) + "\nmesh " + mesh_sha256 + "\n";
  return sha256Hex(text);
}

std::string postInputHash(const YAML::Node& scene, const std::string& results_sha256) {
  const std::string text = std::string("fdem ") + FDEM_VERSION + "\npost\npost " +
                           section(scene, "post") + "\nresults " + results_sha256 + "\n";
  return sha256Hex(text);
}

}  // namespace fdem::workflows
