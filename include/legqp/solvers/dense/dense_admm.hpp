#pragma once
/// \file dense_admm.hpp
/// \brief OSQP-class ADMM on a DenseQp, with the x-update from a cached Cholesky factorisation of the reduced
/// KKT matrix P + sigma I + A' diag(rho) A (A = [equality rows; inequality rows; variable bounds]).

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <type_traits>

#include "legqp/core/numeric.hpp"
#include "legqp/core/solver.hpp"
#include "legqp/core/status.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/kernels/cholesky.hpp"
#include "legqp/core/timer.hpp"
#include "legqp/qp/dense_qp.hpp"
#include "legqp/solvers/dense/detail/dense_input.hpp"
#include "legqp/solvers/admm/admm_common.hpp"
#include "legqp/solvers/admm/admm_polish.hpp"
#include "legqp/solvers/admm/admm_termination.hpp"
#include "legqp/solvers/admm_settings.hpp"

namespace legqp {

template <class Qp>
class DenseAdmm;

/// \brief OSQP's ADMM on `DenseQp<NV, NEQ, NIN>` (any size may be Dynamic; the storage is then allocated once in
/// the constructor).
///
/// Rows are [A (l = u = b); C (lg, ug); identity (lb, ub)]. The reduced KKT matrix is factorised once per rho and
/// reused over iterations and over solves while H, A, C, the row classes and rho are unchanged
/// (`SolveInfo::factorizations` counts refactorisations). Ruiz scaling, adaptive rho, termination every
/// `check_termination` iterations (with OSQP 1.x's duality-gap test, `check_dualgap`), infeasibility certificates
/// and the polish are OSQP's, the termination folds and the polish written once for both ADMM solvers
/// (admm/admm_termination.hpp, admm/admm_polish.hpp); the polish uses a second, preallocated factorisation so the
/// cached one survives. Multipliers: y = A-row multipliers as they are, lam_u = max(y, 0), lam_l = max(-y, 0) for
/// inequality rows and bounds.
///
/// \par Allocation
/// in the constructor only.
template <int NV, int NEQ, int NIN>
class DenseAdmm<DenseQp<NV, NEQ, NIN>> : public detail::admm::SolverState {
 public:
  using Problem = DenseQp<NV, NEQ, NIN>;
  using Solution = DenseSolution<NV, NEQ, NIN>;
  using Settings = AdmmSettings;

 private:
  static constexpr int NG = (NEQ == Dynamic || NIN == Dynamic) ? Dynamic : NEQ + NIN;  // general rows
  static constexpr int NM = (NG == Dynamic || NV == Dynamic) ? Dynamic : NG + NV;      // all rows
  static constexpr bool kHasRows = NG != 0;

 public:
  explicit DenseAdmm(int nv = (NV == Dynamic ? 0 : NV), int neq = (NEQ == Dynamic ? 0 : NEQ),
                     int nin = (NIN == Dynamic ? 0 : NIN), const AdmmSettings& settings = {})
      : detail::admm::SolverState(settings),
        n_(nv),
        neq_(neq),
        nin_(nin),
        mg_(neq + nin),
        m_(neq + nin + nv),
        llt_(nv),
        llt_pol_(nv),
        ldlt_(nv),
        kkt_ws_(nv, neq, nin) {
    allocate(H0_, n_, n_);
    allocate(A0_, neq_, n_);
    allocate(C0_, nin_, n_);
    allocate(P_, n_, n_);
    allocate(K_, n_, n_);
    allocate(G_, mg_, n_);
    allocate(W_, mg_, n_);
    for (auto* v : {&d_, &q_, &x_, &x_prev_, &xt_, &gx_, &tn_, &tn2_}) allocate(*v, n_);
    for (auto* v : {&e_, &lo_, &hi_, &rho_v_, &z_, &z_prev_, &y_, &y_prev_, &cx_, &dy_, &tm_, &target_, &rho_p_})
      allocate(*v, m_);
    allocate(colnorm_, n_);
    allocate(rownorm_, m_);
    allocate(kind_, m_);
    allocate(act_, m_);
    allocate(ruiz_box_, n_);
  }

