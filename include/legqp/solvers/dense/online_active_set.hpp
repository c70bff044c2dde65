#pragma once
/// \file online_active_set.hpp
/// \brief OnlineActiveSet: a parametric (homotopy) primal active-set dense QP solver (qpOASES-class).
///
/// Every solve follows the straight line in data space from a QP whose solution is known to the QP asked for:
/// the gradient g and every bound (b, lg/ug, lb/ub) move together with a homotopy parameter tau in [0, 1]. On each
/// piece of the line the working set W is fixed and the primal-dual solution moves linearly; a ratio test finds the
/// first point where an inactive constraint becomes binding (primal blocking, it enters W) or an active multiplier
/// reaches zero (dual blocking, it leaves W). At tau = 1 the solution of the new QP is reached.
///
/// - Hot start (`WarmStart::kPrimalDual` after a solved QP with the same matrices): the line starts at the previous
///   QP, whose data, solution, working set and factorisations the solver keeps, as qpOASES's `hotstart`.
///   With changed matrices the previous working set is refactorised and an auxiliary QP built around the previous
///   solution (qpOASES's SQProblem hot start).
/// - Cold start: the line starts at an auxiliary QP with x = 0 (or x = lb with `InitialStatus::kLower`), zero
///   multipliers and a working set of the equality-type constraints (A rows, rows with lg = ug, fixed variables),
///   for which g and the bounds are constructed so that this point is optimal (qpOASES's `solveInitialQP`).
///
/// Factorisations (null-space method, as qpOASES's TQ / R): an orthogonal Q = [Z Y] with G_W Z = 0 and
/// G_W Y = T lower triangular, and the Cholesky factor R of the projected Hessian Z'HZ. A constraint entering or
/// leaving W updates Q, T and R with Givens rotations in O(n^2); nothing is refactorised along the path.
/// Every row (general rows and variable bounds) is one row of G_W; a bound's row is a unit vector.
///
/// Linear dependence: a blocking constraint that depends on W is exchanged with the active constraint whose
/// multiplier reaches zero first (qpOASES's ensureLI); when none can leave, the constraints admit no point on the
/// homotopy line and the solve ends `kPrimalInfeasible`.
/// Semidefinite H: with `enable_regularisation` (on by default and in the MPC preset; qpOASES has it off by default)
/// a zero curvature on the null space switches to H + eps_reg I, eps_reg = eps_regularisation * |H|_F, followed by
/// `num_regularisation_steps` proximal re-solves that remove the bias; without it (`qpoases_defaults()`) the solve
/// ends `kNotConvex` on a convex problem with a singular H.
/// Unbounded problems: infinite bound sides are replaced by far bounds (+-1e6, grown x1e3 while active,
/// `enable_far_bounds`); a far bound still active at `max_far_bounds` gives `kDualInfeasible`.
/// Degenerate points: ramping of the cold-start auxiliary QP (`enable_ramping`), and a restart from a ramped auxiliary
/// QP after a run of zero-length steps. A path ending at a point that violates the real constraints is retried cold,
/// then reported `kNumericalFailure`.
/// Not implemented from qpOASES: flipping bounds, full LI tests; the presets behave as with those off.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "legqp/core/numeric.hpp"
#include "legqp/core/solver.hpp"
#include "legqp/core/status.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/core/timer.hpp"
#include "legqp/qp/dense_qp.hpp"
#include "legqp/solvers/dense/detail/dense_input.hpp"

namespace legqp {

/// \brief Settings of OnlineActiveSet. Defaults are qpOASES's default option set (`Options::setToDefault`);
/// `mpc()` gives its MPC set (`setToMPC`). EPS is the double machine epsilon 2.221e-16 (solver-notes §5.2).
struct OnlineActiveSetSettings {
  /// Initial status of the variable bounds in a cold start (qpOASES initialStatusBounds).
  enum class InitialStatus { kInactive, kLower };

  int max_iter = 0;                       ///< working-set changes per solve (qpOASES nWSR); 0 = 5 (n + neq + nin)
  double time_budget_s = 0.0;             ///< wall-time budget (qpOASES cputime), 0 = none; stops when the next
                                          ///< change would exceed it (1.25 x the mean time per change)
  double termination_tolerance = 5e6 * kEps;  ///< relative homotopy length counted as done (5e6 EPS; MPC 1e9 EPS)
  double bound_tolerance = 1e6 * kEps;    ///< feasibility slack of the final point (qpOASES boundTolerance 1e6 EPS)
  double eps_num = -1e3 * kEps;           ///< ratio-test numerator tolerance (qpOASES epsNum -1e3 EPS)
  double eps_den = 1e3 * kEps;            ///< ratio-test denominator tolerance (qpOASES epsDen 1e3 EPS)
  double eps_li_tests = 1e5 * kEps;       ///< linear-independence test (qpOASES epsLITests 1e5 EPS)
  double eps_nzc_tests = 3e3 * kEps;      ///< nonzero-curvature test (qpOASES epsNZCTests 3e3 EPS)
  bool enable_ramping = true;             ///< strictly complementary auxiliary QP at a cold start (qpOASES TRUE; MPC FALSE)
  double initial_ramping = 0.5;           ///< (qpOASES initialRamping 0.5)
  double final_ramping = 1.0;             ///< (qpOASES finalRamping 1.0)
  bool enable_far_bounds = true;          ///< far bounds for infinite sides (qpOASES enableFarBounds TRUE)
  double initial_far_bounds = 1e6;        ///< (qpOASES initialFarBounds 1e6)
  double grow_far_bounds = 1e3;           ///< (qpOASES growFarBounds 1e3)
  double max_far_bounds = 1e12;           ///< far bound at which an active one means unbounded (legqp; see file doc)
  /// Regularise a semidefinite H (legqp TRUE, so that a convex problem is solved at the defaults; qpOASES FALSE;
  /// MPC TRUE).
  bool enable_regularisation = true;
  double eps_regularisation = 1e3 * kEps; ///< (qpOASES epsRegularisation 1e3 EPS)
  int num_regularisation_steps = 1;       ///< proximal re-solves after regularising (legqp 1; qpOASES 0; MPC 1)
  int enable_drift_correction = 1;        ///< recompute x, multipliers every k changes, 0 = never (qpOASES 1; MPC 0)
  int enable_cholesky_refactorisation = 0;  ///< refactorise Z'HZ every k changes, 0 = never (qpOASES 0)
  InitialStatus initial_status_bounds = InitialStatus::kLower;  ///< (qpOASES ST_LOWER; MPC ST_INACTIVE)
  int num_refinement_steps = 1;           ///< iterative refinement of each step (qpOASES 1; MPC 0)
  double eps_iter_ref = 1e2 * kEps;       ///< refinement stops below this relative residual (qpOASES epsIterRef 1e2 EPS)
  /// legqp, not qpOASES: test H for negative curvature (a Cholesky of H + 1e-10 scale I) whenever the matrices
  /// change, so that an indefinite H is kNotConvex even where the solution sits at a vertex (qpOASES tests curvature
  /// on its working set's null space only). Costs n^3/3 flops per new H.
  bool check_convexity = true;
  /// legqp's status contract: kSolved only when all four KKT residuals of the problem are within this (qpOASES
  /// has no such test; a point outside it is kSolvedInaccurate).
  double kkt_tol = 1e-6;

