// ProxAlm and OnlineActiveSet on runtime-sized problems (one instantiation per solver): the shared reference files,
// statuses on infeasible / unbounded / bad data, random QPs with a known optimum, degenerate problems, warm and hot
// starts, allocation-free solves. The fixed-size path is in test_prox_alm_online_active_set_fixed.cpp, timing in
// timing_prox_alm_online_active_set.cpp.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <random>

#include "alloc_counter.hpp"
#include "legqp/solvers/dense/online_active_set.hpp"
#include "legqp/solvers/dense/prox_alm.hpp"
#include "random_dense_qp.hpp"
#include "support.hpp"
#include "wrong_sizes.hpp"

namespace {
using legqp::kInf;
using legqp::Status;
using Dyn = legqp::test::DynQp;
using DynSol = legqp::test::DynSol;
using Alm = legqp::ProxAlm<Dyn>;
using Oas = legqp::OnlineActiveSet<Dyn>;
using OasSettings = legqp::OnlineActiveSetSettings;

static_assert(legqp::QpSolver<Alm>);
static_assert(legqp::QpSolver<Oas>);
static_assert(legqp::solver_traits<legqp::ProxAlm>::accepts_dense);
static_assert(legqp::solver_traits<legqp::OnlineActiveSet>::accepts_dense);

// Solves a reference file with a fresh solver: published objective and the shared KKT residual.
template <class Solver, class Settings>
void solve_file(const std::string& rel, const Settings& s) {
  auto f = legqp::test::load_dense(rel);
  const auto& qp = f.qp;
  Solver solver(qp.nv(), qp.neq(), qp.nin(), s);
  DynSol sol(qp.nv(), qp.neq(), qp.nin());
  const auto info = solver.solve(qp, sol);
  ASSERT_EQ(info.status, Status::kSolved) << rel << " " << to_string(info.status) << " it " << info.iterations;
  EXPECT_LE(legqp::test::objective_error(f, sol), 1e-6) << rel;
  EXPECT_LE(legqp::kkt_residual(qp, sol).max(), 1e-6) << rel;
}

OasSettings regularised_default() {
  auto s = OasSettings::defaults();
  s.enable_regularisation = true;
  s.num_regularisation_steps = 1;
  return s;
}
}  // namespace

// ---- reference files ------------------------------------------------------------------------------------------

TEST(ProxAlm, MarosMeszaros) {
  for (const auto& name : legqp::test::maros_files()) {
    SCOPED_TRACE(name);
    solve_file<Alm>("data/maros/" + name + ".txt", legqp::test::tight_alm(1e-9));
  }
}

TEST(ProxAlm, QuadMpcN10) { solve_file<Alm>("data/dense/QUADMPC_N10.txt", legqp::test::tight_alm(1e-9)); }

// "Solved" means solved (legqp, not ProxQP): at the defaults (eps_abs 1e-5, eps_rel 0) the stopping test holds
// complementarity as well as the primal and dual residuals, so a `solved` point has every KKT norm of the original
// problem within eps_abs, on the shared files and on random degenerate QPs. Without the complementarity test the
// method stops with multipliers on inactive rows.
TEST(ProxAlmContract, SolvedAtTheDefaultsMeansEveryKktNormWithinEpsAbs) {
  std::vector<std::string> files;
  for (const auto& name : legqp::test::maros_files()) files.push_back("data/maros/" + name + ".txt");
  files.push_back("data/dense/QUADMPC_N10.txt");
  files.push_back("data/dense/QUADMPC_N20.txt");
  const legqp::ProxAlmSettings defaults{};
  int solved = 0;
  for (const auto& rel : files) {
    SCOPED_TRACE(rel);
    auto f = legqp::test::load_dense(rel);
    Alm alm(f.qp.nv(), f.qp.neq(), f.qp.nin(), defaults);
    DynSol sol(f.qp.nv(), f.qp.neq(), f.qp.nin());
    const auto info = alm.solve(f.qp, sol);
    if (info.status != Status::kSolved) continue;
    ++solved;
    const auto kkt = legqp::kkt_residual(f.qp, sol);
    EXPECT_LE(kkt.max(), defaults.eps_abs) << "stat " << kkt.stat << " eq " << kkt.eq << " ineq " << kkt.ineq
                                           << " comp " << kkt.comp;
  }
  EXPECT_GE(solved, static_cast<int>(files.size()) - 1);
  std::mt19937 rng(33);
  for (int t = 0; t < 60; ++t) {
    SCOPED_TRACE(t);
    const int n = 2 + static_cast<int>(rng() % 14), neq = static_cast<int>(rng() % (n / 2 + 1)),
              nin = static_cast<int>(rng() % (2 * n));
    Dyn qp(n, neq, nin);
    legqp::test::random_degenerate_qp(qp, rng, t);
    DynSol sol(n, neq, nin);
    Alm alm(n, neq, nin, defaults);
    if (alm.solve(qp, sol).status == Status::kSolved) EXPECT_LE(legqp::kkt_residual(qp, sol).max(), defaults.eps_abs);
  }
}

