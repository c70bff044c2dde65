// Both dual active-set solvers on the shared reference files: Maros-Meszaros problems and the condensed MPC.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "io/dense_txt.hpp"
#include "legqp/solvers/dense/dual_active_set.hpp"
#include "test_paths.hpp"

namespace {

using legqp::io::DynamicDenseQp;
using legqp::io::DynamicDenseSolution;

template <class Solver>
legqp::SolveInfo solve_file(const legqp::io::DenseFile& f, Solver& s, DynamicDenseSolution& sol) {
  return s.solve(f.qp, sol);
}

void expect_reference(const std::string& rel, const legqp::DualActiveSetSettings& set = {}) {
  legqp::io::DenseFile f;
  std::string err;
  ASSERT_TRUE(legqp::io::read_dense_file(legqp::test::shared_path(rel), f, err)) << err;
  legqp::DualActiveSet<DynamicDenseQp> das(f.qp.nv(), f.qp.neq(), f.qp.nin(), set);
  auto sol = DynamicDenseSolution::for_problem(f.qp);
  const auto info = das.solve(f.qp, sol);
  ASSERT_EQ(info.status, legqp::Status::kSolved) << rel << " " << legqp::to_string(info.status);
  const double fobj = legqp::objective(f.qp, sol.x) + f.constant;
  EXPECT_LE(std::abs(fobj - f.objective), 1e-6 * std::max(1.0, std::abs(f.objective))) << rel << " f=" << fobj;
  const auto res = legqp::kkt_residual(f.qp, sol);
  EXPECT_LE(res.max(), 1e-6) << rel << " stat " << res.stat << " eq " << res.eq << " ineq " << res.ineq << " comp "
                             << res.comp;
  std::printf("%s iters %d\n", rel.c_str(), info.iterations);
}

const char* kMaros[] = {"CVXQP2_S", "DUAL4", "HS118", "HS21", "HS35", "HS51", "QAFIRO", "QPTEST"};

TEST(DasGiFiles, DualActiveSetMaros) {
  for (const char* name : kMaros) expect_reference(std::string("data/maros/") + name + ".txt");
}

TEST(DasGiFiles, DualActiveSetQuadMpc) {
  expect_reference("data/dense/QUADMPC_N10.txt");
  expect_reference("data/dense/QUADMPC_N20.txt");
}

}  // namespace
