#pragma once
/// \file goldfarb_idnani.hpp
/// \brief GoldfarbIdnani: the dual active-set method of Goldfarb and Idnani (1983), eiquadprog-class, for DenseQp.
///
/// Method (solver-notes.md §3): with H = L L' the solver keeps J = L^{-T} Q and an upper triangular R such that
/// the first q columns of J span the transformed normals of the q active constraints. A violated row is added by
/// a primal-dual step along z = J2 J2' n (primal) and r = R^{-1} J1' n (dual); a blocking active row is dropped.
/// J and R are updated by Givens rotations, never refactorised. Differences from eiquadprog: two-sided rows and
/// bounds are one row with a side; fixed variables (lb == ub) are substituted out; equalities are added by
/// rotations, then the point and multipliers follow in closed form; a previous active set can be reused (warm
/// start); a singular (semidefinite) H is solved through a proximal-point outer loop (`auto_regularization`, or
/// `regularization` to force it), an indefinite one is kNotConvex.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "legqp/core/numeric.hpp"
#include "legqp/core/solver.hpp"
#include "legqp/core/status.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/core/timer.hpp"
#include "legqp/qp/dense_qp.hpp"
#include "legqp/solvers/dense/detail/das_driver.hpp"

namespace legqp {

/// \brief Settings of GoldfarbIdnani; eiquadprog's value beside each field.
struct GoldfarbIdnaniSettings {
  /// eiquadprog DEFAULT_MAX_ITER 1000 (the paper's controller, ARC-OPT, sets 100). Counts added and dropped rows.
  int max_iter = 1000;
  double time_budget_s = 0.0;  ///< wall-time budget, 0 = none (eiquadprog has none)
  /// Largest accepted row violation in the original units. eiquadprog stops when the sum of violations is
  /// below m * eps * c1 * c2 * 100 (c1 = trace H, c2 = trace J), a scale-dependent test users report as premature.
  double feas_tol = 1e-9;
  /// A row whose normal is this close to the span of the active normals (squared sine of the angle) is
  /// treated as linearly dependent. eiquadprog: |d_q| <= eps * ||R|| and z'z <= eps.
  double dependence_tol = 1e-12;
  /// > 0: H + regularization * max(1, max H_ii) I in a proximal-point outer loop, always. 0: see
  /// auto_regularization.
  double regularization = 0.0;
  /// legqp, not eiquadprog: used when regularization == 0 and H is singular but not indefinite (DAQP's automatic
  /// proximal term): the proximal loop runs with auto_regularization * max(1, max H_ii), so a convex QP with a
  /// semidefinite H (an LP, a cost on a subset of the variables) is solved. <= 0: eiquadprog's behaviour, a
  /// singular H gives kNotConvex. An indefinite H is kNotConvex either way.
  double auto_regularization = 1e-6;
  double eta_prox = 1e-6;        ///< proximal loop stops when ||x_k+1 - x_k||_inf <= eta_prox max(1, ||x||_inf)
  double chol_sing_rel = 1e-12;  ///< Cholesky pivot below this * max(1, max H_ii) marks H singular
  /// H, A and C (and the fixed variables) are those of the previous solve: keep L^{-T} (eiquadprog's
  /// is_inverse_provided_) and, with WarmStart::kPrimalDual, the J, R of the last active set. Only g, b and the
  /// bounds are then read and validated; a change in which variables are fixed is detected and refactorises.
  bool reuse_matrices = false;
  /// legqp's status contract: kSolved only when all four KKT residuals of the problem are within this
  /// (eiquadprog has no such test; a point outside it is kSolvedInaccurate).
  double kkt_tol = 1e-6;
  /// Ruiz equilibration rounds (0: the data as given), applied only when the KKT matrix's nonzero column or row
  /// norms span more than `scaling_spread` (0: always); the solution and the contract stay the original's
  /// (docs/status.md, "Scaling").
  int scaling_rounds = 10;
  double scaling_spread = 1e3;  ///< see scaling_rounds
};

/// \brief Goldfarb-Idnani dual active-set solver for `DenseQp<NV, NEQ, NIN>` (H positive definite).
///
/// Warm start: `WarmStart::kPrimalDual` re-adds the active set this object kept from its previous solve (with
/// `reuse_matrices`, its J and R as they were), or, before any solve, the rows with positive multipliers in the
/// solution argument. The point and multipliers for that set follow in closed form; rows whose multipliers come
/// out negative are dropped before the usual iteration starts. `kPrimal` and `kNone` start cold (from the
/// unconstrained minimiser on the equality manifold).
///
/// Statuses: kPrimalInfeasible when no step length is finite (the dual is unbounded); kNotConvex when H is
/// indefinite, or singular with both regularisations off; kDualInfeasible in the proximal loop, when the
/// iterates follow a verified recession direction.
template <class Qp>
class GoldfarbIdnani;

template <int NV, int NEQ, int NIN>
class GoldfarbIdnani<DenseQp<NV, NEQ, NIN>>
    : private detail::DasDriver<GoldfarbIdnani<DenseQp<NV, NEQ, NIN>>, NV, NEQ, NIN> {
  using Base = detail::DasDriver<GoldfarbIdnani<DenseQp<NV, NEQ, NIN>>, NV, NEQ, NIN>;
  friend Base;
  using Base::eps_, Base::iters_, Base::keep_con_, Base::keep_mu_, Base::keep_side_, Base::nkeep_, Base::red_,
      Base::x_, Base::geff_, Base::push_keep;

 public:
  using Problem = DenseQp<NV, NEQ, NIN>;
  using Solution = DenseSolution<NV, NEQ, NIN>;
  using Settings = GoldfarbIdnaniSettings;
  using Reduced = detail::DasReducedQp<NV, NEQ, NIN>;
  static constexpr int kRows = Reduced::kMaxRows;

  explicit GoldfarbIdnani(int nv = NV, int neq = NEQ, int nin = NIN, const Settings& settings = {})
      : Base(nv, neq, nin, nv + 1), settings_(settings) {
    allocate(Rc_, nv, nv);
    allocate(J0_, nv, nv);
    allocate(J_, nv, nv);
    allocate(R_, nv, nv);
    allocate(np_, nv);
    allocate(d_, nv);
    allocate(z_, nv);
    allocate(r_, nv);
    allocate(w_, nv);
    allocate(u_, nv);
    detail::das_allocate_idx(ws_con_, nv);
    detail::das_allocate_idx(ws_dir_, nv);
    detail::das_allocate_idx(ws_imm_, nv);
    detail::das_allocate_idx(active_, neq + nin + nv);
  }

  Settings& settings() noexcept { return settings_; }
  const Settings& settings() const noexcept { return settings_; }
  /// Number of active rows after the last solve.
  [[nodiscard]] int active_set_size() const noexcept { return q_; }

  /// Solves qp without heap allocation; see the class comment for warm-start semantics.
  SolveInfo solve(const Problem& qp, Solution& sol, WarmStart ws = WarmStart::kNone) noexcept {
    return this->run(qp, sol, ws, settings_);
  }
  /// The status contract's tolerances: `kkt_tol` for all four residuals.
  [[nodiscard]] KktTolerance kkt_tolerance() const noexcept { return KktTolerance::uniform(settings_.kkt_tol); }

 private:
  // H (+ shift) = Rc' Rc; J0 = Rc^{-1} (so that J0 J0' = H^{-1}).
  Status factor(SolveInfo& info) noexcept {
    ++info.factorizations;
    const int n = red_.nf();
    double dmax = 1.0;
    for (int j = 0; j < n; ++j) dmax = std::max(dmax, std::abs(red_.H(j, j)));
    double shift = settings_.regularization > 0.0 ? settings_.regularization * dmax : 0.0;
    detail::CholResult c = detail::cholesky_upper_floored(red_.H, shift, n, settings_.chol_sing_rel, Rc_);
    if (c == detail::CholResult::kSingular && shift == 0.0 && settings_.auto_regularization > 0.0) {
      shift = settings_.auto_regularization * dmax;
      c = detail::cholesky_upper_floored(red_.H, shift, n, settings_.chol_sing_rel, Rc_);
      ++info.factorizations;
    }
    if (c != detail::CholResult::kOk) return Status::kNotConvex;
    for (int j = 0; j < n; ++j) {
      J0_.col(j).head(n).setZero();
      J0_(j, j) = 1.0;
      Rc_.topLeftCorner(j + 1, j + 1).template triangularView<Eigen::Upper>().solveInPlace(J0_.col(j).head(j + 1));
    }
    eps_ = shift;
    return Status::kSolved;
  }

  // Driver hooks: starting active set (hot: J, R as the previous solve left them), inner solve, multipliers.
  void start(WarmStart ws, const Solution&, bool hot) noexcept {
    if (hot) {
      drop_unusable();
    } else {
      build_active_set(ws == WarmStart::kPrimalDual);
    }
  }
  Status inner(const Stopwatch& sw) noexcept { return iterate(sw); }
  // Slot form n'x >= b with u >= 0: the multiplier of a x is -dir * u.
  void scatter(Solution& sol) const noexcept {
    for (int s = 0; s < q_; ++s) red_.scatter_multiplier(ws_con_[s], -double(ws_dir_[s]) * u_[s], sol);
  }

  // ---- active set ---------------------------------------------------------------------------------------------
  // Normal of the constraint in slot form n'x >= b: dir = +1 for the lower side (a x >= l), -1 for the upper.
  double load_normal(int con, int dir) noexcept {
    red_.row(con, np_);
    const int n = red_.nf();
    if (dir < 0) np_.head(n) = -np_.head(n);
    return dir > 0 ? red_.lower(con) : -red_.upper(con);
  }

  // d = J' n_p (bounds: one row of J).
  void compute_d(int con, int dir) noexcept {
    const int n = red_.nf();
    if (red_.is_bound(con)) {
      d_.head(n) = J_.row(red_.bound_var(con)).head(n).transpose() * double(dir);
    } else {
      d_.head(n).noalias() = J_.topLeftCorner(n, n).transpose() * np_.head(n);
    }
  }

  // Appends the row whose d = J'n is in d_: rotations zero d(q+1..n-1) into J, d(0..q) becomes R's new column.
  // False (nothing changed in R, q) when the row depends on the active ones.
  bool add_row(int con, int dir, bool imm, double u0) noexcept {
    const int n = red_.nf(), q = q_;
    if (q >= n) return false;
    const double dnorm2 = d_.head(n).squaredNorm();
    if (!(d_.segment(q, n - q).squaredNorm() > settings_.dependence_tol * dnorm2)) return false;
    for (int j = n - 1; j > q; --j) {
      const double a = d_[j - 1], b = d_[j];
      if (b == 0.0) continue;
      const double h = std::hypot(a, b);
      const double c = a / h, s = b / h;
      d_[j - 1] = h;
      d_[j] = 0.0;
      rotate_columns(J_, j - 1, j, c, s, n);
    }
    R_.col(q).head(q + 1) = d_.head(q + 1);
    ws_con_[q] = con;
    ws_dir_[q] = dir;
    ws_imm_[q] = imm ? 1 : 0;
    u_[q] = u0;
    active_[con] = q + 1;
    ++q_;
    return true;
  }

  // col_a <- c col_a + s col_b, col_b <- -s col_a + c col_b over the first n rows.
  template <class M>
  void rotate_columns(M& m, int ca, int cb, double c, double s, int n) noexcept {
    for (int k = 0; k < n; ++k) {
      const double a = m(k, ca), b = m(k, cb);
      m(k, ca) = c * a + s * b;
      m(k, cb) = -s * a + c * b;
    }
  }

  // Drops slot l: R loses column l, rotations restore the triangle, J's columns follow.
  void drop_row(int l) noexcept {
    const int n = red_.nf(), q = q_;
    active_[ws_con_[l]] = 0;
    for (int c = l; c < q - 1; ++c) {
      R_.col(c).head(c + 2) = R_.col(c + 1).head(c + 2);
      ws_con_[c] = ws_con_[c + 1];
      ws_dir_[c] = ws_dir_[c + 1];
      ws_imm_[c] = ws_imm_[c + 1];
      u_[c] = u_[c + 1];
      active_[ws_con_[c]] = c + 1;
    }
    for (int j = l; j < q - 1; ++j) {
      const double a = R_(j, j), b = R_(j + 1, j);
      if (b == 0.0) continue;
      const double h = std::hypot(a, b);
      const double c = a / h, s = b / h;
      R_(j, j) = h;
      R_(j + 1, j) = 0.0;
      for (int k = j + 1; k < q - 1; ++k) {
        const double ra = R_(j, k), rb = R_(j + 1, k);
        R_(j, k) = c * ra + s * rb;
        R_(j + 1, k) = -s * ra + c * rb;
      }
      rotate_columns(J_, j, j + 1, c, s, n);
    }
    --q_;
  }

  void build_active_set(bool use_keep) noexcept {
    const int n = red_.nf();
    J_.topLeftCorner(n, n) = J0_.topLeftCorner(n, n);
    q_ = 0;
    active_.setZero();
    for (int i = 0; i < red_.neq() + red_.nin(); ++i) {
      if (!red_.immutable(i)) continue;
      load_normal(i, 1);
      compute_d(i, 1);
      add_row(i, 1, true, 0.0);  // a dependent row is skipped; the scan adds it back if it is violated
    }
    if (use_keep) {
      for (int k = 0; k < nkeep_; ++k) {
        const int i = red_.from_original(keep_con_[k]);
        if (i < 0 || active_[i] || red_.immutable(i)) continue;
        const auto side = static_cast<detail::DasSide>(keep_side_[k]);
        if (side != detail::DasSide::kLower && side != detail::DasSide::kUpper) continue;
        const int dir = side == detail::DasSide::kLower ? 1 : -1;
        if (!std::isfinite(dir > 0 ? red_.lower(i) : red_.upper(i))) continue;
        load_normal(i, dir);
        compute_d(i, dir);
        add_row(i, dir, false, keep_mu_[k]);
      }
    }
  }

  void drop_unusable() noexcept {
    for (int s = q_ - 1; s >= 0; --s) {
      const int con = ws_con_[s];
      const bool imm = red_.immutable(con);
      const double bnd = ws_dir_[s] > 0 ? red_.lower(con) : red_.upper(con);
      if (imm != (ws_imm_[s] != 0) || !std::isfinite(bnd)) drop_row(s);
    }
  }

  void save_keep() noexcept {
    nkeep_ = 0;
    for (int s = 0; s < q_; ++s) {
      if (ws_imm_[s]) continue;
      push_keep(red_.to_original(ws_con_[s]), ws_dir_[s] > 0 ? detail::DasSide::kLower : detail::DasSide::kUpper,
                u_[s]);
    }
  }

  // Point and multipliers of the current active set in closed form:
  // x = -J2 J2' g + J1 R^{-T} b_A,  u = R^{-1} J1' (H x + g).
  void point_from_active_set() noexcept {
    const int n = red_.nf(), q = q_;
    w_.head(n - q).noalias() = J_.block(0, q, n, n - q).transpose() * geff_.head(n);
    x_.head(n).noalias() = -J_.block(0, q, n, n - q) * w_.head(n - q);
    if (q > 0) {
      for (int s = 0; s < q; ++s) r_[s] = ws_dir_[s] > 0 ? red_.lower(ws_con_[s]) : -red_.upper(ws_con_[s]);
      R_.topLeftCorner(q, q).transpose().template triangularView<Eigen::Lower>().solveInPlace(r_.head(q));
      x_.head(n).noalias() += J_.leftCols(q).topRows(n) * r_.head(q);
      w_.head(n).noalias() = red_.H.topLeftCorner(n, n) * x_.head(n);
      w_.head(n) += geff_.head(n) + eps_ * x_.head(n);  // gradient of the shifted inner problem
      u_.head(q).noalias() = J_.leftCols(q).topRows(n).transpose() * w_.head(n);
      R_.topLeftCorner(q, q).template triangularView<Eigen::Upper>().solveInPlace(u_.head(q));
    }
  }

  // ---- the dual iteration -------------------------------------------------------------------------------------
  Status iterate(const Stopwatch& sw) noexcept {
    const int n = red_.nf();
    // Start: point of the current set; drop inequality rows with negative multipliers until all are >= 0.
    for (;;) {
      point_from_active_set();
      int worst = -1;
      double umin = 0.0;
      for (int s = 0; s < q_; ++s)
        if (!ws_imm_[s] && u_[s] < umin) {
          umin = u_[s];
          worst = s;
        }
      if (worst < 0) break;
      drop_row(worst);
      ++iters_;
    }
    for (;;) {
      detail::DasSide side = detail::DasSide::kLower;
      double viol = 0.0;
      const int p = red_.most_violated(x_, active_, settings_.feas_tol, side, viol);
      if (p < 0) return Status::kSolved;
      const int dir = side == detail::DasSide::kLower ? 1 : -1;
      const bool imm = red_.immutable(p);
      const double bp = load_normal(p, dir);
      double up = 0.0;
      for (;;) {
        if (iters_ >= settings_.max_iter) return Status::kMaxIterations;
        if (settings_.time_budget_s > 0.0 && sw.exceeded(settings_.time_budget_s)) return Status::kTimeLimit;
        ++iters_;
        const int q = q_;
        compute_d(p, dir);
        // Primal direction z = J2 d2, dual direction r = R^{-1} d1.
        z_.head(n).noalias() = J_.block(0, q, n, n - q) * d_.segment(q, n - q);
        if (q > 0) {
          r_.head(q) = d_.head(q);
          R_.topLeftCorner(q, q).template triangularView<Eigen::Upper>().solveInPlace(r_.head(q));
        }
        int l = -1;
        double t1 = kInf;
        for (int s = 0; s < q; ++s) {
          if (ws_imm_[s] || !(r_[s] > 0.0)) continue;
          const double t = u_[s] / r_[s];
          if (t < t1) {
            t1 = t;
            l = s;
          }
        }
        const double zn = z_.head(n).dot(np_.head(n));
        const bool dependent = !(d_.segment(q, n - q).squaredNorm() > settings_.dependence_tol * d_.head(n).squaredNorm());
        const double slack = bp - np_.head(n).dot(x_.head(n));  // > 0 while p is violated
        const double t2 = (!dependent && zn > 0.0) ? std::max(0.0, slack) / zn : kInf;
        const double t = std::min(t1, t2);
        if (!std::isfinite(t)) return Status::kPrimalInfeasible;
        if (q > 0) u_.head(q) -= t * r_.head(q);
        up += t;
        if (t2 == kInf) {  // pure dual step: p depends on the active rows
          drop_row(l);
          continue;
        }
        x_.head(n) += t * z_.head(n);
        if (t2 <= t1) {
          if (!add_row(p, dir, imm, up)) {
            // Numerically dependent after the full step: p is satisfied now; recompute the point exactly.
            point_from_active_set();
          }
          break;
        }
        drop_row(l);
      }
    }
  }

  Settings settings_;
  BigMat<NV, NV> Rc_, J0_, J_, R_;  // Cholesky factor, its inverse, the working J and the active-set triangle
  BigVec<NV> np_, d_, z_, r_, w_, u_;
  BigIntVec<NV> ws_con_, ws_dir_, ws_imm_;
  BigIntVec<kRows> active_;
  int q_ = 0;
};

/// GoldfarbIdnani takes dense QPs only.
template <>
struct solver_traits<GoldfarbIdnani> {
  static constexpr bool accepts_ocp = false;
  static constexpr bool accepts_dense = true;
};

}  // namespace legqp
