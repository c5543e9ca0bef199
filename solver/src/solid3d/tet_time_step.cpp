// The tetrahedra's stable time step: Lanczos on the mesh's small-strain M^-1/2 K M^-1/2, the
// free-element bound from 12 x 12 element matrices, and power iteration on the force kernel.
#include "fdem/solver/solid3d/tet_time_step.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "fdem/solver/contact/forces3d.hpp"
#include "fdem/solver/time_step.hpp"

namespace fdem::solver {

namespace {

// Small-strain Lame constants of a law (the instantaneous moduli K, G0 of a viscoelastic one: the
// stiffest it gets); false for a rigid law.
bool lameOf(const MaterialLaw& law, double& lambda, double& mu) {
  if (law.kind == LawKind::Rigid) return false;
  if (law.kind == LawKind::Viscoelastic) {
    mu = law.prony.instantaneousShear();
    lambda = law.prony.bulk - 2.0 / 3.0 * mu;
  } else {
    lambda = law.neo_hookean.lambda;
    mu = law.neo_hookean.mu;
  }
  return true;
}

// Gradients of the 4 shape functions in the reference configuration: those of nodes 1..3 are the
// rows of F0^-1, node 0's minus their sum.
void shapeGradients(const double* r, double g[4][3]) {
  for (int a = 1; a < 4; ++a)
    for (int k = 0; k < 3; ++k) g[a][k] = r[3 * (a - 1) + k];
  for (int k = 0; k < 3; ++k) g[0][k] = -(g[1][k] + g[2][k] + g[3][k]);
}

}  // namespace

std::array<double, 144> tetStiffness(const double inv_ref[9], double volume, double lambda,
                                     double mu) {
  double g[4][3];
  shapeGradients(inv_ref, g);
  // Voigt strain xx, yy, zz, 2 xy, 2 yz, 2 zx = B u.
  Eigen::Matrix<double, 6, 12> B = Eigen::Matrix<double, 6, 12>::Zero();
  for (int a = 0; a < 4; ++a) {
    const int c = 3 * a;
    B(0, c) = g[a][0];
    B(1, c + 1) = g[a][1];
    B(2, c + 2) = g[a][2];
    B(3, c) = g[a][1];
    B(3, c + 1) = g[a][0];
    B(4, c + 1) = g[a][2];
    B(4, c + 2) = g[a][1];
    B(5, c + 2) = g[a][0];
    B(5, c) = g[a][2];
  }
  Eigen::Matrix<double, 6, 6> C = Eigen::Matrix<double, 6, 6>::Zero();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) C(i, j) = lambda;
    C(i, i) += 2.0 * mu;
    C(i + 3, i + 3) = mu;
  }
  const Eigen::Matrix<double, 12, 12> K = volume * B.transpose() * C * B;
  std::array<double, 144> out{};
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j) out[static_cast<std::size_t>(12 * i + j)] = K(i, j);
  return out;
}