// The failure the complementarity test and the contract remove, on a shared file: with both off (ProxQP's own
// test alone), HS35 stops at a point whose complementarity residual is far above eps_abs; with the contract on
// (kkt_tol 1e-6, the default) and the complementarity test still off, the outer loop goes on to a KKT point.
TEST(ProxAlmContract, WithoutTheComplementarityTestHs35StopsEarly) {
  auto f = legqp::test::load_dense("data/maros/HS35.txt");
  legqp::ProxAlmSettings s;
  s.check_complementarity = false;
  s.kkt_tol = 1e3;
  Alm alm(f.qp.nv(), f.qp.neq(), f.qp.nin(), s);
  DynSol sol(f.qp.nv(), f.qp.neq(), f.qp.nin());
  ASSERT_EQ(alm.solve(f.qp, sol).status, Status::kSolved);
  EXPECT_GT(legqp::kkt_residual(f.qp, sol).comp, 10 * s.eps_abs);

  s.kkt_tol = legqp::ProxAlmSettings{}.kkt_tol;
  Alm contract(f.qp.nv(), f.qp.neq(), f.qp.nin(), s);
  const legqp::SolveInfo info = contract.solve(f.qp, sol);
  ASSERT_EQ(info.status, Status::kSolved);
  EXPECT_LE(legqp::kkt_residual(f.qp, sol).max(), s.kkt_tol);
  EXPECT_EQ(info.res_comp, legqp::kkt_residual(f.qp, sol).comp);  // res_* are the contract's residuals
}
TEST(OnlineActiveSet, MarosMeszarosDefaultWithRegularisation) {
  for (const auto& name : legqp::test::maros_files()) {
    SCOPED_TRACE(name);
    solve_file<Oas>("data/maros/" + name + ".txt", regularised_default());
  }
}

TEST(OnlineActiveSet, MarosMeszarosMpcPreset) {
  for (const auto& name : legqp::test::maros_files()) {
    SCOPED_TRACE(name);
    solve_file<Oas>("data/maros/" + name + ".txt", OasSettings::mpc());
  }
}

// legqp's defaults regularise a singular H: every shared file (all convex) is solved.
TEST(OnlineActiveSet, MarosMeszarosLegqpDefaultsSolveEveryConvexFile) {
  for (const auto& name : legqp::test::maros_files()) {
    SCOPED_TRACE(name);
    solve_file<Oas>("data/maros/" + name + ".txt", OasSettings::defaults());
  }
}

