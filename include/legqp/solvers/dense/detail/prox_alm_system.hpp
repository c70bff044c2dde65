#pragma once
/// \file prox_alm_system.hpp
/// \brief ProxAlm's state and the steps of its method: the shifted constraint sides and their active sets, the
/// residuals and ProxQP's termination quantities, the semismooth Newton system (primal Cholesky or quasi-definite
/// LDL'), its exact line search over the breakpoints, the inner solve, the infeasibility tests, and the point
/// written back. ProxAlm (prox_alm.hpp) runs the outer loop on it.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "legqp/core/numeric.hpp"
#include "legqp/core/solver.hpp"
#include "legqp/core/status.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/kernels/cholesky.hpp"
#include "legqp/core/timer.hpp"
#include "legqp/qp/dense_qp.hpp"
#include "legqp/qp/equilibration.hpp"
#include "legqp/solvers/dense/detail/dense_input.hpp"
#include "legqp/solvers/dense/detail/alm_ldlt.hpp"
#include "legqp/solvers/prox_alm_settings.hpp"

namespace legqp::detail {

/// \brief The state of a ProxAlm solve on `DenseQp<NV, NEQ, NIN>` and the steps of its method (see
/// prox_alm_system.hpp's file comment). Storage is sized once, in the constructor.
template <class Qp>
class ProxAlmSystem {
 protected:
  using Problem = Qp;
  using Solution = DenseSolution<Qp::kNv, Qp::kNeq, Qp::kNin>;
  using Settings = ProxAlmSettings;
  static constexpr int NV = Qp::kNv, NEQ = Qp::kNeq, NIN = Qp::kNin;
  static constexpr int NK = (NV == Dynamic || NEQ == Dynamic || NIN == Dynamic) ? Dynamic : NV + NEQ + NIN;
  static constexpr int NB = (NV == Dynamic || NIN == Dynamic) ? Dynamic : 2 * (NV + NIN);  // line-search breakpoints
  // With NEQ or NIN fixed at 0, A or C is a zero-size fixed Eigen matrix whose row() is an ill-formed static assert
  // even inside a loop that never runs: the loops over its rows sit behind `if constexpr` on these.
  static constexpr bool kHasEq = NEQ != 0, kHasIneq = NIN != 0;

  ProxAlmSystem(int nv, int neq, int nin, const Settings& settings)
      : settings_(settings),
        n_(size_or(NV, nv)),
        neq_(size_or(NEQ, neq)),
        nin_(size_or(NIN, nin)),
        llt_(size_or(NV, nv)),
        kkt_ws_(n_, neq_, nin_),
        equil_(n_, neq_, nin_),
        ssol_(n_, neq_, nin_) {
    const int nk = n_ + neq_ + nin_;
    for (auto* v : {&x_, &xe_, &grad_, &dx_, &zb_, &zbe_, &hdx_, &hx_, &tmp_n_}) allocate(*v, n_);
    for (auto* v : {&y_, &ye_, &ax_, &adx_}) allocate(*v, neq_);
    for (auto* v : {&z_, &ze_, &cx_, &cdx_}) allocate(*v, nin_);
    allocate(L_, nk, nk);
    allocate(M_, n_, n_);
    allocate(AtA_, n_, n_);
    allocate(D_, nk);
    allocate(work_, nk);
    allocate(rhs_, nk);
    allocate(act_, nin_);
    allocate(actb_, n_);
    allocate(fact_act_, nin_);
    allocate(fact_actb_, n_);
    allocate(rowmap_, nin_);
    allocate(bp_a_, 2 * (n_ + nin_));
    allocate(bp_c0_, 2 * (n_ + nin_));
    allocate(bp_c1_, 2 * (n_ + nin_));
    allocate(bp_i_, 2 * (n_ + nin_));
  }

