// Frames as VTK XML unstructured grids (what ParaView opens), the .pvd collection VTK does not
// write itself, and the CSV and JSON logs; every file renamed into place when complete.
#include "fdem/solver/output.hpp"

#include <fmt/format.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <cmath>
#include <fstream>

#include "fdem/common/error.hpp"
#include "fdem/common/files.hpp"

namespace fdem::solver {
namespace fs = std::filesystem;

namespace {

vtkNew<vtkDoubleArray> namedArray(const char* name, int components, vtkIdType tuples) {
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(tuples);
  return a;
}

}  // namespace

ResultsWriter::ResultsWriter(fs::path dir) : dir_(std::move(dir)) {
  fs::create_directories(dir_);
}

void ResultsWriter::writeFrame(double time, const SolverModel& model,
                               std::span<const double> contact_force) {
  const NodeState& nodes = model.nodes;
  const ElementState& el = model.elements;
  const auto nn = static_cast<vtkIdType>(nodes.count());
  const auto ne = static_cast<vtkIdType>(el.count());

  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(nn);
  auto displacement = namedArray("displacement", 3, nn);
  auto velocity = namedArray("velocity", 3, nn);
  for (vtkIdType i = 0; i < nn; ++i) {
    points->SetPoint(i, nodes.x[2 * i], nodes.x[2 * i + 1], 0.0);
    displacement->SetTuple3(i, nodes.x[2 * i] - nodes.x0[2 * i],
                            nodes.x[2 * i + 1] - nodes.x0[2 * i + 1], 0.0);
    velocity->SetTuple3(i, nodes.v[2 * i], nodes.v[2 * i + 1], 0.0);
  }
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(points);
  grid->Allocate(ne);
  for (vtkIdType e = 0; e < ne; ++e) {
    const vtkIdType ids[3] = {el.nodes[3 * e], el.nodes[3 * e + 1], el.nodes[3 * e + 2]};
    grid->InsertNextCell(VTK_TRIANGLE, 3, ids);
  }
  grid->GetPointData()->AddArray(displacement);
  grid->GetPointData()->AddArray(velocity);
  if (!contact_force.empty()) {
    auto contact = namedArray("contact_force", 3, nn);
    for (vtkIdType i = 0; i < nn; ++i)
      contact->SetTuple3(i, contact_force[2 * i], contact_force[2 * i + 1], 0.0);
    grid->GetPointData()->AddArray(contact);
  }

  auto stress = namedArray("stress", 9, ne);
  auto von_mises = namedArray("von_mises", 1, ne);
  auto principal = namedArray("max_principal_stress", 1, ne);
  vtkNew<vtkIntArray> material, body, ply;
  material->SetName("material");
  body->SetName("body");
  ply->SetName("ply");
  material->SetNumberOfValues(ne);
  body->SetNumberOfValues(ne);
  ply->SetNumberOfValues(ne);
  for (vtkIdType e = 0; e < ne; ++e) {
    const double* s = &el.stress[4 * e];  // xx, yy, xy, zz
    const double tensor[9] = {s[0], s[2], 0.0, s[2], s[1], 0.0, 0.0, 0.0, s[3]};
    stress->SetTuple(e, tensor);
    const double vm =
        std::sqrt(0.5 * ((s[0] - s[1]) * (s[0] - s[1]) + (s[1] - s[3]) * (s[1] - s[3]) +
                         (s[3] - s[0]) * (s[3] - s[0])) +
                  3.0 * s[2] * s[2]);
    von_mises->SetValue(e, vm);
    const double centre = 0.5 * (s[0] + s[1]);
    const double radius = std::hypot(0.5 * (s[0] - s[1]), s[2]);
    principal->SetValue(e, std::max(centre + radius, s[3]));
    material->SetValue(e, el.material[e]);
    body->SetValue(e, el.body[e]);
    ply->SetValue(e, el.ply[e]);
  }
  grid->GetCellData()->AddArray(stress);
  grid->GetCellData()->AddArray(von_mises);
  grid->GetCellData()->AddArray(principal);
  grid->GetCellData()->AddArray(material);
  grid->GetCellData()->AddArray(body);
  grid->GetCellData()->AddArray(ply);

  const std::string name = fmt::format("frame_{:05d}.vtu", frames_.size());
  const fs::path final_path = dir_ / name;
  const fs::path temp = dir_ / (".tmp-" + name);
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetFileName(temp.string().c_str());
  writer->SetInputData(grid);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1) throw InternalError("could not write " + final_path.string());
  fs::rename(temp, final_path);
  frames_.emplace_back(time, name);

  std::string pvd =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  for (const auto& [t, file] : frames_)
    pvd += fmt::format("    <DataSet timestep=\"{:.9g}\" group=\"\" part=\"0\" file=\"{}\"/>\n", t,
                       file);
  pvd += "  </Collection>\n</VTKFile>\n";
  writeFileAtomically(dir_ / "frames.pvd", pvd);
}

void ResultsWriter::writeEnergy(const std::vector<EnergySample>& samples) {
  std::string csv =
      "time,kinetic,strain,joint,fracture,dissipated,contact,friction,external_work,internal_work,"
      "joint_work,total,balance_error\n";
  for (const EnergySample& s : samples) {
    const EnergyLedger& l = s.ledger;
    csv += fmt::format(
        "{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.6g}"
        "\n",
        s.time, l.kinetic, l.strain, l.joint_stored, l.fracture, l.dissipated(),
        l.contact_normal_work, l.contact_friction_work, l.external_work, l.internal_work,
        l.joint_work, l.total(), l.balanceError());
  }
  writeFileAtomically(dir_ / "energy.csv", csv);
}

void ResultsWriter::writeImpactor(const std::vector<ImpactorSample>& samples) {
  std::string csv = "time,force_x,force_y,position_x,position_y,velocity_x,velocity_y\n";
  for (const ImpactorSample& s : samples) {
    csv += fmt::format("{:.9g},{:.9g},{:.9g},{:.12g},{:.12g},{:.9g},{:.9g}\n", s.time, s.force[0],
                       s.force[1], s.position[0], s.position[1], s.velocity[0], s.velocity[1]);
  }
  writeFileAtomically(dir_ / "impactor.csv", csv);
}

void ResultsWriter::writeRunJson(const nlohmann::json& run) {
  writeFileAtomically(dir_ / "run.json", run.dump(2) + "\n");
}

}  // namespace fdem::solver
