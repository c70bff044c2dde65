#pragma once
/// \file chain_condenser.hpp
/// \brief The kernel shared by partial and full condensing: eliminate the inner states of a chain of L steps.
///
/// Chain stages j = 0..L-1: stage 0 is the chain's first stage (its state x_0 is either kept as the condensed
/// state, or, in full condensing, given data folded into the vectors), stages 1..L-1 are middle stages of one type.
/// With the running map x_j = Z_j [x_0; u_0; ...; u_{j-1}] + g_j (Z_{j+1} = [A_j Z_j, B_j], g_{j+1} = A_j g_j + b_j)
/// and the backward cost-to-go W_j = Q_j + A_j' W_{j+1} A_j, w_j = Q_j g_j + q_j + A_j' w_{j+1}, the condensed
/// Hessian is built in O(L^2) block products instead of the O(L^3) of forming Z' Q Z directly:
///   R_c(l,l) = R_l + B_l' W_{l+1} B_l,   [S_c(l) R_c(l,0:l)] = (S_l + B_l' W_{l+1} A_l) Z_l,
///   r_c(l) = r_l + S_l g_l + B_l' w_{l+1}.
/// W_L and w_L come from the terminal stage when the chain ends there (full condensing), else they are zero.
/// Condensed row order: the general rows of stages 0..L-1, then the boxes of the eliminated states x_1..x_L-1
/// (and x_L when the terminal stage is in the chain).

#include <Eigen/Core>
#include <array>
#include <type_traits>

#include "legqp/core/numeric.hpp"
#include "legqp/core/storage.hpp"

namespace legqp::detail {

// Lower bound shifted by s, an absent side stays absent.
inline double shift_lower(double l, double s) noexcept { return finite_lower(l) ? l - s : l; }
inline double shift_upper(double u, double s) noexcept { return finite_upper(u) ? u - s : u; }

/// Workspace and kernels for chains of at most Lmax steps with NX states, NU inputs (each NBU boxed), NG general
/// rows and NBX state boxes per middle stage. kDense: the first state is data and the output is a DenseQp.
template <int NX, int NU, int NBU, int NG, int NBX, int Lmax, bool kDense>
class ChainCondenser {
 public:
  static constexpr int kCols = NX + Lmax * NU;

  ChainCondenser() {
    allocate(Z_[0], NX, kCols);
    allocate(Z_[1], NX, kCols);
    for (auto& w : W_) w.setZero();
    for (auto& v : g_) v.setZero();
    for (auto& v : w_) v.setZero();
  }

  /// Matrix part of a chain of L steps into `d` (a condensed OcpStage, or the DenseQp when kDense).
  /// `term` is the terminal stage when the chain ends with it, else nullptr (type still needed).
  template <class F, class M, class T, class D>
  void matrices(const F& first, const M* mids, const T* term, int L, D& d) noexcept {
    constexpr int nxf = kDense ? 0 : F::nx;  // columns of Z that belong to the kept first state
    if (term != nullptr) {
      W_[L] = term->Q;
    } else {
      W_[L].setZero();
    }
    for (int j = L - 1; j >= 1; --j) {
      const M& st = mids[j - 1];
      WA_.noalias() = W_[j + 1] * st.A;
      W_[j] = st.Q;
      W_[j].noalias() += st.A.transpose() * WA_;
    }
    auto& Hc = hessian(d);
    auto& Gc = rows_u(d);
    Hc.setZero();
    Gc.setZero();
    cur_ = 0;
    // is_first: stage 0 has its own type, so its branch is compiled for it alone.
    auto body = [&](auto is_first, int l, const auto& st) {
      using St = std::remove_cv_t<std::remove_reference_t<decltype(st)>>;
      const int cu = l * NU;  // column of u_l
      WB_.noalias() = W_[l + 1] * st.B;
      Hc.template block<NU, NU>(cu, cu) = st.R;
      Hc.template block<NU, NU>(cu, cu).noalias() += st.B.transpose() * WB_;
      const int rg = l * NG;  // rows of stage l's general constraints
      Gc.template block<NG, NU>(rg, cu) = st.D;
      if constexpr (decltype(is_first)::value) {
        // (Eigen's products misbehave on zero-column fixed operands, hence the nx > 0 guards.) Two nested tests:
        // !kDense alone is known when the class is instantiated, so the dense case discards d.Q etc. there, before
        // clang checks them against a DenseQp.
        if constexpr (!kDense) {
          if constexpr (St::nx > 0) {
            Mat<NX, St::nx> WA0 = W_[1] * st.A;
            d.Q = st.Q;
            d.Q.noalias() += st.A.transpose() * WA0;
            d.S.template topRows<NU>() = st.S;
            d.S.template topRows<NU>().noalias() += WB_.transpose() * st.A;
            d.C.template topRows<NG>() = st.C;
            d.idxbx = st.idxbx;
          }
        }
      } else {
        const auto& Z = Z_[cur_];
        K_ = st.S;
        K_.noalias() += WB_.transpose() * st.A;
        Hc.block(cu, 0, NU, cu).noalias() = K_ * Z.block(0, nxf, NX, cu);
        Hc.block(0, cu, cu, NU) = Hc.block(cu, 0, NU, cu).transpose();
        Gc.block(rg, 0, NG, cu).noalias() = st.C * Z.block(0, nxf, NX, cu);
        if constexpr (!kDense && nxf > 0) {
          d.S.template block<NU, nxf>(cu, 0).noalias() = K_ * Z.template leftCols<nxf>();
          d.C.template block<NG, nxf>(rg, 0).noalias() = st.C * Z.template leftCols<nxf>();
        }
        state_box_rows(Z, st, L, l, cu, d);
      }
      if constexpr (!kDense) {
        for (int i = 0; i < NBU; ++i) d.idxbu[l * NBU + i] = cu + st.idxbu[i];
      }
      advance(is_first, l, st, nxf);
    };
    body(std::true_type{}, 0, first);
    for (int l = 1; l < L; ++l) body(std::false_type{}, l, mids[l - 1]);
    const auto& Z = Z_[cur_];
    if (term != nullptr) {
      if constexpr (std::remove_cv_t<T>::nbx > 0) state_box_rows(Z, *term, L, L, L * NU, d);
    }
    if constexpr (!kDense) {
      d.A = Z.template leftCols<nxf>();
      d.B = Z.block(0, nxf, NX, L * NU);
    }
  }

