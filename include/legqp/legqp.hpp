#pragma once
/// \file legqp.hpp
/// \brief Umbrella header: every public legqp module that needs Eigen alone (all but the MuJoCo simulation).
///
/// Including it costs parsing only: nothing is instantiated until a problem, solver or controller type is used.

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
#include "legqp/condensing/condensing.hpp"
#include "legqp/solvers/ocp/ocp_admm.hpp"
#include "legqp/solvers/ocp/riccati_ipm.hpp"
#include "legqp/solvers/dense/dense_admm.hpp"
#include "legqp/solvers/dense/dense_ipm.hpp"
#include "legqp/solvers/dense/dual_active_set.hpp"
#include "legqp/solvers/dense/goldfarb_idnani.hpp"
#include "legqp/solvers/dense/online_active_set.hpp"
#include "legqp/solvers/dense/prox_alm.hpp"
#include "legqp/mpc/convex_mpc.hpp"
#include "legqp/mpc/srbd_mpc.hpp"
#include "legqp/robot/robot.hpp"
#include "legqp/wbc/full_tsid.hpp"
#include "legqp/wbc/reduced_tsid.hpp"
