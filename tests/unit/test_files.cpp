// Staged outputs leave nothing half-written: files appear under their final names only on commit,
// and an abandoned stage removes its temporaries (and the directory it created). Input files are
// read only when regular and within a size limit. SHA-256 is checked against the FIPS 180-2
// vectors and padding-boundary lengths.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "fdem/common/error.hpp"
#include "fdem/common/files.hpp"

namespace fdem {
namespace {
namespace fs = std::filesystem;

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void writeFile(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

std::size_t entriesIn(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::recursive_directory_iterator(dir)) ++n;
  return n;
}

// A fresh scratch directory per test, removed afterwards.
class FilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() /
            ("fdem_test_files_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path root_;
};

TEST_F(FilesTest, StageGivesAHiddenTemporaryBesideTheFinalName) {
  const fs::path dir = root_ / "results";
  StagedOutputs out(dir);
  EXPECT_EQ(out.dir(), dir);
  EXPECT_FALSE(fs::exists(dir));  // nothing is created before the first stage
  const fs::path temp = out.stage("energy.csv");
  EXPECT_TRUE(fs::is_directory(dir));
  EXPECT_EQ(temp.parent_path(), dir);
  // Hidden, unique to the process, and ending in the final name so the extension stays last
  // (gmsh and VTK writers choose the format by it).
  const std::string temp_name = temp.filename().string();
  EXPECT_EQ(temp_name.front(), '.');
  EXPECT_NE(temp_name.find(std::to_string(::getpid())), std::string::npos) << temp_name;
  EXPECT_TRUE(temp_name.ends_with(".energy.csv")) << temp_name;
  EXPECT_EQ(temp.extension(), ".csv");
  EXPECT_EQ(out.stage("energy.csv"), temp);  // the same name, the same temporary
  EXPECT_NE(out.stage("run.json"), temp);
}

TEST_F(FilesTest, CommitRenamesEveryStagedFile) {
  const fs::path dir = root_ / "results";
  StagedOutputs out(dir);
  writeFile(out.stage("energy.csv"), "time,kinetic\n0,1\n");
  writeFile(out.stage("frames/frame_00000.vtu"), "<VTKFile/>");
  EXPECT_FALSE(fs::exists(dir / "energy.csv"));  // not before the commit
  EXPECT_FALSE(fs::exists(dir / "frames" / "frame_00000.vtu"));
  const std::vector<fs::path> done = out.commit();
  ASSERT_EQ(done.size(), 2u);
  EXPECT_EQ(done[0], dir / "energy.csv");
  EXPECT_EQ(done[1], dir / "frames" / "frame_00000.vtu");
  EXPECT_EQ(readFile(dir / "energy.csv"), "time,kinetic\n0,1\n");
  EXPECT_EQ(readFile(dir / "frames" / "frame_00000.vtu"), "<VTKFile/>");
  EXPECT_EQ(entriesIn(dir), 3u);  // energy.csv, frames/, frames/frame_00000.vtu: no temporaries
}

TEST_F(FilesTest, CommittedFilesSurviveTheDestructor) {
  const fs::path dir = root_ / "new";
  {
    StagedOutputs out(dir);
    writeFile(out.stage("a.txt"), "a");
    out.commit();
  }
  EXPECT_EQ(readFile(dir / "a.txt"), "a");
}

TEST_F(FilesTest, CommitReplacesAnOldResult) {
  writeFile(root_ / "report.json", "old");
  StagedOutputs out(root_);
  writeFile(out.stage("report.json"), "new");
  out.commit();
  EXPECT_EQ(readFile(root_ / "report.json"), "new");
}

TEST_F(FilesTest, AbandonedStageRemovesTemporariesAndTheDirectoryItCreated) {
  const fs::path dir = root_ / "results";
  {
    StagedOutputs out(dir);
    writeFile(out.stage("a.csv"), "half");
    writeFile(out.stage("b.csv"), "written");
    EXPECT_EQ(entriesIn(dir), 2u);
  }  // a failure: no commit
  EXPECT_FALSE(fs::exists(dir));
}

TEST_F(FilesTest, AbandonedStageKeepsADirectoryThatExisted) {
  writeFile(root_ / "a.csv", "previous run");
  {
    StagedOutputs out(root_);
    writeFile(out.stage("a.csv"), "half-written");
  }
  EXPECT_TRUE(fs::is_directory(root_));
  EXPECT_EQ(readFile(root_ / "a.csv"), "previous run");  // the old result is intact
  EXPECT_EQ(entriesIn(root_), 1u);
}

TEST_F(FilesTest, AbandonedStageKeepsACreatedDirectoryThatIsNotEmpty) {
  const fs::path dir = root_ / "results";
  {
    StagedOutputs out(dir);
    writeFile(out.stage("a.csv"), "half");
    writeFile(dir / "notes.txt", "someone else's file");
  }
  EXPECT_TRUE(fs::exists(dir / "notes.txt"));
  EXPECT_EQ(entriesIn(dir), 1u);
}

TEST_F(FilesTest, CommitRefusesAStagedFileThatWasNeverWritten) {
  const fs::path dir = root_ / "results";
  {
    StagedOutputs out(dir);
    writeFile(out.stage("a.csv"), "complete");
    out.stage("b.csv");  // never written
    EXPECT_THROW(out.commit(), InternalError);
    EXPECT_FALSE(fs::exists(dir / "a.csv"));  // all or nothing
  }
  EXPECT_FALSE(fs::exists(dir));
}

TEST_F(FilesTest, StageRefusesNamesOutsideTheDirectory) {
  StagedOutputs out(root_);
  EXPECT_THROW(out.stage(""), InternalError);
  EXPECT_THROW(out.stage("../escape.txt"), InternalError);
  EXPECT_THROW(out.stage("/tmp/absolute.txt"), InternalError);
}

TEST_F(FilesTest, WriteFileAtomically) {
  const fs::path file = root_ / "mesh_report.json";
  writeFileAtomically(file, "{\"elements\": 1}\n");
  EXPECT_EQ(readFile(file), "{\"elements\": 1}\n");
  writeFileAtomically(file, std::string("with\0nul", 8));
  EXPECT_EQ(readFile(file), std::string("with\0nul", 8));
  EXPECT_EQ(entriesIn(root_), 1u);  // no temporary left
  EXPECT_THROW(writeFileAtomically(root_ / "missing" / "x.json", "x"), InternalError);
  EXPECT_EQ(entriesIn(root_), 1u);
}

// The message of the InputError that `read` throws, or "(no error)".
template <class Read>
std::string inputErrorOf(Read read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// A FIFO blocked the reader forever and /dev/zero filled the memory: both are refused from
// their file type, before a byte is read (this test would hang on the FIFO otherwise).
TEST_F(FilesTest, InputFilesMustBeRegular) {
  const fs::path fifo = root_ / "fifo.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(
      inputErrorOf([&] { readInputFile(fifo, 100); }),
      fifo.string() + ": cannot read the file: it is a FIFO (named pipe), not a regular file");
  EXPECT_EQ(
      inputErrorOf([&] { readFileBytes(fifo); }),
      fifo.string() + ": cannot read the file: it is a FIFO (named pipe), not a regular file");
  EXPECT_EQ(
      inputErrorOf([&] { requireRegularFile(fifo, 100, "the mesh"); }),
      fifo.string() + ": cannot read the mesh: it is a FIFO (named pipe), not a regular file");
  EXPECT_EQ(inputErrorOf([] { readInputFile("/dev/zero", 100); }),
            "/dev/zero: cannot read the file: it is a character device, not a regular file");
  EXPECT_EQ(inputErrorOf([&] { readInputFile(root_, 100); }),
            root_.string() + ": cannot read the file: it is a directory");
  EXPECT_EQ(inputErrorOf([&] { readInputFile(root_ / "none", 100); }),
            (root_ / "none").string() + ": cannot read the file: no such file");
  EXPECT_EQ(inputErrorOf([&] { requireRegularFile(root_ / "none", 100); }),
            (root_ / "none").string() + ": cannot read the file: no such file");
}

TEST_F(FilesTest, InputFilesHaveASizeLimit) {
  const fs::path file = root_ / "scene.yaml";
  writeFile(file, std::string(100, 'x'));
  EXPECT_EQ(readInputFile(file, 100), std::string(100, 'x'));
  EXPECT_EQ(requireRegularFile(file, 100), 100u);
  EXPECT_EQ(inputErrorOf([&] { readInputFile(file, 99); }),
            file.string() +
                ": cannot read the file: it has 100 bytes, more than the limit of 99 "
                "bytes");
  // A sparse file of 4 GiB + 1 costs no disk and is refused from its size alone.
  fs::resize_file(file, (std::uint64_t{4} << 30) + 1);
  EXPECT_EQ(inputErrorOf([&] { requireRegularFile(file, std::uint64_t{4} << 30, "the mesh"); }),
            file.string() +
                ": cannot read the mesh: it has 4294967297 bytes, more than the limit "
                "of 4 GiB");
  EXPECT_EQ(formatByteSize(16u << 20), "16 MiB");
  EXPECT_EQ(formatByteSize(1536), "1536 bytes");
  EXPECT_EQ(formatByteSize(2048), "2 KiB");
}

TEST(Sha256, KnownVectors) {
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256Hex("The quick brown fox jumps over the lazy dog"),
            "d7a8fbb307d7809469ca9abcb0082e4f8d5651e46d3cdb762d02d0bf37c9e592");
  EXPECT_EQ(sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, PaddingBoundaries) {
  // 55 bytes fit one padded block; 56..63 need a second; 64 is exactly one block of data.
  const std::pair<std::size_t, const char*> cases[] = {
      {55, "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318"},
      {56, "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a"},
      {63, "7d3e74a05d7db15bce4ad9ec0658ea98e3f06eeecf16b4c6fff2da457ddc2f34"},
      {64, "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb"},
      {65, "635361c48bb9eab14198e76ea8ab7f1a41685d6ad62aa9146d301d4f17eb0ae0"},
      {119, "31eba51c313a5c08226adf18d4a359cfdfd8d2e816b13f4af952f7ea6584dcfb"},
      {120, "2f3d335432c70b580af0e8e1b3674a7c020d683aa5f73aaaedfdc55af904c21c"},
      {128, "6836cf13bac400e9105071cd6af47084dfacad4e5e302c94bfed24e013afb73e"},
  };
  for (const auto& [length, hex] : cases) {
    EXPECT_EQ(sha256Hex(std::string(length, 'a')), hex) << length << " bytes";
  }
}

TEST(Sha256, AllByteValues) {
  std::string bytes;
  for (int i = 0; i < 256; ++i) bytes += static_cast<char>(i);
  EXPECT_EQ(sha256Hex(bytes), "40aff2e9d2d8922e47afd4648e6967497158785fbd1da870e7110266bf944880");
}

}  // namespace
}  // namespace fdem
