// Reference problem at N = 20 (see reference_checks.hpp): the compiled levels but Np = 20, 7, 2, 1 and the dense
// level, which are in test_condensing.cpp (it instantiates their condensing): every other level with
// LEGQP_EVERY_NP, else Np = 19.
#include "reference_checks.hpp"

namespace legqp::test::ref {
namespace {

TEST(CondensingReference, N20OtherCompiledNpMapHpipmOptimum) {
  Reference<20> ref("data/ocp/qp_N20.json");
#if LEGQP_EVERY_NP
  check_levels<20>(ref, legqp::tools::NpList<19, 18, 17, 16, 15, 14, 13, 12, 11, 10, 9, 8, 6, 5, 4, 3>{});
#else
  check_levels<20>(ref, legqp::tools::NpList<19>{});
#endif
}

}  // namespace
}  // namespace legqp::test::ref
