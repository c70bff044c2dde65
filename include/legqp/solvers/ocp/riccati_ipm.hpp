#pragma once
/// \file riccati_ipm.hpp
/// \brief Primal-dual interior-point solver for OCP QPs with a Riccati recursion on fixed-size stage
/// blocks (HPIPM-class, with HPIPM's modes speed_abs / speed / balance / robust).
///
/// Method: Mehrotra predictor-corrector with HPIPM's conditional corrector and fraction-to-boundary
/// rule, on the "delta" Newton system (residual right-hand side). Before iterating, the structure is
/// analysed: inputs fixed by lbu == ubu become equalities and are eliminated exactly (their rows and
/// columns of the Riccati system are decoupled), general rows whose value is then fixed are checked and
/// dropped, and infinite bound sides are no constraints. Their multipliers are recovered afterwards from
/// stationarity, so the returned point is a KKT point of the original problem. Deviations from HPIPM are
/// listed in docs/ipm.md.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "legqp/core/products.hpp"
#include "legqp/core/numeric.hpp"
#include "legqp/core/solver.hpp"
#include "legqp/core/status.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/core/timer.hpp"
#include "legqp/qp/kkt.hpp"
#include "legqp/qp/ocp_qp.hpp"
#include "legqp/solvers/ipm/ipm_core.hpp"
#include "legqp/solvers/ipm_settings.hpp"

namespace legqp {

namespace detail {

/// \brief Nonzero pattern of an R x C stage matrix, column by column.
///
/// Found on every solve by `find()` (one pass over the matrix, cheap next to one factorisation), so that the
/// products with a sparse A or B skip their zeros: the SRBD's A is the identity plus 9 entries (22 of 169) and
/// each column of its B has 3 or 4 nonzeros. `sparse` says whether that pays (at most a third of the entries
/// nonzero); a dense or condensed stage keeps Eigen's dense kernels.
template <int R, int C>
struct ColPattern {
  std::array<int, (R * C > 0 ? R * C : 1)> rows{};  // row indices of the nonzeros, column after column
  std::array<int, C + 1> start{};                    // column c: rows[start[c]] .. rows[start[c + 1] - 1]
  bool sparse = false;

  template <class M>
  void find(const M& m) noexcept {
    int n = 0;
    for (int c = 0; c < C; ++c) {
      start[c] = n;
      for (int r = 0; r < R; ++r)
        if (m(r, c) != 0.0) rows[n++] = r;
    }
    start[C] = n;
    sparse = R > 0 && C > 0 && 3 * n <= R * C;
  }
  /// m.col(c) . v over the nonzeros.
  template <class M, class V>
  double col_dot(const M& m, int c, const V& v) const noexcept {
    double s = 0.0;
    for (int i = start[c]; i < start[c + 1]; ++i) s += m(rows[i], c) * v[rows[i]];
    return s;
  }
  /// y += m x.
  template <class M, class X, class Y>
  void add_mul(const M& m, const X& x, Y& y) const noexcept {
    for (int c = 0; c < C; ++c) {
      const double xc = x[c];
      if (xc == 0.0) continue;
      for (int i = start[c]; i < start[c + 1]; ++i) y[rows[i]] += m(rows[i], c) * xc;
    }
  }
  /// y += m' x.
  template <class M, class X, class Y>
  void add_tmul(const M& m, const X& x, Y& y) const noexcept {
    for (int c = 0; c < C; ++c) y[c] += col_dot(m, c, x);
  }
  /// out = P m.col(c) for a dense R x R matrix P (axpys over P's columns).
  template <class M, class P, class Out>
  void mul_col(const P& pm, const M& m, int c, Out&& out) const noexcept {
    out.setZero();
    for (int i = start[c]; i < start[c + 1]; ++i) axpy(m(rows[i], c), pm.col(rows[i]), out);
  }
};

/// Workspace of one stage of the Riccati IPM. Constraint sides are ordered [lower (nh); upper (nh)] with
/// nh = nbu + nbx + ng rows ordered [input boxes; state boxes; general rows].
template <class Shape>
struct RiccatiIpmStage {
  static constexpr int nx = Shape::nx, nu = Shape::nu, nbu = Shape::nbu, nbx = Shape::nbx, ng = Shape::ng,
                       nxn = Shape::nx_next;
  static constexpr int nh = nbu + nbx + ng, nc = 2 * nh;
  // iterate
  Vec<nu> u = Vec<nu>::Zero();
  Vec<nx> x = Vec<nx>::Zero();
  Vec<nxn> pi = Vec<nxn>::Zero();
  Vec<nc> t = Vec<nc>::Ones();
  Vec<nc> lam = Vec<nc>::Zero();
  // structure: which sides are constraints, which inputs are fixed (eliminated)
  Vec<nc> mask = Vec<nc>::Zero();
  Vec<nu> fixed = Vec<nu>::Zero();
  Vec<nu> ufix = Vec<nu>::Zero();
  bool has_C = false;
  bool has_S = true;   // S has a nonzero (the SRBD's has none): found whenever the Hessian may have changed
  bool sk_used = true; // the barrier blocks' S part, S + D'G C, is not identically zero (has_S or has_C)
  std::array<int, ng * nu> d_cols{};  // nonzero columns of each row of D (rows touch few inputs)
  std::array<int, ng> d_count{};
  ColPattern<nxn, nx> a_pat;  // nonzeros of A and B (see ColPattern)
  ColPattern<nxn, nu> b_pat;
  // residuals: stationarity in u and x, dynamics, inequalities (v - lo - t, up - v - t), complementarity rhs
  Vec<nu> ru = Vec<nu>::Zero();
  Vec<nx> rx = Vec<nx>::Zero();
  Vec<nxn> rb = Vec<nxn>::Zero();
  Vec<nc> rd = Vec<nc>::Zero();
  Vec<nc> rm = Vec<nc>::Zero();
  // Newton step, and the affine step's second-order term for the corrector
  Vec<nu> du = Vec<nu>::Zero();
  Vec<nx> dx = Vec<nx>::Zero();
  Vec<nxn> dpi = Vec<nxn>::Zero();
  Vec<nc> dt = Vec<nc>::Zero();
  Vec<nc> dlam = Vec<nc>::Zero();
  Vec<nc> corr = Vec<nc>::Zero();
  // Factorisation on the free inputs only (leading nfree rows/columns): L L' = R + B'PB (+ barrier),
  // Wt = (S + B'PA)' L^{-T}, and P, p the cost-to-go of this stage.
  std::array<int, nu> free_idx{};
  int nfree = 0;
  Vec<nh> gam_h = Vec<nh>::Zero();  // lam/t summed over both sides of each row
  Vec<nc> inv_t = Vec<nc>::Zero();  // mask / t, set with the barrier terms: t is fixed within an iteration
  BigMat<nu, nu> L;
  Vec<nu> Ldinv = Vec<nu>::Zero();  // 1 / diag(L) on the free inputs
  BigMat<nx, nu> Wt;
  Mat<nx, nx> P = Mat<nx, nx>::Zero();
  Vec<nx> p = Vec<nx>::Zero();
  Vec<nu> w = Vec<nu>::Zero();
  // Scratch of the factorisation, kept here rather than on the stack: a condensed stage (N = 20, Np = 1:
  // 240 inputs) is over Eigen's fixed-size limit, and its blocks must be taken once, at construction.
  BigMat<nu, nu> Rk, Rc;  // R with barrier terms; its free-input part plus B'PB
  BigMat<nu, nx> Sk;      // S with barrier terms
  Mat<nx, nx> Qk = Mat<nx, nx>::Zero();
  BigMat<nxn, nu> PB;     // column a: P_{k+1} B e_{free a}
  Mat<nx, nxn> AtP = Mat<nx, nxn>::Zero();
  Mat<nxn, nx> PA = Mat<nxn, nx>::Zero();  // P_{k+1} A, when A is sparse
  /// Large inputs use the column-oriented (vectorised) Cholesky kernels.
  static constexpr bool kLarge = !kFitsFixed<nu, nu>;

  // The Hessian blocks and fixed inputs of the last probed problem: a warm start that brings the same ones
  // skips the convexity probe (RiccatiIpm::solve).
  Mat<nx, nx> Q_seen = Mat<nx, nx>::Zero();
  BigMat<nu, nu> R_seen;
  BigMat<nu, nx> S_seen;
  Vec<nu> fixed_seen = Vec<nu>::Zero();

