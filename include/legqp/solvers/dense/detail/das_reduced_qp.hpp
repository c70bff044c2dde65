#pragma once
/// \file das_reduced_qp.hpp
/// \brief Front end shared by the dual active-set solvers (DualActiveSet, GoldfarbIdnani): the DenseQp with its
/// fixed variables (lb == ub) substituted out, one indexing of every constraint row, the most-violated-row scan
/// and the expansion of a reduced solution.
///
/// Eliminating fixed variables up front (as DAQP's quadprog front end does) shrinks the factorisation to the free
/// variables: the fully condensed MPC fixes half its inputs. All storage is sized once in the constructor.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <type_traits>

#include "legqp/core/numeric.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/kernels/cholesky.hpp"
#include "legqp/qp/dense_qp.hpp"

namespace legqp::detail {

/// a + b, Dynamic if either is.
constexpr int das_add(int a, int b) noexcept { return (a == Dynamic || b == Dynamic) ? Dynamic : a + b; }

template <class V>
void das_allocate_idx(V& v, Eigen::Index n) {
  if constexpr (V::RowsAtCompileTime == Dynamic) v.resize(n);
  v.setZero();
}

/// Side of a constraint held in a working set.
enum class DasSide : signed char { kNone = 0, kLower = -1, kUpper = 1, kEqual = 2 };

/// \brief The DenseQp with fixed variables substituted out, and the constraint indexing both solvers use:
/// index i in [0, neq) is an equality row, [neq, neq + nin) an inequality row, [neq + nin, neq + nin + nf) the
/// bound of free variable i - neq - nin.
template <int NV, int NEQ, int NIN>
class DasReducedQp {
 public:
  using Qp = DenseQp<NV, NEQ, NIN>;
  static constexpr int kMaxRows = das_add(das_add(NEQ, NIN), NV);

  // The reduced data is a DenseQp of the full sizes whose leading nf variables are used.
  DasReducedQp(int nv, int neq, int nin) : qr_(nv, neq, nin), nv_(nv), neq_(neq), nin_(nin) {
    allocate(xfull, nv);
    allocate(inv_norm_eq_, neq);
    allocate(inv_norm_in_, nin);
    allocate(scratch_, nv);
    das_allocate_idx(free_, nv);
    das_allocate_idx(fixed_mask_, nv);
    das_allocate_idx(reduced_of_, nv);
  }

  /// Copies the problem into reduced form. With `matrices_unchanged` (and the same fixed set as the previous
  /// call) only vectors are recomputed. Returns true when the matrices (H, A, C restricted to free variables)
  /// were rebuilt.
  bool build(const Qp& qp, bool matrices_unchanged) noexcept {
    bool same_fixed = built_;
    int nf = 0;
    for (int j = 0; j < nv_; ++j) {
      const int fixed = (qp.lb[j] == qp.ub[j]) ? 1 : 0;
      if (fixed != fixed_mask_[j]) same_fixed = false;
      fixed_mask_[j] = fixed;
      reduced_of_[j] = fixed ? -1 : nf;
      if (!fixed) free_[nf++] = j;
      xfull[j] = fixed ? qp.lb[j] : 0.0;
    }
    nf_ = nf;
    const bool rebuild = !(matrices_unchanged && same_fixed);
    if (rebuild) {
      for (int c = 0; c < nf; ++c) {
        const int jc = free_[c];
        for (int r = 0; r < nf; ++r) H(r, c) = qp.H(free_[r], jc);
        for (int r = 0; r < neq_; ++r) A(r, c) = qp.A(r, jc);
        for (int r = 0; r < nin_; ++r) C(r, c) = qp.C(r, jc);
      }
      if constexpr (NEQ != 0) {
        for (int r = 0; r < neq_; ++r) {
          const double nrm = qp.A.row(r).norm();
          inv_norm_eq_[r] = nrm > 0.0 ? 1.0 / nrm : 1.0;
        }
      }
      if constexpr (NIN != 0) {
        for (int r = 0; r < nin_; ++r) {
          const double nrm = qp.C.row(r).norm();
          inv_norm_in_[r] = nrm > 0.0 ? 1.0 / nrm : 1.0;
        }
      }
      built_ = true;
    }
    // Vectors: the fixed values move to the right-hand sides.
    for (int r = 0; r < nf; ++r) g[r] = qp.g[free_[r]];
    for (int r = 0; r < neq_; ++r) b[r] = qp.b[r];
    for (int r = 0; r < nin_; ++r) {
      lg[r] = finite_lower(qp.lg[r]) ? qp.lg[r] : -kInf;
      ug[r] = finite_upper(qp.ug[r]) ? qp.ug[r] : kInf;
    }
    f_fixed_ = 0.0;
    if (nf < nv_) {
      for (int j = 0; j < nv_; ++j) {
        if (!fixed_mask_[j]) continue;
        const double xj = xfull[j];
        if (xj == 0.0) continue;
        f_fixed_ += (qp.g[j] + 0.5 * qp.H.col(j).dot(xfull)) * xj;
        for (int r = 0; r < nf; ++r) g[r] += qp.H(free_[r], j) * xj;
        for (int r = 0; r < neq_; ++r) b[r] -= qp.A(r, j) * xj;
        for (int r = 0; r < nin_; ++r) {
          const double d = qp.C(r, j) * xj;
          lg[r] -= d;  // infinite sides stay infinite
          ug[r] -= d;
        }
      }
    }
    for (int r = 0; r < nf; ++r) {
      const int j = free_[r];
      lb[r] = finite_lower(qp.lb[j]) ? qp.lb[j] : -kInf;
      ub[r] = finite_upper(qp.ub[j]) ? qp.ub[j] : kInf;
    }
    return rebuild;
  }

