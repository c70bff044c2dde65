// The paper's Fig. 3 over the solver registry: total time of one MPC solve (condense_vectors + solve + expand)
// against the condensing level Np, for each compiled horizon and every IPM mode (Riccati IPM for Np >= 1, the
// dense IPM for Np = 0), with the split into its three parts, iterations and the KKT residual of the expanded
// solution in the original problem. Cold starts. Method: docs/benchmarks.md.
//
// Own options (before Google Benchmark's --benchmark_* ones):
//   --shared DIR        the ../shared folder (default: the one the build was configured with)
//   --results DIR       where the table goes (default: results; file condensing.csv)
//   --horizons 10,20    horizons to run (default: every compiled one)
//   --modes A,B         IPM modes (default: speed_abs,speed,balance,robust)

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli_args.hpp"
#include "solver_registry.hpp"

#ifndef LEGQP_SHARED_DIR
#error "LEGQP_SHARED_DIR must be defined by the build"
#endif

namespace {

namespace tools = legqp::tools;

/// One point of the figure: an IPM mode at one level of one horizon.
struct Point {
  std::string solver, mode, problem;
  int N = 0, np = 0;
  std::unique_ptr<tools::PreparedSolve> run;
  std::vector<double> samples_us;
  tools::SampleStats stats;
  tools::RunResult result;
  bool ran = false;
};

struct Options {
  std::string shared = LEGQP_SHARED_DIR;
  std::string results = "results";
  std::vector<int> horizons;
  std::vector<std::string> modes{"speed_abs", "speed", "balance", "robust"};
};

[[noreturn]] void fail(const std::string& msg) { tools::exit_with_message("legqp_bench_condensing", msg); }

// Takes our options out of argv, leaving Google Benchmark's (and --help, which Google Benchmark answers).
Options parse_options(int& argc, char** argv) {
  Options o;
  tools::ArgWalker args("legqp_bench_condensing", argc, argv, "", {.quote_option = true, .unknown_hint = ""});
  while (args.next()) {
    if (args.is("--shared")) {
      o.shared = args.value();
    } else if (args.is("--results")) {
      o.results = args.value();
    } else if (args.is("--horizons")) {
      for (const auto& h : args.list_value()) o.horizons.push_back(std::atoi(h.c_str()));
    } else if (args.is("--modes")) {
      o.modes = args.list_value();
    } else if (args.key().starts_with("--benchmark_") || args.is("--help")) {
      args.keep();
    } else {
      args.unknown();
    }
  }
  argc = args.hand_on(argv);
  if (o.horizons.empty()) o.horizons = {10, 20};
  return o;
}

/// The levels of horizon n, sparse first: N, the compiled partial levels, 0.
std::vector<int> levels_of(int n) {
  std::vector<int> out{n};
  tools::with_horizon(n, [&](auto h) {
    [&]<int... Ks>(tools::NpList<Ks...>) { (out.push_back(Ks), ...); }(tools::CompiledNp<decltype(h)::value>{});
  });
  out.push_back(0);
  return out;
}

void time_point(benchmark::State& state, Point* p) {
  p->samples_us.clear();
  legqp::SolveInfo info;
  for (auto _ : state) {
    p->run->reset();
    legqp::Stopwatch clock;
    info = p->run->solve();
    const double s = clock.elapsed();
    benchmark::DoNotOptimize(info);
    state.SetIterationTime(s);
    p->samples_us.push_back(s * 1e6);
  }
  p->run->evaluate(info, p->result);
  p->stats = tools::sample_stats(p->samples_us);
  p->ran = true;
  state.counters["iterations"] = p->result.iterations;
  state.counters["kkt"] = p->result.kkt.max();
  state.SetLabel(std::string(legqp::to_string(p->result.status)));
}

void print_figure(const std::vector<std::unique_ptr<Point>>& points) {
  std::printf("\nCondensing (paper Fig. 3): one solve = condense_vectors + solve + expand, cold; microseconds\n");
  std::printf("%3s %-10s %4s %-10s %9s %9s %9s %9s %9s %5s %9s  %s\n", "N", "mode", "Np", "solver", "total", "p90",
              "condense", "solve", "expand", "iters", "KKT", "status");
  for (const auto& p : points) {
    if (!p->ran) continue;
    const double kkt = p->result.kkt.max();
    const bool sparse = p->np == p->N;  // no condensing: the whole time is the solve
    std::printf("%3d %-10s %4d %-10s %9.1f %9.1f %9.1f %9.1f %9.1f %5d %9.1e%s %s\n", p->N, p->mode.c_str(), p->np,
                p->solver.substr(0, p->solver.find(':')).c_str(), p->stats.median, p->stats.p90,
                p->result.condense_us, sparse ? p->stats.median : p->result.qp_solve_us, p->result.expand_us,
                p->result.iterations, kkt, kkt <= 1e-6 ? " " : "*",
                std::string(legqp::to_string(p->result.status)).c_str());
  }
  std::printf("total, p90: over the timed solves; condense / solve / expand: medians of the parts over the same solves.\n"
              "KKT: legqp::kkt_residual of the expanded solution on the original problem (* above 1e-6).\n");
}

void write_csv(const std::vector<std::unique_ptr<Point>>& points, const Options& o) {
  std::error_code ec;
  std::filesystem::create_directories(o.results, ec);
  if (ec) fail("cannot create '" + o.results + "': " + ec.message());
  const std::string path = o.results + "/condensing.csv";
  std::ofstream csv(path);
  csv << "solver,mode,problem,N,Np,median_us,p90_us,min_us,condense_us,qp_solve_us,expand_us,solves,iterations,"
         "status,kkt_max,objective\n";
  for (const auto& p : points) {
    if (!p->ran) continue;
    csv << p->solver << ',' << p->mode << ',' << p->problem << ',' << p->N << ',' << p->np << ',' << p->stats.median
        << ',' << p->stats.p90 << ',' << p->stats.min << ',' << p->result.condense_us << ','
        << p->result.qp_solve_us << ',' << p->result.expand_us << ',' << p->samples_us.size() << ','
        << p->result.iterations << ',' << legqp::to_string(p->result.status) << ',' << p->result.kkt.max() << ','
        << p->result.objective << '\n';
  }
  std::printf("wrote %s\n", path.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse_options(argc, argv);
  std::vector<std::unique_ptr<Point>> points;
  for (int n : opt.horizons) {
    tools::ProblemInstance problem;
    std::string err;
    if (!tools::load_ocp_instance(opt.shared + "/data/ocp/qp_N" + std::to_string(n) + ".json", problem, err)) fail(err);
    for (const auto& mode : opt.modes)
      for (int np : levels_of(n)) {
        auto p = std::make_unique<Point>();
        p->solver = (np == 0 ? "dense-ipm:" : "ipm:") + mode;
        p->mode = mode;
        p->problem = problem.name;
        p->N = n;
        p->np = np;
        const tools::SolverEntry* e = tools::find_solver(p->solver);
        if (e == nullptr) fail("unknown solver '" + p->solver + "'");
        tools::RunOptions ro;
        ro.np = np;
        p->run = e->prepare(problem, ro, err);
        if (!p->run) fail(p->solver + " at Np " + std::to_string(np) + ": " + err);
        const std::string name = "condensing/" + p->solver + "/" + p->problem + "/Np" + std::to_string(np);
        Point* raw = p.get();
        benchmark::RegisterBenchmark(name.c_str(), [raw](benchmark::State& st) { time_point(st, raw); })
            ->UseManualTime()
            ->Unit(benchmark::kMicrosecond);
        points.push_back(std::move(p));
      }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  print_figure(points);
  write_csv(points, opt);
  return 0;
}
