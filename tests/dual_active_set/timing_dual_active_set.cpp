// Timing loop on the condensed MPC (not a test: disabled, run with --gtest_also_run_disabled_tests).
// Prints cold and warm median solve times of both solvers on QUADMPC_N10 / N20; asserts nothing about time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "io/dense_txt.hpp"
#include "legqp/core/timer.hpp"
#include "legqp/solvers/dense/dual_active_set.hpp"
#include "legqp/solvers/dense/goldfarb_idnani.hpp"
#include "test_paths.hpp"

namespace {

using legqp::io::DynamicDenseQp;
using legqp::io::DynamicDenseSolution;

template <class Solver>
double median_us(Solver& s, const DynamicDenseQp& qp, DynamicDenseSolution& sol, legqp::WarmStart ws, int reps) {
  std::vector<double> t;
  t.reserve(reps);
  s.solve(qp, sol);
  for (int k = 0; k < reps; ++k) {
    legqp::Stopwatch sw;
    const auto info = s.solve(qp, sol, ws);
    t.push_back(sw.elapsed() * 1e6);
    EXPECT_EQ(info.status, legqp::Status::kSolved);
  }
  std::sort(t.begin(), t.end());
  std::printf("    %-28s min %8.1f us  median %8.1f us\n", ws == legqp::WarmStart::kNone ? "cold" : "warm (kPrimalDual)", t[0],
              t[reps / 2]);
  return t[reps / 2];
}

template <class Solver>
void time_solver(const char* name, const DynamicDenseQp& qp) {
  DynamicDenseSolution sol = DynamicDenseSolution::for_problem(qp);
  Solver s(qp.nv(), qp.neq(), qp.nin());
  std::printf("  %s\n", name);
  const double cold = median_us(s, qp, sol, legqp::WarmStart::kNone, 200);
  const double warm = median_us(s, qp, sol, legqp::WarmStart::kPrimalDual, 200);
  s.settings().reuse_matrices = true;
  std::printf("    with reuse_matrices:\n");
  const double cold_reuse = median_us(s, qp, sol, legqp::WarmStart::kNone, 200);
  const double warm_reuse = median_us(s, qp, sol, legqp::WarmStart::kPrimalDual, 200);
  std::printf("  %-16s n=%3d median: cold %8.1f us  warm %8.1f us  | reuse_matrices: cold %8.1f us  warm %8.1f us\n",
              name, qp.nv(), cold, warm, cold_reuse, warm_reuse);
}

TEST(DasGiTiming, DISABLED_QuadMpc) {
  for (const char* rel : {"data/dense/QUADMPC_N10.txt", "data/dense/QUADMPC_N20.txt"}) {
    legqp::io::DenseFile f;
    std::string err;
    ASSERT_TRUE(legqp::io::read_dense_file(legqp::test::shared_path(rel), f, err)) << err;
    std::printf("%s\n", rel);
    time_solver<legqp::DualActiveSet<DynamicDenseQp>>("DualActiveSet", f.qp);
    time_solver<legqp::GoldfarbIdnani<DynamicDenseQp>>("GoldfarbIdnani", f.qp);
  }
}

}  // namespace
