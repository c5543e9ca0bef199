// The message formats of InputError (see error.hpp).
#include "fdem/common/error.hpp"

#include <string>
#include <utility>

namespace fdem {
namespace {

// "<file>:<line>:<col>: " (the position only when known), or "" without a file.
std::string locationPrefix(const InputLocation& where) {
  std::string out = where.file;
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
    out += where.key_path + ": ";
    if (value.empty()) {
      out += "missing; expected " + expected;
    } else {
      out += "got '" + value + "', expected " + expected;
    }
  } else if (value.empty()) {
    // A message about a place in the file rather than about one key (malformed YAML, say).
    out += expected;
  } else {
    out += "got '" + value + "', expected " + expected;
  }
  if (!hint.empty()) out += "\n  hint: " + hint;
  return out;
}

}  // namespace

InputError::InputError(InputLocation where, std::string value, std::string expected,
                       std::string hint)
    : std::runtime_error(formatInputError(where, value, expected, hint)),
      where_(std::move(where)),
      value_(std::move(value)),
      expected_(std::move(expected)),
      hint_(std::move(hint)) {}

InputError::InputError(std::string file, std::string message)
    : std::runtime_error(file.empty() ? message : file + ": " + message),
      where_{std::move(file), {}, 0, 0},
      expected_(std::move(message)) {}

}  // namespace fdem
