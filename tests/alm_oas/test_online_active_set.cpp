// OnlineActiveSet: reference problems, infeasibility, hot start, allocation-free solves.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "legqp/solvers/dense/online_active_set.hpp"
#include "support.hpp"

namespace {
using legqp::Status;
using Dyn = legqp::io::DynamicDenseQp;
using DynSol = legqp::io::DynamicDenseSolution;
using Oas = legqp::OnlineActiveSet<Dyn>;
using OasSettings = legqp::OnlineActiveSetSettings;

static_assert(legqp::QpSolver<Oas>);
static_assert(legqp::QpSolver<legqp::OnlineActiveSet<legqp::DenseQp<30, 6, 20>>>);
static_assert(legqp::solver_traits<legqp::OnlineActiveSet>::accepts_dense);

void solve_file(const std::string& rel, const OasSettings& s) {
  auto f = legqp::test::load_dense(rel);
  const auto& qp = f.qp;
  Oas solver(qp.nv(), qp.neq(), qp.nin(), s);
  DynSol sol(qp.nv(), qp.neq(), qp.nin());
  const auto info = solver.solve(qp, sol);
  ASSERT_EQ(info.status, Status::kSolved) << rel << " " << to_string(info.status) << " it " << info.iterations;
  EXPECT_LE(legqp::test::objective_error(f, sol), 1e-6) << rel;
  EXPECT_LE(legqp::kkt_residual(qp, sol).max(), 1e-6) << rel;
}

OasSettings regularised_default() {
  auto s = OasSettings::defaults();
  s.enable_regularisation = true;
  s.num_regularisation_steps = 1;
  return s;
}
}  // namespace

TEST(OnlineActiveSet, MarosMeszarosDefaultWithRegularisation) {
  for (const auto& name : legqp::test::maros_files()) {
    SCOPED_TRACE(name);
    solve_file("data/maros/" + name + ".txt", regularised_default());
  }
}

TEST(OnlineActiveSet, MarosMeszarosMpcPreset) {
  for (const auto& name : legqp::test::maros_files()) {
    SCOPED_TRACE(name);
    solve_file("data/maros/" + name + ".txt", OasSettings::mpc());
  }
}

// qpOASES's default set does not regularise: a file is solved, or ends kNotConvex when its H is singular.
TEST(OnlineActiveSet, MarosMeszarosDefaultSolvesOrSaysNotConvex) {
  for (const auto& name : legqp::test::maros_files()) {
    SCOPED_TRACE(name);
    auto f = legqp::test::load_dense("data/maros/" + name + ".txt");
    const auto& qp = f.qp;
    Oas solver(qp.nv(), qp.neq(), qp.nin(), OasSettings::defaults());
    DynSol sol(qp.nv(), qp.neq(), qp.nin());
    const auto info = solver.solve(qp, sol);
    if (info.status == Status::kSolved) {
      EXPECT_LE(legqp::test::objective_error(f, sol), 1e-6);
      EXPECT_LE(legqp::kkt_residual(qp, sol).max(), 1e-6);
    } else {
      EXPECT_EQ(info.status, Status::kNotConvex);
      const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(qp.H).eigenvalues();
      EXPECT_LE(ev.minCoeff(), 1e-12 * std::max(1.0, ev.maxCoeff()));
    }
  }
}

TEST(OnlineActiveSet, QuadMpcN10) {
  solve_file("data/dense/QUADMPC_N10.txt", OasSettings::defaults());
  solve_file("data/dense/QUADMPC_N10.txt", OasSettings::mpc());
}
