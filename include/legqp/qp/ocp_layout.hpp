#pragma once
/// \file ocp_layout.hpp
/// \brief Compile-time description of a horizon: stage shapes grouped in segments of equal shape,
/// and per-stage storage with loops that keep every stage's sizes fixed.
///
/// A horizon of N steps has N + 1 stages k = 0..N. Stage k owns x_k (nx), u_k (nu) and, for k < N,
/// the dynamics x_{k+1} = A_k x_k + B_k u_k + b_k (nx_next rows). Consecutive stages of the same
/// shape form a `Segment`, so a horizon has only a few distinct stage types (after partial condensing
/// at most: first block, long blocks, short blocks, terminal stage) and loops inside a segment are plain
/// runtime loops over fixed-size blocks: every kernel sees compile-time sizes and inlines.

#include <array>
#include <cstddef>
#include <tuple>
#include <utility>

namespace legqp {

/// \brief Sizes of one stage.
/// \tparam NX states x_k, \tparam NU inputs u_k, \tparam NBX boxed states, \tparam NBU boxed inputs,
/// \tparam NG general rows lg <= C x + D u <= ug, \tparam NXNext states of the next stage (0 for the terminal stage).
template <int NX, int NU, int NBX, int NBU, int NG, int NXNext>
struct StageShape {
  static_assert(NX >= 0 && NU >= 0 && NBX >= 0 && NBU >= 0 && NG >= 0 && NXNext >= 0,
                "StageShape: sizes must be non-negative");
  static_assert(NBX <= NX && NBU <= NU, "StageShape: more boxes than variables");
  static constexpr int nx = NX, nu = NU, nbx = NBX, nbu = NBU, ng = NG, nx_next = NXNext;
};

/// \brief `Count` consecutive stages of the same `Shape`.
template <class Shape, int Count>
struct Segment {
  static_assert(Count >= 1, "Segment: Count must be at least 1");
  static_assert(Count == 1 || Shape::nx == Shape::nx_next,
                "Segment: stages repeated inside a segment must map nx states to nx states");
  using shape = Shape;
  static constexpr int count = Count;
};

namespace detail {
template <class... Segs>
struct SegmentList {
  static constexpr std::size_t size = sizeof...(Segs);
  template <std::size_t S>
  using at = std::tuple_element_t<S, std::tuple<Segs...>>;
};

template <class List, std::size_t S = 0>
constexpr bool chain_ok() {
  if constexpr (S + 1 >= List::size) {
    return true;
  } else {
    using Cur = typename List::template at<S>::shape;
    using Nxt = typename List::template at<S + 1>::shape;
    return Cur::nx_next == Nxt::nx && chain_ok<List, S + 1>();
  }
}
}  // namespace detail

/// \brief A horizon as a list of segments; the last segment must be one terminal stage (nu = 0, no dynamics).
template <class... Segs>
struct OcpLayout {
  using segments = detail::SegmentList<Segs...>;
  static constexpr std::size_t num_segments = sizeof...(Segs);
  static_assert(num_segments >= 1, "OcpLayout: at least the terminal stage is needed");
  static constexpr int num_stages = (Segs::count + ...);
  /// Horizon length (number of dynamics steps).
  static constexpr int N = num_stages - 1;
  template <std::size_t S>
  using segment = typename segments::template at<S>;
  template <std::size_t S>
  using shape = typename segment<S>::shape;
  using terminal_shape = shape<num_segments - 1>;
  static_assert(segment<num_segments - 1>::count == 1 && terminal_shape::nu == 0 && terminal_shape::nx_next == 0,
                "OcpLayout: the last segment must be a single terminal stage with nu = 0 and nx_next = 0");
  static_assert(detail::chain_ok<segments>(), "OcpLayout: nx_next of each segment must equal nx of the next one");
  static_assert(shape<0>::nbx == 0, "OcpLayout: the initial state x_0 is data; stage 0 cannot box it");

  /// Index of the first stage of segment S.
  template <std::size_t S>
  static constexpr int offset() {
    if constexpr (S == 0) {
      return 0;
    } else {
      return offset<S - 1>() + segment<S - 1>::count;
    }
  }

