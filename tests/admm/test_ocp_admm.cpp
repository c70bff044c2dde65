// OcpAdmm on the reference MPC problems, on constructed infeasible problems, and its caching promises.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "alloc_counter.hpp"
#include "io/ocp_json.hpp"
#include "legqp/qp/kkt.hpp"
#include "legqp/solvers/ocp/ocp_admm.hpp"
#include "test_paths.hpp"

namespace {

using legqp::AdmmSettings;
using legqp::OcpAdmm;
using legqp::Status;

template <int N>
using FileQp = legqp::OcpQp<legqp::io::MpcFileLayout<N>>;

static_assert(legqp::QpSolver<OcpAdmm<FileQp<10>>>);
static_assert(legqp::solver_traits<OcpAdmm>::accepts_ocp && !legqp::solver_traits<OcpAdmm>::accepts_dense);

template <int N>
std::unique_ptr<FileQp<N>> load(const std::string& file) {
  legqp::io::json doc;
  std::string err;
  auto qp = std::make_unique<FileQp<N>>();
  EXPECT_TRUE(legqp::io::read_json_file(legqp::test::shared_path(file), doc, err)) << err;
  EXPECT_TRUE(legqp::io::load_ocp_qp(doc, *qp, err)) << err;
  return qp;
}

template <int N>
void check_reference(const std::string& file, double obj_ref) {
  using L = legqp::io::MpcFileLayout<N>;
  auto qp = load<N>(file);
  auto solver = std::make_unique<OcpAdmm<FileQp<N>>>();
  auto sol = std::make_unique<legqp::OcpSolution<L>>();
  // OSQP's defaults.
  auto info = solver->solve(*qp, *sol);
  ASSERT_EQ(info.status, Status::kSolved) << legqp::to_string(info.status);
  EXPECT_NEAR(legqp::objective(*qp, *sol), obj_ref, 1e-3 * std::abs(obj_ref));
  // Tight, with polishing.
  solver->settings().eps_abs = solver->settings().eps_rel = 1e-6;
  solver->settings().polish = true;
  info = solver->solve(*qp, *sol);
  ASSERT_EQ(info.status, Status::kSolved) << legqp::to_string(info.status);
  const auto res = legqp::kkt_residual(*qp, *sol);
  EXPECT_NEAR(legqp::objective(*qp, *sol), obj_ref, 1e-6 * std::abs(obj_ref));
  EXPECT_LE(res.max(), 1e-6) << "stat " << res.stat << " eq " << res.eq << " ineq " << res.ineq << " comp "
                             << res.comp << " polished " << solver->polished() << " it " << info.iterations;
}

}  // namespace

TEST(OcpAdmmReference, N10) { check_reference<10>("data/ocp/qp_N10.json", -23.981824798233); }
TEST(OcpAdmmReference, N20) { check_reference<20>("data/ocp/qp_N20.json", -50.439079575236); }
