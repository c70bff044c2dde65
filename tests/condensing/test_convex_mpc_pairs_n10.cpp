// Every solver inside ConvexMpc at N = 10 (convex_mpc_pairs.hpp): the six dense solvers at Np = 0, whose
// condensed QP DenseQp<120, 0, 160> has no equality rows (DenseIpm, ProxAlm and OnlineActiveSet once failed to
// compile there, on the zero-size fixed Eigen blocks of A), and the two stage-wise solvers at Np = 10 and 5.
#include "convex_mpc_pairs.hpp"

static_assert(legqp::ConvexMpc<10, 0, legqp::DenseIpm>::CondensedQp::kNeq == 0, "the dense MPC QP has no equality rows");

LEGQP_CONVEX_MPC_PAIR_TESTS(10)
