// The checkpoint file: its header, its checksum, and the atomic write (checkpoint.hpp).
#include "fdem/solver/checkpoint.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "fdem/common/error.hpp"
#include "fdem/common/files.hpp"
#include "fdem/solver/simulation.hpp"

namespace fdem::solver {

namespace fs = std::filesystem;

// The plain state structs list every field in serializeState: a field added to one of them
// changes its size, and this reminds whoever adds it to list it there (and to bump
// kCheckpointFormat).
static_assert(sizeof(NodeState) == sizeof(std::int64_t) + 8 * sizeof(std::vector<double>),
              "NodeState changed: list the new field in its serializeState");
static_assert(sizeof(ElementState) == sizeof(std::int64_t) + 11 * sizeof(std::vector<double>),
              "ElementState changed: list the new field in its serializeState");
static_assert(sizeof(NodeIncidence) == 2 * sizeof(std::vector<double>),
              "NodeIncidence changed: list the new field in its serializeState");
static_assert(sizeof(JointState) == 20 * sizeof(std::vector<double>),
              "JointState changed: list the new field in its serializeState");

namespace {

constexpr char kMagic[8] = {'F', 'D', 'E', 'M', 'C', 'K', 'P', 'T'};
constexpr std::size_t kChecksumChars = 64;  // SHA-256 in hex, at the end of the file

void writeHeader(StateWriter& w, CheckpointInfo& info) {
  w.bytes().append(kMagic, sizeof(kMagic));
  w.io(info.format, info.identity.fdem_version, info.identity.scene_sha256,
       info.identity.mesh_sha256, info.time, info.steps, info.joints, info.couples, info.nodes);
}

// Checks the magic, the format and the checksum; reads the header and returns where the body
// starts.
CheckpointInfo readHeader(std::string_view bytes, const std::string& where,
                          std::string_view& body) {
  if (bytes.size() < sizeof(kMagic) + sizeof(std::uint32_t) + kChecksumChars ||
      std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0)
    throw InputError(where, "is not an fdem checkpoint (no FDEMCKPT header)");
  CheckpointInfo info;
  std::memcpy(&info.format, bytes.data() + sizeof(kMagic), sizeof(info.format));
  if (info.format != kCheckpointFormat)
    throw InputError(where, fmt::format("is a checkpoint of format {}; this fdem ({}) reads format "
                                        "{} only: restart it with the fdem that wrote it, or "
                                        "solve again",
                                        info.format, FDEM_VERSION, kCheckpointFormat));
  const std::string_view content = bytes.substr(0, bytes.size() - kChecksumChars);
  if (sha256Hex(std::string(content)) != bytes.substr(bytes.size() - kChecksumChars))
    throw InputError(where,
                     "is corrupt: its checksum does not match its content (a damaged or "
                     "truncated file)");
  StateReader r(content.substr(sizeof(kMagic) + sizeof(std::uint32_t)), where);
  r.io(info.identity.fdem_version, info.identity.scene_sha256, info.identity.mesh_sha256, info.time,
       info.steps, info.joints, info.couples, info.nodes);
  body = content.substr(content.size() - r.remaining());
  return info;
}

std::string readCheckpointBytes(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec))
    throw InputError(file.string(),
                     "no checkpoint there: restart needs a results folder of a "
                     "solve run with --checkpoint-every");
  // A checkpoint holds the whole state: no limit a real one reaches (1 TiB).
  return readInputFile(file, std::uint64_t{1} << 40, "the checkpoint");
}

void writeAll(int fd, const std::string& bytes, const fs::path& path) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw std::runtime_error(
          fmt::format("cannot write the checkpoint {}: {}", path.string(), std::strerror(errno)));
    done += static_cast<std::size_t>(n);
  }
}

}  // namespace

void StateReader::corrupt(const std::string& what) const {
  throw InputError(where_, "is corrupt or of another fdem build: " + what);
}

