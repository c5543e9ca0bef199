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

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <string_view>

#include "fdem/common/error.hpp"
#include "fdem/common/files.hpp"
#include "fdem/solver/checkpoint.hpp"
#include "fdem/solver/fracture/fragments.hpp"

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

vtkNew<vtkIntArray> namedIntArray(const char* name, vtkIdType tuples) {
  vtkNew<vtkIntArray> a;
  a->SetName(name);
  a->SetNumberOfValues(tuples);
  return a;
}

// Writes a grid as compressed appended VTK XML under a temporary name, then renames it.
void writeGrid(vtkUnstructuredGrid* grid, const fs::path& final_path) {
  const fs::path temp = final_path.parent_path() / (".tmp-" + final_path.filename().string());
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetFileName(temp.string().c_str());
  writer->SetInputData(grid);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1) throw InternalError("could not write " + final_path.string());
  fs::rename(temp, final_path);
}

std::string collection(const std::vector<std::pair<double, std::string>>& files) {
  std::string pvd =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  for (const auto& [t, file] : files)
    pvd += fmt::format("    <DataSet timestep=\"{:.9g}\" group=\"\" part=\"0\" file=\"{}\"/>\n", t,
                       file);
  pvd += "  </Collection>\n</VTKFile>\n";
  return pvd;
}

// The cell arrays of a cracks file (docs/output.md "Crack arrays"), one value per shown joint, 2D
// and 3D alike.
struct CrackArrays {
  explicit CrackArrays(vtkIdType n)
      : break_time(namedArray("break_time", 1, n)),
        damage(namedArray("damage", 1, n)),
        dissipated(namedArray("dissipated", 1, n)),
        mode(namedIntArray("mode", n)),
        kind(namedIntArray("kind", n)),
        layer(namedIntArray("layer", n)),
        broken(namedIntArray("broken", n)) {}
  void set(vtkIdType c, double time, double d, double energy, int m, JointKind k, int ply, int b) {
    break_time->SetValue(c, time);
    damage->SetValue(c, d);
    dissipated->SetValue(c, energy);
    mode->SetValue(c, m);
    kind->SetValue(c, static_cast<int>(k));
    layer->SetValue(c, ply);
    broken->SetValue(c, b);
  }
  void addTo(vtkUnstructuredGrid* grid) const {
    for (vtkDataArray* a :
         {static_cast<vtkDataArray*>(break_time), static_cast<vtkDataArray*>(damage),
          static_cast<vtkDataArray*>(dissipated), static_cast<vtkDataArray*>(mode),
          static_cast<vtkDataArray*>(kind), static_cast<vtkDataArray*>(layer),
          static_cast<vtkDataArray*>(broken)})
      grid->GetCellData()->AddArray(a);
  }
  vtkNew<vtkDoubleArray> break_time, damage, dissipated;
  vtkNew<vtkIntArray> mode, kind, layer, broken;
};

// Broken and damaged joints as line cells from the mid-point of one end (nodes 0 and 3) to the
// other's (1 and 2), in the current configuration.
vtkNew<vtkUnstructuredGrid> crackGrid(const SolverModel& model) {
  const JointState& j = model.joints;
  const std::vector<double>& x = model.nodes.x;
  std::vector<std::size_t> shown;
  for (std::size_t k = 0; k < j.count(); ++k) {
    if (jointDamage(j, k) > 0.0) shown.push_back(k);
  }
  const auto n = static_cast<vtkIdType>(shown.size());
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(2 * n);
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(points);
  grid->Allocate(n);
  CrackArrays arrays(n);
  // The line's ends moved by this from the reference configuration: analyses that measure
  // against the original surfaces (crack classes, cone angle) work on points − displacement.
  auto displacement = namedArray("displacement", 3, 2 * n);
  const std::vector<double>& x0 = model.nodes.x0;
  for (vtkIdType c = 0; c < n; ++c) {
    const std::size_t k = shown[static_cast<std::size_t>(c)];
    const std::int32_t* nd = &j.nodes[4 * k];
    auto mid = [&](int a, int b, int d) {
      return 0.5 * (x[2 * static_cast<std::size_t>(nd[a]) + static_cast<std::size_t>(d)] +
                    x[2 * static_cast<std::size_t>(nd[b]) + static_cast<std::size_t>(d)]);
    };
    points->SetPoint(2 * c, mid(0, 3, 0), mid(0, 3, 1), 0.0);
    points->SetPoint(2 * c + 1, mid(1, 2, 0), mid(1, 2, 1), 0.0);
    auto moved = [&](int a, int b, int d) {
      const auto ia = 2 * static_cast<std::size_t>(nd[a]) + static_cast<std::size_t>(d);
      const auto ib = 2 * static_cast<std::size_t>(nd[b]) + static_cast<std::size_t>(d);
      return 0.5 * ((x[ia] - x0[ia]) + (x[ib] - x0[ib]));
    };
    displacement->SetTuple3(2 * c, moved(0, 3, 0), moved(0, 3, 1), 0.0);
    displacement->SetTuple3(2 * c + 1, moved(1, 2, 0), moved(1, 2, 1), 0.0);
    const vtkIdType ids[2] = {2 * c, 2 * c + 1};
    grid->InsertNextCell(VTK_LINE, 2, ids);
    arrays.set(c, j.break_time[k], jointDamage(j, k), j.dissipated[k], j.mode[k],
               model.joint_materials[static_cast<std::size_t>(j.material[k])].kind,
               model.elements.ply[static_cast<std::size_t>(j.elements[2 * k])], j.broken[k]);
  }
  arrays.addTo(grid);
  grid->GetPointData()->AddArray(displacement);
  return grid;
}

