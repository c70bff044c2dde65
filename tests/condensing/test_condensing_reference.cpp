// Reference problem at N = 10 (see reference_checks.hpp): every level with LEGQP_EVERY_NP, else the CI subset
// Np = 10, 9, 3, 2, 1 (OcpAdmm at 9 and 3). The dense level is checked in test_convex_mpc.cpp, which already
// instantiates DualActiveSet on the N = 10 dense QP.
#include "reference_checks.hpp"

namespace legqp::test::ref {
namespace {

TEST(CondensingReference, N10EveryCompiledNpReachesHpipmObjective) {
  Reference<10> ref("data/ocp/qp_N10.json");
  check_partial<10, 10>(ref);
#if LEGQP_EVERY_NP
  check_levels<10, With::kIpmAndAdmm>(ref, legqp::tools::CompiledNp<10>{});
#else
  check_levels<10, With::kIpmAndAdmm>(ref, legqp::tools::NpList<9, 3>{});
  check_levels<10, With::kIpm>(ref, legqp::tools::NpList<2, 1>{});
#endif
}

}  // namespace
}  // namespace legqp::test::ref
