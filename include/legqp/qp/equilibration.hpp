#pragma once
/// \file equilibration.hpp
/// \brief Ruiz equilibration of a dense QP, and the maps between its solutions and the original problem's.
///
/// The scaled problem is  min 1/2 x~' (c D H D) x~ + c (D g)' x~  s.t.  E_A A D x~ = E_A b,
/// E_C lg <= E_C C D x~ <= E_C ug,  D^{-1} lb <= x~ <= D^{-1} ub,  with x = D x~. D, E_A, E_C are positive diagonal
/// matrices that bring the columns of the KKT matrix [[H, A', C'], [A, 0, 0], [C, 0, 0]] to unit infinity norm
/// (Ruiz's iteration), c scales the cost (mean column norm of H and |g|, as OSQP does). Variable bounds stay simple
/// bounds, so they take no part in the row scaling. Multipliers map back as y = E_A y~ / c, lam_g = E_C lam~_g / c,
/// lam_b = D^{-1} lam~_b / c, which makes each KKT residual of the original problem a diagonal rescaling of the
/// scaled one: that is how a solver on the scaled problem tests convergence in the caller's units.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "legqp/core/numeric.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/qp/dense_qp.hpp"

namespace legqp {

/// Norms below this leave a Ruiz factor unchanged (an empty row or column), norms above it are clipped to it:
/// one step never scales by more than 1e2 (OSQP's MIN_SCALING and MAX_SCALING).
inline constexpr double kRuizMinNorm = 1e-4;
/// See kRuizMinNorm.
inline constexpr double kRuizMaxNorm = 1e4;

/// The norm a Ruiz step divides by: tiny norms (empty rows or columns) give 1, huge ones are clipped.
constexpr double ruiz_limit(double v) noexcept { return v < kRuizMinNorm ? 1.0 : (v > kRuizMaxNorm ? kRuizMaxNorm : v); }

/// \brief Ruiz equilibration of a `DenseQp<NV, NEQ, NIN>`: the factors, the scaled copy of the problem, and the
/// maps of a solution between the two spaces.
///
/// \par Allocation
/// in the constructor only (the scaled copy's blocks are heap blocks where the problem's are); none in
/// `compute`, `to_scaled` and `to_original`.
template <int NV, int NEQ, int NIN>
class DenseEquilibration {
 public:
  using Problem = DenseQp<NV, NEQ, NIN>;
  using Solution = DenseSolution<NV, NEQ, NIN>;

  explicit DenseEquilibration(int nv = (NV == Dynamic ? 0 : NV), int neq = (NEQ == Dynamic ? 0 : NEQ),
                              int nin = (NIN == Dynamic ? 0 : NIN))
      : scaled_(nv, neq, nin) {
    allocate(d_, nv);
    allocate(ea_, neq);
    allocate(ec_, nin);
    allocate(coln_, nv);
    allocate(rowa_, neq);
    allocate(rowc_, nin);
    reset();
  }

  /// Sets the factors to the identity (then `scaled()` is not refreshed: callers solve the original).
  void reset() noexcept {
    d_.setOnes();
    ea_.setOnes();
    ec_.setOnes();
    c_ = 1.0;
  }