  /// Solves `qp` (sizes as given to the constructor). Warm starts as for OcpAdmm: kPrimal takes sol.x,
  /// kPrimalDual also its multipliers, both keep the adapted rho.
  SolveInfo solve(const Problem& qp, Solution& sol, WarmStart ws = WarmStart::kNone) noexcept {
    return detail::admm::Driver::solve(*this, qp, sol, ws);
  }

 private:
  friend struct detail::admm::Driver;
  friend struct detail::admm::Polish;

  // ---- setup ----------------------------------------------------------------------------------------------

  bool inputs_ok(const Problem& qp, const Solution& sol) const noexcept {
    return detail::dense_input_ok(qp, sol, n_, neq_, nin_);
  }
  bool matrices_changed(const Problem& qp) const noexcept { return qp.H != H0_ || qp.A != A0_ || qp.C != C0_; }
  void copy_matrices(const Problem& qp) noexcept {
    H0_ = qp.H;
    A0_ = qp.A;
    C0_ = qp.C;
  }
  double objective_of(const Problem& qp, const Solution& sol) const noexcept { return objective(qp, sol.x); }
  KktResidual kkt_of(const Problem& qp, const Solution& sol) noexcept { return kkt_residual(qp, sol, kkt_ws_); }

  bool convex() noexcept {
    if (n_ == 0) return true;
    return detail::semidefinite_ldlt(ldlt_, H0_, n_, 1e-9 * (1.0 + H0_.cwiseAbs().maxCoeff()));
  }

  // Entry (r, j) of the unscaled general rows [A; C].
  double g0(int r, int j) const noexcept { return r < neq_ ? A0_(r, j) : C0_(r - neq_, j); }

  // OSQP's modified Ruiz equilibration of [[H, A'], [A, 0]] and cost scaling. Bound rows take part where they had
  // a finite side at setup (rows without one are not rows of OSQP's A).
  void ruiz(const Problem& qp) noexcept {
    c_ = 1.0;
    d_.setOnes();
    e_.setOnes();
    for (int j = 0; j < n_; ++j) ruiz_box_[j] = (finite_lower(qp.lb[j]) || finite_upper(qp.ub[j])) ? 1 : 0;
    for (int it = 0; it < settings_.scaling; ++it) {
      colnorm_.setZero();
      rownorm_.setZero();
      for (int j = 0; j < n_; ++j) {
        for (int i = 0; i < n_; ++i) colnorm_[j] = std::max(colnorm_[j], std::abs(c_ * d_[i] * H0_(i, j) * d_[j]));
        for (int r = 0; r < mg_; ++r) {
          const double v = std::abs(e_[r] * g0(r, j) * d_[j]);
          colnorm_[j] = std::max(colnorm_[j], v);
          rownorm_[r] = std::max(rownorm_[r], v);
        }
        if (ruiz_box_[j]) {
          const double v = e_[mg_ + j] * d_[j];
          colnorm_[j] = std::max(colnorm_[j], v);
          rownorm_[mg_ + j] = v;
        }
      }
      for (int j = 0; j < n_; ++j) d_[j] /= std::sqrt(ruiz_limit(colnorm_[j]));
      for (int r = 0; r < m_; ++r) e_[r] /= std::sqrt(ruiz_limit(rownorm_[r]));
      double sum = 0.0, qn = 0.0;
      for (int j = 0; j < n_; ++j) {
        double cn = 0.0;
        for (int i = 0; i < n_; ++i) cn = std::max(cn, std::abs(c_ * d_[i] * H0_(i, j) * d_[j]));
        sum += cn;
        qn = std::max(qn, std::abs(c_ * d_[j] * qp.g[j]));
      }
      const double mean = n_ > 0 ? sum / n_ : 1.0;
      c_ /= ruiz_limit(std::max(mean, ruiz_limit(qn)));
    }
  }

  void scale_matrices() noexcept {
    for (int j = 0; j < n_; ++j) {
      for (int i = 0; i < n_; ++i) P_(i, j) = c_ * d_[i] * H0_(i, j) * d_[j];
      for (int r = 0; r < mg_; ++r) G_(r, j) = e_[r] * g0(r, j) * d_[j];
    }
  }

