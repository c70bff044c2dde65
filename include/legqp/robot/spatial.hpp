#pragma once
/// \file spatial.hpp
/// \brief The few spatial-algebra operations the rigid-body algorithms need (6-D vectors [angular; linear]).
///
/// Motion vectors are [omega; v], force vectors [n; f], both in the coordinates of one frame with the linear
/// part referred to that frame's origin. Only the recursive algorithms use this order; the generalised
/// coordinates of `FloatingBaseDynamics` put the linear block first (see floating_base.hpp).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "legqp/core/storage.hpp"

namespace legqp {

/// Skew-symmetric matrix with skew(a) * b == a.cross(b).
inline Mat<3, 3> skew(const Vec<3>& a) noexcept {
  Mat<3, 3> S;
  S << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return S;
}

/// Rotation of a URDF `rpy` (fixed-axis roll about x, then pitch about y, then yaw about z).
inline Mat<3, 3> rpy_to_matrix(double roll, double pitch, double yaw) noexcept {
  return (Eigen::AngleAxisd(yaw, Vec<3>::UnitZ()) * Eigen::AngleAxisd(pitch, Vec<3>::UnitY()) *
          Eigen::AngleAxisd(roll, Vec<3>::UnitX()))
      .toRotationMatrix();
}

/// \brief Coordinate transform from a frame A to a frame B, given by E (maps A coordinates to B coordinates,
/// i.e. E = R_BA) and r (origin of B in A coordinates).
struct SpatialTransform {
  Mat<3, 3> E = Mat<3, 3>::Identity();
  Vec<3> r = Vec<3>::Zero();

  /// Motion vector from A to B coordinates.
  [[nodiscard]] Vec<6> apply(const Vec<6>& m) const noexcept {
    Vec<6> out;
    out.head<3>().noalias() = E * m.head<3>();
    out.tail<3>().noalias() = E * (m.tail<3>() - r.cross(m.head<3>()));
    return out;
  }
  /// Force vector from B to A coordinates (the transpose of `apply` acting on forces).
  [[nodiscard]] Vec<6> apply_transpose(const Vec<6>& f) const noexcept {
    Vec<6> out;
    out.tail<3>().noalias() = E.transpose() * f.tail<3>();
    out.head<3>().noalias() = E.transpose() * f.head<3>();
    out.head<3>() += r.cross(out.tail<3>());
    return out;
  }
  /// The 6x6 motion-transform matrix.
  [[nodiscard]] Mat<6, 6> matrix() const noexcept {
    Mat<6, 6> X;
    X.topLeftCorner<3, 3>() = E;
    X.topRightCorner<3, 3>().setZero();
    X.bottomLeftCorner<3, 3>().noalias() = -E * skew(r);
    X.bottomRightCorner<3, 3>() = E;
    return X;
  }
};

/// Motion cross product v x m (the derivative of a motion vector m moving with velocity v).
inline Vec<6> cross_motion(const Vec<6>& v, const Vec<6>& m) noexcept {
  Vec<6> out;
  out.head<3>() = v.head<3>().cross(m.head<3>());
  out.tail<3>() = v.head<3>().cross(m.tail<3>()) + v.tail<3>().cross(m.head<3>());
  return out;
}

/// Force cross product v x* f.
inline Vec<6> cross_force(const Vec<6>& v, const Vec<6>& f) noexcept {
  Vec<6> out;
  out.head<3>() = v.head<3>().cross(f.head<3>()) + v.tail<3>().cross(f.tail<3>());
  out.tail<3>() = v.head<3>().cross(f.tail<3>());
  return out;
}

/// \brief Inertia of a rigid body: mass, centre of mass and rotational inertia about the CoM, in body axes.
struct RigidInertia {
  double mass = 0.0;
  Vec<3> com = Vec<3>::Zero();
  Mat<3, 3> inertia_com = Mat<3, 3>::Zero();

  /// Adds a part of mass m whose CoM is at c and whose inertia about that CoM is I (all in this body's axes).
  void add(double m, const Vec<3>& c, const Mat<3, 3>& I) noexcept {
    // Combine about the body origin, where inertias simply add, then move back to the new CoM.
    const double mt = mass + m;
    if (mt <= 0.0) return;
    const Mat<3, 3> about_origin = about_origin_rotational() + I - m * skew(c) * skew(c);
    const Vec<3> h = mass * com + m * c;
    mass = mt;
    com = h / mt;
    inertia_com = about_origin + mass * skew(com) * skew(com);
  }
  /// Rotational inertia about the body origin (parallel-axis theorem).
  [[nodiscard]] Mat<3, 3> about_origin_rotational() const noexcept {
    return inertia_com - mass * skew(com) * skew(com);
  }
  /// The 6x6 spatial inertia at the body origin, for [omega; v] motion vectors.
  [[nodiscard]] Mat<6, 6> spatial() const noexcept {
    Mat<6, 6> I;
    const Mat<3, 3> cx = skew(com);
    I.topLeftCorner<3, 3>() = about_origin_rotational();
    I.topRightCorner<3, 3>() = mass * cx;
    I.bottomLeftCorner<3, 3>() = -mass * cx;
    I.bottomRightCorner<3, 3>() = mass * Mat<3, 3>::Identity();
    return I;
  }
};

}  // namespace legqp