// qpOASES's default set does not regularise: a file is solved, or ends kNotConvex when its H is singular.
TEST(OnlineActiveSet, MarosMeszarosQpoasesDefaultSolvesOrSaysNotConvex) {
  for (const auto& name : legqp::test::maros_files()) {
    SCOPED_TRACE(name);
    auto f = legqp::test::load_dense("data/maros/" + name + ".txt");
    const auto& qp = f.qp;
    Oas solver(qp.nv(), qp.neq(), qp.nin(), OasSettings::qpoases_defaults());
    DynSol sol(qp.nv(), qp.neq(), qp.nin());
    const auto info = solver.solve(qp, sol);
    if (info.status == Status::kSolved) {
      EXPECT_LE(legqp::test::objective_error(f, sol), 1e-6);
      EXPECT_LE(legqp::kkt_residual(qp, sol).max(), 1e-6);
    } else {
      EXPECT_EQ(info.status, Status::kNotConvex);
      const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(qp.H).eigenvalues();
      EXPECT_LE(ev.minCoeff(), 1e-12 * std::max(1.0, ev.maxCoeff()));
    }
  }
}

TEST(OnlineActiveSet, QuadMpcN10) {
  solve_file<Oas>("data/dense/QUADMPC_N10.txt", OasSettings::defaults());
  solve_file<Oas>("data/dense/QUADMPC_N10.txt", OasSettings::mpc());
}
// ---- statuses -------------------------------------------------------------------------------------------------

TEST(ProxAlmStatus, PrimalInfeasible) {
  auto qp = legqp::test::infeasible_rows_qp();
  legqp::ProxAlm<Dyn> alm(2, 0, 1);
  DynSol sol(2, 0, 1);
  EXPECT_EQ(alm.solve(qp, sol).status, Status::kPrimalInfeasible);
  auto qe = legqp::test::infeasible_equalities_qp();
  legqp::ProxAlm<Dyn> alm2(3, 2, 0);
  DynSol sol2(3, 2, 0);
  EXPECT_EQ(alm2.solve(qe, sol2).status, Status::kPrimalInfeasible);
}

TEST(ProxAlmStatus, DualInfeasible) {
  auto qp = legqp::test::unbounded_qp();
  legqp::ProxAlm<Dyn> alm(3, 0, 1);
  DynSol sol(3, 0, 1);
  EXPECT_EQ(alm.solve(qp, sol).status, Status::kDualInfeasible);
}

TEST(OnlineActiveSetStatus, PrimalInfeasible) {
  for (const auto& s : {OasSettings::defaults(), OasSettings::mpc()}) {
    auto qp = legqp::test::infeasible_rows_qp();
    legqp::OnlineActiveSet<Dyn> oas(2, 0, 1, s);
    DynSol sol(2, 0, 1);
    EXPECT_EQ(oas.solve(qp, sol).status, Status::kPrimalInfeasible);
    auto qe = legqp::test::infeasible_equalities_qp();
    legqp::OnlineActiveSet<Dyn> oas2(3, 2, 0, s);
    DynSol sol2(3, 2, 0);
    EXPECT_EQ(oas2.solve(qe, sol2).status, Status::kPrimalInfeasible);
  }
}

TEST(OnlineActiveSetStatus, UnboundedIsDualInfeasibleWithRegularisationNotConvexWithout) {
  auto qp = legqp::test::unbounded_qp();
  DynSol sol(3, 0, 1);
  legqp::OnlineActiveSet<Dyn> mpc(3, 0, 1, OasSettings::mpc());
  EXPECT_EQ(mpc.solve(qp, sol).status, Status::kDualInfeasible);
  legqp::OnlineActiveSet<Dyn> ours(3, 0, 1, OasSettings::defaults());
  EXPECT_EQ(ours.solve(qp, sol).status, Status::kDualInfeasible);
  legqp::OnlineActiveSet<Dyn> plain(3, 0, 1, OasSettings::qpoases_defaults());
  EXPECT_EQ(plain.solve(qp, sol).status, Status::kNotConvex);
}

