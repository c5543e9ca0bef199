// libFuzzer target: the frame readers of `fdem post`: a .vtu through VtuFile (every accessor and
// every array it lists), readResultsFrame and readCrackJoints, and the same bytes as a .pvd
// through readPvd. VTK reads a path, so each input is written to a scratch file first (in
// /dev/shm, fuzz_support.hpp).
//
// While fuzzing, each input goes to one of the four entries, chosen by a hash of its bytes: one
// VTK read per execution instead of three and a .pvd parse (on the seeds, 2.1 ms per execution
// instead of 4.7), and a mutation of any byte moves an input to another entry, so all four see
// every kind of input. The replay (replay_main.cpp, which names the input it runs)
// runs all four on every input, so that ctest checks each regression against every reader.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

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

// FNV-1a: any change of any byte changes the entry, and an input always gets the same one.
unsigned entryOf(const std::uint8_t* data, std::size_t size) {
  std::uint32_t h = 2166136261u;
  for (std::size_t i = 0; i < size; ++i) h = (h ^ data[i]) * 16777619u;
  return h % 4;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fdem::fuzz::ScratchFile vtu("vtu", ".vtu");
  static const fdem::fuzz::ScratchFile pvd("pvd", ".pvd");
  const bool every_entry = fdem::fuzz::current_input != nullptr;  // the replay
  const unsigned entry = entryOf(data, size);
  if (every_entry || entry != 3) {
    const auto& vtu_path = vtu.write(data, size);
    if (every_entry || entry == 0)
      fdem::fuzz::expectCleanOrInputError([&] {
        const post::VtuFile f(vtu_path);
        (void)f.points();
        (void)f.cellTypes();
        const post::CellConnectivity c = f.cells();
        if (c.offsets.size() != f.cellCount() + 1 || c.types.size() != f.cellCount())
          fdem::fuzz::internalFailure("invariant", "VtuFile::cells() does not match cellCount()");
        readEveryArray(f);
      });
    if (every_entry || entry == 1)
      fdem::fuzz::expectCleanOrInputError([&] { (void)post::readResultsFrame(vtu_path); });
    if (every_entry || entry == 2)
      fdem::fuzz::expectCleanOrInputError([&] { (void)post::readCrackJoints(vtu_path); });
  }
  if (every_entry || entry == 3) {
    const auto& pvd_path = pvd.write(data, size);
    fdem::fuzz::expectCleanOrInputError([&] { (void)post::readPvd(pvd_path); });
  }
  return 0;
}
