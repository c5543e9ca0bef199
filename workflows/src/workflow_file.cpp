// Reading a workflow file: its key table, scene paths checked against the scene schema,
// overrides, sweeps (lists and linear or log ranges with units) expanded into named cases, and
// each case's scene built and validated with the scene's own rules.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <set>

#include "fdem/common/files.hpp"
#include "fdem/common/units.hpp"
#include "fdem/preprocess/mesher.hpp"
#include "fdem/workflows/workflow.hpp"

namespace fdem::workflows {
namespace fs = std::filesystem;

std::string_view stageName(Stage s) {
  switch (s) {
    case Stage::Mesh:
      return "mesh";
    case Stage::Solve:
      return "solve";
    case Stage::Post:
      return "post";
  }
  return "?";
}

std::optional<Stage> stageFromName(std::string_view name) {
  for (Stage s : kAllStages)
    if (stageName(s) == name) return s;
  return std::nullopt;
}

std::string_view stageDirectory(Stage s) {
  switch (s) {
    case Stage::Mesh:
      return "mesh";
    case Stage::Solve:
      return "results";
    case Stage::Post:
      return "report";
  }
  return "?";
}

namespace {

// A product of sweeps is a study, not a denial of service: beyond this it is surely a mistake.
constexpr std::size_t kMaxCases = 10000;
// Case names become directory names; longer ones are shortened with a hash to stay unique.
constexpr std::size_t kMaxCaseNameLength = 200;
// Values of one range: beyond this a range is surely a typo for a smaller one.
constexpr int kMaxRangeSteps = 1000;

std::vector<SectionSpec> workflowSections() {
  std::vector<SectionSpec> s;
  // `scene`, `overrides` and `sweep.parameters` hold scene keys and values, whose rules are the
  // scene schema's: this table lists them so that their names are checked, and the code below
  // reads them against the scene schema.
  s.push_back(
      {"workflow",
       "A study: a scene, changes to its keys, a sweep of cases, the stages to run.",
       {
           text("name", "Name of the study (default: the workflow file's name)."),
           text("description", "One or two lines on what the study shows."),
           text("scene",
                "The scene: a file path (relative to this file) or an inline mapping (required "
                "unless the file has `studies`)."),
           section("overrides", "overrides",
                   "Scene keys by dotted path and the value each case gets, e.g. "
                   "`materials.interlayer.E: \"300 MPa\"`."),
           section("sweep", "sweep", "Parameters varied over the cases."),
           section("stages", "stages", "Which stages run and their options."),
           list("studies", "study",
                "Several studies, each a workflow of its own run into DIR/<name>, and a "
                "speed-against-error report of them (instead of scene, overrides, sweep, stages)."),
       }});
  s.push_back(
      {"study",
       "One study of a file of studies: a workflow body, and how its errors are measured.",
       {
           text("name", "Name of the study: its directory under DIR (letters, digits, . _ -).")
               .req(),
           text("description", "One or two lines on what the study shows."),
           text("scene", "The scene: a file path (relative to this file) or an inline mapping.")
               .req(),
           section("overrides", "overrides", "Scene keys by dotted path, for every case."),
           section("sweep", "sweep", "Parameters varied over the cases."),
           section("stages", "stages", "Which stages run and their options."),
           map("errors", "error",
               "Figures (report keys) whose error the report shows, and what each is measured "
               "against."),
       }});
  s.push_back(
      {"error",
       "How the error of one figure is measured.",
       {
           choice("against", {"finest", "value", "hertz_line_contact"},
                  "finest: the study's most resolved case (a convergence error); value: a fixed "
                  "value; hertz_line_contact: the half-width of Hertz line contact.")
               .req(),
           text("resolution",
                "against: finest: the swept parameter that orders the cases (default: the only "
                "swept parameter)."),
           choice("finest", {"smallest", "largest"},
                  "against: finest: whether the most resolved case has the smallest (a mesh "
                  "size, a time-step factor) or the largest (a penalty) value.")
               .def("smallest"),
           text("value", "against: value: the reference, with the figure's unit."),
       }});
  s.push_back({"overrides", "Scene keys by dotted path (read against the scene schema).", {}});
  s.push_back(
      {"sweep",
       "Parameters varied over the cases, combined as a product or zipped.",
       {
           choice("combine", {"product", "zip"},
                  "product: every combination; zip: the i-th values together (equal lengths).")
               .def("product"),
           section("parameters", "sweep_parameters",
                   "Scene keys by dotted path, each with a list of values or a range.")
               .req(),
       }});
  s.push_back(
      {"sweep_parameters", "Scene keys by dotted path (read against the scene schema).", {}});
  s.push_back({"range",
               "Values from `from` to `to` in `steps` steps, both ends included.",
               {
                   text("from", "First value, with a unit where the key has one.").req(),
                   text("to", "Last value.").req(),
                   integer("steps", "Number of values.").req().atLeast(2).atMost(kMaxRangeSteps),
                   choice("scale", {"linear", "log"}, "Even steps (linear) or even ratios (log).")
                       .def("linear"),
               }});
  s.push_back(
      {"stages",
       "The chain mesh -> solve -> post: where it stops, and each stage's options.",
       {
           choice("stop_after", {"mesh", "solve", "post"}, "The last stage to run.").def("post"),
           section("solve", "solve_stage", "Options of `fdem solve`."),
           section("post", "post", "The scene's post keys for every case (as overrides)."),
       }});
  s.push_back(
      {"solve_stage",
       "Options of the solve stage.",
       {
           integer("threads", "OpenMP threads per solve (0: the cores divided among --jobs).")
               .def("0")
               .atLeast(0)
               .atMost(kMaxThreads),
       }});
  // The post options are the scene's own post keys: one table, so they cannot drift.
  s.push_back(sceneSchema().section("post"));
  return s;
}

bool present(const YAML::Node& n) {
  return n.IsDefined() && !n.IsNull();
}

// A key of a mapping, or an undefined node (yaml-cpp throws on a key of a missing node).
YAML::Node childNode(const YAML::Node& parent, const char* key) {
  if (parent.IsDefined() && parent.IsMap() && parent[key]) return parent[key];
  return YAML::Node(YAML::NodeType::Undefined);
}

InputLocation locationOf(const std::string& file, const std::string& key_path,
                         const YAML::Node& n) {
  InputLocation loc{file, key_path, 0, 0};
  if (n.IsDefined() && n.Mark().line >= 0) {
    loc.line = n.Mark().line + 1;
    loc.column = n.Mark().column + 1;
  }
  return loc;
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

std::string didYouMean(const std::string& word, const std::vector<std::string>& names) {
  if (const auto near = nearestName(word, names)) return "did you mean '" + *near + "'?";
  return {};
}

// ---------------------------------------------------------------------------------------------
// Scene paths.

struct Token {
  std::string key;
  std::optional<std::string> selector;  // the text between [ and ]
};

std::vector<Token> tokenize(const std::string& text, const InputLocation& where) {
  const auto bad = [&](const std::string& why) {
    throw InputError(where, text,
                     "a dotted scene key path such as 'materials.interlayer.E' or "
                     "'geometry.plies[0].thickness'",
                     why);
  };
  if (text.empty()) bad("the path is empty");
  std::vector<Token> tokens;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t dot = text.find('.', start);
    const std::string part =
        text.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) bad("an empty key between dots");
    Token t;
    const std::size_t open = part.find('[');
    if (open == std::string::npos) {
      if (part.find(']') != std::string::npos) bad("a ']' without '['");
      t.key = part;
    } else {
      if (part.back() != ']' || part.find('[', open + 1) != std::string::npos ||
          part.find(']') != part.size() - 1 || open == 0 || open + 2 > part.size() - 1)
        bad("a list element is written key[index] or key[name]");
      t.key = part.substr(0, open);
      t.selector = part.substr(open + 1, part.size() - open - 2);
    }
    tokens.push_back(std::move(t));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return tokens;
}

std::vector<std::string> keyNames(const SectionSpec& s) {
  std::vector<std::string> names;
  for (const ParamSpec& p : s.params) names.push_back(p.name);
  return names;
}

std::vector<std::string> mapNames(const YAML::Node& n) {
  std::vector<std::string> names;
  if (n.IsMap())
    for (auto it = n.begin(); it != n.end(); ++it)
      if (it->first.IsScalar()) names.push_back(it->first.Scalar());
  return names;
}

// Resolves a path against the scene schema and the base scene's tree: section keys must be in
// the table, map entries (materials.<name>) and list elements must exist in the scene.
ScenePath resolvePath(const std::string& text, const YAML::Node& scene,
                      const InputLocation& where) {
  const Schema& schema = sceneSchema();
  const std::vector<Token> tokens = tokenize(text, where);
  ScenePath path;
  const SectionSpec* section = &schema.root();
  // Walked with reset(): assigning a yaml-cpp node would overwrite the node it refers to.
  YAML::Node node;
  node.reset(scene);
  const auto fail = [&](const std::string& expected, const std::string& hint = {}) {
    throw InputError(where, text, expected, hint);
  };
  const auto childOf = [](const YAML::Node& parent, const std::string& key) {
    if (parent.IsDefined() && parent.IsMap() && parent[key]) return YAML::Node(parent[key]);
    return YAML::Node(YAML::NodeType::Undefined);
  };
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    const Token& t = tokens[i];
    if (section == nullptr) {
      fail(fmt::format("a path that ends at '{}' (a {} has no keys below it)", path.text,
                       kindName(path.leaf->kind)));
    }
    const ParamSpec* p = section->find(t.key);
    if (p == nullptr) {
      const std::string owner = path.text.empty() ? "the top level" : "'" + path.text + "'";
      fail(fmt::format("a key of the scene schema; {} has: {}", owner, joined(keyNames(*section))),
           didYouMean(t.key, keyNames(*section)));
    }
    path.segments.push_back({ScenePath::Kind::Key, t.key, 0});
    path.text += (path.text.empty() ? "" : ".") + t.key;
    path.leaf = p;
    YAML::Node child = childOf(node, t.key);
    const bool last = i + 1 == tokens.size();
    if (t.selector && p->kind != ParamKind::List)
      fail(fmt::format("no [{}] after '{}': it is a {}, not a list", *t.selector, path.text,
                       p->kind == ParamKind::Section ? "section" : kindName(p->kind)));
    switch (p->kind) {
      case ParamKind::Section:
        section = &schema.section(p->element_section);
        node.reset(child);
        break;
      case ParamKind::Map: {
        if (last) {
          section = nullptr;
          break;
        }
        const std::string& entry = tokens[++i].key;
        if (tokens[i].selector) fail("a name after '" + path.text + "', without [ ]");
        const std::vector<std::string> names = mapNames(child);
        if (std::find(names.begin(), names.end(), entry) == names.end())
          fail(fmt::format("a name in '{}' of the scene ({})", path.text,
                           names.empty() ? "it has none" : "one of: " + joined(names)),
               didYouMean(entry, names));
        path.segments.push_back({ScenePath::Kind::Entry, entry, 0});
        path.text += "." + entry;
        path.leaf = nullptr;
        section = &schema.section(p->element_section);
        node.reset(childOf(child, entry));
        break;
      }
      case ParamKind::List: {
        if (!t.selector) {
          if (!last)
            fail(fmt::format("an element of the list '{}': {}[0] or {}[<name>]", path.text, t.key,
                             t.key));
          section = nullptr;
          break;
        }
        const std::size_t size = child.IsDefined() && child.IsSequence() ? child.size() : 0;
        std::optional<std::size_t> index;
        const std::string& sel = *t.selector;
        if (std::all_of(sel.begin(), sel.end(), [](char c) { return c >= '0' && c <= '9'; })) {
          // Digits compared with the list's size as they are read, so that no index (however
          // many digits) can overflow.
          std::size_t value = 0;
          for (const char c : sel) {
            value = value * 10 + static_cast<std::size_t>(c - '0');
            if (value >= size) break;
          }
          if (value < size) index = value;
          if (!index)
            fail(fmt::format("an index below {} (the scene's '{}' has {} element{})", size,
                             path.text, size, size == 1 ? "" : "s"));
        } else {
          std::vector<std::string> names;
          for (std::size_t k = 0; k < size; ++k) {
            const YAML::Node element = child[k];
            if (element.IsMap() && element["name"] && element["name"].IsScalar()) {
              names.push_back(element["name"].Scalar());
              if (names.back() == sel) index = k;
            }
          }
          if (!index)
            fail(fmt::format(
                     "the index or name of an element of '{}' ({})", path.text,
                     names.empty() ? "its elements have no names" : "names: " + joined(names)),
                 didYouMean(sel, names));
        }
        path.segments.push_back({ScenePath::Kind::Index, {}, *index});
        path.text += fmt::format("[{}]", *index);
        path.leaf = nullptr;
        section = &schema.section(p->element_section);
        node.reset(child[*index]);
        break;
      }
      default:
        section = nullptr;
        break;
    }
  }
  return path;
}

// Whether `inner` is `outer` or lies below it.
bool within(const std::string& inner, const std::string& outer) {
  if (inner.size() < outer.size() || inner.compare(0, outer.size(), outer) != 0) return false;
  return inner.size() == outer.size() || inner[outer.size()] == '.' || inner[outer.size()] == '[';
}

// Sets a value at a path of a tree, creating absent sections. yaml-cpp nodes are references:
// walking uses reset() (assignment would overwrite the node walked from), and every value is
// cloned so that no two cases share a subtree.
void assign(YAML::Node root, const Assignment& a) {
  YAML::Node node;
  node.reset(root);
  const auto& segments = a.path.segments;
  for (std::size_t i = 0; i + 1 < segments.size(); ++i) {
    const ScenePath::Segment& s = segments[i];
    if (s.kind == ScenePath::Kind::Index) {
      YAML::Node next = node[s.index];
      node.reset(next);
      continue;
    }
    // A list element's list exists (resolvePath checked); an absent section is created.
    const bool list_follows = segments[i + 1].kind == ScenePath::Kind::Index;
    if (!list_follows && !present(node[s.name])) node[s.name] = YAML::Node(YAML::NodeType::Map);
    YAML::Node next = node[s.name];
    if (list_follows ? !next.IsSequence() : !next.IsMap()) {
      throw InputError(
          a.where, a.text,
          fmt::format("a path through {}: the scene's '{}' is '{}'",
                      list_follows ? "a list" : "mappings", s.name, yamlFlowText(next)));
    }
    node.reset(next);
  }
  const ScenePath::Segment& last = segments.back();
  if (last.kind == ScenePath::Kind::Index) {
    node[last.index] = YAML::Clone(a.value);
  } else {
    node[last.name] = YAML::Clone(a.value);
  }
}

// ---------------------------------------------------------------------------------------------
// Sweep values.

bool isNumericKey(const ParamSpec* leaf) {
  return leaf != nullptr && (leaf->kind == ParamKind::Quantity || leaf->kind == ParamKind::Number ||
                             leaf->kind == ParamKind::Integer);
}

Dimension dimensionOf(const ParamSpec& leaf) {
  return leaf.kind == ParamKind::Quantity ? leaf.dimension : dim::kNone;
}

// The SI value of a scalar given to a numeric key, or nothing when it does not parse (the scene
// validation then says why).
std::optional<double> siValueOf(const YAML::Node& value, const ParamSpec* leaf) {
  if (!isNumericKey(leaf) || !value.IsScalar()) return std::nullopt;
  try {
    return parseQuantityAs(value.Scalar(), dimensionOf(*leaf));
  } catch (const UnitError&) {
    return std::nullopt;
  }
}

double parseRangeEnd(const SectionReader& range, const char* key, const ParamSpec& leaf) {
  const std::string raw = range.text(key);
  const Dimension d = dimensionOf(leaf);
  try {
    return parseQuantityAs(raw, d);
  } catch (const UnitError& e) {
    range.fail(key, d.isDimensionless() ? "a plain number" : "a " + describeDimension(d), e.what());
  }
}

// A generated value as the text the scene gets: with the unit of the key, rounded to 6
// significant digits so that the name, the scene and the manifest say the same value.
std::string rangeValueText(double v, const ParamSpec& leaf) {
  if (leaf.kind == ParamKind::Integer) return fmt::format("{}", static_cast<long>(std::lround(v)));
  if (leaf.kind == ParamKind::Number) return fmt::format("{:.6g}", v);
  const std::string pretty = formatQuantity(v, leaf.dimension);
  try {
    const double back = parseQuantityAs(pretty, leaf.dimension);
    if (std::fabs(back - v) <= 1e-5 * std::fabs(v)) return pretty;
  } catch (const UnitError&) {
  }
  // A unit that formatQuantity spells but the parser does not read: SI, angles in rad.
  return leaf.dimension == dim::kAngle ? fmt::format("{:.6g} rad", v) : fmt::format("{:.6g}", v);
}

std::vector<Assignment> rangeValues(const SectionReader& range, const SweepParameter& param,
                                    const std::string& prefix) {
  const ParamSpec* leaf = param.path.leaf;
  if (!isNumericKey(leaf)) {
    range.failHere("{from, to, steps}",
                   fmt::format("a list of values: a range needs a numeric key, and '{}' is a {}",
                               param.path.text, leaf ? kindName(leaf->kind) : "list element"));
  }
  const double from = parseRangeEnd(range, "from", *leaf);
  const double to = parseRangeEnd(range, "to", *leaf);
  const int steps = range.integer32("steps");
  const bool log_scale = range.choice("scale") == "log";
  if (from == to) range.fail("to", "a value different from 'from'");
  if (log_scale && (from <= 0.0 || to <= 0.0))
    range.fail(from <= 0.0 ? "from" : "to", "a value > 0 for scale: log");
  std::vector<Assignment> values;
  for (int k = 0; k < steps; ++k) {
    const double f = static_cast<double>(k) / static_cast<double>(steps - 1);
    double v = log_scale ? from * std::pow(to / from, f) : from + (to - from) * f;
    if (k == steps - 1) v = to;  // no round-off at the far end
    if (leaf->kind == ParamKind::Integer &&
        std::fabs(v - std::round(v)) > 1e-9 * std::max(1.0, std::fabs(v)))
      range.fail("steps", fmt::format("steps that give whole numbers for the integer key '{}' "
                                      "(value {} is {:g})",
                                      param.path.text, k + 1, v));
    Assignment a;
    a.path = param.path;
    a.text = rangeValueText(v, *leaf);
    a.value = YAML::Node(a.text);
    a.numeric_value = parseQuantityAs(a.text, dimensionOf(*leaf));
    a.where = range.locate("from");
    a.where.key_path = prefix + "sweep.parameters." + param.path.text;
    values.push_back(std::move(a));
  }
  return values;
}

// ---------------------------------------------------------------------------------------------
// Case names.

// Keeps what is safe in a directory name and in a shell word without quotes.
std::string safeName(std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (std::isalnum(c) || c == '.' || c == '_' || c == '=' || c == ',' || c == '+' || c == '-') {
      out += static_cast<char>(c);
    } else if (c == '/') {
      out += "_per_";
    } else if (c == ' ' || c == '\t') {
      // "1 MPa" reads as well as "1MPa"
    } else if ((c == 0xC2 && i + 1 < text.size() &&
                static_cast<unsigned char>(text[i + 1]) == 0xB5) ||
               (c == 0xCE && i + 1 < text.size() &&
                static_cast<unsigned char>(text[i + 1]) == 0xBC)) {
      out += 'u';  // µ, μ
      ++i;
    } else if (c == '[') {
      out += '.';
    } else if (c == ']') {
    } else {
      out += '_';
    }
  }
  return out;
}

