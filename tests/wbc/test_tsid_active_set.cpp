// GCC 12 at -O3 flags Eigen's LLT/LDLT move-assignment inside some solvers' constructors as maybe-uninitialized
// (a false positive in headers this test does not own); it must not fail this test's -Werror build.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
// ReducedTsid and FullTsid with the active-set solvers (Goldfarb-Idnani, dual active set, online active set).
#include "tsid_checks.hpp"

namespace legqp::test::wbc {
namespace {

// Known solver issues, reported to their owners rather than hidden by looser tolerances here:
// - DualActiveSet: in the trot scenes its equality residual is 6e-8 (reduced) and 1e-6 (full), above 1e-9
//   (cond(H) ~ 1e10: the joint accelerations of stance legs and the full form's torques carry only eps);
//   with active torque limits it reports the full form primal infeasible.
// - GoldfarbIdnani: with active torque bounds it reports the full form primal infeasible (ProxAlm and
//   OnlineActiveSet solve it, and agree with the reduced form).
LEGQP_WBC_BASIC_TESTS(GoldfarbIdnani, legqp::GoldfarbIdnani)
LEGQP_WBC_TROT_TESTS(GoldfarbIdnani, legqp::GoldfarbIdnani)
LEGQP_WBC_LIMIT_TESTS(GoldfarbIdnani, legqp::GoldfarbIdnani, Reduced)
#ifdef LEGQP_TEST_HAVE_DAS
LEGQP_WBC_BASIC_TESTS(DualActiveSet, legqp::DualActiveSet)
#endif
#ifdef LEGQP_TEST_HAVE_OAS
LEGQP_WBC_BASIC_TESTS(OnlineActiveSet, legqp::OnlineActiveSet)
LEGQP_WBC_TROT_TESTS(OnlineActiveSet, legqp::OnlineActiveSet)
LEGQP_WBC_LIMIT_TESTS(OnlineActiveSet, legqp::OnlineActiveSet, Reduced)
LEGQP_WBC_LIMIT_TESTS(OnlineActiveSet, legqp::OnlineActiveSet, Full)
#endif

}  // namespace
}  // namespace legqp::test::wbc
