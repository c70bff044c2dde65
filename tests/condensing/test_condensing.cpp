// Partial and full condensing on their own: block rule, sizes, brute-force equality on random time-varying
// problems, condense -> solve -> expand against the uncondensed solve, vector-only recondensing, no allocation.
#include <gtest/gtest.h>

#include <memory>
#include <utility>

#include "alloc_counter.hpp"
#include "condensing_test_util.hpp"
#include "legqp/condensing/condensing.hpp"
#include "reference_checks.hpp"

namespace {

using legqp::test::DynStage;
using legqp::test::DynStageSol;
using legqp::test::MatrixXd;
using legqp::test::VectorXd;

template <int... I, class F>
void for_np(std::integer_sequence<int, I...>, F&& f) {
  (f.template operator()<I + 1>(), ...);
}

// ---------------------------------------------------------------- block rule and sizes

static_assert(legqp::BlockPartition<10, 3>::length(0) == 4 && legqp::BlockPartition<10, 3>::length(1) == 3 &&
              legqp::BlockPartition<10, 3>::length(2) == 3);
static_assert(legqp::BlockPartition<10, 3>::start(1) == 4 && legqp::BlockPartition<10, 3>::start(2) == 7);
static_assert(legqp::BlockPartition<20, 7>::max_length == 3 && legqp::BlockPartition<20, 5>::max_length == 4);

// The documented formulas (docs/condensing.md) for every Np.
template <class Src, int Np>
constexpr bool sizes_match() {
  using T = legqp::UniformLayoutTraits<Src>;
  using L = legqp::PartialCondensedLayout<Src, Np>;
  constexpr int N = T::N;
  return L::N == Np && L::total_nx == T::nx0 + Np * T::nx && L::total_nu == N * T::nu &&
         L::total_nbu == N * T::nbu && L::total_nbx == Np * T::nbx &&
         L::total_ng == N * T::ng + (N - Np) * T::nbx && L::num_variables == N * T::nu + Np * T::nx &&
         L::num_dynamics == Np * T::nx && L::template shape<0>::nu == legqp::BlockPartition<N, Np>::length(0) * T::nu &&
         L::num_segments <= 4;
}

template <class Src, int... I>
constexpr bool all_sizes_match(std::integer_sequence<int, I...>) {
  return (sizes_match<Src, I + 1>() && ...);
}

static_assert(all_sizes_match<legqp::UniformOcpLayout<10, 0, 13, 12, 12, 16>>(std::make_integer_sequence<int, 10>{}));
static_assert(all_sizes_match<legqp::UniformOcpLayout<20, 0, 13, 12, 12, 16>>(std::make_integer_sequence<int, 20>{}));
static_assert(all_sizes_match<legqp::UniformOcpLayout<20, 13, 13, 12, 12, 16, 2>>(std::make_integer_sequence<int, 20>{}));
static_assert(std::is_same_v<legqp::PartialCondensedLayout<legqp::UniformOcpLayout<10, 0, 13, 12, 12, 16>, 10>,
                             legqp::UniformOcpLayout<10, 0, 13, 12, 12, 16>>);
static_assert(std::is_same_v<legqp::PartialCondensedLayout<legqp::UniformOcpLayout<1, 13, 13, 12, 12, 16>, 1>,
                             legqp::UniformOcpLayout<1, 13, 13, 12, 12, 16>>);
static_assert(legqp::FullCondensedSizes<legqp::UniformOcpLayout<20, 0, 13, 12, 12, 16>>::nv == 240 &&
              legqp::FullCondensedSizes<legqp::UniformOcpLayout<20, 0, 13, 12, 12, 16>>::nin == 320);

TEST(BlockPartition, PaperRuleForEveryNp) {
  for_np(std::make_integer_sequence<int, 20>{}, []<int Np>() {
    using P = legqp::BlockPartition<20, Np>;
    const auto len = legqp::test::block_lengths(20, Np);
    int start = 0;
    for (int b = 0; b < Np; ++b) {
      EXPECT_EQ(P::length(b), len[b]) << "Np=" << Np << " b=" << b;
      EXPECT_EQ(P::start(b), start);
      start += len[b];
    }
    EXPECT_EQ(start, 20);
  });
}

// ---------------------------------------------------------------- brute force

template <int NX0>
using SmallLayout = legqp::UniformOcpLayout<7, NX0, 3, 2, 1, 2, 1>;

void expect_stage_eq(const DynStage& got, const DynStage& want, const char* what, int Np, int b) {
  constexpr double tol = 1e-11;
  using legqp::test::bound_diff;
  using legqp::test::max_abs_diff;
  SCOPED_TRACE(testing::Message() << what << " Np=" << Np << " block=" << b);
  EXPECT_LT(max_abs_diff(got.Q, want.Q), tol);
  EXPECT_LT(max_abs_diff(got.S, want.S), tol);
  EXPECT_LT(max_abs_diff(got.R, want.R), tol);
  EXPECT_LT(max_abs_diff(got.q, want.q), tol);
  EXPECT_LT(max_abs_diff(got.r, want.r), tol);
  EXPECT_LT(max_abs_diff(got.A, want.A), tol);
  EXPECT_LT(max_abs_diff(got.B, want.B), tol);
  EXPECT_LT(max_abs_diff(got.b, want.b), tol);
  EXPECT_LT(max_abs_diff(got.C, want.C), tol);
  EXPECT_LT(max_abs_diff(got.D, want.D), tol);
  EXPECT_LT(bound_diff(got.lg, want.lg), tol);
  EXPECT_LT(bound_diff(got.ug, want.ug), tol);
  EXPECT_LT(bound_diff(got.lbu, want.lbu), tol);
  EXPECT_LT(bound_diff(got.ubu, want.ubu), tol);
  EXPECT_LT(bound_diff(got.lbx, want.lbx), tol);
  EXPECT_LT(bound_diff(got.ubx, want.ubx), tol);
  EXPECT_EQ(got.idxbu, want.idxbu);
  EXPECT_EQ(got.idxbx, want.idxbx);
}

template <int NX0>
void check_partial_brute_force(unsigned seed) {
  using Src = SmallLayout<NX0>;
  auto src = std::make_unique<legqp::OcpQp<Src>>();
  legqp::test::random_ocp(*src, seed, legqp::test::RandomOcpOptions::condensing());
  const auto s = legqp::test::to_dyn(*src);
  for_np(std::integer_sequence<int, 0, 1, 2, 6>{}, [&]<int Np>() {
    using Cond = legqp::PartialCondensing<Src, Np>;
    auto cond = std::make_unique<Cond>();
    auto dst = std::make_unique<typename Cond::Target>();
    cond->condense(*src, *dst);
    const auto c = legqp::test::to_dyn(*dst);
    ASSERT_EQ(static_cast<int>(c.size()), Np + 1);
    const auto len = legqp::test::block_lengths(7, Np);
    int k0 = 0;
    double offset = 0;
    for (int b = 0; b < Np; ++b) {
      const auto want = legqp::test::brute_chain(s, k0, len[b], true, VectorXd());
      expect_stage_eq(c[b], want.st, "partial", Np, b);
      offset += want.offset;
      k0 += len[b];
    }
    expect_stage_eq(c[Np], s[7], "terminal", Np, Np);
    EXPECT_NEAR(cond->objective_offset(), offset, 1e-10 * (1 + std::abs(offset)));
    EXPECT_TRUE(dst->x0 == src->x0);
  });
}

TEST(PartialCondensing, EqualsBruteForceOnRandomTimeVaryingOcp) {
  check_partial_brute_force<0>(11);
  check_partial_brute_force<3>(12);
}

template <int NX0>
void check_full_brute_force(unsigned seed) {
  using Src = SmallLayout<NX0>;
  auto src = std::make_unique<legqp::OcpQp<Src>>();
  legqp::test::random_ocp(*src, seed, legqp::test::RandomOcpOptions::condensing());
  const auto s = legqp::test::to_dyn(*src);
  legqp::FullCondensing<Src> cond;
  typename legqp::FullCondensing<Src>::Target dense;
  cond.condense(*src, dense);
  const auto want = legqp::test::brute_chain(s, 0, 7, false, VectorXd(src->x0));
  EXPECT_LT(legqp::test::max_abs_diff(dense.H, want.st.R), 1e-11);
  EXPECT_LT(legqp::test::max_abs_diff(dense.g, want.st.r), 1e-11);
  EXPECT_LT(legqp::test::max_abs_diff(dense.C, want.st.D), 1e-11);
  EXPECT_LT(legqp::test::bound_diff(dense.lg, want.st.lg), 1e-11);
  EXPECT_LT(legqp::test::bound_diff(dense.ug, want.st.ug), 1e-11);
  VectorXd lb = VectorXd::Constant(14, -legqp::kInf), ub = VectorXd::Constant(14, legqp::kInf);
  for (std::size_t i = 0; i < want.st.idxbu.size(); ++i) {
    lb[want.st.idxbu[i]] = want.st.lbu[i];
    ub[want.st.idxbu[i]] = want.st.ubu[i];
  }
  EXPECT_LT(legqp::test::bound_diff(dense.lb, lb), 1e-15);
  EXPECT_LT(legqp::test::bound_diff(dense.ub, ub), 1e-15);
  EXPECT_NEAR(cond.objective_offset(), want.offset, 1e-10 * (1 + std::abs(want.offset)));
  EXPECT_EQ(dense.neq(), 0);
}

TEST(FullCondensing, EqualsBruteForceOnRandomTimeVaryingOcp) {
  check_full_brute_force<0>(21);
  check_full_brute_force<3>(22);
}

// ---------------------------------------------------------------- condense -> solve -> expand

template <class L>
double max_sol_diff(const legqp::OcpSolution<L>& a, const std::vector<DynStageSol>& b) {
  const auto d = legqp::test::to_dyn(a);
  double m = 0;
  for (std::size_t k = 0; k < d.size(); ++k) {
    using legqp::test::max_abs_diff;
    for (double v : {max_abs_diff(d[k].u, b[k].u), max_abs_diff(d[k].x, b[k].x), max_abs_diff(d[k].pi, b[k].pi),
                     max_abs_diff(d[k].lam_lbu, b[k].lam_lbu), max_abs_diff(d[k].lam_ubu, b[k].lam_ubu),
                     max_abs_diff(d[k].lam_lbx, b[k].lam_lbx), max_abs_diff(d[k].lam_ubx, b[k].lam_ubx),
                     max_abs_diff(d[k].lam_lg, b[k].lam_lg), max_abs_diff(d[k].lam_ug, b[k].lam_ug)})
      m = std::max(m, v);
  }
  return m;
}

template <int NX0>
void check_expand(unsigned seed) {
  using Src = SmallLayout<NX0>;
  auto src = std::make_unique<legqp::OcpQp<Src>>();
  legqp::test::random_ocp(*src, seed, legqp::test::RandomOcpOptions::condensing());
  const VectorXd x0 = src->x0;
  std::vector<DynStageSol> direct;
  ASSERT_TRUE(legqp::test::solve_equality_ocp(legqp::test::to_dyn(*src), x0, direct));
  auto ref = std::make_unique<legqp::OcpSolution<Src>>();
  legqp::test::from_dyn(direct, *ref);
  ASSERT_LT(legqp::kkt_residual(*src, *ref).max(), 1e-9);  // the test's own solve is right
  const double f_ref = legqp::objective(*src, *ref);
  for_np(std::integer_sequence<int, 0, 1, 2, 6>{}, [&]<int Np>() {
    SCOPED_TRACE(testing::Message() << "Np=" << Np);
    using Cond = legqp::PartialCondensing<Src, Np>;
    auto cond = std::make_unique<Cond>();
    auto dst = std::make_unique<typename Cond::Target>();
    cond->condense(*src, *dst);
    std::vector<DynStageSol> csol;
    ASSERT_TRUE(legqp::test::solve_equality_ocp(legqp::test::to_dyn(*dst), x0, csol));
    auto tsol = std::make_unique<typename Cond::TargetSolution>();
    legqp::test::from_dyn(csol, *tsol);
    EXPECT_LT(legqp::kkt_residual(*dst, *tsol).max(), 1e-9);
    auto sol = std::make_unique<legqp::OcpSolution<Src>>();
    cond->expand(*src, *tsol, *sol);
    EXPECT_LT(legqp::kkt_residual(*src, *sol).max(), 1e-8);
    EXPECT_LT(max_sol_diff(*sol, direct), 1e-8);
    EXPECT_NEAR(legqp::objective(*dst, *tsol) + cond->objective_offset(), f_ref, 1e-9 * (1 + std::abs(f_ref)));
    EXPECT_NEAR(legqp::objective(*src, *sol), f_ref, 1e-9 * (1 + std::abs(f_ref)));
  });
  // Full condensing.
  using Full = legqp::FullCondensing<Src>;
  Full full;
  typename Full::Target dense;
  typename Full::TargetSolution dsol;
  full.condense(*src, dense);
  ASSERT_TRUE(legqp::test::solve_equality_dense(dense, dsol));
  EXPECT_LT(legqp::kkt_residual(dense, dsol).max(), 1e-9);
  auto sol = std::make_unique<legqp::OcpSolution<Src>>();
  full.expand(*src, dsol, *sol);
  EXPECT_LT(legqp::kkt_residual(*src, *sol).max(), 1e-8);
  EXPECT_LT(max_sol_diff(*sol, direct), 1e-8);
  EXPECT_NEAR(legqp::objective(dense, dsol.x) + full.objective_offset(), f_ref, 1e-9 * (1 + std::abs(f_ref)));
}

TEST(Condensing, ExpandedSolutionOfEqualityConstrainedProblemIsOriginalKktPoint) {
  for (unsigned seed : {31u, 32u, 33u}) {
    check_expand<0>(seed);
    check_expand<3>(seed + 100);
  }
}

// ---------------------------------------------------------------- vector-only recondensing

template <class L>
void perturb_vectors(legqp::OcpQp<L>& qp, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (int i = 0; i < qp.x0.size(); ++i) qp.x0[i] += nd(gen);
  legqp::for_each_stage(
      [&](int, auto& st) {
        for (int i = 0; i < st.q.size(); ++i) st.q[i] += nd(gen);
        for (int i = 0; i < st.r.size(); ++i) st.r[i] += nd(gen);
        for (int i = 0; i < st.b.size(); ++i) st.b[i] += nd(gen);
        auto move = [&](auto& lo, auto& up) {
          for (int i = 0; i < lo.size(); ++i) {
            const double d = nd(gen);
            if (std::abs(lo[i]) < legqp::kInfBound) lo[i] += d;
            if (std::abs(up[i]) < legqp::kInfBound) up[i] += d;
          }
        };
        move(st.lbu, st.ubu);
        move(st.lbx, st.ubx);
        move(st.lg, st.ug);
      },
      qp.stages);
}

template <class A, class B>
bool same_problem(const A& a, const B& b) {
  const auto x = legqp::test::to_dyn(a), y = legqp::test::to_dyn(b);
  bool same = a.x0 == b.x0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const DynStage &p = x[k], &q = y[k];
    same = same && p.A == q.A && p.B == q.B && p.b == q.b && p.Q == q.Q && p.S == q.S && p.R == q.R && p.q == q.q &&
           p.r == q.r && p.C == q.C && p.D == q.D && p.lg == q.lg && p.ug == q.ug && p.lbu == q.lbu &&
           p.ubu == q.ubu && p.lbx == q.lbx && p.ubx == q.ubx && p.idxbu == q.idxbu && p.idxbx == q.idxbx;
  }
  return same;
}

