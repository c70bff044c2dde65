#pragma once
/// \file oas_kkt.hpp
/// \brief OnlineActiveSet's linear algebra of one working set: the KKT system of the equality-constrained QP on W,
/// solved with the TQ and R factors (range-space part from T, null-space part from R), with iterative refinement.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "legqp/core/storage.hpp"
#include "legqp/solvers/dense/detail/oas_factor.hpp"

namespace legqp::detail::oas {

/// \brief Scratch of the KKT solves and their refinement.
template <int NV>
struct KktSolver {
  BigVec<NV> y_coord;  ///< Y-coordinates of the range-space step (T^{-1} rb, at Q's column order)
  BigVec<NV> x_range;  ///< range-space step Y T^{-1} rb
  BigVec<NV> grad;     ///< (H + eps I) dx + rg, the gradient the multipliers balance
  BigVec<NV> coord;    ///< Q' coordinates: null-space step (head), multiplier right-hand side (tail)
  BigVec<NV> res_g;    ///< stationarity residual of a refinement step
  BigVec<NV> res_b;    ///< working-set row residual of a refinement step
  BigVec<NV> corr_x;   ///< refinement correction of dx
  BigVec<NV> corr_l;   ///< refinement correction of the multipliers

  /// Sizes every member (the only allocation).
  void allocate_for(int n) {
    for (auto* v : {&y_coord, &x_range, &grad, &coord, &res_g, &res_b, &corr_x, &corr_l}) allocate(*v, n);
  }

  /// Solves (H + eps I) dx + G_W' dl = -rg, G_W dx = rb (W = working set), with `refine` refinement steps that stop
  /// below the relative residual `eps_iter_ref`.
  template <class Cache, class WS>
  void solve(const Cache& problem, const WS& ws, const Factors<NV>& factor, const BigVec<NV>& rg,
             const BigVec<NV>& rb, BigVec<NV>& dxo, BigVec<NV>& dlo, int refine, double eps_iter_ref) noexcept {
    solve_once(problem, ws, factor, rg, rb, dxo, dlo);
    for (int it = 0; it < refine; ++it) {
      // Residuals into res_g (stationarity, sign of rg) and res_b (working-set rows).
      factor.hess_mul(problem, dxo, res_g);
      res_g += rg;
      for (int j = 0; j < ws.size; ++j) problem.row_axpy(ws.active[j], dlo[j], res_g);
      double res = res_g.template lpNorm<Eigen::Infinity>();
      for (int j = 0; j < ws.size; ++j) {
        res_b[j] = rb[j] - problem.row_dot(ws.active[j], dxo);
        res = std::max(res, std::abs(res_b[j]));
      }
      if (!(res > eps_iter_ref * (1.0 + dxo.template lpNorm<Eigen::Infinity>()))) break;
      solve_once(problem, ws, factor, res_g, res_b, corr_x, corr_l);
      dxo += corr_x;
      dlo.head(ws.size) += corr_l.head(ws.size);
    }
  }

  /// One solve of the system above, without refinement.
  template <class Cache, class WS>
  void solve_once(const Cache& problem, const WS& ws, const Factors<NV>& factor, const BigVec<NV>& rg,
                  const BigVec<NV>& rb, BigVec<NV>& dxo, BigVec<NV>& dlo) noexcept {
    const int n = problem.n, k = ws.size, nz = factor.null_dim;
    const auto& Q = factor.Q;
    const auto& T = factor.T;
    y_coord.setZero();
    if (k > 0) {
      auto dy = dlo.head(k);
      dy = rb.head(k);
      T.topLeftCorner(k, k).template triangularView<Eigen::Lower>().solveInPlace(dy);
      for (int j = 0; j < k; ++j) y_coord[n - 1 - j] = dy[j];
      x_range.noalias() = Q.rightCols(k) * y_coord.tail(k);
    } else {
      x_range.setZero();
    }
    if (nz > 0) {
      factor.hess_mul(problem, x_range, grad);
      grad += rg;
      coord.head(nz).noalias() = -Q.leftCols(nz).transpose() * grad;
      const auto Rb = factor.R.topLeftCorner(nz, nz);
      Rb.template triangularView<Eigen::Upper>().transpose().solveInPlace(coord.head(nz));
      Rb.template triangularView<Eigen::Upper>().solveInPlace(coord.head(nz));
      dxo = x_range;
      dxo.noalias() += Q.leftCols(nz) * coord.head(nz);
    } else {
      dxo = x_range;
    }
    if (k > 0) {
      factor.hess_mul(problem, dxo, grad);
      grad += rg;
      coord.tail(k).noalias() = -Q.rightCols(k).transpose() * grad;
      for (int j = 0; j < k; ++j) dlo[j] = coord[n - 1 - j];
      T.topLeftCorner(k, k).template triangularView<Eigen::Lower>().transpose().solveInPlace(dlo.head(k));
    }
  }
};

}  // namespace legqp::detail::oas
