// libFuzzer target: the solver's .msh reader (gmsh parses the file, fdem checks groups, cells and
// nodes). gmsh reads a path, so each input is written to a scratch file first.
#include <cstddef>
#include <cstdint>

#include "fdem/solver/mesh_reader.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fdem::fuzz::ScratchFile scratch("msh", ".msh");
  const auto& path = scratch.write(data, size);
  fdem::fuzz::expectCleanOrInputError([&] {
    const fdem::solver::MeshModel mesh = fdem::solver::readMesh(path);
    // What the solver relies on in a mesh readMesh accepted: every cell's nodes exist.
    for (const std::int32_t n : mesh.cell_nodes)
      if (n < 0 || static_cast<std::size_t>(n) >= mesh.nodeCount())
        fdem::fuzz::internalFailure("invariant", "readMesh returned a cell with a bad node index");
  });
  return 0;
}