// "materials.interlayer.E" -> "interlayer.E": the last two components of a path (a list index
// stays with its key), enough to tell the parameters of a study apart.
std::string shortLabel(const ScenePath& path) {
  std::vector<std::string> components;
  for (const ScenePath::Segment& s : path.segments) {
    if (s.kind == ScenePath::Kind::Index) {
      components.back() += fmt::format("[{}]", s.index);
    } else {
      components.push_back(s.name);
    }
  }
  const std::size_t first = components.size() > 2 ? components.size() - 2 : 0;
  std::string label;
  for (std::size_t i = first; i < components.size(); ++i)
    label += (label.empty() ? "" : ".") + components[i];
  return safeName(label);
}

std::string valueLabel(const Assignment& a, std::size_t index) {
  if (a.value.IsScalar() && !a.text.empty()) {
    const std::string s = safeName(a.text);
    if (!s.empty()) return s;
  }
  return fmt::format("v{}", index + 1);  // a mapping or list given as a value
}

std::string limitLength(const std::string& name) {
  if (name.size() <= kMaxCaseNameLength) return name;
  return name.substr(0, kMaxCaseNameLength - 13) + "~" + sha256Hex(name).substr(0, 12);
}

// ---------------------------------------------------------------------------------------------
// The file.

std::vector<Assignment> readOverrides(const YAML::Node& overrides, const YAML::Node& scene,
                                      const std::string& file, const std::string& prefix) {
  std::vector<Assignment> out;
  if (!present(overrides)) return out;
  if (!overrides.IsMap())
    throw InputError(locationOf(file, prefix + "overrides", overrides), yamlFlowText(overrides),
                     "a mapping of scene key paths to values ('materials.interlayer.E: 300 MPa')");
  for (auto it = overrides.begin(); it != overrides.end(); ++it) {
    const YAML::Node key = it->first;
    if (!key.IsScalar())
      throw InputError(locationOf(file, prefix + "overrides", key), yamlFlowText(key),
                       "a scene key path");
    const std::string key_path = prefix + "overrides." + key.Scalar();
    Assignment a;
    a.where = locationOf(file, key_path, present(it->second) ? it->second : key);
    a.path = resolvePath(key.Scalar(), scene, locationOf(file, key_path, key));
    if (!present(it->second))
      throw InputError(a.where, {}, "a value for the scene key '" + a.path.text + "'");
    a.value = it->second;
    a.text = yamlFlowText(it->second);
    a.numeric_value = siValueOf(it->second, a.path.leaf);
    out.push_back(std::move(a));
  }
  return out;
}

