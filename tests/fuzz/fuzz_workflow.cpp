// libFuzzer target: the workflow reader (a workflow or a file of studies, as `fdem run` and
// `fdem check` read them): parsing, overrides, sweep expansion, and every case's scene validated.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fdem/workflows/workflow.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // The pretend path puts the input beside tests/data/workflows' own, so that a relative
  // `scene: ../small_2d.yaml` resolves to a real scene as in those files.
  const std::string path = FDEM_FUZZ_WORKFLOW_DIR "/fuzz_input.yaml";
  fdem::fuzz::expectCleanOrInputError([&] {
    // fdem run reads a file of studies with parseStudies and any other with parseWorkflow (which
    // refuses `studies`): an input that cannot be a file of studies goes to parseWorkflow only.
    if (std::string_view(text).find("studies") != std::string_view::npos)
      (void)fdem::workflows::parseStudies(text, path);
    else
      (void)fdem::workflows::parseWorkflow(text, path);
  });
  return 0;
}
