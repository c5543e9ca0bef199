// VTK XML reading with VTK's own readers (what ParaView uses), with VTK's messages caught and
// turned into InputErrors: VTK reports a bad file by printing, not by failing the call.
#include "fdem/postprocess/vtu_reader.hpp"

#include <vtkAbstractArray.h>
#include <vtkBase64Utilities.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkDataCompressor.h>
#include <vtkExecutive.h>
#include <vtkIdList.h>
#include <vtkLZ4DataCompressor.h>
#include <vtkLZMADataCompressor.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkType.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkZLibDataCompressor.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>

#include "fdem/common/error.hpp"

namespace fdem::postprocess {
namespace {

// Collects the errors of the objects it observes. VTK prints an object's errors and warnings only
// when nobody observes them, so observing is also what keeps a bad file from reaching stderr,
// without touching VTK's process-wide output window.
class ErrorCollector : public vtkCommand {
 public:
  static ErrorCollector* New() { return new ErrorCollector; }

  void Execute(vtkObject*, unsigned long event, void* data) override {
    if (event == vtkCommand::ErrorEvent && data != nullptr)
      errors_.emplace_back(static_cast<const char*>(data));
  }
  void observe(vtkObject* object) {
    object->AddObserver(vtkCommand::ErrorEvent, this);
    object->AddObserver(vtkCommand::WarningEvent, this);
  }

  bool failed() const { return !errors_.empty(); }

  // The first error (the cause; later ones are the pipeline reporting the failure), without
  // VTK's source-file line and object address.
  std::string firstError() const {
    if (errors_.empty()) return "VTK could not read it";
    std::istringstream in(errors_.front());
    std::string line, last;
    while (std::getline(in, line)) {
      if (line.empty() || line.rfind("ERROR: In ", 0) == 0) continue;
      last = line;
    }
    const auto paren = last.find("): ");
    if (paren != std::string::npos && last.find(" (") < paren) last = last.substr(paren + 3);
    return last.empty() ? "VTK could not read it" : last;
  }

 private:
  ErrorCollector() = default;
  std::vector<std::string> errors_;
};

// The reader with its failure flags readable: VTK sets them on every failure it detects, whether
// or not it could report the message (warnings may be switched off process-wide).
class FlaggedReader : public vtkXMLUnstructuredGridReader {
 public:
  static FlaggedReader* New();
  vtkTypeMacro(FlaggedReader, vtkXMLUnstructuredGridReader)

      bool failed() const {
    return ReadError != 0 || InformationError != 0 || DataError != 0;
  }

 protected:
  FlaggedReader() = default;
  ~FlaggedReader() override = default;
};

vtkStandardNewMacro(FlaggedReader);

// Refuses what VTK would report less clearly (or, for a directory, not at all).
void requireReadableFile(const std::filesystem::path& path, const std::string& what) {
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw InputError(file, "cannot read the " + what + ": no such file");
  if (std::filesystem::is_directory(path, ec))
    throw InputError(file, "cannot read the " + what + ": it is a directory");
  if (!std::ifstream(path).good())
    throw InputError(file, "cannot read the " + what + ": cannot open it");
}

bool isIntegerType(int vtk_type) {
  switch (vtk_type) {
    case VTK_CHAR:
    case VTK_SIGNED_CHAR:
    case VTK_UNSIGNED_CHAR:
    case VTK_SHORT:
    case VTK_UNSIGNED_SHORT:
    case VTK_INT:
    case VTK_UNSIGNED_INT:
    case VTK_LONG:
    case VTK_UNSIGNED_LONG:
    case VTK_LONG_LONG:
    case VTK_UNSIGNED_LONG_LONG:
    case VTK_ID_TYPE:
      return true;
    default:
      return false;
  }
}

std::vector<std::string> arrayNames(vtkDataSetAttributes* data) {
  std::vector<std::string> names;
  for (int i = 0; i < data->GetNumberOfArrays(); ++i) {
    vtkAbstractArray* a = data->GetAbstractArray(i);
    if (a != nullptr && a->GetName() != nullptr) names.emplace_back(a->GetName());
  }
  return names;
}

// The numeric array `name` of `data` with `components` components; `kind` is "cell" or "point".
vtkDataArray* findArray(const std::string& file, vtkDataSetAttributes* data, const char* kind,
                        const std::string& name, int components, bool want_integer) {
  const std::string what = std::string(kind) + " array '" + name + "'";
  vtkAbstractArray* abstract = data->GetAbstractArray(name.c_str());
  if (abstract == nullptr) {
    std::string present;
    for (const std::string& n : arrayNames(data)) present += (present.empty() ? "" : ", ") + n;
    throw InputError(file, what + " is missing (" +
                               (present.empty() ? std::string("no ") + kind + " arrays present"
                                                : "arrays present: " + present) +
                               ")");
  }
  auto* array = vtkDataArray::SafeDownCast(abstract);
  if (array == nullptr)
    throw InputError(file, what + " is of type " + abstract->GetDataTypeAsString() +
                               ", expected a numeric array");
  if (array->GetNumberOfComponents() != components)
    throw InputError(file, what + " has " + std::to_string(array->GetNumberOfComponents()) +
                               " components, expected " + std::to_string(components));
  if (want_integer && !isIntegerType(array->GetDataType()))
    throw InputError(
        file, what + " is of type " + array->GetDataTypeAsString() + ", expected an integer array");
  return array;
}

std::vector<double> valuesAsDouble(vtkDataArray* array) {
  const vtkIdType n = array->GetNumberOfTuples();
  const int nc = array->GetNumberOfComponents();
  std::vector<double> out(static_cast<std::size_t>(n) * static_cast<std::size_t>(nc));
  std::size_t k = 0;
  for (vtkIdType t = 0; t < n; ++t) {
    for (int c = 0; c < nc; ++c) out[k++] = array->GetComponent(t, c);
  }
  return out;
}

std::vector<int> valuesAsInt(const std::string& file, const char* kind, const std::string& name,
                             vtkDataArray* array) {
  const vtkIdType n = array->GetNumberOfTuples();
  const int nc = array->GetNumberOfComponents();
  std::vector<int> out(static_cast<std::size_t>(n) * static_cast<std::size_t>(nc));
  std::size_t k = 0;
  for (vtkIdType t = 0; t < n; ++t) {
    for (int c = 0; c < nc; ++c) {
      // Exact: every value that fits an int is representable as a double.
      const double v = array->GetComponent(t, c);
      if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
        std::ostringstream os;
        os << kind << " array '" << name << "' holds " << v << " at tuple " << t
           << ", which does not fit in an int";
        throw InputError(file, os.str());
      }
      out[k++] = static_cast<int>(v);
    }
  }
  return out;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

template <typename T>
bool parseNumber(const std::string& text, T& value) {
  const std::string t = trim(text);
  if (t.empty()) return false;
  const char* first = t.data();
  if (*first == '+') ++first;  // from_chars refuses a leading '+', XML writers may emit it
  const char* last = t.data() + t.size();
  const auto [end, ec] = std::from_chars(first, last, value);
  return ec == std::errc() && end == last;
}

}  // namespace

struct VtuFile::Impl {
  vtkSmartPointer<vtkUnstructuredGrid> grid;
};

namespace {

// The parser with the byte order and header type it read from <VTKFile>, so that the checks
// below decode the binary headers exactly as VTK will.
class HeaderParser : public vtkXMLDataParser {
 public:
  static HeaderParser* New();
  vtkTypeMacro(HeaderParser, vtkXMLDataParser)

