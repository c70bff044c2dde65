// Consumer of an installed legqp, built with the other compiler than the test suite (g++ when the suite uses
// clang++): every dense solver policy on one small QP whose optimum is known, so that each solver's code is
// instantiated, warning-free at -Wall -Wextra -Werror, and correct under that compiler too. (The OCP solvers and
// condensing are in all_solvers_ocp.cpp: two programs, so the consumer build runs in parallel.)
#include <legqp/legqp.hpp>

#include <cmath>
#include <cstdio>

#include "consumer_check.hpp"

namespace {

using legqp_consumer::report;

// min 1/2 |x|^2 - x0 - x1  s.t.  x0 + x1 = 1,  x0 <= 0.2:  x = (0.2, 0.8), objective -0.66.
using SmallQp = legqp::DenseQp<2, 1, 1>;
SmallQp small_dense_qp() {
  SmallQp qp;
  qp.H.setIdentity();
  qp.g << -1.0, -1.0;
  qp.A << 1.0, 1.0;
  qp.b << 1.0;
  qp.C << 1.0, 0.0;
  qp.lg << -legqp::kInf;
  qp.ug << 0.2;
  qp.lb.setConstant(-legqp::kInf);
  qp.ub.setConstant(legqp::kInf);
  return qp;
}

template <template <class> class Solver>
bool dense_solver(const char* name, typename Solver<SmallQp>::Settings settings = {}) {
  const SmallQp qp = small_dense_qp();
  Solver<SmallQp> solver(2, 1, 1, settings);
  legqp::DenseSolution<2, 1, 1> sol;
  const legqp::SolveInfo info = solver.solve(qp, sol);
  const bool ok = info.status == legqp::Status::kSolved && std::abs(sol.x[0] - 0.2) < 1e-5 &&
                  std::abs(sol.x[1] - 0.8) < 1e-5;
  return report(ok, name);
}

}  // namespace

int main() {
  bool ok = dense_solver<legqp::DenseIpm>("DenseIpm", legqp::IpmSettings::for_mode(legqp::IpmMode::kBalance));
  ok &= dense_solver<legqp::DualActiveSet>("DualActiveSet");
  ok &= dense_solver<legqp::GoldfarbIdnani>("GoldfarbIdnani");
  ok &= dense_solver<legqp::ProxAlm>("ProxAlm");
  ok &= dense_solver<legqp::OnlineActiveSet>("OnlineActiveSet", legqp::OnlineActiveSetSettings::defaults());
  legqp::AdmmSettings as;
  as.eps_abs = as.eps_rel = 1e-8;
  as.polish = true;
  ok &= dense_solver<legqp::DenseAdmm>("DenseAdmm", as);
  if (ok) std::printf("legqp consumer: every dense solver ok\n");
  return ok ? 0 : 1;
}