  /// Computes the factors of `qp` by `rounds` Ruiz steps and writes the scaled problem. `qp` must be valid
  /// (finite data, ordered bounds): the solvers call this after `validate`. False (factors reset to the identity,
  /// solve the original) when a finite bound side would reach the infinity limit kInfBound once scaled.
  [[nodiscard]] bool compute(const Problem& qp, int rounds) noexcept {
    reset();
    const int n = qp.nv(), me = qp.neq(), mi = qp.nin();
    for (int k = 0; k < rounds; ++k) {
      rowa_.setZero();
      rowc_.setZero();
      // Column j of the scaled KKT matrix: c d_j |H_.j| D, d_j |A_.j| E_A and d_j |C_.j| E_C; the rows collect
      // their maxima on the way.
      for (int j = 0; j < n; ++j) {
        double cn = c_ * d_[j] * column_max(qp.H.col(j), d_);
        if constexpr (NEQ != 0) {
          if (me > 0) {
            cn = std::max(cn, d_[j] * column_max(qp.A.col(j), ea_));
            rowa_ = rowa_.cwiseMax(d_[j] * qp.A.col(j).cwiseAbs());
          }
        }
        if constexpr (NIN != 0) {
          if (mi > 0) {
            cn = std::max(cn, d_[j] * column_max(qp.C.col(j), ec_));
            rowc_ = rowc_.cwiseMax(d_[j] * qp.C.col(j).cwiseAbs());
          }
        }
        coln_[j] = cn;
      }
      for (int j = 0; j < n; ++j) d_[j] /= std::sqrt(ruiz_limit(coln_[j]));
      for (int r = 0; r < me; ++r) ea_[r] /= std::sqrt(ruiz_limit(ea_[r] * rowa_[r]));
      for (int r = 0; r < mi; ++r) ec_[r] /= std::sqrt(ruiz_limit(ec_[r] * rowc_[r]));
      // Cost scaling: the mean column norm of the scaled Hessian and the scaled gradient's norm towards one.
      double sum = 0.0, gn = 0.0;
      for (int j = 0; j < n; ++j) {
        sum += c_ * d_[j] * column_max(qp.H.col(j), d_);
        gn = std::max(gn, c_ * d_[j] * std::abs(qp.g[j]));
      }
      const double mean = n > 0 ? sum / n : 1.0;
      c_ /= ruiz_limit(std::max(mean, ruiz_limit(gn)));
    }
    if (apply(qp)) return true;
    reset();
    return false;
  }

  /// The solvers' rule: equilibrate `qp` (`rounds` Ruiz steps) only when `rounds` > 0 and its spread exceeds
  /// `spread_limit` (<= 0: always). True when the solve is to run on `scaled()`.
  [[nodiscard]] bool equilibrate_if_needed(const Problem& qp, int rounds, double spread_limit) noexcept {
    return rounds > 0 && (spread_limit <= 0.0 || spread(qp) > spread_limit) && compute(qp, rounds);
  }

  /// The scaled copy of a problem whose H, A and C are those of the last successful `compute` (a caller that
  /// declared its matrices unchanged): only g, b and the bounds are read, with the factors kept. False (factors
  /// reset) as in `compute`.
  [[nodiscard]] bool rescale_vectors(const Problem& qp) noexcept {
    if (apply_vectors(qp)) return true;
    reset();
    return false;
  }

  /// How badly `qp` is scaled: the largest ratio between the infinity norms of two nonzero columns of the KKT
  /// matrix [[H, A', C'], [A, 0, 0], [C, 0, 0]]'s primal part, or of two nonzero rows of [A; C] (1: every norm
  /// equal). One pass over the data, so that a solver can equilibrate only the problems that need it.
  [[nodiscard]] double spread(const Problem& qp) noexcept {
    const int n = qp.nv(), me = qp.neq(), mi = qp.nin();
    rowa_.setZero();
    rowc_.setZero();
    double cmin = kInf, cmax = 0.0;
    for (int j = 0; j < n; ++j) {
      double cn = qp.H.col(j).cwiseAbs().maxCoeff();
      if constexpr (NEQ != 0) {
        if (me > 0) {
          rowa_ = rowa_.cwiseMax(qp.A.col(j).cwiseAbs());
          cn = std::max(cn, qp.A.col(j).cwiseAbs().maxCoeff());
        }
      }
      if constexpr (NIN != 0) {
        if (mi > 0) {
          rowc_ = rowc_.cwiseMax(qp.C.col(j).cwiseAbs());
          cn = std::max(cn, qp.C.col(j).cwiseAbs().maxCoeff());
        }
      }
      if (cn > 0.0) {
        cmin = std::min(cmin, cn);
        cmax = std::max(cmax, cn);
      }
    }
    double rmin = kInf, rmax = 0.0;
    for (int r = 0; r < me; ++r)
      if (rowa_[r] > 0.0) {
        rmin = std::min(rmin, rowa_[r]);
        rmax = std::max(rmax, rowa_[r]);
      }
    for (int r = 0; r < mi; ++r)
      if (rowc_[r] > 0.0) {
        rmin = std::min(rmin, rowc_[r]);
        rmax = std::max(rmax, rowc_[r]);
      }
    const double cs = cmax > 0.0 ? cmax / cmin : 1.0, rs = rmax > 0.0 ? rmax / rmin : 1.0;
    return std::max(cs, rs);
  }