  /// \brief validate(qp), or with `vectors_only` (matrices promised unchanged and validated before) only g, b and
  /// the bounds: the O(n^2 + m n) matrix scan would dominate a hot-started solve.
  [[nodiscard]] static DataCheck check(const Qp& qp, bool vectors_only) noexcept {
    return validate(qp, vectors_only ? ProblemChange::vectors_only() : ProblemChange::everything());
  }

  [[nodiscard]] int nv() const noexcept { return nv_; }
  [[nodiscard]] int nf() const noexcept { return nf_; }
  [[nodiscard]] int neq() const noexcept { return neq_; }
  [[nodiscard]] int nin() const noexcept { return nin_; }
  /// Number of constraint indices (equalities, inequalities, free-variable bounds).
  [[nodiscard]] int nrows() const noexcept { return neq_ + nin_ + nf_; }
  [[nodiscard]] bool is_bound(int i) const noexcept { return i >= neq_ + nin_; }
  [[nodiscard]] int bound_var(int i) const noexcept { return i - neq_ - nin_; }

  [[nodiscard]] double lower(int i) const noexcept {
    if (i < neq_) return b[i];
    if (i < neq_ + nin_) return lg[i - neq_];
    return lb[i - neq_ - nin_];
  }
  [[nodiscard]] double upper(int i) const noexcept {
    if (i < neq_) return b[i];
    if (i < neq_ + nin_) return ug[i - neq_];
    return ub[i - neq_ - nin_];
  }
  /// Rows that are always active once in a working set (equalities, equal-sided rows): free-sign multiplier.
  [[nodiscard]] bool immutable(int i) const noexcept { return i < neq_ || lower(i) == upper(i); }

  /// a_i . x over the free variables.
  template <class V>
  [[nodiscard]] double row_dot(int i, const V& x) const noexcept {
    if constexpr (NEQ != 0) {
      if (i < neq_) return A.row(i).head(nf_).dot(x.head(nf_));
    }
    if constexpr (NIN != 0) {
      if (i < neq_ + nin_) return C.row(i - neq_).head(nf_).dot(x.head(nf_));
    }
    return x[i - neq_ - nin_];
  }
  /// Writes a_i (length nf) into out.head(nf).
  template <class V>
  void row(int i, V& out) const noexcept {
    if constexpr (NEQ != 0) {
      if (i < neq_) {
        out.head(nf_) = A.row(i).head(nf_).transpose();
        return;
      }
    }
    if constexpr (NIN != 0) {
      if (i < neq_ + nin_) {
        out.head(nf_) = C.row(i - neq_).head(nf_).transpose();
        return;
      }
    }
    out.head(nf_).setZero();
    out[i - neq_ - nin_] = 1.0;
  }
  /// 1 / ||a_i|| in the original variables (1 for bounds).
  [[nodiscard]] double inv_norm(int i) const noexcept {
    if (i < neq_) return inv_norm_eq_[i];
    if (i < neq_ + nin_) return inv_norm_in_[i - neq_];
    return 1.0;
  }

