#pragma once
// Random OCP QPs for the tests of every OCP solver and of condensing: one generator, three recipes.
//
// Sizes come from the layout type (OcpQp<L>), randomness from a std::mt19937 the caller owns or seeds. The options
// say how entries are drawn, which Hessian is built, and how the constraint sides are placed. Three presets are the
// problem families the tests were tuned on (iteration counts, tolerances, "some bound is active"): each preset draws
// exactly the stream the tests had before the generators were merged (same engine, same draws in the same order, the
// same floating-point expressions), so each seed gives the same instance bit for bit. A new option must not change
// what an existing preset draws.
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <type_traits>

#include <Eigen/Dense>

#include "legqp/qp/ocp_qp.hpp"

namespace legqp::test {

/// How random_ocp draws one OCP QP. Start from a preset (the defaults are interior_point(false)); the fields say
/// what each one changes.
struct RandomOcpOptions {
  /// Distribution of one entry of scale s.
  enum class Entries {
    kUniform,        ///< uniform on [-s, s], drawn as std::uniform_real_distribution(-s, s)
    kScaledUniform,  ///< s times a uniform draw on [-1, 1] (not bitwise the same as kUniform unless s = 1)
    kNormal,         ///< s times a standard normal draw (one distribution object for the whole problem)
  };
  /// The stage Hessian [R S'; S Q].
  enum class Cost {
    kGram,         ///< hess_scale * M M' + hess_diag I over (u, x), M fixed-size where it fits (BigMat)
    kGramPerSize,  ///< M M' / (nu + nx) + hess_diag I over (u, x), M runtime-sized
    kStateGram,    ///< Q = M'M + hess_diag I (M nx x nx), S = 0, R = r_diag I
  };
  /// Which constraints get which sides.
  enum class Bounds {
    /// A random feasible trajectory (inputs drawn at scale 1, states simulated), every side 0.05 + U(0, 1) from it;
    /// about a fifth of the upper input, lower state and (a third) lower row sides infinite. fix_inputs adds
    /// equality-fixed inputs. Box indices stay the layout's.
    kAroundFeasiblePoint,
    /// Box indices distinct and rotated at random; each pair of sides equal (active, if with_active), free, or one
    /// of them 1e6 away, around 0.3 N(0, 1) values.
    kRandomSides,
    /// The constant sides below (small inputs keep the problem feasible); box indices stay the layout's.
    kConstant,
  };

  Entries entries = Entries::kUniform;
  Cost cost = Cost::kGram;
  Bounds bounds = Bounds::kAroundFeasiblePoint;
  /// Draw [A B b] and [C D] row by row and M row-major; otherwise each block column by column.
  bool by_rows = false;

  double x0_scale = 1.0;  ///< x_0 entries (nothing drawn when the layout has nx0 = 0)
  double a_scale = 0.5;   ///< off-identity part of A ...
  bool a_scale_per_sqrt_nx = false;  ///< ... divided by sqrt(max(nx, 1)) when set
  double a_diag = 0.8;    ///< added to A's diagonal
  double b_scale = 1.0;   ///< B entries
  double offset_scale = 0.3;  ///< b entries
  double hess_scale = 0.3;    ///< kGram only
  double hess_diag = 0.05;    ///< regularisation of the Gram matrix
  double r_diag = 0.5;        ///< kStateGram only
  double q_scale = 3.0, r_scale = 3.0;  ///< gradients
  double c_scale = 1.0, d_scale = 1.0;  ///< general rows

  bool fix_inputs = false;  ///< kAroundFeasiblePoint: input 0 of every even stage fixed, row 0 seeing only it
  bool with_active = true;  ///< kRandomSides: some sides equal
  double lbu = -0.3, ubu = 0.3, lbx = -1.5, ubx = 1.0, lg = -0.2, ug = 0.25;  ///< kConstant sides

  /// The interior-point tests' problems: uniform entries, a well-conditioned Gram cost, sides around a feasible
  /// trajectory (some tight, so that they become active), a gradient that pushes against them.
  static RandomOcpOptions interior_point(bool fix_inputs) {
    RandomOcpOptions o;
    o.fix_inputs = fix_inputs;
    return o;
  }

