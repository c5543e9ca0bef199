// The tetrahedral model's builder (reference geometry, lumped masses, incidence, formulation), the
// held dofs, and a structured box mesh for tests and benchmarks.
#include "fdem/solver/solid3d/tet_model.hpp"

#include <algorithm>
#include <cstddef>
#include <stdexcept>
#include <string>

#include "fdem/solver/kernels/materials3d.hpp"

namespace fdem::solver {

namespace {

[[noreturn]] void fail(const std::string& what) {
  throw std::invalid_argument("buildTetModel: " + what);
}

}  // namespace

TetModel buildTetModel(std::span<const double> x0, std::span<const std::int32_t> tet_nodes,
                       std::span<const std::int32_t> material, std::vector<MaterialLaw> laws,
                       std::span<const std::int32_t> body, std::span<const std::int32_t> ply,
                       TetFormulation formulation) {
  if (x0.size() % 3 != 0) fail("x0 has " + std::to_string(x0.size()) + " values, not 3 per node");
  if (tet_nodes.size() % 4 != 0)
    fail("tet_nodes has " + std::to_string(tet_nodes.size()) + " values, not 4 per tetrahedron");
  const std::size_t n = x0.size() / 3, m = tet_nodes.size() / 4;
  if (material.size() != m)
    fail(std::to_string(material.size()) + " materials for " + std::to_string(m) + " tetrahedra");
  if (!body.empty() && body.size() != m)
    fail(std::to_string(body.size()) + " bodies for " + std::to_string(m) + " tetrahedra");
  if (!ply.empty() && ply.size() != m)
    fail(std::to_string(ply.size()) + " plies for " + std::to_string(m) + " tetrahedra");

  TetModel model;
  model.laws = std::move(laws);
  NodeState& nodes = model.nodes;
  nodes.dim = 3;
  nodes.x0.assign(x0.begin(), x0.end());
  nodes.x = nodes.x0;
  nodes.v.assign(3 * n, 0.0);
  nodes.f.assign(3 * n, 0.0);
  nodes.mass.assign(n, 0.0);
  nodes.fixed.assign(3 * n, 0);
  nodes.fixed_velocity.assign(3 * n, 0.0);
  nodes.body.assign(n, 0);

  TetState& tets = model.tets;
  tets.nodes.assign(tet_nodes.begin(), tet_nodes.end());
  tets.material.assign(material.begin(), material.end());
  tets.resize(m);
  for (std::size_t e = 0; e < m; ++e) {
    if (material[e] < 0 || static_cast<std::size_t>(material[e]) >= model.laws.size())
      fail("tetrahedron " + std::to_string(e) + " names material " + std::to_string(material[e]) +
           " of " + std::to_string(model.laws.size()));
    const std::int32_t* c = &tets.nodes[4 * e];
    for (int k = 0; k < 4; ++k)
      if (c[k] < 0 || static_cast<std::size_t>(c[k]) >= n)
        fail("tetrahedron " + std::to_string(e) + " names node " + std::to_string(c[k]) + " of " +
             std::to_string(n));
    if (!tetReferenceGeometry(&nodes.x0[3 * c[0]], &nodes.x0[3 * c[1]], &nodes.x0[3 * c[2]],
                              &nodes.x0[3 * c[3]], &tets.inv_ref[9 * e], tets.volume0[e]))
      fail("tetrahedron " + std::to_string(e) + " (nodes " + std::to_string(c[0]) + ", " +
           std::to_string(c[1]) + ", " + std::to_string(c[2]) + ", " + std::to_string(c[3]) +
           ") is degenerate or negatively oriented (volume " + std::to_string(tets.volume0[e]) +
           " m^3)");
    tets.body[e] = body.empty() ? 0 : body[e];
    tets.ply[e] = ply.empty() ? -1 : ply[e];
    for (int k = 0; k < 4; ++k) nodes.body[static_cast<std::size_t>(c[k])] = tets.body[e];
  }
  lumpTetMasses(tets, model.laws, nodes.mass);

  setTetFormulation(tets, formulation, model.laws);
  model.incidence = buildNodeIncidence(n, tets.nodes, 4);
  return model;
}

std::vector<std::int32_t> setRigidBody(TetModel& model, std::int32_t body) {
  TetState& tets = model.tets;
  if (!model.rigid_nodes.empty())
    throw std::invalid_argument("setRigidBody: the model has a rigid body already");
  std::vector<std::uint8_t> on_body(model.nodes.count(), 0);
  std::vector<std::int32_t> copy_of(model.laws.size(), -1), sources;
  for (std::size_t e = 0; e < tets.count(); ++e) {
    if (tets.body[e] != body) continue;
    const auto law = static_cast<std::size_t>(tets.material[e]);
    if (copy_of[law] < 0) {
      copy_of[law] = static_cast<std::int32_t>(model.laws.size());
      MaterialLaw rigid = model.laws[law];
      rigid.kind = LawKind::Rigid;
      model.laws.push_back(rigid);
      sources.push_back(static_cast<std::int32_t>(law));
    }
    tets.material[e] = copy_of[law];
    for (std::size_t k = 0; k < 4; ++k)
      on_body[static_cast<std::size_t>(tets.nodes[4 * e + k])] = 1;
  }
  if (sources.empty())
    throw std::invalid_argument("setRigidBody: body " + std::to_string(body) +
                                " has no tetrahedron");
  for (std::size_t e = 0; e < tets.count(); ++e) {
    if (tets.body[e] == body) continue;
    for (std::size_t k = 0; k < 4; ++k)
      if (on_body[static_cast<std::size_t>(tets.nodes[4 * e + k])])
        throw std::invalid_argument("setRigidBody: node " + std::to_string(tets.nodes[4 * e + k]) +
                                    " of rigid body " + std::to_string(body) +
                                    " is shared with tetrahedron " + std::to_string(e) +
                                    " of body " + std::to_string(tets.body[e]));
  }
  for (std::size_t i = 0; i < on_body.size(); ++i)
    if (on_body[i]) model.rigid_nodes.push_back(static_cast<std::int32_t>(i));
  // The domains carry their members' law: set again with the rigid ones.
  setTetFormulation(tets, tets.formulation(), model.laws);
  return sources;
}

void holdDof(NodeState& nodes, std::size_t node, int component, double velocity) {
  if (component < 0 || component > 2 || node >= nodes.count())
    throw std::out_of_range("holdDof: node " + std::to_string(node) + " component " +
                            std::to_string(component) + " is not in the model");
  const std::size_t i = 3 * node + static_cast<std::size_t>(component);
  nodes.fixed[i] = 1;
  nodes.fixed_velocity[i] = velocity;
}

void holdNode(NodeState& nodes, std::size_t node, const std::array<double, 3>& v) {
  for (int d = 0; d < 3; ++d) holdDof(nodes, node, d, v[static_cast<std::size_t>(d)]);
}

namespace {

// A reproducible value in [-1, 1) from an index and a seed (splitmix64): the same mesh on every
// platform, which std::uniform_real_distribution does not promise.
double hashUnit(std::uint64_t index, unsigned seed) {
  std::uint64_t z = index * 0x9E3779B97F4A7C15ull + (static_cast<std::uint64_t>(seed) << 32) +
                    0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-52 - 1.0;
}

}  // namespace

TetMesh structuredBoxMesh(const std::array<int, 3>& cells, const std::array<double, 3>& size,
                          double jitter, unsigned seed) {
  for (int k = 0; k < 3; ++k)
    if (cells[static_cast<std::size_t>(k)] < 1 || !(size[static_cast<std::size_t>(k)] > 0.0))
      throw std::invalid_argument("structuredBoxMesh: cells and sizes must be positive");
  const std::size_t nx = static_cast<std::size_t>(cells[0]) + 1,
                    ny = static_cast<std::size_t>(cells[1]) + 1,
                    nz = static_cast<std::size_t>(cells[2]) + 1;
  TetMesh mesh;
  mesh.x0.resize(3 * nx * ny * nz);
  const double h[3] = {size[0] / cells[0], size[1] / cells[1], size[2] / cells[2]};
  for (std::size_t k = 0; k < nz; ++k)
    for (std::size_t j = 0; j < ny; ++j)
      for (std::size_t i = 0; i < nx; ++i) {
        const std::size_t node = i + nx * (j + ny * k);
        const std::size_t idx[3] = {i, j, k}, last[3] = {nx - 1, ny - 1, nz - 1};
        for (std::size_t d = 0; d < 3; ++d) {
          double x = static_cast<double>(idx[d]) * h[d];
          if (jitter > 0.0 && idx[d] > 0 && idx[d] < last[d])
            x += jitter * h[d] * hashUnit(3 * node + d, seed);
          mesh.x0[3 * node + d] = x;
        }
      }
  // Kuhn's 6 tetrahedra of the unit cube: corner 0 to corner 7 through one edge along each axis
  // in the order of a permutation; corner bits are x = 1, y = 2, z = 4. Odd permutations give a
  // negatively oriented tetrahedron, fixed by swapping its last two corners.
  constexpr int kPerm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  constexpr bool kOdd[6] = {false, true, true, false, false, true};
  const std::size_t cell_count = static_cast<std::size_t>(cells[0]) *
                                 static_cast<std::size_t>(cells[1]) *
                                 static_cast<std::size_t>(cells[2]);
  mesh.tets.reserve(24 * cell_count);
  for (std::size_t k = 0; k + 1 < nz; ++k)
    for (std::size_t j = 0; j + 1 < ny; ++j)
      for (std::size_t i = 0; i + 1 < nx; ++i) {
        auto corner = [&](int bits) {
          return static_cast<std::int32_t>((i + (bits & 1)) +
                                           nx * ((j + ((bits >> 1) & 1)) + ny * (k + (bits >> 2))));
        };
        for (int p = 0; p < 6; ++p) {
          int bits = 0;
          std::int32_t t[4];
          t[0] = corner(0);
          for (int s = 0; s < 3; ++s) {
            bits |= 1 << kPerm[p][s];
            t[s + 1] = corner(bits);
          }
          if (kOdd[p]) std::swap(t[2], t[3]);
          mesh.tets.insert(mesh.tets.end(), t, t + 4);
        }
      }
  return mesh;
}

MaterialLaw neoHookeanLaw3(double young, double poisson, double density) {
  MaterialLaw law;
  law.kind = LawKind::NeoHookean;
  law.density = density;
  law.neo_hookean.lambda = young * poisson / ((1.0 + poisson) * (1.0 - 2.0 * poisson));
  law.neo_hookean.mu = young / (2.0 * (1.0 + poisson));
  law.neo_hookean.eta = 0.0;
  return law;
}

}  // namespace fdem::solver
