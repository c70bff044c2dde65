// The registry's condensed runs (tools/condensed_prepared.hpp) with the real solvers: at every compiled level Np
// of both reference problems (Np = N included), RiccatiIpm (balance) reaches HPIPM's objective within 1e-8 with a
// KKT residual <= 1e-8 and OcpAdmm (eps 1e-6 + polish) within 1e-6 and <= 1e-6, judged on the expanded solution
// in the original problem, and the timed condense + solve + expand allocates nothing. Every dense solver takes
// the OCP files at Np = 0, on the fixed-size condensed QP that ConvexMpc<N, 0, Solver> runs (the suite's one
// compilation of those types), to its accuracy and allocation-free; admm takes both kinds; the refusals name what
// to do. These are the reference solves of the condensing issue: the registry instantiates each solver at each
// level once, for the CLI and for this test.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "random_dense_qp.hpp"
#include "io/ocp_json.hpp"
#include "solver_registry.hpp"
#include "test_paths.hpp"

namespace {

namespace tools = legqp::tools;
using legqp::Status;

tools::ProblemInstance load(int n) {
  tools::ProblemInstance p;
  std::string err;
  EXPECT_TRUE(tools::load_ocp_instance(legqp::test::shared_path("data/ocp/qp_N" + std::to_string(n) + ".json"), p, err))
      << err;
  return p;
}

tools::RunResult run_once(const std::string& solver, const tools::ProblemInstance& p, tools::RunOptions o,
                          bool check_allocation = false) {
  const tools::SolverEntry* e = tools::find_solver(solver);
  EXPECT_NE(e, nullptr) << solver;
  tools::RunResult r;
  if (e == nullptr) return r;
  std::string err;
  auto run = e->prepare(p, o, err);
  EXPECT_NE(run, nullptr) << solver << ": " << err;
  if (!run) return r;
  tools::time_solves(*run, 1, r);
  if (check_allocation) {
    legqp::test::AllocationWindow w;
    for (int i = 0; i < 2; ++i) {
      run->reset();
      (void)run->solve();
    }
    EXPECT_EQ(w.count(), 0u) << solver << " np " << o.np;
  }
  return r;
}

// OcpAdmm at OSQP's defaults (eps 1e-3, duality-gap test on as in OSQP 1.x): issue 5 asks for HPIPM's objective
// within 1e-3 at every level. Without the gap test the residual tests alone stopped N = 10, Np = 2 at 73 % off.
constexpr double kAdmmDefaultObjectiveTol = 1e-3;

// HPIPM's objective for the file (its tight balance-mode solution).
double hpipm_objective(int n) {
  legqp::io::json doc;
  std::string err;
  EXPECT_TRUE(legqp::io::read_json_file(legqp::test::shared_path("data/ocp/qp_N" + std::to_string(n) + ".json"), doc,
                                        err))
      << err;
  return legqp::io::stored_objective(doc, "reference_balance_tight");
}

// One level k (N: sparse) with the IPM, and with ADMM at eps 1e-6 + polish and at its defaults.
template <int N>
void check_level(const tools::ProblemInstance& p, double f_ref, int k) {
  SCOPED_TRACE(testing::Message() << "N=" << N << " Np=" << k);
  tools::RunOptions o;
  o.np = k;
  const tools::RunResult r = run_once("ipm:balance", p, o, true);
  EXPECT_EQ(r.status, Status::kSolved);
  EXPECT_EQ(r.np, k);
  EXPECT_EQ(r.N, N);
  EXPECT_NEAR(r.objective, f_ref, 1e-8 * std::abs(f_ref));
  EXPECT_LE(r.kkt.max(), 1e-8);
  if (k != N) EXPECT_GT(r.qp_solve_us, 0.0);

  const tools::RunResult d = run_once("admm", p, o, true);
  // At OSQP's 1e-3 tolerances the contract (KKT 1e-6 of the original problem) says which of the two it is.
  EXPECT_TRUE(d.status == Status::kSolved || d.status == Status::kSolvedInaccurate);
  EXPECT_EQ(d.status == Status::kSolved, d.kkt.max() <= 1e-6) << d.kkt.max();
  EXPECT_NEAR(d.objective, f_ref, kAdmmDefaultObjectiveTol * std::abs(f_ref)) << "admm defaults";

  o.tol = 1e-6;
  o.polish = true;
  const tools::RunResult a = run_once("admm", p, o, true);
  EXPECT_EQ(a.status, Status::kSolved);
  EXPECT_EQ(a.np, k);
  EXPECT_NEAR(a.objective, f_ref, 1e-6 * std::abs(f_ref));
  EXPECT_LE(a.kkt.max(), 1e-6) << "admm: stat " << a.kkt.stat << " eq " << a.kkt.eq << " ineq " << a.kkt.ineq
                               << " comp " << a.kkt.comp << " it " << a.iterations;
}

template <int N, int... Ks>
void check_levels(const tools::ProblemInstance& p, double f_ref, tools::NpList<Ks...>) {
  for (int k : {N, Ks...}) check_level<N>(p, f_ref, k);
}

template <int N>
void check_horizon() {
  const auto p = load(N);
  const double f_ref = hpipm_objective(N);
  ASSERT_TRUE(std::isfinite(f_ref));
  check_levels<N>(p, f_ref, tools::CompiledNp<N>{});
  const tools::RunResult sparse = run_once("ipm:balance", p, {});
  ASSERT_EQ(sparse.status, Status::kSolved);
  EXPECT_EQ(sparse.np, N);
  // Np = 0: every dense solver through full condensing (the speed modes stop at HPIPM's 15-iteration default).
  for (const auto& e : tools::solver_registry()) {
    if (!e.takes_dense || e.name.rfind("dense-ipm:speed", 0) == 0) continue;
    SCOPED_TRACE(testing::Message() << "N=" << N << " Np=0 " << e.name);
    tools::RunOptions o;
    o.np = 0;
    const bool admm = e.name == "admm";
    if (admm) {
      o.tol = 1e-6;
      o.polish = true;
    }
    // ProxQP's default eps_abs is 1e-5 (an absolute residual bound): asked for the project's 1e-6 it gets 1e-7.
    if (e.name == "prox-alm") o.tol = 1e-7;
    const tools::RunResult r = run_once(e.name, p, o, true);
    EXPECT_EQ(r.status, Status::kSolved);
    EXPECT_EQ(r.np, 0);
    // The dense IPM to the IPM's accuracy; the active-set methods at their defaults solve the KKT system of
    // their final working set, so their residuals are rounding errors (1e-8 leaves room for the conditioning of
    // the condensed Hessian); ProxAlm and DenseAdmm to the project's 1e-6 target.
    const bool ipm = e.name.rfind("dense-ipm:", 0) == 0;
    const bool active_set = e.name.rfind("dual-active-set", 0) == 0 || e.name.rfind("goldfarb-idnani", 0) == 0 ||
                            e.name == "online-active-set";
    EXPECT_NEAR(r.objective, sparse.objective, (ipm || active_set ? 1e-8 : 1e-6) * std::abs(sparse.objective));
    EXPECT_LE(r.kkt.max(), ipm ? 1e-7 : (active_set ? 1e-8 : 1e-6));
  }
}

TEST(ToolsCondensing, EveryCompiledLevelAtN10ReachesHpipmObjective) { check_horizon<10>(); }
TEST(ToolsCondensing, EveryCompiledLevelAtN20ReachesHpipmObjective) { check_horizon<20>(); }

// The cold row of the perturbed problem (RunOptions::perturb_cold, the benchmark's "cold*"): a cold solve of the
// very problem a warm run solves, sparse, partially condensed, fully condensed and from a dense file; it reaches the
// warm run's objective, and not the unperturbed one's.
TEST(ToolsCondensing, ColdSolveOfThePerturbedProblemMatchesTheWarmRun) {
  const auto p = load(10);
  tools::ProblemInstance d;
  std::string err;
  ASSERT_TRUE(tools::load_dense_instance(legqp::test::shared_path("data/dense/QUADMPC_N10.txt"), d, err)) << err;
  struct Case {
    const char* solver;
    const tools::ProblemInstance* problem;
    int np;
  };
  for (const Case& c : {Case{"ipm:balance", &p, -1}, Case{"ipm:balance", &p, 3}, Case{"dual-active-set", &p, 0},
                        Case{"dual-active-set", &d, -1}}) {
    SCOPED_TRACE(testing::Message() << c.solver << " np " << c.np);
    tools::RunOptions o;
    o.np = c.np;
    const tools::RunResult plain = run_once(c.solver, *c.problem, o);
    o.warm = true;
    const tools::RunResult warm = run_once(c.solver, *c.problem, o);
    o.warm = false;
    o.perturb_cold = true;
    const tools::RunResult cold_perturbed = run_once(c.solver, *c.problem, o);
    ASSERT_EQ(plain.status, Status::kSolved);
    ASSERT_EQ(warm.status, Status::kSolved);
    ASSERT_EQ(cold_perturbed.status, Status::kSolved);
    EXPECT_NEAR(cold_perturbed.objective, warm.objective, 1e-7 * std::abs(warm.objective));
    EXPECT_GT(std::abs(cold_perturbed.objective - plain.objective), 1e-6 * std::abs(plain.objective));
  }
}

TEST(ToolsCondensing, AdmmTakesOcpFilesAtEveryStructureAndDenseFiles) {
  const tools::SolverEntry* e = tools::find_solver("admm");
  ASSERT_NE(e, nullptr);
  EXPECT_TRUE(e->takes_ocp);
  EXPECT_TRUE(e->takes_dense);
  int count = 0;
  for (const auto& x : tools::solver_registry()) count += x.name == "admm";
  EXPECT_EQ(count, 1);
  const auto p = load(10);
  // Sparse, every compiled level and dense. Np = 1, where compiled, is one block of 120 inputs, over the
  // fixed-size limit (OcpAdmm's heap workspace): its timed solve allocates nothing either.
  std::vector<int> levels{-1};
  [&]<int... Ks>(tools::NpList<Ks...>) { (levels.push_back(Ks), ...); }(tools::CompiledNp<10>{});
  levels.push_back(0);
  for (int np : levels) {
    tools::RunOptions o;
    o.np = np;
    const tools::RunResult r = run_once("admm", p, o, np == 1);
    // OSQP's 1e-3 tolerances: the contract (KKT 1e-6 on the original problem) decides between the two.
    EXPECT_TRUE(r.status == Status::kSolved || r.status == Status::kSolvedInaccurate) << np;
    EXPECT_EQ(r.status == Status::kSolved, r.kkt.max() <= 1e-6) << np << " " << r.kkt.max();
    EXPECT_EQ(r.np, np < 0 ? 10 : np);
  }
  tools::ProblemInstance d;
  std::string err;
  ASSERT_TRUE(tools::load_dense_instance(legqp::test::shared_path("data/dense/QUADMPC_N10.txt"), d, err)) << err;
  const tools::RunResult r = run_once("admm", d, {});
  EXPECT_TRUE(r.status == Status::kSolved || r.status == Status::kSolvedInaccurate);
  EXPECT_EQ(r.status == Status::kSolved, r.kkt.max() <= 1e-6) << r.kkt.max();
}

TEST(ToolsCondensing, RefusesStructuresASolverCannotTake) {
  const auto p = load(10);
  std::string err;
  tools::RunOptions o;
  o.np = 0;
  EXPECT_EQ(tools::find_solver("ipm:balance")->prepare(p, o, err), nullptr);
  EXPECT_NE(err.find("takes stage-wise OCP problems"), std::string::npos) << err;
  o.np = 3;
  EXPECT_EQ(tools::find_solver("dual-active-set")->prepare(p, o, err), nullptr);
  EXPECT_NE(err.find("--np 3 keeps a stage-wise OCP QP"), std::string::npos) << err;
  o.np = -1;
  EXPECT_EQ(tools::find_solver("dense-ipm:balance")->prepare(p, o, err), nullptr);
  EXPECT_NE(err.find("--np 0"), std::string::npos) << err;
  if constexpr (!tools::kEveryNp) {
    o.np = 5;
    EXPECT_EQ(tools::find_solver("ipm:balance")->prepare(p, o, err), nullptr);
    EXPECT_NE(err.find("-DLEGQP_EVERY_NP=ON"), std::string::npos) << err;
    // The message lists the compiled levels.
    EXPECT_NE(err.find(tools::CompiledNp<10>::names()), std::string::npos) << err;
  }
}

}  // namespace

