#pragma once
/// \file floating_base.hpp
/// \brief Rigid-body dynamics of a floating-base tree whose shape is known at compile time.
///
/// **Convention (the one legqp uses everywhere).**
/// - Configuration: base origin position p (world), base orientation R = R_world_base, joint angles q_j.
/// - Velocity nu = [v_B; omega_B; qd]: linear velocity of the base origin and angular velocity of the base,
///   both in BASE coordinates (linear block first, as Pinocchio's free-flyer), then the joint rates.
/// - Acceleration: d nu / dt (so its base block is not the world acceleration of the base origin).
/// - Generalised forces: [F_B; N_B; tau], the body-frame force and torque about the base origin, then joint torques.
/// - Equation of motion: M(q) nudot + h(q, nu) = [0; tau] + sum_f J_f^T f_f, with h = C nu + g and contact forces
///   f_f in WORLD coordinates applied at the foot points; J_f (3 x nv) maps nu to the foot point's world velocity.
/// DART uses [omega_B; v_B] (angular first, same frames): swap the two 3-blocks. MuJoCo uses
/// qvel = [R v_B; omega_B; qd]. The tests carry both maps.
///
/// All storage is fixed-size and inside the object; no member function allocates.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "legqp/core/storage.hpp"
#include "legqp/robot/model.hpp"
#include "legqp/robot/spatial.hpp"

namespace legqp {

/// \brief Whole-body mass properties: total mass, CoM and rotational inertia about the CoM, in BASE axes.
struct CompositeInertia {
  double mass = 0.0;
  Vec<3> com = Vec<3>::Zero();                ///< CoM in base coordinates
  Mat<3, 3> inertia = Mat<3, 3>::Zero();      ///< about the CoM, base axes
};

/// \brief Floating-base rigid-body dynamics (CRBA, RNEA, contact kinematics) of the description D (see model.hpp).
///
/// Call `update()` with the state once per cycle; it runs the kinematics and velocity passes. The other
/// functions use that state. `compute_*` functions store their result inside the object and return a reference.
template <class D>
class FloatingBaseDynamics {
 public:
  using Topology = TreeTopology<D>;
  static_assert(Topology::valid(), "robot description: unknown link, or a joint listed before its parent");
  static constexpr int kNj = Topology::kNj;  ///< joints
  static constexpr int kNb = Topology::kNb;  ///< moving bodies (base included)
  static constexpr int kNv = Topology::kNv;  ///< velocity dimension
  static constexpr int kNf = Topology::kNf;  ///< feet (contact points)
  using VecV = Vec<kNv>;
  using MatV = Mat<kNv, kNv>;
  using VecJ = Vec<kNj>;
  using FootJacobian = Mat<3, kNv>;

  /// Builds the bodies from D's tables: fixed links merged into their parents.
  explicit FloatingBaseDynamics(const Vec<3>& gravity = Vec<3>(0.0, 0.0, -9.81)) : gravity_(gravity) {
    build_from_description();
    update(Vec<3>::Zero(), Mat<3, 3>::Identity(), VecJ::Zero(), VecV::Zero());
  }

  /// Sets the state and runs forward kinematics and the velocity pass (everything below depends on it).
  void update(const Vec<3>& p, const Mat<3, 3>& R, const VecJ& qj, const VecV& nu) noexcept {
    p_ = p;
    nu_ = nu;
    qj_ = qj;
    R_world_[0] = R;
    p_world_[0] = p;
    vel_[0] << nu.template segment<3>(3), nu.template head<3>();
    avp_[0].setZero();
    cvp_[0].setZero();
    for (int b = 1; b < kNb; ++b) {
      const int par = Topology::kParent[b];
      const double q = qj[b - 1], qd = nu[5 + b];
      const Mat<3, 3> R_pc = R0_[b] * Eigen::AngleAxisd(q, axis_[b]).toRotationMatrix();
      X_[b].E = R_pc.transpose();
      X_[b].r = r0_[b];
      R_world_[b].noalias() = R_world_[par] * R_pc;
      p_world_[b] = p_world_[par] + R_world_[par] * r0_[b];
      Vec<6> s_qd;
      s_qd << axis_[b] * qd, Vec<3>::Zero();
      vel_[b] = X_[b].apply(vel_[par]) + s_qd;
      cvp_[b] = cross_motion(vel_[b], s_qd);
      avp_[b] = X_[b].apply(avp_[par]) + cvp_[b];
    }
  }

