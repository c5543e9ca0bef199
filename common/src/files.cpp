// Staged outputs (temporary name, then rename) and the SHA-256 of input files.
#include "fdem/common/files.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>
#include <utility>

#include "fdem/common/error.hpp"

namespace fdem {
namespace fs = std::filesystem;

namespace {

// ".tmp-<pid>.name" beside the final path: the extension stays last because writers such as
// gmsh choose the file format by it.
fs::path temporaryFor(const fs::path& final_path) {
  return final_path.parent_path() /
         fmt::format(".tmp-{}.{}", static_cast<long>(::getpid()), final_path.filename().string());
}

}  // namespace

StagedOutputs::StagedOutputs(fs::path dir) : dir_(std::move(dir)) {}

StagedOutputs::~StagedOutputs() {
  std::error_code ec;
  for (const auto& [temp, final_path] : staged_) fs::remove(temp, ec);
  if (!committed_ && created_dir_ && fs::is_directory(dir_, ec) && fs::is_empty(dir_, ec)) {
    fs::remove(dir_, ec);
  }
}

fs::path StagedOutputs::stage(const std::string& name) {
  const fs::path relative(name);
  if (name.empty() || relative.is_absolute() || !relative.has_filename()) {
    throw InternalError("cannot stage the output name '" + name + "'");
  }
  for (const fs::path& part : relative) {
    if (part == "..") throw InternalError("output name '" + name + "' leaves its directory");
  }
  const fs::path final_path = dir_ / relative;
  for (const auto& [temp, staged_final] : staged_) {
    if (staged_final == final_path) return temp;
  }
  std::error_code ec;
  if (!fs::exists(dir_, ec)) {
    if (fs::create_directories(dir_, ec)) created_dir_ = true;
    if (ec) {
      throw InternalError(
          fmt::format("cannot create the output directory {}: {}", dir_.string(), ec.message()));
    }
  }
  if (const fs::path parent = final_path.parent_path(); parent != dir_) {
    fs::create_directories(parent, ec);
    if (ec) {
      throw InternalError(
          fmt::format("cannot create the directory {}: {}", parent.string(), ec.message()));
    }
  }
  fs::path temp = temporaryFor(final_path);
  staged_.emplace_back(temp, final_path);
  return temp;
}

std::vector<fs::path> StagedOutputs::commit() {
  // Every staged file must be complete before any is moved into place.
  for (const auto& [temp, final_path] : staged_) {
    std::error_code ec;
    if (!fs::is_regular_file(temp, ec)) {
      throw InternalError(fmt::format("the staged output {} was never written (expected {})",
                                      final_path.string(), temp.string()));
    }
  }
  std::vector<fs::path> done;
  done.reserve(staged_.size());
  while (!staged_.empty()) {
    const auto [temp, final_path] = staged_.front();
    std::error_code ec;
    fs::rename(temp, final_path, ec);
    if (ec) {
      throw InternalError(fmt::format("cannot move {} to {}: {}", temp.string(),
                                      final_path.string(), ec.message()));
    }
    staged_.erase(staged_.begin());
    done.push_back(final_path);
  }
  committed_ = true;
  return done;
}

void writeFileAtomically(const fs::path& path, const std::string& contents) {
  const fs::path temp = temporaryFor(path);
  const auto failure = [&](const std::string& why) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    return InternalError(fmt::format("cannot write {}: {}", path.string(), why));
  };
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw failure(std::strerror(errno));
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) throw failure(std::strerror(errno));
  }
  std::error_code ec;
  fs::rename(temp, path, ec);
  if (ec) throw failure(ec.message());
}

// -----------------------------------------------------------------------------------------------
// SHA-256 (FIPS 180-4).

namespace {

constexpr std::array<std::uint32_t, 64> kRoundConstants{
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
    0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
    0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
    0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
    0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
    0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
    0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
    0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};

constexpr std::uint32_t rotr(std::uint32_t x, int n) {
  return (x >> n) | (x << (32 - n));
}

void compressBlock(std::array<std::uint32_t, 8>& h, const unsigned char* block) {
  std::array<std::uint32_t, 64> w{};
  for (std::size_t i = 0; i < 16; ++i) {
    w[i] = (std::uint32_t{block[4 * i]} << 24) | (std::uint32_t{block[4 * i + 1]} << 16) |
           (std::uint32_t{block[4 * i + 2]} << 8) | std::uint32_t{block[4 * i + 3]};
  }
  for (std::size_t i = 16; i < 64; ++i) {
    const std::uint32_t s0 = rotr(w[i - 15], 7) ^ rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
    const std::uint32_t s1 = rotr(w[i - 2], 17) ^ rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
    w[i] = w[i - 16] + s0 + w[i - 7] + s1;
  }
  std::uint32_t a = h[0], b = h[1], c = h[2], d = h[3], e = h[4], f = h[5], g = h[6], k = h[7];
  for (std::size_t i = 0; i < 64; ++i) {
    const std::uint32_t sum1 = rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25);
    const std::uint32_t choose = (e & f) ^ (~e & g);
    const std::uint32_t t1 = k + sum1 + choose + kRoundConstants[i] + w[i];
    const std::uint32_t sum0 = rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22);
    const std::uint32_t majority = (a & b) ^ (a & c) ^ (b & c);
    const std::uint32_t t2 = sum0 + majority;
    k = g;
    g = f;
    f = e;
    e = d + t1;
    d = c;
    c = b;
    b = a;
    a = t1 + t2;
  }
  h[0] += a;
  h[1] += b;
  h[2] += c;
  h[3] += d;
  h[4] += e;
  h[5] += f;
  h[6] += g;
  h[7] += k;
}

}  // namespace

