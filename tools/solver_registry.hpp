#pragma once
/// \file solver_registry.hpp
/// \brief The runtime solver table of the CLI and the benchmarks: name -> a statically instantiated solver.
///
/// This is the only runtime dispatch in legqp, and it sits on top of the static types: every entry is a
/// solver template instantiated for each compiled problem type (`CompiledHorizons`, dense files), wrapped in
/// a `PreparedSolve` whose virtual calls happen outside the solver. The library itself never includes this.
///
/// The entries are instantiated in two translation units, `registry_ocp.cpp` and `registry_dense.cpp` (library
/// `legqp_solver_registry`), so the heavy templates compile once, in parallel, for the CLI and the benchmark.
/// Adding a solver: in the matching .cpp, include its header, specialise `OptionFields` for its Settings (if new,
/// in registry_options.hpp when two TUs need it), and add one `out.push_back(ocp_solver_entry<Template>(...))` (or
/// `dense_solver_entry`) line.
///
/// Condensing (`RunOptions::np`): an OCP entry made with `kWithCondensing` runs 1 <= Np < N through
/// `PartialCondensing` (levels in compiled_np.hpp, instantiated in registry_partial_*.cpp); a dense entry made
/// with `kWithCondensing` runs an OCP file at Np = 0 through `FullCondensing`. Two entries of one name, one per
/// kind, are merged into one entry that takes both (`admm`: OcpAdmm, and DenseAdmm for Np = 0 and dense files).

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "legqp/core/solver.hpp"
#include "legqp/core/timer.hpp"
#include "legqp/qp/dense_qp.hpp"
#include "legqp/qp/kkt.hpp"
#include "compiled_np.hpp"
#include "problem_instance.hpp"