TEST(AlmOasStatus, InvalidInputAndLimits) {
  using Qp = Dyn;
  std::mt19937 rng(7);
  Qp qp(4, 1, 2);
  legqp::test::random_qp(qp, rng);
  DynSol sol(4, 1, 2);
  legqp::ProxAlm<Qp> alm(4, 1, 2);
  legqp::OnlineActiveSet<Qp> oas(4, 1, 2);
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
  // Regularisation (the defaults above, the MPC preset) is for zero curvature; negative curvature stays kNotConvex.
  legqp::OnlineActiveSet<Qp> oas_mpc(4, 1, 2, OasSettings::mpc());
  EXPECT_EQ(oas_mpc.solve(nc, sol).status, Status::kNotConvex);
  legqp::OnlineActiveSet<Qp> oas_q(4, 1, 2, OasSettings::qpoases_defaults());
  EXPECT_EQ(oas_q.solve(nc, sol).status, Status::kNotConvex);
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

// ---- random problems ------------------------------------------------------------------------------------------

// Both solvers (OnlineActiveSet in both presets) within 5e-9 of the constructed optimum, so within 1e-8 of each
// other and of the other dense solvers, which their folders check on the same construction and seeds.
TEST(AlmOasAgreement, KnownOptimum) {
  std::mt19937 rng(legqp::test::kKnownOptimumSeed);
  for (const auto& sh : legqp::test::kKnownOptimumShapes) {
    const int n = sh[0], neq = sh[1], nin = sh[2];
    Dyn qp(n, neq, nin);
    DynSol a(n, neq, nin), b(n, neq, nin), c(n, neq, nin);
    Alm alm(n, neq, nin, legqp::test::tight_alm(1e-10));
    Oas oas(n, neq, nin), oas_mpc(n, neq, nin, OasSettings::mpc());
    Eigen::VectorXd xstar;
    for (int t = 0; t < legqp::test::kKnownOptimumTrials; ++t) {
      SCOPED_TRACE(::testing::Message() << n << "x" << neq << "x" << nin << " trial " << t);
      legqp::test::random_qp_with_optimum(qp, xstar, rng);
      ASSERT_EQ(alm.solve(qp, a).status, Status::kSolved);
      ASSERT_EQ(oas.solve(qp, b).status, Status::kSolved);
      ASSERT_EQ(oas_mpc.solve(qp, c).status, Status::kSolved);
      EXPECT_LE(legqp::test::optimum_error(a.x, xstar), legqp::test::kKnownOptimumTol);
      EXPECT_LE(legqp::test::optimum_error(b.x, xstar), legqp::test::kKnownOptimumTol);
      EXPECT_LE(legqp::test::optimum_error(c.x, xstar), legqp::test::kKnownOptimumTol);
      EXPECT_LE(legqp::kkt_residual(qp, a).max(), 1e-8);
      EXPECT_LE(legqp::kkt_residual(qp, b).max(), 1e-8);
    }
  }
}

// Feasible-point random QPs (optimum not known, some fixed variables and equal-sided rows): the two agree.
TEST(AlmOasAgreement, RandomFeasiblePoint) {
  std::mt19937 rng(12u);
  const int n = 40, neq = 10, nin = 30;
  Dyn qp(n, neq, nin);
  DynSol a(n, neq, nin), b(n, neq, nin);
  Alm alm(n, neq, nin, legqp::test::tight_alm(1e-10));
  Oas oas(n, neq, nin);
  for (int t = 0; t < 10; ++t) {
    SCOPED_TRACE(t);
    legqp::test::random_qp(qp, rng, t % 2 == 1);
    ASSERT_EQ(alm.solve(qp, a).status, Status::kSolved);
    ASSERT_EQ(oas.solve(qp, b).status, Status::kSolved);
    EXPECT_LE((a.x - b.x).lpNorm<Eigen::Infinity>(), 1e-8 * std::max(1.0, b.x.lpNorm<Eigen::Infinity>()));
    EXPECT_LE(legqp::kkt_residual(qp, a).max(), 1e-8);
    EXPECT_LE(legqp::kkt_residual(qp, b).max(), 1e-8);
  }
}

// Degenerate problems (tight, repeated and equal-sided rows, fixed variables, dependent equalities, semidefinite H):
// both presets of OnlineActiveSet (the default one regularised) agree with ProxAlm in objective and KKT residual.
TEST(AlmOasAgreement, RandomDegenerate) {
  std::mt19937 rng(21);
  for (int t = 0; t < 60; ++t) {
    SCOPED_TRACE(t);
    const int n = 2 + static_cast<int>(rng() % 14), neq = static_cast<int>(rng() % (n / 2 + 1)),
              nin = static_cast<int>(rng() % (2 * n));
    Dyn qp(n, neq, nin);
    legqp::test::random_degenerate_qp(qp, rng, t);
    DynSol a(n, neq, nin), b(n, neq, nin);
    Alm alm(n, neq, nin, legqp::test::tight_alm(1e-10));
    ASSERT_EQ(alm.solve(qp, a).status, Status::kSolved);
    const double fa = legqp::objective(qp, a.x);
    for (const auto& s : {regularised_default(), OasSettings::mpc()}) {
      Oas oas(n, neq, nin, s);
      ASSERT_EQ(oas.solve(qp, b).status, Status::kSolved);
      EXPECT_LE(legqp::kkt_residual(qp, b).max(), 1e-6);
      EXPECT_LE(std::abs(legqp::objective(qp, b.x) - fa), 1e-6 * std::max(1.0, std::abs(fa)));
    }
  }
}

// ---- warm and hot starts --------------------------------------------------------------------------------------

namespace {
// A slowly changing sequence: the gradient and the bounds drift a little at each step.
void drift(Dyn& qp, std::mt19937& rng, double size) {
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
  const int n = 20, neq = 4, nin = 15;
  std::mt19937 rng(3);
  Dyn qp(n, neq, nin);
  legqp::test::random_qp(qp, rng);
  DynSol cold_sol(n, neq, nin), warm_sol(n, neq, nin);
  // Tight tolerances, so that the two answers can be compared at 1e-6 (at ProxQP's eps_abs 1e-5 they differ by that
  // much over a condition number of H).
  const auto set = legqp::test::tight_alm(1e-9);
  Alm cold(n, neq, nin, set), warm(n, neq, nin, set);
  ASSERT_EQ(warm.solve(qp, warm_sol).status, Status::kSolved);
  int it_cold = 0, it_warm = 0;
  for (int t = 0; t < 20; ++t) {
    drift(qp, rng, 0.01);
    ASSERT_EQ(cold.solve(qp, cold_sol).status, Status::kSolved);
    it_cold += cold.inner_iterations();
    ASSERT_EQ(warm.solve(qp, warm_sol, legqp::WarmStart::kPrimalDual).status, Status::kSolved);
    it_warm += warm.inner_iterations();
    EXPECT_LE((cold_sol.x - warm_sol.x).lpNorm<Eigen::Infinity>(), 1e-6);
    EXPECT_LE(legqp::kkt_residual(qp, warm_sol).max(), 1e-8);
  }
  std::printf("ProxAlm inner iterations over the sequence: cold %d, warm %d\n", it_cold, it_warm);
  EXPECT_LT(it_warm, it_cold);
}

TEST(OnlineActiveSetHotStart, FewerWorkingSetChangesOnSlowlyChangingSequence) {
  const int n = 20, neq = 4, nin = 15;
  std::mt19937 rng(4);
  Dyn qp(n, neq, nin);
  legqp::test::random_qp(qp, rng);
  DynSol cold_sol(n, neq, nin), hot_sol(n, neq, nin);
  Oas cold(n, neq, nin), hot(n, neq, nin);
  ASSERT_EQ(hot.solve(qp, hot_sol).status, Status::kSolved);
  int it_cold = 0, it_hot = 0;
  for (int t = 0; t < 20; ++t) {
    drift(qp, rng, 0.01);
    const auto ic = cold.solve(qp, cold_sol);
    ASSERT_EQ(ic.status, Status::kSolved);
    const auto info = hot.solve(qp, hot_sol, legqp::WarmStart::kPrimalDual);
    ASSERT_EQ(info.status, Status::kSolved);
    it_cold += ic.iterations;
    it_hot += info.iterations;
    EXPECT_LE((cold_sol.x - hot_sol.x).lpNorm<Eigen::Infinity>(), 1e-8);
    EXPECT_LE(legqp::kkt_residual(qp, hot_sol).max(), 1e-8);
  }
  std::printf("OnlineActiveSet iterations over the sequence: cold %d, hot %d\n", it_cold, it_hot);
  EXPECT_LT(it_hot, it_cold);
  EXPECT_TRUE(hot.has_hot_start());
}

TEST(OnlineActiveSetHotStart, ChangedMatricesReuseTheWorkingSet) {
  const int n = 10, neq = 2, nin = 6;
  std::mt19937 rng(5);
  Dyn qp(n, neq, nin);
  legqp::test::random_qp(qp, rng);
  DynSol sol(n, neq, nin), ref(n, neq, nin);
  Oas hot(n, neq, nin), cold(n, neq, nin);
  ASSERT_EQ(hot.solve(qp, sol).status, Status::kSolved);
  for (int t = 0; t < 5; ++t) {
    qp.H.diagonal().array() += 0.01;
    qp.C(0, 0) += 0.01;
    ASSERT_EQ(hot.solve(qp, sol, legqp::WarmStart::kPrimalDual).status, Status::kSolved);
    ASSERT_EQ(cold.solve(qp, ref).status, Status::kSolved);
    EXPECT_LE((sol.x - ref.x).lpNorm<Eigen::Infinity>(), 1e-8);
  }
}

// ---- allocations ----------------------------------------------------------------------------------------------

TEST(AlmOasAllocations, DynamicSizeSolvesDoNotAllocate) {
  auto f = legqp::test::load_dense("data/dense/QUADMPC_N10.txt");
  auto& qp = f.qp;
  const int n = qp.nv(), neq = qp.neq(), nin = qp.nin();
  DynSol sol(n, neq, nin);
  Alm alm(n, neq, nin);
  Oas oas(n, neq, nin, OasSettings::mpc());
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

// Ruiz equilibration (ProxAlmSettings::scaling_rounds, for badly scaled data): random problems with a known optimum
// posed with column, row and cost factors between 1e-3 and 1e3. At the defaults every one is solved to the
// contract in the caller's units at the optimum; unscaled, ProxAlm fails the contract or its iteration limit on
// some of them (it took 36 to 10000 outer iterations where the scaled solve takes 8 to 57). No allocation on this
// path either.
TEST(ProxAlmScaling, BadlyScaledProblemsAreSolvedInTheirUnits) {
  constexpr int nv = legqp::test::kBadlyScaledNv, neq = legqp::test::kBadlyScaledNeq,
                nin = legqp::test::kBadlyScaledNin;
  int unscaled_failures = 0, t = 0;
  Alm alm(nv, neq, nin);
  legqp::ProxAlmSettings off;
  off.scaling_rounds = 0;
  Alm plain(nv, neq, nin, off);
  for (const auto& [qp, xstar] : legqp::test::badly_scaled_problems()) {
    SCOPED_TRACE(::testing::Message() << "trial " << t++);
    DynSol sol(nv, neq, nin);
    legqp::SolveInfo info;
    {
      legqp::test::AllocationWindow window;
      info = alm.solve(qp, sol);
      EXPECT_EQ(window.count(), 0u);
    }
    ASSERT_EQ(info.status, Status::kSolved) << legqp::to_string(info.status) << " it " << info.iterations;
    EXPECT_LE(legqp::kkt_residual(qp, sol).max(), 1e-6);
    EXPECT_LE(legqp::test::optimum_error(sol.x, xstar), 1e-5);
    const auto warm = alm.solve(qp, sol, legqp::WarmStart::kPrimalDual);
    EXPECT_EQ(warm.status, Status::kSolved);
    EXPECT_LE(warm.iterations, info.iterations);
    unscaled_failures += plain.solve(qp, sol).status != Status::kSolved;
  }
  EXPECT_GT(unscaled_failures, 0);
}

// Caller mistakes (tests/support/wrong_sizes.hpp).
TEST(AlmOasBadInput, WrongSizesAreInvalidInput) {
  legqp::test::expect_wrong_sizes_refused<Alm>();
  legqp::test::expect_wrong_sizes_refused<Oas>();
}
