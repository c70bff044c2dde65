#pragma once
/// \file reference_times.hpp
/// \brief Published times of HPIPM and the other peers on the reference MPC problems, for the benchmark
/// table's reference column. They were measured elsewhere (one core of a 2-vCPU AMD EPYC VM, see
/// ../shared/data/ocp/README.md): they are context for legqp's numbers, never legqp results, and only a
/// comparison made in one run on one machine supports a speed-up claim.

#include <array>
#include <string_view>

namespace legqp::bench {

/// \brief One published measurement, keyed by the legqp row it is compared with.
struct ReferenceTime {
  std::string_view solver;  ///< legqp registry name of the comparable row
  int max_iter;             ///< the row's --max-iter (0 = the mode's default)
  int N;                    ///< horizon
  bool warm;                ///< warm (hot) start row
  std::string_view text;    ///< "peer: median / p90 us (iterations)" as published
};

// ../shared/data/ocp/README.md, tables "HPIPM on these problems" (sparse Riccati rows) and "The other peers"
// (dense solvers on the fully condensed files). Ranges are the spread the README reports over passes.
inline constexpr std::array kReferenceTimes{
    ReferenceTime{"ipm:speed_abs", 0, 10, false, "HPIPM SPEED_ABS 406/449 (15, unconverged)"},
    ReferenceTime{"ipm:speed_abs", 0, 10, true, "HPIPM SPEED_ABS 134/157 (5)"},
    ReferenceTime{"ipm:speed_abs", 0, 20, false, "HPIPM SPEED_ABS 866/905 (15, unconverged)"},
    ReferenceTime{"ipm:speed_abs", 0, 20, true, "HPIPM SPEED_ABS 274/305 (5)"},
    ReferenceTime{"ipm:speed_abs", 30, 10, false, "HPIPM SPEED_ABS30 517/534 (18)"},
    ReferenceTime{"ipm:speed_abs", 30, 10, true, "HPIPM SPEED_ABS30 28/28 (1)"},
    ReferenceTime{"ipm:speed_abs", 30, 20, false, "HPIPM SPEED_ABS30 1304/1346 (23)"},
    ReferenceTime{"ipm:speed_abs", 30, 20, true, "HPIPM SPEED_ABS30 586/622 (10)"},
    ReferenceTime{"ipm:balance", 0, 10, false, "HPIPM BALANCE 727/767 (18)"},
    ReferenceTime{"ipm:balance", 0, 10, true, "HPIPM BALANCE 82/104 (2)"},
    ReferenceTime{"ipm:balance", 0, 20, false, "HPIPM BALANCE 2412/3339 (30, at limit)"},
    ReferenceTime{"ipm:balance", 0, 20, true, "HPIPM BALANCE 652/712 (8)"},
    ReferenceTime{"dual-active-set", 0, 10, false, "DAQP 501-671"},
    ReferenceTime{"dual-active-set", 0, 10, true, "DAQP 12-17 (kept Hessian)"},
    ReferenceTime{"dual-active-set", 0, 20, false, "DAQP 3291-4162"},
    ReferenceTime{"dual-active-set", 0, 20, true, "DAQP 53-81 (kept Hessian)"},
    ReferenceTime{"goldfarb-idnani", 0, 10, false, "eiquadprog 404-542"},
    ReferenceTime{"goldfarb-idnani", 0, 20, false, "eiquadprog 2689-3444"},
    ReferenceTime{"admm", 0, 10, false, "OSQP eps 1e-3 ~2000 (225)"},
    ReferenceTime{"admm", 0, 10, true, "OSQP eps 1e-3 226"},
    ReferenceTime{"admm", 0, 20, false, "OSQP eps 1e-3 5100-6900 (~500)"},
    ReferenceTime{"admm", 0, 20, true, "OSQP eps 1e-3 323"},
    ReferenceTime{"prox-alm", 0, 10, false, "ProxQP 655-732"},
    ReferenceTime{"prox-alm", 0, 10, true, "ProxQP 184-210"},
    ReferenceTime{"prox-alm", 0, 20, false, "ProxQP 4037-4687"},
    ReferenceTime{"prox-alm", 0, 20, true, "ProxQP 937"},
    ReferenceTime{"online-active-set:mpc", 0, 10, false, "qpOASES 771-926"},
    ReferenceTime{"online-active-set:mpc", 0, 10, true, "qpOASES 55-63 (hot start)"},
    ReferenceTime{"online-active-set:mpc", 0, 20, false, "qpOASES 6404-6733"},
    ReferenceTime{"online-active-set:mpc", 0, 20, true, "qpOASES 391-452 (hot start)"},
};

/// The published reference of a row, or an empty view.
constexpr std::string_view reference_for(std::string_view solver, int max_iter, int N, bool warm) noexcept {
  for (const auto& r : kReferenceTimes)
    if (r.solver == solver && r.max_iter == max_iter && r.N == N && r.warm == warm) return r.text;
  return {};
}

}  // namespace legqp::bench
