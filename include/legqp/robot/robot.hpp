#pragma once
/// \file robot.hpp
/// \brief The robot module: floating-base rigid-body dynamics and the Go2 model.

#include "legqp/robot/floating_base.hpp"
#include "legqp/robot/go2.hpp"
#include "legqp/robot/model.hpp"
#include "legqp/robot/spatial.hpp"

namespace legqp {

/// The Go2's rigid-body dynamics (13 bodies, 12 joints, 4 feet, nv = 18).
using Go2Dynamics = FloatingBaseDynamics<Go2>;

}  // namespace legqp
