// RiccatiIpm timed on the shared MPC problems in a form that compiles against this tree and against older ones
// (scripts/compare_revisions.py builds it twice, against two revisions' headers, and alternates the binaries):
// so that "faster than before" is measured side by side in one run, not read from two days of a VM.
//
// Cases (speed_abs unless named): cold solves; warm solves of the problem with stage 0's b perturbed by +-1 %
// from the unperturbed solution (as legqp_bench_ocp's warm rows); the same warm solves declaring that only the
// vectors changed (where the tree has ProblemChange: -DLEGQP_REV_HAS_PROBLEM_CHANGE=1); and cold solves cut at
// max_iter = 1 and at max_iter = k, whose difference over the iterations between them is the cost of one
// iteration (the two are timed in alternating blocks, so that a drift of the clock falls on both). Output: one
// CSV line per case (case, N, iterations, status, median_us); with a directory argument, each complete case's
// solution as raw doubles, so the script can compare the two builds' answers; with a case name, that case only
// (both horizons), so the script can alternate the builds case by case.
//
// Usage: legqp_bench_revisions SHARED_DIR REPS [SOLUTION_DIR|-] [CASE]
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

template <int N>
bool run(const std::string& shared, int reps, const char* out_dir, const std::string& only) {
  using Layout = io::MpcFileLayout<N>;
  using Qp = OcpQp<Layout>;
  const std::string path = shared + "/data/ocp/qp_N" + std::to_string(N) + ".json";
  auto qp = std::make_unique<Qp>();
  io::json doc;
  std::string err;
  if (!io::read_json_file(path, doc, err) || !io::load_ocp_qp(doc, *qp, err)) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), err.c_str());
    return false;
  }
  auto perturbed = std::make_unique<Qp>(*qp);
  auto& b = perturbed->template stage<0>().b;
  for (int i = 0; i < b.size(); ++i) b[i] *= 1.0 + (i % 2 == 0 ? 1e-2 : -1e-2);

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
  std::printf("case,N,iterations,status,median_us\n");
  const bool ok = run<10>(shared, reps, out_dir, only) && run<20>(shared, reps, out_dir, only);
  return ok ? 0 : 1;
}
