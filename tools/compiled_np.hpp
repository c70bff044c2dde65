#pragma once
/// \file compiled_np.hpp
/// \brief The condensing levels Np compiled into the tools, benchmarks and reference tests, per horizon.
///
/// Every level is a distinct problem type (`PartialCondensing<Src, Np>::Target`), and every solver on it is a
/// separate instantiation: the compile cost grows with the number of levels. The CMake option `LEGQP_EVERY_NP`
/// (compile definition of the same name, 0 or 1) chooses between every level 1 <= Np < N and a representative
/// subset: N - 1, one uneven middle value (N = 10: 3, N = 20: 7), 2 and 1. Np = N (the sparse problem) and
/// Np = 0 (full condensing, a dense QP) are always available and not listed here. `LEGQP_FEW_NP` (scripts/bench)
/// narrows the subset to two levels per horizon, `LEGQP_ONE_NP` (the test build) to one.

#include <Eigen/Core>
#include <string>
#include <type_traits>
#include <utility>

#include "io/ocp_json.hpp"
#include "legqp/condensing/block_partition.hpp"

#ifndef LEGQP_EVERY_NP
#define LEGQP_EVERY_NP 1
#endif
#ifndef LEGQP_FEW_NP
#define LEGQP_FEW_NP 0
#endif
#ifndef LEGQP_ONE_NP
#define LEGQP_ONE_NP 0
#endif

namespace legqp::tools {

/// \brief A compile-time list of condensing levels (block counts), largest first.
template <int... Ks>
struct NpList {
  static constexpr int size = sizeof...(Ks);
  /// "9, 3, 2, 1": for messages.
  static std::string names() {
    std::string s;
    ((s += (s.empty() ? "" : ", ") + std::to_string(Ks)), ...);
    return s;
  }
  static constexpr bool contains(int k) noexcept { return ((k == Ks) || ...); }
};

namespace detail {
template <int N, class Seq>
struct EveryNp;
template <int N, int... I>
struct EveryNp<N, std::integer_sequence<int, I...>> {
  using type = NpList<(N - 1 - I)...>;  // N - 1, ..., 1
};
}  // namespace detail

/// The partial condensing levels 1 <= Np < N compiled for horizon N (`LEGQP_EVERY_NP` says which).
template <int N>
struct CompiledNpOf {
  using type = typename detail::EveryNp<N, std::make_integer_sequence<int, N - 1>>::type;
};
#if !LEGQP_EVERY_NP && LEGQP_ONE_NP
// The test build's levels (CMake option LEGQP_ONE_NP): the uneven partition at N = 10 (Np = 3: blocks of 4, 3, 3)
// and the single block at N = 20, whose 240 inputs are over the fixed-size limit (heap workspace). Each level is a
// problem type with its own solver instantiations, and the build is most of CI's 15 minutes.
template <>
struct CompiledNpOf<10> {
  using type = NpList<3>;
};
template <>
struct CompiledNpOf<20> {
  using type = NpList<1>;
};
#elif !LEGQP_EVERY_NP && LEGQP_FEW_NP
// scripts/bench's pair (CMake option LEGQP_FEW_NP): an uneven partition (N = 10, Np = 3: blocks of 4, 3, 3;
// N = 20, Np = 7: six of 3 and one of 2) and the single block, whose N = 20 stage is over the fixed-size limit
// (heap workspace).
template <>
struct CompiledNpOf<10> {
  using type = NpList<3, 1>;
};
template <>
struct CompiledNpOf<20> {
  using type = NpList<7, 1>;
};
#elif !LEGQP_EVERY_NP
template <>
struct CompiledNpOf<10> {
  using type = NpList<9, 3, 2, 1>;
};
template <>
struct CompiledNpOf<20> {
  using type = NpList<19, 7, 2, 1>;
};
#endif
template <int N>
using CompiledNp = typename CompiledNpOf<N>::type;

/// Calls `f(std::integral_constant<int, K>{})` for the level K of the list equal to k; false when there is none.
template <class F, int... Ks>
bool with_np(int k, F&& f, NpList<Ks...>) {
  return ((k == Ks ? (f(std::integral_constant<int, Ks>{}), true) : false) || ...);
}

/// with_np over the levels compiled for horizon N.
template <int N, class F>
bool with_np(int k, F&& f) {
  return with_np(k, std::forward<F>(f), CompiledNp<N>{});
}

/// Whether this build compiles every level (`LEGQP_EVERY_NP`).
inline constexpr bool kEveryNp = LEGQP_EVERY_NP != 0;

}  // namespace legqp::tools
