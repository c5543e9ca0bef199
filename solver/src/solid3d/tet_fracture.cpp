// On-demand fracture of the tetrahedra: activation on the facets, the cut and its new nodes,
// the joints' forces and the partner slots contact reads (docs/theory.md "3D fracture").
#include "fdem/solver/solid3d/tet_fracture.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "fdem/solver/fracture/fragments.hpp"
#include "fdem/solver/fracture/partner_slots.hpp"
#include "fdem/solver/kernels/element_traits.hpp"
#include "fdem/solver/kernels/extrinsic_law.hpp"

namespace fdem::solver {

namespace {

using Traits = TetrahedronTraits;

std::size_t toIndex(std::int32_t i) {
  return static_cast<std::size_t>(i);
}

// Squared Frobenius norm of a symmetric stress xx, yy, zz, xy, yz, zx: no traction on any plane
// exceeds its root.
double stressNormSquared(const double* s) {
  return s[0] * s[0] + s[1] * s[1] + s[2] * s[2] + 2.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]);
}

// The frame of a facet from side A's three nodes in A's facet order: n out of A (right-hand
// rule), e1 along node 0 -> 1, e2 = n x e1 (the joint kernel's frame, facet_joints3d.hpp); false
// for a degenerate facet.
struct FacetFrame {
  double n[3], e1[3], e2[3];
  double area;
};
bool facetFrame(const double* p0, const double* p1, const double* p2, FacetFrame& f) {
  const double a[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
  const double b[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
  const double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                       a[0] * b[1] - a[1] * b[0]};
  const double twice_area = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  const double la = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  if (!(twice_area > 0.0) || !(la > 0.0)) return false;
  for (int d = 0; d < 3; ++d) {
    f.n[d] = c[d] / twice_area;
    f.e1[d] = a[d] / la;
  }
  f.e2[0] = f.n[1] * f.e1[2] - f.n[2] * f.e1[1];
  f.e2[1] = f.n[2] * f.e1[0] - f.n[0] * f.e1[2];
  f.e2[2] = f.n[0] * f.e1[1] - f.n[1] * f.e1[0];
  f.area = 0.5 * twice_area;
  return true;
}

double facetArea(const double* x, const std::int32_t* tet, int local_facet) {
  const auto& local = Traits::kFacetLocalNodes[static_cast<std::size_t>(local_facet)];
  FacetFrame f;
  return facetFrame(&x[3 * toIndex(tet[local[0]])], &x[3 * toIndex(tet[local[1]])],
                    &x[3 * toIndex(tet[local[2]])], f)
             ? f.area
             : 0.0;
}

}  // namespace

