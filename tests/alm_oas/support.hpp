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

/// Degenerate variant: rows tight at the feasible point x0, repeated rows, equal-sided rows, fixed variables, a
/// repeated (consistent) equality, and a semidefinite H of random rank on every third problem (then all variables
/// are boxed, so the problem stays bounded).
template <int NV, int NEQ, int NIN>
void random_degenerate_qp(DenseQp<NV, NEQ, NIN>& qp, std::mt19937& rng, int variant) {
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const int n = qp.nv(), neq = qp.neq(), nin = qp.nin();
  Eigen::MatrixXd M(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M(i, j) = nd(rng);
  const bool semidefinite = variant % 3 == 0;
  const int rank = semidefinite ? 1 + static_cast<int>(rng() % n) : n;
  qp.H = M.leftCols(rank) * M.leftCols(rank).transpose() / n;
  if (!semidefinite) qp.H.diagonal().array() += 0.01;
  for (int i = 0; i < n; ++i) qp.g[i] = 3.0 * nd(rng);
  Eigen::VectorXd x0(n);
  for (int i = 0; i < n; ++i) x0[i] = nd(rng);
  for (int r = 0; r < neq; ++r)
    for (int j = 0; j < n; ++j) qp.A(r, j) = nd(rng);
  if (neq > 1) qp.A.row(neq - 1) = qp.A.row(0);
  if (neq > 0) qp.b = qp.A * x0;
  for (int r = 0; r < nin; ++r) {
    for (int j = 0; j < n; ++j) qp.C(r, j) = nd(rng);
    if (r > 0 && r % 3 == 0) qp.C.row(r) = qp.C.row(r - 1);
    const double v = qp.C.row(r).dot(x0), k = ud(rng);
    qp.lg[r] = k < 0.7 ? v - (variant % 2 ? 0.0 : 0.5 * ud(rng)) : -kInf;
    qp.ug[r] = k > 0.3 ? v + 0.5 * ud(rng) : kInf;
    if (k > 0.95) qp.lg[r] = qp.ug[r] = v;
  }
  for (int j = 0; j < n; ++j) {
    const double k = ud(rng);
    qp.lb[j] = k < 0.8 || semidefinite ? x0[j] - 1.0 - ud(rng) : -kInf;
    qp.ub[j] = k > 0.2 || semidefinite ? x0[j] + 1.0 + ud(rng) : kInf;
    if (k > 0.93) qp.lb[j] = qp.ub[j] = x0[j];
  }
}

}  // namespace legqp::test
