#pragma once
// The stage-wise solvers inside ConvexMpc, at Np = N and at a partial level. Each solves a standing and a
// trotting cycle with its settings; the expanded solution must be a KKT point of the sparse problem to what those
// settings promise, its first forces must match the sparse RiccatiIpm (balance mode) to what that accuracy
// allows, and a repeated cycle must not allocate. Shared by test_convex_mpc.cpp (N = 10) and
// test_convex_mpc_pairs_n20.cpp (N = 20): one horizon per translation unit, compiled side by side on two cores.
// The dense solvers at Np = 0 (DenseQp<12 N, 0, 16 N>) are the registry's --np 0 runs on those same types, checked
// on the reference problems, allocation included, by tests/tools/test_registry_condensing.cpp.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "../mpc/mpc_test_inputs.hpp"
#include "alloc_counter.hpp"
#include "legqp/mpc/convex_mpc.hpp"
#include "legqp/solvers/admm_settings.hpp"
#include "legqp/solvers/ocp/ocp_admm.hpp"
#include "legqp/solvers/ocp/riccati_ipm.hpp"

namespace legqp::test::pairs {

// Standing on four feet under the shoulders, the body off its reference and pushed sideways.
template <int N>
MpcInput<N> standing_input() {
  MpcInput<N> in;
  const Vec<3> shoulder[4] = {{0.167, 0.1738, 0.0}, {0.167, -0.1738, 0.0}, {-0.197, 0.1738, 0.0},
                              {-0.197, -0.1738, 0.0}};
  for (auto& xr : in.xref) {
    xr.setZero();
    xr[5] = 0.3;
    xr[12] = 9.8067;
  }
  for (std::size_t k = 0; k < static_cast<std::size_t>(N); ++k) {
    in.contact[k] = {true, true, true, true};
    for (std::size_t i = 0; i < 4; ++i) in.p_foot[k][i] = in.xref[k].template segment<3>(3) + shoulder[i] + Vec<3>(0.0, 0.0, -0.3);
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

template <int N>
struct Case {
  const char* name;
  MpcInput<N> in;
  MpcWeights weights;
};

template <int N>
Case<N> standing() {
  return {"standing", standing_input<N>(), MpcWeights::stand()};
}
template <int N>
Case<N> trotting() {
  Case<N> c{"trotting", random_trot_input<N>(7), MpcWeights::move()};
  c.in.x0[10] += 0.6;  // pushed sideways too: two feet in stance cannot take that inside their pyramids
  return c;
}

// First forces of the sparse reference: RiccatiIpm in balance mode (iterative refinement, tol_stat 1e-6).
template <int N>
Vec<12> reference_forces(const Case<N>& c) {
  auto ref = std::make_unique<ConvexMpc<N, N, RiccatiIpm>>(SrbdParams{}, c.weights,
                                                           IpmSettings::for_mode(IpmMode::kBalance));
  EXPECT_EQ(ref->solve(c.in).status, Status::kSolved);
  const double kkt = kkt_residual(ref->problem(), ref->solution()).max();
  std::printf("[ measured ] RiccatiIpm      N %d %-8s reference  KKT %.2e\n", N, c.name, kkt);
  EXPECT_LE(kkt, 1e-6);
  return ref->first_forces();
}

// Solves the case with ConvexMpc<N, Np, Solver> and the given settings; checks status, the KKT residual of the
// expanded solution on the sparse problem, the first forces against the reference and no allocation per cycle.
template <int N, int Np, template <class> class Solver>
void check_pair(const char* solver, const Case<N>& c, const typename ConvexMpc<N, Np, Solver>::Settings& settings,
                double kkt_tol, double force_tol) {
  SCOPED_TRACE(testing::Message() << solver << " N " << N << " Np " << Np << ", " << c.name);
  const Vec<12> u_ref = reference_forces(c);
  auto mpc = std::make_unique<ConvexMpc<N, Np, Solver>>(SrbdParams{}, c.weights, settings);
  const SolveInfo info = mpc->solve(c.in);
  ASSERT_EQ(info.status, Status::kSolved) << to_string(info.status);
  const KktResidual res = kkt_residual(mpc->problem(), mpc->solution());
  const double du = (mpc->first_forces() - u_ref).template lpNorm<Eigen::Infinity>();
  std::printf("[ measured ] %-15s N %d Np %2d %-8s iterations %3d"
              "  KKT stat %.2e eq %.2e ineq %.2e comp %.2e  |du0| %.2e N  (|u0| %.1f N)\n",
              solver, N, Np, c.name, info.iterations, res.stat, res.eq, res.ineq, res.comp, du,
              u_ref.template lpNorm<Eigen::Infinity>());
  EXPECT_LE(res.max(), kkt_tol);
  EXPECT_LE(du, force_tol);

  AllocationWindow w;
  (void)mpc->solve(c.in);
  EXPECT_EQ(w.count(), 0u);
}

// Both cases of one pair.
template <int N, int Np, template <class> class Solver>
void check_pair_cases(const char* solver, const typename ConvexMpc<N, Np, Solver>::Settings& settings, double kkt_tol,
                      double force_tol) {
  for (const Case<N>& c : {standing<N>(), trotting<N>()}) check_pair<N, Np, Solver>(solver, c, settings, kkt_tol, force_tol);
}

// The partial level of the stage-wise pairs: uneven blocks (N = 10: 3, 3, 2, 2), and at N = 10 the level
// test_convex_mpc.cpp also runs, so that the TU holding both compiles ConvexMpc<10, 4, RiccatiIpm> once.
template <int N>
inline constexpr int kPartialNp = N / 2 - 1;

// Force tolerances: the reference meets tol_stat = 1e-6 itself, and along the forces the curvature can be as low
// as R = 1e-5 I, so what a 1e-6 solver guarantees is loose; the first forces (~100 N) of two such solvers agree to
// 1e-4 N, a 1e-5 solver (ProxAlm) to ten times that.
inline constexpr double kForceTol = 1e-4;
// The ADMMs stop at the contract's 1e-6 with a polished point whose weakly active rows may differ from the
// reference's: what 1e-6 of stationarity guarantees along a force direction of curvature 1e-5 is 0.1 N; DenseAdmm
// at N = 20 trotting was measured 4.4e-3 N off (KKT 2.3e-7).
inline constexpr double kAdmmForceTol = 1e-2;

// The ADMMs at the contract's tolerance (eps_abs = eps_rel = 1e-6, `--tol 1e-6`) with acados' polish: the polished
// point solves the equality QP of the guessed active set. At OSQP's 1e-3 the guess from so coarse an iterate is
// wrong for DenseAdmm on the standing cases (solved_inaccurate, a row violated by 6e-3), though not for OcpAdmm.
inline AdmmSettings polished() {
  AdmmSettings s;
  s.eps_abs = s.eps_rel = 1e-6;
  s.polish = true;
  return s;
}

}  // namespace legqp::test::pairs

// The stage-wise pairs of one horizon N, as tests named <Solver>N<N>; test_convex_mpc.cpp expands them for N = 10,
// test_convex_mpc_pairs_n20.cpp for N = 20.
//  - The ADMM at the contract's tolerance with polish (`polished()`), at Np = N and at kPartialNp.
//  - RiccatiIpm in balance mode at the partial level kPartialNp (Np = N is the reference itself).
#define LEGQP_CONVEX_MPC_OCP_PAIR_TESTS(N)                                                                          \
  TEST(ConvexMpcPairs, OcpAdmmN##N) {                                                                               \
    constexpr int kNp = legqp::test::pairs::kPartialNp<N>;                                                          \
    legqp::test::pairs::check_pair_cases<N, N, legqp::OcpAdmm>("OcpAdmm", legqp::test::pairs::polished(), 1e-6,     \
                                                               legqp::test::pairs::kAdmmForceTol);                  \
    legqp::test::pairs::check_pair_cases<N, kNp, legqp::OcpAdmm>("OcpAdmm", legqp::test::pairs::polished(), 1e-6,   \
                                                                 legqp::test::pairs::kAdmmForceTol);                \
  }                                                                                                                 \
  TEST(ConvexMpcPairs, RiccatiIpmN##N) {                                                                            \
    legqp::test::pairs::check_pair_cases<N, legqp::test::pairs::kPartialNp<N>, legqp::RiccatiIpm>(                  \
        "RiccatiIpm", legqp::IpmSettings::for_mode(legqp::IpmMode::kBalance), 1e-6, legqp::test::pairs::kForceTol); \
  }