TetStableStep tetStableTimeStep(const TetModel& model) {
  const TetState& tets = model.tets;
  const NodeState& nodes = model.nodes;
  const std::size_t m = tets.count(), ndof = 3 * nodes.count();
  std::vector<double> lambda(m, 0.0), mu(m, 0.0);
  std::vector<std::uint8_t> deformable(m, 0), stiff_node(nodes.count(), 0);
  for (std::size_t e = 0; e < m; ++e) {
    const MaterialLaw& law = model.laws[static_cast<std::size_t>(tets.material[e])];
    if (!lameOf(law, lambda[e], mu[e])) continue;
    deformable[e] = 1;
    for (int k = 0; k < 4; ++k) stiff_node[static_cast<std::size_t>(tets.nodes[4 * e + k])] = 1;
  }
  // M^-1/2 on the free dofs of nodes with stiffness, 0 elsewhere (held dofs removed).
  std::vector<double> scale(ndof, 0.0);
  for (std::size_t i = 0; i < ndof; ++i) {
    const double mass = nodes.mass[i / 3];
    if (!nodes.fixed[i] && mass > 0.0 && stiff_node[i / 3]) scale[i] = 1.0 / std::sqrt(mass);
  }
  // K q without assembling K or keeping element matrices (144 values a tetrahedron, about the
  // whole 1.5 KB per tetrahedron of issue 16's memory budget): the small-strain stress of each
  // element's displacement gradient, f_a = V0 sigma grad N_a, summed per node in incidence order.
  // Smoothed, the gradient is averaged over each domain first and each element takes the mean of
  // its domains' stresses: the small-strain form of the kernel's own stiffness.
  const TetSmoothing& sm = tets.smoothing;
  const auto parts = static_cast<std::size_t>(sm.parts);
  const std::size_t domains = sm.count();
  std::vector<double> dlambda(domains, 0.0), dmu(domains, 0.0);
  std::vector<std::uint8_t> ddeformable(domains, 0);
  for (std::size_t d = 0; d < domains; ++d)
    ddeformable[d] =
        lameOf(model.laws[static_cast<std::size_t>(sm.material[d])], dlambda[d], dmu[d]);
  std::vector<double> element_force(12 * m, 0.0), q(ndof), q_prev(ndof, 0.0), w(ndof);
  std::vector<double> grad_u(parts > 0 ? 9 * m : 0), dstress(9 * domains);
  // Displacement gradient H_ij = sum_a u_ai (grad N_a)_j of element e under the scaled vector in.
  auto displacementGradient = [&](std::size_t e, const std::vector<double>& in, double H[9]) {
    double g[4][3];
    shapeGradients(&tets.inv_ref[9 * e], g);
    for (int k = 0; k < 9; ++k) H[k] = 0.0;
    for (int a = 0; a < 4; ++a) {
      const auto node = static_cast<std::size_t>(tets.nodes[4 * e + a]);
      for (int i = 0; i < 3; ++i) {
        const std::size_t dof = 3 * node + static_cast<std::size_t>(i);
        const double u = scale[dof] * in[dof];
        for (int j = 0; j < 3; ++j) H[3 * i + j] += u * g[a][j];
      }
    }
  };
  auto hooke = [](const double H[9], double lambda_e, double mu_e, double s[9]) {
    const double trace = H[0] + H[4] + H[8];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        s[3 * i + j] = mu_e * (H[3 * i + j] + H[3 * j + i]) + (i == j ? lambda_e * trace : 0.0);
  };
  auto nodalForces = [&](std::size_t e, const double s[9], double* f) {
    double g[4][3];
    shapeGradients(&tets.inv_ref[9 * e], g);
    const double v = tets.volume0[e];
    for (int a = 0; a < 4; ++a)
      for (int i = 0; i < 3; ++i)
        f[3 * a + i] = v * (s[3 * i] * g[a][0] + s[3 * i + 1] * g[a][1] + s[3 * i + 2] * g[a][2]);
  };
  auto apply = [&](const std::vector<double>& in, std::vector<double>& out) {
    if (parts == 0) {
      parallelFor(nullptr, "tet_lanczos", m, [&](std::size_t e) {
        double* f = &element_force[12 * e];
        if (!deformable[e]) {
          std::fill(f, f + 12, 0.0);
          return;
        }
        double H[9], s[9];
        displacementGradient(e, in, H);
        hooke(H, lambda[e], mu[e], s);
        nodalForces(e, s, f);
      });
    } else {
      parallelFor(nullptr, "tet_lanczos_gradients", m,
                  [&](std::size_t e) { displacementGradient(e, in, &grad_u[9 * e]); });
      parallelFor(nullptr, "tet_lanczos_domains", domains, [&](std::size_t d) {
        double H[9] = {};
        double* s = &dstress[9 * d];
        if (!ddeformable[d]) {
          std::fill(s, s + 9, 0.0);
          return;
        }
        const double to_weight = 1.0 / (static_cast<double>(sm.parts) * sm.volume[d]);
        for (std::int32_t j = sm.offsets[d]; j < sm.offsets[d + 1]; ++j) {
          const auto e = static_cast<std::size_t>(sm.members[static_cast<std::size_t>(j)]);
          const double wt = tets.volume0[e] * to_weight;
          for (int k = 0; k < 9; ++k) H[k] += wt * grad_u[9 * e + static_cast<std::size_t>(k)];
        }
        hooke(H, dlambda[d], dmu[d], s);
      });
      parallelFor(nullptr, "tet_lanczos", m, [&](std::size_t e) {
        double* f = &element_force[12 * e];
        if (!deformable[e]) {
          std::fill(f, f + 12, 0.0);
          return;
        }
        double s[9] = {};
        for (std::size_t k = 0; k < parts; ++k) {
          const auto d = static_cast<std::size_t>(sm.domain_of[parts * e + k]);
          for (int c = 0; c < 9; ++c) s[c] += dstress[9 * d + static_cast<std::size_t>(c)];
        }
        for (double& c : s) c /= static_cast<double>(sm.parts);
        nodalForces(e, s, f);
      });
    }
    gatherTetForces(model.incidence, element_force, out);
    for (std::size_t i = 0; i < ndof; ++i) out[i] *= scale[i];
  };

  TetStableStep result;
  result.dt = std::numeric_limits<double>::infinity();
  double norm = 0.0;
  for (std::size_t i = 0; i < ndof; ++i) {
    // A fixed pseudo-random start with every wavelength in it.
    q[i] = scale[i] > 0 ? std::sin(12.9898 * static_cast<double>(i) + 78.233) : 0.0;
    norm += q[i] * q[i];
  }
  if (norm == 0.0) return result;
  for (double& v : q) v /= std::sqrt(norm);
  std::vector<double> alpha, beta;
  double estimate = 0.0, previous = -1.0;
  constexpr int kMaxIterations = 120;
  for (int j = 0; j < kMaxIterations; ++j) {
    result.iterations = j + 1;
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
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(T);
    const double theta = eig.eigenvalues()(k - 1);
    const double residual = b * std::abs(eig.eigenvectors()(k - 1, k - 1));
    estimate = theta + residual;
    if (b <= 1e-14 * std::abs(theta) || (j > 20 && std::abs(estimate - previous) < 1e-5 * estimate))
      break;
    previous = estimate;
    beta.push_back(b);
    q_prev.swap(q);
    for (std::size_t i = 0; i < ndof; ++i) q[i] = w[i] / b;
  }
  if (!(estimate > 0.0)) return result;
  result.omega_max = std::sqrt(estimate);
  result.dt = 2.0 / result.omega_max;
  return result;
}

