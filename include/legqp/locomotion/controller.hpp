#pragma once
/// \file controller.hpp
/// \brief `LocomotionController<Mpc, Wbc>`: gait sequencer, reference planner, footholds, swing legs, the MPC
/// and the whole-body controller composed at the paper's rates (facts §2-§4, §7).
///
/// A plain class a ROS 2 node can own: measured state in, joint torques out, no threads, no allocation after
/// construction. The caller decides when each part runs (the closed loop in sim/ adds a latency model):
/// - `solve_mpc(state)` every `mpc_period` (100 Hz): contact schedule, reference, footholds, one MPC solve;
///   a successful solve becomes the *pending* plan, a failed one is counted and the previous plan kept;
/// - `accept_plan()` hands the pending plan to the WBC (at once, or after the solve's latency);
/// - `wbc_step(state)` every `wbc_period` (500 Hz): swing-leg trajectories and one WBC solve, always with the
///   latest accepted MPC forces u_0 and prediction x_1; a failed WBC solve gives zero torques (dfki-quad's
///   behaviour) and is counted.
/// `step(state)` does all three on the rates' grid without latency.

#include <array>
#include <cmath>
#include <concepts>
#include <tuple>
#include <utility>

#include "legqp/core/status.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/core/timer.hpp"
#include <Eigen/Cholesky>
#include "legqp/locomotion/foothold.hpp"
#include "legqp/locomotion/gait.hpp"
#include "legqp/locomotion/reference_planner.hpp"
#include "legqp/locomotion/swing_trajectory.hpp"
#include "legqp/mpc/srbd_mpc.hpp"
#include "legqp/wbc/tsid_common.hpp"

namespace legqp {

/// \brief The measured robot state the controller runs on (world frame; the paper's ground truth).
struct RobotState {
  double t = 0.0;                       ///< time [s]
  Vec<3> p = Vec<3>::Zero();            ///< base origin
  Mat<3, 3> R = Mat<3, 3>::Identity();  ///< R_world_base
  Vec<3> v_world = Vec<3>::Zero();      ///< base origin velocity
  Vec<3> w_world = Vec<3>::Zero();      ///< base angular velocity, world axes
  Vec<12> qj = Vec<12>::Zero();         ///< joint angles, FL, FR, RL, RR x (hip, thigh, calf)
  Vec<12> qdj = Vec<12>::Zero();        ///< joint rates
  std::array<bool, kLegs> contact{};    ///< measured foot contact
};

/// \brief An MPC the controller can run: `ConvexMpc<N, Np, Solver>` or anything with its interface.
template <class M>
concept LocomotionMpc = requires(M m, const MpcInput<M::horizon>& in, WarmStart ws, MpcMode mode) {
  { m.solve(in, ws) } -> std::same_as<SolveInfo>;
  { m.first_forces() } -> std::convertible_to<const Vec<kSrbdNu>&>;
  { m.predicted_state(1) } -> std::convertible_to<const Vec<kSrbdNx>&>;
  { m.predicted_forces(0) } -> std::convertible_to<const Vec<kSrbdNu>&>;
  m.builder().set_weights(MpcWeights::for_mode(mode));
};

/// \brief A whole-body controller the controller can run: `ReducedTsid<Solver>`, `FullTsid<Solver>` or alike.
template <class W>
concept LocomotionWbc = requires(W w, const typename W::Input& in, WarmStart ws) {
  typename W::Dyn;
  { w.step(in, ws) } -> std::convertible_to<const typename W::Output&>;
};

/// \brief Rates and options of the controller; defaults are the paper's.
struct LocomotionSettings {
  double mpc_period = 0.01;                ///< MPC re-solved at 100 Hz [s]
  double wbc_period = 0.002;               ///< WBC and swing legs at 500 Hz [s]
  double swing_height = 0.05;              ///< apex of the swing above lift-off [m]
  double max_progress_to_update = 0.5;     ///< swing target updated while progress <= this
  double foot_radius = 0.022;              ///< contact sphere radius: foot-frame height over the ground [m]
  FootholdParams foothold{};
  KeepThresholds keep{};
  /// How an MPC solve starts after a successful one (the first solve is cold).
  WarmStart mpc_warm = WarmStart::kPrimalDual;
  /// Warm-start the WBC QP from the previous cycle's when the contact set is unchanged.
  bool wbc_warm = false;
  /// legqp, not dfki-quad (which uses a_ff = 0): the body task's feed-forward is the single rigid body's
  /// acceleration under the plan's forces u_0, so that the body and force tasks agree on the planned motion and
  /// the PD terms only correct the deviation from it.
  bool body_feedforward = true;
  /// MPC weights of the two modes; the controller switches between them whenever the reference planner changes
  /// the mode. legqp, not dfki-quad: the stand preset tracks commanded roll and pitch with a 0.1 s plan time
  /// constant instead of 0.18 s (`MpcWeights::stand_responsive`); `MpcWeights::stand()` is the authors'.
  MpcWeights stand_weights = MpcWeights::stand_responsive();
  MpcWeights move_weights = MpcWeights::move();
};

/// \brief What one MPC cycle did.
struct MpcCycleReport {
  SolveInfo info;            ///< the solver's report
  double total_us = 0.0;     ///< wall time of the MPC call (build + condense + solve + expand)
  bool accepted = false;     ///< solved and finite: it became the pending plan
  MpcMode mode = MpcMode::kStand;
};

/// \brief The composed locomotion controller (see the file comment).
/// \tparam Mpc e.g. `ConvexMpc<10, 10, RiccatiIpm>`, \tparam Wbc e.g. `ReducedTsid<GoldfarbIdnani>`.
template <LocomotionMpc Mpc, LocomotionWbc Wbc>
class LocomotionController {
 public:
  static constexpr int N = Mpc::horizon;
  using Dyn = typename Wbc::Dyn;
  using WbcIn = typename Wbc::Input;
  static_assert(Dyn::kNf == kLegs && Dyn::kNj == 12, "LocomotionController: a quadruped with 3 joints per leg");

