// Quantity parsing: "<number> [unit expression]" to SI, with the dimension carried along.
#include "fdem/common/units.hpp"

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "fdem/common/error.hpp"   // echoedValue: messages quote the text bounded
#include "fdem/common/params.hpp"  // editDistance, nearestName for the unknown-unit hint

namespace fdem {
namespace {

// ---------------------------------------------------------------------------------------------
// The unit table: every accepted spelling with its SI factor and dimension.

struct Unit {
  std::string name;
  double factor;  // SI value of one unit
  Dimension dimension;
};

struct Prefix {
  std::string_view symbol;
  double factor;
};

// Micro is accepted as 'u', as the micro sign U+00B5 and as the Greek mu U+03BC.
constexpr std::array<Prefix, 9> kPrefixes{{{"n", 1e-9},
                                           {"u", 1e-6},
                                           {"\xC2\xB5", 1e-6},
                                           {"\xCE\xBC", 1e-6},
                                           {"m", 1e-3},
                                           {"c", 1e-2},
                                           {"k", 1e3},
                                           {"M", 1e6},
                                           {"G", 1e9}}};

// Adds the unit and its prefixed forms; `prefixes` lists the allowed prefix symbols ("u" stands
// for all three spellings of micro).
void addUnit(std::vector<Unit>& table, std::string_view name, double factor, Dimension d,
             std::initializer_list<std::string_view> prefixes = {}) {
  table.push_back({std::string(name), factor, d});
  for (std::string_view allowed : prefixes) {
    for (const Prefix& p : kPrefixes) {
      const bool micro = allowed == "u" && p.factor == 1e-6;
      if (p.symbol == allowed || micro) {
        table.push_back({std::string(p.symbol) + std::string(name), p.factor * factor, d});
      }
    }
  }
}

const std::vector<Unit>& unitTable() {
  static const std::vector<Unit> table = [] {
    std::vector<Unit> t;
    addUnit(t, "m", 1.0, dim::kLength, {"k", "c", "m", "u", "n"});
    addUnit(t, "g", 1e-3, dim::kMass, {"k", "m", "u"});
    addUnit(t, "t", 1e3, dim::kMass);
    addUnit(t, "s", 1.0, dim::kTime, {"m", "u", "n"});
    addUnit(t, "min", 60.0, dim::kTime);
    addUnit(t, "h", 3600.0, dim::kTime);
    addUnit(t, "Hz", 1.0, dim::kFrequency, {"k", "M", "G"});
    addUnit(t, "N", 1.0, dim::kForce, {"k", "M", "m"});
    addUnit(t, "Pa", 1.0, dim::kStress, {"k", "M", "G"});
    addUnit(t, "J", 1.0, dim::kEnergy, {"k", "M", "m"});
    addUnit(t, "W", 1.0, dim::kEnergy / dim::kTime, {"k", "M", "m"});
    addUnit(t, "rad", 1.0, dim::kAngle, {"m"});
    addUnit(t, "deg", std::numbers::pi / 180.0, dim::kAngle);
    addUnit(t, "\xC2\xB0", std::numbers::pi / 180.0, dim::kAngle);  // °
    addUnit(t, "%", 0.01, dim::kNone);
    return t;
  }();
  return table;
}

const Unit* findUnit(std::string_view name) {
  for (const Unit& u : unitTable()) {
    if (u.name == name) return &u;
  }
  return nullptr;
}

// "did you mean 'GPa'?" style list of the nearest spellings, or "" when none is near.
std::string closeUnits(std::string_view word) {
  std::vector<std::string> names;
  for (const Unit& u : unitTable()) names.push_back(u.name);
  const std::optional<std::string> best = nearestName(word, names);
  if (!best) return {};
  const std::size_t distance = editDistance(word, *best);
  std::vector<std::string> close;
  for (const std::string& n : names) {
    if (editDistance(word, n) == distance && close.size() < 4) close.push_back("'" + n + "'");
  }
  std::string out = "; did you mean ";
  for (std::size_t i = 0; i < close.size(); ++i) {
    if (i > 0) out += (i + 1 == close.size()) ? " or " : ", ";
    out += close[i];
  }
  return out + "?";
}

// ---------------------------------------------------------------------------------------------
// Dimension names.

struct NamedDimension {
  Dimension dimension;
  std::string_view name;  // "length (m)"
};

constexpr std::array<NamedDimension, 13> kNamedDimensions{{
    {dim::kLength, "length (m)"},
    {dim::kMass, "mass (kg)"},
    {dim::kTime, "time (s)"},
    {dim::kAngle, "angle (rad)"},
    {dim::kArea, "area (m2)"},
    {dim::kVelocity, "velocity (m/s)"},
    {dim::kAcceleration, "acceleration (m/s2)"},
    {dim::kFrequency, "frequency (1/s)"},
    {dim::kForce, "force (N)"},
    {dim::kStress, "stress (Pa)"},
    {dim::kEnergy, "energy (J)"},
    {dim::kEnergyPerArea, "fracture energy (J/m2)"},
    {dim::kDensity, "density (kg/m3)"},
}};

std::optional<std::string_view> namedDimension(const Dimension& d) {
  for (const NamedDimension& n : kNamedDimensions) {
    if (n.dimension == d) return n.name;
  }
  return std::nullopt;
}

// "m^2 kg s^-1": the base units with their exponents.
std::string exponentForm(const Dimension& d) {
  std::string out;
  const auto add = [&out](int exponent, std::string_view symbol) {
    if (exponent == 0) return;
    if (!out.empty()) out += ' ';
    out += symbol;
    if (exponent != 1) {
      out += '^';
      out += std::to_string(exponent);
    }
  };
  add(d.length, "m");
  add(d.mass, "kg");
  add(d.time, "s");
  add(d.angle, "rad");
  return out;
}

// The dimension with an article, for sentences: "a length (m)", "an angle (rad)".
std::string withArticle(const Dimension& d) {
  if (d.isDimensionless()) return "a plain number";
  if (const auto name = namedDimension(d)) {
    const char first = (*name)[0];
    const bool vowel = first == 'a' || first == 'e' || first == 'i' || first == 'o' || first == 'u';
    return std::string(vowel ? "an " : "a ") + std::string(*name);
  }
  return "a quantity in " + exponentForm(d);
}

// The SI unit of a dimension as written in messages: "m", "Pa", "kg/m3", "m^2 kg".
std::string siUnit(const Dimension& d) {
  if (d.isDimensionless()) return {};
  if (const auto name = namedDimension(d)) {
    const std::size_t open = name->find('(');
    return std::string(name->substr(open + 1, name->size() - open - 2));
  }
  return exponentForm(d);
}

// ---------------------------------------------------------------------------------------------
// The parser.

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}
bool isDigit(char c) {
  return c >= '0' && c <= '9';
}
bool isLetter(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
  return s;
}

// Length of the UTF-8 letter-like character at s[i] that may be part of a unit name (µ, μ), or 0.
std::size_t multiByteUnitLetter(std::string_view s, std::size_t i) {
  if (i + 1 >= s.size()) return 0;
  const auto b0 = static_cast<unsigned char>(s[i]);
  const auto b1 = static_cast<unsigned char>(s[i + 1]);
  if (b0 == 0xC2 && b1 == 0xB5) return 2;  // µ micro sign
  if (b0 == 0xCE && b1 == 0xBC) return 2;  // μ Greek small mu
  return 0;
}

bool startsWith(std::string_view s, std::size_t i, std::string_view prefix) {
  return s.substr(i, prefix.size()) == prefix;
}

struct Parsed {
  double value = 0.0;
  Dimension dimension;
  bool has_unit = false;
};

class QuantityParser {
 public:
  explicit QuantityParser(std::string_view text) : text_(trim(text)) {}

