// Registry entries of the solvers over DenseQp, instantiated here for runtime-sized dense files (see
// solver_registry.hpp); their runs of fully condensed OCP files (--ocp FILE --np 0) are the fixed-size
// instantiations of registry_full_n10.cpp and registry_full_n20.cpp.
#include "dense_prepared.hpp"
#include "legqp/solvers/dense/dense_admm.hpp"
#include "legqp/solvers/dense/dense_ipm.hpp"
#include "legqp/solvers/dense/dual_active_set.hpp"
#include "legqp/solvers/dense/goldfarb_idnani.hpp"
#include "legqp/solvers/dense/online_active_set.hpp"
#include "legqp/solvers/dense/prox_alm.hpp"
#include "registry_options.hpp"
#include "solver_registry.hpp"

namespace legqp::tools {

template <>
struct OptionFields<DualActiveSetSettings> {  // --tol: DAQP's primal tolerance and the contract's
  static constexpr std::array tol{&DualActiveSetSettings::primal_tol, &DualActiveSetSettings::kkt_tol};
  static constexpr auto max_iter = &DualActiveSetSettings::iter_limit;
};
template <>
struct OptionFields<GoldfarbIdnaniSettings> {  // --tol: accepted row violation and the contract's
  static constexpr std::array tol{&GoldfarbIdnaniSettings::feas_tol, &GoldfarbIdnaniSettings::kkt_tol};
  static constexpr auto max_iter = &GoldfarbIdnaniSettings::max_iter;
};
template <>
struct OptionFields<OnlineActiveSetSettings> {  // --tol: qpOASES boundTolerance, the contract's; --max-iter: nWSR
  static constexpr std::array tol{&OnlineActiveSetSettings::bound_tolerance,
                                  &OnlineActiveSetSettings::kkt_tol};
  static constexpr auto max_iter = &OnlineActiveSetSettings::max_iter;
};
template <>
struct OptionFields<ProxAlmSettings> {  // --tol: ProxQP's eps_abs and the contract's
  static constexpr std::array tol{&ProxAlmSettings::eps_abs, &ProxAlmSettings::kkt_tol};
  static constexpr auto max_iter = &ProxAlmSettings::max_iter;
};

void add_dense_solvers(std::vector<SolverEntry>& out) {
  constexpr bool c = kWithCondensing;
  out.push_back(dense_solver_entry<DualActiveSet, c>("dual-active-set", "dual active set (DAQP-class), DAQP defaults",
                                                     DualActiveSetSettings{}));
  out.push_back(dense_solver_entry<GoldfarbIdnani, c>(
      "goldfarb-idnani", "Goldfarb-Idnani dual method (eiquadprog-class), eiquadprog defaults, a singular H regularised",
      GoldfarbIdnaniSettings{}));
  // The same solvers told that H, A and C do not change between solves (DAQP's update mask, eiquadprog's
  // is_inverse_provided_): the factorisation of H (and, warm, the working set's factors) is kept, only g, b and the
  // bounds are read. The MPC's own case when only x0 and the references move; not in a loop whose B changes.
  DualActiveSetSettings das_reuse;
  das_reuse.reuse_matrices = true;
  out.push_back(dense_solver_entry<DualActiveSet, c>(
      "dual-active-set:reuse", "dual active set, DAQP defaults, H and the rows declared unchanged between solves",
      das_reuse));
  GoldfarbIdnaniSettings gi_reuse;
  gi_reuse.reuse_matrices = true;
  out.push_back(dense_solver_entry<GoldfarbIdnani, c>(
      "goldfarb-idnani:reuse", "Goldfarb-Idnani, eiquadprog defaults, H and the rows declared unchanged between solves",
      gi_reuse));
  out.push_back(dense_solver_entry<OnlineActiveSet, c>(
      "online-active-set", "parametric online active set (qpOASES-class), qpOASES defaults with regularisation on",
      OnlineActiveSetSettings::defaults()));
  out.push_back(dense_solver_entry<OnlineActiveSet, c>("online-active-set:mpc",
                                                       "parametric online active set, qpOASES's MPC option set",
                                                       OnlineActiveSetSettings::mpc()));
  out.push_back(dense_solver_entry<ProxAlm, c>("prox-alm", "proximal augmented Lagrangian (ProxQP-class), ProxQP defaults",
                                               ProxAlmSettings{}));
  for (IpmMode m : {IpmMode::kSpeedAbs, IpmMode::kSpeed, IpmMode::kBalance, IpmMode::kRobust}) {
    const std::string mode(to_string(m));
    out.push_back(dense_solver_entry<DenseIpm, c>(
        "dense-ipm:" + mode, "dense interior point (HPIPM dense_qp_ipm-class), HPIPM's " + mode + " mode defaults",
        IpmSettings::for_mode(m)));
  }
  // Same name as the OCP entry: make_registry merges the two into one entry taking both kinds.
  out.push_back(dense_solver_entry<DenseAdmm, c>("admm", "DenseAdmm (OSQP-class), OSQP defaults", AdmmSettings{}));
}

}  // namespace legqp::tools
