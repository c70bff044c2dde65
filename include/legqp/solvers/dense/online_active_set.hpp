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
///
/// Layout: this class holds the method (the solve's sequence and the homotopy loop); the state's parts (problem
/// cache, path data, working set, iterate, step) are in detail/oas_parts.hpp, the TQ / R factors and their Givens
/// updates in detail/oas_factor.hpp, the KKT solve of one working set in detail/oas_kkt.hpp, the working-set changes
/// in detail/oas_working_set.hpp, the starts and auxiliary QPs in detail/oas_starts.hpp, the step and ratio test in
/// detail/oas_homotopy.hpp. The Cholesky loops are the kernel layer's (kernels/cholesky.hpp).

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
#include "legqp/solvers/dense/detail/oas_factor.hpp"
#include "legqp/solvers/dense/detail/oas_homotopy.hpp"
#include "legqp/solvers/dense/detail/oas_kkt.hpp"
#include "legqp/solvers/dense/detail/oas_parts.hpp"
#include "legqp/solvers/dense/detail/oas_starts.hpp"
#include "legqp/solvers/dense/detail/oas_working_set.hpp"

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
  static constexpr int NM = detail::oas::items_size(NV, NEQ, NIN);

  /// Sizes every part for nv variables, neq equality and nin inequality rows (read where the type's sizes are
  /// Dynamic): the solver's only allocation.
  explicit OnlineActiveSet(int nv = NV, int neq = NEQ, int nin = NIN, const Settings& settings = {})
      : settings_(settings), residual_work_(size_or(NV, nv), size_or(NEQ, neq), size_or(NIN, nin)) {
    problem_.allocate_for(size_or(NV, nv), size_or(NEQ, neq), size_or(NIN, nin));
    const int n = problem_.n, m = problem_.m;
    path_.allocate_for(n, m);
    working_.allocate_for(n, m);
    factor_.allocate_for(n);
    iterate_.allocate_for(n);
    step_.allocate_for(n, m);
    kkt_.allocate_for(n);
  }

  /// The settings, read by the next solve.
  Settings& settings() noexcept { return settings_; }
  /// The settings.
  const Settings& settings() const noexcept { return settings_; }
  /// True when the solver holds a solved QP to hot-start from.
  [[nodiscard]] bool has_hot_start() const noexcept { return hot_start_ready_; }
  /// Size of the working set after the last solve.
  [[nodiscard]] int working_set_size() const noexcept { return working_.size; }

  /// The status contract's tolerances: `kkt_tol` for all four residuals.
  [[nodiscard]] KktTolerance kkt_tolerance() const noexcept { return KktTolerance::uniform(settings_.kkt_tol); }

  /// Solves `qp` into `sol`. `WarmStart::kPrimalDual` after a solved QP hot-starts from it; otherwise a warm start
  /// takes the point (and multipliers) in `sol` when finite, and `kNone` starts cold.
  SolveInfo solve(const Problem& qp, Solution& sol, WarmStart ws = WarmStart::kNone) noexcept {
    clock_.restart();
    factor_.factorizations = 0;
    progress_ = detail::oas::Progress{};
    const int items = problem_.m;  // n + neq + nin
    progress_.max_iterations = settings_.max_iter > 0 ? settings_.max_iter : 5 * items;
    if (!detail::dense_input_ok(qp, sol, problem_.n, problem_.neq, problem_.nin)) {
      hot_start_ready_ = false;
      return finish(qp, sol, Status::kInvalidInput, false);
    }
    const bool same_matrices = hot_start_ready_ && problem_.same_matrices(qp);
    if (!same_matrices) {
      problem_.load(qp);
      if (settings_.check_convexity && !problem_.hessian_convex(settings_.eps_nzc_tests)) {
        hot_start_ready_ = false;
        return finish(qp, sol, Status::kNotConvex, false);
      }
    }
    path_.far_bound = settings_.enable_far_bounds ? settings_.initial_far_bounds : kInf;
    path_.set_targets(problem_, qp, qp.g);
    Status st = Status::kSolved;
    const bool hot = ws == WarmStart::kPrimalDual && hot_start_ready_;
    if (hot && same_matrices && detail::oas::consistent_hot_start(working_, path_)) {
      // qpOASES hotstart: path from the previous QP (current data, x, multipliers, W and factorisations kept).
      path_.far_bound = std::max(path_.far_bound, path_.far_bound_used);
      path_.set_targets(problem_, qp, qp.g);
    } else if (hot) {
      st = detail::oas::start_from_previous(settings_, problem_, working_, iterate_, factor_, path_, step_.rows_x);
    } else if (ws != WarmStart::kNone && legqp::all_finite(sol.x) && sol.all_finite()) {
      st = detail::oas::start_from_solution(settings_, problem_, sol, ws == WarmStart::kPrimalDual, working_,
                                            iterate_, factor_, path_, step_.rows_x);
    } else {
      st = start_cold(qp);
    }
    hot_start_ready_ = false;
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
  static constexpr int kInactive = detail::oas::kInactive, kUpper = detail::oas::kUpper,
                       kLower = detail::oas::kLower;

  /// Cold start: the auxiliary QP of the equality-type items (see detail::oas::start_cold).
  Status start_cold(const Problem& qp) noexcept {
    return detail::oas::start_cold(settings_, problem_, qp, working_, iterate_, factor_, path_, step_.rows_x);
  }
  /// The final point's gross feasibility test on the real problem.
  bool primal_feasible(const Problem& qp) noexcept {
    return detail::oas::primal_feasible(problem_, qp, iterate_.x, step_.rows_x);
  }
  /// Recomputes x and the multipliers from the current data and W.
  void drift_correction() noexcept {
    detail::oas::drift_correction(settings_, problem_, working_, iterate_, factor_, path_, step_.db, kkt_);
  }
  /// Removes working-set position p (its status already set); false on negative curvature.
  bool remove_active(int p) noexcept {
    return detail::oas::remove_active(settings_, problem_, working_, iterate_, factor_, path_, p);
  }

  // ---------------------------------------------------------------- the homotopy
  /// Main path, far-bound growth, regularisation re-solves.
  Status homotopy_with_safeguards(const Problem& qp) noexcept {
    for (;;) {
      Status st = homotopy();
      if (st != Status::kSolved) return st;
      if (factor_.eps_reg > 0.0) {
        for (int s = 0; s < settings_.num_regularisation_steps; ++s) {
          // Proximal re-solve: min f + eps/2 |x - x_prev|^2, i.e. target gradient g - eps x_prev.
          iterate_.x_prev = iterate_.x;
          path_.g_target = qp.g - factor_.eps_reg * iterate_.x_prev;
          st = homotopy();
          if (st != Status::kSolved) return st;
        }
      }
      // A far bound in the working set: grow it, or call the problem unbounded.
      bool far_active = false;
      for (int j = 0; j < working_.size; ++j) {
        const int i = working_.active[j];
        if ((working_.status[i] == kUpper && problem_.upper_is_far(qp, i)) ||
            (working_.status[i] == kLower && problem_.lower_is_far(qp, i)))
          far_active = true;
      }
      if (!far_active) return Status::kSolved;
      if (path_.far_bound >= settings_.max_far_bounds) return Status::kDualInfeasible;
      path_.far_bound = std::min(path_.far_bound * settings_.grow_far_bounds, settings_.max_far_bounds);
      const double eps = factor_.eps_reg;
      iterate_.x_prev = iterate_.x;
      path_.set_targets(problem_, qp, qp.g);
      if (eps > 0.0) path_.g_target -= eps * iterate_.x_prev;
    }
  }

  /// One path to the current target: step, ratio test, working-set change, until the target is reached.
  Status homotopy() noexcept {
    const Settings& s = settings_;
    for (;;) {
      if (!detail::oas::compute_step(s, problem_, working_, iterate_, factor_, path_, step_, kkt_))
        return Status::kNumericalFailure;
      const detail::oas::Blocking block = detail::oas::ratio_test(s, problem_, working_, iterate_, path_, step_);
      // Step.
      iterate_.x += block.t * step_.dx;
      iterate_.lam.head(working_.size) += block.t * step_.dlam.head(working_.size);
      if (block.index < 0) {
        path_.arrive();
        if (s.enable_drift_correction > 0 || s.num_refinement_steps > 0) drift_correction();
        working_.clip_multipliers(iterate_.lam);
        return Status::kSolved;
      }
      path_.advance(block.t, step_.dg);
      if (path_.homotopy_length() <= s.termination_tolerance) {
        path_.arrive();
        drift_correction();
        return Status::kSolved;
      }
      // Working-set change.
      if (progress_.iterations >= progress_.max_iterations) return Status::kMaxIterations;
      // Degenerate point (a run of zero-length steps, which can cycle): restart the path from an auxiliary QP
      // around the current point with ramped slacks and multipliers (legqp safeguard; qpOASES relies on ramping).
      progress_.zero_steps = block.t <= 1e-12 ? progress_.zero_steps + 1 : 0;
      if (progress_.zero_steps > std::max(10, problem_.n / 2)) {
        progress_.zero_steps = 0;
        detail::oas::make_auxiliary_data(s, problem_, working_, iterate_, factor_, path_, step_.rows_x, true);
        continue;
      }
      if (s.time_budget_s > 0.0) {
        const double el = clock_.elapsed();
        if (el + 1.25 * el / (progress_.iterations + 1) > s.time_budget_s) return Status::kTimeLimit;
      }
      ++progress_.iterations;
      if (block.dual) {
        iterate_.lam[block.index] = 0.0;
        working_.status[working_.active[block.index]] = kInactive;
        if (!remove_active(block.index)) return Status::kNotConvex;
      } else {
        const Status st = detail::oas::add_blocking(s, problem_, working_, iterate_, factor_, path_,
                                                    progress_.iterations, block.index, block.side);
        if (st != Status::kSolved) return st;
      }
      if (s.enable_cholesky_refactorisation > 0 && progress_.iterations % s.enable_cholesky_refactorisation == 0 &&
          !factor_.factor_projected_hessian(problem_, s.eps_nzc_tests))
        return Status::kNotConvex;
      if (s.enable_drift_correction > 0 && progress_.iterations % s.enable_drift_correction == 0) drift_correction();
    }
  }

  // ---------------------------------------------------------------- output
  /// The solve's result: the solution from x and W's multipliers (when `write`), its status and KKT residuals.
  SolveInfo finish(const Problem& qp, Solution& sol, Status st, bool write) noexcept {
    SolveInfo info;
    info.factorizations = factor_.factorizations;
    info.iterations = progress_.iterations;
    const int neq = problem_.neq, nin = problem_.nin;
    if (write && st == Status::kSolved) {
      sol.x = iterate_.x;
      sol.y.setZero();
      sol.lam_lg.setZero();
      sol.lam_ug.setZero();
      sol.lam_lb.setZero();
      sol.lam_ub.setZero();
      for (int j = 0; j < working_.size; ++j) {
        const int i = working_.active[j];
        const double l = iterate_.lam[j];
        if (i < neq) {
          sol.y[i] = l;
        } else if (i < neq + nin) {
          (l >= 0.0 ? sol.lam_ug[i - neq] : sol.lam_lg[i - neq]) = std::abs(l);
        } else {
          (l >= 0.0 ? sol.lam_ub[i - neq - nin] : sol.lam_lb[i - neq - nin]) = std::abs(l);
        }
      }
      if (!sol.all_finite()) st = Status::kNumericalFailure;
    } else if (write && legqp::all_finite(iterate_.x)) {
      sol.x = iterate_.x;  // last iterate, for inspection; the status says it is not a solution
    }
    info.status = st;
    if (write && legqp::all_finite(sol.x)) info.objective = objective(qp, sol.x);  // sizes checked when write
    hot_start_ready_ = st == Status::kSolved;  // the working set is the method's own, whatever the contract says below
    if (write) apply_contract(info, kkt_residual(qp, sol, residual_work_), kkt_tolerance());
    info.solve_time_s = clock_.elapsed();
    return info;
  }

  Settings settings_;
  DenseKktWorkspace<NV, NEQ, NIN> residual_work_;        ///< workspace of the contract's KKT residuals
  detail::oas::ProblemCache<NV, NEQ, NIN> problem_;      ///< matrices of the QP solved, row norms
  detail::oas::Path<NV, NM> path_;                       ///< homotopy data: now and at the target
  detail::oas::WorkingSet<NV, NM> working_;              ///< status of every item, the active list
  detail::oas::Factors<NV> factor_;                      ///< TQ of W's rows, R of Z'HZ, the regularisation
  detail::oas::Iterate<NV> iterate_;                     ///< x and W's multipliers
  detail::oas::Step<NV, NM> step_;                       ///< step of the current piece, rows at x and dx
  detail::oas::KktSolver<NV> kkt_;                       ///< scratch of the KKT solves
  detail::oas::Progress progress_;                       ///< working-set changes, their limit, zero steps
  bool hot_start_ready_ = false;                         ///< a solved QP is kept to hot-start from
  Stopwatch clock_;                                      ///< wall time of the solve in progress
};

/// OnlineActiveSet takes dense QPs only.
template <>
struct solver_traits<OnlineActiveSet> {
  static constexpr bool accepts_ocp = false;
  static constexpr bool accepts_dense = true;
};

}  // namespace legqp
