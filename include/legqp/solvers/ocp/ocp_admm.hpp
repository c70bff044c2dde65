#pragma once
/// \file ocp_admm.hpp
/// \brief OSQP-class ADMM on the stage structure of an OcpQp; the x-update is a Riccati recursion whose
/// factorisation is cached and reused while the matrices and rho stay the same.
///
/// Splitting: the dynamics are kept exact inside the x-update (an equality-constrained stage-wise QP, solved by
/// Riccati), every other row (input and state boxes, general rows C x + D u) is an ADMM row with OSQP's
/// projection, over-relaxation and dual update. With the dynamics as hard rows the x-update is OSQP's
/// quasi-definite KKT system with an infinite rho on those rows, which a Riccati recursion solves in O(N).

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <tuple>
#include <type_traits>

#include "legqp/core/numeric.hpp"
#include "legqp/core/solver.hpp"
#include "legqp/core/status.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/core/timer.hpp"
#include "legqp/kernels/gemm.hpp"
#include "legqp/qp/ocp_qp.hpp"
#include "legqp/solvers/admm/admm_common.hpp"
#include "legqp/solvers/admm_settings.hpp"
#include "legqp/solvers/ipm/ipm_core.hpp"

namespace legqp {
namespace detail {

// Largest |f rs_i cs_j m(i, j)| of each column folded into col_out (and of each row into row_out): the norms of a
// diagonally scaled block without forming it (a condensed block can be over the fixed-size limit).
template <class M, class VR, class VC, class OC>
inline void fold_scaled_cols(const M& m, double f, const VR& rs, const VC& cs, OC& col_out) noexcept {
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) col_out[j] = std::max(col_out[j], std::abs(f * rs[i] * cs[j] * m(i, j)));
}
template <class M, class VR, class VC, class OC, class OR>
inline void fold_scaled_both(const M& m, double f, const VR& rs, const VC& cs, OC& col_out, OR& row_out) noexcept {
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      const double v = std::abs(f * rs[i] * cs[j] * m(i, j));
      col_out[j] = std::max(col_out[j], v);
      row_out[i] = std::max(row_out[i], v);
    }
}
// dst = f diag(rs) src diag(cs), coefficient by coefficient (no temporary on heap blocks).
template <class D, class M, class VR, class VC>
inline void scale_block(D& dst, double f, const VR& rs, const M& src, const VC& cs) noexcept {
  for (Eigen::Index j = 0; j < src.cols(); ++j)
    for (Eigen::Index i = 0; i < src.rows(); ++i) dst(i, j) = f * rs[i] * cs[j] * src(i, j);
}
template <class V>
inline double inf_norm(const V& v) noexcept {
  double n = 0.0;
  for (Eigen::Index i = 0; i < v.size(); ++i) n = std::max(n, std::abs(v[i]));
  return n;
}

/// Per-stage workspace of OcpAdmm: the matrices last seen, the scaled problem, the iterates, scratch.
/// Rows of a stage are ordered [input boxes, state boxes, general rows]. Blocks with an input or row dimension are
/// `BigMat`: fixed-size when small, heap-allocated once here when a condensed stage is over the fixed-size limit.
template <class Shape>
struct OcpAdmmStage {
  static constexpr int nx = Shape::nx, nu = Shape::nu, nbx = Shape::nbx, nbu = Shape::nbu, ng = Shape::ng,
                       nx_next = Shape::nx_next;
  static constexpr int m = nbu + nbx + ng;
  // The convexity test's [R S; S' Q] as a heap block when it is over the limit (else the test keeps it on the stack).
  static constexpr int nh_big = kFitsFixed<nx + nu, nx + nu> ? 0 : nx + nu;
  // Matrices of the last setup: a solve with equal matrices reuses the scaling and the factorisation.
  BigMat<nx_next, nx> A0;
  BigMat<nx_next, nu> B0;
  Mat<nx, nx> Q0 = Mat<nx, nx>::Zero();
  BigMat<nu, nx> S0;
  BigMat<nu, nu> R0;
  BigMat<ng, nx> C0;
  BigMat<ng, nu> D0;
  std::array<int, nbu> idxbu{};
  std::array<int, nbx> idxbx{};
  // Ruiz scaling: x = dx .* x_hat, u = du .* u_hat, scaled row = e .* row; edyn scales the dynamics rows.
  Vec<nx> dx = Vec<nx>::Ones();
  Vec<nu> du = Vec<nu>::Ones();
  Vec<m> e = Vec<m>::Ones();
  Vec<nx_next> edyn = Vec<nx_next>::Ones();
  Vec<nx> ncx = Vec<nx>::Zero();
  Vec<nu> ncu = Vec<nu>::Zero();
  Vec<m> nrow = Vec<m>::Zero();
  Vec<nx_next> ndyn = Vec<nx_next>::Zero();
  // Scaled problem.
  BigMat<nx_next, nx> A;
  BigMat<nx_next, nu> B;
  Vec<nx_next> b = Vec<nx_next>::Zero();
  Mat<nx, nx> Q = Mat<nx, nx>::Zero();
  BigMat<nu, nx> S;
  BigMat<nu, nu> R;
  Vec<nx> q = Vec<nx>::Zero();
  Vec<nu> r = Vec<nu>::Zero();
  BigMat<ng, nx> C;
  BigMat<ng, nu> D;
  Vec<nbu> abu = Vec<nbu>::Ones();  // coefficient of a box row after scaling
  Vec<nbx> abx = Vec<nbx>::Ones();
  Vec<m> lo = Vec<m>::Zero(), hi = Vec<m>::Zero();
  Vec<m> rho = Vec<m>::Zero();
  std::array<detail::admm::RowKind, m> kind{};
  // Iterates (scaled) and scratch.
  Vec<nx> x = Vec<nx>::Zero(), x_prev = Vec<nx>::Zero(), xt = Vec<nx>::Zero(), gx = Vec<nx>::Zero();
  Vec<nu> u = Vec<nu>::Zero(), u_prev = Vec<nu>::Zero(), ut = Vec<nu>::Zero(), gu = Vec<nu>::Zero();
  Vec<m> z = Vec<m>::Zero(), z_prev = Vec<m>::Zero(), y = Vec<m>::Zero(), y_prev = Vec<m>::Zero();
  Vec<m> cx = Vec<m>::Zero(), dy = Vec<m>::Zero(), tmp = Vec<m>::Zero();
  Vec<nx_next> bt = Vec<nx_next>::Zero(), pi = Vec<nx_next>::Zero(), pip = Vec<nx_next>::Zero();
  // Polish: target of each active row and its weight 1/delta (0 when inactive).
  Vec<m> target = Vec<m>::Zero(), rho_p = Vec<m>::Zero();
  std::array<int, m> act{};
  // Scratch of the factorisation: the stage Hessian's input blocks (Ru becomes R + B'PB, Sx becomes S + B'PA),
  // the row-weighted rows and B'P; kept here so that no large block lives on the stack.
  BigMat<nu, nu> Ru;
  BigMat<nu, nx> Sx;
  BigMat<ng, nu> WD;
  BigMat<ng, nx> WC;
  BigMat<nu, nx_next> BP;
  BigMat<nh_big, nh_big> H;

