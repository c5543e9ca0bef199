// The message formats of InputError (see error.hpp), and the one place that bounds and escapes
// what a message quotes from the input.
#include "fdem/common/error.hpp"

#include <cstdint>
#include <string>
#include <utility>

namespace fdem {
namespace {

// The expected text and the hint are written by fdem but may quote the input (a unit parser's
// message repeats the value): a backstop far above any message fdem writes itself.
constexpr std::size_t kMaxMessagePartChars = 2000;

// The length of the well-formed UTF-8 sequence starting at text[i], or 0 if there is none.
std::size_t utf8SequenceLength(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<std::uint8_t>(text[k]); };
  const std::uint8_t b0 = byte(i);
  if (b0 < 0x80) return 1;
  std::size_t length = 0;
  std::uint8_t lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
  if (b0 >= 0xC2 && b0 <= 0xDF) {
    length = 2;
  } else if (b0 >= 0xE0 && b0 <= 0xEF) {
    length = 3;
    if (b0 == 0xE0) lo = 0xA0;  // overlong below U+0800
    if (b0 == 0xED) hi = 0x9F;  // UTF-16 surrogates U+D800..U+DFFF
  } else if (b0 >= 0xF0 && b0 <= 0xF4) {
    length = 4;
    if (b0 == 0xF0) lo = 0x90;  // overlong below U+10000
    if (b0 == 0xF4) hi = 0x8F;  // above U+10FFFF
  } else {
    return 0;  // a continuation byte, an overlong lead (C0, C1) or F5..FF
  }
  if (i + length > text.size()) return 0;
  if (byte(i + 1) < lo || byte(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < length; ++k) {
    if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
  }
  return length;
}

// A part of a message (file name, key path, expectation, hint) escaped and bounded like a value,
// only with a far larger bound: the key path holds a user's key, the file name an argument.
std::string bounded(std::string_view part) {
  return echoedValue(part, kMaxMessagePartChars);
}

// "<file>:<line>:<col>: " (the position only when known), or "" without a file.
std::string locationPrefix(const InputLocation& where) {
  std::string out = bounded(where.file);
  if (where.line > 0) {
    // append() rather than operator+ on temporaries: GCC 12 warns falsely (-Wrestrict) on the
    // latter.
    out.append(":").append(std::to_string(where.line));
    if (where.column > 0) out.append(":").append(std::to_string(where.column));
  }
  if (!out.empty()) out += ": ";
  return out;
}

std::string formatInputError(const InputLocation& where, const std::string& value,
                             const std::string& expected, const std::string& hint) {
  std::string out = locationPrefix(where);
  if (!where.key_path.empty()) {
    out += bounded(where.key_path) + ": ";
    if (value.empty()) {
      out += "missing; expected " + bounded(expected);
    } else {
      out += "got '" + echoedValue(value) + "', expected " + bounded(expected);
    }
  } else if (value.empty()) {
    // A message about a place in the file rather than about one key (malformed YAML, say).
    out += bounded(expected);
  } else {
    out += "got '" + echoedValue(value) + "', expected " + bounded(expected);
  }
  if (!hint.empty()) out += "\n  hint: " + bounded(hint);
  return out;
}

}  // namespace

std::size_t firstInvalidUtf8(std::string_view text) {
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = utf8SequenceLength(text, i);
    if (n == 0) return i;
    i += n;
  }
  return std::string_view::npos;
}

std::string echoedValue(std::string_view value, std::size_t max_chars) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  std::size_t chars = 0;
  std::size_t i = 0;
  while (i < value.size() && chars < max_chars) {
    const std::size_t n = utf8SequenceLength(value, i);
    if (n == 0) {
      const auto b = static_cast<std::uint8_t>(value[i]);
      out += "\\x";
      out += kHex[b >> 4];
      out += kHex[b & 0xF];
      ++i;
    } else {
      out.append(value.substr(i, n));
      i += n;
    }
    ++chars;
  }
  if (i < value.size()) {
    out += "\xE2\x80\xA6 (";  // ellipsis
    out += std::to_string(value.size());
    out += " bytes)";
  }
  return out;
}

InputError::InputError(InputLocation where, std::string value, std::string expected,
                       std::string hint)
    : std::runtime_error(formatInputError(where, value, expected, hint)),
      where_(std::move(where)),
      value_(std::move(value)),
      expected_(std::move(expected)),
      hint_(std::move(hint)) {}

InputError::InputError(std::string file, std::string message)
    : std::runtime_error(file.empty() ? bounded(message) : bounded(file) + ": " + bounded(message)),
      where_{std::move(file), {}, 0, 0},
      expected_(std::move(message)) {}

}  // namespace fdem
