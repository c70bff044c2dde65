#pragma once
// Random feasible OCP QPs for the interior-point tests: a feasible trajectory first, then bounds around it.
#include <random>
#include <type_traits>

#include "legqp/qp/ocp_qp.hpp"

namespace legqp::test {

template <class M>
inline void random_fill(M& m, std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> d(-scale, scale);
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) m(i, j) = d(rng);
}

// A feasible point first, then bounds around it (some tight so that they become active), a gradient that
// pushes against them, and optionally inputs fixed by lbu == ubu with general rows that only see them.
template <class L>
inline void make_random(legqp::OcpQp<L>& qp, std::mt19937& rng, bool fix_inputs) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  random_fill(qp.x0, rng, 1.0);
  legqp::OcpSolution<L> feas;
  legqp::for_each_stage(
      [&](int k, auto& st, auto& s) {
        using St = std::remove_reference_t<decltype(st)>;
        random_fill(st.A, rng, 0.5);
        st.A.diagonal().array() += 0.8;
        random_fill(st.B, rng, 1.0);
        random_fill(st.b, rng, 0.3);
        legqp::Mat<St::nu + St::nx, St::nu + St::nx> M;
        random_fill(M, rng, 1.0);
        legqp::Mat<St::nu + St::nx, St::nu + St::nx> H = M * M.transpose() * 0.3;
        H.diagonal().array() += 0.05;
        st.R = H.template topLeftCorner<St::nu, St::nu>();
        st.S = H.template bottomLeftCorner<St::nx, St::nu>().transpose();
        st.Q = H.template bottomRightCorner<St::nx, St::nx>();
        random_fill(st.q, rng, 3.0);
        random_fill(st.r, rng, 3.0);
        random_fill(st.C, rng, 1.0);
        random_fill(st.D, rng, 1.0);
        random_fill(s.u, rng, 1.0);
        if (k == 0) {
          if constexpr (St::nx == legqp::OcpQp<L>::nx0) s.x = qp.x0;
        }
        (void)k;
      },
      qp.stages, feas.stages);
  legqp::for_each_step(
      [&](int, auto cur, auto nxt) {
        auto& [st, s] = cur;
        auto& [stn, sn] = nxt;
        (void)stn;
        sn.x = st.A * s.x + st.B * s.u + st.b;
      },
      qp.stages, feas.stages);
  legqp::for_each_stage(
      [&](int k, auto& st, auto& s) {
        using St = std::remove_reference_t<decltype(st)>;
        for (int i = 0; i < St::nbu; ++i) {
          const double v = s.u[st.idxbu[i]];
          if (fix_inputs && i == 0 && k % 2 == 0) {
            st.lbu[i] = st.ubu[i] = v;
            continue;
          }
          st.lbu[i] = v - 0.05 - uni(rng);
          st.ubu[i] = uni(rng) < 0.2 ? legqp::kInf : v + 0.05 + uni(rng);
        }
        for (int i = 0; i < St::nbx; ++i) {
          const double v = s.x[st.idxbx[i]];
          st.lbx[i] = uni(rng) < 0.2 ? -legqp::kInf : v - 0.05 - uni(rng);
          st.ubx[i] = v + 0.05 + uni(rng);
        }
        if (fix_inputs && k % 2 == 0 && St::ng > 0 && St::nbu > 0) {
          // Row 0 sees only the fixed input: its value is fixed (0 <= 0 for a swing leg's friction row).
          st.C.row(0).setZero();
          st.D.row(0).setZero();
          st.D(0, st.idxbu[0]) = 1.0;
          if (k == 0) st.C.row(0).setZero();
        }
        const legqp::Vec<St::ng> g = st.C * s.x + st.D * s.u;
        for (int i = 0; i < St::ng; ++i) {
          st.lg[i] = uni(rng) < 0.3 ? -legqp::kInf : g[i] - 0.05 - uni(rng);
          st.ug[i] = g[i] + 0.05 + uni(rng);
        }
        if (fix_inputs && k % 2 == 0 && St::ng > 0 && St::nbu > 0) st.ug[0] = g[0];
      },
      qp.stages, feas.stages);
}

}  // namespace legqp::test