  OcpAdmmStage() {
    allocate(A0, nx_next, nx);
    allocate(B0, nx_next, nu);
    allocate(S0, nu, nx);
    allocate(R0, nu, nu);
    allocate(C0, ng, nx);
    allocate(D0, ng, nu);
    allocate(A, nx_next, nx);
    allocate(B, nx_next, nu);
    allocate(S, nu, nx);
    allocate(R, nu, nu);
    allocate(C, ng, nx);
    allocate(D, ng, nu);
    allocate(Ru, nu, nu);
    allocate(Sx, nu, nx);
    allocate(WD, ng, nu);
    allocate(WC, ng, nx);
    allocate(BP, nu, nx_next);
    allocate(H, nh_big, nh_big);
  }
};

/// Cached Riccati factorisation of one stage: u = K x + kv, value function 1/2 x'P x + p'x. The input Hessian's
/// Cholesky factor is Eigen's fixed-size LLT when nu x nu fits, else a heap block factorised in place.
template <class Shape>
struct OcpAdmmFactor {
  static constexpr int nx = Shape::nx, nu = Shape::nu;
  static constexpr bool kLarge = !kFitsFixed<nu, nu>;
  using Llt = std::conditional_t<(nu > 0 && !kLarge), Eigen::LLT<Mat<nu, nu>>, char>;
  Llt llt{};
  BigMat<kLarge ? nu : 0, kLarge ? nu : 0> L;  // lower factor (kLarge only)
  BigMat<nu, nx> K;
  Mat<nx, nx> P = Mat<nx, nx>::Zero();
  Vec<nx> p = Vec<nx>::Zero();
  Vec<nu> kv = Vec<nu>::Zero();

  OcpAdmmFactor() {
    allocate(L, kLarge ? nu : 0, kLarge ? nu : 0);
    allocate(K, nu, nx);
  }
};

}  // namespace detail

template <class Qp>
class OcpAdmm;

/// \brief OSQP's ADMM on an `OcpQp<Layout>` (any layout: sparse, partially condensed, x_0 given or eliminated).
///
/// The x-update solves the stage-wise KKT system by a Riccati recursion that is factorised once per rho and reused
/// over iterations and over solves while A, B, Q, S, R, C, D, the box indices, the row classes and rho are unchanged
/// (`SolveInfo::factorizations` counts refactorisations). Equality rows (lbu == ubu, lg == ug) take OSQP's rho_eq;
/// x_0 is data. Ruiz scaling, adaptive rho, termination every `check_termination` iterations, primal/dual
/// infeasibility certificates and an allocation-free polish are OSQP's. Multipliers follow HPIPM's signs:
/// lam_u = max(y, 0), lam_l = max(-y, 0), and pi solves the state stationarity rows exactly.
///
/// \par Allocation
/// none in solve(): all storage is part of the object, fixed-size where a block fits `kFixedStorageMaxElements`
/// and heap-allocated once, in the constructor, where it does not (condensed stages with many inputs and rows:
/// N = 20, Np = 1 has 240 inputs and 320 general rows in one stage). Make it a member or put it on the heap.
template <class Layout>
class OcpAdmm<OcpQp<Layout>> : public detail::admm::SolverState {
 public:
  using Problem = OcpQp<Layout>;
  using Solution = OcpSolution<Layout>;
  using Settings = AdmmSettings;

  explicit OcpAdmm(const AdmmSettings& settings = {}) : detail::admm::SolverState(settings) {}

  /// Solves `qp`. `ws = kPrimal` starts from sol's u, x; `kPrimalDual` also from its multipliers; both keep the
  /// adapted rho of the previous solve. `kNone` starts from zero with `settings().rho`.
  SolveInfo solve(const Problem& qp, Solution& sol, WarmStart ws = WarmStart::kNone) noexcept {
    return detail::admm::Driver::solve(*this, qp, sol, ws);
  }

 private:
  template <class Shape>
  using Stage = detail::OcpAdmmStage<Shape>;
  template <class Shape>
  using Factor = detail::OcpAdmmFactor<Shape>;
  using Work = StageArray<Layout, detail::OcpAdmmStage>;
  using Factors = StageArray<Layout, detail::OcpAdmmFactor>;
  static constexpr int nx0 = Problem::nx0;
  static constexpr int kPolishPasses = 6;  // active-set corrections of the polish
  static constexpr int kRefineGrowth = 10;      // polish refinement: at most this many times polish_refine_iter steps
  static constexpr double kRefineTol = 1e-10;   // scaled KKT residual at which refinement stops early
  static constexpr double kRefineStall = 0.95;  // and the per-step decrease below which it stops paying

  friend struct detail::admm::Driver;

  bool inputs_ok(const Problem& qp, const Solution&) const noexcept { return validate(qp) == DataCheck::kValid; }
  double objective_of(const Problem& qp, const Solution& sol) const noexcept { return objective(qp, sol); }
  KktResidual kkt_of(const Problem& qp, const Solution& sol) const noexcept { return kkt_residual(qp, sol); }

  // ---- setup: change detection, convexity, Ruiz scaling ----------------------------------------------------

  bool matrices_changed(const Problem& qp) const noexcept {
    bool changed = false;
    for_each_stage(
        [&](int, const auto& st, const auto& w) {
          changed = changed || st.A != w.A0 || st.B != w.B0 || st.Q != w.Q0 || st.S != w.S0 || st.R != w.R0 ||
                    st.C != w.C0 || st.D != w.D0 || st.idxbu != w.idxbu || st.idxbx != w.idxbx;
        },
        qp.stages, w_);
    return changed;
  }

  void copy_matrices(const Problem& qp) noexcept {
    for_each_stage(
        [&](int, const auto& st, auto& w) {
          w.A0 = st.A;
          w.B0 = st.B;
          w.Q0 = st.Q;
          w.S0 = st.S;
          w.R0 = st.R;
          w.C0 = st.C;
          w.D0 = st.D;
          w.idxbu = st.idxbu;
          w.idxbx = st.idxbx;
        },
        qp.stages, w_);
  }

