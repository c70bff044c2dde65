// Reference problem at N = 20, lower levels (see reference_checks.hpp), with LEGQP_EVERY_NP only: Np = 10..3
// but 7 (7, 2, 1 and dense are in test_condensing.cpp, which instantiates their condensing).
#include "compiled_np.hpp"

#if LEGQP_EVERY_NP
#include "reference_checks.hpp"

namespace legqp::test::ref {
namespace {

TEST(CondensingReference, N20LowerNpReachHpipmObjective) {
  Reference<20> ref("data/ocp/qp_N20.json");
  check_levels<20, With::kIpmAndAdmm>(ref, legqp::tools::NpList<10, 9, 8, 6, 5, 4, 3>{});
}

}  // namespace
}  // namespace legqp::test::ref
#endif
