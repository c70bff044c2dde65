// Must NOT compile: ConvexMpc refuses a solver that cannot take the structure Np selects.
// LEGQP_CASE 1: Np = 0 (dense) with an OCP-only solver; LEGQP_CASE 2: Np = 5 (stage-wise) with a dense-only solver.
#include "legqp/mpc/convex_mpc.hpp"
#include "legqp/solvers/dense/dual_active_set.hpp"
#include "legqp/solvers/ocp/riccati_ipm.hpp"

int main() {
#if LEGQP_CASE == 1
  legqp::ConvexMpc<10, 0, legqp::RiccatiIpm> mpc;
#else
  legqp::ConvexMpc<10, 5, legqp::DualActiveSet> mpc;
#endif
  (void)mpc;
  return 0;
}