namespace {
// The largest omega^2 of tetrahedron e free on its own lumped masses (0 for a rigid or massless
// one).
double loneTetOmegaSquared(const TetModel& model, std::size_t e) {
  const TetState& tets = model.tets;
  const MaterialLaw& law = model.laws[static_cast<std::size_t>(tets.material[e])];
  double lambda = 0.0, mu = 0.0;
  if (!lameOf(law, lambda, mu) || !(law.density > 0.0)) return 0.0;
  const std::array<double, 144> k = tetStiffness(&tets.inv_ref[9 * e], tets.volume0[e], lambda, mu);
  const Eigen::Map<const Eigen::Matrix<double, 12, 12, Eigen::RowMajor>> K(k.data());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 12, 12>> eig(K, Eigen::EigenvaluesOnly);
  return eig.eigenvalues()(11) / (0.25 * tets.densityOf(e, model.laws) * tets.volume0[e]);
}
}  // namespace

double freeLoneTetOmegaSquared(const TetModel& model, std::span<const std::int32_t> tets) {
  double worst = 0.0;
  for (std::int32_t e : tets)
    worst = std::max(worst, loneTetOmegaSquared(model, static_cast<std::size_t>(e)));
  return worst;
}

TetMassScaling scaleTetMasses(TetModel& model, std::span<const std::int32_t> tets,
                              double omega_target, std::span<const double> other_omega_squared) {
  if (!(omega_target > 0.0) || !std::isfinite(omega_target))
    throw std::invalid_argument("scaleTetMasses: the target omega must be positive and finite");
  if (!other_omega_squared.empty() && other_omega_squared.size() != tets.size())
    throw std::invalid_argument("scaleTetMasses: other_omega_squared is not aligned with tets");
  TetState& t = model.tets;
  TetMassScaling report;
  const double target2 = omega_target * omega_target;
  std::vector<double> factor(t.count(), 1.0);
  for (std::size_t q = 0; q < tets.size(); ++q) {
    const std::int32_t e = tets[q];
    const auto k = static_cast<std::size_t>(e);
    const double mass = t.densityOf(k, model.laws) * t.volume0[k];
    report.listed_mass += mass;
    const double w2 = std::max(loneTetOmegaSquared(model, k),
                               other_omega_squared.empty() ? 0.0 : other_omega_squared[q]);
    if (!(w2 > target2)) continue;
    factor[k] = w2 / target2;
    ++report.scaled;
    report.added_mass += mass * (factor[k] - 1.0);
    if (factor[k] > report.largest_factor) {
      report.largest_factor = factor[k];
      report.most_scaled = e;
    }
  }
  if (report.scaled == 0) return report;
  if (t.mass_scale.empty()) t.mass_scale.assign(t.count(), 1.0);
  for (std::size_t k = 0; k < t.count(); ++k) t.mass_scale[k] *= factor[k];
  std::fill(model.nodes.mass.begin(), model.nodes.mass.end(), 0.0);
  lumpTetMasses(t, model.laws, model.nodes.mass);
  return report;
}