  // Gradient and bounds in the scaled problem; row classes. True when a class changed.
  bool scale_vectors(const Problem& qp) noexcept {
    bool changed = !kinds_valid_;
    for (int j = 0; j < n_; ++j) q_[j] = c_ * d_[j] * qp.g[j];
    for (int r = 0; r < m_; ++r) {
      double l, u;
      if (r < neq_) {
        l = u = qp.b[r];
      } else if (r < mg_) {
        l = qp.lg[r - neq_];
        u = qp.ug[r - neq_];
      } else {
        l = qp.lb[r - mg_];
        u = qp.ub[r - mg_];
      }
      lo_[r] = detail::admm::scaled_lower(l, e_[r]);
      hi_[r] = detail::admm::scaled_upper(u, e_[r]);
      const int kd = static_cast<int>(detail::admm::classify_row(lo_[r], hi_[r]));
      changed = changed || kd != kind_[r];
      kind_[r] = kd;
    }
    return changed;
  }

  detail::admm::RowKind kind(int r) const noexcept { return static_cast<detail::admm::RowKind>(kind_[r]); }

  void set_rho_vector() noexcept {
    for (int r = 0; r < m_; ++r) rho_v_[r] = detail::admm::row_rho(kind(r), rho_, settings_);
    kinds_valid_ = true;
  }

  // ---- factorisation --------------------------------------------------------------------------------------

  // K = P + sigma I + G' diag(w_g) G + diag(w_box .* d.^2 .* e_box.^2) into the given factor.
  template <class Wt>
  bool factorize(detail::BlockedCholesky<NV>& llt, const Wt& wt, double sigma) noexcept {
    if (n_ == 0) return true;
    for (int r = 0; r < mg_; ++r) W_.row(r) = wt[r] * G_.row(r);
    K_ = P_;
    if constexpr (kHasRows)  // coefficient-wise product: no blocking workspace to allocate
      if (mg_ > 0) K_.noalias() += G_.transpose().lazyProduct(W_);
    for (int j = 0; j < n_; ++j) {
      const double a = e_[mg_ + j] * d_[j];
      K_(j, j) += sigma + wt[mg_ + j] * a * a;
    }
    // (A successful LLT has positive pivots: with a finite factor, the old test of its smallest diagonal entry.)
    return llt.factor(K_) == detail::CholResult::kOk;
  }

  bool refactor(SolveInfo& info) noexcept {
    ++info.factorizations;
    factor_valid_ = factorize(llt_, rho_v_, settings_.sigma);
    rho_fact_ = rho_;
    sigma_fact_ = settings_.sigma;
    return factor_valid_;
  }

  // ---- rows -----------------------------------------------------------------------------------------------

  // out = scaled rows at v.
  template <class V, class O>
  void rows_apply(const V& v, O& out) const noexcept {
    if constexpr (kHasRows)
      if (mg_ > 0) out.head(mg_).noalias() = G_ * v;
    for (int j = 0; j < n_; ++j) out[mg_ + j] = e_[mg_ + j] * d_[j] * v[j];
  }

  // g += rows' v (v a plain vector of size m, so that the product needs no temporary).
  template <class V, class Gv>
  void rows_apply_t(const V& v, Gv& g) const noexcept {
    if constexpr (kHasRows)
      if (mg_ > 0) g.noalias() += G_.transpose() * v.head(mg_);
    for (int j = 0; j < n_; ++j) g[j] += e_[mg_ + j] * d_[j] * v[mg_ + j];
  }

  // ---- iterations -----------------------------------------------------------------------------------------

  void initialise(const Solution& sol, WarmStart ws) noexcept {
    if (ws == WarmStart::kNone) {
      x_.setZero();
      z_.setZero();
      y_.setZero();
      return;
    }
    x_ = sol.x.cwiseQuotient(d_);
    rows_apply(x_, z_);
    y_.setZero();
    if (ws == WarmStart::kPrimalDual) {
      for (int r = 0; r < neq_; ++r) y_[r] = sol.y[r];
      for (int r = 0; r < nin_; ++r) y_[neq_ + r] = sol.lam_ug[r] - sol.lam_lg[r];
      for (int j = 0; j < n_; ++j) y_[mg_ + j] = sol.lam_ub[j] - sol.lam_lb[j];
      for (int r = 0; r < m_; ++r) y_[r] = c_ * y_[r] / e_[r];
    }
  }