std::string sha256Hex(const std::string& bytes) {
  std::array<std::uint32_t, 8> h{0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                                 0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t full_blocks = bytes.size() / 64;
  for (std::size_t i = 0; i < full_blocks; ++i) compressBlock(h, data + 64 * i);

  // The tail: remaining bytes, 0x80, zeros, and the length in bits (big-endian, 64 bits).
  std::array<unsigned char, 128> tail{};
  const std::size_t rest = bytes.size() - 64 * full_blocks;
  std::memcpy(tail.data(), data + 64 * full_blocks, rest);
  tail[rest] = 0x80;
  const std::size_t tail_size = rest + 1 + 8 <= 64 ? 64 : 128;
  const std::uint64_t bit_length = static_cast<std::uint64_t>(bytes.size()) * 8;
  for (std::size_t i = 0; i < 8; ++i) {
    tail[tail_size - 1 - i] = static_cast<unsigned char>(bit_length >> (8 * i));
  }
  for (std::size_t off = 0; off < tail_size; off += 64) compressBlock(h, tail.data() + off);

  std::string hex;
  hex.reserve(64);
  for (const std::uint32_t word : h) hex += fmt::format("{:08x}", word);
  return hex;
}

namespace {

// What a file that is not regular is, for "cannot read the file: it is a FIFO".
std::string_view fileKind(mode_t mode) {
  if (S_ISDIR(mode)) return "it is a directory";
  if (S_ISFIFO(mode)) return "it is a FIFO (named pipe), not a regular file";
  if (S_ISCHR(mode)) return "it is a character device, not a regular file";
  if (S_ISBLK(mode)) return "it is a block device, not a regular file";
  if (S_ISSOCK(mode)) return "it is a socket, not a regular file";
  return "it is not a regular file";
}

[[noreturn]] void cannotRead(const fs::path& path, std::string_view what, const std::string& why) {
  throw InputError(path.string(), fmt::format("cannot read {}: {}", what, why));
}

void checkStat(const fs::path& path, const struct stat& st, std::uint64_t max_bytes,
               std::string_view what) {
  if (!S_ISREG(st.st_mode)) cannotRead(path, what, std::string(fileKind(st.st_mode)));
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (size > max_bytes) {
    cannotRead(
        path, what,
        fmt::format("it has {} bytes, more than the limit of {}", size, formatByteSize(max_bytes)));
  }
}

std::string errnoText(int error) {
  return error == ENOENT ? "no such file" : std::strerror(error);
}

// An owned descriptor, closed on every path out.
class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) : fd_(fd) {}
  ~FileDescriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

std::string readRegular(const fs::path& path, std::uint64_t max_bytes, std::string_view what) {
  // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer before fstat could
  // tell what it is.
  const FileDescriptor fd(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC));
  if (fd.get() < 0) cannotRead(path, what, errnoText(errno));
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) cannotRead(path, what, errnoText(errno));
  checkStat(path, st, max_bytes, what);
  std::string bytes;
  bytes.reserve(static_cast<std::size_t>(st.st_size));
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd.get(), buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      cannotRead(path, what, errnoText(errno));
    }
    if (n == 0) break;
    bytes.append(buffer, static_cast<std::size_t>(n));
    if (bytes.size() > max_bytes)
      cannotRead(path, what,
                 fmt::format("it grew past the limit of {} while read", formatByteSize(max_bytes)));
  }
  return bytes;
}

}  // namespace

std::string formatByteSize(std::uint64_t bytes) {
  constexpr std::uint64_t kKi = 1024;
  for (const auto& [unit, factor] : {std::pair<const char*, std::uint64_t>{"GiB", kKi * kKi * kKi},
                                     {"MiB", kKi * kKi},
                                     {"KiB", kKi}}) {
    if (bytes >= factor && bytes % factor == 0) return fmt::format("{} {}", bytes / factor, unit);
  }
  return fmt::format("{} bytes", bytes);
}

std::uint64_t requireRegularFile(const fs::path& path, std::uint64_t max_bytes,
                                 std::string_view what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) cannotRead(path, what, errnoText(errno));
  checkStat(path, st, max_bytes, what);
  return static_cast<std::uint64_t>(st.st_size);
}

std::string readInputFile(const fs::path& path, std::uint64_t max_bytes, std::string_view what) {
  return readRegular(path, max_bytes, what);
}

std::string readFileBytes(const fs::path& path) {
  return readRegular(path, std::numeric_limits<std::uint64_t>::max(), "the file");
}

}  // namespace fdem