TetFracture::TetFracture(const TetModel& model, TetFractureSettings settings)
    : settings_(std::move(settings)) {
  const TetState& tets = model.tets;
  const std::size_t ne = tets.count();
  const std::size_t nn = model.nodes.count();
  const FacetTopology& facets = settings_.facets;
  const std::size_t nf = facets.count();
  if (facets.of_element.size() != Traits::kFacets * ne)
    throw std::invalid_argument(
        fmt::format("TetFracture: the facets are of {} tetrahedra, the model has {}",
                    facets.of_element.size() / Traits::kFacets, ne));
  if (settings_.facet_material.size() != nf || settings_.facet_strength.size() != nf)
    throw std::invalid_argument(
        fmt::format("TetFracture: {} facet materials and {} strengths for {} facets",
                    settings_.facet_material.size(), settings_.facet_strength.size(), nf));
  for (std::size_t k = 0; k < nf; ++k) {
    const std::int32_t m = settings_.facet_material[k];
    if (m < -1 || (m >= 0 && toIndex(m) >= settings_.materials.size()))
      throw std::invalid_argument(fmt::format("TetFracture: facet {} names joint material {} of {}",
                                              k, m, settings_.materials.size()));
    if (!(settings_.facet_strength[k] > 0.0))
      throw std::invalid_argument(fmt::format("TetFracture: facet {} has strength factor {}", k,
                                              settings_.facet_strength[k]));
  }
  for (const JointMaterial& jm : settings_.materials)
    if (!jm.on_demand)
      throw std::invalid_argument("TetFracture: joint material '" + jm.name +
                                  "' is not an on-demand one");

  vertex_fans_ = buildNodeIncidence(nn, tets.nodes, Traits::kNodes);
  splitter_ = std::make_unique<CrackSplitter<Traits>>(facets, vertex_fans_, tets.nodes, nn);
  mesh_node_.resize(nn);
  std::iota(mesh_node_.begin(), mesh_node_.end(), 0);
  element_mass_.resize(ne);
  for (std::size_t e = 0; e < ne; ++e)
    element_mass_[e] = tets.densityOf(e, model.laws) * tets.volume0[e];
  facet_joint_.assign(nf, -1);
  open_faces_.assign(Traits::kFacets * ne, 0);
  self_contact_.assign(ne, 0);
  partner_offsets_.assign(ne + 1, 0);
  least_squared_.assign(ne, std::numeric_limits<double>::infinity());
  for (std::size_t k = 0; k < nf; ++k) {
    const std::int32_t m = settings_.facet_material[k];
    if (m < 0) continue;
    const double least =
        leastOpeningTraction(settings_.materials[toIndex(m)], settings_.facet_strength[k]);
    for (const std::int32_t side : {facets.element_a[k], facets.element_b[k]}) {
      double& own = least_squared_[toIndex(side)];
      own = std::min(own, (1.0 - 1e-6) * least * least);
      self_contact_[toIndex(side)] = 1;
      ++partner_offsets_[toIndex(side) + 1];
    }
  }
  for (std::size_t e = 0; e < ne; ++e) partner_offsets_[e + 1] += partner_offsets_[e];
  partners_.assign(toIndex(partner_offsets_[ne]), kFreePartnerSlot);
  joint_incidence_ = buildNodeIncidence(nn, joints_.nodes, TetJointState::kNodes);
  stressed_.assign(ne, 1);
}

TetFracture::TetFracture(TetFracture&&) noexcept = default;
TetFracture& TetFracture::operator=(TetFracture&&) noexcept = default;
TetFracture::~TetFracture() = default;

bool TetFracture::activate(TetModel& model, double dt, double stable_dt, EnergyLedger& ledger,
                           PhaseTimers* timers) {
  new_node_source_.clear();
  cracked_tets_.clear();
  if (!splitter_) return false;
  const double share = jointSlopeShare(dt, stable_dt);
  ScopedPhase phase(timers, "fracture_activation");
  const FacetTopology& facets = settings_.facets;
  block_facets_.resize(kFixedBlocks);
  block_tractions_.resize(kFixedBlocks);
  const double* x = model.nodes.x.data();
  const std::int32_t* tet_nodes = model.tets.nodes.data();
  const double* stress = model.tets.stress.data();
  const std::int32_t* material = settings_.facet_material.data();
  const std::int32_t* joint = facet_joint_.data();
  // An element whose stress norm is under the least strength of its own facets cannot open one
  // with a neighbour that is under its own too (the norm is convex, and each side's least is at
  // most the facet's): each stress is read once, not per facet, and the few facets of a weak
  // interface do not make the whole ply's facets read theirs.
  const auto element_count = static_cast<std::ptrdiff_t>(model.tets.count());
  const double* least_squared = least_squared_.data();
  std::uint8_t* stressed = stressed_.data();
#pragma omp parallel for schedule(static) if (model.tets.count() >= kParallelThreshold)
  for (std::ptrdiff_t e = 0; e < element_count; ++e)
    stressed[e] = stressNormSquared(&stress[6 * e]) >= least_squared[e] ? 1 : 0;
  forEachBlock(facets.count(), [&](std::size_t b, std::ptrdiff_t lo, std::ptrdiff_t hi) {
    std::vector<std::int32_t>& list = block_facets_[b];
    std::vector<double>& tractions = block_tractions_[b];
    list.clear();
    tractions.clear();
    for (std::ptrdiff_t q = lo; q < hi; ++q) {
      const auto k = static_cast<std::size_t>(q);
      if (material[k] < 0 || joint[k] >= 0) continue;
      const auto a = toIndex(facets.element_a[k]);
      const auto c = toIndex(facets.element_b[k]);
      if (!stressed[a] && !stressed[c]) continue;
      double s[6];
      for (int i = 0; i < 6; ++i) s[i] = 0.5 * (stress[6 * a + i] + stress[6 * c + i]);
      const JointMaterial& jm = settings_.materials[toIndex(material[k])];
      const double factor = settings_.facet_strength[k];
      const double least = leastOpeningTraction(jm, factor);
      if (stressNormSquared(s) < (1.0 - 1e-9) * least * least) continue;
      const auto& local = Traits::kFacetLocalNodes[facets.local_a[k]];
      FacetFrame f;
      if (!facetFrame(&x[3 * toIndex(tet_nodes[4 * a + local[0]])],
                      &x[3 * toIndex(tet_nodes[4 * a + local[1]])],
                      &x[3 * toIndex(tet_nodes[4 * a + local[2]])], f))
        continue;
      // t = sigma n (xx, yy, zz, xy, yz, zx), in the facet's frame.
      const double t[3] = {s[0] * f.n[0] + s[3] * f.n[1] + s[5] * f.n[2],
                           s[3] * f.n[0] + s[1] * f.n[1] + s[4] * f.n[2],
                           s[5] * f.n[0] + s[4] * f.n[1] + s[2] * f.n[2]};
      const double normal = t[0] * f.n[0] + t[1] * f.n[1] + t[2] * f.n[2];
      const double shear_1 = t[0] * f.e1[0] + t[1] * f.e1[1] + t[2] * f.e1[2];
      const double shear_2 = t[0] * f.e2[0] + t[1] * f.e2[1] + t[2] * f.e2[2];
      const FacetStrength strength{jm.strength.tensile * factor, jm.strength.cohesion * factor,
                                   jm.strength.friction};
      if (activationLoad(normal, std::hypot(shear_1, shear_2), strength) < 1.0) continue;
      list.push_back(static_cast<std::int32_t>(k));
      tractions.insert(tractions.end(), {normal, shear_1, shear_2});
    }
  });
  activated_.clear();
  tractions_.clear();
  for (std::size_t b = 0; b < block_facets_.size(); ++b) {
    activated_.insert(activated_.end(), block_facets_[b].begin(), block_facets_[b].end());
    tractions_.insert(tractions_.end(), block_tractions_[b].begin(), block_tractions_[b].end());
  }
  if (activated_.empty()) return false;
  openFacets(model, share, dt, ledger, timers);
  return !new_node_source_.empty();
}

