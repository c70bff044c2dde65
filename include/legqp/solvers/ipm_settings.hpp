#pragma once
/// \file ipm_settings.hpp
/// \brief Settings of the primal-dual interior-point solvers (RiccatiIpm, DenseIpm), with HPIPM's four modes.

#include "legqp/qp/kkt.hpp"
#include <string_view>

namespace legqp {

/// \brief HPIPM's solver modes. legqp keeps their meaning (speed first ... robustness first).
enum class IpmMode { kSpeedAbs, kSpeed, kBalance, kRobust };

/// Name used by the CLI and benchmarks ("speed_abs", "speed", "balance", "robust").
constexpr std::string_view to_string(IpmMode m) noexcept {
  switch (m) {
    case IpmMode::kSpeedAbs: return "speed_abs";
    case IpmMode::kSpeed: return "speed";
    case IpmMode::kBalance: return "balance";
    case IpmMode::kRobust: return "robust";
  }
  return "unknown";
}

/// Parses a mode name; false if unknown.
constexpr bool parse_ipm_mode(std::string_view s, IpmMode& out) noexcept {
  for (IpmMode m : {IpmMode::kSpeedAbs, IpmMode::kSpeed, IpmMode::kBalance, IpmMode::kRobust})
    if (to_string(m) == s) {
      out = m;
      return true;
    }
  return false;
}

/// \brief Interior-point settings. `for_mode` gives HPIPM's defaults of each mode (hpipm-notes.md §2);
/// fields may then be changed one by one.
struct IpmSettings {
  IpmMode mode = IpmMode::kSpeed;
  int max_iter = 15;            ///< HPIPM iter_max: 15 speed_abs / speed, 30 balance, 100 robust
  double mu0 = 10.0;            ///< initial barrier scale (HPIPM: 1e1, robust 1e2)
  double alpha_min = 1e-12;     ///< stop when a step shrinks below this
  double tol_stat = 1e-6;       ///< stationarity tolerance (HPIPM res_g_max)
  double tol_eq = 1e-8;         ///< dynamics / equality tolerance (res_b_max)
  double tol_ineq = 1e-8;       ///< inequality tolerance (res_d_max)
  double tol_comp = 1e-8;       ///< complementarity tolerance (res_m_max)
  bool abs_form = false;        ///< HPIPM's absolute formulation (speed_abs): Newton system with data right-hand side
  bool split_step = true;       ///< separate primal and dual step lengths (speed_abs, speed)
  bool cond_pred_corr = true;   ///< conditional Mehrotra corrector
  int itref_corr_max = 0;       ///< iterative-refinement steps on the corrector (balance 2, robust 8)
  double reg_prim = 1e-15;      ///< primal regularisation added to every Hessian block
  double time_budget_s = 0.0;   ///< wall-time budget of one solve, 0 = none
  double warm_floor = 1e-9;     ///< primal-dual warm start keeps slacks and multipliers >= this (HPIPM lam0_min, t0_min)
  /// DenseIpm only: Ruiz equilibration rounds on the dense problem before the solve (0: the data as given).
  /// Convergence is still tested on the residuals of the problem as posed. RiccatiIpm does not scale.
  int scaling_rounds = 10;
  /// DenseIpm only: equilibrate only when the KKT matrix's nonzero column (or row) norms span more than this
  /// factor (0: always). On well-scaled problems the Ruiz rounds cost more than they give (docs/status.md).
  double scaling_spread = 1e3;

  /// The status contract's tolerances (docs/status.md): the four residual tolerances, as given.
  [[nodiscard]] constexpr KktTolerance kkt_tolerance() const noexcept {
    return {tol_stat, tol_eq, tol_ineq, tol_comp};
  }

  /// HPIPM's defaults for a mode.
  static constexpr IpmSettings for_mode(IpmMode m) noexcept {
    IpmSettings s;
    s.mode = m;
    switch (m) {
      case IpmMode::kSpeedAbs:
        s.max_iter = 15;
        s.abs_form = true;
        s.split_step = true;
        break;
      case IpmMode::kSpeed:
        s.max_iter = 15;
        s.split_step = true;
        break;
      case IpmMode::kBalance:
        s.max_iter = 30;
        s.split_step = false;
        s.itref_corr_max = 2;
        break;
      case IpmMode::kRobust:
        s.max_iter = 100;
        s.mu0 = 100.0;
        s.split_step = false;
        s.itref_corr_max = 8;
        break;
    }
    return s;
  }
};

}  // namespace legqp