  RiccatiIpmStage() {
    allocate(R_seen, nu, nu);
    allocate(S_seen, nu, nx);
    allocate(L, nu, nu);
    allocate(Wt, nx, nu);
    allocate(Rk, nu, nu);
    allocate(Rc, nu, nu);
    allocate(Sk, nu, nx);
    allocate(PB, nxn, nu);
  }
};

// y += m x and y += m' x, through the pattern when it is sparse, else Eigen's dense product.
template <class Pat, class M, class X, class Y>
inline void pat_add_mul(const Pat& pat, const M& m, const X& x, Y&& y) noexcept {
  if (pat.sparse) {
    pat.add_mul(m, x, y);
  } else {
    gemm_add(y, m, x);
  }
}
template <class Pat, class M, class X, class Y>
inline void pat_add_tmul(const Pat& pat, const M& m, const X& x, Y&& y) noexcept {
  if (pat.sparse) {
    pat.add_tmul(m, x, y);
  } else {
    gemm_add(y, m.transpose(), x);
  }
}

// v = [u(idxbu); x(idxbx); C x + D u].
template <class St, class Wk, class VU, class VX, class Out>
inline void constraint_values(const St& st, const Wk& wk, const VU& u, const VX& x, Out& v) noexcept {
  constexpr int nbu = St::nbu, nbx = St::nbx, ng = St::ng;
  for (int i = 0; i < nbu; ++i) v[i] = u[st.idxbu[i]];
  for (int i = 0; i < nbx; ++i) v[nbu + i] = x[st.idxbx[i]];
  if constexpr (ng > 0) {
    detail::gemm_set(v.template segment<ng>(nbu + nbx), st.D, u);
    if (wk.has_C) detail::gemm_add(v.template segment<ng>(nbu + nbx), st.C, x);
  }
}

// gu += J_u' y, gx += J_x' y for a row-space vector y (nh).
template <class St, class Wk, class Y, class GU, class GX>
inline void add_jt(const St& st, const Wk& wk, const Y& y, GU& gu, GX& gx) noexcept {
  constexpr int nbu = St::nbu, nbx = St::nbx, ng = St::ng;
  for (int i = 0; i < nbu; ++i) gu[st.idxbu[i]] += y[i];
  for (int i = 0; i < nbx; ++i) gx[st.idxbx[i]] += y[nbu + i];
  if constexpr (ng > 0) {
    detail::gemm_add(gu, st.D.transpose(), y.template segment<ng>(nbu + nbx));
    if (wk.has_C) detail::gemm_add(gx, st.C.transpose(), y.template segment<ng>(nbu + nbx));
  }
}

// Calls f(offset, lo, up) for each nonempty row block of a stage ([input boxes; state boxes; general rows], at
// compile-time offsets into the nh rows) with its bound vectors: loops over a block have fixed bounds and no
// branch on the row kind, so they vectorise.
template <class St, class F>
inline void for_each_row_block(const St& st, F&& f) noexcept {
  if constexpr (St::nbu > 0) f(std::integral_constant<int, 0>{}, st.lbu, st.ubu);
  if constexpr (St::nbx > 0) f(std::integral_constant<int, St::nbu>{}, st.lbx, st.ubx);
  if constexpr (St::ng > 0) f(std::integral_constant<int, St::nbu + St::nbx>{}, st.lg, st.ug);
}

// Bound of side i (lower sides first) as stored in the problem.
template <class St>
inline void row_bounds(const St& st, int i, double& lo, double& up) noexcept {
  constexpr int nbu = St::nbu, nbx = St::nbx;
  if (i < nbu) {
    lo = st.lbu[i];
    up = st.ubu[i];
  } else if (i < nbu + nbx) {
    lo = st.lbx[i - nbu];
    up = st.ubx[i - nbu];
  } else {
    lo = st.lg[i - nbu - nbx];
    up = st.ug[i - nbu - nbx];
  }
}

}  // namespace detail

/// \brief Riccati-recursion interior-point solver for `OcpQp<Layout>` (HPIPM-class).
///
/// \par Allocation
/// none in solve(): the workspace is a per-stage array of blocks owned by the object, fixed-size where they
/// fit and heap-allocated once, in the constructor, where they do not (condensed stages with many inputs).
/// Large horizons make the object large: keep it as a member or on the heap.
/// \par Warm start
/// `kPrimal` keeps u, x of the given solution; `kPrimalDual` keeps u, x, pi and the multipliers (slacks
/// are rebuilt from the primal point).
template <class Qp>
class RiccatiIpm {
 public:
  using Problem = Qp;
  using Layout = typename Qp::layout;
  using Solution = OcpSolution<Layout>;
  using Settings = IpmSettings;

  explicit RiccatiIpm(const IpmSettings& s = IpmSettings::for_mode(IpmMode::kSpeed)) : settings_(s) {}

  IpmSettings& settings() noexcept { return settings_; }
  const IpmSettings& settings() const noexcept { return settings_; }

  /// Solves `qp`; the result (and, for a warm start, the starting point) is in `sol`. `change` says what differs
  /// from the previous solve's problem: unchanged matrices and bounds skip their validation and the structure
  /// analysis, an unchanged Hessian skips its comparison with the one last probed for convexity.
  SolveInfo solve(const Problem& qp, Solution& sol, WarmStart ws = WarmStart::kNone,
                  ProblemChange change = ProblemChange::everything()) noexcept {
    Stopwatch clock;
    SolveInfo info;
    // What an earlier solve checked and analysed stands only when that solve got past both.
    if (!data_known_) change = ProblemChange::everything();
    data_known_ = false;
    if (validate(qp, change) != DataCheck::kValid) {
      info.status = Status::kInvalidInput;
      return finish_invalid(qp, sol, info, clock);
    }
    if (change.hessian) find_zero_cross_terms(qp);
    if (change.matrices || change.bounds ? !analyse(qp) : !dropped_rows_feasible(qp)) {
      info.status = Status::kPrimalInfeasible;
      return finish_invalid(qp, sol, info, clock);
    }
    data_known_ = true;
    // Convexity probe: factorise the equality-constrained problem (no barrier). It also gives the
    // minimiser of that problem, a cold start that satisfies the dynamics. A warm start whose Hessian blocks
    // and fixed inputs are those of the last probed problem skips it once those blocks are known to be
    // positive semidefinite stage by stage (then the problem is convex whatever its A and B): the MPC's case,
    // where each cycle changes the dynamics, the gradient and the bounds but not Q, R and S.
    reg_ = settings_.reg_prim;
    set_point_zero(qp);
    const bool hessian_as_seen = hessian_seen_ && (change.hessian ? same_hessian(qp) : same_fixed());
    bool probe_needed = true;
    if (ws != WarmStart::kNone && hessian_as_seen) {
      if (hessian_psd_ < 0) hessian_psd_ = stage_blocks_psd(qp) ? 1 : 0;
      probe_needed = hessian_psd_ != 1;
    }
    detail::CholResult probe = detail::CholResult::kOk;
    if (probe_needed) {
      compute_residuals(qp, /*with_ineq=*/false);
      probe = factorize(qp, /*barrier=*/false);
      ++info.factorizations;
      if (probe == detail::CholResult::kIndefinite) {
        hessian_seen_ = false;
        info.status = Status::kNotConvex;
        return finish_invalid(qp, sol, info, clock);
      }
      if (!hessian_as_seen) {
        remember_hessian(qp);
        hessian_psd_ = -1;
      }
    }
    if (ws == WarmStart::kNone) {
      cold_start(qp, probe == detail::CholResult::kOk);
    } else {
      load_warm(qp, sol, ws == WarmStart::kPrimalDual);
    }
    reg_ = settings_.reg_prim;

    qp_ = &qp;
    Status st = detail::mehrotra_loop(*this, settings_, clock, info);
    if (ws != WarmStart::kNone && (st == Status::kMaxIterations || st == Status::kNumericalFailure) &&
        !clock.exceeded(settings_.time_budget_s)) {
      // A warm point that stalls is no reason to fail: in the MPC's closed loop a quarter of the warm starts
      // stalled at once (a step collapsing below alpha_min where the contact schedule moved the fixed inputs).
      // Start again from the cold, equality-constrained point; the iterations of both attempts are reported.
      const int warm_iterations = info.iterations;
      set_point_zero(qp);
      reg_ = settings_.reg_prim;
      compute_residuals(qp, /*with_ineq=*/false);
      const detail::CholResult cold = factorize(qp, /*barrier=*/false);
      ++info.factorizations;
      cold_start(qp, cold == detail::CholResult::kOk);
      reg_ = settings_.reg_prim;
      st = detail::mehrotra_loop(*this, settings_, clock, info);
      info.iterations += warm_iterations;
    }
    write_solution(qp, sol);
    info.objective = objective(qp, sol);
    if (st == Status::kSolved && !sol.all_finite()) st = Status::kNumericalFailure;
    if (st != Status::kSolved && looks_infeasible()) st = Status::kPrimalInfeasible;
    info.status = st;
    apply_contract(info, kkt_residual(qp, sol), kkt_tolerance());
    info.solve_time_s = clock.elapsed();
    return info;
  }

