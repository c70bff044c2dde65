// RiccatiIpm: reference MPC files in every mode, random feasible OCP QPs with active constraints and fixed
// inputs, equality-only problems against a dense KKT solve, bad data, allocation-free solves, warm starts.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>

#include "alloc_counter.hpp"
#include "io/ocp_json.hpp"
#include "legqp/qp/kkt.hpp"
#include "legqp/solvers/ocp/riccati_ipm.hpp"
#include "test_paths.hpp"
#include "random_ocp.hpp"

namespace {

using legqp::test::random_ocp;
using legqp::test::RandomOcpOptions;
template <int N>
using Mat = legqp::Mat<N, N>;
using legqp::IpmMode;
using legqp::IpmSettings;
using legqp::OcpQp;
using legqp::OcpSolution;
using legqp::RiccatiIpm;
using legqp::Status;
using legqp::WarmStart;

static_assert(legqp::QpSolver<RiccatiIpm<OcpQp<legqp::io::MpcFileLayout<10>>>>);
static_assert(legqp::solver_traits<RiccatiIpm>::accepts_ocp && !legqp::solver_traits<RiccatiIpm>::accepts_dense);

template <int N>
std::unique_ptr<OcpQp<legqp::io::MpcFileLayout<N>>> load_file(const std::string& rel) {
  legqp::io::json doc;
  std::string err;
  auto qp = std::make_unique<OcpQp<legqp::io::MpcFileLayout<N>>>();
  EXPECT_TRUE(legqp::io::read_json_file(legqp::test::shared_path(rel), doc, err)) << err;
  EXPECT_TRUE(legqp::io::load_ocp_qp(doc, *qp, err)) << err;
  return qp;
}

constexpr IpmMode kModes[] = {IpmMode::kSpeedAbs, IpmMode::kSpeed, IpmMode::kBalance, IpmMode::kRobust};

template <int N>
void check_reference(const std::string& rel, double obj_ref) {
  using L = legqp::io::MpcFileLayout<N>;
  auto qp = load_file<N>(rel);
  for (IpmMode m : kModes) {
    SCOPED_TRACE(std::string(legqp::to_string(m)));
    auto solver = std::make_unique<RiccatiIpm<OcpQp<L>>>(IpmSettings::for_mode(m));
    auto sol = std::make_unique<OcpSolution<L>>();
    const legqp::SolveInfo info = solver->solve(*qp, *sol);
    ASSERT_EQ(info.status, Status::kSolved);
    EXPECT_LE(info.iterations, IpmSettings::for_mode(m).max_iter);
    EXPECT_TRUE(sol->all_finite());
    const double f = legqp::objective(*qp, *sol);
    const auto res = legqp::kkt_residual(*qp, *sol);
    const double tol = m == IpmMode::kSpeedAbs ? 1e-4 : (m == IpmMode::kSpeed ? 1e-6 : 1e-8);
    EXPECT_NEAR(f, obj_ref, tol * std::abs(obj_ref));
    EXPECT_NEAR(info.objective, f, 1e-12 * std::abs(f));
    if (m != IpmMode::kSpeedAbs) {
      EXPECT_LE(res.max(), tol);
    }
    // The reported residuals are the true ones of the original problem.
    EXPECT_DOUBLE_EQ(info.res_stat, res.stat);
    EXPECT_DOUBLE_EQ(info.res_comp, res.comp);
    EXPECT_LE(res.max(), 1e-4);
  }
}

TEST(RiccatiIpmReference, N10AllModes) { check_reference<10>("data/ocp/qp_N10.json", -23.981824798233); }
TEST(RiccatiIpmReference, N20AllModes) { check_reference<20>("data/ocp/qp_N20.json", -50.439079575236); }

// ---- random problems ----------------------------------------------------------------------------
// N = 6, x0 given (4 states), 3 inputs (2 boxed), 2 general rows, 2 boxed states.
using SmallLayout = legqp::UniformOcpLayout<6, 4, 4, 3, 2, 2, 2>;
// Same with x0 eliminated (stage 0 has no state).
using SmallLayoutNoX0 = legqp::UniformOcpLayout<6, 0, 4, 3, 3, 2, 1>;

template <class L>
int count_active(const OcpQp<L>& qp, const OcpSolution<L>& sol) {
  int active = 0;
  legqp::for_each_stage(
      [&](int, const auto& st, const auto& s) {
        using St = std::remove_cv_t<std::remove_reference_t<decltype(st)>>;
        for (int i = 0; i < St::nbu; ++i)
          if (st.lbu[i] < st.ubu[i] && (s.lam_lbu[i] > 1e-6 || s.lam_ubu[i] > 1e-6)) ++active;
        for (int i = 0; i < St::ng; ++i)
          if (s.lam_lg[i] > 1e-6 || s.lam_ug[i] > 1e-6) ++active;
        for (int i = 0; i < St::nbx; ++i)
          if (s.lam_lbx[i] > 1e-6 || s.lam_ubx[i] > 1e-6) ++active;
      },
      qp.stages, sol.stages);
  return active;
}

template <class L>
void random_suite(bool fix_inputs, unsigned seed) {
  std::mt19937 rng(seed);
  int total_active = 0;
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE(trial);
    auto qp = std::make_unique<OcpQp<L>>();
    random_ocp(*qp, rng, RandomOcpOptions::interior_point(fix_inputs));
    ASSERT_EQ(legqp::validate(*qp), legqp::DataCheck::kValid);
    for (IpmMode m : {IpmMode::kSpeed, IpmMode::kBalance, IpmMode::kRobust}) {
      // Random QPs with many active constraints take 8-16 iterations: HPIPM's 15 of speed is too tight here.
      IpmSettings s = IpmSettings::for_mode(m);
      s.max_iter = std::max(s.max_iter, 30);
      RiccatiIpm<OcpQp<L>> solver(s);
      OcpSolution<L> sol;
      const auto info = solver.solve(*qp, sol);
      ASSERT_EQ(info.status, Status::kSolved) << legqp::to_string(m) << " it " << info.iterations;
      const auto res = legqp::kkt_residual(*qp, sol);
      EXPECT_LE(res.max(), 1e-6) << legqp::to_string(m) << " stat " << res.stat << " eq " << res.eq << " ineq "
                                 << res.ineq << " comp " << res.comp;
      if (m == IpmMode::kBalance) total_active += count_active(*qp, sol);
    }
  }
  EXPECT_GT(total_active, 20);  // the suite really exercises active constraints
}

