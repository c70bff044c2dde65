// DenseAdmm on the Maros-Meszaros files, the condensed MPC files, constructed infeasible problems, caching.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "alloc_counter.hpp"
#include "io/dense_txt.hpp"
#include "legqp/solvers/dense/dense_admm.hpp"
#include "random_dense_qp.hpp"
#include "test_paths.hpp"
#include "wrong_sizes.hpp"

namespace {

using legqp::AdmmSettings;
using legqp::DenseAdmm;
using legqp::Status;
using DynQp = legqp::io::DynamicDenseQp;
using DynSol = legqp::io::DynamicDenseSolution;

static_assert(legqp::QpSolver<DenseAdmm<DynQp>>);
static_assert(legqp::QpSolver<DenseAdmm<legqp::DenseQp<12, 2, 6>>>);
static_assert(legqp::solver_traits<DenseAdmm>::accepts_dense && !legqp::solver_traits<DenseAdmm>::accepts_ocp);

legqp::io::DenseFile read(const std::string& rel) {
  legqp::io::DenseFile f;
  std::string err;
  EXPECT_TRUE(legqp::io::read_dense_file(legqp::test::shared_path(rel), f, err)) << err;
  return f;
}

class DenseAdmmMaros : public ::testing::TestWithParam<const char*> {};

TEST_P(DenseAdmmMaros, PublishedObjectiveAtTightTolerance) {
  const auto f = read(std::string("data/maros/") + GetParam() + ".txt");
  const auto& qp = f.qp;
  AdmmSettings s;
  s.eps_abs = s.eps_rel = 1e-6;
  s.polish = true;
  DenseAdmm<DynQp> solver(qp.nv(), qp.neq(), qp.nin(), s);
  auto sol = DynSol::for_problem(qp);
  const auto info = solver.solve(qp, sol);
  ASSERT_EQ(info.status, Status::kSolved) << legqp::to_string(info.status) << " after " << info.iterations;
  const double obj = legqp::objective(qp, sol.x) + f.constant;
  EXPECT_NEAR(obj, f.objective, 1e-5 * std::max(1.0, std::abs(f.objective)))
      << "iterations " << info.iterations << " polished " << solver.polished();
  EXPECT_LE(legqp::kkt_residual(qp, sol).max(), 1e-6);
}

// Every shared file, QAFIRO included (a degenerate LP-like problem: the polish must keep the directions its active
// rows leave free at the ADMM point).
INSTANTIATE_TEST_SUITE_P(Files, DenseAdmmMaros,
                         ::testing::Values("HS21", "HS35", "HS51", "HS118", "QAFIRO", "QPTEST", "DUAL4", "CVXQP2_S"));

TEST(DenseAdmmMpc, CondensedReferenceProblems) {
  const struct {
    const char* file;
    double obj;
  } cases[] = {{"data/dense/QUADMPC_N10.txt", -23.981824798233}, {"data/dense/QUADMPC_N20.txt", -50.439079575236}};
  for (const auto& c : cases) {
    const auto f = read(c.file);
    DenseAdmm<DynQp> solver(f.qp.nv(), f.qp.neq(), f.qp.nin());
    auto sol = DynSol::for_problem(f.qp);
    auto info = solver.solve(f.qp, sol);
    ASSERT_TRUE(info.usable()) << c.file;
    EXPECT_NEAR(legqp::objective(f.qp, sol.x) + f.constant, c.obj, 1e-3 * std::abs(c.obj)) << c.file;
    solver.settings().eps_abs = solver.settings().eps_rel = 1e-6;
    solver.settings().polish = true;
    info = solver.solve(f.qp, sol);
    ASSERT_EQ(info.status, Status::kSolved) << c.file;
    EXPECT_NEAR(legqp::objective(f.qp, sol.x) + f.constant, c.obj, 1e-6 * std::abs(c.obj)) << c.file;
    EXPECT_LE(legqp::kkt_residual(f.qp, sol).max(), 1e-6) << c.file;
  }
}

// The polish is OcpAdmm's (admm/admm_polish.hpp). At OSQP's tolerances the condensed N = 20 point leaves a row
// slack that is active at the optimum: DenseAdmm's former polish (three passes that only dropped rows, three
// refinement steps) came out with a KKT residual of 2.5e-4 and was rejected (kSolvedInaccurate); the passes that
// add the rows the polished point breaks make it take.
TEST(DenseAdmmPolish, CondensedMpcPolishedAtOsqpTolerances) {
  const auto f = read("data/dense/QUADMPC_N20.txt");
  AdmmSettings s;
  s.polish = true;
  DenseAdmm<DynQp> solver(f.qp.nv(), f.qp.neq(), f.qp.nin(), s);
  auto sol = DynSol::for_problem(f.qp);
  const auto info = solver.solve(f.qp, sol);
  EXPECT_TRUE(solver.polished());
  EXPECT_EQ(info.status, Status::kSolved) << legqp::to_string(info.status);
  EXPECT_LE(legqp::kkt_residual(f.qp, sol).max(), 1e-6);
  EXPECT_NEAR(legqp::objective(f.qp, sol.x) + f.constant, -50.439079575236, 1e-6 * 50.439079575236);
}

// Unscaled duality gap |x'Hx + g'x + SC(y)| of a returned solution and its normaliser max(|x'Hx|, |g'x|, |SC(y)|),
// from the problem as given (SC: the bounds' support function at the multipliers), independent of the solver's.
struct Gap {
  double gap, norm;
};
Gap duality_gap(const DynQp& qp, const DynSol& s) {
  const double xhx = s.x.dot(qp.H * s.x), gx = qp.g.dot(s.x);
  double sc = qp.b.dot(s.y);
  auto side = [&](double lam_u, double u, double lam_l, double l) {
    if (lam_u != 0.0) sc += lam_u * u;  // a multiplier on an absent side would make SC infinite
    if (lam_l != 0.0) sc -= lam_l * l;
  };
  for (int i = 0; i < qp.nin(); ++i) side(s.lam_ug[i], qp.ug[i], s.lam_lg[i], qp.lg[i]);
  for (int j = 0; j < qp.nv(); ++j) side(s.lam_ub[j], qp.ub[j], s.lam_lb[j], qp.lb[j]);
  return {std::abs(xhx + gx + sc), std::max({std::abs(xhx), std::abs(gx), std::abs(sc)})};
}

// check_dualgap (on by default): a point that passes OSQP's residual tests but whose duality gap is above
// eps_abs + eps_rel * norm is not solved. On this random problem at eps 1e-6 the residual tests alone stop at
// iteration 50 with the gap 1.1 times its tolerance (asserted first, so that the test exercises the gap test).
TEST(DenseAdmmTermination, DualityGapAboveToleranceIsNotSolved) {
  std::mt19937 rng(1);
  DynQp qp(20, 3, 10);
  legqp::test::random_qp(qp, rng);
  AdmmSettings s;
  s.eps_abs = s.eps_rel = 1e-6;
  auto tol = [&](const Gap& g) { return s.eps_abs + s.eps_rel * g.norm; };
  auto sol = DynSol::for_problem(qp);

  s.check_dualgap = false;
  DenseAdmm<DynQp> residuals_only(qp.nv(), qp.neq(), qp.nin(), s);
  const auto off = residuals_only.solve(qp, sol);
  ASSERT_TRUE(off.usable()) << legqp::to_string(off.status);
  const Gap g_off = duality_gap(qp, sol);
  ASSERT_GT(g_off.gap, tol(g_off)) << "the residual tests no longer stop early here: pick another problem";

  // The same iterate with the gap test: not solved at that iteration, solved later with the gap within tolerance.
  s.check_dualgap = true;
  s.max_iter = off.iterations;
  DenseAdmm<DynQp> capped(qp.nv(), qp.neq(), qp.nin(), s);
  EXPECT_EQ(capped.solve(qp, sol).status, Status::kMaxIterations);
  s.max_iter = AdmmSettings{}.max_iter;
  DenseAdmm<DynQp> with_gap(qp.nv(), qp.neq(), qp.nin(), s);
  const auto on = with_gap.solve(qp, sol);
  ASSERT_TRUE(on.usable()) << legqp::to_string(on.status);
  EXPECT_GT(on.iterations, off.iterations);
  const Gap g_on = duality_gap(qp, sol);
  EXPECT_LE(g_on.gap, tol(g_on));
}

// The constructed infeasible and unbounded problems every dense solver's tests share, and two of this file.
TEST(DenseAdmmStatus, PrimalInfeasible) {
  DynQp boxed = legqp::test::infeasible_rows_qp();
  boxed.lb.setConstant(-1.0);  // x1 + x2 >= 3 with -1 <= x <= 1
  for (const auto& qp : {legqp::test::infeasible_rows_qp(), legqp::test::infeasible_equalities_qp(), boxed}) {
    DenseAdmm<DynQp> solver(qp.nv(), qp.neq(), qp.nin());
    auto sol = DynSol::for_problem(qp);
    const auto info = solver.solve(qp, sol);
    EXPECT_EQ(info.status, Status::kPrimalInfeasible);
    EXPECT_TRUE(sol.all_finite());
  }
}

TEST(DenseAdmmStatus, DualInfeasible) {
  DynQp q2(2, 0, 1);
  q2.H(0, 0) = 1.0;  // x_1 has neither curvature nor an upper bound
  q2.g << 0.0, -1.0;
  q2.C << 1.0, 0.0;
  q2.lg[0] = -1.0;
  q2.ug[0] = 1.0;
  for (const auto& qp : {legqp::test::unbounded_qp(), q2}) {
    DenseAdmm<DynQp> solver(qp.nv(), qp.neq(), qp.nin());
    auto sol = DynSol::for_problem(qp);
    EXPECT_EQ(solver.solve(qp, sol).status, Status::kDualInfeasible);
  }
}

TEST(DenseAdmmStatus, InvalidAndNonConvex) {
  DynQp qp(2, 0, 0);
  qp.H << 1.0, 0.0, 0.0, -1.0;
  DenseAdmm<DynQp> solver(2, 0, 0);
  auto sol = DynSol::for_problem(qp);
  EXPECT_EQ(solver.solve(qp, sol).status, Status::kNotConvex);
  qp.H(1, 1) = std::nan("");
  EXPECT_EQ(solver.solve(qp, sol).status, Status::kInvalidInput);
  qp.H(1, 1) = 2.0;
  qp.lb[0] = 1.0;
  qp.ub[0] = 0.0;
  EXPECT_EQ(solver.solve(qp, sol).status, Status::kInvalidInput);
  // Wrong runtime sizes are refused too.
  DenseAdmm<DynQp> dyn(3, 0, 0);
  DynQp q2(2, 0, 0);
  q2.H.setIdentity();
  auto s2 = DynSol::for_problem(q2);
  EXPECT_EQ(dyn.solve(q2, s2).status, Status::kInvalidInput);
}

// Random strictly convex QP with equality, inequality and bound rows.
template <class Qp>
void fill_random(Qp& qp, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const int n = qp.nv();
  Eigen::MatrixXd M(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M(i, j) = U(gen);
  qp.H = M.transpose() * M + Eigen::MatrixXd::Identity(n, n);
  for (int j = 0; j < n; ++j) qp.g[j] = 3.0 * U(gen);
  for (int i = 0; i < qp.neq(); ++i) {
    for (int j = 0; j < n; ++j) qp.A(i, j) = U(gen);
    qp.b[i] = 0.2 * U(gen);
  }
  for (int i = 0; i < qp.nin(); ++i) {
    for (int j = 0; j < n; ++j) qp.C(i, j) = U(gen);
    qp.lg[i] = -0.5;
    qp.ug[i] = 0.5;
  }
  qp.lb.setConstant(-0.4);
  qp.ub.setConstant(0.4);
}

TEST(DenseAdmmRandom, FixedAndDynamicSizesReachKkt) {
  using Fixed = legqp::DenseQp<12, 2, 6>;
  Fixed qf;
  fill_random(qf, 7);
  AdmmSettings s;
  s.eps_abs = s.eps_rel = 1e-7;
  s.polish = true;
  DenseAdmm<Fixed> sf(12, 2, 6, s);
  legqp::DenseSolution<12, 2, 6> solf;
  ASSERT_EQ(sf.solve(qf, solf).status, Status::kSolved);
  EXPECT_LE(legqp::kkt_residual(qf, solf).max(), 1e-6);
  DynQp qd(12, 2, 6);
  fill_random(qd, 7);
  DenseAdmm<DynQp> sd(12, 2, 6, s);
  auto sold = DynSol::for_problem(qd);
  ASSERT_EQ(sd.solve(qd, sold).status, Status::kSolved);
  EXPECT_LE((sold.x - solf.x).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(DenseAdmmCache, FactorisationReusedAndWarmStartHelps) {
  using Fixed = legqp::DenseQp<12, 2, 6>;
  Fixed qp;
  fill_random(qp, 11);
  AdmmSettings s;
  s.adaptive_rho = false;
  DenseAdmm<Fixed> solver(12, 2, 6, s);
  legqp::DenseSolution<12, 2, 6> sol;
  auto info = solver.solve(qp, sol);
  ASSERT_TRUE(info.usable());
  EXPECT_EQ(info.factorizations, 1);
  qp.g *= 1.02;
  info = solver.solve(qp, sol, legqp::WarmStart::kPrimalDual);
  EXPECT_EQ(info.factorizations, 0);
  qp.H(0, 0) += 0.5;
  info = solver.solve(qp, sol);
  EXPECT_EQ(info.factorizations, 1);

  // Warm-started sequence against cold starts, default settings.
  DenseAdmm<Fixed> warm(12, 2, 6), cold(12, 2, 6);
  legqp::DenseSolution<12, 2, 6> sw, sc;
  ASSERT_TRUE(warm.solve(qp, sw).usable());
  const auto g0 = qp.g;
  int it_w = 0, it_c = 0;
  for (int i = 1; i <= 6; ++i) {
    qp.g = g0 * (1.0 + 0.01 * i);
    const auto iw = warm.solve(qp, sw, legqp::WarmStart::kPrimalDual);
    const auto ic = cold.solve(qp, sc);
    ASSERT_TRUE(iw.usable() && ic.usable());
    it_w += iw.iterations;
    it_c += ic.iterations;
  }
  EXPECT_LT(it_w, it_c);
}

TEST(DenseAdmmAllocation, RepeatedSolvesDoNotAllocate) {
  using Fixed = legqp::DenseQp<12, 2, 6>;
  Fixed qf;
  fill_random(qf, 3);
  DynQp qd(12, 2, 6);
  fill_random(qd, 3);
  DenseAdmm<Fixed> sf;
  DenseAdmm<DynQp> sd(12, 2, 6);
  legqp::DenseSolution<12, 2, 6> solf;
  auto sold = DynSol::for_problem(qd);
  int solved = 0;
  {
    legqp::test::AllocationWindow window;
    for (int i = 0; i < 3; ++i) {
      sf.settings().polish = sd.settings().polish = (i == 1);
      solved += sf.solve(qf, solf).usable() + sf.solve(qf, solf, legqp::WarmStart::kPrimalDual).usable();
      solved += sd.solve(qd, sold).usable() + sd.solve(qd, sold, legqp::WarmStart::kPrimalDual).usable();
      qd.H(0, 0) += 0.1;  // a matrix change: setup and factorisation inside solve()
      qf.H(0, 0) += 0.1;
    }
    EXPECT_EQ(window.count(), 0u);
  }
  EXPECT_EQ(solved, 12);
}

}  // namespace

// Caller mistakes (tests/support/wrong_sizes.hpp).
TEST(DenseAdmmBadInput, WrongSizesAreInvalidInput) { legqp::test::expect_wrong_sizes_refused<DenseAdmm<DynQp>>(); }