TEST(Condensing, VectorOnlyRecondensingEqualsFullRecondensing) {
  using Src = legqp::UniformOcpLayout<10, 13, 13, 12, 12, 16, 2>;
  auto src = std::make_unique<legqp::OcpQp<Src>>();
  legqp::test::random_ocp(*src, 41, legqp::test::RandomOcpOptions::condensing());
  for_np(std::integer_sequence<int, 0, 2, 4, 9>{}, [&]<int Np>() {
    SCOPED_TRACE(testing::Message() << "Np=" << Np);
    using Cond = legqp::PartialCondensing<Src, Np>;
    auto cond = std::make_unique<Cond>();
    auto fresh_cond = std::make_unique<Cond>();
    auto dst = std::make_unique<typename Cond::Target>();
    auto fresh = std::make_unique<typename Cond::Target>();
    cond->condense(*src, *dst);
    auto before = std::make_unique<typename Cond::Target>(*dst);
    auto moved = std::make_unique<legqp::OcpQp<Src>>(*src);
    perturb_vectors(*moved, 42 + Np);
    cond->condense_vectors(*moved, *dst);
    fresh_cond->condense(*moved, *fresh);
    EXPECT_TRUE(same_problem(*dst, *fresh));
    EXPECT_FALSE(same_problem(*dst, *before));
    EXPECT_EQ(cond->objective_offset(), fresh_cond->objective_offset());
  });
  using Full = legqp::FullCondensing<Src>;
  auto full = std::make_unique<Full>();
  auto full2 = std::make_unique<Full>();
  auto d1 = std::make_unique<typename Full::Target>();
  auto d2 = std::make_unique<typename Full::Target>();
  full->condense(*src, *d1);
  auto moved = std::make_unique<legqp::OcpQp<Src>>(*src);
  perturb_vectors(*moved, 77);
  full->condense_vectors(*moved, *d1);
  full2->condense(*moved, *d2);
  EXPECT_TRUE(d1->H == d2->H && d1->g == d2->g && d1->C == d2->C && d1->lg == d2->lg && d1->ug == d2->ug &&
              d1->lb == d2->lb && d1->ub == d2->ub);
  EXPECT_EQ(full->objective_offset(), full2->objective_offset());
}

