// The solvers timed on the shared MPC problems in a form that compiles against this tree and against older ones
// (scripts/compare_revisions.py builds it twice, against two revisions' headers, and alternates the binaries):
// so that "faster than before" and "the same answers as before" are measured side by side in one run, not read
// from two days of a VM.
//
// RiccatiIpm's cases (speed_abs unless named): cold solves; warm solves of the problem with stage 0's b perturbed
// by +-1 % from the unperturbed solution (as legqp_bench_ocp's warm rows); the same warm solves declaring that only
// the vectors changed (where the tree has ProblemChange: -DLEGQP_REV_HAS_PROBLEM_CHANGE=1); and cold solves cut at
// max_iter = 1 and at max_iter = k, whose difference over the iterations between them is the cost of one
// iteration (the two are timed in alternating blocks, so that a drift of the clock falls on both).
//
// Every other solver (built with -DLEGQP_REV_ALL_SOLVERS=1, the default; the script builds without them when it
// times RiccatiIpm only, which keeps that build as short as it was): OcpAdmm on the same OCP files, cold and
// warm as RiccatiIpm's plain warm case; and each dense solver on the fully condensed files
// ../shared/data/dense/QUADMPC_N10.txt and QUADMPC_N20.txt (N below is the file's horizon), cold, and warm as
// legqp_bench_ocp's dense warm rows: g perturbed componentwise by +-1 %, each solve warm-started
// (WarmStart::kPrimalDual) from the unperturbed problem's solution, restored before each solve. These are the
// cases a refactor of the solvers must leave unchanged: same iterations, same answers, no slower.
//
// Output: one CSV line per case (case, N, iterations, status, median_us); with a directory argument, each complete
// case's solution as raw doubles, so the script can compare the two builds' answers; with a case name, that case only
// (both horizons), so the script can alternate the builds case by case.
//
// Usage: legqp_bench_revisions SHARED_DIR REPS [SOLUTION_DIR|-] [CASE]
// (without CASE every compiled case runs; an unknown CASE is an error, so that a misspelt name is not an empty
// table)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "io/ocp_json.hpp"
#include "legqp/solvers/ocp/riccati_ipm.hpp"

#ifndef LEGQP_REV_HAS_PROBLEM_CHANGE
#define LEGQP_REV_HAS_PROBLEM_CHANGE 1
#endif
#ifndef LEGQP_REV_ALL_SOLVERS
#define LEGQP_REV_ALL_SOLVERS 1
#endif

#if LEGQP_REV_ALL_SOLVERS
// Only API that 424bdb1 (the speed work's base) already had: constructors (nv, neq, nin, settings), solve(qp, sol,
// ws), the Settings' presets and io::read_dense_file.
#include "io/dense_txt.hpp"
#include "legqp/solvers/dense/dense_admm.hpp"
#include "legqp/solvers/dense/dense_ipm.hpp"
#include "legqp/solvers/dense/dual_active_set.hpp"
#include "legqp/solvers/dense/goldfarb_idnani.hpp"
#include "legqp/solvers/dense/online_active_set.hpp"
#include "legqp/solvers/dense/prox_alm.hpp"
#include "legqp/solvers/ocp/ocp_admm.hpp"
#endif

namespace {

using namespace legqp;

struct Case {
  const char* name;
  IpmMode mode;
  int warm;      // 0 cold, 1 warm, 2 warm declaring vectors_only()
  int max_iter;  // 0: the mode's limit
  bool keep;     // write the solution (complete solves only)
};

template <class Sol>
void write_solution(const std::string& path, const Sol& sol) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return;
  for_each_stage(
      [&](int, const auto& s) {
        const auto put = [&](const auto& v) {
          if (v.size() > 0) std::fwrite(v.data(), sizeof(double), static_cast<size_t>(v.size()), f);
        };
        put(s.u);
        put(s.x);
        put(s.pi);
        put(s.lam_lbu);
        put(s.lam_ubu);
        put(s.lam_lbx);
        put(s.lam_ubx);
        put(s.lam_lg);
        put(s.lam_ug);
      },
      sol.stages);
  std::fclose(f);
}

