// Reference problems at N = 10, every Np (see reference_checks.hpp).
#include "reference_checks.hpp"

namespace legqp::test::ref {
namespace {

TEST(CondensingReference, N10EveryNpReachesHpipmObjective) {
  Reference<10> ref("data/ocp/qp_N10.json");
  check_all_partial<10>(ref, std::make_integer_sequence<int, 10>{});
  check_dense<10>(ref);
}

}  // namespace
}  // namespace legqp::test::ref