void StateReader::mismatch(std::string_view what, const std::string& stored,
                           const std::string& here) const {
  throw InputError(where_, fmt::format("was written for another model: {} is {} there, {} in the "
                                       "model of this scene and mesh",
                                       what, stored, here));
}

std::string StateReader::describeDouble(double v) {
  return fmt::format("{:.17g}", v);
}

std::string encodeCheckpoint(const CheckpointIdentity& identity, Simulation& sim,
                             RunDriverState* driver) {
  CheckpointInfo info;
  info.format = kCheckpointFormat;
  info.identity = identity;
  info.time = sim.time();
  info.steps = sim.steps();
  info.joints = sim.model().joints.count();
  info.couples = sim.couples();
  info.nodes = sim.model().nodes.count();
  StateWriter w;
  writeHeader(w, info);
  sim.serializeState(w);
  std::uint8_t has_driver = driver ? 1 : 0;
  w.io(has_driver);
  w.section("driver", [&](StateWriter& a) {
    if (driver) driver->serializeState(a);
  });
  std::string& bytes = w.bytes();
  bytes += sha256Hex(bytes);
  return std::move(bytes);
}

CheckpointInfo decodeCheckpoint(std::string_view bytes, const std::string& where,
                                const CheckpointIdentity& expected, Simulation& sim,
                                RunDriverState* driver) {
  std::string_view body;
  const CheckpointInfo info = readHeader(bytes, where, body);
  if (info.identity.scene_sha256 != expected.scene_sha256)
    throw InputError(where, fmt::format("was written for another scene file (sha256 {}, this "
                                        "scene's is {}): restart with the scene the run was "
                                        "started with, or solve again",
                                        info.identity.scene_sha256, expected.scene_sha256));
  if (info.identity.mesh_sha256 != expected.mesh_sha256)
    throw InputError(where, fmt::format("was written for another mesh file (sha256 {}, this "
                                        "mesh's is {}): restart with the mesh the run was "
                                        "started with, or solve again",
                                        info.identity.mesh_sha256, expected.mesh_sha256));
  if (sim.steps() != 0)
    throw std::logic_error("decodeCheckpoint: the simulation has been stepped already");
  StateReader r(body, where);
  sim.serializeState(r);
  std::uint8_t has_driver = 0;
  r.io(has_driver);
  if (driver && has_driver != 1)
    throw InputError(where, "holds no run driver's state (written by a test, not by fdem solve)");
  r.section("driver", [&](StateReader& a) {
    if (driver)
      driver->serializeState(a);
    else
      a.skipRest();  // a test loading only the simulation from fdem solve's checkpoint
  });
  if (r.remaining() != 0) r.corrupt("bytes after the last section");
  return info;
}

CheckpointInfo readCheckpointInfo(const fs::path& file) {
  const std::string bytes = readCheckpointBytes(file);
  std::string_view body;
  return readHeader(bytes, file.string(), body);
}

void writeCheckpoint(const fs::path& file, const CheckpointIdentity& identity, Simulation& sim,
                     RunDriverState* driver) {
  const std::string bytes = encodeCheckpoint(identity, sim, driver);
  const fs::path dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  const fs::path tmp = dir / (".tmp-" + file.filename().string());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw std::runtime_error(
        fmt::format("cannot write the checkpoint {}: {}", tmp.string(), std::strerror(errno)));
  try {
    writeAll(fd, bytes, tmp);
    if (::fsync(fd) != 0)
      throw std::runtime_error(
          fmt::format("cannot flush the checkpoint {}: {}", tmp.string(), std::strerror(errno)));
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  ::close(fd);
  fs::rename(tmp, file);
  // The rename itself must reach the disk, or a crash could leave the folder without either.
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
}

CheckpointInfo readCheckpoint(const fs::path& file, const CheckpointIdentity& expected,
                              Simulation& sim, RunDriverState* driver) {
  const std::string bytes = readCheckpointBytes(file);
  return decodeCheckpoint(bytes, file.string(), expected, sim, driver);
}

}  // namespace fdem::solver