  // Each stage's Hessian [R S; S' Q] must be positive semidefinite (on u alone where x_0 is data).
  bool convex() noexcept {
    bool ok = true;
    for_each_stage(
        [&](int k, auto& w) {
          using W = std::remove_cvref_t<decltype(w)>;
          constexpr int nx = W::nx, nu = W::nu, n = nx + nu;
          if constexpr (n > 0 && W::nh_big == 0) {
            Mat<n, n> H;
            H.template topLeftCorner<nu, nu>() = w.R0;
            H.template topRightCorner<nu, nx>() = w.S0;
            H.template bottomLeftCorner<nx, nu>() = w.S0.transpose();
            H.template bottomRightCorner<nx, nx>() = w.Q0;
            if (k == 0) {  // x_0 is data: only R_0 matters
              H.template topRightCorner<nu, nx>().setZero();
              H.template bottomLeftCorner<nx, nu>().setZero();
              H.template bottomRightCorner<nx, nx>().setZero();
            }
            const double tol = 1e-9 * (1.0 + H.cwiseAbs().maxCoeff());
            Eigen::LDLT<Mat<n, n>> ldlt(H);
            for (int i = 0; i < n; ++i) ok = ok && ldlt.vectorD()[i] >= -tol;
          } else if constexpr (n > 0) {
            // Heap block: an LDLT there would allocate, so test H + tol I > 0 by an in-place Cholesky instead
            // (the same criterion up to the tolerance: no eigenvalue below -tol).
            auto& H = w.H;
            H.topLeftCorner(nu, nu) = w.R0;
            H.topRightCorner(nu, nx) = w.S0;
            H.bottomLeftCorner(nx, nu) = w.S0.transpose();
            H.bottomRightCorner(nx, nx) = w.Q0;
            if (k == 0) {
              H.topRightCorner(nu, nx).setZero();
              H.bottomLeftCorner(nx, nu).setZero();
              H.bottomRightCorner(nx, nx).setZero();
            }
            double hmax = 0.0;
            for (Eigen::Index j = 0; j < n; ++j)
              for (Eigen::Index i = 0; i < n; ++i) hmax = std::max(hmax, std::abs(H(i, j)));
            const double tol = 1e-9 * (1.0 + hmax);
            H.diagonal().array() += tol;
            ok = ok && detail::cholesky_lower_cols(H, n, 0.0, 0.0) == detail::CholResult::kOk;
          }
        },
        w_);
    return ok;
  }

  // OSQP's modified Ruiz equilibration of [[P, A'], [A, 0]] with A = [ADMM rows; dynamics rows], plus cost scaling.
  void ruiz(const Problem& qp) noexcept {
    c_ = 1.0;
    for_each_stage(
        [](int, auto& w) {
          w.dx.setOnes();
          w.du.setOnes();
          w.e.setOnes();
          w.edyn.setOnes();
        },
        w_);
    for (int it = 0; it < settings_.scaling; ++it) {
      // Column norms of the scaled [P; A] and row norms of the scaled A.
      for_each_stage(
          [&](int k, auto& w) {
            using W = std::remove_cvref_t<decltype(w)>;
            constexpr int nbu = W::nbu, nbx = W::nbx, ng = W::ng;
            w.ncu.setZero();
            w.ncx.setZero();
            w.nrow.setZero();
            w.ndyn.setZero();
            const bool free_x = k > 0;
            detail::fold_scaled_cols(w.R0, c_, w.du, w.du, w.ncu);
            if (free_x) {
              detail::fold_scaled_cols(w.Q0, c_, w.dx, w.dx, w.ncx);
              detail::fold_scaled_both(w.S0, c_, w.du, w.dx, w.ncx, w.ncu);
            }
            for (int i = 0; i < nbu; ++i) {
              const double v = w.e[i] * w.du[w.idxbu[i]];
              w.ncu[w.idxbu[i]] = std::max(w.ncu[w.idxbu[i]], v);
              w.nrow[i] = v;
            }
            for (int i = 0; i < nbx; ++i) {
              const double v = w.e[nbu + i] * w.dx[w.idxbx[i]];
              w.ncx[w.idxbx[i]] = std::max(w.ncx[w.idxbx[i]], v);
              w.nrow[nbu + i] = v;
            }
            if constexpr (ng > 0) {
              const Vec<ng> eg = w.e.template tail<ng>();
              Vec<ng> rn = Vec<ng>::Zero();
              detail::fold_scaled_both(w.D0, 1.0, eg, w.du, w.ncu, rn);
              if (free_x) detail::fold_scaled_both(w.C0, 1.0, eg, w.dx, w.ncx, rn);
              w.nrow.template tail<ng>() = rn;
            }
            detail::fold_scaled_both(w.B0, 1.0, w.edyn, w.du, w.ncu, w.ndyn);
            if (free_x) detail::fold_scaled_both(w.A0, 1.0, w.edyn, w.dx, w.ncx, w.ndyn);
          },
          w_);
      // The -I of row k on x_{k+1}.
      for_each_step(
          [&](int, auto cur, auto nxt) {
            auto& w = std::get<0>(cur);
            auto& wn = std::get<0>(nxt);
            for (int i = 0; i < w.edyn.size(); ++i) {
              const double v = w.edyn[i] * wn.dx[i];
              w.ndyn[i] = std::max(w.ndyn[i], v);
              wn.ncx[i] = std::max(wn.ncx[i], v);
            }
          },
          w_);
      for_each_stage(
          [&](int k, auto& w) {
            for (int i = 0; i < w.du.size(); ++i) w.du[i] /= std::sqrt(ruiz_limit(w.ncu[i]));
            if (k > 0)
              for (int i = 0; i < w.dx.size(); ++i) w.dx[i] /= std::sqrt(ruiz_limit(w.ncx[i]));
            for (int i = 0; i < w.e.size(); ++i) w.e[i] /= std::sqrt(ruiz_limit(w.nrow[i]));
            for (int i = 0; i < w.edyn.size(); ++i) w.edyn[i] /= std::sqrt(ruiz_limit(w.ndyn[i]));
          },
          w_);
      // Cost scaling: mean column norm of the scaled P against the scaled gradient.
      double sum = 0.0, qn = 0.0;
      int count = 0;
      for_each_stage(
          [&](int k, auto& w, const auto& st) {
            using W = std::remove_cvref_t<decltype(w)>;
            w.ncu.setZero();
            w.ncx.setZero();
            detail::fold_scaled_cols(w.R0, c_, w.du, w.du, w.ncu);
            qn = std::max(qn, detail::inf_norm((c_ * w.du.cwiseProduct(st.r)).eval()));
            if (k > 0) {
              detail::fold_scaled_cols(w.Q0, c_, w.dx, w.dx, w.ncx);
              detail::fold_scaled_both(w.S0, c_, w.du, w.dx, w.ncx, w.ncu);
              sum += w.ncx.sum();
              count += W::nx;
              qn = std::max(qn, detail::inf_norm((c_ * w.dx.cwiseProduct(st.q)).eval()));
            }
            sum += w.ncu.sum();
            count += W::nu;
          },
          w_, qp.stages);
      const double mean = count > 0 ? sum / count : 1.0;
      const double measure = ruiz_limit(std::max(mean, ruiz_limit(qn)));
      c_ /= measure;
    }
  }

  void scale_matrices() noexcept {
    for_each_stage(
        [&](int, auto& w) {
          using W = std::remove_cvref_t<decltype(w)>;
          constexpr int nbu = W::nbu, nbx = W::nbx, ng = W::ng;
          detail::scale_block(w.R, c_, w.du, w.R0, w.du);
          detail::scale_block(w.S, c_, w.du, w.S0, w.dx);
          detail::scale_block(w.Q, c_, w.dx, w.Q0, w.dx);
          if constexpr (ng > 0) {
            const Vec<ng> eg = w.e.template tail<ng>();
            detail::scale_block(w.C, 1.0, eg, w.C0, w.dx);
            detail::scale_block(w.D, 1.0, eg, w.D0, w.du);
          }
          for (int i = 0; i < nbu; ++i) w.abu[i] = w.e[i] * w.du[w.idxbu[i]];
          for (int i = 0; i < nbx; ++i) w.abx[i] = w.e[nbu + i] * w.dx[w.idxbx[i]];
        },
        w_);
    // Dynamics in the scaled variables: x_hat_{k+1} = (A x_k + B u_k + b) ./ dx_{k+1}.
    for_each_step(
        [&](int, auto cur, auto nxt) {
          auto& w = std::get<0>(cur);
          auto& wn = std::get<0>(nxt);
          const auto inv = wn.dx.cwiseInverse().eval();
          detail::scale_block(w.A, 1.0, inv, w.A0, w.dx);
          detail::scale_block(w.B, 1.0, inv, w.B0, w.du);
        },
        w_);
  }

