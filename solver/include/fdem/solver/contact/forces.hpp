// Contact forces between triangle couples, Munjiza's distributed potential (PHYSICS.md
// section 5): each couple evaluated both ways, forces integrated exactly along the contactor's
// edges inside the target, with Coulomb friction from an accumulated slip.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "fdem/solver/contact/detection.hpp"
#include "fdem/solver/parallel.hpp"

namespace fdem::solver {

// History a couple carries from step to step: the slip of each contactor edge, for each of the
// two directions (A on B, then B on A): 3 edges x 2 directions; and, for a couple found apart,
// the motion mark (ContactParams::motion) below which its bounding boxes cannot meet yet.
struct CoupleHistory {
  double slip[6] = {0, 0, 0, 0, 0, 0};  // m
  double apart_until = 0.0;             // m
};

struct ContactParams {
  std::span<const double> penalty;        // Pa, per element: the couple uses the smaller of its two
  double friction = 0.0;                  // Coulomb coefficient mu
  double tangential_penalty_ratio = 1.0;  // p_t = ratio x p_c (per unit length of slip)
  double dt = 0.0;                        // s, for the slip increment
  // m, the motion accumulated since the start (the sum over the steps of twice the largest
  // distance a node moved): two boxes a gap g apart cannot meet before it has grown by g.
  double motion = 0.0;
};

// Forces on the 6 nodes of a couple (first element's 3 nodes, then the second's), x and y,
// normal (penalty) and tangential (friction) parts apart so their work can be booked apart.
struct CoupleForces {
  double normal[12];
  double tangential[12];
};

// The couples that act in a pass (those with a force: most couples have their boxes apart, or
// no edge of either inside the other) and their forces, in couple order: the pass's couples
// cut into kBlocks fixed blocks, each listing its acting couples. Memory goes with the couples
// that act, not with all of them, and the passes after (work, scatter, the impactor) walk only
// these.
struct ActingCouples {
  static constexpr auto kBlocks = static_cast<std::size_t>(kFixedBlocks);
  std::array<std::vector<std::int32_t>, kBlocks> couple;  // index into the pass's couples
  std::array<std::vector<CoupleForces>, kBlocks> forces;

  // visit(couple index, forces) in couple order.
  template <class Visit>
  void forEach(Visit&& visit) const {
    for (std::size_t b = 0; b < kBlocks; ++b)
      for (std::size_t k = 0; k < couple[b].size(); ++k) visit(couple[b][k], forces[b][k]);
  }
  std::size_t count() const;
  void clear();
  // The next step books the work of these forces over its motion (checkpoint.hpp).
  template <class Archive>
  void serializeState(Archive& ar) {
    ar.io(couple, forces);
  }
  std::size_t memoryBytes() const;
};

// Evaluates every couple (positions x and half-step velocities v): updates history[c] (the
// length of couples) and lists in `acting` the couples with a force, with their forces.
void computeContactForces(const ContactParams& p, std::span<const double> x,
                          std::span<const double> v, std::span<const std::int32_t> element_nodes,
                          std::span<const Couple> couples, std::span<CoupleHistory> history,
                          ActingCouples& acting, PhaseTimers* timers = nullptr);

// The force of one contactor triangle on one target triangle (both given by their 3 corner
// positions, counter-clockwise): adds to f_contactor and f_target (3 nodes x 2) the normal forces
// with penalty p. Exposed for unit tests of the potential integration.
void potentialForce(const double contactor[6], const double target[6], double penalty,
                    double f_contactor[6], double f_target[6]);

// Carries each couple's history over to a new couple list (both sorted), in place: couples that
// persist keep their slip, new ones start at zero. `history` holds old_couples' histories on entry
// and new_couples' on return; old_couples is left as the couples that persist (so no second
// history array is needed: the histories of the dropped couples are squeezed out first, then the
// survivors move up to their new places, each to an index no lower than the one it held).
void remapHistory(std::vector<Couple>& old_couples, std::vector<CoupleHistory>& history,
                  std::span<const Couple> new_couples);

}  // namespace fdem::solver
