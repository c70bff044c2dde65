#pragma once
// Shared helpers of the ProxAlm / OnlineActiveSet tests: reference files, tight settings, objective error.
// (Random problems come from tests/support/random_dense_qp.hpp, shared by every dense solver's tests.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "io/dense_txt.hpp"
#include "legqp/qp/dense_qp.hpp"
#include "legqp/solvers/dense/prox_alm.hpp"
#include "test_paths.hpp"

namespace legqp::test {

inline std::vector<std::string> maros_files() {
  return {"CVXQP2_S", "DUAL4", "HS118", "HS21", "HS35", "HS51", "QAFIRO", "QPTEST"};
}

inline io::DenseFile load_dense(const std::string& rel) {
  io::DenseFile f;
  std::string err;
  EXPECT_TRUE(io::read_dense_file(shared_path(rel), f, err)) << err;
  return f;
}

/// ProxAlm at a tight tolerance, with the duality-gap test on (without it the gap can stay large, solver-notes §10.8).
inline ProxAlmSettings tight_alm(double eps) {
  ProxAlmSettings s;
  s.eps_abs = eps;
  s.check_duality_gap = true;
  s.eps_duality_gap_abs = eps;
  return s;
}

/// Relative objective error in the measure of FORMAT.md.
inline double objective_error(const io::DenseFile& f, const io::DynamicDenseSolution& sol) {
  const double obj = objective(f.qp, sol.x) + f.constant;
  return std::abs(obj - f.objective) / std::max(1.0, std::abs(f.objective));
}

}  // namespace legqp::test
