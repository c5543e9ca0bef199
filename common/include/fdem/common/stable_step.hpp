// Constants of the explicit step's stability bounds that the solver, the mesh report and
// `fdem check` must share, so that the step they state is the same (docs/theory.md, "Stable time
// step").
#pragma once

namespace fdem {

// K of the contact bound omega = K (2 / h) sqrt(p / rho): sqrt(6). Two flat faces in full contact
// push each other both ways (each edge inside the other's triangle) and two bodies of equal mass
// double the relative omega^2; K = 1, the one-node bound of PHYSICS.md section 1, let the
// contact-controlled Hertz example run away at 0.6 x the limit.
inline constexpr double kContactOmegaFactor = 2.449489742783178;

}  // namespace fdem