// ---------------------------------------------------------------- allocation

template <class Cond, class Src>
void expect_no_allocation(const legqp::OcpQp<Src>& src) {
  auto cond = std::make_unique<Cond>();
  auto dst = std::make_unique<typename Cond::Target>();
  auto tsol = std::make_unique<typename Cond::TargetSolution>();
  auto sol = std::make_unique<legqp::OcpSolution<Src>>();
  {
    legqp::test::AllocationWindow w;
    for (int rep = 0; rep < 3; ++rep) cond->condense_matrices(src, *dst);
    EXPECT_EQ(w.count(), 0u) << "condense_matrices";
  }
  legqp::test::AllocationWindow w;
  for (int rep = 0; rep < 3; ++rep) {
    cond->condense_vectors(src, *dst);
    cond->expand(src, *tsol, *sol);
  }
  EXPECT_EQ(w.count(), 0u) << "condense_vectors + expand";
}

TEST(Condensing, NoHeapAllocationAfterConstruction) {
  using Src = legqp::UniformOcpLayout<20, 0, 13, 12, 12, 16>;
  auto src = std::make_unique<legqp::OcpQp<Src>>();
  legqp::test::random_ocp(*src, 51, legqp::test::RandomOcpOptions::condensing());
  expect_no_allocation<legqp::PartialCondensing<Src, 20>>(*src);
  expect_no_allocation<legqp::PartialCondensing<Src, 7>>(*src);
  expect_no_allocation<legqp::PartialCondensing<Src, 2>>(*src);
  expect_no_allocation<legqp::PartialCondensing<Src, 1>>(*src);
  expect_no_allocation<legqp::FullCondensing<Src>>(*src);
}

// ---------------------------------------------------------------- reference problem, N = 20

// The levels whose condensing NoHeapAllocationAfterConstruction instantiates (the reference layout is
// UniformOcpLayout<20, 0, 13, 12, 12, 16>): Np = 20, 7, 2, 1 and the dense QP (see reference_checks.hpp; the other
// levels are in test_condensing_reference*.cpp). The solves, the dense one of every dense solver on its 240
// variables included, are the registry's instantiations, in tests/tools/test_registry_condensing.cpp.
TEST(CondensingReference, N20SharedLevelsAndTheDenseQpHoldHpipmOptimum) {
  static_assert(std::is_same_v<legqp::io::MpcFileLayout<20>, legqp::UniformOcpLayout<20, 0, 13, 12, 12, 16>>);
  using namespace legqp::test::ref;
  Reference<20> ref("data/ocp/qp_N20.json");
  check_partial<20, 20>(ref);
  check_partial<20, 7>(ref);
  check_partial<20, 2>(ref);
  check_partial<20, 1>(ref);
  check_dense<20, false>(ref);
}
}  // namespace