TEST(RiccatiIpmRandom, FeasibleWithX0) { random_suite<SmallLayout>(false, 11u); }
TEST(RiccatiIpmRandom, FeasibleEliminatedX0) { random_suite<SmallLayoutNoX0>(false, 12u); }
TEST(RiccatiIpmRandom, FixedInputsAndFixedRows) { random_suite<SmallLayout>(true, 13u); }
TEST(RiccatiIpmRandom, FixedInputsEliminatedX0) { random_suite<SmallLayoutNoX0>(true, 14u); }

// ---- equality-only problems against a dense KKT solve --------------------------------------------
using EqLayout = legqp::UniformOcpLayout<5, 3, 3, 2, 0, 0>;

TEST(RiccatiIpmEquality, MatchesDenseKktSolve) {
  std::mt19937 rng(21u);
  for (int trial = 0; trial < 5; ++trial) {
    OcpQp<EqLayout> qp;
    random_ocp(qp, rng, RandomOcpOptions::interior_point(false));
    // Variables z = [u_0, x_1, u_1, ..., x_N]; dense KKT [H E'; E 0] [z; -pi] = [-g; e].
    constexpr int nx = 3, nu = 2, N = 5;
    constexpr int nz = EqLayout::num_variables, ne = EqLayout::num_dynamics;
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(nz, nz), E = Eigen::MatrixXd::Zero(ne, nz);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(nz), e = Eigen::VectorXd::Zero(ne);
    auto u_off = [&](int k) { return k * (nu + nx); };
    auto x_off = [&](int k) { return k * (nu + nx) - nx; };  // k >= 1
    legqp::for_each_stage(
        [&](int k, const auto& st) {
          using St = std::remove_cv_t<std::remove_reference_t<decltype(st)>>;
          if constexpr (St::nu > 0) {
            H.block(u_off(k), u_off(k), nu, nu) = st.R;
            g.segment(u_off(k), nu) = st.r + st.S * qp.x0 * (k == 0 ? 1.0 : 0.0);
          }
          if (k > 0) {
            H.block(x_off(k), x_off(k), nx, nx) = st.Q;
            g.segment(x_off(k), nx) = st.q;
            if constexpr (St::nu > 0) {
              H.block(u_off(k), x_off(k), nu, nx) = st.S;
              H.block(x_off(k), u_off(k), nx, nu) = st.S.transpose();
            }
          }
          if constexpr (St::nx_next > 0) {
            // x_{k+1} - A x_k - B u_k = b_k (+ A x0 for k = 0)
            E.block(k * nx, x_off(k + 1), nx, nx).setIdentity();
            E.block(k * nx, u_off(k), nx, nu) = -st.B;
            if (k > 0) E.block(k * nx, x_off(k), nx, nx) = -st.A;
            e.segment(k * nx, nx) = st.b;
            if (k == 0) e.segment(k * nx, nx) += st.A * qp.x0;
          }
        },
        qp.stages);
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nz + ne, nz + ne);
    K.topLeftCorner(nz, nz) = H;
    K.topRightCorner(nz, ne) = E.transpose();
    K.bottomLeftCorner(ne, nz) = E;
    Eigen::VectorXd rhs(nz + ne);
    rhs << -g, e;
    const Eigen::VectorXd z = K.partialPivLu().solve(rhs);
    RiccatiIpm<OcpQp<EqLayout>> solver;
    OcpSolution<EqLayout> sol;
    const auto info = solver.solve(qp, sol);
    ASSERT_EQ(info.status, Status::kSolved);
    for (int k = 0; k < N; ++k) {
      double err = 0.0;
      legqp::for_each_stage(
          [&](int kk, const auto& s) {
            if (kk != k) return;
            if constexpr (std::remove_cv_t<std::remove_reference_t<decltype(s)>>::nu > 0)
              err = std::max(err, (s.u - z.segment(u_off(kk), nu)).cwiseAbs().maxCoeff());
          },
          sol.stages);
      EXPECT_LT(err, 1e-9);
    }
    // pi_k of the dense solve: stationarity H z + g + E'nu = 0 with nu = -pi in HPIPM's sign.
    EXPECT_LT((sol.stage<N>().x - z.segment(x_off(N), nx)).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT(legqp::kkt_residual(qp, sol).max(), 1e-9);
    EXPECT_LE(info.iterations, 1);
  }
}

