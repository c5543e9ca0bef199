// The postprocess readers of VTK XML output: .vtu files written here in VTK's own ASCII and
// appended-binary layouts come back with their points, cells and typed arrays; missing,
// mistyped or mis-shaped arrays, and missing, garbage or truncated files, are InputErrors naming
// the file and the array, with nothing printed by VTK. .pvd collections parse whatever the
// attribute order and whitespace, and malformed ones are refused.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "fdem/common/error.hpp"
#include "fdem/postprocess/vtu_reader.hpp"

namespace fdem::postprocess {
namespace {

namespace fs = std::filesystem;

// Two triangles and a crack line over four points, as the solver's frames and cracks look.
const char* kAsciiVtu = R"(<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">
  <UnstructuredGrid>
    <Piece NumberOfPoints="4" NumberOfCells="3">
      <PointData>
        <DataArray type="Float64" Name="displacement" NumberOfComponents="3" format="ascii">
          0 0 0  0.001 0 0  0.001 0.002 0  0 0.002 0
        </DataArray>
        <DataArray type="Int32" Name="fixed" format="ascii">1 0 0 1</DataArray>
      </PointData>
      <CellData>
        <DataArray type="Int32" Name="ply" format="ascii">0 1 -1</DataArray>
        <DataArray type="UInt8" Name="body" format="ascii">0 0 2</DataArray>
        <DataArray type="Float64" Name="damage" format="ascii">0.25 0.75 1</DataArray>
        <DataArray type="Float32" Name="von_mises" format="ascii">1.5e6 2.5e6 0</DataArray>
        <DataArray type="Float64" Name="stress" NumberOfComponents="3" format="ascii">
          1 2 3  4 5 6  7 8 9
        </DataArray>
        <DataArray type="Int64" Name="big" format="ascii">0 5000000000 1</DataArray>
      </CellData>
      <Points>
        <DataArray type="Float64" Name="Points" NumberOfComponents="3" format="ascii">
          0 0 0  1 0 0  1 1 0  0 1 0.5
        </DataArray>
      </Points>
      <Cells>
        <DataArray type="Int64" Name="connectivity" format="ascii">0 1 2  0 2 3  0 2</DataArray>
        <DataArray type="Int64" Name="offsets" format="ascii">3 6 8</DataArray>
        <DataArray type="UInt8" Name="types" format="ascii">5 5 3</DataArray>
      </Cells>
    </Piece>
  </UnstructuredGrid>
</VTKFile>
)";

template <typename T>
void appendRaw(std::string& data, const std::vector<T>& values) {
  const std::uint64_t bytes = values.size() * sizeof(T);
  data.append(reinterpret_cast<const char*>(&bytes), sizeof bytes);
  data.append(reinterpret_cast<const char*>(values.data()), bytes);
}

// The same grid (without the point data) in VTK's default layout: raw appended binary data, each
// array preceded by its UInt64 byte count.
std::string appendedVtu() {
  std::string data;
  std::vector<std::size_t> offsets;
  auto add = [&](auto values) {
    offsets.push_back(data.size());
    appendRaw(data, values);
  };
  add(std::vector<std::int32_t>{0, 1, -1});
  add(std::vector<double>{0.25, 0.75, 1.0});
  add(std::vector<double>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0.5});
  add(std::vector<std::int64_t>{0, 1, 2, 0, 2, 3, 0, 2});
  add(std::vector<std::int64_t>{3, 6, 8});
  add(std::vector<std::uint8_t>{5, 5, 3});
  std::ostringstream os;
  os << R"(<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">
  <UnstructuredGrid>
    <Piece NumberOfPoints="4" NumberOfCells="3">
      <CellData>
        <DataArray type="Int32" Name="ply" format="appended" offset=")"
     << offsets[0] << R"("/>
        <DataArray type="Float64" Name="damage" format="appended" offset=")"
     << offsets[1] << R"("/>
      </CellData>
      <Points>
        <DataArray type="Float64" NumberOfComponents="3" format="appended" offset=")"
     << offsets[2] << R"("/>
      </Points>
      <Cells>
        <DataArray type="Int64" Name="connectivity" format="appended" offset=")"
     << offsets[3] << R"("/>
        <DataArray type="Int64" Name="offsets" format="appended" offset=")"
     << offsets[4] << R"("/>
        <DataArray type="UInt8" Name="types" format="appended" offset=")"
     << offsets[5] << R"("/>
      </Cells>
    </Piece>
  </UnstructuredGrid>
  <AppendedData encoding="raw">
   _)"
     << data << "\n  </AppendedData>\n</VTKFile>\n";
  return os.str();
}

