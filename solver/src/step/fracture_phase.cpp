// Joints in the step (docs/theory.md, "Joints"): the kernel's pass, its energies, and the
// released joints' partners for contact detection.
#include "fdem/solver/step/fracture_phase.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "fdem/solver/contact/detection.hpp"
#include "fdem/solver/fracture/joints.hpp"
#include "fdem/solver/fracture/partner_slots.hpp"
#include "fdem/solver/kernels/element_traits.hpp"
#include "fdem/solver/kernels/extrinsic_law.hpp"

namespace fdem::solver {

namespace {
// A released joint's two elements may pair in general contact from now on; appends the two
// elements of each joint released since the last call to `released`.
void releaseJoints(SolverModel& model, std::vector<std::int32_t>& released) {
  JointState& j = model.joints;
  for (std::size_t k = 0; k < j.count(); ++k) {
    if (j.broken[k] != 2) continue;
    const std::int32_t a = j.elements[2 * k], b = j.elements[2 * k + 1];
    if (markReleasedPartners(model.released_offsets, model.released_partners, a, b)) {
      released.push_back(a);
      released.push_back(b);
    }
  }
}

}  // namespace

FracturePhase::FracturePhase(const SolverModel& model) {
  for (std::size_t j = 0; j < model.joints.count(); ++j) broken_joints_ += model.joints.broken[j];
  if (model.on_demand) {
    splitter_ = std::make_unique<CrackSplitter<TriangleTraits>>(
        model.facets, model.vertex_fans, model.elements.nodes, model.nodes.count());
    in_contact_search_.assign(model.elements.count(), 0);
    for (std::int32_t e : model.contact_active) in_contact_search_[static_cast<std::size_t>(e)] = 1;
    facetStrengthsChanged(model);
    stressed_.assign(model.elements.count(), 1);
  }
}

FracturePhase::~FracturePhase() = default;

void FracturePhase::facetStrengthsChanged(const SolverModel& model) {
  least_strength_ = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < model.facets.count(); ++k) {
    if (model.facet_material[k] < 0) continue;
    const JointMaterial& jm =
        model.joint_materials[static_cast<std::size_t>(model.facet_material[k])];
    least_strength_ = std::min(least_strength_, leastOpeningTraction(jm, model.facet_strength[k]));
  }
}

std::size_t FracturePhase::memoryBytes() const {
  std::size_t b = splitter_ ? splitter_->memoryBytes() : 0;
  for (const auto& v : block_facets_) b += v.capacity() * sizeof(std::int32_t);
  for (const auto& v : block_tractions_) b += v.capacity() * sizeof(double);
  return b +
         (activated_.capacity() + new_node_source_.capacity() + touched_.capacity() +
          moved_incidence_.capacity()) *
             sizeof(std::int32_t) +
         tractions_.capacity() * sizeof(double) + in_contact_search_.capacity() +
         stressed_.capacity();
}
FracturePhase::FracturePhase(FracturePhase&&) noexcept = default;

