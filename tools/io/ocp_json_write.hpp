#pragma once
// Writer of the stage-wise OCP QP JSON format (../shared/data/ocp/FORMAT.md): the inverse of ocp_json.hpp's
// reader, one problem per call, for recording the QPs of a closed-loop run (legqp-walk --record, one per line).
// A problem whose x_0 is data (OcpQp::nx0 > 0, as ConvexMpc builds it) is written with x_0 eliminated, as the
// format wants: stage 0 gets nx = 0, b_0 += A_0 x_0, r_0 += S_0 x_0 and the general rows' sides move by C_0 x_0
// (the constant 1/2 x_0' Q_0 x_0 + q_0' x_0 is dropped, as the format's obj_qp drops constants).

#include <nlohmann/json.hpp>

#include "legqp/core/numeric.hpp"
#include "legqp/qp/ocp_qp.hpp"
#include "ocp_json.hpp"  // kOcpFileInfinity

namespace legqp::io {

namespace detail {
template <class M>
nlohmann::json matrix_json(const M& m) {
  nlohmann::json a = nlohmann::json::array();
  if (m.rows() == 0 || m.cols() == 0) return a;  // zero-size blocks as []
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    a.push_back(std::move(row));
  }
  return a;
}
template <class V>
nlohmann::json vector_json(const V& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}
/// A bound vector with its infinite entries written as +-1e9 (the reference format's marker, kOcpFileInfinity).
template <class V>
nlohmann::json bound_json(const V& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i)
    a.push_back(v[i] >= kInfBound ? kOcpFileInfinity : (v[i] <= -kInfBound ? -kOcpFileInfinity : v[i]));
  return a;
}
template <class V>
nlohmann::json mask_json(const V& v, bool lower) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(lower ? (finite_lower(v[i]) ? 1 : 0) : (finite_upper(v[i]) ? 1 : 0));
  return a;
}
}  // namespace detail

/// The problem as one JSON document of the OCP format (sizes, stages; no solutions). With `eliminate_x0`
/// (the format's version-1 convention) a given x_0 is folded into stage 0; without it stage 0 keeps its states
/// and the document a top-level `x0`, which the reader of ocp_json.hpp loads into a layout whose stage 0 has
/// them (the MPC's own, `MpcLayout<N>`).
template <class Layout>
nlohmann::json ocp_qp_to_json(const OcpQp<Layout>& qp, bool eliminate_x0 = true) {
  using nlohmann::json;
  json doc = json::object();
  json stages = json::array();
  const bool eliminate = eliminate_x0 && OcpQp<Layout>::nx0 > 0;
  int nx = 0, nu = 0, ng = 0;
  for_each_stage(
      [&](int k, const auto& st) {
        using St = std::remove_cvref_t<decltype(st)>;
        json s = json::object();
        const bool first = eliminate && k == 0;
        s["nx"] = first ? 0 : St::nx;
        s["nu"] = St::nu;
        s["nbu"] = St::nbu;
        s["nbx"] = first ? 0 : St::nbx;
        s["ng"] = St::ng;
        nu = std::max(nu, St::nu);
        ng = std::max(ng, St::ng);
        if (!first) nx = std::max(nx, St::nx);
        if (first) {
          const auto& x0 = qp.x0;
          s["Q"] = json::array();
          s["S"] = json::array();
          s["q"] = json::array();
          s["C"] = json::array();
          s["r"] = detail::vector_json(Vec<St::nu>(st.r + st.S * x0));
          Vec<St::ng> cx = st.C * x0;
          Vec<St::ng> lg = st.lg - cx, ug = st.ug - cx;
          s["lg"] = detail::bound_json(lg);
          s["ug"] = detail::bound_json(ug);
          s["lg_mask"] = detail::mask_json(lg, true);
          s["ug_mask"] = detail::mask_json(ug, false);
          s["idxbx"] = json::array();
          s["lbx"] = json::array();
          s["ubx"] = json::array();
          if constexpr (St::nx_next > 0) {
            s["A"] = json::array();
            s["B"] = detail::matrix_json(st.B);
            s["b"] = detail::vector_json(Vec<St::nx_next>(st.b + st.A * x0));
          }
        } else {
          s["Q"] = detail::matrix_json(st.Q);
          s["S"] = detail::matrix_json(st.S);
          s["q"] = detail::vector_json(st.q);
          s["C"] = detail::matrix_json(st.C);
          s["r"] = detail::vector_json(st.r);
          s["lg"] = detail::bound_json(st.lg);
          s["ug"] = detail::bound_json(st.ug);
          s["lg_mask"] = detail::mask_json(st.lg, true);
          s["ug_mask"] = detail::mask_json(st.ug, false);
          s["idxbx"] = st.idxbx;
          s["lbx"] = detail::bound_json(st.lbx);
          s["ubx"] = detail::bound_json(st.ubx);
          if constexpr (St::nx_next > 0) {
            s["A"] = detail::matrix_json(st.A);
            s["B"] = detail::matrix_json(st.B);
            s["b"] = detail::vector_json(st.b);
          }
        }
        s["R"] = detail::matrix_json(st.R);
        s["D"] = detail::matrix_json(st.D);
        s["idxbu"] = st.idxbu;
        s["lbu"] = detail::bound_json(st.lbu);
        s["ubu"] = detail::bound_json(st.ubu);
        stages.push_back(std::move(s));
      },
      qp.stages);
  doc["N"] = Layout::num_stages - 1;
  doc["nx"] = nx;
  doc["nu"] = nu;
  doc["ng"] = ng;
  doc["stages"] = std::move(stages);
  if (!eliminate && OcpQp<Layout>::nx0 > 0) doc["x0"] = detail::vector_json(qp.x0);
  return doc;
}

}  // namespace legqp::io
