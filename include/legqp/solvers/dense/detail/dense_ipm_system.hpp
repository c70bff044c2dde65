#pragma once
/// \file dense_ipm_system.hpp
/// \brief DenseIpm's state and its operations on it: the structure analysis (fixed variables, dropped rows,
/// masked sides), the iterate with its cold and warm starts, the residuals (mapped to the caller's units when the
/// data are equilibrated), the Newton system M = H + reg + Gamma_b + C' Gamma_g C with the equalities' Schur
/// complement and its iterative refinement, the ratio test, the infeasibility certificates and the solution.
/// DenseIpm (dense_ipm.hpp) runs the method on it.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <optional>

#include "legqp/core/numeric.hpp"
#include "legqp/core/solver.hpp"
#include "legqp/core/status.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/core/timer.hpp"
#include "legqp/qp/dense_qp.hpp"
#include "legqp/qp/equilibration.hpp"
#include "legqp/qp/kkt.hpp"
#include "legqp/solvers/ipm/ipm_core.hpp"
#include "legqp/solvers/ipm_settings.hpp"

namespace legqp::detail {

/// \brief The state of a DenseIpm solve on `DenseQp<NV, NEQ, NIN>` and the steps of the method on it (see
/// dense_ipm_system.hpp's file comment). Storage is sized once, in the constructor.
template <class Qp>
class DenseIpmSystem {
 protected:
  using Problem = Qp;
  static constexpr int NV = Qp::kNv, NEQ = Qp::kNeq, NIN = Qp::kNin;
  using Solution = DenseSolution<NV, NEQ, NIN>;

  DenseIpmSystem(int nv, int neq, int nin, const IpmSettings& s)
      : settings_(s), nv_(size_or(NV, nv)), neq_(size_or(NEQ, neq)), nin_(size_or(NIN, nin)),
        kkt_ws_(nv_, neq_, nin_), equil_(nv_, neq_, nin_), ssol_(nv_, neq_, nin_) {
    nh_ = nv_ + nin_;
    allocate(x_, nv_);
    allocate(dx_, nv_);
    allocate(rg_, nv_);
    allocate(gt_, nv_);
    allocate(tmp_, nv_);
    allocate(gtil_, nv_);
    allocate(sx_, nv_);
    allocate(sy_, neq_);
    allocate(rho_e_, neq_);
    allocate(fixed_, nv_);
    allocate(xfix_, nv_);
    allocate(y_, neq_);
    allocate(dy_, neq_);
    allocate(re_, neq_);
    allocate(etmp_, neq_);
    allocate(M_, nv_, nv_);
    allocate(Z_, nv_, neq_);
    allocate(Sc_, neq_, neq_);
    allocate(v_, nh_);
    allocate(gam_h_, nh_);
    allocate(yh_, nh_);
    allocate(lo_, nh_);
    allocate(up_, nh_);
    for (auto* p : {&t_, &lam_, &mask_, &rd_, &rm_, &dt_, &dlam_, &corr_}) allocate(*p, 2 * nh_);
  }

  // A size fixed at 0 makes A (0 x NV), Z_ (NV x 0) or C (0 x NV) zero-size fixed Eigen types, whose row(),
  // col() and operator[] are ill-formed static asserts even where the loop around them never runs: the code
  // that takes rows or columns of them sits behind `if constexpr` on these (Dynamic sizes keep the runtime test).
  static constexpr bool kHasEq = NEQ != 0, kHasIneq = NIN != 0;
  static constexpr int NH = (NV == Dynamic || NIN == Dynamic) ? Dynamic : NV + NIN;
  static constexpr int NC = NH == Dynamic ? Dynamic : 2 * NH;

  void bounds_of(const Problem& qp, int i, double& lo, double& up) const noexcept {
    if (i < nv_) {
      lo = qp.lb[i];
      up = qp.ub[i];
    } else {
      lo = qp.lg[i - nv_];
      up = qp.ug[i - nv_];
    }
  }

