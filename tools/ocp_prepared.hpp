#pragma once
/// \file ocp_prepared.hpp
/// \brief Registry runs of the OCP solvers: `ocp_solver_entry` and the sparse run it prepares
/// (`detail::OcpPrepared`); its partially condensed runs are declared here and defined in condensed_prepared.hpp.

#include <memory>
#include <string>
#include <utility>
#include <variant>

#include "compiled_np.hpp"
#include "legqp/core/solver.hpp"
#include "legqp/qp/kkt.hpp"
#include "option_fields.hpp"
#include "prepared_solve.hpp"
#include "problem_instance.hpp"

namespace legqp::tools {

namespace detail {

/// An OCP solver template on the reference layout of horizon N, run sparse.
template <template <class> class Solver, int N>
class OcpPrepared final : public PreparedSolve {
 public:
  using Qp = FileOcpQp<N>;
  using S = Solver<Qp>;
  static_assert(QpSolver<S>, "a registry entry must satisfy legqp::QpSolver");

  OcpPrepared(std::shared_ptr<const Qp> qp, const typename S::Settings& settings, const RunOptions& o)
      : original_(std::move(qp)),
        solver_(std::make_unique<S>(settings)),
        sol_(std::make_unique<typename S::Solution>()),
        warm_(o.warm) {
    target_ = original_.get();
    if (warm_) {
      const SolveInfo first = solver_->solve(*original_, *sol_, WarmStart::kNone);
      warm_from_ = first.status;
      start_ = std::make_unique<typename S::Solution>(*sol_);
    }
    if (warm_ || o.perturb_cold) {
      auto perturbed = std::make_unique<Qp>(*original_);
      perturb_relative(perturbed->template stage<0>().b, o.warm_perturb);
      perturbed_ = std::move(perturbed);
      target_ = perturbed_.get();
    }
  }
  void reset() noexcept override {
    if (warm_) *sol_ = *start_;
  }
  // A warm run's problem differs from the one solved before only in b, which it declares (as a controller would);
  // a cold run declares nothing, so that it pays for every check.
  SolveInfo solve() noexcept override {
    if (!warm_) return solver_->solve(*target_, *sol_, WarmStart::kNone);
    return solve_declaring(*solver_, *target_, *sol_, WarmStart::kPrimalDual, ProblemChange::vectors_only());
  }
  void evaluate(const SolveInfo& info, RunResult& out) const override {
    out.status = info.status;
    out.iterations = info.iterations;
    out.objective = legqp::objective(*target_, *sol_);
    out.kkt = legqp::kkt_residual(*target_, *sol_);
    out.N = N;
    out.np = N;
    out.warm_start_from = warm_from_;
  }

 private:
  std::shared_ptr<const Qp> original_;
  std::unique_ptr<const Qp> perturbed_;
  const Qp* target_ = nullptr;
  std::unique_ptr<S> solver_;
  std::unique_ptr<typename S::Solution> sol_, start_;
  bool warm_ = false;
  Status warm_from_ = Status::kNotRun;
};

}  // namespace detail

/// Partial-condensing runs of `Solver` at horizon N: null with the reason in `err` when Np is not compiled in
/// (condensed_prepared.hpp; explicitly instantiated per solver and horizon in registry_partial_*.cpp).
template <template <class> class Solver, int N, class Settings>
std::unique_ptr<PreparedSolve> make_partial_condensed(std::shared_ptr<const FileOcpQp<N>> qp, int np,
                                                      const Settings& s, const RunOptions& o, std::string& err);
/// An entry for an OCP solver template `Solver<OcpQp<L>>` constructed from its Settings; with `kCondensing`,
/// 1 <= --np < N partially condenses first.
template <template <class> class Solver, bool kCondensing = false, class Settings>
SolverEntry ocp_solver_entry(std::string name, std::string description, Settings base) {
  SolverEntry e;
  e.name = name;
  e.description = std::move(description);
  e.takes_ocp = true;
  e.prepare = [name, base](const ProblemInstance& p, const RunOptions& o,
                           std::string& err) -> std::unique_ptr<PreparedSolve> {
    if (!p.is_ocp()) {
      err = "solver '" + name + "' takes OCP problems (--ocp), not dense ones";
      return nullptr;
    }
    if (o.np > p.N) {
      err = "--np " + std::to_string(o.np) + " is more blocks than the horizon has: at most N = " + std::to_string(p.N);
      return nullptr;
    }
    if (o.np == 0) {
      err = "solver '" + name + "' takes stage-wise OCP problems (--np 1.." + std::to_string(p.N) +
            "); --np 0 fully condenses into a dense QP: choose a dense solver (--list), e.g. dense-ipm:balance";
      return nullptr;
    }
    const bool condensed = o.np > 0 && o.np != p.N;
    if (condensed && !kCondensing) {
      err = "solver '" + name + "' runs sparse problems only (--np " + std::to_string(p.N) + " or leave it out)";
      return nullptr;
    }
    Settings s = base;
    if (!apply_options(s, o, name, err)) return nullptr;
    std::unique_ptr<PreparedSolve> out;
    with_horizon(p.N, [&](auto h) {
      constexpr int n = decltype(h)::value;
      const auto& qp = std::get<std::shared_ptr<const FileOcpQp<n>>>(p.data);
      if constexpr (kCondensing) {
        if (condensed) {
          std::string why;
          out = make_partial_condensed<Solver, n>(qp, o.np, s, o, why);
          if (!out) err = "solver '" + name + "': " + why;
          return;
        }
      }
      out = std::make_unique<detail::OcpPrepared<Solver, n>>(qp, s, o);
    });
    return out;
  };
  return e;
}

}  // namespace legqp::tools