  /// The status contract's tolerances: the settings' four residual tolerances.
  [[nodiscard]] KktTolerance kkt_tolerance() const noexcept { return settings_.kkt_tolerance(); }

 private:
  // The cold start from the zero point: one Newton step of the equality-constrained problem when its
  // factorisation (the probe's) succeeded, which satisfies the dynamics, then HPIPM's slacks and multipliers.
  void cold_start(const Problem& qp, bool factored) noexcept {
    if (factored) {
      solve_newton(qp, /*barrier=*/false);
      apply_primal_step(1.0);
      apply_dual_step(1.0);
    }
    init_slacks(qp, /*keep_dual=*/false);
  }

  using Work = StageArray<Layout, detail::RiccatiIpmStage>;
  template <class E>
  friend Status detail::mehrotra_loop(E&, const IpmSettings&, const Stopwatch&, SolveInfo&) noexcept;

  // ---- the pieces the shared Mehrotra loop calls ---------------------------------------------------
  double ipm_residuals() noexcept { return compute_residuals(*qp_, true); }
  bool ipm_converged(double mu) const noexcept { return converged(mu, settings_.abs_form); }
  bool ipm_finite() noexcept { return all_finite_iterate(); }
  bool ipm_factorize() noexcept { return factorize(*qp_, true) == detail::CholResult::kOk; }
  void ipm_raise_reg() noexcept { reg_ = std::max(reg_ * 100.0, 1e-10); }
  void ipm_comp_rhs(double target, bool second_order) noexcept { set_comp_rhs(target, second_order); }
  void ipm_newton() noexcept { solve_newton(*qp_, true); }
  void ipm_step_lengths(double& ap, double& ad) noexcept { step_lengths(ap, ad); }
  double ipm_trial_mu(double ap, double ad) noexcept { return trial_mu(ap, ad); }
  void ipm_store_corr() noexcept { store_corr(); }
  std::optional<Status> ipm_infeasibility() noexcept { return certificate(*qp_); }
  void ipm_update(double ap, double ad) noexcept {
    apply_primal_step(ap);
    apply_dual_step(ad);
  }

  // ---- structure analysis ---------------------------------------------------------------------
  // Marks constraint sides, fixed inputs and rows fixed by them; false when fixed data contradict a bound.
  bool analyse(const Problem& qp) noexcept {
    bool feasible = true;
    num_sides_ = 0;
    for_each_stage(
        [&](int k, const auto& st, auto& w) {
          using St = detail::Bare<decltype(st)>;
          constexpr int nu = St::nu, nbu = St::nbu, nbx = St::nbx, ng = St::ng, nh = nbu + nbx + ng;
          w.has_C = ng > 0 && St::nx > 0 && st.C.cwiseAbs().maxCoeff() > 0.0;
          if constexpr (St::nx_next > 0) {
            w.a_pat.find(st.A);
            w.b_pat.find(st.B);
          }
          w.fixed.setZero();
          w.ufix.setZero();
          for (int i = 0; i < nbu; ++i) {
            const double l = st.lbu[i], u = st.ubu[i];
            if (finite_lower(l) && finite_upper(u) && u - l <= 1e-12 * (1.0 + std::abs(l))) {
              const int j = st.idxbu[i];
              if (w.fixed[j] != 0.0) {
                // Fixed twice: the values must agree.
                if (std::abs(w.ufix[j] - 0.5 * (l + u)) > 1e-9 * (1.0 + std::abs(l))) feasible = false;
              } else {
                w.fixed[j] = 1.0;
                w.ufix[j] = 0.5 * (l + u);
              }
            }
          }
          // The free inputs, then the nonzero free columns of each row of D (column by column: contiguous reads,
          // the fixed columns skipped); a general row with none and no state term is fixed by the data.
          w.nfree = 0;
          for (int j = 0; j < nu; ++j)
            if (w.fixed[j] == 0.0) w.free_idx[w.nfree++] = j;
          for (int g = 0; g < ng; ++g) w.d_count[g] = 0;
          for (int a = 0; a < w.nfree; ++a) {
            const int j = w.free_idx[a];
            for (int g = 0; g < ng; ++g)
              if (st.D(g, j) != 0.0) w.d_cols[g * nu + w.d_count[g]++] = j;
          }
          for (int i = 0; i < nh; ++i) {
            double lo, up;
            detail::row_bounds(st, i, lo, up);
            bool drop = false;
            double val = 0.0;
            if (i < nbu) {
              const int j = st.idxbu[i];
              if (w.fixed[j] != 0.0) {
                drop = true;
                val = w.ufix[j];
              }
            } else if (i >= nbu + nbx) {
              if constexpr (ng > 0) {
                const int g = i - nbu - nbx;
                drop = w.d_count[g] == 0 && (k == 0 || !w.has_C || st.C.row(g).cwiseAbs().maxCoeff() == 0.0);
                if (drop) val = fixed_row_value(qp, st, w, g, k);
              }
            }
            if (drop) {
              if (!fixed_value_admissible(val, lo, up)) feasible = false;
              w.mask[i] = w.mask[nh + i] = 0.0;
            } else {
              w.mask[i] = finite_lower(lo) ? 1.0 : 0.0;
              w.mask[nh + i] = finite_upper(up) ? 1.0 : 0.0;
            }
          }
          num_sides_ += static_cast<int>(w.mask.sum());
        },
        qp.stages, work_);
    return feasible;
  }

  // The value of general row g of stage k when the data fix it: D ufix, plus C x_0 at stage 0 when x_0 is given.
  template <class St, class Wk>
  static double fixed_row_value(const Problem& qp, const St& st, const Wk& w, int g, int k) noexcept {
    double val = 0.0;
    if constexpr (St::nu > 0) val = st.D.row(g).dot(w.ufix);
    if constexpr (St::nx == Problem::nx0 && St::nx > 0) {
      if (k == 0) val += st.C.row(g).dot(qp.x0);
    }
    (void)qp;
    (void)k;
    return val;
  }
  // A value the data fix lies within [lo, up] up to a relative 1e-9.
  static bool fixed_value_admissible(double val, double lo, double up) noexcept {
    const double tol = 1e-9 * (1.0 + std::abs(val));
    return !((finite_lower(lo) && val < lo - tol) || (finite_upper(up) && val > up + tol));
  }

  // With the matrices and bounds as analysed before, only x_0 (data) can move the value of a dropped row: the
  // general rows of stage 0 that x_0 and fixed inputs determine (see analyse).
  bool dropped_rows_feasible(const Problem& qp) const noexcept {
    if constexpr (kX0Given) {
      using St = detail::Bare<decltype(qp.stages.template stage<0>())>;
      if constexpr (St::ng > 0 && St::nx == Problem::nx0) {
        const auto& st = qp.stages.template stage<0>();
        const auto& w = work_.template stage<0>();
        constexpr int nh = St::nbu + St::nbx + St::ng;
        for (int g = 0; g < St::ng; ++g) {
          const int i = St::nbu + St::nbx + g;
          if (w.mask[i] != 0.0 || w.mask[nh + i] != 0.0) continue;
          if (!fixed_value_admissible(fixed_row_value(qp, st, w, g, 0), st.lg[g], st.ug[g])) return false;
        }
      }
    }
    (void)qp;
    return true;
  }

