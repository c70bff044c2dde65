// The SRBD MPC builder, block by block against the formulas of docs/mpc.md, and against one Euler step of
// the continuous single-rigid-body dynamics written independently here (cross products, a linear solve).
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <numbers>

#include "alloc_counter.hpp"
#include "legqp/mpc/srbd_mpc.hpp"
#include "mpc_test_inputs.hpp"

namespace {

using legqp::Mat;
using legqp::Vec;
constexpr int kN = 10;
using Builder = legqp::SrbdMpcBuilder<kN>;
using Qp = Builder::Problem;
using Input = Builder::Input;

// Continuous SRBD dynamics of the model: Theta_dot = Rz(yaw)^T omega, p_dot = v,
// omega_dot = I_W^-1 sum_stance r_i x f_i, v_dot = sum_i f_i / m - g e_z, g_dot = 0.
Vec<13> srbd_rate(const legqp::SrbdParams& p, const Input& in, int k, const Vec<13>& x, const Vec<12>& u) {
  const auto& xr = in.xref[static_cast<std::size_t>(k)];
  const double c = std::cos(in.yaw), s = std::sin(in.yaw);
  Vec<13> f = Vec<13>::Zero();
  // Rz^T omega, written out.
  f[0] = c * x[6] + s * x[7];
  f[1] = -s * x[6] + c * x[7];
  f[2] = x[8];
  f.segment<3>(3) = x.segment<3>(9);
  const double cr = std::cos(xr[2]), sr = std::sin(xr[2]);
  Mat<3, 3> Rz;
  Rz << cr, -sr, 0, sr, cr, 0, 0, 0, 1;
  const Mat<3, 3> I_W = Rz * p.inertia() * Rz.transpose();
  const Vec<3> com = xr.segment<3>(3) + Rz * p.offset();
  Vec<3> torque = Vec<3>::Zero(), force = Vec<3>::Zero();
  for (std::size_t i = 0; i < 4; ++i) {
    const Vec<3> fi = u.segment<3>(3 * static_cast<int>(i));
    force += fi;
    if (in.contact[static_cast<std::size_t>(k)][i]) torque += (in.p_foot[static_cast<std::size_t>(k)][i] - com).cross(fi);
  }
  f.segment<3>(6) = I_W.ldlt().solve(torque);
  f.segment<3>(9) = force / p.mass;
  f[11] -= x[12];
  return f;
}

// Visits stage k of a problem by runtime index (tests only).
template <class F>
void at_stage(Qp& qp, int k, F&& f) {
  for_each_stage([&](int j, auto& st) { if (j == k) f(st); }, qp.stages);
}

struct SrbdMpc : ::testing::Test {
  legqp::SrbdParams params{};
  Builder builder{params};
  Input in = legqp::test::random_trot_input<kN>(7);
  std::unique_ptr<Qp> qp = std::make_unique<Qp>();
};

}  // namespace

TEST(SrbdModel, DefaultsAreTheDocumentedGo2Values) {
  constexpr legqp::SrbdParams p{};
  static_assert(p.mass == 15.019 && p.mu == 0.6 && p.f_min == 0.0 && p.f_max == 400.0 && p.dt == 0.05 &&
                p.gravity == 9.8067);
  static_assert(p.com_offset[0] == -0.00181 && p.com_offset[1] == 0.0 && p.com_offset[2] == -0.01884);
  constexpr auto move = legqp::MpcWeights::move();
  static_assert(move.w[1] == 200 && move.w[5] == 100 && move.alpha == 1e-5 && move.w_gravity == 0.0);
  static_assert(legqp::MpcWeights::for_mode(legqp::MpcMode::kStand).w[11] == 1);
  const Mat<3, 3> I = p.inertia();
  EXPECT_DOUBLE_EQ(I(0, 0), 0.202755);
  EXPECT_DOUBLE_EQ(I(0, 2), -0.0143742);
  EXPECT_DOUBLE_EQ(I(2, 0), -0.0143742);
  EXPECT_DOUBLE_EQ(I(2, 2), 0.52697);
}