  /// The condensing tests' problems: normal entries, A = I + 0.4 N / sqrt(nx), convex costs, a few active rows and
  /// boxes, the other sides infinite or far away.
  static RandomOcpOptions condensing(bool with_active = true) {
    RandomOcpOptions o;
    o.entries = Entries::kNormal;
    o.cost = Cost::kGramPerSize;
    o.bounds = Bounds::kRandomSides;
    o.x0_scale = 1.0;
    o.a_scale = 0.4;
    o.a_scale_per_sqrt_nx = true;
    o.a_diag = 1.0;
    o.b_scale = o.offset_scale = 1.0;
    o.hess_diag = 0.1;
    o.q_scale = o.r_scale = 1.0;
    o.with_active = with_active;
    return o;
  }

  /// The ADMM tests' problems: A = I + 0.1 U, Q = M'M + I, R = I/2, the given B, b and D scales, constant boxes
  /// and row sides that leave the problem feasible.
  static RandomOcpOptions admm(double b_scale, double offset_scale, double d_scale) {
    RandomOcpOptions o;
    o.entries = Entries::kScaledUniform;
    o.cost = Cost::kStateGram;
    o.bounds = Bounds::kConstant;
    o.by_rows = true;
    o.x0_scale = 0.5;
    o.a_scale = 0.1;
    o.a_diag = 1.0;
    o.b_scale = b_scale;
    o.offset_scale = offset_scale;
    o.hess_diag = 1.0;
    o.r_diag = 0.5;
    o.q_scale = o.r_scale = 2.0;
    o.c_scale = 0.1;
    o.d_scale = d_scale;
    return o;
  }
};

namespace detail {

// One entry at a time from the caller's engine. The normal distribution keeps its cached second value between
// draws, so one object serves the whole problem (as the condensing stream always did).
class OcpEntryDraw {
 public:
  OcpEntryDraw(std::mt19937& gen, RandomOcpOptions::Entries kind) : gen_(gen), kind_(kind) {}

  double operator()(double s) {
    switch (kind_) {
      case RandomOcpOptions::Entries::kUniform: return std::uniform_real_distribution<double>(-s, s)(gen_);
      case RandomOcpOptions::Entries::kScaledUniform: return s * unit_(gen_);
      case RandomOcpOptions::Entries::kNormal: break;
    }
    return s * normal_(gen_);
  }

  // Column by column, or row by row (the two orders the callers' streams were drawn in).
  template <class M>
  void fill(M& m, double s, bool by_rows) {
    if (by_rows) {
      for (Eigen::Index i = 0; i < m.rows(); ++i)
        for (Eigen::Index j = 0; j < m.cols(); ++j) m(i, j) = (*this)(s);
    } else {
      for (Eigen::Index j = 0; j < m.cols(); ++j)
        for (Eigen::Index i = 0; i < m.rows(); ++i) m(i, j) = (*this)(s);
    }
  }

  double unit01() { return std::uniform_real_distribution<double>(0.0, 1.0)(gen_); }
  std::mt19937& engine() { return gen_; }

