#pragma once
/// \file go2.hpp
/// \brief The Unitree Go2 as compile-time constants, copied from ../shared/models/go2/go2.urdf (unitree_ros
/// go2_description, BSD-3-Clause, Unitree Robotics). `tests/robot/test_go2_urdf.cpp` parses the URDF and checks
/// every number here against it.
///
/// All 31 links with mass are listed: base, the two head links, and per leg hip, thigh, calf, foot and the three
/// fixed rotor links. The fixed links merge into their parents, which leaves 13 moving bodies (base + 12).
/// The frame-only links (imu, radar, front_camera) have zero mass and are left out.
/// Joint order: FL, FR, RL, RR, each (hip, thigh, calf), as in the URDF, DART and MuJoCo (not the SDK's).

#include <array>
#include <string_view>

#include "legqp/robot/model.hpp"

namespace legqp {

/// \brief Unitree Go2 description (the `D` of model.hpp), 16.087 kg with the rotor links.
struct Go2 {
  static constexpr std::string_view kRootLink = "base";
  static constexpr std::array<std::string_view, 4> kFeet = {"FL_foot", "FR_foot", "RL_foot", "RR_foot"};
  /// Foot collision sphere radius. The model's contact point is the foot frame origin (as in DART's reference and
  /// dfki-quad); the sphere's centre is 2 mm behind it, at (-0.002, 0, 0) in the foot frame.
  static constexpr double kFootRadius = 0.022;

  static constexpr std::array<UrdfInertial, 31> kLinks = {
      UrdfInertial{"base", 6.921, {0.021112, 0, -0.005366}, {0.02448, 0.00012166, 0.0014849, 0.098077, -3.12E-05, 0.107}},
      UrdfInertial{"Head_upper", 0.001, {0, 0, 0}, {9.6e-06, 0, 0, 9.6e-06, 0, 9.6e-06}},
      UrdfInertial{"Head_lower", 0.001, {0, 0, 0}, {9.6e-06, 0, 0, 9.6e-06, 0, 9.6e-06}},
      UrdfInertial{"FL_hip", 0.678, {-0.0054, 0.00194, -0.000105}, {0.00048, -3.01E-06, 1.11E-06, 0.000884, -1.42E-06, 0.000596}},
      UrdfInertial{"FL_hip_rotor", 0.089, {0.0, 0.0, 0.0}, {0.000111842, 0.0, 0.0, 0.000059647, 0.0, 0.000059647}},
      UrdfInertial{"FL_thigh", 1.152, {-0.00374, -0.0223, -0.0327}, {0.00584, 8.72E-05, -0.000289, 0.0058, 0.000808, 0.00103}},
      UrdfInertial{"FL_thigh_rotor", 0.089, {0.0, 0.0, 0.0}, {0.000059647, 0.0, 0.0, 0.000111842, 0.0, 0.000059647}},
      UrdfInertial{"FL_calf", 0.154, {0.00548, -0.000975, -0.115}, {0.00108, 3.4E-07, 1.72E-05, 0.0011, 8.28E-06, 3.29E-05}},
      UrdfInertial{"FL_calf_rotor", 0.089, {0.0, 0.0, 0.0}, {0.000059647, 0.0, 0.0, 0.000111842, 0.0, 0.000059647}},
      UrdfInertial{"FL_foot", 0.04, {0, 0, 0}, {9.6e-06, 0, 0, 9.6e-06, 0, 9.6e-06}},
      UrdfInertial{"FR_hip", 0.678, {-0.0054, -0.00194, -0.000105}, {0.00048, 3.01E-06, 1.11E-06, 0.000884, 1.42E-06, 0.000596}},
      UrdfInertial{"FR_hip_rotor", 0.089, {0.0, 0.0, 0.0}, {0.000111842, 0.0, 0.0, 0.000059647, 0.0, 0.000059647}},
      UrdfInertial{"FR_thigh", 1.152, {-0.00374, 0.0223, -0.0327}, {0.00584, -8.72E-05, -0.000289, 0.0058, -0.000808, 0.00103}},
      UrdfInertial{"FR_thigh_rotor", 0.089, {0.0, 0.0, 0.0}, {0.000059647, 0.0, 0.0, 0.000111842, 0.0, 0.000059647}},
      UrdfInertial{"FR_calf", 0.154, {0.00548, 0.000975, -0.115}, {0.00108, -3.4E-07, 1.72E-05, 0.0011, -8.28E-06, 3.29E-05}},
      UrdfInertial{"FR_calf_rotor", 0.089, {0.0, 0.0, 0.0}, {0.000059647, 0.0, 0.0, 0.000111842, 0.0, 0.000059647}},
      UrdfInertial{"FR_foot", 0.04, {0, 0, 0}, {9.6e-06, 0, 0, 9.6e-06, 0, 9.6e-06}},
      UrdfInertial{"RL_hip", 0.678, {0.0054, 0.00194, -0.000105}, {0.00048, 3.01E-06, -1.11E-06, 0.000884, -1.42E-06, 0.000596}},
      UrdfInertial{"RL_hip_rotor", 0.089, {0.0, 0.0, 0.0}, {0.000111842, 0.0, 0.0, 0.000059647, 0.0, 0.000059647}},
      UrdfInertial{"RL_thigh", 1.152, {-0.00374, -0.0223, -0.0327}, {0.00584, 8.72E-05, -0.000289, 0.0058, 0.000808, 0.00103}},
      UrdfInertial{"RL_thigh_rotor", 0.089, {0.0, 0.0, 0.0}, {0.000059647, 0.0, 0.0, 0.000111842, 0.0, 0.000059647}},
      UrdfInertial{"RL_calf", 0.154, {0.00548, -0.000975, -0.115}, {0.00108, 3.4E-07, 1.72E-05, 0.0011, 8.28E-06, 3.29E-05}},
      UrdfInertial{"RL_calf_rotor", 0.089, {0.0, 0.0, 0.0}, {0.000059647, 0.0, 0.0, 0.000111842, 0.0, 0.000059647}},
      UrdfInertial{"RL_foot", 0.04, {0, 0, 0}, {9.6e-06, 0, 0, 9.6e-06, 0, 9.6e-06}},
      UrdfInertial{"RR_hip", 0.678, {0.0054, -0.00194, -0.000105}, {0.00048, -3.01E-06, -1.11E-06, 0.000884, 1.42E-06, 0.000596}},
      UrdfInertial{"RR_hip_rotor", 0.089, {0.0, 0.0, 0.0}, {0.000111842, 0.0, 0.0, 0.000059647, 0.0, 0.000059647}},
      UrdfInertial{"RR_thigh", 1.152, {-0.00374, 0.0223, -0.0327}, {0.00584, -8.72E-05, -0.000289, 0.0058, -0.000808, 0.00103}},
      UrdfInertial{"RR_thigh_rotor", 0.089, {0.0, 0.0, 0.0}, {0.000059647, 0.0, 0.0, 0.000111842, 0.0, 0.000059647}},
      UrdfInertial{"RR_calf", 0.154, {0.00548, 0.000975, -0.115}, {0.00108, -3.4E-07, 1.72E-05, 0.0011, -8.28E-06, 3.29E-05}},
      UrdfInertial{"RR_calf_rotor", 0.089, {0.0, 0.0, 0.0}, {0.000059647, 0.0, 0.0, 0.000111842, 0.0, 0.000059647}},
      UrdfInertial{"RR_foot", 0.04, {0, 0, 0}, {9.6e-06, 0, 0, 9.6e-06, 0, 9.6e-06}},
  };