void requireDisjoint(const std::vector<const Assignment*>& all) {
  for (std::size_t i = 0; i < all.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      const std::string& a = all[i]->path.text;
      const std::string& b = all[j]->path.text;
      if (within(a, b) || within(b, a)) {
        throw InputError(all[i]->where, a,
                         fmt::format("a scene key set once (it {} '{}', set at line {})",
                                     a == b ? "is" : (within(a, b) ? "lies within" : "contains"), b,
                                     all[j]->where.line));
      }
    }
  }
}

std::vector<SweepParameter> readSweep(const SectionReader& sweep, const YAML::Node& raw_sweep,
                                      const YAML::Node& scene, const std::string& file,
                                      const Schema& schema, const std::string& prefix) {
  std::vector<SweepParameter> params;
  const YAML::Node parameters = childNode(raw_sweep, "parameters");
  if (!parameters.IsMap() || parameters.size() == 0)
    sweep.fail("parameters",
               "a mapping of at least one scene key path to a list of values or "
               "a range {from, to, steps}");
  for (auto it = parameters.begin(); it != parameters.end(); ++it) {
    const YAML::Node key = it->first;
    const YAML::Node values = it->second;
    if (!key.IsScalar())
      throw InputError(locationOf(file, prefix + "sweep.parameters", key), yamlFlowText(key),
                       "a scene key path");
    const std::string key_path = prefix + "sweep.parameters." + key.Scalar();
    SweepParameter p;
    p.where = locationOf(file, key_path, key);
    p.path = resolvePath(key.Scalar(), scene, p.where);
    if (values.IsSequence()) {
      if (values.size() == 0)
        throw InputError(locationOf(file, key_path, values), "[]", "a list of at least one value");
      for (std::size_t i = 0; i < values.size(); ++i) {
        const YAML::Node v = values[i];
        Assignment a;
        a.path = p.path;
        a.where = locationOf(file, fmt::format("{}[{}]", key_path, i), v);
        if (!present(v)) throw InputError(a.where, {}, "a value (not empty)");
        a.value = v;
        a.text = yamlFlowText(v);
        a.numeric_value = siValueOf(v, p.path.leaf);
        p.values.push_back(std::move(a));
      }
    } else if (values.IsMap()) {
      const SectionReader range(values, schema, schema.section("range"), key_path,
                                std::make_shared<const std::string>(file));
      p.values = rangeValues(range, p, prefix);
    } else {
      throw InputError(locationOf(file, key_path, present(values) ? values : key),
                       yamlFlowText(values),
                       "a list of values [a, b, ...] or a range {from, to, steps[, scale: log]}");
    }
    params.push_back(std::move(p));
  }
  // Short labels, unless two parameters would share one: then their full paths.
  std::map<std::string, int> uses;
  for (SweepParameter& p : params) ++uses[p.label = shortLabel(p.path)];
  for (SweepParameter& p : params)
    if (uses[p.label] > 1) p.label = safeName(p.path.text);
  return params;
}

