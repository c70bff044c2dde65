#pragma once
/// \file srbd_mpc.hpp
/// \brief The paper's convex single-rigid-body MPC (eq. 1) as a stage-wise OCP QP.
///
/// \f[ \min \sum_{k=0}^{N} \tfrac12 (x_k - x^{ref}_k)^\top Q (x_k - x^{ref}_k) + \sum_{k=0}^{N-1} \tfrac12 u_k^\top R u_k \f]
/// subject to \f$x_{k+1} = A x_k + B_k u_k\f$, force boxes (zero for swing feet), the friction pyramid of every foot,
/// and \f$x_0\f$ given. The formulation, its sizes and the two fixes against the authors' code are in docs/mpc.md.

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>

#include "legqp/core/numeric.hpp"
#include "legqp/mpc/srbd.hpp"
#include "legqp/qp/ocp_layout.hpp"
#include "legqp/qp/ocp_qp.hpp"

namespace legqp {

/// \brief Layout of the sparse MPC QP: x_0 is data (stage 0 has nx = 13 and no state box), 12 boxed forces and
/// 16 friction rows per stage k < N, terminal stage with cost only.
template <int N>
using MpcLayout = UniformOcpLayout<N, kSrbdNx, kSrbdNx, kSrbdNu, kSrbdNu, kSrbdNg>;

/// \brief Everything one MPC cycle needs, free of any gait logic.
/// \tparam N horizon (model steps).
template <int N>
struct MpcInput {
  static_assert(N >= 1, "MpcInput: the horizon needs at least one step");
  /// Current state [roll, pitch, yaw, p, omega, v, g] (p is the base origin; entry 12 is overwritten by the
  /// builder with `SrbdParams::gravity`).
  Vec<kSrbdNx> x0 = Vec<kSrbdNx>::Zero();
  /// Reference states k = 0..N (p is the base origin, as in x0; the gravity entry is unweighted by default).
  std::array<Vec<kSrbdNx>, N + 1> xref{};
  /// contact[k][i]: leg i (FL, FR, RL, RR) is in stance during step k = 0..N-1.
  std::array<std::array<bool, kSrbdLegs>, N> contact{};
  /// World-frame foot positions (planned footholds) per step and leg.
  std::array<std::array<Vec<3>, kSrbdLegs>, N> p_foot{};
  /// Yaw that linearises A: the current measured yaw, the same for every step, as in the paper.
  double yaw = 0.0;
};

/// \brief Fills `OcpQp<MpcLayout<N>>` with the SRBD MPC problem.
///
/// Two entry points split the work the way a condensing solver can exploit it: `set_matrices` writes everything
/// that enters the (condensed) Hessian and constraint matrices (A, B_k, Q, R, S, C, D, idxbu); `set_vectors` writes
/// what changes every cycle without touching them (x0, q = -Q xref, r, b, lbu/ubu from the contacts, lg/ug).
/// `build` is both. All three are allocation-free and noexcept. A weight change needs `set_matrices` again.
///
/// \par Model
/// Forward Euler, A = I + A_c dt with the yaw-only kinematics Theta_dot = Rz(psi)^T omega at the given yaw,
/// gravity through the state (A[11, 12] = -dt); B_k has (dt/m) I in the velocity rows of every foot and
/// I_W(psi_ref,k)^-1 [r_ik]x dt in the angular rows of a stance foot (0 for a swing foot), with
/// I_W = Rz I_B Rz^T and r_ik = p_foot,ik - (p_ref,k + Rz(psi_ref,k) c) the lever arm from the reference CoM.
template <int N>
class SrbdMpcBuilder {
 public:
  using layout = MpcLayout<N>;
  using Problem = OcpQp<layout>;
  using Solution = OcpSolution<layout>;
  using Input = MpcInput<N>;
  static constexpr int horizon = N;

  /// Go2 parameters and the move weights by default.
  explicit SrbdMpcBuilder(const SrbdParams& params = {}, const MpcWeights& weights = MpcWeights::move()) noexcept
      : weights_(weights) {
    set_params(params);
  }