  /// The plan the WBC follows: the first forces, the one-step prediction and the contact plan of a solve.
  struct Plan {
    bool valid = false;
    double t = 0.0;                                   ///< time of the state it was solved from
    Vec<kSrbdNx> x1 = Vec<kSrbdNx>::Zero();           ///< predicted state one model step ahead
    std::array<Vec<kSrbdNu>, N> u{};                  ///< forces of every step
    std::array<std::array<bool, kLegs>, N> contact{};  ///< contact plan of every step
  };

  /// Default-constructs the MPC and the WBC (their default model, weights and solver settings).
  explicit LocomotionController(const Gait& gait, const LocomotionSettings& settings = {})
    requires(std::default_initializable<Mpc> && std::default_initializable<Wbc>)
      : LocomotionController(std::tuple<>{}, std::tuple<>{}, gait, settings) {}

  /// Constructs the MPC from `mpc_args` and the WBC from `wbc_args` in place (neither needs to be movable):
  /// `LocomotionController<M, W> c(std::forward_as_tuple(params, weights, settings), std::tuple<>{}, gait);`
  template <class... MpcArgs, class... WbcArgs>
  LocomotionController(std::tuple<MpcArgs...> mpc_args, std::tuple<WbcArgs...> wbc_args, const Gait& gait,
                       const LocomotionSettings& settings = {})
      : mpc_(std::make_from_tuple<Mpc>(std::move(mpc_args))),
        wbc_(std::make_from_tuple<Wbc>(std::move(wbc_args))),
        settings_(settings),
        schedule_(gait, mpc_dt()),
        planner_(mpc_dt(), settings.keep) {
    set_gait(gait, 0.0);
  }

  /// Sets the gait; its phase is 0 at time t0.
  void set_gait(const Gait& gait, double t0) noexcept {
    schedule_ = GaitSchedule(gait, mpc_dt(), t0);
  }
  /// Sets the command (held until changed).
  void set_command(const BodyCommand& cmd) noexcept { cmd_ = cmd; }
  [[nodiscard]] const BodyCommand& command() const noexcept { return cmd_; }

