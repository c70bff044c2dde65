// Google Benchmark harness over the solver registry: every registered solver on the reference MPC problems
// (../shared/data/ocp for OCP solvers, their fully condensed forms in ../shared/data/dense for dense solvers),
// for each compiled horizon, cold and warm. Prints a summary table next to the peers' published times and
// writes it as CSV and JSON. Method: docs/benchmarks.md.
//
// Own options (before Google Benchmark's --benchmark_* ones):
//   --scenario NAME     reference (default; the only one so far)
//   --shared DIR        the ../shared folder (default: the one the build was configured with)
//   --results DIR       where the table goes (default: results)
//   --solvers A,B       registry names or prefixes to run (default: all)
//   --horizons 10,20    horizons to run (default: every compiled one)
//   --np K,L            condensing blocks for OCP solvers (default: N, the sparse problem)
//   --starts cold,warm  which starts to run (default: both)
//   --maros on|off      also every dense entry on every ../shared/data/maros file (default: on), in a table of
//                       its own with the error against the published objective

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "cli_args.hpp"
#include "reference_times.hpp"
#include "solver_registry.hpp"

#ifndef LEGQP_SHARED_DIR
#error "LEGQP_SHARED_DIR must be defined by the build"
#endif

namespace {

namespace tools = legqp::tools;

/// \brief One benchmark row: a registry entry on one problem with one set of run options.
struct Row {
  std::string solver;  // registry name
  std::string mode;    // what follows ':' in the name, plus a variant label
  std::string problem;
  int N = 0;  // horizon of the problem (dense files: the horizon they condense)
  bool dense = false;  // a dense (fully condensed) problem file
  int max_iter = 0;
  bool maros = false;                // a Maros-Meszaros file (its own table, see add_maros_rows)
  double published_objective = 0.0;  // the file's published optimum (Maros rows)
  tools::RunOptions options;
  std::unique_ptr<tools::PreparedSolve> run;
  // Filled by the benchmark.
  bool ran = false;
  std::vector<double> samples_us;
  tools::SampleStats stats;
  tools::RunResult result;
  std::int64_t solves = 0;
};

/// Extra option variants of some entries, each a row of its own: HPIPM's SPEED_ABS is published both with its
/// default 15-iteration limit (which stops unconverged here) and with iter_max 30.
struct Variant {
  const char* solver;
  const char* label;
  int max_iter;
};
constexpr Variant kVariants[] = {{"ipm:speed_abs", "it30", 30}};

/// The project's accuracy target for a time to count (../shared/data/ocp/README.md).
constexpr double kKktTarget = 1e-6;

struct Config {
  std::string scenario = "reference";
  std::string shared = LEGQP_SHARED_DIR;
  std::string results = "results";
  std::vector<std::string> solvers;
  std::vector<int> horizons;
  std::vector<int> nps;
  bool cold = true, warm = true;
  bool maros = true;
};

[[noreturn]] void fail(const std::string& msg) { tools::exit_with_message("legqp_bench_ocp", msg); }

// The value of the current option as comma-separated integers >= 0 (strtol's reading of each).
std::vector<int> int_list_value(tools::ArgWalker& args) {
  std::vector<int> out;
  for (const auto& item : args.list_value()) {
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (*end != '\0' || v < 0) args.fail(args.key() + " expects non-negative integers, got '" + item + "'");
    out.push_back(static_cast<int>(v));
  }
  return out;
}

// Takes our options out of argv, leaving Google Benchmark's (and --help, which Google Benchmark answers).
Config parse_own_args(int& argc, char** argv) {
  Config c;
  tools::ArgWalker args("legqp_bench_ocp", argc, argv, "", {.quote_option = true, .unknown_hint = ""});
  while (args.next()) {
    if (args.is("--scenario")) {
      c.scenario = args.value();
    } else if (args.is("--shared")) {
      c.shared = args.value();
    } else if (args.is("--results")) {
      c.results = args.value();
    } else if (args.is("--solvers")) {
      c.solvers = args.list_value();
    } else if (args.is("--horizons")) {
      c.horizons = int_list_value(args);
    } else if (args.is("--np")) {
      c.nps = int_list_value(args);
    } else if (args.is("--starts")) {
      c.cold = c.warm = false;
      for (const auto& s : args.list_value()) {
        if (s == "cold") c.cold = true;
        else if (s == "warm") c.warm = true;
        else args.fail("--starts takes cold and/or warm, got '" + s + "'");
      }
    } else if (args.is("--maros")) {
      const std::string& v = args.value();
      if (v != "on" && v != "off") args.fail("--maros takes on or off, got '" + v + "'");
      c.maros = v == "on";
    } else if (args.key().starts_with("--benchmark_") || args.is("--help")) {
      args.keep();
    } else {
      args.unknown();
    }
  }
  argc = args.hand_on(argv);
  return c;
}

bool selected(const Config& c, const std::string& name) {
  if (c.solvers.empty()) return true;
  for (const auto& s : c.solvers)
    if (name.rfind(s, 0) == 0) return true;
  return false;
}

std::string mode_of(const std::string& name) {
  const auto colon = name.find(':');
  return colon == std::string::npos ? "default" : name.substr(colon + 1);
}

std::string family_of(const std::string& name) { return name.substr(0, name.find(':')); }

// The problems of the reference scenario, one per compiled (and selected) horizon.
std::vector<tools::ProblemInstance> load_reference(const Config& c, bool dense) {
  std::vector<tools::ProblemInstance> out;
  std::vector<int> horizons = c.horizons;
  if (horizons.empty()) horizons = {10, 20};
  for (int n : horizons) {
    if (!tools::CompiledHorizons::contains(n)) fail("horizon " + std::to_string(n) + " is not compiled in");
    tools::ProblemInstance p;
    std::string err;
    const bool ok = dense ? tools::load_dense_instance(c.shared + "/data/dense/QUADMPC_N" + std::to_string(n) + ".txt", p, err)
                          : tools::load_ocp_instance(c.shared + "/data/ocp/qp_N" + std::to_string(n) + ".json", p, err);
    if (!ok) fail(err);
    if (dense) p.name = "QUADMPC_N" + std::to_string(n);
    out.push_back(std::move(p));
  }
  return out;
}

int horizon_of(const tools::ProblemInstance& p) {
  // Dense reference files are named after the horizon they condense.
  if (p.N > 0) return p.N;
  const auto pos = p.name.rfind('N');
  return pos == std::string::npos ? 0 : std::atoi(p.name.c_str() + pos + 1);
}

void bench_row(benchmark::State& state, Row* row) {
  row->samples_us.clear();
  legqp::SolveInfo info;
  for (auto _ : state) {
    row->run->reset();  // untimed: UseManualTime counts only the interval below
    legqp::Stopwatch clock;
    info = row->run->solve();
    const double s = clock.elapsed();
    benchmark::DoNotOptimize(info);
    state.SetIterationTime(s);
    row->samples_us.push_back(s * 1e6);
  }
  row->run->evaluate(info, row->result);
  row->stats = tools::sample_stats(row->samples_us);
  row->solves = static_cast<std::int64_t>(row->samples_us.size());
  row->ran = true;
  state.counters["median_us"] = row->stats.median;
  state.counters["p90_us"] = row->stats.p90;
  state.counters["iterations"] = row->result.iterations;
  state.counters["kkt"] = row->result.kkt.max();
  state.counters["solved"] = row->result.status == legqp::Status::kSolved ? 1.0 : 0.0;
  state.SetLabel(std::string(legqp::to_string(row->result.status)));
}

std::string machine_name() {
  std::ifstream f("/proc/cpuinfo");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}

std::string fmt(double v, int prec = 1) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  return buf;
}

