// Element forces in the step, and the message that names an inverted element.
#include "fdem/solver/step/element_phase.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "fdem/common/units.hpp"
#include "fdem/solver/kernels/element_forces.hpp"

namespace fdem::solver {

std::optional<std::string> computeElementPhase(SolverModel& model, double dt,
                                               std::span<const double> x_prev, double time,
                                               EnergyLedger& ledger, PhaseTimers* timers) {
  ElementForceParams params{model.laws, model.plane, model.depth, dt, x_prev};
  const ElementForceReport report =
      computeElementForces(params, model.nodes.x, model.nodes.v, model.elements, timers);
  ledger.internal_work -= report.work;
  if (report.first_inverted < 0) return std::nullopt;
  const auto e = static_cast<std::size_t>(report.first_inverted);
  const int ply = model.elements.ply[e];
  // Where, and how fast its corners move: a corner far faster than the rest is being driven
  // through the element (a crushed soft ply, a contact or joint too stiff for the step).
  double centre[2] = {0.0, 0.0}, fastest = 0.0;
  for (int k = 0; k < 3; ++k) {
    const auto n = static_cast<std::size_t>(model.elements.nodes[3 * e + k]);
    for (int d = 0; d < 2; ++d) centre[d] += model.nodes.x[2 * n + d] / 3.0;
    fastest = std::max(fastest, std::hypot(model.nodes.v[2 * n], model.nodes.v[2 * n + 1]));
  }
  return fmt::format(
      "element {} (body '{}'{}) inverted or lost its stress (J = {:.3g}) at t = {}, at x = {}, "
      "y = {}, its fastest corner at {:.3g} m/s: the time step is too large for what happens "
      "there, or the material is too soft for this impact (a soft ply's bulk modulus: "
      "docs/theory.md, \"Triangle internal forces\")",
      model.element_tags.empty() ? e : model.element_tags[e],
      model.bodies[model.elements.body[e]].name, ply >= 0 ? fmt::format(", ply {}", ply) : "",
      report.inverted_jacobian, formatQuantity(time, dim::kTime),
      formatQuantity(centre[0], dim::kLength), formatQuantity(centre[1], dim::kLength), fastest);
}

}  // namespace fdem::solver
