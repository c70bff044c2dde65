// Reference problem at N = 20, Np = 20..11 (see reference_checks.hpp).
#include "reference_checks.hpp"

namespace legqp::test::ref {
namespace {

TEST(CondensingReference, N20UpperNpReachHpipmObjective) {
  Reference<20> ref("data/ocp/qp_N20.json");
  check_all_partial<20>(ref, std::make_integer_sequence<int, 10>{});  // Np = 20 - i, i < 10
}

}  // namespace
}  // namespace legqp::test::ref