std::string sci(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1e", v);
  return buf;
}

// "cold*": a cold solve of the perturbed problem that the warm row beside it solves, so that warm and cold are
// compared on the same problem.
std::string start_of(const Row& r) { return r.options.warm ? "warm" : (r.options.perturb_cold ? "cold*" : "cold"); }

std::string np_of(const Row& r) { return r.result.N > 0 ? std::to_string(r.result.np) : "dense"; }

std::string reference_of(const Row& r) {
  if (r.options.perturb_cold) return "";  // no peer was timed cold on the perturbed problem
  return std::string(legqp::bench::reference_for(r.solver, r.max_iter, r.N, r.options.warm));
}

void print_table(const std::vector<std::unique_ptr<Row>>& rows, const std::string& machine) {
  std::printf("\nlegqp on the reference MPC problems, %s (%u hardware threads); microseconds per solve\n",
              machine.c_str(), std::thread::hardware_concurrency());
  std::printf("%-18s %-14s %3s %5s %-5s %9s %9s %5s %9s %-17s | %s\n", "solver", "mode", "N", "Np", "start", "median",
              "p90", "iters", "KKT", "status", "reference, measured ELSEWHERE (not legqp)");
  for (const auto& r : rows) {
    if (!r->ran || r->maros) continue;
    // A star marks a residual above the project's 1e-6 target: such a time is not a result.
    const double kkt = r->result.kkt.max();
    const std::string kkt_text = sci(kkt) + (kkt <= kKktTarget ? " " : "*");
    std::printf("%-18s %-14s %3d %5s %-5s %9s %9s %5d %9s %-17s | %s\n", family_of(r->solver).c_str(), r->mode.c_str(),
                r->N, np_of(*r).c_str(), start_of(*r).c_str(), fmt(r->stats.median).c_str(), fmt(r->stats.p90).c_str(),
                r->result.iterations, kkt_text.c_str(),
                std::string(legqp::to_string(r->result.status)).c_str(), reference_of(*r).c_str());
  }
  std::printf("KKT: largest of legqp::kkt_residual's four inf-norms on the original problem solved (* = above the\n"
              "1e-6 target). Reference column: ../shared/data/ocp/README.md, measured on another machine on another day;\n"
              "a comparison needs both solvers measured in one run.\n");
}