  /// \brief Most violated constraint at x among those with `active[i] == 0` (violation scaled by 1/||a_i||).
  /// Returns its index (or -1 when every raw violation is <= tol) and the side it violates.
  template <class V, class Act>
  int most_violated(const V& x, const Act& active, double tol, DasSide& side, double& raw_violation) noexcept {
    int best = -1;
    double best_v = 0.0;
    auto consider = [&](int i, double val, double lo, double up) {
      if (active[i]) return;
      const double vl = lo - val, vu = val - up;  // infinite sides give -inf
      const double v = std::max(vl, vu);
      if (v <= tol) return;
      const double vs = v * inv_norm(i);
      if (vs > best_v) {
        best_v = vs;
        best = i;
        side = vl > vu ? DasSide::kLower : DasSide::kUpper;
        raw_violation = v;
      }
    };
    // Rows in chunks of the scratch vector (sized nv) so that no row-sized temporary is needed.
    const int chunk = std::max(1, nv_);
    if constexpr (NEQ != 0) {
      for (int r0 = 0; r0 < neq_; r0 += chunk) {
        const int len = std::min(chunk, neq_ - r0);
        scratch_.head(len).noalias() = A.block(r0, 0, len, nf_) * x.head(nf_);
        for (int r = 0; r < len; ++r) consider(r0 + r, scratch_[r], b[r0 + r], b[r0 + r]);
      }
    }
    if constexpr (NIN != 0) {
      for (int r0 = 0; r0 < nin_; r0 += chunk) {
        const int len = std::min(chunk, nin_ - r0);
        scratch_.head(len).noalias() = C.block(r0, 0, len, nf_) * x.head(nf_);
        for (int r = 0; r < len; ++r) consider(neq_ + r0 + r, scratch_[r], lg[r0 + r], ug[r0 + r]);
      }
    }
    for (int j = 0; j < nf_; ++j) consider(neq_ + nin_ + j, x[j], lb[j], ub[j]);
    return best;
  }

  /// Full x from reduced x_r.
  template <class V, class Out>
  void expand_x(const V& xr, Out& x) const noexcept {
    x = xfull;
    for (int r = 0; r < nf_; ++r) x[free_[r]] = xr[r];
  }

  /// Bound multipliers of the fixed variables, from stationarity in the original problem (all other multipliers
  /// must already be in sol). Only rows with a nonzero multiplier are visited.
  template <class Sol>
  void fixed_multipliers(const Qp& qp, Sol& sol) const noexcept {
    if (nf_ == nv_) return;
    for (int j = 0; j < nv_; ++j)
      if (fixed_mask_[j]) sol.lam_ub[j] = qp.H.col(j).dot(sol.x) + qp.g[j];  // gradient, split below
    if constexpr (NEQ != 0) {
      for (int r = 0; r < neq_; ++r) {
        const double y = sol.y[r];
        if (y == 0.0) continue;
        for (int j = 0; j < nv_; ++j)
          if (fixed_mask_[j]) sol.lam_ub[j] += qp.A(r, j) * y;
      }
    }
    if constexpr (NIN != 0) {
      for (int r = 0; r < nin_; ++r) {
        const double mu = sol.lam_ug[r] - sol.lam_lg[r];
        if (mu == 0.0) continue;
        for (int j = 0; j < nv_; ++j)
          if (fixed_mask_[j]) sol.lam_ub[j] += qp.C(r, j) * mu;
      }
    }
    // H x + g + ... + lam_ub - lam_lb = 0
    for (int j = 0; j < nv_; ++j) {
      if (!fixed_mask_[j]) continue;
      const double r = sol.lam_ub[j];
      sol.lam_ub[j] = r < 0.0 ? -r : 0.0;
      sol.lam_lb[j] = r > 0.0 ? r : 0.0;
    }
  }

  /// Objective 1/2 x'Hx + g'x of the original problem at the point whose free part is xr (cost of the free block).
  template <class V>
  [[nodiscard]] double objective(const V& xr) const noexcept {
    double quad = 0.0;
    for (int j = 0; j < nf_; ++j) quad += xr[j] * H.col(j).head(nf_).dot(xr.head(nf_));
    return 0.5 * quad + g.head(nf_).dot(xr.head(nf_)) + f_fixed_;
  }

  /// \brief Stores the multiplier mu of row i (reduced numbering) into sol: mu is the multiplier of a_i x in
  /// the Lagrangian 1/2 x'Hx + g'x + mu (a_i x - bound), so mu > 0 acts on the upper side, mu < 0 on the lower.
  template <class Sol>
  void scatter_multiplier(int i, double mu, Sol& sol) const noexcept {
    if (i < neq_) {
      sol.y[i] = mu;
    } else if (i < neq_ + nin_) {
      (mu > 0.0 ? sol.lam_ug[i - neq_] : sol.lam_lg[i - neq_]) = std::abs(mu);
    } else {
      const int j = free_[i - neq_ - nin_];
      (mu > 0.0 ? sol.lam_ub[j] : sol.lam_lb[j]) = std::abs(mu);
    }
  }

