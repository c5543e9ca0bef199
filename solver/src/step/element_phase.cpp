// Element forces in the step, and the message that names an inverted element.
#include "fdem/solver/step/element_phase.hpp"

#include <fmt/format.h>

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
  return fmt::format(
      "element {} (body '{}'{}) inverted or lost its stress (J = {:.3g}) at t = {}: the time "
      "step is too large for what happens there, or the material is too soft for this impact",
      model.element_tags.empty() ? e : model.element_tags[e],
      model.bodies[model.elements.body[e]].name, ply >= 0 ? fmt::format(", ply {}", ply) : "",
      report.inverted_jacobian, formatQuantity(time, dim::kTime));
}

}  // namespace fdem::solver
