// The rigid body's motion: leapfrog on its centre's velocity and its angular momentum, the turn
// of each step a Cayley rotation at the midpoint angular velocity (docs/theory.md "Rigid impactor
// in 3D").
#include "fdem/solver/solid3d/tet_rigid_body.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fdem::solver {

namespace {

using Vec3 = std::array<double, 3>;

Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

Vec3 nodeVector(const std::vector<double>& field, std::int32_t node) {
  const auto i = 3 * static_cast<std::size_t>(node);
  return {field[i], field[i + 1], field[i + 2]};
}

bool finite(const Vec3& a) {
  return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]);
}

// The inverse of a symmetric positive definite 3 x 3 matrix by its cofactors.
std::array<double, 9> inverse3(const std::array<double, 9>& a) {
  std::array<double, 9> c{};
  c[0] = a[4] * a[8] - a[5] * a[7];
  c[1] = a[2] * a[7] - a[1] * a[8];
  c[2] = a[1] * a[5] - a[2] * a[4];
  c[3] = a[5] * a[6] - a[3] * a[8];
  c[4] = a[0] * a[8] - a[2] * a[6];
  c[5] = a[2] * a[3] - a[0] * a[5];
  c[6] = a[3] * a[7] - a[4] * a[6];
  c[7] = a[1] * a[6] - a[0] * a[7];
  c[8] = a[0] * a[4] - a[1] * a[3];
  const double det = a[0] * c[0] + a[1] * c[3] + a[2] * c[6];
  for (double& v : c) v /= det;
  return c;
}

}  // namespace

TetRigidBody::TetRigidBody(NodeState& nodes, std::span<const std::int32_t> body_nodes)
    : nodes_(body_nodes.begin(), body_nodes.end()) {
  if (nodes_.empty()) return;
  for (std::int32_t k : nodes_)
    if (k < 0 || static_cast<std::size_t>(k) >= nodes.count())
      throw std::invalid_argument(
          fmt::format("TetRigidBody: node {} is not in the model ({} nodes)", k, nodes.count()));
  for (std::int32_t k : nodes_) mass_ += nodes.mass[static_cast<std::size_t>(k)];
  if (!(mass_ > 0.0) || !std::isfinite(mass_))
    throw std::invalid_argument("TetRigidBody: the rigid body has no mass");
  v_before_.assign(3 * nodes_.size(), 0.0);

  Vec3 centre;
  std::array<double, 9> inertia;
  centreAndInertia(nodes, centre, inertia);
  double size = 0.0;
  for (std::int32_t k : nodes_) {
    const Vec3 x = nodeVector(nodes.x, k);
    for (std::size_t d = 0; d < 3; ++d) size = std::max(size, std::abs(x[d] - centre[d]));
  }
  // A held dof (node i, component k) forbids the translation along k and each rotation about an
  // axis j whose motion (e_j x r_i) has a k component at that node.
  std::array<bool, 3> turns{true, true, true};
  for (std::int32_t k : nodes_) {
    const Vec3 x = nodeVector(nodes.x, k);
    const Vec3 r{x[0] - centre[0], x[1] - centre[1], x[2] - centre[2]};
    for (std::size_t d = 0; d < 3; ++d) {
      const std::size_t i = 3 * static_cast<std::size_t>(k) + d;
      if (!nodes.fixed[i]) continue;
      if (nodes.fixed_velocity[i] != 0.0)
        throw std::invalid_argument(fmt::format(
            "TetRigidBody: node {} of the rigid body is driven at {} m/s along axis {}: its held "
            "dofs must be held still (symmetry planes)",
            k, nodes.fixed_velocity[i], d));
      translates_[d] = false;
      for (std::size_t j = 0; j < 3; ++j) {
        Vec3 axis{};
        axis[j] = 1.0;
        if (std::abs(cross(axis, r)[d]) > 1e-9 * size) turns[j] = false;
      }
    }
  }
  const int allowed = static_cast<int>(turns[0]) + turns[1] + turns[2];
  if (allowed == 2)
    throw std::invalid_argument(
        "TetRigidBody: the held dofs of the rigid body leave it two of the three rotations, which "
        "do not make a motion of their own: hold it on planes (none, one or two)");
  rotates_ = allowed > 0;
  if (allowed == 1) rotation_axis_ = turns[0] ? 0 : turns[1] ? 1 : 2;

  // The start: the nodes' momentum and angular momentum, kept as the body's, and the rigid
  // motion they give written back to the nodes.
  Vec3 momentum{}, angular{};
  for (std::int32_t k : nodes_) {
    const double m = nodes.mass[static_cast<std::size_t>(k)];
    const Vec3 x = nodeVector(nodes.x, k), v = nodeVector(nodes.v, k);
    const Vec3 r{x[0] - centre[0], x[1] - centre[1], x[2] - centre[2]};
    const Vec3 l = cross(r, v);
    for (std::size_t d = 0; d < 3; ++d) {
      momentum[d] += m * v[d];
      angular[d] += m * l[d];
    }
  }
  for (std::size_t d = 0; d < 3; ++d) {
    velocity_[d] = translates_[d] ? momentum[d] / mass_ : 0.0;
    angular_momentum_[d] = rotates_ && (rotation_axis_ < 0 || rotation_axis_ == static_cast<int>(d))
                               ? angular[d]
                               : 0.0;
  }
  const Vec3 spin = spinOf(inertia, angular_momentum_);
  for (std::int32_t k : nodes_) {
    const Vec3 x = nodeVector(nodes.x, k);
    const Vec3 turn = cross(spin, {x[0] - centre[0], x[1] - centre[1], x[2] - centre[2]});
    for (std::size_t d = 0; d < 3; ++d) {
      const std::size_t i = 3 * static_cast<std::size_t>(k) + d;
      nodes.v[i] = nodes.fixed[i] ? 0.0 : velocity_[d] + turn[d];
    }
  }
  kinetic_ = 0.5 * mass_ * dot(velocity_, velocity_) + 0.5 * dot(angular_momentum_, spin);
  velocity_before_ = velocity_;
  angular_momentum_before_ = angular_momentum_;
}