 private:
  template <class F, std::size_t... S>
  static constexpr int sum_impl(F f, std::index_sequence<S...>) {
    return (0 + ... + (f(shape<S>{}) * segment<S>::count));
  }

 public:
  /// Sum over stages of a per-shape quantity, e.g. total number of inputs.
  template <class F>
  static constexpr int sum(F f) {
    return sum_impl(f, std::make_index_sequence<num_segments>{});
  }
  static constexpr int total_nx = sum([](auto s) { return decltype(s)::nx; });
  static constexpr int total_nu = sum([](auto s) { return decltype(s)::nu; });
  static constexpr int total_nbx = sum([](auto s) { return decltype(s)::nbx; });
  static constexpr int total_nbu = sum([](auto s) { return decltype(s)::nbu; });
  static constexpr int total_ng = sum([](auto s) { return decltype(s)::ng; });
  /// Number of decision variables: every u_k, and every x_k except the given x_0.
  static constexpr int num_variables = total_nu + total_nx - shape<0>::nx;
  /// Number of dynamics equality rows.
  static constexpr int num_dynamics = sum([](auto s) { return decltype(s)::nx_next; });
};

/// \brief Per-stage storage over a layout: stage k of shape Shape holds a `T<Shape>`.
template <class Layout, template <class> class T>
struct StageArray {
 private:
  template <std::size_t... S>
  static auto make_tuple_type(std::index_sequence<S...>)
      -> std::tuple<std::array<T<typename Layout::template shape<S>>, Layout::template segment<S>::count>...>;

 public:
  using layout = Layout;
  using tuple_type = decltype(make_tuple_type(std::make_index_sequence<Layout::num_segments>{}));
  tuple_type data;

  template <std::size_t S>
  auto& seg() noexcept { return std::get<S>(data); }
  template <std::size_t S>
  const auto& seg() const noexcept { return std::get<S>(data); }

  /// Stage K by compile-time index.
  template <int K>
  auto& stage() noexcept { return std::get<seg_of<K>()>(data)[K - Layout::template offset<seg_of<K>()>()]; }
  template <int K>
  const auto& stage() const noexcept {
    return std::get<seg_of<K>()>(data)[K - Layout::template offset<seg_of<K>()>()];
  }
  auto& terminal() noexcept { return std::get<Layout::num_segments - 1>(data)[0]; }
  const auto& terminal() const noexcept { return std::get<Layout::num_segments - 1>(data)[0]; }