  /// The scaled problem of the last `compute`.
  [[nodiscard]] const Problem& scaled() const noexcept { return scaled_; }

  /// Column factors D, equality and inequality row factors E_A, E_C, and the cost factor c.
  [[nodiscard]] const BigVec<NV>& d() const noexcept { return d_; }
  [[nodiscard]] const BigVec<NEQ>& ea() const noexcept { return ea_; }
  [[nodiscard]] const BigVec<NIN>& ec() const noexcept { return ec_; }
  [[nodiscard]] double c() const noexcept { return c_; }

  /// A point of the original problem in the scaled space (a warm start).
  void to_scaled(const Solution& sol, Solution& out) const noexcept {
    out.x = sol.x.cwiseQuotient(d_);
    out.y = c_ * sol.y.cwiseQuotient(ea_);
    out.lam_lg = c_ * sol.lam_lg.cwiseQuotient(ec_);
    out.lam_ug = c_ * sol.lam_ug.cwiseQuotient(ec_);
    out.lam_lb = c_ * sol.lam_lb.cwiseProduct(d_);
    out.lam_ub = c_ * sol.lam_ub.cwiseProduct(d_);
  }

  /// A point of the scaled problem in the original space (the solution returned to the caller).
  void to_original(const Solution& s, Solution& out) const noexcept {
    out.x = s.x.cwiseProduct(d_);
    out.y = s.y.cwiseProduct(ea_) / c_;
    out.lam_lg = s.lam_lg.cwiseProduct(ec_) / c_;
    out.lam_ug = s.lam_ug.cwiseProduct(ec_) / c_;
    out.lam_lb = s.lam_lb.cwiseQuotient(d_) / c_;
    out.lam_ub = s.lam_ub.cwiseQuotient(d_) / c_;
  }

 private:
  // An absent side stays absent; a finite one that would turn absent when scaled clears `ok`.
  // max_i |m_i| w_i of a column m and positive weights w.
  template <class M, class W>
  static double column_max(const M& m, const W& w) noexcept {
    return m.size() > 0 ? m.cwiseAbs().cwiseProduct(w).maxCoeff() : 0.0;
  }

  static double scale_side(double v, double f, bool& ok) noexcept {
    if (std::abs(v) >= kInfBound) return v;
    const double s = f * v;
    ok = ok && std::abs(s) < kInfBound;
    return s;
  }

  bool apply(const Problem& qp) noexcept {
    const int n = qp.nv(), me = qp.neq(), mi = qp.nin();
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) scaled_.H(i, j) = c_ * d_[i] * qp.H(i, j) * d_[j];
      if constexpr (NEQ != 0)
        for (int r = 0; r < me; ++r) scaled_.A(r, j) = ea_[r] * qp.A(r, j) * d_[j];
      if constexpr (NIN != 0)
        for (int r = 0; r < mi; ++r) scaled_.C(r, j) = ec_[r] * qp.C(r, j) * d_[j];
    }
    return apply_vectors(qp);
  }

  bool apply_vectors(const Problem& qp) noexcept {
    bool ok = true;
    const int n = qp.nv(), me = qp.neq(), mi = qp.nin();
    for (int j = 0; j < n; ++j) {
      scaled_.g[j] = c_ * d_[j] * qp.g[j];
      scaled_.lb[j] = scale_side(qp.lb[j], 1.0 / d_[j], ok);
      scaled_.ub[j] = scale_side(qp.ub[j], 1.0 / d_[j], ok);
    }
    for (int r = 0; r < me; ++r) scaled_.b[r] = ea_[r] * qp.b[r];
    for (int r = 0; r < mi; ++r) {
      scaled_.lg[r] = scale_side(qp.lg[r], ec_[r], ok);
      scaled_.ug[r] = scale_side(qp.ug[r], ec_[r], ok);
    }
    return ok && all_finite(scaled_.g) && all_finite(scaled_.b);
  }

  Problem scaled_;
  BigVec<NV> d_, coln_;
  BigVec<NEQ> ea_, rowa_;
  BigVec<NIN> ec_, rowc_;
  double c_ = 1.0;
};

}  // namespace legqp