// ---- The status contract across the registry (issue 14) ---------------------------------------------------------

namespace {

tools::ProblemInstance dense_instance(const std::string& name, legqp::io::DynamicDenseQp qp) {
  auto f = std::make_shared<legqp::io::DenseFile>();
  f->name = name;
  f->qp = std::move(qp);
  tools::ProblemInstance p;
  p.path = p.name = name;
  p.data = std::shared_ptr<const legqp::io::DenseFile>(std::move(f));
  return p;
}

tools::ProblemInstance dense_file(const std::string& rel) {
  tools::ProblemInstance p;
  std::string err;
  EXPECT_TRUE(tools::load_dense_instance(legqp::test::shared_path(rel), p, err)) << err;
  return p;
}

// One solve of `p` by a registry entry; false when the entry does not take that structure (err says why).
bool solve_with(const tools::SolverEntry& entry, const tools::ProblemInstance& p, const tools::RunOptions& o,
                tools::RunResult& r, std::string& err) {
  auto run = entry.prepare(p, o, err);
  if (!run) return false;
  tools::time_solves(*run, 1, r);
  return true;
}

bool usable(Status s) { return s == Status::kSolved || s == Status::kSolvedInaccurate; }

// Convex problems, each with a finite optimum: the shared Maros files and condensed MPCs, random strictly convex
// and degenerate ones (repeated rows, fixed variables, semidefinite H of random rank), a bounded LP, and a
// semidefinite box QP.
std::vector<tools::ProblemInstance> convex_dense_suite() {
  std::vector<tools::ProblemInstance> out;
  for (const char* m : {"CVXQP2_S", "DUAL4", "HS118", "HS21", "HS35", "HS51", "QAFIRO", "QPTEST"})
    out.push_back(dense_file(std::string("data/maros/") + m + ".txt"));
  for (const char* d : {"QUADMPC_N10", "QUADMPC_N20"}) out.push_back(dense_file(std::string("data/dense/") + d + ".txt"));
  std::mt19937 rng(2026);
  for (int t = 0; t < 24; ++t) {
    const int n = 2 + static_cast<int>(rng() % 14), neq = static_cast<int>(rng() % (n / 2 + 1)),
              nin = static_cast<int>(rng() % (2 * n));
    legqp::io::DynamicDenseQp qp(n, neq, nin);
    if (t % 2 == 0) {
      legqp::test::random_qp(qp, rng);
    } else {
      legqp::test::random_degenerate_qp(qp, rng, t);
    }
    out.push_back(dense_instance("random" + std::to_string(t), std::move(qp)));
  }
  legqp::io::DynamicDenseQp lp(2, 0, 1);  // min -x1 - x2 s.t. x1 + 2 x2 <= 2, 0 <= x <= 1: optimum -1.5
  lp.H.setZero();
  lp.g << -1.0, -1.0;
  lp.C << 1.0, 2.0;
  lp.ug << 2.0;
  lp.lb.setZero();
  lp.ub.setOnes();
  out.push_back(dense_instance("bounded_lp", std::move(lp)));
  legqp::io::DynamicDenseQp box(2, 0, 0);  // min 1/2 x1^2 - x2 on [-1, 1]^2: H singular, optimum -1
  box.H.setZero();
  box.H(0, 0) = 1.0;
  box.g << 0.0, -1.0;
  box.lb.setConstant(-1.0);
  box.ub.setConstant(1.0);
  out.push_back(dense_instance("semidefinite_box", std::move(box)));
  return out;
}

// What the contract promises at the defaults: solved means every KKT residual of the original problem within
// the solver's tolerance (1e-6 or tighter for every registered solver at its defaults), never a NaN, and a
// convex problem is never refused as not convex.
void expect_contract(const std::string& solver, const std::string& problem, const tools::RunResult& r, int np) {
  SCOPED_TRACE(testing::Message() << solver << " on " << problem << " np " << np);
  EXPECT_NE(r.status, Status::kNotConvex);
  EXPECT_NE(r.status, Status::kNotRun);
  if (r.status == Status::kSolved) {
    EXPECT_LE(r.kkt.max(), 1e-6) << "stat " << r.kkt.stat << " eq " << r.kkt.eq << " ineq " << r.kkt.ineq << " comp "
                                 << r.kkt.comp;
  }
  if (r.status == Status::kSolvedInaccurate) EXPECT_GT(r.kkt.max(), 1e-8);  // nothing is downgraded below the IPMs'
}

}  // namespace

