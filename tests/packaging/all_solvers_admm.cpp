// Consumer of an installed legqp, built with the other compiler than the test suite: OcpAdmm on the small OCP of
// small_ocp.hpp, at the contract's tolerance with polish, solved to a KKT point of the problem, cold and warm.
#include <legqp/legqp.hpp>

#include <cstdio>

#include "consumer_check.hpp"
#include "small_ocp.hpp"

namespace {

using legqp_consumer::report;

bool admm_paths() {
  legqp::OcpQp<legqp_consumer::Layout> qp;
  legqp_consumer::fill(qp);
  legqp::AdmmSettings as;
  as.eps_abs = as.eps_rel = 1e-7;
  as.polish = true;
  legqp::OcpAdmm<legqp::OcpQp<legqp_consumer::Layout>> admm(as);
  legqp::OcpSolution<legqp_consumer::Layout> sol;
  bool ok = report(admm.solve(qp, sol).status == legqp::Status::kSolved, "OcpAdmm");
  ok &= report(legqp::kkt_residual(qp, sol).max() < 1e-6, "OcpAdmm KKT");
  qp.x0[0] = 0.9;  // a new initial state: the warm start from the last solution must land on the new optimum
  ok &= report(admm.solve(qp, sol, legqp::WarmStart::kPrimalDual).status == legqp::Status::kSolved, "OcpAdmm warm");
  ok &= report(legqp::kkt_residual(qp, sol).max() < 1e-6, "OcpAdmm warm KKT");
  return ok;
}

}  // namespace

int main() {
  const bool ok = admm_paths();
  if (ok) std::printf("legqp consumer: OcpAdmm ok\n");
  return ok ? 0 : 1;
}