double freeTetOmegaSquared(const TetModel& model) {
  const TetState& tets = model.tets;
  const TetSmoothing& sm = tets.smoothing;
  double worst = 0.0;
  if (sm.parts == 0) {
    for (std::size_t e = 0; e < tets.count(); ++e)
      worst = std::max(worst, loneTetOmegaSquared(model, e));
    return worst;
  }
  // Smoothed: K = sum_d V_d B_d^T C B_d, and the lumped masses split the same way, each element
  // giving each of its domains 1/parts of its node masses (M_d). Then u^T K u <= max_d lambda_d
  // u^T M u with lambda_d = lambda_max(M_d^-1 K_d), the nonzero eigenvalues of the 6 x 6
  // V_d C^1/2 B_d M_d^-1 B_d^T C^1/2 (docs/theory.md "3D element").
  const auto parts = static_cast<std::size_t>(sm.parts);
  struct Local {
    std::int32_t node;
    double mass;
    Eigen::Matrix<double, 6, 3> B;
  };
  std::vector<Local> local;
  for (std::size_t d = 0; d < sm.count(); ++d) {
    const MaterialLaw& law = model.laws[static_cast<std::size_t>(sm.material[d])];
    double lambda = 0.0, mu = 0.0;
    if (!lameOf(law, lambda, mu) || !(law.density > 0.0)) continue;
    local.clear();
    const double to_weight = 1.0 / (static_cast<double>(parts) * sm.volume[d]);
    for (std::int32_t j = sm.offsets[d]; j < sm.offsets[d + 1]; ++j) {
      const auto e = static_cast<std::size_t>(sm.members[static_cast<std::size_t>(j)]);
      double g[4][3];
      shapeGradients(&tets.inv_ref[9 * e], g);
      const double wt = tets.volume0[e] * to_weight;
      const double share =
          0.25 * tets.densityOf(e, model.laws) * tets.volume0[e] / static_cast<double>(parts);
      for (int a = 0; a < 4; ++a) {
        const std::int32_t node = tets.nodes[4 * e + static_cast<std::size_t>(a)];
        auto it = std::find_if(local.begin(), local.end(),
                               [node](const Local& l) { return l.node == node; });
        if (it == local.end()) {
          local.push_back({node, 0.0, Eigen::Matrix<double, 6, 3>::Zero()});
          it = local.end() - 1;
        }
        it->mass += share;
        // Voigt rows xx, yy, zz, 2 xy, 2 yz, 2 zx of grad N_a, weighted.
        Eigen::Matrix<double, 6, 3>& B = it->B;
        B(0, 0) += wt * g[a][0];
        B(1, 1) += wt * g[a][1];
        B(2, 2) += wt * g[a][2];
        B(3, 0) += wt * g[a][1];
        B(3, 1) += wt * g[a][0];
        B(4, 1) += wt * g[a][2];
        B(4, 2) += wt * g[a][1];
        B(5, 2) += wt * g[a][0];
        B(5, 0) += wt * g[a][2];
      }
    }
    Eigen::Matrix<double, 6, 6> S = Eigen::Matrix<double, 6, 6>::Zero();
    for (const Local& l : local) S += l.B * l.B.transpose() / l.mass;
    S *= sm.volume[d];
    Eigen::Matrix<double, 6, 6> C = Eigen::Matrix<double, 6, 6>::Zero();
    for (int i = 0; i < 3; ++i) {
      for (int k = 0; k < 3; ++k) C(i, k) = lambda;
      C(i, i) += 2.0 * mu;
      C(i + 3, i + 3) = mu;
    }
    const Eigen::Matrix<double, 6, 6> Lc = C.llt().matrixL();
    const Eigen::Matrix<double, 6, 6> A = Lc.transpose() * S * Lc;  // similar to C S
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(A, Eigen::EigenvaluesOnly);
    worst = std::max(worst, eig.eigenvalues()(5));
  }
  return worst;
}