  // ---- the probe's cache -------------------------------------------------------------------------
  // Whether every stage's Q, R, S and fixed inputs are bitwise those remembered.
  bool same_hessian(const Problem& qp) const noexcept {
    bool same = true;
    for_each_stage(
        [&](int, const auto& st, const auto& w) {
          if (!same) return;
          using St = detail::Bare<decltype(st)>;
          if constexpr (St::nx > 0) same = same && same_values(st.Q, w.Q_seen);
          if constexpr (St::nu > 0) {
            same = same && same_values(st.R, w.R_seen);
            if constexpr (St::nx > 0) same = same && same_values(st.S, w.S_seen);
          }
        },
        qp.stages, work_);
    return same && same_fixed();
  }
  // Whether every stage's fixed inputs are those remembered with the Hessian (its blocks declared unchanged).
  bool same_fixed() const noexcept {
    bool same = true;
    for_each_stage([&](int, const auto& w) { same = same && same_values(w.fixed, w.fixed_seen); }, work_);
    return same;
  }
  void remember_hessian(const Problem& qp) noexcept {
    for_each_stage(
        [&](int, const auto& st, auto& w) {
          w.Q_seen = st.Q;
          w.R_seen = st.R;
          w.S_seen = st.S;
          w.fixed_seen = w.fixed;
        },
        qp.stages, work_);
    hessian_seen_ = true;
  }
  // Whether each stage block [Q S_f'; S_f R_ff] (free inputs f) is positive semidefinite to a relative 1e-9:
  // Cholesky of R_ff + eps I, then of the Schur complement Q + eps I - S_f' (R_ff + eps I)^{-1} S_f. Uses the
  // factorisation's scratch (L, Wt, Qk, P), which the next factorisation overwrites.
  bool stage_blocks_psd(const Problem& qp) noexcept {
    bool psd = true;
    for_each_stage(
        [&](int, const auto& st, auto& w) {
          if (!psd) return;
          using St = detail::Bare<decltype(st)>;
          constexpr int nx = St::nx;
          const int nf = w.nfree;
          double scale = 1.0;
          for (int a = 0; a < nf; ++a) scale = std::max(scale, std::abs(st.R(w.free_idx[a], w.free_idx[a])));
          if constexpr (nx > 0) scale = std::max(scale, st.Q.diagonal().cwiseAbs().maxCoeff());
          const double eps = 1e-9 * scale;
          for (int a = 0; a < nf; ++a)
            for (int b = 0; b <= a; ++b) w.L(a, b) = st.R(w.free_idx[a], w.free_idx[b]) + (a == b ? eps : 0.0);
          if (chol(w, nf) != detail::CholResult::kOk) {
            psd = false;
            return;
          }
          if constexpr (nx > 0) {
            for (int a = 0; a < nf; ++a) {
              w.Wt.col(a) = st.S.row(w.free_idx[a]).transpose();
              for (int b = 0; b < a; ++b) w.Wt.col(a) -= w.L(a, b) * w.Wt.col(b);
              w.Wt.col(a) *= 1.0 / w.L(a, a);
            }
            w.P = st.Q;
            w.P.diagonal().array() += eps;
            for (int a = 0; a < nf; ++a) w.P.noalias() -= w.Wt.col(a) * w.Wt.col(a).transpose();
            psd = detail::cholesky_lower(w.P, nx) == detail::CholResult::kOk;
          }
        },
        qp.stages, work_);
    return psd;
  }

  // ---- iterate handling -------------------------------------------------------------------------
  void set_point_zero(const Problem& qp) noexcept {
    for_each_stage(
        [&](int k, auto& w) {
          w.u = w.ufix;
          w.x.setZero();
          if (k == 0) set_x0(qp, w);
          w.pi.setZero();
          w.lam.setZero();
          w.t.setOnes();
          w.dt.setZero();
          w.dlam.setZero();
        },
        work_);
  }

  template <class Wk>
  static void set_x0(const Problem& qp, Wk& w) noexcept {
    if constexpr (Wk::nx == Problem::nx0 && Wk::nx > 0) w.x = qp.x0;
  }

  // Slacks from the primal point; boxes are pushed inside by thr first (HPIPM's t0_init = 2 rule).
  void init_slacks(const Problem& qp, bool keep_dual) noexcept {
    constexpr double thr = 0.1;
    const double mu0 = settings_.mu0;
    for_each_stage(
        [&](int k, const auto& st, auto& w) {
          using St = detail::Bare<decltype(st)>;
          constexpr int nbu = St::nbu, nbx = St::nbx, nh = St::nbu + St::nbx + St::ng;
          // Push boxed variables inside their boxes.
          for (int i = 0; i < nbu + nbx; ++i) {
            if (w.mask[i] == 0.0 && w.mask[nh + i] == 0.0) continue;
            double lo, up;
            detail::row_bounds(st, i, lo, up);
            double& z = i < nbu ? w.u[st.idxbu[i]] : w.x[st.idxbx[i - nbu]];
            if (i >= nbu && k == 0) continue;
            const bool hl = w.mask[i] != 0.0, hu = w.mask[nh + i] != 0.0;
            if (hl && hu && up - lo < 2.0 * thr) {
              z = 0.5 * (lo + up);
            } else {
              if (hl && z < lo + thr) z = lo + thr;
              if (hu && z > up - thr) z = up - thr;
            }
          }
          Vec<nh> v;
          detail::constraint_values(st, w, w.u, w.x, v);
          for (int i = 0; i < nh; ++i) {
            double lo, up;
            detail::row_bounds(st, i, lo, up);
            set_side(w, i, v[i] - lo, thr, mu0, keep_dual);
            set_side(w, nh + i, up - v[i], thr, mu0, keep_dual);
          }
        },
        qp.stages, work_);
  }

  template <class Wk>
  static void set_side(Wk& w, int i, double slack, double tmin, double mu0, bool keep_dual) noexcept {
    if (w.mask[i] == 0.0) {
      w.t[i] = 1.0;
      w.lam[i] = 0.0;
      return;
    }
    w.t[i] = std::max(slack, tmin);
    w.lam[i] = keep_dual ? std::max(w.lam[i], tmin) : mu0 / w.t[i];
  }

  void load_warm(const Problem& qp, const Solution& sol, bool dual) noexcept {
    for_each_stage(
        [&](int k, auto& w, const auto& s) {
          using Wk = detail::Bare<decltype(w)>;
          constexpr int nbu = Wk::nbu, nbx = Wk::nbx, ng = Wk::ng, nh = Wk::nh;
          for (int j = 0; j < Wk::nu; ++j) w.u[j] = w.fixed[j] != 0.0 ? w.ufix[j] : s.u[j];
          w.x = s.x;
          if (k == 0) set_x0(qp, w);
          if (dual) {
            w.pi = s.pi;
            w.lam.template segment<nbu>(0) = s.lam_lbu;
            w.lam.template segment<nbx>(nbu) = s.lam_lbx;
            w.lam.template segment<ng>(nbu + nbx) = s.lam_lg;
            w.lam.template segment<nbu>(nh) = s.lam_ubu;
            w.lam.template segment<nbx>(nh + nbu) = s.lam_ubx;
            w.lam.template segment<ng>(nh + nbu + nbx) = s.lam_ug;
          } else {
            w.pi.setZero();
          }
          // Non-finite warm data is replaced by a cold value.
          if (!legqp::all_finite(w.u) || !legqp::all_finite(w.x) || !legqp::all_finite(w.pi) ||
              !legqp::all_finite(w.lam)) {
            w.u = w.ufix;
            w.x.setZero();
            if (k == 0) set_x0(qp, w);
            w.pi.setZero();
            w.lam.setZero();
          }
        },
        work_, sol.stages);
    if (!dual) {
      init_slacks(qp, false);
      return;
    }
    // Hot start: slacks from the primal point, both kept off zero so the first step can move.
    const double floor_t = settings_.warm_floor;
    for_each_stage(
        [&](int, const auto& st, auto& w) {
          using St = detail::Bare<decltype(st)>;
          constexpr int nh = St::nbu + St::nbx + St::ng;
          Vec<nh> v;
          detail::constraint_values(st, w, w.u, w.x, v);
          for (int i = 0; i < nh; ++i) {
            double lo, up;
            detail::row_bounds(st, i, lo, up);
            set_side(w, i, v[i] - lo, floor_t, 0.0, true);
            set_side(w, nh + i, up - v[i], floor_t, 0.0, true);
          }
        },
        qp.stages, work_);
  }