  static constexpr double kEps = std::numeric_limits<double>::epsilon();

  /// legqp's defaults: qpOASES's default option set with its regularisation of a semidefinite H switched on (one
  /// proximal re-solve), so that convex problems are not refused as `kNotConvex`.
  static OnlineActiveSetSettings defaults() noexcept { return {}; }
  /// qpOASES's default option set exactly (no regularisation: a singular H ends `kNotConvex`).
  static OnlineActiveSetSettings qpoases_defaults() noexcept {
    OnlineActiveSetSettings s;
    s.enable_regularisation = false;
    s.num_regularisation_steps = 0;
    return s;
  }
  /// qpOASES's MPC option set (setToMPC = setToFast): ramping off, regularisation on, drift correction and
  /// refinement off, looser termination, bounds start inactive. (Flipping bounds and NZC tests, which it switches
  /// off, are not implemented here.)
  static OnlineActiveSetSettings mpc() noexcept {
    OnlineActiveSetSettings s;
    s.termination_tolerance = 1e9 * kEps;
    s.enable_ramping = false;
    s.enable_regularisation = true;
    s.num_regularisation_steps = 1;
    s.enable_drift_correction = 0;
    s.enable_cholesky_refactorisation = 0;
    s.initial_status_bounds = InitialStatus::kInactive;
    s.num_refinement_steps = 0;
    return s;
  }
  /// qpOASES's reliable option set (setToReliable): refactorise every change, two refinement steps.
  static OnlineActiveSetSettings reliable() noexcept {
    OnlineActiveSetSettings s;
    s.enable_cholesky_refactorisation = 1;
    s.num_refinement_steps = 2;
    return s;
  }
};

/// \brief Parametric online active-set solver over `DenseQp<NV, NEQ, NIN>` (qpOASES-class). See the file comment.
///
/// Constraint "items" are numbered: [0, neq) equality rows, [neq, neq + nin) inequality rows, then the nv bounds.
/// All memory is taken in the constructor; `solve()` does not allocate.
template <class Qp>
class OnlineActiveSet {
 public:
  using Problem = Qp;
  using Solution = DenseSolution<Qp::kNv, Qp::kNeq, Qp::kNin>;
  using Settings = OnlineActiveSetSettings;

  static constexpr int NV = Qp::kNv, NEQ = Qp::kNeq, NIN = Qp::kNin;
  static constexpr int NM = (NV == Dynamic || NEQ == Dynamic || NIN == Dynamic) ? Dynamic : NV + NEQ + NIN;
  // With NEQ or NIN fixed at 0, A or C is a zero-size fixed Eigen matrix whose row() is an ill-formed static assert
  // even on a branch that never runs: the row accessors below test these with `if constexpr` first.
  static constexpr bool kHasEq = NEQ != 0, kHasIneq = NIN != 0;

  explicit OnlineActiveSet(int nv = NV, int neq = NEQ, int nin = NIN, const Settings& settings = {})
      : settings_(settings), n_(size_or(NV, nv)), neq_(size_or(NEQ, neq)), nin_(size_or(NIN, nin)),
        kkt_ws_(n_, neq_, nin_) {
    m_ = neq_ + nin_ + n_;
    allocate(H_, n_, n_);
    allocate(A_, neq_, n_);
    allocate(C_, nin_, n_);
    allocate(Q_, n_, n_);
    allocate(psd_, n_, n_);
    allocate(T_, n_, n_);
    allocate(R_, n_, n_);
    for (auto* v : {&x_, &dx_, &gc_, &gt_, &dg_, &t1_, &t2_, &u_, &w_, &lam_, &dlam_, &rb_, &xprev_, &res_g_, &rb_corr_,
                    &corr_x_, &corr_l_})
      allocate(*v, n_);
    for (auto* v : {&lc_, &uc_, &lt_, &ut_, &rv_, &rdx_, &rnorm_}) allocate(*v, m_);
    allocate(st_, m_);
    allocate(eqtype_, m_);
    allocate(ws_, n_);
  }

  Settings& settings() noexcept { return settings_; }
  const Settings& settings() const noexcept { return settings_; }
  /// True when the solver holds a solved QP to hot-start from.
  [[nodiscard]] bool has_hot_start() const noexcept { return hot_; }
  /// Size of the working set after the last solve.
  [[nodiscard]] int working_set_size() const noexcept { return k_; }

  /// The status contract's tolerances: `kkt_tol` for all four residuals.
  [[nodiscard]] KktTolerance kkt_tolerance() const noexcept { return KktTolerance::uniform(settings_.kkt_tol); }