TEST(StatusContract, EverySolverOnEveryProblemOfTheSuite) {
  const auto suite = convex_dense_suite();
  int solved = 0, runs = 0;
  for (const auto& entry : tools::solver_registry()) {
    if (entry.takes_dense) {
      for (const auto& p : suite) {
        std::string err;
        tools::RunResult r;
        ASSERT_TRUE(solve_with(entry, p, {}, r, err)) << entry.name << " " << p.name << ": " << err;
        expect_contract(entry.name, p.name, r, 0);
        solved += r.status == Status::kSolved;
        ++runs;
      }
    }
    for (int n : {10, 20}) {
      const auto p = load(n);
      for (int np : {-1, 0, 1, n / 2}) {
        tools::RunOptions o;
        o.np = np;
        std::string err;
        tools::RunResult r;
        if (!solve_with(entry, p, o, r, err)) continue;  // a structure it does not take, or a level not compiled
        expect_contract(entry.name, p.name, r, np);
        solved += r.status == Status::kSolved;
        ++runs;
      }
    }
  }
  // Most of them are solved outright (the ADMMs at OSQP's 1e-3 are the expected solved_inaccurate ones).
  EXPECT_GT(solved, runs / 2) << solved << " of " << runs;
}

// One limit for infinity (kInfBound = 1e20) in the readers and the solvers: a finite bound of 2e9 is a constraint
// for every dense solver (it was once dropped at the solvers' old 1e9 limit), 1e20 is an absent side in both
// file readers, and the OCP format's own +-1e9 marker still reads as infinite.
TEST(StatusContract, OneLimitForInfinity) {
  EXPECT_EQ(legqp::io::detail::to_inf(2e9), 2e9);
  EXPECT_EQ(legqp::io::detail::to_inf(1e20), legqp::kInf);
  EXPECT_EQ(legqp::io::detail::to_inf(-1e20), -legqp::kInf);
  EXPECT_TRUE(legqp::finite_upper(2e9));
  EXPECT_FALSE(legqp::finite_upper(1e20));
  EXPECT_EQ(legqp::io::kOcpFileInfinity, 1e9);
  legqp::io::DynamicDenseQp qp(1, 0, 1);  // min 1/2 1e-9 x^2 - 3 x s.t. x <= 2e9 (row) and x <= 2.5e9 (bound)
  qp.H(0, 0) = 1e-9;
  qp.g[0] = -3.0;
  qp.C(0, 0) = 1.0;
  qp.ug[0] = 2e9;
  qp.ub[0] = 2.5e9;
  const auto p = dense_instance("large_finite_bound", std::move(qp));
  int usable_count = 0, dense_count = 0;
  for (const auto& entry : tools::solver_registry()) {
    dense_count += entry.takes_dense;
    if (!entry.takes_dense) continue;
    SCOPED_TRACE(entry.name);
    std::string err;
    tools::RunResult r;
    ASSERT_TRUE(solve_with(entry, p, {}, r, err)) << err;
    // At these magnitudes ADMM at OSQP's defaults runs out of its 4000 iterations, and the dense IPMs cannot
    // meet the absolute tol_comp 1e-8 (the slack 2e9 - x is below the spacing of doubles at 2e9, 2.4e-7): both
    // say max_iterations. Nobody may call the bound absent (primal_infeasible, or solved at -4.5e9).
    if (!usable(r.status)) {
      EXPECT_EQ(r.status, Status::kMaxIterations);
      continue;
    }
    ++usable_count;
    // f(x) = 0.5e-9 x^2 - 3x at x = 2e9: -4e9 (at the unconstrained 3e9 it would be -4.5e9).
    EXPECT_NEAR(r.objective, -4e9, 1e-3 * 4e9) << legqp::to_string(r.status);
  }
  EXPECT_GE(usable_count, 5);  // the four active-set entries and prox-alm
  EXPECT_GE(dense_count, usable_count);
}