double tetMaxFrequencyByPowerIteration(const TetModel& model, int iterations) {
  // K u from central differences of the element forces about the reference configuration, on a
  // copy of the tetrahedra (the kernel writes their stress, forces and history).
  TetState work = model.tets;
  const NodeState& nodes = model.nodes;
  const std::size_t ndof = nodes.x0.size();
  const TetForceParams params{model.laws, 0.0, {}};
  std::vector<double> u(ndof), fp(ndof), fm(ndof), zero_v(ndof, 0.0), xp(ndof), xm(ndof);
  double h_ref = std::numeric_limits<double>::infinity();
  for (std::size_t e = 0; e < work.count(); ++e)
    h_ref = std::min(h_ref, std::cbrt(work.volume0[e]));
  const double eps = 1e-7 * h_ref;
  for (std::size_t i = 0; i < ndof; ++i)
    u[i] = nodes.fixed[i] ? 0.0 : 1.0 + 0.37 * std::sin(1.7 * static_cast<double>(i));
  double lambda = 0.0;
  for (int it = 0; it < iterations; ++it) {
    double norm = 0.0;
    for (double v : u) norm = std::max(norm, std::abs(v));
    if (norm == 0.0) return 0.0;
    for (double& v : u) v /= norm;
    for (std::size_t i = 0; i < ndof; ++i) {
      xp[i] = nodes.x0[i] + eps * u[i];
      xm[i] = nodes.x0[i] - eps * u[i];
    }
    computeTetForces(params, xp, zero_v, work);
    gatherTetForces(model.incidence, work.nodal_force, fp);
    computeTetForces(params, xm, zero_v, work);
    gatherTetForces(model.incidence, work.nodal_force, fm);
    double num = 0.0, den = 0.0;
    for (std::size_t i = 0; i < ndof; ++i) {
      const double mass = nodes.mass[i / 3];
      const bool free = !nodes.fixed[i] && mass > 0.0;
      const double next = free ? -(fp[i] - fm[i]) / (2.0 * eps) / mass : 0.0;
      num += u[i] * mass * next;  // Rayleigh quotient in the mass inner product
      den += u[i] * mass * u[i];
      u[i] = next;
    }
    lambda = num / den;
  }
  return std::sqrt(std::max(lambda, 0.0));
}

namespace {

// The largest contact omega (contactOmega3 on the reference corners) over `tets` at `penalty`
// times `factor`, and the tetrahedron that has it; rigid tetrahedra are left out (as 2D).
double largestContactOmega(const TetModel& model, std::span<const std::int32_t> tets,
                           std::span<const double> penalty, std::int64_t& which) {
  double worst = 0.0;
  which = -1;
  const TetState& t = model.tets;
  for (std::int32_t e : tets) {
    const auto k = static_cast<std::size_t>(e);
    const MaterialLaw& law = model.laws[static_cast<std::size_t>(t.material[k])];
    if (law.kind == LawKind::Rigid || !(penalty[k] > 0.0)) continue;
    double corners[12];
    for (std::size_t a = 0; a < 4; ++a)
      for (std::size_t d = 0; d < 3; ++d)
        corners[3 * a + d] = model.nodes.x0[3 * static_cast<std::size_t>(t.nodes[4 * k + a]) + d];
    const double w = contactOmega3(corners, penalty[k], t.densityOf(k, model.laws));
    if (w > worst) {
      worst = w;
      which = e;
    }
  }
  return worst;
}

}  // namespace

TetContactStep tetStableTimeStepWithContact(const TetModel& model, double elastic_omega,
                                            std::span<const std::int32_t> tets,
                                            std::span<const double> penalty) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  TetContactStep s;
  s.elastic_dt = elastic_omega > 0.0 ? 2.0 / elastic_omega : kInf;
  const double wc = largestContactOmega(model, tets, penalty, s.controlling_tet);
  s.contact_dt = wc > 0.0 ? 2.0 / wc : kInf;
  s.contact_controls = wc > elastic_omega;
  const double w2 = elastic_omega * elastic_omega + wc * wc;
  s.dt = w2 > 0.0 ? 2.0 / std::sqrt(w2) : kInf;
  return s;
}

double tetAutomaticContactPenaltyFactor(const TetModel& model, double elastic_omega,
                                        std::span<const std::int32_t> tets,
                                        std::span<const double> unit_penalty) {
  std::int64_t which = -1;
  const double wc = largestContactOmega(model, tets, unit_penalty, which);
  if (!(wc > 0.0) || !(elastic_omega > 0.0)) return kLargestAutomaticContactPenaltyFactor;
  // The contact's omega scales as factor^(1/2): this factor puts it at the elements' own.
  const double ratio = elastic_omega / wc;
  return std::min(kLargestAutomaticContactPenaltyFactor, ratio * ratio);
}