  // Scales gradients, offsets and bounds; classifies rows. True when a row changed class.
  bool scale_vectors(const Problem& qp) noexcept {
    bool changed = false;
    for_each_stage(
        [&](int, auto& w, const auto& st) {
          using W = std::remove_cvref_t<decltype(w)>;
          constexpr int nbu = W::nbu, nbx = W::nbx, ng = W::ng;
          w.r = c_ * w.du.cwiseProduct(st.r);
          w.q = c_ * w.dx.cwiseProduct(st.q);
          for (int i = 0; i < nbu; ++i) {
            w.lo[i] = detail::admm::scaled_lower(st.lbu[i], w.e[i]);
            w.hi[i] = detail::admm::scaled_upper(st.ubu[i], w.e[i]);
          }
          for (int i = 0; i < nbx; ++i) {
            w.lo[nbu + i] = detail::admm::scaled_lower(st.lbx[i], w.e[nbu + i]);
            w.hi[nbu + i] = detail::admm::scaled_upper(st.ubx[i], w.e[nbu + i]);
          }
          for (int i = 0; i < ng; ++i) {
            w.lo[nbu + nbx + i] = detail::admm::scaled_lower(st.lg[i], w.e[nbu + nbx + i]);
            w.hi[nbu + nbx + i] = detail::admm::scaled_upper(st.ug[i], w.e[nbu + nbx + i]);
          }
          for (int i = 0; i < W::m; ++i) {
            const detail::admm::RowKind kd = detail::admm::classify_row(w.lo[i], w.hi[i]);
            changed = changed || kd != w.kind[i];
            w.kind[i] = kd;
          }
        },
        w_, qp.stages);
    for_each_step(
        [&](int, auto cur, auto nxt) {
          auto& w = std::get<0>(cur);
          const auto& st = std::get<1>(cur);
          auto& wn = std::get<0>(nxt);
          w.b = st.b.cwiseQuotient(wn.dx);
          w.bt = w.b;
        },
        w_, qp.stages);
    if constexpr (nx0 > 0) x0_ = qp.x0;
    return changed || !kinds_valid_;
  }

  void set_rho_vector() noexcept {
    for_each_stage(
        [&](int, auto& w) {
          for (int i = 0; i < w.rho.size(); ++i) w.rho[i] = detail::admm::row_rho(w.kind[i], rho_, settings_);
        },
        w_);
    kinds_valid_ = true;
  }

  // ---- Riccati factorisation and solve -----------------------------------------------------------------------

  // Stage Hessian of the x-update: [R S; S' Q] + sigma I + rows' * diag(weights) * rows, into the stage's Ru, Sx
  // and Qx.
  template <class W, class V, class MQ>
  static void stage_hessian(W& w, const V& wt, double sigma, MQ& Qx) noexcept {
    constexpr int nbu = W::nbu, nbx = W::nbx, ng = W::ng;
    auto& Ru = w.Ru;
    auto& Sx = w.Sx;
    Ru = w.R;
    Ru.diagonal().array() += sigma;
    Qx = w.Q;
    Qx.diagonal().array() += sigma;
    Sx = w.S;
    for (int i = 0; i < nbu; ++i) Ru(w.idxbu[i], w.idxbu[i]) += wt[i] * w.abu[i] * w.abu[i];
    for (int i = 0; i < nbx; ++i) Qx(w.idxbx[i], w.idxbx[i]) += wt[nbu + i] * w.abx[i] * w.abx[i];
    if constexpr (ng > 0) {
      const Vec<ng> wg = wt.template tail<ng>();
      w.WD.noalias() = wg.asDiagonal() * w.D;
      w.WC.noalias() = wg.asDiagonal() * w.C;
      detail::gemm_add_blocked(Ru, w.D.transpose(), w.WD);
      detail::gemm_add_blocked(Sx, w.WD.transpose(), w.C);
      detail::gemm_add_blocked(Qx, w.C.transpose(), w.WC);
    }
  }

  // Cholesky of the stage's reduced input Hessian into f: Eigen's LLT on fixed blocks, the in-place column
  // kernel on heap blocks (Eigen's blocked LLT would take heap scratch there). False on a non-positive pivot.
  template <class F, class M>
  static bool factor_inputs(F& f, const M& Rb) noexcept {
    if constexpr (F::kLarge) {
      f.L = Rb;
      return detail::cholesky_lower_cols(f.L, F::nu, 0.0, 0.0) == detail::CholResult::kOk;
    } else {
      f.llt.compute(Rb);
      return f.llt.info() == Eigen::Success && f.llt.matrixLLT().diagonal().minCoeff() > 0.0;
    }
  }

  // X <- Rb^{-1} X, column by column, with the factor of factor_inputs.
  template <class F, class X>
  static void solve_inputs(const F& f, X& X_) noexcept {
    if constexpr (F::kLarge) {
      if constexpr (X::ColsAtCompileTime != 0)  // (a first stage with x_0 eliminated has K of 0 columns)
        for (Eigen::Index j = 0; j < X_.cols(); ++j) {
          detail::solve_lower_cols(f.L, F::nu, X_.col(j));
          detail::solve_lower_transpose_cols(f.L, F::nu, X_.col(j));
        }
    } else if constexpr (X::ColsAtCompileTime != 0) {  // (zero columns: Eigen would bind a null reference)
      f.llt.solveInPlace(X_);
    }
  }

  // Backward Riccati factorisation with row weights rho (ADMM) or rho_p (polish). False on a non-positive pivot.
  bool factorize(Factors& F, double sigma, bool for_polish) noexcept {
    bool ok = true;
    {
      auto& w = w_.terminal();
      using W = std::remove_cvref_t<decltype(w)>;
      Mat<W::nx, W::nx> Qx;
      stage_hessian(w, for_polish ? w.rho_p : w.rho, sigma, Qx);
      F.terminal().P = Qx;
    }
    for_each_step_reverse(
        [&](int, auto cur, auto nxt) {
          auto& w = std::get<0>(cur);
          auto& f = std::get<1>(cur);
          const auto& fn = std::get<1>(nxt);
          using W = std::remove_cvref_t<decltype(w)>;
          constexpr int nu = W::nu, nx = W::nx;
          Mat<nx, nx> Qx;
          stage_hessian(w, for_polish ? w.rho_p : w.rho, sigma, Qx);
          Mat<W::nx_next, nx> PA = Mat<W::nx_next, nx>::Zero();
          detail::gemm_add_blocked(PA, fn.P, w.A);
          Mat<nx, nx> Pk = Qx;
          detail::gemm_add_blocked(Pk, w.A.transpose(), PA);
          if constexpr (nu > 0) {
            // Rb = Ru + B'PB and Sb = Sx + B'PA, accumulated in place.
            w.BP.setZero();
            detail::gemm_add_blocked(w.BP, w.B.transpose(), fn.P);
            detail::gemm_add_blocked(w.Ru, w.BP, w.B);
            detail::gemm_add_blocked(w.Sx, w.BP, w.A);
            if (!factor_inputs(f, w.Ru)) {
              ok = false;
              return;
            }
            f.K = w.Sx;
            solve_inputs(f, f.K);
            f.K = -f.K;
            detail::gemm_add_blocked(Pk, w.Sx.transpose(), f.K);
          }
          f.P = 0.5 * (Pk + Pk.transpose());
        },
        w_, F);
    return ok && all_finite_factor(F);
  }

