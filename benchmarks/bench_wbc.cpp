// The data of the paper's Fig. 5: whole-body controller time per cycle (QP build, QP solve, total) for every
// dense solver, the reduced (30 variables) and the full (42 variables) TSID, a standing and a trotting Go2, cold
// and warm. Warm rows run consecutive cycles of a trot (2 ms apart, the diagonal pair switching every 0.15 s, as
// a 500 Hz controller sees them) with the solver warm-started from the previous cycle. After Google Benchmark's
// rows a summary table: solver, form, scene, start, median/p90 build, solve and total us, iterations (median),
// largest KKT residual of the WBC QP over the timed cycles, how many cycles were not solved (and the status of
// the last such cycle).
//
// Solvers run at their default settings (what a controller would ship); ADMM with polishing on.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "../tests/wbc/wbc_fixtures.hpp"
#include "../tools/sample_stats.hpp"
#include "legqp/qp/kkt.hpp"

namespace {

using legqp::test::Go2Input;

/// One row of the summary table, filled by its benchmark.
struct Row {
  std::string solver, form, scene, start;
  std::vector<double> build_us, solve_us, total_us, iters;
  double kkt_max = 0.0;
  int failed = 0;
  std::string fail_status;  // status of the last cycle that was not solved
};

// Median and p90 as in the MPC table (tools/solver_registry.hpp).
legqp::tools::SampleStats stats_of(std::vector<double> v) { return legqp::tools::sample_stats(v); }

/// Inputs of consecutive control cycles. Standing: the same state every cycle. Trot: 2 ms steps of a moving
/// base, the stance pair switching every 75 cycles (half of a 0.3 s gait cycle).
std::vector<Go2Input> scene_inputs(bool trot) {
  std::vector<Go2Input> v;
  if (!trot) {
    v.push_back(legqp::test::standing_input());
    return v;
  }
  legqp::Go2Dynamics dyn;
  for (int k = 0; k < 300; ++k) {
    Go2Input in = legqp::test::trot_input(0.002 * 2.0 * k);
    if ((k / 75) % 2) {
      in.contact = {false, true, true, false};
      in.f_ref = legqp::test::balancing_forces(dyn, in);
    }
    v.push_back(in);
  }
  return v;
}

template <class Wbc>
void run_row(benchmark::State& state, Row* row, bool trot, bool warm) {
  const std::vector<Go2Input> inputs = scene_inputs(trot);
  typename Wbc::SolverSettings ss;
  if constexpr (requires { ss.polish; }) ss.polish = true;
  auto wbc = std::make_unique<Wbc>(legqp::WbcSettings{}, ss);
  const legqp::WarmStart ws = warm ? legqp::WarmStart::kPrimalDual : legqp::WarmStart::kNone;
  wbc->step(inputs.front(), legqp::WarmStart::kNone);  // first cycle untimed: a warm row starts from a solved one
  std::size_t k = 1 % inputs.size();
  for (auto _ : state) {
    const auto& out = wbc->step(inputs[k], ws);
    benchmark::DoNotOptimize(out.tau.data());
    state.SetIterationTime(out.build_time_s + out.solve_time_s);
    row->build_us.push_back(out.build_time_s * 1e6);
    row->solve_us.push_back(out.solve_time_s * 1e6);
    row->total_us.push_back((out.build_time_s + out.solve_time_s) * 1e6);
    row->iters.push_back(out.info.iterations);
    if (!out.ok()) {
      ++row->failed;
      row->fail_status = legqp::to_string(out.info.status);
    }
    state.PauseTiming();
    row->kkt_max = std::max(row->kkt_max, legqp::kkt_residual(wbc->qp(), wbc->solution()).max());
    state.ResumeTiming();
    k = (k + 1) % inputs.size();
  }
  state.counters["build_us"] = stats_of(row->build_us).median;
  state.counters["solve_us"] = stats_of(row->solve_us).median;
  state.counters["kkt"] = row->kkt_max;
}

std::vector<std::unique_ptr<Row>> g_rows;

template <template <class> class Solver>
void register_solver(const char* name) {
  for (int form = 0; form < 2; ++form)
    for (int scene = 0; scene < 2; ++scene)
      for (int warm = 0; warm < 2; ++warm) {
        if (scene == 0 && warm) continue;  // standing: every cycle is the same QP, warm would time a re-solve
        auto row = std::make_unique<Row>();
        row->solver = name;
        row->form = form ? "full" : "reduced";
        row->scene = scene ? "trot" : "stand";
        row->start = warm ? "warm" : "cold";
        Row* r = row.get();
        g_rows.push_back(std::move(row));
        const std::string bname = "WBC/" + r->solver + "/" + r->form + "/" + r->scene + "/" + r->start;
        auto fn = [r, scene, warm, form](benchmark::State& st) {
          if (form) {
            run_row<legqp::FullTsid<Solver>>(st, r, scene == 1, warm == 1);
          } else {
            run_row<legqp::ReducedTsid<Solver>>(st, r, scene == 1, warm == 1);
          }
        };
        benchmark::RegisterBenchmark(bname.c_str(), fn)->UseManualTime()->Unit(benchmark::kMicrosecond);
      }
}

std::string machine_name() {
  std::ifstream f("/proc/cpuinfo");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}

void print_table() {
  std::printf("\nWBC cycle times (us), %s\n", machine_name().c_str());
  std::printf("%-16s %-8s %-6s %-5s %12s %12s %12s %6s %9s %s\n", "solver", "form", "scene", "start",
              "build med/p90", "solve med/p90", "total med/p90", "iters", "kkt_max", "failed (last status)");
  for (const auto& r : g_rows) {
    if (r->total_us.empty()) continue;
    const auto b = stats_of(r->build_us), s = stats_of(r->solve_us), t = stats_of(r->total_us);
    std::printf("%-16s %-8s %-6s %-5s %5.1f/%6.1f %5.1f/%6.1f %5.1f/%6.1f %6.0f %9.1e %d/%zu %s\n", r->solver.c_str(),
                r->form.c_str(), r->scene.c_str(), r->start.c_str(), b.median, b.p90, s.median, s.p90, t.median,
                t.p90, stats_of(r->iters).median, r->kkt_max, r->failed, r->total_us.size(), r->fail_status.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_solver<legqp::GoldfarbIdnani>("GoldfarbIdnani");
  register_solver<legqp::DualActiveSet>("DualActiveSet");
  register_solver<legqp::OnlineActiveSet>("OnlineActiveSet");
  register_solver<legqp::ProxAlm>("ProxAlm");
  register_solver<legqp::DenseIpm>("DenseIpm");
  register_solver<legqp::DenseAdmm>("DenseAdmm");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  print_table();
  return 0;
}