  /// Starts at a measured state: feet, filters and the hold plan (the current pose, the weight shared by the
  /// stance feet) that the WBC follows until the first MPC plan is accepted.
  void reset(const RobotState& s) noexcept {
    schedule_.set_time(s.t);
    planner_.reset();
    v_filter_.reset();
    yaw_ = euler_zyx(s.R)[2];
    kinematics(s);
    for (int i = 0; i < kLegs; ++i) {
      const std::size_t l = static_cast<std::size_t>(i);
      liftoff_[l] = foot_[l];
      stance_z_[l] = foot_[l].z();
      next_foothold_[l] = foot_[l];
      was_stance_[l] = schedule_.in_stance(i, 0);
      swing_[l].p0 = swing_[l].pf = foot_[l];
    }
    active_ = Plan{};
    active_.valid = true;
    active_.t = s.t;
    active_.x1 = srbd_state(s);
    int n_stance = 0;
    for (int i = 0; i < kLegs; ++i) n_stance += schedule_.in_stance(i, 0) ? 1 : 0;
    const double fz = n_stance > 0 ? model_.mass * model_.gravity / n_stance : 0.0;
    for (int k = 0; k < N; ++k)
      for (int i = 0; i < kLegs; ++i) {
        const bool c = schedule_.in_stance(i, 0);
        active_.contact[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)] = c;
        active_.u[static_cast<std::size_t>(k)].template segment<3>(3 * i) << 0.0, 0.0, c ? fz : 0.0;
      }
    pending_ = active_;
    have_solution_ = false;
    last_wbc_contact_ = {};
    mpc_failures_ = wbc_failures_ = 0;
    mpc_inaccurate_ = wbc_inaccurate_ = 0;
    next_mpc_t_ = next_wbc_t_ = s.t;
    tau_.setZero();
  }

  /// One MPC cycle at the measured state (see the file comment).
  MpcCycleReport solve_mpc(const RobotState& s) noexcept {
    Stopwatch clock;
    MpcCycleReport rep;
    schedule_.set_time(s.t);
    schedule_.update_contacts(s.contact);
    kinematics(s);
    track_stance_feet();
    v_filter_.push(s.v_world);
    Vec<kSrbdNx> x0 = srbd_state(s);
    const double ground = ground_height();
    planner_.plan(x0, cmd_, ground, schedule_.gait().is_stand(), ref_, feet_heading());
    if (ref_.mode != mode_ || !mode_set_) {
      mpc_.builder().set_weights(ref_.mode == MpcMode::kStand ? settings_.stand_weights : settings_.move_weights);
      mode_ = ref_.mode;
      mode_set_ = true;
    }
    rep.mode = mode_;
    plan_contacts_and_footholds(x0[srbd_index::kPos + 2] - ground);
    in_.x0 = x0;
    in_.xref = ref_.xref;
    in_.yaw = x0[srbd_index::kYaw];
    rep.info = mpc_.solve(in_, have_solution_ ? settings_.mpc_warm : WarmStart::kNone);
    rep.total_us = 1e6 * clock.elapsed();
    // A point that met the solver's own test but not the KKT contract is applied (as OSQP users apply
    // solved_inaccurate) and counted.
    rep.accepted = rep.info.usable() && mpc_.first_forces().allFinite() && mpc_.predicted_state(1).allFinite();
    if (rep.accepted && !rep.info.ok()) ++mpc_inaccurate_;
    if (rep.accepted) {
      have_solution_ = true;
      pending_.valid = true;
      pending_.t = s.t;
      pending_.x1 = mpc_.predicted_state(1);
      for (int k = 0; k < N; ++k) pending_.u[static_cast<std::size_t>(k)] = mpc_.predicted_forces(k);
      pending_.contact = in_.contact;
    } else {
      ++mpc_failures_;
      // The next solve starts cold: the failed iterate is no starting point.
      have_solution_ = false;
    }
    return rep;
  }

  /// The WBC follows the latest successful MPC plan from now on.
  void accept_plan() noexcept { active_ = pending_; }

