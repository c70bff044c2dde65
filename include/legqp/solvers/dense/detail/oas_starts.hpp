#pragma once
/// \file oas_starts.hpp
/// \brief OnlineActiveSet's starts of the homotopy path: a working set and point (cold, from the previous solve with
/// new matrices, or from a given point), their factors, and the auxiliary QP for which that point is optimal.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "legqp/core/numeric.hpp"
#include "legqp/core/status.hpp"
#include "legqp/solvers/dense/detail/oas_factor.hpp"
#include "legqp/solvers/dense/detail/oas_parts.hpp"
#include "legqp/solvers/dense/detail/oas_working_set.hpp"

namespace legqp::detail::oas {

/// Auxiliary QP around (x, lam, W): gradient and bounds constructed so that this point is optimal. With `ramp`
/// (qpOASES's ramping) the point is made strictly complementary: active multipliers and inactive slacks at least
/// a ramp value growing from initial_ramping to final_ramping over the items, so the path does not start degenerate.
template <class Settings, class Cache, int NV, int NM>
void make_auxiliary_data(const Settings& s, const Cache& problem, const WorkingSet<NV, NM>& ws, Iterate<NV>& iterate,
                         const Factors<NV>& factor, Path<NV, NM>& path, BigVec<NM>& rows_x, bool ramp) noexcept {
  const int m = problem.m;
  auto ramp_of = [&](int i) {
    return s.initial_ramping + (s.final_ramping - s.initial_ramping) * double(i) / double(std::max(1, m - 1));
  };
  if (ramp) {
    for (int j = 0; j < ws.size; ++j) {
      const int i = ws.active[j];
      if (ws.status[i] == kUpper) iterate.lam[j] = std::max(iterate.lam[j], ramp_of(i));
      if (ws.status[i] == kLower) iterate.lam[j] = std::min(iterate.lam[j], -ramp_of(i));
    }
  }
  factor.hess_mul(problem, iterate.x, path.g);
  path.g = -path.g;
  for (int j = 0; j < ws.size; ++j) problem.row_axpy(ws.active[j], -iterate.lam[j], path.g);
  problem.all_rows(iterate.x, rows_x);
  for (int i = 0; i < m; ++i) {
    const double v = rows_x[i];
    const int st = ws.status[i];
    if (st == kFixed) {
      path.lower[i] = path.upper[i] = v;
    } else if (st == kLower) {
      path.lower[i] = v;
      path.upper[i] = std::max(path.upper_target[i], v);
    } else if (st == kUpper) {
      path.upper[i] = v;
      path.lower[i] = std::min(path.lower_target[i], v);
    } else if (path.equality_type[i]) {
      path.lower[i] = path.upper[i] = v;  // a dependent equality left out of W: it moves with the data
    } else {
      const double r = ramp ? ramp_of(i) : 0.0;
      path.lower[i] = std::min(path.lower_target[i], v - r);
      path.upper[i] = std::max(path.upper_target[i], v + r);
    }
  }
}

/// Cold start (qpOASES's solveInitialQP): x = 0 (x = lb on the bounds started at their lower side), zero
/// multipliers, W of the equality-type items.
template <class Settings, class Cache, class Problem, int NV, int NM>
Status start_cold(const Settings& s, const Cache& problem, const Problem& qp, WorkingSet<NV, NM>& ws,
                  Iterate<NV>& iterate, Factors<NV>& factor, Path<NV, NM>& path, BigVec<NM>& rows_x) noexcept {
  const int n = problem.n, m = problem.m;
  factor.eps_reg = 0.0;
  factor.hessian_norm = problem.H.norm();
  iterate.x.setZero();
  int count = 0;
  for (int i = 0; i < m; ++i) {
    ws.status[i] = kInactive;
    if (path.equality_type[i] && count < n) {
      ws.status[i] = kFixed;
      ws.active[count] = i;
      iterate.lam[count++] = 0.0;
    }
  }
  if (s.initial_status_bounds == Settings::InitialStatus::kLower) {
    for (int j = 0; j < n; ++j) {
      const int i = problem.neq + problem.nin + j;
      if (ws.status[i] == kInactive && finite_lower(qp.lb[j]) && count < n) {
        ws.status[i] = kLower;
        iterate.x[j] = qp.lb[j];
        ws.active[count] = i;
        iterate.lam[count++] = 0.0;
      }
    }
  }
  const Status st = build(s, problem, ws, iterate, factor, count);
  if (st != Status::kSolved) return st;
  make_auxiliary_data(s, problem, ws, iterate, factor, path, rows_x, s.enable_ramping);
  return Status::kSolved;
}

/// Previous solution and working set, new matrices (qpOASES SQProblem hot start).
template <class Settings, class Cache, int NV, int NM>
Status start_from_previous(const Settings& s, const Cache& problem, WorkingSet<NV, NM>& ws, Iterate<NV>& iterate,
                           Factors<NV>& factor, Path<NV, NM>& path, BigVec<NM>& rows_x) noexcept {
  const int n = problem.n, m = problem.m;
  factor.eps_reg = 0.0;
  factor.hessian_norm = problem.H.norm();
  const int count = ws.size;
  for (int i = 0; i < m; ++i) {
    if (ws.status[i] == kFixed && !path.equality_type[i]) ws.status[i] = kInactive;
    if (path.equality_type[i] && ws.status[i] != kFixed && ws.status[i] != kInactive) ws.status[i] = kFixed;
  }
  // Rebuild the list from the statuses (keeps the previous order, adds new equality-type items).
  int c = 0;
  for (int j = 0; j < count; ++j)
    if (ws.status[ws.active[j]] != kInactive) {
      iterate.lam[c] = iterate.lam[j];
      ws.active[c++] = ws.active[j];
    }
  for (int i = 0; i < m && c < n; ++i)
    if (path.equality_type[i] && ws.status[i] == kInactive) {
      ws.status[i] = kFixed;
      ws.active[c] = i;
      iterate.lam[c++] = 0.0;
    }
  for (int i = 0; i < m; ++i) {
    bool listed = false;
    for (int j = 0; j < c && !listed; ++j) listed = ws.active[j] == i;
    if (!listed) ws.status[i] = kInactive;
  }
  const Status st = build(s, problem, ws, iterate, factor, c);
  if (st != Status::kSolved) return st;
  ws.clip_multipliers(iterate.lam);
  make_auxiliary_data(s, problem, ws, iterate, factor, path, rows_x, false);
  return Status::kSolved;
}

/// A given primal(-dual) point: W from the nonzero multipliers (and equality-type items).
template <class Settings, class Cache, class Solution, int NV, int NM>
Status start_from_solution(const Settings& s, const Cache& problem, const Solution& sol, bool with_duals,
                           WorkingSet<NV, NM>& ws, Iterate<NV>& iterate, Factors<NV>& factor, Path<NV, NM>& path,
                           BigVec<NM>& rows_x) noexcept {
  const int n = problem.n, m = problem.m, neq = problem.neq, nin = problem.nin;
  factor.eps_reg = 0.0;
  factor.hessian_norm = problem.H.norm();
  iterate.x = sol.x;
  int count = 0;
  for (int i = 0; i < m && count < n; ++i) {
    double lu = 0.0, ll = 0.0;
    if (i < neq) {
      lu = sol.y[i];
    } else if (i < neq + nin) {
      lu = sol.lam_ug[i - neq];
      ll = sol.lam_lg[i - neq];
    } else {
      lu = sol.lam_ub[i - neq - nin];
      ll = sol.lam_lb[i - neq - nin];
    }
    if (!with_duals) lu = ll = 0.0;
    ws.status[i] = kInactive;
    if (path.equality_type[i]) {
      ws.status[i] = kFixed;
      ws.active[count] = i;
      iterate.lam[count++] = i < neq ? lu : lu - ll;
    } else if (lu > 0.0) {
      ws.status[i] = kUpper;
      ws.active[count] = i;
      iterate.lam[count++] = lu;
    } else if (ll > 0.0) {
      ws.status[i] = kLower;
      ws.active[count] = i;
      iterate.lam[count++] = -ll;
    }
  }
  const Status st = build(s, problem, ws, iterate, factor, count);
  if (st != Status::kSolved) return st;
  make_auxiliary_data(s, problem, ws, iterate, factor, path, rows_x, false);
  return Status::kSolved;
}

}  // namespace legqp::detail::oas
