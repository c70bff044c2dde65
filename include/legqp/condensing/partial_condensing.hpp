#pragma once
/// \file partial_condensing.hpp
/// \brief Partial condensing of a uniform OCP QP into Np blocks (the paper's block rule), and the expansion of
/// the condensed solution back to the original variables.
///
/// The work is split as the MPC loop needs it: `condense_matrices` (A, B, Q, S, R, C, D, indices: when the
/// model or the weights change) and `condense_vectors` (x0, gradients, offsets, bounds: the per-cycle fast path;
/// it reads the source matrices, so it stays right as long as they are the ones condensed last).

#include <cstddef>
#include <type_traits>

#include "legqp/condensing/block_partition.hpp"
#include "legqp/condensing/chain_condenser.hpp"
#include "legqp/qp/ocp_qp.hpp"

namespace legqp {

namespace detail {
// Copies of one stage's matrix part / vector part (used where a stage is not condensed).
template <class A, class B>
void copy_stage_matrices(const A& s, B& d) noexcept {
  d.A = s.A;
  d.B = s.B;
  d.Q = s.Q;
  d.S = s.S;
  d.R = s.R;
  d.C = s.C;
  d.D = s.D;
  d.idxbu = s.idxbu;
  d.idxbx = s.idxbx;
}
template <class A, class B>
void copy_stage_vectors(const A& s, B& d) noexcept {
  d.b = s.b;
  d.q = s.q;
  d.r = s.r;
  d.lbu = s.lbu;
  d.ubu = s.ubu;
  d.lbx = s.lbx;
  d.ubx = s.ubx;
  d.lg = s.lg;
  d.ug = s.ug;
}

// Typed access to the parts of a uniform layout's stage storage: first stage, middle stages, terminal stage.
template <class Src, template <class> class T, class Storage>
auto* middle_stages(Storage& st) noexcept {
  using U = UniformLayoutTraits<Src>;
  using Mid = T<StageShape<U::nx, U::nu, U::nbx, U::nbu, U::ng, U::nx>>;
  using Ptr = std::conditional_t<std::is_const_v<Storage>, const Mid*, Mid*>;
  if constexpr (Src::num_segments == 3) {
    return static_cast<Ptr>(st.template seg<1>().data());
  } else {
    return static_cast<Ptr>(nullptr);  // N = 1: no middle stage
  }
}
}  // namespace detail

/// \brief Partial condensing of `OcpQp<Src>` (a `UniformOcpLayout`) into `OcpQp<PartialCondensedLayout<Src, Np>>`.
///
/// Block b (first original stage k0 = Partition::start(b), L = Partition::length(b) steps) becomes one stage:
/// state x_{k0}, inputs [u_{k0}; ...; u_{k0+L-1}], dynamics to x_{k0+L}; its input boxes stay input boxes, its
/// general rows and the boxes of x_{k0+1..k0+L-1} become general rows on the block's inputs and state. The
/// terminal stage is copied. Np = N is the identity (plain copies).
///
/// \par Allocation
/// none after construction (the workspace is taken here; its largest blocks are heap-allocated once).
template <class Src, int Np>
class PartialCondensing {
  using T = UniformLayoutTraits<Src>;
  static_assert(T::is_uniform, "PartialCondensing: the source layout must be a UniformOcpLayout");

 public:
  using SourceLayout = Src;
  using TargetLayout = PartialCondensedLayout<Src, Np>;
  using Partition = BlockPartition<T::N, Np>;
  using Source = OcpQp<Src>;
  using Target = OcpQp<TargetLayout>;
  using SourceSolution = OcpSolution<Src>;
  using TargetSolution = OcpSolution<TargetLayout>;
  static constexpr int N = T::N;
  static constexpr int num_blocks = Np;
  /// Np = N: nothing is eliminated and the target layout is the source layout.
  static constexpr bool is_identity = (Np == N);
  static_assert(!is_identity || std::is_same_v<TargetLayout, Src>, "PartialCondensing: Np = N must be the identity");

  PartialCondensing() = default;

  /// Matrix and vector part.
  void condense(const Source& src, Target& dst) noexcept {
    condense_matrices(src, dst);
    condense_vectors(src, dst);
  }