TEST(SrbdModel, WorldInertiaAt45DegreesIsRzIRzT) {
  const legqp::SrbdParams p{};
  const Mat<3, 3> I = p.inertia();
  const double Ixx = I(0, 0), Iyy = I(1, 1), Izz = I(2, 2), Ixy = I(0, 1), Ixz = I(0, 2), Iyz = I(1, 2);
  const double h = std::sqrt(0.5);  // cos 45 = sin 45
  // Rz I Rz^T by hand at c = s = h.
  Mat<3, 3> hand;
  hand(0, 0) = 0.5 * (Ixx + Iyy) - Ixy;
  hand(1, 1) = 0.5 * (Ixx + Iyy) + Ixy;
  hand(2, 2) = Izz;
  hand(0, 1) = hand(1, 0) = 0.5 * (Ixx - Iyy);
  hand(0, 2) = hand(2, 0) = h * (Ixz - Iyz);
  hand(1, 2) = hand(2, 1) = h * (Ixz + Iyz);
  const Mat<3, 3> I_W = legqp::world_inertia(I, std::numbers::pi / 4);
  EXPECT_LT((I_W - hand).cwiseAbs().maxCoeff(), 1e-14);
  // The authors' Rz^T I Rz has the opposite xy coupling: -0.144 here, +0.144 there.
  EXPECT_NEAR(I_W(0, 1), -0.1440855, 1e-7);
  const Mat<3, 3> R = legqp::rot_z(std::numbers::pi / 4);
  const Mat<3, 3> authors = R.transpose() * I * R;
  EXPECT_NEAR(authors(0, 1), 0.1440855, 1e-7);

  // And B uses it: a stance foot at reference yaw 45 deg gives I_W^-1 (r x f) dt in the angular rows.
  Input in = legqp::test::random_trot_input<kN>(3);
  in.xref[0][2] = std::numbers::pi / 4;
  in.contact[0] = {true, true, true, true};
  const Builder b(p);
  const Mat<13, 12> B = b.dynamics_B(in, 0);
  const Vec<3> com = in.xref[0].segment<3>(3) + R * p.offset();
  for (int i = 0; i < 4; ++i) {
    const Vec<3> r = in.p_foot[0][static_cast<std::size_t>(i)] - com;
    for (int j = 0; j < 3; ++j) {
      const Vec<3> expected = hand.ldlt().solve(r.cross(Vec<3>::Unit(j))) * p.dt;
      EXPECT_LT((B.block<3, 1>(6, 3 * i + j) - expected).cwiseAbs().maxCoeff(), 1e-12) << "leg " << i;
    }
  }
}

TEST_F(SrbdMpc, AHasTheYawLinearisedEulerStructureWithGravity) {
  in.yaw = 0.3;
  in.xref[4][2] = 1.2;  // the reference yaw must not enter A
  builder.build(in, *qp);
  const double dt = params.dt, c = std::cos(0.3), s = std::sin(0.3);
  Mat<13, 13> expect = Mat<13, 13>::Identity();
  expect(0, 6) = c * dt, expect(0, 7) = s * dt;
  expect(1, 6) = -s * dt, expect(1, 7) = c * dt;
  expect(2, 8) = dt;
  expect(3, 9) = expect(4, 10) = expect(5, 11) = dt;
  expect(11, 12) = -dt;
  int steps = 0;
  for_each_stage(
      [&](int k, const auto& st) {
        if constexpr (std::remove_reference_t<decltype(st)>::nu > 0) {
          EXPECT_LT((st.A - expect).cwiseAbs().maxCoeff(), 1e-15) << "stage " << k;
          ++steps;
        }
      },
      qp->stages);
  EXPECT_EQ(steps, kN);
}