      bool bigEndian() const {
    return ByteOrder == vtkXMLDataParser::BigEndian;
  }
  std::size_t headerWordSize() const { return HeaderType == 64 ? 8 : 4; }

 protected:
  HeaderParser() = default;
  ~HeaderParser() override = default;
};

vtkStandardNewMacro(HeaderParser);

// The bytes of one binary array as VTK's input streams deliver them: raw (vtkInputStream, for
// <AppendedData encoding="raw">) or base64 (vtkBase64InputStream, for inline binary and other
// appended data), where reading stops at the first quartet that decodes to fewer than 3 bytes.
class DataBytes {
 public:
  DataBytes(std::ifstream& in, std::uint64_t file_size, std::uint64_t start, bool base64)
      : in_(in), file_size_(file_size), pos_(start), base64_(base64) {}

  // Decodes n bytes; false when the file (or the base64 text) ends first.
  bool read(unsigned char* out, std::size_t n) {
    if (!base64_) {
      if (pos_ > file_size_ || n > file_size_ - pos_) return false;
      in_.clear();
      in_.seekg(static_cast<std::streamoff>(pos_));
      in_.read(reinterpret_cast<char*>(out), static_cast<std::streamsize>(n));
      pos_ += n;
      return static_cast<std::size_t>(in_.gcount()) == n;
    }
    for (std::size_t k = 0; k < n; ++k) {
      if (next_ == count_ && !decodeQuartet()) return false;
      out[k] = buffer_[next_++];
    }
    return true;
  }

  // A new stream from where this one stopped, as VTK reads the blocks after a compression header
  // (the writer encodes them as a second base64 text; a partial triplet left is dropped).
  void restart() { next_ = count_ = 0; }

  // At most this many bytes can still be read (base64: 3 per 4 characters).
  std::uint64_t left() const {
    const std::uint64_t chars = pos_ < file_size_ ? file_size_ - pos_ : 0;
    return base64_ ? chars / 4 * 3 + (count_ - next_) : chars;
  }

 private:
  // One quartet through VTK's own decoder (what vtkBase64InputStream calls): fewer than 3 bytes
  // (padding or a character outside base64) ends the stream there.
  bool decodeQuartet() {
    if (ended_) return false;
    std::array<unsigned char, 4> q{};
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(pos_));
    in_.read(reinterpret_cast<char*>(q.data()), 4);
    if (in_.gcount() < 4) {
      ended_ = true;
      return false;
    }
    const int decoded = vtkBase64Utilities::DecodeTriplet(q[0], q[1], q[2], q[3], &buffer_[0],
                                                          &buffer_[1], &buffer_[2]);
    pos_ += 4;
    count_ = static_cast<std::size_t>(decoded);
    next_ = 0;
    ended_ = decoded < 3;
    return decoded > 0;
  }

