// Timing loop (printed only, built on request: target legqp_timing_prox_alm_online_active_set) of ProxAlm and
// OnlineActiveSet.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "legqp/solvers/dense/online_active_set.hpp"
#include "legqp/solvers/dense/prox_alm.hpp"
#include "support.hpp"

using Dyn = legqp::io::DynamicDenseQp;
using DynSol = legqp::io::DynamicDenseSolution;
using OasSettings = legqp::OnlineActiveSetSettings;

namespace {
template <class F>
double median_us(int reps, F&& f) {
  std::vector<double> t(reps);
  for (int r = 0; r < reps; ++r) {
    const auto a = std::chrono::steady_clock::now();
    f(r);
    t[r] = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - a).count();
  }
  std::sort(t.begin(), t.end());
  return t[reps / 2];
}
}  // namespace

// Timing loop (printed only): cold solve, and warm / hot start from the solution of the QP with g scaled by 1 -+ 1 %.
TEST(AlmOasTiming, QuadMpcN10) {
  auto f = legqp::test::load_dense("data/dense/QUADMPC_N10.txt");
  const Dyn& qp = f.qp;
  const int n = qp.nv(), neq = qp.neq(), nin = qp.nin();
  Dyn qa = qp, qb = qp;
  qa.g *= 1.01;
  qb.g *= 0.99;
  DynSol sol(n, neq, nin);
  const int reps = 50;
  legqp::ProxAlm<Dyn> alm(n, neq, nin);
  int ok = 0;
  const double alm_cold = median_us(reps, [&](int) { ok += alm.solve(qp, sol).ok(); });
  const double alm_warm = median_us(reps, [&](int r) {
    ok += alm.solve(r % 2 ? qa : qb, sol, legqp::WarmStart::kPrimalDual).ok();
  });
  legqp::OnlineActiveSet<Dyn> oas(n, neq, nin, OasSettings::mpc());
  const double oas_cold = median_us(reps, [&](int) { ok += oas.solve(qp, sol).ok(); });
  const double oas_hot = median_us(reps, [&](int r) {
    ok += oas.solve(r % 2 ? qa : qb, sol, legqp::WarmStart::kPrimalDual).ok();
  });
  legqp::OnlineActiveSet<Dyn> oasd(n, neq, nin, OasSettings::defaults());
  const double oasd_cold = median_us(reps, [&](int) { ok += oasd.solve(qp, sol).ok(); });
  const double oasd_hot = median_us(reps, [&](int r) {
    ok += oasd.solve(r % 2 ? qa : qb, sol, legqp::WarmStart::kPrimalDual).ok();
  });
  std::printf("QUADMPC_N10 median us: ProxAlm cold %.0f warm %.0f | OnlineActiveSet mpc cold %.0f hot %.0f | "
              "default cold %.0f hot %.0f\n",
              alm_cold, alm_warm, oas_cold, oas_hot, oasd_cold, oasd_hot);
  EXPECT_EQ(ok, 6 * reps);
}