  /// Vector part: gradients, dynamics offset, bounds. `x0` is the given first state (read when kDense).
  /// Returns the constant the condensed objective lacks (original = condensed + constant).
  template <class F, class M, class T, class X0, class D>
  double vectors(const F& first, const M* mids, const T* term, int L, const X0& x0, D& d) noexcept {
    Vec<F::nx> g0 = Vec<F::nx>::Zero();
    if constexpr (kDense) g0 = x0;
    else (void)x0;
    double c = 0.0;
    if constexpr (kDense && F::nx > 0) c += 0.5 * g0.dot(first.Q * g0) + first.q.dot(g0);
    g_[1] = first.b;
    if constexpr (F::nx > 0) g_[1].noalias() += first.A * g0;
    for (int j = 1; j < L; ++j) {
      const M& st = mids[j - 1];
      g_[j + 1].noalias() = st.A * g_[j];
      g_[j + 1] += st.b;
      c += 0.5 * g_[j].dot(st.Q * g_[j]) + st.q.dot(g_[j]);
    }
    if (term != nullptr) {
      w_[L].noalias() = term->Q * g_[L];
      w_[L] += term->q;
      c += 0.5 * g_[L].dot(term->Q * g_[L]) + term->q.dot(g_[L]);
    } else {
      w_[L].setZero();
    }
    for (int j = L - 1; j >= 1; --j) {
      const M& st = mids[j - 1];
      w_[j].noalias() = st.Q * g_[j];
      w_[j] += st.q;
      w_[j].noalias() += st.A.transpose() * w_[j + 1];
    }
    auto& gr = gradient_u(d);
    auto& lo = rows_lower(d);
    auto& up = rows_upper(d);
    auto body = [&](int l, const auto& st, const auto& gl) {
      const int cu = l * NU, rg = l * NG;
      auto rl = gr.template segment<NU>(cu);
      rl = st.r;
      rl.noalias() += st.S * gl;
      rl.noalias() += st.B.transpose() * w_[l + 1];
      // Stage 0's rows keep C x_0 when x_0 is kept; otherwise C g_l moves into the bounds.
      if (kDense || l > 0) {
        cg_.noalias() = st.C * gl;
        for (int i = 0; i < NG; ++i) {
          lo[rg + i] = shift_lower(st.lg[i], cg_[i]);
          up[rg + i] = shift_upper(st.ug[i], cg_[i]);
        }
      } else {
        lo.template segment<NG>(rg) = st.lg;
        up.template segment<NG>(rg) = st.ug;
      }
      if (l > 0) box_bounds(st, gl, L, l, lo, up);
      if constexpr (kDense) {
        for (int i = 0; i < NBU; ++i) {
          d.lb[cu + st.idxbu[i]] = st.lbu[i];
          d.ub[cu + st.idxbu[i]] = st.ubu[i];
        }
      } else {
        d.lbu.template segment<NBU>(l * NBU) = st.lbu;
        d.ubu.template segment<NBU>(l * NBU) = st.ubu;
      }
    };
    body(0, first, g0);
    for (int l = 1; l < L; ++l) body(l, mids[l - 1], g_[l]);
    if (term != nullptr) {
      if constexpr (std::remove_cv_t<T>::nbx > 0) box_bounds(*term, g_[L], L, L, lo, up);
    }
    if constexpr (!kDense) {
      d.q = first.q;
      if constexpr (F::nx > 0) d.q.noalias() += first.A.transpose() * w_[1];
      d.b = g_[L];
      d.lbx = first.lbx;
      d.ubx = first.ubx;
    }
    return c;
  }