  std::ifstream& in_;
  std::uint64_t file_size_;
  std::uint64_t pos_;
  bool base64_;
  std::array<unsigned char, 3> buffer_{};
  std::size_t next_ = 0;
  std::size_t count_ = 0;
  bool ended_ = false;
};

// How many times its compressed size a block of `compressor` may claim to inflate to. Deflate
// (vtkZLibDataCompressor) cannot exceed 1032:1 (a 258-byte match in 2 bits) and LZ4 stays below
// that; LZMA can go further on long runs of one byte, hence its looser bound. A claim above these
// is a corrupt header, and VTK would allocate the claimed block before finding out.
std::uint64_t maxExpansion(std::string_view compressor) {
  return compressor == "vtkLZMADataCompressor" ? 65536 : 1032;
}

// What the binary header of one array claims, checked against the file before VTK reads it.
// VTK 9.1's vtkXMLDataParser allocates from these numbers before it reads what they describe:
// the table of compressed block sizes (2 words per block: 4e9 blocks made it allocate 16 GB for
// an 8.5 kB file, tests/fuzz/regressions/vtu), then each block's compressed and uncompressed
// size. So every claim must fit in what is left of the file. What cannot be decoded at all is
// left to VTK, which reports it before allocating anything.
class HeaderChecker {
 public:
  HeaderChecker(const std::string& file, HeaderParser& parser)
      : file_(file), in_(file, std::ios::binary), parser_(parser) {
    std::error_code ec;
    file_size_ = std::filesystem::file_size(file, ec);
    if (ec) file_size_ = 0;
    vtkXMLDataElement* root = parser.GetRootElement();
    const char* compressor = root->GetAttribute("compressor");
    // VTK 9.1 (vtkXMLReader::SetupCompressor) knows these three; with another name it reports
    // an error and reads the data as uncompressed.
    if (compressor != nullptr) {
      const std::string_view c(compressor);
      if (c == "vtkZLibDataCompressor" || c == "vtkLZ4DataCompressor" ||
          c == "vtkLZMADataCompressor")
        compressor_ = c;
    }
    for (int i = 0; i < root->GetNumberOfNestedElements(); ++i) {
      vtkXMLDataElement* e = root->GetNestedElement(i);
      if (e->GetName() != nullptr && std::string_view(e->GetName()) == "AppendedData") {
        const char* encoding = e->GetAttribute("encoding");
        appended_raw_ = encoding != nullptr && std::string_view(encoding) == "raw";
      }
    }
  }

  std::uint64_t fileSize() const { return file_size_; }
  // The compressor VTK will use, empty when the data are not compressed.
  const std::string& compressor() const { return compressor_; }
  std::uint64_t maxValues() const { return maxExpansion(compressor_) * file_size_; }

  // One <DataArray> (or <Array>); `where` names it for the message.
  void check(vtkXMLDataElement* array, const std::string& where) {
    // As vtkXMLReader decides: appended when there is an offset, whatever the format says;
    // else inline, binary only when the format says so.
    const char* format = array->GetAttribute("format");
    // Open, whatever an earlier array's reads left in the stream's state (each read clears it).
    if (!in_.is_open()) return;
    std::uint64_t start = 0;
    bool base64 = true;
    std::string at;
    if (array->GetAttribute("offset") != nullptr) {
      vtkTypeInt64 offset = 0;
      array->GetScalarAttribute("offset", offset);
      // A negative offset is a position before the appended data, as VTK seeks it.
      const vtkTypeInt64 position = parser_.GetAppendedDataPosition();
      if (offset < -position || offset > std::numeric_limits<vtkTypeInt64>::max() - position)
        return;
      start = static_cast<std::uint64_t>(position + offset);
      base64 = !appended_raw_;
      at = " (appended data at offset " + std::to_string(offset) + ")";
    } else if (format != nullptr && std::string_view(format) == "binary") {
      if (!inlinePosition(array, start)) return;
      at = " (inline binary data)";
    } else {
      return;
    }
    DataBytes bytes(in_, file_size_, start, base64);
    const std::string what = "cannot read the VTK file: " + where + at;
    if (compressor_.empty())
      checkUncompressed(bytes, what);
    else
      checkCompressed(bytes, what);
  }

 private:
  // Where VTK's SeekInlineDataPosition puts the data: after the start tag and its white space.
  bool inlinePosition(vtkXMLDataElement* array, std::uint64_t& start) {
    const vtkTypeInt64 index = array->GetXMLByteIndex();
    if (index < 0) return false;
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(index));
    char c = 0;
    while (in_.get(c) && c != '>') {
    }
    // vtkXMLDataElement::IsSpace's white space (protected there).
    while (in_.get(c) && (c == ' ' || c == '\t' || c == '\n' || c == '\r')) {
    }
    if (!in_) return false;
    start = static_cast<std::uint64_t>(in_.tellg()) - 1;
    return true;
  }

