// legqp-solve: solves one problem file with one registered solver and prints one line of JSON.
// Usage and output fields: docs/cli.md (and --help).

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "cli_args.hpp"
#include "solver_registry.hpp"

namespace {

using legqp::tools::RunOptions;

constexpr const char* kUsage = R"(usage: legqp-solve (--ocp FILE.json | --dense FILE.txt) --solver NAME [options]

Solves the problem in FILE with solver NAME and prints one JSON object on one line (docs/cli.md).

problem (one of):
  --ocp FILE         stage-wise OCP QP in JSON (../shared/data/ocp/FORMAT.md); horizons compiled in: %s
  --dense FILE       dense QP in the text format of ../shared/data/maros/FORMAT.md
solver:
  --solver NAME      a registered solver (--list shows them)
options:
  --repeat R         time R solves (1 <= R <= 1e6, default 1); solve_us is their median
  --warm             solve once cold, perturb the problem (--warm-perturb), then time solves warm-started
                     from the unperturbed solution
  --warm-perturb D   relative perturbation for --warm (default 0.01; 0 re-solves the same problem)
  --np K             condensing of OCP problems (default K = N, the sparse problem): 1 <= K < N partially
                     condenses into K blocks for an OCP solver (ipm:MODE, admm); K = 0 fully condenses into a
                     dense QP for a dense solver (or admm). Levels compiled in: %s
  --tol T            set every tolerance of the solver to T (> 0)
  --max-iter K       iteration limit (K >= 1)
  --polish           solution polishing, for solvers that have it
  --list             print the registered solvers and exit
  --help             print this text and exit
)";

[[noreturn]] void fail(const std::string& msg, int code = 2) {
  legqp::tools::exit_with_message("legqp-solve", msg, code);
}

// strtod, not from_chars: legqp-solve has always taken what strtod reads (hex floats, leading blanks).
bool parse_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return *end == '\0' && std::isfinite(out);
}

// "N = 10: 9, 3, 2, 1; N = 20: ..." for --help.
template <int... Ns>
std::string np_levels(legqp::tools::HorizonList<Ns...>) {
  std::string s;
  ((s += (s.empty() ? "" : "; ") + std::string("N = ") + std::to_string(Ns) + ": " +
         legqp::tools::CompiledNp<Ns>::names()),
   ...);
  return s + (legqp::tools::kEveryNp ? " (every level)" : " (a subset: -DLEGQP_EVERY_NP=ON compiles all)");
}

// More timed solves than this is a typo, not a measurement (2^31 - 1 ran for days).
constexpr int kMaxRepeat = 1000000;

struct Args {
  std::string ocp, dense, solver;
  int repeat = 1;
  bool list = false;
  RunOptions run;
};

// The value of the current option as an integer >= min, in legqp-solve's wording.
int int_at_least(legqp::tools::ArgWalker& args, int min) {
  const std::string& v = args.value();
  int n = 0;
  if (!legqp::tools::parse_int(v, n) || n < min)
    args.fail(args.key() + " expects an integer >= " + std::to_string(min) + ", got '" + v + "'");
  return n;
}

// The value of the current option as a finite number >= min (> min when strict), in legqp-solve's wording.
double number_at_least(legqp::tools::ArgWalker& args, double min, bool strict) {
  const std::string& v = args.value();
  double x = 0.0;
  if (!parse_double(v, x) || x < min || (strict && x <= min))
    args.fail(args.key() + " expects a number " + (strict ? "> " : ">= ") + std::to_string(min) + ", got '" + v + "'");
  return x;
}

// kUsage with the compiled horizons and levels filled in.
std::string usage() {
  const std::string horizons = legqp::tools::CompiledHorizons::names();
  const std::string levels = np_levels(legqp::tools::CompiledHorizons{});
  const int n = std::snprintf(nullptr, 0, kUsage, horizons.c_str(), levels.c_str());
  std::string out(static_cast<std::size_t>(n), '\0');
  std::snprintf(out.data(), out.size() + 1, kUsage, horizons.c_str(), levels.c_str());
  return out;
}

