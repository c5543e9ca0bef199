// libFuzzer target: the scene reader (a YAML text to a validated Scene), as `fdem check`, `mesh`
// and `solve` read a scene file after its size and file-type checks.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fdem/common/params.hpp"
#include "fdem/common/scene.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fdem::fuzz::expectCleanOrInputError([&] {
    const std::string text(reinterpret_cast<const char*>(data), size);
    const fdem::Scene scene = fdem::parseScene(fdem::InputDocument::fromString(text, "fuzz.yaml"));
    // A valid scene must be usable: later stages look its materials up by name, and a name the
    // validation let through without a material is an InternalError there.
    for (const fdem::Ply& ply : scene.geometry.plies) (void)scene.material(ply.material);
    if (scene.impactor.present) (void)scene.material(scene.impactor.material);
  });
  return 0;
}