  static bool all_finite_factor(const Factors& F) noexcept {
    bool ok = true;
    for_each_stage([&](int, const auto& f) { ok = ok && legqp::all_finite(f.P) && legqp::all_finite(f.K); }, F);
    return ok;
  }

  bool refactor(SolveInfo& info) noexcept {
    ++info.factorizations;
    factor_valid_ = factorize(fac_, settings_.sigma, false);
    rho_fact_ = rho_;
    sigma_fact_ = settings_.sigma;
    return factor_valid_;
  }

  // Solves min sum 1/2 z'H z + [gu; gx]'z subject to x_{k+1} = A x_k + B u_k + bt_k, x_0 = x_init, with the
  // factorisation F. Result in ut, xt (and pi when WithPi).
  template <bool WithPi, class X0>
  void riccati_solve(Factors& F, const X0& x_init) noexcept {
    F.terminal().p = w_.terminal().gx;
    for_each_step_reverse(
        [&](int, auto cur, auto nxt) {
          auto& w = std::get<0>(cur);
          auto& f = std::get<1>(cur);
          const auto& fn = std::get<1>(nxt);
          using W = std::remove_cvref_t<decltype(w)>;
          Vec<W::nx_next> h = fn.p;
          detail::gemm_add_blocked(h, fn.P, w.bt);
          f.p = w.gx;
          detail::gemm_add_blocked(f.p, w.A.transpose(), h);
          if constexpr (W::nu > 0) {
            Vec<W::nu> rb = w.gu;
            detail::gemm_add_blocked(rb, w.B.transpose(), h);
            f.kv = rb;
            solve_inputs(f, f.kv);
            f.kv = -f.kv;
            detail::gemm_add_blocked(f.p, f.K.transpose(), rb);
          }
        },
        w_, F);
    w_.template stage<0>().xt = x_init;
    for_each_step(
        [&](int, auto cur, auto nxt) {
          auto& w = std::get<0>(cur);
          const auto& f = std::get<1>(cur);
          auto& wn = std::get<0>(nxt);
          const auto& fn = std::get<1>(nxt);
          w.ut = f.kv;
          detail::gemm_add_blocked(w.ut, f.K, w.xt);
          wn.xt = w.bt;
          detail::gemm_add_blocked(wn.xt, w.A, w.xt);
          detail::gemm_add_blocked(wn.xt, w.B, w.ut);
          if constexpr (WithPi) {
            w.pi = fn.p;
            detail::gemm_add_blocked(w.pi, fn.P, wn.xt);
          }
        },
        w_, F);
  }

  // ---- rows -------------------------------------------------------------------------------------------------

  // out = scaled rows at (u, x).
  template <class W>
  static void rows_apply(const W& w, const Vec<W::nu>& u, const Vec<W::nx>& x, Vec<W::m>& out) noexcept {
    constexpr int nbu = W::nbu, nbx = W::nbx, ng = W::ng;
    for (int i = 0; i < nbu; ++i) out[i] = w.abu[i] * u[w.idxbu[i]];
    for (int i = 0; i < nbx; ++i) out[nbu + i] = w.abx[i] * x[w.idxbx[i]];
    if constexpr (ng > 0) {
      auto g = out.template tail<ng>();
      g.setZero();
      detail::gemm_add_blocked(g, w.C, x);
      detail::gemm_add_blocked(g, w.D, u);
    }
  }

  // (gu, gx) += scale * rows' v.
  template <class W>
  static void rows_apply_t(const W& w, const Vec<W::m>& v, double scale, Vec<W::nu>& gu, Vec<W::nx>& gx) noexcept {
    constexpr int nbu = W::nbu, nbx = W::nbx, ng = W::ng;
    for (int i = 0; i < nbu; ++i) gu[w.idxbu[i]] += scale * w.abu[i] * v[i];
    for (int i = 0; i < nbx; ++i) gx[w.idxbx[i]] += scale * w.abx[i] * v[nbu + i];
    if constexpr (ng > 0) {
      const Vec<ng> vg = scale * v.template tail<ng>();
      detail::gemm_add_blocked(gu, w.D.transpose(), vg);
      detail::gemm_add_blocked(gx, w.C.transpose(), vg);
    }
  }

  // ---- iterations ---------------------------------------------------------------------------------------------

  void initialise(const Solution& sol, WarmStart ws) noexcept {
    for_each_stage(
        [&](int k, auto& w, const auto& ss) {
          using W = std::remove_cvref_t<decltype(w)>;
          constexpr int nbu = W::nbu, nbx = W::nbx, ng = W::ng;
          if (ws == WarmStart::kNone) {
            w.x.setZero();
            w.u.setZero();
            w.z.setZero();
            w.y.setZero();
          } else {
            w.x = ss.x.cwiseQuotient(w.dx);
            w.u = ss.u.cwiseQuotient(w.du);
            if (ws == WarmStart::kPrimalDual) {
              // y = c * (lam_upper - lam_lower) ./ e
              w.y.template head<nbu>() = ss.lam_ubu - ss.lam_lbu;
              w.y.template segment<nbx>(nbu) = ss.lam_ubx - ss.lam_lbx;
              w.y.template tail<ng>() = ss.lam_ug - ss.lam_lg;
              w.y = c_ * w.y.cwiseQuotient(w.e);
            } else {
              w.y.setZero();
            }
          }
          if (k == 0) {
            if constexpr (nx0 > 0) w.x = x0_;
          }
          if (ws != WarmStart::kNone) rows_apply(w, w.u, w.x, w.z);
        },
        w_, sol.stages);
  }

  void admm_iteration() noexcept {
    const double sigma = settings_.sigma, alpha = settings_.alpha;
    for_each_stage(
        [&](int, auto& w) {
          w.x_prev = w.x;
          w.u_prev = w.u;
          w.z_prev = w.z;
          w.y_prev = w.y;
          w.gu = w.r - sigma * w.u_prev;
          w.gx = w.q - sigma * w.x_prev;
          w.tmp = w.rho.cwiseProduct(w.z_prev) - w.y;
          rows_apply_t(w, w.tmp, -1.0, w.gu, w.gx);
        },
        w_);
    riccati_solve<false>(fac_, x0_);
    for_each_stage(
        [&](int, auto& w) {
          rows_apply(w, w.ut, w.xt, w.cx);
          w.x = alpha * w.xt + (1.0 - alpha) * w.x_prev;
          w.u = alpha * w.ut + (1.0 - alpha) * w.u_prev;
          for (int i = 0; i < w.z.size(); ++i) {
            const double zr = alpha * w.cx[i] + (1.0 - alpha) * w.z_prev[i];
            const double zn = std::clamp(zr + w.y[i] / w.rho[i], w.lo[i], w.hi[i]);
            w.dy[i] = w.rho[i] * (zr - zn);
            w.y[i] += w.dy[i];
            w.z[i] = zn;
          }
        },
        w_);
  }