  /// Joint-space inertia M(q) by the composite-rigid-body algorithm.
  const MatV& compute_mass_matrix() noexcept {
    for (int b = 0; b < kNb; ++b) Ic_[b] = inertia_[b];
    for (int b = kNb - 1; b > 0; --b) {
      const Mat<6, 6> X = X_[b].matrix();
      Ic_[Topology::kParent[b]].noalias() += X.transpose() * Ic_[b] * X;
    }
    M_.setZero();
    for (int b = 1; b < kNb; ++b) {
      const int ib = 5 + b;
      Vec<6> F = Ic_[b].template leftCols<3>() * axis_[b];  // Ic * S with S = [axis; 0]
      M_(ib, ib) = axis_[b].dot(F.template head<3>());
      int j = b;
      while (Topology::kParent[j] > 0) {
        F = X_[j].apply_transpose(F);
        j = Topology::kParent[j];
        M_(ib, 5 + j) = M_(5 + j, ib) = axis_[j].dot(F.template head<3>());
      }
      F = X_[j].apply_transpose(F);
      M_.template block<3, 1>(0, ib) = F.template tail<3>();
      M_.template block<3, 1>(3, ib) = F.template head<3>();
      M_.template block<1, 6>(ib, 0) = M_.template block<6, 1>(0, ib).transpose();
    }
    const Mat<6, 6>& I0 = Ic_[0];
    M_.template block<3, 3>(0, 0) = I0.template bottomRightCorner<3, 3>();
    M_.template block<3, 3>(0, 3) = I0.template bottomLeftCorner<3, 3>();
    M_.template block<3, 3>(3, 0) = I0.template topRightCorner<3, 3>();
    M_.template block<3, 3>(3, 3) = I0.template topLeftCorner<3, 3>();
    return M_;
  }

  /// Bias forces h = C(q, nu) nu + g(q) (recursive Newton-Euler with zero acceleration).
  const VecV& compute_bias_forces() noexcept {
    h_ = rnea(nullptr, true, true);
    return h_;
  }
  /// Gravity term g(q).
  const VecV& compute_gravity() noexcept {
    g_ = rnea(nullptr, false, true);
    return g_;
  }
  /// Inverse dynamics M nudot + h (recursive Newton-Euler): the generalised force that produces nudot.
  [[nodiscard]] VecV inverse_dynamics(const VecV& nudot) const noexcept { return rnea(&nudot, true, true); }
  /// Inverse dynamics with world-frame contact forces f = [f_0; ...; f_{nf-1}] at the feet: M nudot + h - sum J^T f.
  [[nodiscard]] VecV inverse_dynamics(const VecV& nudot, const Vec<3 * kNf>& f) const noexcept {
    VecV tau = rnea(&nudot, true, true);
    for (int k = 0; k < kNf; ++k) tau.noalias() -= foot_jacobian(k).transpose() * f.template segment<3>(3 * k);
    return tau;
  }

  /// World position of foot k (the foot link's origin).
  [[nodiscard]] Vec<3> foot_position(int k) const noexcept {
    const int b = Topology::kFootBody[k];
    return p_world_[b] + R_world_[b] * foot_offset_[k];
  }
  /// World velocity of foot k.
  [[nodiscard]] Vec<3> foot_velocity(int k) const noexcept {
    const int b = Topology::kFootBody[k];
    const Vec<6>& v = vel_[b];
    return R_world_[b] * (v.template tail<3>() + v.template head<3>().cross(foot_offset_[k]));
  }
  /// Jacobian (3 x nv) from nu to the world velocity of foot k.
  [[nodiscard]] FootJacobian foot_jacobian(int k) const noexcept {
    FootJacobian J = FootJacobian::Zero();
    const Vec<3> pf = foot_position(k);
    const Vec<3> r_base = R_world_[0].transpose() * (pf - p_);
    J.template leftCols<3>() = R_world_[0];
    J.template middleCols<3>(3).noalias() = -R_world_[0] * skew(r_base);
    for (int b = Topology::kFootBody[k]; b > 0; b = Topology::kParent[b]) {
      const Vec<3> a_world = R_world_[b] * axis_[b];
      J.col(5 + b) = a_world.cross(pf - p_world_[b]);
    }
    return J;
  }
  /// Jdot * nu of foot k: its world acceleration when nudot = 0.
  [[nodiscard]] Vec<3> foot_jdot_nu(int k) const noexcept {
    const int b = Topology::kFootBody[k];
    const Vec<3>& c = foot_offset_[k];
    const Vec<3> w = vel_[b].template head<3>();
    const Vec<3> v_point = vel_[b].template tail<3>() + w.cross(c);
    const Vec<3> a = avp_[b].template tail<3>() + avp_[b].template head<3>().cross(c) + w.cross(v_point);
    return R_world_[b] * a;
  }

