#pragma once
// Test problems every dense solver's tests share: random QPs (feasible by construction, with a known optimum, or
// degenerate) and small constructed infeasible / unbounded problems. One generator for all folders, so that the
// folders check their solvers on the same problems for the same seed.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "legqp/core/numeric.hpp"
#include "legqp/qp/dense_qp.hpp"

namespace legqp::test {

/// Runtime-sized dense QP and solution, the type most dense-solver tests run on (one instantiation per solver).
using DynQp = DenseQp<Dynamic, Dynamic, Dynamic>;
using DynSol = DenseSolution<Dynamic, Dynamic, Dynamic>;

/// H = M M' / n + shift I with a Gaussian M of the given rank (rank n and shift > 0: strictly convex).
template <class Qp>
void random_hessian(Qp& qp, std::mt19937& rng, double shift, int rank = -1) {
  std::normal_distribution<double> nd(0.0, 1.0);
  const int n = qp.nv();
  if (rank < 0) rank = n;
  Eigen::MatrixXd M(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M(i, j) = nd(rng);
  qp.H = M.leftCols(rank) * M.leftCols(rank).transpose() / std::max(1, n);
  qp.H.diagonal().array() += shift;
}

/// Random feasible strictly convex QP: H = M M'/n + 0.1 I, rows and boxes around a random point x0 with
/// intervals of random width up to `width` (some sides absent). With `special`: x_0 fixed and row 1 equal-sided.
template <class Qp>
void random_qp(Qp& qp, std::mt19937& rng, bool special = false, double width = 1.0) {
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const int n = qp.nv(), me = qp.neq(), mi = qp.nin();
  random_hessian(qp, rng, 0.1);
  for (int i = 0; i < n; ++i) qp.g[i] = 3.0 * nd(rng);
  Eigen::VectorXd x0(n);
  for (int i = 0; i < n; ++i) x0[i] = nd(rng);
  for (int r = 0; r < me; ++r)
    for (int j = 0; j < n; ++j) qp.A(r, j) = nd(rng);
  if (me > 0) qp.b = qp.A * x0;
  for (int r = 0; r < mi; ++r)
    for (int j = 0; j < n; ++j) qp.C(r, j) = nd(rng);
  const Eigen::VectorXd cx = qp.C * x0;
  for (int r = 0; r < mi; ++r) {
    const double u = ud(rng);
    qp.lg[r] = u < 0.3 ? -kInf : cx[r] - width * ud(rng);
    qp.ug[r] = u > 0.7 ? kInf : cx[r] + width * ud(rng);
  }
  for (int j = 0; j < n; ++j) {
    qp.lb[j] = ud(rng) < 0.5 ? x0[j] - width * ud(rng) : -kInf;
    qp.ub[j] = ud(rng) < 0.5 ? x0[j] + width * ud(rng) : kInf;
  }
  if (special && n > 0) {
    qp.lb[0] = qp.ub[0] = x0[0];
    if (mi > 1) qp.lg[1] = qp.ug[1] = cx[1];
  }
}

/// Random strictly convex QP whose optimum `xstar` is known by construction: rows and bounds are made active (with
/// multipliers in [0.5, 1.5]) or inactive (slack >= 0.1) at a random point, at most n - neq - 1 of them active so the
/// active rows stay independent with probability one, and g is set so that the KKT conditions hold there.
/// H is positive definite, so `xstar` is the unique minimiser: every solver must find it.
template <class Qp, class X>
void random_qp_with_optimum(Qp& qp, X& xstar, std::mt19937& rng) {
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const int n = qp.nv(), me = qp.neq(), mi = qp.nin();
  random_hessian(qp, rng, 0.1);
  xstar.resize(n);
  for (int i = 0; i < n; ++i) xstar[i] = nd(rng);
  for (int r = 0; r < me; ++r)
    for (int j = 0; j < n; ++j) qp.A(r, j) = nd(rng);
  if (me > 0) qp.b = qp.A * xstar;
  for (int r = 0; r < mi; ++r)
    for (int j = 0; j < n; ++j) qp.C(r, j) = nd(rng);
  int free_slots = n - me - 1;
  // Returns the signed multiplier of a row with value v (negative: lower side active) and sets its bounds.
  auto make_row = [&](double v, double& lo, double& hi) {
    const double k = ud(rng);
    const bool active = free_slots > 0 && k < 0.5;
    lo = ud(rng) < 0.8 ? v - 0.1 - ud(rng) : -kInf;
    hi = ud(rng) < 0.8 ? v + 0.1 + ud(rng) : kInf;
    if (!active) return 0.0;
    --free_slots;
    if (k < 0.25) {
      lo = v;
      return -(0.5 + ud(rng));
    }
    hi = v;
    return 0.5 + ud(rng);
  };
  Eigen::VectorXd grad = -(qp.H * xstar);
  if (me > 0) {
    Eigen::VectorXd y(me);
    for (int r = 0; r < me; ++r) y[r] = nd(rng);
    grad -= qp.A.transpose() * y;
  }
  if (mi > 0) {
    const Eigen::VectorXd cx = qp.C * xstar;
    Eigen::VectorXd lam(mi);
    for (int r = 0; r < mi; ++r) lam[r] = make_row(cx[r], qp.lg[r], qp.ug[r]);
    grad -= qp.C.transpose() * lam;
  }
  for (int j = 0; j < n; ++j) grad[j] -= make_row(xstar[j], qp.lb[j], qp.ub[j]);
  qp.g = grad;
}

/// The known-optimum check every dense solver's tests run: these shapes (nv, neq, nin), this seed and this many
/// trials per shape, so that all solvers meet the same problems. Each must come within kKnownOptimumTol (relative to
/// max(1, |x*|_inf)) of the optimum, hence within 2 kKnownOptimumTol = 1e-8 of every other solver.
inline constexpr int kKnownOptimumShapes[5][3] = {{12, 3, 8}, {30, 18, 20}, {25, 4, 30}, {8, 0, 0}, {20, 0, 40}};
inline constexpr unsigned kKnownOptimumSeed = 7u;
inline constexpr int kKnownOptimumTrials = 10;
inline constexpr double kKnownOptimumTol = 5e-9;

/// |x - xstar|_inf / max(1, |xstar|_inf), the measure of the known-optimum checks.
template <class X, class Y>
double optimum_error(const X& x, const Y& xstar) {
  return (x - xstar).template lpNorm<Eigen::Infinity>() / std::max(1.0, xstar.template lpNorm<Eigen::Infinity>());
}

/// Rescales a QP and its known optimum as a badly posed copy of the same problem: x = D x', rows of A and C
/// multiplied by E_A, E_C and the cost by c, every factor 10^u with u uniform in [-span, span]. The optimum becomes
/// D^{-1} xstar; a solver that is not scale invariant meets data whose norms span up to 10^(4 span).
template <class Qp, class X>
void badly_scale(Qp& qp, X& xstar, std::mt19937& rng, double span) {
  std::uniform_real_distribution<double> ud(-span, span);
  const int n = qp.nv(), me = qp.neq(), mi = qp.nin();
  auto factor = [&] { return std::pow(10.0, ud(rng)); };
  Eigen::VectorXd d(n), ea(me), ec(mi);
  for (int j = 0; j < n; ++j) d[j] = factor();
  for (int r = 0; r < me; ++r) ea[r] = factor();
  for (int r = 0; r < mi; ++r) ec[r] = factor();
  const double c = factor();
  qp.H = c * d.asDiagonal() * qp.H * d.asDiagonal();
  qp.g = c * d.asDiagonal() * qp.g;
  if (me > 0) {
    qp.A = ea.asDiagonal() * qp.A * d.asDiagonal();
    qp.b = ea.asDiagonal() * qp.b;
  }
  if (mi > 0) qp.C = ec.asDiagonal() * qp.C * d.asDiagonal();
  for (int r = 0; r < mi; ++r) {
    if (finite_lower(qp.lg[r])) qp.lg[r] *= ec[r];
    if (finite_upper(qp.ug[r])) qp.ug[r] *= ec[r];
  }
  for (int j = 0; j < n; ++j) {
    if (finite_lower(qp.lb[j])) qp.lb[j] /= d[j];
    if (finite_upper(qp.ub[j])) qp.ub[j] /= d[j];
    xstar[j] /= d[j];
  }
}

/// The badly scaled problems every equilibrating solver is tested on (the same ones for each): eight problems
/// of shape (20, 3, 25) from `random_qp_with_optimum`, posed by `badly_scale` with span 3, one generator (seed 11)
/// in order. Each comes with its optimum.
struct BadlyScaled {
  DynQp qp;
  Eigen::VectorXd xstar;
};
inline constexpr int kBadlyScaledNv = 20, kBadlyScaledNeq = 3, kBadlyScaledNin = 25;
inline std::vector<BadlyScaled> badly_scaled_problems() {
  std::mt19937 rng(11u);
  std::vector<BadlyScaled> v;
  for (int t = 0; t < 8; ++t) {
    BadlyScaled b{DynQp(kBadlyScaledNv, kBadlyScaledNeq, kBadlyScaledNin), Eigen::VectorXd()};
    random_qp_with_optimum(b.qp, b.xstar, rng);
    badly_scale(b.qp, b.xstar, rng, 3.0);
    v.push_back(std::move(b));
  }
  return v;
}

/// Degenerate variant: rows tight at the feasible point x0, repeated rows, equal-sided rows, fixed variables, a
/// repeated (consistent) equality, and a semidefinite H of random rank on every third problem (then all variables
/// are boxed, so the problem stays bounded).
template <class Qp>
void random_degenerate_qp(Qp& qp, std::mt19937& rng, int variant) {
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const int n = qp.nv(), neq = qp.neq(), nin = qp.nin();
  const bool semidefinite = variant % 3 == 0;
  random_hessian(qp, rng, semidefinite ? 0.0 : 0.01, semidefinite ? 1 + static_cast<int>(rng() % n) : n);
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

/// x1 + x2 >= 3 with 0 <= x <= 1: no feasible point (inequality rows against bounds).
inline DynQp infeasible_rows_qp() {
  DynQp qp(2, 0, 1);
  qp.H.setIdentity();
  qp.C << 1.0, 1.0;
  qp.lg << 3.0;
  qp.lb.setZero();
  qp.ub.setOnes();
  return qp;
}

/// x1 + x2 = 1 and x1 + x2 = 2: contradictory equalities.
inline DynQp infeasible_equalities_qp() {
  DynQp qp(3, 2, 0);
  qp.H.setIdentity();
  qp.A << 1.0, 1.0, 0.0, 1.0, 1.0, 0.0;
  qp.b << 1.0, 2.0;
  return qp;
}

/// min 1/2 x1^2 - x2 - x3 s.t. x1 <= 1, x2 - x3 <= 1: unbounded below along x2 + x3 (singular H).
inline DynQp unbounded_qp() {
  DynQp qp(3, 0, 1);
  qp.H.setZero();
  qp.H(0, 0) = 1.0;
  qp.g << 0.0, -1.0, -1.0;
  qp.C << 0.0, 1.0, -1.0;
  qp.ug << 1.0;
  qp.ub[0] = 1.0;
  return qp;
}

}  // namespace legqp::test