  bool word(DataBytes& bytes, std::uint64_t& value) {
    const std::size_t n = parser_.headerWordSize();
    std::array<unsigned char, 8> b{};
    if (!bytes.read(b.data(), n)) return false;
    value = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t k = parser_.bigEndian() ? i : n - 1 - i;
      value = (value << 8) | b[k];
    }
    return true;
  }

  // Raw or base64 data: one word, the byte count, then the bytes. VTK reads no more than the
  // array needs, but a count beyond the file is a corrupt header all the same.
  void checkUncompressed(DataBytes& bytes, const std::string& what) {
    std::uint64_t size = 0;
    if (!word(bytes, size)) return;
    if (size > bytes.left())
      throw InputError(file_, what + " claims " + std::to_string(size) +
                                  " bytes of data, expected at most the " +
                                  std::to_string(bytes.left()) + " left in the file");
  }

  // Compressed data: words [blocks, block size, last block size, compressed size of each block],
  // then the blocks.
  void checkCompressed(DataBytes& bytes, const std::string& what) {
    std::uint64_t blocks = 0, block_size = 0, last_size = 0;
    if (!word(bytes, blocks) || !word(bytes, block_size) || !word(bytes, last_size)) return;
    const std::string claims = what + ": its compression header claims ";
    const std::uint64_t w = parser_.headerWordSize();
    if (blocks > bytes.left() / w)
      throw InputError(file_, claims + std::to_string(blocks) + " blocks, whose table of " +
                                  std::to_string(w) + "-byte sizes does not fit in the " +
                                  std::to_string(bytes.left()) +
                                  " bytes left in the file (expected at most " +
                                  std::to_string(bytes.left() / w) + " blocks)");
    // VTK 9.1 divides by the block size, takes the last block's size for the whole of a last
    // block, and reads block 0 of an empty table when the sizes do not add up: all refused.
    if (blocks == 0) {
      if (last_size != 0)
        throw InputError(file_, claims + "no blocks but a last block of " +
                                    std::to_string(last_size) + " bytes, expected 0");
      return;
    }
    if (block_size == 0)
      throw InputError(file_, claims + "blocks of 0 bytes, expected a block size > 0");
    if (last_size > block_size)
      throw InputError(file_, claims + "a last block of " + std::to_string(last_size) +
                                  " bytes, expected at most the block size, " +
                                  std::to_string(block_size));
    std::vector<std::uint64_t> compressed(static_cast<std::size_t>(blocks));
    for (std::uint64_t& c : compressed)
      if (!word(bytes, c)) return;
    bytes.restart();
    const std::uint64_t left = bytes.left();
    const std::uint64_t ratio = maxExpansion(compressor_);
    std::uint64_t total = 0;
    for (std::size_t i = 0; i < compressed.size(); ++i) {
      const std::uint64_t c = compressed[i];
      if (c > left - total)
        throw InputError(file_,
                         claims + "compressed blocks of " +
                             (c > left ? std::to_string(c) : "more than " + std::to_string(left)) +
                             " bytes (block " + std::to_string(i + 1) + "), expected at most the " +
                             std::to_string(left) + " bytes left in the file");
      total += c;
      const std::uint64_t inflated =
          (i + 1 == compressed.size() && last_size != 0) ? last_size : block_size;
      if (inflated / ratio > c || (inflated / ratio == c && inflated % ratio != 0))
        throw InputError(file_, claims + "block " + std::to_string(i + 1) + " of " +
                                    std::to_string(c) + " compressed bytes inflates to " +
                                    std::to_string(inflated) + ", expected at most " +
                                    std::to_string(ratio) + " times its size for " + compressor_);
    }
  }

  std::string file_;
  std::ifstream in_;
  HeaderParser& parser_;
  std::uint64_t file_size_ = 0;
  std::string compressor_;
  bool appended_raw_ = false;
};

bool named(vtkXMLDataElement* e, const char* name) {
  return e->GetName() != nullptr && std::string_view(e->GetName()) == name;
}

// The first <DataArray> (or <Array>) of `parent` named `name`, as the reader's
// FindDataArrayWithName takes it.
vtkXMLDataElement* arrayNamed(vtkXMLDataElement* parent, std::string_view name) {
  for (int i = 0; i < parent->GetNumberOfNestedElements(); ++i) {
    vtkXMLDataElement* e = parent->GetNestedElement(i);
    const char* n = e->GetAttribute("Name");
    if ((named(e, "DataArray") || named(e, "Array")) && n != nullptr && name == n) return e;
  }
  return nullptr;
}

// Reads `count` values of `array` from value `start` into `buffer`, as the reader will
// (vtkXMLReader::ReadArrayValues: appended when there is an offset, else inline, binary only when
// the format says so); the number of values read.
std::size_t readValues(vtkXMLDataParser& parser, vtkXMLDataElement* array, int type,
                       vtkTypeUInt64 start, std::size_t count, void* buffer) {
  if (array->GetAttribute("offset") != nullptr) {
    vtkTypeInt64 offset = 0;
    array->GetScalarAttribute("offset", offset);
    return parser.ReadAppendedData(offset, buffer, start, count, type);
  }
  const char* format = array->GetAttribute("format");
  const bool binary = format != nullptr && std::string_view(format) == "binary";
  return parser.ReadInlineData(array, binary ? 0 : 1, buffer, start, count, type);
}