TEST_F(SrbdMpc, BColumnsOfStanceAndSwingFeet) {
  in.contact[2] = {true, false, true, false};
  builder.build(in, *qp);
  const auto& xr = in.xref[2];
  const Mat<3, 3> Rz = legqp::rot_z(xr[2]);
  const Mat<3, 3> I_W = Rz * params.inertia() * Rz.transpose();
  const Vec<3> com = xr.segment<3>(3) + Rz * params.offset();
  at_stage(*qp, 2, [&](const auto& st) {
    if constexpr (std::remove_reference_t<decltype(st)>::nu > 0) {
      for (int i = 0; i < 4; ++i) {
        const bool stance = (i == 0 || i == 2);
        for (int j = 0; j < 3; ++j) {
          const int col = 3 * i + j;
          EXPECT_EQ(st.B.col(col).head(6).cwiseAbs().maxCoeff(), 0.0);
          EXPECT_EQ(st.B(12, col), 0.0);
          // (dt/m) I in the velocity rows for every foot, swing feet included.
          for (int r = 0; r < 3; ++r) EXPECT_DOUBLE_EQ(st.B(9 + r, col), r == j ? params.dt / params.mass : 0.0);
          if (stance) {
            const Vec<3> r = in.p_foot[2][static_cast<std::size_t>(i)] - com;
            const Vec<3> expected = I_W.ldlt().solve(r.cross(Vec<3>::Unit(j))) * params.dt;
            EXPECT_LT((st.B.col(col).segment(6, 3) - expected).cwiseAbs().maxCoeff(), 1e-12);
          } else {
            EXPECT_EQ(st.B.col(col).segment(6, 3).cwiseAbs().maxCoeff(), 0.0) << "swing leg " << i;
          }
        }
      }
    }
  });
}

TEST_F(SrbdMpc, LeverArmStartsAtTheRotatedCom) {
  // A vertical force under the reference CoM (offset included) makes no torque; under the base origin it does.
  params.com_offset = {0.0211, 0.0, -0.0054};  // an offset with an x part, so the rotation shows
  builder = Builder(params, legqp::MpcWeights::move());
  in.xref[1][2] = std::numbers::pi / 2;
  in.contact[1] = {true, false, false, false};
  const Vec<3> base = in.xref[1].segment<3>(3);
  const Vec<3> com = base + Vec<3>(0.0, 0.0211, -0.0054);  // Rz(90 deg) (0.0211, 0, -0.0054), by hand
  Vec<12> u = Vec<12>::Zero();
  u[2] = 100.0;
  in.p_foot[1][0] = com + Vec<3>(0.0, 0.0, -0.3);
  EXPECT_LT((builder.dynamics_B(in, 1) * u).segment<3>(6).norm(), 1e-12);
  in.p_foot[1][0] = base + Vec<3>(0.0, 0.0, -0.3);
  const Vec<3> w = (builder.dynamics_B(in, 1) * u).segment<3>(6);
  // torque (0, -0.0211, 0.0054) x (0, 0, 100) = (-2.11, 0, 0); I_W at 90 deg swaps xx and yy.
  const Mat<3, 3> I_W = legqp::world_inertia(params.inertia(), std::numbers::pi / 2);
  EXPECT_LT((w - I_W.ldlt().solve(Vec<3>(-2.11, 0.0, 0.0)) * params.dt).norm(), 1e-12);
  // Without the offset (the authors' model) the same foot gives no torque.
  legqp::SrbdParams no_offset = params;
  no_offset.com_offset = {0.0, 0.0, 0.0};
  EXPECT_LT((Builder(no_offset).dynamics_B(in, 1) * u).segment<3>(6).norm(), 1e-12);
}