void TetFracture::openFacets(TetModel& model, double share, double dt, EnergyLedger& ledger,
                             PhaseTimers* timers) {
  NodeState& nodes = model.nodes;
  TetState& tets = model.tets;
  const std::size_t old_count = nodes.count();
  std::size_t node_count = old_count;
  touched_.clear();
  splitter_->cut(activated_, tets.nodes, mesh_node_, node_count, new_node_source_, touched_);
  if (node_count > old_count) {
    appendNodeCopies(nodes, new_node_source_);
    resizeGrowing(mesh_node_, node_count);
    for (std::size_t q = 0; q < new_node_source_.size(); ++q)
      mesh_node_[old_count + q] = mesh_node_[toIndex(new_node_source_[q])];
    updateNodeIncidence(model.incidence, tets.nodes, touched_, new_node_source_, moved_incidence_);
    lumpedNodeMass<Traits>(model.incidence.offsets, model.incidence.entries, element_mass_,
                           touched_, nodes.mass);
  }
  const FacetTopology& facets = settings_.facets;
  for (std::size_t q = 0; q < activated_.size(); ++q) {
    const auto k = toIndex(activated_[q]);
    const std::size_t j = joints_.count();
    joints_.append();
    const std::int32_t a = facets.element_a[k], b = facets.element_b[k];
    joints_.facet[j] = static_cast<std::int32_t>(k);
    joints_.elements[2 * j] = a;
    joints_.elements[2 * j + 1] = b;
    joints_.material[j] = settings_.facet_material[k];
    joints_.strength[j] = settings_.facet_strength[k];
    const std::int32_t* tet_a = &tets.nodes[4 * toIndex(a)];
    joints_.area0[j] = facetArea(nodes.x0.data(), tet_a, facets.local_a[k]);
    const JointMaterial& jm = settings_.materials[toIndex(joints_.material[j])];
    // The slope about the activation state: the stiffest whose mode (the joint's spring between
    // the lightest nodes it can have, one element's share) stays under the step with the
    // elements' own (as 2D, docs/theory.md "On-demand fracture").
    const double lightest =
        std::min(element_mass_[toIndex(a)], element_mass_[toIndex(b)]) / Traits::kNodes;
    const double stiffness = share * lightest * 4.0 / (dt * dt) / joints_.area0[j];
    ActivatedJoint& record = joints_.activation[j];
    record = activateJoint3(tractions_[3 * q], tractions_[3 * q + 1], tractions_[3 * q + 2],
                            stiffness, jm.extrinsic);
    facet_joint_[k] = static_cast<std::int32_t>(j);
    // The activation state's energy over the facet's current area, as the kernel weighs it.
    const double area = facetArea(nodes.x.data(), tet_a, facets.local_a[k]);
    record.start_energy = 0.5 * record.strength * record.strength / record.stiffness * area;
    joints_.input[j] =
        extrinsicStoredEnergy3(0.0, 0.0, 0.0, 0.0, record, jm.extrinsic.softening) * area;
    ledger.activation += joints_.input[j];
    // Its two sides are joined through it until it is released (contact never pairs them), and
    // its faces no longer bond the smoothing domains.
    markJoinedPartners(partner_offsets_, partners_, a, b);
    open_faces_[Traits::kFacets * toIndex(a) + facets.local_a[k]] = 1;
    open_faces_[Traits::kFacets * toIndex(b) + facets.local_b[k]] = 1;
    cracked_tets_.push_back(a);
    cracked_tets_.push_back(b);
  }
  std::sort(cracked_tets_.begin(), cracked_tets_.end());
  cracked_tets_.erase(std::unique(cracked_tets_.begin(), cracked_tets_.end()), cracked_tets_.end());
  // Every joint's nodes from its elements' current ones: a later cut may have given a side of an
  // older joint a copy. Nodes 0..2 are A's on the facet, 3 + i B's at the same vertex as i.
  for (std::size_t j = 0; j < joints_.count(); ++j) {
    const auto k = toIndex(joints_.facet[j]);
    const std::int32_t* tet_a = &tets.nodes[4 * toIndex(facets.element_a[k])];
    const std::int32_t* tet_b = &tets.nodes[4 * toIndex(facets.element_b[k])];
    const auto& local = Traits::kFacetLocalNodes[facets.local_a[k]];
    std::int32_t* jn = &joints_.nodes[TetJointState::kNodes * j];
    for (int i = 0; i < 3; ++i) {
      jn[i] = tet_a[local[static_cast<std::size_t>(i)]];
      const std::int32_t vertex = mesh_node_[toIndex(jn[i])];
      for (int c = 0; c < Traits::kNodes; ++c)
        if (mesh_node_[toIndex(tet_b[c])] == vertex) jn[3 + i] = tet_b[c];
    }
  }
  joint_incidence_ = buildNodeIncidence(node_count, joints_.nodes, TetJointState::kNodes);
  // The smoothing domains stop at the open facets: those the new cuts pass through are split in
  // place. The stored energy at the same positions changes with them (a split domain's parts no
  // longer share one F): booked as put in with the activation, and as work on the material, so
  // that the dissipation it reports stays the damping's and the relaxation's (docs/theory.md "3D
  // fracture").
  if (tets.formulation() != TetFormulation::Linear) {
    ScopedPhase phase(timers, "fracture_smoothing");
    TetSmoothing& sm = tets.smoothing;
    const auto parts = static_cast<std::size_t>(sm.parts);
    opened_sides_.clear();
    split_domains_.clear();
    for (std::int32_t k : activated_) {
      const auto f = toIndex(k);
      for (const std::int32_t side : {4 * facets.element_a[f] + facets.local_a[f],
                                      4 * facets.element_b[f] + facets.local_b[f]}) {
        opened_sides_.push_back(side);
        for (std::size_t p = 0; p < parts; ++p)
          split_domains_.push_back(sm.domain_of[parts * toIndex(side / 4) + p]);
      }
    }
    std::sort(split_domains_.begin(), split_domains_.end());
    split_domains_.erase(std::unique(split_domains_.begin(), split_domains_.end()),
                         split_domains_.end());
    // Every domain of the opened sides' tetrahedra before, and the same with the new ones after:
    // the others do not change.
    const double before = tetDomainsEnergy(tets, model.laws, nodes.x, split_domains_);
    const auto domains_before = static_cast<std::int32_t>(sm.count());
    splitTetSmoothing(sm, tets.nodes, tets.volume0, open_faces_, opened_sides_, changed_domains_,
                      split_scratch_);
    for (auto d = domains_before; d < static_cast<std::int32_t>(sm.count()); ++d)
      split_domains_.push_back(d);
    const double after = tetDomainsEnergy(tets, model.laws, nodes.x, split_domains_);
    ledger.internal_work += after - before;
    ledger.activation += after - before;
  }
}

