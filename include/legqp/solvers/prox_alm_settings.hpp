#pragma once
/// \file prox_alm_settings.hpp
/// \brief Settings of ProxAlm (the ProxQP-class solver, solvers/dense/prox_alm.hpp) and its Newton-system backend.

namespace legqp {

/// \brief Newton-system factorisation of ProxAlm (ProxQP's dense_backend_choice).
enum class ProxAlmBackend {
  kAutomatic,   ///< primal Cholesky while neq + active rows <= nv, else primal-dual (ProxQP: Automatic)
  kPrimalDual,  ///< quasi-definite LDL' of [[H + rho I, A', C_act'], [A, -mu_eq I, 0], [C_act, 0, -mu_in I]]
  kPrimal,      ///< Cholesky of H + rho I + A'A/mu_eq + C_act'C_act/mu_in (falls back to primal-dual if it fails)
};

/// \brief Settings of ProxAlm. Defaults are ProxQP's (proxsuite `settings.hpp`, solver-notes §4.3).
struct ProxAlmSettings {
  double eps_abs = 1e-5;              ///< absolute tolerance on primal and dual residuals (ProxQP eps_abs 1e-5)
  double eps_rel = 0.0;               ///< relative tolerance (ProxQP eps_rel 0)
  int max_iter = 10000;               ///< outer iterations (ProxQP max_iter 10000)
  int max_iter_in = 1500;             ///< Newton iterations per inner solve (ProxQP max_iter_in 1500)
  int safe_guard = 10000;             ///< total Newton iterations after which multipliers are always accepted (ProxQP 1e4)
  double rho = 1e-6;                  ///< primal proximal weight (ProxQP default_rho 1e-6)
  double mu_eq = 1e-3;                ///< initial dual proximal weight of the equalities (ProxQP default_mu_eq 1e-3)
  double mu_in = 1e-1;                ///< initial dual proximal weight of the inequalities (ProxQP default_mu_in 1e-1)
  double mu_min_eq = 1e-9;            ///< smallest mu_eq (ProxQP mu_min_eq 1e-9)
  double mu_min_in = 1e-8;            ///< smallest mu_in (ProxQP mu_min_in 1e-8)
  double mu_update_factor = 0.1;      ///< mu <- factor * mu on a BCL rejection (ProxQP 0.1)
  double alpha_bcl = 0.1;             ///< BCL exponent alpha (ProxQP 0.1)
  double beta_bcl = 0.9;              ///< BCL exponent beta (ProxQP 0.9)
  double cold_reset_mu_eq = 1.0 / 1.1;  ///< mu_eq after a cold restart (ProxQP 1/1.1)
  double cold_reset_mu_in = 1.0 / 1.1;  ///< mu_in after a cold restart (ProxQP 1/1.1)
  double eps_in_min = 1e-9;           ///< smallest inner tolerance; ProxQP uses min(eps_abs, 1e-9), applied in solve()
  int nb_iterative_refinement = 10;   ///< refinement steps on each Newton system (ProxQP 10)
  double eps_refact = 1e-6;           ///< relative refinement target of a Newton solve (ProxQP eps_refact 1e-6)
  double eps_primal_inf = 1e-4;       ///< primal infeasibility tolerance (ProxQP 1e-4)
  double eps_dual_inf = 1e-4;         ///< dual infeasibility tolerance (ProxQP 1e-4)
  /// legqp, not ProxQP: the stopping test also requires complementarity, max |z_i (bound_i - v_i)| <= eps_abs +
  /// eps_rel * scale over the rows and bounds with a nonzero multiplier. Without it the test accepts points whose
  /// multipliers sit on inactive rows (ProxQP's default "solved" at complementarity residuals up to 18).
  bool check_complementarity = true;
  bool check_duality_gap = false;     ///< also require a small duality gap (ProxQP false; see docs: true is safer)
  double eps_duality_gap_abs = 1e-4;  ///< (ProxQP 1e-4)
  double eps_duality_gap_rel = 0.0;   ///< (ProxQP 0)
  double time_budget_s = 0.0;         ///< wall-time budget of one solve, 0 = none (ProxQP has none, proxsuite#226)
  ProxAlmBackend backend = ProxAlmBackend::kAutomatic;  ///< (ProxQP dense_backend_choice Automatic)
  /// legqp's status contract: kSolved only when all four KKT residuals of the problem are within this. When
  /// ProxQP's own test passes short of it the outer loop goes on for up to 10 more rounds, then returns the
  /// point as kSolvedInaccurate.
  double kkt_tol = 1e-6;
  /// Ruiz equilibration rounds (ProxQP preconditioner_max_iter 10; 0: the data as given), applied only when the
  /// KKT matrix's column or row norms span more than `scaling_spread` (0: always; ProxQP always scales). The
  /// contract is still checked on the problem as posed.
  int scaling_rounds = 10;
  double scaling_spread = 1e3;  ///< see scaling_rounds
};

}  // namespace legqp
