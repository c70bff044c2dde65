#pragma once
/// \file tsid_common.hpp
/// \brief What the two whole-body controllers share: settings (dfki-quad's tasks, weights and gains), the
/// per-cycle input and output, and the weighted-task cost assembly.
///
/// Tasks (single priority, weighted least squares; a weight w acts squared, as in ARC-OPT):
/// - body pose of the base frame, 6-D in world axes: a_ref = Kp e + Kd (v_ref - v) + a_ff, with the linear
///   error p_ref - p and the angular error R log(R' R_ref);
/// - force tracking of the MPC's forces, per stance foot;
/// - swing-foot tracking, per swing foot: a_ref = a_ff + Kp (p_ref - p) + Kd (v_ref - v).
/// For an acceleration task J nudot = a_ref - Jdot nu. Cost = sum 1/2 |diag(w) (A x - y)|^2 + eps/2 |x|^2.
/// Velocities and accelerations use the convention of robot/floating_base.hpp; all references are in world axes.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "legqp/core/numeric.hpp"
#include "legqp/core/solver.hpp"
#include "legqp/core/status.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/core/timer.hpp"
#include "legqp/robot/floating_base.hpp"

namespace legqp {

/// \brief Weights, gains and limits of the whole-body controllers; defaults are dfki-quad's Go2 simulation values.
struct WbcSettings {
  double mu = 0.45;                    ///< friction coefficient of the pyramid (dfki-quad WBC 0.45)
  /// Weight of the body pose task, (x, y, z, roll, pitch, yaw) (dfki-quad 10 each).
  Vec<6> body_weight = Vec<6>::Constant(10.0);
  Vec<6> body_kp = (Vec<6>() << 300, 300, 300, 200, 200, 200).finished();  ///< (dfki-quad 300 x3, 200 x3)
  Vec<6> body_kd = Vec<6>::Constant(100.0);                                ///< (dfki-quad 100)
  Vec<3> force_weight = Vec<3>::Constant(30.0);                            ///< foot force task (dfki-quad 30)
  Vec<3> swing_weight = Vec<3>::Constant(10.0);                            ///< swing foot task (dfki-quad 10)
  Vec<3> swing_kp = Vec<3>::Constant(1200.0);                              ///< (dfki-quad 1200)
  Vec<3> swing_kd = (Vec<3>() << 500, 500, 400).finished();                ///< (dfki-quad 500, 500, 400)
  /// eps of eps I added to H (ARC-OPT: 1e-7 in the reduced form, 1e-8 in the full form). < 0: the form's value.
  double regularization = -1.0;
  /// Box on every variable without a physical bound (ARC-OPT sets +-1e4); <= 0 or >= kInfBound: none.
  double variable_bound = 1e4;
  /// Scale of the effort limits (1 = URDF's). The torque rows use it in both forms.
  double effort_scale = 1.0;
  /// legqp, not dfki-quad: the cost (tasks and eps I) is divided by the body task's largest squared weight
  /// (the primary task at unit weight), so that H and the multipliers are O(1) to O(10) and the solvers'
  /// absolute tolerances mean what they mean elsewhere. A positive factor on the whole cost leaves the
  /// minimiser unchanged.
  bool normalize_cost = true;
  /// legqp, not dfki-quad: rho of rho/2 |A x - b|^2 added to the (normalised) cost over all equality rows. It
  /// is zero on the feasible set, so minimiser and multipliers are unchanged, but it gives curvature to the
  /// directions that only eps I weighs (stance-leg joint accelerations, swing-foot forces, the full form's
  /// torques): without it cond(H) ~ 1e11, which skews the H^-1 metric in which the dual active-set methods
  /// judge linear dependence (see docs/wbc.md). 0: ARC-OPT's cost exactly.
  double equality_penalty = 1.0;
};

/// \brief One WBC cycle's input: measured state, contact set and the references from MPC and swing controller.
template <class Robot>
struct WbcInput {
  using Dyn = FloatingBaseDynamics<Robot>;
  static constexpr int kNf = Dyn::kNf;
  // State (convention of floating_base.hpp).
  Vec<3> p = Vec<3>::Zero();                         ///< base origin, world
  Mat<3, 3> R = Mat<3, 3>::Identity();               ///< R_world_base
  typename Dyn::VecJ qj = Dyn::VecJ::Zero();         ///< joint angles
  typename Dyn::VecV nu = Dyn::VecV::Zero();         ///< [v_B; omega_B; qd]
  std::array<bool, kNf> contact{};                   ///< true: stance foot
  // Body pose reference (MPC prediction one step ahead).
  Vec<3> p_ref = Vec<3>::Zero();
  Mat<3, 3> R_ref = Mat<3, 3>::Identity();
  Vec<3> v_ref = Vec<3>::Zero();                     ///< world linear velocity of the base origin
  Vec<3> w_ref = Vec<3>::Zero();                     ///< world angular velocity
  Vec<6> a_ff = Vec<6>::Zero();                      ///< feed-forward [linear; angular] world acceleration
  Vec<3 * kNf> f_ref = Vec<3 * kNf>::Zero();         ///< MPC contact forces (world), foot after foot
  // Swing-foot references (world), used for feet not in contact.
  std::array<Vec<3>, kNf> foot_p_ref{};
  std::array<Vec<3>, kNf> foot_v_ref{};
  std::array<Vec<3>, kNf> foot_a_ref{};
};

/// \brief One WBC cycle's result. On a failed solve the torques are zero (dfki-quad's behaviour) and
/// `info.status` says why.
template <class Robot>
struct WbcOutput {
  using Dyn = FloatingBaseDynamics<Robot>;
  typename Dyn::VecV nudot = Dyn::VecV::Zero();      ///< generalised acceleration
  typename Dyn::VecJ tau = Dyn::VecJ::Zero();        ///< joint torques
  Vec<3 * Dyn::kNf> f = Vec<3 * Dyn::kNf>::Zero();   ///< contact forces (world); exactly zero for swing feet
  SolveInfo info;                                    ///< the QP solver's report
  double build_time_s = 0.0;                         ///< dynamics + QP assembly
  double solve_time_s = 0.0;                         ///< QP solve (wall time around solve())
  [[nodiscard]] bool ok() const noexcept { return info.ok(); }
};

namespace detail {

/// Dynamics terms and task costs shared by ReducedTsid and FullTsid. `fcol` is the first force column.
template <class Robot>
class TsidTerms {
 public:
  using Dyn = FloatingBaseDynamics<Robot>;
  static constexpr int kNv = Dyn::kNv, kNj = Dyn::kNj, kNf = Dyn::kNf;