  SolveInfo solve(const Problem& qp, Solution& sol, WarmStart ws = WarmStart::kNone) noexcept {
    clock_.restart();
    info_ = SolveInfo{};
    iter_ = 0;
    zero_steps_ = 0;
    max_iter_ = settings_.max_iter > 0 ? settings_.max_iter : 5 * (n_ + neq_ + nin_);
    if (!detail::dense_input_ok(qp, sol, n_, neq_, nin_)) {
      hot_ = false;
      return finish(qp, sol, Status::kInvalidInput, false);
    }
    const bool same_matrices = hot_ && H_ == qp.H && A_ == qp.A && C_ == qp.C;
    if (!same_matrices) {
      H_ = qp.H;
      A_ = qp.A;
      C_ = qp.C;
      for (int i = 0; i < m_; ++i) rnorm_[i] = row_norm1(i);
      if (settings_.check_convexity && !hessian_convex()) {
        hot_ = false;
        return finish(qp, sol, Status::kNotConvex, false);
      }
    }
    far_ = settings_.enable_far_bounds ? settings_.initial_far_bounds : kInf;
    set_targets(qp, qp.g);
    Status st = Status::kSolved;
    const bool hot = ws == WarmStart::kPrimalDual && hot_;
    if (hot && same_matrices && consistent_hot_start()) {
      // qpOASES hotstart: path from the previous QP (current data, x, multipliers, W and factorisations kept).
      far_ = std::max(far_, far_used_);
      set_targets(qp, qp.g);
    } else if (hot) {
      st = start_from_previous(qp);
    } else if (ws != WarmStart::kNone && legqp::all_finite(sol.x) && sol.all_finite()) {
      st = start_from_solution(qp, sol, ws == WarmStart::kPrimalDual);
    } else {
      st = start_cold(qp);
    }
    hot_ = false;
    if (st == Status::kSolved) st = homotopy_with_safeguards(qp);
    // Safeguard: a path that ends at a point violating the real constraints (seen after starts from a given point
    // on nearly infeasible data) is not a solution; retry once from a cold start, then report the failure.
    if (st == Status::kSolved && !primal_feasible(qp)) {
      st = start_cold(qp);
      if (st == Status::kSolved) st = homotopy_with_safeguards(qp);
      if (st == Status::kSolved && !primal_feasible(qp)) st = Status::kNumericalFailure;
    }
    return finish(qp, sol, st, true);
  }

 private:
  using Mat_nn = BigMat<NV, NV>;

  // ---------------------------------------------------------------- data access
  [[nodiscard]] bool is_bound(int i) const noexcept { return i >= neq_ + nin_; }
  // Lower and upper side of item i in the problem as given (l == u for equality rows).
  void item_bounds(const Problem& qp, int i, double& l, double& u) const noexcept {
    if (i < neq_) {
      l = u = qp.b[i];
    } else if (i < neq_ + nin_) {
      l = qp.lg[i - neq_];
      u = qp.ug[i - neq_];
    } else {
      l = qp.lb[i - neq_ - nin_];
      u = qp.ub[i - neq_ - nin_];
    }
  }
  template <class V>
  [[nodiscard]] double rdot(int i, const V& v) const noexcept {
    if constexpr (kHasEq) {
      if (i < neq_) return A_.row(i).dot(v);
    }
    if constexpr (kHasIneq) {
      if (i < neq_ + nin_) return C_.row(i - neq_).dot(v);
    }
    return v[i - neq_ - nin_];
  }
  template <class V>
  void raxpy(int i, double a, V& out) const noexcept {
    if constexpr (kHasEq) {
      if (i < neq_) {
        out += a * A_.row(i).transpose();
        return;
      }
    }
    if constexpr (kHasIneq) {
      if (i < neq_ + nin_) {
        out += a * C_.row(i - neq_).transpose();
        return;
      }
    }
    out[i - neq_ - nin_] += a;
  }
  [[nodiscard]] double row_norm1(int i) const noexcept {
    if constexpr (kHasEq) {
      if (i < neq_) return A_.row(i).template lpNorm<1>();
    }
    if constexpr (kHasIneq) {
      if (i < neq_ + nin_) return C_.row(i - neq_).template lpNorm<1>();
    }
    return 1.0;
  }
  // out = Q' r_i
  template <class V>
  void qt_row(int i, V& out) const noexcept {
    if constexpr (kHasEq) {
      if (i < neq_) {
        out.noalias() = Q_.transpose() * A_.row(i).transpose();
        return;
      }
    }
    if constexpr (kHasIneq) {
      if (i < neq_ + nin_) {
        out.noalias() = Q_.transpose() * C_.row(i - neq_).transpose();
        return;
      }
    }
    out = Q_.row(i - neq_ - nin_).transpose();
  }
  // out = (H + eps_reg I) v
  template <class V, class O>
  void hmul(const V& v, O& out) const noexcept {
    out.noalias() = H_ * v;
    if (eps_reg_ > 0.0) out += eps_reg_ * v;
  }
  // All rows r_i x into rv_.
  void eval_rows(const BigVec<NV>& v, BigVec<NM>& out) const noexcept {
    if constexpr (kHasEq) {
      if (neq_ > 0) out.head(neq_).noalias() = A_ * v;
    }
    if constexpr (kHasIneq) {
      if (nin_ > 0) out.segment(neq_, nin_).noalias() = C_ * v;
    }
    out.tail(n_) = v;
  }

  // Target data of the QP (with far bounds for infinite sides) and the equality-type flags.
  void set_targets(const Problem& qp, const BigVec<NV>& g) noexcept {
    gt_ = g;
    for (int i = 0; i < m_; ++i) {
      double l, u;
      item_bounds(qp, i, l, u);
      eqtype_[i] = (l == u) ? 1 : 0;
      lt_[i] = finite_lower(l) ? l : -far_;
      ut_[i] = finite_upper(u) ? u : far_;
    }
    if (std::isfinite(far_)) far_used_ = far_;
  }
  [[nodiscard]] bool is_far_lower(const Problem& qp, int i) const noexcept {
    if (i < neq_) return false;
    return i < neq_ + nin_ ? !finite_lower(qp.lg[i - neq_]) : !finite_lower(qp.lb[i - neq_ - nin_]);
  }
  [[nodiscard]] bool is_far_upper(const Problem& qp, int i) const noexcept {
    if (i < neq_) return false;
    return i < neq_ + nin_ ? !finite_upper(qp.ug[i - neq_]) : !finite_upper(qp.ub[i - neq_ - nin_]);
  }

  // A hot start needs the previous equality-type items to still be equalities and vice versa.
  [[nodiscard]] bool consistent_hot_start() const noexcept {
    for (int i = 0; i < m_; ++i) {
      if (st_[i] == kFixed && !eqtype_[i]) return false;
      if (eqtype_[i] && st_[i] != kFixed && !(st_[i] == kInactive && lc_[i] == uc_[i])) return false;
      if (std::isfinite(lc_[i]) != std::isfinite(lt_[i]) || std::isfinite(uc_[i]) != std::isfinite(ut_[i]))
        return false;
    }
    return true;
  }