// The bad-input corpus for every dense solver (issue 14): invalid data gets invalid_input, negative curvature
// not_convex, infeasible and unbounded problems no usable status, absurd but valid magnitudes an honest status;
// never an abort and never a usable point with a NaN.
TEST(StatusContract, DenseBadInputCorpus) {
  using Q = legqp::io::DynamicDenseQp;
  auto base = [] {  // min 1/2 |x|^2 - x1 s.t. x1 + x2 <= 1, x2 = 0.25, -2 <= x <= 2
    Q qp(2, 1, 1);
    qp.H.setIdentity();
    qp.g << -1.0, 0.0;
    qp.A << 0.0, 1.0;
    qp.b << 0.25;
    qp.C << 1.0, 1.0;
    qp.ug << 1.0;
    qp.lb.setConstant(-2.0);
    qp.ub.setConstant(2.0);
    return qp;
  };
  enum class Want { kInvalid, kNotConvex, kNoSolution, kHonest };
  struct Case {
    std::string name;
    Q qp;
    Want want;
  };
  std::vector<Case> cases;
  auto with = [&](const std::string& name, Want want, auto edit) {
    Q qp = base();
    edit(qp);
    cases.push_back({name, std::move(qp), want});
  };
  const double nan = std::nan("");
  with("nan_H", Want::kInvalid, [&](Q& q) { q.H(0, 1) = q.H(1, 0) = nan; });
  with("nan_g", Want::kInvalid, [&](Q& q) { q.g[1] = nan; });
  with("nan_A", Want::kInvalid, [&](Q& q) { q.A(0, 0) = nan; });
  with("nan_b", Want::kInvalid, [&](Q& q) { q.b[0] = nan; });
  with("nan_C", Want::kInvalid, [&](Q& q) { q.C(0, 1) = nan; });
  with("nan_ug", Want::kInvalid, [&](Q& q) { q.ug[0] = nan; });
  with("nan_lb", Want::kInvalid, [&](Q& q) { q.lb[0] = nan; });
  with("inf_H", Want::kInvalid, [&](Q& q) { q.H(0, 0) = legqp::kInf; });
  with("inf_g", Want::kInvalid, [&](Q& q) { q.g[0] = -legqp::kInf; });
  with("inf_C", Want::kInvalid, [&](Q& q) { q.C(0, 0) = legqp::kInf; });
  with("crossed_row", Want::kInvalid, [&](Q& q) { q.lg[0] = 2.0; });
  with("crossed_box", Want::kInvalid, [&](Q& q) { q.lb[1] = 3.0; });
  with("asymmetric_H", Want::kInvalid, [&](Q& q) { q.H(0, 1) = 0.5; });
  with("indefinite_diag", Want::kNotConvex, [&](Q& q) { q.H << 0.02, 0.0, 0.0, -2.0; });
  with("indefinite_full", Want::kNotConvex, [&](Q& q) { q.H << 1.0, 2.0, 2.0, 1.0; });
  with("infeasible_row", Want::kNoSolution, [&](Q& q) { q.lg[0] = 5.0, q.ug[0] = 6.0; });
  with("infeasible_eq", Want::kNoSolution, [&](Q& q) { q.b[0] = 3.0; });
  with("unbounded_lp", Want::kNoSolution, [&](Q& q) {  // min x1 s.t. x1 + x2 <= 1, x2 = 0.25, x free
    q.H.setZero();
    q.g << 1.0, 0.0;
    q.lb.setConstant(-legqp::kInf);
    q.ub.setConstant(legqp::kInf);
  });
  with("H_1e300", Want::kHonest, [&](Q& q) { q.H(1, 1) = 1e300; });
  with("g_1e300", Want::kHonest, [&](Q& q) { q.g[0] = 1e300; });
  with("C_1e300", Want::kHonest, [&](Q& q) { q.C(0, 1) = 1e300, q.b[0] = 0.0; });  // feasible: x2 = 0
  with("C_1e300_infeasible", Want::kNoSolution, [&](Q& q) { q.C(0, 1) = 1e300; });  // x1 <= 1 - 2.5e299
  with("b_1e300", Want::kNoSolution, [&](Q& q) { q.b[0] = 1e300; });               // x2 = 1e300 outside its box
  with("bounds_1e300_absent", Want::kHonest, [&](Q& q) { q.ub.setConstant(1e300); });
  for (const auto& c : cases) {
    const auto p = dense_instance(c.name, c.qp);
    for (const auto& entry : tools::solver_registry()) {
      if (!entry.takes_dense) continue;
      SCOPED_TRACE(testing::Message() << entry.name << " on " << c.name);
      std::string err;
      tools::RunResult r;
      ASSERT_TRUE(solve_with(entry, p, {}, r, err)) << err;
      switch (c.want) {
        case Want::kInvalid: EXPECT_EQ(r.status, Status::kInvalidInput) << legqp::to_string(r.status); break;
        case Want::kNotConvex: EXPECT_EQ(r.status, Status::kNotConvex) << legqp::to_string(r.status); break;
        case Want::kNoSolution: EXPECT_FALSE(usable(r.status)) << legqp::to_string(r.status); break;
        case Want::kHonest:
          EXPECT_NE(r.status, Status::kPrimalInfeasible);
          EXPECT_NE(r.status, Status::kInvalidInput);
          break;
      }
      if (r.status == Status::kSolved) EXPECT_LE(r.kkt.max(), 1e-6);
    }
  }
}
