// Both solvers: statuses on infeasible / unbounded / bad data, agreement on random QPs, warm and hot starts,
// allocation-free solves, and a timing loop on the condensed MPC QP (printed, not asserted).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <memory>

#include "alloc_counter.hpp"
#include "legqp/solvers/dense/online_active_set.hpp"
#include "legqp/solvers/dense/prox_alm.hpp"
#include "support.hpp"

#if __has_include("legqp/solvers/dense/dense_ipm.hpp")
#include "legqp/solvers/dense/dense_ipm.hpp"
#define LEGQP_TEST_HAVE_DENSE_IPM 1
#endif

namespace {
using legqp::kInf;
using legqp::Status;
using Dyn = legqp::io::DynamicDenseQp;
using DynSol = legqp::io::DynamicDenseSolution;
using OasSettings = legqp::OnlineActiveSetSettings;

// x1 + x2 >= 3 with x <= 1: no point.
template <class Qp>
Qp infeasible_rows() {
  Qp qp(2, 0, 1);
  qp.H.setIdentity();
  qp.C << 1.0, 1.0;
  qp.lg << 3.0;
  qp.ub.setConstant(1.0);
  return qp;
}
// x1 + x2 = 1 and x1 + x2 = 2.
Dyn infeasible_equalities() {
  Dyn qp(2, 2, 0);
  qp.H.setIdentity();
  qp.A << 1.0, 1.0, 1.0, 1.0;
  qp.b << 1.0, 2.0;
  return qp;
}
// min 1/2 x1^2 - x2 - x3 s.t. x1 <= 1, x2 - x3 <= 1 (x2 + x3 unbounded above).
Dyn unbounded() {
  Dyn qp(3, 0, 1);
  qp.H.setZero();
  qp.H(0, 0) = 1.0;
  qp.g << 0.0, -1.0, -1.0;
  qp.C << 0.0, 1.0, -1.0;
  qp.ug << 1.0;
  qp.ub[0] = 1.0;
  return qp;
}
}  // namespace

TEST(ProxAlmStatus, PrimalInfeasible) {
  auto qp = infeasible_rows<Dyn>();
  legqp::ProxAlm<Dyn> alm(2, 0, 1);
  DynSol sol(2, 0, 1);
  EXPECT_EQ(alm.solve(qp, sol).status, Status::kPrimalInfeasible);
  auto qe = infeasible_equalities();
  legqp::ProxAlm<Dyn> alm2(2, 2, 0);
  DynSol sol2(2, 2, 0);
  EXPECT_EQ(alm2.solve(qe, sol2).status, Status::kPrimalInfeasible);
}

TEST(ProxAlmStatus, DualInfeasible) {
  auto qp = unbounded();
  legqp::ProxAlm<Dyn> alm(3, 0, 1);
  DynSol sol(3, 0, 1);
  EXPECT_EQ(alm.solve(qp, sol).status, Status::kDualInfeasible);
}

TEST(OnlineActiveSetStatus, PrimalInfeasible) {
  for (const auto& s : {OasSettings::defaults(), OasSettings::mpc()}) {
    auto qp = infeasible_rows<Dyn>();
    legqp::OnlineActiveSet<Dyn> oas(2, 0, 1, s);
    DynSol sol(2, 0, 1);
    EXPECT_EQ(oas.solve(qp, sol).status, Status::kPrimalInfeasible);
    auto qe = infeasible_equalities();
    legqp::OnlineActiveSet<Dyn> oas2(2, 2, 0, s);
    DynSol sol2(2, 2, 0);
    EXPECT_EQ(oas2.solve(qe, sol2).status, Status::kPrimalInfeasible);
  }
}

TEST(OnlineActiveSetStatus, UnboundedIsDualInfeasibleWithRegularisationNotConvexWithout) {
  auto qp = unbounded();
  DynSol sol(3, 0, 1);
  legqp::OnlineActiveSet<Dyn> mpc(3, 0, 1, OasSettings::mpc());
  EXPECT_EQ(mpc.solve(qp, sol).status, Status::kDualInfeasible);
  legqp::OnlineActiveSet<Dyn> plain(3, 0, 1, OasSettings::defaults());
  EXPECT_EQ(plain.solve(qp, sol).status, Status::kNotConvex);
}

