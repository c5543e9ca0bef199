// Input tables, their Markdown reference, and the validating YAML reader.
#include "fdem/common/params.hpp"

#include <fmt/format.h>
#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <functional>
#include <iterator>
#include <sstream>
#include <system_error>

#include "fdem/common/files.hpp"

namespace fdem {
namespace {

// ---------------------------------------------------------------------------------------------
// Words for messages and docs.

std::string joined(const std::vector<std::string>& items, std::string_view separator = ", ") {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += separator;
    out += items[i];
  }
  return out;
}

bool isNested(ParamKind k) {
  return k == ParamKind::Section || k == ParamKind::List || k == ParamKind::Map;
}

bool isQuantityKind(ParamKind k) {
  return k == ParamKind::Quantity || k == ParamKind::QuantityList;
}

bool hasBounds(const ParamSpec& p) {
  return std::isfinite(p.lower) || std::isfinite(p.upper);
}

// "a length (m)", "an angle (rad)", "a plain number", "a quantity in kg s^-2".
std::string dimensionWithArticle(const Dimension& d) {
  const std::string name = describeDimension(d);
  if (d.isDimensionless()) return name;  // already "a plain number"
  if (name.find('(') == std::string::npos) return "a quantity in " + name;
  const bool vowel = std::string_view("aeiou").find(name.front()) != std::string_view::npos;
  return (vowel ? "an " : "a ") + name;
}

// The SI unit in the docs: the parenthesised part of describeDimension, or its exponent form.
std::string unitColumn(const Dimension& d) {
  if (d.isDimensionless()) return {};
  const std::string name = describeDimension(d);
  const std::size_t open = name.find('(');
  if (open == std::string::npos) return name;
  return name.substr(open + 1, name.size() - open - 2);
}

// A typical value, for "expected a length (m) such as '4.76 mm'".
std::string exampleOf(const Dimension& d) {
  struct Example {
    Dimension dimension;
    std::string_view text;
  };
  static constexpr Example kExamples[] = {
      {dim::kNone, "0.5"},
      {dim::kLength, "4.76 mm"},
      {dim::kMass, "1 kg"},
      {dim::kTime, "2 us"},
      {dim::kAngle, "30 deg"},
      {dim::kArea, "1 mm2"},
      {dim::kVelocity, "5 m/s"},
      {dim::kAcceleration, "9.81 m/s2"},
      {dim::kFrequency, "100 Hz"},
      {dim::kForce, "10 kN"},
      {dim::kStress, "72 GPa"},
      {dim::kEnergy, "1 J"},
      {dim::kEnergyPerArea, "8 J/m2"},
      {dim::kDensity, "2500 kg/m3"},
  };
  for (const Example& e : kExamples) {
    if (e.dimension == d) return std::string(e.text);
  }
  return "1 " + describeDimension(d);
}

std::string boundValue(const ParamSpec& p, double v) {
  // Integer bounds in full: "<= 4294967295", not "<= 4.29497e+09".
  if (p.kind == ParamKind::Integer) return fmt::format("{}", static_cast<long long>(v));
  if (v == 0.0 || !isQuantityKind(p.kind)) return fmt::format("{:g}", v);
  return formatQuantity(v, p.dimension);
}

// "> 0", ">= 0 and < 1", or "" without bounds.
std::string boundsText(const ParamSpec& p) {
  std::vector<std::string> parts;
  if (std::isfinite(p.lower)) {
    parts.push_back((p.lower_inclusive ? ">= " : "> ") + boundValue(p, p.lower));
  }
  if (std::isfinite(p.upper)) {
    parts.push_back((p.upper_inclusive ? "<= " : "< ") + boundValue(p, p.upper));
  }
  return joined(parts, " and ");
}

bool withinBounds(const ParamSpec& p, double v) {
  if (std::isfinite(p.lower) && (p.lower_inclusive ? v < p.lower : v <= p.lower)) return false;
  if (std::isfinite(p.upper) && (p.upper_inclusive ? v > p.upper : v >= p.upper)) return false;
  return true;
}

// What a key expects, for messages: "a length (m) > 0", "one of: a, b", "true or false".
std::string expectedText(const ParamSpec& p) {
  std::string out;
  switch (p.kind) {
    case ParamKind::Quantity:
      out = dimensionWithArticle(p.dimension);
      break;
    case ParamKind::QuantityList:
      out = "a list of quantities, each " + dimensionWithArticle(p.dimension);
      break;
    case ParamKind::Number:
      out = "a plain number";
      break;
    case ParamKind::Integer:
      out = "an integer";
      break;
    case ParamKind::Boolean:
      return "true or false";
    case ParamKind::String:
      return "a text";
    case ParamKind::StringList:
      return "a list of texts";
    case ParamKind::Choice:
      return "one of: " + joined(p.choices);
    case ParamKind::Section:
      return "a mapping of keys";
    case ParamKind::List:
      return "a list of mappings ('- key: value' entries)";
    case ParamKind::Map:
      return "a mapping of names to mappings of keys";
  }
  if (hasBounds(p)) out += " " + boundsText(p);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Strict conversions of scalars.

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// The whole text as a finite real number ("4", "-1.5", "2e-3", "+.5"), or nothing.
std::optional<double> strictNumber(std::string_view text) {
  std::string_view s = trimmed(text);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const std::string_view digits = (!s.empty() && s.front() == '-') ? s.substr(1) : s;
  if (digits.empty()) return std::nullopt;
  const bool starts_ok = std::isdigit(static_cast<unsigned char>(digits.front())) ||
                         (digits.size() > 1 && digits.front() == '.' &&
                          std::isdigit(static_cast<unsigned char>(digits[1])));
  if (!starts_ok) return std::nullopt;  // refuses inf, nan, hex
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

// The whole text as a 64-bit integer: digits read exactly ("9007199254740993" is not rounded to a
// double), or a real number of integral value such as "1e3". Nothing when it is no integer or
// lies outside the 64-bit range.
std::optional<std::int64_t> strictInteger(std::string_view text) {
  std::string_view s = trimmed(text);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const std::string_view digits = (!s.empty() && s.front() == '-') ? s.substr(1) : s;
  if (!digits.empty() &&
      std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    std::int64_t v = 0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
    return v;
  }
  // Beyond 2^53 a double no longer holds every integer: such a value must be written in digits.
  constexpr double kExact = 9007199254740992.0;
  const std::optional<double> v = strictNumber(text);
  if (!v || std::floor(*v) != *v || std::fabs(*v) > kExact) return std::nullopt;
  return static_cast<std::int64_t>(*v);
}

std::optional<bool> strictBoolean(std::string_view text) {
  std::string s(trimmed(text));
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (s == "true" || s == "yes") return true;
  if (s == "false" || s == "no") return false;
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------
// YAML helpers.

bool present(const YAML::Node& n) {
  return n.IsDefined() && !n.IsNull();
}

InputLocation locationAt(const std::string& file, std::string key_path, const YAML::Mark& m) {
  InputLocation loc{file, std::move(key_path), 0, 0};
  if (m.line >= 0) {
    loc.line = m.line + 1;
    loc.column = m.column + 1;
  }
  return loc;
}

struct Entry {
  bool found = false;
  YAML::Node key;
  YAML::Node value;
};

// The first entry named `name` of a mapping (yaml-cpp keeps duplicate keys in file order).
Entry findEntry(const YAML::Node& map, std::string_view name) {
  if (!map.IsDefined() || !map.IsMap()) return {};
  for (auto it = map.begin(); it != map.end(); ++it) {
    if (it->first.IsScalar() && it->first.Scalar() == name) return {true, it->first, it->second};
  }
  return {};
}

// A node as one line of text for messages; InputError cuts it to a readable length.
std::string nodeText(const YAML::Node& n) {
  return yamlFlowText(n);
}

double quantityFromText(const std::string& raw, const ParamSpec& p, const InputLocation& loc) {
  try {
    return parseQuantityAs(raw, p.dimension);
  } catch (const UnitError& e) {
    throw InputError(loc, raw, expectedText(p) + " such as '" + exampleOf(p.dimension) + "'",
                     e.what());
  }
}

// A default from the table, parsed like user input; a bad default is a bug of the table.
double quantityDefault(const ParamSpec& p, const std::string& path) {
  try {
    return parseQuantityAs(p.default_text, p.dimension);
  } catch (const UnitError& e) {
    throw InternalError(fmt::format("the default '{}' of input key '{}' is invalid: {}",
                                    p.default_text, path, e.what()));
  }
}

YAML::Node listDefault(const ParamSpec& p, const std::string& path) {
  try {
    return YAML::Load(p.default_text);
  } catch (const YAML::Exception& e) {
    throw InternalError(fmt::format("the default '{}' of input key '{}' is not valid YAML: {}",
                                    p.default_text, path, e.what()));
  }
}

void requireKind(const ParamSpec& p, ParamKind kind, std::string_view getter,
                 const std::string& path) {
  if (p.kind != kind) {
    throw InternalError(fmt::format("input key '{}' is a {} in its table but was read with {}()",
                                    path, kindName(p.kind), getter));
  }
}

[[noreturn]] void noDefault(const std::string& path, std::string_view optional_getter) {
  throw InternalError(fmt::format(
      "input key '{}' has no default and is not required: read it with {}() or give it one", path,
      optional_getter));
}

// Checks a table entry when the schema is built, so that a bad table fails at once.
void checkParam(const ParamSpec& p, const SectionSpec& s,
                const std::map<std::string, SectionSpec, std::less<>>& sections) {
  const std::string where = fmt::format("input key '{}' of section '{}'", p.name, s.id);
  if (p.name.empty()) throw InternalError("a key without a name in section '" + s.id + "'");
  if (isNested(p.kind) && !sections.contains(p.element_section)) {
    throw InternalError(
        fmt::format("{} refers to the unknown section '{}'", where, p.element_section));
  }
  if (p.kind == ParamKind::Choice && p.choices.empty()) {
    throw InternalError(where + " is a choice without choices");
  }
  // An unbounded integer would be cut when stored in an int or passed to a library: each one
  // states the range the program takes, and the docs show it.
  if (p.kind == ParamKind::Integer && !(std::isfinite(p.lower) && std::isfinite(p.upper) &&
                                        p.upper <= 9.0e18 && p.lower >= -9.0e18)) {
    throw InternalError(where + " is an integer without a finite lower and upper bound");
  }
  if (p.default_text.empty()) return;
  const auto bad_default = [&](const std::string& why) {
    throw InternalError(fmt::format("the default '{}' of {} {}", p.default_text, where, why));
  };
  switch (p.kind) {
    case ParamKind::Quantity: {
      const double v = quantityDefault(p, s.id + "." + p.name);
      if (!withinBounds(p, v)) bad_default("is not " + boundsText(p));
      break;
    }
    case ParamKind::Number: {
      const auto v = strictNumber(p.default_text);
      if (!v) bad_default("is not a number");
      if (!withinBounds(p, *v)) bad_default("is not " + boundsText(p));
      break;
    }
    case ParamKind::Integer: {
      const auto v = strictInteger(p.default_text);
      if (!v) bad_default("is not an integer");
      if (!withinBounds(p, static_cast<double>(*v))) bad_default("is not " + boundsText(p));
      break;
    }
    case ParamKind::Boolean:
      if (!strictBoolean(p.default_text)) bad_default("is not true or false");
      break;
    case ParamKind::Choice:
      if (std::find(p.choices.begin(), p.choices.end(), p.default_text) == p.choices.end()) {
        bad_default("is not one of: " + joined(p.choices));
      }
      break;
    case ParamKind::QuantityList:
    case ParamKind::StringList:
      listDefault(p, s.id + "." + p.name);
      break;
    default:
      break;
  }
}

// ---------------------------------------------------------------------------------------------
// Markdown reference.

std::string cell(std::string text) {
  std::string out;
  for (const char c : text) {
    if (c == '|') {
      out += "\\|";
    } else if (c == '\n') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

std::string typeColumn(const ParamSpec& p) {
  if (p.kind == ParamKind::Choice) return "one of: " + joined(p.choices);
  return std::string(kindName(p.kind));
}

std::string defaultColumn(const ParamSpec& p) {
  if (p.required) return "required";
  if (!p.default_text.empty()) return "`" + p.default_text + "`";
  return "\xE2\x80\x94";  // em dash
}

std::string childPath(const std::string& path, const ParamSpec& p) {
  std::string base = path.empty() ? p.name : path + "." + p.name;
  if (p.kind == ParamKind::List) base += "[]";
  if (p.kind == ParamKind::Map) base += ".<name>";
  return base;
}

struct DocSection {
  std::string id;
  std::string path;
  std::vector<std::string> also_at;
};

}  // namespace

std::string yamlFlowText(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return {};
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e.SetMapFormat(YAML::Flow);
  e.SetSeqFormat(YAML::Flow);
  e << n;
  std::string s = e.c_str();
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

std::string_view kindName(ParamKind k) {
  switch (k) {
    case ParamKind::Quantity:
      return "quantity";
    case ParamKind::QuantityList:
      return "list of quantities";
    case ParamKind::Number:
      return "number";
    case ParamKind::Integer:
      return "integer";
    case ParamKind::Boolean:
      return "boolean";
    case ParamKind::String:
      return "string";
    case ParamKind::StringList:
      return "list of strings";
    case ParamKind::Choice:
      return "choice";
    case ParamKind::Section:
      return "section";
    case ParamKind::List:
      return "list";
    case ParamKind::Map:
      return "map";
  }
  return "parameter";
}

// -----------------------------------------------------------------------------------------------
// Table builders.

namespace {
ParamSpec makeSpec(std::string name, ParamKind kind, std::string meaning) {
  ParamSpec p;
  p.name = std::move(name);
  p.kind = kind;
  p.meaning = std::move(meaning);
  return p;
}
}  // namespace

ParamSpec quantity(std::string name, Dimension d, std::string meaning) {
  ParamSpec p = makeSpec(std::move(name), ParamKind::Quantity, std::move(meaning));
  p.dimension = d;
  return p;
}
ParamSpec quantityList(std::string name, Dimension d, std::string meaning) {
  ParamSpec p = makeSpec(std::move(name), ParamKind::QuantityList, std::move(meaning));
  p.dimension = d;
  return p;
}
ParamSpec number(std::string name, std::string meaning) {
  return makeSpec(std::move(name), ParamKind::Number, std::move(meaning));
}
ParamSpec integer(std::string name, std::string meaning) {
  return makeSpec(std::move(name), ParamKind::Integer, std::move(meaning));
}
ParamSpec boolean(std::string name, std::string meaning) {
  return makeSpec(std::move(name), ParamKind::Boolean, std::move(meaning));
}
ParamSpec text(std::string name, std::string meaning) {
  return makeSpec(std::move(name), ParamKind::String, std::move(meaning));
}
ParamSpec textList(std::string name, std::string meaning) {
  return makeSpec(std::move(name), ParamKind::StringList, std::move(meaning));
}
ParamSpec choice(std::string name, std::vector<std::string> choices, std::string meaning) {
  ParamSpec p = makeSpec(std::move(name), ParamKind::Choice, std::move(meaning));
  p.choices = std::move(choices);
  return p;
}
ParamSpec section(std::string name, std::string section_id, std::string meaning) {
  ParamSpec p = makeSpec(std::move(name), ParamKind::Section, std::move(meaning));
  p.element_section = std::move(section_id);
  return p;
}
ParamSpec list(std::string name, std::string section_id, std::string meaning) {
  ParamSpec p = makeSpec(std::move(name), ParamKind::List, std::move(meaning));
  p.element_section = std::move(section_id);
  return p;
}
ParamSpec map(std::string name, std::string section_id, std::string meaning) {
  ParamSpec p = makeSpec(std::move(name), ParamKind::Map, std::move(meaning));
  p.element_section = std::move(section_id);
  return p;
}

const ParamSpec* SectionSpec::find(std::string_view name) const {
  for (const ParamSpec& p : params) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

// -----------------------------------------------------------------------------------------------
// Schema.

Schema::Schema(std::string root_id, std::vector<SectionSpec> sections)
    : root_id_(std::move(root_id)) {
  for (SectionSpec& s : sections) {
    if (sections_.contains(s.id)) {
      throw InternalError("input section '" + s.id + "' is defined twice");
    }
    std::string id = s.id;
    sections_.emplace(std::move(id), std::move(s));
  }
  if (!sections_.contains(root_id_)) {
    throw InternalError("the root section '" + root_id_ + "' of the input schema is not defined");
  }
  for (const auto& [id, s] : sections_) {
    for (std::size_t i = 0; i < s.params.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        if (s.params[j].name == s.params[i].name) {
          throw InternalError(
              fmt::format("input key '{}' appears twice in section '{}'", s.params[i].name, id));
        }
      }
      checkParam(s.params[i], s, sections_);
    }
  }
}

const SectionSpec& Schema::section(std::string_view id) const {
  const auto it = sections_.find(id);
  if (it == sections_.end()) {
    throw InternalError("unknown input section '" + std::string(id) + "'");
  }
  return it->second;
}

std::string Schema::markdown() const {
  // Depth-first order of first appearance, so that each section is printed once.
  std::vector<DocSection> order;
  std::map<std::string, std::size_t, std::less<>> index;
  const std::function<void(const std::string&, const std::string&)> visit =
      [&](const std::string& id, const std::string& path) {
        if (const auto it = index.find(id); it != index.end()) {
          order[it->second].also_at.push_back(path);
          return;
        }
        index.emplace(id, order.size());
        order.push_back({id, path, {}});
        for (const ParamSpec& p : section(id).params) {
          if (isNested(p.kind)) visit(p.element_section, childPath(path, p));
        }
      };
  visit(root_id_, "");
  const std::size_t reachable = order.size();
  for (const auto& [id, s] : sections_) {
    if (!index.contains(id)) visit(id, id);
  }

  std::string out;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const DocSection& d = order[k];
    const SectionSpec& s = section(d.id);
    if (d.path.empty()) {
      out += "### (top level)\n\n";
    } else {
      out += "### `" + d.path + "`";
      if (k >= reachable) out += " (not used from the top level)";
      out += "\n\n";
    }
    if (!s.meaning.empty()) out += s.meaning + "\n\n";
    if (!d.also_at.empty()) {
      std::vector<std::string> paths;
      for (const std::string& p : d.also_at) paths.push_back("`" + p + "`");
      out += "Also used at " + joined(paths) + ".\n\n";
    }
    if (s.params.empty()) {
      out += "No keys.\n\n";
      continue;
    }
    out += "| key | type | unit | default | meaning |\n";
    out += "|---|---|---|---|---|\n";
    for (const ParamSpec& p : s.params) {
      const std::string key = d.path.empty() ? p.name : d.path + "." + p.name;
      std::string meaning = p.meaning;
      if (hasBounds(p)) meaning += (meaning.empty() ? "(" : " (") + boundsText(p) + ")";
      if (isNested(p.kind)) {
        // The nested section is printed once, under the path where it first appears.
        const std::string& target = order[index.find(p.element_section)->second].path;
        meaning += (meaning.empty() ? "See `" : (meaning.back() == '.' ? " See `" : "; see `")) +
                   target + "`.";
      }
      const std::string unit = isQuantityKind(p.kind) ? unitColumn(p.dimension) : std::string();
      out += fmt::format("| `{}` | {} | {} | {} | {} |\n", cell(key), cell(typeColumn(p)),
                         cell(unit), cell(defaultColumn(p)), cell(meaning));
    }
    out += "\n";
  }
  return out;
}

// -----------------------------------------------------------------------------------------------
// InputDocument.

namespace {

std::string describeTopLevel(const YAML::Node& root) {
  return root.IsSequence() ? "a list" : "the single value '" + echoedValue(nodeText(root)) + "'";
}

YAML::Node requireTopLevelMapping(YAML::Node root, const std::string& path) {
  if (!present(root)) {
    throw InputError(path, "the file is empty; expected a mapping of keys at the top level");
  }
  if (!root.IsMap()) {
    throw InputError(
        locationAt(path, {}, root.Mark()), {},
        "expected a mapping of keys at the top level, found " + describeTopLevel(root));
  }
  return root;
}

// "plies[1]" after "geometry" -> "geometry.plies[1]".
std::string joinPath(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

[[noreturn]] void notUtf8(const std::string& file, const std::string& key_path,
                          const YAML::Node& node, const std::string& text, bool is_key) {
  const std::size_t at = firstInvalidUtf8(text);
  const auto byte = static_cast<unsigned char>(text[at]);
  throw InputError(
      locationAt(file, key_path, node.Mark()), text, is_key ? "a key of UTF-8 text" : "UTF-8 text",
      fmt::format("byte {} of the {} is 0x{:02X}, which is not UTF-8; the file may be saved as "
                  "Latin-1 or Windows-1252: save it as UTF-8",
                  at + 1, is_key ? "key" : "value", byte));
}

// Every key and scalar of a document is UTF-8 text, checked once here so that no later stage (the
// JSON of reports and manifests, file names, terminals) meets bytes it cannot write. Walked with
// an explicit stack: a deeply nested file must not overflow the call stack here.
void requireUtf8(const YAML::Node& root, const std::string& file) {
  struct Pending {
    YAML::Node node;
    std::string path;
  };
  std::vector<Pending> stack{{root, {}}};
  std::size_t visited = 0;
  while (!stack.empty()) {
    Pending item = std::move(stack.back());
    stack.pop_back();
    if (++visited > kMaxInputNodes) {
      throw InputError(locationAt(file, item.path, item.node.Mark()), {},
                       fmt::format("a file of at most {} keys and values; this one holds more, "
                                   "or expands to more through YAML aliases ('*name' repeats a "
                                   "whole subtree)",
                                   kMaxInputNodes));
    }
    const YAML::Node& n = item.node;
    if (n.IsScalar()) {
      if (firstInvalidUtf8(n.Scalar()) != std::string_view::npos)
        notUtf8(file, item.path, n, n.Scalar(), false);
    } else if (n.IsSequence()) {
      for (std::size_t i = n.size(); i-- > 0;)
        stack.push_back({n[i], fmt::format("{}[{}]", item.path, i)});
    } else if (n.IsMap()) {
      // Pushed in reverse, so that the first bad value in file order is the one reported.
      std::vector<Pending> entries;
      for (auto it = n.begin(); it != n.end(); ++it) {
        const YAML::Node key = it->first;  // a copy: `it->` is a temporary proxy
        if (key.IsScalar()) {
          if (firstInvalidUtf8(key.Scalar()) != std::string_view::npos)
            notUtf8(file, joinPath(item.path, key.Scalar()), key, key.Scalar(), true);
          entries.push_back({it->second, joinPath(item.path, key.Scalar())});
        } else {
          // A collection as a key is refused later as "a plain key name"; its text is checked
          // here all the same.
          entries.push_back({key, item.path});
          entries.push_back({it->second, item.path});
        }
      }
      stack.insert(stack.end(), std::make_move_iterator(entries.rbegin()),
                   std::make_move_iterator(entries.rend()));
    }
  }
}

// yaml-cpp 0.7's LoadAll never returns on a ',' outside any [list] or {map} ("," or
// "a: 1\n---\n,"): there its parser yields an empty document without consuming the ',', again
// and again, and LoadAll collects them until memory runs out (found by fuzzing:
// tests/fuzz/regressions/scene). A first pass over the events, which builds nothing, refuses a
// document that starts where the one before it started.
class StuckDocumentFinder : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override {
    stuck_ = documents_ > 0 && mark.pos == last_start_.pos;
    last_start_ = mark;
    ++documents_;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}

  bool stuck() const { return stuck_; }
  const YAML::Mark& lastStart() const { return last_start_; }

 private:
  std::size_t documents_ = 0;
  YAML::Mark last_start_ = YAML::Mark::null_mark();
  bool stuck_ = false;
};

void requireParserProgress(const std::string& text, const std::string& path) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  StuckDocumentFinder finder;
  while (parser.HandleNextDocument(finder))
    if (finder.stuck())
      throw InputError(locationAt(path, {}, finder.lastStart()), {},
                       "malformed YAML: a ',' outside any [list] or {map}");
}

YAML::Node parseDocument(const std::string& text, const std::string& path) {
  std::vector<YAML::Node> documents;
  try {
    requireParserProgress(text, path);
    documents = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    throw InputError(locationAt(path, {}, e.mark), {}, "malformed YAML: " + e.msg);
  }
  // Empty documents after the first one ("a: 1\n---\n") hide nothing; a second one with content,
  // or content after an empty first one, would be silently ignored by a reader of one document.
  std::size_t with_content = 0;
  const YAML::Node* second = nullptr;
  for (std::size_t i = 0; i < documents.size(); ++i) {
    if (!present(documents[i])) continue;
    ++with_content;
    if (i > 0 && second == nullptr) second = &documents[i];
  }
  if (second != nullptr) {
    const bool first_empty = !present(documents.front());
    throw InputError(
        locationAt(path, {}, second->Mark()), {},
        fmt::format("expected one YAML document, but the file holds {} separated by '---' "
                    "lines{}; a reader of one document would ignore the rest",
                    documents.size(), first_empty ? ", and the first one is empty" : ""),
        first_empty ? "remove the extra '---' lines before the keys"
                    : "put everything in one document: remove the '---' lines between them");
  }
  YAML::Node root = documents.empty() ? YAML::Node() : documents.front();
  requireUtf8(root, path);
  return requireTopLevelMapping(std::move(root), path);
}
}  // namespace

InputDocument::InputDocument(YAML::Node root, std::string path)
    : root_(std::move(root)), path_(std::make_shared<const std::string>(std::move(path))) {}

InputDocument InputDocument::load(const std::string& path) {
  return InputDocument(parseDocument(readInputFile(path, kMaxInputFileBytes), path), path);
}

InputDocument InputDocument::fromNode(YAML::Node root, std::string path) {
  // A tree edited in memory may hold values from elsewhere (a workflow's overrides): the same
  // rule as for a file.
  requireUtf8(root, path);
  YAML::Node checked = requireTopLevelMapping(std::move(root), path);
  return InputDocument(std::move(checked), std::move(path));
}

InputDocument InputDocument::fromString(const std::string& yaml_text, std::string pretend_path) {
  YAML::Node root = parseDocument(yaml_text, pretend_path);
  return InputDocument(std::move(root), std::move(pretend_path));
}

// -----------------------------------------------------------------------------------------------
// SectionReader.

SectionReader::SectionReader(const InputDocument& doc, const Schema& schema)
    : SectionReader(doc.root_, schema, schema.root(), {}, doc.path_) {}

SectionReader::SectionReader(YAML::Node node, const Schema& schema, const SectionSpec& spec,
                             std::string key_path, std::shared_ptr<const std::string> file)
    : node_(node.IsDefined() ? std::move(node) : YAML::Node()),
      schema_(&schema),
      spec_(&spec),
      key_path_(std::move(key_path)),
      file_(file ? std::move(file) : std::make_shared<const std::string>("<input>")) {
  if (!node_.IsNull() && !node_.IsMap()) {
    failHere(nodeText(node_), node_.IsSequence() ? "a mapping of keys, not a list"
                                                 : "a mapping of keys ('key: value' lines)");
  }
  if (node_.IsMap()) {
    std::vector<std::string> names;
    names.reserve(spec_->params.size());
    for (const ParamSpec& p : spec_->params) names.push_back(p.name);
    std::map<std::string, int, std::less<>> seen_at;  // key -> line
    std::optional<std::pair<YAML::Node, YAML::Node>> previous;
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      const YAML::Node key = it->first;  // a copy: `it->` is a temporary proxy
      if (!key.IsScalar()) {
        throw InputError(locationAt(*file_, key_path_, key.Mark()), nodeText(key),
                         "a plain key name");
      }
      const std::string& name = key.Scalar();
      const InputLocation at_key = locationAt(*file_, keyPath(name), key.Mark());
      if (spec_->find(name) == nullptr) {
        if (previous) failOnSplitDecimal(*previous, key, it->second);
        const std::string owner = key_path_.empty() ? "the top level" : key_path_;
        std::string hint;
        if (const auto near = nearestName(name, names)) hint = "did you mean '" + *near + "'?";
        throw InputError(at_key, name, "one of the keys of " + owner + ": " + joined(names), hint);
      }
      if (const auto first = seen_at.find(name); first != seen_at.end()) {
        throw InputError(
            at_key, name,
            fmt::format("each key once (it is already given at line {})", first->second));
      }
      seen_at.emplace(name, at_key.line);
      previous.emplace(key, it->second);
    }
  }
  for (const ParamSpec& p : spec_->params) {
    if (p.required && !present(child(p.name))) {
      throw InputError(locate(p.name), {}, expectedText(p), p.meaning);
    }
  }
}

void SectionReader::failOnSplitDecimal(const std::pair<YAML::Node, YAML::Node>& previous,
                                       const YAML::Node& stray_key,
                                       const YAML::Node& stray_value) const {
  // In a flow mapping `{thickness: 1,52 mm}` YAML ends the value at the comma: `thickness: 1` and
  // a key `52 mm` without a value. A decimal comma is the likely cause when a known key holds
  // bare digits and the next key starts with a digit and has no value.
  const YAML::Node& key = previous.first;
  const YAML::Node& value = previous.second;
  if (!key.IsScalar() || !value.IsScalar() || present(stray_value) || !stray_key.IsScalar()) return;
  const std::string& whole = value.Scalar();
  const std::string& fraction = stray_key.Scalar();
  const auto digit = [](char c) { return c >= '0' && c <= '9'; };
  const std::string_view digits = !whole.empty() && (whole.front() == '-' || whole.front() == '+')
                                      ? std::string_view(whole).substr(1)
                                      : std::string_view(whole);
  if (digits.empty() || !std::all_of(digits.begin(), digits.end(), digit) || fraction.empty() ||
      !digit(fraction.front()) || spec_->find(key.Scalar()) == nullptr)
    return;
  const std::string written = whole + "," + fraction;
  throw InputError(locationAt(*file_, keyPath(key.Scalar()), value.Mark()), written,
                   "a number with a decimal point",
                   fmt::format("use a decimal point: {}.{} (YAML splits '{}' at the comma in a "
                               "{{...}} mapping, into '{}' and a key '{}')",
                               whole, fraction, written, whole, fraction));
}

const ParamSpec& SectionReader::spec(std::string_view name) const {
  const ParamSpec* p = spec_->find(name);
  if (p == nullptr) {
    throw InternalError(fmt::format("input key '{}' is not in the table of section '{}'",
                                    keyPath(name), spec_->id));
  }
  return *p;
}

YAML::Node SectionReader::child(std::string_view name) const {
  Entry e = findEntry(node_, name);
  if (!e.found) return YAML::Node(YAML::NodeType::Undefined);
  return e.value;
}

std::string SectionReader::keyPath(std::string_view name) const {
  if (key_path_.empty()) return std::string(name);
  return key_path_ + "." + std::string(name);
}

InputLocation SectionReader::locate(std::string_view name) const {
  const Entry e = findEntry(node_, name);
  if (e.found) {
    // A null value's mark points past the key, to the next line: use the key's then.
    if (present(e.value) && e.value.Mark().line >= 0) {
      return locationAt(*file_, keyPath(name), e.value.Mark());
    }
    return locationAt(*file_, keyPath(name), e.key.Mark());
  }
  return locationAt(*file_, keyPath(name), node_.Mark());
}

std::string SectionReader::rawValue(std::string_view name) const {
  return nodeText(child(name));
}

void SectionReader::fail(std::string_view name, std::string expected, std::string hint) const {
  throw InputError(locate(name), rawValue(name), std::move(expected), std::move(hint));
}

void SectionReader::failHere(std::string value, std::string expected, std::string hint) const {
  throw InputError(locationAt(*file_, key_path_, node_.Mark()), std::move(value),
                   std::move(expected), std::move(hint));
}

double SectionReader::checkBounds(const ParamSpec& p, double v, std::string_view name) const {
  if (!withinBounds(p, v)) fail(name, expectedText(p));
  return v;
}

bool SectionReader::has(std::string_view name) const {
  spec(name);
  return present(child(name));
}

std::optional<double> SectionReader::optionalQuantity(std::string_view name) const {
  const ParamSpec& p = spec(name);
  requireKind(p, ParamKind::Quantity, "quantity", keyPath(name));
  const YAML::Node n = child(name);
  if (present(n)) {
    if (!n.IsScalar()) fail(name, expectedText(p));
    return checkBounds(p, quantityFromText(n.Scalar(), p, locate(name)), name);
  }
  if (!p.default_text.empty()) return quantityDefault(p, keyPath(name));
  return std::nullopt;
}

double SectionReader::quantity(std::string_view name) const {
  if (const auto v = optionalQuantity(name)) return *v;
  if (spec(name).required) fail(name, expectedText(spec(name)), spec(name).meaning);
  noDefault(keyPath(name), "optionalQuantity");
}

std::vector<double> SectionReader::quantityList(std::string_view name) const {
  const ParamSpec& p = spec(name);
  requireKind(p, ParamKind::QuantityList, "quantityList", keyPath(name));
  YAML::Node n = child(name);
  const bool from_default = !present(n);
  if (from_default) {
    if (p.default_text.empty()) return {};
    n = listDefault(p, keyPath(name));
  }
  std::vector<double> out;
  const auto add = [&](const YAML::Node& item, const std::string& path) {
    const InputLocation loc = locationAt(*file_, path, item.Mark());
    if (!present(item) || !item.IsScalar()) {
      throw InputError(loc, nodeText(item), dimensionWithArticle(p.dimension));
    }
    const double v = quantityFromText(item.Scalar(), p, loc);
    if (!withinBounds(p, v)) {
      throw InputError(loc, item.Scalar(), dimensionWithArticle(p.dimension) + " " + boundsText(p));
    }
    out.push_back(v);
  };
  if (n.IsScalar()) {
    add(n, keyPath(name));
  } else if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i) add(n[i], fmt::format("{}[{}]", keyPath(name), i));
  } else {
    fail(name, expectedText(p));
  }
  return out;
}

std::optional<double> SectionReader::optionalNumber(std::string_view name) const {
  const ParamSpec& p = spec(name);
  requireKind(p, ParamKind::Number, "number", keyPath(name));
  const YAML::Node n = child(name);
  if (present(n)) {
    const auto v = n.IsScalar() ? strictNumber(n.Scalar()) : std::nullopt;
    if (!v) {
      std::string hint;
      if (n.IsScalar()) {
        try {
          parseQuantity(n.Scalar());  // parses, so it carries a unit
          hint = "this key takes a plain number, without a unit";
        } catch (const UnitError&) {
        }
      }
      fail(name, expectedText(p), hint);
    }
    return checkBounds(p, *v, name);
  }
  if (!p.default_text.empty()) return *strictNumber(p.default_text);
  return std::nullopt;
}

double SectionReader::number(std::string_view name) const {
  if (const auto v = optionalNumber(name)) return *v;
  if (spec(name).required) fail(name, expectedText(spec(name)), spec(name).meaning);
  noDefault(keyPath(name), "optionalNumber");
}

std::optional<std::int64_t> SectionReader::optionalInteger(std::string_view name) const {
  const ParamSpec& p = spec(name);
  requireKind(p, ParamKind::Integer, "integer", keyPath(name));
  const YAML::Node n = child(name);
  if (!present(n)) {
    if (!p.default_text.empty()) return *strictInteger(p.default_text);
    return std::nullopt;
  }
  const std::optional<std::int64_t> v = n.IsScalar() ? strictInteger(n.Scalar()) : std::nullopt;
  // Integral bounds of at most 9e18 compare exactly with any int64 converted to double.
  if (!v || !withinBounds(p, static_cast<double>(*v))) fail(name, expectedText(p));
  return v;
}

std::int64_t SectionReader::integer(std::string_view name) const {
  if (const auto v = optionalInteger(name)) return *v;
  if (spec(name).required) fail(name, expectedText(spec(name)), spec(name).meaning);
  noDefault(keyPath(name), "optionalInteger");
}

std::optional<int> SectionReader::optionalInteger32(std::string_view name) const {
  const ParamSpec& p = spec(name);
  if (p.lower < std::numeric_limits<int>::min() || p.upper > std::numeric_limits<int>::max()) {
    throw InternalError(
        fmt::format("input key '{}' allows {}, more than an int holds: read it with integer()",
                    keyPath(name), boundsText(p)));
  }
  const std::optional<std::int64_t> v = optionalInteger(name);
  if (!v) return std::nullopt;
  return static_cast<int>(*v);
}

int SectionReader::integer32(std::string_view name) const {
  if (const auto v = optionalInteger32(name)) return *v;
  if (spec(name).required) fail(name, expectedText(spec(name)), spec(name).meaning);
  noDefault(keyPath(name), "optionalInteger32");
}

bool SectionReader::boolean(std::string_view name) const {
  const ParamSpec& p = spec(name);
  requireKind(p, ParamKind::Boolean, "boolean", keyPath(name));
  const YAML::Node n = child(name);
  if (present(n)) {
    const auto v = n.IsScalar() ? strictBoolean(n.Scalar()) : std::nullopt;
    if (!v) fail(name, expectedText(p));
    return *v;
  }
  if (!p.default_text.empty()) return *strictBoolean(p.default_text);
  if (p.required) fail(name, expectedText(p), p.meaning);
  return false;  // absent and without a default means off
}

std::optional<std::string> SectionReader::optionalText(std::string_view name) const {
  const ParamSpec& p = spec(name);
  requireKind(p, ParamKind::String, "text", keyPath(name));
  const YAML::Node n = child(name);
  if (present(n)) {
    if (!n.IsScalar()) fail(name, expectedText(p));
    return n.Scalar();
  }
  if (!p.default_text.empty()) return p.default_text;
  return std::nullopt;
}

std::string SectionReader::text(std::string_view name) const {
  if (auto v = optionalText(name)) return std::move(*v);
  if (spec(name).required) fail(name, expectedText(spec(name)), spec(name).meaning);
  noDefault(keyPath(name), "optionalText");
}

std::vector<std::string> SectionReader::textList(std::string_view name) const {
  const ParamSpec& p = spec(name);
  requireKind(p, ParamKind::StringList, "textList", keyPath(name));
  YAML::Node n = child(name);
  if (!present(n)) {
    if (p.default_text.empty()) return {};
    n = listDefault(p, keyPath(name));
  }
  if (n.IsScalar()) return {n.Scalar()};
  if (!n.IsSequence()) fail(name, expectedText(p));
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const YAML::Node item = n[i];
    if (!present(item) || !item.IsScalar()) {
      throw InputError(locationAt(*file_, fmt::format("{}[{}]", keyPath(name), i), item.Mark()),
                       nodeText(item), "a text");
    }
    out.push_back(item.Scalar());
  }
  return out;
}

