// The OCP QP container, the JSON reader and the shared KKT residual, checked against HPIPM's stored solution.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>

#include "io/ocp_json.hpp"
#include "legqp/qp/kkt.hpp"
#include "test_paths.hpp"

namespace {

template <int N>
void check_reference(const std::string& file, double obj_expected) {
  using L = legqp::io::MpcFileLayout<N>;
  legqp::io::json doc;
  std::string err;
  ASSERT_TRUE(legqp::io::read_json_file(legqp::test::shared_path(file), doc, err)) << err;
  auto qp = std::make_unique<legqp::OcpQp<L>>();
  auto sol = std::make_unique<legqp::OcpSolution<L>>();
  ASSERT_TRUE(legqp::io::load_ocp_qp(doc, *qp, err)) << err;
  ASSERT_TRUE(legqp::io::load_ocp_solution(doc, "reference_balance_tight", *sol, err)) << err;
  EXPECT_EQ(legqp::validate(*qp), legqp::DataCheck::kValid);
  const double f = legqp::objective(*qp, *sol);
  EXPECT_NEAR(f, obj_expected, 1e-8 * std::abs(obj_expected));
  const auto res = legqp::kkt_residual(*qp, *sol);
  // HPIPM reports ~1e-12; our yardstick must agree that this point is a KKT point.
  EXPECT_LT(res.stat, 1e-8);
  EXPECT_LT(res.eq, 1e-8);
  EXPECT_LT(res.ineq, 1e-8);
  EXPECT_LT(res.comp, 1e-8);
  // A perturbed point must be seen as one.
  sol->template stage<1>().u[2] += 1e-3;
  const auto bad = legqp::kkt_residual(*qp, *sol);
  EXPECT_GT(bad.eq, 1e-5);
}

}  // namespace

TEST(OcpQpReference, N10HpipmSolutionIsKktPoint) { check_reference<10>("data/ocp/qp_N10.json", -23.981824798233); }
TEST(OcpQpReference, N20HpipmSolutionIsKktPoint) { check_reference<20>("data/ocp/qp_N20.json", -50.439079575236); }

TEST(OcpQpReader, RejectsWrongHorizon) {
  legqp::io::json doc;
  std::string err;
  ASSERT_TRUE(legqp::io::read_json_file(legqp::test::shared_path("data/ocp/qp_N10.json"), doc, err)) << err;
  auto qp = std::make_unique<legqp::OcpQp<legqp::io::MpcFileLayout<20>>>();
  EXPECT_FALSE(legqp::io::load_ocp_qp(doc, *qp, err));
  EXPECT_NE(err.find("stages"), std::string::npos);
}

TEST(OcpQpValidate, FlagsNanAndCrossedBounds) {
  using L = legqp::UniformOcpLayout<3, 2, 2, 1, 1, 1>;
  legqp::OcpQp<L> qp;
  for_each_stage([](int, auto& st) { st.R.setIdentity(); st.Q.setIdentity(); }, qp.stages);
  EXPECT_EQ(legqp::validate(qp), legqp::DataCheck::kValid);
  qp.stage<1>().A(0, 0) = std::nan("");
  EXPECT_EQ(legqp::validate(qp), legqp::DataCheck::kNotFinite);
  // Declared unchanged, the matrices are not read again.
  EXPECT_EQ(legqp::validate(qp, legqp::ProblemChange::vectors_only()), legqp::DataCheck::kValid);
  qp.stage<1>().A(0, 0) = 0.0;
  qp.stage<2>().lbu[0] = 1.0;
  qp.stage<2>().ubu[0] = 0.0;
  EXPECT_EQ(legqp::validate(qp), legqp::DataCheck::kBadBounds);
  qp.stage<2>().ubu[0] = 2.0;
  qp.stage<2>().idxbu[0] = 7;
  EXPECT_EQ(legqp::validate(qp), legqp::DataCheck::kBadIndex);
  EXPECT_EQ(legqp::to_string(legqp::validate(qp)), "bad_index");
}

TEST(OcpLayout, SizesAndStageOrder) {
  using L = legqp::UniformOcpLayout<10, 0, 13, 12, 12, 16>;
  static_assert(L::N == 10 && L::num_stages == 11 && L::num_segments == 3);
  static_assert(L::num_variables == 10 * 12 + 10 * 13);
  static_assert(L::num_dynamics == 10 * 13);
  legqp::StageArray<L, legqp::OcpStageSolution> a;
  int expect = 0;
  for_each_stage([&](int k, auto&) { EXPECT_EQ(k, expect++); }, a);
  EXPECT_EQ(expect, 11);
  int steps = 0;
  legqp::for_each_step_reverse([&](int k, auto, auto) { EXPECT_EQ(k, 9 - steps++); }, a);
  EXPECT_EQ(steps, 10);
}

