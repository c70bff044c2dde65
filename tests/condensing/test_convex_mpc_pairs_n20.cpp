// The stage-wise solvers inside ConvexMpc at N = 20 (convex_mpc_pairs.hpp): OcpAdmm at Np = 20 and 9, RiccatiIpm
// at Np = 9 against the sparse RiccatiIpm. A translation unit of its own, so that the two-core build compiles both
// horizons side by side. The six dense solvers on the N = 20 condensed QP DenseQp<240, 0, 320> (above Eigen's
// fixed-size limit: heap blocks allocated once) are the registry's instantiations (tools/registry_full_n20.cpp),
// run on the fully condensed reference problem by tests/tools/test_registry_condensing.cpp.
#include "convex_mpc_pairs.hpp"

LEGQP_CONVEX_MPC_OCP_PAIR_TESTS(20)
