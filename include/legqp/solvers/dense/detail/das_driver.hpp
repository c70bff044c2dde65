#pragma once
/// \file das_driver.hpp
/// \brief The solve() skeleton both dual active-set solvers share (static polymorphism, no virtual call):
/// validation, reduction, factorisation when needed, choice of the starting working set, the proximal-point
/// outer loop for a regularised Hessian, and the output. The method-specific steps are the Derived hooks
/// `factor(SolveInfo&)`, `start(WarmStart, const Solution&, bool hot)`, `inner(const Stopwatch&)` (solves for the
/// gradient in geff_, leaves the free-variable point in x_), `scatter(Solution&)` and `save_keep()`. Badly scaled
/// data are Ruiz-equilibrated first (the settings' `scaling_rounds`, `scaling_spread`): the method runs on the
/// scaled copy, the solution and the contract are the original problem's.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "legqp/core/numeric.hpp"
#include "legqp/core/status.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/core/timer.hpp"
#include "legqp/qp/dense_qp.hpp"
#include "legqp/qp/equilibration.hpp"
#include "legqp/solvers/dense/detail/das_reduced_qp.hpp"

namespace legqp::detail {

template <class Derived, int NV, int NEQ, int NIN>
class DasDriver {
 public:
  using Reduced = DasReducedQp<NV, NEQ, NIN>;
  using Qp = DenseQp<NV, NEQ, NIN>;
  using Sol = DenseSolution<NV, NEQ, NIN>;

 protected:
  DasDriver(int nv, int neq, int nin, int keep_cap)
      : red_(nv, neq, nin), kkt_ws_(nv, neq, nin), equil_(nv, neq, nin), ssol_(nv, neq, nin) {
    allocate(x_, nv);
    allocate(xc_, nv);
    allocate(dxp_, nv);
    allocate(geff_, nv);
    allocate(work_, nv);
    allocate(keep_mu_, keep_cap);
    das_allocate_idx(keep_con_, keep_cap);
    das_allocate_idx(keep_side_, keep_cap);
  }