  // ---------------------------------------------------------------- factorisations
  static constexpr int kInactive = 0, kUpper = 1, kLower = -1, kFixed = 2;

  // Givens rotation (c, s) with c a + s b = h, -s a + c b = 0.
  static void givens(double a, double b, double& c, double& s, double& h) noexcept {
    if (b == 0.0) {
      c = 1.0;
      s = 0.0;
      h = a;
      return;
    }
    h = std::hypot(a, b);
    c = a / h;
    s = b / h;
  }

  // Cholesky R'R = Z'(H + eps I)Z of the current null space, in place; false on a non-positive pivot.
  bool factor_projected_hessian() noexcept {
    const int nz = nz_;
    for (int c = 0; c < nz; ++c) {
      hmul(Q_.col(c), t1_);
      R_.col(c).head(c + 1).noalias() = Q_.leftCols(c + 1).transpose() * t1_;
    }
    const double tol = curvature_tol();
    for (int j = 0; j < nz; ++j) {
      double d = R_(j, j);
      if (j > 0) d -= R_.col(j).head(j).squaredNorm();
      if (!(d > tol)) {
        if (eps_reg_ == 0.0 || negative_curvature(d)) return false;
        d = std::max(d, eps_reg_);  // regularised: the pivot is eps_reg in exact arithmetic
      }
      d = std::sqrt(d);
      R_(j, j) = d;
      const int rest = nz - j - 1;
      if (rest > 0) {
        if (j > 0)
          R_.row(j).segment(j + 1, rest).noalias() -= R_.col(j).head(j).transpose() * R_.block(0, j + 1, j, rest);
        R_.row(j).segment(j + 1, rest) /= d;
      }
      R_.col(j).segment(j + 1, n_ - j - 1).setZero();
    }
    ++info_.factorizations;
    return true;
  }
  // Whole-H convexity test, once per new H: Cholesky of H + delta I (delta = 1e-10 max(1, max |H_ii|)); a pivot
  // below -eps_nzc_tests * scale is negative curvature. The homotopy tests curvature only on the null space of its
  // working set, so without this an indefinite H whose solution sits at a vertex came back solved.
  bool hessian_convex() noexcept {
    const int n = n_;
    if (n == 0) return true;
    psd_ = H_;
    double scale = 1.0;
    for (int j = 0; j < n; ++j) scale = std::max(scale, std::abs(psd_(j, j)));
    psd_.diagonal().array() += 1e-10 * scale;
    const double neg = settings_.eps_nzc_tests * scale;
    for (int j = 0; j < n; ++j) {
      const double d = psd_(j, j);
      if (!(d >= -neg)) return false;  // NaN too
      const int r = n - j - 1;
      if (d <= 1e-14 * scale || r == 0) continue;  // a zero direction of a semidefinite H: nothing to eliminate
      psd_.col(j).tail(r) /= std::sqrt(d);
      for (int c = 0; c < r; ++c)
        psd_.col(j + 1 + c).tail(r - c) -= psd_(j + 1 + c, j) * psd_.col(j).tail(r - c);
    }
    return true;
  }
  // A pivot of Z'HZ this far below zero is negative curvature, which regularisation must not hide.
  [[nodiscard]] bool negative_curvature(double d) const noexcept {
    return d < -settings_.eps_nzc_tests * std::max(1.0, hnorm_);
  }
  [[nodiscard]] double curvature_tol() const noexcept {
    return eps_reg_ > 0.0 ? 0.5 * eps_reg_ : settings_.eps_nzc_tests * std::max(1.0, hnorm_);
  }

  // Appends item i to Q and T (and updates R when `with_r`); false if r_i depends on the working set.
  bool add_to_factors(int i, bool with_r) noexcept {
    const int k = k_, nz = nz_;
    qt_row(i, w_);
    const double wz = nz > 0 ? w_.head(nz).norm() : 0.0;
    if (!(wz > settings_.eps_li_tests * rnorm_[i])) return false;
    for (int j = 0; j + 1 < nz; ++j) {
      if (w_[j] == 0.0) continue;
      double c, s, h;
      givens(w_[j + 1], w_[j], c, s, h);
      // Columns (j, j+1) of Z: q_j' = c q_j - s q_{j+1}, q_{j+1}' = s q_j + c q_{j+1} zeroes w_j.
      for (int r = 0; r < n_; ++r) {
        const double a = Q_(r, j), b = Q_(r, j + 1);
        Q_(r, j) = c * a - s * b;
        Q_(r, j + 1) = s * a + c * b;
      }
      w_[j] = 0.0;
      w_[j + 1] = h;
      if (with_r) {
        for (int r = 0; r <= j + 1; ++r) {
          const double a = R_(r, j), b = R_(r, j + 1);
          R_(r, j) = c * a - s * b;
          R_(r, j + 1) = s * a + c * b;
        }
        // Restore triangularity with a row rotation on rows (j, j+1).
        double c2, s2, h2;
        givens(R_(j, j), R_(j + 1, j), c2, s2, h2);
        for (int col = j; col < nz; ++col) {
          const double a = R_(j, col), b = R_(j + 1, col);
          R_(j, col) = c2 * a + s2 * b;
          R_(j + 1, col) = -s2 * a + c2 * b;
        }
        R_(j + 1, j) = 0.0;
      }
    }
    // Last null-space column becomes the Y column of working-set position k (Q column n-1-k = nz-1).
    for (int j = 0; j < k; ++j) T_(k, j) = w_[n_ - 1 - j];
    T_(k, k) = w_[nz - 1];
    for (int j = k + 1; j < n_; ++j) T_(k, j) = 0.0;
    if (is_bound(i)) Q_.row(i - neq_ - nin_).head(nz - 1).setZero();  // keeps fixed variables exactly fixed
    ws_[k] = i;
    ++k_;
    --nz_;
    return true;
  }

