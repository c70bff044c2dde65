#pragma once
/// \file condensed_prepared.hpp
/// \brief Registry runs on condensed problems: partial condensing (1 <= Np < N) with an OCP solver, full
/// condensing (Np = 0) with a dense solver. Included by the registry TUs that instantiate them only.
///
/// One timed `solve()` is condense_vectors + solve + expand (the MPC loop's per-cycle work; the matrix part is
/// condensed once at preparation), and each part is timed. Accuracy is always that of the expanded solution in
/// the original problem. Warm runs warm-start the condensed solve from the condensed solution of the
/// unperturbed problem, as the sparse runs do.

#include <algorithm>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "legqp/condensing/full_condensing.hpp"
#include "legqp/condensing/partial_condensing.hpp"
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

/// \brief What the condensed runs share: the original problem (the file's, or a perturbed copy for warm runs),
/// the expanded solution judged on it, and the timing of the parts.
template <int N>
class CondensedRun : public PreparedSolve {
 public:
  using Src = io::MpcFileLayout<N>;
  using Qp = FileOcpQp<N>;

  void evaluate(const SolveInfo& info, RunResult& out) const override {
    out.iterations = info.iterations;
    out.objective = legqp::objective(*target_, *sol_);
    out.kkt = legqp::kkt_residual(*target_, *sol_);
    // The status contract on the original problem, as ConvexMpc applies it.
    SolveInfo judged = info;
    apply_contract(judged, out.kkt, tol_);
    out.status = judged.status;
    out.N = N;
    out.np = np_;
    out.warm_start_from = warm_from_;
    times_.report(out);
  }

 protected:
  CondensedRun(std::shared_ptr<const Qp> qp, int np, bool warm)
      : original_(std::move(qp)), target_(original_.get()), sol_(std::make_unique<OcpSolution<Src>>()),
        np_(np), warm_(warm) {}
  // Warm runs: after the cold solve of the original, the timed solves are on a perturbed copy.
  void perturb(double delta) {
    auto p = std::make_unique<Qp>(*original_);
    perturb_relative(p->template stage<0>().b, delta);
    perturbed_ = std::move(p);
    target_ = perturbed_.get();
  }
  [[nodiscard]] WarmStart warm_start() const noexcept { return warm_ ? WarmStart::kPrimalDual : WarmStart::kNone; }

  std::shared_ptr<const Qp> original_;
  std::unique_ptr<const Qp> perturbed_;
  const Qp* target_;
  std::unique_ptr<OcpSolution<Src>> sol_;  // expanded solution
  int np_;
  bool warm_;
  Status warm_from_ = Status::kNotRun;
  KktTolerance tol_;  // the solver's kkt_tolerance(), set by the derived constructor
  PartTimes times_;
};

/// An OCP solver on the reference layout of horizon N partially condensed into Np blocks.
template <template <class> class Solver, int N, int Np>
class PartialPrepared final : public CondensedRun<N> {
  using Base = CondensedRun<N>;

 public:
  using Cond = PartialCondensing<typename Base::Src, Np>;
  using CQp = typename Cond::Target;
  using S = Solver<CQp>;
  static_assert(QpSolver<S>, "a registry entry must satisfy legqp::QpSolver");

  PartialPrepared(std::shared_ptr<const FileOcpQp<N>> qp, const typename S::Settings& settings, const RunOptions& o)
      : Base(std::move(qp), Np, o.warm),
        cond_(std::make_unique<Cond>()),
        cqp_(std::make_unique<CQp>()),
        solver_(std::make_unique<S>(settings)),
        csol_(std::make_unique<typename S::Solution>()) {
    cond_->condense(*this->original_, *cqp_);  // matrices once; vectors again in every timed solve
    this->tol_ = solver_->kkt_tolerance();
    if (this->warm_) {
      this->warm_from_ = solver_->solve(*cqp_, *csol_, WarmStart::kNone).status;
      start_ = std::make_unique<typename S::Solution>(*csol_);
    }
    if (this->warm_ || o.perturb_cold) this->perturb(o.warm_perturb);
  }
  void reset() noexcept override {
    this->times_.reserve();
    if (this->warm_) *csol_ = *start_;
  }
  SolveInfo solve() noexcept override {
    Stopwatch clock;
    cond_->condense_vectors(*this->target_, *cqp_);
    const double t1 = clock.elapsed();
    // Warm: the condensed matrices are those of the preparation; the condensed bounds hold b, so they changed.
    const SolveInfo info =
        this->warm_ ? solve_declaring(*solver_, *cqp_, *csol_, this->warm_start(), ProblemChange{false, false, true})
                    : solver_->solve(*cqp_, *csol_, this->warm_start());
    const double t2 = clock.elapsed();
    cond_->expand(*this->target_, *csol_, *this->sol_);
    this->times_.add(t1, t2 - t1, clock.elapsed() - t2);
    return info;
  }