std::vector<Case> expandCases(const std::vector<SweepParameter>& sweep, Combine combine,
                              const std::optional<SectionReader>& reader) {
  if (sweep.empty() || !reader) return {Case{"base", {}}};
  const SectionReader& sweep_reader = *reader;
  std::vector<std::vector<std::size_t>> picks;  // per case, the value index of each parameter
  if (combine == Combine::Zip) {
    const std::size_t n = sweep.front().values.size();
    for (const SweepParameter& p : sweep) {
      if (p.values.size() != n) {
        std::string lengths;
        for (const SweepParameter& q : sweep)
          lengths +=
              fmt::format("{}{} has {}", lengths.empty() ? "" : ", ", q.path.text, q.values.size());
        sweep_reader.fail("combine", "lists of equal length for combine: zip (" + lengths + ")");
      }
    }
    for (std::size_t i = 0; i < n; ++i) picks.emplace_back(sweep.size(), i);
  } else {
    std::size_t total = 1;
    for (const SweepParameter& p : sweep) {
      total *= p.values.size();
      if (total > kMaxCases)
        sweep_reader.fail("parameters",
                          fmt::format("at most {} cases (this product has more)", kMaxCases));
    }
    std::vector<std::size_t> pick(sweep.size(), 0);
    for (std::size_t c = 0; c < total; ++c) {
      picks.push_back(pick);
      for (std::size_t k = sweep.size(); k-- > 0;) {  // the first parameter varies slowest
        if (++pick[k] < sweep[k].values.size()) break;
        pick[k] = 0;
      }
    }
  }
  std::vector<Case> cases;
  std::set<std::string> taken;
  for (const std::vector<std::size_t>& pick : picks) {
    Case c;
    for (std::size_t k = 0; k < sweep.size(); ++k) {
      const Assignment& a = sweep[k].values[pick[k]];
      c.name += (c.name.empty() ? "" : ",") + sweep[k].label + "=" + valueLabel(a, pick[k]);
      c.assignments.push_back(a);
    }
    c.name = limitLength(c.name);
    // Two values may read alike ("1 MPa" and "1MPa"): number the later ones.
    const std::string stem = c.name;
    for (int n = 2; !taken.insert(c.name).second; ++n) c.name = fmt::format("{}_{}", stem, n);
    cases.push_back(std::move(c));
  }
  return cases;
}