TEST(AlmOasStatus, InvalidInputAndLimits) {
  using Qp = legqp::DenseQp<4, 1, 2>;
  std::mt19937 rng(7);
  Qp qp;
  legqp::test::random_qp(qp, rng);
  legqp::DenseSolution<4, 1, 2> sol;
  legqp::ProxAlm<Qp> alm;
  legqp::OnlineActiveSet<Qp> oas;
  EXPECT_EQ(alm.solve(qp, sol).status, Status::kSolved);
  EXPECT_EQ(oas.solve(qp, sol).status, Status::kSolved);
  Qp bad = qp;
  bad.H(1, 1) = std::nan("");
  EXPECT_EQ(alm.solve(bad, sol).status, Status::kInvalidInput);
  EXPECT_EQ(oas.solve(bad, sol).status, Status::kInvalidInput);
  bad = qp;
  bad.lb[0] = bad.ub[0] + 1.0;
  EXPECT_EQ(alm.solve(bad, sol).status, Status::kInvalidInput);
  EXPECT_EQ(oas.solve(bad, sol).status, Status::kInvalidInput);
  // Not positive semidefinite and the active set needs it: -x1^2 without bounds.
  Qp nc = qp;
  nc.H.setIdentity();
  nc.H(0, 0) = -1.0;
  nc.lb.setConstant(-kInf);
  nc.ub.setConstant(kInf);
  nc.lg.setConstant(-kInf);
  nc.ug.setConstant(kInf);
  EXPECT_EQ(oas.solve(nc, sol).status, Status::kNotConvex);
  EXPECT_EQ(alm.solve(nc, sol).status, Status::kNotConvex);
  // Limits.
  legqp::ProxAlmSettings s1;
  s1.max_iter = 1;
  s1.eps_abs = 1e-12;
  legqp::ProxAlm<Qp> alm1(4, 1, 2, s1);
  EXPECT_EQ(alm1.solve(qp, sol).status, Status::kMaxIterations);
  legqp::ProxAlmSettings s2;
  s2.time_budget_s = 1e-12;
  legqp::ProxAlm<Qp> alm2(4, 1, 2, s2);
  EXPECT_EQ(alm2.solve(qp, sol).status, Status::kTimeLimit);
}

TEST(OnlineActiveSetStatus, IterationAndTimeLimits) {
  auto f = legqp::test::load_dense("data/maros/HS118.txt");
  DynSol sol(f.qp.nv(), f.qp.neq(), f.qp.nin());
  auto s = OasSettings::defaults();
  s.max_iter = 1;
  legqp::OnlineActiveSet<Dyn> oas(f.qp.nv(), f.qp.neq(), f.qp.nin(), s);
  EXPECT_EQ(oas.solve(f.qp, sol).status, Status::kMaxIterations);
  EXPECT_FALSE(oas.has_hot_start());
  s.max_iter = 0;
  s.time_budget_s = 1e-12;
  legqp::OnlineActiveSet<Dyn> oas2(f.qp.nv(), f.qp.neq(), f.qp.nin(), s);
  EXPECT_EQ(oas2.solve(f.qp, sol).status, Status::kTimeLimit);
}

namespace {
template <int NV, int NEQ, int NIN>
void agree_on_random(int n, int neq, int nin, unsigned seed, int count) {
  using Qp = legqp::DenseQp<NV, NEQ, NIN>;
  using Sol = legqp::DenseSolution<NV, NEQ, NIN>;
  std::mt19937 rng(seed);
  auto qp = std::make_unique<Qp>(n, neq, nin);
  Sol a(n, neq, nin), b(n, neq, nin);
  legqp::ProxAlm<Qp> alm(n, neq, nin, legqp::test::tight_alm(1e-10));
  legqp::OnlineActiveSet<Qp> oas(n, neq, nin);
  for (int t = 0; t < count; ++t) {
    SCOPED_TRACE(t);
    legqp::test::random_qp(*qp, rng);
    ASSERT_EQ(alm.solve(*qp, a).status, Status::kSolved);
    ASSERT_EQ(oas.solve(*qp, b).status, Status::kSolved);
    EXPECT_LE((a.x - b.x).template lpNorm<Eigen::Infinity>(), 1e-8);
    EXPECT_LE(legqp::kkt_residual(*qp, a).max(), 1e-8);
    EXPECT_LE(legqp::kkt_residual(*qp, b).max(), 1e-8);
#ifdef LEGQP_TEST_HAVE_DENSE_IPM
    legqp::DenseIpm<Qp> ipm(n, neq, nin, legqp::IpmSettings::for_mode(legqp::IpmMode::kBalance));
    Sol c(n, neq, nin);
    ASSERT_EQ(ipm.solve(*qp, c).status, Status::kSolved);
    // The IPM stops at its own tolerances (balance: 1e-6 stationarity, 1e-8 feasibility): compare at that level.
    EXPECT_LE((c.x - b.x).template lpNorm<Eigen::Infinity>(), 1e-5);
    const double fb = legqp::objective(*qp, b.x);
    EXPECT_LE(std::abs(legqp::objective(*qp, c.x) - fb), 1e-6 * std::max(1.0, std::abs(fb)));
#endif
  }
}
}  // namespace

