// Declarative tables of input keys (one per YAML section: unit, default or required, meaning) and
// a reader that validates a YAML mapping against its table. The same tables drive the errors of
// `fdem check` and the generated key reference in docs/input.md, so the two cannot drift.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fdem/common/error.hpp"
#include "fdem/common/units.hpp"

namespace fdem {

enum class ParamKind {
  Quantity,      // number or "value unit" of a given dimension, stored SI
  QuantityList,  // list of quantities of one dimension
  Number,        // plain real number (ratios, factors)
  Integer,
  Boolean,
  String,
  StringList,
  Choice,   // one of a fixed set of names
  Section,  // nested mapping described by another SectionSpec
  List,     // list of mappings, each described by another SectionSpec
  Map,      // mapping of user-chosen names to mappings described by another SectionSpec
};

// The kind's name in messages and the key reference: "quantity", "list of strings", "section".
std::string_view kindName(ParamKind k);
// A YAML node as one line: a scalar as written, a collection in flow style; empty when absent.
std::string yamlFlowText(const YAML::Node& n);

struct ParamSpec {
  std::string name;
  ParamKind kind = ParamKind::Quantity;
  std::string meaning;
  bool required = false;
  std::string default_text;  // parsed like user input; empty and not required: absent means "off"
  Dimension dimension{};
  std::vector<std::string> choices;  // Choice
  std::string element_section;       // Section, List, Map: id of the nested SectionSpec
  double lower = -std::numeric_limits<double>::infinity();
  bool lower_inclusive = true;
  double upper = std::numeric_limits<double>::infinity();
  bool upper_inclusive = true;

  // Fluent builders keep the tables readable: quantity("thickness", dim::kLength,
  // "...").req().positive()
  ParamSpec& req() {
    required = true;
    return *this;
  }
  ParamSpec& def(std::string text) {
    default_text = std::move(text);
    return *this;
  }
  ParamSpec& positive() {
    lower = 0.0;
    lower_inclusive = false;
    return *this;
  }
  ParamSpec& nonNegative() {
    lower = 0.0;
    lower_inclusive = true;
    return *this;
  }
  ParamSpec& atLeast(double v) {
    lower = v;
    lower_inclusive = true;
    return *this;
  }
  ParamSpec& below(double v) {
    upper = v;
    upper_inclusive = false;
    return *this;
  }
  ParamSpec& atMost(double v) {
    upper = v;
    upper_inclusive = true;
    return *this;
  }
};

ParamSpec quantity(std::string name, Dimension d, std::string meaning);
ParamSpec quantityList(std::string name, Dimension d, std::string meaning);
ParamSpec number(std::string name, std::string meaning);
ParamSpec integer(std::string name, std::string meaning);
ParamSpec boolean(std::string name, std::string meaning);
ParamSpec text(std::string name, std::string meaning);
ParamSpec textList(std::string name, std::string meaning);
ParamSpec choice(std::string name, std::vector<std::string> choices, std::string meaning);
ParamSpec section(std::string name, std::string section_id, std::string meaning);
ParamSpec list(std::string name, std::string section_id, std::string meaning);
ParamSpec map(std::string name, std::string section_id, std::string meaning);

struct SectionSpec {
  std::string id;       // unique within a schema, e.g. "geometry", "ply"
  std::string meaning;  // one line for the docs
  std::vector<ParamSpec> params;

  const ParamSpec* find(std::string_view name) const;
};

// All the sections of one input format, starting from a root section.
class Schema {
 public:
  Schema(std::string root_id, std::vector<SectionSpec> sections);
  const SectionSpec& root() const { return section(root_id_); }
  const SectionSpec& section(std::string_view id) const;  // throws InternalError if unknown
  // Markdown reference: one table per section, keys shown with their full path.
  std::string markdown() const;

