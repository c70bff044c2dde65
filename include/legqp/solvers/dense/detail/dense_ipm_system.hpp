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
        kkt_ws_(nv_, neq_, nin_), equil_(nv_, neq_, nin_), ssol_(nv_, neq_, nin_), sides_(nv_, 0, nin_) {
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
  }

  // A size fixed at 0 makes A (0 x NV), Z_ (NV x 0) or C (0 x NV) zero-size fixed Eigen types, whose row(),
  // col() and operator[] are ill-formed static asserts even where the loop around them never runs: the code
  // that takes rows or columns of them sits behind `if constexpr` on these (Dynamic sizes keep the runtime test).
  static constexpr bool kHasEq = NEQ != 0, kHasIneq = NIN != 0;
  static constexpr int NH = (NV == Dynamic || NIN == Dynamic) ? Dynamic : NV + NIN;
  using Sides = IpmSides<NV, 0, NIN>;  // rows [x (box rows); C x (general rows)]

  bool analyse(const Problem& qp) noexcept {
    bool feasible = true;
    for (int j = 0; j < nv_; ++j) {
      const double l = qp.lb[j], u = qp.ub[j];
      const bool fx = finite_lower(l) && finite_upper(u) && u - l <= 1e-12 * (1.0 + std::abs(l));
      fixed_[j] = fx ? 1.0 : 0.0;
      xfix_[j] = fx ? 0.5 * (l + u) : 0.0;
    }
    Sides& sd = sides_;
    sd.stack(sd.d, qp.lb, qp.ub, qp.lg, qp.ug);
    for (int i = 0; i < nh_; ++i) {
      const double lo = sd.lo(i), up = sd.up(i);
      const SideRow row = sd.row(i);
      bool drop = false;
      double val = 0.0;
      if (row.kind == SideRowKind::kBox0) {
        drop = fixed_[row.index] != 0.0;
        val = xfix_[row.index];
      } else if constexpr (kHasIneq) {
        const int r = row.index;
        drop = true;
        for (int j = 0; j < nv_ && drop; ++j) drop = qp.C(r, j) == 0.0 || fixed_[j] != 0.0;
        if (drop) val = qp.C.row(r).dot(xfix_);
      }
      if (drop) {
        const double tol = 1e-9 * (1.0 + std::abs(val));
        if ((finite_lower(lo) && val < lo - tol) || (finite_upper(up) && val > up + tol)) feasible = false;
        sd.unmask_row(i);
      } else {
        sd.mask_finite(i);
      }
    }
    num_sides_ = sd.count();
    // Data scales for the certificate tolerances.
    scale_rows_ = 1.0;
    if (nv_ > 0 && neq_ > 0) scale_rows_ += qp.A.cwiseAbs().maxCoeff();
    if (nv_ > 0 && nin_ > 0) scale_rows_ += qp.C.cwiseAbs().maxCoeff();
    scale_rhs_ = 1.0;
    for (int e = 0; e < neq_; ++e) scale_rhs_ = std::max(scale_rhs_, std::abs(qp.b[e]));
    scale_rhs_ = std::max(scale_rhs_, sd.largest_bound());
    return feasible;
  }

  void set_point_zero() noexcept {
    x_ = xfix_;
    y_.setZero();
    sides_.reset();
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
    for (int j = 0; j < nv_; ++j) sides_.push_inside(j, x_[j], thr);  // box row j reads x_j
    constraint_values(*qp_, x_);
    sides_.init(v_, tmin, settings_.mu0, keep_dual);
  }

  void load_warm(const Solution& sol, bool dual) noexcept {
    for (int j = 0; j < nv_; ++j) x_[j] = fixed_[j] != 0.0 ? xfix_[j] : sol.x[j];
    if (dual) {
      y_ = sol.y;
      sides_.stack(sides_.lam, sol.lam_lb, sol.lam_ub, sol.lam_lg, sol.lam_ug);
    } else {
      y_.setZero();
    }
    if (!all_finite(x_) || !all_finite(y_) || !all_finite(sides_.lam)) {
      x_ = xfix_;
      y_.setZero();
      sides_.lam.setZero();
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
    sides_.init(v_, floor, 0.0, true);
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
      Sides& sd = sides_;
      sd.residuals(v_);
      for (int i = 0; i < nh_; ++i) yh_[i] = sd.lam[nh_ + i] - sd.lam[i];
      add_jt(qp, yh_, rg_);
      for (int i = 0; i < 2 * nh_; ++i) {
        if (sd.mask[i] == 0.0) continue;
        ineq = std::max(ineq, std::abs(sd.rd[i]) * side_unscale(i < nh_ ? i : i - nh_));
        const double c = sd.lam[i] * sd.t[i];
        comp = std::max(comp, c);
        sum += c;
      }
    } else {
      sides_.rd.setZero();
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
    const SideRow row = sides_.row(i);
    if (row.kind == SideRowKind::kBox0) return equil_.d()[row.index];
    if constexpr (kHasIneq) return 1.0 / equil_.ec()[row.index];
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
      const Sides& sd = sides_;
      for (int i = 0; i < nh_; ++i)
        gam_h_[i] = sd.mask[i] * sd.lam[i] / sd.t[i] + sd.mask[nh_ + i] * sd.lam[nh_ + i] / sd.t[nh_ + i];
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
    Sides& sd = sides_;
    if (barrier) {
      for (int i = 0; i < nh_; ++i) {
        const int j = nh_ + i;
        const double gl = sd.mask[i] != 0.0 ? (sd.rm[i] + sd.lam[i] * sd.rd[i]) / sd.t[i] : 0.0;
        const double gu = sd.mask[j] != 0.0 ? (sd.rm[j] + sd.lam[j] * sd.rd[j]) / sd.t[j] : 0.0;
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
    // The sides' step (dlam divides by t here, where RiccatiIpm multiplies by its 1 / t).
    constraint_values(*qp_, dx_);
    for (int i = 0; i < nh_; ++i) {
      if (sd.mask[i] != 0.0) {
        sd.dt[i] = v_[i] + sd.rd[i];
        sd.dlam[i] = -(sd.rm[i] + sd.lam[i] * sd.dt[i]) / sd.t[i];
      } else {
        sd.dt[i] = sd.dlam[i] = 0.0;
      }
      const int j = nh_ + i;
      if (sd.mask[j] != 0.0) {
        sd.dt[j] = sd.rd[j] - v_[i];
        sd.dlam[j] = -(sd.rm[j] + sd.lam[j] * sd.dt[j]) / sd.t[j];
      } else {
        sd.dt[j] = sd.dlam[j] = 0.0;
      }
    }
  }

  void step_lengths(double& ap, double& ad) const noexcept {
    ap = 1.0;
    ad = 1.0;
    sides_.step_lengths(ap, ad);
    if (!settings_.split_step) ap = ad = std::min(ap, ad);
  }

  double trial_mu(double ap, double ad) const noexcept {
    if (num_sides_ == 0) return 0.0;
    return sides_.trial_comp(ap, ad) / num_sides_;
  }

  bool iterate_finite() const noexcept {
    return all_finite(x_) && all_finite(y_) && sides_.finite() && std::isfinite(mu_);
  }

  // Infeasibility certificates read off a diverging iterate (tolerances relative to the size of the data, the
  // primal-infeasibility cut much tighter than its margin so that a feasible problem cannot pass it).
  //  primal: w = A'y + J'(lam_u - lam_l) ~ 0 on the free variables and cut = lo'lam_l - up'lam_u - b'y + xfix'w > 0
  //          (for every feasible x, -cut >= x'w, so no feasible x exists);
  //  dual:   a direction d = x / |x| with H d ~ 0, A d ~ 0, J d inside the recession cone of the sides, g'd < 0.
  std::optional<Status> certificate(const Problem& qp) noexcept {
    const double sj = scale_rows_, sb = scale_rhs_;
    double nd = neq_ > 0 ? y_.template lpNorm<Eigen::Infinity>() : 0.0;
    nd = std::max(nd, sides_.largest_multiplier());
    if (nd > 1e6) {
      double cut = -(neq_ > 0 ? qp.b.dot(y_) : 0.0);
      sides_.ray_multipliers(yh_, cut);
      tmp_.setZero();
      add_jt(qp, yh_, tmp_);
      if (neq_ > 0) tmp_.noalias() += qp.A.transpose() * y_;
      double wfree = 0.0;
      for (int j = 0; j < nv_; ++j) {
        if (fixed_[j] != 0.0) cut += xfix_[j] * tmp_[j];
        else wfree = std::max(wfree, std::abs(tmp_[j]));
      }
      if (primal_ray(wfree, cut, nd, sj, sb)) return Status::kPrimalInfeasible;
    }
    double nx = 0.0;
    for (int j = 0; j < nv_; ++j)
      if (fixed_[j] == 0.0) nx = std::max(nx, std::abs(x_[j]));
    if (!(nx > 1e6 * sb)) return std::nullopt;
    for (int j = 0; j < nv_; ++j) tmp_[j] = fixed_[j] != 0.0 ? 0.0 : x_[j] / nx;
    const double eps = kRayTol;
    if (!(qp.g.dot(tmp_) < -eps * (1.0 + qp.g.template lpNorm<Eigen::Infinity>()))) return std::nullopt;
    gt_.noalias() = qp.H * tmp_;
    if (gt_.template lpNorm<Eigen::Infinity>() > eps * (1.0 + qp.H.diagonal().cwiseAbs().maxCoeff())) return std::nullopt;
    if (neq_ > 0) {
      etmp_.noalias() = qp.A * tmp_;
      if (etmp_.template lpNorm<Eigen::Infinity>() > eps * sj) return std::nullopt;
    }
    constraint_values(qp, tmp_);
    if (!sides_.in_recession_cone(v_, eps * sj)) return std::nullopt;
    return Status::kDualInfeasible;
  }

  // The largest multiplier of a side that is a constraint (the divergence test's, diverging_multipliers).
  double largest_multiplier() const noexcept { return sides_.largest_multiplier(); }

  void write_solution(const Problem& qp, Solution& sol) noexcept {
    sol.x = x_;
    sol.y = y_;
    Sides& sd = sides_;
    for (int i = 0; i < 2 * nh_; ++i) sd.lam[i] *= sd.mask[i];
    sd.unstack(sd.lam, sol.lam_lb, sol.lam_ub, sol.lam_lg, sol.lam_ug);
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
  BigVec<NH> v_, gam_h_, yh_;
  int num_sides_ = 0;
  bool schur_ok_ = true;
  double reg_ = 0.0, psd_reg_ = 0.0, scale_rows_ = 1.0, scale_rhs_ = 1.0;
  double mu_ = 0.0;
  IpmResidualNorms res_;
  Sides sides_;  // the sides' bounds, mask, slacks, multipliers, residuals and step
};

}  // namespace legqp::detail
