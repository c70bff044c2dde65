#pragma once
/// \file dense_prepared.hpp
/// \brief Registry runs of the dense solvers: `dense_solver_entry` and the run on a dense file it prepares
/// (`detail::DensePrepared`); its fully condensed runs of OCP files are declared here and defined in
/// condensed_prepared.hpp.

#include <memory>
#include <string>
#include <utility>
#include <variant>

#include "compiled_np.hpp"
#include "legqp/core/solver.hpp"
#include "legqp/qp/dense_qp.hpp"
#include "legqp/qp/kkt.hpp"
#include "option_fields.hpp"
#include "prepared_solve.hpp"
#include "problem_instance.hpp"

namespace legqp::tools {

namespace detail {

/// A dense solver template on a runtime-sized dense file.
template <template <class> class Solver>
class DensePrepared final : public PreparedSolve {
 public:
  using Qp = io::DynamicDenseQp;
  using S = Solver<Qp>;
  static_assert(QpSolver<S>, "a registry entry must satisfy legqp::QpSolver");

  DensePrepared(std::shared_ptr<const io::DenseFile> file, const typename S::Settings& settings, const RunOptions& o)
      : file_(std::move(file)),
        target_(file_->qp),
        solver_(std::make_unique<S>(target_.nv(), target_.neq(), target_.nin(), settings)),
        sol_(target_.nv(), target_.neq(), target_.nin()),
        start_(sol_),
        warm_(o.warm) {
    if (warm_) {
      warm_from_ = solver_->solve(target_, sol_, WarmStart::kNone).status;
      start_ = sol_;
    }
    if (warm_ || o.perturb_cold) perturb_relative(target_.g, o.warm_perturb);
  }
  void reset() noexcept override {
    if (warm_) sol_ = start_;  // same sizes: Eigen copies without allocating
  }
  SolveInfo solve() noexcept override {
    return solver_->solve(target_, sol_, warm_ ? WarmStart::kPrimalDual : WarmStart::kNone);
  }
  void evaluate(const SolveInfo& info, RunResult& out) const override {
    out.status = info.status;
    out.iterations = info.iterations;
    out.objective = legqp::objective(target_, sol_.x) + file_->constant;
    out.kkt = legqp::kkt_residual(target_, sol_);
    out.N = 0;
    out.np = 0;
    out.warm_start_from = warm_from_;
  }

 private:
  std::shared_ptr<const io::DenseFile> file_;
  Qp target_;  // a copy: the warm run perturbs it
  std::unique_ptr<S> solver_;
  io::DynamicDenseSolution sol_, start_;
  bool warm_ = false;
  Status warm_from_ = Status::kNotRun;
};

}  // namespace detail

/// A full-condensing run of the dense `Solver` at horizon N (condensed_prepared.hpp).
template <template <class> class Solver, int N, class Settings>
std::unique_ptr<PreparedSolve> make_full_condensed(std::shared_ptr<const FileOcpQp<N>> qp, const Settings& s,
                                                   const RunOptions& o);

/// An entry for a dense solver template `Solver<DenseQp<...>>` constructed as `Solver(nv, neq, nin, settings)`;
/// with `kCondensing`, it also takes OCP files at --np 0 (full condensing).
template <template <class> class Solver, bool kCondensing = false, class Settings>
SolverEntry dense_solver_entry(std::string name, std::string description, Settings base) {
  SolverEntry e;
  e.name = name;
  e.description = std::move(description);
  e.takes_dense = true;
  e.prepare = [name, base](const ProblemInstance& p, const RunOptions& o,
                           std::string& err) -> std::unique_ptr<PreparedSolve> {
    if (!p.is_dense() && (!kCondensing || o.np != 0)) {
      if (!kCondensing) {
        err = "solver '" + name + "' takes dense problems (--dense) only";
      } else if (o.np < 0) {
        err = "solver '" + name + "' takes dense problems: give --dense FILE, or --ocp FILE with --np 0 (full "
              "condensing)";
      } else {
        err = "solver '" + name + "' takes dense problems, and --np " + std::to_string(o.np) +
              " keeps a stage-wise OCP QP: use --np 0 (full condensing) or an OCP solver (ipm:MODE, admm)";
      }
      return nullptr;
    }
    Settings s = base;
    if (!apply_options(s, o, name, err)) return nullptr;
    std::unique_ptr<PreparedSolve> out;
    if constexpr (kCondensing) {
      if (p.is_ocp()) {
        with_horizon(p.N, [&](auto h) {
          constexpr int n = decltype(h)::value;
          out = make_full_condensed<Solver, n>(std::get<std::shared_ptr<const FileOcpQp<n>>>(p.data), s, o);
        });
        return out;
      }
    }
    return std::make_unique<detail::DensePrepared<Solver>>(std::get<std::shared_ptr<const io::DenseFile>>(p.data), s,
                                                           o);
  };
  return e;
}

}  // namespace legqp::tools
