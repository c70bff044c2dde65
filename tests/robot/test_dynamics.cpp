// Go2 rigid-body dynamics against DART's reference (three states), finite differences and the conventions maps.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <memory>

#include "alloc_counter.hpp"
#include "dart_reference.hpp"
#include "legqp/robot/robot.hpp"
#include "test_paths.hpp"

namespace {

using legqp::Go2Dynamics;
using legqp::Mat;
using legqp::Vec;
using V18 = Vec<18>;
using M18 = Mat<18, 18>;

// DART's generalised velocity [omega_B; v_B; qd] -> legqp's [v_B; omega_B; qd] (the same map for forces).
V18 from_dart(const V18& x) {
  V18 y = x;
  y.head<3>() = x.segment<3>(3);
  y.segment<3>(3) = x.head<3>();
  return y;
}
M18 from_dart(const M18& M) {
  Eigen::PermutationMatrix<18> P;
  P.setIdentity();
  for (int i = 0; i < 3; ++i) std::swap(P.indices()[i], P.indices()[i + 3]);
  return P * M * P.transpose();
}

// MuJoCo's qvel = [v_world; omega_B; qd] <-> legqp's nu = [v_B; omega_B; qd].
V18 to_mujoco_qvel(const Eigen::Matrix3d& R, const V18& nu) {
  V18 qvel = nu;
  qvel.head<3>() = R * nu.head<3>();
  return qvel;
}
V18 from_mujoco_qvel(const Eigen::Matrix3d& R, const V18& qvel) {
  V18 nu = qvel;
  nu.head<3>() = R.transpose() * qvel.head<3>();
  return nu;
}

// A configuration advanced by t along a constant nu (base rotation exact, position to first order).
struct Config {
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  Vec<12> q;
};
Config advance(const Config& c, const V18& nu, double t) {
  Config out = c;
  out.p = c.p + c.R * nu.head<3>() * t;
  const Eigen::Vector3d w = nu.segment<3>(3) * t;
  if (w.norm() > 0) out.R = c.R * Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  out.q = c.q + nu.tail<12>() * t;
  return out;
}

class DartReference : public ::testing::Test {
 protected:
  void SetUp() override {
    cases_ = legqp::test::read_dart_reference(legqp::test::shared_path("models/go2/dart_reference.txt"));
    ASSERT_EQ(cases_.size(), 3u) << "dart_reference.txt missing or malformed";
  }
  void set_state(Go2Dynamics& dyn, const legqp::test::DartCase& c) {
    dyn.update(c.p, c.R, c.q.tail<12>(), from_dart(c.dq));
  }
  std::vector<legqp::test::DartCase> cases_;
};

TEST_F(DartReference, FileMatchesItsOwnHeader) {
  // The reader must see what the header promises: rotation vector = log(R), equation of motion consistent.
  for (const auto& c : cases_) {
    const Eigen::AngleAxisd aa(c.R);
    EXPECT_LT((aa.axis() * aa.angle() - c.q.head<3>()).norm(), 1e-9) << c.name;
    EXPECT_LT((c.p - c.q.segment<3>(3)).norm(), 1e-12) << c.name;
    // 13 printed digits of entries up to ~160: rounding alone gives ~1e-11.
    EXPECT_LT((c.M * c.ddq + c.Cg - c.tau_id).lpNorm<Eigen::Infinity>(), 1e-9) << c.name;
  }
}

TEST_F(DartReference, MassMatrixBiasGravityAndInverseDynamics) {
  auto dyn = std::make_unique<Go2Dynamics>();
  for (const auto& c : cases_) {
    set_state(*dyn, c);
    const M18 M = dyn->compute_mass_matrix();
    EXPECT_LT((M - from_dart(c.M)).lpNorm<Eigen::Infinity>(), 1e-9) << c.name;
    EXPECT_LT((dyn->compute_bias_forces() - from_dart(c.Cg)).lpNorm<Eigen::Infinity>(), 1e-9) << c.name;
    EXPECT_LT((dyn->compute_gravity() - from_dart(c.g)).lpNorm<Eigen::Infinity>(), 1e-9) << c.name;
    const V18 tau = dyn->inverse_dynamics(from_dart(c.ddq));
    EXPECT_LT((tau - from_dart(c.tau_id)).lpNorm<Eigen::Infinity>(), 1e-9) << c.name;
  }
}

TEST_F(DartReference, FeetCoMAndMass) {
  auto dyn = std::make_unique<Go2Dynamics>();
  for (const auto& c : cases_) {
    set_state(*dyn, c);
    EXPECT_NEAR(dyn->total_mass(), c.mass, 1e-12);
    EXPECT_LT((dyn->com() - c.com).norm(), 1e-9) << c.name;
    const V18 nu = from_dart(c.dq);
    for (int k = 0; k < 4; ++k) {
      EXPECT_LT((dyn->foot_position(k) - c.foot_pos[k]).norm(), 1e-9) << c.name << " foot " << k;
      EXPECT_LT((dyn->foot_velocity(k) - c.foot_vel[k]).norm(), 1e-9) << c.name << " foot " << k;
      EXPECT_LT((dyn->foot_jacobian(k) * nu - c.foot_vel[k]).norm(), 1e-9) << c.name << " foot " << k;
    }
  }
}

TEST_F(DartReference, CompositeInertiaAtStandMatchesParams) {
  // params.md: the whole-robot inertia about the CoM at the home pose, read from DART's CASE A0 (6 digits).
  auto dyn = std::make_unique<Go2Dynamics>();
  set_state(*dyn, cases_[0]);
  const legqp::CompositeInertia ci = dyn->composite_inertia();
  EXPECT_NEAR(ci.mass, 16.087, 1e-12);
  EXPECT_NEAR(ci.com.x(), -0.00169, 1e-5);
  EXPECT_NEAR(ci.com.z(), -0.01759, 1e-5);
  const Eigen::Vector3d diag(0.165562, 0.501245, 0.562126);
  EXPECT_LT((ci.inertia.diagonal() - diag).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_NEAR(ci.inertia(0, 1), 0.000122, 1e-6);
  EXPECT_NEAR(ci.inertia(0, 2), -0.015579, 1e-6);
  EXPECT_NEAR(ci.inertia(1, 2), -0.000031, 1e-6);
  // And exactly the mass matrix's base block: I_origin = I_com - m [c]x^2.
  const M18 M = dyn->compute_mass_matrix();
  const Eigen::Matrix3d cx = legqp::skew(ci.com);
  EXPECT_LT((M.block<3, 3>(3, 3) - (ci.inertia - ci.mass * cx * cx)).lpNorm<Eigen::Infinity>(), 1e-12);
  // In the world frame for a rotated base: R I R^T must not depend on the base pose.
  set_state(*dyn, cases_[2]);
  EXPECT_LT((dyn->com() - (dyn->base_position() + dyn->base_rotation() * dyn->composite_inertia().com)).norm(), 1e-12);
}

class Kinematics : public ::testing::Test {
 protected:
  void SetUp() override {
    c_.p << 0.1, -0.2, 0.3;
    c_.R = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
               .toRotationMatrix();
    for (int i = 0; i < 12; ++i) c_.q[i] = (i % 3 == 0 ? 0.1 : i % 3 == 1 ? 0.8 : -1.6) + 0.15 * std::sin(1.7 * i);
    for (int i = 0; i < 18; ++i) nu_[i] = std::cos(0.9 * i + 0.3);
  }
  void set(Go2Dynamics& d, const Config& c, const V18& nu) { d.update(c.p, c.R, c.q, nu); }
  Config c_;
  V18 nu_;
};

TEST_F(Kinematics, JacobianEqualsFiniteDifferenceOfFootPosition) {
  auto dyn = std::make_unique<Go2Dynamics>();
  const double eps = 1e-6;
  for (int k = 0; k < 4; ++k) {
    set(*dyn, c_, nu_);
    const Mat<3, 18> J = dyn->foot_jacobian(k);
    for (int i = 0; i < 18; ++i) {
      const V18 e = V18::Unit(i);
      set(*dyn, advance(c_, e, eps), nu_);
      const Eigen::Vector3d pp = dyn->foot_position(k);
      set(*dyn, advance(c_, e, -eps), nu_);
      const Eigen::Vector3d pm = dyn->foot_position(k);
      EXPECT_LT(((pp - pm) / (2 * eps) - J.col(i)).norm(), 1e-6) << "foot " << k << " column " << i;
    }
  }
}

TEST_F(Kinematics, JdotNuEqualsFiniteDifferenceOfJNu) {
  auto dyn = std::make_unique<Go2Dynamics>();
  const double eps = 1e-5;
  for (int k = 0; k < 4; ++k) {
    set(*dyn, c_, nu_);
    const Eigen::Vector3d jdot_nu = dyn->foot_jdot_nu(k);
    set(*dyn, advance(c_, nu_, eps), nu_);
    const Eigen::Vector3d vp = dyn->foot_jacobian(k) * nu_;
    set(*dyn, advance(c_, nu_, -eps), nu_);
    const Eigen::Vector3d vm = dyn->foot_jacobian(k) * nu_;
    EXPECT_LT(((vp - vm) / (2 * eps) - jdot_nu).norm(), 1e-6) << "foot " << k;
    EXPECT_GT(jdot_nu.norm(), 1e-2);  // a real test: the term is not negligible here
  }
}

TEST_F(Kinematics, InverseDynamicsConsistentWithMassMatrixAndContacts) {
  auto dyn = std::make_unique<Go2Dynamics>();
  set(*dyn, c_, nu_);
  const M18 M = dyn->compute_mass_matrix();
  const V18 h = dyn->compute_bias_forces();
  EXPECT_LT((M - M.transpose()).lpNorm<Eigen::Infinity>(), 1e-14);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<M18>(M).eigenvalues().minCoeff(), 1e-4);
  V18 a;
  for (int i = 0; i < 18; ++i) a[i] = 0.5 * std::sin(2.1 * i);
  Vec<12> f;
  for (int i = 0; i < 12; ++i) f[i] = 10.0 * std::cos(0.7 * i) + (i % 3 == 2 ? 30.0 : 0.0);
  V18 expected = M * a + h;
  for (int k = 0; k < 4; ++k) expected -= dyn->foot_jacobian(k).transpose() * f.segment<3>(3 * k);
  EXPECT_LT((dyn->inverse_dynamics(a, f) - expected).lpNorm<Eigen::Infinity>(), 1e-10);
  // Gravity is the bias at zero velocity.
  set(*dyn, c_, V18::Zero());
  const V18 g = dyn->compute_gravity();
  EXPECT_LT((dyn->compute_bias_forces() - g).lpNorm<Eigen::Infinity>(), 1e-12);
  // The base rows of g are the weight: force m*|g| along world z, in base axes.
  EXPECT_LT((g.head<3>() - c_.R.transpose() * Eigen::Vector3d(0, 0, 16.087 * 9.81)).norm(), 1e-10);
}

TEST_F(Kinematics, MujocoVelocityMapPreservesFootVelocity) {
  // MuJoCo integrates qpos[0:3] with qvel[0:3] (world) and the quaternion with qvel[3:6] (body). Moving the
  // robot by MuJoCo's rule must move the feet at our J * nu.
  auto dyn = std::make_unique<Go2Dynamics>();
  const V18 qvel = to_mujoco_qvel(c_.R, nu_);
  EXPECT_LT((from_mujoco_qvel(c_.R, qvel) - nu_).norm(), 1e-14);
  const double eps = 1e-6;
  auto mujoco_step = [&](double t) {
    Config out = c_;
    out.p = c_.p + qvel.head<3>() * t;
    Eigen::Quaterniond quat(c_.R);
    const Eigen::Vector3d w = qvel.segment<3>(3) * t;
    quat = quat * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm(), w.normalized()));
    out.R = quat.toRotationMatrix();
    out.q = c_.q + qvel.tail<12>() * t;
    return out;
  };
  set(*dyn, c_, nu_);
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d v = dyn->foot_jacobian(k) * nu_;
    set(*dyn, mujoco_step(eps), nu_);
    const Eigen::Vector3d pp = dyn->foot_position(k);
    set(*dyn, mujoco_step(-eps), nu_);
    const Eigen::Vector3d pm = dyn->foot_position(k);
    set(*dyn, c_, nu_);
    EXPECT_LT(((pp - pm) / (2 * eps) - v).norm(), 1e-6) << "foot " << k;
  }
}

TEST_F(Kinematics, NoHeapAllocation) {
  auto dyn = std::make_unique<Go2Dynamics>();
  double sink = 0.0;
  legqp::test::AllocationWindow window;
  for (int it = 0; it < 10; ++it) {
    c_.q[0] += 0.01;
    set(*dyn, c_, nu_);
    sink += dyn->compute_mass_matrix()(0, 0) + dyn->compute_bias_forces()[0] + dyn->compute_gravity()[0];
    sink += dyn->inverse_dynamics(nu_)[3] + dyn->com()[0] + dyn->composite_inertia().inertia(0, 0);
    for (int k = 0; k < 4; ++k) sink += dyn->foot_jacobian(k)(0, 0) + dyn->foot_jdot_nu(k)[0];
  }
  EXPECT_EQ(window.count(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