  /// Matrix part: condensed A, B, Q, S, R, C, D and the box indices.
  void condense_matrices(const Source& src, Target& dst) noexcept {
    if constexpr (is_identity) {
      for_each_stage([](int, const auto& s, auto& d) { detail::copy_stage_matrices(s, d); }, src.stages, dst.stages);
    } else {
      blocks<0>(src, dst, [&](const auto& first, const auto* mids, int L, auto& d) {
        chain_.matrices(first, mids, no_term(), L, d);
      });
      detail::copy_stage_matrices(src.stages.terminal(), dst.stages.terminal());
    }
  }

  /// Vector part: x0, condensed q, r, b, and the bounds (shifted by the eliminated states' affine part).
  void condense_vectors(const Source& src, Target& dst) noexcept {
    dst.x0 = src.x0;
    if constexpr (is_identity) {
      for_each_stage([](int, const auto& s, auto& d) { detail::copy_stage_vectors(s, d); }, src.stages, dst.stages);
      offset_ = 0.0;
    } else {
      double c = 0.0;
      blocks<0>(src, dst, [&](const auto& first, const auto* mids, int L, auto& d) {
        c += chain_.vectors(first, mids, no_term(), L, src.x0, d);
      });
      detail::copy_stage_vectors(src.stages.terminal(), dst.stages.terminal());
      offset_ = c;
    }
  }

  /// The original variables and multipliers from a solution of the condensed problem.
  void expand(const Source& src, const TargetSolution& dsol, SourceSolution& ssol) const noexcept {
    if constexpr (is_identity) {
      ssol = dsol;
    } else {
      auto* ms = detail::middle_stages<Src, OcpStageSolution>(ssol.stages);
      expand_blocks<0>(src, dsol, ssol, ms);
      auto& ts = ssol.stages.terminal();
      const auto& cs = dsol.stages.terminal();
      ts.x = cs.x;
      ts.lam_lbx = cs.lam_lbx;
      ts.lam_ubx = cs.lam_ubx;
    }
  }

  /// Original objective = condensed objective + this constant (set by condense_vectors).
  [[nodiscard]] double objective_offset() const noexcept { return offset_; }

 private:
  using TermStage = OcpStage<typename T::terminal_shape>;
  static constexpr const TermStage* no_term() noexcept { return nullptr; }

  // Calls f(first stage, middle stages after it, L, condensed stage) for every block, segment by segment.
  template <std::size_t S, class F>
  static void blocks(const Source& src, Target& dst, F&& f) noexcept {
    if constexpr (S + 1 < TargetLayout::num_segments) {
      constexpr int L = TargetLayout::template shape<S>::nu / T::nu;
      const auto* mids = detail::middle_stages<Src, OcpStage>(src.stages);
      auto& seg = dst.stages.template seg<S>();
      if constexpr (S == 0) {
        f(src.stages.template seg<0>()[0], mids, L, seg[0]);
      } else {
        for (int j = 0; j < TargetLayout::template segment<S>::count; ++j) {
          const int k0 = Partition::start(TargetLayout::template offset<S>() + j);
          f(mids[k0 - 1], mids + k0, L, seg[j]);
        }
      }
      blocks<S + 1>(src, dst, f);
    }
  }

  template <std::size_t S, class MS>
  void expand_blocks(const Source& src, const TargetSolution& dsol, SourceSolution& ssol, MS* ms) const noexcept {
    if constexpr (S + 1 < TargetLayout::num_segments) {
      constexpr int L = TargetLayout::template shape<S>::nu / T::nu;
      const auto* mids = detail::middle_stages<Src, OcpStage>(src.stages);
      const auto& seg = dsol.stages.template seg<S>();
      if constexpr (S == 0) {
        chain_.expand(src.stages.template seg<0>()[0], mids, no_term(), L, src.x0, seg[0],
                      ssol.stages.template seg<0>()[0], ms, &ssol.stages.terminal());
      } else {
        for (int j = 0; j < TargetLayout::template segment<S>::count; ++j) {
          const int k0 = Partition::start(TargetLayout::template offset<S>() + j);
          chain_.expand(mids[k0 - 1], mids + k0, no_term(), L, src.x0, seg[j], ms[k0 - 1], ms + k0,
                        &ssol.stages.terminal());
        }
      }
      expand_blocks<S + 1>(src, dsol, ssol, ms);
    }
  }

  detail::ChainCondenser<T::nx, T::nu, T::nbu, T::ng, T::nbx, Partition::max_length, false> chain_;
  double offset_ = 0.0;
};

}  // namespace legqp