void write_results(const std::vector<std::unique_ptr<Row>>& rows, const Config& cfg, const std::string& machine) {
  std::error_code ec;
  std::filesystem::create_directories(cfg.results, ec);
  if (ec) fail("cannot create '" + cfg.results + "': " + ec.message());
  const std::string base = cfg.results + "/" + cfg.scenario;
  std::ofstream csv(base + ".csv");
  csv << "solver,mode,problem,N,Np,start,max_iter,median_us,p90_us,min_us,solves,iterations,status,kkt_stat,kkt_eq,"
         "kkt_ineq,kkt_comp,objective,reference_elsewhere\n";
  nlohmann::ordered_json doc;
  doc["scenario"] = cfg.scenario;
  doc["machine"] = machine;
  doc["hardware_threads"] = std::thread::hardware_concurrency();
  doc["reference_source"] = "../shared/data/ocp/README.md (measured on another machine; not legqp results)";
  doc["rows"] = nlohmann::ordered_json::array();
  for (const auto& r : rows) {
    if (!r->ran || r->maros) continue;
    const auto& k = r->result.kkt;
    const std::string status(legqp::to_string(r->result.status));
    csv << r->solver << ',' << r->mode << ',' << r->problem << ',' << r->N << ',' << np_of(*r) << ',' << start_of(*r)
        << ',' << r->max_iter << ',' << r->stats.median << ',' << r->stats.p90 << ',' << r->stats.min << ','
        << r->solves << ',' << r->result.iterations << ',' << status << ',' << k.stat << ',' << k.eq << ',' << k.ineq
        << ',' << k.comp << ',' << r->result.objective << ",\"" << reference_of(*r) << "\"\n";
    nlohmann::ordered_json j;
    j["solver"] = r->solver;
    j["mode"] = r->mode;
    j["problem"] = r->problem;
    j["N"] = r->N;
    j["np"] = r->result.np;
    j["start"] = start_of(*r);
    j["max_iter"] = r->max_iter;
    j["median_us"] = r->stats.median;
    j["p90_us"] = r->stats.p90;
    j["min_us"] = r->stats.min;
    j["solves"] = r->solves;
    j["iterations"] = r->result.iterations;
    j["status"] = status;
    j["kkt"] = {{"stat", k.stat}, {"eq", k.eq}, {"ineq", k.ineq}, {"comp", k.comp}};
    j["objective"] = r->result.objective;
    j["reference_elsewhere"] = reference_of(*r);
    doc["rows"].push_back(std::move(j));
  }
  std::ofstream(base + ".json") << doc.dump(2) << "\n";
  std::printf("wrote %s.csv and %s.json\n", base.c_str(), base.c_str());
}

