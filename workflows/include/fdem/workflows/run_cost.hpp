// What a scene's run will cost, estimated from the scene alone (no mesh): elements, facets or
// joints, the step and what sets it, steps, frames and their disk size, and the wall time on a
// machine like the project's; `fdem check` prints it and refuses what would never finish.
#pragma once

#include <string>
#include <vector>

#include "fdem/common/scene.hpp"

namespace fdem::workflows {

struct RunCost {
  double elements = 0.0;  // estimated triangles (tetrahedra)
  double facets = 0.0;    // facets checked on demand, or pre-inserted joints
  bool pre_inserted = false;
  bool three_d = false;              // tetrahedra: the 3D solver's bounds and rates
  double dt = 0.0;                   // s, the estimated step (safety included)
  std::string dt_cause;
  std::string dt_key;  // the scene key behind the step, for a refusal
  double steps = 0.0;
  double frames = 0.0;
  double disk_bytes = 0.0;
  int threads = 1;
  // Wall time at the benchmarks' rates: the elastic step's (a lower bound) and the fracturing
  // step's (contact on, cracks growing; the upper) for the threads used.
  double wall_seconds_low = 0.0;
  double wall_seconds_high = 0.0;
  std::vector<std::string> warnings;
};

// Documented thresholds of the warnings (docs/input.md, "What a run will cost").
inline constexpr double kWarnWallSeconds = 3600.0;
inline constexpr double kWarnDiskBytes = 10e9;
inline constexpr double kWarnFrames = 1000.0;

// The estimate; throws InputError (file, key, value, expectation) for a run that would certainly
// exceed solver.max_steps or solver.max_frames, or whose impactor certainly outruns the contact
// search (by twice the limit: the estimate is within about 20 % of the solver's step).
RunCost estimateRunCost(const Scene& scene);

// Short forms for the tables: "25.3 k", "35 MB", "12 min" ("forever" when infinite).
std::string formatCount(double n);
std::string formatBytes(double bytes);
std::string formatSeconds(double seconds);
// "3.45 ns": a step to three figures.
std::string formatStep(double dt);
// "3 min to 12 min", or one figure when both round to it.
std::string formatWallRange(double low, double high);

// The cost as table rows ("  elements   about 25.3 k", ...), one per line.
std::string formatRunCost(const RunCost& cost);

}  // namespace fdem::workflows