YAML::Node loadBaseScene(const Workflow& w) {
  YAML::Node root;
  try {
    root = YAML::Load(w.base_scene_text);
  } catch (const YAML::Exception& e) {
    throw InputError(w.scene_file.empty() ? w.file : w.scene_file, "malformed YAML: " + e.msg);
  }
  if (w.scene_file.empty())
    return w.study_index ? YAML::Node(root["studies"][*w.study_index]["scene"])
                         : YAML::Node(root["scene"]);
  return root;
}

// The base scene with the overrides applied, as the sweep paths are resolved against it.
YAML::Node sceneWithOverrides(const Workflow& w) {
  YAML::Node tree = loadBaseScene(w);
  for (const Assignment& a : w.overrides) assign(tree, a);
  return tree;
}

}  // namespace

const Schema& workflowSchema() {
  static const Schema schema("workflow", workflowSections());
  return schema;
}

bool isWorkflowFile(const std::string& path) {
  const InputDocument doc = InputDocument::load(path);
  return doc.root()["scene"].IsDefined() || doc.root()["studies"].IsDefined();
}

Workflow loadWorkflow(const std::string& path) {
  // Read once, with the size and file-type limits of every input file; parseWorkflow checks the
  // text as InputDocument::load would.
  return parseWorkflow(readInputFile(path, kMaxInputFileBytes), path);
}