std::string SectionReader::choice(std::string_view name) const {
  const ParamSpec& p = spec(name);
  requireKind(p, ParamKind::Choice, "choice", keyPath(name));
  const YAML::Node n = child(name);
  if (!present(n)) {
    if (!p.default_text.empty()) return p.default_text;
    if (p.required) fail(name, expectedText(p), p.meaning);
    throw InternalError(fmt::format(
        "input key '{}' is a choice without a default that is not required", keyPath(name)));
  }
  if (!n.IsScalar()) fail(name, expectedText(p));
  const std::string& value = n.Scalar();
  if (std::find(p.choices.begin(), p.choices.end(), value) == p.choices.end()) {
    std::string hint;
    if (const auto near = nearestName(value, p.choices)) hint = "did you mean '" + *near + "'?";
    fail(name, expectedText(p), hint);
  }
  return value;
}

SectionReader SectionReader::section(std::string_view name) const {
  const ParamSpec& p = spec(name);
  requireKind(p, ParamKind::Section, "section", keyPath(name));
  return SectionReader(child(name), *schema_, schema_->section(p.element_section), keyPath(name),
                       file_);
}

std::vector<SectionReader> SectionReader::list(std::string_view name) const {
  const ParamSpec& p = spec(name);
  requireKind(p, ParamKind::List, "list", keyPath(name));
  const YAML::Node n = child(name);
  if (!present(n)) return {};
  if (!n.IsSequence()) fail(name, expectedText(p));
  const SectionSpec& element = schema_->section(p.element_section);
  std::vector<SectionReader> out;
  out.reserve(n.size());
  for (std::size_t i = 0; i < n.size(); ++i) {
    out.emplace_back(n[i], *schema_, element, fmt::format("{}[{}]", keyPath(name), i), file_);
  }
  return out;
}