// Prepares a row's run (all allocation happens here) and keeps it; an entry that cannot take the problem is skipped
// with its message.
void add_prepared(const tools::SolverEntry& entry, const tools::ProblemInstance& p, std::unique_ptr<Row> row,
                  std::vector<std::unique_ptr<Row>>& rows) {
  std::string err;
  row->run = entry.prepare(p, row->options, err);
  if (!row->run) {
    std::cerr << "skipped " << entry.name << " on " << p.name << ": " << err << "\n";
    return;
  }
  rows.push_back(std::move(row));
}

// ---- Maros-Meszaros rows ---------------------------------------------------------------------------------------
// Every dense registry entry on every file of ../shared/data/maros, cold and warm. The warm rows re-solve the file
// itself (warm_perturb 0) from its cold solution, so that their objective, too, is comparable with the published one.

std::vector<tools::ProblemInstance> load_maros(const Config& c) {
  const std::string dir = c.shared + "/data/maros";
  std::vector<std::string> paths;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == ".txt") paths.push_back(e.path().string());
  if (ec) fail("cannot list '" + dir + "': " + ec.message());
  std::sort(paths.begin(), paths.end());
  std::vector<tools::ProblemInstance> out;
  for (const auto& path : paths) {
    tools::ProblemInstance p;
    std::string err;
    if (!tools::load_dense_instance(path, p, err)) fail(err);
    out.push_back(std::move(p));
  }
  return out;
}

void add_maros_rows(const Config& c, std::vector<std::unique_ptr<Row>>& rows) {
  const auto files = load_maros(c);
  for (const auto& entry : tools::solver_registry()) {
    if (!entry.takes_dense || !selected(c, entry.name)) continue;
    for (const auto& p : files)
      for (bool warm : {false, true}) {
        if ((warm && !c.warm) || (!warm && !c.cold)) continue;
        auto row = std::make_unique<Row>();
        row->solver = entry.name;
        row->mode = mode_of(entry.name);
        row->problem = p.name;
        row->dense = true;
        row->maros = true;
        row->published_objective = std::get<std::shared_ptr<const legqp::io::DenseFile>>(p.data)->objective;
        row->options.warm = warm;
        row->options.warm_perturb = 0.0;
        add_prepared(entry, p, std::move(row), rows);
      }
  }
}

// |f - f*| / max(1, |f*|), the measure of ../shared/data/maros/FORMAT.md.
double objective_error(const Row& r) {
  return std::abs(r.result.objective - r.published_objective) / std::max(1.0, std::abs(r.published_objective));
}

void print_maros_table(const std::vector<std::unique_ptr<Row>>& rows, const std::string& machine) {
  std::printf("\nlegqp on the Maros-Meszaros files, %s (%u hardware threads); microseconds per solve\n",
              machine.c_str(), std::thread::hardware_concurrency());
  std::printf("%-18s %-14s %-10s %-5s %9s %9s %5s %9s %9s %-17s\n", "solver", "mode", "problem", "start", "median",
              "p90", "iters", "obj err", "KKT", "status");
  for (const auto& r : rows) {
    if (!r->ran || !r->maros) continue;
    const double kkt = r->result.kkt.max(), err = objective_error(*r);
    const std::string kkt_text = sci(kkt) + (kkt <= kKktTarget ? " " : "*");
    const std::string err_text = sci(err) + (err <= kKktTarget ? " " : "*");
    std::printf("%-18s %-14s %-10s %-5s %9s %9s %5d %9s %9s %-17s\n", family_of(r->solver).c_str(), r->mode.c_str(),
                r->problem.c_str(), start_of(*r).c_str(), fmt(r->stats.median).c_str(), fmt(r->stats.p90).c_str(),
                r->result.iterations, err_text.c_str(), kkt_text.c_str(),
                std::string(legqp::to_string(r->result.status)).c_str());
  }
  std::printf("obj err: |f - f*| / max(1, |f*|) against the published optimum; KKT as above (* = above 1e-6). Each\n"
              "entry runs with its registry settings (e.g. ADMM at OSQP's 1e-3 tolerances). Warm rows re-solve the same\n"
              "file from its cold solution.\n");
}