namespace {

// The body of a workflow (scene, overrides, sweep, stages): the whole file, or one study of a
// file of studies (study_index), whose key paths then start with `studies[i].`.
Workflow parseBody(const SectionReader& body, const YAML::Node& raw, const std::string& yaml_text,
                   const std::string& path, std::optional<std::size_t> study_index) {
  const Schema& schema = workflowSchema();
  const std::string prefix = study_index ? fmt::format("studies[{}].", *study_index) : "";
  Workflow w;
  w.file = path;
  w.study_index = study_index;
  w.name = body.optionalText("name").value_or(fs::path(path).stem().string());
  w.description = body.optionalText("description").value_or("");

  // The scene: a path relative to this file, or a mapping.
  const YAML::Node scene_node = childNode(raw, "scene");
  if (scene_node.IsScalar()) {
    const fs::path given = scene_node.Scalar();
    const fs::path resolved = given.is_absolute() ? given : fs::path(path).parent_path() / given;
    w.scene_file = resolved.lexically_normal().string();
    std::error_code ec;
    if (!fs::is_regular_file(w.scene_file, ec))
      body.fail("scene", "a scene file (looked for " + w.scene_file + ") or an inline mapping");
    w.base_scene_text = readInputFile(w.scene_file, kMaxInputFileBytes);
    // Malformed YAML, no mapping, text that is not UTF-8: named here, in the scene file.
    InputDocument::fromString(w.base_scene_text, w.scene_file);
  } else if (scene_node.IsMap()) {
    w.base_scene_text = yaml_text;
  } else {
    body.fail("scene", study_index ? "a scene file path or an inline scene mapping"
                                   : "a scene file path or an inline scene mapping (or a "
                                     "`studies` list instead)");
  }
  YAML::Node base = loadBaseScene(w);

  w.overrides = readOverrides(childNode(raw, "overrides"), base, path, prefix);

  const SectionReader stages = body.section("stages");
  w.stop_after = *stageFromName(stages.choice("stop_after"));
  w.solve_threads = stages.section("solve").integer32("threads");
  // The post options are the scene's post keys, checked by the scene's table here and applied
  // after the overrides.
  const SectionReader post = stages.section("post");
  const YAML::Node raw_post = childNode(childNode(raw, "stages"), "post");
  if (raw_post.IsMap()) {
    for (auto it = raw_post.begin(); it != raw_post.end(); ++it) {
      const std::string key = it->first.Scalar();
      const ParamSpec& spec = *schema.section("post").find(key);
      if (spec.kind == ParamKind::Quantity) post.quantity(key);
      if (spec.kind == ParamKind::Integer) post.integer(key);
      if (spec.kind == ParamKind::Boolean) post.boolean(key);
      Assignment a;
      a.path = resolvePath("post." + key, base, post.locate(key));
      a.where = post.locate(key);
      a.value = it->second;
      a.text = yamlFlowText(it->second);
      a.numeric_value = siValueOf(it->second, a.path.leaf);
      w.overrides.push_back(std::move(a));
    }
  }

  const YAML::Node with_overrides = sceneWithOverrides(w);
  std::optional<SectionReader> sweep;
  if (body.has("sweep")) {
    sweep.emplace(body.section("sweep"));
    w.combine = sweep->choice("combine") == "zip" ? Combine::Zip : Combine::Product;
    w.sweep = readSweep(*sweep, childNode(raw, "sweep"), with_overrides, path, schema, prefix);
  }
  std::vector<const Assignment*> all;
  for (const Assignment& a : w.overrides) all.push_back(&a);
  for (const SweepParameter& p : w.sweep) all.push_back(&p.values.front());
  requireDisjoint(all);
  w.cases = expandCases(w.sweep, w.combine, sweep);
  for (const Case& c : w.cases) validateCase(w, c);
  return w;
}

bool safeStudyName(const std::string& name) {
  if (name.empty() || name == "." || name == "..") return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
  });
}