  // The iterate into the *_prev vectors (the over-relaxation, the dual certificate, the polish's rollback).
  void keep_previous() noexcept {
    x_prev_ = x_;
    z_prev_ = z_;
    y_prev_ = y_;
  }

  void admm_iteration() noexcept {
    const double alpha = settings_.alpha, sigma = settings_.sigma;
    keep_previous();
    xt_ = sigma * x_prev_ - q_;
    tm_ = rho_v_.cwiseProduct(z_prev_) - y_;
    rows_apply_t(tm_, xt_);
    if (n_ > 0) llt_.solve_in_place(xt_);
    rows_apply(xt_, cx_);
    x_ = alpha * xt_ + (1.0 - alpha) * x_prev_;
    for (int r = 0; r < m_; ++r)
      detail::admm::project_row(alpha, cx_[r], z_prev_[r], rho_v_[r], lo_[r], hi_[r], z_[r], y_[r], dy_[r]);
  }

  // Residuals of (x, z, y) with the duality gap; leaves the scaled stationarity vector in gx_.
  detail::admm::Residuals residuals() noexcept {
    detail::admm::Residuals r;
    rows_apply(x_, cx_);
    for (int i = 0; i < m_; ++i) detail::admm::fold_primal_row(r, cx_[i], z_[i], e_[i]);
    if (n_ > 0) tn_.noalias() = P_ * x_;
    tn2_.setZero();
    rows_apply_t(y_, tn2_);
    detail::admm::DualNorms norms;
    double gap = 0.0, wpw = 0.0, qw = 0.0;
    for (int j = 0; j < n_; ++j) {
      const double s = 1.0 / (c_ * d_[j]);
      gx_[j] = tn_[j] + q_[j] + tn2_[j];
      r.sdual = std::max(r.sdual, std::abs(gx_[j]));
      r.dual = std::max(r.dual, std::abs(gx_[j]) * s);
      norms.fold(tn_[j], tn2_[j], q_[j], s);
      gap += gx_[j] * x_[j];
      wpw += tn_[j] * x_[j];
      qw += q_[j] * x_[j];
    }
    norms.finish(r);
    for (int i = 0; i < m_; ++i) gap += y_[i] * (z_[i] - cx_[i]);  // gap = r'x + y'(z - G x)
    detail::admm::set_duality_gap(r, gap, wpw, qw, c_);
    return r;
  }

  bool primal_infeasible() noexcept {
    detail::admm::PrimalCertificate cert(settings_.eps_prim_inf);
    for (int r = 0; r < m_; ++r) tm_[r] = cert.row(dy_[r], lo_[r], hi_[r], e_[r]);
    if (cert.vanished()) return false;
    tn_.setZero();
    rows_apply_t(tm_, tn_);
    double res = 0.0;
    for (int j = 0; j < n_; ++j) res = std::max(res, std::abs(tn_[j]) / d_[j]);
    return cert.holds(res);
  }

  bool dual_infeasible() noexcept {
    detail::admm::DualCertificate cert(settings_.eps_dual_inf);
    tn2_ = x_ - x_prev_;
    for (int j = 0; j < n_; ++j) cert.variable(tn2_[j], d_[j]);
    if (cert.vanished()) return false;
    if (n_ > 0) tn_.noalias() = P_ * tn2_;
    double pdx = 0.0;
    for (int j = 0; j < n_; ++j) pdx = std::max(pdx, std::abs(tn_[j]) / d_[j]);
    if (!cert.cost_ok(q_.dot(tn2_), pdx, c_)) return false;
    rows_apply(tn2_, tm_);
    for (int r = 0; r < m_; ++r)
      if (!detail::admm::in_recession_cone(tm_[r] / e_[r], lo_[r], hi_[r], cert.tol())) return false;
    return true;
  }

  // ---- polish: the shared admm::Polish with the dense Cholesky ------------------------------------------------

  void polish(SolveInfo& info, detail::admm::Residuals& res) noexcept {
    if (detail::admm::Polish::run(*this, settings_, info, res)) polished_ = true;
  }

  template <class F>
  void polish_rows(F&& f) noexcept {
    for (int r = 0; r < m_; ++r)
      f(detail::admm::PolishRow{kind(r), lo_[r], hi_[r], cx_[r], z_[r], y_[r], act_[r], target_[r], rho_p_[r]});
  }
  void polish_rows_at_point() noexcept { rows_apply(x_, cx_); }
  void polish_keep() noexcept { keep_previous(); }
  bool polish_factorize() noexcept { return factorize(llt_pol_, rho_p_, settings_.delta); }