  /// Expansion of a chain's condensed solution `cs` into the original stage solutions.
  /// Partial: cs is the condensed OcpStageSolution (its x is x_0, its pi the multiplier of the last step).
  /// Dense: cs is the DenseSolution, x0 the given first state, and the terminal stage is in the chain.
  template <class F, class M, class T, class X0, class CS, class FS, class MS, class TS>
  void expand(const F& first, const M* mids, const T* term, int L, const X0& x0, const CS& cs, FS& fsol, MS* msol,
              TS* tsol) const noexcept {
    const auto& U = cs_u(cs);
    const auto& llg = cs.lam_lg;
    const auto& lug = cs.lam_ug;
    auto body = [&](int l, const auto& st, auto& s) {
      const int cu = l * NU, rg = l * NG;
      s.u = U.template segment<NU>(cu);
      s.lam_lg = llg.template segment<NG>(rg);
      s.lam_ug = lug.template segment<NG>(rg);
      if constexpr (kDense) {
        for (int i = 0; i < NBU; ++i) {
          s.lam_lbu[i] = cs.lam_lb[cu + st.idxbu[i]];
          s.lam_ubu[i] = cs.lam_ub[cu + st.idxbu[i]];
        }
      } else {
        s.lam_lbu = cs.lam_lbu.template segment<NBU>(l * NBU);
        s.lam_ubu = cs.lam_ubu.template segment<NBU>(l * NBU);
      }
      if (l > 0) {
        using S = std::remove_cv_t<std::remove_reference_t<decltype(s)>>;
        if constexpr (S::nbx > 0) {
          const int rb = L * NG + (l - 1) * NBX;
          s.lam_lbx = llg.template segment<S::nbx>(rb);
          s.lam_ubx = lug.template segment<S::nbx>(rb);
        }
      }
    };
    if constexpr (kDense) {
      fsol.x = x0;
    } else {
      (void)x0;
      fsol.x = cs.x;
      fsol.lam_lbx = cs.lam_lbx;
      fsol.lam_ubx = cs.lam_ubx;
    }
    body(0, first, fsol);
    // States by the original dynamics, so that they satisfy them to rounding.
    for (int l = 1; l < L; ++l) {
      if (l == 1) {
        msol[0].x = first.b;
        if constexpr (F::nx > 0) msol[0].x.noalias() += first.A * fsol.x;
        msol[0].x.noalias() += first.B * fsol.u;
      } else {
        const M& sp = mids[l - 2];
        msol[l - 1].x.noalias() = sp.A * msol[l - 2].x;
        msol[l - 1].x.noalias() += sp.B * msol[l - 2].u;
        msol[l - 1].x += sp.b;
      }
      body(l, mids[l - 1], msol[l - 1]);
    }
    // Dynamics multipliers: pi_{L-1} from the chain's end, then the state stationarity of x_j backwards.
    auto& piL = (L == 1) ? fsol.pi : msol[L - 2].pi;
    if constexpr (kDense) {
      auto& ts = *tsol;
      if (L == 1) {
        ts.x = first.b;
        if constexpr (F::nx > 0) ts.x.noalias() += first.A * fsol.x;
        ts.x.noalias() += first.B * fsol.u;
      } else {
        ts.x.noalias() = mids[L - 2].A * msol[L - 2].x;
        ts.x.noalias() += mids[L - 2].B * msol[L - 2].u;
        ts.x += mids[L - 2].b;
      }
      using TSol = std::remove_cv_t<std::remove_reference_t<decltype(ts)>>;
      if constexpr (TSol::nbx > 0) {
        const int rb = L * NG + (L - 1) * NBX;
        ts.lam_lbx = llg.template segment<TSol::nbx>(rb);
        ts.lam_ubx = lug.template segment<TSol::nbx>(rb);
      }
      stationarity_x(*term, ts, piL);
    } else {
      (void)term;
      (void)tsol;
      piL = cs.pi;
    }
    for (int j = L - 1; j >= 1; --j) {
      auto& prev = (j == 1) ? fsol.pi : msol[j - 2].pi;
      stationarity_x(mids[j - 1], msol[j - 1], prev);
      prev.noalias() += mids[j - 1].A.transpose() * msol[j - 1].pi;
    }
  }