  // Upper/lower shifted residual sides of a constraint value v with bounds l, u and prox multiplier ze.
  static double z_of(double v, double l, double u, double ze, double mu) noexcept {
    double z = 0.0;
    if (finite_upper(u)) z += std::max(v - u + mu * ze, 0.0);
    if (finite_lower(l)) z += std::min(v - l + mu * ze, 0.0);
    return z / mu;
  }
  static int side_of(double v, double l, double u, double ze, double mu) noexcept {
    if (finite_upper(u) && v - u + mu * ze >= 0.0) return 1;
    if (finite_lower(l) && v - l + mu * ze <= 0.0) return -1;
    return 0;
  }

  void start_point(const Problem& qp, const Solution& sol, WarmStart ws, SolveInfo& info) noexcept {
    if (ws != WarmStart::kNone && legqp::all_finite(sol.x)) {
      x_ = sol.x;
      if (ws == WarmStart::kPrimalDual && sol.all_finite()) {
        y_ = sol.y;
        z_ = sol.lam_ug - sol.lam_lg;
        zb_ = sol.lam_ub - sol.lam_lb;
      } else {
        y_.setZero();
        z_.setZero();
        zb_.setZero();
      }
      return;
    }
    // ProxQP's equality-constrained initial guess: [[H + rho I, A'], [A, -mu_eq I]] [x; y] = [-g; b], z = 0.
    const int d = n_ + neq_;
    L_.topLeftCorner(n_, n_) = qp.H;
    L_.topLeftCorner(n_, n_).diagonal().array() += rho_;
    if (neq_ > 0) {
      L_.block(n_, 0, neq_, n_) = qp.A;
      L_.block(n_, n_, neq_, neq_).setZero();
      L_.block(n_, n_, neq_, neq_).diagonal().setConstant(-mu_eq_);
    }
    ldlt_quasidefinite(L_, D_, work_, d, n_, min_pivot());
    ++info.factorizations;
    rhs_.head(n_) = -qp.g;
    if (neq_ > 0) rhs_.segment(n_, neq_) = qp.b;
    ldlt_solve_in_place(L_, D_, rhs_, d);
    x_ = rhs_.head(n_);
    if (neq_ > 0) y_ = rhs_.segment(n_, neq_);
    z_.setZero();
    zb_.setZero();
    if (!legqp::all_finite(x_) || !legqp::all_finite(y_)) {
      x_.setZero();
      y_.setZero();
    }
  }

  [[nodiscard]] double min_pivot() const noexcept { return 1e-14; }

  // Unscaled primal residual (equalities, inequality and bound violations) and dual residual at (x, y, z).
  void residuals(const Problem& qp, double& pri, double& dua, double& pri_scale, double& dua_scale) noexcept {
    pri = 0.0;
    pri_scale = 0.0;
    if (neq_ > 0) {
      ax_.noalias() = qp.A * x_;
      pri = (ax_ - qp.b).template lpNorm<Eigen::Infinity>();
      pri_scale = std::max(ax_.template lpNorm<Eigen::Infinity>(), qp.b.template lpNorm<Eigen::Infinity>());
    }
    if (nin_ > 0) {
      cx_.noalias() = qp.C * x_;
      pri_scale = std::max(pri_scale, cx_.template lpNorm<Eigen::Infinity>());
      for (int i = 0; i < nin_; ++i) pri = std::max(pri, violation(cx_[i], qp.lg[i], qp.ug[i]));
    }
    for (int i = 0; i < n_; ++i) pri = std::max(pri, violation(x_[i], qp.lb[i], qp.ub[i]));
    pri_scale = std::max(pri_scale, x_.template lpNorm<Eigen::Infinity>());
    grad_.noalias() = qp.H * x_;
    dua_scale = std::max(grad_.template lpNorm<Eigen::Infinity>(), qp.g.template lpNorm<Eigen::Infinity>());
    grad_ += qp.g + zb_;
    if (neq_ > 0) grad_.noalias() += qp.A.transpose() * y_;
    if (nin_ > 0) grad_.noalias() += qp.C.transpose() * z_;
    dua = grad_.template lpNorm<Eigen::Infinity>();
    if (std::isnan(pri)) pri = kInf;
    if (std::isnan(dua)) dua = kInf;
  }
  static double violation(double v, double l, double u) noexcept {
    double r = 0.0;
    if (finite_upper(u)) r = std::max(r, v - u);
    if (finite_lower(l)) r = std::max(r, l - v);
    return r;
  }

