#pragma once
// Scenes for the WBC tests (a standing and a trotting Go2) and the dense solvers they run.
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>

#include "legqp/robot/robot.hpp"
#include "legqp/wbc/wbc.hpp"

// Every dense solver: Goldfarb-Idnani (eiquadprog-class, the paper's WBC solver) is the reference the others are
// compared with.
#include "legqp/solvers/dense/dense_admm.hpp"
#include "legqp/solvers/dense/dense_ipm.hpp"
#include "legqp/solvers/dense/dual_active_set.hpp"
#include "legqp/solvers/dense/goldfarb_idnani.hpp"
#include "legqp/solvers/dense/online_active_set.hpp"
#include "legqp/solvers/dense/prox_alm.hpp"

namespace legqp::test {

using Go2Input = WbcInput<Go2>;

/// Tightens whatever tolerance fields a solver's settings have, so that solvers can be compared at 1e-6.
template <class S>
void tighten(S& s) {
  if constexpr (requires { s.eps_abs; }) s.eps_abs = 1e-10;
  if constexpr (requires { s.eps_rel; }) s.eps_rel = 0.0;
  if constexpr (requires { s.tol_stat; }) s.tol_stat = 1e-10;
  if constexpr (requires { s.tol_eq; }) s.tol_eq = 1e-10;
  if constexpr (requires { s.tol_ineq; }) s.tol_ineq = 1e-10;
  if constexpr (requires { s.tol_comp; }) s.tol_comp = 1e-10;
  if constexpr (requires { s.primal_tol; }) s.primal_tol = 1e-10;
  if constexpr (requires { s.feas_tol; }) s.feas_tol = 1e-10;
  if constexpr (requires { s.eta_prox; }) s.eta_prox = 1e-12;
  if constexpr (requires { s.max_iter; }) s.max_iter = std::max(s.max_iter, 100000);
  if constexpr (requires { s.polish; }) s.polish = true;  // ADMM: finish on the active set (OSQP polish)
}

/// Least-norm stance forces that balance the gravity wrench on the base (what a standing MPC asks for).
inline Vec<12> balancing_forces(const Go2Dynamics& dyn_in, const Go2Input& in) {
  Go2Dynamics dyn = dyn_in;
  dyn.update(in.p, in.R, in.qj, Vec<18>::Zero());
  const Vec<18> g = dyn.compute_gravity();
  Eigen::Matrix<double, 6, Eigen::Dynamic> A(6, 0);
  int n = 0;
  for (int k = 0; k < 4; ++k) n += in.contact[k] ? 3 : 0;
  A.resize(6, n);
  int c = 0;
  for (int k = 0; k < 4; ++k)
    if (in.contact[k]) {
      A.middleCols<3>(c) = dyn.foot_jacobian(k).leftCols<6>().transpose();
      c += 3;
    }
  const Eigen::VectorXd fs = A.transpose() * (A * A.transpose()).ldlt().solve(g.head<6>());
  Vec<12> f = Vec<12>::Zero();
  c = 0;
  for (int k = 0; k < 4; ++k)
    if (in.contact[k]) {
      f.segment<3>(3 * k) = fs.segment<3>(c);
      c += 3;
    }
  return f;
}

/// Go2 standing at the home pose, feet on the ground, with the MPC's standing forces and its own pose as target.
inline Go2Input standing_input() {
  Go2Input in;
  for (int leg = 0; leg < 4; ++leg) in.qj.segment<3>(3 * leg) << 0.0, 0.9, -1.8;
  in.p << 0.0, 0.0, 0.2883725003026;
  in.contact = {true, true, true, true};
  in.p_ref = in.p;
  in.R_ref = in.R;
  Go2Dynamics dyn;
  in.f_ref = balancing_forces(dyn, in);
  return in;
}

/// Go2 mid-trot: FL and RR in stance, FR and RL swinging, a moving and slightly rotated base, references off.
inline Go2Input trot_input(double phase = 0.0) {
  Go2Input in = standing_input();
  in.R = (Eigen::AngleAxisd(0.05 + 0.02 * phase, Vec<3>::UnitZ()) * Eigen::AngleAxisd(-0.03, Vec<3>::UnitY()) *
          Eigen::AngleAxisd(0.02, Vec<3>::UnitX()))
             .toRotationMatrix();
  for (int i = 0; i < 12; ++i) in.qj[i] += 0.05 * std::sin(1.3 * i + phase);
  for (int i = 0; i < 18; ++i) in.nu[i] = 0.2 * std::cos(0.7 * i + phase);
  in.contact = {true, false, false, true};
  in.p_ref = in.p + Vec<3>(0.01, -0.005, 0.004);
  in.R_ref = Eigen::AngleAxisd(0.04, Vec<3>::UnitZ()).toRotationMatrix();
  in.v_ref << 0.3, 0.0, 0.0;
  in.w_ref << 0.0, 0.0, 0.1;
  Go2Dynamics dyn;
  dyn.update(in.p, in.R, in.qj, in.nu);
  // Swing references a few millimetres and a few cm/s off the measured foot, as in tracking.
  for (int k = 0; k < 4; ++k) {
    in.foot_p_ref[k] = dyn.foot_position(k) + Vec<3>(0.004, 0.0, 0.006);
    in.foot_v_ref[k] = dyn.foot_velocity(k) + Vec<3>(0.05, 0.0, 0.03);
    in.foot_a_ref[k] = Vec<3>(0.0, 0.0, -5.0);
  }
  in.f_ref = balancing_forces(dyn, in);
  in.f_ref[0] += 3.0;   // the MPC also pushes forwards
  in.f_ref[9] += 3.0;
  return in;
}

}  // namespace legqp::test
