// VTK XML reading with VTK's own readers (what ParaView uses), with VTK's messages caught and
// turned into InputErrors: VTK reports a bad file by printing, not by failing the call.
#include "fdem/postprocess/vtu_reader.hpp"

#include <vtkAbstractArray.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkExecutive.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkType.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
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

// VTK 9.1's unstructured-grid reader dereferences a null array when a <CellData> holds two
// <DataArray>s of one Name (the second replaces the first in the grid, and the reader then reads
// into the array that is gone: SIGSEGV; found by fuzzing, tests/fuzz/regressions/vtu). So the
// XML is parsed first and a name repeated in a piece's <CellData> or <PointData> refused; what
// the parser cannot read is left to the reader, whose message names the cause.
void requireUniqueArrayNames(const std::string& file) {
  auto parser = vtkSmartPointer<vtkXMLDataParser>::New();
  auto errors = vtkSmartPointer<ErrorCollector>::New();
  errors->observe(parser);
  parser->SetFileName(file.c_str());
  if (parser->Parse() == 0 || errors->failed()) return;
  vtkXMLDataElement* root = parser->GetRootElement();
  vtkXMLDataElement* grid = root ? root->FindNestedElementWithName("UnstructuredGrid") : nullptr;
  if (grid == nullptr) return;
  const auto named = [](vtkXMLDataElement* e, const char* name) {
    return e->GetName() != nullptr && std::string_view(e->GetName()) == name;
  };
  for (int p = 0; p < grid->GetNumberOfNestedElements(); ++p) {
    vtkXMLDataElement* piece = grid->GetNestedElement(p);
    if (!named(piece, "Piece")) continue;
    for (int s = 0; s < piece->GetNumberOfNestedElements(); ++s) {
      vtkXMLDataElement* data = piece->GetNestedElement(s);
      if (!named(data, "CellData") && !named(data, "PointData")) continue;
      std::set<std::string> names;
      for (int a = 0; a < data->GetNumberOfNestedElements(); ++a) {
        const char* name = data->GetNestedElement(a)->GetAttribute("Name");
        if (name != nullptr && !names.insert(name).second)
          throw InputError(file, "cannot read the VTK file: the <" + std::string(data->GetName()) +
                                     "> of piece " + std::to_string(p + 1) +
                                     " holds two arrays named '" + echoedValue(name) + "'");
      }
    }
  }
}

}  // namespace

VtuFile::VtuFile(const std::filesystem::path& path) : path_(path), impl_(std::make_unique<Impl>()) {
  requireReadableFile(path, "VTK file");
  requireUniqueArrayNames(path.string());
  auto reader = vtkSmartPointer<FlaggedReader>::New();
  auto errors = vtkSmartPointer<ErrorCollector>::New();
  errors->observe(reader);
  errors->observe(reader->GetExecutive());
  reader->SetParserErrorObserver(errors);
  reader->SetFileName(path.c_str());
  reader->Update();
  if (reader->failed() || errors->failed())
    throw InputError(path.string(), "cannot read the VTK file: " + errors->firstError());
  impl_->grid = reader->GetOutput();
  if (impl_->grid == nullptr)
    throw InputError(path.string(), "cannot read the VTK file: it holds no unstructured grid");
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