TEST(AlmOasAgreement, RandomFixedSize) { agree_on_random<12, 3, 8>(12, 3, 8, 11, 30); }
TEST(AlmOasAgreement, RandomDynamicSize) {
  agree_on_random<legqp::Dynamic, legqp::Dynamic, legqp::Dynamic>(40, 10, 30, 12, 10);
}

// Degenerate problems (tight, repeated and equal-sided rows, fixed variables, dependent equalities, semidefinite H):
// both presets of OnlineActiveSet (the default one regularised) agree with ProxAlm in objective and KKT residual.
TEST(AlmOasAgreement, RandomDegenerate) {
  std::mt19937 rng(21);
  using Qp = legqp::io::DynamicDenseQp;
  auto s_def = OasSettings::defaults();
  s_def.enable_regularisation = true;
  s_def.num_regularisation_steps = 1;
  for (int t = 0; t < 60; ++t) {
    SCOPED_TRACE(t);
    const int n = 2 + static_cast<int>(rng() % 14), neq = static_cast<int>(rng() % (n / 2 + 1)),
              nin = static_cast<int>(rng() % (2 * n));
    Qp qp(n, neq, nin);
    legqp::test::random_degenerate_qp(qp, rng, t);
    DynSol a(n, neq, nin), b(n, neq, nin);
    legqp::ProxAlm<Qp> alm(n, neq, nin, legqp::test::tight_alm(1e-10));
    ASSERT_EQ(alm.solve(qp, a).status, Status::kSolved);
    const double fa = legqp::objective(qp, a.x);
    for (const auto& s : {s_def, OasSettings::mpc()}) {
      legqp::OnlineActiveSet<Qp> oas(n, neq, nin, s);
      ASSERT_EQ(oas.solve(qp, b).status, Status::kSolved);
      EXPECT_LE(legqp::kkt_residual(qp, b).max(), 1e-6);
      EXPECT_LE(std::abs(legqp::objective(qp, b.x) - fa), 1e-6 * std::max(1.0, std::abs(fa)));
    }
  }
}

namespace {
// A slowly changing sequence: the gradient and the bounds drift a little at each step.
template <class Qp>
void drift(Qp& qp, std::mt19937& rng, double size) {
  std::normal_distribution<double> nd(0.0, size);
  for (int i = 0; i < qp.nv(); ++i) qp.g[i] += nd(rng);
  for (int i = 0; i < qp.nin(); ++i) {
    const double d = nd(rng);
    if (legqp::finite_lower(qp.lg[i])) qp.lg[i] += d;
    if (legqp::finite_upper(qp.ug[i])) qp.ug[i] += d;
  }
}
}  // namespace

TEST(ProxAlmWarmStart, FewerIterationsOnSlowlyChangingSequence) {
  using Qp = legqp::DenseQp<20, 4, 15>;
  std::mt19937 rng(3);
  Qp qp;
  legqp::test::random_qp(qp, rng);
  legqp::DenseSolution<20, 4, 15> cold_sol, warm_sol;
  legqp::ProxAlm<Qp> cold, warm;
  ASSERT_EQ(warm.solve(qp, warm_sol).status, Status::kSolved);
  int it_cold = 0, it_warm = 0;
  for (int t = 0; t < 20; ++t) {
    drift(qp, rng, 0.01);
    ASSERT_EQ(cold.solve(qp, cold_sol).status, Status::kSolved);
    it_cold += cold.inner_iterations();
    ASSERT_EQ(warm.solve(qp, warm_sol, legqp::WarmStart::kPrimalDual).status, Status::kSolved);
    it_warm += warm.inner_iterations();
    EXPECT_LE((cold_sol.x - warm_sol.x).lpNorm<Eigen::Infinity>(), 1e-4);
  }
  EXPECT_LT(it_warm, it_cold);
}

