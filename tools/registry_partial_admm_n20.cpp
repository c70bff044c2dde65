// OcpAdmm on the reference problem of horizon N = 20 partially condensed, at every compiled Np (compiled_np.hpp).
// One TU per solver and horizon: the per-Np instantiations are the tools' largest compile cost.
#include "legqp/solvers/ocp/ocp_admm.hpp"
#include "condensed_prepared.hpp"
#include "registry_options.hpp"

namespace legqp::tools {
LEGQP_TOOLS_INSTANTIATE_PARTIAL(OcpAdmm, 20, AdmmSettings);
}  // namespace legqp::tools
