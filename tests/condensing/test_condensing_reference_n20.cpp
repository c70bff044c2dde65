// Reference problem at N = 20, upper levels (see reference_checks.hpp): Np = 19..11 with LEGQP_EVERY_NP, else
// Np = 19. Np = 20, 7, 2, 1 and the dense level are in test_condensing.cpp, which instantiates their condensing.
#include "reference_checks.hpp"

namespace legqp::test::ref {
namespace {

TEST(CondensingReference, N20UpperNpReachHpipmObjective) {
  Reference<20> ref("data/ocp/qp_N20.json");
#if LEGQP_EVERY_NP
  check_levels<20, With::kIpmAndAdmm>(ref, legqp::tools::NpList<19, 18, 17, 16, 15, 14, 13, 12, 11>{});
#else
  check_levels<20, With::kIpmAndAdmm>(ref, legqp::tools::NpList<19>{});
#endif
}

}  // namespace
}  // namespace legqp::test::ref