  /// One WBC cycle (swing legs + whole-body QP) at the measured state; returns the joint torques.
  const Vec<12>& wbc_step(const RobotState& s) noexcept {
    schedule_.set_time(s.t);
    schedule_.update_contacts(s.contact);
    kinematics(s);
    std::array<bool, kLegs> stance{};
    for (int i = 0; i < kLegs; ++i) stance[static_cast<std::size_t>(i)] = schedule_.in_stance(i, 0);
    update_swings(stance);
    fill_wbc_input(s, stance);
    const bool same_contacts = stance == last_wbc_contact_;
    const auto& out = wbc_.step(wbc_in_, settings_.wbc_warm && same_contacts && wbc_ok_ ? WarmStart::kPrimalDual
                                                                                       : WarmStart::kNone);
    last_wbc_contact_ = stance;
    wbc_ok_ = out.info.usable() && out.tau.allFinite();
    if (wbc_ok_ && !out.ok()) ++wbc_inaccurate_;
    if (wbc_ok_) {
      tau_ = out.tau;
    } else {
      ++wbc_failures_;
      tau_.setZero();
    }
    last_wbc_info_ = out.info;
    last_wbc_us_ = 1e6 * (out.build_time_s + out.solve_time_s);
    return tau_;
  }

  /// The rates without latency: an MPC cycle (accepted at once) every mpc_period, a WBC cycle every
  /// wbc_period, the last torques held in between. Call at least every wbc_period.
  const Vec<12>& step(const RobotState& s) noexcept {
    constexpr double kEps = 1e-9;
    if (s.t + kEps >= next_mpc_t_) {
      solve_mpc(s);
      accept_plan();
      next_mpc_t_ += settings_.mpc_period;
    }
    if (s.t + kEps >= next_wbc_t_) {
      wbc_step(s);
      next_wbc_t_ += settings_.wbc_period;
    }
    return tau_;
  }

  [[nodiscard]] const Vec<12>& torques() const noexcept { return tau_; }
  [[nodiscard]] int mpc_failures() const noexcept { return mpc_failures_; }
  [[nodiscard]] int wbc_failures() const noexcept { return wbc_failures_; }
  /// Applied solves whose KKT residual missed the solver's contract tolerance (`kSolvedInaccurate`).
  [[nodiscard]] int mpc_inaccurate() const noexcept { return mpc_inaccurate_; }
  [[nodiscard]] int wbc_inaccurate() const noexcept { return wbc_inaccurate_; }
  [[nodiscard]] const SolveInfo& last_wbc_info() const noexcept { return last_wbc_info_; }
  /// Build + solve time of the last WBC cycle [us].
  [[nodiscard]] double last_wbc_us() const noexcept { return last_wbc_us_; }
  [[nodiscard]] const Plan& active_plan() const noexcept { return active_; }
  [[nodiscard]] const MpcInput<N>& mpc_input() const noexcept { return in_; }
  [[nodiscard]] const GaitSchedule& schedule() const noexcept { return schedule_; }
  [[nodiscard]] const LocomotionSettings& settings() const noexcept { return settings_; }
  [[nodiscard]] Mpc& mpc() noexcept { return mpc_; }
  [[nodiscard]] Wbc& wbc() noexcept { return wbc_; }
  [[nodiscard]] static constexpr double mpc_dt() noexcept { return 0.05; }
  /// The single rigid body the hold plan and the body feed-forward use (set it to the MPC's model).
  void set_model(const SrbdParams& p) noexcept { model_ = p; }

 private:
  void kinematics(const RobotState& s) noexcept {
    typename Dyn::VecV nu;
    nu << s.R.transpose() * s.v_world, s.R.transpose() * s.w_world, s.qdj;
    kin_.update(s.p, s.R, s.qj, nu);
    for (int i = 0; i < kLegs; ++i) foot_[static_cast<std::size_t>(i)] = kin_.foot_position(i);
  }

  /// The SRBD state of a measurement, with the yaw kept continuous across +-pi.
  Vec<kSrbdNx> srbd_state(const RobotState& s) noexcept {
    const Vec<3> rpy = euler_zyx(s.R);
    yaw_ = unwrap_near(rpy[2], yaw_);
    Vec<kSrbdNx> x;
    x << rpy[0], rpy[1], yaw_, s.p, s.w_world, s.v_world, 9.8067;
    return x;
  }

  /// Feet in their scheduled stance give the lift-off point and the stance height.
  void track_stance_feet() noexcept {
    for (int i = 0; i < kLegs; ++i)
      if (schedule_.in_stance(i, 0)) {
        const std::size_t l = static_cast<std::size_t>(i);
        liftoff_[l] = foot_[l];
        stance_z_[l] = foot_[l].z();
      }
  }