  /// Runs kinematics and dynamics at the input state.
  void update(const WbcInput<Robot>& in) noexcept {
    dyn_.update(in.p, in.R, in.qj, in.nu);
    dyn_.compute_mass_matrix();
    dyn_.compute_bias_forces();
    for (int k = 0; k < kNf; ++k) {
      J_[k] = dyn_.foot_jacobian(k);
      jdnu_[k] = dyn_.foot_jdot_nu(k);
    }
  }

  /// Adds every task's cost (Gauss-Newton form) to H and g, which must be zero on entry.
  template <class Qp>
  void add_costs(Qp& qp, int fcol, const WbcSettings& s, const WbcInput<Robot>& in) const noexcept {
    const Mat<3, 3>& R = in.R;
    // Body pose: the base's world acceleration is [R vdot_B + R (w_B x v_B); R wdot_B].
    const Vec<3> v_w = R * in.nu.template head<3>();
    const Vec<3> w_w = R * in.nu.template segment<3>(3);
    const Eigen::AngleAxisd err_rot(Mat<3, 3>(R.transpose() * in.R_ref));
    Vec<6> e, de;
    e << in.p_ref - in.p, R * (err_rot.angle() * err_rot.axis());
    de << in.v_ref - v_w, in.w_ref - w_w;
    Vec<6> y = s.body_kp.cwiseProduct(e) + s.body_kd.cwiseProduct(de) + in.a_ff;
    y.template head<3>() -= R * in.nu.template segment<3>(3).cross(in.nu.template head<3>());
    const Vec<6> w2 = s.body_weight.cwiseAbs2();
    Mat<6, 6> Jb = Mat<6, 6>::Zero();
    Jb.template topLeftCorner<3, 3>() = R;
    Jb.template bottomRightCorner<3, 3>() = R;
    qp.H.template block<6, 6>(0, 0).noalias() += Jb.transpose() * w2.asDiagonal() * Jb;
    qp.g.template head<6>().noalias() -= Jb.transpose() * w2.cwiseProduct(y);
    const Vec<3> wf2 = s.force_weight.cwiseAbs2();
    const Vec<3> ws2 = s.swing_weight.cwiseAbs2();
    for (int k = 0; k < kNf; ++k) {
      if (in.contact[k]) {
        const int c = fcol + 3 * k;
        for (int i = 0; i < 3; ++i) {
          qp.H(c + i, c + i) += wf2[i];
          qp.g[c + i] -= wf2[i] * in.f_ref[3 * k + i];
        }
      } else {
        const Vec<3> y_sw = in.foot_a_ref[k] + s.swing_kp.cwiseProduct(in.foot_p_ref[k] - dyn_.foot_position(k)) +
                             s.swing_kd.cwiseProduct(in.foot_v_ref[k] - J_[k] * in.nu) - jdnu_[k];
        qp.H.template topLeftCorner<kNv, kNv>().noalias() += J_[k].transpose() * ws2.asDiagonal() * J_[k];
        qp.g.template head<kNv>().noalias() -= J_[k].transpose() * ws2.cwiseProduct(y_sw);
      }
    }
  }

