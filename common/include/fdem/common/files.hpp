// Writing outputs so that a failed or killed run leaves nothing half-written: each file goes to a
// temporary name beside its final one and is renamed into place only when all are complete; and
// reading inputs so that no path (a FIFO, /dev/zero, a huge file) can block or exhaust memory.
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace fdem {

class StagedOutputs {
 public:
  explicit StagedOutputs(std::filesystem::path dir);
  ~StagedOutputs();  // removes every temporary not committed
  StagedOutputs(const StagedOutputs&) = delete;
  StagedOutputs& operator=(const StagedOutputs&) = delete;

  // The temporary path to write `name` to (the directory is created on first use).
  std::filesystem::path stage(const std::string& name);
  // Renames every staged file to its final name; returns the final paths.
  std::vector<std::filesystem::path> commit();
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> staged_;  // temp, final
  bool created_dir_ = false;
  bool committed_ = false;
};

// Writes text to path through a temporary file and a rename.
void writeFileAtomically(const std::filesystem::path& path, const std::string& contents);

// The whole content of a regular file (for input hashes); InputError naming the file if it cannot
// be read or is not a regular file (a FIFO would block, a device never end).
std::string readFileBytes(const std::filesystem::path& path);

// Refuses, before anything is read, a path that is missing, not a regular file (a directory, a
// FIFO, a device, a socket) or larger than max_bytes: an InputError naming the file, `what` it
// was read as ("the file", "the mesh") and the limit. Returns the size in bytes.
std::uint64_t requireRegularFile(const std::filesystem::path& path, std::uint64_t max_bytes,
                                 std::string_view what = "the file");

// The whole content of a regular file of at most max_bytes, with the checks of
// requireRegularFile made on the opened file itself (so that the file cannot be swapped for a
// FIFO between the check and the read), and a file growing past the limit while read refused.
std::string readInputFile(const std::filesystem::path& path, std::uint64_t max_bytes,
                          std::string_view what = "the file");

// "16 MiB", "4 GiB", "1000 bytes": a size limit as messages and docs state it.
std::string formatByteSize(std::uint64_t bytes);

// SHA-256 of bytes as lowercase hex (input hashes in run.json and the workflow manifest).
std::string sha256Hex(const std::string& bytes);

}  // namespace fdem
