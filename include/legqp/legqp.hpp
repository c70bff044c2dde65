#pragma once
/// \file legqp.hpp
/// \brief Umbrella header: every public legqp module that needs Eigen alone.

#include "legqp/core/config.hpp"
#include "legqp/core/numeric.hpp"
#include "legqp/core/solver.hpp"
#include "legqp/core/status.hpp"
#include "legqp/core/storage.hpp"
#include "legqp/core/timer.hpp"
#include "legqp/qp/dense_qp.hpp"
#include "legqp/qp/kkt.hpp"
#include "legqp/qp/ocp_layout.hpp"
#include "legqp/qp/ocp_qp.hpp"