  Parsed parse() {
    if (text_.empty()) {
      throw UnitError("empty value; expected a number with an optional unit, such as '4.76 mm'");
    }
    Parsed out;
    out.value = parseNumber();
    skipSpace();
    if (pos_ < text_.size()) {
      parseUnitExpression();
      out.has_unit = true;
      out.value *= factor_;
      out.dimension = dimension_;
    }
    if (!std::isfinite(out.value)) fail("the value is out of range");
    return out;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw UnitError(what + " in '" + echoedValue(text_) + "'");
  }

  void skipSpace() {
    while (pos_ < text_.size() && isSpace(text_[pos_])) ++pos_;
  }

  double parseNumber() {
    bool negative = false;
    if (text_[pos_] == '+' || text_[pos_] == '-') {
      negative = text_[pos_] == '-';
      ++pos_;
    }
    const bool digit_first = pos_ < text_.size() && isDigit(text_[pos_]);
    const bool dot_first =
        pos_ + 1 < text_.size() && text_[pos_] == '.' && isDigit(text_[pos_ + 1]);
    if (!digit_first && !dot_first) {
      throw UnitError("'" + echoedValue(text_) +
                      "' does not start with a number; expected e.g. '4.76 mm' or '72 GPa'");
    }
    double value = 0.0;
    const char* begin = text_.data() + pos_;
    const char* end = text_.data() + text_.size();
    const auto [ptr, ec] = std::from_chars(begin, end, value, std::chars_format::general);
    if (ec == std::errc::result_out_of_range) fail("the number is out of range");
    if (ec != std::errc()) fail("malformed number");
    pos_ += static_cast<std::size_t>(ptr - begin);
    // "1,52 mm": a decimal comma, which would otherwise read as an unknown unit ','.
    if (pos_ + 1 < text_.size() && text_[pos_] == ',' && isDigit(text_[pos_ + 1])) {
      std::string pointed(text_);
      pointed[pos_] = '.';
      throw UnitError("a decimal comma in '" + echoedValue(text_) +
                      "': use a decimal point: " + echoedValue(pointed));
    }
    return negative ? -value : value;
  }