  /// \brief Calls f(original index, side, multiplier >= 0 (free sign for equalities)) for every equality row and
  /// every row or bound with a positive multiplier in sol: the working set a solution describes.
  template <class Sol, class F>
  void for_each_active(const Sol& sol, F&& f) const {
    for (int r = 0; r < neq_; ++r) f(r, DasSide::kEqual, sol.y[r]);
    for (int r = 0; r < nin_; ++r) {
      if (sol.lam_ug[r] > 0.0) f(neq_ + r, DasSide::kUpper, sol.lam_ug[r]);
      else if (sol.lam_lg[r] > 0.0) f(neq_ + r, DasSide::kLower, sol.lam_lg[r]);
    }
    for (int j = 0; j < nv_; ++j) {
      if (sol.lam_ub[j] > 0.0) f(neq_ + nin_ + j, DasSide::kUpper, sol.lam_ub[j]);
      else if (sol.lam_lb[j] > 0.0) f(neq_ + nin_ + j, DasSide::kLower, sol.lam_lb[j]);
    }
  }

  /// \brief True when d (free variables) is a direction of unbounded descent: H d ~ 0, g'd < 0, A d ~ 0 and d
  /// keeps every finite side satisfied (tolerance relative to ||d||_inf). `work` is scratch of size nv.
  template <class V, class W>
  bool is_recession_direction(const V& d, W& work) const noexcept {
    const int n = nf_;
    const double dn = d.head(n).template lpNorm<Eigen::Infinity>();
    if (!(dn > 0.0) || !std::isfinite(dn)) return false;
    work.head(n) = d.head(n) / dn;
    constexpr double tol = 1e-7;
    double hmax = 1.0;
    for (int j = 0; j < n; ++j) hmax = std::max(hmax, std::abs(H(j, j)));
    for (int r = 0; r < n; ++r)
      if (std::abs(H.row(r).head(n).dot(work.head(n))) > tol * hmax) return false;
    if (!(g.head(n).dot(work.head(n)) < -tol)) return false;
    for (int i = 0; i < nrows(); ++i) {
      const double ad = row_dot(i, work);
      const double sc = tol / inv_norm(i);
      if (finite_lower(lower(i)) && ad < -sc) return false;
      if (finite_upper(upper(i)) && ad > sc) return false;
    }
    return true;
  }

  /// Maps a constraint index to the original bound index of its free variable.
  [[nodiscard]] int free_var(int r) const noexcept { return free_[r]; }
  /// Reduced index of original variable j, or -1 when it is fixed.
  [[nodiscard]] int reduced_of(int j) const noexcept { return reduced_of_[j]; }
  /// Constraint index in the original numbering (bounds numbered by original variable) and back (-1: fixed).
  [[nodiscard]] int to_original(int i) const noexcept { return is_bound(i) ? neq_ + nin_ + free_[bound_var(i)] : i; }
  [[nodiscard]] int from_original(int io) const noexcept {
    if (io < neq_ + nin_) return io;
    const int r = reduced_of_[io - neq_ - nin_];
    return r < 0 ? -1 : neq_ + nin_ + r;
  }

  DasReducedQp(const DasReducedQp&) = delete;
  DasReducedQp& operator=(const DasReducedQp&) = delete;

 private:
  Qp qr_;  // storage of the reduced problem (declared before the references below)

 public:
  BigMat<NV, NV>& H = qr_.H;    ///< H restricted to free variables (leading nf x nf block)
  BigVec<NV>& g = qr_.g;        ///< g + H_{free,fixed} x_fixed
  BigMat<NEQ, NV>& A = qr_.A;   ///< A restricted to free columns
  BigVec<NEQ>& b = qr_.b;
  BigMat<NIN, NV>& C = qr_.C;
  BigVec<NIN>& lg = qr_.lg;     ///< shifted by the fixed variables; absent sides are +-inf
  BigVec<NIN>& ug = qr_.ug;
  BigVec<NV>& lb = qr_.lb;      ///< bounds of the free variables (leading nf)
  BigVec<NV>& ub = qr_.ub;
  BigVec<NV> xfull;             ///< fixed values at fixed positions, 0 elsewhere

 private:
  int nv_, neq_, nin_, nf_ = 0;
  double f_fixed_ = 0.0;  // objective of the fixed part
  bool built_ = false;
  BigVec<NEQ> inv_norm_eq_;
  BigVec<NIN> inv_norm_in_;
  BigVec<NV> scratch_;
  BigIntVec<NV> free_, fixed_mask_, reduced_of_;
};

}  // namespace legqp::detail