  /// Heading of the support polygon: from the rear feet's midpoint to the front feet's, near the body yaw.
  [[nodiscard]] double feet_heading() const noexcept {
    const Vec<3> d = 0.5 * (foot_[0] + foot_[1]) - 0.5 * (foot_[2] + foot_[3]);
    return unwrap_near(std::atan2(d.y(), d.x()), yaw_);
  }

  /// Ground under the robot: the lowest last-stance contact point (foot-frame height less the radius).
  [[nodiscard]] double ground_height() const noexcept {
    double g = stance_z_[0];
    for (int i = 1; i < kLegs; ++i) g = std::min(g, stance_z_[static_cast<std::size_t>(i)]);
    return g - settings_.foot_radius;
  }

  /// Contact plan and foot positions of every step: the current stance keeps the measured foot, each future
  /// stance gets the Raibert foothold of its first step.
  void plan_contacts_and_footholds(double base_height) noexcept {
    const Vec<3> v_bar = v_filter_.mean();
    const Vec<3> w_cmd(0.0, 0.0, cmd_.wz);
    for (int i = 0; i < kLegs; ++i) {
      const std::size_t l = static_cast<std::size_t>(i);
      Vec<3> p = foot_[l];
      bool found_next = false;
      bool prev = schedule_.in_stance(i, 0);
      for (int k = 0; k < N; ++k) {
        const bool c = schedule_.in_stance(i, k);
        if (c && !prev) {  // a touchdown at step k
          p = foothold(i, k, v_bar, w_cmd, base_height);
          if (!found_next) {
            next_foothold_[l] = p;
            found_next = true;
          }
        }
        in_.contact[static_cast<std::size_t>(k)][l] = c;
        in_.p_foot[static_cast<std::size_t>(k)][l] = p;
        prev = c;
      }
      // No touchdown inside the horizon: aim at the horizon's end.
      if (!found_next && !schedule_.gait().is_stand()) next_foothold_[l] = foothold(i, N, v_bar, w_cmd, base_height);
    }
  }

  [[nodiscard]] Vec<3> foothold(int leg, int k, const Vec<3>& v_bar, const Vec<3>& w_cmd,
                                double base_height) const noexcept {
    const std::size_t kk = static_cast<std::size_t>(k);
    FootholdQuery q;
    q.leg = leg;
    q.p_ref = ref_.p_free[kk];
    q.yaw_ref = ref_.yaw_free[kk];
    q.v_filtered = v_bar;
    q.v_cmd = ref_.xref[kk].template segment<3>(srbd_index::kVel);
    if (k == 0) q.v_cmd = ref_.xref[1].template segment<3>(srbd_index::kVel);
    q.w_cmd = w_cmd;
    q.stance_time = schedule_.gait().stance_time();
    q.base_height = base_height;
    q.ground_z = stance_z_[static_cast<std::size_t>(leg)];
    return raibert_foothold(settings_.foothold, q);
  }

  /// Swing bookkeeping at the WBC rate: lift-off starts a trajectory, its target follows the newest foothold
  /// until `max_progress_to_update`.
  void update_swings(const std::array<bool, kLegs>& stance) noexcept {
    for (int i = 0; i < kLegs; ++i) {
      const std::size_t l = static_cast<std::size_t>(i);
      if (stance[l]) {
        liftoff_[l] = foot_[l];
        stance_z_[l] = foot_[l].z();
      } else {
        if (was_stance_[l]) {
          swing_[l].p0 = liftoff_[l];
          swing_[l].duration = schedule_.gait().swing_time();
          swing_[l].height = settings_.swing_height;
          swing_[l].pf = next_foothold_[l];
        } else if (schedule_.swing_progress(i) <= settings_.max_progress_to_update) {
          swing_[l].pf = next_foothold_[l];
        }
      }
      was_stance_[l] = stance[l];
    }
  }