// ---- bad data ------------------------------------------------------------------------------------
template <class L>
void expect_status(const OcpQp<L>& qp, Status expected) {
  RiccatiIpm<OcpQp<L>> solver(IpmSettings::for_mode(IpmMode::kBalance));
  OcpSolution<L> sol;
  const auto info = solver.solve(qp, sol);
  EXPECT_EQ(info.status, expected) << legqp::to_string(info.status);
  EXPECT_TRUE(sol.all_finite());
  EXPECT_TRUE(sol.template stage<0>().x.isApprox(qp.x0) || qp.x0.size() == 0);
}

TEST(RiccatiIpmBadInput, NanInfCrossedBoundsIndefiniteInfeasible) {
  std::mt19937 rng(31u);
  OcpQp<SmallLayout> base;
  random_ocp(base, rng, RandomOcpOptions::interior_point(false));
  {
    auto qp = base;
    qp.stage<2>().A(1, 1) = std::nan("");
    expect_status(qp, Status::kInvalidInput);
  }
  {
    auto qp = base;
    qp.stage<3>().Q(0, 0) = legqp::kInf;
    expect_status(qp, Status::kInvalidInput);
  }
  {
    auto qp = base;
    qp.stage<1>().D(0, 0) = -legqp::kInf;
    expect_status(qp, Status::kInvalidInput);
  }
  {
    auto qp = base;
    qp.stage<1>().lbu[0] = qp.stage<1>().ubu[0] + 1.0;
    expect_status(qp, Status::kInvalidInput);
  }
  {
    auto qp = base;
    qp.stage<2>().R = -Mat<3>::Identity();
    expect_status(qp, Status::kNotConvex);
  }
  {
    // A fixed input that violates a general row that sees only it.
    auto qp = base;
    auto& st = qp.stage<2>();
    st.lbu[0] = st.ubu[0] = 1.0;
    st.C.row(0).setZero();
    st.D.row(0).setZero();
    st.D(0, st.idxbu[0]) = 1.0;
    st.lg[0] = -legqp::kInf;
    st.ug[0] = 0.5;
    expect_status(qp, Status::kPrimalInfeasible);
  }
  {
    // A state box that the dynamics cannot reach: the IPM must not report solved.
    auto qp = base;
    qp.stage<1>().A.setZero();
    qp.stage<1>().B.setZero();
    qp.stage<1>().b.setZero();
    qp.stage<2>().lbx[0] = 1.0;
    qp.stage<2>().ubx[0] = 2.0;
    RiccatiIpm<OcpQp<SmallLayout>> solver(IpmSettings::for_mode(IpmMode::kRobust));
    OcpSolution<SmallLayout> sol;
    const auto info = solver.solve(qp, sol);
    EXPECT_NE(info.status, Status::kSolved);
    EXPECT_TRUE(info.status == Status::kPrimalInfeasible || info.status == Status::kMaxIterations ||
                info.status == Status::kNumericalFailure)
        << legqp::to_string(info.status);
    EXPECT_TRUE(sol.all_finite());
  }
}

// ---- allocation-free repeated solves -------------------------------------------------------------
TEST(RiccatiIpmAllocation, NoHeapInRepeatedSolvesN20) {
  using L = legqp::io::MpcFileLayout<20>;
  auto qp = load_file<20>("data/ocp/qp_N20.json");
  auto solver = std::make_unique<RiccatiIpm<OcpQp<L>>>(IpmSettings::for_mode(IpmMode::kBalance));
  auto sol = std::make_unique<OcpSolution<L>>();
  solver->solve(*qp, *sol);
  legqp::test::AllocationWindow window;
  for (int r = 0; r < 3; ++r) {
    solver->solve(*qp, *sol);
    solver->solve(*qp, *sol, WarmStart::kPrimalDual);
  }
  EXPECT_EQ(window.count(), 0u);
}

// ---- warm start along a shifted MPC sequence -----------------------------------------------------
TEST(RiccatiIpmWarmStart, ShiftedSequenceNeedsFewerIterations) {
  using L = legqp::io::MpcFileLayout<10>;
  auto qp = load_file<10>("data/ocp/qp_N10.json");
  auto solver = std::make_unique<RiccatiIpm<OcpQp<L>>>(IpmSettings::for_mode(IpmMode::kSpeed));
  auto warm = std::make_unique<OcpSolution<L>>();
  auto cold = std::make_unique<OcpSolution<L>>();
  ASSERT_EQ(solver->solve(*qp, *warm).status, Status::kSolved);
  std::mt19937 rng(41u);
  std::normal_distribution<double> noise(0.0, 1.0);
  int it_warm = 0, it_cold = 0;
  for (int step = 0; step < 10; ++step) {
    auto& b0 = qp->template stage<0>().b;
    for (int i = 0; i < b0.size(); ++i) b0[i] += 0.002 * (1.0 + std::abs(b0[i])) * noise(rng);
    const auto iw = solver->solve(*qp, *warm, WarmStart::kPrimalDual);
    const auto ic = solver->solve(*qp, *cold);
    ASSERT_EQ(iw.status, Status::kSolved);
    ASSERT_EQ(ic.status, Status::kSolved);
    EXPECT_LE(legqp::kkt_residual(*qp, *warm).max(), 1e-6);
    EXPECT_NEAR(iw.objective, ic.objective, 1e-6 * std::abs(ic.objective));
    it_warm += iw.iterations;
    it_cold += ic.iterations;
  }
  EXPECT_LT(it_warm, it_cold);
}

