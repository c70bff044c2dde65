// MPC entries of the dense solvers at horizon N = 20, fully condensed (Np = 0): one TU per horizon, so the
// two horizons' dense instantiations compile in parallel.
#include "legqp/solvers/dense/goldfarb_idnani.hpp"
#include "walk_entries.hpp"
#if LEGQP_WALK_ALL_SOLVERS
#include "legqp/solvers/dense/dense_admm.hpp"
#include "legqp/solvers/dense/dense_ipm.hpp"
#include "legqp/solvers/dense/dual_active_set.hpp"
#include "legqp/solvers/dense/online_active_set.hpp"
#include "legqp/solvers/dense/prox_alm.hpp"
#endif
#include "walk_dense_entries.hpp"

namespace legqp::tools::walk {
template <>
void add_dense_mpc_entries<20>(std::vector<MpcEntry<20>>& out) {
  add_dense_entries<20>(out);
}
}  // namespace legqp::tools::walk
