// libFuzzer target: the solver's .msh reader (fdem's parser of .msh 2.2 and 4.1, text and binary,
// then the checks of groups, cells and nodes), on the bytes in memory as readMesh reads them.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fdem/solver/mesh_reader.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  fdem::fuzz::expectCleanOrInputError([&] {
    const fdem::solver::MeshModel mesh = fdem::solver::readMeshBytes(bytes, "fuzz.msh");
    // What the solver relies on in a mesh readMesh accepted: every cell's nodes exist.
    for (const std::int32_t n : mesh.cell_nodes)
      if (n < 0 || static_cast<std::size_t>(n) >= mesh.nodeCount())
        fdem::fuzz::internalFailure("invariant", "readMesh returned a cell with a bad node index");
  });
  return 0;
}