namespace {

// A tetrahedron's reference geometry as the contact bound reads it: its smallest altitude
// 3 V0 / A_max and, per face k (the one opposite node k), its nodes, area and outward unit normal.
struct ContactFaces {
  double h = 0.0;  // m
  std::int32_t node[4][3];
  double area[4];      // m^2
  double altitude[4];  // m, 3 V0 / area: the altitude onto the face
  double normal[4][3];
};

// False for a flat or inverted tetrahedron (no potential: it takes part in no contact).
bool contactFacesOf(const TetModel& model, std::size_t e, ContactFaces& out) {
  const std::int32_t* n = &model.tets.nodes[4 * e];
  auto x = [&](int a) { return &model.nodes.x0[3 * static_cast<std::size_t>(n[a])]; };
  double largest = 0.0;
  for (int k = 0; k < 4; ++k) {
    int m = 0;
    for (int a = 0; a < 4; ++a)
      if (a != k) out.node[k][m++] = n[a];
    const double* a = x(k == 0 ? 1 : 0);
    const double* b = x(k <= 1 ? 2 : 1);
    const double* c = x(k <= 2 ? 3 : 2);
    const double* opposite = x(k);
    const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double v[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                         e1[0] * e2[1] - e1[1] * e2[0]};
    const double twice = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (!(twice > 0.0)) return false;
    const double inward =
        v[0] * (opposite[0] - a[0]) + v[1] * (opposite[1] - a[1]) + v[2] * (opposite[2] - a[2]);
    const double sign = inward > 0.0 ? -1.0 : 1.0;
    for (int d = 0; d < 3; ++d) out.normal[k][d] = sign * v[d] / twice;
    out.area[k] = 0.5 * twice;
    largest = std::max(largest, twice);
    if (k == 0) out.h = std::abs(inward);  // 6 V0
  }
  for (int k = 0; k < 4; ++k) out.altitude[k] = out.h / (2.0 * out.area[k]);
  out.h /= largest;  // 6 V0 / (2 A_max)
  return out.h > 0.0;
}

// True when another tetrahedron of the model has the face's 3 nodes: an interior face, whose
// contactor forces cancel those of the same face of its neighbour, so it adds no stiffness.
bool sharedFace(const TetModel& model, std::size_t e, const std::int32_t face[3]) {
  const NodeIncidence& inc = model.incidence;
  const auto a = static_cast<std::size_t>(face[0]);
  for (std::int32_t j = inc.offsets[a]; j < inc.offsets[a + 1]; ++j) {
    const auto other = static_cast<std::size_t>(inc.entries[static_cast<std::size_t>(j)] / 4);
    if (other == e) continue;
    int found = 0;
    for (int k = 0; k < 4; ++k) {
      const std::int32_t node = model.tets.nodes[4 * other + static_cast<std::size_t>(k)];
      found += node == face[1] || node == face[2];
    }
    if (found == 2) return true;
  }
  return false;
}

// True when the face lies on a coordinate plane its 3 nodes are held normal to: a symmetry plane
// (or a support), with nothing of the model beyond it to press through it.
bool onHeldPlane(const NodeState& nodes, const std::int32_t face[3], const double normal[3]) {
  for (int k = 0; k < 3; ++k) {
    if (std::abs(normal[k]) < 1.0 - 1e-9) continue;
    bool held = true;
    for (int a = 0; a < 3; ++a)
      held =
          held && nodes.fixed[3 * static_cast<std::size_t>(face[a]) + static_cast<std::size_t>(k)];
    if (held) return true;
  }
  return false;
}

TetContactStep contactStep(double elastic_omega, double contact_omega_squared, std::int64_t which) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  TetContactStep s;
  const double wc = std::sqrt(contact_omega_squared);
  s.elastic_dt = elastic_omega > 0.0 ? 2.0 / elastic_omega : kInf;
  s.contact_dt = wc > 0.0 ? 2.0 / wc : kInf;
  s.contact_controls = wc > elastic_omega;
  s.controlling_tet = which;
  const double w2 = elastic_omega * elastic_omega + contact_omega_squared;
  s.dt = w2 > 0.0 ? 2.0 / std::sqrt(w2) : kInf;
  return s;
}

}  // namespace