namespace legqp::tools {

/// \brief How a problem is run: what the CLI options and benchmark rows set.
struct RunOptions {
  bool warm = false;          ///< time warm-started solves of a perturbed problem (see `PreparedSolve`)
  double warm_perturb = 1e-2; ///< relative perturbation of the warm problem (0 = re-solve the same problem)
  /// Cold solves of the perturbed problem (the one a warm run solves): the cold row beside a warm one.
  bool perturb_cold = false;
  int np = -1;                ///< condensing blocks for OCP problems: -1 or N sparse, 1..N-1 partial, 0 full
  double tol = 0.0;           ///< > 0: the solver's tolerances (all of them) set to this
  int max_iter = 0;           ///< > 0: the solver's iteration limit
  bool polish = false;        ///< ask for the solver's solution polishing (where it has one)
};

/// \brief Effort and accuracy of one run, as the CLI prints it and the benchmark tabulates it.
struct RunResult {
  std::string solver;
  Status status = Status::kNotRun;
  int iterations = 0;
  double objective = 0.0;   ///< objective of the returned point (dense files: the file's constant included)
  KktResidual kkt;          ///< `legqp::kkt_residual` on the original (uncondensed) problem that was solved
  int N = 0;                ///< horizon (0 for dense files)
  int np = 0;               ///< condensing blocks used (N: sparse, 0: fully condensed, dense files: 0)
  double condense_us = 0.0; ///< condense_vectors time inside one timed solve (median; 0 without condensing)
  double qp_solve_us = 0.0; ///< the solver's time inside one timed solve of a condensed run (median; 0 sparse)
  double expand_us = 0.0;   ///< expansion time inside one timed solve (median; 0 without condensing)
  Status warm_start_from = Status::kNotRun;  ///< status of the cold solve the warm start comes from
};

/// \brief A solver bound to one problem, with every allocation done: the unit the tools time.
///
/// Cold: each `solve()` starts from scratch on the problem as loaded.
/// Warm: at preparation the problem is solved once cold; the problem then solved is a copy perturbed by
/// `RunOptions::warm_perturb` (OCP: stage-0 b, which holds A x0 since x0 is eliminated; dense: the gradient g),
/// and each `solve()` is warm-started (`WarmStart::kPrimalDual`) from the unperturbed solution, which `reset()`
/// puts back. That is how ../shared/data/ocp/README.md measured HPIPM's and the peers' warm starts.
class PreparedSolve {
 public:
  virtual ~PreparedSolve() = default;
  /// Untimed: restores the starting point (warm) or does nothing (cold).
  virtual void reset() noexcept = 0;
  /// Timed: one solve (with condensing and expansion where the entry condenses).
  virtual SolveInfo solve() noexcept = 0;
  /// Accuracy of the last solution on the original problem, and the run's metadata.
  virtual void evaluate(const SolveInfo& info, RunResult& out) const = 0;
};

/// What a registry entry's `prepare` returns: null with a message in `err` when it cannot run the problem.
using PrepareFn = std::function<std::unique_ptr<PreparedSolve>(const ProblemInstance&, const RunOptions&, std::string& err)>;

/// \brief One named solver configuration.
struct SolverEntry {
  std::string name;         ///< "ipm:speed": family ':' variant
  std::string description;  ///< one line for --list
  bool takes_ocp = false;   ///< accepts OCP problem files
  bool takes_dense = false; ///< accepts dense problem files
  PrepareFn prepare;
};

/// \brief Which Settings fields the generic options set: `tol` (every tolerance --tol sets), `max_iter`
/// (the iteration limit), and optionally `polish` (a bool). Specialise it for each new Settings type.
template <class Settings>
struct OptionFields;

/// Applies --tol, --max-iter and --polish to a solver's settings; false with a message when one does not apply.
template <class Settings>
bool apply_options(Settings& s, const RunOptions& o, const std::string& name, std::string& err) {
  using F = OptionFields<Settings>;
  if (o.tol > 0.0)
    for (auto field : F::tol) s.*field = o.tol;
  if (o.max_iter > 0) s.*F::max_iter = o.max_iter;
  if constexpr (requires { F::polish; }) {
    s.*F::polish = o.polish;
  } else if (o.polish) {
    err = "solver '" + name + "' has no polishing step (--polish)";
    return false;
  }
  return true;
}

namespace detail {

/// Perturbs v componentwise by a relative amount with alternating signs, so that no direction is favoured.
template <class V>
void perturb_relative(V& v, double delta) {
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] *= 1.0 + (i % 2 == 0 ? delta : -delta);
}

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

/// Partial-condensing runs of `Solver` at horizon N: null with the reason in `err` when Np is not compiled in
/// (condensed_prepared.hpp; explicitly instantiated per solver and horizon in registry_partial_*.cpp).
template <template <class> class Solver, int N, class Settings>
std::unique_ptr<PreparedSolve> make_partial_condensed(std::shared_ptr<const FileOcpQp<N>> qp, int np,
                                                      const Settings& s, const RunOptions& o, std::string& err);
/// A full-condensing run of the dense `Solver` at horizon N (condensed_prepared.hpp).
template <template <class> class Solver, int N, class Settings>
std::unique_ptr<PreparedSolve> make_full_condensed(std::shared_ptr<const FileOcpQp<N>> qp, const Settings& s,
                                                   const RunOptions& o);

/// Template argument of the entry makers: the entry also runs condensed problems (see the file comment).
inline constexpr bool kWithCondensing = true;

namespace detail {
/// "--np K is not compiled in" with the levels this build has and the option that adds the others.
inline std::string np_not_compiled(int np, int n) {
  std::string levels;
  with_horizon(n, [&](auto h) { levels = CompiledNp<decltype(h)::value>::names(); });
  return "--np " + std::to_string(np) + " is not compiled in for N = " + std::to_string(n) +
         " (each level is a problem type; this build has Np = " + std::to_string(n) + ", " + levels +
         " and 0; configure with -DLEGQP_EVERY_NP=ON for every level)";
}
}  // namespace detail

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

/// Merges entries of the same name, one taking OCP and one taking dense problems, into one entry taking both:
/// dense files and --np 0 go to the dense part, other OCP runs to the OCP part.
inline void merge_entries_of_both_kinds(std::vector<SolverEntry>& v) {
  for (std::size_t i = 0; i < v.size(); ++i)
    for (std::size_t j = i + 1; j < v.size();) {
      SolverEntry &a = v[i], &b = v[j];
      if (a.name != b.name || a.takes_ocp == b.takes_ocp || a.takes_dense == b.takes_dense) {
        ++j;
        continue;
      }
      SolverEntry& ocp = a.takes_ocp ? a : b;
      SolverEntry& dense = a.takes_ocp ? b : a;
      PrepareFn prepare = [o = ocp.prepare, d = dense.prepare](const ProblemInstance& p, const RunOptions& opt,
                                                                std::string& err) {
        return p.is_dense() || opt.np == 0 ? d(p, opt, err) : o(p, opt, err);
      };
      a.description = ocp.description + "; dense QPs and --np 0: " + dense.description;
      a.takes_ocp = a.takes_dense = true;
      a.prepare = std::move(prepare);
      v.erase(v.begin() + static_cast<std::ptrdiff_t>(j));
    }
}

/// Appends the OCP solvers' entries (registry_ocp.cpp).
void add_ocp_solvers(std::vector<SolverEntry>& out);
/// Appends the dense solvers' entries (registry_dense.cpp).
void add_dense_solvers(std::vector<SolverEntry>& out);

/// Builds the table. Order is the order of --list and of the benchmark table.
inline std::vector<SolverEntry> make_registry() {
  std::vector<SolverEntry> registry;
  add_ocp_solvers(registry);
  add_dense_solvers(registry);
  merge_entries_of_both_kinds(registry);
  return registry;
}

/// The table, built once.
inline const std::vector<SolverEntry>& solver_registry() {
  static const std::vector<SolverEntry> registry = make_registry();
  return registry;
}

/// The entry of a name, or null.
inline const SolverEntry* find_solver(std::string_view name) {
  for (const auto& e : solver_registry())
    if (e.name == name) return &e;
  return nullptr;
}

/// Every registered name, comma-separated (for messages).
inline std::string solver_names() {
  std::string s;
  for (const auto& e : solver_registry()) s += (s.empty() ? "" : ", ") + e.name;
  return s;
}

/// Median and 90th percentile (nearest rank) of samples; 0 for none. Sorts its argument.
struct SampleStats {
  double median = 0.0, p90 = 0.0, min = 0.0;
};
inline SampleStats sample_stats(std::vector<double>& v) {
  SampleStats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  s.median = n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  s.p90 = v[std::min(n - 1, static_cast<std::size_t>(std::ceil(0.9 * static_cast<double>(n))) - 1)];
  s.min = v.front();
  return s;
}

/// Times `repeat` solves of a prepared run (reset untimed, solve timed); fills `out` from the last one.
/// Returns the per-solve wall times in microseconds.
inline std::vector<double> time_solves(PreparedSolve& run, int repeat, RunResult& out) {
  std::vector<double> times_us;
  times_us.reserve(static_cast<std::size_t>(repeat));
  SolveInfo info;
  for (int i = 0; i < repeat; ++i) {
    run.reset();
    Stopwatch clock;
    info = run.solve();
    times_us.push_back(clock.elapsed() * 1e6);
  }
  run.evaluate(info, out);
  return times_us;
}

}  // namespace legqp::tools