  // Largest |multiplier x distance to its bound| over the inequality rows (cx_ from residuals()) and the bounds;
  // a nonzero multiplier on an infinite side counts in full.
  double complementarity(const Problem& qp) const noexcept {
    auto side = [](double z, double v, double l, double u) {
      if (z > 0) return finite_upper(u) ? std::abs(z * (u - v)) : z;
      if (z < 0) return finite_lower(l) ? std::abs(z * (v - l)) : -z;
      return 0.0;
    };
    double c = 0.0;
    for (int i = 0; i < nin_; ++i) c = std::max(c, side(z_[i], cx_[i], qp.lg[i], qp.ug[i]));
    for (int i = 0; i < n_; ++i) c = std::max(c, side(zb_[i], x_[i], qp.lb[i], qp.ub[i]));
    return std::isnan(c) ? kInf : c;
  }

  // Duality gap x'Hx + g'x + b'y + support terms of the inequality multipliers (only when asked for).
  bool gap_ok(const Problem& qp) noexcept {
    if (!settings_.check_duality_gap) return true;
    tmp_n_.noalias() = qp.H * x_;
    const double xhx = x_.dot(tmp_n_), gx = qp.g.dot(x_);
    double dual = neq_ > 0 ? qp.b.dot(y_) : 0.0;
    auto support = [](double z, double l, double u) {
      return z > 0 ? (finite_upper(u) ? z * u : kInf) : (z < 0 ? (finite_lower(l) ? z * l : kInf) : 0.0);
    };
    for (int i = 0; i < nin_; ++i) dual += support(z_[i], qp.lg[i], qp.ug[i]);
    for (int i = 0; i < n_; ++i) dual += support(zb_[i], qp.lb[i], qp.ub[i]);
    const double gap = std::abs(xhx + gx + dual);
    const double scale = std::max({std::abs(xhx), std::abs(gx), std::abs(dual)});
    return gap <= settings_.eps_duality_gap_abs + settings_.eps_duality_gap_rel * scale;
  }

  // Multipliers implied by x for the current prox centres; returns the inner stationarity norm |grad phi|_inf.
  double inner_gradient(const Problem& qp) noexcept {
    if (neq_ > 0) {
      ax_.noalias() = qp.A * x_;
      y_ = ye_ + (ax_ - qp.b) / mu_eq_;
    }
    if (nin_ > 0) {
      cx_.noalias() = qp.C * x_;
      for (int i = 0; i < nin_; ++i) z_[i] = z_of(cx_[i], qp.lg[i], qp.ug[i], ze_[i], mu_in_);
    }
    for (int i = 0; i < n_; ++i) zb_[i] = z_of(x_[i], qp.lb[i], qp.ub[i], zbe_[i], mu_in_);
    hx_.noalias() = qp.H * x_;
    grad_ = hx_ + qp.g + rho_ * (x_ - xe_) + zb_;
    if (neq_ > 0) grad_.noalias() += qp.A.transpose() * y_;
    if (nin_ > 0) grad_.noalias() += qp.C.transpose() * z_;
    const double r = grad_.template lpNorm<Eigen::Infinity>();
    return std::isnan(r) ? kInf : r;
  }

  // Active sides at x; true when they differ from those of the current factorisation.
  bool update_active(const Problem& qp) noexcept {
    bool changed = !factored_;
    for (int i = 0; i < nin_; ++i) {
      act_[i] = side_of(cx_[i], qp.lg[i], qp.ug[i], ze_[i], mu_in_);
      changed = changed || ((act_[i] != 0) != (fact_act_[i] != 0));
    }
    for (int i = 0; i < n_; ++i) {
      actb_[i] = side_of(x_[i], qp.lb[i], qp.ub[i], zbe_[i], mu_in_);
      changed = changed || ((actb_[i] != 0) != (fact_actb_[i] != 0));
    }
    return changed;
  }