/// The OCP file of horizon N and its warm problem (stage 0's b, which holds A x0, perturbed by +-1 %); false with
/// a message when the file does not load.
template <int N>
bool load_ocp(const std::string& shared, std::unique_ptr<OcpQp<io::MpcFileLayout<N>>>& qp,
              std::unique_ptr<OcpQp<io::MpcFileLayout<N>>>& perturbed) {
  using Qp = OcpQp<io::MpcFileLayout<N>>;
  const std::string path = shared + "/data/ocp/qp_N" + std::to_string(N) + ".json";
  qp = std::make_unique<Qp>();
  io::json doc;
  std::string err;
  if (!io::read_json_file(path, doc, err) || !io::load_ocp_qp(doc, *qp, err)) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), err.c_str());
    return false;
  }
  perturbed = std::make_unique<Qp>(*qp);
  auto& b = perturbed->template stage<0>().b;
  for (int i = 0; i < b.size(); ++i) b[i] *= 1.0 + (i % 2 == 0 ? 1e-2 : -1e-2);
  return true;
}

/// RiccatiIpm's cases: the names run() knows, so that main() loads the OCP files only for them.
constexpr const char* kIpmCases[] = {"cold",         "warm",         "warm_declared", "cold_balance",
                                     "warm_balance", "iteration"};

template <int N>
bool run(const std::string& shared, int reps, const char* out_dir, const std::string& only) {
  using Layout = io::MpcFileLayout<N>;
  using Qp = OcpQp<Layout>;
  std::unique_ptr<Qp> qp, perturbed;
  if (!load_ocp<N>(shared, qp, perturbed)) return false;

  const Case cases[] = {
      {"cold", IpmMode::kSpeedAbs, 0, 0, true},        {"warm", IpmMode::kSpeedAbs, 1, 0, true},
#if LEGQP_REV_HAS_PROBLEM_CHANGE
      {"warm_declared", IpmMode::kSpeedAbs, 2, 0, true},
#endif
      {"cold_balance", IpmMode::kBalance, 0, 0, true}, {"warm_balance", IpmMode::kBalance, 1, 0, true},
  };
  for (const Case& c : cases) {
    if (!only.empty() && only != c.name) continue;
    IpmSettings settings = IpmSettings::for_mode(c.mode);
    if (c.max_iter > 0) settings.max_iter = c.max_iter;
    auto solver = std::make_unique<RiccatiIpm<Qp>>(settings);
    auto start = std::make_unique<OcpSolution<Layout>>();
    auto sol = std::make_unique<OcpSolution<Layout>>();
    if (c.warm != 0) solver->solve(*qp, *start);  // the warm start point: the unperturbed problem's solution
    std::vector<double> times;
    times.reserve(static_cast<size_t>(reps));
    SolveInfo info;
    for (int r = 0; r < reps; ++r) {
      *sol = *start;
      const auto t0 = std::chrono::steady_clock::now();
      if (c.warm == 0) {
        info = solver->solve(*qp, *sol);
      } else if (c.warm == 1) {
        info = solver->solve(*perturbed, *sol, WarmStart::kPrimalDual);
      } else {
#if LEGQP_REV_HAS_PROBLEM_CHANGE
        info = solver->solve(*perturbed, *sol, WarmStart::kPrimalDual, ProblemChange::vectors_only());
#endif
      }
      const auto t1 = std::chrono::steady_clock::now();
      times.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    std::sort(times.begin(), times.end());
    std::printf("%s,%d,%d,%d,%.3f\n", c.name, N, info.iterations, static_cast<int>(info.status),
                times[times.size() / 2]);
    if (out_dir != nullptr && c.keep)
      write_solution(std::string(out_dir) + "/" + c.name + "_N" + std::to_string(N) + ".bin", *sol);
  }
  if (only.empty() || only == "iteration") {
    // Cold solves cut after 1 and after k iterations.
    const int cut[2] = {1, N == 10 ? 2 : 3};
    const char* names[2] = {"cold_iter1", "cold_iterk"};
    std::unique_ptr<RiccatiIpm<Qp>> solvers[2];
    for (int i = 0; i < 2; ++i) {
      IpmSettings settings = IpmSettings::for_mode(IpmMode::kSpeedAbs);
      settings.max_iter = cut[i];
      solvers[i] = std::make_unique<RiccatiIpm<Qp>>(settings);
    }
    auto sol = std::make_unique<OcpSolution<Layout>>();
    std::vector<double> times[2];
    SolveInfo info[2];
    // In blocks of 50 solves: each block runs with its own workspace in cache, as a single case does.
    constexpr int kBlock = 50;
    for (int r = 0; r < reps; r += kBlock)
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < kBlock; ++j) {
          const auto t0 = std::chrono::steady_clock::now();
          info[i] = solvers[i]->solve(*qp, *sol);
          const auto t1 = std::chrono::steady_clock::now();
          times[i].push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
        }
    for (int i = 0; i < 2; ++i) {
      std::sort(times[i].begin(), times[i].end());
      std::printf("%s,%d,%d,%d,%.3f\n", names[i], N, info[i].iterations, static_cast<int>(info[i].status),
                  times[i][times[i].size() / 2]);
    }
  }
  return true;
}