  // Removes working-set position p from Q, T and R; false on zero curvature that cannot be regularised.
  bool remove_from_factors(int p) noexcept {
    const int k = k_;
    for (int r = p; r + 1 < k; ++r) {
      T_.row(r).head(k) = T_.row(r + 1).head(k);
      ws_[r] = ws_[r + 1];
      lam_[r] = lam_[r + 1];
    }
    T_.row(k - 1).head(k).setZero();
    // Row c of the shifted T has an entry at column c+1: rotate columns (c, c+1) of T (Q columns n-1-c, n-2-c).
    for (int c = p; c + 1 < k; ++c) {
      double cs, sn, h;
      givens(T_(c, c), T_(c, c + 1), cs, sn, h);
      for (int r = c; r + 1 < k; ++r) {
        const double a = T_(r, c), b = T_(r, c + 1);
        T_(r, c) = cs * a + sn * b;
        T_(r, c + 1) = -sn * a + cs * b;
      }
      T_(c, c + 1) = 0.0;
      const int qa = n_ - 1 - c, qb = n_ - 2 - c;
      for (int r = 0; r < n_; ++r) {
        const double a = Q_(r, qa), b = Q_(r, qb);
        Q_(r, qa) = cs * a + sn * b;
        Q_(r, qb) = -sn * a + cs * b;
      }
    }
    --k_;
    // Q column n-1-(k-1) = nz is the new null-space column: append it to R.
    const int nz = nz_;
    hmul(Q_.col(nz), t1_);
    u_.head(nz + 1).noalias() = Q_.leftCols(nz + 1).transpose() * t1_;
    if (nz > 0) R_.topLeftCorner(nz, nz).template triangularView<Eigen::Upper>().transpose().solveInPlace(u_.head(nz));
    double d = u_[nz] - (nz > 0 ? u_.head(nz).squaredNorm() : 0.0);
    ++nz_;
    R_.col(nz).head(nz) = u_.head(nz);
    R_.row(nz).head(nz).setZero();
    if (!(d > curvature_tol())) {
      // Negative curvature is not regularised away: the problem is not convex.
      if (!settings_.enable_regularisation || negative_curvature(d)) return false;
      if (eps_reg_ == 0.0) {
        switch_to_regularised();
        return factor_projected_hessian();
      }
      d = std::max(d, eps_reg_);
    }
    R_(nz, nz) = std::sqrt(d);
    return true;
  }

  // H -> H + eps I; the current gradient data absorb the change so that the current point stays optimal.
  void switch_to_regularised() noexcept {
    eps_reg_ = settings_.eps_regularisation * std::max(hnorm_, 1.0);
    gc_ -= eps_reg_ * x_;
  }

  // Builds Q, T, R for the items of ws_ [0, count) (dropping dependent ones) with multipliers lam_.
  Status build(int count) noexcept {
    Q_.setIdentity();
    T_.setZero();
    R_.setZero();
    k_ = 0;
    nz_ = n_;
    int kept = 0;
    for (int j = 0; j < count; ++j) {
      const int i = ws_[j];
      const double lj = lam_[j];
      const int sj = st_[i];
      st_[i] = kInactive;
      // ws_[j] may be overwritten by add (position kept <= j), so read first.
      if (add_to_factors(i, false)) {
        lam_[kept++] = lj;
        st_[i] = sj;
      }
    }
    if (!factor_projected_hessian()) {
      if (!settings_.enable_regularisation) return Status::kNotConvex;
      eps_reg_ = settings_.eps_regularisation * std::max(hnorm_, 1.0);
      // H + eps I still not positive definite on the null space: negative curvature, not a numerical accident.
      if (!factor_projected_hessian()) return Status::kNotConvex;
    }
    return Status::kSolved;
  }

  // ---------------------------------------------------------------- linear algebra of one working set
  // Solves (H + eps I) dx + G_W' dl = -rg, G_W dx = rb (W = working set), with refinement steps.
  void kkt_solve(const BigVec<NV>& rg, const BigVec<NV>& rb, BigVec<NV>& dxo, BigVec<NV>& dlo, int refine) noexcept {
    kkt_solve_once(rg, rb, dxo, dlo);
    for (int it = 0; it < refine; ++it) {
      // Residuals into dg_ (stationarity, sign of rg) and w_ (working-set rows).
      hmul(dxo, res_g_);
      res_g_ += rg;
      for (int j = 0; j < k_; ++j) raxpy(ws_[j], dlo[j], res_g_);
      double res = res_g_.template lpNorm<Eigen::Infinity>();
      for (int j = 0; j < k_; ++j) {
        rb_corr_[j] = rb[j] - rdot(ws_[j], dxo);
        res = std::max(res, std::abs(rb_corr_[j]));
      }
      if (!(res > settings_.eps_iter_ref * (1.0 + dxo.template lpNorm<Eigen::Infinity>()))) break;
      kkt_solve_once(res_g_, rb_corr_, corr_x_, corr_l_);
      dxo += corr_x_;
      dlo.head(k_) += corr_l_.head(k_);
    }
  }
  void kkt_solve_once(const BigVec<NV>& rg, const BigVec<NV>& rb, BigVec<NV>& dxo, BigVec<NV>& dlo) noexcept {
    const int k = k_, nz = nz_;
    u_.setZero();
    if (k > 0) {
      auto dy = dlo.head(k);
      dy = rb.head(k);
      T_.topLeftCorner(k, k).template triangularView<Eigen::Lower>().solveInPlace(dy);
      for (int j = 0; j < k; ++j) u_[n_ - 1 - j] = dy[j];
      t1_.noalias() = Q_.rightCols(k) * u_.tail(k);
    } else {
      t1_.setZero();
    }
    if (nz > 0) {
      hmul(t1_, t2_);
      t2_ += rg;
      w_.head(nz).noalias() = -Q_.leftCols(nz).transpose() * t2_;
      const auto Rb = R_.topLeftCorner(nz, nz);
      Rb.template triangularView<Eigen::Upper>().transpose().solveInPlace(w_.head(nz));
      Rb.template triangularView<Eigen::Upper>().solveInPlace(w_.head(nz));
      dxo = t1_;
      dxo.noalias() += Q_.leftCols(nz) * w_.head(nz);
    } else {
      dxo = t1_;
    }
    if (k > 0) {
      hmul(dxo, t2_);
      t2_ += rg;
      w_.tail(k).noalias() = -Q_.rightCols(k).transpose() * t2_;
      for (int j = 0; j < k; ++j) dlo[j] = w_[n_ - 1 - j];
      T_.topLeftCorner(k, k).template triangularView<Eigen::Lower>().transpose().solveInPlace(dlo.head(k));
    }
  }

  // Active bound value of working-set position j in the current (c) or target (t) data.
  [[nodiscard]] double active_value(int j, const BigVec<NM>& l, const BigVec<NM>& u) const noexcept {
    const int i = ws_[j];
    return st_[i] == kUpper ? u[i] : l[i];
  }

