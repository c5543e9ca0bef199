// mesh_preview.vtu, written with VTK's XML writer so ParaView opens it as it is.
#include "fdem/preprocess/preview.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include "fdem/common/error.hpp"
#include "fdem/preprocess/checks.hpp"

namespace fdem::preprocess {

void writeMeshPreview(const MeshData& mesh, const std::filesystem::path& path) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();  // VTK's default float would round sub-micrometre features
  points->SetNumberOfPoints(static_cast<vtkIdType>(mesh.nodes.size()));
  for (std::size_t i = 0; i < mesh.nodes.size(); ++i)
    points->SetPoint(static_cast<vtkIdType>(i), mesh.nodes[i].data());

  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(points);
  const int npc = mesh.nodesPerCell();
  const int type = mesh.dimension == 2 ? VTK_TRIANGLE : VTK_TETRA;
  grid->Allocate(static_cast<vtkIdType>(mesh.cells.size()));
  vtkIdType ids[4];
  for (const auto& c : mesh.cells) {
    for (int k = 0; k < npc; ++k) ids[k] = static_cast<vtkIdType>(c[k]);
    grid->InsertNextCell(type, npc, ids);
  }

  const auto n = static_cast<vtkIdType>(mesh.cells.size());
  vtkNew<vtkIntArray> ply, body;
  vtkNew<vtkUnsignedCharArray> fracture;
  vtkNew<vtkDoubleArray> quality;
  ply->SetName("ply");
  body->SetName("body");
  fracture->SetName("fracture_zone");
  quality->SetName("quality");
  ply->SetNumberOfValues(n);
  body->SetNumberOfValues(n);
  fracture->SetNumberOfValues(n);
  quality->SetNumberOfValues(n);
  const std::vector<double> q = elementQuality(mesh);
  for (vtkIdType c = 0; c < n; ++c) {
    ply->SetValue(c, mesh.cell_ply[c]);
    body->SetValue(c, mesh.cell_body[c]);
    fracture->SetValue(c, mesh.cell_fracture[c]);
    quality->SetValue(c, q[c]);
  }
  grid->GetCellData()->AddArray(ply);
  grid->GetCellData()->AddArray(body);
  grid->GetCellData()->AddArray(fracture);
  grid->GetCellData()->AddArray(quality);

  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetFileName(path.string().c_str());
  writer->SetInputData(grid);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1) throw InternalError("could not write " + path.string());
}

}  // namespace fdem::preprocess
