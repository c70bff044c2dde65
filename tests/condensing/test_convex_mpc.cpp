// ConvexMpc<N, Np, Solver>: the same MPC cycle through the sparse, partially condensed and dense paths gives the
// same optimum, a KKT point of the sparse problem, consistent accessors, a vector-only path equal to the full one,
// and no heap allocation per cycle; CondensedSolver, the cycle ConvexMpc runs, alone. (The refusal of a wrong
// solver is the compile-fail test in extra.cmake.)
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <type_traits>

#include "../mpc/mpc_test_inputs.hpp"
#include "alloc_counter.hpp"
#include "legqp/mpc/convex_mpc.hpp"
#include "legqp/solvers/dense/dual_active_set.hpp"
#include "legqp/solvers/ocp/riccati_ipm.hpp"
#include "reference_checks.hpp"

namespace {

using legqp::ConvexMpc;
using legqp::DualActiveSet;
using legqp::RiccatiIpm;

template <class Mpc>
std::unique_ptr<Mpc> make_mpc() {
  if constexpr (Mpc::is_dense) {
    return std::make_unique<Mpc>();
  } else {
    return std::make_unique<Mpc>(legqp::SrbdParams{}, legqp::MpcWeights::move(),
                                 legqp::IpmSettings::for_mode(legqp::IpmMode::kBalance));
  }
}

template <class Mpc>
void check_cycle(const legqp::MpcInput<10>& in, double f_sparse, const legqp::Vec<12>& u0_sparse) {
  SCOPED_TRACE(testing::Message() << "Np=" << Mpc::num_blocks);
  auto mpc = make_mpc<Mpc>();
  const legqp::SolveInfo info = mpc->solve(in);
  ASSERT_EQ(info.status, legqp::Status::kSolved);
  const double f = mpc->objective();
  EXPECT_NEAR(f, f_sparse, 1e-8 * std::abs(f_sparse));
  const auto res = legqp::kkt_residual(mpc->problem(), mpc->solution());
  EXPECT_LE(res.max(), 1e-8);
  // The contract is judged on the sparse problem the user posed: res_* are its KKT residuals.
  EXPECT_EQ(info.res_stat, res.stat);
  EXPECT_EQ(info.res_eq, res.eq);
  EXPECT_EQ(info.res_ineq, res.ineq);
  EXPECT_EQ(info.res_comp, res.comp);
  EXPECT_TRUE(mpc->solver().kkt_tolerance().admits(res));
  EXPECT_LT((mpc->first_forces() - u0_sparse).template lpNorm<Eigen::Infinity>(), 1e-4);
  EXPECT_EQ(mpc->first_forces(), mpc->solution().template stage<0>().u);
  EXPECT_EQ(mpc->predicted_state(10), mpc->solution().stages.terminal().x);
  EXPECT_EQ(mpc->predicted_state(3), mpc->solution().template stage<3>().x);
  EXPECT_EQ(mpc->predicted_forces(9), mpc->solution().template stage<9>().u);
  EXPECT_GE(mpc->condense_us(), 0.0);
  EXPECT_GE(mpc->expand_us(), 0.0);

  // A new state only: the vector-only cycle equals a full cycle of a fresh controller.
  legqp::MpcInput<10> moved = in;
  moved.x0[9] += 0.05;
  moved.x0[3] -= 0.01;
  ASSERT_EQ(mpc->solve_vectors_only(moved).status, legqp::Status::kSolved);
  auto fresh = make_mpc<Mpc>();
  ASSERT_EQ(fresh->solve(moved).status, legqp::Status::kSolved);
  EXPECT_NEAR(mpc->objective(), fresh->objective(), 1e-10 * std::abs(fresh->objective()));
  EXPECT_LT((mpc->first_forces() - fresh->first_forces()).template lpNorm<Eigen::Infinity>(), 1e-8);

  // No heap allocation per cycle (build + condense + solve + expand).
  legqp::test::AllocationWindow w;
  for (int rep = 0; rep < 3; ++rep) {
    (void)mpc->solve(in);
    (void)mpc->solve_vectors_only(moved);
  }
  EXPECT_EQ(w.count(), 0u);
}

TEST(ConvexMpc, SparsePartialAndDensePathsAgree) {
  const auto in = legqp::test::random_trot_input<10>(7, 0.03);
  auto sparse = make_mpc<ConvexMpc<10, 10, RiccatiIpm>>();
  ASSERT_EQ(sparse->solve(in).status, legqp::Status::kSolved);
  const double f = sparse->objective();
  const legqp::Vec<12> u0 = sparse->first_forces();
  static_assert(std::is_same_v<ConvexMpc<10, 10, RiccatiIpm>::CondensedQp, legqp::OcpQp<legqp::MpcLayout<10>>>);
  static_assert(std::is_same_v<ConvexMpc<10, 0, DualActiveSet>::CondensedQp, legqp::DenseQp<120, 0, 160>>);
  check_cycle<ConvexMpc<10, 10, RiccatiIpm>>(in, f, u0);
  check_cycle<ConvexMpc<10, 4, RiccatiIpm>>(in, f, u0);
  check_cycle<ConvexMpc<10, 0, DualActiveSet>>(in, f, u0);
}

// CondensedSolver is the cycle ConvexMpc runs (the same type, no second instantiation): on the problem the
// controller built it gives the controller's solution bit for bit; the matrix part is recondensed only when
// declared, and a stale condensing is caught by the status contract on the original problem, never reported
// solved; repeated solves do not allocate.
TEST(CondensedSolver, IsTheCycleOfConvexMpcAndRecondensesWhatIsDeclared) {
  using Mpc = ConvexMpc<10, 4, RiccatiIpm>;
  using Core = legqp::CondensedSolver<Mpc::Problem, 4, RiccatiIpm>;
  static_assert(std::is_same_v<Mpc::Core, Core>);
  static_assert(std::is_same_v<legqp::CondensedSolver<Mpc::Problem, 0, DualActiveSet>::CondensedQp,
                               legqp::DenseQp<120, 0, 160>>);
  const auto settings = legqp::IpmSettings::for_mode(legqp::IpmMode::kBalance);
  const auto in = legqp::test::random_trot_input<10>(7, 0.03);
  auto mpc = make_mpc<Mpc>();
  ASSERT_EQ(mpc->solve(in).status, legqp::Status::kSolved);

  auto core = std::make_unique<Core>(settings);
  auto sol = std::make_unique<Mpc::ProblemSolution>();
  const legqp::SolveInfo info = core->solve(mpc->problem(), *sol);
  ASSERT_EQ(info.status, legqp::Status::kSolved);
  EXPECT_EQ(info.res_stat, legqp::kkt_residual(mpc->problem(), *sol).stat);
  EXPECT_EQ(sol->template stage<0>().u, mpc->first_forces());
  EXPECT_EQ(sol->stages.terminal().x, mpc->solution().stages.terminal().x);
  EXPECT_EQ(sol->template stage<5>().pi, mpc->solution().template stage<5>().pi);

  // New dynamics (B_1 scaled): declared as matrices, the result is that of a fresh facade.
  auto moved = std::make_unique<Mpc::Problem>(mpc->problem());
  moved->template stage<1>().B *= 1.1;
  auto fresh = std::make_unique<Core>(settings);
  auto fresh_sol = std::make_unique<Mpc::ProblemSolution>();
  ASSERT_EQ(fresh->solve(*moved, *fresh_sol).status, legqp::Status::kSolved);
  auto stale_sol = std::make_unique<Mpc::ProblemSolution>();
  const legqp::SolveInfo stale =
      core->solve(*moved, *stale_sol, legqp::WarmStart::kNone, legqp::ProblemChange{false, false, true});
  EXPECT_NE(stale.status, legqp::Status::kSolved);  // condensed with the old B: not a KKT point of *moved
  EXPECT_GT(legqp::kkt_residual(*moved, *stale_sol).eq, 1e-6);
  ASSERT_EQ(core->solve(*moved, *sol, legqp::WarmStart::kNone, legqp::ProblemChange{false, true, true}).status,
            legqp::Status::kSolved);
  EXPECT_LT((sol->template stage<0>().u - fresh_sol->template stage<0>().u).lpNorm<Eigen::Infinity>(), 1e-10);

  legqp::test::AllocationWindow w;
  for (int rep = 0; rep < 3; ++rep) {
    (void)core->solve(*moved, *sol);
    (void)core->solve(*moved, *sol, legqp::WarmStart::kPrimalDual, legqp::ProblemChange{false, false, true});
  }
  EXPECT_EQ(w.count(), 0u);
}

}  // namespace