bool TetFracture::computeForces(const TetModel& model, double time, std::span<const double> x_prev,
                                std::span<double> node_force, EnergyLedger& ledger,
                                PhaseTimers* timers) {
  if (joints_.count() == 0) return false;
  const TetJointForceParams params{settings_.materials, time, settings_.friction, x_prev};
  const JointForceReport report = computeTetJointForces(params, model.nodes.x, joints_, timers);
  ledger.joint_work -= report.work;
  ledger.joint_stored = report.stored;
  ledger.fracture = report.dissipated;
  ledger.joint_friction = report.friction;
  ledger.activation -= report.released_start_energy;
  broken_joints_ += report.newly_broken;
  addTetJointForces(joint_incidence_, joints_.nodal_force, node_force, timers);
  if (report.newly_released == 0) return false;
  bool newly = false;
  for (std::size_t j = 0; j < joints_.count(); ++j)
    if (joints_.broken[j] == 2)
      newly = markReleasedPartners(partner_offsets_, partners_, joints_.elements[2 * j],
                                   joints_.elements[2 * j + 1]) ||
              newly;
  return newly;
}

void TetFracture::elementDamage(std::size_t tet_count, std::vector<double>& out) const {
  out.assign(tet_count, 0.0);
  for (std::size_t j = 0; j < joints_.count(); ++j) {
    const double d = tetJointDamage(joints_, j);
    for (int side = 0; side < 2; ++side) {
      double& e = out[toIndex(joints_.elements[2 * j + static_cast<std::size_t>(side)])];
      e = std::max(e, d);
    }
  }
}