// The numeric type of `array` (VTK_DOUBLE, ...); false for strings, bits and unknown types, which
// the reader handles (or refuses) itself.
bool numericType(vtkXMLDataElement* array, int& type) {
  return array->GetWordTypeAttribute("type", type) != 0 && type != VTK_STRING && type != VTK_BIT;
}

// The last value of the "offsets" array of `cells`, read as the reader will; false when it cannot
// be read (the reader reports that).
bool lastOffset(vtkXMLDataParser& parser, vtkXMLDataElement* cells, vtkIdType count, double& last) {
  vtkXMLDataElement* offsets = arrayNamed(cells, "offsets");
  int type = 0;
  if (offsets == nullptr || !numericType(offsets, type)) return false;
  std::array<unsigned char, 16> word{};
  if (parser.GetWordTypeSize(type) > word.size()) return false;
  if (readValues(parser, offsets, type, static_cast<vtkTypeUInt64>(count - 1), 1, word.data()) != 1)
    return false;
  switch (type) {
    vtkTemplateMacro(last = static_cast<double>(*reinterpret_cast<const VTK_TT*>(word.data())));
    default:
      return false;
  }
  return true;
}

// Whether `types`, the "types" array of a piece, holds `count` values of its numeric `type`. VTK
// 9.1's reader leaks the array when it does not (vtkXMLUnstructuredGridReader::ReadPieceData
// returns without deleting it; found by fuzzing,
// tests/fuzz/regressions/vtu/cell_types_without_data.vtu), so the types are read here first, as
// the reader will read them.
bool typesComplete(vtkXMLDataParser& parser, vtkXMLDataElement* types, int type, vtkIdType count) {
  std::vector<unsigned char> buffer(static_cast<std::size_t>(count) * parser.GetWordTypeSize(type));
  return readValues(parser, types, type, 0, static_cast<std::size_t>(count), buffer.data()) ==
         static_cast<std::size_t>(count);
}

