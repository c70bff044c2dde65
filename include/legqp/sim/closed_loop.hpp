#pragma once
/// \file closed_loop.hpp
/// \brief The deterministic closed loop of a scenario: a `LocomotionController` on the MuJoCo Go2 plant.
///
/// Simulated time drives everything. The plant steps at 1 kHz; the WBC runs every `wbc_period` (500 Hz) and
/// its torques are held until the next WBC cycle; the MPC starts every `mpc_period` (100 Hz) from the state of
/// that tick, and its result reaches the WBC after the delay of the `LatencyModel` (at the first tick at or
/// after it). The MPC runs on one thread, as the paper's controller did: while a solve is in flight no other
/// starts, so a solve longer than its 10 ms slot delays the next one, which starts on the tick its
/// predecessor's result arrives. The fall rule is polled every 0.5 s of simulated time.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <vector>

#include "legqp/locomotion/controller.hpp"
#include "legqp/locomotion/fall_rule.hpp"
#include "legqp/locomotion/scenario.hpp"
#include "legqp/sim/go2_plant.hpp"
#include "legqp/sim/latency.hpp"

namespace legqp::sim {

/// \brief One MPC cycle of a run, as the log keeps it.
struct MpcCycleRecord {
  double t = 0.0;                                 ///< simulated time of the state it was solved from
  Vec<kSrbdNx> x0 = Vec<kSrbdNx>::Zero();         ///< measured SRBD state
  BodyCommand command{};
  std::array<bool, kLegs> contact{};              ///< scheduled contact at step 0
  Vec<kSrbdNu> u0 = Vec<kSrbdNu>::Zero();         ///< first forces of this solve (previous plan's when it failed)
  Vec<kSrbdNx> x1 = Vec<kSrbdNx>::Zero();         ///< predicted state one model step ahead (likewise)
  double total_us = 0.0;                          ///< build + condense + solve + expand, wall time
  double qp_us = 0.0;                             ///< the QP solver's share (when the MPC reports it)
  double delay_s = 0.0;                           ///< simulated latency given to it
  double wall_t = 0.0;                            ///< steady-clock time at the end of the solve [s] (power, SFPW)
  int iterations = 0;
  Status status = Status::kNotRun;
  bool accepted = false;
  MpcMode mode = MpcMode::kStand;
};

/// \brief RMS tracking errors of the measured motion against the command, sampled at 100 Hz.
struct TrackingRms {
  double vx = 0.0, vy = 0.0;               ///< hybrid-frame velocity [m/s]
  double wz = 0.0;                         ///< yaw rate [rad/s]
  double z = 0.0;                          ///< base height [m]
  double roll_deg = 0.0, pitch_deg = 0.0;  ///< [deg]
};

/// \brief What a closed-loop run produced.
struct RunOutcome {
  bool fell = false;
  double fall_time = 0.0;
  FallReason fall_reason = FallReason::kNone;
  double sim_s = 0.0;    ///< simulated time covered
  double wall_s = 0.0;   ///< wall time of the run
  int mpc_failures = 0, wbc_failures = 0;
  int mpc_inaccurate = 0, wbc_inaccurate = 0;  ///< applied `kSolvedInaccurate` solves
  std::vector<MpcCycleRecord> mpc;   ///< every MPC cycle
  std::vector<double> wbc_us;        ///< every WBC cycle's build + solve time [us]
  std::vector<int> wbc_iterations;   ///< every WBC cycle's iterations
  std::vector<double> wbc_wall_t;    ///< every WBC cycle's steady-clock end time [s]
  TrackingRms tracking{};
};

/// \brief Options of a run.
struct ClosedLoopOptions {
  LatencyModel latency{};
  FallRule fall{};
  double mpc_period = 0.01;   ///< s
  double wbc_period = 0.002;  ///< s
  /// Called about once per simulated second with (simulated time, wall time so far); may be empty.
  std::function<void(double, double)> progress;
  /// Called after every MPC cycle, outside its timing (recording, say); may be empty.
  std::function<void(const MpcCycleRecord&)> on_mpc_cycle;
  /// Called after every WBC cycle with its simulated time (e.g. to record the WBC's QP).
  std::function<void(double)> on_wbc_cycle;
};

/// The controller's command of a scenario command.
inline BodyCommand body_command(const ScenarioCommand& c) noexcept {
  return BodyCommand{c.vx, c.vy, c.wz, c.z, c.roll, c.pitch};
}

/// Joint angles of a symmetric stand with the feet straight under the thigh joints, the base at height z
/// over the ground (a foot-frame origin `foot_radius` above it): the planar two-link leg of the Go2.
inline Vec<12> stand_pose(double z, double thigh = 0.213, double calf = 0.213, double foot_radius = 0.022) noexcept {
  const double d = std::clamp(z - foot_radius, 0.05, thigh + calf - 1e-3);
  // Law of cosines for the knee, then the thigh angle that puts the foot under the hip.
  const double c_knee = (d * d - thigh * thigh - calf * calf) / (2.0 * thigh * calf);
  const double knee = -std::acos(std::clamp(c_knee, -1.0, 1.0));
  const double hip = std::atan2(calf * std::sin(-knee), thigh + calf * std::cos(knee));
  Vec<12> q;
  for (int leg = 0; leg < 4; ++leg) q.segment<3>(3 * leg) << 0.0, hip, knee;
  return q;
}

/// The controller's measured state from the plant's ground truth.
inline RobotState robot_state(const Go2State& g) noexcept {
  RobotState s;
  s.t = g.t;
  s.p = g.p;
  s.R = g.R;
  s.v_world = g.v_world;
  s.w_world = g.w_world;
  s.qj = g.qj;
  s.qdj = g.qdj;
  s.contact = g.contact;
  return s;
}

/// \brief Runs one scenario on a plant with a controller (both prepared by the caller: the plant loaded, the
/// controller constructed). The plant's mass is scaled by the scenario's `plant_mass_scale` here.
template <class Controller>
RunOutcome run_scenario(Go2Plant& plant, Controller& ctl, const Scenario& sc, const ClosedLoopOptions& opt) {
  using Clock = std::chrono::steady_clock;
  const auto wall0 = Clock::now();
  RunOutcome out;
  const double dt = plant.timestep();
  const long ticks = std::lround(sc.duration() / dt);
  const long mpc_every = std::max(1L, std::lround(opt.mpc_period / dt));
  const long wbc_every = std::max(1L, std::lround(opt.wbc_period / dt));
  const long fall_every = std::max(1L, std::lround(opt.fall.poll_period / dt));
  const long track_every = std::max(1L, std::lround(0.01 / dt));
  out.mpc.reserve(static_cast<std::size_t>(ticks / mpc_every + 2));
  out.wbc_us.reserve(static_cast<std::size_t>(ticks / wbc_every + 2));
  out.wbc_iterations.reserve(out.wbc_us.capacity());
  out.wbc_wall_t.reserve(out.wbc_us.capacity());
  auto steady_now = [] { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); };