// Damaged and broken facet joints as triangles at their mid-surface (the mean of the two sides'
// nodes at each vertex), in the current configuration, with the 2D crack arrays.
vtkNew<vtkUnstructuredGrid> crackGrid3(const TetModel& model, const TetFracture& fracture) {
  const TetJointState& j = fracture.joints();
  const std::vector<double>& x = model.nodes.x;
  const std::vector<double>& x0 = model.nodes.x0;
  std::vector<std::size_t> shown;
  for (std::size_t k = 0; k < j.count(); ++k)
    if (tetJointDamage(j, k) > 0.0) shown.push_back(k);
  const auto n = static_cast<vtkIdType>(shown.size());
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(3 * n);
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(points);
  grid->Allocate(n);
  CrackArrays arrays(n);
  auto displacement = namedArray("displacement", 3, 3 * n);
  const auto& materials = fracture.settings().materials;
  for (vtkIdType c = 0; c < n; ++c) {
    const std::size_t k = shown[static_cast<std::size_t>(c)];
    const std::int32_t* nd = &j.nodes[TetJointState::kNodes * k];
    for (int v = 0; v < 3; ++v) {
      const auto a = 3 * static_cast<std::size_t>(nd[v]);
      const auto b = 3 * static_cast<std::size_t>(nd[3 + v]);
      double mid[3], moved[3];
      for (std::size_t d = 0; d < 3; ++d) {
        mid[d] = 0.5 * (x[a + d] + x[b + d]);
        moved[d] = 0.5 * ((x[a + d] - x0[a + d]) + (x[b + d] - x0[b + d]));
      }
      points->SetPoint(3 * c + v, mid);
      displacement->SetTuple(3 * c + v, moved);
    }
    const vtkIdType ids[3] = {3 * c, 3 * c + 1, 3 * c + 2};
    grid->InsertNextCell(VTK_TRIANGLE, 3, ids);
    arrays.set(c, j.break_time[k], tetJointDamage(j, k), j.dissipated[k], j.mode[k],
               materials[static_cast<std::size_t>(j.material[k])].kind,
               model.tets.ply[static_cast<std::size_t>(j.elements[2 * k])], j.broken[k]);
  }
  arrays.addTo(grid);
  grid->GetPointData()->AddArray(displacement);
  return grid;
}

// Whether a file name is one a run writes (or a temporary of one): a run into a folder of an
// earlier one removes them, or that run's later frames and cracks would pass for this one's.
bool isRunOutput(std::string name) {
  if (name.rfind(".tmp-", 0) == 0) {
    name.erase(0, 5);
    // writeFileAtomically's ".tmp-<pid>.name"
    const std::size_t digits = name.find_first_not_of("0123456789");
    if (digits != std::string::npos && digits > 0 && name[digits] == '.') name.erase(0, digits + 1);
  }
  const auto numbered = [&](std::string_view prefix) {
    return name.size() > prefix.size() + 4 && name.rfind(prefix, 0) == 0 &&
           name.ends_with(".vtu") &&
           std::all_of(name.begin() + static_cast<std::ptrdiff_t>(prefix.size()), name.end() - 4,
                       [](char c) { return c >= '0' && c <= '9'; });
  };
  return name == "run.json" || name == "frames.pvd" || name == "cracks.pvd" ||
         name == kCheckpointFileName || name == "cracks.vtu" || name == "energy.csv" ||
         name == "impactor.csv" || numbered("frame_") || numbered("cracks_");
}

}  // namespace