// What VTK 9.1's unstructured-grid reader cannot survive, refused before it reads the file
// (each found by fuzzing, tests/fuzz/regressions/vtu):
// - two <DataArray>s of one Name in a <CellData> (or <PointData>): the second replaces the first
//   in the grid, and the reader then reads into the array that is gone (SIGSEGV);
// - a <Points> array without 3 components: the reader leaks the array and its iterator;
// - a piece claiming more points or cells than the file can hold: the reader allocates its arrays
//   from these counts before reading them;
// - binary headers claiming more than the file holds (HeaderChecker), and offsets ending beyond
//   what the file can hold: the reader allocates from both before reading;
// - cell types missing (SIGSEGV) or shorter than the piece's cells (their array leaks).
// What the parser cannot read is left to the reader, whose message names the cause.
void preCheck(const std::string& file) {
  auto parser = vtkSmartPointer<HeaderParser>::New();
  auto errors = vtkSmartPointer<ErrorCollector>::New();
  errors->observe(parser);
  // A stream of ours, as vtkXMLReader gives its parser, so that the parser can read data after
  // parsing (lastOffset below).
  std::ifstream stream(file, std::ios::binary);
  parser->SetStream(&stream);
  if (parser->Parse() == 0 || errors->failed()) return;
  vtkXMLDataElement* root = parser->GetRootElement();
  vtkXMLDataElement* grid = root ? root->FindNestedElementWithName("UnstructuredGrid") : nullptr;
  if (grid == nullptr) return;
  HeaderChecker headers(file, *parser);
  // The compressor the reader will use (vtkXMLReader::SetupCompressor picks it by this name).
  vtkSmartPointer<vtkDataCompressor> compressor;
  if (headers.compressor() == "vtkZLibDataCompressor") {
    compressor = vtkSmartPointer<vtkZLibDataCompressor>::New();
  } else if (headers.compressor() == "vtkLZ4DataCompressor") {
    compressor = vtkSmartPointer<vtkLZ4DataCompressor>::New();
  } else if (headers.compressor() == "vtkLZMADataCompressor") {
    compressor = vtkSmartPointer<vtkLZMADataCompressor>::New();
  }
  if (compressor) {
    errors->observe(compressor);
    parser->SetCompressor(compressor);
  }
  // VTK allocates each array of the grid (all pieces together) from these counts and the array's
  // components. Every value takes at least a byte of the file once inflated, and no compressor
  // inflates a byte more than maxExpansion() times, so no valid file claims more values.
  const std::uint64_t max_values = headers.maxValues();
  const auto tooMany = [&](const std::string& what, std::uint64_t n, std::uint64_t per) {
    return InputError(file, "cannot read the VTK file: " + what + " claims " + std::to_string(n) +
                                (per > 1 ? " × " + std::to_string(per) : std::string()) +
                                " values, expected at most " + std::to_string(max_values) +
                                " for a file of " + std::to_string(headers.fileSize()) + " bytes");
  };
  std::uint64_t points = 0, cells = 0;
  for (int e = 0, p = 0; e < grid->GetNumberOfNestedElements(); ++e) {
    vtkXMLDataElement* piece = grid->GetNestedElement(e);
    if (!named(piece, "Piece")) continue;
    ++p;
    for (const char* count : {"NumberOfPoints", "NumberOfCells"}) {
      vtkIdType n = 0;
      if (piece->GetScalarAttribute(count, n) == 0) continue;
      std::uint64_t& total = std::string_view(count) == "NumberOfPoints" ? points : cells;
      if (n < 0)
        throw InputError(file, "cannot read the VTK file: piece " + std::to_string(p) + " has " +
                                   count + "=" + std::to_string(n) + ", expected a count >= 0");
      if (static_cast<std::uint64_t>(n) > max_values - total)
        throw tooMany(std::string("the ") + count + " of pieces 1 to " + std::to_string(p),
                      total + static_cast<std::uint64_t>(n), 1);
      total += static_cast<std::uint64_t>(n);
    }
  }
  const auto checkArrays = [&](vtkXMLDataElement* data, const std::string& in_piece, int p) {
    const std::string section = data->GetName();
    const std::uint64_t tuples = section == "CellData"                           ? cells
                                 : section == "PointData" || section == "Points" ? points
                                                                                 : 0;
    std::set<std::string> names;
    for (int a = 0; a < data->GetNumberOfNestedElements(); ++a) {
      vtkXMLDataElement* array = data->GetNestedElement(a);
      const char* name = array->GetAttribute("Name");
      const std::string where = "the " +
                                (name != nullptr ? "array '" + echoedValue(name) + "'"
                                                 : "array " + std::to_string(a + 1)) +
                                " of <" + section + ">" + in_piece;
      if ((section == "CellData" || section == "PointData") && name != nullptr &&
          !names.insert(name).second)
        throw InputError(file, "cannot read the VTK file: the <" + section + "> of piece " +
                                   std::to_string(p) + " holds two arrays named '" +
                                   echoedValue(name) + "'");
      int components = 1;
      if (array->GetScalarAttribute("NumberOfComponents", components) == 0) components = 1;
      if (section == "Points" && components != 3)
        throw InputError(file, "cannot read the VTK file: " + where + " has " +
                                   std::to_string(components) +
                                   " components, expected 3 (x, y, z)");
      // VTK takes fewer than 1 component as 1 (vtkAbstractArray::SetNumberOfComponents).
      const auto per = static_cast<std::uint64_t>(std::max(components, 1));
      std::uint64_t count = tuples;
      vtkIdType field_tuples = 0;  // a <FieldData> array says how long it is
      if (section == "FieldData" &&
          array->GetScalarAttribute("NumberOfTuples", field_tuples) != 0) {
        if (field_tuples < 0)
          throw InputError(file, "cannot read the VTK file: " + where + " has NumberOfTuples=" +
                                     std::to_string(field_tuples) + ", expected a count >= 0");
        count = static_cast<std::uint64_t>(field_tuples);
      }
      if (count > 0 && per > max_values / count) throw tooMany(where, count, per);
      headers.check(array, where);
    }
  };
  for (int e = 0, p = 0; e < grid->GetNumberOfNestedElements(); ++e) {
    vtkXMLDataElement* element = grid->GetNestedElement(e);
    if (named(element, "FieldData")) checkArrays(element, "", 0);
    if (!named(element, "Piece")) continue;
    ++p;
    for (int s = 0; s < element->GetNumberOfNestedElements(); ++s) {
      vtkXMLDataElement* data = element->GetNestedElement(s);
      if (data->GetName() != nullptr) checkArrays(data, " in piece " + std::to_string(p), p);
    }
    // The reader allocates the connectivity from the last of the piece's offsets (its headers
    // are checked above, so the parser can read that one value safely). It takes the first
    // <Cells> that holds anything (vtkXMLUnstructuredGridReader::ReadPiece).
    vtkIdType n = 0;
    vtkXMLDataElement* cells_element = nullptr;
    for (int s = 0; s < element->GetNumberOfNestedElements() && cells_element == nullptr; ++s) {
      vtkXMLDataElement* c = element->GetNestedElement(s);
      if (named(c, "Cells") && c->GetNumberOfNestedElements() > 0) cells_element = c;
    }
    if (cells_element == nullptr || element->GetScalarAttribute("NumberOfCells", n) == 0 || n <= 0)
      continue;
    // Without a numeric "types" array, VTK 9.1's reader dereferences a null pointer
    // (SIGSEGV in vtkXMLDataReader::ReadPieceData; found by fuzzing,
    // tests/fuzz/regressions/vtu/cells_without_types.vtu).
    vtkXMLDataElement* types = arrayNamed(cells_element, "types");
    int types_type = 0;
    if (types == nullptr || !numericType(types, types_type))
      throw InputError(file, "cannot read the VTK file: the <Cells> of piece " + std::to_string(p) +
                                 " holds no \"types\" array of numbers, expected one of its " +
                                 std::to_string(n) + " cells' VTK types");
    if (!typesComplete(*parser, types, types_type, n))
      throw InputError(file,
                       "cannot read the VTK file: the cell types of piece " + std::to_string(p) +
                           " hold fewer than its NumberOfCells=" + std::to_string(n) + " values");
    double last = 0;
    if (lastOffset(*parser, cells_element, n, last) && !(last <= static_cast<double>(max_values))) {
      std::ostringstream value;
      value << std::setprecision(15) << last;
      throw InputError(file, "cannot read the VTK file: the offsets of piece " + std::to_string(p) +
                                 " end at " + value.str() +
                                 ", a connectivity of that many points; expected at most " +
                                 std::to_string(max_values) + " for a file of " +
                                 std::to_string(headers.fileSize()) + " bytes");
    }
  }
}

