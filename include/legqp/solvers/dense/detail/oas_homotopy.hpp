#pragma once
/// \file oas_homotopy.hpp
/// \brief OnlineActiveSet's pieces of one homotopy step: the step for the remaining data change on the current
/// working set, the ratio test that finds where it first blocks, the drift correction, and the final gross
/// feasibility test.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "legqp/core/numeric.hpp"
#include "legqp/solvers/dense/detail/oas_factor.hpp"
#include "legqp/solvers/dense/detail/oas_kkt.hpp"
#include "legqp/solvers/dense/detail/oas_parts.hpp"

namespace legqp::detail::oas {

/// The first blocking point of a step: its length t in [0, 1], and what blocks there (none: index < 0).
struct Blocking {
  double t = 1.0;     ///< step length to the blocking point (1: the target is reached)
  int index = -1;     ///< blocking item (primal) or working-set position (dual); -1 when nothing blocks
  int side = 0;       ///< kLower or kUpper: the side a primal-blocking item reaches
  bool dual = false;  ///< an active multiplier reaches zero (it leaves W) rather than an item becoming binding
};

/// The step (dx, dlam) for the remaining data change on the current W, and the rows at x and dx; false when it
/// is not finite.
template <class Settings, class Cache, int NV, int NM>
bool compute_step(const Settings& s, const Cache& problem, const WorkingSet<NV, NM>& ws, const Iterate<NV>& iterate,
                  const Factors<NV>& factor, const Path<NV, NM>& path, Step<NV, NM>& step,
                  KktSolver<NV>& kkt) noexcept {
  // Remaining data change.
  step.dg = path.g_target - path.g;
  for (int j = 0; j < ws.size; ++j)
    step.db[j] = ws.active_value(j, path.lower_target, path.upper_target) - ws.active_value(j, path.lower, path.upper);
  kkt.solve(problem, ws, factor, step.dg, step.db, step.dx, step.dlam, s.num_refinement_steps, s.eps_iter_ref);
  if (!legqp::all_finite(step.dx) || !legqp::all_finite(step.dlam.head(ws.size))) return false;
  problem.all_rows(iterate.x, step.rows_x);
  problem.all_rows(step.dx, step.rows_dx);
  return true;
}

/// Ratio tests of the step: the first inactive item that becomes binding (primal) or active multiplier that
/// reaches zero (dual) on [0, 1].
template <class Settings, class Cache, int NV, int NM>
[[nodiscard]] Blocking ratio_test(const Settings& s, const Cache& problem, const WorkingSet<NV, NM>& ws,
                                  const Iterate<NV>& iterate, const Path<NV, NM>& path,
                                  const Step<NV, NM>& step) noexcept {
  Blocking b;
  const auto& lc = path.lower;
  const auto& uc = path.upper;
  const auto& lt = path.lower_target;
  const auto& ut = path.upper_target;
  const double dxn = step.dx.template lpNorm<Eigen::Infinity>();
  for (int i = 0; i < problem.m; ++i) {
    if (ws.status[i] != kInactive) continue;
    const double tol = s.eps_den * (1.0 + problem.row_norm[i] * dxn);
    if (std::isfinite(lt[i])) {
      const double rate = step.rows_dx[i] - (lt[i] - lc[i]);
      if (rate < -tol) {
        const double t = std::max(step.rows_x[i] - lc[i], 0.0) / -rate;
        if (t < b.t) {
          b.t = t;
          b.index = i;
          b.side = kLower;
          b.dual = false;
        }
      }
    }
    if (std::isfinite(ut[i])) {
      const double rate = (ut[i] - uc[i]) - step.rows_dx[i];
      if (rate < -tol) {
        const double t = std::max(uc[i] - step.rows_x[i], 0.0) / -rate;
        if (t < b.t) {
          b.t = t;
          b.index = i;
          b.side = kUpper;
          b.dual = false;
        }
      }
    }
  }
  const int k = ws.size;
  const auto& lam = iterate.lam;
  const auto& dlam = step.dlam;
  const double dln = k > 0 ? dlam.head(k).template lpNorm<Eigen::Infinity>() : 0.0;
  for (int j = 0; j < k; ++j) {
    const int i = ws.active[j];
    const double tol = s.eps_den * (1.0 + dln);
    double t = kInf;
    if (ws.status[i] == kUpper && dlam[j] < -tol) t = std::max(lam[j], 0.0) / -dlam[j];
    if (ws.status[i] == kLower && dlam[j] > tol) t = std::max(-lam[j], 0.0) / dlam[j];
    if (t < b.t) {
      b.t = t;
      b.index = j;
      b.dual = true;
    }
  }
  return b;
}

/// Recomputes x and the multipliers from the current data and W (drift correction); `db` is scratch.
template <class Settings, class Cache, int NV, int NM>
void drift_correction(const Settings& s, const Cache& problem, const WorkingSet<NV, NM>& ws, Iterate<NV>& iterate,
                      const Factors<NV>& factor, const Path<NV, NM>& path, BigVec<NV>& db,
                      KktSolver<NV>& kkt) noexcept {
  for (int j = 0; j < ws.size; ++j) db[j] = ws.active_value(j, path.lower, path.upper);
  kkt.solve(problem, ws, factor, path.g, db, iterate.x, iterate.lam, s.num_refinement_steps, s.eps_iter_ref);
  ws.clip_multipliers(iterate.lam);
}

/// True when x satisfies every finite bound of the real problem to 1e-6 relative (a gross-error test only);
/// `rows_x` is scratch.
template <class Cache, class Problem, class VX, class VM>
bool primal_feasible(const Cache& problem, const Problem& qp, const VX& x, VM& rows_x) noexcept {
  problem.all_rows(x, rows_x);
  for (int i = 0; i < problem.m; ++i) {
    double l, u;
    problem.item_bounds(qp, i, l, u);
    if (finite_lower(l) && rows_x[i] < l - 1e-6 * std::max(1.0, std::abs(l))) return false;
    if (finite_upper(u) && rows_x[i] > u + 1e-6 * std::max(1.0, std::abs(u))) return false;
  }
  return true;
}

}  // namespace legqp::detail::oas
