// The arrays of a cracks file, 2D (lines) and 3D (triangles) alike (docs/output.md "Crack
// arrays"); private to the postprocess library.
#pragma once

#include <vector>

#include "fdem/postprocess/vtu_reader.hpp"

namespace fdem::postprocess {

struct CrackArrays {
  std::vector<double> break_time, damage, dissipated;  // per cell
  std::vector<int> mode, kind, layer, broken;          // per cell
  bool has_displacement = false;                       // older files have none
  std::vector<double> displacement;                    // 3 per point; zeros without the array
};
// Throws InputError naming the file and the array that is missing or of the wrong type.
CrackArrays readCrackArrays(const VtuFile& vtu);

}  // namespace fdem::postprocess
