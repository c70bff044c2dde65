#pragma once
// Condensing on the shared reference MPC problems (../shared/data/ocp, HPIPM's solutions) at every Np:
// HPIPM's optimum mapped into the condensed problem is a KKT point there with the same objective, its expansion
// gives HPIPM's solution back, and condense -> solve -> expand reaches HPIPM's objective with a small KKT residual
// in the original problem (RiccatiIpm, balance mode, for Np >= 1; DualActiveSet for the dense problem). OcpAdmm
// at eps 1e-6 with polishing on the condensed problem reaches it within 1e-6 with KKT <= 1e-6, and repeated
// solves allocate nothing (blocks over the fixed-size limit included). At OSQP's default eps (1e-3, absolute and
// relative) the objective is checked only on the large-block levels: the relative dual test scales with the
// condensed gradient (|q| = 75 at N = 10, Np = 2, where ADMM stops at iteration 25, 0.7 off the objective).
// Which levels each TU checks follows LEGQP_EVERY_NP (tools/compiled_np.hpp).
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
#include "legqp/solvers/ocp/ocp_admm.hpp"
#include "legqp/solvers/ocp/riccati_ipm.hpp"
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

inline legqp::IpmSettings balance() { return legqp::IpmSettings::for_mode(legqp::IpmMode::kBalance); }

template <int N, class Cond>
void check_partial_solve(const Reference<N>& ref, Cond& cond_, typename Cond::Target& cqp_);
template <int N, class Cond>
void check_partial_admm(const Reference<N>& ref, Cond& cond, typename Cond::Target& cqp, double default_obj_tol);

/// What check_partial runs after the restriction/expansion checks.
enum class With { kNothing, kIpm, kIpmAndAdmm };

/// admm_default_obj_tol > 0 also checks OcpAdmm's objective at its default settings to that relative tolerance.
template <int N, int Np, With kWith = With::kIpm>
void check_partial(const Reference<N>& ref, double admm_default_obj_tol = 0.0) {
  SCOPED_TRACE(testing::Message() << "N=" << N << " Np=" << Np);
  using Src = typename Reference<N>::L;
  using Cond = legqp::PartialCondensing<Src, Np>;
  auto cond = std::make_unique<Cond>();
  auto cqp = std::make_unique<typename Cond::Target>();
  cond->condense(*ref.qp, *cqp);
  EXPECT_EQ(legqp::validate(*cqp), legqp::Status::kSolved);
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
  if constexpr (kWith != With::kNothing) check_partial_solve(ref, *cond, *cqp);
  if constexpr (kWith == With::kIpmAndAdmm && Np != N)
    check_partial_admm(ref, *cond, *cqp, admm_default_obj_tol);
}

// OcpAdmm (OSQP-class) at eps 1e-6 with polishing on the condensed problem, judged on the expansion; then at its
// defaults (OSQP's eps 1e-3) when default_obj_tol > 0, the objective within that; then repeated solves (with
// condense_vectors and expand) allocate nothing.
template <int N, class Cond>
void check_partial_admm(const Reference<N>& ref, Cond& cond, typename Cond::Target& cqp, double default_obj_tol) {
  SCOPED_TRACE("OcpAdmm eps 1e-6 + polish");
  legqp::AdmmSettings s;
  s.eps_abs = s.eps_rel = 1e-6;
  s.polish = true;
  auto solver = std::make_unique<legqp::OcpAdmm<typename Cond::Target>>(s);
  auto cs = std::make_unique<typename Cond::TargetSolution>();
  const legqp::SolveInfo info = solver->solve(cqp, *cs);
  EXPECT_EQ(info.status, legqp::Status::kSolved) << legqp::to_string(info.status);
  EXPECT_TRUE(solver->polished());
  auto sol = std::make_unique<legqp::OcpSolution<typename Reference<N>::L>>();
  cond.expand(*ref.qp, *cs, *sol);
  EXPECT_NEAR(legqp::objective(*ref.qp, *sol), ref.obj, 1e-6 * std::abs(ref.obj));
  const auto res = legqp::kkt_residual(*ref.qp, *sol);
  EXPECT_LE(res.max(), 1e-6) << "stat " << res.stat << " eq " << res.eq << " ineq " << res.ineq << " comp " << res.comp
                             << " it " << info.iterations;

  auto dflt = std::make_unique<legqp::OcpAdmm<typename Cond::Target>>();
  const legqp::SolveInfo di = dflt->solve(cqp, *cs);
  EXPECT_EQ(di.status, legqp::Status::kSolved) << legqp::to_string(di.status);
  if (default_obj_tol > 0) {
    cond.expand(*ref.qp, *cs, *sol);
    EXPECT_NEAR(legqp::objective(*ref.qp, *sol), ref.obj, default_obj_tol * std::abs(ref.obj)) << "defaults";
  }

  legqp::test::AllocationWindow w;
  for (int rep = 0; rep < 2; ++rep) {
    cond.condense_vectors(*ref.qp, cqp);
    (void)solver->solve(cqp, *cs);
    (void)dflt->solve(cqp, *cs, legqp::WarmStart::kPrimalDual);
    cond.expand(*ref.qp, *cs, *sol);
  }
  EXPECT_EQ(w.count(), 0u) << "OcpAdmm";
}

