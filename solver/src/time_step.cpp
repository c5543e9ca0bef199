// Stable time step: the element eigenvalue bound (omega_max of the mesh is at most the largest
// element omega_e, with lumped masses) and, for checking it, power iteration on the whole mesh.
#include "fdem/solver/time_step.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "fdem/common/stable_step.hpp"

namespace fdem::solver {
namespace {

// Small-strain stiffness A B^T C B of one triangle, per unit depth.
Eigen::Matrix<double, 6, 6> elementStiffness(const double* inv_ref, double area, double lambda,
                                             double mu) {
  // Shape-function gradients in the reference configuration: grad N1, N2 are the rows of F0^-1,
  // grad N0 = -(grad N1 + grad N2).
  const double g[3][2] = {{-(inv_ref[0] + inv_ref[2]), -(inv_ref[1] + inv_ref[3])},
                          {inv_ref[0], inv_ref[1]},
                          {inv_ref[2], inv_ref[3]}};
  Eigen::Matrix<double, 3, 6> B = Eigen::Matrix<double, 3, 6>::Zero();
  for (int a = 0; a < 3; ++a) {
    B(0, 2 * a) = g[a][0];
    B(1, 2 * a + 1) = g[a][1];
    B(2, 2 * a) = g[a][1];
    B(2, 2 * a + 1) = g[a][0];
  }
  Eigen::Matrix3d C;
  C << lambda + 2 * mu, lambda, 0, lambda, lambda + 2 * mu, 0, 0, 0, mu;
  return area * B.transpose() * C * B;
}

// Small-strain Lame constants of a law (instantaneous moduli for viscoelastic laws).
void lameOf(const MaterialLaw& law, double& lambda, double& mu) {
  if (law.kind == LawKind::Viscoelastic) {
    mu = law.prony.instantaneousShear();
    lambda = law.prony.bulk - 2.0 / 3.0 * mu;
  } else {
    lambda = law.neo_hookean.lambda;
    mu = law.neo_hookean.mu;
  }
}

// omega_max^2 of the mesh's small-strain M^-1 K (lumped M, fixed dofs removed, rigid bodies left
// out) by Lanczos on M^-1/2 K M^-1/2: the largest Ritz value converges in a few tens of
// iterations, and with its residual bound it does not fall below the true value by more than the
// residual. Element bounds (each triangle alone) overestimate omega_max by 20 % on good meshes and
// by far more on distorted ones, which would waste steps.
double elasticOmegaSquared(const SolverModel& model) {
  const ElementState& el = model.elements;
  const std::size_t ndof = model.nodes.x0.size();
  std::vector<Eigen::Matrix<double, 6, 6>> stiffness(el.count());
  std::vector<std::uint8_t> deformable(el.count(), 0);
  for (std::size_t e = 0; e < el.count(); ++e) {
    const MaterialLaw& law = model.laws[el.material[e]];
    if (law.kind == LawKind::Rigid || model.bodies[el.body[e]].rigid) continue;
    double lambda = 0, mu = 0;
    lameOf(law, lambda, mu);
    stiffness[e] = model.depth * elementStiffness(&el.inv_ref[4 * e], el.area0[e], lambda, mu);
    deformable[e] = 1;
  }
  std::vector<double> scale(ndof, 0.0);  // M^-1/2 on free dofs of deformable nodes, 0 elsewhere
  std::vector<std::uint8_t> stiff_node(model.nodes.count(), 0);
  for (std::size_t e = 0; e < el.count(); ++e) {
    if (!deformable[e]) continue;
    for (int k = 0; k < 3; ++k) stiff_node[el.nodes[3 * e + k]] = 1;
  }
  for (std::size_t i = 0; i < ndof; ++i) {
    const double m = model.nodes.mass[i / 2];
    if (!model.nodes.fixed[i] && m > 0.0 && stiff_node[i / 2]) scale[i] = 1.0 / std::sqrt(m);
  }
  std::vector<double> element_force(6 * el.count(), 0.0), y(ndof);
  auto apply = [&](const std::vector<double>& q, std::vector<double>& out) {
    parallelFor(nullptr, "lanczos_element", el.count(), [&](std::size_t e) {
      if (!deformable[e]) return;
      Eigen::Matrix<double, 6, 1> u;
      for (int k = 0; k < 3; ++k) {
        const std::int32_t n = el.nodes[3 * e + k];
        u(2 * k) = scale[2 * n] * q[2 * n];
        u(2 * k + 1) = scale[2 * n + 1] * q[2 * n + 1];
      }
      const Eigen::Matrix<double, 6, 1> f = stiffness[e] * u;
      for (int k = 0; k < 6; ++k) element_force[6 * e + k] = f(k);
    });
    gatherElementForces(model.incidence, element_force, out);
    // Intact joints: at each Gauss point a spring of stiffness p w (per unit depth, p / h over a
    // length w h) between the two faces, the same in opening and sliding (the initial slopes of
    // the law are both p / h).
    const JointState& jt = model.joints;
    for (std::size_t j = 0; j < jt.count(); ++j) {
      if (jt.broken[j]) continue;
      const std::int32_t* nd = &jt.nodes[4 * j];
      // Internal friction adds its stick spring in shear under compression: counted in both
      // directions, a bound on the safe side.
      const JointConstants& jc =
          model.joint_materials[static_cast<std::size_t>(jt.material[j])].constants;
      const double k = kJointGaussWeight * model.depth * jc.penalty *
                       (jc.friction > 0.0 ? 1.0 + kFrictionStickShare : 1.0);
      for (double t : kJointGaussPoint) {
        const double w[4] = {-(1.0 - t), -t, t, 1.0 - t};  // relative motion B - A at the point
        for (int d = 0; d < 2; ++d) {
          double rel = 0.0;
          for (int a = 0; a < 4; ++a) {
            const std::size_t i = 2 * static_cast<std::size_t>(nd[a]) + static_cast<std::size_t>(d);
            rel += w[a] * scale[i] * q[i];
          }
          for (int a = 0; a < 4; ++a) {
            const std::size_t i = 2 * static_cast<std::size_t>(nd[a]) + static_cast<std::size_t>(d);
            out[i] += w[a] * k * rel;
          }
        }
      }
    }
    for (std::size_t i = 0; i < ndof; ++i) out[i] *= scale[i];
  };
  std::vector<double> q(ndof), q_prev(ndof, 0.0), w(ndof);
  double norm = 0.0;
  for (std::size_t i = 0; i < ndof; ++i) {
    // A fixed pseudo-random start with every wavelength in it.
    q[i] = scale[i] > 0 ? std::sin(12.9898 * static_cast<double>(i) + 78.233) : 0.0;
    norm += q[i] * q[i];
  }
  if (norm == 0.0) return 0.0;
  for (double& v : q) v /= std::sqrt(norm);
  std::vector<double> alpha, beta;
  double estimate = 0.0, previous = -1.0;
  constexpr int kMaxIterations = 120;
  for (int j = 0; j < kMaxIterations; ++j) {
    apply(q, w);
    const double b_prev = beta.empty() ? 0.0 : beta.back();
    double a = 0.0;
    for (std::size_t i = 0; i < ndof; ++i) {
      w[i] -= b_prev * q_prev[i];
      a += w[i] * q[i];
    }
    double b = 0.0;
    for (std::size_t i = 0; i < ndof; ++i) {
      w[i] -= a * q[i];
      b += w[i] * w[i];
    }
    b = std::sqrt(b);
    alpha.push_back(a);
    // Largest Ritz value of the tridiagonal matrix so far, plus its residual bound.
    const auto k = static_cast<Eigen::Index>(alpha.size());
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(k, k);
    for (Eigen::Index r = 0; r < k; ++r) {
      T(r, r) = alpha[static_cast<std::size_t>(r)];
      if (r + 1 < k) T(r, r + 1) = T(r + 1, r) = beta[static_cast<std::size_t>(r)];
    }
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(T);
    const Eigen::Index top = k - 1;
    const double theta = eig.eigenvalues()(top);
    const double residual = b * std::abs(eig.eigenvectors()(k - 1, top));
    estimate = theta + residual;
    if (b <= 1e-14 * std::abs(theta) || (j > 20 && std::abs(estimate - previous) < 1e-5 * estimate))
      break;
    previous = estimate;
    beta.push_back(b);
    q_prev.swap(q);
    for (std::size_t i = 0; i < ndof; ++i) q[i] = w[i] / b;
  }
  return estimate;
}

// On demand, the largest omega^2 any element reaches once its facets open: a free triangle with
// its own lumped masses (rho A t / 3 on each node). Lanczos bounds the conforming mesh, whose
// nodes carry the masses of every element around them; a crack's node copies carry only their
// elements' share, and by the element eigenvalue theorem a fragment's omega_max is at most the
// largest free-element omega of its elements. On good meshes that is ~20 % above the mesh's, on
// distorted elements far more: without it a single-element fragment in the ball example's
// crushed zone rang above the limit and ran away (docs/theory.md, "Stable time step").
// Every laminate element counts (contact group 0, whatever a fracture zone says), so that a
// zone's radius does not change the step.
double freeElementOmegaSquared(const SolverModel& model) {
  if (!model.on_demand) return 0.0;
  const ElementState& el = model.elements;
  double worst = 0.0;
  for (std::size_t e = 0; e < el.count(); ++e) {
    if (model.contact_group[e] != 0) continue;
    const MaterialLaw& law = model.laws[el.material[e]];
    if (law.kind == LawKind::Rigid || model.bodies[el.body[e]].rigid) continue;
    double lambda = 0, mu = 0;
    lameOf(law, lambda, mu);
    const Eigen::Matrix<double, 6, 6> k =
        model.depth * elementStiffness(&el.inv_ref[4 * e], el.area0[e], lambda, mu);
    const double node_mass = model.element_mass[e] / 3.0;  // the lumped share of each node
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(k, Eigen::EigenvaluesOnly);
    worst = std::max(worst, eig.eigenvalues()(5) / node_mass);
  }
  return worst;
}

// The elements' omega_max^2: the mesh's, and on demand that of its freed elements.
double elementsOmegaSquared(const SolverModel& model) {
  return std::max(elasticOmegaSquared(model), freeElementOmegaSquared(model));
}

// The largest c / m of the rate-dependent joints' dashpots: at each Gauss point eta w (w = h/2
// times the depth) between the two faces, which move with the masses of their nodes; counted
// with the lightest node of each face and all of a joint's length on one pair, a bound on the
// safe side. 0 without rate-dependent joints.
double jointDashpotRate(const SolverModel& model) {
  const JointState& jt = model.joints;
  double worst = 0.0;
  for (std::size_t j = 0; j < jt.count(); ++j) {
    const double eta =
        model.joint_materials[static_cast<std::size_t>(jt.material[j])].constants.viscosity *
        jt.strength[j];
    if (eta <= 0.0) continue;
    const std::int32_t* nd = &jt.nodes[4 * j];
    const double m_a = std::min(model.nodes.mass[nd[0]], model.nodes.mass[nd[1]]);
    const double m_b = std::min(model.nodes.mass[nd[2]], model.nodes.mass[nd[3]]);
    if (!(m_a > 0.0) || !(m_b > 0.0)) continue;
    worst = std::max(worst, eta * jt.length0[j] * model.depth * (1.0 / m_a + 1.0 / m_b));
  }
  return worst;
}

// The contact penalty p's bound on element e, infinite where e never touches anything.
// omega = K (2 / h) sqrt(p / rho) with h the smallest altitude. PHYSICS.md section 1 has K = 1;
// that is the bound of one node pushed into one target, but two flat faces in full contact push
// each other both ways (each edge inside the other's triangle, stiffness 3 p L / h per
// direction), and two bodies of equal mass double the relative omega^2:
// omega^2 = 2 (6 p L / h) / (rho L h / 2) = 24 p / (rho h^2), so K = sqrt(6). With K = 1 the
// Hertz example ran away at 0.6 x the limit (docs/theory.md, "Stable time step").
double contactStep(const SolverModel& model, std::size_t e, double p) {
  const ElementState& el = model.elements;
  const MaterialLaw& law = model.laws[el.material[e]];
  constexpr double kNever = std::numeric_limits<double>::infinity();
  if (law.kind == LawKind::Rigid || model.bodies[el.body[e]].rigid || !(p > 0.0)) return kNever;
  const std::int32_t* c = &el.nodes[3 * e];
  double longest = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double* a = &model.nodes.x0[2 * c[k]];
    const double* b = &model.nodes.x0[2 * c[(k + 1) % 3]];
    longest = std::max(longest, std::hypot(b[0] - a[0], b[1] - a[1]));
  }
  const double h = 2.0 * el.area0[e] / longest;
  return h / (kContactOmegaFactor * std::sqrt(p / law.density));
}

// The elements whose contact bound counts: the ones in the contact search and those that may
// become crack faces (self-contacting). With the automatic penalty every element of a contact
// group, so that neither its factor nor the step depends on which cells a fracture zone lets
// crack.
std::vector<std::uint8_t> elementsThatMayTouch(const SolverModel& model, bool every_element) {
  const std::size_t n = model.elements.count();
  std::vector<std::uint8_t> touch(n, 0);
  if (every_element) {
    for (std::size_t e = 0; e < n; ++e) touch[e] = model.contact_group[e] >= 0;
    return touch;
  }
  for (std::int32_t e : model.contact_active) touch[static_cast<std::size_t>(e)] = 1;
  for (std::size_t e = 0; e < model.self_contact.size(); ++e)
    touch[e] = touch[e] || model.self_contact[e];
  return touch;
}

}  // namespace