TEST_F(SrbdMpc, ForceBoxesFollowTheContactSchedule) {
  in.contact[3] = {false, true, true, false};
  params.f_min = 5.0;
  builder.set_params(params);
  builder.build(in, *qp);
  at_stage(*qp, 3, [&](const auto& st) {
    if constexpr (std::remove_reference_t<decltype(st)>::nu > 0) {
      for (int i = 0; i < 12; ++i) EXPECT_EQ(st.idxbu[static_cast<std::size_t>(i)], i);
      for (int i = 0; i < 4; ++i) {
        const bool stance = (i == 1 || i == 2);
        const double fxy = stance ? 400.0 : 0.0;
        EXPECT_EQ(st.lbu[3 * i], -fxy);
        EXPECT_EQ(st.ubu[3 * i], fxy);
        EXPECT_EQ(st.lbu[3 * i + 1], -fxy);
        EXPECT_EQ(st.ubu[3 * i + 1], fxy);
        EXPECT_EQ(st.lbu[3 * i + 2], stance ? 5.0 : 0.0);
        EXPECT_EQ(st.ubu[3 * i + 2], stance ? 400.0 : 0.0);
      }
    }
  });
}

TEST_F(SrbdMpc, FrictionRowsAreTheOneSidedPyramidOfEveryFoot) {
  in.contact[0] = {true, false, false, true};
  builder.build(in, *qp);
  const auto& st = qp->stage<0>();
  EXPECT_EQ(st.C.cwiseAbs().maxCoeff(), 0.0);
  const double mu = params.mu;
  for (int i = 0; i < 4; ++i) {  // rows for swing feet too, as in the paper
    Mat<4, 3> expect;
    expect << 1, 0, -mu, 1, 0, mu, 0, 1, -mu, 0, 1, mu;
    EXPECT_EQ((st.D.block<4, 3>(4 * i, 3 * i) - expect).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(st.D.middleRows(4 * i, 4).cwiseAbs().sum(), expect.cwiseAbs().sum());
    for (int r : {0, 2}) {
      EXPECT_TRUE(std::isinf(st.lg[4 * i + r]) && st.lg[4 * i + r] < 0);
      EXPECT_EQ(st.ug[4 * i + r], 0.0);
    }
    for (int r : {1, 3}) {
      EXPECT_EQ(st.lg[4 * i + r], 0.0);
      EXPECT_TRUE(std::isinf(st.ug[4 * i + r]) && st.ug[4 * i + r] > 0);
    }
  }
  // Semantics: inside the cone every row holds; 10 % outside in +x, -x, +y or -y one row fails.
  auto feasible = [&](const Vec<3>& f) {
    Vec<12> u = Vec<12>::Zero();
    u.segment<3>(3) = f;
    const Vec<16> g = st.D * u;
    bool ok = true;
    for (int r = 0; r < 16; ++r) ok = ok && g[r] >= st.lg[r] && g[r] <= st.ug[r];
    return ok;
  };
  const double fz = 80.0;
  EXPECT_TRUE(feasible(Vec<3>(0.7 * mu * fz, -0.7 * mu * fz, fz)));
  EXPECT_FALSE(feasible(Vec<3>(1.1 * mu * fz, 0, fz)));
  EXPECT_FALSE(feasible(Vec<3>(-1.1 * mu * fz, 0, fz)));
  EXPECT_FALSE(feasible(Vec<3>(0, 1.1 * mu * fz, fz)));
  EXPECT_FALSE(feasible(Vec<3>(0, -1.1 * mu * fz, fz)));
}

TEST_F(SrbdMpc, CostIsDiagonalTrackingWithGradientMinusQXref) {
  builder.build(in, *qp);
  const auto w = legqp::MpcWeights::move();
  int stages = 0;
  for_each_stage(
      [&](int k, const auto& st) {
        using St = std::remove_reference_t<decltype(st)>;
        const auto& xr = in.xref[static_cast<std::size_t>(k)];
        for (int i = 0; i < 13; ++i) {
          const double wi = i < 12 ? w.w[static_cast<std::size_t>(i)] : w.w_gravity;
          EXPECT_EQ(st.Q(i, i), wi);
          EXPECT_DOUBLE_EQ(st.q[i], -wi * xr[i]) << "stage " << k << " state " << i;
        }
        EXPECT_EQ((st.Q - Mat<13, 13>(st.Q.diagonal().asDiagonal())).cwiseAbs().maxCoeff(), 0.0);
        if constexpr (St::nu > 0) {
          EXPECT_EQ((st.R - 1e-5 * Mat<12, 12>::Identity()).cwiseAbs().maxCoeff(), 0.0);
          EXPECT_EQ(st.S.cwiseAbs().maxCoeff(), 0.0);
          EXPECT_EQ(st.r.cwiseAbs().maxCoeff(), 0.0);
          EXPECT_EQ(st.b.cwiseAbs().maxCoeff(), 0.0);
        }
        ++stages;
      },
      qp->stages);
  EXPECT_EQ(stages, kN + 1);
  // Switching to the stand preset changes Q after set_matrices.
  builder.set_mode(legqp::MpcMode::kStand);
  builder.build(in, *qp);
  EXPECT_EQ(qp->stage<kN>().Q(1, 1), 30.0);
  EXPECT_EQ(qp->stage<3>().Q(6, 6), 1.0);
}

TEST_F(SrbdMpc, OneEulerStepOfTheContinuousDynamicsIsAxPlusBu) {
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  builder.build(in, *qp);
  int checked = 0;
  for_each_stage(
      [&](int k, const auto& st) {
        if constexpr (std::remove_reference_t<decltype(st)>::nu > 0) {
          Vec<13> x;
          Vec<12> u;
          for (int i = 0; i < 13; ++i) x[i] = d(gen);
          x[12] = 9.8067;
          for (int i = 0; i < 12; ++i) u[i] = 50.0 * d(gen) + (i % 3 == 2 ? 60.0 : 0.0);
          const Vec<13> euler = x + params.dt * srbd_rate(params, in, k, x, u);
          const Vec<13> lin = st.A * x + st.B * u + st.b;
          EXPECT_LT((euler - lin).cwiseAbs().maxCoeff(), 1e-12) << "stage " << k;
          ++checked;
        }
      },
      qp->stages);
  EXPECT_EQ(checked, kN);
}

TEST_F(SrbdMpc, MatricesThenVectorsEqualsAFullBuild) {
  const Input other = legqp::test::random_trot_input<kN>(99);
  builder.build(other, *qp);  // stale content from another cycle
  auto fresh = std::make_unique<Qp>();
  builder.build(in, *fresh);

  // set_vectors alone changes only vectors: matrices still those of `other`.
  builder.set_vectors(in, *qp);
  auto ref_other = std::make_unique<Qp>();
  builder.build(other, *ref_other);
  for_each_stage(
      [&](int, const auto& a, const auto& b, const auto& c) {
        EXPECT_EQ(a.B, b.B);
        EXPECT_EQ(a.A, b.A);
        EXPECT_EQ(a.q, c.q);
        EXPECT_EQ(a.lbu, c.lbu);
        EXPECT_EQ(a.ubu, c.ubu);
      },
      qp->stages, ref_other->stages, fresh->stages);

  builder.set_matrices(in, *qp);
  EXPECT_EQ(qp->x0, fresh->x0);
  for_each_stage(
      [&](int k, const auto& a, const auto& b) {
        EXPECT_TRUE(a.A == b.A && a.B == b.B && a.b == b.b && a.Q == b.Q && a.S == b.S && a.R == b.R &&
                    a.q == b.q && a.r == b.r && a.C == b.C && a.D == b.D && a.lbu == b.lbu && a.ubu == b.ubu &&
                    a.lg == b.lg && a.ug == b.ug && a.idxbu == b.idxbu)
            << "stage " << k;
      },
      qp->stages, fresh->stages);
}

TEST_F(SrbdMpc, BuiltProblemIsValidAndNanInputIsCaught) {
  builder.build(in, *qp);
  EXPECT_EQ(legqp::validate(*qp), legqp::DataCheck::kValid);
  static_assert(Qp::nx0 == 13 && Builder::layout::num_variables == 12 * kN + 13 * kN);
  static_assert(Builder::layout::num_dynamics == 13 * kN && Builder::layout::total_ng == 16 * kN);
  in.p_foot[4][1].x() = std::nan("");
  in.contact[4][1] = true;
  builder.build(in, *qp);
  EXPECT_EQ(legqp::validate(*qp), legqp::DataCheck::kNotFinite);
}

TEST_F(SrbdMpc, GravityStateIsTheModelConstant) {
  in.x0[12] = 0.0;
  builder.build(in, *qp);
  EXPECT_EQ(qp->x0[12], 9.8067);
  EXPECT_TRUE(qp->x0.head<12>() == in.x0.head<12>());
}

TEST_F(SrbdMpc, TrackingConstantCompletesTheObjective) {
  builder.build(in, *qp);
  auto sol = std::make_unique<Builder::Solution>();
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  const Vec<13> qd = builder.q_diagonal();
  double direct = 0.0;
  Vec<13> x = qp->x0;
  for_each_stage(
      [&](int k, const auto& st, auto& s) {
        using St = std::remove_reference_t<decltype(st)>;
        s.x = x;
        const Vec<13> e = x - in.xref[static_cast<std::size_t>(k)];
        direct += 0.5 * e.dot(qd.cwiseProduct(e));
        if constexpr (St::nu > 0) {
          for (int i = 0; i < 12; ++i) s.u[i] = 40.0 * d(gen);
          direct += 0.5 * 1e-5 * s.u.squaredNorm();
          x = st.A * x + st.B * s.u;
        }
      },
      qp->stages, sol->stages);
  EXPECT_NEAR(builder.tracking_cost(*qp, *sol, in), direct, 1e-9 * (1.0 + std::abs(direct)));
}

TEST_F(SrbdMpc, VectorUpdateAndFullBuildMakeNoAllocation) {
  builder.build(in, *qp);
  Input other = legqp::test::random_trot_input<kN>(8);
  std::size_t vec_allocs = 0, full_allocs = 0;
  {
    legqp::test::AllocationWindow w;
    for (int rep = 0; rep < 20; ++rep) {
      other.x0[3] += 1e-3;
      builder.set_vectors(rep % 2 ? in : other, *qp);
    }
    vec_allocs = w.count();
  }
  {
    legqp::test::AllocationWindow w;
    for (int rep = 0; rep < 5; ++rep) builder.build(rep % 2 ? in : other, *qp);
    full_allocs = w.count();
  }
  EXPECT_EQ(vec_allocs, 0u);
  EXPECT_EQ(full_allocs, 0u);
  EXPECT_EQ(qp->x0[3], other.x0[3]);  // the last build (rep 4) used `other`
}

TEST(SrbdMpcShortHorizon, OneStepHorizonBuildsAValidProblem) {
  // N = 1 has no middle segment: stage 0 and the terminal stage only.
  using B1 = legqp::SrbdMpcBuilder<1>;
  static_assert(B1::layout::num_segments == 2 && B1::layout::num_variables == 12 + 13);
  const B1 b;
  const auto in10 = legqp::test::random_trot_input<kN>(21);
  B1::Input in;
  in.x0 = in10.x0;
  in.yaw = in10.yaw;
  in.xref = {in10.xref[0], in10.xref[1]};
  in.contact[0] = in10.contact[0];
  in.p_foot[0] = in10.p_foot[0];
  auto qp = std::make_unique<B1::Problem>();
  b.build(in, *qp);
  EXPECT_EQ(legqp::validate(*qp), legqp::DataCheck::kValid);
  EXPECT_EQ(qp->stage<0>().A, b.dynamics_A(in.yaw));
  EXPECT_EQ(qp->stage<0>().B, b.dynamics_B(in, 0));
  EXPECT_EQ(qp->stage<1>().q, (-b.q_diagonal().cwiseProduct(in.xref[1])).eval());
}