  /// Joints leading to massive links; limits are (lower, upper, effort, velocity).
  static constexpr std::array<UrdfJoint, 30> kJoints = {
      UrdfJoint{"Head_upper_joint", "base", "Head_upper", UrdfJointType::kFixed, {0.285, 0, 0.01}, {0, 0, 0}, {0, 0, 0}},
      UrdfJoint{"Head_lower_joint", "Head_upper", "Head_lower", UrdfJointType::kFixed, {0.008, 0, -0.07}, {0, 0, 0}, {0, 0, 0}},
      UrdfJoint{"FL_hip_joint", "base", "FL_hip", UrdfJointType::kRevolute, {0.1934, 0.0465, 0}, {0, 0, 0}, {1, 0, 0}, -1.0472, 1.0472, 23.7, 30.1},
      UrdfJoint{"FL_hip_rotor_joint", "base", "FL_hip_rotor", UrdfJointType::kFixed, {0.11215, 0.04675, 0}, {0, 0, 0}, {0, 0, 0}},
      UrdfJoint{"FL_thigh_joint", "FL_hip", "FL_thigh", UrdfJointType::kRevolute, {0, 0.0955, 0}, {0, 0, 0}, {0, 1, 0}, -1.5708, 3.4907, 23.7, 30.1},
      UrdfJoint{"FL_thigh_rotor_joint", "FL_hip", "FL_thigh_rotor", UrdfJointType::kFixed, {0, -0.00015, 0}, {0, 0, 0}, {0, 0, 0}},
      UrdfJoint{"FL_calf_joint", "FL_thigh", "FL_calf", UrdfJointType::kRevolute, {0, 0, -0.213}, {0, 0, 0}, {0, 1, 0}, -2.7227, -0.83776, 45.43, 15.70},
      UrdfJoint{"FL_calf_rotor_joint", "FL_thigh", "FL_calf_rotor", UrdfJointType::kFixed, {0, -0.03235, 0}, {0, 0, 0}, {0, 0, 0}},
      UrdfJoint{"FL_foot_joint", "FL_calf", "FL_foot", UrdfJointType::kFixed, {0, 0, -0.213}, {0, 0, 0}, {0, 0, 0}},
      UrdfJoint{"FR_hip_joint", "base", "FR_hip", UrdfJointType::kRevolute, {0.1934, -0.0465, 0}, {0, 0, 0}, {1, 0, 0}, -1.0472, 1.0472, 23.7, 30.1},
      UrdfJoint{"FR_hip_rotor_joint", "base", "FR_hip_rotor", UrdfJointType::kFixed, {0.11215, -0.04675, 0}, {0, 0, 0}, {0, 0, 0}},
      UrdfJoint{"FR_thigh_joint", "FR_hip", "FR_thigh", UrdfJointType::kRevolute, {0, -0.0955, 0}, {0, 0, 0}, {0, 1, 0}, -1.5708, 3.4907, 23.7, 30.1},
      UrdfJoint{"FR_thigh_rotor_joint", "FR_hip", "FR_thigh_rotor", UrdfJointType::kFixed, {0, 0.00015, 0}, {0, 0, 0}, {0, 0, 0}},
      UrdfJoint{"FR_calf_joint", "FR_thigh", "FR_calf", UrdfJointType::kRevolute, {0, 0, -0.213}, {0, 0, 0}, {0, 1, 0}, -2.7227, -0.83776, 45.43, 15.70},
      UrdfJoint{"FR_calf_rotor_joint", "FR_thigh", "FR_calf_rotor", UrdfJointType::kFixed, {0, 0.03235, 0}, {0, 0, 0}, {0, 0, 0}},
      UrdfJoint{"FR_foot_joint", "FR_calf", "FR_foot", UrdfJointType::kFixed, {0, 0, -0.213}, {0, 0, 0}, {0, 0, 0}},
      UrdfJoint{"RL_hip_joint", "base", "RL_hip", UrdfJointType::kRevolute, {-0.1934, 0.0465, 0}, {0, 0, 0}, {1, 0, 0}, -1.0472, 1.0472, 23.7, 30.1},
      UrdfJoint{"RL_hip_rotor_joint", "base", "RL_hip_rotor", UrdfJointType::kFixed, {-0.11215, 0.04675, 0}, {0, 0, 0}, {0, 0, 0}},
      UrdfJoint{"RL_thigh_joint", "RL_hip", "RL_thigh", UrdfJointType::kRevolute, {0, 0.0955, 0}, {0, 0, 0}, {0, 1, 0}, -0.5236, 4.5379, 23.7, 30.1},
      UrdfJoint{"RL_thigh_rotor_joint", "RL_hip", "RL_thigh_rotor", UrdfJointType::kFixed, {0, -0.00015, 0}, {0, 0, 0}, {0, 0, 0}},
      UrdfJoint{"RL_calf_joint", "RL_thigh", "RL_calf", UrdfJointType::kRevolute, {0, 0, -0.213}, {0, 0, 0}, {0, 1, 0}, -2.7227, -0.83776, 45.43, 15.70},
      UrdfJoint{"RL_calf_rotor_joint", "RL_thigh", "RL_calf_rotor", UrdfJointType::kFixed, {0, -0.03235, 0}, {0, 0, 0}, {0, 0, 0}},
      UrdfJoint{"RL_foot_joint", "RL_calf", "RL_foot", UrdfJointType::kFixed, {0, 0, -0.213}, {0, 0, 0}, {0, 0, 0}},
      UrdfJoint{"RR_hip_joint", "base", "RR_hip", UrdfJointType::kRevolute, {-0.1934, -0.0465, 0}, {0, 0, 0}, {1, 0, 0}, -1.0472, 1.0472, 23.7, 30.1},
      UrdfJoint{"RR_hip_rotor_joint", "base", "RR_hip_rotor", UrdfJointType::kFixed, {-0.11215, -0.04675, 0}, {0, 0, 0}, {0, 0, 0}},
      UrdfJoint{"RR_thigh_joint", "RR_hip", "RR_thigh", UrdfJointType::kRevolute, {0, -0.0955, 0}, {0, 0, 0}, {0, 1, 0}, -0.5236, 4.5379, 23.7, 30.1},
      UrdfJoint{"RR_thigh_rotor_joint", "RR_hip", "RR_thigh_rotor", UrdfJointType::kFixed, {0, 0.00015, 0}, {0, 0, 0}, {0, 0, 0}},
      UrdfJoint{"RR_calf_joint", "RR_thigh", "RR_calf", UrdfJointType::kRevolute, {0, 0, -0.213}, {0, 0, 0}, {0, 1, 0}, -2.7227, -0.83776, 45.43, 15.70},
      UrdfJoint{"RR_calf_rotor_joint", "RR_thigh", "RR_calf_rotor", UrdfJointType::kFixed, {0, 0.03235, 0}, {0, 0, 0}, {0, 0, 0}},
      UrdfJoint{"RR_foot_joint", "RR_calf", "RR_foot", UrdfJointType::kFixed, {0, 0, -0.213}, {0, 0, 0}, {0, 0, 0}},
  };
};

}  // namespace legqp