/// check_partial at every level of a list.
template <int N, With kWith, int... Ks>
void check_levels(const Reference<N>& ref, legqp::tools::NpList<Ks...>) {
  (check_partial<N, Ks, kWith>(ref), ...);
}

template <int N, class Cond>
void check_partial_solve(const Reference<N>& ref, Cond& cond_, typename Cond::Target& cqp_) {
  using Src = typename Reference<N>::L;
  auto* cond = &cond_;
  auto* cqp = &cqp_;
  // Solve the condensed problem and expand.
  auto solver = std::make_unique<legqp::RiccatiIpm<typename Cond::Target>>(balance());
  auto s = std::make_unique<typename Cond::TargetSolution>();
  const legqp::SolveInfo info = solver->solve(*cqp, *s);
  EXPECT_EQ(info.status, legqp::Status::kSolved);
  auto sol = std::make_unique<legqp::OcpSolution<Src>>();
  cond->expand(*ref.qp, *s, *sol);
  const double f = legqp::objective(*ref.qp, *sol);
  EXPECT_NEAR(f, ref.obj, 1e-8 * std::abs(ref.obj));
  EXPECT_NEAR(legqp::objective(*cqp, *s) + cond->objective_offset(), f, 1e-10 * std::abs(f));
  const auto res = legqp::kkt_residual(*ref.qp, *sol);
  EXPECT_LE(res.max(), 1e-8) << "stat " << res.stat << " eq " << res.eq << " ineq " << res.ineq << " comp " << res.comp;
  // Condense-vectors + solve + expand make no heap allocation.
  legqp::test::AllocationWindow w;
  for (int rep = 0; rep < 2; ++rep) {
    cond->condense_vectors(*ref.qp, *cqp);
    (void)solver->solve(*cqp, *s);
    cond->expand(*ref.qp, *s, *sol);
  }
  EXPECT_EQ(w.count(), 0u);
}

template <int N>
void check_dense(const Reference<N>& ref) {
  SCOPED_TRACE(testing::Message() << "N=" << N << " dense");
  using Src = typename Reference<N>::L;
  using Full = legqp::FullCondensing<Src>;
  auto cond = std::make_unique<Full>();
  auto dqp = std::make_unique<typename Full::Target>();
  cond->condense(*ref.qp, *dqp);
  EXPECT_EQ(legqp::validate(*dqp), legqp::Status::kSolved);
  auto dsol = std::make_unique<typename Full::TargetSolution>();
  legqp::test::restrict_dense(legqp::test::to_dyn(*ref.qp), legqp::test::to_dyn(*ref.sol), *dsol);
  EXPECT_LT(legqp::kkt_residual(*dqp, *dsol).max(), 1e-8);
  EXPECT_NEAR(legqp::objective(*dqp, dsol->x) + cond->objective_offset(), ref.obj, 1e-9 * std::abs(ref.obj));
  auto back = std::make_unique<legqp::OcpSolution<Src>>();
  cond->expand(*ref.qp, *dsol, *back);
  EXPECT_LT(legqp::kkt_residual(*ref.qp, *back).max(), 1e-8);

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
