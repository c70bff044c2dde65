#pragma once
/// \file admm_settings.hpp
/// \brief Settings of the ADMM solvers (OcpAdmm, DenseAdmm), with OSQP's defaults (solver-notes.md §1.3).

namespace legqp {

/// \brief ADMM settings. Every default is OSQP's (v1.x CPU build) unless said otherwise.
///
/// The CLI's `--tol` sets `eps_abs`, `eps_rel` and `kkt_tol`, `--polish` sets `polish`.
struct AdmmSettings {
  double rho = 0.1;                    ///< initial step rho of the inequality rows (OSQP 0.1)
  double sigma = 1e-6;                 ///< primal proximal weight (OSQP 1e-6)
  double alpha = 1.6;                  ///< over-relaxation, in (0, 2) (OSQP 1.6)
  double eps_abs = 1e-3;               ///< absolute tolerance of the primal and dual residuals (OSQP 1e-3)
  double eps_rel = 1e-3;               ///< relative tolerance (OSQP 1e-3)
  double eps_prim_inf = 1e-4;          ///< primal-infeasibility certificate tolerance (OSQP 1e-4)
  double eps_dual_inf = 1e-4;          ///< dual-infeasibility certificate tolerance (OSQP 1e-4)
  int max_iter = 4000;                 ///< iteration limit (OSQP 4000)
  int check_termination = 25;          ///< residuals and certificates are evaluated every this many iterations (OSQP 25)
  bool check_dualgap = true;           ///< solved also needs |x'Px + q'x + SC(y)| <= eps_abs + eps_rel max(|x'Px|,
                                       ///< |q'x|, |SC(y)|) (OSQP 1.x on, solver-notes.md §1.2); both ADMMs
  bool adaptive_rho = true;            ///< rescale rho from the residual ratio (OSQP on)
  int adaptive_rho_interval = 50;      ///< iterations between rho updates (OSQP v1.x fixed-interval mode: 50)
  double adaptive_rho_tolerance = 5.0; ///< a new rho is taken only if it differs by this factor (OSQP 5)
  double rho_min = 1e-6;               ///< lower clip of rho, also the rho of rows without bounds (OSQP 1e-6)
  double rho_max = 1e6;                ///< upper clip of rho (OSQP 1e6)
  double rho_eq_scale = 1e3;           ///< equality rows (l == u up to 1e-4 after scaling) use this times rho (OSQP 1e3)
  int scaling = 10;                    ///< modified Ruiz equilibration passes, 0 = none (OSQP 10)
  bool polish = false;                 ///< solve the equality QP of the guessed active set after convergence (OSQP off;
                                       ///< acados' OSQP interface turns it on). legqp's polish allocates nothing.
  int polish_refine_iter = 3;          ///< iterative-refinement steps of the polish against the unregularised KKT (OSQP 3);
                                       ///< the polish goes on (up to 10x as many) while the residual still falls
  double delta = 1e-6;                 ///< regularisation of the polish KKT system (OSQP 1e-6)
  double time_budget_s = 0.0;          ///< wall-time budget of one solve, 0 = none (OSQP: time_limit disabled)
  /// legqp's status contract, not OSQP's: kSolved only when all four KKT residuals of the problem are within
  /// this; a point that meets eps_abs / eps_rel but not this is kSolvedInaccurate (at OSQP's 1e-3 tolerances
  /// without polish, most are).
  double kkt_tol = 1e-6;
};

}  // namespace legqp