  /// Contact rows: stance feet J nudot = -Jdot nu; swing feet f_k = 0 (keeps the equalities independent).
  template <class Qp>
  void contact_rows(Qp& qp, int row, int fcol, const WbcInput<Robot>& in) const noexcept {
    for (int k = 0; k < kNf; ++k) {
      const int r = row + 3 * k;
      if (in.contact[k]) {
        qp.A.template block<3, kNv>(r, 0) = J_[k];
        qp.b.template segment<3>(r) = -jdnu_[k];
      } else {
        qp.A.template block<3, 3>(r, fcol + 3 * k).setIdentity();
        qp.b.template segment<3>(r).setZero();
      }
    }
  }

  /// Friction pyramid (4 rows per foot, world z normal) for stance feet; swing feet get empty rows.
  template <class Qp>
  void friction_rows(Qp& qp, int row, int fcol, double mu, const WbcInput<Robot>& in) const noexcept {
    for (int k = 0; k < kNf; ++k) {
      const int r = row + 4 * k, c = fcol + 3 * k;
      if (!in.contact[k]) {
        qp.lg.template segment<4>(r).setConstant(-kInf);
        qp.ug.template segment<4>(r).setConstant(kInf);
        continue;
      }
      for (int t = 0; t < 2; ++t) {  // tangential direction x, then y
        qp.C(r + 2 * t, c + t) = 1.0;  // f_t - mu f_z <= 0
        qp.C(r + 2 * t, c + 2) = -mu;
        qp.lg[r + 2 * t] = -kInf;
        qp.ug[r + 2 * t] = 0.0;
        qp.C(r + 2 * t + 1, c + t) = 1.0;  // f_t + mu f_z >= 0
        qp.C(r + 2 * t + 1, c + 2) = mu;
        qp.lg[r + 2 * t + 1] = 0.0;
        qp.ug[r + 2 * t + 1] = kInf;
      }
    }
  }

  /// Sum over stance feet of J_k^T in the columns of the forces: writes -J_k^T into block (row0, fcol).
  template <class Block>
  void minus_contact_jacobians_transposed(Block&& blk, int rows_from, const WbcInput<Robot>& in) const noexcept {
    for (int k = 0; k < kNf; ++k)
      if (in.contact[k]) blk.template middleCols<3>(3 * k) = -J_[k].transpose().middleRows(rows_from, blk.rows());
  }

  [[nodiscard]] const Dyn& dynamics() const noexcept { return dyn_; }
  [[nodiscard]] const Mat<3, kNv>& jacobian(int k) const noexcept { return J_[k]; }

