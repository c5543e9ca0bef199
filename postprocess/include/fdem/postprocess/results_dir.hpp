// The files of a results directory of `fdem solve` as the analyses need them: CSV tables, frames
// (through the VTK readers) and cracks files, with an InputError naming file and array for
// anything missing or malformed.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "fdem/postprocess/crack_network.hpp"
#include "fdem/postprocess/fragments.hpp"

namespace fdem::postprocess {

// A CSV file with a header row, as the solver writes energy.csv and impactor.csv.
struct CsvTable {
  std::filesystem::path path;
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;

  bool hasColumn(const std::string& name) const;
  // Throws InputError naming the file and the column when it is absent.
  std::vector<double> column(const std::string& name) const;
};
// Throws InputError when the file is missing, empty, has a row of another width or a field that
// is not a number.
CsvTable readCsv(const std::filesystem::path& path);

// Densities to use when a frame has no `density` cell array (results written before fdem wrote
// it): by ply for laminate cells, by body for the others (supports, impactor), from the scene.
struct DensityFallback {
  std::vector<double> by_ply;
  std::vector<double> by_body;  // body 0 (the laminate) is unused: its cells go by ply
};

// One 2D frame: the mesh in the current configuration with per-cell ply, fragment, density and
// mass (density × reference area, so constant in time), point velocities, and the reference
// positions (points − displacement).
struct ResultsFrame {
  FragmentMesh mesh;
  std::vector<Point2> reference_points;
  std::vector<Point2> displacement;
  std::vector<int> body;
  std::vector<Point2> contact_force;  // per point, N/m; empty when the frame has none
  std::vector<double> strain_energy;  // per cell, J/m; empty when the frame has none (older runs)
};
// Throws InputError for a frame that is not 2D triangles, lacks an array (and has no fallback
// for `density`), or whose cells name points that do not exist.
ResultsFrame readResultsFrame(const std::filesystem::path& path,
                              const DensityFallback* density_fallback = nullptr);

// A joint of a cracks file (broken or damaged).
struct CrackJoint {
  CrackSegment segment;  // current configuration
  // The same line in the reference configuration (points − the file's `displacement`); equal to
  // segment when the file has no displacement (written before fdem wrote it).
  CrackSegment reference;
  bool broken = false;
  double damage = 0;
  double dissipated = 0;  // J/m, the fracture energy it released
};
struct CrackJoints {
  std::vector<CrackJoint> joints;
  bool has_reference = false;  // the file has `displacement`
};
CrackJoints readCrackJoints(const std::filesystem::path& path);

}  // namespace fdem::postprocess
