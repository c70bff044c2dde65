// DualActiveSet and GoldfarbIdnani on runtime-sized problems (one instantiation per solver): the shared reference
// files, random QPs with a known optimum, hot/warm starts, statuses, limits and allocation-free solves.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "alloc_counter.hpp"
#include "io/dense_txt.hpp"
#include "legqp/solvers/dense/dual_active_set.hpp"
#include "legqp/solvers/dense/goldfarb_idnani.hpp"
#include "random_dense_qp.hpp"
#include "test_paths.hpp"
#include "wrong_sizes.hpp"

namespace {

using legqp::Status;
using legqp::test::DynQp;
using legqp::test::DynSol;
using Das = legqp::DualActiveSet<DynQp>;
using Gi = legqp::GoldfarbIdnani<DynQp>;

static_assert(legqp::QpSolver<Das>);
static_assert(legqp::QpSolver<Gi>);
static_assert(legqp::solver_traits<legqp::DualActiveSet>::accepts_dense);
static_assert(!legqp::solver_traits<legqp::DualActiveSet>::accepts_ocp);
static_assert(legqp::solver_traits<legqp::GoldfarbIdnani>::accepts_dense);

legqp::io::DenseFile read(const std::string& rel) {
  legqp::io::DenseFile f;
  std::string err;
  EXPECT_TRUE(legqp::io::read_dense_file(legqp::test::shared_path(rel), f, err)) << err;
  return f;
}

template <class Sol>
void expect_kkt(const DynQp& qp, const Sol& sol, double tol) {
  const auto r = legqp::kkt_residual(qp, sol);
  EXPECT_LE(r.max(), tol) << "stat " << r.stat << " eq " << r.eq << " ineq " << r.ineq << " comp " << r.comp;
}

// ---- reference files ------------------------------------------------------------------------------------------

// Solves the file with a fresh solver, checks the published objective and the shared KKT residual.
template <class Solver>
void expect_reference(const std::string& rel, const typename Solver::Settings& set = {}) {
  const auto f = read(rel);
  Solver solver(f.qp.nv(), f.qp.neq(), f.qp.nin(), set);
  auto sol = DynSol::for_problem(f.qp);
  const auto info = solver.solve(f.qp, sol);
  ASSERT_EQ(info.status, Status::kSolved) << rel << " " << legqp::to_string(info.status);
  const double fobj = legqp::objective(f.qp, sol.x) + f.constant;
  EXPECT_LE(std::abs(fobj - f.objective), 1e-6 * std::max(1.0, std::abs(f.objective))) << rel << " f=" << fobj;
  expect_kkt(f.qp, sol, 1e-6);
  std::printf("%s iters %d\n", rel.c_str(), info.iterations);
}

const char* const kMaros[] = {"CVXQP2_S", "DUAL4", "HS118", "HS21", "HS35", "HS51", "QAFIRO", "QPTEST"};
// The files whose H is singular (rank(P) < n in their headers).
const char* const kSingular[] = {"CVXQP2_S", "HS51", "QAFIRO"};

bool is_singular(const std::string& name) {
  for (const char* s : kSingular)
    if (name == s) return true;
  return false;
}

TEST(DasGiFiles, DualActiveSetMaros) {
  for (const char* name : kMaros) expect_reference<Das>(std::string("data/maros/") + name + ".txt");
}

TEST(DasGiFiles, DualActiveSetQuadMpc) {
  expect_reference<Das>("data/dense/QUADMPC_N10.txt");
  expect_reference<Das>("data/dense/QUADMPC_N20.txt");
}

TEST(DasGiFiles, GoldfarbIdnaniMarosPositiveDefinite) {
  for (const char* name : kMaros)
    if (!is_singular(name)) expect_reference<Gi>(std::string("data/maros/") + name + ".txt");
}

// A singular H is solved at the defaults (the automatic proximal term), and is eiquadprog's kNotConvex with it off.
TEST(DasGiFiles, GoldfarbIdnaniSingularHessianSolvedByDefault) {
  for (const char* name : kSingular) expect_reference<Gi>(std::string("data/maros/") + name + ".txt");
  legqp::GoldfarbIdnaniSettings off;
  off.auto_regularization = 0.0;
  for (const char* name : kSingular) {
    const auto f = read(std::string("data/maros/") + name + ".txt");
    Gi gi(f.qp.nv(), f.qp.neq(), f.qp.nin(), off);
    auto sol = DynSol::for_problem(f.qp);
    EXPECT_EQ(gi.solve(f.qp, sol).status, Status::kNotConvex) << name;
  }
}

TEST(DasGiFiles, GoldfarbIdnaniMarosWithRegularization) {
  legqp::GoldfarbIdnaniSettings set;
  set.regularization = 1e-6;
  for (const char* name : kMaros) expect_reference<Gi>(std::string("data/maros/") + name + ".txt", set);
}

TEST(DasGiFiles, GoldfarbIdnaniQuadMpc) {
  expect_reference<Gi>("data/dense/QUADMPC_N10.txt");
  expect_reference<Gi>("data/dense/QUADMPC_N20.txt");
}

// ---- random problems ------------------------------------------------------------------------------------------

// Both solvers on random QPs of several shapes: each within 5e-9 of the constructed optimum (so within 1e-8 of
// each other, and of the other dense solvers, which the other folders check against the same construction).
TEST(DasGiRandom, KnownOptimumBothSolvers) {
  std::mt19937 rng(legqp::test::kKnownOptimumSeed);
  legqp::DualActiveSetSettings dset;
  dset.primal_tol = 1e-10;  // the comparison is at 1e-8; DAQP's 1e-6 would dominate it
  for (const auto& sh : legqp::test::kKnownOptimumShapes) {
    DynQp qp(sh[0], sh[1], sh[2]);
    DynSol s1(sh[0], sh[1], sh[2]), s2(sh[0], sh[1], sh[2]);
    Das das(sh[0], sh[1], sh[2], dset);
    Gi gi(sh[0], sh[1], sh[2]);
    Eigen::VectorXd xstar;
    for (int t = 0; t < legqp::test::kKnownOptimumTrials; ++t) {
      SCOPED_TRACE(::testing::Message() << sh[0] << "x" << sh[1] << "x" << sh[2] << " trial " << t);
      legqp::test::random_qp_with_optimum(qp, xstar, rng);
      ASSERT_EQ(das.solve(qp, s1).status, Status::kSolved);
      ASSERT_EQ(gi.solve(qp, s2).status, Status::kSolved);
      EXPECT_LE(legqp::test::optimum_error(s1.x, xstar), legqp::test::kKnownOptimumTol);
      EXPECT_LE(legqp::test::optimum_error(s2.x, xstar), legqp::test::kKnownOptimumTol);
      expect_kkt(qp, s1, 1e-8);
      expect_kkt(qp, s2, 1e-8);
    }
  }
}

// Feasible-point random QPs (some fixed variables and equal-sided rows, optimum not known): the two agree.
TEST(DasGiRandom, AgreeOnFeasiblePointProblems) {
  std::mt19937 rng(13u);
  legqp::DualActiveSetSettings dset;
  dset.primal_tol = 1e-10;
  const int n = 25, me = 4, mi = 30;
  DynQp qp(n, me, mi);
  DynSol s1(n, me, mi), s2(n, me, mi);
  Das das(n, me, mi, dset);
  Gi gi(n, me, mi);
  for (int t = 0; t < 20; ++t) {
    SCOPED_TRACE(t);
    legqp::test::random_qp(qp, rng, t % 2 == 1);
    const auto i1 = das.solve(qp, s1);
    const auto i2 = gi.solve(qp, s2);
    ASSERT_EQ(i1.status, Status::kSolved);
    ASSERT_EQ(i2.status, Status::kSolved);
    const double scale = std::max(1.0, s1.x.lpNorm<Eigen::Infinity>());
    EXPECT_LE((s1.x - s2.x).lpNorm<Eigen::Infinity>(), 1e-8 * scale);
    EXPECT_NEAR(i1.objective, i2.objective, 1e-8 * std::max(1.0, std::abs(i1.objective)));
    expect_kkt(qp, s1, 1e-8);
    expect_kkt(qp, s2, 1e-8);
  }
}

// A sequence of slowly changing QPs (gradient drifts): the hot-started solves take fewer iterations in total.
template <class Solver>
void warm_start_sequence(bool reuse) {
  constexpr int n = 30, me = 6, mi = 40;
  std::mt19937 rng(23u);
  DynQp qp(n, me, mi);
  legqp::test::random_qp(qp, rng, true, 0.2);  // narrow boxes: many active rows
  const Eigen::VectorXd g0 = qp.g;
  Eigen::VectorXd dir(n);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (int i = 0; i < n; ++i) dir[i] = nd(rng);
  typename Solver::Settings set;
  set.reuse_matrices = reuse;
  Solver cold(n, me, mi, set), warm(n, me, mi, set);
  DynSol sc(n, me, mi), sw(n, me, mi);
  int it_cold = 0, it_warm = 0;
  for (int k = 0; k < 30; ++k) {
    qp.g = g0 + 0.02 * k * dir;
    const auto ic = cold.solve(qp, sc, legqp::WarmStart::kNone);
    const auto iw = warm.solve(qp, sw, k == 0 ? legqp::WarmStart::kNone : legqp::WarmStart::kPrimalDual);
    ASSERT_EQ(ic.status, Status::kSolved);
    ASSERT_EQ(iw.status, Status::kSolved);
    EXPECT_LE((sc.x - sw.x).lpNorm<Eigen::Infinity>(), 1e-6) << "k " << k;
    expect_kkt(qp, sw, 1e-6);
    if (k > 0) {
      it_cold += ic.iterations;
      it_warm += iw.iterations;
    }
  }
  std::printf("iterations over the sequence: cold %d, warm %d\n", it_cold, it_warm);
  EXPECT_LT(it_warm, it_cold);
  EXPECT_GT(it_cold, 29);  // the sequence does exercise the active set
}

TEST(DasGiWarmStart, DualActiveSetHotStartFewerIterations) {
  warm_start_sequence<Das>(false);
  warm_start_sequence<Das>(true);
}
TEST(DasGiWarmStart, GoldfarbIdnaniWarmStartFewerIterations) {
  warm_start_sequence<Gi>(false);
  warm_start_sequence<Gi>(true);
}

// Warm start from a solution object's multipliers (a solver that never solved before).
TEST(DasGiWarmStart, FromGivenMultipliers) {
  constexpr int n = 12, me = 3, mi = 8;
  std::mt19937 rng(31u);
  DynQp qp(n, me, mi);
  legqp::test::random_qp(qp, rng, false, 0.2);
  DynSol ref(n, me, mi), sol(n, me, mi);
  Das a(n, me, mi);
  ASSERT_EQ(a.solve(qp, ref).status, Status::kSolved);
  Das b(n, me, mi);
  Gi c(n, me, mi);
  sol = ref;
  const auto ib = b.solve(qp, sol, legqp::WarmStart::kPrimalDual);
  ASSERT_EQ(ib.status, Status::kSolved);
  EXPECT_LE((sol.x - ref.x).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_LE(ib.iterations, 2);  // the given set is optimal: one check
  sol = ref;
  const auto ic = c.solve(qp, sol, legqp::WarmStart::kPrimalDual);
  ASSERT_EQ(ic.status, Status::kSolved);
  EXPECT_LE((sol.x - ref.x).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_EQ(ic.iterations, 0);
}

// ---- statuses -------------------------------------------------------------------------------------------------

template <class Solver>
Status status_of(const DynQp& qp, typename Solver::Settings set = {}) {
  Solver s(qp.nv(), qp.neq(), qp.nin(), set);
  DynSol sol(qp.nv(), qp.neq(), qp.nin());
  const auto info = s.solve(qp, sol);
  if (info.status == Status::kSolved) {
    EXPECT_TRUE(sol.all_finite());
  }
  return info.status;
}

TEST(DasGiStatus, PrimalInfeasible) {
  for (const auto& qp : {legqp::test::infeasible_rows_qp(), legqp::test::infeasible_equalities_qp()}) {
    EXPECT_EQ(status_of<Das>(qp), Status::kPrimalInfeasible);
    EXPECT_EQ(status_of<Gi>(qp), Status::kPrimalInfeasible);
  }
}

TEST(DasGiStatus, ConsistentRedundantEqualitiesSolve) {
  DynQp qp(3, 2, 0);  // the same equality twice
  qp.H.setIdentity();
  qp.A << 1, 1, 0, 2, 2, 0;
  qp.b << 1, 2;
  EXPECT_EQ(status_of<Das>(qp), Status::kSolved);
  EXPECT_EQ(status_of<Gi>(qp), Status::kSolved);
}

TEST(DasGiStatus, InfeasibleRowOnFixedVariables) {
  DynQp qp(2, 0, 1);  // x1 fixed at 1, row x1 <= 0: no free variable can fix it
  qp.H.setIdentity();
  qp.C << 1, 0;
  qp.ug << 0;
  qp.lb[0] = qp.ub[0] = 1.0;
  EXPECT_EQ(status_of<Das>(qp), Status::kPrimalInfeasible);
  EXPECT_EQ(status_of<Gi>(qp), Status::kPrimalInfeasible);
}

TEST(DasGiStatus, UnboundedWithSingularHessian) {
  DynQp qp(2, 0, 1);  // min 1/2 x1^2 - x2 s.t. x1 - x2 <= 5: unbounded along x2
  qp.H << 1, 0, 0, 0;
  qp.g << 0, -1;
  qp.C << 1, -1;
  qp.ug << 5;
  legqp::GoldfarbIdnaniSettings set;
  set.regularization = 1e-6;
  legqp::DualActiveSetSettings dset;
  dset.eps_prox_auto = 0.0;  // no automatic proximal term: a singular H cannot be factored
  legqp::GoldfarbIdnaniSettings gset;
  gset.auto_regularization = 0.0;  // eiquadprog's behaviour
  for (const auto& q : {qp, legqp::test::unbounded_qp()}) {
    EXPECT_EQ(status_of<Das>(q), Status::kDualInfeasible);
    EXPECT_EQ(status_of<Gi>(q), Status::kDualInfeasible);
    EXPECT_EQ(status_of<Gi>(q, set), Status::kDualInfeasible);
    EXPECT_EQ(status_of<Das>(q, dset), Status::kNotConvex);
    EXPECT_EQ(status_of<Gi>(q, gset), Status::kNotConvex);
  }
}

TEST(DasGiStatus, BoundedWithSingularHessianSolves) {
  DynQp qp(2, 0, 1);  // as above with x2 <= 3
  qp.H << 1, 0, 0, 0;
  qp.g << 0, -1;
  qp.C << 1, -1;
  qp.ug << 5;
  qp.ub[1] = 3;
  Das das(2, 0, 1);
  DynSol sol(2, 0, 1);
  ASSERT_EQ(das.solve(qp, sol).status, Status::kSolved);
  EXPECT_NEAR(sol.x[1], 3.0, 1e-8);
  expect_kkt(qp, sol, 1e-6);
  Gi gi(2, 0, 1);
  DynSol gsol(2, 0, 1);
  ASSERT_EQ(gi.solve(qp, gsol).status, Status::kSolved);
  EXPECT_NEAR(gsol.x[1], 3.0, 1e-6);
  expect_kkt(qp, gsol, 1e-6);
}

TEST(DasGiStatus, IndefiniteHessianIsNotConvex) {
  DynQp qp(2, 0, 0);
  qp.H << 1, 0, 0, -1;
  qp.lb.setConstant(-1);
  qp.ub.setConstant(1);
  EXPECT_EQ(status_of<Das>(qp), Status::kNotConvex);
  EXPECT_EQ(status_of<Gi>(qp), Status::kNotConvex);
  legqp::GoldfarbIdnaniSettings set;
  set.regularization = 1e-6;
  EXPECT_EQ(status_of<Gi>(qp, set), Status::kNotConvex);
}

TEST(DasGiStatus, InvalidInput) {
  DynQp qp(2, 0, 1);
  qp.H.setIdentity();
  qp.C << 1, 1;
  qp.g[0] = std::nan("");
  EXPECT_EQ(status_of<Das>(qp), Status::kInvalidInput);
  EXPECT_EQ(status_of<Gi>(qp), Status::kInvalidInput);
  qp.g.setZero();
  qp.lb[1] = 2;
  qp.ub[1] = 1;
  EXPECT_EQ(status_of<Das>(qp), Status::kInvalidInput);
  EXPECT_EQ(status_of<Gi>(qp), Status::kInvalidInput);
}

TEST(DasGiStatus, IterationAndTimeLimits) {
  std::mt19937 rng(41u);
  DynQp qp(30, 6, 40);
  legqp::test::random_qp(qp, rng, false, 0.1);
  legqp::DualActiveSetSettings ds;
  ds.iter_limit = 2;
  legqp::GoldfarbIdnaniSettings gs;
  gs.max_iter = 2;
  EXPECT_EQ(status_of<Das>(qp, ds), Status::kMaxIterations);
  EXPECT_EQ(status_of<Gi>(qp, gs), Status::kMaxIterations);
  ds = {};
  gs = {};
  ds.time_budget_s = 1e-12;
  gs.time_budget_s = 1e-12;
  EXPECT_EQ(status_of<Das>(qp, ds), Status::kTimeLimit);
  EXPECT_EQ(status_of<Gi>(qp, gs), Status::kTimeLimit);
}

// ---- allocations ----------------------------------------------------------------------------------------------

// Repeated cold and warm solves make no heap allocation.
template <class Solver, class Qp, class Sol>
std::size_t allocations(Solver& s, const Qp& qp, Sol& sol, int reps) {
  s.solve(qp, sol);
  legqp::test::AllocationWindow w;
  for (int k = 0; k < reps; ++k) {
    s.solve(qp, sol, legqp::WarmStart::kNone);
    s.solve(qp, sol, legqp::WarmStart::kPrimalDual);
  }
  return w.count();
}

TEST(DasGiAlloc, DynamicSizeNoAllocation) {
  for (const char* rel : {"data/dense/QUADMPC_N10.txt", "data/maros/CVXQP2_S.txt", "data/maros/QAFIRO.txt"}) {
    const auto f = read(rel);
    auto sol = DynSol::for_problem(f.qp);
    Das das(f.qp.nv(), f.qp.neq(), f.qp.nin());
    legqp::GoldfarbIdnaniSettings gs;
    gs.regularization = 1e-6;  // the Maros files here have a singular H
    Gi gi(f.qp.nv(), f.qp.neq(), f.qp.nin(), gs);
    EXPECT_EQ(allocations(das, f.qp, sol, 3), 0u) << rel;
    EXPECT_EQ(allocations(gi, f.qp, sol, 3), 0u) << rel;
    das.settings().reuse_matrices = true;
    gi.settings().reuse_matrices = true;
    EXPECT_EQ(allocations(das, f.qp, sol, 3), 0u) << rel;
    EXPECT_EQ(allocations(gi, f.qp, sol, 3), 0u) << rel;
  }
}

// Ruiz equilibration (scaling_rounds, for badly scaled data): random problems with a known optimum posed with
// column, row and cost factors between 1e-3 and 1e3. Both solvers solve every one at the optimum; unscaled, one of
// the eight (trial 7) ends at DualActiveSet's iteration limit and GoldfarbIdnani's solved_inaccurate, which is why
// the scaling is on. With the matrices declared unchanged (reuse_matrices) the scaled factorisation is kept and
// only the new gradient is scaled: no factorisation, no allocation, the perturbed problem's optimum.
template <class S>
void badly_scaled_suite(const char* name) {
  SCOPED_TRACE(name);
  constexpr int nv = legqp::test::kBadlyScaledNv, neq = legqp::test::kBadlyScaledNeq,
                nin = legqp::test::kBadlyScaledNin;
  int unscaled_failures = 0, t = 0;
  for (const auto& [qp, xstar] : legqp::test::badly_scaled_problems()) {
    SCOPED_TRACE(::testing::Message() << "trial " << t++);
    DynSol sol(nv, neq, nin);
    S solver(nv, neq, nin);
    const auto info = solver.solve(qp, sol);
    ASSERT_EQ(info.status, Status::kSolved) << legqp::to_string(info.status) << " it " << info.iterations;
    EXPECT_LE(legqp::test::optimum_error(sol.x, xstar), 1e-6);
    EXPECT_LE(legqp::kkt_residual(qp, sol).max(), 1e-6);
    EXPECT_NEAR(info.objective, legqp::objective(qp, sol.x), 1e-9 * (1.0 + std::abs(info.objective)));
    // The same matrices, a gradient 1 % larger: the kept factorisation, warm.
    DynQp moved = qp;
    moved.g *= 1.01;
    solver.settings().reuse_matrices = true;
    legqp::SolveInfo warm;
    {
      legqp::test::AllocationWindow w;
      warm = solver.solve(moved, sol, legqp::WarmStart::kPrimalDual);
      EXPECT_EQ(w.count(), 0u);
    }
    EXPECT_EQ(warm.status, Status::kSolved);
    EXPECT_EQ(warm.factorizations, 0);
    EXPECT_LE(legqp::kkt_residual(moved, sol).max(), 1e-6);
    auto off = solver.settings();
    off.reuse_matrices = false;
    off.scaling_rounds = 0;
    S plain(nv, neq, nin, off);
    DynSol psol(nv, neq, nin);
    unscaled_failures += plain.solve(qp, psol).status != Status::kSolved;
  }
  EXPECT_GT(unscaled_failures, 0);
}

TEST(DasGiScaling, BadlyScaledProblemsAreSolvedInTheirUnits) {
  badly_scaled_suite<Das>("dual-active-set");
  badly_scaled_suite<Gi>("goldfarb-idnani");
}

}  // namespace

// Caller mistakes (tests/support/wrong_sizes.hpp), and validate() of an empty problem is defined.
TEST(DasGiBadInput, WrongSizesAreInvalidInput) {
  EXPECT_EQ(legqp::validate(DynQp(0, 0, 0)), legqp::DataCheck::kValid);
  legqp::test::expect_wrong_sizes_refused<Das>();
  legqp::test::expect_wrong_sizes_refused<Gi>();
}
