// Both dual active-set solvers on the shared reference files: Maros-Meszaros problems and the condensed MPC.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "io/dense_txt.hpp"
#include "legqp/solvers/dense/dual_active_set.hpp"
#include "legqp/solvers/dense/goldfarb_idnani.hpp"
#include "test_paths.hpp"

namespace {

using legqp::io::DynamicDenseQp;
using legqp::io::DynamicDenseSolution;
using Das = legqp::DualActiveSet<DynamicDenseQp>;
using Gi = legqp::GoldfarbIdnani<DynamicDenseQp>;

legqp::io::DenseFile read(const std::string& rel) {
  legqp::io::DenseFile f;
  std::string err;
  EXPECT_TRUE(legqp::io::read_dense_file(legqp::test::shared_path(rel), f, err)) << err;
  return f;
}

// Solves the file with a fresh solver, checks the published objective and the shared KKT residual.
template <class Solver>
void expect_reference(const std::string& rel, const typename Solver::Settings& set = {}) {
  const auto f = read(rel);
  Solver solver(f.qp.nv(), f.qp.neq(), f.qp.nin(), set);
  auto sol = DynamicDenseSolution::for_problem(f.qp);
  const auto info = solver.solve(f.qp, sol);
  ASSERT_EQ(info.status, legqp::Status::kSolved) << rel << " " << legqp::to_string(info.status);
  const double fobj = legqp::objective(f.qp, sol.x) + f.constant;
  EXPECT_LE(std::abs(fobj - f.objective), 1e-6 * std::max(1.0, std::abs(f.objective))) << rel << " f=" << fobj;
  const auto res = legqp::kkt_residual(f.qp, sol);
  EXPECT_LE(res.max(), 1e-6) << rel << " stat " << res.stat << " eq " << res.eq << " ineq " << res.ineq << " comp "
                             << res.comp;
  std::printf("%s iters %d\n", rel.c_str(), info.iterations);
}

const char* const kMaros[] = {"CVXQP2_S", "DUAL4", "HS118", "HS21", "HS35", "HS51", "QAFIRO", "QPTEST"};
// The files whose H is singular (rank(P) < n in their headers).
const char* const kSingular[] = {"CVXQP2_S", "HS51", "QAFIRO"};

bool is_singular(const std::string& name) {
  for (const char* s : kSingular)
    if (name == s) return true;
  return false;
}

TEST(DasGiFiles, DualActiveSetMaros) {
  for (const char* name : kMaros) expect_reference<Das>(std::string("data/maros/") + name + ".txt");
}

TEST(DasGiFiles, DualActiveSetQuadMpc) {
  expect_reference<Das>("data/dense/QUADMPC_N10.txt");
  expect_reference<Das>("data/dense/QUADMPC_N20.txt");
}

TEST(DasGiFiles, GoldfarbIdnaniMarosPositiveDefinite) {
  for (const char* name : kMaros)
    if (!is_singular(name)) expect_reference<Gi>(std::string("data/maros/") + name + ".txt");
}

TEST(DasGiFiles, GoldfarbIdnaniSingularHessianIsNotConvexByDefault) {
  for (const char* name : kSingular) {
    const auto f = read(std::string("data/maros/") + name + ".txt");
    Gi gi(f.qp.nv(), f.qp.neq(), f.qp.nin());
    auto sol = DynamicDenseSolution::for_problem(f.qp);
    EXPECT_EQ(gi.solve(f.qp, sol).status, legqp::Status::kNotConvex) << name;
  }
}

TEST(DasGiFiles, GoldfarbIdnaniMarosWithRegularization) {
  legqp::GoldfarbIdnaniSettings set;
  set.regularization = 1e-6;
  for (const char* name : kMaros) expect_reference<Gi>(std::string("data/maros/") + name + ".txt", set);
}

TEST(DasGiFiles, GoldfarbIdnaniQuadMpc) {
  expect_reference<Gi>("data/dense/QUADMPC_N10.txt");
  expect_reference<Gi>("data/dense/QUADMPC_N20.txt");
}

}  // namespace
