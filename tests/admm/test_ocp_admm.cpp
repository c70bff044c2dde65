// OcpAdmm on the reference MPC problems, on constructed infeasible problems, and its caching promises.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "alloc_counter.hpp"
#include "io/ocp_json.hpp"
#include "legqp/qp/kkt.hpp"
#include "legqp/solvers/ocp/ocp_admm.hpp"
#include "random_ocp.hpp"
#include "test_paths.hpp"

namespace {

using legqp::AdmmSettings;
using legqp::OcpAdmm;
using legqp::Status;

template <int N>
using FileQp = legqp::OcpQp<legqp::io::MpcFileLayout<N>>;

static_assert(legqp::QpSolver<OcpAdmm<FileQp<10>>>);
static_assert(legqp::solver_traits<OcpAdmm>::accepts_ocp && !legqp::solver_traits<OcpAdmm>::accepts_dense);

template <int N>
std::unique_ptr<FileQp<N>> load(const std::string& file) {
  legqp::io::json doc;
  std::string err;
  auto qp = std::make_unique<FileQp<N>>();
  EXPECT_TRUE(legqp::io::read_json_file(legqp::test::shared_path(file), doc, err)) << err;
  EXPECT_TRUE(legqp::io::load_ocp_qp(doc, *qp, err)) << err;
  return qp;
}

template <int N>
void check_reference(const std::string& file, double obj_ref) {
  using L = legqp::io::MpcFileLayout<N>;
  auto qp = load<N>(file);
  auto solver = std::make_unique<OcpAdmm<FileQp<N>>>();
  auto sol = std::make_unique<legqp::OcpSolution<L>>();
  // OSQP's defaults.
  auto info = solver->solve(*qp, *sol);
  ASSERT_TRUE(info.usable()) << legqp::to_string(info.status);
  EXPECT_NEAR(legqp::objective(*qp, *sol), obj_ref, 1e-3 * std::abs(obj_ref));
  // Tight, with polishing.
  solver->settings().eps_abs = solver->settings().eps_rel = 1e-6;
  solver->settings().polish = true;
  info = solver->solve(*qp, *sol);
  ASSERT_EQ(info.status, Status::kSolved) << legqp::to_string(info.status);
  const auto res = legqp::kkt_residual(*qp, *sol);
  EXPECT_NEAR(legqp::objective(*qp, *sol), obj_ref, 1e-6 * std::abs(obj_ref));
  EXPECT_LE(res.max(), 1e-6) << "stat " << res.stat << " eq " << res.eq << " ineq " << res.ineq << " comp "
                             << res.comp << " polished " << solver->polished() << " it " << info.iterations;
  // The polish must take (its proximal term is centred on the ADMM point, not on 0).
  EXPECT_TRUE(solver->polished());
}

}  // namespace

TEST(OcpAdmmReference, N10) { check_reference<10>("data/ocp/qp_N10.json", -23.981824798233); }
TEST(OcpAdmmReference, N20) { check_reference<20>("data/ocp/qp_N20.json", -50.439079575236); }

namespace {

// A random stage-wise QP with x_0 given, boxes on u and x and one general row per stage.
using SmallLayout = legqp::UniformOcpLayout<6, 3, 3, 2, 2, 1, 3>;
using SmallQp = legqp::OcpQp<SmallLayout>;
using SmallSol = legqp::OcpSolution<SmallLayout>;

// x_0 = 0.5 U, A near the identity, Q = M'M + I, R = I/2, boxes and rows that leave the problem feasible
// (RandomOcpOptions::admm).
SmallQp random_small_qp(unsigned seed) {
  SmallQp qp;
  legqp::test::random_ocp(qp, seed, legqp::test::RandomOcpOptions::admm(0.5, 0.05, 1.0));
  return qp;
}

}  // namespace

TEST(OcpAdmmSmall, GivenInitialStateBoxesAndGeneralRowsReachKkt) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const SmallQp qp = random_small_qp(seed);
    AdmmSettings s;
    s.eps_abs = s.eps_rel = 1e-7;
    s.polish = true;
    OcpAdmm<SmallQp> solver(s);
    SmallSol sol;
    const auto info = solver.solve(qp, sol);
    ASSERT_EQ(info.status, Status::kSolved) << seed;
    EXPECT_EQ(sol.stage<0>().x, qp.x0);
    const auto res = legqp::kkt_residual(qp, sol);
    EXPECT_LE(res.max(), 1e-6) << "seed " << seed << " stat " << res.stat << " eq " << res.eq << " ineq "
                               << res.ineq << " comp " << res.comp;
    // Some bound must be active, or the problem would not test the splitting.
    double lam = 0.0;
    legqp::for_each_stage([&](int, const auto& ss) { lam += ss.lam_ubu.sum() + ss.lam_lbu.sum() + ss.lam_ubx.sum(); },
                          sol.stages);
    EXPECT_GT(lam, 1e-3);
  }
}