  // Recomputes x and the multipliers from the current data and W (drift correction).
  void drift_correction() noexcept {
    for (int j = 0; j < k_; ++j) rb_[j] = active_value(j, lc_, uc_);
    kkt_solve(gc_, rb_, x_, lam_, settings_.num_refinement_steps);
    for (int j = 0; j < k_; ++j) {
      const int i = ws_[j];
      if (st_[i] == kUpper) lam_[j] = std::max(lam_[j], 0.0);
      if (st_[i] == kLower) lam_[j] = std::min(lam_[j], 0.0);
    }
  }

  // ---------------------------------------------------------------- starts
  // Auxiliary QP around (x_, lam_, W): gradient and bounds constructed so that this point is optimal. With `ramp`
  // (qpOASES's ramping) the point is made strictly complementary: active multipliers and inactive slacks at least
  // a ramp value growing from initial_ramping to final_ramping over the items, so the path does not start degenerate.
  void make_auxiliary_data(bool ramp) noexcept {
    auto ramp_of = [&](int i) {
      return settings_.initial_ramping +
             (settings_.final_ramping - settings_.initial_ramping) * double(i) / double(std::max(1, m_ - 1));
    };
    if (ramp) {
      for (int j = 0; j < k_; ++j) {
        const int i = ws_[j];
        if (st_[i] == kUpper) lam_[j] = std::max(lam_[j], ramp_of(i));
        if (st_[i] == kLower) lam_[j] = std::min(lam_[j], -ramp_of(i));
      }
    }
    hmul(x_, gc_);
    gc_ = -gc_;
    for (int j = 0; j < k_; ++j) raxpy(ws_[j], -lam_[j], gc_);
    eval_rows(x_, rv_);
    for (int i = 0; i < m_; ++i) {
      const double v = rv_[i];
      if (st_[i] == kFixed) {
        lc_[i] = uc_[i] = v;
      } else if (st_[i] == kLower) {
        lc_[i] = v;
        uc_[i] = std::max(ut_[i], v);
      } else if (st_[i] == kUpper) {
        uc_[i] = v;
        lc_[i] = std::min(lt_[i], v);
      } else if (eqtype_[i]) {
        lc_[i] = uc_[i] = v;  // a dependent equality left out of W: it moves with the data
      } else {
        const double r = ramp ? ramp_of(i) : 0.0;
        lc_[i] = std::min(lt_[i], v - r);
        uc_[i] = std::max(ut_[i], v + r);
      }
    }
  }

  Status start_cold(const Problem& qp) noexcept {
    eps_reg_ = 0.0;
    hnorm_ = H_.norm();
    x_.setZero();
    int count = 0;
    for (int i = 0; i < m_; ++i) {
      st_[i] = kInactive;
      if (eqtype_[i] && count < n_) {
        st_[i] = kFixed;
        ws_[count] = i;
        lam_[count++] = 0.0;
      }
    }
    if (settings_.initial_status_bounds == Settings::InitialStatus::kLower) {
      for (int j = 0; j < n_; ++j) {
        const int i = neq_ + nin_ + j;
        if (st_[i] == kInactive && finite_lower(qp.lb[j]) && count < n_) {
          st_[i] = kLower;
          x_[j] = qp.lb[j];
          ws_[count] = i;
          lam_[count++] = 0.0;
        }
      }
    }
    const Status st = build(count);
    if (st != Status::kSolved) return st;
    make_auxiliary_data(settings_.enable_ramping);
    return Status::kSolved;
  }

  // Previous solution and working set, new matrices (qpOASES SQProblem hot start).
  Status start_from_previous(const Problem&) noexcept {
    eps_reg_ = 0.0;
    hnorm_ = H_.norm();
    const int count = k_;
    for (int i = 0; i < m_; ++i) {
      if (st_[i] == kFixed && !eqtype_[i]) st_[i] = kInactive;
      if (eqtype_[i] && st_[i] != kFixed && st_[i] != kInactive) st_[i] = kFixed;
    }
    // Rebuild the list from the statuses (keeps the previous order, adds new equality-type items).
    int c = 0;
    for (int j = 0; j < count; ++j)
      if (st_[ws_[j]] != kInactive) {
        lam_[c] = lam_[j];
        ws_[c++] = ws_[j];
      }
    for (int i = 0; i < m_ && c < n_; ++i)
      if (eqtype_[i] && st_[i] == kInactive) {
        st_[i] = kFixed;
        ws_[c] = i;
        lam_[c++] = 0.0;
      }
    for (int i = 0; i < m_; ++i) {
      bool listed = false;
      for (int j = 0; j < c && !listed; ++j) listed = ws_[j] == i;
      if (!listed) st_[i] = kInactive;
    }
    const Status st = build(c);
    if (st != Status::kSolved) return st;
    clip_multipliers();
    make_auxiliary_data(false);
    return Status::kSolved;
  }

  // A given primal(-dual) point: W from the nonzero multipliers (and equality-type items).
  Status start_from_solution(const Problem&, const Solution& sol, bool with_duals) noexcept {
    eps_reg_ = 0.0;
    hnorm_ = H_.norm();
    x_ = sol.x;
    int count = 0;
    for (int i = 0; i < m_ && count < n_; ++i) {
      double lu = 0.0, ll = 0.0;
      if (i < neq_) {
        lu = sol.y[i];
      } else if (i < neq_ + nin_) {
        lu = sol.lam_ug[i - neq_];
        ll = sol.lam_lg[i - neq_];
      } else {
        lu = sol.lam_ub[i - neq_ - nin_];
        ll = sol.lam_lb[i - neq_ - nin_];
      }
      if (!with_duals) lu = ll = 0.0;
      st_[i] = kInactive;
      if (eqtype_[i]) {
        st_[i] = kFixed;
        ws_[count] = i;
        lam_[count++] = i < neq_ ? lu : lu - ll;
      } else if (lu > 0.0) {
        st_[i] = kUpper;
        ws_[count] = i;
        lam_[count++] = lu;
      } else if (ll > 0.0) {
        st_[i] = kLower;
        ws_[count] = i;
        lam_[count++] = -ll;
      }
    }
    const Status st = build(count);
    if (st != Status::kSolved) return st;
    make_auxiliary_data(false);
    return Status::kSolved;
  }

