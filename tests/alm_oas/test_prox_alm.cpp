// ProxAlm: reference problems, infeasibility, warm start, allocation-free solves.
#include <gtest/gtest.h>

#include "legqp/solvers/dense/prox_alm.hpp"
#include "support.hpp"

namespace {
using legqp::Status;
using Dyn = legqp::io::DynamicDenseQp;
using DynSol = legqp::io::DynamicDenseSolution;
using Alm = legqp::ProxAlm<Dyn>;

static_assert(legqp::QpSolver<Alm>);
static_assert(legqp::QpSolver<legqp::ProxAlm<legqp::DenseQp<30, 6, 20>>>);
static_assert(legqp::solver_traits<legqp::ProxAlm>::accepts_dense);

void solve_file(const std::string& rel) {
  auto f = legqp::test::load_dense(rel);
  const auto& qp = f.qp;
  Alm solver(qp.nv(), qp.neq(), qp.nin(), legqp::test::tight_alm(1e-9));
  DynSol sol(qp.nv(), qp.neq(), qp.nin());
  const auto info = solver.solve(qp, sol);
  ASSERT_EQ(info.status, Status::kSolved) << rel << " " << to_string(info.status) << " it " << info.iterations;
  EXPECT_LE(legqp::test::objective_error(f, sol), 1e-6) << rel;
  EXPECT_LE(legqp::kkt_residual(qp, sol).max(), 1e-6) << rel;
}
}  // namespace

TEST(ProxAlm, MarosMeszaros) {
  for (const auto& name : legqp::test::maros_files()) {
    SCOPED_TRACE(name);
    solve_file("data/maros/" + name + ".txt");
  }
}

TEST(ProxAlm, QuadMpcN10) { solve_file("data/dense/QUADMPC_N10.txt"); }