 private:
  std::string root_id_;
  std::map<std::string, SectionSpec, std::less<>> sections_;
};

// Scene and workflow files above this size are refused before they are read: the largest real
// one is a few kB, and a 16 MiB scene is a mistake (or /dev/zero) rather than a study.
inline constexpr std::uint64_t kMaxInputFileBytes = std::uint64_t{16} << 20;
// YAML aliases can make a small file a tree of billions of values; reading stops beyond this many
// nodes (keys, values, lists), a thousand times more than the largest real scene or workflow.
inline constexpr std::size_t kMaxInputNodes = std::size_t{1} << 20;

// A YAML file loaded for reading. An InputError names the file when it is missing, not a regular
// file, above kMaxInputFileBytes, malformed, empty, holds more than one YAML document or its top
// level is not a mapping, or when any key or scalar value is not UTF-8 text (then also the line
// and the key path): every later stage and every output (JSON) may rely on UTF-8.
class InputDocument {
 public:
  static InputDocument load(const std::string& path);
  static InputDocument fromString(const std::string& yaml_text, std::string pretend_path);
  // A tree built or edited in memory (a workflow case's scene), keeping the marks of its nodes so
  // that messages point at the lines they came from.
  static InputDocument fromNode(YAML::Node root, std::string path);
  const YAML::Node& root() const { return root_; }
  const std::string& path() const { return *path_; }

 private:
  InputDocument(YAML::Node root, std::string path);
  YAML::Node root_;
  std::shared_ptr<const std::string> path_;
  friend class SectionReader;
};

// A view of one YAML mapping validated against its SectionSpec. Constructing it rejects unknown
// keys (naming the nearest valid one) and missing required keys; the getters convert values,
// apply defaults from the table and check bounds, each failure an InputError with the key path.
class SectionReader {
 public:
  SectionReader(const InputDocument& doc, const Schema& schema);  // the root section
  SectionReader(YAML::Node node, const Schema& schema, const SectionSpec& spec,
                std::string key_path, std::shared_ptr<const std::string> file);

  bool has(std::string_view name) const;
  double quantity(std::string_view name) const;
  std::optional<double> optionalQuantity(std::string_view name) const;
  std::vector<double> quantityList(std::string_view name) const;
  double number(std::string_view name) const;
  std::optional<double> optionalNumber(std::string_view name) const;
  // Integers are read as 64-bit and checked against the table's bounds before anything narrows
  // them; the table gives every integer key an upper bound.
  std::int64_t integer(std::string_view name) const;
  std::optional<std::int64_t> optionalInteger(std::string_view name) const;
  // The same, for a key whose table bounds fit an int (an InternalError otherwise), so that a
  // value can never be cut to 32 bits.
  int integer32(std::string_view name) const;
  std::optional<int> optionalInteger32(std::string_view name) const;
  bool boolean(std::string_view name) const;
  std::string text(std::string_view name) const;
  std::optional<std::string> optionalText(std::string_view name) const;
  std::vector<std::string> textList(std::string_view name) const;
  std::string choice(std::string_view name) const;
  SectionReader section(std::string_view name) const;  // absent: an empty mapping (defaults)
  std::vector<SectionReader> list(std::string_view name) const;
  std::vector<std::pair<std::string, SectionReader>> map(std::string_view name) const;

  const std::string& keyPath() const { return key_path_; }
  std::string keyPath(std::string_view name) const;
  const std::string& file() const { return *file_; }
  InputLocation locate(std::string_view name) const;
  // The raw text of a key's value, for messages.
  std::string rawValue(std::string_view name) const;
  // Errors about one key's value, or about the section as a whole.
  [[noreturn]] void fail(std::string_view name, std::string expected, std::string hint = {}) const;
  [[noreturn]] void failHere(std::string value, std::string expected, std::string hint = {}) const;

 private:
  const ParamSpec& spec(std::string_view name) const;
  YAML::Node child(std::string_view name) const;
  // Throws the "use a decimal point" error when an unknown key looks like the fraction of the
  // previous entry's value split off at a comma (`{thickness: 1,52 mm}`).
  void failOnSplitDecimal(const std::pair<YAML::Node, YAML::Node>& previous,
                          const YAML::Node& stray_key, const YAML::Node& stray_value) const;
  double checkBounds(const ParamSpec& p, double v, std::string_view name) const;

  YAML::Node node_;
  const Schema* schema_;
  const SectionSpec* spec_;
  std::string key_path_;
  std::shared_ptr<const std::string> file_;
};

// Edit distance, for "did you mean" hints.
std::size_t editDistance(std::string_view a, std::string_view b);
// The candidate nearest to `word`, if it is near enough to be a plausible typo.
std::optional<std::string> nearestName(std::string_view word,
                                       const std::vector<std::string>& candidates);

}  // namespace fdem