  void fill_wbc_input(const RobotState& s, const std::array<bool, kLegs>& stance) noexcept {
    namespace si = srbd_index;
    WbcIn& w = wbc_in_;
    w.p = s.p;
    w.R = s.R;
    w.qj = s.qj;
    w.nu << s.R.transpose() * s.v_world, s.R.transpose() * s.w_world, s.qdj;
    const Vec<kSrbdNx>& x1 = active_.x1;
    w.p_ref = x1.template segment<3>(si::kPos);
    w.R_ref = rotation_zyx(x1[si::kRoll], x1[si::kPitch], x1[si::kYaw]);
    w.v_ref = x1.template segment<3>(si::kVel);
    w.w_ref = x1.template segment<3>(si::kOmega);
    w.a_ff.setZero();
    if (settings_.body_feedforward) w.a_ff = planned_acceleration(s);
    for (int i = 0; i < kLegs; ++i) {
      const std::size_t l = static_cast<std::size_t>(i);
      w.contact[l] = stance[l];
      // Force reference: u_0 where the plan has the foot down at step 0, else the plan's first stance step
      // (a touchdown between two MPC cycles, or early contact).
      Vec<3> f = Vec<3>::Zero();
      if (stance[l]) {
        for (int k = 0; k < N; ++k)
          if (active_.contact[static_cast<std::size_t>(k)][l]) {
            f = active_.u[static_cast<std::size_t>(k)].template segment<3>(3 * i);
            break;
          }
      }
      w.f_ref.template segment<3>(3 * i) = f;
      if (!stance[l]) {
        const FootMotion m = swing_[l].at(schedule_.swing_progress(i));
        w.foot_p_ref[l] = m.p;
        w.foot_v_ref[l] = m.v;
        w.foot_a_ref[l] = m.a;
      } else {
        w.foot_p_ref[l] = foot_[l];
        w.foot_v_ref[l].setZero();
        w.foot_a_ref[l].setZero();
      }
    }
  }

  /// World [linear; angular] acceleration of the base under the active plan's u_0 (SRBD: forces at the feet,
  /// gravity, the composite inertia at the current yaw about the CoM).
  [[nodiscard]] Vec<6> planned_acceleration(const RobotState& s) const noexcept {
    Vec<3> f_sum = Vec<3>::Zero(), tau = Vec<3>::Zero();
    const Vec<3> com = s.p + s.R * model_.offset();
    for (int i = 0; i < kLegs; ++i) {
      const std::size_t l = static_cast<std::size_t>(i);
      if (!active_.contact[0][l]) continue;
      const Vec<3> f = active_.u[0].template segment<3>(3 * i);
      f_sum += f;
      tau += (foot_[l] - com).cross(f);
    }
    const Mat<3, 3> I_w = s.R * model_.inertia() * s.R.transpose();
    Vec<6> a;
    a << f_sum / model_.mass - Vec<3>(0.0, 0.0, model_.gravity), I_w.ldlt().solve(tau);
    return a;
  }

  Mpc mpc_;
  Wbc wbc_;
  SrbdParams model_{};
  LocomotionSettings settings_;
  GaitSchedule schedule_;
  ReferencePlanner<N> planner_;
  ReferenceTrajectory<N> ref_{};
  MpcInput<N> in_{};
  WbcIn wbc_in_{};
  Dyn kin_{};
  BodyCommand cmd_{};
  MovingAverage3<20> v_filter_{};
  std::array<Vec<3>, kLegs> foot_{}, liftoff_{}, next_foothold_{};
  std::array<double, kLegs> stance_z_{};
  std::array<bool, kLegs> was_stance_{}, last_wbc_contact_{};
  std::array<SwingTrajectory, kLegs> swing_{};
  Plan active_{}, pending_{};
  MpcMode mode_ = MpcMode::kStand;
  bool mode_set_ = false, have_solution_ = false, wbc_ok_ = false;
  double yaw_ = 0.0;
  double next_mpc_t_ = 0.0, next_wbc_t_ = 0.0;
  int mpc_failures_ = 0, wbc_failures_ = 0;
  int mpc_inaccurate_ = 0, wbc_inaccurate_ = 0;
  SolveInfo last_wbc_info_{};
  double last_wbc_us_ = 0.0;
  Vec<12> tau_ = Vec<12>::Zero();
};

}  // namespace legqp
