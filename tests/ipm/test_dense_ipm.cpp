// DenseIpm: Maros-Meszaros files, the condensed MPC QP (heap path), agreement with RiccatiIpm on random OCP QPs
// written as dense QPs with equalities, bad data, allocation-free solves, warm start.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

#include "alloc_counter.hpp"
#include "io/dense_txt.hpp"
#include "legqp/solvers/dense/dense_ipm.hpp"
#include "legqp/solvers/ocp/riccati_ipm.hpp"
#include "random_dense_qp.hpp"
#include "random_ocp.hpp"
#include "test_paths.hpp"
#include "wrong_sizes.hpp"

namespace {

using legqp::DenseIpm;
using legqp::IpmMode;
using legqp::IpmSettings;
using legqp::Status;
using legqp::WarmStart;
using DynQp = legqp::io::DynamicDenseQp;
using DynSol = legqp::io::DynamicDenseSolution;

static_assert(legqp::QpSolver<DenseIpm<DynQp>>);
static_assert(legqp::solver_traits<DenseIpm>::accepts_dense && !legqp::solver_traits<DenseIpm>::accepts_ocp);

bool read(const std::string& rel, legqp::io::DenseFile& f) {
  std::string err;
  const bool ok = legqp::io::read_dense_file(legqp::test::shared_path(rel), f, err);
  EXPECT_TRUE(ok) << err;
  return ok;
}

legqp::SolveInfo solve_file(const legqp::io::DenseFile& f, IpmMode m, DynSol& sol) {
  DenseIpm<DynQp> solver(f.qp.nv(), f.qp.neq(), f.qp.nin(), IpmSettings::for_mode(m));
  sol = DynSol::for_problem(f.qp);
  return solver.solve(f.qp, sol);
}

// Every Maros file here is convex; the ones with a singular H (QAFIRO, DUAL4 ...) go through the
// regularised path. Balance and robust must reach the published optimum.
class MarosFile : public ::testing::TestWithParam<const char*> {};

TEST_P(MarosFile, ReachesPublishedObjective) {
  legqp::io::DenseFile f;
  ASSERT_TRUE(read(std::string("data/maros/") + GetParam() + ".txt", f));
  for (IpmMode m : {IpmMode::kBalance, IpmMode::kRobust}) {
    SCOPED_TRACE(std::string(legqp::to_string(m)));
    DynSol sol;
    const auto info = solve_file(f, m, sol);
    ASSERT_EQ(info.status, Status::kSolved) << legqp::to_string(info.status) << " after " << info.iterations;
    const double obj = legqp::objective(f.qp, sol.x) + f.constant;
    EXPECT_NEAR(obj, f.objective, 1e-6 * std::max(1.0, std::abs(f.objective)));
    EXPECT_LE(legqp::kkt_residual(f.qp, sol).max(), 1e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(Maros, MarosFile,
                         ::testing::Values("HS21", "HS35", "HS51", "HS118", "QAFIRO", "QPTEST", "DUAL4", "CVXQP2_S"));

TEST(DenseIpmMpc, CondensedN10MatchesHpipm) {
  legqp::io::DenseFile f;
  ASSERT_TRUE(read("data/dense/QUADMPC_N10.txt", f));
  for (IpmMode m : {IpmMode::kSpeedAbs, IpmMode::kSpeed, IpmMode::kBalance, IpmMode::kRobust}) {
    SCOPED_TRACE(std::string(legqp::to_string(m)));
    DynSol sol;
    const auto info = solve_file(f, m, sol);
    ASSERT_EQ(info.status, Status::kSolved);
    const double obj = legqp::objective(f.qp, sol.x) + f.constant;
    const double tol = m == IpmMode::kSpeedAbs ? 1e-4 : 1e-6;
    EXPECT_NEAR(obj, f.objective, tol * std::max(1.0, std::abs(f.objective)));
    if (m != IpmMode::kSpeedAbs) {
      EXPECT_LE(legqp::kkt_residual(f.qp, sol).max(), 1e-6);
    }
  }
}

// Random QPs with a known optimum (the construction and seeds the dual_active_set and prox_alm_online_active_set
// tests use): DenseIpm at tight tolerances within 5e-9 of it, so within 1e-8 of the four active-set / ALM solvers.
TEST(DenseIpmRandom, KnownOptimum) {
  std::mt19937 rng(legqp::test::kKnownOptimumSeed);
  IpmSettings s = IpmSettings::for_mode(IpmMode::kRobust);
  s.tol_stat = s.tol_eq = s.tol_ineq = s.tol_comp = 1e-10;
  for (const auto& sh : legqp::test::kKnownOptimumShapes) {
    DynQp qp(sh[0], sh[1], sh[2]);
    DynSol sol(sh[0], sh[1], sh[2]);
    DenseIpm<DynQp> ipm(sh[0], sh[1], sh[2], s);
    Eigen::VectorXd xstar;
    for (int t = 0; t < legqp::test::kKnownOptimumTrials; ++t) {
      SCOPED_TRACE(::testing::Message() << sh[0] << "x" << sh[1] << "x" << sh[2] << " trial " << t);
      legqp::test::random_qp_with_optimum(qp, xstar, rng);
      const auto info = ipm.solve(qp, sol);
      ASSERT_EQ(info.status, Status::kSolved) << legqp::to_string(info.status) << " it " << info.iterations;
      EXPECT_LE(legqp::test::optimum_error(sol.x, xstar), legqp::test::kKnownOptimumTol);
      EXPECT_LE(legqp::kkt_residual(qp, sol).max(), 1e-8);
    }
  }
}

// The constructed infeasible and unbounded problems every dense solver's tests share.
TEST(DenseIpmStatus, InfeasibleAndUnbounded) {
  for (IpmMode m : {IpmMode::kBalance, IpmMode::kRobust}) {
    SCOPED_TRACE(std::string(legqp::to_string(m)));
    auto status = [&](const DynQp& qp) {
      DenseIpm<DynQp> ipm(qp.nv(), qp.neq(), qp.nin(), IpmSettings::for_mode(m));
      DynSol sol(qp.nv(), qp.neq(), qp.nin());
      const auto info = ipm.solve(qp, sol);
      EXPECT_TRUE(sol.all_finite());
      return info.status;
    };
    EXPECT_EQ(status(legqp::test::infeasible_rows_qp()), Status::kPrimalInfeasible);
    // Contradictory (rank-deficient) equalities: a Farkas certificate in y, not a numerical failure.
    EXPECT_EQ(status(legqp::test::infeasible_equalities_qp()), Status::kPrimalInfeasible);
    // Unbounded along x2 + x3 with a singular Hessian: a recession direction of the iterate.
    EXPECT_EQ(status(legqp::test::unbounded_qp()), Status::kDualInfeasible);
  }
}

// ---- random OCP QPs as dense QPs (variables u_0, x_1, u_1, ..., x_N; dynamics as equalities) -------
using L = legqp::UniformOcpLayout<6, 0, 4, 3, 3, 2, 1>;
constexpr int kNu = 3, kNx = 4, kN = 6;
constexpr int kNv = L::num_variables, kNeq = L::num_dynamics, kNin = L::total_ng;
using FixedQp = legqp::DenseQp<kNv, kNeq, kNin>;
using FixedSol = legqp::DenseSolution<kNv, kNeq, kNin>;

int x_off(int k) { return kNu + (k - 1) * (kNu + kNx); }
int u_off(int k) { return k == 0 ? 0 : x_off(k) + kNx; }

void to_dense(const legqp::OcpQp<L>& ocp, FixedQp& qp) {
  qp.H.setZero();
  qp.g.setZero();
  qp.A.setZero();
  qp.b.setZero();
  qp.C.setZero();
  int row = 0;
  legqp::for_each_stage(
      [&](int k, const auto& st) {
        using St = std::remove_cv_t<std::remove_reference_t<decltype(st)>>;
        constexpr int nu = St::nu, nx = St::nx;
        if constexpr (nu > 0) {
          qp.H.template block<nu, nu>(u_off(k), u_off(k)) = st.R;
          qp.g.template segment<nu>(u_off(k)) = st.r;
          for (int i = 0; i < St::nbu; ++i) {
            qp.lb[u_off(k) + st.idxbu[i]] = st.lbu[i];
            qp.ub[u_off(k) + st.idxbu[i]] = st.ubu[i];
          }
        }
        if constexpr (nx > 0) {
          qp.H.template block<nx, nx>(x_off(k), x_off(k)) = st.Q;
          qp.g.template segment<nx>(x_off(k)) = st.q;
          for (int i = 0; i < St::nbx; ++i) {
            qp.lb[x_off(k) + st.idxbx[i]] = st.lbx[i];
            qp.ub[x_off(k) + st.idxbx[i]] = st.ubx[i];
          }
          if constexpr (nu > 0) {
            qp.H.template block<nu, nx>(u_off(k), x_off(k)) = st.S;
            qp.H.template block<nx, nu>(x_off(k), u_off(k)) = st.S.transpose();
          }
        }
        if constexpr (St::ng > 0) {
          for (int i = 0; i < St::ng; ++i, ++row) {
            if constexpr (nu > 0) qp.C.row(row).template segment<nu>(u_off(k)) = st.D.row(i);
            if constexpr (nx > 0) qp.C.row(row).template segment<nx>(x_off(k)) = st.C.row(i);
            qp.lg[row] = st.lg[i];
            qp.ug[row] = st.ug[i];
          }
        }
        if constexpr (St::nx_next > 0) {
          const int e = k * kNx;
          qp.A.template block<kNx, kNx>(e, x_off(k + 1)).setIdentity();
          if constexpr (nu > 0) qp.A.template block<kNx, nu>(e, u_off(k)) = -st.B;
          if constexpr (nx > 0) qp.A.template block<kNx, nx>(e, x_off(k)) = -st.A;
          qp.b.template segment<kNx>(e) = st.b;
        }
      },
      ocp.stages);
  (void)kN;
}

TEST(DenseIpmRandom, AgreesWithRiccatiIpm) {
  std::mt19937 rng(51u);
  for (int trial = 0; trial < 10; ++trial) {
    SCOPED_TRACE(trial);
    auto ocp = std::make_unique<legqp::OcpQp<L>>();
    legqp::test::random_ocp(*ocp, rng, legqp::test::RandomOcpOptions::interior_point(trial % 2 == 1));
    IpmSettings s = IpmSettings::for_mode(IpmMode::kBalance);
    legqp::RiccatiIpm<legqp::OcpQp<L>> ric(s);
    legqp::OcpSolution<L> osol;
    const auto ri = ric.solve(*ocp, osol);
    ASSERT_EQ(ri.status, Status::kSolved);
    auto qp = std::make_unique<FixedQp>();
    to_dense(*ocp, *qp);
    DenseIpm<FixedQp> dense(kNv, kNeq, kNin, s);
    FixedSol sol;
    const auto di = dense.solve(*qp, sol);
    ASSERT_EQ(di.status, Status::kSolved) << legqp::to_string(di.status) << " it " << di.iterations;
    EXPECT_NEAR(di.objective, ri.objective, 1e-7 * (1.0 + std::abs(ri.objective)));
    EXPECT_LE(legqp::kkt_residual(*qp, sol).max(), 1e-6);
    EXPECT_NEAR(sol.x[0], osol.stage<0>().u[0], 1e-5);
  }
}

TEST(DenseIpmBadInput, Statuses) {
  std::mt19937 rng(61u);
  auto ocp = std::make_unique<legqp::OcpQp<L>>();
  legqp::test::random_ocp(*ocp, rng, legqp::test::RandomOcpOptions::interior_point(false));
  auto base = std::make_unique<FixedQp>();
  to_dense(*ocp, *base);
  auto run = [&](const FixedQp& qp) {
    DenseIpm<FixedQp> solver(kNv, kNeq, kNin, IpmSettings::for_mode(IpmMode::kBalance));
    FixedSol sol;
    const auto info = solver.solve(qp, sol);
    EXPECT_TRUE(sol.all_finite());
    return info.status;
  };
  {
    auto qp = std::make_unique<FixedQp>(*base);
    qp->C(1, 2) = std::nan("");
    EXPECT_EQ(run(*qp), Status::kInvalidInput);
  }
  {
    auto qp = std::make_unique<FixedQp>(*base);
    qp->g[3] = legqp::kInf;
    EXPECT_EQ(run(*qp), Status::kInvalidInput);
  }
  {
    auto qp = std::make_unique<FixedQp>(*base);
    qp->lb[0] = qp->ub[0] + 1.0;
    EXPECT_EQ(run(*qp), Status::kInvalidInput);
  }
  {
    auto qp = std::make_unique<FixedQp>(*base);
    qp->H(5, 5) = -10.0;
    EXPECT_EQ(run(*qp), Status::kNotConvex);
  }
  {
    // A fixed variable outside a row that sees only it.
    auto qp = std::make_unique<FixedQp>(*base);
    qp->lb[1] = qp->ub[1] = 2.0;
    qp->C.row(0).setZero();
    qp->C(0, 1) = 1.0;
    qp->lg[0] = -legqp::kInf;
    qp->ug[0] = 1.0;
    EXPECT_EQ(run(*qp), Status::kPrimalInfeasible);
  }
  {
    // Contradictory equalities and bounds: never solved.
    auto qp = std::make_unique<FixedQp>(*base);
    qp->A.row(0).setZero();
    qp->A(0, 0) = 1.0;
    qp->b[0] = 10.0;
    qp->ub[0] = 1.0;
    const Status st = run(*qp);
    EXPECT_NE(st, Status::kSolved);
  }
}

TEST(DenseIpmAllocation, NoHeapFixedAndDynamic) {
  std::mt19937 rng(71u);
  auto ocp = std::make_unique<legqp::OcpQp<L>>();
  legqp::test::random_ocp(*ocp, rng, legqp::test::RandomOcpOptions::interior_point(true));
  auto qp = std::make_unique<FixedQp>();
  to_dense(*ocp, *qp);
  DenseIpm<FixedQp> fixed(kNv, kNeq, kNin, IpmSettings::for_mode(IpmMode::kBalance));
  FixedSol fsol;
  fixed.solve(*qp, fsol);
  legqp::io::DenseFile f;
  ASSERT_TRUE(read("data/dense/QUADMPC_N10.txt", f));
  DenseIpm<DynQp> dyn(f.qp.nv(), f.qp.neq(), f.qp.nin(), IpmSettings::for_mode(IpmMode::kSpeed));
  DynSol dsol = DynSol::for_problem(f.qp);
  dyn.solve(f.qp, dsol);
  {
    legqp::test::AllocationWindow window;
    for (int r = 0; r < 3; ++r) {
      fixed.solve(*qp, fsol);
      fixed.solve(*qp, fsol, WarmStart::kPrimalDual);
    }
    EXPECT_EQ(window.count(), 0u);
  }
  {
    legqp::test::AllocationWindow window;
    for (int r = 0; r < 2; ++r) {
      dyn.solve(f.qp, dsol);
      dyn.solve(f.qp, dsol, WarmStart::kPrimalDual);
    }
    EXPECT_EQ(window.count(), 0u);
  }
  // The equilibrated path (badly scaled data): the scaled copy and its point were sized in the constructor.
  const DynQp bad = legqp::test::badly_scaled_problems().front().qp;
  DenseIpm<DynQp> eq(bad.nv(), bad.neq(), bad.nin(), IpmSettings::for_mode(IpmMode::kBalance));
  DynSol esol(bad.nv(), bad.neq(), bad.nin());
  {
    legqp::test::AllocationWindow window;
    eq.solve(bad, esol);
    eq.solve(bad, esol, WarmStart::kPrimalDual);
    EXPECT_EQ(window.count(), 0u);
  }
}

TEST(DenseIpmWarmStart, PerturbedProblemNeedsFewerIterations) {
  std::mt19937 rng(81u);
  std::normal_distribution<double> noise(0.0, 1.0);
  int it_warm = 0, it_cold = 0;
  for (int trial = 0; trial < 5; ++trial) {
    auto ocp = std::make_unique<legqp::OcpQp<L>>();
    legqp::test::random_ocp(*ocp, rng, legqp::test::RandomOcpOptions::interior_point(false));
    auto qp = std::make_unique<FixedQp>();
    to_dense(*ocp, *qp);
    DenseIpm<FixedQp> solver(kNv, kNeq, kNin, IpmSettings::for_mode(IpmMode::kBalance));
    FixedSol warm, cold;
    ASSERT_EQ(solver.solve(*qp, warm).status, Status::kSolved);
    for (int i = 0; i < kNx; ++i) qp->b[i] += 0.01 * noise(rng);
    const auto iw = solver.solve(*qp, warm, WarmStart::kPrimalDual);
    const auto ic = solver.solve(*qp, cold);
    ASSERT_EQ(iw.status, Status::kSolved);
    ASSERT_EQ(ic.status, Status::kSolved);
    EXPECT_NEAR(iw.objective, ic.objective, 1e-6 * (1.0 + std::abs(ic.objective)));
    it_warm += iw.iterations;
    it_cold += ic.iterations;
  }
  EXPECT_LT(it_warm, it_cold);
}

}  // namespace

// A slowly changing sequence (the gradient drifts, the constraints stay, so every problem is feasible and strictly
// convex), each problem warm-started from the previous solution as a WBC loop does. A primal-dual warm start puts
// the slacks and multipliers of the active sides at the previous, nearly complementary values: the solver must push
// them off the boundary rather than fail on the first Newton step.
TEST(DenseIpmWarmStart, SlowlyChangingSequenceWithActiveBounds) {
  std::mt19937 rng(29u);
  std::normal_distribution<double> nd(0.0, 1.0);
  constexpr int nv = 30, neq = 18, nin = 28;
  int solved[3] = {0, 0, 0}, iters[3] = {0, 0, 0}, total = 0;
  for (int seq = 0; seq < 6; ++seq) {
    DynQp qp(nv, neq, nin);
    Eigen::VectorXd xstar(nv);
    legqp::test::random_qp_with_optimum(qp, xstar, rng);
    DenseIpm<DynQp> ipm(nv, neq, nin);  // default settings
    DynSol sols[3] = {DynSol(nv, neq, nin), DynSol(nv, neq, nin), DynSol(nv, neq, nin)};
    for (int k = 0; k < 20; ++k) {
      for (int i = 0; i < nv; ++i) qp.g[i] += 0.02 * nd(rng);
      const WarmStart modes[3] = {WarmStart::kNone, k > 0 ? WarmStart::kPrimal : WarmStart::kNone,
                                  k > 0 ? WarmStart::kPrimalDual : WarmStart::kNone};
      ++total;
      for (int j = 0; j < 3; ++j) {
        const auto info = ipm.solve(qp, sols[j], modes[j]);
        EXPECT_NE(info.status, Status::kNumericalFailure) << "sequence " << seq << " step " << k << " mode " << j;
        EXPECT_TRUE(sols[j].all_finite());
        if (info.status == Status::kSolved) {
          ++solved[j];
          EXPECT_LE(legqp::kkt_residual(qp, sols[j]).max(), 1e-5);
        }
        iters[j] += info.iterations;
      }
    }
  }
  for (int j = 0; j < 3; ++j) EXPECT_GE(solved[j], total * 9 / 10) << "mode " << j;
  EXPECT_LT(iters[2], iters[0]);
}

// A tolerance below what double precision allows on these problems: the solver stops with the best iterate it
// has and says the limit was hit, never kNumericalFailure, and that iterate is still accurate.
TEST(DenseIpmRandom, UnreachableToleranceIsNotANumericalFailure) {
  std::mt19937 rng(31u);
  constexpr int nv = 30, neq = 18, nin = 28;
  IpmSettings s = IpmSettings::for_mode(IpmMode::kSpeed);
  s.tol_stat = s.tol_eq = s.tol_ineq = s.tol_comp = 1e-11;
  DenseIpm<DynQp> ipm(nv, neq, nin, s);
  for (int t = 0; t < 10; ++t) {
    DynQp qp(nv, neq, nin);
    Eigen::VectorXd xstar(nv);
    legqp::test::random_qp_with_optimum(qp, xstar, rng);
    DynSol sol(nv, neq, nin);
    const auto info = ipm.solve(qp, sol);
    EXPECT_TRUE(info.status == Status::kSolved || info.status == Status::kMaxIterations)
        << legqp::to_string(info.status);
    ASSERT_TRUE(sol.all_finite());
    EXPECT_LE(legqp::kkt_residual(qp, sol).max(), 1e-6);
  }
}

// Ruiz equilibration (IpmSettings::scaling_rounds, on by default for badly scaled data): random problems with a
// known optimum, posed with column, row and cost factors between 1e-3 and 1e3. Every mode that has the iterations
// for it (balance, robust) solves each one to the contract in the caller's units, and the answer is the optimum;
// without the equilibration balance fails on some of them, which is why it is on.
TEST(DenseIpmScaling, BadlyScaledProblemsAreSolvedInTheirUnits) {
  constexpr int nv = legqp::test::kBadlyScaledNv, neq = legqp::test::kBadlyScaledNeq,
                nin = legqp::test::kBadlyScaledNin;
  int unscaled_failures = 0, t = 0;
  for (const auto& [qp, xstar] : legqp::test::badly_scaled_problems()) {
    SCOPED_TRACE(::testing::Message() << "trial " << t++);
    for (IpmMode m : {IpmMode::kBalance, IpmMode::kRobust}) {
      DenseIpm<DynQp> ipm(nv, neq, nin, IpmSettings::for_mode(m));
      DynSol sol(nv, neq, nin);
      const auto info = ipm.solve(qp, sol);
      ASSERT_EQ(info.status, Status::kSolved) << legqp::to_string(m) << " it " << info.iterations;
      EXPECT_LE(legqp::kkt_residual(qp, sol).max(), 1e-6);
      EXPECT_EQ(info.res_stat, legqp::kkt_residual(qp, sol).stat);  // reported unscaled
      EXPECT_LE(legqp::test::optimum_error(sol.x, xstar), 1e-5) << legqp::to_string(m);
      // A primal-dual warm start from that solution on a perturbed gradient goes through the scaled space too.
      DynQp moved = qp;
      moved.g *= 1.01;
      const auto warm = ipm.solve(moved, sol, WarmStart::kPrimalDual);
      EXPECT_EQ(warm.status, Status::kSolved) << legqp::to_string(m);
      EXPECT_LE(legqp::kkt_residual(moved, sol).max(), 1e-6);
    }
    IpmSettings off = IpmSettings::for_mode(IpmMode::kBalance);
    off.scaling_rounds = 0;
    DenseIpm<DynQp> plain(nv, neq, nin, off);
    DynSol sol(nv, neq, nin);
    unscaled_failures += plain.solve(qp, sol).status != Status::kSolved;
  }
  EXPECT_GT(unscaled_failures, 0);
}

// Well-scaled data (the condensed MPC, column norms within a factor 18) are solved as given: the result equals
// the unscaled solve's bit for bit, so the equilibration costs those problems one pass over the data.
TEST(DenseIpmScaling, WellScaledDataAreLeftAlone) {
  legqp::io::DenseFile f;
  ASSERT_TRUE(read("data/dense/QUADMPC_N10.txt", f));
  DynSol a = DynSol::for_problem(f.qp), b = DynSol::for_problem(f.qp);
  IpmSettings off = IpmSettings::for_mode(IpmMode::kSpeed);
  off.scaling_rounds = 0;
  DenseIpm<DynQp> scaled(f.qp.nv(), f.qp.neq(), f.qp.nin()), plain(f.qp.nv(), f.qp.neq(), f.qp.nin(), off);
  ASSERT_EQ(scaled.solve(f.qp, a).status, Status::kSolved);
  ASSERT_EQ(plain.solve(f.qp, b).status, Status::kSolved);
  EXPECT_EQ((a.x - b.x).cwiseAbs().maxCoeff(), 0.0);
  // Forced on (no spread threshold), the same problem is solved to the same optimum.
  IpmSettings always = IpmSettings::for_mode(IpmMode::kSpeed);
  always.scaling_spread = 0.0;
  DenseIpm<DynQp> forced(f.qp.nv(), f.qp.neq(), f.qp.nin(), always);
  ASSERT_EQ(forced.solve(f.qp, b).status, Status::kSolved);
  EXPECT_LE((a.x - b.x).cwiseAbs().maxCoeff(), 1e-6);
}

// DenseEquilibration itself: Ruiz brings every column and row norm of the KKT matrix near one, the two solution
// maps are inverse, and the KKT residuals of the original problem at a mapped point are the scaled problem's
// residuals through the diagonal factors (within rounding).
TEST(DenseEquilibration, NormsMapsAndResiduals) {
  std::mt19937 rng(5u);
  constexpr int nv = 12, neq = 2, nin = 15;
  DynQp qp(nv, neq, nin);
  Eigen::VectorXd xstar;
  legqp::test::random_qp_with_optimum(qp, xstar, rng);
  legqp::test::badly_scale(qp, xstar, rng, 3.0);
  legqp::DenseEquilibration<legqp::Dynamic, legqp::Dynamic, legqp::Dynamic> eq(nv, neq, nin);
  EXPECT_GT(eq.spread(qp), 1e3);
  ASSERT_TRUE(eq.compute(qp, 25));
  const DynQp& s = eq.scaled();
  EXPECT_LT(eq.spread(s), 1.5);
  for (int j = 0; j < nv; ++j) {
    const double cn = std::max({s.H.col(j).cwiseAbs().maxCoeff(), s.A.col(j).cwiseAbs().maxCoeff(),
                                s.C.col(j).cwiseAbs().maxCoeff()});
    EXPECT_NEAR(cn, 1.0, 0.3) << "column " << j;
  }
  DynSol p(nv, neq, nin), back(nv, neq, nin), orig(nv, neq, nin);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (auto* v : {&p.x, &p.y, &p.lam_lg, &p.lam_ug, &p.lam_lb, &p.lam_ub})
    for (Eigen::Index i = 0; i < v->size(); ++i) (*v)[i] = std::abs(nd(rng));
  eq.to_original(p, orig);
  eq.to_scaled(orig, back);
  EXPECT_LE((back.x - p.x).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE((back.lam_lb - p.lam_lb).cwiseAbs().maxCoeff(), 1e-9 * p.lam_lb.cwiseAbs().maxCoeff());
  // Stationarity: grad(orig) = D^{-1} grad(scaled) / c, row by row.
  const Eigen::VectorXd gs = s.H * p.x + s.g + s.A.transpose() * p.y + s.C.transpose() * (p.lam_ug - p.lam_lg) +
                             (p.lam_ub - p.lam_lb);
  const Eigen::VectorXd go = qp.H * orig.x + qp.g + qp.A.transpose() * orig.y +
                             qp.C.transpose() * (orig.lam_ug - orig.lam_lg) + (orig.lam_ub - orig.lam_lb);
  for (int j = 0; j < nv; ++j)
    EXPECT_NEAR(go[j], gs[j] / (eq.c() * eq.d()[j]), 1e-9 * (1.0 + std::abs(go[j])));
  // Equality rows: A x - b = E_A^{-1} (A~ x~ - b~).
  const Eigen::VectorXd es = s.A * p.x - s.b, eo = qp.A * orig.x - qp.b;
  for (int r = 0; r < neq; ++r) EXPECT_NEAR(eo[r], es[r] / eq.ea()[r], 1e-9 * (1.0 + std::abs(eo[r])));
}

// Caller mistakes (tests/support/wrong_sizes.hpp).
TEST(DenseIpmBadInput, WrongSizesAreInvalidInput) { legqp::test::expect_wrong_sizes_refused<DenseIpm<DynQp>>(); }
