// Registry entries of the solvers over DenseQp, instantiated for runtime-sized dense files (see solver_registry.hpp).
#include "legqp/solvers/dense/dual_active_set.hpp"
#include "legqp/solvers/dense/goldfarb_idnani.hpp"
#include "legqp/solvers/dense/online_active_set.hpp"
#include "legqp/solvers/dense/prox_alm.hpp"
#include "solver_registry.hpp"

namespace legqp::tools {

template <>
struct OptionFields<DualActiveSetSettings> {  // --tol: DAQP's primal tolerance
  static constexpr std::array tol{&DualActiveSetSettings::primal_tol};
  static constexpr auto max_iter = &DualActiveSetSettings::iter_limit;
};
template <>
struct OptionFields<GoldfarbIdnaniSettings> {  // --tol: accepted row violation
  static constexpr std::array tol{&GoldfarbIdnaniSettings::feas_tol};
  static constexpr auto max_iter = &GoldfarbIdnaniSettings::max_iter;
};
template <>
struct OptionFields<OnlineActiveSetSettings> {  // --tol: qpOASES boundTolerance; --max-iter: nWSR
  static constexpr std::array tol{&OnlineActiveSetSettings::bound_tolerance};
  static constexpr auto max_iter = &OnlineActiveSetSettings::max_iter;
};
template <>
struct OptionFields<ProxAlmSettings> {  // --tol: ProxQP's eps_abs
  static constexpr std::array tol{&ProxAlmSettings::eps_abs};
  static constexpr auto max_iter = &ProxAlmSettings::max_iter;
};

void add_dense_solvers(std::vector<SolverEntry>& out) {
  out.push_back(dense_solver_entry<DualActiveSet>("dual-active-set", "dual active set (DAQP-class), DAQP defaults",
                                                  DualActiveSetSettings{}));
  out.push_back(dense_solver_entry<GoldfarbIdnani>(
      "goldfarb-idnani", "Goldfarb-Idnani dual method (eiquadprog-class), eiquadprog defaults", GoldfarbIdnaniSettings{}));
  out.push_back(dense_solver_entry<OnlineActiveSet>(
      "online-active-set", "parametric online active set (qpOASES-class), qpOASES defaults",
      OnlineActiveSetSettings::defaults()));
  out.push_back(dense_solver_entry<OnlineActiveSet>("online-active-set:mpc",
                                                    "parametric online active set, qpOASES's MPC option set",
                                                    OnlineActiveSetSettings::mpc()));
  out.push_back(dense_solver_entry<ProxAlm>("prox-alm", "proximal augmented Lagrangian (ProxQP-class), ProxQP defaults",
                                            ProxAlmSettings{}));
}

}  // namespace legqp::tools
