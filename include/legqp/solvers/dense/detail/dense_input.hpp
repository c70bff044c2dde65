#pragma once
/// \file dense_input.hpp
/// \brief The input check the dense solvers share before they touch a problem.

#include "legqp/core/status.hpp"
#include "legqp/qp/dense_qp.hpp"

namespace legqp::detail {

/// True when `qp` and `sol` have the sizes the solver was built for (n variables, neq equalities, nin inequality
/// rows) and `qp` passes `validate()` (finite data, lower <= upper). A false answer is a kInvalidInput.
template <int NV, int NEQ, int NIN>
bool dense_input_ok(const DenseQp<NV, NEQ, NIN>& qp, const DenseSolution<NV, NEQ, NIN>& sol, int n, int neq,
                    int nin) noexcept {
  return sizes_match(qp, sol, n, neq, nin) && validate(qp) == DataCheck::kValid;
}

}  // namespace legqp::detail