  void factorize(const Problem& qp, SolveInfo* info) noexcept {
    nact_ = 0;
    for (int i = 0; i < nin_; ++i)
      if (act_[i] != 0) rowmap_[nact_++] = i;
    fact_act_ = act_;
    fact_actb_ = actb_;
    factored_ = true;
    if (info) ++info->factorizations;
    const auto backend = settings_.backend;
    primal_ = !force_primal_dual_ && (backend == ProxAlmBackend::kPrimal ||
                                      (backend == ProxAlmBackend::kAutomatic && neq_ + nact_ <= n_));
    if (primal_ && factorize_primal(qp)) return;
    primal_ = false;
    const int d = n_ + neq_ + nact_;
    L_.topLeftCorner(n_, n_) = qp.H;
    for (int i = 0; i < n_; ++i) L_(i, i) += rho_ + (actb_[i] != 0 ? 1.0 / mu_in_ : 0.0);
    if (neq_ > 0) L_.block(n_, 0, neq_, n_) = qp.A;
    if constexpr (kHasIneq) {
      for (int j = 0; j < nact_; ++j) L_.row(n_ + neq_ + j).head(n_) = qp.C.row(rowmap_[j]);
    }
    L_.block(n_, n_, d - n_, d - n_).template triangularView<Eigen::Lower>().setZero();
    for (int j = 0; j < neq_; ++j) L_(n_ + j, n_ + j) = -mu_eq_;
    for (int j = 0; j < nact_; ++j) L_(n_ + neq_ + j, n_ + neq_ + j) = -mu_in_;
    ldlt_quasidefinite(L_, D_, work_, d, n_, min_pivot());
  }

  // Cholesky of the primal Newton matrix M = H + rho I + D_b/mu_in + A'A/mu_eq + C_act'C_act/mu_in; false if it is
  // not numerically positive definite (the caller then uses the primal-dual form).
  bool factorize_primal(const Problem& qp) noexcept {
    if constexpr (kHasEq) {
      if (neq_ > 0 && !ata_ready_) {
        // A'A by rank-1 updates of contiguous copies (no blocked product, hence no workspace allocation).
        AtA_.setZero();
        for (int i = 0; i < neq_; ++i) {
          tmp_n_ = qp.A.row(i).transpose();
          AtA_.template selfadjointView<Eigen::Lower>().rankUpdate(tmp_n_, 1.0);
        }
        ata_ready_ = true;
      }
    }
    if (neq_ > 0)
      M_.template triangularView<Eigen::Lower>() = qp.H + AtA_ / mu_eq_;
    else
      M_.template triangularView<Eigen::Lower>() = qp.H;
    for (int i = 0; i < n_; ++i) M_(i, i) += rho_ + (actb_[i] != 0 ? 1.0 / mu_in_ : 0.0);
    if constexpr (kHasIneq) {
      for (int j = 0; j < nact_; ++j) {
        tmp_n_ = qp.C.row(rowmap_[j]).transpose();
        M_.template selfadjointView<Eigen::Lower>().rankUpdate(tmp_n_, 1.0 / mu_in_);
      }
    }
    return llt_.factor(M_) != CholResult::kIndefinite;  // (a non-finite M is caught by the iterate's tests)
  }