 private:
  Dyn dyn_;
  std::array<Mat<3, kNv>, kNf> J_;
  std::array<Vec<3>, kNf> jdnu_;
};

/// Variable box: the physical bounds are set by the caller; this sets the rest to +-b (or none).
template <class Qp>
void set_variable_box(Qp& qp, double b) noexcept {
  const double v = (b > 0.0 && b < kInfBound) ? b : kInf;
  qp.lb.setConstant(-v);
  qp.ub.setConstant(v);
}

/// State and calls both TSID forms share: the QP, its solver and solution, the timed build start and solve,
/// the constructor and step(). `Derived` (ReducedTsid, FullTsid) supplies build(in) and solve(ws).
template <class Derived, class Robot, class Qp, class QpSolverT>
class TsidBase {
 public:
  using Dyn = FloatingBaseDynamics<Robot>;
  static constexpr int kNv = Dyn::kNv, kNj = Dyn::kNj, kNf = Dyn::kNf;
  static constexpr int kNx = Qp::kNv, kNeq = Qp::kNeq, kNin = Qp::kNin;  ///< QP variables, equality, inequality rows
  using Problem = Qp;
  using QpSolverType = QpSolverT;
  using Solution = typename QpSolverType::Solution;
  using SolverSettings = typename QpSolverType::Settings;
  using Input = WbcInput<Robot>;
  using Output = WbcOutput<Robot>;
  static_assert(QpSolver<QpSolverType>, "Solver<DenseQp<...>> does not meet the legqp::QpSolver contract");

  /// A negative `settings.regularization` means the form's kDefaultRegularization.
  explicit TsidBase(const WbcSettings& settings = {}, const SolverSettings& solver_settings = {})
      : settings_(settings), solver_(Qp::kNv, Qp::kNeq, Qp::kNin, solver_settings) {}

  /// One cycle: build the QP at the input and solve it. Returns the output (also in output()).
  const Output& step(const Input& in, WarmStart ws = WarmStart::kNone) noexcept {
    Derived& self = static_cast<Derived&>(*this);
    self.build(in);
    return self.solve(ws);
  }

  [[nodiscard]] const Output& output() const noexcept { return out_; }
  [[nodiscard]] const Problem& qp() const noexcept { return qp_; }
  [[nodiscard]] const Solution& solution() const noexcept { return sol_; }
  [[nodiscard]] QpSolverType& solver() noexcept { return solver_; }
  [[nodiscard]] WbcSettings& settings() noexcept { return settings_; }
  /// The dynamics at the last built state.
  [[nodiscard]] const Dyn& dynamics() const noexcept { return terms_.dynamics(); }

 protected:
  /// Dynamics at the input, QP cleared, task costs and eps I (eps < 0 in the settings: default_eps).
  void start_build(const Input& in, int fcol, double default_eps) noexcept {
    build_clock_.restart();
    terms_.update(in);
    qp_.H.setZero();
    qp_.g.setZero();
    qp_.A.setZero();
    qp_.C.setZero();
    terms_.add_costs(qp_, fcol, settings_, in);
    qp_.H.diagonal().array() += settings_.regularization < 0.0 ? default_eps : settings_.regularization;
    contact_ = in.contact;
  }

  /// Cost normalisation and equality penalty (WbcSettings), once A and b are complete; stops the build clock.
  void finish_build() noexcept {
    if (settings_.normalize_cost) {
      const double wb = settings_.body_weight.cwiseAbs().maxCoeff();
      if (wb > 0.0) {
        const double c = 1.0 / (wb * wb);
        qp_.H *= c;
        qp_.g *= c;
      }
    }
    if (settings_.equality_penalty > 0.0) {
      qp_.H.noalias() += settings_.equality_penalty * (qp_.A.transpose() * qp_.A);
      qp_.g.noalias() -= settings_.equality_penalty * (qp_.A.transpose() * qp_.b);
    }
    out_.build_time_s = build_clock_.elapsed();
  }

  /// Timed solve; fills nudot and f (swing feet exactly zero). False, with zero outputs, when the point is not
  /// usable (solved, or solved to the solver's own test only).
  bool solve_qp(WarmStart ws, int fcol) noexcept {
    Stopwatch sw;
    out_.info = solver_.solve(qp_, sol_, ws);
    out_.solve_time_s = sw.elapsed();
    if (!out_.info.usable()) {
      out_.nudot.setZero();
      out_.tau.setZero();
      out_.f.setZero();
      return false;
    }
    out_.nudot = sol_.x.template head<kNv>();
    out_.f = sol_.x.template segment<3 * kNf>(fcol);
    for (int k = 0; k < kNf; ++k)
      if (!contact_[k]) out_.f.template segment<3>(3 * k).setZero();
    return true;
  }

  WbcSettings settings_;
  TsidTerms<Robot> terms_;
  Problem qp_;
  Solution sol_;
  QpSolverType solver_;
  std::array<bool, kNf> contact_{};
  Output out_;
  Stopwatch build_clock_;
};

}  // namespace detail
}  // namespace legqp
