// Consumer of an installed legqp: builds two small QPs whose optimum is known in closed form and checks
// that the shared KKT residual accepts the optimum and rejects a perturbed point.
#include <legqp/legqp.hpp>

#include <cstdio>

namespace {

bool check(bool ok, const char* what) {
  if (!ok) std::fprintf(stderr, "legqp consumer: FAILED: %s\n", what);
  return ok;
}

// min 1/2 |x|^2 - 1'x  s.t.  x0 + x1 = 1:  x = (1/2, 1/2), y = 1/2 (stationarity x - 1 + y = 0).
bool dense_case() {
  legqp::DenseQp<2, 1, 0> qp;
  qp.H.setIdentity();
  qp.g << -1.0, -1.0;
  qp.A << 1.0, 1.0;
  qp.b << 1.0;
  legqp::DenseSolution<2, 1, 0> sol;
  sol.x << 0.5, 0.5;
  sol.y << 0.5;
  bool ok = check(legqp::validate(qp) == legqp::DataCheck::kValid, "dense validate");
  ok &= check(legqp::kkt_residual(qp, sol).max() < 1e-14, "dense optimum residual");
  sol.x[0] += 1e-3;
  ok &= check(legqp::kkt_residual(qp, sol).max() > 1e-4, "dense perturbed residual");
  return ok;
}

// One step from a given x0: min 1/2 u'u + c'x1 with x1 = A x0 + B u + b. Then pi0 = c and u = -B'c.
bool ocp_case() {
  using L = legqp::UniformOcpLayout<1, 2, 2, 1, 1, 0>;
  legqp::OcpQp<L> qp;
  auto& s0 = qp.stage<0>();
  auto& s1 = qp.stage<1>();
  s0.A << 1.0, 0.1, 0.0, 1.0;
  s0.B << 0.0, 0.1;
  s0.b << 0.0, -0.05;
  s0.R << 1.0;
  s0.lbu << -10.0;
  s0.ubu << 10.0;
  s1.q << 0.5, 2.0;
  qp.x0 << 1.0, -1.0;

  legqp::OcpSolution<L> sol;
  auto& z0 = sol.stage<0>();
  auto& z1 = sol.stage<1>();
  z0.x = qp.x0;
  z0.pi = s1.q;
  z0.u = -s0.B.transpose() * s1.q;
  z1.x = s0.A * z0.x + s0.B * z0.u + s0.b;
  bool ok = check(legqp::validate(qp) == legqp::DataCheck::kValid, "ocp validate");
  ok &= check(legqp::kkt_residual(qp, sol).max() < 1e-14, "ocp optimum residual");
  z0.u[0] += 1e-3;
  ok &= check(legqp::kkt_residual(qp, sol).max() > 1e-5, "ocp perturbed residual");
  return ok;
}

}  // namespace

int main() {
  bool ok = check(LEGQP_VERSION_MAJOR == 0 && LEGQP_VERSION_MINOR == 1, "version macros");
  ok &= dense_case();
  ok &= ocp_case();
  if (ok) std::printf("legqp consumer: ok\n");
  return ok ? 0 : 1;
}
