// Registry entries of the solvers over OcpQp, instantiated for every compiled horizon (see solver_registry.hpp).
#include "legqp/solvers/admm_settings.hpp"
#include "legqp/solvers/ipm_settings.hpp"
#include "legqp/solvers/ocp/ocp_admm.hpp"
#include "legqp/solvers/ocp/riccati_ipm.hpp"
#include "solver_registry.hpp"

namespace legqp::tools {

template <>
struct OptionFields<IpmSettings> {  // --tol: all four of HPIPM's residual tolerances
  static constexpr std::array tol{&IpmSettings::tol_stat, &IpmSettings::tol_eq, &IpmSettings::tol_ineq,
                                  &IpmSettings::tol_comp};
  static constexpr auto max_iter = &IpmSettings::max_iter;
};

template <>
struct OptionFields<AdmmSettings> {  // --tol: OSQP's eps_abs and eps_rel
  static constexpr std::array tol{&AdmmSettings::eps_abs, &AdmmSettings::eps_rel};
  static constexpr auto max_iter = &AdmmSettings::max_iter;
  static constexpr auto polish = &AdmmSettings::polish;
};

void add_ocp_solvers(std::vector<SolverEntry>& out) {
  for (IpmMode m : {IpmMode::kSpeedAbs, IpmMode::kSpeed, IpmMode::kBalance, IpmMode::kRobust}) {
    const std::string mode(to_string(m));
    out.push_back(ocp_solver_entry<RiccatiIpm>("ipm:" + mode, "Riccati interior point, HPIPM's " + mode + " mode defaults",
                                               IpmSettings::for_mode(m)));
  }
  out.push_back(ocp_solver_entry<OcpAdmm>("admm", "ADMM with a Riccati x-update (OSQP-class), OSQP defaults",
                                          AdmmSettings{}));
}

}  // namespace legqp::tools
