#pragma once
// The caller's-mistake check every dense solver's tests run: a solution of another size than the solver was built
// for, whole or in one block, is invalid_input (it was an assertion in a test build and a heap overflow with
// NDEBUG), never a solve.
#include <gtest/gtest.h>

#include "random_dense_qp.hpp"

namespace legqp::test {

template <class Solver>
void expect_wrong_sizes_refused() {
  DynQp qp(3, 1, 2);
  qp.H.setIdentity();
  Solver solver(3, 1, 2);
  DynSol wrong(2, 1, 2), one_block(3, 1, 2);
  one_block.lam_ub.resize(1);
  EXPECT_EQ(solver.solve(qp, wrong).status, Status::kInvalidInput);
  EXPECT_EQ(solver.solve(qp, one_block).status, Status::kInvalidInput);
  DynQp other(4, 1, 2);  // a problem of another size, with a solution of its own size
  other.H.setIdentity();
  DynSol sol(4, 1, 2);
  EXPECT_EQ(solver.solve(other, sol).status, Status::kInvalidInput);
}

}  // namespace legqp::test