  // product ['/' product]; the numerator may be empty ("/s") or the literal 1 ("1/s").
  void parseUnitExpression() {
    bool in_denominator = false;
    bool expect_unit = true;  // after an operator or at the start
    bool after_operator = false;
    // A literal 1 as the whole numerator: "50 1/s".
    if (text_[pos_] == '1') {
      std::size_t j = pos_ + 1;
      while (j < text_.size() && isSpace(text_[j])) ++j;
      if (j < text_.size() && text_[j] == '/') pos_ = j;
    }
    bool first = true;
    while (true) {
      const std::size_t before_space = pos_;
      skipSpace();
      if (pos_ >= text_.size()) break;
      const bool spaced = pos_ != before_space;
      const char c = text_[pos_];
      if (c == '/') {
        if (in_denominator) fail("more than one '/'");
        if (after_operator) fail("'/' right after another operator");
        in_denominator = true;
        expect_unit = true;
        after_operator = true;
        ++pos_;
        first = false;
        continue;
      }
      const std::size_t separator = separatorLength();
      if (separator > 0) {
        if (expect_unit && first) {
          fail("unexpected '" + echoedValue(text_.substr(pos_)) + "' after the number");
        }
        if (expect_unit) fail("unexpected '" + echoedValue(text_.substr(pos_, separator)) + "'");
        pos_ += separator;
        expect_unit = true;
        after_operator = true;
        continue;
      }
      if (isUnitStart()) {
        // Units follow one another only through an operator or a space ("N m").
        if (!expect_unit && !spaced) {
          fail("unexpected '" + echoedValue(text_.substr(pos_)) + "'");
        }
        parseFactor(in_denominator);
        expect_unit = false;
        after_operator = false;
        first = false;
        continue;
      }
      if (first) fail("unexpected '" + echoedValue(text_.substr(pos_)) + "' after the number");
      fail("unexpected '" + echoedValue(text_.substr(pos_)) + "'");
    }
    if (expect_unit) fail("a unit is missing after the last operator");
  }

  std::size_t separatorLength() const {
    const char c = text_[pos_];
    if (c == '*' || c == '.') return 1;
    if (startsWith(text_, pos_, "\xC2\xB7")) return 2;  // · middle dot
    return 0;
  }

  bool isUnitStart() const {
    const char c = text_[pos_];
    return isLetter(c) || c == '%' || multiByteUnitLetter(text_, pos_) > 0 ||
           startsWith(text_, pos_, "\xC2\xB0");
  }

