#pragma once
// The small OCP the consumer's OCP programs solve (a double integrator over 5 steps, input boxes), shared so that
// each solver family is its own program (translation unit) and the consumer's build runs them side by side.
#include <legqp/legqp.hpp>

namespace legqp_consumer {

using Layout = legqp::UniformOcpLayout<5, 2, 2, 1, 1, 0>;
inline void fill(legqp::OcpQp<Layout>& qp) {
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

}  // namespace legqp_consumer