ResultsWriter::ResultsWriter(fs::path dir) : dir_(std::move(dir)) {
  fs::create_directories(dir_);
  // run.json first: from here on the folder is recognisably not a finished run's.
  fs::remove(dir_ / "run.json");
  std::vector<fs::path> stale;
  for (const fs::directory_entry& e : fs::directory_iterator(dir_))
    if (e.is_regular_file() && isRunOutput(e.path().filename().string())) stale.push_back(e.path());
  for (const fs::path& p : stale) fs::remove(p);
}

ResultsWriter::ResultsWriter(fs::path dir, FileList frames, FileList cracks)
    : dir_(std::move(dir)), frames_(std::move(frames)), cracks_(std::move(cracks)) {
  // Everything the checkpoint lists must still be there, checked before anything is removed.
  for (const FileList* list : {&frames_, &cracks_})
    for (const auto& f : *list)
      if (!fs::is_regular_file(dir_ / f.second))
        throw InputError((dir_ / f.second).string(),
                         "is missing: the checkpoint lists it among the outputs of the run to "
                         "continue; solve again without --restart");
  fs::remove(dir_ / "run.json");
  std::set<std::string> kept{"frames.pvd", "cracks.pvd", kCheckpointFileName, "energy.csv",
                             "impactor.csv"};
  for (const FileList* list : {&frames_, &cracks_})
    for (const auto& f : *list) kept.insert(f.second);
  std::vector<fs::path> stale;
  for (const fs::directory_entry& e : fs::directory_iterator(dir_)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && isRunOutput(name) &&
        (name.rfind(".tmp-", 0) == 0 || !kept.contains(name)))
      stale.push_back(e.path());
  }
  for (const fs::path& p : stale) fs::remove(p);
  writeFileAtomically(dir_ / "frames.pvd", collection(frames_));
  if (!cracks_.empty()) {
    writeFileAtomically(dir_ / "cracks.pvd", collection(cracks_));
    fs::copy_file(dir_ / cracks_.back().second, dir_ / ".tmp-cracks.vtu",
                  fs::copy_options::overwrite_existing);
    fs::rename(dir_ / ".tmp-cracks.vtu", dir_ / "cracks.vtu");
  }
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
  // Mass density per cell, so that `fdem post` finds fragment masses in the frames alone.
  auto density = namedArray("density", 1, ne);
  // Stored energy per cell, so that `fdem post` can say how much of the impact each ply holds.
  auto strain_energy = namedArray("strain_energy", 1, ne);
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
    density->SetValue(e, model.laws[static_cast<std::size_t>(el.material[e])].density);
    strain_energy->SetValue(e, el.strain_energy[static_cast<std::size_t>(e)]);
  }
  grid->GetCellData()->AddArray(stress);
  grid->GetCellData()->AddArray(von_mises);
  grid->GetCellData()->AddArray(principal);
  grid->GetCellData()->AddArray(material);
  grid->GetCellData()->AddArray(body);
  grid->GetCellData()->AddArray(ply);
  grid->GetCellData()->AddArray(density);
  grid->GetCellData()->AddArray(strain_energy);

  if (model.joints.count() > 0) {
    std::vector<double> damage;
    std::vector<std::int32_t> fragment;
    elementDamage(model.joints, el.count(), damage);
    labelFragments(nodes.count(), el.nodes, model.joints, fragment);
    auto damage_array = namedArray("damage", 1, ne);
    auto fragment_array = namedIntArray("fragment", ne);
    for (vtkIdType e = 0; e < ne; ++e) {
      damage_array->SetValue(e, damage[static_cast<std::size_t>(e)]);
      fragment_array->SetValue(e, fragment[static_cast<std::size_t>(e)]);
    }
    grid->GetCellData()->AddArray(damage_array);
    grid->GetCellData()->AddArray(fragment_array);

    writeCracks(time, crackGrid(model));
  }

  const std::string name = fmt::format("frame_{:05d}.vtu", frames_.size());
  writeGrid(grid, dir_ / name);
  frames_.emplace_back(time, name);
  writeFileAtomically(dir_ / "frames.pvd", collection(frames_));
}

