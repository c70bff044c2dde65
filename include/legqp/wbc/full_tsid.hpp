#pragma once
/// \file full_tsid.hpp
/// \brief Full task-space inverse dynamics (ARC-OPT's AccelerationSceneTSID): the QP in
/// x = [nudot (nv); tau (nj); f (3 nf)].
///
/// Equalities (nv + 3 nf rows, fixed): the whole equation of motion M nudot - S' tau - sum_stance J_k' f_k = -h,
/// then per foot the contact constraint J_k nudot = -Jdot_k nu (stance) or f_k = 0 (swing).
/// Inequalities (4 nf rows, fixed): the friction pyramid of each stance foot (empty rows for swing feet).
/// Bounds: |tau| <= effort, the other variables boxed by `WbcSettings::variable_bound`.

#include "legqp/core/solver.hpp"
#include "legqp/qp/dense_qp.hpp"
#include "legqp/robot/go2.hpp"
#include "legqp/wbc/tsid_common.hpp"

namespace legqp {

namespace detail {
template <class Robot>
using FullTsidQp = DenseQp<TreeTopology<Robot>::kNv + TreeTopology<Robot>::kNj + 3 * TreeTopology<Robot>::kNf,
                           TreeTopology<Robot>::kNv + 3 * TreeTopology<Robot>::kNf, 4 * TreeTopology<Robot>::kNf>;
}  // namespace detail

/// \brief Full TSID whole-body controller, DenseQp<nv + nj + 3 nf, nv + 3 nf, 4 nf> (42, 30, 16 for the Go2),
/// solved by `Solver<DenseQp<...>>` (any legqp dense solver). Accessors come from detail::TsidBase.
template <template <class> class Solver, class Robot = Go2>
class FullTsid : public detail::TsidBase<FullTsid<Solver, Robot>, Robot, detail::FullTsidQp<Robot>,
                              Solver<detail::FullTsidQp<Robot>>> {
  using Base = detail::TsidBase<FullTsid<Solver, Robot>, Robot, detail::FullTsidQp<Robot>,
                              Solver<detail::FullTsidQp<Robot>>>;

 public:
  using typename Base::Dyn;
  using typename Base::Input;
  using typename Base::Output;
  static constexpr int kNv = Dyn::kNv, kNj = Dyn::kNj, kNf = Dyn::kNf;
  static constexpr int kTauCol = kNv, kFCol = kNv + kNj;
  static constexpr double kDefaultRegularization = 1e-8;  ///< ARC-OPT's eps for this form
  static_assert(solver_traits<Solver>::accepts_dense, "FullTsid needs a dense solver (one that takes DenseQp)");

  using Base::Base;  // (const WbcSettings& = {}, const SolverSettings& = {})

  /// Evaluates the dynamics and assembles the QP (timed into output().build_time_s).
  void build(const Input& in) noexcept {
    this->start_build(in, kFCol, kDefaultRegularization);
    auto& qp = this->qp_;
    const auto& terms = this->terms_;
    qp.A.template block<kNv, kNv>(0, 0) = terms.dynamics().mass_matrix();
    qp.A.template block<kNj, kNj>(6, kTauCol) = -Mat<kNj, kNj>::Identity();
    terms.minus_contact_jacobians_transposed(qp.A.template block<kNv, 3 * kNf>(0, kFCol), 0, in);
    qp.b.template head<kNv>() = -terms.dynamics().bias_forces();
    terms.contact_rows(qp, kNv, kFCol, in);
    terms.friction_rows(qp, 0, kFCol, this->settings_.mu, in);
    detail::set_variable_box(qp, this->settings_.variable_bound);
    const typename Dyn::VecJ tmax = this->settings_.effort_scale * Dyn::effort_limits();
    qp.lb.template segment<kNj>(kTauCol) = -tmax;
    qp.ub.template segment<kNj>(kTauCol) = tmax;
    this->finish_build();
  }

  /// Solves the QP built last (timed into output().solve_time_s).
  const Output& solve(WarmStart ws = WarmStart::kNone) noexcept {
    if (this->solve_qp(ws, kFCol)) this->out_.tau = this->sol_.x.template segment<kNj>(kTauCol);
    return this->out_;
  }
};

}  // namespace legqp
