#pragma once
// The WBC checks, instantiated per dense solver by test_tsid_*.cpp: dynamics, limits, swing legs, agreement
// between the two forms and between solvers, no allocation per cycle.
#include <gtest/gtest.h>

#include <memory>

#include "alloc_counter.hpp"
#include "legqp/qp/kkt.hpp"
#include "wbc_fixtures.hpp"

namespace legqp::test::wbc {

using legqp::FullTsid;
using legqp::Go2Dynamics;
using legqp::ReducedTsid;
using legqp::Vec;
using legqp::test::Go2Input;

static_assert(ReducedTsid<legqp::GoldfarbIdnani>::kNx == 30 && ReducedTsid<legqp::GoldfarbIdnani>::kNeq == 18 &&
              ReducedTsid<legqp::GoldfarbIdnani>::kNin == 28);
static_assert(FullTsid<legqp::GoldfarbIdnani>::kNx == 42 && FullTsid<legqp::GoldfarbIdnani>::kNeq == 30 &&
              FullTsid<legqp::GoldfarbIdnani>::kNin == 16);
static_assert(std::is_same_v<ReducedTsid<legqp::GoldfarbIdnani>::Problem, legqp::DenseQp<30, 18, 28>>);

// The scene in which the torque limits bind: limits at a quarter of the URDF's and an aggressive body reference.
inline legqp::WbcSettings limit_settings() {
  legqp::WbcSettings s;
  s.effort_scale = 0.25;
  return s;
}
inline Go2Input limit_input() {
  Go2Input in = legqp::test::trot_input();
  in.a_ff << 0.0, 0.0, 20.0, 0.0, 0.0, 0.0;
  return in;
}

// Goldfarb-Idnani's WBC solution (the paper controller's solver), the reference of the agreement checks.
// Defined once, in test_tsid_active_set.cpp, so that the other TU does not instantiate GoldfarbIdnani again.
// False when Goldfarb-Idnani did not solve.
bool reference_solution(const Go2Input& in, const legqp::WbcSettings& s, bool full, Eigen::VectorXd& x);

template <class Wbc>
std::unique_ptr<Wbc> make_wbc(legqp::WbcSettings s = {}) {
  typename Wbc::SolverSettings ss;
  legqp::test::tighten(ss);
  return std::make_unique<Wbc>(s, ss);
}

// Physical checks of an output, independent of the QP: the equation of motion by RNEA, friction, torque limits.
template <class Wbc>
void check_physics(const Wbc& wbc, const Go2Input& in, double effort_scale, const char* what) {
  const auto& out = wbc.output();
  ASSERT_TRUE(out.ok()) << what << ": " << legqp::to_string(out.info.status);
  Go2Dynamics dyn;
  dyn.update(in.p, in.R, in.qj, in.nu);
  const Vec<18> gen = dyn.inverse_dynamics(out.nudot, out.f);  // M nudot + h - J' f
  EXPECT_LT(gen.head<6>().cwiseAbs().maxCoeff(), 1e-9) << what << ": unactuated base rows";
  EXPECT_LT((gen.tail<12>() - out.tau).cwiseAbs().maxCoeff(), 1e-9) << what << ": joint rows";
  const double mu = 0.45;
  for (int k = 0; k < 4; ++k) {
    const Vec<3> f = out.f.template segment<3>(3 * k);
    if (in.contact[k]) {
      EXPECT_LE(std::abs(f.x()), mu * f.z() + 1e-9) << what << " foot " << k;
      EXPECT_LE(std::abs(f.y()), mu * f.z() + 1e-9) << what << " foot " << k;
      EXPECT_LT((dyn.foot_jacobian(k) * out.nudot + dyn.foot_jdot_nu(k)).norm(), 1e-9) << what << " foot " << k;
    } else {
      EXPECT_EQ(f.norm(), 0.0) << what << " swing foot " << k;
      EXPECT_LT(wbc.solution().x.template segment<3>(Wbc::kNx - 12 + 3 * k).norm(), 1e-9) << what << " swing foot " << k;
    }
  }
  const Vec<12> tmax = effort_scale * Go2Dynamics::effort_limits();
  for (int j = 0; j < 12; ++j) EXPECT_LE(std::abs(out.tau[j]), tmax[j] + 1e-9) << what << " joint " << j;
  const auto res = legqp::kkt_residual(wbc.qp(), wbc.solution());
  EXPECT_LT(res.eq, 1e-9) << what;
  EXPECT_LT(res.ineq, 1e-9) << what;
  EXPECT_LT(res.max(), 1e-6) << what;
}

template <template <class> class S>
void standing_forms_agree() {
  const Go2Input in = legqp::test::standing_input();
  auto red = make_wbc<ReducedTsid<S>>();
  auto full = make_wbc<FullTsid<S>>();
  red->step(in);
  full->step(in);
  check_physics(*red, in, 1.0, "reduced");
  check_physics(*full, in, 1.0, "full");
  EXPECT_LT((red->output().tau - full->output().tau).cwiseAbs().maxCoeff(), 1e-6);
  // The forces balance gravity exactly, so the robot holds still on the MPC's forces.
  EXPECT_LT((red->output().f - in.f_ref).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(red->output().nudot.cwiseAbs().maxCoeff(), 1e-6);
  // Then the torques are the static ones, tau = g_j - sum J_j' f.
  Go2Dynamics dyn;
  dyn.update(in.p, in.R, in.qj, in.nu);
  Vec<12> tau = dyn.compute_gravity().tail<12>();
  for (int k = 0; k < 4; ++k) tau -= dyn.foot_jacobian(k).rightCols<12>().transpose() * in.f_ref.segment<3>(3 * k);
  EXPECT_LT((red->output().tau - tau).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_GT(tau.cwiseAbs().maxCoeff(), 1.0);
}

template <template <class> class S>
void trot_swing_legs() {
  auto red = make_wbc<ReducedTsid<S>>();
  auto full = make_wbc<FullTsid<S>>();
  for (int cycle = 0; cycle < 4; ++cycle) {
    Go2Input in = legqp::test::trot_input(0.3 * cycle);
    if (cycle % 2) {  // the other diagonal pair
      in.contact = {false, true, true, false};
      Go2Dynamics dyn;
      in.f_ref = legqp::test::balancing_forces(dyn, in);
    }
    red->step(in);
    full->step(in);
    check_physics(*red, in, 1.0, "reduced");
    check_physics(*full, in, 1.0, "full");
    EXPECT_LT((red->output().tau - full->output().tau).cwiseAbs().maxCoeff(), 1e-5) << "cycle " << cycle;
  }
}

// Limits at a quarter of the URDF's and an aggressive body reference: the torque limits must become active.
template <class Wbc>
void torque_limits_bind() {
  const Go2Input in = limit_input();
  auto wbc = make_wbc<Wbc>(limit_settings());
  wbc->step(in);
  check_physics(*wbc, in, 0.25, "limits");
  const Vec<12> tmax = 0.25 * Go2Dynamics::effort_limits();
  EXPECT_NEAR((wbc->output().tau.cwiseAbs().cwiseQuotient(tmax)).maxCoeff(), 1.0, 1e-7);
}

template <template <class> class S>
void no_allocation_per_cycle() {
  auto red = make_wbc<ReducedTsid<S>>();
  auto full = make_wbc<FullTsid<S>>();
  const Go2Input stand = legqp::test::standing_input();
  const Go2Input trot = legqp::test::trot_input();
  red->step(stand);
  full->step(stand);
  int solved = 0;
  legqp::test::AllocationWindow window;
  for (int cycle = 0; cycle < 6; ++cycle) {
    const Go2Input& in = (cycle % 2) ? trot : stand;  // contacts change every cycle
    solved += red->step(in, legqp::WarmStart::kNone).ok();
    solved += full->step(in, legqp::WarmStart::kPrimalDual).ok();
  }
  EXPECT_EQ(window.count(), 0u);
  EXPECT_EQ(solved, 12);
}

template <template <class> class S>
void reports_build_and_solve_time_and_bad_input() {
  auto red = make_wbc<ReducedTsid<S>>();
  Go2Input in = legqp::test::standing_input();
  const auto& out = red->step(in);
  EXPECT_GT(out.build_time_s, 0.0);
  EXPECT_GT(out.solve_time_s, 0.0);
  EXPECT_GE(out.solve_time_s, out.info.solve_time_s * 0.5);
  in.nu[3] = std::nan("");
  red->step(in);
  EXPECT_EQ(red->output().info.status, legqp::Status::kInvalidInput);
  EXPECT_EQ(red->output().tau.norm(), 0.0);
}

// Same WBC solution from every solver, both forms, every scene (compared with Goldfarb-Idnani).
template <template <class> class S>
void agrees_with_reference_solver() {
  auto red = make_wbc<ReducedTsid<S>>();
  auto full = make_wbc<FullTsid<S>>();
  auto red_lim = make_wbc<ReducedTsid<S>>(limit_settings());
  auto full_lim = make_wbc<FullTsid<S>>(limit_settings());
  struct Scene {
    Go2Input in;
    legqp::WbcSettings s;
    bool limits;
  };
  const Scene scenes[] = {{legqp::test::standing_input(), {}, false},
                          {legqp::test::trot_input(), {}, false},
                          {legqp::test::trot_input(1.0), {}, false},
                          {limit_input(), limit_settings(), true}};
  int n = 0;
  for (const Scene& sc : scenes) {
    Eigen::VectorXd xr, xf;
    ASSERT_TRUE(reference_solution(sc.in, sc.s, false, xr)) << "scene " << n;
    ASSERT_TRUE(reference_solution(sc.in, sc.s, true, xf)) << "scene " << n;
    auto& r = sc.limits ? *red_lim : *red;
    auto& f = sc.limits ? *full_lim : *full;
    ASSERT_TRUE(r.step(sc.in).ok()) << "scene " << n << ": " << legqp::to_string(r.output().info.status);
    ASSERT_TRUE(f.step(sc.in).ok()) << "scene " << n << ": " << legqp::to_string(f.output().info.status);
    EXPECT_LT((r.solution().x - xr).cwiseAbs().maxCoeff(), 1e-6) << "reduced, scene " << n;
    EXPECT_LT((f.solution().x - xf).cwiseAbs().maxCoeff(), 1e-6) << "full, scene " << n;
    ++n;
  }
}

// Every check for one dense solver: standing (forms agree), trot (swing legs, dynamics, limits), torque limits
// binding in both forms, the same solution as Goldfarb-Idnani everywhere, no allocation, timing, bad input.
#define LEGQP_WBC_TESTS(Name, Solver)                                                                       \
  TEST(Wbc_##Name, StandingReducedAndFullGiveSameTorques) { standing_forms_agree<Solver>(); }              \
  TEST(Wbc_##Name, TrotSwingForcesZeroDynamicsAndLimitsHold) { trot_swing_legs<Solver>(); }                \
  TEST(Wbc_##Name, TorqueLimitsBindAndHoldReduced) { torque_limits_bind<ReducedTsid<Solver>>(); }          \
  TEST(Wbc_##Name, TorqueLimitsBindAndHoldFull) { torque_limits_bind<FullTsid<Solver>>(); }                \
  TEST(Wbc_##Name, SameSolutionAsGoldfarbIdnaniEveryScene) { agrees_with_reference_solver<Solver>(); }     \
  TEST(Wbc_##Name, NoHeapAllocationPerCycle) { no_allocation_per_cycle<Solver>(); }                        \
  TEST(Wbc_##Name, ReportsTimesAndRejectsNaN) { reports_build_and_solve_time_and_bad_input<Solver>(); }

}  // namespace legqp::test::wbc