  bool analyse(const Problem& qp) noexcept {
    bool feasible = true;
    for (int j = 0; j < nv_; ++j) {
      const double l = qp.lb[j], u = qp.ub[j];
      const bool fx = finite_lower(l) && finite_upper(u) && u - l <= 1e-12 * (1.0 + std::abs(l));
      fixed_[j] = fx ? 1.0 : 0.0;
      xfix_[j] = fx ? 0.5 * (l + u) : 0.0;
    }
    num_sides_ = 0;
    for (int i = 0; i < nh_; ++i) {
      double lo, up;
      bounds_of(qp, i, lo, up);
      lo_[i] = lo;
      up_[i] = up;
      bool drop = false;
      double val = 0.0;
      if (i < nv_) {
        drop = fixed_[i] != 0.0;
        val = xfix_[i];
      } else if constexpr (kHasIneq) {
        const int r = i - nv_;
        drop = true;
        for (int j = 0; j < nv_ && drop; ++j) drop = qp.C(r, j) == 0.0 || fixed_[j] != 0.0;
        if (drop) val = qp.C.row(r).dot(xfix_);
      }
      if (drop) {
        const double tol = 1e-9 * (1.0 + std::abs(val));
        if ((finite_lower(lo) && val < lo - tol) || (finite_upper(up) && val > up + tol)) feasible = false;
        mask_[i] = mask_[nh_ + i] = 0.0;
      } else {
        mask_[i] = finite_lower(lo) ? 1.0 : 0.0;
        mask_[nh_ + i] = finite_upper(up) ? 1.0 : 0.0;
      }
    }
    for (int i = 0; i < 2 * nh_; ++i) num_sides_ += mask_[i] != 0.0 ? 1 : 0;
    // Data scales for the certificate tolerances.
    scale_rows_ = 1.0;
    if (nv_ > 0 && neq_ > 0) scale_rows_ += qp.A.cwiseAbs().maxCoeff();
    if (nv_ > 0 && nin_ > 0) scale_rows_ += qp.C.cwiseAbs().maxCoeff();
    scale_rhs_ = 1.0;
    for (int e = 0; e < neq_; ++e) scale_rhs_ = std::max(scale_rhs_, std::abs(qp.b[e]));
    for (int i = 0; i < 2 * nh_; ++i)
      if (mask_[i] != 0.0) scale_rhs_ = std::max(scale_rhs_, std::abs(i < nh_ ? lo_[i] : up_[i - nh_]));
    return feasible;
  }

  void set_point_zero() noexcept {
    x_ = xfix_;
    y_.setZero();
    lam_.setZero();
    t_.setOnes();
    dt_.setZero();
    dlam_.setZero();
  }

  void constraint_values(const Problem& qp, const BigVec<NV>& x) noexcept {
    v_.head(nv_) = x;
    if constexpr (kHasIneq) {
      if (nin_ > 0) v_.tail(nin_).noalias() = qp.C * x;
    }
  }

  // Boxes pushed inside by thr, slacks from the point, lam = mu0 / t (HPIPM's cold rule).
  void init_slacks(bool keep_dual, double tmin = 0.1) noexcept {
    const double thr = 0.1;
    for (int j = 0; j < nv_; ++j) {
      const bool hl = mask_[j] != 0.0, hu = mask_[nh_ + j] != 0.0;
      if (hl && hu && up_[j] - lo_[j] < 2.0 * thr) {
        x_[j] = 0.5 * (lo_[j] + up_[j]);
      } else {
        if (hl && x_[j] < lo_[j] + thr) x_[j] = lo_[j] + thr;
        if (hu && x_[j] > up_[j] - thr) x_[j] = up_[j] - thr;
      }
    }
    constraint_values(*qp_, x_);
    for (int i = 0; i < nh_; ++i) {
      init_side(mask_[i], t_[i], lam_[i], v_[i] - lo_[i], tmin, settings_.mu0, keep_dual);
      init_side(mask_[nh_ + i], t_[nh_ + i], lam_[nh_ + i], up_[i] - v_[i], tmin, settings_.mu0,
                        keep_dual);
    }
  }