TEST(OnlineActiveSetHotStart, FewerWorkingSetChangesOnSlowlyChangingSequence) {
  using Qp = legqp::DenseQp<20, 4, 15>;
  std::mt19937 rng(4);
  Qp qp;
  legqp::test::random_qp(qp, rng);
  legqp::DenseSolution<20, 4, 15> cold_sol, hot_sol;
  legqp::OnlineActiveSet<Qp> cold, hot;
  ASSERT_EQ(hot.solve(qp, hot_sol).status, Status::kSolved);
  int it_cold = 0, it_hot = 0;
  for (int t = 0; t < 20; ++t) {
    drift(qp, rng, 0.01);
    ASSERT_EQ(cold.solve(qp, cold_sol).status, Status::kSolved);
    const auto info = hot.solve(qp, hot_sol, legqp::WarmStart::kPrimalDual);
    ASSERT_EQ(info.status, Status::kSolved);
    it_cold += cold.solve(qp, cold_sol).iterations;
    it_hot += info.iterations;
    EXPECT_LE((cold_sol.x - hot_sol.x).lpNorm<Eigen::Infinity>(), 1e-8);
    EXPECT_LE(legqp::kkt_residual(qp, hot_sol).max(), 1e-8);
  }
  EXPECT_LT(it_hot, it_cold);
  EXPECT_TRUE(hot.has_hot_start());
}

TEST(OnlineActiveSetHotStart, ChangedMatricesReuseTheWorkingSet) {
  using Qp = legqp::DenseQp<10, 2, 6>;
  std::mt19937 rng(5);
  Qp qp;
  legqp::test::random_qp(qp, rng);
  legqp::DenseSolution<10, 2, 6> sol, ref;
  legqp::OnlineActiveSet<Qp> hot, cold;
  ASSERT_EQ(hot.solve(qp, sol).status, Status::kSolved);
  for (int t = 0; t < 5; ++t) {
    qp.H.diagonal().array() += 0.01;
    qp.C(0, 0) += 0.01;
    ASSERT_EQ(hot.solve(qp, sol, legqp::WarmStart::kPrimalDual).status, Status::kSolved);
    ASSERT_EQ(cold.solve(qp, ref).status, Status::kSolved);
    EXPECT_LE((sol.x - ref.x).lpNorm<Eigen::Infinity>(), 1e-8);
  }
}

TEST(AlmOasAllocations, FixedSizeSolvesDoNotAllocate) {
  using Qp = legqp::DenseQp<30, 6, 20>;
  std::mt19937 rng(9);
  Qp qp;
  legqp::test::random_qp(qp, rng);
  legqp::DenseSolution<30, 6, 20> sol;
  legqp::ProxAlm<Qp> alm;
  legqp::OnlineActiveSet<Qp> oas;
  legqp::OnlineActiveSet<Qp> oas_mpc(30, 6, 20, OasSettings::mpc());
  int solved = 0;
  legqp::test::AllocationWindow window;
  for (int t = 0; t < 5; ++t) {
    solved += alm.solve(qp, sol).ok();
    solved += alm.solve(qp, sol, legqp::WarmStart::kPrimalDual).ok();
    solved += oas.solve(qp, sol).ok();
    solved += oas.solve(qp, sol, legqp::WarmStart::kPrimalDual).ok();
    solved += oas_mpc.solve(qp, sol, legqp::WarmStart::kPrimalDual).ok();
    qp.g[0] += 0.01;
  }
  EXPECT_EQ(window.count(), 0u);
  EXPECT_EQ(solved, 25);
}

TEST(AlmOasAllocations, DynamicSizeSolvesDoNotAllocate) {
  auto f = legqp::test::load_dense("data/dense/QUADMPC_N10.txt");
  auto& qp = f.qp;
  const int n = qp.nv(), neq = qp.neq(), nin = qp.nin();
  DynSol sol(n, neq, nin);
  legqp::ProxAlm<Dyn> alm(n, neq, nin);
  legqp::OnlineActiveSet<Dyn> oas(n, neq, nin, OasSettings::mpc());
  auto H2 = qp.H;  // matrices that change (SQProblem-like hot start) are set up outside the window
  H2.diagonal().array() += 1e-3;
  Dyn qp2 = qp;
  qp2.H = H2;
  int solved = 0;
  legqp::test::AllocationWindow window;
  for (int t = 0; t < 3; ++t) {
    solved += alm.solve(qp, sol).ok();
    solved += alm.solve(qp, sol, legqp::WarmStart::kPrimalDual).ok();
    solved += oas.solve(qp, sol).ok();
    solved += oas.solve(qp, sol, legqp::WarmStart::kPrimalDual).ok();
    solved += oas.solve(qp2, sol, legqp::WarmStart::kPrimalDual).ok();
  }
  EXPECT_EQ(window.count(), 0u);
  EXPECT_EQ(solved, 15);
}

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