  void clip_multipliers() noexcept {
    for (int j = 0; j < k_; ++j) {
      const int i = ws_[j];
      if (st_[i] == kUpper) lam_[j] = std::max(lam_[j], 0.0);
      if (st_[i] == kLower) lam_[j] = std::min(lam_[j], 0.0);
    }
  }

  // ---------------------------------------------------------------- the homotopy
  // Main path, far-bound growth, regularisation re-solves.
  Status homotopy_with_safeguards(const Problem& qp) noexcept {
    for (;;) {
      Status st = homotopy();
      if (st != Status::kSolved) return st;
      if (eps_reg_ > 0.0) {
        for (int s = 0; s < settings_.num_regularisation_steps; ++s) {
          // Proximal re-solve: min f + eps/2 |x - x_prev|^2, i.e. target gradient g - eps x_prev.
          xprev_ = x_;
          gt_ = qp.g - eps_reg_ * xprev_;
          st = homotopy();
          if (st != Status::kSolved) return st;
        }
      }
      // A far bound in the working set: grow it, or call the problem unbounded.
      bool far_active = false;
      for (int j = 0; j < k_; ++j) {
        const int i = ws_[j];
        if ((st_[i] == kUpper && is_far_upper(qp, i)) || (st_[i] == kLower && is_far_lower(qp, i))) far_active = true;
      }
      if (!far_active) return Status::kSolved;
      if (far_ >= settings_.max_far_bounds) return Status::kDualInfeasible;
      far_ = std::min(far_ * settings_.grow_far_bounds, settings_.max_far_bounds);
      const double eps = eps_reg_;
      xprev_ = x_;
      set_targets(qp, qp.g);
      if (eps > 0.0) gt_ -= eps * xprev_;
    }
  }

  Status homotopy() noexcept {
    const Settings& s = settings_;
    for (;;) {
      // Remaining data change.
      dg_ = gt_ - gc_;
      for (int j = 0; j < k_; ++j) rb_[j] = active_value(j, lt_, ut_) - active_value(j, lc_, uc_);
      kkt_solve(dg_, rb_, dx_, dlam_, s.num_refinement_steps);
      if (!legqp::all_finite(dx_) || !legqp::all_finite(dlam_.head(k_))) return Status::kNumericalFailure;
      eval_rows(x_, rv_);
      eval_rows(dx_, rdx_);
      // Ratio tests.
      double tmax = 1.0;
      int block = -1, block_side = 0;
      bool dual_block = false;
      const double dxn = dx_.template lpNorm<Eigen::Infinity>();
      for (int i = 0; i < m_; ++i) {
        if (st_[i] != kInactive) continue;
        const double tol = s.eps_den * (1.0 + rnorm_[i] * dxn);
        if (std::isfinite(lt_[i])) {
          const double rate = rdx_[i] - (lt_[i] - lc_[i]);
          if (rate < -tol) {
            const double t = std::max(rv_[i] - lc_[i], 0.0) / -rate;
            if (t < tmax) {
              tmax = t;
              block = i;
              block_side = kLower;
              dual_block = false;
            }
          }
        }
        if (std::isfinite(ut_[i])) {
          const double rate = (ut_[i] - uc_[i]) - rdx_[i];
          if (rate < -tol) {
            const double t = std::max(uc_[i] - rv_[i], 0.0) / -rate;
            if (t < tmax) {
              tmax = t;
              block = i;
              block_side = kUpper;
              dual_block = false;
            }
          }
        }
      }
      const double dln = k_ > 0 ? dlam_.head(k_).template lpNorm<Eigen::Infinity>() : 0.0;
      for (int j = 0; j < k_; ++j) {
        const int i = ws_[j];
        const double tol = s.eps_den * (1.0 + dln);
        double t = kInf;
        if (st_[i] == kUpper && dlam_[j] < -tol) t = std::max(lam_[j], 0.0) / -dlam_[j];
        if (st_[i] == kLower && dlam_[j] > tol) t = std::max(-lam_[j], 0.0) / dlam_[j];
        if (t < tmax) {
          tmax = t;
          block = j;
          dual_block = true;
        }
      }
      // Step.
      x_ += tmax * dx_;
      lam_.head(k_) += tmax * dlam_.head(k_);
      if (block < 0) {
        gc_ = gt_;
        lc_ = lt_;
        uc_ = ut_;
        if (s.enable_drift_correction > 0 || s.num_refinement_steps > 0) drift_correction();
        clip_multipliers();
        return Status::kSolved;
      }
      gc_ += tmax * dg_;
      for (int i = 0; i < m_; ++i) {
        if (std::isfinite(lt_[i])) lc_[i] += tmax * (lt_[i] - lc_[i]);
        if (std::isfinite(ut_[i])) uc_[i] += tmax * (ut_[i] - uc_[i]);
      }
      if (homotopy_length() <= s.termination_tolerance) {
        gc_ = gt_;
        lc_ = lt_;
        uc_ = ut_;
        drift_correction();
        return Status::kSolved;
      }
      // Working-set change.
      if (iter_ >= max_iter_) return Status::kMaxIterations;
      // Degenerate point (a run of zero-length steps, which can cycle): restart the path from an auxiliary QP
      // around the current point with ramped slacks and multipliers (legqp safeguard; qpOASES relies on ramping).
      zero_steps_ = tmax <= 1e-12 ? zero_steps_ + 1 : 0;
      if (zero_steps_ > std::max(10, n_ / 2)) {
        zero_steps_ = 0;
        make_auxiliary_data(true);
        continue;
      }
      if (s.time_budget_s > 0.0) {
        const double el = clock_.elapsed();
        if (el + 1.25 * el / (iter_ + 1) > s.time_budget_s) return Status::kTimeLimit;
      }
      ++iter_;
      if (dual_block) {
        lam_[block] = 0.0;
        st_[ws_[block]] = kInactive;
        if (!remove_from_factors(block)) return Status::kNotConvex;
      } else {
        const Status st = add_blocking(block, block_side);
        if (st != Status::kSolved) return st;
      }
      if (s.enable_cholesky_refactorisation > 0 && iter_ % s.enable_cholesky_refactorisation == 0 &&
          !factor_projected_hessian())
        return Status::kNotConvex;
      if (s.enable_drift_correction > 0 && iter_ % s.enable_drift_correction == 0) drift_correction();
    }
  }