  // Multipliers of the dynamics that make every free state's stationarity row exact, for the gradient held in
  // (gu, gx); returns max |u-row residual ./ du| and writes the scaled residual norm to sres.
  double dynamics_multipliers(double& sres) noexcept {
    for_each_step_reverse(
        [&](int, auto cur, auto nxt) {
          auto& w = std::get<0>(cur);
          const auto& wn = std::get<0>(nxt);
          w.pi = wn.gx;
          detail::gemm_add_blocked(w.pi, wn.A.transpose(), wn.pi);
        },
        w_);
    double res = 0.0;
    sres = 0.0;
    for_each_stage(
        [&](int, auto& w) {
          using W = std::remove_cvref_t<decltype(w)>;
          Vec<W::nu> ru = w.gu;
          detail::gemm_add_blocked(ru, w.B.transpose(), w.pi);
          for (int i = 0; i < W::nu; ++i) {
            sres = std::max(sres, std::abs(ru[i]));
            res = std::max(res, std::abs(ru[i]) / w.du[i]);
          }
        },
        w_);
    return res;
  }

  // Residuals of the current (u, x, z, y). Leaves the full gradient in (gu, gx) and the multipliers in pi.
  detail::admm::Residuals residuals() noexcept {
    detail::admm::Residuals r;
    double px = 0, spx = 0, aty = 0, saty = 0, qn = 0, sqn = 0;
    for_each_stage(
        [&](int k, auto& w) {
          using W = std::remove_cvref_t<decltype(w)>;
          constexpr int nu = W::nu, nx = W::nx;
          rows_apply(w, w.u, w.x, w.cx);
          for (int i = 0; i < W::m; ++i) {
            const double d = std::abs(w.cx[i] - w.z[i]);
            r.sprim = std::max(r.sprim, d);
            r.prim = std::max(r.prim, d / w.e[i]);
            const double n = std::max(std::abs(w.cx[i]), std::abs(w.z[i]));
            r.sprim_norm = std::max(r.sprim_norm, n);
            r.prim_norm = std::max(r.prim_norm, n / w.e[i]);
          }
          Vec<nu> pu = Vec<nu>::Zero();
          detail::gemm_add_blocked(pu, w.R, w.u);
          detail::gemm_add_blocked(pu, w.S, w.x);
          Vec<nx> pxk = Vec<nx>::Zero();
          detail::gemm_add_blocked(pxk, w.Q, w.x);
          detail::gemm_add_blocked(pxk, w.S.transpose(), w.u);
          Vec<nu> cu = Vec<nu>::Zero();
          Vec<nx> cxk = Vec<nx>::Zero();
          rows_apply_t(w, w.y, 1.0, cu, cxk);
          // Unscaled norms divide by c .* d; the state of stage 0 is data and has no row.
          auto fold = [&](const auto& pv, const auto& cv, const auto& qv, const auto& dv) {
            for (int i = 0; i < pv.size(); ++i) {
              const double s = 1.0 / (c_ * dv[i]);
              spx = std::max(spx, std::abs(pv[i]));
              px = std::max(px, std::abs(pv[i]) * s);
              saty = std::max(saty, std::abs(cv[i]));
              aty = std::max(aty, std::abs(cv[i]) * s);
              sqn = std::max(sqn, std::abs(qv[i]));
              qn = std::max(qn, std::abs(qv[i]) * s);
            }
          };
          fold(pu, cu, w.r, w.du);
          if (k > 0) fold(pxk, cxk, w.q, w.dx);
          w.gu = pu + w.r + cu;
          w.gx = pxk + w.q + cxk;
        },
        w_);
    double sres = 0.0;
    r.dual = dynamics_multipliers(sres) / c_;
    r.sdual = sres;
    r.dual_norm = std::max(px, std::max(aty, qn));
    r.sdual_norm = std::max(spx, std::max(saty, sqn));
    duality_gap(r);
    return r;
  }

  // OSQP 1.x's duality gap w'Pw + q'w + SC(y) of the full problem (rows and dynamics), unscaled: every term is a
  // primal-dual product, so it is the scaled one over c. Written as r'w + y'(z - G w) + y_dyn'(b - E w), which
  // equals it for y in the normal cone at z (true after every projection) and keeps x_0's data terms out.
  // Needs the gradient in (gu, gx) and pi from residuals().
  void duality_gap(detail::admm::Residuals& r) noexcept {
    double gap = 0.0, wpw = 0.0, qw = 0.0;
    for_each_stage(
        [&](int k, auto& w) {
          using W = std::remove_cvref_t<decltype(w)>;
          Vec<W::nu> ru = w.gu;
          detail::gemm_add_blocked(ru, w.B.transpose(), w.pi);
          gap += ru.dot(w.u);
          gap += w.y.dot(w.z - w.cx);
          Vec<W::nu> pu = Vec<W::nu>::Zero();
          detail::gemm_add_blocked(pu, w.R, w.u);
          wpw += w.u.dot(pu);
          qw += w.r.dot(w.u);
          if (k > 0) {
            Vec<W::nx> pxk = Vec<W::nx>::Zero();
            detail::gemm_add_blocked(pxk, w.Q, w.x);
            detail::gemm_add_blocked(pu.setZero(), w.S, w.x);
            wpw += w.x.dot(pxk) + 2.0 * w.u.dot(pu);
            qw += w.q.dot(w.x);
          } else if constexpr (W::nx > 0) {  // x_0 is data: S_0 x_0 is a linear term
            detail::gemm_add_blocked(pu.setZero(), w.S, w.x);
            qw += w.u.dot(pu);
          }
        },
        w_);
    for_each_step(
        [&](int, auto cur, auto nxt) {
          auto& w = std::get<0>(cur);
          const auto& wn = std::get<0>(nxt);
          auto defect = (w.b - wn.x).eval();  // A x + B u + b - x_next
          detail::gemm_add_blocked(defect, w.A, w.x);
          detail::gemm_add_blocked(defect, w.B, w.u);
          gap -= w.pi.dot(defect);
        },
        w_);
    r.gap = std::abs(gap) / c_;
    // max(|w'Pw|, |q'w|, |SC|) with SC = gap - w'Pw - q'w.
    r.gap_norm = std::max({std::abs(wpw), std::abs(qw), std::abs(gap - wpw - qw)}) / c_;
  }

