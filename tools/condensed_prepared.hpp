#pragma once
/// \file condensed_prepared.hpp
/// \brief Registry runs on condensed problems: partial condensing (1 <= Np < N) with an OCP solver, full
/// condensing (Np = 0) with a dense solver on the fixed-size condensed `DenseQp`, both through the library's
/// `CondensedSolver<Problem, Np, Solver>`: the instantiation and the per-cycle work a controller's
/// `ConvexMpc<N, Np, Solver>` runs. Included by the registry TUs that instantiate them only.
///
/// A timed cold `solve()` is a new problem, as in a control loop whose matrices change every cycle: condensing of
/// the matrices and the vectors, the solve (told that everything changed), the expansion. A timed warm solve is a
/// cycle in which only b_0 moved: the vectors are recondensed, the solver is told that only the bounds changed and
/// starts from the condensed solution of the unperturbed problem, as the sparse runs do. Each part is timed, and
/// accuracy is always that of the expanded solution in the original problem.

#include <algorithm>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "legqp/condensing/condensed_solver.hpp"
#include "dense_prepared.hpp"
#include "ocp_prepared.hpp"
#include "sample_stats.hpp"

namespace legqp::tools {

namespace detail {

/// "--np K is not compiled in" with the levels this build has and the option that adds the others.
inline std::string np_not_compiled(int np, int n) {
  std::string levels;
  with_horizon(n, [&](auto h) { levels = CompiledNp<decltype(h)::value>::names(); });
  return "--np " + std::to_string(np) + " is not compiled in for N = " + std::to_string(n) +
         " (each level is a problem type; this build has Np = " + std::to_string(n) + ", " + levels +
         " and 0; configure with -DLEGQP_EVERY_NP=ON for every level)";
}

/// Times of the three parts of each timed solve; their medians are reported, like solve_us. The samples live
/// in vectors whose capacity is grown in `reserve` (called from the untimed reset), so `add` never allocates
/// while the clock runs.
struct PartTimes {
  std::vector<double> condense_s, solve_s, expand_s;
  PartTimes() { reserve(); }
  void reserve() {
    if (condense_s.size() < condense_s.capacity()) return;
    const std::size_t n = std::max<std::size_t>(1024, 2 * condense_s.capacity());
    condense_s.reserve(n);
    solve_s.reserve(n);
    expand_s.reserve(n);
  }
  void add(double t_condense, double t_solve, double t_expand) {
    condense_s.push_back(t_condense);
    solve_s.push_back(t_solve);
    expand_s.push_back(t_expand);
  }
  void report(RunResult& out) const {
    out.condense_us = median_us(condense_s);
    out.qp_solve_us = median_us(solve_s);
    out.expand_us = median_us(expand_s);
  }

 private:
  static double median_us(std::vector<double> v) { return sample_stats(v).median * 1e6; }
};

/// \brief A registry run of `Solver` on the horizon-N file problem condensed into Np blocks (Np = 0: fully).
template <template <class> class Solver, int N, int Np>
class CondensedPrepared final : public PreparedSolve {
 public:
  using Qp = FileOcpQp<N>;
  using Core = CondensedSolver<Qp, Np, Solver>;
  static_assert(QpSolver<typename Core::QpSolverType>, "a registry entry must satisfy legqp::QpSolver");

  CondensedPrepared(std::shared_ptr<const Qp> qp, const typename Core::Settings& settings, const RunOptions& o)
      : original_(std::move(qp)), target_(original_.get()), core_(std::make_unique<Core>(settings)),
        sol_(std::make_unique<typename Core::Solution>()), warm_(o.warm) {
    if (warm_) {
      warm_from_ = core_->solve(*original_, *sol_, WarmStart::kNone).status;
      start_ = std::make_unique<typename Core::CondensedSolution>(core_->condensed_solution());
    }
    if (warm_ || o.perturb_cold) {
      auto p = std::make_unique<Qp>(*original_);
      perturb_relative(p->template stage<0>().b, o.warm_perturb);
      perturbed_ = std::move(p);
      target_ = perturbed_.get();
    }
  }
  void reset() noexcept override {
    times_.reserve();
    if (warm_) core_->condensed_solution() = *start_;  // same sizes: no allocation
  }
  SolveInfo solve() noexcept override {
    // Warm: the matrices are those of the preparation; the condensed bounds hold b, so they changed.
    const SolveInfo info = warm_ ? core_->solve(*target_, *sol_, WarmStart::kPrimalDual,
                                                ProblemChange{false, false, true})
                                 : core_->solve(*target_, *sol_, WarmStart::kNone);
    times_.add(1e-6 * core_->condense_us(), 1e-6 * core_->solve_us(), 1e-6 * core_->expand_us());
    return info;
  }
  void evaluate(const SolveInfo& info, RunResult& out) const override {
    out.status = info.status;  // judged on the original problem by CondensedSolver, as in ConvexMpc
    out.iterations = info.iterations;
    out.objective = legqp::objective(*target_, *sol_);
    out.kkt = legqp::kkt_residual(*target_, *sol_);
    out.N = N;
    out.np = Np;
    out.warm_start_from = warm_from_;
    times_.report(out);
  }

