// Writing outputs so that a failed or killed run leaves nothing half-written: each file goes to a
// temporary name beside its final one and is renamed into place only when all are complete.
#pragma once

#include <filesystem>
#include <string>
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

// The whole content of a file (for input hashes); InputError naming the file if it cannot be read.
std::string readFileBytes(const std::filesystem::path& path);

// SHA-256 of bytes as lowercase hex (input hashes in run.json and the workflow manifest).
std::string sha256Hex(const std::string& bytes);

}  // namespace fdem
