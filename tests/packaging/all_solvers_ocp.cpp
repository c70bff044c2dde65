// Consumer of an installed legqp, built with the other compiler than the test suite: RiccatiIpm and both
// condensings on a small OCP, the sparse, partially and fully condensed paths reaching the same objective
// (OcpAdmm is all_solvers_admm.cpp, the dense solvers all_solvers_dense.cpp).
#include <legqp/legqp.hpp>

#include <cmath>
#include <cstdio>

#include "consumer_check.hpp"
#include "small_ocp.hpp"

namespace {

using legqp_consumer::report;

// A 5-step OCP with 2 states and 1 boxed input, solved sparse, partially condensed and fully condensed: the
// three paths must reach the same objective.
using legqp_consumer::fill;
using legqp_consumer::Layout;

bool ocp_paths() {
  legqp::OcpQp<Layout> qp;
  fill(qp);
  legqp::RiccatiIpm<legqp::OcpQp<Layout>> ipm(legqp::IpmSettings::for_mode(legqp::IpmMode::kBalance));
  legqp::OcpSolution<Layout> sol;
  bool ok = report(ipm.solve(qp, sol).status == legqp::Status::kSolved, "RiccatiIpm");
  const double f = legqp::objective(qp, sol);
  ok &= report(legqp::kkt_residual(qp, sol).max() < 1e-8, "RiccatiIpm KKT");

  using Partial = legqp::PartialCondensing<Layout, 2>;
  Partial partial;
  typename Partial::Target cqp;
  typename Partial::TargetSolution csol;
  partial.condense(qp, cqp);
  legqp::RiccatiIpm<typename Partial::Target> cipm(legqp::IpmSettings::for_mode(legqp::IpmMode::kBalance));
  ok &= report(cipm.solve(cqp, csol).status == legqp::Status::kSolved, "RiccatiIpm, Np = 2");
  partial.expand(qp, csol, sol);
  ok &= report(std::abs(legqp::objective(qp, sol) - f) < 1e-8 * (1 + std::abs(f)), "Np = 2 objective");

  using Full = legqp::FullCondensing<Layout>;
  Full full;
  typename Full::Target dqp;
  typename Full::TargetSolution dsol;
  full.condense(qp, dqp);
  legqp::DualActiveSet<typename Full::Target> das;
  ok &= report(das.solve(dqp, dsol).status == legqp::Status::kSolved, "DualActiveSet, Np = 0");
  full.expand(qp, dsol, sol);
  ok &= report(std::abs(legqp::objective(qp, sol) - f) < 1e-8 * (1 + std::abs(f)), "Np = 0 objective");
  return ok;
}

}  // namespace

int main() {
  const bool ok = ocp_paths();
  if (ok) std::printf("legqp consumer: RiccatiIpm and condensing ok\n");
  return ok ? 0 : 1;
}