// The sparse kernels of the Riccati recursion against Eigen's dense products, on patterns from empty to full.
TEST(RiccatiIpmKernels, ColPatternProductsMatchDense) {
  std::mt19937 rng(7u);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double density : {0.0, 0.1, 0.3, 0.6, 1.0}) {
    SCOPED_TRACE(density);
    Eigen::Matrix<double, 13, 12> m;
    for (int r = 0; r < 13; ++r)
      for (int c = 0; c < 12; ++c) m(r, c) = u(rng) < 2.0 * density - 1.0 ? u(rng) : 0.0;
    legqp::detail::ColPattern<13, 12> pat;
    pat.find(m);
    EXPECT_EQ(pat.start[12], static_cast<int>((m.array() != 0.0).count()));
    EXPECT_EQ(pat.sparse, 3 * pat.start[12] <= 13 * 12);
    const Eigen::Matrix<double, 12, 1> x = Eigen::Matrix<double, 12, 1>::Random();
    const Eigen::Matrix<double, 13, 1> y = Eigen::Matrix<double, 13, 1>::Random();
    Eigen::Matrix<double, 13, 1> mx = y;
    pat.add_mul(m, x, mx);
    EXPECT_LE((mx - (y + m * x)).cwiseAbs().maxCoeff(), 1e-14);
    Eigen::Matrix<double, 12, 1> mty = x;
    pat.add_tmul(m, y, mty);
    EXPECT_LE((mty - (x + m.transpose() * y)).cwiseAbs().maxCoeff(), 1e-14);
    Eigen::Matrix<double, 13, 13> P = Eigen::Matrix<double, 13, 13>::Random();
    Eigen::Matrix<double, 13, 1> pc;
    for (int c = 0; c < 12; ++c) {
      pat.mul_col(P, m, c, pc);
      EXPECT_LE((pc - P * m.col(c)).cwiseAbs().maxCoeff(), 1e-14);
      EXPECT_NEAR(pat.col_dot(m, c, y), m.col(c).dot(y), 1e-14);
    }
  }
}

// Dense stage matrices (no zero to skip) and the MPC's sparse ones give the same solution: the MPC file with
// every zero of A and B replaced by a tiny entry is solved by the dense kernels, and its solution stays within
// 1e-9 of the original's.
TEST(RiccatiIpmKernels, SparseAndDensePathsAgreeOnTheMpc) {
  using L = legqp::io::MpcFileLayout<20>;
  auto qp = load_file<20>("data/ocp/qp_N20.json");
  auto dense = std::make_unique<OcpQp<L>>(*qp);
  legqp::for_each_stage(
      [](int, auto& st) {
        using St = std::remove_cv_t<std::remove_reference_t<decltype(st)>>;
        if constexpr (St::nx_next > 0) {
          st.A = (st.A.array() == 0.0).select(1e-300, st.A);
          st.B = (st.B.array() == 0.0).select(1e-300, st.B);
        }
      },
      dense->stages);
  for (IpmMode m : kModes) {
    SCOPED_TRACE(std::string(legqp::to_string(m)));
    auto solver = std::make_unique<RiccatiIpm<OcpQp<L>>>(IpmSettings::for_mode(m));
    auto a = std::make_unique<OcpSolution<L>>();
    auto b = std::make_unique<OcpSolution<L>>();
    const auto ia = solver->solve(*qp, *a);
    const auto ib = solver->solve(*dense, *b);
    ASSERT_EQ(ia.status, Status::kSolved);
    ASSERT_EQ(ib.status, Status::kSolved);
    EXPECT_EQ(ia.iterations, ib.iterations);
    double du = 0.0;
    legqp::for_each_stage(
        [&](int, const auto& sa, const auto& sb) {
          if constexpr (std::remove_cv_t<std::remove_reference_t<decltype(sa.u)>>::SizeAtCompileTime > 0)
            du = std::max(du, (sa.u - sb.u).cwiseAbs().maxCoeff());
        },
        a->stages, b->stages);
    EXPECT_LE(du, 1e-9);
  }
}

