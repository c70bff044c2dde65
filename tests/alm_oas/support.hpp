#pragma once
// Shared helpers of the ProxAlm / OnlineActiveSet tests: reference files, random QPs with a known optimum.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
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

/// Random strictly convex QP with equalities, two-sided inequalities and bounds, feasible by construction
/// (the constraints hold at a random point x0 with slack).
template <int NV, int NEQ, int NIN>
void random_qp(DenseQp<NV, NEQ, NIN>& qp, std::mt19937& rng) {
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const int n = qp.nv(), neq = qp.neq(), nin = qp.nin();
  Eigen::MatrixXd M(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M(i, j) = nd(rng);
  qp.H = M * M.transpose() / n;
  qp.H.diagonal().array() += 0.1;
  for (int i = 0; i < n; ++i) qp.g[i] = 3.0 * nd(rng);
  Eigen::VectorXd x0(n);
  for (int i = 0; i < n; ++i) x0[i] = 0.3 * nd(rng);
  for (int r = 0; r < neq; ++r) {
    for (int j = 0; j < n; ++j) qp.A(r, j) = nd(rng);
  }
  if (neq > 0) qp.b = qp.A * x0;
  for (int r = 0; r < nin; ++r) {
    for (int j = 0; j < n; ++j) qp.C(r, j) = nd(rng);
    const double v = qp.C.row(r).dot(x0);
    const double kind = ud(rng);
    qp.lg[r] = kind < 0.7 ? v - 0.5 * ud(rng) : -kInf;
    qp.ug[r] = kind > 0.3 ? v + 0.5 * ud(rng) : kInf;
  }
  for (int j = 0; j < n; ++j) {
    qp.lb[j] = x0[j] - 0.2 - ud(rng);
    qp.ub[j] = ud(rng) < 0.8 ? x0[j] + 0.2 + ud(rng) : kInf;
  }
}

}  // namespace legqp::test