  // OSQP's certificate from the last dual increment dy, extended by the dynamics multipliers that cancel the
  // free states' rows: support(dy) - b'pi < -eps |dy| and |rows' dy + G' pi| < eps |dy| on the inputs.
  bool primal_infeasible() noexcept {
    double norm = 0.0, support = 0.0;
    for_each_stage(
        [&](int k, auto& w) {
          using W = std::remove_cvref_t<decltype(w)>;
          for (int i = 0; i < W::m; ++i) {
            w.tmp[i] = detail::admm::project_certificate(w.dy[i], w.lo[i], w.hi[i]);
            norm = std::max(norm, std::abs(w.tmp[i]) * w.e[i]);
            support += detail::admm::support_term(w.tmp[i], w.lo[i], w.hi[i]);
          }
          w.gu.setZero();
          w.gx.setZero();
          rows_apply_t(w, w.tmp, 1.0, w.gu, w.gx);
          if (k == 0) {  // x_0 is data: its part of the rows shifts the bounds
            if constexpr (W::ng > 0 && W::nx > 0) {
              Vec<W::ng> c0 = Vec<W::ng>::Zero();
              detail::gemm_add_blocked(c0, w.C, w.x);
              support -= c0.dot(w.tmp.template tail<W::ng>());
            }
          }
        },
        w_);
    if (norm <= detail::admm::kDivTol) return false;
    double sres = 0.0;
    const double res = dynamics_multipliers(sres);
    for_each_step(
        [&](int k, auto cur, auto) {
          auto& w = std::get<0>(cur);
          support -= w.b.dot(w.pi);
          if (k == 0) {
            using W = std::remove_cvref_t<decltype(w)>;
            if constexpr (W::nx > 0) {
              Vec<W::nx_next> a0 = Vec<W::nx_next>::Zero();
              detail::gemm_add_blocked(a0, w.A, w.x);
              support -= a0.dot(w.pi);
            }
          }
        },
        w_);
    const double eps = settings_.eps_prim_inf * norm;
    return support < -eps && res < eps;
  }

  // OSQP's certificate from the last primal increment dx: q'dx < 0, P dx ~ 0, rows * dx in the recession cone.
  bool dual_infeasible() noexcept {
    double norm = 0.0, qdx = 0.0, pdx = 0.0;
    for_each_stage(
        [&](int k, auto& w) {
          using W = std::remove_cvref_t<decltype(w)>;
          const Vec<W::nu> du = w.u - w.u_prev;
          Vec<W::nx> dxk = w.x - w.x_prev;
          if (k == 0) dxk.setZero();
          for (int i = 0; i < W::nu; ++i) norm = std::max(norm, std::abs(du[i]) * w.du[i]);
          for (int i = 0; i < W::nx; ++i) norm = std::max(norm, std::abs(dxk[i]) * w.dx[i]);
          qdx += w.r.dot(du) + w.q.dot(dxk);
          Vec<W::nu> pu = Vec<W::nu>::Zero();
          detail::gemm_add_blocked(pu, w.R, du);
          detail::gemm_add_blocked(pu, w.S, dxk);
          Vec<W::nx> pxk = Vec<W::nx>::Zero();
          detail::gemm_add_blocked(pxk, w.Q, dxk);
          detail::gemm_add_blocked(pxk, w.S.transpose(), du);
          for (int i = 0; i < W::nu; ++i) pdx = std::max(pdx, std::abs(pu[i]) / w.du[i]);
          if (k > 0)
            for (int i = 0; i < W::nx; ++i) pdx = std::max(pdx, std::abs(pxk[i]) / w.dx[i]);
          rows_apply(w, du, dxk, w.tmp);
        },
        w_);
    if (norm <= detail::admm::kDivTol) return false;
    const double eps = settings_.eps_dual_inf * norm;
    if (!(qdx < -c_ * eps) || !(pdx < c_ * eps)) return false;
    bool cone = true;
    for_each_stage(
        [&](int, const auto& w) {
          for (int i = 0; i < w.tmp.size(); ++i)
            cone = cone && detail::admm::in_recession_cone(w.tmp[i] / w.e[i], w.lo[i], w.hi[i], eps);
        },
        w_);
    return cone;
  }

  // ---- polish ----------------------------------------------------------------------------------------------

  // Stationarity residual of (u, x, y, pip) into (gu, gx), including the dynamics term G' pip.
  void polish_stationarity() noexcept {
    for_each_stage(
        [&](int, auto& w) {
          w.gu = w.r;
          detail::gemm_add_blocked(w.gu, w.R, w.u);
          detail::gemm_add_blocked(w.gu, w.S, w.x);
          w.gx = w.q;
          detail::gemm_add_blocked(w.gx, w.Q, w.x);
          detail::gemm_add_blocked(w.gx, w.S.transpose(), w.u);
          rows_apply_t(w, w.y, 1.0, w.gu, w.gx);
        },
        w_);
    for_each_step(
        [&](int, auto cur, auto nxt) {
          auto& w = std::get<0>(cur);
          auto& wn = std::get<0>(nxt);
          detail::gemm_add_blocked(w.gu, w.B.transpose(), w.pip);
          detail::gemm_add_blocked(w.gx, w.A.transpose(), w.pip);
          wn.gx -= w.pip;
        },
        w_);
  }

