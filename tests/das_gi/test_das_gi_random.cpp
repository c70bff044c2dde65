// DualActiveSet and GoldfarbIdnani on random strictly convex QPs (fixed and dynamic sizes): agreement with each
// other (and with DenseIpm where it exists), warm starts, statuses, and zero heap allocation in solve().
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "alloc_counter.hpp"
#include "io/dense_txt.hpp"
#include "legqp/solvers/dense/dual_active_set.hpp"
#include "legqp/solvers/dense/goldfarb_idnani.hpp"
#include "test_paths.hpp"
#if __has_include("legqp/solvers/dense/dense_ipm.hpp")
#include "legqp/solvers/dense/dense_ipm.hpp"
#define LEGQP_TEST_HAVE_DENSE_IPM 1
#endif

namespace {

using legqp::DenseQp;
using legqp::DenseSolution;
using legqp::Status;

template <int NV, int NEQ, int NIN>
using DasT = legqp::DualActiveSet<DenseQp<NV, NEQ, NIN>>;
template <int NV, int NEQ, int NIN>
using GiT = legqp::GoldfarbIdnani<DenseQp<NV, NEQ, NIN>>;

static_assert(legqp::QpSolver<DasT<12, 3, 8>>);
static_assert(legqp::QpSolver<GiT<12, 3, 8>>);
static_assert(legqp::QpSolver<DasT<legqp::Dynamic, legqp::Dynamic, legqp::Dynamic>>);
static_assert(legqp::QpSolver<GiT<legqp::Dynamic, legqp::Dynamic, legqp::Dynamic>>);
static_assert(legqp::solver_traits<legqp::DualActiveSet>::accepts_dense);
static_assert(!legqp::solver_traits<legqp::DualActiveSet>::accepts_ocp);
static_assert(legqp::solver_traits<legqp::GoldfarbIdnani>::accepts_dense);
// Fixed sizes stay fixed: no heap storage in a WBC-sized problem's solver.
static_assert(DasT<30, 18, 20>::kCap == 31);

// Random feasible strictly convex QP: H = M M' + 0.1 I, a feasible point x0 inside boxes of random width, some
// one-sided rows, one fixed variable and one equal-sided row when `special` is set.
template <int NV, int NEQ, int NIN>
void random_qp(DenseQp<NV, NEQ, NIN>& qp, std::mt19937& rng, bool special, double width = 1.0) {
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const int n = qp.nv(), me = qp.neq(), mi = qp.nin();
  Eigen::MatrixXd M(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M(i, j) = nd(rng);
  qp.H = M * M.transpose() / n;
  qp.H.diagonal().array() += 0.1;
  for (int i = 0; i < n; ++i) qp.g[i] = 3.0 * nd(rng);
  Eigen::VectorXd x0(n);
  for (int i = 0; i < n; ++i) x0[i] = nd(rng);
  for (int r = 0; r < me; ++r)
    for (int j = 0; j < n; ++j) qp.A(r, j) = nd(rng);
  if (me > 0) qp.b = qp.A * x0;
  for (int r = 0; r < mi; ++r)
    for (int j = 0; j < n; ++j) qp.C(r, j) = nd(rng);
  const Eigen::VectorXd cx = qp.C * x0;
  for (int r = 0; r < mi; ++r) {
    const double u = ud(rng);
    qp.lg[r] = u < 0.3 ? -legqp::kInf : cx[r] - width * ud(rng);
    qp.ug[r] = u > 0.7 ? legqp::kInf : cx[r] + width * ud(rng);
  }
  for (int j = 0; j < n; ++j) {
    qp.lb[j] = ud(rng) < 0.5 ? x0[j] - width * ud(rng) : -legqp::kInf;
    qp.ub[j] = ud(rng) < 0.5 ? x0[j] + width * ud(rng) : legqp::kInf;
  }
  if (special) {
    qp.lb[0] = qp.ub[0] = x0[0];
    if (mi > 1) qp.lg[1] = qp.ug[1] = cx[1];
  }
}

template <class Qp, class Sol>
void expect_kkt(const Qp& qp, const Sol& sol, double tol) {
  const auto r = legqp::kkt_residual(qp, sol);
  EXPECT_LE(r.max(), tol) << "stat " << r.stat << " eq " << r.eq << " ineq " << r.ineq << " comp " << r.comp;
}

template <int NV, int NEQ, int NIN>
void agreement(int nv, int neq, int nin, unsigned seed, int trials) {
  std::mt19937 rng(seed);
  using Qp = DenseQp<NV, NEQ, NIN>;
  using Sol = DenseSolution<NV, NEQ, NIN>;
  Qp qp(nv, neq, nin);
  Sol s1(nv, neq, nin), s2(nv, neq, nin);
  legqp::DualActiveSetSettings dset;
  dset.primal_tol = 1e-10;  // the comparison is at 1e-8; DAQP's 1e-6 would dominate it
  legqp::DualActiveSet<Qp> das(nv, neq, nin, dset);
  legqp::GoldfarbIdnani<Qp> gi(nv, neq, nin);
  double worst_ipm_dx = 0.0, worst_ipm_df = 0.0;
  for (int t = 0; t < trials; ++t) {
    random_qp(qp, rng, t % 2 == 1);
    const auto i1 = das.solve(qp, s1);
    const auto i2 = gi.solve(qp, s2);
    ASSERT_EQ(i1.status, Status::kSolved) << "trial " << t;
    ASSERT_EQ(i2.status, Status::kSolved) << "trial " << t;
    const double scale = std::max(1.0, s1.x.template lpNorm<Eigen::Infinity>());
    EXPECT_LE((s1.x - s2.x).template lpNorm<Eigen::Infinity>(), 1e-8 * scale) << "trial " << t;
    EXPECT_NEAR(i1.objective, i2.objective, 1e-8 * std::max(1.0, std::abs(i1.objective))) << "trial " << t;
    expect_kkt(qp, s1, 1e-8);
    expect_kkt(qp, s2, 1e-8);
#ifdef LEGQP_TEST_HAVE_DENSE_IPM
    legqp::DenseIpm<Qp> ipm(nv, neq, nin, legqp::IpmSettings::for_mode(legqp::IpmMode::kBalance));
    Sol s3(nv, neq, nin);
    const auto i3 = ipm.solve(qp, s3);
    const bool special = t % 2 == 1;  // fixed variable and equal-sided row
    if (!special) {
      EXPECT_EQ(i3.status, Status::kSolved) << "DenseIpm, trial " << t;
    } else if (i3.status != Status::kSolved) {
      std::printf("note: DenseIpm %s on trial %d (fixed variable, equal-sided row)\n",
                  std::string(legqp::to_string(i3.status)).c_str(), t);
    }
    if (i3.status == Status::kSolved) {
      // The IPM stops at its own tolerances (balance mode: 1e-8 on the residuals).
      const double ipm_dx = (s3.x - s1.x).template lpNorm<Eigen::Infinity>() / scale;
      const double ipm_df = std::abs(i3.objective - i1.objective) / std::max(1.0, std::abs(i1.objective));
      worst_ipm_dx = std::max(worst_ipm_dx, ipm_dx);
      worst_ipm_df = std::max(worst_ipm_df, ipm_df);
      EXPECT_LE(ipm_dx, 1e-6) << "trial " << t;
      EXPECT_LE(ipm_df, 1e-7) << "trial " << t;
    }
#endif
  }
  std::printf("DenseIpm vs DualActiveSet: worst relative x difference %.1e, objective %.1e\n", worst_ipm_dx,
              worst_ipm_df);
}

TEST(DasGiRandom, AgreeFixedSize) { agreement<12, 3, 8>(12, 3, 8, 7u, 40); }
TEST(DasGiRandom, AgreeWbcSize) { agreement<30, 18, 20>(30, 18, 20, 11u, 20); }
TEST(DasGiRandom, AgreeDynamicSize) {
  agreement<legqp::Dynamic, legqp::Dynamic, legqp::Dynamic>(25, 4, 30, 13u, 20);
  agreement<legqp::Dynamic, legqp::Dynamic, legqp::Dynamic>(8, 0, 0, 17u, 5);  // bounds only
}

// A sequence of slowly changing QPs (gradient drifts): the hot-started solves take fewer iterations in total.
template <template <class> class Solver>
void warm_start_sequence(bool reuse) {
  constexpr int n = 30, me = 6, mi = 40;
  using Qp = DenseQp<n, me, mi>;
  std::mt19937 rng(23u);
  Qp qp;
  random_qp(qp, rng, true, 0.2);  // narrow boxes: many active rows
  Eigen::Matrix<double, n, 1> g0 = qp.g, dir;
  std::normal_distribution<double> nd(0.0, 1.0);
  for (int i = 0; i < n; ++i) dir[i] = nd(rng);
  typename Solver<Qp>::Settings set;
  set.reuse_matrices = reuse;
  Solver<Qp> cold(n, me, mi, set), warm(n, me, mi, set);
  DenseSolution<n, me, mi> sc, sw;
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

TEST(DasGiRandom, DualActiveSetHotStartFewerIterations) {
  warm_start_sequence<legqp::DualActiveSet>(false);
  warm_start_sequence<legqp::DualActiveSet>(true);
}
TEST(DasGiRandom, GoldfarbIdnaniWarmStartFewerIterations) {
  warm_start_sequence<legqp::GoldfarbIdnani>(false);
  warm_start_sequence<legqp::GoldfarbIdnani>(true);
}

// Warm start from a solution object's multipliers (a solver that never solved before).
TEST(DasGiRandom, WarmStartFromGivenMultipliers) {
  constexpr int n = 12, me = 3, mi = 8;
  using Qp = DenseQp<n, me, mi>;
  std::mt19937 rng(31u);
  Qp qp;
  random_qp(qp, rng, false, 0.2);
  DenseSolution<n, me, mi> ref, sol;
  legqp::DualActiveSet<Qp> a;
  ASSERT_EQ(a.solve(qp, ref).status, Status::kSolved);
  legqp::DualActiveSet<Qp> b;
  legqp::GoldfarbIdnani<Qp> c;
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

template <template <class> class Solver, class Qp>
Status status_of(const Qp& qp, typename Solver<Qp>::Settings set = {}) {
  Solver<Qp> s(qp.nv(), qp.neq(), qp.nin(), set);
  DenseSolution<Qp::kNv, Qp::kNeq, Qp::kNin> sol(qp.nv(), qp.neq(), qp.nin());
  const auto info = s.solve(qp, sol);
  if (info.status == Status::kSolved) {
    EXPECT_TRUE(sol.all_finite());
  }
  return info.status;
}

TEST(DasGiStatus, PrimalInfeasibleRows) {
  DenseQp<2, 0, 1> qp;  // x1 + x2 >= 3 with 0 <= x <= 1
  qp.H.setIdentity();
  qp.C << 1, 1;
  qp.lg << 3;
  qp.lb.setZero();
  qp.ub.setOnes();
  EXPECT_EQ(status_of<legqp::DualActiveSet>(qp), Status::kPrimalInfeasible);
  EXPECT_EQ(status_of<legqp::GoldfarbIdnani>(qp), Status::kPrimalInfeasible);
}

TEST(DasGiStatus, PrimalInfeasibleEqualities) {
  DenseQp<3, 2, 0> qp;  // x1 + x2 = 1 and x1 + x2 = 2
  qp.H.setIdentity();
  qp.A << 1, 1, 0, 1, 1, 0;
  qp.b << 1, 2;
  EXPECT_EQ(status_of<legqp::DualActiveSet>(qp), Status::kPrimalInfeasible);
  EXPECT_EQ(status_of<legqp::GoldfarbIdnani>(qp), Status::kPrimalInfeasible);
}

TEST(DasGiStatus, ConsistentRedundantEqualitiesSolve) {
  DenseQp<3, 2, 0> qp;  // the same equality twice
  qp.H.setIdentity();
  qp.A << 1, 1, 0, 2, 2, 0;
  qp.b << 1, 2;
  EXPECT_EQ(status_of<legqp::DualActiveSet>(qp), Status::kSolved);
  EXPECT_EQ(status_of<legqp::GoldfarbIdnani>(qp), Status::kSolved);
}

TEST(DasGiStatus, InfeasibleRowOnFixedVariables) {
  DenseQp<2, 0, 1> qp;  // x1 fixed at 1, row x1 <= 0: no free variable can fix it
  qp.H.setIdentity();
  qp.C << 1, 0;
  qp.ug << 0;
  qp.lb[0] = qp.ub[0] = 1.0;
  EXPECT_EQ(status_of<legqp::DualActiveSet>(qp), Status::kPrimalInfeasible);
  EXPECT_EQ(status_of<legqp::GoldfarbIdnani>(qp), Status::kPrimalInfeasible);
}

TEST(DasGiStatus, UnboundedWithSingularHessian) {
  DenseQp<2, 0, 1> qp;  // min 1/2 x1^2 - x2 s.t. x1 - x2 <= 5: unbounded along x2
  qp.H << 1, 0, 0, 0;
  qp.g << 0, -1;
  qp.C << 1, -1;
  qp.ug << 5;
  EXPECT_EQ(status_of<legqp::DualActiveSet>(qp), Status::kDualInfeasible);
  EXPECT_EQ(status_of<legqp::GoldfarbIdnani>(qp), Status::kNotConvex);  // GI needs H > 0 by default
  legqp::GoldfarbIdnaniSettings set;
  set.regularization = 1e-6;
  EXPECT_EQ(status_of<legqp::GoldfarbIdnani>(qp, set), Status::kDualInfeasible);
  legqp::DualActiveSetSettings dset;
  dset.eps_prox_auto = 0.0;  // no automatic proximal term: a singular H cannot be factored
  EXPECT_EQ(status_of<legqp::DualActiveSet>(qp, dset), Status::kNotConvex);
}

TEST(DasGiStatus, BoundedWithSingularHessianSolves) {
  DenseQp<2, 0, 1> qp;  // as above with x2 <= 3
  qp.H << 1, 0, 0, 0;
  qp.g << 0, -1;
  qp.C << 1, -1;
  qp.ug << 5;
  qp.ub[1] = 3;
  legqp::DualActiveSet<DenseQp<2, 0, 1>> das;
  DenseSolution<2, 0, 1> sol;
  ASSERT_EQ(das.solve(qp, sol).status, Status::kSolved);
  EXPECT_NEAR(sol.x[1], 3.0, 1e-8);
  expect_kkt(qp, sol, 1e-6);
}

TEST(DasGiStatus, IndefiniteHessianIsNotConvex) {
  DenseQp<2, 0, 0> qp;
  qp.H << 1, 0, 0, -1;
  qp.lb.setConstant(-1);
  qp.ub.setConstant(1);
  EXPECT_EQ(status_of<legqp::DualActiveSet>(qp), Status::kNotConvex);
  EXPECT_EQ(status_of<legqp::GoldfarbIdnani>(qp), Status::kNotConvex);
  legqp::GoldfarbIdnaniSettings set;
  set.regularization = 1e-6;
  EXPECT_EQ(status_of<legqp::GoldfarbIdnani>(qp, set), Status::kNotConvex);
}

TEST(DasGiStatus, InvalidInput) {
  DenseQp<2, 0, 1> qp;
  qp.H.setIdentity();
  qp.C << 1, 1;
  qp.g[0] = std::nan("");
  EXPECT_EQ(status_of<legqp::DualActiveSet>(qp), Status::kInvalidInput);
  EXPECT_EQ(status_of<legqp::GoldfarbIdnani>(qp), Status::kInvalidInput);
  qp.g.setZero();
  qp.lb[1] = 2;
  qp.ub[1] = 1;
  EXPECT_EQ(status_of<legqp::DualActiveSet>(qp), Status::kInvalidInput);
  EXPECT_EQ(status_of<legqp::GoldfarbIdnani>(qp), Status::kInvalidInput);
}

TEST(DasGiStatus, IterationAndTimeLimits) {
  std::mt19937 rng(41u);
  DenseQp<30, 6, 40> qp;
  random_qp(qp, rng, false, 0.1);
  legqp::DualActiveSetSettings ds;
  ds.iter_limit = 2;
  legqp::GoldfarbIdnaniSettings gs;
  gs.max_iter = 2;
  EXPECT_EQ(status_of<legqp::DualActiveSet>(qp, ds), Status::kMaxIterations);
  EXPECT_EQ(status_of<legqp::GoldfarbIdnani>(qp, gs), Status::kMaxIterations);
  ds = {};
  gs = {};
  ds.time_budget_s = 1e-12;
  gs.time_budget_s = 1e-12;
  EXPECT_EQ(status_of<legqp::DualActiveSet>(qp, ds), Status::kTimeLimit);
  EXPECT_EQ(status_of<legqp::GoldfarbIdnani>(qp, gs), Status::kTimeLimit);
}

// Repeated cold and warm solves make no heap allocation, for fixed and dynamic sizes.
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

TEST(DasGiAlloc, FixedSizeNoAllocation) {
  std::mt19937 rng(5u);
  DenseQp<30, 6, 40> qp;
  random_qp(qp, rng, true, 0.2);
  DenseSolution<30, 6, 40> sol;
  legqp::DualActiveSet<DenseQp<30, 6, 40>> das;
  legqp::GoldfarbIdnani<DenseQp<30, 6, 40>> gi;
  EXPECT_EQ(allocations(das, qp, sol, 5), 0u);
  EXPECT_EQ(allocations(gi, qp, sol, 5), 0u);
}

TEST(DasGiAlloc, DynamicSizeNoAllocation) {
  for (const char* rel : {"data/dense/QUADMPC_N10.txt", "data/maros/CVXQP2_S.txt", "data/maros/QAFIRO.txt"}) {
    legqp::io::DenseFile f;
    std::string err;
    ASSERT_TRUE(legqp::io::read_dense_file(legqp::test::shared_path(rel), f, err)) << err;
    auto sol = legqp::io::DynamicDenseSolution::for_problem(f.qp);
    legqp::DualActiveSet<legqp::io::DynamicDenseQp> das(f.qp.nv(), f.qp.neq(), f.qp.nin());
    legqp::GoldfarbIdnaniSettings gs;
    gs.regularization = 1e-6;  // the Maros files here have a singular H
    legqp::GoldfarbIdnani<legqp::io::DynamicDenseQp> gi(f.qp.nv(), f.qp.neq(), f.qp.nin(), gs);
    EXPECT_EQ(allocations(das, f.qp, sol, 3), 0u) << rel;
    EXPECT_EQ(allocations(gi, f.qp, sol, 3), 0u) << rel;
    das.settings().reuse_matrices = true;
    gi.settings().reuse_matrices = true;
    EXPECT_EQ(allocations(das, f.qp, sol, 3), 0u) << rel;
    EXPECT_EQ(allocations(gi, f.qp, sol, 3), 0u) << rel;
  }
}

}  // namespace
