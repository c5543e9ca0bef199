// The workflow file: a scene (a file or inline), overrides of its keys by dotted path, a sweep of
// parameters expanded into named cases, and which stages run. Validated as strictly as the scene.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fdem/common/error.hpp"
#include "fdem/common/params.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/postprocess/verification.hpp"

namespace fdem::workflows {

enum class Stage { Mesh = 0, Solve = 1, Post = 2 };
inline constexpr Stage kAllStages[] = {Stage::Mesh, Stage::Solve, Stage::Post};

std::string_view stageName(Stage s);                        // "mesh", "solve", "post"
std::optional<Stage> stageFromName(std::string_view name);  // nothing for an unknown name
// The case's subdirectory a stage writes: "mesh", "results", "report".
std::string_view stageDirectory(Stage s);

// A key of the scene by its path, checked against the scene schema: "materials.interlayer.E",
// "geometry.plies[1].thickness" (a list element by index, or by its name: plies[outer]).
struct ScenePath {
  enum class Kind { Key, Entry, Index };  // a section key, a map entry's name, a list index
  struct Segment {
    Kind kind = Kind::Key;
    std::string name;       // Key, Entry
    std::size_t index = 0;  // Index
  };
  std::string text;  // canonical, as the scene's messages spell it ("geometry.plies[1].thickness")
  std::vector<Segment> segments;
  const ParamSpec* leaf = nullptr;  // the table entry of the last key (nullptr: a list element)
};

// One value given to a scene key, with where the workflow says so (for messages).
struct Assignment {
  ScenePath path;
  YAML::Node value;
  std::string text;  // the value as written (or generated), for names and the manifest
  std::optional<double> numeric_value;  // numeric keys: the value in SI units
  InputLocation where;
};

enum class Combine { Product, Zip };

struct SweepParameter {
  ScenePath path;
  std::string label;  // the path's short form in case names: "interlayer.E"
  std::vector<Assignment> values;
  InputLocation where;
};

struct Case {
  std::string name;  // unique, filesystem-safe: "interlayer.E=1MPa,impactor.velocity=20m_per_s"
  std::vector<Assignment> assignments;  // one per sweep parameter, in the file's order
};

struct Workflow {
  std::string file;  // the workflow file, for messages
  std::string name;
  std::string description;
  std::string scene_file;       // the scene file as resolved; empty for an inline scene
  std::string base_scene_text;  // the YAML text the scene is read from (for an inline scene: the
                                // workflow file's, whose `scene` key holds it)
  std::vector<Assignment> overrides;  // in the file's order; `stages.post` keys come last
  Combine combine = Combine::Product;
  std::vector<SweepParameter> sweep;
  Stage stop_after = Stage::Post;
  int solve_threads = 0;    // 0: the cores divided among the jobs
  std::vector<Case> cases;  // at least one (named "base" without a sweep)
  // In a file of studies: the study's index (its inline scene is `studies[i].scene`, and its
  // messages name `studies[i].` keys).
  std::optional<std::size_t> study_index;
};

// One study of a file of studies: a workflow of its own, run into DIR/<name>/, and how the
// errors of its figures are measured.
struct Study {
  std::string name;  // filesystem-safe, unique in the file
  Workflow workflow;
  std::vector<postprocess::ErrorSpec> errors;  // in the file's order
  // Hertz line contact (when an error asks for it): from the first case's scene.
  double contact_modulus = 0;  // E*, plane strain, of ply 0's material and the impactor's
  double impactor_radius = 0;
  double force_factor = 1;  // the modelled force to the whole body's (2 for a half model)
};

// A workflow file with a top-level `studies` list (the verification report's format).
struct StudiesFile {
  std::string file;
  std::string name;
  std::string description;
  std::vector<Study> studies;
};

// Whether a YAML file is a workflow (it has a top-level `scene` or `studies` key) rather than a
// scene.
bool isWorkflowFile(const std::string& path);
// Whether a workflow file holds studies (a top-level `studies` key).
bool isStudiesFile(const std::string& path);

// Reads, validates and expands a workflow; every problem is an InputError naming file and key.
// Every case's scene is validated too (the scene's own rules and the mesher's).
Workflow loadWorkflow(const std::string& path);
Workflow parseWorkflow(const std::string& yaml_text, const std::string& path);

// Reads, validates and expands a file of studies (each study as loadWorkflow does, its `errors`
// checked against its figures and swept parameters); InputError naming file and key.
StudiesFile loadStudies(const std::string& path);
StudiesFile parseStudies(const std::string& yaml_text, const std::string& path);

// The schema of the workflow file (keys whose values are scene keys are read by hand).
const Schema& workflowSchema();

// The scene of a case as a YAML tree: the base scene, the overrides, the case's values.
YAML::Node caseSceneTree(const Workflow& workflow, const Case& c);
// The same tree validated as a scene; errors in an overridden or swept value point at the
// workflow file, the others at the scene, each naming the case.
Scene validateCase(const Workflow& workflow, const Case& c);
// The case's scene as the YAML text the stages read.
std::string caseSceneYaml(const YAML::Node& scene);

// A YAML tree as text that depends only on its content (mapping keys sorted), for hashes.
std::string canonicalText(const YAML::Node& node);

// Stage input hashes (SHA-256 hex). mesh: the keys the mesher reads (geometry, mesh, the
// impactor's shape and placement) and the fdem version; solve: the whole scene but what only
// post or the report reads, and the mesh file's hash; post: the post options and the results'
// hash (of run.json, which changes with every solve).
std::string meshInputHash(const YAML::Node& scene);
std::string solveInputHash(const YAML::Node& scene, const std::string& mesh_sha256);
std::string postInputHash(const YAML::Node& scene, const std::string& results_sha256);

}  // namespace fdem::workflows
