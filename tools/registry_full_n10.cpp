// The dense solvers on the reference problem of horizon N = 10 fully condensed (--ocp FILE --np 0): each on the
// fixed-size condensed DenseQp, through CondensedSolver, as ConvexMpc<10, 0, Solver> runs it. One TU per horizon
// beside registry_dense.cpp (the runtime-sized files), so that the instantiations compile side by side.
#include "condensed_prepared.hpp"
#include "legqp/solvers/dense/dense_admm.hpp"
#include "legqp/solvers/dense/dense_ipm.hpp"
#include "legqp/solvers/dense/dual_active_set.hpp"
#include "legqp/solvers/dense/goldfarb_idnani.hpp"
#include "legqp/solvers/dense/online_active_set.hpp"
#include "legqp/solvers/dense/prox_alm.hpp"

namespace legqp::tools {
LEGQP_TOOLS_INSTANTIATE_FULL_DENSE_SOLVERS(10);
}  // namespace legqp::tools