  void load_warm(const Solution& sol, bool dual) noexcept {
    for (int j = 0; j < nv_; ++j) x_[j] = fixed_[j] != 0.0 ? xfix_[j] : sol.x[j];
    if (dual) {
      y_ = sol.y;
      lam_.head(nv_) = sol.lam_lb;
      lam_.segment(nv_, nin_) = sol.lam_lg;
      lam_.segment(nh_, nv_) = sol.lam_ub;
      lam_.tail(nin_) = sol.lam_ug;
    } else {
      y_.setZero();
    }
    if (!all_finite(x_) || !all_finite(y_) || !all_finite(lam_)) {
      x_ = xfix_;
      y_.setZero();
      lam_.setZero();
      dual = false;
    }
    if (!dual) {
      init_slacks(false);
      return;
    }
    // The previous solution is complementary to the tolerance: slacks and multipliers of its active sides sit at
    // ~1e-10, where the first Newton step of the new problem divides by them and the barrier terms span more than
    // the working precision. Pushing both to sqrt(tol_comp) (each pair then starts no more complementary than the
    // tolerance asks) keeps the step well defined and still starts next to the new solution.
    const double floor = std::max(settings_.warm_floor, std::sqrt(settings_.tol_comp));
    constraint_values(*qp_, x_);
    for (int i = 0; i < nh_; ++i) {
      init_side(mask_[i], t_[i], lam_[i], v_[i] - lo_[i], floor, 0.0, true);
      init_side(mask_[nh_ + i], t_[nh_ + i], lam_[nh_ + i], up_[i] - v_[i], floor, 0.0, true);
    }
  }

  double compute_residuals(const Problem& qp, bool with_ineq) noexcept {
    qp_ = &qp;
    rg_.noalias() = qp.H * x_;
    rg_ += qp.g;
    if (neq_ > 0) {
      rg_.noalias() += qp.A.transpose() * y_;
      re_.noalias() = qp.A * x_;
      re_ -= qp.b;
    }
    double ineq = 0.0, comp = 0.0, sum = 0.0;
    if (with_ineq) {
      constraint_values(qp, x_);
      for (int i = 0; i < nh_; ++i) {
        rd_[i] = mask_[i] != 0.0 ? v_[i] - lo_[i] - t_[i] : 0.0;
        rd_[nh_ + i] = mask_[nh_ + i] != 0.0 ? up_[i] - v_[i] - t_[nh_ + i] : 0.0;
        yh_[i] = lam_[nh_ + i] - lam_[i];
      }
      add_jt(qp, yh_, rg_);
      for (int i = 0; i < 2 * nh_; ++i) {
        if (mask_[i] == 0.0) continue;
        ineq = std::max(ineq, std::abs(rd_[i]) * side_unscale(i < nh_ ? i : i - nh_));
        const double c = lam_[i] * t_[i];
        comp = std::max(comp, c);
        sum += c;
      }
    } else {
      rd_.setZero();
    }
    for (int j = 0; j < nv_; ++j)
      if (fixed_[j] != 0.0) rg_[j] = 0.0;
    // The residuals of the problem as posed (the equilibration's diagonal maps), which the exit test reads.
    if (scaled_) {
      res_.stat = 0.0;
      for (int j = 0; j < nv_; ++j) res_.stat = std::max(res_.stat, std::abs(rg_[j]) / equil_.d()[j]);
      res_.stat /= equil_.c();
      res_.eq = 0.0;
      for (int e = 0; e < neq_; ++e) res_.eq = std::max(res_.eq, std::abs(re_[e]) / equil_.ea()[e]);
      comp /= equil_.c();
    } else {
      res_.stat = nv_ > 0 ? rg_.template lpNorm<Eigen::Infinity>() : 0.0;
      res_.eq = neq_ > 0 ? re_.template lpNorm<Eigen::Infinity>() : 0.0;
    }
    res_.ineq = ineq;
    res_.comp = comp;
    mu_ = num_sides_ > 0 ? sum / num_sides_ : 0.0;
    return mu_;
  }

