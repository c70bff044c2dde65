#pragma once
/// \file dual_active_set.hpp
/// \brief DualActiveSet: a DAQP-class dual active-set solver for DenseQp.
///
/// Method (solver-notes.md §2): with H = R'R the QP becomes the least-distance problem
/// min 1/2 ||u||^2 s.t. l <= M u - M v <= u, with u = R x + v, v = R^{-T} g, M = A R^{-1}. Its dual is solved by
/// a primal-infeasible, dual-feasible active-set iteration on a working set W whose Gram matrix M_W M_W' is kept
/// as a recursively updated L D L' factorisation (append a row: one forward substitution; remove a row: a
/// rank-one update of the trailing block). Lower and upper sides of a row are one row with a sign; equalities
/// and equal-sided rows are always-active rows with a free-sign multiplier; fixed variables (lb == ub) are
/// substituted out before the factorisation. Rows of M are formed only when they enter W (no O(m n^2) setup).
/// A semidefinite H is handled by a proximal-point outer loop on H + eps I (DAQP's daqp_prox).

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

/// \brief Settings of DualActiveSet; defaults follow DAQP (v0.6 unless said), DAQP's value beside each field.
struct DualActiveSetSettings {
  double primal_tol = 1e-6;     ///< DAQP 1e-6. Largest accepted row violation, here in the original rows' units
  double dual_tol = 1e-12;      ///< DAQP 1e-12. Multiplier sign tolerance in the normalised least-distance dual
  double zero_tol = 1e-14;      ///< DAQP 1e-14 (HEAD 1e-11). Rows of M with norm below this are zero rows
  double pivot_tol = 1e-4;      ///< DAQP 1e-4 (HEAD 1e-6). A final L D L' pivot below it triggers one refactorisation
  double sing_tol = 3.7e-11;    ///< DAQP HEAD sing_tol 3.7e-11. A new pivot below it means W is linearly dependent
  double progress_tol = 1e-14;  ///< DAQP 1e-14. Least-distance objective increase counted as progress
  int cycle_tol = 10;           ///< DAQP 10. Stalled additions in a row before W is refactorised
  int iter_limit = 1000;        ///< DAQP v0.6 1000 (HEAD 10000). Working-set changes, all proximal rounds together
  double eta_prox = 1e-6;       ///< DAQP 1e-6. Proximal loop stops when ||x_k+1 - x_k||_inf <= eta_prox max(1, ||x||_inf)
  double eps_prox = 0.0;        ///< DAQP v0.6 0. > 0: proximal term eps_prox I always; 0: see eps_prox_auto
  /// Used when eps_prox == 0 and H is found singular (DAQP >= 0.9's automatic regularisation):
  /// eps = eps_prox_auto * max(1, max H_ii). <= 0: no automatic term, a singular H then gives kNotConvex.
  double eps_prox_auto = 1e-6;
  double chol_sing_rel = 1e-12;  ///< Cholesky pivot below this * max(1, max H_ii) marks H singular (legqp's choice)
  /// H, A and C (and which variables are fixed) are those of the previous solve: the Cholesky factor and the
  /// working-set factorisation are kept, only g, b and bounds are read and validated (DAQP's update mask v|d).
  /// A change in which variables are fixed is detected and refactorises.
  bool reuse_matrices = false;
  double time_budget_s = 0.0;  ///< wall-time budget, 0 = none (DAQP HEAD time_limit, 0 = none)
  /// legqp's status contract: kSolved only when all four KKT residuals of the problem are within this
  /// (DAQP has no such test; a point outside it is kSolvedInaccurate).
  double kkt_tol = 1e-6;
  /// Ruiz equilibration rounds (0: the data as given), applied only when the KKT matrix's nonzero column or row
  /// norms span more than `scaling_spread` (0: always); the solution and the contract stay the original's
  /// (docs/status.md, "Scaling").
  int scaling_rounds = 10;
  double scaling_spread = 1e3;  ///< see scaling_rounds
};

/// \brief DAQP-class dual active-set solver for `DenseQp<NV, NEQ, NIN>`.
///
/// Warm start: `WarmStart::kPrimalDual` starts from the working set and multipliers this object kept from its
/// previous solve (the "hot start" of DAQP; with `reuse_matrices` its factorisation too). When the object has
/// not solved yet, the working set is read from the multipliers in the solution argument (rows with a positive
/// lam_lg / lam_ug / lam_lb / lam_ub, equalities always). `kPrimal` and `kNone` start cold: a dual method has no
/// use for a primal point alone (except as the first proximal centre when H is singular).
///
/// Statuses: kPrimalInfeasible when the dual is unbounded (no row blocks a singular direction, or a violated
/// row has no free variable in it); kDualInfeasible when H is singular and the proximal iterates move along a
/// verified recession direction; kNotConvex when H is indefinite, or singular with regularisation disabled.
template <class Qp>
class DualActiveSet;