void write_maros_results(const std::vector<std::unique_ptr<Row>>& rows, const Config& cfg) {
  const std::string path = cfg.results + "/" + cfg.scenario + "_maros.csv";
  std::ofstream csv(path);
  csv << "solver,mode,problem,start,median_us,p90_us,min_us,solves,iterations,status,objective,published_objective,"
         "objective_error,kkt_stat,kkt_eq,kkt_ineq,kkt_comp\n";
  for (const auto& r : rows) {
    if (!r->ran || !r->maros) continue;
    const auto& k = r->result.kkt;
    csv << r->solver << ',' << r->mode << ',' << r->problem << ',' << start_of(*r) << ',' << r->stats.median << ','
        << r->stats.p90 << ',' << r->stats.min << ',' << r->solves << ',' << r->result.iterations << ','
        << legqp::to_string(r->result.status) << ',' << r->result.objective << ',' << r->published_objective << ','
        << objective_error(*r) << ',' << k.stat << ',' << k.eq << ',' << k.ineq << ',' << k.comp << '\n';
  }
  std::printf("wrote %s\n", path.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  Config cfg = parse_own_args(argc, argv);
  if (cfg.scenario != "reference")
    fail("unknown scenario '" + cfg.scenario + "' (available: reference; closed-loop scenarios come later)");

  const auto ocp_problems = load_reference(cfg, false);
  const auto dense_problems = load_reference(cfg, true);

  std::vector<std::unique_ptr<Row>> rows;
  for (const auto& entry : tools::solver_registry()) {
    if (!selected(cfg, entry.name)) continue;
    std::vector<std::pair<std::string, int>> variants = {{"", 0}};
    for (const auto& v : kVariants)
      if (entry.name == v.solver) variants.emplace_back(v.label, v.max_iter);
    const auto& problems = entry.takes_ocp ? ocp_problems : dense_problems;
    for (const auto& p : problems) {
      std::vector<int> nps = {-1};
      if (entry.takes_ocp && !cfg.nps.empty()) nps = cfg.nps;
      for (int np : nps)
        for (const auto& [label, max_iter] : variants)
          for (bool warm : {false, true}) {
            if ((warm && !cfg.warm) || (!warm && !cfg.cold)) continue;
            auto row = std::make_unique<Row>();
            row->solver = entry.name;
            row->mode = mode_of(entry.name) + (label.empty() ? "" : " " + label);
            row->problem = p.name;
            row->N = horizon_of(p);
            row->dense = p.is_dense();
            row->max_iter = max_iter;
            row->options.warm = warm;
            row->options.np = np;
            row->options.max_iter = max_iter;
            // Beside each warm row, the cold solve of its perturbed problem (start "cold*").
            std::unique_ptr<Row> cold_perturbed;
            if (warm) {
              cold_perturbed = std::make_unique<Row>();
              cold_perturbed->solver = row->solver;
              cold_perturbed->mode = row->mode;
              cold_perturbed->problem = row->problem;
              cold_perturbed->N = row->N;
              cold_perturbed->dense = row->dense;
              cold_perturbed->max_iter = row->max_iter;
              cold_perturbed->options = row->options;
              cold_perturbed->options.warm = false;
              cold_perturbed->options.perturb_cold = true;
            }
            add_prepared(entry, p, std::move(row), rows);
            if (cold_perturbed) add_prepared(entry, p, std::move(cold_perturbed), rows);
          }
    }
  }

  if (cfg.maros) add_maros_rows(cfg, rows);

  for (auto& r : rows) {
    const std::string structure =
        r->dense ? "dense" : (r->options.np < 0 ? "sparse" : "Np" + std::to_string(r->options.np));
    std::string name = cfg.scenario + "/" + r->solver + (r->max_iter > 0 ? "/it" + std::to_string(r->max_iter) : "") +
                       "/" + r->problem + "/" + structure +
                       "/" + start_of(*r);
    Row* raw = r.get();
    benchmark::RegisterBenchmark(name.c_str(), [raw](benchmark::State& st) { bench_row(st, raw); })
        ->UseManualTime()
        ->Unit(benchmark::kMicrosecond);
  }

  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  const std::string machine = machine_name();
  print_table(rows, machine);
  write_results(rows, cfg, machine);
  if (cfg.maros) {
    print_maros_table(rows, machine);
    write_maros_results(rows, cfg);
  }
  return 0;
}