std::vector<std::pair<std::string, SectionReader>> SectionReader::map(std::string_view name) const {
  const ParamSpec& p = spec(name);
  requireKind(p, ParamKind::Map, "map", keyPath(name));
  const YAML::Node n = child(name);
  if (!present(n)) return {};
  if (!n.IsMap()) fail(name, expectedText(p));
  const SectionSpec& element = schema_->section(p.element_section);
  std::vector<std::pair<std::string, SectionReader>> out;
  std::map<std::string, int, std::less<>> seen_at;
  for (auto it = n.begin(); it != n.end(); ++it) {
    const YAML::Node key = it->first;  // a copy: `it->` is a temporary proxy
    if (!key.IsScalar() || key.Scalar().empty()) {
      throw InputError(locationAt(*file_, keyPath(name), key.Mark()), nodeText(key), "a name");
    }
    const std::string entry_path = keyPath(name) + "." + key.Scalar();
    const InputLocation at_key = locationAt(*file_, entry_path, key.Mark());
    if (const auto first = seen_at.find(key.Scalar()); first != seen_at.end()) {
      throw InputError(
          at_key, key.Scalar(),
          fmt::format("each name once (it is already given at line {})", first->second));
    }
    seen_at.emplace(key.Scalar(), at_key.line);
    out.emplace_back(key.Scalar(), SectionReader(it->second, *schema_, element, entry_path, file_));
  }
  return out;
}

// -----------------------------------------------------------------------------------------------
// Names.

std::size_t editDistance(std::string_view a, std::string_view b) {
  const auto lower = [](char c) {
    return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
  };
  std::vector<std::size_t> previous(b.size() + 1);
  std::vector<std::size_t> current(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) previous[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    current[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t substitution =
          previous[j - 1] + (lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1);
      current[j] = std::min({previous[j] + 1, current[j - 1] + 1, substitution});
    }
    std::swap(previous, current);
  }
  return previous[b.size()];
}

std::optional<std::string> nearestName(std::string_view word,
                                       const std::vector<std::string>& candidates) {
  const std::string* best = nullptr;
  std::size_t best_distance = 0;
  for (const std::string& c : candidates) {
    const std::size_t d = editDistance(word, c);
    if (best == nullptr || d < best_distance) {
      best = &c;
      best_distance = d;
    }
  }
  if (best == nullptr) return std::nullopt;
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  // Also refuse a "near" name that shares nothing with the word ("ab" -> "xy").
  if (best_distance > limit || best_distance >= std::max(word.size(), best->size())) {
    return std::nullopt;
  }
  return *best;
}

}  // namespace fdem
