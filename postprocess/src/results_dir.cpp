// Reading a results directory's CSV tables, frames and cracks files (see results_dir.hpp).
#include "fdem/postprocess/results_dir.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "crack_arrays.hpp"
#include "fdem/common/error.hpp"
#include "fdem/postprocess/vtu_reader.hpp"

namespace fdem::postprocess {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream stream(line);
  std::string field;
  while (std::getline(stream, field, ',')) {
    field.erase(0, field.find_first_not_of(" \t\r"));
    field.erase(field.find_last_not_of(" \t\r") + 1);
    fields.push_back(field);
  }
  return fields;
}

}  // namespace

bool CsvTable::hasColumn(const std::string& name) const {
  return std::find(header.begin(), header.end(), name) != header.end();
}

std::vector<double> CsvTable::column(const std::string& name) const {
  const auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end()) throw InputError(path.string(), fmt::format("has no column '{}'", name));
  const auto index = static_cast<std::size_t>(it - header.begin());
  std::vector<double> values;
  values.reserve(rows.size());
  for (const auto& row : rows) values.push_back(row[index]);
  return values;
}

CsvTable readCsv(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "cannot read the file (missing?)");
  CsvTable table;
  table.path = path;
  std::string line;
  if (!std::getline(in, line)) throw InputError(path.string(), "is empty (no header row)");
  table.header = splitCsvLine(line);
  std::size_t line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto fields = splitCsvLine(line);
    if (fields.size() != table.header.size())
      throw InputError(path.string(), fmt::format("line {} has {} fields, the header {}",
                                                  line_number, fields.size(), table.header.size()));
    std::vector<double> row;
    row.reserve(fields.size());
    for (const auto& f : fields) {
      // std::stod accepts "1.5abc"; a field must be a number and nothing else.
      std::size_t used = 0;
      double value = 0;
      try {
        value = std::stod(f, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != f.size())
        throw InputError(path.string(),
                         fmt::format("line {}: '{}' is not a number", line_number, f));
      row.push_back(value);
    }
    table.rows.push_back(std::move(row));
  }
  return table;
}

ResultsFrame readResultsFrame(const fs::path& path, const DensityFallback* density_fallback) {
  const VtuFile vtu(path);
  for (int type : vtu.cellTypes())
    if (type != kVtkTriangle)
      throw InputError(
          path.string(),
          fmt::format("has cells of VTK type {}; fdem post reads 2D (triangle) results", type));
  ResultsFrame frame;
  const auto points = vtu.points();
  const auto displacement = vtu.pointArrayDouble("displacement", 3);
  const auto velocity = vtu.pointArrayDouble("velocity", 3);
  frame.mesh.points.resize(points.size());
  frame.reference_points.resize(points.size());
  frame.displacement.resize(points.size());
  frame.mesh.velocity.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    frame.mesh.points[i] = {points[i][0], points[i][1]};
    frame.displacement[i] = {displacement[3 * i], displacement[3 * i + 1]};
    frame.reference_points[i] = {points[i][0] - displacement[3 * i],
                                 points[i][1] - displacement[3 * i + 1]};
    frame.mesh.velocity[i] = {velocity[3 * i], velocity[3 * i + 1]};
  }
  if (vtu.hasPointArray("contact_force")) {
    const auto contact = vtu.pointArrayDouble("contact_force", 3);
    frame.contact_force.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
      frame.contact_force[i] = {contact[3 * i], contact[3 * i + 1]};
  }
  const CellConnectivity cells = vtu.cells();
  const std::size_t cell_count = vtu.cellCount();
  frame.mesh.triangles.resize(cell_count);
  for (std::size_t c = 0; c < cell_count; ++c) {
    const auto first = static_cast<std::size_t>(cells.offsets[c]);
    frame.mesh.triangles[c] = {cells.connectivity[first], cells.connectivity[first + 1],
                               cells.connectivity[first + 2]};
    for (auto node : frame.mesh.triangles[c])
      if (node < 0 || static_cast<std::size_t>(node) >= points.size())
        throw InputError(path.string(),
                         fmt::format("cell {} names point {} of {}", c, node, points.size()));
  }
  frame.mesh.ply = vtu.cellArrayInt("ply");
  if (vtu.hasCellArray("strain_energy")) frame.strain_energy = vtu.cellArrayDouble("strain_energy");
  frame.body = vtu.cellArrayInt("body");
  frame.mesh.fragment =
      vtu.hasCellArray("fragment") ? vtu.cellArrayInt("fragment") : std::vector<int>(cell_count, 0);
  if (vtu.hasCellArray("density") || !density_fallback) {
    frame.mesh.density = vtu.cellArrayDouble("density");
  } else {
    frame.mesh.density.resize(cell_count);
    for (std::size_t c = 0; c < cell_count; ++c) {
      const int ply = frame.mesh.ply[c];
      const int body = frame.body[c];
      const auto& table = ply >= 0 ? density_fallback->by_ply : density_fallback->by_body;
      const int index = ply >= 0 ? ply : body;
      if (index < 0 || static_cast<std::size_t>(index) >= table.size())
        throw InputError(path.string(),
                         fmt::format("has no 'density' array, and cell {} (ply {}, body {}) is "
                                     "not in the scene the run names",
                                     c, ply, body));
      frame.mesh.density[c] = table[static_cast<std::size_t>(index)];
    }
  }
  frame.mesh.cell_mass.resize(cell_count);
  for (std::size_t c = 0; c < cell_count; ++c) {
    const auto& t = frame.mesh.triangles[c];
    const auto& a = frame.reference_points[static_cast<std::size_t>(t[0])];
    const auto& b = frame.reference_points[static_cast<std::size_t>(t[1])];
    const auto& d = frame.reference_points[static_cast<std::size_t>(t[2])];
    const double area =
        0.5 * std::abs((b[0] - a[0]) * (d[1] - a[1]) - (d[0] - a[0]) * (b[1] - a[1]));
    frame.mesh.cell_mass[c] = frame.mesh.density[c] * area;
  }
  return frame;
}

