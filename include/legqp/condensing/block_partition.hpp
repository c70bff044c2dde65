#pragma once
/// \file block_partition.hpp
/// \brief The paper's block rule and the condensed layouts it gives, as type functions.
///
/// A horizon of N steps is cut into Np blocks of floor(N/Np) steps; the N - Np*floor(N/Np) remaining steps go one
/// each to the foremost blocks (N = 10, Np = 3: 4, 3, 3). The terminal stage stays a stage of its own. Inside a
/// block of L steps every state but the first is eliminated through the dynamics, so the block is one stage with
/// the first state, L*nu inputs, L*nbu input boxes, and L*ng + (L-1)*nbx general rows (the eliminated states'
/// boxes become rows too).

#include <algorithm>
#include <type_traits>

#include "legqp/qp/ocp_layout.hpp"

namespace legqp {

/// \brief Block lengths and starts of the paper's rule for N steps in Np blocks (1 <= Np <= N).
template <int N, int Np>
struct BlockPartition {
  static_assert(N >= 1, "BlockPartition: the horizon needs at least one step");
  static_assert(Np >= 1 && Np <= N, "BlockPartition: need 1 <= Np <= N (Np = 0 is full condensing)");
  static constexpr int num_blocks = Np;
  static constexpr int short_length = N / Np;                 ///< floor(N/Np)
  static constexpr int num_long = N - Np * short_length;      ///< blocks of short_length + 1 steps, the first ones
  static constexpr int long_length = short_length + 1;
  /// Longest block (the size condensing workspaces are made for).
  static constexpr int max_length = num_long > 0 ? long_length : short_length;
  /// Steps in block b.
  static constexpr int length(int b) noexcept { return b < num_long ? long_length : short_length; }
  /// First original stage of block b.
  static constexpr int start(int b) noexcept { return b * short_length + std::min(b, num_long); }
};

/// \brief Reads the parameters of a `UniformOcpLayout` back from the layout type.
template <class Layout>
struct UniformLayoutTraits {
  using first_shape = typename Layout::template shape<0>;
  using terminal_shape = typename Layout::terminal_shape;
  static constexpr int N = Layout::N;
  static constexpr int nx0 = first_shape::nx;
  static constexpr int nx = first_shape::nx_next;
  static constexpr int nu = first_shape::nu;
  static constexpr int nbu = first_shape::nbu;
  static constexpr int ng = first_shape::ng;
  static constexpr int nbx = terminal_shape::nbx;
  /// True when Layout is exactly UniformOcpLayout<N, nx0, nx, nu, nbu, ng, nbx>.
  static constexpr bool is_uniform = std::is_same_v<Layout, UniformOcpLayout<N, nx0, nx, nu, nbu, ng, nbx>>;
};

/// Shape of a condensed block of L steps whose first state has NXF components, NBXF of them boxed.
template <class Src, int L, int NXF, int NBXF>
using CondensedBlockShape =
    StageShape<NXF, L * UniformLayoutTraits<Src>::nu, NBXF, L * UniformLayoutTraits<Src>::nbu,
               L * UniformLayoutTraits<Src>::ng + (L - 1) * UniformLayoutTraits<Src>::nbx,
               UniformLayoutTraits<Src>::nx>;

namespace detail {
template <class... Segs>
struct SegPack {};
template <class A, class B>
struct seg_cat;
template <class... X, class... Y>
struct seg_cat<SegPack<X...>, SegPack<Y...>> {
  using type = SegPack<X..., Y...>;
};
template <bool Keep, class Shape, int Count>
struct opt_seg {
  using type = SegPack<>;
};
template <class Shape, int Count>
struct opt_seg<true, Shape, Count> {
  using type = SegPack<Segment<Shape, Count>>;
};
template <class P>
struct pack_to_layout;
template <class... X>
struct pack_to_layout<SegPack<X...>> {
  using type = OcpLayout<X...>;
};

template <class Src, int Np>
struct partial_condensed_layout {
  using T = UniformLayoutTraits<Src>;
  static_assert(T::is_uniform, "PartialCondensedLayout: the source must be a UniformOcpLayout");
  using P = BlockPartition<T::N, Np>;
  // Block 0 keeps the first stage's state size; the other long blocks, then the short ones, then the terminal stage.
  static constexpr int long_rest = P::num_long > 0 ? P::num_long - 1 : 0;
  static constexpr int short_rest = Np - 1 - long_rest;
  using first = SegPack<Segment<CondensedBlockShape<Src, P::length(0), T::nx0, 0>, 1>>;
  using longs = typename opt_seg<(long_rest > 0), CondensedBlockShape<Src, P::long_length, T::nx, T::nbx>,
                                 (long_rest > 0 ? long_rest : 1)>::type;
  using shorts = typename opt_seg<(short_rest > 0), CondensedBlockShape<Src, P::short_length, T::nx, T::nbx>,
                                  (short_rest > 0 ? short_rest : 1)>::type;
  using term = SegPack<Segment<typename T::terminal_shape, 1>>;
  using type = typename pack_to_layout<
      typename seg_cat<typename seg_cat<typename seg_cat<first, longs>::type, shorts>::type, term>::type>::type;
};
}  // namespace detail

/// \brief Layout of a uniform OCP after partial condensing into Np blocks: first block, longer blocks, shorter
/// blocks, terminal stage (empty groups left out). `PartialCondensedLayout<L, L::N>` is `L` itself.
template <class Src, int Np>
using PartialCondensedLayout = typename detail::partial_condensed_layout<Src, Np>::type;

/// \brief Sizes of the dense QP that full condensing of a uniform layout gives: the inputs of every step are the
/// variables (x_0 is data, eliminated), input boxes become variable bounds, general rows and the boxes of the
/// eliminated states x_1..x_N become inequality rows; no equality rows.
template <class Src>
struct FullCondensedSizes {
  using T = UniformLayoutTraits<Src>;
  static_assert(T::is_uniform, "FullCondensedSizes: the source must be a UniformOcpLayout");
  static constexpr int nv = T::N * T::nu;
  static constexpr int neq = 0;
  static constexpr int nin = T::N * T::ng + T::N * T::nbx;
};

}  // namespace legqp
