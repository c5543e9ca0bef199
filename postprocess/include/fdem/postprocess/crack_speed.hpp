// How fast cracks ran, measured along connected crack paths, and the Rayleigh speed that bounds a
// running crack. A ply's cracks are not one front: a crack that nucleates far from another at
// nearly the same time is a separate crack, and the distance between them over the time between
// their first breaks is no speed. So the speed is measured only along paths through broken joints
// that touch, from the first break of a connected crack to each of its tips.
#pragma once

#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include "fdem/postprocess/crack_network.hpp"
#include "fdem/postprocess/geometry2d.hpp"

namespace fdem::postprocess {

// Rayleigh wave speed (m/s) of an isotropic elastic solid, the limit of a running mode-I crack:
// c_R = c_S (0.862 + 1.14 ν)/(1 + ν), c_S = √(μ/ρ): the standard approximation of the root of
// the Rayleigh equation, below it by at most 1.4 % for 0 ≤ ν ≤ 0.5 (0.3 % from ν = 0.2: 0.25 %
// for glass's 0.22), so a path flagged above it may be that close below the exact speed. In
// plane strain ν is the material's; plane stress has the same in-plane equations with ν/(1 + ν)
// (planeStressPoissonRatio). 0 when μ ≤ 0, ρ ≤ 0 or ν outside (−1, 0.5]: nothing to compare with.
// shearWaveSpeed is c_S, 0 when μ ≤ 0 or ρ ≤ 0.
double shearWaveSpeed(double shear_modulus, double density);
double rayleighSpeed(double shear_modulus, double poisson_ratio, double density);
inline double planeStressPoissonRatio(double nu) {
  return nu / (1.0 + nu);
}

struct CrackPathParams {
  // A path's speed is sustained when at least this many of its joints (the first break included)
  // have a break time: a slope through fewer says little about how fast a crack ran.
  std::size_t min_joints = 5;
  // Paths whose speed exceeds this (m/s; e.g. the ply's Rayleigh speed) are counted apart and do
  // not compete for fastest_within_limit.
  double speed_limit = std::numeric_limits<double>::infinity();
};

// A path of a connected crack: from the crack's first-broken joint, the shortest way through the
// crack's joints to a tip (a node where the shortest-path tree ends).
struct CrackPath {
  // At least min_joints joints with a break time, not all at one time, and a positive slope (a
  // negative one is a crack that ran towards the first break: another nucleation, not a front).
  bool valid = false;
  // m/s: least-squares slope of the arc length from the first break's mid-point to each joint's
  // mid-point against the joint's break time, over the path's joints with a break time.
  double speed = 0;
  std::size_t joints = 0;        // on the path, the first break included
  std::size_t timed_joints = 0;  // with a break time ≥ 0: the fit's samples
  double length = 0;       // m, arc length from the first break's to the tip joint's mid-point
  double first_time = -1;  // s, the first break
  double last_time = -1;   // s, the latest break time on the path
  Point2 start{};          // mid-point of the first-broken joint
  Point2 tip{};            // mid-point of the path's last joint
  std::vector<std::size_t> segments;   // input indices, from the first break to the tip
  std::vector<std::size_t> polylines;  // network polylines it runs through, in order
};

// The crack joints (kind crack) of one ply that are connected through the network's nodes.
struct ConnectedCrack {
  int layer = 0;
  std::size_t joints = 0;
  double length = 0;       // m, sum of its joints' lengths
  double first_time = -1;  // s, earliest break time; −1 when no joint has one (no paths then)
  std::size_t paths = 0;   // valid paths (one per tip)
  std::size_t paths_above_limit = 0;  // of those, faster than speed_limit
  CrackPath fastest;                  // the fastest valid path; valid = false when none
  CrackPath fastest_within_limit;     // the fastest valid path at or below speed_limit
};

// The connected cracks of ply `layer` in the network (built from `segments`, whose break times
// are used), each with its paths measured. Linear in the ply's joints up to the log factor of the
// shortest-path search: the fit's sums are carried down the shortest-path tree, so every tip's
// slope costs O(1) and only the chosen paths are walked back.
std::vector<ConnectedCrack> connectedCrackSpeeds(const CrackNetwork& network,
                                                 std::span<const CrackSegment> segments, int layer,
                                                 const CrackPathParams& params = {});

}  // namespace fdem::postprocess
