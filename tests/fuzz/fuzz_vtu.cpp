// libFuzzer target: the frame readers of `fdem post`: a .vtu through VtuFile (every accessor and
// every array it lists), readResultsFrame and readCrackJoints, and the same bytes as a .pvd
// through readPvd. VTK reads a path, so each input is written to scratch files first.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fdem/postprocess/results_dir.hpp"
#include "fdem/postprocess/vtu_reader.hpp"
#include "fuzz_support.hpp"

namespace {

namespace post = fdem::postprocess;

// Every array as double and as int, with 1 and 3 components: each call must return or refuse the
// shape with an InputError, whatever the array's type and size.
void readEveryArray(const post::VtuFile& f) {
  for (const std::string& name : f.cellArrayNames())
    for (const int components : {1, 3}) {
      fdem::fuzz::expectCleanOrInputError([&] { (void)f.cellArrayDouble(name, components); });
      fdem::fuzz::expectCleanOrInputError([&] { (void)f.cellArrayInt(name, components); });
    }
  for (const std::string& name : f.pointArrayNames())
    for (const int components : {1, 3}) {
      fdem::fuzz::expectCleanOrInputError([&] { (void)f.pointArrayDouble(name, components); });
      fdem::fuzz::expectCleanOrInputError([&] { (void)f.pointArrayInt(name, components); });
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fdem::fuzz::ScratchFile vtu("vtu", ".vtu");
  static const fdem::fuzz::ScratchFile pvd("pvd", ".pvd");
  const auto& vtu_path = vtu.write(data, size);
  fdem::fuzz::expectCleanOrInputError([&] {
    const post::VtuFile f(vtu_path);
    (void)f.points();
    (void)f.cellTypes();
    const post::CellConnectivity c = f.cells();
    if (c.offsets.size() != f.cellCount() + 1 || c.types.size() != f.cellCount())
      fdem::fuzz::internalFailure("invariant", "VtuFile::cells() does not match cellCount()");
    readEveryArray(f);
  });
  fdem::fuzz::expectCleanOrInputError([&] { (void)post::readResultsFrame(vtu_path); });
  fdem::fuzz::expectCleanOrInputError([&] { (void)post::readCrackJoints(vtu_path); });
  const auto& pvd_path = pvd.write(data, size);
  fdem::fuzz::expectCleanOrInputError([&] { (void)post::readPvd(pvd_path); });
  return 0;
}
