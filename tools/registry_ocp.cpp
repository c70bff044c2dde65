// Registry entries of the solvers over OcpQp, instantiated for every compiled horizon (see solver_registry.hpp);
// their partially condensed runs are instantiated in registry_partial_*.cpp.
#include "legqp/solvers/ocp/ocp_admm.hpp"
#include "legqp/solvers/ocp/riccati_ipm.hpp"
#include "registry_options.hpp"
#include "solver_registry.hpp"

namespace legqp::tools {

void add_ocp_solvers(std::vector<SolverEntry>& out) {
  for (IpmMode m : {IpmMode::kSpeedAbs, IpmMode::kSpeed, IpmMode::kBalance, IpmMode::kRobust}) {
    const std::string mode(to_string(m));
    out.push_back(ocp_solver_entry<RiccatiIpm, kWithCondensing>(
        "ipm:" + mode, "Riccati interior point, HPIPM's " + mode + " mode defaults", IpmSettings::for_mode(m)));
  }
  out.push_back(ocp_solver_entry<OcpAdmm, kWithCondensing>(
      "admm", "ADMM with a Riccati x-update (OSQP-class), OSQP defaults", AdmmSettings{}));
}

}  // namespace legqp::tools
