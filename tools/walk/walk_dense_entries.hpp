#pragma once
/// \file walk_dense_entries.hpp
/// \brief The dense solvers' MPC entries (Np = 0), written once for both horizons' TUs.

#include "walk_entries.hpp"

namespace legqp::tools::walk {

template <int N>
void add_dense_mpc_entries(std::vector<MpcEntry<N>>& out);

template <int N>
void add_other_dense_entries(std::vector<MpcEntry<N>>& out);

/// Every dense solver of legqp-solve at Np = 0, under the same names and defaults.
template <int N>
void add_dense_entries(std::vector<MpcEntry<N>>& out) {
  using L = NpList<0>;
  add_levels<GoldfarbIdnani, N>(
      out, std::vector<std::pair<std::string, GoldfarbIdnaniSettings>>{{"goldfarb-idnani", GoldfarbIdnaniSettings{}}},
      L{});
  // The `test` set stops here: one dense solver keeps the full-condensing path covered.
#if LEGQP_WALK_ALL_SOLVERS
  add_other_dense_entries<N>(out);
#endif
}

#if LEGQP_WALK_ALL_SOLVERS

/// The dense solvers other than Goldfarb-Idnani (the `paper` and `full` sets).
template <int N>
void add_other_dense_entries(std::vector<MpcEntry<N>>& out) {
  using L = NpList<0>;
  std::vector<std::pair<std::string, IpmSettings>> ipm;
  for (IpmMode m : {IpmMode::kSpeedAbs, IpmMode::kSpeed, IpmMode::kBalance, IpmMode::kRobust})
    ipm.emplace_back("dense-ipm:" + std::string(to_string(m)), IpmSettings::for_mode(m));
  add_levels<DenseIpm, N>(out, ipm, L{}, WarmStart::kNone);
  add_levels<DualActiveSet, N>(
      out, std::vector<std::pair<std::string, DualActiveSetSettings>>{{"dual-active-set", DualActiveSetSettings{}}},
      L{});
  add_levels<OnlineActiveSet, N>(out,
                                 std::vector<std::pair<std::string, OnlineActiveSetSettings>>{
                                     {"online-active-set", OnlineActiveSetSettings::defaults()},
                                     {"online-active-set:mpc", OnlineActiveSetSettings::mpc()}},
                                 L{});
  add_levels<ProxAlm, N>(out, std::vector<std::pair<std::string, ProxAlmSettings>>{{"prox-alm", ProxAlmSettings{}}},
                         L{});
  add_levels<DenseAdmm, N>(out, std::vector<std::pair<std::string, AdmmSettings>>{{"admm", AdmmSettings{}}}, L{});
}

#endif

}  // namespace legqp::tools::walk