std::size_t TetFracture::fragments(const TetModel& model,
                                   std::vector<std::int32_t>& fragment) const {
  return labelFragments(model.nodes.count(), model.tets.nodes, Traits::kNodes, joints_.elements,
                        joints_.broken, fragment);
}

std::size_t TetFracture::memoryBytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t b = splitter_ ? splitter_->memoryBytes() : 0;
  for (const auto& v : block_facets_) b += bytes(v);
  for (const auto& v : block_tractions_) b += bytes(v);
  const FacetTopology& f = settings_.facets;
  b += bytes(f.element_a) + bytes(f.element_b) + bytes(f.local_a) + bytes(f.local_b) +
       bytes(f.of_element) + bytes(settings_.facet_material) + bytes(settings_.facet_strength);
  b += bytes(vertex_fans_.offsets) + bytes(vertex_fans_.entries) + bytes(mesh_node_) +
       bytes(element_mass_) + bytes(facet_joint_) + bytes(open_faces_) +
       bytes(joint_incidence_.offsets) + bytes(joint_incidence_.entries) + bytes(self_contact_) +
       bytes(partner_offsets_) + bytes(partners_) + bytes(activated_) + bytes(tractions_) +
       bytes(new_node_source_) + bytes(touched_) + bytes(moved_incidence_) + bytes(cracked_tets_) +
       bytes(stressed_) + bytes(least_squared_);
  const TetJointState& j = joints_;
  b += bytes(j.nodes) + bytes(j.elements) + bytes(j.facet) + bytes(j.material) + bytes(j.area0) +
       bytes(j.strength) + bytes(j.activation) + bytes(j.damage) + bytes(j.last_separation) +
       bytes(j.stick) + bytes(j.stored) + bytes(j.dissipated) + bytes(j.friction) +
       bytes(j.work_in) + bytes(j.input) + bytes(j.nodal_force) + bytes(j.broken) + bytes(j.mode) +
       bytes(j.break_time);
  return b;
}

}  // namespace fdem::solver