#if LEGQP_REV_ALL_SOLVERS
/// Median of a case's solve times (sorts them).
double median(std::vector<double>& times) {
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

/// OcpAdmm (OSQP defaults, as the registry's `admm` entry) on the OCP file of horizon N: cold solves, and warm
/// solves of the perturbed problem from the unperturbed solution, the start restored before each solve.
template <int N>
bool run_ocp_admm(const std::string& shared, int reps, const char* out_dir, const std::string& only) {
  using Layout = io::MpcFileLayout<N>;
  using Qp = OcpQp<Layout>;
  std::unique_ptr<Qp> qp, perturbed;
  if (!load_ocp<N>(shared, qp, perturbed)) return false;
  for (const bool warm : {false, true}) {
    const std::string name = warm ? "ocp_admm_warm" : "ocp_admm_cold";
    if (!only.empty() && only != name) continue;
    auto solver = std::make_unique<OcpAdmm<Qp>>(AdmmSettings{});
    auto start = std::make_unique<OcpSolution<Layout>>();
    auto sol = std::make_unique<OcpSolution<Layout>>();
    if (warm) solver->solve(*qp, *start);
    std::vector<double> times;
    times.reserve(static_cast<size_t>(reps));
    SolveInfo info;
    for (int r = 0; r < reps; ++r) {
      *sol = *start;
      const auto t0 = std::chrono::steady_clock::now();
      info = warm ? solver->solve(*perturbed, *sol, WarmStart::kPrimalDual) : solver->solve(*qp, *sol);
      const auto t1 = std::chrono::steady_clock::now();
      times.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    std::printf("%s,%d,%d,%d,%.3f\n", name.c_str(), N, info.iterations, static_cast<int>(info.status),
                median(times));
    if (out_dir != nullptr) write_solution(std::string(out_dir) + "/" + name + "_N" + std::to_string(N) + ".bin", *sol);
  }
  return true;
}

/// Every multiplier with the primal: a refactor that changed only a dual would otherwise pass unnoticed.
void write_dense_solution(const std::string& path, const io::DynamicDenseSolution& sol) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return;
  const auto put = [&](const Eigen::VectorXd& v) {
    if (v.size() > 0) std::fwrite(v.data(), sizeof(double), static_cast<size_t>(v.size()), f);
  };
  put(sol.x);
  put(sol.y);
  put(sol.lam_lg);
  put(sol.lam_ug);
  put(sol.lam_lb);
  put(sol.lam_ub);
  std::fclose(f);
}

/// One dense solver configuration (`name`_cold and `name`_warm) on a dense file: the solver is built as the
/// registry builds it, Solver(nv, neq, nin, settings), and the warm start point is its own cold solve of the
/// unperturbed problem, as in legqp_bench_ocp, so that both builds time the same work.
template <template <class> class Solver>
void run_dense_solver(const std::string& name, const typename Solver<io::DynamicDenseQp>::Settings& settings,
                      const io::DynamicDenseQp& qp, const io::DynamicDenseQp& perturbed, int n, int reps,
                      const char* out_dir, const std::string& only) {
  for (const bool warm : {false, true}) {
    const std::string full = name + (warm ? "_warm" : "_cold");
    if (!only.empty() && only != full) continue;
    auto solver = std::make_unique<Solver<io::DynamicDenseQp>>(qp.nv(), qp.neq(), qp.nin(), settings);
    io::DynamicDenseSolution start(qp.nv(), qp.neq(), qp.nin());
    if (warm) solver->solve(qp, start, WarmStart::kNone);
    io::DynamicDenseSolution sol = start;
    std::vector<double> times;
    times.reserve(static_cast<size_t>(reps));
    SolveInfo info;
    for (int r = 0; r < reps; ++r) {
      sol = start;  // same sizes: no allocation in the loop
      const auto t0 = std::chrono::steady_clock::now();
      info = warm ? solver->solve(perturbed, sol, WarmStart::kPrimalDual) : solver->solve(qp, sol, WarmStart::kNone);
      const auto t1 = std::chrono::steady_clock::now();
      times.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    std::printf("%s,%d,%d,%d,%.3f\n", full.c_str(), n, info.iterations, static_cast<int>(info.status),
                median(times));
    if (out_dir != nullptr)
      write_dense_solution(std::string(out_dir) + "/" + full + "_N" + std::to_string(n) + ".bin", sol);
  }
}

/// The dense solvers' configurations: each solver's registry entry with its defaults, OnlineActiveSet also with its
/// MPC preset (the closed loop's), DenseIpm in speed_abs (the closed loop's mode) and in balance.
constexpr const char* kDenseSolvers[] = {"dual_active_set", "goldfarb_idnani", "online_active_set",
                                         "online_active_set_mpc", "prox_alm", "dense_ipm", "dense_ipm_balance",
                                         "dense_admm"};

/// Every dense case on QUADMPC_N`n`.txt.
bool run_dense(const std::string& shared, int n, int reps, const char* out_dir, const std::string& only) {
  const std::string path = shared + "/data/dense/QUADMPC_N" + std::to_string(n) + ".txt";
  io::DenseFile file;
  std::string err;
  if (!io::read_dense_file(path, file, err)) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), err.c_str());
    return false;
  }
  const io::DynamicDenseQp& qp = file.qp;
  io::DynamicDenseQp perturbed = qp;
  for (Eigen::Index i = 0; i < perturbed.g.size(); ++i) perturbed.g[i] *= 1.0 + (i % 2 == 0 ? 1e-2 : -1e-2);
  run_dense_solver<DualActiveSet>("dual_active_set", DualActiveSetSettings{}, qp, perturbed, n, reps, out_dir, only);
  run_dense_solver<GoldfarbIdnani>("goldfarb_idnani", GoldfarbIdnaniSettings{}, qp, perturbed, n, reps, out_dir,
                                   only);
  run_dense_solver<OnlineActiveSet>("online_active_set", OnlineActiveSetSettings::defaults(), qp, perturbed, n, reps,
                                    out_dir, only);
  run_dense_solver<OnlineActiveSet>("online_active_set_mpc", OnlineActiveSetSettings::mpc(), qp, perturbed, n, reps,
                                    out_dir, only);
  run_dense_solver<ProxAlm>("prox_alm", ProxAlmSettings{}, qp, perturbed, n, reps, out_dir, only);
  run_dense_solver<DenseIpm>("dense_ipm", IpmSettings::for_mode(IpmMode::kSpeedAbs), qp, perturbed, n, reps, out_dir,
                             only);
  run_dense_solver<DenseIpm>("dense_ipm_balance", IpmSettings::for_mode(IpmMode::kBalance), qp, perturbed, n, reps,
                             out_dir, only);
  run_dense_solver<DenseAdmm>("dense_admm", AdmmSettings{}, qp, perturbed, n, reps, out_dir, only);
  return true;
}
#endif