  // Factor from a side's scaled residual to the original's: a variable bound's is d_j (x = D x~), a row's 1 / e_r.
  double side_unscale(int i) const noexcept {
    if (!scaled_) return 1.0;
    if (i < nv_) return equil_.d()[i];
    if constexpr (kHasIneq) return 1.0 / equil_.ec()[i - nv_];
    return 1.0;
  }

  // g += J' y for a row-space vector y (nh): boxes then C' y_g.
  template <class Y, class G>
  void add_jt(const Problem& qp, const Y& y, G& g) const noexcept {
    g += y.head(nv_);
    if (nin_ > 0) g.noalias() += qp.C.transpose() * y.tail(nin_);
  }

  // M = H + reg + Gamma terms (fixed variables decoupled), Cholesky; Schur complement of the equalities.
  CholResult factorize(const Problem& qp, bool barrier) noexcept {
    M_ = qp.H;
    M_.diagonal().array() += reg_;
    if (barrier) {
      for (int i = 0; i < nh_; ++i)
        gam_h_[i] = mask_[i] * lam_[i] / t_[i] + mask_[nh_ + i] * lam_[nh_ + i] / t_[nh_ + i];
      for (int j = 0; j < nv_; ++j) M_(j, j) += gam_h_[j];
      // C' G C as rank-one terms on the lower triangle, skipping zero coefficients (condensed MPC rows are sparse).
      for (int r = 0; r < nin_; ++r) {
        const double gam = gam_h_[nv_ + r];
        if (gam == 0.0) continue;
        for (int j = 0; j < nv_; ++j) {
          const double cj = qp.C(r, j);
          if (cj == 0.0) continue;
          const double f = gam * cj;
          for (int i = j; i < nv_; ++i) M_(i, j) += f * qp.C(r, i);
        }
      }
    } else {
      gam_h_.setZero();
    }
    for (int j = 0; j < nv_; ++j) {
      if (fixed_[j] == 0.0) continue;
      M_.row(j).setZero();
      M_.col(j).setZero();
      M_(j, j) = 1.0;
    }
    const CholResult r = cholesky_lower_cols(M_, nv_, 1e-9, barrier ? 1e-24 : 1e-14);
    schur_ok_ = true;
    if (r != CholResult::kOk || neq_ == 0) return r;
    if constexpr (kHasEq) {
      // Z = L^{-1} A_free', S = Z'Z.
      for (int e = 0; e < neq_; ++e) {
        for (int j = 0; j < nv_; ++j) Z_(j, e) = fixed_[j] != 0.0 ? 0.0 : qp.A(e, j);
        solve_lower_cols(M_, nv_, Z_.col(e));
      }
      // Dependent equality rows make S singular: a larger shift keeps the Newton step defined (the residuals
      // stay exact, so consistent rows still converge and contradictory ones drive y along a Farkas certificate).
      for (const double shift : {1e-14, 1e-9}) {
        for (int e = 0; e < neq_; ++e)
          for (int f = e; f < neq_; ++f) Sc_(f, e) = Z_.col(f).dot(Z_.col(e));
        Sc_.diagonal().array() += shift * (1.0 + Sc_.diagonal().cwiseAbs().maxCoeff());
        schur_ok_ = cholesky_lower_cols(Sc_, neq_) == CholResult::kOk;
        if (schur_ok_) break;
      }
    }
    return r;
  }

  void set_comp_rhs(double target, bool second_order) noexcept {
    for (int i = 0; i < 2 * nh_; ++i)
      rm_[i] = mask_[i] != 0.0 ? lam_[i] * t_[i] - target + (second_order ? corr_[i] : 0.0) : 0.0;
  }