 private:
  std::shared_ptr<const Qp> original_;
  std::unique_ptr<const Qp> perturbed_;
  const Qp* target_;  // the original, or its perturbed copy for warm runs
  std::unique_ptr<Core> core_;
  std::unique_ptr<typename Core::Solution> sol_;  // expanded solution
  std::unique_ptr<typename Core::CondensedSolution> start_;
  bool warm_;
  Status warm_from_ = Status::kNotRun;
  PartTimes times_;
};

}  // namespace detail

/// A registry run of `Solver` on level `np` of the horizon-N file problem, or null (and `err`) when the level
/// is not compiled in (tools/compiled_np.hpp).
template <template <class> class Solver, int N, class Settings>
std::unique_ptr<PreparedSolve> make_partial_condensed(std::shared_ptr<const FileOcpQp<N>> qp, int np,
                                                      const Settings& s, const RunOptions& o, std::string& err) {
  std::unique_ptr<PreparedSolve> out;
  const bool compiled = with_np<N>(np, [&](auto k) {
    constexpr int K = decltype(k)::value;
    out = std::make_unique<detail::CondensedPrepared<Solver, N, K>>(std::move(qp), s, o);
  });
  if (!compiled) err = detail::np_not_compiled(np, N);
  return out;
}

template <template <class> class Solver, int N, class Settings>
std::unique_ptr<PreparedSolve> make_full_condensed(std::shared_ptr<const FileOcpQp<N>> qp, const Settings& s,
                                                   const RunOptions& o) {
  return std::make_unique<detail::CondensedPrepared<Solver, N, 0>>(std::move(qp), s, o);
}

/// Explicit instantiation of the partial-condensing runs of one OCP solver at one horizon, for use inside
/// `namespace legqp::tools` (one TU each, so that the per-Np instantiations spread over the build's cores).
#define LEGQP_TOOLS_INSTANTIATE_PARTIAL(SOLVER, N, SETTINGS)                                           \
  template std::unique_ptr<PreparedSolve> make_partial_condensed<SOLVER, N, SETTINGS>(                \
      std::shared_ptr<const FileOcpQp<N>>, int, const SETTINGS&, const RunOptions&, std::string&)

/// The same for the full-condensing run of one dense solver at one horizon (registry_full_n*.cpp).
#define LEGQP_TOOLS_INSTANTIATE_FULL(SOLVER, N, SETTINGS)                                                  \
  template std::unique_ptr<PreparedSolve> make_full_condensed<SOLVER, N, SETTINGS>(                       \
      std::shared_ptr<const FileOcpQp<N>>, const SETTINGS&, const RunOptions&)

/// The full-condensing runs of every registered dense solver at one horizon, for a TU that includes their headers
/// (registry_full_n*.cpp, one per horizon).
#define LEGQP_TOOLS_INSTANTIATE_FULL_DENSE_SOLVERS(N)                    \
  LEGQP_TOOLS_INSTANTIATE_FULL(DualActiveSet, N, DualActiveSetSettings);   \
  LEGQP_TOOLS_INSTANTIATE_FULL(GoldfarbIdnani, N, GoldfarbIdnaniSettings); \
  LEGQP_TOOLS_INSTANTIATE_FULL(OnlineActiveSet, N, OnlineActiveSetSettings); \
  LEGQP_TOOLS_INSTANTIATE_FULL(ProxAlm, N, ProxAlmSettings);               \
  LEGQP_TOOLS_INSTANTIATE_FULL(DenseIpm, N, IpmSettings);                  \
  LEGQP_TOOLS_INSTANTIATE_FULL(DenseAdmm, N, AdmmSettings)

}  // namespace legqp::tools