  // OSQP's polish: equality QP on the guessed active set, regularised by delta, then refined against the exact
  // system. Works on the iterate in place; restores the ADMM point unless the worse of its residuals improves.
  void polish(SolveInfo& info, detail::admm::Residuals& res) noexcept {
    const double delta = settings_.delta;
    for_each_stage(
        [&](int, auto& w) {
          for (int i = 0; i < w.z.size(); ++i) {
            w.act[i] = detail::admm::guess_active(w.kind[i], w.z[i], w.y[i], w.lo[i], w.hi[i]);
            w.target[i] = w.act[i] < 0 ? w.lo[i] : (w.act[i] > 0 ? w.hi[i] : 0.0);
            w.rho_p[i] = w.act[i] != 0 ? 1.0 / delta : 0.0;
          }
          // Keep the ADMM point for a possible rollback.
          w.x_prev = w.x;
          w.u_prev = w.u;
          w.z_prev = w.z;
          w.y_prev = w.y;
        },
        w_);
    // Active-set corrections, redone until the set settles (at most kPolishPasses solves): rows whose multiplier
    // comes out with the wrong sign leave the set (dependent active rows, such as a fixed input and a friction row
    // through it, split y arbitrarily), and rows the polished point breaks join it. The latter are rows active at
    // the optimum with a tiny multiplier that the ADMM point still leaves slack: along nearly flat cost directions
    // (force distributions weighted 1e-5 in the MPC) ADMM reaches the objective long before the point, and the
    // equality QP without such a row slides past its bound (N = 20, Np = 7: one friction row, by 3e-2).
    for (int pass = 0; pass < kPolishPasses; ++pass) {
      for_each_step([&](int, auto cur, auto) { std::get<0>(cur).bt = std::get<0>(cur).b; }, w_);
      ++info.factorizations;
      if (!factorize(fac_pol_, delta, true)) return restore_admm_point();
      // Regularised solve: (P + delta I + rows_a' rows_a / delta) x = -q + delta x_admm + rows_a' target / delta.
      // The proximal term is centred on the ADMM point: centred on 0 it pulls x toward the origin and the
      // polished point breaks rows that were guessed inactive.
      for_each_stage(
          [&](int, auto& w) {
            w.gu = w.r - delta * w.u_prev;
            w.gx = w.q - delta * w.x_prev;
            w.tmp = w.rho_p.cwiseProduct(w.target);
            rows_apply_t(w, w.tmp, -1.0, w.gu, w.gx);
          },
          w_);
      riccati_solve<true>(fac_pol_, x0_);
      for_each_stage(
          [&](int, auto& w) {
            w.x = w.xt;
            w.u = w.ut;
            w.pip = w.pi;
            rows_apply(w, w.u, w.x, w.cx);
            w.y = w.rho_p.cwiseProduct(w.cx - w.target);
          },
          w_);
      // Refinement: OSQP's polish_refine_iter steps, then more (up to kRefineGrowth times as many) while the exact
      // residual is above kRefineTol and still falling. Each step removes only delta / (lambda + delta) of the
      // regularisation's error along a direction of curvature lambda; nearly flat directions (the MPC's force
      // distributions, weighted 1e-5) need more than three steps.
      const int min_steps = settings_.polish_refine_iter;
      const int max_steps = kRefineGrowth * min_steps;
      double r_prev = kInf;
      for (int j = 0; j < max_steps; ++j) {
        polish_stationarity();  // (gu, gx) = current stationarity residual = -r1
        double r = 0.0;
        for_each_stage(
            [&](int k, auto& w) {
              rows_apply(w, w.u, w.x, w.cx);
              w.tmp = w.target - w.cx;  // r2 on active rows (rho_p = 0 elsewhere)
              r = std::max(r, detail::inf_norm(w.gu));
              if (k > 0) r = std::max(r, detail::inf_norm(w.gx));
              for (int i = 0; i < w.tmp.size(); ++i)
                if (w.act[i] != 0) r = std::max(r, std::abs(w.tmp[i]));
              w.cx = w.rho_p.cwiseProduct(w.tmp);
              rows_apply_t(w, w.cx, -1.0, w.gu, w.gx);
            },
            w_);
        if (j >= min_steps && (r <= kRefineTol || r > kRefineStall * r_prev)) break;
        r_prev = r;
        for_each_step(
            [&](int, auto cur, auto nxt) {
              auto& w = std::get<0>(cur);
              const auto& wn = std::get<0>(nxt);
              w.bt = w.b - wn.x;
              detail::gemm_add_blocked(w.bt, w.A, w.x);
              detail::gemm_add_blocked(w.bt, w.B, w.u);
            },
            w_);
        riccati_solve<true>(fac_pol_, Vec<nx0>::Zero().eval());
        for_each_stage(
            [&](int k, auto& w) {
              if (k > 0) w.x += w.xt;
              w.u += w.ut;
              w.pip += w.pi;
              rows_apply(w, w.ut, w.xt, w.cx);
              w.y += w.rho_p.cwiseProduct(w.cx - w.tmp);
            },
            w_);
      }
      bool changed = false;
      for_each_stage(
          [&](int, auto& w) {
            rows_apply(w, w.u, w.x, w.cx);
            for (int i = 0; i < w.y.size(); ++i) {
              if (w.kind[i] != detail::admm::RowKind::kEq && w.act[i] * w.y[i] < 0.0) {
                w.act[i] = 0;
                w.rho_p[i] = w.target[i] = 0.0;
                changed = true;
              } else if (w.act[i] == 0 && w.kind[i] != detail::admm::RowKind::kLoose) {
                const int side = detail::admm::violated_side(w.cx[i], w.lo[i], w.hi[i]);
                if (side != 0) {
                  w.act[i] = side;
                  w.target[i] = side < 0 ? w.lo[i] : w.hi[i];
                  w.rho_p[i] = 1.0 / delta;
                  changed = true;
                }
              }
            }
          },
          w_);
      if (!changed) break;
    }
    for_each_step([&](int, auto cur, auto) { std::get<0>(cur).bt = std::get<0>(cur).b; }, w_);
    // Candidate point: z the projection of the rows, y with the sign of its active side.
    bool finite = true;
    for_each_stage(
        [&](int, auto& w) {
          rows_apply(w, w.u, w.x, w.cx);
          for (int i = 0; i < w.z.size(); ++i) {
            w.z[i] = std::clamp(w.cx[i], w.lo[i], w.hi[i]);
            if (w.act[i] == 0) w.y[i] = 0.0;
            else if (w.kind[i] != detail::admm::RowKind::kEq) w.y[i] = w.act[i] < 0 ? std::min(w.y[i], 0.0) : std::max(w.y[i], 0.0);
          }
          finite = finite && legqp::all_finite(w.x) && legqp::all_finite(w.u) && legqp::all_finite(w.y);
        },
        w_);
    const detail::admm::Residuals pr = residuals();
    const bool better = finite && detail::admm::polish_better(pr, res);
    if (better) {
      res = pr;
      polished_ = true;
    } else {
      restore_admm_point();
    }
  }

  void restore_admm_point() noexcept {
    for_each_stage(
        [&](int, auto& w) {
          w.x = w.x_prev;
          w.u = w.u_prev;
          w.z = w.z_prev;
          w.y = w.y_prev;
        },
        w_);
    for_each_step([&](int, auto cur, auto) { std::get<0>(cur).bt = std::get<0>(cur).b; }, w_);
  }

  // ---- output -----------------------------------------------------------------------------------------------

  void write_solution(Solution& sol) noexcept {
    residuals();  // gradient and pi of the final point
    for_each_stage(
        [&](int k, const auto& w, auto& ss) {
          using W = std::remove_cvref_t<decltype(w)>;
          constexpr int nbu = W::nbu, nbx = W::nbx;
          ss.u = w.du.cwiseProduct(w.u);
          ss.x = w.dx.cwiseProduct(w.x);
          if (k == 0) {
            if constexpr (nx0 > 0) ss.x = x0_;
          }
          for (int i = 0; i < W::m; ++i) {
            const double yi = w.e[i] * w.y[i] / c_;
            const double up = std::max(yi, 0.0), lw = std::max(-yi, 0.0);
            if (i < nbu) {
              ss.lam_ubu[i] = up;
              ss.lam_lbu[i] = lw;
            } else if (i < nbu + nbx) {
              ss.lam_ubx[i - nbu] = up;
              ss.lam_lbx[i - nbu] = lw;
            } else {
              ss.lam_ug[i - nbu - nbx] = up;
              ss.lam_lg[i - nbu - nbx] = lw;
            }
          }
        },
        w_, sol.stages);
    for_each_step(
        [&](int, auto cur, auto nxt) {
          const auto& w = std::get<0>(cur);
          auto& ss = std::get<1>(cur);
          const auto& wn = std::get<0>(nxt);
          ss.pi = w.pi.cwiseQuotient(wn.dx) / c_;
        },
        w_, sol.stages);
  }

  Work w_{};
  Factors fac_{};
  Factors fac_pol_{};
  Vec<nx0> x0_ = Vec<nx0>::Zero();
  double c_ = 1.0;
};

/// OcpAdmm takes stage-wise problems (sparse or partially condensed).
template <>
struct solver_traits<OcpAdmm> {
  static constexpr bool accepts_ocp = true;
  static constexpr bool accepts_dense = false;
};

}  // namespace legqp