  // [dx; dy] = -K^{-1} [gx; ge] with K = [M A'; A 0] from the factorisation (gx zero on fixed variables).
  template <class GX, class GE, class DX, class DY>
  void kkt_solve(const GX& gx, const GE& ge, DX& dx, DY& dy) noexcept {
    gt_ = gx;
    solve_lower_cols(M_, nv_, gt_);  // h = L^{-1} gx
    if constexpr (kHasEq) {
      if (neq_ > 0) {
        for (int e = 0; e < neq_; ++e) etmp_[e] = ge[e] - Z_.col(e).dot(gt_);  // S dy = ge - Z'h
        solve_lower_cols(Sc_, neq_, etmp_);
        solve_lower_transpose_cols(Sc_, neq_, etmp_);
        dy = etmp_;
        for (int e = 0; e < neq_; ++e) gt_ += etmp_[e] * Z_.col(e);
      }
    }
    solve_lower_transpose_cols(M_, nv_, gt_);
    dx = -gt_;
  }

  // Residual of the Newton system without the regularisation: rho = K_true [dx; dy] + [g~; re].
  double newton_residual(bool barrier) noexcept {
    const Problem& qp = *qp_;
    tmp_.noalias() = qp.H * dx_;
    if (barrier) {
      for (int j = 0; j < nv_; ++j) tmp_[j] += gam_h_[j] * dx_[j];
      if constexpr (kHasIneq) {
        if (nin_ > 0) {
          v_.tail(nin_).noalias() = qp.C * dx_;
          for (int r = 0; r < nin_; ++r) v_[nv_ + r] *= gam_h_[nv_ + r];
          tmp_.noalias() += qp.C.transpose() * v_.tail(nin_);
        }
      }
    }
    if (neq_ > 0) {
      tmp_.noalias() += qp.A.transpose() * dy_;
      rho_e_.noalias() = qp.A * dx_;
      rho_e_ += re_;
    }
    tmp_ += gtil_;
    for (int j = 0; j < nv_; ++j)
      if (fixed_[j] != 0.0) tmp_[j] = 0.0;
    double r = nv_ > 0 ? tmp_.template lpNorm<Eigen::Infinity>() : 0.0;
    if (neq_ > 0) r = std::max(r, rho_e_.template lpNorm<Eigen::Infinity>());
    return r;
  }

  // Newton step: [M A'; A 0][dx; dy] = -[g~; re], then (balance, robust) iterative refinement against the
  // unregularised matrix, which removes the error of a regularised or ill-conditioned factorisation.
  void solve_newton(bool barrier) noexcept {
    gtil_ = rg_;
    if (barrier) {
      for (int i = 0; i < nh_; ++i) {
        const double gl = mask_[i] != 0.0 ? (rm_[i] + lam_[i] * rd_[i]) / t_[i] : 0.0;
        const double gu = mask_[nh_ + i] != 0.0 ? (rm_[nh_ + i] + lam_[nh_ + i] * rd_[nh_ + i]) / t_[nh_ + i] : 0.0;
        yh_[i] = gl - gu;
      }
      add_jt(*qp_, yh_, gtil_);
    }
    for (int j = 0; j < nv_; ++j)
      if (fixed_[j] != 0.0) gtil_[j] = 0.0;
    kkt_solve(gtil_, re_, dx_, dy_);
    double last = kInf;
    const double ref = 1.0 + (nv_ > 0 ? gtil_.template lpNorm<Eigen::Infinity>() : 0.0);
    for (int k = 0; k < settings_.itref_corr_max; ++k) {
      const double r = newton_residual(barrier);
      if (r <= 1e-14 * ref || !(r < 0.5 * last)) break;
      last = r;
      kkt_solve(tmp_, rho_e_, sx_, sy_);
      dx_ += sx_;
      if (neq_ > 0) dy_ += sy_;
    }
    if (!barrier) return;
    constraint_values(*qp_, dx_);
    for (int i = 0; i < nh_; ++i) {
      if (mask_[i] != 0.0) {
        dt_[i] = v_[i] + rd_[i];
        dlam_[i] = -(rm_[i] + lam_[i] * dt_[i]) / t_[i];
      } else {
        dt_[i] = dlam_[i] = 0.0;
      }
      const int j = nh_ + i;
      if (mask_[j] != 0.0) {
        dt_[j] = rd_[j] - v_[i];
        dlam_[j] = -(rm_[j] + lam_[j] * dt_[j]) / t_[j];
      } else {
        dt_[j] = dlam_[j] = 0.0;
      }
    }
  }

