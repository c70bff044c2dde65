#pragma once
/// \file constraint_sides.hpp
/// \brief The inequality sides of a block of constraint rows in one stacked vector with a mask (HPIPM's d and
/// d_mask), and the one map from a row to its two sides and to what the row reads.
///
/// A block has nh = nb0 + nb1 + ng rows ordered [box rows on a first variable (nb0); box rows on a second
/// variable (nb1); general rows (ng)]: a RiccatiIpm stage's are [inputs (u(idxbu)); states (x(idxbx));
/// C x + D u], DenseIpm's [x; none; C x]. Row i has the lower side i and the upper side nh + i, so
/// d = [lo (nh); up (nh)], and `mask` is 1 on a side that is a constraint and 0 on one that is not (an infinite
/// bound, or a row the structure analysis eliminated). Every vector over the sides (slacks, multipliers, their
/// residuals and steps) uses the same order.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "legqp/core/numeric.hpp"
#include "legqp/core/storage.hpp"

namespace legqp {

/// Which block of a ConstraintSides a row belongs to.
enum class SideRowKind { kBox0, kBox1, kGeneral };

/// A row of a ConstraintSides block: its block, and its index within that block (for a box row the entry of the
/// box's index vector that names the variable; for a general row the row of C, D).
struct SideRow {
  SideRowKind kind;
  int index;
};

/// \brief The sides of a block of constraint rows [box rows on a first variable (NB0); on a second (NB1); general
/// rows (NG)] stacked as d = [lower sides; upper sides] with the mask of those that are constraints (see
/// constraint_sides.hpp's file comment). Sizes are template parameters (Dynamic allowed: then given to the
/// constructor); storage is fixed-size where it fits and allocated once, in the constructor, where it does not.
/// d is filled from the problem's bound vectors once per solve (when the bounds may have changed).
template <int NB0, int NB1, int NG>
struct ConstraintSides {
  static constexpr bool kFixedSize = NB0 != Dynamic && NB1 != Dynamic && NG != Dynamic;
  static constexpr int NH = kFixedSize ? NB0 + NB1 + NG : Dynamic;  ///< rows
  static constexpr int NC = kFixedSize ? 2 * NH : Dynamic;          ///< sides

  BigVec<NC> d;     ///< the bounds: lower sides of the nh rows, then their upper sides
  BigVec<NC> mask;  ///< 1 on a side that is a constraint, 0 on one that is not

  explicit ConstraintSides(int nb0 = NB0, int nb1 = NB1, int ng = NG)
      : nb0_(size_or(NB0, nb0)), nb1_(size_or(NB1, nb1)), ng_(size_or(NG, ng)) {
    allocate(d, 2 * rows());
    allocate(mask, 2 * rows());
  }

  // Compile-time sizes where they are known: the loops over a stage's sides then have fixed bounds.
  [[nodiscard]] int box0_rows() const noexcept {
    if constexpr (NB0 != Dynamic) return NB0;
    else return nb0_;
  }
  [[nodiscard]] int box1_rows() const noexcept {
    if constexpr (NB1 != Dynamic) return NB1;
    else return nb1_;
  }
  [[nodiscard]] int general_rows() const noexcept {
    if constexpr (NG != Dynamic) return NG;
    else return ng_;
  }
  [[nodiscard]] int rows() const noexcept {
    if constexpr (NH != Dynamic) return NH;
    else return nb0_ + nb1_ + ng_;
  }

  // ---- the row-to-side map -------------------------------------------------------------------------------
  /// Index of row i's lower side.
  [[nodiscard]] static int lower(int i) noexcept { return i; }
  /// Index of row i's upper side.
  [[nodiscard]] int upper(int i) const noexcept { return rows() + i; }
  /// What row i reads: its block and its index there.
  [[nodiscard]] SideRow row(int i) const noexcept {
    if (i < box0_rows()) return {SideRowKind::kBox0, i};
    if (i < box0_rows() + box1_rows()) return {SideRowKind::kBox1, i - box0_rows()};
    return {SideRowKind::kGeneral, i - box0_rows() - box1_rows()};
  }
  /// Row i's lower bound.
  [[nodiscard]] double lo(int i) const noexcept { return d[i]; }
  /// Row i's upper bound.
  [[nodiscard]] double up(int i) const noexcept { return d[rows() + i]; }