std::string base64(const std::string& bytes) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 3; ++k)
      v = (v << 8) | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    for (std::size_t k = 0; k < 4; ++k) out += k <= n ? digits[(v >> (18 - 6 * k)) & 0x3F] : '=';
  }
  return out;
}
// A one-point grid whose points are compressed appended data (UInt32 headers, as the solver
// writes them): `header` is the compression header (blocks, block size, last block size, the
// compressed size of each block), followed by `payload` bytes standing for the blocks. Only the
// header matters: VtuFile refuses a bad one before VTK reads any block.
std::string compressedVtu(const std::vector<std::uint32_t>& header, std::size_t payload,
                          const std::string& encoding = "raw") {
  std::string data(reinterpret_cast<const char*>(header.data()), header.size() * 4);
  data.append(payload, 'x');
  if (encoding == "base64") {
    // The header and the blocks are two base64 texts, as VTK's writer encodes them.
    const std::string blocks = data.substr(header.size() * 4);
    data = base64(data.substr(0, header.size() * 4)) + base64(blocks);
  }
  return std::string(R"(<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian" header_type="UInt32" compressor="vtkZLibDataCompressor">
  <UnstructuredGrid>
    <Piece NumberOfPoints="1" NumberOfCells="0">
      <Points>
        <DataArray type="Float64" NumberOfComponents="3" format="appended" offset="0"/>
      </Points>
      <Cells>
        <DataArray type="Int64" Name="connectivity" format="ascii"></DataArray>
        <DataArray type="Int64" Name="offsets" format="ascii"></DataArray>
        <DataArray type="UInt8" Name="types" format="ascii"></DataArray>
      </Cells>
    </Piece>
  </UnstructuredGrid>
  <AppendedData encoding=")") +
         encoding + "\">\n   _" + data + "\n  </AppendedData>\n</VTKFile>\n";
}