std::vector<std::string> figureNames(const std::vector<std::string>& plies) {
  std::vector<std::string> names;
  for (const auto& f : postprocess::verificationFigures(plies)) names.push_back(f.key);
  return names;
}

// A study's `errors`: each figure known (for the study's plies), each reference complete and
// consistent with the study's sweep and scene.
void readErrors(const SectionReader& study_reader, Study& study) {
  const Scene scene = validateCase(study.workflow, study.workflow.cases.front());
  std::vector<std::string> plies;
  for (const Ply& p : scene.geometry.plies) plies.push_back(p.name);
  for (const auto& [figure_name, e] : study_reader.map("errors")) {
    const auto figure = postprocess::findVerificationFigure(figure_name, plies);
    if (!figure) {
      const std::vector<std::string> names = figureNames(plies);
      e.failHere(figure_name, "a figure of the report: " + joined(names),
                 didYouMean(figure_name, names));
    }
    postprocess::ErrorSpec spec;
    spec.figure = figure_name;
    const std::string against = e.choice("against");
    if (against == "finest") {
      spec.against = postprocess::ErrorReference::Finest;
      if (e.has("value"))
        e.fail("value", "no value with against: finest (the reference is a case)");
      std::vector<std::string> swept;
      for (const SweepParameter& p : study.workflow.sweep) swept.push_back(p.path.text);
      if (swept.empty())
        e.fail("against", "a study with a sweep for against: finest (this one has one case)");
      const std::optional<std::string> given = e.optionalText("resolution");
      if (!given && swept.size() > 1)
        e.fail("resolution", "the swept parameter that orders the cases, one of: " + joined(swept));
      const SweepParameter* param = nullptr;
      for (const SweepParameter& p : study.workflow.sweep)
        if (!given || *given == p.path.text || *given == p.label) param = &p;
      if (!param)
        e.fail("resolution", "a swept parameter of this study: " + joined(swept),
               didYouMean(*given, swept));
      for (const Assignment& a : param->values)
        if (!a.numeric_value)
          e.fail("resolution", fmt::format("a parameter with numeric values ('{}' has '{}')",
                                           param->path.text, a.text));
      spec.resolution = param->path.text;
      spec.finest_is_largest = e.choice("finest") == "largest";
    } else if (against == "value") {
      spec.against = postprocess::ErrorReference::Value;
      if (e.has("resolution")) e.fail("resolution", "no resolution with against: value");
      if (!e.has("value")) e.fail("value", "the reference value, with the figure's unit");
      spec.value_text = e.text("value");
      try {
        spec.value = parseQuantityAs(spec.value_text, figure->dimension);
      } catch (const UnitError& u) {
        e.fail("value",
               figure->dimension.isDimensionless() ? "a plain number"
                                                   : "a " + describeDimension(figure->dimension),
               u.what());
      }
    } else {
      spec.against = postprocess::ErrorReference::HertzLineContact;
      if (e.has("value") || e.has("resolution"))
        e.fail(e.has("value") ? "value" : "resolution",
               "nothing else with against: hertz_line_contact (E* and R come from the scene)");
      if (figure_name != "contact_half_width")
        e.fail("against",
               "against: hertz_line_contact only for the figure contact_half_width "
               "(2D line contact has a closed form for the half-width only)");
      if (scene.geometry.dimension != SpatialDimension::Two ||
          scene.geometry.formulation != Formulation::PlaneStrain ||
          scene.impactor.shape != ImpactorShape::Cylinder || !scene.impactor.present)
        e.fail("against",
               "a 2D plane-strain scene with a cylinder impactor for against: hertz_line_contact");
      const Material& glass = scene.material(scene.geometry.plies.front().material);
      const Material& striker = scene.material(scene.impactor.material);
      // E and nu from the Lame constants: the same for every model (viscoelastic: instantaneous).
      const auto youngs = [](const Material& m) {
        return m.mu() * (3 * m.lambda() + 2 * m.mu()) / (m.lambda() + m.mu());
      };
      const auto poisson = [](const Material& m) {
        return m.lambda() / (2 * (m.lambda() + m.mu()));
      };
      const bool rigid = scene.impactor.rigid || striker.model == MaterialModel::Rigid;
      study.contact_modulus = postprocess::planeStrainContactModulus(
          youngs(glass), poisson(glass),
          rigid ? std::numeric_limits<double>::infinity() : youngs(striker),
          rigid ? 0.0 : poisson(striker));
      study.impactor_radius = scene.impactor.radius;
      study.force_factor = scene.geometry.symmetry == Symmetry::Half ? 2.0 : 1.0;
    }
    study.errors.push_back(std::move(spec));
  }
}

}  // namespace