  // Applies the primal Newton matrix M = H + rho I + D_b/mu_in + A'A/mu_eq + C_act'C_act/mu_in to v (into out).
  template <class V, class O>
  void apply_newton(const Problem& qp, const V& v, O& out) noexcept {
    out.noalias() = qp.H * v;
    for (int i = 0; i < n_; ++i) out[i] += (rho_ + (fact_actb_[i] != 0 ? 1.0 / mu_in_ : 0.0)) * v[i];
    if (neq_ > 0) {
      adx_.noalias() = qp.A * v;
      adx_ /= mu_eq_;
      out.noalias() += qp.A.transpose() * adx_;
    }
    if constexpr (kHasIneq) {
      for (int j = 0; j < nact_; ++j) {
        const int i = rowmap_[j];
        out += (qp.C.row(i).dot(v) / mu_in_) * qp.C.row(i).transpose();
      }
    }
  }

  // dx = -M^{-1} grad through the primal-dual factorisation, with iterative refinement on the primal system.
  // Solves M v = b in place with the current factorisation (primal Cholesky or primal-dual LDL').
  template <class V>
  void newton_solve(V& v) noexcept {
    if (primal_) {
      llt_.solve_in_place(v);
      return;
    }
    const int d = n_ + neq_ + nact_;
    rhs_.head(d).setZero();
    rhs_.head(n_) = v;
    ldlt_solve_in_place(L_, D_, rhs_, d);
    v = rhs_.head(n_);
  }

  // dx = -M^{-1} grad with iterative refinement; if the primal Cholesky cannot reach eps_refact (stiff penalties
  // make M ill-conditioned), refactorise in the primal-dual form and solve again.
  void newton_direction(const Problem& qp) noexcept {
    const double gnorm = grad_.template lpNorm<Eigen::Infinity>();
    for (int attempt = 0; attempt < 2; ++attempt) {
      dx_ = -grad_;
      newton_solve(dx_);
      double res = kInf;
      for (int k = 0; k <= settings_.nb_iterative_refinement; ++k) {
        apply_newton(qp, dx_, hdx_);
        tmp_n_ = -grad_ - hdx_;
        res = tmp_n_.template lpNorm<Eigen::Infinity>();
        if (!(res > settings_.eps_refact * 1e-3 * gnorm) || k == settings_.nb_iterative_refinement) break;
        newton_solve(tmp_n_);
        dx_ += tmp_n_;
      }
      if (!primal_ || (res <= settings_.eps_refact * gnorm && legqp::all_finite(dx_))) return;
      force_primal_dual_ = true;
      factorize(qp, info_);
    }
  }

  // Exact minimiser of phi(x + a dx) over a >= 0. phi' is piecewise linear and nondecreasing in a: collect the
  // breakpoints where a constraint side switches, sort them, and walk the pieces until phi' changes sign.
  double line_search(const Problem& qp) noexcept {
    hdx_.noalias() = qp.H * dx_;
    const double dhd = dx_.dot(hdx_), dd = dx_.squaredNorm();
    // Negative curvature of H along dx proves H is not positive semidefinite.
    if (dhd < -1e-12 * (1.0 + hnorm_) * dd) return -1.0;
    double c0 = dx_.dot(hx_ + qp.g + rho_ * (x_ - xe_)), c1 = dhd + rho_ * dd;
    if (neq_ > 0) {
      adx_.noalias() = qp.A * dx_;
      for (int i = 0; i < neq_; ++i) {
        const double r = ax_[i] - qp.b[i] + mu_eq_ * ye_[i];
        c0 += adx_[i] * r / mu_eq_;
        c1 += adx_[i] * adx_[i] / mu_eq_;
      }
    }
    if (nin_ > 0) cdx_.noalias() = qp.C * dx_;
    int nb = 0;
    // One side with shifted value r + a s; `upper`: active when positive, else when negative.
    auto side = [&](double r, double s, bool upper) {
      if (s == 0.0) return;  // the side does not move along dx
      const double t0 = s * r / mu_in_, t1 = s * s / mu_in_;
      const bool active0 = upper ? (r > 0.0 || (r == 0.0 && s > 0.0)) : (r < 0.0 || (r == 0.0 && s < 0.0));
      if (active0) {
        c0 += t0;
        c1 += t1;
      }
      const double b = -r / s;
      if (b > 0.0 && std::isfinite(b)) {
        const double sign = active0 ? -1.0 : 1.0;  // leaves or enters at b
        bp_a_[nb] = b;
        bp_c0_[nb] = sign * t0;
        bp_c1_[nb] = sign * t1;
        bp_i_[nb] = nb;
        ++nb;
      }
    };
    auto entry = [&](double v, double s, double l, double u, double ze) {
      if (finite_upper(u)) side(v - u + mu_in_ * ze, s, true);
      if (finite_lower(l)) side(v - l + mu_in_ * ze, s, false);
    };
    for (int i = 0; i < nin_; ++i) entry(cx_[i], cdx_[i], qp.lg[i], qp.ug[i], ze_[i]);
    for (int i = 0; i < n_; ++i) entry(x_[i], dx_[i], qp.lb[i], qp.ub[i], zbe_[i]);
    int* first = bp_i_.data();
    std::sort(first, first + nb, [this](int a, int b) { return bp_a_[a] < bp_a_[b]; });
    for (int k = 0; k < nb; ++k) {
      const int j = bp_i_[k];
      if (c1 > 0.0 && -c0 / c1 <= bp_a_[j]) return std::max(-c0 / c1, 0.0);
      c0 += bp_c0_[j];
      c1 += bp_c1_[j];
    }
    if (c1 > 0.0) return std::max(-c0 / c1, 0.0);
    return nb > 0 ? bp_a_[bp_i_[nb - 1]] : 0.0;
  }