  // ---- residuals ------------------------------------------------------------------------------
  // Computes every residual at the current point, their norms, and returns mu (mean complementarity).
  double compute_residuals(const Problem& qp, bool with_ineq) noexcept {
    double stat = 0.0, eq = 0.0, ineq = 0.0, comp = 0.0, sum_comp = 0.0;
    for_each_stage(
        [&](int k, const auto& st, auto& w) {
          using St = detail::Bare<decltype(st)>;
          constexpr int nh = St::nbu + St::nbx + St::ng;
          detail::gemm_set(w.ru, st.R, w.u);
          if (w.has_S) detail::gemm_add(w.ru, st.S, w.x);
          w.ru += st.r;
          detail::gemm_set(w.rx, st.Q, w.x);
          if (w.has_S) detail::gemm_add(w.rx, st.S.transpose(), w.u);
          w.rx += st.q;
          if constexpr (St::nx_next > 0) {
            detail::pat_add_tmul(w.b_pat, st.B, w.pi, w.ru);
            detail::pat_add_tmul(w.a_pat, st.A, w.pi, w.rx);
          }
          if (with_ineq) {
            Vec<nh> v;
            detail::constraint_values(st, w, w.u, w.x, v);
            detail::for_each_row_block(st, [&](auto offset, const auto& lo, const auto& up) {
              constexpr int o = decltype(offset)::value;
              for (int i = 0; i < static_cast<int>(lo.size()); ++i) {
                const int l = o + i, u = nh + o + i;
                w.rd[l] = w.mask[l] != 0.0 ? v[l] - lo[i] - w.t[l] : 0.0;
                w.rd[u] = w.mask[u] != 0.0 ? up[i] - v[l] - w.t[u] : 0.0;
              }
            });
            const Vec<nh> y = w.lam.template tail<nh>() - w.lam.template head<nh>();
            detail::add_jt(st, w, y, w.ru, w.rx);
            if constexpr (nh > 0) {
              // rd is 0 on masked sides; the mask keeps their lam t out of the sums.
              ineq = std::max(ineq, w.rd.cwiseAbs().maxCoeff());
              const Vec<2 * nh> c = w.lam.cwiseProduct(w.t).cwiseProduct(w.mask);
              comp = std::max(comp, c.maxCoeff());
              sum_comp += c.sum();
            }
          } else {
            w.rd.setZero();
          }
          for (int j = 0; j < St::nu; ++j) {
            if (w.fixed[j] != 0.0) w.ru[j] = 0.0;
            stat = std::max(stat, std::abs(w.ru[j]));
          }
          (void)k;
        },
        qp.stages, work_);
    for_each_step(
        [&](int, auto cur, auto nxt) {
          const auto& [st, w] = cur;
          auto& [stn, wn] = nxt;
          (void)stn;
          w.rb = st.b - wn.x;
          detail::pat_add_mul(w.a_pat, st.A, w.x, w.rb);
          detail::pat_add_mul(w.b_pat, st.B, w.u, w.rb);
          wn.rx -= w.pi;
          eq = std::max(eq, w.rb.template lpNorm<Eigen::Infinity>());
          stat = std::max(stat, wn.rx.template lpNorm<Eigen::Infinity>());
        },
        qp.stages, work_);
    res_stat_ = stat;
    res_eq_ = eq;
    res_ineq_ = ineq;
    res_comp_ = comp;
    mu_ = num_sides_ > 0 ? sum_comp / num_sides_ : 0.0;
    return mu_;
  }

  bool converged(double mu, bool abs_form) const noexcept {
    // The absolute form stops on mu as HPIPM's speed_abs does, and on stationarity too: after shortened steps
    // (a warm start far from the new solution) the iterate can reach a small mu away from stationarity.
    if (abs_form)
      return mu <= settings_.tol_comp && res_eq_ <= settings_.tol_stat && res_ineq_ <= settings_.tol_stat &&
             res_stat_ <= settings_.tol_stat && res_comp_ <= settings_.tol_comp;
    return res_stat_ <= settings_.tol_stat && res_eq_ <= settings_.tol_eq && res_ineq_ <= settings_.tol_ineq &&
           res_comp_ <= settings_.tol_comp;
  }

  // Which stages have S = 0, so that their residuals and barrier blocks skip the products with it.
  void find_zero_cross_terms(const Problem& qp) noexcept {
    for_each_stage(
        [&](int, const auto& st, auto& w) {
          using St = detail::Bare<decltype(st)>;
          if constexpr (St::nu > 0 && St::nx > 0) {
            w.has_S = st.S.cwiseAbs().maxCoeff() > 0.0;
          } else {
            w.has_S = false;
          }
        },
        qp.stages, work_);
  }

  // ---- Newton system --------------------------------------------------------------------------
  // Stage matrices with the barrier terms: Rt = R + reg + J_u'GJ_u, St = S + D'G C, Qt = Q + reg + J_x'GJ_x.
  template <class St, class Wk, class MR, class MS, class MQ>
  void barrier_blocks(const St& st, Wk& w, bool barrier, MR& Rt, MS& Stt, MQ& Qt) const noexcept {
    constexpr int nbu = St::nbu, nbx = St::nbx, ng = St::ng, nh = nbu + nbx + ng;
    Rt = st.R;
    Rt.diagonal().array() += reg_;
    w.sk_used = w.has_S || w.has_C;
    if (w.sk_used) Stt = st.S;
    Qt = st.Q;
    Qt.diagonal().array() += reg_;
    if (!barrier) {
      w.gam_h.setZero();
      return;
    }
    // One division per side and iteration: the Newton solves of the iteration multiply by it (a masked side
    // has t = 1 and mask 0, so its inverse is 0 and every term it enters vanishes).
    w.inv_t = w.mask.cwiseQuotient(w.t);
    w.gam_h = w.lam.template head<nh>().cwiseProduct(w.inv_t.template head<nh>()) +
              w.lam.template tail<nh>().cwiseProduct(w.inv_t.template tail<nh>());
    for (int i = 0; i < nbu; ++i) Rt(st.idxbu[i], st.idxbu[i]) += w.gam_h[i];
    for (int i = 0; i < nbx; ++i) Qt(st.idxbx[i], st.idxbx[i]) += w.gam_h[nbu + i];
    if constexpr (ng > 0) {
      // D' G D as rank-one terms over the nonzero (free) columns of each row.
      for (int g = 0; g < ng; ++g) {
        const double gam = w.gam_h[nbu + nbx + g];
        if (gam == 0.0) continue;
        const int cnt = w.d_count[g];
        for (int a = 0; a < cnt; ++a) {
          const int ja = w.d_cols[g * St::nu + a];
          const double da = gam * st.D(g, ja);
          for (int b = 0; b < cnt; ++b) {
            const int jb = w.d_cols[g * St::nu + b];
            Rt(ja, jb) += da * st.D(g, jb);
          }
          if constexpr (St::nx > 0) {
            if (w.has_C) Stt.row(ja) += da * st.C.row(g);
          }
        }
        if constexpr (St::nx > 0) {
          if (w.has_C) Qt.noalias() += (gam * st.C.row(g).transpose()).lazyProduct(st.C.row(g));
        }
      }
    }
  }

