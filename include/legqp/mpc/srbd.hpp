#pragma once
/// \file srbd.hpp
/// \brief The single-rigid-body model of the MPC: parameters, weights and the small rotations it needs.
///
/// Defaults are the Go2 values of the paper authors' controller (dfki-quad, see
/// `../shared/reference/dfki-quad-facts.md` section 1), with two documented fixes (docs/mpc.md):
/// the world inertia is rotated as Rz I_B Rz^T, and the CoM offset from the base origin is used.

#include <Eigen/Core>
#include <array>
#include <cmath>

#include "legqp/core/storage.hpp"
#include "legqp/robot/spatial.hpp"  // skew()

namespace legqp {

/// Number of SRBD states: [roll, pitch, yaw, p (3), omega world (3), v world (3), g].
inline constexpr int kSrbdNx = 13;
/// Number of inputs: world-frame ground reaction forces f_FL, f_FR, f_RL, f_RR (x, y, z each).
inline constexpr int kSrbdNu = 12;
/// Number of legs.
inline constexpr int kSrbdLegs = 4;
/// Friction-pyramid rows per stage (4 per leg).
inline constexpr int kSrbdNg = 16;

/// \brief Indices of the SRBD state vector.
namespace srbd_index {
inline constexpr int kRoll = 0, kPitch = 1, kYaw = 2;
inline constexpr int kPos = 3;    ///< p_x, p_y, p_z (base origin, world)
inline constexpr int kOmega = 6;  ///< angular velocity, world frame
inline constexpr int kVel = 9;    ///< linear velocity, world frame
inline constexpr int kGravity = 12;
}  // namespace srbd_index

/// \brief Physical parameters of the single rigid body and its contact-force limits.
///
/// A literal type: `constexpr SrbdParams p{};` gives the Go2 defaults.
struct SrbdParams {
  double mass = 15.019;  ///< kg; total Go2 mass (URDF without rotor links), as the authors
  /// Composite (whole-body) inertia about the CoM in base axes, row-major, kg m^2 (authors' Go2 value).
  std::array<double, 9> inertia_body = {0.202755,   0.00012166, -0.0143742,  //
                                        0.00012166, 0.490926,   -3.12e-5,    //
                                        -0.0143742, -3.12e-5,   0.52697};
  /// Whole-robot CoM relative to the base origin in base axes, m, at the home stand pose of the 15.019 kg model
  /// (params.md §2, the same model as `mass` and `inertia_body`). The authors set it to 0 (a TODO in their
  /// code); legqp uses it in the lever arms (fix 2 in docs/mpc.md).
  std::array<double, 3> com_offset = {-0.00181, 0.0, -0.01884};
  double mu = 0.6;         ///< friction coefficient of the pyramid (authors' Go2 simulation value)
  double f_min = 0.0;      ///< N; lower bound on f_z of a stance foot (0 in simulation, 5 on the real robot)
  double f_max = 400.0;    ///< N; f_x, f_y in [-f_max, f_max] and f_z <= f_max for a stance foot
  double dt = 0.05;        ///< s; model step of the forward-Euler discretisation
  double gravity = 9.8067; ///< m/s^2; value of the gravity state x[12] (the authors' MPC constant)

  /// Body inertia as an Eigen matrix.
  [[nodiscard]] Mat<3, 3> inertia() const noexcept {
    Mat<3, 3> I;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) I(r, c) = inertia_body[static_cast<std::size_t>(3 * r + c)];
    return I;
  }
  /// CoM offset as an Eigen vector.
  [[nodiscard]] Vec<3> offset() const noexcept { return Vec<3>(com_offset[0], com_offset[1], com_offset[2]); }
};

/// \brief Which weight preset the gait asks for (the authors switch on `GaitSequence::sequence_mode`).
enum class MpcMode : unsigned char {
  kStand,  ///< KEEP: no velocity command (also trotting in place)
  kMove,   ///< MOVE: a velocity or yaw-rate command
};

/// \brief Diagonal MPC weights: Q = diag(w, w_gravity), R = alpha I.
///
/// Order of `w`: roll, pitch, yaw, x, y, z, omega_x, omega_y, omega_z, v_x, v_y, v_z.
struct MpcWeights {
  std::array<double, 12> w{};
  double w_gravity = 0.0;  ///< weight of the gravity state (0: it is a constant)
  double alpha = 1e-5;     ///< input weight, R = alpha I (authors' `mpc_alpha`)

  /// Authors' Go2 stand weights (mode KEEP).
  static constexpr MpcWeights stand() noexcept {
    return MpcWeights{{30, 30, 30, 30, 30, 30, 1, 1, 1, 1, 1, 1}, 0.0, 1e-5};
  }
  /// legqp's stand weights (the locomotion controller's default): the authors' stand preset with the roll- and
  /// pitch-rate weights 30 (0.1 s)^2 = 0.3 instead of 1. The rate weights pull towards a zero rate while the
  /// angle weights pull towards the commanded angle, so their ratio sets the plan's time constant for an
  /// attitude change: sqrt(1/30) = 0.18 s with the authors' values, 0.1 s here.
  static constexpr MpcWeights stand_responsive() noexcept {
    return MpcWeights{{30, 30, 30, 30, 30, 30, 0.3, 0.3, 1, 1, 1, 1}, 0.0, 1e-5};
  }
  /// Authors' Go2 move weights (mode MOVE).
  static constexpr MpcWeights move() noexcept {
    return MpcWeights{{20, 200, 50, 1e-4, 1e-4, 100, 0.2, 0.2, 0.8, 20, 20, 0.3}, 0.0, 1e-5};
  }
  /// The preset of a mode.
  static constexpr MpcWeights for_mode(MpcMode m) noexcept { return m == MpcMode::kStand ? stand() : move(); }
};

/// Rotation about the world z axis by `yaw` (maps yaw-frame vectors to world).
inline Mat<3, 3> rot_z(double yaw) noexcept {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Mat<3, 3> R;
  R << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return R;
}

/// \brief World-frame inertia of a body inertia `I_B` at heading `yaw`: Rz(yaw) I_B Rz(yaw)^T.
///
/// The authors compute Rz^T I_B Rz, which flips the sign of the yaw-dependent xy coupling (fix 1 in docs/mpc.md).
inline Mat<3, 3> world_inertia(const Mat<3, 3>& I_B, double yaw) noexcept {
  const Mat<3, 3> R = rot_z(yaw);
  return R * I_B * R.transpose();
}

}  // namespace legqp