TEST(OcpAdmmSmall, DetectsPrimalInfeasibility) {
  SmallQp qp = random_small_qp(4);
  // The last state must lie far outside what |u| <= 0.3 can reach in 6 steps.
  qp.stages.terminal().lbx.setConstant(50.0);
  qp.stages.terminal().ubx.setConstant(60.0);
  OcpAdmm<SmallQp> solver;
  SmallSol sol;
  const auto info = solver.solve(qp, sol);
  EXPECT_EQ(info.status, Status::kPrimalInfeasible);
  EXPECT_TRUE(sol.all_finite());
}

TEST(OcpAdmmSmall, DetectsDualInfeasibility) {
  // Linear cost on free inputs and states: unbounded below.
  using L = legqp::UniformOcpLayout<4, 2, 2, 1, 0, 0>;
  legqp::OcpQp<L> qp;
  legqp::for_each_stage(
      [](int, auto& st) {
        using St = std::remove_reference_t<decltype(st)>;
        if constexpr (St::nx_next > 0) {
          st.A.setIdentity();
          st.B(1, 0) = 1.0;
        }
        st.r.setConstant(1.0);
      },
      qp.stages);
  OcpAdmm<legqp::OcpQp<L>> solver;
  legqp::OcpSolution<L> sol;
  const auto info = solver.solve(qp, sol);
  EXPECT_EQ(info.status, Status::kDualInfeasible);
}

TEST(OcpAdmmSmall, InvalidAndNonConvexInputs) {
  SmallQp qp = random_small_qp(5);
  OcpAdmm<SmallQp> solver;
  SmallSol sol;
  SmallQp bad = qp;
  bad.stage<2>().q[0] = std::nan("");
  EXPECT_EQ(solver.solve(bad, sol).status, Status::kInvalidInput);
  bad = qp;
  bad.stage<3>().Q(1, 1) = -5.0;
  EXPECT_EQ(solver.solve(bad, sol).status, Status::kNotConvex);
  AdmmSettings s;
  s.alpha = 2.5;
  OcpAdmm<SmallQp> bad_settings(s);
  EXPECT_EQ(bad_settings.solve(qp, sol).status, Status::kInvalidInput);
  // The solver recovers on valid data.
  EXPECT_TRUE(solver.solve(qp, sol).usable());
}

namespace {

// Stages over the fixed-size limit (80 inputs: R has 6400 coefficients, D 90 x 80): the heap-block workspace.
using LargeLayout = legqp::UniformOcpLayout<3, 0, 6, 80, 80, 90, 2>;
using LargeQp = legqp::OcpQp<LargeLayout>;
using LargeSol = legqp::OcpSolution<LargeLayout>;
static_assert(!legqp::kFitsFixed<80, 80> && !legqp::kFitsFixed<90, 80>);

std::unique_ptr<LargeQp> random_large_qp(unsigned seed) {
  auto qp = std::make_unique<LargeQp>();
  legqp::test::random_ocp(*qp, seed, legqp::test::RandomOcpOptions::admm(0.2, 0.3, 0.3));
  return qp;
}

}  // namespace

TEST(OcpAdmmLarge, BlocksOverTheFixedSizeLimitReachKktWithoutAllocating) {
  auto qp = random_large_qp(7);
  AdmmSettings s;
  s.eps_abs = s.eps_rel = 1e-7;
  s.polish = true;
  auto solver = std::make_unique<OcpAdmm<LargeQp>>(s);
  auto sol = std::make_unique<LargeSol>();
  const auto info = solver->solve(*qp, *sol);
  ASSERT_EQ(info.status, Status::kSolved) << legqp::to_string(info.status);
  const auto res = legqp::kkt_residual(*qp, *sol);
  EXPECT_LE(res.max(), 1e-6) << "stat " << res.stat << " eq " << res.eq << " ineq " << res.ineq << " comp "
                             << res.comp << " polished " << solver->polished();
  double lam = 0.0;
  legqp::for_each_stage([&](int, const auto& ss) { lam += ss.lam_ubu.sum() + ss.lam_lbu.sum() + ss.lam_ug.sum(); },
                        sol->stages);
  EXPECT_GT(lam, 1e-3);  // bounds and general rows are active: the splitting is exercised
  // Repeated solves (cold, warm, and after a matrix change: setup and refactorisation) allocate nothing.
  auto qp2 = std::make_unique<LargeQp>(*qp);
  qp2->stage<1>().R(3, 3) *= 1.5;
  int solved = 0;
  {
    legqp::test::AllocationWindow window;
    for (int i = 0; i < 2; ++i) {
      solved += solver->solve(*qp, *sol).usable();
      solved += solver->solve(*qp, *sol, legqp::WarmStart::kPrimalDual).usable();
      solved += solver->solve(*qp2, *sol).usable();
    }
    EXPECT_EQ(window.count(), 0u);
  }
  EXPECT_EQ(solved, 6);
  // The convexity test on a heap block (the in-place Cholesky of H + tol I).
  qp2->stage<1>().R(5, 5) = -1.0;
  EXPECT_EQ(solver->solve(*qp2, *sol).status, Status::kNotConvex);
  EXPECT_EQ(solver->solve(*qp, *sol).status, Status::kSolved);
}

