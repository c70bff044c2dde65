// MPC entries of the stage-wise solvers (RiccatiIpm, OcpAdmm) at the compiled levels of both horizons, and the
// table that joins them with the dense ones (walk_mpc_dense_n*.cpp).
#include "legqp/solvers/ocp/ocp_admm.hpp"
#include "legqp/solvers/ocp/riccati_ipm.hpp"
#include "walk_entries.hpp"

namespace legqp::tools::walk {

template <int N>
void add_dense_mpc_entries(std::vector<MpcEntry<N>>& out);

namespace {
template <int N>
std::vector<MpcEntry<N>> make_table() {
  std::vector<MpcEntry<N>> out;
  std::vector<std::pair<std::string, IpmSettings>> ipm;
  for (IpmMode m : {IpmMode::kSpeedAbs, IpmMode::kSpeed, IpmMode::kBalance, IpmMode::kRobust})
    ipm.emplace_back("ipm:" + std::string(to_string(m)), IpmSettings::for_mode(m));
  add_levels<RiccatiIpm, N>(out, ipm, typename WalkOcpLevels<N>::type{}, WarmStart::kNone);
  if constexpr (kAllSolvers) {  // the `test` set has the Riccati IPM only
    // "admm" is OSQP's defaults, as in legqp-solve; "admm:acados" is OSQP as the paper ran it through acados
    // (polish on, termination checked every 5 iterations; facts §1).
    AdmmSettings acados;
    acados.polish = true;
    acados.check_termination = 5;
    add_levels<OcpAdmm, N>(out, std::vector<std::pair<std::string, AdmmSettings>>{{"admm", AdmmSettings{}},
                                                                                  {"admm:acados", acados}},
                           typename WalkOcpLevels<N>::type{});
  }
  add_dense_mpc_entries<N>(out);
  return out;
}
}  // namespace

template <int N>
const std::vector<MpcEntry<N>>& mpc_entries() {
  static const std::vector<MpcEntry<N>> table = make_table<N>();
  return table;
}
template const std::vector<MpcEntry<10>>& mpc_entries<10>();
template const std::vector<MpcEntry<20>>& mpc_entries<20>();

}  // namespace legqp::tools::walk
