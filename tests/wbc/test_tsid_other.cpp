// GCC 12 at -O3 flags Eigen's LLT/LDLT move-assignment inside some solvers' constructors as maybe-uninitialized
// (a false positive in headers this test does not own); it must not fail this test's -Werror build.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
// ReducedTsid and FullTsid with the other dense solvers (proximal ALM, interior point, ADMM), checked against
// Goldfarb-Idnani (reference_solution, instantiated in test_tsid_active_set.cpp only).
#include "tsid_checks.hpp"

namespace legqp::test::wbc {
namespace {

LEGQP_WBC_TESTS(ProxAlm, legqp::ProxAlm)
LEGQP_WBC_TESTS(DenseIpm, legqp::DenseIpm)
LEGQP_WBC_TESTS(DenseAdmm, legqp::DenseAdmm)

}  // namespace
}  // namespace legqp::test::wbc