 private:
  // pi_{k-1} = Q x + S'u + q + C'(lam_ug - lam_lg) + J'(lam_ubx - lam_lbx) (the A' pi_k term is the caller's).
  template <class St, class So, class P>
  static void stationarity_x(const St& st, const So& s, P& pi) noexcept {
    pi.noalias() = st.Q * s.x;
    pi.noalias() += st.S.transpose() * s.u;
    pi += st.q;
    pi.noalias() += st.C.transpose() * (s.lam_ug - s.lam_lg);
    for (int i = 0; i < St::nbx; ++i) pi[st.idxbx[i]] += s.lam_ubx[i] - s.lam_lbx[i];
  }

  // Rows of the boxes of eliminated state x_l (l >= 1): J_l Z_l.
  template <class Zt, class St, class D>
  void state_box_rows(const Zt& Z, const St& st, int L, int l, int cu, D& d) noexcept {
    constexpr int nbx = St::nbx;
    constexpr int nxf = kept_nx<D>();
    // Without state boxes the condensed row blocks may have no rows at all, and Eigen refuses even to name a
    // row of a 0-row fixed matrix: compile the loop only when there are rows to write.
    if constexpr (nbx > 0) {
      const int rb = L * NG + (l - 1) * NBX;
      auto& Gc = rows_u(d);
      for (int i = 0; i < nbx; ++i) {
        Gc.row(rb + i).head(cu) = Z.row(st.idxbx[i]).segment(nxf, cu);
        if constexpr (!kDense && nxf > 0) d.C.row(rb + i) = Z.row(st.idxbx[i]).template head<nxf>();
      }
    }
  }

  template <class St, class G, class Lo, class Up>
  static void box_bounds(const St& st, const G& gl, int L, int l, Lo& lo, Up& up) noexcept {
    const int rb = L * NG + (l - 1) * NBX;
    for (int i = 0; i < St::nbx; ++i) {
      lo[rb + i] = shift_lower(st.lbx[i], gl[st.idxbx[i]]);
      up[rb + i] = shift_upper(st.ubx[i], gl[st.idxbx[i]]);
    }
  }

  // Z_{l+1} = [A_l Z_l, B_l]; the kept first state enters as Z_1 = [A_0, B_0].
  template <class First, class St>
  void advance(First, int l, const St& st, int nxf) noexcept {
    auto& next = Z_[1 - cur_];
    if constexpr (First::value) {
      if constexpr (!kDense) next.template leftCols<St::nx>() = st.A;
    } else {
      const int c = nxf + l * NU;
      next.leftCols(c).noalias() = st.A * Z_[cur_].leftCols(c);
    }
    next.template block<NX, NU>(0, nxf + l * NU) = st.B;
    cur_ = 1 - cur_;
  }

  template <class D>
  static constexpr int kept_nx() noexcept {
    if constexpr (kDense) return 0; else return D::nx;
  }

  // Uniform access to the two kinds of output.
  template <class D>
  static auto& hessian(D& d) noexcept {
    if constexpr (kDense) return d.H; else return d.R;
  }
  template <class D>
  static auto& rows_u(D& d) noexcept {
    if constexpr (kDense) return d.C; else return d.D;
  }
  template <class D>
  static auto& gradient_u(D& d) noexcept {
    if constexpr (kDense) return d.g; else return d.r;
  }
  template <class D>
  static auto& rows_lower(D& d) noexcept { return d.lg; }
  template <class D>
  static auto& rows_upper(D& d) noexcept { return d.ug; }
  template <class CS>
  static const auto& cs_u(const CS& cs) noexcept {
    if constexpr (kDense) return cs.x; else return cs.u;
  }

  std::array<BigMat<NX, kCols>, 2> Z_;
  int cur_ = 0;
  std::array<Mat<NX, NX>, Lmax + 1> W_;
  std::array<Vec<NX>, Lmax + 1> g_;
  std::array<Vec<NX>, Lmax + 1> w_;
  Mat<NX, NX> WA_;
  Mat<NX, NU> WB_;
  Mat<NU, NX> K_;
  Vec<NG> cg_;
};

}  // namespace legqp::detail
