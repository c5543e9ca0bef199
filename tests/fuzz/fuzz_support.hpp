// What every fuzz target and its replay share: the verdict on one input, and scratch files for
// the readers that take a path. A reader may end in a clean result or an InputError (bad input,
// exit 2); any other exception is an internal failure on some input (exit 1), i.e. a finding, and
// aborts so that libFuzzer keeps the input as a crasher and the replay's ctest case fails.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "fdem/common/error.hpp"

namespace fdem::fuzz {

// The input being replayed (replay_main.cpp sets it), so that a failure names its file.
inline const char* current_input = nullptr;

[[noreturn]] inline void internalFailure(const char* kind, const char* what) {
  std::fprintf(stderr, "fuzz: internal failure (%s escaped the reader): %s\n", kind, what);
  if (current_input) std::fprintf(stderr, "fuzz: input %s\n", current_input);
  std::abort();
}

// Runs one reader on one input. An InputError is a correct answer to bad input; the
// catch-alls turn every other outcome (std::exception, gmsh's std::string, anything) into an
// abort with the message.
template <class Reader>
void expectCleanOrInputError(Reader&& read) noexcept {
  try {
    read();
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    internalFailure("std::exception", e.what());
  } catch (const std::string& e) {
    internalFailure("std::string", e.c_str());
  } catch (...) {
    internalFailure("unknown exception", "");
  }
}

// A file of this process for the input of readers that take a path (gmsh, VTK), in /dev/shm
// when it exists: written at every execution, it should not touch a disk. The pid keeps parallel
// fuzzers and replays (ctest -j) apart.
inline std::filesystem::path scratchFile(std::string_view stem, std::string_view extension) {
  std::error_code ec;
  const std::filesystem::path dir = std::filesystem::is_directory("/dev/shm", ec)
                                        ? std::filesystem::path("/dev/shm")
                                        : std::filesystem::temp_directory_path();
  return dir / ("fdem-fuzz-" + std::string(stem) + "-" + std::to_string(::getpid()) +
                std::string(extension));
}

inline void writeScratch(const std::filesystem::path& path, const std::uint8_t* data,
                         std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  // Not a finding about the reader: the machine cannot run the target.
  if (!out) internalFailure("setup", ("cannot write the scratch file " + path.string()).c_str());
}

// Removes the scratch file at exit, so that fuzzing leaves nothing in /dev/shm.
class ScratchFile {
 public:
  ScratchFile(std::string_view stem, std::string_view extension)
      : path_(scratchFile(stem, extension)) {}
  ~ScratchFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;
  const std::filesystem::path& write(const std::uint8_t* data, std::size_t size) const {
    writeScratch(path_, data, size);
    return path_;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace fdem::fuzz
