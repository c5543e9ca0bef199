// The kinds of failure every fdem stage reports: bad input (exit 2), naming the file, the key
// path, the value and what was expected; a run stopped by a named physical cause (exit 3); and
// internal failure (exit 1).
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace fdem {

inline constexpr int kExitSuccess = 0;
inline constexpr int kExitInternalFailure = 1;
inline constexpr int kExitBadInput = 2;
// `fdem solve`: the run stopped early with a named physical cause (instability, energy created,
// a node or the impactor travelling too far in a step); the frames so far are kept, run.json says
// why. (`fdem run` uses 3 for "some case failed", of which this is one.)
inline constexpr int kExitRunStopped = 3;

// Where in an input file a value sits; line and column are 1-based, 0 when unknown.
struct InputLocation {
  std::string file;
  std::string key_path;  // e.g. "geometry.plies[1].thickness"
  int line = 0;
  int column = 0;
};

// A value quoted in a message is cut after this many characters: a 31 MB scalar must not become a
// 31 MB line on stderr.
inline constexpr std::size_t kMaxEchoedChars = 80;

// The offset of the first byte of `text` that does not belong to well-formed UTF-8 (RFC 3629: no
// overlong forms, no surrogates, nothing above U+10FFFF), or npos when all of it is well-formed.
std::size_t firstInvalidUtf8(std::string_view text);

// `value` as messages quote it: bytes that are not UTF-8 written as \xNN (so that the message
// itself is valid UTF-8 for terminals and JSON), and cut after `max_chars` characters with
// "... (N bytes)" so that the reader sees how long it was.
std::string echoedValue(std::string_view value, std::size_t max_chars = kMaxEchoedChars);

// Bad input: the user can fix it. what() reads
//   "scene.yaml:12:16: geometry.plies[1].thickness: got '-1 mm', expected a length > 0"
// with an optional hint ("did you mean 'thickness'?") on its own line.
class InputError : public std::runtime_error {
 public:
  InputError(InputLocation where, std::string value, std::string expected, std::string hint = {});
  // For errors that are about a file as a whole (missing, unreadable, malformed).
  InputError(std::string file, std::string message);

  // The value, expected text and hint are kept as given; what() quotes the value through
  // echoedValue() and bounds the other parts, so that no input makes a message unbounded.

  const InputLocation& where() const { return where_; }
  const std::string& value() const { return value_; }
  const std::string& expected() const { return expected_; }
  const std::string& hint() const { return hint_; }

 private:
  InputLocation where_;
  std::string value_;
  std::string expected_;
  std::string hint_;
};

// A failure of fdem itself or of a library it calls; not the user's input.
class InternalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace fdem