#include "io/dense_txt.hpp"

TEST(DenseReader, ReadsHs21AndSplitsRows) {
  legqp::io::DenseFile f;
  std::string err;
  ASSERT_TRUE(legqp::io::read_dense_file(legqp::test::shared_path("data/maros/HS21.txt"), f, err)) << err;
  EXPECT_EQ(f.name, "HS21");
  EXPECT_EQ(f.qp.nv(), 2);
  EXPECT_EQ(f.qp.neq(), 0);
  EXPECT_EQ(f.qp.nin(), 1);
  EXPECT_DOUBLE_EQ(f.qp.H(1, 1), 2.0);
  EXPECT_TRUE(std::isinf(f.qp.ug[0]));
  EXPECT_DOUBLE_EQ(f.constant, -100.0);
  EXPECT_EQ(legqp::validate(f.qp), legqp::DataCheck::kValid);
  // The published optimum x* = (2, 0) gives the published objective with r added.
  Eigen::Vector2d x(2.0, 0.0);
  EXPECT_NEAR(legqp::objective(f.qp, x) + f.constant, f.objective, 1e-9);
}

TEST(DenseReader, ReadsEveryMarosFileAndTheCondensedMpc) {
  for (const char* name : {"CVXQP2_S", "DUAL4", "HS118", "HS21", "HS35", "HS51", "QAFIRO", "QPTEST"}) {
    legqp::io::DenseFile f;
    std::string err;
    EXPECT_TRUE(legqp::io::read_dense_file(legqp::test::shared_path(std::string("data/maros/") + name + ".txt"), f, err))
        << name << ": " << err;
    EXPECT_EQ(legqp::validate(f.qp), legqp::DataCheck::kValid) << name;
  }
  legqp::io::DenseFile f;
  std::string err;
  ASSERT_TRUE(legqp::io::read_dense_file(legqp::test::shared_path("data/dense/QUADMPC_N10.txt"), f, err)) << err;
  EXPECT_EQ(f.qp.nv(), 120);
}

TEST(DenseReader, RejectsMalformedFile) {
  const std::string path = ::testing::TempDir() + "/bad_dense.txt";
  {
    std::ofstream o(path);
    o << "name X\nn 2\nm 0\nP\n1 0\n0 oops\n";
  }
  legqp::io::DenseFile f;
  std::string err;
  EXPECT_FALSE(legqp::io::read_dense_file(path, f, err));
  EXPECT_FALSE(err.empty());
}

// The status contract (docs/status.md): solved stays solved only within every tolerance; a residual above one
// makes it solved_inaccurate, a non-finite one a numerical failure; other statuses pass through; res_* are set.
TEST(StatusContract, ApplyContractKeepsSolvedOnlyWithinEveryTolerance) {
  const legqp::KktTolerance tol{1e-6, 1e-8, 1e-8, 1e-8};
  legqp::SolveInfo info;
  info.status = legqp::Status::kSolved;
  legqp::apply_contract(info, {1e-7, 1e-9, 0.0, 1e-9}, tol);
  EXPECT_EQ(info.status, legqp::Status::kSolved);
  EXPECT_EQ(info.res_stat, 1e-7);
  EXPECT_EQ(info.res_comp, 1e-9);
  legqp::apply_contract(info, {1e-7, 1e-9, 0.0, 2e-8}, tol);  // complementarity alone above its tolerance
  EXPECT_EQ(info.status, legqp::Status::kSolvedInaccurate);
  EXPECT_FALSE(info.ok());
  EXPECT_TRUE(info.usable());
  info.status = legqp::Status::kSolved;
  legqp::apply_contract(info, {0.0, std::nan(""), 0.0, 0.0}, tol);
  EXPECT_EQ(info.status, legqp::Status::kNumericalFailure);
  EXPECT_FALSE(info.usable());
  info.status = legqp::Status::kSolved;
  legqp::apply_contract(info, {0.0, 0.0, 2e-2, 0.0}, tol);  // 2e6 times tol_ineq: no near-solution
  EXPECT_EQ(info.status, legqp::Status::kNumericalFailure);
  info.status = legqp::Status::kMaxIterations;
  legqp::apply_contract(info, {0.0, 0.0, 0.0, 0.0}, tol);
  EXPECT_EQ(info.status, legqp::Status::kMaxIterations);
  EXPECT_EQ(legqp::to_string(legqp::Status::kSolvedInaccurate), "solved_inaccurate");
}