/// Whether `only` names one of `names`' cases (a dense solver's NAME_cold or NAME_warm with `suffixed`).
template <size_t K>
bool names_case(const char* const (&names)[K], const std::string& only, bool suffixed) {
  for (const char* n : names) {
    if (!suffixed && only == n) return true;
    if (suffixed && (only == std::string(n) + "_cold" || only == std::string(n) + "_warm")) return true;
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s SHARED_DIR REPS [SOLUTION_DIR|-] [CASE]\n", argv[0]);
    return 2;
  }
  const std::string shared = argv[1];
  const int reps = std::max(1, std::atoi(argv[2]));
  const char* out_dir = argc > 3 && std::string(argv[3]) != "-" ? argv[3] : nullptr;
  const std::string only = argc > 4 ? argv[4] : "";
  const bool ipm = only.empty() || names_case(kIpmCases, only, false);
#if LEGQP_REV_ALL_SOLVERS
  constexpr const char* kOcpAdmm[] = {"ocp_admm"};
  const bool admm = only.empty() || names_case(kOcpAdmm, only, true);
  const bool dense = only.empty() || names_case(kDenseSolvers, only, true);
#else
  const bool admm = false, dense = false;
#endif
  if (!ipm && !admm && !dense) {
    std::fprintf(stderr, "%s: no case '%s' in this build%s\n", argv[0], only.c_str(),
                 LEGQP_REV_ALL_SOLVERS ? "" : " (built with LEGQP_REV_ALL_SOLVERS=0: RiccatiIpm's cases only)");
    return 2;
  }
  std::printf("case,N,iterations,status,median_us\n");
  bool ok = true;
  if (ipm) ok = ok && run<10>(shared, reps, out_dir, only) && run<20>(shared, reps, out_dir, only);
#if LEGQP_REV_ALL_SOLVERS
  if (admm) ok = ok && run_ocp_admm<10>(shared, reps, out_dir, only) && run_ocp_admm<20>(shared, reps, out_dir, only);
  if (dense) ok = ok && run_dense(shared, 10, reps, out_dir, only) && run_dense(shared, 20, reps, out_dir, only);
#endif
  return ok ? 0 : 1;
}
