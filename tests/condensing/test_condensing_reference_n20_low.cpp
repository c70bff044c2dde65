// Reference problem at N = 20, Np = 10..1 and dense (see reference_checks.hpp).
#include "reference_checks.hpp"

namespace legqp::test::ref {
namespace {

template <int... I>
void check_low(const Reference<20>& ref, std::integer_sequence<int, I...>) {
  (check_partial<20, 10 - I>(ref), ...);
}

// Np = 1 is one stage with 240 inputs: RiccatiIpm's fixed-size per-stage workspace (Mat<nu, nu>) is over Eigen's
// fixed-size limit there, so Np = 1 is checked without a solver (restriction and expansion) only.
TEST(CondensingReference, N20LowerNpAndDenseReachHpipmObjective) {
  Reference<20> ref("data/ocp/qp_N20.json");
  check_low(ref, std::make_integer_sequence<int, 9>{});  // Np = 10..2
  check_partial<20, 1, false>(ref);
  check_dense<20>(ref);
}

}  // namespace
}  // namespace legqp::test::ref