  void parseFactor(bool in_denominator) {
    const std::size_t start = pos_;
    if (text_[pos_] == '%') {
      ++pos_;
    } else if (startsWith(text_, pos_, "\xC2\xB0")) {
      pos_ += 2;
    } else {
      while (pos_ < text_.size()) {
        if (isLetter(text_[pos_])) {
          ++pos_;
        } else if (const std::size_t n = multiByteUnitLetter(text_, pos_); n > 0) {
          pos_ += n;
        } else {
          break;
        }
      }
    }
    const std::string_view name = text_.substr(start, pos_ - start);
    const Unit* unit = findUnit(name);
    if (unit == nullptr) {
      throw UnitError("unknown unit '" + echoedValue(name) + "' in '" + echoedValue(text_) + "'" +
                      closeUnits(name));
    }
    int exponent = parseExponent();
    if (in_denominator) exponent = -exponent;
    factor_ *= std::pow(unit->factor, exponent);
    dimension_ = dimension_ * unit->dimension.pow(exponent);
  }

  // Optional integer exponent after a unit name: "2", "^2", "-1", "^-1", "²", "³".
  int parseExponent() {
    if (startsWith(text_, pos_, "\xC2\xB2")) {
      pos_ += 2;
      return 2;
    }
    if (startsWith(text_, pos_, "\xC2\xB3")) {
      pos_ += 2;
      return 3;
    }
    const bool caret = pos_ < text_.size() && text_[pos_] == '^';
    std::size_t j = caret ? pos_ + 1 : pos_;
    int sign = 1;
    if (j < text_.size() && (text_[j] == '-' || text_[j] == '+')) {
      sign = text_[j] == '-' ? -1 : 1;
      ++j;
    }
    if (j >= text_.size() || !isDigit(text_[j])) {
      if (caret) fail("'^' must be followed by an integer exponent");
      return 1;  // no exponent; a lone sign is left for the caller to reject
    }
    int exponent = 0;
    while (j < text_.size() && isDigit(text_[j])) {
      exponent = exponent * 10 + (text_[j] - '0');
      if (exponent > 99) fail("exponent too large");
      ++j;
    }
    if (exponent == 0) fail("exponent 0");
    pos_ = j;
    return sign * exponent;
  }

  std::string_view text_;
  std::size_t pos_ = 0;
  double factor_ = 1.0;
  Dimension dimension_{};
};

}  // namespace

std::string describeDimension(const Dimension& d) {
  if (d.isDimensionless()) return "a plain number";
  if (const auto name = namedDimension(d)) return std::string(*name);
  return exponentForm(d);
}

Quantity parseQuantity(std::string_view text) {
  const Parsed p = QuantityParser(text).parse();
  return {p.value, p.dimension};
}

double parseQuantityAs(std::string_view text, const Dimension& expected) {
  const Parsed p = QuantityParser(text).parse();
  if (!p.has_unit) {
    if (expected.angle != 0 && p.value != 0.0) {
      if (expected == dim::kAngle)
        throw UnitError("an angle needs a unit ('30 deg' or '0.52 rad')");
      throw UnitError("'" + echoedValue(trim(text)) + "' needs a unit: expected " +
                      withArticle(expected));
    }
    return p.value;  // a bare number is SI
  }
  if (p.dimension != expected) {
    throw UnitError("'" + echoedValue(trim(text)) + "' is " + withArticle(p.dimension) +
                    ", expected " + withArticle(expected));
  }
  return p.value;
}

std::string formatQuantity(double value, const Dimension& d) {
  struct Scale {
    double factor;
    std::string_view unit;
  };
  // The largest unit not above the value; zero and non-finite values in the SI unit.
  const auto pick = [value](std::initializer_list<Scale> scales) {
    const double magnitude = std::fabs(value);
    const Scale* chosen = scales.end() - 1;
    for (const Scale& s : scales) {
      if (magnitude == 0.0 || !std::isfinite(magnitude) ? s.factor == 1.0
                                                        : magnitude >= s.factor * (1.0 - 1e-12)) {
        chosen = &s;
        break;
      }
    }
    return fmt::format("{:g} {}", value / chosen->factor, chosen->unit);
  };
  if (d == dim::kLength) return pick({{1.0, "m"}, {1e-3, "mm"}, {1e-6, "um"}});
  if (d == dim::kTime) return pick({{1.0, "s"}, {1e-3, "ms"}, {1e-6, "us"}, {1e-9, "ns"}});
  if (d == dim::kStress) return pick({{1e9, "GPa"}, {1e6, "MPa"}, {1e3, "kPa"}, {1.0, "Pa"}});
  const std::string unit = siUnit(d);
  if (unit.empty()) return fmt::format("{:g}", value);
  return fmt::format("{:g} {}", value, unit);
}

}  // namespace fdem