// The MPC's S is zero and the residuals and barrier blocks then skip it; a cross term that appears later (the
// Hessian declared changed, nothing else) is found and used: the same object gives what a fresh one gives, and
// not the answer without the term.
TEST(RiccatiIpmKernels, CrossTermThatAppearsIsUsed) {
  using L = legqp::io::MpcFileLayout<10>;
  auto qp = load_file<10>("data/ocp/qp_N10.json");
  auto solver = std::make_unique<RiccatiIpm<OcpQp<L>>>(IpmSettings::for_mode(IpmMode::kBalance));
  auto without = std::make_unique<OcpSolution<L>>();
  ASSERT_EQ(solver->solve(*qp, *without).status, Status::kSolved);
  auto& st = qp->template stage<4>();
  ASSERT_EQ(st.S.cwiseAbs().maxCoeff(), 0.0);
  // A coupling of input 2 and state 5 at half the geometric mean of their weights keeps the block convex.
  st.S(2, 5) = 0.5 * std::sqrt(st.R(2, 2) * st.Q(5, 5));
  ASSERT_GT(st.S(2, 5), 0.0);
  auto same = std::make_unique<OcpSolution<L>>(*without);
  const auto info = solver->solve(*qp, *same, WarmStart::kPrimalDual, legqp::ProblemChange{true, false, false});
  ASSERT_EQ(info.status, Status::kSolved);
  auto fresh = std::make_unique<RiccatiIpm<OcpQp<L>>>(IpmSettings::for_mode(IpmMode::kBalance));
  auto ref = std::make_unique<OcpSolution<L>>();
  ASSERT_EQ(fresh->solve(*qp, *ref).status, Status::kSolved);
  double d_ref = 0.0, d_without = 0.0;
  legqp::for_each_stage(
      [&](int, const auto& a, const auto& b, const auto& c) {
        if constexpr (std::remove_cv_t<std::remove_reference_t<decltype(a.u)>>::SizeAtCompileTime > 0) {
          d_ref = std::max(d_ref, (a.u - b.u).cwiseAbs().maxCoeff());
          d_without = std::max(d_without, (a.u - c.u).cwiseAbs().maxCoeff());
        }
      },
      same->stages, ref->stages, without->stages);
  // Forces of order 100 N, both solves within the KKT tolerances; the coupling moves them by tens of newtons.
  EXPECT_LE(d_ref, 1e-2);
  EXPECT_GT(d_without, 1.0);
}

// A warm start with the Hessian of the last probed problem skips the convexity probe (one factorisation per
// iteration, none more), gives what a fresh solver gives, and a changed Hessian is probed again: an
// indefinite R is still caught.
TEST(RiccatiIpmWarmStart, SameHessianSkipsTheProbeAndAChangedOneIsProbed) {
  using L = legqp::io::MpcFileLayout<10>;
  auto qp = load_file<10>("data/ocp/qp_N10.json");
  auto solver = std::make_unique<RiccatiIpm<OcpQp<L>>>(IpmSettings::for_mode(IpmMode::kBalance));
  auto sol = std::make_unique<OcpSolution<L>>();
  const auto cold = solver->solve(*qp, *sol);
  ASSERT_EQ(cold.status, Status::kSolved);
  EXPECT_EQ(cold.factorizations, cold.iterations + 1);
  auto start = std::make_unique<OcpSolution<L>>(*sol);
  auto& b0 = qp->template stage<0>().b;
  for (int i = 0; i < b0.size(); ++i) b0[i] *= (i % 2 ? 0.99 : 1.01);
  const auto warm = solver->solve(*qp, *sol, WarmStart::kPrimalDual);
  ASSERT_EQ(warm.status, Status::kSolved);
  EXPECT_EQ(warm.factorizations, warm.iterations);
  // A fresh solver (nothing remembered) probes, and reaches the same point.
  auto fresh = std::make_unique<RiccatiIpm<OcpQp<L>>>(IpmSettings::for_mode(IpmMode::kBalance));
  auto other = std::make_unique<OcpSolution<L>>(*start);
  const auto probed = fresh->solve(*qp, *other, WarmStart::kPrimalDual);
  ASSERT_EQ(probed.status, Status::kSolved);
  EXPECT_EQ(probed.factorizations, probed.iterations + 1);
  EXPECT_EQ(probed.iterations, warm.iterations);
  EXPECT_LE((other->template stage<0>().u - sol->template stage<0>().u).cwiseAbs().maxCoeff(), 1e-12);
  // An indefinite input Hessian at one stage: the warm start must probe, and says not_convex.
  qp->template stage<3>().R(2, 2) = -50.0;
  EXPECT_EQ(solver->solve(*qp, *sol, WarmStart::kPrimalDual).status, Status::kNotConvex);
}

// ProblemChange: a declared change gives bitwise the undeclared solve's result (vectors only on the reference
// problem; new bounds with the Hessian kept on a random one), stage 0's rows fixed by x_0 are checked again, and a
// fresh object or one after invalid data checks everything whatever is declared. A declared solve allocates nothing.
template <class L>
void expect_same_solution(const OcpSolution<L>& a, const OcpSolution<L>& b) {
  legqp::for_each_stage(
      [&](int k, const auto& x, const auto& y) {
        SCOPED_TRACE(k);
        EXPECT_EQ(x.u, y.u);
        EXPECT_EQ(x.x, y.x);
        EXPECT_EQ(x.pi, y.pi);
        EXPECT_EQ(x.lam_lbu, y.lam_lbu);
        EXPECT_EQ(x.lam_ubu, y.lam_ubu);
        EXPECT_EQ(x.lam_lg, y.lam_lg);
        EXPECT_EQ(x.lam_ug, y.lam_ug);
      },
      a.stages, b.stages);
}