  // (P + delta I + A_a' A_a / delta) x = -q + delta x_admm + A_a' target / delta: the proximal term is centred at
  // the ADMM point, not at 0, so directions that neither P nor the active rows fix (degenerate LPs such as
  // QAFIRO) stay where ADMM put them instead of being pulled to 0 across inactive rows.
  void polish_solve() noexcept {
    tm_ = rho_p_.cwiseProduct(target_);
    x_ = settings_.delta * x_prev_ - q_;
    rows_apply_t(tm_, x_);
    if (n_ > 0) llt_pol_.solve_in_place(x_);
    rows_apply(x_, cx_);
    y_ = rho_p_.cwiseProduct(cx_ - target_);
  }

  // The exact residual's inf-norm: -r1 = P x + q + A' y in tn_, r2 = target - A x (active rows) in tm_; leaves
  // the correction's right-hand side r1 + A_a' r2 / delta in xt_.
  double polish_residual() noexcept {
    if (n_ > 0) tn_.noalias() = P_ * x_;
    tn_ += q_;
    rows_apply_t(y_, tn_);
    rows_apply(x_, cx_);
    tm_ = target_ - cx_;
    double r = 0.0;
    for (int j = 0; j < n_; ++j) r = std::max(r, std::abs(tn_[j]));
    for (int i = 0; i < m_; ++i)
      if (act_[i] != 0) r = std::max(r, std::abs(tm_[i]));
    z_ = rho_p_.cwiseProduct(tm_);  // z_ as scratch (the candidate sets it, a rollback restores it)
    xt_ = -tn_;
    rows_apply_t(z_, xt_);
    return r;
  }
  void polish_refine() noexcept {
    if (n_ > 0) llt_pol_.solve_in_place(xt_);
    x_ += xt_;
    rows_apply(xt_, cx_);
    y_ += rho_p_.cwiseProduct(cx_ - tm_);
  }
  void polish_finish() noexcept {}  // the dense solves change nothing that needs resetting
  void polish_restore() noexcept {
    x_ = x_prev_;
    z_ = z_prev_;
    y_ = y_prev_;
  }
  bool polish_finite() const noexcept { return legqp::all_finite(x_) && legqp::all_finite(y_); }

  void write_solution(Solution& sol) const noexcept {
    for (int j = 0; j < n_; ++j) sol.x[j] = d_[j] * x_[j];
    for (int r = 0; r < m_; ++r) {
      const double yi = e_[r] * y_[r] / c_;
      if (r < neq_) {
        sol.y[r] = yi;
      } else if (r < mg_) {
        sol.lam_ug[r - neq_] = std::max(yi, 0.0);
        sol.lam_lg[r - neq_] = std::max(-yi, 0.0);
      } else {
        sol.lam_ub[r - mg_] = std::max(yi, 0.0);
        sol.lam_lb[r - mg_] = std::max(-yi, 0.0);
      }
    }
  }

  int n_, neq_, nin_, mg_, m_;
  BigMat<NV, NV> H0_, P_, K_;
  BigMat<NEQ, NV> A0_;
  BigMat<NIN, NV> C0_;
  BigMat<NG, NV> G_, W_;
  detail::BlockedCholesky<NV> llt_, llt_pol_;
  Eigen::LDLT<BigMat<NV, NV>> ldlt_;
  DenseKktWorkspace<NV, NEQ, NIN> kkt_ws_;
  BigVec<NV> d_, q_, x_, x_prev_, xt_, gx_, tn_, tn2_, colnorm_;
  BigVec<NM> e_, lo_, hi_, rho_v_, z_, z_prev_, y_, y_prev_, cx_, dy_, tm_, target_, rho_p_, rownorm_;
  BigIntVec<NM> kind_, act_;
  BigIntVec<NV> ruiz_box_;
  double c_ = 1.0;
};

/// DenseAdmm takes dense problems (fully condensed MPC, WBC).
template <>
struct solver_traits<DenseAdmm> {
  static constexpr bool accepts_ocp = false;
  static constexpr bool accepts_dense = true;
};

}  // namespace legqp