  /// Replaces the model parameters; call `build` afterwards (they enter both matrices and bounds).
  void set_params(const SrbdParams& p) noexcept {
    params_ = p;
    I_B_inv_ = p.inertia().inverse();
    offset_ = p.offset();
    // Friction pyramid of leg i, rows 4i..4i+3: fx - mu fz <= 0, fx + mu fz >= 0, fy - mu fz <= 0, fy + mu fz >= 0.
    D_.setZero();
    for (int i = 0; i < kSrbdLegs; ++i) {
      const int r = 4 * i, c = 3 * i;
      D_(r + 0, c + 0) = 1.0, D_(r + 0, c + 2) = -p.mu;
      D_(r + 1, c + 0) = 1.0, D_(r + 1, c + 2) = p.mu;
      D_(r + 2, c + 1) = 1.0, D_(r + 2, c + 2) = -p.mu;
      D_(r + 3, c + 1) = 1.0, D_(r + 3, c + 2) = p.mu;
    }
  }
  /// Replaces the weights; call `set_matrices` (or `build`) afterwards.
  void set_weights(const MpcWeights& w) noexcept { weights_ = w; }
  /// Switches to the stand or move preset; call `set_matrices` (or `build`) afterwards.
  void set_mode(MpcMode m) noexcept { weights_ = MpcWeights::for_mode(m); }

  [[nodiscard]] const SrbdParams& params() const noexcept { return params_; }
  [[nodiscard]] const MpcWeights& weights() const noexcept { return weights_; }

  /// Diagonal of Q (13 entries).
  [[nodiscard]] Vec<kSrbdNx> q_diagonal() const noexcept {
    Vec<kSrbdNx> d;
    for (int i = 0; i < 12; ++i) d[i] = weights_.w[static_cast<std::size_t>(i)];
    d[srbd_index::kGravity] = weights_.w_gravity;
    return d;
  }

  /// The dynamics matrix A at a given yaw (the same for every step).
  [[nodiscard]] Mat<kSrbdNx, kSrbdNx> dynamics_A(double yaw) const noexcept {
    const double dt = params_.dt;
    Mat<kSrbdNx, kSrbdNx> A = Mat<kSrbdNx, kSrbdNx>::Identity();
    A.template block<3, 3>(srbd_index::kRoll, srbd_index::kOmega) = rot_z(yaw).transpose() * dt;
    A.template block<3, 3>(srbd_index::kPos, srbd_index::kVel).diagonal().setConstant(dt);
    A(srbd_index::kVel + 2, srbd_index::kGravity) = -dt;
    return A;
  }