TEST(RiccatiIpmWarmStart, DeclaredChangeGivesTheUndeclaredResult) {
  using L = legqp::io::MpcFileLayout<10>;
  auto qp = load_file<10>("data/ocp/qp_N10.json");
  auto plain = std::make_unique<RiccatiIpm<OcpQp<L>>>(IpmSettings::for_mode(IpmMode::kSpeedAbs));
  auto declared = std::make_unique<RiccatiIpm<OcpQp<L>>>(IpmSettings::for_mode(IpmMode::kSpeedAbs));
  auto a = std::make_unique<OcpSolution<L>>();
  auto b = std::make_unique<OcpSolution<L>>();
  ASSERT_EQ(plain->solve(*qp, *a).status, Status::kSolved);
  ASSERT_EQ(declared->solve(*qp, *b, WarmStart::kNone, legqp::ProblemChange::vectors_only()).status, Status::kSolved);
  expect_same_solution(*a, *b);
  for (int t = 0; t < 3; ++t) {
    auto& b0 = qp->template stage<0>().b;
    for (int i = 0; i < b0.size(); ++i) b0[i] *= (i % 2 ? 0.99 : 1.01);
    qp->template stage<4>().r[2] += 0.5;
    const auto pi = plain->solve(*qp, *a, WarmStart::kPrimalDual);
    legqp::test::AllocationWindow w;
    const auto di = declared->solve(*qp, *b, WarmStart::kPrimalDual, legqp::ProblemChange::vectors_only());
    EXPECT_EQ(w.count(), 0u);
    ASSERT_EQ(pi.status, Status::kSolved);
    EXPECT_EQ(di.status, pi.status);
    EXPECT_EQ(di.iterations, pi.iterations);
    expect_same_solution(*a, *b);
  }
  // A NaN in a matrix declared unchanged is the caller's broken promise: the final KKT check still refuses it.
  auto broken = std::make_unique<OcpQp<L>>(*qp);
  broken->template stage<2>().B(5, 3) = std::nan("");
  EXPECT_NE(declared->solve(*broken, *b, WarmStart::kPrimalDual, legqp::ProblemChange::vectors_only()).status,
            Status::kSolved);
  EXPECT_EQ(plain->solve(*broken, *a, WarmStart::kPrimalDual).status, Status::kInvalidInput);
}

TEST(RiccatiIpmWarmStart, DeclaredChangeRechecksWhatItMust) {
  std::mt19937 rng(17u);
  auto qp = std::make_unique<OcpQp<SmallLayout>>();
  random_ocp(*qp, rng, RandomOcpOptions::interior_point(/*fix_inputs=*/true));
  // A row of stage 0 that only x_0 determines: dropped by the analysis, its feasibility depends on x_0 alone.
  auto& st0 = qp->template stage<0>();
  st0.C.row(1).setZero();
  st0.D.row(1).setZero();
  st0.C(1, 0) = 1.0;
  st0.lg[1] = qp->x0[0] - 0.1;
  st0.ug[1] = qp->x0[0] + 0.1;
  auto plain = std::make_unique<RiccatiIpm<OcpQp<SmallLayout>>>(IpmSettings::for_mode(IpmMode::kBalance));
  auto declared = std::make_unique<RiccatiIpm<OcpQp<SmallLayout>>>(IpmSettings::for_mode(IpmMode::kBalance));
  auto a = std::make_unique<OcpSolution<SmallLayout>>();
  auto b = std::make_unique<OcpSolution<SmallLayout>>();
  ASSERT_EQ(plain->solve(*qp, *a).status, Status::kSolved);
  ASSERT_EQ(declared->solve(*qp, *b).status, Status::kSolved);
  // New bounds, the Hessian kept.
  legqp::for_each_stage(
      [&](int, auto& st) {
        for (int i = 0; i < st.ubx.size(); ++i) st.ubx[i] += 0.02;
      },
      qp->stages);
  const auto pi = plain->solve(*qp, *a, WarmStart::kPrimalDual);
  const auto di = declared->solve(*qp, *b, WarmStart::kPrimalDual, legqp::ProblemChange::same_hessian());
  ASSERT_EQ(pi.status, Status::kSolved);
  EXPECT_EQ(di.status, pi.status);
  EXPECT_EQ(di.iterations, pi.iterations);
  expect_same_solution(*a, *b);
  // x_0 moved out of the row's bounds, everything else declared unchanged: primal infeasible, as undeclared.
  auto moved = std::make_unique<OcpQp<SmallLayout>>(*qp);
  moved->x0[0] += 0.5;
  EXPECT_EQ(plain->solve(*moved, *a, WarmStart::kPrimalDual).status, Status::kPrimalInfeasible);
  EXPECT_EQ(declared->solve(*moved, *b, WarmStart::kPrimalDual, legqp::ProblemChange::vectors_only()).status,
            Status::kPrimalInfeasible);
  // A fresh object checks everything: crossed bounds declared unchanged are still invalid input.
  auto crossed = std::make_unique<OcpQp<SmallLayout>>(*qp);
  crossed->template stage<3>().lbx[0] = crossed->template stage<3>().ubx[0] + 1.0;
  auto fresh = std::make_unique<RiccatiIpm<OcpQp<SmallLayout>>>();
  EXPECT_EQ(fresh->solve(*crossed, *b, WarmStart::kNone, legqp::ProblemChange::vectors_only()).status,
            Status::kInvalidInput);
  // And so does the solve after one that found invalid data (the problem then is not what was checked before).
  EXPECT_EQ(fresh->solve(*crossed, *b, WarmStart::kNone, legqp::ProblemChange::vectors_only()).status,
            Status::kInvalidInput);
  ASSERT_EQ(declared->solve(*qp, *b).status, Status::kSolved);
  auto nan_q = std::make_unique<OcpQp<SmallLayout>>(*qp);
  nan_q->template stage<1>().q[0] = std::nan("");  // a vector: checked whatever is declared
  EXPECT_EQ(declared->solve(*nan_q, *b, WarmStart::kPrimalDual, legqp::ProblemChange::vectors_only()).status,
            Status::kInvalidInput);
  EXPECT_EQ(declared->solve(*crossed, *b, WarmStart::kPrimalDual, legqp::ProblemChange::vectors_only()).status,
            Status::kInvalidInput);
}