 private:
  std::mt19937& gen_;
  RandomOcpOptions::Entries kind_;
  std::uniform_real_distribution<double> unit_{-1.0, 1.0};
  std::normal_distribution<double> normal_{0.0, 1.0};
};

// A (noise plus a_diag on the diagonal), B and b; by rows each row of [A B b] in turn.
template <class St>
void random_dynamics(St& st, OcpEntryDraw& draw, const RandomOcpOptions& o) {
  const double sa = o.a_scale_per_sqrt_nx ? o.a_scale / std::sqrt(std::max(St::nx, 1)) : o.a_scale;
  const auto a_entry = [&](Eigen::Index i, Eigen::Index j) {
    const double v = draw(sa);
    return i == j ? v + o.a_diag : v;
  };
  if (o.by_rows) {
    for (Eigen::Index i = 0; i < st.A.rows(); ++i) {
      for (Eigen::Index j = 0; j < st.A.cols(); ++j) st.A(i, j) = a_entry(i, j);
      for (Eigen::Index j = 0; j < st.B.cols(); ++j) st.B(i, j) = draw(o.b_scale);
      st.b[i] = draw(o.offset_scale);
    }
    return;
  }
  for (Eigen::Index j = 0; j < st.A.cols(); ++j)
    for (Eigen::Index i = 0; i < st.A.rows(); ++i) st.A(i, j) = a_entry(i, j);
  draw.fill(st.B, o.b_scale, false);
  draw.fill(st.b, o.offset_scale, false);
}

// The stage Hessian, then the gradients. Each recipe keeps its own Eigen expression (fixed or runtime sizes, the
// order of scaling): a different expression could round differently and change the instance.
template <class St>
void random_cost(St& st, OcpEntryDraw& draw, const RandomOcpOptions& o) {
  constexpr int nx = St::nx, nu = St::nu;
  switch (o.cost) {
    case RandomOcpOptions::Cost::kGram: {
      // BigMat: the same fixed type as before for the small stages, the heap over the fixed-size limit (every
      // recipe compiles for every caller's layout, the ADMM tests' 80-input stages included).
      BigMat<nu + nx, nu + nx> M;
      allocate(M, nu + nx, nu + nx);
      draw.fill(M, 1.0, o.by_rows);
      BigMat<nu + nx, nu + nx> H = M * M.transpose() * o.hess_scale;
      H.diagonal().array() += o.hess_diag;
      st.R = H.template topLeftCorner<nu, nu>();
      st.S = H.template bottomLeftCorner<nx, nu>().transpose();
      st.Q = H.template bottomRightCorner<nx, nx>();
      break;
    }
    case RandomOcpOptions::Cost::kGramPerSize: {
      Eigen::MatrixXd M(nu + nx, nu + nx);
      draw.fill(M, 1.0, o.by_rows);
      const Eigen::MatrixXd H =
          M * M.transpose() / (nu + nx) + o.hess_diag * Eigen::MatrixXd::Identity(nu + nx, nu + nx);
      st.R = H.topLeftCorner(nu, nu);
      st.S = H.bottomLeftCorner(nx, nu).transpose();
      st.Q = H.bottomRightCorner(nx, nx);
      break;
    }
    case RandomOcpOptions::Cost::kStateGram: {
      BigMat<nx, nx> M;
      allocate(M, nx, nx);
      draw.fill(M, 1.0, o.by_rows);
      st.Q = M.transpose() * M + o.hess_diag * BigMat<nx, nx>::Identity(nx, nx);
      st.S.setZero();
      st.R.setIdentity();
      st.R *= o.r_diag;
      break;
    }
  }
  draw.fill(st.q, o.q_scale, false);
  draw.fill(st.r, o.r_scale, false);
}

// C and D; by rows each row of [C D] in turn.
template <class St>
void random_rows(St& st, OcpEntryDraw& draw, const RandomOcpOptions& o) {
  if (o.by_rows) {
    for (Eigen::Index i = 0; i < st.C.rows(); ++i) {
      for (Eigen::Index j = 0; j < st.C.cols(); ++j) st.C(i, j) = draw(o.c_scale);
      for (Eigen::Index j = 0; j < st.D.cols(); ++j) st.D(i, j) = draw(o.d_scale);
    }
    return;
  }
  draw.fill(st.C, o.c_scale, false);
  draw.fill(st.D, o.d_scale, false);
}

// kRandomSides: rotated box indices, then every pair of sides from one uniform choice.
template <class St>
void random_sides(St& st, OcpEntryDraw& draw, const RandomOcpOptions& o) {
  constexpr int nx = St::nx, nu = St::nu;
  const auto side = [&](double& lo, double& hi) {
    // The value before the choice: the order the condensing tests' stream was drawn in.
    const double value = 0.3 * draw(1.0);
    const double p = draw.unit01();
    if (o.with_active && p < 0.25) {
      lo = hi = value;
    } else if (p < 0.5) {
      lo = -kInf, hi = kInf;
    } else if (p < 0.75) {
      lo = -1e6 + value, hi = kInf;
    } else {
      lo = -1e6, hi = 1e6 + value;
    }
  };
  // Moduli that are never 0 (a stage without inputs or states has no boxes to index): clang flags % 0.
  constexpr int nu_mod = nu > 0 ? nu : 1, nx_mod = nx > 0 ? nx : 1;
  const int ou = nu > 0 ? static_cast<int>(draw.engine()() % nu_mod) : 0;
  const int ox = nx > 0 ? static_cast<int>(draw.engine()() % nx_mod) : 0;
  for (int i = 0; i < St::nbu; ++i) {
    st.idxbu[i] = (i + ou) % nu_mod;
    side(st.lbu[i], st.ubu[i]);
  }
  for (int i = 0; i < St::nbx; ++i) st.idxbx[i] = (i + ox) % nx_mod;
  for (int i = 0; i < St::nbx; ++i) side(st.lbx[i], st.ubx[i]);
  for (int i = 0; i < St::ng; ++i) side(st.lg[i], st.ug[i]);
}

// kAroundFeasiblePoint, after the trajectory: sides 0.05 + U(0, 1) from it, some infinite, optional fixed inputs.
template <class L>
void sides_around(OcpQp<L>& qp, OcpSolution<L>& feas, OcpEntryDraw& draw, bool fix_inputs) {
  for_each_stage(
      [&](int k, auto& st, auto& s) {
        using St = std::remove_reference_t<decltype(st)>;
        const bool fixed_stage = fix_inputs && k % 2 == 0;
        for (int i = 0; i < St::nbu; ++i) {
          const double v = s.u[st.idxbu[i]];
          if (fixed_stage && i == 0) {
            st.lbu[i] = st.ubu[i] = v;
            continue;
          }
          st.lbu[i] = v - 0.05 - draw.unit01();
          st.ubu[i] = draw.unit01() < 0.2 ? kInf : v + 0.05 + draw.unit01();
        }
        for (int i = 0; i < St::nbx; ++i) {
          const double v = s.x[st.idxbx[i]];
          st.lbx[i] = draw.unit01() < 0.2 ? -kInf : v - 0.05 - draw.unit01();
          st.ubx[i] = v + 0.05 + draw.unit01();
        }
        const bool fixed_row = fixed_stage && St::ng > 0 && St::nbu > 0;
        if (fixed_row) {
          // Row 0 sees only the fixed input: its value is fixed (0 <= 0 for a swing leg's friction row).
          st.C.row(0).setZero();
          st.D.row(0).setZero();
          st.D(0, st.idxbu[0]) = 1.0;
        }
        const Vec<St::ng> g = st.C * s.x + st.D * s.u;
        for (int i = 0; i < St::ng; ++i) {
          st.lg[i] = draw.unit01() < 0.3 ? -kInf : g[i] - 0.05 - draw.unit01();
          st.ug[i] = g[i] + 0.05 + draw.unit01();
        }
        if (fixed_row) st.ug[0] = g[0];
      },
      qp.stages, feas.stages);
}

}  // namespace detail

/// Fills every field of qp (x_0, dynamics, costs, rows, box indices where the recipe sets them, sides) from gen,
/// which it advances: a caller may draw several problems from one engine.
template <class L>
void random_ocp(OcpQp<L>& qp, std::mt19937& gen, const RandomOcpOptions& o) {
  using Bounds = RandomOcpOptions::Bounds;
  detail::OcpEntryDraw draw(gen, o.entries);
  draw.fill(qp.x0, o.x0_scale, false);
  // The feasible trajectory (kAroundFeasiblePoint only) on the heap: the large layouts' solutions are big.
  auto feas = std::make_unique<OcpSolution<L>>();
  for_each_stage(
      [&](int k, auto& st, auto& s) {
        using St = std::remove_reference_t<decltype(st)>;
        detail::random_dynamics(st, draw, o);
        detail::random_cost(st, draw, o);
        detail::random_rows(st, draw, o);
        switch (o.bounds) {
          case Bounds::kAroundFeasiblePoint:
            draw.fill(s.u, 1.0, false);
            if constexpr (St::nx == OcpQp<L>::nx0) {
              if (k == 0) s.x = qp.x0;
            }
            (void)k;
            break;
          case Bounds::kRandomSides: detail::random_sides(st, draw, o); break;
          case Bounds::kConstant:
            st.lbu.setConstant(o.lbu);
            st.ubu.setConstant(o.ubu);
            st.lbx.setConstant(o.lbx);
            st.ubx.setConstant(o.ubx);
            st.lg.setConstant(o.lg);
            st.ug.setConstant(o.ug);
            break;
        }
      },
      qp.stages, feas->stages);
  if (o.bounds != Bounds::kAroundFeasiblePoint) return;
  for_each_step(
      [&](int, auto cur, auto nxt) {
        auto& [st, s] = cur;
        auto& [stn, sn] = nxt;
        (void)stn;
        sn.x = st.A * s.x + st.B * s.u + st.b;
      },
      qp.stages, feas->stages);
  detail::sides_around(qp, *feas, draw, o.fix_inputs);
}

/// As above from a fresh std::mt19937 seeded with seed.
template <class L>
void random_ocp(OcpQp<L>& qp, unsigned seed, const RandomOcpOptions& o) {
  std::mt19937 gen(seed);
  random_ocp(qp, gen, o);
}

}  // namespace legqp::test