  // Backward Riccati factorisation (classical form: Cholesky of the reduced input Hessian only).
  detail::CholResult factorize(const Problem& qp, bool barrier) noexcept {
    detail::CholResult result = detail::CholResult::kOk;
    {
      const auto& st = qp.stages.terminal();
      auto& w = work_.terminal();
      barrier_blocks(st, w, barrier, w.Rk, w.Sk, w.P);
    }
    for_each_step_reverse(
        [&](int, auto cur, auto nxt) {
          if (result == detail::CholResult::kIndefinite) return;
          const auto& [st, w] = cur;  // w: the tuple holds a non-const reference
          const auto& [stn, wn] = nxt;
          (void)stn;
          using St = detail::Bare<decltype(st)>;
          constexpr int nx = St::nx;
          auto& Rk = w.Rk;
          auto& Sk = w.Sk;
          auto& PB = w.PB;
          auto& Rc = w.Rc;
          auto& Qk = w.Qk;
          barrier_blocks(st, w, barrier, Rk, Sk, Qk);
          // Only the free inputs enter the recursion: the fixed ones are eliminated exactly.
          const int nf = w.nfree;
          if (w.b_pat.sparse) {
            for (int a = 0; a < nf; ++a) w.b_pat.mul_col(wn.P, st.B, w.free_idx[a], PB.col(a));
            for (int a = 0; a < nf; ++a)
              for (int b = 0; b <= a; ++b)
                Rc(a, b) = Rk(w.free_idx[a], w.free_idx[b]) + w.b_pat.col_dot(st.B, w.free_idx[b], PB.col(a));
          } else {
            for (int a = 0; a < nf; ++a) PB.col(a).noalias() = wn.P.lazyProduct(st.B.col(w.free_idx[a]));
            for (int a = 0; a < nf; ++a)
              for (int b = 0; b <= a; ++b)
                Rc(a, b) = Rk(w.free_idx[a], w.free_idx[b]) + PB.col(a).dot(st.B.col(w.free_idx[b]));
          }
          w.L = Rc;
          const detail::CholResult r = chol(w, nf);
          if (r == detail::CholResult::kIndefinite) {
            result = r;
            return;
          }
          if (r == detail::CholResult::kSingular) {
            // Singular to working precision: continue on a regularised copy (the probe classifies every stage;
            // the IPM retries with a larger regularisation).
            result = detail::CholResult::kSingular;
            w.L = Rc;
            double dmax = 1.0;
            for (int a = 0; a < nf; ++a) dmax = std::max(dmax, std::abs(Rc(a, a)));
            for (int a = 0; a < nf; ++a) w.L(a, a) += 1e-8 * dmax;
            if (chol(w, nf) != detail::CholResult::kOk) {
              result = detail::CholResult::kIndefinite;
              return;
            }
          }
          for (int a = 0; a < nf; ++a) w.Ldinv[a] = 1.0 / w.L(a, a);
          if constexpr (nx > 0) {
            // With a sparse A, A'P = (P A)' first (P A by axpys over A's nonzeros); then the columns of A'P B
            // and of A'P A are sums over the nonzeros of B's and A's columns.
            const bool sparse_a = w.a_pat.sparse;
            if (sparse_a) {
              for (int c = 0; c < nx; ++c) w.a_pat.mul_col(wn.P, st.A, c, w.PA.col(c));
              w.AtP = w.PA.transpose();
            }
            // Each column is accumulated in a local (registers, for the SRBD's 13 states) and stored once.
            for (int a = 0; a < nf; ++a) {
              const int ja = w.free_idx[a];
              Vec<nx> wa = w.sk_used ? Vec<nx>(Sk.row(ja).transpose()) : Vec<nx>::Zero();
              if (sparse_a && w.b_pat.sparse) {
                for (int i = w.b_pat.start[ja]; i < w.b_pat.start[ja + 1]; ++i)
                  detail::axpy(st.B(w.b_pat.rows[i], ja), w.AtP.col(w.b_pat.rows[i]), wa);
              } else {
                wa.noalias() += st.A.transpose().lazyProduct(PB.col(a));
              }
              for (int b = 0; b < a; ++b) detail::axpy(-w.L(a, b), w.Wt.col(b), wa);
              w.Wt.col(a) = wa * w.Ldinv[a];
            }
            if (!sparse_a) detail::gemm_set(w.AtP, st.A.transpose(), wn.P);
            // P = Qk + A'P A - Wt Wt', column j as Qk.col(j) + sum A(r, j) (A'P).col(r) - sum Wt(j, a) Wt.col(a).
            for (int j = 0; j < nx; ++j) {
              Vec<nx> pj = Qk.col(j);
              if (sparse_a) {
                for (int i = w.a_pat.start[j]; i < w.a_pat.start[j + 1]; ++i)
                  detail::axpy(st.A(w.a_pat.rows[i], j), w.AtP.col(w.a_pat.rows[i]), pj);
              } else {
                detail::gemm_add(pj, w.AtP, st.A.col(j));
              }
              for (int a = 0; a < nf; ++a) detail::axpy(-w.Wt(j, a), w.Wt.col(a), pj);
              w.P.col(j) = pj;
            }
          }
        },
        qp.stages, work_);
    return result;
  }

  // Cholesky of the leading nf x nf block of w.L: row-oriented loops for small fixed blocks, column
  // axpys for large heap blocks (same pivot classification).
  template <class Wk>
  static detail::CholResult chol(Wk& w, int nf) noexcept {
    if constexpr (Wk::kLarge) {
      return detail::cholesky_lower_cols(w.L, nf);
    } else {
      return detail::cholesky_lower(w.L, nf);
    }
  }

  // Complementarity right-hand side: rm = lam t (+ dt_aff dlam_aff) - target on real sides.
  void set_comp_rhs(double target, bool second_order) noexcept {
    for_each_stage(
        [&](int, auto& w) {
          for (int i = 0; i < w.rm.size(); ++i)
            w.rm[i] = w.mask[i] != 0.0 ? w.lam[i] * w.t[i] - target + (second_order ? w.corr[i] : 0.0) : 0.0;
        },
        work_);
  }

  void store_corr() noexcept {
    for_each_stage([&](int, auto& w) { w.corr = w.dt.cwiseProduct(w.dlam); }, work_);
  }

  // Reduced gradient of a stage: residual plus J'(gam_l - gam_u), gam = (rm + lam rd) / t.
  template <class St, class Wk, class GU, class GX>
  static void reduced_gradient(const St& st, const Wk& w, bool barrier, GU& gu, GX& gx) noexcept {
    constexpr int nh = St::nbu + St::nbx + St::ng;
    gu = w.ru;
    gx = w.rx;
    if (!barrier) return;
    // rm, lam and rd are 0 on masked sides, and so is inv_t.
    const Vec<2 * nh> g = (w.rm + w.lam.cwiseProduct(w.rd)).cwiseProduct(w.inv_t);
    const Vec<nh> y = g.template head<nh>() - g.template tail<nh>();
    add_jt_static(st, w, y, gu, gx);
  }
  template <class St, class Wk, class Y, class GU, class GX>
  static void add_jt_static(const St& st, const Wk& w, const Y& y, GU& gu, GX& gx) noexcept {
    detail::add_jt(st, w, y, gu, gx);
  }

  // Solves the Newton system with the current factorisation and right-hand sides; fills the step.
  void solve_newton(const Problem& qp, bool barrier) noexcept {
    {
      const auto& st = qp.stages.terminal();
      auto& w = work_.terminal();
      using St = detail::Bare<decltype(st)>;
      Vec<St::nu> gu;
      reduced_gradient(st, w, barrier, gu, w.p);
    }
    for_each_step_reverse(
        [&](int, auto cur, auto nxt) {
          const auto& [st, w] = cur;  // w: the tuple holds a non-const reference
          const auto& [stn, wn] = nxt;
          (void)stn;
          using St = detail::Bare<decltype(st)>;
          constexpr int nx = St::nx, nu = St::nu, nxn = St::nx_next;
          Vec<nu> gu;
          Vec<nx> gx;
          reduced_gradient(st, w, barrier, gu, gx);
          Vec<nxn> pc = wn.p;
          detail::gemm_add(pc, wn.P, w.rb);
          const int nf = w.nfree;
          if (w.b_pat.sparse) {
            for (int a = 0; a < nf; ++a) w.w[a] = gu[w.free_idx[a]] + w.b_pat.col_dot(st.B, w.free_idx[a], pc);
          } else {
            for (int a = 0; a < nf; ++a) w.w[a] = gu[w.free_idx[a]] + st.B.col(w.free_idx[a]).dot(pc);
          }
          if constexpr (detail::Bare<decltype(w)>::kLarge) {
            detail::solve_lower_cols(w.L, nf, w.w);
          } else {
            detail::solve_lower_dinv(w.L, w.Ldinv, w.w, nf);
          }
          if constexpr (nx > 0) {
            w.p = gx;
            detail::pat_add_tmul(w.a_pat, st.A, pc, w.p);
            for (int a = 0; a < nf; ++a) detail::axpy(-w.w[a], w.Wt.col(a), w.p);
          }
        },
        qp.stages, work_);
    for_each_step(
        [&](int k, auto cur, auto nxt) {
          const auto& [st, w] = cur;  // w: the tuple holds a non-const reference
          const auto& [stn, wn] = nxt;
          (void)stn;
          if (k == 0) w.dx.setZero();
          const int nf = w.nfree;
          using Wk = detail::Bare<decltype(w)>;
          Vec<Wk::nu> c;
          for (int a = 0; a < nf; ++a) {
            c[a] = w.w[a];
            if constexpr (Wk::nx > 0) c[a] += w.Wt.col(a).dot(w.dx);
          }
          if constexpr (Wk::kLarge) {
            detail::solve_lower_transpose_cols(w.L, nf, c);
          } else {
            detail::solve_lower_transpose_dinv(w.L, w.Ldinv, c, nf);
          }
          w.du.setZero();
          for (int a = 0; a < nf; ++a) w.du[w.free_idx[a]] = -c[a];
          wn.dx = w.rb;
          detail::pat_add_mul(w.a_pat, st.A, w.dx, wn.dx);
          detail::pat_add_mul(w.b_pat, st.B, w.du, wn.dx);
          w.dpi = wn.p;
          detail::gemm_add(w.dpi, wn.P, wn.dx);
        },
        qp.stages, work_);
    if (!barrier) return;
    for_each_stage(
        [&](int, const auto& st, auto& w) {
          using St = detail::Bare<decltype(st)>;
          constexpr int nh = St::nbu + St::nbx + St::ng;
          Vec<nh> dv;
          detail::constraint_values(st, w, w.du, w.dx, dv);
          // Masked sides get dt = dlam = 0 (mask and inv_t are 0 there).
          w.dt.template head<nh>() = (dv + w.rd.template head<nh>()).cwiseProduct(w.mask.template head<nh>());
          w.dt.template tail<nh>() = (w.rd.template tail<nh>() - dv).cwiseProduct(w.mask.template tail<nh>());
          w.dlam = -(w.rm + w.lam.cwiseProduct(w.dt)).cwiseProduct(w.inv_t);
        },
        qp.stages, work_);
  }

