// How many elements the mesher will make of a scene, without meshing: the integral of
// 1 / (element area or volume) over the mesher's size field (preprocess/src/mesher.cpp's fields:
// the global size, each ply's thickness over its elements through it, the impact zone's
// threshold, the impactor's tip refinement), and in 3D gmsh's own grading of a ply from the face
// of a finer neighbour. Used by `fdem check`'s cost table.
#pragma once

#include <vector>

#include "fdem/common/scene.hpp"

namespace fdem {

struct ElementCountEstimate {
  double laminate = 0.0;  // elements of the plies
  double impactor = 0.0;
  std::vector<double> in_ply;  // the laminate's elements in each ply
  // The laminate's elements by what sets their size: the global size, each ply's thickness over
  // its elements through it (in 3D also in a coarser neighbour next to it, graded from their
  // shared face), the impact zone (its fine size and its transition).
  double at_global_size = 0.0;
  std::vector<double> at_ply_size;  // by ply
  double in_impact_zone = 0.0;
  double total() const { return laminate + impactor; }
};

ElementCountEstimate estimateMeshedElements(const Scene& scene);

// The impactor's element sizes as the mesher asks for them (before its 3D scale): its body's,
// and the laminate's size at its tip, where it touches.
struct ImpactorSizes {
  double body = 0.0;  // m
  double tip = 0.0;   // m
};
ImpactorSizes impactorSizes(const Scene& scene);

}  // namespace fdem
