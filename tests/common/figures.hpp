// Figures that the docs quote, recorded by the tests that compute them (issue 15, "Figures in the
// docs come from the tests"). A test calls
//   fdem::testing::recordFigure("hertz.balance_error", e_worst, "ledger balance error");
// with the value it computes and asserts on; the figure goes, with the test's name, into
//   ${FDEM_FIGURES_DIR:-<build>/figures}/<test executable>.json
// (<build> is the folder above the executable's bin/). docs/verification.md marks each quoted
// figure (<!-- fig NAME FORMAT -->value<!-- /fig -->) and tests/docs/figures.py checks the marks
// against these files (ctest docs_figures_match) or rewrites them (--update).
//
// Header-only, so that a test executable needs nothing more in its link (tests/CMakeLists.txt
// builds each tests/*/test_*.cpp alone).
//
// One file per executable, but ctest runs each discovered test of an executable as its own
// process, and two of them may run at once (ctest -j): the read-merge-write is done under an
// exclusive flock on a lock file beside the results, and the new file replaces the old by
// rename, so a reader never sees half a file.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>

namespace fdem::testing {

namespace figures_detail {

// Names are dotted identifiers (they appear in the docs' markers and in the JSON unescaped).
inline bool validName(const std::string& name) {
  if (name.empty()) return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

inline std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
      out += buffer;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// One figure as one line of the file's "figures" list; the file is written only by this header,
// so reading it back needs no JSON parser: each figure line starts with {"name": "<name>".
inline std::string figureLine(const std::string& name, double value, const std::string& unit,
                              const std::string& test) {
  char number[32];
  // %.17g round-trips a double; JSON has no NaN or infinity: null, which the check reports.
  if (std::isfinite(value))
    std::snprintf(number, sizeof number, "%.17g", value);
  else
    std::snprintf(number, sizeof number, "null");
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  char when[32];
  std::snprintf(when, sizeof when, "%.3f", now);
  return "{\"name\": " + jsonString(name) + ", \"value\": " + number +
         ", \"unit\": " + jsonString(unit) + ", \"test\": " + jsonString(test) +
         ", \"recorded\": " + when + "}";
}

inline std::string currentTestName() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  if (info == nullptr) return "";
  return std::string(info->test_suite_name()) + "." + info->name();
}

inline std::filesystem::path executable() {
  std::error_code error;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", error);
  return error ? std::filesystem::path("unknown") : exe;
}

inline std::filesystem::path figuresDirectory() {
  if (const char* dir = std::getenv("FDEM_FIGURES_DIR"); dir != nullptr && *dir != '\0') return dir;
  return executable().parent_path().parent_path() / "figures";
}

// Holds an exclusive lock on a file while in scope.
class FileLock {
 public:
  explicit FileLock(const std::filesystem::path& path)
      : fd_(::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644)) {
    if (fd_ >= 0 && ::flock(fd_, LOCK_EX) != 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~FileLock() {
    if (fd_ >= 0) ::close(fd_);  // closing releases the lock
  }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  bool held() const { return fd_ >= 0; }

 private:
  int fd_;
};

}  // namespace figures_detail

// Records one figure: replaces the figure of that name in this executable's results file (or
// adds it). A figure that cannot be written fails the calling test: the docs check would then
// compare against a stale value.
inline void recordFigure(const std::string& name, double value, const std::string& unit = "") {
  namespace fs = std::filesystem;
  using namespace figures_detail;
  if (!validName(name)) {
    ADD_FAILURE() << "figure name '" << name << "': letters, digits, '.', '_' and '-' only";
    return;
  }
  const fs::path dir = figuresDirectory();
  std::error_code error;
  fs::create_directories(dir, error);
  const std::string stem = executable().filename().string();
  const fs::path file = dir / (stem + ".json");
  const FileLock lock(dir / (stem + ".json.lock"));
  if (!lock.held()) {
    ADD_FAILURE() << "figure " << name << ": cannot lock " << file;
    return;
  }
  // Every other figure's line, by name (sorted: the file does not change with the tests' order).
  std::map<std::string, std::string> lines;
  {
    std::ifstream in(file);
    const std::string prefix = "{\"name\": \"";
    for (std::string line; std::getline(in, line);) {
      const auto start = line.find(prefix);
      if (start == std::string::npos) continue;
      const auto begin = start + prefix.size();
      const auto end = line.find('"', begin);
      if (end == std::string::npos) continue;
      std::string body = line.substr(start);
      if (!body.empty() && body.back() == ',') body.pop_back();
      lines[line.substr(begin, end - begin)] = body;
    }
  }
  lines[name] = figureLine(name, value, unit, currentTestName());
  std::ostringstream text;
  text << "{\n\"executable\": " << jsonString(stem) << ",\n\"figures\": [\n";
  for (auto it = lines.begin(); it != lines.end(); ++it)
    text << it->second << (std::next(it) == lines.end() ? "\n" : ",\n");
  text << "]\n}\n";
  const fs::path temp = dir / (stem + ".json.tmp." + std::to_string(::getpid()));
  {
    std::ofstream out(temp, std::ios::trunc);
    out << text.str();
    out.close();
    if (!out) {
      ADD_FAILURE() << "figure " << name << ": cannot write " << temp;
      fs::remove(temp, error);
      return;
    }
  }
  fs::rename(temp, file, error);
  if (error) {
    ADD_FAILURE() << "figure " << name << ": cannot replace " << file << ": " << error.message();
    fs::remove(temp, error);
  }
}

}  // namespace fdem::testing