void TetRigidBody::centreAndInertia(const NodeState& nodes, Vec3& centre,
                                    std::array<double, 9>& inertia) const {
  centre = {};
  for (std::int32_t k : nodes_) {
    const double m = nodes.mass[static_cast<std::size_t>(k)];
    const Vec3 x = nodeVector(nodes.x, k);
    for (std::size_t d = 0; d < 3; ++d) centre[d] += m * x[d];
  }
  for (double& c : centre) c /= mass_;
  inertia = {};
  for (std::int32_t k : nodes_) {
    const double m = nodes.mass[static_cast<std::size_t>(k)];
    const Vec3 x = nodeVector(nodes.x, k);
    const Vec3 r{x[0] - centre[0], x[1] - centre[1], x[2] - centre[2]};
    const double r2 = dot(r, r);
    for (std::size_t a = 0; a < 3; ++a)
      for (std::size_t b = 0; b < 3; ++b)
        inertia[3 * a + b] += m * ((a == b ? r2 : 0.0) - r[a] * r[b]);
  }
}

Vec3 TetRigidBody::spinOf(const std::array<double, 9>& inertia, const Vec3& L) const {
  if (!rotates_) return {};
  if (rotation_axis_ >= 0) {
    const auto a = static_cast<std::size_t>(rotation_axis_);
    Vec3 spin{};
    if (inertia[4 * a] > 0.0) spin[a] = L[a] / inertia[4 * a];
    return spin;
  }
  const std::array<double, 9> inv = inverse3(inertia);
  return {inv[0] * L[0] + inv[1] * L[1] + inv[2] * L[2],
          inv[3] * L[0] + inv[4] * L[1] + inv[5] * L[2],
          inv[6] * L[0] + inv[7] * L[1] + inv[8] * L[2]};
}