// The N = 10 reference problem fully condensed (reference_checks.hpp): here because this TU already instantiates
// DualActiveSet on DenseQp<120, 0, 160>, the dense QP of both the MPC and the file layout at N = 10.

namespace {
TEST(CondensingReference, N10DenseReachesHpipmObjective) {
  legqp::test::ref::Reference<10> ref("data/ocp/qp_N10.json");
  static_assert(std::is_same_v<legqp::FullCondensing<legqp::io::MpcFileLayout<10>>::Target, legqp::DenseQp<120, 0, 160>>);
  legqp::test::ref::check_dense<10>(ref);
}
}  // namespace

// The stage-wise solvers inside ConvexMpc at N = 10 (convex_mpc_pairs.hpp), in this TU because it already
// instantiates ConvexMpc<10, 10, RiccatiIpm> (the pairs' reference) and <10, 4, RiccatiIpm>: compiled once for
// both. The dense solvers on the condensed QP DenseQp<120, 0, 160> (no equality rows: DenseIpm, ProxAlm and
// OnlineActiveSet once failed to compile there, on the zero-size fixed Eigen blocks of A) are the registry's
// --np 0 runs, checked on the reference problem by tests/tools/test_registry_condensing.cpp.
#include "convex_mpc_pairs.hpp"

static_assert(legqp::test::pairs::kPartialNp<10> == 4, "the partial level check_cycle runs above");

LEGQP_CONVEX_MPC_OCP_PAIR_TESTS(10)
