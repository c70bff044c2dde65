#pragma once
// Condensing on the shared reference MPC problems (../shared/data/ocp, HPIPM's solutions) at every Np:
// HPIPM's optimum mapped into the condensed problem is a KKT point there with the same objective, and its
// expansion gives HPIPM's solution back. The solves at each level (condense -> solve -> expand with RiccatiIpm
// and OcpAdmm, judged in the original problem, allocations counted) are in tests/tools/test_registry_condensing.cpp:
// they go through the tools' registry, which already instantiates every solver at every compiled level, so the
// suite does not compile those instantiations twice. The fully condensed problem is solved here (check_dense) by
// the fixed-size DualActiveSet, the path of ConvexMpc<N, 0, ...>. Which levels each TU checks follows
// LEGQP_EVERY_NP (tools/compiled_np.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <utility>

#include "alloc_counter.hpp"
#include "compiled_np.hpp"
#include "condensing_test_util.hpp"
#include "io/ocp_json.hpp"
#include "legqp/condensing/condensing.hpp"
#include "legqp/solvers/dense/dual_active_set.hpp"
#include "test_paths.hpp"

namespace legqp::test::ref {

using legqp::test::DynStageSol;

template <int N>
struct Reference {
  using L = legqp::io::MpcFileLayout<N>;
  std::unique_ptr<legqp::OcpQp<L>> qp = std::make_unique<legqp::OcpQp<L>>();
  std::unique_ptr<legqp::OcpSolution<L>> sol = std::make_unique<legqp::OcpSolution<L>>();
  double obj = 0;

  explicit Reference(const std::string& rel) {
    legqp::io::json doc;
    std::string err;
    EXPECT_TRUE(legqp::io::read_json_file(legqp::test::shared_path(rel), doc, err)) << err;
    EXPECT_TRUE(legqp::io::load_ocp_qp(doc, *qp, err)) << err;
    EXPECT_TRUE(legqp::io::load_ocp_solution(doc, "reference_balance_tight", *sol, err)) << err;
    obj = legqp::io::stored_objective(doc, "reference_balance_tight");
  }
};

template <int N, int Np>
void check_partial(const Reference<N>& ref) {
  SCOPED_TRACE(testing::Message() << "N=" << N << " Np=" << Np);
  using Src = typename Reference<N>::L;
  using Cond = legqp::PartialCondensing<Src, Np>;
  auto cond = std::make_unique<Cond>();
  auto cqp = std::make_unique<typename Cond::Target>();
  cond->condense(*ref.qp, *cqp);
  EXPECT_EQ(legqp::validate(*cqp), legqp::DataCheck::kValid);
  // HPIPM's optimum, restricted to the condensed variables, is the condensed optimum.
  auto csol = std::make_unique<typename Cond::TargetSolution>();
  legqp::test::from_dyn(legqp::test::restrict_partial(legqp::test::to_dyn(*ref.sol), legqp::test::block_lengths(N, Np)),
                        *csol);
  EXPECT_LT(legqp::kkt_residual(*cqp, *csol).max(), 1e-8);
  const double fc = legqp::objective(*cqp, *csol) + cond->objective_offset();
  EXPECT_NEAR(fc, ref.obj, 1e-9 * std::abs(ref.obj));
  auto back = std::make_unique<legqp::OcpSolution<Src>>();
  cond->expand(*ref.qp, *csol, *back);
  EXPECT_LT(legqp::kkt_residual(*ref.qp, *back).max(), 1e-8);
}

/// check_partial at every level of a list.
template <int N, int... Ks>
void check_levels(const Reference<N>& ref, legqp::tools::NpList<Ks...>) {
  (check_partial<N, Ks>(ref), ...);
}

/// The dense QP of full condensing holds HPIPM's optimum (mapped in and back); with kSolve, the fixed-size
/// DualActiveSet also reaches it from a cold start, allocation-free.
template <int N, bool kSolve = true>
void check_dense(const Reference<N>& ref) {
  SCOPED_TRACE(testing::Message() << "N=" << N << " dense");
  using Src = typename Reference<N>::L;
  using Full = legqp::FullCondensing<Src>;
  auto cond = std::make_unique<Full>();
  auto dqp = std::make_unique<typename Full::Target>();
  cond->condense(*ref.qp, *dqp);
  EXPECT_EQ(legqp::validate(*dqp), legqp::DataCheck::kValid);
  auto dsol = std::make_unique<typename Full::TargetSolution>();
  legqp::test::restrict_dense(legqp::test::to_dyn(*ref.qp), legqp::test::to_dyn(*ref.sol), *dsol);
  EXPECT_LT(legqp::kkt_residual(*dqp, *dsol).max(), 1e-8);
  EXPECT_NEAR(legqp::objective(*dqp, dsol->x) + cond->objective_offset(), ref.obj, 1e-9 * std::abs(ref.obj));
  auto back = std::make_unique<legqp::OcpSolution<Src>>();
  cond->expand(*ref.qp, *dsol, *back);
  EXPECT_LT(legqp::kkt_residual(*ref.qp, *back).max(), 1e-8);
  if constexpr (!kSolve) return;

  using Solver = legqp::DualActiveSet<typename Full::Target>;
  constexpr auto kNv = Full::Target::kNv, kNeq = Full::Target::kNeq, kNin = Full::Target::kNin;
  auto solver = std::make_unique<Solver>(kNv, kNeq, kNin);
  auto s = std::make_unique<typename Full::TargetSolution>();
  const legqp::SolveInfo info = solver->solve(*dqp, *s);
  EXPECT_EQ(info.status, legqp::Status::kSolved);
  auto sol = std::make_unique<legqp::OcpSolution<Src>>();
  cond->expand(*ref.qp, *s, *sol);
  const double f = legqp::objective(*ref.qp, *sol);
  EXPECT_NEAR(f, ref.obj, 1e-8 * std::abs(ref.obj));
  const auto res = legqp::kkt_residual(*ref.qp, *sol);
  EXPECT_LE(res.max(), 1e-8) << "stat " << res.stat << " eq " << res.eq << " ineq " << res.ineq << " comp " << res.comp;
  legqp::test::AllocationWindow w;
  for (int rep = 0; rep < 2; ++rep) {
    cond->condense_vectors(*ref.qp, *dqp);
    (void)solver->solve(*dqp, *s);
    cond->expand(*ref.qp, *s, *sol);
  }
  EXPECT_EQ(w.count(), 0u);
}
}  // namespace legqp::test::ref