Workflow parseWorkflow(const std::string& yaml_text, const std::string& path) {
  const InputDocument doc = InputDocument::fromString(yaml_text, path);
  const SectionReader root(doc, workflowSchema());
  if (root.has("studies"))
    root.fail("studies",
              "a single workflow here (a file of studies is read as one: fdem run and "
              "fdem check do)");
  return parseBody(root, doc.root(), yaml_text, path, std::nullopt);
}

bool isStudiesFile(const std::string& path) {
  const InputDocument doc = InputDocument::load(path);
  return doc.root()["studies"].IsDefined();
}

StudiesFile loadStudies(const std::string& path) {
  return parseStudies(readInputFile(path, kMaxInputFileBytes), path);
}

StudiesFile parseStudies(const std::string& yaml_text, const std::string& path) {
  const InputDocument doc = InputDocument::fromString(yaml_text, path);
  const SectionReader root(doc, workflowSchema());
  const YAML::Node& raw = doc.root();
  for (const char* key : {"scene", "overrides", "sweep", "stages"})
    if (root.has(key))
      root.fail(key, fmt::format("no `{}` beside `studies`: each study has its own", key));
  const YAML::Node list = raw["studies"];
  if (!list.IsDefined() || !list.IsSequence() || list.size() == 0)
    root.fail("studies", "a list of at least one study {name, scene, ...}");
  StudiesFile f;
  f.file = path;
  f.name = root.optionalText("name").value_or(fs::path(path).stem().string());
  f.description = root.optionalText("description").value_or("");
  const std::vector<SectionReader> readers = root.list("studies");
  std::map<std::string, int> seen;  // name -> line
  for (std::size_t i = 0; i < readers.size(); ++i) {
    const SectionReader& r = readers[i];
    Study study;
    study.name = r.text("name");
    if (!safeStudyName(study.name))
      r.fail("name", "a directory name: letters, digits, '.', '_', '-'");
    if (const auto it = seen.find(study.name); it != seen.end())
      r.fail("name", fmt::format("a name used once (study {} has it)", it->second));
    seen.emplace(study.name, static_cast<int>(i));
    study.workflow = parseBody(r, list[i], yaml_text, path, i);
    study.workflow.name = study.name;
    readErrors(r, study);
    f.studies.push_back(std::move(study));
  }
  return f;
}

YAML::Node caseSceneTree(const Workflow& workflow, const Case& c) {
  YAML::Node tree = sceneWithOverrides(workflow);
  for (const Assignment& a : c.assignments) assign(tree, a);
  return tree;
}

Scene validateCase(const Workflow& workflow, const Case& c) {
  const std::string scene_path = workflow.scene_file.empty() ? workflow.file : workflow.scene_file;
  const std::string of = workflow.study_index
                             ? fmt::format("study '{}' of {}", workflow.name, workflow.file)
                             : workflow.file;
  const std::string which = workflow.cases.size() > 1 || !c.assignments.empty()
                                ? fmt::format("case '{}' of {}", c.name, of)
                                : of;
  try {
    const Scene scene = parseScene(InputDocument::fromNode(caseSceneTree(workflow, c), scene_path));
    preprocess::validateForMeshing(scene);
    return scene;
  } catch (const InputError& e) {
    // A value the workflow set is reported where the workflow sets it.
    const Assignment* source = nullptr;
    const auto consider = [&](const Assignment& a) {
      if (!e.where().key_path.empty() && within(e.where().key_path, a.path.text) &&
          (!source || a.path.text.size() > source->path.text.size()))
        source = &a;
    };
    for (const Assignment& a : workflow.overrides) consider(a);
    for (const Assignment& a : c.assignments) consider(a);
    std::string hint = e.hint();
    hint += (hint.empty() ? "" : "\n  ") + std::string("in ") + which;
    if (source) {
      InputLocation at = source->where;
      at.key_path = e.where().key_path;
      throw InputError(at, e.value(), e.expected(),
                       hint + fmt::format(", which sets {}", source->path.text));
    }
    throw InputError(e.where(), e.value(), e.expected(), hint);
  }
}

std::string caseSceneYaml(const YAML::Node& scene) {
  YAML::Emitter out;
  out << scene;
  return std::string(out.c_str()) + "\n";
}

}  // namespace fdem::workflows