  /// Whole-body CoM in world coordinates.
  [[nodiscard]] Vec<3> com() const noexcept {
    Vec<3> h = Vec<3>::Zero();
    for (int b = 0; b < kNb; ++b) h += body_[b].mass * (p_world_[b] + R_world_[b] * body_[b].com);
    return h / total_mass_;
  }
  /// Whole-body mass, CoM and inertia about the CoM, in base coordinates (the single rigid body of an MPC).
  [[nodiscard]] CompositeInertia composite_inertia() const noexcept {
    RigidInertia sum;
    const Mat<3, 3> Rt = R_world_[0].transpose();
    for (int b = 0; b < kNb; ++b) {
      const Mat<3, 3> R_bb = Rt * R_world_[b];
      const Vec<3> c = Rt * (p_world_[b] - p_) + R_bb * body_[b].com;
      sum.add(body_[b].mass, c, R_bb * body_[b].inertia_com * R_bb.transpose());
    }
    return CompositeInertia{sum.mass, sum.com, sum.inertia_com};
  }

  [[nodiscard]] double total_mass() const noexcept { return total_mass_; }
  /// Merged inertia of body b in its own frame (0 = base, 1 + i = the body moved by joint i).
  [[nodiscard]] const RigidInertia& body_inertia(int b) const noexcept { return body_[b]; }
  /// World rotation and position of body b's frame.
  [[nodiscard]] const Mat<3, 3>& body_rotation(int b) const noexcept { return R_world_[b]; }
  [[nodiscard]] const Vec<3>& body_position(int b) const noexcept { return p_world_[b]; }
  /// Offset of foot k in the frame of its body.
  [[nodiscard]] const Vec<3>& foot_offset(int k) const noexcept { return foot_offset_[k]; }
  [[nodiscard]] const Vec<3>& gravity() const noexcept { return gravity_; }
  [[nodiscard]] const VecV& velocity() const noexcept { return nu_; }
  [[nodiscard]] const VecJ& joint_positions() const noexcept { return qj_; }
  [[nodiscard]] const Vec<3>& base_position() const noexcept { return p_; }
  [[nodiscard]] const Mat<3, 3>& base_rotation() const noexcept { return R_world_[0]; }
  /// Results of the last compute_* call.
  [[nodiscard]] const MatV& mass_matrix() const noexcept { return M_; }
  [[nodiscard]] const VecV& bias_forces() const noexcept { return h_; }

  /// URDF limits of joint i (table order).
  [[nodiscard]] static constexpr const UrdfJoint& joint(int i) noexcept { return D::kJoints[Topology::kJointRow[i + 1]]; }
  /// Effort limits of all joints.
  [[nodiscard]] static VecJ effort_limits() noexcept {
    VecJ e;
    for (int i = 0; i < kNj; ++i) e[i] = joint(i).effort;
    return e;
  }

 private:
  // Recursive Newton-Euler; nudot == nullptr means zero acceleration.
  [[nodiscard]] VecV rnea(const VecV* nudot, bool with_velocity, bool with_gravity) const noexcept {
    std::array<Vec<6>, kNb> f;
    std::array<Vec<6>, kNb> acc;
    acc[0].setZero();
    if (nudot) acc[0] << nudot->template segment<3>(3), nudot->template head<3>();
    // Gravity enters as an upward acceleration of the base (Featherstone's trick).
    if (with_gravity) acc[0].template tail<3>().noalias() -= R_world_[0].transpose() * gravity_;
    for (int b = 0; b < kNb; ++b) {
      if (b > 0) {
        acc[b] = X_[b].apply(acc[Topology::kParent[b]]);
        if (with_velocity) acc[b] += cvp_[b];
        if (nudot) acc[b].template head<3>() += axis_[b] * (*nudot)[5 + b];
      }
      f[b].noalias() = inertia_[b] * acc[b];
      if (with_velocity) f[b] += cross_force(vel_[b], inertia_[b] * vel_[b]);
    }
    VecV tau;
    for (int b = kNb - 1; b > 0; --b) {
      tau[5 + b] = axis_[b].dot(f[b].template head<3>());
      f[Topology::kParent[b]] += X_[b].apply_transpose(f[b]);
    }
    tau.template head<3>() = f[0].template tail<3>();
    tau.template segment<3>(3) = f[0].template head<3>();
    return tau;
  }