// VTK reads a cell's points and its type separately and checks neither against the other; the
// analyses index a triangle's three points (readResultsFrame: a "triangle" of two points read
// past the connectivity, found by fuzzing, tests/fuzz/regressions/vtu). So each cell of a type
// with a fixed number of points (vtkCellType.h) must have that many.
void requireCellSizes(const std::string& file, vtkUnstructuredGrid* grid) {
  const auto fixedSize = [](int type) -> vtkIdType {
    switch (type) {
      case VTK_VERTEX:
        return 1;
      case VTK_LINE:
        return 2;
      case VTK_TRIANGLE:
        return 3;
      case VTK_PIXEL:
      case VTK_QUAD:
      case VTK_TETRA:
        return 4;
      case VTK_PYRAMID:
        return 5;
      case VTK_WEDGE:
        return 6;
      case VTK_VOXEL:
      case VTK_HEXAHEDRON:
        return 8;
      case VTK_QUADRATIC_EDGE:
        return 3;
      case VTK_QUADRATIC_TRIANGLE:
        return 6;
      case VTK_QUADRATIC_QUAD:
        return 8;
      case VTK_QUADRATIC_TETRA:
        return 10;
      case VTK_QUADRATIC_HEXAHEDRON:
        return 20;
      default:
        return -1;  // any number of points (polygons, strips, polyhedra, ...)
    }
  };
  const vtkIdType n = grid->GetNumberOfCells();
  for (vtkIdType c = 0; c < n; ++c) {
    const int type = grid->GetCellType(c);
    const vtkIdType expected = fixedSize(type);
    vtkIdType count = 0;
    const vtkIdType* ids = nullptr;
    grid->GetCellPoints(c, count, ids);
    if (expected >= 0 && count != expected)
      throw InputError(file, "cannot read the VTK file: cell " + std::to_string(c) +
                                 " is of VTK type " + std::to_string(type) + " with " +
                                 std::to_string(count) + " points, expected " +
                                 std::to_string(expected));
  }
}

}  // namespace

VtuFile::VtuFile(const std::filesystem::path& path) : path_(path), impl_(std::make_unique<Impl>()) {
  requireReadableFile(path, "VTK file");
  preCheck(path.string());
  auto reader = vtkSmartPointer<FlaggedReader>::New();
  auto errors = vtkSmartPointer<ErrorCollector>::New();
  errors->observe(reader);
  errors->observe(reader->GetExecutive());
  reader->SetParserErrorObserver(errors);
  reader->SetFileName(path.c_str());
  // The compressor exists once the file's header is read; observed, its errors (a corrupt zlib
  // stream) come here instead of stderr, like the parser's and the reader's.
  reader->UpdateInformation();
  if (vtkXMLDataParser* parser = reader->GetXMLParser()) {
    if (vtkObject* compressor = parser->GetCompressor()) errors->observe(compressor);
  }
  reader->Update();
  if (reader->failed() || errors->failed())
    throw InputError(path.string(), "cannot read the VTK file: " + errors->firstError());
  impl_->grid = reader->GetOutput();
  if (impl_->grid == nullptr)
    throw InputError(path.string(), "cannot read the VTK file: it holds no unstructured grid");
  requireCellSizes(path.string(), impl_->grid);
}

VtuFile::~VtuFile() = default;
VtuFile::VtuFile(VtuFile&&) noexcept = default;
VtuFile& VtuFile::operator=(VtuFile&&) noexcept = default;

std::size_t VtuFile::pointCount() const {
  return static_cast<std::size_t>(impl_->grid->GetNumberOfPoints());
}

std::size_t VtuFile::cellCount() const {
  return static_cast<std::size_t>(impl_->grid->GetNumberOfCells());
}

std::vector<int> VtuFile::cellTypes() const {
  std::set<int> types;
  for (vtkIdType c = 0; c < impl_->grid->GetNumberOfCells(); ++c)
    types.insert(impl_->grid->GetCellType(c));
  return {types.begin(), types.end()};
}

