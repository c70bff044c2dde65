// GCC 12 at -O3 flags Eigen's LLT/LDLT move-assignment inside some solvers' constructors as maybe-uninitialized
// (a false positive in headers this test does not own); it must not fail this test's -Werror build.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
// ReducedTsid and FullTsid with the active-set solvers (Goldfarb-Idnani, dual active set, online active set).
#include "tsid_checks.hpp"

namespace legqp::test::wbc {
namespace {

LEGQP_WBC_TESTS(GoldfarbIdnani, legqp::GoldfarbIdnani)
LEGQP_WBC_TESTS(DualActiveSet, legqp::DualActiveSet)
LEGQP_WBC_TESTS(OnlineActiveSet, legqp::OnlineActiveSet)

}  // namespace

bool reference_solution(const Go2Input& in, const legqp::WbcSettings& s, bool full, Eigen::VectorXd& x) {
  if (full) {
    auto wbc = make_wbc<FullTsid<legqp::GoldfarbIdnani>>(s);
    if (!wbc->step(in).ok()) return false;
    x = wbc->solution().x;
  } else {
    auto wbc = make_wbc<ReducedTsid<legqp::GoldfarbIdnani>>(s);
    if (!wbc->step(in).ok()) return false;
    x = wbc->solution().x;
  }
  return true;
}

}  // namespace legqp::test::wbc