  /// The shared solve; `set` needs reuse_matrices, eta_prox, kkt_tol, scaling_rounds and scaling_spread.
  template <class Settings>
  SolveInfo run(const Qp& qp, Sol& sol, WarmStart ws, const Settings& set) noexcept {
    Derived& self = static_cast<Derived&>(*this);
    Stopwatch sw;
    SolveInfo info;
    iters_ = 0;
    const bool reuse = set.reuse_matrices && factored_;
    // A problem or solution of another size than the one this object was built for must not reach the loops.
    if (!sizes_match(qp, sol, kkt_ws_.grad.size(), kkt_ws_.eq.size(), kkt_ws_.cx.size())) {
      info.status = Status::kInvalidInput;
      return finish(info, sw);
    }
    if (Reduced::check(qp, reuse) != DataCheck::kValid) {
      info.status = Status::kInvalidInput;
      return finish(info, sw);
    }
    // The method runs on `work` and its point `wsol`: the equilibrated copy when the data are badly scaled. With
    // the matrices declared unchanged the factors (and so the factorisation) of the last solve are kept.
    bool keep_factors = reuse;
    if (reuse && scaled_) {
      if (!equil_.rescale_vectors(qp)) scaled_ = keep_factors = false;
    } else if (!reuse) {
      scaled_ = equil_.equilibrate_if_needed(qp, set.scaling_rounds, set.scaling_spread);
    }
    const Qp& work = scaled_ ? equil_.scaled() : qp;
    Sol& wsol = scaled_ ? ssol_ : sol;
    if (scaled_ && ws != WarmStart::kNone) equil_.to_scaled(sol, ssol_);
    const bool rebuilt = red_.build(work, keep_factors);
    const int n = red_.nf();
    if (rebuilt || !factored_) {
      info.status = self.factor(info);
      factored_ = info.status == Status::kSolved;
      factors_valid_ = false;
      if (!factored_) {
        has_kept_ = false;
        return finish(info, sw);
      }
    }
    const bool hot = ws == WarmStart::kPrimalDual && has_kept_ && factors_valid_;
    if (!hot && ws == WarmStart::kPrimalDual && !has_kept_) keep_from_solution(wsol);
    self.start(ws, wsol, hot);
    factors_valid_ = true;
    // Proximal centre: the given point when warm, else the origin.
    if (eps_ > 0.0 && ws != WarmStart::kNone) {
      for (int r = 0; r < n; ++r) xc_[r] = wsol.x[red_.free_var(r)];
    } else {
      xc_.head(n).setZero();
    }
    Status st = Status::kSolved;
    double dx_prev = kInf;
    for (;;) {
      geff_.head(n) = red_.g.head(n) - eps_ * xc_.head(n);
      st = self.inner(sw);
      if (st != Status::kSolved || eps_ == 0.0) break;
      dxp_.head(n) = x_.head(n) - xc_.head(n);
      const double dx = dxp_.head(n).template lpNorm<Eigen::Infinity>();
      const double xn = x_.head(n).template lpNorm<Eigen::Infinity>();
      if (dx <= set.eta_prox * std::max(1.0, xn)) break;
      if (!std::isfinite(dx)) {
        st = Status::kNumericalFailure;
        break;
      }
      // A step that does not shrink may follow a recession direction: check it as a certificate.
      if (dx >= 0.5 * dx_prev && red_.is_recession_direction(dxp_, work_)) {
        st = Status::kDualInfeasible;
        break;
      }
      dx_prev = dx;
      xc_.head(n) = x_.head(n);
    }
    info.iterations = iters_;
    red_.expand_x(x_, wsol.x);
    wsol.y.setZero();
    wsol.lam_lg.setZero();
    wsol.lam_ug.setZero();
    wsol.lam_lb.setZero();
    wsol.lam_ub.setZero();
    self.scatter(wsol);
    red_.fixed_multipliers(work, wsol);
    if (scaled_) equil_.to_original(ssol_, sol);
    self.save_keep();
    has_kept_ = (st == Status::kSolved || st == Status::kMaxIterations || st == Status::kTimeLimit);
    if (st == Status::kSolved && !sol.all_finite()) st = Status::kNumericalFailure;
    info.status = st;
    info.objective = scaled_ ? objective(qp, sol.x) : red_.objective(x_);  // the reduced one is in scaled units
    apply_contract(info, kkt_residual(qp, sol, kkt_ws_), KktTolerance::uniform(set.kkt_tol));
    return finish(info, sw);
  }

  static SolveInfo finish(SolveInfo& info, const Stopwatch& sw) noexcept {
    info.solve_time_s = sw.elapsed();
    return info;
  }

  /// Kept working set (original numbering) read from a solution's multipliers.
  void keep_from_solution(const Sol& sol) noexcept {
    nkeep_ = 0;
    const int cap = static_cast<int>(keep_mu_.size());
    red_.for_each_active(sol, [&](int con, DasSide side, double mu) {
      if (nkeep_ < cap) push_keep(con, side, mu);
    });
  }
  void push_keep(int con, DasSide side, double mu) noexcept {
    keep_con_[nkeep_] = con;
    keep_side_[nkeep_] = int(side);
    keep_mu_[nkeep_] = mu;
    ++nkeep_;
  }

  Reduced red_;
  DenseKktWorkspace<NV, NEQ, NIN> kkt_ws_;
  BigVec<NV> x_, xc_, dxp_, geff_, work_;  // point, proximal centre, step, effective gradient, scratch
  BigVec<das_add(NV, 1)> keep_mu_;
  BigIntVec<das_add(NV, 1)> keep_con_, keep_side_;
  int nkeep_ = 0, iters_ = 0;
  double eps_ = 0.0;  // proximal / regularisation shift in use
  bool factored_ = false, factors_valid_ = false, has_kept_ = false;
  DenseEquilibration<NV, NEQ, NIN> equil_;
  Sol ssol_;             // the point in the scaled space
  bool scaled_ = false;  // this solve (and a reuse of its factorisation) runs on equil_.scaled()
};

}  // namespace legqp::detail
