// A ParaView preview of a mesh: mesh_preview.vtu with cell data ply, body, fracture_zone, quality.
#pragma once

#include <filesystem>

#include "fdem/preprocess/mesh_data.hpp"

namespace fdem::preprocess {

void writeMeshPreview(const MeshData& mesh, const std::filesystem::path& path);

}  // namespace fdem::preprocess