// speed_abs stops on mu as HPIPM's SPEED_ABS does, and on stationarity too: warm-started from a far point (the
// solution of a problem whose dynamics offset is 30 % off), a `solved` exit is stationary to tol_stat.
TEST(RiccatiIpmWarmStart, SpeedAbsSolvedFromAFarStartIsStationary) {
  using L = legqp::io::MpcFileLayout<20>;
  auto qp = load_file<20>("data/ocp/qp_N20.json");
  const IpmSettings s = IpmSettings::for_mode(IpmMode::kSpeedAbs);
  auto solver = std::make_unique<RiccatiIpm<OcpQp<L>>>(s);
  auto sol = std::make_unique<OcpSolution<L>>();
  ASSERT_EQ(solver->solve(*qp, *sol).status, Status::kSolved);
  std::mt19937 rng(5u);
  std::uniform_real_distribution<double> f(0.7, 1.3);
  int solved = 0;
  for (int t = 0; t < 20; ++t) {
    auto far = std::make_unique<OcpQp<L>>(*qp);
    legqp::for_each_stage(
        [&](int, auto& st) {
          for (int i = 0; i < st.b.size(); ++i) st.b[i] *= f(rng);
          for (int i = 0; i < st.r.size(); ++i) st.r[i] *= f(rng);
        },
        far->stages);
    auto start = std::make_unique<OcpSolution<L>>(*sol);
    const auto info = solver->solve(*far, *start, WarmStart::kPrimalDual);
    if (info.status != Status::kSolved) continue;
    ++solved;
    EXPECT_LE(legqp::kkt_residual(*far, *start).stat, s.tol_stat);
  }
  EXPECT_GT(solved, 0);
}

}  // namespace

// ---- valid but hard data (issue 14's corpus): never an assertion, never a false "solved" ----------------------
namespace {

using LpLayout = legqp::UniformOcpLayout<4, 2, 2, 2, 2, 1, 0>;  // every input boxed, one general row per stage

// A bounded LP: no Hessian at all, cost on the (boxed) inputs only, rows loose.
OcpQp<LpLayout> bounded_lp() {
  OcpQp<LpLayout> qp;
  std::mt19937 rng(5u);
  legqp::test::random_ocp(qp, rng, legqp::test::RandomOcpOptions::interior_point(false));
  legqp::for_each_stage(
      [](int, auto& st) {
        st.Q.setZero();
        st.R.setZero();
        st.S.setZero();
        st.q.setZero();
        for (int i = 0; i < st.r.size(); ++i) st.r[i] = (i % 2 ? 1.0 : -1.0);
        for (int i = 0; i < st.lbu.size(); ++i) {
          st.lbu[i] = -1.0;
          st.ubu[i] = 1.0;
        }
        for (int i = 0; i < st.lg.size(); ++i) {
          st.lg[i] = -legqp::kInf;
          st.ug[i] = legqp::kInf;
        }
      },
      qp.stages);
  return qp;
}

// bounded_lp with one input that loses its box while its cost stays: unbounded below.
OcpQp<LpLayout> unbounded_lp() {
  auto qp = bounded_lp();
  qp.stage<1>().lbu[0] = -legqp::kInf;
  qp.stage<1>().ubu[0] = legqp::kInf;
  return qp;
}

// bounded_lp with a row asking for more than the boxes allow: infeasible.
OcpQp<LpLayout> infeasible_row_lp() {
  auto qp = bounded_lp();
  auto& st = qp.stage<2>();
  st.C.setZero();
  st.D.setZero();
  st.D(0, 0) = 1.0;
  st.lg[0] = 2.0;
  st.ug[0] = 3.0;
  return qp;
}

enum class Expect { kFeasible, kInfeasible, kUnbounded };

template <class L>
void expect_honest(const OcpQp<L>& qp, Expect what, const char* name) {
  for (IpmMode m : {IpmMode::kSpeedAbs, IpmMode::kSpeed, IpmMode::kBalance, IpmMode::kRobust}) {
    SCOPED_TRACE(testing::Message() << name << " mode " << legqp::to_string(m));
    RiccatiIpm<OcpQp<L>> solver(IpmSettings::for_mode(m));
    OcpSolution<L> sol;
    const auto info = solver.solve(qp, sol);
    EXPECT_NE(info.status, Status::kInvalidInput);
    EXPECT_NE(info.status, Status::kNotConvex);
    if (info.usable()) EXPECT_TRUE(sol.all_finite());
    if (info.ok()) EXPECT_TRUE(solver.kkt_tolerance().admits(legqp::kkt_residual(qp, sol)));
    if (what != Expect::kFeasible) EXPECT_FALSE(info.usable()) << legqp::to_string(info.status);
    if (what != Expect::kInfeasible) EXPECT_NE(info.status, Status::kPrimalInfeasible);
  }
}

}  // namespace