void writeText(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

class VtuReader : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("fdem_test_vtu_reader_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    frame_ = dir_ / "frame_00001.vtu";
    writeText(frame_, kAsciiVtu);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The InputError message `f` throws; fails the test when it throws nothing, or when VTK printed
  // anything on the way.
  template <typename F>
  std::string errorOf(F&& f) {
    std::string message;
    ::testing::internal::CaptureStderr();
    try {
      f();
      ADD_FAILURE() << "no InputError thrown";
    } catch (const InputError& e) {
      message = e.what();
    }
    const std::string printed = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(printed, "") << "VTK printed to stderr";
    return message;
  }

  fs::path dir_;
  fs::path frame_;
};

TEST_F(VtuReader, ReadsPointsCellsAndArrays) {
  const VtuFile vtu(frame_);
  EXPECT_EQ(vtu.path(), frame_);
  EXPECT_EQ(vtu.pointCount(), 4u);
  EXPECT_EQ(vtu.cellCount(), 3u);
  EXPECT_EQ(vtu.cellTypes(), (std::vector<int>{kVtkLine, kVtkTriangle}));

  const auto points = vtu.points();
  ASSERT_EQ(points.size(), 4u);
  EXPECT_EQ(points[2], (std::array<double, 3>{1, 1, 0}));
  EXPECT_EQ(points[3], (std::array<double, 3>{0, 1, 0.5}));

  const CellConnectivity cells = vtu.cells();
  EXPECT_EQ(cells.offsets, (std::vector<std::int64_t>{0, 3, 6, 8}));
  EXPECT_EQ(cells.connectivity, (std::vector<std::int64_t>{0, 1, 2, 0, 2, 3, 0, 2}));
  EXPECT_EQ(cells.types, (std::vector<std::uint8_t>{5, 5, 3}));

  EXPECT_EQ(vtu.cellArrayNames(),
            (std::vector<std::string>{"ply", "body", "damage", "von_mises", "stress", "big"}));
  EXPECT_EQ(vtu.pointArrayNames(), (std::vector<std::string>{"displacement", "fixed"}));
  EXPECT_TRUE(vtu.hasCellArray("damage"));
  EXPECT_FALSE(vtu.hasCellArray("displacement"));
  EXPECT_TRUE(vtu.hasPointArray("displacement"));

  EXPECT_EQ(vtu.cellArrayInt("ply"), (std::vector<int>{0, 1, -1}));
  EXPECT_EQ(vtu.cellArrayInt("body"), (std::vector<int>{0, 0, 2}));  // UInt8 is an integer type
  EXPECT_EQ(vtu.cellArrayDouble("damage"), (std::vector<double>{0.25, 0.75, 1.0}));
  EXPECT_EQ(vtu.cellArrayDouble("von_mises"), (std::vector<double>{1.5e6, 2.5e6, 0.0}));
  EXPECT_EQ(vtu.cellArrayDouble("ply"), (std::vector<double>{0, 1, -1}));  // any numeric type
  EXPECT_EQ(vtu.cellArrayDouble("stress", 3), (std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_EQ(vtu.pointArrayDouble("displacement", 3),
            (std::vector<double>{0, 0, 0, 0.001, 0, 0, 0.001, 0.002, 0, 0, 0.002, 0}));
  EXPECT_EQ(vtu.pointArrayInt("fixed"), (std::vector<int>{1, 0, 0, 1}));
}

TEST_F(VtuReader, ReadsAppendedBinaryAndMoves) {
  const fs::path binary = dir_ / "binary.vtu";
  writeText(binary, appendedVtu());
  VtuFile vtu(binary);
  EXPECT_EQ(vtu.pointCount(), 4u);
  EXPECT_EQ(vtu.cellCount(), 3u);
  EXPECT_EQ(vtu.cellTypes(), (std::vector<int>{kVtkLine, kVtkTriangle}));
  EXPECT_EQ(vtu.points()[3], (std::array<double, 3>{0, 1, 0.5}));
  EXPECT_EQ(vtu.cellArrayInt("ply"), (std::vector<int>{0, 1, -1}));
  EXPECT_EQ(vtu.cellArrayDouble("damage"), (std::vector<double>{0.25, 0.75, 1.0}));
  VtuFile moved(std::move(vtu));
  EXPECT_EQ(moved.cells().connectivity, (std::vector<std::int64_t>{0, 1, 2, 0, 2, 3, 0, 2}));
  vtu = VtuFile(frame_);
  EXPECT_EQ(vtu.pointArrayNames().size(), 2u);
}

TEST_F(VtuReader, MissingArraysNameTheFileAndWhatIsPresent) {
  const VtuFile vtu(frame_);
  const std::string f = frame_.string();
  EXPECT_EQ(errorOf([&] { vtu.cellArrayDouble("fragment"); }),
            f + ": cell array 'fragment' is missing (arrays present: ply, body, damage, "
                "von_mises, stress, big)");
  EXPECT_EQ(errorOf([&] { vtu.pointArrayInt("velocity"); }),
            f + ": point array 'velocity' is missing (arrays present: displacement, fixed)");

  const fs::path binary = dir_ / "binary.vtu";
  writeText(binary, appendedVtu());
  const VtuFile bare(binary);
  EXPECT_EQ(errorOf([&] { bare.pointArrayDouble("velocity", 3); }),
            binary.string() + ": point array 'velocity' is missing (no point arrays present)");
}

TEST_F(VtuReader, WrongComponentsAndTypesAreRefused) {
  const VtuFile vtu(frame_);
  const std::string f = frame_.string();
  EXPECT_EQ(errorOf([&] { vtu.cellArrayDouble("stress"); }),
            f + ": cell array 'stress' has 3 components, expected 1");
  EXPECT_EQ(errorOf([&] { vtu.pointArrayDouble("displacement", 2); }),
            f + ": point array 'displacement' has 3 components, expected 2");
  EXPECT_EQ(errorOf([&] { vtu.cellArrayDouble("damage", 3); }),
            f + ": cell array 'damage' has 1 components, expected 3");
  EXPECT_EQ(errorOf([&] { vtu.cellArrayInt("von_mises"); }),
            f + ": cell array 'von_mises' is of type float, expected an integer array");
  EXPECT_EQ(errorOf([&] { vtu.cellArrayInt("damage"); }),
            f + ": cell array 'damage' is of type double, expected an integer array");
  EXPECT_EQ(errorOf([&] { vtu.pointArrayInt("displacement", 3); }),
            f + ": point array 'displacement' is of type double, expected an integer array");
  EXPECT_EQ(errorOf([&] { vtu.cellArrayInt("big"); }),
            f + ": cell array 'big' holds 5e+09 at tuple 1, which does not fit in an int");
  EXPECT_EQ(vtu.cellArrayDouble("big"), (std::vector<double>{0, 5e9, 1}));
}

TEST_F(VtuReader, MissingGarbageAndTruncatedFilesAreRefused) {
  const fs::path missing = dir_ / "frame_99999.vtu";
  EXPECT_EQ(errorOf([&] { VtuFile{missing}; }),
            missing.string() + ": cannot read the VTK file: no such file");
  EXPECT_EQ(errorOf([&] { VtuFile{dir_}; }),
            dir_.string() + ": cannot read the VTK file: it is a directory");

  const fs::path garbage = dir_ / "garbage.vtu";
  writeText(garbage, "this is not VTK\n\x01\x02\x03");
  std::string e = errorOf([&] { VtuFile{garbage}; });
  EXPECT_EQ(e.rfind(garbage.string() + ": cannot read the VTK file: ", 0), 0u) << e;
  EXPECT_NE(e.find("Error parsing XML"), std::string::npos) << e;

  const fs::path empty = dir_ / "empty.vtu";
  writeText(empty, "");
  e = errorOf([&] { VtuFile{empty}; });
  EXPECT_EQ(e.rfind(empty.string() + ": cannot read the VTK file: ", 0), 0u) << e;

  const std::string ascii = kAsciiVtu;
  const fs::path cut_ascii = dir_ / "cut_ascii.vtu";
  writeText(cut_ascii, ascii.substr(0, ascii.size() / 2));
  e = errorOf([&] { VtuFile{cut_ascii}; });
  EXPECT_EQ(e.rfind(cut_ascii.string() + ": cannot read the VTK file: ", 0), 0u) << e;

  // A run killed while writing: the appended data stops part-way.
  const std::string binary = appendedVtu();
  const fs::path cut_binary = dir_ / "cut_binary.vtu";
  writeText(cut_binary, binary.substr(0, binary.size() - 120));
  e = errorOf([&] { VtuFile{cut_binary}; });
  EXPECT_EQ(e.rfind(cut_binary.string() + ": cannot read the VTK file: ", 0), 0u) << e;

  const fs::path poly = dir_ / "surface.vtu";
  writeText(poly, R"(<?xml version="1.0"?>
<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian">
  <PolyData><Piece NumberOfPoints="0" NumberOfVerts="0" NumberOfLines="0" NumberOfStrips="0"
    NumberOfPolys="0"/></PolyData>
</VTKFile>
)");
  e = errorOf([&] { VtuFile{poly}; });
  EXPECT_EQ(e.rfind(poly.string() + ": cannot read the VTK file: ", 0), 0u) << e;

  // A failed read leaves the reader usable.
  EXPECT_EQ(VtuFile(frame_).cellCount(), 3u);
}

// VTK 9.1 allocates what a compressed array's header claims before reading it: 4e9 blocks made
// it allocate a 16 GB table for an 8.5 kB frame (found by fuzzing,
// tests/fuzz/regressions/vtu/zlib_header_4e9_blocks.vtu). Each claim is checked against the
// file first, in raw and base64 appended data and in inline binary data.
TEST_F(VtuReader, CompressionHeadersMustFitTheFile) {
  // A frame as the solver writes it (zlib, raw appended data) passes the checks.
  const VtuFile solver(std::string(FDEM_SOURCE_DIR) +
                       "/tests/fuzz/corpus/vtu/solver_frame_zlib.vtu");
  EXPECT_EQ(solver.pointCount(), 231u);
  EXPECT_EQ(solver.cellCount(), 404u);
  EXPECT_EQ(solver.cellArrayDouble("stress", 9).size(), 9u * 404u);

  const auto refusal = [&](const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    writeText(path, text);
    const std::string e = errorOf([&] { VtuFile{path}; });
    EXPECT_EQ(e.rfind(path.string() + ": cannot read the VTK file: the array 1 of <Points> in " +
                          "piece 1 (appended data at offset 0): its compression header claims ",
                      0),
              0u)
        << e;
    return e;
  };
  std::string e = refusal("4e9_blocks.vtu", compressedVtu({4294967295u, 32768, 0}, 64));
  EXPECT_NE(e.find("claims 4294967295 blocks, whose table of 4-byte sizes does not fit"),
            std::string::npos)
      << e;
  e = refusal("4e9_blocks_base64.vtu", compressedVtu({4294967295u, 32768, 0}, 64, "base64"));
  EXPECT_NE(e.find("claims 4294967295 blocks"), std::string::npos) << e;
  e = refusal("big_block.vtu", compressedVtu({1, 32768, 0, 1000000}, 64));
  EXPECT_NE(e.find("compressed blocks of 1000000 bytes (block 1)"), std::string::npos) << e;
  e = refusal("inflates.vtu", compressedVtu({1, 2000000000u, 0, 60}, 64));
  EXPECT_NE(e.find("block 1 of 60 compressed bytes inflates to 2000000000, expected at most 1032 "
                   "times its size for vtkZLibDataCompressor"),
            std::string::npos)
      << e;
  e = refusal("no_blocks.vtu", compressedVtu({0, 32768, 100}, 64));
  EXPECT_NE(e.find("no blocks but a last block of 100 bytes"), std::string::npos) << e;
  e = refusal("zero_block_size.vtu", compressedVtu({1, 0, 0, 10}, 64));
  EXPECT_NE(e.find("blocks of 0 bytes"), std::string::npos) << e;
  e = refusal("last_block.vtu", compressedVtu({2, 100, 200, 10, 10}, 64));
  EXPECT_NE(e.find("a last block of 200 bytes, expected at most the block size, 100"),
            std::string::npos)
      << e;

  // After an array whose base64 data run into the end of the file, the next is still checked
  // (found by fuzzing, tests/fuzz/regressions/vtu/base64_appended_header_after_failed_read.vtu).
  std::string after = compressedVtu({4294967295u, 32768, 0}, 64, "base64");
  after.insert(after.find("      <Points>"),
               "      <PointData>\n        <DataArray type=\"Float64\" Name=\"end\" "
               "format=\"appended\" offset=\"########\"/>\n      </PointData>\n");
  const std::size_t appended = after.find('_', after.find("<AppendedData")) + 1;
  std::string last_two = std::to_string(after.size() - appended - 2);  // 2 characters before EOF
  last_two.insert(0, 8 - last_two.size(), ' ');
  after.replace(after.find("########"), 8, last_two);
  e = refusal("after_end.vtu", after);
  EXPECT_NE(e.find("claims 4294967295 blocks"), std::string::npos) << e;

  // Inline binary (base64) data, header and blocks as two base64 texts.
  std::string inline_vtu = compressedVtu({1, 24, 0, 10}, 0);
  const std::string header =
      std::string("\xff\xff\xff\xff", 4) + std::string("\0\x80\0\0", 4) + std::string(4, '\0');
  const std::string::size_type at = inline_vtu.find("format=\"appended\" offset=\"0\"/>");
  inline_vtu.replace(at, std::string("format=\"appended\" offset=\"0\"/>").size(),
                     "format=\"binary\">" + base64(header) + base64("abc") + "</DataArray>");
  const fs::path path = dir_ / "inline.vtu";
  writeText(path, inline_vtu);
  e = errorOf([&] { VtuFile{path}; });
  EXPECT_NE(e.find("(inline binary data): its compression header claims 4294967295 blocks"),
            std::string::npos)
      << e;
}

// A frame whose zlib stream is corrupt (headers intact) is an InputError, and VTK prints nothing:
// the compressor's errors are observed like the parser's.
TEST_F(VtuReader, CorruptCompressedDataIsRefusedQuietly) {
  std::string frame;
  {
    std::ifstream in(std::string(FDEM_SOURCE_DIR) + "/tests/fuzz/corpus/vtu/solver_frame_zlib.vtu",
                     std::ios::binary);
    frame.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::size_t data = frame.find('_', frame.find("<AppendedData")) + 1;
  // The longest array's deflate stream, past its header (one block: 16 bytes), inverted.
  std::vector<std::size_t> offsets;
  for (std::size_t at = frame.find("offset=\""); at < data; at = frame.find("offset=\"", at + 1))
    offsets.push_back(std::stoul(frame.substr(at + 8)));
  offsets.push_back(frame.rfind("</AppendedData>") - data);
  std::sort(offsets.begin(), offsets.end());
  std::size_t start = 0, longest = 0;
  for (std::size_t k = 1; k < offsets.size(); ++k) {
    if (offsets[k] - offsets[k - 1] > longest) {
      longest = offsets[k] - offsets[k - 1];
      start = offsets[k - 1];
    }
  }
  ASSERT_GT(longest, 200u);
  for (std::size_t i = data + start + 40; i < data + start + 80; ++i)
    frame[i] = static_cast<char>(~frame[i]);
  const fs::path path = dir_ / "corrupt_zlib.vtu";
  writeText(path, frame);
  const std::string e = errorOf([&] {  // errorOf also fails on anything printed
    const VtuFile f{path};
    for (const std::string& name : f.pointArrayNames()) (void)f.pointArrayDouble(name, 3);
  });
  EXPECT_EQ(e.rfind(path.string() + ": cannot read the VTK file", 0), 0u) << e;
}

TEST_F(VtuReader, SizesBeyondTheFileAreRefused) {
  // An uncompressed array whose byte count runs past the end of the file.
  std::string text = appendedVtu();
  const std::string::size_type data = text.find('_', text.find("<AppendedData")) + 1;
  const std::uint64_t huge = 1u << 30;
  text.replace(data, 8, reinterpret_cast<const char*>(&huge), 8);
  const fs::path prefix = dir_ / "prefix.vtu";
  writeText(prefix, text);
  std::string e = errorOf([&] { VtuFile{prefix}; });
  EXPECT_NE(e.find("the array 'ply' of <CellData> in piece 1 (appended data at offset 0) claims "
                   "1073741824 bytes of data, expected at most the "),
            std::string::npos)
      << e;

  // Counts VTK would allocate arrays for before reading them.
  std::string ascii = kAsciiVtu;
  ascii.replace(ascii.find("NumberOfPoints=\"4\""), 18, "NumberOfPoints=\"4000000000\"");
  const fs::path points = dir_ / "points.vtu";
  writeText(points, ascii);
  e = errorOf([&] { VtuFile{points}; });
  EXPECT_NE(e.find("cannot read the VTK file: the NumberOfPoints of pieces 1 to 1 claims "
                   "4000000000 values, expected at most "),
            std::string::npos)
      << e;
  ascii = kAsciiVtu;
  const std::string three = "Name=\"displacement\" NumberOfComponents=\"3\"";
  ascii.replace(ascii.find(three), three.size(),
                "Name=\"displacement\" NumberOfComponents=\"900000000\"");
  const fs::path components = dir_ / "components.vtu";
  writeText(components, ascii);
  e = errorOf([&] { VtuFile{components}; });
  EXPECT_NE(e.find("cannot read the VTK file: the array 'displacement' of <PointData> in piece 1 "
                   "claims 4 × 900000000 values, expected at most "),
            std::string::npos)
      << e;
}

// VTK 9.1 leaks the points array when <Points> has not 3 components (found by fuzzing,
// tests/fuzz/regressions/vtu/points_without_3_components.vtu).
TEST_F(VtuReader, PointsNeedThreeComponents) {
  std::string ascii = kAsciiVtu;
  const std::string three = "Name=\"Points\" NumberOfComponents=\"3\"";
  ascii.replace(ascii.find(three), three.size(), "Name=\"Points\"");
  const fs::path path = dir_ / "points_1.vtu";
  writeText(path, ascii);
  EXPECT_EQ(errorOf([&] { VtuFile{path}; }),
            path.string() +
                ": cannot read the VTK file: the array 'Points' of <Points> in piece 1 has 1 "
                "components, expected 3 (x, y, z)");
}

// VTK checks neither a cell's number of points against its type nor the offsets' last value
// before allocating the connectivity from it, and needs the cell types (found by fuzzing:
// tests/fuzz/regressions/vtu/triangles_of_6_and_0_points.vtu, cell_types_without_data.vtu,
// cells_without_types.vtu).
TEST_F(VtuReader, CellsMustMatchTheirTypesAndTheFile) {
  std::string ascii = kAsciiVtu;
  const std::string offsets = "<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">3 6 8";
  ascii.replace(ascii.find(offsets), offsets.size(),
                "<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">2 6 8");
  const fs::path sizes = dir_ / "sizes.vtu";
  writeText(sizes, ascii);
  EXPECT_EQ(errorOf([&] { VtuFile{sizes}; }),
            sizes.string() +
                ": cannot read the VTK file: cell 0 is of VTK type 5 with 2 points, expected 3");

  // Without its types, VTK 9.1 crashed (tests/fuzz/regressions/vtu/cells_without_types.vtu).
  ascii = kAsciiVtu;
  const std::string types =
      "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">5 5 3</DataArray>";
  ascii.erase(ascii.find(types), types.size());
  const fs::path untyped = dir_ / "untyped.vtu";
  writeText(untyped, ascii);
  EXPECT_EQ(errorOf([&] { VtuFile{untyped}; }),
            untyped.string() +
                ": cannot read the VTK file: the <Cells> of piece 1 holds no \"types\" array of "
                "numbers, expected one of its 3 cells' VTK types");
  ascii = kAsciiVtu;
  ascii.replace(ascii.find(types), types.size(),
                "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">5 5</DataArray>");
  const fs::path short_types = dir_ / "short_types.vtu";
  writeText(short_types, ascii);
  EXPECT_EQ(errorOf([&] { VtuFile{short_types}; }),
            short_types.string() +
                ": cannot read the VTK file: the cell types of piece 1 hold fewer than its "
                "NumberOfCells=3 values");

  ascii = kAsciiVtu;
  ascii.replace(ascii.find(offsets), offsets.size(),
                "<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">3 6 80000000000");
  const fs::path last = dir_ / "last.vtu";
  writeText(last, ascii);
  const std::string e = errorOf([&] { VtuFile{last}; });
  EXPECT_NE(e.find(": cannot read the VTK file: the offsets of piece 1 end at 80000000000, a "
                   "connectivity of that many points; expected at most "),
            std::string::npos)
      << e;
}

TEST_F(VtuReader, PvdEntriesResolvedAndSorted) {
  const fs::path results = dir_ / "results";
  fs::create_directories(results);
  const fs::path absolute = dir_ / "elsewhere" / "frame_9.vtu";
  writeText(results / "frames.pvd", R"(<?xml version="1.0"?>
<!-- written by hand: attribute order, quotes and spacing vary -->
<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">
  <Collection>
    <DataSet timestep="0" group="" part="0" file="frame_00000.vtu"/>
    <DataSet file='frames/frame_00002.vtu'   timestep = ' 2.0e-6 ' />
    <DataSet
        part="1"
        timestep="1e-6"
        file="frame_00001.vtu"></DataSet>
    <DataSet timestep="+3e-6" file=")" + absolute.string() +
                                        R"("/>
  </Collection>
</VTKFile>
)");
  const std::vector<PvdEntry> entries = readPvd(results / "frames.pvd");
  ASSERT_EQ(entries.size(), 4u);
  EXPECT_EQ(entries[0].time, 0.0);
  EXPECT_EQ(entries[0].file, results / "frame_00000.vtu");
  EXPECT_EQ(entries[1].time, 1e-6);
  EXPECT_EQ(entries[1].file, results / "frame_00001.vtu");
  EXPECT_EQ(entries[1].part, 1);
  EXPECT_EQ(entries[2].time, 2e-6);
  EXPECT_EQ(entries[2].file, results / "frames" / "frame_00002.vtu");
  EXPECT_EQ(entries[2].part, 0);
  EXPECT_EQ(entries[3].time, 3e-6);
  EXPECT_EQ(entries[3].file, absolute);

  writeText(dir_ / "empty.pvd", "<VTKFile type=\"Collection\"><Collection/></VTKFile>");
  EXPECT_TRUE(readPvd(dir_ / "empty.pvd").empty());
}

TEST_F(VtuReader, MalformedPvdIsRefused) {
  auto pvdError = [&](const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    writeText(p, text);
    const std::string e = errorOf([&] { readPvd(p); });
    EXPECT_EQ(e.rfind(p.string() + ": ", 0), 0u) << e;
    return e;
  };
  const fs::path missing = dir_ / "nowhere.pvd";
  EXPECT_EQ(errorOf([&] { readPvd(missing); }),
            missing.string() + ": cannot read the collection: no such file");

  std::string e = pvdError("garbage.pvd", "timestep,file\n0,frame.vtu\n");
  EXPECT_NE(e.find("cannot read the collection: Error parsing XML"), std::string::npos) << e;
  e = pvdError("unclosed.pvd", "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"0\"");
  EXPECT_NE(e.find("cannot read the collection"), std::string::npos) << e;
  e = pvdError("root.pvd", "<Collection><DataSet timestep=\"0\" file=\"a.vtu\"/></Collection>");
  EXPECT_NE(e.find("the root element is not <VTKFile>"), std::string::npos) << e;
  e = pvdError("type.pvd", "<VTKFile type=\"UnstructuredGrid\"><Collection/></VTKFile>");
  EXPECT_NE(e.find("<VTKFile> has type 'UnstructuredGrid', expected 'Collection'"),
            std::string::npos)
      << e;
  e = pvdError("nocollection.pvd", "<VTKFile type=\"Collection\"></VTKFile>");
  EXPECT_NE(e.find("<VTKFile> holds no <Collection>"), std::string::npos) << e;
  e = pvdError("nofile.pvd",
               "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"0\" file=\"a.vtu\"/>"
               "<DataSet timestep=\"1\"/></Collection></VTKFile>");
  EXPECT_NE(e.find("<DataSet> number 2 has no file attribute"), std::string::npos) << e;
  e = pvdError("notime.pvd",
               "<VTKFile type=\"Collection\"><Collection><DataSet file=\"a.vtu\"/></Collection>"
               "</VTKFile>");
  EXPECT_NE(e.find("<DataSet> number 1 has no timestep attribute"), std::string::npos) << e;
  e = pvdError("badtime.pvd",
               "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"1 ms\" "
               "file=\"a.vtu\"/></Collection></VTKFile>");
  EXPECT_NE(e.find("<DataSet> number 1 has timestep '1 ms', expected a number"), std::string::npos)
      << e;
  e = pvdError("nan.pvd",
               "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"nan\" "
               "file=\"a.vtu\"/></Collection></VTKFile>");
  EXPECT_NE(e.find("has timestep 'nan', expected a number"), std::string::npos) << e;
  e = pvdError("badpart.pvd",
               "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"0\" part=\"x\" "
               "file=\"a.vtu\"/></Collection></VTKFile>");
  EXPECT_NE(e.find("has part 'x', expected an integer"), std::string::npos) << e;
  e = pvdError("stranger.pvd",
               "<VTKFile type=\"Collection\"><Collection><Frame timestep=\"0\" file=\"a.vtu\"/>"
               "</Collection></VTKFile>");
  EXPECT_NE(e.find("<Collection> holds <Frame>, expected only <DataSet> elements"),
            std::string::npos)
      << e;
}

}  // namespace
}  // namespace fdem::postprocess
