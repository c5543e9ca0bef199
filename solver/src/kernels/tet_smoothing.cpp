// The smoothing domains of the tetrahedra: facet adjacency by sorted node triples, then one
// union-find over the tetrahedra's parts joined across bonded facets (docs/theory.md "3D element").
#include "fdem/solver/kernels/tet_smoothing.hpp"

#include <algorithm>
#include <array>
#include <numeric>
#include <stdexcept>
#include <string>

namespace fdem::solver {

namespace {

// Local edges of a tetrahedron, by their two local nodes.
constexpr int kEdge[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

// Whether part `i` of a tetrahedron lies on its facet k (the facet opposite node k).
bool onFacet(TetFormulation f, int i, int k) {
  switch (f) {
    case TetFormulation::EdgeSmoothed:
      return kEdge[i][0] != k && kEdge[i][1] != k;
    case TetFormulation::FaceSmoothed:
      return i == k;
    case TetFormulation::NodeSmoothed:
      return i != k;
    case TetFormulation::Linear:
      break;
  }
  return false;
}

// The part of tetrahedron `b` (nodes cb) that is the same mesh entity as part i of `a` (nodes ca),
// `b` being a's neighbour across a's facet k, b's facet kb.
int matchingPart(TetFormulation f, const std::int32_t* ca, const std::int32_t* cb, int i, int kb) {
  auto local = [&](std::int32_t node) {
    for (int j = 0; j < 4; ++j)
      if (cb[j] == node) return j;
    return -1;
  };
  switch (f) {
    case TetFormulation::EdgeSmoothed: {
      const int p = local(ca[kEdge[i][0]]), q = local(ca[kEdge[i][1]]);
      for (int j = 0; j < 6; ++j)
        if ((kEdge[j][0] == p && kEdge[j][1] == q) || (kEdge[j][0] == q && kEdge[j][1] == p))
          return j;
      return -1;
    }
    case TetFormulation::FaceSmoothed:
      return kb;
    case TetFormulation::NodeSmoothed:
      return local(ca[i]);
    case TetFormulation::Linear:
      break;
  }
  return -1;
}

struct UnionFind {
  std::vector<std::int32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::int32_t find(std::int32_t a) {
    while (parent[static_cast<std::size_t>(a)] != a) {
      auto& p = parent[static_cast<std::size_t>(a)];
      p = parent[static_cast<std::size_t>(p)];  // path halving
      a = p;
    }
    return a;
  }
  // The smaller root becomes the parent: the result does not depend on the order of the unions.
  void join(std::int32_t a, std::int32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (b < a) std::swap(a, b);
    parent[static_cast<std::size_t>(b)] = a;
  }
};

}  // namespace

int tetSmoothingParts(TetFormulation formulation) {
  switch (formulation) {
    case TetFormulation::EdgeSmoothed:
      return 6;
    case TetFormulation::FaceSmoothed:
    case TetFormulation::NodeSmoothed:
      return 4;
    case TetFormulation::Linear:
      break;
  }
  return 0;
}

const char* tetFormulationName(TetFormulation formulation) {
  switch (formulation) {
    case TetFormulation::EdgeSmoothed:
      return "edge_smoothed";
    case TetFormulation::FaceSmoothed:
      return "face_smoothed";
    case TetFormulation::NodeSmoothed:
      return "node_smoothed";
    case TetFormulation::Linear:
      break;
  }
  return "linear";
}

TetSmoothing buildTetSmoothing(TetFormulation formulation, std::span<const std::int32_t> nodes,
                               std::span<const std::int32_t> material,
                               std::span<const std::int32_t> body, std::span<const double> volume0,
                               std::span<const std::uint8_t> open_faces) {
  const std::size_t n = volume0.size();
  if (nodes.size() != 4 * n || material.size() != n || body.size() != n ||
      (!open_faces.empty() && open_faces.size() != 4 * n))
    throw std::invalid_argument(
        "buildTetSmoothing: nodes, material, body, volume0 and open_faces "
        "disagree in size");
  TetSmoothing s;
  s.formulation = formulation;
  s.parts = tetSmoothingParts(formulation);
  if (s.parts == 0) return s;
  const auto parts = static_cast<std::size_t>(s.parts);

  // Facets by their sorted node triple; equal keys side by side after the sort are neighbours.
  struct Facet {
    std::array<std::int32_t, 3> key;
    std::int32_t side;  // 4 e + k
  };
  std::vector<Facet> facets(4 * n);
  for (std::size_t e = 0; e < n; ++e)
    for (int k = 0; k < 4; ++k) {
      Facet& f = facets[4 * e + static_cast<std::size_t>(k)];
      int q = 0;
      for (int j = 0; j < 4; ++j)
        if (j != k)
          f.key[static_cast<std::size_t>(q++)] = nodes[4 * e + static_cast<std::size_t>(j)];
      std::sort(f.key.begin(), f.key.end());
      f.side = static_cast<std::int32_t>(4 * e) + k;
    }
  std::sort(facets.begin(), facets.end(), [](const Facet& a, const Facet& b) {
    return a.key != b.key ? a.key < b.key : a.side < b.side;
  });

  UnionFind uf(parts * n);
  for (std::size_t i = 0; i < facets.size();) {
    std::size_t j = i + 1;
    while (j < facets.size() && facets[j].key == facets[i].key) ++j;
    if (j - i > 2)
      throw std::invalid_argument("buildTetSmoothing: a facet is shared by " +
                                  std::to_string(j - i) + " tetrahedra (tetrahedron " +
                                  std::to_string(facets[i].side / 4) + ")");
    if (j - i == 2) {
      const auto sa = static_cast<std::size_t>(facets[i].side),
                 sb = static_cast<std::size_t>(facets[i + 1].side);
      const std::size_t a = sa / 4, b = sb / 4;
      const bool open = !open_faces.empty() && (open_faces[sa] || open_faces[sb]);
      if (!open && material[a] == material[b] && body[a] == body[b]) {
        const int ka = static_cast<int>(sa % 4), kb = static_cast<int>(sb % 4);
        for (int p = 0; p < s.parts; ++p) {
          if (!onFacet(formulation, p, ka)) continue;
          const int q = matchingPart(formulation, &nodes[4 * a], &nodes[4 * b], p, kb);
          if (q < 0) throw std::invalid_argument("buildTetSmoothing: inconsistent facet");
          uf.join(static_cast<std::int32_t>(parts * a) + p,
                  static_cast<std::int32_t>(parts * b) + q);
        }
      }
    }
    i = j;
  }

  // Domains numbered by their first part; members come out ascending as the parts are scanned.
  s.domain_of.assign(parts * n, -1);
  std::vector<std::int32_t> id_of_root(parts * n, -1);
  std::int32_t domains = 0;
  for (std::size_t p = 0; p < parts * n; ++p) {
    const auto root = static_cast<std::size_t>(uf.find(static_cast<std::int32_t>(p)));
    if (id_of_root[root] < 0) id_of_root[root] = domains++;
    s.domain_of[p] = id_of_root[root];
  }
  const auto d = static_cast<std::size_t>(domains);
  s.offsets.assign(d + 1, 0);
  for (std::int32_t id : s.domain_of) ++s.offsets[static_cast<std::size_t>(id) + 1];
  for (std::size_t i = 0; i < d; ++i) s.offsets[i + 1] += s.offsets[i];
  s.members.assign(parts * n, 0);
  s.volume.assign(d, 0.0);
  s.material.assign(d, 0);
  std::vector<std::int32_t> fill(s.offsets.begin(), s.offsets.end() - 1);
  for (std::size_t p = 0; p < parts * n; ++p) {
    const auto id = static_cast<std::size_t>(s.domain_of[p]);
    const std::size_t e = p / parts;
    s.members[static_cast<std::size_t>(fill[id]++)] = static_cast<std::int32_t>(e);
    s.volume[id] += volume0[e] / static_cast<double>(s.parts);
    s.material[id] = material[e];
  }
  s.history_slot.assign(d, -1);
  s.weighted_gradient.assign(9 * n, 0.0);
  s.tet_bad.assign(n, 0);
  s.values.assign(static_cast<std::size_t>(TetSmoothing::kValues) * d, 0.0);
  s.domain_bad.assign(d, 0);
  return s;
}

void splitTetSmoothing(TetSmoothing& s, std::span<const std::int32_t> nodes,
                       std::span<const double> volume0, std::span<const std::uint8_t> open_faces,
                       std::span<const std::int32_t> opened_sides,
                       std::vector<std::int32_t>& changed, TetSmoothingSplitScratch& scratch) {
  changed.clear();
  if (s.parts == 0) return;
  const auto parts = static_cast<std::size_t>(s.parts);
  const std::size_t n = s.domain_of.size() / parts;
  if (nodes.size() != 4 * n || open_faces.size() != 4 * n || volume0.size() != n)
    throw std::invalid_argument(
        "splitTetSmoothing: nodes, volume0 or open_faces disagree with the domains");
  // The domains with a part on an opened facet: only they can come apart.
  std::vector<std::int32_t>& affected = scratch.affected;
  affected.clear();
  for (std::int32_t side : opened_sides) {
    const auto e = static_cast<std::size_t>(side / 4);
    const int k = side % 4;
    for (int p = 0; p < s.parts; ++p)
      if (onFacet(s.formulation, p, k)) affected.push_back(s.domain_of[parts * e + p]);
  }
  std::sort(affected.begin(), affected.end());
  affected.erase(std::unique(affected.begin(), affected.end()), affected.end());
  // Within each, the members joined through facets that are still bonded (a member's facet whose
  // three current nodes are all the other member's and that is not open: an intact facet keeps
  // one node per vertex on both sides, nodes.hpp's splitting rule), by a small union-find.
  const auto stride = static_cast<std::size_t>(s.history_stride);
  std::vector<std::int32_t>& parent = scratch.parent;
  std::vector<std::int32_t>& root_domain = scratch.root_domain;
  bool split_any = false;
  for (std::int32_t d : affected) {
    const auto du = static_cast<std::size_t>(d);
    const std::int32_t begin = s.offsets[du], end = s.offsets[du + 1];
    const auto m = static_cast<std::size_t>(end - begin);
    parent.resize(m);
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](std::int32_t a) {
      while (parent[static_cast<std::size_t>(a)] != a) a = parent[static_cast<std::size_t>(a)];
      return a;
    };
    for (std::size_t i = 0; i < m; ++i) {
      const auto a = static_cast<std::size_t>(s.members[static_cast<std::size_t>(begin) + i]);
      for (std::size_t j = i + 1; j < m; ++j) {
        const auto b = static_cast<std::size_t>(s.members[static_cast<std::size_t>(begin) + j]);
        for (int k = 0; k < 4; ++k) {
          if (open_faces[4 * a + static_cast<std::size_t>(k)]) continue;
          int shared = 0;
          for (int q = 0; q < 4; ++q) {
            if (q == k) continue;
            const std::int32_t node = nodes[4 * a + static_cast<std::size_t>(q)];
            for (int r = 0; r < 4; ++r)
              shared += nodes[4 * b + static_cast<std::size_t>(r)] == node;
          }
          if (shared != 3) continue;
          const std::int32_t ra = find(static_cast<std::int32_t>(i));
          const std::int32_t rb = find(static_cast<std::int32_t>(j));
          if (ra != rb) parent[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);
        }
      }
    }
    // The group of the first member keeps d; each further group, in the order of its first
    // member, becomes a new domain with d's material and a copy of its history.
    root_domain.assign(m, -1);
    changed.push_back(d);
    for (std::size_t i = 0; i < m; ++i) {
      const auto root = static_cast<std::size_t>(find(static_cast<std::int32_t>(i)));
      if (root_domain[root] < 0) {
        if (root == 0) {
          root_domain[root] = d;
        } else {
          root_domain[root] = static_cast<std::int32_t>(s.volume.size());
          s.volume.push_back(0.0);
          s.material.push_back(s.material[du]);
          std::int32_t slot = -1;
          if (s.history_slot[du] >= 0) {
            slot = static_cast<std::int32_t>(s.history.size() / std::max<std::size_t>(stride, 1));
            const auto from = static_cast<std::size_t>(s.history_slot[du]) * stride;
            for (std::size_t h = 0; h < stride; ++h) s.history.push_back(s.history[from + h]);
          }
          s.history_slot.push_back(slot);
          changed.push_back(root_domain[root]);
          split_any = true;
        }
      }
      const std::int32_t target = root_domain[root];
      if (target == d) continue;
      // Which of the member's parts is in d: the one whose domain_of says so.
      const auto e = static_cast<std::size_t>(s.members[static_cast<std::size_t>(begin) + i]);
      for (std::size_t p = 0; p < parts; ++p)
        if (s.domain_of[parts * e + p] == d) s.domain_of[parts * e + p] = target;
    }
  }
  if (!split_any) return;
  // The members CSR and the volumes again from domain_of (members ascending, as built).
  const std::size_t domains = s.volume.size();
  s.offsets.assign(domains + 1, 0);
  for (std::int32_t id : s.domain_of) ++s.offsets[static_cast<std::size_t>(id) + 1];
  for (std::size_t i = 0; i < domains; ++i) s.offsets[i + 1] += s.offsets[i];
  std::vector<std::int32_t>& fill = scratch.fill;
  fill.assign(s.offsets.begin(), s.offsets.end() - 1);
  for (std::size_t p = 0; p < parts * n; ++p)
    s.members[static_cast<std::size_t>(fill[static_cast<std::size_t>(s.domain_of[p])]++)] =
        static_cast<std::int32_t>(p / parts);
  s.values.resize(static_cast<std::size_t>(TetSmoothing::kValues) * domains, 0.0);
  s.domain_bad.resize(domains, 0);
  // The changed domains' volumes, their members' shares summed in ascending order as the build
  // sums them.
  for (std::int32_t d : changed) {
    const auto du = static_cast<std::size_t>(d);
    double volume = 0.0;
    for (std::int32_t j = s.offsets[du]; j < s.offsets[du + 1]; ++j)
      volume += volume0[static_cast<std::size_t>(s.members[static_cast<std::size_t>(j)])] /
                static_cast<double>(s.parts);
    s.volume[du] = volume;
  }
}

}  // namespace fdem::solver
