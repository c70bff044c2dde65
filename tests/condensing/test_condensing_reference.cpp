// Reference problem at N = 10 (see reference_checks.hpp): every level with LEGQP_EVERY_NP, else the CI subset
// Np = 10, 9, 3, 2, 1, with RiccatiIpm and OcpAdmm at each (Np = 1: one block of 120 inputs and 160 rows, over
// the fixed-size limit). The dense level is checked in test_convex_mpc.cpp, which already instantiates
// DualActiveSet on the N = 10 dense QP.
#include "reference_checks.hpp"

namespace legqp::test::ref {
namespace {

TEST(CondensingReference, N10EveryCompiledNpReachesHpipmObjective) {
  Reference<10> ref("data/ocp/qp_N10.json");
  check_partial<10, 10>(ref);
#if LEGQP_EVERY_NP
  check_levels<10, With::kIpmAndAdmm>(ref, legqp::tools::NpList<9, 8, 7, 6, 5, 4, 3, 2>{});
#else
  check_levels<10, With::kIpmAndAdmm>(ref, legqp::tools::NpList<9, 3, 2>{});
#endif
  check_partial<10, 1, With::kIpmAndAdmm>(ref, 1e-3);  // OcpAdmm's defaults too (measured 2.6e-4)
}

}  // namespace
}  // namespace legqp::test::ref