  void step_lengths(double& ap, double& ad) const noexcept {
    ap = max_step(t_, dt_, mask_, 1.0);
    ad = max_step(lam_, dlam_, mask_, 1.0);
    if (!settings_.split_step) ap = ad = std::min(ap, ad);
  }

  double trial_mu(double ap, double ad) const noexcept {
    if (num_sides_ == 0) return 0.0;
    return trial_comp_sum(lam_, dlam_, t_, dt_, mask_, ap, ad) / num_sides_;
  }

  bool iterate_finite() const noexcept {
    return all_finite(x_) && all_finite(y_) && all_finite(lam_) && all_finite(t_) && std::isfinite(mu_);
  }

  // Infeasibility certificates read off a diverging iterate (tolerances relative to the size of the data, the
  // primal-infeasibility cut much tighter than its margin so that a feasible problem cannot pass it).
  //  primal: w = A'y + J'(lam_u - lam_l) ~ 0 on the free variables and b'y + up'lam_u - lo'lam_l - xfix'w < 0
  //          (for every feasible x the left side is >= x'w, so no feasible x exists);
  //  dual:   a direction d = x / |x| with H d ~ 0, A d ~ 0, J d inside the recession cone of the sides, g'd < 0.
  std::optional<Status> certificate(const Problem& qp) noexcept {
    const double sj = scale_rows_, sb = scale_rhs_;
    double nd = neq_ > 0 ? y_.template lpNorm<Eigen::Infinity>() : 0.0;
    for (int i = 0; i < 2 * nh_; ++i) nd = std::max(nd, mask_[i] * lam_[i]);
    if (nd > 1e6) {
      for (int i = 0; i < nh_; ++i) yh_[i] = mask_[nh_ + i] * lam_[nh_ + i] - mask_[i] * lam_[i];
      tmp_.setZero();
      add_jt(qp, yh_, tmp_);
      if (neq_ > 0) tmp_.noalias() += qp.A.transpose() * y_;
      double cut = neq_ > 0 ? qp.b.dot(y_) : 0.0, wfree = 0.0;
      for (int i = 0; i < nh_; ++i) {
        if (mask_[i] != 0.0) cut -= lo_[i] * lam_[i];
        if (mask_[nh_ + i] != 0.0) cut += up_[i] * lam_[nh_ + i];
      }
      for (int j = 0; j < nv_; ++j) {
        if (fixed_[j] != 0.0) cut -= xfix_[j] * tmp_[j];
        else wfree = std::max(wfree, std::abs(tmp_[j]));
      }
      if (wfree <= 1e-9 * sj * nd && cut < -1e-6 * sb * nd) return Status::kPrimalInfeasible;
    }
    double nx = 0.0;
    for (int j = 0; j < nv_; ++j)
      if (fixed_[j] == 0.0) nx = std::max(nx, std::abs(x_[j]));
    if (!(nx > 1e6 * sb)) return std::nullopt;
    for (int j = 0; j < nv_; ++j) tmp_[j] = fixed_[j] != 0.0 ? 0.0 : x_[j] / nx;
    const double eps = 1e-6;
    if (!(qp.g.dot(tmp_) < -eps * (1.0 + qp.g.template lpNorm<Eigen::Infinity>()))) return std::nullopt;
    gt_.noalias() = qp.H * tmp_;
    if (gt_.template lpNorm<Eigen::Infinity>() > eps * (1.0 + qp.H.diagonal().cwiseAbs().maxCoeff())) return std::nullopt;
    if (neq_ > 0) {
      etmp_.noalias() = qp.A * tmp_;
      if (etmp_.template lpNorm<Eigen::Infinity>() > eps * sj) return std::nullopt;
    }
    constraint_values(qp, tmp_);
    for (int i = 0; i < nh_; ++i) {
      if (mask_[i] != 0.0 && v_[i] < -eps * sj) return std::nullopt;
      if (mask_[nh_ + i] != 0.0 && v_[i] > eps * sj) return std::nullopt;
    }
    return Status::kDualInfeasible;
  }