  // Relative distance of the current data to the target (qpOASES's homotopy length).
  [[nodiscard]] double homotopy_length() const noexcept {
    double len = 0.0;
    for (int i = 0; i < n_; ++i) len = std::max(len, std::abs(gt_[i] - gc_[i]) / std::max(1.0, std::abs(gt_[i])));
    for (int i = 0; i < m_; ++i) {
      if (std::isfinite(lt_[i])) len = std::max(len, std::abs(lt_[i] - lc_[i]) / std::max(1.0, std::abs(lt_[i])));
      if (std::isfinite(ut_[i])) len = std::max(len, std::abs(ut_[i] - uc_[i]) / std::max(1.0, std::abs(ut_[i])));
    }
    return len;
  }

  // Adds a primal-blocking item; a dependent one is exchanged with the active item whose multiplier vanishes first.
  Status add_blocking(int i, int side) noexcept {
    pending_lam_ = 0.0;
    const int new_status = (eqtype_[i] && lc_[i] == uc_[i]) ? kFixed : side;
    for (int attempt = 0; attempt <= n_; ++attempt) {
      if (k_ < n_ && add_to_factors(i, true)) {
        st_[i] = new_status;
        // add_to_factors stored i at position k_-1; its multiplier starts where the exchange left it.
        lam_[k_ - 1] = pending_lam_;
        pending_lam_ = 0.0;
        return Status::kSolved;
      }
      // r_i = G_W' alpha: alpha = T^{-T} (Y' r_i); w_ holds Q' r_i from the failed add.
      qt_row(i, w_);
      for (int j = 0; j < k_; ++j) corr_l_[j] = w_[n_ - 1 - j];
      T_.topLeftCorner(k_, k_).template triangularView<Eigen::Lower>().transpose().solveInPlace(corr_l_.head(k_));
      const double sigma = side == kUpper ? 1.0 : -1.0;
      double tbest = kInf;
      int pbest = -1;
      const double tol = settings_.eps_den * (1.0 + corr_l_.head(k_).template lpNorm<Eigen::Infinity>());
      for (int j = 0; j < k_; ++j) {
        const int it = ws_[j];
        const double a = sigma * corr_l_[j];
        double t = kInf;
        if (st_[it] == kUpper && a > tol) t = std::max(lam_[j], 0.0) / a;
        if (st_[it] == kLower && a < -tol) t = std::min(lam_[j], 0.0) / a;
        if (t < tbest) {
          tbest = t;
          pbest = j;
        }
      }
      if (pbest < 0) return Status::kPrimalInfeasible;
      lam_.head(k_) -= (sigma * tbest) * corr_l_.head(k_);
      pending_lam_ += sigma * tbest;
      lam_[pbest] = 0.0;
      st_[ws_[pbest]] = kInactive;
      if (!remove_from_factors(pbest)) return Status::kNotConvex;
      ++iter_;
    }
    return Status::kNumericalFailure;
  }

  // True when x satisfies every finite bound of the real problem to 1e-6 relative (a gross-error test only).
  bool primal_feasible(const Problem& qp) noexcept {
    eval_rows(x_, rv_);
    for (int i = 0; i < m_; ++i) {
      double l, u;
      item_bounds(qp, i, l, u);
      if (finite_lower(l) && rv_[i] < l - 1e-6 * std::max(1.0, std::abs(l))) return false;
      if (finite_upper(u) && rv_[i] > u + 1e-6 * std::max(1.0, std::abs(u))) return false;
    }
    return true;
  }

  // ---------------------------------------------------------------- output
  SolveInfo finish(const Problem& qp, Solution& sol, Status st, bool write) noexcept {
    SolveInfo info = info_;
    info.iterations = iter_;
    if (write && st == Status::kSolved) {
      sol.x = x_;
      sol.y.setZero();
      sol.lam_lg.setZero();
      sol.lam_ug.setZero();
      sol.lam_lb.setZero();
      sol.lam_ub.setZero();
      for (int j = 0; j < k_; ++j) {
        const int i = ws_[j];
        const double l = lam_[j];
        if (i < neq_) {
          sol.y[i] = l;
        } else if (i < neq_ + nin_) {
          (l >= 0.0 ? sol.lam_ug[i - neq_] : sol.lam_lg[i - neq_]) = std::abs(l);
        } else {
          (l >= 0.0 ? sol.lam_ub[i - neq_ - nin_] : sol.lam_lb[i - neq_ - nin_]) = std::abs(l);
        }
      }
      if (!sol.all_finite()) st = Status::kNumericalFailure;
    } else if (write && legqp::all_finite(x_)) {
      sol.x = x_;  // last iterate, for inspection; the status says it is not a solution
    }
    info.status = st;
    if (write && legqp::all_finite(sol.x)) info.objective = objective(qp, sol.x);  // sizes checked when write
    hot_ = st == Status::kSolved;  // the working set is the method's own, whatever the contract says below
    if (write) apply_contract(info, kkt_residual(qp, sol, kkt_ws_), kkt_tolerance());
    info.solve_time_s = clock_.elapsed();
    return info;
  }

  Settings settings_;
  int n_, neq_, nin_, m_ = 0;
  DenseKktWorkspace<NV, NEQ, NIN> kkt_ws_;
  int k_ = 0, nz_ = 0;
  int iter_ = 0, max_iter_ = 0, zero_steps_ = 0;
  double eps_reg_ = 0.0, hnorm_ = 0.0, far_ = kInf, far_used_ = 0.0, pending_lam_ = 0.0;
  bool hot_ = false;
  Stopwatch clock_;
  SolveInfo info_;  // the solve in progress: its factorisation count (the other fields are set at the end)

  BigMat<NV, NV> H_, Q_, T_, R_, psd_;
  BigMat<NEQ, NV> A_;
  BigMat<NIN, NV> C_;
  BigVec<NV> x_, dx_, gc_, gt_, dg_, t1_, t2_, u_, w_, lam_, dlam_, rb_, xprev_, res_g_, rb_corr_, corr_x_, corr_l_;
  BigVec<NM> lc_, uc_, lt_, ut_, rv_, rdx_, rnorm_;
  BigIntVec<NM> st_, eqtype_;
  BigIntVec<NV> ws_;
};

/// OnlineActiveSet takes dense QPs only.
template <>
struct solver_traits<OnlineActiveSet> {
  static constexpr bool accepts_ocp = false;
  static constexpr bool accepts_dense = true;
};

}  // namespace legqp