  void step_lengths(double& ap, double& ad) noexcept {
    ap = 1.0;
    ad = 1.0;
    for_each_stage(
        [&](int, auto& w) {
          ap = detail::max_step(w.t, w.dt, w.mask, ap);
          ad = detail::max_step(w.lam, w.dlam, w.mask, ad);
        },
        work_);
    if (!settings_.split_step) ap = ad = std::min(ap, ad);
  }

  double trial_mu(double ap, double ad) noexcept {
    if (num_sides_ == 0) return 0.0;
    double s = 0.0;
    for_each_stage([&](int, auto& w) { s += detail::trial_comp_sum(w.lam, w.dlam, w.t, w.dt, w.mask, ap, ad); },
                   work_);
    return s / num_sides_;
  }

  void apply_primal_step(double a) noexcept {
    for_each_stage(
        [&](int k, auto& w) {
          w.u += a * w.du;
          if (k > 0) w.x += a * w.dx;
          for (int i = 0; i < w.t.size(); ++i)
            if (w.mask[i] != 0.0) w.t[i] = std::max(w.t[i] + a * w.dt[i], detail::kIpmFloor);
        },
        work_);
  }
  void apply_dual_step(double a) noexcept {
    for_each_stage(
        [&](int, auto& w) {
          w.pi += a * w.dpi;
          for (int i = 0; i < w.lam.size(); ++i)
            if (w.mask[i] != 0.0) w.lam[i] = std::max(w.lam[i] + a * w.dlam[i], detail::kIpmFloor);
        },
        work_);
  }

  bool all_finite_iterate() noexcept {
    bool ok = true;
    for_each_stage(
        [&](int, auto& w) {
          ok = ok && legqp::all_finite(w.u) && legqp::all_finite(w.x) && legqp::all_finite(w.pi) &&
               legqp::all_finite(w.lam) && legqp::all_finite(w.t);
        },
        work_);
    return ok && std::isfinite(mu_);
  }

  // ---- infeasibility certificates ---------------------------------------------------------------
  // Read off a diverging iterate, as DenseIpm does on its dense rows, here on the stage structure (tolerances
  // relative to the size of the data; the primal cut far tighter than its margin, so that a feasible problem
  // cannot pass it). With w = the multiplier part of stationarity (B'pi_k + J_u'(lam_u - lam_l) in u,
  // A'pi_k - pi_{k-1} + J_x'(lam_u - lam_l) in x):
  //  primal: w ~ 0 on the free variables and b'pi + lo'lam_l - up'lam_u + (x0, ufix)'w > 0: for every feasible
  //          point that sum would be <= 0, so none exists;
  //  dual:   a direction d = (u, x) / |(u, x)| of the free variables with H d ~ 0, the dynamics homogeneous in d,
  //          J d inside the recession cone of the finite sides and r'u + q'x < 0 along it: the cost is unbounded.
  // The stage workspaces' step vectors (du, dx, dpi) serve as scratch: the next Newton solve overwrites them.
  std::optional<Status> certificate(const Problem& qp) noexcept {
    // The size of the iterate first: the data scales are read only when it diverges (every iteration calls this).
    double nd = 0.0, nz = 0.0;
    for_each_stage(
        [&](int k, auto& w) {
          using Wk = detail::Bare<decltype(w)>;
          if constexpr (Wk::nxn > 0) nd = std::max(nd, w.pi.template lpNorm<Eigen::Infinity>());
          for (int i = 0; i < Wk::nc; ++i) nd = std::max(nd, w.mask[i] * w.lam[i]);
          for (int j = 0; j < Wk::nu; ++j)
            if (w.fixed[j] == 0.0) nz = std::max(nz, std::abs(w.u[j]));
          if (k > 0 || !kX0Given) nz = std::max(nz, max_abs(w.x));
        },
        work_);
    // Both tests below need nd > 1e6 or nz > 1e6 sb with sb >= 1.
    if (!(nd > 1e6) && !(nz > 1e6)) return std::nullopt;
    double sj = 1.0, sb = 1.0, sg = 1.0;
    for_each_stage(
        [&](int, const auto& st, auto& w) {
          using St = detail::Bare<decltype(st)>;
          constexpr int nh = St::nbu + St::nbx + St::ng;
          if constexpr (St::nx_next > 0) {
            sj = std::max(sj, 1.0 + std::max(max_abs(st.A), max_abs(st.B)));
            sb = std::max(sb, 1.0 + st.b.template lpNorm<Eigen::Infinity>());
          }
          if constexpr (St::ng > 0) sj = std::max(sj, 1.0 + std::max(max_abs(st.C), max_abs(st.D)));
          for (int i = 0; i < nh; ++i) {
            double lo, up;
            detail::row_bounds(st, i, lo, up);
            if (w.mask[i] != 0.0) sb = std::max(sb, 1.0 + std::abs(lo));
            if (w.mask[nh + i] != 0.0) sb = std::max(sb, 1.0 + std::abs(up));
          }
          for (int j = 0; j < St::nu; ++j) sg = std::max(sg, 1.0 + std::abs(st.r[j]));
          for (int j = 0; j < St::nx; ++j) sg = std::max(sg, 1.0 + std::abs(st.q[j]));
        },
        qp.stages, work_);
    if (nd > 1e6 && primal_certificate(qp, nd, sj, sb)) return Status::kPrimalInfeasible;
    if (nz > 1e6 * sb && dual_certificate(qp, nz, sj, sg)) return Status::kDualInfeasible;
    return std::nullopt;
  }

  // x_0 is data (qp.x0), not a variable, when the first stage has states.
  static constexpr bool kX0Given = Problem::nx0 > 0;

  template <class M>
  static double max_abs(const M& m) noexcept {
    return m.size() > 0 ? m.cwiseAbs().maxCoeff() : 0.0;
  }