TEST(RiccatiIpmBadInput, ValidButHardDataGetsAnHonestStatus) {
  std::mt19937 rng(41u);
  OcpQp<SmallLayout> base;
  random_ocp(base, rng, RandomOcpOptions::interior_point(false));
  {
    auto qp = base;
    qp.stage<2>().Q(0, 0) = 1e300;  // convex, absurdly stiff
    expect_honest(qp, Expect::kFeasible, "Q 1e300");
  }
  {
    auto qp = base;
    qp.stage<1>().D(0, 1) = 1e300;
    expect_honest(qp, Expect::kFeasible, "D 1e300");
  }
  {
    auto qp = base;
    qp.stage<3>().q[1] = 1e300;
    expect_honest(qp, Expect::kFeasible, "q 1e300");
  }
  expect_honest(bounded_lp(), Expect::kFeasible, "bounded LP");
  expect_honest(unbounded_lp(), Expect::kUnbounded, "unbounded LP");
  expect_honest(infeasible_row_lp(), Expect::kInfeasible, "infeasible row");
}

// Certificates (as DenseIpm's, on the stage structure): the modes with the iterations for it (balance, robust)
// return kPrimalInfeasible on contradictory rows, on a state box the dynamics cannot reach and on the shared MPC
// with a force row that asks more than its box allows, and kDualInfeasible on an LP unbounded below. They never
// certify a feasible, bounded problem (the shared MPC problems and the random ones of this file).
TEST(RiccatiIpmStatus, CertificatesOfInfeasibleAndUnboundedProblems) {
  for (IpmMode m : {IpmMode::kBalance, IpmMode::kRobust}) {
    SCOPED_TRACE(std::string(legqp::to_string(m)));
    auto status = [&](const auto& qp) {
      using Qp = std::remove_cvref_t<decltype(qp)>;
      auto solver = std::make_unique<RiccatiIpm<Qp>>(IpmSettings::for_mode(m));
      auto sol = std::make_unique<legqp::OcpSolution<typename Qp::layout>>();
      const auto info = solver->solve(qp, *sol);
      EXPECT_TRUE(sol->all_finite());
      return info.status;
    };
    EXPECT_EQ(status(infeasible_row_lp()), Status::kPrimalInfeasible);
    EXPECT_EQ(status(unbounded_lp()), Status::kDualInfeasible);
    {
      std::mt19937 rng(41u);
      OcpQp<SmallLayout> qp;
      random_ocp(qp, rng, RandomOcpOptions::interior_point(false));
      EXPECT_EQ(status(qp), Status::kSolved);
      qp.stage<1>().A.setZero();  // x_2 = 0 whatever the inputs, and its box asks for [1, 2]
      qp.stage<1>().B.setZero();
      qp.stage<1>().b.setZero();
      qp.stage<2>().lbx[0] = 1.0;
      qp.stage<2>().ubx[0] = 2.0;
      EXPECT_EQ(status(qp), Status::kPrimalInfeasible);
    }
    for (const char* file : {"data/ocp/qp_N10.json", "data/ocp/qp_N20.json"}) {
      SCOPED_TRACE(file);
      if (std::string(file).find("N10") != std::string::npos) {
        auto qp = load_file<10>(file);
        EXPECT_EQ(status(*qp), Status::kSolved);
        // Stage 3: a general row on one boxed, free force alone, asking 10 N above its upper bound.
        auto& st = qp->template stage<3>();
        int j = -1;
        for (int i = 0; i < st.nbu && j < 0; ++i)
          if (st.lbu[i] < st.ubu[i] && legqp::finite_upper(st.ubu[i])) j = i;
        ASSERT_GE(j, 0);
        st.C.row(0).setZero();
        st.D.row(0).setZero();
        st.D(0, st.idxbu[j]) = 1.0;
        st.lg[0] = st.ubu[j] + 10.0;
        st.ug[0] = legqp::kInf;
        EXPECT_EQ(status(*qp), Status::kPrimalInfeasible);
      } else {
        EXPECT_EQ(status(*load_file<20>(file)), Status::kSolved);
      }
    }
  }
}

// The shared N = 10 problem, warm-started from its solution after a perturbation of 100 % (b_0 doubled): the
// unsolved exits once took maxCoeff() of the terminal stage's empty multiplier vector (an Eigen assertion).
TEST(RiccatiIpmBadInput, FarWarmStartOnTheSharedProblemDoesNotAssert) {
  using L = legqp::io::MpcFileLayout<10>;
  auto qp = std::make_unique<OcpQp<L>>();
  std::string err;
  legqp::io::json doc;
  ASSERT_TRUE(legqp::io::read_json_file(legqp::test::shared_path("data/ocp/qp_N10.json"), doc, err)) << err;
  ASSERT_TRUE(legqp::io::load_ocp_qp(doc, *qp, err)) << err;
  for (IpmMode m : {IpmMode::kSpeedAbs, IpmMode::kSpeed, IpmMode::kBalance, IpmMode::kRobust}) {
    auto solver = std::make_unique<RiccatiIpm<OcpQp<L>>>(IpmSettings::for_mode(m));
    auto sol = std::make_unique<OcpSolution<L>>();
    ASSERT_EQ(solver->solve(*qp, *sol).status, Status::kSolved);
    auto far = std::make_unique<OcpQp<L>>(*qp);
    far->stage<0>().b *= 2.0;
    const auto info = solver->solve(*far, *sol, legqp::WarmStart::kPrimalDual);
    EXPECT_NE(info.status, Status::kInvalidInput) << legqp::to_string(m);
    if (info.ok()) EXPECT_LE(legqp::kkt_residual(*far, *sol).max(), 1e-6);
  }
}
