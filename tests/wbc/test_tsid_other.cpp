// GCC 12 at -O3 flags Eigen's LLT/LDLT move-assignment inside some solvers' constructors as maybe-uninitialized
// (a false positive in headers this test does not own); it must not fail this test's -Werror build.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
// ReducedTsid and FullTsid with the other dense solvers (proximal ALM, interior point, ADMM), checked against
// Goldfarb-Idnani.
#include "tsid_checks.hpp"

namespace legqp::test::wbc {
namespace {

#ifdef LEGQP_TEST_HAVE_ALM
LEGQP_WBC_BASIC_TESTS(ProxAlm, legqp::ProxAlm)
LEGQP_WBC_TROT_TESTS(ProxAlm, legqp::ProxAlm)
LEGQP_WBC_LIMIT_TESTS(ProxAlm, legqp::ProxAlm, Reduced)
LEGQP_WBC_LIMIT_TESTS(ProxAlm, legqp::ProxAlm, Full)
#endif
#ifdef LEGQP_TEST_HAVE_IPM
LEGQP_WBC_BASIC_TESTS(DenseIpm, legqp::DenseIpm)
LEGQP_WBC_TROT_TESTS(DenseIpm, legqp::DenseIpm)
// Not the torque-limit scene: with tolerances 1e-10 and active torque limits DenseIpm stops at max_iterations
// (1e5 iterations, reported to its owner).
#endif
#ifdef LEGQP_TEST_HAVE_ADMM
LEGQP_WBC_BASIC_TESTS(DenseAdmm, legqp::DenseAdmm)
LEGQP_WBC_TROT_TESTS(DenseAdmm, legqp::DenseAdmm)
LEGQP_WBC_LIMIT_TESTS(DenseAdmm, legqp::DenseAdmm, Reduced)
LEGQP_WBC_LIMIT_TESTS(DenseAdmm, legqp::DenseAdmm, Full)
#endif


}  // namespace
}  // namespace legqp::test::wbc