double tetMeshContactOmegaSquared(const TetModel& model, std::span<const std::int32_t> tets,
                                  std::span<const double> penalty,
                                  const TetContactBoundOptions& options, std::int64_t* which,
                                  std::vector<double>* free_pair) {
  const TetState& t = model.tets;
  if (free_pair) free_pair->assign(tets.size(), 0.0);
  const NodeState& nodes = model.nodes;
  std::vector<ContactFaces> faces(tets.size());
  std::vector<std::uint8_t> usable(tets.size(), 0);
  // Which faces are surfaces (not shared, not on a held plane), per listed tetrahedron.
  std::vector<std::array<std::uint8_t, 4>> surface(tets.size(), std::array<std::uint8_t, 4>{});
  for (std::size_t k = 0; k < tets.size(); ++k) {
    const auto e = static_cast<std::size_t>(tets[k]);
    usable[k] = contactFacesOf(model, e, faces[k]);
    if (!usable[k]) continue;
    for (int f = 0; f < 4; ++f)
      surface[k][static_cast<std::size_t>(f)] =
          !sharedFace(model, e, faces[k].node[f]) &&
          !onHeldPlane(nodes, faces[k].node[f], faces[k].normal[f]);
  }
  // What may press on a tetrahedron of group g: the listed tetrahedra of the other groups, and
  // those of g too where g has tetrahedra that may crack (crack faces touch their own group). Of
  // those, per group: the largest penalty (a couple takes the smaller of its two) and h_B, the
  // steepest potential. Pressed through a surface face f of a target, the potential rises as
  // 4 lambda_f, |grad phi| = 4 / h_f with h_f = 3 V0 / A_f the altitude onto f (the overlap is
  // shallow: at p = 3 E a 2 GPa pressure is phi = 0.01, a depth of h / 400), so h_B is the
  // smallest altitude onto a surface face. Rigid tetrahedra press as the others. Without groups
  // every tetrahedron may press on every other.
  const std::span<const std::int32_t> group = options.contact_group;
  auto groupOf = [&](std::size_t e) { return group.empty() ? 0 : group[e]; };
  std::int32_t groups = 1;
  for (std::int32_t e : tets) groups = std::max(groups, groupOf(static_cast<std::size_t>(e)) + 1);
  const auto g_count = static_cast<std::size_t>(groups);
  std::vector<std::uint8_t> self(g_count, group.empty() ? 1 : 0);
  for (std::int32_t e : options.may_crack)
    self[static_cast<std::size_t>(groupOf(static_cast<std::size_t>(e)))] = 1;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Per group, over its own listed tetrahedra: largest penalty, smallest surface-face altitude.
  std::vector<double> own_p(g_count, 0.0), own_h(g_count, kInf);
  double h_free = kInf;  // the free-pair bound's: the smallest altitude of all, as contactOmega3
  for (std::size_t k = 0; k < tets.size(); ++k) {
    if (!usable[k]) continue;
    const auto e = static_cast<std::size_t>(tets[k]);
    const auto g = static_cast<std::size_t>(groupOf(e));
    own_p[g] = std::max(own_p[g], penalty[e]);
    h_free = std::min(h_free, faces[k].h);
    for (int f = 0; f < 4; ++f)
      if (surface[k][static_cast<std::size_t>(f)])
        own_h[g] = std::min(own_h[g], faces[k].altitude[f]);
  }
  std::vector<double> press_p(g_count, 0.0), h_other(g_count, kInf);
  for (std::size_t g = 0; g < g_count; ++g)
    for (std::size_t o = 0; o < g_count; ++o) {
      if (o == g && !self[g]) continue;
      press_p[g] = std::max(press_p[g], own_p[o]);
      h_other[g] = std::min(h_other[g], own_h[o]);
    }
  std::vector<std::uint8_t> cracking_node(nodes.count(), 0);
  for (std::int32_t e : options.may_crack)
    for (std::size_t a = 0; a < 4; ++a)
      cracking_node[static_cast<std::size_t>(t.nodes[4 * static_cast<std::size_t>(e) + a])] = 1;
  // S_i, the upper triangle xx, xy, xz, yy, yz, zz per node, and a tetrahedron of its faces.
  std::vector<std::array<double, 6>> S(nodes.count(), std::array<double, 6>{});
  std::vector<std::int64_t> source(nodes.count(), -1);
  const double ratio = std::max(0.0, options.tangential_ratio);
  // R_g: the largest lambda_max(P_i S_i P_i) / m_i over group g (a free tetrahedron's bound
  // without the two sides' factor 2), and the tetrahedron of it.
  std::vector<double> R(g_count, 0.0);
  std::vector<std::int64_t> R_tet(g_count, -1);
  auto raise = [&](std::size_t g, double r, std::int64_t tet) {
    if (r > R[g]) {
      R[g] = r;
      R_tet[g] = tet;
    }
  };
  for (std::size_t k = 0; k < tets.size(); ++k) {
    const auto e = static_cast<std::size_t>(tets[k]);
    const MaterialLaw& law = model.laws[static_cast<std::size_t>(t.material[e])];
    const auto g = static_cast<std::size_t>(groupOf(e));
    // Nothing may press on it: no stiffness (one group, no fracture: no couple forms).
    if (!std::isfinite(h_other[g])) continue;
    const double p = std::min(penalty[e], press_p[g]);
    if (law.kind == LawKind::Rigid || !(p > 0.0) || !usable[k]) continue;
    const ContactFaces& c = faces[k];
    bool free = false;
    for (std::size_t a = 0; a < 4; ++a)
      free = free || cracking_node[static_cast<std::size_t>(t.nodes[4 * e + a])];
    if (free) {
      // A lone tetrahedron's 3 face nodes on rho V0 / 4 each, 4 p A (1 / h + 1 / h_B) both ways
      // on the face, two bodies: omega^2 = 32 p (1 / h + 1 / h_B) / (rho h), contactOmega3's
      // 64 p / (rho h^2) at h_B = h.
      const double rho = t.densityOf(e, model.laws);
      if (!(rho > 0.0)) continue;
      const double own = 16.0 * p * (1.0 / c.h + 1.0 / h_free) / (rho * c.h);
      if (free_pair) (*free_pair)[k] = own;
      raise(g, own, tets[k]);
    }
    // Its faces join the rows of its nodes that keep their mass (a node no tetrahedron that may
    // crack has keeps all its tetrahedra, so its mass, whatever cracks open around it).
    for (int f = 0; f < 4; ++f) {
      if (!surface[k][static_cast<std::size_t>(f)]) continue;
      // k_f A_f / 3 on each of its nodes: int N_i dA = A / 3.
      const double w = c.area[f] / 3.0 * 4.0 * p * (1.0 / c.altitude[f] + 1.0 / h_other[g]);
      const double* n = c.normal[f];
      const double along = w * (1.0 - ratio), across = w * ratio;
      for (const std::int32_t node : c.node[f]) {
        std::array<double, 6>& s = S[static_cast<std::size_t>(node)];
        s[0] += along * n[0] * n[0] + across;
        s[1] += along * n[0] * n[1];
        s[2] += along * n[0] * n[2];
        s[3] += along * n[1] * n[1] + across;
        s[4] += along * n[1] * n[2];
        s[5] += along * n[2] * n[2] + across;
        if (source[static_cast<std::size_t>(node)] < 0)
          source[static_cast<std::size_t>(node)] = tets[k];
      }
    }
  }
  for (std::size_t i = 0; i < nodes.count(); ++i) {
    if (source[i] < 0 || cracking_node[i] || !(nodes.mass[i] > 0.0)) continue;
    const std::array<double, 6>& s = S[i];
    Eigen::Matrix3d A;
    A << s[0], s[1], s[2], s[1], s[3], s[4], s[2], s[4], s[5];
    for (int d = 0; d < 3; ++d)
      if (nodes.fixed[3 * i + static_cast<std::size_t>(d)]) {
        A.row(d).setZero();
        A.col(d).setZero();
      }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A, Eigen::EigenvaluesOnly);
    raise(static_cast<std::size_t>(groupOf(static_cast<std::size_t>(source[i]))),
          eig.eigenvalues()(2) / nodes.mass[i], source[i]);
  }
  // The two sides of a contact between groups g and o: (a - b)^2 <= (1 + t) a^2 + (1 + 1/t) b^2
  // with t = R_o / R_g puts both sides' bound at R_g + R_o (2 R_g within a group): the relative
  // mode's k (1 / m_a + 1 / m_b), not 2 k / min(m).
  double worst = 0.0;
  std::int64_t worst_tet = -1;
  for (std::size_t g = 0; g < g_count; ++g)
    for (std::size_t o = g; o < g_count; ++o) {
      if (!std::isfinite(own_h[g]) || !std::isfinite(own_h[o]) || (o == g && !self[g])) continue;
      const double w2 = R[g] + R[o];
      if (w2 > worst) {
        worst = w2;
        worst_tet = R[g] >= R[o] ? R_tet[g] : R_tet[o];
      }
    }
  if (which) *which = worst_tet;
  return worst;
}

TetContactStep tetStableTimeStepWithContact(const TetModel& model, double elastic_omega,
                                            std::span<const std::int32_t> tets,
                                            std::span<const double> penalty,
                                            const TetContactBoundOptions& options) {
  std::int64_t which = -1;
  const double w2 = tetMeshContactOmegaSquared(model, tets, penalty, options, &which);
  return contactStep(elastic_omega, w2, which);
}

double tetAutomaticContactPenaltyFactor(const TetModel& model, double elastic_omega,
                                        std::span<const std::int32_t> tets,
                                        std::span<const double> unit_penalty,
                                        const TetContactBoundOptions& options) {
  const double w2 = tetMeshContactOmegaSquared(model, tets, unit_penalty, options);
  if (!(w2 > 0.0) || !(elastic_omega > 0.0)) return kLargestAutomaticContactPenaltyFactor;
  // omega_c^2 is linear in the factor: this one puts it at the elements' own.
  return std::min(kLargestAutomaticContactPenaltyFactor, elastic_omega * elastic_omega / w2);
}

}  // namespace fdem::solver
