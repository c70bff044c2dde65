// One cycle of the convex MPC of a trotting Go2: build the QP, solve it with the Riccati interior-point
// solver, read the forces. The formulation is in docs/mpc.md.
#include <cstdio>
#include <memory>

#include "legqp/mpc/srbd_mpc.hpp"
#include "legqp/qp/kkt.hpp"
#include "legqp/solvers/ocp/riccati_ipm.hpp"

int main() {
  constexpr int N = 10;  // 10 steps of 50 ms: one trot cycle
  using Builder = legqp::SrbdMpcBuilder<N>;
  using Qp = Builder::Problem;
  const Builder builder;  // Go2 parameters and the "move" weights
  const double dt = builder.params().dt, height = 0.30, vx = 0.5;

  // 1. What the estimator and the gait planner would give: state, reference, contacts, footholds.
  Builder::Input in;
  in.x0 << 0, 0, 0, 0, 0, height, 0, 0, 0, vx, 0, 0, 9.8067;  // trotting at vx, 30 cm high
  in.yaw = in.x0[2];                                         // A is linearised at the current yaw
  for (int k = 0; k <= N; ++k) {                             // walk forward at vx
    in.xref[k] = in.x0;
    in.xref[k][3] = vx * dt * k;
    in.xref[k][9] = vx;
  }
  // Nominal shoulder positions (body frame) of FL, FR, RL, RR.
  const legqp::Vec<3> shoulder[4] = {
      {0.167, 0.1738, 0.0}, {0.167, -0.1738, 0.0}, {-0.197, 0.1738, 0.0}, {-0.197, -0.1738, 0.0}};
  for (int k = 0; k < N; ++k) {
    // Trot (period 0.5 s, duty 0.5): FL + RR in stance for 5 steps, then FR + RL.
    const bool first_pair = (k / 5) % 2 == 0;
    in.contact[k] = {first_pair, !first_pair, !first_pair, first_pair};
    // A foot lands under its shoulder as the body passes mid-stance, and stays there.
    const int mid_stance = (k / 5) * 5 + 2;
    for (int i = 0; i < 4; ++i) {
      in.p_foot[k][i] = legqp::Vec<3>(vx * dt * mid_stance, 0.0, 0.0) + shoulder[i];  // on the ground, z = 0
    }
  }

  // 2. The QP: 10 stages of 13 states and 12 forces, x0 given. Large: keep it on the heap.
  auto qp = std::make_unique<Qp>();
  builder.build(in, *qp);  // next cycles: set_vectors() when A, B and the weights are unchanged

  // 3. Solve. The solver owns all its memory; solve() does not allocate.
  auto solver = std::make_unique<legqp::RiccatiIpm<Qp>>(legqp::IpmSettings::for_mode(legqp::IpmMode::kBalance));
  auto sol = std::make_unique<Builder::Solution>();
  const legqp::SolveInfo info = solver->solve(*qp, *sol);

  // 4. Results: u_0 is what the whole-body controller receives.
  std::printf("status %s, %d iterations, %.0f us\n", legqp::to_string(info.status).data(), info.iterations,
              1e6 * info.solve_time_s);
  const auto& u0 = sol->stage<0>().u;
  const char* legs[4] = {"FL", "FR", "RL", "RR"};
  for (int i = 0; i < 4; ++i)
    std::printf("  f_%s = (%7.2f, %7.2f, %7.2f) N\n", legs[i], u0[3 * i], u0[3 * i + 1], u0[3 * i + 2]);
  const legqp::KktResidual res = legqp::kkt_residual(*qp, *sol);  // judged on the problem as built
  std::printf("KKT residual: stat %.1e, eq %.1e, ineq %.1e, comp %.1e\n", res.stat, res.eq, res.ineq, res.comp);
  std::printf("tracking cost %.4f\n", builder.tracking_cost(*qp, *sol, in));
  return info.ok() ? 0 : 1;
}