  template <int K, std::size_t S = 0>
  static constexpr std::size_t seg_of() {
    static_assert(K >= 0 && K < Layout::num_stages, "StageArray: stage index out of range");
    if constexpr (K < Layout::template offset<S>() + Layout::template segment<S>::count) {
      return S;
    } else {
      return seg_of<K, S + 1>();
    }
  }
};

namespace detail {
template <std::size_t S, class F, class First, class... Rest>
inline void for_each_stage_impl(F& f, First& first, Rest&... rest) {
  using L = typename std::remove_const_t<First>::layout;
  if constexpr (S < L::num_segments) {
    constexpr int count = L::template segment<S>::count;
    constexpr int k0 = L::template offset<S>();
    auto& a = first.template seg<S>();
    for (int j = 0; j < count; ++j) f(k0 + j, a[j], rest.template seg<S>()[j]...);
    for_each_stage_impl<S + 1>(f, first, rest...);
  }
}

template <std::size_t S, class F, class First, class... Rest>
inline void for_each_stage_reverse_impl(F& f, First& first, Rest&... rest) {
  using L = typename std::remove_const_t<First>::layout;
  constexpr int count = L::template segment<S>::count;
  constexpr int k0 = L::template offset<S>();
  auto& a = first.template seg<S>();
  for (int j = count - 1; j >= 0; --j) f(k0 + j, a[j], rest.template seg<S>()[j]...);
  if constexpr (S > 0) for_each_stage_reverse_impl<S - 1>(f, first, rest...);
}

// Visits steps k -> k+1: f(k, tie(a_k, b_k, ...), tie(a_{k+1}, b_{k+1}, ...)).
template <std::size_t S, int J, class F, class... Arrays>
inline void call_step(F& f, int j, Arrays&... arrays) {
  using L = typename std::remove_const_t<std::tuple_element_t<0, std::tuple<Arrays...>>>::layout;
  constexpr int count = L::template segment<S>::count;
  constexpr int k0 = L::template offset<S>();
  if constexpr (J == 0) {  // inside the segment
    f(k0 + j, std::tie(arrays.template seg<S>()[j]...), std::tie(arrays.template seg<S>()[j + 1]...));
  } else {  // last stage of the segment -> first stage of the next
    f(k0 + count - 1, std::tie(arrays.template seg<S>()[count - 1]...), std::tie(arrays.template seg<S + 1>()[0]...));
  }
}

template <std::size_t S, class F, class... Arrays>
inline void for_each_step_impl(F& f, Arrays&... arrays) {
  using L = typename std::remove_const_t<std::tuple_element_t<0, std::tuple<Arrays...>>>::layout;
  if constexpr (S + 1 < L::num_segments) {
    constexpr int count = L::template segment<S>::count;
    if constexpr (count > 1) {
      for (int j = 0; j + 1 < count; ++j) call_step<S, 0>(f, j, arrays...);
    }
    call_step<S, 1>(f, 0, arrays...);
    for_each_step_impl<S + 1>(f, arrays...);
  }
}

template <std::size_t S, class F, class... Arrays>
inline void for_each_step_reverse_impl(F& f, Arrays&... arrays) {
  using L = typename std::remove_const_t<std::tuple_element_t<0, std::tuple<Arrays...>>>::layout;
  constexpr int count = L::template segment<S>::count;
  call_step<S, 1>(f, 0, arrays...);
  if constexpr (count > 1) {
    for (int j = count - 2; j >= 0; --j) call_step<S, 0>(f, j, arrays...);
  }
  if constexpr (S > 0) for_each_step_reverse_impl<S - 1>(f, arrays...);
}
}  // namespace detail

/// Calls f(k, a_k, b_k, ...) for every stage k = 0..N in order; all arrays share one layout.
template <class F, class First, class... Rest>
inline void for_each_stage(F&& f, First& first, Rest&... rest) {
  detail::for_each_stage_impl<0>(f, first, rest...);
}

/// Calls f(k, a_k, b_k, ...) for k = N..0.
template <class F, class First, class... Rest>
inline void for_each_stage_reverse(F&& f, First& first, Rest&... rest) {
  using L = typename std::remove_const_t<First>::layout;
  detail::for_each_stage_reverse_impl<L::num_segments - 1>(f, first, rest...);
}

/// Calls f(k, std::tie(a_k, b_k, ...), std::tie(a_{k+1}, b_{k+1}, ...)) for every dynamics step k = 0..N-1.
template <class F, class... Arrays>
inline void for_each_step(F&& f, Arrays&... arrays) {
  detail::for_each_step_impl<0>(f, arrays...);
}

/// As for_each_step, for k = N-1..0 (the order of a Riccati backward sweep).
template <class F, class... Arrays>
inline void for_each_step_reverse(F&& f, Arrays&... arrays) {
  using L = typename std::remove_const_t<std::tuple_element_t<0, std::tuple<Arrays...>>>::layout;
  if constexpr (L::num_segments >= 2) detail::for_each_step_reverse_impl<L::num_segments - 2>(f, arrays...);
}

/// \brief The common MPC layout: stage 0 (nx0 states, often 0 when x_0 is eliminated), N-1 middle stages, terminal.
template <int N, int NX0, int NX, int NU, int NBU, int NG, int NBX = 0>
using UniformOcpLayout = std::conditional_t<
    (N == 1), OcpLayout<Segment<StageShape<NX0, NU, 0, NBU, NG, NX>, 1>, Segment<StageShape<NX, 0, NBX, 0, 0, 0>, 1>>,
    OcpLayout<Segment<StageShape<NX0, NU, 0, NBU, NG, NX>, 1>,
              Segment<StageShape<NX, NU, NBX, NBU, NG, NX>, (N > 1 ? N - 1 : 1)>,
              Segment<StageShape<NX, 0, NBX, 0, 0, 0>, 1>>>;

}  // namespace legqp
