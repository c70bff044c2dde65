#pragma once
/// \file reduced_tsid.hpp
/// \brief Reduced task-space inverse dynamics (ARC-OPT's AccelerationSceneReducedTSID): the QP in
/// x = [nudot (nv); f (3 nf)], torques recovered afterwards by inverse dynamics.
///
/// Equalities (6 + 3 nf rows, fixed): the floating-base rows of the equation of motion
///   M[0:6] nudot - sum_stance J_k[:, 0:6]' f_k = -h[0:6],
/// then per foot either the contact constraint J_k nudot = -Jdot_k nu (stance) or f_k = 0 (swing).
/// Inequalities (nj + 4 nf rows, fixed): torque limits -tau_max - h_j <= M[6:] nudot - sum J_k[:, 6:]' f_k <=
/// tau_max - h_j, and the friction pyramid of each stance foot (a swing foot's four rows are empty, bounds
/// +-inf). Every variable is boxed by `WbcSettings::variable_bound`. The shape never changes with the contact
/// set, so a solver's memory and warm start carry over from cycle to cycle.

#include "legqp/core/solver.hpp"
#include "legqp/qp/dense_qp.hpp"
#include "legqp/robot/go2.hpp"
#include "legqp/wbc/tsid_common.hpp"

namespace legqp {

namespace detail {
template <class Robot>
using ReducedTsidQp = DenseQp<TreeTopology<Robot>::kNv + 3 * TreeTopology<Robot>::kNf, 6 + 3 * TreeTopology<Robot>::kNf,
                              TreeTopology<Robot>::kNj + 4 * TreeTopology<Robot>::kNf>;
}  // namespace detail

/// \brief Reduced TSID whole-body controller, DenseQp<nv + 3 nf, 6 + 3 nf, nj + 4 nf> (30, 18, 28 for the Go2),
/// solved by `Solver<DenseQp<...>>` (any legqp dense solver). Accessors (output, qp, solution, solver,
/// settings, dynamics) come from detail::TsidBase.
template <template <class> class Solver, class Robot = Go2>
class ReducedTsid
    : public detail::TsidBase<ReducedTsid<Solver, Robot>, Robot, detail::ReducedTsidQp<Robot>,
                              Solver<detail::ReducedTsidQp<Robot>>> {
  using Base = detail::TsidBase<ReducedTsid<Solver, Robot>, Robot, detail::ReducedTsidQp<Robot>,
                              Solver<detail::ReducedTsidQp<Robot>>>;

 public:
  using typename Base::Dyn;
  using typename Base::Input;
  using typename Base::Output;
  static constexpr int kNv = Dyn::kNv, kNj = Dyn::kNj, kNf = Dyn::kNf;
  static constexpr double kDefaultRegularization = 1e-7;  ///< ARC-OPT's eps for this form
  static_assert(solver_traits<Solver>::accepts_dense, "ReducedTsid needs a dense solver (one that takes DenseQp)");

  using Base::Base;  // (const WbcSettings& = {}, const SolverSettings& = {})

  /// Evaluates the dynamics and assembles the QP (timed into output().build_time_s).
  void build(const Input& in) noexcept {
    this->start_build(in, kNv, kDefaultRegularization);
    auto& qp = this->qp_;
    const auto& terms = this->terms_;
    const auto& M = terms.dynamics().mass_matrix();
    const auto& h = terms.dynamics().bias_forces();
    // Floating-base rows of the equation of motion.
    qp.A.template block<6, kNv>(0, 0) = M.template topRows<6>();
    terms.minus_contact_jacobians_transposed(qp.A.template block<6, 3 * kNf>(0, kNv), 0, in);
    qp.b.template head<6>() = -h.template head<6>();
    terms.contact_rows(qp, 6, kNv, in);
    // Torque rows: M[6:] nudot - sum J_j' f = tau - h_j, with |tau| <= effort.
    qp.C.template block<kNj, kNv>(0, 0) = M.template bottomRows<kNj>();
    terms.minus_contact_jacobians_transposed(qp.C.template block<kNj, 3 * kNf>(0, kNv), 6, in);
    const typename Dyn::VecJ tmax = this->settings_.effort_scale * Dyn::effort_limits();
    qp.lg.template head<kNj>() = -tmax - h.template tail<kNj>();
    qp.ug.template head<kNj>() = tmax - h.template tail<kNj>();
    terms.friction_rows(qp, kNj, kNv, this->settings_.mu, in);
    detail::set_variable_box(qp, this->settings_.variable_bound);
    this->finish_build();
  }

  /// Solves the QP built last (timed into output().solve_time_s) and recovers the torques.
  const Output& solve(WarmStart ws = WarmStart::kNone) noexcept {
    if (this->solve_qp(ws, kNv)) {
      // tau = M[6:] nudot + h[6:] - sum_stance J[:, 6:]' f: the torque rows' value plus h (swing columns are zero).
      this->out_.tau.noalias() = this->qp_.C.template topRows<kNj>() * this->sol_.x;
      this->out_.tau += this->terms_.dynamics().bias_forces().template tail<kNj>();
    }
    return this->out_;
  }
};

}  // namespace legqp
