// ConvexMpc<10, 0, S> for the dense solvers whose condensed QP, DenseQp<120, 0, 160>, has no equality rows
// (DenseIpm, ProxAlm, OnlineActiveSet): they once failed to compile there, on the zero-size fixed Eigen blocks of
// A (0 x 120). Each solves a standing and a trotting cycle with its default settings; the expanded solution must
// be a KKT point of the sparse problem to what those settings promise, and its first forces must match the sparse
// RiccatiIpm (balance mode) to what that accuracy allows. N = 10 only: every instantiation here is a 120-variable
// dense solver, and the two-core CI budget pays for each.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "../mpc/mpc_test_inputs.hpp"
#include "alloc_counter.hpp"
#include "legqp/mpc/convex_mpc.hpp"
#include "legqp/solvers/dense/dense_ipm.hpp"
#include "legqp/solvers/dense/online_active_set.hpp"
#include "legqp/solvers/dense/prox_alm.hpp"
#include "legqp/solvers/ocp/riccati_ipm.hpp"

namespace {

using legqp::ConvexMpc;
constexpr int kN = 10;

static_assert(ConvexMpc<kN, 0, legqp::DenseIpm>::CondensedQp::kNeq == 0, "the dense MPC QP has no equality rows");

// Standing on four feet under the shoulders, the body off its reference and pushed sideways.
legqp::MpcInput<kN> standing_input() {
  legqp::MpcInput<kN> in;
  const legqp::Vec<3> shoulder[4] = {{0.167, 0.1738, 0.0}, {0.167, -0.1738, 0.0}, {-0.197, 0.1738, 0.0},
                                     {-0.197, -0.1738, 0.0}};
  for (auto& xr : in.xref) {
    xr.setZero();
    xr[5] = 0.3;
    xr[12] = 9.8067;
  }
  for (std::size_t k = 0; k < static_cast<std::size_t>(kN); ++k) {
    in.contact[k] = {true, true, true, true};
    for (std::size_t i = 0; i < 4; ++i)
      in.p_foot[k][i] = in.xref[k].segment<3>(3) + shoulder[i] + legqp::Vec<3>(0.0, 0.0, -0.3);
  }
  in.x0 = in.xref[0];
  in.x0[0] = 0.03;    // roll
  in.x0[1] = -0.02;   // pitch
  in.x0[5] = 0.285;   // z
  in.x0[9] = 0.05;    // v_x
  in.x0[10] = 0.8;    // v_y: a sideways push, which the friction pyramids limit
  in.x0[11] = -0.04;  // v_z
  return in;
}

struct Case {
  const char* name;
  legqp::MpcInput<kN> in;
  legqp::MpcWeights weights;
};

Case standing() { return {"standing", standing_input(), legqp::MpcWeights::stand()}; }
Case trotting() {
  Case c{"trotting", legqp::test::random_trot_input<kN>(7), legqp::MpcWeights::move()};
  c.in.x0[10] += 0.6;  // pushed sideways too: two feet in stance cannot take that inside their pyramids
  return c;
}

// First forces of the sparse reference: RiccatiIpm in balance mode (iterative refinement, tol_stat 1e-6).
legqp::Vec<12> reference_forces(const Case& c) {
  auto ref = std::make_unique<ConvexMpc<kN, kN, legqp::RiccatiIpm>>(
      legqp::SrbdParams{}, c.weights, legqp::IpmSettings::for_mode(legqp::IpmMode::kBalance));
  EXPECT_EQ(ref->solve(c.in).status, legqp::Status::kSolved);
  const double kkt = legqp::kkt_residual(ref->problem(), ref->solution()).max();
  std::printf("[ measured ] RiccatiIpm      %-8s reference  KKT %.2e\n", c.name, kkt);
  EXPECT_LE(kkt, 1e-6);
  return ref->first_forces();
}

// Friction-pyramid sides of the condensed QP with a multiplier > 1e-8 at the solution (the solvers differ on the
// weakly active ones, e.g. rows of swing feet, whose forces lb = ub = 0 fixes). The cases must make some bind.
template <class Mpc>
int active_rows(const Mpc& mpc) {
  const auto& sol = mpc.condensed_solution();
  int n = 0;
  for (Eigen::Index i = 0; i < sol.lam_lg.size(); ++i) n += (sol.lam_lg[i] > 1e-8) + (sol.lam_ug[i] > 1e-8);
  return n;
}

// Solves the case with ConvexMpc<N, 0, Solver> and the given settings; checks status, the KKT residual of the
// expanded solution on the sparse problem, the first forces against the reference and no allocation per cycle.
template <template <class> class Solver>
void check_dense(const char* solver, const Case& c, const typename ConvexMpc<kN, 0, Solver>::Settings& settings,
                 double kkt_tol, double force_tol) {
  SCOPED_TRACE(testing::Message() << solver << ", " << c.name);
  const legqp::Vec<12> u_ref = reference_forces(c);
  auto mpc = std::make_unique<ConvexMpc<kN, 0, Solver>>(legqp::SrbdParams{}, c.weights, settings);
  const legqp::SolveInfo info = mpc->solve(c.in);
  ASSERT_EQ(info.status, legqp::Status::kSolved);
  const legqp::KktResidual res = legqp::kkt_residual(mpc->problem(), mpc->solution());
  const double du = (mpc->first_forces() - u_ref).template lpNorm<Eigen::Infinity>();
  const int active = active_rows(*mpc);
  std::printf("[ measured ] %-15s %-8s iterations %3d  rows with lam > 1e-8: %2d"
              "  KKT stat %.2e eq %.2e ineq %.2e comp %.2e  |du0| %.2e N  (|u0| %.1f N)\n",
              solver, c.name, info.iterations, active, res.stat, res.eq, res.ineq, res.comp, du,
              u_ref.lpNorm<Eigen::Infinity>());
  EXPECT_GT(active, 0);
  EXPECT_LE(res.max(), kkt_tol);
  EXPECT_LE(du, force_tol);

  legqp::test::AllocationWindow w;
  (void)mpc->solve(c.in);
  EXPECT_EQ(w.count(), 0u);
}

// Force tolerances: the reference meets tol_stat = 1e-6 itself, and along the forces the curvature can be as low
// as R = 1e-5 I, so what a 1e-6 solver guarantees is loose; the first forces (~100 N) of two such solvers agree to
// 1e-4 N (as DualActiveSet's in test_convex_mpc.cpp), a 1e-5 solver (ProxAlm) to ten times that.

// DenseIpm, ConvexMpc's default IpmSettings{} (= the solver's own default, HPIPM speed mode): converged means
// stationarity <= tol_stat = 1e-6 and the equality, inequality and complementarity residuals <= 1e-8 (max norms).
// The expansion makes the dynamics rows exact and keeps the stationarity of the forces, so the sparse problem's
// KKT residual is the dense one's: 1e-6.
TEST(ConvexMpcDense, DenseIpm) {
  for (const Case& c : {standing(), trotting()})
    check_dense<legqp::DenseIpm>("DenseIpm", c, legqp::IpmSettings{}, 1e-6, 1e-4);
}

// ProxAlm, defaults (ProxQP's): it stops when the primal and dual residuals are <= eps_abs = 1e-5 (eps_rel = 0),
// so 1e-5 is what it promises, not 1e-6.
TEST(ConvexMpcDense, ProxAlm) {
  for (const Case& c : {standing(), trotting()})
    check_dense<legqp::ProxAlm>("ProxAlm", c, legqp::ProxAlmSettings{}, 1e-5, 1e-3);
}

// OnlineActiveSet, defaults (qpOASES's; they take these problems: H = B'QB + 1e-5 I is positive definite, so the
// semidefinite handling of OnlineActiveSetSettings::mpc() is not needed). Its solution solves the KKT system of
// the final working set directly, so the residuals are rounding errors; 1e-8 leaves room for the conditioning of
// the condensed Hessian (forces weighted 1e-5 next to states weighted up to 200). Its forces are then limited by
// the reference's accuracy: 1e-4 N.
TEST(ConvexMpcDense, OnlineActiveSet) {
  for (const Case& c : {standing(), trotting()})
    check_dense<legqp::OnlineActiveSet>("OnlineActiveSet", c, legqp::OnlineActiveSetSettings{}, 1e-8, 1e-4);
}

}  // namespace
