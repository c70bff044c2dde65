#pragma once
/// \file full_condensing.hpp
/// \brief Full condensing (Np = 0): the whole horizon as one dense QP in the inputs, x_0 eliminated as data.
///
/// `DenseQp<N*nu, 0, N*ng + N*nbx>`: variables [u_0; ...; u_{N-1}]; input boxes become variable bounds (components
/// without a box keep +-inf); the general rows of every stage and the boxes of x_1..x_N become inequality rows,
/// stage by stage, then state by state. No equality rows. HPIPM's full condensing, and the paper's Table II,
/// keep x_0 as a variable (13 + 12N); here it is data, so the dense problem is 13 variables smaller.

#include "legqp/condensing/block_partition.hpp"
#include "legqp/condensing/chain_condenser.hpp"
#include "legqp/condensing/partial_condensing.hpp"
#include "legqp/qp/dense_qp.hpp"
#include "legqp/qp/ocp_qp.hpp"

namespace legqp {

/// \brief Full condensing of `OcpQp<Src>` (a `UniformOcpLayout`) into a `DenseQp`, with the same matrix/vector
/// split and solution expansion as `PartialCondensing`.
///
/// \par Allocation
/// none after construction (the target DenseQp takes its own memory at its construction).
template <class Src>
class FullCondensing {
  using T = UniformLayoutTraits<Src>;
  static_assert(T::is_uniform, "FullCondensing: the source layout must be a UniformOcpLayout");
  static_assert(T::terminal_shape::ng == 0, "FullCondensing: terminal general rows are not supported");

 public:
  using SourceLayout = Src;
  using Sizes = FullCondensedSizes<Src>;
  using Source = OcpQp<Src>;
  using Target = DenseQp<Sizes::nv, Sizes::neq, Sizes::nin>;
  using SourceSolution = OcpSolution<Src>;
  using TargetSolution = DenseSolution<Sizes::nv, Sizes::neq, Sizes::nin>;
  static constexpr int N = T::N;

  FullCondensing() = default;

  /// Matrix and vector part.
  void condense(const Source& src, Target& dst) noexcept {
    condense_matrices(src, dst);
    condense_vectors(src, dst);
  }

  /// Matrix part: H and the inequality rows C; resets the variable bounds of unboxed inputs to +-inf.
  void condense_matrices(const Source& src, Target& dst) noexcept {
    chain_.matrices(src.stages.template seg<0>()[0], detail::middle_stages<Src, OcpStage>(src.stages),
                    &src.stages.terminal(), N, dst);
    dst.lb.setConstant(-kInf);
    dst.ub.setConstant(kInf);
  }

  /// Vector part: g, the row bounds and the variable bounds, with x_0 = src.x0 folded in.
  void condense_vectors(const Source& src, Target& dst) noexcept {
    offset_ = chain_.vectors(src.stages.template seg<0>()[0], detail::middle_stages<Src, OcpStage>(src.stages),
                             &src.stages.terminal(), N, src.x0, dst);
  }

  /// The original variables and multipliers from a solution of the dense problem (x_0 = src.x0).
  void expand(const Source& src, const TargetSolution& dsol, SourceSolution& ssol) const noexcept {
    chain_.expand(src.stages.template seg<0>()[0], detail::middle_stages<Src, OcpStage>(src.stages),
                  &src.stages.terminal(), N, src.x0, dsol, ssol.stages.template seg<0>()[0],
                  detail::middle_stages<Src, OcpStageSolution>(ssol.stages), &ssol.stages.terminal());
  }

  /// Original objective = dense objective + this constant (set by condense_vectors; includes the x_0 terms).
  [[nodiscard]] double objective_offset() const noexcept { return offset_; }

 private:
  detail::ChainCondenser<T::nx, T::nu, T::nbu, T::ng, T::nbx, T::N, true> chain_;
  double offset_ = 0.0;
};

}  // namespace legqp