  Status inner_solve(const Problem& qp, double eta_in, const Stopwatch& clock) noexcept {
    for (int k = 0; k < settings_.max_iter_in; ++k) {
      const double err = inner_gradient(qp);
      if (!std::isfinite(err)) return Status::kNumericalFailure;
      if (err <= eta_in) return Status::kSolved;
      if (clock.exceeded(settings_.time_budget_s)) return Status::kTimeLimit;
      if (update_active(qp)) factorize(qp, info_);
      newton_direction(qp);
      if (!legqp::all_finite(dx_)) return Status::kNumericalFailure;
      const double alpha = line_search(qp);
      if (alpha < 0.0) return Status::kNotConvex;
      ++inner_total_;
      x_ += alpha * dx_;
      // Stagnation (ProxQP: |alpha dx| < 1e-11): the inner problem is solved as well as it can be.
      if (alpha * dx_.template lpNorm<Eigen::Infinity>() < 1e-11 * (1.0 + x_.template lpNorm<Eigen::Infinity>())) {
        inner_gradient(qp);
        return Status::kSolved;
      }
    }
    inner_gradient(qp);
    return Status::kSolved;
  }

  // ProxQP's primal infeasibility test on the multiplier step of the last inner solve.
  bool primal_infeasible(const Problem& qp) noexcept {
    double dnorm = 0.0;
    if (neq_ > 0) dnorm = (y_ - ye_).template lpNorm<Eigen::Infinity>();
    if (nin_ > 0) dnorm = std::max(dnorm, (z_ - ze_).template lpNorm<Eigen::Infinity>());
    dnorm = std::max(dnorm, (zb_ - zbe_).template lpNorm<Eigen::Infinity>());
    if (!(dnorm > 0.0)) return false;
    tmp_n_ = zb_ - zbe_;
    if (neq_ > 0) {
      adx_ = y_ - ye_;
      tmp_n_.noalias() += qp.A.transpose() * adx_;
    }
    if (nin_ > 0) {
      cdx_ = z_ - ze_;
      tmp_n_.noalias() += qp.C.transpose() * cdx_;
    }
    const double eps = settings_.eps_primal_inf * dnorm;
    if (tmp_n_.template lpNorm<Eigen::Infinity>() > eps) return false;
    double lin = neq_ > 0 ? qp.b.dot(y_ - ye_) : 0.0;
    auto support = [](double dz, double l, double u) {
      if (dz > 0) return finite_upper(u) ? dz * u : kInf;
      if (dz < 0) return finite_lower(l) ? dz * l : kInf;
      return 0.0;
    };
    for (int i = 0; i < nin_; ++i) lin += support(z_[i] - ze_[i], qp.lg[i], qp.ug[i]);
    for (int i = 0; i < n_; ++i) lin += support(zb_[i] - zbe_[i], qp.lb[i], qp.ub[i]);
    return lin <= -eps;
  }

