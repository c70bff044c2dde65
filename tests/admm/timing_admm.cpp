// Timing loop for the ADMM solvers on the reference MPC problems (not a test: disabled, no assertions).
// Run: legqp_test_admm --gtest_also_run_disabled_tests --gtest_filter='*AdmmTiming*'
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>

#include "io/dense_txt.hpp"
#include "io/ocp_json.hpp"
#include "legqp/core/timer.hpp"
#include "legqp/solvers/dense/dense_admm.hpp"
#include "legqp/solvers/ocp/ocp_admm.hpp"
#include "test_paths.hpp"

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

template <int N>
void time_ocp(const char* file, double eps, bool polish) {
  using L = legqp::io::MpcFileLayout<N>;
  legqp::io::json doc;
  std::string err;
  auto qp = std::make_unique<legqp::OcpQp<L>>();
  if (!legqp::io::read_json_file(legqp::test::shared_path(file), doc, err) || !legqp::io::load_ocp_qp(doc, *qp, err))
    return;
  legqp::AdmmSettings s;
  s.eps_abs = s.eps_rel = eps;
  s.polish = polish;
  auto solver = std::make_unique<legqp::OcpAdmm<legqp::OcpQp<L>>>(s);
  auto sol = std::make_unique<legqp::OcpSolution<L>>();
  const auto b0 = qp->template stage<0>().b;
  std::vector<double> cold, warm;
  int it_cold = 0, it_warm = 0;
  for (int rep = 0; rep < 200; ++rep) {
    qp->template stage<0>().b = b0;
    solver->reset();  // cold: new setup, scaling and factorisation, as a fresh OSQP setup + solve
    legqp::Stopwatch sw;
    auto info = solver->solve(*qp, *sol);
    cold.push_back(sw.elapsed());
    it_cold = info.iterations;
    qp->template stage<0>().b = b0 * 1.01;  // x0 +1 %
    sw.restart();
    info = solver->solve(*qp, *sol, legqp::WarmStart::kPrimalDual);
    warm.push_back(sw.elapsed());
    it_warm = info.iterations;
  }
  std::printf("OcpAdmm   %-28s eps %.0e polish %d: cold %8.1f us (%d it)  warm x0+1%% %8.1f us (%d it)\n", file, eps,
              polish, 1e6 * median(cold), it_cold, 1e6 * median(warm), it_warm);
}

void time_dense(const char* file, double eps, bool polish) {
  legqp::io::DenseFile f;
  std::string err;
  if (!legqp::io::read_dense_file(legqp::test::shared_path(file), f, err)) return;
  legqp::AdmmSettings s;
  s.eps_abs = s.eps_rel = eps;
  s.polish = polish;
  legqp::DenseAdmm<legqp::io::DynamicDenseQp> solver(f.qp.nv(), f.qp.neq(), f.qp.nin(), s);
  auto sol = legqp::io::DynamicDenseSolution::for_problem(f.qp);
  std::vector<double> cold, warm;
  int it_cold = 0, it_warm = 0;
  const auto g0 = f.qp.g;
  for (int rep = 0; rep < 50; ++rep) {
    f.qp.g = g0;
    solver.reset();
    legqp::Stopwatch sw;
    auto info = solver.solve(f.qp, sol);
    cold.push_back(sw.elapsed());
    it_cold = info.iterations;
    f.qp.g = g0 * 1.01;
    sw.restart();
    info = solver.solve(f.qp, sol, legqp::WarmStart::kPrimalDual);
    warm.push_back(sw.elapsed());
    it_warm = info.iterations;
  }
  std::printf("DenseAdmm %-28s eps %.0e polish %d: cold %8.1f us (%d it)  warm g+1%%  %8.1f us (%d it)\n", file, eps,
              polish, 1e6 * median(cold), it_cold, 1e6 * median(warm), it_warm);
}

}  // namespace

TEST(DISABLED_AdmmTiming, ReferenceProblems) {
  time_ocp<10>("data/ocp/qp_N10.json", 1e-3, false);
  time_ocp<20>("data/ocp/qp_N20.json", 1e-3, false);
  time_ocp<10>("data/ocp/qp_N10.json", 1e-6, true);
  time_ocp<20>("data/ocp/qp_N20.json", 1e-6, true);
  time_dense("data/dense/QUADMPC_N10.txt", 1e-3, false);
  time_dense("data/dense/QUADMPC_N20.txt", 1e-3, false);
}
