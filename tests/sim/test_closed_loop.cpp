// The closed loop: the locomotion controller on the MuJoCo Go2, through the tool's MPC and WBC tables (the same
// compiled configurations legqp-walk runs). Short runs only: the full scenarios run in the benchmark.
#include <gtest/gtest.h>

#include <cstring>

#include "alloc_counter.hpp"
#include "io/dense_json.hpp"
#include "legqp/solvers/dense/goldfarb_idnani.hpp"
#include "legqp/sim/closed_loop.hpp"
#include "test_paths.hpp"
#include "walk_entries.hpp"

namespace {

using namespace legqp;
using namespace legqp::tools::walk;

std::string model_path() { return test::shared_path("models/go2/go2.xml"); }

/// A scenario of constant commands, each (duration, vx, vy, wz, z, roll, pitch).
Scenario make_scenario(const char* gait, std::vector<ScenarioCommand> cmds) {
  Scenario s;
  s.name = "test";
  s.gait = gait;
  s.commands = std::move(cmds);
  return s;
}

ScenarioCommand cmd(double duration, double vx = 0.0, double vy = 0.0, double wz = 0.0, double z = 0.30,
                    double roll = 0.0, double pitch = 0.0) {
  return ScenarioCommand{duration, vx, vy, wz, z, roll, pitch};
}

template <int N>
using Controller = LocomotionController<MpcHandle<N>, WbcHandle>;

template <int N>
std::unique_ptr<Controller<N>> make_controller(const std::string& mpc, int np, const std::string& form,
                                               const Gait& gait, const MpcWeights* stand_weights = nullptr) {
  const MpcEntry<N>* me = find_mpc<N>(mpc, np);
  const WbcEntry* we = find_wbc(form, "goldfarb-idnani");
  EXPECT_NE(me, nullptr) << mpc << " np " << np;
  EXPECT_NE(we, nullptr) << form;
  if (!me || !we) return nullptr;
  const SrbdParams params = go2_srbd_params(sim::stand_pose(0.30));
  LocomotionSettings ls;
  ls.mpc_warm = me->warm;
  ls.wbc_warm = we->warm;
  if (stand_weights) ls.stand_weights = *stand_weights;
  auto c = std::make_unique<Controller<N>>(std::make_tuple(me->make(params)), std::make_tuple(we->make()), gait, ls);
  c->set_model(params);
  return c;
}

template <int N>
sim::RunOutcome run(const Scenario& sc, const std::string& mpc, int np, const std::string& form,
                    sim::LatencyModel latency = {sim::LatencyModel::Kind::kNone, 0.0},
                    const MpcWeights* stand_weights = nullptr) {
  sim::Go2Plant plant(model_path());
  EXPECT_TRUE(plant.ok()) << plant.error();
  auto ctl = make_controller<N>(mpc, np, form, *find_gait(sc.gait), stand_weights);
  sim::ClosedLoopOptions opt;
  opt.latency = latency;
  return sim::run_scenario(plant, *ctl, sc, opt);
}

TEST(ClosedLoop, TrotsForwardWithThePapersDefault) {
  const Scenario sc = make_scenario("trot", {cmd(1.0), cmd(0.2, 0.1), cmd(0.2, 0.2), cmd(1.6, 0.3)});
  const sim::RunOutcome r = run<10>(sc, "ipm:speed_abs", 10, "reduced");
  EXPECT_FALSE(r.fell) << to_string(r.fall_reason) << " at " << r.fall_time;
  EXPECT_NEAR(r.sim_s, 3.0, 1e-9);
  EXPECT_EQ(r.mpc.size(), 300u);
  EXPECT_EQ(r.wbc_us.size(), 1500u);
  EXPECT_EQ(r.mpc_failures, 0);
  EXPECT_EQ(r.wbc_failures, 0);
  EXPECT_LT(r.tracking.vx, 0.15);
  EXPECT_LT(r.tracking.vy, 0.15);
  EXPECT_LT(r.tracking.z, 0.03);
  // It moved forward: the last MPC state is ahead of the start by roughly the commanded distance.
  EXPECT_GT(r.mpc.back().x0[srbd_index::kPos], 0.3);
  // Trotting: the diagonal pairs alternate in the contact plan.
  int fl_only_diagonal = 0;
  for (const auto& c : r.mpc) fl_only_diagonal += (c.contact[0] == c.contact[3] && c.contact[1] == c.contact[2] &&
                                                   c.contact[0] != c.contact[1]) ? 1 : 0;
  EXPECT_GT(fl_only_diagonal, 250);
}

TEST(ClosedLoop, StandsAndPitchesWithTheFullTsidAtHorizon20) {
  const Scenario sc = make_scenario("stand", {cmd(0.5), cmd(1.5, 0.0, 0.0, 0.0, 0.30, 0.0, 0.26)});
  const sim::RunOutcome r = run<20>(sc, "ipm:speed_abs", 20, "full");
  EXPECT_FALSE(r.fell) << to_string(r.fall_reason) << " at " << r.fall_time;
  EXPECT_EQ(r.mpc_failures, 0);
  EXPECT_EQ(r.wbc_failures, 0);
  // Standing: every foot down in every cycle, and the pitch reached (15 degrees, RMS dominated by the step).
  for (const auto& c : r.mpc) EXPECT_TRUE(c.contact[0] && c.contact[1] && c.contact[2] && c.contact[3]);
  EXPECT_NEAR(r.mpc.back().x0[srbd_index::kPitch], 0.26, 0.03);
  EXPECT_LT(r.tracking.pitch_deg, 6.0);
  EXPECT_LT(r.tracking.z, 0.03);
}

TEST(ClosedLoop, TheDefaultStandWeightsFollowAnAttitudeStepFasterThanTheAuthors) {
  // legqp's stand preset differs from the authors' only in the roll- and pitch-rate weights (0.3 against 1), so
  // the plan closes an attitude error faster; the controller must pass the preset on to the MPC.
  EXPECT_EQ(LocomotionSettings{}.stand_weights.w, MpcWeights::stand_responsive().w);
  const Scenario sc = make_scenario("stand", {cmd(0.3), cmd(1.2, 0.0, 0.0, 0.0, 0.30, 0.0, 0.35)});
  const MpcWeights paper = MpcWeights::stand();
  const sim::RunOutcome ours = run<10>(sc, "ipm:speed_abs", 10, "reduced");
  const sim::RunOutcome theirs = run<10>(sc, "ipm:speed_abs", 10, "reduced", {sim::LatencyModel::Kind::kNone, 0.0},
                                         &paper);
  EXPECT_FALSE(ours.fell);
  EXPECT_FALSE(theirs.fell);
  EXPECT_EQ(ours.mpc_failures + theirs.mpc_failures, 0);
  // RMS of a 20 degree step's transient: about 0.8 of the authors' (plan time constant 0.10 s against 0.18 s).
  EXPECT_LT(ours.tracking.pitch_deg, 0.95 * theirs.tracking.pitch_deg);
  EXPECT_NEAR(ours.mpc.back().x0[srbd_index::kPitch], 0.35, 0.03);
}

// Every WBC cycle's QP can be recorded (legqp-walk --record-wbc): written as dense QP JSON, read back to the
// same problem, and solved again by Goldfarb-Idnani to the recorded solution.
TEST(ClosedLoop, TheWbcQpsRecordAndSolveAgain) {
  const Scenario sc = make_scenario("trot", {cmd(0.5), cmd(0.5, 0.2)});
  sim::Go2Plant plant(model_path());
  ASSERT_TRUE(plant.ok()) << plant.error();
  auto ctl = make_controller<10>("ipm:speed_abs", 10, "reduced", *find_gait(sc.gait));
  ASSERT_NE(ctl, nullptr);
  std::vector<nlohmann::json> rec;
  sim::ClosedLoopOptions opt;
  opt.latency = {sim::LatencyModel::Kind::kNone, 0.0};
  opt.on_wbc_cycle = [&](double t) {
    nlohmann::json doc = ctl->wbc().last_qp_json();
    doc["t"] = t;
    rec.push_back(std::move(doc));
  };
  const sim::RunOutcome r = sim::run_scenario(plant, *ctl, sc, opt);
  ASSERT_FALSE(r.fell);
  ASSERT_EQ(rec.size(), r.wbc_us.size());
  int checked = 0;
  for (std::size_t i = 0; i < rec.size(); i += 50) {
    SCOPED_TRACE(i);
    legqp::io::DynamicDenseQp qp;
    std::string err;
    ASSERT_TRUE(legqp::io::load_dense_qp_json(rec[i], qp, err)) << err;
    EXPECT_EQ(qp.nv(), 30);  // reduced TSID
    // The document round-trips: written again, it is the same text.
    nlohmann::json again = legqp::io::dense_qp_to_json(qp);
    again["x"] = rec[i]["x"];
    again["t"] = rec[i]["t"];
    EXPECT_EQ(again.dump(), rec[i].dump());
    legqp::GoldfarbIdnani<legqp::io::DynamicDenseQp> gi(qp.nv(), qp.neq(), qp.nin());
    legqp::io::DynamicDenseSolution sol(qp.nv(), qp.neq(), qp.nin());
    ASSERT_EQ(gi.solve(qp, sol).status, Status::kSolved);
    double dx = 0.0;
    for (int j = 0; j < qp.nv(); ++j) dx = std::max(dx, std::abs(sol.x[j] - rec[i]["x"][j].get<double>()));
    EXPECT_LE(dx, 1e-8);
    ++checked;
  }
  EXPECT_GE(checked, 10);
  // A malformed document says why.
  legqp::io::DynamicDenseQp qp;
  std::string err;
  nlohmann::json bad = rec.front();
  bad["g"] = nlohmann::json::array();
  EXPECT_FALSE(legqp::io::load_dense_qp_json(bad, qp, err));
  EXPECT_NE(err.find("'g'"), std::string::npos) << err;
}

TEST(ClosedLoop, DenseFullCondensingTrotsInPlace) {
  const Scenario sc = make_scenario("trot", {cmd(2.0)});
  const sim::RunOutcome r = run<10>(sc, "goldfarb-idnani", 0, "reduced");
  EXPECT_FALSE(r.fell) << to_string(r.fall_reason) << " at " << r.fall_time;
  EXPECT_EQ(r.mpc_failures, 0);
  EXPECT_LT(r.tracking.vx, 0.1);
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_identical(const sim::RunOutcome& a, const sim::RunOutcome& b) {
  ASSERT_EQ(a.mpc.size(), b.mpc.size());
  for (std::size_t i = 0; i < a.mpc.size(); ++i) {
    for (int j = 0; j < kSrbdNx; ++j) ASSERT_TRUE(same_bits(a.mpc[i].x0[j], b.mpc[i].x0[j])) << i << " x0 " << j;
    for (int j = 0; j < kSrbdNu; ++j) ASSERT_TRUE(same_bits(a.mpc[i].u0[j], b.mpc[i].u0[j])) << i << " u0 " << j;
    ASSERT_TRUE(same_bits(a.mpc[i].t, b.mpc[i].t));
    ASSERT_EQ(a.mpc[i].iterations, b.mpc[i].iterations);
  }
  EXPECT_TRUE(same_bits(a.tracking.vx, b.tracking.vx));
  EXPECT_TRUE(same_bits(a.tracking.z, b.tracking.z));
}

TEST(ClosedLoop, RepeatableBitForBitWithoutWallClockLatency) {
  const Scenario sc = make_scenario("trot", {cmd(0.5), cmd(1.0, 0.2, 0.1, 0.3)});
  expect_identical(run<10>(sc, "ipm:speed_abs", 10, "reduced"), run<10>(sc, "ipm:speed_abs", 10, "reduced"));
  const sim::LatencyModel fixed{sim::LatencyModel::Kind::kFixed, 0.004};
  expect_identical(run<10>(sc, "ipm:speed_abs", 10, "reduced", fixed),
                   run<10>(sc, "ipm:speed_abs", 10, "reduced", fixed));
}

TEST(ClosedLoop, ASolveLongerThanItsSlotDelaysTheNext) {
  const Scenario sc = make_scenario("trot", {cmd(1.0)});
  // 4 ms: every 10 ms slot is kept; 15 ms: each solve starts when the previous result arrives.
  const sim::RunOutcome a = run<10>(sc, "ipm:speed_abs", 10, "reduced", {sim::LatencyModel::Kind::kFixed, 0.004});
  const sim::RunOutcome b = run<10>(sc, "ipm:speed_abs", 10, "reduced", {sim::LatencyModel::Kind::kFixed, 0.015});
  ASSERT_GT(a.mpc.size(), 10u);
  ASSERT_GT(b.mpc.size(), 10u);
  EXPECT_EQ(a.mpc.size(), 100u);
  EXPECT_EQ(b.mpc.size(), 67u);  // starts at 0, 15, ..., 990 ms
  for (std::size_t i = 1; i < b.mpc.size(); ++i) EXPECT_NEAR(b.mpc[i].t - b.mpc[i - 1].t, 0.015, 1e-9);
  EXPECT_NEAR(b.mpc[3].delay_s, 0.015, 1e-12);
  EXPECT_FALSE(b.fell);
}

TEST(ClosedLoop, AControllerCycleDoesNotAllocate) {
  sim::Go2Plant plant(model_path());
  ASSERT_TRUE(plant.ok());
  auto ctl = make_controller<10>("ipm:speed_abs", 10, "reduced", *find_gait("trot"));
  const Vec<12> q0 = sim::stand_pose(0.30);
  plant.reset(Vec<3>(0.0, 0.0, plant.standing_height(q0)), q0);
  BodyCommand c;
  c.vx = 0.3;
  c.wz = 0.2;
  ctl->set_command(c);
  ctl->reset(sim::robot_state(plant.state()));
  std::size_t allocations = 0;
  for (int n = 0; n < 1000; ++n) {
    const RobotState s = sim::robot_state(plant.state());
    {
      test::AllocationWindow window;
      if (n % 10 == 0) {
        ctl->solve_mpc(s);
        ctl->accept_plan();
      }
      if (n % 2 == 0) ctl->wbc_step(s);
      allocations += window.count();
    }
    plant.set_joint_torques(ctl->torques());
    plant.step();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(ctl->mpc_failures(), 0);
  EXPECT_GT(plant.state().p.x(), 0.05);
}

/// An MPC that fails every other solve, to see what the controller does with a failure.
struct FlakyMpc {
  static constexpr int horizon = 10;
  int calls = 0;
  Vec<kSrbdNu> u = Vec<kSrbdNu>::Zero();
  Vec<kSrbdNx> x = Vec<kSrbdNx>::Zero();
  SrbdMpcBuilder<10> b;
  SolveInfo solve(const MpcInput<10>& in, WarmStart) noexcept {
    ++calls;
    SolveInfo info;
    info.status = calls % 2 == 0 ? Status::kMaxIterations : Status::kSolved;
    u.setConstant(static_cast<double>(calls));
    x = in.x0;
    return info;
  }
  const Vec<kSrbdNu>& first_forces() const noexcept { return u; }
  const Vec<kSrbdNx>& predicted_state(int) const noexcept { return x; }
  const Vec<kSrbdNu>& predicted_forces(int) const noexcept { return u; }
  SrbdMpcBuilder<10>& builder() noexcept { return b; }
};

TEST(ClosedLoop, AFailedMpcSolveKeepsThePreviousPlanAndIsCounted) {
  const WbcEntry* we = find_wbc("reduced", "goldfarb-idnani");
  ASSERT_NE(we, nullptr);
  LocomotionController<FlakyMpc, WbcHandle> ctl(std::tuple<>{}, std::make_tuple(we->make()), *find_gait("stand"));
  RobotState s;
  s.p = Vec<3>(0.0, 0.0, 0.3);
  s.qj = sim::stand_pose(0.30);
  ctl.reset(s);
  ctl.solve_mpc(s);  // call 1: solved
  ctl.accept_plan();
  EXPECT_EQ(ctl.active_plan().u[0][0], 1.0);
  ctl.solve_mpc(s);  // call 2: fails
  ctl.accept_plan();
  EXPECT_EQ(ctl.active_plan().u[0][0], 1.0);
  EXPECT_EQ(ctl.mpc_failures(), 1);
  ctl.solve_mpc(s);  // call 3: solved again
  ctl.accept_plan();
  EXPECT_EQ(ctl.active_plan().u[0][0], 3.0);
  EXPECT_EQ(ctl.mpc_failures(), 1);
}

}  // namespace