  /// The input matrix B_k of step k of an input.
  [[nodiscard]] Mat<kSrbdNx, kSrbdNu> dynamics_B(const Input& in, int k) const noexcept {
    Mat<kSrbdNx, kSrbdNu> B = Mat<kSrbdNx, kSrbdNu>::Zero();
    const double dt = params_.dt;
    const auto& xr = in.xref[static_cast<std::size_t>(k)];
    const Mat<3, 3> Rz = rot_z(xr[srbd_index::kYaw]);
    // Inverse of Rz I_B Rz^T without a new factorisation: Rz I_B^-1 Rz^T.
    const Mat<3, 3> I_W_inv_dt = Rz * I_B_inv_ * Rz.transpose() * dt;
    const Vec<3> com_ref = xr.template segment<3>(srbd_index::kPos) + Rz * offset_;
    for (int i = 0; i < kSrbdLegs; ++i) {
      B.template block<3, 3>(srbd_index::kVel, 3 * i).diagonal().setConstant(dt / params_.mass);
      if (in.contact[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)]) {
        const Vec<3> r = in.p_foot[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)] - com_ref;
        B.template block<3, 3>(srbd_index::kOmega, 3 * i).noalias() = I_W_inv_dt * skew(r);
      }
    }
    return B;
  }

  /// The friction-pyramid matrix D (16 x 12, block-diagonal per leg); C = 0.
  [[nodiscard]] const Mat<kSrbdNg, kSrbdNu>& friction_D() const noexcept { return D_; }

  /// Writes A, B_k, Q, R, S, C, D and idxbu of every stage.
  void set_matrices(const Input& in, Problem& qp) const noexcept {
    const Mat<kSrbdNx, kSrbdNx> A = dynamics_A(in.yaw);
    const Vec<kSrbdNx> qd = q_diagonal();
    for_each_stage(
        [&](int k, auto& st) {
          using St = std::remove_reference_t<decltype(st)>;
          st.Q.setZero();
          st.Q.diagonal() = qd;
          if constexpr (St::nu > 0) {
            st.A = A;
            st.B = dynamics_B(in, k);
            st.S.setZero();
            st.R.setZero();
            st.R.diagonal().setConstant(weights_.alpha);
            st.C.setZero();
            st.D = D_;
            for (int i = 0; i < St::nbu; ++i) st.idxbu[static_cast<std::size_t>(i)] = i;
          }
        },
        qp.stages);
  }

  /// Writes x0, q_k = -Q xref_k, r = 0, b = 0, the force boxes of the contact schedule and the friction sides.
  void set_vectors(const Input& in, Problem& qp) const noexcept {
    qp.x0 = in.x0;
    qp.x0[srbd_index::kGravity] = params_.gravity;
    const Vec<kSrbdNx> qd = q_diagonal();
    for_each_stage(
        [&](int k, auto& st) {
          using St = std::remove_reference_t<decltype(st)>;
          st.q = -qd.cwiseProduct(in.xref[static_cast<std::size_t>(k)]);
          if constexpr (St::nu > 0) {
            st.b.setZero();
            st.r.setZero();
            for (int i = 0; i < kSrbdLegs; ++i) {
              const bool stance = in.contact[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)];
              const double fxy = stance ? params_.f_max : 0.0;
              st.lbu.template segment<3>(3 * i) << -fxy, -fxy, stance ? params_.f_min : 0.0;
              st.ubu.template segment<3>(3 * i) << fxy, fxy, stance ? params_.f_max : 0.0;
              // One-sided rows; the other side is absent (infinite), never a large finite number.
              st.lg.template segment<4>(4 * i) << -kInf, 0.0, -kInf, 0.0;
              st.ug.template segment<4>(4 * i) << 0.0, kInf, 0.0, kInf;
            }
          }
        },
        qp.stages);
  }

  /// Full build: `set_matrices` then `set_vectors`.
  void build(const Input& in, Problem& qp) const noexcept {
    set_matrices(in, qp);
    set_vectors(in, qp);
  }

  /// The constant the QP objective leaves out: sum_k 1/2 xref_k' Q xref_k. With x_0 fixed to the input's state,
  /// `objective(qp, sol) + tracking_constant(in)` is the tracking cost of eq. (1) including the x_0 term.
  [[nodiscard]] double tracking_constant(const Input& in) const noexcept {
    const Vec<kSrbdNx> qd = q_diagonal();
    double c = 0.0;
    for (const auto& xr : in.xref) c += 0.5 * xr.dot(qd.cwiseProduct(xr));
    return c;
  }

  /// Tracking cost of a solution of a problem built from `in` (see `tracking_constant`).
  [[nodiscard]] double tracking_cost(const Problem& qp, const Solution& sol, const Input& in) const noexcept {
    return objective(qp, sol) + tracking_constant(in);
  }

 private:
  SrbdParams params_{};
  MpcWeights weights_{};
  Mat<3, 3> I_B_inv_ = Mat<3, 3>::Identity();
  Vec<3> offset_ = Vec<3>::Zero();
  Mat<kSrbdNg, kSrbdNu> D_ = Mat<kSrbdNg, kSrbdNu>::Zero();
};

}  // namespace legqp
