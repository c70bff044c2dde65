// Every solver inside ConvexMpc at N = 20 (convex_mpc_pairs.hpp): the six dense solvers at Np = 0 (the condensed
// QP DenseQp<240, 0, 320>, above Eigen's fixed-size limit: heap blocks allocated once), and the two stage-wise
// solvers at Np = 20 and 9. A translation unit of its own, so that the two-core build compiles both horizons
// side by side.
#include "convex_mpc_pairs.hpp"

LEGQP_CONVEX_MPC_PAIR_TESTS(20)