  /// Stacks per-block vectors over the rows' lower (l*) and upper (u*) sides into `v` in the sides' order.
  template <class V, class L0, class U0, class L1, class U1, class LG, class UG>
  void stack(V& v, const L0& l0, const U0& u0, const L1& l1, const U1& u1, const LG& lg, const UG& ug) const noexcept {
    const int h = rows();
    block<NB0>(v, 0, box0_rows()) = l0;
    block<NB1>(v, box0_rows(), box1_rows()) = l1;
    block<NG>(v, box0_rows() + box1_rows(), general_rows()) = lg;
    block<NB0>(v, h, box0_rows()) = u0;
    block<NB1>(v, h + box0_rows(), box1_rows()) = u1;
    block<NG>(v, h + box0_rows() + box1_rows(), general_rows()) = ug;
  }
  /// The inverse of `stack`: the per-block parts of a vector over the sides.
  template <class V, class L0, class U0, class L1, class U1, class LG, class UG>
  void unstack(const V& v, L0& l0, U0& u0, L1& l1, U1& u1, LG& lg, UG& ug) const noexcept {
    const int h = rows();
    l0 = block<NB0>(v, 0, box0_rows());
    l1 = block<NB1>(v, box0_rows(), box1_rows());
    lg = block<NG>(v, box0_rows() + box1_rows(), general_rows());
    u0 = block<NB0>(v, h, box0_rows());
    u1 = block<NB1>(v, h + box0_rows(), box1_rows());
    ug = block<NG>(v, h + box0_rows() + box1_rows(), general_rows());
  }
  /// `stack` of a block without second box rows (NB1 = 0).
  template <class V, class L0, class U0, class LG, class UG>
    requires(NB1 == 0)
  void stack(V& v, const L0& l0, const U0& u0, const LG& lg, const UG& ug) const noexcept {
    block<NB0>(v, 0, box0_rows()) = l0;
    block<NG>(v, box0_rows(), general_rows()) = lg;
    block<NB0>(v, rows(), box0_rows()) = u0;
    block<NG>(v, rows() + box0_rows(), general_rows()) = ug;
  }
  /// `unstack` of a block without second box rows (NB1 = 0).
  template <class V, class L0, class U0, class LG, class UG>
    requires(NB1 == 0)
  void unstack(const V& v, L0& l0, U0& u0, LG& lg, UG& ug) const noexcept {
    l0 = block<NB0>(v, 0, box0_rows());
    lg = block<NG>(v, box0_rows(), general_rows());
    u0 = block<NB0>(v, rows(), box0_rows());
    ug = block<NG>(v, rows() + box0_rows(), general_rows());
  }

  /// A vector over the rows (one entry per row, in the rows' order) split into its three blocks; fixed sizes only
  /// (a solver's stage, e.g. OcpAdmm's one value per row, which has no ConstraintSides of its own).
  template <class V, class B0, class B1, class G>
    requires(kFixedSize)
  static void split_rows(const V& v, B0& b0, B1& b1, G& g) noexcept {
    b0 = v.template segment<NB0>(0);
    b1 = v.template segment<NB1>(NB0);
    g = v.template segment<NG>(NB0 + NB1);
  }

  // ---- the mask --------------------------------------------------------------------------------------------
  /// Row i's sides are constraints where its bounds are finite.
  void mask_finite(int i) noexcept {
    mask[i] = finite_lower(d[i]) ? 1.0 : 0.0;
    mask[upper(i)] = finite_upper(d[upper(i)]) ? 1.0 : 0.0;
  }
  /// Row i is no constraint (eliminated): neither side is.
  void unmask_row(int i) noexcept { mask[i] = mask[upper(i)] = 0.0; }
  /// Whether neither side of row i is a constraint.
  [[nodiscard]] bool row_unmasked(int i) const noexcept { return mask[i] == 0.0 && mask[upper(i)] == 0.0; }
  /// How many sides are constraints.
  [[nodiscard]] int count() const noexcept {
    int n = 0;
    for (int i = 0; i < 2 * rows(); ++i) n += mask[i] != 0.0 ? 1 : 0;
    return n;
  }
  /// Largest |bound| of a side that is a constraint (0 when none is).
  [[nodiscard]] double largest_bound() const noexcept {
    double m = 0.0;
    for (int i = 0; i < 2 * rows(); ++i)
      if (mask[i] != 0.0) m = std::max(m, std::abs(d[i]));
    return m;
  }

 private:
  // The n entries of v from `offset`, a fixed-size segment where N is known.
  template <int N, class V>
  static auto block(V& v, int offset, int n) noexcept {
    if constexpr (N != Dynamic) {
      (void)n;
      return v.template segment<N>(offset);
    } else {
      return v.segment(offset, n);
    }
  }

  int nb0_, nb1_, ng_;
};

}  // namespace legqp