template <int NV, int NEQ, int NIN>
class DualActiveSet<DenseQp<NV, NEQ, NIN>>
    : private detail::DasDriver<DualActiveSet<DenseQp<NV, NEQ, NIN>>, NV, NEQ, NIN> {
  using Base = detail::DasDriver<DualActiveSet<DenseQp<NV, NEQ, NIN>>, NV, NEQ, NIN>;
  friend Base;
  using Base::eps_, Base::factored_, Base::iters_, Base::keep_con_, Base::keep_mu_, Base::keep_side_, Base::nkeep_,
      Base::red_, Base::x_, Base::geff_, Base::push_keep;

 public:
  using Problem = DenseQp<NV, NEQ, NIN>;
  using Solution = DenseSolution<NV, NEQ, NIN>;
  using Settings = DualActiveSetSettings;
  static constexpr int kCap = NV == Dynamic ? Dynamic : NV + 1;  // working set: at most nf rows + 1 dependent one
  using Reduced = detail::DasReducedQp<NV, NEQ, NIN>;
  static constexpr int kRows = Reduced::kMaxRows;

  explicit DualActiveSet(int nv = NV, int neq = NEQ, int nin = NIN, const Settings& settings = {})
      : Base(nv, neq, nin, nv + 1), settings_(settings) {
    const int cap = nv + 1;
    allocate(R_, nv, nv);
    allocate(v_, nv);
    allocate(u_, nv);
    allocate(tmp_, nv);
    allocate(MwT_, nv, cap);
    allocate(L_, cap, cap);
    allocate(D_, cap);
    allocate(lam_, cap);
    allocate(lam_star_, cap);
    allocate(dW_, cap);
    allocate(wnorm_, cap);
    allocate(p_, cap);
    detail::das_allocate_idx(ws_con_, cap);
    detail::das_allocate_idx(ws_side_, cap);
    detail::das_allocate_idx(active_, neq + nin + nv);
  }

  Settings& settings() noexcept { return settings_; }
  const Settings& settings() const noexcept { return settings_; }
  /// Size of the working set after the last solve (rows of the free-variable problem).
  [[nodiscard]] int working_set_size() const noexcept { return q_; }

  /// Solves qp. No heap allocation; see the class comment for warm-start semantics.
  SolveInfo solve(const Problem& qp, Solution& sol, WarmStart ws = WarmStart::kNone) noexcept {
    return this->run(qp, sol, ws, settings_);
  }
  /// The status contract's tolerances: `kkt_tol` for all four residuals.
  [[nodiscard]] KktTolerance kkt_tolerance() const noexcept { return KktTolerance::uniform(settings_.kkt_tol); }

 private:
  // ---- factorisation -------------------------------------------------------------------------------------
  Status factor(SolveInfo& info) noexcept {
    const int n = red_.nf();
    double shift = std::max(0.0, settings_.eps_prox);
    detail::CholResult c = detail::cholesky_upper_floored(red_.H, shift, n, settings_.chol_sing_rel, R_);
    ++info.factorizations;
    if (c == detail::CholResult::kSingular && shift == 0.0 && settings_.eps_prox_auto > 0.0) {
      double dmax = 1.0;
      for (int j = 0; j < n; ++j) dmax = std::max(dmax, std::abs(red_.H(j, j)));
      shift = settings_.eps_prox_auto * dmax;
      c = detail::cholesky_upper_floored(red_.H, shift, n, settings_.chol_sing_rel, R_);
      ++info.factorizations;
    }
    if (c != detail::CholResult::kOk) return Status::kNotConvex;
    eps_ = shift;
    return Status::kSolved;
  }

  // ---- working set -----------------------------------------------------------------------------------------
  [[nodiscard]] double sigma(int s) const noexcept {
    const int sd = ws_side_[s];
    return sd == int(detail::DasSide::kUpper) ? 1.0 : (sd == int(detail::DasSide::kLower) ? -1.0 : 0.0);
  }
  [[nodiscard]] double slot_bound(int con, int side) const noexcept {
    return side == int(detail::DasSide::kLower) ? red_.lower(con) : red_.upper(con);
  }

  // kIllScaled: the row is not zero in the free variables, only its image under R^{-T} vanishes (an H entry of
  // 1e300, say): a numerical failure, not a certificate of infeasibility.
  enum class AddResult { kOk, kSingular, kZeroRow, kIllScaled };

  // Appends constraint con with the given side and starting multiplier; updates L D L'.
  AddResult add_slot(int con, detail::DasSide side, double lam0) noexcept {
    const int n = red_.nf(), q = q_;
    red_.row(con, tmp_);
    const double raw = tmp_.head(n).norm();
    R_.topLeftCorner(n, n).transpose().template triangularView<Eigen::Lower>().solveInPlace(tmp_.head(n));
    const double nrm = tmp_.head(n).norm();
    if (!(nrm > settings_.zero_tol)) return raw > settings_.zero_tol ? AddResult::kIllScaled : AddResult::kZeroRow;
    MwT_.col(q).head(n) = tmp_.head(n) / nrm;
    const double dnew = ldl_row(q);
    D_[q] = dnew;
    ws_con_[q] = con;
    ws_side_[q] = int(side);
    wnorm_[q] = nrm;
    lam_[q] = lam0;
    active_[con] = q + 1;
    ++q_;
    return dnew < settings_.sing_tol ? AddResult::kSingular : AddResult::kOk;
  }

  // Row q of L from the rows 0..q-1 already factored (L D l = M_W m_q); returns the new pivot 1 - l'Dl.
  double ldl_row(int q) noexcept {
    const int n = red_.nf();
    double dnew = 1.0;
    if (q > 0) {
      p_.head(q).noalias() = MwT_.topLeftCorner(n, q).transpose() * MwT_.col(q).head(n);
      L_.topLeftCorner(q, q).template triangularView<Eigen::UnitLower>().solveInPlace(p_.head(q));
      for (int i = 0; i < q; ++i) {
        const double li = p_[i] / D_[i];
        L_(q, i) = li;
        dnew -= li * p_[i];
      }
    }
    L_(q, q) = 1.0;
    return dnew;
  }

  void pop_slot() noexcept {
    --q_;
    active_[ws_con_[q_]] = 0;
  }

  // Removes slot s: rank-one update of the trailing block of L D L', then shifts everything after s.
  void remove_slot(int s) noexcept {
    const int q = q_;
    const int n = red_.nf();
    double alpha = D_[s];
    // w = L(s+1:q, s), updated in place in column s.
    for (int k = s + 1; k < q; ++k) {
      const double pk = L_(k, s);
      const double dk = D_[k];
      const double dn = dk + alpha * pk * pk;
      const double beta = pk * alpha / dn;
      alpha = dk * alpha / dn;
      D_[k] = dn;
      for (int r = k + 1; r < q; ++r) {
        L_(r, s) -= pk * L_(r, k);
        L_(r, k) += beta * L_(r, s);
      }
    }
    active_[ws_con_[s]] = 0;
    // Shift rows and columns after s.
    for (int c = 0; c < s; ++c)
      for (int r = s; r < q - 1; ++r) L_(r, c) = L_(r + 1, c);
    for (int c = s; c < q - 1; ++c) {
      for (int r = c + 1; r < q - 1; ++r) L_(r, c) = L_(r + 1, c + 1);
      L_(c, c) = 1.0;
      D_[c] = D_[c + 1];
      ws_con_[c] = ws_con_[c + 1];
      ws_side_[c] = ws_side_[c + 1];
      wnorm_[c] = wnorm_[c + 1];
      lam_[c] = lam_[c + 1];
      lam_star_[c] = lam_star_[c + 1];
      dW_[c] = dW_[c + 1];
      MwT_.col(c).head(n) = MwT_.col(c + 1).head(n);
      active_[ws_con_[c]] = c + 1;
    }
    --q_;
  }

  // Rebuilds L D L' from the stored rows of W (after many updates, or when a pivot got small).
  void refactor_ldl() noexcept {
    for (int q = 0; q < q_; ++q) D_[q] = std::max(ldl_row(q), settings_.sing_tol);
  }

  // Cold / warm working set built row by row: always-active rows first, then the kept rows.
  void build_working_set(bool use_keep) noexcept {
    q_ = 0;
    active_.setZero();
    const int nr = red_.nrows();
    for (int i = 0; i < red_.neq() + red_.nin(); ++i) {
      if (!red_.immutable(i)) continue;
      if (q_ >= red_.nf()) break;
      double lam0 = 0.0;
      if (use_keep) {
        for (int k = 0; k < nkeep_; ++k)
          if (keep_con_[k] == i) lam0 = keep_mu_[k];
      }
      const AddResult r = add_slot(i, detail::DasSide::kEqual, 0.0);
      if (r == AddResult::kSingular) pop_slot();  // redundant: the scan adds it back if it is ever violated
      else if (r == AddResult::kOk) lam_[q_ - 1] = lam0 * wnorm_[q_ - 1];
    }
    if (use_keep) {
      for (int k = 0; k < nkeep_ && q_ < red_.nf(); ++k) {
        const int i = red_.from_original(keep_con_[k]);
        if (i < 0 || i >= nr || active_[i] || red_.immutable(i)) continue;
        const auto side = static_cast<detail::DasSide>(keep_side_[k]);
        if (side != detail::DasSide::kLower && side != detail::DasSide::kUpper) continue;
        if (!std::isfinite(slot_bound(i, int(side)))) continue;
        const AddResult r = add_slot(i, side, 0.0);
        if (r == AddResult::kSingular) pop_slot();
        else if (r == AddResult::kOk) lam_[q_ - 1] = (side == detail::DasSide::kUpper ? 1.0 : -1.0) * keep_mu_[k] * wnorm_[q_ - 1];
      }
    }
  }

  // Driver hook: the working set to start from (hot: W and its L D L' as the previous solve left them).
  void start(WarmStart ws, const Solution&, bool hot) noexcept {
    if (hot) {
      drop_unusable_slots();
    } else {
      build_working_set(ws == WarmStart::kPrimalDual);
    }
  }

  // Driver hook: the least-distance problem for the gradient geff_.
  Status inner(const Stopwatch& sw) noexcept {
    const int n = red_.nf();
    v_.head(n) = geff_.head(n);
    R_.topLeftCorner(n, n).transpose().template triangularView<Eigen::Lower>().solveInPlace(v_.head(n));
    return ldp(sw);
  }

  // Hot start: rows whose active side has become infinite, or whose kind changed, leave W.
  void drop_unusable_slots() noexcept {
    for (int s = q_ - 1; s >= 0; --s) {
      const int con = ws_con_[s];
      const int side = ws_side_[s];
      const bool imm = red_.immutable(con);
      const bool ok = imm ? side == int(detail::DasSide::kEqual)
                          : (side != int(detail::DasSide::kEqual) && std::isfinite(slot_bound(con, side)));
      if (!ok) remove_slot(s);
    }
  }

  // Remembers W in the original numbering, for a warm start after the matrices changed.
  void save_keep() noexcept {
    nkeep_ = 0;
    for (int s = 0; s < q_; ++s) {
      const double mu = lam_[s] / wnorm_[s];
      push_keep(red_.to_original(ws_con_[s]), static_cast<detail::DasSide>(ws_side_[s]),
                ws_side_[s] == int(detail::DasSide::kLower) ? -mu : mu);
    }
  }

  // ---- least-distance dual iteration ---------------------------------------------------------------------------
  // Solves the LDP for the current v from the current W and lam (dual feasible in sign). On kSolved, x_ holds the
  // minimiser in the free variables and lam_ the normalised multipliers of W.
  Status ldp(const Stopwatch& sw) noexcept {
    const int n = red_.nf();
    // Right-hand sides of W for the current v.
    for (int s = 0; s < q_; ++s)
      dW_[s] = slot_bound(ws_con_[s], ws_side_[s]) / wnorm_[s] + MwT_.col(s).head(n).dot(v_.head(n));
    bool singular = q_ > 0 && D_[q_ - 1] < settings_.sing_tol;
    double pending_dir = 1.0;
    if (singular) pending_dir = sigma(q_ - 1) != 0.0 ? sigma(q_ - 1) : 1.0;
    double fval_prev = -kInf;
    int stalls = 0;
    bool refined = false;
    for (;;) {
      if (iters_ >= settings_.iter_limit) return Status::kMaxIterations;
      if (settings_.time_budget_s > 0.0 && sw.exceeded(settings_.time_budget_s)) return Status::kTimeLimit;
      ++iters_;
      const int q = q_;
      if (singular) {
        // Null direction of M_W M_W': L' p = e_last, oriented so that the new row's multiplier grows.
        p_.head(q).setZero();
        p_[q - 1] = 1.0;
        L_.topLeftCorner(q, q).transpose().template triangularView<Eigen::UnitUpper>().solveInPlace(p_.head(q));
        p_.head(q) *= pending_dir;
        int block = -1;
        double alpha = kInf;
        for (int s = 0; s < q - 1; ++s) {
          const double sg = sigma(s);
          if (sg == 0.0 || sg * p_[s] >= 0.0) continue;
          const double a = -lam_[s] / p_[s];
          if (a < alpha) {
            alpha = a;
            block = s;
          }
        }
        if (block < 0) return Status::kPrimalInfeasible;  // the dual is unbounded along p
        lam_.head(q) += alpha * p_.head(q);
        remove_slot(block);
        singular = D_[q_ - 1] < settings_.sing_tol;
        continue;
      }
      // Stationary point of the dual on W: L D L' lam* = -d_W.
      lam_star_.head(q) = -dW_.head(q);
      if (q > 0) {
        L_.topLeftCorner(q, q).template triangularView<Eigen::UnitLower>().solveInPlace(lam_star_.head(q));
        lam_star_.head(q).array() /= D_.head(q).array();
        L_.topLeftCorner(q, q).transpose().template triangularView<Eigen::UnitUpper>().solveInPlace(lam_star_.head(q));
      }
      int block = -1;
      double alpha = 1.0;
      for (int s = 0; s < q; ++s) {
        const double sg = sigma(s);
        if (sg == 0.0 || sg * lam_star_[s] >= -settings_.dual_tol) continue;
        const double den = lam_[s] - lam_star_[s];
        const double a = den != 0.0 ? lam_[s] / den : 0.0;
        if (a < alpha) {
          alpha = a;
          block = s;
        }
      }
      if (block >= 0) {
        lam_.head(q) += alpha * (lam_star_.head(q) - lam_.head(q));
        remove_slot(block);
        continue;
      }
      lam_.head(q) = lam_star_.head(q);
      // Primal point: u = -M_W' lam, x = R^{-1} (u - v).
      if (q > 0) {
        u_.head(n).noalias() = -MwT_.topLeftCorner(n, q) * lam_.head(q);
      } else {
        u_.head(n).setZero();
      }
      x_.head(n) = u_.head(n) - v_.head(n);
      R_.topLeftCorner(n, n).template triangularView<Eigen::Upper>().solveInPlace(x_.head(n));
      detail::DasSide side = detail::DasSide::kUpper;
      double viol = 0.0;
      const int k = red_.most_violated(x_, active_, settings_.primal_tol, side, viol);
      if (k < 0) {
        if (!refined && q > 0 && D_.head(q).minCoeff() < settings_.pivot_tol) {
          // Small pivot at the optimum: refactorise once and recompute, in case rounding misled the iteration.
          refined = true;
          refactor_ldl();
          --iters_;
          continue;
        }
        return Status::kSolved;
      }
      // Progress guard (DAQP's cycling test): refactorise W when the objective stalls too long.
      const double fval = 0.5 * u_.head(n).squaredNorm();
      if (fval <= fval_prev + settings_.progress_tol) {
        if (++stalls > settings_.cycle_tol) {
          refactor_ldl();
          stalls = 0;
        }
      } else {
        stalls = 0;
      }
      fval_prev = fval;
      const bool imm = red_.immutable(k);
      const AddResult r = add_slot(k, imm ? detail::DasSide::kEqual : side, 0.0);
      if (r == AddResult::kZeroRow) return Status::kPrimalInfeasible;  // violated row with no free variable in it
      if (r == AddResult::kIllScaled) return Status::kNumericalFailure;
      dW_[q_ - 1] = slot_bound(k, imm ? int(detail::DasSide::kLower) : int(side)) / wnorm_[q_ - 1] +
                    MwT_.col(q_ - 1).head(n).dot(v_.head(n));
      if (r == AddResult::kSingular) {
        singular = true;
        pending_dir = side == detail::DasSide::kUpper ? 1.0 : -1.0;
      }
    }
  }

  // ---- output --------------------------------------------------------------------------------------------------
  // Driver hook: multipliers of W into sol.
  void scatter(Solution& sol) const noexcept {
    for (int s = 0; s < q_; ++s) red_.scatter_multiplier(ws_con_[s], lam_[s] / wnorm_[s], sol);
  }

  Settings settings_;
  BigMat<NV, NV> R_;  // upper Cholesky factor of H + eps I over the free variables
  BigVec<NV> v_, u_, tmp_;
  BigMat<NV, kCap> MwT_;  // normalised rows of M in W, as columns
  BigMat<kCap, kCap> L_;  // unit lower factor of M_W M_W'
  BigVec<kCap> D_, lam_, lam_star_, dW_, wnorm_, p_;
  BigIntVec<kCap> ws_con_, ws_side_;
  BigIntVec<kRows> active_;  // slot + 1 of each constraint in W, 0 when not
  int q_ = 0;
};

/// DualActiveSet takes dense QPs only.
template <>
struct solver_traits<DualActiveSet> {
  static constexpr bool accepts_ocp = false;
  static constexpr bool accepts_dense = true;
};

}  // namespace legqp
