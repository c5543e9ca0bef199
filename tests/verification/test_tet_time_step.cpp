// V7 in 3D (VERIFICATION.md): the tetrahedra's computed stable step (Lanczos) is within 5 % of
// 2 / omega_max from power iteration on the force kernel itself, below the free-element bound; a
// run at 0.9 x the computed limit stays bounded, at 1.05 x it runs away; for the linear and the
// edge-smoothed tetrahedra, whose softer stiffness has the longer step (docs/theory.md "3D
// element"). With contact: the meshed-body bound (tetMeshContactOmegaSquared) against power
// iteration on the element and contact kernels of two meshed boxes pressed together.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "../common/figures.hpp"
#include "fdem/solver/contact/forces3d.hpp"
#include "fdem/solver/solid3d/tet_model.hpp"
#include "fdem/solver/solid3d/tet_simulation.hpp"
#include "fdem/solver/solid3d/tet_time_step.hpp"

namespace fdem::solver {

// GoogleTest names a formulation by its name rather than its byte.
void PrintTo(TetFormulation f, std::ostream* os) {
  *os << tetFormulationName(f);
}

namespace {

std::string formulationName(const ::testing::TestParamInfo<TetFormulation>& param) {
  return tetFormulationName(param.param);
}

// A distorted glass block 4 x 3 x 3 mm, its bottom face held.
TetModel distortedBlock(TetFormulation formulation) {
  const TetMesh mesh = structuredBoxMesh({4, 3, 3}, {0.004, 0.003, 0.003}, 0.2, 11);
  const std::vector<std::int32_t> material(mesh.tets.size() / 4, 0);
  TetModel model = buildTetModel(mesh.x0, mesh.tets, material, {neoHookeanLaw3(70e9, 0.22, 2500.0)},
                                 {}, {}, formulation);
  for (std::int32_t n : nodesWhere(model.nodes, [](const double* x) { return x[2] < 1e-12; }))
    holdNode(model.nodes, static_cast<std::size_t>(n));
  return model;
}

TEST(V7TetTimeStep, ElementMatrixIsTheKernelsTangent) {
  // One distorted tetrahedron: the 12 x 12 matrix against central differences of the kernel's
  // forces, and its six rigid-body modes (zero eigenvalues: K annihilates them).
  const std::vector<double> x0 = {0.0,    0.0,    0.0,    1.1e-3,  0.1e-3, -0.2e-3,
                                  0.2e-3, 0.9e-3, 0.1e-3, 0.15e-3, 0.3e-3, 1.2e-3};
  const std::vector<std::int32_t> nodes = {0, 1, 2, 3}, material = {0};
  TetModel model = buildTetModel(x0, nodes, material, {neoHookeanLaw3(70e9, 0.22, 2500.0)}, {}, {},
                                 TetFormulation::Linear);
  const MaterialLaw& law = model.laws[0];
  const std::array<double, 144> K = tetStiffness(model.tets.inv_ref.data(), model.tets.volume0[0],
                                                 law.neo_hookean.lambda, law.neo_hookean.mu);
  const TetForceParams params{model.laws, 0.0, {}};
  const double eps = 1e-10;
  std::vector<double> zero(12, 0.0), xp(12), xm(12);
  double worst = 0.0, largest = 0.0;
  for (std::size_t j = 0; j < 12; ++j) {
    xp = x0;
    xm = x0;
    xp[j] += eps;
    xm[j] -= eps;
    computeTetForces(params, xp, zero, model.tets);
    const std::vector<double> fp = model.tets.nodal_force;
    computeTetForces(params, xm, zero, model.tets);
    for (std::size_t i = 0; i < 12; ++i) {
      const double column = -(fp[i] - model.tets.nodal_force[i]) / (2 * eps);
      worst = std::max(worst, std::abs(column - K[12 * i + j]));
      largest = std::max(largest, std::abs(K[12 * i + j]));
    }
  }
  // Rigid modes: translations and the small rotations u = w x X.
  double rigid = 0.0;
  for (int mode = 0; mode < 6; ++mode) {
    std::array<double, 12> u{};
    for (int a = 0; a < 4; ++a) {
      const double* X = &x0[3 * a];
      if (mode < 3) {
        u[3 * a + mode] = 1.0e-3;  // as large as the rotations' displacements
      } else {
        double w[3] = {0, 0, 0};
        w[mode - 3] = 1.0;
        u[3 * a] = w[1] * X[2] - w[2] * X[1];
        u[3 * a + 1] = w[2] * X[0] - w[0] * X[2];
        u[3 * a + 2] = w[0] * X[1] - w[1] * X[0];
      }
    }
    for (int i = 0; i < 12; ++i) {
      double ku = 0.0;
      for (int j = 0; j < 12; ++j) ku += K[12 * i + j] * u[j];
      rigid = std::max(rigid, std::abs(ku) / (largest * 1e-3));
    }
  }
  std::printf(
      "12 x 12 stiffness against the kernel's tangent: %.2e of its largest entry; rigid "
      "modes %.2e\n",
      worst / largest, rigid);
  EXPECT_LT(worst / largest, 1e-5);  // central differences at 1e-10 m: ~1e-7 round-off
  EXPECT_LT(rigid, 1e-12);
}

// The figure's name: the linear tetrahedron's keep the names they had before the smoothed ones.
std::string figure(TetFormulation formulation, const std::string& name) {
  return formulation == TetFormulation::Linear
             ? "v7_3d." + name
             : std::string("v7_3d.") + tetFormulationName(formulation) + "." + name;
}

class V7TetStableStep : public ::testing::TestWithParam<TetFormulation> {};

TEST_P(V7TetStableStep, ComputedLimitMatchesPowerIteration) {
  const TetModel model = distortedBlock(GetParam());
  const TetStableStep limit = tetStableTimeStep(model);
  const double omega = tetMaxFrequencyByPowerIteration(model, 4000);
  const double exact = 2.0 / omega;
  const double free_dt = 2.0 / std::sqrt(freeTetOmegaSquared(model));
  std::printf(
      "%zu %s tetrahedra: Lanczos dt limit %.5g s (%d iterations), 2/omega_max by power "
      "iteration %.5g s, ratio %.5f; free-element bound %.5g s (%.3f of the limit)\n",
      model.tets.count(), tetFormulationName(GetParam()), limit.dt, limit.iterations, exact,
      limit.dt / exact, free_dt, free_dt / limit.dt);
  testing::recordFigure(figure(GetParam(), "dt_limit"), limit.dt, "s");
  testing::recordFigure(figure(GetParam(), "dt_ratio"), limit.dt / exact,
                        "computed limit / (2 / omega_max)");
  testing::recordFigure(figure(GetParam(), "free_element_ratio"), free_dt / limit.dt,
                        "free-element bound / computed limit");
  // Lanczos with its residual bound is at or above omega_max; power iteration approaches it from
  // below: the computed limit is the smaller, within 5 %.
  EXPECT_LE(limit.dt, exact * (1.0 + 1e-9));
  EXPECT_GT(limit.dt, 0.95 * exact);
  // The element eigenvalue theorem: no mesh mode is stiffer than the stiffest free element.
  EXPECT_LE(free_dt, limit.dt * (1.0 + 1e-9));
  if (GetParam() == TetFormulation::Linear) return;
  // Smoothed: the softer stiffness has the longer step, and its domains' bound lies between the
  // linear tetrahedra's (what a fragment of one tetrahedron needs, where every domain is its
  // own) and the limit.
  const TetModel linear = distortedBlock(TetFormulation::Linear);
  const double linear_dt = tetStableTimeStep(linear).dt;
  const double linear_free_dt = 2.0 / std::sqrt(freeTetOmegaSquared(linear));
  std::printf(
      "  against linear tetrahedra: limit x %.3f; their free-element bound %.3f of this "
      "limit\n",
      limit.dt / linear_dt, linear_free_dt / limit.dt);
  testing::recordFigure(figure(GetParam(), "dt_over_linear"), limit.dt / linear_dt,
                        "limit / the linear tetrahedra's");
  EXPECT_GT(limit.dt, linear_dt);
  EXPECT_LE(linear_free_dt, free_dt * (1.0 + 1e-9));
}

// Largest energy over a run at dt = factor x the computed limit, relative to the start.
double energyGrowth(double factor, TetFormulation formulation) {
  TetModel model = distortedBlock(formulation);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (std::size_t i = 0; i < model.nodes.v.size(); ++i)
    if (!model.nodes.fixed[i]) model.nodes.v[i] = 0.01 * noise(rng);  // every mode excited
  const double dt = factor * tetStableTimeStep(model).dt;
  TetSimulation sim(std::move(model), dt);
  const double e0 = sim.ledger().kinetic;
  double worst = 0.0;
  for (int s = 0; s < 3000; ++s) {
    if (sim.step()) return INFINITY;  // stopped: inverted or non-finite
    worst = std::max(worst, sim.ledger().kinetic + sim.ledger().strain);
  }
  return worst / e0;
}

TEST_P(V7TetStableStep, StableBelowUnstableAbove) {
  const double below = energyGrowth(0.9, GetParam());
  const double above = energyGrowth(1.05, GetParam());
  std::printf("energy growth over 3000 steps: %.3g at 0.9 x the limit, %.3g at 1.05 x\n", below,
              above);
  testing::recordFigure(figure(GetParam(), "energy_growth_at_0.9"), below,
                        "largest energy / initial");
  EXPECT_LT(below, 2.0);
  EXPECT_GT(above, 1e6);
}

INSTANTIATE_TEST_SUITE_P(Formulations, V7TetStableStep,
                         ::testing::Values(TetFormulation::Linear, TetFormulation::EdgeSmoothed),
                         formulationName);

// Two meshed boxes pressed into contact: a glass block 4 x 4 x 2 mm (its bottom held) and a steel
// block 3 x 3 x 1.5 mm pressed 20 um into its top, offset so that no faces line up, jittered
// meshes of different sizes, every couple whose boxes meet formed.
struct PressedBoxes {
  TetModel model;
  std::vector<std::int32_t> surface;  // the tetrahedra with a face on their box's surface
  std::vector<Couple> couples;        // glass tetrahedron first
  std::vector<double> penalty;        // Pa, per tetrahedron
  std::vector<std::int32_t> group;    // per tetrahedron: 0 the glass, 1 the steel
};

PressedBoxes pressedBoxes(double penalty_factor) {
  const double overlap = 20e-6;
  const TetMesh a = structuredBoxMesh({4, 4, 2}, {4e-3, 4e-3, 2e-3}, 0.1, 5);
  const TetMesh b = structuredBoxMesh({4, 4, 3}, {3e-3, 3e-3, 1.5e-3}, 0.1, 7);
  const double shift[3] = {0.45e-3, 0.55e-3, 2e-3 - overlap};
  std::vector<double> x0 = a.x0;
  for (std::size_t i = 0; i < b.x0.size(); ++i) x0.push_back(b.x0[i] + shift[i % 3]);
  std::vector<std::int32_t> tets = a.tets;
  const auto offset = static_cast<std::int32_t>(a.x0.size() / 3);
  for (std::int32_t n : b.tets) tets.push_back(n + offset);
  const std::size_t a_count = a.tets.size() / 4;
  std::vector<std::int32_t> material(tets.size() / 4, 1);
  std::fill(material.begin(), material.begin() + static_cast<std::ptrdiff_t>(a_count), 0);
  PressedBoxes out{
      buildTetModel(x0, tets, material,
                    {neoHookeanLaw3(70e9, 0.22, 2500.0), neoHookeanLaw3(210e9, 0.3, 7850.0)}),
      {},
      {},
      {},
      material};
  for (std::int32_t n : nodesWhere(out.model.nodes, [](const double* x) { return x[2] < 1e-12; }))
    holdNode(out.model.nodes, static_cast<std::size_t>(n));
  const TetState& t = out.model.tets;
  for (std::size_t e = 0; e < t.count(); ++e)
    out.penalty.push_back(penalty_factor * (t.material[e] == 0 ? 70e9 : 210e9));
  // Surface tetrahedra: a face no other tetrahedron has (the boxes share no nodes).
  std::map<std::array<std::int32_t, 3>, int> uses;
  auto faceOf = [&](std::size_t e, int f) {
    std::array<std::int32_t, 3> k{};
    int m = 0;
    for (int j = 0; j < 4; ++j)
      if (j != f) k[static_cast<std::size_t>(m++)] = t.nodes[4 * e + static_cast<std::size_t>(j)];
    std::sort(k.begin(), k.end());
    return k;
  };
  for (std::size_t e = 0; e < t.count(); ++e)
    for (int f = 0; f < 4; ++f) ++uses[faceOf(e, f)];
  for (std::size_t e = 0; e < t.count(); ++e)
    for (int f = 0; f < 4; ++f)
      if (uses[faceOf(e, f)] == 1) {
        out.surface.push_back(static_cast<std::int32_t>(e));
        break;
      }
  auto box = [&](std::size_t e, double lo[3], double hi[3]) {
    for (int d = 0; d < 3; ++d) {
      lo[d] = INFINITY;
      hi[d] = -INFINITY;
    }
    for (std::size_t k = 0; k < 4; ++k)
      for (std::size_t d = 0; d < 3; ++d) {
        const double v = out.model.nodes.x0[3 * static_cast<std::size_t>(t.nodes[4 * e + k]) + d];
        lo[d] = std::min(lo[d], v);
        hi[d] = std::max(hi[d], v);
      }
  };
  for (std::int32_t i : out.surface) {
    if (static_cast<std::size_t>(i) >= a_count) continue;
    double alo[3], ahi[3];
    box(static_cast<std::size_t>(i), alo, ahi);
    for (std::int32_t j : out.surface) {
      if (static_cast<std::size_t>(j) < a_count) continue;
      double blo[3], bhi[3];
      box(static_cast<std::size_t>(j), blo, bhi);
      bool meet = true;
      for (int d = 0; d < 3; ++d) meet = meet && alo[d] <= bhi[d] && blo[d] <= ahi[d];
      if (meet) out.couples.push_back({i, j});
    }
  }
  return out;
}

// omega_max of M^-1 K about the pressed state by power iteration, K u from central differences
// of the element pass (with_elements) plus the contact pass over the couples (friction off):
// the kernels themselves, as tetMaxFrequencyByPowerIteration. Also counts the acting couples.
double pressedOmega(const PressedBoxes& boxes, bool with_elements, int iterations,
                    std::size_t& acting_count) {
  const TetModel& model = boxes.model;
  TetState work = model.tets;
  const NodeState& nodes = model.nodes;
  const std::size_t ndof = nodes.x0.size();
  const TetForceParams params{model.laws, 0.0, {}};
  ContactParams cp;
  cp.penalty = boxes.penalty;
  std::vector<CoupleHistory3> history(boxes.couples.size());
  ActingCouples3 acting;
  std::vector<double> zero_v(ndof, 0.0), u(ndof), fp(ndof), fm(ndof), xs(ndof), fe(ndof);
  auto force = [&](const std::vector<double>& x, std::vector<double>& f) {
    std::fill(f.begin(), f.end(), 0.0);
    if (with_elements) {
      computeTetForces(params, x, zero_v, work);
      gatherTetForces(model.incidence, work.nodal_force, f);
    }
    std::fill(history.begin(), history.end(), CoupleHistory3{});
    computeContactForces3(cp, x, zero_v, work.nodes, boxes.couples, history, ActingCouples3{},
                          acting);
    acting_count = acting.count();
    acting.forEach([&](std::int32_t c, const CoupleForces3& cf) {
      const Couple& pair = boxes.couples[static_cast<std::size_t>(c)];
      for (std::size_t a = 0; a < 8; ++a) {
        const std::int32_t e = a < 4 ? pair.first : pair.second;
        const auto node =
            static_cast<std::size_t>(work.nodes[4 * static_cast<std::size_t>(e) + a % 4]);
        for (std::size_t d = 0; d < 3; ++d) f[3 * node + d] += cf.normal[3 * a + d];
      }
    });
  };
  const double eps = 1e-7 * std::cbrt(*std::min_element(work.volume0.begin(), work.volume0.end()));
  for (std::size_t i = 0; i < ndof; ++i)
    u[i] = nodes.fixed[i] ? 0.0 : 1.0 + 0.37 * std::sin(1.7 * static_cast<double>(i));
  double lambda = 0.0;
  for (int it = 0; it < iterations; ++it) {
    double norm = 0.0;
    for (double v : u) norm = std::max(norm, std::abs(v));
    for (double& v : u) v /= norm;
    for (std::size_t i = 0; i < ndof; ++i) xs[i] = nodes.x0[i] + eps * u[i];
    force(xs, fp);
    for (std::size_t i = 0; i < ndof; ++i) xs[i] = nodes.x0[i] - eps * u[i];
    force(xs, fm);
    double num = 0.0, den = 0.0;
    for (std::size_t i = 0; i < ndof; ++i) {
      const double mass = nodes.mass[i / 3];
      const double next = nodes.fixed[i] ? 0.0 : -(fp[i] - fm[i]) / (2.0 * eps) / mass;
      num += u[i] * mass * next;
      den += u[i] * mass * u[i];
      u[i] = next;
    }
    lambda = num / den;
  }
  return std::sqrt(std::max(lambda, 0.0));
}

TEST(V7TetContactStep, MeshBoundAgainstPowerIterationOnPressedBoxes) {
  for (const double factor : {1.0, 3.0}) {
    const PressedBoxes boxes = pressedBoxes(factor);
    const TetModel& model = boxes.model;
    std::size_t acting = 0;
    const double contact_only = pressedOmega(boxes, false, 3000, acting);
    const double measured = pressedOmega(boxes, true, 3000, acting);
    const double elastic = tetStableTimeStep(model).omega_max;
    // The bound over every surface tetrahedron (what a run uses: contact may form anywhere), and
    // over those of the couples that act here only (the derivation's own case).
    std::vector<std::int32_t> touching;
    for (const Couple& c : boxes.couples) {
      touching.push_back(c.first);
      touching.push_back(c.second);
    }
    std::sort(touching.begin(), touching.end());
    touching.erase(std::unique(touching.begin(), touching.end()), touching.end());
    const TetContactBoundOptions options{{}, boxes.group, 0.0};
    const double wc =
        std::sqrt(tetMeshContactOmegaSquared(model, boxes.surface, boxes.penalty, options));
    const double wc_touching =
        std::sqrt(tetMeshContactOmegaSquared(model, touching, boxes.penalty, options));
    const TetContactStep mesh =
        tetStableTimeStepWithContact(model, elastic, boxes.surface, boxes.penalty, options);
    const TetContactStep free =
        tetStableTimeStepWithContact(model, elastic, boxes.surface, boxes.penalty);
    const double bound = 2.0 / mesh.dt;
    std::printf(
        "penalty %.0f E, %zu couples (%zu acting), %zu tetrahedra: omega by power iteration %.5g "
        "(contact alone %.5g, elements %.5g); mesh bound %.5g (contact %.5g, over the acting "
        "couples' tetrahedra %.5g), free-pair bound %.5g (contact %.5g); bound / measured %.3f, "
        "contact %.3f (%.3f); free / measured %.3f\n",
        factor, boxes.couples.size(), acting, model.tets.count(), measured, contact_only, elastic,
        bound, wc, wc_touching, 2.0 / free.dt, 2.0 / free.contact_dt, bound / measured,
        wc / contact_only, wc_touching / contact_only, (2.0 / free.dt) / measured);
    const std::string name = "v7_3d.contact_" + std::to_string(static_cast<int>(factor)) + "E.";
    testing::recordFigure(name + "bound_over_measured", bound / measured,
                          "(omega_el^2 + omega_c^2)^1/2 / power iteration");
    testing::recordFigure(name + "contact_bound_over_measured", wc_touching / contact_only,
                          "omega_c over the couples' tetrahedra / power iteration, contact alone");
    testing::recordFigure(name + "mesh_over_free_step", mesh.dt / free.dt,
                          "mesh-bound step / free-pair step");
    ASSERT_GT(acting, 20u);
    // Safe: at or above the true omega_max of the pressed, linearised system, with contact alone
    // and with the elements; power iteration approaches it from below.
    EXPECT_GE(wc_touching, contact_only);
    EXPECT_GE(wc, wc_touching);
    EXPECT_GE(bound, measured);
    // And within a factor of it: measured 1.84 for the contact alone and 1.78 (1 E), 1.89 (3 E)
    // with the elements, where the free pair's bound is 4.1 and 4.7 times omega. The slack: the
    // bound is the lightest surface node's, wherever it is, and takes the smallest surface
    // altitude of the other body for the side that presses. The step is 2.3 and 2.5 times the
    // free pair's.
    EXPECT_LT(wc_touching / contact_only, 2.2);
    EXPECT_LT(bound / measured, 2.2);
    EXPECT_GT(mesh.dt, 2.0 * free.dt);
  }
}

}  // namespace
}  // namespace fdem::solver