  if (sc.plant_mass_scale != 1.0) plant.scale_mass(sc.plant_mass_scale);
  const BodyCommand first = body_command(sc.command_at(0.0));
  const Vec<12> q0 = stand_pose(first.z);
  plant.reset(Vec<3>(0.0, 0.0, plant.standing_height(q0)), q0);
  ctl.set_command(first);
  ctl.reset(robot_state(plant.state()));

  long next_mpc = 0, ready_tick = -1;
  std::size_t next_push = 0;
  double sum[6] = {0, 0, 0, 0, 0, 0};
  long samples = 0;
  for (long n = 0; n < ticks; ++n) {
    const double t = static_cast<double>(n) * dt;
    const Go2State g = plant.state();
    const RobotState s = robot_state(g);
    const BodyCommand cmd = body_command(sc.command_at(t));
    ctl.set_command(cmd);
    while (next_push < sc.pushes.size() && sc.pushes[next_push].t <= t + 0.5 * dt) {
      plant.set_push(sc.pushes[next_push].force, sc.pushes[next_push].t, sc.pushes[next_push].duration);
      ++next_push;
    }
    if (ready_tick >= 0 && n >= ready_tick) {
      ctl.accept_plan();
      ready_tick = -1;
    }
    if (ready_tick < 0 && n >= next_mpc) {
      const MpcCycleReport rep = ctl.solve_mpc(s);
      MpcCycleRecord rec;
      rec.wall_t = steady_now();
      rec.t = t;
      rec.x0 = ctl.mpc_input().x0;
      rec.command = cmd;
      rec.contact = ctl.mpc_input().contact[0];
      rec.u0 = rep.accepted ? ctl.mpc().first_forces() : ctl.active_plan().u[0];
      rec.x1 = rep.accepted ? ctl.mpc().predicted_state(1) : ctl.active_plan().x1;
      rec.total_us = rep.total_us;
      if constexpr (requires { ctl.mpc().solve_us(); }) rec.qp_us = ctl.mpc().solve_us();
      rec.iterations = rep.info.iterations;
      rec.status = rep.info.status;
      rec.accepted = rep.accepted;
      rec.mode = rep.mode;
      rec.delay_s = opt.latency.delay(1e-6 * rep.total_us);
      const long delay_ticks = static_cast<long>(std::ceil(rec.delay_s / dt - 1e-9));
      if (delay_ticks <= 0) {
        ctl.accept_plan();
        next_mpc = n + mpc_every;
      } else {
        ready_tick = n + delay_ticks;
        next_mpc = std::max(n + mpc_every, ready_tick);
      }
      out.mpc.push_back(rec);
      if (opt.on_mpc_cycle) opt.on_mpc_cycle(rec);
    }
    if (n % wbc_every == 0) {
      ctl.wbc_step(s);
      out.wbc_wall_t.push_back(steady_now());
      out.wbc_us.push_back(ctl.last_wbc_us());
      out.wbc_iterations.push_back(ctl.last_wbc_info().iterations);
      if (opt.on_wbc_cycle) opt.on_wbc_cycle(t);
    }
    if (n % track_every == 0) {
      const double yaw = euler_zyx(g.R)[2];
      const double c = std::cos(yaw), sn = std::sin(yaw);
      const Vec<3> rpy = euler_zyx(g.R);
      const double e[6] = {c * g.v_world.x() + sn * g.v_world.y() - cmd.vx,
                           -sn * g.v_world.x() + c * g.v_world.y() - cmd.vy,
                           g.w_world.z() - cmd.wz,
                           g.p.z() - cmd.z,
                           (rpy[0] - cmd.roll) * 180.0 / 3.141592653589793,
                           (rpy[1] - cmd.pitch) * 180.0 / 3.141592653589793};
      for (int i = 0; i < 6; ++i) sum[i] += e[i] * e[i];
      ++samples;
    }
    if (n > 0 && n % fall_every == 0) {
      const FallReason r = opt.fall.check(g.p.z(), g.qj);
      if (r != FallReason::kNone) {
        out.fell = true;
        out.fall_time = t;
        out.fall_reason = r;
        out.sim_s = t;
        break;
      }
    }
    plant.set_joint_torques(ctl.torques());
    plant.step();
    out.sim_s = t + dt;
    if (opt.progress && (n + 1) % 1000 == 0)
      opt.progress(out.sim_s, std::chrono::duration<double>(Clock::now() - wall0).count());
  }
  if (!out.fell) {
    const Go2State g = plant.state();
    const FallReason r = opt.fall.check(g.p.z(), g.qj);
    if (r != FallReason::kNone) {
      out.fell = true;
      out.fall_time = out.sim_s;
      out.fall_reason = r;
    }
  }
  if (samples > 0) {
    const double k = 1.0 / static_cast<double>(samples);
    out.tracking = {std::sqrt(sum[0] * k), std::sqrt(sum[1] * k), std::sqrt(sum[2] * k),
                    std::sqrt(sum[3] * k), std::sqrt(sum[4] * k), std::sqrt(sum[5] * k)};
  }
  out.mpc_failures = ctl.mpc_failures();
  out.wbc_failures = ctl.wbc_failures();
  out.mpc_inaccurate = ctl.mpc_inaccurate();
  out.wbc_inaccurate = ctl.wbc_inaccurate();
  out.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  return out;
}

}  // namespace legqp::sim