bool FracturePhase::activate(SolverModel& model, double dt, double stable_dt, EnergyLedger& ledger,
                             PhaseTimers* timers) {
  new_node_source_.clear();
  split_vertices_.clear();
  joined_search_.clear();
  released_pairs_.clear();
  if (!splitter_) return false;
  const double share = jointSlopeShare(dt, stable_dt);
  ScopedPhase phase(timers, "fracture_activation");
  const FacetTopology& facets = model.facets;
  block_facets_.resize(kFixedBlocks);
  block_tractions_.resize(kFixedBlocks);
  const double* x = model.nodes.x.data();
  const std::int32_t* element_nodes = model.elements.nodes.data();
  const double* stress = model.elements.stress.data();
  const std::int32_t* material = model.facet_material.data();
  const std::int32_t* joint = model.facet_joint.data();
  // An element whose stress norm is under the least strength of any facet (with a margin over
  // the facets' own prefilter below): the average of two such elements' stresses is under it
  // too (the norm is convex), so a facet between two of them is one the prefilter would leave.
  // Testing the elements first reads each stress once instead of twice per facet.
  const auto element_count = static_cast<std::ptrdiff_t>(model.elements.count());
  const double least_squared = (1.0 - 1e-6) * least_strength_ * least_strength_;
  std::uint8_t* stressed = stressed_.data();
#pragma omp parallel for schedule(static) if (model.elements.count() >= kParallelThreshold)
  for (std::ptrdiff_t e = 0; e < element_count; ++e) {
    const double* s = &stress[4 * e];
    stressed[e] = s[0] * s[0] + s[1] * s[1] + 2.0 * s[2] * s[2] >= least_squared ? 1 : 0;
  }
  forEachBlock(facets.count(), [&](std::size_t b, std::ptrdiff_t lo, std::ptrdiff_t hi) {
    std::vector<std::int32_t>& list = block_facets_[b];
    std::vector<double>& tractions = block_tractions_[b];
    list.clear();
    tractions.clear();
    for (std::ptrdiff_t q = lo; q < hi; ++q) {
      const auto k = static_cast<std::size_t>(q);
      if (material[k] < 0 || joint[k] >= 0) continue;
      const auto a = static_cast<std::size_t>(facets.element_a[k]);
      const auto c = static_cast<std::size_t>(facets.element_b[k]);
      if (!stressed[a] && !stressed[c]) continue;
      const double* sa = &stress[4 * a];
      const double* sb = &stress[4 * c];
      const double sxx = 0.5 * (sa[0] + sb[0]), syy = 0.5 * (sa[1] + sb[1]);
      const double sxy = 0.5 * (sa[2] + sb[2]);
      const JointMaterial& jm = model.joint_materials[static_cast<std::size_t>(material[k])];
      const double factor = model.facet_strength[k];
      // No traction on any plane exceeds the stress's Frobenius norm, and the criterion needs
      // one of at least min(f_t, c) (tension: t_n^2 + (t_s f_t / c)^2 >= f_t^2; compression:
      // |t_s| >= c + mu |t_n|): most facets are left there, before their nodes are read.
      const double least = leastOpeningTraction(jm, factor);
      if (sxx * sxx + syy * syy + 2.0 * sxy * sxy < (1.0 - 1e-9) * least * least) continue;
      const auto& local =
          TriangleTraits::kFacetLocalNodes[static_cast<std::size_t>(facets.local_a[k])];
      const double* p0 = &x[2 * static_cast<std::size_t>(element_nodes[3 * a + local[0]])];
      const double* p1 = &x[2 * static_cast<std::size_t>(element_nodes[3 * a + local[1]])];
      const double tx = p1[0] - p0[0], ty = p1[1] - p0[1];
      const double length = std::sqrt(tx * tx + ty * ty);
      if (!(length > 0.0)) continue;
      // e along the facet in A's order, n away from A (the joint frame's: fracture/joints.cpp).
      const double ex = tx / length, ey = ty / length, nx = ey, ny = -ex;
      const double tnx = sxx * nx + sxy * ny, tny = sxy * nx + syy * ny;
      const double normal = tnx * nx + tny * ny, shear = tnx * ex + tny * ey;
      const FacetStrength strength{jm.strength.tensile * factor, jm.strength.cohesion * factor,
                                   jm.strength.friction};
      if (activationLoad(normal, shear, strength) < 1.0) continue;
      list.push_back(static_cast<std::int32_t>(k));
      tractions.push_back(normal);
      tractions.push_back(shear);
    }
  });
  activated_.clear();
  tractions_.clear();
  for (std::size_t b = 0; b < block_facets_.size(); ++b) {
    const auto& list = block_facets_[b];
    const auto& tractions = block_tractions_[b];
    activated_.insert(activated_.end(), list.begin(), list.end());
    tractions_.insert(tractions_.end(), tractions.begin(), tractions.end());
  }
  if (activated_.empty()) return false;
  openFacets(model, share, dt, ledger);
  return !new_node_source_.empty();
}