 private:
  std::unique_ptr<Cond> cond_;
  std::unique_ptr<CQp> cqp_;
  std::unique_ptr<S> solver_;
  std::unique_ptr<typename S::Solution> csol_, start_;
};

/// A dense solver on the fully condensed reference problem of horizon N. The condensed QP is copied, sized
/// once at preparation, into the runtime-sized `io::DynamicDenseQp` the dense entries already instantiate
/// (matrices at preparation, vectors in each solve, counted in condense_us; the solution copy back is
/// counted in expand_us): one instantiation of each dense solver serves the files and every horizon.
template <template <class> class Solver, int N>
class FullPrepared final : public CondensedRun<N> {
  using Base = CondensedRun<N>;

 public:
  using Full = FullCondensing<typename Base::Src>;
  using DQp = io::DynamicDenseQp;
  using S = Solver<DQp>;
  static_assert(QpSolver<S>, "a registry entry must satisfy legqp::QpSolver");

  FullPrepared(std::shared_ptr<const FileOcpQp<N>> qp, const typename S::Settings& settings, const RunOptions& o)
      : Base(std::move(qp), 0, o.warm),
        cond_(std::make_unique<Full>()),
        fqp_(std::make_unique<typename Full::Target>()),
        fsol_(std::make_unique<typename Full::TargetSolution>()),
        dqp_(fqp_->nv(), fqp_->neq(), fqp_->nin()),
        solver_(std::make_unique<S>(dqp_.nv(), dqp_.neq(), dqp_.nin(), settings)),
        dsol_(dqp_.nv(), dqp_.neq(), dqp_.nin()),
        start_(dsol_) {
    cond_->condense(*this->original_, *fqp_);
    this->tol_ = solver_->kkt_tolerance();
    dqp_.H = fqp_->H;
    dqp_.A = fqp_->A;
    dqp_.C = fqp_->C;
    copy_vectors();
    if (this->warm_) {
      this->warm_from_ = solver_->solve(dqp_, dsol_, WarmStart::kNone).status;
      start_ = dsol_;
    }
    if (this->warm_ || o.perturb_cold) this->perturb(o.warm_perturb);
  }
  void reset() noexcept override {
    this->times_.reserve();
    if (this->warm_) dsol_ = start_;  // same sizes: no allocation
  }
  SolveInfo solve() noexcept override {
    Stopwatch clock;
    cond_->condense_vectors(*this->target_, *fqp_);
    copy_vectors();
    const double t1 = clock.elapsed();
    const SolveInfo info = solver_->solve(dqp_, dsol_, this->warm_start());
    const double t2 = clock.elapsed();
    fsol_->x = dsol_.x;
    fsol_->y = dsol_.y;
    fsol_->lam_lg = dsol_.lam_lg;
    fsol_->lam_ug = dsol_.lam_ug;
    fsol_->lam_lb = dsol_.lam_lb;
    fsol_->lam_ub = dsol_.lam_ub;
    cond_->expand(*this->target_, *fsol_, *this->sol_);
    this->times_.add(t1, t2 - t1, clock.elapsed() - t2);
    return info;
  }

 private:
  // Same sizes on both sides: Eigen assigns without allocating.
  void copy_vectors() noexcept {
    dqp_.g = fqp_->g;
    dqp_.b = fqp_->b;
    dqp_.lg = fqp_->lg;
    dqp_.ug = fqp_->ug;
    dqp_.lb = fqp_->lb;
    dqp_.ub = fqp_->ub;
  }

  std::unique_ptr<Full> cond_;
  std::unique_ptr<typename Full::Target> fqp_;
  std::unique_ptr<typename Full::TargetSolution> fsol_;
  DQp dqp_;
  std::unique_ptr<S> solver_;
  io::DynamicDenseSolution dsol_, start_;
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
    out = std::make_unique<detail::PartialPrepared<Solver, N, K>>(std::move(qp), s, o);
  });
  if (!compiled) err = detail::np_not_compiled(np, N);
  return out;
}

template <template <class> class Solver, int N, class Settings>
std::unique_ptr<PreparedSolve> make_full_condensed(std::shared_ptr<const FileOcpQp<N>> qp, const Settings& s,
                                                   const RunOptions& o) {
  return std::make_unique<detail::FullPrepared<Solver, N>>(std::move(qp), s, o);
}

/// Explicit instantiation of the partial-condensing runs of one OCP solver at one horizon, for use inside
/// `namespace legqp::tools` (one TU each, so that the per-Np instantiations spread over the build's cores).
#define LEGQP_TOOLS_INSTANTIATE_PARTIAL(SOLVER, N, SETTINGS)                                           \
  template std::unique_ptr<PreparedSolve> make_partial_condensed<SOLVER, N, SETTINGS>(                \
      std::shared_ptr<const FileOcpQp<N>>, int, const SETTINGS&, const RunOptions&, std::string&)

}  // namespace legqp::tools
