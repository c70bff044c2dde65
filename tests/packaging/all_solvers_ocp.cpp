// Consumer of an installed legqp, built with the other compiler than the test suite: the OCP solvers
// (RiccatiIpm, OcpAdmm) and both condensings on a small OCP, the sparse, partially and fully condensed paths
// reaching the same objective (the dense solvers are in all_solvers_dense.cpp).
#include <legqp/legqp.hpp>

#include <cmath>
#include <cstdio>

#include "consumer_check.hpp"

namespace {

using legqp_consumer::report;

// A 5-step OCP with 2 states and 1 boxed input, solved sparse, partially condensed and fully condensed: the
// three paths must reach the same objective.
using Layout = legqp::UniformOcpLayout<5, 2, 2, 1, 1, 0>;
void fill(legqp::OcpQp<Layout>& qp) {
  legqp::for_each_step(
      [](int, auto cur, auto) {
        auto& st = std::get<0>(cur);
        st.A << 1.0, 0.1, 0.0, 1.0;
        st.B << 0.005, 0.1;
      },
      qp.stages);
  legqp::for_each_stage(
      [](int, auto& st) {
        st.Q.setIdentity();
        st.R.setConstant(0.1);
        st.lbu.setConstant(-0.5);
        st.ubu.setConstant(0.5);
      },
      qp.stages);
  qp.x0 << 1.0, 0.0;
}

bool ocp_paths() {
  legqp::OcpQp<Layout> qp;
  fill(qp);
  legqp::RiccatiIpm<legqp::OcpQp<Layout>> ipm(legqp::IpmSettings::for_mode(legqp::IpmMode::kBalance));
  legqp::OcpSolution<Layout> sol;
  bool ok = report(ipm.solve(qp, sol).status == legqp::Status::kSolved, "RiccatiIpm");
  const double f = legqp::objective(qp, sol);
  ok &= report(legqp::kkt_residual(qp, sol).max() < 1e-8, "RiccatiIpm KKT");

  legqp::AdmmSettings as;
  as.eps_abs = as.eps_rel = 1e-7;
  as.polish = true;
  legqp::OcpAdmm<legqp::OcpQp<Layout>> admm(as);
  ok &= report(admm.solve(qp, sol).status == legqp::Status::kSolved, "OcpAdmm");
  ok &= report(std::abs(legqp::objective(qp, sol) - f) < 1e-6 * (1 + std::abs(f)), "OcpAdmm objective");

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
  if (ok) std::printf("legqp consumer: OCP solvers and condensing ok\n");
  return ok ? 0 : 1;
}