void ResultsWriter::writeCracks(double time, vtkUnstructuredGrid* grid) {
  const std::string cracks = fmt::format("cracks_{:05d}.vtu", frames_.size());
  writeGrid(grid, dir_ / cracks);
  cracks_.emplace_back(time, cracks);
  writeFileAtomically(dir_ / "cracks.pvd", collection(cracks_));
  // The final state under a fixed name: each frame's cracks replace it.
  fs::copy_file(dir_ / cracks, dir_ / ".tmp-cracks.vtu", fs::copy_options::overwrite_existing);
  fs::rename(dir_ / ".tmp-cracks.vtu", dir_ / "cracks.vtu");
}

void ResultsWriter::writeFrame(double time, const TetModel& model, const TetFracture* fracture) {
  const NodeState& nodes = model.nodes;
  const TetState& tets = model.tets;
  const auto nn = static_cast<vtkIdType>(nodes.count());
  const auto ne = static_cast<vtkIdType>(tets.count());

  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(nn);
  auto displacement = namedArray("displacement", 3, nn);
  auto velocity = namedArray("velocity", 3, nn);
  for (vtkIdType i = 0; i < nn; ++i) {
    const double* x = &nodes.x[3 * i];
    const double* x0 = &nodes.x0[3 * i];
    points->SetPoint(i, x[0], x[1], x[2]);
    displacement->SetTuple3(i, x[0] - x0[0], x[1] - x0[1], x[2] - x0[2]);
    velocity->SetTuple3(i, nodes.v[3 * i], nodes.v[3 * i + 1], nodes.v[3 * i + 2]);
  }
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(points);
  grid->Allocate(ne);
  for (vtkIdType e = 0; e < ne; ++e) {
    const vtkIdType ids[4] = {tets.nodes[4 * e], tets.nodes[4 * e + 1], tets.nodes[4 * e + 2],
                              tets.nodes[4 * e + 3]};
    grid->InsertNextCell(VTK_TETRA, 4, ids);
  }
  grid->GetPointData()->AddArray(displacement);
  grid->GetPointData()->AddArray(velocity);

  // Six components in ParaView's order of a symmetric tensor (XX YY ZZ XY YZ XZ), which is the
  // solver's own (TetState::stress).
  auto stress = namedArray("stress", 6, ne);
  const char* components[6] = {"XX", "YY", "ZZ", "XY", "YZ", "XZ"};
  for (int c = 0; c < 6; ++c) stress->SetComponentName(c, components[c]);
  auto von_mises = namedArray("von_mises", 1, ne);
  auto principal = namedArray("max_principal_stress", 1, ne);
  auto density = namedArray("density", 1, ne);
  auto strain_energy = namedArray("strain_energy", 1, ne);
  auto material = namedIntArray("material", ne);
  auto body = namedIntArray("body", ne);
  auto ply = namedIntArray("ply", ne);
  for (vtkIdType e = 0; e < ne; ++e) {
    const double* s = &tets.stress[6 * e];  // xx, yy, zz, xy, yz, zx
    stress->SetTuple(e, s);
    const double vm =
        std::sqrt(0.5 * ((s[0] - s[1]) * (s[0] - s[1]) + (s[1] - s[2]) * (s[1] - s[2]) +
                         (s[2] - s[0]) * (s[2] - s[0])) +
                  3.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]));
    von_mises->SetValue(e, vm);
    Eigen::Matrix3d sigma;
    sigma << s[0], s[3], s[5], s[3], s[1], s[4], s[5], s[4], s[2];
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(sigma, Eigen::EigenvaluesOnly);
    principal->SetValue(e, eig.eigenvalues()(2));
    const auto k = static_cast<std::size_t>(e);
    material->SetValue(e, tets.material[k]);
    body->SetValue(e, tets.body[k]);
    ply->SetValue(e, tets.ply[k]);
    density->SetValue(e, model.laws[static_cast<std::size_t>(tets.material[k])].density);
    strain_energy->SetValue(e, tets.strain_energy[k]);
  }
  for (vtkDataArray* a :
       {static_cast<vtkDataArray*>(stress), static_cast<vtkDataArray*>(von_mises),
        static_cast<vtkDataArray*>(principal), static_cast<vtkDataArray*>(material),
        static_cast<vtkDataArray*>(body), static_cast<vtkDataArray*>(ply),
        static_cast<vtkDataArray*>(density), static_cast<vtkDataArray*>(strain_energy)})
    grid->GetCellData()->AddArray(a);

  if (fracture != nullptr && fracture->enabled()) {
    std::vector<double> damage;
    std::vector<std::int32_t> fragment;
    fracture->elementDamage(tets.count(), damage);
    fracture->fragments(model, fragment);
    auto damage_array = namedArray("damage", 1, ne);
    auto fragment_array = namedIntArray("fragment", ne);
    for (vtkIdType e = 0; e < ne; ++e) {
      damage_array->SetValue(e, damage[static_cast<std::size_t>(e)]);
      fragment_array->SetValue(e, fragment[static_cast<std::size_t>(e)]);
    }
    grid->GetCellData()->AddArray(damage_array);
    grid->GetCellData()->AddArray(fragment_array);
    if (fracture->joints().count() > 0) writeCracks(time, crackGrid3(model, *fracture));
  }

  const std::string name = fmt::format("frame_{:05d}.vtu", frames_.size());
  writeGrid(grid, dir_ / name);
  frames_.emplace_back(time, name);
  writeFileAtomically(dir_ / "frames.pvd", collection(frames_));
}