void FracturePhase::openFacets(SolverModel& model, double share, double dt, EnergyLedger& ledger) {
  NodeState& nodes = model.nodes;
  ElementState& el = model.elements;
  const std::size_t old_count = nodes.count();
  std::size_t node_count = old_count;
  touched_.clear();
  splitter_->cut(activated_, el.nodes, model.mesh_node, node_count, new_node_source_, touched_);
  if (node_count > old_count) {
    // The copies start where their sources are, moving as they move: mass, momentum and kinetic
    // energy are those of the source, shared by the re-lumped masses.
    appendNodeCopies(nodes, new_node_source_);
    resizeGrowing(model.mesh_node, node_count);
    for (std::size_t q = 0; q < new_node_source_.size(); ++q) {
      const std::size_t to = old_count + q;
      model.mesh_node[to] = model.mesh_node[static_cast<std::size_t>(new_node_source_[q])];
      split_vertices_.push_back(model.mesh_node[to]);
    }
    updateNodeIncidence(model.incidence, el.nodes, touched_, new_node_source_, moved_incidence_);
    lumpedNodeMass<TriangleTraits>(model.incidence.offsets, model.incidence.entries,
                                   model.element_mass, touched_, nodes.mass);
  }
  JointState& joints = model.joints;
  const FacetTopology& facets = model.facets;
  bool grew = false;
  for (std::size_t q = 0; q < activated_.size(); ++q) {
    const auto k = static_cast<std::size_t>(activated_[q]);
    const std::size_t j = joints.count();
    joints.append();
    joints.facet[j] = static_cast<std::int32_t>(k);
    joints.elements[2 * j] = facets.element_a[k];
    joints.elements[2 * j + 1] = facets.element_b[k];
    joints.material[j] = model.facet_material[k];
    joints.strength[j] = model.facet_strength[k];
    const auto a = static_cast<std::size_t>(facets.element_a[k]);
    const auto& local =
        TriangleTraits::kFacetLocalNodes[static_cast<std::size_t>(facets.local_a[k])];
    const auto n0 = static_cast<std::size_t>(el.nodes[3 * a + local[0]]);
    const auto n1 = static_cast<std::size_t>(el.nodes[3 * a + local[1]]);
    joints.length0[j] = std::hypot(nodes.x0[2 * n1] - nodes.x0[2 * n0],
                                   nodes.x0[2 * n1 + 1] - nodes.x0[2 * n0 + 1]);
    const JointMaterial& jm = model.joint_materials[static_cast<std::size_t>(joints.material[j])];
    // The slope about the activation state: the stiffest whose mode (the joint's spring between
    // the lightest nodes it can have, one element's share) stays under the step with the
    // elements' own (docs/theory.md, "On-demand fracture").
    const double lightest =
        std::min(model.element_mass[a],
                 model.element_mass[static_cast<std::size_t>(facets.element_b[k])]) /
        TriangleTraits::kNodes;
    const double stiffness = share * lightest * 4.0 / (dt * dt) / (joints.length0[j] * model.depth);
    ActivatedJoint& record = joints.activation[j];
    record = activateJoint(tractions_[2 * q], tractions_[2 * q + 1], stiffness, jm.extrinsic);
    model.facet_joint[k] = static_cast<std::int32_t>(j);
    // The activation state's energy, over the facet's current length as the kernel weighs it.
    const double length =
        std::hypot(nodes.x[2 * n1] - nodes.x[2 * n0], nodes.x[2 * n1 + 1] - nodes.x[2 * n0 + 1]);
    const double area = length * model.depth;
    record.start_energy = 0.5 * record.strength * record.strength / record.stiffness * area;
    joints.input[j] = extrinsicStoredEnergy(0.0, 0.0, 0.0, record, jm.extrinsic.softening) * area;
    ledger.activation += joints.input[j];
    // Its two sides are joined through it until it is released (contact_phase never pairs them).
    markJoinedPartners(model.released_offsets, model.released_partners, facets.element_a[k],
                       facets.element_b[k]);
    // Its two faces are crack faces from now on: they join the search, and contact_phase pairs them
    // with what is near them in this step (docs/theory.md, "Contact").
    for (const std::int32_t side : {facets.element_a[k], facets.element_b[k]}) {
      const auto e = static_cast<std::size_t>(side);
      if (in_contact_search_[e] || model.contact_group[e] < 0) continue;
      in_contact_search_[e] = 1;
      model.contact_active.push_back(side);
      joined_search_.push_back(side);
      grew = true;
    }
  }
  // In element order, as the model lists them: the detector's couples come out in that order.
  if (grew) std::sort(model.contact_active.begin(), model.contact_active.end());
  // Every joint's nodes from its elements' current ones: a later cut may have given a side of an
  // older joint a copy. Nodes 0, 1 are A's along the facet, 3 and 2 B's at the same vertices.
  for (std::size_t j = 0; j < joints.count(); ++j) {
    const auto k = static_cast<std::size_t>(joints.facet[j]);
    const auto a = static_cast<std::size_t>(facets.element_a[k]);
    const auto b = static_cast<std::size_t>(facets.element_b[k]);
    const auto& local =
        TriangleTraits::kFacetLocalNodes[static_cast<std::size_t>(facets.local_a[k])];
    std::int32_t* jn = &joints.nodes[4 * j];
    jn[0] = el.nodes[3 * a + local[0]];
    jn[1] = el.nodes[3 * a + local[1]];
    for (int i = 0; i < TriangleTraits::kNodes; ++i) {
      const std::int32_t node = el.nodes[3 * b + static_cast<std::size_t>(i)];
      const std::int32_t vertex = model.mesh_node[static_cast<std::size_t>(node)];
      if (vertex == model.mesh_node[static_cast<std::size_t>(jn[0])]) jn[3] = node;
      if (vertex == model.mesh_node[static_cast<std::size_t>(jn[1])]) jn[2] = node;
    }
  }
  model.joint_incidence = buildNodeIncidence(node_count, joints.nodes, 4);
}

bool FracturePhase::computeJoints(SolverModel& model, double time, double dt,
                                  std::span<const double> x_prev, EnergyLedger& ledger,
                                  PhaseTimers* timers) {
  if (model.joints.count() == 0) return false;
  const JointForceParams jp{model.joint_materials, model.depth, time, model.friction, x_prev, dt};
  const JointForceReport joints = computeJointForces(jp, model.nodes.x, model.joints, timers);
  ledger.joint_work -= joints.work;
  ledger.joint_stored = joints.stored;
  ledger.fracture = joints.dissipated;
  ledger.joint_friction = joints.friction;
  ledger.activation -= joints.released_start_energy;
  broken_joints_ += joints.newly_broken;
  if (joints.newly_released == 0) return false;
  releaseJoints(model, released_pairs_);
  return true;
}

}  // namespace fdem::solver