Args parse_args(int argc, char** argv) {
  Args a;
  legqp::tools::ArgWalker args("legqp-solve", argc, argv, usage(), {.quote_option = true, .unknown_hint = " (see --help)"});
  while (args.next()) {
    if (args.is("--ocp")) {
      a.ocp = args.value();
    } else if (args.is("--dense")) {
      a.dense = args.value();
    } else if (args.is("--solver")) {
      a.solver = args.value();
    } else if (args.is("--repeat")) {
      a.repeat = int_at_least(args, 1);
      if (a.repeat > kMaxRepeat)
        args.fail("--repeat expects at most " + std::to_string(kMaxRepeat) + ", got " + args.last_value());
    } else if (args.is("--warm")) {
      a.run.warm = true;
    } else if (args.is("--warm-perturb")) {
      a.run.warm_perturb = number_at_least(args, 0.0, false);
    } else if (args.is("--np")) {
      a.run.np = int_at_least(args, 0);
    } else if (args.is("--tol")) {
      a.run.tol = number_at_least(args, 0.0, true);
    } else if (args.is("--max-iter")) {
      a.run.max_iter = int_at_least(args, 1);
    } else if (args.is("--polish")) {
      a.run.polish = true;
    } else if (args.is("--list")) {
      a.list = true;
    } else {
      args.unknown();
    }
  }
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = parse_args(argc, argv);
  if (a.list) {
    for (const auto& e : legqp::tools::solver_registry())
      std::printf("%-22s %-6s %s\n", e.name.c_str(), e.takes_ocp ? (e.takes_dense ? "both" : "ocp") : "dense",
                  e.description.c_str());
    return 0;
  }
  if (a.ocp.empty() == a.dense.empty()) fail("give exactly one problem file, with --ocp or --dense (see --help)");
  if (a.solver.empty()) fail("--solver NAME is required (registered: " + legqp::tools::solver_names() + ")");
  const legqp::tools::SolverEntry* entry = legqp::tools::find_solver(a.solver);
  if (entry == nullptr)
    fail("unknown solver '" + a.solver + "' (registered: " + legqp::tools::solver_names() + ")");

  legqp::tools::ProblemInstance problem;
  std::string err;
  const bool loaded = a.ocp.empty() ? legqp::tools::load_dense_instance(a.dense, problem, err)
                                    : legqp::tools::load_ocp_instance(a.ocp, problem, err);
  if (!loaded) fail(err, 1);

  auto run = entry->prepare(problem, a.run, err);
  if (!run) fail(err, 1);
  legqp::tools::RunResult res;
  res.solver = entry->name;
  std::vector<double> times = legqp::tools::time_solves(*run, a.repeat, res);
  const legqp::tools::SampleStats t = legqp::tools::sample_stats(times);

  // Field order is part of the interface (docs/cli.md); non-finite numbers print as null.
  nlohmann::ordered_json out;
  out["solver"] = res.solver;
  out["status"] = std::string(legqp::to_string(res.status));
  out["iterations"] = res.iterations;
  out["objective"] = res.objective;
  out["kkt"] = {{"stat", res.kkt.stat}, {"eq", res.kkt.eq}, {"ineq", res.kkt.ineq}, {"comp", res.kkt.comp}};
  out["solve_us"] = t.median;
  out["np"] = res.np;
  out["condense_us"] = res.condense_us;
  out["qp_solve_us"] = res.qp_solve_us;
  out["expand_us"] = res.expand_us;
  out["N"] = res.N;
  out["file"] = problem.path;
  out["repeat"] = a.repeat;
  out["solve_p90_us"] = t.p90;
  out["solve_min_us"] = t.min;
  out["warm"] = a.run.warm;
  if (a.run.warm) {
    out["warm_perturb"] = a.run.warm_perturb;
    out["warm_start_from"] = std::string(legqp::to_string(res.warm_start_from));
  }
  std::cout << out.dump() << "\n";
  return 0;
}