std::vector<std::array<double, 3>> VtuFile::points() const {
  std::vector<std::array<double, 3>> out(pointCount());
  for (std::size_t i = 0; i < out.size(); ++i)
    impl_->grid->GetPoint(static_cast<vtkIdType>(i), out[i].data());
  return out;
}

CellConnectivity VtuFile::cells() const {
  CellConnectivity out;
  const vtkIdType n = impl_->grid->GetNumberOfCells();
  out.offsets.reserve(static_cast<std::size_t>(n) + 1);
  out.types.reserve(static_cast<std::size_t>(n));
  out.offsets.push_back(0);
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < n; ++c) {
    impl_->grid->GetCellPoints(c, ids);
    for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k) out.connectivity.push_back(ids->GetId(k));
    out.offsets.push_back(static_cast<std::int64_t>(out.connectivity.size()));
    out.types.push_back(static_cast<std::uint8_t>(impl_->grid->GetCellType(c)));
  }
  return out;
}

std::vector<std::string> VtuFile::cellArrayNames() const {
  return arrayNames(impl_->grid->GetCellData());
}

std::vector<std::string> VtuFile::pointArrayNames() const {
  return arrayNames(impl_->grid->GetPointData());
}

bool VtuFile::hasCellArray(const std::string& name) const {
  return impl_->grid->GetCellData()->GetAbstractArray(name.c_str()) != nullptr;
}

bool VtuFile::hasPointArray(const std::string& name) const {
  return impl_->grid->GetPointData()->GetAbstractArray(name.c_str()) != nullptr;
}

std::vector<double> VtuFile::cellArrayDouble(const std::string& name, int components) const {
  return valuesAsDouble(
      findArray(path_.string(), impl_->grid->GetCellData(), "cell", name, components, false));
}

std::vector<double> VtuFile::pointArrayDouble(const std::string& name, int components) const {
  return valuesAsDouble(
      findArray(path_.string(), impl_->grid->GetPointData(), "point", name, components, false));
}

std::vector<int> VtuFile::cellArrayInt(const std::string& name, int components) const {
  return valuesAsInt(
      path_.string(), "cell", name,
      findArray(path_.string(), impl_->grid->GetCellData(), "cell", name, components, true));
}

std::vector<int> VtuFile::pointArrayInt(const std::string& name, int components) const {
  return valuesAsInt(
      path_.string(), "point", name,
      findArray(path_.string(), impl_->grid->GetPointData(), "point", name, components, true));
}

std::vector<PvdEntry> readPvd(const std::filesystem::path& pvd) {
  const std::string file = pvd.string();
  requireReadableFile(pvd, "collection");
  auto parser = vtkSmartPointer<vtkXMLDataParser>::New();
  auto errors = vtkSmartPointer<ErrorCollector>::New();
  errors->observe(parser);
  parser->SetFileName(file.c_str());
  if (parser->Parse() == 0 || errors->failed())
    throw InputError(file, "cannot read the collection: " + errors->firstError());
  vtkXMLDataElement* root = parser->GetRootElement();
  auto malformed = [&](const std::string& why) {
    return InputError(file, "not a ParaView collection (.pvd): " + why);
  };
  if (root == nullptr || root->GetName() == nullptr || std::string(root->GetName()) != "VTKFile")
    throw malformed("the root element is not <VTKFile>");
  const char* type = root->GetAttribute("type");
  if (type == nullptr || trim(type) != "Collection")
    throw malformed(std::string("<VTKFile> has type '") + (type ? type : "") +
                    "', expected 'Collection'");
  vtkXMLDataElement* collection = root->FindNestedElementWithName("Collection");
  if (collection == nullptr) throw malformed("<VTKFile> holds no <Collection>");

  std::vector<PvdEntry> entries;
  const std::filesystem::path dir = pvd.parent_path();
  for (int i = 0; i < collection->GetNumberOfNestedElements(); ++i) {
    vtkXMLDataElement* e = collection->GetNestedElement(i);
    const std::string name = e->GetName() ? e->GetName() : "";
    const std::string where = "<DataSet> number " + std::to_string(i + 1);
    if (name != "DataSet")
      throw malformed("<Collection> holds <" + name + ">, expected only <DataSet> elements");
    const char* timestep = e->GetAttribute("timestep");
    const char* path = e->GetAttribute("file");
    const char* part = e->GetAttribute("part");
    PvdEntry entry;
    if (path == nullptr || trim(path).empty()) throw malformed(where + " has no file attribute");
    if (timestep == nullptr) throw malformed(where + " has no timestep attribute");
    if (!parseNumber(timestep, entry.time) || !std::isfinite(entry.time))
      throw malformed(where + " has timestep '" + timestep + "', expected a number");
    if (part != nullptr && !parseNumber(part, entry.part))
      throw malformed(where + " has part '" + part + "', expected an integer");
    const std::filesystem::path f(trim(path));
    entry.file = f.is_absolute() ? f : (dir / f).lexically_normal();
    entries.push_back(std::move(entry));
  }
  std::stable_sort(entries.begin(), entries.end(),
                   [](const PvdEntry& a, const PvdEntry& b) { return a.time < b.time; });
  return entries;
}

}  // namespace fdem::postprocess
