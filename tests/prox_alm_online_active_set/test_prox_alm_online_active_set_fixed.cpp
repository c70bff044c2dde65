// ProxAlm and OnlineActiveSet at one fixed size (stack storage): concept, known-optimum agreement and zero heap
// allocation per solve. The other checks run on the runtime-sized type (test_prox_alm_online_active_set_dynamic.cpp).
#include <gtest/gtest.h>

#include <random>

#include "alloc_counter.hpp"
#include "legqp/solvers/dense/online_active_set.hpp"
#include "legqp/solvers/dense/prox_alm.hpp"
#include "random_dense_qp.hpp"
#include "support.hpp"

namespace {
using legqp::Status;
constexpr int kN = 30, kMe = 6, kMi = 20;
using Qp = legqp::DenseQp<kN, kMe, kMi>;
using Sol = legqp::DenseSolution<kN, kMe, kMi>;
using OasSettings = legqp::OnlineActiveSetSettings;

static_assert(legqp::QpSolver<legqp::ProxAlm<Qp>>);
static_assert(legqp::QpSolver<legqp::OnlineActiveSet<Qp>>);

TEST(AlmOasFixed, KnownOptimumAndNoAllocation) {
  std::mt19937 rng(9);
  Qp qp;
  Sol sol;
  Eigen::VectorXd xstar;
  legqp::ProxAlm<Qp> alm(kN, kMe, kMi, legqp::test::tight_alm(1e-10));
  legqp::OnlineActiveSet<Qp> oas;
  legqp::OnlineActiveSet<Qp> oas_mpc(kN, kMe, kMi, OasSettings::mpc());
  for (int t = 0; t < 5; ++t) {
    SCOPED_TRACE(t);
    legqp::test::random_qp_with_optimum(qp, xstar, rng);
    const double tol = legqp::test::kKnownOptimumTol;
    ASSERT_EQ(alm.solve(qp, sol).status, Status::kSolved);
    EXPECT_LE(legqp::test::optimum_error(sol.x, xstar), tol);
    ASSERT_EQ(oas.solve(qp, sol).status, Status::kSolved);
    EXPECT_LE(legqp::test::optimum_error(sol.x, xstar), tol);
    ASSERT_EQ(oas_mpc.solve(qp, sol).status, Status::kSolved);
    EXPECT_LE(legqp::test::optimum_error(sol.x, xstar), tol);
  }
  legqp::test::random_qp(qp, rng);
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
}  // namespace