  bool primal_certificate(const Problem& qp, double nd, double sj, double sb) noexcept {
    double cut = 0.0;
    for_each_stage(
        [&](int, const auto& st, auto& w) {
          using St = detail::Bare<decltype(st)>;
          constexpr int nh = St::nbu + St::nbx + St::ng;
          w.du.setZero();
          w.dx.setZero();
          if constexpr (St::nx_next > 0) {
            detail::pat_add_tmul(w.b_pat, st.B, w.pi, w.du);
            detail::pat_add_tmul(w.a_pat, st.A, w.pi, w.dx);
            cut += st.b.dot(w.pi);
          }
          Vec<nh> y;
          for (int i = 0; i < nh; ++i) {
            double lo, up;
            detail::row_bounds(st, i, lo, up);
            const double ll = w.mask[i] * w.lam[i], lu = w.mask[nh + i] * w.lam[nh + i];
            y[i] = lu - ll;
            if (ll != 0.0) cut += lo * ll;
            if (lu != 0.0) cut -= up * lu;
          }
          detail::add_jt(st, w, y, w.du, w.dx);
        },
        qp.stages, work_);
    for_each_step(
        [&](int, auto cur, auto nxt) {
          const auto& [st, w] = cur;
          auto& [stn, wn] = nxt;
          (void)st;
          (void)stn;
          wn.dx -= w.pi;
        },
        qp.stages, work_);
    double wfree = 0.0;
    for_each_stage(
        [&](int k, auto& w) {
          using Wk = detail::Bare<decltype(w)>;
          for (int j = 0; j < Wk::nu; ++j) {
            if (w.fixed[j] != 0.0) cut += w.ufix[j] * w.du[j];
            else wfree = std::max(wfree, std::abs(w.du[j]));
          }
          if (k == 0 && kX0Given) {
            if constexpr (Wk::nx == Problem::nx0 && Wk::nx > 0) cut += qp.x0.dot(w.dx);
          } else {
            wfree = std::max(wfree, max_abs(w.dx));
          }
        },
        work_);
    return wfree <= 1e-9 * sj * nd && cut > 1e-6 * sb * nd;
  }

  bool dual_certificate(const Problem& qp, double nz, double sj, double sg) noexcept {
    constexpr double eps = 1e-6;
    double gd = 0.0, hd = 0.0, eq = 0.0, hscale = 1.0;
    bool in_cone = true;
    // The direction: free inputs and the states that are variables, scaled to unit norm.
    for_each_stage(
        [&](int k, auto& w) {
          using Wk = detail::Bare<decltype(w)>;
          for (int j = 0; j < Wk::nu; ++j) w.du[j] = w.fixed[j] != 0.0 ? 0.0 : w.u[j] / nz;
          if (k == 0 && kX0Given) w.dx.setZero();
          else w.dx = w.x / nz;
        },
        work_);
    for_each_stage(
        [&](int, const auto& st, auto& w) {
          using St = detail::Bare<decltype(st)>;
          constexpr int nh = St::nbu + St::nbx + St::ng;
          gd += st.r.dot(w.du) + st.q.dot(w.dx);
          hscale = std::max({hscale, 1.0 + max_abs(st.R), 1.0 + max_abs(st.Q), 1.0 + max_abs(st.S)});
          Vec<St::nu> hu;
          Vec<St::nx> hx;
          detail::gemm_set(hu, st.R, w.du);
          detail::gemm_add(hu, st.S, w.dx);
          detail::gemm_set(hx, st.Q, w.dx);
          detail::gemm_add(hx, st.S.transpose(), w.du);
          for (int j = 0; j < St::nu; ++j)
            if (w.fixed[j] == 0.0) hd = std::max(hd, std::abs(hu[j]));
          hd = std::max(hd, max_abs(hx));
          Vec<nh> v;
          detail::constraint_values(st, w, w.du, w.dx, v);
          for (int i = 0; i < nh; ++i) {
            if (w.mask[i] != 0.0 && v[i] < -eps * sj) in_cone = false;
            if (w.mask[nh + i] != 0.0 && v[i] > eps * sj) in_cone = false;
          }
        },
        qp.stages, work_);
    if (!in_cone || !(gd < -eps * sg)) return false;
    for_each_step(
        [&](int, auto cur, auto nxt) {
          const auto& [st, w] = cur;
          auto& [stn, wn] = nxt;
          (void)stn;
          w.dpi = -wn.dx;
          detail::pat_add_mul(w.a_pat, st.A, w.dx, w.dpi);
          detail::pat_add_mul(w.b_pat, st.B, w.du, w.dpi);
          eq = std::max(eq, max_abs(w.dpi));
        },
        qp.stages, work_);
    return hd <= eps * hscale && eq <= eps * sj;
  }

  // Diverging multipliers while the primal residual stalls: the constraints are contradictory.
  bool looks_infeasible() noexcept {
    if (res_eq_ <= 1e-6 && res_ineq_ <= 1e-6) return false;
    double lam_max = 0.0;
    // A stage without constraint rows (the terminal one of an MPC) has no multiplier: maxCoeff() of an empty
    // vector is undefined (an assertion in a build with them).
    for_each_stage(
        [&](int, auto& w) {
          if (w.lam.size() > 0) lam_max = std::max(lam_max, w.lam.cwiseProduct(w.mask).maxCoeff());
        },
        work_);
    return !(lam_max < 1e6);
  }

  // ---- output ---------------------------------------------------------------------------------
  void write_solution(const Problem& qp, Solution& sol) noexcept {
    for_each_stage(
        [&](int k, const auto& st, auto& w, auto& s) {
          using St = detail::Bare<decltype(st)>;
          constexpr int nbu = St::nbu, nbx = St::nbx, ng = St::ng, nh = nbu + nbx + ng;
          s.u = w.u;
          s.x = w.x;
          if (k == 0) set_x0_sol(qp, s);
          s.pi = w.pi;
          const Vec<2 * nh> lam = w.lam.cwiseProduct(w.mask);
          s.lam_lbu = lam.template segment<nbu>(0);
          s.lam_lbx = lam.template segment<nbx>(nbu);
          s.lam_lg = lam.template segment<ng>(nbu + nbx);
          s.lam_ubu = lam.template segment<nbu>(nh);
          s.lam_ubx = lam.template segment<nbx>(nh + nbu);
          s.lam_ug = lam.template segment<ng>(nh + nbu + nbx);
          if (w.fixed.sum() == 0.0) return;
          // Multipliers of eliminated bounds: the stationarity residual of a fixed input goes to its box.
          Vec<St::nu> gu = st.r;
          detail::gemm_add(gu, st.R, s.u);
          detail::gemm_add(gu, st.S, s.x);
          detail::gemm_add(gu, st.D.transpose(), s.lam_ug - s.lam_lg);
          detail::gemm_add(gu, st.B.transpose(), s.pi);
          for (int i = 0; i < nbu; ++i) gu[st.idxbu[i]] += s.lam_ubu[i] - s.lam_lbu[i];
          for (int i = 0; i < nbu; ++i) {
            const int j = st.idxbu[i];
            if (w.fixed[j] == 0.0 || w.mask[i] != 0.0 || w.mask[nh + i] != 0.0) continue;
            if (gu[j] > 0.0) {
              s.lam_lbu[i] += gu[j];
            } else {
              s.lam_ubu[i] -= gu[j];
            }
            gu[j] = 0.0;
          }
        },
        qp.stages, work_, sol.stages);
  }

  template <class S>
  static void set_x0_sol(const Problem& qp, S& s) noexcept {
    if constexpr (S::nx == Problem::nx0 && S::nx > 0) s.x = qp.x0;
  }

  // Invalid data: a finite, zero solution (x_0 = given state) and the status.
  SolveInfo finish_invalid(const Problem& qp, Solution& sol, SolveInfo& info, const Stopwatch& clock) noexcept {
    for_each_stage(
        [&](int k, auto& s) {
          s = detail::Bare<decltype(s)>{};
          if (k == 0 && legqp::all_finite(qp.x0)) set_x0_sol(qp, s);
        },
        sol.stages);
    info.solve_time_s = clock.elapsed();
    return info;
  }

  IpmSettings settings_;
  const Problem* qp_ = nullptr;
  Work work_;
  int num_sides_ = 0;
  double reg_ = 0.0;
  bool data_known_ = false;    // the last solve validated and analysed its problem (ProblemChange may skip both)
  bool hessian_seen_ = false;  // the *_seen blocks hold the Hessian of the last probed problem
  int hessian_psd_ = -1;       // whether its stage blocks are positive semidefinite: -1 not checked yet, 0, 1
  double mu_ = 0.0, res_stat_ = 0.0, res_eq_ = 0.0, res_ineq_ = 0.0, res_comp_ = 0.0;
};

/// RiccatiIpm takes stage-wise (sparse or partially condensed) OCP QPs.
template <>
struct solver_traits<RiccatiIpm> {
  static constexpr bool accepts_ocp = true;
  static constexpr bool accepts_dense = false;
};

}  // namespace legqp
