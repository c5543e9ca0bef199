// Readers of the solver's VTK XML output (.vtu frames and cracks, .pvd collections) for every
// analysis: standard-library data out, an InputError naming file and array for anything wrong.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace fdem::postprocess {

// VTK cell type numbers (vtkCellType.h) of the cells the solver writes.
inline constexpr int kVtkLine = 3;
inline constexpr int kVtkTriangle = 5;
inline constexpr int kVtkQuad = 9;
inline constexpr int kVtkTetra = 10;

// Cells in VTK's offsets/connectivity form: cell c has the points
// connectivity[offsets[c] .. offsets[c+1]) and VTK type types[c].
struct CellConnectivity {
  std::vector<std::int64_t> offsets;  // cellCount() + 1 entries, offsets[0] = 0
  std::vector<std::int64_t> connectivity;
  std::vector<std::uint8_t> types;
};

// One .vtu file, read completely on construction (throws InputError when it is missing or is not
// a readable VTK unstructured grid). VTK's messages about a bad file are caught by observers on
// the reader, so nothing is printed and no process-wide VTK setting is changed. What VTK 9.1
// would crash, leak or allocate without bound on (sizes and counts claiming more than the file
// holds, cells without types or of the wrong size) is refused before or after VTK reads it.
class VtuFile {
 public:
  explicit VtuFile(const std::filesystem::path& path);
  ~VtuFile();
  VtuFile(VtuFile&&) noexcept;
  VtuFile& operator=(VtuFile&&) noexcept;
  VtuFile(const VtuFile&) = delete;
  VtuFile& operator=(const VtuFile&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::size_t pointCount() const;
  std::size_t cellCount() const;
  // The distinct VTK cell types present, ascending.
  std::vector<int> cellTypes() const;
  std::vector<std::array<double, 3>> points() const;
  CellConnectivity cells() const;

  std::vector<std::string> cellArrayNames() const;
  std::vector<std::string> pointArrayNames() const;
  bool hasCellArray(const std::string& name) const;
  bool hasPointArray(const std::string& name) const;

  // Values tuple by tuple (count * components), converted to double; any numeric array type is
  // accepted. Throws InputError when the array is missing, not numeric, or has another number of
  // components.
  std::vector<double> cellArrayDouble(const std::string& name, int components = 1) const;
  std::vector<double> pointArrayDouble(const std::string& name, int components = 1) const;
  // As above but the array must have an integer type, and its values must fit in an int.
  std::vector<int> cellArrayInt(const std::string& name, int components = 1) const;
  std::vector<int> pointArrayInt(const std::string& name, int components = 1) const;

 private:
  struct Impl;
  std::filesystem::path path_;
  std::unique_ptr<Impl> impl_;
};

// One <DataSet> of a ParaView collection.
struct PvdEntry {
  double time = 0.0;           // the timestep attribute
  std::filesystem::path file;  // resolved relative to the .pvd's directory
  int part = 0;                // the part attribute (0 when absent)
};

// Reads a .pvd collection, entries sorted by time (stably, as ParaView orders them). Throws
// InputError when the file is missing, not XML, not a VTKFile of type "Collection", or a DataSet
// lacks a file or has a timestep that is not a number. An empty collection is valid.
std::vector<PvdEntry> readPvd(const std::filesystem::path& pvd);

}  // namespace fdem::postprocess