double automaticContactPenaltyFactor(const SolverModel& model) {
  const double w2 = elementsOmegaSquared(model);
  if (!(w2 > 0.0)) return kLargestAutomaticContactPenaltyFactor;
  const double elastic_dt = 2.0 / std::sqrt(w2);
  const std::vector<std::uint8_t> touch = elementsThatMayTouch(model, true);
  double unit_dt = std::numeric_limits<double>::infinity();
  for (std::size_t e = 0; e < model.elements.count(); ++e)
    if (touch[e])
      unit_dt =
          std::min(unit_dt, contactStep(model, e, model.law_stiffness[model.elements.material[e]]));
  if (!std::isfinite(unit_dt)) return kLargestAutomaticContactPenaltyFactor;
  // The contact's limit scales as factor^(-1/2): this factor puts it at the elements' limit, so
  // that the step is 1/sqrt(2) of the elements' own (stableTimeStep adds the two omega^2).
  const double ratio = unit_dt / elastic_dt;
  return std::min(kLargestAutomaticContactPenaltyFactor, ratio * ratio);
}

StableStep stableTimeStep(const SolverModel& model, double contact_penalty_factor) {
  StableStep s;
  s.dt = s.elastic_dt = std::numeric_limits<double>::infinity();
  const ElementState& el = model.elements;
  const std::vector<std::uint8_t> touch =
      elementsThatMayTouch(model, model.contact_penalty_automatic);
  const double w2 = elementsOmegaSquared(model);
  const double undamped_dt =
      w2 > 0.0 ? 2.0 / std::sqrt(w2) : std::numeric_limits<double>::infinity();
  // A dashpot c on a mass m beside the stiffest mode omega: central differences (with the
  // velocity of the last half step) are stable for omega dt < 2 (sqrt(1 + zeta^2) - zeta),
  // zeta = (c / m) / (2 omega), i.e. dt < 2 / (sqrt(omega^2 + r^2 / 4) + r / 2) with r = c / m;
  // applied to the final limit, whichever stiffness (elements, joints, contact) sets it.
  const double rate = jointDashpotRate(model);
  s.damped = rate > 0.0;
  auto damped = [rate](double dt) {
    if (rate <= 0.0) return dt;
    const double omega = std::isfinite(dt) ? 2.0 / dt : 0.0;
    return 2.0 / (std::sqrt(omega * omega + 0.25 * rate * rate) + 0.5 * rate);
  };
  s.elastic_dt = damped(undamped_dt);
  s.dt = undamped_dt;
  double contact_dt = std::numeric_limits<double>::infinity();
  for (std::size_t e = 0; e < el.count() && contact_penalty_factor > 0.0; ++e) {
    if (!touch[e]) continue;
    const double dt = contactStep(model, e, model.contact_penalty[e]);
    if (dt < contact_dt) {
      contact_dt = dt;
      s.controlling_element = e;
    }
  }
  s.contact_dt = contact_dt;
  if (std::isfinite(contact_dt)) {
    // The contact's stiffness adds to the elements' on the same nodes: by Weyl's inequality
    // omega^2 <= omega_elements^2 + omega_contact^2, the bound used here. The smaller of the two
    // limits alone would let a step at the limit of both run away (docs/theory.md).
    const double w_contact = 4.0 / (contact_dt * contact_dt);
    s.contact_controls = w_contact > w2;
    s.dt = 2.0 / std::sqrt(w2 + w_contact);
  }
  s.dt = damped(s.dt);
  return s;
}