nlohmann::json brokenJointsByPly(const Scene& scene, std::span<const std::uint8_t> broken,
                                 std::span<const std::int32_t> joint_elements,
                                 std::span<const std::int32_t> element_ply,
                                 std::span<const std::int32_t> joint_material,
                                 std::span<const JointMaterial> materials) {
  nlohmann::json by = nlohmann::json::object();
  const char* kinds[] = {"crack", "interface", "tear"};
  for (std::size_t j = 0; j < broken.size(); ++j) {
    if (!broken[j]) continue;
    const int ply = element_ply[static_cast<std::size_t>(joint_elements[2 * j])];
    const std::string layer =
        ply >= 0 && static_cast<std::size_t>(ply) < scene.geometry.plies.size()
            ? scene.geometry.plies[static_cast<std::size_t>(ply)].name
            : "other";
    const auto kind =
        static_cast<std::size_t>(materials[static_cast<std::size_t>(joint_material[j])].kind);
    auto& entry = by[layer];
    if (entry.is_null()) entry = nlohmann::json::object();
    entry[kinds[kind]] = entry.value(kinds[kind], 0) + 1;
  }
  return by;
}

void ResultsWriter::writeEnergy(const std::vector<EnergySample>& samples) {
  std::string csv =
      "time,kinetic,strain,joint,fracture,joint_friction,dissipated,contact,friction,external_work,"
      "internal_work,joint_work,activation,total,balance_error\n";
  for (const EnergySample& s : samples) {
    const EnergyLedger& l = s.ledger;
    csv += fmt::format(
        "{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}"
        ",{:.9g},"
        "{:.6g}\n",
        s.time, l.kinetic, l.strain, l.joint_stored, l.fracture, l.joint_friction, l.dissipated(),
        l.contact_normal_work, l.contact_friction_work, l.external_work, l.internal_work,
        l.joint_work, l.activation, l.total(), l.balanceError());
  }
  writeFileAtomically(dir_ / "energy.csv", csv);
}

void ResultsWriter::writeImpactor(const std::vector<ImpactorSample>& samples) {
  std::string csv =
      "time,force_x,force_y,position_x,position_y,velocity_x,velocity_y,mean_force_x,mean_force_y,"
      "contact_half_width\n";
  for (const ImpactorSample& s : samples) {
    csv += fmt::format("{:.9g},{:.9g},{:.9g},{:.12g},{:.12g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n",
                       s.time, s.force[0], s.force[1], s.position[0], s.position[1], s.velocity[0],
                       s.velocity[1], s.mean_force[0], s.mean_force[1], s.contact_half_width);
  }
  writeFileAtomically(dir_ / "impactor.csv", csv);
}

void ResultsWriter::writeImpactor(const std::vector<ImpactorSample3>& samples, bool with_force) {
  std::string csv = "time,position_x,position_y,position_z,velocity_x,velocity_y,velocity_z";
  csv += with_force ? ",force_x,force_y,force_z\n" : "\n";
  for (const ImpactorSample3& s : samples) {
    csv += fmt::format("{:.9g},{:.12g},{:.12g},{:.12g},{:.9g},{:.9g},{:.9g}", s.time, s.position[0],
                       s.position[1], s.position[2], s.velocity[0], s.velocity[1], s.velocity[2]);
    csv += with_force ? fmt::format(",{:.9g},{:.9g},{:.9g}\n", s.force[0], s.force[1], s.force[2])
                      : "\n";
  }
  writeFileAtomically(dir_ / "impactor.csv", csv);
}

void ResultsWriter::writeRunJson(const nlohmann::json& run) {
  writeFileAtomically(dir_ / "run.json", run.dump(2) + "\n");
}

}  // namespace fdem::solver
