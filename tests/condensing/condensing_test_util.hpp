#pragma once
// Test-side tools for condensing: OCP QPs as dynamic per-stage data, a brute-force condensing by explicit
// simulation of the block's affine map (O(L^3), no recursion shared with the library), an equality-constrained
// KKT solve of any OCP QP (rows with lower == upper are the active ones). Random problems: random_ocp.hpp
// (tests/support), RandomOcpOptions::condensing().

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "legqp/qp/dense_qp.hpp"
#include "legqp/qp/kkt.hpp"
#include "legqp/qp/ocp_qp.hpp"
#include "random_ocp.hpp"

namespace legqp::test {

using Eigen::MatrixXd;
using Eigen::VectorXd;

struct DynStage {
  int nx = 0, nu = 0;
  MatrixXd A, B, Q, S, R, C, D;
  VectorXd b, q, r, lbu, ubu, lbx, ubx, lg, ug;
  std::vector<int> idxbu, idxbx;
};

struct DynStageSol {
  VectorXd u, x, pi, lam_lbu, lam_ubu, lam_lbx, lam_ubx, lam_lg, lam_ug;
};

template <class L>
std::vector<DynStage> to_dyn(const OcpQp<L>& qp) {
  std::vector<DynStage> out(L::num_stages);
  for_each_stage(
      [&](int k, const auto& s) {
        DynStage& d = out[k];
        d.nx = static_cast<int>(s.Q.rows());
        d.nu = static_cast<int>(s.R.rows());
        d.A = s.A, d.B = s.B, d.Q = s.Q, d.S = s.S, d.R = s.R, d.C = s.C, d.D = s.D;
        d.b = s.b, d.q = s.q, d.r = s.r, d.lbu = s.lbu, d.ubu = s.ubu, d.lbx = s.lbx, d.ubx = s.ubx;
        d.lg = s.lg, d.ug = s.ug;
        d.idxbu.assign(s.idxbu.begin(), s.idxbu.end());
        d.idxbx.assign(s.idxbx.begin(), s.idxbx.end());
      },
      qp.stages);
  return out;
}

template <class L>
std::vector<DynStageSol> to_dyn(const OcpSolution<L>& sol) {
  std::vector<DynStageSol> out(L::num_stages);
  for_each_stage(
      [&](int k, const auto& s) {
        DynStageSol& d = out[k];
        d.u = s.u, d.x = s.x, d.pi = s.pi, d.lam_lbu = s.lam_lbu, d.lam_ubu = s.lam_ubu;
        d.lam_lbx = s.lam_lbx, d.lam_ubx = s.lam_ubx, d.lam_lg = s.lam_lg, d.lam_ug = s.lam_ug;
      },
      sol.stages);
  return out;
}

template <class L>
void from_dyn(const std::vector<DynStageSol>& in, OcpSolution<L>& sol) {
  for_each_stage(
      [&](int k, auto& s) {
        const DynStageSol& d = in[k];
        s.u = d.u, s.x = d.x, s.pi = d.pi, s.lam_lbu = d.lam_lbu, s.lam_ubu = d.lam_ubu;
        s.lam_lbx = d.lam_lbx, s.lam_ubx = d.lam_ubx, s.lam_lg = d.lam_lg, s.lam_ug = d.lam_ug;
      },
      sol.stages);
}

/// The paper's block lengths, written out independently of the library.
inline std::vector<int> block_lengths(int N, int Np) {
  std::vector<int> len(Np, N / Np);
  for (int b = 0; b < N % Np; ++b) ++len[b];
  return len;
}

inline double shifted(double bound, double s) { return std::abs(bound) >= kInfBound ? bound : bound - s; }

/// One condensed chain by brute force. keep_x: x_{k0} is a variable (partial); else x_{k0} = x0 is data and the
/// chain runs to the terminal stage (full condensing).
struct BruteChain {
  DynStage st;       // condensed stage (for full condensing: R is H, r is g, D is the row matrix)
  double offset = 0;
};

inline BruteChain brute_chain(const std::vector<DynStage>& s, int k0, int L, bool keep_x, const VectorXd& x0) {
  const int nxf = keep_x ? s[k0].nx : 0;
  const int nu = s[k0].nu;
  const int nv = nxf + L * nu;
  const bool term = !keep_x;
  const int last = term ? L : L - 1;  // last chain stage that contributes cost and rows
  // Affine maps x_j = Tx[j] v + tx[j], u_j = Tu[j] v over v = [x_{k0}; u_0..u_{L-1}].
  std::vector<MatrixXd> Tx(L + 1), Tu(L);
  std::vector<VectorXd> tx(L + 1);
  Tx[0] = MatrixXd::Zero(s[k0].nx, nv);
  tx[0] = VectorXd::Zero(s[k0].nx);
  if (keep_x) {
    Tx[0].leftCols(nxf).setIdentity();
  } else {
    tx[0] = x0;
  }
  for (int j = 0; j < L; ++j) {
    Tu[j] = MatrixXd::Zero(nu, nv);
    Tu[j].block(0, nxf + j * nu, nu, nu).setIdentity();
    const DynStage& a = s[k0 + j];
    Tx[j + 1] = a.A * Tx[j] + a.B * Tu[j];
    tx[j + 1] = a.A * tx[j] + a.b;
  }
  MatrixXd H = MatrixXd::Zero(nv, nv);
  VectorXd g = VectorXd::Zero(nv);
  double off = 0;
  int ng = 0, nbx = 0;
  for (int j = 0; j <= last; ++j) {
    const DynStage& a = s[k0 + j];
    MatrixXd Tz(a.nu + a.nx, nv);
    VectorXd tz(a.nu + a.nx);
    if (a.nu > 0) {
      Tz.topRows(a.nu) = Tu[j];
      tz.head(a.nu).setZero();
    }
    Tz.bottomRows(a.nx) = Tx[j];
    tz.tail(a.nx) = tx[j];
    MatrixXd Hs(a.nu + a.nx, a.nu + a.nx);
    Hs << a.R, a.S, a.S.transpose(), a.Q;
    VectorXd gs(a.nu + a.nx);
    gs << a.r, a.q;
    // With x_0 kept, its own (x_0) terms stay as they are; the brute force handles them like all others.
    H += Tz.transpose() * Hs * Tz;
    g += Tz.transpose() * (Hs * tz + gs);
    off += 0.5 * tz.dot(Hs * tz) + gs.dot(tz);
    ng += static_cast<int>(a.C.rows());
    if (j >= 1) nbx += static_cast<int>(a.idxbx.size());
  }
  BruteChain out;
  DynStage& c = out.st;
  c.nx = nxf;
  c.nu = L * nu;
  c.Q = H.topLeftCorner(nxf, nxf);
  c.S = H.bottomLeftCorner(L * nu, nxf);
  c.R = H.bottomRightCorner(L * nu, L * nu);
  c.q = g.head(nxf);
  c.r = g.tail(L * nu);
  out.offset = off;
  if (!term) {
    c.A = Tx[L].leftCols(nxf);
    c.B = Tx[L].rightCols(L * nu);
    c.b = tx[L];
  }
  MatrixXd rows = MatrixXd::Zero(ng + nbx, nv);
  c.lg.resize(ng + nbx);
  c.ug.resize(ng + nbx);
  int r = 0;
  for (int j = 0; j <= last; ++j) {
    const DynStage& a = s[k0 + j];
    const int m = static_cast<int>(a.C.rows());
    if (m == 0) continue;
    MatrixXd Dj = a.C * Tx[j];
    if (a.nu > 0) Dj += a.D * Tu[j];
    rows.middleRows(r, m) = Dj;
    VectorXd sh = a.C * tx[j];
    for (int i = 0; i < m; ++i) {
      c.lg[r + i] = shifted(a.lg[i], sh[i]);
      c.ug[r + i] = shifted(a.ug[i], sh[i]);
    }
    r += m;
  }
  for (int j = 1; j <= last; ++j) {
    const DynStage& a = s[k0 + j];
    for (std::size_t i = 0; i < a.idxbx.size(); ++i, ++r) {
      rows.row(r) = Tx[j].row(a.idxbx[i]);
      c.lg[r] = shifted(a.lbx[i], tx[j][a.idxbx[i]]);
      c.ug[r] = shifted(a.ubx[i], tx[j][a.idxbx[i]]);
    }
  }
  c.C = rows.leftCols(nxf);
  c.D = rows.rightCols(L * nu);
  for (int j = 0; j < L; ++j) {
    const DynStage& a = s[k0 + j];
    for (std::size_t i = 0; i < a.idxbu.size(); ++i) {
      c.idxbu.push_back(j * nu + a.idxbu[i]);
      c.lbu.conservativeResize(c.lbu.size() + 1);
      c.ubu.conservativeResize(c.ubu.size() + 1);
      c.lbu[c.lbu.size() - 1] = a.lbu[i];
      c.ubu[c.ubu.size() - 1] = a.ubu[i];
    }
  }
  c.idxbx = s[k0].idxbx;
  c.lbx = s[k0].lbx;
  c.ubx = s[k0].ubx;
  return out;
}

/// Equality-constrained solve of an OCP QP: the rows whose two sides are equal are enforced, all others ignored
/// (the caller makes them inactive). x_0 is data. Returns false if the KKT matrix is singular.
inline bool solve_equality_ocp(const std::vector<DynStage>& s, const VectorXd& x0, std::vector<DynStageSol>& sol) {
  const int K = static_cast<int>(s.size());
  std::vector<int> ou(K), ox(K);
  int nz = 0;
  for (int k = 0; k < K; ++k) {
    ou[k] = nz;
    nz += s[k].nu;
    ox[k] = nz;
    if (k > 0) nz += s[k].nx;
  }
  struct Row {
    VectorXd a;
    double e;
    int k, kind, i;  // kind 0 dynamics (i = component), 1 general, 2 input box, 3 state box
  };
  std::vector<Row> rows;
  MatrixXd H = MatrixXd::Zero(nz, nz);
  VectorXd g = VectorXd::Zero(nz);
  auto xcols = [&](int k) { return k == 0 ? -1 : ox[k]; };
  for (int k = 0; k < K; ++k) {
    const DynStage& a = s[k];
    H.block(ou[k], ou[k], a.nu, a.nu) += a.R;
    g.segment(ou[k], a.nu) += a.r;
    if (k == 0) {
      g.segment(ou[k], a.nu) += a.S * x0;
    } else {
      H.block(ox[k], ox[k], a.nx, a.nx) += a.Q;
      H.block(ou[k], ox[k], a.nu, a.nx) += a.S;
      H.block(ox[k], ou[k], a.nx, a.nu) += a.S.transpose();
      g.segment(ox[k], a.nx) += a.q;
    }
    if (k + 1 < K) {
      for (int i = 0; i < a.A.rows(); ++i) {
        Row r{VectorXd::Zero(nz), -a.b[i], k, 0, i};
        // Rows of a matrix without columns (nu or nx = 0) are not taken: Eigen offsets a null pointer there.
        if (a.nu > 0) r.a.segment(ou[k], a.nu) = a.B.row(i).transpose();
        if (a.nx > 0 && k == 0) {
          r.e -= a.A.row(i).dot(x0);
        } else if (a.nx > 0) {
          r.a.segment(ox[k], a.nx) = a.A.row(i).transpose();
        }
        r.a[ox[k + 1] + i] -= 1.0;
        rows.push_back(r);
      }
    }
    for (int i = 0; i < a.C.rows(); ++i) {
      if (a.lg[i] != a.ug[i]) continue;
      Row r{VectorXd::Zero(nz), a.lg[i], k, 1, i};
      if (a.nu > 0) r.a.segment(ou[k], a.nu) = a.D.row(i).transpose();
      if (a.nx > 0 && k == 0) {
        r.e -= a.C.row(i).dot(x0);
      } else if (a.nx > 0) {
        r.a.segment(ox[k], a.nx) = a.C.row(i).transpose();
      }
      rows.push_back(r);
    }
    for (std::size_t i = 0; i < a.idxbu.size(); ++i) {
      if (a.lbu[i] != a.ubu[i]) continue;
      Row r{VectorXd::Zero(nz), a.lbu[i], k, 2, static_cast<int>(i)};
      r.a[ou[k] + a.idxbu[i]] = 1.0;
      rows.push_back(r);
    }
    for (std::size_t i = 0; i < a.idxbx.size(); ++i) {
      if (a.lbx[i] != a.ubx[i] || xcols(k) < 0) continue;
      Row r{VectorXd::Zero(nz), a.lbx[i], k, 3, static_cast<int>(i)};
      r.a[ox[k] + a.idxbx[i]] = 1.0;
      rows.push_back(r);
    }
  }
  const int m = static_cast<int>(rows.size());
  MatrixXd KKT = MatrixXd::Zero(nz + m, nz + m);
  VectorXd rhs(nz + m);
  KKT.topLeftCorner(nz, nz) = H;
  rhs.head(nz) = -g;
  for (int i = 0; i < m; ++i) {
    KKT.block(0, nz + i, nz, 1) = rows[i].a;
    KKT.block(nz + i, 0, 1, nz) = rows[i].a.transpose();
    rhs[nz + i] = rows[i].e;
  }
  Eigen::FullPivLU<MatrixXd> lu(KKT);
  if (!lu.isInvertible()) return false;
  const VectorXd z = lu.solve(rhs);
  sol.assign(K, DynStageSol{});
  for (int k = 0; k < K; ++k) {
    const DynStage& a = s[k];
    DynStageSol& o = sol[k];
    o.u = z.segment(ou[k], a.nu);
    o.x = k == 0 ? x0 : VectorXd(z.segment(ox[k], a.nx));
    o.pi = VectorXd::Zero(a.A.rows());
    o.lam_lbu = o.lam_ubu = VectorXd::Zero(static_cast<int>(a.idxbu.size()));
    o.lam_lbx = o.lam_ubx = VectorXd::Zero(static_cast<int>(a.idxbx.size()));
    o.lam_lg = o.lam_ug = VectorXd::Zero(a.C.rows());
  }
  for (int i = 0; i < m; ++i) {
    const double y = z[nz + i];
    const Row& r = rows[i];
    DynStageSol& o = sol[r.k];
    // y multiplies (row - value): it is lam_upper - lam_lower.
    const double up = std::max(y, 0.0), lo = std::max(-y, 0.0);
    switch (r.kind) {
      case 0: o.pi[r.i] = y; break;
      case 1: o.lam_ug[r.i] = up, o.lam_lg[r.i] = lo; break;
      case 2: o.lam_ubu[r.i] = up, o.lam_lbu[r.i] = lo; break;
      default: o.lam_ubx[r.i] = up, o.lam_lbx[r.i] = lo; break;
    }
  }
  return true;
}

/// Original solution -> the matching point of the partially condensed problem (the inverse of expansion).
inline std::vector<DynStageSol> restrict_partial(const std::vector<DynStageSol>& o, const std::vector<int>& len) {
  std::vector<DynStageSol> c;
  int k0 = 0;
  for (int L : len) {
    DynStageSol b;
    const auto cat = [&](auto field, int from, int to) {
      int n = 0;
      for (int j = from; j < to; ++j) n += static_cast<int>((o[j].*field).size());
      VectorXd v(n);
      n = 0;
      for (int j = from; j < to; ++j) {
        const VectorXd& f = o[j].*field;
        v.segment(n, f.size()) = f;
        n += static_cast<int>(f.size());
      }
      return v;
    };
    b.x = o[k0].x;
    b.u = cat(&DynStageSol::u, k0, k0 + L);
    b.pi = o[k0 + L - 1].pi;
    b.lam_lbu = cat(&DynStageSol::lam_lbu, k0, k0 + L);
    b.lam_ubu = cat(&DynStageSol::lam_ubu, k0, k0 + L);
    b.lam_lbx = o[k0].lam_lbx;
    b.lam_ubx = o[k0].lam_ubx;
    VectorXd g1 = cat(&DynStageSol::lam_lg, k0, k0 + L), x1 = cat(&DynStageSol::lam_lbx, k0 + 1, k0 + L);
    VectorXd g2 = cat(&DynStageSol::lam_ug, k0, k0 + L), x2 = cat(&DynStageSol::lam_ubx, k0 + 1, k0 + L);
    b.lam_lg.resize(g1.size() + x1.size());
    b.lam_lg << g1, x1;
    b.lam_ug.resize(g2.size() + x2.size());
    b.lam_ug << g2, x2;
    c.push_back(b);
    k0 += L;
  }
  c.push_back(o.back());
  return c;
}

/// Original solution -> the matching point of the fully condensed problem.
template <int NV, int NEQ, int NIN>
void restrict_dense(const std::vector<DynStage>& s, const std::vector<DynStageSol>& o, DenseSolution<NV, NEQ, NIN>& d) {
  const int N = static_cast<int>(s.size()) - 1;
  const int nu = s[0].nu, ng = static_cast<int>(s[0].C.rows());
  d.x.setZero();
  d.lam_lb.setZero();
  d.lam_ub.setZero();
  int r = 0;
  for (int k = 0; k < N; ++k) {
    d.x.segment(k * nu, nu) = o[k].u;
    for (std::size_t i = 0; i < s[k].idxbu.size(); ++i) {
      d.lam_lb[k * nu + s[k].idxbu[i]] = o[k].lam_lbu[i];
      d.lam_ub[k * nu + s[k].idxbu[i]] = o[k].lam_ubu[i];
    }
    d.lam_lg.segment(r, ng) = o[k].lam_lg;
    d.lam_ug.segment(r, ng) = o[k].lam_ug;
    r += ng;
  }
  for (int k = 1; k <= N; ++k) {
    const int nb = static_cast<int>(o[k].lam_lbx.size());
    d.lam_lg.segment(r, nb) = o[k].lam_lbx;
    d.lam_ug.segment(r, nb) = o[k].lam_ubx;
    r += nb;
  }
}

/// Equality-constrained solve of a dense QP: rows and variable bounds with equal sides are enforced.
template <int NV, int NEQ, int NIN>
bool solve_equality_dense(const DenseQp<NV, NEQ, NIN>& qp, DenseSolution<NV, NEQ, NIN>& sol) {
  const int n = qp.nv();
  std::vector<int> rows, vars;
  for (int i = 0; i < qp.nin(); ++i)
    if (qp.lg[i] == qp.ug[i]) rows.push_back(i);
  for (int i = 0; i < n; ++i)
    if (qp.lb[i] == qp.ub[i]) vars.push_back(i);
  const int m = qp.neq() + static_cast<int>(rows.size() + vars.size());
  MatrixXd K = MatrixXd::Zero(n + m, n + m);
  VectorXd rhs(n + m);
  K.topLeftCorner(n, n) = qp.H;
  rhs.head(n) = -qp.g;
  int r = n;
  for (int i = 0; i < qp.neq(); ++i, ++r) {
    K.block(r, 0, 1, n) = qp.A.row(i);
    rhs[r] = qp.b[i];
  }
  for (int i : rows) {
    K.block(r, 0, 1, n) = qp.C.row(i);
    rhs[r++] = qp.lg[i];
  }
  for (int i : vars) {
    K(r, i) = 1.0;
    rhs[r++] = qp.lb[i];
  }
  K.topRightCorner(n, m) = K.bottomLeftCorner(m, n).transpose();
  Eigen::FullPivLU<MatrixXd> lu(K);
  if (!lu.isInvertible()) return false;
  const VectorXd z = lu.solve(rhs);
  sol.x = z.head(n);
  sol.y = z.segment(n, qp.neq());
  sol.lam_lg.setZero();
  sol.lam_ug.setZero();
  sol.lam_lb.setZero();
  sol.lam_ub.setZero();
  r = n + qp.neq();
  for (int i : rows) {
    sol.lam_ug[i] = std::max(z[r], 0.0);
    sol.lam_lg[i] = std::max(-z[r++], 0.0);
  }
  for (int i : vars) {
    sol.lam_ub[i] = std::max(z[r], 0.0);
    sol.lam_lb[i] = std::max(-z[r++], 0.0);
  }
  return true;
}

inline double max_abs_diff(const MatrixXd& a, const MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return kInf;
  return a.size() == 0 ? 0.0 : (a - b).cwiseAbs().maxCoeff();
}

/// Bounds compared with infinities equal when both absent.
inline double bound_diff(const VectorXd& a, const VectorXd& b) {
  if (a.size() != b.size()) return kInf;
  double d = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const bool ia = std::abs(a[i]) >= kInfBound, ib = std::abs(b[i]) >= kInfBound;
    if (ia || ib) {
      if (!(ia && ib && (a[i] > 0) == (b[i] > 0))) return kInf;
    } else {
      d = std::max(d, std::abs(a[i] - b[i]));
    }
  }
  return d;
}

}  // namespace legqp::test