CrackArrays readCrackArrays(const VtuFile& vtu) {
  CrackArrays a;
  a.break_time = vtu.cellArrayDouble("break_time");
  a.damage = vtu.cellArrayDouble("damage");
  a.dissipated = vtu.cellArrayDouble("dissipated");
  a.mode = vtu.cellArrayInt("mode");
  a.kind = vtu.cellArrayInt("kind");
  a.layer = vtu.cellArrayInt("layer");
  a.broken = vtu.cellArrayInt("broken");
  a.has_displacement = vtu.hasPointArray("displacement");
  a.displacement = a.has_displacement ? vtu.pointArrayDouble("displacement", 3)
                                      : std::vector<double>(3 * vtu.pointCount(), 0.0);
  return a;
}

CrackJoints readCrackJoints(const fs::path& path) {
  const VtuFile vtu(path);
  CrackJoints result;
  std::vector<CrackJoint>& joints = result.joints;
  if (vtu.cellCount() == 0) return result;
  for (int type : vtu.cellTypes())
    if (type != kVtkLine)
      throw InputError(path.string(), fmt::format("has cells of VTK type {}, not lines", type));
  const auto points = vtu.points();
  const auto cells = vtu.cells();
  const CrackArrays arrays = readCrackArrays(vtu);
  const auto& [break_time, damage, dissipated, mode, kind, layer, broken, has_displacement,
               displacement] = arrays;
  result.has_reference = has_displacement;
  joints.resize(vtu.cellCount());
  for (std::size_t c = 0; c < joints.size(); ++c) {
    const auto first = static_cast<std::size_t>(cells.offsets[c]);
    if (cells.offsets[c + 1] - cells.offsets[c] != 2)
      throw InputError(path.string(), fmt::format("line cell {} does not have two points", c));
    const auto ia = cells.connectivity[first];
    const auto ib = cells.connectivity[first + 1];
    for (auto node : {ia, ib})
      if (node < 0 || static_cast<std::size_t>(node) >= points.size())
        throw InputError(path.string(),
                         fmt::format("cell {} names point {} of {}", c, node, points.size()));
    const auto& a = points[static_cast<std::size_t>(ia)];
    const auto& b = points[static_cast<std::size_t>(ib)];
    CrackJoint& j = joints[c];
    j.segment = {{a[0], a[1]}, {b[0], b[1]}, break_time[c], layer[c], kind[c], mode[c]};
    j.reference = j.segment;
    const auto da = 3 * static_cast<std::size_t>(ia);
    const auto db = 3 * static_cast<std::size_t>(ib);
    j.reference.a = {a[0] - displacement[da], a[1] - displacement[da + 1]};
    j.reference.b = {b[0] - displacement[db], b[1] - displacement[db + 1]};
    j.broken = broken[c] >= 1;
    j.damage = damage[c];
    j.dissipated = dissipated[c];
  }
  return result;
}

}  // namespace fdem::postprocess