  // The largest multiplier of a side that is a constraint (the divergence test's, diverging_multipliers).
  double largest_multiplier() const noexcept {
    double lam_max = 0.0;
    for (int i = 0; i < 2 * nh_; ++i) lam_max = std::max(lam_max, mask_[i] * lam_[i]);
    return lam_max;
  }

  void write_solution(const Problem& qp, Solution& sol) noexcept {
    sol.x = x_;
    sol.y = y_;
    for (int i = 0; i < 2 * nh_; ++i) lam_[i] *= mask_[i];
    sol.lam_lb = lam_.head(nv_);
    sol.lam_lg = lam_.segment(nv_, nin_);
    sol.lam_ub = lam_.segment(nh_, nv_);
    sol.lam_ug = lam_.tail(nin_);
    if (fixed_.sum() == 0.0) return;
    // Multipliers of the eliminated bounds: the stationarity residual of a fixed variable goes to its box.
    tmp_.noalias() = qp.H * sol.x;
    tmp_ += qp.g;
    if (neq_ > 0) tmp_.noalias() += qp.A.transpose() * sol.y;
    if (nin_ > 0) {
      yh_.tail(nin_) = sol.lam_ug - sol.lam_lg;
      tmp_.noalias() += qp.C.transpose() * yh_.tail(nin_);
    }
    for (int j = 0; j < nv_; ++j) {
      if (fixed_[j] == 0.0) continue;
      const double gj = tmp_[j];
      if (gj > 0.0) {
        sol.lam_lb[j] = gj;
        sol.lam_ub[j] = 0.0;
      } else {
        sol.lam_lb[j] = 0.0;
        sol.lam_ub[j] = -gj;
      }
    }
  }

  SolveInfo finish_invalid(Solution& sol, SolveInfo& info, const Stopwatch& clock) noexcept {
    sol.x.setZero();
    sol.y.setZero();
    sol.lam_lb.setZero();
    sol.lam_ub.setZero();
    sol.lam_lg.setZero();
    sol.lam_ug.setZero();
    info.solve_time_s = clock.elapsed();
    return info;
  }

  IpmSettings settings_;
  int nv_, neq_, nin_, nh_ = 0;
  DenseKktWorkspace<NV, NEQ, NIN> kkt_ws_;
  DenseEquilibration<NV, NEQ, NIN> equil_;
  Solution ssol_;        // the iterate's solution in the scaled space
  bool scaled_ = false;  // this solve runs on equil_.scaled()
  const Problem* qp_ = nullptr;
  BigVec<NV> x_, dx_, rg_, gt_, tmp_, gtil_, sx_, fixed_, xfix_;
  BigVec<NEQ> y_, dy_, re_, etmp_, sy_, rho_e_;
  BigMat<NV, NV> M_;
  BigMat<NV, NEQ> Z_;
  BigMat<NEQ, NEQ> Sc_;
  BigVec<NH> v_, gam_h_, yh_, lo_, up_;
  BigVec<NC> t_, lam_, mask_, rd_, rm_, dt_, dlam_, corr_;
  int num_sides_ = 0;
  bool schur_ok_ = true;
  double reg_ = 0.0, psd_reg_ = 0.0, scale_rows_ = 1.0, scale_rhs_ = 1.0;
  double mu_ = 0.0;
  IpmResidualNorms res_;
};

}  // namespace legqp::detail