TEST(OcpAdmmCache, FactorisationReusedWhenOnlyVectorsChange) {
  auto qp = load<10>("data/ocp/qp_N10.json");
  using L = legqp::io::MpcFileLayout<10>;
  AdmmSettings s;
  s.adaptive_rho = false;  // rho fixed: any refactorisation would come from the data
  // At the fixed rho 0.1 the duality-gap test needs more than max_iter (the residual tests alone stop at 1000 with
  // the objective 7 % off); this test is about the cache, so it stops on the residuals.
  s.check_dualgap = false;
  auto solver = std::make_unique<OcpAdmm<FileQp<10>>>(s);
  auto sol = std::make_unique<legqp::OcpSolution<L>>();
  auto info = solver->solve(*qp, *sol);
  ASSERT_TRUE(info.usable());
  EXPECT_EQ(info.factorizations, 1);
  // New initial state (it enters b_0), new gradient: same matrices.
  qp->stage<0>().b *= 1.01;
  qp->stage<3>().q[2] += 0.1;
  info = solver->solve(*qp, *sol, legqp::WarmStart::kPrimalDual);
  ASSERT_TRUE(info.usable());
  EXPECT_EQ(info.factorizations, 0);
  info = solver->solve(*qp, *sol);
  EXPECT_EQ(info.factorizations, 0);
  // A matrix change forces one.
  qp->stage<4>().Q(0, 0) *= 2.0;
  info = solver->solve(*qp, *sol);
  ASSERT_TRUE(info.usable());
  EXPECT_EQ(info.factorizations, 1);
  // So does a row turning into an equality (its rho changes).
  qp->stage<5>().lg[0] = qp->stage<5>().ug[0] = -1.0;
  info = solver->solve(*qp, *sol);
  EXPECT_EQ(info.factorizations, 1);
}

TEST(OcpAdmmWarmStart, SequenceNeedsFewerIterationsThanColdStarts) {
  auto qp = load<10>("data/ocp/qp_N10.json");
  using L = legqp::io::MpcFileLayout<10>;
  const auto b0 = qp->stage<0>().b;
  auto warm = std::make_unique<OcpAdmm<FileQp<10>>>();
  auto cold = std::make_unique<OcpAdmm<FileQp<10>>>();
  auto sw = std::make_unique<legqp::OcpSolution<L>>();
  auto sc = std::make_unique<legqp::OcpSolution<L>>();
  ASSERT_TRUE(warm->solve(*qp, *sw).usable());
  int it_warm = 0, it_cold = 0;
  for (int i = 1; i <= 6; ++i) {
    qp->stage<0>().b = b0 * (1.0 + 0.01 * ((i % 2) ? i : -i));
    const auto iw = warm->solve(*qp, *sw, legqp::WarmStart::kPrimalDual);
    const auto ic = cold->solve(*qp, *sc);
    ASSERT_TRUE(iw.usable());
    ASSERT_TRUE(ic.usable());
    it_warm += iw.iterations;
    it_cold += ic.iterations;
  }
  EXPECT_LT(it_warm, it_cold);
}

TEST(OcpAdmmAllocation, RepeatedSolvesDoNotAllocate) {
  auto qp = load<10>("data/ocp/qp_N10.json");
  using L = legqp::io::MpcFileLayout<10>;
  auto solver = std::make_unique<OcpAdmm<FileQp<10>>>();
  auto sol = std::make_unique<legqp::OcpSolution<L>>();
  auto qp2 = std::make_unique<FileQp<10>>(*qp);
  qp2->stage<2>().Q(0, 0) *= 1.5;
  int solved = 0;
  {
    legqp::test::AllocationWindow window;
    for (int i = 0; i < 3; ++i) {
      solved += solver->solve(*qp, *sol).usable();
      solved += solver->solve(*qp, *sol, legqp::WarmStart::kPrimalDual).usable();
      solver->settings().polish = (i == 1);
      solved += solver->solve(*qp2, *sol).usable();  // new matrices: setup and refactorisation inside solve()
    }
    EXPECT_EQ(window.count(), 0u);
  }
  EXPECT_EQ(solved, 9);
}