  void build_from_description() {
    // Pose of every joint's child link in the frame of the body it belongs to; root link = body 0 frame.
    constexpr std::size_t nJ = D::kJoints.size();
    std::array<Mat<3, 3>, nJ> R_link;
    std::array<Vec<3>, nJ> p_link;
    auto link_pose = [&](std::string_view link, Mat<3, 3>& R, Vec<3>& p) {
      const int j = detail::joint_with_child<D>(link);
      if (j < 0) {  // the root
        R.setIdentity();
        p.setZero();
      } else {
        R = R_link[j];
        p = p_link[j];
      }
    };
    for (std::size_t j = 0; j < nJ; ++j) {
      const UrdfJoint& jt = D::kJoints[j];
      Mat<3, 3> Rp;
      Vec<3> pp;
      link_pose(jt.parent, Rp, pp);
      const Mat<3, 3> R_origin = rpy_to_matrix(jt.rpy[0], jt.rpy[1], jt.rpy[2]);
      const Vec<3> xyz(jt.xyz[0], jt.xyz[1], jt.xyz[2]);
      if (jt.type == UrdfJointType::kRevolute) {
        const int b = detail::body_of_joint<D>(static_cast<int>(j));
        R0_[b] = Rp * R_origin;
        r0_[b] = pp + Rp * xyz;
        axis_[b] = Vec<3>(jt.axis[0], jt.axis[1], jt.axis[2]).normalized();
        R_link[j].setIdentity();
        p_link[j].setZero();
      } else {
        R_link[j] = Rp * R_origin;
        p_link[j] = pp + Rp * xyz;
      }
    }
    R0_[0].setIdentity();
    r0_[0].setZero();
    axis_[0].setZero();
    for (const UrdfInertial& l : D::kLinks) {
      const int b = detail::body_of_link<D>(l.link);
      LEGQP_ASSERT(b >= 0, "robot description: link not connected to the tree");
      Mat<3, 3> R;
      Vec<3> p;
      link_pose(l.link, R, p);
      Mat<3, 3> I;
      I << l.inertia[0], l.inertia[1], l.inertia[2], l.inertia[1], l.inertia[3], l.inertia[4], l.inertia[2],
          l.inertia[4], l.inertia[5];
      body_[b].add(l.mass, p + R * Vec<3>(l.com[0], l.com[1], l.com[2]), R * I * R.transpose());
    }
    total_mass_ = 0.0;
    for (int b = 0; b < kNb; ++b) {
      inertia_[b] = body_[b].spatial();
      total_mass_ += body_[b].mass;
    }
    for (int k = 0; k < kNf; ++k) {
      Mat<3, 3> R;
      link_pose(D::kFeet[k], R, foot_offset_[k]);
    }
  }

  Vec<3> gravity_;
  // Model (constant after construction).
  std::array<Mat<3, 3>, kNb> R0_;      // joint frame orientation in the parent body at q = 0
  std::array<Vec<3>, kNb> r0_;         // joint frame origin in the parent body
  std::array<Vec<3>, kNb> axis_;       // joint axis in the body frame (unit)
  std::array<RigidInertia, kNb> body_;
  std::array<Mat<6, 6>, kNb> inertia_;  // spatial inertia at the body origin
  std::array<Vec<3>, kNf> foot_offset_;
  double total_mass_ = 0.0;
  // State and kinematics.
  Vec<3> p_;
  VecV nu_;
  VecJ qj_;
  std::array<SpatialTransform, kNb> X_;  // parent -> body
  std::array<Mat<3, 3>, kNb> R_world_;
  std::array<Vec<3>, kNb> p_world_;
  std::array<Vec<6>, kNb> vel_;          // spatial velocity, body coordinates
  std::array<Vec<6>, kNb> cvp_;          // velocity product v x (S qd) of each joint
  std::array<Vec<6>, kNb> avp_;          // spatial acceleration at nudot = 0
  // Results.
  std::array<Mat<6, 6>, kNb> Ic_;
  MatV M_;
  VecV h_;
  VecV g_;
};

}  // namespace legqp