  // ProxQP's dual infeasibility test on the primal step of the last outer iteration.
  bool dual_infeasible(const Problem& qp) noexcept {
    tmp_n_ = x_ - xe_;
    const double dnorm = tmp_n_.template lpNorm<Eigen::Infinity>();
    if (!(dnorm > 0.0)) return false;
    const double eps = settings_.eps_dual_inf * dnorm;
    if (!(qp.g.dot(tmp_n_) <= -eps)) return false;
    hdx_.noalias() = qp.H * tmp_n_;
    if (hdx_.template lpNorm<Eigen::Infinity>() > eps) return false;
    if (neq_ > 0) {
      adx_.noalias() = qp.A * tmp_n_;
      if (adx_.template lpNorm<Eigen::Infinity>() > eps) return false;
    }
    auto in_recession = [eps](double v, double l, double u) {
      return !((finite_upper(u) && v > eps) || (finite_lower(l) && v < -eps));
    };
    if (nin_ > 0) {
      cdx_.noalias() = qp.C * tmp_n_;
      for (int i = 0; i < nin_; ++i)
        if (!in_recession(cdx_[i], qp.lg[i], qp.ug[i])) return false;
    }
    for (int i = 0; i < n_; ++i)
      if (!in_recession(tmp_n_[i], qp.lb[i], qp.ub[i])) return false;
    return true;
  }

  // The iterate as a solution: signed multipliers split into the two sides.
  void write_point(Solution& sol) const noexcept {
    sol.x = x_;
    sol.y = y_;
    sol.lam_ug = z_.cwiseMax(0.0);
    sol.lam_lg = (-z_).cwiseMax(0.0);
    sol.lam_ub = zb_.cwiseMax(0.0);
    sol.lam_lb = (-zb_).cwiseMax(0.0);
  }

  // The iterate as a solution of the caller's problem (through the scaled point when equilibrated).
  void export_point(Solution& sol) noexcept {
    if (!scaled_) {
      write_point(sol);
      return;
    }
    write_point(ssol_);
    equil_.to_original(ssol_, sol);
  }

  Settings settings_;
  int n_, neq_, nin_;
  int nact_ = 0;
  int inner_total_ = 0;
  static constexpr int kContractRounds = 10;  // outer rounds past ProxQP's test while the contract is not met
  double rho_ = 0.0, mu_eq_ = 0.0, mu_in_ = 0.0, hnorm_ = 0.0;
  bool have_mu_ = false, factored_ = false;
  bool scaled_ = false;  // this solve runs on equil_.scaled()
  SolveInfo* info_ = nullptr;

  BigVec<NV> x_, xe_, grad_, dx_, zb_, zbe_, hdx_, hx_, tmp_n_;
  BigVec<NEQ> y_, ye_, ax_, adx_;
  BigVec<NIN> z_, ze_, cx_, cdx_;
  BigMat<NK, NK> L_;
  BigMat<NV, NV> M_, AtA_;
  BlockedCholesky<NV> llt_;
  DenseKktWorkspace<NV, NEQ, NIN> kkt_ws_;
  bool primal_ = false, force_primal_dual_ = false, ata_ready_ = false;
  BigVec<NK> D_, work_, rhs_;
  BigIntVec<NIN> act_, fact_act_, rowmap_;
  BigIntVec<NV> actb_, fact_actb_;
  BigVec<NB> bp_a_, bp_c0_, bp_c1_;
  BigIntVec<NB> bp_i_;
  DenseEquilibration<NV, NEQ, NIN> equil_;
  Solution ssol_;  // the iterate in the scaled space
};

}  // namespace legqp::detail