bool TetRigidBody::advance(NodeState& nodes, double dt) {
  Vec3 centre;
  std::array<double, 9> inertia;
  centreAndInertia(nodes, centre, inertia);
  Vec3 force{}, moment{};
  for (std::int32_t k : nodes_) {
    const Vec3 x = nodeVector(nodes.x, k), f = nodeVector(nodes.f, k);
    const Vec3 m = cross({x[0] - centre[0], x[1] - centre[1], x[2] - centre[2]}, f);
    for (std::size_t d = 0; d < 3; ++d) {
      force[d] += f[d];
      moment[d] += m[d];
    }
  }
  // Kept before anything changes, so that an undo after a refused step changes nothing.
  velocity_before_ = velocity_;
  angular_momentum_before_ = angular_momentum_;
  for (std::size_t a = 0; a < nodes_.size(); ++a)
    for (std::size_t d = 0; d < 3; ++d)
      v_before_[3 * a + d] = nodes.v[3 * static_cast<std::size_t>(nodes_[a]) + d];
  if (!finite(force) || !finite(moment)) return false;
  // Leapfrog: V and L at t_{n+1/2} from the force and the moment at x_n, along what the held
  // dofs allow (their reactions act along the held directions only).
  for (std::size_t d = 0; d < 3; ++d) {
    if (translates_[d]) velocity_[d] += dt * force[d] / mass_;
    if (rotates_ && (rotation_axis_ < 0 || rotation_axis_ == static_cast<int>(d)))
      angular_momentum_[d] += dt * moment[d];
  }
  // The kinetic energy at t_n, from the means of the half steps' (as the nodes'): its rotation's
  // with I at x_n.
  Vec3 v_mean, l_mean;
  for (std::size_t d = 0; d < 3; ++d) {
    v_mean[d] = 0.5 * (velocity_before_[d] + velocity_[d]);
    l_mean[d] = 0.5 * (angular_momentum_before_[d] + angular_momentum_[d]);
  }
  kinetic_ = 0.5 * mass_ * dot(v_mean, v_mean) + 0.5 * dot(l_mean, spinOf(inertia, l_mean));
  // The turn R = cay(dt omega) with omega = I_n^-1 (L + R^T L) / 2: the midpoint of the body's
  // angular momentum over the turn (docs/theory.md). Free, it keeps L and L . I^-1 L exactly.
  // A fixed point, contracting by about dt |omega|: a few iterations reach round-off.
  const Vec3& L = angular_momentum_;
  Vec3 spin = spinOf(inertia, L);
  for (int it = 0; it < 50; ++it) {
    const Vec3 b{0.5 * dt * spin[0], 0.5 * dt * spin[1], 0.5 * dt * spin[2]};
    const double s = 2.0 / (1.0 + dot(b, b));
    const Vec3 bl = cross(b, L), bbl = cross(b, bl);
    const Vec3 mid{L[0] + 0.5 * s * (bbl[0] - bl[0]), L[1] + 0.5 * s * (bbl[1] - bl[1]),
                   L[2] + 0.5 * s * (bbl[2] - bl[2])};
    const Vec3 next = spinOf(inertia, mid);
    const Vec3 change{next[0] - spin[0], next[1] - spin[1], next[2] - spin[2]};
    spin = next;
    if (dot(change, change) <= 1e-32 * dot(next, next)) break;
  }
  // x_{n+1} = x_n + dt V + (R - I) r, with R - I = s (B + B^2), B r = b x r: the increment
  // formed apart from x_n keeps the rounding to that of the motion, not of the position.
  const Vec3 b{0.5 * dt * spin[0], 0.5 * dt * spin[1], 0.5 * dt * spin[2]};
  const double s = 2.0 / (1.0 + dot(b, b));
  speed2_ = 0.0;
  for (std::int32_t k : nodes_) {
    const Vec3 x = nodeVector(nodes.x, k);
    const Vec3 r{x[0] - centre[0], x[1] - centre[1], x[2] - centre[2]};
    const Vec3 br = cross(b, r), bbr = cross(b, br);
    double speed2 = 0.0;
    for (std::size_t d = 0; d < 3; ++d) {
      const std::size_t i = 3 * static_cast<std::size_t>(k) + d;
      const double step = nodes.fixed[i] ? 0.0 : dt * velocity_[d] + s * (br[d] + bbr[d]);
      nodes.x[i] = x[d] + step;
      nodes.v[i] = step / dt;
      speed2 += nodes.v[i] * nodes.v[i];
    }
    speed2_ = std::max(speed2_, speed2);
  }
  return true;
}

void TetRigidBody::undo(NodeState& nodes) {
  for (std::size_t a = 0; a < nodes_.size(); ++a)
    for (std::size_t d = 0; d < 3; ++d)
      nodes.v[3 * static_cast<std::size_t>(nodes_[a]) + d] = v_before_[3 * a + d];
  velocity_ = velocity_before_;
  angular_momentum_ = angular_momentum_before_;
}

}  // namespace fdem::solver
