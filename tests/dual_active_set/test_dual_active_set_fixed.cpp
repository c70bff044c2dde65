// DualActiveSet and GoldfarbIdnani at one fixed size (stack storage): concept, known-optimum agreement, warm start
// and zero heap allocation per solve. The other checks run on the runtime-sized type
// (test_dual_active_set_dynamic.cpp).
#include <gtest/gtest.h>

#include <random>

#include "alloc_counter.hpp"
#include "legqp/solvers/dense/dual_active_set.hpp"
#include "legqp/solvers/dense/goldfarb_idnani.hpp"
#include "random_dense_qp.hpp"

namespace {

using legqp::Status;
constexpr int kN = 30, kMe = 6, kMi = 40;
using Qp = legqp::DenseQp<kN, kMe, kMi>;
using Sol = legqp::DenseSolution<kN, kMe, kMi>;
using Das = legqp::DualActiveSet<Qp>;
using Gi = legqp::GoldfarbIdnani<Qp>;

static_assert(legqp::QpSolver<Das>);
static_assert(legqp::QpSolver<Gi>);
// Fixed sizes stay fixed: no heap storage in a WBC-sized problem's solver.
static_assert(legqp::DualActiveSet<legqp::DenseQp<30, 18, 20>>::kCap == 31);

TEST(DasGiFixed, KnownOptimumAndNoAllocation) {
  std::mt19937 rng(5u);
  Qp qp;
  Sol s1, s2;
  Eigen::VectorXd xstar;
  legqp::DualActiveSetSettings dset;
  dset.primal_tol = 1e-10;
  Das das(kN, kMe, kMi, dset);
  Gi gi;
  for (int t = 0; t < 5; ++t) {
    SCOPED_TRACE(t);
    legqp::test::random_qp_with_optimum(qp, xstar, rng);
    ASSERT_EQ(das.solve(qp, s1).status, Status::kSolved);
    ASSERT_EQ(gi.solve(qp, s2).status, Status::kSolved);
    EXPECT_LE(legqp::test::optimum_error(s1.x, xstar), legqp::test::kKnownOptimumTol);
    EXPECT_LE(legqp::test::optimum_error(s2.x, xstar), legqp::test::kKnownOptimumTol);
  }
  legqp::test::random_qp(qp, rng, true, 0.2);
  for (bool reuse : {false, true}) {
    das.settings().reuse_matrices = gi.settings().reuse_matrices = reuse;
    ASSERT_EQ(das.solve(qp, s1).status, Status::kSolved);
    ASSERT_EQ(gi.solve(qp, s2).status, Status::kSolved);
    int solved = 0;
    legqp::test::AllocationWindow w;
    for (int k = 0; k < 5; ++k) {
      solved += das.solve(qp, s1).ok() + das.solve(qp, s1, legqp::WarmStart::kPrimalDual).ok();
      solved += gi.solve(qp, s2).ok() + gi.solve(qp, s2, legqp::WarmStart::kPrimalDual).ok();
    }
    EXPECT_EQ(w.count(), 0u);
    EXPECT_EQ(solved, 20);
  }
}

}  // namespace
