#pragma once
/// \file walk_entries.hpp
/// \brief How the walk_mpc_*.cpp files fill the MPC table: one solver template at a list of condensing levels.

#include <string>
#include <vector>

#include "compiled_np.hpp"
#include "walk_models.hpp"

// What the build compiles (CMake option LEGQP_WALK_SET): every solver family in the MPC (`paper`, `full`) or
// RiccatiIpm and Goldfarb-Idnani only (`test`); every level of the registry's Np subset (`full`) or Np = N and 0
// only; every dense solver in the WBC (`full`) or Goldfarb-Idnani only (`test`, `paper`: the default sweep's WBC).
#ifndef LEGQP_WALK_ALL_SOLVERS
#define LEGQP_WALK_ALL_SOLVERS 1
#endif
#ifndef LEGQP_WALK_ALL_WBC
#define LEGQP_WALK_ALL_WBC 1
#endif
#ifndef LEGQP_WALK_ALL_LEVELS
#define LEGQP_WALK_ALL_LEVELS 1
#endif

namespace legqp::tools::walk {

/// Whether the tool compiles the registry's whole Np subset (N, the levels of compiled_np.hpp, 0) or only
/// Np = N and Np = 0 (the `test` and `paper` sets, to keep their compile short).
inline constexpr bool kAllLevels = LEGQP_WALK_ALL_LEVELS != 0;
/// Whether every solver family is compiled, or RiccatiIpm and Goldfarb-Idnani only (the `test` set).
inline constexpr bool kAllSolvers = LEGQP_WALK_ALL_SOLVERS != 0;
/// Whether the WBC has every dense solver, or Goldfarb-Idnani only (the `test` and `paper` sets).
inline constexpr bool kAllWbc = LEGQP_WALK_ALL_WBC != 0;

/// Adds `Solver` at Np = K for every K of the list, under the names `names` with their settings.
template <template <class> class Solver, int N, class Settings, int... Ks>
void add_levels(std::vector<MpcEntry<N>>& out, const std::vector<std::pair<std::string, Settings>>& names,
                NpList<Ks...>, WarmStart warm = WarmStart::kPrimalDual) {
  auto one = [&](auto k) {
    constexpr int np = decltype(k)::value;
    for (const auto& [name, settings] : names) {
      MpcEntry<N> e;
      e.solver = name;
      e.np = np;
      e.warm = warm;
      e.make = [s = settings](const SrbdParams& p) -> std::unique_ptr<AnyMpc<N>> {
        return std::make_unique<MpcModel<N, decltype(k)::value, Solver>>(p, s);
      };
      out.push_back(std::move(e));
    }
  };
  (one(std::integral_constant<int, Ks>{}), ...);
}

/// The stage-wise levels of horizon N the tool compiles: N always, the registry's subset in the `full` set.
template <int N>
struct WalkOcpLevels;
template <int N>
  requires(!kAllLevels)
struct WalkOcpLevels<N> {
  using type = NpList<N>;
};
template <int N>
  requires(kAllLevels)
struct WalkOcpLevels<N> {
  template <int... Ks>
  static NpList<N, Ks...> prepend(NpList<Ks...>);
  using type = decltype(prepend(CompiledNp<N>{}));
};

}  // namespace legqp::tools::walk