double maxFrequencyByPowerIteration(const SolverModel& model, int iterations) {
  // K u from central differences of the element forces about the reference configuration.
  SolverModel work = model;
  const std::size_t ndof = model.nodes.x0.size();
  ElementForceParams params{work.laws, work.plane, work.depth, 0.0};
  std::vector<double> u(ndof), fp(ndof), fm(ndof), zero_v(ndof, 0.0), xp(ndof), xm(ndof);
  double h_ref = std::numeric_limits<double>::infinity();
  for (std::size_t e = 0; e < model.elements.count(); ++e)
    h_ref = std::min(h_ref, std::sqrt(model.elements.area0[e]));
  const double eps = 1e-7 * h_ref;
  for (std::size_t i = 0; i < ndof; ++i)
    u[i] = model.nodes.fixed[i] ? 0.0 : 1.0 + 0.37 * std::sin(1.7 * static_cast<double>(i));
  double lambda = 0.0;
  for (int it = 0; it < iterations; ++it) {
    double norm = 0.0;
    for (double v : u) norm = std::max(norm, std::abs(v));
    for (double& v : u) v /= norm;
    for (std::size_t i = 0; i < ndof; ++i) {
      xp[i] = model.nodes.x0[i] + eps * u[i];
      xm[i] = model.nodes.x0[i] - eps * u[i];
    }
    computeElementForces(params, xp, zero_v, work.elements);
    gatherElementForces(work.incidence, work.elements.nodal_force, fp);
    computeElementForces(params, xm, zero_v, work.elements);
    gatherElementForces(work.incidence, work.elements.nodal_force, fm);
    double num = 0.0, den = 0.0;
    for (std::size_t i = 0; i < ndof; ++i) {
      const double m = model.nodes.mass[i / 2];
      const double ku = model.nodes.fixed[i] || m == 0.0 ? 0.0 : -(fp[i] - fm[i]) / (2.0 * eps);
      const double next = model.nodes.fixed[i] || m == 0.0 ? 0.0 : ku / m;
      num += u[i] * m * next;  // Rayleigh quotient in the mass inner product
      den += u[i] * m * u[i];
      u[i] = next;
    }
    lambda = num / den;
  }
  return std::sqrt(lambda);
}

}  // namespace fdem::solver
